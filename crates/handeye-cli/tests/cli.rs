//! End-to-end tests of the `handeye` command: the paper's numbers through every subcommand, and
//! bad input giving exit code 2 with a message naming the file and field (never a panic, never a
//! partial output file).

mod common;
use common::handeye;

use std::path::{Path, PathBuf};

use serde_json::Value;

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/paper")
}

fn ex(name: &str) -> String {
    examples().join(name).to_string_lossy().into_owned()
}

/// Run, require success, parse stdout as JSON.
fn json(args: &[&str]) -> Value {
    let out = handeye().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{args:?}: stdout is not JSON ({e})"))
}

fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn static_args() -> Vec<String> {
    vec![
        "static".into(),
        "--tracker-from-flange".into(),
        ex("tracker_from_flange.json"),
        "--tracker-from-world".into(),
        ex("tracker_from_world.json"),
        "--world-from-board".into(),
        ex("world_from_board.yaml"),
        "--camera-from-board".into(),
        ex("camera_from_board.json"),
    ]
}

const EQ9_ROTATION: [[f64; 3]; 3] = [
    [0.8278, 0.5607, 0.0204],
    [-0.5599, 0.8279, -0.0349],
    [-0.0363, 0.0176, 0.9993],
];

fn check_eq9(t: &Value) {
    let m: Vec<Vec<f64>> = serde_json::from_value(t["matrix"].clone()).unwrap();
    for r in 0..3 {
        for c in 0..3 {
            assert!((m[r][c] - EQ9_ROTATION[r][c]).abs() < 2e-4, "R[{r}][{c}] = {}", m[r][c]);
        }
    }
    let t = vec_of(&t["translation"]);
    for (a, b) in t.iter().zip([-72.86, -151.20, 123.97]) {
        assert!((a - b).abs() < 0.1, "{t:?}");
    }
}

#[test]
fn static_reproduces_eq9_from_eq5_to_8() {
    let mut args = static_args();
    args.push("--json".into());
    let doc = json(&args.iter().map(String::as_str).collect::<Vec<_>>());
    let fc = &doc["flange_from_camera"];
    assert_eq!(fc["units"], "mm");
    assert_eq!(
        (fc["parent"].as_str(), fc["child"].as_str()),
        (Some("flange"), Some("camera"))
    );
    check_eq9(fc);
    assert_eq!(vec_of(&fc["rotvec"]).len(), 3);
    assert_eq!(vec_of(&fc["quaternion_wxyz"]).len(), 4);
    assert!(
        doc["inputs"]
            .as_array()
            .unwrap()
            .iter()
            .find(|i| i["name"] == "tracker_from_flange")
            .unwrap()["rigidity"]["correction"]
            .as_f64()
            .unwrap()
            > 0.0
    );
}

#[test]
fn static_with_tracker_from_board_gives_the_same_result_and_out_file_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let mut args = static_args();
    args.push("--json".into());
    let doc = json(&args.iter().map(String::as_str).collect::<Vec<_>>());
    let tb = dir.path().join("tracker_from_board.json");
    std::fs::write(&tb, doc["tracker_from_board"].to_string()).unwrap();
    let out = dir.path().join("fc.json");
    let doc2 = json(&[
        "static",
        "--tracker-from-flange",
        &ex("tracker_from_flange.json"),
        "--tracker-from-board",
        tb.to_str().unwrap(),
        "--camera-from-board",
        &ex("camera_from_board.json"),
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    check_eq9(&doc2["flange_from_camera"]);
    let cmp = json(&[
        "compare",
        out.to_str().unwrap(),
        &ex("estimates.json#config1"),
        "--json",
    ]);
    // The written file is the static result; eq. 9 as printed is 9.9 mm away in y.
    assert!(
        (cmp["translation_diff"][1].as_f64().unwrap() + 9.9).abs() < 0.05,
        "{cmp}"
    );
}

#[test]
fn average_matches_eq13_and_eq14() {
    let doc = json(&["average", &ex("estimates.json"), "--method", "rodrigues", "--json"]);
    let w = vec_of(&doc["mean"]["rotvec"]);
    for (a, b) in w.iter().zip([0.0141, 0.0393, -0.5887]) {
        assert!((a - b).abs() < 5e-4, "{w:?}");
    }
    let m: Vec<Vec<f64>> = serde_json::from_value(doc["mean"]["matrix"].clone()).unwrap();
    let eq14 = [
        [0.8309, 0.5554, 0.0330],
        [-0.5548, 0.8316, -0.0245],
        [-0.0411, 0.0021, 0.9992],
    ];
    for r in 0..3 {
        for c in 0..3 {
            assert!((m[r][c] - eq14[r][c]).abs() < 2e-4);
        }
    }
    assert_eq!(doc["spread"]["inputs"].as_array().unwrap().len(), 3);
    assert!(doc["spread"]["inputs"][2]["id"].as_str().unwrap().ends_with("#config3"));
    for method in ["chordal", "geodesic"] {
        let d = json(&["average", &ex("estimates.json"), "--method", method, "--json"]);
        let w = vec_of(&d["mean"]["rotvec"]);
        for (a, b) in w.iter().zip([0.0141, 0.0393, -0.5887]) {
            assert!((a - b).abs() < 2e-3, "{method}: {w:?}");
        }
    }
}

#[test]
fn compare_reproduces_table2() {
    let doc = json(&[
        "compare",
        &ex("table2.json#traditional"),
        &ex("table2.json#static"),
        "--json",
    ]);
    let d = vec_of(&doc["translation_diff"]);
    for (a, b) in d.iter().zip([-0.48, -1.5, -0.9]) {
        assert!((a - b).abs() < 1e-9, "{d:?}");
    }
    assert!((doc["translation_norm"].as_f64().unwrap() - 1.81).abs() < 0.005);
    assert!((doc["rotation_deg"].as_f64().unwrap() - 1.14).abs() < 0.005);
}

#[test]
fn paper_states_the_discrepancy() {
    let out = handeye().arg("paper").output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("DISCREPANCY"), "{text}");
    assert!(text.contains("-151.20"), "{text}");
    let doc = json(&["paper", "--json"]);
    let d = vec_of(&doc["eq9_printed_minus_computed_translation_mm"]);
    assert!((d[1] + 9.9).abs() < 0.05, "{d:?}");
}

#[test]
fn metre_inputs_give_metre_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.json");
    let b = dir.path().join("b.json");
    std::fs::write(
        &a,
        r#"{"parent": "flange", "child": "camera", "units": "m", "translation": [0.1, 0, 0], "rotvec": [0, 0, 0]}"#,
    )
    .unwrap();
    std::fs::write(
        &b,
        r#"{"parent": "flange", "child": "camera", "units": "m", "translation": [0.3, 0, 0], "rotvec": [0, 0, 0]}"#,
    )
    .unwrap();
    let doc = json(&["average", a.to_str().unwrap(), b.to_str().unwrap(), "--json"]);
    assert_eq!(doc["mean"]["units"], "m");
    assert!((vec_of(&doc["mean"]["translation"])[0] - 0.2).abs() < 1e-12);
    let doc = json(&[
        "average",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--json",
        "--units",
        "mm",
    ]);
    assert!((vec_of(&doc["mean"]["translation"])[0] - 200.0).abs() < 1e-9);
}

#[test]
fn convert_round_trips_through_a_vendor_format() {
    let dir = tempfile::tempdir().unwrap();
    let kuka = json(&["convert", &ex("tracker_from_flange.json"), "--to", "kuka", "--json"]);
    assert_eq!(kuka["vendor"]["format"], "kuka");
    let p = dir.path().join("kuka.json");
    std::fs::write(&p, kuka.to_string()).unwrap();
    let cmp = json(&[
        "compare",
        &ex("tracker_from_flange.json"),
        p.to_str().unwrap(),
        "--json",
    ]);
    assert!(cmp["rotation_deg"].as_f64().unwrap() < 1e-10);
    assert!(cmp["translation_norm"].as_f64().unwrap() < 1e-9);
}

#[test]
fn invert_swaps_the_frames() {
    let doc = json(&["invert", &ex("tracker_from_flange.json"), "--json"]);
    assert_eq!(
        (doc["parent"].as_str(), doc["child"].as_str()),
        (Some("flange"), Some("tracker"))
    );
}

struct Bad {
    file: &'static str,
    content: &'static str,
    /// Text the message must contain.
    says: &'static str,
}

const BAD: &[Bad] = &[
    Bad {
        file: "broken.json",
        content: "{\"parent\": \"tracker\",",
        says: "invalid JSON",
    },
    Bad {
        file: "broken.yaml",
        content: "parent: [tracker\n",
        says: "invalid YAML",
    },
    Bad {
        file: "nan.yaml",
        content: "parent: tracker\nchild: flange\ntranslation: [.nan, 0, 0]\nrotvec: [0, 0, 0]\n",
        says: "non-finite",
    },
    Bad {
        file: "nan.json",
        content: r#"{"translation": [NaN, 0, 0], "rotvec": [0, 0, 0]}"#,
        says: "invalid JSON",
    },
    Bad {
        file: "shape.json",
        content: r#"{"matrix": [[1, 0, 0], [0, 1, 0]]}"#,
        says: "`matrix`: expected a 4×4 matrix",
    },
    Bad {
        file: "short.json",
        content: r#"{"translation": [1, 2], "rotvec": [0, 0, 0]}"#,
        says: "`translation`: expected 3 numbers",
    },
    Bad {
        file: "reflection.json",
        content: r#"{"matrix": [[-1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}"#,
        says: "`matrix`: the rotation block is a reflection",
    },
    Bad {
        file: "nonrigid.json",
        content: r#"{"matrix": [[1.02, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}"#,
        says: "`matrix`: the rotation block is not orthonormal: max |RᵀR − I| = 4.040e-2",
    },
    Bad {
        file: "unit.json",
        content: r#"{"units": "inch", "translation": [1, 2, 3], "rotvec": [0, 0, 0]}"#,
        says: "`units`: unknown length unit `inch`",
    },
    Bad {
        file: "euler.json",
        content: r#"{"translation": [1, 2, 3], "euler": {"sequence": "xyzz", "angles_deg": [1, 2, 3]}}"#,
        says: "`euler.sequence`: unknown Euler sequence `xyzz`",
    },
    Bad {
        file: "vendor.json",
        content: r#"{"translation": [1, 2, 3], "vendor": {"format": "kawasaki", "values": [1, 2, 3]}}"#,
        says: "`vendor.format`: unknown robot pose format `kawasaki`",
    },
    Bad {
        file: "inverse.json",
        content: r#"{"parent": "flange", "child": "tracker", "translation": [1, 2, 3], "rotvec": [0, 0, 0]}"#,
        says: "the transform is flange_from_tracker, but tracker_from_flange is needed",
    },
];

#[test]
fn bad_inputs_exit_2_with_file_and_field_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    for bad in BAD {
        let path = dir.path().join(bad.file);
        std::fs::write(&path, bad.content).unwrap();
        let out_file = dir.path().join("out.json");
        let mut args = static_args();
        args[2] = path.to_string_lossy().into_owned();
        args.extend(["--out".into(), out_file.to_string_lossy().into_owned()]);
        let out = handeye().args(&args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{}: {stderr}", bad.file);
        assert!(
            stderr.contains(bad.file),
            "{}: message must name the file: {stderr}",
            bad.file
        );
        assert!(
            stderr.contains(bad.says),
            "{}: expected `{}` in: {stderr}",
            bad.file,
            bad.says
        );
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(out.stdout.is_empty(), "{}: nothing on stdout", bad.file);
        assert!(!out_file.exists(), "{}: no output file on error", bad.file);
    }
}

#[test]
fn missing_file_and_usage_errors_exit_2() {
    let mut args = static_args();
    args[2] = "no/such/file.json".into();
    let out = handeye().args(&args).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("no/such/file.json: cannot read the file"), "{stderr}");
    // A missing required flag, an unknown method, an unknown subcommand.
    for args in [
        vec!["static", "--camera-from-board", "x.json"],
        vec!["average", "a.json", "--method", "median"],
        vec!["frobnicate"],
    ] {
        let out = handeye().args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
    }
    assert!(handeye().arg("--help").output().unwrap().status.success());
}

#[test]
fn undefined_mean_exits_1_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("opposite.json");
    std::fs::write(
        &p,
        r#"{"a": {"translation": [0, 0, 0], "rotvec": [0, 0, 0]},
            "b": {"translation": [0, 0, 0], "rotvec": [3.141592653589793, 0, 0]}}"#,
    )
    .unwrap();
    let out = handeye().args(["average", p.to_str().unwrap()]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot be determined"));
    assert!(out.stdout.is_empty());
}

#[test]
fn mixing_different_transforms_is_refused() {
    let out = handeye()
        .args([
            "compare",
            &ex("tracker_from_flange.json"),
            &ex("camera_from_board.json"),
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not estimates of the same transform"));
}
