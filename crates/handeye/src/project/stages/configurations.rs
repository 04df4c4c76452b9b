//! Stage 6, **configurations**: per configuration `camera_from_board` (PnP),
//! `tracker_from_flange` (markers registered, or given), `base_from_flange` (for the
//! verification) and eq. 4, `flange_from_camera`; its covariance is set by the mean stage.

use nalgebra::{Matrix6, Point2};

use crate::camera::{BoardPose, Unusable, board_pose, pose_sensitivity, usable_for_pose};
use crate::error::{Error, InputError, Result};
use crate::geometry::{Board, Camera, Flange, Se3, Tracker, Transform};
use crate::measure::{RegisterOptions, Registration, register};
use crate::project::file::{ConfigurationSpec, FlangePose, Project, RobotPose};
use crate::robot::KinematicModel;

use super::board::BoardResult;
use super::common::{Estimate, Notes, Skipped, check_scale, in_field, read_point_ref, read_transform_ref};
use super::detect::{Detected, Detections, project_reason};
use super::flange::FlangeResult;
use super::intrinsics::CameraResult;

/// What the detector found in a configuration's image.
#[derive(Debug, Clone, PartialEq)]
pub struct DetectionSummary {
    /// Corners found.
    pub corners: usize,
    /// The labelling could not be decided from the image (symmetric board).
    pub ambiguous: bool,
    /// Median edge width, px.
    pub sharpness_px: Option<f64>,
    /// Where corner (0, 0) is in the image, px.
    pub origin_px: Point2<f64>,
    /// Every corner, px, in board order (the board pose's residuals follow it).
    pub corners_px: Vec<Point2<f64>>,
    /// Each corner's ChArUco id, in the order of `corners_px` (ChArUco boards only).
    pub corner_ids: Option<Vec<usize>>,
    /// The image's width and height, px.
    pub image_size: (u32, u32),
    /// The corners came from the project's corner file, not from the image.
    pub from_corner_file: bool,
}

/// One configuration's result.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigurationResult {
    /// Its name.
    pub name: String,
    /// Its image, as written in the project.
    pub image: String,
    /// The detection.
    pub detection: DetectionSummary,
    /// The board pose (PnP) with its RMS, covariance and planar ambiguity.
    pub board_pose: BoardPose,
    /// `tracker_from_flange`.
    pub tracker_from_flange: Estimate<Tracker, Flange>,
    /// `markers` (registered) or `given`.
    pub flange_source: String,
    /// Marker registration RMS and largest residual (mm).
    pub marker_residuals: Option<(f64, f64)>,
    /// Covariance of the marker registration alone (tracker frame, left; without the flange
    /// frame's shared error).
    pub registration_covariance: Option<Matrix6<f64>>,
    /// Sensitivity of the board pose to the intrinsics (`6 × n`, the calibration's parameter
    /// order), when the intrinsics have a covariance.
    pub intrinsics_sensitivity: Option<nalgebra::DMatrix<f64>>,
    /// Eq. 4: `flange_from_camera` of this configuration, covariance by first-order propagation
    /// of every error source ([`StaticResult::budget`]).
    pub flange_from_camera: Estimate<Flange, Camera>,
    /// `base_from_flange`, when the robot's pose is given.
    pub base_from_flange: Option<Se3>,
    /// Where the robot pose came from.
    pub robot_source: Option<String>,
}

/// What the configurations stage uses of the earlier stages.
pub struct Inputs<'a> {
    /// The camera.
    pub camera: &'a CameraResult,
    /// The board in the tracker frame.
    pub board_in_world: &'a BoardResult,
    /// The flange (markers in the flange frame).
    pub flange: &'a FlangeResult,
    /// The robot model, for joint angles.
    pub robot_model: Option<&'a KinematicModel>,
}

/// The robot model of `project`, if it has a `[robot]` table.
pub fn robot_model(project: &Project) -> Result<Option<KinematicModel>> {
    project
        .robot
        .as_ref()
        .map(|r| {
            crate::robot::load_model(&r.model, Some(&project.dir))
                .map_err(|e| Error::from(e.file(&project.path).item("robot.model")))
        })
        .transpose()
}

/// Every configuration of `project`, in project order. A configuration that fails stops the
/// run, or with `skip_bad` is left out (in `notes.skipped`); none left is degenerate.
pub fn configurations(
    project: &Project,
    inputs: &Inputs<'_>,
    detections: &Detections,
    skip_bad: bool,
    notes: &mut Notes,
) -> Result<Vec<ConfigurationResult>> {
    project.board.square()?;
    let mut done = Vec::new();
    for (spec, d) in project.configurations.iter().zip(&detections.configurations) {
        match configuration(project, inputs, spec, d, notes) {
            Ok(c) => done.push(c),
            Err(e) if skip_bad => notes.skipped.push(Skipped {
                configuration: spec.name.clone(),
                file: spec.image.display(),
                reason: e.to_string(),
            }),
            Err(e) => return Err(e),
        }
    }
    if done.is_empty() {
        return Err(Error::degenerate(
            "flange_from_camera",
            format!(
                "every configuration was left out ({})",
                notes
                    .skipped
                    .iter()
                    .map(|s| format!("{}: {}", s.configuration, s.reason))
                    .collect::<Vec<_>>()
                    .join("; ")
            ),
        ));
    }
    Ok(done)
}

/// One configuration: its detection checked, its board pose, flange pose, robot pose and eq. 4.
fn configuration(
    project: &Project,
    inputs: &Inputs<'_>,
    spec: &ConfigurationSpec,
    detected: &Detected,
    notes: &mut Notes,
) -> Result<ConfigurationResult> {
    let what = format!("configuration `{}`", spec.name);
    let d = &detected.detection;
    check_detection(project, inputs.camera, spec, detected, &what)?;
    let camera = &inputs.camera.camera;
    // Each corner's board point by its label: a ChArUco view holds the corners it saw.
    let object = &d.object_points(&project.board)?[..];
    let pose = board_pose(camera, object, &d.points()).map_err(|e| in_field(e, project, &spec.image, &what))?;
    let flange = flange_pose(project, inputs.flange, spec, &what, notes)?;
    let camera_from_board: Transform<Camera, Board> = Transform::from_se3(pose.camera_from_board);
    let fc = crate::chain::flange_from_camera(
        &flange.tracker_from_flange.transform,
        &inputs.board_in_world.tracker_from_board.transform,
        &camera_from_board,
    );
    let (base_from_flange, robot_source) = robot_pose(project, inputs.robot_model, spec, &what)?;
    Ok(ConfigurationResult {
        name: spec.name.clone(),
        image: spec.image.display(),
        detection: DetectionSummary {
            corners: d.corners.len(),
            ambiguous: d.ambiguous,
            sharpness_px: d.sharpness_px,
            origin_px: d.corners.first().map_or(Point2::origin(), |c| c.position),
            corners_px: d.points(),
            corner_ids: d.charuco_ids(&project.board),
            image_size: (d.width, d.height),
            from_corner_file: detected.from_corner_file,
        },
        intrinsics_sensitivity: inputs.camera.std_dev.as_ref().and_then(|sd| {
            let steps: Vec<f64> = sd.iter().map(|(_, s)| 0.1 * s).collect();
            pose_sensitivity(camera, object, &d.points(), &pose.camera_from_board, &steps)
        }),
        board_pose: pose,
        tracker_from_flange: flange.tracker_from_flange,
        flange_source: flange.source,
        marker_residuals: flange.marker_residuals,
        registration_covariance: flange.registration_covariance,
        // Set with every error source by the mean stage.
        flange_from_camera: Estimate {
            transform: fc,
            covariance: None,
        },
        base_from_flange,
        robot_source,
    })
}

/// The image usable for a pose: the whole board found, at the camera's calibrated size.
fn check_detection(
    project: &Project,
    camera: &CameraResult,
    spec: &ConfigurationSpec,
    detected: &Detected,
    what: &str,
) -> Result<()> {
    let d = &detected.detection;
    let image = &spec.image;
    let message = match usable_for_pose(d, &camera.camera, &project.board) {
        Ok(()) => return Ok(()),
        Err(Unusable::Unreadable(e)) => return Err(in_field(e.into(), project, image, what)),
        Err(Unusable::NotFound(why)) => {
            return Err(in_field(
                InputError::new(format!("the board is not found in the image: {}", project_reason(&why)))
                    .help("check the image, or use the option `skip_bad` to leave the configuration out")
                    .into(),
                project,
                image,
                what,
            ));
        }
        Err(Unusable::Partial) => "only part of the board is visible in the image".to_string(),
        Err(Unusable::Size {
            image: (iw, ih),
            camera: (w, h),
        }) => {
            format!("the image is {iw}×{ih}, the camera was calibrated at {w}×{h}")
        }
    };
    Err(in_field(InputError::new(message).into(), project, image, what))
}

/// A configuration's flange pose and where it came from.
struct FlangeMeasurement {
    tracker_from_flange: Estimate<Tracker, Flange>,
    source: String,
    marker_residuals: Option<(f64, f64)>,
    registration_covariance: Option<Matrix6<f64>>,
}

fn flange_pose(
    project: &Project,
    flange: &FlangeResult,
    spec: &ConfigurationSpec,
    what: &str,
    notes: &mut Notes,
) -> Result<FlangeMeasurement> {
    match &spec.flange {
        FlangePose::Given(f) => Ok(FlangeMeasurement {
            tracker_from_flange: Estimate {
                transform: Transform::from_se3(read_transform_ref(project, f, "tracker", "flange", what)?),
                covariance: None,
            },
            source: "given".to_string(),
            marker_residuals: None,
            registration_covariance: None,
        }),
        FlangePose::Markers(f) => {
            let m = read_point_ref(project, f, what)?;
            let options = RegisterOptions {
                sigma: project.marker_sigma,
                ..RegisterOptions::default()
            };
            let r: Registration<Tracker, Flange> = register(&flange.markers_in_flange, &m.points, &options)
                .map_err(|e| in_field(e, project, f, &format!("{what}: the flange markers")))?;
            check_scale(&r, project, f, what, notes)?;
            // The flange frame's own error is shared: ε in the flange frame → Ad_T·ε.
            let covariance = flange.frame_covariance.map(|c| {
                let ad = r.transform.transform.se3().adjoint();
                r.transform.covariance + ad * c * ad.transpose()
            });
            Ok(FlangeMeasurement {
                tracker_from_flange: Estimate {
                    transform: r.transform.transform,
                    covariance,
                },
                source: "markers".to_string(),
                marker_residuals: Some((r.rms, r.max_residual)),
                registration_covariance: Some(r.transform.covariance),
            })
        }
    }
}

/// `base_from_flange` of a configuration (forward kinematics of its joints, or a transform
/// file) and where it came from.
fn robot_pose(
    project: &Project,
    model: Option<&KinematicModel>,
    spec: &ConfigurationSpec,
    what: &str,
) -> Result<(Option<Se3>, Option<String>)> {
    match (&spec.robot, model) {
        (Some(RobotPose::Joints(q, source)), Some(model)) => {
            let pose = model.forward(q).map_err(|e| {
                Error::from(
                    e.file(&project.path)
                        .item(format!("configurations.{}.joints", spec.name)),
                )
            })?;
            Ok((Some(*pose.se3()), Some(source.clone())))
        }
        (Some(RobotPose::BaseFromFlange(f)), _) => Ok((
            Some(read_transform_ref(project, f, "base", "flange", what)?),
            Some(f.display()),
        )),
        _ => Ok((None, None)),
    }
}
