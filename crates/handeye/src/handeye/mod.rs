//! Hand-eye methods: the paper's static chain, and the traditional route from robot motions
//! (AX=XB and AX=YB) with the checks that refuse data which cannot determine the result.

pub mod axxb;
pub mod axyb;
pub mod checks;
mod linalg;
pub mod pairs;
pub mod refine;
pub mod reprojection;
pub mod robust;
pub mod static_method;

pub use axxb::{AxxbMethod, AxxbOptions, Disagreement, HandEyeSolution, largest_disagreement, solve_axxb};
pub use axyb::{AxybMethod, AxybSolution, solve_axyb};
pub use checks::{CheckOptions, MotionReport, check_motions};
pub use pairs::{Consistency, Motion, PairResidual, PosePair, PoseSet, Setup};
