//! Calibration and board poses on real images, against OpenCV 5.1's results on the same data
//! (`../shared/data/*/opencv-5.1-*.json`).

mod common;

use std::collections::BTreeMap;

use handeye::board::BoardSpec;
use handeye::camera::{CalibrationOptions, CovarianceModel, PlanarView, calibrate};
use nalgebra::Point2;
use serde_json::Value;

fn json(path: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("reference file")).expect("reference JSON")
}

/// Calibrating from OpenCV's own corners reproduces OpenCV's calibrateCamera.
#[test]
fn opencv_left_from_opencv_corners_matches_calibrate_camera() {
    let Some(dir) = common::shared_data("opencv-left") else {
        return;
    };
    let corners = json(&dir.join("opencv-5.1-corners.json"));
    let reference = json(&dir.join("opencv-5.1-calibration.json"));
    let board: BoardSpec = "chessboard:9x6:30mm".parse().unwrap();
    let object = board.object_points().unwrap();
    let images: BTreeMap<String, Vec<Point2<f64>>> = corners["images"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, v)| {
            let pts = v
                .as_array()
                .unwrap()
                .iter()
                .map(|p| Point2::new(p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
                .collect();
            (k.clone(), pts)
        })
        .collect();
    let names: Vec<&String> = images.keys().collect();
    let views: Vec<PlanarView> = images
        .values()
        .map(|image| PlanarView {
            object: object.clone(),
            image: image.clone(),
        })
        .collect();
    let t = std::time::Instant::now();
    // OpenCV's σ are the Gaussian (noise-only) ones.
    let gaussian = CalibrationOptions {
        covariance: CovarianceModel::Gaussian,
        ..CalibrationOptions::default()
    };
    let cal = calibrate(&views, (640, 480), &gaussian).unwrap();
    eprintln!("{:?} {} iterations", t.elapsed(), cal.iterations);
    let k = reference["K"].clone();
    let c = cal.camera;
    eprintln!(
        "rms {} vs {}; fx {} fy {} cx {} cy {}; dist {:?}",
        cal.rms_px,
        reference["rms_px"],
        c.fx,
        c.fy,
        c.cx,
        c.cy,
        c.coefficients()
    );
    eprintln!("std {:?}", cal.std_dev);
    for (n, v) in names.iter().zip(&cal.views) {
        eprintln!("{n} {} vs {}", v.rms_px, reference["per_view_rms_px"][n.as_str()]);
    }
    assert!((cal.rms_px - reference["rms_px"].as_f64().unwrap()).abs() < 0.001);
    for (est, r) in [(c.fx, &k[0][0]), (c.fy, &k[1][1]), (c.cx, &k[0][2]), (c.cy, &k[1][2])] {
        assert!((est - r.as_f64().unwrap()).abs() < 0.05, "{est} vs {r}");
    }
    // The standard deviations of calibrateCameraExtended.
    let sd = cal.std_dev.unwrap();
    for (name, value) in &sd {
        let r = reference["std_intrinsics"][name.as_str()].as_f64().unwrap();
        assert!((value - r).abs() < 1e-3 * r, "σ {name}: {value} vs {r}");
    }
    // Per-view RMS; left02.jpg is the worst view with OpenCV's corners.
    for (n, v) in names.iter().zip(&cal.views) {
        let r = reference["per_view_rms_px"][n.as_str()].as_f64().unwrap();
        assert!((v.rms_px - r).abs() < 1e-4, "{n}: {} vs {r}", v.rms_px);
    }
    let worst = names
        .iter()
        .zip(&cal.views)
        .max_by(|a, b| a.1.rms_px.total_cmp(&b.1.rms_px))
        .map(|(n, _)| n.as_str());
    assert_eq!(worst, Some("left02.jpg"));
    assert!(
        cal.views
            .iter()
            .zip(&names)
            .all(|(v, n)| v.outlier == (n.as_str() == "left02.jpg"))
    );
    // Without left02.jpg, OpenCV's own classic corners move fx from 536.07 to 534.1, most of
    // the way to OpenCV's SB detector (532.65, which also dropped left04 and left05): the
    // difference between OpenCV's two results comes mostly from that one view.
    let sb = json(&dir.join("opencv-5.1-calibration-sb.json"));
    let without: Vec<PlanarView> = names
        .iter()
        .zip(&views)
        .filter(|(n, _)| n.as_str() != "left02.jpg")
        .map(|(_, v)| v.clone())
        .collect();
    let cal = calibrate(&without, (640, 480), &CalibrationOptions::default()).unwrap();
    eprintln!(
        "without left02: fx {} fy {} cx {} cy {}",
        cal.camera.fx, cal.camera.fy, cal.camera.cx, cal.camera.cy
    );
    let sb_fx = sb["K"][0][0].as_f64().unwrap();
    let gap = k[0][0].as_f64().unwrap() - sb_fx;
    assert!(cal.camera.fx - sb_fx < 0.6 * gap, "fx {} (SB {sb_fx})", cal.camera.fx);
}
