//! ArUco markers found in a whole image (feature `images`): the first stage of ChArUco detection
//! ([`crate::board::charuco`]).
//!
//! Candidates are the outer contours of the dark regions of an adaptive threshold (mean of a
//! square window minus 7 grey levels, as OpenCV's `adaptiveThreshConstant`; three window sizes),
//! fitted by a quadrilateral whose sides are least-squares lines through the contour. Each
//! candidate is read through the quad's homography (the mean of 3 × 3 bilinear samples in the
//! middle of each bit cell, Otsu's threshold, a black border required) and matched against the
//! dictionary's codes (calib-targets' tables) in its four rotations; the quad's corners are then
//! ordered so that the first is the marker's top-left corner as printed (OpenCV's order).

use calib_targets::aruco::Dictionary;
use image::GrayImage;
use imageproc::contours::{BorderType, find_contours};
use nalgebra::{Matrix2, Point2, Vector2};

use crate::board::image::bilinear;
use crate::geometry::homography;

/// A decoded marker.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Its id in the dictionary.
    pub id: u32,
    /// Its corners in the image, px: top-left, top-right, bottom-right, bottom-left as printed.
    pub corners: [Point2<f64>; 4],
    /// Bits that differ from the dictionary's code.
    pub hamming: u8,
}

/// Shortest side of a candidate quad, px.
const MIN_SIDE_PX: f64 = 8.0;

/// How far outside the contour the marker's edge lies, px: the contour runs through the centres
/// of the region's boundary pixels, half a pixel inside the edge between them and their
/// neighbours (on the real ric images the fewest bits are misread at this offset: 2 of 14
/// markers with one wrong bit, against 5 at 0 px and 2 at 1 px).
const EDGE_OFFSET_PX: f64 = 0.5;

/// Half-sizes of the adaptive threshold's windows, px.
const THRESHOLD_RADII: [u32; 3] = [3, 7, 13];

/// Grey levels below the window mean for a pixel to count as dark.
const THRESHOLD_DELTA: i32 = 7;

/// The markers of `dictionary` in `image` with at most `max_hamming` wrong bits, one per id
/// (the one with the fewest wrong bits, then the largest), sorted by id.
pub fn detect_markers(image: &GrayImage, dictionary: Dictionary, max_hamming: u8) -> Vec<Marker> {
    detect_markers_until(image, dictionary, max_hamming, |_| false)
}

/// [`detect_markers`], threshold window by window: after each, `enough` is given the markers
/// found so far (as [`detect_markers`] returns them), and the search stops when it says so.
pub fn detect_markers_until(
    image: &GrayImage,
    dictionary: Dictionary,
    max_hamming: u8,
    mut enough: impl FnMut(&[Marker]) -> bool,
) -> Vec<Marker> {
    let mut found: Vec<(Marker, f64)> = Vec::new();
    let sorted = |found: &[(Marker, f64)]| {
        let mut out: Vec<Marker> = found.iter().map(|(m, _)| m.clone()).collect();
        out.sort_by_key(|m| m.id);
        out
    };
    let sums = BoxSums::new(image);
    for radius in THRESHOLD_RADII {
        for quad in candidate_quads(image, &sums, radius) {
            let Some(marker) = decode(image, &quad, &dictionary, max_hamming) else {
                continue;
            };
            let size = perimeter(&marker.corners);
            match found.iter_mut().find(|(m, _)| m.id == marker.id) {
                Some(best) if (marker.hamming, -size) < (best.0.hamming, -best.1) => *best = (marker, size),
                Some(_) => {}
                None => found.push((marker, size)),
            }
        }
        if enough(&sorted(&found)) {
            break;
        }
    }
    sorted(&found)
}

/// The quads of the dark regions of `image` thresholded with windows of half-size `radius`,
/// clockwise in the image (y down).
fn candidate_quads(image: &GrayImage, sums: &BoxSums, radius: u32) -> Vec<[Point2<f64>; 4]> {
    let dark = sums.dark(image, radius, THRESHOLD_DELTA);
    let (w, h) = (image.width() as f64, image.height() as f64);
    find_contours::<i32>(&dark)
        .into_iter()
        .filter(|c| c.border_type == BorderType::Outer && c.points.len() as f64 >= 4.0 * MIN_SIDE_PX)
        .filter_map(|c| {
            let points: Vec<Point2<f64>> = c.points.iter().map(|p| Point2::new(p.x as f64, p.y as f64)).collect();
            fit_quad(&points)
        })
        .filter(|q| {
            q.iter()
                .all(|p| p.x >= 1.0 && p.y >= 1.0 && p.x <= w - 2.0 && p.y <= h - 2.0)
        })
        .collect()
}

/// Sums of an image's grey levels over axis-aligned boxes, from its integral image (one more row
/// and column than the image, zeros first). Kept modulo 2³² (wrapping): a box's sum, at most
/// 255 × its pixel count, is exact as long as it is below 2³², whatever the image's size.
struct BoxSums {
    width: usize,
    height: usize,
    integral: Vec<u32>,
}

impl BoxSums {
    fn new(image: &GrayImage) -> Self {
        let (width, height) = (image.width() as usize, image.height() as usize);
        let stride = width + 1;
        let mut integral = vec![0u32; stride * (height + 1)];
        for (y, row) in image.as_raw().chunks_exact(width).enumerate() {
            let mut run = 0u32;
            for (x, &p) in row.iter().enumerate() {
                run = run.wrapping_add(p as u32);
                integral[(y + 1) * stride + x + 1] = integral[y * stride + x + 1].wrapping_add(run);
            }
        }
        Self {
            width,
            height,
            integral,
        }
    }

    /// The dark pixels of `image` (255, others 0): grey level below the mean of the
    /// (2·radius + 1)² window around it (cut at the image's edges), rounded down, minus `delta`
    /// (imageproc's `adaptive_threshold`, inverted). For a grey level `p` and a window of `n`
    /// pixels summing to `s`: `p < ⌊s/n⌋ − delta` ⟺ `s ≥ (p + delta + 1)·n`, with no division.
    fn dark(&self, image: &GrayImage, radius: u32, delta: i32) -> GrayImage {
        let (r, stride) = (radius as usize, self.width + 1);
        let mut out = vec![0u8; self.width * self.height];
        for y in 0..self.height {
            let (y0, y1) = (y.saturating_sub(r), (y + r + 1).min(self.height));
            let top = &self.integral[y0 * stride..(y0 + 1) * stride];
            let bottom = &self.integral[y1 * stride..(y1 + 1) * stride];
            let row = &image.as_raw()[y * self.width..(y + 1) * self.width];
            let dst = &mut out[y * self.width..(y + 1) * self.width];
            let rows = (y1 - y0) as i64;
            let mut mark = |x: usize, x0: usize, x1: usize| {
                let sum = bottom[x1]
                    .wrapping_sub(bottom[x0])
                    .wrapping_sub(top[x1])
                    .wrapping_add(top[x0]);
                if sum as i64 >= (row[x] as i64 + delta as i64 + 1) * rows * (x1 - x0) as i64 {
                    dst[x] = 255;
                }
            };
            for x in 0..self.width {
                mark(x, x.saturating_sub(r), (x + r + 1).min(self.width));
            }
        }
        GrayImage::from_raw(self.width as u32, self.height as u32, out).expect("the buffer has the image's size")
    }
}

/// The quadrilateral a closed contour outlines, clockwise (y down), its corners where the
/// least-squares lines of its sides meet; `None` if the contour is not close to a convex quad
/// with sides of at least [`MIN_SIDE_PX`].
fn fit_quad(points: &[Point2<f64>]) -> Option<[Point2<f64>; 4]> {
    fit_clockwise(points).or_else(|| {
        // A counter-clockwise contour, walked backwards.
        let reversed: Vec<Point2<f64>> = points.iter().rev().copied().collect();
        fit_clockwise(&reversed)
    })
}

/// [`fit_quad`] of a contour that runs clockwise (y down); `None` otherwise.
fn fit_clockwise(points: &[Point2<f64>]) -> Option<[Point2<f64>; 4]> {
    let mut idx = quad_corner_indices(points)?;
    idx.sort_unstable();
    let coarse = idx.map(|i| points[i]);
    if signed_area(&coarse) <= 0.0 {
        return None;
    }
    let sides: Vec<f64> = (0..4).map(|k| (coarse[(k + 1) % 4] - coarse[k]).norm()).collect();
    if sides.iter().any(|s| *s < MIN_SIDE_PX) || !convex(&coarse) {
        return None;
    }
    // Blur rounds the corners: a contour point may be off the coarse quad by a tenth of a side.
    let tolerance = (0.1 * sides.iter().sum::<f64>() / 4.0).max(2.0);
    if points
        .iter()
        .any(|p| squared_distance_to_quad(&coarse, p) > tolerance * tolerance)
    {
        return None;
    }
    let lines: Option<Vec<(Point2<f64>, Vector2<f64>)>> = (0..4)
        .map(|k| {
            let (p, d) = side_line(points, idx[k], idx[(k + 1) % 4])?;
            let e = (coarse[(k + 1) % 4] - coarse[k]).normalize();
            Some((p + Vector2::new(e.y, -e.x) * EDGE_OFFSET_PX, d))
        })
        .collect();
    let lines = lines?;
    let mut out = coarse;
    for k in 0..4 {
        let refined = intersect(&lines[(k + 3) % 4], &lines[k])?;
        // The side lines meet near the coarse corner, or the contour is no quad.
        if (refined - coarse[k]).norm() > 2.0 * tolerance {
            return None;
        }
        out[k] = refined;
    }
    Some(out)
}

/// Indices of four contour points that span the quad: the farthest from the centroid, the
/// farthest from that one, and the farthest on each side of the line through them.
fn quad_corner_indices(points: &[Point2<f64>]) -> Option<[usize; 4]> {
    let n = points.len() as f64;
    let centroid = points.iter().fold(Vector2::zeros(), |s, p| s + p.coords) / n;
    let argmax = |f: &dyn Fn(&Point2<f64>) -> f64| {
        points
            .iter()
            .enumerate()
            .max_by(|a, b| f(a.1).total_cmp(&f(b.1)))
            .map(|(i, _)| i)
    };
    let a = argmax(&|p| (p.coords - centroid).norm_squared())?;
    let b = argmax(&|p| (p - points[a]).norm_squared())?;
    let d = points[b] - points[a];
    let cross = |p: &Point2<f64>| d.x * (p.y - points[a].y) - d.y * (p.x - points[a].x);
    let c = argmax(&|p| cross(p))?;
    let e = argmax(&|p| -cross(p))?;
    let mut idx = [a, b, c, e];
    idx.sort_unstable();
    (idx.windows(2).all(|w| w[0] != w[1])).then_some([a, b, c, e])
}

/// Twice the signed area (positive: clockwise with y down).
fn signed_area(q: &[Point2<f64>; 4]) -> f64 {
    (0..4)
        .map(|k| {
            let (p, r) = (q[k], q[(k + 1) % 4]);
            p.x * r.y - r.x * p.y
        })
        .sum()
}

/// Every turn of the quad (clockwise, y down) goes the same way.
fn convex(q: &[Point2<f64>; 4]) -> bool {
    (0..4).all(|k| {
        let (a, b, c) = (q[k], q[(k + 1) % 4], q[(k + 2) % 4]);
        let (u, v) = (b - a, c - b);
        u.x * v.y - u.y * v.x > 0.0
    })
}

/// Squared distance from `p` to the nearest side of the quad.
fn squared_distance_to_quad(q: &[Point2<f64>; 4], p: &Point2<f64>) -> f64 {
    (0..4)
        .map(|k| {
            let (a, b) = (q[k], q[(k + 1) % 4]);
            let ab = b - a;
            let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
            (p - (a + ab * t)).norm_squared()
        })
        .fold(f64::INFINITY, f64::min)
}

/// The least-squares line (a point and a unit direction) through the contour points strictly
/// between indices `from` and `to` (cyclic), leaving out a sixth of the side at each end, where
/// the corner is rounded by blur.
fn side_line(points: &[Point2<f64>], from: usize, to: usize) -> Option<(Point2<f64>, Vector2<f64>)> {
    let n = points.len();
    let len = (to + n - from) % n;
    let trim = len / 6;
    let side: Vec<Point2<f64>> = (trim..=len.saturating_sub(trim))
        .map(|k| points[(from + k) % n])
        .collect();
    if side.len() < 3 {
        return None;
    }
    let mean = side.iter().fold(Vector2::zeros(), |s, p| s + p.coords) / side.len() as f64;
    let scatter = side.iter().fold(Matrix2::zeros(), |s, p| {
        let d = p.coords - mean;
        s + d * d.transpose()
    });
    let eig = scatter.symmetric_eigen();
    let dir = eig.eigenvectors.column(eig.eigenvalues.imax()).into_owned();
    Some((Point2::from(mean), dir))
}

/// Where two lines (point, direction) meet; `None` if they are near parallel.
fn intersect(a: &(Point2<f64>, Vector2<f64>), b: &(Point2<f64>, Vector2<f64>)) -> Option<Point2<f64>> {
    let m = Matrix2::new(a.1.x, -b.1.x, a.1.y, -b.1.y);
    let t = m.try_inverse()? * (b.0 - a.0);
    let p = a.0 + a.1 * t.x;
    (p.x.is_finite() && p.y.is_finite()).then_some(p)
}

/// Perimeter of a quad, px.
fn perimeter(q: &[Point2<f64>; 4]) -> f64 {
    (0..4).map(|k| (q[(k + 1) % 4] - q[k]).norm()).sum()
}

/// The marker inside `quad` (clockwise), with its corners rotated so that the first is its
/// top-left as printed; `None` if its border is not black or no code of the dictionary is within
/// `max_hamming` bits of what is read there.
fn decode(image: &GrayImage, quad: &[Point2<f64>; 4], dictionary: &Dictionary, max_hamming: u8) -> Option<Marker> {
    let bits = dictionary.marker_size();
    let cells = read_cells(image, quad, bits + 2)?;
    let threshold = otsu(&cells)?;
    let black: Vec<bool> = cells.iter().map(|v| *v < threshold).collect();
    let n = bits + 2;
    let border = (0..n * n).filter(|&k| {
        let (x, y) = (k % n, k / n);
        x == 0 || y == 0 || x == n - 1 || y == n - 1
    });
    let (white_border, border_cells) = border.fold((0, 0), |(w, t), k| (w + usize::from(!black[k]), t + 1));
    if white_border as f64 > MAX_WHITE_BORDER * border_cells as f64 {
        return None;
    }
    // The code read with corner `shift` of the quad as the marker's top-left: bit y·bits + x.
    let code = |shift: usize| -> u64 {
        let mut code = 0u64;
        for y in 0..bits {
            for x in 0..bits {
                // Cell (x, y) of the marker is, in the quad's own grid, turned by `shift`.
                let (qx, qy) = match shift {
                    0 => (x, y),
                    1 => (bits - 1 - y, x),
                    2 => (bits - 1 - x, bits - 1 - y),
                    _ => (y, bits - 1 - x),
                };
                if black[(qy + 1) * n + qx + 1] {
                    code |= 1 << (y * bits + x);
                }
            }
        }
        code
    };
    let (shift, id, hamming) = (0..4)
        .flat_map(|shift| {
            let c = code(shift);
            dictionary
                .codes()
                .iter()
                .enumerate()
                .map(move |(id, d)| (shift, id, (c ^ d).count_ones()))
        })
        .min_by_key(|m| m.2)?;
    (hamming <= max_hamming as u32).then(|| Marker {
        id: id as u32,
        corners: std::array::from_fn(|k| quad[(k + shift) % 4]),
        hamming: hamming as u8,
    })
}

/// Largest fraction of a marker's border cells read white.
const MAX_WHITE_BORDER: f64 = 0.15;

/// The mean grey level of each of the `n × n` cells of the quad (row-major from its first
/// corner), from 3 × 3 bilinear samples in the middle 60 % of each cell; `None` if the quad
/// leaves the image.
fn read_cells(image: &GrayImage, quad: &[Point2<f64>; 4], n: usize) -> Option<Vec<f64>> {
    let unit = [
        Point2::new(0.0, 0.0),
        Point2::new(1.0, 0.0),
        Point2::new(1.0, 1.0),
        Point2::new(0.0, 1.0),
    ];
    let h = homography::fit_homography(&unit, quad)?;
    let mut out = Vec::with_capacity(n * n);
    for cy in 0..n {
        for cx in 0..n {
            let mut sum = 0.0;
            for (i, j) in (0..9).map(|k| (k % 3, k / 3)) {
                let u = (cx as f64 + 0.2 + 0.3 * i as f64) / n as f64;
                let v = (cy as f64 + 0.2 + 0.3 * j as f64) / n as f64;
                let p = homography::apply(&h, &Point2::new(u, v))?;
                sum += bilinear(image, p.x, p.y)?;
            }
            out.push(sum / 9.0);
        }
    }
    Some(out)
}

/// Otsu's threshold of `values`: the split of the sorted values that maximizes the variance
/// between the two classes (the midpoint of the two values around it); `None` if all are equal.
fn otsu(values: &[f64]) -> Option<f64> {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len() as f64;
    let total: f64 = v.iter().sum();
    let mut low = 0.0;
    let mut best: Option<(f64, f64)> = None;
    for k in 1..v.len() {
        low += v[k - 1];
        if v[k] - v[k - 1] <= 0.0 {
            continue;
        }
        let (w0, w1) = (k as f64, n - k as f64);
        let between = w0 * w1 * (low / w0 - (total - low) / w1).powi(2);
        if best.is_none_or(|b| between > b.0) {
            best = Some((between, 0.5 * (v[k - 1] + v[k])));
        }
    }
    best.map(|b| b.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_dark_pixels_are_imageprocs_adaptive_threshold_inverted() {
        // A seeded texture with flat and busy parts; windows cut at every edge.
        let mut state = 12345u32;
        let image = GrayImage::from_fn(37, 23, |x, y| {
            state = state.wrapping_mul(1_103_515_245).wrapping_add(12345);
            let noise = (state >> 16) % 40;
            image::Luma([if (x / 6 + y / 5) % 2 == 0 {
                30 + noise
            } else {
                200 + noise / 2
            } as u8])
        });
        let sums = BoxSums::new(&image);
        for radius in [1, 3, 7, 13, 40] {
            let ours = sums.dark(&image, radius, THRESHOLD_DELTA);
            let theirs = imageproc::contrast::adaptive_threshold(&image, radius, THRESHOLD_DELTA);
            let inverted: Vec<u8> = theirs.as_raw().iter().map(|p| 255 - p).collect();
            assert_eq!(ours.as_raw(), &inverted, "radius {radius}");
        }
    }

    /// A filled axis-aligned square's contour, clockwise from its top-left, is fitted exactly.
    #[test]
    fn a_square_contour_gives_its_corners() {
        let mut points = Vec::new();
        for x in 10..30 {
            points.push(Point2::new(x as f64, 10.0));
        }
        for y in 10..30 {
            points.push(Point2::new(30.0, y as f64));
        }
        for x in (11..=30).rev() {
            points.push(Point2::new(x as f64, 30.0));
        }
        for y in (11..=30).rev() {
            points.push(Point2::new(10.0, y as f64));
        }
        let q = fit_quad(&points).expect("a quad");
        // The edge lies half a pixel outside the contour's pixel centres.
        let mut corners: Vec<(i64, i64)> = q
            .iter()
            .map(|p| ((2.0 * p.x).round() as i64, (2.0 * p.y).round() as i64))
            .collect();
        corners.sort_unstable();
        assert_eq!(corners, vec![(19, 19), (19, 61), (61, 19), (61, 61)]);
        assert!(signed_area(&q) > 0.0);
        // A triangle is no quad.
        let triangle: Vec<Point2<f64>> = (0..30)
            .map(|k| Point2::new(k as f64, 0.0))
            .chain((0..30).map(|k| Point2::new(30.0 - k as f64, k as f64)))
            .chain((0..30).map(|k| Point2::new(0.0, 30.0 - k as f64)))
            .collect();
        assert!(fit_quad(&triangle).is_none());
    }
}
