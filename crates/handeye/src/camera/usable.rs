//! Whether a detection can give a board pose: the one rule every workflow applies to an image
//! before PnP.

use std::fmt;

use crate::board::{BoardDetection, BoardSpec, DetectStatus};
use crate::camera::CameraModel;
use crate::error::InputError;

/// Why a detection cannot give a board pose.
#[derive(Debug, Clone, PartialEq)]
pub enum Unusable {
    /// The image could not be read or decoded.
    Unreadable(InputError),
    /// No board was found: the detector's reason.
    NotFound(String),
    /// Only part of the board is visible, so the board frame (corner (0, 0)) is unknown.
    Partial,
    /// The image's size differs from the one the camera was calibrated at.
    Size {
        /// The image's width and height, px.
        image: (u32, u32),
        /// The camera's, px.
        camera: (u32, u32),
    },
}

impl fmt::Display for Unusable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Unusable::Unreadable(e) => write!(f, "cannot be read: {}", e.message),
            Unusable::NotFound(why) => write!(f, "no board found: {why}"),
            Unusable::Partial => write!(f, "only part of the board is visible"),
            Unusable::Size { image, camera } => write!(
                f,
                "the image is {}×{} but the camera was calibrated at {}×{}",
                image.0, image.1, camera.0, camera.1
            ),
        }
    }
}

/// `Ok` when `d` of `board` can give a board pose with `camera`: the board found, complete (or
/// any part of a ChArUco board, whose corners keep their ids), in an image of the camera's
/// calibrated size (when the camera states one).
pub fn usable_for_pose(d: &BoardDetection, camera: &CameraModel, board: &BoardSpec) -> Result<(), Unusable> {
    match &d.status {
        DetectStatus::Unreadable(e) => Err(Unusable::Unreadable(e.clone())),
        DetectStatus::NotFound(why) => Err(Unusable::NotFound(why.clone())),
        DetectStatus::Found if !d.complete && board.charuco_markers().is_none() => Err(Unusable::Partial),
        DetectStatus::Found => match camera.image_size {
            Some(size) if (d.width, d.height) != size => Err(Unusable::Size {
                image: (d.width, d.height),
                camera: size,
            }),
            _ => Ok(()),
        },
    }
}
