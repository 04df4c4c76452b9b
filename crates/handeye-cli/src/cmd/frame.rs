//! `handeye frame block|flange|board`: frames from probe points.

use std::path::PathBuf;

use handeye::Error;
use handeye::geometry::{Board, Flange, Frame, Se3, Tracker, World};
use handeye::io::{LengthUnit, TransformOut};
use handeye::measure::fit::{Fit, Plane};
use handeye::measure::{
    BlockOptions, BoardPoints, FlangeOptions, PointReadOptions, PointSet, RegisterOptions, Registration, XRef,
    block_frame, flange_frame, read_board_points, register,
};
use nalgebra::Matrix6;
use serde_json::{Map, Value, json};

use crate::cmd::fit::{FitArgs, Report};
use crate::inputs::{load_points, points_output_unit};
use crate::output::{self, dir_json, frame_sigmas_text, vec3_json};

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

/// Write `--out`, then print the frame as JSON (`{name: transform, …extra}`) or text.
#[allow(clippy::too_many_arguments)]
pub fn emit(
    out: &OutArgs,
    parent: &str,
    child: &str,
    se3: &Se3,
    covariance: Option<&Matrix6<f64>>,
    sigma: Option<(f64, bool)>,
    unit: LengthUnit,
    extra: Map<String, Value>,
    text: String,
) -> Result<(), Error> {
    let name = format!("{parent}_from_{child}");
    if let Some(path) = &out.out {
        output::write_transform(path, parent, child, se3, unit)?;
        eprintln!("wrote {name} to {}", path.display());
    }
    if out.json {
        let mut doc = Map::new();
        let t = TransformOut::with_covariance(parent, child, se3, covariance, unit)?;
        doc.insert(name, serde_json::to_value(t).expect("a transform serializes"));
        doc.insert("units".into(), json!(unit.name()));
        if let Some((sigma, given)) = sigma {
            doc.insert("sigma".into(), json!(sigma / unit.in_mm()));
            doc.insert("sigma_source".into(), json!(if given { "given" } else { "estimated" }));
        }
        doc.extend(extra);
        print!("{}", output::json_text(&Value::Object(doc)));
    } else {
        print!("{}", output::transform_text(&name, se3, unit));
        match covariance {
            Some(c) => print!("{}", frame_sigmas_text(c, se3, unit)),
            None => println!("  std (1σ)           not estimated: no redundant points (give --sigma)"),
        }
        print!("{text}");
    }
    Ok(())
}

fn face_json(file: &str, set: &PointSet, f: &Fit<Plane>, unit: LengthUnit) -> Value {
    let mut o = Map::new();
    o.insert("file".into(), json!(file));
    o.insert("point".into(), vec3_json(&f.shape.point.coords, unit));
    o.insert("normal".into(), dir_json(&f.shape.normal));
    o.extend(Report::of(f).json(set, unit));
    Value::Object(o)
}

fn run_block(a: &BlockArgs) -> Result<(), Error> {
    let sets = [
        load_points(&a.primary, a.fit.input_units)?,
        load_points(&a.secondary, a.fit.input_units)?,
        load_points(&a.tertiary, a.fit.input_units)?,
    ];
    let unit = points_output_unit(a.fit.units, &sets.iter().collect::<Vec<_>>());
    let options = BlockOptions {
        fit: a.fit.options(),
        min_face_angle_deg: a.min_face_angle,
    };
    let b = block_frame(
        &sets[0].positions(),
        &sets[1].positions(),
        &sets[2].positions(),
        &options,
    )?;
    let files = [&a.primary, &a.secondary, &a.tertiary];
    let names = ["primary", "secondary", "tertiary"];
    let s = 1.0 / unit.in_mm();
    let mut extra = Map::new();
    extra.insert("rms".into(), json!(b.rms * s));
    extra.insert("max_residual".into(), json!(b.max_residual * s));
    extra.insert(
        "angles_deg".into(),
        json!({
            "primary_secondary": b.angles.primary_secondary,
            "primary_tertiary": b.angles.primary_tertiary,
            "secondary_tertiary": b.angles.secondary_tertiary,
            "max_deviation_from_90": b.angles.max_deviation_from_square(),
            "tertiary_to_y": b.tertiary_to_y_deg,
        }),
    );
    let faces: Map<String, Value> = (0..3)
        .map(|k| (names[k].to_string(), face_json(files[k], &sets[k], &b.faces[k], unit)))
        .collect();
    extra.insert("faces".into(), Value::Object(faces));
    let mut text = format!(
        "  {:<18} {:.4} {unit}   max {:.4} {unit}\n",
        "rms (all faces)",
        b.rms * s,
        b.max_residual * s
    );
    text += &format!(
        "  {:<18} primary–secondary {:.4}°, primary–tertiary {:.4}°, secondary–tertiary {:.4}° (90° is square)\n",
        "face angles", b.angles.primary_secondary, b.angles.primary_tertiary, b.angles.secondary_tertiary
    );
    text += &format!("  {:<18} {:.4}°\n", "tertiary vs y", b.tertiary_to_y_deg);
    for k in 0..3 {
        text += &format!(
            "  {:<18} {} points, rms {:.4} {unit}, max {:.4} {unit}{}  ({})\n",
            names[k],
            b.faces[k].num_used(),
            b.faces[k].rms * s,
            b.faces[k].max_residual * s,
            rejected_text(&sets[k], &b.faces[k].inliers),
            files[k]
        );
    }
    emit(
        &a.out,
        Tracker::NAME,
        World::NAME,
        b.tracker_from_world.se3(),
        b.covariance.as_ref(),
        b.sigma,
        unit,
        extra,
        text,
    )
}

fn rejected_text(set: &PointSet, inliers: &[bool]) -> String {
    let rejected: Vec<String> = (0..inliers.len())
        .filter(|&i| !inliers[i])
        .map(|i| set.location(i))
        .collect();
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
    let f = flange_frame(&face.positions(), &cylinder.positions(), &x_ref.positions(), &options)?;
    let s = 1.0 / unit.in_mm();
    let mut extra = Map::new();
    extra.insert("rms".into(), json!(f.rms * s));
    extra.insert("max_residual".into(), json!(f.max_residual * s));
    extra.insert("face".into(), face_json(&a.face, &face, &f.face, unit));
    let mut circle = Map::new();
    circle.insert("file".into(), json!(a.cylinder));
    circle.insert("center".into(), vec3_json(&f.circle.shape.center.coords, unit));
    circle.insert("normal".into(), dir_json(&f.circle.shape.normal));
    circle.insert("radius".into(), json!(f.circle.shape.radius * s));
    circle.insert("arc_deg".into(), json!(f.arc_deg));
    circle.extend(Report::of(&f.circle).json(&cylinder, unit));
    extra.insert("circle".into(), Value::Object(circle));
    let mut xr = Map::new();
    xr.insert("file".into(), json!(a.x_ref));
    xr.insert("point".into(), vec3_json(&f.x_ref_point.coords, unit));
    xr.insert("distance_from_axis".into(), json!(f.x_ref_distance * s));
    if let XRef::Hole(h) = &f.x_ref {
        xr.insert("hole_radius".into(), json!(h.shape.radius * s));
        xr.extend(Report::of(h).json(&x_ref, unit));
    }
    extra.insert("x_ref".into(), Value::Object(xr));
    let cyl_text = match &f.cylinder {
        Ok(c) => {
            let axis_std_deg = c
                .covariance
                .as_ref()
                .and_then(|cov| cov.direction_std_dev("axis_direction_x"))
                .map(f64::to_degrees);
            extra.insert(
                "cylinder".into(),
                json!({
                    "axis_point": vec3_json(&c.shape.axis_point.coords, unit),
                    "axis_direction": dir_json(&c.shape.axis_direction),
                    "radius": c.shape.radius * s,
                    "rms": c.rms * s,
                    "max_residual": c.max_residual * s,
                    "axis_to_normal_deg": f.axis_to_normal_deg,
                    "axis_direction_std_deg": axis_std_deg,
                }),
            );
            format!(
                "  {:<18} radius {:.4} {unit}, rms {:.4} {unit}; axis {:.4}° from the face normal{}\n",
                "cylinder (3-D)",
                c.shape.radius * s,
                c.rms * s,
                f.axis_to_normal_deg.unwrap_or(f64::NAN),
                axis_std_deg.map_or(String::new(), |a| format!(" (axis direction 1σ {a:.4}°)"))
            )
        }
        Err(reason) => {
            extra.insert("cylinder".into(), json!({"error": reason}));
            format!("  {:<18} not fitted: {reason}\n", "cylinder (3-D)")
        }
    };
    let mut text = format!(
        "  {:<18} {:.4} {unit}   max {:.4} {unit}\n",
        "rms (all fits)",
        f.rms * s,
        f.max_residual * s
    );
    text += &format!(
        "  {:<18} {} points, rms {:.4} {unit}{}  ({})\n",
        "face",
        f.face.num_used(),
        f.face.rms * s,
        rejected_text(&face, &f.face.inliers),
        a.face
    );
    text += &format!(
        "  {:<18} radius {:.4} {unit} over {:.1}° of arc, {} points, rms {:.4} {unit}{}  ({})\n",
        "circle",
        f.circle.shape.radius * s,
        f.arc_deg,
        f.circle.num_used(),
        f.circle.rms * s,
        rejected_text(&cylinder, &f.circle.inliers),
        a.cylinder
    );
    text += &cyl_text;
    text += &match &f.x_ref {
        XRef::Point(_) => format!(
            "  {:<18} one point, {:.4} {unit} from the axis  ({})\n",
            "x-reference",
            f.x_ref_distance * s,
            a.x_ref
        ),
        XRef::Hole(h) => format!(
            "  {:<18} pin hole radius {:.4} {unit}, {:.4} {unit} from the axis, rms {:.4} {unit}  ({})\n",
            "x-reference",
            h.shape.radius * s,
            f.x_ref_distance * s,
            h.rms * s,
            a.x_ref
        ),
    };
    emit(
        &a.out,
        Tracker::NAME,
        Flange::NAME,
        f.tracker_from_flange.se3(),
        f.covariance.as_ref(),
        f.sigma,
        unit,
        extra,
        text,
    )
}

/// The JSON and text of a registration's residuals; a unit mismatch of the measured file is
/// refused ([`handeye::measure::check_scale`]).
pub fn registration_report<A: Frame, B: Frame>(
    r: &Registration<A, B>,
    reference: &[handeye::measure::ProbedPoint],
    measured: &PointSet,
    unit: LengthUnit,
) -> Result<(Map<String, Value>, String), Error> {
    let s = 1.0 / unit.in_mm();
    let mut extra = Map::new();
    extra.insert("rms".into(), json!(r.rms * s));
    extra.insert("max_residual".into(), json!(r.max_residual * s));
    extra.insert(
        "matching".into(),
        json!(match r.matching {
            handeye::measure::Matching::ById => "id",
            handeye::measure::Matching::ByDistance => "distance",
        }),
    );
    extra.insert("scale".into(), json!(r.scale));
    let name = |i: usize| reference[i].id.clone().unwrap_or_else(|| format!("#{}", i + 1));
    let rows: Vec<Value> = r
        .pairs
        .iter()
        .zip(&r.residuals)
        .map(|(&(i, j), res)| {
            json!({"reference": name(i), "measured_line": measured.points[j].line,
                   "residual": vec3_json(res, unit), "distance": res.norm() * s})
        })
        .collect();
    extra.insert("residuals".into(), Value::Array(rows));
    let mut text = format!(
        "  {:<18} {:.4} {unit}   max {:.4} {unit}   ({} points, matched by {})\n",
        "rms",
        r.rms * s,
        r.max_residual * s,
        r.pairs.len(),
        match r.matching {
            handeye::measure::Matching::ById => "id",
            handeye::measure::Matching::ByDistance => "distances",
        }
    );
    for (&(i, j), res) in r.pairs.iter().zip(&r.residuals) {
        text += &format!(
            "    {:<12} ← {}  residual {:.4} {unit}\n",
            name(i),
            measured.location(j),
            res.norm() * s
        );
    }
    // The library's one unit policy: a warning, or a unit mismatch refused.
    if let Some(w) = handeye::measure::check_scale(r.scale).map_err(|e| e.file(&measured.path))? {
        eprintln!("warning: {w}");
    }
    Ok((extra, text))
}

/// `--board`: a chessboard spec (`chessboard:…`, `checkerboard:…`) or a file.
fn board_points(arg: &str, default_unit: LengthUnit) -> Result<BoardPoints, Error> {
    let kind = arg.split(':').next().unwrap_or_default();
    if kind.eq_ignore_ascii_case("chessboard") || kind.eq_ignore_ascii_case("checkerboard") {
        let spec: handeye::board::BoardSpec = arg.parse().map_err(|e: handeye::InputError| e.item("--board"))?;
        return Ok(BoardPoints::chessboard(&spec)?);
    }
    Ok(read_board_points(
        std::path::Path::new(arg),
        &PointReadOptions {
            default_unit,
            format: None,
        },
    )?)
}

/// A registration error naming a line of the measured points, with the measured file.
pub fn in_measured_file(e: Error, path: &std::path::Path) -> Error {
    match e {
        Error::Input(i) if i.item.as_deref().is_some_and(|t| t.starts_with("line ")) => Error::Input(i.file(path)),
        other => other,
    }
}

fn run_board(a: &BoardArgs) -> Result<(), Error> {
    let spec = board_points(&a.board, a.register.input_units)?;
    let measured = load_points(&a.points, a.register.input_units)?;
    let unit = points_output_unit(a.register.units, &[&measured]);
    let r: Registration<Tracker, Board> = register(&spec.points, &measured.points, &a.register.options())
        .map_err(|e| in_measured_file(e, &measured.path))?;
    let (extra, text) = registration_report(&r, &spec.points, &measured, unit)?;
    emit(
        &a.out,
        Tracker::NAME,
        Board::NAME,
        r.transform.transform.se3(),
        Some(&r.transform.covariance),
        Some((r.sigma, r.sigma_given)),
        unit,
        extra,
        text,
    )
}
