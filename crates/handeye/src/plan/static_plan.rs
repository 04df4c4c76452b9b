//! Planning the static method (`plan --static`): which camera configurations (how many, which
//! views of the board) make the mean `flange_from_camera` most precise.
//!
//! **Prediction.** The static pipeline's own first-order model of eq. 4
//! ([`crate::project::stages::mean::configuration_error`]): in configuration `i`,
//! `ε_i = −Ad_{A_i⁻¹}·a_i + Ad_{A_i⁻¹}·b − Ad_T·c_i` with `A_i = tracker_from_flange`,
//! `T = flange_from_camera` (the cell's guess of X), and the mean's error `(1/N)·Σ ε_i`. What
//! averages out over configurations: each one's board pose `c_i` (its corners, σ
//! [`StaticNoise::corner_sigma_px`], covariance `σ²·(J_pᵀJ_p)⁻¹` at the candidate's view) and its
//! marker registration `a_i` (the markers of the paper preset, σ [`StaticNoise::marker_sigma_mm`]).
//! What does not: `b`, the world frame (the block's faces probed as the paper preset probes them,
//! σ [`StaticNoise::probe_sigma_mm`]) and the board's placement on the block; the flange frame
//! (probed in the reference configuration) and the reference markers. These set a floor
//! ([`StaticPlan::shared_covariance`]) that more configurations do not average out: the flange
//! frame's and the reference markers' share is the same for any set, the board's is moved into
//! the flange frame by each view (`Ad_{A_i⁻¹}`), so it depends on the views' directions but not
//! on how many there are. The intrinsics
//! are taken as exact (the camera file has no covariance): their shared error is not in it.
//!
//! The tracker's place does not change the prediction (the registration's covariance in the
//! flange frame depends only on the markers' layout), so the tracker frame is taken to be the
//! robot's base; the board lies on the block as in the paper preset (`world_from_board` is the
//! preset's, the block's faces around it).
//!
//! **Criterion.** `log det(D⁻¹·Σ·D⁻¹)` of the mean's 6×6 covariance `Σ` (left perturbation, flange
//! frame), `D = diag(tolerance_rad·I₃, tolerance_mm·I₃)`; its scalar σ is `exp(log det / 12)`
//! (the geometric mean of the σ along the principal axes, in tolerance units).
//!
//! **Search.** Greedy: each step adds the candidate that lowers the criterion most. With a
//! configuration count it stops there; without one it stops when a step lowers the scalar σ by
//! less than [`StaticPlanOptions::min_gain`] (that step is not kept), or at
//! [`StaticPlanOptions::max_configurations`]. Static configurations need no robot motion
//! between them beyond reaching each; one configuration already determines the result.
//! Eye-in-hand only (the static method's setup).

use nalgebra::{DMatrix, Matrix6, Vector6};

use crate::error::{Error, InputError, Result};
use crate::geometry::{Flange, Tracker};
use crate::measure::{
    BlockOptions, FitOptions, FlangeOptions, ProbedPoint, RegisterOptions, block_frame, flange_frame, register,
};
use crate::motion::Setup;
use crate::plan::design::{board_pose_covariance, random_subset};
use crate::plan::feasible::{Feasibility, Station};
use crate::plan::{PlanCell, PlanOptions, candidates};
use crate::project::stages::common::dm;
use crate::project::stages::mean::{ConfigurationErrors, SharedErrors, configuration_error};
use crate::sim::cell::{Cell, CellSpec, Preset, build};
use crate::sim::monte_carlo::RENDERED_CORNER_SIGMA_PX;
use crate::sim::{Gaussian, NoiseModel};
use crate::uncertainty::budget::{Linear, Sources};

/// The static method's errors the prediction assumes (defaults: the simulator's paper preset).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticNoise {
    /// σ of each corner coordinate, px (default 0.008, the rendered paper cell's).
    pub corner_sigma_px: f64,
    /// σ per coordinate of a marker centre measured by the tracker, mm (default 0.0425: marker
    /// 0.02 mm and the tracker's volumetric 0.065 mm RMS, `√(0.02² + 0.065²/3)`).
    pub marker_sigma_mm: f64,
    /// σ per coordinate of a probed point, mm (default 0.0625: probe 0.05 mm and the tracker,
    /// `√(0.05² + 0.065²/3)`).
    pub probe_sigma_mm: f64,
    /// σ of the board's placement on the block along its x and y axes, mm (default 0.03; the
    /// board lies flat on the face, so none along its normal).
    pub board_placement_sigma_mm: f64,
    /// σ of the board's rotation about its normal on the block, degrees (default 0.005; none
    /// about its x and y axes).
    pub board_placement_sigma_deg: f64,
}

impl Default for StaticNoise {
    fn default() -> Self {
        let n = NoiseModel::default();
        Self {
            corner_sigma_px: RENDERED_CORNER_SIGMA_PX,
            marker_sigma_mm: n.marker_point_sigma_mm(),
            probe_sigma_mm: n.probed_point_sigma_mm(),
            board_placement_sigma_mm: n.board_placement_sigma_mm,
            board_placement_sigma_deg: n.board_placement_sigma_deg,
        }
    }
}

/// What to plan.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticPlanOptions {
    /// Configurations wanted; `None`: as many as lower the σ by `min_gain` each.
    pub configurations: Option<usize>,
    /// Without a count: the smallest relative decrease of the scalar σ a configuration must
    /// bring to be added (default 0.05).
    pub min_gain: f64,
    /// Without a count: the most configurations (default 30).
    pub max_configurations: usize,
    /// The seed of the candidates and of the random sets.
    pub seed: u64,
    /// Feasible candidates to choose from (default 300; not with `from`).
    pub candidates: usize,
    /// The candidates: the rows of a joint table (ids, rad) instead of drawn views.
    pub from: Option<Vec<(String, Vec<f64>)>>,
    /// Random feasible sets of the same size to compare with (default 50).
    pub random_plans: usize,
    /// The limits of a feasible configuration.
    pub feasibility: Feasibility,
    /// The errors.
    pub noise: StaticNoise,
    /// The rotation tolerance that scales the criterion, degrees (default 0.1).
    pub tolerance_deg: f64,
    /// The translation tolerance that scales the criterion, mm (default 1).
    pub tolerance_mm: f64,
}

impl Default for StaticPlanOptions {
    fn default() -> Self {
        Self {
            configurations: None,
            min_gain: 0.05,
            max_configurations: 30,
            seed: 1,
            candidates: 300,
            from: None,
            random_plans: 50,
            feasibility: Feasibility::default(),
            noise: StaticNoise::default(),
            tolerance_deg: 0.1,
            tolerance_mm: 1.0,
        }
    }
}

impl StaticPlanOptions {
    /// Refuses a count of 0, a gain outside (0, 1), fewer candidates than configurations,
    /// non-positive or non-finite σ and tolerances (the board placement's σ may be 0), naming
    /// the field.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, what: String| Err(Error::from(InputError::new(what).item(field)));
        let (most, field) = match self.configurations {
            Some(k) => (k, "configurations"),
            None => (self.max_configurations, "max_configurations"),
        };
        if most == 0 {
            return bad(field, "0 configurations cannot determine X; plan at least 1".into());
        }
        if !(self.min_gain > 0.0 && self.min_gain < 1.0) {
            return bad("min_gain", format!("{} is not a fraction in (0, 1)", self.min_gain));
        }
        if self.from.is_none() && self.candidates < most {
            return bad(
                "candidates",
                format!("{} candidates for {most} configurations", self.candidates),
            );
        }
        let n = &self.noise;
        let positive = [
            ("noise.corner_sigma_px", n.corner_sigma_px),
            ("noise.marker_sigma_mm", n.marker_sigma_mm),
            ("noise.probe_sigma_mm", n.probe_sigma_mm),
            ("tolerance_deg", self.tolerance_deg),
            ("tolerance_mm", self.tolerance_mm),
        ];
        for (field, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return bad(field, format!("{v} is not a finite positive number"));
            }
        }
        let placement = [
            ("noise.board_placement_sigma_mm", n.board_placement_sigma_mm),
            ("noise.board_placement_sigma_deg", n.board_placement_sigma_deg),
        ];
        for (field, v) in placement {
            if !(v.is_finite() && v >= 0.0) {
                return bad(field, format!("{v} is not a finite σ ≥ 0"));
            }
        }
        self.feasibility.validate()
    }

    /// The options the candidates are drawn (or read) with.
    fn candidate_options(&self) -> PlanOptions {
        PlanOptions {
            seed: self.seed,
            candidates: self.candidates,
            from: self.from.clone(),
            feasibility: self.feasibility.clone(),
            ..PlanOptions::default()
        }
    }
}

/// A static plan: the chosen configurations, the predicted covariance of the mean, its shared
/// floor, and the comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticPlan {
    /// The chosen configurations, in the order chosen.
    pub stations: Vec<Station>,
    /// The predicted covariance of the mean `flange_from_camera` (left, flange frame, rad², mm²).
    pub covariance: Matrix6<f64>,
    /// The part of it from the errors every configuration shares (the floor: more
    /// configurations do not average it out).
    pub shared_covariance: Matrix6<f64>,
    /// The criterion `log det(D⁻¹·Σ·D⁻¹)` (lower is better).
    pub log_det: f64,
    /// The predicted covariance after each greedy step (1, 2, … configurations).
    pub steps: Vec<Matrix6<f64>>,
    /// Why the search stopped.
    pub stopped: String,
    /// The predicted covariances of random feasible sets of the same size.
    pub random_covariances: Vec<Matrix6<f64>>,
    /// Candidate draws tried, and the feasible candidates found.
    pub tried: usize,
    /// How many draws failed each check, by name.
    pub rejected: Vec<(&'static str, usize)>,
    /// The joint table's infeasible rows, by id, and why.
    pub refused: Vec<(String, &'static str)>,
    /// The feasible candidates chosen from.
    pub feasible: usize,
    /// The error sources taken as exact.
    pub omitted: Vec<String>,
}

/// The prediction's model: every candidate's first-order error over the sources.
///
/// The covariance of a set's mean is that of [`Linear::mean`] of its errors, computed from
/// sums: with own sources distinct per candidate, `Σ = (1/N²)·(Σ_i O_i + Σ_k G_k·Σ_k·G_kᵀ)`,
/// `O_i` candidate i's own covariance and `G_k = Σ_i J_ik` the summed Jacobians of shared source
/// `k`, so one more candidate costs a few 6×6 products.
#[derive(Debug, Clone)]
pub struct StaticModel {
    /// The sources; the first `shared` of them are shared by every configuration.
    pub sources: Sources,
    /// How many of the sources are shared.
    pub shared: usize,
    /// One error per candidate.
    pub errors: Vec<Linear>,
    /// `D` of the criterion.
    pub scale: Vector6<f64>,
    /// The sources taken as exact.
    pub omitted: Vec<String>,
    /// `O_i`, each candidate's own sources' covariance.
    own: Vec<Matrix6<f64>>,
    /// `J_ik`, each candidate's Jacobian of each shared source (zero where it does not enter).
    jacobians: Vec<Vec<Matrix6<f64>>>,
    /// `Σ_k` of the shared sources.
    shared_covariances: Vec<Matrix6<f64>>,
}

/// The sums over a set of candidates that give its mean's covariance.
#[derive(Debug, Clone)]
struct Sums {
    n: usize,
    own: Matrix6<f64>,
    jacobians: Vec<Matrix6<f64>>,
}

/// A 6×6 `DMatrix` as a `Matrix6` (every source here is 6-dimensional).
fn m6(m: &DMatrix<f64>) -> Matrix6<f64> {
    debug_assert_eq!(m.shape(), (6, 6));
    Matrix6::from_iterator(m.iter().copied())
}

impl StaticModel {
    /// The model of `stations` in `cell` with `noise` (module documentation). Fails as
    /// degenerate when a candidate's board pose cannot be determined or the preset's probing
    /// cannot be fitted.
    pub fn new(cell: &PlanCell, stations: &[Station], noise: &StaticNoise, tolerances: (f64, f64)) -> Result<Self> {
        let (mut shared, marker_cov) = shared_errors(cell, noise)?;
        let n_shared = shared.sources.len();
        let mut omitted = vec!["the camera intrinsics (a camera file has no covariance)".to_string()];
        let errors = stations
            .iter()
            .enumerate()
            .map(|(k, s)| {
                let ad = s.base_from_flange.adjoint();
                let reg = ad * marker_cov * ad.transpose();
                let pose = board_pose_covariance(cell, s, noise.corner_sigma_px)?;
                let name = format!("candidate {}", k + 1);
                let c = ConfigurationErrors {
                    name: &name,
                    tracker_from_flange: &s.base_from_flange,
                    flange_from_camera: &cell.hand_eye,
                    registration_covariance: Some(&reg),
                    board_pose_covariance: Some(&pose),
                    intrinsics_sensitivity: None,
                };
                Ok(configuration_error(&mut shared, &c, &mut omitted))
            })
            .collect::<Result<Vec<_>>>()?;
        let sources = shared.sources;
        let own = errors
            .iter()
            .map(|e| {
                e.contributions(&sources)
                    .into_iter()
                    .filter(|(k, _)| *k >= n_shared)
                    .map(|(_, c)| c)
                    .sum()
            })
            .collect();
        let jacobians = errors
            .iter()
            .map(|e| {
                (0..n_shared)
                    .map(|k| e.jacobian(k).map_or_else(Matrix6::zeros, m6))
                    .collect()
            })
            .collect();
        let shared_covariances = (0..n_shared).map(|k| m6(sources.covariance(k))).collect();
        let (r, t) = (tolerances.0.to_radians(), tolerances.1);
        Ok(Self {
            sources,
            shared: n_shared,
            errors,
            scale: Vector6::new(r, r, r, t, t, t),
            omitted,
            own,
            jacobians,
            shared_covariances,
        })
    }

    /// The predicted covariance of the mean over the candidates `chosen` (distinct indices).
    pub fn covariance(&self, chosen: &[usize]) -> Matrix6<f64> {
        self.covariance_of(&self.sums(chosen), None)
    }

    /// The part of [`Self::covariance`] from the shared sources.
    pub fn shared_covariance(&self, chosen: &[usize]) -> Matrix6<f64> {
        let s = self.sums(chosen);
        self.shared_of(&s.jacobians, None) / (s.n.max(1) as f64).powi(2)
    }

    /// The criterion `log det(D⁻¹·Σ·D⁻¹)`, `None` when `Σ` is not positive definite.
    pub fn log_det(&self, covariance: &Matrix6<f64>) -> Option<f64> {
        let mut s = *covariance;
        for r in 0..6 {
            for c in 0..6 {
                s[(r, c)] /= self.scale[r] * self.scale[c];
            }
        }
        let l = s.cholesky()?;
        Some(l.l().diagonal().iter().map(|v| 2.0 * v.ln()).sum())
    }

    fn sums(&self, chosen: &[usize]) -> Sums {
        let mut s = Sums {
            n: 0,
            own: Matrix6::zeros(),
            jacobians: vec![Matrix6::zeros(); self.shared],
        };
        for &i in chosen {
            self.add(&mut s, i);
        }
        s
    }

    fn add(&self, s: &mut Sums, i: usize) {
        s.n += 1;
        s.own += self.own[i];
        for (g, j) in s.jacobians.iter_mut().zip(&self.jacobians[i]) {
            *g += j;
        }
    }

    /// `Σ_k G_k·Σ_k·G_kᵀ` of summed Jacobians `g`, with candidate `extra`'s added.
    fn shared_of(&self, g: &[Matrix6<f64>], extra: Option<usize>) -> Matrix6<f64> {
        (0..self.shared)
            .map(|k| {
                let gk = match extra {
                    Some(i) => g[k] + self.jacobians[i][k],
                    None => g[k],
                };
                gk * self.shared_covariances[k] * gk.transpose()
            })
            .sum()
    }

    /// The covariance of the mean of the set summed in `s`, with candidate `extra` added.
    fn covariance_of(&self, s: &Sums, extra: Option<usize>) -> Matrix6<f64> {
        let n = s.n + usize::from(extra.is_some());
        let own = s.own + extra.map_or_else(Matrix6::zeros, |i| self.own[i]);
        let c = (own + self.shared_of(&s.jacobians, extra)) / (n.max(1) as f64).powi(2);
        (c + c.transpose()) / 2.0
    }
}

/// The scalar σ of a criterion value: `exp(log det / 12)`, in tolerance units.
pub fn scalar_sigma(log_det: f64) -> f64 {
    (log_det / 12.0).exp()
}

/// The shared sources (world frame, board placement, flange frame, reference markers), in the
/// tracker frame taken as the base, and the marker registration's covariance in the flange
/// frame. The world and flange frames' covariances are those of fits to the paper preset's
/// probe points (seed 1) with the known σ `noise.probe_sigma_mm`.
fn shared_errors(cell: &PlanCell, noise: &StaticNoise) -> Result<(SharedErrors, Matrix6<f64>)> {
    let spec = CellSpec::preset(Preset::Paper)?;
    let sim = build(&spec, 1)?;
    let fit = FitOptions {
        sigma: Some(noise.probe_sigma_mm),
        ..FitOptions::default()
    };
    let world = world_covariance(&sim, &fit)?;
    let flange = flange_covariance(&sim, &fit)?;
    let markers = marker_covariance(&spec, noise.marker_sigma_mm)?;
    let mut sources = Sources::new();
    // b = Ad_Y·(Ad_{B_sim⁻¹}·δ_world + ρ): the preset's errors moved to the board, then to Y.
    let b_sim = spec.tracker_from_world * spec.world_from_board_nominal;
    let ad_y = cell.target.adjoint();
    let k = sources.add("world frame (block faces)", dm(&world));
    let mut b = Linear::of(k, dm(&(ad_y * b_sim.inverse().adjoint())));
    let (r, t) = (
        noise.board_placement_sigma_deg.to_radians(),
        noise.board_placement_sigma_mm,
    );
    // ρ in the board frame, as the simulator draws it and the project's placement_sigma says
    // it: a rotation about the board's normal z and a shift along its x and y.
    let placement = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![0.0, 0.0, r * r, t * t, t * t, 0.0]));
    let k = sources.add("board placement on the block", placement);
    b = b.plus(&Linear::of(k, dm(&ad_y)));
    let f = sources.add("flange frame (probed face, cylinder, pin)", dm(&flange));
    let m = sources.add("flange markers of the reference configuration", dm(&markers));
    Ok((
        SharedErrors {
            sources,
            board: b,
            flange: vec![f, m],
            intrinsics: None,
        },
        markers,
    ))
}

/// The named probe points of a simulated set.
fn points_named(points: &[(String, nalgebra::Point3<f64>)], name: &str) -> Vec<nalgebra::Point3<f64>> {
    points.iter().filter(|(n, _)| n == name).map(|(_, p)| *p).collect()
}

/// The world frame's covariance (tracker frame, left) from the preset's block probing.
fn world_covariance(sim: &Cell, fit: &FitOptions) -> Result<Matrix6<f64>> {
    let p = &sim.block_probe.points;
    let frame = block_frame(
        &points_named(p, "primary"),
        &points_named(p, "secondary"),
        &points_named(p, "tertiary"),
        &BlockOptions {
            fit: fit.clone(),
            ..BlockOptions::default()
        },
    )?;
    frame
        .covariance
        .ok_or_else(|| Error::degenerate("the static plan", "the block's frame has no covariance"))
}

/// The flange frame's covariance (flange frame, left) from the preset's flange probing.
fn flange_covariance(sim: &Cell, fit: &FitOptions) -> Result<Matrix6<f64>> {
    let p = &sim.flange_probe.points;
    let frame = flange_frame(
        &points_named(p, "face"),
        &points_named(p, "cylinder"),
        &points_named(p, "pin"),
        &FlangeOptions {
            fit: fit.clone(),
            ..FlangeOptions::default()
        },
    )?;
    let c = frame
        .covariance
        .ok_or_else(|| Error::degenerate("the static plan", "the flange frame has no covariance"))?;
    let ad = frame.tracker_from_flange.inverse().se3().adjoint();
    Ok(ad * c * ad.transpose())
}

/// The covariance (flange frame, left) of registering the preset's flange markers measured with
/// σ per coordinate.
fn marker_covariance(spec: &CellSpec, sigma: f64) -> Result<Matrix6<f64>> {
    let points: Vec<ProbedPoint> = spec
        .markers_in_flange
        .iter()
        .enumerate()
        .map(|(i, (id, p))| ProbedPoint {
            position: *p,
            id: Some(id.clone()),
            label: None,
            line: i + 1,
        })
        .collect();
    let options = RegisterOptions {
        sigma: Some(sigma),
        ..RegisterOptions::default()
    };
    Ok(register::<Tracker, Flange>(&points, &points, &options)?
        .transform
        .covariance)
}

/// The greedy choice (module documentation): the chosen indices, the covariance after each
/// step, and why it stopped.
fn choose(model: &StaticModel, options: &StaticPlanOptions) -> Result<(Vec<usize>, Vec<Matrix6<f64>>, String)> {
    let n = model.errors.len();
    let most = options.configurations.unwrap_or(options.max_configurations).min(n);
    let (mut chosen, mut steps) = (Vec::new(), Vec::new());
    let mut sums = model.sums(&[]);
    let mut last: Option<f64> = None;
    while chosen.len() < most {
        let best = (0..n)
            .filter(|i| !chosen.contains(i))
            .filter_map(|i| {
                let c = model.covariance_of(&sums, Some(i));
                model.log_det(&c).map(|v| (i, v, c))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1));
        let Some((i, v, c)) = best else {
            return Err(Error::degenerate(
                "the static plan",
                "no candidate gives a positive definite covariance (every error source is zero?)",
            ));
        };
        if options.configurations.is_none()
            && let Some(prev) = last
            && 1.0 - scalar_sigma(v) / scalar_sigma(prev) < options.min_gain
        {
            let why = format!(
                "configuration {} would lower the σ by less than {} %",
                chosen.len() + 1,
                options.min_gain * 100.0
            );
            return Ok((chosen, steps, why));
        }
        chosen.push(i);
        model.add(&mut sums, i);
        steps.push(c);
        last = Some(v);
    }
    let why = match options.configurations {
        Some(k) if k <= n => format!("{k} configurations asked for"),
        _ if most == n => format!("every one of the {n} candidates chosen"),
        _ => format!("the most configurations, {most}"),
    };
    Ok((chosen, steps, why))
}

/// The predicted covariances of `options.random_plans` random sets of `k` distinct candidates
/// (seeded by `options.seed`).
fn random_sets(model: &StaticModel, k: usize, options: &StaticPlanOptions) -> Vec<Matrix6<f64>> {
    let mut g = Gaussian::stream(options.seed, 1);
    (0..options.random_plans)
        .map(|_| model.covariance(&random_subset(&mut g, model.errors.len(), k)))
        .collect()
}

/// Plan the static method's configurations for `cell` (module documentation). Refuses bad
/// options, an eye-to-hand cell, a camera without image size or a board without square size
/// (exit 2); fails as degenerate when no feasible candidate is found.
pub fn plan_static(cell: &PlanCell, options: &StaticPlanOptions) -> Result<StaticPlan> {
    if cell.setup != Setup::EyeInHand {
        return Err(
            InputError::new("the static method plans a camera on the flange (eye_in_hand)")
                .item("setup")
                .help("use --setup eye_in_hand, or plan AX=XB stations without --static")
                .into(),
        );
    }
    cell.validate()?;
    options.validate()?;
    let po = options.candidate_options();
    let found = match &options.from {
        Some(rows) => candidates::from_table(cell, &po, rows)?,
        None => candidates::draw(cell, &po)?,
    };
    let wanted = options.configurations.unwrap_or(1);
    if found.stations.len() < wanted {
        return Err(Error::degenerate(
            "the static plan",
            format!(
                "only {} feasible configurations found in {} tries ({}); {wanted} wanted",
                found.stations.len(),
                found.tried,
                candidates::rejection_text(&found.rejected)
            ),
        ));
    }
    let model = StaticModel::new(
        cell,
        &found.stations,
        &options.noise,
        (options.tolerance_deg, options.tolerance_mm),
    )?;
    let (chosen, steps, stopped) = choose(&model, options)?;
    let covariance = model.covariance(&chosen);
    Ok(StaticPlan {
        stations: chosen.iter().map(|&i| found.stations[i].clone()).collect(),
        log_det: model.log_det(&covariance).unwrap_or(f64::NEG_INFINITY),
        shared_covariance: model.shared_covariance(&chosen),
        covariance,
        steps,
        stopped,
        random_covariances: random_sets(&model, chosen.len(), options),
        tried: found.tried,
        rejected: found.rejected,
        refused: found.refused,
        feasible: found.stations.len(),
        omitted: model.omitted,
    })
}
