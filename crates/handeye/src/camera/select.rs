//! `intrinsics --model auto`: the simplest camera model that predicts held-out views as well as
//! the best one.
//!
//! Each candidate is calibrated on all views and cross-validated over the same seeded random
//! halvings ([`crate::camera::crossval`]); its score in halving `h` is the held-out
//! reprojection error `e_h` (each half's views through the other half's camera, px). With
//! `best` the candidate of the lowest mean `e`, candidate `m` is *not significantly worse* if
//! the paired differences `d_h = e_h(m) − e_h(best)` have `mean(d) ≤ 2·sd(d)/√k` (a one-sided
//! paired test at about 2σ over the `k` halvings). The chosen model is the first such in the
//! order of [`CANDIDATES`] (fewest parameters first; with `--board-warp` each model flat, then
//! with the board's deflection). The halvings share views, so their `d_h`
//! are positively correlated and `sd/√k` understates the spread of the mean: the test tends to
//! call a simpler model worse when it is not, never the other way.
//!
//! The fisheye model is a candidate only if asked for, or if the pinhole camera sees a corner of
//! the image more than [`WIDE_ANGLE_DEG`] off its axis (or cannot unproject it).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::camera::calibrate::{Calibration, CalibrationOptions, calibrate};
use crate::camera::crossval::{CrossValidationOptions, CrossValidationOut, cross_validate};
use crate::camera::model::{CameraModel, DistortionModel};
use crate::camera::zhang::PlanarView;
use crate::error::{Error, Result};

/// The pinhole candidates, fewest parameters first.
pub const CANDIDATES: [DistortionModel; 4] = [
    DistortionModel::Standard,
    DistortionModel::Rational,
    DistortionModel::ThinPrism,
    DistortionModel::Tilted,
];

/// Angle off the axis of an image corner beyond which the fisheye model is a candidate, degrees.
pub const WIDE_ANGLE_DEG: f64 = 60.0;

/// `mean(d)/(sd(d)/√k)` up to which a candidate is not significantly worse than the best.
pub const SIGNIFICANCE_T: f64 = 2.0;

/// The model selection: the candidates and the choice.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ModelSelectionOut {
    /// The model chosen ([`candidate_label`]).
    pub chosen: String,
    /// The candidate of the lowest mean held-out error.
    pub best: String,
    /// The rule, in words.
    pub rule: String,
    /// Number of halvings (the same for every candidate).
    pub halvings: usize,
    /// Their seed.
    pub seed: u64,
    /// Each candidate, fewest parameters first.
    pub candidates: Vec<CandidateOut>,
}

/// One candidate model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CandidateOut {
    /// [`DistortionModel::name`], followed by ` + board_warp` for the candidate with the board's
    /// deflection ([`crate::camera::warp`]).
    pub model: String,
    /// Parameters: fx, fy, cx, cy, the free coefficients (and the deflection's 2).
    pub parameters: usize,
    /// RMS reprojection error on all views, px (`null` if the calibration failed).
    pub rms_px: Option<f64>,
    /// Mean over the halvings of the held-out reprojection error, px.
    pub cv_rms_px: Option<f64>,
    /// Median projection difference of the halves, px.
    pub cv_projection_median_px: Option<f64>,
    /// Mean paired difference of the held-out error to the best candidate's, px.
    pub cv_excess_px: Option<f64>,
    /// That mean divided by its standard error (`null` for the best, or where the differences do
    /// not vary).
    pub t: Option<f64>,
    /// `chosen`, `not significantly worse`, `significantly worse` or `failed: …`.
    pub verdict: String,
}

/// A candidate's calibration and cross-validation, or why it has none.
struct Scored {
    label: String,
    parameters: usize,
    result: Result<(Calibration, CrossValidationOut)>,
}

/// The choice: the chosen model's calibration and cross-validation, and the table.
pub struct Selection {
    /// The chosen model's calibration on all views.
    pub calibration: Calibration,
    /// Its cross-validation.
    pub cross_validation: CrossValidationOut,
    /// The table.
    pub out: ModelSelectionOut,
}

/// The candidates for `views`: [`CANDIDATES`], and the fisheye model if `with_fisheye` or if
/// `pinhole` (a calibration of the standard model) is wide-angle (module documentation).
pub fn candidates(pinhole: &CameraModel, with_fisheye: bool) -> Vec<DistortionModel> {
    let mut out = CANDIDATES.to_vec();
    if with_fisheye || is_wide_angle(pinhole) {
        out.push(DistortionModel::Fisheye);
    }
    out
}

/// Whether a corner of the image is more than [`WIDE_ANGLE_DEG`] off the axis, or has no ray.
fn is_wide_angle(camera: &CameraModel) -> bool {
    let Some((w, h)) = camera.image_size else {
        return false;
    };
    let (w, h) = (f64::from(w) - 0.5, f64::from(h) - 0.5);
    [(-0.5, -0.5), (w, -0.5), (-0.5, h), (w, h)].iter().any(|&(u, v)| {
        camera
            .ray(&nalgebra::Point2::new(u, v))
            .is_none_or(|r| r.xy().norm().atan2(r.z).to_degrees() > WIDE_ANGLE_DEG)
    })
}

/// Calibrate and cross-validate each of `models` on `views` (named `names`) with `options`
/// (its model replaced) and choose one (module documentation). With
/// [`CalibrationOptions::board_warp`] each model is a candidate twice, on a flat board and with
/// the board's deflection (2 parameters more, named `MODEL + board_warp`), so that the deflection
/// is kept only where the held-out views support it. Fails only if every candidate fails.
pub fn select_model(
    views: &[PlanarView],
    names: &[String],
    image_size: (u32, u32),
    options: &CalibrationOptions,
    cv: &CrossValidationOptions,
    models: &[DistortionModel],
) -> Result<Selection> {
    let warps: &[bool] = if options.board_warp { &[false, true] } else { &[false] };
    let scored: Vec<Scored> = models
        .iter()
        .flat_map(|&model| warps.iter().map(move |&board_warp| (model, board_warp)))
        .map(|(model, board_warp)| {
            let options = CalibrationOptions {
                model,
                board_warp,
                ..options.clone()
            };
            let result = calibrate(views, image_size, &options)
                .and_then(|c| Ok((c, cross_validate(views, names, image_size, &options, cv)?)));
            let fixed = options.fixed.iter().filter(|f| model_has(model, f)).count();
            Scored {
                label: candidate_label(model, board_warp),
                parameters: 4 + model.len() - fixed + if board_warp { 2 } else { 0 },
                result,
            }
        })
        .collect();
    choose(scored, cv)
}

/// A candidate's name: the model's ([`DistortionModel::name`]), `+ board_warp` with the
/// board's deflection.
pub fn candidate_label(model: DistortionModel, board_warp: bool) -> String {
    if board_warp {
        format!("{} + board_warp", model.name())
    } else {
        model.name().to_string()
    }
}

/// Whether `model`'s parameter vector has the parameter `name`.
fn model_has(model: DistortionModel, name: &str) -> bool {
    (0..4 + model.len()).any(|i| crate::camera::calibrate::parameter_name(model, i) == name)
}

/// The held-out error of each halving.
fn errors(cv: &CrossValidationOut) -> Vec<f64> {
    cv.halves.iter().map(|h| h.held_out_rms_px).collect()
}

/// Mean and `mean/(sd/√k)` of the paired differences `a − b` (`None` where they do not vary).
fn paired(a: &[f64], b: &[f64]) -> (f64, Option<f64>) {
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    let k = d.len() as f64;
    let mean = d.iter().sum::<f64>() / k;
    let var = d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (k - 1.0).max(1.0);
    let se = (var / k).sqrt();
    (mean, (se > 0.0).then(|| mean / se))
}

/// The table and the choice of the scored candidates.
fn choose(scored: Vec<Scored>, cv: &CrossValidationOptions) -> Result<Selection> {
    let score = |i: usize| scored[i].result.as_ref().ok().map(|(_, c)| c.held_out_rms_px);
    let Some((best, _)) = (0..scored.len())
        .filter_map(|i| score(i).map(|e| (i, e)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
    else {
        return Err(first_error(scored));
    };
    let best_errors = scored[best].result.as_ref().map(|(_, c)| errors(c)).unwrap_or_default();
    // The best paired with itself has no t (its differences do not vary).
    let mut rows: Vec<CandidateOut> = scored.iter().map(|s| candidate_row(s, &best_errors)).collect();
    let chosen = (0..rows.len())
        .find(|&i| i == best || rows[i].verdict == NOT_WORSE)
        .unwrap_or(best);
    rows[chosen].verdict = "chosen".into();
    let out = ModelSelectionOut {
        chosen: rows[chosen].model.clone(),
        best: rows[best].model.clone(),
        rule: format!(
            "the first candidate (fewest parameters) whose held-out reprojection error over the same {} halvings \
             is not significantly worse than the best's: mean paired excess ≤ {SIGNIFICANCE_T}·its standard error",
            cv.halvings
        ),
        halvings: cv.halvings,
        seed: cv.seed,
        candidates: rows,
    };
    let (calibration, cross_validation) = scored
        .into_iter()
        .nth(chosen)
        .and_then(|s| s.result.ok())
        .ok_or_else(|| Error::degenerate("the model selection", "the chosen model has no calibration"))?;
    Ok(Selection {
        calibration,
        cross_validation,
        out,
    })
}

/// The verdict of a candidate not significantly worse than the best.
const NOT_WORSE: &str = "not significantly worse";

/// A candidate's row, its held-out errors paired with the best's.
fn candidate_row(s: &Scored, best_errors: &[f64]) -> CandidateOut {
    let mut row = CandidateOut {
        model: s.label.clone(),
        parameters: s.parameters,
        rms_px: None,
        cv_rms_px: None,
        cv_projection_median_px: None,
        cv_excess_px: None,
        t: None,
        verdict: String::new(),
    };
    match &s.result {
        Ok((cal, cv)) => {
            let (excess, t) = paired(&errors(cv), best_errors);
            let fits = t.map_or(excess <= 0.0, |t| t <= SIGNIFICANCE_T);
            row.rms_px = Some(cal.rms_px);
            row.cv_rms_px = Some(cv.held_out_rms_px);
            row.cv_projection_median_px = Some(cv.projection_difference.median_px);
            row.cv_excess_px = Some(excess);
            row.t = t;
            row.verdict = if fits { NOT_WORSE } else { "significantly worse" }.into();
        }
        Err(e) => row.verdict = format!("failed: {e}"),
    }
    row
}

/// The error of the first candidate (all failed).
fn first_error(scored: Vec<Scored>) -> Error {
    scored
        .into_iter()
        .find_map(|s| s.result.err())
        .unwrap_or_else(|| Error::degenerate("the model selection", "no candidate models"))
}

/// [`select_model`] for a calibration from detections (its views, named by their images).
#[cfg(feature = "images")]
pub fn select_model_for(
    cal: &crate::camera::ImageCalibration,
    options: &CalibrationOptions,
    cv: &CrossValidationOptions,
    models: &[DistortionModel],
) -> Result<Selection> {
    let (names, size) = crate::camera::crossval::named_views(cal, "the model selection")?;
    select_model(&cal.views, &names, size, options, cv, models)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paired_differences() {
        let (mean, t) = paired(&[1.0, 2.0, 3.0], &[0.5, 1.5, 2.0]);
        assert!((mean - 2.0 / 3.0).abs() < 1e-15);
        // d = (0.5, 0.5, 1.0): sd = 0.2887, se = 0.1667, t = 4.
        assert!((t.unwrap() - 4.0).abs() < 1e-12, "{t:?}");
        assert_eq!(paired(&[1.0, 2.0], &[1.0, 2.0]), (0.0, None));
    }

    #[test]
    fn a_narrow_camera_is_not_wide_angle_and_a_short_focal_length_is() {
        let mut c = CameraModel::pinhole(536.0, 536.0, 320.0, 240.0);
        c.image_size = Some((640, 480));
        assert!(!is_wide_angle(&c));
        assert_eq!(candidates(&c, false), CANDIDATES.to_vec());
        c.fx = 150.0;
        c.fy = 150.0;
        assert!(is_wide_angle(&c));
        assert_eq!(candidates(&c, false).last(), Some(&DistortionModel::Fisheye));
    }
}
