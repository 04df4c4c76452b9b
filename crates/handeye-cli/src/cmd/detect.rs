//! `handeye detect`: find the board in images and print the corners.

use std::path::{Path, PathBuf};

use handeye::Error;
use handeye::InputError;
use handeye::board::output::CornerFileOut;
use handeye::board::{BoardDetection, BoardSpec};
use handeye::io::{OutputSet, checked_value};

use crate::cmd::images::{self, DetectArgs};
use crate::output;

#[derive(clap::Args)]
pub struct Args {
    /// The board: chessboard:COLSxROWS[:SQUARE] (inner corners; the square size is optional here) or
    /// charuco:COLSxROWS:SQUARE:MARKER:DICT (squares, as OpenCV's CharucoBoard).
    #[arg(long, value_name = "SPEC")]
    board: BoardSpec,
    /// Image files (PNG, JPEG, TIFF, BMP; 8 or 16 bit).
    #[arg(required = true, value_name = "IMAGES")]
    images: Vec<PathBuf>,
    /// Print one JSON document on stdout instead of text.
    #[arg(long)]
    json: bool,
    /// Write each image with its corners and board axes drawn to this directory (PNG).
    #[arg(long, value_name = "DIR")]
    overlay: Option<PathBuf>,
    #[command(flatten)]
    detect: DetectArgs,
}

pub fn run(args: &Args) -> Result<(), Error> {
    if let Some(dir) = &args.overlay
        && !dir.is_dir()
    {
        return Err(InputError::new("the overlay directory does not exist")
            .file(dir)
            .help("create it first")
            .into());
    }
    let results = images::detect_all(&args.images, &args.board, &args.detect)?;
    images::warn_ambiguous(&results, &args.board);
    let overlays = args
        .overlay
        .as_deref()
        .map(|dir| overlays(dir, &results, args))
        .transpose()?;
    if args.json {
        let doc = CornerFileOut::new(&args.board, &results);
        print!("{}", output::json_text(&checked_value(&doc)?));
    } else {
        let width = results
            .iter()
            .map(|d| d.path.display().to_string().chars().count())
            .max()
            .unwrap_or(0);
        for d in &results {
            let sharp = d
                .sharpness_px
                .map(|s| format!("  edge width {s:.2} px"))
                .unwrap_or_default();
            let noise = d.noise_sigma.map(|s| format!("  noise {s:.1}")).unwrap_or_default();
            println!(
                "{:<width$}  {:>3} corners  {}{sharp}{noise}",
                d.path.display(),
                d.corners.len(),
                images::status_text(d)
            );
        }
        let found = results.iter().filter(|d| d.found()).count();
        println!("board found in {found} of {} images", results.len());
    }
    if let Some(e) = images::unreadable(&results) {
        return Err(e);
    }
    if !results.iter().any(|d| d.found()) {
        return Err(Error::degenerate(
            "a board",
            format!("no image shows {} (reasons above); check --board", args.board),
        ));
    }
    // Written last: a command that fails writes nothing.
    if let Some(set) = overlays {
        set.commit()?;
    }
    Ok(())
}

/// The overlays of the images where the board was found, checked, to be written together (or
/// none), never over an image (two images with the same name are refused: their overlays would
/// share a path).
fn overlays(dir: &Path, results: &[BoardDetection], args: &Args) -> Result<OutputSet, Error> {
    let mut set = OutputSet::new();
    for d in results.iter().filter(|d| d.found()) {
        set.add(images::overlay_path(dir, d), images::overlay_png(d, &args.board)?);
    }
    for image in &args.images {
        set.protect(image);
    }
    set.check()?;
    Ok(set)
}
