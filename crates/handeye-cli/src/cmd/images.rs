//! Shared by `detect`, `intrinsics` and `board-pose`: running the detector over the images with a
//! progress bar, the per-image JSON, and overlays.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use handeye::Error;
use handeye::InputError;
use handeye::board::{BoardDetection, BoardSpec, CalibTargetsDetector, DetectOptions, DetectStatus, detect_files};
use image::{Rgb, RgbImage};
use indicatif::{ProgressBar, ProgressStyle};

/// Detection flags shared by the image commands.
#[derive(clap::Args)]
pub struct DetectArgs {
    /// Use boards of which only a part is visible (corner labels are then relative to the
    /// visible part: fine for intrinsics, refused for board poses).
    #[arg(long)]
    pub allow_partial: bool,
    /// Keep the detector's corner positions (no f64 re-refinement).
    #[arg(long)]
    pub no_refine: bool,
    /// Fewest corners, not all on one line, a ChArUco view needs to be used (chessboards: ignored).
    #[arg(long, value_name = "N", default_value_t = handeye::board::detect::DEFAULT_MIN_CORNERS)]
    pub min_corners: usize,
}

/// The detector's option fields, as the image commands' flags (in the reasons of boards not
/// found).
const FLAGS: [(&str, &str); 3] = [
    ("allow_partial", "--allow-partial"),
    ("min_corners", "--min-corners"),
    ("board", "--board"),
];

/// Detect the board in every image, with a progress bar on a terminal. Refuses an empty or
/// duplicated list; a path given twice would make two results with one key. The reasons of
/// boards not found name the flags.
pub fn detect_all(paths: &[PathBuf], board: &BoardSpec, args: &DetectArgs) -> Result<Vec<BoardDetection>, Error> {
    if paths.is_empty() {
        return Err(InputError::new("no images given")
            .help("list the image files after the options")
            .into());
    }
    for (i, p) in paths.iter().enumerate() {
        if paths[..i].contains(p) {
            return Err(InputError::new("the image is given twice")
                .file(p)
                .help("give each image once")
                .into());
        }
    }
    let options = DetectOptions {
        allow_partial: args.allow_partial,
        refine_window: if args.no_refine {
            None
        } else {
            Some(handeye::board::detect::DEFAULT_REFINE_WINDOW)
        },
        min_corners: args.min_corners,
        ..DetectOptions::default()
    };
    let bar = if std::io::stderr().is_terminal() && paths.len() > 1 {
        let b = ProgressBar::new(paths.len() as u64);
        b.set_style(
            ProgressStyle::with_template("{bar:30} {pos}/{len} images {elapsed}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b
    } else {
        ProgressBar::hidden()
    };
    let detector = CalibTargetsDetector::default();
    let mut results = detect_files(paths, board, &detector, &options, &|_| bar.inc(1));
    bar.finish_and_clear();
    for d in &mut results {
        if let DetectStatus::NotFound(why) = &mut d.status {
            *why = handeye::error::rename_options(why, &FLAGS);
        }
    }
    Ok(results)
}

/// The error for images that could not be read (exit code 2), if any.
pub fn unreadable(results: &[BoardDetection]) -> Option<Error> {
    let bad: Vec<String> = results
        .iter()
        .filter_map(|d| match &d.status {
            DetectStatus::Unreadable(e) => Some(e.to_string()),
            _ => None,
        })
        .collect();
    (!bad.is_empty()).then(|| {
        InputError::new(format!(
            "{} image(s) could not be read:\n  {}",
            bad.len(),
            bad.join("\n  ")
        ))
        .help("the other images' results are printed above")
        .into()
    })
}

/// Warn once for views whose labelling is the image-based choice of a symmetric board.
pub fn warn_ambiguous(results: &[BoardDetection], board: &BoardSpec) {
    let ambiguous: Vec<String> = results
        .iter()
        .filter(|d| d.found() && d.ambiguous)
        .map(|d| d.path.display().to_string())
        .collect();
    if !ambiguous.is_empty() {
        eprintln!(
            "warning: {board} looks the same after a half turn, so corner (0, 0) of {} view(s) was chosen from the image \
             (nearest its top-left), not from the board: do not combine these views with views at a different camera roll \
             ({}); a board with an odd × even number of squares avoids this",
            ambiguous.len(),
            ambiguous.join(", ")
        );
    }
}

/// The status of a detection as text.
pub use handeye::camera::board_poses::status_text;

/// The overlay's path: `dir/<stem>.png` for the image `d.path`.
pub fn overlay_path(dir: &Path, d: &BoardDetection) -> PathBuf {
    let stem = d
        .path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "image".into());
    dir.join(format!("{stem}.png"))
}

/// Draw the corners (circles, (0, 0) larger), the grid lines and the board axes (x red, y green)
/// on the image; the PNG's bytes.
pub fn overlay_png(d: &BoardDetection, board: &BoardSpec) -> Result<Vec<u8>, Error> {
    let img = handeye::board::image::read_gray(&d.path)?;
    let mut rgb: RgbImage = image::DynamicImage::ImageLuma8(img).to_rgb8();
    let at = |c: usize, r: usize| d.corners.iter().find(|k| k.col == c && k.row == r).map(|k| k.position);
    let pt = |p: nalgebra::Point2<f64>| (p.x as f32, p.y as f32);
    for k in &d.corners {
        if let Some(q) = at(k.col + 1, k.row) {
            imageproc::drawing::draw_line_segment_mut(&mut rgb, pt(k.position), pt(q), Rgb([255, 200, 0]));
        }
        if let Some(q) = at(k.col, k.row + 1) {
            imageproc::drawing::draw_line_segment_mut(&mut rgb, pt(k.position), pt(q), Rgb([255, 200, 0]));
        }
    }
    for k in &d.corners {
        let (x, y) = (k.position.x.round() as i32, k.position.y.round() as i32);
        imageproc::drawing::draw_hollow_circle_mut(&mut rgb, (x, y), 3, Rgb([0, 160, 255]));
    }
    if let Some(o) = at(0, 0) {
        let (x, y) = (o.x.round() as i32, o.y.round() as i32);
        imageproc::drawing::draw_hollow_circle_mut(&mut rgb, (x, y), 7, Rgb([255, 0, 255]));
        for (axis, colour) in [
            ((board.cols.saturating_sub(1).min(3), 0), Rgb([255, 0, 0])),
            ((0, board.rows.saturating_sub(1).min(3)), Rgb([0, 220, 0])),
        ] {
            if let Some(q) = at(axis.0, axis.1) {
                for off in [-1.0f32, 0.0, 1.0] {
                    imageproc::drawing::draw_line_segment_mut(
                        &mut rgb,
                        (o.x as f32 + off, o.y as f32),
                        (q.x as f32 + off, q.y as f32),
                        colour,
                    );
                }
            }
        }
    }
    let mut bytes = std::io::Cursor::new(Vec::new());
    rgb.write_to(&mut bytes, image::ImageFormat::Png)
        .map_err(|e| InputError::new(format!("cannot encode the overlay: {e}")).file(&d.path))?;
    Ok(bytes.into_inner())
}
