//! The calibration project file (TOML): parsing, with every error naming the project file and
//! the field (`configurations.c2.image`), and paths resolved relative to the project file.
//!
//! The format, field by field, for users: `docs/formats.md#project-files`.

use std::path::{Path, PathBuf};

use serde_json::{Map, Value};

use crate::board::BoardSpec;
use crate::camera::{CalibrationOptions, DistortionModel, parse_fixed};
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

struct Ctx<'a> {
    path: &'a Path,
    dir: &'a Path,
}

impl Ctx<'_> {
    fn err(&self, field: &str, message: impl Into<String>) -> InputError {
        InputError::new(message).file(self.path).item(field)
    }

    fn table<'v>(&self, v: &'v Value, field: &str) -> Result<&'v Map<String, Value>, InputError> {
        v.as_object().ok_or_else(|| {
            self.err(
                field,
                format!("expected a table, found {}", crate::io::document::kind(v)),
            )
        })
    }

    fn keys(&self, t: &Map<String, Value>, field: &str, allowed: &[&str]) -> Result<(), InputError> {
        if let Some(k) = t.keys().find(|k| !allowed.contains(&k.as_str())) {
            let at = if field.is_empty() {
                k.clone()
            } else {
                format!("{field}.{k}")
            };
            return Err(self
                .err(&at, format!("unknown field `{k}`"))
                .help(format!("the fields here are: {}", allowed.join(", "))));
        }
        Ok(())
    }

    fn string<'v>(&self, t: &'v Map<String, Value>, key: &str, field: &str) -> Result<Option<&'v str>, InputError> {
        match t.get(key) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s)),
            Some(other) => Err(self.err(
                &format!("{field}.{key}"),
                format!("expected a string, found {}", crate::io::document::kind(other)),
            )),
        }
    }

    fn number(&self, t: &Map<String, Value>, key: &str, field: &str) -> Result<Option<f64>, InputError> {
        match t.get(key) {
            None => Ok(None),
            Some(v) => match v.as_f64() {
                Some(x) if x.is_finite() => Ok(Some(x)),
                _ => Err(self.err(&format!("{field}.{key}"), format!("expected a number, found {v}"))),
            },
        }
    }

    fn file(&self, t: &Map<String, Value>, key: &str, field: &str) -> Result<Option<FileRef>, InputError> {
        let at = format!("{field}.{key}");
        let Some(s) = self.string(t, key, field)? else {
            return Ok(None);
        };
        self.file_ref(s, &at).map(Some)
    }

    fn file_ref(&self, s: &str, at: &str) -> Result<FileRef, InputError> {
        if s.trim().is_empty() {
            return Err(self.err(at, "the path is empty"));
        }
        let (file, selector) = match s.rsplit_once('#') {
            Some((f, sel)) if !f.is_empty() && !sel.is_empty() && !sel.contains('/') && !self.dir.join(s).exists() => {
                (f, Some(sel.to_string()))
            }
            _ => (s, None),
        };
        let p = Path::new(file);
        let path = if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.dir.join(p)
        };
        Ok(FileRef {
            written: file.to_string(),
            path,
            selector,
            field: at.to_string(),
        })
    }

    fn required_file(&self, t: &Map<String, Value>, key: &str, field: &str) -> Result<FileRef, InputError> {
        self.file(t, key, field)?
            .ok_or_else(|| self.err(&format!("{field}.{key}"), format!("missing `{key}`")))
    }
}

/// Read and parse a project file.
pub fn read_project(path: &Path) -> Result<Project, InputError> {
    let text = crate::io::document::read_text(path)?;
    parse_project(&text, path)
}

/// Parse the text of a project file; `path` locates relative paths and names the file in errors.
pub fn parse_project(text: &str, path: &Path) -> Result<Project, InputError> {
    let table: toml::Table = toml::from_str(text).map_err(|e| {
        InputError::new(format!("not a valid TOML file: {}", e.message()))
            .file(path)
            .item(match e.span() {
                Some(span) => format!("line {}", text[..span.start.min(text.len())].lines().count().max(1)),
                None => "the file".to_string(),
            })
            .help("see docs/formats.md, \"Project files\", for the format")
    })?;
    let root = serde_json::to_value(table)
        .map_err(|e| InputError::new(format!("cannot read the TOML values: {e}")).file(path))?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let cx = Ctx { path, dir: &dir };
    let root = cx.table(&root, "the file")?;
    cx.keys(
        root,
        "",
        &[
            "version",
            "name",
            "units",
            "board",
            "camera",
            "world",
            "board_in_world",
            "flange",
            "probe",
            "static",
            "robot",
            "detections",
            "configurations",
        ],
    )?;
    if let Some(v) = cx.number(root, "version", "")?
        && v != 1.0
    {
        return Err(cx
            .err("version", format!("project format version {v} is not known"))
            .help("this handeye reads version 1"));
    }
    let name = cx.string(root, "name", "")?.map(str::to_string);
    let units = match cx.string(root, "units", "")? {
        Some(u) => u.parse::<LengthUnit>().map_err(|e| e.file(path).item("units"))?,
        None => LengthUnit::Millimetre,
    };
    let section = |key: &str| -> Result<&Map<String, Value>, InputError> {
        let v = root
            .get(key)
            .ok_or_else(|| cx.err(key, format!("missing the [{key}] table")))?;
        cx.table(v, key)
    };

    // [board]
    let b = section("board")?;
    cx.keys(b, "board", &["spec"])?;
    let spec = cx.string(b, "spec", "board")?.ok_or_else(|| {
        cx.err("board.spec", "missing `spec`")
            .help("e.g. spec = \"chessboard:8x6:30mm\"")
    })?;
    let board: BoardSpec = spec.parse().map_err(|mut e: InputError| {
        e.item = None; // the parser names the command-line flag
        e.file(path).item("board.spec")
    })?;
    board.square().map_err(|mut e| {
        e.item = None;
        e.file(path).item("board.spec")
    })?;

    // [camera]
    let c = section("camera")?;
    cx.keys(c, "camera", &["images", "file", "distortion", "fix"])?;
    let camera = match (c.get("images"), cx.file(c, "file", "camera")?) {
        (Some(_), Some(_)) => {
            return Err(cx
                .err("camera", "both `images` and `file` are given")
                .help("give one of them"));
        }
        (None, Some(f)) => CameraSource::File(f),
        (Some(list), None) => {
            let items = list
                .as_array()
                .ok_or_else(|| cx.err("camera.images", "expected a list of image files"))?;
            let mut images = Vec::new();
            for (i, item) in items.iter().enumerate() {
                let at = format!("camera.images[{i}]");
                let s = item.as_str().ok_or_else(|| cx.err(&at, "expected a file name"))?;
                let f = cx.file_ref(s, &at)?;
                if images.iter().any(|g: &FileRef| g.path == f.path) {
                    return Err(cx
                        .err(&at, format!("`{s}` is listed twice"))
                        .help("give each image once"));
                }
                images.push(f);
            }
            let model = match cx.string(c, "distortion", "camera")? {
                None | Some("standard") => DistortionModel::Standard,
                Some("rational") => DistortionModel::Rational,
                Some("none") => DistortionModel::None,
                Some(other) => {
                    return Err(cx
                        .err("camera.distortion", format!("unknown distortion model `{other}`"))
                        .help("write standard, rational or none"));
                }
            };
            let mut fixed = match c.get("fix") {
                None => Vec::new(),
                Some(Value::Array(a)) => {
                    let names: Option<Vec<&str>> = a.iter().map(Value::as_str).collect();
                    let names = names.ok_or_else(|| cx.err("camera.fix", "expected a list of parameter names"))?;
                    parse_fixed(&names.join(",")).map_err(|e| e.file(path).item("camera.fix"))?
                }
                Some(_) => return Err(cx.err("camera.fix", "expected a list of parameter names")),
            };
            if model == DistortionModel::None {
                for k in crate::camera::calibrate::PARAMETER_NAMES[4..].iter() {
                    if !fixed.iter().any(|f| f == k) {
                        fixed.push(k.to_string());
                    }
                }
            }
            CameraSource::Images {
                images,
                options: CalibrationOptions {
                    model: if model == DistortionModel::None {
                        DistortionModel::Standard
                    } else {
                        model
                    },
                    fixed,
                    ..CalibrationOptions::default()
                },
            }
        }
        (None, None) => {
            return Err(cx
                .err("camera", "neither `images` nor `file` is given")
                .help("list the intrinsics images (images = [\"…\"]) or give a camera file (file = \"camera.yaml\")"));
        }
    };

    // [world]
    let w = section("world")?;
    cx.keys(w, "world", &["primary", "secondary", "tertiary", "tracker_from_world"])?;
    let world = match cx.file(w, "tracker_from_world", "world")? {
        Some(f) => {
            if ["primary", "secondary", "tertiary"].iter().any(|k| w.contains_key(*k)) {
                return Err(cx
                    .err("world", "both probed faces and `tracker_from_world` are given")
                    .help("give one of them"));
            }
            WorldSource::Given(f)
        }
        None => WorldSource::Probed {
            primary: cx.required_file(w, "primary", "world")?,
            secondary: cx.required_file(w, "secondary", "world")?,
            tertiary: cx.required_file(w, "tertiary", "world")?,
        },
    };

    // [board_in_world]
    let bw = section("board_in_world")?;
    cx.keys(
        bw,
        "board_in_world",
        &[
            "world_from_board",
            "probed",
            "placement_sigma_deg",
            "placement_sigma_mm",
        ],
    )?;
    let triple = |key: &str, scale: f64| -> Result<Option<[f64; 3]>, InputError> {
        let at = format!("board_in_world.{key}");
        let v = match bw.get(key) {
            None => return Ok(None),
            Some(Value::Array(a)) if a.len() == 3 => {
                let v: Option<Vec<f64>> = a.iter().map(Value::as_f64).collect();
                v.map(|v| [v[0], v[1], v[2]])
            }
            Some(x) => x.as_f64().map(|x| [x; 3]),
        };
        match v {
            Some(v) if v.iter().all(|x| x.is_finite() && *x >= 0.0) => Ok(Some(v.map(|x| x * scale))),
            _ => Err(cx
                .err(&at, "expected a σ ≥ 0, or three (about / along the board's x, y, z)")
                .help("e.g. placement_sigma_mm = [0.03, 0.03, 0.0]")),
        }
    };
    let placement = (
        triple("placement_sigma_deg", 1f64.to_radians())?,
        triple("placement_sigma_mm", units.in_mm())?,
    );
    let board_placement_sigma = match placement {
        (None, None) => None,
        (r, t) => Some((r.unwrap_or([0.0; 3]), t.unwrap_or([0.0; 3]))),
    };
    if board_placement_sigma.is_some() && bw.contains_key("probed") {
        return Err(cx
            .err("board_in_world", "a placement σ is given with probed board points")
            .help("the placement σ is that of a given world_from_board; probed points have their own"));
    }
    let board_in_world = match (
        cx.file(bw, "world_from_board", "board_in_world")?,
        cx.file(bw, "probed", "board_in_world")?,
    ) {
        (Some(f), None) => BoardSource::Given(f),
        (None, Some(f)) => BoardSource::Probed(f),
        (Some(_), Some(_)) => {
            return Err(cx
                .err("board_in_world", "both `world_from_board` and `probed` are given")
                .help("give one of them"));
        }
        (None, None) => {
            return Err(cx
                .err("board_in_world", "neither `world_from_board` nor `probed` is given")
                .help("give the board's measured pose on the block, or probed board corners (ids i_j)"));
        }
    };

    // [flange]
    let flange = match root.get("flange") {
        None => FlangeSource::None,
        Some(v) => {
            let f = cx.table(v, "flange")?;
            cx.keys(
                f,
                "flange",
                &["face", "cylinder", "x_ref", "markers", "markers_in_flange"],
            )?;
            match cx.file(f, "markers_in_flange", "flange")? {
                Some(m) => {
                    if ["face", "cylinder", "x_ref", "markers"]
                        .iter()
                        .any(|k| f.contains_key(*k))
                    {
                        return Err(cx
                            .err("flange", "both probed flange points and `markers_in_flange` are given")
                            .help("give one of them"));
                    }
                    FlangeSource::MarkersInFlange(m)
                }
                None => FlangeSource::Probed {
                    face: cx.required_file(f, "face", "flange")?,
                    cylinder: cx.required_file(f, "cylinder", "flange")?,
                    x_ref: cx.required_file(f, "x_ref", "flange")?,
                    markers: cx.required_file(f, "markers", "flange")?,
                },
            }
        }
    };

    // [probe], [static]
    let (mut probe_sigma, mut marker_sigma, mut probe_tip_radius) = (None, None, 0.0);
    if let Some(v) = root.get("probe") {
        let p = cx.table(v, "probe")?;
        cx.keys(p, "probe", &["sigma", "marker_sigma", "tip_radius"])?;
        if let Some(r) = cx.number(p, "tip_radius", "probe")? {
            let r = r * units.in_mm();
            crate::measure::fit::check_tip_radius(r).map_err(|e| match e {
                crate::Error::Input(i) => {
                    let mut i = i.file(path);
                    i.item = Some("probe.tip_radius".into());
                    i
                }
                other => cx.err("probe.tip_radius", other.to_string()),
            })?;
            probe_tip_radius = r;
        }
        for (key, slot) in [("sigma", &mut probe_sigma), ("marker_sigma", &mut marker_sigma)] {
            if let Some(s) = cx.number(p, key, "probe")? {
                if s <= 0.0 {
                    return Err(cx.err(&format!("probe.{key}"), format!("σ must be positive, got {s}")));
                }
                *slot = Some(s * units.in_mm());
            }
        }
    }
    let mut mean = MeanMethod::Chordal;
    if let Some(v) = root.get("static") {
        let s = cx.table(v, "static")?;
        cx.keys(s, "static", &["mean"])?;
        if let Some(m) = cx.string(s, "mean", "static")? {
            mean = m.parse().map_err(|e: InputError| e.file(path).item("static.mean"))?;
        }
    }

    // [detections]
    let mut detections = None;
    if let Some(v) = root.get("detections") {
        let d = cx.table(v, "detections")?;
        cx.keys(d, "detections", &["file"])?;
        detections = Some(cx.file(d, "file", "detections")?.ok_or_else(|| {
            cx.err("detections.file", "missing `file`")
                .help("e.g. file = \"corners.json\"")
        })?);
    }

    // [robot]
    let mut robot = None;
    let mut joint_table: Option<JointTable> = None;
    let mut joint_degrees = true;
    if let Some(v) = root.get("robot") {
        let r = cx.table(v, "robot")?;
        cx.keys(
            r,
            "robot",
            &[
                "model",
                "joints",
                "joint_units",
                "dh_length_sigma_mm",
                "dh_angle_sigma_deg",
                "joint_sigma_deg",
            ],
        )?;
        let mut accuracy = KinematicAccuracy::default();
        for (key, slot, scale) in [
            ("dh_length_sigma_mm", &mut accuracy.length_sigma_mm, 1.0),
            ("dh_angle_sigma_deg", &mut accuracy.angle_sigma, 1f64.to_radians()),
            ("joint_sigma_deg", &mut accuracy.joint_sigma, 1f64.to_radians()),
        ] {
            if let Some(v) = cx.number(r, key, "robot")? {
                if v < 0.0 {
                    return Err(cx.err(&format!("robot.{key}"), format!("σ must not be negative, got {v}")));
                }
                *slot = v * scale;
            }
        }
        joint_degrees = match cx.string(r, "joint_units", "robot")? {
            None | Some("deg") => true,
            Some("rad") => false,
            Some(other) => {
                return Err(cx
                    .err("robot.joint_units", format!("unknown angle unit `{other}`"))
                    .help("write deg or rad"));
            }
        };
        let model = cx.string(r, "model", "robot")?.ok_or_else(|| {
            cx.err("robot.model", "missing `model`")
                .help("a built-in robot (ur5e, …) or a model file")
        })?;
        if let Some(f) = cx.file(r, "joints", "robot")? {
            let rows = crate::robot::read_joint_table(&f.path, joint_degrees).map_err(|e| e.item("robot.joints"))?;
            joint_table = Some((rows, f));
        }
        robot = Some(RobotSpec {
            model: model.to_string(),
            accuracy,
        });
    }

    // [configurations.NAME]
    let cs = section("configurations")?;
    if cs.is_empty() {
        return Err(cx
            .err("configurations", "no configuration")
            .help("add a [configurations.NAME] table per robot configuration"));
    }
    let mut configurations = Vec::new();
    for (name, v) in cs {
        let field = format!("configurations.{name}");
        let t = cx.table(v, &field)?;
        cx.keys(
            t,
            &field,
            &[
                "image",
                "flange_markers",
                "tracker_from_flange",
                "joints",
                "base_from_flange",
            ],
        )?;
        let image = cx.required_file(t, "image", &field)?;
        let flange_pose = match (
            cx.file(t, "flange_markers", &field)?,
            cx.file(t, "tracker_from_flange", &field)?,
        ) {
            (Some(m), None) => {
                if flange == FlangeSource::None {
                    return Err(cx
                        .err(
                            &format!("{field}.flange_markers"),
                            "flange markers are given but the [flange] table is missing",
                        )
                        .help("probe the flange ([flange] face, cylinder, x_ref, markers) or give markers_in_flange"));
                }
                FlangePose::Markers(m)
            }
            (None, Some(g)) => FlangePose::Given(g),
            (Some(_), Some(_)) => {
                return Err(cx
                    .err(&field, "both `flange_markers` and `tracker_from_flange` are given")
                    .help("give one of them"));
            }
            (None, None) => {
                return Err(cx
                    .err(
                        &field,
                        format!("configuration `{name}` has neither `flange_markers` nor `tracker_from_flange`"),
                    )
                    .help("give the tracker's measurement of the flange markers in this configuration"));
            }
        };
        let inline_joints = match t.get("joints") {
            None => None,
            Some(Value::Array(a)) => {
                let q: Option<Vec<f64>> = a.iter().map(Value::as_f64).collect();
                let q = q.ok_or_else(|| cx.err(&format!("{field}.joints"), "expected a list of numbers"))?;
                Some(
                    q.iter()
                        .map(|x| if joint_degrees { x.to_radians() } else { *x })
                        .collect::<Vec<f64>>(),
                )
            }
            Some(_) => return Err(cx.err(&format!("{field}.joints"), "expected a list of numbers")),
        };
        let from_table = joint_table
            .as_ref()
            .and_then(|(rows, f)| rows.iter().find(|(id, _)| id == name).map(|(_, q)| (q.clone(), f)));
        let base_file = cx.file(t, "base_from_flange", &field)?;
        let given = [inline_joints.is_some(), from_table.is_some(), base_file.is_some()]
            .iter()
            .filter(|b| **b)
            .count();
        if given > 1 {
            return Err(cx
                .err(&field, format!("configuration `{name}` has its robot pose more than once (joints inline, in robot.joints, or base_from_flange)"))
                .help("give the robot's pose once"));
        }
        if (inline_joints.is_some() || from_table.is_some()) && robot.is_none() {
            return Err(cx
                .err(
                    &format!("{field}.joints"),
                    "joint angles are given but [robot] model is not",
                )
                .help("add [robot] model = \"ur5e\" (or a model file)"));
        }
        let robot_pose = if let Some(q) = inline_joints {
            Some(RobotPose::Joints(q, format!("{field}.joints")))
        } else if let Some((q, f)) = from_table {
            Some(RobotPose::Joints(q, format!("{} (robot.joints)", f.written)))
        } else {
            base_file.map(RobotPose::BaseFromFlange)
        };
        configurations.push(ConfigurationSpec {
            name: name.clone(),
            image,
            flange: flange_pose,
            robot: robot_pose,
        });
    }
    if let Some((rows, f)) = &joint_table {
        for (id, _) in rows {
            if !configurations.iter().any(|c| &c.name == id) {
                return Err(InputError::new(format!(
                    "the joint table has a line `{id}` but there is no configuration `{id}`"
                ))
                .file(&f.path)
                .item("robot.joints")
                .help(format!(
                    "ids must be configuration names: {}",
                    configurations
                        .iter()
                        .map(|c| c.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            }
        }
    }
    Ok(Project {
        path: path.to_path_buf(),
        dir,
        name,
        units,
        board,
        camera,
        world,
        board_in_world,
        flange,
        board_placement_sigma,
        probe_sigma,
        marker_sigma,
        probe_tip_radius,
        mean,
        robot,
        configurations,
        detections,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = r#"
[board]
spec = "chessboard:8x6:30mm"
[camera]
file = "camera.yaml"
[world]
tracker_from_world = "tw.json"
[board_in_world]
world_from_board = "wb.json"
[configurations.a]
image = "a.png"
tracker_from_flange = "a.json"
[configurations.b]
image = "b.png"
tracker_from_flange = "b.json"
"#;

    #[test]
    fn parses_and_keeps_configuration_order_and_names() {
        let p = parse_project(MINIMAL, Path::new("/cell/project.toml")).unwrap();
        let names: Vec<&str> = p.configurations.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["a", "b"]);
        assert_eq!(p.configurations[1].image.path, Path::new("/cell/b.png"));
        assert_eq!(p.mean, MeanMethod::Chordal);
        assert!(matches!(p.camera, CameraSource::File(_)));
    }

    #[test]
    fn errors_name_the_file_and_the_field() {
        let bad = MINIMAL.replace("image = \"b.png\"", "imgae = \"b.png\"");
        let e = parse_project(&bad, Path::new("p.toml")).unwrap_err();
        assert_eq!(e.item.as_deref(), Some("configurations.b.imgae"));
        assert_eq!(e.file.as_deref(), Some(Path::new("p.toml")));
        let bad = MINIMAL.replace("tracker_from_flange = \"b.json\"", "");
        let e = parse_project(&bad, Path::new("p.toml")).unwrap_err();
        assert!(e.message.contains("configuration `b`"), "{e}");
        let e = parse_project("[board\nspec = 1", Path::new("p.toml")).unwrap_err();
        assert!(e.message.contains("TOML"), "{e}");
        let bad = MINIMAL.replace("chessboard:8x6:30mm", "chessboard:8x6");
        let e = parse_project(&bad, Path::new("p.toml")).unwrap_err();
        assert_eq!(e.item.as_deref(), Some("board.spec"));
        let bad = MINIMAL.replace(
            "[configurations.a]\nimage = \"a.png\"",
            "[configurations.a]\nimage = \"a.png\"\njoints = [1, 2]",
        );
        let e = parse_project(&bad, Path::new("p.toml")).unwrap_err();
        assert!(e.message.contains("[robot]"), "{e}");
    }

    #[test]
    fn selectors_split_from_paths() {
        let text = MINIMAL.replace(
            "tracker_from_world = \"tw.json\"",
            "primary = \"probe/block.csv#primary\"\nsecondary = \"probe/block.csv#secondary\"\ntertiary = \"probe/block.csv#tertiary\"",
        );
        let p = parse_project(&text, Path::new("/c/p.toml")).unwrap();
        let WorldSource::Probed { primary, .. } = p.world else {
            panic!("probed")
        };
        assert_eq!(primary.path, Path::new("/c/probe/block.csv"));
        assert_eq!(primary.selector.as_deref(), Some("primary"));
        assert_eq!(primary.field, "world.primary");
    }
}
