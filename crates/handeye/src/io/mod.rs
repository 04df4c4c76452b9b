//! Files: transform files (JSON/YAML), camera files (OpenCV, ROS, JSON, ViSP), units, and safe
//! writing.
//!
//! Reading never guesses: every rotation names its convention, every length its unit (default
//! millimetres), and each problem is reported with the file and the field. Writing goes to a
//! temporary file that is renamed into place, so a failure never leaves a partial file.

pub mod atomic;
pub mod camera_file;
pub mod document;
#[cfg(feature = "images")]
pub mod pair_views;
pub mod pose_pairs;
pub mod transform_file;
pub mod units;

pub use atomic::write_atomic;
pub use camera_file::{CameraFile, CameraFormat, camera_json, opencv_yaml_text, read_camera_file, ros_yaml_text};
pub use pose_pairs::{ImportFormat, PairViews, PoseSetFile, read_pose_set};
pub use transform_file::{
    ReadOptions, TransformFile, TransformRecord, parse_transform_value, read_transform_file, transform_to_json,
    transform_to_json_as,
};
pub use units::LengthUnit;
