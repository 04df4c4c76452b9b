//! First-order uncertainty of rigid transforms, propagated through products and inverses.
//!
//! A transform estimate `T̂` with covariance `Σ` means `T = exp(δ)·T̂`, `δ = (ω, v) ~ N(0, Σ)`:
//! the perturbation acts on the left, in the parent frame, tangent order rotation first (as
//! [`crate::geometry::Se3::exp`]). For independent factors,
//!
//! ```text
//! A·B:  Σ = Σ_A + Ad_A·Σ_B·Ad_Aᵀ        (exp(δ_A)·A·exp(δ_B)·B = exp(δ_A + Ad_A·δ_B)·A·B to first order)
//! T⁻¹:  Σ = Ad_{T⁻¹}·Σ_T·Ad_{T⁻¹}ᵀ       (since (exp(δ)·T)⁻¹ = exp(−Ad_{T⁻¹}·δ)·T⁻¹)
//! ```
//!
//! Per-axis standard deviations are reported in the parent frame: the rotation's from `Σ_ωω`,
//! the translation's from `Δt = ω × t + v`, i.e. `Σ_t = [−[t]× I]·Σ·[−[t]× I]ᵀ`.

pub mod budget;

use nalgebra::{DMatrix, Matrix3, Matrix3x6, Matrix6, Vector3};

use crate::geometry::{Frame, Se3, Transform, so3};

/// A transform estimate with its 6×6 covariance on the left tangent space `(ω [rad], v [mm])`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Uncertain<A: Frame, B: Frame> {
    /// The estimate `a_from_b`.
    pub transform: Transform<A, B>,
    /// `Σ` of `δ = (ω, v)` with `T = exp(δ)·T̂`.
    pub covariance: Matrix6<f64>,
}

impl<A: Frame, B: Frame> Uncertain<A, B> {
    /// An estimate with covariance `Σ`.
    pub fn new(transform: Transform<A, B>, covariance: Matrix6<f64>) -> Self {
        Self { transform, covariance }
    }

    /// An exactly known transform (zero covariance).
    pub fn exact(transform: Transform<A, B>) -> Self {
        Self {
            transform,
            covariance: Matrix6::zeros(),
        }
    }

    /// Independent isotropic errors: rotation σ (rad) about each axis and translation σ (mm)
    /// along each axis, both in the parent frame.
    pub fn isotropic(transform: Transform<A, B>, sigma_rotation_rad: f64, sigma_translation_mm: f64) -> Self {
        // Δt = ω × t + v  ⇒  v = Δt − ω × t; build Σ of (ω, v) from independent (ω, Δt).
        let t = transform.se3().translation;
        let mut j = Matrix6::identity();
        j.fixed_view_mut::<3, 3>(3, 0).copy_from(&so3::hat(&t));
        let mut s = Matrix6::zeros();
        s.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * sigma_rotation_rad.powi(2)));
        s.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(Matrix3::identity() * sigma_translation_mm.powi(2)));
        Self {
            transform,
            covariance: j * s * j.transpose(),
        }
    }

    /// `b_from_a` with its covariance `Ad_{T⁻¹}·Σ·Ad_{T⁻¹}ᵀ`.
    pub fn inverse(&self) -> Uncertain<B, A> {
        let inv = self.transform.inverse();
        let ad = inv.se3().adjoint();
        Uncertain {
            transform: inv,
            covariance: ad * self.covariance * ad.transpose(),
        }
    }

    /// Per-axis standard deviations in the parent frame: rotation (rad) and translation (mm).
    pub fn sigmas(&self) -> (Vector3<f64>, Vector3<f64>) {
        frame_sigmas(&self.covariance, self.transform.se3())
    }

    /// Covariances of the rotation vector error `ω` (rad²) and of the translation `t` (mm²),
    /// both in the parent frame.
    pub fn rotation_translation_covariance(&self) -> (Matrix3<f64>, Matrix3<f64>) {
        let t = self.transform.se3().translation;
        let mut j = Matrix3x6::zeros();
        j.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-so3::hat(&t)));
        j.fixed_view_mut::<3, 3>(0, 3).copy_from(&Matrix3::identity());
        let rot = self.covariance.fixed_view::<3, 3>(0, 0).into_owned();
        (rot, j * self.covariance * j.transpose())
    }
}

impl<A: Frame, B: Frame, C: Frame> std::ops::Mul<Uncertain<B, C>> for Uncertain<A, B> {
    type Output = Uncertain<A, C>;

    /// `a_from_c = a_from_b · b_from_c` with `Σ = Σ_A + Ad_A·Σ_B·Ad_Aᵀ` (independent factors).
    fn mul(self, rhs: Uncertain<B, C>) -> Uncertain<A, C> {
        let ad = self.transform.se3().adjoint();
        Uncertain {
            transform: self.transform * rhs.transform,
            covariance: self.covariance + ad * rhs.covariance * ad.transpose(),
        }
    }
}

/// Per-axis standard deviations of a transform `T` with covariance `Σ` on the left perturbation
/// `exp(δ)·T`, `δ = (ω, v)`: of the rotation error `ω` (rad) and of the translation error
/// `δt ≈ v − [t]×·ω` (mm), both in the parent frame.
pub fn frame_sigmas(covariance: &Matrix6<f64>, transform: &Se3) -> (Vector3<f64>, Vector3<f64>) {
    let (rotation, translation) = frame_covariances(covariance, transform);
    let sd = |v: f64| v.max(0.0).sqrt();
    (rotation.diagonal().map(sd), translation.diagonal().map(sd))
}

/// The 3×3 covariances of the rotation `ω` and of the translation's change `Δt = ω × t + v`
/// (`Σ_t = [−[t]× I]·Σ·[−[t]× I]ᵀ`), in the parent frame.
fn frame_covariances(covariance: &Matrix6<f64>, transform: &Se3) -> (Matrix3<f64>, Matrix3<f64>) {
    let mut j = Matrix3x6::zeros();
    j.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(-so3::hat(&transform.translation)));
    j.fixed_view_mut::<3, 3>(0, 3).copy_from(&Matrix3::identity());
    (
        covariance.fixed_view::<3, 3>(0, 0).into_owned(),
        j * covariance * j.transpose(),
    )
}

/// `χ²₃(0.95)`: 95 % of a 3-D normal lies inside `√7.8147 = 2.80` standard ellipsoids.
pub const CHI2_3_95: f64 = 7.814_727_903_251_178;

/// A 95 % region of a 3-D error: the ellipsoid `xᵀΣ⁻¹x ≤ χ²₃(0.95)`, as its semi-axes (largest
/// first) and their unit directions (columns, in the same order).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Region95 {
    /// Semi-axis lengths `√(χ²₃(0.95)·λ_k)`.
    pub semi_axes: Vector3<f64>,
    /// Unit directions, one column per semi-axis.
    pub directions: Matrix3<f64>,
}

impl Region95 {
    /// The region of a 3×3 covariance.
    pub fn of(covariance: &Matrix3<f64>) -> Self {
        let eig = covariance.symmetric_eigen();
        let mut order = [0usize, 1, 2];
        order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
        Self {
            semi_axes: Vector3::from_fn(|k, _| (CHI2_3_95 * eig.eigenvalues[order[k]].max(0.0)).sqrt()),
            directions: Matrix3::from_fn(|r, c| eig.eigenvectors[(r, order[c])]),
        }
    }
}

/// The 95 % regions of a transform's rotation (rad) and translation (its unit), in the parent
/// frame, from the 3×3 covariances of `ω` and of `Δt = ω × t + v` (as [`frame_sigmas`]).
pub fn frame_regions_95(covariance: &Matrix6<f64>, transform: &Se3) -> (Region95, Region95) {
    let (rotation, translation) = frame_covariances(covariance, transform);
    (Region95::of(&rotation), Region95::of(&translation))
}

/// The left-tangent error `log(T · T̂⁻¹)` of a sample `T` around an estimate `T̂`.
pub fn left_error(sample: &Se3, estimate: &Se3) -> nalgebra::Vector6<f64> {
    (*sample * estimate.inverse()).log()
}

/// First-order errors of a set of poses that share error sources: the left error of pose `i`
/// is `a_i = K_i·p + n_i`, with `p` the shared parameters' error (`Cov(p) = P`) and `n_i` the
/// pose's own (`Cov(n_i) = N_i`), so that `Cov(a_i, a_j) = K_i·P·K_jᵀ + δ_ij·N_i`. Robot flange
/// poses from a kinematic model ([`crate::robot::KinematicModel::pose_errors`]: `p` the DH
/// errors, base frame) and board poses from one calibrated camera (`p` the intrinsics' error,
/// camera frame) have this form.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseErrors {
    /// `P`.
    pub parameter_covariance: DMatrix<f64>,
    /// `(K_i, N_i)` per pose, in the order of the poses.
    pub stations: Vec<(DMatrix<f64>, Matrix6<f64>)>,
}

impl PoseErrors {
    /// `Cov(a_i, a_j)`.
    pub fn covariance(&self, i: usize, j: usize) -> Matrix6<f64> {
        let (ki, ni) = &self.stations[i];
        let kj = &self.stations[j].0;
        let c = ki * &self.parameter_covariance * kj.transpose();
        let mut m = Matrix6::from_fn(|r, s| c[(r, s)]);
        if i == j {
            m += ni;
        }
        m
    }

    /// Errors independent between poses, with the covariances `own` (no shared parameters).
    pub fn uncorrelated(own: impl IntoIterator<Item = Matrix6<f64>>) -> PoseErrors {
        PoseErrors {
            parameter_covariance: DMatrix::zeros(0, 0),
            stations: own.into_iter().map(|n| (DMatrix::zeros(6, 0), n)).collect(),
        }
    }

    /// The same poses with their correlation dropped: each pose's own `Cov(a_i, a_i)`.
    pub fn independent(&self) -> PoseErrors {
        PoseErrors::uncorrelated((0..self.stations.len()).map(|i| self.covariance(i, i)))
    }

    /// The poses with the given indices only.
    pub fn subset(&self, indices: &[usize]) -> PoseErrors {
        PoseErrors {
            parameter_covariance: self.parameter_covariance.clone(),
            stations: indices.iter().map(|&i| self.stations[i].clone()).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Board, Camera, Flange, Tracker};
    use nalgebra::Vector6;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn normal(rng: &mut ChaCha8Rng) -> f64 {
        // Box–Muller.
        let (u1, u2): (f64, f64) = (rng.random::<f64>().max(1e-300), rng.random());
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }

    #[test]
    fn the_95_region_holds_95_percent_of_samples() {
        // Σ = L·Lᵀ, anisotropic and correlated.
        let l = Matrix3::new(2.0, 0.0, 0.0, 0.7, 0.5, 0.0, -0.3, 0.2, 0.1);
        let region = Region95::of(&(l * l.transpose()));
        assert!(region.semi_axes[0] >= region.semi_axes[1] && region.semi_axes[1] >= region.semi_axes[2]);
        assert!((region.directions.transpose() * region.directions - Matrix3::identity()).norm() < 1e-12);
        let mut rng = ChaCha8Rng::seed_from_u64(95);
        let n = 20_000;
        let inside = (0..n)
            .filter(|_| {
                let x = l * Vector3::new(normal(&mut rng), normal(&mut rng), normal(&mut rng));
                let u = region.directions.transpose() * x;
                (0..3).map(|k| (u[k] / region.semi_axes[k]).powi(2)).sum::<f64>() <= 1.0
            })
            .count();
        // Binomial σ of the fraction: 0.0015; 4σ.
        let fraction = inside as f64 / n as f64;
        assert!((fraction - 0.95).abs() < 0.006, "{fraction}");
    }

    fn sample<A: Frame, B: Frame>(u: &Uncertain<A, B>, rng: &mut ChaCha8Rng) -> Se3 {
        let l = u.covariance.cholesky().expect("positive definite").l();
        let z = Vector6::from_fn(|_, _| normal(rng));
        Se3::exp(&(l * z)) * *u.transform.se3()
    }

    fn t(w: [f64; 3], p: [f64; 3]) -> Se3 {
        Se3::from_rotvec_translation(&Vector3::from(w), &Vector3::from(p))
    }

    #[test]
    fn isotropic_sigmas_are_what_was_asked() {
        let u: Uncertain<Tracker, Flange> = Uncertain::isotropic(
            Transform::from_se3(t([1.0, 2.0, 0.5], [-262.9, -320.8, 2351.0])),
            1e-3,
            0.065,
        );
        let (r, tr) = u.sigmas();
        assert!((r - Vector3::repeat(1e-3)).abs().max() < 1e-15);
        assert!((tr - Vector3::repeat(0.065)).abs().max() < 1e-12);
    }

    /// The static chain's propagated covariance against Monte Carlo (2000 seeded samples).
    #[test]
    fn chain_covariance_matches_monte_carlo() {
        let tf: Uncertain<Tracker, Flange> = Uncertain::isotropic(
            Transform::from_se3(t([1.2, -0.4, 2.0], [-262.9, -320.8, 2351.0])),
            2e-4,
            0.065,
        );
        let tb: Uncertain<Tracker, Board> = Uncertain::isotropic(
            Transform::from_se3(t([-1.5, 0.2, 0.1], [27.2, 535.1, 2270.9])),
            3e-4,
            0.08,
        );
        let cb: Uncertain<Camera, Board> = Uncertain::isotropic(
            Transform::from_se3(t([2.8, 0.3, -0.2], [-9.2, 108.6, 777.8])),
            5e-4,
            0.3,
        );
        let fc = tf.inverse() * tb * cb.inverse();
        let mut rng = ChaCha8Rng::seed_from_u64(42);
        let n = 2000;
        let mut acc = Matrix6::zeros();
        for _ in 0..n {
            let s = sample(&tf, &mut rng).inverse() * sample(&tb, &mut rng) * sample(&cb, &mut rng).inverse();
            let e = left_error(&s, fc.transform.se3());
            acc += e * e.transpose();
        }
        let empirical = acc / n as f64;
        for i in 0..6 {
            let ratio = (empirical[(i, i)] / fc.covariance[(i, i)]).sqrt();
            assert!((ratio - 1.0).abs() < 0.06, "axis {i}: empirical/predicted σ = {ratio}");
        }
        let _: Uncertain<Flange, Camera> = fc;
    }
}
