//! ChArUco detection on boards rendered by the simulator's ray caster (`sim::render`, markers
//! drawn from calib-targets' dictionary tables) with exact corner truth: boards 30–100 % in view,
//! tilted up to 60°, rolled, some partly covered, blurred and noisy as the rendered chessboards
//! of `tests/corners.rs` (blur 0.8 px with noise σ 1, blur 1.5 px with σ 8).

#![cfg(feature = "images")]

mod common;

use std::path::Path;

use handeye::board::{BoardSpec, CalibTargetsDetector, DetectOptions, detect_board};
use handeye::camera::CameraModel;
use handeye::geometry::Se3;
use handeye::sim::cell::look_at;
use handeye::sim::render::{Occluder, Pattern, RayMap, render};
use handeye::sim::write::board_pattern;
use handeye::sim::{Gaussian, ImageNoise};
use image::GrayImage;
use nalgebra::{Point2, Point3, Vector3};
use serde_json::Value;

const BOARD: &str = "charuco:7x5:30mm:18mm:DICT_6X6_250";
const WIDTH: u32 = 960;
const HEIGHT: u32 = 720;

/// One rendered view: where the camera looks on the board (mm, board frame), from how far
/// (mm), the tilt (degrees, away from the board's normal, towards azimuth `azimuth` degrees),
/// the roll about the optical axis (degrees), the occluder, blur σ (px) and noise σ (grey
/// levels).
struct ViewSpec {
    aim: (f64, f64),
    distance: f64,
    tilt: f64,
    azimuth: f64,
    roll: f64,
    occluder: Option<[f64; 4]>,
    blur: f64,
    noise: f64,
}

/// The camera of the views at `scale` times their resolution (the same field of view).
fn camera(scale: u32) -> CameraModel {
    let s = scale as f64;
    let mut c = CameraModel::pinhole(
        900.0 * s,
        900.0 * s,
        479.5 * s + 0.5 * (s - 1.0),
        359.5 * s + 0.5 * (s - 1.0),
    );
    c.image_size = Some((WIDTH * scale, HEIGHT * scale));
    c
}

/// camera_from_board of a view.
fn pose(v: &ViewSpec) -> Se3 {
    let (t, a) = (v.tilt.to_radians(), v.azimuth.to_radians());
    let aim = Vector3::new(v.aim.0, v.aim.1, 0.0);
    // The camera sits on the board's front side (board z points away from it).
    let eye = aim - v.distance * Vector3::new(t.sin() * a.cos(), t.sin() * a.sin(), t.cos());
    look_at(&eye, &aim, v.roll.to_radians()).unwrap().inverse()
}

fn pattern(board: &BoardSpec, occluder: Option<[f64; 4]>) -> Pattern {
    Pattern {
        occluder: occluder.map(|rect| Occluder { rect, grey: 110.0 }),
        ..board_pattern(board, [-200.0, 400.0, -200.0, 350.0]).unwrap()
    }
}

fn image_noise(v: &ViewSpec) -> ImageNoise {
    ImageNoise {
        base_blur_px: v.blur,
        focus_distance_mm: v.distance,
        vignetting: 0.0,
        read_noise_dn: v.noise,
        electrons_per_dn: 1e12,
        ..ImageNoise::default()
    }
}

/// The view's image at `scale` times the resolution of [`WIDTH`] × [`HEIGHT`] and the exact
/// image position of every corner id.
fn render_view(board: &BoardSpec, v: &ViewSpec, seed: u64, scale: u32) -> (GrayImage, Vec<Option<Point2<f64>>>) {
    let cam = camera(scale);
    let camera_from_board = pose(v);
    let map = RayMap::new(&cam).unwrap();
    let mut noise = Gaussian::stream(seed, 0);
    let depth = v.distance;
    let pixels = render(
        &map,
        &camera_from_board,
        &pattern(board, v.occluder),
        &image_noise(v),
        depth,
        &mut noise,
    );
    let truth = board
        .object_points()
        .unwrap()
        .iter()
        .map(|p| cam.project(&camera_from_board.transform_point(p)))
        .collect();
    (
        GrayImage::from_raw(WIDTH * scale, HEIGHT * scale, pixels).unwrap(),
        truth,
    )
}

/// Corner `p` of the board (board frame) is clearly in view in an image of `scale` times
/// [`WIDTH`] × [`HEIGHT`]: its image at least `margin` px inside the image and the point at
/// least half a square from the occluder.
fn clearly_visible(
    q: Option<Point2<f64>>,
    p: &Point3<f64>,
    occluder: Option<[f64; 4]>,
    margin: f64,
    scale: u32,
) -> bool {
    let (w, h) = ((WIDTH * scale) as f64, (HEIGHT * scale) as f64);
    let inside = q.is_some_and(|q| q.x > margin && q.y > margin && q.x < w - margin && q.y < h - margin);
    let clear = occluder.is_none_or(|[x0, x1, y0, y1]| {
        let h = 15.0;
        p.x < x0 - h || p.x > x1 + h || p.y < y0 - h || p.y > y1 + h
    });
    inside && clear
}

fn views() -> Vec<ViewSpec> {
    let v = |aim, distance, tilt, azimuth, roll, occluder, blur, noise| ViewSpec {
        aim,
        distance,
        tilt,
        azimuth,
        roll,
        occluder,
        blur,
        noise,
    };
    // The board spans x ∈ [0, 210], y ∈ [0, 150] mm; its centre is (105, 75).
    vec![
        v((105.0, 75.0), 450.0, 0.0, 0.0, 0.0, None, 0.8, 1.0),
        v((105.0, 75.0), 500.0, 30.0, 20.0, 15.0, None, 1.5, 8.0),
        v((105.0, 75.0), 500.0, 60.0, 0.0, -10.0, None, 0.8, 1.0),
        v((105.0, 75.0), 520.0, 60.0, 110.0, 40.0, None, 1.5, 8.0),
        v(
            (105.0, 75.0),
            450.0,
            20.0,
            200.0,
            180.0,
            Some([40.0, 110.0, 20.0, 90.0]),
            0.8,
            1.0,
        ),
        v(
            (105.0, 75.0),
            450.0,
            40.0,
            300.0,
            90.0,
            Some([120.0, 230.0, 60.0, 170.0]),
            1.5,
            8.0,
        ),
        // Partly out of view: the camera looks near the board's edge or corner.
        v((200.0, 75.0), 400.0, 10.0, 0.0, 0.0, None, 0.8, 1.0),
        v((10.0, 140.0), 380.0, 35.0, 45.0, -30.0, None, 1.5, 8.0),
        v((190.0, 10.0), 330.0, 50.0, 250.0, 60.0, None, 0.8, 1.0),
        v(
            (20.0, 60.0),
            350.0,
            25.0,
            160.0,
            120.0,
            Some([0.0, 60.0, 90.0, 160.0]),
            1.5,
            8.0,
        ),
        // About a third of the board in the image.
        v((-50.0, -30.0), 300.0, 15.0, 30.0, 10.0, None, 0.8, 1.0),
        v((260.0, 180.0), 300.0, 20.0, 200.0, -20.0, None, 1.5, 8.0),
    ]
}

/// Corners by ChArUco id, px.
type IdCorners = Vec<(usize, Point2<f64>)>;

/// OpenCV's `CharucoDetector` on the same views (tools/golden/charuco_rendered.py): per view
/// the mean grey level of the image it read and the corners it found.
fn opencv_views() -> Vec<(f64, IdCorners)> {
    let path = common::repo_root().join("crates/handeye/tests/data/charuco_rendered_opencv.json");
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(path).expect("golden file")).expect("golden JSON");
    doc["views"]
        .as_array()
        .expect("views")
        .iter()
        .map(|v| {
            let (ids, corners) = (
                v["ids"].as_array().expect("ids"),
                v["corners"].as_array().expect("corners"),
            );
            let found = ids
                .iter()
                .zip(corners)
                .map(|(i, c)| {
                    let xy = |k: usize| c[k].as_f64().expect("a coordinate");
                    (i.as_u64().expect("an id") as usize, Point2::new(xy(0), xy(1)))
                })
                .collect();
            (v["mean_grey"].as_f64().expect("mean_grey"), found)
        })
        .collect()
}

/// Write the views to `dir` as `view{k}.png`.
fn write_views(board: &BoardSpec, dir: &Path) {
    std::fs::create_dir_all(dir).unwrap();
    for (k, v) in views().iter().enumerate() {
        render_view(board, v, k as u64 + 1, 1)
            .0
            .save(dir.join(format!("view{k}.png")))
            .unwrap();
    }
}

fn mean_grey(image: &GrayImage) -> f64 {
    image.as_raw().iter().map(|&p| p as f64).sum::<f64>() / image.as_raw().len() as f64
}

/// Farthest a found corner may be from its id's exact position, px (a wrong id is a square off).
const MAX_ERROR_PX: f64 = 0.25;

/// Every corner found is within 0.25 px of the exact position of its id (a wrong id is a square
/// off), no id twice, at least 90 % of the corners clearly in view (8 px inside the image, half
/// a square off the occluder) are found, at least as many as OpenCV's `CharucoDetector` finds on the
/// same image within 0.25 px of the truth (OpenCV keeps a corner whose quadrant an occluder covers,
/// 0.36 px off in view 5; we drop it), and the corner RMS is at most 0.03 px over the low-noise
/// views and no more than OpenCV's on its corners over the high-noise views (as the rendered
/// chessboards of `tests/corners.rs`: noise σ 8 puts 0.03 px out of reach of both). With
/// `HANDEYE_WRITE_CHARUCO_IMAGES=DIR` the views are also written there (for the golden script).
#[test]
fn rendered_charuco_corners_are_exact_and_rightly_numbered() {
    let board: BoardSpec = BOARD.parse().unwrap();
    let object = board.object_points().unwrap();
    if let Some(dir) = std::env::var_os("HANDEYE_WRITE_CHARUCO_IMAGES") {
        write_views(&board, Path::new(&dir));
    }
    let opencv = opencv_views();
    // Squared errors and counts, ours and OpenCV's, at low noise [0] and high noise [1].
    let (mut sum2, mut n, mut cv_sum2, mut cv_n) = ([0.0; 2], [0usize; 2], [0.0; 2], [0usize; 2]);
    let (mut ours_total, mut opencv_total) = (0, 0);
    for (k, v) in views().iter().enumerate() {
        let (image, truth) = render_view(&board, v, k as u64 + 1, 1);
        let d = detect_board(
            Path::new("rendered"),
            &image,
            &board,
            &CalibTargetsDetector::default(),
            &DetectOptions::default(),
        );
        let visible = (0..object.len())
            .filter(|&i| clearly_visible(truth[i], &object[i], v.occluder, 8.0, 1))
            .count();
        let in_image = truth
            .iter()
            .filter(|q| q.is_some_and(|q| q.x >= 0.0 && q.y >= 0.0 && q.x < WIDTH as f64 && q.y < HEIGHT as f64))
            .count();
        let class = usize::from(v.noise > 2.0);
        let (mut worst, mut view_sum2): (f64, f64) = (0.0, 0.0);
        let mut ids = Vec::new();
        for c in &d.corners {
            let id = board.corner_id(c.col, c.row);
            let e = (c.position - truth[id].expect("a found corner projects")).norm();
            if e > 0.1 {
                eprintln!("  id {id} at {:?}, truth {:?}: {e:.3} px", c.position, truth[id]);
            }
            worst = worst.max(e);
            view_sum2 += e * e;
            sum2[class] += e * e;
            n[class] += 1;
            ids.push(id);
        }
        let (grey, opencv_found) = &opencv[k];
        let opencv_errors: Vec<f64> = opencv_found
            .iter()
            .map(|(i, p)| {
                truth
                    .get(*i)
                    .copied()
                    .flatten()
                    .map_or(f64::INFINITY, |q| (p - q).norm())
            })
            .collect();
        // OpenCV's corners held to our bound: one farther from its id's position is not counted.
        let opencv_good = opencv_errors.iter().filter(|e| **e <= MAX_ERROR_PX).count();
        for e in opencv_errors.iter().filter(|e| **e <= MAX_ERROR_PX) {
            cv_sum2[class] += e * e;
            cv_n[class] += 1;
        }
        eprintln!(
            "view {k}: {:.0} % of the board in the image, {visible} clearly visible, found {} (RMS {:.3}, worst {worst:.3} px); \
             OpenCV {} (worst {:.3} px), {opencv_good} within {MAX_ERROR_PX} px",
            100.0 * in_image as f64 / object.len() as f64,
            d.corners.len(),
            (view_sum2 / d.corners.len().max(1) as f64).sqrt(),
            opencv_found.len(),
            opencv_errors.iter().copied().fold(0.0_f64, f64::max),
        );
        assert!(
            (mean_grey(&image) - grey).abs() < 1e-3,
            "view {k}: not the image the golden file was made from (regenerate it: tools/golden/charuco_rendered.py)"
        );
        assert!(
            d.corners.len() >= opencv_good,
            "view {k}: found {}, OpenCV {opencv_good} within {MAX_ERROR_PX} px",
            d.corners.len(),
        );
        ours_total += d.corners.len();
        opencv_total += opencv_good;
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), d.corners.len(), "view {k}: an id found twice");
        assert!(
            worst <= MAX_ERROR_PX,
            "view {k}: a corner is {worst:.3} px from its id's exact position"
        );
        assert!(
            d.corners.len() * 10 >= visible * 9,
            "view {k}: found {} of {visible} clearly visible corners",
            d.corners.len()
        );
    }
    let rms = |s: f64, n: usize| (s / n as f64).sqrt();
    let (low, high) = (rms(sum2[0], n[0]), rms(sum2[1], n[1]));
    let (cv_low, cv_high) = (rms(cv_sum2[0], cv_n[0]), rms(cv_sum2[1], cv_n[1]));
    eprintln!(
        "corner RMS at low noise {low:.4} px over {} corners (OpenCV {cv_low:.4} over {}), at high noise {high:.4} px over {} (OpenCV {cv_high:.4} over {})",
        n[0], cv_n[0], n[1], cv_n[1]
    );
    eprintln!("OpenCV found {opencv_total} corners within {MAX_ERROR_PX} px of the truth, we {ours_total}");
    assert!(low <= 0.03, "corner RMS {low:.4} px at low noise");
    // At high noise, as the rendered chessboards of tests/corners.rs: no worse than OpenCV.
    assert!(
        high <= cv_high,
        "corner RMS {high:.4} px at high noise, OpenCV {cv_high:.4}"
    );
}

/// The views at twice the resolution (1920 × 1440, searched for markers at half resolution
/// first: `board::charuco::HALVE_FROM_PX`; where an occluder or the image's edge leaves corners
/// unfound, calib-targets' detector and the markers at full resolution follow), and a far board
/// that 960 × 720 misses: every corner found is its id's (within 0.25 px), no id twice, at
/// least as many found as at 960 × 720 and 90 % of those clearly in view, and the corner RMS at
/// low noise at most 0.03 px, as at 960 × 720.
#[test]
fn large_images_lose_nothing_to_the_half_resolution_search() {
    let board: BoardSpec = BOARD.parse().unwrap();
    let object = board.object_points().unwrap();
    const {
        assert!(HEIGHT * 2 >= handeye::board::charuco::HALVE_FROM_PX && HEIGHT < handeye::board::charuco::HALVE_FROM_PX)
    };
    let detect = |image: &GrayImage| {
        detect_board(
            Path::new("rendered"),
            image,
            &board,
            &CalibTargetsDetector::default(),
            &DetectOptions::default(),
        )
    };
    let mut views = views();
    // Markers 20 px wide at 1920 × 1440: 2.5 px a bit, 1.25 at half resolution.
    let far = ViewSpec {
        distance: 1620.0,
        ..views.remove(0)
    };
    let (mut sum2, mut n) = (0.0, 0);
    for (k, v) in views.iter().chain([&far]).enumerate() {
        let small = detect(&render_view(&board, v, k as u64 + 1, 1).0).corners.len();
        let (image, truth) = render_view(&board, v, k as u64 + 1, 2);
        let d = detect(&image);
        let visible = (0..object.len())
            .filter(|&i| clearly_visible(truth[i], &object[i], v.occluder, 16.0, 2))
            .count();
        let mut ids: Vec<usize> = d.corners.iter().map(|c| board.corner_id(c.col, c.row)).collect();
        let errors: Vec<f64> = d
            .corners
            .iter()
            .zip(&ids)
            .map(|(c, &id)| (c.position - truth[id].expect("a found corner projects")).norm())
            .collect();
        let worst = errors.iter().copied().fold(0.0_f64, f64::max);
        eprintln!(
            "view {k} at 1920 × 1440: {visible} clearly visible, found {} (worst {worst:.3} px); at 960 × 720 {small}",
            d.corners.len()
        );
        if v.noise < 2.0 {
            sum2 += errors.iter().map(|e| e * e).sum::<f64>();
            n += errors.len();
        }
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), d.corners.len(), "view {k}: an id found twice");
        assert!(
            worst <= MAX_ERROR_PX,
            "view {k}: a corner {worst:.3} px from its id's exact position"
        );
        assert!(
            d.corners.len() >= small,
            "view {k}: found {} at 1920 × 1440, {small} at 960 × 720",
            d.corners.len()
        );
        assert!(
            d.corners.len() * 10 >= visible * 9,
            "view {k}: found {} of {visible} clearly visible corners",
            d.corners.len()
        );
    }
    let rms = (sum2 / n as f64).sqrt();
    eprintln!("corner RMS at low noise {rms:.4} px over {n} corners");
    assert!(rms <= 0.03, "corner RMS {rms:.4} px at low noise");
}
