//! `handeye board-pose`: camera_from_board of each image, with known intrinsics.

use std::path::{Path, PathBuf};

use handeye::Error;
use handeye::InputError;
use handeye::board::BoardSpec;
use handeye::camera::board_poses::board_poses;
use handeye::camera::{BoardPose, read_camera_file};
use handeye::io::{LengthUnit, checked_value, transform_to_json, write_output};
use serde_json::{Map, Value};

use crate::cmd::images::{self, DetectArgs};
use crate::output;

#[derive(clap::Args)]
pub struct Args {
    /// The board: chessboard:COLSxROWS:SQUARE (inner corners, square side in mm or with a unit) or
    /// charuco:COLSxROWS:SQUARE:MARKER:DICT (squares, as OpenCV's CharucoBoard).
    #[arg(long, value_name = "SPEC")]
    board: BoardSpec,
    /// The camera: OpenCV YAML, ROS camera_info YAML, JSON (as `handeye intrinsics` writes) or ViSP XML.
    #[arg(long, value_name = "CAMERA_FILE")]
    camera: PathBuf,
    /// Image files.
    #[arg(required = true, value_name = "IMAGES")]
    images: Vec<PathBuf>,
    /// Length unit of the output transforms.
    #[arg(long, value_name = "mm|m", default_value = "mm")]
    units: LengthUnit,
    /// Print one JSON document on stdout instead of text.
    #[arg(long)]
    json: bool,
    /// Write the poses to this transform file (one image: one transform; several: a map from
    /// image file name to camera_from_board, for `handeye static --camera-from-board FILE#name`).
    /// Written only if every image gives a pose.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    #[command(flatten)]
    detect: DetectArgs,
}

pub fn run(args: &Args) -> Result<(), Error> {
    // The board is checked before the camera file is read.
    args.board.object_points()?;
    let camera = read_camera_file(&args.camera)?.camera;
    if let Some(w) = handeye::camera::square_size_warning(&args.board) {
        eprintln!("warning: {w}");
    }
    let results = images::detect_all(&args.images, &args.board, &args.detect)?;
    images::warn_ambiguous(&results, &args.board);
    let name = args.camera.display().to_string();
    let p = board_poses(&results, &camera, &name, &args.board, args.units)?;
    for w in &p.warnings {
        eprintln!("warning: {w}");
    }
    let json = checked_value(&p.document)?;
    if args.json {
        print!("{}", output::json_text(&json));
    } else {
        print_poses(&p.poses, args.units);
    }
    if let Some(e) = images::unreadable(&results) {
        return Err(e);
    }
    if !p.failures.is_empty() {
        return Err(InputError::new(format!(
            "no board pose for {} image(s):\n  {}",
            p.failures.len(),
            p.failures.join("\n  ")
        ))
        .help(if args.out.is_some() {
            "nothing was written; remove these images or fix them"
        } else {
            "the other images' poses are printed above"
        })
        .into());
    }
    if let Some(path) = &args.out {
        let mut read = vec![args.camera.as_path()];
        read.extend(args.images.iter().map(PathBuf::as_path));
        write_poses(path, &p.poses, args.units, &read)?;
    }
    Ok(())
}

/// Each pose as text: the transform, its fit and σ, the mirrored planar solution.
fn print_poses(poses: &[(String, BoardPose)], unit: LengthUnit) {
    for (key, pose) in poses {
        print!(
            "{}",
            output::transform_text(&format!("{key}: camera_from_board"), &pose.camera_from_board, unit)
        );
        print!("  RMS reprojection error {:.4} px", pose.rms_px);
        if let Some((r, t)) = pose.std_devs() {
            let s = 1.0 / unit.in_mm();
            print!(
                "; σ rotation [{:.4}, {:.4}, {:.4}]°, σ translation [{:.4}, {:.4}, {:.4}] {unit}",
                r.x,
                r.y,
                r.z,
                t.x * s,
                t.y * s,
                t.z * s,
            );
        }
        println!();
        match pose.alternative {
            Some((_, rms)) => println!(
                "  mirrored planar solution: RMS {rms:.4} px{}\n",
                if pose.ambiguous { " (ambiguous)" } else { "" }
            ),
            None => println!("  mirrored planar solution: none (unambiguous)\n"),
        }
    }
}

/// `--out`: one pose as a transform file; several as a map from image name to transform; never
/// written over one of the `inputs`.
fn write_poses(path: &Path, poses: &[(String, BoardPose)], unit: LengthUnit, inputs: &[&Path]) -> Result<(), Error> {
    let transform = |pose: &BoardPose| transform_to_json(Some("camera"), Some("board"), &pose.camera_from_board, unit);
    let text = if let [(_, pose)] = poses {
        output::json_text(&transform(pose)?)
    } else {
        let mut map = Map::new();
        map.insert("units".into(), Value::String(unit.name().into()));
        for (key, pose) in poses {
            map.insert(key.clone(), transform(pose)?);
        }
        output::json_text(&Value::Object(map))
    };
    write_output(path, text.as_bytes(), inputs)?;
    eprintln!("wrote {} pose(s) to {}", poses.len(), path.display());
    Ok(())
}
