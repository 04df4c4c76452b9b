//! Outlier rejection for the fits: a random-sample start, then iterative reweighting.
//!
//! 1. **Start** (RANSAC family): fit the shape to random minimal samples (seeded, so results are
//!    reproducible) and keep the sample whose model scores best over all points. With a known
//!    point σ the score is the MSAC cost `Σ min(dᵢ², (kσ)²)` (it tolerates more than half
//!    outliers); without one it is the median of `dᵢ²` (least median of squares, up to half
//!    outliers), and σ is estimated robustly from that median:
//!    `σ = 1.4826·(1 + 5/(N − p))·√median(dᵢ²)` (Rousseeuw & Leroy; `1/1.1774` instead of
//!    1.4826 for the two-component distances of a line).
//! 2. **Reweighting**: weights 1 for points within `k·σ`, 0 beyond; refit the least-squares shape
//!    on the weight-1 points, recompute the distances of all points (re-estimating σ, when it is
//!    not given, from their median: `1.4826·√(m/(m − n))·median|dᵢ|`, which outliers barely move
//!    and which trimming cannot shrink) and repeat until the set no longer changes (at most 50
//!    rounds).
//!
//! Without a known σ, at least 12 redundant residuals are required (15 points for a plane,
//! 17 for a cylinder); fewer are refused, since a few points can always be fitted much tighter
//! than the rest and the estimated scale would collapse onto them.
//!
//! `k` is [`RobustOptions::threshold`] (default 3: a Gaussian inlier is rejected with
//! probability 0.27 %; for lines, whose distances have two components, 1.1 %).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{Error, InputError, Result};
use crate::measure::fit::shape::{Shape, Sigma};
use nalgebra::Point3;

/// Settings of the outlier rejection.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustOptions {
    /// Points farther than `threshold·σ` from the shape are rejected (default 3).
    pub threshold: f64,
    /// Number of random samples tried (default 500; fewer when a known σ lets the search stop
    /// early with 99.9 % confidence).
    pub samples: usize,
    /// Seed of the sampling (default 0): the same input gives the same result.
    pub seed: u64,
}

impl Default for RobustOptions {
    fn default() -> Self {
        Self {
            threshold: 3.0,
            samples: 500,
            seed: 0,
        }
    }
}

const MAX_ROUNDS: usize = 50;
/// Without a known σ, rejection needs at least this many residuals beyond the shape's
/// parameters: with fewer, a subset can always be fitted much tighter than the rest and the
/// robust scale collapses onto it.
const MIN_REDUNDANCY: usize = 12;

/// The inlier flags of `points` for shape `S` (see the module documentation).
pub(crate) fn inliers<S: Shape>(points: &[Point3<f64>], sigma: Sigma, options: &RobustOptions) -> Result<Vec<bool>> {
    if !(options.threshold.is_finite() && options.threshold > 0.0) {
        return Err(InputError::new(format!(
            "the rejection threshold must be finite and positive, got {}",
            options.threshold
        ))
        .item("threshold")
        .into());
    }
    let n = points.len();
    let p = S::MIN_POINTS;
    // With no more points than a sample there is nothing to compare an outlier with.
    if n <= p {
        return Ok(vec![true; n]);
    }
    if sigma == Sigma::Estimated && (S::RESIDUAL_DIM * n).saturating_sub(S::NUM_PARAMS) < MIN_REDUNDANCY {
        let need = (MIN_REDUNDANCY + S::NUM_PARAMS).div_ceil(S::RESIDUAL_DIM);
        return Err(Error::degenerate(
            format!("the robust {} fit", S::NAME),
            format!(
                "{n} points are too few to tell outliers from noise without a known σ (at least {need} are needed): \
                 a few of them can always be fitted tighter than the rest; give the probe's σ (--sigma) or probe \
                 more points"
            ),
        ));
    }
    let k = options.threshold;
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let mut best: Option<(f64, S)> = None;
    let mut needed = options.samples.max(1);
    let mut tried = 0;
    let mut sample = vec![Point3::origin(); p];
    let mut d2 = vec![0.0; n];
    while tried < needed {
        tried += 1;
        let idx = rand_subset(&mut rng, n, p);
        for (s, &i) in sample.iter_mut().zip(&idx) {
            *s = points[i];
        }
        let Ok(model) = S::estimate(&sample) else {
            continue;
        };
        for (d, q) in d2.iter_mut().zip(points) {
            let x = model.outlier_distance(q);
            *d = if x.is_finite() { x * x } else { f64::INFINITY };
        }
        let cost = match sigma {
            Sigma::Given(s) => {
                let t2 = (k * s).powi(2);
                let cost: f64 = d2.iter().map(|&x| x.min(t2)).sum();
                // Adaptive stop: with inlier fraction w, 1 − (1 − wᵖ)^N ≥ 99.9 %.
                let w = d2.iter().filter(|&&x| x <= t2).count() as f64 / n as f64;
                if w > 0.0 {
                    let miss = 1.0 - w.powi(p as i32);
                    if miss <= 0.0 {
                        needed = needed.min(tried);
                    } else if miss < 1.0 {
                        let enough = ((1e-3f64).ln() / miss.ln()).ceil();
                        if enough.is_finite() && enough >= 0.0 {
                            needed = needed.min((enough as usize).max(tried));
                        }
                    }
                }
                cost
            }
            Sigma::Estimated => median(&mut d2.clone()),
        };
        if best.as_ref().is_none_or(|(c, _)| cost < *c) {
            best = Some((cost, model));
        }
    }
    let Some((best_cost, model)) = best else {
        return Err(Error::degenerate(
            format!("the robust {} fit", S::NAME),
            format!("none of {tried} random samples of {p} points defines a {}", S::NAME),
        ));
    };
    // median |z| = 0.6745σ for one component; the median distance of two components is 1.1774σ.
    let per_median = if S::RESIDUAL_DIM == 1 { 1.4826 } else { 1.0 / 1.1774 };
    let scale0 = match sigma {
        Sigma::Given(s) => s,
        Sigma::Estimated => per_median * (1.0 + 5.0 / (n - p) as f64) * best_cost.sqrt(),
    };
    let mut current = model;
    let mut keep = flags(points, &current, k * scale0);
    for _ in 0..MAX_ROUNDS {
        let used: Vec<Point3<f64>> = select(points, &keep);
        if used.len() < p {
            break;
        }
        let Ok((refit, _)) = S::refine(&used, Some(&current), sigma, false) else {
            break;
        };
        // σ from the median distance of all points to the refitted shape: robust to the outliers
        // and, unlike the RMS of the kept points, it cannot shrink by trimming its own tails.
        let scale = match sigma {
            Sigma::Given(s) => s,
            Sigma::Estimated => {
                let mut d: Vec<f64> = points.iter().map(|q| refit.outlier_distance(q)).collect();
                let m = (S::RESIDUAL_DIM * n) as f64;
                let s = per_median * (m / (m - S::NUM_PARAMS as f64).max(1.0)).sqrt() * median(&mut d);
                if s > 0.0 { s } else { scale0 }
            }
        };
        let next = flags(points, &refit, k * scale);
        current = refit;
        if next == keep {
            break;
        }
        keep = next;
    }
    if keep.iter().filter(|&&b| b).count() < p {
        return Err(Error::degenerate(
            format!("the robust {} fit", S::NAME),
            format!("fewer than {p} points are within {k}σ of any {}", S::NAME),
        ));
    }
    Ok(keep)
}

fn flags<S: Shape>(points: &[Point3<f64>], shape: &S, limit: f64) -> Vec<bool> {
    points.iter().map(|q| shape.outlier_distance(q) <= limit).collect()
}

fn select(points: &[Point3<f64>], keep: &[bool]) -> Vec<Point3<f64>> {
    points.iter().zip(keep).filter(|(_, k)| **k).map(|(q, _)| *q).collect()
}

fn median(values: &mut [f64]) -> f64 {
    let m = values.len() / 2;
    let (_, x, _) = values.select_nth_unstable_by(m, f64::total_cmp);
    *x
}

/// `p` distinct indices below `n`, uniformly (partial Fisher–Yates on a small set).
fn rand_subset(rng: &mut ChaCha8Rng, n: usize, p: usize) -> Vec<usize> {
    let mut out: Vec<usize> = Vec::with_capacity(p);
    while out.len() < p {
        let i = rng.random_range(0..n);
        if !out.contains(&i) {
            out.push(i);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::fit::testing::*;
    use crate::measure::fit::{FitOptions, Line, Plane, angle_between_lines, fit};
    use nalgebra::Vector3;

    fn noisy_plane_with_outliers(seed: u64, outliers: usize) -> (Vec<Point3<f64>>, Vec<usize>) {
        let mut r = rng(seed);
        let mut pts: Vec<Point3<f64>> = (0..60)
            .map(|_| Point3::new(uniform(&mut r, 0.0, 100.0), uniform(&mut r, 0.0, 80.0), 0.0) + noise(&mut r, 0.05))
            .collect();
        let mut bad = Vec::new();
        for j in 0..outliers {
            let i = j * 7 + 3;
            pts[i].z += if j % 2 == 0 { 2.0 } else { -1.5 } + uniform(&mut r, 0.0, 1.0);
            bad.push(i);
        }
        (pts, bad)
    }

    #[test]
    fn rejects_exactly_the_outliers_of_a_plane_with_and_without_sigma() {
        let (pts, bad) = noisy_plane_with_outliers(3, 6);
        for sigma in [None, Some(0.05)] {
            let f = fit::<Plane>(
                &pts,
                &FitOptions {
                    sigma,
                    robust: Some(RobustOptions::default()),
                    ..Default::default()
                },
            )
            .unwrap();
            assert_eq!(f.rejected(), bad, "sigma {sigma:?}");
            assert!(angle_between_lines(&f.shape.normal, &Vector3::z()).to_degrees() < 0.1);
            assert!(f.rms < 0.08, "rms {}", f.rms);
        }
        // Without --robust the outliers pull the plane.
        let plain = fit::<Plane>(&pts, &FitOptions::default()).unwrap();
        assert!(plain.rms > 0.3);
    }

    #[test]
    fn clean_data_loses_at_most_a_few_points() {
        let (pts, _) = noisy_plane_with_outliers(5, 0);
        let f = fit::<Plane>(
            &pts,
            &FitOptions {
                sigma: None,
                robust: Some(RobustOptions::default()),
                ..Default::default()
            },
        )
        .unwrap();
        assert!(f.rejected().len() <= 2, "{:?}", f.rejected());
    }

    #[test]
    fn line_with_outliers() {
        let mut r = rng(9);
        let a = Vector3::new(1.0, 2.0, 2.0) / 3.0;
        let mut pts: Vec<Point3<f64>> = (0..40)
            .map(|i| Point3::new(5.0, 5.0, 5.0) + a * (i as f64 * 3.0) + noise(&mut r, 0.02))
            .collect();
        pts[10] += Vector3::new(0.0, 3.0, 0.0);
        pts[30] += Vector3::new(-2.0, 0.0, 1.0);
        let f = fit::<Line>(
            &pts,
            &FitOptions {
                sigma: None,
                robust: Some(RobustOptions::default()),
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(f.rejected(), vec![10, 30]);
        assert!(angle_between_lines(&f.shape.direction, &a).to_degrees() < 0.01);
    }

    #[test]
    fn too_few_points_without_sigma_are_refused_and_accepted_with_it() {
        let (pts, _) = noisy_plane_with_outliers(6, 0);
        let few = &pts[..12];
        let robust = |sigma| FitOptions {
            sigma,
            robust: Some(RobustOptions::default()),
            ..Default::default()
        };
        let e = fit::<Plane>(few, &robust(None)).unwrap_err();
        assert!(e.to_string().contains("too few to tell outliers"), "{e}");
        assert!(fit::<Plane>(few, &robust(Some(0.05))).is_ok());
    }

    #[test]
    fn bad_threshold_is_an_input_error() {
        let (pts, _) = noisy_plane_with_outliers(5, 0);
        let e = fit::<Plane>(
            &pts,
            &FitOptions {
                sigma: None,
                robust: Some(RobustOptions {
                    threshold: -1.0,
                    ..Default::default()
                }),
                ..Default::default()
            },
        )
        .unwrap_err();
        assert_eq!(e.exit_code(), 2);
    }
}
