//! OpenCV's thin-prism (12 coefficients) and tilted (14) models against OpenCV 5.1
//! (`tests/data/opencv_thin_prism_tilted.json`, written by `tools/golden/thin_prism_tilted.py`):
//! `cv2.projectPoints` of fixed points, and `cv2.calibrateCameraExtended` on OpenCV's corners of
//! `../shared/data/opencv-left`; and their camera files.

mod common;
#[path = "common/opencv_corners.rs"]
mod opencv_corners;

use std::path::Path;

use handeye::board::BoardSpec;
use handeye::camera::file::parse_camera;
use handeye::camera::{
    CalibrationOptions, CameraFormat, CameraModel, CovarianceModel, DistortionModel, calibrate_corner_file,
    camera_json, opencv_yaml_text, ros_yaml_text,
};
use nalgebra::{Point2, Point3};
use serde_json::Value;

fn golden() -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/opencv_thin_prism_tilted.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

/// The golden's camera of `model` (`thin_prism` or `tilted`).
fn golden_camera(g: &Value, i: usize) -> CameraModel {
    let k = &g["projections"]["camera_matrix"];
    let at = |r: usize, c: usize| k[r][c].as_f64().unwrap();
    let d = floats(&g["projections"]["cameras"][i]["dist_coeffs"]);
    CameraModel::pinhole(at(0, 0), at(1, 1), at(0, 2), at(1, 2))
        .with_distortion(&d)
        .unwrap()
}

/// Our projection equals `cv2.projectPoints` to 1e-9 px for both models, and `ray` inverts it.
#[test]
fn projection_matches_opencv_project_points() {
    let g = golden();
    let points: Vec<Point3<f64>> = g["projections"]["points_mm"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| Point3::from_slice(&floats(p)))
        .collect();
    for (i, model) in [DistortionModel::ThinPrism, DistortionModel::Tilted]
        .into_iter()
        .enumerate()
    {
        let cam = golden_camera(&g, i);
        assert_eq!(cam.model, model);
        assert_eq!(g["projections"]["cameras"][i]["model"], model.name());
        let uv = &g["projections"]["cameras"][i]["uv_px"];
        let mut worst: f64 = 0.0;
        for (j, p) in points.iter().enumerate() {
            let ours = cam.project(p).unwrap();
            let theirs = Point2::from_slice(&floats(&uv[j]));
            worst = worst.max((ours - theirs).norm());
            let ray = cam.ray(&theirs).unwrap();
            assert!(
                (ray.xy() - p.coords.xy() / p.z).norm() < 1e-9,
                "{model:?} point {j}: ray {ray}"
            );
        }
        eprintln!("{model:?}: largest difference to cv2.projectPoints {worst:.2e} px");
        assert!(worst < 1e-9, "{model:?}: {worst} px");
    }
}

/// The 12 and 14 coefficients are written and read back exactly in OpenCV YAML and JSON; ROS
/// camera_info is refused for them, and its `rational_polynomial` with 12 is read as thin-prism.
#[test]
fn camera_files_carry_12_and_14_coefficients() {
    let g = golden();
    for i in 0..2 {
        let mut cam = golden_camera(&g, i);
        cam.image_size = Some((640, 480));
        for (text, name) in [
            (opencv_yaml_text(&cam, Some(0.4)).unwrap(), "c.yaml"),
            (camera_json(&cam, None).unwrap().to_string(), "c.json"),
        ] {
            let back = parse_camera(&text, Path::new(name)).unwrap();
            assert_eq!(back.camera, cam, "{text}");
        }
        let e = ros_yaml_text(&cam, "cam").unwrap_err();
        assert!(e.to_string().contains("no ROS camera_info name"), "{e}");
    }
    let d = floats(&g["projections"]["cameras"][0]["dist_coeffs"]);
    let items: Vec<String> = d.iter().map(|v| format!("{v:?}")).collect();
    let ros = format!(
        "image_width: 640\nimage_height: 480\ncamera_name: c\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [500.0, 0.0, 320.0, 0.0, 500.0, 240.0, 0.0, 0.0, 1.0]\n\
         distortion_model: rational_polynomial\ndistortion_coefficients:\n  rows: 1\n  cols: 12\n  data: [{}]\n",
        items.join(", ")
    );
    let c = parse_camera(&ros, Path::new("c.yaml")).unwrap();
    assert_eq!(
        (c.format, c.camera.model),
        (CameraFormat::Ros, DistortionModel::ThinPrism)
    );
    assert_eq!(c.camera.coefficients(), &d[..]);
    // A plumb_bob name with 12 coefficients disagrees and is refused, naming the field.
    let e = parse_camera(&ros.replace("rational_polynomial", "plumb_bob"), Path::new("c.yaml")).unwrap_err();
    assert!(
        e.item.as_deref().is_some_and(|i| i.ends_with("distortion_model")),
        "{e}"
    );
}

/// The RMS of `camera` with the golden's poses (`reference["poses"]`) over the views of `cal`.
fn rms_at_opencv_poses(camera: &CameraModel, reference: &Value, cal: &handeye::camera::ImageCalibration) -> f64 {
    let (mut sq, mut n) = (0.0, 0usize);
    for (path, view) in cal.paths.iter().zip(&cal.views) {
        let pose = &reference["poses"][path.file_name().unwrap().to_str().unwrap()];
        let rvec = nalgebra::Vector3::from_column_slice(&floats(&pose["rvec"]));
        let tvec = nalgebra::Vector3::from_column_slice(&floats(&pose["tvec_mm"]));
        let camera_from_board = handeye::geometry::Se3::new(handeye::geometry::so3::exp(&rvec), tvec);
        for (x, uv) in view.object.iter().zip(&view.image) {
            sq += (camera.project(&camera_from_board.transform_point(x)).unwrap() - uv).norm_squared();
            n += 1;
        }
    }
    (sq / n as f64).sqrt()
}

/// OpenCV's camera of a golden calibration.
fn opencv_camera(reference: &Value) -> CameraModel {
    let f = |k: &str| reference[k].as_f64().unwrap();
    CameraModel::pinhole(f("fx"), f("fy"), f("cx"), f("cy"))
        .with_distortion(&floats(&reference["dist_coeffs"]))
        .unwrap()
}

/// `intrinsics --model thin_prism` / `tilted` from OpenCV's corners of opencv-left against
/// `cv2.calibrateCameraExtended` with `CALIB_RATIONAL_MODEL | CALIB_THIN_PRISM_MODEL` (`|
/// CALIB_TILTED_MODEL`) on the same corners. Our cost at OpenCV's solution (its intrinsics
/// and poses) is OpenCV's RMS to 1e-9 px: the cost functions are the same. The minima are not:
/// OpenCV (up to 1000 iterations) walks down a valley that 13 VGA views do not constrain
/// (k1 ≈ k4 ≈ −27, k2 ≈ k5 ≈ 170: numerator and denominator of the radial term nearly cancel)
/// to an RMS of 0.3827 px (thin-prism) and 0.3753 px (tilted), where our refinement stops at its
/// 300 iterations 4 % and 3 % higher (0.3986, 0.3880 px) with the stated σ of k1, k2 above 10.
/// So the parameters are not compared; the RMS are bounded, and each model fits better than
/// the one it extends (it starts from that one's solution).
#[test]
fn calibration_matches_opencv_on_the_same_corners() {
    let g = golden();
    let Some(left) = common::shared_data("opencv-left") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let corners = opencv_corners::opencv_left_corner_file(&left, dir.path());
    let board: BoardSpec = "chessboard:9x6:30mm".parse().unwrap();
    let calibrate = |model| {
        let options = CalibrationOptions {
            model,
            covariance: CovarianceModel::Gaussian,
            ..CalibrationOptions::default()
        };
        calibrate_corner_file(&corners, &board, &options).unwrap()
    };
    let rational = calibrate(DistortionModel::Rational).calibration.rms_px;
    let mut previous = rational;
    for model in [DistortionModel::ThinPrism, DistortionModel::Tilted] {
        let reference = &g["calibrations"][model.name()];
        let cal = calibrate(model);
        let c = &cal.calibration;
        let theirs = reference["rms_px"].as_f64().unwrap();
        let at_theirs = rms_at_opencv_poses(&opencv_camera(reference), reference, &cal);
        eprintln!(
            "{model:?}: RMS {} ({} iterations) vs OpenCV {theirs}; ours at OpenCV's solution {at_theirs}; rational {rational}",
            c.rms_px, c.iterations
        );
        assert!((at_theirs - theirs).abs() < 1e-9, "{model:?}: {at_theirs} vs {theirs}");
        assert_eq!(c.camera.model, model);
        // More terms fit better, and not better than OpenCV's deeper minimum.
        assert!(
            c.rms_px < previous && c.rms_px > theirs,
            "{model:?}: {} ({previous}, {theirs})",
            c.rms_px
        );
        assert!(c.rms_px < 1.05 * theirs, "{model:?}: {} vs {theirs}", c.rms_px);
        previous = c.rms_px;
    }
}
