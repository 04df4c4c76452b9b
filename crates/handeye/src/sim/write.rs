//! Writing a simulated cell as a project folder: only the files a user of the static method
//! would have, plus `ground_truth.json`.
//!
//! ```text
//! project.toml                      the calibration project (see crate::project)
//! intrinsics/view01.png … view16.png   images for the camera's intrinsics
//! images/c1.png …                   one image per configuration
//! probe/block.csv                   probe points on three block faces (label column)
//! probe/flange.csv                  probe points on the flange: face, cylinder, pin hole
//! probe/board_points.csv            probed board corners (ids i_j): the alternative to world_from_board
//! tracker/flange_reference.csv      the flange markers measured while the flange was probed
//! tracker/c1.csv …                  the flange markers measured in each configuration
//! world_from_board.json             the board's given (nominal) pose on the block
//! robot/joints.csv                  the controller's joint angles per configuration (degrees)
//! ground_truth.json                 every true transform, the true camera, exact corners
//! ```
//!
//! With [`Views::Corners`] no image is rendered: `corners.json` holds every view's corners (the
//! exact projections plus Gaussian noise), as `handeye detect --json` would have written them, and
//! the project names it under `[detections]` (the images it lists are then not read). This is the
//! fast mode of the Monte Carlo study.

use std::path::{Path, PathBuf};

use nalgebra::{Point2, Point3};
use rayon::prelude::*;
use serde_json::{Map, Value, json};

use crate::board::charuco::marker_codes;
use crate::board::{BoardCorner, BoardDetection, BoardSpec, DetectStatus, corner_file_json};
use crate::camera::camera_json;
use crate::error::{Error, InputError, Result};
use crate::geometry::Se3;
use crate::io::{LengthUnit, OutputSet, transform_to_json};
use crate::sim::cell::{Cell, View};
use crate::sim::noise::Gaussian;
use crate::sim::render::{Pattern, PatternMarkers, RayMap, render};

/// The project file's name inside a simulated folder.
pub const PROJECT_FILE: &str = "project.toml";
/// The ground truth's name inside a simulated folder.
pub const GROUND_TRUTH_FILE: &str = "ground_truth.json";

/// The corner file's name inside a simulated folder written with [`Views::Corners`].
pub const CORNER_FILE: &str = "corners.json";

/// How the camera's views are written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Views {
    /// Rendered PNG images (the default): the run detects the corners in them.
    Rendered,
    /// A corner file instead of images: the exact corner projections plus independent Gaussian
    /// noise of `sigma_px` per coordinate (px).
    Corners {
        /// σ per coordinate, px.
        sigma_px: f64,
    },
}

/// What [`write_project`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Written {
    /// The project file.
    pub project: PathBuf,
    /// The ground truth.
    pub ground_truth: PathBuf,
    /// Every file written, relative to the folder.
    pub files: Vec<String>,
    /// Seconds spent rendering and encoding the images.
    pub render_seconds: f64,
}

fn io_error(path: &Path, what: &str, e: std::io::Error) -> Error {
    InputError::new(format!("cannot {what}: {e}"))
        .file(path)
        .help("check that the folder can be written")
        .into()
}

/// The printed pattern and the block's face in the true board frame.
pub fn pattern(cell: &Cell) -> Result<Pattern> {
    let [lx, ly, _] = cell.spec.block_mm;
    let board_from_world = cell.world_from_board.inverse();
    let corners: Vec<Point3<f64>> = [(-lx, 0.0), (0.0, ly), (-lx, ly), (0.0, 0.0)]
        .iter()
        .map(|(x, y)| board_from_world.transform_point(&Point3::new(*x, *y, 0.0)))
        .collect();
    let min = |f: fn(&Point3<f64>) -> f64| corners.iter().map(f).fold(f64::INFINITY, f64::min);
    let max = |f: fn(&Point3<f64>) -> f64| corners.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
    board_pattern(
        &cell.spec.board,
        [min(|p| p.x), max(|p| p.x), min(|p| p.y), max(|p| p.y)],
    )
}

/// The printed pattern of `board` (its markers too, for a ChArUco board) with a 15 mm white
/// border, on a marble face `[x_min, x_max, y_min, y_max]` (board frame, mm); no occluder.
pub fn board_pattern(board: &BoardSpec, face: [f64; 4]) -> Result<Pattern> {
    Ok(Pattern {
        cols: board.cols,
        rows: board.rows,
        square_mm: board.square()?,
        border_mm: 15.0,
        face,
        dark: 25.0,
        light: 200.0,
        marble: 150.0,
        background: 45.0,
        markers: pattern_markers(board)?,
        occluder: None,
    })
}

/// The markers a ChArUco board draws; `None` for a chessboard.
fn pattern_markers(board: &BoardSpec) -> Result<Option<PatternMarkers>> {
    let Some(markers) = board.charuco_markers() else {
        return Ok(None);
    };
    let (bits, codes) = marker_codes(markers).ok_or_else(|| {
        InputError::new(format!("no marker codes for the dictionary {}", markers.dictionary))
            .item("board")
            .help("use one of the dictionaries docs/formats.md lists")
    })?;
    Ok(Some(PatternMarkers {
        marker_mm: markers.marker_mm,
        bits,
        codes,
    }))
}

/// Render one view to PNG bytes. `stream` selects the noise stream (one per image).
pub fn render_png(cell: &Cell, map: &RayMap, view: &View, stream: u64) -> Result<Vec<u8>> {
    let pattern = pattern(cell)?;
    let o = if pattern.markers.is_some() {
        pattern.square_mm
    } else {
        0.0
    };
    let centre = Point3::new(
        o + (pattern.cols as f64 - 1.0) * pattern.square_mm / 2.0,
        o + (pattern.rows as f64 - 1.0) * pattern.square_mm / 2.0,
        0.0,
    );
    let depth = view.camera_from_board.transform_point(&centre).z;
    let mut noise = Gaussian::stream(cell.seed, stream);
    let pixels = render(
        map,
        &view.camera_from_board,
        &pattern,
        &cell.spec.noise.image,
        depth,
        &mut noise,
    );
    encode_png(&gray_image(pixels, &cell.spec.camera)?)
}

/// A rendering's pixels as an image of `camera`'s size.
pub fn gray_image(pixels: Vec<u8>, camera: &crate::camera::CameraModel) -> Result<image::GrayImage> {
    let (w, h) = camera.image_size.unwrap_or((0, 0));
    image::GrayImage::from_raw(w, h, pixels)
        .ok_or_else(|| Error::degenerate("the rendered image", "its size does not match the camera"))
}

/// PNG bytes of an image.
pub fn encode_png(img: &image::GrayImage) -> Result<Vec<u8>> {
    let mut bytes = std::io::Cursor::new(Vec::new());
    img.write_to(&mut bytes, image::ImageFormat::Png)
        .map_err(|e| Error::degenerate("the rendered image", format!("PNG encoding failed: {e}")))?;
    Ok(bytes.into_inner())
}

fn t(parent: &str, child: &str, se3: &Se3) -> Result<Value> {
    transform_to_json(Some(parent), Some(child), se3, LengthUnit::Millimetre)
}

fn point_lines(points: &[(String, Point3<f64>)], column: &str) -> String {
    let mut s = format!("{column},x,y,z\n");
    for (k, p) in points {
        s += &format!("{k},{:.4},{:.4},{:.4}\n", p.x, p.y, p.z);
    }
    s
}

/// The project file of a simulated cell whose views are written as `views`.
pub fn project_toml(cell: &Cell, views: Views) -> String {
    let board = &cell.spec.board;
    let images: Vec<String> = cell
        .intrinsics
        .iter()
        .map(|v| format!("\"intrinsics/{}.png\"", v.name))
        .collect();
    let noise = cell.spec.noise;
    let mut s = format!(
        "# handeye calibration project: the static method (Wang, Ping, Xu & Li), from raw files to\n\
         # flange_from_camera. Paths are relative to this file; lengths in mm unless a file says\n\
         # `# units: m`. Simulated by `handeye simulate --preset {preset} --seed {seed}`.\n\
         version = 1\n\
         name = \"simulated {preset} cell, seed {seed}\"\n\
         \n\
         [board]\n\
         spec = \"{spec}\"   # {spec_comment}\n\
         \n\
         [camera]                       # intrinsics from these images (Zhang, then Levenberg–Marquardt)\n\
         images = [\n    {images},\n]\n\
         distortion = \"standard\"        # k1 k2 p1 p2 k3\n\
         fix = [\"k3\"]                   # a narrow lens does not determine k3: hold it at 0\n\
         \n\
         [world]                        # tracker_from_world from three probed faces of the block\n\
         primary = \"probe/block.csv#primary\"\n\
         secondary = \"probe/block.csv#secondary\"\n\
         tertiary = \"probe/block.csv#tertiary\"\n\
         \n\
         [board_in_world]               # the board on the block, measured directly (paper eq. 7)\n\
         world_from_board = \"world_from_board.json\"\n\
         placement_sigma_deg = [0.0, 0.0, {placement_deg}]   # σ of that pose about the board's x, y, z\n\
         placement_sigma_mm = [{placement_mm}, {placement_mm}, 0.0]   # and along them (the board lies flat on the face)\n\
         # probed = \"probe/board_points.csv\"   # or: probed corners (ids i_j) give tracker_from_board\n\
         \n\
         [flange]                       # probed once, in configuration c1, with its markers\n\
         face = \"probe/flange.csv#face\"\n\
         cylinder = \"probe/flange.csv#cylinder\"\n\
         x_ref = \"probe/flange.csv#pin\"\n\
         markers = \"tracker/flange_reference.csv\"\n\
         \n\
         [probe]                        # measurement σ per coordinate, mm (for the covariances)\n\
         sigma = {point_sigma:.4}\n\
         marker_sigma = {marker_sigma:.4}\n\
         \n\
         [static]\n\
         mean = \"chordal\"               # chordal | geodesic | rodrigues (the paper's eq. 13)\n\
         \n\
         [robot]                        # for the AX=XB verification only (paper eq. 15, Table II)\n\
         model = \"{robot}\"\n\
         joints = \"robot/joints.csv\"    # one line per configuration: name, then the joint angles\n\
         joint_units = \"deg\"\n\
         dh_length_sigma_mm = {dh_length}    # how far the real robot is from the model (the simulated one's errors)\n\
         dh_angle_sigma_deg = {dh_angle}\n\
         joint_sigma_deg = {joint}\n",
        preset = cell.spec.preset.name(),
        seed = cell.seed,
        spec = board,
        spec_comment = if board.charuco_markers().is_some() {
            "ChArUco: squares COLSxROWS, square side, marker side, dictionary"
        } else {
            "inner corners COLSxROWS, square side"
        },
        images = images.join(",\n    "),
        point_sigma = noise.probed_point_sigma_mm(),
        marker_sigma = noise.marker_point_sigma_mm(),
        robot = cell.robot_nominal.name,
        placement_deg = noise.board_placement_sigma_deg,
        placement_mm = noise.board_placement_sigma_mm,
        dh_length = noise.dh_length_sigma_mm,
        dh_angle = noise.dh_angle_sigma_deg,
        joint = noise.joint_sigma_deg,
    );
    if let Views::Corners { sigma_px } = views {
        s += &format!(
            "\n[detections]                   # the corners of every view, instead of detecting them in the images\n\
             file = \"{CORNER_FILE}\"          # (simulated: exact projections plus σ = {sigma_px} px noise; no image is written)\n"
        );
    }
    for c in &cell.configurations {
        s += &format!(
            "\n[configurations.{n}]\nimage = \"images/{n}.png\"\nflange_markers = \"tracker/{n}.csv\"\n",
            n = c.name
        );
    }
    s
}

/// The ground truth document.
pub fn ground_truth_json(cell: &Cell) -> Result<Value> {
    let corners = |v: &View| -> Value { json!(v.corners.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>()) };
    let mut configurations = Map::new();
    for c in &cell.configurations {
        configurations.insert(
            c.name.clone(),
            json!({
                "image": format!("images/{}.png", c.name),
                "camera_from_board": t("camera", "board", &c.view.camera_from_board)?,
                "tracker_from_flange": t("tracker", "flange", &c.tracker_from_flange)?,
                "base_from_flange": t("base", "flange", &c.base_from_flange)?,
                "joints_deg": c.joints.iter().map(|q| q.to_degrees()).collect::<Vec<_>>(),
                "corners": corners(&c.view),
            }),
        );
    }
    let mut intrinsics = Map::new();
    for v in &cell.intrinsics {
        intrinsics.insert(
            format!("intrinsics/{}.png", v.name),
            json!({"camera_from_board": t("camera", "board", &v.camera_from_board)?, "corners": corners(v)}),
        );
    }
    let markers: Map<String, Value> = cell
        .spec
        .markers_in_flange
        .iter()
        .map(|(id, p)| (id.clone(), json!([p.x, p.y, p.z])))
        .collect();
    let n = cell.spec.noise;
    let joints: Vec<Value> = cell
        .robot_true
        .joints
        .iter()
        .map(|j| json!({"a": j.a, "alpha_deg": j.alpha.to_degrees(), "d": j.d, "offset_deg": j.offset.to_degrees()}))
        .collect();
    Ok(json!({
        "comment": "the true values of a simulated cell (handeye simulate); corners are the exact distorted projections, pixel centres at integers",
        "preset": cell.spec.preset.name(),
        "seed": cell.seed,
        "units": "mm",
        "camera": camera_json(&cell.spec.camera, None)?,
        "flange_from_camera": t("flange", "camera", &cell.flange_from_camera)?,
        "tracker_from_world": t("tracker", "world", &cell.spec.tracker_from_world)?,
        "world_from_board": t("world", "board", &cell.world_from_board)?,
        "world_from_board_given": t("world", "board", &cell.spec.world_from_board_nominal)?,
        "tracker_from_board": t("tracker", "board", &cell.tracker_from_board())?,
        "world_from_base": t("world", "base", &cell.world_from_base)?,
        "reference_tracker_from_flange": t("tracker", "flange", &cell.reference_tracker_from_flange)?,
        "markers_in_flange": markers,
        "robot": {"model": cell.robot_nominal.name, "as_built_dh": joints},
        "noise": {
            "probe_sigma_mm": n.probe_sigma_mm,
            "tracker_volumetric_rms_mm": n.tracker_volumetric_rms_mm,
            "marker_sigma_mm": n.marker_sigma_mm,
            "board_placement_sigma_mm": n.board_placement_sigma_mm,
            "board_placement_sigma_deg": n.board_placement_sigma_deg,
            "joint_sigma_deg": n.joint_sigma_deg,
            "dh_length_sigma_mm": n.dh_length_sigma_mm,
            "dh_angle_sigma_deg": n.dh_angle_sigma_deg,
            "image": {
                "supersampling": n.image.supersampling,
                "base_blur_px": n.image.base_blur_px,
                "focal_length_mm": n.image.focal_length_mm,
                "f_number": n.image.f_number,
                "pixel_pitch_mm": n.image.pixel_pitch_mm,
                "focus_distance_mm": n.image.focus_distance_mm,
                "vignetting": n.image.vignetting,
                "read_noise_dn": n.image.read_noise_dn,
                "electrons_per_dn": n.image.electrons_per_dn,
            },
        },
        "configurations": configurations,
        "intrinsics": intrinsics,
    }))
}

/// The corner file of [`Views::Corners`]: every view's exact corners plus Gaussian noise of
/// `sigma_px` per coordinate, from noise stream `k + 1` for the `k`-th view (intrinsics views
/// first, as the images are rendered).
pub fn corner_file(cell: &Cell, sigma_px: f64) -> Result<Value> {
    let (width, height) = cell
        .spec
        .camera
        .image_size
        .ok_or_else(|| Error::degenerate("the corner file", "the camera has no image size"))?;
    let cols = cell.spec.board.cols;
    let detections: Vec<BoardDetection> = views_in_order(cell)
        .iter()
        .enumerate()
        .map(|(k, (name, v))| {
            let mut g = Gaussian::stream(cell.seed, k as u64 + 1);
            BoardDetection {
                path: name.into(),
                status: DetectStatus::Found,
                width,
                height,
                corners: v
                    .corners
                    .iter()
                    .enumerate()
                    .map(|(i, p)| BoardCorner {
                        col: i % cols,
                        row: i / cols,
                        position: Point2::new(p.x + sigma_px * g.normal(), p.y + sigma_px * g.normal()),
                        covariance: None,
                    })
                    .collect(),
                complete: true,
                ambiguous: false,
                sharpness_px: None,
                noise_sigma: None,
                detected_corners: v.corners.len(),
            }
        })
        .collect();
    Ok(corner_file_json(&cell.spec.board, &detections))
}

/// Every view with its image's name: the intrinsics views, then the configurations.
fn views_in_order(cell: &Cell) -> Vec<(String, &View)> {
    cell.intrinsics
        .iter()
        .map(|v| (format!("intrinsics/{}.png", v.name), v))
        .chain(
            cell.configurations
                .iter()
                .map(|c| (format!("images/{}.png", c.name), &c.view)),
        )
        .collect()
}

/// Write `cell` as a project folder in `dir` (created; refused if it exists and is not empty),
/// its views rendered.
pub fn write_project(cell: &Cell, dir: &Path) -> Result<Written> {
    write_project_with(cell, dir, Views::Rendered)
}

/// Write `cell` as a project folder in `dir`, its views as `views`.
pub fn write_project_with(cell: &Cell, dir: &Path, views: Views) -> Result<Written> {
    refuse_non_empty(dir)?;
    let image_folders: &[&str] = match views {
        Views::Rendered => &["intrinsics", "images"],
        Views::Corners { .. } => &[],
    };
    let mut outputs = OutputSet::new();
    outputs.folder(dir);
    for sub in image_folders.iter().chain(&["probe", "tracker", "robot"]) {
        outputs.folder(dir.join(sub));
    }
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    let started = std::time::Instant::now();
    match views {
        Views::Rendered => {
            let map = RayMap::new(&cell.spec.camera)?;
            let images: Vec<Result<(String, Vec<u8>)>> = views_in_order(cell)
                .par_iter()
                .enumerate()
                .map(|(k, (name, v))| Ok((name.clone(), render_png(cell, &map, v, k as u64 + 1)?)))
                .collect();
            for i in images {
                files.push(i?);
            }
        }
        Views::Corners { sigma_px } => {
            files.push((
                CORNER_FILE.to_string(),
                json_pretty(&corner_file(cell, sigma_px)?).into_bytes(),
            ));
        }
    }
    let render_seconds = started.elapsed().as_secs_f64();
    let text = |name: &str, s: String| (name.to_string(), s.into_bytes());
    files.push(text(PROJECT_FILE, project_toml(cell, views)));
    let header = "# units: mm\n# tracker frame\n";
    files.push(text(
        "probe/block.csv",
        format!(
            "# probe points on three faces of the marble block\n{header}{}",
            point_lines(&cell.block_probe.points, "label")
        ),
    ));
    files.push(text(
        "probe/flange.csv",
        format!(
            "# probe points on the flange (reference configuration): end face, cylinder, locating pin hole\n{header}{}",
            point_lines(&cell.flange_probe.points, "label")
        ),
    ));
    files.push(text(
        "probe/board_points.csv",
        format!(
            "# probed board corners, ids i_j (corner column i, row j)\n{header}{}",
            point_lines(&cell.board_probe, "id")
        ),
    ));
    files.push(text(
        "tracker/flange_reference.csv",
        format!(
            "# flange markers measured while the flange was probed\n{header}{}",
            point_lines(&cell.reference_markers, "id")
        ),
    ));
    for c in &cell.configurations {
        files.push(text(
            &format!("tracker/{}.csv", c.name),
            format!(
                "# flange markers, configuration {}\n{header}{}",
                c.name,
                point_lines(&c.markers_measured, "id")
            ),
        ));
    }
    let mut joints = format!(
        "# joint angles reported by the controller ({}), degrees\nid",
        cell.robot_nominal.name
    );
    for k in 0..cell.robot_nominal.dof() {
        joints += &format!(",q{}", k + 1);
    }
    joints.push('\n');
    for c in &cell.configurations {
        joints += &c.name;
        for q in &c.joints_read {
            joints += &format!(",{:.4}", q.to_degrees());
        }
        joints.push('\n');
    }
    files.push(text("robot/joints.csv", joints));
    let mut given = t("world", "board", &cell.spec.world_from_board_nominal)?;
    given["comment"] = json!("the board's pose on the block, measured directly (nominal)");
    files.push(text("world_from_board.json", json_pretty(&given)));
    files.push(text(GROUND_TRUTH_FILE, json_pretty(&ground_truth_json(cell)?)));
    let mut names = Vec::with_capacity(files.len());
    for (name, bytes) in files {
        outputs.add(dir.join(&name), bytes);
        names.push(name);
    }
    // All files or none: a full disk leaves no folder behind.
    outputs.commit()?;
    Ok(Written {
        project: dir.join(PROJECT_FILE),
        ground_truth: dir.join(GROUND_TRUTH_FILE),
        files: names,
        render_seconds,
    })
}

/// Refuses a folder that exists and is not empty: the simulator never overwrites files.
pub fn refuse_non_empty(dir: &Path) -> Result<()> {
    if dir.exists() {
        let mut entries = std::fs::read_dir(dir).map_err(|e| io_error(dir, "read the folder", e))?;
        if entries.next().is_some() {
            return Err(InputError::new("the folder is not empty")
                .file(dir)
                .help("give a new or empty folder: the simulator never overwrites files")
                .into());
        }
    }
    Ok(())
}

pub(crate) fn json_pretty(v: &Value) -> String {
    let mut s = serde_json::to_string_pretty(v).unwrap_or_default();
    s.push('\n');
    s
}
