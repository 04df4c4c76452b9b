//! Pose streams: a robot's or a camera's poses stamped on that stream's own clock, read from a
//! stream file (format in docs/formats.md, section Pose streams), and the robot's pose at any
//! time inside its stream by interpolation on SE(3).
//!
//! **CSV**, one row per sample, with `# key: value` lines first:
//! ```text
//! # units: mm
//! # pose: quaternion_wxyz
//! t,x,y,z,qw,qx,qy,qz
//! 0.000,512.3,-40.1,600.0,1,0,0,0
//! ```
//! `t` in seconds; then x, y, z and the rotation values of the format (`rotvec` 3,
//! `quaternion_wxyz` 4, `matrix` 9, `euler:SEQ` 3 in degrees, vendor formats). **JSON or YAML**:
//! `{"units": "mm", "pose": "quaternion_wxyz", "samples": [[t, x, y, z, …], …]}`, each sample
//! the same values as a CSV row. Times must increase strictly; at most [`MAX_STREAM_SAMPLES`]
//! samples.

use std::path::Path;

use nalgebra::Vector3;
use serde_json::Value;

use crate::error::InputError;
use crate::geometry::{RotationFormat, Se3};
use crate::io::document::{self, Syntax};
use crate::io::{LengthUnit, ReadOptions};

/// The most samples a stream file may hold (an hour at 500 Hz is 1.8 million).
pub const MAX_STREAM_SAMPLES: usize = 2_000_000;

/// A sampled interval of the robot stream longer than this many median sample intervals is a
/// gap: no pose is interpolated inside it.
pub const GAP_FACTOR: f64 = 3.0;

/// Poses stamped on one clock, times strictly increasing, lengths in mm.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseStream {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// The poses (`base_from_flange` for a robot, `camera_from_target` for a camera), mm.
    pub poses: Vec<Se3>,
    /// The unit the file was written in.
    pub unit: LengthUnit,
}

impl PoseStream {
    /// A stream, refusing fewer than 2 samples, non-increasing or non-finite times, and more
    /// than [`MAX_STREAM_SAMPLES`].
    pub fn new(t: Vec<f64>, poses: Vec<Se3>, unit: LengthUnit) -> Result<Self, InputError> {
        if t.len() != poses.len() || t.len() < 2 {
            return Err(InputError::new(format!(
                "a stream needs at least 2 samples with one time each ({} times, {} poses)",
                t.len(),
                poses.len()
            )));
        }
        if t.len() > MAX_STREAM_SAMPLES {
            return Err(
                InputError::new(format!("{} samples; the limit is {MAX_STREAM_SAMPLES}", t.len()))
                    .help("split the log, or keep every k-th sample"),
            );
        }
        for (k, w) in t.windows(2).enumerate() {
            if !(w[0].is_finite() && w[1].is_finite() && w[1] > w[0]) {
                return Err(
                    InputError::new(format!("the times do not increase strictly ({} then {})", w[0], w[1]))
                        .item(format!("sample {}", k + 2))
                        .help("sort the samples by time and remove duplicates"),
                );
            }
        }
        Ok(Self { t, poses, unit })
    }

    /// The median interval between samples, s.
    pub fn median_interval(&self) -> f64 {
        let d: Vec<f64> = self.t.windows(2).map(|w| w[1] - w[0]).collect();
        crate::stats::median(&d)
    }

    /// The pose at time `t` by the SE(3) geodesic between the samples around it,
    /// `T_k·exp(u·log(T_k⁻¹·T_{k+1}))`; `None` outside the stream or inside a gap (an interval
    /// longer than `max_interval`).
    pub fn at(&self, t: f64, max_interval: f64) -> Option<Se3> {
        let n = self.t.len();
        if !(self.t[0]..=self.t[n - 1]).contains(&t) {
            return None;
        }
        let k = self.t.partition_point(|&s| s <= t).clamp(1, n - 1) - 1;
        let (t0, t1) = (self.t[k], self.t[k + 1]);
        if t1 - t0 > max_interval {
            return None;
        }
        let u = (t - t0) / (t1 - t0);
        let step = (self.poses[k].inverse() * self.poses[k + 1]).log();
        Some(self.poses[k] * Se3::exp(&(step * u)))
    }
}

/// Read a stream file: CSV by its extension `.csv`, else JSON or YAML (module documentation).
pub fn read_pose_stream(path: &Path, options: &ReadOptions) -> Result<PoseStream, InputError> {
    let text = document::read_text(path)?;
    let is_csv = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    if is_csv {
        parse_pose_stream_csv(&text, options)
    } else {
        let root = document::parse(&text, Syntax::of(path, &text), path)?;
        parse_pose_stream(&root, options)
    }
    .map_err(|e| e.file(path))
}

/// The number of values of a sample: t, x, y, z and the rotation's.
fn sample_width(f: &RotationFormat) -> usize {
    4 + match f {
        RotationFormat::Matrix => 9,
        RotationFormat::Quaternion(_) => 4,
        RotationFormat::Vendor(v) => v.rotation_len(),
        _ => 3,
    }
}

/// One sample's values into `(t, pose in mm)`.
fn sample(
    values: &[f64],
    f: &RotationFormat,
    unit: LengthUnit,
    options: &ReadOptions,
) -> Result<(f64, Se3), InputError> {
    let r = f.rotation(&values[4..], options.rigid_tolerance)?;
    let p = Vector3::new(values[1], values[2], values[3]) * unit.in_mm();
    Ok((values[0], Se3::new(r, p)))
}

fn missing_format() -> InputError {
    InputError::new("the stream does not name its rotation format").help(
        "add `# pose: FORMAT` (CSV) or \"pose\": \"FORMAT\" (rotvec, quaternion_wxyz, matrix, euler:xyz, kuka, …)",
    )
}

/// A CSV stream (module documentation).
pub fn parse_pose_stream_csv(text: &str, options: &ReadOptions) -> Result<PoseStream, InputError> {
    let mut unit = LengthUnit::Millimetre;
    let mut format: Option<RotationFormat> = None;
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
    let (header_line, header) = loop {
        let Some((n, line)) = lines.next() else {
            return Err(InputError::new("the stream has no header row").help("add `t,x,y,z,<rotation values>`"));
        };
        let Some(meta) = line.trim().strip_prefix('#') else {
            break (n + 1, line);
        };
        let Some((k, v)) = meta.split_once(':') else { continue };
        let at = |e: InputError| e.item(format!("line {}", n + 1));
        match k.trim() {
            "units" => unit = v.trim().parse().map_err(at)?,
            "pose" => format = Some(v.trim().parse().map_err(at)?),
            _ => {}
        }
    };
    let format = format.ok_or_else(missing_format)?;
    let width = sample_width(&format);
    let columns = header.split(',').count();
    if !header.trim().to_ascii_lowercase().starts_with('t') || columns != width {
        return Err(InputError::new(format!(
            "the header has {columns} columns; expected t, x, y, z and {} for the rotation ({format})",
            width - 4
        ))
        .item(format!("line {header_line}")));
    }
    let (mut t, mut poses) = (Vec::new(), Vec::new());
    for (n, line) in lines {
        if line.trim_start().starts_with('#') {
            continue;
        }
        if t.len() >= MAX_STREAM_SAMPLES {
            return Err(InputError::new(format!("more than {MAX_STREAM_SAMPLES} samples"))
                .item(format!("line {}", n + 1))
                .help("split the log, or keep every k-th sample"));
        }
        let at = |e: InputError| e.item(format!("line {}", n + 1));
        let values: Vec<f64> = line
            .split(',')
            .map(|c| {
                c.trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| InputError::new(format!("`{}` is not a finite number", c.trim())))
            })
            .collect::<Result<_, _>>()
            .map_err(at)?;
        if values.len() != width {
            return Err(at(InputError::new(format!(
                "{} values, the header has {width}",
                values.len()
            ))));
        }
        let (ti, p) = sample(&values, &format, unit, options).map_err(at)?;
        t.push(ti);
        poses.push(p);
    }
    PoseStream::new(t, poses, unit)
}

/// A JSON or YAML stream (module documentation).
pub fn parse_pose_stream(root: &Value, options: &ReadOptions) -> Result<PoseStream, InputError> {
    let unit = match root.get("units") {
        Some(u) => document::string(u)?.parse().map_err(|e: InputError| e.item("units"))?,
        None => LengthUnit::Millimetre,
    };
    let format: RotationFormat = document::string(root.get("pose").ok_or_else(missing_format)?)?
        .parse()
        .map_err(|e: InputError| e.item("pose"))?;
    let samples = root
        .get("samples")
        .and_then(Value::as_array)
        .ok_or_else(|| InputError::new("no `samples` list").help("give \"samples\": [[t, x, y, z, …], …]"))?;
    if samples.len() > MAX_STREAM_SAMPLES {
        return Err(
            InputError::new(format!("{} samples; the limit is {MAX_STREAM_SAMPLES}", samples.len()))
                .item("samples")
                .help("split the log, or keep every k-th sample"),
        );
    }
    let width = sample_width(&format);
    let (mut t, mut poses) = (Vec::new(), Vec::new());
    for (k, s) in samples.iter().enumerate() {
        let at = |e: InputError| e.item(format!("samples[{k}]"));
        let values = document::numbers(s, width).map_err(at)?;
        let (ti, p) = sample(&values, &format, unit, options).map_err(at)?;
        t.push(ti);
        poses.push(p);
    }
    PoseStream::new(t, poses, unit)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_and_json_streams_read_the_same_and_interpolate_on_se3() {
        let csv = "# units: m\n# pose: rotvec\nt,x,y,z,rx,ry,rz\n0.0,0.1,0,0,0,0,0\n0.5,0.2,0,0,0,0,1.0\n";
        let a = parse_pose_stream_csv(csv, &ReadOptions::default()).unwrap();
        let json: Value = serde_json::from_str(
            r#"{"units": "m", "pose": "rotvec", "samples": [[0.0,0.1,0,0,0,0,0],[0.5,0.2,0,0,0,0,1.0]]}"#,
        )
        .unwrap();
        let b = parse_pose_stream(&json, &ReadOptions::default()).unwrap();
        assert_eq!(a, b);
        assert!((a.poses[1].translation.x - 200.0).abs() < 1e-9);
        // Half-way along the screw: half the rotation, and the geodesic's translation.
        let mid = a.at(0.25, 1.0).unwrap();
        let expected = a.poses[0] * Se3::exp(&((a.poses[0].inverse() * a.poses[1]).log() * 0.5));
        assert!((mid.to_matrix() - expected.to_matrix()).abs().max() < 1e-12);
        assert!((crate::geometry::so3::angle(&mid.rotation) - 0.5).abs() < 1e-12);
        assert!(a.at(0.6, 1.0).is_none() && a.at(0.25, 0.4).is_none());
    }

    #[test]
    fn bad_streams_are_refused_with_the_line() {
        let o = ReadOptions::default();
        let e =
            parse_pose_stream_csv("# pose: rotvec\nt,x,y,z,rx,ry,rz\n0,0,0,0,0,0,0\n0,1,0,0,0,0,0\n", &o).unwrap_err();
        assert!(e.to_string().contains("increase"), "{e}");
        let e = parse_pose_stream_csv("t,x,y,z,rx,ry,rz\n0,0,0,0,0,0,0\n", &o).unwrap_err();
        assert!(e.to_string().contains("rotation format"), "{e}");
        let e = parse_pose_stream_csv("# pose: rotvec\nt,x,y,z,rx,ry,rz\n0,0,0,0,0,0\n", &o).unwrap_err();
        assert!(e.to_string().contains("line 3"), "{e}");
    }
}
