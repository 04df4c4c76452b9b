//! Printing results for people (text) and programs (JSON), and writing output files.

use std::path::Path;

use handeye::Error;
use handeye::geometry::{Se3, quaternion, so3};
pub use handeye::io::json_text;
use handeye::io::{LengthUnit, transform_to_json, write_output};
use serde_json::Value;

/// A transform as text: the 4×4 matrix, rotation vector with angle, translation, quaternion.
pub fn transform_text(title: &str, se3_mm: &Se3, unit: LengthUnit) -> String {
    let t = se3_mm.scale_translation(1.0 / unit.in_mm());
    let m = t.to_matrix();
    let w = so3::log(&t.rotation);
    let q = quaternion::wxyz_from_rotation(&t.rotation);
    let digits = if unit == LengthUnit::Metre { 6 } else { 3 };
    let mut s = format!("{title} ({unit})\n");
    for r in 0..4 {
        s += &format!(
            "  [{:>10.6} {:>10.6} {:>10.6} {:>12.*}]\n",
            m[(r, 0)],
            m[(r, 1)],
            m[(r, 2)],
            digits,
            m[(r, 3)]
        );
    }
    s += &format!(
        "  {:<18} [{:.6}, {:.6}, {:.6}]  angle {:.4}°\n",
        "rotvec (rad)",
        w.x,
        w.y,
        w.z,
        w.norm().to_degrees()
    );
    s += &format!(
        "  {:<18} [{:.*}, {:.*}, {:.*}]\n",
        format!("translation ({unit})"),
        digits,
        t.translation.x,
        digits,
        t.translation.y,
        digits,
        t.translation.z
    );
    s += &format!(
        "  {:<18} [{:.6}, {:.6}, {:.6}, {:.6}]\n",
        "quaternion_wxyz", q[0], q[1], q[2], q[3]
    );
    s
}

/// [`json_text`] of a typed document (the serialization of a library type).
pub fn json_of<T: serde::Serialize>(doc: &T) -> String {
    json_text(&serde_json::to_value(doc).expect("output types serialize to JSON"))
}

/// Write a single transform file (JSON, or YAML for `.yaml`/`.yml`) atomically, never over one of
/// the command's `inputs`.
pub fn write_transform(
    path: &Path,
    parent: &str,
    child: &str,
    se3_mm: &Se3,
    unit: LengthUnit,
    inputs: &[&Path],
) -> Result<(), Error> {
    let v = transform_to_json(Some(parent), Some(child), se3_mm, unit)?;
    let yaml = matches!(path.extension().and_then(|e| e.to_str()), Some("yaml" | "yml"));
    let text = if yaml { yaml_text(&v) } else { json_text(&v) };
    write_output(path, text.as_bytes(), inputs)
}

/// Write a transform object as a transform file (JSON, or YAML for `.yaml`/`.yml`) atomically,
/// without its covariance (as [`write_transform`] writes it), never over one of the command's `inputs`.
pub fn write_transform_out(path: &Path, t: &handeye::io::TransformOut, inputs: &[&Path]) -> Result<(), Error> {
    let t = handeye::io::TransformOut {
        covariance: None,
        ..t.clone()
    };
    let v = serde_json::to_value(&t).expect("a transform serializes");
    let yaml = matches!(path.extension().and_then(|e| e.to_str()), Some("yaml" | "yml"));
    let text = if yaml { yaml_text(&v) } else { json_text(&v) };
    write_output(path, text.as_bytes(), inputs)
}

/// YAML for a transform object, written by hand (flow lists keep matrices readable).
fn yaml_text(v: &Value) -> String {
    let mut s = String::new();
    if let Value::Object(map) = v {
        for (k, val) in map {
            match val {
                Value::Array(rows) if rows.first().is_some_and(Value::is_array) => {
                    s += &format!("{k}:\n");
                    for row in rows {
                        s += &format!("  - {row}\n");
                    }
                }
                other => s += &format!("{k}: {other}\n"),
            }
        }
    }
    s
}

pub use handeye::uncertainty::frame_sigmas;

/// Standard deviations of a frame as one text line (lengths with 4 decimals in mm, 6 in m).
pub fn frame_sigmas_text(covariance: &nalgebra::Matrix6<f64>, se3_mm: &Se3, unit: LengthUnit) -> String {
    let (rot, trans) = frame_sigmas(covariance, se3_mm);
    let s = 1.0 / unit.in_mm();
    let d = if unit == LengthUnit::Metre { 6 } else { 4 };
    format!(
        "  {:<18} rotation [{:.4}, {:.4}, {:.4}]°  origin [{:.d$}, {:.d$}, {:.d$}] {unit}\n",
        "std (1σ)",
        rot.x.to_degrees(),
        rot.y.to_degrees(),
        rot.z.to_degrees(),
        trans.x * s,
        trans.y * s,
        trans.z * s
    )
}

/// The table of a cross-validation's `z`: name, RMS, largest, share over 2.
pub fn z_table(rows: &[handeye::camera::crossval::ParameterZOut]) -> String {
    let mut text = format!("  {:<6} {:>7} {:>8} {:>8}\n", "", "RMS z", "max |z|", "|z| > 2");
    for p in rows {
        text += &format!(
            "  {:<6} {:>7.2} {:>8.2} {:>7.0} %\n",
            p.name,
            p.rms_z,
            p.max_abs_z,
            100.0 * p.fraction_over_2
        );
    }
    text
}
