//! SVG charts drawn by hand (no script, no external resource): line, dashed and dot traces on
//! linear or logarithmic axes, with horizontal reference levels (bands, tolerances) and
//! vertical marks (settle time). Tick labels are clean decimals: a nice step of 1, 2 or 5
//! times a power of ten, the axis ends on ticks, zero is `0`, and a decade is `1e-6`.
//! Columns are decimated to about one point per pixel column, keeping the minimum and the
//! maximum (or, for a log plot, the maximum of the magnitude) so that spikes stay visible.

use std::fmt::Write as _;

use plotters::style::RGBColor;

use super::fixed::push_fixed;
use super::html::escape;
use super::series::Series;

/// Chart width in SVG units.
pub const WIDTH: f64 = 860.0;
/// Chart height in SVG units.
pub const HEIGHT: f64 = 300.0;
/// Buckets of the decimation (about one per plotted pixel column).
pub const BUCKETS: usize = 800;
/// Decades a log axis spans at most below its top: smaller values sit on the bottom edge.
pub const MAX_DECADES: i32 = 12;

const LEFT: f64 = 78.0;
const RIGHT: f64 = 18.0;
const TOP: f64 = 30.0;
const BOTTOM: f64 = 42.0;

/// Palette of the traces (colour-blind-safe Okabe-Ito tones).
pub const PALETTE: [RGBColor; 4] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
];

/// Colour of reference bands and bounds.
pub const BAND: RGBColor = RGBColor(120, 120, 120);
/// Colour of a tolerance that must not be exceeded.
pub const LIMIT: RGBColor = RGBColor(176, 0, 32);

/// How an axis maps values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// Linear.
    Linear,
    /// Base-10 logarithmic; only positive values are drawn.
    Log,
}

/// How a trace is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    /// A solid line through the points.
    Line,
    /// A dashed line through the points.
    Dashed,
    /// One dot per point (scatter).
    Dots,
}

/// One line or point set of a chart.
#[derive(Clone, Debug)]
pub struct Trace {
    /// Legend label (an empty label has no legend entry).
    pub label: String,
    /// `(x, y)` points (already decimated).
    pub points: Vec<(f64, f64)>,
    /// Colour.
    pub color: RGBColor,
    /// Line, dashes or dots.
    pub style: Style,
}

impl Trace {
    /// A solid line of colour `PALETTE[index % 4]`.
    pub fn line(label: &str, points: Vec<(f64, f64)>, index: usize) -> Self {
        Self {
            label: label.to_string(),
            points,
            color: PALETTE[index % PALETTE.len()],
            style: Style::Line,
        }
    }
}

/// A horizontal (level) or vertical (mark) reference line across the whole plot.
#[derive(Clone, Debug)]
pub struct Reference {
    /// Where it is, in data units.
    pub at: f64,
    /// Legend label.
    pub label: String,
    /// Colour.
    pub color: RGBColor,
}

/// A chart: axes, traces and reference lines.
#[derive(Clone, Debug)]
pub struct Chart {
    /// A short key naming the plot, written as `data-plot` on the `<svg>` (tests find plots
    /// by it).
    pub key: String,
    /// Label of the horizontal axis.
    pub x_label: String,
    /// Label of the vertical axis.
    pub y_label: String,
    /// Scale of the horizontal axis.
    pub x_scale: Scale,
    /// Scale of the vertical axis.
    pub y_scale: Scale,
    /// The data.
    pub traces: Vec<Trace>,
    /// Horizontal reference lines (bands, tolerances), drawn dashed.
    pub levels: Vec<Reference>,
    /// Vertical reference lines (settle time), drawn dotted.
    pub marks: Vec<Reference>,
    /// Values the vertical axis must cover besides the data (panels that share a scale).
    pub include_y: Vec<f64>,
    /// Width in SVG units ([`WIDTH`] by default; the page scales it to its column).
    pub width: f64,
    /// Height in SVG units ([`HEIGHT`] by default).
    pub height: f64,
}

impl Chart {
    /// A chart of time on a linear axis against `y_label` on `y_scale`.
    pub fn over_time(key: &str, y_label: &str, y_scale: Scale, traces: Vec<Trace>) -> Self {
        Self {
            key: key.to_string(),
            x_label: "time [s]".to_string(),
            y_label: y_label.to_string(),
            x_scale: Scale::Linear,
            y_scale,
            traces,
            levels: Vec::new(),
            marks: Vec::new(),
            include_y: Vec::new(),
            width: WIDTH,
            height: HEIGHT,
        }
    }
}

/// The ticks of one axis and how values map onto `[0, 1]` along it.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    scale: Scale,
    /// Axis ends in axis units (`log10` of the value on a log axis).
    lo: f64,
    hi: f64,
    /// `(position in axis units, label)`.
    pub ticks: Vec<(f64, String)>,
}

impl Axis {
    /// The fraction along the axis of the value `v`, clamped to `[0, 1]`; `None` for a value a
    /// log axis cannot show (not positive) or a non-finite value.
    fn fraction(&self, v: f64) -> Option<f64> {
        let u = match self.scale {
            Scale::Linear => v,
            Scale::Log if v > 0.0 => v.log10(),
            Scale::Log => return None,
        };
        u.is_finite()
            .then(|| ((u - self.lo) / (self.hi - self.lo)).clamp(0.0, 1.0))
    }
}

/// A nice tick step for `span` with about `target` intervals: `(mantissa 1, 2 or 5, power)`.
fn nice_step(span: f64, target: f64) -> (i64, i32) {
    let raw = span / target;
    let power = raw.log10().floor() as i32;
    let base = 10f64.powi(power);
    let mantissa = match raw / base {
        m if m <= 1.0 => 1,
        m if m <= 2.0 => 2,
        m if m <= 5.0 => 5,
        _ => 10,
    };
    if mantissa == 10 {
        (1, power + 1)
    } else {
        (mantissa, power)
    }
}

/// `n * 10^power` as a clean decimal: fixed notation for moderate magnitudes, else
/// `2.5e-4`; zero is `0`.
pub fn tick_label(n: i64, power: i32, scientific: bool) -> String {
    if n == 0 {
        return "0".to_string();
    }
    if scientific {
        let text = format!("{:e}", n as f64);
        let (mantissa, exponent) = text.split_once('e').unwrap_or((text.as_str(), "0"));
        let exponent: i32 = exponent.parse().unwrap_or(0);
        format!("{mantissa}e{}", exponent + power)
    } else if power >= 0 {
        format!("{}", n * 10i64.pow(power.unsigned_abs()))
    } else {
        let digits = power.unsigned_abs() as usize;
        format!("{:.digits$}", n as f64 * 10f64.powi(power))
    }
}

/// A linear axis over `[lo, hi]` extended to whole ticks of a nice step (about 5 intervals).
pub fn linear_axis(lo: f64, hi: f64) -> Axis {
    let (lo, hi) = if !(lo.is_finite() && hi.is_finite()) {
        (0.0, 1.0)
    } else if hi - lo <= 1e-12 * lo.abs().max(hi.abs()) || hi == lo {
        let pad = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        (lo - pad, hi + pad)
    } else {
        (lo, hi)
    };
    let (mantissa, power) = nice_step(hi - lo, 5.0);
    let step = mantissa as f64 * 10f64.powi(power);
    let first = (lo / step + 1e-9).floor() as i64;
    let last = (hi / step - 1e-9).ceil() as i64;
    let magnitude = (first.abs().max(last.abs()) as f64) * step;
    let scientific = power < -3 || magnitude >= 1e5;
    let ticks = (first..=last)
        .map(|k| (k as f64 * step, tick_label(k * mantissa, power, scientific)))
        .collect();
    Axis {
        scale: Scale::Linear,
        lo: first as f64 * step,
        hi: last as f64 * step,
        ticks,
    }
}

/// A log axis over the positive values `[lo, hi]`, extended to whole decades, at most
/// [`MAX_DECADES`] below the top; every decade is a tick (beyond 8, every second one, the
/// bottom moved down a decade if needed so that both ends are ticks).
pub fn log_axis(lo: f64, hi: f64) -> Axis {
    let (lo, hi) = if lo > 0.0 && hi >= lo && hi.is_finite() {
        (lo, hi)
    } else {
        (1e-3, 1.0)
    };
    let top = (hi.log10() - 1e-9).ceil() as i32;
    let mut bottom = (lo.log10() + 1e-9).floor() as i32;
    // Whole decades: a value of exactly 1e-2 ends the axis at 1e-2.
    if bottom >= top {
        bottom = top - 1;
    }
    bottom = bottom.max(top - MAX_DECADES);
    let every = if top - bottom > 8 { 2 } else { 1 };
    if (top - bottom) % every != 0 {
        bottom -= 1;
    }
    let ticks = (bottom..=top)
        .filter(|d| (d - bottom) % every == 0)
        .map(|d| (f64::from(d), format!("1e{d}")))
        .collect();
    Axis {
        scale: Scale::Log,
        lo: f64::from(bottom),
        hi: f64::from(top),
        ticks,
    }
}

/// The axis of `scale` over `values` (non-finite values, and non-positive ones on a log
/// axis, are left out).
fn axis(scale: Scale, values: impl Iterator<Item = f64>) -> Axis {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (scale == Scale::Linear || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    match scale {
        Scale::Linear => linear_axis(lo, hi),
        Scale::Log => log_axis(lo, hi),
    }
}

fn rgb(c: RGBColor) -> String {
    format!("rgb({},{},{})", c.0, c.1, c.2)
}

fn dash(style: Style) -> &'static str {
    match style {
        Style::Dashed => " stroke-dasharray=\"6 4\"",
        Style::Line | Style::Dots => "",
    }
}

/// One legend entry placed in its row.
struct LegendEntry {
    label: String,
    color: RGBColor,
    style: Style,
    x: f64,
    /// Row index from the top (0 = first row).
    y_row: f64,
}

/// The labelled traces, levels and marks of `chart` laid out in rows of width `width`.
fn legend_layout(chart: &Chart, width: f64) -> Vec<LegendEntry> {
    let entries = chart
        .traces
        .iter()
        .map(|t| (&t.label, t.color, t.style))
        .chain(
            chart
                .levels
                .iter()
                .map(|l| (&l.label, l.color, Style::Dashed)),
        )
        .chain(
            chart
                .marks
                .iter()
                .map(|m| (&m.label, m.color, Style::Dashed)),
        )
        .filter(|(label, _, _)| !label.is_empty());
    let (mut x, mut row) = (LEFT, 0.0);
    let mut out = Vec::new();
    for (label, color, style) in entries {
        let size = 23.0 + 6.2 * label.chars().count() as f64 + 16.0;
        if x > LEFT && x + size > width - RIGHT {
            x = LEFT;
            row += 1.0;
        }
        out.push(LegendEntry {
            label: label.clone(),
            color,
            style,
            x,
            y_row: row,
        });
        x += size;
    }
    out
}

/// Renders `chart` to an `<svg>` element (its `viewBox` scales to the page width).
pub fn render(chart: &Chart) -> Result<String, String> {
    if chart.traces.iter().all(|t| t.points.is_empty()) {
        return Err("no finite values to plot".to_string());
    }
    let xs = chart
        .traces
        .iter()
        .flat_map(|t| t.points.iter().map(|p| p.0));
    let x_axis = axis(chart.x_scale, xs.chain(chart.marks.iter().map(|m| m.at)));
    let ys = chart
        .traces
        .iter()
        .flat_map(|t| t.points.iter().map(|p| p.1));
    let y_axis = axis(chart.y_scale, ys.chain(chart.levels.iter().map(|l| l.at)));
    let (w, h) = (chart.width, chart.height);
    let legend = legend_layout(chart, w);
    let top = TOP + 16.0 * legend.last().map_or(0.0, |e| e.y_row);
    let (pw, ph) = (w - LEFT - RIGHT, h - top - BOTTOM);
    let px = |f: f64| LEFT + f * pw;
    let py = |f: f64| top + (1.0 - f) * ph;
    let scale_name = |s: Scale| match s {
        Scale::Linear => "linear",
        Scale::Log => "log",
    };
    let mut out = String::with_capacity(64 * 1024);
    let _ = write!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {w} {h}\" class=\"chart\" \
         data-plot=\"{key}\" data-x-scale=\"{xs}\" data-y-scale=\"{ys}\" role=\"img\" \
         font-family=\"system-ui,sans-serif\" font-size=\"11\">\
         <rect width=\"{w}\" height=\"{h}\" fill=\"#fff\"/>",
        key = escape(&chart.key),
        xs = scale_name(chart.x_scale),
        ys = scale_name(chart.y_scale),
    );
    // Grid and tick labels.
    for (u, label) in &x_axis.ticks {
        let x = px((u - x_axis.lo) / (x_axis.hi - x_axis.lo));
        let _ = write!(
            out,
            "<line x1=\"{x:.1}\" y1=\"{top}\" x2=\"{x:.1}\" y2=\"{:.1}\" stroke=\"#ebebeb\"/>\
             <text x=\"{x:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
            top + ph,
            top + ph + 15.0,
            escape(label)
        );
    }
    for (u, label) in &y_axis.ticks {
        let y = py((u - y_axis.lo) / (y_axis.hi - y_axis.lo));
        let _ = write!(
            out,
            "<line x1=\"{LEFT}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"#ebebeb\"/>\
             <text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
            LEFT + pw,
            LEFT - 6.0,
            y + 4.0,
            escape(label)
        );
    }
    let _ = write!(
        out,
        "<rect x=\"{LEFT}\" y=\"{top}\" width=\"{pw:.1}\" height=\"{ph:.1}\" fill=\"none\" \
         stroke=\"#999\"/><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>\
         <text transform=\"translate(14 {:.1}) rotate(-90)\" text-anchor=\"middle\">{}</text>",
        LEFT + pw / 2.0,
        h - 8.0,
        escape(&chart.x_label),
        top + ph / 2.0,
        escape(&chart.y_label)
    );
    // Reference lines.
    for level in &chart.levels {
        if let Some(f) = y_axis.fraction(level.at) {
            let y = py(f);
            let _ = write!(
                out,
                "<line x1=\"{LEFT}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"{}\" \
                 stroke-dasharray=\"6 4\" stroke-width=\"1.2\"/>",
                LEFT + pw,
                rgb(level.color)
            );
        }
    }
    for mark in &chart.marks {
        if let Some(f) = x_axis.fraction(mark.at) {
            let x = px(f);
            let _ = write!(
                out,
                "<line x1=\"{x:.1}\" y1=\"{top}\" x2=\"{x:.1}\" y2=\"{:.1}\" stroke=\"{}\" \
                 stroke-dasharray=\"2 3\"/>",
                top + ph,
                rgb(mark.color)
            );
        }
    }
    // Traces.
    for trace in &chart.traces {
        let point = |&(x, y): &(f64, f64)| Some((px(x_axis.fraction(x)?), py(y_axis.fraction(y)?)));
        match trace.style {
            Style::Dots => {
                let _ = write!(out, "<g fill=\"{}\">", rgb(trace.color));
                for (x, y) in trace.points.iter().filter_map(point) {
                    out.push_str("<circle cx=\"");
                    push_fixed(&mut out, x, 1);
                    out.push_str("\" cy=\"");
                    push_fixed(&mut out, y, 1);
                    out.push_str("\" r=\"3.5\"/>");
                }
                out.push_str("</g>");
            }
            Style::Line | Style::Dashed => {
                out.push_str("<path d=\"");
                let mut pen_down = false;
                for p in &trace.points {
                    match point(p) {
                        Some((x, y)) => {
                            out.push(if pen_down { 'L' } else { 'M' });
                            push_fixed(&mut out, x, 1);
                            out.push(',');
                            push_fixed(&mut out, y, 1);
                            pen_down = true;
                        }
                        None => pen_down = false,
                    }
                }
                let _ = write!(
                    out,
                    "\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.2\" \
                     stroke-linejoin=\"round\"{}/>",
                    rgb(trace.color),
                    dash(trace.style)
                );
            }
        }
    }
    // Legend: rows above the plot, only labelled entries.
    for entry in &legend {
        let (x, y) = (entry.x, 14.0 + 16.0 * entry.y_row);
        let sample = match entry.style {
            Style::Dots => format!(
                "<circle cx=\"{:.1}\" cy=\"{y:.1}\" r=\"3.5\" fill=\"{}\"/>",
                x + 9.0,
                rgb(entry.color)
            ),
            Style::Line | Style::Dashed => format!(
                "<line x1=\"{x:.1}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"{}\" \
                 stroke-width=\"2\"{}/>",
                x + 18.0,
                rgb(entry.color),
                dash(entry.style)
            ),
        };
        let _ = write!(
            out,
            "{sample}<text x=\"{:.1}\" y=\"{:.1}\" class=\"legend\">{}</text>",
            x + 23.0,
            y + 4.0,
            escape(&entry.label)
        );
    }
    out.push_str("</svg>");
    Ok(out)
}

/// `(t, y)` of column `column` over the rows, keeping per bucket of rows the minimum and the
/// maximum (in time order) of the finite values accepted by `keep`; `transform` is applied to
/// the kept values.
pub fn decimated_column(
    series: &Series,
    column: usize,
    keep: impl Fn(f64) -> bool,
    transform: impl Fn(f64) -> f64,
) -> Vec<(f64, f64)> {
    let rows = series.rows;
    let per_bucket = rows.len().div_ceil(BUCKETS).max(1);
    let mut out = Vec::with_capacity(2 * BUCKETS + 2);
    for bucket in rows.chunks(per_bucket) {
        let mut lo: Option<(usize, f64, f64)> = None;
        let mut hi: Option<(usize, f64, f64)> = None;
        for (i, row) in bucket.iter().enumerate() {
            let (t, y) = (row[0], row[column]);
            if !(t.is_finite() && y.is_finite() && keep(y)) {
                continue;
            }
            if lo.is_none_or(|(_, _, v)| y < v) {
                lo = Some((i, t, y));
            }
            if hi.is_none_or(|(_, _, v)| y > v) {
                hi = Some((i, t, y));
            }
        }
        if let (Some(a), Some(b)) = (lo, hi) {
            let (first, second) = if a.0 <= b.0 { (a, b) } else { (b, a) };
            out.push((first.1, transform(first.2)));
            if second.0 != first.0 {
                out.push((second.1, transform(second.2)));
            }
        }
    }
    out
}

/// `(t, max |y|)` per bucket of rows of the values `value(row)`: the envelope of a magnitude
/// for a log plot (a zero crossing inside a bucket does not pull the line to the bottom).
pub fn envelope(series: &Series, value: impl Fn(&[f64]) -> f64) -> Vec<(f64, f64)> {
    let per_bucket = series.rows.len().div_ceil(BUCKETS).max(1);
    series
        .rows
        .chunks(per_bucket)
        .filter_map(|bucket| {
            bucket
                .iter()
                .map(|row| (row[0], value(row).abs()))
                .filter(|(t, y)| t.is_finite() && y.is_finite())
                .max_by(|a, b| a.1.total_cmp(&b.1))
        })
        .collect()
}

/// The points of a curve in the plane, thinned to those that move at least 1/`resolution`
/// of the curve's extent in either direction from the last kept point (the first and last
/// always kept): a phase portrait stays smooth where it moves fast and small where it rests.
pub fn thinned(points: &[(f64, f64)], resolution: f64) -> Vec<(f64, f64)> {
    let finite = || points.iter().filter(|p| p.0.is_finite() && p.1.is_finite());
    let extent = |f: fn(&(f64, f64)) -> f64| {
        let (lo, hi) = finite()
            .map(f)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |a, v| {
                (a.0.min(v), a.1.max(v))
            });
        (hi - lo).max(f64::MIN_POSITIVE)
    };
    let (dx, dy) = (extent(|p| p.0) / resolution, extent(|p| p.1) / resolution);
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut last = None;
    for &p in finite() {
        match out.last() {
            Some(q) if (p.0 - q.0).abs() < dx && (p.1 - q.1).abs() < dy => last = Some(p),
            _ => {
                out.push(p);
                last = None;
            }
        }
    }
    out.extend(last);
    out
}

/// The central difference `dy/dt` of column `column` at every row (one-sided at the ends,
/// NaN where two rows share a time).
pub fn derivative(series: &Series, column: usize) -> Vec<f64> {
    let rows = series.rows;
    (0..rows.len())
        .map(|i| {
            let a = &rows[i.saturating_sub(1)];
            let b = &rows[(i + 1).min(rows.len() - 1)];
            let dt = b[0] - a[0];
            if dt > 0.0 {
                (b[column] - a[column]) / dt
            } else {
                f64::NAN
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_ticks_are_clean_and_end_on_the_data() {
        let axis = linear_axis(-1.2e-4, 3.1e-4);
        let labels: Vec<&str> = axis.ticks.iter().map(|t| t.1.as_str()).collect();
        assert_eq!(
            labels,
            ["-2e-4", "-1e-4", "0", "1e-4", "2e-4", "3e-4", "4e-4"]
        );
        let axis = linear_axis(-0.013, 0.0);
        let labels: Vec<&str> = axis.ticks.iter().map(|t| t.1.as_str()).collect();
        assert_eq!(labels, ["-0.015", "-0.010", "-0.005", "0"]);
        let axis = linear_axis(0.0, 10.0);
        let labels: Vec<&str> = axis.ticks.iter().map(|t| t.1.as_str()).collect();
        assert_eq!(labels, ["0", "2", "4", "6", "8", "10"]);
        let axis = linear_axis(0.5, 1.0);
        assert_eq!(axis.ticks.first().map(|t| t.1.as_str()), Some("0.5"));
        assert_eq!(axis.ticks.last().map(|t| t.1.as_str()), Some("1.0"));
    }

    #[test]
    fn log_ticks_are_whole_decades() {
        let axis = log_axis(3e-7, 2e-2);
        let labels: Vec<&str> = axis.ticks.iter().map(|t| t.1.as_str()).collect();
        assert_eq!(
            labels,
            ["1e-7", "1e-6", "1e-5", "1e-4", "1e-3", "1e-2", "1e-1"]
        );
        let axis = log_axis(3e-10, 2e-2);
        let labels: Vec<&str> = axis.ticks.iter().map(|t| t.1.as_str()).collect();
        assert_eq!(labels, ["1e-11", "1e-9", "1e-7", "1e-5", "1e-3", "1e-1"]);
        let axis = log_axis(1e-30, 1.0);
        assert_eq!(axis.ticks.first().map(|t| t.1.as_str()), Some("1e-12"));
    }

    #[test]
    fn legend_has_no_empty_entry_and_log_plots_say_so() {
        let mut chart = Chart::over_time(
            "abs-s",
            "|s|",
            Scale::Log,
            vec![Trace::line("|s|", vec![(0.0, 1e-2), (1.0, 1e-7)], 0)],
        );
        chart.levels.push(Reference {
            at: 1e-4,
            label: String::new(),
            color: BAND,
        });
        let svg = render(&chart).unwrap();
        assert!(svg.contains("data-y-scale=\"log\""));
        assert_eq!(
            svg.matches("class=\"legend\"").count(),
            1,
            "one legend entry: {svg}"
        );
    }

    #[test]
    fn thinning_keeps_the_ends() {
        let points: Vec<(f64, f64)> = (0..10_000).map(|i| (f64::from(i), 0.0)).collect();
        let kept = thinned(&points, 100.0);
        assert_eq!(kept.first(), Some(&(0.0, 0.0)));
        assert_eq!(kept.last(), Some(&(9999.0, 0.0)));
        assert!(kept.len() <= 102, "{}", kept.len());
    }
}
