//! `handeye compare`: the paper's Table II.

use handeye::Error;
use handeye::io::LengthUnit;
use handeye::io::estimates::{Estimate, compare_estimates};

use crate::inputs::{Context, Loaded, load_one, output_unit, same_frames};
use crate::output;

#[derive(clap::Args)]
pub struct Args {
    /// The reference estimate (FILE or FILE#name).
    a: String,
    /// The estimate compared with it; differences are B − A.
    b: String,
    /// Length unit of the differences (default: the inputs' unit).
    #[arg(long, value_name = "mm|m")]
    units: Option<LengthUnit>,
    /// Print one JSON document on stdout instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &Args, ctx: &Context) -> Result<(), Error> {
    let a = load_one(&args.a, ctx)?;
    let b = load_one(&args.b, ctx)?;
    same_frames(&[&a, &b])?;
    let unit = output_unit(args.units, &[&a, &b]);
    let c = compare_estimates(estimate(&a), estimate(&b), unit)?;
    if args.json {
        print!("{}", output::json_of(&c));
        return Ok(());
    }
    let (w, d, t) = (c.relative_rotvec, c.rotvec_diff, c.translation_diff);
    println!("B − A, with A = {} and B = {}", c.a, c.b);
    println!("  rotation between them:   {:.4}°", c.rotation_deg);
    println!(
        "  relative rotvec (rad):   [{:.6}, {:.6}, {:.6}]   (log(R_Aᵀ·R_B))",
        w[0], w[1], w[2]
    );
    println!("  rotvec difference (rad): [{:.6}, {:.6}, {:.6}]", d[0], d[1], d[2]);
    println!(
        "  translation difference:  [{:.4}, {:.4}, {:.4}] {unit}",
        t[0], t[1], t[2]
    );
    println!("  translation distance:    {:.4} {unit}", c.translation_norm);
    Ok(())
}

fn estimate(l: &Loaded) -> Estimate<'_> {
    Estimate {
        id: &l.id,
        se3_mm: &l.record.se3,
    }
}
