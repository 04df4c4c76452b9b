//! The information a station gives about X, and the choice of the stations.
//!
//! **Prediction.** At the true X and Y a station's residual is `e = log(C·Ĉ⁻¹)` with
//! `Ĉ = X⁻¹·Â⁻¹·Y` (as [`crate::motion::nonlinear`]); for left perturbations of X and Y its
//! Jacobian is `J = [Ad_{X⁻¹}, −Ad_{X⁻¹Â⁻¹}]` and its covariance
//!
//! ```text
//! Σ = Σ_C + M·Σ_A·Mᵀ,   Σ_C = σ_px²·(J_pᵀJ_p)⁻¹,   Σ_A = σ_q²·J_q·J_qᵀ
//! ```
//!
//! with `J_p` the corners' projection Jacobian (the board pose's covariance from its corners),
//! `J_q` the flange pose's joint Jacobian ([`crate::robot::KinematicModel::pose_errors`]) and
//! `M = Ad_{X⁻¹Â⁻¹}` (eye-in-hand) or `Ad_{X⁻¹}` (eye-to-hand). The station's information
//! `I = JᵀΣ⁻¹J` (12×12) adds over stations, and the predicted covariance of X is the inverse of
//! the Schur complement `S = I_XX − I_XY·I_YY⁻¹·I_YX` (Y marginalized).
//!
//! **Criterion.** D-optimal: `log det(D·S·D)`, `D = diag(tolerance_rad·I₃, tolerance_mm·I₃)`,
//! the information in units of the tolerances. (For the determinant the scaling adds a constant,
//! `2·log det D`: it makes the value readable but does not change which plan is best.)
//!
//! **Search.** Greedy (each step adds the candidate that raises the criterion most), then
//! exchanges (each chosen station is replaced by the best unchosen candidate while that raises
//! the criterion by more than 1e-9) until no exchange helps, at most 50 rounds. A prior of 1e-9
//! tolerances⁻² on X and Y keeps the first steps' determinants finite; the reported covariance
//! is without it.

use nalgebra::{Matrix6, SMatrix, Vector6};

use crate::camera::calibrate::project_with_jacobians;
use crate::error::{Error, Result};
use crate::motion::Setup;
use crate::plan::feasible::Station;
use crate::plan::{PlanCell, PlanNoise, PlanOptions};
use crate::robot::KinematicAccuracy;
use crate::sim::Gaussian;

/// A 12×12 information matrix over `(δX, δY)`.
pub type Info12 = SMatrix<f64, 12, 12>;

/// What the information of a station depends on besides the station.
#[derive(Debug, Clone, PartialEq)]
pub struct Information {
    noise: PlanNoise,
    /// `D` of the criterion.
    scale: Vector6<f64>,
    /// The prior added while searching.
    prior: Info12,
}

/// The chosen stations (indices into the candidates) and their prediction.
#[derive(Debug, Clone, PartialEq)]
pub struct Choice {
    /// Indices of the chosen candidates, in the order chosen.
    pub indices: Vec<usize>,
    /// The predicted covariance of X (without the prior).
    pub covariance: Matrix6<f64>,
    /// The criterion (with the prior, as searched).
    pub log_det: f64,
}

impl Information {
    /// The information model for a cell's noise and the tolerances of X.
    pub fn new(noise: &PlanNoise, tolerance_deg: f64, tolerance_mm: f64) -> Self {
        let r = tolerance_deg.to_radians();
        let scale = Vector6::new(r, r, r, tolerance_mm, tolerance_mm, tolerance_mm);
        let mut prior = Info12::zeros();
        for k in 0..12 {
            prior[(k, k)] = 1e-9 / scale[k % 6].powi(2);
        }
        Self {
            noise: *noise,
            scale,
            prior,
        }
    }

    /// The station's information `JᵀΣ⁻¹J` (module documentation). Fails as degenerate when its
    /// covariance cannot be formed (fewer than 4 corners or a singular projection).
    pub fn station(&self, cell: &PlanCell, s: &Station) -> Result<Info12> {
        let sigma_c = board_pose_covariance(cell, s, self.noise.corner_sigma_px)?;
        let accuracy = KinematicAccuracy {
            length_sigma_mm: 0.0,
            angle_sigma: 0.0,
            joint_sigma: self.noise.joint_sigma_deg.to_radians(),
        };
        let robot = cell.robot.pose_errors(std::slice::from_ref(&s.joints), &accuracy)?;
        let sigma_a = robot.stations[0].1;
        let x_inv = cell.hand_eye.inverse();
        let a_inv = cell.robot_side(&s.base_from_flange).inverse();
        let ad_xa = (x_inv * a_inv).adjoint();
        let m = match cell.setup {
            Setup::EyeInHand => ad_xa,
            Setup::EyeToHand => x_inv.adjoint(),
        };
        let sigma = sigma_c + m * sigma_a * m.transpose();
        let w = sigma
            .try_inverse()
            .ok_or_else(|| Error::degenerate("the plan", "a station's covariance is singular"))?;
        let mut j = SMatrix::<f64, 6, 12>::zeros();
        j.fixed_view_mut::<6, 6>(0, 0).copy_from(&x_inv.adjoint());
        j.fixed_view_mut::<6, 6>(0, 6).copy_from(&(-ad_xa));
        let info = j.transpose() * w * j;
        Ok((info + info.transpose()) / 2.0)
    }

    /// The criterion `log det(D·S·D)` of a total information, `None` when `I` or `I_YY` is not
    /// positive definite.
    pub fn log_det(&self, info: &Info12) -> Option<f64> {
        let mut scaled = *info;
        for r in 0..12 {
            for c in 0..12 {
                scaled[(r, c)] *= self.scale[r % 6] * self.scale[c % 6];
            }
        }
        let all = scaled.cholesky()?;
        let yy = scaled.fixed_view::<6, 6>(6, 6).into_owned().cholesky()?;
        let ld = |d: &[f64]| d.iter().map(|v| 2.0 * v.ln()).sum::<f64>();
        let full: Vec<f64> = all.l().diagonal().iter().copied().collect();
        let y: Vec<f64> = yy.l().diagonal().iter().copied().collect();
        Some(ld(&full) - ld(&y))
    }
}

/// `σ_px²·(J_pᵀJ_p)⁻¹`, the board pose's covariance (camera frame, left) from the station's
/// visible corners with independent noise `σ_px` per coordinate. Fails as degenerate with fewer
/// than 4 corners or a singular projection.
pub fn board_pose_covariance(cell: &PlanCell, s: &Station, sigma_px: f64) -> Result<Matrix6<f64>> {
    let c = &cell.camera;
    let pts = cell.board.object_points()?;
    let mut h = Matrix6::<f64>::zeros();
    for (i, _) in &s.corners {
        if let Some((_, _, jp)) = project_with_jacobians(
            [c.fx, c.fy, c.cx, c.cy],
            &c.distortion,
            c.model,
            &s.camera_from_target,
            &pts[*i],
        ) {
            h += jp.transpose() * jp;
        }
    }
    let inv = h
        .try_inverse()
        .filter(|_| s.corners.len() >= 4)
        .ok_or_else(|| Error::degenerate("the plan", "a station's board pose cannot be determined"))?;
    Ok(inv * sigma_px.powi(2))
}

/// The predicted covariance of X for a total information (Y marginalized): `S⁻¹`. Fails as
/// degenerate when the stations cannot determine X.
pub fn predicted_covariance(info: &Info12) -> Result<Matrix6<f64>> {
    let degenerate = || Error::degenerate("the plan", "the stations cannot determine X (too few rotation axes)");
    let yy_inv = info
        .fixed_view::<6, 6>(6, 6)
        .into_owned()
        .try_inverse()
        .ok_or_else(degenerate)?;
    let xx = info.fixed_view::<6, 6>(0, 0).into_owned();
    let xy = info.fixed_view::<6, 6>(0, 6).into_owned();
    let s = xx - xy * yy_inv * xy.transpose();
    let c = s.cholesky().ok_or_else(degenerate)?.inverse();
    if c.iter().all(|v| v.is_finite()) {
        Ok(c)
    } else {
        Err(degenerate())
    }
}

/// The sum of the chosen stations' information.
fn total(blocks: &[Info12], indices: &[usize]) -> Info12 {
    indices.iter().fold(Info12::zeros(), |a, &i| a + blocks[i])
}

/// The best unchosen candidate to add to `base` (with the prior), and the criterion then.
fn best_addition(info: &Information, blocks: &[Info12], base: &Info12, chosen: &[usize]) -> Option<(usize, f64)> {
    let mut best: Option<(usize, f64)> = None;
    for (i, b) in blocks.iter().enumerate() {
        if chosen.contains(&i) {
            continue;
        }
        if let Some(v) = info.log_det(&(base + b))
            && best.is_none_or(|(_, bv)| v > bv)
        {
            best = Some((i, v));
        }
    }
    best
}

/// Choose `n` of the candidates' information `blocks` (module documentation: greedy, then
/// exchanges).
pub fn choose(info: &Information, blocks: &[Info12], n: usize) -> Result<Choice> {
    let short = || Error::degenerate("the plan", format!("{} candidates for {n} stations", blocks.len()));
    let mut chosen: Vec<usize> = Vec::with_capacity(n);
    let mut value = f64::NEG_INFINITY;
    while chosen.len() < n {
        let base = info.prior + total(blocks, &chosen);
        let (i, v) = best_addition(info, blocks, &base, &chosen).ok_or_else(short)?;
        chosen.push(i);
        value = v;
    }
    for _round in 0..50 {
        let mut improved = false;
        for k in 0..n {
            let mut others = chosen.clone();
            others.remove(k);
            let base = info.prior + total(blocks, &others);
            if let Some((i, v)) = best_addition(info, blocks, &base, &chosen)
                && v > value + 1e-9
            {
                chosen[k] = i;
                value = v;
                improved = true;
            }
        }
        if !improved {
            break;
        }
    }
    let covariance = predicted_covariance(&total(blocks, &chosen))?;
    Ok(Choice {
        indices: chosen,
        covariance,
        log_det: value,
    })
}

/// The predicted covariances of `options.random_plans` plans of `options.stations` distinct
/// candidates drawn at random (seeded by `options.seed`); plans that cannot determine X are
/// left out.
pub fn random_plans(blocks: &[Info12], options: &PlanOptions) -> Result<Vec<Matrix6<f64>>> {
    let mut g = Gaussian::stream(options.seed, 1);
    let mut out = Vec::with_capacity(options.random_plans);
    for _ in 0..options.random_plans {
        let picked = random_subset(&mut g, blocks.len(), options.stations);
        if let Ok(c) = predicted_covariance(&total(blocks, &picked)) {
            out.push(c);
        }
    }
    Ok(out)
}

/// `k` distinct indices below `n`, uniformly (a partial Fisher–Yates shuffle).
pub fn random_subset(g: &mut Gaussian, n: usize, k: usize) -> Vec<usize> {
    let mut all: Vec<usize> = (0..n).collect();
    for i in 0..k.min(n) {
        let j = i + ((g.uniform(0.0, 1.0) * (n - i) as f64) as usize).min(n - i - 1);
        all.swap(i, j);
    }
    all.truncate(k.min(n));
    all
}
