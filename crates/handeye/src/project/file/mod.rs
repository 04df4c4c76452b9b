//! The calibration project file (TOML): parsing, with every error naming the project file and
//! the field (`configurations.c2.image`), and paths resolved relative to the project file.
//!
//! The format, field by field, for users: `docs/formats.md#project-files`. Reading is two
//! steps: serde deserializes the file as written (`raw`, unknown keys refused), then `validate`
//! checks it and resolves it into a [`Project`]; `locate` turns byte spans into lines and field
//! paths for the errors.

mod locate;
mod raw;
mod validate;

use std::path::{Path, PathBuf};

use crate::board::BoardSpec;
use crate::camera::CalibrationOptions;
use crate::error::InputError;
use crate::geometry::MeanMethod;
use crate::io::LengthUnit;
use crate::robot::KinematicAccuracy;

/// A file named in the project, resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct FileRef {
    /// As written in the project file (relative paths stay relative; used in reports).
    pub written: String,
    /// The file on disk (relative paths joined to the project's folder).
    pub path: PathBuf,
    /// The part after `#`: a label of a point file, or the name of a transform in a file.
    pub selector: Option<String>,
    /// The project field that names it (`world.primary`).
    pub field: String,
}

impl FileRef {
    /// The file as written, without the selector: what reports print.
    pub fn display(&self) -> String {
        self.written.clone()
    }
}

/// Where the camera's intrinsics come from.
#[derive(Debug, Clone, PartialEq)]
pub enum CameraSource {
    /// Calibrate from these images of the board.
    Images {
        /// The images, in the project's order.
        images: Vec<FileRef>,
        /// Model and fixed parameters.
        options: CalibrationOptions,
        /// `cross_validate`: the number of split-half halvings of the intrinsics' σ
        /// ([`crate::camera::crossval`]), or `None` for no cross-validation.
        cross_validate: Option<usize>,
    },
    /// A camera file (OpenCV, ROS, JSON, ViSP).
    File(FileRef),
}

/// Where `tracker_from_world` comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum WorldSource {
    /// Three probed faces of the block (point files).
    Probed {
        /// The primary face (its normal is z).
        primary: FileRef,
        /// The secondary face (its normal gives x).
        secondary: FileRef,
        /// The tertiary face (fixes the origin).
        tertiary: FileRef,
    },
    /// A transform file holding `tracker_from_world`.
    Given(FileRef),
}

/// Where the board's pose comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum BoardSource {
    /// `world_from_board`, given (a transform file): `tracker_from_board = tracker_from_world · world_from_board`.
    Given(FileRef),
    /// Probed board points with ids `i_j`, registered to the board's grid: `tracker_from_board`
    /// directly.
    Probed(FileRef),
}

/// How the flange frame is known.
#[allow(clippy::large_enum_variant)] // one per project: its size does not matter
#[derive(Debug, Clone, PartialEq)]
pub enum FlangeSource {
    /// Probed face, cylinder and x-reference in a reference configuration, with the tracker's
    /// measurement of the flange markers at the same time: this gives the markers in the
    /// flange frame.
    Probed {
        /// End-face points.
        face: FileRef,
        /// Cylinder points (behind the face).
        cylinder: FileRef,
        /// The x-reference: one point, or points around the locating pin hole.
        x_ref: FileRef,
        /// The flange markers measured meanwhile (tracker frame, with ids).
        markers: FileRef,
    },
    /// The markers' positions in the flange frame, known (a point file with ids).
    MarkersInFlange(FileRef),
    /// No flange data: every configuration gives its `tracker_from_flange` file.
    None,
}

/// How a configuration's flange pose is measured.
#[derive(Debug, Clone, PartialEq)]
pub enum FlangePose {
    /// The tracker's measurement of the flange markers (registered to the markers in the flange
    /// frame).
    Markers(FileRef),
    /// A transform file holding `tracker_from_flange`.
    Given(FileRef),
}

/// The robot's pose in a configuration, for the AX=XB verification.
#[derive(Debug, Clone, PartialEq)]
pub enum RobotPose {
    /// Joint values (radians) and where they came from (`robot.joints` table or the
    /// configuration's `joints`).
    Joints(Vec<f64>, String),
    /// A transform file holding `base_from_flange`.
    BaseFromFlange(FileRef),
}

/// One configuration of the robot.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigurationSpec {
    /// Its name (the key of `[configurations.NAME]`).
    pub name: String,
    /// The camera's image of the board.
    pub image: FileRef,
    /// The flange's pose.
    pub flange: FlangePose,
    /// The robot's pose, if given.
    pub robot: Option<RobotPose>,
}

/// The robot model for the verification.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotSpec {
    /// A built-in model name or a model file (relative to the project).
    pub model: String,
    /// How far the real robot is from the model (`dh_length_sigma_mm`, `dh_angle_sigma_deg`,
    /// `joint_sigma_deg`; each defaults to [`KinematicAccuracy::default`]): the AX=XB
    /// result's covariance includes the flange pose errors it causes, correlated across
    /// configurations.
    pub accuracy: KinematicAccuracy,
    /// The files of `[robot]`: the model file (when `model` is not a built-in name) and the joint
    /// table (`robot.joints`), so that outputs never replace them and `--confine` sees them.
    pub files: Vec<FileRef>,
}

/// The `robot.joints` table: joint values (rad) by configuration name, and the file.
type JointTable = (Vec<(String, Vec<f64>)>, FileRef);

/// A parsed project.
#[derive(Debug, Clone, PartialEq)]
pub struct Project {
    /// The project file.
    pub path: PathBuf,
    /// Its folder (paths are relative to it).
    pub dir: PathBuf,
    /// Its `name`, if any.
    pub name: Option<String>,
    /// Default unit of point files that do not state one.
    pub units: LengthUnit,
    /// The board.
    pub board: BoardSpec,
    /// The camera.
    pub camera: CameraSource,
    /// The world frame.
    pub world: WorldSource,
    /// The board's pose.
    pub board_in_world: BoardSource,
    /// The flange.
    pub flange: FlangeSource,
    /// σ of the given `world_from_board` about and along the board's own axes (right
    /// perturbation `world_from_board·exp(ρ)`): rotation (rad) and translation (mm); `None`:
    /// taken as exact.
    pub board_placement_sigma: Option<([f64; 3], [f64; 3])>,
    /// σ of a probed point per coordinate (mm); `None` estimates it from the fits.
    pub probe_sigma: Option<f64>,
    /// σ of a marker per coordinate (mm); `None` estimates it.
    pub marker_sigma: Option<f64>,
    /// The probe's tip (ball) radius (mm): the tracker reports the ball's centre, so every probed
    /// surface of the block and the flange is moved by it against its outward normal. 0: the
    /// points are surface points. Negative: a bore probed from inside (see
    /// [`FitOptions::tip_radius`](crate::measure::FitOptions::tip_radius)).
    pub probe_tip_radius: f64,
    /// The mean over configurations.
    pub mean: MeanMethod,
    /// The robot, for the verification.
    pub robot: Option<RobotSpec>,
    /// The configurations, in file order.
    pub configurations: Vec<ConfigurationSpec>,
    /// A corner file (`handeye detect --json`) with detections of some or all images: those
    /// are not detected again.
    pub detections: Option<FileRef>,
}

impl Project {
    /// Every file the project names, its own file included (an output must not be written over
    /// one of them).
    pub fn input_files(&self) -> Vec<PathBuf> {
        self.file_refs()
            .into_iter()
            .map(|f| f.path.clone())
            .chain([self.path.clone()])
            .collect()
    }

    /// Every file reference of the project.
    pub fn file_refs(&self) -> Vec<&FileRef> {
        let mut refs: Vec<&FileRef> = Vec::new();
        match &self.camera {
            CameraSource::Images { images, .. } => refs.extend(images),
            CameraSource::File(f) => refs.push(f),
        }
        match &self.world {
            WorldSource::Probed {
                primary,
                secondary,
                tertiary,
            } => refs.extend([primary, secondary, tertiary]),
            WorldSource::Given(f) => refs.push(f),
        }
        match &self.board_in_world {
            BoardSource::Given(f) | BoardSource::Probed(f) => refs.push(f),
        }
        match &self.flange {
            FlangeSource::Probed {
                face,
                cylinder,
                x_ref,
                markers,
            } => refs.extend([face, cylinder, x_ref, markers]),
            FlangeSource::MarkersInFlange(f) => refs.push(f),
            FlangeSource::None => {}
        }
        for c in &self.configurations {
            refs.push(&c.image);
            match &c.flange {
                FlangePose::Markers(f) | FlangePose::Given(f) => refs.push(f),
            }
            if let Some(RobotPose::BaseFromFlange(f)) = &c.robot {
                refs.push(f);
            }
        }
        refs.extend(&self.detections);
        if let Some(robot) = &self.robot {
            refs.extend(&robot.files);
        }
        refs
    }
}

/// Read and parse a project file.
pub fn read_project(path: &Path) -> Result<Project, InputError> {
    let text = crate::io::document::read_text(path)?;
    parse_project(&text, path)
}

/// Parse the text of a project file; `path` locates relative paths and names the file in errors.
/// The file is deserialized as written (unknown keys, wrong types and duplicate keys refused,
/// naming the field and the line), then validated into a [`Project`].
pub fn parse_project(text: &str, path: &Path) -> Result<Project, InputError> {
    let raw: raw::RawProject = toml::from_str(text).map_err(|e| locate::toml_error(&e, text, path))?;
    let cx = locate::Ctx {
        path,
        dir: path.parent().map(Path::to_path_buf).unwrap_or_default(),
        text,
    };
    validate::project(&raw, &cx)
}

#[cfg(test)]
mod tests;
