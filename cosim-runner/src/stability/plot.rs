//! The stability map: the growth rate of the least stable mode of the sampled-data loop against
//! the communication step, one line per plant variant, as an SVG (plotters).

use plotters::prelude::*;

use crate::report::plot::PALETTE;

/// The scale of the symmetric-logarithmic axis \[1/s\]: linear within a few hundredths per second,
/// where the elastic instabilities of this loop lie, logarithmic beyond, where the boundary
/// layer's chatter reaches hundreds per second.
const RATE_SCALE: f64 = 0.01;

/// The plotted coordinate of a growth rate: `asinh(rate / RATE_SCALE)`.
fn axis(rate: f64) -> f64 {
    (rate / RATE_SCALE).asinh()
}

/// A growth rate with two significant digits, for the axis labels.
fn rate_label(v: f64) -> String {
    let rate = RATE_SCALE * v.sinh();
    if rate.abs() < 1e-4 {
        "0".to_string()
    } else {
        let digits = (1 - rate.abs().log10().floor() as i32).max(0) as usize;
        format!("{rate:.digits$}")
    }
}

/// One line of the map: its label and `(h, growth rate)` points.
#[derive(Debug, Clone)]
pub struct MapLine {
    /// The legend entry, the plant variant (`m_p = 0.5 kg`).
    pub label: String,
    /// `(h, ln|lambda| / h)`: the communication step \[s\] and the growth rate of the least
    /// stable mode \[1/s\] at that step.
    pub points: Vec<(f64, f64)>,
}

fn draw(lines: &[MapLine], out: &mut String) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::with_string(out, (860, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let all = || lines.iter().flat_map(|l| l.points.iter());
    let (mut h_lo, mut h_hi) = (f64::INFINITY, 0.0_f64);
    let (mut y_lo, mut y_hi) = (0.0_f64, 0.0_f64);
    for &(h, y) in all() {
        h_lo = h_lo.min(h);
        h_hi = h_hi.max(h);
        if y.is_finite() {
            y_lo = y_lo.min(axis(y));
            y_hi = y_hi.max(axis(y));
        }
    }
    let pad = 0.05 * (y_hi - y_lo).max(1e-9);
    let mut chart = ChartBuilder::on(&root)
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(72)
        .caption(
            "growth rate ln|lambda|/h of the least stable mode (above 0: unstable; \
             symmetric log axis)",
            ("sans-serif", 16),
        )
        .build_cartesian_2d((h_lo..h_hi).log_scale(), (y_lo - pad)..(y_hi + pad))?;
    chart
        .configure_mesh()
        .x_desc("communication step h [s]")
        .y_desc("growth rate [1/s]")
        .x_label_formatter(&|h| format!("{h:.0e}"))
        .y_label_formatter(&|v| rate_label(*v))
        .draw()?;
    chart.draw_series(LineSeries::new(
        [(h_lo, 0.0), (h_hi, 0.0)],
        BLACK.stroke_width(1),
    ))?;
    for (i, line) in lines.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        chart
            .draw_series(LineSeries::new(
                line.points
                    .iter()
                    .filter(|p| p.1.is_finite())
                    .map(|&(h, y)| (h, axis(y))),
                color.stroke_width(2),
            ))?
            .label(line.label.clone())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], color.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

/// The map as an SVG document.
pub fn stability_map_svg(lines: &[MapLine]) -> Result<String, String> {
    let mut out = String::new();
    draw(lines, &mut out).map_err(|e| e.to_string())?;
    Ok(out)
}
