//! What `plan --static` prints: the static plan's document ([`StaticPlanOut`], its `--json`).

use std::path::{Path, PathBuf};

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::io::finite::check_finite_document;
use crate::io::output::TransformOut;
use crate::io::units::LengthUnit;
use crate::io::{OutputSet, checked_value};
use crate::plan::PlanCell;
use crate::plan::output::{
    CandidatesOut, PlanSources, PlannedStationOut, RandomPlansOut, SigmaOut, robot_reference, stations_csv,
};
use crate::plan::static_plan::{StaticPlan, StaticPlanOptions, scalar_sigma};
use crate::sim::write::json_pretty;

/// The criterion's description in [`StaticPlanOut::criterion`].
pub const STATIC_CRITERION: &str = "log det of the predicted covariance of the mean flange_from_camera, rotation and \
                                    translation in units of their tolerances (lower is better); greedy choice";

/// The predicted σ with a given number of configurations (the greedy steps).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StepOut {
    /// The first `configurations` chosen.
    pub configurations: usize,
    /// Their predicted σ of the mean.
    pub sigma: SigmaOut,
}

/// The errors the static prediction assumed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StaticNoiseOut {
    /// σ of each corner coordinate, px.
    pub corner_sigma_px: f64,
    /// σ per coordinate of a tracked marker centre, mm.
    pub marker_sigma_mm: f64,
    /// σ per coordinate of a probed point, mm.
    pub probe_sigma_mm: f64,
    /// σ of the board's placement on the block, mm.
    pub board_placement_sigma_mm: f64,
    /// σ of the board's rotation on the block, degrees.
    pub board_placement_sigma_deg: f64,
    /// Error sources taken as exact.
    pub omitted: Vec<String>,
}

/// What the static plan was made for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StaticInputsOut {
    /// The robot: a built-in name, or the model file's absolute path.
    pub robot: String,
    /// The camera file's absolute path.
    pub camera: String,
    /// The board spec.
    pub board: String,
    /// The guess of `flange_from_camera` given.
    pub hand_eye: TransformOut,
    /// The guess of `base_from_target` given.
    pub target: TransformOut,
    /// The errors.
    pub noise: StaticNoiseOut,
}

/// The static plan (`handeye plan --static --json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StaticPlanOut {
    /// `static`.
    pub method: String,
    /// The robot model's name.
    pub robot: String,
    /// The length unit of the translations and distances.
    pub units: LengthUnit,
    /// The seed.
    pub seed: u64,
    /// The criterion minimized.
    pub criterion: String,
    /// Its value for the plan.
    pub log_det: f64,
    /// Its scalar σ, `exp(log_det / 12)`, in tolerance units.
    pub scalar_sigma: f64,
    /// The tolerances that scale it: rotation, degrees.
    pub tolerance_deg: f64,
    /// Translation, mm.
    pub tolerance_mm: f64,
    /// Why the choice stopped at this many configurations.
    pub stopped: String,
    /// The configurations, in the order chosen (ids `s01`, …).
    pub configurations: Vec<PlannedStationOut>,
    /// The predicted σ of the mean `flange_from_camera` (flange frame).
    pub predicted_sigma: SigmaOut,
    /// The part of it from the errors all configurations share (world frame, board placement,
    /// flange frame, reference markers): a floor that more configurations do not average out
    /// (it depends on the views' directions, not on their number).
    pub shared_floor: SigmaOut,
    /// The predicted σ after each greedy step.
    pub steps: Vec<StepOut>,
    /// The comparison with random feasible sets of the same size.
    pub random_plans: RandomPlansOut,
    /// The candidates.
    pub candidates: CandidatesOut,
    /// What the plan was made for.
    pub inputs: StaticInputsOut,
}

impl StaticPlanOut {
    /// The document of `plan` for `cell` (robot and camera from `sources`), lengths in `unit`;
    /// checked finite.
    pub fn new(
        cell: &PlanCell,
        options: &StaticPlanOptions,
        plan: &StaticPlan,
        sources: &PlanSources,
        unit: LengthUnit,
    ) -> Result<Self> {
        let x = cell.hand_eye;
        let sigma = |c| SigmaOut::new(c, &x, unit);
        let predicted = sigma(&plan.covariance);
        let random: Vec<SigmaOut> = plan.random_covariances.iter().map(sigma).collect();
        let n = &options.noise;
        let out = Self {
            method: "static".into(),
            robot: cell.robot.name.clone(),
            units: unit,
            seed: options.seed,
            criterion: STATIC_CRITERION.into(),
            log_det: plan.log_det,
            scalar_sigma: scalar_sigma(plan.log_det),
            tolerance_deg: options.tolerance_deg,
            tolerance_mm: options.tolerance_mm,
            stopped: plan.stopped.clone(),
            configurations: plan
                .stations
                .iter()
                .enumerate()
                .map(|(k, s)| PlannedStationOut::new(k, s, unit))
                .collect::<Result<_>>()?,
            random_plans: RandomPlansOut::new(&random, &predicted),
            predicted_sigma: predicted,
            shared_floor: sigma(&plan.shared_covariance),
            steps: plan
                .steps
                .iter()
                .enumerate()
                .map(|(k, c)| StepOut {
                    configurations: k + 1,
                    sigma: sigma(c),
                })
                .collect(),
            candidates: CandidatesOut::new(
                options.from.is_some(),
                plan.tried,
                plan.feasible,
                &plan.rejected,
                &plan.refused,
            ),
            inputs: StaticInputsOut {
                robot: robot_reference(sources.robot),
                camera: std::path::absolute(sources.camera)
                    .unwrap_or_else(|_| sources.camera.to_path_buf())
                    .display()
                    .to_string(),
                board: cell.board.to_string(),
                hand_eye: TransformOut::new("flange", "camera", &cell.hand_eye, unit)?,
                target: TransformOut::new("base", "target", &cell.target, unit)?,
                noise: StaticNoiseOut {
                    corner_sigma_px: n.corner_sigma_px,
                    marker_sigma_mm: n.marker_sigma_mm,
                    probe_sigma_mm: n.probe_sigma_mm,
                    board_placement_sigma_mm: n.board_placement_sigma_mm,
                    board_placement_sigma_deg: n.board_placement_sigma_deg,
                    omitted: plan.omitted.clone(),
                },
            },
        };
        check_finite_document(&out)?;
        Ok(out)
    }
}

/// [`crate::plan::plan_static`] and its document: what `handeye plan --static` prints.
pub fn static_plan_document(
    cell: &PlanCell,
    options: &StaticPlanOptions,
    sources: &PlanSources,
    unit: LengthUnit,
) -> Result<StaticPlanOut> {
    let p = crate::plan::plan_static(cell, options)?;
    StaticPlanOut::new(cell, options, &p, sources, unit)
}

/// The files of a static plan in `dir`: `static_plan.json` ([`StaticPlanOut`]) and
/// `joints.csv` (the configurations' ids and joints in degrees, as
/// [`crate::plan::output::joint_table_csv`] writes a plan's), both written or neither, none over
/// an input.
pub fn static_plan_files(dir: &Path, out: &StaticPlanOut, inputs: &[&Path]) -> Result<Vec<PathBuf>> {
    let mut set = OutputSet::new();
    set.folder(dir);
    set.add(dir.join("static_plan.json"), json_pretty(&checked_value(out)?));
    set.add(dir.join("joints.csv"), stations_csv(&out.configurations));
    for input in inputs {
        set.protect(*input);
    }
    set.commit()
}
