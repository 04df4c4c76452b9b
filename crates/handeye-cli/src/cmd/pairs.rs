//! Shared by `axxb`, `axyb` and `verify`: reading the pose pairs and writing results.

use std::path::PathBuf;

use handeye::Error;
use handeye::InputError;
use handeye::io::LengthUnit;
use handeye::motion::{
    AxxbOptions, CalibrateOptions, CheckOptions, Consistency, ConsistencyTest, MotionCalibration, MotionReport,
    PoseSet, Setup,
};
use handeye::motion::{ImportFormat, PoseSetFile, read_pose_set};

use crate::inputs::Context;

/// `axxb`/`axyb --cross-validate[=K]`.
#[derive(clap::Args)]
pub struct CrossValidateArgs {
    /// Check the covariance of X by split-half cross-validation: K random halvings of the
    /// stations (`--cross-validate` alone: 10), each half solved by the default workflow; the z
    /// of each component of the halves' difference and a verdict are reported (needs 8 stations).
    #[arg(long, value_name = "K", num_args = 0..=1, require_equals = true, default_missing_value = "10")]
    pub cross_validate: Option<usize>,
}

/// The cross-validation's input errors named by the flag (`--cross-validate`).
pub fn cross_validate_flag(e: Error) -> Error {
    match e {
        Error::Input(mut ie) if ie.item.as_deref() == Some("cross_validate") => {
            ie.item = Some("--cross-validate".into());
            Error::Input(ie)
        }
        other => other,
    }
}

/// The options that say where the pairs come from and how they are checked.
#[derive(clap::Args)]
pub struct PairArgs {
    /// The pose pairs: a pose-pairs file (JSON, YAML or CSV), or a file/folder in the layout of --import.
    /// Required, except by `axxb` with --robot-stream and --camera-stream.
    #[arg(long, value_name = "FILE")]
    pub pairs: Option<PathBuf>,
    /// Layout of --pairs: pairs (ours), moveit (pose_samples.json), camodocal
    /// (TransformPairsInput.yml), visp (folder of *_rPe_N / *_cPo_N pose vectors), aubo (hand/eye Euler CSV).
    #[arg(long = "import", value_name = "FORMAT", default_value = "pairs")]
    pub import: ImportFormat,
    /// eye_in_hand (camera on the flange) or eye_to_hand (camera fixed); needed by layouts that do not say it.
    #[arg(long, value_name = "SETUP")]
    pub setup: Option<Setup>,
    /// A motion counts as rotating above this angle, degrees.
    #[arg(long, value_name = "DEG", default_value_t = 5.0)]
    pub min_rotation: f64,
    /// Independent rotating motions required before solving (at least 2; whether they determine
    /// X is decided by the predicted precision, --max-std-rotation and --max-std-translation).
    #[arg(long, value_name = "N", default_value_t = 2)]
    pub min_motions: usize,
    /// Refuse the data when the predicted standard deviation of X's rotation exceeds this, degrees.
    #[arg(long, value_name = "DEG", default_value_t = 1.0)]
    pub max_std_rotation: f64,
    /// Refuse the data when the predicted standard deviation of X's translation exceeds this, mm.
    #[arg(long, value_name = "MM", default_value_t = 10.0)]
    pub max_std_translation: f64,
    /// Accepted for compatibility: outlier rejection is the default (see --no-robust).
    #[arg(long, conflicts_with = "no_robust")]
    pub robust: bool,
    /// Do not reject outlier pairs. By default, with at least 6 pairs, pairs that disagree with
    /// the consensus of the others (least median of squares over subsets of 4 pairs) are
    /// rejected and listed with their residuals.
    #[arg(long)]
    pub no_robust: bool,
    /// Return the estimate even when its residuals fail the consistency test (exit 0, flagged
    /// `consistent: false` in the JSON) instead of exit 1.
    #[arg(long)]
    pub accept_inconsistent: bool,
    /// Length unit of the results (default: the unit of the pairs file).
    #[arg(long, value_name = "mm|m")]
    pub units: Option<LengthUnit>,
}

impl PairArgs {
    pub fn check_options(&self) -> Result<CheckOptions, Error> {
        if !(self.min_rotation.is_finite() && self.min_rotation > 0.0 && self.min_rotation < 90.0) {
            return Err(InputError::new(format!(
                "--min-rotation {} is not in (0, 90) degrees",
                self.min_rotation
            ))
            .into());
        }
        if self.min_motions < 2 {
            return Err(InputError::new(
                "--min-motions must be at least 2 (two motions with different axes determine X)",
            )
            .into());
        }
        for (name, v) in [
            ("--max-std-rotation", self.max_std_rotation),
            ("--max-std-translation", self.max_std_translation),
        ] {
            if v.is_nan() || v <= 0.0 {
                return Err(InputError::new(format!("{name} {v} must be positive")).into());
            }
        }
        Ok(CheckOptions {
            min_motion_rotation_deg: self.min_rotation,
            min_rotating_motions: self.min_motions,
            max_std_rotation_deg: self.max_std_rotation,
            max_std_translation_mm: self.max_std_translation,
            ..CheckOptions::default()
        })
    }

    /// The workflow's options: the checks, outlier rejection, the consistency test.
    pub fn calibrate_options(&self) -> Result<CalibrateOptions, Error> {
        Ok(CalibrateOptions {
            solver: AxxbOptions {
                checks: self.check_options()?,
                ..AxxbOptions::default()
            },
            reject_outliers: !self.no_robust,
            accept_inconsistent: self.accept_inconsistent,
            ..CalibrateOptions::default()
        })
    }

    /// Read the pairs, print the file's warnings.
    pub fn load(&self, ctx: &Context) -> Result<PoseSet, Error> {
        Ok(self.load_file(ctx)?.set)
    }

    /// Read the pairs with the images the file names, print the file's warnings.
    pub fn load_file(&self, ctx: &Context) -> Result<PoseSetFile, Error> {
        let path = self.pairs.as_ref().ok_or_else(|| {
            InputError::new("no pose pairs given")
                .help("give --pairs FILE (axxb: or --robot-stream and --camera-stream)")
        })?;
        let file = read_pose_set(path, self.import, self.setup, &ctx.read).map_err(|e| with_flags(e.into()))?;
        for w in &file.warnings {
            eprintln!("warning: {w}");
        }
        Ok(file)
    }
}

/// The library's option fields named in an error, as this command's flags.
const FLAGS: &[(&str, &str)] = &[
    ("CalibrateOptions::accept_inconsistent", "--accept-inconsistent"),
    ("turn off CalibrateOptions::reject_outliers", "pass --no-robust"),
    ("CalibrateOptions::reject_outliers", "--no-robust"),
    ("CheckOptions::max_std_rotation_deg =", "--max-std-rotation"),
    ("CheckOptions::max_std_translation_mm =", "--max-std-translation"),
    ("CheckOptions::min_rotating_motions", "--min-motions"),
    ("CheckOptions::min_motion_rotation_deg", "--min-rotation"),
    (
        "turn off CalibrateOptions::estimate_scale",
        "leave out --estimate-scale",
    ),
    ("CalibrateOptions::estimate_scale", "--estimate-scale"),
    ("StreamOptions::known_offset_s", "--clock-offset"),
    ("StreamOptions::max_offset_s", "--max-clock-offset"),
    ("the option `setup`", "--setup"),
    ("the option `import`", "--import"),
];

/// `text` with the library's option fields named as this command's flags.
pub fn flags(text: &str) -> String {
    FLAGS
        .iter()
        .fold(text.to_string(), |t, (field, flag)| t.replace(field, flag))
}

/// An error of the library with its option fields named as flags.
pub fn with_flags(e: Error) -> Error {
    match e {
        Error::Degenerate { what, reason } => Error::degenerate(what, flags(&reason)),
        Error::Inconsistent {
            what,
            disagreement,
            likely_cause,
        } => Error::inconsistent(what, flags(&disagreement), likely_cause.map(|c| flags(&c))),
        Error::Input(mut i) => {
            i.message = flags(&i.message);
            i.help = i.help.map(|h| flags(&h));
            Error::Input(i)
        }
        other => other,
    }
}

pub fn print_rejection(cal: &MotionCalibration, unit: LengthUnit) {
    let s = 1.0 / unit.in_mm();
    if !cal.rejection_ran {
        println!("outliers: not tested (outlier rejection is off, or fewer than 6 pairs)");
    } else if cal.rejected.is_empty() {
        println!("outliers: no pair rejected");
    } else {
        let list: Vec<String> = cal
            .rejected
            .iter()
            .map(|p| format!("{} ({:.3}° / {:.3} {unit})", p.id, p.rotation_deg, p.translation_mm * s))
            .collect();
        println!(
            "outliers: rejected {} pair(s), residuals against the result: {}",
            cal.rejected.len(),
            list.join(", ")
        );
    }
}

pub fn print_consistency(t: &ConsistencyTest, unit: LengthUnit) {
    let verdict = if t.consistent {
        "consistent"
    } else {
        "NOT consistent (returned because of --accept-inconsistent)"
    };
    println!(
        "consistency: χ² = {:.1} for {} degrees of freedom, limit {:.1}: {verdict}",
        t.chi2, t.dof, t.threshold
    );
    if !t.consistent {
        let s = 1.0 / unit.in_mm();
        for p in &t.worst {
            println!(
                "  disagrees most: {} ({:.3}° / {:.3} {unit})",
                p.id,
                p.rotation_deg,
                p.translation_mm * s
            );
        }
        if let Some(c) = &t.likely_cause {
            println!("  likely cause: {}", flags(c));
        }
    }
}

pub fn print_report(report: &MotionReport) {
    println!(
        "checks: {} pairs, {} motions ({} rotating, {} independent), rotation axes spread {:.1}°, screw-invariant noise {:.3}° / {:.3} mm",
        report.stations,
        report.motions,
        report.rotating_motions,
        report.independent_rotating_motions,
        report.axis_spread_deg,
        report.angle_noise_deg,
        report.pitch_noise_mm
    );
    println!(
        "  predicted precision of X (1σ, worst direction): {:.3}° rotation, {:.2} mm translation",
        report.observability.std_rotation_deg.0, report.observability.std_translation_mm.0
    );
    let flagged = report.flagged_ids();
    if flagged.is_empty() {
        if let Some(worst) = report.ranking.first() {
            println!(
                "  no pair is inconsistent with the others (least consistent: {} at {:.1} σ)",
                worst.id, worst.score
            );
        }
    } else {
        println!(
            "  inconsistent with most other pairs (screw invariants): {}",
            flagged.join(", ")
        );
    }
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
}

pub fn print_residuals(c: &Consistency, unit: LengthUnit) {
    let s = 1.0 / unit.in_mm();
    let d = if unit == LengthUnit::Metre { 6 } else { 3 };
    let width = c.pairs.iter().map(|p| p.id.chars().count()).max().unwrap_or(4).max(4);
    println!("  {:<width$}  rotation (deg)  translation ({unit})", "pair");
    for p in &c.pairs {
        println!(
            "  {:<width$}  {:>14.4}  {:>16.d$}",
            p.id,
            p.rotation_deg,
            p.translation * s
        );
    }
    println!(
        "  {:<width$}  {:>14.4}  {:>16.d$}",
        "rms",
        c.rms_rotation_deg,
        c.rms_translation * s
    );
}
