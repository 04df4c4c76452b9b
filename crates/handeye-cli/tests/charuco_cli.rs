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

/// The paper board's size as a ChArUco board: 9 × 7 squares of 30 mm, 22 mm markers.
const CELL_BOARD: &str = "charuco:9x7:30mm:22mm:DICT_5X5_100";

fn se3_of(v: &Value) -> Se3 {
    let a = |k: &str| Vector3::from_iterator((0..3).map(|i| v[k][i].as_f64().expect("number")));
    Se3::from_rotvec_translation(&a("rotvec"), &a("translation"))
}

/// (degrees, mm) between two transforms.
fn deviation(a: &Se3, b: &Se3) -> (f64, f64) {
    (
        handeye::geometry::so3::angle_between(&a.rotation, &b.rotation).to_degrees(),
        (a.translation - b.translation).norm(),
    )
}

/// `simulate --board charuco:…` writes a project with `[board] spec = "charuco:…"` and rendered
/// ChArUco images; `run` calibrates it to within the 95 % region it prints of the truth, and
/// results.json and the report list the ids of the corners every image saw.
#[test]
fn run_on_a_simulated_charuco_cell() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("cell");
    let out = handeye()
        .args(["simulate", "--board", CELL_BOARD, "--out", &s(&dir)])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let project = std::fs::read_to_string(dir.join("project.toml")).unwrap();
    assert!(project.contains(&format!("spec = \"{CELL_BOARD}\"")), "{project}");
    let report = tmp.path().join("report.html");
    let out = handeye()
        .args(["run", &s(&dir.join("project.toml")), "--report", &s(&report)])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let results: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("results/results.json")).unwrap()).unwrap();
    let truth: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("ground_truth.json")).unwrap()).unwrap();
    let x = se3_of(&results["static"]["flange_from_camera"]);
    let (r, t) = deviation(&x, &se3_of(&truth["flange_from_camera"]));
    eprintln!("run: {r:.4}° {t:.3} mm from the truth");
    // The run prints a 95 % region of about 0.09° and 0.42 mm for this cell.
    assert!(r < 0.1 && t < 0.5, "{r}° {t} mm");
    let configurations = results["configurations"].as_array().unwrap();
    let views = results["camera"]["views"].as_array().unwrap();
    assert!(!configurations.is_empty() && !views.is_empty());
    let detections = configurations.iter().map(|c| &c["detection"]).chain(views.iter());
    for d in detections {
        let ids = d["corner_ids"].as_array().expect("corner_ids on a ChArUco board");
        assert_eq!(ids.len(), d["corners_px"].as_array().unwrap().len());
    }
    let html = std::fs::read_to_string(&report).unwrap();
    assert_eq!(
        html.matches(" corners (ids ").count(),
        configurations.len() + views.len(),
        "every image's caption lists its ids"
    );
}

/// `axxb --method reprojection` with a ChArUco board: eye-in-hand stations of the simulated cell
/// with rendered ChArUco images, exact robot poses, board poses disturbed by 0.3° / 2 mm; X is
/// refined over the detected corners to within 4σ of the truth.
#[test]
fn axxb_reprojection_with_a_charuco_board() {
    use handeye::io::{LengthUnit, transform_to_json};
    use handeye::sim::{CellSpec, Preset, build, write::render_png};
    let board: BoardSpec = CELL_BOARD.parse().unwrap();
    let mut spec = CellSpec::preset(Preset::Paper).unwrap().with_board(board);
    spec.configurations = 6;
    spec.configuration_tilt_deg = (15.0, 35.0);
    let cell = build(&spec, 11).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(tmp.path().join("images")).unwrap();
    let camera = tmp.path().join("camera.json");
    let camera_doc = handeye::camera::camera_json(&cell.spec.camera, None).unwrap();
    std::fs::write(&camera, camera_doc.to_string()).unwrap();
    let map = RayMap::new(&cell.spec.camera).unwrap();
    let mut g = Gaussian::new(5);
    let pairs: Vec<Value> = cell
        .configurations
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let png = render_png(&cell, &map, &c.view, 1000 + k as u64).unwrap();
            std::fs::write(tmp.path().join(format!("images/{}.png", c.name)), png).unwrap();
            let v = nalgebra::Vector6::from_fn(|i, _| if i < 3 { 0.003 } else { 1.2 } * g.normal());
            let noisy = Se3::exp(&v) * c.view.camera_from_board;
            let json = |t: &Se3| transform_to_json(None, None, t, LengthUnit::Millimetre).unwrap();
            serde_json::json!({"id": c.name, "image": format!("images/{}.png", c.name),
                "base_from_flange": json(&c.base_from_flange), "camera_from_target": json(&noisy)})
        })
        .collect();
    let pairs_path = tmp.path().join("pairs.json");
    let doc = serde_json::json!({"setup": "eye_in_hand", "units": "mm", "pairs": pairs});
    std::fs::write(&pairs_path, doc.to_string()).unwrap();
    let out = handeye()
        .args([
            "axxb",
            "--pairs",
            &s(&pairs_path),
            "--method",
            "reprojection",
            "--board",
            CELL_BOARD,
        ])
        .args(["--camera", &s(&camera), "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["result_method"], "reprojection");
    let x = &doc["flange_from_camera"];
    let (r, t) = deviation(&se3_of(x), &cell.flange_from_camera);
    let norm = |k: &str| {
        (0..3)
            .map(|i| x["covariance"][k][i].as_f64().unwrap().powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let (sr, st) = (norm("std_rotation_deg"), norm("std_translation"));
    eprintln!(
        "charuco reprojection: {r:.5}° {t:.4} mm from the truth; σ {sr:.5}° {st:.4} mm; corner RMS {} px",
        doc["reprojection"]["rms_px"]
    );
    assert!(r < 4.0 * sr && t < 4.0 * st, "{r}° {t} mm");
    let per_pair = doc["reprojection"]["pairs"].as_array().unwrap();
    assert_eq!(per_pair.len(), 6);
    assert!(per_pair.iter().all(|p| p["corners_from"] == "image"));
}
