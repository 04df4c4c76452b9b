//! What `board-pose` writes: each image's board pose as the one transform object (with its
//! covariance), its fit, or why it has none.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::camera::BoardPose;
use crate::error::Result;
use crate::io::{LengthUnit, TransformOut};

/// The poses of a board in several images, seen by one camera.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct BoardPosesOut {
    /// The camera file.
    pub camera: String,
    /// One per image, in the order given.
    pub images: Vec<ImagePoseOut>,
}

/// One image: its pose, or why it has none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ImagePoseOut {
    /// The image file.
    pub path: String,
    /// The board was found.
    pub found: bool,
    /// The key of the pose in a written transform file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The corner labelling was ambiguous (a symmetric board).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub labelling_ambiguous: Option<bool>,
    /// The pose, with its covariance.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera_from_board: Option<TransformOut>,
    /// RMS reprojection error, px.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rms_px: Option<f64>,
    /// The other planar solution.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub planar_ambiguity: Option<PlanarAmbiguityOut>,
    /// Why the board gives no pose (not found, partial).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// The error that stopped the pose.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// The other planar solution of a board pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PlanarAmbiguityOut {
    /// It fits almost as well: the pose is not certain.
    pub ambiguous: bool,
    /// Its RMS, px, if it is a distinct minimum.
    pub second_rms_px: Option<f64>,
}

impl ImagePoseOut {
    /// An image without a pose.
    pub fn without_pose(path: &str, found: bool) -> Self {
        Self {
            path: path.to_string(),
            found,
            name: None,
            labelling_ambiguous: None,
            camera_from_board: None,
            rms_px: None,
            planar_ambiguity: None,
            reason: None,
            error: None,
        }
    }

    /// An image with its pose (lengths in `unit`), named `name`.
    pub fn with_pose(
        path: &str,
        name: &str,
        labelling_ambiguous: bool,
        pose: &BoardPose,
        unit: LengthUnit,
    ) -> Result<Self> {
        Ok(Self {
            name: Some(name.to_string()),
            labelling_ambiguous: Some(labelling_ambiguous),
            camera_from_board: Some(TransformOut::with_covariance(
                "camera",
                "board",
                &pose.camera_from_board,
                pose.covariance.as_ref(),
                unit,
            )?),
            rms_px: Some(pose.rms_px),
            planar_ambiguity: Some(PlanarAmbiguityOut {
                ambiguous: pose.ambiguous,
                second_rms_px: pose.alternative.map(|a| a.1),
            }),
            ..Self::without_pose(path, true)
        })
    }
}
