//! Shared helpers for integration tests. Include with `mod common;`.
#![allow(dead_code)]

use std::path::PathBuf;

use nalgebra::Vector3;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// The repository root.
pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `../shared/data/<name>` next to the repository (real third-party data, never copied into the
/// repository). Returns `None` with a printed notice where it is absent, so a user's fresh clone
/// still passes; **panics** where it is absent and `CI=true`, so CI cannot skip it silently.
/// `HANDEYE_SHARED_DATA` names another data folder (a worktree one level deeper than the clone).
pub fn shared_data(name: &str) -> Option<PathBuf> {
    let root =
        std::env::var_os("HANDEYE_SHARED_DATA").map_or_else(|| repo_root().join("../shared/data"), PathBuf::from);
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

/// A standard normal draw (Box–Muller).
pub fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.random::<f64>().max(1e-300);
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Three independent normal draws with standard deviation `sigma`.
pub fn gauss3(rng: &mut ChaCha8Rng, sigma: f64) -> Vector3<f64> {
    Vector3::new(gauss(rng), gauss(rng), gauss(rng)) * sigma
}
