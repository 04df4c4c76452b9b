//! Detection, calibration and board poses from real images, against OpenCV 5.1 on the same
//! images (`../shared/data/*/opencv-5.1-*.json`). Each data set is decoded once.

#![cfg(feature = "images")]

mod common;

use std::path::{Path, PathBuf};

use handeye::board::{BoardSpec, CalibTargetsDetector, DetectOptions, DetectStatus, detect_files};
use handeye::camera::{CalibrationOptions, CameraModel, board_pose, calibrate_detections};
use serde_json::Value;

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("reference file")).expect("reference JSON")
}

fn images(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("data folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().and_then(|e| e.to_str()) == Some(ext))
        .collect();
    paths.sort();
    paths
}

fn name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// All 13 found. OpenCV's classic corners (findChessboardCorners + cornerSubPix) are off by
/// more than a pixel on left02.jpg, which is why OpenCV calls it the worst view (1.22 px) and
/// why its calibration (RMS 0.409 px, fx 536.07) differs from OpenCV's own accurate detector
/// findChessboardCornersSB (RMS 0.249 px, fx 532.65) and Bouguet's published fc ≈ 533.0. Ours
/// agree with OpenCV's corners to < 0.6 px RMS elsewhere (< 0.2 px on 10 of the 13), and the calibration from them matches SB.
#[test]
fn opencv_left_detects_all_and_calibrates_like_opencv_sb() {
    let Some(dir) = common::shared_data("opencv-left") else {
        return;
    };
    let classic = json(&dir.join("opencv-5.1-calibration.json"));
    let sb = json(&dir.join("opencv-5.1-calibration-sb.json"));
    let opencv_corners = json(&dir.join("opencv-5.1-corners.json"));
    let board: BoardSpec = "chessboard:9x6:30mm".parse().unwrap();
    let paths = images(&dir, "jpg");
    let detections = detect_files(
        &paths,
        &board,
        &CalibTargetsDetector::default(),
        &DetectOptions::default(),
        &|_| {},
    );
    assert_eq!(detections.len(), 13);
    let mut disagreeing = Vec::new();
    for d in &detections {
        assert_eq!(d.status, DetectStatus::Found, "{}", d.path.display());
        assert!(d.complete && !d.ambiguous);
        // RMS distance to OpenCV's corners, matching each of ours to the nearest of theirs.
        let theirs = opencv_corners["images"][name(&d.path)].as_array().unwrap();
        let mut sum = 0.0;
        for c in &d.corners {
            let best = theirs
                .iter()
                .map(|t| (c.position.x - t[0].as_f64().unwrap()).hypot(c.position.y - t[1].as_f64().unwrap()))
                .fold(f64::INFINITY, f64::min);
            sum += best * best;
        }
        let rms = (sum / 54.0).sqrt();
        eprintln!("{}: {rms:.3} px from OpenCV's corners", name(&d.path));
        if rms > 0.6 {
            disagreeing.push(name(&d.path));
        }
    }
    assert_eq!(disagreeing, ["left02.jpg"]);
    let cal = calibrate_detections(&detections, &board, &CalibrationOptions::default()).unwrap();
    let c = &cal.calibration;
    let cam = c.camera;
    let k = &sb["K"];
    eprintln!(
        "rms {} (SB {}, classic {}); fx {} fy {} cx {} cy {}",
        c.rms_px, sb["rms_px"], classic["rms_px"], cam.fx, cam.fy, cam.cx, cam.cy
    );
    assert_eq!(c.views.len(), 13);
    assert!(c.rms_px < sb["rms_px"].as_f64().unwrap(), "{}", c.rms_px);
    assert!((cam.fx - k[0][0].as_f64().unwrap()).abs() < 1.0);
    assert!((cam.fy - k[1][1].as_f64().unwrap()).abs() < 1.0);
    assert!((cam.fx - 533.0).abs() < 1.0, "Bouguet's published fc ≈ 533.0");
    // cx agrees with both OpenCV results to 0.4 px; cy (233.9) lies between them (SB 232.06,
    // classic 235.54): 1.9 px from SB, 2.1 of the combined standard deviations.
    let classic_k = &classic["K"];
    for r in [k[0][2].as_f64().unwrap(), classic_k[0][2].as_f64().unwrap()] {
        assert!((cam.cx - r).abs() < 0.5, "cx {} vs {r}", cam.cx);
    }
    let (lo, hi) = (k[1][2].as_f64().unwrap(), classic_k[1][2].as_f64().unwrap());
    assert!(cam.cy > lo && cam.cy < hi, "cy {}", cam.cy);
}

#[test]
fn visp_board_poses_are_as_good_as_solvepnp() {
    let Some(dir) = common::shared_data("visp-franka-eye-in-hand") else {
        return;
    };
    let reference = json(&dir.join("opencv-5.1-board-poses.json"));
    let camera = CameraModel::pinhole(
        607.5931396484375,
        607.574951171875,
        323.46282958984375,
        243.2552947998047,
    );
    let board: BoardSpec = "chessboard:9x6:23.6mm".parse().unwrap();
    let object = board.object_points().unwrap();
    let paths = images(&dir, "png");
    assert_eq!(paths.len(), 8);
    let detections = detect_files(
        &paths,
        &board,
        &CalibTargetsDetector::default(),
        &DetectOptions::default(),
        &|_| {},
    );
    for d in &detections {
        assert!(d.found() && d.complete, "{}", d.path.display());
        let pose = board_pose(&camera, &object, &d.points()).unwrap();
        let n = name(&d.path)
            .trim_start_matches("franka_image-")
            .trim_end_matches(".png")
            .to_string();
        let theirs = &reference[format!("franka_pose_cPo_{n}")];
        let their_rms = theirs["pnp_rms_px"].as_f64().unwrap();
        let t: Vec<f64> = theirs["t"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap() * 1000.0)
            .collect();
        let dt = (pose.camera_from_board.translation - nalgebra::Vector3::new(t[0], t[1], t[2])).norm();
        eprintln!(
            "{n}: rms {:.4} vs solvePnP {their_rms:.4}; translation differs by {dt:.2} mm; ambiguous {}",
            pose.rms_px, pose.ambiguous
        );
        assert!(pose.rms_px <= their_rms + 0.02, "{n}: {} vs {their_rms}", pose.rms_px);
        // The same pose as OpenCV's from its own corners, to a fraction of a millimetre at 0.3 m.
        assert!(dt < 0.2, "{n}: {dt} mm");
        assert!(!pose.ambiguous);
    }
}

#[test]
fn udacity_reports_partial_boards_and_refuses_mixed_sizes() {
    let Some(dir) = common::shared_data("udacity-camera-cal") else {
        return;
    };
    let board: BoardSpec = "chessboard:9x6:1".parse().unwrap();
    let paths = images(&dir, "jpg");
    assert_eq!(paths.len(), 20);
    let detections = detect_files(
        &paths,
        &board,
        &CalibTargetsDetector::default(),
        &DetectOptions::default(),
        &|_| {},
    );
    // Results are keyed by path, in the order given.
    for (p, d) in paths.iter().zip(&detections) {
        assert_eq!(p, &d.path);
    }
    let mut missing: Vec<String> = detections
        .iter()
        .filter(|d| !d.found())
        .map(|d| name(&d.path))
        .collect();
    missing.sort();
    assert_eq!(missing, ["calibration1.jpg", "calibration4.jpg", "calibration5.jpg"]);
    for d in detections.iter().filter(|d| !d.found()) {
        let DetectStatus::NotFound(why) = &d.status else {
            panic!("{:?}", d.status)
        };
        assert!(why.contains("part of the board"), "{why}");
    }
    let e = calibrate_detections(&detections, &board, &CalibrationOptions::default()).unwrap_err();
    let text = e.to_string();
    assert_eq!(e.exit_code(), 2);
    assert!(
        text.contains("different sizes") && text.contains("calibration15.jpg") && text.contains("calibration7.jpg"),
        "{text}"
    );
}
