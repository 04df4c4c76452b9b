//! The station residuals of AX=XB and AX=YB, `e_i = (log R_Δ, t_Δ)` with `Δ = C_i·Ĉ_i⁻¹`
//! (see [`crate::motion::nonlinear`]), as a least-squares problem for fixed weights; shared by
//! the refinement and the observability check. Also the χ² quantile of the consistency tests
//! and the summaries of a 6×6 covariance.

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector3, Vector6};

use crate::geometry::{Se3, so3};
use crate::motion::pairs::PoseSet;
use crate::solve::Problem;

/// `(log R, t)` of a transform: the decoupled error used for the station residuals.
fn decoupled(t: &Se3) -> Vector6<f64> {
    let w = so3::log(&t.rotation);
    Vector6::new(w.x, w.y, w.z, t.translation.x, t.translation.y, t.translation.z)
}

/// The weighted station residuals for fixed weights.
pub(crate) struct Stations<'a> {
    pub(crate) set: &'a PoseSet,
    /// `Â_i⁻¹` per station.
    pub(crate) robot_inv: Vec<Se3>,
    /// Whitening `W_i` with `W_iᵀ·W_i = Σ_i⁻¹`.
    whitening: Vec<Matrix6<f64>>,
}

impl<'a> Stations<'a> {
    pub(crate) fn new(set: &'a PoseSet, whitening: Vec<Matrix6<f64>>) -> Self {
        Self {
            set,
            robot_inv: (0..set.pairs.len()).map(|i| set.robot_side(i).inverse()).collect(),
            whitening,
        }
    }

    /// Unweighted residual `e_i` of every station.
    pub(crate) fn raw(&self, x: &Se3, y: &Se3) -> Vec<Vector6<f64>> {
        let x_inv = x.inverse();
        self.robot_inv
            .iter()
            .zip(&self.set.pairs)
            .map(|(ai, p)| decoupled(&(p.camera_from_target * (x_inv * *ai * *y).inverse())))
            .collect()
    }
}

impl Problem for Stations<'_> {
    type Params = (Se3, Se3);

    fn num_params(&self) -> usize {
        12
    }
    fn num_residuals(&self) -> usize {
        6 * self.set.pairs.len()
    }
    fn residual_blocks(&self) -> Vec<usize> {
        vec![6; self.set.pairs.len()]
    }
    fn residuals(&self, (x, y): &(Se3, Se3), r: &mut DVector<f64>) {
        for (k, (e, w)) in self.raw(x, y).iter().zip(&self.whitening).enumerate() {
            r.fixed_rows_mut::<6>(6 * k).copy_from(&(w * e));
        }
    }
    /// With `Ĉ(δ) = exp(ε)·Ĉ`, `ε = −Ad_{X⁻¹}·δx + Ad_{X⁻¹Â⁻¹}·δy`, and `Δ(ε) = Δ·exp(−ε)`:
    /// `∂e/∂ε = −diag(J_r⁻¹(log R_Δ), R_Δ)`.
    fn jacobian(&self, (x, y): &(Se3, Se3), j: &mut DMatrix<f64>) {
        let x_inv = x.inverse();
        let ad_x_inv = x_inv.adjoint();
        for (k, (ai, p)) in self.robot_inv.iter().zip(&self.set.pairs).enumerate() {
            let predicted = x_inv * *ai * *y;
            let delta = p.camera_from_target * predicted.inverse();
            let phi = so3::log(&delta.rotation);
            let mut d = Matrix6::zeros();
            d.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(-so3::right_jacobian_inverse(&phi)));
            d.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-delta.rotation.matrix()));
            let wd = self.whitening[k] * d;
            let jx = wd * (-ad_x_inv);
            let jy = wd * (x_inv * *ai).adjoint();
            j.view_mut((6 * k, 0), (6, 6)).copy_from(&jx);
            j.view_mut((6 * k, 6), (6, 6)).copy_from(&jy);
        }
    }
    fn retract(&self, (x, y): &(Se3, Se3), delta: &DVector<f64>) -> (Se3, Se3) {
        let dx = Vector6::from_fn(|i, _| delta[i]);
        let dy = Vector6::from_fn(|i, _| delta[6 + i]);
        (Se3::exp(&dx) * *x, Se3::exp(&dy) * *y)
    }
    fn parameter_name(&self, index: usize) -> String {
        let (t, i) = if index < 6 { ("X", index) } else { ("Y", index - 6) };
        format!("{t} {}", ["ω_x", "ω_y", "ω_z", "v_x", "v_y", "v_z"][i])
    }
}

/// The 99 % quantile of χ²(k) by Wilson–Hilferty, `k·(1 − a + z·√a)³` with `a = 2/(9k)` and
/// `z = 2.3263` the normal 99 % quantile (within 1 % of the exact value for k ≥ 3).
pub fn chi2_quantile_99(k: usize) -> f64 {
    let k = k.max(1) as f64;
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + 2.326_347_874_040_841 * a.sqrt()).powi(3)
}

/// Standard deviations of a 6×6 left-perturbation covariance: `(rotation rad, translation)` per
/// axis of the parent frame.
pub fn std_devs(covariance: &Matrix6<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let s = covariance.diagonal().map(|v| v.max(0.0).sqrt());
    (Vector3::new(s[0], s[1], s[2]), Vector3::new(s[3], s[4], s[5]))
}

/// The largest standard deviation of the rotation (rad) and of the translation of a 6×6
/// left-perturbation covariance, with the directions (unit vectors in the parent frame).
pub fn worst_directions(covariance: &Matrix6<f64>) -> ((f64, Vector3<f64>), (f64, Vector3<f64>)) {
    let worst = |m: Matrix3<f64>| {
        let eig = m.symmetric_eigen();
        let k = eig.eigenvalues.imax();
        (
            eig.eigenvalues[k].max(0.0).sqrt(),
            eig.eigenvectors.column(k).into_owned(),
        )
    };
    (
        worst(covariance.fixed_view::<3, 3>(0, 0).into_owned()),
        worst(covariance.fixed_view::<3, 3>(3, 3).into_owned()),
    )
}
