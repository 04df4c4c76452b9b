//! NumPy arrays in and out: rotations, translations and 4×4 transforms.

use handeye::geometry::{DEFAULT_RIGID_TOLERANCE, Se3, project_to_rotation, so3};
use nalgebra::{Matrix3, Matrix4, Rotation3, Vector3};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArrayDyn};
use pyo3::prelude::*;

use crate::errors::{bad, input};

/// `obj` as float64 values with their shape (anything `numpy.asarray` takes).
pub fn values(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<(Vec<usize>, Vec<f64>)> {
    let np = obj.py().import("numpy")?;
    let a = np.call_method1("asarray", (obj, "float64")).map_err(|_| {
        bad(
            format!("{what} is not an array of numbers"),
            "pass a NumPy array or nested lists",
        )
    })?;
    let a: PyReadonlyArrayDyn<'_, f64> = a.extract()?;
    let shape = a.as_array().shape().to_vec();
    let v: Vec<f64> = a.as_array().iter().copied().collect();
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(bad(format!("{what} holds {x}, not a finite number"), "check the data"));
    }
    Ok((shape, v))
}

/// A rotation given as a 3×3 matrix or a rotation vector (3, (3, 1) or (1, 3)), as OpenCV takes
/// it; a matrix must be a rotation within the library's rigidity tolerance.
pub fn rotation(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Rotation3<f64>> {
    let (shape, v) = values(obj, what)?;
    match v.len() {
        9 if shape == [3, 3] => {
            let m = Matrix3::from_row_slice(&v);
            project_to_rotation(&m, DEFAULT_RIGID_TOLERANCE)
                .map(|(r, _)| r)
                .map_err(|e| input(e.item(what.to_string())))
        }
        3 => Ok(so3::exp(&Vector3::new(v[0], v[1], v[2]))),
        _ => Err(bad(
            format!("{what} has shape {shape:?}"),
            "give a 3×3 rotation matrix or a rotation vector of 3 values",
        )),
    }
}

/// A translation of 3 values ((3,), (3, 1) or (1, 3)).
pub fn translation(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vector3<f64>> {
    let (shape, v) = values(obj, what)?;
    if v.len() != 3 {
        return Err(bad(
            format!("{what} has shape {shape:?}"),
            "give 3 values (shape (3,) or (3, 1))",
        ));
    }
    Ok(Vector3::new(v[0], v[1], v[2]))
}

/// A rigid 4×4 matrix (last row 0 0 0 1, rotation within the rigidity tolerance).
pub fn transform(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Se3> {
    let (shape, v) = values(obj, what)?;
    if shape != [4, 4] {
        return Err(bad(
            format!("{what} has shape {shape:?}"),
            "give a 4×4 homogeneous matrix",
        ));
    }
    let m = Matrix4::from_row_slice(&v);
    handeye::geometry::rigid_from_matrix(&m, DEFAULT_RIGID_TOLERANCE)
        .map(|(t, _)| t)
        .map_err(|e| input(e.item(what.to_string())))
}

/// Every element of a sequence (a list, or the first axis of an array).
pub fn items<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<Vec<Bound<'py, PyAny>>> {
    obj.try_iter()
        .map_err(|_| {
            bad(
                format!("{what} is not a sequence"),
                "pass a list (one entry per station)",
            )
        })?
        .collect()
}

/// A matrix as a 2-D array.
pub fn matrix<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &nalgebra::SMatrix<f64, R, C>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows: Vec<Vec<f64>> = (0..R).map(|i| (0..C).map(|j| m[(i, j)]).collect()).collect();
    Ok(PyArray2::from_vec2(py, &rows)?)
}

/// A vector as a 1-D array.
pub fn vector<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A 3-vector as a (3, 1) column, as OpenCV returns translations.
pub fn column<'py>(py: Python<'py>, v: &Vector3<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let a = vector(py, v.as_slice());
    a.reshape([3, 1])
}
