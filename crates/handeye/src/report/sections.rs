//! The report's sections, in page order.

use std::fmt::Write as _;
use std::str::FromStr;

use super::ReportOptions;
use super::data::{self, sigmas};
use super::heatmap::HeatMap;
use super::html::{esc, num, vec3};
use super::plot::{self, Chart, Item, Marker};
use crate::camera::crossval::{CrossValidationOut, ProjectionDifferenceOut};
use crate::geometry::{Se3, so3};
use crate::io::TransformOut;
use crate::project::results::{AxxbOut, CameraModelOut, CameraOut, CornersFrom, LabellingOut, RunResults};
use nalgebra::{Matrix3, Point3, Vector3};

/// 95 % of a 2-D normal lies inside k = √χ²₂(0.95) standard ellipses.
const K95_2D: f64 = 2.447_746_830_680_816;

const STYLE: &str = "body{font-family:sans-serif;max-width:1280px;margin:1em auto;padding:0 1em;color:#222;line-height:1.4}\
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:1.6em}h3{font-size:1.05em}\
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ddd;padding:.25em .5em;text-align:right;font-variant-numeric:tabular-nums}\
th{background:#f4f4f4}td.l,th.l{text-align:left}.row{display:flex;flex-wrap:wrap;gap:8px;align-items:flex-start}\
figure{margin:0}figcaption{font-size:.85em;color:#555;max-width:260px}.note{color:#555;font-style:italic}\
ul.warn li{margin:.3em 0}.ok{color:#2a7a2a}.bad{color:#b00}nav a{margin-right:1em}code{background:#f4f4f4;padding:0 .2em}";

/// The whole page.
pub fn page(doc: &RunResults, options: &ReportOptions) -> String {
    let title = match &doc.name {
        Some(n) => format!("Hand-eye calibration report: {n}"),
        None => "Hand-eye calibration report".to_string(),
    };
    let mut h = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{}</h1>\n",
        esc(&title),
        esc(&title)
    );
    h += "<nav><a href=\"#result\">Result</a><a href=\"#budget\">Error budget</a><a href=\"#warnings\">Warnings</a><a href=\"#comparison\">Static vs AX=XB</a>\
          <a href=\"#configurations\">Configurations</a><a href=\"#frames\">Frames</a><a href=\"#camera\">Camera</a>\
          <a href=\"#images\">Images</a><a href=\"#measurements\">Probe fits</a></nav>\n";
    h += &result(doc);
    h += &budget(doc);
    h += &warnings(doc);
    h += &comparison(doc);
    h += &configurations(doc);
    h += &frames(doc);
    h += &camera(doc);
    h += &images(doc, options);
    h += &measurements(doc);
    let _ = write!(
        h,
        "<footer><p class=\"note\">Written by handeye {} from results.json. This file is self-contained: \
         no scripts, fonts or images from elsewhere. Lengths in mm, angles in degrees unless stated; \
         rotation vectors (Rodrigues, θ·axis) in radians.</p></footer>\n</body>\n</html>\n",
        env!("CARGO_PKG_VERSION")
    );
    h
}

fn rotvec_deg_angle(t: &Se3) -> f64 {
    so3::angle(&t.rotation).to_degrees()
}

fn sigma_cells(v: Option<([f64; 3], [f64; 3])>) -> String {
    match v {
        Some((r, t)) => format!("<td>{}</td><td>{}</td>", vec3(&r, 4), vec3(&t, 3)),
        None => "<td class=\"note\">not in results.json</td><td class=\"note\">not in results.json</td>".into(),
    }
}

fn result(doc: &RunResults) -> String {
    let st = &doc.static_result;
    let fc = &st.flange_from_camera;
    let mut h = "<section id=\"result\"><h2>Result: flange_from_camera</h2>\n".to_string();
    let _ = writeln!(
        h,
        "<p>Project <code>{}</code>, board <code>{}</code>, lengths in {}. \
         <code>flange_from_camera</code> maps camera coordinates to flange coordinates (the camera's pose on the flange), \
         the {} mean over {} configuration(s) of the static method (paper eq. 4).</p>",
        esc(&doc.project),
        esc(&doc.board),
        esc(doc.units.name()),
        esc(&st.method),
        doc.configurations.len()
    );
    {
        let t = fc.se3_mm();
        let w = t.rotvec();
        let _ = writeln!(
            h,
            "<table><tr><th class=\"l\"></th><th>rotation vector (rad)</th><th>angle (°)</th><th>translation (mm)</th>\
             <th>1σ rotation (°)</th><th>1σ translation (mm)</th></tr>\
             <tr><td class=\"l\">flange_from_camera</td><td>{}</td><td>{:.4}</td><td>{}</td>{}</tr></table>",
            vec3(&[w.x, w.y, w.z], 6),
            rotvec_deg_angle(&t),
            vec3(&[t.translation.x, t.translation.y, t.translation.z], 3),
            sigma_cells(sigmas(fc))
        );
    }
    if sigmas(fc).is_none() {
        h += "<p class=\"note\">results.json has no covariance for the mean: its uncertainty is not shown. \
              The spread of the configurations below is an empirical check.</p>\n";
    }
    let _ = writeln!(
        h,
        "<p>Spread of the configurations about the mean: RMS {}° in rotation, {} mm in translation.</p>",
        num(Some(st.spread.rms_rotation_deg), 4),
        num(Some(st.spread.rms_translation), 3)
    );
    h + "</section>\n"
}

/// The static result's error budget: each source's 1σ share (the norm of its per-axis σ), one
/// chart for rotation and one for translation, the per-axis table, and what was left out.
fn budget(doc: &RunResults) -> String {
    let b = &doc.static_result.uncertainty_budget;
    let mut h = "<section id=\"budget\"><h2>Error budget of the static result</h2>\n".to_string();
    let rows: Vec<(String, [f64; 3], [f64; 3])> = b
        .contributions
        .iter()
        .map(|c| (c.source.clone(), c.std_rotation_deg, c.std_translation))
        .collect();
    if rows.is_empty() {
        h += "<p class=\"note\">results.json has no error budget (no source had a covariance).</p>\n";
        return h + "</section>\n";
    }
    h += "<p>Each independent error source's share of the mean's 1σ (first order; a source every configuration \
          shares — the block, the board's placement, the flange frame, the intrinsics — counts once, since averaging \
          does not remove it). The bars are the norm of the per-axis σ; the shares add in quadrature.</p>\n<div class=\"row\">";
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    for (title, unit, pick) in [
        ("Rotation, by source", "1σ (°)", 1usize),
        ("Translation, by source", "1σ (mm)", 2usize),
    ] {
        let mut bars: Vec<(String, f64)> = rows
            .iter()
            .map(|(name, r, t)| (name.clone(), norm(if pick == 1 { r } else { t })))
            .collect();
        // Largest at the top (the chart's first bar is at the bottom).
        bars.sort_by(|a, b| a.1.total_cmp(&b.1));
        // The chart's label column holds about 26 characters; the table below has the full names.
        let labels: Vec<String> = bars
            .iter()
            .map(|(n, _)| match n.char_indices().nth(25) {
                Some((i, _)) => format!("{}…", &n[..i]),
                None => n.clone(),
            })
            .collect();
        let values: Vec<f64> = bars.iter().map(|(_, v)| *v).collect();
        h += &plot::hbars(title, unit, &labels, &values, &[]);
    }
    h += "</div>\n<table><tr><th class=\"l\">source</th><th>1σ rotation x, y, z (°)</th><th>1σ translation x, y, z (mm)</th></tr>\n";
    for (name, r, t) in &rows {
        let _ = writeln!(
            h,
            "<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td></tr>",
            esc(name),
            vec3(r, 4),
            vec3(t, 3)
        );
    }
    h += "</table>\n";
    let omitted = &b.omitted;
    if !omitted.is_empty() {
        h += "<p>Not in the budget (no uncertainty was given for them, so the σ above is too small by their share):</p><ul>";
        for o in omitted {
            let _ = write!(h, "<li>{}</li>", esc(o));
        }
        h += "</ul>\n";
    }
    h + "</section>\n"
}

/// Every warning in the document, in words.
pub fn warning_list(doc: &RunResults) -> Vec<String> {
    let mut out: Vec<String> = doc.warnings.clone();
    for s in &doc.skipped {
        out.push(format!(
            "{} ({}) was left out: {}",
            if s.configuration == "intrinsics" {
                "An intrinsics image".to_string()
            } else {
                format!("Configuration {}", s.configuration)
            },
            s.file,
            s.reason
        ));
    }
    match &doc.axxb {
        AxxbOut::Absent { reason } => out.push(format!("The AX=XB verification did not run: {reason}.")),
        AxxbOut::Refused { reason } => out.push(format!(
            "The AX=XB verification refused the robot data (no number is given rather than a wrong one): {reason}."
        )),
        AxxbOut::Solved(ax) => {
            out.extend(ax.checks.warnings.iter().map(|w| format!("AX=XB: {w}")));
            out.extend(ax.warning.clone());
        }
    }
    if doc.labelling == LabellingOut::Unchecked {
        out.push(
            "The board looks the same after a half turn and there is only one configuration: nothing checks that corner (0, 0) is the corner world_from_board refers to."
                .into(),
        );
    }
    for c in &doc.configurations {
        let name = &c.name;
        let pa = &c.board_pose.planar_ambiguity;
        if pa.ambiguous {
            out.push(format!(
                "Configuration {name}: the board pose has a second solution almost as good (RMS {} px): the board is seen too face-on for a certain pose.",
                num(pa.second_rms_px, 3)
            ));
        }
    }
    out
}

fn warnings(doc: &RunResults) -> String {
    let list = warning_list(doc);
    let mut h = "<section id=\"warnings\"><h2>Warnings</h2>\n".to_string();
    if list.is_empty() {
        h += "<p class=\"ok\">No warnings: every check passed.</p>\n";
    } else {
        let _ = write!(
            h,
            "<p>{} warning(s). Each says what was found and what it means.</p>\n<ul class=\"warn\">\n",
            list.len()
        );
        for w in &list {
            let _ = writeln!(h, "<li>{}</li>", esc(w));
        }
        h += "</ul>\n";
    }
    h + "</section>\n"
}

fn comparison(doc: &RunResults) -> String {
    let mut h = "<section id=\"comparison\"><h2>Static method against AX=XB (paper Table II)</h2>\n".to_string();
    let ax = match &doc.axxb {
        AxxbOut::Solved(ax) => ax,
        AxxbOut::Absent { reason } | AxxbOut::Refused { reason } => {
            let status = if matches!(doc.axxb, AxxbOut::Absent { .. }) {
                "absent"
            } else {
                "refused"
            };
            let _ = write!(
                h,
                "<p class=\"note\">No AX=XB result ({}): {}.</p>\n</section>\n",
                esc(status),
                esc(reason)
            );
            return h;
        }
    };
    h += "<p>The traditional route solves AX=XB from the robot's poses (forward kinematics) and the board poses; \
          the static route needs no robot model. Their difference is the paper's Table II.</p>\n";
    let st_fc = &doc.static_result.flange_from_camera;
    let ax_fc = &ax.flange_from_camera;
    let st_sig = sigmas(st_fc);
    let ax_sig = sigmas(ax_fc);
    h += "<table><tr><th class=\"l\">flange_from_camera</th><th>rotation vector (rad)</th><th>translation (mm)</th>\
          <th>1σ rotation (°)</th><th>1σ translation (mm)</th></tr>\n";
    for (label, v, sig) in [
        ("static (this project)".to_string(), st_fc, st_sig),
        (format!("AX=XB ({})", ax.method), ax_fc, ax_sig),
    ] {
        {
            let t = v.se3_mm();
            let w = t.rotvec();
            let _ = writeln!(
                h,
                "<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td>{}</tr>",
                esc(&label),
                vec3(&[w.x, w.y, w.z], 6),
                vec3(&[t.translation.x, t.translation.y, t.translation.z], 3),
                sigma_cells(sig)
            );
        }
    }
    h += "</table>\n";
    let d = &ax.static_minus_traditional;
    let diff_sigma = match (st_sig, ax_sig) {
        (Some((_, a)), Some((_, b))) => Some([0, 1, 2].map(|i| (a[i] * a[i] + b[i] * b[i]).sqrt())),
        _ => None,
    };
    h += "<table><tr><th class=\"l\">static − AX=XB</th><th>rotation (°)</th><th>translation difference (mm)</th>\
          <th>distance (mm)</th><th>1σ of the difference (mm)</th></tr>\n";
    let _ = writeln!(
        h,
        "<tr><td class=\"l\">this project</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
        num(Some(d.rotation_deg), 4),
        vec3(&d.translation_diff, 3),
        num(Some(d.translation_norm), 3),
        diff_sigma.map_or("<span class=\"note\">not in results.json</span>".into(), |s| vec3(
            &s, 3
        ))
    );
    h += "<tr><td class=\"l\">the paper (Table II)</td><td>1.14</td><td>[−0.48, −1.50, −0.90]</td><td>1.81</td><td class=\"note\">not published</td></tr>\n</table>\n";
    if diff_sigma.is_some() {
        h += "<p class=\"note\">σ of the difference treats the two results as independent.</p>\n";
    }
    let res = &ax.residuals;
    let _ = writeln!(
        h,
        "<p>AX=XB residuals: RMS {}° / {} mm over {} configurations; {} stations, {} motions ({} independent rotating), \
         rotation axes spread {}°.</p>",
        num(Some(res.rms_rotation_deg), 4),
        num(Some(res.rms_translation), 3),
        res.configurations.len(),
        ax.checks.stations,
        ax.checks.motions,
        ax.checks.independent_rotating_motions,
        num(Some(ax.checks.axis_spread_deg), 1)
    );
    h + "</section>\n"
}

/// Each configuration's deviation from the mean: rotation ω = log(R·R̄ᵀ) (deg) and translation
/// t − t̄ (mm), with their covariances (deg², mm²).
struct Deviation {
    name: String,
    rot: Vector3<f64>,
    trans: Vector3<f64>,
    rot_cov: Option<Matrix3<f64>>,
    trans_cov: Option<Matrix3<f64>>,
}

fn deviation(name: &str, v: &TransformOut, mean: &Se3) -> Deviation {
    let t = v.se3_mm();
    let c = v.covariance_mm();
    Deviation {
        name: name.to_string(),
        rot: so3::log(&(t.rotation * mean.rotation.inverse())).map(f64::to_degrees),
        trans: t.translation - mean.translation,
        rot_cov: c.as_ref().map(data::rotation_covariance_deg),
        trans_cov: c.as_ref().map(|c| data::translation_covariance(c, &t.translation)),
    }
}

fn sub2(m: &Matrix3<f64>, i: usize, j: usize) -> [[f64; 2]; 2] {
    [[m[(i, i)], m[(i, j)]], [m[(j, i)], m[(j, j)]]]
}

fn deviation_charts(devs: &[Deviation], rotation: bool) -> String {
    let axes = ["x", "y", "z"];
    let unit = if rotation { "°" } else { "mm" };
    let mut h = "<div class=\"row\">".to_string();
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        let mut c = Chart::new(
            format!(
                "{} {}–{}",
                if rotation { "rotation" } else { "translation" },
                axes[i],
                axes[j]
            ),
            format!("{} ({unit})", axes[i]),
            format!("{} ({unit})", axes[j]),
            (330, 300),
        );
        c.equal_aspect = true;
        for (k, d) in devs.iter().enumerate() {
            let (p, cov) = if rotation {
                (d.rot, d.rot_cov)
            } else {
                (d.trans, d.trans_cov)
            };
            let color = if d.name == "mean" { plot::GREY } else { plot::palette(k) };
            c.items.push(Item::Points {
                pts: vec![(p[i], p[j])],
                color,
                radius: 4,
                marker: if d.name == "mean" { Marker::Cross } else { Marker::Dot },
                label: Some(d.name.clone()),
            });
            if let Some(cov) = cov {
                c.items.push(Item::Line {
                    pts: plot::ellipse((p[i], p[j]), sub2(&cov, i, j), K95_2D),
                    color,
                    width: 1,
                    label: None,
                });
            }
        }
        let _ = write!(h, "<figure>{}</figure>", c.svg());
    }
    h + "</div>\n"
}

fn configurations(doc: &RunResults) -> String {
    let mut h = "<section id=\"configurations\"><h2>Each configuration and the mean</h2>\n".to_string();
    h += "<p>Each configuration gives one estimate of flange_from_camera by the static chain (eq. 4); the result is their mean. \
          “From the mean” is the rotation angle and distance of each estimate from the mean.</p>\n";
    let mean = doc.static_result.flange_from_camera.se3_mm();
    let spread = &doc.static_result.spread.configurations;
    h += "<table><tr><th class=\"l\">configuration</th><th class=\"l\">image</th><th>corners</th><th>board RMS (px)</th>\
          <th>markers RMS (mm)</th><th>rotation vector (rad)</th><th>translation (mm)</th><th>from the mean</th>\
          <th>1σ rotation (°)</th><th>1σ translation (mm)</th></tr>\n";
    let mut devs = Vec::new();
    for c in &doc.configurations {
        let name = c.name.as_str();
        let fc = &c.flange_from_camera;
        let t = fc.se3_mm();
        let w = t.rotvec();
        let from_mean = spread.iter().find(|s| s.configuration == name).map_or("–".into(), |s| {
            format!("{}° / {} mm", num(Some(s.rotation_deg), 4), num(Some(s.translation), 3))
        });
        let _ = writeln!(
            h,
            "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>{}</tr>",
            esc(name),
            esc(&c.image),
            c.detection.corners,
            num(Some(c.board_pose.rms_px), 4),
            c.flange_markers.rms.map_or("given".into(), |v| format!("{v:.4}")),
            vec3(&[w.x, w.y, w.z], 6),
            vec3(&[t.translation.x, t.translation.y, t.translation.z], 3),
            from_mean,
            sigma_cells(sigmas(fc))
        );
        devs.push(deviation(name, fc, &mean));
    }
    h += "</table>\n";
    devs.push(deviation("mean", &doc.static_result.flange_from_camera, &mean));
    let any_cov = devs.iter().any(|d| d.trans_cov.is_some());
    let _ = write!(
        h,
        "<h3>Estimates about the mean, with uncertainty</h3>\n<p>Each dot is one configuration's estimate relative to the mean \
         (rotation ω = log(R·R̄ᵀ) in degrees, translation t − t̄ in mm, axes of the flange frame), the cross the mean. {}</p>\n",
        if any_cov {
            "Each ellipse is the 95 % region of that estimate's first-order covariance projected onto the plane (2.45 σ); \
             an estimate without an ellipse has no covariance in results.json."
        } else {
            "results.json has no covariances, so no uncertainty ellipses are drawn."
        }
    );
    h += &deviation_charts(&devs, false);
    h += &deviation_charts(&devs, true);
    h + "</section>\n"
}

/// A frame to draw: name, tracker_from_frame (the tracker's own frame is not drawn: it is metres
/// away from the cell).
struct Frame {
    name: String,
    pose: Se3,
}

fn frames(doc: &RunResults) -> String {
    let mut h = "<section id=\"frames\"><h2>Frames in 3-D</h2>\n".to_string();
    let mut list = vec![Frame {
        name: "world (block)".into(),
        pose: doc.world.tracker_from_world.se3_mm(),
    }];
    let board = Some(doc.board_in_world.tracker_from_board.se3_mm());
    if let Some(t) = board {
        list.push(Frame {
            name: "board".into(),
            pose: t,
        });
    }
    let mut sight = Vec::new();
    for c in &doc.configurations {
        let name = &c.name;
        let tf = c.tracker_from_flange.se3_mm();
        list.push(Frame {
            name: format!("flange {name}"),
            pose: tf,
        });
        let cam = tf * c.flange_from_camera.se3_mm();
        if let Some(b) = board {
            sight.push((cam.translation, b.translation));
        }
        list.push(Frame {
            name: format!("camera {name}"),
            pose: cam,
        });
    }
    let outline: Vec<Vector3<f64>> = match (crate::board::BoardSpec::from_str(&doc.board), board) {
        (Ok(spec), Some(b)) => match spec.square() {
            Ok(sq) => {
                let (w, hh) = ((spec.cols as f64 - 1.0) * sq, (spec.rows as f64 - 1.0) * sq);
                [(0.0, 0.0), (w, 0.0), (w, hh), (0.0, hh), (0.0, 0.0)]
                    .iter()
                    .map(|&(x, y)| b.transform_point(&Point3::new(x, y, 0.0)).coords)
                    .collect()
            }
            Err(_) => Vec::new(),
        },
        _ => Vec::new(),
    };
    // Axis length: a tenth of the scene, at least 20 mm.
    let extent = list
        .iter()
        .flat_map(|a| {
            list.iter()
                .map(move |b| (a.pose.translation - b.pose.translation).norm())
        })
        .fold(0.0_f64, f64::max);
    let len = (0.1 * extent).max(20.0);
    let tracker_distance = board.map_or(String::new(), |b| {
        format!(
            " The tracker itself (the origin) is {:.0} mm from the board, outside these views.",
            b.translation.norm()
        )
    });
    let _ = write!(
        h,
        "<p>Every frame in tracker coordinates (mm), seen from three sides: x axes red, y green, z blue, {len:.0} mm long. \
         The board's outline is its corner grid; grey lines join each camera to the board (its line of sight). \
         Top looks along the tracker's −z, front along +y, side along −x.{}</p>\n<div class=\"row\">",
        tracker_distance
    );
    for (title, i, j) in [("top (x–y)", 0, 1), ("front (x–z)", 0, 2), ("side (y–z)", 1, 2)] {
        let axes = ["x", "y", "z"];
        let mut c = Chart::new(
            title,
            format!("tracker {} (mm)", axes[i]),
            format!("tracker {} (mm)", axes[j]),
            (400, 400),
        );
        c.equal_aspect = true;
        for (a, b) in &sight {
            c.items.push(Item::Line {
                pts: vec![(a[i], a[j]), (b[i], b[j])],
                color: plot::RGBColor(190, 190, 190),
                width: 1,
                label: None,
            });
        }
        if !outline.is_empty() {
            c.items.push(Item::Line {
                pts: outline.iter().map(|p| (p[i], p[j])).collect(),
                color: plot::PURPLE,
                width: 2,
                label: None,
            });
        }
        for fr in &list {
            let o = fr.pose.translation;
            for (k, color) in [plot::RED_, plot::GREEN_, plot::BLUE_].into_iter().enumerate() {
                let tip = o + fr.pose.rotation * Vector3::ith(k, len);
                c.items.push(Item::Line {
                    pts: vec![(o[i], o[j]), (tip[i], tip[j])],
                    color,
                    width: 2,
                    label: None,
                });
            }
            c.items.push(Item::Points {
                pts: vec![(o[i], o[j])],
                color: plot::RGBColor(0, 0, 0),
                radius: 2,
                marker: Marker::Dot,
                label: None,
            });
            c.items.push(Item::Text {
                at: (o[i], o[j]),
                text: fr.name.clone(),
                color: plot::RGBColor(40, 40, 40),
            });
        }
        let _ = write!(h, "<figure>{}</figure>", c.svg());
    }
    h + "</div>\n</section>\n"
}

/// One image's view: name, image size, corners, residuals, whether from a corner file.
struct View {
    name: String,
    corners: Vec<(f64, f64)>,
    /// The ChArUco ids of the corners (ChArUco boards only).
    ids: Option<Vec<usize>>,
    residuals: Vec<(f64, f64)>,
    rms: Option<f64>,
    outlier: bool,
    from_corner_file: bool,
    configuration: bool,
}

fn pairs(list: &[[f64; 2]]) -> Vec<(f64, f64)> {
    list.iter().map(|p| (p[0], p[1])).collect()
}

fn views(doc: &RunResults) -> Vec<View> {
    let mut out: Vec<View> = doc
        .camera
        .views
        .iter()
        .map(|v| View {
            name: v.image.clone(),
            corners: pairs(&v.corners_px),
            ids: v.corner_ids.clone(),
            residuals: pairs(&v.residuals_px),
            rms: Some(v.rms_px),
            outlier: v.outlier,
            from_corner_file: v.corners_from == CornersFrom::CornerFile,
            configuration: false,
        })
        .collect();
    out.extend(doc.configurations.iter().map(|c| View {
        name: c.image.clone(),
        corners: pairs(&c.detection.corners_px),
        ids: c.detection.corner_ids.clone(),
        residuals: pairs(&c.board_pose.residuals_px),
        rms: Some(c.board_pose.rms_px),
        outlier: false,
        from_corner_file: c.detection.corners_from == CornersFrom::CornerFile,
        configuration: true,
    }));
    out
}

/// Ids as sorted ranges: `0–5, 7, 9–11`.
fn id_ranges(ids: &[usize]) -> String {
    let mut sorted = ids.to_vec();
    sorted.sort_unstable();
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for id in sorted {
        match runs.last_mut() {
            Some(run) if id == run.1 + 1 => run.1 = id,
            _ => runs.push((id, id)),
        }
    }
    let text: Vec<String> = runs
        .iter()
        .map(|&(a, b)| if a == b { a.to_string() } else { format!("{a}–{b}") })
        .collect();
    text.join(", ")
}

fn short(name: &str) -> String {
    name.rsplit('/').next().unwrap_or(name).to_string()
}

fn camera(doc: &RunResults) -> String {
    let mut h = intrinsics_table(&doc.camera);
    if let Some(cv) = &doc.camera.cross_validation {
        h += &cross_validation(cv, &doc.camera.camera);
    }
    let vs = views(doc);
    if vs.is_empty() {
        return h + "</section>\n";
    }
    h += &rms_bars(&vs);
    h += &residual_scatter(&vs);
    h += &coverage(&doc.camera.camera, &vs);
    h + "</section>\n"
}

/// The section's heading and the intrinsics with their σ.
fn intrinsics_table(cam: &CameraOut) -> String {
    let mut h = "<section id=\"camera\"><h2>Camera</h2>\n".to_string();
    let model = &cam.camera;
    let k = &model.camera_matrix;
    let sd = |n: &str| cam.std_dev.as_ref().and_then(|s| s.get(n).copied());
    let size = |v: Option<u32>| v.map_or("null".to_string(), |v| v.to_string());
    let _ = writeln!(
        h,
        "<p>Intrinsics {} ({} × {} px), reprojection RMS {} px. σ from the calibration's covariance where it has one.</p>",
        if cam.source == "images" {
            "calibrated from the images below (Zhang, then Levenberg–Marquardt)"
        } else {
            "read from a camera file"
        },
        size(model.image_width),
        size(model.image_height),
        num(cam.rms_px, 4)
    );
    h += "<table><tr><th class=\"l\">parameter</th><th>value</th><th>1σ</th></tr>\n";
    let mut params: Vec<(&str, Option<f64>)> = vec![
        ("fx", Some(k[0][0])),
        ("fy", Some(k[1][1])),
        ("cx", Some(k[0][2])),
        ("cy", Some(k[1][2])),
    ];
    let dnames: &[&str] = match crate::camera::DistortionModel::from_name(&model.distortion_model) {
        Some(m @ crate::camera::DistortionModel::Fisheye) => m.coefficient_names(),
        _ => &["k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"],
    };
    for (i, d) in model.dist_coeffs.iter().enumerate() {
        params.push((dnames.get(i).copied().unwrap_or("d"), Some(*d)));
    }
    for (n, v) in params {
        let unit = if n.starts_with('f') || n.starts_with('c') {
            " px"
        } else {
            ""
        };
        let _ = writeln!(
            h,
            "<tr><td class=\"l\">{n}{unit}</td><td>{}</td><td>{}</td></tr>",
            num(v, 6),
            num(sd(n), 6)
        );
    }
    h += "</table>\n";
    h
}

/// The split-half cross-validation of the σ: z per parameter with the verdict, and the
/// projection difference of the halves as a heat map over the image.
fn cross_validation(cv: &CrossValidationOut, model: &CameraModelOut) -> String {
    let mut h = "<h3 id=\"cross-validation\">Split-half cross-validation of the σ</h3>\n".to_string();
    let _ = writeln!(
        h,
        "<p>{} random halvings (seed {}) of the intrinsics images into two halves, each calibrated with the same \
         options; per parameter z = (p₁ − p₂)/√(σ₁² + σ₂²) with each half's σ ({}). Where the σ are honest the RMS z \
         is about 1 and |z| &gt; 2 in about 5 % of the halvings; the halvings reuse the same images, so one \
         calibration's RMS z scatters (0.6–1.8 on a simulated cell where the σ are honest).</p>",
        cv.halvings,
        cv.seed,
        esc(&cv.covariance)
    );
    let _ = writeln!(
        h,
        "<p class=\"{}\">{}</p>",
        if cv.verdict.explained { "ok" } else { "bad" },
        esc(&cv.verdict.text)
    );
    h += "<table><tr><th class=\"l\">parameter</th><th>RMS z</th><th>max |z|</th><th>|z| &gt; 2</th></tr>\n";
    for p in &cv.parameters {
        let flag = if p.rms_z > crate::camera::crossval::EXPLAINED_RMS_Z {
            " class=\"bad\""
        } else {
            ""
        };
        let _ = writeln!(
            h,
            "<tr><td class=\"l\">{}</td><td{flag}>{}</td><td>{}</td><td>{} %</td></tr>",
            esc(&p.name),
            num(Some(p.rms_z), 2),
            num(Some(p.max_abs_z), 2),
            num(Some(100.0 * p.fraction_over_2), 0)
        );
    }
    h += "</table>\n";
    h + &projection_map(&cv.projection_difference, model)
}

/// The projection difference of the halves, RMS over the halvings per grid cell, over the image.
fn projection_map(d: &ProjectionDifferenceOut, model: &CameraModelOut) -> String {
    let size = (model.image_width.unwrap_or(0), model.image_height.unwrap_or(0));
    let map = HeatMap {
        title: "projection difference of the halves (RMS over the halvings)",
        image_size: size,
        u_px: &d.u_px,
        v_px: &d.v_px,
        values: &d.rms_px,
        unit: "px",
    };
    format!(
        "<figure id=\"projection-difference\">{}<figcaption style=\"max-width:640px\">Each pixel of a {}×{} grid mapped \
         through one half's camera to a ray and back through the other's, RMS over the halvings (px): median {} px, \
         max {} px over all halvings. No rotation between the halves' camera frames is fitted, so this is an upper \
         bound; it is large where the images have no corners, since there both models extrapolate. Grey: a camera \
         has no ray or no image for that pixel.</figcaption></figure>\n",
        map.svg(),
        d.columns,
        d.rows,
        num(Some(d.median_px), 3),
        num(Some(d.max_px), 3)
    )
}

/// RMS reprojection error per view, outliers in red.
fn rms_bars(vs: &[View]) -> String {
    let mut h = String::new();
    let labels: Vec<String> = vs
        .iter()
        .map(|v| {
            if v.configuration {
                format!("{} (config.)", short(&v.name))
            } else {
                short(&v.name)
            }
        })
        .collect();
    let rms: Vec<f64> = vs.iter().map(|v| v.rms.unwrap_or(f64::NAN)).collect();
    let flagged: Vec<bool> = vs.iter().map(|v| v.outlier).collect();
    h += "<h3>Reprojection RMS per view</h3>\n<p>Intrinsics images (their residuals from the calibration) and the \
          configurations' images (from their board pose). Red: flagged as an outlier view.</p>\n";
    h += &plot::hbars("RMS reprojection error per view", "RMS (px)", &labels, &rms, &flagged);
    h
}

/// Each view's corner residuals, one plot per view on a common scale.
fn residual_scatter(vs: &[View]) -> String {
    let with_res: Vec<&View> = vs.iter().filter(|v| !v.residuals.is_empty()).collect();
    let mut h = "\n<h3>Corner residuals per view</h3>\n".to_string();
    if with_res.is_empty() {
        h += "<p class=\"note\">results.json has no per-corner residuals (written by an older handeye).</p>\n";
    } else {
        let m = with_res
            .iter()
            .flat_map(|v| v.residuals.iter())
            .map(|r| r.0.abs().max(r.1.abs()))
            .fold(0.0_f64, f64::max)
            * 1.1;
        let m = if m > 0.0 { m } else { 1.0 };
        let _ = write!(
            h,
            "<p>Residual = projected − detected position of each corner (px), one plot per view, all on the same scale \
             (±{} px). A pattern rather than a round cloud points at a wrong model or a bad detection.</p>\n<div class=\"row\">",
            plot::format_tick(m)
        );
        for v in &with_res {
            let mut c = Chart::new(short(&v.name), "x (px)", "y (px)", (220, 220));
            c.x_range = Some((-m, m));
            c.y_range = Some((-m, m));
            c.items.push(Item::Points {
                pts: v.residuals.clone(),
                color: if v.outlier { plot::RED_ } else { plot::BLUE_ },
                radius: 2,
                marker: Marker::Dot,
                label: None,
            });
            let _ = write!(h, "<figure>{}</figure>", c.svg());
        }
        h += "</div>\n";
    }
    h
}

/// Every intrinsics image's corners in image pixels.
fn coverage(model: &CameraModelOut, vs: &[View]) -> String {
    let mut h = "<h3>Corner coverage of the intrinsics images</h3>\n".to_string();
    let intr: Vec<&View> = vs
        .iter()
        .filter(|v| !v.configuration && !v.corners.is_empty())
        .collect();
    let (w, ih) = (
        model.image_width.map_or(0.0, f64::from),
        model.image_height.map_or(0.0, f64::from),
    );
    if intr.is_empty() {
        h += "<p class=\"note\">No intrinsics images with corners in results.json (the camera came from a file, or \
              results.json was written by an older handeye).</p>\n";
    } else {
        h += "<p>Every detected corner of every intrinsics image, in image pixels (origin top-left, y down), one colour per \
              image. Corners should reach the edges and corners of the image, where distortion is largest.</p>\n";
        let mut c = Chart::new("corners of all intrinsics images", "x (px)", "y (px)", (640, 500));
        c.equal_aspect = true;
        c.flip_y = true;
        if w > 0.0 && ih > 0.0 {
            c.x_range = Some((0.0, w));
            c.y_range = Some((0.0, ih));
            c.items.push(Item::Line {
                pts: vec![(0.0, 0.0), (w, 0.0), (w, ih), (0.0, ih), (0.0, 0.0)],
                color: plot::GREY,
                width: 1,
                label: None,
            });
        }
        for (i, v) in intr.iter().enumerate() {
            c.items.push(Item::Points {
                pts: v.corners.clone(),
                color: plot::palette(i),
                radius: 2,
                marker: Marker::Dot,
                label: None,
            });
        }
        let _ = writeln!(h, "<figure>{}</figure>", c.svg());
    }
    h
}

fn images(doc: &RunResults, options: &ReportOptions) -> String {
    let mut h = "<section id=\"images\"><h2>Images with the detected corners</h2>\n".to_string();
    let vs = views(doc);
    h += "<p>Each image scaled down, with its detected corners (green rings); corner (0, 0) is the red dot, and the red \
          line runs to corner (1, 0), along the board's x axis. Corner (0, 0) must be the same physical corner in every \
          configuration.</p>\n";
    let from_file = vs.iter().filter(|v| v.from_corner_file).count();
    if from_file > 0 {
        let _ = writeln!(
            h,
            "<p class=\"note\">{from_file} view(s) took their corners from the project's corner file, not from the image: \
             they are not shown.</p>"
        );
    }
    let shown: Vec<&View> = vs.iter().filter(|v| !v.from_corner_file).collect();
    if shown.is_empty() {
        return h + "</section>\n";
    }
    let Some(root) = &options.image_root else {
        h += "<p class=\"note\">No image folder was given, so there are no thumbnails.</p>\n";
        return h + "</section>\n";
    };
    h += "<div class=\"row\">";
    let mut missing = Vec::new();
    for v in shown {
        let caption = if v.configuration {
            format!("{} (configuration)", v.name)
        } else {
            v.name.clone()
        };
        match thumbnail(&root.join(&v.name), &v.corners, &caption) {
            Ok(svg) => {
                let _ = write!(
                    h,
                    "<figure>{svg}<figcaption>{} · {} corners{} · RMS {} px</figcaption></figure>",
                    esc(&caption),
                    v.corners.len(),
                    v.ids
                        .as_deref()
                        .map_or_else(String::new, |ids| format!(" (ids {})", id_ranges(ids))),
                    num(v.rms, 4)
                );
            }
            Err(why) => missing.push(why),
        }
    }
    h += "</div>\n";
    if !missing.is_empty() {
        let _ = writeln!(
            h,
            "<p class=\"note\">{} image(s) not shown: {}.</p>",
            missing.len(),
            esc(&missing.join("; "))
        );
    }
    h + "</section>\n"
}

#[cfg(feature = "images")]
fn thumbnail(path: &std::path::Path, corners: &[(f64, f64)], caption: &str) -> Result<String, String> {
    super::thumbs::thumbnail(path, corners, caption)
}

#[cfg(not(feature = "images"))]
fn thumbnail(_: &std::path::Path, _: &[(f64, f64)], _: &str) -> Result<String, String> {
    Err("handeye was built without the `images` feature".into())
}

fn measurements(doc: &RunResults) -> String {
    let mut h =
        "<section id=\"measurements\"><h2>Probe measurements: fitted planes, circle and cylinder</h2>\n".to_string();
    h += "<p>The world frame comes from planes fitted to three faces of the block, the flange frame from a plane fitted to \
          its face and a circle (and cylinder) to its rim. Residual = signed distance of each probed point from the fitted \
          shape (mm); crosses are points rejected as outliers.</p>\n";
    let w = &doc.world;
    let fl = &doc.flange;
    let b = &doc.board_in_world;
    let _ = write!(
        h,
        "<table><tr><th class=\"l\">frame</th><th class=\"l\">source</th><th>RMS (mm)</th><th>max (mm)</th><th class=\"l\">notes</th></tr>\n\
         <tr><td class=\"l\">world (block)</td><td class=\"l\">{}</td><td>{}</td><td>{}</td><td class=\"l\">{}</td></tr>\n\
         <tr><td class=\"l\">board</td><td class=\"l\">{}</td><td>{}</td><td>{}</td><td class=\"l\"></td></tr>\n\
         <tr><td class=\"l\">flange</td><td class=\"l\">{}</td><td>{}</td><td>{}</td><td class=\"l\"></td></tr>\n</table>\n",
        esc(&w.source),
        num(w.rms, 4),
        num(w.max_residual, 4),
        match &w.face_angles_deg {
            Some(a) => format!(
                "angles between faces: {}°, {}°, {}°",
                num(Some(a.primary_secondary), 3),
                num(Some(a.primary_tertiary), 3),
                num(Some(a.secondary_tertiary), 3)
            ),
            None => String::new(),
        },
        esc(&b.source),
        num(b.rms, 4),
        num(b.max_residual, 4),
        esc(&fl.source),
        num(fl.rms, 4),
        num(fl.max_residual, 4),
    );
    let fits: Vec<_> = w.fits.iter().chain(&fl.fits).collect();
    if fits.is_empty() {
        h += "<p class=\"note\">No fits in results.json: the frames were given, not probed (or results.json was written by \
              an older handeye).</p>\n";
        return h + "</section>\n";
    }
    h += "<div class=\"row\">";
    for fit in fits {
        let res = &fit.residuals;
        let inl = &fit.inliers;
        let name = &fit.name;
        let mut c = Chart::new(format!("{name} ({})", fit.shape), "point", "residual (mm)", (330, 240));
        let (used, rejected): (Vec<_>, Vec<_>) = res
            .iter()
            .enumerate()
            .map(|(i, r)| ((i + 1) as f64, *r, inl.get(i).copied().unwrap_or(true)))
            .partition(|p| p.2);
        c.items.push(Item::Line {
            pts: vec![(0.0, 0.0), (res.len() as f64 + 1.0, 0.0)],
            color: plot::GREY,
            width: 1,
            label: None,
        });
        c.items.push(Item::Points {
            pts: used.iter().map(|p| (p.0, p.1)).collect(),
            color: plot::BLUE_,
            radius: 3,
            marker: Marker::Dot,
            label: None,
        });
        if !rejected.is_empty() {
            c.items.push(Item::Points {
                pts: rejected.iter().map(|p| (p.0, p.1)).collect(),
                color: plot::RED_,
                radius: 4,
                marker: Marker::Cross,
                label: Some("rejected".into()),
            });
        }
        let _ = write!(h, "<figure>{}</figure>", c.svg());
    }
    h + "</div>\n</section>\n"
}
