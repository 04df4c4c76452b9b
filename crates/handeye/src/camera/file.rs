//! Camera files: OpenCV FileStorage YAML, ROS `camera_info` YAML, JSON (read and write), and
//! ViSP's camera XML (read).
//!
//! * **OpenCV** (what `cv2.FileStorage` writes and reads): `image_width`, `image_height`,
//!   `camera_matrix` and `distortion_coefficients` as `!!opencv-matrix` (`rows`, `cols`,
//!   `dt: d`, `data`), `avg_reprojection_error`, and for a fisheye camera `distortion_model:
//!   equidistant` (OpenCV ignores it). Written by our own emitter, byte for byte as
//!   OpenCV 5.1 formats it (numbers as `%.17g`, integers as `0.`, lines wrapped at 71 columns)
//!   except the header: we write `%YAML:1.0`, which every OpenCV version reads (5.x writes
//!   `%YAML 1.2`, which OpenCV 4 does not). Both headers, and none, are read.
//! * **ROS** (`camera_calibration_parsers`): `image_width`, `image_height`, `camera_name`,
//!   `camera_matrix`/`distortion_coefficients`/`rectification_matrix`/`projection_matrix` as
//!   `{rows, cols, data}`, `distortion_model` (`plumb_bob`, `rational_polynomial` or
//!   `equidistant`, OpenCV's fisheye model). A
//!   `sensor_msgs/CameraInfo` dump (`width`, `height`, `K`/`k`, `D`/`d`) is read too.
//! * **JSON**: `{"image_width", "image_height", "camera_matrix": [[…], […], […]],
//!   "distortion_model", "dist_coeffs": […], "rms_px"}`, the same fields `handeye intrinsics
//!   --json` prints, so its output is a camera file.
//! * **ViSP** (`vpXmlParserCamera`): `<camera>` with `<image_width>`, `<image_height>` and a
//!   `<model>` of `<type>` `perspectiveProjWithDistortion` (px, py, u0, v0, kud: `kud` is
//!   OpenCV's `k1`) or `perspectiveProjWithoutDistortion` (px, py, u0, v0); the model with
//!   distortion is preferred when both are present. `kdu` (the inverse mapping) is not used.
//!
//! Four coefficients without a `distortion_model` are refused: they fit both OpenCV's pinhole
//! `k1 k2 p1 p2` and its fisheye `k1 k2 k3 k4`.
//!
//! The format for users: `docs/formats.md#camera-files`.

use std::path::Path;

use serde_json::{Value, json};

use crate::camera::{CameraModel, DistortionModel};
use crate::error::{Error, InputError};
use crate::io::document::{self, Syntax};

/// The format of a camera file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CameraFormat {
    /// OpenCV FileStorage YAML.
    OpenCv,
    /// ROS `camera_info` YAML (or a CameraInfo message dump).
    Ros,
    /// Our JSON.
    Json,
    /// ViSP camera XML (read only).
    Visp,
}

impl CameraFormat {
    /// The name used on the command line (`opencv`, `ros`, `json`, `visp`).
    pub fn name(self) -> &'static str {
        match self {
            CameraFormat::OpenCv => "opencv",
            CameraFormat::Ros => "ros",
            CameraFormat::Json => "json",
            CameraFormat::Visp => "visp",
        }
    }
}

impl std::str::FromStr for CameraFormat {
    type Err = InputError;
    fn from_str(s: &str) -> Result<Self, InputError> {
        match s.to_ascii_lowercase().as_str() {
            "opencv" => Ok(CameraFormat::OpenCv),
            "ros" => Ok(CameraFormat::Ros),
            "json" => Ok(CameraFormat::Json),
            "visp" => Ok(CameraFormat::Visp),
            _ => Err(InputError::new(format!("unknown camera file format `{s}`")).help("write opencv, ros or json")),
        }
    }
}

/// A camera read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraFile {
    /// The camera.
    pub camera: CameraModel,
    /// The RMS reprojection error the file states, px.
    pub rms_px: Option<f64>,
    /// The format it was in.
    pub format: CameraFormat,
}

/// Read a camera file of any supported format (recognized by content).
pub fn read_camera_file(path: &Path) -> Result<CameraFile, InputError> {
    let text = document::read_text(path)?;
    parse_camera(&text, path).map_err(|e| e.file(path))
}

/// Parse the text of a camera file; `path` is used to choose JSON or YAML and in messages.
pub fn parse_camera(text: &str, path: &Path) -> Result<CameraFile, InputError> {
    if text.trim_start().starts_with('<') {
        return parse_visp(text);
    }
    let syntax = Syntax::of(path, text);
    let v = document::parse(text, syntax, path)?;
    if !v.is_object() {
        return Err(InputError::new("a camera file must be a mapping of fields"));
    }
    if syntax == Syntax::Json {
        check_json_fields(&v)?;
    }
    fn find<'v>(v: &'v Value, names: &[&'static str]) -> Option<(&'static str, &'v Value)> {
        names.iter().find_map(|n| v.get(*n).map(|x| (*n, x)))
    }
    let field = |names: &[&'static str]| find(&v, names);
    let help = "a camera file needs camera_matrix (or K) and distortion_coefficients (or D); see docs/formats.md, \"Camera files\"";
    let (k_name, k_value) = field(&["camera_matrix", "K", "k", "cameraMatrix"])
        .ok_or_else(|| InputError::new("no camera matrix").item("camera_matrix").help(help))?;
    let k = matrix(k_value, 3, 3).map_err(|e| e.item(k_name))?;
    let (d, d_name) = match field(&["distortion_coefficients", "dist_coeffs", "D", "d", "distCoeffs"]) {
        Some((name, value)) => (flat(value).map_err(|e| e.item(name))?, name),
        None => {
            return Err(InputError::new("no distortion coefficients")
                .item("distortion_coefficients")
                .help("give distortion_coefficients (an empty list or zeros for a camera without distortion)"));
        }
    };
    if k[1] != 0.0 || k[3] != 0.0 || k[6] != 0.0 || k[7] != 0.0 || k[8] != 1.0 {
        return Err(InputError::new(format!(
            "the camera matrix must be [fx 0 cx; 0 fy cy; 0 0 1], got [{} {} {}; {} {} {}; {} {} {}]",
            k[0], k[1], k[2], k[3], k[4], k[5], k[6], k[7], k[8]
        ))
        .item(k_name)
        .help("skew is not supported; check that the matrix is row-major"));
    }
    let named = field(&["distortion_model"]).and_then(|(_, x)| x.as_str());
    let mut camera = camera_with_model(CameraModel::pinhole(k[0], k[4], k[2], k[5]), &d, named).map_err(|e| {
        let item = if e.item.as_deref() == Some("distortion_model") {
            "distortion_model"
        } else {
            d_name
        };
        e.item(item)
    })?;
    let size = |names: &[&'static str]| -> Result<Option<u32>, InputError> {
        match field(names) {
            None => Ok(None),
            Some((n, x)) => match x.as_u64() {
                Some(s) if s > 0 && s < 1 << 20 => Ok(Some(s as u32)),
                _ => Err(InputError::new(format!("expected a positive whole number of pixels, found {x}")).item(n)),
            },
        }
    };
    let w = size(&["image_width", "width"])?;
    let h = size(&["image_height", "height"])?;
    camera.image_size = match (w, h, v.get("image_size")) {
        (Some(w), Some(h), _) => Some((w, h)),
        (None, None, Some(s)) if !s.is_null() => Some(image_size_pair(s).map_err(|e| e.item("image_size"))?),
        (None, None, _) => None,
        (Some(_), None, _) => {
            return Err(InputError::new("the image width is given without the image height")
                .item("image_height")
                .help("give both image_width and image_height (pixels), or neither"));
        }
        (None, Some(_), _) => {
            return Err(InputError::new("the image height is given without the image width")
                .item("image_width")
                .help("give both image_width and image_height (pixels), or neither"));
        }
    };
    camera.validate()?;
    let rms_px = field(&["avg_reprojection_error", "rms_px", "rms"]).and_then(|(_, x)| x.as_f64());
    let format = if k_value.is_array() {
        if k_name == "camera_matrix" {
            CameraFormat::Json
        } else {
            CameraFormat::Ros
        }
    } else if k_value.get("dt").is_some() && v.get("camera_name").is_none() {
        // An `!!opencv-matrix`; ours names a fisheye model with `distortion_model`.
        CameraFormat::OpenCv
    } else if v.get("distortion_model").is_some() || v.get("camera_name").is_some() {
        CameraFormat::Ros
    } else {
        CameraFormat::OpenCv
    };
    Ok(CameraFile { camera, rms_px, format })
}

/// The camera with coefficients `d` under the model the file names (`distortion_model`), or the
/// one their count implies. Four coefficients without a name are refused: OpenCV's pinhole
/// model accepts 4 (`k1 k2 p1 p2`) and its fisheye model has 4 (`k1 k2 k3 k4`).
fn camera_with_model(camera: CameraModel, d: &[f64], named: Option<&str>) -> Result<CameraModel, InputError> {
    let Some(name) = named else {
        if d.len() == 4 {
            return Err(InputError::new(
                "4 distortion coefficients and no distortion_model: they can be OpenCV's pinhole k1 k2 p1 p2 or its fisheye k1 k2 k3 k4",
            )
            .help("add `distortion_model: equidistant` for a fisheye (cv::fisheye) camera, or `distortion_model: plumb_bob` for a pinhole one"));
        }
        return camera.with_distortion(d);
    };
    let Some(model) = DistortionModel::from_name(name) else {
        return Err(InputError::new(format!("distortion model `{name}` is not supported"))
            .item("distortion_model")
            .help("plumb_bob (k1 k2 p1 p2 k3), rational_polynomial (k1 … k6), thin_prism (… s1 … s4), tilted (… tau_x tau_y) and equidistant (fisheye k1 … k4) are"));
    };
    let mismatch = || {
        InputError::new(format!(
            "distortion model `{name}` does not match the {} coefficients given",
            d.len()
        ))
        .item("distortion_model")
    };
    if model == DistortionModel::Fisheye {
        return match d {
            [k1, k2, k3, k4] => Ok(camera.with_fisheye([*k1, *k2, *k3, *k4])),
            _ if d.iter().all(|x| *x == 0.0) && d.len() <= 4 => Ok(camera.with_fisheye([0.0; 4])),
            _ => Err(mismatch().help("the fisheye model has 4 coefficients, k1 k2 k3 k4")),
        };
    }
    let mut camera = camera.with_distortion(d)?;
    let implied = camera.model;
    if let Some(m) = named_pinhole_model(model, implied, d) {
        camera.model = m;
        return Ok(camera);
    }
    Err(mismatch().help(format!(
        "{} has {} coefficients, in OpenCV's order",
        model.name(),
        model.len()
    )))
}

/// The pinhole model of coefficients `d` named `named` whose count implies `implied`: the named
/// one where it has `d.len()` coefficients or they imply it (or they are all zero for
/// `plumb_bob`); the implied one for `rational_polynomial` with 12 or 14 (ROS passes `D` whole
/// to OpenCV, which uses them all). `None` where they disagree.
fn named_pinhole_model(named: DistortionModel, implied: DistortionModel, d: &[f64]) -> Option<DistortionModel> {
    let zero = d.iter().all(|x| *x == 0.0);
    if named == implied || named.len() == d.len() || (named == DistortionModel::Standard && zero) {
        Some(named)
    } else if named == DistortionModel::Rational && matches!(d.len(), 12 | 14) {
        Some(implied)
    } else {
        None
    }
}

/// The fields a JSON camera file may have: ours (what `camera_json` writes and `handeye
/// intrinsics --json` prints) and those of a `sensor_msgs/CameraInfo` message dump.
const JSON_FIELDS: [&str; 41] = [
    "image_width",
    "image_height",
    "image_size",
    "camera_matrix",
    "cameraMatrix",
    "distortion_model",
    "dist_coeffs",
    "distortion_coefficients",
    "distCoeffs",
    "rms_px",
    "rms",
    "avg_reprojection_error",
    "camera_name",
    "std_dev",
    "std_dev_model",
    "cross_validation",
    "per_view",
    "not_used",
    "iterations",
    "converged",
    "warnings",
    "comment",
    "source",
    "header",
    "width",
    "height",
    "K",
    "k",
    "D",
    "d",
    "R",
    "r",
    "P",
    "p",
    "binning_x",
    "binning_y",
    "roi",
    "rectification_matrix",
    "projection_matrix",
    "command",
    "version",
];

/// Refuse a field of a JSON camera file that is not in [`JSON_FIELDS`] (a misspelt field
/// would otherwise be ignored; YAML files carry many tool-specific fields and are not checked).
fn check_json_fields(v: &Value) -> Result<(), InputError> {
    let Some(obj) = v.as_object() else { return Ok(()) };
    match obj.keys().find(|k| !JSON_FIELDS.contains(&k.as_str())) {
        None => Ok(()),
        Some(k) => Err(InputError::new(format!("unknown field `{k}`")).item(k.as_str()).help(
            "a JSON camera file has image_width, image_height, camera_matrix, distortion_model, dist_coeffs \
             and rms_px (or the fields of a ROS CameraInfo message); check the spelling",
        )),
    }
}

/// `[width, height]` in pixels, each a whole number between 1 and 2²⁰.
fn image_size_pair(v: &Value) -> Result<(u32, u32), InputError> {
    let wh = document::numbers(v, 2)?;
    match wh
        .iter()
        .all(|x| x.fract() == 0.0 && *x >= 1.0 && *x < (1u32 << 20) as f64)
    {
        true => Ok((wh[0] as u32, wh[1] as u32)),
        false => Err(InputError::new(format!(
            "expected [width, height] as positive whole numbers of pixels, found [{}, {}]",
            wh[0], wh[1]
        ))),
    }
}

/// A matrix given as `{rows, cols, data}` (OpenCV, ROS), a list of rows, or a flat list.
fn matrix(v: &Value, rows: usize, cols: usize) -> Result<Vec<f64>, InputError> {
    let data = if v.get("data").is_some() {
        let r = v.get("rows").and_then(Value::as_u64);
        let c = v.get("cols").and_then(Value::as_u64);
        if (r, c) != (Some(rows as u64), Some(cols as u64)) {
            return Err(InputError::new(format!(
                "expected a {rows}×{cols} matrix, found rows {:?}, cols {:?}",
                r, c
            )));
        }
        if let Some(dt) = v.get("dt").and_then(Value::as_str)
            && !matches!(dt, "d" | "f")
        {
            return Err(InputError::new(format!("matrix type `dt: {dt}` is not a floating-point matrix")).item("dt"));
        }
        document::number_list(&v["data"]).map_err(|e| e.item("data"))?
    } else if v.as_array().is_some_and(|a| a.first().is_some_and(Value::is_array)) {
        document::matrix_rows(v)?.concat()
    } else {
        document::number_list(v)?
    };
    if data.len() != rows * cols {
        return Err(InputError::new(format!(
            "expected {} numbers, found {}",
            rows * cols,
            data.len()
        )));
    }
    Ok(data)
}

/// Distortion coefficients: `{rows, cols, data}` (1×n or n×1) or a list.
fn flat(v: &Value) -> Result<Vec<f64>, InputError> {
    if v.get("data").is_some() {
        let data = document::number_list(&v["data"]).map_err(|e| e.item("data"))?;
        let r = v.get("rows").and_then(Value::as_u64).unwrap_or(1) as usize;
        let c = v.get("cols").and_then(Value::as_u64).unwrap_or(data.len() as u64) as usize;
        if r * c != data.len() || (r != 1 && c != 1) {
            return Err(InputError::new(format!(
                "expected a 1×n list of coefficients, found {r}×{c} with {} numbers",
                data.len()
            )));
        }
        Ok(data)
    } else if v.is_null() {
        Ok(Vec::new())
    } else {
        document::number_list(v)
    }
}

/// The text between `<tag>` and `</tag>` in `xml`, after `from`.
fn xml_tag<'a>(xml: &'a str, tag: &str) -> Option<&'a str> {
    let open = format!("<{tag}>");
    let close = format!("</{tag}>");
    let start = xml.find(&open)? + open.len();
    let end = xml[start..].find(&close)? + start;
    Some(xml[start..end].trim())
}

fn parse_visp(text: &str) -> Result<CameraFile, InputError> {
    // Drop comments, which may contain tags.
    let mut xml = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find("<!--") {
        xml.push_str(&rest[..i]);
        match rest[i..].find("-->") {
            Some(j) => rest = &rest[i + j + 3..],
            None => return Err(InputError::new("an XML comment is not closed")),
        }
    }
    xml.push_str(rest);
    let cameras = xml.matches("<camera>").count();
    if cameras > 1 {
        let names: Vec<&str> = xml
            .split("<camera>")
            .skip(1)
            .map(|c| xml_tag(c, "name").unwrap_or("(no name)"))
            .collect();
        return Err(InputError::new(format!(
            "the file holds {cameras} <camera> elements ({}): which one is meant is not known",
            names.join(", ")
        ))
        .item("camera")
        .help("keep the one camera to use in the file (ViSP selects by name and image size)"));
    }
    let camera = xml_tag(&xml, "camera").ok_or_else(|| {
        InputError::new("no <camera> element").help("a ViSP camera file has <root><camera>…</camera></root>")
    })?;
    let mut models = Vec::new();
    let mut rest = camera;
    while let Some(i) = rest.find("<model>") {
        let Some(j) = rest[i..].find("</model>") else { break };
        models.push(&rest[i + 7..i + j]);
        rest = &rest[i + j + 8..];
    }
    fn kind<'m>(m: &&'m str) -> &'m str {
        xml_tag(m, "type").unwrap_or("")
    }
    let model = models
        .iter()
        .find(|m| kind(m) == "perspectiveProjWithDistortion")
        .or_else(|| models.iter().find(|m| kind(m) == "perspectiveProjWithoutDistortion"))
        .ok_or_else(|| {
            InputError::new("no <model> of type perspectiveProjWithDistortion or perspectiveProjWithoutDistortion")
                .item("camera.model")
        })?;
    let number = |tag: &str| -> Result<f64, InputError> {
        let t = xml_tag(model, tag)
            .ok_or_else(|| InputError::new(format!("missing <{tag}>")).item(format!("camera.model.{tag}")))?;
        t.parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| InputError::new(format!("`{t}` is not a number")).item(format!("camera.model.{tag}")))
    };
    let mut cam = CameraModel::pinhole(number("px")?, number("py")?, number("u0")?, number("v0")?);
    if kind(model) == "perspectiveProjWithDistortion" {
        cam = cam.with_distortion(&[number("kud")?, 0.0, 0.0, 0.0, 0.0])?;
    }
    let dim = |tag: &str| xml_tag(camera, tag).and_then(|t| t.parse::<u32>().ok());
    cam.image_size = dim("image_width").zip(dim("image_height"));
    cam.validate()?;
    Ok(CameraFile {
        camera: cam,
        rms_px: None,
        format: CameraFormat::Visp,
    })
}

/// A number as OpenCV's FileStorage writes it: integral values as `5.`, others as `%.17g`.
pub fn opencv_number(x: f64) -> String {
    if x == x.round() && x.abs() < 1e15 {
        return format!("{}.", x as i64);
    }
    // %.17g: 17 significant digits, trailing zeros removed, exponent form outside 1e-4..1e17.
    let sci = format!("{x:.16e}");
    let (mantissa, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    if !(-4..17).contains(&exp) {
        let m = mantissa.trim_end_matches('0').trim_end_matches('.');
        return format!("{m}e{}{:02}", if exp < 0 { '-' } else { '+' }, exp.abs());
    }
    let decimals = (16 - exp).max(0) as usize;
    let fixed = format!("{x:.decimals$}");
    if fixed.contains('.') {
        fixed.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        fixed
    }
}

/// OpenCV's flow list of a matrix's data: `data: [ a, b, … ]` wrapped at column 71, continuation
/// lines indented by 7 spaces.
fn opencv_data(values: &[f64]) -> String {
    let mut out = String::new();
    let mut line = String::from("   data: [");
    for (i, v) in values.iter().enumerate() {
        let item = opencv_number(*v);
        if i > 0 {
            line.push(',');
        }
        if i > 0 && line.len() + item.len() > 71 {
            out.push_str(&line);
            out.push('\n');
            line = " ".repeat(7);
        } else {
            line.push(' ');
        }
        line.push_str(&item);
    }
    line.push_str(" ]");
    out.push_str(&line);
    out.push('\n');
    out
}

fn check_finite(camera: &CameraModel, rms: Option<f64>) -> Result<(), Error> {
    camera.validate()?;
    if rms.is_some_and(|r| !r.is_finite()) {
        return Err(Error::degenerate(
            "the camera file",
            "the RMS error is not finite; nothing is written",
        ));
    }
    Ok(())
}

/// The OpenCV FileStorage YAML text of a camera (see the module documentation).
pub fn opencv_yaml_text(camera: &CameraModel, rms_px: Option<f64>) -> Result<String, Error> {
    check_finite(camera, rms_px)?;
    let mut s = String::from("%YAML:1.0\n---\n");
    if let Some((w, h)) = camera.image_size {
        s += &format!("image_width: {w}\nimage_height: {h}\n");
    }
    let k = camera.camera_matrix();
    let kd: Vec<f64> = (0..3).flat_map(|r| (0..3).map(move |c| k[(r, c)])).collect();
    s += "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n";
    s += &opencv_data(&kd);
    let d: Vec<f64> = if camera.model == DistortionModel::None {
        vec![0.0; 5]
    } else {
        camera.coefficients().to_vec()
    };
    s += &format!(
        "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: {}\n   dt: d\n",
        d.len()
    );
    s += &opencv_data(&d);
    if camera.model == DistortionModel::Fisheye {
        s += "distortion_model: equidistant\n";
    }
    if let Some(r) = rms_px {
        s += &format!("avg_reprojection_error: {}\n", opencv_number(r));
    }
    Ok(s)
}

fn ros_matrix(name: &str, rows: usize, cols: usize, data: &[f64]) -> String {
    let items: Vec<String> = data.iter().map(|v| format!("{v:?}")).collect();
    format!(
        "{name}:\n  rows: {rows}\n  cols: {cols}\n  data: [{}]\n",
        items.join(", ")
    )
}

/// The ROS `distortion_model` of `model`; the thin-prism and tilted models are refused (ROS
/// names none with 12 or 14 coefficients, and its `rational_polynomial` has 8).
pub fn ros_name(model: DistortionModel) -> Result<&'static str, InputError> {
    model.ros_name().ok_or_else(|| {
        InputError::new(format!(
            "the {} model ({} coefficients) has no ROS camera_info name (ROS rational_polynomial has 8)",
            model.name(),
            model.len()
        ))
        .help("write an OpenCV YAML or JSON camera file (--format opencv or json): OpenCV reads all the coefficients")
    })
}

/// The ROS `camera_info` YAML text of a camera (as `camera_calibration_parsers` writes it);
/// refused for the thin-prism and tilted models, which ROS does not name.
pub fn ros_yaml_text(camera: &CameraModel, camera_name: &str) -> Result<String, Error> {
    check_finite(camera, None)?;
    let (w, h) = camera.image_size.ok_or_else(|| {
        Error::from(InputError::new(
            "a ROS camera_info file needs the image size, which the camera does not have",
        ))
    })?;
    let d: Vec<f64> = if camera.model == DistortionModel::None {
        vec![0.0; 5]
    } else {
        camera.coefficients().to_vec()
    };
    let k = camera.camera_matrix();
    let kd: Vec<f64> = (0..3).flat_map(|r| (0..3).map(move |c| k[(r, c)])).collect();
    let p = [
        camera.fx, 0.0, camera.cx, 0.0, 0.0, camera.fy, camera.cy, 0.0, 0.0, 0.0, 1.0, 0.0,
    ];
    let mut s = format!("image_width: {w}\nimage_height: {h}\ncamera_name: {camera_name}\n");
    s += &ros_matrix("camera_matrix", 3, 3, &kd);
    let model = if camera.model == DistortionModel::None {
        DistortionModel::Standard
    } else {
        camera.model
    };
    s += &format!(
        "distortion_model: {}\n",
        ros_name(model).map_err(|e| e.item("distortion_model"))?
    );
    s += &ros_matrix("distortion_coefficients", 1, d.len(), &d);
    s += &ros_matrix(
        "rectification_matrix",
        3,
        3,
        &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
    );
    s += &ros_matrix("projection_matrix", 3, 4, &p);
    Ok(s)
}

/// The JSON object of a camera: `image_width`, `image_height`, `camera_matrix` (3×3 rows),
/// `distortion_model`, `dist_coeffs`, and `rms_px` if given.
pub fn camera_json(camera: &CameraModel, rms_px: Option<f64>) -> Result<Value, Error> {
    check_finite(camera, rms_px)?;
    let k = camera.camera_matrix();
    let rows: Vec<Vec<f64>> = (0..3).map(|r| (0..3).map(|c| k[(r, c)]).collect()).collect();
    let mut v = json!({});
    if let Some((w, h)) = camera.image_size {
        v["image_width"] = json!(w);
        v["image_height"] = json!(h);
    }
    v["camera_matrix"] = json!(rows);
    v["distortion_model"] = json!(camera.model.file_name());
    v["dist_coeffs"] = json!(camera.coefficients());
    if let Some(r) = rms_px {
        v["rms_px"] = json!(r);
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_formatted_as_opencv_does() {
        assert_eq!(opencv_number(0.0), "0.");
        assert_eq!(opencv_number(1.0), "1.");
        assert_eq!(opencv_number(536.0733525695812), "536.07335256958117");
        assert_eq!(opencv_number(0.001), "0.001");
        assert_eq!(opencv_number(0.05), "0.050000000000000003");
        assert_eq!(opencv_number(-0.00031466515210715873), "-0.00031466515210715873");
        assert_eq!(opencv_number(1.5e-5), "1.5e-05");
        assert_eq!(opencv_number(1.0 / 3.0 * 1e-6), "3.333333333333333e-07");
        assert_eq!(opencv_number(-2.5e20), "-2.5e+20");
    }

    #[test]
    fn reads_ros_camera_info_and_message_dumps() {
        let ros = "image_width: 640\nimage_height: 480\ncamera_name: cam\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [600, 0, 320, 0, 601, 240, 0, 0, 1]\ndistortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [-0.1, 0.01, 0, 0, 0]\n";
        let c = parse_camera(ros, Path::new("cam.yaml")).unwrap();
        assert_eq!(c.format, CameraFormat::Ros);
        assert_eq!(
            (c.camera.fx, c.camera.fy, c.camera.cx, c.camera.cy),
            (600.0, 601.0, 320.0, 240.0)
        );
        assert_eq!(c.camera.image_size, Some((640, 480)));
        let msg = "{\"width\": 640, \"height\": 480, \"K\": [600, 0, 320, 0, 601, 240, 0, 0, 1], \"D\": [-0.1, 0.01, 0, 0, 0], \"distortion_model\": \"plumb_bob\"}";
        let m = parse_camera(msg, Path::new("info.json")).unwrap();
        assert_eq!(m.camera, c.camera);
        // Our own writer round-trips.
        let text = ros_yaml_text(&c.camera, "cam").unwrap();
        assert_eq!(parse_camera(&text, Path::new("x.yaml")).unwrap().camera, c.camera);
    }

    #[test]
    fn missing_and_wrong_fields_are_named() {
        let e = parse_camera(
            "image_width: 640\ndistortion_coefficients: [0, 0, 0, 0, 0]\n",
            Path::new("c.yaml"),
        )
        .unwrap_err();
        assert_eq!(e.item.as_deref(), Some("camera_matrix"));
        let e = parse_camera(
            "camera_matrix: [[600, 0, 320], [0, 600, 240], [0, 0, 1]]\n",
            Path::new("c.yaml"),
        )
        .unwrap_err();
        assert_eq!(e.item.as_deref(), Some("distortion_coefficients"));
        let e = parse_camera(
            "camera_matrix: [[600, 0, 320], [0, 600, 240]]\ndist_coeffs: []\n",
            Path::new("c.yaml"),
        )
        .unwrap_err();
        assert!(e.item.as_deref().unwrap().starts_with("camera_matrix"), "{e}");
        let e = parse_camera(
            "camera_matrix: [[600, 1, 320], [0, 600, 240], [0, 0, 1]]\ndist_coeffs: []\n",
            Path::new("c.yaml"),
        )
        .unwrap_err();
        assert!(e.help.unwrap().contains("skew"));
        let e = parse_camera(
            "camera_matrix: [[-600, 0, 320], [0, 600, 240], [0, 0, 1]]\ndist_coeffs: [0, 0, 0]\n",
            Path::new("c.yaml"),
        )
        .unwrap_err();
        assert_eq!(e.item.as_deref(), Some("dist_coeffs"));
    }

    #[test]
    fn json_with_an_unknown_field_or_half_an_image_size_is_refused() {
        let good = r#"{"image_width": 640, "image_height": 480, "camera_matrix": [[600, 0, 320], [0, 600, 240], [0, 0, 1]], "distortion_model": "plumb_bob", "dist_coeffs": [0, 0, 0, 0, 0], "rms_px": 0.2}"#;
        assert_eq!(
            parse_camera(good, Path::new("c.json")).unwrap().camera.image_size,
            Some((640, 480))
        );
        let e = parse_camera(&good.replace("\"rms_px\"", "\"rms_pix\""), Path::new("c.json")).unwrap_err();
        assert_eq!(e.item.as_deref(), Some("rms_pix"), "{e}");
        assert!(e.message.contains("unknown field"), "{e}");
        let e = parse_camera(&good.replace("\"image_height\": 480, ", ""), Path::new("c.json")).unwrap_err();
        assert_eq!(e.item.as_deref(), Some("image_height"), "{e}");
        let e = parse_camera(&good.replace("\"image_width\": 640, ", ""), Path::new("c.json")).unwrap_err();
        assert_eq!(e.item.as_deref(), Some("image_width"), "{e}");
        // Implausible values are refused naming the parameter (and, read from a file, the file).
        let e = parse_camera(
            &good.replace("[0, 0, 0, 0, 0]", "[1e10, 0, 0, 0, 0]"),
            Path::new("c.json"),
        )
        .unwrap_err();
        assert_eq!(e.item.as_deref(), Some("k1"), "{e}");
        let e = parse_camera(&good.replace("[[600,", "[[1e308,"), Path::new("c.json")).unwrap_err();
        assert_eq!(e.item.as_deref(), Some("fx"), "{e}");
        assert!(e.message.contains("not plausible"), "{e}");
        // YAML (OpenCV and ROS files carry tool-specific fields) is not checked for unknown fields.
        let yaml = "image_width: 640\nimage_height: 480\ncalibration_time: now\ncamera_matrix: [[600, 0, 320], [0, 600, 240], [0, 0, 1]]\ndist_coeffs: []\n";
        assert!(parse_camera(yaml, Path::new("c.yaml")).is_ok());
        let e = parse_camera(&yaml.replace("image_height: 480\n", ""), Path::new("c.yaml")).unwrap_err();
        assert_eq!(e.item.as_deref(), Some("image_height"), "{e}");
    }

    #[test]
    fn reads_visp_xml() {
        let xml = "<?xml version=\"1.0\"?>\n<root><!-- a <camera> in a comment -->\n<camera><name>Camera</name><image_width>640</image_width><image_height>480</image_height>\n<model><type>perspectiveProjWithoutDistortion</type><px>600</px><py>601</py><u0>320</u0><v0>240</v0></model>\n<model><type>perspectiveProjWithDistortion</type><px>602</px><py>603</py><u0>321</u0><v0>241</v0><kud>-0.2</kud><kdu>0.21</kdu></model></camera></root>";
        let c = parse_camera(xml, Path::new("cam.xml")).unwrap();
        assert_eq!(c.format, CameraFormat::Visp);
        assert_eq!((c.camera.fx, c.camera.cy, c.camera.distortion[0]), (602.0, 241.0, -0.2));
        assert_eq!(c.camera.image_size, Some((640, 480)));
        // Two cameras: refused, naming them.
        let two = xml.replace(
            "</camera></root>",
            "</camera><camera><name>Other</name><model><type>perspectiveProjWithoutDistortion</type><px>1</px><py>1</py><u0>1</u0><v0>1</v0></model></camera></root>",
        );
        let e = parse_camera(&two, Path::new("cam.xml")).unwrap_err();
        assert!(e.message.contains("2 <camera> elements (Camera, Other)"), "{e}");
        let broken = xml.replace("<py>603</py>", "");
        let e = parse_camera(&broken, Path::new("cam.xml")).unwrap_err();
        assert_eq!(e.item.as_deref(), Some("camera.model.py"));
    }
}
