//! The JSON Schema of every command's `--json` document, generated from its library type and
//! checked in under `schema/` (one file per command); a test fails when one drifts. Rewrite them
//! with `HANDEYE_REGENERATE_SCHEMA=1 cargo test -p handeye --test output_schemas`.
#![cfg(feature = "images")]

use std::path::PathBuf;

use handeye::board::output::CornerFileOut;
use handeye::camera::output::{BoardPosesOut, IntrinsicsOut};
use handeye::io::estimates::{AverageOut, CompareOut, ConvertedOut, EstimateOut};
use handeye::io::output::StaticChainOut;
use handeye::measure::output::{BlockOut, FitOut, FlangeOut, FrameOut, RegistrationOut};
use handeye::motion::output::{MotionCalibrationOut, VerificationOut};
use handeye::paper::output::PaperOut;
use handeye::plan::RehearsalOut;
use handeye::plan::output::{PairsSkeleton, PlanOut};
use handeye::plan::static_output::StaticPlanOut;
use handeye::robot::output::ForwardOut;
use handeye::sim::output::{MonteCarloOut, SimulatedOut};
use schemars::{JsonSchema, schema_for};

fn text<T: JsonSchema>() -> String {
    let mut s = serde_json::to_string_pretty(&schema_for!(T)).expect("schema text");
    s.push('\n');
    s
}

/// Each schema file and the generated schema of the type it documents.
fn schemas() -> Vec<(&'static str, String)> {
    vec![
        ("axxb", text::<MotionCalibrationOut>()),
        ("verify", text::<VerificationOut>()),
        ("intrinsics", text::<IntrinsicsOut>()),
        ("board-pose", text::<BoardPosesOut>()),
        ("detect", text::<CornerFileOut>()),
        ("simulate-trials", text::<MonteCarloOut>()),
        ("simulate", text::<SimulatedOut>()),
        ("simulate-plan", text::<RehearsalOut>()),
        ("fit", text::<FitOut>()),
        ("frame-block", text::<FrameOut<BlockOut>>()),
        ("frame-flange", text::<FrameOut<FlangeOut>>()),
        ("frame-board", text::<FrameOut<RegistrationOut>>()),
        ("average", text::<AverageOut>()),
        ("compare", text::<CompareOut>()),
        ("invert", text::<EstimateOut>()),
        ("convert", text::<ConvertedOut>()),
        ("fk", text::<ForwardOut>()),
        ("paper", text::<PaperOut>()),
        ("plan", text::<PlanOut>()),
        ("plan-pairs", text::<PairsSkeleton>()),
        ("plan-static", text::<StaticPlanOut>()),
        ("static", text::<StaticChainOut>()),
    ]
}

fn path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../../schema/{name}.schema.json"))
}

#[test]
fn the_checked_in_output_schemas_are_the_generated_ones() {
    let regenerate = std::env::var_os("HANDEYE_REGENERATE_SCHEMA").is_some();
    let mut stale = Vec::new();
    for (name, generated) in schemas() {
        if regenerate {
            std::fs::write(path(name), &generated).expect("write the schema");
        } else if std::fs::read_to_string(path(name)).ok().as_deref() != Some(generated.as_str()) {
            stale.push(format!("schema/{name}.schema.json"));
        }
    }
    assert!(
        stale.is_empty(),
        "{} differ from the schemas generated from their types; regenerate them with \
         `HANDEYE_REGENERATE_SCHEMA=1 cargo test -p handeye --test output_schemas`",
        stale.join(", ")
    );
}
