//! From the file as written ([`super::raw`]) to a [`Project`]: the required tables and keys, the
//! choices (one of two alternatives), the values' ranges and units, and the names that must
//! match (the joint table's lines and the configurations). Every error names the project file,
//! the field and, where the value is there, its line.

use toml::Spanned;

use crate::board::BoardSpec;
use crate::camera::crossval::CrossValidationOptions;
use crate::camera::{CalibrationOptions, DistortionModel, parse_fixed};
use crate::error::InputError;
use crate::geometry::MeanMethod;
use crate::io::LengthUnit;
use crate::robot::KinematicAccuracy;

use super::locate::Ctx;
use super::raw::{
    RawBoardInWorld, RawCamera, RawConfiguration, RawFlange, RawProbe, RawProject, RawRobot, RawWorld, Text,
};
use super::{
    BoardSource, CameraSource, ConfigurationSpec, FileRef, FlangePose, FlangeSource, JointTable, Project, RobotPose,
    RobotSpec, WorldSource,
};

type Result<T> = std::result::Result<T, InputError>;

/// The validated project.
pub(super) fn project(raw: &RawProject, cx: &Ctx) -> Result<Project> {
    version(cx, raw)?;
    let name = raw.name.as_ref().map(|n| n.get_ref().clone());
    let units = match &raw.units {
        Some(u) => u
            .get_ref()
            .parse::<LengthUnit>()
            .map_err(|e| cx.relocate(e, "units", Some(u.span())))?,
        None => LengthUnit::Millimetre,
    };
    let board = board(cx, raw)?;
    let camera = camera(cx, section(cx, &raw.camera, "camera")?)?;
    let world = world(cx, section(cx, &raw.world, "world")?)?;
    let (board_in_world, board_placement_sigma) =
        board_in_world(cx, section(cx, &raw.board_in_world, "board_in_world")?, units)?;
    let flange = match &raw.flange {
        Some(f) => flange(cx, f)?,
        None => FlangeSource::None,
    };
    let (probe_sigma, marker_sigma, probe_tip_radius) = match &raw.probe {
        Some(p) => probe(cx, p.get_ref(), units)?,
        None => (None, None, 0.0),
    };
    let mean = mean(cx, raw)?;
    let detections = detections(cx, raw)?;
    let (robot, joints) = match &raw.robot {
        Some(r) => robot(cx, r)?,
        None => (None, Joints::default()),
    };
    let configurations = configurations(cx, raw, &flange, robot.is_some(), &joints)?;
    check_joint_table(&joints.table, &configurations)?;
    Ok(Project {
        path: cx.path.to_path_buf(),
        dir: cx.dir.clone(),
        name,
        units,
        board,
        camera,
        world,
        board_in_world,
        flange,
        board_placement_sigma,
        probe_sigma,
        marker_sigma,
        probe_tip_radius,
        mean,
        robot,
        configurations,
        detections,
    })
}

/// A required table.
fn section<'r, T>(cx: &Ctx, v: &'r Option<Spanned<T>>, key: &str) -> Result<&'r Spanned<T>> {
    v.as_ref()
        .ok_or_else(|| cx.err(key, None, format!("missing the [{key}] table")))
}

/// `version`: absent or 1.
fn version(cx: &Ctx, raw: &RawProject) -> Result<()> {
    match cx.number(&raw.version, "version")? {
        Some(v) if v != 1.0 => Err(cx
            .err(
                "version",
                raw.version.as_ref().map(Spanned::span),
                format!("project format version {v} is not known"),
            )
            .help("this handeye reads version 1")),
        _ => Ok(()),
    }
}

/// `[board] spec`: a board spec with a square size.
fn board(cx: &Ctx, raw: &RawProject) -> Result<BoardSpec> {
    let b = section(cx, &raw.board, "board")?;
    let spec = b.get_ref().spec.as_ref().ok_or_else(|| {
        cx.err("board.spec", Some(b.span()), "missing `spec`")
            .help("e.g. spec = \"chessboard:8x6:30mm\"")
    })?;
    let at = Some(spec.span());
    let board: BoardSpec = spec
        .get_ref()
        .parse()
        .map_err(|e| cx.relocate(e, "board.spec", at.clone()))?;
    board.square().map_err(|e| cx.relocate(e, "board.spec", at))?;
    Ok(board)
}

/// `[camera]`: images to calibrate from, or a camera file.
fn camera(cx: &Ctx, c: &Spanned<RawCamera>) -> Result<CameraSource> {
    let raw = c.get_ref();
    match (&raw.images, cx.file(&raw.file, "camera.file")?) {
        (Some(_), Some(_)) => Err(cx
            .err("camera", Some(c.span()), "both `images` and `file` are given")
            .help("give one of them")),
        (None, Some(f)) => match &raw.cross_validate {
            Some(v) => Err(cx
                .err(
                    "camera.cross_validate",
                    Some(v.span()),
                    "cross-validation needs the intrinsics images, but the camera is read from a file",
                )
                .help("remove `cross_validate`, or calibrate from images (images = [\"…\"])")),
            None => Ok(CameraSource::File(f)),
        },
        (Some(list), None) => Ok(CameraSource::Images {
            images: images(cx, list.get_ref())?,
            options: calibration_options(cx, raw)?,
            cross_validate: cross_validate(cx, &raw.cross_validate)?,
        }),
        (None, None) => Err(cx
            .err("camera", Some(c.span()), "neither `images` nor `file` is given")
            .help("list the intrinsics images (images = [\"…\"]) or give a camera file (file = \"camera.yaml\")")),
    }
}

/// `[camera] images`: each once.
fn images(cx: &Ctx, list: &[Text]) -> Result<Vec<FileRef>> {
    let mut images: Vec<FileRef> = Vec::new();
    for (i, item) in list.iter().enumerate() {
        let f = cx.file_ref(item, &format!("camera.images[{i}]"))?;
        if images.iter().any(|g| g.path == f.path) {
            return Err(cx
                .err(
                    &f.field,
                    Some(item.span()),
                    format!("`{}` is listed twice", item.get_ref()),
                )
                .help("give each image once"));
        }
        images.push(f);
    }
    Ok(images)
}

/// `[camera] distortion` and `fix`. `none` is the standard model with every distortion
/// parameter held at 0.
fn calibration_options(cx: &Ctx, raw: &RawCamera) -> Result<CalibrationOptions> {
    let model = match &raw.distortion {
        None => DistortionModel::Standard,
        Some(d) => DistortionModel::from_name(d.get_ref()).ok_or_else(|| {
            cx.err(
                "camera.distortion",
                Some(d.span()),
                format!("unknown distortion model `{}`", d.get_ref()),
            )
            .help("write standard, rational, thin_prism, tilted, fisheye or none")
        })?,
    };
    let mut fixed = match &raw.fix {
        None => Vec::new(),
        Some(list) => {
            let names: Vec<&str> = list.get_ref().iter().map(|s| s.get_ref().as_str()).collect();
            parse_fixed(&names.join(",")).map_err(|e| cx.relocate(e, "camera.fix", Some(list.span())))?
        }
    };
    if model == DistortionModel::None {
        for k in crate::camera::calibrate::PARAMETER_NAMES[4..].iter() {
            if !fixed.iter().any(|f| f == k) {
                fixed.push(k.to_string());
            }
        }
    }
    Ok(CalibrationOptions {
        model: if model == DistortionModel::None {
            DistortionModel::Standard
        } else {
            model
        },
        fixed,
        ..CalibrationOptions::default()
    })
}

/// The most halvings `[camera] cross_validate` may ask for.
pub(super) const MAX_HALVINGS: i64 = 1000;

/// `[camera] cross_validate`: a number of halvings from 1 to [`MAX_HALVINGS`], `true` (the
/// default number, 10) or `false` (none, as when absent).
fn cross_validate(cx: &Ctx, v: &Option<Spanned<toml::Value>>) -> Result<Option<usize>> {
    let Some(v) = v else { return Ok(None) };
    match v.get_ref() {
        toml::Value::Boolean(false) => Ok(None),
        toml::Value::Boolean(true) => Ok(Some(CrossValidationOptions::default().halvings)),
        toml::Value::Integer(n) if (1..=MAX_HALVINGS).contains(n) => Ok(Some(*n as usize)),
        other => Err(cx
            .err(
                "camera.cross_validate",
                Some(v.span()),
                format!("expected a number of halvings from 1 to {MAX_HALVINGS}, or true or false, found {other}"),
            )
            .help("e.g. cross_validate = 10 (10 random halvings of the intrinsics images)")),
    }
}

/// `[world]`: three probed faces, or `tracker_from_world`.
fn world(cx: &Ctx, w: &Spanned<RawWorld>) -> Result<WorldSource> {
    let raw = w.get_ref();
    match cx.file(&raw.tracker_from_world, "world.tracker_from_world")? {
        Some(f) => {
            if raw.primary.is_some() || raw.secondary.is_some() || raw.tertiary.is_some() {
                return Err(cx
                    .err(
                        "world",
                        Some(w.span()),
                        "both probed faces and `tracker_from_world` are given",
                    )
                    .help("give one of them"));
            }
            Ok(WorldSource::Given(f))
        }
        None => Ok(WorldSource::Probed {
            primary: cx.required_file(&raw.primary, "world.primary", w.span())?,
            secondary: cx.required_file(&raw.secondary, "world.secondary", w.span())?,
            tertiary: cx.required_file(&raw.tertiary, "world.tertiary", w.span())?,
        }),
    }
}

/// The board's placement σ: rotation (rad) and translation (mm).
type PlacementSigma = ([f64; 3], [f64; 3]);

/// `[board_in_world]`: `world_from_board` (with an optional placement σ) or probed points.
fn board_in_world(
    cx: &Ctx,
    bw: &Spanned<RawBoardInWorld>,
    units: LengthUnit,
) -> Result<(BoardSource, Option<PlacementSigma>)> {
    let raw = bw.get_ref();
    let placement = (
        sigma_triple(cx, &raw.placement_sigma_deg, "placement_sigma_deg", 1f64.to_radians())?,
        sigma_triple(cx, &raw.placement_sigma_mm, "placement_sigma_mm", units.in_mm())?,
    );
    let sigma = match placement {
        (None, None) => None,
        (r, t) => Some((r.unwrap_or([0.0; 3]), t.unwrap_or([0.0; 3]))),
    };
    let span = Some(bw.span());
    if sigma.is_some() && raw.probed.is_some() {
        return Err(cx
            .err(
                "board_in_world",
                span,
                "a placement σ is given with probed board points",
            )
            .help("the placement σ is that of a given world_from_board; probed points have their own"));
    }
    let source = match (
        cx.file(&raw.world_from_board, "board_in_world.world_from_board")?,
        cx.file(&raw.probed, "board_in_world.probed")?,
    ) {
        (Some(f), None) => BoardSource::Given(f),
        (None, Some(f)) => BoardSource::Probed(f),
        (Some(_), Some(_)) => {
            return Err(cx
                .err("board_in_world", span, "both `world_from_board` and `probed` are given")
                .help("give one of them"));
        }
        (None, None) => {
            return Err(cx
                .err(
                    "board_in_world",
                    span,
                    "neither `world_from_board` nor `probed` is given",
                )
                .help("give the board's measured pose on the block, or probed board corners (ids i_j)"));
        }
    };
    Ok((source, sigma))
}

/// The largest placement σ accepted: 1000 mm along an axis, 180° about one (beyond them the
/// board's pose is not known at all, and the covariance would overflow).
pub const MAX_PLACEMENT_SIGMA: (f64, f64) = (1000.0, 180.0);

/// A placement σ: one number ≥ 0 for all three axes, or three; times `scale` (to mm or rad).
/// Values above [`MAX_PLACEMENT_SIGMA`] (mm for `placement_sigma_mm` in the project's units,
/// degrees for `placement_sigma_deg`) are refused.
fn sigma_triple(cx: &Ctx, v: &Option<Spanned<toml::Value>>, key: &str, scale: f64) -> Result<Option<[f64; 3]>> {
    let Some(v) = v else { return Ok(None) };
    let number = |x: &toml::Value| x.as_float().or_else(|| x.as_integer().map(|i| i as f64));
    let triple = match v.get_ref() {
        toml::Value::Array(a) if a.len() == 3 => {
            let v: Option<Vec<f64>> = a.iter().map(number).collect();
            v.map(|v| [v[0], v[1], v[2]])
        }
        x => number(x).map(|x| [x; 3]),
    };
    match triple {
        Some(t) if t.iter().all(|x| x.is_finite() && *x >= 0.0) => {
            let (limit, unit) = if key.ends_with("_deg") {
                (MAX_PLACEMENT_SIGMA.1, "°")
            } else {
                (MAX_PLACEMENT_SIGMA.0, " mm")
            };
            let t = t.map(|x| x * scale);
            let shown = if key.ends_with("_deg") {
                t.map(f64::to_degrees)
            } else {
                t
            };
            if shown.iter().any(|x| *x > limit) {
                return Err(cx
                    .err(
                        &format!("board_in_world.{key}"),
                        Some(v.span()),
                        format!("a placement σ above {limit}{unit} is not a placement uncertainty"),
                    )
                    .help(
                        "give the σ of where the board lies on the block, e.g. placement_sigma_mm = [0.03, 0.03, 0.0]",
                    ));
            }
            Ok(Some(t))
        }
        _ => Err(cx
            .err(
                &format!("board_in_world.{key}"),
                Some(v.span()),
                "expected a σ ≥ 0, or three (about / along the board's x, y, z)",
            )
            .help("e.g. placement_sigma_mm = [0.03, 0.03, 0.0]")),
    }
}

/// `[flange]`: the markers in the flange frame, or the four probed files.
fn flange(cx: &Ctx, f: &Spanned<RawFlange>) -> Result<FlangeSource> {
    let raw = f.get_ref();
    let span = f.span();
    match cx.file(&raw.markers_in_flange, "flange.markers_in_flange")? {
        Some(m) => {
            if raw.face.is_some() || raw.cylinder.is_some() || raw.x_ref.is_some() || raw.markers.is_some() {
                return Err(cx
                    .err(
                        "flange",
                        Some(span),
                        "both probed flange points and `markers_in_flange` are given",
                    )
                    .help("give one of them"));
            }
            Ok(FlangeSource::MarkersInFlange(m))
        }
        None => Ok(FlangeSource::Probed {
            face: cx.required_file(&raw.face, "flange.face", span.clone())?,
            cylinder: cx.required_file(&raw.cylinder, "flange.cylinder", span.clone())?,
            x_ref: cx.required_file(&raw.x_ref, "flange.x_ref", span.clone())?,
            markers: cx.required_file(&raw.markers, "flange.markers", span)?,
        }),
    }
}

/// `[probe]`: σ of a probed point and of a marker (> 0), and the tip radius, all in mm.
fn probe(cx: &Ctx, p: &RawProbe, units: LengthUnit) -> Result<(Option<f64>, Option<f64>, f64)> {
    let mut tip_radius = 0.0;
    if let Some(r) = cx.number(&p.tip_radius, "probe.tip_radius")? {
        let r = r * units.in_mm();
        let span = p.tip_radius.as_ref().map(Spanned::span);
        crate::measure::fit::check_tip_radius(r).map_err(|e| match e {
            crate::Error::Input(i) => cx.relocate(i, "probe.tip_radius", span.clone()),
            other => cx.err("probe.tip_radius", span.clone(), other.to_string()),
        })?;
        tip_radius = r;
    }
    let positive = |v: &Option<Spanned<f64>>, key: &str| -> Result<Option<f64>> {
        let field = format!("probe.{key}");
        match cx.number(v, &field)? {
            Some(s) if s <= 0.0 => Err(cx.err(
                &field,
                v.as_ref().map(Spanned::span),
                format!("σ must be positive, got {s}"),
            )),
            s => Ok(s.map(|s| s * units.in_mm())),
        }
    };
    Ok((
        positive(&p.sigma, "sigma")?,
        positive(&p.marker_sigma, "marker_sigma")?,
        tip_radius,
    ))
}

/// `[static] mean` (chordal unless given).
fn mean(cx: &Ctx, raw: &RawProject) -> Result<MeanMethod> {
    match raw.static_.as_ref().and_then(|s| s.get_ref().mean.as_ref()) {
        None => Ok(MeanMethod::Chordal),
        Some(m) => m
            .get_ref()
            .parse()
            .map_err(|e| cx.relocate(e, "static.mean", Some(m.span()))),
    }
}

/// `[detections] file`, required in the table.
fn detections(cx: &Ctx, raw: &RawProject) -> Result<Option<FileRef>> {
    let Some(d) = &raw.detections else { return Ok(None) };
    let f = cx.file(&d.get_ref().file, "detections.file")?.ok_or_else(|| {
        cx.err("detections.file", Some(d.span()), "missing `file`")
            .help("e.g. file = \"corners.json\"")
    })?;
    Ok(Some(f))
}

/// The robot's joints as the `[robot]` table gives them: the joint table and the unit of
/// inline joints.
struct Joints {
    table: Option<JointTable>,
    degrees: bool,
}

impl Default for Joints {
    fn default() -> Self {
        Self {
            table: None,
            degrees: true,
        }
    }
}

/// `[robot]`: the model, its accuracy (σ ≥ 0), the joint table and the joints' unit.
fn robot(cx: &Ctx, r: &Spanned<RawRobot>) -> Result<(Option<RobotSpec>, Joints)> {
    let raw = r.get_ref();
    let accuracy = accuracy(cx, raw)?;
    let degrees = match &raw.joint_units {
        None => true,
        Some(u) => match u.get_ref().as_str() {
            "deg" => true,
            "rad" => false,
            other => {
                return Err(cx
                    .err(
                        "robot.joint_units",
                        Some(u.span()),
                        format!("unknown angle unit `{other}`"),
                    )
                    .help("write deg or rad"));
            }
        },
    };
    let model = raw.model.as_ref().ok_or_else(|| {
        cx.err("robot.model", Some(r.span()), "missing `model`")
            .help("a built-in robot (ur5e, …) or a model file")
    })?;
    let table = match cx.file(&raw.joints, "robot.joints")? {
        Some(f) => {
            let rows = crate::robot::read_joint_table(&f.path, degrees).map_err(|e| e.item("robot.joints"))?;
            Some((rows, f))
        }
        None => None,
    };
    let mut files: Vec<FileRef> = model_file(cx, model.get_ref()).into_iter().collect();
    files.extend(table.as_ref().map(|(_, f)| f.clone()));
    let spec = RobotSpec {
        model: model.get_ref().clone(),
        accuracy,
        files,
    };
    Ok((Some(spec), Joints { table, degrees }))
}

/// `robot.model` as a file, unless it names a built-in robot (the file is read later, by
/// [`crate::robot::load_model`] relative to the project's folder).
fn model_file(cx: &Ctx, model: &str) -> Option<FileRef> {
    if crate::robot::builtin(model).is_some() {
        return None;
    }
    Some(FileRef {
        written: model.to_string(),
        path: cx.dir.join(model),
        selector: None,
        field: "robot.model".into(),
    })
}

/// `[robot] dh_length_sigma_mm`, `dh_angle_sigma_deg`, `joint_sigma_deg` (≥ 0; defaults
/// [`KinematicAccuracy::default`]), in mm and rad.
fn accuracy(cx: &Ctx, raw: &RawRobot) -> Result<KinematicAccuracy> {
    let mut accuracy = KinematicAccuracy::default();
    for (key, v, slot, scale) in [
        (
            "dh_length_sigma_mm",
            &raw.dh_length_sigma_mm,
            &mut accuracy.length_sigma_mm,
            1.0,
        ),
        (
            "dh_angle_sigma_deg",
            &raw.dh_angle_sigma_deg,
            &mut accuracy.angle_sigma,
            1f64.to_radians(),
        ),
        (
            "joint_sigma_deg",
            &raw.joint_sigma_deg,
            &mut accuracy.joint_sigma,
            1f64.to_radians(),
        ),
    ] {
        let field = format!("robot.{key}");
        if let Some(x) = cx.number(v, &field)? {
            if x < 0.0 {
                let span = v.as_ref().map(Spanned::span);
                return Err(cx.err(&field, span, format!("σ must not be negative, got {x}")));
            }
            *slot = x * scale;
        }
    }
    Ok(accuracy)
}

/// `[configurations.NAME]`, at least one, in the file's order.
fn configurations(
    cx: &Ctx,
    raw: &RawProject,
    flange: &FlangeSource,
    has_robot: bool,
    joints: &Joints,
) -> Result<Vec<ConfigurationSpec>> {
    let cs = section(cx, &raw.configurations, "configurations")?;
    if cs.get_ref().0.is_empty() {
        return Err(cx
            .err("configurations", Some(cs.span()), "no configuration")
            .help("add a [configurations.NAME] table per robot configuration"));
    }
    let mut out = Vec::new();
    for (name, t) in &cs.get_ref().0 {
        let field = format!("configurations.{name}");
        let image = cx.required_file(&t.get_ref().image, &format!("{field}.image"), t.span())?;
        let flange = flange_pose(cx, name, t, flange)?;
        let robot = robot_pose(cx, name, t, has_robot, joints)?;
        out.push(ConfigurationSpec {
            name: name.clone(),
            image,
            flange,
            robot,
        });
    }
    Ok(out)
}

/// A configuration's flange pose: markers (which need the `[flange]` table) or given.
fn flange_pose(cx: &Ctx, name: &str, t: &Spanned<RawConfiguration>, flange: &FlangeSource) -> Result<FlangePose> {
    let field = format!("configurations.{name}");
    let raw = t.get_ref();
    let span = Some(t.span());
    match (
        cx.file(&raw.flange_markers, &format!("{field}.flange_markers"))?,
        cx.file(&raw.tracker_from_flange, &format!("{field}.tracker_from_flange"))?,
    ) {
        (Some(m), None) => {
            if *flange == FlangeSource::None {
                let at = raw.flange_markers.as_ref().map(Spanned::span);
                return Err(cx
                    .err(
                        &m.field,
                        at,
                        "flange markers are given but the [flange] table is missing",
                    )
                    .help("probe the flange ([flange] face, cylinder, x_ref, markers) or give markers_in_flange"));
            }
            Ok(FlangePose::Markers(m))
        }
        (None, Some(g)) => Ok(FlangePose::Given(g)),
        (Some(_), Some(_)) => Err(cx
            .err(
                &field,
                span,
                "both `flange_markers` and `tracker_from_flange` are given",
            )
            .help("give one of them")),
        (None, None) => Err(cx
            .err(
                &field,
                span,
                format!("configuration `{name}` has neither `flange_markers` nor `tracker_from_flange`"),
            )
            .help("give the tracker's measurement of the flange markers in this configuration")),
    }
}

/// A configuration's robot pose, given at most once: joints inline, a line of the joint
/// table, or `base_from_flange`. Joints need the `[robot]` model.
fn robot_pose(
    cx: &Ctx,
    name: &str,
    t: &Spanned<RawConfiguration>,
    has_robot: bool,
    joints: &Joints,
) -> Result<Option<RobotPose>> {
    let field = format!("configurations.{name}");
    let raw = t.get_ref();
    let inline = inline_joints(cx, &raw.joints, &field, joints.degrees)?;
    let from_table = joints
        .table
        .as_ref()
        .and_then(|(rows, f)| rows.iter().find(|(id, _)| id == name).map(|(_, q)| (q.clone(), f)));
    let base = cx.file(&raw.base_from_flange, &format!("{field}.base_from_flange"))?;
    if [inline.is_some(), from_table.is_some(), base.is_some()]
        .iter()
        .filter(|b| **b)
        .count()
        > 1
    {
        return Err(cx
            .err(&field, Some(t.span()), format!("configuration `{name}` has its robot pose more than once (joints inline, in robot.joints, or base_from_flange)"))
            .help("give the robot's pose once"));
    }
    if (inline.is_some() || from_table.is_some()) && !has_robot {
        let at = raw.joints.as_ref().map(Spanned::span).unwrap_or(t.span());
        return Err(cx
            .err(
                &format!("{field}.joints"),
                Some(at),
                "joint angles are given but [robot] model is not",
            )
            .help("add [robot] model = \"ur5e\" (or a model file)"));
    }
    Ok(if let Some(q) = inline {
        Some(RobotPose::Joints(q, format!("{field}.joints")))
    } else if let Some((q, f)) = from_table {
        Some(RobotPose::Joints(q, format!("{} (robot.joints)", f.written)))
    } else {
        base.map(RobotPose::BaseFromFlange)
    })
}

/// Inline joints (finite), in radians.
fn inline_joints(cx: &Ctx, v: &Option<Spanned<Vec<f64>>>, field: &str, degrees: bool) -> Result<Option<Vec<f64>>> {
    let Some(q) = v else { return Ok(None) };
    if !q.get_ref().iter().all(|x| x.is_finite()) {
        return Err(cx.err(
            &format!("{field}.joints"),
            Some(q.span()),
            "expected a list of finite numbers",
        ));
    }
    Ok(Some(
        q.get_ref()
            .iter()
            .map(|x| if degrees { x.to_radians() } else { *x })
            .collect(),
    ))
}

/// Every line of the joint table names a configuration.
fn check_joint_table(table: &Option<JointTable>, configurations: &[ConfigurationSpec]) -> Result<()> {
    let Some((rows, f)) = table else { return Ok(()) };
    let Some((id, _)) = rows
        .iter()
        .find(|(id, _)| !configurations.iter().any(|c| &c.name == id))
    else {
        return Ok(());
    };
    let names: Vec<&str> = configurations.iter().map(|c| c.name.as_str()).collect();
    Err(InputError::new(format!(
        "the joint table has a line `{id}` but there is no configuration `{id}`"
    ))
    .file(&f.path)
    .item("robot.joints")
    .help(format!("ids must be configuration names: {}", names.join(", "))))
}
