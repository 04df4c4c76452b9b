//! `handeye fit`: a shape fitted to probe points.

use handeye::Error;
use handeye::io::LengthUnit;
use handeye::measure::output::{FitOut, FitReportOut, ParameterCovarianceOut};
use handeye::measure::{FitOptions, PointSet, Points, fit_points};

use crate::inputs::{load_points, points_output_unit};
use crate::output;

/// The shape to fit.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ShapeKind {
    /// Plane (closed form): `point` (the centroid), `normal`.
    Plane,
    /// Line (closed form): `point` (the centroid), `direction`.
    Line,
    /// Sphere (geometric least squares): `center`, `radius`.
    Sphere,
    /// Circle in 3-D (plane, then a geometric circle in it): `center`, `normal`, `radius`.
    Circle,
    /// Cylinder (geometric least squares): `axis_point`, `axis_direction`, `radius`.
    Cylinder,
    /// Cone (geometric least squares): `axis_point`, `axis_direction` (towards the opening),
    /// `distance` (from the axis point to the surface), `apex_angle_deg`, `apex`.
    Cone,
}

/// Options shared by the commands that fit probe points.
#[derive(clap::Args, Clone)]
pub struct FitArgs {
    /// Standard deviation of the probe's points (mm, per coordinate), e.g. 0.05; without it σ is
    /// estimated from the residuals.
    #[arg(long, value_name = "MM")]
    pub sigma: Option<f64>,
    /// Reject outliers (random-sample start, then iterative reweighting) and list them.
    #[arg(long)]
    pub robust: bool,
    /// With --robust: reject points farther than K·σ from the shape.
    #[arg(long, value_name = "K", default_value_t = 3.0)]
    pub threshold: f64,
    /// Smallest arc (degrees) the points of a circle or cylinder must cover around its axis.
    #[arg(long, value_name = "DEG", default_value_t = handeye::measure::fit::DEFAULT_MIN_ARC_DEG)]
    pub min_arc: f64,
    /// The points are the centres of the probe's ball tip of this radius (mm): each fitted
    /// surface is moved by it against its outward normal (towards the material: a plane away
    /// from the probe's side, a sphere, cylinder, circle or cone towards its axis). For a bore
    /// or hole probed from inside, give it negative.
    #[arg(long, value_name = "MM", default_value_t = 0.0, allow_negative_numbers = true)]
    pub tip_radius: f64,
    /// Unit of point files that do not say (`# units: m`).
    #[arg(long, value_name = "mm|m", default_value = "mm")]
    pub input_units: LengthUnit,
    /// Length unit of the results (default: the point files').
    #[arg(long, value_name = "mm|m")]
    pub units: Option<LengthUnit>,
}

impl FitArgs {
    /// The library's fit options, σ given in the output unit converted to mm.
    pub fn options(&self) -> FitOptions {
        let threshold = self.robust.then_some(self.threshold);
        FitOptions::probe(self.sigma, threshold, self.min_arc, self.tip_radius)
    }
}

/// A direction `X,Y,Z` given on the command line as `flag`.
pub fn parse_direction(text: &str, flag: &str) -> Result<nalgebra::Vector3<f64>, Error> {
    let v: Vec<f64> = text
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| handeye::InputError::new(format!("`{text}` is not a direction X,Y,Z")).item(flag))?;
    match v.as_slice() {
        [x, y, z] => Ok(nalgebra::Vector3::new(*x, *y, *z)),
        _ => Err(
            handeye::InputError::new(format!("`{text}` is not a direction X,Y,Z (three numbers)"))
                .item(flag)
                .into(),
        ),
    }
}

/// Library errors about option fields, renamed to the command-line flags.
pub fn with_flag_names(e: Error) -> Error {
    match e {
        Error::Input(mut i) => {
            let flag = match i.item.as_deref() {
                Some("tip_radius") => Some("--tip-radius"),
                Some("outward") => Some("--outward"),
                Some("sigma") => Some("--sigma"),
                Some("min_arc_deg") => Some("--min-arc"),
                Some("min_face_angle_deg") => Some("--min-face-angle"),
                Some("min_xref_fraction") => Some("--min-xref-fraction"),
                Some("threshold") => Some("--threshold"),
                Some("match_tolerance") => Some("--match-tolerance"),
                Some("parent") => Some("--parent"),
                Some("child") => Some("--child"),
                _ => None,
            };
            if let Some(f) = flag {
                i.item = Some(f.to_string());
            }
            Error::Input(i)
        }
        other => other,
    }
}

#[derive(clap::Args)]
pub struct Args {
    /// The shape.
    shape: ShapeKind,
    /// The point file (CSV, whitespace text or NIST .ds; FILE#label for the points with a label).
    points: String,
    #[command(flatten)]
    fit: FitArgs,
    /// For a plane: a direction X,Y,Z out of the material, towards the probe's side; the normal
    /// is turned to it (needed with --tip-radius).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    outward: Option<String>,
    /// Also list every point's residual.
    #[arg(long)]
    residuals: bool,
    /// Print one JSON document on stdout instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &Args) -> Result<(), Error> {
    run_fit(args).map_err(with_flag_names)
}

impl ShapeKind {
    fn library(self) -> handeye::measure::ShapeKind {
        use handeye::measure::ShapeKind as K;
        match self {
            Self::Plane => K::Plane,
            Self::Line => K::Line,
            Self::Sphere => K::Sphere,
            Self::Circle => K::Circle,
            Self::Cylinder => K::Cylinder,
            Self::Cone => K::Cone,
        }
    }
}

fn run_fit(args: &Args) -> Result<(), Error> {
    let set = load_points(&args.points, args.fit.input_units)?;
    let unit = points_output_unit(args.fit.units, &[&set]);
    let mut options = args.fit.options();
    options.outward = args
        .outward
        .as_deref()
        .map(|o| parse_direction(o, "--outward"))
        .transpose()?;
    let points = Points {
        file: &args.points,
        set: &set,
    };
    let out = fit_points(args.shape.library(), points, &options, unit)?;
    if args.json {
        print!("{}", output::json_of(&out));
    } else {
        print!("{}", shape_text(&out, &set));
        print!("{}", report_text(&out.report, &set, unit, args.residuals));
    }
    Ok(())
}

/// `NAME of N points (FILE), UNIT` and one line per parameter, in the order of the JSON.
fn shape_text(out: &FitOut, set: &PointSet) -> String {
    let params = serde_json::to_value(&out.shape).expect("a shape serializes");
    let name = params["shape"].as_str().unwrap_or_default();
    let mut s = format!("{name} of {} points ({}), {}\n", set.len(), out.file, out.units);
    for (k, v) in params.as_object().into_iter().flatten().filter(|(k, _)| *k != "shape") {
        let shown = match v {
            serde_json::Value::Array(a) => format!(
                "[{}]",
                a.iter()
                    .map(|x| format!("{:.6}", x.as_f64().unwrap_or(f64::NAN)))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            other => format!("{:.6}", other.as_f64().unwrap_or(f64::NAN)),
        };
        s += &format!("  {k:<16} {shown}\n");
    }
    s
}

/// The 1σ summary of a parameter covariance: directions' worst tilt, offsets and radii, points'
/// worst direction.
fn std_parts(c: &ParameterCovarianceOut, unit: LengthUnit) -> Vec<String> {
    let mut parts = Vec::new();
    for first in ["normal_x", "direction_x", "axis_direction_x"] {
        if let Some(a) = c.worst_std_dev(first) {
            parts.push(format!("{} {:.5}°", first.trim_end_matches("_x"), a.to_degrees()));
        }
    }
    for name in ["offset", "radius"] {
        if let Some(v) = c.std_dev(name) {
            parts.push(format!("{name} {v:.5} {unit}"));
        }
    }
    for first in ["center_x", "point_x", "axis_point_x"] {
        if let Some(w) = c.worst_std_dev(first) {
            parts.push(format!("{} {w:.5} {unit}", first.trim_end_matches("_x")));
        }
    }
    parts
}

fn uncertainty_text(c: Option<&ParameterCovarianceOut>, unit: LengthUnit) -> String {
    match c {
        Some(c) => format!(
            "  {:<16} σ = {:.4} {unit} ({}, {} dof)\n  {:<16} {}  (1σ, worst direction)\n",
            "uncertainty",
            c.sigma,
            c.sigma_source.name(),
            c.dof,
            "std",
            std_parts(c, unit).join(", ")
        ),
        None => format!(
            "  {:<16} not estimated: as many residuals as parameters (give --sigma)\n",
            "uncertainty"
        ),
    }
}

/// A fit's report as text: RMS, uncertainty, the rejected points and (with `all_residuals`)
/// every residual.
pub fn report_text(r: &FitReportOut, set: &PointSet, unit: LengthUnit, all_residuals: bool) -> String {
    let mut out = format!(
        "  {:<16} {:.4} {unit}   max {:.4} {unit}   ({} of {} points used)\n",
        "rms", r.rms, r.max_residual, r.used, r.points
    );
    out += &uncertainty_text(r.parameter_covariance.as_ref(), unit);
    if !r.rejected.is_empty() {
        out += &format!("  rejected {} point(s):\n", r.rejected.len());
        for p in &r.rejected {
            out += &format!("    {}  residual {:+.4} {unit}\n", set.location(p.index), p.residual);
        }
    }
    if all_residuals {
        out += "  residuals:\n";
        for (i, res) in r.residuals.iter().enumerate() {
            let mark = if r.is_used(i) { "" } else { "  (rejected)" };
            out += &format!("    {}  {res:+.4}{mark}\n", set.location(i));
        }
    }
    out
}
