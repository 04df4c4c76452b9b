//! Shared helpers for integration tests. Include with `mod common;`.
#![allow(dead_code)]

use std::path::PathBuf;

use nalgebra::Vector3;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// The repository root.
pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `../shared/data/<name>` next to the repository (real third-party data, never copied into the
/// repository). Returns `None` with a printed notice where it is absent, so a user's fresh clone
/// still passes; **panics** where it is absent and `CI=true`, so CI cannot skip it silently.
/// `HANDEYE_SHARED_DATA` names another data folder (a worktree one level deeper than the clone).
pub fn shared_data(name: &str) -> Option<PathBuf> {
    let root =
        std::env::var_os("HANDEYE_SHARED_DATA").map_or_else(|| repo_root().join("../shared/data"), PathBuf::from);
    let dir = root.join(name);
    if dir.is_dir() {
        return Some(dir);
    }
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("test data {} is missing, and CI=true requires it", dir.display());
    }
    eprintln!("notice: skipping, test data {} is absent", dir.display());
    None
}

/// A standard normal draw (Box–Muller).
pub fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.random::<f64>().max(1e-300);
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Three independent normal draws with standard deviation `sigma`.
pub fn gauss3(rng: &mut ChaCha8Rng, sigma: f64) -> Vector3<f64> {
    Vector3::new(gauss(rng), gauss(rng), gauss(rng)) * sigma
}

/// ViSP's Franka data: robot poses from ViSP's pose vectors, board poses from OpenCV 5.1 (our own
/// detection comes with the camera issue).
pub fn visp_set(dir: &std::path::Path) -> handeye::motion::PoseSet {
    let text = std::fs::read_to_string(dir.join("opencv-5.1-board-poses.json")).expect("board poses");
    let board: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    let pairs = (1..=8)
        .map(|n| {
            let b = &board[format!("franka_pose_cPo_{n}")];
            let v = |k: &str| Vector3::from_iterator((0..3).map(|i| b[k][i].as_f64().expect("number")));
            handeye::motion::PosePair {
                id: n.to_string(),
                base_from_flange: handeye::motion::pairs_file::read_visp_pose_vector(
                    &dir.join(format!("franka_pose_rPe_{n}.yaml")),
                )
                .expect("pose vector"),
                camera_from_target: handeye::geometry::Se3::from_rotvec_translation(&v("thetau"), &(v("t") * 1000.0)),
                camera_covariance: None,
            }
        })
        .collect();
    handeye::motion::PoseSet::new(handeye::motion::Setup::EyeInHand, handeye::io::LengthUnit::Metre, pairs)
        .expect("valid")
}

/// camodocal's 42 eye-to-hand pairs (`TransformPairsInput.yml` of `camodocal-example`).
pub fn camodocal(dir: &std::path::Path) -> handeye::motion::PoseSetFile {
    handeye::motion::pairs_file::import_camodocal(
        &dir.join("TransformPairsInput.yml"),
        handeye::motion::Setup::EyeToHand,
        &handeye::io::ReadOptions::default(),
    )
    .expect("import")
}

/// The `.jpg` files of `dir`, sorted by name.
pub fn jpg_images(dir: &std::path::Path) -> Vec<PathBuf> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("data folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().and_then(|e| e.to_str()) == Some("jpg"))
        .collect();
    paths.sort();
    paths
}

/// Our detection of `board` in the `.jpg` images of `dir` of size `size`, calibrated with
/// `options`.
pub fn detected_calibration(
    dir: &std::path::Path,
    board: &str,
    size: (u32, u32),
    options: &handeye::camera::CalibrationOptions,
) -> handeye::camera::ImageCalibration {
    use handeye::board::{BoardSpec, CalibTargetsDetector, DetectOptions, detect_files};
    let board: BoardSpec = board.parse().unwrap();
    let detections: Vec<_> = detect_files(
        &jpg_images(dir),
        &board,
        &CalibTargetsDetector::default(),
        &DetectOptions::default(),
        &|_| {},
    )
    .into_iter()
    .filter(|d| (d.width, d.height) == size)
    .collect();
    handeye::camera::calibrate_detections(&detections, &board, options).unwrap()
}

/// The 16 intrinsics views of the paper's simulated cell `seed` (a flat board), exact corners
/// plus Gaussian noise of `sigma_px`, and their names.
pub fn simulated_intrinsics_views(seed: u64, sigma_px: f64) -> (Vec<handeye::camera::PlanarView>, Vec<String>) {
    use handeye::sim::cell::{CellSpec, Preset, build};
    let cell = build(&CellSpec::preset(Preset::Paper).unwrap(), seed).unwrap();
    let object = cell.spec.board.object_points().unwrap();
    let mut g = handeye::sim::noise::Gaussian::stream(seed, 99);
    let views = cell
        .intrinsics
        .iter()
        .map(|v| handeye::camera::PlanarView {
            object: object.clone(),
            image: v
                .corners
                .iter()
                .map(|p| nalgebra::Point2::new(p.x + sigma_px * g.normal(), p.y + sigma_px * g.normal()))
                .collect(),
        })
        .collect();
    (views, cell.intrinsics.iter().map(|v| v.name.clone()).collect())
}
