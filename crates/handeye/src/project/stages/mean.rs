//! Stage 8, **mean**: the mean over configurations (chordal by default; Rodrigues, the paper's
//! eq. 13, and geodesic beside it), with its first-order covariance and error budget.

use nalgebra::{DMatrix, Matrix6};

use crate::error::Result;
use crate::geometry::{Mean, MeanMethod, Se3, mean};
use crate::project::file::Project;
use crate::uncertainty::budget::{Linear, Sources};

use super::board::BoardResult;
use super::common::{Notes, dm};
use super::configurations::ConfigurationResult;
use super::flange::FlangeResult;
use super::intrinsics::CameraResult;
use super::world::WorldResult;

/// The mean over configurations.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticResult {
    /// The method of [`Self::mean`].
    pub method: MeanMethod,
    /// The result: `flange_from_camera`.
    pub mean: Mean,
    /// The paper's Rodrigues mean (eq. 13), beside it.
    pub rodrigues: Mean,
    /// The geodesic (Karcher) mean, beside it.
    pub geodesic: Mean,
    /// Covariance of [`Self::mean`] (left perturbation, flange frame, rad² and mm²), with the
    /// errors shared by the configurations counted once: see [`StaticBudget`].
    pub covariance: Option<Matrix6<f64>>,
    /// Where the mean's uncertainty comes from.
    pub budget: StaticBudget,
}

/// The error budget of the static result: each source's share of the mean's covariance.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StaticBudget {
    /// `(source, its contribution to the mean's covariance)`, largest first (by the translation
    /// σ at the result, then the rotation σ).
    pub contributions: Vec<(String, Matrix6<f64>)>,
    /// Inputs without an uncertainty, taken as exact (said in the report).
    pub omitted: Vec<String>,
}

/// First-order uncertainty of eq. 4 per configuration and of the mean over configurations,
/// from every error source at once (see [`crate::uncertainty::budget`]).
///
/// With `A = tracker_from_flange`, `B = tracker_from_board`, `C = camera_from_board` and
/// `T = A⁻¹·B·C⁻¹`, left errors `a, b, c` give `ε_T = −Ad_{A⁻¹}·a + Ad_{A⁻¹}·b − Ad_T·c`. The
/// sources: `b` = the world frame's fit error, plus `Ad_B·ρ` for the board's placement σ on the
/// block (or the probed board's registration error); `a` = the configuration's marker
/// registration `r_i` plus `Ad_A·(e_f + e_m)`, the flange frame's probing error `e_f` and the
/// error `e_m` of the reference markers that put the markers into the flange frame (both in the
/// flange frame, shared; `e_m`'s covariance is the configurations' mean registration covariance
/// in the flange frame: the same cluster measured with the same σ); `c` = the board pose's own
/// error `p_i` plus `S_i·δk`, the intrinsics' error through the pose's sensitivity. Shared
/// sources (`b`, `e_f`, `e_m`, `δk`) do not average out in the mean `(1/N)·Σ ε_i`. Sets each
/// configuration's covariance; returns the mean's, its budget and the configurations' error model.
fn static_uncertainty(
    project: &Project,
    camera: &CameraResult,
    world: &WorldResult,
    board_in_world: &BoardResult,
    flange: &FlangeResult,
    configurations: &mut [ConfigurationResult],
) -> (Option<Matrix6<f64>>, StaticBudget, ErrorModel) {
    let mut sources = Sources::new();
    let mut omitted = Vec::new();
    let tb = *board_in_world.tracker_from_board.transform.se3();
    // b: tracker_from_board.
    let b = match (
        &board_in_world.world_from_board,
        board_in_world.tracker_from_board.covariance,
    ) {
        (Some(_), _) => {
            let mut b = Linear::zero();
            match world.tracker_from_world.covariance {
                Some(c) => b = b.plus(&Linear::identity(sources.add("world frame (block faces)", dm(&c)))),
                None => omitted.push("tracker_from_world (given without an uncertainty)".to_string()),
            }
            match project.board_placement_sigma {
                Some((r, t)) => {
                    let sd = [r[0], r[1], r[2], t[0], t[1], t[2]];
                    let cov = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(6, sd.iter().map(|x| x * x)));
                    let k = sources.add("board placement on the block", cov);
                    b = b.plus(&Linear::of(k, dm(&tb.adjoint())));
                }
                None => omitted.push("world_from_board (given without a placement σ)".to_string()),
            }
            b
        }
        (None, Some(c)) => Linear::identity(sources.add("board (probed corners)", dm(&c))),
        (None, None) => {
            omitted.push("tracker_from_board (no uncertainty)".to_string());
            Linear::zero()
        }
    };
    // Shared flange errors, in the flange frame.
    let flange_frame = flange
        .frame_covariance
        .map(|c| sources.add("flange frame (probed face, cylinder, pin)", dm(&c)));
    if flange.source == "probed" && flange_frame.is_none() {
        omitted.push("the flange frame (no covariance from its fits)".to_string());
    }
    let in_flange: Vec<Matrix6<f64>> = configurations
        .iter()
        .filter_map(|c| {
            let r = c.registration_covariance?;
            let ad = c.tracker_from_flange.transform.se3().inverse().adjoint();
            Some(ad * r * ad.transpose())
        })
        .collect();
    let reference_markers = (flange.source == "probed" && !in_flange.is_empty()).then(|| {
        let pooled: Matrix6<f64> = in_flange.iter().sum::<Matrix6<f64>>() / in_flange.len() as f64;
        sources.add("flange markers of the reference configuration", dm(&pooled))
    });
    let intrinsics = camera
        .covariance
        .as_ref()
        .map(|c| sources.add("camera intrinsics", c.clone()));
    if intrinsics.is_none() {
        omitted.push(format!("the camera intrinsics ({}, no covariance)", camera.source));
    }

    let mut shared = SharedErrors {
        sources,
        board: b,
        flange: [flange_frame, reference_markers].into_iter().flatten().collect(),
        intrinsics,
    };
    let mut errors = Vec::with_capacity(configurations.len());
    for c in configurations.iter_mut() {
        let e = configuration_error(
            &mut shared,
            &ConfigurationErrors {
                name: &c.name,
                tracker_from_flange: c.tracker_from_flange.transform.se3(),
                flange_from_camera: c.flange_from_camera.transform.se3(),
                registration_covariance: c.registration_covariance.as_ref(),
                board_pose_covariance: c.board_pose.covariance.as_ref(),
                intrinsics_sensitivity: c.intrinsics_sensitivity.as_ref(),
            },
            &mut omitted,
        );
        c.flange_from_camera.covariance = Some(e.covariance(&shared.sources));
        errors.push(e);
    }
    let sources = shared.sources;
    let m = Linear::mean(&errors);
    let contributions: Vec<(String, Matrix6<f64>)> = m
        .contributions(&sources)
        .into_iter()
        .map(|(k, c)| (sources.name(k).to_string(), c))
        .collect();
    (
        Some(m.covariance(&sources)),
        StaticBudget { contributions, omitted },
        ErrorModel { sources, errors },
    )
}

/// The error sources every configuration shares, registered in [`SharedErrors::sources`].
#[derive(Debug, Clone)]
pub struct SharedErrors {
    /// The sources (each configuration's own are added by [`configuration_error`]).
    pub sources: Sources,
    /// `b`, the left error of `tracker_from_board` (tracker frame).
    pub board: Linear,
    /// Errors of the flange frame and of the reference markers (6-dimensional, flange frame),
    /// which enter every configuration whose flange pose was registered from markers.
    pub flange: Vec<usize>,
    /// The intrinsics' source, if their covariance is known.
    pub intrinsics: Option<usize>,
}

/// One configuration's estimates and covariances, as [`configuration_error`] needs them.
#[derive(Debug, Clone, Copy)]
pub struct ConfigurationErrors<'a> {
    /// Its name (names its sources).
    pub name: &'a str,
    /// `A = tracker_from_flange`.
    pub tracker_from_flange: &'a Se3,
    /// `T = flange_from_camera`, eq. 4.
    pub flange_from_camera: &'a Se3,
    /// The marker registration's covariance (tracker frame, left); `None`: the flange pose was
    /// given without an uncertainty.
    pub registration_covariance: Option<&'a Matrix6<f64>>,
    /// The board pose's covariance (camera frame, left).
    pub board_pose_covariance: Option<&'a Matrix6<f64>>,
    /// The board pose's sensitivity to the intrinsics (`6 × n`).
    pub intrinsics_sensitivity: Option<&'a DMatrix<f64>>,
}

/// The first-order error of eq. 4 in one configuration, `ε_T = −Ad_{A⁻¹}·a + Ad_{A⁻¹}·b −
/// Ad_T·c` (see [`static_mean`]'s uncertainty): registers the configuration's own sources (its
/// marker registration, its board pose) in `shared.sources`, and names in `omitted` what has no
/// uncertainty.
pub fn configuration_error(
    shared: &mut SharedErrors,
    c: &ConfigurationErrors<'_>,
    omitted: &mut Vec<String>,
) -> Linear {
    let ad_a_inv = c.tracker_from_flange.inverse().adjoint();
    let mut e = shared.board.map(&ad_a_inv);
    match c.registration_covariance {
        Some(r) => {
            let k = shared.sources.add(format!("{}: flange markers", c.name), dm(r));
            e = e.plus(&Linear::of(k, dm(&(-ad_a_inv))));
            for &k in &shared.flange {
                e = e.plus(&Linear::of(k, -DMatrix::identity(6, 6)));
            }
        }
        None => omitted.push(format!(
            "{}: tracker_from_flange (given without an uncertainty)",
            c.name
        )),
    }
    let ad_t = c.flange_from_camera.adjoint();
    match c.board_pose_covariance {
        Some(p) => {
            let k = shared.sources.add(format!("{}: board pose (corners)", c.name), dm(p));
            e = e.plus(&Linear::of(k, dm(&(-ad_t))));
        }
        None => omitted.push(format!("{}: the board pose (no covariance)", c.name)),
    }
    if let (Some(k), Some(sens)) = (shared.intrinsics, c.intrinsics_sensitivity) {
        e = e.plus(&Linear::of(k, -dm(&ad_t) * sens));
    }
    e
}

/// The configurations' errors to first order: each one's error `ε_i = Σ_k J_ik·δ_k` over the
/// independent sources (shared ones, as the board and the intrinsics, and each one's own).
#[derive(Debug, Clone)]
pub struct ErrorModel {
    /// The sources.
    pub sources: Sources,
    /// One error per configuration, in the configurations' order.
    pub errors: Vec<Linear>,
}

/// The earlier stages the mean's uncertainty is built from.
pub struct Earlier<'a> {
    /// The camera (the intrinsics' covariance).
    pub camera: &'a CameraResult,
    /// The world frame.
    pub world: &'a WorldResult,
    /// The board.
    pub board_in_world: &'a BoardResult,
    /// The flange.
    pub flange: &'a FlangeResult,
}

/// The static result over `configurations`, each given its covariance by first-order
/// propagation of every error source; the budget sorted largest first, by the translation σ each source
/// causes at the result (then rotation).
pub fn static_mean(
    project: &Project,
    stages: &Earlier<'_>,
    configurations: &mut [ConfigurationResult],
    notes: &mut Notes,
) -> Result<(StaticResult, ErrorModel)> {
    let estimates: Vec<Se3> = configurations
        .iter()
        .map(|c| *c.flange_from_camera.transform.se3())
        .collect();
    let (covariance, budget, model) = static_uncertainty(
        project,
        stages.camera,
        stages.world,
        stages.board_in_world,
        stages.flange,
        configurations,
    );
    let mut result = StaticResult {
        method: project.mean,
        mean: mean(&estimates, project.mean)?,
        rodrigues: mean(&estimates, MeanMethod::Rodrigues)?,
        geodesic: mean(&estimates, MeanMethod::Geodesic)?,
        covariance,
        budget,
    };
    let at = result.mean.mean;
    let key = |c: &Matrix6<f64>| {
        let (r, t) = crate::uncertainty::frame_sigmas(c, &at);
        (t.norm_squared(), r.norm_squared())
    };
    result
        .budget
        .contributions
        .sort_by(|x, y| key(&y.1).partial_cmp(&key(&x.1)).unwrap_or(std::cmp::Ordering::Equal));
    notes.warnings.extend(result.mean.warnings.iter().cloned());
    Ok((result, model))
}
