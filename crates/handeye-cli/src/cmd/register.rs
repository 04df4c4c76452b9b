//! `handeye register`: known points of a body registered to the same points measured by the
//! tracker, giving tracker_from_body (by id, or by the distances between points).

use handeye::Error;
use handeye::measure::register_out;

use crate::cmd::frame::{OutArgs, RegisterArgs, emit, registration_text};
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

pub fn run(a: &Args) -> Result<(), Error> {
    run_register(a).map_err(crate::cmd::fit::with_flag_names)
}

fn run_register(a: &Args) -> Result<(), Error> {
    let reference = load_points(&a.reference, a.register.input_units)?;
    let measured = load_points(&a.measured, a.register.input_units)?;
    let unit = points_output_unit(a.register.units, &[&reference, &measured]);
    let names = (a.parent.as_str(), a.child.as_str());
    let out = register_out(&reference, &measured, names, &a.register.options(), unit)?;
    let text = registration_text(&out.details, &measured, unit);
    emit(&a.out, &out, text, &[&reference.path, &measured.path])
}
