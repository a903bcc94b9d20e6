//! The matrix report (`index.html`): one row per scenario, the paper's claim beside the
//! measured figures and each check's outcome against its expectation. Writing it also writes
//! the paper comparison `paper.html` beside it ([`super::paper`]) and links each scenario's
//! report back to both.

use std::fmt::Write as _;
use std::path::Path;

use super::atomic::write_atomically;
use super::error::ReportError;
use super::html::{escape, number, verdict_cell, FILE_LINKS, STYLE};
use super::paper::paper_html;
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
const SUMMARY_COLUMNS: [(&str, &str); 7] = [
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

/// One claim of the paper and the scenarios that test it: `(law label, scenario name)`.
struct Claim {
    claim: &'static str,
    runs: &'static [(&'static str, &'static str)],
    /// The checks whose verdicts are shown.
    checks: &'static [&'static str],
    /// The figures shown: `(key, label)`; a key `check/figure` reads a check's figure.
    figures: &'static [(&'static str, &'static str)],
}

/// The paper's claims, each against the collocated, the paper's and the tip-rate law.
const CLAIMS: [Claim; 4] = [
    Claim {
        claim: "Finite-time reaching and a decreasing Lyapunov function (10 s, bump, \
                disturbance, fuzzy)",
        runs: &[
            ("collocated", "bump-disturbance-fuzzy"),
            ("paper (rho_xi = 0)", "paper-bump"),
            ("tip-rate", "tip-rate-bump-disturbance-fuzzy"),
        ],
        checks: &["lyapunov_decrease", "reaching_time"],
        figures: &[
            ("reaching_time", "reaching time [s]"),
            ("max_abs_e_after_settle", "max |e| after settle [rad]"),
        ],
    },
    Claim {
        claim: "Vibration suppression of the flexible link (600 s, h = 1e-4 s)",
        runs: &[
            ("collocated", "bump-disturbance-fuzzy-600s"),
            ("paper (rho_xi = 0)", "paper-bump-600s"),
            ("tip-rate", "tip-rate-bump-disturbance-fuzzy-600s"),
        ],
        checks: &["vibration_decay", "lyapunov_decrease"],
        figures: &[
            (
                "vibration_decay/growth_rate_per_s",
                "vibration growth rate [1/s]",
            ),
            (
                "vibration_decay/final_window_max_energy",
                "elastic energy at the end [J]",
            ),
            ("max_abs_w_tip_after_settle", "max |w_tip| after settle [m]"),
        ],
    },
    Claim {
        claim: "Robustness to Table 2: plant +10 % length with a tip payload, nominal model \
                unloaded (10 s and 600 s)",
        runs: &[
            ("collocated", "uncertainty-plant-loaded"),
            ("tip-rate", "tip-rate-uncertainty-plant-loaded"),
            ("tip-rate, 600 s", "tip-rate-uncertainty-plant-loaded-600s"),
        ],
        checks: &["tracking_bounded", "vibration_decay"],
        figures: &[("max_abs_e_after_settle", "max |e| after settle [rad]")],
    },
    Claim {
        claim: "The law works at the sample rate of an embedded loop (h = 1e-3 s, 1 kHz)",
        runs: &[
            ("collocated", "sampling-h1e-3"),
            ("collocated, 600 s", "sampling-h1e-3-600s"),
            ("paper, 600 s", "paper-bump-h1e-3-600s"),
            (
                "tip-rate, 600 s",
                "tip-rate-bump-disturbance-fuzzy-h1e-3-600s",
            ),
        ],
        checks: &["lyapunov_decrease", "vibration_decay"],
        figures: &[
            (
                "lyapunov_decrease/increases",
                "V increases outside the band",
            ),
            ("max_abs_e_after_settle", "max |e| after settle [rad]"),
        ],
    },
];

/// The figure `key` of a verification: a summary figure, or `check/figure`.
fn figure(verification: &Verification, key: &str) -> Option<f64> {
    match key.split_once('/') {
        Some((check, name)) => verification.check(check)?.figures.get(name).copied(),
        None => verification.figures.get(key).copied(),
    }
}

/// The table of the paper's claims against the three laws, for the scenarios of the matrix.
fn claims_table(entries: &[MatrixEntry], out: &mut String) {
    out.push_str(
        "<h2>The paper's claims, measured</h2><table><thead><tr><th>claim</th><th>law</th>\
         <th>verdicts</th><th>figures</th></tr></thead><tbody>",
    );
    for claim in &CLAIMS {
        let runs: Vec<(&str, &MatrixEntry)> = claim
            .runs
            .iter()
            .filter_map(|(law, name)| {
                entries
                    .iter()
                    .find(|e| e.scenario_name == *name)
                    .map(|e| (*law, e))
            })
            .collect();
        for (i, (law, entry)) in runs.iter().enumerate() {
            out.push_str("<tr>");
            if i == 0 {
                let _ = write!(
                    out,
                    "<td rowspan=\"{}\">{}</td>",
                    runs.len(),
                    escape(claim.claim)
                );
            }
            let _ = write!(
                out,
                "<td><a href=\"{}\">{}</a></td><td>",
                escape(&entry.report_file),
                escape(law)
            );
            for name in claim.checks {
                if let Some(check) = entry.verification.check(name) {
                    let _ = write!(
                        out,
                        "<code>{}</code>: {}<br>",
                        escape(name),
                        verdict_cell(check)
                    );
                }
            }
            out.push_str("</td><td>");
            for (key, label) in claim.figures {
                let value = figure(&entry.verification, key);
                let _ = write!(
                    out,
                    "{}: {}<br>",
                    escape(label),
                    value.map_or_else(|| "—".to_string(), number)
                );
            }
            out.push_str("</td></tr>");
        }
    }
    out.push_str("</tbody></table><h2>Every scenario</h2>");
}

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
         (definitions: docs/verification.md). <a href=\"paper.html\">The paper's figures \
         re-drawn from these runs, with a table of its claims</a>.</p><p>{}</p>",
        if unexpected == 0 {
            format!(
                "<span class=\"badge ok\">{} scenario(s), every check as expected</span>",
                entries.len()
            )
        } else {
            format!("<span class=\"badge bad\">{unexpected} check(s) not as expected</span>")
        }
    );
    claims_table(entries, &mut out);
    out.push_str("<table><thead><tr><th>scenario</th><th>paper's claim</th><th>checks</th>");
    for (_, heading) in SUMMARY_COLUMNS {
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
        for (key, _) in SUMMARY_COLUMNS {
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

/// The navigation of a scenario's report inside the matrix: `report_file`'s way up to the
/// folder of `index.html`, then the links to the index and the paper comparison.
fn matrix_links(report_file: &str) -> String {
    let up = "../".repeat(report_file.matches('/').count());
    format!(
        "<nav class=\"files\"><a href=\"{up}index.html\">scenario matrix</a> · \
         <a href=\"{up}paper.html\">paper comparison</a> · files of this run:"
    )
}

/// Links the report of `entry` (under `root`), when it is there, back to the matrix.
fn link_back(root: &Path, entry: &MatrixEntry) -> Result<(), ReportError> {
    let path = root.join(&entry.report_file);
    let Ok(html) = std::fs::read_to_string(&path) else {
        return Ok(());
    };
    let own = FILE_LINKS
        .split_once("files of this run:")
        .map_or(FILE_LINKS, |(head, _)| head);
    let own = format!("{own}files of this run:");
    if !html.contains(&own) {
        return Ok(());
    }
    let linked = html.replacen(&own, &matrix_links(&entry.report_file), 1);
    write_atomically(&path, linked.as_bytes())
}

/// Writes the matrix report atomically to `path`, the paper comparison `paper.html` beside
/// it (its curves read back from the runs' `results.csv`), and links every scenario report
/// that is there back to both.
pub fn write_matrix_report(path: &Path, entries: &[MatrixEntry]) -> Result<(), ReportError> {
    let root = path.parent().unwrap_or_else(|| Path::new("."));
    write_atomically(path, matrix_html(entries).as_bytes())?;
    write_atomically(
        &root.join("paper.html"),
        paper_html(root, entries)?.as_bytes(),
    )?;
    for entry in entries {
        link_back(root, entry)?;
    }
    Ok(())
}
