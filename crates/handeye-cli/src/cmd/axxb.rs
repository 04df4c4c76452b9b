//! `handeye axxb` and `handeye axyb`: hand-eye calibration from robot motions.

use std::path::PathBuf;

use handeye::Error;
use handeye::InputError;
use handeye::board::BoardSpec;
use handeye::camera::CameraModel;
use handeye::camera::read_camera_file;
use handeye::geometry::Se3;
use handeye::io::LengthUnit;
use handeye::motion::axxb::solve_axxb_unchecked;
use handeye::motion::axyb::{AxybSolution, solve_axyb_unchecked};
use handeye::motion::consensus::robust_inliers;
use handeye::motion::reprojection::{CornerView, ReprojectionSolution, RobotPoses, refine_reprojection_by_id};
use handeye::motion::views::{PairCorners, corner_views};
use handeye::motion::{
    AxxbMethod, AxxbOptions, AxybMethod, HandEyeSolution, PoseSet, check_motions, largest_disagreement,
};
use serde_json::{Map, Value, json};

use crate::cmd::images::{self, DetectArgs};
use crate::cmd::pairs::{
    PairArgs, covariance_json, print_report, print_residuals, report_json, residuals_json, xy_json,
};
use crate::inputs::Context;
use crate::output;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pairs: PairArgs,
    /// tsai, park, horaud, andreff, daniilidis, nonlinear, reprojection (corners of the pairs'
    /// images, from nonlinear's result; needs --board and --camera), or all (every method, with
    /// reprojection where the pairs file names images and --board and --camera are given; the
    /// result is the last method's: reprojection's, else nonlinear's).
    #[arg(long, default_value = "park")]
    method: String,
    #[command(flatten)]
    reprojection: ReprojectionArgs,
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
    /// shah, li, nonlinear, reprojection (as for axxb), or all (every method; with reprojection
    /// as for axxb; the result is the last method's).
    #[arg(long, default_value = "shah")]
    method: String,
    #[command(flatten)]
    reprojection: ReprojectionArgs,
    /// Print one JSON document on stdout instead of text.
    #[arg(long)]
    json: bool,
    /// Also write X to this transform file.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
}

/// The inputs of the reprojection method.
#[derive(clap::Args)]
pub struct ReprojectionArgs {
    /// The board seen in the pairs' images (reprojection): chessboard:COLSxROWS:SQUARE (inner
    /// corners, square side in mm or with a unit).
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

/// A method's outcome: its solution, or why it failed.
type Outcome = (String, Result<HandEyeSolution, Error>);

/// What `--method` asks for.
enum Selection<M> {
    One(M),
    Reprojection,
    All,
}

fn select<M: std::str::FromStr<Err = InputError>>(arg: &str, names: &str) -> Result<Selection<M>, Error> {
    let a = arg.trim();
    if a.eq_ignore_ascii_case("all") {
        Ok(Selection::All)
    } else if a.eq_ignore_ascii_case("reprojection") {
        Ok(Selection::Reprojection)
    } else {
        a.parse::<M>().map(Selection::One).map_err(|e| {
            InputError::new(e.message)
                .help(format!("use {names}, reprojection or all"))
                .into()
        })
    }
}

fn from_axyb(s: AxybSolution) -> HandEyeSolution {
    HandEyeSolution {
        method: s.method,
        x: s.x,
        consistency: s.consistency,
        covariance: s.covariance,
        noise: s.noise,
    }
}

pub fn run_axxb(args: &Args, ctx: &Context) -> Result<(), Error> {
    let selection = select::<AxxbMethod>(&args.method, "tsai, park, horaud, andreff, daniilidis, nonlinear")?;
    let list: Vec<AxxbMethod> = match selection {
        Selection::One(m) => vec![m],
        Selection::Reprojection => Vec::new(),
        Selection::All => AxxbMethod::ALL.to_vec(),
    };
    run(
        &Run {
            pairs: &args.pairs,
            reprojection: &args.reprojection,
            json: args.json,
            out: args.out.as_ref(),
            selection: selection.kind(),
            kind: "AX=XB",
        },
        ctx,
        |set, options| {
            list.iter()
                .map(|m| (m.name().to_string(), solve_axxb_unchecked(set, *m, options)))
                .collect()
        },
        |set, options| solve_axxb_unchecked(set, AxxbMethod::Nonlinear, options),
    )
}

pub fn run_axyb(args: &AxybArgs, ctx: &Context) -> Result<(), Error> {
    let selection = select::<AxybMethod>(&args.method, "shah, li, nonlinear")?;
    let list: Vec<AxybMethod> = match selection {
        Selection::One(m) => vec![m],
        Selection::Reprojection => Vec::new(),
        Selection::All => AxybMethod::ALL.to_vec(),
    };
    run(
        &Run {
            pairs: &args.pairs,
            reprojection: &args.reprojection,
            json: args.json,
            out: args.out.as_ref(),
            selection: selection.kind(),
            kind: "AX=YB",
        },
        ctx,
        |set, options| {
            list.iter()
                .map(|m| {
                    (
                        m.name().to_string(),
                        solve_axyb_unchecked(set, *m, options).map(from_axyb),
                    )
                })
                .collect()
        },
        |set, options| solve_axyb_unchecked(set, AxybMethod::Nonlinear, options).map(from_axyb),
    )
}

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    One,
    Reprojection,
    All,
}

impl<M> Selection<M> {
    fn kind(&self) -> Kind {
        match self {
            Selection::One(_) => Kind::One,
            Selection::Reprojection => Kind::Reprojection,
            Selection::All => Kind::All,
        }
    }
}

struct Run<'a> {
    pairs: &'a PairArgs,
    reprojection: &'a ReprojectionArgs,
    json: bool,
    out: Option<&'a PathBuf>,
    selection: Kind,
    kind: &'a str,
}

/// The reprojection method's inputs: the camera and each pair's corners.
struct CornerInputs {
    camera: CameraModel,
    corners: Vec<PairCorners>,
}

/// Read the camera and the corners when the selection includes reprojection; `None` when it
/// does not. `--method reprojection` without its inputs is an error listing what is missing.
fn corner_inputs(r: &Run, file: &handeye::motion::PoseSetFile) -> Result<Option<CornerInputs>, Error> {
    let ra = r.reprojection;
    let has_images = !file.views.is_empty();
    match r.selection {
        Kind::One => {
            if ra.board.is_some() || ra.camera.is_some() {
                eprintln!("note: --board and --camera are used only by --method reprojection (or all)");
            }
            return Ok(None);
        }
        Kind::All if !(has_images && ra.board.is_some() && ra.camera.is_some()) => {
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
        missing.push("the board (--board chessboard:COLSxROWS:SQUARE)");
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
            },
        )
        .unwrap_or_default()
    };
    let corners = corner_views(&file.set, &file.views, &file.path, board, &camera, &detect)?;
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
    Ok(Some(CornerInputs { camera, corners }))
}

fn run(
    r: &Run,
    ctx: &Context,
    solve: impl Fn(&PoseSet, &AxxbOptions) -> Vec<Outcome>,
    start: impl Fn(&PoseSet, &AxxbOptions) -> Result<HandEyeSolution, Error>,
) -> Result<(), Error> {
    let pa = r.pairs;
    let all = r.selection == Kind::All;
    let options = AxxbOptions {
        checks: pa.check_options()?,
        ..AxxbOptions::default()
    };
    let file = pa.load_file(ctx)?;
    // Every input is read (and every image detected) before anything is solved or written.
    let inputs = corner_inputs(r, &file)?;
    let mut set = file.set;
    let unit = pa.units.unwrap_or(set.unit);
    let report = check_motions(&set, &options.checks)?;
    let mut rejected = Vec::new();
    if pa.robust {
        let sel = robust_inliers(&set, &options)?;
        rejected = sel.rejected;
        set = sel.inliers;
        check_motions(&set, &options.checks)?;
    }
    let mut outcomes = solve(&set, &options);
    let mut reprojection: Option<ReprojectionSolution> = None;
    if let Some(inputs) = &inputs {
        // From nonlinear's result (already computed with `all`).
        let from = outcomes
            .iter()
            .find(|(n, o)| n == "nonlinear" && o.is_ok())
            .and_then(|(_, o)| o.clone().ok())
            .map_or_else(|| start(&set, &options), Ok);
        let views: Vec<(String, CornerView)> = inputs.corners.iter().map(|c| (c.id.clone(), c.view.clone())).collect();
        let result =
            from.and_then(|s| refine_reprojection_by_id(&set, &views, &inputs.camera, &s, r.reprojection.robot_poses));
        outcomes.push((
            "reprojection".to_string(),
            result.map(|s| {
                let solution = s.solution.clone();
                reprojection = Some(s);
                solution
            }),
        ));
    }
    // The result: the only method, or with `all` the last that worked (reprojection, else nonlinear).
    let chosen = outcomes
        .iter()
        .rev()
        .find(|(_, r)| r.is_ok())
        .map(|(n, r)| (n.clone(), r.clone()));
    let (name, solution) = match (chosen, outcomes.first()) {
        (Some((n, Ok(v))), _) => (n, v),
        (_, Some((_, Err(e)))) => return Err(e.clone()),
        _ => return Err(Error::degenerate(set.setup.x_name(), "no method gave a result")),
    };
    if name != "reprojection" {
        reprojection = None;
    }
    let (x, c) = (solution.x, &solution.consistency);
    if let Some(path) = r.out {
        let (p, ch) = set.setup.x_frames();
        output::write_transform(path, p, ch, &x, unit)?;
        eprintln!("wrote {} to {}", set.setup.x_name(), path.display());
    }
    let ok: Vec<(String, Se3)> = outcomes
        .iter()
        .filter_map(|(n, r)| r.as_ref().ok().map(|s| (n.clone(), s.x)))
        .collect();
    let corners = inputs.as_ref().map(|i| i.corners.as_slice()).unwrap_or_default();
    if r.json {
        let mut doc = Map::new();
        doc.insert("setup".into(), json!(set.setup.name()));
        doc.insert(
            "method".into(),
            json!(if all { "all".to_string() } else { name.clone() }),
        );
        doc.insert("result_method".into(), json!(name));
        doc.insert("units".into(), json!(unit.name()));
        xy_json(set.setup, &x, &c.y, unit, &mut doc)?;
        if let Some(cov) = &solution.covariance {
            doc.insert("covariance".into(), covariance_json(cov, &x, unit));
        }
        doc.insert("residuals".into(), residuals_json(c, unit));
        if let Some(rp) = &reprojection {
            doc.insert("reprojection".into(), reprojection_json(rp, &set, corners, unit));
        }
        doc.insert("checks".into(), report_json(&report, unit));
        if pa.robust {
            doc.insert("rejected".into(), json!(rejected));
        }
        if all {
            let mut methods = Map::new();
            for (n, r) in &outcomes {
                let v = match r {
                    Ok(s) => {
                        let mut m = Map::new();
                        xy_json(set.setup, &s.x, &s.consistency.y, unit, &mut m)?;
                        m.insert("rms_rotation_deg".into(), json!(s.consistency.rms_rotation_deg));
                        m.insert(
                            "rms_translation".into(),
                            json!(s.consistency.rms_translation / unit.in_mm()),
                        );
                        if let Some(cov) = &s.covariance {
                            m.insert("covariance".into(), covariance_json(cov, &s.x, unit));
                        }
                        Value::Object(m)
                    }
                    Err(e) => json!({"error": e.to_string()}),
                };
                methods.insert(n.clone(), v);
            }
            doc.insert("methods".into(), Value::Object(methods));
            if let Some(d) = largest_disagreement(&ok) {
                doc.insert(
                    "disagreement".into(),
                    json!({"rotation_deg": d.rotation_deg, "rotation_between": [d.rotation_between.0, d.rotation_between.1],
                           "translation": d.translation / unit.in_mm(), "translation_between": [d.translation_between.0, d.translation_between.1],
                           "units": unit.name()}),
                );
            }
        }
        print!("{}", output::json_text(&Value::Object(doc)));
        return Ok(());
    }
    print_report(&report);
    if pa.robust {
        if rejected.is_empty() {
            println!("robust: no pair rejected");
        } else {
            println!("robust: rejected {} pair(s): {}", rejected.len(), rejected.join(", "));
        }
    }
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
    if let Some(rp) = &reprojection {
        print_reprojection(rp, &set, corners, unit);
    }
    if all {
        println!(
            "\n  {:<12} {:>12} {:>16}",
            "method",
            "rms (deg)",
            format!("rms ({unit})")
        );
        for (n, r) in &outcomes {
            match r {
                Ok(s) => println!(
                    "  {n:<12} {:>12.4} {:>16.6}",
                    s.consistency.rms_rotation_deg,
                    s.consistency.rms_translation / unit.in_mm()
                ),
                Err(e) => println!("  {n:<12} failed: {e}"),
            }
        }
        if let Some(d) = largest_disagreement(&ok) {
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
    Ok(())
}

/// The exact-robot test of the reprojection method: `(D, k, threshold k + 3·√(2k))`.
fn robot_test(rp: &ReprojectionSolution) -> Option<(f64, usize, f64)> {
    rp.robot_test
        .map(|(d, k)| (d, k, k as f64 + 3.0 * (2.0 * k as f64).sqrt()))
}

/// The reprojection method's diagnostics: corner RMS, the robot-pose test and corrections, and
/// per pair its image, corner RMS and flange correction.
fn reprojection_json(rp: &ReprojectionSolution, set: &PoseSet, corners: &[PairCorners], unit: LengthUnit) -> Value {
    let s = 1.0 / unit.in_mm();
    let pairs: Vec<Value> = set
        .pairs
        .iter()
        .zip(rp.view_rms_px.iter().zip(&rp.corrections))
        .map(|(p, (rms, (cr, ct)))| {
            let c = corners.iter().find(|c| c.id == p.id);
            json!({
                "id": p.id,
                "image": c.map(|c| c.image.display().to_string()),
                "corners_from": c.map(|c| if c.from_corner_file { "corner_file" } else { "image" }),
                "rms_px": rms,
                "correction_rotation_deg": cr,
                "correction_translation": ct * s,
            })
        })
        .collect();
    json!({
        "start_method": "nonlinear",
        "rms_px": rp.rms_px,
        "corner_sigma_px": rp.corner_sigma_px,
        "robot_poses_corrected": rp.robot_noise.is_some(),
        "robot_test": robot_test(rp).map(|(d, k, t)| json!({"statistic": d, "dof": k, "threshold": t})),
        "robot_noise": rp.robot_noise.map(|(r, t)| json!({"rotation_deg": r.to_degrees(), "translation": t * s})),
        "units": unit.name(),
        "pairs": pairs,
    })
}

fn print_reprojection(rp: &ReprojectionSolution, set: &PoseSet, corners: &[PairCorners], unit: LengthUnit) {
    let s = 1.0 / unit.in_mm();
    let d = if unit == LengthUnit::Metre { 6 } else { 4 };
    println!(
        "\nreprojection: corner RMS {:.4} px (corner noise {:.4} px from the single-view fits)",
        rp.rms_px, rp.corner_sigma_px
    );
    let test = robot_test(rp)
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
