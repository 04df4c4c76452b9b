//! Reading a results.json document: transforms, covariances and numbers, tolerant of fields
//! that are absent (older documents) or added (newer ones).

use nalgebra::{Matrix3, Matrix4, Matrix6, Vector3};
use serde_json::Value;

use crate::geometry::{Se3, so3};

/// A number.
pub fn f(v: &Value) -> Option<f64> {
    v.as_f64().filter(|x| x.is_finite())
}

/// Three numbers.
pub fn v3(v: &Value) -> Option<[f64; 3]> {
    let a = v.as_array()?;
    if a.len() != 3 {
        return None;
    }
    Some([f(&a[0])?, f(&a[1])?, f(&a[2])?])
}

/// A list of `[x, y]` pairs.
pub fn xy_list(v: &Value) -> Vec<(f64, f64)> {
    v.as_array()
        .map(|a| {
            a.iter()
                .filter_map(|p| {
                    let p = p.as_array()?;
                    Some((f(p.first()?)?, f(p.get(1)?)?))
                })
                .collect()
        })
        .unwrap_or_default()
}

/// The transform object inside an estimate (`{"transform": …}`) or the object itself.
pub fn transform_object(v: &Value) -> &Value {
    match v.get("transform") {
        Some(t) if t.is_object() => t,
        _ => v,
    }
}

/// The rigid transform (mm) of a transform object or estimate: its `matrix`, else its `rotvec`
/// and `translation`.
pub fn se3(v: &Value) -> Option<Se3> {
    let t = transform_object(v);
    let scale = match t.get("units").and_then(Value::as_str) {
        Some("m") => 1000.0,
        _ => 1.0,
    };
    if let Some(rows) = t.get("matrix").and_then(Value::as_array)
        && rows.len() == 4
    {
        let mut m = Matrix4::zeros();
        for (i, r) in rows.iter().enumerate() {
            let r = r.as_array()?;
            if r.len() != 4 {
                return None;
            }
            for j in 0..4 {
                m[(i, j)] = f(&r[j])?;
            }
        }
        return Some(Se3::from_matrix_unchecked(&m).scale_translation(scale));
    }
    let w = v3(t.get("rotvec")?)?;
    let p = v3(t.get("translation")?)?;
    Some(Se3::from_rotvec_translation(
        &Vector3::from(w),
        &(Vector3::from(p) * scale),
    ))
}

/// The covariance object of an estimate (`{"covariance": {...}}`), if present.
pub fn covariance_object(v: &Value) -> Option<&Value> {
    v.get("covariance").filter(|c| c.is_object())
}

/// The 6×6 covariance (left perturbation, `(ω [rad], v [mm])`) of an estimate.
pub fn covariance(v: &Value) -> Option<Matrix6<f64>> {
    let c = covariance_object(v)?;
    let rows = c.get("values")?.as_array()?;
    if rows.len() != 6 {
        return None;
    }
    let mut m = Matrix6::zeros();
    for (i, r) in rows.iter().enumerate() {
        let r = r.as_array()?;
        if r.len() != 6 {
            return None;
        }
        for j in 0..6 {
            m[(i, j)] = f(&r[j])?;
        }
    }
    Some(m)
}

/// Covariance of the translation vector `t` (mm²) of `T = exp(δ)·T̂`: `J Σ Jᵀ`, `J = [−t̂×, I]`.
pub fn translation_covariance(c: &Matrix6<f64>, t: &Vector3<f64>) -> Matrix3<f64> {
    let mut j = nalgebra::Matrix3x6::zeros();
    j.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-so3::hat(t)));
    j.fixed_view_mut::<3, 3>(0, 3).copy_from(&Matrix3::identity());
    j * c * j.transpose()
}

/// Covariance of the rotation perturbation ω (deg²).
pub fn rotation_covariance_deg(c: &Matrix6<f64>) -> Matrix3<f64> {
    c.fixed_view::<3, 3>(0, 0).into_owned() * (180.0 / std::f64::consts::PI).powi(2)
}

/// Per-axis 1σ of an estimate: rotation (deg) and translation (mm), from the document's
/// `std_rotation_deg` / `std_translation`, else computed from `values`.
pub fn sigmas(v: &Value) -> Option<([f64; 3], [f64; 3])> {
    let c = covariance_object(v)?;
    if let (Some(r), Some(t)) = (
        c.get("std_rotation_deg").and_then(v3),
        c.get("std_translation").and_then(v3),
    ) {
        return Some((r, t));
    }
    let m = covariance(v)?;
    let t = se3(v)?.translation;
    let tc = translation_covariance(&m, &t);
    let rc = rotation_covariance_deg(&m);
    Some((
        [0, 1, 2].map(|i| rc[(i, i)].max(0.0).sqrt()),
        [0, 1, 2].map(|i| tc[(i, i)].max(0.0).sqrt()),
    ))
}

/// The text at a JSON pointer, if it is a string.
pub fn s<'a>(doc: &'a Value, pointer: &str) -> Option<&'a str> {
    doc.pointer(pointer).and_then(Value::as_str)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn reads_matrix_or_rotvec_and_metres() {
        let a = json!({"transform": {"units": "mm", "matrix": [[1,0,0,10],[0,1,0,20],[0,0,1,30],[0,0,0,1]]}});
        assert_eq!(se3(&a).unwrap().translation, Vector3::new(10.0, 20.0, 30.0));
        let b = json!({"units": "m", "rotvec": [0, 0, 0], "translation": [0.01, 0.02, 0.03]});
        assert!((se3(&b).unwrap().translation - Vector3::new(10.0, 20.0, 30.0)).norm() < 1e-12);
        assert!(se3(&json!({"matrix": [[1]]})).is_none());
    }

    #[test]
    fn sigmas_from_values_when_not_given() {
        let mut values = vec![vec![0.0; 6]; 6];
        values[0][0] = 1e-6;
        values[5][5] = 4.0;
        let e = json!({"transform": {"rotvec": [0,0,0], "translation": [0,0,0]}, "covariance": {"values": values}});
        let (r, t) = sigmas(&e).unwrap();
        assert!((r[0] - 1e-3_f64.to_degrees()).abs() < 1e-12);
        assert!((t[2] - 2.0).abs() < 1e-12);
        assert!(sigmas(&json!({"transform": {}, "covariance": null})).is_none());
    }
}
