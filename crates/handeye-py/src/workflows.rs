//! The library's workflows as Python functions: each parses its arguments into the library's
//! inputs and options, makes one library call and wraps the library's output type.

use std::path::{Path, PathBuf};

use handeye::board::output::ImageDetectionOut;
use handeye::board::{BoardDetection, BoardSpec, CalibTargetsDetector, DetectOptions, DetectStatus};
use handeye::camera::output::IntrinsicsOut;
use handeye::camera::{CalibrationOptions, DistortionModel, calibrate_detections, parse_fixed};
use handeye::io::OutputSet;
use handeye::io::{LengthUnit, ReadOptions};
use handeye::motion::crossval::{Equation, PairsCrossValidationOptions, PairsCrossValidationOut, cross_validate_pairs};
use handeye::motion::output::MotionCalibrationOut;
use handeye::motion::{
    AxxbMethod, AxybMethod, CalibrateOptions, ImportFormat, MotionCalibration, PosePair, PoseSet, Selection,
    SelectionKind, Setup, calibrate_axxb, calibrate_axyb, read_pose_set,
};
use handeye::project::{RunOptions, RunResults, read_project};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::arrays::{items, transform};
use crate::errors::{bad, input, to_py};
use crate::results::{CameraCalibration, HandEyeResult, RunResult, json_of, loads, parse, text_of};

pub fn parsed<T: std::str::FromStr<Err = handeye::InputError>>(text: &str, field: &str) -> PyResult<T> {
    text.parse()
        .map_err(|e: handeye::InputError| input(e.item(field.to_string())))
}

/// A path argument (`str` or `os.PathLike`), or `None` for anything else.
pub fn path_of(obj: &Bound<'_, PyAny>) -> Option<PathBuf> {
    if obj.is_instance_of::<pyo3::types::PyString>() || obj.hasattr("__fspath__").unwrap_or(false) {
        obj.extract::<PathBuf>().ok()
    } else {
        None
    }
}

/// The unit of the results: `requested`, else the inputs' common unit, else mm with a warning
/// that the `what` mix units.
pub fn output_unit(py: Python<'_>, requested: Option<&str>, units: &[LengthUnit], what: &str) -> PyResult<LengthUnit> {
    if let Some(u) = requested {
        return parsed(u, "units");
    }
    let first = units.first().copied().unwrap_or_default();
    if units.iter().all(|u| *u == first) {
        return Ok(first);
    }
    warn(
        py,
        &[format!(
            "the {what} mix mm and m; results are in mm (choose with units=)"
        )],
    )?;
    Ok(LengthUnit::Millimetre)
}

/// Emit the library's warnings as Python `UserWarning`s.
pub fn warn(py: Python<'_>, warnings: &[String]) -> PyResult<()> {
    let w = py.import("warnings")?;
    for text in warnings {
        w.call_method1("warn", (text,))?;
    }
    Ok(())
}

/// The pose set of a pairs file, or of two lists of 4×4 matrices with their ids.
struct PairsInput<'a, 'py> {
    pairs: &'a Bound<'py, PyAny>,
    camera_from_target: Option<&'a Bound<'py, PyAny>>,
    ids: Option<Vec<String>>,
    setup: Option<&'a str>,
    units: &'a str,
    format: &'a str,
}

impl PairsInput<'_, '_> {
    fn read(&self, py: Python<'_>) -> PyResult<PoseSet> {
        let setup = self.setup.map(|s| parsed::<Setup>(s, "setup")).transpose()?;
        if let (Some(path), None) = (path_of(self.pairs), self.camera_from_target) {
            let format: ImportFormat = parsed(self.format, "format")?;
            let file = read_pose_set(&path, format, setup, &ReadOptions::default()).map_err(input)?;
            warn(py, &file.warnings)?;
            return Ok(file.set);
        }
        let Some(cameras) = self.camera_from_target else {
            return Err(bad(
                "camera_from_target is missing",
                "give a pairs file, or base_from_flange and camera_from_target (N×4×4 each)",
            ));
        };
        let Some(setup) = setup else {
            return Err(bad(
                "the setup is not given",
                "pass setup=\"eye_in_hand\" or setup=\"eye_to_hand\"",
            ));
        };
        let unit: LengthUnit = parsed(self.units, "units")?;
        let robots = items(self.pairs, "base_from_flange")?;
        let cameras = items(cameras, "camera_from_target")?;
        let ids = self
            .ids
            .clone()
            .unwrap_or_else(|| (0..robots.len()).map(|k| k.to_string()).collect());
        if robots.len() != cameras.len() || ids.len() != robots.len() {
            return Err(bad(
                format!(
                    "{} robot poses, {} camera poses and {} ids",
                    robots.len(),
                    cameras.len(),
                    ids.len()
                ),
                "give one robot pose, one camera pose and one id per station",
            ));
        }
        let mm = unit.in_mm();
        let pairs = (0..ids.len())
            .map(|k| {
                let f = transform(&robots[k], &format!("base_from_flange[{k}]"))?;
                let c = transform(&cameras[k], &format!("camera_from_target[{k}]"))?;
                Ok(PosePair::new(
                    ids[k].clone(),
                    f.scale_translation(mm),
                    c.scale_translation(mm),
                ))
            })
            .collect::<PyResult<Vec<_>>>()?;
        PoseSet::new(setup, unit, pairs).map_err(input)
    }
}

fn options(reject_outliers: bool, accept_inconsistent: bool) -> CalibrateOptions {
    CalibrateOptions {
        reject_outliers,
        accept_inconsistent,
        ..CalibrateOptions::default()
    }
}

fn document(
    set: &PoseSet,
    cal: &MotionCalibration,
    kind: SelectionKind,
    cross_validation: Option<PairsCrossValidationOut>,
) -> PyResult<HandEyeResult> {
    let mut doc = MotionCalibrationOut::new(set, cal, kind == SelectionKind::All, &[], set.unit).map_err(to_py)?;
    doc.cross_validation = cross_validation;
    json_of(&doc)?;
    Ok(HandEyeResult { doc })
}

/// With `halvings`, the split-half cross-validation of the default workflow's covariance of X
/// on `set` (as `--cross-validate=K`).
fn cross_validation(
    py: Python<'_>,
    set: &PoseSet,
    equation: Equation,
    options: &CalibrateOptions,
    halvings: Option<usize>,
) -> PyResult<Option<PairsCrossValidationOut>> {
    let Some(halvings) = halvings else {
        return Ok(None);
    };
    let cv = PairsCrossValidationOptions {
        halvings,
        ..PairsCrossValidationOptions::default()
    };
    py.detach(|| cross_validate_pairs(set, equation, options, &cv, set.unit))
        .map(Some)
        .map_err(to_py)
}

/// AX=XB over pose pairs: the library's whole workflow (checks, outlier rejection, the method,
/// the consistency test), as `handeye axxb`.
#[pyfunction]
#[pyo3(signature = (pairs, camera_from_target = None, *, ids = None, setup = None, method = "nonlinear",
    units = "mm", format = "pairs", reject_outliers = true, accept_inconsistent = false, cross_validate = None))]
#[allow(clippy::too_many_arguments)]
pub fn solve_axxb(
    py: Python<'_>,
    pairs: &Bound<'_, PyAny>,
    camera_from_target: Option<&Bound<'_, PyAny>>,
    ids: Option<Vec<String>>,
    setup: Option<&str>,
    method: &str,
    units: &str,
    format: &str,
    reject_outliers: bool,
    accept_inconsistent: bool,
    cross_validate: Option<usize>,
) -> PyResult<HandEyeResult> {
    let input = PairsInput {
        pairs,
        camera_from_target,
        ids,
        setup,
        units,
        format,
    };
    let set = input.read(py)?;
    let selection =
        Selection::<AxxbMethod>::parse(method, "nonlinear, tsai, park, horaud, andreff, daniilidis").map_err(to_py)?;
    let o = options(reject_outliers, accept_inconsistent);
    let cal = py.detach(|| calibrate_axxb(&set, selection, &o, None)).map_err(to_py)?;
    let cv = cross_validation(py, &set, Equation::Axxb, &o, cross_validate)?;
    document(&set, &cal, selection.kind(), cv)
}

/// AX=YB over pose pairs: the library's whole workflow, as `handeye axyb`.
#[pyfunction]
#[pyo3(signature = (pairs, camera_from_target = None, *, ids = None, setup = None, method = "nonlinear",
    units = "mm", format = "pairs", reject_outliers = true, accept_inconsistent = false, cross_validate = None))]
#[allow(clippy::too_many_arguments)]
pub fn solve_axyb(
    py: Python<'_>,
    pairs: &Bound<'_, PyAny>,
    camera_from_target: Option<&Bound<'_, PyAny>>,
    ids: Option<Vec<String>>,
    setup: Option<&str>,
    method: &str,
    units: &str,
    format: &str,
    reject_outliers: bool,
    accept_inconsistent: bool,
    cross_validate: Option<usize>,
) -> PyResult<HandEyeResult> {
    let input = PairsInput {
        pairs,
        camera_from_target,
        ids,
        setup,
        units,
        format,
    };
    let set = input.read(py)?;
    let selection = Selection::<AxybMethod>::parse(method, "nonlinear, shah, li").map_err(to_py)?;
    let o = options(reject_outliers, accept_inconsistent);
    let cal = py.detach(|| calibrate_axyb(&set, selection, &o, None)).map_err(to_py)?;
    let cv = cross_validation(py, &set, Equation::Axyb, &o, cross_validate)?;
    document(&set, &cal, selection.kind(), cv)
}

/// A calibration project from its raw files (`handeye run`): its results.json as a `RunResult`.
#[pyfunction]
#[pyo3(signature = (project, *, skip_bad = false, accept_inconsistent = false))]
pub fn run(py: Python<'_>, project: PathBuf, skip_bad: bool, accept_inconsistent: bool) -> PyResult<RunResult> {
    let p = read_project(&project).map_err(input)?;
    let options = RunOptions {
        skip_bad,
        accept_inconsistent,
        ..RunOptions::default()
    };
    let result = py.detach(|| handeye::project::run(&p, &options)).map_err(to_py)?;
    warn(py, &result.warnings)?;
    let doc = handeye::project::results(&result).map_err(to_py)?;
    json_of(&doc)?;
    Ok(RunResult {
        doc,
        root: Some(p.dir.clone()),
        inputs: p.input_files(),
    })
}

/// Write the report of `doc` to `out` (never a partial file, never over one of `inputs`),
/// thumbnails from `image_root`.
pub fn write_report(doc: &RunResults, out: &Path, image_root: Option<PathBuf>, inputs: &[PathBuf]) -> PyResult<()> {
    let html = handeye::report::report_html(doc, &handeye::report::ReportOptions { image_root });
    let mut outputs = OutputSet::new();
    for i in inputs {
        outputs.protect(i);
    }
    outputs.add(out, html);
    outputs.commit().map_err(to_py)?;
    Ok(())
}

/// Write the report of a project's results (`handeye report`) to `out`: `results` is a
/// `RunResult` or the path of a results.json (whose images are relative to `images`).
#[pyfunction]
#[pyo3(signature = (results, out, *, images = None))]
pub fn report(results: &Bound<'_, PyAny>, out: PathBuf, images: Option<PathBuf>) -> PyResult<()> {
    if let Ok(r) = results.cast::<RunResult>() {
        let r = r.get();
        return write_report(&r.doc, &out, images.or_else(|| r.root.clone()), &r.inputs);
    }
    let Some(path) = path_of(results) else {
        return Err(bad(
            "results is neither a RunResult nor a path",
            "pass handeye.run(…) or a results.json",
        ));
    };
    let text = handeye::io::document::read_text(&path).map_err(input)?;
    let doc = handeye::report::read_results(&text).map_err(|e| input(e.file(&path)))?;
    write_report(&doc, &out, images, &[path])
}

/// One image's detection (`handeye detect --json`'s entry), with its corners and their ids.
#[pyclass(module = "handeye", frozen)]
pub struct Detection {
    doc: ImageDetectionOut,
    ids: Vec<i64>,
}

#[pymethods]
impl Detection {
    /// The corners, px (N×2), in the order of `ids`.
    #[getter]
    fn corners<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<Vec<f64>> = self.doc.corners.iter().map(|c| c.to_vec()).collect();
        if rows.is_empty() {
            return Ok(PyArray2::zeros(py, [0, 2], false));
        }
        Ok(PyArray2::from_vec2(py, &rows)?)
    }
    /// Each corner's id: `row · cols + col` of the board's inner corners.
    #[getter]
    fn ids<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        PyArray1::from_slice(py, &self.ids)
    }
    /// The board was found.
    #[getter]
    fn found(&self) -> bool {
        self.doc.found
    }
    /// Why the board was not found, if it was not.
    #[getter]
    fn reason(&self) -> Option<String> {
        self.doc.reason.clone()
    }
    /// The library's document as JSON text (an entry of `handeye detect --json`): compact, or
    /// (`pretty`) in the command's layout.
    #[pyo3(signature = (*, pretty = false))]
    fn to_json(&self, pretty: bool) -> PyResult<String> {
        text_of(&self.doc, pretty)
    }
    /// `to_json()` as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        loads(py, &json_of(&self.doc)?)
    }
    /// The detection from the text of `to_json()`; the ids are numbered on `board` (needed
    /// only for a partial board, whose corners carry their column and row).
    #[staticmethod]
    #[pyo3(signature = (text, board = None))]
    fn from_json(text: &str, board: Option<&str>) -> PyResult<Self> {
        let doc: ImageDetectionOut = parse(text, "detection")?;
        let ids = match (&doc.labels, board) {
            (None, _) => (0..doc.corners.len() as i64).collect(),
            (Some(labels), Some(b)) => {
                let cols = parsed::<BoardSpec>(b, "board")?.cols;
                labels.iter().map(|[c, r]| (r * cols + c) as i64).collect()
            }
            (Some(_), None) => {
                return Err(bad(
                    "the detection is of a partial board",
                    "give board= (the board's spec) to number its corners",
                ));
            }
        };
        Ok(Self { doc, ids })
    }
    fn __eq__(&self, other: &Self) -> bool {
        self.doc == other.doc && self.ids == other.ids
    }
    fn __repr__(&self) -> String {
        format!(
            "Detection({}, found={}, {} corners, complete={})",
            self.doc.path, self.doc.found, self.doc.corner_count, self.doc.complete
        )
    }
}

fn detect_options(allow_partial: bool) -> DetectOptions {
    DetectOptions {
        allow_partial,
        ..DetectOptions::default()
    }
}

/// A grey image from a 2-D uint8 array.
fn gray(obj: &Bound<'_, PyAny>) -> PyResult<image::GrayImage> {
    let a: numpy::PyReadonlyArray2<'_, u8> = obj.extract().map_err(|_| {
        bad(
            "the image is not a 2-D uint8 array",
            "pass a file path or a grey uint8 array (H×W)",
        )
    })?;
    let (h, w) = a.as_array().dim();
    let data: Vec<u8> = a.as_array().iter().copied().collect();
    image::GrayImage::from_raw(w as u32, h as u32, data)
        .ok_or_else(|| bad("the image array has no pixels", "pass a non-empty array"))
}

/// Find the board in an image (a file path, or a grey uint8 array) as `handeye detect`.
#[pyfunction]
#[pyo3(signature = (image, board, *, allow_partial = false))]
pub fn detect(py: Python<'_>, image: &Bound<'_, PyAny>, board: &str, allow_partial: bool) -> PyResult<Detection> {
    let spec: BoardSpec = parsed(board, "board")?;
    let detector = CalibTargetsDetector::default();
    let options = detect_options(allow_partial);
    let d: BoardDetection = match path_of(image) {
        Some(path) => py.detach(|| handeye::board::detect_file(&path, &spec, &detector, &options)),
        None => {
            let img = gray(image)?;
            py.detach(|| handeye::board::detect_board(Path::new("<array>"), &img, &spec, &detector, &options))
        }
    };
    if let DetectStatus::Unreadable(e) = &d.status {
        return Err(input(e.clone()));
    }
    let ids = d.corners.iter().map(|c| (c.row * spec.cols + c.col) as i64).collect();
    Ok(Detection {
        doc: ImageDetectionOut::new(&d),
        ids,
    })
}

/// Calibrate a camera from images of a board (`handeye intrinsics`); `board_warp` estimates the
/// board's deflection with it (`--board-warp`).
#[pyfunction]
#[pyo3(signature = (images, board, *, rational = false, fix = None, board_warp = false))]
pub fn calibrate_camera(
    py: Python<'_>,
    images: Vec<PathBuf>,
    board: &str,
    rational: bool,
    fix: Option<&str>,
    board_warp: bool,
) -> PyResult<CameraCalibration> {
    let spec: BoardSpec = parsed(board, "board")?;
    spec.square().map_err(input)?;
    let options = CalibrationOptions {
        model: if rational {
            DistortionModel::Rational
        } else {
            DistortionModel::Standard
        },
        fixed: fix.map(parse_fixed).transpose().map_err(input)?.unwrap_or_default(),
        board_warp,
        ..CalibrationOptions::default()
    };
    let detector = CalibTargetsDetector::default();
    let d = detect_options(false);
    let results = py.detach(|| handeye::board::detect_files(&images, &spec, &detector, &d, &|_| {}));
    if let Some(e) = results.iter().find_map(|r| match &r.status {
        DetectStatus::Unreadable(e) => Some(e.clone()),
        _ => None,
    }) {
        return Err(input(e));
    }
    let cal = py
        .detach(|| calibrate_detections(&results, &spec, &options))
        .map_err(to_py)?;
    let doc = IntrinsicsOut::new(&cal, &options).map_err(to_py)?;
    warn(py, &doc.warnings)?;
    json_of(&doc)?;
    Ok(CameraCalibration { doc })
}
