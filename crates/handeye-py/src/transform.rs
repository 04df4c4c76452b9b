//! `handeye.Transform`: a rigid transform with its frames in its name (`a_from_b`) and its
//! length unit; every rotation format of the library in and out; composition checks the frames.

use handeye::geometry::{DEFAULT_RIGID_TOLERANCE, RotationFormat, Se3};
use handeye::io::{LengthUnit, TransformOut, checked_value};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::arrays::{matrix, values, vector};
use crate::errors::{bad, input, to_py};

/// `parent_from_child`: maps coordinates in `child` to `parent`.
#[pyclass(module = "handeye", frozen, from_py_object)]
#[derive(Clone)]
pub struct Transform {
    /// The frame mapped into.
    #[pyo3(get)]
    pub parent: String,
    /// The frame mapped from.
    #[pyo3(get)]
    pub child: String,
    /// The transform, lengths in `unit`.
    pub se3: Se3,
    /// The unit its translation is given and returned in.
    pub unit: LengthUnit,
}

fn unit_of(units: &str) -> PyResult<LengthUnit> {
    units.parse().map_err(|e: handeye::InputError| input(e.item("units")))
}

fn format_of(name: &str) -> PyResult<RotationFormat> {
    name.parse().map_err(|e: handeye::InputError| input(e.item("format")))
}

impl Transform {
    /// A transform of frames `parent`, `child` from `se3` (lengths in `unit`).
    pub fn new(parent: &str, child: &str, se3: Se3, unit: LengthUnit) -> Self {
        Self {
            parent: parent.to_string(),
            child: child.to_string(),
            se3,
            unit,
        }
    }

    /// The library's transform document (its numbers exactly those of `se3`).
    fn out(&self) -> PyResult<TransformOut> {
        let mut t = TransformOut::new(&self.parent, &self.child, &self.se3, LengthUnit::Millimetre).map_err(to_py)?;
        t.units = self.unit;
        Ok(t)
    }

    /// A transform from its library document: checked rigid, its numbers kept as written.
    pub fn from_out(t: &TransformOut) -> PyResult<Self> {
        let m = nalgebra::Matrix4::from_fn(|i, j| t.matrix[i][j]);
        handeye::geometry::rigid_from_matrix(&m, DEFAULT_RIGID_TOLERANCE).map_err(input)?;
        Ok(Self::new(&t.parent, &t.child, Se3::from_matrix_unchecked(&m), t.units))
    }
}

#[pymethods]
impl Transform {
    /// From a 4×4 homogeneous matrix (rotation checked rigid, made exact).
    #[new]
    #[pyo3(signature = (matrix, parent, child, units = "mm"))]
    fn py_new(matrix: &Bound<'_, PyAny>, parent: &str, child: &str, units: &str) -> PyResult<Self> {
        let unit = unit_of(units)?;
        let se3 = crate::arrays::transform(matrix, "matrix")?;
        Ok(Self::new(parent, child, se3, unit))
    }

    /// From a rotation in a named format (`matrix`, `rotvec`, `quaternion_wxyz`,
    /// `quaternion_xyzw`, `euler:SEQ` in degrees, or a vendor's name) and a translation.
    #[staticmethod]
    #[pyo3(signature = (rotation, translation, parent, child, format = "matrix", units = "mm"))]
    fn from_rotation(
        rotation: &Bound<'_, PyAny>,
        translation: &Bound<'_, PyAny>,
        parent: &str,
        child: &str,
        format: &str,
        units: &str,
    ) -> PyResult<Self> {
        let unit = unit_of(units)?;
        let (_, v) = values(rotation, "rotation")?;
        let r = format_of(format)?
            .rotation(&v, DEFAULT_RIGID_TOLERANCE)
            .map_err(|e| input(e.item("rotation")))?;
        let t = crate::arrays::translation(translation, "translation")?;
        Ok(Self::new(parent, child, Se3::new(r, t), unit))
    }

    /// From a rotation vector (rad) and a translation.
    #[staticmethod]
    #[pyo3(signature = (rotvec, translation, parent, child, units = "mm"))]
    fn from_rotvec(
        rotvec: &Bound<'_, PyAny>,
        translation: &Bound<'_, PyAny>,
        parent: &str,
        child: &str,
        units: &str,
    ) -> PyResult<Self> {
        Self::from_rotation(rotvec, translation, parent, child, "rotvec", units)
    }

    /// From a unit quaternion (`order` "wxyz" or "xyzw") and a translation.
    #[staticmethod]
    #[pyo3(signature = (quaternion, translation, parent, child, order = "wxyz", units = "mm"))]
    fn from_quaternion(
        quaternion: &Bound<'_, PyAny>,
        translation: &Bound<'_, PyAny>,
        parent: &str,
        child: &str,
        order: &str,
        units: &str,
    ) -> PyResult<Self> {
        Self::from_rotation(
            quaternion,
            translation,
            parent,
            child,
            &format!("quaternion_{order}"),
            units,
        )
    }

    /// From Euler angles (degrees) of a named sequence (`xyz` extrinsic, `XYZ` intrinsic, …).
    #[staticmethod]
    #[pyo3(signature = (angles_deg, sequence, translation, parent, child, units = "mm"))]
    fn from_euler(
        angles_deg: &Bound<'_, PyAny>,
        sequence: &str,
        translation: &Bound<'_, PyAny>,
        parent: &str,
        child: &str,
        units: &str,
    ) -> PyResult<Self> {
        Self::from_rotation(
            angles_deg,
            translation,
            parent,
            child,
            &format!("euler:{sequence}"),
            units,
        )
    }

    /// The library's transform document as JSON text.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let t: TransformOut = serde_json::from_str(text).map_err(|e| {
            bad(
                format!("not a transform document: {e}"),
                "give the text of Transform.to_json()",
            )
        })?;
        Self::from_out(&t)
    }

    /// `parent_from_child`.
    #[getter]
    fn name(&self) -> String {
        format!("{}_from_{}", self.parent, self.child)
    }

    /// The length unit of the translation.
    #[getter]
    fn units(&self) -> &'static str {
        self.unit.name()
    }

    /// The 4×4 homogeneous matrix (translation in `units`).
    #[getter]
    fn matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        matrix(py, &self.se3.to_matrix())
    }

    /// The 3×3 rotation matrix.
    #[getter]
    fn rotation_matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        matrix(py, self.se3.rotation.matrix())
    }

    /// The translation, `units`.
    #[getter]
    fn translation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.se3.translation.as_slice())
    }

    /// The rotation vector θ·axis, rad.
    #[getter]
    fn rotvec<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.se3.rotvec().as_slice())
    }

    /// The rotation in a named format (see `from_rotation`).
    fn rotation<'py>(&self, py: Python<'py>, format: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(vector(py, &format_of(format)?.values(&self.se3.rotation)))
    }

    /// The unit quaternion, `order` "wxyz" or "xyzw".
    #[pyo3(signature = (order = "wxyz"))]
    fn quaternion<'py>(&self, py: Python<'py>, order: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.rotation(py, &format!("quaternion_{order}"))
    }

    /// Euler angles, degrees, of a named sequence.
    fn euler<'py>(&self, py: Python<'py>, sequence: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.rotation(py, &format!("euler:{sequence}"))
    }

    /// `child_from_parent`.
    fn inverse(&self) -> Self {
        Self::new(&self.child, &self.parent, self.se3.inverse(), self.unit)
    }

    /// The same transform with its translation shown in another unit.
    fn to_units(&self, units: &str) -> PyResult<Self> {
        let unit = unit_of(units)?;
        let se3 = self.se3.scale_translation(self.unit.in_mm() / unit.in_mm());
        Ok(Self::new(&self.parent, &self.child, se3, unit))
    }

    /// Points (N×3 or 3, `units`) of `child` in `parent`.
    fn apply<'py>(&self, py: Python<'py>, points: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (shape, v) = values(points, "points")?;
        if v.len() % 3 != 0 || shape.last() != Some(&3) {
            return Err(bad(format!("points have shape {shape:?}"), "give an N×3 array"));
        }
        let rows: Vec<Vec<f64>> = v
            .chunks(3)
            .map(|p| {
                let q = self.se3.transform_point(&nalgebra::Point3::new(p[0], p[1], p[2]));
                vec![q.x, q.y, q.z]
            })
            .collect();
        Ok(PyArray2::from_vec2(py, &rows)?)
    }

    /// `a_from_b @ b_from_c` is `a_from_c`; other frames or units are an `InputError`.
    fn __matmul__(&self, other: &Self) -> PyResult<Self> {
        if self.child != other.parent {
            return Err(bad(
                format!(
                    "{} @ {}: the frames do not chain ({} ≠ {})",
                    self.name(),
                    other.name(),
                    self.child,
                    other.parent
                ),
                "compose a_from_b @ b_from_c: the left child must be the right parent",
            ));
        }
        if self.unit != other.unit {
            return Err(bad(
                format!(
                    "{} is in {} but {} in {}",
                    self.name(),
                    self.unit,
                    other.name(),
                    other.unit
                ),
                "convert one with .to_units()",
            ));
        }
        Ok(Self::new(&self.parent, &other.child, self.se3 * other.se3, self.unit))
    }

    /// The library's transform document (matrix, rotvec, translation, quaternion) as JSON text.
    fn to_json(&self) -> PyResult<String> {
        Ok(checked_value(&self.out()?).map_err(to_py)?.to_string())
    }

    /// `to_json()` as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::results::loads(py, &self.to_json()?)
    }

    fn __repr__(&self) -> String {
        let t = self.se3.translation;
        let w = self.se3.rotvec();
        format!(
            "Transform({}, translation=[{:.6}, {:.6}, {:.6}] {}, rotvec=[{:.6}, {:.6}, {:.6}] rad)",
            self.name(),
            t.x,
            t.y,
            t.z,
            self.unit,
            w.x,
            w.y,
            w.z
        )
    }
}
