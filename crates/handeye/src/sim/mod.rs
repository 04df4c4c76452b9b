//! Simulated cells (feature `images`): a plausible robot cell of the static method with exact
//! ground truth, written only as the files a real user would have: rendered images, probe-point
//! files, tracker measurements, joint angles and a project file.
//!
//! * [`cell`]: the scene model (block, board, camera on a UR5e's flange, tracker) and every
//!   measurement drawn with its noise; [`noise`]: the noise models and the seeded source.
//! * [`render`](mod@render): a ray-casting renderer through the lens distortion, with
//!   supersampled anti-aliasing, defocus blur, vignetting and sensor noise.
//! * [`write`]: the project folder and `ground_truth.json`; [`output`]: what `simulate` prints.
//! * [`regimes`]: AX=XB sequences over robot and camera noise regimes, the default workflow against
//!   the closed forms on the same draws.
//! * [`monte_carlo`](mod@monte_carlo): many seeded cells through the whole pipeline, errors against
//!   the truth per setting (static, AX=XB with 3, 10, 30 stations).
//!
//! A seed gives the same files on every machine (ChaCha8, one stream per image).
//!
//! ```no_run
//! use handeye::sim::{Preset, simulate};
//! let written = simulate(Preset::Paper, 1, "cell".as_ref())?;
//! println!("project file: {}", written.project.display());
//! # Ok::<(), handeye::Error>(())
//! ```

pub mod cell;
pub mod monte_carlo;
pub mod noise;
pub mod output;
pub mod regimes;
pub mod render;
pub mod truth;
pub mod write;

use std::path::Path;

pub use cell::{Cell, CellSpec, Configuration, Preset, View, build, inverse_kinematics};
pub use monte_carlo::{MonteCarloOptions, MonteCarloReport, SettingSummary, monte_carlo};
pub use noise::{Gaussian, ImageNoise, NoiseModel};
pub use truth::{DemoOut, TruthError, TruthOut, TruthReport, compare_with_truth};
pub use write::{
    CORNER_FILE, GROUND_TRUTH_FILE, PROJECT_FILE, Views, Written, ground_truth_json, project_toml, write_project,
    write_project_with,
};

/// The default seed of `handeye simulate` and `handeye demo`.
pub const DEFAULT_SEED: u64 = 1;

/// Build the cell of `preset` for `seed` and write its project folder into `dir`.
pub fn simulate(preset: Preset, seed: u64, dir: &Path) -> crate::Result<Written> {
    let spec = CellSpec::preset(preset)?;
    let cell = build(&spec, seed)?;
    write_project(&cell, dir)
}
