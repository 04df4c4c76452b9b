//! The coarse-to-fine ChESS corner pass (feature `images`), driven stage by stage.
//!
//! It gives the corner cloud chess-corners 2.1.0's pyramid pass gives (the same seeds, peaks,
//! saddle-point positions and orientations; `tests::same_corners_as_chess_corners` checks it on
//! real images) in a fraction of the time: the ChESS response (Bennett & Lasenby 2014,
//! `R = SR − DR − 16·|μₙ − μₗ|` on the 16-sample ring of radius 5) is our own, written so the
//! compiler vectorizes it, and around each seed it is computed only where the peak search reads
//! it. chess-corners computes it on the whole `25 × 25` px window of a seed, of which the peak
//! search reads the central `11 × 11`. Peak search, refiners, duplicate merging and orientation
//! are chess-corners-core's own stages.

use calib_targets::chessboard::ChessCorner;
use calib_targets::core::AxisEstimate;
use chess_corners::{
    DetectionStrategy, DetectorConfig, ImageRefiner, MultiscaleConfig, OnRefinerReject, UpscaleConfig,
};
use chess_corners_core::{
    CenterOfMassRefiner, ChessParams, Corner, ImageView, Refiner, RefinerKind, ResponseMap, describe_corners,
    detect_peaks_from_response_with_refine_radius, merge_corners_simple, refine_corners_on_image_with_fallback,
};
use nalgebra::Point2;

/// The ChESS ring of radius 5 (16 samples, clockwise from the top), as offsets `(dx, dy)`.
const RING: [(i32, i32); 16] = [
    (0, -5),
    (2, -5),
    (3, -3),
    (5, -2),
    (5, 0),
    (5, 2),
    (3, 3),
    (2, 5),
    (0, 5),
    (-2, 5),
    (-3, 3),
    (-5, 2),
    (-5, 0),
    (-5, -2),
    (-3, -3),
    (-2, -5),
];
const RING_RADIUS: usize = 5;

/// The settings of the pass, lowered from a chess-corners [`DetectorConfig`].
#[derive(Debug, Clone)]
pub(crate) struct CoarseToFine {
    params: ChessParams,
    refiner: RefinerKind,
    merge_radius: f32,
    /// Seed window radius at the coarse level, px.
    refinement_radius: u32,
}

impl CoarseToFine {
    /// The pass for `cfg`, or `None` where it would not reproduce chess-corners' own (any
    /// strategy but ChESS with the radius-5 ring and a saddle-point refiner over the centre of
    /// mass, upscaling, position covariances, or a single-scale config).
    pub(crate) fn new(cfg: &DetectorConfig) -> Option<Self> {
        let DetectionStrategy::Chess(chess) = &cfg.strategy else {
            return None;
        };
        let MultiscaleConfig::Pyramid { refinement_radius, .. } = cfg.multiscale else {
            return None;
        };
        let params = cfg.chess_params();
        let Some(ImageRefiner::SaddlePoint(saddle)) = cfg.refiner else {
            return None;
        };
        let plain = chess.on_refiner_reject == OnRefinerReject::KeepCenterOfMass
            && params.ring_radius() as usize == RING_RADIUS
            && cfg.upscale == UpscaleConfig::default()
            && cfg.uncertainty == chess_corners::Uncertainty::Off;
        plain.then_some(Self {
            params,
            refiner: RefinerKind::SaddlePoint(saddle),
            merge_radius: cfg.merge_radius,
            refinement_radius,
        })
    }

    fn refiners(&self) -> (Refiner, Refiner) {
        (
            Refiner::from_kind(self.refiner.clone()).with_covariance(false),
            Refiner::CenterOfMass(CenterOfMassRefiner::new(self.params.center_of_mass)).with_covariance(false),
        )
    }

    /// Margin the refiners need around a peak, px.
    fn refine_border(&self) -> usize {
        let (a, b) = self.refiners();
        use chess_corners_core::CornerRefiner;
        a.radius().max(b.radius()).max(0) as usize
    }

    /// ChESS corners of the `width × height` grey image `data`, seeded at `1/scale` of its
    /// resolution (`scale` a power of two ≥ 2; the caller keeps the seed level's sides ≥ 120 px
    /// as chess-corners' pyramid does), in full-image pixels.
    pub(crate) fn corners(&self, data: &[u8], width: usize, height: usize, scale: u32) -> Vec<ChessCorner> {
        if data.len() != width * height || scale < 2 {
            return Vec::new();
        }
        // `scale ≥ 2`: the first halving reads the image itself (no copy of it).
        let mut coarse = downsample(data, width, height);
        for _ in 1..scale.trailing_zeros() {
            coarse = downsample(&coarse.0, coarse.1, coarse.2);
        }
        let (cdata, cw, ch) = coarse;
        if cw <= 2 * RING_RADIUS || ch <= 2 * RING_RADIUS {
            return Vec::new();
        }
        let (mut refiner, mut fallback) = self.refiners();
        let refine_border = self.refine_border();

        // Seeds: the response of the whole coarse level, its peaks, refined there.
        let mut response = vec![0.0f32; cw * ch];
        for y in RING_RADIUS..ch - RING_RADIUS {
            let row = &mut response[y * cw + RING_RADIUS..y * cw + cw - RING_RADIUS];
            response_row(&cdata, cw, y, RING_RADIUS, row);
        }
        let response = ResponseMap::new(cw, ch, response);
        let peaks = detect_peaks_from_response_with_refine_radius(&response, &self.params, refine_border as i32);
        let Some(view) = ImageView::from_u8_slice(cw, ch, &cdata) else {
            return Vec::new();
        };
        let seeds =
            refine_corners_on_image_with_fallback(peaks, Some(view), Some(&response), &mut refiner, &mut fallback);
        if seeds.is_empty() {
            return Vec::new();
        }

        // Each seed's window in the full image, as chess-corners carves it.
        let coarse_scale = 0.5f32.powi(scale.trailing_zeros() as i32);
        let nms = self.params.nms_radius as usize;
        let border = RING_RADIUS + nms + refine_border;
        let roi_r = ((self.refinement_radius as f32 / coarse_scale).ceil() as i32).max(border as i32 + 2);
        let (wi, hi, b) = (width as i32, height as i32, border as i32);
        let mut refined: Vec<Corner> = Vec::new();
        for s in &seeds {
            let cx = (s.x / coarse_scale).round() as i32;
            let cy = (s.y / coarse_scale).round() as i32;
            if cx < b + 1 || cy < b + 1 || cx >= wi - b - 1 || cy >= hi - b - 1 {
                continue;
            }
            let (x0, y0) = ((cx - roi_r).max(b), (cy - roi_r).max(b));
            let (x1, y1) = ((cx + roi_r + 1).min(wi - b), (cy + roi_r + 1).min(hi - b));
            if x1 - x0 <= 2 * b || y1 - y0 <= 2 * b {
                continue;
            }
            let (x0, y0, pw, ph) = (x0 as usize, y0 as usize, (x1 - x0) as usize, (y1 - y0) as usize);
            // The peak search reads the response `border` px inside the window and `nms` px
            // around each candidate; the centre-of-mass fallback its own radius around a peak.
            let fill = border - nms.max(refine_border);
            let mut patch = vec![0.0f32; pw * ph];
            for py in fill..ph - fill {
                let row = &mut patch[py * pw + fill..py * pw + pw - fill];
                response_row(data, width, y0 + py, x0 + fill, row);
            }
            let patch = ResponseMap::new(pw, ph, patch);
            let peaks = detect_peaks_from_response_with_refine_radius(&patch, &self.params, refine_border as i32);
            if peaks.is_empty() {
                continue;
            }
            let Some(view) = ImageView::with_origin(width, height, data, [x0 as i32, y0 as i32]) else {
                continue;
            };
            let found =
                refine_corners_on_image_with_fallback(peaks, Some(view), Some(&patch), &mut refiner, &mut fallback);
            refined.extend(found.into_iter().map(|mut c| {
                c.x += x0 as f32;
                c.y += y0 as f32;
                c
            }));
        }
        let merged = merge_corners_simple(&mut refined, self.merge_radius);
        describe_corners(
            data,
            width,
            height,
            self.params.ring_radius(),
            merged,
            self.params.orientation_method,
        )
        .iter()
        .map(|d| {
            let axes = d.axes.map_or_else(
                || [AxisEstimate::default(); 2],
                |a| {
                    a.map(|a| AxisEstimate {
                        angle: a.angle,
                        fit_std_error: a.fit_std_error,
                    })
                },
            );
            ChessCorner::new(Point2::new(d.x, d.y), axes, d.response)
        })
        .collect()
    }
}

/// 2 × 2 box downsampling with rounding (`(a + b + c + d + 2) / 4`), odd last rows and columns
/// dropped.
fn downsample(data: &[u8], width: usize, height: usize) -> (Vec<u8>, usize, usize) {
    let (w2, h2) = (width / 2, height / 2);
    let mut out = vec![0u8; w2 * h2];
    for (y, dst) in out.chunks_exact_mut(w2.max(1)).enumerate().take(h2) {
        let r0 = &data[2 * y * width..2 * y * width + 2 * w2];
        let r1 = &data[(2 * y + 1) * width..(2 * y + 1) * width + 2 * w2];
        for (x, d) in dst.iter_mut().enumerate() {
            let s = r0[2 * x] as u16 + r0[2 * x + 1] as u16 + r1[2 * x] as u16 + r1[2 * x + 1] as u16;
            *d = ((s + 2) >> 2) as u8;
        }
    }
    (out, w2, h2)
}

/// The ChESS response of pixels `x0 .. x0 + out.len()` of row `y` into `out`. Every pixel's ring
/// must lie inside the image (`5 ≤ x`, `x + 5 < width`, `5 ≤ y < height − 5`).
fn response_row(data: &[u8], width: usize, y: usize, x0: usize, out: &mut [f32]) {
    let n = out.len();
    if n == 0 {
        return;
    }
    let at = |dx: i32, dy: i32| {
        let start = ((y as i64 + dy as i64) * width as i64 + x0 as i64 + dx as i64) as usize;
        &data[start..start + n]
    };
    let ring: [&[u8]; 16] = RING.map(|(dx, dy)| at(dx, dy));
    let (c, north, south, east, west) = (at(0, 0), at(0, -1), at(0, 1), at(1, 0), at(-1, 0));
    for i in 0..n {
        let s: [i32; 16] = std::array::from_fn(|k| ring[k][i] as i32);
        let mut sr = 0;
        for k in 0..4 {
            sr += ((s[k] + s[k + 8]) - (s[k + 4] + s[k + 12])).abs();
        }
        let mut dr = 0;
        let mut sum = 0;
        for k in 0..8 {
            dr += (s[k] - s[k + 8]).abs();
            sum += s[k] + s[k + 8];
        }
        let cross = c[i] as i32 + north[i] as i32 + south[i] as i32 + east[i] as i32 + west[i] as i32;
        // In f32 as Bennett & Lasenby's means: μₙ = Σ/16, μₗ = cross/5 (both sums exact in f32).
        let mr = (sum as f32 / 16.0 - cross as f32 / 5.0).abs();
        out[i] = sr as f32 - dr as f32 - 16.0 * mr;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use calib_targets::detect::{default_chess_config, gray_view};
    use chess_corners::SaddlePointConfig;

    fn config(levels: u8) -> DetectorConfig {
        default_chess_config()
            .with_refiner(ImageRefiner::SaddlePoint(SaddlePointConfig::default()))
            .with_multiscale(MultiscaleConfig::pyramid(levels, 120, 3))
    }

    /// The same corners, bit for bit, as chess-corners' pyramid pass, at a quarter and at half
    /// resolution, on every real image of ../shared/data that holds a chessboard.
    #[test]
    fn same_corners_as_chess_corners() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data");
        let mut paths = Vec::new();
        for dir in ["opencv-left", "udacity-camera-cal", "visp-franka-eye-in-hand"] {
            let Ok(entries) = std::fs::read_dir(root.join(dir)) else {
                eprintln!("notice: skipping {dir}, absent");
                continue;
            };
            paths.extend(
                entries
                    .filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| p.extension().is_some_and(|e| e == "jpg" || e == "png")),
            );
        }
        paths.sort();
        let mut compared = 0;
        for path in &paths {
            let img = crate::board::image::read_gray(path).unwrap();
            for (levels, scale) in [(3, 4), (2, 2)] {
                let cfg = config(levels);
                let ours = CoarseToFine::new(&cfg).unwrap().corners(
                    img.as_raw(),
                    img.width() as usize,
                    img.height() as usize,
                    scale,
                );
                let theirs = calib_targets::chessboard::detect_corners(&gray_view(&img), &cfg);
                assert_eq!(ours.len(), theirs.len(), "{}: 1/{scale}", path.display());
                for (a, b) in ours.iter().zip(&theirs) {
                    assert_eq!(a.position, b.position, "{}", path.display());
                    assert_eq!(a.strength, b.strength, "{}", path.display());
                    assert_eq!(a.axes, b.axes, "{}", path.display());
                }
                compared += ours.len();
            }
        }
        eprintln!("{} images, {compared} corners identical", paths.len());
    }

    #[test]
    fn other_configs_are_left_to_chess_corners() {
        assert!(CoarseToFine::new(&config(3)).is_some());
        assert!(CoarseToFine::new(&default_chess_config()).is_none());
        assert!(CoarseToFine::new(&config(3).without_refiner()).is_none());
    }
}
