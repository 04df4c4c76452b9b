//! Averaging rigid transforms estimated in several configurations (paper eq. 12–14).
//!
//! The translation mean is always the arithmetic mean. The rotation mean is one of:
//!
//! * [`MeanMethod::Rodrigues`]: the paper's eq. 13, `exp(Σ log(R_i) / n)`, the arithmetic mean of
//!   the rotation vectors. Not invariant to a common rotation of the inputs and biased when they are
//!   far apart or near 180° (where rotation vectors flip sign); a warning says when that matters.
//! * [`MeanMethod::Chordal`]: the rotation nearest (Frobenius) to `Σ R_i / n`, by SVD. The
//!   maximum-likelihood mean for isotropic matrix noise; same as Markley's quaternion average.
//! * [`MeanMethod::Geodesic`]: the Karcher mean minimizing `Σ |log(Rᵀ R_i)|²`, by Gauss–Newton
//!   from the chordal mean.

use std::fmt;
use std::str::FromStr;

use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::error::{Error, InputError};
use crate::geometry::{Se3, so3};

/// How to average rotations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MeanMethod {
    /// Arithmetic mean of the rotation vectors (paper eq. 13).
    Rodrigues,
    /// SO(3) projection of the arithmetic mean of the rotation matrices.
    Chordal,
    /// Karcher (geodesic L2) mean.
    Geodesic,
}

impl MeanMethod {
    /// Name used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            MeanMethod::Rodrigues => "rodrigues",
            MeanMethod::Chordal => "chordal",
            MeanMethod::Geodesic => "geodesic",
        }
    }
}

impl fmt::Display for MeanMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for MeanMethod {
    type Err = InputError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "rodrigues" => Ok(MeanMethod::Rodrigues),
            "chordal" => Ok(MeanMethod::Chordal),
            "geodesic" | "karcher" => Ok(MeanMethod::Geodesic),
            _ => {
                Err(InputError::new(format!("unknown averaging method `{s}`"))
                    .help("use rodrigues, chordal or geodesic"))
            }
        }
    }
}

/// How far one input is from the mean.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Deviation {
    /// Rotation angle between the input and the mean, degrees.
    pub rotation_deg: f64,
    /// Distance between the input's translation and the mean translation (input units).
    pub translation: f64,
}

impl Deviation {
    /// How far `t` is from `reference`: `|log(R_refᵀ·R_t)|` in degrees and the distance between
    /// the translations.
    pub fn between(reference: &Se3, t: &Se3) -> Self {
        Self {
            rotation_deg: so3::angle_between(&reference.rotation, &t.rotation).to_degrees(),
            translation: (t.translation - reference.translation).norm(),
        }
    }
}

/// The mean of several transforms with the spread of the inputs around it.
#[derive(Debug, Clone, PartialEq)]
pub struct Mean {
    /// The mean transform.
    pub mean: Se3,
    /// The rotation-averaging method used.
    pub method: MeanMethod,
    /// One deviation per input, in input order.
    pub deviations: Vec<Deviation>,
    /// Root mean square of the rotation deviations, degrees.
    pub rms_rotation_deg: f64,
    /// Root mean square of the translation deviations.
    pub rms_translation: f64,
    /// Things the user should know (a biased Rodrigues mean, a slow Karcher iteration).
    pub warnings: Vec<String>,
}

/// Largest angle (deg) by which the Rodrigues mean may differ from the geodesic mean before a
/// warning is given.
const RODRIGUES_BIAS_WARNING_DEG: f64 = 0.01;

/// Mean of rotations; see the module documentation for the methods.
pub fn mean_rotation(rotations: &[Rotation3<f64>], method: MeanMethod) -> Result<(Rotation3<f64>, Vec<String>), Error> {
    if rotations.is_empty() {
        return Err(InputError::new("no rotations to average").into());
    }
    let mut warnings = Vec::new();
    let mean = match method {
        MeanMethod::Rodrigues => {
            let near_pi = rotations.iter().map(so3::angle).fold(0.0, f64::max);
            let sum: Vector3<f64> = rotations.iter().map(so3::log).sum();
            let mean = so3::exp(&(sum / rotations.len() as f64));
            if near_pi > 170f64.to_radians() {
                warnings.push(format!(
                    "an input rotates by {:.1}°, close to 180° where rotation vectors flip sign: the Rodrigues mean is unreliable; use chordal or geodesic",
                    near_pi.to_degrees()
                ));
            } else if let Ok(geodesic) = karcher_mean(rotations, &mut Vec::new()) {
                let bias = so3::angle_between(&mean, &geodesic).to_degrees();
                if bias > RODRIGUES_BIAS_WARNING_DEG {
                    warnings.push(format!(
                        "the inputs are far apart: the Rodrigues mean is {bias:.3}° away from the geodesic mean; use chordal or geodesic"
                    ));
                }
            }
            mean
        }
        MeanMethod::Chordal => chordal_mean(rotations)?,
        MeanMethod::Geodesic => karcher_mean(rotations, &mut warnings)?,
    };
    Ok((mean, warnings))
}

fn chordal_mean(rotations: &[Rotation3<f64>]) -> Result<Rotation3<f64>, Error> {
    let sum: Matrix3<f64> = rotations.iter().map(|r| *r.matrix()).sum();
    let m = sum / rotations.len() as f64;
    let svd = m.svd(true, true);
    let (u, v_t) = (svd.u.expect("u requested"), svd.v_t.expect("v_t requested"));
    let mut s = svd.singular_values;
    let d = (u * v_t).determinant().signum();
    // Unique only if σ₂ + d·σ₃ > 0 (σ sorted descending).
    s.as_mut_slice().sort_by(|a, b| b.total_cmp(a));
    if s[1] + d * s[2] < 1e-9 {
        return Err(Error::degenerate(
            "the chordal mean rotation",
            format!(
                "the rotations are spread so widely that the mean of their matrices has singular values {:.3e}, {:.3e}, {:.3e}; \
                 no unique nearest rotation exists",
                s[0], s[1], s[2]
            ),
        ));
    }
    // The sign correction goes on the direction of the smallest singular value (nalgebra does
    // not promise an order).
    let idx_min = svd.singular_values.imin();
    let mut c = Matrix3::identity();
    c[(idx_min, idx_min)] = d;
    Ok(Rotation3::from_matrix_unchecked(u * c * v_t))
}

fn karcher_mean(rotations: &[Rotation3<f64>], warnings: &mut Vec<String>) -> Result<Rotation3<f64>, Error> {
    // The iteration starts from the chordal mean: its failure is the geodesic mean's.
    let mut mean = chordal_mean(rotations).map_err(|e| match e {
        Error::Degenerate { reason, .. } => Error::degenerate(
            "the geodesic mean rotation",
            format!("{reason} (the iteration's start, the chordal mean, is undefined)"),
        ),
        other => other,
    })?;
    let n = rotations.len() as f64;
    for _ in 0..100 {
        let step: Vector3<f64> = rotations
            .iter()
            .map(|r| so3::log(&(mean.inverse() * r)))
            .sum::<Vector3<f64>>()
            / n;
        mean *= so3::exp(&step);
        if step.norm() < 1e-15 {
            let farthest = rotations
                .iter()
                .map(|r| so3::angle_between(&mean, r))
                .fold(0.0, f64::max);
            if farthest > std::f64::consts::FRAC_PI_2 {
                warnings.push(format!(
                    "an input is {:.1}° from the geodesic mean: beyond 90° the Karcher mean need not be unique",
                    farthest.to_degrees()
                ));
            }
            return Ok(mean);
        }
    }
    warnings.push("the geodesic (Karcher) mean did not converge to 1e-15 rad in 100 iterations".to_string());
    Ok(mean)
}

/// Mean of rigid transforms: rotation by `method`, translation by the arithmetic mean, with each
/// input's deviation from the result.
pub fn mean(transforms: &[Se3], method: MeanMethod) -> Result<Mean, Error> {
    let rotations: Vec<Rotation3<f64>> = transforms.iter().map(|t| t.rotation).collect();
    let (rotation, warnings) = mean_rotation(&rotations, method)?;
    let translation = transforms.iter().map(|t| t.translation).sum::<Vector3<f64>>() / transforms.len() as f64;
    let mean = Se3::new(rotation, translation);
    let deviations: Vec<Deviation> = transforms.iter().map(|t| Deviation::between(&mean, t)).collect();
    let n = deviations.len() as f64;
    let rms = |f: fn(&Deviation) -> f64| (deviations.iter().map(|d| f(d).powi(2)).sum::<f64>() / n).sqrt();
    Ok(Mean {
        mean,
        method,
        rms_rotation_deg: rms(|d| d.rotation_deg),
        rms_translation: rms(|d| d.translation),
        deviations,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn spread_around(center: &Vector3<f64>, amplitude: f64) -> Vec<Rotation3<f64>> {
        [
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(-0.5, 0.8, 0.1),
            Vector3::new(-0.5, -0.8, -0.1),
        ]
        .iter()
        .map(|d| so3::exp(center) * so3::exp(&(d * amplitude)))
        .collect()
    }

    #[test]
    fn a_failing_geodesic_mean_names_itself() {
        // The identity and the half turns about x, y, z: the matrices sum to zero.
        let half = |axis: Vector3<f64>| Rotation3::from_scaled_axis(axis * std::f64::consts::PI);
        let rotations = [
            Rotation3::identity(),
            half(Vector3::x()),
            half(Vector3::y()),
            half(Vector3::z()),
        ];
        let e = mean_rotation(&rotations, MeanMethod::Geodesic).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("the geodesic mean rotation cannot be determined"),
            "{e}"
        );
        let e = mean_rotation(&rotations, MeanMethod::Chordal).unwrap_err();
        assert!(e.to_string().starts_with("the chordal mean rotation"), "{e}");
    }

    #[test]
    fn identical_inputs_average_to_themselves() {
        let r = so3::exp(&Vector3::new(0.2, -0.4, 1.0));
        for method in [MeanMethod::Rodrigues, MeanMethod::Chordal, MeanMethod::Geodesic] {
            let (m, w) = mean_rotation(&[r, r, r], method).unwrap();
            assert!(so3::angle_between(&m, &r) < 1e-14, "{method}");
            assert!(w.is_empty(), "{method}: {w:?}");
        }
    }

    #[test]
    fn geodesic_mean_is_stationary() {
        let rs = spread_around(&Vector3::new(0.3, 0.1, -2.0), 0.3);
        let (m, _) = mean_rotation(&rs, MeanMethod::Geodesic).unwrap();
        let residual: Vector3<f64> = rs.iter().map(|r| so3::log(&(m.inverse() * r))).sum();
        assert!(residual.norm() < 1e-14, "{residual:?}");
    }

    #[test]
    fn rodrigues_bias_is_reported_for_far_apart_inputs() {
        let rs = spread_around(&Vector3::new(0.0, 0.0, 2.5), 0.6);
        let (_, w) = mean_rotation(&rs, MeanMethod::Rodrigues).unwrap();
        assert!(w.iter().any(|m| m.contains("far apart")), "{w:?}");
        let near_pi = spread_around(&Vector3::new(0.0, 0.0, 3.1), 0.02);
        let (_, w) = mean_rotation(&near_pi, MeanMethod::Rodrigues).unwrap();
        assert!(w.iter().any(|m| m.contains("180°")), "{w:?}");
    }

    #[test]
    fn opposite_rotations_have_no_chordal_mean() {
        let rs = [Rotation3::identity(), so3::axis_rotation(0, std::f64::consts::PI)];
        let e = mean_rotation(&rs, MeanMethod::Chordal).unwrap_err();
        assert_eq!(e.exit_code(), 1, "{e}");
    }

    #[test]
    fn deviations_of_a_pair_are_symmetric() {
        let a = Se3::from_rotvec_translation(&Vector3::new(0.0, 0.0, 0.1), &Vector3::new(0.0, 0.0, 0.0));
        let b = Se3::from_rotvec_translation(&Vector3::new(0.0, 0.0, -0.1), &Vector3::new(2.0, 0.0, 0.0));
        let m = mean(&[a, b], MeanMethod::Geodesic).unwrap();
        assert_relative_eq!(m.mean.translation, Vector3::new(1.0, 0.0, 0.0), epsilon = 1e-15);
        assert_relative_eq!(m.deviations[0].rotation_deg, 0.1f64.to_degrees(), epsilon = 1e-12);
        assert_relative_eq!(m.deviations[1].translation, 1.0, epsilon = 1e-15);
        assert!(mean(&[], MeanMethod::Chordal).is_err());
    }
}
