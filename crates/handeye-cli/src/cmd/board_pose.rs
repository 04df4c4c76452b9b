//! `handeye board-pose`: camera_from_board of each image, with known intrinsics.

use std::path::PathBuf;

use handeye::Error;
use handeye::InputError;
use handeye::board::BoardSpec;
use handeye::camera::output::{BoardPosesOut, ImagePoseOut};
use handeye::camera::read_camera_file;
use handeye::camera::{BoardPose, board_pose};
use handeye::io::{LengthUnit, transform_to_json, write_atomic};
use serde_json::{Map, Value, json};

use crate::cmd::images::{self, DetectArgs};
use crate::output;

#[derive(clap::Args)]
pub struct Args {
    /// The board: chessboard:COLSxROWS:SQUARE (inner corners, square side in mm or with a unit).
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
    let object = args.board.object_points()?;
    let camera_file = read_camera_file(&args.camera)?;
    let camera = camera_file.camera;
    if let Some(w) = handeye::camera::square_size_warning(&args.board) {
        eprintln!("warning: {w}");
    }
    let results = images::detect_all(&args.images, &args.board, &args.detect)?;
    images::warn_ambiguous(&results, &args.board);
    let mut failures: Vec<String> = Vec::new();
    let mut entries = Vec::new();
    let mut poses: Vec<(String, BoardPose)> = Vec::new();
    let names: Vec<String> = results
        .iter()
        .map(|d| {
            d.path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default()
        })
        .collect();
    let unique = names.iter().enumerate().all(|(i, n)| !names[..i].contains(n));
    for (d, name) in results.iter().zip(&names) {
        let key = if unique {
            name.clone()
        } else {
            d.path.display().to_string()
        };
        let path = d.path.display().to_string();
        let mut entry = ImagePoseOut::without_pose(&path, d.found());
        if let Err(why) = handeye::camera::usable_for_pose(d, &camera) {
            let text = match &why {
                handeye::camera::Unusable::Size { .. } => why.to_string(),
                handeye::camera::Unusable::Partial => {
                    "only part of the board is visible, so the board frame is unknown".to_string()
                }
                _ => images::status_text(d),
            };
            failures.push(format!("{}: {text}", d.path.display()));
            match why {
                handeye::camera::Unusable::Size { .. } => {
                    entry.error = Some("image size differs from the camera's".into())
                }
                handeye::camera::Unusable::Partial => entry.reason = Some("partial board".into()),
                _ => entry.reason = Some(text),
            }
            entries.push(entry);
            continue;
        }
        match board_pose(&camera, &object, &d.points()) {
            Ok(pose) => {
                if pose.ambiguous {
                    eprintln!(
                        "warning: {}: the mirrored planar pose fits almost as well (RMS {:.3} vs {:.3} px): tilt the board more or move closer",
                        d.path.display(),
                        pose.alternative.map(|a| a.1).unwrap_or(f64::NAN),
                        pose.rms_px
                    );
                }
                if let Some(w) = handeye::camera::reprojection_warning(&pose) {
                    eprintln!("warning: {}: {w}", d.path.display());
                }
                entries.push(ImagePoseOut::with_pose(&path, &key, d.ambiguous, &pose, args.units)?);
                poses.push((key, pose));
            }
            Err(err) => {
                failures.push(format!("{}: {err}", d.path.display()));
                entry.error = Some(err.to_string());
                entries.push(entry);
            }
        }
    }
    if args.json {
        print!(
            "{}",
            output::json_of(&BoardPosesOut {
                camera: args.camera.display().to_string(),
                images: entries,
            })
        );
    } else {
        for (key, pose) in &poses {
            print!(
                "{}",
                output::transform_text(
                    &format!("{key}: camera_from_board"),
                    &pose.camera_from_board,
                    args.units
                )
            );
            print!("  RMS reprojection error {:.4} px", pose.rms_px);
            if let Some((r, t)) = pose.std_devs() {
                let s = 1.0 / args.units.in_mm();
                print!(
                    "; σ rotation [{:.4}, {:.4}, {:.4}]°, σ translation [{:.4}, {:.4}, {:.4}] {}",
                    r.x,
                    r.y,
                    r.z,
                    t.x * s,
                    t.y * s,
                    t.z * s,
                    args.units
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
    if let Some(e) = images::unreadable(&results) {
        return Err(e);
    }
    if !failures.is_empty() {
        return Err(InputError::new(format!(
            "no board pose for {} image(s):\n  {}",
            failures.len(),
            failures.join("\n  ")
        ))
        .help(if args.out.is_some() {
            "nothing was written; remove these images or fix them"
        } else {
            "the other images' poses are printed above"
        })
        .into());
    }
    if let Some(path) = &args.out {
        let text = if let [(_, pose)] = poses.as_slice() {
            output::json_text(&transform_to_json(
                Some("camera"),
                Some("board"),
                &pose.camera_from_board,
                args.units,
            )?)
        } else {
            let mut map = Map::new();
            map.insert("units".into(), json!(args.units.name()));
            for (key, pose) in &poses {
                map.insert(
                    key.clone(),
                    transform_to_json(Some("camera"), Some("board"), &pose.camera_from_board, args.units)?,
                );
            }
            output::json_text(&Value::Object(map))
        };
        write_atomic(path, text.as_bytes())?;
        eprintln!("wrote {} pose(s) to {}", poses.len(), path.display());
    }
    Ok(())
}
