//! End-to-end tests of `handeye fit`, `handeye frame` and `handeye register` on the example
//! point files (made by `tools/examples/measure_points.py` from the paper's eq. 5 and eq. 6 with
//! σ = 0.05 mm probe noise), the NIST reference data, and bad or degenerate input.

mod common;
use common::handeye;

use std::path::{Path, PathBuf};

use serde_json::Value;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn ex(name: &str) -> String {
    repo()
        .join("examples/measure")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

fn paper(name: &str) -> String {
    repo().join("examples/paper").join(name).to_string_lossy().into_owned()
}

fn json(args: &[&str]) -> Value {
    let out = handeye().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{args:?}: stdout is not JSON ({e})"))
}

/// Run, require `code`, return stderr.
fn fails(args: &[&str], code: i32) -> String {
    let out = handeye().args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(code), "{args:?}: {stderr}");
    assert!(out.stdout.is_empty(), "{args:?}: printed a result despite failing");
    stderr
}

fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    serde_json::from_value(v["matrix"].clone()).unwrap()
}

/// Rotation angle (degrees) between two 4×4 matrices' rotation blocks, via the quaternion-free
/// `atan2(|skew|, trace)` form of `log(AᵀB)`, and the distance between their translations.
fn pose_difference(a: &[Vec<f64>], b: &[Vec<f64>]) -> (f64, f64) {
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = (0..3).map(|k| a[k][i] * b[k][j]).sum();
        }
    }
    let skew = [r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]];
    let s = (skew[0] * skew[0] + skew[1] * skew[1] + skew[2] * skew[2]).sqrt() / 2.0;
    let c = (r[0][0] + r[1][1] + r[2][2] - 1.0) / 2.0;
    let t = ((0..3).map(|i| (a[i][3] - b[i][3]).powi(2)).sum::<f64>()).sqrt();
    (s.atan2(c).to_degrees(), t)
}

fn paper_matrix(name: &str) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(paper(name)).unwrap();
    matrix(&serde_json::from_str::<Value>(&text).unwrap())
}

fn block_args<'a>(primary: &'a str, secondary: &'a str, tertiary: &'a str) -> Vec<&'a str> {
    vec![
        "frame",
        "block",
        "--primary",
        primary,
        "--secondary",
        secondary,
        "--tertiary",
        tertiary,
    ]
}

#[test]
fn block_frame_recovers_eq5_and_feeds_static() {
    let (p, s, t) = (
        ex("block.csv#primary"),
        ex("block.csv#secondary"),
        ex("block.csv#tertiary"),
    );
    let dir = tempfile::tempdir().unwrap();
    let doc_path = dir.path().join("world.json");
    let out_path = dir.path().join("tracker_from_world.yaml");
    let mut args = block_args(&p, &s, &t);
    let out_s = out_path.to_string_lossy().into_owned();
    args.extend(["--json", "--sigma", "0.05", "--out", &out_s]);
    let doc = json(&args);
    let tw = &doc["tracker_from_world"];
    assert_eq!(
        (tw["parent"].as_str(), tw["child"].as_str()),
        (Some("tracker"), Some("world"))
    );
    // The example was generated from the paper's eq. 5 (rounded to 4 digits, projected on SO(3)).
    let (rot, trans) = pose_difference(&matrix(tw), &paper_matrix("tracker_from_world.json"));
    assert!(rot < 0.2 && trans < 0.3, "{rot}° {trans} mm");
    for key in ["rms", "max_residual"] {
        assert!(doc[key].as_f64().unwrap() > 0.0 && doc[key].as_f64().unwrap() < 0.2);
    }
    assert_eq!(tw["covariance"]["values"].as_array().unwrap().len(), 6);
    assert_eq!(doc["sigma_source"], "given");
    let angle = doc["angles_deg"]["primary_secondary"].as_f64().unwrap();
    assert!((angle - 90.0).abs() < 0.2, "{angle}");
    assert_eq!(doc["faces"]["primary"]["normal"].as_array().unwrap().len(), 3);
    // The whole document is a transform file that `handeye static` reads, and so is --out.
    std::fs::write(&doc_path, serde_json::to_string(&doc).unwrap()).unwrap();
    for world in [doc_path.to_string_lossy().into_owned(), out_s.clone()] {
        let r = json(&[
            "static",
            "--tracker-from-flange",
            &paper("tracker_from_flange.json"),
            "--tracker-from-world",
            &world,
            "--world-from-board",
            &paper("world_from_board.yaml"),
            "--camera-from-board",
            &paper("camera_from_board.json"),
            "--json",
        ]);
        let t = vec_of(&r["flange_from_camera"]["translation"]);
        // Eq. 4 on the published eq. 5–8 gives (−72.83, −151.20, 123.98) mm; the probed world
        // frame differs from eq. 5 by the probe noise only.
        for (a, b) in t.iter().zip([-72.83, -151.20, 123.98]) {
            assert!((a - b).abs() < 1.5, "{t:?}");
        }
    }
}

#[test]
fn flange_frame_recovers_eq6_with_pin_hole_and_single_point() {
    let (face, cyl, pin) = (ex("flange.csv#face"), ex("flange.csv#cylinder"), ex("flange.csv#pin"));
    let doc = json(&[
        "frame",
        "flange",
        "--face",
        &face,
        "--cylinder",
        &cyl,
        "--x-ref",
        &pin,
        "--sigma",
        "0.05",
        "--json",
    ]);
    let tf = &doc["tracker_from_flange"];
    let (rot, trans) = pose_difference(&matrix(tf), &paper_matrix("tracker_from_flange.json"));
    assert!(rot < 0.3 && trans < 0.3, "{rot}° {trans} mm");
    let radius = doc["circle"]["radius"].as_f64().unwrap();
    assert!((radius - 40.0).abs() < 0.05, "{radius}");
    assert!((doc["x_ref"]["distance_from_axis"].as_f64().unwrap() - 31.5).abs() < 0.1);
    assert!(doc["cylinder"]["axis_to_normal_deg"].as_f64().unwrap() < 2.0);
    assert!(tf["covariance"]["std_rotation_deg"].as_array().unwrap().len() == 3);
    // The text form names the parts.
    let out = handeye()
        .args(["frame", "flange", "--face", &face, "--cylinder", &cyl, "--x-ref", &pin])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("tracker_from_flange (mm)") && text.contains("pin hole radius"),
        "{text}"
    );
}

#[test]
fn register_by_distances_gives_tracker_from_flange() {
    let doc = json(&[
        "register",
        "--reference",
        &ex("markers_flange.csv"),
        "--measured",
        &ex("markers_measured.txt"),
        "--child",
        "flange",
        "--json",
    ]);
    assert_eq!(doc["matching"], "distance");
    let (rot, trans) = pose_difference(
        &matrix(&doc["tracker_from_flange"]),
        &paper_matrix("tracker_from_flange.json"),
    );
    assert!(rot < 0.3 && trans < 0.3, "{rot}° {trans} mm");
    let rows = doc["residuals"].as_array().unwrap();
    assert_eq!(rows.len(), 5);
    // The measured file lists m3 first.
    assert_eq!(rows[0]["reference"], "m3");
    assert!((doc["scale"].as_f64().unwrap() - 1.0).abs() < 1e-3);
}

#[test]
fn board_frame_from_probed_corners() {
    let doc = json(&[
        "frame",
        "board",
        "--board",
        &ex("board.yaml"),
        "--points",
        &ex("board_probed.csv"),
        "--json",
    ]);
    assert_eq!(doc["matching"], "id");
    // The example board lies on the block (eq. 5) with its corner 0_0 at world (−290, −230, 0).
    let m = matrix(&doc["tracker_from_board"]);
    let w = paper_matrix("tracker_from_world.json");
    let (rot, _) = pose_difference(&m, &w);
    assert!(rot < 0.3, "{rot}°");
    let expected: Vec<f64> = (0..3).map(|i| w[i][0] * -290.0 + w[i][1] * -230.0 + w[i][3]).collect();
    for i in 0..3 {
        assert!((m[i][3] - expected[i]).abs() < 0.5, "{:?} vs {expected:?}", m);
    }
}

/// `--board chessboard:8x6:30` (the inner-corner grid of detection's board spec) is the same
/// board as the example's `board.yaml` (8 × 6 inner corners, 30 mm): the same frame to the last
/// digit. Without a square size it is refused, naming `--board`.
#[test]
fn board_frame_from_a_chessboard_spec() {
    let args = |board: &str| {
        json(&[
            "frame",
            "board",
            "--board",
            board,
            "--points",
            &ex("board_probed.csv"),
            "--json",
        ])
    };
    let from_file = args(&ex("board.yaml"));
    let from_spec = args("chessboard:8x6:30mm");
    assert_eq!(from_spec["matching"], "id");
    assert_eq!(
        from_spec["tracker_from_board"], from_file["tracker_from_board"],
        "{from_spec}"
    );
    assert_eq!(
        matrix(&args("chessboard:8x6:3cm")["tracker_from_board"]),
        matrix(&from_file["tracker_from_board"])
    );
    let e = fails(
        &[
            "frame",
            "board",
            "--board",
            "chessboard:8x6",
            "--points",
            &ex("board_probed.csv"),
        ],
        2,
    );
    assert!(e.contains("square size") && e.contains("--board"), "{e}");
    let e = fails(
        &[
            "frame",
            "board",
            "--board",
            "chessboard:8",
            "--points",
            &ex("board_probed.csv"),
        ],
        2,
    );
    assert!(e.contains("chessboard:COLSxROWS"), "{e}");
}

#[test]
fn fits_report_their_fields() {
    let s = json(&["fit", "sphere", &ex("ball.txt"), "--json"]);
    let c = vec_of(&s["center"]);
    for (a, b) in c.iter().zip([120.0, -45.0, 880.0]) {
        assert!((a - b).abs() < 0.2, "{c:?}");
    }
    assert!((s["radius"].as_f64().unwrap() - 12.7).abs() < 0.1);
    let names: Vec<&str> = s["parameter_covariance"]["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(names, ["center_x", "center_y", "center_z", "radius"]);
    let p = json(&["fit", "plane", &ex("block.csv#primary"), "--json"]);
    assert!(p["point"].is_array() && p["normal"].is_array() && p["rms"].is_number());
    assert_eq!(p["residuals"].as_array().unwrap().len(), 12);
    let c = json(&["fit", "cylinder", &ex("flange.csv#cylinder"), "--json"]);
    assert!((c["radius"].as_f64().unwrap() - 40.0).abs() < 0.05);
    assert!(c["axis_point"].is_array() && c["axis_direction"].is_array());
    let dir = tempfile::tempdir().unwrap();
    let ring: Vec<[f64; 3]> = (0..9)
        .map(|i| {
            let t = i as f64 * 0.7;
            [10.0 + 3.0 * t.cos(), 3.0 * t.sin(), 0.002 * (i % 2) as f64]
        })
        .collect();
    let ring = write_points(dir.path(), "ring.txt", &ring);
    let c = json(&["fit", "circle", &ring, "--json"]);
    assert!((c["radius"].as_f64().unwrap() - 3.0).abs() < 0.01);
    assert!(c["center"].is_array() && c["normal"].is_array());
    let line: Vec<[f64; 3]> = (0..8)
        .map(|i| {
            [
                i as f64 * 10.0,
                5.0 + 0.01 * (i % 3) as f64,
                -2.0 - 0.01 * (i % 2) as f64,
            ]
        })
        .collect();
    let line = write_points(dir.path(), "line.txt", &line);
    let l = json(&["fit", "line", &line, "--json", "--robust"]);
    assert!(vec_of(&l["direction"])[0] > 0.9999);
    // Metres in, metres out.
    let m = json(&["fit", "sphere", &ex("ball.txt"), "--units", "m", "--json"]);
    assert_eq!(m["units"], "m");
    assert!((m["radius"].as_f64().unwrap() - 0.0127).abs() < 1e-4);
}

#[test]
fn robust_fit_lists_the_outlier() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("plane.csv");
    let mut text = String::from("x,y,z\n");
    for i in 0..30 {
        let (x, y) = ((i % 6) as f64 * 10.0, (i / 6) as f64 * 12.0);
        let z = if i == 17 {
            2.5
        } else {
            0.01 * ((i * 7 % 5) as f64 - 2.0)
        };
        text += &format!("{x},{y},{z}\n");
    }
    std::fs::write(&path, text).unwrap();
    let p = path.to_string_lossy().into_owned();
    let doc = json(&["fit", "plane", &p, "--robust", "--json"]);
    let rejected = doc["rejected"].as_array().unwrap();
    assert_eq!(rejected.len(), 1, "{rejected:?}");
    assert_eq!(rejected[0]["line"], 19);
    assert!(doc["rms"].as_f64().unwrap() < 0.02);
}

#[test]
fn nist_plane_cylinder_and_cone_through_the_command_line() {
    let dir = repo().join("../shared/data/nist-l2");
    if !dir.is_dir() {
        assert!(
            std::env::var("CI").map_or(true, |v| v != "true"),
            "test data {} is missing, and CI=true requires it",
            dir.display()
        );
        eprintln!("notice: skipping, test data {} is absent", dir.display());
        return;
    }
    let read = |p: &Path| -> Vec<f64> {
        std::fs::read_to_string(p)
            .unwrap()
            .split_whitespace()
            .map(|t| t.parse().unwrap())
            .collect()
    };
    let ds = dir.join("Cylinder/cyl1.ds").to_string_lossy().into_owned();
    let cert = read(&dir.join("Cylinder/cyl1.fit"));
    let doc = json(&["fit", "cylinder", &ds, "--json"]);
    assert!((2.0 * doc["radius"].as_f64().unwrap() - cert[6]).abs() < 1e-6);
    let ds = dir.join("Cone/con1.ds").to_string_lossy().into_owned();
    let cert = read(&dir.join("Cone/con1.fit"));
    let doc = json(&["fit", "cone", &ds, "--json"]);
    assert!((doc["apex_angle_deg"].as_f64().unwrap() - cert[7]).abs() < 1e-6);
    let ds = dir.join("Plane/pla1.ds").to_string_lossy().into_owned();
    let cert = read(&dir.join("Plane/pla1.fit"));
    let doc = json(&["fit", "plane", &ds, "--json"]);
    let (n, p) = (vec_of(&doc["normal"]), vec_of(&doc["point"]));
    let dot: f64 = (0..3).map(|i| n[i] * cert[3 + i]).sum();
    assert!((dot.abs() - 1.0).abs() < 1e-12);
    let offset: f64 = (0..3).map(|i| n[i] * (cert[i] - p[i])).sum();
    assert!(offset.abs() < 1e-6);
}

fn write_points(dir: &Path, name: &str, points: &[[f64; 3]]) -> String {
    let path = dir.join(name);
    let text: String = points.iter().map(|p| format!("{} {} {}\n", p[0], p[1], p[2])).collect();
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

#[test]
fn degenerate_input_exits_1_with_the_reason() {
    // The same face twice.
    let p = ex("block.csv#primary");
    let e = fails(&block_args(&p, &p, &ex("block.csv#tertiary")), 1);
    assert!(
        e.contains("primary and secondary faces are the same or parallel"),
        "{e}"
    );
    // A flange whose cylinder points are all within a 20° arc, and an x-reference on the axis.
    let dir = tempfile::tempdir().unwrap();
    let face: Vec<[f64; 3]> = (0..12)
        .map(|i| {
            let t = i as f64 * 0.52;
            [20.0 * t.cos(), 20.0 * t.sin(), 0.001 * (i % 3) as f64]
        })
        .collect();
    let arc: Vec<[f64; 3]> = (0..10)
        .map(|i| {
            let t = (i as f64 * 2.0).to_radians();
            [40.0 * t.cos(), 40.0 * t.sin(), -5.0 - (i % 3) as f64]
        })
        .collect();
    let full: Vec<[f64; 3]> = (0..10)
        .map(|i| {
            let t = (i as f64 * 36.0).to_radians();
            [40.0 * t.cos(), 40.0 * t.sin(), -5.0 - (i % 3) as f64]
        })
        .collect();
    let f = write_points(dir.path(), "face.txt", &face);
    let a = write_points(dir.path(), "arc.txt", &arc);
    let c = write_points(dir.path(), "cyl.txt", &full);
    let x = write_points(dir.path(), "x.txt", &[[30.0, 0.0, 0.0]]);
    let on_axis = write_points(dir.path(), "axis.txt", &[[0.1, 0.2, 0.0]]);
    let e = fails(&["frame", "flange", "--face", &f, "--cylinder", &a, "--x-ref", &x], 1);
    assert!(e.contains("arc"), "{e}");
    let e = fails(
        &["frame", "flange", "--face", &f, "--cylinder", &c, "--x-ref", &on_axis],
        1,
    );
    assert!(e.contains("from the flange axis"), "{e}");
    // Collinear points for a plane.
    let line = write_points(
        dir.path(),
        "line.txt",
        &[[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]],
    );
    let e = fails(&["fit", "plane", &line], 1);
    assert!(e.contains("collinear"), "{e}");
    // A symmetric marker cluster without ids.
    let square = write_points(
        dir.path(),
        "square.txt",
        &[[0.0, 0.0, 0.0], [50.0, 0.0, 0.0], [50.0, 50.0, 0.0], [0.0, 50.0, 0.0]],
    );
    let e = fails(&["register", "--reference", &square, "--measured", &square], 1);
    assert!(e.contains("too symmetric"), "{e}");
}

#[test]
fn bad_input_exits_2_naming_the_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "x,y,z\n1,2,3\n4,five,6\n").unwrap();
    let b = bad.to_string_lossy().into_owned();
    let e = fails(&["fit", "plane", &b], 2);
    assert!(
        e.contains("bad.csv") && e.contains("line 3") && e.contains("y is not a number"),
        "{e}"
    );
    let e = fails(&["fit", "plane", &ex("block.csv#front")], 2);
    assert!(e.contains("no point has the label `front`"), "{e}");
    let e = fails(&["fit", "plane", "no/such/file.csv"], 2);
    assert!(e.contains("no/such/file.csv"), "{e}");
    let e = fails(&["fit", "sphere", &ex("ball.txt"), "--sigma=-1"], 2);
    assert!(e.contains("sigma"), "{e}");
    fails(&["fit", "torus", &ex("ball.txt")], 2);
    // --out is not written when the computation fails.
    let out = dir.path().join("never.json");
    let p = ex("block.csv#primary");
    let mut args = block_args(&p, &p, &p);
    let o = out.to_string_lossy().into_owned();
    args.extend(["--out", &o]);
    fails(&args, 1);
    assert!(!out.exists());
}

#[test]
fn hardening_degenerate_fits_exit_1_and_implausible_numbers_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    // Collinear in decimal, not in binary: refused for a plane and a cylinder.
    let line: Vec<[f64; 3]> = (0..20)
        .map(|i| [0.1 * i as f64 + 100.3, 0.7 * i as f64 - 20.1, 0.3 * i as f64 + 5.7])
        .collect();
    let l = write_points(dir.path(), "line.txt", &line);
    assert!(fails(&["fit", "plane", &l], 1).contains("collinear"));
    assert!(fails(&["fit", "cylinder", &l], 1).contains("collinear"));
    // 20 coplanar points are not a cylinder.
    let flat: Vec<[f64; 3]> = (0..20)
        .map(|i| [(i * 7 % 13) as f64 * 3.7, (i * 5 % 11) as f64 * 4.1, 5.0])
        .collect();
    let f = write_points(dir.path(), "flat.txt", &flat);
    let e = fails(&["fit", "cylinder", &f], 1);
    assert!(e.contains("lie on one plane"), "{e}");
    // Coordinates of 1e308: refused where read, naming the file and the line.
    let huge = write_points(
        dir.path(),
        "huge.txt",
        &[[0.0, 0.0, 0.0], [1e308, 0.0, 0.0], [0.0, 1.0, 0.0]],
    );
    let e = fails(&["fit", "plane", &huge], 2);
    assert!(
        e.contains("huge.txt") && e.contains("line 2") && e.contains("plausible"),
        "{e}"
    );
    // A rotation vector of 1e308 and a translation of 1.7e308.
    for (name, text) in [
        (
            "rotvec.json",
            r#"{"parent": "a", "child": "b", "translation": [0, 0, 0], "rotvec": [1e308, 0, 0]}"#,
        ),
        (
            "trans.json",
            r#"{"parent": "a", "child": "b", "translation": [1.7e308, 0, 0], "rotvec": [0, 0, 0]}"#,
        ),
    ] {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        let p = p.to_string_lossy().into_owned();
        for cmd in ["convert", "invert"] {
            let e = fails(&[cmd, &p], 2);
            assert!(e.contains(name) && e.contains("plausible"), "{cmd} {name}: {e}");
        }
    }
}

#[test]
fn tip_radius_compensates_ball_centres() {
    let dir = tempfile::tempdir().unwrap();
    // Plane z = 10, a 3 mm ball above it: centres at z = 13.
    let centres: Vec<[f64; 3]> = (0..12)
        .map(|i| [(i % 4) as f64 * 20.0, (i / 4) as f64 * 15.0, 13.0])
        .collect();
    let p = write_points(dir.path(), "face.txt", &centres);
    let v = json(&["fit", "plane", &p, "--tip-radius", "3", "--outward", "0,0,1", "--json"]);
    assert!((vec_of(&v["point"])[2] - 10.0).abs() < 1e-9, "{v}");
    assert!((vec_of(&v["normal"])[2] - 1.0).abs() < 1e-12, "{v}");
    // A plane needs its outward side; the error names the flag.
    let e = fails(&["fit", "plane", &p, "--tip-radius", "3"], 2);
    assert!(e.contains("--outward"), "{e}");
    // A cylinder of radius 25: centres on radius 28.
    let cyl: Vec<[f64; 3]> = (0..24)
        .map(|i| {
            let t = (i as f64 * 15.0).to_radians();
            [28.0 * t.cos(), 28.0 * t.sin(), (i % 5) as f64 * 8.0]
        })
        .collect();
    let c = write_points(dir.path(), "cyl.txt", &cyl);
    let v = json(&["fit", "cylinder", &c, "--tip-radius", "3", "--json"]);
    assert!((v["radius"].as_f64().unwrap() - 25.0).abs() < 1e-9, "{v}");
    let edge: Vec<[f64; 3]> = (0..6).map(|i| [i as f64 * 10.0, 0.01 * (i % 2) as f64, 0.0]).collect();
    let l = write_points(dir.path(), "edge.txt", &edge);
    let e = fails(&["fit", "line", &l, "--tip-radius", "3"], 2);
    assert!(e.contains("--tip-radius") && e.contains("not a surface"), "{e}");
}

#[test]
fn register_refuses_one_frame_twice_and_names_the_file_of_an_unknown_id() {
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("ref.csv");
    std::fs::write(&reference, "id,x,y,z\na,0,0,0\nb,50,0,0\nc,0,40,0\nd,10,10,30\n").unwrap();
    let measured = dir.path().join("meas.csv");
    std::fs::write(&measured, "id,x,y,z\na,0,0,0\nb,50,0,0\nzz,0,40,0\n").unwrap();
    let (r, m) = (
        reference.to_string_lossy().into_owned(),
        measured.to_string_lossy().into_owned(),
    );
    let e = fails(
        &[
            "register",
            "--reference",
            &r,
            "--measured",
            &r,
            "--parent",
            "tracker",
            "--child",
            "tracker",
        ],
        2,
    );
    assert!(e.contains("--child") && e.contains("both `tracker`"), "{e}");
    let e = fails(&["register", "--reference", &r, "--measured", &m], 2);
    assert!(
        e.contains("meas.csv") && e.contains("line 4") && e.contains("`zz`"),
        "{e}"
    );
    let plain = dir.path().join("plain.txt");
    std::fs::write(&plain, "0 0 0\n50 0 0\n0 40 0\n10 10 30\n").unwrap();
    let plain = plain.to_string_lossy().into_owned();
    let e = fails(
        &[
            "register",
            "--reference",
            &r,
            "--measured",
            &plain,
            "--match-tolerance",
            "1e9",
        ],
        2,
    );
    assert!(e.contains("--match-tolerance") && !e.contains("collinear"), "{e}");
}
