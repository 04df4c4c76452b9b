//! Outputs and limits (issue 16, items 6 and 8–12): every output checked before the first is
//! written and committed together, never over an input nor over something that is not a regular
//! file; bounded inputs; no NaN written; no file content quoted.

mod common;
use common::{example, handeye};

use std::path::{Path, PathBuf};

fn stderr_of(a: &assert_cmd::assert::Assert) -> String {
    String::from_utf8_lossy(&a.get_output().stderr).into_owned()
}

/// A simulated project with corner files (no rendering): `dir/cell/project.toml`.
fn cell(dir: &Path) -> PathBuf {
    let cell = dir.join("cell");
    handeye()
        .args(["simulate", "--corners", "0.01", "--out"])
        .arg(&cell)
        .assert()
        .success();
    cell
}

fn edit_project(cell: &Path, from: &str, to: &str) {
    let p = cell.join("project.toml");
    let text = std::fs::read_to_string(&p).expect("project");
    assert!(text.contains(from), "{from} not in the project");
    std::fs::write(&p, text.replacen(from, to, 1)).expect("write");
}

#[test]
fn run_writes_nothing_when_one_output_cannot_be_written() {
    let dir = tempfile::tempdir().expect("tmp");
    let cell = cell(dir.path());
    let out = dir.path().join("results");
    let a = handeye()
        .arg("run")
        .arg(cell.join("project.toml"))
        .arg("--out")
        .arg(&out)
        .arg("--report")
        .arg(dir.path().join("missing/r.html"))
        .assert()
        .code(2);
    assert!(stderr_of(&a).contains("folder does not exist"), "{}", stderr_of(&a));
    assert!(
        !out.exists(),
        "neither results.json nor flange_from_camera.json nor the folder"
    );
}

#[test]
fn report_does_not_overwrite_its_input_nor_a_symlink() {
    let dir = tempfile::tempdir().expect("tmp");
    let cell = cell(dir.path());
    handeye().arg("run").arg(cell.join("project.toml")).assert().success();
    let results = cell.join("results/results.json");
    let before = std::fs::read(&results).expect("results");
    let a = handeye()
        .arg("report")
        .arg(&results)
        .arg("-o")
        .arg(cell.join("results/../results/results.json"))
        .assert()
        .code(2);
    assert!(stderr_of(&a).contains("an input of this command"), "{}", stderr_of(&a));
    assert_eq!(std::fs::read(&results).expect("results"), before);
    #[cfg(unix)]
    {
        let target = dir.path().join("target.html");
        std::fs::write(&target, "keep").expect("write");
        let link = dir.path().join("link.html");
        std::os::unix::fs::symlink(&target, &link).expect("symlink");
        let a = handeye()
            .arg("report")
            .arg(&results)
            .arg("-o")
            .arg(&link)
            .assert()
            .code(2);
        assert!(stderr_of(&a).contains("symbolic link"), "{}", stderr_of(&a));
        assert_eq!(std::fs::read_to_string(&target).expect("target"), "keep");
        assert!(std::fs::symlink_metadata(&link).expect("link").file_type().is_symlink());
    }
}

#[test]
fn a_device_is_not_read_as_an_input() {
    let a = handeye()
        .args(["convert", "/dev/zero"])
        .timeout(std::time::Duration::from_secs(20))
        .assert()
        .code(2);
    assert!(stderr_of(&a).contains("not a regular file"), "{}", stderr_of(&a));
}

#[test]
fn json_inputs_refuse_duplicate_keys_and_accept_a_bom() {
    let dir = tempfile::tempdir().expect("tmp");
    let t = dir.path().join("t.json");
    let body = "{\"parent\": \"a\", \"child\": \"b\", \"units\": \"mm\",\n \"units\": \"m\",\n \
                \"matrix\": [[1,0,0,1],[0,1,0,2],[0,0,1,3],[0,0,0,1]]}";
    std::fs::write(&t, body).expect("write");
    let a = handeye().arg("convert").arg(&t).assert().code(2);
    let e = stderr_of(&a);
    assert!(
        e.contains("\"units\" is given twice") && e.contains("line 2") && e.contains("t.json"),
        "{e}"
    );
    std::fs::write(&t, format!("\u{feff}{}", body.replacen("\"units\": \"m\",\n", "", 1))).expect("write");
    handeye().arg("convert").arg(&t).assert().success();
}

#[test]
fn simulate_limits_its_counts_and_writes_no_nan() {
    let a = handeye().args(["simulate", "--trials", "1000000000"]).assert().code(2);
    assert!(stderr_of(&a).contains("1 to 100000"), "{}", stderr_of(&a));
    let out = handeye()
        .args(["simulate", "--trials", "1", "--stations", "2"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let text = String::from_utf8_lossy(&out);
    assert!(!text.to_lowercase().contains("nan"), "{text}");
    let out = handeye()
        .args(["simulate", "--trials", "1", "--stations", "2", "--json"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let doc: serde_json::Value = serde_json::from_slice(&out).expect("JSON");
    for s in doc["settings"].as_array().expect("settings") {
        if s["solved"] == 0 {
            assert!(
                s["rotation_deg"].is_null() && s["empirical_sigma_rotation_deg"].is_null(),
                "{s}"
            );
        } else {
            assert!(s["rotation_deg"]["median"].as_f64().is_some_and(f64::is_finite), "{s}");
        }
    }
}

#[test]
fn simulate_flags_of_trials_need_trials() {
    for flag in [&["--render"][..], &["--stations", "3,10"]] {
        let dir = tempfile::tempdir().expect("tmp");
        let a = handeye()
            .args(["simulate", "--out"])
            .arg(dir.path().join("c"))
            .args(flag)
            .assert()
            .code(2);
        assert!(stderr_of(&a).contains("--trials"), "{flag:?}: {}", stderr_of(&a));
        assert!(!dir.path().join("c").exists());
    }
}

#[test]
fn skip_bad_quotes_no_content_of_a_special_file() {
    let dir = tempfile::tempdir().expect("tmp");
    let cell = cell(dir.path());
    edit_project(
        &cell,
        "flange_markers = \"tracker/c2.csv\"",
        "tracker_from_flange = \"/proc/self/environ\"",
    );
    let a = handeye()
        .arg("run")
        .arg(cell.join("project.toml"))
        .arg("--skip-bad")
        .arg("--json")
        .env_clear() // the environment then starts with this variable
        .env("HANDEYE_SECRET_FOR_TEST", "s3cr3t-value")
        .assert();
    let out = a.get_output();
    let all = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        !all.contains("s3cr3t-value") && !all.contains("HANDEYE_SECRET"),
        "{all}"
    );
    let results = std::fs::read_to_string(cell.join("results/results.json")).unwrap_or_default();
    assert!(!results.contains("s3cr3t-value"));
}

#[test]
fn confine_refuses_a_path_outside_the_project() {
    let dir = tempfile::tempdir().expect("tmp");
    let cell = cell(dir.path());
    let confined_refusal = || {
        let a = handeye()
            .arg("run")
            .arg(cell.join("project.toml"))
            .arg("--confine")
            .assert()
            .code(2);
        assert!(!cell.join("results").exists());
        stderr_of(&a)
    };
    std::fs::copy(cell.join("world_from_board.json"), dir.path().join("outside.json")).expect("copy");
    let (inside, outside) = (
        "world_from_board = \"world_from_board.json\"",
        "world_from_board = \"../outside.json\"",
    );
    edit_project(&cell, inside, outside);
    let e = confined_refusal();
    assert!(
        e.contains("outside the project's folder") && e.contains("../outside.json"),
        "{e}"
    );
    // Without --confine the user may name any file they can read.
    handeye().arg("run").arg(cell.join("project.toml")).assert().success();
    // The robot's joint table is a project file like the others.
    std::fs::remove_dir_all(cell.join("results")).expect("remove the results");
    std::fs::copy(cell.join("robot/joints.csv"), dir.path().join("joints.csv")).expect("copy");
    edit_project(&cell, outside, inside);
    edit_project(&cell, "joints = \"robot/joints.csv\"", "joints = \"../joints.csv\"");
    let e = confined_refusal();
    assert!(
        e.contains("outside the project's folder") && e.contains("robot.joints"),
        "{e}"
    );
}

#[test]
fn a_configuration_image_listed_twice_is_refused_as_such() {
    let dir = tempfile::tempdir().expect("tmp");
    let cell = cell(dir.path());
    edit_project(&cell, "image = \"images/c2.png\"", "image = \"images/c1.png\"");
    let a = handeye().arg("run").arg(cell.join("project.toml")).assert().code(2);
    let e = stderr_of(&a);
    assert!(
        e.contains("name the same image") && e.contains("configurations.c2.image"),
        "{e}"
    );
}

/// `invert`, `average`, `static`, `board-pose` and `detect --overlay` refuse (exit 2) an output
/// that is one of their inputs, and leave the input as it was.
#[test]
fn no_command_writes_over_its_input() {
    let dir = tempfile::tempdir().expect("tmp");
    let copy = |name: &str| {
        let to = dir.path().join(Path::new(name).file_name().expect("name"));
        std::fs::copy(example(name), &to).expect("copy");
        to
    };
    let flange = copy("paper/tracker_from_flange.json");
    let world = copy("paper/tracker_from_world.json");
    let board = copy("paper/world_from_board.yaml");
    let camera = copy("paper/camera_from_board.json");
    let estimates = copy("paper/estimates.json");
    let refused = |args: &[&std::ffi::OsStr], input: &Path| {
        let before = std::fs::read(input).expect("input");
        let a = handeye().args(args).assert().code(2);
        assert!(stderr_of(&a).contains("input"), "{}", stderr_of(&a));
        assert_eq!(
            std::fs::read(input).expect("input"),
            before,
            "{} changed",
            input.display()
        );
    };
    let os = |p: &Path| p.as_os_str().to_owned();
    refused(
        &[
            "invert".as_ref(),
            os(&flange).as_ref(),
            "--out".as_ref(),
            os(&flange).as_ref(),
        ],
        &flange,
    );
    refused(
        &[
            "average".as_ref(),
            os(&estimates).as_ref(),
            "--out".as_ref(),
            os(&estimates).as_ref(),
        ],
        &estimates,
    );
    let static_args = [
        "static".into(),
        "--tracker-from-flange".into(),
        os(&flange),
        "--tracker-from-world".into(),
        os(&world),
        "--world-from-board".into(),
        os(&board),
        "--camera-from-board".into(),
        os(&camera),
        "--out".into(),
        os(&board),
    ];
    let static_args: Vec<&std::ffi::OsStr> = static_args.iter().map(|a: &std::ffi::OsString| a.as_os_str()).collect();
    refused(&static_args, &board);
    // A hard link is the same file under another name.
    let link = dir.path().join("link.json");
    std::fs::hard_link(&camera, &link).expect("hard link");
    refused(
        &[
            "invert".as_ref(),
            os(&camera).as_ref(),
            "--out".as_ref(),
            os(&link).as_ref(),
        ],
        &camera,
    );
    let Some(left) = common::shared_data("opencv-left") else {
        return;
    };
    let image = dir.path().join("left01.png");
    let decoded = image::open(left.join("left01.jpg")).expect("decode");
    decoded.save(&image).expect("png");
    refused(
        &[
            "detect".as_ref(),
            "--board".as_ref(),
            "chessboard:9x6:30".as_ref(),
            os(&image).as_ref(),
            "--overlay".as_ref(),
            dir.path().as_os_str(),
        ],
        &image,
    );
}
