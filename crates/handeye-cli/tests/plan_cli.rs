//! End-to-end tests of `handeye plan`: a plan for a UR5e with the camera on its flange, its
//! files, and exit code 2 naming the flag on bad input.

mod common;
use common::handeye;

use std::path::{Path, PathBuf};

use serde_json::Value;

fn s(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

/// The camera, flange_from_camera and base_from_target files of a UR5e cell in `dir`.
fn inputs(dir: &Path) -> [PathBuf; 3] {
    let camera = dir.join("camera.yaml");
    std::fs::write(
        &camera,
        "%YAML:1.0\n---\nimage_width: 1280\nimage_height: 960\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [900, 0, 639.5, 0, 900, 479.5, 0, 0, 1]\ndistortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [0, 0, 0, 0, 0]\n",
    )
    .unwrap();
    let x = dir.join("flange_from_camera.json");
    std::fs::write(
        &x,
        r#"{"parent": "flange", "child": "camera", "units": "mm", "translation": [5, 65, 40], "rotvec": [0, 0, 0.3]}"#,
    )
    .unwrap();
    let y = dir.join("base_from_target.json");
    std::fs::write(
        &y,
        r#"{"parent": "base", "child": "target", "units": "mm", "translation": [400, 100, 0], "rotvec": [3.141592653589793, 0, 0]}"#,
    )
    .unwrap();
    [camera, x, y]
}

fn plan_args(files: &[PathBuf; 3]) -> Vec<String> {
    [
        "plan",
        "--robot",
        "ur5e",
        "--setup",
        "eye_in_hand",
        "--camera",
        &s(&files[0]),
        "--flange-from-camera",
        &s(&files[1]),
        "--base-from-target",
        &s(&files[2]),
        "--board",
        "chessboard:8x6:30mm",
        "--stations",
        "6",
        "--candidates",
        "80",
        "--random-plans",
        "10",
    ]
    .iter()
    .map(|a| a.to_string())
    .collect()
}

#[test]
fn plan_writes_stations_with_joints_and_its_files() {
    let tmp = tempfile::tempdir().unwrap();
    let files = inputs(tmp.path());
    let out_dir = tmp.path().join("plan");
    let out = handeye()
        .args(plan_args(&files))
        .args(["--json", "--out", &s(&out_dir)])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    let stations = doc["stations"].as_array().unwrap();
    assert_eq!(stations.len(), 6);
    for st in stations {
        assert_eq!(st["joints"].as_array().unwrap().len(), 6);
        assert_eq!(st["base_from_flange"]["parent"], "base");
        assert_eq!(st["base_from_flange"]["matrix"].as_array().unwrap().len(), 4);
    }
    assert!(doc["predicted_sigma"]["rotation_total_deg"].as_f64().unwrap() > 0.0);
    assert_eq!(doc["random_plans"]["plans"], 10);
    let written: Value = serde_json::from_str(&std::fs::read_to_string(out_dir.join("plan.json")).unwrap()).unwrap();
    assert_eq!(written, doc);
    let pairs: Value = serde_json::from_str(&std::fs::read_to_string(out_dir.join("pairs.json")).unwrap()).unwrap();
    assert_eq!(pairs["robot"], "ur5e");
    assert_eq!(pairs["pairs"][0]["id"], stations[0]["id"]);
    let csv = std::fs::read_to_string(out_dir.join("joints.csv")).unwrap();
    assert!(csv.starts_with("id,j1,j2,j3,j4,j5,j6\ns01,"), "{csv}");
    assert_eq!(csv.lines().count(), 7);
}

#[test]
fn plan_refuses_bad_input_with_exit_2_naming_the_flag() {
    let tmp = tempfile::tempdir().unwrap();
    let files = inputs(tmp.path());
    let mut few = plan_args(&files);
    let k = few.iter().position(|a| a == "--stations").unwrap();
    few[k + 1] = "2".into();
    let mut other_setup = plan_args(&files);
    other_setup.extend(["--base-from-camera".to_string(), s(&files[1])]);
    let mut tilt = plan_args(&files);
    tilt.extend(["--max-tilt".to_string(), "120".to_string()]);
    let mut near = plan_args(&files);
    near.extend(["--near".to_string(), "0,-90,90".to_string()]);
    let table = tmp.path().join("bad.csv");
    std::fs::write(&table, "id,j1,j2\nr1,0,x\n").unwrap();
    let mut from = plan_args(&files);
    from.extend(["--from".to_string(), s(&table)]);
    for (args, flag) in [
        (few, "--stations"),
        (other_setup, "--base-from-camera"),
        (tilt, "--max-tilt"),
        (near, "--near"),
        (from, "bad.csv"),
    ] {
        let out = handeye().args(&args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{flag}: {stderr}");
        assert!(stderr.contains(flag), "{flag}: {stderr}");
        assert!(out.stdout.is_empty());
    }
}

/// The rotation (degrees) and translation (mm) between two transform objects' matrices.
fn difference(a: &Value, b: &Value) -> (f64, f64) {
    let m = |v: &Value, r: usize, c: usize| v["matrix"][r][c].as_f64().unwrap();
    let mut trace = 0.0;
    for i in 0..3 {
        for k in 0..3 {
            trace += m(a, k, i) * m(b, k, i);
        }
    }
    let angle = ((trace - 1.0) / 2.0).clamp(-1.0, 1.0).acos().to_degrees();
    let dt = (0..3).map(|r| (m(a, r, 3) - m(b, r, 3)).powi(2)).sum::<f64>().sqrt();
    (angle, dt)
}

#[test]
fn plan_then_simulate_the_plan_then_axxb_recovers_x() {
    let tmp = tempfile::tempdir().unwrap();
    let files = inputs(tmp.path());
    let plan_dir = tmp.path().join("plan");
    let out = handeye()
        .args(plan_args(&files))
        .args(["--json", "--out", &s(&plan_dir)])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let plan: Value = serde_json::from_slice(&out.stdout).unwrap();
    let sim = tmp.path().join("rehearsal");
    let out = handeye()
        .args([
            "simulate",
            "--plan",
            &s(&plan_dir.join("pairs.json")),
            "--corners",
            "0.1",
        ])
        .args(["--seed", "3", "--json", "--out", &s(&sim)])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["stations"], 6);
    let out = handeye()
        .args(["axxb", "--pairs", doc["pairs"].as_str().unwrap(), "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let cal: Value = serde_json::from_slice(&out.stdout).unwrap();
    let truth: Value = serde_json::from_str(&std::fs::read_to_string(sim.join("ground_truth.json")).unwrap()).unwrap();
    let (dr, dt) = difference(&cal["flange_from_camera"], &truth["hand_eye"]);
    let p = &plan["predicted_sigma"];
    let (sr, st) = (
        p["rotation_total_deg"].as_f64().unwrap(),
        p["translation_total"].as_f64().unwrap(),
    );
    // One rehearsal: within 4σ of the plan's prediction (the spread itself is checked by the
    // library's Monte Carlo in tests/plan_rehearse.rs).
    assert!(
        dr < 4.0 * sr && dt < 4.0 * st,
        "error {dr}° {dt} mm, predicted σ {sr}° {st} mm"
    );
    // The rehearsal does not write over a folder that is not empty: exit 2.
    let out = handeye()
        .args([
            "simulate",
            "--plan",
            &s(&plan_dir.join("plan.json")),
            "--corners",
            "0.1",
        ])
        .args(["--out", &s(&sim)])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn plan_from_a_joint_table_reports_its_infeasible_rows_by_id() {
    let tmp = tempfile::tempdir().unwrap();
    let files = inputs(tmp.path());
    let plan_dir = tmp.path().join("plan");
    let out = handeye()
        .args(plan_args(&files))
        .args(["--out", &s(&plan_dir)])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // The plan's own joint table, with a row beyond the UR5e's joint limits (±360°).
    let mut table = std::fs::read_to_string(plan_dir.join("joints.csv")).unwrap();
    table.push_str("too_far,0,-90,90,-90,-90,400\n");
    let path = tmp.path().join("joints.csv");
    std::fs::write(&path, table).unwrap();
    let mut args = plan_args(&files);
    let k = args.iter().position(|a| a == "--stations").unwrap();
    args[k + 1] = "4".into();
    let out = handeye()
        .args(&args)
        .args(["--from", &s(&path), "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    let c = &doc["candidates"];
    assert_eq!(c["source"], "joint table");
    assert_eq!(c["tried"], 7);
    assert_eq!(c["feasible"], 6);
    assert_eq!(
        c["refused_rows"],
        serde_json::json!([{"id": "too_far", "reason": "joint limits"}])
    );
    for st in doc["stations"].as_array().unwrap() {
        assert!(st["row"].as_str().unwrap().starts_with('s'), "{st}");
    }
    // The text names the refused row too.
    let out = handeye().args(&args).args(["--from", &s(&path)]).output().unwrap();
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("too_far (joint limits)"));
}

/// `plan --static` arguments for the UR5e cell: `extra` after the common ones.
fn static_args(files: &[PathBuf; 3], extra: &[&str]) -> Vec<String> {
    let mut a: Vec<String> = plan_args(files).into_iter().take_while(|a| a != "--stations").collect();
    a.extend(
        ["--static", "--candidates", "60", "--random-plans", "12"]
            .iter()
            .chain(extra)
            .map(|a| a.to_string()),
    );
    a
}

#[test]
fn plan_static_chooses_configurations_with_their_sigma_floor_and_files() {
    let tmp = tempfile::tempdir().unwrap();
    let files = inputs(tmp.path());
    let out_dir = tmp.path().join("static");
    let out = handeye()
        .args(static_args(
            &files,
            &["--stations", "3", "--json", "--out", &s(&out_dir)],
        ))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["method"], "static");
    let configurations = doc["configurations"].as_array().unwrap();
    assert_eq!(configurations.len(), 3);
    assert_eq!(doc["steps"].as_array().unwrap().len(), 3);
    let p = &doc["predicted_sigma"];
    let floor = &doc["shared_floor"];
    for key in ["rotation_total_deg", "translation_total"] {
        let (p, f) = (p[key].as_f64().unwrap(), floor[key].as_f64().unwrap());
        assert!(f > 0.0 && f < p, "{key}: floor {f}, predicted {p}");
    }
    assert_eq!(doc["random_plans"]["plans"], 12);
    assert_eq!(doc["inputs"]["noise"]["corner_sigma_px"], 0.008);
    let written: Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("static_plan.json")).unwrap()).unwrap();
    assert_eq!(written, doc);
    // The joint table: ids and degrees, the JSON's joints.
    let csv = std::fs::read_to_string(out_dir.join("joints.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 4, "{csv}");
    assert_eq!(lines[0], "id,j1,j2,j3,j4,j5,j6");
    for (line, k) in lines[1..].iter().zip(configurations) {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells[0], k["id"].as_str().unwrap());
        for (c, q) in cells[1..].iter().zip(k["joints"].as_array().unwrap()) {
            assert!((c.parse::<f64>().unwrap() - q.as_f64().unwrap()).abs() < 1e-6);
        }
    }
    assert!(!out_dir.join("pairs.json").exists());
}

#[test]
fn plan_static_without_a_count_stops_by_gain_and_prints_its_table() {
    let tmp = tempfile::tempdir().unwrap();
    let files = inputs(tmp.path());
    let out = handeye().args(static_args(&files, &[])).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for needle in [
        "camera configurations for the static method on ur5e",
        "would lower the σ by less than 5 %",
        "base_from_flange",
        "predicted σ of the mean flange_from_camera",
        "which more configurations do not average out",
        "random feasible sets of",
        "taken as exact: the camera intrinsics",
    ] {
        assert!(text.contains(needle), "{needle}:\n{text}");
    }
    assert!(text.contains("\ns01 "), "{text}");
}

#[test]
fn plan_static_refuses_eye_to_hand_and_bad_flags_with_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    let files = inputs(tmp.path());
    let mut eye_to_hand = static_args(&files, &[]);
    let k = eye_to_hand.iter().position(|a| a == "eye_in_hand").unwrap();
    eye_to_hand[k] = "eye_to_hand".into();
    let mut marker_without_static = plan_args(&files);
    marker_without_static.extend(["--marker-sigma".to_string(), "0.05".to_string()]);
    for (args, flag) in [
        (eye_to_hand, "--setup"),
        (static_args(&files, &["--min-gain", "1.5"]), "--min-gain"),
        (static_args(&files, &["--marker-sigma=-1"]), "--marker-sigma"),
        (static_args(&files, &["--stations", "0"]), "--stations"),
        (static_args(&files, &["--joint-sigma", "0.01"]), "--joint-sigma"),
        (marker_without_static, "--marker-sigma"),
        (
            static_args(&files, &["--placement-sigma-deg", "NaN"]),
            "--placement-sigma-deg",
        ),
    ] {
        let out = handeye().args(&args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{flag}: {stderr}");
        assert!(stderr.contains(flag), "{flag}: {stderr}");
        assert!(out.stdout.is_empty());
    }
}
