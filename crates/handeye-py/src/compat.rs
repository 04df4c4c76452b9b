//! The OpenCV-compatible functions: `calibrate_hand_eye` and `calibrate_robot_world_hand_eye`,
//! with `cv2.calibrateHandEye`'s and `cv2.calibrateRobotWorldHandEye`'s arguments, forms and
//! method constants. Each parses the arrays into a pose set, makes one library call and returns
//! OpenCV's arrays: with `variant="opencv"` (the default) OpenCV's formulations
//! ([`handeye::motion::opencv`]), with `variant="handeye"` the library's closed forms
//! ([`handeye::motion::solve_axxb`] / [`handeye::motion::solve_axyb`]); the checks run in both.

use handeye::geometry::Se3;
use handeye::io::LengthUnit;
use handeye::motion::{
    AxxbMethod, AxxbOptions, AxybMethod, CheckOptions, PosePair, PoseSet, Setup, opencv, solve_axxb, solve_axyb,
};
use numpy::PyArray2;
use pyo3::prelude::*;

use crate::arrays::{column, items, matrix, rotation, translation};
use crate::errors::{bad, input, to_py};

/// OpenCV's `CALIB_HAND_EYE_*` values, in order.
const HAND_EYE: [AxxbMethod; 5] = [
    AxxbMethod::Tsai,
    AxxbMethod::Park,
    AxxbMethod::Horaud,
    AxxbMethod::Andreff,
    AxxbMethod::Daniilidis,
];

/// OpenCV's `CALIB_ROBOT_WORLD_HAND_EYE_*` values, in order.
const ROBOT_WORLD: [AxybMethod; 2] = [AxybMethod::Shah, AxybMethod::Li];

type Array<'py> = Bound<'py, PyArray2<f64>>;

/// One method: an OpenCV constant (an int) or a name.
fn method<M: Copy + std::str::FromStr<Err = handeye::InputError>>(
    obj: &Bound<'_, PyAny>,
    constants: &[M],
    family: &str,
) -> PyResult<M> {
    if let Ok(k) = obj.extract::<i64>() {
        return usize::try_from(k)
            .ok()
            .and_then(|k| constants.get(k).copied())
            .ok_or_else(|| {
                bad(
                    format!("method {k} is not one of OpenCV's {family} constants"),
                    &format!(
                        "use handeye.{family}_* (0 to {}) or a method's name",
                        constants.len() - 1
                    ),
                )
            });
    }
    let name: String = obj.extract().map_err(|_| {
        bad(
            "the method is neither an int nor a str",
            "use a constant or a name such as \"park\"",
        )
    })?;
    name.parse::<M>().map_err(|e| input(e.item("method")))
}

/// The poses `(R_k, t_k)` of two parallel lists, lengths scaled to mm.
fn poses(rs: &Bound<'_, PyAny>, ts: &Bound<'_, PyAny>, what: (&str, &str), mm: f64) -> PyResult<Vec<Se3>> {
    let (rs, ts) = (items(rs, what.0)?, items(ts, what.1)?);
    if rs.len() != ts.len() {
        return Err(bad(
            format!("{} has {} entries but {} has {}", what.0, rs.len(), what.1, ts.len()),
            "give one rotation and one translation per station",
        ));
    }
    rs.iter()
        .zip(&ts)
        .enumerate()
        .map(|(k, (r, t))| {
            let r = rotation(r, &format!("{}[{k}]", what.0))?;
            let t = translation(t, &format!("{}[{k}]", what.1))?;
            Ok(Se3::new(r, t * mm))
        })
        .collect()
}

/// An eye-in-hand pose set of stations named by their list index (OpenCV's lists are
/// positional: station k is the k-th entry of each list).
fn pose_set(base_from_flange: Vec<Se3>, camera_from_target: Vec<Se3>, unit: LengthUnit) -> PyResult<PoseSet> {
    if base_from_flange.len() != camera_from_target.len() {
        return Err(bad(
            format!(
                "{} robot poses but {} camera poses",
                base_from_flange.len(),
                camera_from_target.len()
            ),
            "give one robot pose and one camera pose per station",
        ));
    }
    let pairs = base_from_flange
        .into_iter()
        .zip(camera_from_target)
        .enumerate()
        .map(|(k, (f, c))| PosePair::new(k.to_string(), f, c))
        .collect();
    PoseSet::new(Setup::EyeInHand, unit, pairs).map_err(input)
}

/// `(R, t)` of `x` (mm) in `unit`, t as a (3, 1) column.
fn rt<'py>(py: Python<'py>, x: &Se3, unit: LengthUnit) -> PyResult<(Array<'py>, Array<'py>)> {
    Ok((
        matrix(py, x.rotation.matrix())?,
        column(py, &(x.translation / unit.in_mm()))?,
    ))
}

/// `cv2.calibrateHandEye`: `(R_cam2gripper, t_cam2gripper)` from the gripper poses in the base
/// and the target poses in the camera.
#[pyfunction]
#[allow(non_snake_case, clippy::too_many_arguments)]
#[pyo3(signature = (R_gripper2base, t_gripper2base, R_target2cam, t_target2cam, method = None, *, units = "mm", variant = "opencv"))]
pub fn calibrate_hand_eye<'py>(
    py: Python<'py>,
    R_gripper2base: &Bound<'py, PyAny>,
    t_gripper2base: &Bound<'py, PyAny>,
    R_target2cam: &Bound<'py, PyAny>,
    t_target2cam: &Bound<'py, PyAny>,
    method: Option<&Bound<'py, PyAny>>,
    units: &str,
    variant: &str,
) -> PyResult<(Array<'py>, Array<'py>)> {
    let opencv_variant = self::variant(variant)?;
    let unit: LengthUnit = units.parse().map_err(|e: handeye::InputError| input(e.item("units")))?;
    let m = match method {
        Some(m) => self::method(m, &HAND_EYE, "CALIB_HAND_EYE")?,
        None => AxxbMethod::Tsai,
    };
    let mm = unit.in_mm();
    let base_from_flange = poses(R_gripper2base, t_gripper2base, ("R_gripper2base", "t_gripper2base"), mm)?;
    let camera_from_target = poses(R_target2cam, t_target2cam, ("R_target2cam", "t_target2cam"), mm)?;
    let set = pose_set(base_from_flange, camera_from_target, unit)?;
    let x = py
        .detach(|| match opencv_variant {
            true => opencv::hand_eye(&set, m, &CheckOptions::default()),
            false => solve_axxb(&set, m, &AxxbOptions::default()).map(|(s, _)| s.x),
        })
        .map_err(to_py)?;
    rt(py, &x, unit)
}

/// `cv2.calibrateRobotWorldHandEye`: `(R_base2world, t_base2world, R_gripper2cam,
/// t_gripper2cam)` from the world (target) poses in the camera and the base poses in the gripper.
#[pyfunction]
#[allow(non_snake_case, clippy::too_many_arguments)]
#[pyo3(signature = (R_world2cam, t_world2cam, R_base2gripper, t_base2gripper, method = None, *, units = "mm", variant = "opencv"))]
#[allow(clippy::type_complexity)]
pub fn calibrate_robot_world_hand_eye<'py>(
    py: Python<'py>,
    R_world2cam: &Bound<'py, PyAny>,
    t_world2cam: &Bound<'py, PyAny>,
    R_base2gripper: &Bound<'py, PyAny>,
    t_base2gripper: &Bound<'py, PyAny>,
    method: Option<&Bound<'py, PyAny>>,
    units: &str,
    variant: &str,
) -> PyResult<(Array<'py>, Array<'py>, Array<'py>, Array<'py>)> {
    let opencv_variant = self::variant(variant)?;
    let unit: LengthUnit = units.parse().map_err(|e: handeye::InputError| input(e.item("units")))?;
    let m = match method {
        Some(m) => self::method(m, &ROBOT_WORLD, "CALIB_ROBOT_WORLD_HAND_EYE")?,
        None => AxybMethod::Shah,
    };
    let mm = unit.in_mm();
    let camera_from_world = poses(R_world2cam, t_world2cam, ("R_world2cam", "t_world2cam"), mm)?;
    let flange_from_base = poses(R_base2gripper, t_base2gripper, ("R_base2gripper", "t_base2gripper"), mm)?;
    let base_from_flange = flange_from_base.iter().map(Se3::inverse).collect();
    let set = pose_set(base_from_flange, camera_from_world, unit)?;
    let (x, y) = py
        .detach(|| match opencv_variant {
            true => opencv::robot_world_hand_eye(&set, m, &CheckOptions::default()),
            false => solve_axyb(&set, m, &AxxbOptions::default()).map(|(s, _)| (s.x, s.consistency.y)),
        })
        .map_err(to_py)?;
    // X = flange_from_camera, Y = base_from_world; OpenCV returns world_from_base, camera_from_flange.
    let (r_bw, t_bw) = rt(py, &y.inverse(), unit)?;
    let (r_gc, t_gc) = rt(py, &x.inverse(), unit)?;
    Ok((r_bw, t_bw, r_gc, t_gc))
}

/// `true` for OpenCV's formulations (`"opencv"`), `false` for the library's (`"handeye"`).
fn variant(name: &str) -> PyResult<bool> {
    match name {
        "opencv" => Ok(true),
        "handeye" => Ok(false),
        _ => Err(bad(
            format!("unknown variant `{name}`"),
            "use \"opencv\" (OpenCV's formulations) or \"handeye\" (the library's closed forms)",
        )),
    }
}

/// The method constants with OpenCV's names and values.
pub fn add_constants(m: &Bound<'_, PyModule>) -> PyResult<()> {
    for (k, x) in HAND_EYE.iter().enumerate() {
        m.add(format!("CALIB_HAND_EYE_{}", x.name().to_uppercase()), k)?;
    }
    for (k, x) in ROBOT_WORLD.iter().enumerate() {
        m.add(format!("CALIB_ROBOT_WORLD_HAND_EYE_{}", x.name().to_uppercase()), k)?;
    }
    Ok(())
}
