//! The whole static calibration on simulated cells: rendered images, probe files and tracker
//! measurements written by `handeye::sim`, run by `handeye::project` from those files alone,
//! against the exact ground truth.
#![cfg(feature = "images")]

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use handeye::board::{CalibTargetsDetector, DetectOptions, detect_file};
use handeye::geometry::so3;
use handeye::project::{RunOptions, read_project, results_json, run};
use handeye::sim::{GROUND_TRUTH_FILE, PROJECT_FILE, Preset, compare_with_truth, simulate};
use serde_json::Value;

/// The seed-1 cell, simulated once for the tests of this file that only read it.
fn seed1() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("pipeline-seed1");
        if dir.exists() {
            std::fs::remove_dir_all(&dir).expect("clean");
        }
        simulate(Preset::Paper, 1, &dir).expect("simulate");
        dir
    })
}

fn simulated(seed: u64) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().expect("temporary folder");
    let w = simulate(Preset::Paper, seed, dir.path()).expect("simulate");
    assert!(w.ground_truth.is_file());
    (dir, w.project)
}

fn truth(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join(GROUND_TRUTH_FILE)).expect("truth")).expect("json")
}

/// Copy a simulated folder (to edit its files for the error cases).
fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("mkdir");
    for e in std::fs::read_dir(from).expect("read_dir") {
        let e = e.expect("entry");
        let target = to.join(e.file_name());
        if e.path().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), &target).expect("copy");
        }
    }
}

#[test]
fn rendered_corners_are_detected_within_five_hundredths_of_a_pixel() {
    let dir = seed1();
    let t = truth(dir);
    let board = "chessboard:8x6:30mm".parse().expect("board");
    let mut images: Vec<(String, &Value)> = Vec::new();
    for (name, v) in t["configurations"].as_object().expect("configurations") {
        images.push((format!("images/{name}.png"), &v["corners"]));
    }
    for (name, v) in t["intrinsics"].as_object().expect("intrinsics") {
        images.push((name.clone(), &v["corners"]));
    }
    let (mut ssq, mut n, mut worst) = (0.0, 0usize, 0.0_f64);
    for (image, corners) in &images {
        let d = detect_file(
            &dir.join(image),
            &board,
            &CalibTargetsDetector::default(),
            &DetectOptions::default(),
        );
        assert!(d.found() && d.complete, "{image}: {:?}", d.status);
        let exact: Vec<[f64; 2]> = serde_json::from_value((*corners).clone()).expect("corners");
        assert_eq!(exact.len(), d.corners.len());
        for (c, e) in d.corners.iter().zip(&exact) {
            let err = ((c.position.x - e[0]).powi(2) + (c.position.y - e[1]).powi(2)).sqrt();
            ssq += err * err;
            n += 1;
            worst = worst.max(err);
        }
    }
    let rms = (ssq / n as f64).sqrt();
    println!(
        "{} corners in {} rendered images: RMS error {rms:.4} px, worst {worst:.4} px",
        n,
        images.len()
    );
    assert!(rms <= 0.05, "corner RMS {rms} px");
    assert!(worst < 0.25, "worst corner {worst} px");
}

#[test]
fn the_paper_cell_is_calibrated_within_a_tenth_of_a_degree_and_half_a_millimetre() {
    for seed in [1, 2, 3] {
        let own = (seed != 1).then(|| simulated(seed));
        let dir = own
            .as_ref()
            .map_or_else(|| seed1().to_path_buf(), |(d, _)| d.path().to_path_buf());
        let p = read_project(&dir.join(PROJECT_FILE)).expect("project");
        let r = run(&p, &RunOptions::default()).expect("run");
        let report = compare_with_truth(&r, &dir.join(GROUND_TRUTH_FILE)).expect("truth");
        let e = &report.static_result;
        println!("seed {seed}: static {:.4}° {:.4} mm", e.rotation_deg, e.translation_mm);
        for x in report.hand_eye.iter().chain(&report.intermediate) {
            println!("  {:<40} {:.4}° {:.4} mm", x.what, x.rotation_deg, x.translation_mm);
        }
        println!("  intrinsics {:?}", report.intrinsics);
        assert!(e.rotation_deg < 0.1 && e.translation_mm < 0.5, "seed {seed}: {e:?}");
        // The configurations agree within their predicted errors.
        let c = &r.consistency;
        println!("  consistency χ² {:?} for {} dof (limit {:?})", c.chi2, c.dof, c.limit);
        assert!(
            c.consistent && c.chi2.is_some_and(|x| x < c.limit.unwrap_or(0.0)),
            "seed {seed}: {c:?}"
        );
        assert_eq!(c.dof, 12);
        assert_eq!(r.configurations.len(), 3);
        assert!(r.skipped.is_empty());
        assert!(matches!(r.labelling, handeye::project::Labelling::Consistent { .. }));
        // The paper verifies with its three configurations; the simulated ones rotate about
        // well-spread axes, so AX=XB must solve, and agree with the static result within the
        // robot's kinematic error (σ 0.2 mm, 0.02° per DH parameter: a few mm, a fraction of a degree).
        let handeye::project::Verification::Solved { comparison, .. } = &r.verification else {
            panic!("seed {seed}: AX=XB not solved: {:?}", r.verification)
        };
        assert!(
            comparison.rotation_deg < 0.5 && comparison.translation_norm < 5.0,
            "{comparison:?}"
        );
    }
}

#[test]
fn runs_are_bit_for_bit_reproducible_and_simulations_deterministic() {
    let a = seed1();
    // The simulator renders the same bytes again.
    let cell = handeye::sim::build(&handeye::sim::CellSpec::preset(Preset::Paper).expect("spec"), 1).expect("cell");
    let map = handeye::sim::render::RayMap::new(&cell.spec.camera).expect("map");
    let c2 = &cell.configurations[1];
    // Streams: the intrinsics views take 1..=16, the configurations 17, 18, 19.
    let png = handeye::sim::write::render_png(&cell, &map, &c2.view, cell.intrinsics.len() as u64 + 2).expect("png");
    assert_eq!(
        png,
        std::fs::read(a.join("images/c2.png")).expect("c2"),
        "c2.png differs when rendered again"
    );
    assert_eq!(
        handeye::sim::project_toml(&cell, handeye::sim::Views::Rendered),
        std::fs::read_to_string(a.join(PROJECT_FILE)).expect("project")
    );
    // The same folder run twice, once moved elsewhere: paths in the results are relative to
    // the project, so the documents are identical.
    let p = read_project(&a.join(PROJECT_FILE)).expect("project");
    let once = serde_json::to_string(&results_json(&run(&p, &RunOptions::default()).expect("run")).expect("json"))
        .expect("text");
    let moved = tempfile::tempdir().expect("tmp");
    copy_dir(a, moved.path());
    let q = read_project(&moved.path().join(PROJECT_FILE)).expect("project");
    let twice = serde_json::to_string(&results_json(&run(&q, &RunOptions::default()).expect("run")).expect("json"))
        .expect("text");
    assert_eq!(once, twice);
    let v: Value = serde_json::from_str(&once).expect("json");
    let m = &v["static"]["flange_from_camera"]["matrix"];
    assert!(m[0][0].as_f64().is_some_and(f64::is_finite));
    assert_eq!(v["configurations"].as_array().map(Vec::len), Some(3));
}

/// A folder whose project takes the true camera from a file (no calibration: fast), for the
/// error cases.
fn fast_copy(src: &Path, to: &Path) -> PathBuf {
    copy_dir(src, to);
    let t = truth(to);
    std::fs::write(
        to.join("camera.json"),
        serde_json::to_string(&t["camera"]).expect("camera"),
    )
    .expect("write");
    let text = std::fs::read_to_string(to.join(PROJECT_FILE)).expect("project");
    let start = text.find("[camera]").expect("camera table");
    let end = text[start..].find("[world]").expect("world table") + start;
    let text = format!("{}[camera]\nfile = \"camera.json\"\n\n{}", &text[..start], &text[end..]);
    std::fs::write(to.join(PROJECT_FILE), text).expect("write");
    to.join(PROJECT_FILE)
}

fn edit(project: &Path, from: &str, to: &str) {
    let text = std::fs::read_to_string(project).expect("project");
    assert!(text.contains(from), "{from}");
    std::fs::write(project, text.replace(from, to)).expect("write");
}

#[test]
fn project_errors_name_the_configuration_and_the_file() {
    let base = tempfile::tempdir().expect("tmp");
    let case = |name: &str| fast_copy(seed1(), &base.path().join(name));
    let err = |project: &Path| -> String {
        let p = read_project(project).expect("project parses");
        run(&p, &RunOptions::default()).expect_err("must fail").to_string()
    };

    // The copy with the true camera runs.
    let ok = case("ok");
    let p = read_project(&ok).expect("project");
    let r = run(&p, &RunOptions::default()).expect("run");
    assert_eq!(r.configurations.len(), 3);
    // A camera file carries no covariance: the AX=XB σ cannot include the intrinsics, and the
    // run says so.
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("AX=XB") && w.contains("no covariance")),
        "{:?}",
        r.warnings
    );

    // A missing file.
    let missing = case("missing");
    std::fs::remove_file(missing.with_file_name("tracker").join("c2.csv")).expect("rm");
    let e = err(&missing);
    assert!(
        e.contains("configuration `c2`") && e.contains("c2.csv") && e.contains("configurations.c2.flange_markers"),
        "{e}"
    );

    // A wrong path in the project file.
    let wrong = case("wrong");
    edit(&wrong, "probe/block.csv#secondary", "probe/blok.csv#secondary");
    let e = err(&wrong);
    assert!(e.contains("blok.csv") && e.contains("world.secondary"), "{e}");

    // A wrong label.
    let label = case("label");
    edit(&label, "probe/flange.csv#pin", "probe/flange.csv#hole");
    let e = err(&label);
    assert!(
        e.contains("hole") && e.contains("flange.x_ref") && e.contains("pin"),
        "{e}"
    );

    // A unit mismatch: one configuration's markers said to be in metres.
    let units = case("units");
    let f = units.with_file_name("tracker").join("c3.csv");
    let text = std::fs::read_to_string(&f).expect("markers");
    std::fs::write(&f, text.replace("# units: mm", "# units: m")).expect("write");
    let e = err(&units);
    assert!(
        e.contains("unit mismatch") && e.contains("configuration `c3`") && e.contains("c3.csv"),
        "{e}"
    );

    // A configuration whose image shows no board: refused, or left out with skip_bad.
    let blank = case("blank");
    let img = blank.with_file_name("images").join("c1.png");
    image::GrayImage::from_pixel(640, 480, image::Luma([128u8]))
        .save(&img)
        .expect("png");
    let e = err(&blank);
    assert!(
        e.contains("configuration `c1`") && e.contains("c1.png") && e.contains("`skip_bad`") && !e.contains("--"),
        "{e}"
    );
    let p = read_project(&blank).expect("project");
    let r = run(
        &p,
        &RunOptions {
            skip_bad: true,
            ..RunOptions::default()
        },
    )
    .expect("skips");
    assert_eq!(
        r.configurations.iter().map(|c| c.name.as_str()).collect::<Vec<_>>(),
        ["c2", "c3"]
    );
    assert_eq!(r.skipped.len(), 1);
    assert_eq!(r.skipped[0].configuration, "c1");
    assert!(r.skipped[0].reason.contains("not found"), "{}", r.skipped[0].reason);
    // With two stations AX=XB is refused, as a refusal.
    assert!(
        matches!(r.verification, handeye::project::Verification::Refused(_)),
        "{:?}",
        r.verification
    );

    // A board spec larger than the printed board: the images show part of it. `run` has no
    // `allow_partial` (nor any flag): the message says what the project can do instead.
    let larger = case("larger");
    edit(&larger, "chessboard:8x6:30mm", "chessboard:9x7:30mm");
    let e = err(&larger);
    // (`skip_bad`, an option `run` has, may be named.)
    assert!(
        e.contains("configuration `c1`") && !e.contains("--") && !e.contains("allow_partial"),
        "{e}"
    );
    assert!(e.contains("whole board") || e.contains("board.spec"), "{e}");

    // One configuration's image turned by 180° while its flange pose stays: the symmetric board
    // labels the other corner as (0, 0) there, and the camera appears rolled against the flange,
    // which no labelling explains (turning c2's labels does not bring it in line). The
    // configurations' spread fails the consistency test, and `c2`, the farthest from the mean,
    // is named first.
    let rolled = case("rolled");
    let img = rolled.with_file_name("images").join("c2.png");
    let turned = image::imageops::rotate180(&image::open(&img).expect("png").to_luma8());
    turned.save(&img).expect("png");
    let p = read_project(&rolled).expect("project parses");
    let e = run(&p, &RunOptions::default()).expect_err("must fail");
    assert_eq!(e.kind(), handeye::ErrorKind::Inconsistent, "{e}");
    let e = e.to_string();
    let first = ["`c1` is", "`c2` is", "`c3` is"].map(|c| e.find(c).unwrap_or(usize::MAX));
    assert!(first[1] < first[0] && first[1] < first[2], "{e}");
}

#[test]
fn probed_board_points_replace_world_from_board() {
    let base = tempfile::tempdir().expect("tmp");
    let project = fast_copy(seed1(), base.path());
    // The given pose and its placement σ out, the probed corners in.
    for (from, to) in [
        ("\nworld_from_board = ", "\n# world_from_board = "),
        ("\nplacement_sigma_deg", "\n# placement_sigma_deg"),
        ("\nplacement_sigma_mm", "\n# placement_sigma_mm"),
        ("\n# probed = ", "\nprobed = "),
    ] {
        edit(&project, from, to);
    }
    let p = read_project(&project).expect("project");
    let r = run(&p, &RunOptions::default()).expect("run");
    assert_eq!(r.board_in_world.source, "probed");
    let report = compare_with_truth(&r, &base.path().join(GROUND_TRUTH_FILE)).expect("truth");
    let tb = report
        .intermediate
        .iter()
        .find(|e| e.what == "tracker_from_board")
        .expect("row");
    // Eight probed corners (σ ≈ 0.06 mm) locate the board to about 0.05 mm and 0.03°.
    assert!(tb.translation_mm < 0.2 && tb.rotation_deg < 0.1, "{tb:?}");
    let angle = so3::angle_between(
        &r.static_result.mean.mean.rotation,
        &r.static_result.rodrigues.mean.rotation,
    );
    assert!(angle.to_degrees() < 0.01);
}

#[test]
fn a_corner_file_replaces_detection_and_exact_corners_give_exact_board_poses() {
    let dir = tempfile::tempdir().expect("tmp");
    let cell = handeye::sim::build(&handeye::sim::CellSpec::preset(Preset::Paper).expect("spec"), 4).expect("cell");
    handeye::sim::write_project_with(&cell, dir.path(), handeye::sim::Views::Corners { sigma_px: 0.0 }).expect("write");
    assert!(!dir.path().join("images").exists(), "no image is rendered");
    let project = dir.path().join(PROJECT_FILE);
    let r = run(&read_project(&project).expect("project"), &RunOptions::default()).expect("run");
    let report = compare_with_truth(&r, &dir.path().join(GROUND_TRUTH_FILE)).expect("truth");
    // Exact corners: the intrinsics and every board pose come out exact (to the solver's
    // tolerance); what remains is the tracker's and the probe's error.
    for (k, v) in &report.intrinsics {
        assert!(v.abs() < 1e-6, "{k} off by {v} px");
    }
    for e in report
        .intermediate
        .iter()
        .filter(|e| e.what.ends_with("camera_from_board"))
    {
        assert!(e.rotation_deg < 1e-7 && e.translation_mm < 1e-6, "{e:?}");
    }
    let e = &report.static_result;
    assert!(e.rotation_deg < 0.1 && e.translation_mm < 0.5, "{e:?}");

    // An image the corner file does not have is detected in the image, which here does not exist:
    // the error names the configuration and the image.
    let corners = dir.path().join(handeye::sim::CORNER_FILE);
    let mut doc: Value = serde_json::from_str(&std::fs::read_to_string(&corners).expect("corners")).expect("json");
    doc["images"]
        .as_array_mut()
        .expect("images")
        .retain(|v| v["path"] != "images/c2.png");
    std::fs::write(&corners, doc.to_string()).expect("write");
    let e = run(&read_project(&project).expect("project"), &RunOptions::default()).expect_err("c2 has no image");
    let e = e.to_string();
    assert!(e.contains("configuration `c2`") && e.contains("c2.png"), "{e}");
}

/// Write `world_from_board · change` (`change` in the board frame) as the project's
/// `world_from_board.json`.
fn change_world_from_board(project: &Path, change: &handeye::geometry::Se3) {
    let file = project.with_file_name("world_from_board.json");
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&file).expect("wb")).expect("json");
    let m: Vec<Vec<f64>> = serde_json::from_value(doc["matrix"].clone()).expect("matrix");
    let wb = nalgebra::Matrix4::from_fn(|i, j| m[i][j]);
    let changed = wb * change.to_matrix();
    let rows: Vec<Vec<f64>> = (0..4).map(|i| (0..4).map(|j| changed[(i, j)]).collect()).collect();
    let out = serde_json::json!({"parent": "world", "child": "board", "units": "mm", "matrix": rows});
    std::fs::write(&file, out.to_string()).expect("write");
}

/// An edit that spoils a project.
type Spoil = Box<dyn Fn(&Path)>;

#[test]
fn inconsistent_configurations_are_refused_naming_them_and_the_likely_causes() {
    use handeye::geometry::{Se3, so3};
    let base = tempfile::tempdir().expect("tmp");
    let half = handeye::project::run::half_turn(8, 6, 30.0);
    let cases: Vec<(&str, Spoil)> = vec![
        (
            "swapped",
            Box::new(|p| edit(p, "chessboard:8x6:30mm", "chessboard:6x8:30mm")),
        ),
        (
            "tiny",
            Box::new(|p| edit(p, "chessboard:8x6:30mm", "chessboard:8x6:3mm")),
        ),
        ("opposite", Box::new(move |p| change_world_from_board(p, &half))),
        (
            "z_out",
            Box::new(|p| {
                let flip = Se3::new(so3::axis_rotation(0, std::f64::consts::PI), nalgebra::Vector3::zeros());
                change_world_from_board(p, &flip)
            }),
        ),
    ];
    for (name, spoil) in &cases {
        let project = fast_copy(seed1(), &base.path().join(name));
        spoil(&project);
        let p = read_project(&project).expect("project");
        let e = run(&p, &RunOptions::default()).expect_err(name);
        assert_eq!(e.kind(), handeye::ErrorKind::Inconsistent, "{name}: {e}");
        assert_eq!(e.exit_code(), 1);
        let text = e.to_string();
        println!("{name}: {text}");
        for needle in [
            "χ²",
            "`c",
            "predicted 1σ",
            "board spec",
            "world_from_board",
            "unit",
            "`accept_inconsistent`",
        ] {
            assert!(text.contains(needle), "{name}: no `{needle}` in {text}");
        }
        // Accepted: the numbers, flagged.
        let options = RunOptions {
            accept_inconsistent: true,
            ..RunOptions::default()
        };
        let r = run(&p, &options).expect("accepted");
        let c = &r.consistency;
        assert!(!c.consistent && c.chi2 > c.limit, "{name}: {c:?}");
        assert!(
            r.warnings.iter().any(|w| w.contains("inconsistent")),
            "{:?}",
            r.warnings
        );
    }
}

/// Swapping the block's primary and secondary faces turns the world frame by 180° about
/// (x + z)/√2: the result is wrong by that turn, and the configurations see it only as far as
/// the camera sees the board differently in them. In the paper's cell they do: refused.
#[test]
fn swapped_block_faces_are_seen_by_the_spread_of_the_paper_cell() {
    let base = tempfile::tempdir().expect("tmp");
    let project = fast_copy(seed1(), base.path());
    edit(&project, "probe/block.csv#primary", "probe/block.csv#PRIMARY");
    edit(&project, "probe/block.csv#secondary", "probe/block.csv#primary");
    edit(&project, "probe/block.csv#PRIMARY", "probe/block.csv#secondary");
    let p = read_project(&project).expect("project");
    let e = run(&p, &RunOptions::default()).expect_err("inconsistent");
    assert_eq!(e.kind(), handeye::ErrorKind::Inconsistent, "{e}");
    let options = RunOptions {
        accept_inconsistent: true,
        ..RunOptions::default()
    };
    let r = run(&p, &options).expect("accepted");
    let report = compare_with_truth(&r, &base.path().join(GROUND_TRUTH_FILE)).expect("truth");
    assert!(!r.consistency.consistent);
    assert!(report.static_result.rotation_deg > 20.0, "{:?}", report.static_result);
}

/// `[probe] tip_radius = r`: the points are ball centres, so each block face moves into the
/// block by r (the world origin, where three orthogonal faces meet, by r·√3) and the flange face
/// back towards the robot by r (the flange origin by r along −z); the axes do not change.
#[test]
fn probe_tip_radius_moves_the_probed_frames_by_the_radius() {
    let base = tempfile::tempdir().expect("tmp");
    let plain = fast_copy(seed1(), &base.path().join("plain"));
    let tipped = fast_copy(seed1(), &base.path().join("tipped"));
    edit(&tipped, "[probe]", "[probe]\ntip_radius = 1.5");
    let a = run(&read_project(&plain).expect("project"), &RunOptions::default()).expect("run");
    // The simulated points are surface points: a tip radius they do not have moves the
    // configurations apart by about 0.5 mm, which the consistency test refuses.
    let tipped = read_project(&tipped).expect("project");
    let e = run(&tipped, &RunOptions::default()).expect_err("a wrong tip radius is inconsistent");
    assert_eq!(e.kind(), handeye::ErrorKind::Inconsistent, "{e}");
    let accept = RunOptions {
        accept_inconsistent: true,
        ..RunOptions::default()
    };
    let b = run(&tipped, &accept).expect("run");
    assert!(!b.consistency.consistent);
    // results.json flags it.
    let doc = handeye::project::results(&b).expect("results");
    assert!(!doc.consistency.consistent && doc.consistency.chi2 > doc.consistency.limit);
    let (wa, wb) = (
        a.world.tracker_from_world.transform.se3(),
        b.world.tracker_from_world.transform.se3(),
    );
    let moved = wa.inverse() * *wb; // the new world frame in the old one
    let angle = handeye::geometry::so3::angle(&moved.rotation);
    assert!(angle < 1e-6, "{angle}");
    let d = moved.translation;
    assert!((d.norm() - 1.5 * 3f64.sqrt()).abs() < 0.01, "{d}");
    assert!(d.iter().all(|x| (x.abs() - 1.5).abs() < 0.01), "{d}");
    let fa = a.flange.reference.expect("probed flange").transform;
    let fb = b.flange.reference.expect("probed flange").transform;
    let moved = fa.se3().inverse() * *fb.se3();
    let angle = handeye::geometry::so3::angle(&moved.rotation);
    assert!(angle < 1e-6, "{angle}");
    let d = moved.translation;
    assert!((d - nalgebra::Vector3::new(0.0, 0.0, -1.5)).norm() < 0.01, "{d}");
}

/// A simulated cell of corner files (σ = 0.2 px per coordinate, the paper's 16 intrinsics views),
/// its project file edited by `edit_camera`.
fn corner_cell(seed: u64, camera_keys: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().expect("tmp");
    let cell = handeye::sim::build(&handeye::sim::CellSpec::preset(Preset::Paper).expect("spec"), seed).expect("cell");
    handeye::sim::write_project_with(&cell, dir.path(), handeye::sim::Views::Corners { sigma_px: 0.2 }).expect("write");
    let project = dir.path().join(PROJECT_FILE);
    edit(&project, "[camera]", &format!("[camera]\n{camera_keys}"));
    (dir, project)
}

/// `[camera] cross_validate = 10` on a simulated cell, where the σ are honest (exact Gaussian
/// corner noise, the right model): results.json carries 10 halvings of the project's 16
/// intrinsics images into disjoint halves of 8, named as the project writes them; the RMS z of
/// fx, fy, cx, cy lies within 0.5–2 (one cell's halvings scatter 0.6–1.8 where the σ are
/// honest, docs/uncertainty.md) and the verdict is "explained"; the report draws the z table and
/// the projection-difference map.
#[test]
fn a_project_cross_validates_its_intrinsics_into_results_and_the_report() {
    let (_dir, project) = corner_cell(1, "cross_validate = 10");
    let p = read_project(&project).expect("project");
    let r = run(&p, &RunOptions::default()).expect("run");
    let doc = handeye::project::results(&r).expect("results");
    let cv = doc
        .camera
        .cross_validation
        .as_ref()
        .expect("cross-validation in results.json");
    assert_eq!((cv.halvings, cv.halves.len(), cv.seed), (10, 10, 1));
    assert_eq!(cv.covariance, "view_clustered");
    let images: Vec<&str> = doc.camera.views.iter().map(|v| v.image.as_str()).collect();
    assert_eq!(images.len(), 16);
    for h in &cv.halves {
        assert_eq!((h.first.len(), h.second.len()), (8, 8));
        let mut all: Vec<&str> = h.first.iter().chain(&h.second).map(String::as_str).collect();
        all.sort_unstable();
        let mut expected = images.clone();
        expected.sort_unstable();
        assert_eq!(all, expected, "the halves are the project's images, as written");
    }
    for name in ["fx", "fy", "cx", "cy"] {
        let z = cv.parameters.iter().find(|q| q.name == name).expect(name);
        println!("{name}: RMS z {:.2}, max |z| {:.2}", z.rms_z, z.max_abs_z);
        assert!((0.5..=2.0).contains(&z.rms_z), "{name}: RMS z {:.2}", z.rms_z);
    }
    assert!(cv.verdict.explained, "{}", cv.verdict.text);
    let d = &cv.projection_difference;
    assert_eq!((d.columns, d.rows, d.rms_px.len()), (16, 12, 192));
    assert!(d.rms_px.iter().all(Option::is_some));
    // The same document as the JSON value (the shape `intrinsics --json` writes).
    let json = results_json(&r).expect("json");
    assert_eq!(json["camera"]["cross_validation"]["halvings"], 10);

    let html = handeye::report::report_html(&doc, &handeye::report::ReportOptions::default());
    assert!(html.contains("Split-half cross-validation of the σ"));
    assert!(html.contains(&format!("<p class=\"ok\">{}</p>", cv.verdict.text)));
    assert!(html.contains("<th>RMS z</th><th>max |z|</th><th>|z| &gt; 2</th>"));
    for q in &cv.parameters {
        assert!(
            html.contains(&format!("<tr><td class=\"l\">{}</td><td>{:.2}</td>", q.name, q.rms_z)),
            "no row of {}",
            q.name
        );
    }
    let map = &html[html.find("<figure id=\"projection-difference\">").expect("the map")..];
    let map = &map[..map.find("</figure>").expect("end of the map")];
    assert!(map.contains("<svg") && map.contains("px</text>") && !map.contains("NaN"));
    assert!(map.matches("<rect").count() >= 192, "a rectangle per grid cell");

    // Without the key: nothing in results.json, no section in the report.
    let plain = RunOptions::default();
    let (_d2, project) = corner_cell(1, "");
    let r = run(&read_project(&project).expect("project"), &plain).expect("run");
    let doc = handeye::project::results(&r).expect("results");
    assert!(doc.camera.cross_validation.is_none());
    let html = handeye::report::report_html(&doc, &handeye::report::ReportOptions::default());
    assert!(!html.contains("Split-half cross-validation") && !html.contains("projection-difference"));
}

/// The caller's `cross_validate` overrides the project's key (here `false`); 0 halvings, or a
/// camera read from a file, are bad input naming the option.
#[test]
fn the_run_option_overrides_the_project_key_and_bad_values_are_refused() {
    let (_dir, project) = corner_cell(2, "cross_validate = false");
    let p = read_project(&project).expect("project");
    let options = |k| RunOptions {
        cross_validate: Some(k),
        ..RunOptions::default()
    };
    let r = run(&p, &options(3)).expect("run");
    let cv = r.camera.cross_validation.as_ref().expect("cross-validation");
    assert_eq!(cv.halves.len(), 3);
    let e = run(&p, &options(0)).expect_err("0 halvings");
    assert_eq!(e.exit_code(), 2, "{e}");
    let handeye::Error::Input(ie) = &e else { panic!("{e}") };
    assert_eq!(ie.item.as_deref(), Some("cross_validate"));
}
