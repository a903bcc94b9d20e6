//! `report.html` of one run: self-contained (inline CSS and SVG, no script, no external
//! resource): links to the run's other files, the provenance, the verification table, and
//! plots of the run (magnitudes on log axes with their bands, a phase portrait).

use std::fmt::Write as _;
use std::path::Path;

use super::atomic::write_atomically;
use super::error::ReportError;
use super::plot::{
    decimated_column, derivative, envelope, render, thinned, Chart, Reference, Scale, Style, Trace,
    BAND, LIMIT, PALETTE,
};
use super::provenance::Provenance;
use super::series::Series;
use crate::scenario::{default_record, standard_connections};
use crate::verify::{Check, Verification};

/// Shared stylesheet of the run and matrix reports.
pub const STYLE: &str = "body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,sans-serif;\
margin:2rem auto;max-width:960px;color:#1d1d1f;line-height:1.45;padding:0 1rem}\
h1{font-size:1.6rem;margin-bottom:.2rem}h2{font-size:1.2rem;margin-top:2rem;\
border-bottom:1px solid #ddd;padding-bottom:.2rem}p.lead{color:#555;margin-top:0}\
table{border-collapse:collapse;width:100%;font-size:.85rem;margin:.5rem 0}\
th,td{border:1px solid #ddd;padding:.3rem .45rem;vertical-align:top;text-align:left}\
th{background:#f4f5f7}td.num{font-family:ui-monospace,Menlo,monospace}\
td,th{overflow-wrap:normal;word-break:normal}.tok{white-space:nowrap}\
nav.files{margin:.4rem 0;font-size:.9rem}dl.prov{display:grid;grid-template-columns:max-content \
minmax(0,1fr);gap:.15rem .8rem;margin:0;font-size:.9rem}dl.prov dt{color:#555}dl.prov dd{margin:0;\
overflow-wrap:anywhere}\
.ok{color:#0a7d32;font-weight:600}.bad{color:#b00020;font-weight:600}\
.warn{color:#8a5a00;font-weight:600}.na{color:#666;font-style:italic}.badge{display:inline-block;padding:.25rem .6rem;\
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
        let text = format!("{x:.4e}");
        match text.split_once('e') {
            Some((mantissa, exponent)) if mantissa.contains('.') => format!(
                "{}e{exponent}",
                mantissa.trim_end_matches('0').trim_end_matches('.')
            ),
            _ => text,
        }
    }
}

/// "held", "FAILED" with a class saying whether that was expected.
pub fn verdict_cell(check: &Check) -> String {
    if !check.applicable {
        return "<span class=\"na\">not applicable</span>".to_string();
    }
    let (text, class) = match (check.held, check.as_expected()) {
        (true, true) => ("held", "ok"),
        (false, true) => ("failed (expected)", "warn"),
        (true, false) => ("held (expected to fail)", "bad"),
        (false, false) => ("FAILED", "bad"),
    };
    format!("<span class=\"{class}\">{text}</span>")
}

pub(crate) fn figures_list(out: &mut String, figures: &std::collections::BTreeMap<String, f64>) {
    out.push_str("<dl class=\"figs\">");
    for (name, value) in figures {
        let _ = write!(out, "<dt>{}</dt><dd>{}</dd>", escape(name), number(*value));
    }
    out.push_str("</dl>");
}

/// How many violations of a check the report lists.
pub const LISTED_VIOLATIONS: usize = 10;

pub(crate) fn verification_table(out: &mut String, verification: &Verification) {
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
                .map(|(k, x)| format!("<span class=\"tok\">{}={}</span>", escape(k), number(*x)))
                .collect();
            let _ = write!(
                out,
                "<span class=\"tok\">t={}: {}</span><br><small>{}</small><br>",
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

/// The `<svg>` of `chart` in a `<figure>` with `caption`, or a note saying why it is missing.
pub fn figure(out: &mut String, caption: &str, chart: Result<String, String>) {
    match chart {
        Ok(svg) => {
            let _ = write!(
                out,
                "<figure>{svg}<figcaption>{}</figcaption></figure>",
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

fn column(series: &Series, name: &str) -> Result<usize, String> {
    series
        .column_index(name)
        .ok_or_else(|| format!("column {name} is not in the results"))
}

/// Linear min/max-decimated lines of `columns`, labelled by their names.
fn lines(series: &Series, columns: &[&str]) -> Result<Vec<Trace>, String> {
    columns
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let index = column(series, name)?;
            let points = decimated_column(series, index, |_| true, |y| y);
            Ok(Trace::line(name, points, i))
        })
        .collect()
}

fn level(at: f64, label: String, color: plotters::style::RGBColor) -> Reference {
    Reference { at, label, color }
}

/// The settle time as a vertical mark when the run lasts past it.
fn settle_mark(series: &Series, verification: &Verification) -> Vec<Reference> {
    let settle = verification.settings.settle_time;
    let end = series.rows.last().map_or(f64::NAN, |r| r[0]);
    if settle < end {
        vec![level(
            settle,
            format!("settle time {} s", number(settle)),
            BAND,
        )]
    } else {
        Vec::new()
    }
}

/// A log plot of the envelope of `|column|`, with `levels` and the settle-time mark.
fn magnitude_chart(
    series: &Series,
    verification: &Verification,
    key: &str,
    name: &str,
    y_label: &str,
    levels: Vec<Reference>,
) -> Result<String, String> {
    let index = column(series, name)?;
    let points = envelope(series, |row| row[index]);
    let mut chart = Chart::over_time(
        key,
        y_label,
        Scale::Log,
        vec![Trace::line(&format!("|{name}|"), points, 0)],
    );
    chart.levels = levels;
    chart.marks = settle_mark(series, verification);
    render(&chart)
}

/// The largest value of column `name` at or after `from`, if the column is recorded.
fn max_after(series: &Series, name: &str, from: f64) -> Option<f64> {
    let index = series.column_index(name)?;
    series
        .rows
        .iter()
        .filter(|r| r[0] >= from && r[index].is_finite())
        .map(|r| r[index])
        .reduce(f64::max)
}

fn abs_e_chart(series: &Series, verification: &Verification) -> Result<String, String> {
    let tolerance = verification.settings.tracking_tolerance;
    magnitude_chart(
        series,
        verification,
        "abs-e",
        "controller.e",
        "|e| [rad] (log scale)",
        vec![level(
            tolerance,
            format!("tolerance {} rad after the settle time", number(tolerance)),
            LIMIT,
        )],
    )
}

fn abs_s_chart(series: &Series, verification: &Verification) -> Result<String, String> {
    let eps_s = verification.settings.eps_s;
    let mut levels = vec![level(eps_s, format!("eps_s = {}", number(eps_s)), BAND)];
    if let Some(band) = max_after(series, "controller.band", verification.settings.settle_time)
        .filter(|b| *b > eps_s)
    {
        levels.push(level(
            band,
            format!("quasi-sliding band {} (largest after settle)", number(band)),
            LIMIT,
        ));
    }
    magnitude_chart(
        series,
        verification,
        "abs-s",
        "controller.s",
        "|s| [rad/s] (log scale)",
        levels,
    )
}

fn abs_w_tip_chart(series: &Series, verification: &Verification) -> Result<String, String> {
    magnitude_chart(
        series,
        verification,
        "abs-w-tip",
        "plant.w_tip",
        "|w_tip| [m] (log scale)",
        Vec::new(),
    )
}

/// `theta_dot` beside the reference rate `theta_d_dot`: the recorded column when there is
/// one, else the central difference of the recorded `theta_d`.
fn reference_rate(series: &Series) -> Result<(Vec<f64>, &'static str), String> {
    if let Some(index) = series.column_index("controller.theta_d_dot") {
        return Ok((
            series.rows.iter().map(|r| r[index]).collect(),
            "controller.theta_d_dot",
        ));
    }
    let index = column(series, "controller.theta_d")?;
    Ok((
        derivative(series, index),
        "theta_d_dot (difference of theta_d)",
    ))
}

fn rates_chart(series: &Series) -> Result<String, String> {
    let index = column(series, "plant.theta_dot")?;
    let (reference, label) = reference_rate(series)?;
    let reference_points: Vec<Vec<f64>> = series
        .rows
        .iter()
        .zip(&reference)
        .map(|(r, x)| vec![r[0], *x])
        .collect();
    let columns = ["time".to_string(), label.to_string()];
    let reference_series = Series {
        columns: &columns,
        rows: &reference_points,
        recorded: series.recorded,
    };
    let theta_dot = Trace::line(
        "plant.theta_dot",
        decimated_column(series, index, |_| true, |y| y),
        0,
    );
    let mut reference = Trace::line(
        label,
        decimated_column(&reference_series, 1, |_| true, |y| y),
        1,
    );
    reference.style = Style::Dashed;
    render(&Chart::over_time(
        "rates",
        "rate [rad/s]",
        Scale::Linear,
        vec![theta_dot, reference],
    ))
}

/// The phase portrait `(e, e_dot)` of the rows at or after `from`, thinned to about a pixel.
fn phase_chart(series: &Series, key: &str, from: f64) -> Result<String, String> {
    let e = column(series, "controller.e")?;
    let theta_dot = column(series, "plant.theta_dot")?;
    let (reference, _) = reference_rate(series)?;
    let points: Vec<(f64, f64)> = series
        .rows
        .iter()
        .zip(&reference)
        .filter(|(r, _)| r[0] >= from)
        .map(|(r, x)| (r[e], r[theta_dot] - x))
        .collect();
    let start = points.iter().find(|p| p.0.is_finite() && p.1.is_finite());
    let mut traces = vec![Trace::line("(e, e_dot)", thinned(&points, 600.0), 0)];
    if let Some(&first) = start {
        traces.push(Trace {
            label: format!("start, t = {} s", number(from.max(series.rows[0][0]))),
            points: vec![first],
            color: PALETTE[1],
            style: Style::Dots,
        });
    }
    render(&Chart {
        key: key.to_string(),
        x_label: "e [rad]".to_string(),
        y_label: "e_dot [rad/s]".to_string(),
        x_scale: Scale::Linear,
        y_scale: Scale::Linear,
        traces,
        levels: Vec::new(),
        marks: Vec::new(),
        include_y: Vec::new(),
        width: super::plot::WIDTH,
        height: 340.0,
    })
}

/// The integrated finite-time bound `V_bound(t)^(1-n) = V(t0)^(1-n) - alpha (1-n) (t - t0)`
/// (docs/model.md, section 'Finite-time bounds') at 400 points, while above `floor`.
fn lyapunov_bound(verification: &Verification, t0: f64, t1: f64, floor: f64) -> Option<Trace> {
    let figures = &verification.check("reaching_time")?.figures;
    let (v0, alpha, n) = (figures.get("v0")?, figures.get("alpha")?, figures.get("n")?);
    if !(v0.is_finite() && *v0 > 0.0 && alpha.is_finite() && *alpha > 0.0 && *n < 1.0) {
        return None;
    }
    let points = (0..=400)
        .map(|i| t0 + (t1 - t0) * f64::from(i) / 400.0)
        .map_while(|t| {
            let base = v0.powf(1.0 - n) - alpha * (1.0 - n) * (t - t0);
            let v = base.powf(1.0 / (1.0 - n));
            (base > 0.0 && v >= floor).then_some((t, v))
        })
        .collect();
    Some(Trace {
        label: "finite-time bound V_bound(t)".to_string(),
        points,
        color: BAND,
        style: Style::Dashed,
    })
}

fn lyapunov_chart(series: &Series, verification: &Verification) -> Result<String, String> {
    let index = column(series, "controller.V")?;
    let points = decimated_column(series, index, |v| v > 0.0, |v| v);
    let (Some(first), Some(last)) = (series.rows.first(), series.rows.last()) else {
        return Err("no rows".to_string());
    };
    let floor = points.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let mut traces = vec![Trace::line("controller.V", points, 0)];
    traces.extend(lyapunov_bound(verification, first[0], last[0], floor));
    render(&Chart::over_time("v", "V (log scale)", Scale::Log, traces))
}

fn linear_chart(
    series: &Series,
    key: &str,
    y_label: &str,
    columns: &[&str],
) -> Result<String, String> {
    lines(series, columns)
        .and_then(|traces| render(&Chart::over_time(key, y_label, Scale::Linear, traces)))
}

/// Recorded columns that no plot above shows: those a scenario's `record` adds.
fn added_columns<'a>(series: &'a Series) -> Vec<&'a str> {
    let known: Vec<String> = standard_connections()
        .into_iter()
        .map(|[from, _]| from)
        .chain(default_record())
        .chain(["time".to_string(), "controller.u".to_string()])
        .collect();
    series
        .columns
        .iter()
        .filter(|c| !known.contains(c))
        .map(String::as_str)
        .collect()
}

/// `args` as one shell line (arguments with spaces or quotes single-quoted).
fn shell_line(args: &[String]) -> String {
    args.iter()
        .map(|a| {
            if !a.is_empty()
                && a.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "-_./=,:+@".contains(c))
            {
                a.clone()
            } else {
                format!("'{}'", a.replace('\'', "'\\''"))
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The provenance block (`<section id="provenance">`).
pub fn provenance_block(out: &mut String, provenance: &Provenance) {
    let p = provenance;
    let _ = write!(
        out,
        "<section id=\"provenance\"><h2>Provenance</h2><dl class=\"prov\">\
         <dt>command line</dt><dd><code>{command}</code></dd>\
         <dt>version</dt><dd>cosim-runner {version}, git revision <code>{revision}</code></dd>\
         <dt>date (UTC)</dt><dd><time>{date}</time></dd>",
        command = escape(&shell_line(&p.command_line)),
        version = escape(&p.version),
        revision = escape(&p.git_revision),
        date = escape(&p.date),
    );
    for (role, fmu) in [("plant", &p.plant), ("controller", &p.controller)] {
        let _ = write!(
            out,
            "<dt>{role} FMU</dt><dd>{} <code>{}</code>, GUID <code class=\"guid\">{}</code></dd>",
            escape(&fmu.model_name),
            escape(&fmu.path),
            escape(&fmu.guid)
        );
    }
    let _ = write!(
        out,
        "<dt>coupling</dt><dd>{}</dd><dt>time grid</dt><dd>communication step h = {} s, \
         from {} s to {} s, a row every {} s</dd><dt>parameters changed from the FMUs' start \
         values</dt><dd>",
        escape(p.coupling_text()),
        step_text(p.step),
        number(p.start),
        number(p.stop),
        step_text(p.output_interval)
    );
    if p.changed_parameters.is_empty() {
        out.push_str("none");
    } else {
        let list: Vec<String> = p
            .changed_parameters
            .iter()
            .map(|c| {
                format!(
                    "<span class=\"tok\"><code>{}.{}</code> = {} (start {})</span>",
                    c.fmu,
                    escape(&c.name),
                    c.value,
                    c.start
                        .map_or_else(|| "none".to_string(), |s| s.to_string())
                )
            })
            .collect();
        out.push_str(&list.join(", "));
    }
    out.push_str("</dd></dl></section>");
}

/// A step or interval in seconds in its shortest form (`1e-4`, `0.01`).
pub fn step_text(x: f64) -> String {
    if (1e-3..1e3).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// The links of a report to the run's other files.
pub const FILE_LINKS: &str = "<nav class=\"files\">files of this run: \
<a href=\"results.csv\">results.csv</a> · <a href=\"verification.json\">verification.json</a></nav>";

/// The HTML document of one run.
pub fn report_html(
    scenario_name: &str,
    scenario_description: &str,
    series: &Series,
    verification: &Verification,
    provenance: &Provenance,
) -> String {
    let mut out = String::with_capacity(1 << 20);
    let unexpected =
        verification.unexpected_failures().len() + verification.unexpected_passes().len();
    let _ = write!(
        out,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
         <title>{name} — cosim-runner report</title><style>{STYLE}</style></head><body>\
         {FILE_LINKS}<h1>{name}</h1><p class=\"lead\">{description}</p><p>{badge} — law {law:?}, \
         {coupling} coupling, communication step h = {h} s, {samples} samples</p>",
        name = escape(scenario_name),
        description = escape(scenario_description),
        badge = if unexpected == 0 {
            "<span class=\"badge ok\">every check as expected</span>".to_string()
        } else {
            format!("<span class=\"badge bad\">{unexpected} check(s) not as expected</span>")
        },
        law = verification.settings.law,
        coupling = if provenance.coupling == "jacobi" {
            "Jacobi"
        } else {
            "Gauss-Seidel"
        },
        h = step_text(verification.settings.step),
        samples = series.recorded,
    );
    out.push_str("<h2>Verification (definitions: docs/verification.md)</h2>");
    verification_table(&mut out, verification);
    out.push_str("<h2>Summary figures</h2>");
    figures_list(&mut out, &verification.figures);
    provenance_block(&mut out, provenance);
    out.push_str(
        "<h2>Plots</h2><p class=\"lead\">Decimated to about one point per pixel column (the \
         minimum and maximum, or on a log axis the largest magnitude); results.csv holds every \
         sample.</p>",
    );
    let settle = verification.settings.settle_time;
    let plots: [(&str, Result<String, String>); 12] = [
        (
            "Hub angle theta (plant) and reference theta_d (controller)",
            linear_chart(
                series,
                "theta",
                "angle [rad]",
                &["plant.theta", "controller.theta_d"],
            ),
        ),
        (
            "Tracking error |e| = |theta - theta_d| on a log scale, with the tracking tolerance \
             that must hold after the settle time (dashed) and the settle time (dotted)",
            abs_e_chart(series, verification),
        ),
        (
            "Hub rate theta_dot (plant) beside the reference rate theta_d_dot (dashed)",
            rates_chart(series),
        ),
        (
            "Tip deflection w_tip, signed (the start-up transient dominates the scale)",
            linear_chart(series, "w-tip", "w_tip [m]", &["plant.w_tip"]),
        ),
        (
            "Tip deflection |w_tip| on a log scale: the residual vibration after the start-up \
             transient",
            abs_w_tip_chart(series, verification),
        ),
        (
            "Hub torque u (held over each communication step)",
            linear_chart(series, "u", "u [N m]", &["controller.u"]),
        ),
        (
            "Sliding variable |s| on a log scale with the reaching band eps_s (dashed; for the \
             tip-rate law also the controller's quasi-sliding band when recorded): a band exit \
             is a rise above the dashed line",
            abs_s_chart(series, verification),
        ),
        (
            "Lyapunov function V on a log scale, with the integrated finite-time bound \
             V_bound(t)^(1-n) = V(0)^(1-n) - alpha (1-n) t (dashed; r_max of the reaching phase)",
            lyapunov_chart(series, verification),
        ),
        (
            "Phase portrait e_dot against e over the whole run: the reaching phase from the \
             start (dot) onto the sliding surface and along it into the origin",
            phase_chart(series, "phase", f64::NEG_INFINITY),
        ),
        (
            "Phase portrait e_dot against e after the settle time: the steady-state motion",
            phase_chart(series, "phase-settled", settle),
        ),
        (
            "Exponents p (surface) and r (reaching) in use",
            linear_chart(
                series,
                "exponents",
                "exponent",
                &["controller.p", "controller.r"],
            ),
        ),
        (
            "Disturbance torque tau_d acting on the hub (plant)",
            linear_chart(series, "tau-d", "tau_d [N m]", &["plant.tau_d_total"]),
        ),
    ];
    for (caption, chart) in plots {
        figure(&mut out, caption, chart);
    }
    for name in added_columns(series) {
        figure(
            &mut out,
            &format!("{name} (recorded by the scenario)"),
            linear_chart(series, &format!("added-{name}"), name, &[name]),
        );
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
    provenance: &Provenance,
) -> Result<(), ReportError> {
    series.validate(path)?;
    let html = report_html(
        scenario_name,
        scenario_description,
        series,
        verification,
        provenance,
    );
    write_atomically(path, html.as_bytes())
}
