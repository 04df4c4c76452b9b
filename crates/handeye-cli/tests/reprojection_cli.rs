//! `handeye axxb|axyb --method reprojection`: X refined over the corners of the pairs' images.
//! A simulated cell (exact truth) written into a temp dir as a pose-pairs file with image paths,
//! a corner file and rendered images; the errors without the needed inputs; and ViSP's Franka
//! eye-in-hand data (`../shared/data`) against its published flange_from_camera.

mod common;
use common::{handeye, shared_data};

use std::path::{Path, PathBuf};

use handeye::camera::camera_json;
use handeye::geometry::{Se3, so3};
use handeye::io::{LengthUnit, transform_to_json};
use handeye::sim::render::RayMap;
use handeye::sim::write::{corner_file, render_png};
use handeye::sim::{Cell, CellSpec, Preset, build};
use nalgebra::Vector3;
use serde_json::{Value, json};

fn run_json(args: &[&str]) -> Value {
    let out = handeye().args(args).output().expect("run");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{args:?}: not JSON ({e})"))
}

fn fails(args: &[&str]) -> (i32, String, String) {
    let out = handeye().args(args).output().expect("run");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn se3_of(v: &Value) -> Se3 {
    let a = |k: &str| Vector3::from_iterator((0..3).map(|i| v[k][i].as_f64().expect("number")));
    let scale = if v["units"] == "m" { 1000.0 } else { 1.0 };
    Se3::from_rotvec_translation(&a("rotvec"), &(a("translation") * scale))
}

/// (degrees, mm) between two transforms.
fn deviation(a: &Se3, b: &Se3) -> (f64, f64) {
    (
        so3::angle_between(&a.rotation, &b.rotation).to_degrees(),
        (a.translation - b.translation).norm(),
    )
}

/// The simulated paper cell with `n` configurations.
fn cell(n: usize) -> Cell {
    let mut spec = CellSpec::preset(Preset::Paper).expect("preset");
    spec.configurations = n;
    // Wider tilts than the static method needs: AX=XB needs rotations about spread axes.
    spec.configuration_tilt_deg = (15.0, 35.0);
    build(&spec, 11).expect("cell")
}

/// Write the cell's stations as `pairs.json` with `image` per pair and a top-level `corners`
/// (corners with 0.05 px noise for every image but `rendered`, which are rendered and detected),
/// `camera.json`, and return the folder's paths. The robot poses are exact; the board poses are
/// the truth disturbed by 0.3° / 2 mm, so the closed forms do not start at the answer.
fn write_cell(cell: &Cell, dir: &Path, rendered: &[usize]) -> (PathBuf, PathBuf) {
    std::fs::create_dir_all(dir.join("images")).expect("mkdir");
    let camera = dir.join("camera.json");
    std::fs::write(
        &camera,
        camera_json(&cell.spec.camera, None).expect("camera").to_string(),
    )
    .expect("write camera");
    let mut corners = corner_file(cell, 0.05).expect("corners");
    let names: Vec<String> = rendered
        .iter()
        .map(|k| format!("images/{}.png", cell.configurations[*k].name))
        .collect();
    corners["images"]
        .as_array_mut()
        .expect("images")
        .retain(|v| !names.iter().any(|n| v["path"] == n.as_str()));
    std::fs::write(dir.join("corners.json"), corners.to_string()).expect("write corners");
    if !rendered.is_empty() {
        let map = RayMap::new(&cell.spec.camera).expect("ray map");
        for k in rendered {
            let c = &cell.configurations[*k];
            let png = render_png(cell, &map, &c.view, 1000 + *k as u64).expect("render");
            std::fs::write(dir.join(format!("images/{}.png", c.name)), png).expect("write png");
        }
    }
    let mut g = handeye::sim::Gaussian::new(5);
    let pairs: Vec<Value> = cell
        .configurations
        .iter()
        .map(|c| {
            let noisy = Se3::exp(&nalgebra::Vector6::new(
                0.003 * g.normal(),
                0.003 * g.normal(),
                0.003 * g.normal(),
                1.2 * g.normal(),
                1.2 * g.normal(),
                1.2 * g.normal(),
            )) * c.view.camera_from_board;
            json!({
                "id": c.name,
                "image": format!("images/{}.png", c.name),
                "base_from_flange": transform_to_json(None, None, &c.base_from_flange, LengthUnit::Millimetre).expect("json"),
                "camera_from_target": transform_to_json(None, None, &noisy, LengthUnit::Millimetre).expect("json"),
            })
        })
        .collect();
    let pairs_path = dir.join("pairs.json");
    std::fs::write(
        &pairs_path,
        json!({"setup": "eye_in_hand", "units": "mm", "corners": "corners.json", "pairs": pairs}).to_string(),
    )
    .expect("write pairs");
    (pairs_path, camera)
}

fn s(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

#[test]
fn reprojection_recovers_the_simulated_flange_from_camera_from_corners_and_images() {
    let cell = cell(8);
    let tmp = tempfile::tempdir().expect("tmp");
    // Two stations rendered and detected, the other six from the corner file.
    let (pairs, camera) = write_cell(&cell, tmp.path(), &[0, 4]);
    let board = cell.spec.board.to_string();
    let args = [
        "axxb",
        "--pairs",
        &s(&pairs),
        "--method",
        "reprojection",
        "--board",
        &board,
        "--camera",
        &s(&camera),
        "--json",
    ];
    let doc = run_json(&args);
    assert_eq!(doc["result_method"], "reprojection");
    let x = se3_of(&doc["flange_from_camera"]);
    let (r, t) = deviation(&x, &cell.flange_from_camera);
    let rp = &doc["reprojection"];
    let std_r: Vec<f64> = (0..3)
        .map(|i| {
            doc["flange_from_camera"]["covariance"]["std_rotation_deg"][i]
                .as_f64()
                .expect("σ")
        })
        .collect();
    let std_t: Vec<f64> = (0..3)
        .map(|i| {
            doc["flange_from_camera"]["covariance"]["std_translation"][i]
                .as_f64()
                .expect("σ")
        })
        .collect();
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    eprintln!(
        "sim reprojection: {r:.5}° {t:.4} mm from the truth; σ {:.5}° {:.4} mm; corner RMS {} px; corrected {}",
        norm(&std_r),
        norm(&std_t),
        rp["rms_px"],
        rp["robot_poses_corrected"]
    );
    // The robot poses are exact and the corners carry 0.05 px of noise: the images allow exact
    // robot poses, and X is within 4σ (norm of the per-axis σ) of the truth.
    assert_eq!(rp["robot_poses_corrected"], false, "{rp}");
    assert!(r < 4.0 * norm(&std_r) && t < 4.0 * norm(&std_t), "{r}° {t} mm");
    let per_pair = rp["pairs"].as_array().expect("pairs");
    assert_eq!(per_pair.len(), 8);
    assert_eq!(per_pair[0]["id"], "c1");
    assert_eq!(per_pair[0]["corners_from"], "image");
    assert_eq!(per_pair[1]["corners_from"], "corner_file");
    assert_eq!(doc["residuals"]["pairs"].as_array().expect("residuals").len(), 8);

    // `all` includes reprojection (the result) when images, --board and --camera are given.
    let mut all_args = args;
    all_args[4] = "all";
    let all = run_json(&all_args);
    assert_eq!(all["result_method"], "reprojection");
    assert!(all["methods"]["reprojection"]["flange_from_camera"]["matrix"].is_array());
    assert!(all["methods"]["nonlinear"]["flange_from_camera"]["covariance"]["values"].is_array());
    let (r2, t2) = deviation(&se3_of(&all["flange_from_camera"]), &x);
    assert!(r2 < 1e-6 && t2 < 1e-5, "{r2}° {t2} mm");
    // Without --board and --camera, `all` is as before.
    let plain = run_json(&["axxb", "--pairs", &s(&pairs), "--method", "all", "--json"]);
    assert_eq!(plain["result_method"], "nonlinear");
    assert!(plain["methods"].get("reprojection").is_none());

    // AX=YB: the same refinement from AX=YB's nonlinear result, also giving base_from_target.
    let mut yb = args;
    yb[0] = "axyb";
    let doc = run_json(&yb);
    let (r3, t3) = deviation(&se3_of(&doc["flange_from_camera"]), &x);
    assert!(r3 < 1e-6 && t3 < 1e-4, "{r3}° {t3} mm");
    let y_true = cell.world_from_base.inverse() * cell.world_from_board;
    let (ry, ty) = deviation(&se3_of(&doc["base_from_target"]), &y_true);
    assert!(ry < 0.02 && ty < 0.5, "base_from_target {ry}° {ty} mm");

    // --robot-poses: `exact` gives the answer the (passed) test gave; a stated prior corrects
    // every flange pose and keeps X within 4σ; anything else is exit 2 naming the option.
    let with = |value: &str| {
        let mut a: Vec<&str> = args.to_vec();
        a.extend(["--robot-poses", value]);
        run_json(&a)
    };
    let exact = with("exact");
    assert_eq!(exact["reprojection"]["robot_poses_corrected"], false);
    let (r4, t4) = deviation(&se3_of(&exact["flange_from_camera"]), &x);
    assert!(r4 < 1e-6 && t4 < 1e-5, "{r4}° {t4} mm");
    let noisy = with("0.05,0.5");
    assert_eq!(noisy["reprojection"]["robot_poses_corrected"], true);
    let (r5, t5) = deviation(&se3_of(&noisy["flange_from_camera"]), &cell.flange_from_camera);
    let sn = |k: &str| {
        norm(
            &(0..3)
                .map(|i| noisy["flange_from_camera"]["covariance"][k][i].as_f64().expect("σ"))
                .collect::<Vec<_>>(),
        )
    };
    assert!(
        r5 < 4.0 * sn("std_rotation_deg") && t5 < 4.0 * sn("std_translation"),
        "{r5}° {t5} mm"
    );
    for bad in ["maybe", "0.05", "0,0.5", "0.05,nan"] {
        let mut a: Vec<&str> = args.to_vec();
        a.extend(["--robot-poses", bad]);
        let (code, _, err) = fails(&a);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(err.contains("--robot-poses"), "{bad}: {err}");
    }
}

#[test]
fn reprojection_reads_the_csv_image_column() {
    let cell = cell(6);
    let tmp = tempfile::tempdir().expect("tmp");
    let (pairs, camera) = write_cell(&cell, tmp.path(), &[]);
    let board = cell.spec.board.to_string();
    let json_doc = run_json(&[
        "axxb",
        "--pairs",
        &s(&pairs),
        "--method",
        "reprojection",
        "--board",
        &board,
        "--camera",
        &s(&camera),
        "--json",
    ]);
    // The same pairs as CSV: rotvec columns and a last column `image`.
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&pairs).expect("read")).expect("json");
    let mut csv = String::from(
        "# setup: eye_in_hand\n# units: mm\n# base_from_flange: rotvec\n# camera_from_target: rotvec\n# corners: corners.json\nid,x,y,z,rx,ry,rz,tx,ty,tz,cx,cy,cz,image\n",
    );
    for p in doc["pairs"].as_array().expect("pairs") {
        let v = |t: &Value, k: &str| {
            (0..3)
                .map(|i| format!("{:.17e}", t[k][i].as_f64().expect("n")))
                .collect::<Vec<_>>()
        };
        let (b, c) = (&p["base_from_flange"], &p["camera_from_target"]);
        let fields = [
            vec![p["id"].as_str().expect("id").to_string()],
            v(b, "translation"),
            v(b, "rotvec"),
            v(c, "translation"),
            v(c, "rotvec"),
            vec![p["image"].as_str().expect("image").to_string()],
        ]
        .concat();
        csv += &(fields.join(",") + "\n");
    }
    let csv_path = tmp.path().join("pairs.csv");
    std::fs::write(&csv_path, csv).expect("write csv");
    let csv_doc = run_json(&[
        "axxb",
        "--pairs",
        &s(&csv_path),
        "--method",
        "reprojection",
        "--board",
        &board,
        "--camera",
        &s(&camera),
        "--json",
    ]);
    let (r, t) = deviation(
        &se3_of(&csv_doc["flange_from_camera"]),
        &se3_of(&json_doc["flange_from_camera"]),
    );
    assert!(r < 1e-8 && t < 1e-6, "{r}° {t} mm");
}

#[test]
fn reprojection_without_its_inputs_or_with_a_bad_image_exits_2_naming_what_is_missing() {
    let cell = cell(6);
    let tmp = tempfile::tempdir().expect("tmp");
    let (pairs, camera) = write_cell(&cell, tmp.path(), &[]);
    let board = cell.spec.board.to_string();
    let out = tmp.path().join("x.json");
    // No --board, no --camera.
    let (code, stdout, err) = fails(&["axxb", "--pairs", &s(&pairs), "--method", "reprojection"]);
    assert_eq!(code, 2, "{err}");
    assert!(stdout.is_empty());
    assert!(
        err.contains("pairs.json") && err.contains("--board") && err.contains("--camera"),
        "{err}"
    );
    assert!(!err.contains("images of the pairs"), "{err}");
    // A pairs file without images.
    let mut doc: Value = serde_json::from_str(&std::fs::read_to_string(&pairs).expect("read")).expect("json");
    let plain = tmp.path().join("plain.json");
    let mut stripped = doc.clone();
    stripped.as_object_mut().expect("object").remove("corners");
    for p in stripped["pairs"].as_array_mut().expect("pairs") {
        p.as_object_mut().expect("pair").remove("image");
    }
    std::fs::write(&plain, stripped.to_string()).expect("write");
    let (code, _, err) = fails(&[
        "axxb",
        "--pairs",
        &s(&plain),
        "--method",
        "reprojection",
        "--board",
        &board,
        "--camera",
        &s(&camera),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("plain.json") && err.contains("images of the pairs"),
        "{err}"
    );
    // One pair's image is missing and not in the corner file: the error names that pair and
    // image, nothing is written.
    doc["pairs"][2]["image"] = json!("images/missing.png");
    let bad = tmp.path().join("bad.json");
    std::fs::write(&bad, doc.to_string()).expect("write");
    let (code, stdout, err) = fails(&[
        "axxb",
        "--pairs",
        &s(&bad),
        "--method",
        "reprojection",
        "--board",
        &board,
        "--camera",
        &s(&camera),
        "--out",
        &s(&out),
        "--json",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(stdout.is_empty());
    let id = cell.configurations[2].name.as_str();
    assert!(
        err.contains(&format!("pair {id}")) && err.contains("missing.png"),
        "{err}"
    );
    assert!(!out.exists());
    // A corner-file entry without a board, and two pairs naming one image.
    let mut corners: Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("corners.json")).expect("read")).expect("json");
    let name = format!("images/{}.png", cell.configurations[1].name);
    for v in corners["images"].as_array_mut().expect("images") {
        if v["path"] == name.as_str() {
            v["found"] = json!(false);
            v["reason"] = json!("too dark");
        }
    }
    std::fs::write(tmp.path().join("corners.json"), corners.to_string()).expect("write");
    let (code, _, err) = fails(&[
        "axxb",
        "--pairs",
        &s(&pairs),
        "--method",
        "reprojection",
        "--board",
        &board,
        "--camera",
        &s(&camera),
    ]);
    assert_eq!(code, 2, "{err}");
    let id = cell.configurations[1].name.as_str();
    assert!(err.contains(&format!("pair {id}")) && err.contains("too dark"), "{err}");
    doc["pairs"][2]["image"] = doc["pairs"][3]["image"].clone();
    std::fs::write(&bad, doc.to_string()).expect("write");
    let (code, _, err) = fails(&["axxb", "--pairs", &s(&bad), "--method", "park"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("pairs[3]") && err.contains("also pair c3"), "{err}");
}

#[test]
fn visp_franka_reprojection_against_the_published_flange_from_camera() {
    let Some(dir) = shared_data("visp-franka-eye-in-hand") else {
        return;
    };
    use handeye::board::{BoardSpec, CalibTargetsDetector, DetectOptions, detect_file};
    use handeye::camera::board_pose;
    use handeye::motion::pairs_file::read_visp_pose_vector;
    let camera_file = dir.join("franka_camera.xml");
    let camera = handeye::camera::read_camera_file(&camera_file).expect("camera").camera;
    let spec: BoardSpec = "chessboard:9x6:23.6mm".parse().expect("board");
    let object = spec.object_points().expect("points");
    // The pairs file a user writes: robot poses from ViSP's pose vectors, board poses from our
    // own detection and fit, and each pair's image (absolute paths: the data is not copied).
    let pairs: Vec<Value> = (1..=8)
        .map(|n| {
            let image = dir.join(format!("franka_image-{n}.png"));
            let d = detect_file(&image, &spec, &CalibTargetsDetector::default(), &DetectOptions::default());
            let pose = board_pose(&camera, &object, &d.points()).expect("board pose");
            let flange = read_visp_pose_vector(&dir.join(format!("franka_pose_rPe_{n}.yaml"))).expect("pose");
            json!({
                "id": n.to_string(),
                "image": s(&image),
                "base_from_flange": transform_to_json(None, None, &flange, LengthUnit::Metre).expect("json"),
                "camera_from_target": transform_to_json(None, None, &pose.camera_from_board, LengthUnit::Metre).expect("json"),
            })
        })
        .collect();
    let tmp = tempfile::tempdir().expect("tmp");
    let pairs_path = tmp.path().join("pairs.json");
    std::fs::write(
        &pairs_path,
        json!({"setup": "eye_in_hand", "units": "m", "pairs": pairs}).to_string(),
    )
    .expect("write");
    let doc = run_json(&[
        "axxb",
        "--pairs",
        &s(&pairs_path),
        "--method",
        "reprojection",
        "--board",
        "chessboard:9x6:23.6mm",
        "--camera",
        &s(&camera_file),
        "--json",
    ]);
    // ViSP tutorial: eMc t = (0.05771519632, −0.03392488515, −0.04227690244) m, θu in rad.
    let published = Se3::from_rotvec_translation(
        &Vector3::new(0.001783530191, 0.009173747947, 1.581782359),
        &Vector3::new(57.71519632, -33.92488515, -42.27690244),
    );
    let x = se3_of(&doc["flange_from_camera"]);
    let (r, t) = deviation(&x, &published);
    let cov = &doc["flange_from_camera"]["covariance"];
    let sr: Vec<f64> = (0..3)
        .map(|i| cov["std_rotation_deg"][i].as_f64().expect("σ"))
        .collect();
    let st: Vec<f64> = (0..3)
        .map(|i| cov["std_translation"][i].as_f64().expect("σ") * 1000.0)
        .collect();
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let rp = &doc["reprojection"];
    eprintln!(
        "visp reprojection: {r:.4}° {t:.3} mm from ViSP's published eMc; σ {:.4}° {:.3} mm (per axis {sr:?}°, {st:?} mm); \
         corner RMS {} px, corner σ {} px, robot corrected {}, test {}, robot noise {}",
        norm(&sr),
        norm(&st),
        rp["rms_px"],
        rp["corner_sigma_px"],
        rp["robot_poses_corrected"],
        rp["robot_test"],
        rp["robot_noise"]
    );
    // The stations disagree by more than the corners allow (the module documentation of
    // `reprojection`): the test must find that and correct the robot poses.
    assert_eq!(rp["robot_poses_corrected"], true, "{rp}");
    // The published value within the method's own uncertainty: Mahalanobis² under χ²₆'s 99.9 %.
    // The covariance is in the file's unit (m): back to mm.
    let mm = |i: usize| if i < 3 { 1.0 } else { 1000.0 };
    let c = nalgebra::Matrix6::from_fn(|i, j| cov["values"][i][j].as_f64().expect("c") * mm(i) * mm(j));
    let e = (published * x.inverse()).log();
    let m2 = (e.transpose() * c.try_inverse().expect("invertible") * e)[(0, 0)];
    eprintln!("visp reprojection: Mahalanobis² of the published value {m2:.2}");
    assert!(m2 < 22.46, "Mahalanobis² {m2}");
    // Seen: 0.068° / 0.39 mm, with σ ≈ 0.28° / 3.2 mm (norms of the per-axis σ; robot poses
    // corrected with an estimated 0.29° / 3.1 mm flange error). The statistical claim is the
    // Mahalanobis bound above: the published value is well inside the method's uncertainty, and a
    // distance bound tighter than σ is no property of the estimator. The data and the method are
    // deterministic, so the distance is held to nonlinear's bound on the same data
    // (`axxb_real.rs`: 0.1° / 0.5 mm, the translation acceptance) as a regression guard.
    assert!(r < 0.1 && t < 0.5, "{r:.4}° {t:.3} mm");
}
