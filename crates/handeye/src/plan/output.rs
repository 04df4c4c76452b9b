//! What `plan` writes: the plan's document ([`PlanOut`], its `--json`), a pose-pairs skeleton
//! with the joints of every station (for `axxb` once the images are taken) and a joint table a
//! robot program can read (CSV, ids and degrees).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::Matrix6;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::geometry::{Base, Flange, Frame};
use crate::io::finite::check_finite_document;
use crate::io::output::{TransformOut, list3};
use crate::io::units::LengthUnit;
use crate::io::{OutputSet, checked_value};
use crate::plan::{Plan, PlanCell, PlanOptions};
use crate::sim::write::json_pretty;
use crate::stats::median;
use crate::uncertainty::frame_sigmas;

/// The predicted standard deviations of X.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SigmaOut {
    /// Per axis of X's parent frame, degrees.
    pub rotation_deg: [f64; 3],
    /// Per axis of X's parent frame (`units`).
    pub translation: [f64; 3],
    /// The root sum of squares of the three rotation σ, degrees.
    pub rotation_total_deg: f64,
    /// The root sum of squares of the three translation σ (`units`).
    pub translation_total: f64,
}

impl SigmaOut {
    /// The σ of a covariance of X (left perturbation, rad and mm) at X, in `unit`.
    pub fn new(covariance: &Matrix6<f64>, x: &crate::geometry::Se3, unit: LengthUnit) -> Self {
        let (r, t) = frame_sigmas(covariance, x);
        let t = t / unit.in_mm();
        Self {
            rotation_deg: list3(&r.map(f64::to_degrees)),
            translation: list3(&t),
            rotation_total_deg: r.norm().to_degrees(),
            translation_total: t.norm(),
        }
    }
}

/// One planned station.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlannedStationOut {
    /// Its id (`s01`, `s02`, …), in the order of the plan.
    pub id: String,
    /// The joint values, degrees.
    pub joints: Vec<f64>,
    /// The id of the joint table's row it is (with `--from`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub row: Option<String>,
    /// The flange pose by forward kinematics.
    pub base_from_flange: TransformOut,
    /// The board pose the camera should see there.
    pub camera_from_target: TransformOut,
    /// Camera–board distance (to the board's centre, `units`).
    pub distance: f64,
    /// Tilt of the board to the line of sight, degrees.
    pub tilt_deg: f64,
    /// Board corners in the image.
    pub corners: usize,
}

/// The random plans of the same size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RandomPlansOut {
    /// Random plans that determine X (of those drawn).
    pub plans: usize,
    /// The median over them of the total rotation σ, degrees.
    pub median_rotation_total_deg: f64,
    /// The median over them of the total translation σ (`units`).
    pub median_translation_total: f64,
    /// Random plans whose total rotation σ is larger than the plan's.
    pub worse_in_rotation: usize,
    /// Random plans whose total translation σ is larger than the plan's.
    pub worse_in_translation: usize,
}

/// A joint table's row that is not a feasible station.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RefusedRowOut {
    /// The row's id.
    pub id: String,
    /// Why it is not feasible.
    pub reason: String,
}

/// The candidates the plan was chosen from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CandidatesOut {
    /// `drawn views` or `joint table`.
    pub source: String,
    /// Views drawn, or the joint table's rows.
    pub tried: usize,
    /// Feasible candidates found.
    pub feasible: usize,
    /// Draws (or rows) rejected, by reason.
    pub rejected: BTreeMap<String, usize>,
    /// The joint table's infeasible rows, by id, in the table's order.
    pub refused_rows: Vec<RefusedRowOut>,
}

/// What the plan was made for, so that `simulate --plan` can rehearse it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlanInputsOut {
    /// The robot: a built-in name, or the model file's absolute path.
    pub robot: String,
    /// The camera file's absolute path.
    pub camera: String,
    /// The board spec.
    pub board: String,
    /// The guess of X given: `flange_from_camera` (eye-in-hand) or `base_from_camera`.
    pub hand_eye: TransformOut,
    /// The guess of Y given: `base_from_target` (eye-in-hand) or `flange_from_target`.
    pub target: TransformOut,
    /// σ of each corner coordinate the prediction assumes, px.
    pub corner_sigma_px: f64,
    /// σ of each joint reading the prediction assumes, degrees.
    pub joint_sigma_deg: f64,
}

/// Where a plan's robot and camera came from (recorded in [`PlanInputsOut`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanSources<'a> {
    /// The robot as given: a built-in name or a model file.
    pub robot: &'a str,
    /// The camera file.
    pub camera: &'a Path,
}

impl PlanInputsOut {
    /// The record of `cell` planned with `noise`, from `sources`; lengths in `unit`.
    pub fn new(
        cell: &PlanCell,
        noise: &crate::plan::PlanNoise,
        sources: &PlanSources,
        unit: LengthUnit,
    ) -> Result<Self> {
        let (xp, xc) = cell.setup.x_frames();
        let (yp, yc) = cell.setup.y_frames();
        Ok(Self {
            robot: robot_reference(sources.robot),
            camera: absolute_text(sources.camera),
            board: cell.board.to_string(),
            hand_eye: TransformOut::new(xp, xc, &cell.hand_eye, unit)?,
            target: TransformOut::new(yp, yc, &cell.target, unit)?,
            corner_sigma_px: noise.corner_sigma_px,
            joint_sigma_deg: noise.joint_sigma_deg,
        })
    }
}

/// A robot as a file may name it: a built-in name as given, a model file as an absolute path.
pub fn robot_reference(robot: &str) -> String {
    match crate::robot::builtin(robot) {
        Some(_) => robot.to_string(),
        None => absolute_text(Path::new(robot)),
    }
}

fn absolute_text(path: &Path) -> String {
    std::path::absolute(path).map_or_else(|_| path.display().to_string(), |p| p.display().to_string())
}

/// The plan (`handeye plan --json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlanOut {
    /// `eye_in_hand` or `eye_to_hand`.
    pub setup: String,
    /// The robot model's name.
    pub robot: String,
    /// The length unit of the translations and distances.
    pub units: LengthUnit,
    /// The seed.
    pub seed: u64,
    /// The criterion maximized.
    pub criterion: String,
    /// Its value for the plan: log det of the inverse covariance of X in tolerance units.
    pub log_det: f64,
    /// The tolerances that scale it: rotation, degrees.
    pub tolerance_deg: f64,
    /// Translation, mm.
    pub tolerance_mm: f64,
    /// The stations, in the order chosen.
    pub stations: Vec<PlannedStationOut>,
    /// The plan's predicted σ of X (independent per-station errors only).
    pub predicted_sigma: SigmaOut,
    /// The comparison with random feasible plans of the same size.
    pub random_plans: RandomPlansOut,
    /// The candidates.
    pub candidates: CandidatesOut,
    /// What the plan was made for.
    pub inputs: PlanInputsOut,
}

/// The criterion's description in [`PlanOut::criterion`].
pub const CRITERION: &str = "D-optimal: log det of the inverse predicted covariance of X, rotation and translation \
                             in units of their tolerances; greedy choice, then exchanges";

impl PlanOut {
    /// The document of `plan` for `cell` (its robot and camera from `sources`) and `options`,
    /// lengths in `unit`; checked finite.
    pub fn new(
        cell: &PlanCell,
        options: &PlanOptions,
        plan: &Plan,
        sources: &PlanSources,
        unit: LengthUnit,
    ) -> Result<Self> {
        let x = cell.hand_eye;
        let stations = plan
            .stations
            .iter()
            .enumerate()
            .map(|(k, s)| PlannedStationOut::new(k, s, unit))
            .collect::<Result<Vec<_>>>()?;
        let predicted = SigmaOut::new(&plan.covariance, &x, unit);
        let random: Vec<SigmaOut> = plan
            .random_covariances
            .iter()
            .map(|c| SigmaOut::new(c, &x, unit))
            .collect();
        let out = PlanOut {
            setup: cell.setup.name().to_string(),
            robot: cell.robot.name.clone(),
            units: unit,
            seed: options.seed,
            criterion: CRITERION.to_string(),
            log_det: plan.log_det,
            tolerance_deg: options.tolerance_deg,
            tolerance_mm: options.tolerance_mm,
            random_plans: RandomPlansOut::new(&random, &predicted),
            predicted_sigma: predicted,
            stations,
            candidates: CandidatesOut::new(
                options.from.is_some(),
                plan.tried,
                plan.feasible,
                &plan.rejected,
                &plan.refused,
            ),
            inputs: PlanInputsOut::new(cell, &options.noise, sources, unit)?,
        };
        check_finite_document(&out)?;
        Ok(out)
    }
}

impl PlannedStationOut {
    /// The station at position `k` (0-based) of a plan, lengths in `unit`.
    pub fn new(k: usize, s: &crate::plan::Station, unit: LengthUnit) -> Result<Self> {
        Ok(Self {
            id: station_id(k),
            joints: s.joints.iter().map(|q| q.to_degrees()).collect(),
            row: s.row.clone(),
            base_from_flange: TransformOut::new(Base::NAME, Flange::NAME, &s.base_from_flange, unit)?,
            camera_from_target: TransformOut::new("camera", "target", &s.camera_from_target, unit)?,
            distance: s.distance_mm / unit.in_mm(),
            tilt_deg: s.tilt.to_degrees(),
            corners: s.corners.len(),
        })
    }
}

impl RandomPlansOut {
    /// The comparison of a plan's σ `predicted` with the random plans' σ.
    pub fn new(random: &[SigmaOut], predicted: &SigmaOut) -> Self {
        let rot: Vec<f64> = random.iter().map(|s| s.rotation_total_deg).collect();
        let tr: Vec<f64> = random.iter().map(|s| s.translation_total).collect();
        Self {
            plans: random.len(),
            median_rotation_total_deg: if rot.is_empty() { 0.0 } else { median(&rot) },
            median_translation_total: if tr.is_empty() { 0.0 } else { median(&tr) },
            worse_in_rotation: rot.iter().filter(|v| **v > predicted.rotation_total_deg).count(),
            worse_in_translation: tr.iter().filter(|v| **v > predicted.translation_total).count(),
        }
    }
}

impl CandidatesOut {
    /// The record of the candidates: from a joint table or drawn, with the counts.
    pub fn new(
        from_table: bool,
        tried: usize,
        feasible: usize,
        rejected: &[(&'static str, usize)],
        refused: &[(String, &'static str)],
    ) -> Self {
        Self {
            source: if from_table { "joint table" } else { "drawn views" }.to_string(),
            tried,
            feasible,
            rejected: rejected.iter().map(|(r, n)| (r.to_string(), *n)).collect(),
            refused_rows: refused
                .iter()
                .map(|(id, why)| RefusedRowOut {
                    id: id.clone(),
                    reason: why.to_string(),
                })
                .collect(),
        }
    }
}

/// The id of the station at position `k` (0-based) of a plan: `s01`, `s02`, ….
pub fn station_id(k: usize) -> String {
    format!("s{:02}", k + 1)
}

/// One pair of the skeleton.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SkeletonPair {
    /// The station's id.
    pub id: String,
    /// Its joints, degrees.
    pub joints: Vec<f64>,
    /// The image to take there, relative to the pairs file.
    pub image: String,
}

/// A pose-pairs file without the camera side: fill each pair's `camera_from_target` (from
/// `handeye board-pose` of its image) before `handeye axxb` reads it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PairsSkeleton {
    /// What is missing.
    pub comment: String,
    /// `eye_in_hand` or `eye_to_hand`.
    pub setup: String,
    /// The robot, as given to `plan` (a built-in name or a model file).
    pub robot: String,
    /// `deg`.
    pub joint_units: String,
    /// One pair per station.
    pub pairs: Vec<SkeletonPair>,
}

/// The skeleton of a plan's pose-pairs file; `robot` is a built-in name, written as given, or a
/// model file, written as an absolute path (the pairs file resolves relative paths from its
/// own folder).
pub fn pairs_skeleton(out: &PlanOut, robot: &str) -> PairsSkeleton {
    let robot = robot_reference(robot);
    PairsSkeleton {
        comment: "planned by handeye plan: take each station's image, then add its camera_from_target \
                  (handeye board-pose) before handeye axxb"
            .to_string(),
        setup: out.setup.clone(),
        robot,
        joint_units: "deg".to_string(),
        pairs: out
            .stations
            .iter()
            .map(|s| SkeletonPair {
                id: s.id.clone(),
                joints: s.joints.clone(),
                image: format!("{}.png", s.id),
            })
            .collect(),
    }
}

/// The joint table: a header `id,j1,…,jn`, then one line per station in degrees.
pub fn joint_table_csv(out: &PlanOut) -> String {
    stations_csv(&out.stations)
}

/// The joint table of planned stations (or configurations): a header `id,j1,…,jn`, then one
/// line per station in degrees (the format `plan --from` and `simulate` read).
pub fn stations_csv(stations: &[PlannedStationOut]) -> String {
    let n = stations.first().map_or(0, |s| s.joints.len());
    let mut text = String::from("id");
    for k in 1..=n {
        text.push_str(&format!(",j{k}"));
    }
    text.push('\n');
    for s in stations {
        text.push_str(&s.id);
        for q in &s.joints {
            text.push_str(&format!(",{q:.6}"));
        }
        text.push('\n');
    }
    text
}

/// The files of a plan in `dir`: `plan.json` ([`PlanOut`]), `pairs.json` ([`pairs_skeleton`])
/// and `joints.csv` ([`joint_table_csv`]), all written or none, none over an input.
pub fn plan_files(dir: &Path, out: &PlanOut, robot: &str, inputs: &[&Path]) -> Result<Vec<PathBuf>> {
    let mut set = OutputSet::new();
    set.folder(dir);
    set.add(dir.join("plan.json"), json_pretty(&checked_value(out)?));
    set.add(
        dir.join("pairs.json"),
        json_pretty(&checked_value(&pairs_skeleton(out, robot))?),
    );
    set.add(dir.join("joints.csv"), joint_table_csv(out));
    for input in inputs {
        set.protect(*input);
    }
    set.commit()
}
