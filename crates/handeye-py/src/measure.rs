//! The measurement module as Python functions: fits of probe points and the frames measured
//! from them (`handeye fit`, `frame block|flange`, `register`). Points are a point file
//! (`FILE` or `FILE#label`) or an N×3 array (with `ids`).

use handeye::io::LengthUnit;
use handeye::io::transform_file::split_selector;
use handeye::measure::{
    BlockOptions, FitOptions, FlangeOptions, FlangePoints, PointReadOptions, PointSet, Points, RegisterOptions,
    ShapeKind, block_frame_out, board_frame_out, board_points_of, fit_points, flange_frame_out, read_points,
    register_out,
};
use nalgebra::{Point3, Vector3};
use pyo3::prelude::*;

use crate::arrays::values;
use crate::errors::{bad, input, to_py};
use crate::results::{BlockFrame, Fit, FlangeFrame, Registration, json_of};
use crate::workflows::{parsed, path_of, warn};

/// Points as read: the name they were given by (written in the results) and the set.
struct Named {
    name: String,
    set: PointSet,
}

impl Named {
    fn points(&self) -> Points<'_> {
        Points {
            file: &self.name,
            set: &self.set,
        }
    }
}

/// Points from a file (`FILE` or `FILE#label`; files that state no unit are in `unit`) or an
/// N×3 array in `unit` with optional ids; `what` names an array in messages and results.
fn point_set(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    ids: Option<Vec<String>>,
    unit: LengthUnit,
    what: &str,
) -> PyResult<Named> {
    if let Some(arg) = path_of(obj) {
        let text = arg.to_string_lossy().to_string();
        let (path, label) = split_selector(&text);
        let options = PointReadOptions {
            default_unit: unit,
            format: None,
        };
        let set = read_points(&path, &options).map_err(input)?;
        let set = match label {
            Some(l) => set.with_label(&l).map_err(input)?,
            None => set,
        };
        warn(py, &set.warnings)?;
        return Ok(Named { name: text, set });
    }
    let (shape, v) = values(obj, what)?;
    if shape.len() != 2 || shape[1] != 3 {
        return Err(bad(
            format!("{what} has shape {shape:?}"),
            "give an N×3 array or a point file",
        ));
    }
    let mm = unit.in_mm();
    let positions: Vec<Point3<f64>> = v.chunks(3).map(|p| Point3::new(p[0], p[1], p[2]) * mm).collect();
    let mut set = PointSet::from_positions(what, &positions);
    set.unit = unit;
    if let Some(ids) = ids {
        if ids.len() != set.len() {
            return Err(bad(
                format!("{what} has {} points but {} ids", set.len(), ids.len()),
                "give one id per point",
            ));
        }
        for (p, id) in set.points.iter_mut().zip(ids) {
            p.id = Some(id);
        }
    }
    Ok(Named {
        name: what.to_string(),
        set,
    })
}

/// The unit of the results of point sets.
fn output_unit(py: Python<'_>, requested: Option<&str>, sets: &[&Named]) -> PyResult<LengthUnit> {
    let units: Vec<LengthUnit> = sets.iter().map(|s| s.set.unit).collect();
    crate::workflows::output_unit(py, requested, &units, "point sets")
}

fn shape_of(name: &str) -> PyResult<ShapeKind> {
    Ok(match name.to_ascii_lowercase().as_str() {
        "plane" => ShapeKind::Plane,
        "line" => ShapeKind::Line,
        "sphere" => ShapeKind::Sphere,
        "circle" => ShapeKind::Circle,
        "cylinder" => ShapeKind::Cylinder,
        "cone" => ShapeKind::Cone,
        _ => {
            return Err(bad(
                format!("unknown shape `{name}`"),
                "give plane, line, sphere, circle, cylinder or cone",
            ));
        }
    })
}

fn direction(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Vector3<f64>>> {
    obj.map(|o| crate::arrays::translation(o, "outward")).transpose()
}

/// A shape fitted to probe points, as `handeye fit SHAPE POINTS`.
#[pyfunction]
#[pyo3(signature = (shape, points, *, ids = None, sigma = None, robust = false, threshold = 3.0,
    min_arc_deg = handeye::measure::fit::DEFAULT_MIN_ARC_DEG, tip_radius = 0.0, outward = None,
    input_units = "mm", units = None))]
#[allow(clippy::too_many_arguments)]
pub fn fit(
    py: Python<'_>,
    shape: &str,
    points: &Bound<'_, PyAny>,
    ids: Option<Vec<String>>,
    sigma: Option<f64>,
    robust: bool,
    threshold: f64,
    min_arc_deg: f64,
    tip_radius: f64,
    outward: Option<&Bound<'_, PyAny>>,
    input_units: &str,
    units: Option<&str>,
) -> PyResult<Fit> {
    let kind = shape_of(shape)?;
    let set = point_set(py, points, ids, parsed(input_units, "input_units")?, "points")?;
    let unit = output_unit(py, units, &[&set])?;
    let mut options = FitOptions::probe(sigma, robust.then_some(threshold), min_arc_deg, tip_radius);
    options.outward = direction(outward)?;
    let doc = py
        .detach(|| fit_points(kind, set.points(), &options, unit))
        .map_err(to_py)?;
    json_of(&doc)?;
    Ok(Fit { doc })
}

/// The world frame from three faces of a block (CMM 3-2-1), as `handeye frame block`.
#[pyfunction]
#[pyo3(signature = (primary, secondary, tertiary, *, sigma = None, robust = false, threshold = 3.0,
    tip_radius = 0.0, min_face_angle_deg = 10.0, input_units = "mm", units = None))]
#[allow(clippy::too_many_arguments)]
pub fn block_frame(
    py: Python<'_>,
    primary: &Bound<'_, PyAny>,
    secondary: &Bound<'_, PyAny>,
    tertiary: &Bound<'_, PyAny>,
    sigma: Option<f64>,
    robust: bool,
    threshold: f64,
    tip_radius: f64,
    min_face_angle_deg: f64,
    input_units: &str,
    units: Option<&str>,
) -> PyResult<BlockFrame> {
    let u = parsed(input_units, "input_units")?;
    let sets = [
        point_set(py, primary, None, u, "primary")?,
        point_set(py, secondary, None, u, "secondary")?,
        point_set(py, tertiary, None, u, "tertiary")?,
    ];
    let unit = output_unit(py, units, &sets.iter().collect::<Vec<_>>())?;
    let options = BlockOptions {
        fit: FitOptions::probe(
            sigma,
            robust.then_some(threshold),
            handeye::measure::fit::DEFAULT_MIN_ARC_DEG,
            tip_radius,
        ),
        min_face_angle_deg,
    };
    let faces = [0, 1, 2].map(|k| sets[k].points());
    let doc = py.detach(|| block_frame_out(faces, &options, unit)).map_err(to_py)?;
    json_of(&doc)?;
    Ok(BlockFrame { doc })
}

/// The flange frame from its end face, cylinder and an x-reference, as `handeye frame flange`.
#[pyfunction]
#[pyo3(signature = (face, cylinder, x_ref, *, sigma = None, robust = false, threshold = 3.0,
    min_arc_deg = handeye::measure::fit::DEFAULT_MIN_ARC_DEG, tip_radius = 0.0, min_xref_fraction = 0.1,
    input_units = "mm", units = None))]
#[allow(clippy::too_many_arguments)]
pub fn flange_frame(
    py: Python<'_>,
    face: &Bound<'_, PyAny>,
    cylinder: &Bound<'_, PyAny>,
    x_ref: &Bound<'_, PyAny>,
    sigma: Option<f64>,
    robust: bool,
    threshold: f64,
    min_arc_deg: f64,
    tip_radius: f64,
    min_xref_fraction: f64,
    input_units: &str,
    units: Option<&str>,
) -> PyResult<FlangeFrame> {
    let u = parsed(input_units, "input_units")?;
    let face = point_set(py, face, None, u, "face")?;
    let cylinder = point_set(py, cylinder, None, u, "cylinder")?;
    let x_ref = point_set(py, x_ref, None, u, "x_ref")?;
    let unit = output_unit(py, units, &[&face, &cylinder, &x_ref])?;
    let options = FlangeOptions {
        fit: FitOptions::probe(sigma, robust.then_some(threshold), min_arc_deg, tip_radius),
        min_xref_fraction,
    };
    let points = FlangePoints {
        face: face.points(),
        cylinder: cylinder.points(),
        x_ref: x_ref.points(),
    };
    let doc = py.detach(|| flange_frame_out(points, &options, unit)).map_err(to_py)?;
    json_of(&doc)?;
    Ok(FlangeFrame { doc })
}

/// A body's known points registered to the same points measured (by id, else by distances):
/// `parent_from_child`, as `handeye register`.
#[pyfunction]
#[pyo3(signature = (reference, measured, *, reference_ids = None, measured_ids = None, parent = "tracker",
    child = "body", sigma = None, match_tolerance = 0.5, input_units = "mm", units = None))]
#[allow(clippy::too_many_arguments)]
pub fn register(
    py: Python<'_>,
    reference: &Bound<'_, PyAny>,
    measured: &Bound<'_, PyAny>,
    reference_ids: Option<Vec<String>>,
    measured_ids: Option<Vec<String>>,
    parent: &str,
    child: &str,
    sigma: Option<f64>,
    match_tolerance: f64,
    input_units: &str,
    units: Option<&str>,
) -> PyResult<Registration> {
    let u = parsed(input_units, "input_units")?;
    let reference = point_set(py, reference, reference_ids, u, "reference")?;
    let measured = point_set(py, measured, measured_ids, u, "measured")?;
    let unit = output_unit(py, units, &[&reference, &measured])?;
    let options = RegisterOptions { sigma, match_tolerance };
    let names = (parent, child);
    let doc = py
        .detach(|| register_out(&reference.set, &measured.set, names, &options, unit))
        .map_err(to_py)?;
    warn(py, &doc.details.warnings)?;
    json_of(&doc)?;
    Ok(Registration { doc })
}

/// The board frame from probed points of the board: `tracker_from_board`, as `handeye frame
/// board`. `board` is a chessboard spec (`chessboard:COLSxROWS:SQUARE`, ids `i_j`) or a file of
/// the board's known points; `points` are matched by id, else by their distances.
#[pyfunction]
#[pyo3(signature = (board, points, *, ids = None, sigma = None, match_tolerance = 0.5, input_units = "mm",
    units = None))]
#[allow(clippy::too_many_arguments)]
pub fn board_frame(
    py: Python<'_>,
    board: &str,
    points: &Bound<'_, PyAny>,
    ids: Option<Vec<String>>,
    sigma: Option<f64>,
    match_tolerance: f64,
    input_units: &str,
    units: Option<&str>,
) -> PyResult<Registration> {
    let u = parsed(input_units, "input_units")?;
    let read = PointReadOptions {
        default_unit: u,
        format: None,
    };
    let known = board_points_of(board, "board", &read).map_err(input)?;
    let measured = point_set(py, points, ids, u, "points")?;
    let unit = output_unit(py, units, &[&measured])?;
    let options = RegisterOptions { sigma, match_tolerance };
    let doc = py
        .detach(|| board_frame_out(&known, &measured.set, &options, unit))
        .map_err(to_py)?;
    warn(py, &doc.details.warnings)?;
    json_of(&doc)?;
    Ok(Registration { doc })
}
