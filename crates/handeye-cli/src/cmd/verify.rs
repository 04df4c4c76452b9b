//! `handeye verify`: the paper's verification (section IV.D, eq. 15, Table II): the AX=XB result
//! from the robot's motions compared with the static result.

use handeye::Error;
use handeye::InputError;
use handeye::geometry::{Camera, Flange, compare};
use handeye::io::transform_to_json;
use handeye::motion::solve_axxb_unchecked;
use handeye::motion::{AxxbMethod, AxxbOptions, Setup, check_motions};
use serde_json::json;

use crate::cmd::pairs::{PairArgs, print_report, report_json, residuals_json};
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
    let options = AxxbOptions {
        checks: args.pairs.check_options()?,
        ..AxxbOptions::default()
    };
    let set = args.pairs.load(ctx)?;
    if set.setup != Setup::EyeInHand {
        return Err(
            InputError::new("the static method gives flange_from_camera: the pairs must be eye_in_hand").into(),
        );
    }
    let unit = args.pairs.units.unwrap_or(loaded.record.unit);
    let report = check_motions(&set, &options.checks)?;
    let s = solve_axxb_unchecked(&set, args.method, &options)?;
    // Table II: static − traditional.
    let c = compare(&s.x, stat.se3());
    let k = 1.0 / unit.in_mm();
    let td = c.translation_diff * k;
    if args.json {
        let doc = json!({
            "method": args.method.name(),
            "units": unit.name(),
            "traditional": transform_to_json(Some("flange"), Some("camera"), &s.x, unit)?,
            "static": transform_to_json(Some("flange"), Some("camera"), stat.se3(), unit)?,
            "static_minus_traditional": {
                "rotation_deg": c.rotation_deg,
                "relative_rotvec": [c.relative_rotvec.x, c.relative_rotvec.y, c.relative_rotvec.z],
                "translation_diff": [td.x, td.y, td.z],
                "translation_norm": c.translation_norm * k,
            },
            "residuals": residuals_json(&s.consistency, unit),
            "checks": report_json(&report, unit),
        });
        print!("{}", output::json_text(&doc));
        return Ok(());
    }
    print_report(&report);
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
