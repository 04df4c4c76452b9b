//! `handeye convert` and `handeye invert`.

use std::path::PathBuf;

use handeye::Error;
use handeye::geometry::{RotationFormat, VendorFormat};
use handeye::io::LengthUnit;
use handeye::io::estimates::{convert_estimate, invert_estimate};

use crate::inputs::{Context, load_one, output_unit};
use crate::output;

#[derive(clap::Args)]
pub struct Args {
    /// The transform file (FILE or FILE#name).
    file: String,
    /// Target format: matrix, rotvec, quaternion_wxyz, quaternion_xyzw, euler:SEQ (e.g.
    /// euler:xyz extrinsic, euler:ZYX intrinsic), kuka, abb, fanuc, ur, yaskawa, staubli.
    /// Without it, the common forms are printed.
    #[arg(long, value_name = "FORMAT")]
    to: Option<RotationFormat>,
    /// Length unit of the output (default: the file's).
    #[arg(long, value_name = "mm|m")]
    units: Option<LengthUnit>,
    /// Print a transform object in the target format (readable as a transform file).
    #[arg(long)]
    json: bool,
}

pub fn run(args: &Args, ctx: &Context) -> Result<(), Error> {
    let l = load_one(&args.file, ctx)?;
    let unit = output_unit(args.units, &[&l]);
    let r = &l.record;
    let (parent, child) = (r.parent.as_deref(), r.child.as_deref());
    if args.json {
        let format = args.to.unwrap_or(RotationFormat::Matrix);
        let frames = parent.zip(child);
        print!("{}", output::json_of(&convert_estimate(&r.se3, frames, unit, format)?));
        return Ok(());
    }
    let t = r.se3.translation / unit.in_mm();
    let line = |format: RotationFormat| {
        let values = format.values(&r.se3.rotation);
        let shown: Vec<String> = values.iter().map(|v| format!("{v:.6}")).collect();
        match format {
            RotationFormat::Vendor(v) => {
                let names = v.value_names();
                let mut all = vec![t.x, t.y, t.z];
                all.extend(values);
                let pairs: Vec<String> = names.iter().zip(all).map(|(n, x)| format!("{n}={x:.6}")).collect();
                format!("  {:<22} {}", v.name(), pairs.join(" "))
            }
            RotationFormat::EulerDeg(seq) => format!(
                "  {:<22} [{}] deg   {}",
                format!("euler {seq}"),
                shown.join(", "),
                seq.formula()
            ),
            other => format!("  {:<22} [{}]", other.to_string(), shown.join(", ")),
        }
    };
    println!("{} from {} (translation in {unit})", r.label(), l.id);
    match args.to {
        Some(format) => {
            println!("  translation            [{:.6}, {:.6}, {:.6}]", t.x, t.y, t.z);
            println!("{}", line(format));
        }
        None => {
            print!(
                "{}",
                output::transform_text("", &r.se3, unit)
                    .lines()
                    .skip(1)
                    .map(|s| format!("{s}\n"))
                    .collect::<String>()
            );
            for seq in ["xyz", "ZYX", "ZYZ"] {
                println!("{}", line(RotationFormat::EulerDeg(seq.parse()?)));
            }
            for v in VendorFormat::ALL {
                println!("{}", line(RotationFormat::Vendor(v)));
            }
        }
    }
    Ok(())
}

#[derive(clap::Args)]
pub struct InvertArgs {
    /// The transform file (FILE or FILE#name).
    file: String,
    /// Length unit of the output (default: the file's).
    #[arg(long, value_name = "mm|m")]
    units: Option<LengthUnit>,
    /// Print the inverse as a JSON transform object.
    #[arg(long)]
    json: bool,
    /// Write the inverse to this transform file.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
}

pub fn run_invert(args: &InvertArgs, ctx: &Context) -> Result<(), Error> {
    let l = load_one(&args.file, ctx)?;
    let unit = output_unit(args.units, &[&l]);
    let frames = l.record.parent.as_deref().zip(l.record.child.as_deref());
    let inv = invert_estimate(&l.record.se3, frames, unit)?;
    if let Some(path) = &args.out {
        match inv.frames() {
            Some(_) => output::write_transform_out(path, &inv.0, &[&l.path])?,
            None => handeye::io::write_output(path, output::json_of(&inv).as_bytes(), &[&l.path])?,
        }
        eprintln!("wrote the inverse to {}", path.display());
    }
    if args.json {
        print!("{}", output::json_of(&inv));
    } else {
        let title = match inv.frames() {
            Some((p, c)) => format!("{p}_from_{c}"),
            _ => format!("inverse of {}", l.id),
        };
        print!("{}", output::transform_text(&title, &l.record.se3.inverse(), unit));
    }
    Ok(())
}
