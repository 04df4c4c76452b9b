//! The fisheye camera model (OpenCV `cv::fisheye`) against OpenCV 5.1 on the same corners
//! (`tests/data/fisheye_opencv_left.json`, made by `tools/golden/fisheye_calibration.py` from
//! OpenCV's corners in `../shared/data/opencv-left`), and its camera files.

mod common;
#[path = "common/opencv_corners.rs"]
mod opencv_corners;

use std::path::Path;

use handeye::board::BoardSpec;
use handeye::camera::file::parse_camera;
use handeye::camera::{
    CalibrationOptions, CameraFormat, CameraModel, DistortionModel, PlanarView, board_pose, calibrate,
    calibrate_corner_file, camera_json, model, opencv_yaml_text, parse_fixed, ros_yaml_text,
};
use nalgebra::{Matrix2, Point2, Point3, Vector2, Vector3};
use serde_json::Value;

fn data(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)
}

fn fisheye_options() -> CalibrationOptions {
    CalibrationOptions {
        model: DistortionModel::Fisheye,
        ..CalibrationOptions::default()
    }
}

/// `intrinsics --model fisheye` from OpenCV's corners of opencv-left reproduces
/// `cv2.fisheye.calibrate(…, CALIB_RECOMPUTE_EXTRINSIC | CALIB_FIX_SKEW)`.
#[test]
fn fisheye_calibration_matches_opencv() {
    let golden: Value =
        serde_json::from_str(&std::fs::read_to_string(data("fisheye_opencv_left.json")).unwrap()).unwrap();
    let board: BoardSpec = "chessboard:9x6:30mm".parse().unwrap();
    let Some(left) = common::shared_data("opencv-left") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let corners = opencv_corners::opencv_left_corner_file(&left, dir.path());
    let cal = calibrate_corner_file(&corners, &board, &fisheye_options()).unwrap();
    let c = &cal.calibration;
    let cam = c.camera;
    let g = |k: &str| golden[k].as_f64().unwrap();
    eprintln!(
        "rms {} vs {}; fx {} fy {} cx {} cy {}; k {:?} vs {}",
        c.rms_px,
        g("rms_px"),
        cam.fx,
        cam.fy,
        cam.cx,
        cam.cy,
        cam.coefficients(),
        golden["D"]
    );
    assert_eq!(cam.model, DistortionModel::Fisheye);
    assert_eq!(cal.paths.len(), 13);
    assert!(
        (c.rms_px - g("rms_px")).abs() < 1e-6,
        "RMS {} vs {}",
        c.rms_px,
        g("rms_px")
    );
    // OpenCV prints these with 6 significant digits (`print(K)`): agree to 1e-6 relative.
    for (name, ours) in [("fx", cam.fx), ("fy", cam.fy), ("cx", cam.cx), ("cy", cam.cy)] {
        assert!(
            (ours - g(name)).abs() < 1e-6 * g(name).abs(),
            "{name}: {ours} vs {}",
            g(name)
        );
    }
    for (i, ours) in cam.coefficients().iter().enumerate() {
        let r = golden["D"][i].as_f64().unwrap();
        assert!((ours - r).abs() < 1e-6 * r.abs().max(1.0), "k{}: {ours} vs {r}", i + 1);
    }
    // Per view, keyed by image.
    for (p, v) in cal.paths.iter().zip(&c.views) {
        let name = p.file_name().unwrap().to_str().unwrap();
        let r = golden["per_view_rms_px"][name].as_f64().unwrap();
        assert!((v.rms_px - r).abs() < 1e-5, "{name}: {} vs {r}", v.rms_px);
    }
    let sd = c.std_dev.as_ref().unwrap();
    let names: Vec<&str> = sd.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["fx", "fy", "cx", "cy", "k1", "k2", "k3", "k4"]);
}

/// A fisheye camera 1280 × 960 with a 170° field of view.
fn wide() -> CameraModel {
    let mut c = CameraModel::pinhole(310.0, 309.0, 641.5, 478.25).with_fisheye([-0.013, 0.021, -0.018, 0.0042]);
    c.image_size = Some((1280, 960));
    c
}

/// Exact board poses through the fisheye model, up to 70° off the optical axis.
#[test]
fn fisheye_board_poses_are_exact() {
    let cam = wide();
    let object: Vec<Point3<f64>> = (0..6)
        .flat_map(|r| (0..9).map(move |c| Point3::new(c as f64 * 30.0, r as f64 * 30.0, 0.0)))
        .collect();
    for (deg, tilt) in [(0.0f64, 0.2), (40.0, -0.5), (70.0, 0.9)] {
        let a = deg.to_radians();
        let centre = Vector3::new(400.0 * a.sin(), 0.0, 400.0 * a.cos());
        let rotation = handeye::geometry::so3::exp(&Vector3::new(0.1, tilt, 0.3));
        let truth = handeye::geometry::Se3::new(rotation, centre - rotation * Vector3::new(120.0, 75.0, 0.0));
        let image: Vec<Point2<f64>> = object
            .iter()
            .map(|p| cam.project(&truth.transform_point(p)).unwrap())
            .collect();
        let pose = board_pose(&cam, &object, &image).unwrap();
        let err = (pose.camera_from_board * truth.inverse()).log();
        assert!(err.norm() < 1e-7 && pose.rms_px < 1e-8, "{deg}°: {err}");
    }
}

/// Fisheye cameras are written and read back in every format with `equidistant`; four
/// coefficients without a model are refused, naming the fix.
#[test]
fn fisheye_camera_files_round_trip() {
    let cam = wide();
    for (text, format) in [
        (opencv_yaml_text(&cam, Some(0.2)).unwrap(), CameraFormat::OpenCv),
        (ros_yaml_text(&cam, "fish").unwrap(), CameraFormat::Ros),
        (camera_json(&cam, None).unwrap().to_string(), CameraFormat::Json),
    ] {
        assert!(text.contains("equidistant"), "{text}");
        let ext = if format == CameraFormat::Json {
            "c.json"
        } else {
            "c.yaml"
        };
        let back = parse_camera(&text, Path::new(ext)).unwrap();
        assert_eq!(back.camera, cam, "{text}");
        assert_eq!(back.format, format);
    }
    // What cv2.FileStorage writes for cv2.fisheye.calibrate's D (4 × 1) with a model named.
    let opencv = "%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 300., 0., 320., 0., 300., 240., 0., 0., 1. ]\n\
                  distortion_coefficients: !!opencv-matrix\n   rows: 4\n   cols: 1\n   dt: d\n   data: [ 0.1, -0.2, 0.03, -0.004 ]\n";
    let named = format!("{opencv}distortion_model: fisheye\n");
    let c = parse_camera(&named, Path::new("c.yaml")).unwrap().camera;
    assert_eq!(
        (c.model, c.coefficients()),
        (DistortionModel::Fisheye, &[0.1, -0.2, 0.03, -0.004][..])
    );
    let e = parse_camera(opencv, Path::new("c.yaml")).unwrap_err();
    assert!(
        e.to_string().contains("4 distortion coefficients") && e.help.as_deref().unwrap_or("").contains("equidistant"),
        "{e}"
    );
    let pinhole = format!("{opencv}distortion_model: plumb_bob\n");
    let c = parse_camera(&pinhole, Path::new("c.yaml")).unwrap().camera;
    assert_eq!(c.model, DistortionModel::Standard);
    let wrong = opencv
        .replace("rows: 4", "rows: 5")
        .replace("-0.004 ]", "-0.004, 0.0 ]")
        + "distortion_model: equidistant\n";
    assert!(parse_camera(&wrong, Path::new("c.yaml")).is_err());
}

/// The fisheye projection written once over dual numbers: `(x, y, k1, k2, k3, k4)` → `(x', y')`.
fn fisheye_dual<D: num_dual::DualNum<Primitive = f64> + Copy>(v: nalgebra::SVector<D, 6>) -> nalgebra::SVector<D, 2> {
    let (x, y) = (v[0], v[1]);
    let r = (x * x + y * y).sqrt();
    let t = r.atan();
    let t2 = t * t;
    let theta_d = t * (t2 * (t2 * (t2 * (t2 * v[5] + v[4]) + v[3]) + v[2]) + 1.0);
    nalgebra::SVector::from([x * theta_d / r, y * theta_d / r])
}

#[test]
fn fisheye_jacobians_match_num_dual() {
    let mut k = [0.0; model::MAX_COEFFICIENTS];
    k[..4].copy_from_slice(&[-0.013, 0.021, -0.018, 0.0042]);
    // Up to θ = 78° off the axis (r = 4.9).
    for (x, y) in [(0.31, -0.22), (1.2, 0.9), (-3.1, 3.8), (1e-3, -2e-3)] {
        let v = nalgebra::SVector::<f64, 6>::from([x, y, k[0], k[1], k[2], k[3]]);
        let (value, j) = num_dual::jacobian(fisheye_dual, &v);
        let (d, jd) = model::distort_fisheye(&k, x, y);
        let jk = model::fisheye_jacobian(x, y);
        assert!((d - value).norm() < 1e-14, "{x}, {y}: {d} vs {value}");
        for c in 0..2 {
            assert!((jd.column(c) - j.column(c)).norm() < 1e-12, "∂/∂xy {x}, {y} col {c}");
        }
        for c in 0..4 {
            assert!((jk.column(c) - j.column(c + 2)).norm() < 1e-12, "∂/∂k {x}, {y} col {c}");
        }
        assert_eq!(jk.columns(4, 4).norm(), 0.0);
    }
    // On the axis and next to it: the series branch agrees with the closed form.
    let (d0, j0) = model::distort_fisheye(&k, 0.0, 0.0);
    let (_, j1) = model::distort_fisheye(&k, 2e-6, 0.0);
    assert_eq!(d0, Vector2::zeros());
    assert!((j0 - Matrix2::identity()).norm() < 1e-15 && (j1 - j0).norm() < 1e-10);
}

#[test]
fn fisheye_undistort_inverts_projection_to_85_degrees() {
    let cam = CameraModel::pinhole(300.0, 301.0, 640.0, 480.0).with_fisheye([-0.013, 0.021, -0.018, 0.0042]);
    assert_eq!(cam.coefficients(), &[-0.013, 0.021, -0.018, 0.0042]);
    for deg in [0.0f64, 1.0, 30.0, 60.0, 75.0, 85.0] {
        let r = deg.to_radians().tan();
        let (x, y) = (r * 0.6, -r * 0.8);
        let uv = cam.project(&Point3::new(x, y, 1.0)).unwrap();
        // The equidistant image radius is f·θd.
        let theta = r.atan();
        let t2 = theta * theta;
        let theta_d = theta * (1.0 + t2 * (-0.013 + t2 * (0.021 + t2 * (-0.018 + t2 * 0.0042))));
        let radius = (((uv.x - 640.0) / 300.0).powi(2) + ((uv.y - 480.0) / 301.0).powi(2)).sqrt();
        assert!((radius - theta_d).abs() < 1e-12, "{deg}°");
        let back = cam.undistort(&uv).unwrap();
        assert!(
            (back - Vector2::new(x, y)).norm() < 1e-9 * (1.0 + r * r),
            "{deg}°: {back}"
        );
    }
}

/// Views of a 9 × 6, 30 mm board about 600 mm away at varied tilts (up to 20° off the axis).
fn views_of(camera: &CameraModel, n: usize) -> Vec<PlanarView> {
    let object: Vec<Point3<f64>> = (0..6)
        .flat_map(|r| (0..9).map(move |c| Point3::new(c as f64 * 30.0, r as f64 * 30.0, 0.0)))
        .collect();
    (0..n)
        .map(|i| {
            let a = i as f64;
            let r = handeye::geometry::so3::exp(&Vector3::new(
                0.35 * (a * 1.3).sin(),
                0.4 * (a * 0.7).cos(),
                0.3 * (a * 2.1).sin(),
            ));
            let centre = Vector3::new(
                30.0 * (a * 0.9).sin(),
                20.0 * (a * 1.7).cos(),
                600.0 + 40.0 * (a * 0.5).sin(),
            );
            let pose = handeye::geometry::Se3::new(r, centre - r * Vector3::new(120.0, 75.0, 0.0));
            let image = object
                .iter()
                .map(|p| camera.project(&pose.transform_point(p)).unwrap())
                .collect();
            PlanarView {
                object: object.clone(),
                image,
            }
        })
        .collect()
}

#[test]
fn recovers_a_fisheye_camera_exactly() {
    let truth = CameraModel::pinhole(410.0, 409.0, 322.0, 241.5).with_fisheye([-0.013, 0.021, -0.018, 0.0042]);
    let views = views_of(&truth, 10);
    let options = CalibrationOptions {
        model: DistortionModel::Fisheye,
        ..Default::default()
    };
    let cal = calibrate(&views, (640, 480), &options).unwrap();
    let c = cal.camera;
    assert!(cal.rms_px < 1e-6, "{}", cal.rms_px);
    assert_eq!(c.model, DistortionModel::Fisheye);
    for (a, b) in [(c.fx, truth.fx), (c.fy, truth.fy), (c.cx, truth.cx), (c.cy, truth.cy)] {
        assert!((a - b).abs() < 1e-5, "{a} vs {b}");
    }
    // The views reach 20° off axis, where 1e-3 of k4 moves a corner by 1e-5 px.
    for (a, b) in c.coefficients().iter().zip(truth.coefficients()) {
        assert!((a - b).abs() < 1e-3, "{a} vs {b}");
    }
    let names: Vec<String> = cal.std_dev.unwrap().into_iter().map(|(n, _)| n).collect();
    assert_eq!(names, ["fx", "fy", "cx", "cy", "k1", "k2", "k3", "k4"]);
    // Held coefficients stay 0; `p1` is not a fisheye parameter and is ignored.
    let fixed = CalibrationOptions {
        fixed: parse_fixed("k3,k4,p1").unwrap(),
        ..options
    };
    let cal = calibrate(&views, (640, 480), &fixed).unwrap();
    assert_eq!(&cal.camera.distortion[2..], &[0.0; 12]);
}
