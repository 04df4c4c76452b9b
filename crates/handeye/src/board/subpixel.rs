//! Corner refinement in f64 (feature `images`): the centre of point symmetry of the image around
//! the corner, on a window scaled to the board's squares.
//!
//! A chessboard corner is a centre of point symmetry: the opposite quadrants have the same
//! colour, so around the true corner `c`, `I(c + d) = I(c − d)` for every offset `d` (blur keeps
//! this; perspective breaks it only at second order in `|d|`). So `c` minimizes
//! `Σ_d w(d)·(I(c + d) − I(c − d))²` over the pixel-grid offsets `d` of a disc of radius `half`,
//! with Gaussian weights `w = exp(−|d|²/(2σ²))`, `σ = half/2`. Gauss–Newton: the Jacobian of the
//! residual is `∇I(c + d) − ∇I(c − d)`; image and gradients (central differences) are sampled
//! bilinearly; iterated until a step is below 1e-4 px.
//!
//! Unlike gradient orthogonality (OpenCV's `cornerSubPix`, Förstner), whose normal equations
//! collect the noise of every gradient in the window, including the flat inside of the squares,
//! the symmetry residual compares grey levels, and where the image is flat its Jacobian is pure
//! noise of zero mean. On the rendered boards of `tests/corners.rs` it lowers the RMS error from
//! 0.021 to 0.012 px at low noise (blur 0.8 px, noise σ = 1) and from 0.139 to 0.045 px at high
//! noise (blur 1.5 px, σ = 8; 0.042 px with the noise-adaptive smoothing below).
//!
//! **Noise-adaptive smoothing**: the window can be smoothed first by a Gaussian of `smoothing` px
//! ([`noise_adaptive_smoothing`] picks it from the image's measured noise). Smoothing keeps the
//! centre of symmetry and lowers the noise of the samples and of their gradients; on low-noise
//! real images it is left off, where it would only blur.

use crate::board::image::bilinear;
use image::GrayImage;
use nalgebra::{Matrix2, Point2, Vector2};

/// Largest pre-smoothing, px: beyond it the blur starts to merge neighbouring edges on small
/// squares.
pub const MAX_SMOOTHING: f64 = 1.5;

/// Pre-smoothing below this (px) is not worth its cost and is skipped.
pub const MIN_SMOOTHING: f64 = 0.5;

/// The pre-smoothing for an image whose noise is `sigma` grey levels: the Gaussian that brings
/// white noise down to about one grey level (a Gaussian of `s` px divides its standard deviation
/// by `2√π·s`), `0` below [`MIN_SMOOTHING`], at most [`MAX_SMOOTHING`]. `None` (noise not
/// measurable) gives `0`.
pub fn noise_adaptive_smoothing(sigma: Option<f64>) -> f64 {
    let Some(sigma) = sigma.filter(|s| s.is_finite() && *s > 0.0) else {
        return 0.0;
    };
    let s = sigma / (2.0 * std::f64::consts::PI.sqrt());
    if s < MIN_SMOOTHING { 0.0 } else { s.min(MAX_SMOOTHING) }
}

/// A chessboard corner at `p`: on a circle of radius `r` the grey level changes sign (relative to
/// its mean) exactly four times, with enough contrast.
pub(crate) fn is_saddle(image: &GrayImage, p: Point2<f64>, r: f64) -> bool {
    let samples: Option<Vec<f64>> = (0..32)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 32.0;
            bilinear(image, p.x + r * a.cos(), p.y + r * a.sin())
        })
        .collect();
    let Some(s) = samples else { return false };
    let mean = s.iter().sum::<f64>() / s.len() as f64;
    let (lo, hi) = s
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
    if hi - lo < 30.0 {
        return false;
    }
    let changes = (0..s.len())
        .filter(|&k| (s[k] > mean) != (s[(k + 1) % s.len()] > mean))
        .count();
    changes == 4
}

/// How far the image around `c` is from point symmetry, the property [`refine_corner`] relies
/// on: over the offsets `d` of a disc of radius `half` (Gaussian weights `σ = half/2`, as the
/// refinement), the weighted RMS of `I(c + d) − I(c − d)` over that of `I(c ± d)` about the
/// window's weighted mean. Near 0 on a corner (noise and blur only); about 0.3 or more where
/// one quadrant is not the colour of its opposite (a corner at the edge of something covering
/// the board), where the refined position is biased. `None` if the disc leaves the image or
/// the window is flat.
pub fn asymmetry(image: &GrayImage, c: Point2<f64>, half: f64) -> Option<f64> {
    let r = half.floor() as i64;
    let sigma2 = (half / 2.0).powi(2);
    let (mut pairs, mut weight, mut sum, mut sum2) = (0.0, 0.0, 0.0, 0.0);
    for dy in 0..=r {
        for dx in -r..=r {
            let r2 = (dx * dx + dy * dy) as f64;
            if !((dy > 0 || dx > 0) && r2 <= half * half) {
                continue;
            }
            let w = (-r2 / (2.0 * sigma2)).exp();
            let a = bilinear(image, c.x + dx as f64, c.y + dy as f64)?;
            let b = bilinear(image, c.x - dx as f64, c.y - dy as f64)?;
            pairs += w * (a - b).powi(2);
            weight += w;
            sum += w * (a + b);
            sum2 += w * (a * a + b * b);
        }
    }
    let mean = sum / (2.0 * weight);
    let spread = sum2 / (2.0 * weight) - mean * mean;
    (weight > 0.0 && spread > 1.0).then(|| (pairs / weight / (2.0 * spread)).sqrt())
}

/// Refine one corner with a window of half-size `half` px, without smoothing. `None` if the
/// window leaves the image, the fit is degenerate (no corner there), or the estimate moves
/// further than `half` from the start.
pub fn refine_corner(image: &GrayImage, start: Point2<f64>, half: f64) -> Option<Point2<f64>> {
    refine_corner_smoothed(image, start, half, 0.0)
}

/// [`refine_corner`] on the image smoothed by a Gaussian of `smoothing` px (0: none).
pub fn refine_corner_smoothed(image: &GrayImage, start: Point2<f64>, half: f64, smoothing: f64) -> Option<Point2<f64>> {
    if !(half.is_finite() && (1.0..=64.0).contains(&half) && start.x.is_finite() && start.y.is_finite()) {
        return None;
    }
    // Samples reach `half` beyond the estimate, plus a pixel for rounding, one for the bilinear
    // samples and one for the central differences; the estimate may move MOVE px before the
    // patch is cut again around it.
    const MOVE: i64 = 2;
    let reach = half.ceil() as i64 + 3 + MOVE;
    let mut patch = Patch::new(image, start, reach, smoothing)?;
    let side = patch.side as i64;
    // Offsets d of the window (one of each pair ±d) as index steps in the patch, with their
    // weights. Every sample c ± d has the fractional part of c, so one set of bilinear weights
    // serves the whole window, and the cell of c − d is that of c minus d's step.
    let sigma2 = (half / 2.0).powi(2);
    let r = half.floor() as i64;
    let mut offsets: Vec<(usize, f64)> = Vec::with_capacity(((r + 1) * (2 * r + 1)) as usize);
    for dy in 0..=r {
        for dx in -r..=r {
            let r2 = (dx * dx + dy * dy) as f64;
            if (dy > 0 || dx > 0) && r2 <= half * half {
                offsets.push(((dy * side + dx) as usize, (-r2 / (2.0 * sigma2)).exp()));
            }
        }
    }
    let reach_index = (r * side + r) as usize;
    let s = patch.side;
    let mut c = start;
    for _ in 0..32 {
        let (fx, fy) = (c.x - patch.x0 as f64, c.y - patch.y0 as f64);
        let (ix, iy) = (fx.floor(), fy.floor());
        // Cells of c ± d (and the ones to their right and below) inside the patch, off its
        // border, where the gradients are not defined.
        let (lo, hi) = (r as f64 + 1.0, (s as i64 - r - 3) as f64);
        if !(ix >= lo && iy >= lo && ix <= hi && iy <= hi) {
            patch = Patch::new(image, c, reach, smoothing)?;
            continue;
        }
        let (tx, ty) = (fx - ix, fy - iy);
        let w = [(1.0 - tx) * (1.0 - ty), tx * (1.0 - ty), (1.0 - tx) * ty, tx * ty];
        let centre = iy as usize * s + ix as usize;
        if centre < reach_index || centre + reach_index + s + 1 >= patch.cells.len() {
            return None;
        }
        let cells = &patch.cells[centre - reach_index..centre + reach_index + s + 2];
        let mid = reach_index;
        let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for &(k, weight) in &offsets {
            let (p, q) = (mid + k, mid - k);
            let (p00, p10, p01, p11) = (cells[p], cells[p + 1], cells[p + s], cells[p + s + 1]);
            let (q00, q10, q01, q11) = (cells[q], cells[q + 1], cells[q + s], cells[q + s + 1]);
            // Bilinear samples at c + d minus those at c − d: value, ∂x, ∂y.
            let diff = |k: usize| {
                w[0] * (p00[k] - q00[k])
                    + w[1] * (p10[k] - q10[k])
                    + w[2] * (p01[k] - q01[k])
                    + w[3] * (p11[k] - q11[k])
            };
            let (res, jx, jy) = (diff(0), diff(1), diff(2));
            a11 += weight * jx * jx;
            a12 += weight * jx * jy;
            a22 += weight * jy * jy;
            b1 += weight * jx * res;
            b2 += weight * jy * res;
        }
        let a = Matrix2::new(a11, a12, a12, a22);
        let det = a.determinant();
        if !(det.is_finite() && det > 1e-9 * a.trace().powi(2).max(1e-300)) {
            return None;
        }
        let step = -(a.try_inverse()? * Vector2::new(b1, b2));
        c += step;
        if (c - start).norm() > half || !(c.x.is_finite() && c.y.is_finite()) {
            return None;
        }
        if step.norm() < 1e-4 {
            return Some(c);
        }
    }
    Some(c)
}

/// A square of the image in f64 around a point (optionally smoothed): per pixel its grey level
/// and central-difference gradient (zero on the border); pixel centres at integer image
/// coordinates.
struct Patch {
    x0: i64,
    y0: i64,
    side: usize,
    /// `[value, ∂x, ∂y]`, row-major.
    cells: Vec<[f64; 3]>,
}

impl Patch {
    /// The pixels within `reach` (Chebyshev) of the pixel nearest `centre`; `None` if they leave
    /// the image (a smoothed patch also needs `⌈3·smoothing⌉` more on each side).
    fn new(image: &GrayImage, centre: Point2<f64>, reach: i64, smoothing: f64) -> Option<Patch> {
        let smoothing = if smoothing.is_finite() && smoothing > 0.0 {
            smoothing.min(8.0)
        } else {
            0.0
        };
        let k = (3.0 * smoothing).ceil() as i64;
        let (w, h) = (image.width() as i64, image.height() as i64);
        let (xc, yc) = (centre.x.round() as i64, centre.y.round() as i64);
        let outer = reach + k;
        let (x0, y0) = (xc - outer, yc - outer);
        let n = (2 * outer + 1) as usize;
        if x0 < 0 || y0 < 0 || x0 + n as i64 > w || y0 + n as i64 > h {
            return None;
        }
        let raw = image.as_raw();
        let row = w as usize;
        let mut value = Vec::with_capacity(n * n);
        for y in 0..n {
            let start = (y0 as usize + y) * row + x0 as usize;
            value.extend(raw[start..start + n].iter().map(|&p| p as f64));
        }
        let (side, value) = if k > 0 {
            (
                (2 * reach + 1) as usize,
                gaussian_crop(&value, n, k as usize, smoothing),
            )
        } else {
            (n, value)
        };
        let mut cells: Vec<[f64; 3]> = value.iter().map(|&v| [v, 0.0, 0.0]).collect();
        for y in 1..side - 1 {
            for x in 1..side - 1 {
                let i = y * side + x;
                cells[i][1] = (value[i + 1] - value[i - 1]) / 2.0;
                cells[i][2] = (value[i + side] - value[i - side]) / 2.0;
            }
        }
        Some(Patch {
            x0: x0 + k,
            y0: y0 + k,
            side,
            cells,
        })
    }
}

/// Separable Gaussian smoothing (σ `sigma`, radius `k`) of an `n × n` square, keeping the inner
/// `(n − 2k)²` where the kernel is complete.
fn gaussian_crop(values: &[f64], n: usize, k: usize, sigma: f64) -> Vec<f64> {
    let kernel: Vec<f64> = (0..=2 * k)
        .map(|i| {
            let d = i as f64 - k as f64;
            (-d * d / (2.0 * sigma * sigma)).exp()
        })
        .collect();
    let total: f64 = kernel.iter().sum();
    let kernel: Vec<f64> = kernel.iter().map(|v| v / total).collect();
    let m = n - 2 * k;
    // Rows first (all n rows, inner m columns), then columns.
    let mut rows = vec![0.0; n * m];
    for y in 0..n {
        for x in 0..m {
            rows[y * m + x] = kernel.iter().enumerate().map(|(i, w)| w * values[y * n + x + i]).sum();
        }
    }
    let mut out = vec![0.0; m * m];
    for y in 0..m {
        for x in 0..m {
            out[y * m + x] = kernel.iter().enumerate().map(|(i, w)| w * rows[(y + i) * m + x]).sum();
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Luma;

    /// A corner at `c` between two dark and two light quadrants, rotated by `angle`, rendered
    /// with 8×8 supersampling and a Gaussian blur of 0.8 px (a sharp lens).
    fn corner_image(c: Point2<f64>, angle: f64) -> GrayImage {
        let (s, co) = angle.sin_cos();
        let sharp = GrayImage::from_fn(41, 41, |x, y| {
            let mut sum = 0.0_f64;
            for sy in 0..8 {
                for sx in 0..8 {
                    let u = x as f64 - 0.5 + (sx as f64 + 0.5) / 8.0 - c.x;
                    let v = y as f64 - 0.5 + (sy as f64 + 0.5) / 8.0 - c.y;
                    let (a, b) = (co * u + s * v, -s * u + co * v);
                    sum += if (a > 0.0) == (b > 0.0) { 30.0 } else { 220.0 };
                }
            }
            Luma([(sum / 64.0).round() as u8])
        });
        imageproc::filter::gaussian_blur_f32(&sharp, 0.8)
    }

    #[test]
    fn finds_a_rendered_corner_within_three_hundredths_of_a_pixel() {
        for smoothing in [0.0, 1.0] {
            for (c, angle) in [
                (Point2::new(20.3, 19.8), 0.3),
                (Point2::new(20.71, 20.05), 1.1),
                (Point2::new(19.5, 20.5), -0.4),
            ] {
                let img = corner_image(c, angle);
                let found = refine_corner_smoothed(&img, Point2::new(20.0, 20.0), 5.0, smoothing).unwrap();
                // Bilinear sampling of an 8-bit image leaves a phase-dependent error of about a
                // hundredth of a pixel on a single sharp corner (board level: tests/corners.rs).
                assert!(
                    (found - c).norm() < 0.03,
                    "{c} at {angle}, smoothing {smoothing}: {found}"
                );
            }
        }
        let flat = GrayImage::from_pixel(41, 41, Luma([100]));
        assert!(refine_corner(&flat, Point2::new(20.0, 20.0), 5.0).is_none());
        // The window would leave the image.
        assert!(refine_corner(&corner_image(Point2::new(2.0, 2.0), 0.2), Point2::new(2.0, 2.0), 5.0).is_none());
        assert!(refine_corner(&flat, Point2::new(f64::NAN, 20.0), 5.0).is_none());
    }

    #[test]
    fn a_quadrant_of_another_grey_is_asymmetric() {
        let c = Point2::new(20.3, 19.8);
        let clean = corner_image(c, 0.3);
        let a = asymmetry(&clean, c, 6.0).unwrap();
        assert!(a < 0.05, "clean corner: {a}");
        // The quadrant right of and below the corner (dark on the clean image) turned mid-grey,
        // as where something covering the board ends at the corner.
        let (s, co) = 0.3_f64.sin_cos();
        let covered = GrayImage::from_fn(41, 41, |x, y| {
            let (u, v) = (x as f64 - c.x, y as f64 - c.y);
            let (a, b) = (co * u + s * v, -s * u + co * v);
            let p = clean.get_pixel(x, y).0[0];
            Luma([if a > 1.5 && b > 1.5 { 110 } else { p }])
        });
        let a = asymmetry(&covered, c, 6.0).unwrap();
        assert!(a > 0.25, "covered quadrant: {a}");
        assert!(asymmetry(&GrayImage::from_pixel(41, 41, Luma([100])), c, 6.0).is_none());
        assert!(asymmetry(&clean, Point2::new(3.0, 3.0), 6.0).is_none());
    }

    #[test]
    fn a_straight_edge_is_no_corner() {
        // Along an edge every point is a centre of symmetry of the edge only up to the sign of
        // the step: I(c + d) − I(c − d) = ±contrast, and the normal equations are singular
        // along the edge; the fit must fail or leave the window, never return a point.
        let edge = GrayImage::from_fn(41, 41, |x, _| Luma([if x < 20 { 30 } else { 220 }]));
        let edge = imageproc::filter::gaussian_blur_f32(&edge, 0.8);
        assert!(refine_corner(&edge, Point2::new(20.0, 20.0), 5.0).is_none());
    }

    #[test]
    fn smoothing_follows_the_measured_noise() {
        assert_eq!(noise_adaptive_smoothing(None), 0.0);
        assert_eq!(noise_adaptive_smoothing(Some(1.0)), 0.0);
        assert_eq!(noise_adaptive_smoothing(Some(f64::NAN)), 0.0);
        assert!((noise_adaptive_smoothing(Some(3.0)) - 3.0 / (2.0 * std::f64::consts::PI.sqrt())).abs() < 1e-12);
        assert_eq!(noise_adaptive_smoothing(Some(50.0)), MAX_SMOOTHING);
    }
}
