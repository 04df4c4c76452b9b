//! Station planning for AX=XB: where to put the robot, before anything is measured.
//!
//! From the robot's model, a rough hand-eye transform X and target pose Y, the camera and the
//! board, [`plan`] draws candidate stations (camera views of the board at a seeded random
//! distance, tilt, azimuth and roll, reached by inverse kinematics), keeps the feasible ones
//! ([`feasible`]: inside the joint limits, the board in the image with a margin, tilted less
//! than a limit, at a detectable distance), and chooses the `N` that maximize the information
//! of X ([`design`]: D-optimal, greedy then exchanges). It reports the plan's predicted σ of X
//! and, for comparison, that of random feasible plans of the same size ([`output`]). The
//! candidates may instead be the rows of a user's joint table ([`PlanOptions::from`]), and the
//! stations may be held near a start configuration ([`Near`]). [`rehearse`](mod@rehearse)
//! simulates a written plan for `simulate --plan`.
//!
//! Frames: `setup` says what X and Y are, as in [`crate::motion::PoseSet`]:
//!
//! | setup | X (`hand_eye`) | Y (`target`) | the camera sees |
//! |---|---|---|---|
//! | eye-in-hand | `flange_from_camera` | `base_from_target` | `camera_from_target = X⁻¹·base_from_flange⁻¹·Y` |
//! | eye-to-hand | `base_from_camera` | `flange_from_target` | `camera_from_target = X⁻¹·base_from_flange·Y` |
//!
//! The prediction assumes independent errors per station: the corners' pixel noise and the
//! joint encoders' noise. Errors shared by all stations (the robot's DH errors, the
//! intrinsics) do not average out over stations and are not in it; nor are collisions of the
//! arm with itself or the cell checked.

pub mod candidates;
pub mod design;
pub mod feasible;
pub mod output;
pub mod rehearse;
pub mod static_output;
pub mod static_plan;

use crate::board::BoardSpec;
use crate::camera::CameraModel;
use crate::error::{Error, InputError, Result};
use crate::geometry::Se3;
use crate::motion::Setup;
use crate::robot::KinematicModel;

pub use candidates::Candidates;
pub use design::{Choice, Information, choose, predicted_covariance};
pub use feasible::{Feasibility, Infeasible, Near, Station, check_station};
pub use output::{PlanOut, PlanSources, plan_files};
pub use rehearse::{PlanFile, Rehearsal, RehearsalOptions, RehearsalOut, read_plan, rehearse};
pub use static_output::{StaticPlanOut, static_plan_document, static_plan_files};
pub use static_plan::{StaticNoise, StaticPlan, StaticPlanOptions, plan_static};

/// The cell as the user roughly knows it.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanCell {
    /// Eye-in-hand or eye-to-hand.
    pub setup: Setup,
    /// The robot.
    pub robot: KinematicModel,
    /// The camera (its image size is needed).
    pub camera: CameraModel,
    /// The board (its square size is needed).
    pub board: BoardSpec,
    /// X: `flange_from_camera` (eye-in-hand) or `base_from_camera` (eye-to-hand), mm.
    pub hand_eye: Se3,
    /// Y: `base_from_target` (eye-in-hand) or `flange_from_target` (eye-to-hand), mm.
    pub target: Se3,
}

impl PlanCell {
    /// `Â` of `Â·X·C = Y` for a flange pose: `base_from_flange` or its inverse.
    pub fn robot_side(&self, base_from_flange: &Se3) -> Se3 {
        match self.setup {
            Setup::EyeInHand => *base_from_flange,
            Setup::EyeToHand => base_from_flange.inverse(),
        }
    }

    /// What the camera sees at a flange pose: `camera_from_target = X⁻¹·Â⁻¹·Y`.
    pub fn camera_from_target(&self, base_from_flange: &Se3) -> Se3 {
        self.hand_eye.inverse() * self.robot_side(base_from_flange).inverse() * self.target
    }

    /// The flange pose at which the camera sees `camera_from_target`: `Â = Y·C⁻¹·X⁻¹`.
    pub fn base_from_flange_for(&self, camera_from_target: &Se3) -> Se3 {
        let a = self.target * camera_from_target.inverse() * self.hand_eye.inverse();
        self.robot_side(&a)
    }

    /// Refuses a camera without an image size or a board without a square size.
    fn validate(&self) -> Result<()> {
        self.camera.validate()?;
        if self.camera.image_size.is_none() {
            return Err(
                InputError::new("the camera file gives no image size, which planning needs")
                    .item("camera")
                    .help("add image_width and image_height to the camera file")
                    .into(),
            );
        }
        self.board.square()?;
        Ok(())
    }
}

/// The errors the prediction assumes, per station and independent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanNoise {
    /// σ of each corner coordinate, px (default 0.1).
    pub corner_sigma_px: f64,
    /// σ of each joint reading, degrees (default 0.002, as [`crate::robot::KinematicAccuracy`]).
    pub joint_sigma_deg: f64,
}

impl Default for PlanNoise {
    fn default() -> Self {
        Self {
            corner_sigma_px: 0.1,
            joint_sigma_deg: 0.002,
        }
    }
}

/// What to plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOptions {
    /// Stations wanted (at least 3).
    pub stations: usize,
    /// The seed of the candidates and of the random plans.
    pub seed: u64,
    /// Feasible candidates to choose from (default 1000; not with `from`).
    pub candidates: usize,
    /// The candidates: the rows of a joint table (ids, rad) instead of drawn views.
    pub from: Option<Vec<(String, Vec<f64>)>>,
    /// Random plans of the same size to compare with (default 50).
    pub random_plans: usize,
    /// The limits of a feasible station.
    pub feasibility: Feasibility,
    /// The errors.
    pub noise: PlanNoise,
    /// The rotation tolerance of X that scales the criterion, degrees (default 0.1).
    pub tolerance_deg: f64,
    /// The translation tolerance of X that scales the criterion, mm (default 1).
    pub tolerance_mm: f64,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            stations: 10,
            seed: 1,
            candidates: 1000,
            from: None,
            random_plans: 50,
            feasibility: Feasibility::default(),
            noise: PlanNoise::default(),
            tolerance_deg: 0.1,
            tolerance_mm: 1.0,
        }
    }
}

impl PlanOptions {
    /// Refuses fewer than 3 stations, fewer candidates than stations, and non-positive or
    /// non-finite noise, tolerances and limits, naming the field.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, what: String| Err(Error::from(InputError::new(what).item(field)));
        if self.stations < 3 {
            return bad(
                "stations",
                format!("{} stations cannot determine X; plan at least 3", self.stations),
            );
        }
        if self.from.is_none() && self.candidates < self.stations {
            return bad(
                "candidates",
                format!("{} candidates for {} stations", self.candidates, self.stations),
            );
        }
        let positive = [
            ("noise.corner_sigma_px", self.noise.corner_sigma_px),
            ("noise.joint_sigma_deg", self.noise.joint_sigma_deg),
            ("tolerance_deg", self.tolerance_deg),
            ("tolerance_mm", self.tolerance_mm),
        ];
        for (field, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return bad(field, format!("{v} is not a finite positive number"));
            }
        }
        self.feasibility.validate()
    }
}

/// A plan: the chosen stations, their predicted covariance of X, and the comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The chosen stations, in the order chosen.
    pub stations: Vec<Station>,
    /// The predicted covariance of X (left perturbation, rad and mm).
    pub covariance: nalgebra::Matrix6<f64>,
    /// The criterion of the plan: `log det` of the inverse covariance of X scaled by the
    /// tolerances.
    pub log_det: f64,
    /// The predicted covariances of the random plans of the same size.
    pub random_covariances: Vec<nalgebra::Matrix6<f64>>,
    /// Candidate draws tried, and the feasible candidates found.
    pub tried: usize,
    /// How many draws failed each check (IK included), by [`Infeasible::name`].
    pub rejected: Vec<(&'static str, usize)>,
    /// The joint table's infeasible rows, by id, and why.
    pub refused: Vec<(String, &'static str)>,
    /// The feasible candidates chosen from.
    pub feasible: usize,
}

/// Plan `options.stations` stations for `cell` (see the module documentation). Refuses bad
/// options and a cell without image size or square size (exit 2); fails as degenerate when too
/// few feasible candidates are found or the best plan cannot determine X.
pub fn plan(cell: &PlanCell, options: &PlanOptions) -> Result<Plan> {
    let found = feasible_candidates(cell, options)?;
    if found.stations.len() < options.stations {
        return Err(Error::degenerate(
            "the plan",
            format!(
                "only {} feasible stations found in {} {} ({}); {} wanted",
                found.stations.len(),
                found.tried,
                if options.from.is_some() {
                    "joint table rows"
                } else {
                    "draws"
                },
                candidates::rejection_text(&found.rejected),
                options.stations
            ),
        ));
    }
    let info = Information::new(&options.noise, options.tolerance_deg, options.tolerance_mm);
    let blocks: Vec<_> = found
        .stations
        .iter()
        .map(|s| info.station(cell, s))
        .collect::<Result<_>>()?;
    let choice = choose(&info, &blocks, options.stations)?;
    let random_covariances = design::random_plans(&blocks, options)?;
    Ok(Plan {
        stations: choice.indices.iter().map(|&i| found.stations[i].clone()).collect(),
        covariance: choice.covariance,
        log_det: choice.log_det,
        random_covariances,
        tried: found.tried,
        rejected: found.rejected,
        refused: found.refused,
        feasible: found.stations.len(),
    })
}

/// The feasible candidates [`plan`] chooses from (drawn, seeded by `options.seed`, or the
/// joint table's feasible rows), after checking the cell and the options.
pub fn feasible_candidates(cell: &PlanCell, options: &PlanOptions) -> Result<Candidates> {
    cell.validate()?;
    options.validate()?;
    if let Some(n) = &options.feasibility.near
        && n.joints.len() != cell.robot.dof()
    {
        let what = format!(
            "{} joint values for the start; {} has {}",
            n.joints.len(),
            cell.robot.name,
            cell.robot.dof()
        );
        return Err(InputError::new(what).item("feasibility.near").into());
    }
    match &options.from {
        Some(rows) => candidates::from_table(cell, options, rows),
        None => candidates::draw(cell, options),
    }
}

/// [`plan`] and its document ([`PlanOut`], lengths in `unit`, the robot and camera recorded
/// from `sources`): what `handeye plan` prints.
pub fn plan_document(
    cell: &PlanCell,
    options: &PlanOptions,
    sources: &PlanSources,
    unit: crate::io::LengthUnit,
) -> Result<PlanOut> {
    let p = plan(cell, options)?;
    PlanOut::new(cell, options, &p, sources, unit)
}
