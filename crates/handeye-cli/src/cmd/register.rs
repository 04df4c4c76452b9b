//! `handeye register`: known points of a body registered to the same points measured by the
//! tracker, giving tracker_from_body (by id, or by the distances between points).

use handeye::Error;
use handeye::geometry::{Frame, Tracker};
use handeye::measure::{Registration, register};

use crate::cmd::frame::{OutArgs, RegisterArgs, emit, in_measured_file, registration_report};
use crate::inputs::{load_points, points_output_unit};

#[derive(clap::Args)]
pub struct Args {
    /// The body's points in its own frame (with ids, or matched by distances).
    #[arg(long, value_name = "POINTS")]
    reference: String,
    /// The same points measured by the tracker.
    #[arg(long, value_name = "POINTS")]
    measured: String,
    /// Name of the measuring frame (the result is PARENT_from_CHILD).
    #[arg(long, value_name = "NAME", default_value = "tracker")]
    parent: String,
    /// Name of the body's frame (e.g. flange, so that the result feeds `handeye static`).
    #[arg(long, value_name = "NAME", default_value = "body")]
    child: String,
    #[command(flatten)]
    register: RegisterArgs,
    #[command(flatten)]
    out: OutArgs,
}

/// The body frame, named at run time.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Body;
impl Frame for Body {
    const NAME: &'static str = "body";
}

pub fn run(a: &Args) -> Result<(), Error> {
    run_register(a).map_err(crate::cmd::fit::with_flag_names)
}

fn run_register(a: &Args) -> Result<(), Error> {
    for name in [&a.parent, &a.child] {
        if name.is_empty() || name.contains("_from_") || name.chars().any(char::is_whitespace) {
            return Err(handeye::InputError::new(format!(
                "`{name}` is not a frame name: use a word such as tracker, flange, body"
            ))
            .into());
        }
    }
    if a.parent == a.child {
        return Err(handeye::InputError::new(format!(
            "--parent and --child are both `{}`: a frame registered to itself is the identity",
            a.parent
        ))
        .item("--child")
        .help("name the body's frame with --child (e.g. flange, block)")
        .into());
    }
    let reference = load_points(&a.reference, a.register.input_units)?;
    let measured = load_points(&a.measured, a.register.input_units)?;
    let unit = points_output_unit(a.register.units, &[&reference, &measured]);
    let r: Registration<Tracker, Body> = register(&reference.points, &measured.points, &a.register.options())
        .map_err(|e| in_measured_file(e, &measured.path))?;
    let (extra, text) = registration_report(&r, &reference.points, &measured, unit)?;
    emit(
        &a.out,
        &a.parent,
        &a.child,
        r.transform.transform.se3(),
        Some(&r.transform.covariance),
        Some((r.sigma, r.sigma_given)),
        unit,
        extra,
        text,
    )
}
