//! Monte Carlo: how accurate are the static method and AX=XB in the simulated cell?
//!
//! Every trial draws a new cell (seed `seed + t`) with 3 configurations and, for each other
//! requested station count `n`, one with `n` configurations; writes each as a project folder
//! (only files, as [`super::write_project_with`] does), runs the whole pipeline
//! ([`crate::project::run`]) on it, and compares the results with the cell's truth. Settings:
//!
//! * `static, 1 configuration`: eq. 4 in configuration `c1` of the 3-configuration cell;
//! * `static, mean of n`: the project's mean over the `n` configurations;
//! * `AX=XB, n stations`: the verification's `nonlinear` AX=XB from the same cell's joint
//!   angles through the nominal robot model (the robot's kinematic error is in the data).
//!
//! Per setting: the median and 95th percentile of the rotation (deg) and translation (mm) errors,
//! the per-axis RMS error (the empirical σ when the estimator is unbiased) and, where the
//! pipeline gives a covariance, the per-axis RMS of the predicted σ. Errors are those of
//! `flange_from_camera` in the flange frame: rotation `ω = log(R̂·Rᵀ)`, translation `t̂ − t`.
//!
//! With [`Views::Corners`] (the default of `handeye simulate --trials`) no image is rendered: the
//! corner detections are the exact projections plus Gaussian noise, which makes a trial take
//! milliseconds instead of seconds. [`Views::Rendered`] renders and detects, as the demo does.

use std::path::{Path, PathBuf};

use nalgebra::{Matrix6, Vector3};
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::geometry::{Se3, so3};
use crate::project::{RunOptions, Verification, read_project, run};
use crate::sim::cell::{CellSpec, Preset, build};
use crate::sim::write::{PROJECT_FILE, Views, write_project_with};
use crate::uncertainty::frame_sigmas;

/// The corner noise of the fast mode, px per coordinate: the RMS 2-D error of the detected
/// corners in the rendered images of the paper preset, 0.011 px (`tests/pipeline.rs`), over √2.
pub const RENDERED_CORNER_SIGMA_PX: f64 = 0.008;

/// Options of [`monte_carlo`].
#[derive(Debug, Clone, PartialEq)]
pub struct MonteCarloOptions {
    /// The cell.
    pub preset: Preset,
    /// Number of trials.
    pub trials: usize,
    /// Seed of the first trial; trial `t` uses `seed + t`.
    pub seed: u64,
    /// How the views are written (a corner file by default).
    pub views: Views,
    /// Station counts of the AX=XB settings (3 is always simulated; default 3, 10, 30).
    pub stations: Vec<usize>,
    /// Where the trial folders are written (and removed); default the system's temporary folder.
    pub scratch: Option<PathBuf>,
}

impl Default for MonteCarloOptions {
    fn default() -> Self {
        Self {
            preset: Preset::Paper,
            trials: 100,
            seed: 1,
            views: Views::Corners {
                sigma_px: RENDERED_CORNER_SIGMA_PX,
            },
            stations: vec![3, 10, 30],
            scratch: None,
        }
    }
}

/// The errors of one estimate against the truth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialError {
    /// `log(R̂·Rᵀ)`, rad, flange frame.
    pub rotation: Vector3<f64>,
    /// `t̂ − t`, mm, flange frame.
    pub translation: Vector3<f64>,
    /// Predicted per-axis σ (rotation rad, translation mm), where the pipeline gave a covariance.
    pub predicted: Option<(Vector3<f64>, Vector3<f64>)>,
}

impl TrialError {
    fn new(estimate: &Se3, truth: &Se3, covariance: Option<&Matrix6<f64>>) -> Self {
        Self {
            rotation: so3::log(&(estimate.rotation * truth.rotation.inverse())),
            translation: estimate.translation - truth.translation,
            predicted: covariance.map(|c| frame_sigmas(c, estimate)),
        }
    }
}

/// Median and 95th percentile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Percentiles {
    /// The median.
    pub median: f64,
    /// The 95th percentile (nearest rank).
    pub p95: f64,
}

impl Percentiles {
    fn of(mut v: Vec<f64>) -> Self {
        v.sort_by(f64::total_cmp);
        let rank = |q: f64| v[((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1];
        let median = if v.len() % 2 == 1 {
            v[v.len() / 2]
        } else {
            (v[v.len() / 2 - 1] + v[v.len() / 2]) / 2.0
        };
        Self {
            median,
            p95: rank(0.95),
        }
    }
}

/// One setting's summary over the trials.
#[derive(Debug, Clone, PartialEq)]
pub struct SettingSummary {
    /// `static, 1 configuration`, `static, mean of 3`, `AX=XB, 10 stations`, ….
    pub name: String,
    /// `static` or `axxb`.
    pub route: &'static str,
    /// Configurations (stations) used.
    pub configurations: usize,
    /// Trials that gave a result.
    pub solved: usize,
    /// Trials whose data the checks refused, with the first reason seen.
    pub refused: usize,
    /// The first refusal's reason, if any.
    pub refusal: Option<String>,
    /// Rotation error, deg (NaN when no trial was solved: `solved` is 0).
    pub rotation_deg: Percentiles,
    /// Translation error, mm (NaN when no trial was solved).
    pub translation_mm: Percentiles,
    /// Per-axis RMS error: rotation (deg), translation (mm) (0 when no trial was solved).
    pub empirical_sigma_rotation_deg: [f64; 3],
    /// Per-axis RMS translation error, mm.
    pub empirical_sigma_translation_mm: [f64; 3],
    /// Per-axis RMS of the predicted σ, deg (when every trial had a covariance).
    pub predicted_sigma_rotation_deg: Option<[f64; 3]>,
    /// Per-axis RMS of the predicted σ, mm.
    pub predicted_sigma_translation_mm: Option<[f64; 3]>,
}

/// A trial that could not be run (a cell without reachable views, a failed run), by seed.
#[derive(Debug, Clone, PartialEq)]
pub struct FailedTrial {
    /// The trial's seed.
    pub seed: u64,
    /// The station count of the cell.
    pub configurations: usize,
    /// Why.
    pub reason: String,
}

/// The study.
#[derive(Debug, Clone, PartialEq)]
pub struct MonteCarloReport {
    /// What was run.
    pub options: MonteCarloOptions,
    /// One summary per setting.
    pub settings: Vec<SettingSummary>,
    /// Trials left out, with the reason (never silently).
    pub failed: Vec<FailedTrial>,
}

/// What one cell gave, per setting: name, route, configurations, the error or the refusal.
type TrialResult = Vec<(String, &'static str, usize, std::result::Result<TrialError, String>)>;

/// One trial: its seed and each cell's outcome by station count.
type Trial = (u64, Vec<(usize, Result<TrialResult>)>);

/// A setting's gathered trials: name, route, configurations, errors, refusals.
type Gathered = (String, &'static str, usize, Vec<TrialError>, Vec<String>);

fn trial_folder(scratch: &Path, seed: u64, n: usize) -> PathBuf {
    scratch.join(format!("handeye-mc-{}-{seed}-{n}", std::process::id()))
}

/// One cell of `n` configurations: simulate, run, compare.
fn one_cell(options: &MonteCarloOptions, scratch: &Path, seed: u64, n: usize) -> Result<TrialResult> {
    let mut spec = CellSpec::preset(options.preset)?;
    spec.configurations = n;
    let cell = build(&spec, seed)?;
    let dir = trial_folder(scratch, seed, n);
    if dir.exists() {
        std::fs::remove_dir_all(&dir).map_err(|e| Error::degenerate("a Monte Carlo trial", e.to_string()))?;
    }
    let outcome = (|| {
        write_project_with(&cell, &dir, options.views)?;
        let project = read_project(&dir.join(PROJECT_FILE))?;
        run(&project, &RunOptions::default())
    })();
    let _ = std::fs::remove_dir_all(&dir);
    let r = outcome?;
    let truth = cell.flange_from_camera;
    let mut out: TrialResult = Vec::new();
    if n == 3 {
        let c1 = &r.configurations[0].flange_from_camera;
        out.push((
            "static, 1 configuration".into(),
            "static",
            1,
            Ok(TrialError::new(c1.transform.se3(), &truth, c1.covariance.as_ref())),
        ));
    }
    out.push((
        format!("static, mean of {n}"),
        "static",
        n,
        Ok(TrialError::new(
            &r.static_result.mean.mean,
            &truth,
            r.static_result.covariance.as_ref(),
        )),
    ));
    let axxb = match &r.verification {
        Verification::Solved { solution, .. } => Ok(TrialError::new(&solution.x, &truth, solution.covariance.as_ref())),
        Verification::Refused(why) | Verification::Absent(why) => Err(why.clone()),
    };
    out.push((format!("AX=XB, {n} stations"), "axxb", n, axxb));
    Ok(out)
}

fn rms3(v: impl Iterator<Item = Vector3<f64>>) -> [f64; 3] {
    let (mut s, mut k) = (Vector3::zeros(), 0usize);
    for x in v {
        s += x.component_mul(&x);
        k += 1;
    }
    let m = (s / k.max(1) as f64).map(f64::sqrt);
    [m.x, m.y, m.z]
}

/// The most trials of one study (100 000: hours of computing, a few hundred MB of results).
pub const MAX_TRIALS: usize = 100_000;

/// The most stations of one simulated cell (500; AX=XB's cost grows with the square of the
/// station count, and the paper's question is answered by 3 to 30).
pub const MAX_STATIONS: usize = 500;

/// Check the trial and station counts: 1 to [`MAX_TRIALS`] trials, 2 to [`MAX_STATIONS`]
/// stations (exit 2 otherwise).
fn check_counts(options: &MonteCarloOptions) -> Result<()> {
    if options.trials == 0 || options.trials > MAX_TRIALS {
        return Err(crate::error::InputError::new(format!(
            "{} trials asked for; a study has 1 to {MAX_TRIALS}",
            options.trials
        ))
        .item("--trials")
        .help("give at least 1 trial (200 for σ to about 5 %)")
        .into());
    }
    if let Some(n) = options.stations.iter().find(|&&n| !(2..=MAX_STATIONS).contains(&n)) {
        return Err(crate::error::InputError::new(format!(
            "a cell of {n} configurations asked for; a cell has 2 to {MAX_STATIONS}"
        ))
        .item("--stations")
        .into());
    }
    Ok(())
}

/// Run the study; `progress` is called after every finished trial with the number done.
/// Refused: the counts [`check_counts`] refuses.
pub fn monte_carlo(options: &MonteCarloOptions, progress: &(dyn Fn(usize) + Sync)) -> Result<MonteCarloReport> {
    check_counts(options)?;
    let scratch = options.scratch.clone().unwrap_or_else(std::env::temp_dir);
    let mut counts: Vec<usize> = std::iter::once(3).chain(options.stations.iter().copied()).collect();
    counts.sort_unstable();
    counts.dedup();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let trials: Vec<Trial> = (0..options.trials as u64)
        .into_par_iter()
        .map(|t| {
            let seed = options.seed + t;
            let cells = counts
                .iter()
                .map(|&n| (n, one_cell(options, &scratch, seed, n)))
                .collect();
            progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
            (seed, cells)
        })
        .collect();

    // Gather by setting, in the order first seen.
    let mut failed = Vec::new();
    let mut by_setting: Vec<Gathered> = Vec::new();
    for (seed, cells) in trials {
        for (n, cell) in cells {
            match cell {
                Err(e) => failed.push(FailedTrial {
                    seed,
                    configurations: n,
                    reason: e.to_string(),
                }),
                Ok(results) => {
                    for (name, route, k, r) in results {
                        let i = match by_setting.iter().position(|s| s.0 == name) {
                            Some(i) => i,
                            None => {
                                by_setting.push((name, route, k, Vec::new(), Vec::new()));
                                by_setting.len() - 1
                            }
                        };
                        match r {
                            Ok(e) => by_setting[i].3.push(e),
                            Err(why) => by_setting[i].4.push(why),
                        }
                    }
                }
            }
        }
    }
    by_setting.sort_by_key(|s| (s.1 != "static", s.2, s.0.clone()));
    let settings = by_setting
        .into_iter()
        .map(|(name, route, configurations, errors, refusals)| {
            let deg = |v: [f64; 3]| v.map(f64::to_degrees);
            let predicted: Option<Vec<(Vector3<f64>, Vector3<f64>)>> = errors.iter().map(|e| e.predicted).collect();
            let predicted = predicted.filter(|p| !p.is_empty());
            SettingSummary {
                name,
                route,
                configurations,
                solved: errors.len(),
                refused: refusals.len(),
                refusal: refusals.first().cloned(),
                rotation_deg: if errors.is_empty() {
                    Percentiles {
                        median: f64::NAN,
                        p95: f64::NAN,
                    }
                } else {
                    Percentiles::of(errors.iter().map(|e| e.rotation.norm().to_degrees()).collect())
                },
                translation_mm: if errors.is_empty() {
                    Percentiles {
                        median: f64::NAN,
                        p95: f64::NAN,
                    }
                } else {
                    Percentiles::of(errors.iter().map(|e| e.translation.norm()).collect())
                },
                empirical_sigma_rotation_deg: deg(rms3(errors.iter().map(|e| e.rotation))),
                empirical_sigma_translation_mm: rms3(errors.iter().map(|e| e.translation)),
                predicted_sigma_rotation_deg: predicted.as_ref().map(|p| deg(rms3(p.iter().map(|x| x.0)))),
                predicted_sigma_translation_mm: predicted.as_ref().map(|p| rms3(p.iter().map(|x| x.1))),
            }
        })
        .collect();
    Ok(MonteCarloReport {
        options: options.clone(),
        settings,
        failed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_are_limited() {
        let too_many = MonteCarloOptions {
            trials: 1_000_000_000,
            ..MonteCarloOptions::default()
        };
        let e = monte_carlo(&too_many, &|_| {}).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("1 to 100000"), "{e}");
        let huge_cell = MonteCarloOptions {
            trials: 1,
            stations: vec![3, 100_000],
            ..MonteCarloOptions::default()
        };
        assert!(
            monte_carlo(&huge_cell, &|_| {})
                .unwrap_err()
                .to_string()
                .contains("100000 configurations")
        );
    }

    #[test]
    fn the_static_route_beats_axxb_with_three_stations_and_runs_are_reproducible() {
        let scratch = tempfile::tempdir().expect("tmp");
        let options = MonteCarloOptions {
            trials: 8,
            seed: 11,
            stations: vec![3, 10],
            scratch: Some(scratch.path().to_path_buf()),
            ..MonteCarloOptions::default()
        };
        let count = std::sync::atomic::AtomicUsize::new(0);
        let r = monte_carlo(&options, &|_| {
            count.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        })
        .expect("study");
        assert_eq!(count.into_inner(), 8);
        assert!(r.failed.is_empty(), "{:?}", r.failed);
        let names: Vec<&str> = r.settings.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "static, 1 configuration",
                "static, mean of 3",
                "static, mean of 10",
                "AX=XB, 3 stations",
                "AX=XB, 10 stations"
            ]
        );
        let get = |n: &str| r.settings.iter().find(|s| s.name == n).expect("setting");
        for s in &r.settings {
            assert_eq!(s.solved, 8, "{}: {:?}", s.name, s.refusal);
        }
        // The demo's bound holds in every trial's static mean (p95 below the bound), and the
        // robot's kinematic error (σ 0.2 mm, 0.02° per DH parameter) puts AX=XB with the
        // paper's three stations well behind it.
        let st = get("static, mean of 3");
        assert!(st.rotation_deg.p95 < 0.1 && st.translation_mm.p95 < 0.5, "{st:?}");
        let ax = get("AX=XB, 3 stations");
        assert!(
            ax.translation_mm.median > 2.0 * st.translation_mm.median,
            "{ax:?} vs {st:?}"
        );
        // The single configuration has a predicted σ, and no trial folder is left behind.
        assert!(get("static, 1 configuration").predicted_sigma_rotation_deg.is_some());
        assert_eq!(std::fs::read_dir(scratch.path()).expect("scratch").count(), 0);
        // Reproducible to the bit.
        assert_eq!(monte_carlo(&options, &|_| {}).expect("again").settings, r.settings);
    }

    #[test]
    fn percentiles_by_nearest_rank() {
        let p = Percentiles::of((1..=20).map(f64::from).collect());
        assert_eq!(p.median, 10.5);
        assert_eq!(p.p95, 19.0);
        let p = Percentiles::of(vec![3.0, 1.0, 2.0]);
        assert_eq!((p.median, p.p95), (2.0, 3.0));
    }
}
