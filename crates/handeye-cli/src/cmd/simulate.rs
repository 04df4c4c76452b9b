//! `handeye simulate` and `handeye demo`: a simulated cell as a project folder, and the whole
//! static calibration on it with each result's error against the ground truth.

use std::path::PathBuf;

use handeye::Error;
use std::io::IsTerminal;

use handeye::io::checked_value;
use handeye::plan::{RehearsalOptions, RehearsalOut, read_plan, rehearse};
use handeye::sim::monte_carlo::{MonteCarloOptions, MonteCarloReport, RENDERED_CORNER_SIGMA_PX, monte_carlo};
use handeye::sim::output::{MonteCarloOut, SimulatedOut, views_text};
use handeye::sim::{
    CellSpec, DEFAULT_SEED, GROUND_TRUTH_FILE, PROJECT_FILE, Preset, TruthReport, Views, build, compare_with_truth,
    simulate, write_project_with,
};
use indicatif::{ProgressBar, ProgressStyle};

use crate::cmd::run::{Settings, execute, summary_text, timings_text};
use crate::output;

#[derive(clap::Args)]
pub struct Args {
    /// The folder to write (created; must be new or empty). Not with --trials.
    #[arg(
        long,
        value_name = "DIR",
        required_unless_present = "trials",
        conflicts_with = "trials"
    )]
    out: Option<PathBuf>,
    /// Rehearse a plan: the plan.json (or pairs.json) of `handeye plan --out`, simulated at its
    /// stations with its guesses as the truth; writes pairs.json (for `handeye axxb`), the
    /// images and ground_truth.json into --out. With --corners no image is rendered.
    #[arg(long, value_name = "FILE", conflicts_with = "trials")]
    plan: Option<PathBuf>,
    /// Run a Monte Carlo study of this many seeded cells (seeds S, S+1, …) through the whole
    /// pipeline instead of writing one folder: errors against the truth per setting.
    #[arg(long, value_name = "N")]
    trials: Option<usize>,
    /// With --trials: the station counts of the AX=XB settings (default 3,10,30).
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    stations: Option<Vec<usize>>,
    /// With --trials: render and detect every image (seconds per trial) instead of corner files
    /// with the rendered images' corner noise (milliseconds per trial).
    #[arg(long, conflicts_with = "corners")]
    render: bool,
    /// The seed: the same seed gives the same files.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    seed: u64,
    /// The cell: `paper` (the paper's setup) or `fisheye` (the same cell through a fisheye lens
    /// with a field of view over 160°, 1280 × 960).
    #[arg(long, default_value = "paper")]
    preset: String,
    /// The printed board instead of the preset's (e.g. charuco:9x7:30mm:22mm:DICT_5X5_100: a
    /// ChArUco board of the paper board's size, rendered with its markers).
    #[arg(long, value_name = "SPEC", conflicts_with_all = ["trials", "plan"])]
    board: Option<handeye::board::BoardSpec>,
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
    if let Some(trials) = args.trials {
        return run_trials(args, preset, trials);
    }
    for (given, flag) in [(args.render, "--render"), (args.stations.is_some(), "--stations")] {
        if given {
            return Err(
                handeye::InputError::new(format!("{flag} applies only to a Monte Carlo study"))
                    .item(flag)
                    .help("add --trials N, or leave the flag out")
                    .into(),
            );
        }
    }
    let Some(out) = &args.out else {
        return Err(handeye::InputError::new("no folder given")
            .item("--out")
            .help("give --out DIR, or --trials N")
            .into());
    };
    let views = match corner_sigma(args.corners)? {
        None => Views::Rendered,
        Some(sigma_px) => Views::Corners { sigma_px },
    };
    if let Some(plan) = &args.plan {
        return run_rehearsal(args, plan, out, views);
    }
    let mut spec = CellSpec::preset(preset)?;
    if let Some(board) = &args.board {
        spec = spec.with_board(*board);
    }
    let cell = build(&spec, args.seed)?;
    let w = write_project_with(&cell, out, views)?;
    let seconds = started.elapsed().as_secs_f64();
    let json = checked_value(&SimulatedOut::new(out, &w, seconds))?;
    if args.json {
        print!("{}", output::json_text(&json));
    } else {
        println!(
            "simulated `{}` cell (seed {}) in {}: {} files, {:.2} s ({:.2} s rendering)",
            preset.name(),
            args.seed,
            out.display(),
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

fn run_rehearsal(args: &Args, plan: &std::path::Path, out: &std::path::Path, views: Views) -> Result<(), Error> {
    let plan = read_plan(plan)?;
    let options = RehearsalOptions { seed: args.seed, views };
    let r = rehearse(&plan, out, &options)?;
    let doc = RehearsalOut::new(&plan, out, &r);
    if args.json {
        print!("{}", output::json_of(&doc));
    } else {
        println!(
            "rehearsed {} ({} stations, seed {}) in {}: {} files",
            doc.plan,
            doc.stations,
            args.seed,
            doc.directory,
            doc.files.len()
        );
        println!("  pose pairs     {}", doc.pairs);
        println!("  ground truth   {}", doc.ground_truth);
        println!("next: handeye axxb --pairs {}", doc.pairs);
    }
    Ok(())
}

/// σ per coordinate of a corner file's noise, checked.
fn corner_sigma(value: Option<f64>) -> Result<Option<f64>, Error> {
    match value {
        Some(s) if !(s.is_finite() && s >= 0.0) => Err(handeye::InputError::new(format!(
            "the corner noise must be a finite σ ≥ 0 px, got {s}"
        ))
        .item("--corners")
        .into()),
        other => Ok(other),
    }
}

fn run_trials(args: &Args, preset: Preset, trials: usize) -> Result<(), Error> {
    let views = if args.render {
        Views::Rendered
    } else {
        Views::Corners {
            sigma_px: corner_sigma(args.corners)?.unwrap_or(RENDERED_CORNER_SIGMA_PX),
        }
    };
    let options = MonteCarloOptions {
        preset,
        trials,
        seed: args.seed,
        views,
        stations: args.stations.clone().unwrap_or_else(|| vec![3, 10, 30]),
        scratch: None,
    };
    let bar = if std::io::stderr().is_terminal() {
        let b = ProgressBar::new(trials as u64);
        b.set_style(
            ProgressStyle::with_template("{bar:30} {pos}/{len} trials {elapsed}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b
    } else {
        ProgressBar::hidden()
    };
    let started = std::time::Instant::now();
    let report = monte_carlo(&options, &|_| bar.inc(1))?;
    bar.finish_and_clear();
    let seconds = started.elapsed().as_secs_f64();
    // Checked finite whichever way it is printed.
    let json = checked_value(&MonteCarloOut::new(&report, seconds))?;
    if args.json {
        print!("{}", output::json_text(&json));
    } else {
        print!("{}", monte_carlo_text(&report, seconds));
    }
    Ok(())
}

fn monte_carlo_text(r: &MonteCarloReport, seconds: f64) -> String {
    let mut s = format!(
        "Monte Carlo, `{}` cell: {} trials (seeds {}–{}), {}; {:.1} s\n\
         errors of flange_from_camera against the truth\n\
         {:<26} {:>9} {:>19} {:>19}   {:<28} {}\n",
        r.options.preset.name(),
        r.options.trials,
        r.options.seed,
        r.options.seed + r.options.trials as u64 - 1,
        views_text(r.options.views),
        seconds,
        "setting",
        "solved",
        "rotation ° med/p95",
        "translation mm",
        "RMS per axis (°; mm)",
        "predicted σ (°; mm)"
    );
    let v3 = |v: [f64; 3], p: usize| format!("{:.p$}/{:.p$}/{:.p$}", v[0], v[1], v[2]);
    for x in &r.settings {
        let predicted = match (x.predicted_sigma_rotation_deg, x.predicted_sigma_translation_mm) {
            (Some(a), Some(b)) => format!("{}; {}", v3(a, 3), v3(b, 2)),
            _ => "—".into(),
        };
        let solved = format!("{}/{}", x.solved, x.solved + x.refused);
        if x.solved == 0 {
            s += &format!("{:<26} {:>9} {:>19} {:>19}   {:<28} —\n", x.name, solved, "—", "—", "—");
        } else {
            s += &format!(
                "{:<26} {:>9} {:>9.3} {:>9.3} {:>9.3} {:>9.3}   {:<28} {}\n",
                x.name,
                solved,
                x.rotation_deg.median,
                x.rotation_deg.p95,
                x.translation_mm.median,
                x.translation_mm.p95,
                format!(
                    "{}; {}",
                    v3(x.empirical_sigma_rotation_deg, 3),
                    v3(x.empirical_sigma_translation_mm, 2)
                ),
                predicted
            );
        }
        if let Some(why) = &x.refusal {
            s += &format!("  {} refused, e.g.: {why}\n", x.refused);
        }
    }
    for f in &r.failed {
        s += &format!(
            "trial with seed {} ({} configurations) failed: {}\n",
            f.seed, f.configurations, f.reason
        );
    }
    s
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
    /// Also write the report (one self-contained HTML page; see `handeye report`).
    #[arg(long, value_name = "FILE")]
    report: Option<PathBuf>,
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
    let o = execute(
        &written.project,
        &Settings {
            report: args.report.as_deref(),
            ..Settings::default()
        },
    )?;
    let truth = compare_with_truth(&o.result, &dir.join(GROUND_TRUTH_FILE))?;
    let total = started.elapsed().as_secs_f64();
    if args.json {
        let doc = handeye::sim::DemoOut {
            directory: dir.display().to_string(),
            results: o.document.clone(),
            errors_against_truth: (&truth).into(),
        };
        print!("{}", output::json_of(&doc));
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
    if let Some(r) = &args.report {
        println!("report:  {}", r.display());
    }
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
