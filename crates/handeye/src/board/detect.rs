//! Chessboard detection (feature `images`): an adapter trait over corner-grid detectors, the
//! calib-targets implementation, and the per-image pipeline (decode → grid → canonical labels →
//! sharpness) run in parallel over files with results keyed by path.

use std::path::{Path, PathBuf};

use calib_targets::chessboard::{ChessboardDetector, ChessboardParams};
use calib_targets::detect::{self as ct, DetectorConfig, ImageRefiner};
use image::GrayImage;
use nalgebra::Point2;
use rayon::prelude::*;

use crate::board::charuco::{detect_charuco_corners, drop_inconsistent, non_collinear};
use crate::board::chess::CoarseToFine;
use crate::board::image::{bilinear, read_gray};
use crate::board::label::{BoardCorner, GridCorner, LabelError, Labelling, label_grid};
use crate::board::repair::{confirm_corner, grow_grid, predict_corner};
use crate::board::spec::{BoardSpec, CharucoMarkers};
use crate::board::subpixel::{asymmetry, noise_adaptive_smoothing, refine_corner_smoothed};
use crate::error::InputError;

/// A detector of a chessboard corner grid, labelled relative to the image (any origin and
/// orientation: [`label_grid`] makes the labels canonical).
///
/// A detector may have several passes, fastest first: [`detect_board`] runs the next one only
/// while the previous ones gave no complete board.
pub trait CornerDetector: Sync {
    /// A short name for reports (`calib-targets 0.16.1, ChESS + saddle point`).
    fn name(&self) -> String;
    /// Number of passes for an image of `width × height` px (at least 1).
    fn passes(&self, _width: u32, _height: u32) -> usize {
        1
    }
    /// The largest grid of chessboard corners that pass `pass` (`0..passes`) finds in the image;
    /// empty if there is none.
    fn detect_grid_pass(&self, image: &GrayImage, pass: usize) -> Vec<GridCorner>;
    /// The largest grid found by the first (fastest) pass.
    fn detect_grid(&self, image: &GrayImage) -> Vec<GridCorner> {
        self.detect_grid_pass(image, 0)
    }
}

/// calib-targets 0.16.1 (ChESS corners, Delaunay grid) with its saddle-point refiner switched
/// on: its default centre-of-mass refiner is biased by about 0.1 px.
///
/// ChESS corners are seeded on a coarse pyramid level and refined in the full image, so the
/// coarse level sets the cost (on 640 × 480 images a quarter-resolution seed level takes 35 %
/// fewer instructions than half resolution; the corners found are the same to the last bit,
/// since their positions come from the full image) and the smallest squares found (about 8 px
/// at the seed level). The passes, each run only while no complete board was found: seeds at a
/// quarter of the resolution (squares from about 32 px), at half (from about 16 px), then every
/// pixel (a single scale, about 2.5 × the time of the half-resolution pass at 640 × 480). A pass
/// whose seed level would be the same as an earlier pass's is skipped. The seeded passes' corners
/// come from our own stage-by-stage run of chess-corners' pyramid pass (`target::chess`; the same
/// corners, bit for bit, in about a third of the time); the single-scale pass is calib-targets'.
#[derive(Debug, Clone)]
pub struct CalibTargetsDetector {
    chess: DetectorConfig,
    params: ChessboardParams,
    /// Seed-level downscale factors tried, in order (1 = single scale).
    scales: Vec<u32>,
}

/// Smallest side of a seed level, px: as calib-targets' default pyramid, but 120 so that a
/// 640 × 480 image is seeded at 160 × 120 like larger images at a quarter of their size.
const MIN_SEED_LEVEL: usize = 120;

impl Default for CalibTargetsDetector {
    fn default() -> Self {
        Self {
            chess: ct::default_chess_config().with_refiner(ImageRefiner::saddle_point()),
            params: ChessboardParams::default(),
            scales: vec![4, 2, 1],
        }
    }
}

impl CalibTargetsDetector {
    /// Single-scale corner detection only (the slowest pass, which finds the smallest squares).
    pub fn single_scale(self) -> Self {
        self.with_seed_scales(&[1])
    }

    /// The passes' seed-level downscale factors, in order (each rounded down to a power of two,
    /// at least 1; default `[4, 2, 1]`).
    pub fn with_seed_scales(mut self, scales: &[u32]) -> Self {
        let scales: Vec<u32> = scales
            .iter()
            .map(|&s| {
                if s <= 1 {
                    1
                } else {
                    1 << (31 - s.leading_zeros()).min(5)
                }
            })
            .collect();
        self.scales = if scales.is_empty() { vec![1] } else { scales };
        self
    }

    /// The saddle-point refiner with a fit window of `(2·radius + 1)²` pixels (default 2).
    pub fn with_saddle_radius(radius: u32) -> Self {
        let mut saddle = chess_corners::SaddlePointConfig::default();
        saddle.radius = radius.clamp(1, 20) as i32;
        let mut d = Self::default();
        d.chess = d.chess.with_refiner(ImageRefiner::SaddlePoint(saddle));
        d
    }

    /// The seed-level downscale factors of the passes for an image of `width × height`: the
    /// configured ones as the pyramid would realize them (a level is built only while both sides
    /// stay at least [`MIN_SEED_LEVEL`]), without repeats.
    fn effective_scales(&self, width: u32, height: u32) -> Vec<u32> {
        let mut out: Vec<u32> = Vec::new();
        for &s in &self.scales {
            let mut f = 1;
            let (mut w, mut h) = (width as usize, height as usize);
            while f < s && w / 2 >= MIN_SEED_LEVEL && h / 2 >= MIN_SEED_LEVEL {
                f *= 2;
                w /= 2;
                h /= 2;
            }
            if !out.contains(&f) {
                out.push(f);
            }
        }
        out
    }

    fn config_for(&self, scale: u32) -> DetectorConfig {
        let multiscale = if scale <= 1 {
            chess_corners::MultiscaleConfig::SingleScale
        } else {
            // levels = log2(scale) + 1: the base and one level per halving.
            let levels = (scale.trailing_zeros() + 1) as u8;
            chess_corners::MultiscaleConfig::pyramid(levels, MIN_SEED_LEVEL, 3)
        };
        self.chess.with_multiscale(multiscale)
    }
}

impl CornerDetector for CalibTargetsDetector {
    fn name(&self) -> String {
        "calib-targets 0.16.1 (ChESS corners seeded at 1/4, 1/2, then full resolution; saddle-point refiner)".into()
    }

    fn passes(&self, width: u32, height: u32) -> usize {
        self.effective_scales(width, height).len()
    }

    fn detect_grid_pass(&self, image: &GrayImage, pass: usize) -> Vec<GridCorner> {
        match self.effective_scales(image.width(), image.height()).get(pass) {
            Some(&scale) => self.grid_with(image, scale),
            None => Vec::new(),
        }
    }
}

impl CalibTargetsDetector {
    /// The grid of one pass: seeded at `1/scale` resolution by our [`CoarseToFine`] pass where
    /// it reproduces chess-corners' (always, with the configs this type makes), else by
    /// calib-targets' own corner pass; then calib-targets' grid stage.
    fn grid_with(&self, image: &GrayImage, scale: u32) -> Vec<GridCorner> {
        if image.width() < 16 || image.height() < 16 {
            return Vec::new();
        }
        let chess = self.config_for(scale);
        let fast = (scale > 1).then(|| CoarseToFine::new(&chess)).flatten();
        // The detector is third-party code: a panic on an odd image is a miss, not a crash.
        let found = std::panic::catch_unwind(|| match &fast {
            Some(pass) => {
                let corners = pass.corners(image.as_raw(), image.width() as usize, image.height() as usize, scale);
                ChessboardDetector::new(self.params.clone())
                    .ok()
                    .and_then(|d| d.detect(&corners))
                    .ok_or(())
            }
            None => ct::detect_chessboard(image, &chess, &self.params).map_err(|_| ()),
        });
        match found {
            Ok(Ok(d)) => d
                .corners
                .iter()
                .map(|c| GridCorner {
                    i: c.grid.u,
                    j: c.grid.v,
                    position: Point2::new(c.position.x as f64, c.position.y as f64),
                    covariance: c.position_covariance.map(|p| [p.xx as f64, p.xy as f64, p.yy as f64]),
                })
                .collect(),
            _ => Vec::new(),
        }
    }
}

/// Options of [`detect_board`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DetectOptions {
    /// Accept a grid smaller than the board (labels then relative to the visible part).
    pub allow_partial: bool,
    /// Re-refine every corner in f64 ([`crate::board::subpixel`]) with a window of this fraction
    /// of the distance to the nearest neighbouring corner (half-size clamped to 2.5 px –
    /// [`MAX_REFINE_HALF_WINDOW`]);
    /// `None` keeps the detector's positions.
    pub refine_window: Option<f64>,
    /// Gaussian pre-smoothing of the f64 refinement, px: `None` (the default) chooses it from
    /// the image's measured noise ([`crate::board::subpixel::noise_adaptive_smoothing`]), `Some(0.0)`
    /// never smooths.
    pub refine_smoothing: Option<f64>,
    /// Fewest non-collinear corners a ChArUco view needs to count as found (default 6, at
    /// least 1); chessboards ignore it.
    pub min_corners: usize,
}

impl Default for DetectOptions {
    fn default() -> Self {
        Self {
            allow_partial: false,
            refine_window: Some(DEFAULT_REFINE_WINDOW),
            refine_smoothing: None,
            min_corners: DEFAULT_MIN_CORNERS,
        }
    }
}

/// Default of [`DetectOptions::min_corners`].
pub const DEFAULT_MIN_CORNERS: usize = 6;

pub use crate::board::repair::{DEFAULT_REFINE_WINDOW, MAX_REFINE_HALF_WINDOW};

/// What was found in one image.
#[derive(Debug, Clone, PartialEq)]
pub enum DetectStatus {
    /// The board was found (every corner, or part of it with `allow_partial`).
    Found,
    /// The image was read but holds no usable board; the reason says why.
    NotFound(String),
    /// The image could not be read or decoded.
    Unreadable(InputError),
}

/// The detection result of one image.
#[derive(Debug, Clone, PartialEq)]
pub struct BoardDetection {
    /// The image file (the key of the result).
    pub path: PathBuf,
    /// Found, not found, or unreadable.
    pub status: DetectStatus,
    /// Image width, px (0 if unreadable).
    pub width: u32,
    /// Image height, px.
    pub height: u32,
    /// Corners in board coordinates, row-major from (0, 0) (empty unless found).
    pub corners: Vec<BoardCorner>,
    /// Every corner of the board is in `corners`.
    pub complete: bool,
    /// The labelling could not be decided from the image (symmetric board): see
    /// [`crate::board::label`].
    pub ambiguous: bool,
    /// Sharpness: median 10–90 % width of the edges between adjacent corners, px (as OpenCV's
    /// `estimateChessboardSharpness`; about 1–2 px is sharp, above 3 px blurred).
    pub sharpness_px: Option<f64>,
    /// Corners the detector returned before labelling.
    pub detected_corners: usize,
    /// Noise of the image on the board, grey levels (standard deviation; [`board_noise`]);
    /// `None` where the squares are too small to measure it.
    pub noise_sigma: Option<f64>,
}

impl BoardDetection {
    /// `true` if the board was found.
    pub fn found(&self) -> bool {
        self.status == DetectStatus::Found
    }

    /// Corner positions, row-major (for a complete view, index `row·cols + col`).
    pub fn points(&self) -> Vec<Point2<f64>> {
        self.corners.iter().map(|c| c.position).collect()
    }

    /// Each corner's ChArUco id ([`BoardSpec::corner_id`]) in the order of [`Self::points`], on
    /// a ChArUco board; `None` on a chessboard (its labels are positions, not ids).
    pub fn charuco_ids(&self, board: &BoardSpec) -> Option<Vec<usize>> {
        board
            .charuco_markers()
            .map(|_| self.corners.iter().map(|c| board.corner_id(c.col, c.row)).collect())
    }

    /// The board-frame point (mm, [`BoardSpec::object_points`]) of each corner, by its label, in
    /// the order of [`Self::points`]; an error without a square size.
    pub fn object_points(&self, board: &BoardSpec) -> Result<Vec<nalgebra::Point3<f64>>, InputError> {
        let all = board.object_points()?;
        Ok(self
            .corners
            .iter()
            .filter_map(|c| all.get(board.corner_id(c.col, c.row)).copied())
            .collect())
    }

    fn empty(path: &Path, status: DetectStatus, width: u32, height: u32) -> Self {
        Self {
            path: path.to_path_buf(),
            status,
            width,
            height,
            corners: Vec::new(),
            complete: false,
            ambiguous: false,
            sharpness_px: None,
            detected_corners: 0,
            noise_sigma: None,
        }
    }
}

/// Detect the board in a decoded image; `path` is the key stored in the result.
///
/// The detector's passes run in turn until one gives the complete board; if none does, each
/// pass's grid is grown towards the board's size ([`grow_grid`]: rows the grid stage missed,
/// as under a fisheye lens's distortion). Of incomplete results the one with the most corners
/// is kept. Only that one is refined. A ChArUco board is found by
/// calib-targets' ChArUco detector and from its markers instead of `detector` ([`detect_charuco`]).
pub fn detect_board(
    path: &Path,
    image: &GrayImage,
    board: &BoardSpec,
    detector: &dyn CornerDetector,
    options: &DetectOptions,
) -> BoardDetection {
    if let Some(markers) = board.charuco_markers() {
        return detect_charuco(path, image, board, markers, options);
    }
    let (w, h) = image.dimensions();
    let mut best: Option<(Labelling, usize)> = None;
    // Of the passes that found no usable board, the reason of the one that saw most corners.
    let mut failure: Option<(String, usize)> = None;
    // Keep a pass's result if it is the best so far; `true` if it is the whole board.
    let mut keep = |result: Result<(Labelling, usize), (String, usize)>| match result {
        Ok((l, detected)) => {
            let complete = l.complete;
            if best.as_ref().is_none_or(|(b, _)| l.corners.len() > b.corners.len()) {
                best = Some((l, detected));
            }
            complete
        }
        Err(f) => {
            if failure.as_ref().is_none_or(|(_, n)| f.1 > *n) {
                failure = Some(f);
            }
            false
        }
    };
    let mut grids = Vec::new();
    for pass in 0..detector.passes(w, h).max(1) {
        let grid = detector.detect_grid_pass(image, pass);
        if keep(label_pass(image, board, grid.clone(), options)) {
            grids.clear();
            break;
        }
        grids.push(grid);
    }
    // No pass gave the whole board: grow each pass's grid towards the board's size.
    for grid in grids {
        let detected = grid.len();
        let grown = grow_grid(image, grid, board);
        if grown.len() > detected && keep(label_pass(image, board, grown, options)) {
            break;
        }
    }
    let Some((l, detected)) = best else {
        let (reason, detected) = failure.unwrap_or_else(|| ("no chessboard in the image".into(), 0));
        let mut d = BoardDetection::empty(path, DetectStatus::NotFound(reason), w, h);
        d.detected_corners = detected;
        return d;
    };
    let mut d = finish(path, image, board, l.corners, options);
    d.complete = l.complete;
    d.ambiguous = l.ambiguous;
    d.detected_corners = detected;
    d
}

/// The found board's detection: noise measured, corners refined, sharpness measured.
fn finish(
    path: &Path,
    image: &GrayImage,
    board: &BoardSpec,
    mut corners: Vec<BoardCorner>,
    options: &DetectOptions,
) -> BoardDetection {
    let (w, h) = image.dimensions();
    let noise_sigma = board_noise(image, &corners, board);
    if let Some(fraction) = options.refine_window {
        let smoothing = options
            .refine_smoothing
            .unwrap_or_else(|| noise_adaptive_smoothing(noise_sigma));
        refine_all(image, &mut corners, board, fraction, smoothing);
    }
    let sharpness_px = edge_width(image, &corners, board);
    BoardDetection {
        path: path.to_path_buf(),
        status: DetectStatus::Found,
        width: w,
        height: h,
        complete: corners.len() == board.corner_count(),
        detected_corners: corners.len(),
        corners,
        ambiguous: false,
        sharpness_px,
        noise_sigma,
    }
}

/// Detect a ChArUco board: every corner found is kept, keyed by its id (a partial view is
/// normal); corners off the homography of the others are dropped
/// ([`crate::board::charuco::drop_inconsistent`]); the view is found if at least
/// [`DetectOptions::min_corners`] corners remain, not all on one line.
pub fn detect_charuco(
    path: &Path,
    image: &GrayImage,
    board: &BoardSpec,
    markers: &CharucoMarkers,
    options: &DetectOptions,
) -> BoardDetection {
    let (w, h) = image.dimensions();
    let mut corners = match detect_charuco_corners(image, board, markers) {
        Ok(c) => c,
        Err(reason) => return BoardDetection::empty(path, DetectStatus::NotFound(reason), w, h),
    };
    let detected = corners.len();
    let dropped = drop_inconsistent(&mut corners);
    let need = options.min_corners.max(1);
    let enough = |c: &[BoardCorner]| c.len() >= need && (need < 3 || non_collinear(c));
    let not_found = |n: usize, asymmetric: usize| {
        let reason = format!(
            "{n} ChArUco corners consistent with one board ({dropped} dropped as off its homography, {asymmetric} as \
             at the edge of something covering the board); a view needs {need} not all on one line"
        );
        let mut d = BoardDetection::empty(path, DetectStatus::NotFound(reason), w, h);
        d.detected_corners = detected;
        d
    };
    if !enough(&corners) {
        return not_found(corners.len(), 0);
    }
    let mut d = finish(path, image, board, corners, options);
    let fraction = options.refine_window.unwrap_or(DEFAULT_REFINE_WINDOW);
    let asymmetric = drop_asymmetric(image, &mut d.corners, board, fraction);
    if !enough(&d.corners) {
        return not_found(d.corners.len(), asymmetric);
    }
    d.complete = d.corners.len() == board.corner_count();
    d.detected_corners = detected;
    d
}

/// Repair and label one pass's grid: the labelling and the number of corners detected, or why
/// there is no board and that number.
fn label_pass(
    image: &GrayImage,
    board: &BoardSpec,
    grid: Vec<GridCorner>,
    options: &DetectOptions,
) -> Result<(Labelling, usize), (String, usize)> {
    if grid.is_empty() {
        return Err(("no chessboard in the image".into(), 0));
    }
    let grid = complete_grid(image, grid, board);
    let sample = |u: f64, v: f64| bilinear(image, u, v);
    match label_grid(&grid, board, sample, options.allow_partial) {
        Ok(l) => Ok((l, grid.len())),
        Err(e) => {
            let reason = match &e {
                LabelError::Partial { .. } => format!("{e}; set the option `allow_partial` to use it"),
                LabelError::WrongSize { .. } => {
                    format!("{e} {board}: check the option `board` (COLSxROWS counts inner corners)")
                }
                LabelError::Invalid(_) => e.to_string(),
            };
            Err((reason, grid.len()))
        }
    }
}

/// Largest number of corners the filling step may add, as a fraction of the board's.
const MAX_FILL_FRACTION: f64 = 0.1;

/// Repair a grid that is almost the board: keep the board-sized window (either orientation)
/// holding the most corners, drop corners outside it (spurious detections next to the board),
/// and fill up to [`MAX_FILL_FRACTION`] of missing corners inside it: each is predicted by a
/// homography fitted to its detected neighbours and kept only if a corner is confirmed there
/// ([`confirm_corner`]). A grid that cannot be
/// repaired is returned unchanged.
fn complete_grid(image: &GrayImage, grid: Vec<GridCorner>, board: &BoardSpec) -> Vec<GridCorner> {
    let n = board.corner_count();
    let i0 = grid.iter().map(|c| c.i).min().unwrap_or(0);
    let j0 = grid.iter().map(|c| c.j).min().unwrap_or(0);
    let na = grid.iter().map(|c| c.i - i0).max().unwrap_or(0) + 1;
    let nb = grid.iter().map(|c| c.j - j0).max().unwrap_or(0) + 1;
    let (cols, rows) = (board.cols as i32, board.rows as i32);
    if grid.len() == n && ((na, nb) == (cols, rows) || (na, nb) == (rows, cols)) {
        return grid;
    }
    let present: std::collections::HashMap<(i32, i32), Point2<f64>> =
        grid.iter().map(|c| ((c.i - i0, c.j - j0), c.position)).collect();
    let mut best: Option<(usize, i32, i32, i32, i32)> = None;
    let mut tie = false;
    for (wa, wb) in [(cols, rows), (rows, cols)] {
        if wa > na.max(wa) || wb > nb.max(wb) || (cols == rows && wa == rows && best.is_some()) {
            continue;
        }
        for ob in (nb - wb).min(0)..=(nb - wb).max(0) {
            for oa in (na - wa).min(0)..=(na - wa).max(0) {
                let count = present
                    .keys()
                    .filter(|(a, b)| *a >= oa && *a < oa + wa && *b >= ob && *b < ob + wb)
                    .count();
                match best {
                    Some((c, ..)) if count < c => {}
                    Some((c, ..)) if count == c => tie = true,
                    _ => {
                        best = Some((count, oa, ob, wa, wb));
                        tie = false;
                    }
                }
            }
        }
    }
    let Some((count, oa, ob, wa, wb)) = best else {
        return grid;
    };
    let max_fill = ((MAX_FILL_FRACTION * n as f64).floor() as usize).max(1);
    if tie || count + max_fill < n {
        return grid;
    }
    let mut out: Vec<GridCorner> = grid
        .iter()
        .copied()
        .filter(|c| {
            let (a, b) = (c.i - i0, c.j - j0);
            a >= oa && a < oa + wa && b >= ob && b < ob + wb
        })
        .collect();
    for b in ob..ob + wb {
        for a in oa..oa + wa {
            if present.contains_key(&(a, b)) {
                continue;
            }
            let neighbours: Vec<(Point2<f64>, Point2<f64>)> = present
                .iter()
                .filter(|((x, y), _)| {
                    (x - a).abs() <= 2 && (y - b).abs() <= 2 && *x >= oa && *x < oa + wa && *y >= ob && *y < ob + wb
                })
                .map(|((x, y), p)| (Point2::new(*x as f64, *y as f64), *p))
                .collect();
            if neighbours.len() < 6 {
                return grid;
            }
            let Some((predicted, spacing)) = predict_corner(&neighbours, (a, b)) else {
                return grid;
            };
            match confirm_corner(image, predicted, spacing, 0.2) {
                Some(p) => out.push(GridCorner {
                    i: a + i0,
                    j: b + j0,
                    position: p,
                    covariance: None,
                }),
                None => return grid,
            }
        }
    }
    out
}

/// Re-refine every corner (pre-smoothed by `smoothing` px); a corner whose refinement fails
/// keeps the detector's position.
fn refine_all(image: &GrayImage, corners: &mut [BoardCorner], board: &BoardSpec, fraction: f64, smoothing: f64) {
    let windows = refine_windows(corners, board, fraction);
    for (k, half) in corners.iter_mut().zip(windows) {
        let Some(half) = half else { continue };
        if let Some(p) = refine_corner_smoothed(image, k.position, half, smoothing) {
            k.position = p;
            k.covariance = None;
        }
    }
}

/// Each corner's refinement half-window: `fraction` of the distance to its nearest found
/// neighbour (up, down, left or right on the board), clamped to 2.5 px –
/// [`MAX_REFINE_HALF_WINDOW`]; `None` for a corner without a found neighbour.
fn refine_windows(corners: &[BoardCorner], board: &BoardSpec, fraction: f64) -> Vec<Option<f64>> {
    let (cols, rows) = (board.cols, board.rows);
    let mut grid: Vec<Option<Point2<f64>>> = vec![None; board.corner_count()];
    for c in corners.iter() {
        if c.col < cols && c.row < rows {
            grid[c.row * cols + c.col] = Some(c.position);
        }
    }
    corners
        .iter()
        .map(|k| {
            let mut spacing = f64::INFINITY;
            for (dc, dr) in [(1i64, 0i64), (-1, 0), (0, 1), (0, -1)] {
                let (c, r) = (k.col as i64 + dc, k.row as i64 + dr);
                if c < 0 || r < 0 || c >= cols as i64 || r >= rows as i64 {
                    continue;
                }
                if let Some(p) = grid[r as usize * cols + c as usize] {
                    spacing = spacing.min((p - k.position).norm());
                }
            }
            spacing
                .is_finite()
                .then(|| (fraction * spacing).clamp(2.5, MAX_REFINE_HALF_WINDOW))
        })
        .collect()
}

/// Largest [`asymmetry`] of a ChArUco corner's refinement window: beyond it a quadrant is not
/// the colour of its opposite (the corner is at the edge of something covering the board) and
/// the refined position is biased (by 1.9 px on a rendered view), so the corner is dropped: a
/// wrong corner is worse than a missing one. On the rendered views of
/// `tests/charuco_rendered.rs` (blur up to 1.5 px, noise up to σ 8, tilts up to 60°) the 130
/// clean corners read at most 0.13; one whose fourth quadrant is an occluder's grey 0.53.
pub const MAX_ASYMMETRY: f64 = 0.25;

/// Drop the corners whose window (as [`refine_all`]'s with `fraction`) is not point symmetric
/// ([`MAX_ASYMMETRY`]); a corner without a found neighbour is judged on the smallest window.
/// Returns the number dropped.
fn drop_asymmetric(image: &GrayImage, corners: &mut Vec<BoardCorner>, board: &BoardSpec, fraction: f64) -> usize {
    let windows = refine_windows(corners, board, fraction);
    let before = corners.len();
    let mut halves = windows.iter().map(|half| half.unwrap_or(2.5));
    corners.retain(|c| {
        let half = halves.next().unwrap_or(2.5);
        asymmetry(image, c.position, half).is_some_and(|a| a <= MAX_ASYMMETRY)
    });
    before - corners.len()
}

/// Read and detect one file. Never panics; an unreadable file gives [`DetectStatus::Unreadable`].
pub fn detect_file(
    path: &Path,
    board: &BoardSpec,
    detector: &dyn CornerDetector,
    options: &DetectOptions,
) -> BoardDetection {
    match read_gray(path) {
        Ok(img) => detect_board(path, &img, board, detector, options),
        Err(e) => BoardDetection::empty(path, DetectStatus::Unreadable(e), 0, 0),
    }
}

/// Detect the board in every file, in parallel (rayon). The result has one entry per path, in
/// the order given, each carrying its path: a failed image never shifts which result belongs to
/// which file. `progress` is called once per finished file (from worker threads).
pub fn detect_files(
    paths: &[PathBuf],
    board: &BoardSpec,
    detector: &dyn CornerDetector,
    options: &DetectOptions,
    progress: &(dyn Fn(&BoardDetection) + Sync),
) -> Vec<BoardDetection> {
    paths
        .par_iter()
        .map(|p| {
            let d = detect_file(p, board, detector, options);
            progress(&d);
            d
        })
        .collect()
}

/// Noise of the image on the board, grey levels (standard deviation), from the absolute
/// responses to Immerkær's second-difference mask `[1 −2 1; −2 4 −2; 1 −2 1]` (zero on constant
/// and linearly shaded areas; `6σ` standard deviation on white noise of `σ`) inside every square
/// whose four corners are known (the pixels within a fifth of its side, at most 4 px, of its
/// centre, away from its blurred edges): their trimmed mean over [`TRIMMED_MEAN_PER_SIGMA`].
/// `None` with fewer than 50 samples (squares under about 10 px). JPEG compression flattens
/// the squares, so on JPEG images it reads low.
pub fn board_noise(image: &GrayImage, corners: &[BoardCorner], board: &BoardSpec) -> Option<f64> {
    let (cols, rows) = (board.cols, board.rows);
    let mut grid: Vec<Option<Point2<f64>>> = vec![None; board.corner_count()];
    for c in corners {
        if c.col < cols && c.row < rows {
            grid[c.row * cols + c.col] = Some(c.position);
        }
    }
    let (w, h) = (image.width() as i64, image.height() as i64);
    let raw = image.as_raw();
    let px = |x: i64, y: i64| raw[(y * w + x) as usize] as f64;
    let mut responses = Vec::new();
    for r in 0..rows.saturating_sub(1) {
        for c in 0..cols.saturating_sub(1) {
            let quad = [(c, r), (c + 1, r), (c + 1, r + 1), (c, r + 1)].map(|(i, j)| grid[j * cols + i]);
            let [Some(a), Some(b), Some(cc), Some(d)] = quad else {
                continue;
            };
            let side = [(a, b), (b, cc), (cc, d), (d, a)]
                .iter()
                .map(|(p, q)| (p - q).norm())
                .fold(f64::INFINITY, f64::min);
            let reach = (0.2 * side).floor().min(4.0) as i64;
            if reach < 2 {
                continue;
            }
            let m = Point2::from((a.coords + b.coords + cc.coords + d.coords) / 4.0);
            let (xm, ym) = (m.x.round() as i64, m.y.round() as i64);
            if xm - reach < 0 || ym - reach < 0 || xm + reach >= w || ym + reach >= h {
                continue;
            }
            for y in ym - reach + 1..ym + reach {
                for x in xm - reach + 1..xm + reach {
                    let l = px(x - 1, y - 1) - 2.0 * px(x, y - 1) + px(x + 1, y - 1) - 2.0 * px(x - 1, y)
                        + 4.0 * px(x, y)
                        - 2.0 * px(x + 1, y)
                        + px(x - 1, y + 1)
                        - 2.0 * px(x, y + 1)
                        + px(x + 1, y + 1);
                    responses.push(l.abs());
                }
            }
        }
    }
    if responses.len() < 50 {
        return None;
    }
    // The mean of the lower 90 % (robust to an edge reaching into a window, and unlike a
    // median not stuck at whole grey levels on clean 8-bit images): for |N(0, 6σ)| it is
    // 6σ·√(2/π)·(1 − e^(−1.645²/2))/0.9 = 3.944σ.
    let keep = responses.len() * 9 / 10;
    responses.select_nth_unstable_by(keep, f64::total_cmp);
    let mean = responses[..keep].iter().sum::<f64>() / keep as f64;
    Some(mean / TRIMMED_MEAN_PER_SIGMA)
}

/// Mean of the lower 90 % of `|L|` per unit of noise σ, `L` Immerkær's mask response
/// (standard deviation 6σ): `6·√(2/π)·(1 − exp(−z²/2))/0.9` with `z = 1.6449`, the 90 % quantile
/// of `|N(0, 1)|`.
const TRIMMED_MEAN_PER_SIGMA: f64 = 3.944;

/// Median 10–90 % rise distance of the intensity profile across the edges between adjacent
/// corners, px, sampled at each edge's midpoint along its normal.
pub fn edge_width(image: &GrayImage, corners: &[BoardCorner], board: &BoardSpec) -> Option<f64> {
    let mut grid: Vec<Option<Point2<f64>>> = vec![None; board.corner_count()];
    for c in corners {
        if c.col < board.cols && c.row < board.rows {
            grid[c.row * board.cols + c.col] = Some(c.position);
        }
    }
    let at = |c: usize, r: usize| grid.get(r * board.cols + c).copied().flatten();
    let mut widths = Vec::new();
    for r in 0..board.rows {
        for c in 0..board.cols {
            let Some(p) = at(c, r) else { continue };
            let neighbours = [
                (c + 1 < board.cols).then(|| at(c + 1, r)),
                (r + 1 < board.rows).then(|| at(c, r + 1)),
            ];
            for q in neighbours.into_iter().flatten().flatten() {
                if let Some(w) = profile_width(image, p, q) {
                    widths.push(w);
                }
            }
        }
    }
    if widths.is_empty() {
        return None;
    }
    widths.sort_by(f64::total_cmp);
    Some(widths[widths.len() / 2])
}

fn profile_width(image: &GrayImage, p: Point2<f64>, q: Point2<f64>) -> Option<f64> {
    let d = q - p;
    let len = d.norm();
    if len < 4.0 {
        return None;
    }
    let n = nalgebra::Vector2::new(-d.y, d.x) / len;
    let m = p + d * 0.5;
    let half = 0.35 * len;
    let step = 0.25;
    let count = (2.0 * half / step) as usize + 1;
    let mut prof = Vec::with_capacity(count);
    for k in 0..count {
        let t = -half + k as f64 * step;
        let x = m + n * t;
        prof.push(bilinear(image, x.x, x.y)?);
    }
    let edge = count / 5;
    let a: f64 = prof[..edge].iter().sum::<f64>() / edge as f64;
    let b: f64 = prof[count - edge..].iter().sum::<f64>() / edge as f64;
    if (b - a).abs() < 20.0 {
        return None;
    }
    // Orient rising.
    let rising: Vec<f64> = if b > a {
        prof
    } else {
        prof.iter().rev().copied().collect()
    };
    let (lo, hi) = (a.min(b), a.max(b));
    let crossing = |level: f64| -> Option<f64> {
        let target = lo + level * (hi - lo);
        rising
            .windows(2)
            .position(|w| w[0] < target && w[1] >= target)
            .map(|i| {
                let f = (target - rising[i]) / (rising[i + 1] - rising[i]);
                (i as f64 + f) * step
            })
    };
    Some(crossing(0.9)? - crossing(0.1)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passes_seed_at_a_quarter_then_half_then_full_resolution() {
        let d = CalibTargetsDetector::default();
        assert_eq!(d.effective_scales(640, 480), [4, 2, 1]);
        assert_eq!(d.effective_scales(2592, 1944), [4, 2, 1]);
        // A level is built only while both sides stay ≥ 120 px; repeats are skipped.
        assert_eq!(d.effective_scales(320, 240), [2, 1]);
        assert_eq!(d.effective_scales(200, 150), [1]);
        assert_eq!(d.passes(639, 239), 1);
        let custom = CalibTargetsDetector::default().with_seed_scales(&[3, 0, 2]);
        assert_eq!(custom.effective_scales(640, 480), [2, 1]);
        assert_eq!(CalibTargetsDetector::default().single_scale().passes(4000, 3000), 1);
        assert_eq!(
            CalibTargetsDetector::default()
                .with_seed_scales(&[])
                .effective_scales(640, 480),
            [1]
        );
    }
}
