//! The pipeline: a project's raw files to `flange_from_camera`, stage by stage.
//!
//! 1. **world**: `tracker_from_world` from the block's faces (or given);
//! 2. **board**: `tracker_from_board = tracker_from_world · world_from_board` (eq. 2), or by
//!    registering probed board corners;
//! 3. **flange**: the flange frame from its probe points in the reference configuration, and the
//!    flange markers in that frame (`flange_from_tracker · markers`);
//! 4. **detect**: the board in every image (intrinsics and configurations, in parallel), or its
//!    corners from the project's corner file;
//! 5. **intrinsics**: the camera (Zhang + Levenberg–Marquardt), or a camera file; on request
//!    the split-half cross-validation of its σ;
//! 6. **configurations**: per configuration `camera_from_board` (PnP), `tracker_from_flange`
//!    (markers registered), and eq. 4, with first-order covariances;
//! 7. **labelling**: for a symmetric board, that every configuration labels the same corner;
//! 8. **mean**: the mean over configurations (chordal by default; Rodrigues, the paper's eq. 13,
//!    and geodesic beside it);
//! 9. **axxb**: the paper's verification (eq. 15, Table II) when the robot's poses are given.
//!
//! Everything is keyed by configuration name. A configuration that fails (no board in its image,
//! markers that do not register) stops the run with an error naming the configuration and the
//! file, unless [`RunOptions::skip_bad`] is set: then it is left out and listed in
//! [`RunResult::skipped`] with the reason.

//!
//! Each stage is a module of [`crate::project::stages`]; after the mean, the configurations'
//! spread is tested against their predicted covariances
//! ([`stages::consistency`](crate::project::stages::consistency)): a failure is
//! [`Error::Inconsistent`](crate::Error::Inconsistent), unless [`RunOptions::accept_inconsistent`] is set.

use std::path::PathBuf;
use std::time::Instant;

use crate::error::Result;
use crate::project::file::Project;
use crate::project::stages::common::Notes;
use crate::project::stages::configurations::Inputs;
use crate::project::stages::mean::Earlier;
use crate::project::stages::{
    board, configurations, consistency, detect, flange, intrinsics, labelling, mean, verification, world,
};

pub use crate::project::stages::board::BoardResult;
pub use crate::project::stages::common::{Estimate, FitResiduals, Skipped};
pub use crate::project::stages::configurations::{ConfigurationResult, DetectionSummary};
pub use crate::project::stages::consistency::{Consistency, Disagreement};
pub use crate::project::stages::flange::FlangeResult;
pub use crate::project::stages::intrinsics::{CameraResult, IntrinsicsView};
pub use crate::project::stages::labelling::{Labelling, half_turn};
pub use crate::project::stages::mean::{StaticBudget, StaticResult};
pub use crate::project::stages::verification::Verification;
pub use crate::project::stages::world::WorldResult;

/// Options of [`run`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunOptions {
    /// Leave out a configuration (or an intrinsics image) that fails, and say so, instead of
    /// stopping.
    pub skip_bad: bool,
    /// Return the result even when the configurations disagree more than their predicted errors
    /// explain ([`RunResult::consistency`] says so), instead of [`Error::Inconsistent`](crate::Error::Inconsistent).
    pub accept_inconsistent: bool,
    /// Cross-validate the intrinsics' σ with this many split-half halvings
    /// ([`crate::camera::crossval`]), overriding the project's `[camera] cross_validate`; `None`:
    /// as the project says. Refused with 0 or with a camera file.
    pub cross_validate: Option<usize>,
}

/// Wall time of one stage.
#[derive(Debug, Clone, PartialEq)]
pub struct Timing {
    /// The stage's name.
    pub stage: &'static str,
    /// Seconds.
    pub seconds: f64,
}

/// Everything a run computed.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// The project file.
    pub project: PathBuf,
    /// The project's name.
    pub name: Option<String>,
    /// The board spec as written.
    pub board: String,
    /// The camera.
    pub camera: CameraResult,
    /// The world frame.
    pub world: WorldResult,
    /// The board.
    pub board_in_world: BoardResult,
    /// The flange.
    pub flange: FlangeResult,
    /// The configurations used, in project order.
    pub configurations: Vec<ConfigurationResult>,
    /// What was left out (only with `skip_bad`).
    pub skipped: Vec<Skipped>,
    /// The labelling check.
    pub labelling: Labelling,
    /// The static result.
    pub static_result: StaticResult,
    /// The χ² test of the configurations' spread against their predicted covariances; with
    /// [`RunOptions::accept_inconsistent`], `consistent` may be `false`.
    pub consistency: Consistency,
    /// The verification.
    pub verification: Verification,
    /// Warnings (units, outlier views, ambiguity).
    pub warnings: Vec<String>,
    /// Wall time per stage.
    pub timings: Vec<Timing>,
}

struct Clock {
    last: Instant,
    timings: Vec<Timing>,
}

impl Clock {
    fn lap(&mut self, stage: &'static str) {
        let now = Instant::now();
        self.timings.push(Timing {
            stage,
            seconds: (now - self.last).as_secs_f64(),
        });
        self.last = now;
    }
}

/// Run the project's pipeline (see the module documentation).
pub fn run(project: &Project, options: &RunOptions) -> Result<RunResult> {
    let mut clock = Clock {
        last: Instant::now(),
        timings: Vec::new(),
    };
    let mut notes = Notes::default();
    project.board.square()?;
    let world = world::world(project)?;
    clock.lap("world");
    let board_in_world = board::board(project, &world, &mut notes)?;
    clock.lap("board");
    let flange = flange::flange(project)?;
    clock.lap("flange");
    let detections = detect::detect(project)?;
    clock.lap("detect");
    let camera = intrinsics::intrinsics(
        project,
        &detections,
        options.skip_bad,
        options.cross_validate,
        &mut notes,
    )?;
    clock.lap("intrinsics");
    let robot_model = configurations::robot_model(project)?;
    let inputs = Inputs {
        camera: &camera,
        board_in_world: &board_in_world,
        flange: &flange,
        robot_model: robot_model.as_ref(),
    };
    let mut configurations =
        configurations::configurations(project, &inputs, &detections, options.skip_bad, &mut notes)?;
    clock.lap("configurations");
    let labelling = labelling::labelling(&project.board, &configurations, &board_in_world, &mut notes)?;
    let earlier = Earlier {
        camera: &camera,
        world: &world,
        board_in_world: &board_in_world,
        flange: &flange,
    };
    let (static_result, model) = mean::static_mean(project, &earlier, &mut configurations, &mut notes)?;
    let consistency = consistency::consistency(&configurations, &static_result, &model);
    if !consistency.consistent {
        if !options.accept_inconsistent {
            return Err(consistency::inconsistent(&consistency));
        }
        notes.warnings.push(format!(
            "the configurations are inconsistent (accepted): {}; likely cause: {}",
            consistency::disagreement(&consistency),
            consistency::LIKELY_CAUSES
        ));
    }
    clock.lap("mean");
    let verification = verification::verification(
        project,
        robot_model.as_ref(),
        &camera,
        &configurations,
        &static_result.mean.mean,
        &mut notes,
    );
    clock.lap("axxb");
    Ok(RunResult {
        project: project.path.clone(),
        name: project.name.clone(),
        board: project.board.to_string(),
        camera,
        world,
        board_in_world,
        flange,
        configurations,
        skipped: notes.skipped,
        labelling,
        static_result,
        consistency,
        verification,
        warnings: notes.warnings,
        timings: clock.timings,
    })
}
