//! `handeye run`: a calibration project from raw files to flange_from_camera, with a summary in
//! the paper's terms.

use std::path::{Path, PathBuf};

use handeye::Error;
use handeye::geometry::Comparison;
use handeye::io::{LengthUnit, OutputSet};
use handeye::motion::{HandEyeSolution, MotionReport};
use handeye::project::{
    Labelling, RunOptions, RunResult, RunResults, StaticResult, Timing, Verification, read_project, results, run,
};

use crate::output;

#[derive(clap::Args)]
pub struct Args {
    /// The project file (TOML; see docs/formats.md, "Project files").
    project: PathBuf,
    /// Folder for results.json and flange_from_camera.json (default: `results` beside the project file).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Leave out a configuration (or intrinsics image) that fails, and say so, instead of stopping.
    #[arg(long)]
    skip_bad: bool,
    /// Write the results even when the configurations disagree more than their predicted errors
    /// explain (the χ² consistency test fails; results.json says so), instead of exit code 1.
    #[arg(long)]
    accept_inconsistent: bool,
    /// Check the intrinsics' σ by split-half cross-validation: K random halvings of the
    /// intrinsics images (`--cross-validate` alone: 10), overriding the project's `[camera]
    /// cross_validate`; in results.json (`camera.cross_validation`) and the report.
    #[arg(long, value_name = "K", num_args = 0..=1, require_equals = true, default_missing_value = "10")]
    cross_validate: Option<usize>,
    /// Print one JSON document (results.json) on stdout instead of the summary.
    #[arg(long)]
    json: bool,
    /// Print the wall time of every stage (to stderr with --json).
    #[arg(long)]
    timings: bool,
    /// Also write the report (one self-contained HTML page; see `handeye report`).
    #[arg(long, value_name = "FILE")]
    report: Option<PathBuf>,
    /// Refuse a project that names files outside its own folder (by default a project may name
    /// any file you can read).
    #[arg(long)]
    confine: bool,
}

/// Where `execute` writes, and how it reads.
#[derive(Default)]
pub struct Settings<'a> {
    /// The folder for results.json and flange_from_camera.json (default: `results` beside the
    /// project file).
    pub out: Option<&'a Path>,
    /// Leave out what fails instead of stopping.
    pub skip_bad: bool,
    /// Return the numbers even when the configurations disagree beyond their predicted errors
    /// (flagged in results.json).
    pub accept_inconsistent: bool,
    /// Cross-validation halvings, overriding the project's.
    pub cross_validate: Option<usize>,
    /// Also write the report here.
    pub report: Option<&'a Path>,
    /// Refuse project files outside the project's folder.
    pub confine: bool,
}

/// What a run produced.
pub struct Outcome {
    pub result: RunResult,
    pub document: RunResults,
    pub results_file: PathBuf,
    pub transform_file: PathBuf,
    pub timings: Vec<Timing>,
}

/// The library's option fields, as this command's flags.
const FLAGS: [(&str, &str); 3] = [
    ("skip_bad", "--skip-bad"),
    ("accept_inconsistent", "--accept-inconsistent"),
    ("cross_validate", "--cross-validate"),
];

/// The library's option fields in `e`, message and item, as this command's flags.
fn flag_names(e: Error) -> Error {
    match e.with_option_names(&FLAGS) {
        Error::Input(mut ie) if ie.item.as_deref() == Some("cross_validate") => {
            ie.item = Some("--cross-validate".into());
            Error::Input(ie)
        }
        other => other,
    }
}

/// Read the project, run it, write results.json and flange_from_camera.json into `out` (and the
/// report to `report`), all together or none: every output is checked before the first is
/// written, and none may be an input of the project.
pub fn execute(project: &Path, settings: &Settings) -> Result<Outcome, Error> {
    let Settings {
        out,
        skip_bad,
        accept_inconsistent,
        cross_validate,
        report,
        confine,
    } = *settings;
    let read_start = std::time::Instant::now();
    let p = read_project(project)?;
    if confine {
        crate::inputs::confine(&p)?;
    }
    crate::inputs::check_distinct_images(&p)?;
    let read_seconds = read_start.elapsed().as_secs_f64();
    let dir = match out {
        Some(d) => d.to_path_buf(),
        None => p.dir.join("results"),
    };
    let results_file = dir.join("results.json");
    let transform_file = dir.join("flange_from_camera.json");
    let mut outputs = OutputSet::new();
    outputs.folder(&dir);
    for input in p.input_files() {
        outputs.protect(input);
    }
    // Checked before the computation, so that a wrong output path costs no run.
    outputs.add(&results_file, Vec::new());
    outputs.add(&transform_file, Vec::new());
    if let Some(r) = report {
        outputs.add(r, Vec::new());
    }
    outputs.check()?;
    let options = RunOptions {
        skip_bad,
        accept_inconsistent,
        cross_validate,
    };
    let result = run(&p, &options).map_err(flag_names)?;
    let write_start = std::time::Instant::now();
    let document = results(&result)?;
    let mut outputs = OutputSet::new();
    outputs.folder(&dir);
    for input in p.input_files() {
        outputs.protect(input);
    }
    outputs.add(&results_file, output::json_of(&document));
    let transform = handeye::io::transform_to_json(
        Some("flange"),
        Some("camera"),
        &result.static_result.mean.mean,
        LengthUnit::Millimetre,
    )?;
    outputs.add(&transform_file, output::json_text(&transform));
    if let Some(r) = report {
        outputs.add(r, crate::cmd::report::report_text(&document, result.project.parent())?);
    }
    outputs.commit()?;
    let mut timings = vec![Timing {
        stage: "read project",
        seconds: read_seconds,
    }];
    timings.extend(result.timings.iter().cloned());
    timings.push(Timing {
        stage: "write results",
        seconds: write_start.elapsed().as_secs_f64(),
    });
    Ok(Outcome {
        result,
        document,
        results_file,
        transform_file,
        timings,
    })
}

pub fn run_command(args: &Args) -> Result<(), Error> {
    let o = execute(
        &args.project,
        &Settings {
            out: args.out.as_deref(),
            skip_bad: args.skip_bad,
            accept_inconsistent: args.accept_inconsistent,
            cross_validate: args.cross_validate,
            report: args.report.as_deref(),
            confine: args.confine,
        },
    )?;
    for w in &o.result.warnings {
        eprintln!("warning: {w}");
    }
    if args.json {
        print!("{}", output::json_of(&o.document));
        if args.timings {
            eprint!("{}", timings_text(&o.timings));
        }
        return Ok(());
    }
    print!("{}", summary_text(&o.result));
    println!(
        "\nresults: {}\n         {}",
        o.results_file.display(),
        o.transform_file.display()
    );
    if let Some(r) = &args.report {
        println!("report:  {}", r.display());
    }
    if args.timings {
        print!("\n{}", timings_text(&o.timings));
    }
    Ok(())
}

pub fn timings_text(timings: &[Timing]) -> String {
    let mut s = "wall time per stage\n".to_string();
    let mut total = 0.0;
    for t in timings {
        s += &format!("  {:<16} {:>8.3} s\n", t.stage, t.seconds);
        total += t.seconds;
    }
    s += &format!("  {:<16} {:>8.3} s\n", "total", total);
    s
}

fn sigma_text(c: Option<&nalgebra::Matrix6<f64>>, se3: &handeye::geometry::Se3) -> String {
    match c {
        Some(c) => {
            let (r, t) = output::frame_sigmas(c, se3);
            let (rr, rt) = handeye::uncertainty::frame_regions_95(c, se3);
            format!(
                "1σ rotation [{:.4}, {:.4}, {:.4}]°, translation [{:.3}, {:.3}, {:.3}] mm; \
                 95 % region up to {:.4}° and {:.3} mm",
                r.x.to_degrees(),
                r.y.to_degrees(),
                r.z.to_degrees(),
                t.x,
                t.y,
                t.z,
                rr.semi_axes[0].to_degrees(),
                rt.semi_axes[0]
            )
        }
        None => "no covariance".to_string(),
    }
}

/// The summary in the paper's terms.
pub fn summary_text(r: &RunResult) -> String {
    let mut s = format!(
        "project {}{}\n",
        r.project.display(),
        r.name.as_ref().map_or_else(String::new, |n| format!(" ({n})"))
    );
    s += &camera_text(r);
    s += &cross_validation_text(r);
    s += &stages_text(r);
    s += &configurations_text(r);
    s += &mean_text(r);
    s += &budget_text(&r.static_result);
    s += &labelling_text(&r.labelling);
    s += &verification_text(&r.verification);
    s += &skipped_text(r);
    s
}

/// The camera line: from images (RMS, intrinsics) or from a camera file.
fn camera_text(r: &RunResult) -> String {
    let cam = &r.camera.camera;
    match r.camera.source.as_str() {
        "images" => format!(
            "camera       {} images, RMS {:.4} px: fx {:.2}, fy {:.2}, cx {:.2}, cy {:.2}, k1 {:.4}, k2 {:.4}\n",
            r.camera.views.len(),
            r.camera.rms_px.unwrap_or(f64::NAN),
            cam.fx,
            cam.fy,
            cam.cx,
            cam.cy,
            cam.distortion[0],
            cam.distortion[1]
        ),
        _ => format!(
            "camera       from a camera file: fx {:.2}, fy {:.2}, cx {:.2}, cy {:.2}\n",
            cam.fx, cam.fy, cam.cx, cam.cy
        ),
    }
}

/// The cross-validation line: halvings, the projection difference, the verdict.
fn cross_validation_text(r: &RunResult) -> String {
    let Some(cv) = &r.camera.cross_validation else {
        return String::new();
    };
    let d = &cv.projection_difference;
    format!(
        "             split-half cross-validation, {} halvings (σ {}): projection difference median {:.3} px, max {:.3} px; {}\n",
        cv.halvings, cv.covariance, d.median_px, d.max_px, cv.verdict.text
    )
}

/// The world, board and flange lines.
fn stages_text(r: &RunResult) -> String {
    let mut s = format!(
        "world        tracker_from_world {}{}\n",
        r.world.source,
        match (r.world.residuals, r.world.face_angles) {
            (Some((rms, max)), Some(a)) => format!(
                " from three faces: rms {rms:.4} mm, max {max:.4} mm, faces {:.3}° from square",
                a.max_deviation_from_square()
            ),
            _ => String::new(),
        }
    );
    s += &format!(
        "board        {}; tracker_from_board {}\n",
        r.board,
        match (r.board_in_world.source.as_str(), r.board_in_world.residuals) {
            ("probed", Some((rms, _))) => format!("from probed board points, rms {rms:.4} mm"),
            _ => "= tracker_from_world · world_from_board (eq. 2), world_from_board given".to_string(),
        }
    );
    s += &format!(
        "flange       {}{}\n",
        r.flange.source,
        match r.flange.residuals {
            Some((rms, max)) => format!(
                " in the reference configuration: rms {rms:.4} mm, max {max:.4} mm; {} markers in the flange frame",
                r.flange.markers_in_flange.len()
            ),
            None => String::new(),
        }
    );
    s
}

/// Each configuration's estimate (paper eq. 4) and its distance from the mean.
fn configurations_text(r: &RunResult) -> String {
    let mut s = "\neach configuration (paper eq. 4: flange_from_camera = tracker_from_flange⁻¹ · tracker_from_board · camera_from_board⁻¹)\n".to_string();
    s += "  config    board RMS   markers RMS   rotvec (rad)                        translation (mm)                 from the mean\n";
    for (c, d) in r.configurations.iter().zip(&r.static_result.mean.deviations) {
        let t = c.flange_from_camera.transform.se3();
        let w = t.rotvec();
        s += &format!(
            "  {:<8} {:>7.4} px   {:>9}   [{:>9.6}, {:>9.6}, {:>9.6}]   [{:>9.3}, {:>9.3}, {:>9.3}]   {:.4}° {:.3} mm\n",
            c.name,
            c.board_pose.rms_px,
            c.marker_residuals
                .map_or("given".to_string(), |x| format!("{:.4} mm", x.0)),
            w.x,
            w.y,
            w.z,
            t.translation.x,
            t.translation.y,
            t.translation.z,
            d.rotation_deg,
            d.translation
        );
    }
    if let Some(c) = r.configurations.first() {
        s += &format!(
            "  predicted per configuration ({}): {}\n",
            c.name,
            sigma_text(
                c.flange_from_camera.covariance.as_ref(),
                c.flange_from_camera.transform.se3()
            )
        );
    }
    s
}

/// The mean, the other means beside it, the spread and the first-order uncertainty.
fn mean_text(r: &RunResult) -> String {
    let m = &r.static_result.mean;
    let mut s = "\n".to_string();
    s += &output::transform_text(
        &format!(
            "flange_from_camera: {} mean of {} configuration(s)",
            m.method,
            r.configurations.len()
        ),
        &m.mean,
        LengthUnit::Millimetre,
    );
    for (label, other) in [
        ("the paper's Rodrigues mean (eq. 13)", &r.static_result.rodrigues),
        ("geodesic mean", &r.static_result.geodesic),
    ] {
        if other.method != m.method {
            let c = handeye::geometry::compare(&m.mean, &other.mean);
            let w = other.mean.rotvec();
            s += &format!(
                "  {label:<36} rotvec [{:.6}, {:.6}, {:.6}]: {:.5}° and {:.4} mm from it\n",
                w.x, w.y, w.z, c.rotation_deg, c.translation_norm
            );
        }
    }
    s += &format!(
        "  spread of the configurations       rms {:.4}° / {:.4} mm\n",
        m.rms_rotation_deg, m.rms_translation
    );
    s += &format!(
        "  uncertainty (first order)          {}\n",
        sigma_text(r.static_result.covariance.as_ref(), &m.mean)
    );
    s
}

/// The largest error sources of the mean and what the uncertainty leaves out.
fn budget_text(st: &StaticResult) -> String {
    let mut s = String::new();
    let mean = &st.mean.mean;
    if !st.budget.contributions.is_empty() {
        s += "  largest error sources (1σ of the mean, translation per axis):\n";
        for (name, c) in st.budget.contributions.iter().take(4) {
            let (rot, t) = output::frame_sigmas(c, mean);
            s += &format!(
                "    {name:<44} [{:.3}, {:.3}, {:.3}] mm, rotation up to {:.4}°\n",
                t.x,
                t.y,
                t.z,
                rot.max().to_degrees()
            );
        }
    }
    for o in &st.budget.omitted {
        s += &format!("  not in the uncertainty (taken as exact): {o}\n");
    }
    s
}

/// The labelling check of a symmetric board.
fn labelling_text(l: &Labelling) -> String {
    match l {
        Labelling::Unambiguous => String::new(),
        Labelling::Unchecked => {
            "  labelling: symmetric board, one configuration: corner (0, 0) not checked\n".to_string()
        }
        Labelling::Consistent { spread_deg, turned_deg } => format!(
            "  labelling: the board looks the same after a half turn; every configuration labels the same corner (0, 0) \
             (estimates within {spread_deg:.3}°; turning one's labels would put it {turned_deg:.1}° off)\n"
        ),
    }
}

/// The AX=XB verification (paper eq. 15, Table II).
fn verification_text(v: &Verification) -> String {
    let mut s = "\nAX=XB verification (paper eq. 15, Table II)\n".to_string();
    match v {
        Verification::Absent(why) => s += &format!("  not run: {why}\n"),
        Verification::Refused(why) => s += &format!("  refused: {why}\n"),
        Verification::Solved {
            solution,
            report,
            comparison,
            labelling_warning,
        } => s += &solved_text(solution, report, comparison, labelling_warning.as_deref()),
    }
    s
}

/// A solved verification: the checks, the traditional result, its residuals, static − traditional.
fn solved_text(
    solution: &HandEyeSolution,
    report: &MotionReport,
    c: &Comparison,
    labelling_warning: Option<&str>,
) -> String {
    let mut s = format!(
        "  {} stations, {} motions ({} independent rotating), rotation axes spread {:.1}°; method {}\n",
        report.stations, report.motions, report.independent_rotating_motions, report.axis_spread_deg, solution.method
    );
    for w in &report.warnings {
        s += &format!("  warning: {w}\n");
    }
    let w = solution.x.rotvec();
    let t = solution.x.translation;
    s += &format!(
        "  traditional flange_from_camera     rotvec [{:.6}, {:.6}, {:.6}], translation [{:.3}, {:.3}, {:.3}] mm\n",
        w.x, w.y, w.z, t.x, t.y, t.z
    );
    s += &format!(
        "  residuals                          rms {:.4}° / {:.4} mm over {} configurations\n",
        solution.consistency.rms_rotation_deg,
        solution.consistency.rms_translation,
        solution.consistency.pairs.len()
    );
    s += &format!(
        "  static − traditional               rotation {:.4}°, translation [{:.3}, {:.3}, {:.3}] mm, distance {:.3} mm\n",
        c.rotation_deg, c.translation_diff.x, c.translation_diff.y, c.translation_diff.z, c.translation_norm
    );
    s += "  (the paper's Table II: 1.14°, [−0.48, −1.50, −0.90] mm, distance 1.81 mm)\n";
    if let Some(w) = labelling_warning {
        s += &format!("  warning: {w}\n");
    }
    s
}

/// What `--skip-bad` left out.
fn skipped_text(r: &RunResult) -> String {
    let mut s = String::new();
    if !r.skipped.is_empty() {
        s += "\nleft out (--skip-bad)\n";
        for k in &r.skipped {
            s += &format!("  {} ({}): {}\n", k.configuration, k.file, k.reason);
        }
    }
    s
}
