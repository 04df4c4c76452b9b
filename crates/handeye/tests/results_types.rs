//! The typed results.json: its JSON Schema is generated from the types and checked in; a run's
//! document survives a round trip (serialize, deserialize, equal).

use std::path::PathBuf;

use handeye::project::results_schema;

fn schema_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../schema/results.schema.json")
}

fn schema_text() -> String {
    let mut s = serde_json::to_string_pretty(&results_schema()).expect("schema text");
    s.push('\n');
    s
}

#[test]
fn the_checked_in_schema_is_the_generated_one() {
    // The same mechanism as docs/cli.md's: the variable rewrites the file instead of checking it.
    if std::env::var_os("HANDEYE_REGENERATE_SCHEMA").is_some() {
        std::fs::write(schema_path(), schema_text()).expect("write the schema");
        return;
    }
    let checked_in = std::fs::read_to_string(schema_path()).expect("schema/results.schema.json");
    assert!(
        checked_in == schema_text(),
        "schema/results.schema.json differs from the schema generated from handeye::project::RunResults; \
         regenerate it with `HANDEYE_REGENERATE_SCHEMA=1 cargo test -p handeye --test results_types`"
    );
}

#[cfg(feature = "images")]
#[test]
fn a_run_round_trips_through_results_json() {
    use handeye::project::{RunOptions, RunResults, read_project, results, run};
    let dir = tempfile::tempdir().expect("tmp");
    let w = handeye::sim::simulate(handeye::sim::Preset::Paper, 3, dir.path()).expect("simulate");
    let r = run(&read_project(&w.project).expect("project"), &RunOptions::default()).expect("run");
    let doc = results(&r).expect("results");
    let text = serde_json::to_string(&doc).expect("serialize");
    let back: RunResults = serde_json::from_str(&text).expect("deserialize");
    assert_eq!(back, doc);
    assert_eq!(serde_json::to_string(&back).expect("serialize again"), text);
    // The typed values are the run's: the result's translation (mm) as computed.
    let t = back.static_result.flange_from_camera.se3_mm();
    assert!((t.translation - r.static_result.mean.mean.translation).norm() < 1e-9);
    assert_eq!(back.configurations.len(), r.configurations.len());
}
