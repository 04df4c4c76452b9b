//! Geometry core: rotations, rigid transforms, typed frames, every rotation convention, rigidity
//! checks, averaging and comparison.
//!
//! Conventions (also in `docs/conventions.md`): transforms are `a_from_b` (map coordinates in b to a),
//! lengths in millimetres, angles in radians; degrees only where a name says `_deg` or a vendor
//! format uses them.

pub mod average;
pub mod compare;
pub mod euler;
pub mod frames;
pub mod homography;
pub mod quaternion;
pub mod rigid;
pub mod rotation;
pub mod se3;
pub mod so3;
pub mod vendor;

pub use average::{Mean, MeanMethod, mean, mean_rotation};
pub use compare::{Comparison, compare};
pub use euler::{EulerKind, EulerSequence};
pub use frames::{Base, Board, Camera, Flange, Frame, Target, Tracker, Transform, World};
pub use quaternion::QuaternionOrder;
pub use rigid::{DEFAULT_RIGID_TOLERANCE, RigidityReport, project_to_rotation, rigid_from_matrix};
pub use rotation::RotationFormat;
pub use se3::Se3;
pub use vendor::VendorFormat;
