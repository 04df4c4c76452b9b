//! Cameras: the pinhole model with OpenCV distortion or OpenCV's fisheye model, homographies, Zhang's closed form, the
//! full calibration by Levenberg–Marquardt, and board poses (PnP on a plane).
//!
//! Pixel coordinates follow OpenCV: origin at the centre of the top-left pixel, u right, v down.
//! The camera frame has z along the optical axis, x along u, y along v.

#[cfg(feature = "images")]
pub mod board_poses;
pub mod calibrate;
pub mod clustered;
pub mod crossval;
pub mod file;
pub mod model;
pub mod output;
pub mod pose;
pub mod select;
pub mod tilt;
#[cfg(feature = "images")]
pub mod usable;
pub mod warp;
pub mod zhang;

pub use calibrate::{Calibration, CalibrationOptions, CovarianceModel, ViewResult, calibrate, parse_fixed};
#[cfg(feature = "images")]
pub use calibrate::{ImageCalibration, calibrate_corner_file, calibrate_detections};
pub use file::{CameraFile, CameraFormat, camera_json, opencv_yaml_text, read_camera_file, ros_yaml_text};
pub use model::{CameraModel, DistortionModel};
pub use pose::{BoardPose, board_pose, pose_sensitivity, reprojection_warning, square_size_warning};
#[cfg(feature = "images")]
pub use usable::{Unusable, usable_for_pose};
pub use zhang::{PlanarView, ZhangEstimate, zhang};
