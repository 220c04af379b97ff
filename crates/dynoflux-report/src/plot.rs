//! Line charts as hand-written SVG: step curves with an optional band (cost
//! and success over time) and marker lines (sweeps), axes with ticks, and a
//! legend. Text needs no font file; the SVG is standalone and well-formed.

use std::fmt::Write as _;

use crate::grid::html_escape;

/// The colours of the series (Okabe-Ito, distinguishable with colour blindness).
const PALETTE: [&str; 8] = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#7F7F00", "#000000"];

/// The colour of series number `index` (the same config keeps the same colour in every chart).
pub fn color(index: usize) -> &'static str {
    PALETTE[index % PALETTE.len()]
}

/// How the x axis maps values.
#[derive(Clone, Debug, PartialEq)]
pub enum XAxis {
    /// Linear between the data's extremes.
    Linear,
    /// Base-10 logarithmic from `min` (> 0) to the data's maximum, ticks at decades.
    Log10 {
        /// The left end of the axis.
        min: f64,
    },
    /// Categories at 0, 1, 2, ... labelled with these names.
    Categories(Vec<String>),
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// A step function: each value holds until the next point; the last until `until`.
    Steps {
        /// Where the last step ends (x units).
        until: f64,
    },
    /// Straight segments between points, with a marker at each point.
    Markers,
}

/// One line of a chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// The legend entry.
    pub name: String,
    /// The colour index (see [`color`]).
    pub color: usize,
    /// The points `(x, y)`; a `None` y breaks the line.
    pub points: Vec<(f64, Option<f64>)>,
    /// An optional band `(x, low, high)` drawn shaded under the line (same shape).
    pub band: Vec<(f64, f64, f64)>,
    /// Steps or markers.
    pub shape: Shape,
}

/// A chart: title, axis labels, axes and series.
#[derive(Clone, Debug, PartialEq)]
pub struct Chart {
    /// The title above the plot.
    pub title: String,
    /// A line under the title on how to read the chart (empty: none).
    pub note: String,
    /// The x axis label (with units).
    pub x_label: String,
    /// The y axis label (with units).
    pub y_label: String,
    /// The x axis kind.
    pub x_axis: XAxis,
    /// A fixed y range; `None` fits the data (with 5 % margin).
    pub y_range: Option<(f64, f64)>,
    /// The lines.
    pub series: Vec<Series>,
    /// Text shown in the plot when no series has a point.
    pub empty_note: String,
}

const WIDTH: f64 = 680.0;
const HEIGHT: f64 = 380.0;
const LEFT: f64 = 64.0;
const RIGHT: f64 = 180.0;
const TOP: f64 = 48.0;
const BOTTOM: f64 = 50.0;

impl Chart {
    /// The standalone SVG document.
    pub fn to_svg(&self) -> String {
        let plot_w = WIDTH - LEFT - RIGHT;
        let plot_h = HEIGHT - TOP - BOTTOM;
        let (x0, x1) = self.x_extent();
        let (y0, y1) = self.y_extent();
        let sx = |x: f64| -> f64 {
            let f = match &self.x_axis {
                XAxis::Log10 { min } => {
                    let x = x.max(*min);
                    (x.log10() - x0.log10()) / (x1.log10() - x0.log10())
                }
                _ => (x - x0) / (x1 - x0),
            };
            LEFT + f.clamp(0.0, 1.0) * plot_w
        };
        let sy = |y: f64| -> f64 { TOP + plot_h - ((y - y0) / (y1 - y0)).clamp(0.0, 1.0) * plot_h };

        let mut svg = String::new();
        let _ = writeln!(
            svg,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{WIDTH}\" height=\"{HEIGHT}\" viewBox=\"0 0 {WIDTH} {HEIGHT}\" font-family=\"sans-serif\" font-size=\"12\">"
        );
        let _ = writeln!(svg, "<rect x=\"0\" y=\"0\" width=\"{WIDTH}\" height=\"{HEIGHT}\" fill=\"white\"/>");
        let _ = writeln!(
            svg,
            "<text x=\"{}\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">{}</text>",
            LEFT + plot_w / 2.0,
            html_escape(&self.title)
        );
        if !self.note.is_empty() {
            let _ = writeln!(
                svg,
                "<text x=\"{}\" y=\"36\" text-anchor=\"middle\" font-size=\"10\" fill=\"#555\">{}</text>",
                LEFT + plot_w / 2.0,
                html_escape(&self.note)
            );
        }
        // Grid, ticks and labels.
        for (value, label) in self.x_ticks(x0, x1) {
            let x = sx(value);
            let _ = writeln!(
                svg,
                "<line x1=\"{x:.1}\" y1=\"{TOP}\" x2=\"{x:.1}\" y2=\"{:.1}\" stroke=\"#e0e0e0\"/>",
                TOP + plot_h
            );
            let _ = writeln!(
                svg,
                "<text x=\"{x:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
                TOP + plot_h + 16.0,
                html_escape(&label)
            );
        }
        for value in linear_ticks(y0, y1) {
            let y = sy(value);
            let _ = writeln!(
                svg,
                "<line x1=\"{LEFT}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"#e0e0e0\"/>",
                LEFT + plot_w
            );
            let _ = writeln!(
                svg,
                "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
                LEFT - 6.0,
                y + 4.0,
                tick_label(value)
            );
        }
        let _ = writeln!(
            svg,
            "<rect x=\"{LEFT}\" y=\"{TOP}\" width=\"{plot_w}\" height=\"{plot_h}\" fill=\"none\" stroke=\"#333\"/>"
        );
        let _ = writeln!(
            svg,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
            LEFT + plot_w / 2.0,
            HEIGHT - 10.0,
            html_escape(&self.x_label)
        );
        let _ = writeln!(
            svg,
            "<text x=\"14\" y=\"{:.1}\" text-anchor=\"middle\" transform=\"rotate(-90 14 {:.1})\">{}</text>",
            TOP + plot_h / 2.0,
            TOP + plot_h / 2.0,
            html_escape(&self.y_label)
        );

        if self.series.iter().all(|s| s.points.iter().all(|p| p.1.is_none())) {
            let _ = writeln!(
                svg,
                "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" fill=\"#666\">{}</text>",
                LEFT + plot_w / 2.0,
                TOP + plot_h / 2.0,
                html_escape(&self.empty_note)
            );
        }
        for series in &self.series {
            let colour = color(series.color);
            if !series.band.is_empty() {
                let _ = writeln!(
                    svg,
                    "<polygon points=\"{}\" fill=\"{colour}\" fill-opacity=\"0.18\" stroke=\"none\"/>",
                    band_points(series, &sx, &sy)
                );
            }
            for path in line_paths(series, &sx, &sy) {
                let _ = writeln!(svg, "<path d=\"{path}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"2\"/>");
            }
            if series.shape == Shape::Markers {
                for &(x, y) in &series.points {
                    if let Some(y) = y {
                        let _ = writeln!(
                            svg,
                            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"3\" fill=\"{colour}\"/>",
                            sx(x),
                            sy(y)
                        );
                    }
                }
            }
        }
        // Legend.
        for (i, series) in self.series.iter().enumerate() {
            let y = TOP + 10.0 + 18.0 * i as f64;
            let x = LEFT + plot_w + 12.0;
            let _ = writeln!(
                svg,
                "<line x1=\"{x:.1}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"{}\" stroke-width=\"3\"/>",
                x + 20.0,
                color(series.color)
            );
            let _ =
                writeln!(svg, "<text x=\"{:.1}\" y=\"{:.1}\">{}</text>", x + 26.0, y + 4.0, html_escape(&series.name));
        }
        svg.push_str("</svg>\n");
        svg
    }

    fn x_extent(&self) -> (f64, f64) {
        let xs = self.series.iter().flat_map(|s| {
            let until = match s.shape {
                Shape::Steps { until } => Some(until),
                Shape::Markers => None,
            };
            s.points.iter().map(|p| p.0).chain(until)
        });
        match &self.x_axis {
            XAxis::Categories(names) => (-0.5, names.len().max(1) as f64 - 0.5),
            XAxis::Log10 { min } => {
                let max = xs.fold(*min * 10.0, f64::max);
                (*min, max.max(*min * 10.0))
            }
            XAxis::Linear => {
                let (lo, hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x)));
                widen(lo, hi)
            }
        }
    }

    fn y_extent(&self) -> (f64, f64) {
        if let Some(range) = self.y_range {
            return range;
        }
        let ys = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().filter_map(|p| p.1).chain(s.band.iter().flat_map(|&(_, lo, hi)| [lo, hi])));
        let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| (lo.min(y), hi.max(y)));
        let (lo, hi) = widen(lo, hi);
        let margin = 0.05 * (hi - lo);
        ((lo - margin).max(if lo >= 0.0 { 0.0 } else { f64::NEG_INFINITY }), hi + margin)
    }

    fn x_ticks(&self, x0: f64, x1: f64) -> Vec<(f64, String)> {
        match &self.x_axis {
            XAxis::Categories(names) => names.iter().enumerate().map(|(i, n)| (i as f64, n.clone())).collect(),
            XAxis::Log10 { .. } => {
                let first = x0.log10().ceil() as i32;
                let last = x1.log10().floor() as i32;
                (first..=last).map(|e| (10f64.powi(e), tick_label(10f64.powi(e)))).collect()
            }
            XAxis::Linear => linear_ticks(x0, x1).into_iter().map(|v| (v, tick_label(v))).collect(),
        }
    }
}

/// A non-empty range around `lo..hi` (empty or degenerate data gives 0..1 or x +- 1).
fn widen(lo: f64, hi: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        (0.0, 1.0)
    } else if hi - lo < 1e-12 {
        let pad = if lo.abs() > 1e-12 { 0.1 * lo.abs() } else { 1.0 };
        (lo - pad, hi + pad)
    } else {
        (lo, hi)
    }
}

/// About five "nice" ticks (1, 2, 5 times a power of ten) inside `lo..hi`.
fn linear_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let raw = (hi - lo) / 5.0;
    if !(raw.is_finite() && raw > 0.0) {
        return Vec::new();
    }
    let power = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * power).find(|s| *s >= raw).unwrap_or(10.0 * power);
    let mut ticks = Vec::new();
    let mut k = (lo / step).ceil();
    while k * step <= hi + 1e-9 * step {
        ticks.push(k * step);
        k += 1.0;
    }
    ticks
}

fn tick_label(value: f64) -> String {
    let rounded = (value * 1e6).round() / 1e6;
    if rounded == 0.0 { "0".to_owned() } else { format!("{rounded}") }
}

/// The SVG path data of a series, one path per unbroken run of points.
fn line_paths(series: &Series, sx: &dyn Fn(f64) -> f64, sy: &dyn Fn(f64) -> f64) -> Vec<String> {
    let mut paths = Vec::new();
    let mut current = String::new();
    let mut previous_y: Option<f64> = None;
    for (i, &(x, y)) in series.points.iter().enumerate() {
        let Some(y) = y else {
            if let (Shape::Steps { .. }, Some(_)) = (series.shape, previous_y) {
                let _ = write!(current, " H{:.1}", sx(x));
            }
            if !current.is_empty() {
                paths.push(std::mem::take(&mut current));
            }
            previous_y = None;
            continue;
        };
        match (series.shape, previous_y) {
            (_, None) => {
                let _ = write!(current, "M{:.1},{:.1}", sx(x), sy(y));
            }
            (Shape::Steps { .. }, Some(_)) => {
                let _ = write!(current, " H{:.1} V{:.1}", sx(x), sy(y));
            }
            (Shape::Markers, Some(_)) => {
                let _ = write!(current, " L{:.1},{:.1}", sx(x), sy(y));
            }
        }
        previous_y = Some(y);
        if i + 1 == series.points.len()
            && let Shape::Steps { until } = series.shape
        {
            let _ = write!(current, " H{:.1}", sx(until));
        }
    }
    if !current.is_empty() {
        paths.push(current);
    }
    paths
}

/// The polygon of a band: the upper edge forward, the lower edge back.
fn band_points(series: &Series, sx: &dyn Fn(f64) -> f64, sy: &dyn Fn(f64) -> f64) -> String {
    let band = &series.band;
    let mut upper = Vec::new();
    let mut lower = Vec::new();
    for (i, &(x, lo, hi)) in band.iter().enumerate() {
        match series.shape {
            Shape::Steps { until } => {
                let next = band.get(i + 1).map_or(until, |b| b.0);
                upper.extend([(x, hi), (next, hi)]);
                lower.extend([(x, lo), (next, lo)]);
            }
            Shape::Markers => {
                upper.push((x, hi));
                lower.push((x, lo));
            }
        }
    }
    lower.reverse();
    upper.into_iter().chain(lower).map(|(x, y)| format!("{:.1},{:.1}", sx(x), sy(y))).collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_nice_and_inside() {
        assert_eq!(linear_ticks(0.0, 1.0), vec![0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0]);
        let ticks = linear_ticks(3.0, 47.0);
        assert_eq!(ticks, vec![10.0, 20.0, 30.0, 40.0]);
    }

    #[test]
    fn step_paths_break_at_gaps_and_end_at_until() {
        let series = Series {
            name: "a".into(),
            color: 0,
            points: vec![(1.0, Some(1.0)), (2.0, None), (3.0, Some(2.0))],
            band: Vec::new(),
            shape: Shape::Steps { until: 4.0 },
        };
        let paths = line_paths(&series, &|x| x, &|y| y);
        assert_eq!(paths, vec!["M1.0,1.0 H2.0".to_owned(), "M3.0,2.0 H4.0".to_owned()]);
    }
}
