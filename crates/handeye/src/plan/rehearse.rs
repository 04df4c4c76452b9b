//! Rehearsing a plan (`handeye simulate --plan`): the cell a plan was made for, simulated at
//! its stations, so that the calibration can be tried before going to the cell.
//!
//! The plan's guesses are the truth: X, Y, the camera, the board and the robot's model (no DH
//! errors: the prediction has none). At each station the joints read are the planned ones plus
//! Gaussian noise of the plan's `joint_sigma_deg`; the camera's view is either rendered (and the
//! board detected in it) or the exact corner projections plus Gaussian noise
//! ([`Views::Corners`]). The board pose fitted to those corners is the pair's
//! `camera_from_target`, with its covariance, as `handeye board-pose` would give it: `axxb`'s
//! nonlinear refinement weighs each station with it.
//!
//! ```text
//! pairs.json          a pose-pairs file for `handeye axxb`: joints read, camera_from_target, image
//! images/s01.png …    the rendered views (not with Views::Corners)
//! ground_truth.json   X, Y and every station's true joints and poses
//! ```

use std::path::{Path, PathBuf};

use nalgebra::{Point2, Point3};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::board::{BoardSpec, CalibTargetsDetector, DetectOptions, detect_board};
use crate::camera::{board_pose, read_camera_file};
use crate::error::{Error, InputError, Result};
use crate::geometry::Se3;
use crate::io::document::read_text;
use crate::io::{LengthUnit, OutputSet, TransformOut, checked_value};
use crate::motion::Setup;
use crate::plan::output::{PairsSkeleton, PlanInputsOut, PlanOut};
use crate::plan::{PlanCell, PlanNoise};
use crate::robot::load_model;
use crate::sim::Views;
use crate::sim::noise::{Gaussian, ImageNoise};
use crate::sim::render::{RayMap, render};
use crate::sim::write::{board_pattern, encode_png, gray_image, json_pretty, refuse_non_empty};

/// A plan read back: the cell it was made for and its stations.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanFile {
    /// The file read.
    pub path: PathBuf,
    /// The cell, its guesses of X and Y included.
    pub cell: PlanCell,
    /// The noise the prediction assumed.
    pub noise: PlanNoise,
    /// The robot as a pairs file names it (a built-in name or a model file's absolute path).
    pub robot: String,
    /// The stations: id and joints (rad), in the plan's order.
    pub stations: Vec<(String, Vec<f64>)>,
}

/// How a plan is rehearsed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RehearsalOptions {
    /// The seed of the noise.
    pub seed: u64,
    /// Rendered images, or corners with Gaussian noise.
    pub views: Views,
}

/// What [`rehearse`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Rehearsal {
    /// The pose-pairs file.
    pub pairs: PathBuf,
    /// The ground truth.
    pub ground_truth: PathBuf,
    /// Every file written.
    pub files: Vec<PathBuf>,
}

/// One pair of a rehearsal's pose-pairs file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RehearsalPair {
    /// The station's id.
    pub id: String,
    /// The joints read (planned plus encoder noise), degrees.
    pub joints: Vec<f64>,
    /// The board pose fitted to the corners seen, with its covariance from them.
    pub camera_from_target: TransformOut,
    /// The rendered image, relative to the pairs file (none with a corner noise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub image: Option<String>,
}

/// A rehearsal's pose-pairs file (the input of `handeye axxb`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RehearsalPairs {
    /// Where it came from.
    pub comment: String,
    /// `eye_in_hand` or `eye_to_hand`.
    pub setup: String,
    /// The robot: a built-in name or a model file.
    pub robot: String,
    /// `deg`.
    pub joint_units: String,
    /// `mm`.
    pub units: LengthUnit,
    /// One pair per station.
    pub pairs: Vec<RehearsalPair>,
}

/// One station's truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RehearsalStationTruth {
    /// The station's id.
    pub id: String,
    /// The true joints, degrees.
    pub joints: Vec<f64>,
    /// The true flange pose.
    pub base_from_flange: TransformOut,
    /// The true board pose.
    pub camera_from_target: TransformOut,
}

/// A rehearsal's `ground_truth.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RehearsalTruth {
    /// What it is.
    pub comment: String,
    /// `eye_in_hand` or `eye_to_hand`.
    pub setup: String,
    /// The true X: `flange_from_camera` or `base_from_camera`.
    pub hand_eye: TransformOut,
    /// The true Y: `base_from_target` or `flange_from_target`.
    pub target: TransformOut,
    /// σ of each joint reading, degrees.
    pub joint_sigma_deg: f64,
    /// σ of each corner coordinate, px; none for rendered images.
    pub corner_sigma_px: Option<f64>,
    /// The stations.
    pub stations: Vec<RehearsalStationTruth>,
}

/// What `handeye simulate --plan --json` prints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RehearsalOut {
    /// The plan rehearsed.
    pub plan: String,
    /// The folder written.
    pub directory: String,
    /// The pose-pairs file (for `handeye axxb --pairs`).
    pub pairs: String,
    /// The ground truth.
    pub ground_truth: String,
    /// The stations simulated.
    pub stations: usize,
    /// Every file written.
    pub files: Vec<String>,
}

impl RehearsalOut {
    /// The document of `r`, a rehearsal of `plan` in `dir`.
    pub fn new(plan: &PlanFile, dir: &Path, r: &Rehearsal) -> Self {
        let text = |p: &Path| p.display().to_string();
        Self {
            plan: text(&plan.path),
            directory: text(dir),
            pairs: text(&r.pairs),
            ground_truth: text(&r.ground_truth),
            stations: plan.stations.len(),
            files: r.files.iter().map(|p| text(p)).collect(),
        }
    }
}

fn bad_file(path: &Path, e: impl std::fmt::Display) -> Error {
    InputError::new(e.to_string())
        .file(path)
        .help("give the plan.json or pairs.json that `handeye plan --out` wrote")
        .into()
}

/// Read a plan: the `plan.json` of `handeye plan --out`, or its `pairs.json` (the stations from
/// it, the cell from the `plan.json` beside it). Errors name the file and the field.
pub fn read_plan(path: &Path) -> Result<PlanFile> {
    let text = read_text(path)?;
    let value: serde_json::Value = serde_json::from_str(&text).map_err(|e| bad_file(path, e))?;
    if value.get("method").and_then(|m| m.as_str()) == Some("static") {
        return Err(bad_file(
            path,
            "this is a static method's plan (`handeye plan --static`), not a plan of AX=XB stations",
        ));
    }
    if value.get("pairs").is_some() {
        let skeleton: PairsSkeleton = serde_json::from_value(value).map_err(|e| bad_file(path, e))?;
        let plan_path = path.with_file_name("plan.json");
        let mut plan = read_plan(&plan_path)?;
        if skeleton.setup != plan.cell.setup.name() {
            return Err(bad_file(
                path,
                format!(
                    "setup {} but {} says {}",
                    skeleton.setup,
                    plan_path.display(),
                    plan.cell.setup.name()
                ),
            ));
        }
        let stations = skeleton.pairs.iter().map(|p| (p.id.clone(), p.joints.clone()));
        plan.stations = checked_joints(path, &plan.cell, stations)?;
        plan.path = path.to_path_buf();
        return Ok(plan);
    }
    let out: PlanOut = serde_json::from_value(value).map_err(|e| bad_file(path, e))?;
    let setup: Setup = out
        .setup
        .parse()
        .map_err(|e: InputError| Error::from(e.item("setup").file(path)))?;
    let cell = plan_cell(path, setup, &out.inputs)?;
    let stations = out.stations.iter().map(|s| (s.id.clone(), s.joints.clone()));
    let stations = checked_joints(path, &cell, stations)?;
    Ok(PlanFile {
        path: path.to_path_buf(),
        cell,
        noise: PlanNoise {
            corner_sigma_px: out.inputs.corner_sigma_px,
            joint_sigma_deg: out.inputs.joint_sigma_deg,
        },
        robot: out.inputs.robot.clone(),
        stations,
    })
}

/// The cell of a plan's `inputs`, X and Y checked to be the setup's transforms.
fn plan_cell(path: &Path, setup: Setup, inputs: &PlanInputsOut) -> Result<PlanCell> {
    let field = |e: InputError, f: &str| Error::from(e.item(format!("inputs.{f}")).file(path));
    let robot = load_model(&inputs.robot, None).map_err(|e| field(e, "robot"))?;
    let camera = read_camera_file(Path::new(&inputs.camera))
        .map_err(|e| field(e, "camera"))?
        .camera;
    let board: BoardSpec = inputs.board.parse().map_err(|e| field(e, "board"))?;
    let frames = |t: &TransformOut, (p, c): (&str, &str), f: &str| -> Result<Se3> {
        if t.parent != p || t.child != c {
            let what = format!(
                "{}_from_{} where {p}_from_{c} is needed for {}",
                t.parent,
                t.child,
                setup.name()
            );
            return Err(field(InputError::new(what), f));
        }
        Ok(t.se3_mm())
    };
    Ok(PlanCell {
        setup,
        hand_eye: frames(&inputs.hand_eye, setup.x_frames(), "hand_eye")?,
        target: frames(&inputs.target, setup.y_frames(), "target")?,
        robot,
        camera,
        board,
    })
}

/// Stations with one finite joint value (degrees) per joint of the robot, in radians.
fn checked_joints(
    path: &Path,
    cell: &PlanCell,
    stations: impl Iterator<Item = (String, Vec<f64>)>,
) -> Result<Vec<(String, Vec<f64>)>> {
    let n = cell.robot.dof();
    let mut out: Vec<(String, Vec<f64>)> = Vec::new();
    for (id, q) in stations {
        if q.len() != n || q.iter().any(|v| !v.is_finite()) {
            let what = format!(
                "station {id}: {} joint values for a {n}-joint robot, or one not finite",
                q.len()
            );
            return Err(InputError::new(what).item(format!("{id}.joints")).file(path).into());
        }
        if out.iter().any(|(other, _)| *other == id) {
            return Err(InputError::new(format!("station id {id} appears twice"))
                .item(id)
                .file(path)
                .into());
        }
        out.push((id, q.iter().map(|v| v.to_radians()).collect()));
    }
    if out.len() < 3 {
        return Err(
            InputError::new(format!("{} stations: AX=XB needs at least 3", out.len()))
                .file(path)
                .into(),
        );
    }
    Ok(out)
}

/// A corner seen: its board point and its image position.
type Seen = (Point3<f64>, Point2<f64>);

/// One simulated station.
struct Simulated {
    truth: RehearsalStationTruth,
    pair: RehearsalPair,
    image: Option<(String, Vec<u8>)>,
}

/// Simulate `plan` at its stations and write the rehearsal into `dir` (module documentation):
/// all files or none, `dir` new or empty. Fails as degenerate when a station's board is not in
/// the image or not detected in its rendering.
pub fn rehearse(plan: &PlanFile, dir: &Path, options: &RehearsalOptions) -> Result<Rehearsal> {
    refuse_non_empty(dir)?;
    let cell = &plan.cell;
    let map = match options.views {
        Views::Rendered => Some(RayMap::new(&cell.camera)?),
        Views::Corners { .. } => None,
    };
    let stations: Vec<Simulated> = plan
        .stations
        .iter()
        .enumerate()
        .map(|(k, (id, q))| simulate_station(plan, options, map.as_ref(), k as u64, id, q))
        .collect::<Result<_>>()?;
    let (xp, xc) = cell.setup.x_frames();
    let (yp, yc) = cell.setup.y_frames();
    let mm = LengthUnit::Millimetre;
    let truth = RehearsalTruth {
        comment: "the true values of a rehearsed plan (handeye simulate --plan): the plan's guesses".into(),
        setup: cell.setup.name().into(),
        hand_eye: TransformOut::new(xp, xc, &cell.hand_eye, mm)?,
        target: TransformOut::new(yp, yc, &cell.target, mm)?,
        joint_sigma_deg: plan.noise.joint_sigma_deg,
        corner_sigma_px: match options.views {
            Views::Corners { sigma_px } => Some(sigma_px),
            Views::Rendered => None,
        },
        stations: stations.iter().map(|s| s.truth.clone()).collect(),
    };
    let pairs = RehearsalPairs {
        comment: format!("rehearsal of {} (handeye simulate --plan)", plan.path.display()),
        setup: cell.setup.name().into(),
        robot: plan.robot.clone(),
        joint_units: "deg".into(),
        units: mm,
        pairs: stations.iter().map(|s| s.pair.clone()).collect(),
    };
    let mut set = OutputSet::new();
    set.folder(dir);
    if map.is_some() {
        set.folder(dir.join("images"));
    }
    for (name, bytes) in stations.into_iter().filter_map(|s| s.image) {
        set.add(dir.join(name), bytes);
    }
    set.add(dir.join("pairs.json"), json_pretty(&checked_value(&pairs)?));
    set.add(dir.join("ground_truth.json"), json_pretty(&checked_value(&truth)?));
    set.protect(&plan.path);
    let files = set.commit()?;
    Ok(Rehearsal {
        pairs: dir.join("pairs.json"),
        ground_truth: dir.join("ground_truth.json"),
        files,
    })
}

/// Station `k` (`id`, true joints `q`): its truth, its pair and its image.
fn simulate_station(
    plan: &PlanFile,
    options: &RehearsalOptions,
    map: Option<&RayMap>,
    k: u64,
    id: &str,
    q: &[f64],
) -> Result<Simulated> {
    let cell = &plan.cell;
    let mm = LengthUnit::Millimetre;
    let base_from_flange = *cell.robot.forward(q)?.se3();
    let c = cell.camera_from_target(&base_from_flange);
    let objects = cell.board.object_points()?;
    let exact: Option<Vec<Point2<f64>>> = objects
        .iter()
        .map(|p| cell.camera.project(&c.transform_point(p)))
        .collect();
    let exact = exact.ok_or_else(|| {
        Error::degenerate(
            "the rehearsal",
            format!("station {id}: the board is not in front of the camera"),
        )
    })?;
    let mut g = Gaussian::stream(options.seed, k + 1);
    let (seen, image) = match map {
        Some(map) => {
            let (seen, png) = rendered_corners(cell, map, &c, &objects, &mut g, id)?;
            (seen, Some((format!("images/{id}.png"), png)))
        }
        None => {
            let s = match options.views {
                Views::Corners { sigma_px } => sigma_px,
                Views::Rendered => 0.0,
            };
            let (w, h) = cell.camera.image_size.unwrap_or((0, 0));
            let inside = |p: &Point2<f64>| p.x >= 0.0 && p.y >= 0.0 && p.x <= w as f64 - 1.0 && p.y <= h as f64 - 1.0;
            let noisy = exact
                .iter()
                .map(|p| (inside(p), Point2::new(p.x + s * g.normal(), p.y + s * g.normal())));
            let seen = objects
                .iter()
                .zip(noisy)
                .filter(|(_, (i, _))| *i)
                .map(|(o, (_, p))| (*o, p));
            (seen.collect(), None)
        }
    };
    let (object, pixels): (Vec<Point3<f64>>, Vec<Point2<f64>>) = seen.into_iter().unzip();
    let fitted = board_pose(&cell.camera, &object, &pixels)?;
    let sigma = plan.noise.joint_sigma_deg.to_radians();
    let read: Vec<f64> = q.iter().map(|v| (v + sigma * g.normal()).to_degrees()).collect();
    Ok(Simulated {
        truth: RehearsalStationTruth {
            id: id.into(),
            joints: q.iter().map(|v| v.to_degrees()).collect(),
            base_from_flange: TransformOut::new("base", "flange", &base_from_flange, mm)?,
            camera_from_target: TransformOut::new("camera", "target", &c, mm)?,
        },
        pair: RehearsalPair {
            id: id.into(),
            joints: read,
            camera_from_target: TransformOut::with_covariance(
                "camera",
                "target",
                &fitted.camera_from_board,
                fitted.covariance.as_ref(),
                mm,
            )?,
            image: image.as_ref().map(|(name, _)| name.clone()),
        },
        image,
    })
}

/// Render the view `c` (`camera_from_target`), detect the board in it, and return the corners
/// found with their board points, and the PNG.
fn rendered_corners(
    cell: &PlanCell,
    map: &RayMap,
    c: &Se3,
    objects: &[Point3<f64>],
    g: &mut Gaussian,
    id: &str,
) -> Result<(Vec<Seen>, Vec<u8>)> {
    let s = cell.board.square()?;
    let (x1, y1) = (cell.board.cols as f64 * s, cell.board.rows as f64 * s);
    let pattern = board_pattern(&cell.board, [-2.0 * s, x1 + s, -2.0 * s, y1 + s])?;
    let centre = crate::plan::feasible::board_centre(&cell.board)?;
    let depth = c.transform_point(&Point3::from(centre)).z;
    let settings = ImageNoise {
        focus_distance_mm: depth.max(1.0),
        ..ImageNoise::default()
    };
    let pixels = render(map, c, &pattern, &settings, depth, g);
    let img = gray_image(pixels, &cell.camera)?;
    let name = PathBuf::from(format!("images/{id}.png"));
    let d = detect_board(
        &name,
        &img,
        &cell.board,
        &CalibTargetsDetector::default(),
        &DetectOptions::default(),
    );
    if !d.found() {
        return Err(Error::degenerate(
            "the rehearsal",
            format!("station {id}: the board was not detected in its rendered image"),
        ));
    }
    let cols = cell.board.cols;
    let seen = d
        .corners
        .iter()
        .filter_map(|k| objects.get(k.row * cols + k.col).map(|p| (*p, k.position)))
        .collect();
    Ok((seen, encode_png(&img)?))
}
