//! The `board-pose` workflow: the pose of a board in each image with a known camera, or why the
//! image gives none, as the typed document [`BoardPosesOut`] and the poses themselves.

use crate::board::{BoardDetection, BoardSpec, DetectStatus};
use crate::camera::output::{BoardPosesOut, ImagePoseOut};
use crate::camera::{BoardPose, CameraModel, Unusable, board_pose, reprojection_warning, usable_for_pose};
use crate::error::Result;
use crate::io::LengthUnit;

/// The poses of [`board_poses`].
#[derive(Debug, Clone)]
pub struct BoardPoses {
    /// The document (`board-pose --json`).
    pub document: BoardPosesOut,
    /// `(key, pose)` of every image with a pose; the key names it in a written transform file.
    pub poses: Vec<(String, BoardPose)>,
    /// `image: why` of every image without a pose.
    pub failures: Vec<String>,
    /// Things the user should know (ambiguous planar poses, poor fits), in image order.
    pub warnings: Vec<String>,
}

/// The status of a detection as text (`found`, `found (partial)`, `not found: …`).
pub fn status_text(d: &BoardDetection) -> String {
    match &d.status {
        DetectStatus::Found if d.complete => "found".into(),
        DetectStatus::Found => "found (partial)".into(),
        DetectStatus::NotFound(why) => format!("not found: {why}"),
        DetectStatus::Unreadable(e) => format!("unreadable: {}", e.message),
    }
}

/// Each image's key: its file name, or its whole path when two images share a name.
fn keys(detections: &[BoardDetection]) -> Vec<String> {
    let names: Vec<String> = detections
        .iter()
        .map(|d| {
            d.path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default()
        })
        .collect();
    let unique = names.iter().enumerate().all(|(i, n)| !names[..i].contains(n));
    if unique {
        names
    } else {
        detections.iter().map(|d| d.path.display().to_string()).collect()
    }
}

/// The pose of `board` in every detection with `camera` (named `camera_name` in the document),
/// lengths in `unit`. An image that is not usable (not found, partial, another size) or whose
/// pose fails is listed in [`BoardPoses::failures`], not an error.
pub fn board_poses(
    detections: &[BoardDetection],
    camera: &CameraModel,
    camera_name: &str,
    board: &BoardSpec,
    unit: LengthUnit,
) -> Result<BoardPoses> {
    board.square()?;
    let mut out = BoardPoses {
        document: BoardPosesOut {
            camera: camera_name.to_string(),
            images: Vec::new(),
        },
        poses: Vec::new(),
        failures: Vec::new(),
        warnings: Vec::new(),
    };
    for (d, key) in detections.iter().zip(keys(detections)) {
        let path = d.path.display().to_string();
        let mut entry = ImagePoseOut::without_pose(&path, d.found());
        if let Err(why) = usable_for_pose(d, camera, board) {
            let (text, error, reason) = unusable_text(d, &why);
            out.failures.push(format!("{}: {text}", d.path.display()));
            (entry.error, entry.reason) = (error, reason);
            out.document.images.push(entry);
            continue;
        }
        match board_pose(camera, &d.object_points(board)?, &d.points()) {
            Ok(pose) => {
                out.warnings.extend(pose_warnings(d, &pose));
                let e = ImagePoseOut::with_pose(&path, &key, d.ambiguous, &pose, unit)?;
                out.document.images.push(e);
                out.poses.push((key, pose));
            }
            Err(err) => {
                out.failures.push(format!("{}: {err}", d.path.display()));
                entry.error = Some(err.to_string());
                out.document.images.push(entry);
            }
        }
    }
    Ok(out)
}

/// Why an image gives no pose: the failure's text, and the document's `error` or `reason`.
fn unusable_text(d: &BoardDetection, why: &Unusable) -> (String, Option<String>, Option<String>) {
    match why {
        Unusable::Size { .. } => (
            why.to_string(),
            Some("image size differs from the camera's".into()),
            None,
        ),
        Unusable::Partial => (
            "only part of the board is visible, so the board frame is unknown".to_string(),
            None,
            Some("partial board".into()),
        ),
        _ => {
            let text = status_text(d);
            (text.clone(), None, Some(text))
        }
    }
}

/// The warnings of one pose: the mirrored planar pose fits almost as well; a poor fit.
fn pose_warnings(d: &BoardDetection, pose: &BoardPose) -> Vec<String> {
    let mut w = Vec::new();
    // An ambiguous pose always has its alternative.
    if let Some((_, second)) = pose.alternative.filter(|_| pose.ambiguous) {
        w.push(format!(
            "{}: the mirrored planar pose fits almost as well (RMS {second:.3} vs {:.3} px): tilt the board more or move closer",
            d.path.display(),
            pose.rms_px
        ));
    }
    if let Some(r) = reprojection_warning(pose) {
        w.push(format!("{}: {r}", d.path.display()));
    }
    w
}
