//! The pipeline: a project's raw files to `flange_from_camera`, stage by stage.
//!
//! 1. **world**: `tracker_from_world` from the block's faces (or given);
//! 2. **board**: `tracker_from_board = tracker_from_world · world_from_board` (eq. 2), or by
//!    registering probed board corners;
//! 3. **flange**: the flange frame from its probe points in the reference configuration, and the
//!    flange markers in that frame (`flange_from_tracker · markers`);
//! 4. **detect**: the board in every image (intrinsics and configurations, in parallel), or its
//!    corners from the project's corner file;
//! 5. **intrinsics**: the camera (Zhang + Levenberg–Marquardt), or a camera file;
//! 6. **configurations**: per configuration `camera_from_board` (PnP), `tracker_from_flange`
//!    (markers registered), and eq. 4, with first-order covariances;
//! 7. **labelling**: for a symmetric board, that every configuration labels the same corner;
//! 8. **mean**: the mean over configurations (chordal by default; Rodrigues, the paper's eq. 13,
//!    and geodesic beside it);
//! 9. **axxb**: the paper's verification (eq. 15, Table II) when the robot's poses are given.
//!
//! Everything is keyed by configuration name. A configuration that fails (no board in its image,
//! markers that do not register) stops the run with an error naming the configuration and the
//! file, unless [`RunOptions::skip_bad`] is set: then it is left out and listed in
//! [`RunResult::skipped`] with the reason.

use std::path::PathBuf;
use std::time::Instant;

use nalgebra::{DMatrix, Matrix6, Point2, Vector2, Vector3};

use crate::board::corner_file::known_or_detected;
use crate::board::{
    BoardDetection, BoardSymmetry, CalibTargetsDetector, DetectOptions, DetectStatus, detect_files, read_corner_file,
};
use crate::camera::read_camera_file;
use crate::camera::{BoardPose, CameraModel, board_pose, calibrate_detections, pose_sensitivity};
use crate::error::{Error, InputError, Result};
use crate::geometry::{
    Board, Camera, Comparison, Flange, Mean, MeanMethod, Se3, Tracker, Transform, World, compare, mean, so3,
};
use crate::io::{LengthUnit, ReadOptions, read_transform_file};
use crate::measure::{
    BlockOptions, FaceAngles, FitOptions, FlangeOptions, PointReadOptions, PointSet, ProbedPoint, RegisterOptions,
    Registration, block_frame, flange_frame, read_points, register,
};
use crate::motion::{
    AxxbMethod, CalibrateOptions, HandEyeSolution, MotionReport, PosePair, PoseSet, Selection, Setup, calibrate_axxb,
};
use crate::project::file::{
    BoardSource, CameraSource, FileRef, FlangePose, FlangeSource, Project, RobotPose, WorldSource,
};
use crate::robot::KinematicModel;
use crate::uncertainty::budget::{Linear, Sources};
use crate::uncertainty::{PoseErrors, Uncertain};

/// Options of [`run`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunOptions {
    /// Leave out a configuration (or an intrinsics image) that fails, and say so, instead of
    /// stopping.
    pub skip_bad: bool,
}

/// Wall time of one stage.
#[derive(Debug, Clone, PartialEq)]
pub struct Timing {
    /// The stage's name.
    pub stage: &'static str,
    /// Seconds.
    pub seconds: f64,
}

/// An estimated transform with its covariance (left perturbation, rad and mm, parent frame), if
/// known.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate<A: crate::geometry::Frame, B: crate::geometry::Frame> {
    /// The transform.
    pub transform: Transform<A, B>,
    /// Its 6×6 covariance, or `None`.
    pub covariance: Option<Matrix6<f64>>,
}

impl<A: crate::geometry::Frame, B: crate::geometry::Frame> Estimate<A, B> {
    fn uncertain(&self) -> Option<Uncertain<A, B>> {
        self.covariance.map(|c| Uncertain::new(self.transform, c))
    }
}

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
    /// Residual `projected − observed` of each corner, px, in the same order.
    pub residuals_px: Vec<Vector2<f64>>,
    /// The corners came from the project's corner file, not from the image.
    pub from_corner_file: bool,
}

/// The residuals of one fitted shape (a block face, the flange face, circle or cylinder).
#[derive(Debug, Clone, PartialEq)]
pub struct FitResiduals {
    /// What was fitted: `primary face`, `flange face`, `flange circle`, …
    pub name: String,
    /// `plane`, `circle` or `cylinder`.
    pub shape: &'static str,
    /// Signed orthogonal residual of every probed point, mm, in file order.
    pub residuals: Vec<f64>,
    /// `false` for a point rejected as an outlier.
    pub inliers: Vec<bool>,
}

impl FitResiduals {
    fn of<S>(name: &str, shape: &'static str, fit: &crate::measure::Fit<S>) -> Self {
        Self {
            name: name.to_string(),
            shape,
            residuals: fit.residuals.clone(),
            inliers: fit.inliers.clone(),
        }
    }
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
}

/// The world stage.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldResult {
    /// `tracker_from_world`.
    pub tracker_from_world: Estimate<Tracker, World>,
    /// `probed` or `given`.
    pub source: String,
    /// RMS and largest residual of the face fits (mm), when probed.
    pub residuals: Option<(f64, f64)>,
    /// Angles between the faces, when probed.
    pub face_angles: Option<FaceAngles>,
    /// The three face fits' residuals, when probed.
    pub fits: Vec<FitResiduals>,
}

/// The board stage.
#[derive(Debug, Clone, PartialEq)]
pub struct BoardResult {
    /// `world_from_board`, when given.
    pub world_from_board: Option<Transform<World, Board>>,
    /// `tracker_from_board`.
    pub tracker_from_board: Estimate<Tracker, Board>,
    /// `given` or `probed`.
    pub source: String,
    /// Registration RMS and largest residual (mm), when probed.
    pub residuals: Option<(f64, f64)>,
}

/// The flange stage.
#[derive(Debug, Clone, PartialEq)]
pub struct FlangeResult {
    /// `probed`, `markers_in_flange` or `none`.
    pub source: String,
    /// `tracker_from_flange` of the reference configuration (probed).
    pub reference: Option<Estimate<Tracker, Flange>>,
    /// RMS and largest residual of the flange fits (mm).
    pub residuals: Option<(f64, f64)>,
    /// The markers in the flange frame.
    pub markers_in_flange: Vec<ProbedPoint>,
    /// Covariance of the flange frame's error in the flange frame (shared by all
    /// configurations).
    pub frame_covariance: Option<Matrix6<f64>>,
    /// The face, circle and cylinder fits' residuals, when probed.
    pub fits: Vec<FitResiduals>,
}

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

/// A configuration (or image) left out with `--skip-bad`.
#[derive(Debug, Clone, PartialEq)]
pub struct Skipped {
    /// The configuration, or `intrinsics` for an intrinsics image.
    pub configuration: String,
    /// The file at fault.
    pub file: String,
    /// Why.
    pub reason: String,
}

/// The labelling check of a symmetric board.
#[derive(Debug, Clone, PartialEq)]
pub enum Labelling {
    /// The board has no symmetry: corner (0, 0) is decided by the image.
    Unambiguous,
    /// Symmetric, and every configuration's estimate agrees with the image-based labelling and
    /// disagrees with the turned one (by the angles given, degrees).
    Consistent {
        /// Largest rotation between two configurations' estimates with the image-based labels.
        spread_deg: f64,
        /// Smallest rotation between them if one configuration's labels were turned.
        turned_deg: f64,
    },
    /// Symmetric with one configuration: nothing to check against.
    Unchecked,
}

/// The mean over configurations.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticResult {
    /// The method of [`Self::mean`].
    pub method: MeanMethod,
    /// The result: `flange_from_camera`.
    pub mean: Mean,
    /// The paper's Rodrigues mean (eq. 13), beside it.
    pub rodrigues: Mean,
    /// The geodesic (Karcher) mean, beside it.
    pub geodesic: Mean,
    /// Covariance of [`Self::mean`] (left perturbation, flange frame, rad² and mm²), with the
    /// errors shared by the configurations counted once: see [`StaticBudget`].
    pub covariance: Option<Matrix6<f64>>,
    /// Where the mean's uncertainty comes from.
    pub budget: StaticBudget,
}

/// The error budget of the static result: each source's share of the mean's covariance.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StaticBudget {
    /// `(source, its contribution to the mean's covariance)`, largest first (by the translation
    /// σ at the result, then the rotation σ).
    pub contributions: Vec<(String, Matrix6<f64>)>,
    /// Inputs without an uncertainty, taken as exact (said in the report).
    pub omitted: Vec<String>,
}

/// The AX=XB verification.
#[allow(clippy::large_enum_variant)] // one per run: its size does not matter
#[derive(Debug, Clone, PartialEq)]
pub enum Verification {
    /// No robot data (or fewer than 3 configurations with it).
    Absent(String),
    /// The checks refused the data: the reason, never a number.
    Refused(String),
    /// Solved.
    Solved {
        /// The AX=XB result with its residuals.
        solution: HandEyeSolution,
        /// The motion checks.
        report: MotionReport,
        /// static − traditional (the paper's Table II): `compare(traditional, static)`.
        comparison: Comparison,
        /// A warning when the two disagree by more than a labelling turn would explain, or
        /// agree only with the board's labels turned.
        labelling_warning: Option<String>,
    },
}

/// Everything a run computed.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// The project file.
    pub project: PathBuf,
    /// The project's name.
    pub name: Option<String>,
    /// The board spec as written.
    pub board: String,
    /// The camera.
    pub camera: CameraResult,
    /// The world frame.
    pub world: WorldResult,
    /// The board.
    pub board_in_world: BoardResult,
    /// The flange.
    pub flange: FlangeResult,
    /// The configurations used, in project order.
    pub configurations: Vec<ConfigurationResult>,
    /// What was left out (only with `skip_bad`).
    pub skipped: Vec<Skipped>,
    /// The labelling check.
    pub labelling: Labelling,
    /// The static result.
    pub static_result: StaticResult,
    /// The verification.
    pub verification: Verification,
    /// Warnings (units, outlier views, ambiguity).
    pub warnings: Vec<String>,
    /// Wall time per stage.
    pub timings: Vec<Timing>,
}

struct Clock {
    last: Instant,
    timings: Vec<Timing>,
}

impl Clock {
    fn lap(&mut self, stage: &'static str) {
        let now = Instant::now();
        self.timings.push(Timing {
            stage,
            seconds: (now - self.last).as_secs_f64(),
        });
        self.last = now;
    }
}

/// Name the project field and file in an error from reading or computing with a file.
fn in_field(e: Error, project: &Project, f: &FileRef, what: &str) -> Error {
    let pfile = project
        .path
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().to_string());
    match e {
        Error::Input(mut ie) => {
            if ie.file.is_none() {
                ie.file = Some(f.path.clone());
            }
            let inner = ie.item.take();
            ie.item = Some(match inner {
                Some(i) => format!("{pfile} {}: {i}", f.field),
                None => format!("{pfile} {}", f.field),
            });
            ie.message = format!("{what}: {}", ie.message);
            Error::Input(ie)
        }
        Error::Degenerate { what: w, reason } => Error::Degenerate {
            what: format!("{w} ({what}; {pfile} {}, {})", f.field, f.written),
            reason,
        },
        other => other,
    }
}

fn read_point_ref(project: &Project, f: &FileRef, what: &str) -> Result<PointSet> {
    let options = PointReadOptions {
        default_unit: project.units,
        format: None,
    };
    let set = read_points(&f.path, &options).map_err(|e| in_field(e.into(), project, f, what))?;
    let set = match &f.selector {
        Some(label) => set
            .with_label(label)
            .map_err(|e| in_field(e.into(), project, f, what))?,
        None => set,
    };
    if let Some(w) = set.warnings.iter().find(|w| w.contains("unit") || w.contains("mm")) {
        return Err(in_field(
            InputError::new(format!("unit mismatch: {w}"))
                .help("state the file's unit with a `# units: m` (or `mm`) line")
                .into(),
            project,
            f,
            what,
        ));
    }
    Ok(set)
}

fn read_transform_ref(project: &Project, f: &FileRef, parent: &str, child: &str, what: &str) -> Result<Se3> {
    let file =
        read_transform_file(&f.path, &ReadOptions::default()).map_err(|e| in_field(e.into(), project, f, what))?;
    if let Some(w) = file.warnings.iter().find(|w| w.contains("implausib")) {
        return Err(in_field(
            InputError::new(format!("unit mismatch: {w}")).into(),
            project,
            f,
            what,
        ));
    }
    let r = file
        .select(parent, child, f.selector.as_deref())
        .map_err(|e| in_field(e.into(), project, f, what))?;
    Ok(r.se3)
}

fn check_scale<A: crate::geometry::Frame, B: crate::geometry::Frame>(
    r: &Registration<A, B>,
    project: &Project,
    f: &FileRef,
    what: &str,
) -> Result<()> {
    if (r.scale - 1.0).abs() > 0.01 {
        return Err(in_field(
            InputError::new(format!(
                "unit mismatch: the measured points are {:.4} times the size of the reference points",
                r.scale
            ))
            .help("one of the files is in another unit: state it with a `# units: m` (or `mm`) line")
            .into(),
            project,
            f,
            what,
        ));
    }
    Ok(())
}

fn fit_options(sigma: Option<f64>) -> FitOptions {
    FitOptions {
        sigma,
        ..FitOptions::default()
    }
}

/// The half turn of the board in its plane: the other labelling of a symmetric board,
/// `board_from_turned` (turned corner (0, 0) is corner (cols−1, rows−1)).
pub fn half_turn(cols: usize, rows: usize, square_mm: f64) -> Se3 {
    Se3::new(
        so3::axis_rotation(2, std::f64::consts::PI),
        Vector3::new((cols as f64 - 1.0) * square_mm, (rows as f64 - 1.0) * square_mm, 0.0),
    )
}

/// The detections of `paths`, in their order: from the project's corner file where it has the
/// image (matched by the normalized path), detected in the image otherwise (in parallel).
fn detect_or_read(project: &Project, paths: &[PathBuf]) -> Result<(Vec<BoardDetection>, Vec<bool>)> {
    let known: Vec<BoardDetection> = match &project.detections {
        Some(f) => {
            read_corner_file(&f.path, &project.board).map_err(|e| in_field(e.into(), project, f, "the corner file"))?
        }
        None => Vec::new(),
    };
    let detect = |missing: &[PathBuf]| {
        detect_files(
            missing,
            &project.board,
            &CalibTargetsDetector::default(),
            &DetectOptions::default(),
            &|_| {},
        )
    };
    paths
        .iter()
        .zip(known_or_detected(paths, &known, &detect))
        .map(|(p, d)| {
            d.ok_or_else(|| {
                Error::degenerate(
                    "the detections",
                    format!("the detector returned no result for {}", p.display()),
                )
            })
        })
        .collect::<Result<Vec<_>>>()
        .map(|v| v.into_iter().unzip())
}

/// Run the project's pipeline (see the module documentation).
pub fn run(project: &Project, options: &RunOptions) -> Result<RunResult> {
    let mut clock = Clock {
        last: Instant::now(),
        timings: Vec::new(),
    };
    let mut warnings = Vec::new();
    let mut skipped = Vec::new();
    let board = project.board;
    let square = board.square()?;

    // 1. World.
    let world = match &project.world {
        WorldSource::Given(f) => WorldResult {
            tracker_from_world: Estimate {
                transform: Transform::from_se3(read_transform_ref(
                    project,
                    f,
                    "tracker",
                    "world",
                    "tracker_from_world",
                )?),
                covariance: None,
            },
            source: "given".into(),
            residuals: None,
            face_angles: None,
            fits: Vec::new(),
        },
        WorldSource::Probed {
            primary,
            secondary,
            tertiary,
        } => {
            let faces = [
                read_point_ref(project, primary, "the block's primary face")?,
                read_point_ref(project, secondary, "the block's secondary face")?,
                read_point_ref(project, tertiary, "the block's tertiary face")?,
            ];
            let frame = block_frame(
                &faces[0].positions(),
                &faces[1].positions(),
                &faces[2].positions(),
                &BlockOptions {
                    fit: fit_options(project.probe_sigma),
                    ..BlockOptions::default()
                },
            )
            .map_err(|e| in_field(e, project, primary, "the world frame from the block's faces"))?;
            WorldResult {
                tracker_from_world: Estimate {
                    transform: frame.tracker_from_world,
                    covariance: frame.covariance,
                },
                source: "probed".into(),
                residuals: Some((frame.rms, frame.max_residual)),
                face_angles: Some(frame.angles),
                fits: frame
                    .faces
                    .iter()
                    .zip(["primary face", "secondary face", "tertiary face"])
                    .map(|(f, n)| FitResiduals::of(n, "plane", f))
                    .collect(),
            }
        }
    };
    clock.lap("world");

    // 2. Board.
    let board_in_world = match &project.board_in_world {
        BoardSource::Given(f) => {
            let wb: Transform<World, Board> =
                Transform::from_se3(read_transform_ref(project, f, "world", "board", "world_from_board")?);
            let tb = world.tracker_from_world.transform * wb;
            let covariance = world
                .tracker_from_world
                .uncertain()
                .map(|u| (u * Uncertain::exact(wb)).covariance);
            BoardResult {
                world_from_board: Some(wb),
                tracker_from_board: Estimate {
                    transform: tb,
                    covariance,
                },
                source: "given".into(),
                residuals: None,
            }
        }
        BoardSource::Probed(f) => {
            let probed = read_point_ref(project, f, "the probed board points")?;
            let grid = crate::measure::board_points::grid_corners(board.cols, board.rows, square);
            let r: Registration<Tracker, Board> = register(
                &grid,
                &probed.points,
                &RegisterOptions {
                    sigma: project.probe_sigma,
                    ..RegisterOptions::default()
                },
            )
            .map_err(|e| in_field(e, project, f, "tracker_from_board from the probed board points"))?;
            check_scale(&r, project, f, "the probed board points")?;
            BoardResult {
                world_from_board: None,
                tracker_from_board: Estimate {
                    transform: r.transform.transform,
                    covariance: Some(r.transform.covariance),
                },
                source: "probed".into(),
                residuals: Some((r.rms, r.max_residual)),
            }
        }
    };
    clock.lap("board");

    // 3. Flange.
    let flange = match &project.flange {
        FlangeSource::None => FlangeResult {
            source: "none".into(),
            reference: None,
            residuals: None,
            markers_in_flange: Vec::new(),
            frame_covariance: None,
            fits: Vec::new(),
        },
        FlangeSource::MarkersInFlange(f) => {
            let m = read_point_ref(project, f, "the markers in the flange frame")?;
            FlangeResult {
                source: "markers_in_flange".into(),
                reference: None,
                residuals: None,
                markers_in_flange: m.points,
                frame_covariance: None,
                fits: Vec::new(),
            }
        }
        FlangeSource::Probed {
            face,
            cylinder,
            x_ref,
            markers,
        } => {
            let fp = read_point_ref(project, face, "the flange face")?;
            let cp = read_point_ref(project, cylinder, "the flange cylinder")?;
            let xp = read_point_ref(project, x_ref, "the flange x-reference")?;
            let frame = flange_frame(
                &fp.positions(),
                &cp.positions(),
                &xp.positions(),
                &FlangeOptions {
                    fit: fit_options(project.probe_sigma),
                    ..FlangeOptions::default()
                },
            )
            .map_err(|e| in_field(e, project, face, "the flange frame"))?;
            let m = read_point_ref(project, markers, "the flange markers of the reference configuration")?;
            if !m.has_ids() {
                return Err(in_field(
                    InputError::new("the markers have no ids")
                        .help("name every marker (header `id,x,y,z`) so that each configuration's markers match by id")
                        .into(),
                    project,
                    markers,
                    "the flange markers of the reference configuration",
                ));
            }
            let flange_from_tracker = frame.tracker_from_flange.inverse();
            let in_flange: Vec<ProbedPoint> = m
                .points
                .iter()
                .map(|p| ProbedPoint {
                    position: flange_from_tracker.se3().transform_point(&p.position),
                    ..p.clone()
                })
                .collect();
            // The frame's error in the flange frame: ε = Ad_{T_ref⁻¹}·δ.
            let frame_covariance = frame.covariance.map(|c| {
                let ad = flange_from_tracker.se3().adjoint();
                ad * c * ad.transpose()
            });
            FlangeResult {
                source: "probed".into(),
                reference: Some(Estimate {
                    transform: frame.tracker_from_flange,
                    covariance: frame.covariance,
                }),
                residuals: Some((frame.rms, frame.max_residual)),
                markers_in_flange: in_flange,
                frame_covariance,
                fits: {
                    let mut fits = vec![
                        FitResiduals::of("flange face", "plane", &frame.face),
                        FitResiduals::of("flange circle", "circle", &frame.circle),
                    ];
                    if let Ok(c) = &frame.cylinder {
                        fits.push(FitResiduals::of("flange cylinder", "cylinder", c));
                    }
                    fits
                },
            }
        }
    };
    clock.lap("flange");

    // 4. Detection, all images at once.
    let intrinsics_images: Vec<&FileRef> = match &project.camera {
        CameraSource::Images { images, .. } => images.iter().collect(),
        CameraSource::File(_) => Vec::new(),
    };
    let mut paths: Vec<PathBuf> = intrinsics_images.iter().map(|f| f.path.clone()).collect();
    paths.extend(project.configurations.iter().map(|c| c.image.path.clone()));
    let (detections, from_corner_file) = detect_or_read(project, &paths)?;
    let (intr_det, config_det) = detections.split_at(intrinsics_images.len());
    let config_from_file = &from_corner_file[intrinsics_images.len()..];
    clock.lap("detect");

    // 5. Camera.
    let camera = match &project.camera {
        CameraSource::File(f) => {
            let c = read_camera_file(&f.path).map_err(|e| in_field(e.into(), project, f, "the camera file"))?;
            CameraResult {
                camera: c.camera,
                source: "file".into(),
                rms_px: c.rms_px,
                std_dev: None,
                covariance: None,
                views: Vec::new(),
            }
        }
        CameraSource::Images {
            options: cal_options, ..
        } => {
            let mut usable: Vec<BoardDetection> = Vec::new();
            for (f, d) in intrinsics_images.iter().zip(intr_det) {
                match &d.status {
                    DetectStatus::Unreadable(e) if options.skip_bad => skipped.push(Skipped {
                        configuration: "intrinsics".into(),
                        file: f.display(),
                        reason: format!("the image cannot be read: {}", e.message),
                    }),
                    DetectStatus::Unreadable(e) => {
                        return Err(in_field(e.clone().into(), project, f, "an intrinsics image"));
                    }
                    DetectStatus::NotFound(why) => {
                        let reason = format!("the board is not found: {why}");
                        if !options.skip_bad {
                            return Err(in_field(
                                InputError::new(reason)
                                    .help("check the image, or pass --skip-bad to calibrate without it")
                                    .into(),
                                project,
                                f,
                                "an intrinsics image",
                            ));
                        }
                        skipped.push(Skipped {
                            configuration: "intrinsics".into(),
                            file: f.display(),
                            reason,
                        });
                    }
                    DetectStatus::Found => usable.push(d.clone()),
                }
            }
            let cal = calibrate_detections(&usable, &board, cal_options).map_err(|e| match e {
                Error::Input(ie) => Error::Input(ie.item("camera.images")),
                other => other,
            })?;
            let name_of = |p: &PathBuf| -> String {
                intrinsics_images
                    .iter()
                    .find(|f| &f.path == p)
                    .map_or_else(|| p.display().to_string(), |f| f.display())
            };
            let views = cal
                .paths
                .iter()
                .zip(&cal.calibration.views)
                .map(|(p, v)| {
                    let i = intr_det.iter().position(|d| &d.path == p);
                    IntrinsicsView {
                        image: name_of(p),
                        rms_px: v.rms_px,
                        outlier: v.outlier,
                        corners_px: i.map_or_else(Vec::new, |i| intr_det[i].points()),
                        residuals_px: v.residuals.clone(),
                        from_corner_file: i.is_some_and(|i| from_corner_file[i]),
                    }
                })
                .collect::<Vec<_>>();
            for v in views.iter().filter(|v| v.outlier) {
                warnings.push(format!(
                    "intrinsics image {}: RMS {:.3} px, an outlier view",
                    v.image, v.rms_px
                ));
            }
            CameraResult {
                camera: cal.calibration.camera,
                source: "images".into(),
                rms_px: Some(cal.calibration.rms_px),
                std_dev: cal.calibration.std_dev.clone(),
                covariance: cal.calibration.covariance.clone(),
                views,
            }
        }
    };
    clock.lap("intrinsics");

    // 6. Configurations.
    let object = board.object_points()?;
    let robot_model = match &project.robot {
        Some(r) => Some(
            crate::robot::load_model(&r.model, Some(&project.dir))
                .map_err(|e| Error::from(e.file(&project.path).item("robot.model")))?,
        ),
        None => None,
    };
    let marker_options = RegisterOptions {
        sigma: project.marker_sigma,
        ..RegisterOptions::default()
    };
    let mut configurations = Vec::new();
    for ((spec, d), &from_file) in project.configurations.iter().zip(config_det).zip(config_from_file) {
        let what = format!("configuration `{}`", spec.name);
        let attempt = || -> Result<ConfigurationResult> {
            let image = &spec.image;
            match &d.status {
                DetectStatus::Found if d.complete => {}
                DetectStatus::Found => {
                    return Err(in_field(
                        InputError::new("only part of the board is visible in the image").into(),
                        project,
                        image,
                        &what,
                    ));
                }
                DetectStatus::NotFound(why) => {
                    return Err(in_field(
                        InputError::new(format!("the board is not found in the image: {why}"))
                            .help("check the image, or pass --skip-bad to leave the configuration out")
                            .into(),
                        project,
                        image,
                        &what,
                    ));
                }
                DetectStatus::Unreadable(e) => return Err(in_field(e.clone().into(), project, image, &what)),
            }
            if let Some((w, h)) = camera.camera.image_size
                && (d.width, d.height) != (w, h)
            {
                return Err(in_field(
                    InputError::new(format!(
                        "the image is {}×{}, the camera was calibrated at {w}×{h}",
                        d.width, d.height
                    ))
                    .into(),
                    project,
                    image,
                    &what,
                ));
            }
            let pose =
                board_pose(&camera.camera, &object, &d.points()).map_err(|e| in_field(e, project, image, &what))?;
            let (tracker_from_flange, flange_source, marker_residuals, registration_covariance) = match &spec.flange {
                FlangePose::Given(f) => (
                    Estimate {
                        transform: Transform::from_se3(read_transform_ref(project, f, "tracker", "flange", &what)?),
                        covariance: None,
                    },
                    "given".to_string(),
                    None,
                    None,
                ),
                FlangePose::Markers(f) => {
                    let m = read_point_ref(project, f, &what)?;
                    let r: Registration<Tracker, Flange> =
                        register(&flange.markers_in_flange, &m.points, &marker_options)
                            .map_err(|e| in_field(e, project, f, &format!("{what}: the flange markers")))?;
                    check_scale(&r, project, f, &what)?;
                    // The flange frame's own error is shared: ε in the flange frame → Ad_T·ε.
                    let covariance = flange.frame_covariance.map(|c| {
                        let ad = r.transform.transform.se3().adjoint();
                        r.transform.covariance + ad * c * ad.transpose()
                    });
                    (
                        Estimate {
                            transform: r.transform.transform,
                            covariance,
                        },
                        "markers".to_string(),
                        Some((r.rms, r.max_residual)),
                        Some(r.transform.covariance),
                    )
                }
            };
            let camera_from_board: Transform<Camera, Board> = Transform::from_se3(pose.camera_from_board);
            let fc = crate::chain::flange_from_camera(
                &tracker_from_flange.transform,
                &board_in_world.tracker_from_board.transform,
                &camera_from_board,
            );
            let (base_from_flange, robot_source) = match (&spec.robot, &robot_model) {
                (Some(RobotPose::Joints(q, source)), Some(model)) => (
                    Some(
                        *model
                            .forward(q)
                            .map_err(|e| {
                                Error::from(
                                    e.file(&project.path)
                                        .item(format!("configurations.{}.joints", spec.name)),
                                )
                            })?
                            .se3(),
                    ),
                    Some(source.clone()),
                ),
                (Some(RobotPose::BaseFromFlange(f)), _) => (
                    Some(read_transform_ref(project, f, "base", "flange", &what)?),
                    Some(f.display()),
                ),
                _ => (None, None),
            };
            Ok(ConfigurationResult {
                name: spec.name.clone(),
                image: image.display(),
                detection: DetectionSummary {
                    corners: d.corners.len(),
                    ambiguous: d.ambiguous,
                    sharpness_px: d.sharpness_px,
                    origin_px: d.corners.first().map_or(Point2::origin(), |c| c.position),
                    corners_px: d.points(),
                    image_size: (d.width, d.height),
                    from_corner_file: from_file,
                },
                intrinsics_sensitivity: camera.std_dev.as_ref().and_then(|sd| {
                    let steps: Vec<f64> = sd.iter().map(|(_, s)| 0.1 * s).collect();
                    pose_sensitivity(&camera.camera, &object, &d.points(), &pose.camera_from_board, &steps)
                }),
                board_pose: pose,
                tracker_from_flange,
                flange_source,
                marker_residuals,
                registration_covariance,
                // Set with every error source by `static_uncertainty`.
                flange_from_camera: Estimate {
                    transform: fc,
                    covariance: None,
                },
                base_from_flange,
                robot_source,
            })
        };
        match attempt() {
            Ok(c) => configurations.push(c),
            Err(e) if options.skip_bad => skipped.push(Skipped {
                configuration: spec.name.clone(),
                file: spec.image.display(),
                reason: e.to_string(),
            }),
            Err(e) => return Err(e),
        }
    }
    if configurations.is_empty() {
        return Err(Error::degenerate(
            "flange_from_camera",
            format!(
                "every configuration was left out ({})",
                skipped
                    .iter()
                    .map(|s| format!("{}: {}", s.configuration, s.reason))
                    .collect::<Vec<_>>()
                    .join("; ")
            ),
        ));
    }
    clock.lap("configurations");

    // 7. Labelling of a symmetric board.
    let labelling = check_labelling(&board, square, &configurations, &board_in_world, &mut warnings)?;

    // 8. Mean.
    let estimates: Vec<Se3> = configurations
        .iter()
        .map(|c| *c.flange_from_camera.transform.se3())
        .collect();
    let (covariance, budget) =
        static_uncertainty(project, &camera, &world, &board_in_world, &flange, &mut configurations);
    let mut static_result = StaticResult {
        method: project.mean,
        mean: mean(&estimates, project.mean)?,
        rodrigues: mean(&estimates, MeanMethod::Rodrigues)?,
        geodesic: mean(&estimates, MeanMethod::Geodesic)?,
        covariance,
        budget,
    };
    // Largest first, by the translation σ each source causes at the result (then rotation).
    let at = static_result.mean.mean;
    let key = |c: &Matrix6<f64>| {
        let (r, t) = crate::uncertainty::frame_sigmas(c, &at);
        (t.norm_squared(), r.norm_squared())
    };
    static_result
        .budget
        .contributions
        .sort_by(|x, y| key(&y.1).partial_cmp(&key(&x.1)).unwrap_or(std::cmp::Ordering::Equal));
    warnings.extend(static_result.mean.warnings.iter().cloned());
    clock.lap("mean");

    // 9. AX=XB.
    let verification = verify(
        project,
        robot_model.as_ref(),
        &camera,
        &configurations,
        &static_result.mean.mean,
    );
    if let Verification::Solved { solution, .. } = &verification
        && solution.noise.and_then(|n| n.stated).is_some()
        && camera.covariance.is_none()
    {
        warnings.push(format!(
            "AX=XB: the intrinsics ({}) have no covariance, so the AX=XB σ leaves out their error, which every \
             station shares; calibrate from images in the project to include it",
            camera.source
        ));
    }
    if let Verification::Solved { solution, .. } = &verification
        && let Some(check) = solution.noise.and_then(|n| n.stated)
        && !check.explained
    {
        warnings.push(format!(
            "AX=XB: the stations disagree more than the robot's stated accuracy and the board poses' errors explain \
             (χ² = {:.1} for {} degrees of freedom, 99 % limit {:.1}); its σ includes the excess, estimated from the \
             residuals. Check [robot] dh_length_sigma_mm, dh_angle_sigma_deg and joint_sigma_deg, and that each \
             robot pose belongs to its image",
            check.chi2,
            check.dof,
            crate::motion::nonlinear::chi2_quantile_99(check.dof)
        ));
    }
    clock.lap("axxb");

    Ok(RunResult {
        project: project.path.clone(),
        name: project.name.clone(),
        board: board.to_string(),
        camera,
        world,
        board_in_world,
        flange,
        configurations,
        skipped,
        labelling,
        static_result,
        verification,
        warnings,
        timings: clock.timings,
    })
}

fn dm(m: &Matrix6<f64>) -> DMatrix<f64> {
    DMatrix::from_column_slice(6, 6, m.as_slice())
}

/// First-order uncertainty of eq. 4 per configuration and of the mean over configurations,
/// from every error source at once (see [`crate::uncertainty::budget`]).
///
/// With `A = tracker_from_flange`, `B = tracker_from_board`, `C = camera_from_board` and
/// `T = A⁻¹·B·C⁻¹`, left errors `a, b, c` give `ε_T = −Ad_{A⁻¹}·a + Ad_{A⁻¹}·b − Ad_T·c`. The
/// sources: `b` = the world frame's fit error, plus `Ad_B·ρ` for the board's placement σ on the
/// block (or the probed board's registration error); `a` = the configuration's marker
/// registration `r_i` plus `Ad_A·(e_f + e_m)`, the flange frame's probing error `e_f` and the
/// error `e_m` of the reference markers that put the markers into the flange frame (both in the
/// flange frame, shared; `e_m`'s covariance is the configurations' mean registration covariance
/// in the flange frame: the same cluster measured with the same σ); `c` = the board pose's own
/// error `p_i` plus `S_i·δk`, the intrinsics' error through the pose's sensitivity. Shared
/// sources (`b`, `e_f`, `e_m`, `δk`) do not average out in the mean `(1/N)·Σ ε_i`. Sets each
/// configuration's covariance; returns the mean's and its budget.
fn static_uncertainty(
    project: &Project,
    camera: &CameraResult,
    world: &WorldResult,
    board_in_world: &BoardResult,
    flange: &FlangeResult,
    configurations: &mut [ConfigurationResult],
) -> (Option<Matrix6<f64>>, StaticBudget) {
    let mut sources = Sources::new();
    let mut omitted = Vec::new();
    let tb = *board_in_world.tracker_from_board.transform.se3();
    // b: tracker_from_board.
    let b = match (
        &board_in_world.world_from_board,
        board_in_world.tracker_from_board.covariance,
    ) {
        (Some(_), _) => {
            let mut b = Linear::zero();
            match world.tracker_from_world.covariance {
                Some(c) => b = b.plus(&Linear::identity(sources.add("world frame (block faces)", dm(&c)))),
                None => omitted.push("tracker_from_world (given without an uncertainty)".to_string()),
            }
            match project.board_placement_sigma {
                Some((r, t)) => {
                    let sd = [r[0], r[1], r[2], t[0], t[1], t[2]];
                    let cov = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(6, sd.iter().map(|x| x * x)));
                    let k = sources.add("board placement on the block", cov);
                    b = b.plus(&Linear::of(k, dm(&tb.adjoint())));
                }
                None => omitted.push("world_from_board (given without a placement σ)".to_string()),
            }
            b
        }
        (None, Some(c)) => Linear::identity(sources.add("board (probed corners)", dm(&c))),
        (None, None) => {
            omitted.push("tracker_from_board (no uncertainty)".to_string());
            Linear::zero()
        }
    };
    // Shared flange errors, in the flange frame.
    let flange_frame = flange
        .frame_covariance
        .map(|c| sources.add("flange frame (probed face, cylinder, pin)", dm(&c)));
    if flange.source == "probed" && flange_frame.is_none() {
        omitted.push("the flange frame (no covariance from its fits)".to_string());
    }
    let in_flange: Vec<Matrix6<f64>> = configurations
        .iter()
        .filter_map(|c| {
            let r = c.registration_covariance?;
            let ad = c.tracker_from_flange.transform.se3().inverse().adjoint();
            Some(ad * r * ad.transpose())
        })
        .collect();
    let reference_markers = (flange.source == "probed" && !in_flange.is_empty()).then(|| {
        let pooled: Matrix6<f64> = in_flange.iter().sum::<Matrix6<f64>>() / in_flange.len() as f64;
        sources.add("flange markers of the reference configuration", dm(&pooled))
    });
    let intrinsics = camera
        .covariance
        .as_ref()
        .map(|c| sources.add("camera intrinsics", c.clone()));
    if intrinsics.is_none() {
        omitted.push(format!("the camera intrinsics ({}, no covariance)", camera.source));
    }

    let mut errors = Vec::with_capacity(configurations.len());
    for c in configurations.iter_mut() {
        let a = *c.tracker_from_flange.transform.se3();
        let t = *c.flange_from_camera.transform.se3();
        let ad_a_inv = a.inverse().adjoint();
        let mut e = b.map(&ad_a_inv);
        match c.registration_covariance {
            Some(r) => {
                let k = sources.add(format!("{}: flange markers", c.name), dm(&r));
                e = e.plus(&Linear::of(k, dm(&(-ad_a_inv))));
                for k in [flange_frame, reference_markers].into_iter().flatten() {
                    e = e.plus(&Linear::of(k, -DMatrix::identity(6, 6)));
                }
            }
            None => omitted.push(format!(
                "{}: tracker_from_flange (given without an uncertainty)",
                c.name
            )),
        }
        let ad_t = t.adjoint();
        match c.board_pose.covariance {
            Some(p) => {
                let k = sources.add(format!("{}: board pose (corners)", c.name), dm(&p));
                e = e.plus(&Linear::of(k, dm(&(-ad_t))));
            }
            None => omitted.push(format!("{}: the board pose (no covariance)", c.name)),
        }
        if let (Some(k), Some(sens)) = (intrinsics, &c.intrinsics_sensitivity) {
            e = e.plus(&Linear::of(k, -dm(&ad_t) * sens));
        }
        c.flange_from_camera.covariance = Some(e.covariance(&sources));
        errors.push(e);
    }
    let m = Linear::mean(&errors);
    let contributions: Vec<(String, Matrix6<f64>)> = m
        .contributions(&sources)
        .into_iter()
        .map(|(k, c)| (sources.name(k).to_string(), c))
        .collect();
    (Some(m.covariance(&sources)), StaticBudget { contributions, omitted })
}

/// The board poses' errors `c_i = S_i·δk + p_i` (camera frame): `p_i` from each pose's
/// covariance, `δk` the intrinsics' error (its covariance from the calibration) through the
/// pose's sensitivity `S_i`. `None` when a board pose has no covariance; without the
/// intrinsics' covariance the shared part is left out.
fn camera_pose_errors(camera: &CameraResult, configurations: &[&ConfigurationResult]) -> Option<PoseErrors> {
    let shared = camera.covariance.as_ref().filter(|k| {
        configurations.iter().all(|c| {
            c.intrinsics_sensitivity
                .as_ref()
                .is_some_and(|s| s.ncols() == k.nrows())
        })
    });
    let stations = configurations
        .iter()
        .map(|c| {
            let own = c.board_pose.covariance?;
            let k = match shared {
                Some(_) => c.intrinsics_sensitivity.clone()?,
                None => DMatrix::zeros(6, 0),
            };
            Some((k, own))
        })
        .collect::<Option<Vec<_>>>()?;
    Some(PoseErrors {
        parameter_covariance: shared.cloned().unwrap_or_else(|| DMatrix::zeros(0, 0)),
        stations,
    })
}

/// Rotation (deg) between two estimates.
fn angle_deg(a: &Se3, b: &Se3) -> f64 {
    so3::angle_between(&a.rotation, &b.rotation).to_degrees()
}

/// Beyond this rotation between two configurations' estimates, they cannot both be right.
const LABELLING_DISAGREEMENT_DEG: f64 = 20.0;

fn check_labelling(
    board: &crate::board::BoardSpec,
    square: f64,
    configurations: &[ConfigurationResult],
    board_in_world: &BoardResult,
    warnings: &mut Vec<String>,
) -> Result<Labelling> {
    if board.symmetry() == BoardSymmetry::None {
        return Ok(Labelling::Unambiguous);
    }
    if board.symmetry() == BoardSymmetry::QuarterTurn {
        warnings.push(format!(
            "the board {board} looks the same after a quarter turn: corner (0, 0) is the image's top-left corner in every view; only the half turn is checked"
        ));
    }
    if configurations.len() < 2 {
        warnings.push(format!(
            "the board {board} looks the same after a half turn, and with one configuration nothing checks that corner (0, 0) \
             (found at pixel ({:.0}, {:.0}) of {}) is the corner world_from_board refers to",
            configurations[0].detection.origin_px.x, configurations[0].detection.origin_px.y, configurations[0].image
        ));
        return Ok(Labelling::Unchecked);
    }
    let turn: Transform<Board, Board> = Transform::from_se3(half_turn(board.cols, board.rows, square));
    let tb = board_in_world.tracker_from_board.transform;
    let estimate = |c: &ConfigurationResult, turned: bool| -> Se3 {
        let cb: Transform<Camera, Board> = Transform::from_se3(c.board_pose.camera_from_board);
        let cb = if turned { cb * turn } else { cb };
        *crate::chain::flange_from_camera(&c.tracker_from_flange.transform, &tb, &cb).se3()
    };
    let plain: Vec<Se3> = configurations.iter().map(|c| estimate(c, false)).collect();
    let mut spread = 0.0_f64;
    let mut worst = (0, 0);
    for i in 0..plain.len() {
        for j in i + 1..plain.len() {
            let a = angle_deg(&plain[i], &plain[j]);
            if a > spread {
                spread = a;
                worst = (i, j);
            }
        }
    }
    // The nearest a turned labelling of any one configuration comes to the others.
    let mut turned_deg = f64::INFINITY;
    for (i, c) in configurations.iter().enumerate() {
        let t = estimate(c, true);
        for (j, p) in plain.iter().enumerate() {
            if i != j {
                turned_deg = turned_deg.min(angle_deg(&t, p));
            }
        }
    }
    if spread > LABELLING_DISAGREEMENT_DEG {
        let (i, j) = worst;
        let flips: Vec<String> = configurations
            .iter()
            .enumerate()
            .filter(|(k, c)| {
                let t = estimate(c, true);
                let others: Vec<&Se3> = plain
                    .iter()
                    .enumerate()
                    .filter(|(m, _)| m != k)
                    .map(|(_, p)| p)
                    .collect();
                let agree_turned = others
                    .iter()
                    .filter(|p| angle_deg(&t, p) < LABELLING_DISAGREEMENT_DEG)
                    .count();
                let agree_plain = others
                    .iter()
                    .filter(|p| angle_deg(&plain[*k], p) < LABELLING_DISAGREEMENT_DEG)
                    .count();
                agree_turned > agree_plain
            })
            .map(|(_, c)| {
                format!(
                    "`{}` (corner (0, 0) found at pixel ({:.0}, {:.0}))",
                    c.name, c.detection.origin_px.x, c.detection.origin_px.y
                )
            })
            .collect();
        return Err(Error::degenerate(
            "flange_from_camera",
            format!(
                "the configurations disagree by {spread:.1}° (`{}` against `{}`): the board {board} looks the same after a half \
                 turn, and the images label different physical corners as (0, 0){}. Corner (0, 0) is the one nearest the \
                 image's top-left: take the images with the camera rolled so that the same board corner is top-left in every \
                 configuration",
                configurations[i].name,
                configurations[j].name,
                if flips.is_empty() {
                    String::new()
                } else {
                    format!("; with its labels turned, {} agrees with the others", flips.join(", "))
                }
            ),
        ));
    }
    Ok(Labelling::Consistent {
        spread_deg: spread,
        turned_deg,
    })
}

fn verify(
    project: &Project,
    robot_model: Option<&KinematicModel>,
    camera: &CameraResult,
    configurations: &[ConfigurationResult],
    static_mean: &Se3,
) -> Verification {
    let with_robot: Vec<&ConfigurationResult> =
        configurations.iter().filter(|c| c.base_from_flange.is_some()).collect();
    if with_robot.is_empty() {
        return Verification::Absent("no robot poses are given".into());
    }
    if with_robot.len() < 3 {
        return Verification::Refused(format!(
            "{} configuration(s) with robot poses: AX=XB needs at least 3 (2 motions about different axes)",
            with_robot.len()
        ));
    }
    let pairs: Vec<PosePair> = with_robot
        .iter()
        .filter_map(|c| {
            Some(PosePair {
                id: c.name.clone(),
                base_from_flange: c.base_from_flange?,
                camera_from_target: c.board_pose.camera_from_board,
                // Not a noise component of the block-diagonal start (as for a pose-pairs file,
                // its variances come from the residuals, which include the robot's error); the
                // board pose's covariance enters the stated model as a camera error below.
                camera_covariance: None,
            })
        })
        .collect();
    let mut set = match PoseSet::new(Setup::EyeInHand, LengthUnit::Millimetre, pairs) {
        Ok(s) => s,
        Err(e) => return Verification::Refused(e.to_string()),
    };
    // Robot poses from joint angles through a model: the model's stated accuracy gives the
    // flange pose errors, correlated across configurations, for the covariance.
    if let (Some(model), Some(spec)) = (robot_model, &project.robot) {
        let joints: Option<Vec<Vec<f64>>> = with_robot
            .iter()
            .map(|c| {
                let s = project.configurations.iter().find(|s| s.name == c.name)?;
                match &s.robot {
                    Some(RobotPose::Joints(q, _)) => Some(q.clone()),
                    _ => None,
                }
            })
            .collect();
        if let Some(errors) = joints.and_then(|q| model.pose_errors(&q, &spec.accuracy).ok()) {
            set = match set.with_robot_errors(errors) {
                Ok(s) => s,
                Err(e) => return Verification::Refused(e.to_string()),
            };
        }
    }
    // The camera side: each board pose's covariance from its corners, and the intrinsics' error
    // through each pose's sensitivity (shared by every station), as in the static chain.
    if let Some(errors) = camera_pose_errors(camera, &with_robot) {
        set = match set.with_camera_errors(errors) {
            Ok(s) => s,
            Err(e) => return Verification::Refused(e.to_string()),
        };
    }
    // The paper verifies with its three configurations: 3 stations give 2 independent motions,
    // which the checks accept when their axes are spread enough to determine X (the
    // observability check); otherwise the refusal says which part of X is not determined.
    // The library's AX=XB workflow; a failed consistency test is reported by the stated-errors
    // warning below rather than refused (the static run's own test is the hardening issue's).
    let options = CalibrateOptions {
        accept_inconsistent: true,
        ..CalibrateOptions::default()
    };
    match calibrate_axxb(&set, Selection::One(AxxbMethod::Nonlinear), &options, None) {
        Err(e) => Verification::Refused(e.to_string()),
        Ok(calibration) => {
            let (solution, report) = (calibration.solution, calibration.report);
            let comparison = compare(&solution.x, static_mean);
            // AX=XB does not depend on which corner is (0, 0); the static chain does.
            let labelling_warning = (comparison.rotation_deg > LABELLING_DISAGREEMENT_DEG).then(|| {
                format!(
                    "the static and AX=XB results differ by {:.1}° in rotation: far more than measurement errors explain. \
                     Check that corner (0, 0) in the images (the corner nearest the image's top-left) is the corner \
                     world_from_board refers to, and that the robot's flange frame is the probed one",
                    comparison.rotation_deg
                )
            });
            Verification::Solved {
                solution,
                report,
                comparison,
                labelling_warning,
            }
        }
    }
}
