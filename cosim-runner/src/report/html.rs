//! `report.html` of one run: self-contained (inline CSS and SVG, no script,
//! no external resource), plots of the run and the verification table.

use std::fmt::Write as _;
use std::path::Path;

use super::atomic::write_atomically;
use super::error::ReportError;
use super::plot::{decimated_column, render, Chart, Trace, BAND, PALETTE};
use super::series::Series;
use crate::verify::{Check, Verification};

/// Shared stylesheet of the run and matrix reports.
pub const STYLE: &str = "body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,sans-serif;\
margin:2rem auto;max-width:960px;color:#1d1d1f;line-height:1.45;padding:0 1rem}\
h1{font-size:1.6rem;margin-bottom:.2rem}h2{font-size:1.2rem;margin-top:2rem;\
border-bottom:1px solid #ddd;padding-bottom:.2rem}p.lead{color:#555;margin-top:0}\
table{border-collapse:collapse;width:100%;font-size:.85rem;margin:.5rem 0}\
th,td{border:1px solid #ddd;padding:.3rem .45rem;vertical-align:top;text-align:left}\
th{background:#f4f5f7}td.num{font-family:ui-monospace,Menlo,monospace;white-space:nowrap}\
.ok{color:#0a7d32;font-weight:600}.bad{color:#b00020;font-weight:600}\
.warn{color:#8a5a00;font-weight:600}.badge{display:inline-block;padding:.25rem .6rem;\
border-radius:4px;font-weight:600}.badge.ok{background:#e3f4e8}.badge.bad{background:#fbe4e7}\
figure{margin:1.2rem 0;border:1px solid #e3e3e3;padding:.5rem;border-radius:4px}\
figcaption{font-size:.85rem;color:#444;margin-top:.3rem}figure svg{width:100%;height:auto}\
dl.figs{display:grid;grid-template-columns:max-content auto;gap:.1rem .8rem;margin:0}\
dl.figs dt{color:#555}dl.figs dd{margin:0;font-family:ui-monospace,Menlo,monospace}\
.note{color:#8a5a00;font-style:italic}code{font-size:.9em}";

/// `text` with `& < > " '` escaped for HTML text and attributes.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// A figure for a table: integers as integers, others with 5 significant
/// digits, non-finite as `∞`, `-∞`, `NaN`.
pub fn number(x: f64) -> String {
    if x.is_nan() {
        "NaN".to_string()
    } else if x.is_infinite() {
        if x > 0.0 { "∞" } else { "-∞" }.to_string()
    } else if x == x.trunc() && x.abs() < 1e15 {
        format!("{x}")
    } else if (1e-3..1e5).contains(&x.abs()) {
        format!("{x:.5}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    } else {
        format!("{x:.4e}")
    }
}

/// "held", "FAILED" with a class saying whether that was expected.
pub fn verdict_cell(check: &Check) -> String {
    let (text, class) = match (check.held, check.as_expected()) {
        (true, true) => ("held", "ok"),
        (false, true) => ("failed (expected)", "warn"),
        (true, false) => ("held (expected to fail)", "bad"),
        (false, false) => ("FAILED", "bad"),
    };
    format!("<span class=\"{class}\">{text}</span>")
}

fn figures_list(out: &mut String, figures: &std::collections::BTreeMap<String, f64>) {
    out.push_str("<dl class=\"figs\">");
    for (name, value) in figures {
        let _ = write!(out, "<dt>{}</dt><dd>{}</dd>", escape(name), number(*value));
    }
    out.push_str("</dl>");
}

/// How many violations of a check the report lists.
pub const LISTED_VIOLATIONS: usize = 10;

fn verification_table(out: &mut String, verification: &Verification) {
    out.push_str(
        "<table><thead><tr><th>check</th><th>expected</th><th>result</th><th>figures</th>\
         <th>first violations (t: margin; values)</th></tr></thead><tbody>",
    );
    for check in &verification.checks {
        let _ = write!(
            out,
            "<tr><td><code>{}</code><br><small>{}</small></td><td>{}</td><td>{}<br>\
             <small>{} violation(s)</small></td><td>",
            escape(&check.name),
            escape(&check.description),
            if check.expected_to_hold {
                "hold"
            } else {
                "fail"
            },
            verdict_cell(check),
            check.violation_count
        );
        figures_list(out, &check.figures);
        out.push_str("</td><td class=\"num\">");
        for v in check.violations.iter().take(LISTED_VIOLATIONS) {
            let values: Vec<String> = v
                .values
                .iter()
                .map(|(k, x)| format!("{}={}", escape(k), number(*x)))
                .collect();
            let _ = write!(
                out,
                "t={}: {}<br><small>{}</small><br>",
                number(v.t),
                number(v.margin),
                values.join(", ")
            );
        }
        if check.violations.is_empty() {
            out.push('—');
        }
        out.push_str("</td></tr>");
    }
    out.push_str("</tbody></table>");
}

/// One plot request: columns to draw, caption, axis label.
struct PlotRequest {
    caption: &'static str,
    y_label: &'static str,
    columns: &'static [&'static str],
}

const PLOTS: [PlotRequest; 7] = [
    PlotRequest {
        caption: "Hub angle theta (plant) and reference theta_d (controller)",
        y_label: "angle [rad]",
        columns: &["plant.theta", "controller.theta_d"],
    },
    PlotRequest {
        caption: "Tracking error e = theta - theta_d",
        y_label: "e [rad]",
        columns: &["controller.e"],
    },
    PlotRequest {
        caption: "Hub rate theta_dot",
        y_label: "theta_dot [rad/s]",
        columns: &["plant.theta_dot"],
    },
    PlotRequest {
        caption: "Tip deflection w_tip (not controlled by the collocated law, only bounded)",
        y_label: "w_tip [m]",
        columns: &["plant.w_tip"],
    },
    PlotRequest {
        caption: "Hub torque u (held over each communication step)",
        y_label: "u [N m]",
        columns: &["controller.u"],
    },
    PlotRequest {
        caption: "Sliding variable s with the reaching band ±eps_s (grey)",
        y_label: "s [rad/s]",
        columns: &["controller.s"],
    },
    PlotRequest {
        caption: "Exponents p (surface) and r (reaching) in use",
        y_label: "exponent",
        columns: &["controller.p", "controller.r"],
    },
];

fn figure(out: &mut String, caption: &str, chart: Result<String, String>) {
    match chart {
        Ok(svg) => {
            let body = svg.find("<svg").map_or(svg.as_str(), |start| &svg[start..]);
            let _ = write!(
                out,
                "<figure>{body}<figcaption>{}</figcaption></figure>",
                escape(caption)
            );
        }
        Err(reason) => {
            let _ = write!(
                out,
                "<p class=\"note\">Plot “{}” skipped: {}</p>",
                escape(caption),
                escape(&reason)
            );
        }
    }
}

fn traces(series: &Series, columns: &[&str]) -> Result<Vec<Trace>, String> {
    let mut out = Vec::new();
    for (i, name) in columns.iter().enumerate() {
        let index = series
            .column_index(name)
            .ok_or_else(|| format!("column {name} is not in the results"))?;
        out.push(Trace {
            label: (*name).to_string(),
            points: decimated_column(series, index, |_| true, |y| y),
            color: PALETTE[i % PALETTE.len()],
        });
    }
    Ok(out)
}

/// The band `±eps` over the time span of `traces`.
fn band(traces: &[Trace], eps: f64) -> [Trace; 2] {
    let first = traces.iter().filter_map(|t| t.points.first()).map(|p| p.0);
    let last = traces.iter().filter_map(|t| t.points.last()).map(|p| p.0);
    let (t0, t1) = (
        first.fold(f64::INFINITY, f64::min),
        last.fold(f64::NEG_INFINITY, f64::max),
    );
    [eps, -eps].map(|y| Trace {
        label: if y > 0.0 { "±eps_s" } else { "" }.to_string(),
        points: vec![(t0, y), (t1, y)],
        color: BAND,
    })
}

/// `log10` of the integrated finite-time bound
/// `V_bound(t)^(1-n) = V(t0)^(1-n) - alpha (1-n) (t - t0)` (docs/model.md, section
/// 'Finite-time bounds')
/// at 400 points, while above `10^floor_log10`.
fn lyapunov_bound(
    verification: &Verification,
    t0: f64,
    t1: f64,
    floor_log10: f64,
) -> Option<Trace> {
    let figures = &verification.check("reaching_time")?.figures;
    let (v0, alpha, n) = (figures.get("v0")?, figures.get("alpha")?, figures.get("n")?);
    if !(v0.is_finite() && *v0 > 0.0 && alpha.is_finite() && *alpha > 0.0 && *n < 1.0) {
        return None;
    }
    let points = (0..=400)
        .map(|i| t0 + (t1 - t0) * f64::from(i) / 400.0)
        .map_while(|t| {
            let base = v0.powf(1.0 - n) - alpha * (1.0 - n) * (t - t0);
            let log_v = base.log10() / (1.0 - n);
            (base > 0.0 && log_v >= floor_log10).then_some((t, log_v))
        })
        .collect();
    Some(Trace {
        label: "finite-time bound V_bound(t)".to_string(),
        points,
        color: BAND,
    })
}

fn lyapunov_chart(series: &Series, verification: &Verification) -> Result<String, String> {
    let index = series
        .column_index("controller.V")
        .ok_or("column controller.V is not in the results")?;
    let points = decimated_column(series, index, |v| v > 0.0, f64::log10);
    let (Some(first), Some(last)) = (series.rows.first(), series.rows.last()) else {
        return Err("no rows".to_string());
    };
    let floor = points.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let mut traces = vec![Trace {
        label: "controller.V".to_string(),
        points,
        color: PALETTE[0],
    }];
    traces.extend(lyapunov_bound(verification, first[0], last[0], floor));
    render(&Chart {
        y_label: "V (log10 scale)".to_string(),
        log_y: true,
        traces,
    })
}

/// The HTML document of one run.
pub fn report_html(
    scenario_name: &str,
    scenario_description: &str,
    series: &Series,
    verification: &Verification,
) -> String {
    let mut out = String::with_capacity(1 << 20);
    let unexpected =
        verification.unexpected_failures().len() + verification.unexpected_passes().len();
    let _ = write!(
        out,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
         <title>{name} — cosim-runner report</title><style>{STYLE}</style></head><body>\
         <h1>{name}</h1><p class=\"lead\">{description}</p><p>{badge} — law {law:?}, \
         communication step h = {h}, {samples} samples</p>",
        name = escape(scenario_name),
        description = escape(scenario_description),
        badge = if unexpected == 0 {
            "<span class=\"badge ok\">every check as expected</span>".to_string()
        } else {
            format!("<span class=\"badge bad\">{unexpected} check(s) not as expected</span>")
        },
        law = verification.settings.law,
        h = number(verification.settings.step),
        samples = series.rows.len(),
    );
    out.push_str("<h2>Verification (definitions: docs/verification.md)</h2>");
    verification_table(&mut out, verification);
    out.push_str("<h2>Summary figures</h2>");
    figures_list(&mut out, &verification.figures);
    out.push_str(
        "<h2>Plots</h2><p class=\"lead\">Decimated to the minimum and maximum per \
                  pixel column; results.csv holds every sample.</p>",
    );
    for request in &PLOTS {
        let chart = traces(series, request.columns).and_then(|mut traces| {
            if request.columns == ["controller.s"] {
                traces.extend(band(&traces, verification.settings.eps_s));
            }
            render(&Chart {
                y_label: request.y_label.to_string(),
                log_y: false,
                traces,
            })
        });
        figure(&mut out, request.caption, chart);
        if request.columns == ["controller.s"] {
            figure(
                &mut out,
                "Lyapunov function V on a log scale, with the integrated finite-time bound \
                 V_bound(t)^(1-n) = V(0)^(1-n) - alpha (1-n) t (grey; r_max of the reaching phase)",
                lyapunov_chart(series, verification),
            );
        }
    }
    out.push_str("</body></html>\n");
    out
}

/// Writes `report.html` atomically to `path`.
pub fn write_report_html(
    path: &Path,
    scenario_name: &str,
    scenario_description: &str,
    series: &Series,
    verification: &Verification,
) -> Result<(), ReportError> {
    series
        .validate()
        .map_err(|reason| ReportError::InvalidSeries {
            path: path.to_path_buf(),
            reason,
        })?;
    let html = report_html(scenario_name, scenario_description, series, verification);
    write_atomically(path, html.as_bytes())
}
