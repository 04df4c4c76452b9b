//! Split-half cross-validation of a motion-based calibration: does the stated covariance of X
//! explain how far the results from two disjoint halves of the stations are apart?
//!
//! Each of `k` seeded random halvings splits the stations into halves (`⌊n/2⌋` and `⌈n/2⌉`),
//! runs the workflow ([`calibrate_axxb`] or [`calibrate_axyb`], nonlinear method, the caller's
//! options, a failed consistency test accepted so that both halves are compared) on each, and
//! computes, with `X₁ = exp(δ₁)·X`, `X₂ = exp(δ₂)·X` (the covariance's left perturbation):
//!
//! ```text
//! δ = log(X₂·X₁⁻¹) ≈ δ₂ − δ₁,   Σ = Σ₁ + Σ₂
//! z_k = δ_k / √Σ_kk   (k = rx, ry, rz in rad; tx, ty, tz in mm)
//! m² = δᵀ·Σ⁻¹·δ      (mean 6 where the covariances are honest)
//! ```
//!
//! If the σ are honest each `z` has an RMS of 1 over the halvings. The halvings reuse the same
//! stations, so their `z` are correlated: 10 halvings scatter by about ±0.25 where σ is honest.
//! A half with too little rotation to determine X fails the cross-validation, naming the halving.

use std::collections::BTreeMap;

use nalgebra::{Matrix6, Vector6};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::camera::crossval::{EXPLAINED_RMS_Z, ParameterZOut, VerdictOut, in_halving, random_half, z_summaries};
use crate::error::{Error, InputError, Result};
use crate::geometry::Se3;
use crate::io::LengthUnit;
use crate::motion::calibrate::{CalibrateOptions, Selection, calibrate_axxb, calibrate_axyb};
use crate::motion::method::{AxxbMethod, AxybMethod};
use crate::motion::pairs::PoseSet;

/// The fewest stations cross-validated (two halves of 4).
pub const MIN_STATIONS: usize = 8;

/// The names of the components of `δ`, in order.
const COMPONENTS: [&str; 6] = ["rx", "ry", "rz", "tx", "ty", "tz"];

/// Which equation the stations are solved with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Equation {
    /// AX=XB over motions between stations.
    Axxb,
    /// AX=YB over the stations.
    Axyb,
}

/// Options of [`cross_validate_pairs`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PairsCrossValidationOptions {
    /// Number of random halvings (default 10).
    pub halvings: usize,
    /// Seed of the halvings (default 1).
    pub seed: u64,
}

impl Default for PairsCrossValidationOptions {
    fn default() -> Self {
        Self { halvings: 10, seed: 1 }
    }
}

/// The cross-validation of X (module documentation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PairsCrossValidationOut {
    /// Number of random halvings.
    pub halvings: usize,
    /// Their seed.
    pub seed: u64,
    /// The unit of the translations below (`tx, ty, tz`'s z are dimensionless).
    pub units: LengthUnit,
    /// Per component of `δ` (`rx, ry, rz, tx, ty, tz`), over the halvings.
    pub components: Vec<ParameterZOut>,
    /// `√(mean m² / 6)` over the halvings: 1 where the covariances are honest.
    pub rms_mahalanobis: f64,
    /// Median over the halvings of the rotation between the halves' X, degrees.
    pub median_rotation_deg: f64,
    /// Median over the halvings of the translation between the halves' X, in `units`.
    pub median_translation: f64,
    /// Each halving.
    pub halves: Vec<PairsHalvingOut>,
    /// Whether the covariances explain the disagreement: `rms_mahalanobis` at most
    /// [`EXPLAINED_RMS_Z`].
    pub verdict: VerdictOut,
}

/// One halving: its halves (pair ids), `z` per component, how far the halves' X are apart.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PairsHalvingOut {
    /// The pairs of the first half.
    pub first: Vec<String>,
    /// The pairs of the second half.
    pub second: Vec<String>,
    /// `z` per component.
    pub z: BTreeMap<String, f64>,
    /// `m = √(δᵀ·Σ⁻¹·δ)`.
    pub mahalanobis: f64,
    /// Rotation between the halves' X, degrees.
    pub rotation_deg: f64,
    /// Translation between the halves' X, in the document's `units`.
    pub translation: f64,
}

/// One halving before summary.
struct Halving {
    first: Vec<usize>,
    z: Vec<(String, f64)>,
    m2: f64,
    rotation_deg: f64,
    translation_mm: f64,
}

/// Cross-validate the covariance of X from `set`'s stations (module documentation), lengths
/// written in `unit`. Refuses fewer than [`MIN_STATIONS`] stations and zero halvings (input
/// errors, item `cross_validate`).
pub fn cross_validate_pairs(
    set: &PoseSet,
    equation: Equation,
    options: &CalibrateOptions,
    cv: &PairsCrossValidationOptions,
    unit: LengthUnit,
) -> Result<PairsCrossValidationOut> {
    let n = set.pairs.len();
    if n < MIN_STATIONS {
        return Err(InputError::new(format!(
            "{n} stations; the cross-validation needs at least {MIN_STATIONS} (two halves of {})",
            MIN_STATIONS / 2
        ))
        .item("cross_validate")
        .help("add stations or calibrate without cross-validation")
        .into());
    }
    if cv.halvings == 0 {
        return Err(InputError::new("the cross-validation needs at least one halving")
            .item("cross_validate")
            .into());
    }
    let options = CalibrateOptions {
        accept_inconsistent: true,
        ..*options
    };
    let mut rng = ChaCha8Rng::seed_from_u64(cv.seed);
    let halvings = (0..cv.halvings)
        .map(|i| halving(set, equation, &options, random_half(n, &mut rng)).map_err(|e| in_halving(e, i)))
        .collect::<Result<Vec<_>>>()?;
    Ok(summarize(set, cv, &halvings, unit))
}

/// X and its covariance from the stations `indices` of `set`.
fn solve_half(
    set: &PoseSet,
    equation: Equation,
    options: &CalibrateOptions,
    indices: &[usize],
) -> Result<(Se3, Matrix6<f64>)> {
    let half = set.subset(indices);
    let cal = match equation {
        Equation::Axxb => calibrate_axxb(&half, Selection::One(AxxbMethod::Nonlinear), options, None)?,
        Equation::Axyb => calibrate_axyb(&half, Selection::One(AxybMethod::Nonlinear), options, None)?,
    };
    let cov = cal
        .solution
        .covariance
        .ok_or_else(|| Error::degenerate("the cross-validation", "a half has no covariance of X"))?;
    Ok((cal.solution.x, cov))
}

/// Solve both halves of one halving and compare them.
fn halving(set: &PoseSet, equation: Equation, options: &CalibrateOptions, first: Vec<usize>) -> Result<Halving> {
    let second: Vec<usize> = (0..set.pairs.len()).filter(|i| !first.contains(i)).collect();
    let (x1, s1) = solve_half(set, equation, options, &first)?;
    let (x2, s2) = solve_half(set, equation, options, &second)?;
    let delta: Vector6<f64> = (x2 * x1.inverse()).log();
    let sum = s1 + s2;
    let info = sum
        .try_inverse()
        .filter(|m| m.iter().all(|v| v.is_finite()))
        .ok_or_else(|| Error::degenerate("the cross-validation", "the halves' covariances are singular"))?;
    let z = COMPONENTS
        .iter()
        .enumerate()
        .map(|(k, name)| (name.to_string(), delta[k] / sum[(k, k)].sqrt()))
        .collect();
    let d = x1.inverse() * x2;
    Ok(Halving {
        first,
        z,
        m2: (delta.transpose() * info * delta)[0],
        rotation_deg: d.rotvec().norm().to_degrees(),
        translation_mm: d.translation.norm(),
    })
}

/// The document of the halvings.
fn summarize(
    set: &PoseSet,
    cv: &PairsCrossValidationOptions,
    halvings: &[Halving],
    unit: LengthUnit,
) -> PairsCrossValidationOut {
    let components = z_summaries(halvings.iter().flat_map(|h| &h.z));
    let rms_mahalanobis = (halvings.iter().map(|h| h.m2).sum::<f64>() / (6.0 * halvings.len() as f64)).sqrt();
    let median = |f: &dyn Fn(&Halving) -> f64| crate::stats::median(&halvings.iter().map(f).collect::<Vec<_>>());
    PairsCrossValidationOut {
        halvings: halvings.len(),
        seed: cv.seed,
        units: unit,
        components,
        rms_mahalanobis,
        median_rotation_deg: median(&|h| h.rotation_deg),
        median_translation: median(&|h| h.translation_mm) / unit.in_mm(),
        halves: halvings.iter().map(|h| halving_out(set, h, unit)).collect(),
        verdict: verdict(rms_mahalanobis),
    }
}

/// One halving's document, its halves by pair id.
fn halving_out(set: &PoseSet, h: &Halving, unit: LengthUnit) -> PairsHalvingOut {
    let (first, second): (Vec<_>, Vec<_>) = set.pairs.iter().enumerate().partition(|(i, _)| h.first.contains(i));
    let ids = |v: Vec<(usize, &crate::motion::PosePair)>| v.into_iter().map(|(_, p)| p.id.clone()).collect();
    PairsHalvingOut {
        first: ids(first),
        second: ids(second),
        z: h.z.iter().cloned().collect(),
        mahalanobis: h.m2.sqrt(),
        rotation_deg: h.rotation_deg,
        translation: h.translation_mm / unit.in_mm(),
    }
}

/// The verdict of `m`'s RMS per degree of freedom (the six components together: a single
/// component's RMS over 10 correlated halvings scatters too much to judge by the largest).
fn verdict(m: f64) -> VerdictOut {
    let explained = m <= EXPLAINED_RMS_Z;
    VerdictOut {
        explained,
        understated_by: m,
        text: if explained {
            format!("the covariance of X explains the disagreement of the halves (RMS Mahalanobis z {m:.2})")
        } else {
            format!("the covariance of X is understated by ×{m:.1} (RMS Mahalanobis z of the halves' difference)")
        },
    }
}
