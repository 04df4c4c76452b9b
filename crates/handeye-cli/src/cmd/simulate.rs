//! `handeye simulate` and `handeye demo`: a simulated cell as a project folder, and the whole
//! static calibration on it with each result's error against the ground truth.

use std::path::PathBuf;

use handeye::Error;
use handeye::sim::{
    CellSpec, DEFAULT_SEED, GROUND_TRUTH_FILE, PROJECT_FILE, Preset, TruthReport, Views, build, compare_with_truth,
    simulate, write_project_with,
};
use serde_json::json;

use crate::cmd::run::{execute, summary_text, timings_text};
use crate::output;

#[derive(clap::Args)]
pub struct Args {
    /// The folder to write (created; must be new or empty).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// The seed: the same seed gives the same files.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    seed: u64,
    /// The cell: `paper` (the paper's setup).
    #[arg(long, default_value = "paper")]
    preset: String,
    /// Write a corner file (`corners.json`: the exact corners plus Gaussian noise of this σ per
    /// coordinate, px) instead of rendering images; the project then reads the corners from it.
    #[arg(long, value_name = "PX")]
    corners: Option<f64>,
    /// Print a JSON document on stdout.
    #[arg(long)]
    json: bool,
}

pub fn run_simulate(args: &Args) -> Result<(), Error> {
    let preset: Preset = args.preset.parse()?;
    let started = std::time::Instant::now();
    let views = match args.corners {
        None => Views::Rendered,
        Some(sigma_px) if sigma_px.is_finite() && sigma_px >= 0.0 => Views::Corners { sigma_px },
        Some(other) => {
            return Err(
                handeye::InputError::new(format!("the corner noise must be a finite σ ≥ 0 px, got {other}"))
                    .item("--corners")
                    .into(),
            );
        }
    };
    let cell = build(&CellSpec::preset(preset)?, args.seed)?;
    let w = write_project_with(&cell, &args.out, views)?;
    let seconds = started.elapsed().as_secs_f64();
    if args.json {
        let doc = json!({"directory": args.out.display().to_string(), "project": w.project.display().to_string(),
            "ground_truth": w.ground_truth.display().to_string(), "files": w.files, "seconds": seconds,
            "render_seconds": w.render_seconds});
        print!("{}", output::json_text(&doc));
    } else {
        println!(
            "simulated `{}` cell (seed {}) in {}: {} files, {:.2} s ({:.2} s rendering)",
            preset.name(),
            args.seed,
            args.out.display(),
            w.files.len(),
            seconds,
            w.render_seconds
        );
        println!("  project file   {}", w.project.display());
        println!("  ground truth   {}", w.ground_truth.display());
        println!("next: handeye run {}", w.project.display());
    }
    Ok(())
}

#[derive(clap::Args)]
pub struct DemoArgs {
    /// The folder for the simulated cell (new or empty); default: a fresh folder in the system's
    /// temporary directory.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// The seed of the simulated cell.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    seed: u64,
    /// Print one JSON document on stdout: the folder, results.json and the errors.
    #[arg(long)]
    json: bool,
    /// Print the wall time of every stage.
    #[arg(long)]
    timings: bool,
}

fn fresh_folder(seed: u64) -> PathBuf {
    let base = std::env::temp_dir();
    let mut k = 0u32;
    loop {
        let name = if k == 0 {
            format!("handeye-demo-seed{seed}-{}", std::process::id())
        } else {
            format!("handeye-demo-seed{seed}-{}-{k}", std::process::id())
        };
        let p = base.join(name);
        if !p.exists() {
            return p;
        }
        k += 1;
    }
}

fn truth_text(t: &TruthReport) -> String {
    let mut s = "\nerrors against the ground truth (rotation, translation)\n".to_string();
    let row = |e: &handeye::sim::TruthError| {
        format!(
            "  {:<40} {:>9.4}°  {:>8.4} mm\n",
            e.what, e.rotation_deg, e.translation_mm
        )
    };
    s += &row(&t.static_result);
    for e in &t.hand_eye {
        s += &row(e);
    }
    s += "  intermediate\n";
    for e in &t.intermediate {
        s += &format!("  {}", row(e));
    }
    s += "  intrinsics (estimate − truth)          ";
    s += &t
        .intrinsics
        .iter()
        .map(|(k, v)| format!("{k} {v:+.3} px"))
        .collect::<Vec<_>>()
        .join(", ");
    s.push('\n');
    s
}

fn truth_json(t: &TruthReport) -> serde_json::Value {
    let e = |e: &handeye::sim::TruthError| json!({"what": e.what, "rotation_deg": e.rotation_deg, "translation_mm": e.translation_mm});
    json!({
        "static": e(&t.static_result),
        "hand_eye": t.hand_eye.iter().map(e).collect::<Vec<_>>(),
        "intermediate": t.intermediate.iter().map(e).collect::<Vec<_>>(),
        "intrinsics_px": t.intrinsics.iter().map(|(k, v)| (k.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
    })
}

pub fn run_demo(args: &DemoArgs) -> Result<(), Error> {
    let dir = args.out.clone().unwrap_or_else(|| fresh_folder(args.seed));
    let started = std::time::Instant::now();
    let written = simulate(Preset::Paper, args.seed, &dir)?;
    let simulate_seconds = started.elapsed().as_secs_f64();
    if !args.json {
        println!(
            "simulated the paper's cell (seed {}) in {}: {} files",
            args.seed,
            dir.display(),
            written.files.len()
        );
        println!(
            "  the same as: handeye simulate --seed {} --out {}",
            args.seed,
            dir.display()
        );
        println!("  then:        handeye run {}\n", dir.join(PROJECT_FILE).display());
    }
    let o = execute(&written.project, None, false)?;
    let truth = compare_with_truth(&o.result, &dir.join(GROUND_TRUTH_FILE))?;
    let total = started.elapsed().as_secs_f64();
    if args.json {
        let doc = json!({
            "directory": dir.display().to_string(),
            "results": o.document,
            "errors_against_truth": truth_json(&truth),
        });
        print!("{}", output::json_text(&doc));
        for w in &o.result.warnings {
            eprintln!("warning: {w}");
        }
        return Ok(());
    }
    for w in &o.result.warnings {
        eprintln!("warning: {w}");
    }
    print!("{}", summary_text(&o.result));
    print!("{}", truth_text(&truth));
    println!(
        "\nresults: {}\n         {}\nground truth: {}",
        o.results_file.display(),
        o.transform_file.display(),
        dir.join(GROUND_TRUTH_FILE).display()
    );
    if args.timings {
        println!(
            "\nsimulate (render {:.3} s)  {:.3} s",
            written.render_seconds, simulate_seconds
        );
        print!("{}", timings_text(&o.timings));
        println!("  {:<16} {:>8.3} s", "demo, all", total);
    }
    Ok(())
}
