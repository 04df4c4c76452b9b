//! Camera benchmarks: chessboard detection per image (opencv-left, and a 5 MP rendered image),
//! the full calibration of the 13 opencv-left views from their detected corners, and its
//! split-half cross-validation (10 halvings).
//! `cargo bench -p handeye --bench camera` (needs ../shared/data for the opencv-left parts).
//! calib-targets runs parts of its corner detection on rayon's pool: `RAYON_NUM_THREADS=1` gives
//! the one-core figures that compare with OpenCV on one thread (`tools/bench/opencv_detect.py`).

use std::path::{Path, PathBuf};

use criterion::{Criterion, criterion_group, criterion_main};
use handeye::board::{BoardSpec, CalibTargetsDetector, DetectOptions, detect_board, image::read_gray};
use handeye::camera::crossval::{CrossValidationOptions, cross_validate_calibration};
use handeye::camera::{CalibrationOptions, calibrate_detections};

#[path = "../tests/common/render.rs"]
mod render;

fn opencv_left() -> Option<Vec<PathBuf>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/opencv-left");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "jpg"))
        .collect();
    paths.sort();
    (!paths.is_empty()).then_some(paths)
}

fn detection(c: &mut Criterion) {
    let detector = CalibTargetsDetector::default();
    let options = DetectOptions::default();
    let upstream = DetectOptions {
        refine_window: None,
        ..Default::default()
    };
    if let Some(paths) = opencv_left() {
        let board: BoardSpec = "chessboard:9x6:30mm".parse().unwrap();
        let images: Vec<_> = paths.iter().map(|p| read_gray(p).unwrap()).collect();
        c.bench_function("decode left01.jpg (640×480 JPEG)", |b| {
            b.iter(|| read_gray(&paths[0]).unwrap())
        });
        c.bench_function("detect opencv-left, all 13 images (640×480)", |b| {
            b.iter(|| {
                for (p, img) in paths.iter().zip(&images) {
                    std::hint::black_box(detect_board(p, img, &board, &detector, &options));
                }
            })
        });
        c.bench_function("detect opencv-left, 13 images, without f64 refinement", |b| {
            b.iter(|| {
                for (p, img) in paths.iter().zip(&images) {
                    std::hint::black_box(detect_board(p, img, &board, &detector, &upstream));
                }
            })
        });
        let half = CalibTargetsDetector::default().with_seed_scales(&[2, 1]);
        c.bench_function("detect opencv-left, 13 images, seeds at 1/2 resolution", |b| {
            b.iter(|| {
                for (p, img) in paths.iter().zip(&images) {
                    std::hint::black_box(detect_board(p, img, &board, &half, &options));
                }
            })
        });
        let detections: Vec<_> = paths
            .iter()
            .zip(&images)
            .map(|(p, img)| detect_board(p, img, &board, &detector, &options))
            .collect();
        c.bench_function("calibrate 13 opencv-left views from corners", |b| {
            b.iter(|| calibrate_detections(&detections, &board, &CalibrationOptions::default()).unwrap())
        });
        let cal = calibrate_detections(&detections, &board, &CalibrationOptions::default()).unwrap();
        let mut group = c.benchmark_group("cross-validation");
        group.sample_size(10);
        group.bench_function("cross-validate 13 opencv-left views, 10 halvings", |b| {
            b.iter(|| {
                cross_validate_calibration(&cal, &CalibrationOptions::default(), &CrossValidationOptions::default())
                    .unwrap()
            })
        });
        group.finish();
    } else {
        eprintln!("notice: ../shared/data/opencv-left is absent; only the rendered image is benchmarked");
    }
    let golden = render::golden();
    let scene = golden["scenes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == "5mp")
        .unwrap();
    let scene = render::Scene::from_json(scene);
    let img = scene.render(0);
    let board = BoardSpec::chessboard(scene.cols, scene.rows, None).unwrap();
    let mut group = c.benchmark_group("5 MP");
    group.sample_size(20);
    group.bench_function("detect 2592×1944 rendered, 13×9 board", |b| {
        b.iter(|| detect_board(Path::new("5mp"), &img, &board, &detector, &options))
    });
    group.finish();
}

criterion_group!(benches, detection);
criterion_main!(benches);
