//! `handeye demo`, `simulate` and `run` end to end.

mod common;
use common::handeye;

use serde_json::Value;

#[test]
fn run_on_the_demo_folder_gives_the_demo_result_bit_for_bit() {
    let dir = tempfile::tempdir().expect("tmp");
    let cell = dir.path().join("cell");
    let demo = handeye()
        .args(["demo", "--json", "--out"])
        .arg(&cell)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let demo: Value = serde_json::from_slice(&demo).expect("demo JSON");
    let error = &demo["errors_against_truth"]["static"];
    let (rot, trans) = (
        error["rotation_deg"].as_f64().expect("deg"),
        error["translation_mm"].as_f64().expect("mm"),
    );
    assert!(rot < 0.1 && trans < 0.5, "demo error {rot}° {trans} mm");
    let demo_results = std::fs::read(cell.join("results/results.json")).expect("demo results.json");

    let again = dir.path().join("again");
    let run = handeye()
        .arg("run")
        .arg(cell.join("project.toml"))
        .arg("--json")
        .arg("--out")
        .arg(&again)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let run: Value = serde_json::from_slice(&run).expect("run JSON");
    assert_eq!(run, demo["results"], "run's document differs from the demo's");
    assert_eq!(
        std::fs::read(again.join("results.json")).expect("results.json"),
        demo_results
    );
    assert_eq!(
        std::fs::read(again.join("flange_from_camera.json")).expect("transform"),
        std::fs::read(cell.join("results/flange_from_camera.json")).expect("transform")
    );
    // The written transform is a transform file the other commands read.
    handeye()
        .args(["convert", "--to", "rotvec"])
        .arg(again.join("flange_from_camera.json"))
        .assert()
        .success();
    // The summary in the paper's terms.
    let text = handeye()
        .arg("run")
        .arg(cell.join("project.toml"))
        .arg("--out")
        .arg(&again)
        .arg("--timings")
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let text = String::from_utf8(text).expect("utf-8");
    for needle in [
        "chordal mean of 3",
        "Rodrigues mean (eq. 13)",
        "static − traditional",
        "c2",
        "wall time per stage",
        "detect",
    ] {
        assert!(text.contains(needle), "missing `{needle}` in\n{text}");
    }
    // The simulator never writes into a folder that has files.
    let out = handeye()
        .args(["simulate", "--out"])
        .arg(&cell)
        .assert()
        .code(2)
        .get_output()
        .stderr
        .clone();
    assert!(String::from_utf8_lossy(&out).contains("not empty"));
}

#[test]
fn run_reports_bad_project_files_with_exit_code_2() {
    let dir = tempfile::tempdir().expect("tmp");
    let project = dir.path().join("project.toml");
    let e = handeye()
        .arg("run")
        .arg(&project)
        .assert()
        .code(2)
        .get_output()
        .stderr
        .clone();
    assert!(String::from_utf8_lossy(&e).contains("project.toml"));
    std::fs::write(
        &project,
        "[board]\nspec = \"chessboard:8x6:30mm\"\n[camera]\nfile = \"camera.yaml\"\n",
    )
    .expect("write");
    let e = handeye()
        .arg("run")
        .arg(&project)
        .assert()
        .code(2)
        .get_output()
        .stderr
        .clone();
    let e = String::from_utf8_lossy(&e);
    assert!(e.contains("[world]") && e.contains("project.toml"), "{e}");
    let e = handeye()
        .args(["simulate", "--preset", "kitchen", "--out"])
        .arg(dir.path().join("x"))
        .assert()
        .code(2)
        .get_output()
        .stderr
        .clone();
    assert!(String::from_utf8_lossy(&e).contains("paper"));
}

#[test]
fn simulate_trials_reports_both_routes_against_the_truth() {
    let out = handeye()
        .args(["simulate", "--trials", "2", "--stations", "3", "--json"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let doc: Value = serde_json::from_slice(&out).expect("JSON");
    assert_eq!(doc["trials"], 2);
    for route in ["static", "axxb"] {
        let s = &doc[route];
        assert_eq!(s["solved"], 2, "{route}: {s}");
        for key in ["empirical_sigma_rotation_deg", "empirical_sigma_translation_mm"] {
            let v = s[key].as_array().expect(key);
            assert!(
                v.len() == 3 && v.iter().all(|x| x.as_f64().is_some_and(|x| x > 0.0)),
                "{route} {key}: {s}"
            );
        }
        assert!(s["translation_mm"]["median"].as_f64().expect("median") > 0.0);
    }
    assert_eq!(doc["settings"].as_array().expect("settings").len(), 3);
    // Neither a folder nor trials: a usage error naming the missing flag.
    let e = handeye().arg("simulate").assert().code(2).get_output().stderr.clone();
    assert!(String::from_utf8_lossy(&e).contains("--out"));
    let e = handeye()
        .args(["simulate", "--trials", "0"])
        .assert()
        .code(2)
        .get_output()
        .stderr
        .clone();
    assert!(String::from_utf8_lossy(&e).contains("trial"));
}
