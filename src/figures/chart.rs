//! The drawing layer every figure shares: a [`Page`] of stacked [`Panel`]s over one
//! x axis, each with [`Series`] drawn in a [`Style`], vertical [`Marker`]s and one
//! legend for the page. Nothing here knows about simulation results, so a figure of
//! another kind (a campaign's metric against a varied parameter, say) is one more
//! function that fills a [`Page`].

use std::ops::Range;

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::FigureError;

/// Width of every figure (px).
pub const WIDTH: u32 = 900;
/// Height of every figure (px).
pub const HEIGHT: u32 = 700;
/// Most points one drawn line keeps; longer series are decimated (see [`decimate`]).
pub const MAX_POINTS: usize = 2000;

const FONT: &str = "sans-serif";
/// Height of the title and legend strip above the panels (px).
const HEADER: u32 = 62;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stroke {
    /// A solid line of this width (px).
    Solid(u32),
    /// A dashed line of this width (px).
    Dashed(u32),
    /// A filled circle of this radius (px) at every point, no line.
    Markers(u32),
    /// A translucent area of this opacity (percent): a [`Band`], or the polygon of a series's points.
    Fill(u8),
}

/// The look of a series and its legend entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Style {
    /// Legend text; series of equal labels share one entry.
    pub label: &'static str,
    /// Line, marker or fill colour.
    pub color: RGBColor,
    /// How it is drawn.
    pub stroke: Stroke,
}

/// Points in data coordinates, drawn in one style.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The points `(x, y)`, in the order they are joined.
    pub points: Vec<(f64, f64)>,
    /// How they are drawn.
    pub style: Style,
}

/// A vertical line across a panel at `x`, with a short note at its top.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Where, on the x axis.
    pub x: f64,
    /// The note at its top.
    pub note: String,
    /// How the line is drawn.
    pub style: Style,
}

/// A vertical strip across a panel from `from` to `to` on the x axis (a time a
/// condition held), drawn under the series.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    /// Its start, on the x axis.
    pub from: f64,
    /// Its end, on the x axis.
    pub to: f64,
    /// How the strip is drawn.
    pub style: Style,
}

/// One plot of the page: its y axis, series, bands and markers.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Axis description with its unit, e.g. `"V (m/s)"`.
    pub y_label: String,
    /// Smallest span of the y axis, so that a nearly flat signal is not blown up into noise.
    pub min_span: f64,
    /// The series, drawn in order.
    pub series: Vec<Series>,
    /// The strips, drawn under the series.
    pub bands: Vec<Band>,
    /// The vertical lines.
    pub markers: Vec<Marker>,
}

/// A figure: title, legend, panels stacked over a shared x axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Page {
    /// The title over the first panel.
    pub title: String,
    /// Description of the x axis with its unit, written under the last panel.
    pub x_label: String,
    /// The shared x axis's range.
    pub x_range: Range<f64>,
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
}

impl Panel {
    /// An empty panel with this y axis description and smallest span.
    pub fn new(y_label: impl Into<String>, min_span: f64) -> Self {
        Self { y_label: y_label.into(), min_span, series: Vec::new(), bands: Vec::new(), markers: Vec::new() }
    }

    /// Adds a series.
    pub fn with(mut self, style: Style, points: Vec<(f64, f64)>) -> Self {
        self.series.push(Series { points, style });
        self
    }

    /// Adds a horizontal line at `y` over `x`.
    pub fn with_level(self, style: Style, y: f64, x: &Range<f64>) -> Self {
        self.with(style, vec![(x.start, y), (x.end, y)])
    }

    /// Adds a band over each `(from, to)` span.
    pub fn with_bands(mut self, style: Style, spans: impl IntoIterator<Item = (f64, f64)>) -> Self {
        self.bands.extend(spans.into_iter().map(|(from, to)| Band { from, to, style }));
        self
    }

    /// Adds vertical markers.
    pub fn with_markers(mut self, markers: impl IntoIterator<Item = Marker>) -> Self {
        self.markers.extend(markers);
        self
    }

    /// The y axis range: every finite point with a margin, at least `min_span` wide.
    fn y_range(&self) -> Range<f64> {
        let (lo, hi) = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.1))
            .filter(|y| y.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| (lo.min(y), hi.max(y)));
        if lo > hi {
            return 0.0..1.0;
        }
        let mid = 0.5 * (lo + hi);
        let half = (0.5 * (hi - lo) * 1.08).max(0.5 * self.min_span).max(1e-9 * mid.abs()).max(f64::MIN_POSITIVE);
        mid - half..mid + half
    }
}

impl Page {
    /// The legend: one entry per distinct label; the series from the topmost drawn
    /// down (a panel draws its series in order, so the last is on top), then the bands
    /// and the markers.
    pub fn legend(&self) -> Vec<Style> {
        let mut entries: Vec<Style> = Vec::new();
        let series = self.panels.iter().flat_map(|p| p.series.iter().rev().map(|s| s.style));
        let bands = self.panels.iter().flat_map(|p| p.bands.iter().map(|b| b.style));
        let styles = series.chain(bands).chain(self.panels.iter().flat_map(|p| p.markers.iter().map(|m| m.style)));
        for style in styles {
            if !entries.iter().any(|e| e.label == style.label) {
                entries.push(style);
            }
        }
        entries
    }

    /// Renders the page as an SVG document of [`WIDTH`] x [`HEIGHT`] px.
    pub fn to_svg(&self) -> Result<String, FigureError> {
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (WIDTH, HEIGHT)).into_drawing_area();
            root.fill(&WHITE)?;
            let (header, body) = root.split_vertically(HEADER);
            self.draw_header(&header)?;
            let areas = body.split_evenly((self.panels.len().max(1), 1));
            for (i, (panel, area)) in self.panels.iter().zip(&areas).enumerate() {
                let x_label = if i + 1 == self.panels.len() { self.x_label.as_str() } else { "" };
                self.draw_panel(panel, area, x_label)?;
            }
            root.present()?;
        }
        Ok(svg)
    }

    fn draw_header(&self, area: &DrawingArea<SVGBackend, Shift>) -> Result<(), FigureError> {
        let centre = Pos::new(HPos::Center, VPos::Center);
        area.draw(&Text::new(
            self.title.as_str(),
            (WIDTH as i32 / 2, 18),
            TextStyle::from((FONT, 22).into_font().style(FontStyle::Bold)).pos(centre),
        ))?;
        let legend = self.legend();
        let widths: Vec<i32> = legend.iter().map(|s| 58 + 7 * s.label.chars().count() as i32).collect();
        let mut x = (WIDTH as i32 - widths.iter().sum::<i32>()) / 2;
        let y = 46;
        let text = TextStyle::from((FONT, 15).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
        for (style, width) in legend.iter().zip(widths) {
            let sample = [(x, y), (x + 28, y)];
            let shape = shape_style(style);
            match style.stroke {
                Stroke::Solid(_) => area.draw(&PathElement::new(sample, shape))?,
                Stroke::Dashed(_) => area.draw(&DashedPathElement::new(sample, 6, 4, shape))?,
                Stroke::Markers(r) => area.draw(&Circle::new((x + 14, y), r, shape.filled()))?,
                Stroke::Fill(_) => area.draw(&Rectangle::new([(x, y - 7), (x + 28, y + 7)], shape))?,
            }
            area.draw(&Text::new(style.label, (x + 34, y), text.clone()))?;
            x += width;
        }
        Ok(())
    }

    fn draw_panel(
        &self,
        panel: &Panel,
        area: &DrawingArea<SVGBackend, Shift>,
        x_label: &str,
    ) -> Result<(), FigureError> {
        let y_range = panel.y_range();
        let (x_decimals, decimals) = (tick_decimals(&self.x_range, 13), tick_decimals(&y_range, 6));
        let mut chart = ChartBuilder::on(area)
            .margin_left(8)
            .margin_right(24)
            .margin_top(6)
            .margin_bottom(4)
            .x_label_area_size(if x_label.is_empty() { 24 } else { 44 })
            .y_label_area_size(72)
            .build_cartesian_2d(self.x_range.clone(), y_range.clone())?;
        chart
            .configure_mesh()
            .x_labels(13)
            .y_labels(6)
            .x_label_formatter(&|v| format!("{v:.x_decimals$}"))
            .y_label_formatter(&|v| format!("{v:.decimals$}"))
            .x_desc(x_label)
            .y_desc(panel.y_label.as_str())
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 16))
            .bold_line_style(RGBColor(215, 215, 215))
            .light_line_style(TRANSPARENT)
            .draw()?;
        for band in &panel.bands {
            let corners = [(band.from, y_range.start), (band.to, y_range.end)];
            chart.draw_series(std::iter::once(Rectangle::new(corners, shape_style(&band.style))))?;
        }
        for series in &panel.series {
            let points = series.points.iter().copied().filter(|(x, y)| x.is_finite() && y.is_finite());
            let shape = shape_style(&series.style);
            match series.style.stroke {
                Stroke::Solid(_) => chart.draw_series(LineSeries::new(points, shape))?,
                Stroke::Dashed(_) => chart.draw_series(DashedLineSeries::new(points, 6, 4, shape))?,
                Stroke::Markers(r) => chart.draw_series(points.map(|p| Circle::new(p, r, shape.filled())))?,
                Stroke::Fill(_) => {
                    chart.draw_series(std::iter::once(Polygon::new(points.collect::<Vec<_>>(), shape)))?
                }
            };
        }
        let note = TextStyle::from((FONT, 13).into_font()).pos(Pos::new(HPos::Left, VPos::Top));
        let top = y_range.end;
        for marker in &panel.markers {
            let line = [(marker.x, y_range.start), (marker.x, top)];
            chart.draw_series(DashedLineSeries::new(line, 5, 3, shape_style(&marker.style)))?;
            let text = Text::new(marker.note.clone(), (4, 4), note.clone().color(&marker.style.color));
            chart.draw_series(std::iter::once(EmptyElement::at((marker.x, top)) + text))?;
        }
        Ok(())
    }
}

fn shape_style(style: &Style) -> ShapeStyle {
    match style.stroke {
        Stroke::Solid(w) | Stroke::Dashed(w) => style.color.stroke_width(w),
        Stroke::Markers(_) => style.color.stroke_width(1),
        Stroke::Fill(percent) => style.color.mix(f64::from(percent) / 100.0).filled(),
    }
}

/// Enough decimals to tell apart `ticks` labels spread over `range`.
fn tick_decimals(range: &Range<f64>, ticks: u32) -> usize {
    (-((range.end - range.start) / f64::from(ticks)).log10().floor()).clamp(0.0, 12.0) as usize
}

/// At most [`MAX_POINTS`] points of `(x[i], y[i] * scale)` that draw like all of them:
/// each of about `MAX_POINTS / 2` equal index buckets keeps its lowest and its highest
/// point, in order, so peaks survive; the first and last points are kept.
pub fn decimate(x: &[f64], y: &[f64], scale: f64) -> Vec<(f64, f64)> {
    let n = x.len().min(y.len());
    let point = |i: usize| (x[i], y[i] * scale);
    if n <= MAX_POINTS {
        return (0..n).map(point).collect();
    }
    let buckets = (MAX_POINTS - 2) / 2;
    let mut points = Vec::with_capacity(MAX_POINTS);
    points.push(point(0));
    for b in 0..buckets {
        let range = 1 + b * (n - 2) / buckets..1 + (b + 1) * (n - 2) / buckets;
        let by_value = |i: &usize, j: &usize| y[*i].total_cmp(&y[*j]);
        let (Some(lo), Some(hi)) = (range.clone().min_by(by_value), range.max_by(by_value)) else { continue };
        points.push(point(lo.min(hi)));
        if lo != hi {
            points.push(point(lo.max(hi)));
        }
    }
    points.push(point(n - 1));
    points
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_ends_and_peaks() {
        let x: Vec<f64> = (0..60_001).map(|i| i as f64 * 0.001).collect();
        let y: Vec<f64> = x.iter().map(|t| (t * 3.0).sin()).collect();
        let d = decimate(&x, &y, 2.0);
        assert!(d.len() <= MAX_POINTS);
        assert_eq!(d[0], (0.0, 0.0));
        assert_eq!(*d.last().unwrap(), (60.0, y[60_000] * 2.0));
        assert!(d.windows(2).all(|w| w[1].0 > w[0].0), "in time order");
        let peak = d.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        assert!((peak - 2.0).abs() < 1e-6, "the peak survives: {peak}");
        assert_eq!(decimate(&x[..10], &y[..10], 1.0).len(), 10, "short series stay whole");
    }

    #[test]
    fn flat_and_empty_panels_get_a_usable_range() {
        let flat = Panel::new("V (m/s)", 2.0)
            .with(Style { label: "a", color: BLACK, stroke: Stroke::Solid(1) }, vec![(0.0, 300.0), (1.0, 300.0)]);
        assert_eq!(flat.y_range(), 299.0..301.0);
        assert_eq!(Panel::new("y", 0.0).y_range(), 0.0..1.0);
    }

    #[test]
    fn markers_style_draws_circles_and_a_legend_entry() {
        let style = Style { label: "failure", color: RGBColor(200, 0, 0), stroke: Stroke::Markers(3) };
        let page = Page {
            title: "metric against a parameter".into(),
            x_label: "onset (s)".into(),
            x_range: 0.0..10.0,
            panels: vec![Panel::new("RMS e (deg)", 0.0).with(style, vec![(1.0, 1.0), (2.0, 3.0), (5.0, 2.0)])],
        };
        let svg = page.to_svg().unwrap();
        assert_eq!(svg.matches("<circle").count(), 3 + 1, "one per point and one in the legend");
        assert!(svg.contains("\nfailure\n</text>") && svg.contains("\nonset (s)\n</text>"));
    }
}
