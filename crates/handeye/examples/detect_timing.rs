//! Detection time per image, timed as `tools/bench/opencv_detect.py` times OpenCV: each image
//! detected REPEAT times (default 15) and the median kept; over the images, the median and the
//! mean. Needs ../shared/data/opencv-left.
//!
//! `RAYON_NUM_THREADS=1 cargo run --release -p handeye --example detect_timing [REPEAT]`

use std::path::{Path, PathBuf};
use std::time::Instant;

use handeye::board::{BoardSpec, CalibTargetsDetector, DetectOptions, detect_board, image::read_gray};
use handeye::stats::median;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let repeat: usize = std::env::args().nth(1).map(|s| s.parse()).transpose()?.unwrap_or(15);
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/opencv-left");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "jpg"))
        .collect();
    paths.sort();
    let board: BoardSpec = "chessboard:9x6:30mm".parse()?;
    let detector = CalibTargetsDetector::default();
    let options = DetectOptions::default();
    let mut per_image = Vec::new();
    let mut found = 0;
    for path in &paths {
        let image = read_gray(path)?;
        let mut times = Vec::new();
        for _ in 0..repeat {
            let t = Instant::now();
            let d = detect_board(path, &image, &board, &detector, &options);
            times.push(t.elapsed().as_secs_f64() * 1e3);
            if times.len() == 1 && d.found() {
                found += 1;
            }
        }
        per_image.push(median(&times));
    }
    let mean = per_image.iter().sum::<f64>() / per_image.len().max(1) as f64;
    let (min, max) = per_image
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &t| (a.min(t), b.max(t)));
    println!(
        "opencv-left: median {:.2} ms per image, mean {mean:.2} (min {min:.2}, max {max:.2}), found {found}/{}",
        median(&per_image),
        paths.len()
    );
    Ok(())
}
