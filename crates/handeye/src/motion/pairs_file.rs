//! Pose-pairs files (the input of `handeye axxb`, `axyb` and `verify`) and importers for the
//! layouts other tools write.
//!
//! **JSON or YAML**:
//! ```json
//! {"setup": "eye_in_hand", "units": "m",
//!  "pairs": [{"id": "pose01",
//!             "base_from_flange":   {"translation": [0.41, -0.25, 0.09], "rotvec": [3.0, 0.2, 0.9]},
//!             "camera_from_target": {"matrix": [[…], […], […], [0, 0, 0, 1]]}}, …]}
//! ```
//! The transforms are transform objects in any rotation form (see [`crate::io::transform_file`];
//! a transform may carry its own `units`). Instead of `base_from_flange` a pair may give `joints`
//! (the controller's values) with a top-level `robot` (a built-in name or a model file relative
//! to the pairs file) and `joint_units` (`deg`, the default, or `rad`). A transform that names its
//! frames must be the right one (`flange_from_base` is refused, not inverted).
//! A `camera_from_target` may carry its `covariance` (`values`, 6×6, as `board-pose --json` and
//! `simulate --plan` write it): `nonlinear` then weighs each station with it.
//!
//! **Images** (optional, for the `reprojection` method): a pair's `image` names the image of the
//! board seen at that station, relative to the pairs file; a top-level `corners` names a corner
//! file (the output of `handeye detect --json`, relative to the pairs file) whose entries are
//! keyed by image path. A pair's corners are the corner file's entry for its `image` where there
//! is one, else detected in the image. See [`PairViews`].
//!
//! **CSV**, one row per pair, with `# key: value` lines first:
//! ```text
//! # setup: eye_in_hand
//! # units: mm
//! # base_from_flange: kuka
//! # camera_from_target: rotvec
//! id,x,y,z,a,b,c,tx,ty,tz,rx,ry,rz
//! pose01,512.3,-40.1,600.0,170.2,-3.1,178.0,12.5,-30.2,610.4,0.12,-2.9,0.05
//! ```
//! After the id, each side has its x, y, z and then the rotation values of its format
//! (`rotvec` 3, `quaternion_wxyz` 4, `matrix` 9 row-major, `euler:SEQ` 3 in degrees, or a vendor
//! format in its own units). The header row is required and its column count is checked. An
//! optional last column `image` holds each pair's image (an empty cell: none), and a
//! `# corners: FILE` line names the corner file.
//!
//! **Importers** ([`ImportFormat`]): MoveIt Calibration's `pose_samples.json`, camodocal's
//! `TransformPairsInput.yml`, a ViSP folder of pose vectors, the fishros/AUBO Euler CSV.
//!
//! The format for users: `docs/formats.md#pose-pairs-files`.

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use nalgebra::{Matrix4, Vector3};
use serde_json::Value;

use crate::error::InputError;
use crate::geometry::{RotationFormat, Se3, rigid_from_matrix, so3};
use crate::io::document::{self, Syntax};
use crate::io::{LengthUnit, ReadOptions, parse_transform_value};
use crate::motion::pairs::{PosePair, PoseSet, Setup};
use crate::robot::KinematicAccuracy;

/// A pose set read from a file, with the warnings found on the way.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseSetFile {
    /// The file (or folder).
    pub path: PathBuf,
    /// The stations.
    pub set: PoseSet,
    /// Plausibility warnings.
    pub warnings: Vec<String>,
    /// The images and corner file the file names (empty for the imported layouts).
    pub views: PairViews,
}

/// Where the corners of the pairs are: a pair's `image` and the file's `corners`. Paths are
/// joined to the pairs file's folder (not normalized; not checked to exist).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PairViews {
    /// The corner file (`corners`): entries keyed by image path.
    pub corners: Option<PathBuf>,
    /// Each pair's image (`image`), by pair id.
    pub images: BTreeMap<String, PathBuf>,
}

impl PairViews {
    /// `true` if the file names neither images nor a corner file.
    pub fn is_empty(&self) -> bool {
        self.corners.is_none() && self.images.is_empty()
    }

    /// Record pair `id`'s image `rel` (relative to `dir`); an image named by two pairs is refused.
    fn add_image(&mut self, id: &str, rel: &str, dir: Option<&Path>) -> Result<(), InputError> {
        if rel.trim().is_empty() {
            return Err(InputError::new("the image path is empty").help("name the image file, or leave `image` out"));
        }
        let path = dir.map_or_else(|| PathBuf::from(rel), |d| d.join(rel));
        if let Some((other, _)) = self.images.iter().find(|(_, p)| **p == path) {
            return Err(InputError::new(format!("the image `{rel}` is also pair {other}'s"))
                .help("one image per station: each pair names its own image"));
        }
        self.images.insert(id.to_string(), path);
        Ok(())
    }
}

/// The layouts `handeye` reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ImportFormat {
    /// Our pose-pairs file (JSON, YAML or CSV, by extension).
    PosePairs,
    /// MoveIt Calibration `pose_samples.json`: a list of `[base_from_flange 4×4, camera_from_target 4×4]`, metres.
    Moveit,
    /// camodocal `TransformPairsInput.yml`: `frameCount`, `T1_i` (base_from_flange), `T2_i` (camera_from_target), metres.
    Camodocal,
    /// A ViSP folder: `*rPe_N.yaml` (base_from_flange) and `*cPo_N.yaml` (camera_from_target) pose vectors `[tx ty tz θux θuy θuz]`, metres and radians.
    Visp,
    /// fishros/AUBO CSV: lines `hand,x,y,z,rx,ry,rz` (base_from_flange) then `eye,…` (camera_from_target), metres, degrees, `R = Rz·Ry·Rx`.
    Aubo,
}

impl ImportFormat {
    /// Every format.
    pub const ALL: [ImportFormat; 5] = [
        ImportFormat::PosePairs,
        ImportFormat::Moveit,
        ImportFormat::Camodocal,
        ImportFormat::Visp,
        ImportFormat::Aubo,
    ];

    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ImportFormat::PosePairs => "pairs",
            ImportFormat::Moveit => "moveit",
            ImportFormat::Camodocal => "camodocal",
            ImportFormat::Visp => "visp",
            ImportFormat::Aubo => "aubo",
        }
    }
}

impl fmt::Display for ImportFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ImportFormat {
    type Err = InputError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        ImportFormat::ALL
            .into_iter()
            .find(|f| f.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| {
                InputError::new(format!("unknown import format `{s}`"))
                    .help("use pairs, moveit, camodocal, visp or aubo")
            })
    }
}

/// Read a pose set in any supported layout. `setup` is required for layouts that do not say it
/// (MoveIt, camodocal) and overrides the default of ViSP (eye-in-hand) and AUBO (eye-in-hand);
/// for our own files it must agree with the file's `setup` if both are given.
pub fn read_pose_set(
    path: &Path,
    format: ImportFormat,
    setup: Option<Setup>,
    options: &ReadOptions,
) -> Result<PoseSetFile, InputError> {
    let need_setup = |name: &str| {
        setup.ok_or_else(|| {
            InputError::new(format!(
                "a {name} file does not say whether the camera is on the flange"
            ))
            .file(path)
            .help("set the option `setup` to eye_in_hand or eye_to_hand")
        })
    };
    let file = match format {
        ImportFormat::PosePairs => {
            let f = read_pose_pairs(path, options)?;
            if let Some(s) = setup
                && s != f.set.setup
            {
                return Err(
                    InputError::new(format!("the file says {} but the option `setup` says {s}", f.set.setup))
                        .file(path)
                        .help("drop the option `setup`, or correct the file"),
                );
            }
            f
        }
        ImportFormat::Moveit => import_moveit(path, need_setup("MoveIt pose_samples")?)?,
        ImportFormat::Camodocal => import_camodocal(path, need_setup("camodocal")?, options)?,
        ImportFormat::Visp => import_visp(path, setup.unwrap_or(Setup::EyeInHand))?,
        ImportFormat::Aubo => import_aubo(path, setup.unwrap_or(Setup::EyeInHand))?,
    };
    Ok(with_unit_warnings(file))
}

fn with_unit_warnings(mut f: PoseSetFile) -> PoseSetFile {
    let reach: Vec<f64> = f
        .set
        .pairs
        .iter()
        .map(|p| p.base_from_flange.translation.norm())
        .collect();
    let r = crate::stats::median(&reach) / f.set.unit.in_mm();
    if f.set.unit == LengthUnit::Millimetre && r > 0.0 && r < 5.0 {
        f.warnings.push(format!(
            "{}: the flange is a median {r:.3} mm from the base; if the file is in metres, say \"units\": \"m\"",
            f.path.display()
        ));
    } else if f.set.unit == LengthUnit::Metre && r > 20.0 {
        f.warnings.push(format!(
            "{}: the flange is a median {r:.1} m from the base; if the file is in millimetres, say \"units\": \"mm\"",
            f.path.display()
        ));
    }
    f
}

/// Read our pose-pairs file: JSON/YAML, or CSV by extension.
pub fn read_pose_pairs(path: &Path, options: &ReadOptions) -> Result<PoseSetFile, InputError> {
    let text = document::read_text(path)?;
    let is_csv = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    let (set, views) = if is_csv {
        parse_pose_pairs_csv_with_views(&text, path.parent(), options)
    } else {
        let root = document::parse(&text, Syntax::of(path, &text), path)?;
        parse_pose_pairs_with_views(&root, path.parent(), options)
    }
    .map_err(|e| e.file(path))?;
    Ok(PoseSetFile {
        path: path.to_path_buf(),
        set,
        warnings: Vec::new(),
        views,
    })
}

/// Check that a transform read for `wanted` (`parent`, `child`) is not another one.
fn check_frames(
    rec: &crate::io::TransformRecord,
    parent: &str,
    child: &str,
    alt_child: Option<&str>,
) -> Result<(), InputError> {
    if let Some((p, c)) = rec.frames() {
        let ok = p == parent && (c == child || Some(c) == alt_child);
        if !ok {
            let mut e = InputError::new(format!(
                "the transform is {p}_from_{c}, but {parent}_from_{child} is needed"
            ));
            if c == parent && (p == child || Some(p) == alt_child) {
                e = e.help("it is the inverse: invert it, or name the field after what it holds");
            }
            return Err(e);
        }
    }
    Ok(())
}

/// Parse the JSON/YAML tree of a pose-pairs file; `dir` resolves a relative `robot` model path.
pub fn parse_pose_pairs(root: &Value, dir: Option<&Path>, options: &ReadOptions) -> Result<PoseSet, InputError> {
    parse_pose_pairs_with_views(root, dir, options).map(|(set, _)| set)
}

/// [`parse_pose_pairs`], with the images and corner file the tree names (joined to `dir`).
pub fn parse_pose_pairs_with_views(
    root: &Value,
    dir: Option<&Path>,
    options: &ReadOptions,
) -> Result<(PoseSet, PairViews), InputError> {
    let obj = root.as_object().ok_or_else(|| {
        InputError::new(format!(
            "expected an object with `pairs`, found {}",
            document::kind(root)
        ))
    })?;
    const KEYS: [&str; 10] = [
        "setup",
        "units",
        "pairs",
        "robot",
        "joint_units",
        "robot_accuracy",
        "corners",
        "comment",
        "description",
        "source",
    ];
    if let Some(k) = obj.keys().find(|k| !KEYS.contains(&k.as_str())) {
        return Err(
            InputError::new(format!("unknown field `{k}`")).help(format!("a pose-pairs file has {}", KEYS.join(", ")))
        );
    }
    let header = parse_header(obj, dir)?;
    let mut views = PairViews::default();
    if let Some(v) = obj.get("corners") {
        let rel = document::string(v).map_err(|e| e.item("corners"))?;
        views.corners = Some(dir.map_or_else(|| PathBuf::from(rel), |d| d.join(rel)));
    }
    let list = obj
        .get("pairs")
        .and_then(Value::as_array)
        .ok_or_else(|| InputError::new("expected a list of pairs").item("pairs"))?;
    let mut pairs = Vec::with_capacity(list.len());
    let mut joints = Vec::with_capacity(list.len());
    for (k, p) in list.iter().enumerate() {
        let (pair, q) = parse_pair(k, p, &header, options, dir, &mut views)?;
        pairs.push(pair);
        joints.push(q);
    }
    if pairs.is_empty() {
        return Err(InputError::new("the file has no pairs").item("pairs"));
    }
    let set = PoseSet::new(header.setup, header.unit, pairs)?;
    Ok((with_stated_accuracy(set, &header, &joints)?, views))
}

/// With `robot_accuracy`, the set with the robot's flange pose errors from the model's
/// sensitivities at each pair's joints ([`crate::robot::KinematicModel::pose_errors`]; the DH
/// errors shared by every pair). Refused unless every pair gives `joints`.
fn with_stated_accuracy(set: PoseSet, header: &Header, joints: &[Option<Vec<f64>>]) -> Result<PoseSet, InputError> {
    let Some(accuracy) = &header.accuracy else {
        return Ok(set);
    };
    let at = |e: InputError| e.item("robot_accuracy");
    let model = header.robot.as_ref().ok_or_else(|| {
        at(InputError::new(
            "the robot's accuracy needs the robot: add `robot` and give each pair's `joints`",
        ))
    })?;
    let q = joints
        .iter()
        .zip(&set.pairs)
        .map(|(q, pair)| {
            q.clone().ok_or_else(|| {
                at(InputError::new(format!(
                    "pair `{}` gives base_from_flange, not joints: the accuracy applies to poses computed from joints",
                    pair.id
                ))
                .help("give every pair's `joints`, or remove `robot_accuracy`"))
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let errors = model.pose_errors(&q, accuracy).map_err(at)?;
    set.with_robot_errors(errors)
}

/// The top-level fields of a pose-pairs tree besides `pairs` and `corners`.
struct Header {
    setup: Setup,
    unit: LengthUnit,
    robot: Option<crate::robot::KinematicModel>,
    /// Radians per joint unit.
    joint_scale: f64,
    /// The robot's stated accuracy (`robot_accuracy`).
    accuracy: Option<KinematicAccuracy>,
}

/// `robot_accuracy`: `{dh_length_sigma_mm, dh_angle_sigma_deg, joint_sigma_deg}`, each ≥ 0 and
/// below a plausible bound (10 mm, 5°, 1°); missing ones as [`KinematicAccuracy::default`]. In
/// mm and rad.
fn parse_accuracy(v: &Value) -> Result<KinematicAccuracy, InputError> {
    let o = v.as_object().ok_or_else(|| {
        InputError::new(format!("expected an object, found {}", document::kind(v))).item("robot_accuracy")
    })?;
    const KEYS: [(&str, f64, f64); 3] = [
        ("dh_length_sigma_mm", 1.0, 10.0),
        ("dh_angle_sigma_deg", std::f64::consts::PI / 180.0, 5.0),
        ("joint_sigma_deg", std::f64::consts::PI / 180.0, 1.0),
    ];
    if let Some(k) = o.keys().find(|k| !KEYS.iter().any(|(name, ..)| name == k)) {
        return Err(InputError::new(format!("unknown field `{k}`"))
            .item("robot_accuracy")
            .help("robot_accuracy has dh_length_sigma_mm, dh_angle_sigma_deg, joint_sigma_deg"));
    }
    let mut accuracy = KinematicAccuracy::default();
    let slots = [
        &mut accuracy.length_sigma_mm,
        &mut accuracy.angle_sigma,
        &mut accuracy.joint_sigma,
    ];
    for ((key, scale, bound), slot) in KEYS.iter().zip(slots) {
        let Some(v) = o.get(*key) else { continue };
        let field = format!("robot_accuracy.{key}");
        let x = document::number(v).map_err(|e| e.item(&field))?;
        if !(0.0..=*bound).contains(&x) {
            return Err(InputError::new(format!("σ must be within 0–{bound}, got {x}"))
                .item(&field)
                .help("the datasheet's accuracy of the robot, one standard deviation per parameter"));
        }
        *slot = x * scale;
    }
    Ok(accuracy)
}

fn parse_header(obj: &serde_json::Map<String, Value>, dir: Option<&Path>) -> Result<Header, InputError> {
    let setup: Setup = match obj.get("setup") {
        Some(v) => document::string(v)
            .map_err(|e| e.item("setup"))?
            .parse()
            .map_err(|e: InputError| e.item("setup"))?,
        None => {
            return Err(InputError::new("the file does not say where the camera is")
                .item("setup")
                .help("write \"setup\": \"eye_in_hand\" (camera on the flange) or \"eye_to_hand\" (camera fixed)"));
        }
    };
    let unit: LengthUnit = match obj.get("units") {
        Some(v) => document::string(v)
            .map_err(|e| e.item("units"))?
            .parse()
            .map_err(|e: InputError| e.item("units"))?,
        None => LengthUnit::Millimetre,
    };
    let robot = match obj.get("robot") {
        Some(v) => Some(
            crate::robot::load_model(document::string(v).map_err(|e| e.item("robot"))?, dir)
                .map_err(|e| e.item("robot"))?,
        ),
        None => None,
    };
    let joint_scale = match obj
        .get("joint_units")
        .map(document::string)
        .transpose()
        .map_err(|e| e.item("joint_units"))?
    {
        None | Some("deg") | Some("degrees") => 1f64.to_radians(),
        Some("rad") | Some("radians") => 1.0,
        Some(other) => {
            return Err(InputError::new(format!("unknown joint unit `{other}`"))
                .item("joint_units")
                .help("write `deg` or `rad`"));
        }
    };
    let accuracy = obj.get("robot_accuracy").map(parse_accuracy).transpose()?;
    Ok(Header {
        setup,
        unit,
        robot,
        joint_scale,
        accuracy,
    })
}

/// Pair `k` of the tree; its image, if any, is added to `views`.
fn parse_pair(
    k: usize,
    p: &Value,
    header: &Header,
    options: &ReadOptions,
    dir: Option<&Path>,
    views: &mut PairViews,
) -> Result<(PosePair, Option<Vec<f64>>), InputError> {
    let item = format!("pairs[{k}]");
    let o = p
        .as_object()
        .ok_or_else(|| InputError::new(format!("expected a pair object, found {}", document::kind(p))).item(&item))?;
    const PKEYS: [&str; 7] = [
        "id",
        "base_from_flange",
        "camera_from_target",
        "camera_from_board",
        "joints",
        "image",
        "comment",
    ];
    if let Some(key) = o.keys().find(|key| !PKEYS.contains(&key.as_str())) {
        let mut e = InputError::new(format!("unknown field `{key}`")).item(&item);
        e = e.help(
            if key.ends_with("_from_base") || key.starts_with("target_from") || key.starts_with("board_from") {
                "give base_from_flange and camera_from_target (invert the transform you have)".to_string()
            } else {
                format!("a pair has {}", PKEYS.join(", "))
            },
        );
        return Err(e);
    }
    let id = match o.get("id") {
        Some(Value::String(s)) => s.clone(),
        Some(Value::Number(n)) => n.to_string(),
        Some(other) => {
            return Err(
                InputError::new(format!("expected a string id, found {}", document::kind(other)))
                    .item(format!("{item}.id")),
            );
        }
        None => {
            return Err(InputError::new("the pair has no `id`")
                .item(&item)
                .help("pairs are matched by id: give each one"));
        }
    };
    let at = |e: InputError| e.item(format!("{item} ({id})"));
    let mut joints = None;
    let base_from_flange = match (o.get("base_from_flange"), o.get("joints"), &header.robot) {
        (Some(v), None, _) => {
            let rec = parse_transform_value(v, "base_from_flange", header.unit, options).map_err(at)?;
            check_frames(&rec, "base", "flange", None).map_err(|e| at(e.item("base_from_flange")))?;
            rec.se3
        }
        (None, Some(j), Some(model)) => {
            let q: Vec<f64> = document::number_list(j)
                .map_err(|e| at(e.item("joints")))?
                .iter()
                .map(|v| v * header.joint_scale)
                .collect();
            let pose = *model.forward(&q).map_err(|e| at(e.item("joints")))?.se3();
            joints = Some(q);
            pose
        }
        (None, Some(_), None) => {
            return Err(at(InputError::new("the pair gives joints but the file names no robot")
                .help("add \"robot\": a built-in name or a model file")));
        }
        (Some(_), Some(_), _) => {
            return Err(at(InputError::new("give either base_from_flange or joints, not both")));
        }
        (None, None, _) => return Err(at(InputError::new("missing `base_from_flange` (or `joints`)"))),
    };
    let cam = match (o.get("camera_from_target"), o.get("camera_from_board")) {
        (Some(v), None) => ("camera_from_target", v),
        (None, Some(v)) => ("camera_from_board", v),
        (Some(_), Some(_)) => {
            return Err(at(InputError::new(
                "give camera_from_target or camera_from_board, not both",
            )));
        }
        (None, None) => return Err(at(InputError::new("missing `camera_from_target`"))),
    };
    let rec = parse_transform_value(cam.1, cam.0, header.unit, options).map_err(at)?;
    check_frames(&rec, "camera", "target", Some("board")).map_err(|e| at(e.item(cam.0)))?;
    if let Some(v) = o.get("image") {
        let rel = document::string(v).map_err(|e| at(e.item("image")))?;
        views.add_image(&id, rel, dir).map_err(|e| at(e.item("image")))?;
    }
    let camera_covariance =
        pose_covariance(cam.1, rec.unit).map_err(|e| at(e.item(format!("{}.covariance", cam.0))))?;
    let pair = PosePair {
        id,
        base_from_flange,
        camera_from_target: rec.se3,
        camera_covariance,
    };
    Ok((pair, joints))
}

/// The covariance a transform object may carry (`covariance.values`, 6×6 row-major, as
/// [`crate::io::TransformOut`] writes it: left perturbation, `(ω [rad], v [unit])`), in rad and
/// mm; `None` when absent or null. Refuses a matrix that is not 6×6, symmetric and positive
/// definite.
fn pose_covariance(transform: &Value, unit: LengthUnit) -> Result<Option<nalgebra::Matrix6<f64>>, InputError> {
    let Some(c) = transform.get("covariance").filter(|c| !c.is_null()) else {
        return Ok(None);
    };
    let bad = || InputError::new("expected `values`: 6 rows of 6 numbers (rad, and the transform's length unit)");
    let rows = c
        .get("values")
        .and_then(Value::as_array)
        .filter(|r| r.len() == 6)
        .ok_or_else(bad)?;
    let mut m = nalgebra::Matrix6::zeros();
    for (i, row) in rows.iter().enumerate() {
        let row = row.as_array().filter(|r| r.len() == 6).ok_or_else(bad)?;
        for (j, v) in row.iter().enumerate() {
            let v = v.as_f64().filter(|v| v.is_finite()).ok_or_else(bad)?;
            let f = |k: usize| if k < 3 { 1.0 } else { unit.in_mm() };
            m[(i, j)] = v * f(i) * f(j);
        }
    }
    let symmetric = (m - m.transpose()).abs().max() <= 1e-9 * m.abs().max();
    if !symmetric || m.cholesky().is_none() {
        return Err(InputError::new("the covariance is not symmetric positive definite"));
    }
    Ok(Some(m))
}

/// Parse a pose-pairs CSV (see the module documentation).
pub fn parse_pose_pairs_csv(text: &str, options: &ReadOptions) -> Result<PoseSet, InputError> {
    parse_pose_pairs_csv_with_views(text, None, options).map(|(set, _)| set)
}

/// [`parse_pose_pairs_csv`], with the images (column `image`) and corner file (`# corners:`)
/// it names, joined to `dir`.
pub fn parse_pose_pairs_csv_with_views(
    text: &str,
    dir: Option<&Path>,
    options: &ReadOptions,
) -> Result<(PoseSet, PairViews), InputError> {
    let mut views = PairViews::default();
    let mut setup = None;
    let mut unit = LengthUnit::Millimetre;
    let mut formats: [Option<RotationFormat>; 2] = [None, None];
    let mut body_start = 0;
    for (n, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.is_empty() {
            continue;
        }
        let Some(meta) = t.strip_prefix('#') else {
            body_start = n;
            break;
        };
        let Some((k, v)) = meta.split_once(':') else { continue };
        let at = |e: InputError| e.item(format!("line {}", n + 1));
        match k.trim() {
            "setup" => setup = Some(v.trim().parse::<Setup>().map_err(at)?),
            "units" => unit = v.trim().parse().map_err(at)?,
            "base_from_flange" => formats[0] = Some(v.trim().parse().map_err(at)?),
            "camera_from_target" => formats[1] = Some(v.trim().parse().map_err(at)?),
            "corners" => views.corners = Some(dir.map_or_else(|| PathBuf::from(v.trim()), |d| d.join(v.trim()))),
            _ => {}
        }
        body_start = n + 1;
    }
    let setup = setup.ok_or_else(|| {
        InputError::new("the CSV does not say its setup").help("add a line `# setup: eye_in_hand` (or eye_to_hand)")
    })?;
    let [Some(fb), Some(fc)] = formats else {
        return Err(InputError::new("the CSV does not name its rotation formats")
            .help("add `# base_from_flange: FORMAT` and `# camera_from_target: FORMAT` lines (rotvec, quaternion_wxyz, matrix, euler:xyz, kuka, …)"));
    };
    let width = |f: &RotationFormat| {
        3 + match f {
            RotationFormat::Matrix => 9,
            RotationFormat::Quaternion(_) => 4,
            RotationFormat::Vendor(v) => v.rotation_len(),
            _ => 3,
        }
    };
    let (nb, nc) = (width(&fb), width(&fc));
    let body: String = text.lines().skip(body_start).collect::<Vec<_>>().join("\n");
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(body.as_bytes());
    let header = reader
        .headers()
        .map_err(|e| InputError::new(format!("cannot read the header row: {e}")))?
        .clone();
    let with_image =
        header.len() == 2 + nb + nc && header.get(1 + nb + nc).is_some_and(|h| h.eq_ignore_ascii_case("image"));
    let columns = 1 + nb + nc + usize::from(with_image);
    if header.get(0).map(str::to_ascii_lowercase).as_deref() != Some("id") || header.len() != columns {
        return Err(InputError::new(format!(
            "the header has {} columns; expected id, then {nb} for base_from_flange ({fb}) and {nc} for camera_from_target ({fc}), and optionally `image`",
            header.len()
        ))
        .item(format!("line {}", body_start + 1)));
    }
    let mut pairs = Vec::new();
    for (k, row) in reader.records().enumerate() {
        let line = body_start + k + 2;
        let row = row.map_err(|e| InputError::new(format!("invalid CSV: {e}")).item(format!("line {line}")))?;
        if row.len() != columns {
            return Err(
                InputError::new(format!("{} columns, the header has {columns}", row.len()))
                    .item(format!("line {line}")),
            );
        }
        let values: Vec<f64> = (1..1 + nb + nc)
            .map(|c| {
                row[c].parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
                    InputError::new(format!("`{}` is not a finite number", &row[c]))
                        .item(format!("line {line}, column {}", c + 1))
                })
            })
            .collect::<Result<_, _>>()?;
        let side = |vals: &[f64], f: &RotationFormat, what: &str| -> Result<Se3, InputError> {
            let r = f
                .rotation(&vals[3..], options.rigid_tolerance)
                .map_err(|e| e.item(format!("line {line}, {what}")))?;
            Ok(Se3::new(r, Vector3::new(vals[0], vals[1], vals[2]) * unit.in_mm()))
        };
        if with_image && !row[columns - 1].is_empty() {
            views
                .add_image(&row[0], &row[columns - 1], dir)
                .map_err(|e| e.item(format!("line {line}, image")))?;
        }
        pairs.push(PosePair {
            id: row[0].to_string(),
            base_from_flange: side(&values[..nb], &fb, "base_from_flange")?,
            camera_from_target: side(&values[nb..], &fc, "camera_from_target")?,
            camera_covariance: None,
        });
    }
    if pairs.is_empty() {
        return Err(InputError::new("the CSV has no rows"));
    }
    Ok((PoseSet::new(setup, unit, pairs)?, views))
}

fn matrix4(v: &Value, tol: f64) -> Result<Se3, InputError> {
    let rows = document::matrix_rows(v)?;
    if rows.len() != 4 || rows.iter().any(|r| r.len() != 4) {
        return Err(InputError::new("expected a 4×4 matrix"));
    }
    let m = Matrix4::from_fn(|r, c| rows[r][c]);
    Ok(rigid_from_matrix(&m, tol)?.0)
}

/// MoveIt Calibration's `pose_samples.json` (metres): ids `sample_K` by position in the file,
/// the only key that layout has.
pub fn import_moveit(path: &Path, setup: Setup) -> Result<PoseSetFile, InputError> {
    parse_moveit(&document::read_text(path)?, path, setup)
}

/// Parse the text of a MoveIt `pose_samples.json` (see [`import_moveit`]); `path` names it.
pub fn parse_moveit(text: &str, path: &Path, setup: Setup) -> Result<PoseSetFile, InputError> {
    let root = document::parse(text, Syntax::Json, path)?;
    let list = root
        .as_array()
        .ok_or_else(|| InputError::new("expected a list of [base_from_flange, camera_from_target] pairs").file(path))?;
    let tol = ReadOptions::default().rigid_tolerance;
    let mut pairs = Vec::with_capacity(list.len());
    for (k, p) in list.iter().enumerate() {
        let item = format!("[{k}]");
        let two = p.as_array().filter(|a| a.len() == 2).ok_or_else(|| {
            InputError::new("expected [base_from_flange 4×4, camera_from_target 4×4]")
                .item(&item)
                .file(path)
        })?;
        let bf = matrix4(&two[0], tol).map_err(|e| e.item(format!("{item}[0]")).file(path))?;
        let ct = matrix4(&two[1], tol).map_err(|e| e.item(format!("{item}[1]")).file(path))?;
        pairs.push(PosePair {
            id: format!("sample_{k}"),
            base_from_flange: bf.scale_translation(1000.0),
            camera_from_target: ct.scale_translation(1000.0),
            camera_covariance: None,
        });
    }
    Ok(PoseSetFile {
        path: path.to_path_buf(),
        set: PoseSet::new(setup, LengthUnit::Metre, pairs).map_err(|e| e.file(path))?,
        warnings: Vec::new(),
        views: PairViews::default(),
    })
}

/// An OpenCV FileStorage `!!opencv-matrix` node (`rows`, `cols`, `data`) as row-major values.
fn opencv_matrix(v: &Value) -> Result<(usize, usize, Vec<f64>), InputError> {
    let rows = v
        .get("rows")
        .map(document::number)
        .transpose()?
        .ok_or_else(|| InputError::new("missing `rows`"))?;
    let cols = v
        .get("cols")
        .map(document::number)
        .transpose()?
        .ok_or_else(|| InputError::new("missing `cols`"))?;
    let data = document::number_list(v.get("data").ok_or_else(|| InputError::new("missing `data`"))?)?;
    let (r, c) = (rows as usize, cols as usize);
    if rows.fract() != 0.0 || cols.fract() != 0.0 || data.len() != r * c {
        return Err(InputError::new(format!(
            "{rows}×{cols} matrix with {} values",
            data.len()
        )));
    }
    // A data list of one-element lists (ViSP writes `- [0.3]`) is flattened by number_list's
    // caller; here data is already flat.
    Ok((r, c, data))
}

/// Parse OpenCV FileStorage YAML text (drops the `%YAML:1.0` line and the `!!opencv-matrix` tags).
fn opencv_yaml(text: &str, path: &Path) -> Result<Value, InputError> {
    let cleaned = document::strip_opencv_directive(text).replace("!!opencv-matrix", "");
    document::parse(&cleaned, Syntax::Yaml, path)
}

/// camodocal's `TransformPairsInput.yml` (metres): `T1_i` = base_from_flange, `T2_i` =
/// camera_from_target, paired by `i` (ids `T_i`).
pub fn import_camodocal(path: &Path, setup: Setup, options: &ReadOptions) -> Result<PoseSetFile, InputError> {
    parse_camodocal(&document::read_text(path)?, path, setup, options)
}

/// Parse the text of a camodocal `TransformPairsInput.yml` (see [`import_camodocal`]); `path`
/// names it.
pub fn parse_camodocal(
    text: &str,
    path: &Path,
    setup: Setup,
    options: &ReadOptions,
) -> Result<PoseSetFile, InputError> {
    let root = opencv_yaml(text, path)?;
    let obj = root
        .as_object()
        .ok_or_else(|| InputError::new("expected a map of T1_i, T2_i").file(path))?;
    let mut indices: Vec<u64> = obj
        .keys()
        .filter_map(|k| k.strip_prefix("T1_").and_then(|i| i.parse().ok()))
        .collect();
    indices.sort_unstable();
    let mut pairs = Vec::with_capacity(indices.len());
    for i in indices {
        let get = |key: String| -> Result<Se3, InputError> {
            let v = obj.get(&key).ok_or_else(|| {
                InputError::new(format!("`T1_{i}` has no partner `{key}`"))
                    .file(path)
                    .help("every T1_i needs a T2_i")
            })?;
            let (r, c, data) = opencv_matrix(v).map_err(|e| e.item(&key).file(path))?;
            if (r, c) != (4, 4) {
                return Err(InputError::new(format!("expected 4×4, found {r}×{c}"))
                    .item(&key)
                    .file(path));
            }
            let m = Matrix4::from_row_slice(&data);
            Ok(rigid_from_matrix(&m, options.rigid_tolerance)
                .map_err(|e| e.item(&key).file(path))?
                .0
                .scale_translation(1000.0))
        };
        pairs.push(PosePair {
            id: format!("T_{i}"),
            base_from_flange: get(format!("T1_{i}"))?,
            camera_from_target: get(format!("T2_{i}"))?,
            camera_covariance: None,
        });
    }
    if let Some(count) = obj.get("frameCount").and_then(Value::as_f64)
        && count as usize != pairs.len()
    {
        return Err(InputError::new(format!("frameCount is {count} but {} pairs were found", pairs.len())).file(path));
    }
    Ok(PoseSetFile {
        path: path.to_path_buf(),
        set: PoseSet::new(setup, LengthUnit::Metre, pairs).map_err(|e| e.file(path))?,
        warnings: Vec::new(),
        views: PairViews::default(),
    })
}

/// One ViSP pose-vector file (`rows: 6, cols: 1, data: [tx, ty, tz, θux, θuy, θuz]`, metres and
/// radians) as a transform in mm.
pub fn read_visp_pose_vector(path: &Path) -> Result<Se3, InputError> {
    parse_visp_pose_vector(&document::read_text(path)?, path)
}

/// Parse the text of one ViSP pose-vector file (see [`read_visp_pose_vector`]); `path` names it.
pub fn parse_visp_pose_vector(text: &str, path: &Path) -> Result<Se3, InputError> {
    let root = opencv_yaml(text, path)?;
    let data: Vec<f64> = match root.get("data") {
        Some(Value::Array(items)) => items
            .iter()
            .enumerate()
            .map(|(k, v)| {
                match v {
                    Value::Array(inner) if inner.len() == 1 => document::number(&inner[0]),
                    other => document::number(other),
                }
                .map_err(|e| e.item(format!("data[{k}]")).file(path))
            })
            .collect::<Result<_, _>>()?,
        _ => return Err(InputError::new("expected `data` with 6 values").file(path)),
    };
    if data.len() != 6 {
        return Err(
            InputError::new(format!("a pose vector has 6 values, found {}", data.len()))
                .item("data")
                .file(path),
        );
    }
    Ok(Se3::from_rotvec_translation(
        &Vector3::new(data[3], data[4], data[5]),
        &(Vector3::new(data[0], data[1], data[2]) * 1000.0),
    ))
}

/// A ViSP folder: every `<prefix>rPe_N.yaml` (base_from_flange) with its `<prefix>cPo_N.yaml`
/// (camera_from_target), paired by N (ids `N`). A robot pose without a camera pose is an error.
pub fn import_visp(dir: &Path, setup: Setup) -> Result<PoseSetFile, InputError> {
    let entries = std::fs::read_dir(dir).map_err(|e| {
        InputError::new(format!("cannot read the folder: {e}"))
            .file(dir)
            .help("importing ViSP poses (the option `import`: visp) takes the folder holding the *_rPe_N.yaml and *_cPo_N.yaml files")
    })?;
    let mut robot: Vec<(u64, PathBuf)> = Vec::new();
    let mut camera: Vec<(u64, PathBuf)> = Vec::new();
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(stem) = name.strip_suffix(".yaml") else {
            continue;
        };
        for (tag, list) in [("rPe_", &mut robot), ("cPo_", &mut camera)] {
            if let Some(pos) = stem.rfind(tag)
                && let Ok(n) = stem[pos + tag.len()..].parse::<u64>()
            {
                list.push((n, e.path()));
            }
        }
    }
    robot.sort();
    if robot.is_empty() {
        return Err(InputError::new("no *rPe_N.yaml robot poses in the folder").file(dir));
    }
    let mut pairs = Vec::with_capacity(robot.len());
    for (n, rp) in &robot {
        let cp = camera.iter().find(|(m, _)| m == n).ok_or_else(|| {
            InputError::new(format!("robot pose {} has no camera pose (cPo_{n}.yaml)", rp.display())).file(dir)
        })?;
        pairs.push(PosePair {
            id: n.to_string(),
            base_from_flange: read_visp_pose_vector(rp)?,
            camera_from_target: read_visp_pose_vector(&cp.1)?,
            camera_covariance: None,
        });
    }
    Ok(PoseSetFile {
        path: dir.to_path_buf(),
        set: PoseSet::new(setup, LengthUnit::Metre, pairs).map_err(|e| e.file(dir))?,
        warnings: Vec::new(),
        views: PairViews::default(),
    })
}

/// The fishros/AUBO CSV: `hand,x,y,z,rx,ry,rz` then `eye,x,y,z,rx,ry,rz`, metres and degrees,
/// `R = Rz(rz)·Ry(ry)·Rx(rx)`. Ids `line_N` from the line of the `hand` row.
pub fn import_aubo(path: &Path, setup: Setup) -> Result<PoseSetFile, InputError> {
    let text = document::read_text(path)?;
    parse_aubo(&text, setup)
        .map(|set| PoseSetFile {
            path: path.to_path_buf(),
            set,
            warnings: Vec::new(),
            views: PairViews::default(),
        })
        .map_err(|e| e.file(path))
}

/// Parse the text of a fishros/AUBO CSV (see [`import_aubo`]).
pub fn parse_aubo(text: &str, setup: Setup) -> Result<PoseSet, InputError> {
    let pose = |fields: &[&str], line: usize| -> Result<Se3, InputError> {
        if fields.len() != 7 {
            return Err(
                InputError::new(format!("expected a tag and 6 values, found {} fields", fields.len()))
                    .item(format!("line {line}")),
            );
        }
        let v: Vec<f64> = fields[1..]
            .iter()
            .map(|f| f.trim().parse::<f64>().ok().filter(|x| x.is_finite()))
            .collect::<Option<_>>()
            .ok_or_else(|| InputError::new("a value is not a finite number").item(format!("line {line}")))?;
        let r = so3::axis_rotation(2, v[5].to_radians())
            * so3::axis_rotation(1, v[4].to_radians())
            * so3::axis_rotation(0, v[3].to_radians());
        Ok(Se3::new(r, Vector3::new(v[0], v[1], v[2]) * 1000.0))
    };
    let mut pairs = Vec::new();
    let mut pending: Option<(usize, Se3)> = None;
    for (n, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = t.split(',').collect();
        match fields[0].trim() {
            "hand" => {
                if let Some((l, _)) = pending {
                    return Err(InputError::new(format!("the hand pose of line {l} has no eye pose"))
                        .item(format!("line {}", n + 1)));
                }
                pending = Some((n + 1, pose(&fields, n + 1)?));
            }
            "eye" => {
                let (l, hand) = pending.take().ok_or_else(|| {
                    InputError::new("an eye pose without a hand pose before it").item(format!("line {}", n + 1))
                })?;
                pairs.push(PosePair {
                    id: format!("line_{l}"),
                    base_from_flange: hand,
                    camera_from_target: pose(&fields, n + 1)?,
                    camera_covariance: None,
                });
            }
            other => {
                return Err(InputError::new(format!("unknown tag `{other}`"))
                    .item(format!("line {}", n + 1))
                    .help("lines start with `hand` or `eye`"));
            }
        }
    }
    if let Some((l, _)) = pending {
        return Err(InputError::new(format!("the hand pose of line {l} has no eye pose")));
    }
    if pairs.is_empty() {
        return Err(InputError::new("no hand/eye pairs found"));
    }
    PoseSet::new(setup, LengthUnit::Metre, pairs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts() -> ReadOptions {
        ReadOptions::default()
    }

    #[test]
    fn json_pairs_with_frames_and_units() {
        let v: Value = serde_json::json!({"setup": "eye_to_hand", "units": "m", "pairs": [
            {"id": "a", "base_from_flange": {"translation": [0.5, 0, 0.4], "rotvec": [0, 0, 0.1]},
             "camera_from_target": {"parent": "camera", "child": "target", "translation": [0, 0, 0.6], "quaternion_wxyz": [1, 0, 0, 0]}}]});
        let set = parse_pose_pairs(&v, None, &opts()).unwrap();
        assert_eq!(set.setup, Setup::EyeToHand);
        assert!((set.pairs[0].base_from_flange.translation.x - 500.0).abs() < 1e-12);
        assert!((set.pairs[0].camera_from_target.translation.z - 600.0).abs() < 1e-12);
    }

    #[test]
    fn inverse_transforms_and_missing_ids_are_refused() {
        let v: Value = serde_json::json!({"setup": "eye_in_hand", "pairs": [
            {"id": "a", "base_from_flange": {"parent": "flange", "child": "base", "translation": [1, 0, 0], "rotvec": [0, 0, 0]},
             "camera_from_target": {"translation": [0, 0, 600], "rotvec": [0, 0, 0]}}]});
        let e = parse_pose_pairs(&v, None, &opts()).unwrap_err();
        assert!(
            e.message.contains("flange_from_base") && e.help.clone().unwrap().contains("inverse"),
            "{e}"
        );
        assert_eq!(e.item.as_deref(), Some("pairs[0] (a).base_from_flange"));
        let v: Value = serde_json::json!({"setup": "eye_in_hand", "pairs": [{"base_from_flange": {}}]});
        assert!(
            parse_pose_pairs(&v, None, &opts())
                .unwrap_err()
                .message
                .contains("no `id`")
        );
        let v: Value = serde_json::json!({"pairs": []});
        assert!(
            parse_pose_pairs(&v, None, &opts())
                .unwrap_err()
                .help
                .unwrap()
                .contains("eye_in_hand")
        );
    }

    #[test]
    fn images_and_corner_file_are_keyed_by_pair_id_and_relative_to_the_file() {
        let pair = |id: &str, image: Option<&str>| {
            let mut p = serde_json::json!({"id": id,
                "base_from_flange": {"translation": [0, 0, 400], "rotvec": [0, 0, 0]},
                "camera_from_target": {"translation": [0, 0, 600], "rotvec": [0, 0, 0]}});
            if let Some(i) = image {
                p["image"] = serde_json::json!(i);
            }
            p
        };
        let v = serde_json::json!({"setup": "eye_in_hand", "corners": "c.json",
            "pairs": [pair("b", Some("img/b.png")), pair("a", None), pair("c", Some("/abs/c.png"))]});
        let (set, views) = parse_pose_pairs_with_views(&v, Some(Path::new("dir")), &opts()).unwrap();
        assert_eq!(set.pairs.len(), 3);
        assert_eq!(views.corners.as_deref(), Some(Path::new("dir/c.json")));
        assert_eq!(views.images["b"], Path::new("dir/img/b.png"));
        assert_eq!(views.images["c"], Path::new("/abs/c.png"));
        assert!(!views.images.contains_key("a"));
        // Two pairs naming one image: refused, naming the second pair.
        let v = serde_json::json!({"setup": "eye_in_hand",
            "pairs": [pair("a", Some("x.png")), pair("b", Some("x.png"))]});
        let e = parse_pose_pairs_with_views(&v, None, &opts()).unwrap_err();
        assert_eq!(e.item.as_deref(), Some("pairs[1] (b).image"), "{e}");
        assert!(e.message.contains("also pair a's"), "{e}");
        // CSV: an optional last column `image` (empty: none) and `# corners:`.
        let text = "# setup: eye_in_hand\n# base_from_flange: rotvec\n# camera_from_target: rotvec\n# corners: c.json\n\
                    id,x,y,z,rx,ry,rz,tx,ty,tz,cx,cy,cz,image\np1,0,0,400,0,0,0,0,0,600,0,0,0,a.png\np2,0,0,400,0,0,0.2,0,0,600,0,0,0.2,\n";
        let (set, views) = parse_pose_pairs_csv_with_views(text, Some(Path::new("d")), &opts()).unwrap();
        assert_eq!(set.pairs.len(), 2);
        assert_eq!(views.images.len(), 1);
        assert_eq!(views.images["p1"], Path::new("d/a.png"));
        assert_eq!(views.corners.as_deref(), Some(Path::new("d/c.json")));
        let wrong = text.replace(",image", ",picture");
        assert!(
            parse_pose_pairs_csv(&wrong, &opts())
                .unwrap_err()
                .message
                .contains("optionally `image`")
        );
    }

    #[test]
    fn joints_through_a_builtin_robot() {
        let v: Value = serde_json::json!({"setup": "eye_in_hand", "robot": "ur5e", "joint_units": "deg", "pairs": [
            {"id": "zero", "joints": [0, 0, 0, 0, 0, 0], "camera_from_target": {"translation": [0, 0, 600], "rotvec": [0, 0, 0]}}]});
        let set = parse_pose_pairs(&v, None, &opts()).unwrap();
        assert!((set.pairs[0].base_from_flange.translation - Vector3::new(-817.2, -232.9, 62.8)).norm() < 1e-9);
    }

    #[test]
    fn a_stated_robot_accuracy_gives_the_model_s_pose_errors_at_the_joints() {
        let pair = |id: &str, q: [f64; 6]| serde_json::json!({"id": id, "joints": q, "camera_from_target": {"translation": [0, 0, 600], "rotvec": [0, 0, 0]}});
        let accuracy = serde_json::json!({"dh_length_sigma_mm": 0.3, "joint_sigma_deg": 0.01});
        let v = serde_json::json!({"setup": "eye_in_hand", "robot": "ur5e", "robot_accuracy": accuracy, "pairs": [
            pair("a", [0.0, -90.0, 90.0, -90.0, -90.0, 0.0]), pair("b", [10.0, -80.0, 70.0, -100.0, -80.0, 30.0])]});
        let set = parse_pose_pairs(&v, None, &opts()).unwrap();
        let q = |d: [f64; 6]| d.iter().map(|v| v.to_radians()).collect::<Vec<_>>();
        let expected = crate::robot::models::ur5e()
            .pose_errors(
                &[
                    q([0.0, -90.0, 90.0, -90.0, -90.0, 0.0]),
                    q([10.0, -80.0, 70.0, -100.0, -80.0, 30.0]),
                ],
                &KinematicAccuracy {
                    length_sigma_mm: 0.3,
                    joint_sigma: 0.01f64.to_radians(),
                    ..KinematicAccuracy::default()
                },
            )
            .unwrap();
        assert_eq!(set.robot_errors, Some(expected));
        // Without the key, no stated errors.
        let mut plain = v.clone();
        plain.as_object_mut().unwrap().remove("robot_accuracy");
        assert_eq!(parse_pose_pairs(&plain, None, &opts()).unwrap().robot_errors, None);
    }

    #[test]
    fn a_robot_accuracy_is_refused_without_joints_and_out_of_range() {
        let v = serde_json::json!({"setup": "eye_in_hand", "robot": "ur5e", "robot_accuracy": {"joint_sigma_deg": 0.01}, "pairs": [
            {"id": "j", "joints": [0, -90, 90, -90, -90, 0], "camera_from_target": {"translation": [0, 0, 600], "rotvec": [0, 0, 0]}},
            {"id": "given", "base_from_flange": {"translation": [0, 0, 600], "rotvec": [0, 0, 0]},
             "camera_from_target": {"translation": [0, 0, 600], "rotvec": [0, 0, 0]}}]});
        let e = parse_pose_pairs(&v, None, &opts()).unwrap_err();
        assert!(e.message.contains("pair `given`"), "{}", e.message);
        let mut no_robot = v.clone();
        no_robot.as_object_mut().unwrap().remove("robot");
        no_robot["pairs"].as_array_mut().unwrap().remove(0);
        let e = parse_pose_pairs(&no_robot, None, &opts()).unwrap_err();
        assert!(e.message.contains("needs the robot"), "{}", e.message);
        for bad in [
            serde_json::json!({"joint_sigma_deg": -0.1}),
            serde_json::json!({"dh_length_sigma_mm": 1e9}),
            serde_json::json!({"joint_sigma": 0.1}),
        ] {
            let mut w = v.clone();
            w["robot_accuracy"] = bad.clone();
            let e = parse_pose_pairs(&w, None, &opts()).unwrap_err();
            assert!(e.to_string().contains("robot_accuracy"), "{bad}: {e}");
        }
    }

    #[test]
    fn csv_with_vendor_and_rotvec_columns() {
        let text = "# setup: eye_in_hand\n# units: mm\n# base_from_flange: kuka\n# camera_from_target: rotvec\n\
                    id,x,y,z,a,b,c,tx,ty,tz,rx,ry,rz\np1,500,0,400,90,0,0,0,0,600,0,0,0.5\n";
        let set = parse_pose_pairs_csv(text, &opts()).unwrap();
        let r = set.pairs[0].base_from_flange.rotation;
        assert!(so3::angle_between(&r, &so3::axis_rotation(2, std::f64::consts::FRAC_PI_2)) < 1e-12);
        let bad = text.replace("0,0,0.5", "0,0");
        assert!(
            parse_pose_pairs_csv(&bad, &opts())
                .unwrap_err()
                .message
                .contains("columns")
        );
        let no_format = text.replace("# camera_from_target: rotvec\n", "");
        assert!(
            parse_pose_pairs_csv(&no_format, &opts())
                .unwrap_err()
                .help
                .unwrap()
                .contains("camera_from_target")
        );
    }

    #[test]
    fn aubo_pairs_hand_then_eye() {
        let set = parse_aubo("hand,0.1,0.2,0.3,90,0,0\neye,0,0,0.5,0,0,90\n", Setup::EyeInHand).unwrap();
        assert_eq!(set.pairs[0].id, "line_1");
        assert!(
            so3::angle_between(
                &set.pairs[0].camera_from_target.rotation,
                &so3::axis_rotation(2, std::f64::consts::FRAC_PI_2)
            ) < 1e-12
        );
        assert!(parse_aubo("eye,0,0,0,0,0,0\n", Setup::EyeInHand).is_err());
        assert!(
            parse_aubo("hand,0,0,0,0,0,0\n", Setup::EyeInHand)
                .unwrap_err()
                .message
                .contains("no eye pose")
        );
    }
}
