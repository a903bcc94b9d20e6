//! SVG line charts (plotters' SVG backend, to a `String`) of result columns,
//! decimated to min/max per pixel bucket so 1e5 rows stay small and spikes
//! stay visible.

use plotters::prelude::*;

use super::series::Series;

/// Chart size in pixels.
pub const WIDTH: u32 = 860;
/// Chart height in pixels.
pub const HEIGHT: u32 = 300;
/// Buckets of the min/max decimation (about one per plotted pixel column).
pub const BUCKETS: usize = 800;

/// One line of a chart.
#[derive(Clone, Debug)]
pub struct Trace {
    /// Legend label.
    pub label: String,
    /// `(t, y)` points in time order (already decimated).
    pub points: Vec<(f64, f64)>,
    /// Line colour.
    pub color: RGBColor,
}

/// A chart: title, axis label, traces; `log_y` plots `log10(y)` with
/// `1eN` tick labels (the traces must then hold positive values only).
#[derive(Clone, Debug)]
pub struct Chart {
    /// Caption-free title drawn in the chart.
    pub y_label: String,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// The lines.
    pub traces: Vec<Trace>,
}

/// Palette of the traces (colour-blind-safe Okabe-Ito tones).
pub const PALETTE: [RGBColor; 4] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
];

/// Colour of reference bands and bounds.
pub const BAND: RGBColor = RGBColor(120, 120, 120);

/// `(t, y)` of column `column` over the rows, keeping per bucket of rows the
/// minimum and the maximum (in time order) of the finite values accepted by
/// `keep`; `transform` is applied to the kept values.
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

fn padded_range(lo: f64, hi: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    if span <= f64::EPSILON * lo.abs().max(hi.abs()) || span == 0.0 {
        let pad = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        (lo - pad, hi + pad)
    } else {
        (lo - 0.05 * span, hi + 0.05 * span)
    }
}

/// Renders `chart` to an SVG document string.
pub fn render(chart: &Chart) -> Result<String, String> {
    let all = || chart.traces.iter().flat_map(|t| t.points.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in all() {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x1.partial_cmp(&x0) != Some(std::cmp::Ordering::Greater) {
        x1 = x0 + 1.0;
    }
    let (x0, x1) = if x0.is_finite() { (x0, x1) } else { (0.0, 1.0) };
    let (y0, y1) = padded_range(y0, y1);
    let log_y = chart.log_y;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, HEIGHT)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut ctx = ChartBuilder::on(&root)
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(78)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| e.to_string())?;
        ctx.configure_mesh()
            .x_desc("time [s]")
            .y_desc(chart.y_label.as_str())
            .light_line_style(RGBColor(235, 235, 235))
            .y_label_formatter(&|v: &f64| {
                if log_y {
                    format!("1e{:.1}", v)
                } else {
                    format!("{:.3e}", v)
                }
            })
            .draw()
            .map_err(|e| e.to_string())?;
        for trace in &chart.traces {
            let color = trace.color;
            ctx.draw_series(LineSeries::new(
                trace.points.iter().copied(),
                color.stroke_width(1),
            ))
            .map_err(|e| e.to_string())?
            .label(trace.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color));
        }
        ctx.configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(190, 190, 190))
            .draw()
            .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}
