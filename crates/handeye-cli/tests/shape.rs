//! One transform shape and one covariance shape in every output: the demo's results.json and
//! the `--json` of the commands on the files in `examples/`. Every key named `*_from_*` holds the
//! transform object (exactly its keys) and every `covariance` is `null` or the covariance object
//! (exactly its keys).

mod common;

use serde_json::Value;

const TRANSFORM_KEYS: [&str; 8] = [
    "parent",
    "child",
    "units",
    "matrix",
    "rotvec",
    "translation",
    "quaternion_wxyz",
    "covariance",
];
const COVARIANCE_KEYS: [&str; 5] = [
    "convention",
    "values",
    "std_rotation_deg",
    "std_translation",
    "region_95",
];

fn ex(path: &str) -> String {
    common::example(path)
}

fn json(args: &[&str]) -> Value {
    common::json_stdout(args)
}

fn keys(v: &Value) -> Option<Vec<&str>> {
    let mut k: Vec<&str> = v.as_object()?.keys().map(String::as_str).collect();
    k.sort_unstable();
    Some(k)
}

fn sorted<const N: usize>(k: [&'static str; N]) -> Vec<&'static str> {
    let mut k = k.to_vec();
    k.sort_unstable();
    k
}

/// Whether `key` holds a transform: `a_from_b` (`a` one word) with an object value;
/// `translation_from_result` or `distance_from_axis` are numbers, not transforms.
fn names_a_transform(key: &str, value: &Value) -> bool {
    let word = |w: &str| !w.is_empty() && w.chars().all(|c| c.is_ascii_alphanumeric());
    key.split_once("_from_").is_some_and(|(a, _)| word(a)) && value.is_object()
}

/// Every place in `v` (at `path`) where the shape is wrong; counts the transforms seen.
fn walk(v: &Value, path: &str, seen: &mut usize, wrong: &mut Vec<String>) {
    match v {
        Value::Object(map) => {
            for (k, child) in map {
                let at = format!("{path}.{k}");
                if names_a_transform(k, child) {
                    *seen += 1;
                    if keys(child) != Some(sorted(TRANSFORM_KEYS)) {
                        wrong.push(format!("{at}: keys {:?}", keys(child)));
                    }
                }
                if k == "covariance" && !child.is_null() && keys(child) != Some(sorted(COVARIANCE_KEYS)) {
                    wrong.push(format!("{at}: keys {:?}", keys(child)));
                }
                walk(child, &at, seen, wrong);
            }
        }
        Value::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                walk(item, &format!("{path}[{i}]"), seen, wrong);
            }
        }
        _ => {}
    }
}

fn check(name: &str, doc: &Value, at_least: usize) {
    let (mut seen, mut wrong) = (0, Vec::new());
    walk(doc, "", &mut seen, &mut wrong);
    assert!(wrong.is_empty(), "{name}: {}", wrong.join("\n"));
    assert!(
        seen >= at_least,
        "{name}: only {seen} transforms found, expected {at_least}"
    );
}

#[test]
fn the_walk_finds_a_wrong_shape() {
    assert!(!names_a_transform("rotation_from_result_deg", &Value::from(1.0)));
    assert!(names_a_transform("flange_from_camera", &serde_json::json!({})));
    let bad = serde_json::json!({"a": {"flange_from_camera": {"transform": {}, "covariance": null}}});
    let (mut seen, mut wrong) = (0, Vec::new());
    walk(&bad, "", &mut seen, &mut wrong);
    assert_eq!(seen, 1);
    assert_eq!(wrong.len(), 1, "{wrong:?}");
    let cov = serde_json::json!({"x": [{"covariance": {"tangent": "", "matrix": []}}]});
    let mut wrong = Vec::new();
    walk(&cov, "", &mut seen, &mut wrong);
    assert_eq!(wrong, [".x[0].covariance: keys Some([\"matrix\", \"tangent\"])"]);
}

#[test]
fn the_demo_results_have_one_transform_and_one_covariance_shape() {
    let dir = tempfile::tempdir().expect("tmp");
    let cell = dir.path().join("cell");
    let doc = json(&["demo", "--json", "--out", &cell.to_string_lossy()]);
    // The demo's world, board, flange, static and AX=XB results, three configurations' four each.
    check("demo --json", &doc, 20);
    let text = std::fs::read_to_string(cell.join("results/results.json")).expect("results.json");
    let results: Value = serde_json::from_str(&text).expect("JSON");
    check("results.json", &results, 20);
    assert_eq!(doc["results"], results);
    let file: Value = serde_json::from_str(
        &std::fs::read_to_string(cell.join("results/flange_from_camera.json")).expect("flange_from_camera.json"),
    )
    .expect("JSON");
    check(
        "flange_from_camera.json",
        &serde_json::json!({"flange_from_camera": file}),
        1,
    );
}

#[test]
fn every_command_writes_one_transform_shape() {
    let paper = |f: &str| ex(&format!("paper/{f}"));
    let measure = |f: &str| ex(&format!("measure/{f}"));
    let joints = ex("axxb/ur5e_joints.csv");
    let ball = measure("ball.txt");
    let primary = measure("block.csv#primary");
    let secondary = measure("block.csv#secondary");
    let tertiary = measure("block.csv#tertiary");
    let board = measure("board.yaml");
    let board_points = measure("board_probed.csv");
    let cylinder = measure("flange.csv#cylinder");
    let face = measure("flange.csv#face");
    let pin = measure("flange.csv#pin");
    let markers_ref = measure("markers_flange.csv");
    let markers_seen = measure("markers_measured.txt");
    let camera_from_board = paper("camera_from_board.json");
    let estimates = paper("estimates.json");
    let tracker_from_flange = paper("tracker_from_flange.json");
    let tracker_from_world = paper("tracker_from_world.json");
    let world_from_board = paper("world_from_board.yaml");
    let statics = [
        "static",
        "--tracker-from-flange",
        &tracker_from_flange,
        "--tracker-from-world",
        &tracker_from_world,
        "--world-from-board",
        &world_from_board,
        "--camera-from-board",
        &camera_from_board,
        "--json",
    ];
    let cases: Vec<(Vec<&str>, usize)> = vec![
        (statics.to_vec(), 2),
        (vec!["paper", "--json"], 1),
        (vec!["average", &estimates, "--json"], 0),
        (vec!["compare", &tracker_from_flange, &tracker_from_flange, "--json"], 0),
        (vec!["invert", &tracker_from_flange, "--json"], 0),
        (vec!["convert", &tracker_from_flange, "--to", "matrix", "--json"], 0),
        (vec!["fit", "sphere", &ball, "--json"], 0),
        (vec!["fit", "plane", &primary, "--json"], 0),
        (
            vec![
                "frame",
                "block",
                "--primary",
                &primary,
                "--secondary",
                &secondary,
                "--tertiary",
                &tertiary,
                "--sigma",
                "0.05",
                "--json",
            ],
            1,
        ),
        (
            vec![
                "frame",
                "flange",
                "--face",
                &face,
                "--cylinder",
                &cylinder,
                "--x-ref",
                &pin,
                "--sigma",
                "0.05",
                "--json",
            ],
            1,
        ),
        (
            vec!["frame", "board", "--board", &board, "--points", &board_points, "--json"],
            1,
        ),
        (
            vec![
                "register",
                "--reference",
                &markers_ref,
                "--measured",
                &markers_seen,
                "--child",
                "flange",
                "--json",
            ],
            1,
        ),
        (
            vec!["fk", "--robot", "ur5e", "--joints", &joints, "--degrees", "--json"],
            0,
        ),
    ];
    for (args, at_least) in &cases {
        check(&format!("handeye {}", args.join(" ")), &json(args), *at_least);
    }
}

#[test]
fn the_motion_and_simulation_commands_write_one_transform_shape() {
    let pairs = ex("axxb/pairs.json");
    let csv = ex("axxb/pairs.csv");
    let dir = tempfile::tempdir().expect("tmp");
    let cell = dir.path().join("cell");
    let cell = cell.to_string_lossy();
    let cases: Vec<(Vec<&str>, usize)> = vec![
        // X (with its covariance) and Y.
        (vec!["axxb", "--pairs", &pairs, "--json"], 2),
        (
            vec!["axxb", "--pairs", &csv, "--method", "park", "--units", "m", "--json"],
            2,
        ),
        // X and Y of the result and of each of six methods.
        (vec!["axxb", "--pairs", &pairs, "--method", "all", "--json"], 14),
        (vec!["axyb", "--pairs", &pairs, "--method", "all", "--json"], 8),
        (vec!["simulate", "--trials", "1", "--stations", "3", "--json"], 0),
        (vec!["simulate", "--out", &cell, "--corners", "0.1", "--json"], 0),
    ];
    for (args, at_least) in &cases {
        check(&format!("handeye {}", args.join(" ")), &json(args), *at_least);
    }
}

#[test]
fn the_image_commands_write_one_transform_shape() {
    let Some(data) = common::shared_data("opencv-left") else {
        return;
    };
    let images: Vec<String> = [1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14]
        .iter()
        .map(|i| data.join(format!("left{i:02}.jpg")).to_string_lossy().into_owned())
        .collect();
    let dir = tempfile::tempdir().expect("tmp");
    let camera = dir.path().join("camera.json").to_string_lossy().into_owned();
    let board = ["--board", "chessboard:9x6:30mm"];
    let with = |head: &[&'static str], n: usize| -> Vec<String> {
        let mut v: Vec<String> = head.iter().chain(&board).map(|s| s.to_string()).collect();
        v.extend(images[..n].iter().cloned());
        v
    };
    let mut intrinsics = with(&["intrinsics", "--json"], images.len());
    intrinsics.extend(["--out".to_string(), camera.clone()]);
    let mut poses = with(&["board-pose", "--json"], 2);
    poses.extend(["--camera".to_string(), camera.clone()]);
    // A pose per view, and a pose per image with its covariance.
    for (args, at_least) in [(with(&["detect", "--json"], 2), 0), (intrinsics, 13), (poses, 2)] {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        check(&format!("handeye {}", args.join(" ")), &json(&args), at_least);
    }
}

#[test]
fn the_measure_and_transform_commands_write_one_transform_shape() {
    let paper = |f: &str| ex(&format!("paper/{f}"));
    let ring = ex("measure/flange.csv#cylinder");
    let flange = paper("tracker_from_flange.json");
    let camera_from_board = paper("camera_from_board.json");
    let estimates = paper("estimates.json");
    let (board_spec, board_points) = (ex("measure/board.yaml"), ex("measure/board_probed.csv"));
    let static_result = ex("axxb/static_flange_from_camera.json");
    let pairs = ex("axxb/pairs.json");
    let dir = tempfile::tempdir().expect("tmp");
    let tracker_from_board = dir.path().join("tracker_from_board.json");
    let tracker_from_board = tracker_from_board.to_string_lossy();
    let board = [
        "frame",
        "board",
        "--board",
        &board_spec,
        "--points",
        &board_points,
        "--out",
        &tracker_from_board,
        "--json",
    ];
    check("frame board --out", &json(&board), 1);
    let cases: Vec<(Vec<&str>, usize)> = vec![
        (vec!["fit", "cylinder", &ring, "--json"], 0),
        (vec!["fit", "circle", &ring, "--json"], 0),
        (vec!["fit", "cone", &ring, "--units", "m", "--json"], 0),
        (
            vec![
                "static",
                "--tracker-from-flange",
                &flange,
                "--tracker-from-board",
                &tracker_from_board,
                "--camera-from-board",
                &camera_from_board,
                "--json",
            ],
            2,
        ),
        (vec!["average", &estimates, "--method", "geodesic", "--json"], 0),
        (
            vec!["verify", "--static", &static_result, "--pairs", &pairs, "--json"],
            0,
        ),
    ];
    for (args, at_least) in &cases {
        check(&format!("handeye {}", args.join(" ")), &json(args), *at_least);
    }
    // Documents that are themselves one transform: checked under their name.
    let inverse = json(&["invert", &flange, "--units", "m", "--json"]);
    check("invert", &serde_json::json!({"flange_from_tracker": inverse}), 1);
    let mean = json(&["average", &estimates, "--json"]);
    check("average", &serde_json::json!({"flange_from_camera": mean["mean"]}), 1);
    let file = std::fs::read_to_string(&*tracker_from_board).expect("--out file");
    let file: Value = serde_json::from_str(&file).expect("JSON");
    check("frame board --out", &serde_json::json!({"tracker_from_board": file}), 1);
}
