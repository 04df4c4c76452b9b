//! Motion-based hand-eye methods: pose pairs, AX=XB and AX=YB (closed forms and the nonlinear
//! refinement), the checks that refuse motion which cannot determine the result, consensus
//! rejection of outlier pairs, and the refinement over the images' corners.
//!
//! Files, lowest first (a file uses only files above it in this list): `pairs`, `streams` (pose
//! streams on their own clocks), `linalg`,
//! `method`, `solution` (data and names); `axxb`, `axyb` (the closed forms); `stations` (the
//! station residuals); `checks`, `options`; `nonlinear` (the refinement); `scale` (unknown scale);
//! `consensus`, `reprojection`; `dispatch` (one method by name); `opencv` (OpenCV's formulations,
//! for ported code); `calibrate` (the workflow: checks, outlier rejection, the estimate, its
//! consistency test); `crossval` (split-half cross-validation of X's covariance); `clock` (two
//! streams: the clock offset with X); `output` (the workflow's typed document); `pairs_file`,
//! `views` (reading pairs).

pub mod axxb;
pub mod axyb;
pub mod calibrate;
pub mod checks;
pub mod clock;
pub mod consensus;
pub mod consistency;
pub mod crossval;
pub mod dispatch;
mod linalg;
pub mod method;
pub mod nonlinear;
pub mod opencv;
pub mod options;
pub mod output;
pub mod pairs;
pub mod pairs_file;
pub mod reprojection;
pub mod scale;
pub mod solution;
mod stations;
pub mod streams;
#[cfg(feature = "images")]
pub mod views;

pub use calibrate::{
    CalibrateOptions, MotionCalibration, RejectedPair, ReprojectionInput, Selection, SelectionKind, Verification,
    calibrate_axxb, calibrate_axyb, verify_axxb,
};
pub use checks::{CheckOptions, MotionReport, check_motions};
pub use clock::{StreamOptions, Streams, calibrate_streams};
pub use consistency::{ConsistencyOptions, ConsistencyTest};
pub use dispatch::{solve_axxb, solve_axxb_unchecked, solve_axyb, solve_axyb_unchecked};
pub use method::{AxxbMethod, AxybMethod};
pub use options::AxxbOptions;
pub use pairs::{
    ALL_MOTIONS_UP_TO, Consistency, MAX_PAIRS, MOTION_BUDGET, Motion, PairResidual, PosePair, PoseSet, Setup,
    motion_strides,
};
pub use pairs_file::{ImportFormat, PairViews, PoseSetFile, read_pose_set};
pub use solution::{
    AxybSolution, Disagreement, HandEyeSolution, StatedErrors, StationNoise, ValueStd, largest_disagreement,
};
pub use streams::{PoseStream, read_pose_stream};
