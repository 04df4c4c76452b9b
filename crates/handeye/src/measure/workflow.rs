//! The workflows of `fit`, `frame block|flange|board` and `register`: probe points read (with
//! the file names as given) to the typed results of [`crate::measure::output`], every number
//! checked finite ([`check_finite_document`]) before it is returned.

use nalgebra::Point3;

use crate::error::{InputError, Result};
use crate::geometry::{Board, Flange, Frame, Tracker, World};
use crate::io::finite::check_finite_document;
use crate::io::output::{TransformOut, list3};
use crate::io::units::LengthUnit;
use crate::measure::board_points::BoardPoints;
use crate::measure::fit::{Circle, Cone, Cylinder, Fit, FitOptions, Line, Plane, Sphere, fit};
use crate::measure::frames::{BlockFrame, BlockOptions, FlangeFrame, FlangeOptions, XRef, block_frame, flange_frame};
use crate::measure::output::{
    BlockAnglesOut, BlockFacesOut, BlockOut, CircleFitOut, CylinderCheckOut, FaceOut, FitOut, FitReportOut, FlangeOut,
    FrameOut, MatchingOut, NamedTransform, PairResidualOut, RegistrationOut, ShapeOut, SigmaSource, XRefOut, length3,
};
use crate::measure::points::PointSet;
use crate::measure::register::{Matching, RegisterOptions, Registration, register};
use crate::uncertainty::Uncertain;

/// The shapes `fit` knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShapeKind {
    Plane,
    Line,
    Sphere,
    Circle,
    Cylinder,
    Cone,
}

/// A point file as read, with the name it was given by (`FILE` or `FILE#label`).
#[derive(Debug, Clone, Copy)]
pub struct Points<'a> {
    /// The file as given (written in the results).
    pub file: &'a str,
    /// Its points.
    pub set: &'a PointSet,
}

/// The points of `set` still used by a fit.
fn used(set: &PointSet, inliers: &[bool]) -> Vec<Point3<f64>> {
    set.points
        .iter()
        .zip(inliers)
        .filter(|(_, k)| **k)
        .map(|(p, _)| p.position)
        .collect()
}

fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for v in values {
        s += v * v;
        n += 1;
    }
    if n > 0 { (s / n as f64).sqrt() } else { 0.0 }
}

/// The parameters of a fitted shape, lengths in `unit`.
fn shape_out(
    kind: ShapeKind,
    set: &PointSet,
    options: &FitOptions,
    unit: LengthUnit,
) -> Result<(ShapeOut, FitReportOut)> {
    let positions = set.positions();
    let s = 1.0 / unit.in_mm();
    let l3 = |p: &Point3<f64>| length3(&p.coords, unit);
    Ok(match kind {
        ShapeKind::Plane => {
            let f = fit::<Plane>(&positions, options)?;
            let p = ShapeOut::Plane {
                point: l3(&f.shape.point),
                normal: list3(&f.shape.normal),
            };
            (p, FitReportOut::new(&f, set, unit))
        }
        ShapeKind::Line => {
            let f = fit::<Line>(&positions, options)?;
            let p = ShapeOut::Line {
                point: l3(&f.shape.point),
                direction: list3(&f.shape.direction),
            };
            (p, FitReportOut::new(&f, set, unit))
        }
        ShapeKind::Sphere => {
            let f = fit::<Sphere>(&positions, options)?;
            let p = ShapeOut::Sphere {
                center: l3(&f.shape.center),
                radius: f.shape.radius * s,
            };
            (p, FitReportOut::new(&f, set, unit))
        }
        ShapeKind::Circle => {
            let f = fit::<Circle>(&positions, options)?;
            let (c, pts) = (&f.shape, used(set, &f.inliers));
            let p = ShapeOut::Circle {
                center: l3(&c.center),
                normal: list3(&c.normal),
                radius: c.radius * s,
                plane_rms: rms(pts.iter().map(|p| c.plane_distance(p))) * s,
                arc_deg: c.coverage(&pts).to_degrees(),
            };
            (p, FitReportOut::new(&f, set, unit))
        }
        ShapeKind::Cylinder => {
            let f = fit::<Cylinder>(&positions, options)?;
            let (c, pts) = (&f.shape, used(set, &f.inliers));
            let p = ShapeOut::Cylinder {
                axis_point: l3(&c.axis_point),
                axis_direction: list3(&c.axis_direction),
                radius: c.radius * s,
                arc_deg: c.coverage(&pts).to_degrees(),
            };
            (p, FitReportOut::new(&f, set, unit))
        }
        ShapeKind::Cone => {
            let f = fit::<Cone>(&positions, options)?;
            let (c, pts) = (&f.shape, used(set, &f.inliers));
            let p = ShapeOut::Cone {
                axis_point: l3(&c.axis_point),
                axis_direction: list3(&c.axis_direction),
                distance: c.distance * s,
                radius: c.radius_at_axis_point() * s,
                apex_angle_deg: 2.0 * c.half_angle.to_degrees(),
                apex: l3(&c.apex()),
                arc_deg: c.coverage(&pts).to_degrees(),
            };
            (p, FitReportOut::new(&f, set, unit))
        }
    })
}

/// `fit`: the shape `kind` fitted to `points` with `options`, lengths in `unit`.
pub fn fit_points(kind: ShapeKind, points: Points, options: &FitOptions, unit: LengthUnit) -> Result<FitOut> {
    let (shape, report) = shape_out(kind, points.set, options, unit)?;
    let out = FitOut {
        shape,
        file: points.file.to_string(),
        units: unit,
        report,
    };
    check_finite_document(&out)?;
    Ok(out)
}

fn face_out(points: Points, f: &Fit<Plane>, unit: LengthUnit) -> FaceOut {
    FaceOut {
        file: points.file.to_string(),
        point: length3(&f.shape.point.coords, unit),
        normal: list3(&f.shape.normal),
        report: FitReportOut::new(f, points.set, unit),
    }
}

/// The frame `parent_from_child` with its covariance, σ and details, checked finite.
fn frame_out<A: Frame, B: Frame, D: serde::Serialize>(
    names: (&str, &str),
    u: (&crate::geometry::Transform<A, B>, Option<&nalgebra::Matrix6<f64>>),
    sigma: Option<(f64, bool)>,
    unit: LengthUnit,
    details: D,
) -> Result<FrameOut<D>> {
    let t = TransformOut::with_covariance(names.0, names.1, u.0.se3(), u.1, unit)?;
    let out = FrameOut {
        frame: NamedTransform(t),
        units: unit,
        sigma: sigma.map(|(s, _)| s / unit.in_mm()),
        sigma_source: sigma.map(|(_, given)| SigmaSource::of(given)),
        details,
    };
    check_finite_document(&out)?;
    Ok(out)
}

/// `frame block`: tracker_from_world from the primary, secondary and tertiary faces.
pub fn block_frame_out(faces: [Points; 3], options: &BlockOptions, unit: LengthUnit) -> Result<FrameOut<BlockOut>> {
    let [p, s, t] = faces.map(|f| f.set.positions());
    let b: BlockFrame = block_frame(&p, &s, &t, options)?;
    let k = 1.0 / unit.in_mm();
    let [f0, f1, f2] = [0, 1, 2].map(|i| face_out(faces[i], &b.faces[i], unit));
    let details = BlockOut {
        rms: b.rms * k,
        max_residual: b.max_residual * k,
        angles_deg: BlockAnglesOut {
            primary_secondary: b.angles.primary_secondary,
            primary_tertiary: b.angles.primary_tertiary,
            secondary_tertiary: b.angles.secondary_tertiary,
            max_deviation_from_90: b.angles.max_deviation_from_square(),
            tertiary_to_y: b.tertiary_to_y_deg,
        },
        faces: BlockFacesOut {
            primary: f0,
            secondary: f1,
            tertiary: f2,
        },
    };
    let names = (Tracker::NAME, World::NAME);
    frame_out(
        names,
        (&b.tracker_from_world, b.covariance.as_ref()),
        b.sigma,
        unit,
        details,
    )
}

fn circle_out(points: Points, f: &FlangeFrame, unit: LengthUnit) -> CircleFitOut {
    let c = &f.circle;
    CircleFitOut {
        file: points.file.to_string(),
        center: length3(&c.shape.center.coords, unit),
        normal: list3(&c.shape.normal),
        radius: c.shape.radius / unit.in_mm(),
        arc_deg: f.arc_deg,
        report: FitReportOut::new(c, points.set, unit),
    }
}

fn x_ref_out(points: Points, f: &FlangeFrame, unit: LengthUnit) -> XRefOut {
    let hole = match &f.x_ref {
        XRef::Hole(h) => Some(h),
        XRef::Point(_) => None,
    };
    XRefOut {
        file: points.file.to_string(),
        point: length3(&f.x_ref_point.coords, unit),
        distance_from_axis: f.x_ref_distance / unit.in_mm(),
        hole_radius: hole.map(|h| h.shape.radius / unit.in_mm()),
        hole: hole.map(|h| FitReportOut::new(h, points.set, unit)),
    }
}

fn cylinder_check_out(f: &FlangeFrame, unit: LengthUnit) -> CylinderCheckOut {
    let s = 1.0 / unit.in_mm();
    match &f.cylinder {
        Ok(c) => CylinderCheckOut::Fitted {
            axis_point: length3(&c.shape.axis_point.coords, unit),
            axis_direction: list3(&c.shape.axis_direction),
            radius: c.shape.radius * s,
            rms: c.rms * s,
            max_residual: c.max_residual * s,
            axis_to_normal_deg: f.axis_to_normal_deg,
            axis_direction_std_deg: c
                .covariance
                .as_ref()
                .and_then(|cov| cov.direction_std_dev("axis_direction_x"))
                .map(f64::to_degrees),
        },
        Err(reason) => CylinderCheckOut::Failed { error: reason.clone() },
    }
}

/// The inputs of `frame flange`.
#[derive(Debug, Clone, Copy)]
pub struct FlangePoints<'a> {
    /// Points on the end face.
    pub face: Points<'a>,
    /// Points on the cylinder behind the face.
    pub cylinder: Points<'a>,
    /// The x-reference: one point, or at least 3 around the pin hole.
    pub x_ref: Points<'a>,
}

/// `frame flange`: tracker_from_flange from the end face, the cylinder and the x-reference.
pub fn flange_frame_out(p: FlangePoints, options: &FlangeOptions, unit: LengthUnit) -> Result<FrameOut<FlangeOut>> {
    let f = flange_frame(
        &p.face.set.positions(),
        &p.cylinder.set.positions(),
        &p.x_ref.set.positions(),
        options,
    )?;
    let k = 1.0 / unit.in_mm();
    let details = FlangeOut {
        rms: f.rms * k,
        max_residual: f.max_residual * k,
        face: face_out(p.face, &f.face, unit),
        circle: circle_out(p.cylinder, &f, unit),
        x_ref: x_ref_out(p.x_ref, &f, unit),
        cylinder: cylinder_check_out(&f, unit),
    };
    let names = (Tracker::NAME, Flange::NAME);
    frame_out(
        names,
        (&f.tracker_from_flange, f.covariance.as_ref()),
        f.sigma,
        unit,
        details,
    )
}

fn registration_out<A: Frame, B: Frame>(
    r: &Registration<A, B>,
    reference: &[crate::measure::points::ProbedPoint],
    measured: &PointSet,
    unit: LengthUnit,
    warnings: Vec<String>,
) -> RegistrationOut {
    let s = 1.0 / unit.in_mm();
    let name = |i: usize| reference[i].id.clone().unwrap_or_else(|| format!("#{}", i + 1));
    RegistrationOut {
        rms: r.rms * s,
        max_residual: r.max_residual * s,
        matching: match r.matching {
            Matching::ById => MatchingOut::Id,
            Matching::ByDistance => MatchingOut::Distance,
        },
        scale: r.scale,
        residuals: r
            .pairs
            .iter()
            .zip(&r.residuals)
            .map(|(&(i, j), res)| PairResidualOut {
                reference: name(i),
                measured_line: measured.points[j].line,
                residual: length3(res, unit),
                distance: res.norm() * s,
            })
            .collect(),
        warnings,
    }
}

/// A registration error naming a line of the measured points, with the measured file.
fn in_measured_file(e: crate::Error, measured: &PointSet) -> crate::Error {
    match e {
        crate::Error::Input(i) if i.item.as_deref().is_some_and(|t| t.starts_with("line ")) => {
            crate::Error::Input(i.file(&measured.path))
        }
        other => other,
    }
}

/// `frame board`: tracker_from_board registering the board's known points to the probed ones.
pub fn board_frame_out(
    board: &BoardPoints,
    measured: &PointSet,
    options: &RegisterOptions,
    unit: LengthUnit,
) -> Result<FrameOut<RegistrationOut>> {
    let r: Registration<Tracker, Board> =
        register(&board.points, &measured.points, options).map_err(|e| in_measured_file(e, measured))?;
    registered(r, &board.points, measured, (Tracker::NAME, Board::NAME), unit)
}

fn registered<A: Frame, B: Frame>(
    r: Registration<A, B>,
    reference: &[crate::measure::points::ProbedPoint],
    measured: &PointSet,
    names: (&str, &str),
    unit: LengthUnit,
) -> Result<FrameOut<RegistrationOut>> {
    // The one unit policy: a scale far from 1 is a unit mismatch of the measured file, a scale
    // near it a warning.
    let warning = crate::measure::check_scale(r.scale).map_err(|e| e.file(&measured.path))?;
    let details = registration_out(&r, reference, measured, unit, warning.into_iter().collect());
    let Uncertain {
        transform, covariance, ..
    } = r.transform;
    frame_out(
        names,
        (&transform, Some(&covariance)),
        Some((r.sigma, r.sigma_given)),
        unit,
        details,
    )
}

/// A body frame named at run time (the names written are `parent`, `child`).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Body;
impl Frame for Body {
    const NAME: &'static str = "body";
}

/// Refuse a frame name that is empty, holds `_from_` or white space, naming the field.
fn check_frame_name(name: &str, field: &str) -> Result<()> {
    if name.is_empty() || name.contains("_from_") || name.chars().any(char::is_whitespace) {
        return Err(InputError::new(format!(
            "`{name}` is not a frame name: use a word such as tracker, flange, body"
        ))
        .item(field)
        .into());
    }
    Ok(())
}

/// `register`: `parent_from_child` registering the body's `reference` points to the same
/// points `measured` in `parent`. Refuses `parent == child` (field `child`).
pub fn register_out(
    reference: &PointSet,
    measured: &PointSet,
    names: (&str, &str),
    options: &RegisterOptions,
    unit: LengthUnit,
) -> Result<FrameOut<RegistrationOut>> {
    check_frame_name(names.0, "parent")?;
    check_frame_name(names.1, "child")?;
    if names.0 == names.1 {
        return Err(InputError::new(format!(
            "parent and child are both `{}`: a frame registered to itself is the identity",
            names.0
        ))
        .item("child")
        .help("name the body's frame as the child (e.g. flange, block)")
        .into());
    }
    let r: Registration<Tracker, Body> =
        register(&reference.points, &measured.points, options).map_err(|e| in_measured_file(e, measured))?;
    registered(r, &reference.points, measured, names, unit)
}
