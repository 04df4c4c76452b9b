//! ChArUco detection (feature `images`), in up to three stages, each run only while a corner of
//! the board in view is still unfound: the corners seeded by the board's ArUco markers
//! ([`crate::board::aruco`], on the image halved where it is large) and grown from them into
//! their neighbourhood; calib-targets 0.16.1's ChArUco detector (its chessboard stage, per-square
//! marker decoding and alignment to the board, with its sweep of grid settings), for markers
//! that cannot be read; the markers at full resolution. Then our checks: corners keyed by
//! OpenCV's ChArUco id, a homography consistency check that drops corners a wrongly decoded
//! marker put in the wrong place, and the minimum number of non-collinear corners a view needs.

use std::collections::{BTreeMap, BTreeSet};

use calib_targets::charuco::{CharucoBoard, CharucoBoardSpec, CharucoParams, MarkerLayout, resolve_dictionary};
use calib_targets::detect as ct;
use image::GrayImage;
use nalgebra::{Matrix3, Point2};

use crate::board::aruco::{Marker, detect_markers_until};
use crate::board::image::halve;
use crate::board::label::BoardCorner;
use crate::board::spec::{BoardSpec, CharucoMarkers};
use crate::board::subpixel::{is_saddle, refine_corner};
use crate::geometry::homography;

/// calib-targets' board of `board` (OpenCV ≥ 4.6 layout), or why it cannot be made.
fn target_spec(board: &BoardSpec, markers: &CharucoMarkers) -> Result<CharucoBoardSpec, String> {
    let square = board.square_mm.ok_or("a ChArUco board spec gives its square size")?;
    let dictionary = resolve_dictionary(markers.dictionary)
        .ok_or_else(|| format!("calib-targets has no dictionary {}", markers.dictionary))?;
    Ok(CharucoBoardSpec::new(
        (board.rows + 1) as u32,
        (board.cols + 1) as u32,
        square as f32,
        (markers.marker_mm / square) as f32,
        dictionary,
    )
    .with_marker_layout(MarkerLayout::OpenCvCharuco))
}

/// Images whose shorter side is at least this many px are first searched for markers at half
/// resolution ([`halve`]: a quarter of the pixels); the corners they seed are refined at full
/// resolution all the same.
pub const HALVE_FROM_PX: u32 = 1000;

/// The ChArUco corners in `image`, labelled `(id % cols, id / cols)`, sorted by id; or why
/// there are none. In up to three stages, each run only while a corner of the board in view
/// is still unfound ([`all_in_view_found`]):
/// 1. the corners seeded by the board's markers ([`marker_corners`]), on the image halved
///    where it is large ([`HALVE_FROM_PX`]);
/// 2. calib-targets' ChArUco detector, whose corners replace those of stage 1 (stage 1 fills
///    the ids it misses: a board partly covered, which its chessboard stage does not find);
/// 3. where stage 1 ran on the halved image, the markers at full resolution, for the ids
///    still missing (markers too small to be read at half resolution).
pub(crate) fn detect_charuco_corners(
    image: &GrayImage,
    board: &BoardSpec,
    markers: &CharucoMarkers,
) -> Result<Vec<BoardCorner>, String> {
    let halved = image.width().min(image.height()) >= HALVE_FROM_PX;
    let seeded = marker_corners(image, board, markers, halved)?;
    if all_in_view_found(&seeded, board, image) {
        return Ok(seeded);
    }
    let (grid, reason) = match grid_corners(image, board, markers) {
        Ok(c) => (c, None),
        Err(e) => (Vec::new(), Some(e)),
    };
    let mut corners = merged(grid, seeded, board);
    if halved && !all_in_view_found(&corners, board, image) {
        corners = merged(corners, marker_corners(image, board, markers, false)?, board);
    }
    match reason {
        Some(e) if corners.is_empty() => Err(format!("{e}; no ArUco marker of the board decoded either")),
        _ => Ok(corners),
    }
}

/// `first` and the corners of `more` whose ids `first` lacks, sorted by id.
fn merged(mut first: Vec<BoardCorner>, more: Vec<BoardCorner>, board: &BoardSpec) -> Vec<BoardCorner> {
    let known: BTreeSet<(usize, usize)> = first.iter().map(|c| (c.col, c.row)).collect();
    first.extend(more.into_iter().filter(|c| !known.contains(&(c.col, c.row))));
    first.sort_by_key(|c| board.corner_id(c.col, c.row));
    first
}

/// Every inner corner of the board that the homography of `corners` (board plane → image)
/// puts in view ([`in_view`]) is among `corners`. `false` when `corners` determine no
/// homography (fewer than 4, or all on one line): then nothing is known of the rest of the
/// board.
fn all_in_view_found(corners: &[BoardCorner], board: &BoardSpec, image: &GrayImage) -> bool {
    let Some(h) = board_homography(corners) else {
        return false;
    };
    let found: BTreeSet<(usize, usize)> = corners.iter().map(|c| (c.col, c.row)).collect();
    (0..board.rows)
        .flat_map(|row| (0..board.cols).map(move |col| (col, row)))
        .all(|k| found.contains(&k) || in_view(&h, k, image).is_none())
}

/// The homography from the board plane (a corner's `(col, row)`) to the image fitted to
/// `corners`; `None` for fewer than 4 corners or all on one line.
fn board_homography(corners: &[BoardCorner]) -> Option<Matrix3<f64>> {
    if corners.len() < 4 || !non_collinear(corners) {
        return None;
    }
    let (from, to): (Vec<Point2<f64>>, Vec<Point2<f64>>) = corners
        .iter()
        .map(|c| (Point2::new(c.col as f64, c.row as f64), c.position))
        .unzip();
    homography::fit_homography(&from, &to)
}

/// Where `h` puts corner `(col, row)` and the image size of a square there (px), if that is
/// inside the image far enough from its edges for the smallest refinement window
/// ([`confirmed_corner`]).
fn in_view(h: &Matrix3<f64>, (col, row): (usize, usize), image: &GrayImage) -> Option<(Point2<f64>, f64)> {
    let at = |dx: f64, dy: f64| homography::apply(h, &Point2::new(col as f64 + dx, row as f64 + dy));
    let (q, qx, qy) = (at(0.0, 0.0)?, at(1.0, 0.0)?, at(0.0, 1.0)?);
    let square = (qx - q).norm().min((qy - q).norm());
    (edge_distance(image, q) >= MIN_SEED_WINDOW_PX + REFINE_REACH_PX).then_some((q, square))
}

/// Distance of `p` from the nearest edge of `image` (pixel centres at integers), px; negative
/// outside.
fn edge_distance(image: &GrayImage, p: Point2<f64>) -> f64 {
    let (w, h) = (image.width() as f64 - 1.0, image.height() as f64 - 1.0);
    p.x.min(p.y).min(w - p.x).min(h - p.y)
}

/// Smallest and largest half-window of a seeded corner's refinement, px.
const MIN_SEED_WINDOW_PX: f64 = 2.5;
const MAX_SEED_WINDOW_PX: f64 = 8.0;

/// How far beyond its half-window [`refine_corner`] reads the image around its start, px (one
/// pixel for rounding the window up, one for the bilinear samples, one for the central
/// differences, two for the estimate's moves).
const REFINE_REACH_PX: f64 = 6.0;

/// `corners` grown into their neighbourhood: an id not found next to one found (of its 8
/// neighbours), predicted by the homography of the found corners within two squares of it (at
/// least 4, not all on one line) and in view ([`in_view`]), is refined and kept as a seeded
/// corner is ([`confirmed_corner`]); repeated until nothing is added. It finds the corners
/// whose markers the image's edge cuts.
fn grown(image: &GrayImage, board: &BoardSpec, rel: f64, mut corners: Vec<BoardCorner>) -> Vec<BoardCorner> {
    loop {
        let found: BTreeSet<(usize, usize)> = corners.iter().map(|c| (c.col, c.row)).collect();
        let near = |(a, b): (usize, usize), d: usize| {
            found
                .iter()
                .filter(move |(c, r)| a.abs_diff(*c) <= d && b.abs_diff(*r) <= d)
        };
        let added: Vec<BoardCorner> = (0..board.rows)
            .flat_map(|row| (0..board.cols).map(move |col| (col, row)))
            .filter(|k| !found.contains(k) && near(*k, 1).next().is_some())
            .filter_map(|k| {
                let local: Vec<BoardCorner> = corners
                    .iter()
                    .filter(|c| c.col.abs_diff(k.0) <= 2 && c.row.abs_diff(k.1) <= 2)
                    .cloned()
                    .collect();
                let (start, square) = in_view(&board_homography(&local)?, k, image)?;
                let position = confirmed_corner(image, start, square, rel)?;
                Some(BoardCorner {
                    col: k.0,
                    row: k.1,
                    position,
                    covariance: None,
                })
            })
            .collect();
        if added.is_empty() {
            corners.sort_by_key(|c| board.corner_id(c.col, c.row));
            return corners;
        }
        corners.extend(added);
    }
}

/// A corner predicted at `start` where a square is `square` px wide, refined
/// ([`refine_corner`], window inside the white margin around the markers, whose size relative
/// to the square is `rel`, and inside the image), if it converged near its prediction on a saddle ([`is_saddle`]):
/// a corner covered or out of view is not.
fn confirmed_corner(image: &GrayImage, start: Point2<f64>, square: f64, rel: f64) -> Option<Point2<f64>> {
    // Half the white margin between a corner and the nearest marker corner, as a fraction of
    // the square: the refinement window and the saddle test stay off the markers' bits.
    let margin = 0.5 * (1.0 - rel);
    let half = (DEFAULT_SEED_WINDOW.min(0.9 * margin * std::f64::consts::SQRT_2) * square)
        .clamp(MIN_SEED_WINDOW_PX, MAX_SEED_WINDOW_PX)
        .min(edge_distance(image, start) - REFINE_REACH_PX);
    if half < MIN_SEED_WINDOW_PX {
        return None;
    }
    let p = refine_corner(image, start, half)?;
    let confirmed = (p - start).norm() < 0.25 * square && is_saddle(image, p, (0.6 * margin * square).max(2.0));
    confirmed.then_some(p)
}

/// The ChArUco corners calib-targets finds in `image`, labelled `(id % cols, id / cols)`,
/// sorted by id; or why there are none.
fn grid_corners(image: &GrayImage, board: &BoardSpec, markers: &CharucoMarkers) -> Result<Vec<BoardCorner>, String> {
    let spec = target_spec(board, markers)?;
    let configs = CharucoParams::sweep_for_board(&spec);
    // The detector is third-party code: a panic on an odd image is a miss, not a crash.
    let found = std::panic::catch_unwind(|| ct::detect_charuco_best(image, &configs))
        .map_err(|_| "the ChArUco detector failed on this image".to_string())?
        .map_err(|e| format!("no ChArUco board in the image ({e})"))?;
    let mut corners: Vec<BoardCorner> = found
        .corners
        .iter()
        .filter(|c| (c.id as usize) < board.corner_count())
        .map(|c| BoardCorner {
            col: c.id as usize % board.cols,
            row: c.id as usize / board.cols,
            position: Point2::new(c.position.x as f64, c.position.y as f64),
            covariance: c.position_covariance.map(|p| [p.xx as f64, p.xy as f64, p.yy as f64]),
        })
        .collect();
    corners.sort_by_key(|c| board.corner_id(c.col, c.row));
    corners.dedup_by_key(|c| board.corner_id(c.col, c.row));
    Ok(corners)
}

/// The side in bits and the codes (one per id, row-major bits, black = 1) of the board's marker
/// dictionary, from calib-targets' tables; `None` for a dictionary it lacks.
pub fn marker_codes(markers: &CharucoMarkers) -> Option<(usize, &'static [u64])> {
    resolve_dictionary(markers.dictionary).map(|d| (d.marker_size(), d.codes()))
}

/// Bits a decoded marker may differ from its code: half the dictionary's correction capacity,
/// at most 3 (OpenCV's default corrects up to 0.6 of it).
fn max_hamming(dictionary: &calib_targets::aruco::Dictionary) -> u8 {
    (dictionary.max_correction_bits() / 2).min(3)
}

/// The ChArUco corners seeded from the board's markers found in `image` ([`seeded_corners`]).
/// The markers are searched threshold window by threshold window
/// ([`detect_markers_until`]) until their corners leave none of the board in view unfound
/// ([`all_in_view_found`]). With `halved`, the markers are found in the image at half
/// resolution ([`halve`]) and their corners scaled back; the corners are refined in `image`
/// itself. Labelled and sorted as [`detect_charuco_corners`].
fn marker_corners(
    image: &GrayImage,
    board: &BoardSpec,
    markers: &CharucoMarkers,
    halved: bool,
) -> Result<Vec<BoardCorner>, String> {
    let spec = target_spec(board, markers)?;
    let layout = CharucoBoard::new(spec).map_err(|e| format!("not a ChArUco board calib-targets can lay out: {e}"))?;
    let rel = spec.marker_size_rel as f64;
    let hamming = max_hamming(&spec.dictionary);
    let mut corners = Vec::new();
    let mut enough = |found: &[Marker]| {
        corners = grown(image, board, rel, seeded_corners(image, board, &layout, rel, found));
        all_in_view_found(&corners, board, image)
    };
    match halved.then(|| halve(image)).flatten() {
        Some(half) => detect_markers_until(&half, spec.dictionary, hamming, |found| {
            // Pixel (i, j) of the halved image is centred at (2i + ½, 2j + ½).
            let full = |m: &Marker| Marker {
                corners: m.corners.map(|p| Point2::new(2.0 * p.x + 0.5, 2.0 * p.y + 0.5)),
                ..m.clone()
            };
            enough(&found.iter().map(full).collect::<Vec<_>>())
        }),
        None => detect_markers_until(image, spec.dictionary, hamming, &mut enough),
    };
    Ok(corners)
}

/// The ChArUco corners that `found` markers seed: each marker's four corners give a
/// homography from its square to the image, which predicts the square's corners that are
/// inner corners of the board (their ids follow from the marker's id); a corner predicted by
/// several markers starts from the mean prediction. Each is refined ([`refine_corner`], window
/// inside the white margin around the markers) and kept only if it converged near its
/// prediction on a saddle ([`is_saddle`]): a corner covered or out of view is not. Labelled
/// and sorted as [`detect_charuco_corners`].
fn seeded_corners(
    image: &GrayImage,
    board: &BoardSpec,
    layout: &CharucoBoard,
    rel: f64,
    found: &[Marker],
) -> Vec<BoardCorner> {
    let mut predictions: BTreeMap<u32, Vec<(Point2<f64>, f64)>> = BTreeMap::new();
    for marker in found {
        for (id, p, square) in square_corners(layout, marker, rel) {
            predictions.entry(id).or_default().push((p, square));
        }
    }
    predictions
        .into_iter()
        .filter_map(|(id, seeds)| {
            let n = seeds.len() as f64;
            let start = Point2::from(seeds.iter().fold(nalgebra::Vector2::zeros(), |s, (p, _)| s + p.coords) / n);
            let square = seeds.iter().map(|(_, s)| s).sum::<f64>() / n;
            confirmed_corner(image, start, square, rel).map(|position| BoardCorner {
                col: id as usize % board.cols,
                row: id as usize / board.cols,
                position,
                covariance: None,
            })
        })
        .filter(|c| c.row < board.rows)
        .collect()
}

/// Half-window of the refinement of a seeded corner, as a fraction of the square's image size
/// (as [`crate::board::detect::DEFAULT_REFINE_WINDOW`]).
const DEFAULT_SEED_WINDOW: f64 = 0.3;

/// The inner corners of `marker`'s square: id, predicted image position (px) and the square's
/// image size (px), from the homography of the marker's corners.
fn square_corners(layout: &CharucoBoard, marker: &Marker, rel: f64) -> Vec<(u32, Point2<f64>, f64)> {
    let Some((sx, sy)) = layout.marker_cell(marker.id as i32) else {
        return Vec::new();
    };
    let (x0, y0) = (sx as f64, sy as f64);
    let o = 0.5 * (1.0 - rel);
    let plane = [
        Point2::new(x0 + o, y0 + o),
        Point2::new(x0 + 1.0 - o, y0 + o),
        Point2::new(x0 + 1.0 - o, y0 + 1.0 - o),
        Point2::new(x0 + o, y0 + 1.0 - o),
    ];
    let Some(h) = homography::fit_homography(&plane, &marker.corners) else {
        return Vec::new();
    };
    let side = (0..4)
        .map(|k| (marker.corners[(k + 1) % 4] - marker.corners[k]).norm())
        .sum::<f64>()
        / 4.0;
    let square = side / rel;
    [(0, 0), (1, 0), (1, 1), (0, 1)]
        .into_iter()
        .filter_map(|(dx, dy)| {
            let (i, j) = (sx as i32 + dx, sy as i32 + dy);
            let id = layout.charuco_corner_id_from_board_corner(i, j)?;
            let p = homography::apply(&h, &Point2::new(i as f64, j as f64))?;
            Some((id, p, square))
        })
        .collect()
}

/// Largest distance of a corner from the homography of the others (board plane → image), as a
/// fraction of the local corner spacing: farther, it is not where its id says (a wrong id).
pub const MAX_HOMOGRAPHY_RESIDUAL: f64 = 0.25;

/// Drop the corners inconsistent with one plane homography of the rest: each corner is
/// predicted from a homography fitted to the other corners; the worst, if farther than
/// [`MAX_HOMOGRAPHY_RESIDUAL`] of a square's image size from its prediction, is dropped, and so
/// on (lens distortion bends a real board by far less across the squares of one view). Returns
/// the number dropped.
pub fn drop_inconsistent(corners: &mut Vec<BoardCorner>) -> usize {
    let before = corners.len();
    while corners.len() >= 5 {
        let worst = (0..corners.len())
            .filter_map(|k| residual_ratio(corners, k).map(|r| (k, r)))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        match worst {
            Some((k, r)) if r > MAX_HOMOGRAPHY_RESIDUAL => {
                corners.remove(k);
            }
            _ => break,
        }
    }
    before - corners.len()
}

/// Distance of corner `k` from the homography of the others, over the image size of a square
/// there; `None` where no homography fits.
fn residual_ratio(corners: &[BoardCorner], k: usize) -> Option<f64> {
    let plane = |c: &BoardCorner| Point2::new(c.col as f64, c.row as f64);
    let (from, to): (Vec<Point2<f64>>, Vec<Point2<f64>>) = corners
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != k)
        .map(|(_, c)| (plane(c), c.position))
        .unzip();
    let h = homography::fit_homography(&from, &to)?;
    let p = plane(&corners[k]);
    let at = |dx: f64, dy: f64| homography::apply(&h, &Point2::new(p.x + dx, p.y + dy));
    let (q, qx, qy) = (at(0.0, 0.0)?, at(1.0, 0.0)?, at(0.0, 1.0)?);
    let spacing = (qx - q).norm().min((qy - q).norm());
    (spacing > 0.0).then(|| (corners[k].position - q).norm() / spacing)
}

/// The corners do not all lie on one line of the board (they determine a pose).
pub fn non_collinear(corners: &[BoardCorner]) -> bool {
    let Some(a) = corners.first() else { return false };
    let p = |c: &BoardCorner| (c.col as i64 - a.col as i64, c.row as i64 - a.row as i64);
    let Some(b) = corners.iter().map(p).find(|d| *d != (0, 0)) else {
        return false;
    };
    corners.iter().map(p).any(|(x, y)| b.0 * y - b.1 * x != 0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn corner(col: usize, row: usize, u: f64, v: f64) -> BoardCorner {
        BoardCorner {
            col,
            row,
            position: Point2::new(u, v),
            covariance: None,
        }
    }

    /// A view of a 4 × 3 grid under a projective map, exactly.
    fn view() -> Vec<BoardCorner> {
        let mut out = Vec::new();
        for r in 0..3 {
            for c in 0..4 {
                let (x, y) = (c as f64, r as f64);
                let w = 1.0 + 0.05 * x - 0.03 * y;
                out.push(corner(
                    c,
                    r,
                    (100.0 + 40.0 * x + 5.0 * y) / w,
                    (80.0 + 3.0 * x + 38.0 * y) / w,
                ));
            }
        }
        out
    }

    #[test]
    fn a_corner_moved_by_a_square_is_dropped_and_only_it() {
        let mut clean = view();
        assert_eq!(drop_inconsistent(&mut clean), 0);
        assert_eq!(clean.len(), 12);
        let mut wrong = view();
        // Corner (2, 1) labelled as if it were (1, 1)'s neighbour one square on: its position
        // is that of (3, 1) (a wrongly decoded marker shifts a label by a square).
        wrong[6].position = wrong[7].position + nalgebra::Vector2::new(0.0, 2.0);
        assert_eq!(drop_inconsistent(&mut wrong), 1);
        assert!(wrong.iter().all(|c| (c.col, c.row) != (2, 1)));
    }

    #[test]
    fn collinear_corners_give_no_pose() {
        let row: Vec<BoardCorner> = (0..4).map(|c| corner(c, 1, c as f64, 0.0)).collect();
        assert!(!non_collinear(&row));
        let diagonal: Vec<BoardCorner> = (0..3).map(|c| corner(c, c, 0.0, 0.0)).collect();
        assert!(!non_collinear(&diagonal));
        assert!(non_collinear(&view()));
        assert!(!non_collinear(&view()[..1]));
    }
}
