//! `report.html` of a general system (docs/systems.md, section 'Result files'): whatever the
//! instances are called and whatever FMUs they are. With plant-side checks (an instance is a
//! `FlexibleLink`), the verification table and the plant-side plots under the plant's instance
//! name (hub angle beside the reference, hub rate, torque, tip deflection signed and on a log
//! scale, disturbance); then one plot per recorded variable, grouped per instance in instance
//! order; then the instances (model, archive, GUID) and the run's provenance.

use std::fmt::Write as _;

use super::html::{escape, figure, figures_list, number, step_text, verification_table, STYLE};
use super::plot::{decimated_column, envelope, render, Chart, Scale, Style, Trace};
use super::provenance::{now, GIT_REVISION, VERSION};
use super::series::Series;
use crate::system::ReferenceSpec;
use crate::verify::Verification;

/// One FMU instance of the system, as the report lists it.
#[derive(Debug, Clone)]
pub struct ReportedInstance {
    /// The instance name: the prefix `name.` of its columns.
    pub name: String,
    /// `modelName` of its model description.
    pub model_name: String,
    /// The archive's path as the system gives it.
    pub fmu: String,
    /// `guid` of its model description.
    pub guid: String,
}

/// The plant-side checks of a system with a `FlexibleLink` instance.
#[derive(Debug, Clone, Copy)]
pub struct PlantSideReport<'a> {
    /// The plant-side checks' outcome and figures.
    pub verification: &'a Verification,
    /// The `FlexibleLink` instance's name.
    pub plant: &'a str,
    /// The column of the output that drives the plant's torque input `u` (`pd.u`), if any.
    pub torque: Option<&'a str>,
    /// The column of the controller's reference `theta_d`, if it has one.
    pub reference: Option<&'a str>,
    /// Otherwise the system's declared reference.
    pub declared_reference: Option<&'a ReferenceSpec>,
}

/// What the report of one general system run shows besides its rows.
#[derive(Debug, Clone, Copy)]
pub struct SystemReport<'a> {
    /// The system's name, the report's title.
    pub name: &'a str,
    /// The system's description, as its file gives it.
    pub description: &'a str,
    /// The FMU instances, in declaration order.
    pub instances: &'a [ReportedInstance],
    /// The Gauss-Seidel step order (instance names).
    pub order: &'a [String],
    /// `gauss-seidel` or `jacobi`.
    pub coupling: &'a str,
    /// The communication step (s).
    pub step: f64,
    /// The start time (s).
    pub start: f64,
    /// The stop time (s).
    pub stop: f64,
    /// The interval between recorded rows (s).
    pub output_interval: f64,
    /// The plant-side checks, when the system has a `FlexibleLink` instance.
    pub plant_side: Option<PlantSideReport<'a>>,
}

/// The plot key of recorded column `column`.
pub fn variable_key(column: &str) -> String {
    format!("var-{column}")
}

/// A linear plot of the named columns over time, each min/max-decimated; `Err` with the reason
/// when a column is not recorded.
fn columns_chart(
    series: &Series,
    key: &str,
    y_label: &str,
    columns: &[&str],
) -> Result<String, String> {
    let traces = columns
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let index = series
                .column_index(name)
                .ok_or_else(|| format!("column {name} is not in the results"))?;
            let points = decimated_column(series, index, |_| true, |y| y);
            Ok(Trace::line(name, points, i))
        })
        .collect::<Result<Vec<Trace>, String>>()?;
    render(&Chart::over_time(key, y_label, Scale::Linear, traces))
}

/// The hub angle of the plant beside the reference: the controller's `theta_d` column, else
/// the system's declared reference (dashed), else the angle alone.
fn angle_chart(series: &Series, side: &PlantSideReport) -> Result<String, String> {
    let theta = format!("{}.theta", side.plant);
    let mut columns = vec![theta.as_str()];
    columns.extend(side.reference);
    let mut chart = Chart::over_time("plant-theta", "angle [rad]", Scale::Linear, Vec::new());
    for (i, name) in columns.iter().enumerate() {
        let index = series
            .column_index(name)
            .ok_or_else(|| format!("column {name} is not in the results"))?;
        let points = decimated_column(series, index, |_| true, |y| y);
        chart.traces.push(Trace::line(name, points, i));
    }
    if let (None, Some(theta_d), Some(first), Some(last)) = (
        side.reference,
        side.declared_reference,
        series.rows.first(),
        series.rows.last(),
    ) {
        // 400 points over the run are as fine as the decimated columns beside it.
        let (t0, t1) = (first[0], last[0]);
        let points = (0..=400)
            .map(|i| t0 + (t1 - t0) * f64::from(i) / 400.0)
            .map(|t| (t, theta_d.sample(t).0))
            .collect();
        let mut trace = Trace::line("reference theta_d (declared by the system)", points, 1);
        trace.style = Style::Dashed;
        chart.traces.push(trace);
    }
    render(&chart)
}

/// `|column|` on a log scale (the per-bucket envelope of the magnitude).
fn magnitude_chart(
    series: &Series,
    key: &str,
    y_label: &str,
    name: &str,
) -> Result<String, String> {
    let index = series
        .column_index(name)
        .ok_or_else(|| format!("column {name} is not in the results"))?;
    let points = envelope(series, |row| row[index]);
    render(&Chart::over_time(
        key,
        y_label,
        Scale::Log,
        vec![Trace::line(&format!("|{name}|"), points, 0)],
    ))
}

/// The plant-side plots, under the plant's instance name.
fn plant_side_plots(out: &mut String, series: &Series, side: &PlantSideReport) {
    let p = side.plant;
    let _ = write!(
        out,
        "<h2>Plant-side plots (FlexibleLink instance <code>{}</code>)</h2>",
        escape(p)
    );
    let column = |name: &str| format!("{p}.{name}");
    let (theta_dot, w_tip, tau_d) = (column("theta_dot"), column("w_tip"), column("tau_d_total"));
    figure(
        out,
        &format!(
            "Hub angle {p}.theta beside the reference theta_d of the tracking check{}",
            side.reference.map_or_else(
                || if side.declared_reference.is_some() {
                    " (the system's reference, dashed)".to_string()
                } else {
                    String::new()
                },
                |r| format!(" ({r})")
            )
        ),
        angle_chart(series, side),
    );
    figure(
        out,
        &format!("Hub rate {theta_dot}"),
        columns_chart(series, "plant-theta-dot", "rate [rad/s]", &[&theta_dot]),
    );
    match side.torque {
        Some(torque) => figure(
            out,
            &format!("Hub torque {torque} into {p}.u (held over each communication step)"),
            columns_chart(series, "plant-u", "u [N m]", &[torque]),
        ),
        None => figure(
            out,
            &format!("Hub torque into {p}.u"),
            Err(format!("no output drives {p}.u")),
        ),
    }
    figure(
        out,
        &format!("Tip deflection {w_tip}, signed"),
        columns_chart(series, "plant-w-tip", "w_tip [m]", &[&w_tip]),
    );
    figure(
        out,
        &format!("Tip deflection |{w_tip}| on a log scale: the residual vibration"),
        magnitude_chart(series, "plant-abs-w-tip", "|w_tip| [m] (log scale)", &w_tip),
    );
    figure(
        out,
        &format!("Disturbance torque {tau_d} acting on the hub"),
        columns_chart(series, "plant-tau-d", "tau_d [N m]", &[&tau_d]),
    );
}

/// One plot per recorded column, grouped per instance (columns `instance.variable`, in the
/// order of the results).
fn variable_plots(out: &mut String, series: &Series, instances: &[ReportedInstance]) {
    out.push_str(
        "<h2>Recorded variables</h2><p class=\"lead\">One plot per column of results.csv, per \
         instance; decimated to about one point per pixel column (the minimum and the maximum); \
         Integer and Boolean values as numbers (true = 1).</p>",
    );
    for instance in instances {
        let prefix = format!("{}.", instance.name);
        let columns: Vec<&String> = series
            .columns
            .iter()
            .filter(|c| c.starts_with(&prefix))
            .collect();
        let _ = write!(
            out,
            "<h3 id=\"instance-{name}\">Instance <code>{name}</code> ({model}), {n} recorded \
             variable(s)</h3>",
            name = escape(&instance.name),
            model = escape(&instance.model_name),
            n = columns.len()
        );
        for name in columns {
            figure(
                out,
                name,
                columns_chart(series, &variable_key(name), name, &[name]),
            );
        }
    }
}

/// The instances and what produced the files.
fn provenance(out: &mut String, report: &SystemReport) {
    out.push_str(
        "<section id=\"provenance\"><h2>Instances and provenance</h2><table><thead><tr>\
         <th>instance</th><th>model</th><th>FMU</th><th>GUID</th></tr></thead><tbody>",
    );
    for i in report.instances {
        let _ = write!(
            out,
            "<tr><td><code>{}</code></td><td>{}</td><td><code>{}</code></td>\
             <td><code class=\"guid\">{}</code></td></tr>",
            escape(&i.name),
            escape(&i.model_name),
            escape(&i.fmu),
            escape(&i.guid)
        );
    }
    let command: Vec<String> = crate::report::provenance::command_line();
    let _ = write!(
        out,
        "</tbody></table><dl class=\"prov\"><dt>command line</dt><dd><code>{}</code></dd>\
         <dt>version</dt><dd>cosim-runner {}, git revision <code>{}</code></dd>\
         <dt>date (UTC)</dt><dd><time>{}</time></dd><dt>coupling</dt><dd>{}</dd>\
         <dt>step order</dt><dd>{}</dd><dt>time grid</dt><dd>communication step h = {} s, from \
         {} s to {} s, a row every {} s</dd></dl></section>",
        escape(&command.join(" ")),
        escape(VERSION),
        escape(GIT_REVISION),
        escape(&now()),
        escape(report.coupling),
        escape(&report.order.join(", ")),
        step_text(report.step),
        number(report.start),
        number(report.stop),
        step_text(report.output_interval),
    );
}

/// The HTML document of one general system run.
pub fn system_report_html(report: &SystemReport, series: &Series) -> String {
    let mut out = String::with_capacity(1 << 20);
    let verification = report.plant_side.map(|side| side.verification);
    let badge = match verification {
        None => "<span class=\"na\">no checks: no instance is a FlexibleLink</span>".to_string(),
        Some(v) => {
            let unexpected = v.unexpected_failures().len() + v.unexpected_passes().len();
            if unexpected == 0 {
                "<span class=\"badge ok\">every applicable check as expected</span>".to_string()
            } else {
                format!("<span class=\"badge bad\">{unexpected} check(s) not as expected</span>")
            }
        }
    };
    let _ = write!(
        out,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
         <title>{name} — cosim-runner report</title><style>{STYLE}</style></head><body>\
         <nav class=\"files\">files of this run: <a href=\"results.csv\">results.csv</a>{json}\
         </nav><h1>{name}</h1><p class=\"lead\">{description}</p><p>{badge} — {n} instances, \
         {coupling} coupling, communication step h = {h} s, {samples} samples</p>",
        name = escape(report.name),
        json = if verification.is_some() {
            " · <a href=\"verification.json\">verification.json</a>"
        } else {
            ""
        },
        description = escape(report.description),
        n = report.instances.len(),
        coupling = escape(report.coupling),
        h = step_text(report.step),
        samples = series.recorded,
    );
    if let Some(side) = &report.plant_side {
        out.push_str("<h2>Verification (definitions: docs/verification.md)</h2>");
        verification_table(&mut out, side.verification);
        out.push_str("<h2>Summary figures</h2>");
        figures_list(&mut out, &side.verification.figures);
        plant_side_plots(&mut out, series, side);
    }
    variable_plots(&mut out, series, report.instances);
    provenance(&mut out, report);
    out.push_str("</body></html>\n");
    out
}
