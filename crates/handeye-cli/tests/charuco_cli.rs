//! ChArUco boards end to end through the command: `detect` on the real images of
//! `../shared/data` (OpenCV 5.1's counts as the reference), and `intrinsics` then `board-pose`
//! on images rendered by the library's simulator with exact truth.

mod common;
use common::{handeye, shared_data};

use std::path::{Path, PathBuf};

use handeye::board::BoardSpec;
use handeye::camera::CameraModel;
use handeye::geometry::Se3;
use handeye::sim::cell::look_at;
use handeye::sim::render::{RayMap, render};
use handeye::sim::write::board_pattern;
use handeye::sim::{Gaussian, ImageNoise};
use nalgebra::Vector3;
use serde_json::Value;

fn s(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

/// `detect --json` on the ric images: every image's corners carry distinct ids, at least as many
/// as OpenCV 5.1 finds (20, 17, 1 from the README of the data), all 24 on the unobscured one.
#[test]
fn detect_gives_distinct_ids_on_real_partial_views() {
    let Some(dir) = shared_data("ric-charuco-targets") else {
        return;
    };
    let names = [
        "charuco_unobscured.jpg",
        "charuco_obscured.jpg",
        "charuco_one_corner.jpg",
    ];
    let out = handeye()
        .args([
            "detect",
            "--board",
            "charuco:5x7:20mm:10mm:DICT_6X6_250",
            "--min-corners",
            "1",
            "--json",
        ])
        .args(names.iter().map(|n| dir.join(n)))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    let images = doc["images"].as_array().unwrap();
    for (image, (name, opencv)) in images.iter().zip(names.iter().zip([20, 17, 1])) {
        assert!(image["path"].as_str().unwrap().ends_with(name));
        let ids: Vec<u64> = image["ids"]
            .as_array()
            .unwrap()
            .iter()
            .map(|i| i.as_u64().unwrap())
            .collect();
        eprintln!("{name}: ids {ids:?}");
        assert_eq!(ids.len(), image["corners"].as_array().unwrap().len(), "{name}");
        let mut distinct = ids.clone();
        distinct.sort_unstable();
        distinct.dedup();
        assert_eq!(distinct.len(), ids.len(), "{name}: an id twice");
        assert!(
            ids.len() >= opencv,
            "{name}: {} corners, OpenCV finds {opencv}",
            ids.len()
        );
    }
    assert_eq!(images[0]["corner_count"], 24);
}

const BOARD: &str = "charuco:8x6:25mm:18mm:DICT_5X5_100";

fn true_camera() -> CameraModel {
    let mut c = CameraModel::pinhole(820.0, 818.0, 401.0, 297.0);
    c.image_size = Some((800, 600));
    c
}

/// Eight views of the board (centre (100, 75) mm), tilted 0–45° from four sides, the last two
/// with the board partly out of the image; written as PNG. Returns the paths and poses.
fn render_views(dir: &Path) -> Vec<(PathBuf, Se3)> {
    let board: BoardSpec = BOARD.parse().unwrap();
    let camera = true_camera();
    let map = RayMap::new(&camera).unwrap();
    let pattern = board_pattern(&board, [-300.0, 500.0, -300.0, 450.0]).unwrap();
    let views = [
        (0.0, 0.0, 0.0, (100.0, 75.0)),
        (30.0, 0.0, 10.0, (100.0, 75.0)),
        (35.0, 90.0, -15.0, (100.0, 75.0)),
        (40.0, 180.0, 5.0, (100.0, 75.0)),
        (45.0, 270.0, 20.0, (100.0, 75.0)),
        (25.0, 45.0, 30.0, (100.0, 75.0)),
        (20.0, 135.0, 0.0, (170.0, 60.0)),
        (30.0, 300.0, -20.0, (40.0, 120.0)),
    ];
    views
        .iter()
        .enumerate()
        .map(|(k, &(tilt, azimuth, roll, (ax, ay)))| {
            let (t, a): (f64, f64) = (f64::to_radians(tilt), f64::to_radians(azimuth));
            let aim = Vector3::new(ax, ay, 0.0);
            let eye = aim - 330.0 * Vector3::new(t.sin() * a.cos(), t.sin() * a.sin(), t.cos());
            let camera_from_board = look_at(&eye, &aim, f64::to_radians(roll)).unwrap().inverse();
            let noise = ImageNoise {
                focus_distance_mm: 330.0,
                ..ImageNoise::default()
            };
            let pixels = render(
                &map,
                &camera_from_board,
                &pattern,
                &noise,
                330.0,
                &mut Gaussian::stream(7, k as u64),
            );
            let path = dir.join(format!("view{k}.png"));
            image::GrayImage::from_raw(800, 600, pixels)
                .unwrap()
                .save(&path)
                .unwrap();
            (path, camera_from_board)
        })
        .collect()
}

/// `intrinsics` with a ChArUco spec on rendered views (two partial) recovers the true focal
/// lengths and principal point, and `board-pose` with the calibrated camera the true
/// camera_from_board, in OpenCV's ChArUco frame (origin at the board's outer corner).
#[test]
fn intrinsics_and_board_pose_on_rendered_charuco_views() {
    let tmp = tempfile::tempdir().unwrap();
    let views = render_views(tmp.path());
    let camera_file = tmp.path().join("camera.json");
    let out = handeye()
        .args(["intrinsics", "--board", BOARD, "--json", "--out", &s(&camera_file)])
        .args(views.iter().map(|v| &v.0))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    let truth = true_camera();
    let rms = doc["rms_px"].as_f64().unwrap();
    let k = &doc["camera_matrix"];
    eprintln!("intrinsics: rms {rms:.4} px, camera {k}");
    assert!(rms < 0.1, "rms {rms} px");
    let f = |r: usize, c: usize| k[r][c].as_f64().unwrap();
    let (fx, fy, cx, cy) = (f(0, 0), f(1, 1), f(0, 2), f(1, 2));
    assert!(
        (fx / truth.fx - 1.0).abs() < 2e-3 && (fy / truth.fy - 1.0).abs() < 2e-3,
        "fx {fx}, fy {fy}"
    );
    assert!(
        (cx - truth.cx).abs() < 1.5 && (cy - truth.cy).abs() < 1.5,
        "cx {cx}, cy {cy}"
    );
    assert_eq!(doc["per_view"].as_array().unwrap().len(), views.len());
    let out = handeye()
        .args(["board-pose", "--board", BOARD, "--camera", &s(&camera_file), "--json"])
        .args(views.iter().map(|v| &v.0))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let poses: Value = serde_json::from_slice(&out.stdout).unwrap();
    for (image, (path, camera_from_board)) in poses["images"].as_array().unwrap().iter().zip(&views) {
        let m: Vec<f64> = image["camera_from_board"]["matrix"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|row| row.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
            .collect();
        let t = Vector3::new(m[3], m[7], m[11]);
        let error = (t - camera_from_board.translation).norm();
        eprintln!("{}: translation error {error:.3} mm", path.display());
        assert!(
            error < 1.0,
            "{}: camera_from_board {error:.3} mm from the truth",
            path.display()
        );
    }
}
