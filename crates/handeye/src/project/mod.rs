//! Calibration projects: the project file (TOML) naming a user's raw files, and (feature
//! `images`) the pipeline that runs the static method on them from probe points and images to
//! `flange_from_camera`, with the paper's AX=XB verification.
//!
//! ```no_run
//! use handeye::project::{RunOptions, read_project, results, run};
//! let project = read_project("cell/project.toml".as_ref())?;
//! let result = run(&project, &RunOptions::default())?;
//! println!("{:?}", results(&result)?.static_result.flange_from_camera.matrix);
//! # Ok::<(), handeye::Error>(())
//! ```

pub mod file;
pub mod results;
#[cfg(feature = "images")]
pub mod run;
#[cfg(feature = "images")]
pub mod stages;

pub use file::{
    BoardSource, CameraSource, ConfigurationSpec, FileRef, FlangePose, FlangeSource, Project, RobotPose, RobotSpec,
    WorldSource, parse_project, read_project,
};
pub use results::{RunResults, results_schema};
#[cfg(feature = "images")]
pub use results::{results, results_json};
#[cfg(feature = "images")]
pub use run::{
    ConfigurationResult, Consistency, Estimate, FitResiduals, Labelling, RunOptions, RunResult, Skipped, StaticResult,
    Timing, Verification, run,
};
