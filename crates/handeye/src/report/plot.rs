//! Charts as inline SVG, drawn with plotters' SVG backend (no fonts are read: the text is SVG
//! `<text>` in the browser's sans-serif).

use plotters::coord::ranged1d::{IntoSegmentedCoord, SegmentValue};
use plotters::prelude::*;
pub use plotters::style::RGBColor;

/// Colours used throughout the report.
pub const BLUE_: RGBColor = RGBColor(31, 119, 180);
pub const ORANGE: RGBColor = RGBColor(255, 127, 14);
pub const GREEN_: RGBColor = RGBColor(44, 160, 44);
pub const RED_: RGBColor = RGBColor(214, 39, 40);
pub const PURPLE: RGBColor = RGBColor(148, 103, 189);
pub const GREY: RGBColor = RGBColor(127, 127, 127);
/// A colour per series, cycling.
pub fn palette(i: usize) -> RGBColor {
    [
        BLUE_,
        ORANGE,
        GREEN_,
        RED_,
        PURPLE,
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
    ][i % 9]
}

/// The largest magnitude an axis reaches (a quarter of `f64::MAX`, so that spans and padding
/// stay finite); larger values are drawn at the edge.
const PLOT_MAX: f64 = f64::MAX / 4.0;

/// Something drawn in an x–y chart.
pub enum Item {
    /// Markers: filled or hollow circles, or crosses.
    Points {
        /// Positions.
        pts: Vec<(f64, f64)>,
        /// Colour.
        color: RGBColor,
        /// Radius, px.
        radius: u32,
        /// Circle (filled), ring (hollow) or cross.
        marker: Marker,
        /// Legend text.
        label: Option<String>,
    },
    /// A polyline.
    Line {
        /// Vertices.
        pts: Vec<(f64, f64)>,
        /// Colour.
        color: RGBColor,
        /// Width, px.
        width: u32,
        /// Legend text.
        label: Option<String>,
    },
    /// A text label at a position.
    Text {
        /// Position of the text's top-left.
        at: (f64, f64),
        /// The text.
        text: String,
        /// Colour.
        color: RGBColor,
    },
}

/// Marker shapes.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// Filled circle.
    Dot,
    /// Hollow circle.
    Ring,
    /// Cross.
    Cross,
}

/// An x–y chart.
pub struct Chart {
    /// Caption above the chart.
    pub title: String,
    /// x axis description (with unit).
    pub x_label: String,
    /// y axis description (with unit).
    pub y_label: String,
    /// Size in px.
    pub size: (u32, u32),
    /// The same scale on both axes (for geometry).
    pub equal_aspect: bool,
    /// Fixed ranges; otherwise from the items.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range.
    pub y_range: Option<(f64, f64)>,
    /// Show the y axis downwards (image coordinates): values are drawn negated and labelled
    /// positive.
    pub flip_y: bool,
    /// The items.
    pub items: Vec<Item>,
}

impl Chart {
    /// A chart with automatic ranges.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
        size: (u32, u32),
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            size,
            equal_aspect: false,
            x_range: None,
            y_range: None,
            flip_y: false,
            items: Vec::new(),
        }
    }

    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let mut xs = (f64::INFINITY, f64::NEG_INFINITY);
        let mut ys = (f64::INFINITY, f64::NEG_INFINITY);
        for item in &self.items {
            let pts: &[(f64, f64)] = match item {
                Item::Points { pts, .. } | Item::Line { pts, .. } => pts,
                Item::Text { at, .. } => std::slice::from_ref(at),
            };
            for &(x, y) in pts.iter().filter(|p| p.0.is_finite() && p.1.is_finite()) {
                xs = (xs.0.min(x), xs.1.max(x));
                ys = (ys.0.min(y), ys.1.max(y));
            }
        }
        let pad = |r: (f64, f64)| -> (f64, f64) {
            if !r.0.is_finite() {
                return (-1.0, 1.0);
            }
            // A span that overflows (values near ±1.7e308) made plotters' tick search loop.
            let r = (r.0.clamp(-PLOT_MAX, PLOT_MAX), r.1.clamp(-PLOT_MAX, PLOT_MAX));
            let span = r.1 - r.0;
            let p = if span > 0.0 {
                0.08 * span
            } else {
                r.0.abs().max(1e-3) * 0.1
            };
            (r.0 - p, r.1 + p)
        };
        let mut x = self.x_range.unwrap_or_else(|| pad(xs));
        let mut y = self.y_range.unwrap_or_else(|| pad(ys));
        if self.equal_aspect {
            // Same units per pixel on both axes, from the plot area's size.
            let (w, h) = self.plot_area();
            let sx = (x.1 - x.0) / w;
            let sy = (y.1 - y.0) / h;
            if sx > sy {
                let c = 0.5 * (y.0 + y.1);
                let half = 0.5 * sx * h;
                y = (c - half, c + half);
            } else {
                let c = 0.5 * (x.0 + x.1);
                let half = 0.5 * sy * w;
                x = (c - half, c + half);
            }
        }
        (x, y)
    }

    fn plot_area(&self) -> (f64, f64) {
        (
            (self.size.0 as f64 - Y_AREA as f64 - 2.0 * MARGIN as f64).max(10.0),
            (self.size.1 as f64 - X_AREA as f64 - 2.0 * MARGIN as f64 - CAPTION as f64).max(10.0),
        )
    }

    /// The SVG text.
    pub fn svg(&self) -> String {
        let mut buf = String::new();
        if let Err(e) = self.draw(&mut buf) {
            return failed(&self.title, &e);
        }
        buf
    }

    fn draw(&self, buf: &mut String) -> Result<(), String> {
        let ((x0, x1), (y0, y1)) = self.ranges();
        let flip = if self.flip_y { -1.0 } else { 1.0 };
        let (y0, y1) = if self.flip_y { (-y1, -y0) } else { (y0, y1) };
        let root = SVGBackend::with_string(buf, self.size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&self.title, ("sans-serif", 14))
            .margin(MARGIN)
            .x_label_area_size(X_AREA)
            .y_label_area_size(Y_AREA)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| e.to_string())?;
        let y_fmt = |v: &f64| format_tick(flip * *v);
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 11))
            .light_line_style(RGBColor(238, 238, 238))
            .x_label_formatter(&|v| format_tick(*v))
            .y_label_formatter(&y_fmt)
            .x_labels(6)
            .y_labels(6)
            .draw()
            .map_err(|e| e.to_string())?;
        let mut legend = false;
        let map = |pts: &[(f64, f64)]| -> Vec<(f64, f64)> {
            pts.iter()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .map(|&(x, y)| (x, flip * y))
                .collect()
        };
        for item in &self.items {
            match item {
                Item::Points {
                    pts,
                    color,
                    radius,
                    marker,
                    label,
                } => {
                    let (c, r, m) = (*color, *radius, *marker);
                    let style = match m {
                        Marker::Dot => c.filled(),
                        _ => c.stroke_width(1),
                    };
                    let pts = map(pts);
                    if m == Marker::Cross {
                        let anno = chart
                            .draw_series(pts.into_iter().map(|p| Cross::new(p, r, style)))
                            .map_err(|e| e.to_string())?;
                        if let Some(l) = label {
                            legend = true;
                            anno.label(l.as_str())
                                .legend(move |(x, y)| Cross::new((x, y), r.max(3), style));
                        }
                    } else {
                        let anno = chart
                            .draw_series(pts.into_iter().map(|p| Circle::new(p, r, style)))
                            .map_err(|e| e.to_string())?;
                        if let Some(l) = label {
                            legend = true;
                            anno.label(l.as_str())
                                .legend(move |(x, y)| Circle::new((x, y), r.max(3), style));
                        }
                    }
                }
                Item::Line {
                    pts,
                    color,
                    width,
                    label,
                } => {
                    let pts = map(pts);
                    if pts.len() < 2 {
                        continue;
                    }
                    let style = color.stroke_width(*width);
                    let anno = chart
                        .draw_series(std::iter::once(PathElement::new(pts, style)))
                        .map_err(|e| e.to_string())?;
                    if let Some(l) = label {
                        legend = true;
                        anno.label(l.as_str())
                            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], style));
                    }
                }
                Item::Text { at, text, color } => {
                    if !(at.0.is_finite() && at.1.is_finite()) {
                        continue;
                    }
                    let font = ("sans-serif", 11).into_font().color(color);
                    chart
                        .draw_series(std::iter::once(plotters::element::Text::new(
                            text.clone(),
                            (at.0, flip * at.1),
                            font,
                        )))
                        .map_err(|e| e.to_string())?;
                }
            }
        }
        if legend {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(200, 200, 200))
                .label_font(("sans-serif", 11))
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(|e| e.to_string())?;
        }
        root.present().map_err(|e| e.to_string())?;
        Ok(())
    }
}

const MARGIN: u32 = 8;
const X_AREA: u32 = 36;
const Y_AREA: u32 = 58;
const CAPTION: u32 = 22;

/// A tick label: short, without trailing noise.
pub fn format_tick(v: f64) -> String {
    let a = v.abs();
    if a < 1e-10 {
        "0".into()
    } else if a >= 1000.0 {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    } else if a >= 0.01 {
        format!("{v:.3}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    } else {
        format!("{v:.1e}")
    }
}

/// Horizontal bars, one per label; `flagged` bars are red (outliers).
pub fn hbars(title: &str, x_label: &str, labels: &[String], values: &[f64], flagged: &[bool]) -> String {
    let mut buf = String::new();
    let h = 60 + 18 * labels.len() as u32;
    let result = (|| -> Result<(), String> {
        let max = values.iter().copied().filter(|v| v.is_finite()).fold(0.0_f64, f64::max);
        let max = if max > 0.0 { max.min(PLOT_MAX) * 1.12 } else { 1.0 };
        let root = SVGBackend::with_string(&mut buf, (620, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let n = labels.len();
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 14))
            .margin(MARGIN)
            .x_label_area_size(X_AREA)
            .y_label_area_size(150)
            .build_cartesian_2d(0.0..max, (0..n).into_segmented())
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .label_style(("sans-serif", 11))
            .light_line_style(RGBColor(238, 238, 238))
            .disable_y_mesh()
            .y_labels(n.max(1))
            .x_label_formatter(&|v| format_tick(*v))
            .y_label_formatter(&|v| match v {
                SegmentValue::CenterOf(i) | SegmentValue::Exact(i) => labels.get(*i).cloned().unwrap_or_default(),
                SegmentValue::Last => String::new(),
            })
            .draw()
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(values.iter().enumerate().filter(|(_, v)| v.is_finite()).map(|(i, v)| {
                let color = if flagged.get(i).copied().unwrap_or(false) {
                    RED_
                } else {
                    BLUE_
                };
                let mut bar = Rectangle::new(
                    [(0.0, SegmentValue::Exact(i)), (*v, SegmentValue::Exact(i + 1))],
                    color.mix(0.8).filled(),
                );
                bar.set_margin(2, 2, 0, 0);
                bar
            }))
            .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
        Ok(())
    })();
    match result {
        Ok(()) => buf,
        Err(e) => failed(title, &e),
    }
}

/// In place of a chart that could not be drawn: say so (never an empty hole).
fn failed(title: &str, e: &str) -> String {
    format!(
        "<p class=\"note\">The chart “{}” could not be drawn: {}</p>",
        super::html::esc(title),
        super::html::esc(e)
    )
}

/// Points of the ellipse `(p − c)ᵀ Σ⁻¹ (p − c) = k²` of a 2×2 covariance `[[a, b], [b, d]]`.
pub fn ellipse(center: (f64, f64), cov: [[f64; 2]; 2], k: f64) -> Vec<(f64, f64)> {
    let (a, b, d) = (cov[0][0], 0.5 * (cov[0][1] + cov[1][0]), cov[1][1]);
    let mid = 0.5 * (a + d);
    let rad = (0.25 * (a - d) * (a - d) + b * b).sqrt();
    let (l1, l2) = ((mid + rad).max(0.0), (mid - rad).max(0.0));
    let theta = 0.5 * (2.0 * b).atan2(a - d);
    let (c, s) = (theta.cos(), theta.sin());
    (0..=48)
        .map(|i| {
            let phi = i as f64 / 48.0 * std::f64::consts::TAU;
            let (u, v) = (k * l1.sqrt() * phi.cos(), k * l2.sqrt() * phi.sin());
            (center.0 + c * u - s * v, center.1 + s * u + c * v)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ellipse_of_a_diagonal_covariance_has_its_axes() {
        let e = ellipse((1.0, 2.0), [[4.0, 0.0], [0.0, 1.0]], 1.0);
        let max_x = e.iter().map(|p| p.0 - 1.0).fold(f64::MIN, f64::max);
        let max_y = e.iter().map(|p| p.1 - 2.0).fold(f64::MIN, f64::max);
        assert!(
            (max_x - 2.0).abs() < 1e-9 && (max_y - 1.0).abs() < 1e-2,
            "{max_x} {max_y}"
        );
    }

    #[test]
    fn ellipse_of_a_correlated_covariance_lies_on_its_level_set() {
        let cov = [[2.0, 0.8], [0.8, 1.0]];
        let det = cov[0][0] * cov[1][1] - cov[0][1] * cov[1][0];
        for (x, y) in ellipse((0.0, 0.0), cov, 2.0) {
            let q = (cov[1][1] * x * x - 2.0 * cov[0][1] * x * y + cov[0][0] * y * y) / det;
            assert!((q - 4.0).abs() < 1e-9, "{q}");
        }
    }

    #[test]
    fn a_chart_is_one_svg_with_its_title_and_no_nan() {
        let mut c = Chart::new("residuals", "x (px)", "y (px)", (300, 240));
        c.items.push(Item::Points {
            pts: vec![(0.0, 1.0), (f64::NAN, 2.0), (1.0, -1.0)],
            color: BLUE_,
            radius: 2,
            marker: Marker::Dot,
            label: Some("view".into()),
        });
        let s = c.svg();
        assert!(s.starts_with("<svg"), "{}", &s[..s.len().min(200)]);
        assert_eq!(s.matches("<svg").count(), 1);
        assert!(s.contains("residuals"));
        assert!(!s.contains("NaN"));
    }

    #[test]
    fn huge_values_do_not_stall_the_charts() {
        // A results.json with a residual of 1.7e308 made `report` loop for minutes.
        let started = std::time::Instant::now();
        let s = hbars("RMS", "px", &["a".into(), "b".into()], &[1.7e308, 0.2], &[false, false]);
        assert!(s.starts_with("<svg"));
        let mut c = Chart::new("residuals", "x (px)", "y (px)", (300, 240));
        c.items.push(Item::Points {
            pts: vec![(-1.7e308, 1.0), (1.7e308, -1.7e308)],
            color: BLUE_,
            radius: 2,
            marker: Marker::Dot,
            label: None,
        });
        assert!(c.svg().starts_with("<svg"));
        assert!(started.elapsed().as_secs_f64() < 10.0, "{:?}", started.elapsed());
    }

    #[test]
    fn bars_label_every_bar() {
        let s = hbars(
            "RMS",
            "px",
            &["a".into(), "b".into(), "c".into()],
            &[0.1, 0.3, 0.2],
            &[false, true, false],
        );
        assert!(s.starts_with("<svg"));
        // plotters writes each text on its own line inside <text>.
        for l in ["a", "b", "c"] {
            assert!(s.contains(&format!(">\n{l}\n</text>")), "label {l} missing");
        }
    }
}
