//! The matrix report (`index.html`): one row per scenario, the paper's claim
//! beside the measured figures and each check's outcome against its expectation.

use std::fmt::Write as _;
use std::path::Path;

use super::atomic::write_atomically;
use super::error::ReportError;
use super::html::{escape, number, verdict_cell, STYLE};
use crate::verify::Verification;

/// One scenario of the matrix.
#[derive(Clone, Debug)]
pub struct MatrixEntry {
    /// Scenario name.
    pub scenario_name: String,
    /// What the scenario does.
    pub description: String,
    /// What the paper claims for it.
    pub paper_claim: String,
    /// The verdict of its run.
    pub verification: Verification,
    /// Relative link to its `report.html`.
    pub report_file: String,
}

/// Summary figures shown in the matrix, with their headings.
const MEASURED: [(&str, &str); 7] = [
    ("reaching_time", "reaching time [s]"),
    ("reaching_time_bound", "bound t_r [s]"),
    ("max_abs_e_after_settle", "max |e| after settle [rad]"),
    ("max_abs_w_tip", "max |w_tip| [m]"),
    (
        "v_increases",
        "V increases, all samples (also inside |s| <= eps_s)",
    ),
    ("max_abs_u", "max |u| [N m]"),
    ("chattering_u_variation_per_s", "chattering [N m/s]"),
];

/// The HTML document of the matrix.
pub fn matrix_html(entries: &[MatrixEntry]) -> String {
    let mut out = String::new();
    let unexpected: usize = entries
        .iter()
        .map(|e| {
            e.verification.unexpected_failures().len() + e.verification.unexpected_passes().len()
        })
        .sum();
    let _ = write!(
        out,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
         <title>cosim-runner scenario matrix</title><style>{STYLE}</style></head><body>\
         <h1>Scenario matrix</h1><p class=\"lead\">The paper's claim beside what the \
         co-simulation measured; each check's outcome against its expectation \
         (definitions: docs/verification.md).</p><p>{}</p>",
        if unexpected == 0 {
            format!(
                "<span class=\"badge ok\">{} scenario(s), every check as expected</span>",
                entries.len()
            )
        } else {
            format!("<span class=\"badge bad\">{unexpected} check(s) not as expected</span>")
        }
    );
    out.push_str("<table><thead><tr><th>scenario</th><th>paper's claim</th><th>checks</th>");
    for (_, heading) in MEASURED {
        let _ = write!(out, "<th>{}</th>", escape(heading));
    }
    out.push_str("</tr></thead><tbody>");
    for entry in entries {
        let _ = write!(
            out,
            "<tr><td><a href=\"{}\">{}</a><br><small>{}</small></td><td>{}</td><td>",
            escape(&entry.report_file),
            escape(&entry.scenario_name),
            escape(&entry.description),
            escape(&entry.paper_claim)
        );
        for check in &entry.verification.checks {
            let _ = write!(
                out,
                "<code>{}</code>: {} <small>(expected {})</small><br>",
                escape(&check.name),
                verdict_cell(check),
                if check.expected_to_hold {
                    "hold"
                } else {
                    "fail"
                }
            );
        }
        out.push_str("</td>");
        for (key, _) in MEASURED {
            let value = entry.verification.figures.get(key).copied();
            let _ = write!(
                out,
                "<td class=\"num\">{}</td>",
                value.map_or_else(|| "—".to_string(), number)
            );
        }
        out.push_str("</tr>");
    }
    out.push_str("</tbody></table></body></html>\n");
    out
}

/// Writes the matrix report atomically to `path`.
pub fn write_matrix_report(path: &Path, entries: &[MatrixEntry]) -> Result<(), ReportError> {
    write_atomically(path, matrix_html(entries).as_bytes())
}
