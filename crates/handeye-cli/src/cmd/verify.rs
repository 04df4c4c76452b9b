//! `handeye verify`: the paper's verification (section IV.D, eq. 15, Table II): the AX=XB result
//! from the robot's motions compared with the static result.

use handeye::Error;
use handeye::geometry::{Camera, Flange};
use handeye::motion::output::VerificationOut;
use handeye::motion::{AxxbMethod, verify_axxb};

use crate::cmd::pairs::{PairArgs, flags, print_consistency, print_rejection, print_report, with_flags};
use crate::inputs::{Context, load_typed};
use crate::output;

#[derive(clap::Args)]
pub struct Args {
    /// The static result, flange_from_camera (FILE or FILE#name), e.g. from `handeye static --out`.
    #[arg(long = "static", value_name = "FILE")]
    static_result: String,
    #[command(flatten)]
    pairs: PairArgs,
    /// The AX=XB method of the traditional result.
    #[arg(long, default_value = "nonlinear")]
    method: AxxbMethod,
    /// Print one JSON document on stdout instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &Args, ctx: &Context) -> Result<(), Error> {
    let (stat, loaded) = load_typed::<Flange, Camera>(&args.static_result, ctx)?;
    let options = args.pairs.calibrate_options()?;
    let set = args.pairs.load(ctx)?;
    let unit = args.pairs.units.unwrap_or(loaded.record.unit);
    let v = verify_axxb(&set, args.method, stat.se3(), &options).map_err(with_flags)?;
    let (cal, c) = (&v.calibration, &v.comparison);
    let s = &cal.solution;
    // Table II: static − traditional.
    let k = 1.0 / unit.in_mm();
    let td = c.translation_diff * k;
    if args.json {
        let mut doc = VerificationOut::new(&v, args.method, stat.se3(), unit)?;
        doc.consistency_test.map_messages(&flags);
        print!("{}", output::json_text(&handeye::io::checked_value(&doc)?));
        return Ok(());
    }
    print_report(&cal.report);
    print_rejection(cal, unit);
    print_consistency(&cal.test, unit);
    println!();
    print!(
        "{}",
        output::transform_text(
            &format!("traditional flange_from_camera (AX=XB, {})", args.method),
            &s.x,
            unit
        )
    );
    print!(
        "{}",
        output::transform_text(&format!("static flange_from_camera ({})", loaded.id), stat.se3(), unit)
    );
    println!("\nstatic − traditional (the paper's Table II)");
    println!("  rotation between them:   {:.4}°", c.rotation_deg);
    println!(
        "  translation difference:  [{:.4}, {:.4}, {:.4}] {unit}",
        td.x, td.y, td.z
    );
    println!("  translation distance:    {:.4} {unit}", c.translation_norm * k);
    println!(
        "  AX=XB residuals: rms {:.4}° / {:.4} {unit} over {} pairs",
        s.consistency.rms_rotation_deg,
        s.consistency.rms_translation * k,
        s.consistency.pairs.len()
    );
    Ok(())
}
