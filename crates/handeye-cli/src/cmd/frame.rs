//! `handeye frame block|flange|board`: frames from probe points.

use std::path::{Path, PathBuf};

use handeye::Error;
use handeye::io::LengthUnit;
use handeye::measure::output::{
    BlockOut, CylinderCheckOut, FitReportOut, FlangeOut, FrameOut, MatchingOut, RegistrationOut, XRefOut,
};
use handeye::measure::{
    BlockOptions, FlangeOptions, FlangePoints, PointReadOptions, PointSet, Points, RegisterOptions, block_frame_out,
    board_frame_out, board_points_of, flange_frame_out,
};

use crate::cmd::fit::FitArgs;
use crate::inputs::{load_points, points_output_unit};
use crate::output::{self, frame_sigmas_text};

#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    kind: Kind,
}

#[derive(clap::Subcommand)]
enum Kind {
    /// The world frame from three faces of the block (CMM 3-2-1): tracker_from_world.
    Block(BlockArgs),
    /// The flange frame from its end face, cylinder and an x-reference: tracker_from_flange.
    Flange(FlangeArgs),
    /// The board frame from probed points of the board: tracker_from_board.
    Board(BoardArgs),
}

/// Output options of every frame command.
#[derive(clap::Args)]
pub struct OutArgs {
    /// Print one JSON document on stdout instead of text (it is also a transform file).
    #[arg(long)]
    json: bool,
    /// Also write the frame to this transform file (JSON, or YAML by extension).
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
}

#[derive(clap::Args)]
struct BlockArgs {
    /// Points on the primary face (its outward normal is z). FILE or FILE#label.
    #[arg(long, value_name = "POINTS")]
    primary: String,
    /// Points on the secondary face (its outward normal, made orthogonal to z, is x).
    #[arg(long, value_name = "POINTS")]
    secondary: String,
    /// Points on the tertiary face (fixes the origin with the other two).
    #[arg(long, value_name = "POINTS")]
    tertiary: String,
    /// Smallest angle (degrees) between two faces; nearer to parallel is refused.
    #[arg(long, value_name = "DEG", default_value_t = 10.0)]
    min_face_angle: f64,
    #[command(flatten)]
    fit: FitArgs,
    #[command(flatten)]
    out: OutArgs,
}

#[derive(clap::Args)]
struct FlangeArgs {
    /// Points on the flange's end face.
    #[arg(long, value_name = "POINTS")]
    face: String,
    /// Points on the flange's cylinder, behind the face.
    #[arg(long, value_name = "POINTS")]
    cylinder: String,
    /// The x direction: one probed point, or at least 3 around the locating pin hole.
    #[arg(long, value_name = "POINTS")]
    x_ref: String,
    /// The x-reference must be at least this fraction of the flange radius from the axis.
    #[arg(long, value_name = "FRACTION", default_value_t = 0.1)]
    min_xref_fraction: f64,
    #[command(flatten)]
    fit: FitArgs,
    #[command(flatten)]
    out: OutArgs,
}

#[derive(clap::Args)]
struct BoardArgs {
    /// The board's known points: a chessboard spec `chessboard:COLSxROWS:SQUARE` (its inner
    /// corners, ids `i_j`), a JSON/YAML file (`inner_corners`, `square_size`, `points`) or a point
    /// file with ids, board frame.
    #[arg(long, value_name = "SPEC")]
    board: String,
    /// The probed points of the board (ids `i_j` for grid corner (i, j), or no ids: matched by
    /// their distances).
    #[arg(long, value_name = "POINTS")]
    points: String,
    #[command(flatten)]
    register: RegisterArgs,
    #[command(flatten)]
    out: OutArgs,
}

/// Options of the registrations.
#[derive(clap::Args)]
pub struct RegisterArgs {
    /// Standard deviation of the measured points (mm, per coordinate); without it σ is estimated
    /// from the residuals.
    #[arg(long, value_name = "MM")]
    pub sigma: Option<f64>,
    /// Largest residual (mm) of a correct pairing when points are matched by their distances.
    #[arg(long, value_name = "MM", default_value_t = 0.5)]
    pub match_tolerance: f64,
    /// Unit of point files that do not say (`# units: m`).
    #[arg(long, value_name = "mm|m", default_value = "mm")]
    pub input_units: LengthUnit,
    /// Length unit of the results (default: the point files').
    #[arg(long, value_name = "mm|m")]
    pub units: Option<LengthUnit>,
}

impl RegisterArgs {
    pub fn options(&self) -> RegisterOptions {
        RegisterOptions {
            sigma: self.sigma,
            match_tolerance: self.match_tolerance,
        }
    }
}

pub fn run(args: &Args) -> Result<(), Error> {
    match &args.kind {
        Kind::Block(a) => run_block(a),
        Kind::Flange(a) => run_flange(a),
        Kind::Board(a) => run_board(a),
    }
    .map_err(crate::cmd::fit::with_flag_names)
}

/// Write `--out`, then print the frame as JSON or as text (the transform, its 1σ, `text`).
/// Print (or `--json`) a frame, and write it to `--out`, never over one of the `inputs`.
pub fn emit<D: serde::Serialize>(
    out: &OutArgs,
    frame: &FrameOut<D>,
    text: String,
    inputs: &[&Path],
) -> Result<(), Error> {
    let t = &frame.frame.0;
    let name = frame.frame.name();
    if let Some(path) = &out.out {
        output::write_transform_out(path, t, inputs)?;
        eprintln!("wrote {name} to {}", path.display());
    }
    if out.json {
        print!("{}", output::json_of(frame));
        return Ok(());
    }
    let se3 = t.se3_mm();
    print!("{}", output::transform_text(&name, &se3, t.units));
    match t.covariance_mm() {
        Some(c) => print!("{}", frame_sigmas_text(&c, &se3, t.units)),
        None => println!("  std (1σ)           not estimated: no redundant points (give --sigma)"),
    }
    print!("{text}");
    Ok(())
}

fn run_block(a: &BlockArgs) -> Result<(), Error> {
    let files = [&a.primary, &a.secondary, &a.tertiary];
    let sets = [
        load_points(files[0], a.fit.input_units)?,
        load_points(files[1], a.fit.input_units)?,
        load_points(files[2], a.fit.input_units)?,
    ];
    let unit = points_output_unit(a.fit.units, &sets.iter().collect::<Vec<_>>());
    let options = BlockOptions {
        fit: a.fit.options(),
        min_face_angle_deg: a.min_face_angle,
    };
    let faces = [0, 1, 2].map(|k| Points {
        file: files[k],
        set: &sets[k],
    });
    let out = block_frame_out(faces, &options, unit)?;
    let text = block_text(&out.details, &sets, unit);
    emit(&a.out, &out, text, &sets.each_ref().map(|s| s.path.as_path()))
}

fn block_text(b: &BlockOut, sets: &[PointSet; 3], unit: LengthUnit) -> String {
    let a = &b.angles_deg;
    let mut text = format!(
        "  {:<18} {:.4} {unit}   max {:.4} {unit}\n",
        "rms (all faces)", b.rms, b.max_residual
    );
    text += &format!(
        "  {:<18} primary–secondary {:.4}°, primary–tertiary {:.4}°, secondary–tertiary {:.4}° (90° is square)\n",
        "face angles", a.primary_secondary, a.primary_tertiary, a.secondary_tertiary
    );
    text += &format!("  {:<18} {:.4}°\n", "tertiary vs y", a.tertiary_to_y);
    let faces = [&b.faces.primary, &b.faces.secondary, &b.faces.tertiary];
    for (k, name) in ["primary", "secondary", "tertiary"].iter().enumerate() {
        let f = faces[k];
        text += &format!(
            "  {:<18} {} points, rms {:.4} {unit}, max {:.4} {unit}{}  ({})\n",
            name,
            f.report.used,
            f.report.rms,
            f.report.max_residual,
            rejected_text(&sets[k], &f.report),
            f.file
        );
    }
    text
}

fn rejected_text(set: &PointSet, r: &FitReportOut) -> String {
    let rejected: Vec<String> = r.rejected.iter().map(|p| set.location(p.index)).collect();
    if rejected.is_empty() {
        String::new()
    } else {
        format!(", rejected {}", rejected.join(", "))
    }
}

fn run_flange(a: &FlangeArgs) -> Result<(), Error> {
    let face = load_points(&a.face, a.fit.input_units)?;
    let cylinder = load_points(&a.cylinder, a.fit.input_units)?;
    let x_ref = load_points(&a.x_ref, a.fit.input_units)?;
    let unit = points_output_unit(a.fit.units, &[&face, &cylinder, &x_ref]);
    let options = FlangeOptions {
        fit: a.fit.options(),
        min_xref_fraction: a.min_xref_fraction,
    };
    let points = FlangePoints {
        face: Points {
            file: &a.face,
            set: &face,
        },
        cylinder: Points {
            file: &a.cylinder,
            set: &cylinder,
        },
        x_ref: Points {
            file: &a.x_ref,
            set: &x_ref,
        },
    };
    let out = flange_frame_out(points, &options, unit)?;
    let text = flange_text(&out.details, [&face, &cylinder], unit);
    emit(&a.out, &out, text, &[&face.path, &cylinder.path, &x_ref.path])
}

fn cylinder_text(c: &CylinderCheckOut, unit: LengthUnit) -> String {
    match c {
        CylinderCheckOut::Fitted {
            radius,
            rms,
            axis_to_normal_deg,
            axis_direction_std_deg,
            ..
        } => format!(
            "  {:<18} radius {radius:.4} {unit}, rms {rms:.4} {unit}; axis {:.4}° from the face normal{}\n",
            "cylinder (3-D)",
            axis_to_normal_deg.unwrap_or(f64::NAN),
            axis_direction_std_deg.map_or(String::new(), |a| format!(" (axis direction 1σ {a:.4}°)"))
        ),
        CylinderCheckOut::Failed { error } => format!("  {:<18} not fitted: {error}\n", "cylinder (3-D)"),
    }
}

fn x_ref_text(x: &XRefOut, unit: LengthUnit) -> String {
    match (&x.hole, x.hole_radius) {
        (Some(h), Some(radius)) => format!(
            "  {:<18} pin hole radius {radius:.4} {unit}, {:.4} {unit} from the axis, rms {:.4} {unit}  ({})\n",
            "x-reference", x.distance_from_axis, h.rms, x.file
        ),
        _ => format!(
            "  {:<18} one point, {:.4} {unit} from the axis  ({})\n",
            "x-reference", x.distance_from_axis, x.file
        ),
    }
}

fn flange_text(f: &FlangeOut, [face, cylinder]: [&PointSet; 2], unit: LengthUnit) -> String {
    let mut text = format!(
        "  {:<18} {:.4} {unit}   max {:.4} {unit}\n",
        "rms (all fits)", f.rms, f.max_residual
    );
    text += &format!(
        "  {:<18} {} points, rms {:.4} {unit}{}  ({})\n",
        "face",
        f.face.report.used,
        f.face.report.rms,
        rejected_text(face, &f.face.report),
        f.face.file
    );
    let c = &f.circle;
    text += &format!(
        "  {:<18} radius {:.4} {unit} over {:.1}° of arc, {} points, rms {:.4} {unit}{}  ({})\n",
        "circle",
        c.radius,
        c.arc_deg,
        c.report.used,
        c.report.rms,
        rejected_text(cylinder, &c.report),
        c.file
    );
    text += &cylinder_text(&f.cylinder, unit);
    text + &x_ref_text(&f.x_ref, unit)
}

/// A registration's residuals as text (and the unit policy's warning when the scale is not 1).
pub fn registration_text(r: &RegistrationOut, measured: &PointSet, unit: LengthUnit) -> String {
    let matching = match r.matching {
        MatchingOut::Id => "id",
        MatchingOut::Distance => "distances",
    };
    let mut text = format!(
        "  {:<18} {:.4} {unit}   max {:.4} {unit}   ({} points, matched by {matching})\n",
        "rms",
        r.rms,
        r.max_residual,
        r.residuals.len(),
    );
    for p in &r.residuals {
        let j = measured.points.iter().position(|m| m.line == p.measured_line);
        text += &format!(
            "    {:<12} ← {}  residual {:.4} {unit}\n",
            p.reference,
            measured.location(j.unwrap_or(usize::MAX)),
            p.distance
        );
    }
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    text
}

fn run_board(a: &BoardArgs) -> Result<(), Error> {
    let options = PointReadOptions {
        default_unit: a.register.input_units,
        format: None,
    };
    let spec = board_points_of(&a.board, "--board", &options)?;
    let measured = load_points(&a.points, a.register.input_units)?;
    let unit = points_output_unit(a.register.units, &[&measured]);
    let out = board_frame_out(&spec, &measured, &a.register.options(), unit)?;
    let text = registration_text(&out.details, &measured, unit);
    emit(&a.out, &out, text, &[&measured.path, Path::new(&a.board)])
}
