//! The simulated cell: its true geometry, the robot that holds the camera, the views, and every
//! measurement a user would make, drawn with the noise of [`NoiseModel`].
//!
//! Frames (all true values, mm):
//! * **world**: the block's corner. The block fills `x ∈ [−Lx, 0]`, `y ∈ [0, Ly]`, `z ∈ [−Lz, 0]`:
//!   its top (primary) face is `z = 0` with outward normal `+z`, the secondary face `x = 0`
//!   (outward `+x`), the tertiary face `y = 0` (outward `−y`), so that the block frame of
//!   [`crate::measure::block_frame`] built from these faces is this frame.
//! * **board**: lies on the top face, facing up: `world_from_board = Ry(180°)` at `(−51.5, 51.5, 0)`
//!   nominally (the paper's eq. 7 offsets), board z into the block. The real board is off the
//!   nominal pose by a small placement error.
//! * **flange**: the robot's tool flange (a Ø100 mm adapter flange): face `z = 0`, cylinder of
//!   radius 50 mm behind it, a Ø6 mm locating pin hole at `(42, 0)` defining x. The robot model's
//!   flange frame is this physical frame.
//! * **camera**: `flange_from_camera` near the paper's eq. 14, varied per seed.
//! * **tracker**: `tracker_from_world` is the paper's eq. 5; the tracker does not move.
//!
//! The configurations look at the board from about 780 mm with the camera's roll kept so that
//! board x runs to the right of the image and y down: then corner (0, 0) is the corner nearest
//! the image's top-left, which is how the detector labels the symmetric 9×7-square board
//! (see [`crate::board::label`]), and the detected corner (0, 0) is the physical one
//! `world_from_board` refers to. Each view is checked for this with a margin.

use nalgebra::{Matrix3, Point2, Point3, Rotation3, Vector3, Vector6};

use crate::board::BoardSpec;
use crate::camera::CameraModel;
use crate::error::{Error, Result};
use crate::geometry::{Se3, so3};
use crate::robot::KinematicModel;
use crate::sim::noise::{Gaussian, NoiseModel};

/// A named preset of the simulator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// The paper's setup: 9×7-square board (8×6 inner corners, 30 mm squares), Table I
    /// intrinsics with modest distortion, 640×480, three configurations at about 780 mm, a UR5e,
    /// 16 intrinsics images.
    Paper,
    /// The paper's cell seen through a fisheye lens: OpenCV `cv::fisheye` (k1…k4), 1280×960,
    /// fx ≈ fy ≈ 320 px, a field of view of 164° vertically and over 180° across; the
    /// configurations at about 400 mm, 24 intrinsics images at 250–450 mm with tilts up to 60°,
    /// half of them with the board 45–85° off the optical axis (in the outer third of the
    /// image).
    Fisheye,
}

impl Preset {
    /// Every preset's name.
    pub const NAMES: [&'static str; 2] = ["paper", "fisheye"];

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Paper => "paper",
            Preset::Fisheye => "fisheye",
        }
    }
}

impl std::str::FromStr for Preset {
    type Err = crate::InputError;
    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "paper" => Ok(Preset::Paper),
            "fisheye" => Ok(Preset::Fisheye),
            _ => Err(crate::InputError::new(format!("unknown preset `{s}`"))
                .help(format!("presets: {}", Preset::NAMES.join(", ")))),
        }
    }
}

/// Everything that defines a cell before the random draws.
#[derive(Debug, Clone, PartialEq)]
pub struct CellSpec {
    /// The preset it came from.
    pub preset: Preset,
    /// The true camera (image size included).
    pub camera: CameraModel,
    /// The printed board.
    pub board: BoardSpec,
    /// The block's size `(Lx, Ly, Lz)`.
    pub block_mm: [f64; 3],
    /// The nominal (given) `world_from_board`.
    pub world_from_board_nominal: Se3,
    /// `tracker_from_world`.
    pub tracker_from_world: Se3,
    /// The hand-eye transform before the per-seed variation.
    pub flange_from_camera_nominal: Se3,
    /// Largest per-seed rotation (deg) and translation (mm) away from it.
    pub flange_from_camera_variation: (f64, f64),
    /// Built-in robot name.
    pub robot: String,
    /// Number of configurations and their camera–board distance range (mm) and tilt range (deg).
    pub configurations: usize,
    /// Camera–board distance of the configurations (mm).
    pub configuration_distance_mm: (f64, f64),
    /// Tilt of the line of sight from the board normal in the configurations (deg).
    pub configuration_tilt_deg: (f64, f64),
    /// Number of intrinsics images and their distance (mm) and tilt (deg) ranges.
    pub intrinsics_views: usize,
    /// Camera–board distance of the intrinsics views (mm).
    pub intrinsics_distance_mm: (f64, f64),
    /// Tilt of the intrinsics views (deg).
    pub intrinsics_tilt_deg: (f64, f64),
    /// Angle between the optical axis and the line to the board of every other intrinsics view
    /// (deg); `(0, 0)`: every view looks at the board (and nothing is drawn for it).
    pub intrinsics_off_axis_deg: (f64, f64),
    /// Probe points per block face (primary, secondary, tertiary).
    pub block_points: [usize; 3],
    /// Probe points on the flange face, its cylinder and around the pin hole.
    pub flange_points: [usize; 3],
    /// Marker positions on the flange/camera bracket, flange frame.
    pub markers_in_flange: Vec<(String, Point3<f64>)>,
    /// The errors.
    pub noise: NoiseModel,
}

impl CellSpec {
    /// The same cell with another printed board (a ChArUco board renders its markers; the
    /// views are checked to frame it as [`build`] checks the preset's).
    pub fn with_board(self, board: BoardSpec) -> CellSpec {
        CellSpec { board, ..self }
    }

    /// The spec of a preset.
    pub fn preset(preset: Preset) -> Result<CellSpec> {
        match preset {
            Preset::Paper => {
                let [fx, fy] = crate::paper::TABLE1_FOCAL_PX;
                let [cx, cy] = crate::paper::TABLE1_PRINCIPAL_POINT_PX;
                let mut camera =
                    CameraModel::pinhole(fx, fy, cx, cy).with_distortion(&[-0.12, 0.25, 4e-4, -3e-4, 0.0])?;
                camera.image_size = Some((640, 480));
                let m = |p: [f64; 3]| Point3::new(p[0], p[1], p[2]);
                Ok(CellSpec {
                    preset,
                    camera,
                    board: BoardSpec::chessboard(8, 6, Some(30.0))?,
                    block_mm: [400.0, 300.0, 150.0],
                    world_from_board_nominal: Se3::new(
                        so3::axis_rotation(1, std::f64::consts::PI),
                        Vector3::new(-51.5, 51.5, 0.0),
                    ),
                    tracker_from_world: crate::paper::transform(&crate::paper::EQ5_TRACKER_FROM_WORLD)?,
                    flange_from_camera_nominal: crate::paper::transform(&crate::paper::EQ14_FLANGE_FROM_CAMERA)?,
                    flange_from_camera_variation: (2.0, 5.0),
                    robot: "ur5e".into(),
                    configurations: 3,
                    configuration_distance_mm: (770.0, 790.0),
                    configuration_tilt_deg: (12.0, 22.0),
                    intrinsics_views: 16,
                    intrinsics_distance_mm: (650.0, 950.0),
                    intrinsics_tilt_deg: (25.0, 55.0),
                    intrinsics_off_axis_deg: (0.0, 0.0),
                    block_points: [60, 40, 40],
                    flange_points: [60, 40, 32],
                    markers_in_flange: vec![
                        ("m1".into(), m([62.0, 28.0, 38.0])),
                        ("m2".into(), m([-41.0, 72.0, 55.0])),
                        ("m3".into(), m([-77.0, -18.0, 31.0])),
                        ("m4".into(), m([18.0, -86.0, 68.0])),
                        ("m5".into(), m([83.0, -52.0, 21.0])),
                        ("m6".into(), m([-22.0, 19.0, 112.0])),
                        ("m7".into(), m([105.0, 64.0, 95.0])),
                        ("m8".into(), m([-96.0, -71.0, 88.0])),
                    ],
                    noise: NoiseModel::default(),
                })
            }
            Preset::Fisheye => Self::fisheye(),
        }
    }

    /// The [`Preset::Fisheye`] cell: the paper's with a fisheye camera, closer views, and a
    /// ~1 mm f/2 lens (3 µm pixels) focused at 350 mm.
    fn fisheye() -> Result<CellSpec> {
        let mut spec = Self::preset(Preset::Paper)?;
        let mut camera = CameraModel::pinhole(320.0, 319.6, 641.3, 478.9).with_fisheye([0.03, -0.006, 0.001, -0.0001]);
        camera.image_size = Some((1280, 960));
        spec.preset = Preset::Fisheye;
        spec.camera = camera;
        spec.configuration_distance_mm = (390.0, 410.0);
        spec.intrinsics_views = 24;
        spec.intrinsics_distance_mm = (250.0, 450.0);
        spec.intrinsics_tilt_deg = (0.0, 60.0);
        spec.intrinsics_off_axis_deg = (45.0, 85.0);
        let image = &mut spec.noise.image;
        image.focal_length_mm = 320.0 * 0.003;
        image.pixel_pitch_mm = 0.003;
        image.f_number = 2.0;
        image.focus_distance_mm = 350.0;
        Ok(spec)
    }
}

/// A view of the board: its true pose and the exact (distorted) pixel positions of its corners.
#[derive(Debug, Clone, PartialEq)]
pub struct View {
    /// The image's name (file stem).
    pub name: String,
    /// The true `camera_from_board`.
    pub camera_from_board: Se3,
    /// Exact projections of the corners, row-major (board order).
    pub corners: Vec<Point2<f64>>,
}

/// One robot configuration of the static method.
#[derive(Debug, Clone, PartialEq)]
pub struct Configuration {
    /// Its name (`c1`, `c2`, …).
    pub name: String,
    /// What the camera sees.
    pub view: View,
    /// True joint values (rad).
    pub joints: Vec<f64>,
    /// The joint values the controller reports (rad): true values plus encoder noise.
    pub joints_read: Vec<f64>,
    /// True `base_from_flange` (the real robot, not the nominal model).
    pub base_from_flange: Se3,
    /// True `tracker_from_flange`.
    pub tracker_from_flange: Se3,
    /// The tracker's measurement of the flange markers (tracker frame).
    pub markers_measured: Vec<(String, Point3<f64>)>,
}

/// Probe points, tracker frame, grouped by label.
#[derive(Debug, Clone, PartialEq)]
pub struct Probed {
    /// `(label, point)` in file order.
    pub points: Vec<(String, Point3<f64>)>,
}

/// A complete simulated cell: truth and measurements.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// What it was made from.
    pub spec: CellSpec,
    /// The seed.
    pub seed: u64,
    /// The true board pose in the world.
    pub world_from_board: Se3,
    /// The true hand-eye transform.
    pub flange_from_camera: Se3,
    /// The robot's nominal model (what the user has) and the real one (its DH values perturbed).
    pub robot_nominal: KinematicModel,
    /// The real robot.
    pub robot_true: KinematicModel,
    /// Where the robot stands.
    pub world_from_base: Se3,
    /// The configuration in which the flange was probed, as `tracker_from_flange`.
    pub reference_tracker_from_flange: Se3,
    /// The configurations.
    pub configurations: Vec<Configuration>,
    /// The intrinsics views.
    pub intrinsics: Vec<View>,
    /// Block faces (labels `primary`, `secondary`, `tertiary`).
    pub block_probe: Probed,
    /// Flange (labels `face`, `cylinder`, `pin`), in the reference configuration.
    pub flange_probe: Probed,
    /// Board corners probed (ids `i_j`), tracker frame.
    pub board_probe: Vec<(String, Point3<f64>)>,
    /// The tracker's measurement of the flange markers while the flange was probed.
    pub reference_markers: Vec<(String, Point3<f64>)>,
}

impl Cell {
    /// The true `tracker_from_board`.
    pub fn tracker_from_board(&self) -> Se3 {
        self.spec.tracker_from_world * self.world_from_board
    }
}

/// `board_from_camera` for a camera at `eye` (board frame) looking at `target`, its x axis the
/// board's x turned by `roll` about the line of sight.
pub fn look_at(eye: &Vector3<f64>, target: &Vector3<f64>, roll: f64) -> Option<Se3> {
    let z = (target - eye).try_normalize(1e-9)?;
    let x0 = (Vector3::x() - z * z.x).try_normalize(1e-9)?;
    let y0 = z.cross(&x0);
    let x = x0 * roll.cos() + y0 * roll.sin();
    let y = z.cross(&x);
    let r = Matrix3::from_columns(&[x, y, z]);
    Some(Se3::new(Rotation3::from_matrix_unchecked(r), *eye))
}

fn random_rotation(g: &mut Gaussian, max_angle: f64) -> Rotation3<f64> {
    let axis = loop {
        let v = g.vec3(1.0);
        if let Some(u) = v.try_normalize(1e-6) {
            break u;
        }
    };
    so3::exp(&(axis * g.uniform(-max_angle, max_angle)))
}

/// The projections of the board's corners; `None` unless the whole board with its outer
/// squares is inside the image with `margin` px to spare.
fn project_board(
    camera: &CameraModel,
    board: &BoardSpec,
    camera_from_board: &Se3,
    margin: f64,
) -> Option<Vec<Point2<f64>>> {
    let (w, h) = camera.image_size?;
    let s = board.square_mm?;
    let inside = |p: &Point2<f64>| {
        p.x >= margin && p.y >= margin && p.x <= w as f64 - 1.0 - margin && p.y <= h as f64 - 1.0 - margin
    };
    // The outer squares' edge, sampled densely (distortion bends it).
    let (x1, y1) = (board.cols as f64 * s, board.rows as f64 * s);
    for k in 0..=40 {
        let f = k as f64 / 40.0;
        for (x, y) in [
            (-s + f * (x1 + s), -s),
            (-s + f * (x1 + s), y1),
            (-s, -s + f * (y1 + s)),
            (x1, -s + f * (y1 + s)),
        ] {
            let p = camera.project(&camera_from_board.transform_point(&Point3::new(x, y, 0.0)))?;
            if !inside(&p) {
                return None;
            }
        }
    }
    board
        .object_points()
        .ok()?
        .iter()
        .map(|p| camera.project(&camera_from_board.transform_point(p)))
        .collect()
}

/// Numerical inverse kinematics: joint values with `model.forward(q) = target`, by damped
/// Gauss–Newton on the pose error from each start until one converges (rotation 1e-12 rad,
/// translation 1e-9 mm).
pub fn inverse_kinematics(model: &KinematicModel, target: &Se3, starts: &[Vec<f64>]) -> Option<Vec<f64>> {
    let error = |q: &[f64]| -> Option<Vector6<f64>> {
        let t = model.forward(q).ok()?;
        let e = *target * t.se3().inverse();
        let w = so3::log(&e.rotation);
        let dt = target.translation - t.se3().translation;
        Some(Vector6::new(w.x, w.y, w.z, dt.x / 100.0, dt.y / 100.0, dt.z / 100.0))
    };
    'starts: for start in starts {
        let mut q = start.clone();
        let mut lambda = 1e-3;
        let Some(mut e) = error(&q) else { continue };
        for _ in 0..200 {
            if e.fixed_rows::<3>(0).norm() < 1e-12 && e.fixed_rows::<3>(3).norm() * 100.0 < 1e-9 {
                let wrapped: Vec<f64> = q
                    .iter()
                    .map(|v| (v + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI)
                    .collect();
                return Some(wrapped);
            }
            let mut j = nalgebra::DMatrix::<f64>::zeros(6, q.len());
            for k in 0..q.len() {
                let mut qp = q.clone();
                qp[k] += 1e-7;
                let Some(ep) = error(&qp) else { continue 'starts };
                // e(q + h) − e(q) = −J·h for the error target − forward.
                let col = (e - ep) / 1e-7;
                j.set_column(k, &col);
            }
            let jt = j.transpose();
            let mut a = &jt * &j;
            for k in 0..q.len() {
                a[(k, k)] += lambda;
            }
            let Some(step) = a.lu().solve(&(&jt * e)) else {
                continue 'starts;
            };
            let trial: Vec<f64> = q.iter().zip(step.iter()).map(|(a, b)| a + b).collect();
            let Some(et) = error(&trial) else { continue 'starts };
            if et.norm() < e.norm() {
                q = trial;
                e = et;
                lambda = (lambda * 0.3).max(1e-12);
            } else {
                lambda *= 10.0;
                if lambda > 1e6 {
                    continue 'starts;
                }
            }
        }
    }
    None
}

fn perturbed_robot(model: &KinematicModel, g: &mut Gaussian, noise: &NoiseModel) -> KinematicModel {
    let mut m = model.clone();
    let (sl, sa) = (noise.dh_length_sigma_mm, noise.dh_angle_sigma_deg.to_radians());
    for j in &mut m.joints {
        j.a += sl * g.normal();
        j.d += sl * g.normal();
        j.alpha += sa * g.normal();
        j.offset += sa * g.normal();
    }
    m.name = format!("{} (as built)", model.name);
    m
}

/// The cell's true geometry, drawn before the views.
struct Truth {
    /// The board's square (mm).
    square: f64,
    /// The board's centre in board coordinates.
    board_centre: Vector3<f64>,
    world_from_board: Se3,
    flange_from_camera: Se3,
    robot_nominal: KinematicModel,
    robot_true: KinematicModel,
    world_from_base: Se3,
}

/// How a view is drawn: distance and tilt ranges, the largest roll, the aim's jitter, and the
/// board's angle off the optical axis (`(0, 0)`: on the axis, nothing drawn).
struct ViewRange {
    distance_mm: (f64, f64),
    tilt_deg: (f64, f64),
    roll_max_deg: f64,
    jitter_mm: f64,
    off_axis_deg: (f64, f64),
}

/// The IK start points of the UR-type robots the simulator uses.
const IK_STARTS: [[f64; 6]; 5] = [
    [0.0, -1.2, 1.5, -1.9, -1.57, 0.0],
    [0.0, -1.0, 1.2, -1.8, -1.57, 1.0],
    [0.5, -1.4, 1.8, -2.0, -1.57, -1.0],
    [-0.5, -1.6, 2.0, -2.2, -1.3, 0.5],
    [3.1, -2.0, -1.5, -1.2, 1.57, 0.0],
];

fn fail(seed: u64, what: &str) -> Error {
    Error::degenerate("the simulated cell", format!("{what} (seed {seed}); try another seed"))
}

/// Draw a cell from a spec and a seed (deterministic).
pub fn build(spec: &CellSpec, seed: u64) -> Result<Cell> {
    let mut g = Gaussian::new(seed);
    let truth = draw_truth(spec, &mut g, seed)?;
    let mut configurations = draw_configurations(spec, &truth, &mut g, seed)?;
    let intrinsics = draw_intrinsics_views(spec, &truth, &mut g, seed)?;
    let block = probe_block(spec, &truth, &mut g);
    // The flange is probed in the first configuration's pose.
    let reference = configurations
        .first()
        .map(|c| c.tracker_from_flange)
        .ok_or_else(|| fail(seed, "no configuration"))?;
    let flange = probe_flange(spec, &reference, &mut g);
    let reference_markers = measure_markers(spec, &mut g, &reference);
    for c in &mut configurations {
        c.markers_measured = measure_markers(spec, &mut g, &c.tracker_from_flange);
    }
    let board_probe = probe_board(spec, &truth, &mut g);
    Ok(Cell {
        spec: spec.clone(),
        seed,
        world_from_board: truth.world_from_board,
        flange_from_camera: truth.flange_from_camera,
        robot_nominal: truth.robot_nominal,
        robot_true: truth.robot_true,
        world_from_base: truth.world_from_base,
        reference_tracker_from_flange: reference,
        configurations,
        intrinsics,
        block_probe: Probed { points: block },
        flange_probe: Probed { points: flange },
        board_probe,
        reference_markers,
    })
}

/// The true board, hand-eye transform and robot, and where the robot stands: beside the block,
/// 480 mm off the board centre horizontally, its base 400 mm below the flange of a view straight
/// down from the configurations' mean distance.
fn draw_truth(spec: &CellSpec, g: &mut Gaussian, seed: u64) -> Result<Truth> {
    let noise = spec.noise;
    let square = spec.board.square()?;
    let board_centre = Vector3::new(
        (spec.board.cols as f64 - 1.0) * square / 2.0,
        (spec.board.rows as f64 - 1.0) * square / 2.0,
        0.0,
    );
    let placement = Se3::new(
        so3::axis_rotation(2, noise.board_placement_sigma_deg.to_radians() * g.normal()),
        Vector3::new(g.normal(), g.normal(), 0.0) * noise.board_placement_sigma_mm,
    );
    let world_from_board = spec.world_from_board_nominal * placement;
    let (max_rot, max_t) = spec.flange_from_camera_variation;
    let flange_from_camera = Se3::new(
        random_rotation(g, max_rot.to_radians()) * spec.flange_from_camera_nominal.rotation,
        spec.flange_from_camera_nominal.translation
            + Vector3::new(
                g.uniform(-max_t, max_t),
                g.uniform(-max_t, max_t),
                g.uniform(-max_t, max_t),
            ),
    );
    let robot_nominal =
        crate::robot::builtin(&spec.robot).ok_or_else(|| fail(seed, &format!("no built-in robot `{}`", spec.robot)))?;
    let robot_true = perturbed_robot(&robot_nominal, g, &noise);
    let (near, far) = spec.configuration_distance_mm;
    let world_from_camera_down = world_from_board
        * Se3::new(
            Rotation3::identity(),
            board_centre - Vector3::z() * ((near + far) / 2.0),
        );
    let f = (world_from_camera_down * flange_from_camera.inverse()).translation;
    let world_from_base = Se3::new(
        so3::axis_rotation(2, std::f64::consts::FRAC_PI_2),
        Vector3::new(f.x, f.y + 480.0, f.z - 400.0),
    );
    Ok(Truth {
        square,
        board_centre,
        world_from_board,
        flange_from_camera,
        robot_nominal,
        robot_true,
        world_from_base,
    })
}

/// A camera pose looking at the board centre (jittered) from `range`'s distance and tilt, at
/// `azimuth` (rad): `camera_from_board`.
fn view_pose(g: &mut Gaussian, board_centre: &Vector3<f64>, range: &ViewRange, azimuth: f64) -> Option<Se3> {
    let (dist, tilt, jitter) = (range.distance_mm, range.tilt_deg, range.jitter_mm);
    let d = g.uniform(dist.0, dist.1);
    let theta = g.uniform(tilt.0, tilt.1).to_radians();
    let dir = Vector3::new(theta.sin() * azimuth.cos(), theta.sin() * azimuth.sin(), -theta.cos());
    let target = board_centre + Vector3::new(g.uniform(-jitter, jitter), g.uniform(-jitter, jitter), 0.0);
    // The roll stays at least 5° away from the board's rows along the image rows: the
    // gradient-based corner refinement this simulator was first tuned with was biased on
    // edges within a degree or two of the pixel axes (0.045 px RMS against 0.02 px at other
    // rolls). The point-symmetry refinement that replaced it has not been re-measured there.
    let roll = (g.uniform(5.0, range.roll_max_deg) * if g.uniform(0.0, 1.0) < 0.5 { -1.0 } else { 1.0 }).to_radians();
    let board_from_camera = look_at(&(target + dir * d), &target, roll)?;
    let (min_off, max_off) = range.off_axis_deg;
    if max_off <= 0.0 {
        return Some(board_from_camera.inverse());
    }
    // Turn the camera about an axis across its line of sight: the aim point moves off-axis.
    let (phi, alpha) = (
        g.uniform(0.0, std::f64::consts::TAU),
        g.uniform(min_off, max_off).to_radians(),
    );
    let turn = so3::exp(&(Vector3::new(phi.cos(), phi.sin(), 0.0) * alpha));
    Some((board_from_camera * Se3::new(turn, Vector3::zeros())).inverse())
}

/// The configurations: azimuths evenly apart from a random phase, roll 5–12° either way, each
/// reachable by the true robot and labelled unambiguously.
fn draw_configurations(spec: &CellSpec, truth: &Truth, g: &mut Gaussian, seed: u64) -> Result<Vec<Configuration>> {
    let range = ViewRange {
        distance_mm: spec.configuration_distance_mm,
        tilt_deg: spec.configuration_tilt_deg,
        roll_max_deg: 12.0,
        jitter_mm: 15.0,
        off_axis_deg: (0.0, 0.0),
    };
    let phase = g.uniform(0.0, std::f64::consts::TAU);
    let mut configurations = Vec::new();
    for k in 0..spec.configurations {
        let name = format!("c{}", k + 1);
        let azimuth = |g: &mut Gaussian| {
            phase + k as f64 * std::f64::consts::TAU / spec.configurations as f64 + g.uniform(-0.3, 0.3)
        };
        let found = (0..200).find_map(|_| {
            let a = azimuth(g);
            draw_configuration(spec, truth, g, &range, a)
        });
        let mut c = found.ok_or_else(|| fail(seed, &format!("no reachable view for configuration {name}")))?;
        c.joints_read = c
            .joints
            .iter()
            .map(|q| q + spec.noise.joint_sigma_deg.to_radians() * g.normal())
            .collect();
        c.view.name = name.clone();
        c.name = name;
        configurations.push(c);
    }
    Ok(configurations)
}

/// One attempt at a configuration at `azimuth`: `None` when the board leaves the image, corner
/// (0, 0) is not clearly the one nearest the image's top-left (the labelling's choice among the
/// two a half turn exchanges), or the robot cannot reach the pose. Names and read joints are
/// filled in by the caller.
fn draw_configuration(
    spec: &CellSpec,
    truth: &Truth,
    g: &mut Gaussian,
    range: &ViewRange,
    azimuth: f64,
) -> Option<Configuration> {
    let camera_from_board = view_pose(g, &truth.board_centre, range, azimuth)?;
    let corners = project_board(&spec.camera, &spec.board, &camera_from_board, 12.0)?;
    let last = corners.len() - 1;
    if corners[0].x + corners[0].y > corners[last].x + corners[last].y - 100.0 {
        return None;
    }
    let world_from_flange = truth.world_from_board * camera_from_board.inverse() * truth.flange_from_camera.inverse();
    let base_from_flange = truth.world_from_base.inverse() * world_from_flange;
    let starts: Vec<Vec<f64>> = IK_STARTS.iter().map(|q| q.to_vec()).collect();
    let joints = inverse_kinematics(&truth.robot_true, &base_from_flange, &starts)?;
    Some(Configuration {
        view: View {
            name: String::new(),
            camera_from_board,
            corners,
        },
        name: String::new(),
        joints,
        joints_read: Vec::new(),
        base_from_flange,
        tracker_from_flange: spec.tracker_from_world * world_from_flange,
        markers_measured: Vec::new(),
    })
}

/// The intrinsics views: any azimuth, roll 5–25° either way, stronger tilts.
fn draw_intrinsics_views(spec: &CellSpec, truth: &Truth, g: &mut Gaussian, seed: u64) -> Result<Vec<View>> {
    let on_axis = ViewRange {
        distance_mm: spec.intrinsics_distance_mm,
        tilt_deg: spec.intrinsics_tilt_deg,
        roll_max_deg: 25.0,
        jitter_mm: 40.0,
        off_axis_deg: (0.0, 0.0),
    };
    let off_axis = ViewRange {
        off_axis_deg: spec.intrinsics_off_axis_deg,
        ..on_axis
    };
    let mut views = Vec::new();
    for k in 0..spec.intrinsics_views {
        let name = format!("view{:02}", k + 1);
        let range = if k % 2 == 1 { &off_axis } else { &on_axis };
        let found = (0..500).find_map(|_| {
            let azimuth = (k as f64 + g.uniform(0.0, 1.0)) * std::f64::consts::TAU / spec.intrinsics_views as f64;
            let camera_from_board = view_pose(g, &truth.board_centre, range, azimuth)?;
            let corners = project_board(&spec.camera, &spec.board, &camera_from_board, 12.0)?;
            Some(View {
                name: name.clone(),
                camera_from_board,
                corners,
            })
        });
        views.push(found.ok_or_else(|| fail(seed, &format!("no intrinsics view {name} fits the image")))?);
    }
    Ok(views)
}

/// The printed sheet on the top face (squares and a 20 mm border), as world `(x0, x1, y0, y1)`.
fn sheet_in_world(spec: &CellSpec, truth: &Truth) -> (f64, f64, f64, f64) {
    let s = truth.square;
    let e = s + 20.0;
    let far = Point3::new(
        spec.board.cols as f64 * s + 20.0,
        spec.board.rows as f64 * s + 20.0,
        0.0,
    );
    let a = truth.world_from_board.transform_point(&Point3::new(-e, -e, 0.0));
    let b = truth.world_from_board.transform_point(&far);
    (a.x.min(b.x), a.x.max(b.x), a.y.min(b.y), a.y.max(b.y))
}

/// The block's three faces probed (tracker frame, with the probe's noise), 15 mm from the
/// edges; the primary face's points avoid the printed sheet (the user probes the marble).
fn probe_block(spec: &CellSpec, truth: &Truth, g: &mut Gaussian) -> Vec<(String, Point3<f64>)> {
    let sigma = spec.noise.probed_point_sigma_mm();
    let tw = spec.tracker_from_world;
    let [lx, ly, lz] = spec.block_mm;
    let (bx0, bx1, by0, by1) = sheet_in_world(spec, truth);
    let edge = 15.0;
    let mut block = Vec::new();
    let mut k = 0;
    while k < spec.block_points[0] {
        let (x, y) = (g.uniform(-lx + edge, -edge), g.uniform(edge, ly - edge));
        if x > bx0 && x < bx1 && y > by0 && y < by1 {
            continue;
        }
        block.push((
            "primary".to_string(),
            tw.transform_point(&Point3::new(x, y, 0.0)) + g.vec3(sigma),
        ));
        k += 1;
    }
    for _ in 0..spec.block_points[1] {
        let p = Point3::new(0.0, g.uniform(edge, ly - edge), g.uniform(-lz + edge, -edge));
        block.push(("secondary".to_string(), tw.transform_point(&p) + g.vec3(sigma)));
    }
    for _ in 0..spec.block_points[2] {
        let p = Point3::new(g.uniform(-lx + edge, -edge), 0.0, g.uniform(-lz + edge, -edge));
        block.push(("tertiary".to_string(), tw.transform_point(&p) + g.vec3(sigma)));
    }
    block
}

/// The flange probed in the reference pose: the face's annulus (r 36–48 mm, away from the pin
/// hole), 300° of the cylinder (the camera bracket hides the rest), and the pin hole's wall.
fn probe_flange(spec: &CellSpec, reference: &Se3, g: &mut Gaussian) -> Vec<(String, Point3<f64>)> {
    let sigma = spec.noise.probed_point_sigma_mm();
    let mut flange = Vec::new();
    let pin = Vector3::new(42.0, 0.0, 0.0);
    let mut k = 0;
    while k < spec.flange_points[0] {
        let (r, t) = (g.uniform(36.0, 48.0), g.uniform(0.0, std::f64::consts::TAU));
        let p = Vector3::new(r * t.cos(), r * t.sin(), 0.0);
        if (p - pin).norm() < 5.0 {
            continue;
        }
        flange.push((
            "face".to_string(),
            reference.transform_point(&Point3::from(p)) + g.vec3(sigma),
        ));
        k += 1;
    }
    let start = g.uniform(0.0, std::f64::consts::TAU);
    for _ in 0..spec.flange_points[1] {
        let t = start + g.uniform(0.0, 300f64.to_radians());
        let p = Point3::new(50.0 * t.cos(), 50.0 * t.sin(), g.uniform(-15.0, -3.0));
        flange.push(("cylinder".to_string(), reference.transform_point(&p) + g.vec3(sigma)));
    }
    for i in 0..spec.flange_points[2] {
        let t = i as f64 / spec.flange_points[2] as f64 * std::f64::consts::TAU;
        let p = Point3::new(42.0 + 3.0 * t.cos(), 3.0 * t.sin(), g.uniform(-4.0, -1.0));
        flange.push(("pin".to_string(), reference.transform_point(&p) + g.vec3(sigma)));
    }
    flange
}

/// The tracker's measurement of the flange markers in a flange pose (with the marker noise).
fn measure_markers(spec: &CellSpec, g: &mut Gaussian, tracker_from_flange: &Se3) -> Vec<(String, Point3<f64>)> {
    let sigma = spec.noise.marker_point_sigma_mm();
    spec.markers_in_flange
        .iter()
        .map(|(id, m)| (id.clone(), tracker_from_flange.transform_point(m) + g.vec3(sigma)))
        .collect()
}

/// Eight board corners probed (tracker frame), with ids `i_j`.
fn probe_board(spec: &CellSpec, truth: &Truth, g: &mut Gaussian) -> Vec<(String, Point3<f64>)> {
    let sigma = spec.noise.probed_point_sigma_mm();
    let s = truth.square;
    let tb = spec.tracker_from_world * truth.world_from_board;
    let mut points = Vec::new();
    for (i, j) in [(0, 0), (7, 0), (0, 5), (7, 5), (3, 2), (4, 3), (1, 4), (6, 1)] {
        if i < spec.board.cols && j < spec.board.rows {
            let p = Point3::new(i as f64 * s, j as f64 * s, 0.0);
            points.push((format!("{i}_{j}"), tb.transform_point(&p) + g.vec3(sigma)));
        }
    }
    points
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ik_recovers_joints_of_a_reachable_pose() {
        let m = crate::robot::builtin("ur5e").unwrap();
        let q = [0.2, -1.1, 1.4, -1.8, -1.5, 0.3];
        let target = *m.forward(&q).unwrap().se3();
        let found = inverse_kinematics(&m, &target, &[vec![0.0, -1.2, 1.5, -1.9, -1.57, 0.0]]).unwrap();
        let reached = *m.forward(&found).unwrap().se3();
        assert!(so3::angle_between(&reached.rotation, &target.rotation) < 1e-11);
        assert!((reached.translation - target.translation).norm() < 1e-8);
    }

    #[test]
    fn a_cell_is_deterministic_and_consistent() {
        let spec = CellSpec::preset(Preset::Paper).unwrap();
        let a = build(&spec, 3).unwrap();
        let b = build(&spec, 3).unwrap();
        assert_eq!(a, b);
        assert_ne!(a, build(&spec, 4).unwrap());
        for c in &a.configurations {
            // The chain closes on the true values: eq. 3.
            let tb = c.tracker_from_flange * a.flange_from_camera * c.view.camera_from_board;
            let e = tb * a.tracker_from_board().inverse();
            assert!(so3::angle(&e.rotation) < 1e-12 && e.translation.norm() < 1e-9);
            // The real robot reaches it with the true joints.
            let fk = *a.robot_true.forward(&c.joints).unwrap().se3();
            let tf = a.spec.tracker_from_world * a.world_from_base * fk;
            assert!((tf.translation - c.tracker_from_flange.translation).norm() < 1e-8);
            // Distance about 780 mm.
            let d = c.view.camera_from_board.translation.norm();
            assert!(d > 700.0 && d < 850.0, "{d}");
        }
        assert_eq!(a.intrinsics.len(), 16);
        assert_eq!(a.block_probe.points.len(), 140);
    }
}
