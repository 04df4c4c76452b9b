//! The default AX=XB workflow against the closed forms over the robot and camera noise regimes
//! of `handeye::sim::regimes` (issue 13, item 3): one row per regime, the mean errors over the
//! same seeded draws, the default's ratio to the best closed form and to Park's, the solve with
//! the true noise over Park's, and the largest ratio and the geometric means at the end: per
//! robot noise and over all regimes, the default, the default with the robot's accuracy stated,
//! and the solve with the true noise with and without the pairs' correlation.
//!
//! `cargo run --release -p handeye --example axxb_regimes [DRAWS]` (default 50 draws per regime).

use handeye::sim::regimes::{
    RegimeSummary, RobotNoise, compare, geometric_mean_of, geometric_mean_ratio_to_park, grid,
};

fn main() -> Result<(), handeye::Error> {
    let draws = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(50usize);
    println!(
        "| regime | draws (skipped) | default °/mm | best closed form °/mm | ÷ best | ÷ Park | known noise ÷ Park | inconsistent |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut summaries = Vec::new();
    let mut worst = (0.0f64, 0.0f64);
    // Regimes where the default refuses most draws as degenerate: a mean over a few draws.
    let mut few = Vec::new();
    for (k, regime) in grid().iter().enumerate() {
        let s = match compare(regime, draws, 1000 * k as u64) {
            Ok(s) => s,
            Err(e) => {
                println!("| {} | 0 | refused: {e} | | | | | |", regime.label());
                continue;
            }
        };
        let (br, bt) = s.ratio_to_best();
        let (pr, pt) = s.ratio_to_park().unwrap_or((f64::NAN, f64::NAN));
        let best_r = s
            .closed_forms
            .iter()
            .map(|m| m.rotation_deg)
            .fold(f64::INFINITY, f64::min);
        let best_t = s
            .closed_forms
            .iter()
            .map(|m| m.translation_mm)
            .fold(f64::INFINITY, f64::min);
        let oracle = s
            .oracle_ratio_to_park()
            .map_or(String::new(), |(r, t)| format!("{r:.2} / {t:.2}"));
        println!(
            "| {} | {} ({}) | {:.4} / {:.3} | {:.4} / {:.3} | {br:.2} / {bt:.2} | {pr:.2} / {pt:.2} | {oracle} | {} |",
            regime.label(),
            s.draws,
            s.skipped,
            s.default.rotation_deg,
            s.default.translation_mm,
            best_r,
            best_t,
            s.inconsistent
        );
        if 5 * s.draws >= draws {
            worst = (worst.0.max(br), worst.1.max(bt));
        } else {
            few.push(format!(
                "{} ({} of {draws} draws: {br:.2} / {bt:.2})",
                regime.label(),
                s.draws
            ));
        }
        summaries.push(s);
    }
    let (gr, gt) = geometric_mean_ratio_to_park(&summaries);
    println!();
    println!("{} regimes, {draws} draws each.", summaries.len());
    println!(
        "Largest ratio of the default's mean error to the best closed form's, over the regimes with at least a fifth of the draws answered: rotation {:.2}, translation {:.2} (target ≤ 1.25).",
        worst.0, worst.1
    );
    println!("Left out of it, fewer draws answered: {}.", few.join("; "));
    println!(
        "Geometric mean of the default's error over Park's: rotation {gr:.3} (target ≤ 0.95), translation {gt:.3} (target ≤ 0.8)."
    );
    println!();
    println!(
        "Geometric means over Park's, rotation / translation: the default; the default with the robot's accuracy stated (joint-angle and DH regimes; as a pairs file with `joints` and `robot_accuracy`); the solve with each pair's true noise, pairs independent; the solve with the true noise (for DH errors, their correlation across the pairs too)."
    );
    println!();
    println!("| robot noise | regimes | default | accuracy stated | true noise, pairs independent | true noise |");
    println!("|---|---|---|---|---|---|");
    let family = |s: &RegimeSummary| match s.regime.robot {
        RobotNoise::Pose { .. } => "pose",
        RobotNoise::Joints { .. } => "joints",
        RobotNoise::Dh { .. } => "DH",
    };
    for name in ["pose", "joints", "DH", "all"] {
        let part: Vec<_> = summaries
            .iter()
            .filter(|s| name == "all" || family(s) == name)
            .cloned()
            .collect();
        let cell = |ratio: fn(&RegimeSummary) -> Option<(f64, f64)>| {
            let (r, t) = geometric_mean_of(&part, ratio);
            format!("{r:.3} / {t:.3}")
        };
        println!(
            "| {} | {} | {} | {} | {} | {} |",
            name,
            part.len(),
            cell(RegimeSummary::ratio_to_park),
            cell(RegimeSummary::stated_ratio_to_park),
            cell(RegimeSummary::independent_ratio_to_park),
            cell(RegimeSummary::oracle_ratio_to_park),
        );
    }
    Ok(())
}
