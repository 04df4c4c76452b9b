//! What `simulate` writes: the folder it wrote ([`SimulatedOut`]) or a Monte Carlo study's
//! summary of trials ([`MonteCarloOut`]). A setting no trial solved has no error statistics
//! (`null`), never NaN.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::sim::monte_carlo::{FailedTrial, MonteCarloReport, SettingSummary};
use crate::sim::write::{Views, Written};

/// A simulated cell written as a project folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SimulatedOut {
    /// The folder.
    pub directory: String,
    /// The project file.
    pub project: String,
    /// The ground truth file.
    pub ground_truth: String,
    /// Every file written, relative to the folder.
    pub files: Vec<String>,
    /// Wall time, s.
    pub seconds: f64,
    /// Of which rendering and encoding the images, s.
    pub render_seconds: f64,
}

impl SimulatedOut {
    /// The document of `w`, written to `directory` in `seconds`.
    pub fn new(directory: &std::path::Path, w: &Written, seconds: f64) -> Self {
        Self {
            directory: directory.display().to_string(),
            project: w.project.display().to_string(),
            ground_truth: w.ground_truth.display().to_string(),
            files: w.files.clone(),
            seconds,
            render_seconds: w.render_seconds,
        }
    }
}

/// A Monte Carlo study: errors against the truth per setting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MonteCarloOut {
    /// The cell's preset.
    pub preset: String,
    /// Trials run.
    pub trials: usize,
    /// The first seed (then S+1, …).
    pub seed: u64,
    /// How the views were made.
    pub views: String,
    /// One per setting.
    pub settings: Vec<SettingOut>,
    /// The paper's static route (mean of three configurations).
    #[serde(rename = "static")]
    pub static_route: Option<SettingOut>,
    /// The paper's AX=XB route (three stations).
    pub axxb: Option<SettingOut>,
    /// Trials left out, with the reason.
    pub failed: Vec<FailedTrialOut>,
    /// Wall time, s.
    pub seconds: f64,
}

/// One setting's errors against the truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SettingOut {
    /// `static, mean of 3`, `AX=XB, 10 stations`, ….
    pub name: String,
    /// `static` or `axxb`.
    pub route: String,
    /// Configurations (stations) used.
    pub configurations: usize,
    /// Trials that gave a result.
    pub solved: usize,
    /// Trials the checks refused.
    pub refused: usize,
    /// The first refusal's reason.
    pub refusal: Option<String>,
    /// Rotation error, deg (`null` when no trial was solved).
    pub rotation_deg: Option<PercentilesOut>,
    /// Translation error, mm (`null` when no trial was solved).
    pub translation_mm: Option<PercentilesOut>,
    /// Per-axis RMS rotation error, deg (`null` when no trial was solved).
    pub empirical_sigma_rotation_deg: Option<[f64; 3]>,
    /// Per-axis RMS translation error, mm (`null` when no trial was solved).
    pub empirical_sigma_translation_mm: Option<[f64; 3]>,
    /// Per-axis RMS of the predicted σ, deg (when every trial had a covariance).
    pub predicted_sigma_rotation_deg: Option<[f64; 3]>,
    /// Per-axis RMS of the predicted σ, mm.
    pub predicted_sigma_translation_mm: Option<[f64; 3]>,
}

/// The median and the 95th percentile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PercentilesOut {
    /// The median.
    pub median: f64,
    /// The 95th percentile.
    pub p95: f64,
}

/// A trial left out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FailedTrialOut {
    /// Its seed.
    pub seed: u64,
    /// The station count of the cell.
    pub configurations: usize,
    /// Why.
    pub reason: String,
}

/// How the views of a study were made, as text.
pub fn views_text(views: Views) -> String {
    match views {
        Views::Rendered => "rendered images, detected".into(),
        Views::Corners { sigma_px } => format!("corner files, exact corners + {sigma_px} px noise per coordinate"),
    }
}

impl MonteCarloOut {
    /// The summary of `r`, run in `seconds`.
    pub fn new(r: &MonteCarloReport, seconds: f64) -> Self {
        let find = |name: &str| r.settings.iter().find(|s| s.name == name).map(SettingOut::new);
        Self {
            preset: r.options.preset.name().to_string(),
            trials: r.options.trials,
            seed: r.options.seed,
            views: views_text(r.options.views),
            settings: r.settings.iter().map(SettingOut::new).collect(),
            static_route: find("static, mean of 3"),
            axxb: find("AX=XB, 3 stations"),
            failed: r.failed.iter().map(FailedTrialOut::new).collect(),
            seconds,
        }
    }
}

impl SettingOut {
    /// The setting's summary; without a solved trial its error statistics are `None`.
    pub fn new(s: &SettingSummary) -> Self {
        let solved = s.solved > 0;
        Self {
            name: s.name.clone(),
            route: s.route.to_string(),
            configurations: s.configurations,
            solved: s.solved,
            refused: s.refused,
            refusal: s.refusal.clone(),
            rotation_deg: solved.then_some(PercentilesOut {
                median: s.rotation_deg.median,
                p95: s.rotation_deg.p95,
            }),
            translation_mm: solved.then_some(PercentilesOut {
                median: s.translation_mm.median,
                p95: s.translation_mm.p95,
            }),
            empirical_sigma_rotation_deg: solved.then_some(s.empirical_sigma_rotation_deg),
            empirical_sigma_translation_mm: solved.then_some(s.empirical_sigma_translation_mm),
            predicted_sigma_rotation_deg: s.predicted_sigma_rotation_deg,
            predicted_sigma_translation_mm: s.predicted_sigma_translation_mm,
        }
    }
}

impl FailedTrialOut {
    fn new(f: &FailedTrial) -> Self {
        Self {
            seed: f.seed,
            configurations: f.configurations,
            reason: f.reason.clone(),
        }
    }
}
