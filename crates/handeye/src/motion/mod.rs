//! Motion-based hand-eye methods: pose pairs, AX=XB and AX=YB (closed forms and the nonlinear
//! refinement), the checks that refuse motion which cannot determine the result, consensus
//! rejection of outlier pairs, and the refinement over the images' corners.

pub mod axxb;
pub mod axyb;
pub mod checks;
pub mod consensus;
mod linalg;
pub mod nonlinear;
pub mod pairs;
pub mod pairs_file;
pub mod reprojection;
#[cfg(feature = "images")]
pub mod views;

pub use axxb::{AxxbMethod, AxxbOptions, Disagreement, HandEyeSolution, largest_disagreement, solve_axxb};
pub use axyb::{AxybMethod, AxybSolution, solve_axyb};
pub use checks::{CheckOptions, MotionReport, check_motions};
pub use pairs::{Consistency, Motion, PairResidual, PosePair, PoseSet, Setup};
pub use pairs_file::{ImportFormat, PairViews, PoseSetFile, read_pose_set};
