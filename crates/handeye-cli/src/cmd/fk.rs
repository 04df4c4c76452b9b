//! `handeye fk`: base_from_flange from joint angles.

use std::path::PathBuf;

use handeye::Error;
use handeye::io::LengthUnit;
use handeye::robot::output::forward_table;

use crate::output;

#[derive(clap::Args)]
pub struct Args {
    /// A built-in robot (ur5e, ur10e, franka_panda, kuka_kr6_r900, abb_irb120, fanuc_lrmate200id) or a model file.
    #[arg(long, value_name = "NAME|FILE")]
    robot: String,
    /// Joint table: one pose per line, `[id] q1 … qn` (commas or spaces); radians unless --degrees.
    #[arg(long, value_name = "FILE")]
    joints: PathBuf,
    /// The joint values are in degrees.
    #[arg(long)]
    degrees: bool,
    /// Length unit of the output.
    #[arg(long, value_name = "mm|m", default_value = "mm")]
    units: LengthUnit,
    /// Print a transform file (JSON, a list under "transforms" named by id) instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &Args) -> Result<(), Error> {
    let out = forward_table(&args.robot, &args.joints, args.degrees, args.units)?;
    if args.json {
        print!("{}", output::json_of(&out));
        return Ok(());
    }
    println!("{} ({})", out.robot, out.source);
    for p in &out.transforms {
        let title = format!("{}: base_from_flange", p.name);
        print!("{}", output::transform_text(&title, &p.transform.se3_mm(), out.units));
    }
    Ok(())
}
