//! `handeye static`: paper eq. 2–4.

use std::path::PathBuf;

use clap::ArgGroup;
use handeye::Error;
use handeye::InputError;
use handeye::chain;
use handeye::geometry::{Board, Camera, Flange, Tracker, Transform, World};
use handeye::io::LengthUnit;
use handeye::io::TransformOut;
use handeye::io::output::{InputOut, StaticChainOut};

use crate::inputs::{Context, Loaded, load_typed, output_unit};
use crate::output;

#[derive(clap::Args)]
#[command(group(ArgGroup::new("board").required(true).args(["tracker_from_world", "tracker_from_board"])))]
pub struct Args {
    /// tracker_from_flange: the flange frame measured by the tracker (paper eq. 6). FILE or FILE#name.
    #[arg(long, value_name = "FILE")]
    tracker_from_flange: String,
    /// tracker_from_world: the block (world) frame measured by the tracker (eq. 5).
    #[arg(long, value_name = "FILE", requires = "world_from_board")]
    tracker_from_world: Option<String>,
    /// world_from_board: the board in the world frame (eq. 7).
    #[arg(long, value_name = "FILE", requires = "tracker_from_world")]
    world_from_board: Option<String>,
    /// tracker_from_board: the board measured by the tracker directly (replaces the world pair).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["tracker_from_world", "world_from_board"])]
    tracker_from_board: Option<String>,
    /// camera_from_board: the board pose seen by the camera (eq. 8).
    #[arg(long, value_name = "FILE")]
    camera_from_board: String,
    /// Length unit of the result (default: the inputs' unit).
    #[arg(long, value_name = "mm|m")]
    units: Option<LengthUnit>,
    /// Print one JSON document on stdout instead of text.
    #[arg(long)]
    json: bool,
    /// Also write flange_from_camera to this transform file (JSON, or YAML by extension).
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
}

pub fn run(args: &Args, ctx: &Context) -> Result<(), Error> {
    let (tracker_from_flange, l_flange) = load_typed::<Tracker, Flange>(&args.tracker_from_flange, ctx)?;
    let (camera_from_board, l_camera) = load_typed::<Camera, Board>(&args.camera_from_board, ctx)?;
    let (tracker_from_board, board_inputs): (Transform<Tracker, Board>, Vec<(&str, Loaded)>) = match (
        &args.tracker_from_board,
        &args.tracker_from_world,
        &args.world_from_board,
    ) {
        (Some(tb), None, None) => {
            let (t, l) = load_typed::<Tracker, Board>(tb, ctx)?;
            (t, vec![("tracker_from_board", l)])
        }
        (None, Some(tw), Some(wb)) => {
            let (t_w, l_w) = load_typed::<Tracker, World>(tw, ctx)?;
            let (w_b, l_b) = load_typed::<World, Board>(wb, ctx)?;
            (
                chain::tracker_from_board(&t_w, &w_b),
                vec![("tracker_from_world", l_w), ("world_from_board", l_b)],
            )
        }
        _ => {
            return Err(InputError::new(
                "give either --tracker-from-board, or both --tracker-from-world and --world-from-board",
            )
            .into());
        }
    };
    let flange_from_camera = chain::flange_from_camera(&tracker_from_flange, &tracker_from_board, &camera_from_board);

    let mut all: Vec<(&str, &Loaded)> = vec![("tracker_from_flange", &l_flange), ("camera_from_board", &l_camera)];
    all.extend(board_inputs.iter().map(|(k, l)| (*k, l)));
    let unit = output_unit(args.units, &all.iter().map(|(_, l)| *l).collect::<Vec<_>>());
    let name = Transform::<Flange, Camera>::name();

    if let Some(path) = &args.out {
        output::write_transform(path, "flange", "camera", flange_from_camera.se3(), unit)?;
        eprintln!("wrote {name} to {}", path.display());
    }
    if args.json {
        let doc = StaticChainOut {
            flange_from_camera: TransformOut::new("flange", "camera", flange_from_camera.se3(), unit)?,
            tracker_from_board: TransformOut::new("tracker", "board", tracker_from_board.se3(), unit)?,
            inputs: all.iter().map(|(k, l)| InputOut::new(k, &l.id, &l.record)).collect(),
        };
        print!("{}", output::json_of(&doc));
    } else {
        for (k, l) in &all {
            if let Some(r) = &l.record.rigidity {
                println!(
                    "{k:<20} {}  (rotation {:.1e} from orthonormal, projected: largest change {:.1e})",
                    l.id, r.orthogonality_error, r.correction
                );
            } else {
                println!("{k:<20} {}", l.id);
            }
        }
        println!();
        print!("{}", output::transform_text(&name, flange_from_camera.se3(), unit));
    }
    Ok(())
}
