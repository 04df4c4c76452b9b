//! `handeye intrinsics`: calibrate a camera from images of a board, or from a corner file.

use std::path::{Path, PathBuf};

use handeye::Error;
use handeye::InputError;
use handeye::board::BoardSpec;
use handeye::camera::crossval::{CrossValidationOptions, CrossValidationOut};
use handeye::camera::output::IntrinsicsOut;
use handeye::camera::select::ModelSelectionOut;
use handeye::camera::{
    Calibration, CalibrationOptions, CovarianceModel, DistortionModel, ImageCalibration, calibrate_corner_file,
    calibrate_detections,
};
use handeye::camera::{CameraFormat, camera_json, opencv_yaml_text, parse_fixed, ros_yaml_text};
use handeye::io::{checked_value, write_output};
use handeye::solve::Loss;

use crate::cmd::images::{self, DetectArgs};
use crate::cmd::pairs::cross_validate_flag;
use crate::output;

#[derive(clap::Args)]
pub struct Args {
    /// The board: chessboard:COLSxROWS:SQUARE (inner corners, square side in mm or with a unit) or
    /// charuco:COLSxROWS:SQUARE:MARKER:DICT (squares, as OpenCV's CharucoBoard).
    #[arg(long, value_name = "SPEC")]
    board: BoardSpec,
    /// Image files, all of one camera at one resolution.
    #[arg(
        required_unless_present = "corners",
        conflicts_with = "corners",
        value_name = "IMAGES"
    )]
    images: Vec<PathBuf>,
    /// Calibrate from this corner file (the `detect --json` format) instead of images.
    #[arg(long, value_name = "FILE")]
    corners: Option<PathBuf>,
    /// Hold parameters fixed (comma-separated): fx, fy, cx, cy, k1…k6, p1, p2, s1…s4, tau_x,
    /// tau_y, principal_point, focal, tangential, prism, tilt, distortion. Fixed coefficients
    /// stay 0.
    #[arg(long, value_name = "LIST")]
    fix: Option<String>,
    /// The camera model: pinhole (k1 k2 p1 p2 k3), rational (k1…k6, p1, p2; OpenCV
    /// CALIB_RATIONAL_MODEL), thin_prism (rational + s1…s4; CALIB_RATIONAL_MODEL |
    /// CALIB_THIN_PRISM_MODEL), tilted (thin_prism + tau_x, tau_y; | CALIB_TILTED_MODEL) or
    /// fisheye (k1…k4; OpenCV cv::fisheye, ROS equidistant), or auto: the simplest of pinhole,
    /// rational, thin_prism and tilted (and fisheye for a wide-angle camera) whose held-out
    /// reprojection error over the --cross-validate halvings (default 10) is not significantly
    /// worse than the best's; the table of candidates is reported.
    #[arg(long, value_name = "MODEL", default_value = "pinhole", value_parser = ["pinhole", "rational", "thin_prism", "tilted", "fisheye", "auto"])]
    model: String,
    /// The rational model: the same as --model rational.
    #[arg(long, conflicts_with = "model")]
    rational: bool,
    /// Down-weight corners whose reprojection error exceeds this (px) with a Huber loss.
    #[arg(long, value_name = "PX")]
    huber: Option<f64>,
    /// The σ stated: view-clustered (default: noise and the error that differs between views,
    /// see docs/uncertainty.md) or gaussian (noise only, as OpenCV's calibrateCameraExtended).
    #[arg(long, value_name = "MODEL", default_value = "view-clustered", value_parser = ["view-clustered", "gaussian"])]
    covariance: String,
    /// Estimate a deflection of the board with the intrinsics (mrcal's calobject_warp: a
    /// parabola along each of the board's axes, zero on its edges; docs/uncertainty.md). The
    /// views' poses are those of the deflected board; the camera file holds the camera only.
    #[arg(long)]
    board_warp: bool,
    /// Check the σ by split-half cross-validation: K random halvings of the views
    /// (`--cross-validate` alone: 10), each half calibrated; the z of each parameter, the
    /// projection difference of the halves and a verdict are reported.
    #[arg(long, value_name = "K", num_args = 0..=1, require_equals = true, default_missing_value = "10")]
    cross_validate: Option<usize>,
    /// Fail (exit code 1, nothing written) if the RMS reprojection error exceeds this (px).
    #[arg(long, value_name = "PX")]
    max_rms: Option<f64>,
    /// Write the camera to this file: OpenCV FileStorage YAML (.yaml/.yml), or JSON (.json).
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Format of --out: opencv, ros (camera_info YAML) or json (default: by extension).
    #[arg(long, value_name = "FORMAT")]
    format: Option<CameraFormat>,
    /// Print one JSON document on stdout instead of text.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    detect: DetectArgs,
}

pub fn run(args: &Args) -> Result<(), Error> {
    let (options, format) = options(args)?;
    let (cal, images_seen) = match &args.corners {
        Some(path) => {
            let cal = calibrate_corner_file(path, &args.board, &options)?;
            let n = cal.paths.len() + cal.skipped.len();
            (cal, n)
        }
        None => {
            let results = images::detect_all(&args.images, &args.board, &args.detect)?;
            if let Some(e) = images::unreadable(&results) {
                return Err(e);
            }
            images::warn_ambiguous(&results, &args.board);
            for d in results.iter().filter(|d| !d.found()) {
                eprintln!("warning: {}: {} (not used)", d.path.display(), images::status_text(d));
            }
            (calibrate_detections(&results, &args.board, &options)?, results.len())
        }
    };
    let (cal, doc) = document(cal, &options, args)?;
    for w in &doc.warnings {
        eprintln!("warning: {w}");
    }
    let c = &cal.calibration;
    if let Some(max) = args.max_rms
        && c.rms_px > max
    {
        return Err(Error::degenerate(
            "an acceptable calibration",
            format!(
                "the RMS reprojection error is {:.4} px, above --max-rms {max}; nothing is written",
                c.rms_px
            ),
        ));
    }
    // Checked finite before anything is written.
    let json = checked_value(&doc)?;
    if let (Some(path), Some(format)) = (&args.out, format) {
        write_camera(path, format, c, &args.images)?;
    }
    if args.json {
        print!("{}", output::json_text(&json));
    } else {
        print_text(&cal, images_seen);
        if let Some(selection) = &doc.model_selection {
            print_model_selection(selection);
        }
        if let Some(cv) = &doc.cross_validation {
            print_cross_validation(cv);
        }
    }
    Ok(())
}

/// The document of the calibration, with the cross-validation if asked for; with `--model
/// auto` the model chosen, its calibration and the table of candidates.
fn document(
    cal: ImageCalibration,
    options: &CalibrationOptions,
    args: &Args,
) -> Result<(ImageCalibration, IntrinsicsOut), Error> {
    let cv = args.cross_validate.map(|halvings| CrossValidationOptions {
        halvings,
        ..CrossValidationOptions::default()
    });
    let result = if args.model == "auto" {
        let cv = cv.unwrap_or_default();
        IntrinsicsOut::with_model_selection(&cal, options, &cv, args.cross_validate.is_some())
    } else {
        IntrinsicsOut::with_cross_validation(&cal, options, cv.as_ref()).map(|doc| (cal, doc))
    };
    result.map_err(cross_validate_flag)
}

/// The calibration's options and the format of `--out`, checked.
fn options(args: &Args) -> Result<(CalibrationOptions, Option<CameraFormat>), Error> {
    args.board.square()?;
    let fixed = match &args.fix {
        // The library names its option field `fix` as the item.
        Some(list) => parse_fixed(list).map_err(|mut e| {
            e.item = Some("--fix".into());
            e
        })?,
        None => Vec::new(),
    };
    let loss = match args.huber {
        Some(c) if c.is_finite() && c > 0.0 => Loss::Huber(c),
        Some(c) => return Err(InputError::new(format!("--huber must be a positive number of pixels, got {c}")).into()),
        None => Loss::Squared,
    };
    if let Some(max) = args.max_rms
        && !(max.is_finite() && max > 0.0)
    {
        return Err(
            InputError::new(format!("--max-rms must be a positive number of pixels, got {max}"))
                .item("--max-rms")
                .into(),
        );
    }
    if let Some(w) = handeye::camera::square_size_warning(&args.board) {
        eprintln!("warning: {w}");
    }
    let format = match (args.format, &args.out) {
        (Some(f), _) => Some(f),
        (None, Some(p)) => Some(match p.extension().and_then(|e| e.to_str()) {
            Some("json") => CameraFormat::Json,
            _ => CameraFormat::OpenCv,
        }),
        (None, None) => None,
    };
    if format == Some(CameraFormat::Visp) {
        return Err(InputError::new("ViSP camera files are read, not written")
            .item("--format")
            .help("write opencv, ros or json")
            .into());
    }
    // `auto` starts from the pinhole model; the candidates are calibrated later.
    let model = if args.rational {
        DistortionModel::Rational
    } else {
        DistortionModel::from_name(&args.model).unwrap_or_default()
    };
    if format == Some(CameraFormat::Ros) {
        // Refused before anything is calibrated; `auto` is checked when its model is written.
        handeye::camera::file::ros_name(model).map_err(|e| {
            e.item("--format").help(
                "write --format opencv or json (OpenCV reads all the coefficients), or calibrate --model rational",
            )
        })?;
    }
    let options = CalibrationOptions {
        model,
        fixed,
        loss,
        covariance: CovarianceModel::from_name(&args.covariance).unwrap_or_default(),
        board_warp: args.board_warp,
        ..CalibrationOptions::default()
    };
    Ok((options, format))
}

/// Write the camera file of `--out` in `format`, never over one of the `images`.
fn write_camera(path: &Path, format: CameraFormat, c: &Calibration, images: &[PathBuf]) -> Result<(), Error> {
    let text = match format {
        CameraFormat::OpenCv => opencv_yaml_text(&c.camera, Some(c.rms_px))?,
        CameraFormat::Ros => ros_yaml_text(&c.camera, "camera")?,
        _ => output::json_text(&camera_json(&c.camera, Some(c.rms_px))?),
    };
    let read: Vec<&Path> = images.iter().map(PathBuf::as_path).collect();
    write_output(path, text.as_bytes(), &read)?;
    eprintln!("wrote the camera to {} ({})", path.display(), format.name());
    Ok(())
}

/// The text output: the camera with its standard deviations, then each view's RMS.
fn print_text(cal: &ImageCalibration, images: usize) {
    let c = &cal.calibration;
    let cam = c.camera;
    let sd = |name: &str| {
        c.std_dev
            .as_ref()
            .and_then(|s| s.iter().find(|(n, _)| n == name).map(|(_, v)| format!(" ± {v:.4}")))
            .unwrap_or_default()
    };
    println!(
        "camera from {} of {images} images, RMS reprojection error {:.4} px",
        cal.paths.len(),
        c.rms_px
    );
    let (w, h) = cam.image_size.unwrap_or((0, 0));
    println!("  image size  {w} × {h}");
    println!("  fx {:.4}{}   fy {:.4}{}", cam.fx, sd("fx"), cam.fy, sd("fy"));
    println!("  cx {:.4}{}   cy {:.4}{}", cam.cx, sd("cx"), cam.cy, sd("cy"));
    for (n, v) in cam.model.coefficient_names().iter().zip(cam.coefficients()) {
        println!("  {n} {v:>12.8}{}", sd(n));
    }
    if let Some(w) = &c.board_warp {
        let sd = |i: usize| {
            c.board_warp_std_dev
                .map(|s| format!(" ± {:.4}", s[i]))
                .unwrap_or_default()
        };
        println!(
            "  board deflection  w_x {:.4}{} mm   w_y {:.4}{} mm (middle relative to the edges, along the board's +z)",
            w.deflection_mm[0],
            sd(0),
            w.deflection_mm[1],
            sd(1)
        );
    }
    println!(
        "  (± one standard deviation, {})",
        match c.covariance_model {
            CovarianceModel::Gaussian => "noise only, as OpenCV's calibrateCameraExtended",
            CovarianceModel::ViewClustered(_) => "view-clustered: noise and the error that differs between views",
        }
    );
    print_views(cal);
}

fn print_views(cal: &ImageCalibration) {
    let width = cal
        .paths
        .iter()
        .map(|p| p.display().to_string().chars().count())
        .max()
        .unwrap_or(0);
    println!("\n  {:<width$}  RMS (px)", "view");
    for (p, v) in cal.paths.iter().zip(&cal.calibration.views) {
        println!(
            "  {:<width$}  {:>8.4}{}",
            p.display(),
            v.rms_px,
            if v.outlier { "  outlier" } else { "" }
        );
    }
    for (p, why) in &cal.skipped {
        println!("  {:<width$}  not used: {why}", p.display());
    }
}

/// The table of `--model auto`: each candidate's parameters, RMS, held-out error and verdict.
fn print_model_selection(s: &ModelSelectionOut) {
    println!(
        "\n  model selection over {} halvings (seed {}): {} (best held-out error: {})",
        s.halvings, s.seed, s.chosen, s.best
    );
    let width = s
        .candidates
        .iter()
        .map(|c| c.model.chars().count())
        .max()
        .unwrap_or(0)
        .max(5);
    println!(
        "  {:<width$} {:>6} {:>9} {:>13} {:>11} {:>6}  verdict",
        "model", "params", "RMS (px)", "held-out (px)", "excess (px)", "t"
    );
    let num = |v: Option<f64>, d: usize| v.map_or_else(|| "–".to_string(), |x| format!("{x:.d$}"));
    for c in &s.candidates {
        println!(
            "  {:<width$} {:>6} {:>9} {:>13} {:>11} {:>6}  {}",
            c.model,
            c.parameters,
            num(c.rms_px, 4),
            num(c.cv_rms_px, 4),
            num(c.cv_excess_px, 4),
            num(c.t, 2),
            c.verdict
        );
    }
    println!("  rule: {}", s.rule);
}

/// The cross-validation's summary: each parameter's RMS z, the projection difference, the verdict.
fn print_cross_validation(cv: &CrossValidationOut) {
    println!(
        "\n  split-half cross-validation, {} halvings (seed {}), σ {}",
        cv.halvings, cv.seed, cv.covariance
    );
    print!("{}", output::z_table(&cv.parameters));
    let d = &cv.projection_difference;
    println!(
        "  projection difference of the halves over a {}×{} grid: median {:.3} px, max {:.3} px",
        d.columns, d.rows, d.median_px, d.max_px
    );
    println!("  {}", cv.verdict.text);
}
