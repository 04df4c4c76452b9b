//! Detection time per image, timed as `tools/bench/opencv_detect.py` and
//! `tools/bench/opencv_charuco.py` time OpenCV: each image detected REPEAT times (default 15) and
//! the median kept; over the images, the median and the mean, and the corners found.
//!
//! `RAYON_NUM_THREADS=1 cargo run --release -p handeye --example detect_timing [REPEAT]` times the
//! 13 opencv-left images (../shared/data/opencv-left, chessboard:9x6:30mm);
//! `… --example detect_timing -- --board SPEC --dir DIR [REPEAT]` the PNG and JPEG images of DIR.

use std::path::{Path, PathBuf};
use std::time::Instant;

use handeye::board::{BoardSpec, CalibTargetsDetector, DetectOptions, detect_board, image::read_gray};
use handeye::stats::median;

/// What to time: the images and their board.
struct Job {
    label: String,
    paths: Vec<PathBuf>,
    board: BoardSpec,
    repeat: usize,
}

fn job() -> Result<Job, Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let mut dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/opencv-left");
    let mut board: BoardSpec = "chessboard:9x6:30mm".parse()?;
    let mut repeat = 15;
    while let Some(a) = args.next() {
        match a.as_str() {
            "--board" => board = args.next().ok_or("--board needs a spec")?.parse()?,
            "--dir" => dir = args.next().ok_or("--dir needs a folder")?.into(),
            n => repeat = n.parse()?,
        }
    }
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "jpg" || e == "png"))
        .collect();
    paths.sort();
    Ok(Job {
        label: dir.display().to_string(),
        paths,
        board,
        repeat,
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let job = job()?;
    let detector = CalibTargetsDetector::default();
    let options = DetectOptions::default();
    let mut per_image = Vec::new();
    let (mut found, mut corners) = (0, 0);
    for path in &job.paths {
        let image = read_gray(path)?;
        let mut times = Vec::new();
        for _ in 0..job.repeat {
            let t = Instant::now();
            let d = detect_board(path, &image, &job.board, &detector, &options);
            times.push(t.elapsed().as_secs_f64() * 1e3);
            if times.len() == 1 && d.found() {
                found += 1;
                corners += d.corners.len();
            }
        }
        per_image.push(median(&times));
    }
    let mean = per_image.iter().sum::<f64>() / per_image.len().max(1) as f64;
    let (min, max) = per_image
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &t| (a.min(t), b.max(t)));
    println!(
        "{} ({}): median {:.2} ms per image, mean {mean:.2} (min {min:.2}, max {max:.2}), found {found}/{}, corners {corners} in all",
        job.label,
        job.board,
        median(&per_image),
        job.paths.len()
    );
    Ok(())
}
