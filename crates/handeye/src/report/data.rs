//! What the report derives from the typed results: the σ of a transform and the covariances of
//! its rotation and translation.

use nalgebra::{Matrix3, Matrix6, Vector3};

use crate::geometry::so3;
use crate::io::TransformOut;

/// Covariance of the translation vector `t` (mm²) of `T = exp(δ)·T̂`: `J Σ Jᵀ`, `J = [−t̂×, I]`.
pub fn translation_covariance(c: &Matrix6<f64>, t: &Vector3<f64>) -> Matrix3<f64> {
    let mut j = nalgebra::Matrix3x6::zeros();
    j.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-so3::hat(t)));
    j.fixed_view_mut::<3, 3>(0, 3).copy_from(&Matrix3::identity());
    j * c * j.transpose()
}

/// Covariance of the rotation perturbation ω (deg²).
pub fn rotation_covariance_deg(c: &Matrix6<f64>) -> Matrix3<f64> {
    c.fixed_view::<3, 3>(0, 0).into_owned() * (180.0 / std::f64::consts::PI).powi(2)
}

/// Per-axis 1σ of a transform: rotation (deg) and translation (its `units`), `None` without a
/// covariance.
pub fn sigmas(t: &TransformOut) -> Option<([f64; 3], [f64; 3])> {
    t.covariance.as_ref().map(|c| (c.std_rotation_deg, c.std_translation))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Se3;
    use crate::io::LengthUnit;

    #[test]
    fn sigmas_and_covariances_agree() {
        let mut c = Matrix6::zeros();
        c[(0, 0)] = 1e-6;
        c[(5, 5)] = 4.0;
        let t = Se3::identity();
        let out = TransformOut::with_covariance("a", "b", &t, Some(&c), LengthUnit::Millimetre).unwrap();
        let (r, s) = sigmas(&out).unwrap();
        assert!((r[0] - 1e-3_f64.to_degrees()).abs() < 1e-12);
        assert!((s[2] - 2.0).abs() < 1e-12);
        assert!((rotation_covariance_deg(&c)[(0, 0)].sqrt() - r[0]).abs() < 1e-12);
        assert!((translation_covariance(&c, &t.translation)[(2, 2)].sqrt() - s[2]).abs() < 1e-12);
        assert!(sigmas(&TransformOut::new("a", "b", &t, LengthUnit::Millimetre).unwrap()).is_none());
    }
}
