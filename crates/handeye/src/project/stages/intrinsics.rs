//! Stage 5, **intrinsics**: the camera from the intrinsics images (Zhang + Levenberg–Marquardt),
//! or from a camera file; on request (`[camera] cross_validate`, or the caller's override), the
//! split-half cross-validation of the intrinsics' σ ([`crate::camera::crossval`]) with the
//! stage's own calibration options.

use std::path::PathBuf;

use nalgebra::{Point2, Vector2};

use crate::board::{BoardDetection, DetectStatus};
use crate::camera::crossval::{CrossValidationOptions, CrossValidationOut, cross_validate};
use crate::camera::{CalibrationOptions, CameraModel, ImageCalibration, calibrate_detections, read_camera_file};
use crate::error::{Error, InputError, Result};
use crate::project::file::{CameraSource, FileRef, Project};

use super::common::{Notes, Skipped, in_field};
use super::detect::{Detected, Detections, project_reason};

/// One intrinsics image's result.
#[derive(Debug, Clone, PartialEq)]
pub struct IntrinsicsView {
    /// The image, as written in the project.
    pub image: String,
    /// Its RMS reprojection error, px.
    pub rms_px: f64,
    /// Flagged as an outlier view.
    pub outlier: bool,
    /// The detected corners, px, in the calibration's corner order.
    pub corners_px: Vec<Point2<f64>>,
    /// Each corner's ChArUco id, in the same order (ChArUco boards only).
    pub corner_ids: Option<Vec<usize>>,
    /// Residual `projected − observed` of each corner, px, in the same order.
    pub residuals_px: Vec<Vector2<f64>>,
    /// The corners came from the project's corner file, not from the image.
    pub from_corner_file: bool,
}

/// The camera stage.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraResult {
    /// The camera used for the board poses.
    pub camera: CameraModel,
    /// `images` or `file`.
    pub source: String,
    /// RMS reprojection error of the calibration (or the file's), px.
    pub rms_px: Option<f64>,
    /// Standard deviations of the intrinsics, by name.
    pub std_dev: Option<Vec<(String, f64)>>,
    /// Covariance of the intrinsics in [`Self::std_dev`]'s order (calibrated from images).
    pub covariance: Option<nalgebra::DMatrix<f64>>,
    /// Per intrinsics image.
    pub views: Vec<IntrinsicsView>,
    /// The split-half cross-validation of the σ, if asked for (its halves name the images as
    /// written in the project).
    pub cross_validation: Option<CrossValidationOut>,
}

/// The number of cross-validation halvings and who asked for it.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Halvings {
    /// The project's `[camera] cross_validate`.
    Project(usize),
    /// The caller's option `cross_validate`, which overrides the project.
    Caller(usize),
}

/// The camera of `project`: read from its camera file, or calibrated from the intrinsics images
/// found in `detections`. With `skip_bad`, an image without the board is left out (in
/// `notes.skipped`); outlier views are warned about. `cross_validate` (a number of halvings)
/// overrides the project's `[camera] cross_validate`; it is refused with a camera file or 0.
pub fn intrinsics(
    project: &Project,
    detections: &Detections,
    skip_bad: bool,
    cross_validate: Option<usize>,
    notes: &mut Notes,
) -> Result<CameraResult> {
    match &project.camera {
        CameraSource::File(_) if cross_validate.is_some() => Err(InputError::new(
            "cross-validation needs the intrinsics images, but the project reads the camera from a file",
        )
        .item("cross_validate")
        .help("calibrate from images ([camera] images = [\"…\"]) or run without cross-validation")
        .into()),
        CameraSource::File(f) => {
            let c = read_camera_file(&f.path).map_err(|e| in_field(e.into(), project, f, "the camera file"))?;
            Ok(CameraResult {
                camera: c.camera,
                source: "file".into(),
                rms_px: c.rms_px,
                std_dev: None,
                covariance: None,
                views: Vec::new(),
                cross_validation: None,
            })
        }
        CameraSource::Images {
            options,
            cross_validate: from_project,
            ..
        } => {
            let halvings = match (cross_validate, from_project) {
                (Some(0), _) => {
                    return Err(InputError::new("0 halvings: cross-validation needs at least one")
                        .item("cross_validate")
                        .help("give a number of halvings from 1 (10 is the default), or none")
                        .into());
                }
                (Some(k), _) => Some(Halvings::Caller(k)),
                (None, k) => k.map(Halvings::Project),
            };
            calibrated(project, &detections.intrinsics, options, skip_bad, halvings, notes)
        }
    }
}

/// The detections usable for the calibration; an image without the board is an error, or left
/// out with `skip_bad`.
fn usable(
    project: &Project,
    images: &[(FileRef, Detected)],
    skip_bad: bool,
    notes: &mut Notes,
) -> Result<Vec<BoardDetection>> {
    let mut usable = Vec::new();
    for (f, d) in images {
        match &d.detection.status {
            DetectStatus::Unreadable(e) if skip_bad => notes.skipped.push(Skipped {
                configuration: "intrinsics".into(),
                file: f.display(),
                reason: format!("the image cannot be read: {}", e.message),
            }),
            DetectStatus::Unreadable(e) => {
                return Err(in_field(e.clone().into(), project, f, "an intrinsics image"));
            }
            DetectStatus::NotFound(why) => {
                let reason = format!("the board is not found: {}", project_reason(why));
                if !skip_bad {
                    return Err(in_field(
                        InputError::new(reason)
                            .help("check the image, or use the option `skip_bad` to calibrate without it")
                            .into(),
                        project,
                        f,
                        "an intrinsics image",
                    ));
                }
                notes.skipped.push(Skipped {
                    configuration: "intrinsics".into(),
                    file: f.display(),
                    reason,
                });
            }
            DetectStatus::Found => usable.push(d.detection.clone()),
        }
    }
    Ok(usable)
}

fn calibrated(
    project: &Project,
    images: &[(FileRef, Detected)],
    options: &CalibrationOptions,
    skip_bad: bool,
    halvings: Option<Halvings>,
    notes: &mut Notes,
) -> Result<CameraResult> {
    let usable = usable(project, images, skip_bad, notes)?;
    let cal = calibrate_detections(&usable, &project.board, options).map_err(|e| match e {
        Error::Input(ie) => Error::Input(ie.item("camera.images")),
        other => other,
    })?;
    let name_of = |p: &PathBuf| -> String {
        images
            .iter()
            .find(|(f, _)| &f.path == p)
            .map_or_else(|| p.display().to_string(), |(f, _)| f.display())
    };
    let views = cal
        .paths
        .iter()
        .zip(&cal.calibration.views)
        .map(|(p, v)| {
            let i = images.iter().position(|(_, d)| &d.detection.path == p);
            IntrinsicsView {
                image: name_of(p),
                rms_px: v.rms_px,
                outlier: v.outlier,
                corners_px: i.map_or_else(Vec::new, |i| images[i].1.detection.points()),
                corner_ids: i.and_then(|i| images[i].1.detection.charuco_ids(&project.board)),
                residuals_px: v.residuals.clone(),
                from_corner_file: i.is_some_and(|i| images[i].1.from_corner_file),
            }
        })
        .collect::<Vec<_>>();
    let names: Vec<String> = views.iter().map(|v| v.image.clone()).collect();
    let cross_validation = halvings
        .map(|h| cross_validation(project, &cal, &names, options, h))
        .transpose()?;
    for v in views.iter().filter(|v| v.outlier) {
        notes.warnings.push(format!(
            "intrinsics image {}: RMS {:.3} px, an outlier view",
            v.image, v.rms_px
        ));
    }
    Ok(CameraResult {
        camera: cal.calibration.camera,
        source: "images".into(),
        rms_px: Some(cal.calibration.rms_px),
        std_dev: cal.calibration.std_dev.clone(),
        covariance: cal.calibration.covariance.clone(),
        views,
        cross_validation,
    })
}

/// The cross-validation of `cal`'s views (named `names`) with the stage's `options`. Its bad
/// input (too few views) names the project's key, or the caller's option.
fn cross_validation(
    project: &Project,
    cal: &ImageCalibration,
    names: &[String],
    options: &CalibrationOptions,
    halvings: Halvings,
) -> Result<CrossValidationOut> {
    let (Halvings::Project(k) | Halvings::Caller(k)) = halvings;
    let size = cal
        .calibration
        .camera
        .image_size
        .ok_or_else(|| Error::degenerate("the cross-validation", "the calibration has no image size"))?;
    let cv = CrossValidationOptions {
        halvings: k,
        ..CrossValidationOptions::default()
    };
    cross_validate(&cal.views, names, size, options, &cv).map_err(|e| match (e, halvings) {
        (Error::Input(ie), Halvings::Project(_)) => Error::Input(
            ie.file(&project.path)
                .item("camera.cross_validate")
                .help("add intrinsics images, or remove `cross_validate`"),
        ),
        (e, _) => e,
    })
}
