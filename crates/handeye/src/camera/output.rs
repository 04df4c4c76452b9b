//! What `board-pose` writes (each image's board pose as the one transform object with its
//! covariance, its fit, or why it has none) and what `intrinsics` writes ([`IntrinsicsOut`]).

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::camera::BoardPose;
use crate::camera::crossval::CrossValidationOut;
use crate::camera::select::ModelSelectionOut;
use crate::camera::warp::BoardWarpOut;
#[cfg(feature = "images")]
use crate::camera::{CalibrationOptions, ImageCalibration, ViewResult};
use crate::error::Result;
use crate::io::{LengthUnit, TransformOut};

/// The poses of a board in several images, seen by one camera.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct BoardPosesOut {
    /// The camera file.
    pub camera: String,
    /// One per image, in the order given.
    pub images: Vec<ImagePoseOut>,
}

/// One image: its pose, or why it has none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ImagePoseOut {
    /// The image file.
    pub path: String,
    /// The board was found.
    pub found: bool,
    /// The key of the pose in a written transform file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The corner labelling was ambiguous (a symmetric board).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub labelling_ambiguous: Option<bool>,
    /// The pose, with its covariance.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera_from_board: Option<TransformOut>,
    /// RMS reprojection error, px.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rms_px: Option<f64>,
    /// The other planar solution.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub planar_ambiguity: Option<PlanarAmbiguityOut>,
    /// Why the board gives no pose (not found, partial).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// The error that stopped the pose.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// The other planar solution of a board pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PlanarAmbiguityOut {
    /// It fits almost as well: the pose is not certain.
    pub ambiguous: bool,
    /// Its RMS, px, if it is a distinct minimum.
    pub second_rms_px: Option<f64>,
}

impl ImagePoseOut {
    /// An image without a pose.
    pub fn without_pose(path: &str, found: bool) -> Self {
        Self {
            path: path.to_string(),
            found,
            name: None,
            labelling_ambiguous: None,
            camera_from_board: None,
            rms_px: None,
            planar_ambiguity: None,
            reason: None,
            error: None,
        }
    }

    /// An image with its pose (lengths in `unit`), named `name`.
    pub fn with_pose(
        path: &str,
        name: &str,
        labelling_ambiguous: bool,
        pose: &BoardPose,
        unit: LengthUnit,
    ) -> Result<Self> {
        Ok(Self {
            name: Some(name.to_string()),
            labelling_ambiguous: Some(labelling_ambiguous),
            camera_from_board: Some(TransformOut::with_covariance(
                "camera",
                "board",
                &pose.camera_from_board,
                pose.covariance.as_ref(),
                unit,
            )?),
            rms_px: Some(pose.rms_px),
            planar_ambiguity: Some(PlanarAmbiguityOut {
                ambiguous: pose.ambiguous,
                second_rms_px: pose.alternative.map(|a| a.1),
            }),
            ..Self::without_pose(path, true)
        })
    }
}

/// What `intrinsics` writes: the camera (the keys of a JSON camera file, so that the document
/// is itself one), each view's pose and residuals, the images not used, and the warnings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct IntrinsicsOut {
    /// Image width, px.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub image_width: Option<u32>,
    /// Image height, px.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub image_height: Option<u32>,
    /// `[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]`.
    pub camera_matrix: [[f64; 3]; 3],
    /// `plumb_bob`, `rational_polynomial`, … or `none`.
    pub distortion_model: String,
    /// OpenCV order: k1, k2, p1, p2, k3 (k4, k5, k6).
    pub dist_coeffs: Vec<f64>,
    /// RMS reprojection error over all corners, px.
    pub rms_px: f64,
    /// `[width, height]`, px.
    pub image_size: Option<[u32; 2]>,
    /// 1σ of each parameter (`fx`, `cx`, `k1`, …), where the calibration has a covariance.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub std_dev: Option<BTreeMap<String, f64>>,
    /// The covariance model of `std_dev`: `view_clustered` (noise and what differs between
    /// views, docs/uncertainty.md) or `gaussian` (noise only, as OpenCV).
    pub std_dev_model: String,
    /// The board's deflection estimated with the intrinsics (`--board-warp`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub board_warp: Option<BoardWarpOut>,
    /// Split-half cross-validation of the σ, if asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cross_validation: Option<CrossValidationOut>,
    /// The candidate models and the choice, with `--model auto`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_selection: Option<ModelSelectionOut>,
    /// Each view used, in input order.
    pub per_view: Vec<ViewCalibrationOut>,
    /// The images not used, with the reason.
    pub not_used: Vec<NotUsedOut>,
    /// Steps of the refinement.
    pub iterations: usize,
    /// The refinement met its convergence test.
    pub converged: bool,
    /// Things the user should know (no convergence, no standard deviations, outlier views).
    pub warnings: Vec<String>,
}

/// One calibrated view.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ViewCalibrationOut {
    /// The image.
    pub path: String,
    /// RMS reprojection error, px.
    pub rms_px: f64,
    /// Its RMS is more than the outlier factor times the median view's.
    pub outlier: bool,
    /// The board's pose (mm).
    pub camera_from_board: TransformOut,
    /// Residual `projected − observed` per corner, px.
    pub residuals_px: Vec<[f64; 2]>,
}

/// An image not used, with the reason.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct NotUsedOut {
    /// The image.
    pub path: String,
    /// Why.
    pub reason: String,
}

#[cfg(feature = "images")]
impl IntrinsicsOut {
    /// [`Self::new`], with the split-half cross-validation of `cross_validate` if given.
    pub fn with_cross_validation(
        cal: &ImageCalibration,
        options: &CalibrationOptions,
        cross_validate: Option<&crate::camera::crossval::CrossValidationOptions>,
    ) -> Result<Self> {
        let mut doc = Self::new(cal, options)?;
        if let Some(cv) = cross_validate {
            doc.cross_validation = Some(crate::camera::crossval::cross_validate_calibration(cal, options, cv)?);
        }
        Ok(doc)
    }

    /// The model of `--model auto` for the views of `cal` ([`crate::camera::select`]; fisheye
    /// among the candidates only for a wide-angle camera): the chosen model's calibration and
    /// its document with the table of candidates, and the chosen model's cross-validation if
    /// `report_cross_validation`.
    pub fn with_model_selection(
        cal: &ImageCalibration,
        options: &CalibrationOptions,
        cv: &crate::camera::crossval::CrossValidationOptions,
        report_cross_validation: bool,
    ) -> Result<(ImageCalibration, Self)> {
        use crate::camera::select::{candidates, select_model_for};
        let models = candidates(&cal.calibration.camera, false);
        let selection = select_model_for(cal, options, cv, &models)?;
        let chosen = ImageCalibration {
            calibration: selection.calibration,
            ..cal.clone()
        };
        let options = CalibrationOptions {
            model: chosen.calibration.camera.model,
            ..options.clone()
        };
        let mut doc = Self::new(&chosen, &options)?;
        doc.model_selection = Some(selection.out);
        if report_cross_validation {
            doc.cross_validation = Some(selection.cross_validation);
        }
        Ok((chosen, doc))
    }

    /// The document of a calibration from images; `options` are the ones it ran with (for the
    /// outlier warning). Refuses a non-finite camera or pose.
    pub fn new(cal: &ImageCalibration, options: &CalibrationOptions) -> Result<Self> {
        let c = &cal.calibration;
        let cam = &c.camera;
        let k = cam.camera_matrix();
        crate::io::output::check_finite(
            "the camera model",
            k.iter().chain(cam.coefficients().iter()).chain([&c.rms_px]),
        )?;
        let per_view = cal
            .paths
            .iter()
            .zip(&c.views)
            .map(|(p, v)| view_out(p, v))
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            image_width: cam.image_size.map(|s| s.0),
            image_height: cam.image_size.map(|s| s.1),
            camera_matrix: std::array::from_fn(|r| std::array::from_fn(|col| k[(r, col)])),
            distortion_model: cam.model.file_name().to_string(),
            dist_coeffs: cam.coefficients().to_vec(),
            rms_px: c.rms_px,
            image_size: cam.image_size.map(|(w, h)| [w, h]),
            std_dev: c.std_dev.as_ref().map(|sd| sd.iter().cloned().collect()),
            std_dev_model: c.covariance_model.name().to_string(),
            board_warp: board_warp_out(c)?,
            cross_validation: None,
            model_selection: None,
            per_view,
            not_used: cal
                .skipped
                .iter()
                .map(|(p, why)| NotUsedOut {
                    path: p.display().to_string(),
                    reason: why.clone(),
                })
                .collect(),
            iterations: c.iterations,
            converged: c.converged,
            warnings: intrinsics_warnings(cal, options),
        })
    }
}

/// The document of a calibration's deflection, if it has one; refused if not finite.
pub fn board_warp_out(c: &crate::camera::Calibration) -> Result<Option<BoardWarpOut>> {
    let Some(w) = &c.board_warp else {
        return Ok(None);
    };
    crate::io::output::check_finite(
        "the board's deflection",
        w.deflection_mm.iter().chain(c.board_warp_std_dev.iter().flatten()),
    )?;
    Ok(Some(BoardWarpOut {
        deflection_mm: w.deflection_mm,
        std_dev_mm: c.board_warp_std_dev,
        extent_mm: w.extent,
        model: crate::camera::warp::MODEL.to_string(),
    }))
}

#[cfg(feature = "images")]
fn view_out(path: &std::path::Path, v: &ViewResult) -> Result<ViewCalibrationOut> {
    Ok(ViewCalibrationOut {
        path: path.display().to_string(),
        rms_px: v.rms_px,
        outlier: v.outlier,
        camera_from_board: TransformOut::new("camera", "board", &v.camera_from_board, LengthUnit::Millimetre)?,
        residuals_px: v.residuals.iter().map(|r| [r.x, r.y]).collect(),
    })
}

/// What the user should know about a calibration: the refinement did not converge, the
/// standard deviations are missing, a view is an outlier.
#[cfg(feature = "images")]
pub fn intrinsics_warnings(cal: &ImageCalibration, options: &CalibrationOptions) -> Vec<String> {
    let c = &cal.calibration;
    let mut w = Vec::new();
    if !c.converged {
        w.push(format!(
            "the refinement stopped after {} steps without meeting its convergence test",
            c.iterations
        ));
    }
    if let Some(e) = &c.std_dev_error {
        w.push(format!("no standard deviations: {e}"));
    }
    if let Some(note) = &c.covariance_note {
        w.push(note.clone());
    }
    for (p, v) in cal.paths.iter().zip(&c.views).filter(|(_, v)| v.outlier) {
        w.push(format!(
            "{}: RMS {:.3} px is more than {} times the median view's: check the image (blur, a wrong corner)",
            p.display(),
            v.rms_px,
            options.outlier_factor
        ));
    }
    w
}
