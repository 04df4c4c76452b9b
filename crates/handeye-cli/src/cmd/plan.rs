//! `handeye plan`: the stations that make AX=XB most precise, before anything is measured; with
//! `--static`, the camera configurations that make the static method's mean most precise.

use std::path::PathBuf;

use handeye::board::BoardSpec;
use handeye::camera::read_camera_file;
use handeye::geometry::{Base, Camera, Flange, Se3, Target};
use handeye::io::LengthUnit;
use handeye::motion::Setup;
use handeye::plan::output::plan_files;
use handeye::plan::{
    Feasibility, Near, PlanCell, PlanNoise, PlanOptions, PlanOut, PlanSources, StaticNoise, StaticPlanOptions,
    StaticPlanOut, plan_document, static_plan_document, static_plan_files,
};
use handeye::robot::{load_model, read_joint_table};
use handeye::{Error, InputError};

use crate::inputs::{Context, Loaded, load_typed};
use crate::output;

#[derive(clap::Args)]
pub struct Args {
    /// A built-in robot (ur5e, ur10e, franka_panda, kuka_kr6_r900, abb_irb120, fanuc_lrmate200id) or a model file.
    #[arg(long, value_name = "NAME|FILE")]
    robot: String,
    /// Where the camera is: eye_in_hand (on the flange) or eye_to_hand (fixed, the board on the flange).
    #[arg(long, value_name = "SETUP")]
    setup: Setup,
    /// Eye-in-hand: a rough flange_from_camera. FILE or FILE#name.
    #[arg(long, value_name = "FILE")]
    flange_from_camera: Option<String>,
    /// Eye-in-hand: a rough base_from_target (the board in the robot's base). FILE or FILE#name.
    #[arg(long, value_name = "FILE")]
    base_from_target: Option<String>,
    /// Eye-to-hand: a rough base_from_camera. FILE or FILE#name.
    #[arg(long, value_name = "FILE")]
    base_from_camera: Option<String>,
    /// Eye-to-hand: a rough flange_from_target (the board on the flange). FILE or FILE#name.
    #[arg(long, value_name = "FILE")]
    flange_from_target: Option<String>,
    /// The camera (with its image size): OpenCV YAML, ROS camera_info YAML, JSON or ViSP XML.
    #[arg(long, value_name = "CAMERA_FILE")]
    camera: PathBuf,
    /// The board: chessboard:COLSxROWS:SQUARE or charuco:COLSxROWS:SQUARE:MARKER:DICT.
    #[arg(long, value_name = "SPEC")]
    board: BoardSpec,
    /// Stations to plan (at least 3). With --static: the number of camera configurations
    /// (default: as many as lower the predicted σ by --min-gain each).
    #[arg(long, value_name = "N", required_unless_present = "static_method")]
    stations: Option<usize>,
    /// Plan the static method instead of AX=XB (eye_in_hand only): the camera configurations
    /// (how many, which views of the board) that minimise the predicted σ of the mean
    /// flange_from_camera, given the tracker's and the camera's errors.
    #[arg(long = "static")]
    static_method: bool,
    /// With --static and without --stations: the smallest relative decrease of the σ one more
    /// configuration must bring to be added.
    #[arg(long, value_name = "FRACTION", default_value_t = 0.05, requires = "static_method")]
    min_gain: f64,
    /// With --static and without --stations: the most configurations.
    #[arg(long, value_name = "N", default_value_t = 30, requires = "static_method")]
    max_configurations: usize,
    /// The seed of the candidates and of the random plans compared with.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Feasible candidates to choose from (drawn views; not with --from).
    #[arg(long, value_name = "M", default_value_t = 1000)]
    candidates: usize,
    /// Choose from the rows of this joint table instead of drawn views (the joints.csv format:
    /// an id, then the joints in degrees); its infeasible rows are reported by id.
    #[arg(long, value_name = "JOINTS_FILE")]
    from: Option<PathBuf>,
    /// A start configuration, joints in degrees (J1,J2,…): every station stays within
    /// --max-joint-distance of it on every joint.
    #[arg(long, value_name = "JOINTS", value_delimiter = ',', allow_hyphen_values = true)]
    near: Option<Vec<f64>>,
    /// With --near: the largest difference of any joint from the start, degrees.
    #[arg(long, value_name = "DEG", default_value_t = 45.0, requires = "near")]
    max_joint_distance: f64,
    /// Random feasible plans of the same size to compare with.
    #[arg(long, value_name = "K", default_value_t = 50)]
    random_plans: usize,
    /// σ of each corner coordinate, px [default: 0.1; with --static 0.008, the rendered paper
    /// cell's].
    #[arg(long, value_name = "PX")]
    corner_sigma: Option<f64>,
    /// σ of each joint reading, degrees (not with --static: the static method does not use the
    /// joints).
    #[arg(long, value_name = "DEG", default_value_t = 0.002, conflicts_with = "static_method")]
    joint_sigma: f64,
    /// With --static: σ per coordinate of a marker centre measured by the tracker, mm [default:
    /// 0.0425, a 0.02 mm marker and a tracker of 0.065 mm volumetric RMS].
    #[arg(long, value_name = "MM", requires = "static_method")]
    marker_sigma: Option<f64>,
    /// With --static: σ per coordinate of a point probed on the block or the flange, mm
    /// [default: 0.0625, a 0.05 mm probe and the tracker].
    #[arg(long, value_name = "MM", requires = "static_method")]
    probe_sigma: Option<f64>,
    /// With --static: σ of the board's placement on the block along its x and y axes, mm
    /// [default: 0.03].
    #[arg(long, value_name = "MM", requires = "static_method")]
    placement_sigma_mm: Option<f64>,
    /// With --static: σ of the board's rotation about its normal on the block, degrees
    /// [default: 0.005].
    #[arg(long, value_name = "DEG", requires = "static_method")]
    placement_sigma_deg: Option<f64>,
    /// Largest tilt of the board to the line of sight, degrees.
    #[arg(long, value_name = "DEG", default_value_t = 60.0)]
    max_tilt: f64,
    /// Distance of the board from the image edges, px.
    #[arg(long, value_name = "PX", default_value_t = 12.0)]
    margin: f64,
    /// Camera–board distance range MIN,MAX in mm (default: 100 mm to a 10 px square).
    #[arg(long, value_name = "MIN,MAX", value_delimiter = ',')]
    distance: Option<Vec<f64>>,
    /// Rotation tolerance of X that scales the criterion, degrees.
    #[arg(long, value_name = "DEG", default_value_t = 0.1)]
    tolerance_deg: f64,
    /// Translation tolerance of X that scales the criterion, mm.
    #[arg(long, value_name = "MM", default_value_t = 1.0)]
    tolerance_mm: f64,
    /// Length unit of the output.
    #[arg(long, value_name = "mm|m", default_value = "mm")]
    units: LengthUnit,
    /// Write plan.json, pairs.json (a pose-pairs skeleton with the joints) and joints.csv here;
    /// with --static, static_plan.json and joints.csv.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print the plan as JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// X and Y of the setup (and where they came from), refusing the other setup's flags.
fn setup_transforms(args: &Args, ctx: &Context) -> Result<((Se3, Se3), Vec<Loaded>), Error> {
    let (mine, theirs) = match args.setup {
        Setup::EyeInHand => (
            [
                (&args.flange_from_camera, "--flange-from-camera"),
                (&args.base_from_target, "--base-from-target"),
            ],
            [
                (&args.base_from_camera, "--base-from-camera"),
                (&args.flange_from_target, "--flange-from-target"),
            ],
        ),
        Setup::EyeToHand => (
            [
                (&args.base_from_camera, "--base-from-camera"),
                (&args.flange_from_target, "--flange-from-target"),
            ],
            [
                (&args.flange_from_camera, "--flange-from-camera"),
                (&args.base_from_target, "--base-from-target"),
            ],
        ),
    };
    if let Some((_, flag)) = theirs.iter().find(|(v, _)| v.is_some()) {
        return Err(InputError::new(format!("{flag} is not used with --setup {}", args.setup.name()))
            .item(*flag)
            .help("eye_in_hand takes --flange-from-camera and --base-from-target; eye_to_hand --base-from-camera and --flange-from-target")
            .into());
    }
    let [(x, fx), (y, fy)] = mine;
    let need = |v: &Option<String>, flag: &str| -> Result<String, Error> {
        v.clone().ok_or_else(|| {
            InputError::new(format!("{flag} is needed for --setup {}", args.setup.name()))
                .item(flag)
                .into()
        })
    };
    let (x, y) = (need(x, fx)?, need(y, fy)?);
    let ((x, lx), (y, ly)) = match args.setup {
        Setup::EyeInHand => {
            let (x, lx) = load_typed::<Flange, Camera>(&x, ctx)?;
            let (y, ly) = load_typed::<Base, Target>(&y, ctx)?;
            ((*x.se3(), lx), (*y.se3(), ly))
        }
        Setup::EyeToHand => {
            let (x, lx) = load_typed::<Base, Camera>(&x, ctx)?;
            let (y, ly) = load_typed::<Flange, Target>(&y, ctx)?;
            ((*x.se3(), lx), (*y.se3(), ly))
        }
    };
    Ok(((x, y), vec![lx, ly]))
}

/// A joint table's rows: ids and joints (rad).
type JointRows = Vec<(String, Vec<f64>)>;

/// The candidates' source and limits, shared by both plans.
fn candidates(args: &Args) -> Result<(Option<JointRows>, Feasibility), Error> {
    let distance_mm = match args.distance.as_deref() {
        None => None,
        Some([lo, hi]) => Some((*lo, *hi)),
        Some(_) => return Err(InputError::new("give two distances, MIN,MAX").item("--distance").into()),
    };
    let from = match &args.from {
        None => None,
        Some(path) => Some(read_joint_table(path, true).map_err(|e| Error::from(e.item("--from")))?),
    };
    let near = args.near.as_ref().map(|q| Near {
        joints: q.iter().map(|v| v.to_radians()).collect(),
        max_distance: args.max_joint_distance.to_radians(),
    });
    let feasibility = Feasibility {
        margin_px: args.margin,
        max_tilt_deg: args.max_tilt,
        distance_mm,
        near,
        ..Feasibility::default()
    };
    Ok((from, feasibility))
}

fn options(args: &Args) -> Result<PlanOptions, Error> {
    let (from, feasibility) = candidates(args)?;
    Ok(PlanOptions {
        // clap requires --stations without --static.
        stations: args.stations.unwrap_or_default(),
        seed: args.seed,
        candidates: args.candidates,
        from,
        random_plans: args.random_plans,
        feasibility,
        noise: PlanNoise {
            corner_sigma_px: args.corner_sigma.unwrap_or(0.1),
            joint_sigma_deg: args.joint_sigma,
        },
        tolerance_deg: args.tolerance_deg,
        tolerance_mm: args.tolerance_mm,
    })
}

fn static_options(args: &Args) -> Result<StaticPlanOptions, Error> {
    let (from, feasibility) = candidates(args)?;
    let d = StaticNoise::default();
    Ok(StaticPlanOptions {
        configurations: args.stations,
        min_gain: args.min_gain,
        max_configurations: args.max_configurations,
        seed: args.seed,
        candidates: args.candidates,
        from,
        random_plans: args.random_plans,
        feasibility,
        noise: StaticNoise {
            corner_sigma_px: args.corner_sigma.unwrap_or(d.corner_sigma_px),
            marker_sigma_mm: args.marker_sigma.unwrap_or(d.marker_sigma_mm),
            probe_sigma_mm: args.probe_sigma.unwrap_or(d.probe_sigma_mm),
            board_placement_sigma_mm: args.placement_sigma_mm.unwrap_or(d.board_placement_sigma_mm),
            board_placement_sigma_deg: args.placement_sigma_deg.unwrap_or(d.board_placement_sigma_deg),
        },
        tolerance_deg: args.tolerance_deg,
        tolerance_mm: args.tolerance_mm,
    })
}

pub fn run(args: &Args, ctx: &Context) -> Result<(), Error> {
    if args.static_method && args.setup != Setup::EyeInHand {
        return Err(InputError::new(format!(
            "--static plans the static method, whose camera is on the flange; --setup {} is not planned by it",
            args.setup.name()
        ))
        .item("--setup")
        .help("use --setup eye_in_hand with --static, or plan AX=XB stations for eye_to_hand without --static")
        .into());
    }
    let robot = load_model(&args.robot, None)?;
    let ((hand_eye, target), loaded) = setup_transforms(args, ctx)?;
    let camera = read_camera_file(&args.camera)?.camera;
    let cell = PlanCell {
        setup: args.setup,
        robot,
        camera,
        board: args.board,
        hand_eye,
        target,
    };
    let sources = PlanSources {
        robot: &args.robot,
        camera: &args.camera,
    };
    let mut inputs: Vec<&std::path::Path> = loaded.iter().map(|l| l.path.as_path()).collect();
    inputs.push(&args.camera);
    if let Some(p) = &args.from {
        inputs.push(p);
    }
    if args.static_method {
        let out = static_plan_document(&cell, &static_options(args)?, &sources, args.units).map_err(map_fields)?;
        if let Some(dir) = &args.out {
            static_plan_files(dir, &out, &inputs)?;
        }
        if args.json {
            print!("{}", output::json_of(&out));
        } else {
            print!("{}", static_text(&out));
        }
        return Ok(());
    }
    let out = plan_document(&cell, &options(args)?, &sources, args.units).map_err(map_fields)?;
    if let Some(dir) = &args.out {
        plan_files(dir, &out, &args.robot, &inputs)?;
    }
    if args.json {
        print!("{}", output::json_of(&out));
    } else {
        print!("{}", text(&out));
    }
    Ok(())
}

/// The library's option fields as the command's flags.
fn map_fields(e: Error) -> Error {
    let Error::Input(mut i) = e else { return e };
    let flags = [
        ("stations", "--stations"),
        ("configurations", "--stations"),
        ("max_configurations", "--max-configurations"),
        ("min_gain", "--min-gain"),
        ("setup", "--setup"),
        ("noise.marker_sigma_mm", "--marker-sigma"),
        ("noise.probe_sigma_mm", "--probe-sigma"),
        ("noise.board_placement_sigma_mm", "--placement-sigma-mm"),
        ("noise.board_placement_sigma_deg", "--placement-sigma-deg"),
        ("candidates", "--candidates"),
        ("noise.corner_sigma_px", "--corner-sigma"),
        ("noise.joint_sigma_deg", "--joint-sigma"),
        ("tolerance_deg", "--tolerance-deg"),
        ("tolerance_mm", "--tolerance-mm"),
        ("feasibility.margin_px", "--margin"),
        ("feasibility.max_tilt_deg", "--max-tilt"),
        ("feasibility.distance_mm", "--distance"),
        ("feasibility.near", "--near"),
        ("feasibility.near.max_distance", "--max-joint-distance"),
        ("from", "--from"),
        ("camera", "--camera"),
    ];
    if let Some((_, flag)) = flags.iter().find(|(f, _)| i.item.as_deref() == Some(*f)) {
        i.item = Some(flag.to_string());
    }
    Error::Input(i)
}

fn text(out: &PlanOut) -> String {
    let u = out.units.name();
    let c = &out.candidates;
    let tried = if c.source == "joint table" {
        "joint table rows"
    } else {
        "views drawn"
    };
    let mut s = format!(
        "{} stations for {} ({}), from {} feasible candidates ({} {tried})\n",
        out.stations.len(),
        out.robot,
        out.setup,
        c.feasible,
        c.tried
    );
    if !c.refused_rows.is_empty() {
        let rows: Vec<String> = c
            .refused_rows
            .iter()
            .map(|r| format!("{} ({})", r.id, r.reason))
            .collect();
        s.push_str(&format!("{} rows refused: {}\n", rows.len(), rows.join(", ")));
    }
    s.push_str("id    joints (deg)                                          distance  tilt\n");
    for st in &out.stations {
        let joints: Vec<String> = st.joints.iter().map(|q| format!("{q:8.2}")).collect();
        s.push_str(&format!(
            "{:<5} {}  {:7.1} {u}  {:4.1}°\n",
            st.id,
            joints.join(""),
            st.distance,
            st.tilt_deg
        ));
    }
    let p = &out.predicted_sigma;
    let r = &out.random_plans;
    s.push_str(&format!(
        "predicted σ of X: {:.4}° and {:.4} {u} (per axis {:.4}, {:.4}, {:.4}° and {:.4}, {:.4}, {:.4} {u})\n",
        p.rotation_total_deg,
        p.translation_total,
        p.rotation_deg[0],
        p.rotation_deg[1],
        p.rotation_deg[2],
        p.translation[0],
        p.translation[1],
        p.translation[2]
    ));
    s.push_str(&format!(
        "{} random feasible plans of the same size: median σ {:.4}° and {:.4} {u}; the plan is better than {} and {} of them\n",
        r.plans, r.median_rotation_total_deg, r.median_translation_total, r.worse_in_rotation, r.worse_in_translation
    ));
    s
}

/// One σ as text: total rotation and translation, then per axis.
fn sigma_text(p: &handeye::plan::output::SigmaOut, u: &str) -> String {
    format!(
        "{:.4}° and {:.4} {u} (per axis {:.4}, {:.4}, {:.4}° and {:.4}, {:.4}, {:.4} {u})",
        p.rotation_total_deg,
        p.translation_total,
        p.rotation_deg[0],
        p.rotation_deg[1],
        p.rotation_deg[2],
        p.translation[0],
        p.translation[1],
        p.translation[2]
    )
}

fn static_text(out: &StaticPlanOut) -> String {
    let u = out.units.name();
    let c = &out.candidates;
    let tried = if c.source == "joint table" {
        "joint table rows"
    } else {
        "views drawn"
    };
    let mut s = format!(
        "{} camera configurations for the static method on {} (eye_in_hand), from {} feasible candidates ({} {tried}); {}\n",
        out.configurations.len(),
        out.robot,
        c.feasible,
        c.tried,
        out.stopped
    );
    if !c.refused_rows.is_empty() {
        let rows: Vec<String> = c
            .refused_rows
            .iter()
            .map(|r| format!("{} ({})", r.id, r.reason))
            .collect();
        s.push_str(&format!("{} rows refused: {}\n", rows.len(), rows.join(", ")));
    }
    let n = out.configurations.first().map_or(0, |k| k.joints.len());
    s.push_str(&format!(
        "{:<5} {:<w$}  base_from_flange: translation ({u}), rotvec (deg)          distance  tilt\n",
        "id",
        "joints (deg)",
        w = 8 * n
    ));
    for k in &out.configurations {
        let joints: Vec<String> = k.joints.iter().map(|q| format!("{q:8.2}")).collect();
        let t = &k.base_from_flange.translation;
        let r = k.base_from_flange.rotvec.map(f64::to_degrees);
        s.push_str(&format!(
            "{:<5} {}  {:8.1} {:8.1} {:8.1}  {:7.2} {:7.2} {:7.2}  {:7.1} {u}  {:4.1}°\n",
            k.id,
            joints.join(""),
            t[0],
            t[1],
            t[2],
            r[0],
            r[1],
            r[2],
            k.distance,
            k.tilt_deg
        ));
    }
    s.push_str(&format!(
        "predicted σ of the mean flange_from_camera: {}\n",
        sigma_text(&out.predicted_sigma, u)
    ));
    s.push_str(&format!(
        "of which the floor, the errors every configuration shares (world frame, board placement, flange frame, \
         reference markers), which more configurations do not average out: {}\n",
        sigma_text(&out.shared_floor, u)
    ));
    let steps: Vec<String> = out
        .steps
        .iter()
        .map(|k| {
            format!(
                "{}: {:.4}°, {:.4} {u}",
                k.configurations, k.sigma.rotation_total_deg, k.sigma.translation_total
            )
        })
        .collect();
    s.push_str(&format!("σ after each configuration chosen: {}\n", steps.join("; ")));
    let r = &out.random_plans;
    s.push_str(&format!(
        "{} random feasible sets of {}: median σ {:.4}° and {:.4} {u}; the plan is better than {} and {} of them\n",
        r.plans,
        out.configurations.len(),
        r.median_rotation_total_deg,
        r.median_translation_total,
        r.worse_in_rotation,
        r.worse_in_translation
    ));
    if !out.inputs.noise.omitted.is_empty() {
        s.push_str(&format!("taken as exact: {}\n", out.inputs.noise.omitted.join("; ")));
    }
    s
}
