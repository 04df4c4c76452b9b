//! Outlier rejection: reject outlier pairs by least median of squares over random subsets of stations,
//! then solve on the inliers.
//!
//! Each hypothesis is Park–Martin on 4 stations (deterministic pseudo-random subsets, at most
//! 300); a station's error is `e_i = √((ρ_i/ρ₀)² + (τ_i/τ₀)²)` with `ρ_i`, `τ_i` its rotation and
//! translation residuals and `ρ₀`, `τ₀` the median residuals of the solution on all stations (so
//! that neither unit dominates). The hypothesis with the smallest median `e` wins; stations with
//! `e_i > 2.5·σ̂`, `σ̂ = 1.4826·(1 + 5/(n − 4))·√median(e²)` (Rousseeuw & Leroy 1987), are
//! rejected, and the test is repeated once with the solution on the inliers.

use crate::error::{Error, InputError};
use crate::geometry::average::Deviation;
use crate::motion::axxb::closed_form;
use crate::motion::method::AxxbMethod;
use crate::motion::options::AxxbOptions;
use crate::motion::pairs::PoseSet;
use crate::stats::median;

/// The stations kept and the ids rejected.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustSelection {
    /// The inlier stations.
    pub inliers: PoseSet,
    /// Ids of the rejected stations, in file order.
    pub rejected: Vec<String>,
}

/// SplitMix64: a small deterministic generator for the subsets.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

fn errors(deviations: &[Deviation], rho0: f64, tau0: f64) -> Vec<f64> {
    deviations
        .iter()
        .map(|d| ((d.rotation_deg / rho0).powi(2) + (d.translation / tau0).powi(2)).sqrt())
        .collect()
}

fn split(set: &PoseSet, e: &[f64], k: usize) -> Vec<usize> {
    let n = set.pairs.len() as f64;
    let sq: Vec<f64> = e.iter().map(|v| v * v).collect();
    let sigma = 1.4826 * (1.0 + 5.0 / (n - k as f64).max(1.0)) * median(&sq).sqrt();
    (0..e.len()).filter(|&i| e[i] <= 2.5 * sigma.max(1e-12)).collect()
}

/// Select the inlier stations of `set`.
pub fn robust_inliers(set: &PoseSet, options: &AxxbOptions) -> Result<RobustSelection, Error> {
    let n = set.pairs.len();
    let what = set.setup.x_name();
    const K: usize = 4;
    if n < 6 {
        return Err(
            InputError::new(format!("outlier rejection needs at least 6 pairs, {n} given"))
                .help("turn off CalibrateOptions::reject_outliers, or add poses")
                .into(),
        );
    }
    let park = |s: &PoseSet| -> Result<Vec<Deviation>, Error> {
        let x = closed_form(AxxbMethod::Park, &s.motions(), options.min_rotation_deg, &what)?;
        Ok(set.implied_y_mean(&x)?.deviations)
    };
    let all = park(set)?;
    let rho0 = median(&all.iter().map(|d| d.rotation_deg).collect::<Vec<_>>()).max(1e-9);
    let tau0 = median(&all.iter().map(|d| d.translation).collect::<Vec<_>>()).max(1e-9);
    let mut rng = SplitMix(0x5EED_0005);
    let mut best: Option<(f64, Vec<f64>)> = None;
    for _ in 0..300 {
        let mut idx: Vec<usize> = Vec::with_capacity(K);
        while idx.len() < K {
            let i = (rng.next() % n as u64) as usize;
            if !idx.contains(&i) {
                idx.push(i);
            }
        }
        idx.sort_unstable();
        let Ok(c) = park(&set.subset(&idx)) else { continue };
        let e = errors(&c, rho0, tau0);
        let m = median(&e);
        if best.as_ref().is_none_or(|(bm, _)| m < *bm) {
            best = Some((m, e));
        }
    }
    let (_, e) = best.ok_or_else(|| Error::degenerate(&what, "no subset of 4 stations determines it"))?;
    let first = split(set, &e, K);
    let refit = park(&set.subset(&first))?;
    let inliers = split(set, &errors(&refit, rho0, tau0), K);
    if inliers.len() < 3 {
        return Err(Error::degenerate(
            &what,
            "fewer than 3 pairs are consistent with each other",
        ));
    }
    let rejected = (0..n)
        .filter(|i| !inliers.contains(i))
        .map(|i| set.pairs[i].id.clone())
        .collect();
    Ok(RobustSelection {
        inliers: set.subset(&inliers),
        rejected,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Se3;
    use crate::io::LengthUnit;
    use crate::motion::pairs::{PosePair, Setup};
    use nalgebra::Vector3;

    #[test]
    fn corrupted_pairs_are_rejected_and_only_they() {
        let t = |w: [f64; 3], p: [f64; 3]| Se3::from_rotvec_translation(&Vector3::from(w), &Vector3::from(p));
        let x = t([0.1, 0.2, -1.0], [40.0, -20.0, 60.0]);
        let y = t([3.0, 0.1, 0.0], [700.0, 0.0, 0.0]);
        let pairs: Vec<PosePair> = (0..12)
            .map(|k| {
                let f = k as f64;
                let r = t(
                    [0.4 * (f * 1.3).sin(), 0.5 * (f * 0.7).cos(), 0.3 * f],
                    [400.0 + 20.0 * f, 30.0 * (2.0 * f).sin(), 500.0],
                );
                // Small deterministic "noise" so that the residual scale is not zero.
                let noise = t(
                    [1e-4 * (f * 3.1).sin(), 1e-4 * (f * 1.7).cos(), 0.0],
                    [0.1 * (f * 2.3).sin(), 0.1 * f.cos(), 0.0],
                );
                let mut c = noise * x.inverse() * r.inverse() * y;
                if k == 3 || k == 8 {
                    c = t([0.0, 0.1, 0.0], [25.0, 0.0, 0.0]) * c;
                }
                PosePair {
                    id: format!("p{k}"),
                    base_from_flange: r,
                    camera_from_target: c,
                    camera_covariance: None,
                }
            })
            .collect();
        let set = PoseSet::new(Setup::EyeInHand, LengthUnit::Millimetre, pairs).unwrap();
        let sel = robust_inliers(&set, &AxxbOptions::default()).unwrap();
        assert_eq!(sel.rejected, vec!["p3".to_string(), "p8".to_string()]);
    }
}
