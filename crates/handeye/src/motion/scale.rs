//! Unknown scale (`CalibrateOptions::estimate_scale`): the camera's translations are in an
//! unknown unit (monocular structure from motion, SLAM), metric = `s` × given. X and `s` are
//! solved together.
//!
//! **Closed form** ([`scale_closed_form`]). The rotation of AX=XB does not depend on `s`
//! (Park & Martin's, [`crate::motion::axxb`]); the translation equation of every motion becomes
//! linear in `(t_X, s)` (Andreff, Horaud & Espiau, *3DIM* 1999, the linear form with a scale):
//!
//! ```text
//! (R_A − I)·t_X − s·R_X·t_B = −t_A
//! ```
//!
//! solved in the least-squares sense. `s` is not determined when the camera's translations
//! vanish (the robot turns about the camera's origin) or are explained by `t_X` alone: the
//! normal matrix's Schur complement for `s` is then below [`SCALE_RANK_TOLERANCE`] of its
//! diagonal, and a negative `s` means the translations disagree in sign: both are
//! [`Error::Degenerate`], as is an `s` whose least-squares σ exceeds [`MAX_SCALE_RELATIVE_STD`]
//! of it (translations about as small as their noise).
//!
//! **Refinement** ([`refine_scale`]). The station residuals of [`crate::motion::nonlinear`] with
//! `C_i(s) = (R_Ci, s·t_Ci)`, over `(X, Y, s)` jointly, weighted by the noise model the
//! refinement estimated at the closed form's `s`; the covariance of `(X, s)` is
//! `(JᵀΣ⁻¹J)⁻¹` with Y marginalized. An `s` known to worse than [`MAX_SCALE_RELATIVE_STD`] is
//! refused as not determined.

use nalgebra::{DMatrix, DVector, Matrix3, Matrix3x4, Matrix4, Matrix6, Vector4, Vector6};

use crate::error::Error;
use crate::geometry::{Se3, so3};
use crate::motion::axxb::closed_form;
use crate::motion::method::AxxbMethod;
use crate::motion::nonlinear::{combine, refine_axxb, shapes, whitening_of};
use crate::motion::options::AxxbOptions;
use crate::motion::pairs::{Motion, PoseSet};
use crate::motion::solution::ValueStd;
use crate::solve::{self, Options, Problem, ResidualScale};

/// The Schur complement of `s` in the closed form's normal matrix, relative to its diagonal,
/// below which `s` counts as not determined.
pub const SCALE_RANK_TOLERANCE: f64 = 1e-9;

/// The largest relative standard deviation `σ_s / s` accepted.
pub const MAX_SCALE_RELATIVE_STD: f64 = 0.1;

/// The set with every camera translation multiplied by `s`.
pub fn scaled(set: &PoseSet, s: f64) -> PoseSet {
    let mut out = set.clone();
    for p in &mut out.pairs {
        p.camera_from_target = p.camera_from_target.scale_translation(s);
        if let Some(c) = &mut p.camera_covariance {
            // Translation rows and columns scale with s.
            let d = Matrix6::from_diagonal(&Vector6::new(1.0, 1.0, 1.0, s, s, s));
            *c = d * *c * d;
        }
    }
    out.camera_errors = None;
    out
}

fn not_determined(what: &str, why: &str) -> Error {
    Error::degenerate(
        what,
        format!(
            "the scale of the camera's translations is not determined: {why}; move the robot so that the camera \
             translates between poses (not only turns about its own origin), or give camera poses in a known unit \
             and turn off CalibrateOptions::estimate_scale"
        ),
    )
}

/// X and the scale `s` by the closed form of the module documentation, from `motions`.
pub fn scale_closed_form(motions: &[Motion], options: &AxxbOptions, what: &str) -> Result<(Se3, f64), Error> {
    let r = closed_form(AxxbMethod::Park, motions, options.min_rotation_deg, what)?.rotation;
    let mut n = Matrix4::<f64>::zeros();
    let mut b = Vector4::<f64>::zeros();
    for m in motions {
        let mut j = Matrix3x4::<f64>::zeros();
        j.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(m.a.rotation.matrix() - Matrix3::identity()));
        j.set_column(3, &(-(r * m.b.translation)));
        n += j.transpose() * j;
        b -= j.transpose() * m.a.translation;
    }
    let ntt = n.fixed_view::<3, 3>(0, 0).into_owned();
    let nts = n.fixed_view::<3, 1>(0, 3).into_owned();
    let nss = n[(3, 3)];
    let schur = ntt
        .try_inverse()
        .map(|inv| nss - (nts.transpose() * inv * nts)[0])
        .unwrap_or(0.0);
    if !(nss > 0.0 && schur > SCALE_RANK_TOLERANCE * nss) {
        return Err(not_determined(
            what,
            "the camera's translations are zero or explained by the translation of X alone",
        ));
    }
    let sol = n
        .cholesky()
        .map(|c| c.solve(&b))
        .filter(|v| v.iter().all(|x| x.is_finite()))
        .ok_or_else(|| not_determined(what, "the linear system is singular"))?;
    // The least-squares σ of s (the motions share stations, so this is optimistic): refused
    // when it is over MAX_SCALE_RELATIVE_STD of s.
    let rows = 3 * motions.len();
    let rss = (sol.transpose() * n * sol)[0] - 2.0 * sol.dot(&b)
        + motions.iter().map(|m| m.a.translation.norm_squared()).sum::<f64>();
    let var = rss.max(0.0) / (rows.saturating_sub(4).max(1) as f64);
    let std = n
        .try_inverse()
        .map_or(f64::INFINITY, |inv| (var * inv[(3, 3)]).max(0.0).sqrt());
    if sol[3] > 0.0 && (std.is_nan() || std > MAX_SCALE_RELATIVE_STD * sol[3]) {
        return Err(not_determined(
            what,
            &format!(
                "the closed form gives s = {:.4} ± {std:.4}, more than {:.0} % uncertain (the camera's translations are \
                 about as small as their noise)",
                sol[3],
                100.0 * MAX_SCALE_RELATIVE_STD
            ),
        ));
    }
    if sol[3] <= 0.0 {
        return Err(not_determined(
            what,
            &format!("the closed form gives s = {:.3e}, not positive (check `setup`)", sol[3]),
        ));
    }
    let x = Se3 {
        rotation: r,
        translation: sol.fixed_rows::<3>(0).into_owned(),
    };
    Ok((x, sol[3]))
}

/// The result of [`refine_scale`].
#[derive(Debug, Clone, PartialEq)]
pub struct ScaledRefinement {
    /// X, mm.
    pub x: Se3,
    /// Y, mm.
    pub y: Se3,
    /// `s` relative to the set's (metric = factor × the set's camera translations).
    pub factor: ValueStd,
    /// Covariance of X on the left perturbation (rad², mm²), `s` and Y marginalized.
    pub covariance_x: Matrix6<f64>,
}

/// Refine X, Y and a factor `k` on the camera's translations jointly (see the module
/// documentation), from the nonlinear estimate on `set` (already scaled by the closed form's
/// `s`, so that `k ≈ 1`).
pub fn refine_scale(set: &PoseSet, options: &AxxbOptions) -> Result<ScaledRefinement, Error> {
    let what = set.setup.x_name();
    let start = refine_axxb(set, options)?;
    let noise = start
        .noise
        .ok_or_else(|| Error::degenerate(&what, "no noise estimate"))?;
    let theta = noise.variances();
    let with_cov = noise.pose_covariance_scale.is_some();
    let whitening = shapes(set, &start.x, with_cov)
        .iter()
        .map(|g| whitening_of(&combine(g, &theta)))
        .collect::<Option<Vec<_>>>()
        .ok_or_else(|| Error::degenerate(&what, "the station noise model is not positive definite"))?;
    let problem = ScaledStations::new(set, whitening);
    let s = solve::minimize(&problem, (start.x, start.consistency.y, 1.0), &Options::default())?;
    let (x, y, k) = s.params;
    let cov = s
        .covariance(ResidualScale::Known(1.0))
        .map_err(|_| not_determined(&what, "the joint normal matrix of X, Y and s is singular"))?
        .matrix;
    let std = cov[(12, 12)].max(0.0).sqrt();
    if !(k.is_finite() && k > 0.0 && std.is_finite()) || std > MAX_SCALE_RELATIVE_STD * k {
        return Err(not_determined(
            &what,
            &format!(
                "the refinement gives s = {k:.4} ± {std:.4} relative to the closed form's (more than {:.0} %)",
                100.0 * MAX_SCALE_RELATIVE_STD
            ),
        ));
    }
    Ok(ScaledRefinement {
        x,
        y,
        factor: ValueStd { value: k, std },
        covariance_x: Matrix6::from_fn(|i, j| cov[(i, j)]),
    })
}

/// The station residuals with a factor `k` on the camera's translations: parameters
/// `(X, Y, k)`, tangent `(δx, δy, δk)`.
pub(crate) struct ScaledStations<'a> {
    set: &'a PoseSet,
    robot_inv: Vec<Se3>,
    whitening: Vec<Matrix6<f64>>,
}

impl<'a> ScaledStations<'a> {
    pub(crate) fn new(set: &'a PoseSet, whitening: Vec<Matrix6<f64>>) -> Self {
        Self {
            set,
            robot_inv: (0..set.pairs.len()).map(|i| set.robot_side(i).inverse()).collect(),
            whitening,
        }
    }

    /// `Δ_i = C_i(k)·Ĉ_i⁻¹` of every station.
    fn deltas(&self, x: &Se3, y: &Se3, k: f64) -> Vec<Se3> {
        let x_inv = x.inverse();
        self.robot_inv
            .iter()
            .zip(&self.set.pairs)
            .map(|(ai, p)| p.camera_from_target.scale_translation(k) * (x_inv * *ai * *y).inverse())
            .collect()
    }
}

impl Problem for ScaledStations<'_> {
    type Params = (Se3, Se3, f64);

    fn num_params(&self) -> usize {
        13
    }
    fn num_residuals(&self) -> usize {
        6 * self.set.pairs.len()
    }
    fn residual_blocks(&self) -> Vec<usize> {
        vec![6; self.set.pairs.len()]
    }
    fn residuals(&self, (x, y, k): &(Se3, Se3, f64), r: &mut DVector<f64>) {
        for (i, (d, w)) in self.deltas(x, y, *k).iter().zip(&self.whitening).enumerate() {
            let phi = so3::log(&d.rotation);
            let e = Vector6::new(phi.x, phi.y, phi.z, d.translation.x, d.translation.y, d.translation.z);
            r.fixed_rows_mut::<6>(6 * i).copy_from(&(w * e));
        }
    }
    /// As [`crate::motion::nonlinear`]'s for X and Y; `∂e/∂k = (0, t_Ci)`.
    fn jacobian(&self, (x, y, k): &(Se3, Se3, f64), j: &mut DMatrix<f64>) {
        let x_inv = x.inverse();
        let ad_x_inv = x_inv.adjoint();
        for (i, delta) in self.deltas(x, y, *k).iter().enumerate() {
            let phi = so3::log(&delta.rotation);
            let mut d = Matrix6::zeros();
            d.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(-so3::right_jacobian_inverse(&phi)));
            d.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-delta.rotation.matrix()));
            let wd = self.whitening[i] * d;
            j.view_mut((6 * i, 0), (6, 6)).copy_from(&(wd * (-ad_x_inv)));
            j.view_mut((6 * i, 6), (6, 6))
                .copy_from(&(wd * (x_inv * self.robot_inv[i]).adjoint()));
            let t = self.set.pairs[i].camera_from_target.translation;
            let dk = self.whitening[i] * Vector6::new(0.0, 0.0, 0.0, t.x, t.y, t.z);
            j.view_mut((6 * i, 12), (6, 1)).copy_from(&dk);
        }
    }
    fn retract(&self, (x, y, k): &(Se3, Se3, f64), delta: &DVector<f64>) -> (Se3, Se3, f64) {
        let dx = Vector6::from_fn(|i, _| delta[i]);
        let dy = Vector6::from_fn(|i, _| delta[6 + i]);
        (Se3::exp(&dx) * *x, Se3::exp(&dy) * *y, k + delta[12])
    }
    fn parameter_name(&self, index: usize) -> String {
        match index {
            12 => "s".to_string(),
            i if i < 6 => format!("X {}", ["ω_x", "ω_y", "ω_z", "v_x", "v_y", "v_z"][i]),
            i => format!("Y {}", ["ω_x", "ω_y", "ω_z", "v_x", "v_y", "v_z"][i - 6]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::LengthUnit;
    use crate::motion::pairs::{PosePair, Setup};
    use nalgebra::Vector3;

    fn t(w: [f64; 3], p: [f64; 3]) -> Se3 {
        Se3::from_rotvec_translation(&Vector3::from(w), &Vector3::from(p))
    }

    /// Noise-free stations with the camera's translations divided by `1/s`.
    fn set(s: f64, rotate_about_camera: bool) -> (PoseSet, Se3) {
        let x = t([0.1, -0.3, 1.2], [50.0, -30.0, 80.0]);
        let y = t([2.9, 0.2, -0.1], [600.0, 100.0, -50.0]);
        let pairs = (0..8)
            .map(|k| {
                let f = k as f64;
                let turn = t([0.5 * (1.3 * f).sin(), 0.4 * (0.7 * f).cos(), 0.3 * f], [0.0; 3]);
                let robot = if rotate_about_camera {
                    // Turn about the camera's origin: base_from_flange · X = const · turn.
                    t([0.2, 0.1, 0.0], [500.0, 0.0, 400.0]) * turn * x.inverse()
                } else {
                    t([0.0; 3], [400.0 + 30.0 * f.sin(), 40.0 * f.cos(), 500.0]) * turn
                };
                let c = x.inverse() * robot.inverse() * y;
                PosePair::new(format!("p{k}"), robot, c.scale_translation(1.0 / s))
            })
            .collect();
        (
            PoseSet::new(Setup::EyeInHand, LengthUnit::Millimetre, pairs).unwrap(),
            x,
        )
    }

    #[test]
    fn the_closed_form_recovers_x_and_s_exactly() {
        let (set, x) = set(0.37, false);
        let (xe, s) = scale_closed_form(&set.motions(), &AxxbOptions::default(), "X").unwrap();
        assert!((s / 0.37 - 1.0).abs() < 1e-10, "{s}");
        assert!(so3::angle_between(&xe.rotation, &x.rotation) < 1e-10);
        assert!((xe.translation - x.translation).norm() < 1e-8);
    }

    #[test]
    fn turning_about_the_camera_origin_leaves_s_undetermined() {
        let (set, _) = set(0.37, true);
        let e = scale_closed_form(&set.motions(), &AxxbOptions::default(), "X").unwrap_err();
        assert!(matches!(e, Error::Degenerate { .. }), "{e}");
        assert!(e.to_string().contains("scale"), "{e}");
    }

    #[test]
    fn analytic_jacobian_matches_finite_differences() {
        let (set, x) = set(0.5, false);
        let set = scaled(&set, 0.5);
        let w: Vec<Matrix6<f64>> = (0..set.pairs.len())
            .map(|k| Matrix6::from_fn(|i, j| if i == j { 1.0 + 0.1 * k as f64 } else { 0.02 }))
            .collect();
        let problem = ScaledStations::new(&set, w);
        let y = set.consistency(&x).unwrap().y;
        let x1 = t([0.02, -0.01, 0.03], [3.0, -2.0, 1.0]) * x;
        let check = solve::check_jacobian(&problem, &(x1, y, 1.03));
        assert!(check.is_within(1e-6), "{} at {:?}", check.max_error, check.worst);
    }
}
