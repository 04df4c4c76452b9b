//! `handeye axxb` and `handeye axyb`: hand-eye calibration from robot motions.

use std::path::{Path, PathBuf};

use handeye::Error;
use handeye::InputError;
use handeye::board::BoardSpec;
use handeye::camera::read_camera_file;
use handeye::io::{LengthUnit, checked_value};
use handeye::motion::crossval::{Equation, PairsCrossValidationOptions, PairsCrossValidationOut, cross_validate_pairs};
use handeye::motion::output::{MotionCalibrationOut, PairImage};
use handeye::motion::reprojection::{ReprojectionSolution, RobotPoses};
use handeye::motion::views::{PairCorners, corner_views};
use handeye::motion::{
    AxxbMethod, AxybMethod, CalibrateOptions, MotionCalibration, PoseSet, ReprojectionInput, Selection, SelectionKind,
    StreamOptions, Streams, calibrate_axxb, calibrate_axyb, calibrate_streams, read_pose_stream,
};

use crate::cmd::images::{self, DetectArgs};
use crate::cmd::pairs::{
    CrossValidateArgs, PairArgs, cross_validate_flag, flags, print_consistency, print_rejection, print_report,
    print_residuals, with_flags,
};
use crate::inputs::Context;
use crate::output;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pairs: PairArgs,
    /// nonlinear (default: the joint refinement, with a covariance), tsai, park, horaud, andreff,
    /// daniilidis, reprojection (corners of the pairs' images, from nonlinear's result; needs
    /// --board and --camera), or all (every method, with reprojection where the pairs file names
    /// images and --board and --camera are given; the result is the last method's:
    /// reprojection's, else nonlinear's).
    #[arg(long, default_value = "nonlinear")]
    method: String,
    #[command(flatten)]
    reprojection: ReprojectionArgs,
    /// The camera's translations are in an unknown unit (monocular SfM, SLAM): estimate their
    /// scale s (metric = s × given) with X, reported with its σ. Not with reprojection.
    #[arg(long)]
    estimate_scale: bool,
    #[command(flatten)]
    cross_validation: CrossValidateArgs,
    #[command(flatten)]
    streams: StreamArgs,
    /// Print one JSON document on stdout instead of text.
    #[arg(long)]
    json: bool,
    /// Also write X to this transform file.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
}

#[derive(clap::Args)]
pub struct AxybArgs {
    #[command(flatten)]
    pairs: PairArgs,
    /// nonlinear (default), shah, li, reprojection (as for axxb), or all (every method; with
    /// reprojection as for axxb; the result is the last method's).
    #[arg(long, default_value = "nonlinear")]
    method: String,
    #[command(flatten)]
    reprojection: ReprojectionArgs,
    #[command(flatten)]
    cross_validation: CrossValidateArgs,
    /// Print one JSON document on stdout instead of text.
    #[arg(long)]
    json: bool,
    /// Also write X to this transform file.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
}

/// Two streams with their own clocks instead of --pairs.
#[derive(clap::Args)]
pub struct StreamArgs {
    /// The robot's poses (base_from_flange) stamped on its clock: a pose-stream file (CSV, JSON
    /// or YAML; docs/formats.md). With --camera-stream and --setup, instead of --pairs.
    #[arg(
        long,
        value_name = "FILE",
        requires = "camera_stream",
        requires = "setup",
        conflicts_with = "pairs"
    )]
    robot_stream: Option<PathBuf>,
    /// The camera's poses (camera_from_target) stamped on its own clock (same format).
    #[arg(long, value_name = "FILE", requires = "robot_stream")]
    camera_stream: Option<PathBuf>,
    /// The largest clock offset searched between the streams, seconds.
    #[arg(long, value_name = "S", default_value_t = 0.5, requires = "robot_stream")]
    max_clock_offset: f64,
    /// The clock offset when it is known (camera time + offset = robot time), seconds: not estimated.
    #[arg(long, value_name = "S", requires = "robot_stream")]
    clock_offset: Option<f64>,
}

/// The inputs of the reprojection method.
#[derive(clap::Args)]
pub struct ReprojectionArgs {
    /// The board seen in the pairs' images (reprojection): chessboard:COLSxROWS:SQUARE (inner
    /// corners, square side in mm or with a unit) or charuco:COLSxROWS:SQUARE:MARKER:DICT
    /// (squares, as OpenCV's CharucoBoard).
    #[arg(long, value_name = "SPEC")]
    board: Option<BoardSpec>,
    /// The camera's intrinsics (reprojection; held fixed): OpenCV YAML, ROS camera_info YAML,
    /// JSON (as `handeye intrinsics` writes) or ViSP XML.
    #[arg(long, value_name = "CAMERA_FILE")]
    camera: Option<PathBuf>,
    /// How the reprojection method treats the robot poses: `test` (default: exact if the images
    /// allow it, else each flange pose corrected with σ estimated from the data), `exact`, or
    /// `DEG,MM` (corrected with these prior σ: rotation in degrees, translation in mm).
    #[arg(long, value_name = "test|exact|DEG,MM", default_value = "test", value_parser = parse_robot_poses)]
    robot_poses: RobotPoses,
}

/// `--robot-poses`: `test`, `exact` or `DEG,MM` (both σ finite and positive).
fn parse_robot_poses(text: &str) -> Result<RobotPoses, String> {
    let t = text.trim();
    match t {
        "test" => return Ok(RobotPoses::Test),
        "exact" => return Ok(RobotPoses::Exact),
        _ => {}
    }
    let usage = || format!("`{t}`: give test, exact, or two prior σ `DEG,MM` (e.g. 0.05,0.5)");
    let (r, m) = t.split_once(',').ok_or_else(usage)?;
    let (r, m): (f64, f64) = (
        r.trim().parse().map_err(|_| usage())?,
        m.trim().parse().map_err(|_| usage())?,
    );
    if !(r.is_finite() && m.is_finite() && r > 0.0 && m > 0.0) {
        return Err(format!("`{t}`: both σ must be finite and positive"));
    }
    Ok(RobotPoses::Noisy(r.to_radians(), m))
}

pub fn run_axxb(args: &Args, ctx: &Context) -> Result<(), Error> {
    let selection = Selection::<AxxbMethod>::parse(&args.method, "nonlinear, tsai, park, horaud, andreff, daniilidis")?;
    let r = Run {
        pairs: &args.pairs,
        reprojection: &args.reprojection,
        json: args.json,
        out: args.out.as_ref(),
        selection: selection.kind(),
        kind: "AX=XB",
        estimate_scale: args.estimate_scale,
        cross_validate: args.cross_validation.cross_validate,
        equation: Equation::Axxb,
    };
    if args.streams.robot_stream.is_some() {
        if r.cross_validate.is_some() {
            return Err(
                InputError::new("--cross-validate is for pose pairs, not for two streams")
                    .help("leave out --cross-validate with --robot-stream")
                    .into(),
            );
        }
        return run_streams(&r, &args.streams, selection, ctx);
    }
    run(&r, ctx, |set, options, input| {
        calibrate_axxb(set, selection, options, input)
    })
}

pub fn run_axyb(args: &AxybArgs, ctx: &Context) -> Result<(), Error> {
    let selection = Selection::<AxybMethod>::parse(&args.method, "nonlinear, shah, li")?;
    let r = Run {
        pairs: &args.pairs,
        reprojection: &args.reprojection,
        json: args.json,
        out: args.out.as_ref(),
        selection: selection.kind(),
        kind: "AX=YB",
        estimate_scale: false,
        cross_validate: args.cross_validation.cross_validate,
        equation: Equation::Axyb,
    };
    run(&r, ctx, |set, options, input| {
        calibrate_axyb(set, selection, options, input)
    })
}

/// `axxb --robot-stream --camera-stream`: read both streams, make the one library call, render.
fn run_streams(r: &Run, sa: &StreamArgs, selection: Selection<AxxbMethod>, ctx: &Context) -> Result<(), Error> {
    let (Some(robot_path), Some(camera_path), Some(setup)) = (&sa.robot_stream, &sa.camera_stream, r.pairs.setup)
    else {
        return Err(InputError::new("two streams need --robot-stream, --camera-stream and --setup").into());
    };
    let robot = read_pose_stream(robot_path, &ctx.read)?;
    let camera = read_pose_stream(camera_path, &ctx.read)?;
    let unit = r.pairs.units.unwrap_or(robot.unit);
    let options = CalibrateOptions {
        estimate_scale: r.estimate_scale,
        ..r.pairs.calibrate_options()?
    };
    let stream_options = StreamOptions {
        max_offset_s: sa.max_clock_offset,
        known_offset_s: sa.clock_offset,
    };
    let streams = Streams {
        robot: &robot,
        camera: &camera,
        setup,
        unit,
    };
    let cal = calibrate_streams(streams, selection, &options, &stream_options).map_err(with_flags)?;
    render(r, &cal.inliers, &cal, &[], unit, &[robot_path, camera_path], None)
}

struct Run<'a> {
    pairs: &'a PairArgs,
    reprojection: &'a ReprojectionArgs,
    json: bool,
    out: Option<&'a PathBuf>,
    selection: SelectionKind,
    kind: &'a str,
    estimate_scale: bool,
    cross_validate: Option<usize>,
    equation: Equation,
}

/// The reprojection method's inputs and the corners' provenance, for the output.
struct CornerInputs {
    input: ReprojectionInput,
    corners: Vec<PairCorners>,
}

/// Read the camera and the corners when the selection includes reprojection; `None` when it
/// does not. `--method reprojection` without its inputs is an error listing what is missing.
fn corner_inputs(r: &Run, file: &handeye::motion::PoseSetFile) -> Result<Option<CornerInputs>, Error> {
    let ra = r.reprojection;
    let has_images = !file.views.is_empty();
    match r.selection {
        SelectionKind::One => {
            if ra.board.is_some() || ra.camera.is_some() {
                eprintln!("note: --board and --camera are used only by --method reprojection (or all)");
            }
            return Ok(None);
        }
        SelectionKind::All if !(has_images && ra.board.is_some() && ra.camera.is_some()) => {
            if has_images || ra.board.is_some() || ra.camera.is_some() {
                eprintln!(
                    "note: reprojection is left out of --method all: it needs images named in the pairs file, --board and --camera"
                );
            }
            return Ok(None);
        }
        _ => {}
    }
    let mut missing = Vec::new();
    if !has_images {
        missing.push("the images of the pairs (the pairs file names none: give each pair an \"image\", and optionally a top-level \"corners\" file)");
    }
    if ra.board.is_none() {
        missing.push("the board (--board chessboard:COLSxROWS:SQUARE or charuco:COLSxROWS:SQUARE:MARKER:DICT)");
    }
    if ra.camera.is_none() {
        missing.push("the camera's intrinsics (--camera CAMERA_FILE)");
    }
    let (Some(board), Some(camera_path), true) = (&ra.board, &ra.camera, has_images) else {
        return Err(
            InputError::new(format!("--method reprojection needs:\n  {}", missing.join("\n  ")))
                .file(&file.path)
                .help("the pairs file's format is in docs/formats.md (section Pose-pairs files)")
                .into(),
        );
    };
    let camera = read_camera_file(camera_path)?.camera;
    let detect = |paths: &[PathBuf]| {
        // Duplicates are refused by the pairs file reader; detect_all refuses only empty lists.
        images::detect_all(
            paths,
            board,
            &DetectArgs {
                allow_partial: false,
                no_refine: false,
                min_corners: handeye::board::detect::DEFAULT_MIN_CORNERS,
            },
        )
        .unwrap_or_default()
    };
    let corners = corner_views(&file.set, &file.views, &file.path, board, &camera, &detect)?;
    warn_ambiguous(board, &corners);
    let views = corners.iter().map(|c| (c.id.clone(), c.view.clone())).collect();
    Ok(Some(CornerInputs {
        input: ReprojectionInput {
            camera,
            views,
            robot_poses: ra.robot_poses,
        },
        corners,
    }))
}

fn warn_ambiguous(board: &BoardSpec, corners: &[PairCorners]) {
    let ambiguous: Vec<String> = corners
        .iter()
        .filter(|c| c.ambiguous)
        .map(|c| c.image.display().to_string())
        .collect();
    if !ambiguous.is_empty() {
        eprintln!(
            "warning: {board} looks the same after a half turn, so corner (0, 0) of {} image(s) was chosen from the image, \
             not from the board ({}): the reprojection method needs the same physical corner in every image",
            ambiguous.len(),
            ambiguous.join(", ")
        );
    }
}

/// Read, make the one library call, check the document, write `--out`, render.
fn run(
    r: &Run,
    ctx: &Context,
    calibrate: impl Fn(
        &PoseSet,
        &handeye::motion::CalibrateOptions,
        Option<&ReprojectionInput>,
    ) -> Result<MotionCalibration, Error>,
) -> Result<(), Error> {
    let pa = r.pairs;
    let options = CalibrateOptions {
        estimate_scale: r.estimate_scale,
        ..pa.calibrate_options()?
    };
    let file = pa.load_file(ctx)?;
    // Every input is read (and every image detected) before anything is solved or written.
    let inputs = corner_inputs(r, &file)?;
    let set = file.set;
    let unit = pa.units.unwrap_or(set.unit);
    let cal = calibrate(&set, &options, inputs.as_ref().map(|i| &i.input)).map_err(with_flags)?;
    let cv = r
        .cross_validate
        .map(|halvings| {
            let cv = PairsCrossValidationOptions {
                halvings,
                ..PairsCrossValidationOptions::default()
            };
            cross_validate_pairs(&set, r.equation, &options, &cv, unit)
        })
        .transpose()
        .map_err(|e| with_flags(cross_validate_flag(e)))?;
    let corners = inputs.as_ref().map(|i| i.corners.as_slice()).unwrap_or_default();
    let mut read = vec![file.path.as_path()];
    read.extend(r.reprojection.camera.as_deref());
    render(r, &set, &cal, corners, unit, &read, cv)
}

/// Check the document, write `--out`, print the text or the JSON.
/// `read`: the command's input files, which `--out` must not replace.
fn render(
    r: &Run,
    set: &PoseSet,
    cal: &MotionCalibration,
    corners: &[PairCorners],
    unit: LengthUnit,
    read: &[&Path],
    cross_validation: Option<PairsCrossValidationOut>,
) -> Result<(), Error> {
    // The whole document is checked finite before anything is written or printed.
    let mut doc = MotionCalibrationOut::new(set, cal, r.selection == SelectionKind::All, &pair_images(corners), unit)?;
    doc.cross_validation = cross_validation;
    doc.map_messages(&flags);
    let json = checked_value(&doc)?;
    if let Some(path) = r.out {
        let (p, ch) = set.setup.x_frames();
        output::write_transform(path, p, ch, &cal.solution.x, unit, read)?;
        eprintln!("wrote {} to {}", set.setup.x_name(), path.display());
    }
    if r.json {
        print!("{}", output::json_text(&json));
    } else {
        print_calibration(r, set, cal, corners, unit);
        if let Some(cv) = &doc.cross_validation {
            print_cross_validation(cv);
        }
    }
    Ok(())
}

/// Where each pair's corners came from, for the document.
fn pair_images(corners: &[PairCorners]) -> Vec<PairImage> {
    corners
        .iter()
        .map(|c| PairImage {
            id: c.id.clone(),
            image: c.image.display().to_string(),
            from_corner_file: c.from_corner_file,
        })
        .collect()
}

/// The text output of `axxb`/`axyb`.
fn print_calibration(r: &Run, set: &PoseSet, cal: &MotionCalibration, corners: &[PairCorners], unit: LengthUnit) {
    let (solution, name) = (&cal.solution, &cal.result_method);
    let (x, c) = (solution.x, &solution.consistency);
    print_report(&cal.report);
    if let Some(s) = &cal.scale {
        println!(
            "scale of the camera's translations: s = {:.6} ± {:.6} (1σ): metric = s × the given translations \
             (the checks ran on the scaled translations)",
            s.value, s.std
        );
    }
    if let Some(d) = &cal.clock_offset_s {
        println!(
            "clock offset: {:.3} ± {:.3} ms (1σ) added to the camera's times puts them on the robot's clock; \
             {} camera frames paired",
            1e3 * d.value,
            1e3 * d.std,
            cal.inliers.pairs.len() + cal.rejected.len()
        );
    }
    print_rejection(cal, unit);
    print_consistency(&cal.test, unit);
    println!();
    print!(
        "{}",
        output::transform_text(&format!("{} by {} ({name})", set.setup.x_name(), r.kind), &x, unit)
    );
    if let Some(cov) = &solution.covariance {
        print!("{}", output::frame_sigmas_text(cov, &x, unit));
    }
    print!("{}", output::transform_text(&set.setup.y_name(), &c.y, unit));
    println!("\nresiduals of each pair against {}:", set.setup.y_name());
    print_residuals(c, unit);
    if let Some(rp) = &cal.reprojection {
        print_reprojection(rp, &cal.inliers, corners, unit);
    }
    if r.selection == SelectionKind::All {
        print_methods(cal, unit);
    }
}

fn print_methods(cal: &MotionCalibration, unit: LengthUnit) {
    println!(
        "\n  {:<12} {:>12} {:>16}",
        "method",
        "rms (deg)",
        format!("rms ({unit})")
    );
    for (n, r) in &cal.outcomes {
        match r {
            Ok(s) => println!(
                "  {n:<12} {:>12.4} {:>16.6}",
                s.consistency.rms_rotation_deg,
                s.consistency.rms_translation / unit.in_mm()
            ),
            Err(e) => println!("  {n:<12} failed: {}", with_flags(e.clone())),
        }
    }
    if let Some(d) = &cal.disagreement {
        println!(
            "  largest disagreement: {:.4}° ({} vs {}), {:.4} {unit} ({} vs {})",
            d.rotation_deg,
            d.rotation_between.0,
            d.rotation_between.1,
            d.translation / unit.in_mm(),
            d.translation_between.0,
            d.translation_between.1
        );
    }
}

fn print_reprojection(rp: &ReprojectionSolution, set: &PoseSet, corners: &[PairCorners], unit: LengthUnit) {
    let s = 1.0 / unit.in_mm();
    let d = if unit == LengthUnit::Metre { 6 } else { 4 };
    println!(
        "\nreprojection: corner RMS {:.4} px (corner noise {:.4} px from the single-view fits)",
        rp.rms_px, rp.corner_sigma_px
    );
    let test = rp
        .robot_test_with_limit()
        .map(|(d, k, t)| format!(" (test: D = {d:.1} for {k} degrees of freedom, threshold {t:.1})"))
        .unwrap_or_default();
    match rp.robot_noise {
        Some((r, t)) => println!(
            "  robot poses corrected{test}: estimated flange pose error σ {:.4}°, {:.d$} {unit}",
            r.to_degrees(),
            t * s
        ),
        None => println!("  robot poses taken as exact{test}"),
    }
    let width = set.pairs.iter().map(|p| p.id.chars().count()).max().unwrap_or(4).max(4);
    println!(
        "  {:<width$}  {:>8}  {:>15}  {:>17}  image",
        "pair",
        "rms (px)",
        "correction (°)",
        format!("correction ({unit})")
    );
    for (p, (rms, (cr, ct))) in set.pairs.iter().zip(rp.view_rms_px.iter().zip(&rp.corrections)) {
        let image = corners
            .iter()
            .find(|c| c.id == p.id)
            .map(|c| c.image.display().to_string())
            .unwrap_or_default();
        println!("  {:<width$}  {rms:>8.4}  {cr:>15.4}  {:>17.d$}  {image}", p.id, ct * s);
    }
}

/// The text of `--cross-validate`.
fn print_cross_validation(cv: &PairsCrossValidationOut) {
    println!(
        "\nsplit-half cross-validation of X's covariance, {} halvings (seed {}): z of log(X₂·X₁⁻¹)",
        cv.halvings, cv.seed
    );
    print!("{}", output::z_table(&cv.components));
    println!(
        "  halves apart (median): {:.4}°, {:.4} {}; RMS Mahalanobis z {:.2}",
        cv.median_rotation_deg,
        cv.median_translation,
        cv.units.name(),
        cv.rms_mahalanobis
    );
    println!("  {}", cv.verdict.text);
}
