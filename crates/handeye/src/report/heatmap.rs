//! A heat map of values on a grid over an image, with its colour scale, as inline SVG drawn with
//! plotters (the report's other charts' backend and fonts).
//!
//! Cells are centred on the grid's pixel coordinates and as wide as the grid's spacing; the image
//! is drawn in image coordinates (origin top-left, v down). The scale runs linearly from the
//! smallest to the largest value (its legend gives them in the unit), through [`colour`], so that
//! the map shows where in the image the values differ; cells without a value are light grey.

use plotters::prelude::*;

use super::plot::{RGBColor, format_tick};

/// A grid of values over an image.
pub struct HeatMap<'a> {
    /// Caption above the map.
    pub title: &'a str,
    /// Image `(width, height)`, px.
    pub image_size: (u32, u32),
    /// Pixel `u` of each column's centre.
    pub u_px: &'a [f64],
    /// Pixel `v` of each row's centre.
    pub v_px: &'a [f64],
    /// Row-major values (`u_px.len() × v_px.len()`), `None` where there is none.
    pub values: &'a [Option<f64>],
    /// The values' unit, for the scale (`px`).
    pub unit: &'a str,
}

/// Sequential colour scale (viridis' anchors at 0, ¼, ½, ¾ and 1, linear between): dark violet
/// at 0, yellow at 1; `t` is clamped to [0, 1].
pub fn colour(t: f64) -> RGBColor {
    const ANCHORS: [(u8, u8, u8); 5] = [
        (68, 1, 84),
        (59, 82, 139),
        (33, 145, 140),
        (94, 201, 98),
        (253, 231, 37),
    ];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let x = t * 4.0;
    let i = (x.floor() as usize).min(3);
    let f = x - i as f64;
    let (a, b) = (ANCHORS[i], ANCHORS[i + 1]);
    let mix = |p: u8, q: u8| (f64::from(p) + f * (f64::from(q) - f64::from(p))).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Colour of a cell without a value.
pub const EMPTY: RGBColor = RGBColor(221, 221, 221);

/// Width of the colour scale's area, px.
const SCALE_WIDTH: u32 = 96;
/// Width of the map's plot area, px.
const PLOT_WIDTH: u32 = 520;
const MARGIN: u32 = 8;
const X_AREA: u32 = 36;
const Y_AREA: u32 = 50;
const CAPTION: u32 = 22;
/// Steps of the colour scale.
const SCALE_STEPS: usize = 64;

impl HeatMap<'_> {
    /// The scale's range: the smallest and largest finite values; `[0, v]` where all are `v > 0`,
    /// `[0, 1]` where there is no value above 0.
    pub fn scale_range(&self) -> (f64, f64) {
        let finite = || self.values.iter().flatten().copied().filter(|v| v.is_finite());
        let lo = finite().fold(f64::INFINITY, f64::min);
        let hi = finite().fold(f64::NEG_INFINITY, f64::max);
        if hi > lo {
            (lo, hi)
        } else if hi > 0.0 {
            (0.0, hi)
        } else {
            (0.0, 1.0)
        }
    }

    /// The SVG text, or a note saying why it could not be drawn.
    pub fn svg(&self) -> String {
        let mut buf = String::new();
        match self.draw(&mut buf) {
            Ok(()) => buf,
            Err(e) => format!(
                "<p class=\"note\">The chart “{}” could not be drawn: {}</p>",
                super::html::esc(self.title),
                super::html::esc(&e)
            ),
        }
    }

    /// Plot height for the image's aspect ratio at [`PLOT_WIDTH`].
    fn plot_height(&self) -> u32 {
        let (w, h) = self.image_size;
        if w == 0 || h == 0 {
            return PLOT_WIDTH * 3 / 4;
        }
        ((f64::from(PLOT_WIDTH) * f64::from(h) / f64::from(w)).round() as u32).clamp(60, 2 * PLOT_WIDTH)
    }

    fn draw(&self, buf: &mut String) -> Result<(), String> {
        if self.values.len() != self.u_px.len() * self.v_px.len() {
            return Err(format!(
                "{} values for a grid of {} × {}",
                self.values.len(),
                self.u_px.len(),
                self.v_px.len()
            ));
        }
        let map_width = PLOT_WIDTH + Y_AREA + 2 * MARGIN;
        let height = self.plot_height() + X_AREA + 2 * MARGIN + CAPTION;
        let root = SVGBackend::with_string(buf, (map_width + SCALE_WIDTH, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (map, scale) = root.split_horizontally(map_width);
        self.draw_map(&map)?;
        self.draw_scale(&scale)?;
        root.present().map_err(|e| e.to_string())
    }

    /// The cells over the image, v down (drawn negated, labelled positive).
    fn draw_map(&self, area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>) -> Result<(), String> {
        let (w, h) = (f64::from(self.image_size.0), f64::from(self.image_size.1));
        let mut chart = ChartBuilder::on(area)
            .caption(self.title, ("sans-serif", 14))
            .margin(MARGIN)
            .x_label_area_size(X_AREA)
            .y_label_area_size(Y_AREA)
            .build_cartesian_2d(-0.5..w - 0.5, -(h - 0.5)..0.5)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("u (px)")
            .y_desc("v (px)")
            .label_style(("sans-serif", 11))
            .x_label_formatter(&|v| format_tick(*v))
            .y_label_formatter(&|v| format_tick(-*v))
            .x_labels(6)
            .y_labels(6)
            .draw()
            .map_err(|e| e.to_string())?;
        let half = |axis: &[f64], size: f64| 0.5 * size / axis.len().max(1) as f64;
        let (hu, hv) = (half(self.u_px, w), half(self.v_px, h));
        let (lo, hi) = self.scale_range();
        let cells = self.v_px.iter().enumerate().flat_map(|(r, &v)| {
            self.u_px.iter().enumerate().map(move |(c, &u)| {
                let fill = match self.values[r * self.u_px.len() + c] {
                    Some(x) if x.is_finite() => colour((x - lo) / (hi - lo)),
                    _ => EMPTY,
                };
                Rectangle::new([(u - hu, -(v - hv)), (u + hu, -(v + hv))], fill.filled())
            })
        });
        chart.draw_series(cells).map_err(|e| e.to_string())?;
        Ok(())
    }

    /// The colour scale: the smallest value at the bottom, the largest at the top, ticks in the unit.
    fn draw_scale(&self, area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>) -> Result<(), String> {
        let (lo, hi) = self.scale_range();
        let mut chart = ChartBuilder::on(area)
            .margin_top(MARGIN + CAPTION)
            .margin_bottom(MARGIN + X_AREA)
            .margin_right(MARGIN)
            .y_label_area_size(Y_AREA + 6)
            .build_cartesian_2d(0.0..1.0, lo..hi)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(self.unit)
            .label_style(("sans-serif", 11))
            .y_label_formatter(&|v| format_tick(*v))
            .y_labels(6)
            .draw()
            .map_err(|e| e.to_string())?;
        let step = (hi - lo) / SCALE_STEPS as f64;
        let steps = (0..SCALE_STEPS).map(|i| {
            let bottom = lo + i as f64 * step;
            Rectangle::new(
                [(0.0, bottom), (1.0, bottom + step)],
                colour((i as f64 + 0.5) / SCALE_STEPS as f64).filled(),
            )
        });
        chart.draw_series(steps).map_err(|e| e.to_string())?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hex(c: RGBColor) -> String {
        format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
    }

    #[test]
    fn the_scale_runs_from_viridis_violet_to_yellow() {
        assert_eq!(colour(0.0), RGBColor(68, 1, 84));
        assert_eq!(colour(0.5), RGBColor(33, 145, 140));
        assert_eq!(colour(1.0), RGBColor(253, 231, 37));
        assert_eq!(colour(2.0), colour(1.0));
        assert_eq!(colour(f64::NAN), colour(0.0));
        // Half way between the first two anchors.
        assert_eq!(colour(0.125), RGBColor(64, 42, 112));
    }

    /// A 3 × 2 grid over 300 × 200 px: each value's colour is drawn, the empty cell grey, the
    /// largest at the scale's top; no NaN anywhere.
    #[test]
    fn every_cell_is_drawn_in_its_colour() {
        let values = [Some(1.0), Some(2.0), Some(3.0), None, Some(5.0), Some(4.0)];
        let m = HeatMap {
            title: "difference",
            image_size: (300, 200),
            u_px: &[49.5, 149.5, 249.5],
            v_px: &[49.5, 149.5],
            values: &values,
            unit: "px",
        };
        assert_eq!(m.scale_range(), (1.0, 5.0));
        let svg = m.svg();
        assert!(svg.starts_with("<svg") && svg.contains("difference"), "{svg}");
        assert!(!svg.contains("NaN"));
        for v in [1.0, 2.0, 3.0, 4.0, 5.0] {
            assert!(svg.contains(&hex(colour((v - 1.0) / 4.0))), "no cell of {v}");
        }
        assert!(svg.contains(&hex(EMPTY)));
        assert!(svg.contains(">px<") || svg.contains("px</text>"), "the scale's unit");
    }

    #[test]
    fn a_grid_of_the_wrong_size_is_a_note_not_a_chart() {
        let m = HeatMap {
            title: "t",
            image_size: (300, 200),
            u_px: &[1.0, 2.0],
            v_px: &[1.0],
            values: &[Some(1.0)],
            unit: "px",
        };
        assert!(m.svg().contains("could not be drawn"));
    }

    #[test]
    fn an_empty_or_zero_grid_still_draws() {
        let m = HeatMap {
            title: "t",
            image_size: (640, 480),
            u_px: &[100.0],
            v_px: &[100.0],
            values: &[None],
            unit: "px",
        };
        assert_eq!(m.scale_range(), (0.0, 1.0));
        assert!(m.svg().starts_with("<svg"));
        let constant = [Some(2.5), Some(2.5)];
        let m = HeatMap {
            u_px: &[100.0, 300.0],
            values: &constant,
            ..m
        };
        assert_eq!(m.scale_range(), (0.0, 2.5));
        assert!(m.svg().contains(&hex(colour(1.0))));
    }
}
