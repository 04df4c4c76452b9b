//! Split-half cross-validation of an intrinsic calibration: do the stated standard deviations
//! explain how much two calibrations from disjoint halves of the views disagree?
//!
//! Each of `k` seeded random halvings splits the views into two halves (`⌊n/2⌋` and `⌈n/2⌉`
//! views), calibrates each with the same options and computes, per free parameter,
//! `z = (p₁ − p₂)/√(σ₁² + σ₂²)` with each half's stated σ. If the σ are honest, `z` has an RMS
//! of 1 over the halvings; more says the σ leave out an error (model error, errors correlated
//! within an image). The halvings reuse the same views, so their `z` are correlated: the RMS of
//! 10 halvings scatters by about ±0.25 where the σ are honest.
//!
//! The projection difference (mrcal's check of a model's consistency) maps a grid of pixels
//! through one half's camera to a ray and back through the other's, in px; no rotation between
//! the two camera frames is fitted, so it is an upper bound of what mrcal reports.
//!
//! The held-out reprojection error of a halving predicts each half's views with the other
//! half's camera (each held-out view's board pose fitted alone, [`board_pose`]):
//! `√(Σ‖r‖²/N)` over the corners of both halves, px. It scores models
//! ([`crate::camera::select`]): one that fits noise in one half predicts the other worse.

use std::collections::BTreeMap;

use nalgebra::{Point2, Point3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::camera::calibrate::{Calibration, CalibrationOptions, CovarianceModel, calibrate};
use crate::camera::model::CameraModel;
use crate::camera::pose::{board_pose, nearly_planar_pose};
use crate::camera::zhang::PlanarView;
use crate::error::{Error, InputError, Result};

/// The RMS z of `fx, fy, cx, cy` up to which the verdict is "the σ explain the disagreement".
pub const EXPLAINED_RMS_Z: f64 = 1.5;

/// The parameters the verdict is based on.
const VERDICT_PARAMETERS: [&str; 4] = ["fx", "fy", "cx", "cy"];

/// Options of [`cross_validate`].
#[derive(Debug, Clone, PartialEq)]
pub struct CrossValidationOptions {
    /// Number of random halvings (default 10).
    pub halvings: usize,
    /// Seed of the halvings (default 1).
    pub seed: u64,
    /// Grid of the projection difference, `[columns, rows]` (default 16 × 12).
    pub grid: [usize; 2],
}

impl Default for CrossValidationOptions {
    fn default() -> Self {
        Self {
            halvings: 10,
            seed: 1,
            grid: [16, 12],
        }
    }
}

/// The cross-validation of a calibration (module documentation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CrossValidationOut {
    /// Number of random halvings.
    pub halvings: usize,
    /// Their seed.
    pub seed: u64,
    /// The σ tested ([`CovarianceModel::name`]): `view_clustered` or `gaussian` (noise only).
    pub covariance: String,
    /// Per free parameter, over the halvings.
    pub parameters: Vec<ParameterZOut>,
    /// How far the two halves' cameras map the same pixel apart.
    pub projection_difference: ProjectionDifferenceOut,
    /// Mean over the halvings of the held-out reprojection error, px.
    pub held_out_rms_px: f64,
    /// Each halving.
    pub halves: Vec<HalvingOut>,
    /// Whether the σ explain the disagreement.
    pub verdict: VerdictOut,
}

/// One parameter's `z` over the halvings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ParameterZOut {
    /// `fx`, `cx`, `k1`, …
    pub name: String,
    /// RMS of `z` (1 where the σ are honest).
    pub rms_z: f64,
    /// Largest `|z|`.
    pub max_abs_z: f64,
    /// Fraction of halvings with `|z| > 2` (5 % where the σ are honest).
    pub fraction_over_2: f64,
}

/// One halving: its halves (image names), each parameter's `z`, the projection difference.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HalvingOut {
    /// The views of the first half.
    pub first: Vec<String>,
    /// The views of the second half.
    pub second: Vec<String>,
    /// `z` per free parameter.
    pub z: BTreeMap<String, f64>,
    /// Median over the grid of the projection difference, px.
    pub projection_median_px: f64,
    /// Held-out reprojection error: each half's views through the other half's camera, px.
    pub held_out_rms_px: f64,
}

/// The projection difference over a grid of the image, px.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ProjectionDifferenceOut {
    /// Median over the grid and the halvings.
    pub median_px: f64,
    /// Largest over the grid and the halvings.
    pub max_px: f64,
    /// Grid columns.
    pub columns: usize,
    /// Grid rows.
    pub rows: usize,
    /// Pixel `u` of each column.
    pub u_px: Vec<f64>,
    /// Pixel `v` of each row.
    pub v_px: Vec<f64>,
    /// RMS over the halvings at each grid point, row-major (`null` where a camera has no ray
    /// or no image for it).
    pub rms_px: Vec<Option<f64>>,
}

/// The verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VerdictOut {
    /// The largest RMS z of `fx, fy, cx, cy` is at most [`EXPLAINED_RMS_Z`].
    pub explained: bool,
    /// That largest RMS z: the factor by which the σ are understated if above 1.
    pub understated_by: f64,
    /// In words.
    pub text: String,
}

/// One halving's result before summary.
struct Halving {
    first: Vec<usize>,
    z: Vec<(String, f64)>,
    distances: Vec<Option<f64>>,
    held_out_rms_px: f64,
}

/// Cross-validate the calibration of `views` (named `names`) with `options` (module
/// documentation). Needs at least 6 views; a half whose calibration fails or has no σ fails it.
pub fn cross_validate(
    views: &[PlanarView],
    names: &[String],
    image_size: (u32, u32),
    options: &CalibrationOptions,
    cv: &CrossValidationOptions,
) -> Result<CrossValidationOut> {
    if views.len() != names.len() {
        return Err(InputError::new(format!("{} views but {} names", views.len(), names.len())).into());
    }
    if views.len() < 6 {
        return Err(InputError::new(format!(
            "{} views; cross-validation needs at least 6 (two halves of 3)",
            views.len()
        ))
        .item("cross_validate")
        .help("add views or calibrate without cross-validation")
        .into());
    }
    if cv.halvings == 0 || cv.grid.contains(&0) {
        return Err(
            InputError::new("cross-validation needs at least one halving and a non-empty grid")
                .item("cross_validate")
                .into(),
        );
    }
    let axes = grid_axes(image_size, cv.grid);
    let grid = grid_points(&axes);
    let mut rng = ChaCha8Rng::seed_from_u64(cv.seed);
    let halvings = (0..cv.halvings)
        .map(|i| {
            halving(views, image_size, options, &grid, random_half(views.len(), &mut rng)).map_err(|e| in_halving(e, i))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(summarize(&halvings, names, cv, axes, options.covariance))
}

/// [`cross_validate`] of the views of a calibration from detections, named by their images.
#[cfg(feature = "images")]
pub fn cross_validate_calibration(
    cal: &crate::camera::ImageCalibration,
    options: &CalibrationOptions,
    cv: &CrossValidationOptions,
) -> Result<CrossValidationOut> {
    let (names, size) = named_views(cal, "the cross-validation")?;
    cross_validate(&cal.views, &names, size, options, cv)
}

/// The views' names (their images' paths) and the image size of a calibration from detections;
/// `what` names the step that needs them in the error.
#[cfg(feature = "images")]
pub(crate) fn named_views(cal: &crate::camera::ImageCalibration, what: &str) -> Result<(Vec<String>, (u32, u32))> {
    let names = cal.paths.iter().map(|p| p.display().to_string()).collect();
    let size = cal
        .calibration
        .camera
        .image_size
        .ok_or_else(|| Error::degenerate(what, "the calibration has no image size"))?;
    Ok((names, size))
}

/// A random half (`⌊n/2⌋` indices, sorted) by a partial Fisher–Yates shuffle.
pub(crate) fn random_half(n: usize, rng: &mut ChaCha8Rng) -> Vec<usize> {
    let mut order: Vec<usize> = (0..n).collect();
    for i in 0..n / 2 {
        let j = rng.random_range(i..n);
        order.swap(i, j);
    }
    let mut half = order[..n / 2].to_vec();
    half.sort_unstable();
    half
}

/// Calibrate both halves of one halving and compare them.
fn halving(
    views: &[PlanarView],
    image_size: (u32, u32),
    options: &CalibrationOptions,
    grid: &[Point2<f64>],
    first: Vec<usize>,
) -> Result<Halving> {
    let (a, b): (Vec<_>, Vec<_>) = views.iter().enumerate().partition(|(i, _)| first.contains(i));
    let pick = |v: Vec<(usize, &PlanarView)>| v.into_iter().map(|(_, v)| v.clone()).collect::<Vec<_>>();
    let (a, b) = (pick(a), pick(b));
    let c1 = calibrate(&a, image_size, options)?;
    let c2 = calibrate(&b, image_size, options)?;
    let (sq1, n1) = held_out_squares(&c1, &b)?;
    let (sq2, n2) = held_out_squares(&c2, &a)?;
    Ok(Halving {
        first,
        held_out_rms_px: ((sq1 + sq2) / (n1 + n2) as f64).sqrt(),
        z: z_scores(&c1, &c2)?,
        distances: grid
            .iter()
            .map(|q| projection_distance(&c1.camera, &c2.camera, q))
            .collect(),
    })
}

/// `Σ‖r‖²` (px²) and the number of corners of `views` through the camera of `cal` (and its
/// board deflection, if any), each view's board pose fitted alone.
fn held_out_squares(cal: &Calibration, views: &[PlanarView]) -> Result<(f64, usize)> {
    let mut sum = 0.0;
    let mut n = 0;
    for v in views {
        let pose = match cal.board_warp {
            Some(w) => nearly_planar_pose(&cal.camera, &w.warped(&v.object), &v.image)?,
            None => board_pose(&cal.camera, &v.object, &v.image)?,
        };
        sum += pose.rms_px * pose.rms_px * v.image.len() as f64;
        n += v.image.len();
    }
    Ok((sum, n))
}

/// `z` of every parameter with a positive σ in both halves.
fn z_scores(c1: &Calibration, c2: &Calibration) -> Result<Vec<(String, f64)>> {
    let (Some(s1), Some(s2)) = (&c1.std_dev, &c2.std_dev) else {
        let why = c1.std_dev_error.as_ref().or(c2.std_dev_error.as_ref());
        return Err(Error::degenerate(
            "the cross-validation",
            format!("a half has no standard deviations ({})", why.map_or("", String::as_str)),
        ));
    };
    let p1 = parameters(&c1.camera);
    let p2 = parameters(&c2.camera);
    Ok(s1
        .iter()
        .zip(s2)
        .enumerate()
        .filter(|(_, ((_, a), (_, b)))| *a > 0.0 && *b > 0.0)
        .map(|(i, ((name, a), (_, b)))| (name.clone(), (p1[i] - p2[i]) / (a * a + b * b).sqrt()))
        .collect())
}

/// `fx, fy, cx, cy` and the coefficients, in the order of [`Calibration::std_dev`].
fn parameters(c: &CameraModel) -> Vec<f64> {
    [c.fx, c.fy, c.cx, c.cy]
        .into_iter()
        .chain(c.coefficients().iter().copied())
        .collect()
}

/// Pixel `q` through `a`'s ray and back through `b`, distance to `q` in px.
fn projection_distance(a: &CameraModel, b: &CameraModel, q: &Point2<f64>) -> Option<f64> {
    let ray = a.ray(q)?;
    let p = b.project(&Point3::from(ray))?;
    let d = (p - q).norm();
    d.is_finite().then_some(d)
}

/// The grid's pixel centres, row-major.
fn grid_points((u, v): &(Vec<f64>, Vec<f64>)) -> Vec<Point2<f64>> {
    v.iter()
        .flat_map(|&y| u.iter().map(move |&x| Point2::new(x, y)))
        .collect()
}

/// The grid's columns (u) and rows (v): cell centres, px.
fn grid_axes((w, h): (u32, u32), [cols, rows]: [usize; 2]) -> (Vec<f64>, Vec<f64>) {
    let axis = |size: u32, n: usize| {
        (0..n)
            .map(|i| (i as f64 + 0.5) * f64::from(size) / n as f64 - 0.5)
            .collect::<Vec<_>>()
    };
    (axis(w, cols), axis(h, rows))
}

/// The document of the halvings.
fn summarize(
    halvings: &[Halving],
    names: &[String],
    cv: &CrossValidationOptions,
    axes: (Vec<f64>, Vec<f64>),
    covariance: CovarianceModel,
) -> CrossValidationOut {
    let parameters = z_summaries(halvings.iter().flat_map(|h| &h.z));
    let worst = parameters
        .iter()
        .filter(|p| VERDICT_PARAMETERS.contains(&p.name.as_str()))
        .map(|p| p.rms_z)
        .fold(0.0, f64::max);
    CrossValidationOut {
        halvings: halvings.len(),
        seed: cv.seed,
        covariance: covariance.name().to_string(),
        parameters,
        projection_difference: projection_summary(halvings, axes),
        held_out_rms_px: halvings.iter().map(|h| h.held_out_rms_px).sum::<f64>() / halvings.len() as f64,
        halves: halvings.iter().map(|h| halving_out(h, names)).collect(),
        verdict: verdict(worst),
    }
}

/// RMS, largest and fraction over 2 of each named `z`, in the order the names first come.
pub(crate) fn z_summaries<'a>(zs: impl Iterator<Item = &'a (String, f64)>) -> Vec<ParameterZOut> {
    let mut by_name: Vec<(String, Vec<f64>)> = Vec::new();
    for (name, z) in zs {
        match by_name.iter_mut().find(|(n, _)| n == name) {
            Some((_, zs)) => zs.push(*z),
            None => by_name.push((name.clone(), vec![*z])),
        }
    }
    by_name
        .into_iter()
        .map(|(name, zs)| ParameterZOut {
            name,
            rms_z: (zs.iter().map(|z| z * z).sum::<f64>() / zs.len() as f64).sqrt(),
            max_abs_z: zs.iter().map(|z| z.abs()).fold(0.0, f64::max),
            fraction_over_2: zs.iter().filter(|z| z.abs() > 2.0).count() as f64 / zs.len() as f64,
        })
        .collect()
}

/// The projection difference over the grid: RMS per point, median and largest of all.
fn projection_summary(halvings: &[Halving], (u_px, v_px): (Vec<f64>, Vec<f64>)) -> ProjectionDifferenceOut {
    let all: Vec<f64> = halvings
        .iter()
        .flat_map(|h| h.distances.iter().flatten().copied())
        .collect();
    let rms_px = (0..u_px.len() * v_px.len())
        .map(|i| {
            let d: Vec<f64> = halvings.iter().filter_map(|h| h.distances[i]).collect();
            (d.len() == halvings.len()).then(|| (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt())
        })
        .collect();
    ProjectionDifferenceOut {
        median_px: if all.is_empty() {
            0.0
        } else {
            crate::stats::median(&all)
        },
        max_px: all.iter().copied().fold(0.0, f64::max),
        columns: u_px.len(),
        rows: v_px.len(),
        u_px,
        v_px,
        rms_px,
    }
}

/// One halving's document, its halves by name.
fn halving_out(h: &Halving, names: &[String]) -> HalvingOut {
    let (first, second): (Vec<_>, Vec<_>) = names.iter().enumerate().partition(|(i, _)| h.first.contains(i));
    let distances: Vec<f64> = h.distances.iter().flatten().copied().collect();
    HalvingOut {
        first: first.into_iter().map(|(_, n)| n.clone()).collect(),
        second: second.into_iter().map(|(_, n)| n.clone()).collect(),
        z: h.z.iter().cloned().collect(),
        projection_median_px: if distances.is_empty() {
            0.0
        } else {
            crate::stats::median(&distances)
        },
        held_out_rms_px: h.held_out_rms_px,
    }
}

/// The verdict of the largest RMS z of `fx, fy, cx, cy`.
fn verdict(worst: f64) -> VerdictOut {
    let explained = worst <= EXPLAINED_RMS_Z;
    VerdictOut {
        explained,
        understated_by: worst,
        text: if explained {
            format!("the σ explain the disagreement of the halves (largest RMS z {worst:.2})")
        } else {
            format!("model error dominates: the σ are understated by ×{worst:.1} (largest RMS z of fx, fy, cx, cy)")
        },
    }
}

/// An error of halving `i`, named.
pub(crate) fn in_halving(e: Error, i: usize) -> Error {
    match e {
        Error::Input(mut ie) => {
            ie.message = format!("cross-validation halving {i}: {}", ie.message);
            Error::Input(ie)
        }
        Error::Degenerate { what, reason } => Error::Degenerate {
            what,
            reason: format!("{reason} (cross-validation halving {i})"),
        },
        other => other,
    }
}
