//! `nonlinear`: joint refinement of X and Y from the best closed form, weighted by a noise model
//! of the stations whose variances are estimated from the data.
//!
//! **Residual.** Each station `i` predicts its camera observation `Ĉ_i = X⁻¹·Â_i⁻¹·Y` of
//! `C_i = camera_from_target_i` ([`PoseSet`]); its residual is the left error in the camera frame
//!
//! ```text
//! e_i = ( log(R_Δ), t_Δ ),   Δ = C_i·Ĉ_i⁻¹        (rad, mm; C_i = exp(e_i)·Ĉ_i to first order)
//! ```
//!
//! and the cost is `Σ e_iᵀ·Σ_i⁻¹·e_i` over `X` and `Y` on SE(3) (left perturbations `exp(δ)·T`),
//! minimized by [`crate::solve::minimize`] with the analytic Jacobian. A station's noise enters
//! one residual, not the n − 1 motions it takes part in.
//!
//! **Noise model.** `Σ_i` is a sum of components, each a fixed 6×6 shape times a variance `θ_k`:
//!
//! | component | shape (camera frame) | what it models |
//! |---|---|---|
//! | target rotation | `Ad_{C_i}·diag(I, 0)·Ad_{C_i}ᵀ` | the camera's view of the target turning about the target origin (pose estimation) |
//! | flange rotation | `Ad_{F_i}·diag(I, 0)·Ad_{F_i}ᵀ`, `F_i = camera_from_flange_i` | the robot's flange pose turning about the flange (kinematic error) |
//! | translation | `diag(0, I)` | isotropic position noise (the same in every frame; camera and robot parts cannot be told apart) |
//! | depth | `diag(0, e_z·e_zᵀ)` | position noise along the camera's optical axis, on top of the isotropic one (a PnP pose's weak direction: the line of sight to a board in view is near the axis) |
//! | pose covariance | `Σ_board,i` ([`crate::motion::PosePair::camera_covariance`]) | the board pose's own covariance from its corners, scaled; used when every pair has one |
//!
//! Rotation noise about the target origin and about the flange differ in the translation they
//! drag along (the lever arm between the two points), which is what lets the data tell them
//! apart. The variances are estimated by REML, scoring with the Gaussian likelihood's
//! information (`θ ← F⁻¹·(q + h)`, `F_jk = Σ tr(P G_j P G_k)`, `q_j = Σ eᵀ P G_j P e`,
//! `P = Σ_i⁻¹`, `h_j = tr(Φ·JᵀP G_j P J)`; components below a floor held there) to the REML score
//! equation `tr(ΠG_j) = q_j` (`Π` the weighted least squares' residual projector, which accounts
//! for the 12 degrees of freedom X and Y take from the residuals: with few stations they take a
//! large share of them), alternated with the weighted solve until the variances settle. A
//! component the data do not support goes to its floor (a standard deviation 10⁻³ of the
//! starting RMS of its kind).
//!
//! **Why.** A board pose's covariance from its corners is strongly anisotropic (depth and the
//! tilt about in-plane axes are its weak directions), and real stations are often limited by
//! other errors (robot kinematics, intrinsics): on the ViSP Franka data the stations disagree
//! by 0.46° / 5.4 mm RMS where the board poses are good to 0.02–0.1° / 0.1–0.6 mm. A fixed
//! weighting (per-part RMS in the target frame, or the board covariance alone) is then biased
//! towards whichever error it ignores; estimating the components lets the data say which errors
//! they contain. The covariance of the estimate is `(JᵀΣ⁻¹J)⁻¹` with the estimated `Σ`, enlarged
//! for the variances' own estimation error (Kenward–Roger, [`estimated_weights_covariance`];
//! [`HandEyeSolution::covariance`]); where the robot's pose errors are stated, the correlated
//! solve's `(JᵀS⁻¹J)⁻¹` instead.
//!
//! For AX=XB the start is the closed form with the smallest normalized residual and Y is a
//! nuisance parameter; for AX=YB the start is the better of Shah and Li.

use nalgebra::{DMatrix, DVector, Matrix6, SMatrix, Vector3, Vector6};

use crate::error::Error;
use crate::geometry::{Se3, so3};
use crate::motion::axxb::closed_form;
use crate::motion::axyb::closed_form_axyb;
use crate::motion::method::{AxxbMethod, AxybMethod};
use crate::motion::options::AxxbOptions;
use crate::motion::pairs::{Consistency, PoseSet, Setup};
use crate::motion::solution::{AxybSolution, HandEyeSolution, StatedErrors, StationNoise};
use crate::motion::stations::Stations;
pub use crate::motion::stations::{chi2_quantile_99, std_devs, worst_directions};
use crate::solve::{self, Options, Problem, ResidualScale};
use crate::stats::median;
use crate::uncertainty::PoseErrors;

/// Refine AX=XB from the best closed form.
pub fn refine_axxb(set: &PoseSet, options: &AxxbOptions) -> Result<HandEyeSolution, Error> {
    let what = set.setup.x_name();
    let motions = set.motions();
    let mut starts = Vec::new();
    let mut last_error = None;
    for m in AxxbMethod::CLOSED_FORM {
        match closed_form(m, &motions, options.min_rotation_deg, &what) {
            Ok(x) => {
                let c = set.consistency(&x)?;
                starts.push((x, c));
            }
            Err(e) => last_error = Some(e),
        }
    }
    let (x0, c0) = best_start(starts)
        .ok_or_else(|| last_error.unwrap_or_else(|| Error::degenerate(&what, "no closed form could be computed")))?;
    let r = refine(set, x0, c0.y)?;
    Ok(HandEyeSolution {
        method: AxxbMethod::Nonlinear.name().to_string(),
        x: r.x,
        consistency: set.consistency_with(&r.x, &r.y),
        covariance: r.covariance_x,
        noise: Some(r.noise),
    })
}

/// Refine AX=YB from the better of Shah and Li.
pub fn refine_axyb(set: &PoseSet) -> Result<AxybSolution, Error> {
    let mut starts = Vec::new();
    let mut last_error = None;
    for m in [AxybMethod::Shah, AxybMethod::Li] {
        match closed_form_axyb(m, set) {
            Ok((x, y)) => starts.push((x, set.consistency_with(&x, &y))),
            Err(e) => last_error = Some(e),
        }
    }
    let what = format!("{} and {}", set.setup.x_name(), set.setup.y_name());
    let (x0, c0) = best_start(starts)
        .ok_or_else(|| last_error.unwrap_or_else(|| Error::degenerate(&what, "no closed form could be computed")))?;
    let r = refine(set, x0, c0.y)?;
    Ok(AxybSolution {
        method: AxybMethod::Nonlinear.name().to_string(),
        x: r.x,
        consistency: set.consistency_with(&r.x, &r.y),
        covariance: r.covariance_x,
        noise: Some(r.noise),
    })
}

/// The start with the smallest residual, rotation and translation each normalized by the
/// smallest RMS among the candidates.
pub(crate) fn best_start(starts: Vec<(Se3, Consistency)>) -> Option<(Se3, Consistency)> {
    let min_r = starts
        .iter()
        .map(|s| s.1.rms_rotation_deg)
        .fold(f64::INFINITY, f64::min)
        .max(1e-12);
    let min_t = starts
        .iter()
        .map(|s| s.1.rms_translation)
        .fold(f64::INFINITY, f64::min)
        .max(1e-12);
    starts
        .into_iter()
        .filter(|s| s.1.rms_rotation_deg.is_finite() && s.1.rms_translation.is_finite())
        .min_by(|a, b| {
            let f = |c: &Consistency| c.rms_rotation_deg / min_r + c.rms_translation / min_t;
            f(&a.1).total_cmp(&f(&b.1))
        })
}

/// The result of [`refine`].
#[derive(Debug, Clone, PartialEq)]
pub struct Refined {
    /// X.
    pub x: Se3,
    /// Y.
    pub y: Se3,
    /// Covariance of X on the left perturbation `exp(δ)·X`, `δ = (ω, v)` (rad², mm²), with Y
    /// marginalized; `None` where the normal matrix is rank-deficient.
    pub covariance_x: Option<Matrix6<f64>>,
    /// The estimated noise.
    pub noise: StationNoise,
}

/// `diag(rotation·I, translation·I)`.
pub(crate) fn block(rotation: f64, translation: f64) -> Matrix6<f64> {
    Matrix6::from_diagonal(&Vector6::new(
        rotation,
        rotation,
        rotation,
        translation,
        translation,
        translation,
    ))
}

/// `camera_from_flange_i` for the flange-rotation component (see the module documentation).
fn camera_from_flange(set: &PoseSet, x: &Se3, i: usize) -> Se3 {
    match set.setup {
        Setup::EyeInHand => x.inverse(),
        Setup::EyeToHand => x.inverse() * set.pairs[i].base_from_flange,
    }
}

/// The component shapes `G_ik` of every station (see the module documentation).
pub(crate) fn shapes(set: &PoseSet, x: &Se3, with_pose_covariance: bool) -> Vec<Vec<Matrix6<f64>>> {
    (0..set.pairs.len())
        .map(|i| {
            let adc = set.pairs[i].camera_from_target.adjoint();
            let adf = camera_from_flange(set, x, i).adjoint();
            let rot = block(1.0, 0.0);
            let mut g = vec![
                adc * rot * adc.transpose(),
                adf * rot * adf.transpose(),
                block(0.0, 1.0),
                depth(),
            ];
            if with_pose_covariance && let Some(c) = set.pairs[i].camera_covariance {
                g.push(c);
            }
            g
        })
        .collect()
}

/// `diag(0, e_z·e_zᵀ)`: position along the camera's optical axis.
fn depth() -> Matrix6<f64> {
    let mut g = Matrix6::zeros();
    g[(5, 5)] = 1.0;
    g
}

pub(crate) fn combine(g: &[Matrix6<f64>], theta: &[f64]) -> Matrix6<f64> {
    g.iter().zip(theta).map(|(g, t)| g * *t).sum()
}

/// `W` with `WᵀW = Σ⁻¹` (`W = L⁻¹` for `Σ = L·Lᵀ`).
pub(crate) fn whitening_of(sigma: &Matrix6<f64>) -> Option<Matrix6<f64>> {
    let symmetric = (sigma + sigma.transpose()) * 0.5;
    let l = symmetric.cholesky()?.l();
    let w = l.try_inverse()?;
    w.iter().all(|v| v.is_finite()).then_some(w)
}

/// The REML estimate of the variances `θ` for fixed residuals `e` by scoring,
/// `θ ← F⁻¹·(q + h)` to its fixed point (at most 30 steps): `F_ab = Σ tr(Σ⁻¹G_aΣ⁻¹G_b)`,
/// `q_a = Σ eᵀΣ⁻¹G_aΣ⁻¹e` (`Σ⁻¹e = Πe` at the weighted solution) and `h_a = tr(Φ·P_a)
/// = Σ_i tr(G_a·H_i)` ([`reml_information`]'s terms; `J` the raw station Jacobian at the
/// residuals' solution, held fixed). Since `F·θ = Σ tr(Σ⁻¹G_a)`, the fixed point is REML's
/// score equation `tr(ΠG_a) = q_a` (the ordinary information as the step's metric, the exact
/// REML score). Components falling below their floor are held at it; a singular `Σ_i` or
/// `JᵀΣ⁻¹J` ends the scoring at the current `θ`.
fn estimate_variances(
    g: &[Vec<Matrix6<f64>>],
    e: &[Vector6<f64>],
    j: &DMatrix<f64>,
    theta0: &[f64],
    floors: &[f64],
) -> Vec<f64> {
    let k = theta0.len();
    let mut theta = theta0.to_vec();
    // Per-component step factors, halved when a component's change reverses direction (a
    // component near zero otherwise oscillates between its floor and a small value).
    let mut step = vec![1.0; k];
    let mut last_delta = vec![0.0; k];
    for _ in 0..30 {
        let Some(s) = StationTerms::new(g, j, &theta) else {
            return theta;
        };
        let mut f = DMatrix::<f64>::zeros(k, k);
        let mut rhs = DVector::<f64>::zeros(k);
        let mut pg = vec![Matrix6::<f64>::zeros(); k];
        for (i, (gi, ei)) in g.iter().zip(e).enumerate() {
            let (p, h) = (&s.precision[i], s.h(i));
            let pe = p * ei;
            for a in 0..k {
                pg[a] = p * gi[a];
                // q_a + h_a (H symmetric: tr(G_a·H) = Σ G_a∘H)
                rhs[a] += pe.dot(&(gi[a] * pe)) + gi[a].component_mul(&h).sum();
            }
            add_traces(&mut f, &pg, &pg);
        }
        let Some(next) = solve_with_floors(&f, &rhs, floors) else {
            return theta;
        };
        let mut damped = theta.clone();
        for a in 0..k {
            let delta = next[a] - theta[a];
            if delta * last_delta[a] < 0.0 {
                step[a] *= 0.5;
            }
            last_delta[a] = delta;
            damped[a] = (theta[a] + step[a] * delta).max(floors[a]);
        }
        let change = variance_change(&damped, &theta);
        theta = damped;
        if change < 1e-5 {
            break;
        }
    }
    theta
}

/// Per-station terms at `θ` shared by the REML score and information: `Σ_i⁻¹`, `Σ_i⁻¹J_i` and
/// `Φ = (JᵀΣ⁻¹J)⁻¹` (`J` the raw station Jacobian in (X, Y), 6n × 12).
struct StationTerms {
    precision: Vec<Matrix6<f64>>,
    pj: Vec<SMatrix<f64, 6, 12>>,
    phi: M12,
}

impl StationTerms {
    /// `None` when a `Σ_i` or `JᵀΣ⁻¹J` is singular.
    fn new(g: &[Vec<Matrix6<f64>>], j: &DMatrix<f64>, theta: &[f64]) -> Option<Self> {
        let precision = g
            .iter()
            .map(|gi| combine(gi, theta).try_inverse())
            .collect::<Option<Vec<_>>>()?;
        let pj: Vec<SMatrix<f64, 6, 12>> = precision
            .iter()
            .enumerate()
            .map(|(i, p)| p * j.fixed_view::<6, 12>(6 * i, 0))
            .collect();
        let mut info = M12::zeros();
        for (i, pji) in pj.iter().enumerate() {
            info.gemm_tr(1.0, &j.fixed_view::<6, 12>(6 * i, 0), pji, 1.0);
        }
        let phi = info.cholesky()?.inverse();
        Some(Self { precision, pj, phi })
    }

    /// `H_i = Σ_i⁻¹J_iΦJ_iᵀΣ_i⁻¹`.
    fn h(&self, i: usize) -> Matrix6<f64> {
        let pji = &self.pj[i];
        (pji * self.phi) * pji.transpose()
    }
}

type M12 = SMatrix<f64, 12, 12>;

/// The station sums at `θ` behind the REML information, for the components listed.
struct Reml {
    /// `Σ_i⁻¹`, `Σ_i⁻¹J_i` and `Φ`.
    terms: StationTerms,
    /// `P_a = JᵀΣ⁻¹G_aΣ⁻¹J` per listed component.
    p: Vec<M12>,
    /// `tr(ΠG_aΠG_b)`, `Π = Σ⁻¹ − Σ⁻¹JΦJᵀΣ⁻¹`.
    information: DMatrix<f64>,
}

/// The REML information of the variances over the components `listed` (indices into each
/// station's shapes): `tr(ΠG_aΠG_b) = F_ab − 2·tr(Φ·Q_ab) + tr(Φ·P_a·Φ·P_b)` with
/// `F_ab = Σ tr(Σ⁻¹G_aΣ⁻¹G_b)`, `Q_ab = JᵀΣ⁻¹G_aΣ⁻¹G_bΣ⁻¹J` and `tr(Φ·Q_ab)` summed per
/// station as `tr(Σ⁻¹G_b·H_i·G_a)`, `H_i = Σ_i⁻¹J_iΦJ_iᵀΣ_i⁻¹` (`J` the raw station Jacobian in
/// (X, Y), 6n × 12). `None` when a `Σ_i` or `JᵀΣ⁻¹J` is singular.
fn reml_information(g: &[Vec<Matrix6<f64>>], j: &DMatrix<f64>, theta: &[f64], listed: &[usize]) -> Option<Reml> {
    let k = listed.len();
    let s = StationTerms::new(g, j, theta)?;
    let mut p = vec![M12::zeros(); k];
    let mut f = DMatrix::<f64>::zeros(k, k);
    let mut trace_phi_q = DMatrix::<f64>::zeros(k, k);
    let mut gpj = SMatrix::<f64, 6, 12>::zeros();
    let mut pg = vec![Matrix6::<f64>::zeros(); k];
    let mut hg = vec![Matrix6::<f64>::zeros(); k];
    for (i, (gi, pi)) in g.iter().zip(&s.precision).enumerate() {
        let (pji, h) = (&s.pj[i], s.h(i));
        for (a, &c) in listed.iter().enumerate() {
            pg[a] = pi * gi[c];
            hg[a] = h * gi[c];
            gpj.gemm(1.0, &gi[c], pji, 0.0);
            p[a].gemm_tr(1.0, pji, &gpj, 1.0);
        }
        add_traces(&mut f, &pg, &pg);
        // tr(Φ·Q_ab) = Σ_i tr(H_i·G_a·Σ_i⁻¹G_b)
        add_traces(&mut trace_phi_q, &hg, &pg);
    }
    let php: Vec<M12> = p.iter().map(|pa| s.phi * pa).collect();
    let information = DMatrix::from_fn(k, k, |a, b| {
        // tr(A·B) = Σ A_rc·B_cr
        f[(a, b)] - 2.0 * trace_phi_q[(a, b)] + php[a].component_mul(&php[b].transpose()).sum()
    });
    Some(Reml {
        terms: s,
        p,
        information,
    })
}

/// `f_ab += tr(x_a·y_b)` (`= Σ x_a∘y_bᵀ`) for a sum symmetric in `(a, b)`: computed for `a ≤ b`
/// and mirrored.
fn add_traces(f: &mut DMatrix<f64>, x: &[Matrix6<f64>], y: &[Matrix6<f64>]) {
    for a in 0..x.len() {
        for b in a..x.len() {
            let tr = x[a].component_mul(&y[b].transpose()).sum();
            f[(a, b)] += tr;
            if a != b {
                f[(b, a)] += tr;
            }
        }
    }
}

/// `F·θ = q` with every component at least its floor: solved on the active set, components
/// that come out at or below their floor (or NaN) held there and the rest solved again. `None`
/// when a reduced `F` is not positive definite.
fn solve_with_floors(f: &DMatrix<f64>, q: &DVector<f64>, floors: &[f64]) -> Option<Vec<f64>> {
    let k = floors.len();
    let mut active: Vec<usize> = (0..k).collect();
    while !active.is_empty() {
        let na = active.len();
        let inactive: Vec<usize> = (0..k).filter(|c| !active.contains(c)).collect();
        let fa = DMatrix::from_fn(na, na, |a, b| f[(active[a], active[b])]);
        let qa = DVector::from_fn(na, |a, _| {
            q[active[a]] - inactive.iter().map(|&b| f[(active[a], b)] * floors[b]).sum::<f64>()
        });
        let sol = fa.cholesky()?.solve(&qa);
        let low: Vec<usize> = (0..na)
            .filter(|&a| sol[a].is_nan() || sol[a] <= floors[active[a]])
            .map(|a| active[a])
            .collect();
        if low.is_empty() {
            let mut next = floors.to_vec();
            for (a, &c) in active.iter().enumerate() {
                next[c] = sol[a];
            }
            return Some(next);
        }
        active.retain(|c| !low.contains(c));
    }
    Some(floors.to_vec())
}

/// The largest change between two sets of variances, each relative to the total variance of its
/// kind (the two rotation components together; the two position components together; the
/// pose-covariance factor), so that a component near zero does not count more than its share of
/// the noise.
fn variance_change(a: &[f64], b: &[f64]) -> f64 {
    let rotation = (a[0] + a[1]).max(b[0] + b[1]).max(1e-300);
    let position = (a[2] + a[3]).max(b[2] + b[3]).max(1e-300);
    a.iter()
        .zip(b)
        .enumerate()
        .map(|(k, (x, y))| {
            let scale = match k {
                0 | 1 => rotation,
                2 | 3 => position,
                _ => x.max(*y).max(1e-300),
            };
            (x - y).abs() / scale
        })
        .fold(0.0, f64::max)
}

/// Minimize the weighted station residuals from `(x0, y0)`, estimating the noise components.
pub fn refine(set: &PoseSet, x0: Se3, y0: Se3) -> Result<Refined, Error> {
    let what = set.setup.x_name();
    let n = set.pairs.len();
    let dof = (6 * n).saturating_sub(12);
    let lengths: Vec<f64> = set
        .pairs
        .iter()
        .map(|p| p.camera_from_target.translation.norm())
        .collect();
    let length = median(&lengths).max(1.0);
    let with_cov = n > 0 && set.pairs.iter().all(|p| p.camera_covariance.is_some());
    // Start: the variances from the RMS of the starting residuals, split evenly.
    let (mut x, mut y) = (x0, y0);
    let unweighted = Stations::new(set, vec![Matrix6::identity(); n]);
    let e0 = unweighted.raw(&x, &y);
    let count = (3 * n).max(1) as f64;
    let rot2 = (e0.iter().map(|e| e.fixed_rows::<3>(0).norm_squared()).sum::<f64>() / count).max(1e-24);
    let tr2 =
        (e0.iter().map(|e| e.fixed_rows::<3>(3).norm_squared()).sum::<f64>() / count).max((1e-12 * length).powi(2));
    // Floors: a component the data do not support stays at 1e-6 of the starting variance of its
    // kind (σ at 1e-3 of the starting RMS), which keeps every Σ_i well conditioned (two rotation
    // shapes alone have rank 5).
    let mut floors = vec![1e-6 * rot2, 1e-6 * rot2, 1e-6 * tr2, 1e-6 * tr2];
    let mut theta = vec![0.5 * rot2, 0.5 * rot2, 0.5 * tr2, 1.5 * tr2];
    if with_cov {
        floors.push(1e-6);
        theta = vec![0.25 * rot2, 0.25 * rot2, 0.25 * tr2, 0.75 * tr2, 1.0];
    }

    let options = Options::default();
    // The station residuals whitened by the noise model `theta` at X.
    let weighted = |x: &Se3, theta: &[f64]| -> Result<Stations<'_>, Error> {
        let whitening = shapes(set, x, with_cov)
            .iter()
            .map(|gi| {
                whitening_of(&combine(gi, theta))
                    .ok_or_else(|| Error::degenerate(&what, "the station noise model is not positive definite"))
            })
            .collect::<Result<Vec<_>, Error>>()?;
        Ok(Stations::new(set, whitening))
    };
    for _round in 0..10 {
        let problem = weighted(&x, &theta)?;
        let s = solve::minimize(&problem, (x, y), &options)?;
        (x, y) = s.params;
        let e = problem.raw(&x, &y);
        let g = shapes(set, &x, with_cov);
        let mut j = DMatrix::<f64>::zeros(6 * n, 12);
        unweighted.jacobian(&(x, y), &mut j);
        let next = estimate_variances(&g, &e, &j, &theta, &floors);
        let change = variance_change(&next, &theta);
        theta = next;
        if change < 1e-3 {
            break;
        }
    }
    // The final solve with the settled variances (its covariance is the reported one).
    let problem = weighted(&x, &theta)?;
    let s = solve::minimize(&problem, (x, y), &options)?;
    (x, y) = s.params;
    if !(x.to_matrix().iter().chain(y.to_matrix().iter()).all(|v| v.is_finite())) {
        return Err(Error::degenerate(what, "the nonlinear refinement diverged"));
    }
    // With the robot's errors stated, the correlated solve replaces X, Y and the covariance; the
    // Kenward–Roger covariance is computed only where it is the answer.
    let correlated = set
        .robot_errors
        .as_ref()
        .and_then(|errors| correlated_solve(set, errors, x, y, with_cov, &floors));
    let (independent, (x, y, covariance_x, stated)) = match correlated {
        Some((xc, yc, c, check)) => (check.is_none().then_some((x, y)), (xc, yc, Some(c), check)),
        None => (
            None,
            (
                x,
                y,
                estimated_weights_covariance(set, &x, &y, with_cov, &theta, &floors),
                None,
            ),
        ),
    };
    let noise = StationNoise {
        target_rotation: theta[0].sqrt(),
        flange_rotation: theta[1].sqrt(),
        translation: theta[2].sqrt(),
        depth: theta[3].sqrt(),
        pose_covariance_scale: with_cov.then(|| theta[4].sqrt()),
        dof,
        chi2: 2.0 * s.cost,
        stated,
        independent,
    };
    Ok(Refined {
        x,
        y,
        covariance_x,
        noise,
    })
}

/// The covariance of X (Y marginalized) when the weights come from estimated variances: the
/// Kenward–Roger form `Φ + 2·Φ·[Σ_ab W_ab·(Q_ab − P_a·Φ·P_b)]·Φ` with `Φ = (JᵀΣ⁻¹J)⁻¹`,
/// `P_a = JᵀΣ⁻¹G_aΣ⁻¹J`, `Q_ab = JᵀΣ⁻¹G_aΣ⁻¹G_bΣ⁻¹J` (`J` the raw station Jacobian in (X, Y))
/// and `W = Cov(θ̂) = 2·F⁻¹` over the components above their floors, `F` the REML information
/// `F_ab = tr(ΠG_aΠG_b)`, `Π = Σ⁻¹ − Σ⁻¹JΦJᵀΣ⁻¹`. `Φ` alone understates the error: the
/// variances, and so the weights, are fitted to the same residuals (Kenward & Roger 1997,
/// Biometrics 53:983; the `R_ab` term vanishes for a covariance linear in θ). `None` where a
/// matrix is singular or a value not finite.
fn estimated_weights_covariance(
    set: &PoseSet,
    x: &Se3,
    y: &Se3,
    with_cov: bool,
    theta: &[f64],
    floors: &[f64],
) -> Option<Matrix6<f64>> {
    let n = set.pairs.len();
    let raw = Stations::new(set, vec![Matrix6::identity(); n]);
    let mut j = DMatrix::<f64>::zeros(6 * n, 12);
    raw.jacobian(&(*x, *y), &mut j);
    let g = shapes(set, x, with_cov);
    let active: Vec<usize> = (0..theta.len())
        .filter(|&a| theta[a] > floors[a] * (1.0 + 1e-9))
        .collect();
    let k = active.len();
    let reml = reml_information(&g, &j, theta, &active)?;
    let phi = reml.terms.phi;
    let mut sum = M12::zeros();
    if k > 0 {
        let w = reml.information.clone().try_inverse()? * 2.0;
        let php: Vec<M12> = reml.p.iter().map(|pa| phi * pa).collect();
        // `Σ_ab W_ab·Q_ab`, `Q_ab = Σ_i (Σ⁻¹G_aΣ⁻¹J_i)ᵀ·G_bΣ⁻¹J_i`.
        for ((gi, pi), pj) in g.iter().zip(&reml.terms.precision).zip(&reml.terms.pj) {
            let gpj: Vec<SMatrix<f64, 6, 12>> = active.iter().map(|&c| gi[c] * pj).collect();
            for a in 0..k {
                let left = (pi * gpj[a]).transpose();
                for b in 0..k {
                    sum += left * gpj[b] * w[(a, b)];
                }
            }
        }
        for a in 0..k {
            for b in 0..k {
                sum -= reml.p[a] * php[b] * w[(a, b)];
            }
        }
    }
    let adjusted = phi + phi * sum * phi * 2.0;
    let c = Matrix6::from_fn(|r, s| 0.5 * (adjusted[(r, s)] + adjusted[(s, r)]));
    c.iter().all(|v| v.is_finite()).then_some(c)
}

/// The weighted solve from `(x0, y0)` with the station covariance known instead of estimated:
/// `Σ_i = θ₀·G_target + θ₁·G_flange + θ₂·diag(0, I) + θ₃·diag(0, e_z·e_zᵀ)` (the first four
/// shapes of the module documentation). An oracle for the simulator, whose noise has
/// exactly these shapes when the robot's error is a flange pose error.
pub fn solve_known_noise(set: &PoseSet, x0: Se3, y0: Se3, theta: [f64; 4]) -> Result<Se3, Error> {
    let what = set.setup.x_name();
    let whitening = shapes(set, &x0, false)
        .iter()
        .map(|gi| {
            whitening_of(&combine(gi, &theta))
                .ok_or_else(|| Error::degenerate(&what, "the stated noise is not positive definite"))
        })
        .collect::<Result<Vec<_>, Error>>()?;
    let s = solve::minimize(&Stations::new(set, whitening), (x0, y0), &Options::default())?;
    Ok(s.params.0)
}

/// The generalized least squares from `(x0, y0)` with the station covariance that the stated
/// robot and camera pose errors give ([`PoseSet::robot_errors`] and [`PoseSet::camera_errors`],
/// both required), nothing estimated from the residuals: `S = T·Cov(a)·Tᵀ + M·Cov(c)·Mᵀ`
/// (as in the correlated solve), re-linearized at the solution until X settles. An oracle for the
/// simulator when those are its true errors (joint-angle noise, DH errors).
pub fn solve_known_errors(set: &PoseSet, x0: Se3, y0: Se3) -> Result<Se3, Error> {
    let what = set.setup.x_name();
    let refused = |why: &str| Error::degenerate(&what, why.to_string());
    let errors = set
        .robot_errors
        .as_ref()
        .ok_or_else(|| refused("the robot's pose errors are not stated"))?;
    if set.camera_errors.is_none() {
        return Err(refused("the camera's pose errors are not stated"));
    }
    let (mut x, mut y) = (x0, y0);
    let identity = vec![Matrix6::identity(); set.pairs.len()];
    for _round in 0..6 {
        let raw = Stations::new(set, identity.clone());
        let stated = stated_covariance(set, errors, &x, &y, &raw).ok_or_else(|| refused("no stations"))?;
        let l = stated
            .s0
            .cholesky()
            .ok_or_else(|| refused("the stated station covariance is not positive definite"))?
            .l();
        let whitening = l
            .try_inverse()
            .ok_or_else(|| refused("the stated station covariance is singular"))?;
        let s = solve::minimize(&Correlated { raw, whitening }, (x, y), &Options::default())?;
        let moved = (s.params.0 * x.inverse()).log().norm();
        (x, y) = s.params;
        if moved < 1e-9 {
            break;
        }
    }
    Ok(x)
}

/// `∂e_i/∂ε` of the station residual for a left perturbation `exp(ε)·Ĉ_i` of its prediction:
/// `−diag(J_r⁻¹(log R_Δ), R_Δ)` (see [`Stations::jacobian`]).
fn residual_derivative(problem: &Stations<'_>, x: &Se3, y: &Se3, k: usize) -> Matrix6<f64> {
    let predicted = x.inverse() * problem.robot_inv[k] * *y;
    let delta = problem.set.pairs[k].camera_from_target * predicted.inverse();
    let phi = so3::log(&delta.rotation);
    let mut d = Matrix6::zeros();
    d.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(-so3::right_jacobian_inverse(&phi)));
    d.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-delta.rotation.matrix()));
    d
}

/// The full covariance `S` of the station residuals when the robot's pose errors are known and
/// correlated across stations (a kinematic model with stated accuracy, [`PoseSet::robot_errors`]).
///
/// The station residuals are `e = J·δ + T·a + b`: `J` the Jacobian in `δ = (δx, δy)`, `a` the
/// stacked flange pose errors with the known covariance `Cov(a_i, a_j)` (the DH error shared by
/// all stations makes them correlated, and a correlated error does not average out over
/// stations, nor does the residual scatter reveal the part of it that X and Y absorb), `T` their
/// effect on the residuals, and `b` the other, independent station errors with the component
/// shapes of the noise model. The total covariance is `S = T·Cov(a)·Tᵀ + Σ_k θ_k·G_k`, and
/// the variances `θ_k` are estimated from the residuals by REML with the robot part as a known
/// offset (Fisher scoring of `½(rᵀΠG_jΠr − tr(ΠG_j))`, `Π = S⁻¹ − S⁻¹J(JᵀS⁻¹J)⁻¹JᵀS⁻¹`).
/// [`correlated_solve`] weights the stations with `S` (generalized least squares), whose
/// covariance of X is `(JᵀS⁻¹J)⁻¹`.
///
/// With the camera side stated too ([`PoseSet::camera_errors`]: each board pose's own covariance
/// and the intrinsics' error through each pose's sensitivity, shared by all stations), its part
/// `M·Cov(c)·Mᵀ` ([`measurement_derivative`]) joins the known offset, and the variances are
/// estimated only when the residuals are not consistent with the stated model
/// ([`StatedErrors`]).
fn station_covariance(
    set: &PoseSet,
    errors: &PoseErrors,
    x: &Se3,
    y: &Se3,
    problem: &Stations<'_>,
    g: &[Vec<Matrix6<f64>>],
    floors: &[f64],
) -> Option<(DMatrix<f64>, Option<StatedErrors>)> {
    let stated = stated_covariance(set, errors, x, y, problem)?;
    // Both sides stated: the stated model is the covariance when the residuals are consistent
    // with it (`rᵀΠr` within the 99 % quantile of χ²(6n − 12)); otherwise the excess is
    // estimated as below, on top of it.
    let mut check = None;
    if stated.with_camera {
        let dof = stated.r.len().saturating_sub(12);
        let pi = gls_projector(&stated.s0, &stated.j)?;
        let chi2 = stated.r.dot(&(&pi * &stated.r));
        let explained = dof == 0 || chi2 <= chi2_quantile_99(dof);
        check = Some(StatedErrors { chi2, dof, explained });
        if explained {
            return Some((stated.s0, check));
        }
    }
    reml_covariance(&stated.s0, &stated.j, &stated.r, g, floors).map(|sm| (sm, check))
}

/// The stated part of the station covariance at `(x, y)` ([`station_covariance`]).
struct Stated {
    /// `S₀ = T·Cov(a)·Tᵀ`, plus `M·Cov(c)·Mᵀ` where the camera's errors are stated.
    s0: DMatrix<f64>,
    /// The raw station Jacobian in `(δx, δy)`.
    j: DMatrix<f64>,
    /// The stacked raw residuals.
    r: DVector<f64>,
    /// Whether `S₀` includes the camera's stated errors.
    with_camera: bool,
}

fn stated_covariance(set: &PoseSet, errors: &PoseErrors, x: &Se3, y: &Se3, problem: &Stations<'_>) -> Option<Stated> {
    let n = set.pairs.len();
    let m = 6 * n;
    if errors.stations.len() != n || n == 0 {
        return None;
    }
    let x_inv = x.inverse();
    let ad_x_inv = x_inv.adjoint();
    let mut j = DMatrix::<f64>::zeros(m, 12);
    let mut t = Vec::with_capacity(n);
    for k in 0..n {
        let d = residual_derivative(problem, x, y, k);
        j.view_mut((6 * k, 0), (6, 6)).copy_from(&(d * -ad_x_inv));
        let ad_xa = (x_inv * problem.robot_inv[k]).adjoint();
        j.view_mut((6 * k, 6), (6, 6)).copy_from(&(d * ad_xa));
        // A flange pose error `a` (left, base frame) moves the true camera observation by
        // `exp(ε)`: `ε = −Ad_{X⁻¹Â⁻¹}·a` (eye-in-hand, Â = base_from_flange) or `Ad_{X⁻¹}·a`
        // (eye-to-hand, Â = flange_from_base); the residual moves by `−D·ε`.
        t.push(match set.setup {
            Setup::EyeInHand => d * ad_xa,
            Setup::EyeToHand => -(d * ad_x_inv),
        });
    }
    let e = problem.raw(x, y);
    // `Σ_ab += M_a·Cov(a, b)·M_bᵀ` for pose errors that reach the residuals through `M_i`.
    let add = |s0: &mut DMatrix<f64>, maps: &[Matrix6<f64>], errors: &PoseErrors| {
        for a in 0..n {
            for b in 0..n {
                let c = maps[a] * errors.covariance(a, b) * maps[b].transpose();
                let mut block = s0.view_mut((6 * a, 6 * b), (6, 6));
                block += c;
            }
        }
    };
    let mut s0 = DMatrix::<f64>::zeros(m, m);
    add(&mut s0, &t, errors);
    let camera = set.camera_errors.as_ref().filter(|c| c.stations.len() == n);
    if let Some(camera) = camera {
        let d: Vec<Matrix6<f64>> = e.iter().map(measurement_derivative).collect();
        add(&mut s0, &d, camera);
    }
    let r = DVector::from_iterator(m, e.iter().flat_map(|v| v.iter().copied()));
    Some(Stated {
        s0,
        j,
        r,
        with_camera: camera.is_some(),
    })
}

/// `Π = S⁻¹ − S⁻¹J(JᵀS⁻¹J)⁻¹JᵀS⁻¹`, the residual projector of the generalized least squares.
fn gls_projector(sm: &DMatrix<f64>, j: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let s_inv = sm.clone().cholesky()?.inverse();
    let sj = &s_inv * j;
    let h = j.transpose() * &sj;
    Some(&s_inv - &sj * h.cholesky()?.inverse() * sj.transpose())
}

/// `S = S₀ + Σ_k θ_k·G_k` with the variances `θ_k` of the camera side's components estimated by
/// REML (Fisher scoring, at most 50 steps, each `θ_k` at least its floor); `None` when a
/// covariance is not positive definite or the result is not finite.
fn reml_covariance(
    s0: &DMatrix<f64>,
    j: &DMatrix<f64>,
    r: &DVector<f64>,
    g: &[Vec<Matrix6<f64>>],
    floors: &[f64],
) -> Option<DMatrix<f64>> {
    let m = s0.nrows();
    // The flange-rotation component (index 1) is the robot's, which the model now holds: the
    // other components are the camera side's, independent per station.
    let keep: Vec<usize> = (0..g.first().map_or(0, Vec::len)).filter(|&c| c != 1).collect();
    let floors: Vec<f64> = keep.iter().map(|&c| floors[c]).collect();
    let floors = floors.as_slice();
    let kc = keep.len();
    let shape = |c: usize| {
        let mut gm = DMatrix::<f64>::zeros(m, m);
        for (k, gk) in g.iter().enumerate() {
            gm.view_mut((6 * k, 6 * k), (6, 6)).copy_from(&gk[c]);
        }
        gm
    };
    let gs: Vec<DMatrix<f64>> = keep.iter().map(|&c| shape(c)).collect();
    let total = |theta: &[f64]| {
        let mut sm = s0.clone();
        for (gk, th) in gs.iter().zip(theta) {
            sm += gk * *th;
        }
        sm
    };
    // Start at 1e3 × the floors (σ at 3 % of the starting RMS of its kind).
    let mut theta: Vec<f64> = floors.iter().map(|f| f * 1e3).collect();
    for _ in 0..50 {
        let pi = gls_projector(&total(&theta), j)?;
        let pir = &pi * r;
        let pg: Vec<DMatrix<f64>> = gs.iter().map(|gk| &pi * gk).collect();
        let pis0 = &pi * s0;
        let mut f = DMatrix::<f64>::zeros(kc, kc);
        let mut q = DVector::<f64>::zeros(kc);
        for a in 0..kc {
            q[a] = pir.dot(&(&gs[a] * &pir)) - pg[a].component_mul(&pis0.transpose()).sum();
            for b in 0..kc {
                f[(a, b)] = pg[a].component_mul(&pg[b].transpose()).sum();
            }
        }
        let next = solve_with_floors(&f, &q, floors)?;
        let change = next
            .iter()
            .zip(&theta)
            .map(|(a, b)| (a - b).abs() / a.max(*b).max(1e-300))
            .fold(0.0, f64::max);
        theta = next;
        if change < 1e-6 {
            break;
        }
    }
    let sm = total(&theta);
    sm.iter().all(|v| v.is_finite()).then_some(sm)
}

/// `∂e_i/∂c` of a station residual `e = (log R_Δ, t_Δ)` for a left error `C = exp(c)·C_true` of
/// the measured camera pose: `Δ → exp(c)·Δ`, so `[[J_l⁻¹(log R_Δ), 0], [−[t_Δ]×, I]]`.
fn measurement_derivative(e: &Vector6<f64>) -> Matrix6<f64> {
    let phi = Vector3::new(e[0], e[1], e[2]);
    let t = Vector3::new(e[3], e[4], e[5]);
    let mut d = Matrix6::identity();
    d.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&so3::left_jacobian_inverse(&phi));
    d.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-so3::hat(&t)));
    d
}

/// The station residuals whitened by a full (correlated) covariance `S = L·Lᵀ`: `L⁻¹·e`.
struct Correlated<'a> {
    raw: Stations<'a>,
    whitening: DMatrix<f64>,
}

impl Problem for Correlated<'_> {
    type Params = (Se3, Se3);

    fn num_params(&self) -> usize {
        12
    }
    fn num_residuals(&self) -> usize {
        self.raw.num_residuals()
    }
    fn residual_blocks(&self) -> Vec<usize> {
        vec![self.raw.num_residuals()]
    }
    fn residuals(&self, p: &(Se3, Se3), r: &mut DVector<f64>) {
        let mut e = DVector::zeros(self.raw.num_residuals());
        self.raw.residuals(p, &mut e);
        r.copy_from(&(&self.whitening * e));
    }
    fn jacobian(&self, p: &(Se3, Se3), j: &mut DMatrix<f64>) {
        let mut jr = DMatrix::zeros(self.raw.num_residuals(), 12);
        self.raw.jacobian(p, &mut jr);
        j.copy_from(&(&self.whitening * jr));
    }
    fn retract(&self, p: &(Se3, Se3), delta: &DVector<f64>) -> (Se3, Se3) {
        self.raw.retract(p, delta)
    }
    fn parameter_name(&self, index: usize) -> String {
        self.raw.parameter_name(index)
    }
}

/// With the robot's pose errors known ([`PoseSet::robot_errors`]): generalized least squares
/// with the full station covariance `S` of [`station_covariance`], re-estimated from the
/// residuals until it settles, from the block-diagonal solution `(x, y)`. Returns X, Y and the
/// covariance `(JᵀS⁻¹J)⁻¹` of X (Y marginalized), and the check of the stated errors.
fn correlated_solve(
    set: &PoseSet,
    errors: &PoseErrors,
    mut x: Se3,
    mut y: Se3,
    with_cov: bool,
    floors: &[f64],
) -> Option<(Se3, Se3, Matrix6<f64>, Option<StatedErrors>)> {
    let n = set.pairs.len();
    let identity = vec![Matrix6::identity(); n];
    let mut covariance = None;
    let mut stated = None;
    for _round in 0..6 {
        let raw = Stations::new(set, identity.clone());
        let g = shapes(set, &x, with_cov);
        let (sm, check) = station_covariance(set, errors, &x, &y, &raw, &g, floors)?;
        stated = check;
        let l = sm.cholesky()?.l();
        let whitening = l.try_inverse()?;
        let problem = Correlated { raw, whitening };
        let s = solve::minimize(&problem, (x, y), &Options::default()).ok()?;
        let moved = (s.params.0 * x.inverse()).log().norm();
        (x, y) = s.params;
        covariance = s
            .covariance(ResidualScale::Known(1.0))
            .ok()
            .map(|c| Matrix6::from_fn(|i, j| c.matrix[(i, j)]));
        if moved < 1e-9 {
            break;
        }
    }
    Some((x, y, covariance?, stated))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::LengthUnit;
    use crate::motion::pairs::PosePair;

    fn t(w: [f64; 3], p: [f64; 3]) -> Se3 {
        Se3::from_rotvec_translation(&Vector3::from(w), &Vector3::from(p))
    }

    fn noisy_set(setup: Setup) -> (PoseSet, Se3, Se3) {
        let x = t([0.1, -0.3, 1.2], [50.0, -30.0, 80.0]);
        let y = t([2.9, 0.2, -0.1], [600.0, 100.0, -50.0]);
        let pairs = (0..9)
            .map(|k| {
                let f = k as f64;
                let robot = t(
                    [0.5 * (1.3 * f).sin(), 0.4 * (0.7 * f).cos(), 0.6 * (0.3 * f).sin()],
                    [450.0 + 40.0 * (0.9 * f).sin(), 50.0 * f.cos(), 400.0],
                );
                let noise = t(
                    [2e-3 * (3.1 * f).sin(), 1e-3 * (1.7 * f).cos(), 1.5e-3 * (2.9 * f).sin()],
                    [0.4 * (2.3 * f).sin(), 0.3 * f.cos(), 0.5 * (1.1 * f).sin()],
                );
                let base_from_flange = match setup {
                    Setup::EyeInHand => robot,
                    Setup::EyeToHand => robot.inverse(),
                };
                PosePair::new(
                    format!("p{k}"),
                    base_from_flange,
                    noise * x.inverse() * robot.inverse() * y,
                )
            })
            .collect();
        (PoseSet::new(setup, LengthUnit::Millimetre, pairs).unwrap(), x, y)
    }

    #[test]
    fn analytic_jacobian_matches_finite_differences() {
        for setup in [Setup::EyeInHand, Setup::EyeToHand] {
            let (set, x, y) = noisy_set(setup);
            let w: Vec<Matrix6<f64>> = (0..set.pairs.len())
                .map(|k| {
                    Matrix6::from_fn(|i, j| {
                        if i == j {
                            1.0 + 0.1 * k as f64
                        } else {
                            0.05 * ((i + 2 * j + k) as f64).sin()
                        }
                    })
                })
                .collect();
            let problem = Stations::new(&set, w);
            // Away from the optimum, so that the rotation errors are not small.
            let x1 = t([0.02, -0.01, 0.03], [3.0, -2.0, 1.0]) * x;
            let y1 = t([-0.01, 0.02, 0.01], [-4.0, 1.0, 2.0]) * y;
            let check = solve::check_jacobian(&problem, &(x1, y1));
            assert!(
                check.is_within(1e-6),
                "{setup}: {} at {:?}",
                check.max_error,
                check.worst
            );
        }
    }

    #[test]
    fn chi2_quantile_99_matches_the_tables() {
        // χ²_0.99(k) from the tables (Abramowitz & Stegun 26.4).
        for (k, q) in [(3, 11.345), (6, 16.812), (10, 23.209), (30, 50.892), (100, 135.807)] {
            let got = chi2_quantile_99(k);
            assert!((got / q - 1.0).abs() < 0.01, "k = {k}: {got} against {q}");
        }
    }

    /// Robot and camera errors stated as independent isotropic errors of `sr` rad / `st` mm
    /// per station (no shared part).
    fn stated(set: PoseSet, sr: f64, st: f64) -> PoseSet {
        let own = Matrix6::from_diagonal(&Vector6::new(sr * sr, sr * sr, sr * sr, st * st, st * st, st * st));
        let errors = PoseErrors {
            parameter_covariance: DMatrix::zeros(0, 0),
            stations: vec![(DMatrix::zeros(6, 0), own); set.pairs.len()],
        };
        set.with_robot_errors(errors.clone())
            .unwrap()
            .with_camera_errors(errors)
            .unwrap()
    }

    #[test]
    fn stated_errors_are_tested_against_the_residuals() {
        // The stations of `noisy_set` err by about 1.5e-3 rad and 0.4 mm.
        let (set, x, y) = noisy_set(Setup::EyeInHand);
        let refined = |set: &PoseSet| {
            let r = refine(set, x, y).unwrap();
            let sd = std_devs(&r.covariance_x.unwrap());
            (r.noise.stated.unwrap(), sd)
        };
        // Stated about right: explained, and the covariance is the stated model's.
        let (right, sd_right) = refined(&stated(set.clone(), 1.5e-3, 0.4));
        assert!(right.explained, "{right:?}");
        assert_eq!(right.dof, 6 * 9 - 12);
        // Stated 20 × too small: not explained, and σ comes from the residuals instead of
        // shrinking with the stated errors.
        let (small, sd_small) = refined(&stated(set, 7.5e-5, 0.02));
        assert!(
            !small.explained && small.chi2 > 10.0 * chi2_quantile_99(small.dof),
            "{small:?}"
        );
        assert!(
            sd_small.1.norm() > 0.3 * sd_right.1.norm() && sd_small.0.norm() > 0.3 * sd_right.0.norm(),
            "{sd_small:?} against {sd_right:?}"
        );
    }

    #[test]
    fn noise_free_stations_are_recovered_exactly_with_the_noise_at_its_floor() {
        let x = t([0.1, -0.3, 1.2], [50.0, -30.0, 80.0]);
        let y = t([2.9, 0.2, -0.1], [600.0, 100.0, -50.0]);
        let pairs = (0..6)
            .map(|k| {
                let f = k as f64;
                let r = t(
                    [0.4 * (1.3 * f).sin(), 0.5 * (0.7 * f).cos(), 0.3 * f],
                    [400.0 + 20.0 * f, 30.0, 500.0],
                );
                PosePair::new(format!("p{k}"), r, x.inverse() * r.inverse() * y)
            })
            .collect();
        let set = PoseSet::new(Setup::EyeInHand, LengthUnit::Millimetre, pairs).unwrap();
        let start = t([1e-3, 0.0, -2e-3], [1.0, 0.5, -0.3]) * x;
        let r = refine(&set, start, y).unwrap();
        assert!(so3::angle_between(&r.x.rotation, &x.rotation) < 1e-10);
        assert!((r.x.translation - x.translation).norm() < 1e-8);
        // Every component at its floor: 1e-3 of the start's RMS (about 2e-3 rad and 1 mm).
        assert!(
            r.noise.translation < 1e-3 && r.noise.flange_rotation < 3e-6,
            "{:?}",
            r.noise
        );
        assert!(r.noise.chi2 < 1e-6, "{:?}", r.noise);
    }
}
