//! `handeye fit`: a shape fitted to probe points.

use handeye::Error;
use handeye::io::LengthUnit;
use handeye::measure::fit::{Circle, Cone, Cylinder, Fit, Line, Plane, Sphere, fit};
use handeye::measure::{FitOptions, PointSet, RobustOptions};
use serde_json::{Map, Value, json};

use crate::inputs::{load_points, points_output_unit};
use crate::output::{self, covariance_json, dir_json, vec3_json};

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
        FitOptions {
            sigma: self.sigma,
            robust: self.robust.then(|| RobustOptions {
                threshold: self.threshold,
                ..RobustOptions::default()
            }),
            min_arc_deg: self.min_arc,
            tip_radius: self.tip_radius,
            ..FitOptions::default()
        }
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

fn run_fit(args: &Args) -> Result<(), Error> {
    let set = load_points(&args.points, args.fit.input_units)?;
    let unit = points_output_unit(args.fit.units, &[&set]);
    let mut options = args.fit.options();
    options.outward = args
        .outward
        .as_deref()
        .map(|o| parse_direction(o, "--outward"))
        .transpose()?;
    let positions = set.positions();
    let (name, params, report) = match args.shape {
        ShapeKind::Plane => {
            let f = fit::<Plane>(&positions, &options)?;
            let p = json!({"point": vec3_json(&f.shape.point.coords, unit), "normal": dir_json(&f.shape.normal)});
            ("plane", p, Report::of(&f))
        }
        ShapeKind::Line => {
            let f = fit::<Line>(&positions, &options)?;
            let p = json!({"point": vec3_json(&f.shape.point.coords, unit), "direction": dir_json(&f.shape.direction)});
            ("line", p, Report::of(&f))
        }
        ShapeKind::Sphere => {
            let f = fit::<Sphere>(&positions, &options)?;
            let p = json!({"center": vec3_json(&f.shape.center.coords, unit), "radius": f.shape.radius / unit.in_mm()});
            ("sphere", p, Report::of(&f))
        }
        ShapeKind::Circle => {
            let f = fit::<Circle>(&positions, &options)?;
            let c = f.shape;
            let used = used_points(&positions, &f.inliers);
            let plane_rms = rms(used.iter().map(|p| c.plane_distance(p)));
            let p = json!({
                "center": vec3_json(&c.center.coords, unit),
                "normal": dir_json(&c.normal),
                "radius": c.radius / unit.in_mm(),
                "plane_rms": plane_rms / unit.in_mm(),
                "arc_deg": c.coverage(&used).to_degrees(),
            });
            ("circle", p, Report::of(&f))
        }
        ShapeKind::Cylinder => {
            let f = fit::<Cylinder>(&positions, &options)?;
            let c = f.shape;
            let used = used_points(&positions, &f.inliers);
            let p = json!({
                "axis_point": vec3_json(&c.axis_point.coords, unit),
                "axis_direction": dir_json(&c.axis_direction),
                "radius": c.radius / unit.in_mm(),
                "arc_deg": c.coverage(&used).to_degrees(),
            });
            ("cylinder", p, Report::of(&f))
        }
        ShapeKind::Cone => {
            let f = fit::<Cone>(&positions, &options)?;
            let c = f.shape;
            let used = used_points(&positions, &f.inliers);
            let p = json!({
                "axis_point": vec3_json(&c.axis_point.coords, unit),
                "axis_direction": dir_json(&c.axis_direction),
                "distance": c.distance / unit.in_mm(),
                "radius": c.radius_at_axis_point() / unit.in_mm(),
                "apex_angle_deg": 2.0 * c.half_angle.to_degrees(),
                "apex": vec3_json(&c.apex().coords, unit),
                "arc_deg": c.coverage(&used).to_degrees(),
            });
            ("cone", p, Report::of(&f))
        }
    };
    if args.json {
        let mut doc = Map::new();
        doc.insert("shape".into(), json!(name));
        doc.insert("file".into(), json!(args.points));
        doc.insert("units".into(), json!(unit.name()));
        if let Value::Object(p) = params {
            doc.extend(p);
        }
        doc.extend(report.json(&set, unit));
        print!("{}", output::json_text(&Value::Object(doc)));
    } else {
        print!("{}", shape_text(name, &args.points, &set, &params, unit));
        print!("{}", report.text(&set, unit, args.residuals));
    }
    Ok(())
}

fn used_points(points: &[nalgebra::Point3<f64>], inliers: &[bool]) -> Vec<nalgebra::Point3<f64>> {
    points
        .iter()
        .zip(inliers)
        .filter(|(_, k)| **k)
        .map(|(p, _)| *p)
        .collect()
}

fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for v in values {
        s += v * v;
        n += 1;
    }
    if n > 0 { (s / n as f64).sqrt() } else { 0.0 }
}

fn shape_text(name: &str, file: &str, set: &PointSet, params: &Value, unit: LengthUnit) -> String {
    let mut s = format!("{name} of {} points ({file}), {unit}\n", set.len());
    if let Value::Object(p) = params {
        for (k, v) in p {
            let shown = match v {
                Value::Array(a) => format!(
                    "[{}]",
                    a.iter()
                        .map(|x| format!("{:.6}", x.as_f64().unwrap_or(f64::NAN)))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                Value::Number(n) => format!("{:.6}", n.as_f64().unwrap_or(f64::NAN)),
                other => other.to_string(),
            };
            s += &format!("  {k:<16} {shown}\n");
        }
    }
    s
}

/// What every fit reports besides its parameters.
pub struct Report {
    pub residuals: Vec<f64>,
    pub inliers: Vec<bool>,
    pub rms: f64,
    pub max_residual: f64,
    pub covariance: Option<handeye::measure::ParameterCovariance>,
}

impl Report {
    pub fn of<S>(f: &Fit<S>) -> Report {
        Report {
            residuals: f.residuals.clone(),
            inliers: f.inliers.clone(),
            rms: f.rms,
            max_residual: f.max_residual,
            covariance: f.covariance.clone(),
        }
    }

    /// `points`, `used`, `rms`, `max_residual`, `parameter_covariance` (of the shape's parameters), `residuals`, `rejected`.
    pub fn json(&self, set: &PointSet, unit: LengthUnit) -> Map<String, Value> {
        let s = 1.0 / unit.in_mm();
        let mut o = Map::new();
        o.insert("points".into(), json!(set.len()));
        o.insert("used".into(), json!(self.inliers.iter().filter(|&&k| k).count()));
        o.insert("rms".into(), json!(self.rms * s));
        o.insert("max_residual".into(), json!(self.max_residual * s));
        o.insert(
            "parameter_covariance".into(),
            self.covariance
                .as_ref()
                .map_or(Value::Null, |c| covariance_json(c, unit)),
        );
        o.insert(
            "residuals".into(),
            json!(self.residuals.iter().map(|r| r * s).collect::<Vec<_>>()),
        );
        let rejected: Vec<Value> = (0..self.inliers.len())
            .filter(|&i| !self.inliers[i])
            .map(|i| {
                let p = &set.points[i];
                json!({"index": i, "line": p.line, "id": p.id, "residual": self.residuals[i] * s})
            })
            .collect();
        o.insert("rejected".into(), Value::Array(rejected));
        o
    }

    pub fn text(&self, set: &PointSet, unit: LengthUnit, all_residuals: bool) -> String {
        let s = 1.0 / unit.in_mm();
        let used = self.inliers.iter().filter(|&&k| k).count();
        let mut out = format!(
            "  {:<16} {:.4} {unit}   max {:.4} {unit}   ({used} of {} points used)\n",
            "rms",
            self.rms * s,
            self.max_residual * s,
            set.len()
        );
        match &self.covariance {
            Some(c) => {
                out += &format!(
                    "  {:<16} σ = {:.4} {unit} ({}, {} dof)\n",
                    "uncertainty",
                    c.sigma * s,
                    if c.sigma_given { "given" } else { "estimated" },
                    c.dof
                );
                let mut parts = Vec::new();
                for first in ["normal_x", "direction_x", "axis_direction_x"] {
                    if let Some(a) = c.direction_std_dev(first) {
                        parts.push(format!("{} {:.5}°", first.trim_end_matches("_x"), a.to_degrees()));
                    }
                }
                for name in ["offset", "radius"] {
                    if let Some(v) = c.std_dev(name) {
                        parts.push(format!("{name} {:.5} {unit}", v * s));
                    }
                }
                for first in ["center_x", "point_x", "axis_point_x"] {
                    if let Some(b) = c.block3(first) {
                        let worst = b.symmetric_eigenvalues().max().max(0.0).sqrt();
                        parts.push(format!("{} {:.5} {unit}", first.trim_end_matches("_x"), worst * s));
                    }
                }
                out += &format!("  {:<16} {}  (1σ, worst direction)\n", "std", parts.join(", "));
            }
            None => {
                out += &format!(
                    "  {:<16} not estimated: as many residuals as parameters (give --sigma)\n",
                    "uncertainty"
                )
            }
        }
        let rejected: Vec<usize> = (0..self.inliers.len()).filter(|&i| !self.inliers[i]).collect();
        if !rejected.is_empty() {
            out += &format!("  rejected {} point(s):\n", rejected.len());
            for i in rejected {
                out += &format!(
                    "    {}  residual {:+.4} {unit}\n",
                    set.location(i),
                    self.residuals[i] * s
                );
            }
        }
        if all_residuals {
            out += "  residuals:\n";
            for (i, r) in self.residuals.iter().enumerate() {
                let mark = if self.inliers[i] { "" } else { "  (rejected)" };
                out += &format!("    {}  {:+.4}{mark}\n", set.location(i), r * s);
            }
        }
        out
    }
}
