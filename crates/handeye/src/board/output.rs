//! What `detect` writes: a corner file ([`CornerFileOut`]), each image's detection as
//! [`ImageDetectionOut`] (the format is in [`crate::board::corner_file`]).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::board::detect::{BoardDetection, DetectStatus};
use crate::board::spec::BoardSpec;

/// A corner file: the board and each image's detection (`detect --json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CornerFileOut {
    /// The board spec.
    pub board: String,
    /// One per image, in the order given.
    pub images: Vec<ImageDetectionOut>,
}

/// One image's detection.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ImageDetectionOut {
    /// The image file.
    pub path: String,
    /// The board was found.
    pub found: bool,
    /// Every corner of the board was found.
    pub complete: bool,
    /// The corners found.
    pub corner_count: usize,
    /// Image width, px (0 if unreadable).
    pub width: u32,
    /// Image height, px.
    pub height: u32,
    /// Median edge width between adjacent corners, px; `null` where not measured.
    pub sharpness_px: Option<f64>,
    /// Image noise on the board, grey levels; `null` where not measured.
    pub noise_sigma: Option<f64>,
    /// The labelling was chosen from the image (a board symmetric under a half turn).
    pub ambiguous: bool,
    /// The corners, px, row-major from corner (0, 0) for a complete board.
    pub corners: Vec<[f64; 2]>,
    /// Each corner's column and row (a partial board only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub labels: Option<Vec<[usize; 2]>>,
    /// Each corner's ChArUco id, `row·(COLS − 1) + col` as in OpenCV (ChArUco boards only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ids: Option<Vec<usize>>,
    /// Why the board was not found.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// Why the image could not be read.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

impl CornerFileOut {
    /// The corner file of `detections` of `board` (with `ids` on a ChArUco board).
    pub fn new(board: &BoardSpec, detections: &[BoardDetection]) -> Self {
        Self {
            board: board.to_string(),
            images: detections
                .iter()
                .map(|d| {
                    let mut out = ImageDetectionOut::new(d);
                    if d.found() {
                        out.ids = d.charuco_ids(board);
                    }
                    out
                })
                .collect(),
        }
    }
}

impl ImageDetectionOut {
    /// The entry of `d`; a measure that is not finite is written as unknown (`null`).
    pub fn new(d: &BoardDetection) -> Self {
        let finite = |v: Option<f64>| v.filter(|x| x.is_finite());
        Self {
            path: d.path.display().to_string(),
            found: d.found(),
            complete: d.complete,
            corner_count: d.corners.len(),
            width: d.width,
            height: d.height,
            sharpness_px: finite(d.sharpness_px),
            noise_sigma: finite(d.noise_sigma),
            ambiguous: d.ambiguous,
            corners: d.corners.iter().map(|c| [c.position.x, c.position.y]).collect(),
            labels: (d.found() && !d.complete).then(|| d.corners.iter().map(|c| [c.col, c.row]).collect()),
            ids: None,
            reason: match &d.status {
                DetectStatus::NotFound(why) => Some(why.clone()),
                _ => None,
            },
            error: match &d.status {
                DetectStatus::Unreadable(e) => Some(e.to_string()),
                _ => None,
            },
        }
    }
}
