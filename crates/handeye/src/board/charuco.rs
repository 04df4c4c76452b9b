//! ChArUco detection (feature `images`): calib-targets 0.16.1's ChArUco detector (its chessboard
//! stage, per-square marker decoding and alignment to the board), run with its sweep of grid
//! settings, then our checks: corners keyed by OpenCV's ChArUco id, a homography consistency
//! check that drops corners a wrongly decoded marker put in the wrong place, and the minimum
//! number of non-collinear corners a view needs.

use calib_targets::charuco::{CharucoBoardSpec, CharucoParams, MarkerLayout, resolve_dictionary};
use calib_targets::detect as ct;
use image::GrayImage;
use nalgebra::Point2;

use crate::board::label::BoardCorner;
use crate::board::spec::{BoardSpec, CharucoMarkers};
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

/// The ChArUco corners calib-targets finds in `image`, labelled `(id % cols, id / cols)`,
/// sorted by id; or why there are none.
pub(crate) fn detect_charuco_corners(
    image: &GrayImage,
    board: &BoardSpec,
    markers: &CharucoMarkers,
) -> Result<Vec<BoardCorner>, String> {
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
