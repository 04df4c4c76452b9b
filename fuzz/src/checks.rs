//! The parse-and-check functions the fuzz targets call on raw bytes, shared with the replay test
//! `crates/handeye/tests/fuzz_corpus.rs` (which includes this file by path).
//!
//! Each function feeds the bytes (as UTF-8 text, or as an image) to every public parser of one
//! file kind and asserts the invariant: the parser returns `Err`, or `Ok` with every number
//! finite and within the limits of docs/checks.md ("Input limits"). A panic is a failure.

use std::path::Path;

use handeye::board::BoardSpec;
use handeye::camera::file::{CameraFile, parse_camera};
use handeye::camera::model::{MAX_DISTORTION, MAX_PIXELS};
use handeye::geometry::Se3;
use handeye::io::document::{self, Syntax};
use handeye::io::transform_file::{MAX_ANGLE_RAD, MAX_LENGTH_MM, ReadOptions, parse_transforms};
use handeye::measure::points::{PointFormat, PointReadOptions, PointSet, parse_points};
use handeye::motion::pairs_file as pairs;
use handeye::motion::{PoseSet, Setup};
use handeye::robot::KinematicModel;

/// A translation read within ±`MAX_LENGTH_MM` per component may come out rotated (an inverse):
/// its norm is then at most √3·`MAX_LENGTH_MM`.
const MAX_NORM_MM: f64 = 1.7320508075688772 * MAX_LENGTH_MM * (1.0 + 1e-12);

/// The syntaxes a JSON/YAML text is tried as: by content, and forced to each.
const NAMES: [&str; 3] = ["fuzz", "fuzz.json", "fuzz.yaml"];

fn text(data: &[u8]) -> Option<&str> {
    std::str::from_utf8(data).ok()
}

/// A length in mm read from a file: finite and within ±`limit`.
pub fn assert_length(x: f64, limit: f64, what: &str) {
    assert!(x.is_finite() && x.abs() <= limit, "{what}: {x} mm is outside ±{limit}");
}

/// A rigid transform: finite, translation within the length limit, rotation orthonormal with
/// determinant +1 (to 1e-6).
pub fn assert_se3(se3: &Se3, limit_mm: f64, what: &str) {
    let t = se3.translation;
    assert!(
        t.iter().all(|x| x.is_finite()),
        "{what}: translation {t:?} is not finite"
    );
    assert!(
        t.norm() <= limit_mm,
        "{what}: translation {t:?} is beyond {limit_mm} mm"
    );
    let r = se3.rotation.matrix();
    assert!(r.iter().all(|x| x.is_finite()), "{what}: rotation {r:?} is not finite");
    let off = (r.transpose() * r - nalgebra::Matrix3::identity()).abs().max();
    assert!(off < 1e-6, "{what}: rotation is not orthonormal (|RᵀR − I| = {off})");
    let det = r.determinant();
    assert!((det - 1.0).abs() < 1e-6, "{what}: rotation has determinant {det}");
}

/// Transform files, JSON and YAML (`io::transform_file::parse_transforms`).
pub fn transform_file(data: &[u8]) {
    let Some(text) = text(data) else { return };
    for name in NAMES {
        let path = Path::new(name);
        if let Ok(file) = parse_transforms(text, Syntax::of(path, text), path, &ReadOptions::default()) {
            assert!(!file.records.is_empty(), "Ok with no transform");
            for r in &file.records {
                assert_se3(&r.se3, MAX_NORM_MM, &r.item);
            }
        }
    }
}

/// Every point finite and within ±`MAX_LENGTH_MM`.
pub fn assert_points(set: &PointSet) {
    for p in &set.points {
        for x in p.position.iter() {
            assert_length(*x, MAX_LENGTH_MM, &format!("point at line {}", p.line));
        }
    }
}

/// Point files in every format, detected and forced (`measure::points::parse_points`).
pub fn points(data: &[u8]) {
    let Some(text) = text(data) else { return };
    let formats = [
        None,
        Some(PointFormat::Csv),
        Some(PointFormat::Whitespace),
        Some(PointFormat::Nist),
    ];
    for (name, format) in ["fuzz.txt", "fuzz.csv", "fuzz.txt", "fuzz.ds"].into_iter().zip(formats) {
        let options = PointReadOptions {
            format,
            ..PointReadOptions::default()
        };
        if let Ok(set) = parse_points(text, Path::new(name), &options) {
            assert_points(&set);
        }
    }
}

/// Every pair's two transforms valid (see [`assert_se3`]); `limit_mm` bounds the translations.
pub fn assert_pose_set(set: &PoseSet, limit_mm: f64) {
    for p in &set.pairs {
        assert_se3(&p.base_from_flange, limit_mm, &format!("{}.base_from_flange", p.id));
        assert_se3(
            &p.camera_from_target,
            MAX_NORM_MM,
            &format!("{}.camera_from_target", p.id),
        );
        if let Some(c) = &p.camera_covariance {
            assert!(c.iter().all(|x| x.is_finite()), "{}: covariance not finite", p.id);
        }
    }
}

/// A `base_from_flange` computed by forward kinematics sums up to this many joints' lengths.
const MAX_FK_NORM_MM: f64 = 64.0 * 3.0 * MAX_NORM_MM;

/// Pose-pairs files: JSON/YAML, CSV, and the importers' formats (MoveIt, camodocal, ViSP pose
/// vectors, AUBO) (`motion::pairs_file`).
pub fn pairs(data: &[u8]) {
    let Some(text) = text(data) else { return };
    let options = ReadOptions::default();
    for name in NAMES {
        let path = Path::new(name);
        if let Ok(root) = document::parse(text, Syntax::of(path, text), path)
            && let Ok(set) = pairs::parse_pose_pairs(&root, None, &options)
        {
            assert_pose_set(&set, MAX_FK_NORM_MM);
        }
    }
    if let Ok(set) = pairs::parse_pose_pairs_csv(text, &options) {
        assert_pose_set(&set, MAX_FK_NORM_MM);
    }
    for setup in [Setup::EyeInHand, Setup::EyeToHand] {
        if let Ok(set) = pairs::parse_aubo(text, setup) {
            assert_pose_set(&set, MAX_NORM_MM);
        }
    }
    let path = Path::new("fuzz");
    if let Ok(f) = pairs::parse_moveit(text, path, Setup::EyeInHand) {
        assert_pose_set(&f.set, MAX_NORM_MM);
    }
    if let Ok(f) = pairs::parse_camodocal(text, path, Setup::EyeToHand, &options) {
        assert_pose_set(&f.set, MAX_NORM_MM);
    }
    if let Ok(se3) = pairs::parse_visp_pose_vector(text, path) {
        assert_se3(&se3, MAX_NORM_MM, "ViSP pose vector");
    }
}

/// Intrinsics finite and within ±`MAX_PIXELS`, distortion within ±`MAX_DISTORTION`.
pub fn assert_camera(file: &CameraFile) {
    let c = &file.camera;
    for (name, v) in [("fx", c.fx), ("fy", c.fy), ("cx", c.cx), ("cy", c.cy)] {
        assert!(v.is_finite() && v.abs() <= MAX_PIXELS, "{name} = {v}");
    }
    for (k, v) in c.distortion.iter().enumerate() {
        assert!(v.is_finite() && v.abs() <= MAX_DISTORTION, "distortion[{k}] = {v}");
    }
    if let Some(rms) = file.rms_px {
        assert!(rms.is_finite(), "rms {rms}");
    }
}

/// Camera files: OpenCV YAML, ROS YAML, JSON, ViSP XML (`camera::file::parse_camera`).
pub fn camera(data: &[u8]) {
    let Some(text) = text(data) else { return };
    for name in NAMES {
        if let Ok(file) = parse_camera(text, Path::new(name)) {
            assert_camera(&file);
        }
    }
}

/// The boards a corner file is read for: the file's own `board` must agree with it.
const CORNER_BOARDS: [(usize, usize); 2] = [(8, 6), (2, 2)];

/// Corner files (`board::corner_file::parse_corner_file`): every corner finite and on the board.
pub fn corner_file(data: &[u8]) {
    let Some(text) = text(data) else { return };
    for (cols, rows) in CORNER_BOARDS {
        let board = BoardSpec::chessboard(cols, rows, Some(30.0)).expect("a valid board");
        let Ok(list) = handeye::board::parse_corner_file(text, Path::new("dir/corners.json"), &board) else {
            continue;
        };
        for d in &list {
            for c in &d.corners {
                assert!(
                    c.col < cols && c.row < rows,
                    "{}: corner ({}, {}) is off the board",
                    d.path.display(),
                    c.col,
                    c.row
                );
                assert!(
                    c.position.iter().all(|x| x.is_finite()),
                    "{}: corner {:?}",
                    d.path.display(),
                    c.position
                );
                if let Some(cov) = c.covariance {
                    assert!(
                        cov.iter().all(|x| x.is_finite()),
                        "{}: covariance {cov:?}",
                        d.path.display()
                    );
                }
            }
            if let Some(s) = d.sharpness_px {
                assert!(s.is_finite(), "{}: sharpness {s}", d.path.display());
            }
        }
    }
}

/// Project files (`project::file::parse_project`): no panic.
pub fn project(data: &[u8]) {
    let Some(text) = text(data) else { return };
    let _ = handeye::project::file::parse_project(text, Path::new("dir/project.toml"));
}

/// A kinematic model: lengths within ±`MAX_LENGTH_MM`, angles within ±`MAX_ANGLE_RAD`,
/// directions ±1, couplings to existing joints, base and tool valid.
pub fn assert_model(m: &KinematicModel) {
    for (k, j) in m.joints.iter().enumerate() {
        assert_length(j.a, MAX_LENGTH_MM, &format!("joint {k} a"));
        assert_length(j.d, MAX_LENGTH_MM, &format!("joint {k} d"));
        for (name, v) in [("alpha", j.alpha), ("offset", j.offset)] {
            assert!(v.is_finite() && v.abs() <= MAX_ANGLE_RAD, "joint {k} {name} = {v}");
        }
        assert!(
            j.direction == 1.0 || j.direction == -1.0,
            "joint {k} direction {}",
            j.direction
        );
        if let Some((to, factor)) = j.coupling {
            assert!(
                to < m.joints.len() && factor.is_finite(),
                "joint {k} coupling ({to}, {factor})"
            );
        }
    }
    assert_se3(&m.base, MAX_NORM_MM, "base");
    assert_se3(&m.tool, MAX_NORM_MM, "tool");
}

/// Robot model files (`robot::parse_model`) and joint tables (`robot::parse_joint_table`).
pub fn robot(data: &[u8]) {
    let Some(text) = text(data) else { return };
    for name in NAMES {
        let path = Path::new(name);
        if let Ok(root) = document::parse(text, Syntax::of(path, text), path)
            && let Ok(model) = handeye::robot::parse_model(&root)
        {
            assert_model(&model);
        }
    }
    for degrees in [false, true] {
        if let Ok(rows) = handeye::robot::parse_joint_table(text, degrees) {
            for (id, q) in &rows {
                assert!(!q.is_empty(), "{id}: no joint values");
                assert!(
                    q.iter().all(|v| v.is_finite() && v.abs() <= MAX_ANGLE_RAD),
                    "{id}: {q:?}"
                );
            }
        }
    }
}

/// Board specs (`BoardSpec`'s `FromStr`) and lengths with units (`board::parse_length_mm`).
pub fn board_spec(data: &[u8]) {
    let Some(text) = text(data) else { return };
    if let Ok(b) = text.parse::<BoardSpec>() {
        assert!((2..=1000).contains(&b.cols) && (2..=1000).contains(&b.rows), "{b:?}");
        if let Some(s) = b.square_mm {
            assert!(s.is_finite() && s > 0.0, "square {s}");
        }
        if let Ok(points) = b.object_points() {
            assert_eq!(points.len(), b.cols * b.rows);
            assert!(points.iter().all(|p| p.iter().all(|x| x.is_finite())), "{b:?}");
        }
    }
    if let Ok(mm) = handeye::board::parse_length_mm(text) {
        assert!(mm.is_finite() && mm > 0.0, "length {mm}");
    }
}

/// Images through the decoder (`board::image::decode_gray`): a non-empty image or an error.
pub fn image(data: &[u8]) {
    if let Ok(img) = handeye::board::image::decode_gray(data) {
        assert!(img.width() > 0 && img.height() > 0);
        assert_eq!(img.as_raw().len(), img.width() as usize * img.height() as usize);
    }
}
