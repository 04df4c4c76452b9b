//! Stage 4, **detect**: the board in every image (intrinsics and configurations, in parallel),
//! or its corners from the project's corner file.

use std::path::PathBuf;

use crate::board::corner_file::known_or_detected;
use crate::board::{BoardDetection, CalibTargetsDetector, DetectOptions, detect_files, read_corner_file};
use crate::error::{Error, Result};
use crate::project::file::{CameraSource, FileRef, Project};

use super::common::in_field;

/// One image's detection, and whether it came from the project's corner file.
#[derive(Debug, Clone, PartialEq)]
pub struct Detected {
    /// The detection.
    pub detection: BoardDetection,
    /// The corners came from the project's corner file, not from the image.
    pub from_corner_file: bool,
}

/// The detections of the project's images, in the project's order.
#[derive(Debug, Clone, PartialEq)]
pub struct Detections {
    /// The intrinsics images (none with a camera file), each with its project entry.
    pub intrinsics: Vec<(FileRef, Detected)>,
    /// One per configuration, in project order.
    pub configurations: Vec<Detected>,
}

/// Detect (or read) the board in every image of `project`, all at once.
pub fn detect(project: &Project) -> Result<Detections> {
    let intrinsics_images: Vec<&FileRef> = match &project.camera {
        CameraSource::Images { images, .. } => images.iter().collect(),
        CameraSource::File(_) => Vec::new(),
    };
    let mut paths: Vec<PathBuf> = intrinsics_images.iter().map(|f| f.path.clone()).collect();
    paths.extend(project.configurations.iter().map(|c| c.image.path.clone()));
    let (detections, from_corner_file) = detect_or_read(project, &paths)?;
    let mut all: Vec<Detected> = detections
        .into_iter()
        .zip(from_corner_file)
        .map(|(detection, from_corner_file)| Detected {
            detection,
            from_corner_file,
        })
        .collect();
    let configurations = all.split_off(intrinsics_images.len().min(all.len()));
    let intrinsics = intrinsics_images.into_iter().cloned().zip(all).collect();
    Ok(Detections {
        intrinsics,
        configurations,
    })
}

/// The detections of `paths`, in their order: from the project's corner file where it has the
/// image (matched by the normalized path), detected in the image otherwise (in parallel).
fn detect_or_read(project: &Project, paths: &[PathBuf]) -> Result<(Vec<BoardDetection>, Vec<bool>)> {
    let known: Vec<BoardDetection> = match &project.detections {
        Some(f) => {
            read_corner_file(&f.path, &project.board).map_err(|e| in_field(e.into(), project, f, "the corner file"))?
        }
        None => Vec::new(),
    };
    let detect = |missing: &[PathBuf]| {
        detect_files(
            missing,
            &project.board,
            &CalibTargetsDetector::default(),
            &DetectOptions::default(),
            &|_| {},
        )
    };
    paths
        .iter()
        .zip(known_or_detected(paths, &known, &detect))
        .map(|(p, d)| {
            d.ok_or_else(|| {
                Error::degenerate(
                    "the detections",
                    format!("the detector returned no result for {}", p.display()),
                )
            })
        })
        .collect::<Result<Vec<_>>>()
        .map(|v| v.into_iter().unzip())
}

/// A detector's reason for not finding the board, in the project's terms: the detector's option
/// fields (`allow_partial`, `board`) become what the project can do (a project has no
/// `allow_partial`; its board is `board.spec`).
pub(crate) fn project_reason(why: &str) -> String {
    why.replace(
        "; set the option `allow_partial` to use it",
        " (a project's images must show the whole board)",
    )
    .replace("the option `board`", "board.spec")
}
