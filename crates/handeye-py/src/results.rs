//! The library's results as Python objects: each wraps the library's output type (the document
//! the command's `--json` prints), with `to_json()` / `to_dict()` its serialization, `from_json()`
//! its deserialization, and a few attributes read from it.

use handeye::camera::output::IntrinsicsOut;
use handeye::io::{TransformOut, checked_value};
use handeye::motion::output::MotionCalibrationOut;
use handeye::project::RunResults;
use pyo3::prelude::*;
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::errors::{bad, to_py};
use crate::transform::Transform;

/// `json.loads(text)`.
pub fn loads<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// The document as JSON text, every number checked finite.
pub fn json_of<T: Serialize>(doc: &T) -> PyResult<String> {
    Ok(checked_value(doc).map_err(to_py)?.to_string())
}

/// A document of type `T` from JSON text; `what` names it in the error.
pub fn parse<T: DeserializeOwned>(text: &str, what: &str) -> PyResult<T> {
    serde_json::from_str(text).map_err(|e| bad(format!("not a {what} document: {e}"), "give the text of to_json()"))
}

/// A transform of the document, if present.
fn transform(t: Option<&TransformOut>) -> PyResult<Option<Transform>> {
    t.map(Transform::from_out).transpose()
}

/// The `#[pymethods]` of a result class: the serialization methods every result class has,
/// then its own (`$($own)*`).
macro_rules! result_methods {
    ($class:ident, $doc:ty, $what:literal, { $($own:tt)* }) => {
        #[pymethods]
        impl $class {
            /// The library's document as JSON text (the command's `--json`).
            fn to_json(&self) -> PyResult<String> {
                json_of(&self.doc)
            }
            /// `to_json()` as a dict.
            fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                loads(py, &self.to_json()?)
            }
            /// The result from the text of `to_json()`.
            #[staticmethod]
            fn from_json(text: &str) -> PyResult<Self> {
                Ok(Self { doc: parse::<$doc>(text, $what)? })
            }
            fn __eq__(&self, other: &Self) -> bool {
                self.doc == other.doc
            }
            $($own)*
        }
    };
}

/// The AX=XB / AX=YB workflow's result (`handeye axxb --json`).
#[pyclass(module = "handeye", frozen)]
pub struct HandEyeResult {
    pub doc: MotionCalibrationOut,
}
result_methods!(HandEyeResult, MotionCalibrationOut, "hand-eye result", {
    /// X: `flange_from_camera` (eye-in-hand) or `base_from_camera` (eye-to-hand).
    #[getter]
    fn x(&self) -> PyResult<Option<Transform>> {
        transform(self.doc.x())
    }
    /// Y: `base_from_target` (eye-in-hand) or `flange_from_target` (eye-to-hand).
    #[getter]
    fn y(&self) -> PyResult<Option<Transform>> {
        transform(
            self.doc
                .base_from_target
                .as_ref()
                .or(self.doc.flange_from_target.as_ref()),
        )
    }
    /// X's 6×6 covariance (left perturbation, (ω rad, v `units`), parent frame), or None.
    #[getter]
    fn covariance<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, numpy::PyArray2<f64>>>> {
        let Some(c) = self.doc.x().and_then(|x| x.covariance.as_ref()) else {
            return Ok(None);
        };
        let rows: Vec<Vec<f64>> = c.values.iter().map(|r| r.to_vec()).collect();
        Ok(Some(numpy::PyArray2::from_vec2(py, &rows)?))
    }
    /// The method of the result (`result_method`: with `method="all"`, the one reported).
    #[getter]
    #[allow(clippy::misnamed_getters)]
    fn method(&self) -> &str {
        &self.doc.result_method
    }
    /// The result passed the consistency test.
    #[getter]
    fn consistent(&self) -> bool {
        self.doc.consistent
    }
    /// The residual of each pair against Y: a dict by pair id of (rotation_deg, translation).
    #[getter]
    fn residuals(&self) -> std::collections::BTreeMap<String, (f64, f64)> {
        let r = &self.doc.residuals.pairs;
        r.iter()
            .map(|p| (p.id.clone(), (p.rotation_deg, p.translation)))
            .collect()
    }
    /// The checks on all pairs (the document's `checks`).
    #[getter]
    fn checks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        loads(py, &json_of(&self.doc.checks)?)
    }
    /// The pairs rejected as outliers: a dict by pair id of (rotation_deg, translation).
    #[getter]
    fn rejected(&self) -> std::collections::BTreeMap<String, (f64, f64)> {
        let r = &self.doc.rejected;
        r.iter()
            .map(|p| (p.id.clone(), (p.rotation_deg, p.translation)))
            .collect()
    }
    fn __repr__(&self) -> String {
        let x = self.doc.x().map_or("no X".to_string(), summary);
        format!(
            "HandEyeResult({}, method={}, {}, rms {:.4}° / {:.4} {}, {} pairs, {} rejected, consistent={})",
            self.doc.setup,
            self.doc.result_method,
            x,
            self.doc.residuals.rms_rotation_deg,
            self.doc.residuals.rms_translation,
            self.doc.units,
            self.doc.residuals.pairs.len(),
            self.doc.rejected.len(),
            self.doc.consistent
        )
    }
});

/// `name t=[…] unit`.
fn summary(t: &TransformOut) -> String {
    let p = t.translation;
    format!(
        "{}_from_{} t=[{:.4}, {:.4}, {:.4}] {}",
        t.parent, t.child, p[0], p[1], p[2], t.units
    )
}

/// A project's results (`handeye run`'s results.json).
#[pyclass(module = "handeye", frozen)]
pub struct RunResult {
    pub doc: RunResults,
}
result_methods!(RunResult, RunResults, "results.json", {
    /// The static method's `flange_from_camera`.
    #[getter]
    fn flange_from_camera(&self) -> PyResult<Transform> {
        Transform::from_out(&self.doc.static_result.flange_from_camera)
    }
    fn __repr__(&self) -> String {
        format!(
            "RunResult({}, {}, {} configurations, {} skipped)",
            self.doc.project,
            summary(&self.doc.static_result.flange_from_camera),
            self.doc.configurations.len(),
            self.doc.skipped.len()
        )
    }
});

/// A camera calibration (`handeye intrinsics --json`).
#[pyclass(module = "handeye", frozen)]
pub struct CameraCalibration {
    pub doc: IntrinsicsOut,
}
result_methods!(CameraCalibration, IntrinsicsOut, "intrinsics", {
    /// The 3×3 camera matrix, px.
    #[getter]
    fn camera_matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let rows: Vec<Vec<f64>> = self.doc.camera_matrix.iter().map(|r| r.to_vec()).collect();
        Ok(numpy::PyArray2::from_vec2(py, &rows)?)
    }
    /// The distortion coefficients, OpenCV's order.
    #[getter]
    fn dist_coeffs<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        numpy::PyArray1::from_slice(py, &self.doc.dist_coeffs)
    }
    /// The RMS reprojection error, px.
    #[getter]
    fn rms_px(&self) -> f64 {
        self.doc.rms_px
    }
    fn __repr__(&self) -> String {
        let k = self.doc.camera_matrix;
        format!(
            "CameraCalibration(fx={:.3}, fy={:.3}, cx={:.3}, cy={:.3}, {} distortion, rms {:.4} px, {} views)",
            k[0][0],
            k[1][1],
            k[0][2],
            k[1][2],
            self.doc.distortion_model,
            self.doc.rms_px,
            self.doc.per_view.len()
        )
    }
});
