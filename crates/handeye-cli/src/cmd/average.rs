//! `handeye average`: mean of estimates from several configurations (paper eq. 12–14).

use std::path::{Path, PathBuf};

use handeye::Error;
use handeye::geometry::MeanMethod;
use handeye::io::LengthUnit;
use handeye::io::estimates::{AverageOut, Estimate, average_estimates, frames_needed};

use crate::inputs::{Context, Loaded, load_all, output_unit, same_frames};
use crate::output;

#[derive(clap::Args)]
pub struct Args {
    /// Transform files (FILE or FILE#name; a file holding several transforms contributes all).
    #[arg(required = true, value_name = "FILES")]
    files: Vec<String>,
    /// Rotation mean: rodrigues (paper eq. 13), chordal, geodesic.
    #[arg(long, default_value = "chordal")]
    method: MeanMethod,
    /// Length unit of the result (default: the inputs' unit).
    #[arg(long, value_name = "mm|m")]
    units: Option<LengthUnit>,
    /// Print one JSON document on stdout instead of text.
    #[arg(long)]
    json: bool,
    /// Also write the mean to this transform file.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
}

pub fn run(args: &Args, ctx: &Context) -> Result<(), Error> {
    let mut inputs: Vec<Loaded> = Vec::new();
    for f in &args.files {
        inputs.extend(load_all(f, ctx)?);
    }
    let refs: Vec<&Loaded> = inputs.iter().collect();
    let frames = same_frames(&refs)?;
    let unit = output_unit(args.units, &refs);
    let estimates: Vec<Estimate> = inputs
        .iter()
        .map(|l| Estimate {
            id: &l.id,
            se3_mm: &l.record.se3,
        })
        .collect();
    let frames = frames.as_ref().map(|(p, c)| (p.as_str(), c.as_str()));
    let out = average_estimates(&estimates, frames, args.method, unit)?;
    for w in &out.warnings {
        eprintln!("warning: {w}");
    }
    if let Some(path) = &args.out {
        if out.mean.frames().is_none() {
            return Err(frames_needed("the output file"));
        }
        let read: Vec<&Path> = inputs.iter().map(|l| l.path.as_path()).collect();
        output::write_transform_out(path, &out.mean.0, &read)?;
        eprintln!("wrote the mean to {}", path.display());
    }
    if args.json {
        print!("{}", output::json_of(&out));
    } else {
        print!("{}", average_text(&out));
    }
    Ok(())
}

fn average_text(out: &AverageOut) -> String {
    let mean = &out.mean.0;
    let unit = mean.units;
    let n = out.spread.inputs.len();
    let title = match out.mean.frames() {
        Some((p, c)) => format!("{p}_from_{c}, {} mean of {n}", out.method),
        None => format!("{} mean of {n}", out.method),
    };
    let mut s = output::transform_text(&title, &mean.se3_mm(), unit);
    let width = out
        .spread
        .inputs
        .iter()
        .map(|d| d.id.chars().count())
        .max()
        .unwrap_or(0)
        .max(22);
    s += &format!(
        "\n  {:<width$}  rotation (deg)  translation ({unit})\n",
        "deviation from the mean"
    );
    for d in &out.spread.inputs {
        s += &format!(
            "  {:<width$}  {:>14.4}  {:>16.4}\n",
            d.id, d.rotation_deg, d.translation
        );
    }
    s += &format!(
        "  {:<width$}  {:>14.4}  {:>16.4}\n",
        "rms", out.spread.rms_rotation_deg, out.spread.rms_translation
    );
    s
}
