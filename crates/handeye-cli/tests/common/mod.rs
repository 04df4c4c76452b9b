//! Shared helpers for the CLI's integration tests. Include with `mod common;`.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use assert_cmd::Command;

/// The `handeye` binary built for this test run.
pub fn handeye() -> Command {
    Command::new(env!("CARGO_BIN_EXE_handeye"))
}

/// `../shared/data/<name>` next to the repository (real third-party data, never copied into the
/// repository), or `None` with a notice where it is absent; a panic where it is absent and
/// `CI=true`, so CI cannot skip it silently. `HANDEYE_SHARED_DATA` names another data folder
/// (a worktree one level deeper than the clone).
pub fn shared_data(name: &str) -> Option<PathBuf> {
    let root = std::env::var_os("HANDEYE_SHARED_DATA").map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data"),
        PathBuf::from,
    );
    let dir = root.join(name);
    if dir.is_dir() {
        return Some(dir);
    }
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("test data {} is missing, and CI=true requires it", dir.display());
    }
    eprintln!("notice: skipping, test data {} is absent", dir.display());
    None
}

/// A file of the repository's `examples/` folder, as a path string.
pub fn example(path: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(path)
        .to_string_lossy()
        .into_owned()
}

/// Run `handeye args` and parse its stdout as JSON (a panic, with its stderr, when it fails).
pub fn json_stdout(args: &[&str]) -> serde_json::Value {
    let out = handeye().args(args).output().expect("run handeye");
    assert!(
        out.status.success(),
        "handeye {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("handeye {args:?}: not JSON: {e}"))
}
