//! `sweep.html` beside `sweep.csv`: a sweep at a glance. The pass/fail map over the two swept
//! parameters with the most distinct values (payload against length when nothing varies), the
//! tracking error after the settle time against every swept parameter on a log axis with the
//! tracking tolerance, and the runs that did not hold every check.

use std::fmt::Write as _;

use plotters::style::RGBColor;

use super::html::{escape, figure, number, STYLE};
use super::plot::{render, Chart, Reference, Scale, Style, Trace, LIMIT};
use crate::sweep::SummaryRow;
use crate::verify::VerifierSettings;

/// Colour of a run that held every check.
const PASS: RGBColor = RGBColor(0, 158, 115);
/// Colour of a run that failed a check or did not complete.
const FAIL: RGBColor = RGBColor(213, 94, 0);

/// A swept parameter: its name with unit, and how a row holds it.
struct Parameter {
    label: &'static str,
    key: &'static str,
    value: fn(&SummaryRow) -> f64,
}

const PARAMETERS: [Parameter; 5] = [
    Parameter {
        label: "tip payload m_p [kg]",
        key: "payload",
        value: |r| r.payload,
    },
    Parameter {
        label: "link length L [m]",
        key: "length",
        value: |r| r.length,
    },
    Parameter {
        label: "disturbance amplitude d0 [N m]",
        key: "d0",
        value: |r| r.d0,
    },
    Parameter {
        label: "bending stiffness EI [N m^2]",
        key: "stiffness",
        value: |r| r.stiffness,
    },
    Parameter {
        label: "damping beta_s [s]",
        key: "damping",
        value: |r| r.damping,
    },
];

/// The run completed and held every check.
fn passed(row: &SummaryRow) -> bool {
    row.error.is_none() && row.checks_total > 0 && row.checks_held == row.checks_total
}

fn distinct(rows: &[SummaryRow], value: fn(&SummaryRow) -> f64) -> usize {
    let mut values: Vec<u64> = rows.iter().map(|r| value(r).to_bits()).collect();
    values.sort_unstable();
    values.dedup();
    values.len()
}

/// Two dot traces, passing and failing runs, of `point(row)`.
fn pass_fail(rows: &[SummaryRow], point: impl Fn(&SummaryRow) -> (f64, f64)) -> Vec<Trace> {
    let passing: Vec<(f64, f64)> = rows.iter().filter(|r| passed(r)).map(&point).collect();
    let failing: Vec<(f64, f64)> = rows.iter().filter(|r| !passed(r)).map(&point).collect();
    [
        (
            format!("held every check ({})", passing.len()),
            passing,
            PASS,
        ),
        (
            format!("failed a check or stopped ({})", failing.len()),
            failing,
            FAIL,
        ),
    ]
    .into_iter()
    .map(|(label, points, color)| Trace {
        label,
        points,
        color,
        style: Style::Dots,
    })
    .collect()
}

fn chart(key: &str, x: &Parameter, y_label: &str, y_scale: Scale, traces: Vec<Trace>) -> Chart {
    Chart {
        key: key.to_string(),
        x_label: x.label.to_string(),
        y_label: y_label.to_string(),
        x_scale: Scale::Linear,
        y_scale,
        traces,
        levels: Vec::new(),
        marks: Vec::new(),
        include_y: Vec::new(),
        width: super::plot::WIDTH,
        height: 340.0,
    }
}

/// The HTML of a sweep's summary page for `rows`, written beside `<stem>.csv`.
pub fn sweep_html(stem: &str, rows: &[SummaryRow]) -> String {
    let held = rows.iter().filter(|r| passed(r)).count();
    let stopped = rows.iter().filter(|r| r.error.is_some()).count();
    let mut out = String::with_capacity(256 * 1024);
    let _ = write!(
        out,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
         <title>Sweep — cosim-runner</title><style>{STYLE}</style></head><body>\
         <nav class=\"files\">files of this sweep: <a href=\"{stem}.csv\">{stem}.csv</a> · \
         <a href=\"{stem}.json\">{stem}.json</a></nav><h1>Sweep</h1><p>{badge}</p>",
        stem = escape(stem),
        badge = format_args!(
            "<span class=\"badge {}\">{held} of {} runs held every check</span>{}",
            if held == rows.len() { "ok" } else { "bad" },
            rows.len(),
            if stopped > 0 {
                format!(" — {stopped} run(s) stopped with an error")
            } else {
                String::new()
            }
        ),
    );
    let mut swept: Vec<&Parameter> = PARAMETERS
        .iter()
        .filter(|p| distinct(rows, p.value) > 1)
        .collect();
    swept.sort_by_key(|p| std::cmp::Reverse(distinct(rows, p.value)));
    let (x, y) = match swept.as_slice() {
        [a, b, ..] => (*a, *b),
        [a] => (
            *a,
            if a.key == "payload" {
                &PARAMETERS[1]
            } else {
                &PARAMETERS[0]
            },
        ),
        [] => (&PARAMETERS[0], &PARAMETERS[1]),
    };
    out.push_str("<h2>Pass/fail map</h2>");
    let mut map = chart(
        "pass-fail-map",
        x,
        y.label,
        Scale::Linear,
        pass_fail(rows, |r| ((x.value)(r), (y.value)(r))),
    );
    map.x_label = x.label.to_string();
    figure(
        &mut out,
        &format!(
            "Every run at its {} and {}, coloured by whether it held every check",
            x.key, y.key
        ),
        render(&map),
    );
    out.push_str("<h2>Tracking error against each swept parameter</h2>");
    let tolerance = VerifierSettings::default().tracking_tolerance;
    if swept.is_empty() {
        out.push_str("<p class=\"note\">No parameter varies in this sweep.</p>");
    }
    for p in &swept {
        let mut c = chart(
            &format!("error-vs-{}", p.key),
            p,
            "max |e| after the settle time [rad] (log scale)",
            Scale::Log,
            pass_fail(rows, |r| ((p.value)(r), r.max_abs_e_after_settle)),
        );
        c.levels.push(Reference {
            at: tolerance,
            label: format!("tracking tolerance {} rad", number(tolerance)),
            color: LIMIT,
        });
        figure(
            &mut out,
            &format!(
                "max |e| after the settle time against {} (runs without a finite error are \
                 left out)",
                p.label
            ),
            render(&c),
        );
    }
    out.push_str(
        "<h2>Runs that did not hold every check</h2><table><thead><tr><th>run</th>\
         <th>payload [kg]</th><th>length [m]</th><th>d0 [N m]</th><th>EI [N m^2]</th>\
         <th>beta_s [s]</th><th>checks held</th><th>max |e| after settle [rad]</th>\
         <th>error</th></tr></thead><tbody>",
    );
    let mut any = false;
    for r in rows.iter().filter(|r| !passed(r)) {
        any = true;
        let _ = write!(
            out,
            "<tr><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td>\
             <td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td>\
             <td class=\"num\">{} of {}</td><td class=\"num\">{}</td><td>{}</td></tr>",
            r.index,
            number(r.payload),
            number(r.length),
            number(r.d0),
            number(r.stiffness),
            number(r.damping),
            r.checks_held,
            r.checks_total,
            number(r.max_abs_e_after_settle),
            escape(r.error.as_deref().unwrap_or(""))
        );
    }
    if !any {
        out.push_str("<tr><td colspan=\"9\">none</td></tr>");
    }
    out.push_str("</tbody></table></body></html>\n");
    out
}
