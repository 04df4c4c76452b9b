//! `results.json`: every stage's result of a run as one JSON document.
//!
//! Every transform appears as an *estimate* `{"transform": <transform>, "covariance": <cov> |
//! null}`: `<transform>` is the canonical transform object (`parent`, `child`, `units`,
//! `matrix`, `rotvec`, `translation`, `quaternion_wxyz`), `<cov>` the 6×6 covariance of the left
//! perturbation `T = exp(δ)·T̂`, `δ = (ω [rad], v [mm])` in the parent frame, with per-axis
//! standard deviations. Where no covariance is known yet the field is `null`, so that every
//! estimate has the same shape. Paths are as written in the project (relative to it), so that
//! the document does not depend on where the folder is. No timings: the same inputs give the
//! same bytes.

use nalgebra::Matrix6;
use serde_json::{Map, Value, json};

use crate::camera::camera_json;
use crate::error::Result;
use crate::geometry::{Mean, Se3};
use crate::io::{LengthUnit, transform_to_json};
use crate::project::run::{Estimate, FitResiduals, Labelling, RunResult, Verification};

/// Points as `[[x, y], …]`.
fn xy_list<'a>(points: impl Iterator<Item = (f64, f64)> + 'a) -> Value {
    Value::Array(points.map(|(x, y)| json!([x, y])).collect())
}

/// Where a view's corners came from: `image` (detected) or `corner_file`.
fn corners_from(from_corner_file: bool) -> &'static str {
    if from_corner_file { "corner_file" } else { "image" }
}

/// The residuals of the fitted planes, circle and cylinder (mm).
fn fits_json(fits: &[FitResiduals]) -> Value {
    Value::Array(
        fits.iter()
            .map(|f| json!({"name": f.name, "shape": f.shape, "residuals": f.residuals, "inliers": f.inliers}))
            .collect(),
    )
}

fn t(parent: &str, child: &str, se3: &Se3) -> Result<Value> {
    transform_to_json(Some(parent), Some(child), se3, LengthUnit::Millimetre)
}

/// The covariance object of an estimate: `convention`, `values` (6×6), `std_rotation_deg` and
/// `std_translation` (mm) per axis of the parent frame; `null` if absent or not finite.
pub fn covariance_json(covariance: Option<&Matrix6<f64>>, se3: &Se3) -> Value {
    let Some(c) = covariance else { return Value::Null };
    if c.iter().any(|v| !v.is_finite()) {
        return Value::Null;
    }
    let rows: Vec<Vec<f64>> = (0..6).map(|i| (0..6).map(|j| c[(i, j)]).collect()).collect();
    let (rot, trans) = crate::uncertainty::frame_sigmas(c, se3);
    let rot: Vec<f64> = rot.iter().map(|r| r.to_degrees()).collect();
    let trans: Vec<f64> = trans.iter().copied().collect();
    let (region_r, region_t) = crate::uncertainty::frame_regions_95(c, se3);
    let region = |r: &crate::uncertainty::Region95, scale: f64| {
        json!({
            "semi_axes": r.semi_axes.iter().map(|a| a * scale).collect::<Vec<_>>(),
            "directions": (0..3).map(|k| r.directions.column(k).iter().copied().collect::<Vec<_>>()).collect::<Vec<_>>(),
        })
    };
    json!({
        "convention": "left perturbation T = exp(δ)·T̂, δ = (ω [rad], v [mm]), in the parent frame",
        "values": rows,
        "std_rotation_deg": rot,
        "std_translation": trans,
        "region_95": {
            "comment": "95 % ellipsoids (χ²₃ = 7.81) of the rotation (deg) and of the translation, parent frame: semi-axes largest first, each with its unit direction",
            "rotation_deg": region(&region_r, 1f64.to_degrees()),
            "translation": region(&region_t, 1.0),
        },
    })
}

/// An estimate object.
pub fn estimate_json<A: crate::geometry::Frame, B: crate::geometry::Frame>(e: &Estimate<A, B>) -> Result<Value> {
    Ok(json!({
        "transform": t(A::NAME, B::NAME, e.transform.se3())?,
        "covariance": covariance_json(e.covariance.as_ref(), e.transform.se3()),
    }))
}

fn mean_json(m: &Mean, names: &[String], covariance: Option<&Matrix6<f64>>) -> Result<Value> {
    let inputs: Vec<Value> = m
        .deviations
        .iter()
        .zip(names)
        .map(|(d, n)| json!({"configuration": n, "rotation_deg": d.rotation_deg, "translation": d.translation}))
        .collect();
    Ok(json!({
        "method": m.method.name(),
        "flange_from_camera": {"transform": t("flange", "camera", &m.mean)?, "covariance": covariance_json(covariance, &m.mean)},
        "spread": {"rms_rotation_deg": m.rms_rotation_deg, "rms_translation": m.rms_translation, "configurations": inputs},
    }))
}

/// The whole document.
pub fn results_json(r: &RunResult) -> Result<Value> {
    let project = r
        .project
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().to_string());
    let std_dev = r.camera.std_dev.as_ref().map(|s| {
        s.iter()
            .map(|(k, v)| (k.clone(), json!(v)))
            .collect::<Map<String, Value>>()
    });
    let camera = json!({
        "source": r.camera.source,
        "camera": camera_json(&r.camera.camera, r.camera.rms_px)?,
        "rms_px": r.camera.rms_px,
        "std_dev": std_dev,
        "views": r.camera.views.iter().map(|v| json!({
            "image": v.image,
            "rms_px": v.rms_px,
            "outlier": v.outlier,
            "corners_from": corners_from(v.from_corner_file),
            "corners_px": xy_list(v.corners_px.iter().map(|p| (p.x, p.y))),
            "residuals_px": xy_list(v.residuals_px.iter().map(|e| (e.x, e.y))),
        })).collect::<Vec<_>>(),
    });
    let world = json!({
        "source": r.world.source,
        "tracker_from_world": estimate_json(&r.world.tracker_from_world)?,
        "rms": r.world.residuals.map(|x| x.0),
        "max_residual": r.world.residuals.map(|x| x.1),
        "face_angles_deg": r.world.face_angles.map(|a| json!({
            "primary_secondary": a.primary_secondary,
            "primary_tertiary": a.primary_tertiary,
            "secondary_tertiary": a.secondary_tertiary,
        })),
        "fits": fits_json(&r.world.fits),
    });
    let board = json!({
        "source": r.board_in_world.source,
        "world_from_board": match &r.board_in_world.world_from_board {
            Some(wb) => t("world", "board", wb.se3())?,
            None => Value::Null,
        },
        "tracker_from_board": estimate_json(&r.board_in_world.tracker_from_board)?,
        "rms": r.board_in_world.residuals.map(|x| x.0),
        "max_residual": r.board_in_world.residuals.map(|x| x.1),
    });
    let markers: Map<String, Value> = r
        .flange
        .markers_in_flange
        .iter()
        .enumerate()
        .map(|(i, p)| {
            (
                p.id.clone().unwrap_or_else(|| format!("#{}", i + 1)),
                json!([p.position.x, p.position.y, p.position.z]),
            )
        })
        .collect();
    let flange = json!({
        "source": r.flange.source,
        "reference_tracker_from_flange": match &r.flange.reference {
            Some(e) => estimate_json(e)?,
            None => Value::Null,
        },
        "rms": r.flange.residuals.map(|x| x.0),
        "max_residual": r.flange.residuals.map(|x| x.1),
        "markers_in_flange": markers,
        "frame_covariance_in_flange": covariance_json(r.flange.frame_covariance.as_ref(), &Se3::identity()),
        "fits": fits_json(&r.flange.fits),
    });
    let mut configurations = Vec::new();
    for c in &r.configurations {
        let p = &c.board_pose;
        configurations.push(json!({
            "name": c.name,
            "image": c.image,
            "detection": {
                "corners": c.detection.corners,
                "labelling_ambiguous": c.detection.ambiguous,
                "sharpness_px": c.detection.sharpness_px,
                "corner_0_0_px": [c.detection.origin_px.x, c.detection.origin_px.y],
                "image_size": [c.detection.image_size.0, c.detection.image_size.1],
                "corners_from": corners_from(c.detection.from_corner_file),
                "corners_px": xy_list(c.detection.corners_px.iter().map(|p| (p.x, p.y))),
            },
            "camera_from_board": {
                "transform": t("camera", "board", &p.camera_from_board)?,
                "covariance": covariance_json(p.covariance.as_ref(), &p.camera_from_board),
                "rms_px": p.rms_px,
                "residuals_px": xy_list(p.residuals.iter().map(|e| (e.x, e.y))),
                "planar_ambiguity": {"ambiguous": p.ambiguous, "second_rms_px": p.alternative.map(|a| a.1)},
            },
            "tracker_from_flange": {
                "transform": t("tracker", "flange", c.tracker_from_flange.transform.se3())?,
                "covariance": covariance_json(c.tracker_from_flange.covariance.as_ref(), c.tracker_from_flange.transform.se3()),
                "source": c.flange_source,
                "rms": c.marker_residuals.map(|x| x.0),
                "max_residual": c.marker_residuals.map(|x| x.1),
            },
            "flange_from_camera": estimate_json(&c.flange_from_camera)?,
            "robot": match &c.base_from_flange {
                Some(b) => json!({"source": c.robot_source, "base_from_flange": t("base", "flange", b)?}),
                None => Value::Null,
            },
        }));
    }
    let names: Vec<String> = r.configurations.iter().map(|c| c.name.clone()).collect();
    let s = &r.static_result;
    let mut static_doc = mean_json(&s.mean, &names, s.covariance.as_ref())?;
    static_doc["uncertainty_budget"] = json!({
        "comment": "each error source's share of the mean's covariance (first order; sources shared by the configurations counted once)",
        "contributions": s.budget.contributions.iter().map(|(name, c)| {
            let (r, t) = crate::uncertainty::frame_sigmas(c, &s.mean.mean);
            json!({"source": name, "std_rotation_deg": r.iter().map(|x| x.to_degrees()).collect::<Vec<_>>(),
                   "std_translation": t.iter().copied().collect::<Vec<_>>()})
        }).collect::<Vec<_>>(),
        "omitted": s.budget.omitted,
    });
    static_doc["configurations"] = json!(
        r.configurations
            .iter()
            .map(|c| Ok(json!({"name": c.name, "flange_from_camera": t("flange", "camera", c.flange_from_camera.transform.se3())?,
                "covariance": covariance_json(c.flange_from_camera.covariance.as_ref(), c.flange_from_camera.transform.se3())})))
            .collect::<Result<Vec<Value>>>()?
    );
    let beside = |m: &Mean| -> Result<Value> {
        let c = crate::geometry::compare(&s.mean.mean, &m.mean);
        Ok(json!({
            "flange_from_camera": t("flange", "camera", &m.mean)?,
            "rotation_from_result_deg": c.rotation_deg,
            "translation_from_result": c.translation_norm,
        }))
    };
    static_doc["rodrigues"] = beside(&s.rodrigues)?;
    static_doc["geodesic"] = beside(&s.geodesic)?;
    let labelling = match &r.labelling {
        Labelling::Unambiguous => json!({"status": "unambiguous"}),
        Labelling::Unchecked => json!({"status": "unchecked"}),
        Labelling::Consistent { spread_deg, turned_deg } => {
            json!({"status": "consistent", "spread_deg": spread_deg, "nearest_turned_deg": turned_deg})
        }
    };
    let axxb = match &r.verification {
        Verification::Absent(why) => json!({"status": "absent", "reason": why}),
        Verification::Refused(why) => json!({"status": "refused", "reason": why}),
        Verification::Solved {
            solution,
            report,
            comparison: c,
            labelling_warning,
        } => json!({
            "status": "solved",
            "method": solution.method,
            "flange_from_camera": t("flange", "camera", &solution.x)?,
            "covariance": covariance_json(solution.covariance.as_ref(), &solution.x),
            "base_from_board": t("base", "board", &solution.consistency.y)?,
            "residuals": {
                "rms_rotation_deg": solution.consistency.rms_rotation_deg,
                "rms_translation": solution.consistency.rms_translation,
                "configurations": solution.consistency.pairs.iter().map(|p| json!({"configuration": p.id, "rotation_deg": p.rotation_deg, "translation": p.translation})).collect::<Vec<_>>(),
            },
            "checks": {
                "stations": report.stations,
                "motions": report.motions,
                "rotating_motions": report.rotating_motions,
                "independent_rotating_motions": report.independent_rotating_motions,
                "axis_spread_deg": report.axis_spread_deg,
                "warnings": report.warnings,
            },
            "static_minus_traditional": {
                "rotation_deg": c.rotation_deg,
                "relative_rotvec": [c.relative_rotvec.x, c.relative_rotvec.y, c.relative_rotvec.z],
                "translation_diff": [c.translation_diff.x, c.translation_diff.y, c.translation_diff.z],
                "translation_norm": c.translation_norm,
            },
            "stated_errors": solution.noise.and_then(|n| n.stated).map(|c| json!({
                "chi2": c.chi2,
                "dof": c.dof,
                "explained": c.explained,
            })),
            "warning": labelling_warning,
        }),
    };
    Ok(json!({
        "comment": "handeye run: every stage of the static method (Wang, Ping, Xu & Li) from the project's files; lengths mm",
        "project": project,
        "name": r.name,
        "units": "mm",
        "board": r.board,
        "static": static_doc,
        "axxb": axxb,
        "configurations": configurations,
        "skipped": r.skipped.iter().map(|s| json!({"configuration": s.configuration, "file": s.file, "reason": s.reason})).collect::<Vec<_>>(),
        "labelling": labelling,
        "camera": camera,
        "world": world,
        "board_in_world": board,
        "flange": flange,
        "warnings": r.warnings,
    }))
}
