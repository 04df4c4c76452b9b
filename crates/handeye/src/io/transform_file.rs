//! Transform files: one rigid transform, or a named list of them, in JSON or YAML.
//!
//! Canonical form (what `handeye` writes; `matrix` is row-major):
//! ```json
//! {"parent": "tracker", "child": "flange", "units": "mm",
//!  "matrix": [[r11, r12, r13, tx], [r21, r22, r23, ty], [r31, r32, r33, tz], [0, 0, 0, 1]]}
//! ```
//! Instead of a 4×4 `matrix`, a transform may give `translation` `[x, y, z]` with one rotation:
//! `matrix` (3×3), `rotvec` (radians), `quaternion_wxyz`, `quaternion_xyzw`,
//! `euler: {sequence, angles_deg | angles_rad}` (sequence as in [`crate::geometry::euler`]) or
//! `vendor: {format, values}` (rotation values only, or a full pose with the position first; see
//! [`crate::geometry::vendor`]). Several rotations may be given if they agree (within the
//! rigidity tolerance, in radians); the matrix, if present, is the primary one.
//!
//! `units` is `mm` (default) or `m`. A file holds either one transform object, or several as a
//! map from name to transform (`{"tracker_from_flange": {…}, "tracker_from_world": {…}}`, with an
//! optional top-level `units` for all), or as a list under `transforms` (each with an optional
//! `name`). A name of the form `a_from_b` implies `parent` a and `child` b.
//!
//! The format for users: `docs/formats.md#transform-files`.

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Matrix4, Rotation3, Vector3};
use serde_json::{Map, Value, json};

use crate::error::{Error, InputError};
use crate::geometry::{
    DEFAULT_RIGID_TOLERANCE, EulerSequence, QuaternionOrder, RigidityReport, RotationFormat, Se3, VendorFormat,
    project_to_rotation, quaternion, rigid_from_matrix, so3,
};
use crate::io::document::{self, Syntax};
use crate::io::output::TransformOut;
use crate::io::units::LengthUnit;

/// Options for reading transform files.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReadOptions {
    /// Largest `|RᵀR − I|`, `|det R − 1|`, `| |q| − 1 |` and disagreement between redundant
    /// rotations (rad) accepted; within it rotations are made exact.
    pub rigid_tolerance: f64,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            rigid_tolerance: DEFAULT_RIGID_TOLERANCE,
        }
    }
}

/// One transform read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct TransformRecord {
    /// Where in the file it is: empty for a single-transform file, else its key or list index.
    pub item: String,
    /// Its name (map key or `name` field), if any.
    pub name: Option<String>,
    /// The parent frame (`a` of `a_from_b`), from `parent` or the name.
    pub parent: Option<String>,
    /// The child frame (`b` of `a_from_b`), from `child` or the name.
    pub child: Option<String>,
    /// The file's length unit for this transform.
    pub unit: LengthUnit,
    /// The transform, translation in millimetres.
    pub se3: Se3,
    /// The rotation format it was written in (the primary one).
    pub format: RotationFormat,
    /// For a rotation given as a matrix: how far it was from a rotation and how much it changed.
    pub rigidity: Option<RigidityReport>,
}

impl TransformRecord {
    /// `(parent, child)` if both are known.
    pub fn frames(&self) -> Option<(&str, &str)> {
        Some((self.parent.as_deref()?, self.child.as_deref()?))
    }

    /// A short label for messages: the name, else `parent_from_child`, else the item.
    pub fn label(&self) -> String {
        if let Some(n) = &self.name {
            n.clone()
        } else if let Some((p, c)) = self.frames() {
            format!("{p}_from_{c}")
        } else if self.item.is_empty() {
            "the transform".to_string()
        } else {
            self.item.clone()
        }
    }
}

/// All transforms of one file, in file order, with warnings found while reading.
#[derive(Debug, Clone, PartialEq)]
pub struct TransformFile {
    /// The file.
    pub path: PathBuf,
    /// Its transforms.
    pub records: Vec<TransformRecord>,
    /// Plausibility warnings (a unit that looks wrong, a large rounding correction).
    pub warnings: Vec<String>,
}

/// Split a command-line argument `FILE#name` into the file and the name of a transform in it.
/// A path that exists as written is never split.
pub fn split_selector(arg: &str) -> (PathBuf, Option<String>) {
    if Path::new(arg).exists() {
        return (PathBuf::from(arg), None);
    }
    match arg.rsplit_once('#') {
        Some((file, name)) if !file.is_empty() && !name.is_empty() => (PathBuf::from(file), Some(name.to_string())),
        _ => (PathBuf::from(arg), None),
    }
}

/// Read a transform file (JSON or YAML, see the module documentation).
pub fn read_transform_file(path: &Path, options: &ReadOptions) -> Result<TransformFile, InputError> {
    let text = document::read_text(path)?;
    parse_transforms(&text, Syntax::of(path, &text), path, options)
}

/// Parse the text of a transform file; `path` is used in messages.
pub fn parse_transforms(
    text: &str,
    syntax: Syntax,
    path: &Path,
    options: &ReadOptions,
) -> Result<TransformFile, InputError> {
    let root = document::parse(text, syntax, path)?;
    let records = records_of(&root, options).map_err(|e| e.file(path))?;
    if records.is_empty() {
        return Err(InputError::new("no transform found")
            .file(path)
            .help("a transform is an object with `matrix`, or `translation` and a rotation (rotvec, quaternion_wxyz, quaternion_xyzw, euler, vendor)"));
    }
    let mut warnings = Vec::new();
    for r in &records {
        let t = r.se3.translation.norm() / r.unit.in_mm();
        let where_ = format!("{}: {}", path.display(), r.label());
        if r.unit == LengthUnit::Metre && t > 20.0 {
            warnings.push(format!(
                "{where_}: translation {t:.1} m is implausible for a robot cell; if the file is in millimetres, write \"units\": \"mm\""
            ));
        } else if r.unit == LengthUnit::Millimetre && t > 0.0 && t < 2.0 {
            warnings.push(format!(
                "{where_}: translation {t:.3} mm is implausibly small; if the file is in metres, write \"units\": \"m\""
            ));
        }
        if let Some(rep) = &r.rigidity
            && rep.correction > 1e-4
        {
            warnings.push(format!(
                "{where_}: rotation matrix was {:.1e} from orthonormal; projected onto SO(3), largest element change {:.1e}",
                rep.orthogonality_error, rep.correction
            ));
        }
    }
    Ok(TransformFile {
        path: path.to_path_buf(),
        records,
        warnings,
    })
}

const ROTATION_KEYS: [&str; 5] = ["rotvec", "quaternion_wxyz", "quaternion_xyzw", "euler", "vendor"];
const KNOWN_KEYS: [&str; 16] = [
    "parent",
    "child",
    "name",
    "units",
    "matrix",
    "translation",
    "rotvec",
    "quaternion_wxyz",
    "quaternion_xyzw",
    "euler",
    "vendor",
    "comment",
    "description",
    "source",
    "id",
    "covariance",
];

/// Largest length accepted from a file, mm (10 km: no robot cell is larger, and products and
/// squares of such lengths stay far from overflow).
pub const MAX_LENGTH_MM: f64 = 1e7;

/// Largest angle magnitude accepted from a file, rad (about 159 turns: larger values are not
/// angles anyone meant).
pub const MAX_ANGLE_RAD: f64 = 1e3;

/// Refuse a length (mm) outside ±[`MAX_LENGTH_MM`]; `shown` is the value as written, in `unit`.
pub fn check_length_mm(value_mm: f64, shown: f64, unit: LengthUnit) -> Result<(), InputError> {
    if value_mm.is_finite() && value_mm.abs() <= MAX_LENGTH_MM {
        return Ok(());
    }
    Err(InputError::new(format!(
        "{} {unit} is not a plausible length (at most 1e7 mm = 10 km in magnitude)",
        compact(shown)
    ))
    .help("check the number and its unit"))
}

/// Refuse an angle (rad) outside ±[`MAX_ANGLE_RAD`]; `shown` is the value as written.
pub fn check_angle_rad(value_rad: f64, shown: f64) -> Result<(), InputError> {
    if value_rad.is_finite() && value_rad.abs() <= MAX_ANGLE_RAD {
        return Ok(());
    }
    Err(InputError::new(format!(
        "{} is not a plausible angle (at most {MAX_ANGLE_RAD} rad in magnitude)",
        compact(shown)
    ))
    .help("check the number and its unit (radians or degrees)"))
}

/// A number for a message: exponent form when very large or small (`1e308`, not 309 digits).
fn compact(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e6).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Refuse a translation (in `unit`) with a component outside ±[`MAX_LENGTH_MM`].
fn check_translation(t: &Vector3<f64>, unit: LengthUnit) -> Result<(), InputError> {
    for (i, v) in t.iter().enumerate() {
        check_length_mm(v * unit.in_mm(), *v, unit).map_err(|e| e.item(format!("[{i}]")))?;
    }
    Ok(())
}

fn is_transform(v: &Value) -> bool {
    v.as_object()
        .is_some_and(|o| o.contains_key("matrix") || ROTATION_KEYS.iter().any(|k| o.contains_key(*k)))
}

fn records_of(root: &Value, options: &ReadOptions) -> Result<Vec<TransformRecord>, InputError> {
    match root {
        Value::Object(obj) if is_transform(root) => Ok(vec![parse_record(
            obj,
            String::new(),
            None,
            LengthUnit::default(),
            options,
        )?]),
        Value::Object(obj) => {
            let default_unit = match obj.get("units") {
                Some(u) => parse_unit(u).map_err(|e| e.item("units"))?,
                None => LengthUnit::default(),
            };
            if let Some(list) = obj.get("transforms") {
                return match list {
                    Value::Array(items) => items
                        .iter()
                        .enumerate()
                        .map(|(i, v)| {
                            let item = format!("transforms[{i}]");
                            let o = v.as_object().ok_or_else(|| {
                                InputError::new(format!("expected a transform object, found {}", document::kind(v)))
                                    .item(&item)
                            })?;
                            parse_record(o, item, None, default_unit, options)
                        })
                        .collect(),
                    Value::Object(map) => named_records(map, "transforms.", default_unit, options),
                    other => Err(InputError::new(format!(
                        "expected a list or map of transforms, found {}",
                        document::kind(other)
                    ))
                    .item("transforms")),
                };
            }
            named_records(obj, "", default_unit, options)
        }
        Value::Array(items) => items
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let item = format!("[{i}]");
                let o = v.as_object().ok_or_else(|| {
                    InputError::new(format!("expected a transform object, found {}", document::kind(v))).item(&item)
                })?;
                parse_record(o, item, None, LengthUnit::default(), options)
            })
            .collect(),
        other => Err(InputError::new(format!(
            "expected an object, found {}",
            document::kind(other)
        ))),
    }
}

/// Parse one transform object (a JSON/YAML value) the way a transform file's entry is parsed:
/// `item` names it in messages (a field path such as `pairs[3].base_from_flange`), `default_unit`
/// applies where the object has no `units` of its own.
pub fn parse_transform_value(
    value: &Value,
    item: &str,
    default_unit: LengthUnit,
    options: &ReadOptions,
) -> Result<TransformRecord, InputError> {
    let obj = value.as_object().ok_or_else(|| {
        InputError::new(format!("expected a transform object, found {}", document::kind(value))).item(item)
    })?;
    parse_record(obj, item.to_string(), None, default_unit, options)
}

fn named_records(
    map: &Map<String, Value>,
    prefix: &str,
    default_unit: LengthUnit,
    options: &ReadOptions,
) -> Result<Vec<TransformRecord>, InputError> {
    map.iter()
        .filter(|(_, v)| is_transform(v))
        .map(|(k, v)| {
            let o = v.as_object().expect("is_transform checked an object");
            parse_record(o, format!("{prefix}{k}"), Some(k.clone()), default_unit, options)
        })
        .collect()
}

fn parse_unit(v: &Value) -> Result<LengthUnit, InputError> {
    document::string(v)?.parse()
}

/// Frames implied by a name `a_from_b`.
fn frames_of_name(name: &str) -> Option<(String, String)> {
    let (a, b) = name.split_once("_from_")?;
    (!a.is_empty() && !b.is_empty()).then(|| (a.to_string(), b.to_string()))
}

fn parse_record(
    obj: &Map<String, Value>,
    item: String,
    key_name: Option<String>,
    default_unit: LengthUnit,
    options: &ReadOptions,
) -> Result<TransformRecord, InputError> {
    let at = |e: InputError| if item.is_empty() { e } else { e.item(&item) };
    parse_record_inner(obj, key_name, default_unit, options, item.clone()).map_err(at)
}

fn parse_record_inner(
    obj: &Map<String, Value>,
    key_name: Option<String>,
    default_unit: LengthUnit,
    options: &ReadOptions,
    item: String,
) -> Result<TransformRecord, InputError> {
    check_known_keys(obj)?;
    let (name, parent, child) = record_frames(obj, key_name)?;
    let unit = match obj.get("units") {
        Some(u) => parse_unit(u).map_err(|e| e.item("units"))?,
        None => default_unit,
    };
    let tol = options.rigid_tolerance;
    let given = given_parts(obj, tol)?;
    let (primary_key, format, rotation) = agreed_rotation(&given.rotations, tol)?;
    let translation = agreed_translation(&given.translations, unit, tol)?;
    if rotation.matrix().iter().any(|x| !x.is_finite()) {
        return Err(InputError::new("the rotation is not finite")
            .item(primary_key)
            .help("check the rotation's numbers"));
    }
    Ok(TransformRecord {
        item,
        name,
        parent,
        child,
        unit,
        se3: Se3::new(rotation, translation * unit.in_mm()),
        format,
        rigidity: given.rigidity,
    })
}

/// Refuses the first field (in the object's key order) that is not in [`KNOWN_KEYS`].
fn check_known_keys(obj: &Map<String, Value>) -> Result<(), InputError> {
    if let Some(k) = obj.keys().find(|k| !KNOWN_KEYS.contains(&k.as_str())) {
        return Err(InputError::new(format!("unknown field `{k}`"))
            .help(format!("a transform has the fields {}", KNOWN_KEYS.join(", "))));
    }
    Ok(())
}

/// The record's name (its `name` field, else the key it was found under), parent and child
/// (the `parent` and `child` fields, else the frames implied by a name `a_from_b`). Refuses a
/// non-string `name`, `parent` or `child` (checked in that order), and a given parent or child
/// that disagrees with the name.
#[allow(clippy::type_complexity)]
fn record_frames(
    obj: &Map<String, Value>,
    key_name: Option<String>,
) -> Result<(Option<String>, Option<String>, Option<String>), InputError> {
    let text = |key: &str| -> Result<Option<String>, InputError> {
        obj.get(key)
            .map(|v| document::string(v).map(str::to_string).map_err(|e| e.item(key)))
            .transpose()
    };
    let name = match text("name")? {
        Some(n) => Some(n),
        None => key_name,
    };
    let (mut parent, mut child) = (text("parent")?, text("child")?);
    if let Some((a, b)) = name.as_deref().and_then(frames_of_name) {
        for (given, implied, field) in [(&parent, &a, "parent"), (&child, &b, "child")] {
            if let Some(g) = given
                && g != implied
            {
                return Err(InputError::new(format!(
                    "the name `{}` says {field} `{implied}` but the `{field}` field says `{g}`",
                    name.as_deref().unwrap_or_default()
                ))
                .help("make them agree, or name the transform without `_from_`"));
            }
        }
        parent.get_or_insert(a);
        child.get_or_insert(b);
    }
    Ok((name, parent, child))
}

/// Every rotation and translation a transform object gives, with the field it came from, in
/// field order (matrix, translation, rotvec, quaternions, euler, vendor), and the matrix's
/// rigidity report.
struct GivenParts {
    /// `(field, format, rotation)`.
    rotations: Vec<(&'static str, RotationFormat, Rotation3<f64>)>,
    /// `(field, translation)` in the record's unit.
    translations: Vec<(&'static str, Vector3<f64>)>,
    /// The rigidity report of a `matrix`, if given.
    rigidity: Option<RigidityReport>,
}

/// Parses every rotation and translation field of the object (see [`GivenParts`]), rotations
/// made exact within `tol`. Refuses the first malformed field, in that order, naming it.
fn given_parts(obj: &Map<String, Value>, tol: f64) -> Result<GivenParts, InputError> {
    let mut given = GivenParts {
        rotations: Vec::new(),
        translations: Vec::new(),
        rigidity: None,
    };
    if let Some(m) = obj.get("matrix") {
        parse_matrix_field(m, tol, &mut given)?;
    }
    if let Some(t) = obj.get("translation") {
        let v = document::numbers(t, 3).map_err(|e| e.item("translation"))?;
        given.translations.push(("translation", Vector3::new(v[0], v[1], v[2])));
    }
    if let Some(v) = obj.get("rotvec") {
        let w = document::numbers(v, 3).map_err(|e| e.item("rotvec"))?;
        let w_norm = Vector3::new(w[0], w[1], w[2]).norm();
        check_angle_rad(w_norm, w_norm).map_err(|e| e.item("rotvec"))?;
        given.rotations.push((
            "rotvec",
            RotationFormat::Rotvec,
            so3::exp(&Vector3::new(w[0], w[1], w[2])),
        ));
    }
    for order in [QuaternionOrder::Wxyz, QuaternionOrder::Xyzw] {
        let key = order.field_name();
        if let Some(v) = obj.get(key) {
            let q = document::numbers(v, 4).map_err(|e| e.item(key))?;
            let wxyz = quaternion::unit_wxyz_checked([q[0], q[1], q[2], q[3]], order, tol).map_err(|e| e.item(key))?;
            given.rotations.push((
                key,
                RotationFormat::Quaternion(order),
                quaternion::rotation_from_wxyz(wxyz),
            ));
        }
    }
    if let Some(v) = obj.get("euler") {
        let (format, r) = parse_euler(v).map_err(|e| e.item("euler"))?;
        given.rotations.push(("euler", format, r));
    }
    if let Some(v) = obj.get("vendor") {
        let (format, r, t) = parse_vendor(v, tol).map_err(|e| e.item("vendor"))?;
        given.rotations.push(("vendor", format, r));
        if let Some(t) = t {
            given.translations.push(("vendor", t));
        }
    }
    Ok(given)
}

/// Adds the `matrix` field's rotation (4×4 or 3×3, made exact within `tol`), its translation
/// (4×4 only) and its rigidity report to `given`. Refuses ragged rows, a 3×4 matrix, any other
/// shape, and what the rigidity check refuses, all on `matrix`.
fn parse_matrix_field(m: &Value, tol: f64, given: &mut GivenParts) -> Result<(), InputError> {
    let rows = document::matrix_rows(m).map_err(|e| e.item("matrix"))?;
    let shape = (rows.len(), rows.first().map_or(0, Vec::len));
    if rows.iter().any(|r| r.len() != shape.1) {
        return Err(InputError::new("rows of different lengths").item("matrix"));
    }
    match shape {
        (4, 4) => {
            let mm = Matrix4::from_fn(|r, c| rows[r][c]);
            let (se3, report) = rigid_from_matrix(&mm, tol).map_err(|e| e.item("matrix"))?;
            given.rotations.push(("matrix", RotationFormat::Matrix, se3.rotation));
            given.translations.push(("matrix", se3.translation));
            given.rigidity = Some(report);
        }
        (3, 3) => {
            let (r, report) =
                project_to_rotation(&Matrix3::from_fn(|r, c| rows[r][c]), tol).map_err(|e| e.item("matrix"))?;
            given.rotations.push(("matrix", RotationFormat::Matrix, r));
            given.rigidity = Some(report);
        }
        (3, 4) => {
            return Err(InputError::new("a 3×4 matrix is not a homogeneous transform")
                .item("matrix")
                .help("add the row [0, 0, 0, 1] to make it 4×4"));
        }
        (r, c) => {
            return Err(InputError::new(format!(
                "expected a 4×4 matrix (or 3×3 with `translation`), found {r}×{c}"
            ))
            .item("matrix"));
        }
    }
    Ok(())
}

/// The first given rotation with its field and format. Refuses no rotation, and any other
/// rotation more than `tol` rad from the first.
fn agreed_rotation(
    rotations: &[(&'static str, RotationFormat, Rotation3<f64>)],
    tol: f64,
) -> Result<(&'static str, RotationFormat, Rotation3<f64>), InputError> {
    let Some(&(primary_key, format, rotation)) = rotations.first() else {
        return Err(InputError::new("no rotation").help(
            "give a 4×4 `matrix`, or `translation` with one of matrix (3×3), rotvec, quaternion_wxyz, quaternion_xyzw, euler, vendor",
        ));
    };
    for (key, _, r) in &rotations[1..] {
        let apart = so3::angle_between(&rotation, r);
        if apart > tol {
            return Err(InputError::new(format!(
                "`{key}` and `{primary_key}` describe rotations {:.4}° apart",
                apart.to_degrees()
            ))
            .help("give the rotation once, or make the representations agree (check the quaternion order and the angle unit)"));
        }
    }
    Ok((primary_key, format, rotation))
}

/// The first given translation (in `unit`). Refuses, in this order, any translation that
/// fails [`check_translation`] (on its field), no translation, and any other translation
/// farther than `tol·max(|t|, 1)` from the first.
fn agreed_translation(
    translations: &[(&'static str, Vector3<f64>)],
    unit: LengthUnit,
    tol: f64,
) -> Result<Vector3<f64>, InputError> {
    for (key, t) in translations {
        check_translation(t, unit).map_err(|e| e.item(*key))?;
    }
    let Some(&(t_key, translation)) = translations.first() else {
        return Err(InputError::new("no translation")
            .help("give `translation: [x, y, z]` (write [0, 0, 0] for a pure rotation) or a 4×4 `matrix`"));
    };
    for (key, t) in &translations[1..] {
        let d = (t - translation).norm();
        if d > tol * translation.norm().max(1.0) {
            return Err(
                InputError::new(format!("`{key}` and `{t_key}` give translations {d:.4} {unit} apart"))
                    .help("give the translation once, or make them agree"),
            );
        }
    }
    Ok(translation)
}

fn parse_euler(v: &Value) -> Result<(RotationFormat, Rotation3<f64>), InputError> {
    let o = v.as_object().ok_or_else(|| {
        InputError::new(format!(
            "expected an object {{sequence, angles_deg}}, found {}",
            document::kind(v)
        ))
    })?;
    if let Some(k) = o
        .keys()
        .find(|k| !["sequence", "angles_deg", "angles_rad"].contains(&k.as_str()))
    {
        return Err(InputError::new(format!("unknown field `{k}`"))
            .help("euler has `sequence` and `angles_deg` (or `angles_rad`)"));
    }
    let seq: EulerSequence = document::string(o.get("sequence").ok_or_else(|| {
        InputError::new("missing `sequence`")
            .help("for example \"sequence\": \"xyz\" (extrinsic) or \"ZYX\" (intrinsic)")
    })?)
    .map_err(|e| e.item("sequence"))?
    .parse()
    .map_err(|e: InputError| e.item("sequence"))?;
    let angles = match (o.get("angles_deg"), o.get("angles_rad")) {
        (Some(d), None) => document::numbers(d, 3)
            .map_err(|e| e.item("angles_deg"))?
            .iter()
            .map(|a| a.to_radians())
            .collect(),
        (None, Some(r)) => document::numbers(r, 3).map_err(|e| e.item("angles_rad"))?,
        (Some(_), Some(_)) => return Err(InputError::new("give `angles_deg` or `angles_rad`, not both")),
        (None, None) => return Err(InputError::new("missing `angles_deg` (or `angles_rad`)")),
    };
    for (i, a) in angles.iter().enumerate() {
        check_angle_rad(*a, *a).map_err(|e| e.item(format!("angles[{i}]")))?;
    }
    Ok((
        RotationFormat::EulerDeg(seq),
        seq.to_rotation([angles[0], angles[1], angles[2]]),
    ))
}

type VendorParts = (RotationFormat, Rotation3<f64>, Option<Vector3<f64>>);

fn parse_vendor(v: &Value, tol: f64) -> Result<VendorParts, InputError> {
    let o = v.as_object().ok_or_else(|| {
        InputError::new(format!(
            "expected an object {{format, values}}, found {}",
            document::kind(v)
        ))
    })?;
    if let Some(k) = o.keys().find(|k| !["format", "values"].contains(&k.as_str())) {
        return Err(InputError::new(format!("unknown field `{k}`")).help("vendor has `format` and `values`"));
    }
    let format: VendorFormat =
        document::string(o.get("format").ok_or_else(|| {
            InputError::new("missing `format`").help("one of kuka, abb, fanuc, ur, yaskawa, staubli")
        })?)
        .map_err(|e| e.item("format"))?
        .parse()
        .map_err(|e: InputError| e.item("format"))?;
    let values = document::number_list(o.get("values").ok_or_else(|| InputError::new("missing `values`"))?)
        .map_err(|e| e.item("values"))?;
    let n = format.rotation_len();
    let (t, rot) = if values.len() == n + 3 {
        (Some(Vector3::new(values[0], values[1], values[2])), &values[3..])
    } else if values.len() == n {
        (None, &values[..])
    } else {
        return Err(InputError::new(format!(
            "{format} needs {} values ({}) or {n} rotation values, found {}",
            n + 3,
            format.value_names().join(", "),
            values.len()
        ))
        .item("values"));
    };
    let r = format.rotation_from_values(rot, tol).map_err(|e| e.item("values"))?;
    Ok((RotationFormat::Vendor(format), r, t))
}

impl TransformFile {
    /// The transform `parent_from_child` in this file, or the one named `name`.
    ///
    /// A record with no frame names is taken if it is the only one in the file (the caller's
    /// flag then says what it is). A record holding the inverse (`child_from_parent`) is refused
    /// with a hint rather than inverted silently.
    pub fn select(&self, parent: &str, child: &str, name: Option<&str>) -> Result<&TransformRecord, InputError> {
        let wanted = format!("{parent}_from_{child}");
        let err = |e: InputError| e.file(&self.path);
        let check = |r: &TransformRecord| -> Result<(), InputError> {
            match r.frames() {
                Some((p, c)) if (p, c) != (parent, child) => Err(err(InputError::new(match &r.name {
                    Some(n) if *n != format!("{p}_from_{c}") => {
                        format!("`{n}` is {p}_from_{c}, but {wanted} is needed")
                    }
                    _ => format!("the transform is {p}_from_{c}, but {wanted} is needed"),
                })
                .help(if (p, c) == (child, parent) {
                    "it is the inverse of what is needed: invert it (`handeye invert`) or pass the right file"
                        .to_string()
                } else {
                    format!("pass a file holding {wanted}")
                }))),
                _ => Ok(()),
            }
        };
        if let Some(n) = name {
            let r = self
                .records
                .iter()
                .find(|r| r.name.as_deref() == Some(n))
                .ok_or_else(|| {
                    err(InputError::new(format!("no transform named `{n}`"))
                        .help(format!("the file holds {}", self.labels())))
                })?;
            check(r)?;
            return Ok(r);
        }
        let matching: Vec<&TransformRecord> = self
            .records
            .iter()
            .filter(|r| r.frames() == Some((parent, child)))
            .collect();
        match matching.len() {
            1 => return Ok(matching[0]),
            0 => {}
            _ => {
                return Err(err(InputError::new(format!(
                    "{} transforms are {wanted}",
                    matching.len()
                ))
                .help(format!("choose one with FILE#name; the file holds {}", self.labels()))));
            }
        }
        if self.records.len() == 1 {
            check(&self.records[0])?;
            return Ok(&self.records[0]);
        }
        Err(err(InputError::new(format!("no transform {wanted} in the file")).help(
            format!("the file holds {}; choose one with FILE#name", self.labels()),
        )))
    }

    /// The only transform of the file, or the one named `name`.
    pub fn only(&self, name: Option<&str>) -> Result<&TransformRecord, InputError> {
        if let Some(n) = name {
            return self
                .records
                .iter()
                .find(|r| r.name.as_deref() == Some(n))
                .ok_or_else(|| {
                    InputError::new(format!("no transform named `{n}`"))
                        .file(&self.path)
                        .help(format!("the file holds {}", self.labels()))
                });
        }
        match self.records.as_slice() {
            [one] => Ok(one),
            _ => Err(
                InputError::new(format!("the file holds {} transforms", self.records.len()))
                    .file(&self.path)
                    .help(format!("choose one with FILE#name: {}", self.labels())),
            ),
        }
    }

    fn labels(&self) -> String {
        self.records
            .iter()
            .map(|r| format!("`{}`", r.label()))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The output record of an input transform (its file's unit, format and rigidity); here, beside
/// [`TransformRecord`], so that the output types do not depend on the reader.
impl crate::io::output::InputOut {
    /// The input `name` read from `file` as `record`.
    pub fn new(name: &str, file: &str, record: &TransformRecord) -> Self {
        Self {
            name: name.to_string(),
            file: file.to_string(),
            units: record.unit,
            rotation_format: record.format.to_string(),
            rigidity: record.rigidity.map(|r| crate::io::output::RigidityOut {
                orthogonality_error: r.orthogonality_error,
                determinant: r.determinant,
                correction: r.correction,
            }),
        }
    }
}

/// The canonical JSON object of a transform (translation given in millimetres, written in
/// `unit`): the serialization of [`TransformOut`] without a covariance — `parent`, `child`,
/// `units`, `matrix` (4×4 row-major), `rotvec` (rad), `translation`, `quaternion_wxyz` (w ≥ 0),
/// `covariance` (`null`); `parent` and `child` are left out when not given. Fails on a
/// non-finite value rather than writing `null`.
pub fn transform_to_json(
    parent: Option<&str>,
    child: Option<&str>,
    se3_mm: &Se3,
    unit: LengthUnit,
) -> Result<Value, Error> {
    let t = TransformOut::new(parent.unwrap_or_default(), child.unwrap_or_default(), se3_mm, unit)?;
    let Value::Object(mut obj) = serde_json::to_value(t).expect("a transform serializes") else {
        unreachable!("a transform serializes to an object")
    };
    for (key, given) in [("parent", parent), ("child", child)] {
        if given.is_none() {
            obj.shift_remove(key);
        }
    }
    Ok(Value::Object(obj))
}

/// A transform object in a chosen rotation format (readable back as a transform file):
/// `matrix` gives the 4×4 matrix; the others give `translation` plus `rotvec`,
/// `quaternion_*`, `euler: {sequence, angles_deg}` or `vendor: {format, values}` (position first).
pub fn transform_to_json_as(
    parent: Option<&str>,
    child: Option<&str>,
    se3_mm: &Se3,
    unit: LengthUnit,
    format: RotationFormat,
) -> Result<Value, Error> {
    let mut obj = match transform_to_json(parent, child, se3_mm, unit)? {
        Value::Object(o) => o,
        _ => unreachable!("transform_to_json returns an object"),
    };
    let translation = obj.shift_remove("translation").unwrap_or(Value::Null);
    obj.shift_remove("covariance");
    for k in ["matrix", "rotvec", "quaternion_wxyz"] {
        if format != RotationFormat::Matrix || k != "matrix" {
            obj.shift_remove(k);
        }
    }
    let values = format.values(&se3_mm.rotation);
    if values.iter().any(|v| !v.is_finite()) {
        return Err(Error::degenerate(
            "the transform",
            "it has a non-finite element; nothing is written",
        ));
    }
    let mut rotation = |key: &str, v: Value| {
        obj.insert("translation".into(), translation.clone());
        obj.insert(key.into(), v);
    };
    match format {
        RotationFormat::Matrix => {}
        RotationFormat::Rotvec => rotation("rotvec", json!(values)),
        RotationFormat::Quaternion(order) => rotation(order.field_name(), json!(values)),
        RotationFormat::EulerDeg(seq) => rotation("euler", json!({"sequence": seq.name(), "angles_deg": values})),
        RotationFormat::Vendor(v) => {
            let t = se3_mm.translation / unit.in_mm();
            let mut all = vec![t.x, t.y, t.z];
            all.extend(values);
            obj.insert("vendor".into(), json!({"format": v.name(), "values": all}));
        }
    }
    Ok(Value::Object(obj))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn parse(text: &str) -> Result<TransformFile, InputError> {
        parse_transforms(text, Syntax::Json, Path::new("t.json"), &ReadOptions::default())
    }

    fn parse_yaml(text: &str) -> Result<TransformFile, InputError> {
        parse_transforms(text, Syntax::Yaml, Path::new("t.yaml"), &ReadOptions::default())
    }

    const EQ6: &str = r#"{"parent": "tracker", "child": "flange", "units": "mm",
        "matrix": [[0.1383, 0.9038, 0.4049, -262.9], [0.0412, -0.4138, 0.9094, -320.8],
                   [0.9895, -0.1091, -0.0945, 2351], [0, 0, 0, 1]]}"#;

    #[test]
    fn canonical_matrix_file() {
        let f = parse(EQ6).unwrap();
        let r = f.select("tracker", "flange", None).unwrap();
        assert_eq!(r.format, RotationFormat::Matrix);
        assert_relative_eq!(r.se3.translation, Vector3::new(-262.9, -320.8, 2351.0));
        assert!(r.rigidity.unwrap().orthogonality_error > 1e-5);
    }

    #[test]
    fn metres_are_converted_to_millimetres() {
        let f = parse(r#"{"units": "m", "translation": [0.1, -0.2, 0.78], "rotvec": [0, 0, 0]}"#).unwrap();
        assert_relative_eq!(
            f.records[0].se3.translation,
            Vector3::new(100.0, -200.0, 780.0),
            epsilon = 1e-12
        );
    }

    #[test]
    fn every_rotation_form_gives_the_same_transform() {
        let r = so3::exp(&Vector3::new(0.3, -0.5, 1.1));
        let q = quaternion::wxyz_from_rotation(&r);
        let w = so3::log(&r);
        let zyx = "ZYX"
            .parse::<EulerSequence>()
            .unwrap()
            .from_rotation(&r)
            .map(f64::to_degrees);
        let kuka = VendorFormat::Kuka.values_from_rotation(&r);
        let forms = [
            format!(
                r#"{{"translation": [1, 2, 3], "quaternion_wxyz": [{}, {}, {}, {}]}}"#,
                q[0], q[1], q[2], q[3]
            ),
            format!(
                r#"{{"translation": [1, 2, 3], "quaternion_xyzw": [{}, {}, {}, {}]}}"#,
                q[1], q[2], q[3], q[0]
            ),
            format!(r#"{{"translation": [1, 2, 3], "rotvec": [{}, {}, {}]}}"#, w.x, w.y, w.z),
            format!(
                r#"{{"translation": [1, 2, 3], "euler": {{"sequence": "ZYX", "angles_deg": [{}, {}, {}]}}}}"#,
                zyx[0], zyx[1], zyx[2]
            ),
            format!(
                r#"{{"vendor": {{"format": "kuka", "values": [1, 2, 3, {}, {}, {}]}}}}"#,
                kuka[0], kuka[1], kuka[2]
            ),
        ];
        for text in &forms {
            let rec = &parse(text).unwrap().records[0];
            assert!(so3::angle_between(&rec.se3.rotation, &r) < 1e-12, "{text}");
            assert_relative_eq!(rec.se3.translation, Vector3::new(1.0, 2.0, 3.0));
        }
    }

    #[test]
    fn named_map_and_list_forms() {
        let f = parse(
            r#"{"units": "m", "tracker_from_world": {"translation": [0, 0, 1], "rotvec": [0, 0, 0]},
                "camera_from_board": {"translation": [0, 0, 0.78], "rotvec": [0, 0, 0]},
                "note": "ignored: not a transform"}"#,
        )
        .unwrap();
        assert_eq!(f.records.len(), 2);
        let r = f.select("camera", "board", None).unwrap();
        assert_relative_eq!(r.se3.translation.z, 780.0);
        let f = parse(
            r#"{"transforms": [{"name": "a", "translation": [0,0,5], "rotvec": [0,0,0]},
                                         {"name": "b", "translation": [0,0,6], "rotvec": [0,0,0]}]}"#,
        )
        .unwrap();
        assert_eq!(f.only(Some("b")).unwrap().se3.translation.z, 6.0);
        assert!(f.only(None).unwrap_err().help.unwrap().contains("FILE#name"));
    }

    #[test]
    fn yaml_with_opencv_header() {
        let f =
            parse_yaml("%YAML:1.0\n---\nparent: camera\nchild: board\ntranslation: [1, 2, 3]\nrotvec: [0, 0, 0.5]\n")
                .unwrap();
        assert_eq!(f.records[0].frames(), Some(("camera", "board")));
    }

    #[test]
    fn inverse_is_refused_with_a_hint() {
        let f =
            parse(r#"{"parent": "flange", "child": "tracker", "translation": [0,0,9], "rotvec": [0,0,0]}"#).unwrap();
        let e = f.select("tracker", "flange", None).unwrap_err();
        assert!(e.message.contains("flange_from_tracker"), "{e}");
        assert!(e.help.unwrap().contains("inverse"));
    }

    #[test]
    fn errors_name_the_field() {
        let cases = [
            (r#"{"matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0]]}"#, "matrix", "3×4"),
            (
                r#"{"matrix": [[1,0,0,0],[0,1,0,0],[0,0,-1,0],[0,0,0,1]]}"#,
                "matrix",
                "reflection",
            ),
            (
                r#"{"translation": [1, 2], "rotvec": [0,0,0]}"#,
                "translation",
                "expected 3 numbers",
            ),
            (
                r#"{"translation": [1, 2, "x"], "rotvec": [0,0,0]}"#,
                "translation[2]",
                "finite number",
            ),
            (r#"{"rotvec": [0,0,0]}"#, "", "no translation"),
            (
                r#"{"translation": [1,2,3], "rotvec": [0,0,0], "units": "cm"}"#,
                "units",
                "unknown length unit",
            ),
            (
                r#"{"translation": [1,2,3], "rotvecs": [0,0,0], "rotvec": [0,0,0]}"#,
                "",
                "unknown field `rotvecs`",
            ),
            (
                r#"{"translation": [1,2,3], "euler": {"sequence": "xYz", "angles_deg": [0,0,0]}}"#,
                "euler.sequence",
                "unknown Euler",
            ),
            (
                r#"{"translation": [1,2,3], "vendor": {"format": "kuka", "values": [1,2]}}"#,
                "vendor.values",
                "kuka needs 6",
            ),
            (
                r#"{"translation": [1,2,3], "quaternion_wxyz": [1, 0, 0, 0.2]}"#,
                "quaternion_wxyz",
                "norm",
            ),
            (
                r#"{"translation": [1,2,3], "rotvec": [0,0,0], "quaternion_wxyz": [0, 1, 0, 0]}"#,
                "",
                "180.0000° apart",
            ),
            (
                r#"{"name": "a_from_b", "parent": "c", "translation": [1,2,3], "rotvec": [0,0,0]}"#,
                "",
                "says parent",
            ),
        ];
        for (text, item, msg) in cases {
            let e = parse(text).unwrap_err();
            assert_eq!(e.item.as_deref().unwrap_or(""), item, "{text}: {e}");
            assert!(e.message.contains(msg), "{text}: {e}");
            assert_eq!(e.file.as_deref(), Some(Path::new("t.json")));
        }
    }

    #[test]
    fn written_json_reads_back_exactly() {
        let se3 = Se3::from_rotvec_translation(&Vector3::new(0.2, 0.1, -2.0), &Vector3::new(-72.9, -151.2, 124.0));
        for unit in [LengthUnit::Millimetre, LengthUnit::Metre] {
            let v = transform_to_json(Some("flange"), Some("camera"), &se3, unit).unwrap();
            let f = parse(&v.to_string()).unwrap();
            let r = f.select("flange", "camera", None).unwrap();
            assert!(so3::angle_between(&r.se3.rotation, &se3.rotation) < 1e-15);
            assert_relative_eq!(r.se3.translation, se3.translation, epsilon = 1e-12);
            assert_eq!(r.unit, unit);
        }
    }

    #[test]
    fn every_output_format_reads_back() {
        let se3 = Se3::from_rotvec_translation(&Vector3::new(-0.7, 0.1, 2.2), &Vector3::new(512.0, -33.0, 880.0));
        for f in [
            "matrix",
            "rotvec",
            "quaternion_xyzw",
            "euler:zxz",
            "euler:ZYX",
            "kuka",
            "abb",
            "fanuc",
            "ur",
            "staubli",
        ] {
            let format: RotationFormat = f.parse().unwrap();
            let v = transform_to_json_as(Some("base"), Some("flange"), &se3, LengthUnit::Metre, format).unwrap();
            let r = parse(&v.to_string()).unwrap().records[0].clone();
            assert_eq!(r.format, format, "{v}");
            assert!(so3::angle_between(&r.se3.rotation, &se3.rotation) < 1e-13, "{f}");
            assert_relative_eq!(r.se3.translation, se3.translation, epsilon = 1e-9);
        }
    }

    #[test]
    fn unit_that_looks_wrong_is_warned() {
        let f = parse(r#"{"units": "mm", "translation": [0.1, 0.2, 0.78], "rotvec": [0,0,0]}"#).unwrap();
        assert!(f.warnings[0].contains("units\": \"m"), "{:?}", f.warnings);
        let f = parse(r#"{"units": "m", "translation": [-262.9, -320.8, 2351], "rotvec": [0,0,0]}"#).unwrap();
        assert!(f.warnings[0].contains("implausible"), "{:?}", f.warnings);
    }

    #[test]
    fn huge_rotations_and_translations_are_refused_naming_the_field() {
        let cases = [
            (r#"{"translation": [0, 0, 0], "rotvec": [1e308, 0, 0]}"#, "rotvec"),
            (
                r#"{"translation": [1.7e308, 0, 0], "rotvec": [0, 0, 0]}"#,
                "translation",
            ),
            (
                r#"{"units": "m", "translation": [0, -2e4, 0], "rotvec": [0, 0, 0]}"#,
                "translation",
            ),
            (
                r#"{"matrix": [[1,0,0,-1.7e308],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}"#,
                "matrix",
            ),
            (
                r#"{"translation": [0, 0, 0], "euler": {"sequence": "xyz", "angles_deg": [0, 1e300, 0]}}"#,
                "euler",
            ),
            (
                r#"{"a_from_b": {"translation": [0, 0, 0], "rotvec": [0, 0, -1e308]}}"#,
                "a_from_b",
            ),
        ];
        for (text, field) in cases {
            let e = parse(text).unwrap_err();
            assert!(e.item.as_deref().is_some_and(|i| i.starts_with(field)), "{text}: {e}");
            assert!(e.to_string().contains("plausible"), "{e}");
            assert_eq!(e.file.as_deref(), Some(Path::new("t.json")));
        }
        // The largest plausible values are still read.
        let f = parse(r#"{"translation": [1e7, -1e7, 0], "rotvec": [0, 0, 999]}"#).unwrap();
        assert_eq!(f.records[0].se3.translation.x, 1e7);
    }

    #[test]
    fn selector_splitting() {
        assert_eq!(
            split_selector("no/such/file.json#flange"),
            (PathBuf::from("no/such/file.json"), Some("flange".into()))
        );
        assert_eq!(split_selector("plain.json"), (PathBuf::from("plain.json"), None));
    }
}
