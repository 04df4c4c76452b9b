//! [`RunResults`] from a run's [`RunResult`]: every number checked finite on the way.

use nalgebra::{Matrix6, Point2, Vector2};

use super::*;
use crate::camera::CameraModel;
use crate::error::Result;
use crate::geometry::{Frame, Mean, Se3};
use crate::io::output::check_finite;
use crate::project::run::{
    CameraResult, ConfigurationResult, Estimate, FitResiduals, Labelling, RunResult, StaticResult, Verification,
};

const MM: LengthUnit = LengthUnit::Millimetre;

fn t(parent: &str, child: &str, se3: &Se3) -> Result<TransformOut> {
    TransformOut::new(parent, child, se3, MM)
}

fn tc(parent: &str, child: &str, se3: &Se3, c: Option<&Matrix6<f64>>) -> Result<TransformOut> {
    TransformOut::with_covariance(parent, child, se3, c, MM)
}

fn estimate<A: Frame, B: Frame>(e: &Estimate<A, B>) -> Result<TransformOut> {
    tc(A::NAME, B::NAME, e.transform.se3(), e.covariance.as_ref())
}

fn xy(points: &[Point2<f64>]) -> Vec<[f64; 2]> {
    points.iter().map(|p| [p.x, p.y]).collect()
}

fn dxy(v: &[Vector2<f64>]) -> Vec<[f64; 2]> {
    v.iter().map(|e| [e.x, e.y]).collect()
}

fn corners_from(from_corner_file: bool) -> CornersFrom {
    if from_corner_file {
        CornersFrom::CornerFile
    } else {
        CornersFrom::Image
    }
}

fn fits(fits: &[FitResiduals]) -> Vec<FitOut> {
    fits.iter()
        .map(|f| FitOut {
            name: f.name.clone(),
            shape: f.shape.to_string(),
            residuals: f.residuals.clone(),
            inliers: f.inliers.clone(),
        })
        .collect()
}

/// The camera model as written in results.json (as [`crate::camera::camera_json`]).
pub fn camera_model(camera: &CameraModel, rms_px: Option<f64>) -> Result<CameraModelOut> {
    let k = camera.camera_matrix();
    let out = CameraModelOut {
        image_width: camera.image_size.map(|s| s.0),
        image_height: camera.image_size.map(|s| s.1),
        camera_matrix: std::array::from_fn(|r| std::array::from_fn(|c| k[(r, c)])),
        distortion_model: camera.model.file_name().to_string(),
        dist_coeffs: camera.coefficients().to_vec(),
        rms_px,
    };
    check_finite(
        "the camera model",
        out.camera_matrix
            .iter()
            .flatten()
            .chain(&out.dist_coeffs)
            .chain(&rms_px),
    )?;
    Ok(out)
}

fn camera(c: &CameraResult) -> Result<CameraOut> {
    let views = c
        .views
        .iter()
        .map(|v| ViewOut {
            image: v.image.clone(),
            rms_px: v.rms_px,
            outlier: v.outlier,
            corners_from: corners_from(v.from_corner_file),
            corners_px: xy(&v.corners_px),
            corner_ids: v.corner_ids.clone(),
            residuals_px: dxy(&v.residuals_px),
        })
        .collect();
    Ok(CameraOut {
        source: c.source.clone(),
        camera: camera_model(&c.camera, c.rms_px)?,
        rms_px: c.rms_px,
        std_dev: c.std_dev.as_ref().map(|s| s.iter().cloned().collect()),
        cross_validation: c.cross_validation.clone(),
        views,
    })
}

fn world(r: &RunResult) -> Result<WorldOut> {
    let w = &r.world;
    Ok(WorldOut {
        source: w.source.clone(),
        tracker_from_world: estimate(&w.tracker_from_world)?,
        rms: w.residuals.map(|x| x.0),
        max_residual: w.residuals.map(|x| x.1),
        face_angles_deg: w.face_angles.map(|a| FaceAnglesOut {
            primary_secondary: a.primary_secondary,
            primary_tertiary: a.primary_tertiary,
            secondary_tertiary: a.secondary_tertiary,
        }),
        fits: fits(&w.fits),
    })
}

fn board_in_world(r: &RunResult) -> Result<BoardInWorldOut> {
    let b = &r.board_in_world;
    Ok(BoardInWorldOut {
        source: b.source.clone(),
        world_from_board: b
            .world_from_board
            .as_ref()
            .map(|wb| t("world", "board", wb.se3()))
            .transpose()?,
        tracker_from_board: estimate(&b.tracker_from_board)?,
        rms: b.residuals.map(|x| x.0),
        max_residual: b.residuals.map(|x| x.1),
    })
}

fn flange(r: &RunResult) -> Result<FlangeOut> {
    let f = &r.flange;
    let markers = f
        .markers_in_flange
        .iter()
        .enumerate()
        .map(|(i, p)| MarkerOut {
            id: p.id.clone().unwrap_or_else(|| format!("#{}", i + 1)),
            position: [p.position.x, p.position.y, p.position.z],
        })
        .collect();
    Ok(FlangeOut {
        source: f.source.clone(),
        reference_tracker_from_flange: f.reference.as_ref().map(estimate).transpose()?,
        rms: f.residuals.map(|x| x.0),
        max_residual: f.residuals.map(|x| x.1),
        markers_in_flange: markers,
        frame_covariance_in_flange: f
            .frame_covariance
            .as_ref()
            .map(|c| CovarianceOut::new("the flange frame's covariance", c, &Se3::identity(), MM))
            .transpose()?,
        fits: fits(&f.fits),
    })
}

fn configuration(c: &ConfigurationResult) -> Result<ConfigurationOut> {
    let p = &c.board_pose;
    let d = &c.detection;
    Ok(ConfigurationOut {
        name: c.name.clone(),
        image: c.image.clone(),
        detection: DetectionOut {
            corners: d.corners,
            labelling_ambiguous: d.ambiguous,
            sharpness_px: d.sharpness_px,
            corner_0_0_px: [d.origin_px.x, d.origin_px.y],
            image_size: [d.image_size.0, d.image_size.1],
            corners_from: corners_from(d.from_corner_file),
            corners_px: xy(&d.corners_px),
            corner_ids: d.corner_ids.clone(),
        },
        camera_from_board: tc("camera", "board", &p.camera_from_board, p.covariance.as_ref())?,
        board_pose: BoardPoseFitOut {
            rms_px: p.rms_px,
            residuals_px: dxy(&p.residuals),
            planar_ambiguity: AmbiguityOut {
                ambiguous: p.ambiguous,
                second_rms_px: p.alternative.map(|a| a.1),
            },
        },
        tracker_from_flange: estimate(&c.tracker_from_flange)?,
        flange_markers: MarkersFitOut {
            source: c.flange_source.clone(),
            rms: c.marker_residuals.map(|x| x.0),
            max_residual: c.marker_residuals.map(|x| x.1),
        },
        flange_from_camera: estimate(&c.flange_from_camera)?,
        robot: c
            .base_from_flange
            .as_ref()
            .map(|b| {
                Ok::<_, crate::Error>(RobotOut {
                    source: c.robot_source.clone(),
                    base_from_flange: t("base", "flange", b)?,
                })
            })
            .transpose()?,
    })
}

fn spread(m: &Mean, names: &[String]) -> SpreadOut {
    SpreadOut {
        rms_rotation_deg: m.rms_rotation_deg,
        rms_translation: m.rms_translation,
        configurations: m
            .deviations
            .iter()
            .zip(names)
            .map(|(d, n)| DeviationOut {
                configuration: n.clone(),
                rotation_deg: d.rotation_deg,
                translation: d.translation,
            })
            .collect(),
    }
}

fn budget(s: &StaticResult) -> BudgetOut {
    BudgetOut {
        comment: "each error source's share of the mean's covariance (first order; sources shared by the configurations counted once)".to_string(),
        contributions: s
            .budget
            .contributions
            .iter()
            .map(|(name, c)| {
                let (r, t) = crate::uncertainty::frame_sigmas(c, &s.mean.mean);
                ContributionOut {
                    source: name.clone(),
                    std_rotation_deg: [r.x, r.y, r.z].map(f64::to_degrees),
                    std_translation: [t.x, t.y, t.z],
                }
            })
            .collect(),
        omitted: s.budget.omitted.clone(),
    }
}

fn beside(result: &Se3, m: &Mean) -> Result<OtherMeanOut> {
    let c = crate::geometry::compare(result, &m.mean);
    Ok(OtherMeanOut {
        flange_from_camera: t("flange", "camera", &m.mean)?,
        rotation_from_result_deg: c.rotation_deg,
        translation_from_result: c.translation_norm,
    })
}

fn static_out(r: &RunResult) -> Result<StaticOut> {
    let s = &r.static_result;
    let names: Vec<String> = r.configurations.iter().map(|c| c.name.clone()).collect();
    let configurations = r
        .configurations
        .iter()
        .map(|c| {
            Ok(NamedEstimateOut {
                name: c.name.clone(),
                flange_from_camera: estimate(&c.flange_from_camera)?,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(StaticOut {
        method: s.mean.method.name().to_string(),
        flange_from_camera: tc("flange", "camera", &s.mean.mean, s.covariance.as_ref())?,
        spread: spread(&s.mean, &names),
        uncertainty_budget: budget(s),
        configurations,
        rodrigues: beside(&s.mean.mean, &s.rodrigues)?,
        geodesic: beside(&s.mean.mean, &s.geodesic)?,
    })
}

fn labelling(l: &Labelling) -> LabellingOut {
    match l {
        Labelling::Unambiguous => LabellingOut::Unambiguous,
        Labelling::Unchecked => LabellingOut::Unchecked,
        Labelling::Consistent { spread_deg, turned_deg } => LabellingOut::Consistent {
            spread_deg: *spread_deg,
            nearest_turned_deg: *turned_deg,
        },
    }
}

fn axxb(v: &Verification) -> Result<AxxbOut> {
    let (solution, report, c, labelling_warning) = match v {
        Verification::Absent(why) => return Ok(AxxbOut::Absent { reason: why.clone() }),
        Verification::Refused(why) => return Ok(AxxbOut::Refused { reason: why.clone() }),
        Verification::Solved {
            solution,
            report,
            comparison,
            labelling_warning,
        } => (solution, report, comparison, labelling_warning),
    };
    let k = &solution.consistency;
    Ok(AxxbOut::Solved(Box::new(AxxbSolvedOut {
        method: solution.method.clone(),
        flange_from_camera: tc("flange", "camera", &solution.x, solution.covariance.as_ref())?,
        base_from_board: t("base", "board", &k.y)?,
        residuals: ResidualsOut {
            rms_rotation_deg: k.rms_rotation_deg,
            rms_translation: k.rms_translation,
            configurations: k
                .pairs
                .iter()
                .map(|p| DeviationOut {
                    configuration: p.id.clone(),
                    rotation_deg: p.rotation_deg,
                    translation: p.translation,
                })
                .collect(),
        },
        checks: ChecksOut {
            stations: report.stations,
            motions: report.motions,
            rotating_motions: report.rotating_motions,
            independent_rotating_motions: report.independent_rotating_motions,
            axis_spread_deg: report.axis_spread_deg,
            warnings: report.warnings.clone(),
        },
        static_minus_traditional: DifferenceOut {
            rotation_deg: c.rotation_deg,
            relative_rotvec: [c.relative_rotvec.x, c.relative_rotvec.y, c.relative_rotvec.z],
            translation_diff: [c.translation_diff.x, c.translation_diff.y, c.translation_diff.z],
            translation_norm: c.translation_norm,
        },
        stated_errors: solution.noise.and_then(|n| n.stated).map(|c| StatedErrorsOut {
            chi2: c.chi2,
            dof: c.dof,
            explained: c.explained,
        }),
        warning: labelling_warning.clone(),
    })))
}

/// The whole document; fails (exit 1) naming the first result with a non-finite number.
pub fn results(r: &RunResult) -> Result<RunResults> {
    let project = r
        .project
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().to_string());
    let doc = RunResults {
        comment: COMMENT.to_string(),
        project,
        name: r.name.clone(),
        units: MM,
        board: r.board.clone(),
        static_result: static_out(r)?,
        consistency: consistency_out(&r.consistency),
        axxb: axxb(&r.verification)?,
        configurations: r.configurations.iter().map(configuration).collect::<Result<Vec<_>>>()?,
        skipped: r
            .skipped
            .iter()
            .map(|s| SkippedOut {
                configuration: s.configuration.clone(),
                file: s.file.clone(),
                reason: s.reason.clone(),
            })
            .collect(),
        labelling: labelling(&r.labelling),
        camera: camera(&r.camera)?,
        world: world(r)?,
        board_in_world: board_in_world(r)?,
        flange: flange(r)?,
        warnings: r.warnings.clone(),
    };
    crate::io::check_finite_document(&doc)?;
    Ok(doc)
}

/// [`results`] as a JSON value.
pub fn results_json(r: &RunResult) -> Result<serde_json::Value> {
    Ok(serde_json::to_value(results(r)?).expect("results serialize"))
}

/// The consistency test as written (lengths in mm, the document's unit).
fn consistency_out(c: &crate::project::run::Consistency) -> ConsistencyOut {
    ConsistencyOut {
        consistent: c.consistent,
        chi2: c.chi2,
        dof: c.dof,
        limit: c.limit,
        untested: c.untested.clone(),
        configurations: c
            .configurations
            .iter()
            .map(|d| DisagreementOut {
                configuration: d.configuration.clone(),
                rotation_deg: d.rotation_deg,
                translation: d.translation_mm,
                predicted_rotation_deg: d.predicted_rotation_deg,
                predicted_translation: d.predicted_translation_mm,
                chi2: d.chi2,
            })
            .collect(),
    }
}
