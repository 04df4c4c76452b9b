//! Canonical labelling: corner (0, 0) is the same physical corner whatever the camera roll.
//!
//! Detectors label a grid relative to the image (calib-targets rebases (0, 0) to the visual
//! top-left), so a camera rolled by 90° or 180° relabels the board and a hand-eye data set would
//! silently mix board frames. This module relabels a detected grid in board coordinates:
//!
//! 1. **Handedness.** The board seen from the front has x × y into the image; a detector grid
//!    whose axes are the other way round is transposed first, so that only rotations remain.
//! 2. **Dimensions.** Of the four in-plane rotations, those that give the board's COLS × ROWS
//!    survive (two for COLS ≠ ROWS).
//! 3. **Colours.** The outer corner square touching corner (0, 0) is **dark**. Its diagonal
//!    neighbour, the inner square between corners (0,0), (1,0), (0,1), (1,1), has the same
//!    colour, so inner square (c, r) is dark iff c + r is even. Every inner square votes: the
//!    rotation whose light squares are brightest relative to its dark ones wins.
//! 4. Where the board's symmetry ([`crate::board::BoardSymmetry`]) leaves several rotations equally good, the
//!    one whose corner (0, 0) is nearest the image's top-left is taken and the labelling is
//!    flagged [`Labelling::ambiguous`]: such views must not be combined with views taken at
//!    other camera rolls.

use nalgebra::{Point2, Vector2};

use crate::board::spec::BoardSpec;

/// A detected corner with the detector's own (image-relative) grid label.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridCorner {
    /// First grid index (the detector's, any origin).
    pub i: i32,
    /// Second grid index.
    pub j: i32,
    /// Position in the image, px (pixel centres at integer coordinates, as in OpenCV).
    pub position: Point2<f64>,
    /// Position covariance `[xx, xy, yy]` (px²), if the detector measured it.
    pub covariance: Option<[f64; 3]>,
}

/// A corner in board coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoardCorner {
    /// Index along the board's x axis, `0..cols`.
    pub col: usize,
    /// Index along the board's y axis, `0..rows`.
    pub row: usize,
    /// Position in the image, px.
    pub position: Point2<f64>,
    /// Position covariance `[xx, xy, yy]` (px²), if known.
    pub covariance: Option<[f64; 3]>,
}

/// The result of labelling one view.
#[derive(Debug, Clone, PartialEq)]
pub struct Labelling {
    /// The corners, sorted row-major (`row·cols + col`). For a complete view this is every
    /// corner of the board.
    pub corners: Vec<BoardCorner>,
    /// Every board corner was found.
    pub complete: bool,
    /// More than one labelling fits the image equally well (a symmetric board, or colours that
    /// cannot be told apart); the image-based choice was taken.
    pub ambiguous: bool,
    /// Contrast of the colour vote: mean grey level of the light squares minus that of the dark
    /// squares (grey levels, 0–255); small or negative means the colours decided nothing.
    pub colour_contrast: f64,
}

/// Why a grid could not be labelled.
#[derive(Debug, Clone, PartialEq)]
pub enum LabelError {
    /// The grid has fewer corners than the board; `found` of `expected`.
    Partial {
        /// Detected grid extent (cols × rows in the detector's orientation).
        extent: (usize, usize),
        /// Corners found.
        found: usize,
        /// Corners of the board.
        expected: usize,
    },
    /// The detected grid does not fit the board (a wrong `--board`?).
    WrongSize {
        /// Detected grid extent.
        extent: (usize, usize),
    },
    /// The grid is degenerate (repeated labels, collapsed corners).
    Invalid(String),
}

impl std::fmt::Display for LabelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LabelError::Partial {
                extent,
                found,
                expected,
            } => write!(
                f,
                "only part of the board is visible: {found} of {expected} corners (a {}×{} grid)",
                extent.0, extent.1
            ),
            LabelError::WrongSize { extent } => write!(
                f,
                "found a grid of {}×{} inner corners, which does not fit the board",
                extent.0, extent.1
            ),
            LabelError::Invalid(why) => write!(f, "the detected grid is invalid: {why}"),
        }
    }
}

/// A corner in right-handed detector coordinates `(a, b)`, with position and covariance.
type Labelled = (i32, i32, Point2<f64>, Option<[f64; 3]>);

/// One of the four in-plane rotations from detector grid `(a, b)` (extent `na × nb`) to board
/// coordinates, plus an offset for partial grids.
#[derive(Debug, Clone, Copy)]
struct Rotation {
    quarter_turns: u8,
    na: i32,
    nb: i32,
}

impl Rotation {
    /// Board extent `(cols, rows)` of the rotated grid.
    fn extent(&self) -> (i32, i32) {
        if self.quarter_turns.is_multiple_of(2) {
            (self.na, self.nb)
        } else {
            (self.nb, self.na)
        }
    }
    /// Board `(col, row)` of detector `(a, b)` (both from 0).
    fn map(&self, a: i32, b: i32) -> (i32, i32) {
        match self.quarter_turns {
            0 => (a, b),
            1 => (self.nb - 1 - b, a),
            2 => (self.na - 1 - a, self.nb - 1 - b),
            _ => (b, self.na - 1 - a),
        }
    }
}

/// Relabel a detected grid in board coordinates (see the module documentation).
///
/// `sample(u, v)` returns the grey level (0–255) at an image position, `None` outside the image.
/// With `allow_partial`, a grid smaller than the board is labelled from its own corner (labels
/// are then relative to the visible part, fine for intrinsics, not for board poses) and
/// reported with `complete = false`.
pub fn label_grid(
    grid: &[GridCorner],
    board: &BoardSpec,
    sample: impl Fn(f64, f64) -> Option<f64>,
    allow_partial: bool,
) -> Result<Labelling, LabelError> {
    check_grid(grid, board)?;
    let (mut pts, na, nb) = right_handed(grid, board)?;
    let (na, nb) = crop_to_board(&mut pts, na, nb, board)?;
    let complete_grid = pts.len() == board.corner_count();
    let candidates = fitting_rotations(&pts, na, nb, board, allow_partial)?;
    let squares = square_greys(&pts, na, nb, &sample);
    let scored: Vec<(Rotation, f64)> = candidates.iter().map(|r| (*r, colour_score(r, &squares))).collect();
    let best = scored.iter().map(|s| s.1).fold(f64::NEG_INFINITY, f64::max);
    // Rotations the colours cannot tell from the best one (exact symmetry gives equal scores).
    let tolerance = (0.05 * best.abs()).max(2.0);
    let mut tied: Vec<(Rotation, f64)> = scored.iter().filter(|s| s.1 >= best - tolerance).copied().collect();
    // A symmetric board's twin labellings score exactly alike (the same squares in the same
    // colour classes), so they are always tied.
    // (A partial grid's labels are relative to its visible part anyway: not flagged.)
    let ambiguous = complete_grid && tied.len() > 1;
    // 4. Image-based choice among the tied: corner (0, 0) nearest the image's top-left.
    let origin_key = |rot: &Rotation| -> f64 {
        pts.iter()
            .find(|p| rot.map(p.0, p.1) == (0, 0))
            .map(|p| p.2.x + p.2.y)
            .unwrap_or(f64::INFINITY)
    };
    tied.sort_by(|x, y| origin_key(&x.0).total_cmp(&origin_key(&y.0)));
    let (rot, contrast) = tied[0];
    Ok(Labelling {
        corners: board_corners(&pts, &rot),
        complete: complete_grid,
        ambiguous,
        colour_contrast: contrast,
    })
}

/// Refuse grids with fewer than 4 corners or a non-finite position.
fn check_grid(grid: &[GridCorner], board: &BoardSpec) -> Result<(), LabelError> {
    if grid.len() < 4 {
        return Err(LabelError::Partial {
            extent: (0, 0),
            found: grid.len(),
            expected: board.corner_count(),
        });
    }
    if grid
        .iter()
        .any(|c| !(c.position.x.is_finite() && c.position.y.is_finite()))
    {
        return Err(LabelError::Invalid("a corner position is not finite".into()));
    }
    Ok(())
}

/// Step 1, handedness: the detector's corners with labels from 0, transposed where the sign of
/// `(p(a+1,b) − p(a,b)) × (p(a,b+1) − p(a,b))` (image y down) says the grid is left-handed;
/// returns the corners in a right-handed `(a, b)` system and its extent.
fn right_handed(grid: &[GridCorner], board: &BoardSpec) -> Result<(Vec<Labelled>, i32, i32), LabelError> {
    // Normalize the detector's labels to start at 0.
    let i0 = grid.iter().map(|c| c.i).min().unwrap_or(0);
    let j0 = grid.iter().map(|c| c.j).min().unwrap_or(0);
    let na = grid.iter().map(|c| c.i - i0).max().unwrap_or(0) + 1;
    let nb = grid.iter().map(|c| c.j - j0).max().unwrap_or(0) + 1;
    if na as usize * nb as usize > 4 * board.corner_count() + 16 {
        return Err(LabelError::WrongSize {
            extent: (na as usize, nb as usize),
        });
    }
    let mut cells: Vec<Option<Point2<f64>>> = vec![None; (na * nb) as usize];
    let mut covs: Vec<Option<[f64; 3]>> = vec![None; (na * nb) as usize];
    for c in grid {
        let k = ((c.j - j0) * na + (c.i - i0)) as usize;
        if cells[k].is_some() {
            return Err(LabelError::Invalid(format!(
                "grid label ({}, {}) appears twice",
                c.i, c.j
            )));
        }
        cells[k] = Some(c.position);
        covs[k] = c.covariance;
    }
    let at = |a: i32, b: i32| -> Option<Point2<f64>> {
        if a < 0 || b < 0 || a >= na || b >= nb {
            None
        } else {
            cells[(b * na + a) as usize]
        }
    };
    let mut handed = 0.0;
    for b in 0..nb {
        for a in 0..na {
            if let (Some(p), Some(q), Some(r)) = (at(a, b), at(a + 1, b), at(a, b + 1)) {
                let (x, y) = (q - p, r - p);
                handed += (x.x * y.y - x.y * y.x).signum();
            }
        }
    }
    if handed == 0.0 {
        return Err(LabelError::Invalid(
            "the grid has no cell with three corners, or is flat".into(),
        ));
    }
    let transpose = handed < 0.0;
    let mut pts: Vec<Labelled> = Vec::with_capacity(grid.len());
    for b in 0..nb {
        for a in 0..na {
            if let Some(p) = at(a, b) {
                let cov = covs[(b * na + a) as usize];
                pts.push(if transpose { (b, a, p, cov) } else { (a, b, p, cov) });
            }
        }
    }
    Ok(if transpose { (pts, nb, na) } else { (pts, na, nb) })
}

/// A grid larger than the board (a spurious corner next to it): keep the one fully populated
/// board-sized window, if there is exactly one (relabelled from 0); returns the new extent.
/// Several such windows are refused as a wrong size.
fn crop_to_board(pts: &mut Vec<Labelled>, na: i32, nb: i32, board: &BoardSpec) -> Result<(i32, i32), LabelError> {
    let (cols, rows) = (board.cols as i32, board.rows as i32);
    if (na, nb) == (cols, rows) || (na, nb) == (rows, cols) || pts.len() <= board.corner_count() {
        return Ok((na, nb));
    }
    let mut full = Vec::new();
    for (wa, wb) in [(cols, rows), (rows, cols)] {
        if wa > na || wb > nb || (wa == rows && wb == cols && cols == rows && !full.is_empty()) {
            continue;
        }
        for ob in 0..=nb - wb {
            for oa in 0..=na - wa {
                let inside = pts
                    .iter()
                    .filter(|p| p.0 >= oa && p.0 < oa + wa && p.1 >= ob && p.1 < ob + wb)
                    .count();
                if inside == board.corner_count() {
                    full.push((oa, ob, wa, wb));
                }
            }
        }
    }
    match full.as_slice() {
        [(oa, ob, wa, wb)] => {
            pts.retain(|p| p.0 >= *oa && p.0 < oa + wa && p.1 >= *ob && p.1 < ob + wb);
            for p in pts.iter_mut() {
                p.0 -= oa;
                p.1 -= ob;
            }
            Ok((*wa, *wb))
        }
        [] => Ok((na, nb)),
        _ => Err(LabelError::WrongSize {
            extent: (na as usize, nb as usize),
        }),
    }
}

/// Step 2: the in-plane rotations of the `na × nb` grid that fit the board (for a partial grid with
/// `allow_partial`: that fit inside it); none is refused as partial or as a wrong size.
fn fitting_rotations(
    pts: &[Labelled],
    na: i32,
    nb: i32,
    board: &BoardSpec,
    allow_partial: bool,
) -> Result<Vec<Rotation>, LabelError> {
    let (cols, rows) = (board.cols as i32, board.rows as i32);
    let complete_grid = pts.len() == board.corner_count();
    let candidates: Vec<Rotation> = (0..4u8)
        .map(|k| Rotation {
            quarter_turns: k,
            na,
            nb,
        })
        .filter(|r| {
            let (c, rr) = r.extent();
            if complete_grid || !allow_partial {
                (c, rr) == (cols, rows)
            } else {
                c <= cols && rr <= rows
            }
        })
        .collect();
    let partial = || LabelError::Partial {
        extent: (na as usize, nb as usize),
        found: pts.len(),
        expected: board.corner_count(),
    };
    if candidates.is_empty() {
        let fits = |(c, r): (i32, i32)| (c <= cols && r <= rows) || (r <= cols && c <= rows);
        return Err(if fits((na, nb)) {
            partial()
        } else {
            LabelError::WrongSize {
                extent: (na as usize, nb as usize),
            }
        });
    }
    if !complete_grid && !allow_partial {
        return Err(partial());
    }
    Ok(candidates)
}

/// Step 3: the grey level of every inner square `(a, b)` (detector coordinates) whose four corners
/// were found, sampled at the crossing of its diagonals.
fn square_greys(pts: &[Labelled], na: i32, nb: i32, sample: &impl Fn(f64, f64) -> Option<f64>) -> Vec<(i32, i32, f64)> {
    let mut lookup: Vec<Option<Point2<f64>>> = vec![None; (na * nb) as usize];
    for p in pts {
        lookup[(p.1 * na + p.0) as usize] = Some(p.2);
    }
    let get = |a: i32, b: i32| -> Option<Point2<f64>> {
        if a < 0 || b < 0 || a >= na || b >= nb {
            None
        } else {
            lookup[(b * na + a) as usize]
        }
    };
    let mut squares: Vec<(i32, i32, f64)> = Vec::new();
    for b in 0..nb - 1 {
        for a in 0..na - 1 {
            if let (Some(p00), Some(p10), Some(p01), Some(p11)) =
                (get(a, b), get(a + 1, b), get(a, b + 1), get(a + 1, b + 1))
                && let Some(centre) = diagonal_crossing(p00, p11, p10, p01)
                && let Some(g) = mean_grey(sample, centre, (p11 - p00).norm().min((p10 - p01).norm()) / 8.0)
            {
                squares.push((a, b, g));
            }
        }
    }
    squares
}

/// Score of a rotation: mean(light) − mean(dark) grey level, inner square (c, r) dark iff
/// c + r is even (0 when either class is empty).
fn colour_score(rot: &Rotation, squares: &[(i32, i32, f64)]) -> f64 {
    let (mut light, mut nl, mut dark, mut nd) = (0.0, 0usize, 0.0, 0usize);
    for &(a, b, g) in squares {
        // A square's board index is that of its corner with the smallest (col, row).
        let corners = [
            rot.map(a, b),
            rot.map(a + 1, b),
            rot.map(a, b + 1),
            rot.map(a + 1, b + 1),
        ];
        let c = corners.iter().map(|p| p.0).min().unwrap_or(0);
        let r = corners.iter().map(|p| p.1).min().unwrap_or(0);
        if (c + r) % 2 == 0 {
            dark += g;
            nd += 1;
        } else {
            light += g;
            nl += 1;
        }
    }
    if nl == 0 || nd == 0 {
        0.0
    } else {
        light / nl as f64 - dark / nd as f64
    }
}

/// The corners in board coordinates under `rot`, sorted row-major.
fn board_corners(pts: &[Labelled], rot: &Rotation) -> Vec<BoardCorner> {
    let mut corners: Vec<BoardCorner> = pts
        .iter()
        .map(|&(a, b, p, cov)| {
            let (c, r) = rot.map(a, b);
            BoardCorner {
                col: c as usize,
                row: r as usize,
                position: p,
                covariance: cov,
            }
        })
        .collect();
    corners.sort_by_key(|c| (c.row, c.col));
    corners
}

/// The crossing of the segments `p → q` and `r → s` (the diagonals of a cell): the projective
/// image of the square's centre.
fn diagonal_crossing(p: Point2<f64>, q: Point2<f64>, r: Point2<f64>, s: Point2<f64>) -> Option<Point2<f64>> {
    let d1: Vector2<f64> = q - p;
    let d2: Vector2<f64> = s - r;
    let den = d1.x * d2.y - d1.y * d2.x;
    if den.abs() < 1e-9 {
        return None;
    }
    let w = r - p;
    let t = (w.x * d2.y - w.y * d2.x) / den;
    Some(p + d1 * t)
}

/// Mean grey level of a 3×3 pattern of samples spaced by `spacing` around `centre`.
fn mean_grey(sample: &impl Fn(f64, f64) -> Option<f64>, centre: Point2<f64>, spacing: f64) -> Option<f64> {
    let mut sum = 0.0;
    let mut n = 0;
    for dy in -1..=1 {
        for dx in -1..=1 {
            if let Some(g) = sample(centre.x + dx as f64 * spacing, centre.y + dy as f64 * spacing) {
                sum += g;
                n += 1;
            }
        }
    }
    (n > 0).then(|| sum / n as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};

    /// A synthetic view: board corner (c, r) at homography H·(c, r, 1); the image is black where
    /// the board square (floor(x), floor(y)) has even parity (corner square dark at (0,0)).
    struct View {
        h: Matrix3<f64>,
        board: BoardSpec,
    }

    impl View {
        fn new(board: BoardSpec, angle_deg: f64) -> Self {
            let (s, c) = angle_deg.to_radians().sin_cos();
            let scale = 30.0;
            // Board centre at image (320, 240).
            let cx = (board.cols as f64 - 1.0) / 2.0;
            let cy = (board.rows as f64 - 1.0) / 2.0;
            let h = Matrix3::new(
                scale * c,
                -scale * s,
                320.0 - scale * (c * cx - s * cy),
                scale * s,
                scale * c,
                240.0 - scale * (s * cx + c * cy),
                0.0002,
                0.0001,
                1.0,
            );
            Self { h, board }
        }
        fn project(&self, x: f64, y: f64) -> Point2<f64> {
            let p = self.h * Vector3::new(x, y, 1.0);
            Point2::new(p.x / p.z, p.y / p.z)
        }
        fn grey(&self, u: f64, v: f64) -> Option<f64> {
            let hi = self.h.try_inverse()?;
            let p = hi * Vector3::new(u, v, 1.0);
            let (x, y) = (p.x / p.z, p.y / p.z);
            // Square (sx, sy) spans [sx−1, sx] × [sy−1, sy] in corner units, sx in 0..=cols.
            let (sx, sy) = ((x + 1.0).floor() as i64, (y + 1.0).floor() as i64);
            if sx < 0 || sy < 0 || sx > self.board.cols as i64 || sy > self.board.rows as i64 {
                return Some(200.0); // white margin
            }
            Some(if (sx + sy) % 2 == 0 { 20.0 } else { 230.0 })
        }
        /// The corners labelled as an image-relative detector would: (0,0) at the visual top-left,
        /// i to the right, j down (by sorting on image position).
        fn detector_grid(&self) -> Vec<GridCorner> {
            let mut pts = Vec::new();
            for r in 0..self.board.rows {
                for c in 0..self.board.cols {
                    pts.push((c, r, self.project(c as f64, r as f64)));
                }
            }
            // Direction of board x and y in the image: choose the detector axes as the board axes
            // most aligned with image +u and +v.
            let o = self.project(0.0, 0.0);
            let ex = self.project(1.0, 0.0) - o;
            let ey = self.project(0.0, 1.0) - o;
            let (cols, rows) = (self.board.cols as i32, self.board.rows as i32);
            pts.iter()
                .map(|&(c, r, p)| {
                    let (c, r) = (c as i32, r as i32);
                    // Candidates for the image-right axis: ±x, ±y.
                    let (i, j) = if ex.x.abs() >= ey.x.abs() {
                        let i = if ex.x > 0.0 { c } else { cols - 1 - c };
                        let j = if ey.y > 0.0 { r } else { rows - 1 - r };
                        (i, j)
                    } else {
                        let i = if ey.x > 0.0 { r } else { rows - 1 - r };
                        let j = if ex.y > 0.0 { c } else { cols - 1 - c };
                        (i, j)
                    };
                    GridCorner {
                        i: i + 7,
                        j: j - 3,
                        position: p,
                        covariance: None,
                    }
                })
                .collect()
        }
    }

    fn origin_of(l: &Labelling) -> Point2<f64> {
        l.corners[0].position
    }

    #[test]
    fn origin_is_the_same_physical_corner_at_every_roll() {
        let board = BoardSpec::chessboard(9, 6, Some(30.0)).unwrap();
        for angle in [0.0, 30.0, 90.0, 135.0, 180.0, 250.0, 270.0, -60.0] {
            let view = View::new(board, angle);
            let grid = view.detector_grid();
            let l = label_grid(&grid, &board, |u, v| view.grey(u, v), false).unwrap();
            assert!(l.complete && !l.ambiguous, "{angle}°");
            assert!(l.colour_contrast > 150.0, "{angle}°: {}", l.colour_contrast);
            for c in &l.corners {
                let expected = view.project(c.col as f64, c.row as f64);
                assert!(
                    (c.position - expected).norm() < 1e-9,
                    "{angle}°: corner ({}, {})",
                    c.col,
                    c.row
                );
            }
            assert!((origin_of(&l) - view.project(0.0, 0.0)).norm() < 1e-9);
        }
    }

    #[test]
    fn mirrored_detector_axes_are_transposed() {
        let board = BoardSpec::chessboard(9, 6, Some(30.0)).unwrap();
        let view = View::new(board, 20.0);
        let grid: Vec<GridCorner> = view
            .detector_grid()
            .into_iter()
            .map(|g| GridCorner { i: g.j, j: g.i, ..g })
            .collect();
        let l = label_grid(&grid, &board, |u, v| view.grey(u, v), false).unwrap();
        assert!((origin_of(&l) - view.project(0.0, 0.0)).norm() < 1e-9);
        assert!((l.corners[1].position - view.project(1.0, 0.0)).norm() < 1e-9);
    }

    #[test]
    fn symmetric_board_is_flagged_ambiguous() {
        let board = BoardSpec::chessboard(8, 6, Some(30.0)).unwrap();
        let view = View::new(board, 180.0);
        let l = label_grid(&view.detector_grid(), &board, |u, v| view.grey(u, v), false).unwrap();
        assert!(l.ambiguous);
        // The image-based choice: corner (0, 0) is the one nearest the top-left of the image.
        let top_left = l
            .corners
            .iter()
            .map(|c| c.position.x + c.position.y)
            .fold(f64::INFINITY, f64::min);
        assert!((origin_of(&l).x + origin_of(&l).y - top_left).abs() < 1e-9);
    }

    #[test]
    fn partial_and_wrong_size_grids_are_refused() {
        let board = BoardSpec::chessboard(9, 6, Some(30.0)).unwrap();
        let view = View::new(board, 0.0);
        let grid = view.detector_grid();
        let partial: Vec<GridCorner> = grid.iter().copied().filter(|g| g.i < 7 + 7).collect();
        let e = label_grid(&partial, &board, |u, v| view.grey(u, v), false).unwrap_err();
        assert!(
            matches!(
                e,
                LabelError::Partial {
                    found: 42,
                    expected: 54,
                    ..
                }
            ),
            "{e:?}"
        );
        let l = label_grid(&partial, &board, |u, v| view.grey(u, v), true).unwrap();
        assert!(!l.complete);
        assert_eq!(l.corners.len(), 42);
        let small = BoardSpec::chessboard(7, 5, None).unwrap();
        let e = label_grid(&grid, &small, |u, v| view.grey(u, v), false).unwrap_err();
        assert!(matches!(e, LabelError::WrongSize { extent: (9, 6) }), "{e:?}");
        // One spurious corner beside a complete board is dropped.
        let mut extra = grid.clone();
        extra.push(GridCorner {
            i: 7 + 9,
            j: -3 + 2,
            position: view.project(9.0, 2.0),
            covariance: None,
        });
        let l = label_grid(&extra, &board, |u, v| view.grey(u, v), false).unwrap();
        assert_eq!(l.corners.len(), 54);
        assert!((origin_of(&l) - view.project(0.0, 0.0)).norm() < 1e-9);
        let mut twice = grid.clone();
        twice[3].i = twice[2].i;
        assert!(matches!(
            label_grid(&twice, &board, |u, v| view.grey(u, v), false),
            Err(LabelError::Invalid(_))
        ));
    }
}
