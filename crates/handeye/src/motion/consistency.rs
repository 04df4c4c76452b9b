//! The consistency test of a motion-based result: are the station residuals explained by the
//! noise the data show independently of the result?
//!
//! **Noise.** When both the robot's and the camera's errors are stated
//! ([`PoseSet::robot_errors`], [`PoseSet::camera_errors`]) and the result is the nonlinear one,
//! the test is that of [`StatedErrors`] (`rᵀΠr` against `χ²_0.99(6n − 12)`). Otherwise the
//! station noise is the one the screw invariants show ([`Observability::station_noise`]: per
//! axis `σ_r = σ_θ/√2`, `σ_t = σ_d/√2` from the disagreement of the motions' rotation angles and
//! pitches, floored at [`CheckOptions::noise_floor_deg`] and [`CheckOptions::noise_floor_mm`]).
//! The screw invariants do not depend on X, nor on the setup, nor on which of the two sides a
//! wrong pairing sits: they are the yardstick a wrong result cannot move.
//! With the robot's errors stated and the camera's not, the residuals tested are those of the
//! weighted solve that takes the pairs as independent ([`StationNoise::independent`]): the
//! correlated solve's own leave the part the shared DH errors explain, which this yardstick
//! cannot see.
//!
//! **Statistic.** `χ² = Σ_i (ρ_i²/σ_r² + τ_i²/σ_t²)` over the stations' residuals against Y
//! ([`Consistency`]: `ρ_i` rotation in rad, `τ_i` translation in mm), `dof = 6n − 12`. The
//! screw invariants see the noise along the screw axes only, and the translation residual also
//! carries each rotation error times its lever arm; so the data are refused only when
//! `χ² > κ·χ²_0.99(dof)` with the model tolerance `κ` ([`ConsistencyOptions::model_tolerance`],
//! default 9: residuals 3× the predicted σ).
//!
//! **Likely cause.** When the test fails, the usual mistakes are tried on the same data with
//! Park's closed form, and the first one whose residuals pass is named: the other `setup`,
//! a pairing shifted by one (robot pose `i` with camera pose `i ± 1`), the camera's
//! translations in another unit (×10, ×25.4, ×1000 or their inverses).
//!
//! [`Observability::station_noise`]: crate::motion::checks::Observability::station_noise
//! [`CheckOptions::noise_floor_deg`]: crate::motion::CheckOptions::noise_floor_deg
//! [`CheckOptions::noise_floor_mm`]: crate::motion::CheckOptions::noise_floor_mm

use crate::error::Error;
use crate::motion::axxb::closed_form;
use crate::motion::checks::MotionReport;
use crate::motion::method::AxxbMethod;
use crate::motion::pairs::{Consistency, PosePair, PoseSet, Setup};
use crate::motion::solution::StationNoise;
use crate::motion::stations::chi2_quantile_99;

/// Options of the consistency test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConsistencyOptions {
    /// `κ`: the data are refused when `χ² > κ·χ²_0.99(dof)` (default 9).
    pub model_tolerance: f64,
}

impl Default for ConsistencyOptions {
    fn default() -> Self {
        Self { model_tolerance: 9.0 }
    }
}

/// The noise the residuals were tested against.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum TestedNoise {
    /// The robot's and the camera's stated errors (the test of [`StatedErrors`]).
    ///
    /// [`StatedErrors`]: crate::motion::StatedErrors
    Stated,
    /// The station noise the screw invariants show: 1σ per axis, rotation (deg) and
    /// translation (mm).
    ScrewInvariants {
        /// Rotation, degrees.
        rotation_deg: f64,
        /// Translation, mm.
        translation_mm: f64,
    },
}

/// One station's share of the statistic.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PairDisagreement {
    /// The pair's id.
    pub id: String,
    /// Its rotation residual against Y, degrees.
    pub rotation_deg: f64,
    /// Its translation residual against Y, mm.
    pub translation_mm: f64,
    /// `ρ²/σ_r² + τ²/σ_t²` (with stated errors: the same with the screw-invariant noise, for
    /// the ranking only).
    pub chi2: f64,
}

/// The outcome of the consistency test.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ConsistencyTest {
    /// What the residuals were tested against.
    pub noise: TestedNoise,
    /// `χ²`.
    pub chi2: f64,
    /// `6n − 12`.
    pub dof: usize,
    /// The limit `κ·χ²_0.99(dof)` (with stated errors `χ²_0.99(dof)`).
    pub threshold: f64,
    /// `χ² ≤ threshold`.
    pub consistent: bool,
    /// The stations that disagree most, worst first (at most 5).
    pub worst: Vec<PairDisagreement>,
    /// The likely cause where it can be named (only when not consistent).
    pub likely_cause: Option<String>,
}

impl ConsistencyTest {
    /// The [`Error::Inconsistent`] of a failed test. `what` names the result.
    pub fn error(&self, what: &str) -> Error {
        let worst: Vec<String> = self
            .worst
            .iter()
            .take(3)
            .map(|p| format!("{} ({:.3}° / {:.3} mm)", p.id, p.rotation_deg, p.translation_mm))
            .collect();
        let against = match self.noise {
            TestedNoise::Stated => "the robot's and the camera's stated errors".to_string(),
            TestedNoise::ScrewInvariants {
                rotation_deg,
                translation_mm,
            } => {
                format!("the station noise the screw invariants show ({rotation_deg:.3}° / {translation_mm:.3} mm, 1σ)")
            }
        };
        Error::inconsistent(
            format!("{what} (AX=XB residuals)"),
            format!(
                "the residuals give χ² = {:.1} for {} degrees of freedom against {against}, limit {:.1}; the pairs that \
                 disagree most: {}. Set CalibrateOptions::accept_inconsistent to get the estimate anyway",
                self.chi2,
                self.dof,
                self.threshold,
                worst.join(", ")
            ),
            self.likely_cause.clone(),
        )
    }
}

/// Test the residuals `c` of a result on `set` (see the module documentation).
pub fn test_consistency(
    set: &PoseSet,
    c: &Consistency,
    noise: Option<&StationNoise>,
    report: &MotionReport,
    options: &ConsistencyOptions,
) -> ConsistencyTest {
    let (sr, st) = report.observability.station_noise;
    let independent = noise
        .and_then(|n| n.independent)
        .map(|(x, y)| set.consistency_with(&x, &y));
    let (chi2, worst) = screw_chi2(independent.as_ref().unwrap_or(c), sr, st);
    let dof = (6 * set.pairs.len()).saturating_sub(12).max(1);
    let (noise, chi2, dof, threshold) = match noise.and_then(|n| n.stated) {
        Some(s) => (
            TestedNoise::Stated,
            s.chi2,
            s.dof.max(1),
            chi2_quantile_99(s.dof.max(1)),
        ),
        None => (
            TestedNoise::ScrewInvariants {
                rotation_deg: sr.to_degrees(),
                translation_mm: st,
            },
            chi2,
            dof,
            options.model_tolerance * chi2_quantile_99(dof),
        ),
    };
    let consistent = chi2.is_finite() && chi2 <= threshold;
    let likely_cause = (!consistent)
        .then(|| likely_cause(set, sr, st, threshold / dof as f64))
        .flatten();
    ConsistencyTest {
        noise,
        chi2,
        dof,
        threshold,
        consistent,
        worst,
        likely_cause,
    }
}

/// `χ²` of residuals against per-axis station noise `(σ_r rad, σ_t mm)`, and the stations
/// ranked by their share (at most 5).
fn screw_chi2(c: &Consistency, sr: f64, st: f64) -> (f64, Vec<PairDisagreement>) {
    let mut shares: Vec<PairDisagreement> = c
        .pairs
        .iter()
        .map(|p| PairDisagreement {
            id: p.id.clone(),
            rotation_deg: p.rotation_deg,
            translation_mm: p.translation,
            chi2: (p.rotation_deg.to_radians() / sr).powi(2) + (p.translation / st).powi(2),
        })
        .collect();
    let chi2 = shares.iter().map(|p| p.chi2).sum();
    shares.sort_by(|a, b| b.chi2.total_cmp(&a.chi2));
    shares.truncate(5);
    (chi2, shares)
}

/// `χ²/dof` of Park's closed form on `set` against the noise `(sr, st)`; `None` when it cannot
/// be computed.
fn park_chi2_per_dof(set: &PoseSet, sr: f64, st: f64) -> Option<f64> {
    if set.pairs.len() < 3 {
        return None;
    }
    let x = closed_form(AxxbMethod::Park, &set.motions(), 2.0, &set.setup.x_name()).ok()?;
    let c = set.consistency(&x).ok()?;
    let dof = (6 * set.pairs.len()).saturating_sub(12).max(1);
    Some(screw_chi2(&c, sr, st).0 / dof as f64)
}

/// The first usual mistake whose correction makes the residuals pass `χ²/dof ≤ limit`.
fn likely_cause(set: &PoseSet, sr: f64, st: f64, limit: f64) -> Option<String> {
    let passes = |s: &PoseSet| park_chi2_per_dof(s, sr, st).is_some_and(|v| v <= limit);
    let other = match set.setup {
        Setup::EyeInHand => Setup::EyeToHand,
        Setup::EyeToHand => Setup::EyeInHand,
    };
    let swapped = PoseSet {
        setup: other,
        ..set.clone()
    };
    if passes(&swapped) {
        return Some(format!(
            "the residuals fit {} (the pairs say {}): check `setup`",
            other.name(),
            set.setup.name()
        ));
    }
    for shift in [1isize, -1] {
        if let Some(s) = shifted(set, shift)
            && passes(&s)
        {
            return Some(format!(
                "the pairing looks shifted by one: each robot pose fits the camera pose {} it (check how the two \
                 streams were matched)",
                if shift > 0 { "after" } else { "before" }
            ));
        }
    }
    for factor in [10.0, 0.1, 25.4, 1.0 / 25.4, 1000.0, 0.001] {
        let scaled = PoseSet {
            pairs: set
                .pairs
                .iter()
                .map(|p| PosePair {
                    camera_from_target: p.camera_from_target.scale_translation(factor),
                    camera_covariance: None,
                    ..p.clone()
                })
                .collect(),
            camera_errors: None,
            ..set.clone()
        };
        if passes(&scaled) {
            return Some(format!(
                "the camera's translations fit the robot's when multiplied by {factor}: they look like another unit \
                 (state each side's `units`)"
            ));
        }
    }
    None
}

/// Robot pose `i` paired with camera pose `i + shift` (the pairs that exist).
fn shifted(set: &PoseSet, shift: isize) -> Option<PoseSet> {
    let n = set.pairs.len() as isize;
    let pairs: Vec<PosePair> = (0..n)
        .filter(|&i| (0..n).contains(&(i + shift)))
        .map(|i| {
            let (r, c) = (&set.pairs[i as usize], &set.pairs[(i + shift) as usize]);
            PosePair::new(r.id.clone(), r.base_from_flange, c.camera_from_target)
        })
        .collect();
    (pairs.len() >= 3).then(|| PoseSet {
        pairs,
        robot_errors: None,
        camera_errors: None,
        ..set.clone()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Se3;
    use crate::io::LengthUnit;
    use crate::motion::checks::{CheckOptions, check_motions};
    use nalgebra::Vector3;

    fn t(w: [f64; 3], p: [f64; 3]) -> Se3 {
        Se3::from_rotvec_translation(&Vector3::from(w), &Vector3::from(p))
    }

    /// Exact eye-to-hand stations: `base_from_camera = X`, `flange_from_target = Y`.
    fn eye_to_hand(n: usize) -> PoseSet {
        let x = t([0.2, -2.5, 0.3], [900.0, 200.0, 600.0]);
        let y = t([0.1, 0.4, -0.2], [10.0, -20.0, 90.0]);
        let pairs = (0..n)
            .map(|k| {
                let f = k as f64;
                let robot = t(
                    [0.6 * (1.3 * f).sin(), 0.5 * (0.7 * f).cos(), 0.7 * (0.4 * f).sin()],
                    [450.0 + 60.0 * (0.9 * f).sin(), 80.0 * f.cos(), 400.0 + 30.0 * f.sin()],
                );
                // C = X⁻¹·F·Y (camera_from_target).
                PosePair::new(format!("p{k}"), robot, x.inverse() * robot * y)
            })
            .collect();
        PoseSet::new(Setup::EyeToHand, LengthUnit::Millimetre, pairs).unwrap()
    }

    #[test]
    fn a_wrong_setup_fails_the_test_and_names_setup() {
        let mut set = eye_to_hand(12);
        set.setup = Setup::EyeInHand;
        let report = check_motions(&set, &CheckOptions::default()).unwrap();
        let x = closed_form(AxxbMethod::Park, &set.motions(), 2.0, "x").unwrap();
        let c = set.consistency(&x).unwrap();
        let test = test_consistency(&set, &c, None, &report, &ConsistencyOptions::default());
        assert!(!test.consistent, "{test:?}");
        let cause = test.likely_cause.clone().unwrap();
        assert!(cause.contains("eye_to_hand") && cause.contains("`setup`"), "{cause}");
        assert!(matches!(test.error("x"), Error::Inconsistent { .. }));
    }

    #[test]
    fn exact_data_pass_the_test() {
        let set = eye_to_hand(12);
        let report = check_motions(&set, &CheckOptions::default()).unwrap();
        let x = closed_form(AxxbMethod::Park, &set.motions(), 2.0, "x").unwrap();
        let test = test_consistency(&set, &set.consistency(&x).unwrap(), None, &report, &Default::default());
        assert!(test.consistent && test.chi2 < 1e-6, "{test:?}");
        assert_eq!(test.dof, 60);
    }

    #[test]
    fn a_pairing_shifted_by_one_is_named() {
        let set = eye_to_hand(14);
        let shifted_set = shifted(&set, 1).unwrap();
        let report = check_motions(&shifted_set, &CheckOptions::default());
        // The screw invariants may already refuse it (exit 1 too); if not, the test names the shift.
        match report {
            Err(e) => assert!(matches!(e, Error::Degenerate { .. }), "{e}"),
            Ok(report) => {
                let x = closed_form(AxxbMethod::Park, &shifted_set.motions(), 2.0, "x").unwrap();
                let c = shifted_set.consistency(&x).unwrap();
                let test = test_consistency(&shifted_set, &c, None, &report, &Default::default());
                assert!(!test.consistent, "{test:?}");
                assert!(test.likely_cause.unwrap().contains("shifted by one"));
            }
        }
    }
}
