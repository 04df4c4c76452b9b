//! The motion-based workflow, the same for a library user as for `handeye axxb`/`axyb`/`verify`
//! and the project pipeline: [`calibrate_axxb`], [`calibrate_axyb`], [`verify_axxb`].
//!
//! 1. The checks on all pairs ([`check_motions`]): refuse motion that cannot determine X.
//! 2. Outlier rejection by consensus ([`robust_inliers`]) when
//!    [`CalibrateOptions::reject_outliers`] is set (the default) and there are at least
//!    [`MIN_PAIRS_FOR_REJECTION`] pairs; the rejected pairs are reported with their residuals
//!    against the result. A consensus that would reject more than 40 % of the pairs is not
//!    outlier rejection but data that disagree: it is dropped, and step 5 decides.
//! 3. The checks again on the pairs kept.
//! 4. The selected method (default `nonlinear`, the estimate with a covariance), every method
//!    with [`Selection::All`], and the reprojection method from nonlinear's result where its
//!    inputs are given. The result is the selected method's, or with `All` the last one that
//!    worked (reprojection, else nonlinear).
//! 5. The consistency test of the result's residuals ([`test_consistency`]): a failure is
//!    [`Error::Inconsistent`] naming the pairs that disagree most and the likely cause, unless
//!    [`CalibrateOptions::accept_inconsistent`] is set (then the result carries
//!    `consistent: false`).
//!
//! With [`CalibrateOptions::estimate_scale`] (AX=XB only) the camera's translations are in an
//! unknown unit: `s` by the closed form ([`crate::motion::scale`]) on all pairs, the steps above
//! on the pairs scaled by it, `s` refined jointly with X and Y on the inliers, and the steps
//! above again on the pairs scaled by the refined `s` (the result, with the covariance of X from
//! the joint refinement and [`MotionCalibration::scale`]). The unit check of step 1 then sees
//! scaled translations: it cannot refuse a metre/millimetre mix-up, and a scale near a unit
//! factor (0.001, 1, 1000) is reported as a warning instead.

use std::str::FromStr;

use crate::camera::CameraModel;
use crate::error::{Error, InputError};
use crate::geometry::{Comparison, Se3, compare};
use crate::motion::checks::{MotionReport, check_motions};
use crate::motion::consensus::robust_inliers;
use crate::motion::consistency::{ConsistencyOptions, ConsistencyTest, test_consistency};
use crate::motion::dispatch::{solve_axxb_unchecked, solve_axyb_unchecked};
use crate::motion::method::{AxxbMethod, AxybMethod};
use crate::motion::options::AxxbOptions;
use crate::motion::pairs::{PoseSet, Setup};
use crate::motion::reprojection::{CornerView, ReprojectionSolution, RobotPoses, refine_reprojection_by_id};
use crate::motion::scale::{refine_scale, scale_closed_form, scaled};
use crate::motion::solution::{AxybSolution, Disagreement, HandEyeSolution, ValueStd, largest_disagreement};

/// Outlier rejection runs from this many pairs on.
pub const MIN_PAIRS_FOR_REJECTION: usize = 6;

/// The largest share of pairs consensus may reject before it counts as data that disagree.
const MAX_REJECTED_SHARE: f64 = 0.4;

/// What the workflow does besides the method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibrateOptions {
    /// The checks and the closed forms' options.
    pub solver: AxxbOptions,
    /// Reject outlier pairs by consensus (default true; runs from [`MIN_PAIRS_FOR_REJECTION`]
    /// pairs on).
    pub reject_outliers: bool,
    /// Return a result that fails the consistency test, flagged, instead of
    /// [`Error::Inconsistent`] (default false).
    pub accept_inconsistent: bool,
    /// The consistency test.
    pub consistency: ConsistencyOptions,
    /// The camera's translations are in an unknown unit: estimate the scale `s` (metric = `s` ×
    /// given) with X (default false; AX=XB only, not with the reprojection method).
    pub estimate_scale: bool,
}

impl Default for CalibrateOptions {
    fn default() -> Self {
        Self {
            solver: AxxbOptions::default(),
            reject_outliers: true,
            accept_inconsistent: false,
            consistency: ConsistencyOptions::default(),
            estimate_scale: false,
        }
    }
}

/// Which methods to run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Selection<M> {
    /// One method.
    One(M),
    /// The reprojection method (from nonlinear's result).
    Reprojection,
    /// Every method (with reprojection where its inputs are given); the result is the last that
    /// worked.
    All,
}

/// A [`Selection`] without its method: what the workflow (and a caller reading the inputs of
/// the reprojection method) needs to know of it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SelectionKind {
    /// One closed-form or nonlinear method.
    One,
    /// The reprojection method.
    Reprojection,
    /// Every method.
    All,
}

impl<M> Selection<M> {
    /// The selection without its method.
    pub fn kind(&self) -> SelectionKind {
        match self {
            Selection::One(_) => SelectionKind::One,
            Selection::Reprojection => SelectionKind::Reprojection,
            Selection::All => SelectionKind::All,
        }
    }
}

impl<M: FromStr<Err = InputError>> Selection<M> {
    /// `all`, `reprojection` or a method's name; `names` lists the methods for the error.
    pub fn parse(text: &str, names: &str) -> Result<Self, Error> {
        let a = text.trim();
        if a.eq_ignore_ascii_case("all") {
            Ok(Selection::All)
        } else if a.eq_ignore_ascii_case("reprojection") {
            Ok(Selection::Reprojection)
        } else {
            a.parse::<M>().map(Selection::One).map_err(|e| {
                InputError::new(e.message)
                    .help(format!("use {names}, reprojection or all"))
                    .into()
            })
        }
    }
}

/// The inputs of the reprojection method: the camera (held fixed), each pair's corners by pair
/// id, and how the robot poses are treated.
#[derive(Debug, Clone)]
pub struct ReprojectionInput {
    /// The camera's intrinsics.
    pub camera: CameraModel,
    /// `(pair id, corners)` of every pair.
    pub views: Vec<(String, CornerView)>,
    /// Exact, tested or corrected robot poses.
    pub robot_poses: RobotPoses,
}

/// A pair rejected as an outlier, with its residual against the result.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RejectedPair {
    /// The pair's id.
    pub id: String,
    /// Angle between its implied Y and the result's Y, degrees.
    pub rotation_deg: f64,
    /// Distance between their translations, mm.
    pub translation_mm: f64,
}

/// The outcome of the workflow.
#[derive(Debug, Clone)]
pub struct MotionCalibration {
    /// The checks on all pairs.
    pub report: MotionReport,
    /// Whether outlier rejection ran.
    pub rejection_ran: bool,
    /// The pairs rejected, in file order.
    pub rejected: Vec<RejectedPair>,
    /// The pairs the result is computed from.
    pub inliers: PoseSet,
    /// Every method run, by name, in order (one entry unless [`Selection::All`]).
    pub outcomes: Vec<(String, Result<HandEyeSolution, Error>)>,
    /// The reported result's method.
    pub result_method: String,
    /// The reported result.
    pub solution: HandEyeSolution,
    /// The reprojection method's diagnostics when it is the reported result.
    pub reprojection: Option<ReprojectionSolution>,
    /// The consistency test of the result.
    pub test: ConsistencyTest,
    /// With several methods: how far their results are apart.
    pub disagreement: Option<Disagreement>,
    /// With [`CalibrateOptions::estimate_scale`]: the scale `s` of the camera's translations
    /// (metric = `s` × given, dimensionless) with its 1σ.
    pub scale: Option<ValueStd>,
    /// With two streams ([`crate::motion::clock`]): what to add to the camera's times to put
    /// them on the robot's clock, s, with its 1σ.
    pub clock_offset_s: Option<ValueStd>,
}

impl MotionCalibration {
    /// The result passed the consistency test.
    pub fn consistent(&self) -> bool {
        self.test.consistent
    }
}

/// The AX=XB workflow (see the module documentation).
pub fn calibrate_axxb(
    set: &PoseSet,
    selection: Selection<AxxbMethod>,
    options: &CalibrateOptions,
    reprojection: Option<&ReprojectionInput>,
) -> Result<MotionCalibration, Error> {
    if options.estimate_scale {
        return calibrate_scaled(set, selection, options, reprojection);
    }
    let methods = match selection {
        Selection::One(m) => vec![m],
        Selection::Reprojection => Vec::new(),
        Selection::All => AxxbMethod::ALL.to_vec(),
    };
    let solve = |s: &PoseSet| -> Vec<(String, Result<HandEyeSolution, Error>)> {
        methods
            .iter()
            .map(|m| (m.name().to_string(), solve_axxb_unchecked(s, *m, &options.solver)))
            .collect()
    };
    let start = |s: &PoseSet| solve_axxb_unchecked(s, AxxbMethod::Nonlinear, &options.solver);
    run(set, selection.kind(), options, reprojection, &solve, &start)
}

/// [`calibrate_axxb`] with an unknown scale on the camera's translations (see the module
/// documentation).
fn calibrate_scaled(
    set: &PoseSet,
    selection: Selection<AxxbMethod>,
    options: &CalibrateOptions,
    reprojection: Option<&ReprojectionInput>,
) -> Result<MotionCalibration, Error> {
    if reprojection.is_some() || selection.kind() == SelectionKind::Reprojection {
        return Err(InputError::new(
            "CalibrateOptions::estimate_scale is for camera poses of unknown scale; the reprojection method's board gives the scale",
        )
        .help("leave out the reprojection method or CalibrateOptions::estimate_scale")
        .into());
    }
    let (_, s0) = scale_closed_form(&set.motions(), &options.solver, &set.setup.x_name())?;
    let plain = CalibrateOptions {
        estimate_scale: false,
        ..*options
    };
    let first = calibrate_axxb(&scaled(set, s0), Selection::One(AxxbMethod::Nonlinear), &plain, None)?;
    let joint = refine_scale(&first.inliers, &options.solver)?;
    let scale = ValueStd {
        value: s0 * joint.factor.value,
        std: s0 * joint.factor.std,
    };
    let mut cal = calibrate_axxb(&scaled(set, scale.value), selection, &plain, None)?;
    if cal.result_method == AxxbMethod::Nonlinear.name() {
        cal.solution.covariance = Some(joint.covariance_x);
    }
    let units = [
        (1e-3, "micrometres against mm, or mm against m"),
        (1.0, "the robot's unit"),
        (1e3, "metres against mm"),
    ];
    if let Some((f, looks)) = units.iter().find(|(f, _)| (scale.value / f - 1.0).abs() < 0.01) {
        cal.report.warnings.push(format!(
            "the estimated scale of the camera's translations is {:.5}, within 1 % of {f}: the camera poses look \
             metric ({looks}); give their unit and turn off CalibrateOptions::estimate_scale",
            scale.value
        ));
    }
    cal.scale = Some(scale);
    Ok(cal)
}

/// The AX=YB workflow (see the module documentation): the same steps with the AX=YB methods.
/// Refuses [`CalibrateOptions::estimate_scale`].
pub fn calibrate_axyb(
    set: &PoseSet,
    selection: Selection<AxybMethod>,
    options: &CalibrateOptions,
    reprojection: Option<&ReprojectionInput>,
) -> Result<MotionCalibration, Error> {
    if options.estimate_scale {
        return Err(InputError::new("CalibrateOptions::estimate_scale is implemented for AX=XB only").into());
    }
    let methods = match selection {
        Selection::One(m) => vec![m],
        Selection::Reprojection => Vec::new(),
        Selection::All => AxybMethod::ALL.to_vec(),
    };
    let solve = |s: &PoseSet| -> Vec<(String, Result<HandEyeSolution, Error>)> {
        methods
            .iter()
            .map(|m| {
                let r = solve_axyb_unchecked(s, *m, &options.solver).map(from_axyb);
                (m.name().to_string(), r)
            })
            .collect()
    };
    let start = |s: &PoseSet| solve_axyb_unchecked(s, AxybMethod::Nonlinear, &options.solver).map(from_axyb);
    run(set, selection.kind(), options, reprojection, &solve, &start)
}

/// The paper's verification (section IV.D, eq. 15, Table II): the AX=XB result compared with the
/// static result `flange_from_camera`.
#[derive(Debug, Clone)]
pub struct Verification {
    /// The AX=XB workflow's outcome (the traditional result).
    pub calibration: MotionCalibration,
    /// Static − traditional.
    pub comparison: Comparison,
}

/// [`calibrate_axxb`] with one method on eye-in-hand pairs, compared with the static result.
/// Refuses eye-to-hand pairs (the static method gives `flange_from_camera`).
pub fn verify_axxb(
    set: &PoseSet,
    method: AxxbMethod,
    static_flange_from_camera: &Se3,
    options: &CalibrateOptions,
) -> Result<Verification, Error> {
    if set.setup != Setup::EyeInHand {
        return Err(
            InputError::new("the static method gives flange_from_camera: the pairs must be eye_in_hand").into(),
        );
    }
    let calibration = calibrate_axxb(set, Selection::One(method), options, None)?;
    let comparison = compare(&calibration.solution.x, static_flange_from_camera);
    Ok(Verification {
        calibration,
        comparison,
    })
}

fn from_axyb(s: AxybSolution) -> HandEyeSolution {
    HandEyeSolution {
        method: s.method,
        x: s.x,
        consistency: s.consistency,
        covariance: s.covariance,
        noise: s.noise,
    }
}

type Outcomes = Vec<(String, Result<HandEyeSolution, Error>)>;

/// Steps 1–5 of the module documentation.
fn run(
    set: &PoseSet,
    kind: SelectionKind,
    options: &CalibrateOptions,
    reprojection: Option<&ReprojectionInput>,
    solve: &dyn Fn(&PoseSet) -> Outcomes,
    start: &dyn Fn(&PoseSet) -> Result<HandEyeSolution, Error>,
) -> Result<MotionCalibration, Error> {
    if kind == SelectionKind::Reprojection && reprojection.is_none() {
        return Err(InputError::new("the reprojection method needs its inputs (ReprojectionInput)").into());
    }
    let report = check_motions(set, &options.solver.checks)?;
    let (inliers, rejected_ids) = reject(set, options)?;
    // Without a rejected pair the inliers are the pairs checked already.
    let inlier_report = match &rejected_ids {
        Some(ids) if !ids.is_empty() => check_motions(&inliers, &options.solver.checks)?,
        _ => report.clone(),
    };
    let mut outcomes = solve(&inliers);
    let mut reprojection_solution = None;
    if let Some(input) = reprojection.filter(|_| kind != SelectionKind::One) {
        let from = outcomes
            .iter()
            .find(|(n, o)| n == "nonlinear" && o.is_ok())
            .and_then(|(_, o)| o.clone().ok())
            .map_or_else(|| start(&inliers), Ok);
        let result =
            from.and_then(|s| refine_reprojection_by_id(&inliers, &input.views, &input.camera, &s, input.robot_poses));
        outcomes.push((
            "reprojection".to_string(),
            result.map(|s| {
                let solution = s.solution.clone();
                reprojection_solution = Some(s);
                solution
            }),
        ));
    }
    let (result_method, solution) = chosen(&outcomes, set)?;
    if result_method != "reprojection" {
        reprojection_solution = None;
    }
    let test = test_consistency(
        &inliers,
        &solution.consistency,
        solution.noise.as_ref(),
        &inlier_report,
        &options.consistency,
    );
    if !test.consistent && !options.accept_inconsistent {
        return Err(test.error(&set.setup.x_name()));
    }
    let rejected = rejected_residuals(set, &solution, &rejected_ids);
    let ok: Vec<(String, Se3)> = outcomes
        .iter()
        .filter_map(|(n, r)| r.as_ref().ok().map(|s| (n.clone(), s.x)))
        .collect();
    Ok(MotionCalibration {
        report,
        rejection_ran: rejected_ids.is_some(),
        rejected,
        inliers,
        disagreement: (kind == SelectionKind::All)
            .then(|| largest_disagreement(&ok))
            .flatten(),
        outcomes,
        result_method,
        solution,
        reprojection: reprojection_solution,
        test,
        scale: None,
        clock_offset_s: None,
    })
}

/// The pairs kept and, when rejection ran, the ids rejected (see the module documentation).
fn reject(set: &PoseSet, options: &CalibrateOptions) -> Result<(PoseSet, Option<Vec<String>>), Error> {
    if !options.reject_outliers || set.pairs.len() < MIN_PAIRS_FOR_REJECTION {
        return Ok((set.clone(), None));
    }
    match robust_inliers(set, &options.solver) {
        Ok(sel) if (sel.rejected.len() as f64) <= MAX_REJECTED_SHARE * set.pairs.len() as f64 => {
            Ok((sel.inliers, Some(sel.rejected)))
        }
        // Too many "outliers", or no consensus: data that disagree, for the consistency test.
        Ok(_) | Err(Error::Degenerate { .. }) => Ok((set.clone(), Some(Vec::new()))),
        Err(e) => Err(e),
    }
}

/// The only method's result, or with several the last that worked; the first error when none
/// did.
fn chosen(outcomes: &Outcomes, set: &PoseSet) -> Result<(String, HandEyeSolution), Error> {
    if let Some((n, Ok(s))) = outcomes.iter().rev().find(|(_, r)| r.is_ok()) {
        return Ok((n.clone(), s.clone()));
    }
    match outcomes.first() {
        Some((_, Err(e))) => Err(e.clone()),
        _ => Err(Error::degenerate(set.setup.x_name(), "no method gave a result")),
    }
}

/// The residual of each rejected pair against the result's X and Y.
fn rejected_residuals(set: &PoseSet, solution: &HandEyeSolution, ids: &Option<Vec<String>>) -> Vec<RejectedPair> {
    let Some(ids) = ids else { return Vec::new() };
    let all = set.consistency_with(&solution.x, &solution.consistency.y);
    all.pairs
        .into_iter()
        .filter(|p| ids.contains(&p.id))
        .map(|p| RejectedPair {
            id: p.id,
            rotation_deg: p.rotation_deg,
            translation_mm: p.translation,
        })
        .collect()
}
