//! End-to-end tests of `handeye fk`, `axxb`, `axyb` and `verify`: results against the simulated
//! cell's ground truth in `examples/axxb`, exit code 1 with the reason on degenerate motion, exit
//! code 2 on bad input.

mod common;
use common::{handeye, shared_data};

use std::path::{Path, PathBuf};

use serde_json::Value;

fn ex(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/axxb")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

fn json(args: &[&str]) -> Value {
    let out = handeye().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{args:?}: not JSON ({e})"))
}

fn vec3(v: &Value) -> [f64; 3] {
    let a: Vec<f64> = v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    [a[0], a[1], a[2]]
}

/// `δᵀC⁻¹δ` of `truth` in `x`'s covariance (the document's left perturbation, metres),
/// `δ = log(truth·x⁻¹)`.
fn mahalanobis2(x: &Value, truth: &Value) -> f64 {
    use handeye::geometry::Se3;
    use nalgebra::{Matrix6, Vector3};
    let se3 = |v: &Value| {
        let a = |k: &str| Vector3::from_iterator(vec3(&v[k]));
        Se3::from_rotvec_translation(&a("rotvec"), &a("translation"))
    };
    let c = Matrix6::from_fn(|i, j| x["covariance"]["values"][i][j].as_f64().expect("covariance"));
    let e = (se3(truth) * se3(x).inverse()).log();
    (e.transpose() * c.try_inverse().expect("invertible") * e)[(0, 0)]
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

#[test]
fn axxb_all_recovers_the_simulated_flange_from_camera() {
    let truth: Value =
        serde_json::from_str(&std::fs::read_to_string(ex("flange_from_camera_true.json")).unwrap()).unwrap();
    let doc = json(&["axxb", "--pairs", &ex("pairs.json"), "--method", "all", "--json"]);
    assert_eq!(doc["setup"], "eye_in_hand");
    assert_eq!(doc["result_method"], "nonlinear");
    assert_eq!(doc["units"], "m");
    let x = &doc["flange_from_camera"];
    // 10 stations with 0.05° / 0.3 mm camera noise: within 1 mm and 0.1°.
    assert!(dist(vec3(&x["translation"]), vec3(&truth["translation"])) < 1e-3, "{x}");
    assert!(dist(vec3(&x["rotvec"]), vec3(&truth["rotvec"])) < 0.1f64.to_radians());
    for m in ["tsai", "park", "horaud", "andreff", "daniilidis", "nonlinear"] {
        assert!(doc["methods"][m]["flange_from_camera"]["matrix"].is_array(), "{m}");
    }
    assert!(doc["disagreement"]["rotation_deg"].as_f64().unwrap() < 0.2);
    let pairs = doc["residuals"]["pairs"].as_array().unwrap();
    assert_eq!(pairs.len(), 10);
    assert_eq!(pairs[0]["id"], "pose01");
    assert!(doc["base_from_target"]["matrix"].is_array());
    // The CSV form of the same pairs gives the same result.
    let csv = json(&["axxb", "--pairs", &ex("pairs.csv"), "--method", "park", "--json"]);
    let park = &doc["methods"]["park"]["flange_from_camera"];
    assert!(
        dist(
            vec3(&csv["flange_from_camera"]["translation"]),
            vec3(&park["translation"])
        ) < 1e-9
    );
}

#[test]
fn axyb_returns_both_transforms() {
    let doc = json(&[
        "axyb",
        "--pairs",
        &ex("pairs.json"),
        "--method",
        "all",
        "--json",
        "--units",
        "mm",
    ]);
    let y = vec3(&doc["base_from_target"]["translation"]);
    assert!(dist(y, [550.0, 120.0, 90.0]) < 2.0, "{y:?}");
    assert!(doc["methods"]["shah"]["flange_from_camera"].is_object());
    assert!(doc["methods"]["li"]["flange_from_camera"].is_object());
}

fn write_pairs(dir: &Path, poses: &[([f64; 3], [f64; 3])]) -> PathBuf {
    // Camera poses consistent with X = identity and Y = (no rotation, 600 mm up): C = F⁻¹·Y.
    let y = handeye::geometry::Se3::from_rotvec_translation(
        &nalgebra::Vector3::zeros(),
        &nalgebra::Vector3::new(1.0, 2.0, 600.0),
    );
    let pairs: Vec<String> = poses
        .iter()
        .enumerate()
        .map(|(k, (w, t))| {
            let f = handeye::geometry::Se3::from_rotvec_translation(
                &nalgebra::Vector3::from(*w),
                &nalgebra::Vector3::from(*t),
            );
            let c = f.inverse() * y;
            let (cw, ct) = (c.rotvec(), c.translation);
            format!(
                r#"{{"id": "p{k}", "base_from_flange": {{"translation": [{}, {}, {}], "rotvec": [{}, {}, {}]}},
                  "camera_from_target": {{"translation": [{}, {}, {}], "rotvec": [{}, {}, {}]}}}}"#,
                t[0], t[1], t[2], w[0], w[1], w[2], ct.x, ct.y, ct.z, cw.x, cw.y, cw.z
            )
        })
        .collect();
    let p = dir.join("pairs.json");
    std::fs::write(
        &p,
        format!(r#"{{"setup": "eye_in_hand", "pairs": [{}]}}"#, pairs.join(",")),
    )
    .unwrap();
    p
}

#[test]
fn degenerate_motion_exits_1_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    // Rotations about z only.
    let about_z: Vec<_> = (0..6)
        .map(|k| ([0.0, 0.0, 0.3 * k as f64], [400.0 + 10.0 * k as f64, 0.0, 500.0]))
        .collect();
    let p = write_pairs(dir.path(), &about_z);
    let out = handeye()
        .args(["axxb", "--pairs", p.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("along u is unobservable"), "{err}");
    assert!(out.stdout.is_empty(), "a number was printed");
    // Two poses.
    let p = write_pairs(dir.path(), &about_z[..2]);
    let out = handeye()
        .args(["axyb", "--pairs", p.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("at least 3"));
    // Pure translations.
    let shifts: Vec<_> = (0..5)
        .map(|k| ([0.1, 0.2, 0.3], [400.0 + 40.0 * k as f64, 10.0 * k as f64, 500.0]))
        .collect();
    let p = write_pairs(dir.path(), &shifts);
    let out = handeye()
        .args(["axxb", "--pairs", p.to_str().unwrap(), "--method", "all"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no motion rotates"));
}

#[test]
fn bad_input_exits_2_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("p.json");
    std::fs::write(&p, r#"{"pairs": []}"#).unwrap();
    let out = handeye()
        .args(["axxb", "--pairs", p.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("`setup`"));
    let out = handeye()
        .args(["axxb", "--pairs", &ex("pairs.json"), "--method", "magic"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = handeye()
        .args(["axxb", "--pairs", &ex("pairs.json"), "--import", "moveit"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--setup"));
}

#[test]
fn fk_of_the_ur5e_zero_pose() {
    let doc = json(&[
        "fk",
        "--robot",
        "ur5e",
        "--joints",
        &ex("ur5e_joints.csv"),
        "--degrees",
        "--json",
    ]);
    let t = &doc["transforms"];
    assert_eq!(t[0]["name"], "zero");
    assert!(dist(vec3(&t[0]["translation"]), [-817.2, -232.9, 62.8]) < 1e-9);
    assert!(dist(vec3(&t[1]["translation"]), [0.0, -232.9, 1079.4]) < 1e-9);
    let out = handeye()
        .args(["fk", "--robot", "no_such_robot", "--joints", &ex("ur5e_joints.csv")])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("ur5e"));
}

#[test]
fn verify_compares_with_the_static_result() {
    // verify = axxb (nonlinear) followed by the Table II comparison: check it against the two
    // commands run separately.
    let dir = tempfile::tempdir().unwrap();
    let x = dir.path().join("x.json");
    let out = handeye()
        .args([
            "axxb",
            "--pairs",
            &ex("pairs.json"),
            "--method",
            "nonlinear",
            "--out",
            x.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let cmp = json(&[
        "compare",
        x.to_str().unwrap(),
        &ex("static_flange_from_camera.json"),
        "--json",
        "--units",
        "mm",
    ]);
    let doc = json(&[
        "verify",
        "--static",
        &ex("static_flange_from_camera.json"),
        "--pairs",
        &ex("pairs.json"),
        "--json",
        "--units",
        "mm",
    ]);
    let d = &doc["static_minus_traditional"];
    assert!(
        dist(vec3(&d["translation_diff"]), vec3(&cmp["translation_diff"])) < 1e-6,
        "{d} vs {cmp}"
    );
    assert!((d["rotation_deg"].as_f64().unwrap() - cmp["rotation_deg"].as_f64().unwrap()).abs() < 1e-9);
    // The example's static result is the truth moved by 1 mm and 0.1°, the AX=XB result is within
    // the simulated noise (0.7 mm, 0.05°) of the truth.
    let n = d["translation_norm"].as_f64().unwrap();
    assert!(n < 2.0 && d["rotation_deg"].as_f64().unwrap() < 0.2, "{d}");
    // An eye-to-hand set cannot verify a flange_from_camera.
    let bad = dir.path().join("eth.json");
    let text = std::fs::read_to_string(ex("pairs.json"))
        .unwrap()
        .replace("eye_in_hand", "eye_to_hand");
    std::fs::write(&bad, text).unwrap();
    let out = handeye()
        .args([
            "verify",
            "--static",
            &ex("static_flange_from_camera.json"),
            "--pairs",
            bad.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn the_three_fishros_pairs_exit_1_naming_the_undetermined_part() {
    let Some(dir) = shared_data("fishros-aubo") else {
        return;
    };
    let f = dir.join("base_hand_on_eye_test_data.csv");
    for method in ["park", "all"] {
        let out = handeye()
            .args([
                "axxb",
                "--pairs",
                f.to_str().unwrap(),
                "--import",
                "aubo",
                "--method",
                method,
            ])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1));
        let err = String::from_utf8_lossy(&out.stderr);
        // 3 stations, 2 independent motions with axes 4° apart: the translation along the common
        // axis is predicted to ±600 mm.
        assert!(
            err.contains("the translation of flange_from_camera is not determined"),
            "{err}"
        );
        assert!(err.contains("spread 4.0°"), "{err}");
        assert!(out.stdout.is_empty(), "a number was printed");
    }
}

#[test]
fn moveit_samples_import_through_the_command() {
    let Some(dir) = shared_data("moveit-pose-samples") else {
        return;
    };
    let f = dir.join("pose_samples.json");
    let doc = json(&[
        "axxb",
        "--pairs",
        f.to_str().unwrap(),
        "--import",
        "moveit",
        "--setup",
        "eye_to_hand",
        "--json",
        "--robust",
    ]);
    let t = vec3(&doc["base_from_camera"]["translation"]);
    assert!(dist(t, [0.659, -0.249, 0.830]) < 1.5e-3, "{t:?}");
    assert!(doc["rejected"].is_array());
}

#[test]
fn moveit_eye_to_hand_pairs_labelled_eye_in_hand_exit_1_naming_setup() {
    let Some(dir) = shared_data("moveit-pose-samples") else {
        return;
    };
    let f = dir.join("pose_samples.json");
    let args = [
        "axxb",
        "--pairs",
        f.to_str().unwrap(),
        "--import",
        "moveit",
        "--setup",
        "eye_in_hand",
    ];
    let out = handeye().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("inconsistent") && err.contains("check `setup`"), "{err}");
    assert!(
        err.contains("--accept-inconsistent"),
        "the flag, not the option field: {err}"
    );
    assert!(out.stdout.is_empty(), "a number was printed");
    // On request the estimate comes back, flagged.
    let mut accept = args.to_vec();
    accept.extend(["--accept-inconsistent", "--json"]);
    let doc = json(&accept);
    assert_eq!(doc["consistent"], Value::Bool(false));
    assert_eq!(doc["consistency_test"]["consistent"], Value::Bool(false));
    assert!(
        doc["consistency_test"]["likely_cause"]
            .as_str()
            .unwrap()
            .contains("setup")
    );
}

#[test]
fn the_default_reports_consistency_and_rejection() {
    let doc = json(&["axxb", "--pairs", &ex("pairs.json"), "--json"]);
    assert_eq!(doc["result_method"], "nonlinear");
    assert_eq!(doc["consistent"], Value::Bool(true));
    assert!(doc["flange_from_camera"]["covariance"].is_object());
    assert!(doc["rejected"].is_array());
    let t = &doc["consistency_test"];
    assert!(t["chi2"].as_f64().unwrap() <= t["threshold"].as_f64().unwrap());
    // --no-robust: not tested for outliers; the text says so.
    let out = handeye()
        .args(["axxb", "--pairs", &ex("pairs.json"), "--no-robust"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("outliers: not tested") && text.contains("consistency: χ²"),
        "{text}"
    );
}

#[test]
fn estimate_scale_recovers_the_scale_of_the_camera_translations() {
    // The example's pairs with the camera's translations divided by 0.37.
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(ex("pairs.csv")).unwrap();
    let lines: Vec<String> = text
        .lines()
        .map(|l| {
            if l.starts_with('#') || l.starts_with("id") {
                return l.to_string();
            }
            let mut c: Vec<String> = l.split(',').map(str::to_string).collect();
            for v in &mut c[7..10] {
                *v = format!("{:.9}", v.parse::<f64>().unwrap() / 0.37);
            }
            c.join(",")
        })
        .collect();
    let p = dir.path().join("scaled.csv");
    std::fs::write(&p, lines.join("\n")).unwrap();
    let doc = json(&["axxb", "--pairs", p.to_str().unwrap(), "--estimate-scale", "--json"]);
    let s = doc["scale"]["value"].as_f64().unwrap();
    let std = doc["scale"]["std"].as_f64().unwrap();
    assert!(
        (s / 0.37 - 1.0).abs() < 0.01 && (s - 0.37).abs() < 4.0 * std,
        "{s} ± {std}"
    );
    let truth: Value =
        serde_json::from_str(&std::fs::read_to_string(ex("flange_from_camera_true.json")).unwrap()).unwrap();
    // The truth inside the 95 % region of (X, s)'s covariance of X: 10 stations determine X's
    // translation to σ ≈ 0.4–0.6 mm per axis (seen: 1.0 mm from the truth, the same data without
    // the scale 0.95 mm), so a fixed 1 mm would be a coin toss, not a property of the estimator.
    let x = &doc["flange_from_camera"];
    let m2 = mahalanobis2(x, &truth);
    eprintln!("--estimate-scale: s {s} ± {std}, Mahalanobis² of the truth {m2:.2}");
    assert!(m2 < 12.59, "Mahalanobis² {m2} (χ²₆ 95 %: 12.59): {x}");
    // Without the option the same data are refused: the translations disagree by 1/0.37.
    let out = handeye()
        .args(["axxb", "--pairs", p.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    // Text output says it in words.
    let out = handeye()
        .args(["axxb", "--pairs", p.to_str().unwrap(), "--estimate-scale"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    let said = text
        .split("scale of the camera's translations: s = ")
        .nth(1)
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|v| v.parse::<f64>().ok())
        .unwrap_or_else(|| panic!("no scale in the text output:\n{text}"));
    assert!((said - s).abs() < 1e-6, "text says s = {said}, the JSON {s}");
}

#[test]
fn two_streams_give_the_clock_offset() {
    use handeye::geometry::Se3;
    use nalgebra::Vector3;
    let x = Se3::from_rotvec_translation(&Vector3::new(0.1, -0.2, 1.5), &Vector3::new(50.0, -30.0, 80.0));
    let y = Se3::from_rotvec_translation(&Vector3::new(3.0, 0.1, 0.2), &Vector3::new(600.0, 100.0, 50.0));
    let flange = |t: f64| {
        Se3::from_rotvec_translation(
            &Vector3::new(
                0.5 * (0.7 * t).sin(),
                0.4 * (0.5 * t + 1.0).sin() + 0.15 * (2.3 * t).sin(),
                0.6 * (0.3 * t + 2.0).sin(),
            ),
            &Vector3::new(500.0 + 150.0 * (0.4 * t).sin(), 150.0 * (0.6 * t + 0.5).sin(), 400.0),
        )
    };
    let row = |t: f64, p: &Se3| {
        let r = p.rotvec();
        let v = p.translation;
        format!(
            "{t:.6},{:.6},{:.6},{:.6},{:.9},{:.9},{:.9}",
            v.x, v.y, v.z, r.x, r.y, r.z
        )
    };
    let header = "# units: mm\n# pose: rotvec\nt,x,y,z,rx,ry,rz\n";
    let robot: Vec<String> = (0..=2000)
        .map(|k| k as f64 / 100.0)
        .map(|t| row(t, &flange(t)))
        .collect();
    // Camera clock 50 ms behind the robot's, noise-free, every 7th frame dropped.
    let camera: Vec<String> = (0..570)
        .filter(|k| k % 7 != 3)
        .map(|k| 0.6 + k as f64 / 30.0)
        .map(|tau| row(tau, &(x.inverse() * flange(tau + 0.05).inverse() * y)))
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let (r, c) = (dir.path().join("robot.csv"), dir.path().join("camera.csv"));
    std::fs::write(&r, format!("{header}{}\n", robot.join("\n"))).unwrap();
    std::fs::write(&c, format!("{header}{}\n", camera.join("\n"))).unwrap();
    let (r, c) = (r.to_str().unwrap(), c.to_str().unwrap());
    let args = [
        "axxb",
        "--robot-stream",
        r,
        "--camera-stream",
        c,
        "--setup",
        "eye_in_hand",
    ];
    let doc = json(&[&args[..], &["--json"]].concat());
    let d = doc["clock_offset_s"]["value"].as_f64().unwrap();
    assert!((d - 0.05).abs() < 1e-3, "{d}");
    let t = vec3(&doc["flange_from_camera"]["translation"]);
    assert!(dist(t, [50.0, -30.0, 80.0]) < 0.5, "{t:?}");
    // Without --setup: a usage error (exit 2).
    let out = handeye().args(&args[..5]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    // A search range beyond 5 s is refused by the library, naming the flag.
    let out = handeye()
        .args(args)
        .args(["--max-clock-offset", "1e12"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--max-clock-offset"));
}

#[test]
fn cross_validate_reports_the_halves_of_moveits_samples_beside_the_same_result() {
    let Some(dir) = shared_data("moveit-pose-samples") else {
        return;
    };
    let f = dir.join("pose_samples.json");
    let base = [
        "axxb",
        "--pairs",
        f.to_str().unwrap(),
        "--import",
        "moveit",
        "--setup",
        "eye_to_hand",
        "--json",
    ];
    let plain = json(&base);
    let doc = json(&[&base[..], &["--cross-validate=6"]].concat());
    assert!(plain.get("cross_validation").is_none());
    assert_eq!(
        doc["base_from_camera"], plain["base_from_camera"],
        "the result is the same"
    );
    let cv = &doc["cross_validation"];
    assert_eq!(cv["halvings"], 6);
    assert_eq!(cv["units"], "m");
    let halves = cv["halves"].as_array().unwrap();
    assert_eq!(halves.len(), 6);
    for h in halves {
        let (a, b) = (h["first"].as_array().unwrap(), h["second"].as_array().unwrap());
        assert_eq!(a.len() + b.len(), 50);
        assert!(a.iter().all(|id| !b.contains(id)), "the halves are disjoint");
    }
    let names: Vec<&str> = cv["components"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["rx", "ry", "rz", "tx", "ty", "tz"]);
    // Seen: RMS Mahalanobis z 0.79 over 10 halvings (crates/handeye/tests/axxb_crossval.rs).
    let m = cv["rms_mahalanobis"].as_f64().unwrap();
    assert!(m > 0.4 && m < 1.5, "{m}");
    assert_eq!(cv["verdict"]["explained"], true);
    // The halves' X differ by about a millimetre: in metres in a metre document.
    let t = cv["median_translation"].as_f64().unwrap();
    assert!(t > 1e-4 && t < 1e-2, "{t}");
}

#[test]
fn cross_validate_in_text_and_refused_below_8_stations_naming_the_flag() {
    // examples/axxb: 10 stations, halves of 5.
    let out = handeye()
        .args(["axxb", "--pairs", &ex("pairs.json"), "--cross-validate=4"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        text.contains("split-half cross-validation of X's covariance, 4 halvings"),
        "{text}"
    );
    assert!(text.contains("RMS Mahalanobis z"), "{text}");
    // The first 6 of its pairs.
    let mut doc: Value = serde_json::from_str(&std::fs::read_to_string(ex("pairs.json")).unwrap()).unwrap();
    doc["pairs"].as_array_mut().unwrap().truncate(6);
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("six.json");
    std::fs::write(&f, doc.to_string()).unwrap();
    let out = handeye()
        .args(["axxb", "--pairs", f.to_str().unwrap(), "--cross-validate"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("--cross-validate") && err.contains("at least 8"), "{err}");
    assert!(out.stdout.is_empty());
}

#[test]
fn a_pairs_file_with_joints_and_robot_accuracy_takes_the_dh_errors_as_known() {
    use handeye::motion::{AxxbMethod, CalibrateOptions, Selection, Setup, calibrate_axxb};
    use handeye::sim::regimes::{CameraNoise, Regime, RobotNoise};
    // A UR5e whose DH parameters err by 0.5 mm / 0.05°, 20 pairs, a precise camera.
    let regime = Regime {
        robot: RobotNoise::Dh {
            length_mm: 0.5,
            angle_deg: 0.05,
        },
        camera: CameraNoise {
            rotation_deg: 0.01,
            lateral_mm: 0.3,
            depth_factor: 1.0,
        },
        pairs: 20,
        spread_deg: 45.0,
        setup: Setup::EyeInHand,
    };
    let d = regime.draw(5301).unwrap();
    let accuracy = serde_json::json!({"dh_length_sigma_mm": 0.5, "dh_angle_sigma_deg": 0.05, "joint_sigma_deg": 0.0});
    let pairs: Vec<Value> = d
        .set
        .pairs
        .iter()
        .zip(&d.joints)
        .map(|(p, q)| {
            let c = &p.camera_from_target;
            let q_deg: Vec<f64> = q.iter().map(|v| v.to_degrees()).collect();
            serde_json::json!({"id": p.id, "joints": q_deg,
                "camera_from_target": {"translation": c.translation.as_slice(), "rotvec": c.rotvec().as_slice()}})
        })
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, with_accuracy: bool| {
        let mut doc = serde_json::json!({"setup": "eye_in_hand", "units": "mm", "robot": "ur5e", "pairs": pairs});
        if with_accuracy {
            doc["robot_accuracy"] = accuracy.clone();
        }
        let p = dir.path().join(name);
        std::fs::write(&p, serde_json::to_string(&doc).unwrap()).unwrap();
        p.to_string_lossy().into_owned()
    };
    let stated = json(&["axxb", "--pairs", &write("stated.json", true), "--json"]);
    let plain = json(&["axxb", "--pairs", &write("plain.json", false), "--json"]);
    // The command renders the library's workflow on the set with the stated errors.
    let set = regime.with_true_errors(&d).unwrap();
    let mut set = set.clone();
    set.camera_errors = None;
    let library = calibrate_axxb(
        &set,
        Selection::One(AxxbMethod::Nonlinear),
        &CalibrateOptions::default(),
        None,
    )
    .unwrap();
    let x = &stated["flange_from_camera"];
    let t = vec3(&x["translation"]);
    let lib = library.solution.x.translation;
    assert!(
        dist(t, [lib.x, lib.y, lib.z]) < 1e-6,
        "{t:?} against the library's {lib}"
    );
    let t_plain = vec3(&plain["flange_from_camera"]["translation"]);
    let truth = d.x.translation;
    let truth = [truth.x, truth.y, truth.z];
    eprintln!(
        "robot_accuracy: {:.3} mm from the truth, without it {:.3} mm",
        dist(t, truth),
        dist(t_plain, truth)
    );
    assert!(dist(t, t_plain) > 1e-3, "the accuracy changed nothing");
    let truth_doc = serde_json::json!({"translation": truth, "rotvec": d.x.rotvec().as_slice()});
    let m2 = mahalanobis2(x, &truth_doc);
    assert!(m2 < 12.59, "Mahalanobis² {m2} (χ²₆ 95 %: 12.59)");
}
