//! `paper.html`, written by `verify` beside `index.html`: the paper's result figures 6 to 17
//! re-drawn from the matrix runs, the compared cases on shared axes (fixed against fuzzy `p`
//! and `r` in each panel; the panels without and with the disturbance on the same scale), for
//! the collocated law and for the tip-rate law, and a table of what the paper states against
//! what the runs measured, with a verdict.
//!
//! The curves are read back from each run's `results.csv` in the staging folder, one column
//! set at a time and decimated while reading (per pixel column the minimum, the maximum and
//! the largest magnitude), so memory stays bounded by the plot size, not the run length.

use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufRead as _, BufReader, Read as _, Seek as _, SeekFrom};
use std::path::{Path, PathBuf};

use super::error::ReportError;
use super::html::{escape, figure, number, STYLE};
use super::matrix::MatrixEntry;
use super::plot::{render, Chart, Reference, Scale, Style, Trace, BAND, LIMIT};

/// Buckets per curve on the paper page (two panels side by side).
pub const PAPER_BUCKETS: usize = 420;
/// Width of one panel (two side by side fill the page at about 100 % scale).
const PANEL_WIDTH: f64 = 640.0;
/// Height of one panel.
const PANEL_HEIGHT: f64 = 280.0;
/// Columns read back from a run.
const COLUMNS: [&str; 8] = [
    "plant.theta",
    "plant.theta_dot",
    "plant.w_tip",
    "controller.theta_d",
    "controller.e",
    "controller.p",
    "controller.r",
    "controller.u",
];

/// One bucket of one column: the extremes and the largest magnitude, with their times.
#[derive(Clone, Copy, Debug)]
struct Bucket {
    min: (f64, f64),
    max: (f64, f64),
    abs: (f64, f64),
}

/// The decimated columns of one run.
#[derive(Debug)]
pub struct Curves {
    /// Per column of [`COLUMNS`], per bucket.
    buckets: Vec<Vec<Option<Bucket>>>,
}

impl Curves {
    fn index(name: &str) -> usize {
        COLUMNS.iter().position(|c| *c == name).unwrap_or(0)
    }

    /// Min/max points of `name` in time order.
    fn line(&self, name: &str) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        for b in self.buckets[Self::index(name)].iter().flatten() {
            let (a, c) = if b.min.0 <= b.max.0 {
                (b.min, b.max)
            } else {
                (b.max, b.min)
            };
            out.push(a);
            if c != a {
                out.push(c);
            }
        }
        out
    }

    /// The envelope `max |name|` per bucket.
    fn magnitude(&self, name: &str) -> Vec<(f64, f64)> {
        self.buckets[Self::index(name)]
            .iter()
            .flatten()
            .map(|b| b.abs)
            .collect()
    }

    /// The largest `|name|` at or after `from` (bucket resolution).
    fn max_abs_after(&self, name: &str, from: f64) -> f64 {
        self.magnitude(name)
            .iter()
            .filter(|p| p.0 >= from)
            .map(|p| p.1)
            .fold(f64::NAN, f64::max)
    }

    /// The range of `name` over the run.
    fn range(&self, name: &str) -> (f64, f64) {
        self.buckets[Self::index(name)]
            .iter()
            .flatten()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), b| {
                (lo.min(b.min.1), hi.max(b.max.1))
            })
    }
}

fn read_error(path: &Path, reason: impl std::fmt::Display) -> ReportError {
    ReportError::ReadBack {
        path: path.to_path_buf(),
        reason: reason.to_string(),
    }
}

/// The time of the last row of a CSV file (read from its tail).
fn last_time(path: &Path) -> Result<f64, ReportError> {
    let mut file = File::open(path).map_err(|e| read_error(path, e))?;
    let len = file.metadata().map_err(|e| read_error(path, e))?.len();
    file.seek(SeekFrom::Start(len.saturating_sub(1 << 16)))
        .map_err(|e| read_error(path, e))?;
    let mut tail = String::new();
    file.read_to_string(&mut tail)
        .map_err(|e| read_error(path, e))?;
    tail.lines()
        .rev()
        .find(|l| !l.trim().is_empty())
        .and_then(|l| l.split(',').next())
        .and_then(|t| t.parse().ok())
        .ok_or_else(|| read_error(path, "no last row"))
}

/// Reads `results.csv` at `path` back, decimated into [`PAPER_BUCKETS`] time buckets.
pub fn read_curves(path: &Path) -> Result<Curves, ReportError> {
    let t_end = last_time(path)?;
    let reader = BufReader::new(File::open(path).map_err(|e| read_error(path, e))?);
    let mut lines = reader.lines();
    let header = lines
        .next()
        .ok_or_else(|| read_error(path, "empty file"))?
        .map_err(|e| read_error(path, e))?;
    let names: Vec<&str> = header.split(',').collect();
    let positions: Vec<Option<usize>> = COLUMNS
        .iter()
        .map(|c| names.iter().position(|n| n == c))
        .collect();
    let mut buckets = vec![vec![None; PAPER_BUCKETS]; COLUMNS.len()];
    let mut t_start = None;
    let mut fields: Vec<f64> = Vec::with_capacity(names.len());
    for line in lines {
        let line = line.map_err(|e| read_error(path, e))?;
        fields.clear();
        fields.extend(line.split(',').map(|x| x.parse().unwrap_or(f64::NAN)));
        let Some(&t) = fields.first() else { continue };
        let t0 = *t_start.get_or_insert(t);
        let span = (t_end - t0).max(f64::MIN_POSITIVE);
        let b = (((t - t0) / span * PAPER_BUCKETS as f64) as usize).min(PAPER_BUCKETS - 1);
        for (column, position) in positions.iter().enumerate() {
            let Some(y) = position.and_then(|i| fields.get(i)).copied() else {
                continue;
            };
            if !(t.is_finite() && y.is_finite()) {
                continue;
            }
            let slot: &mut Option<Bucket> = &mut buckets[column][b];
            match slot {
                None => {
                    *slot = Some(Bucket {
                        min: (t, y),
                        max: (t, y),
                        abs: (t, y.abs()),
                    })
                }
                Some(bucket) => {
                    if y < bucket.min.1 {
                        bucket.min = (t, y);
                    }
                    if y > bucket.max.1 {
                        bucket.max = (t, y);
                    }
                    if y.abs() > bucket.abs.1 {
                        bucket.abs = (t, y.abs());
                    }
                }
            }
        }
    }
    Ok(Curves { buckets })
}

/// A matrix run with its curves.
struct Run<'a> {
    entry: &'a MatrixEntry,
    curves: Curves,
}

impl Run<'_> {
    fn figure(&self, key: &str) -> f64 {
        self.entry
            .verification
            .figures
            .get(key)
            .copied()
            .unwrap_or(f64::NAN)
    }

    fn settle(&self) -> f64 {
        self.entry.verification.settings.settle_time
    }
}

/// The four runs of one law and trajectory: `[without, with]` disturbance × `[fixed, fuzzy]`.
struct Quad<'a> {
    runs: [[Option<Run<'a>>; 2]; 2],
}

fn scenario_name(prefix: &str, trajectory: &str, disturbance: bool, fuzzy: bool) -> String {
    format!(
        "{prefix}{trajectory}-{}-{}",
        if disturbance {
            "disturbance"
        } else {
            "no-disturbance"
        },
        if fuzzy { "fuzzy" } else { "fixed" }
    )
}

/// The folder of the matrix (`index.html`'s) joined with an entry's run folder.
fn results_of(root: &Path, entry: &MatrixEntry) -> PathBuf {
    let report = root.join(&entry.report_file);
    report
        .parent()
        .map_or_else(|| root.to_path_buf(), Path::to_path_buf)
        .join("results.csv")
}

fn load<'a>(
    root: &Path,
    entries: &'a [MatrixEntry],
    name: &str,
) -> Result<Option<Run<'a>>, ReportError> {
    let Some(entry) = entries.iter().find(|e| e.scenario_name == name) else {
        return Ok(None);
    };
    let path = results_of(root, entry);
    if !path.is_file() {
        return Ok(None);
    }
    Ok(Some(Run {
        entry,
        curves: read_curves(&path)?,
    }))
}

fn quad<'a>(
    root: &Path,
    entries: &'a [MatrixEntry],
    prefix: &str,
    trajectory: &str,
) -> Result<Quad<'a>, ReportError> {
    let mut runs: [[Option<Run<'a>>; 2]; 2] = Default::default();
    for (d, row) in runs.iter_mut().enumerate() {
        for (f, slot) in row.iter_mut().enumerate() {
            *slot = load(
                root,
                entries,
                &scenario_name(prefix, trajectory, d == 1, f == 1),
            )?;
        }
    }
    Ok(Quad { runs })
}

/// What a panel plots of a run.
#[derive(Clone, Copy)]
enum Quantity {
    /// `|e|` on a log axis, with the tolerance.
    AbsE,
    /// `theta` with the reference dashed.
    Theta,
    /// `theta_dot`.
    ThetaDot,
    /// `|w_tip|` on a log axis.
    AbsWTip,
}

impl Quantity {
    fn scale(self) -> Scale {
        match self {
            Self::AbsE | Self::AbsWTip => Scale::Log,
            Self::Theta | Self::ThetaDot => Scale::Linear,
        }
    }

    fn y_label(self) -> &'static str {
        match self {
            Self::AbsE => "|e| [rad] (log scale)",
            Self::Theta => "theta [rad]",
            Self::ThetaDot => "theta_dot [rad/s]",
            Self::AbsWTip => "|w_tip| [m] (log scale)",
        }
    }

    fn key(self) -> &'static str {
        match self {
            Self::AbsE => "abs-e",
            Self::Theta => "theta",
            Self::ThetaDot => "theta-dot",
            Self::AbsWTip => "abs-w-tip",
        }
    }

    fn points(self, curves: &Curves) -> Vec<(f64, f64)> {
        match self {
            Self::AbsE => curves.magnitude("controller.e"),
            Self::Theta => curves.line("plant.theta"),
            Self::ThetaDot => curves.line("plant.theta_dot"),
            Self::AbsWTip => curves.magnitude("plant.w_tip"),
        }
    }
}

/// The traces of one panel: fixed and fuzzy of one disturbance case.
fn panel_traces(quad: &Quad, disturbance: usize, quantity: Quantity) -> Vec<Trace> {
    let mut traces = Vec::new();
    for (f, label) in [(0, "fixed p, r (TSMC)"), (1, "fuzzy p, r (fuzzy TSMC)")] {
        if let Some(run) = &quad.runs[disturbance][f] {
            let mut trace = Trace::line(label, quantity.points(&run.curves), f);
            if f == 1 {
                trace.style = Style::Dashed;
            }
            traces.push(trace);
        }
    }
    if let (Quantity::Theta, Some(run)) = (quantity, &quad.runs[disturbance][1]) {
        traces.push(Trace {
            label: "reference theta_d".to_string(),
            points: run.curves.line("controller.theta_d"),
            color: BAND,
            style: Style::Dashed,
        });
    }
    traces
}

/// Two panels, without and with the disturbance, on a shared y axis.
fn figure_pair(
    out: &mut String,
    quad: &Quad,
    number_label: &str,
    title: &str,
    quantity: Quantity,
    key_prefix: &str,
) {
    let panels: Vec<Vec<Trace>> = (0..2).map(|d| panel_traces(quad, d, quantity)).collect();
    let shared: Vec<f64> = panels
        .iter()
        .flatten()
        .flat_map(|t| t.points.iter().map(|p| p.1))
        .filter(|y| y.is_finite() && (quantity.scale() == Scale::Linear || *y > 0.0))
        .fold(Vec::new(), |mut acc, y| {
            match acc.as_mut_slice() {
                [] => acc.extend([y, y]),
                [lo, hi] => {
                    *lo = lo.min(y);
                    *hi = hi.max(y);
                }
                _ => {}
            }
            acc
        });
    let _ = write!(
        out,
        "<h3>Figure {number_label}: {}</h3><div class=\"pair\">",
        escape(title)
    );
    for (d, traces) in panels.into_iter().enumerate() {
        let case = if d == 0 {
            "a) without the disturbance"
        } else {
            "b) with the disturbance torque"
        };
        let settle = quad.runs[d][1]
            .as_ref()
            .or(quad.runs[d][0].as_ref())
            .map(Run::settle);
        let mut chart = Chart::over_time(
            &format!(
                "{key_prefix}-fig{number_label}{}-{}",
                ["a", "b"][d],
                quantity.key()
            ),
            quantity.y_label(),
            quantity.scale(),
            traces,
        );
        chart.width = PANEL_WIDTH;
        chart.height = PANEL_HEIGHT;
        chart.include_y = shared.clone();
        if let (Quantity::AbsE, Some(run)) = (quantity, quad.runs[d][1].as_ref()) {
            let tolerance = run.entry.verification.settings.tracking_tolerance;
            chart.levels.push(Reference {
                at: tolerance,
                label: format!("tolerance {} rad", number(tolerance)),
                color: LIMIT,
            });
        }
        if let (Quantity::AbsE | Quantity::AbsWTip, Some(settle)) = (quantity, settle) {
            chart.marks.push(Reference {
                at: settle,
                label: format!("settle time {} s", number(settle)),
                color: BAND,
            });
        }
        figure(out, case, render(&chart));
    }
    out.push_str("</div>");
}

/// Figures 6 (12): the reference; 11 (17): the fuzzy exponents without and with the
/// disturbance.
fn reference_figure(
    out: &mut String,
    quad: &Quad,
    number_label: &str,
    trajectory: &str,
    key_prefix: &str,
) {
    let Some(run) = quad.runs[0][1].as_ref().or(quad.runs[0][0].as_ref()) else {
        return;
    };
    let mut chart = Chart::over_time(
        &format!("{key_prefix}-fig{number_label}-theta-d"),
        "theta_d [rad]",
        Scale::Linear,
        vec![Trace::line(
            "theta_d",
            run.curves.line("controller.theta_d"),
            0,
        )],
    );
    chart.width = PANEL_WIDTH;
    chart.height = PANEL_HEIGHT;
    let _ = write!(
        out,
        "<h3>Figure {number_label}: the desired {trajectory} trajectory theta_d</h3>\
         <div class=\"pair\">"
    );
    figure(
        out,
        &format!("theta_d of {}", run.entry.scenario_name),
        render(&chart),
    );
    out.push_str("</div>");
}

fn exponents_figure(out: &mut String, quad: &Quad, number_label: &str, key_prefix: &str) {
    let _ = write!(
        out,
        "<h3>Figure {number_label}: the exponents p and r chosen by the fuzzy scheduler</h3>\
         <div class=\"pair\">"
    );
    for d in 0..2 {
        let Some(run) = quad.runs[d][1].as_ref() else {
            continue;
        };
        let mut chart = Chart::over_time(
            &format!("{key_prefix}-fig{number_label}{}-exponents", ["a", "b"][d]),
            "exponent",
            Scale::Linear,
            vec![
                Trace::line("p", run.curves.line("controller.p"), 0),
                Trace::line("r", run.curves.line("controller.r"), 1),
            ],
        );
        chart.width = PANEL_WIDTH;
        chart.height = PANEL_HEIGHT;
        chart.include_y = vec![0.0, 1.0];
        let case = if d == 0 {
            "a) without the disturbance"
        } else {
            "b) with the disturbance torque"
        };
        figure(out, case, render(&chart));
    }
    out.push_str("</div>");
}

/// The figures of one law: 6 to 11 on the bump, 12 to 17 on the sine.
fn law_figures(out: &mut String, bump: &Quad, sine: &Quad, key_prefix: &str) {
    for (quad, first, trajectory) in [(bump, 6, "bump"), (sine, 12, "sine")] {
        if quad.runs.iter().flatten().all(Option::is_none) {
            let _ = write!(
                out,
                "<p class=\"note\">No {trajectory} runs in this matrix.</p>"
            );
            continue;
        }
        reference_figure(out, quad, &first.to_string(), trajectory, key_prefix);
        let n = |k: i32| (first + k).to_string();
        figure_pair(
            out,
            quad,
            &n(1),
            "tracking error |e|",
            Quantity::AbsE,
            key_prefix,
        );
        figure_pair(
            out,
            quad,
            &n(2),
            "hub angle theta",
            Quantity::Theta,
            key_prefix,
        );
        figure_pair(
            out,
            quad,
            &n(3),
            "hub rate theta_dot",
            Quantity::ThetaDot,
            key_prefix,
        );
        figure_pair(
            out,
            quad,
            &n(4),
            "tip deflection |w_tip|",
            Quantity::AbsWTip,
            key_prefix,
        );
        exponents_figure(out, quad, &n(5), key_prefix);
    }
}

/// `value` in a table, `—` when not measured.
fn cell(value: f64) -> String {
    if value.is_nan() {
        "—".to_string()
    } else {
        number(value)
    }
}

/// The comparison of a measured magnitude with a figure the paper states.
fn against(measured: f64, stated: f64) -> &'static str {
    if !measured.is_finite() {
        "not measured"
    } else if measured <= stated / 10.0 {
        "smaller than the paper's figure"
    } else if measured <= 3.0 * stated {
        "agrees with the paper's order of magnitude"
    } else {
        "larger than the paper's figure"
    }
}

/// The comparison of fuzzy against fixed for a figure where the paper says fuzzy is smaller.
fn fuzzy_smaller(fixed: f64, fuzzy: f64) -> String {
    if !(fixed.is_finite() && fuzzy.is_finite()) || fixed == 0.0 {
        return "not measured".to_string();
    }
    let ratio = fuzzy / fixed;
    if ratio < 0.5 {
        format!("confirmed: fuzzy is {} of fixed", number(ratio))
    } else if ratio <= 2.0 {
        format!(
            "not confirmed: fuzzy and fixed are alike (fuzzy/fixed = {})",
            number(ratio)
        )
    } else {
        format!("contradicted: fuzzy is {} times fixed", number(ratio))
    }
}

/// The verdict on "small for both, the disturbance raises it only a little" from the
/// errors `[without, with]` × `[fixed, fuzzy]`.
fn small_but_raised(e: [[f64; 2]; 2]) -> String {
    let tolerance = crate::verify::VerifierSettings::default().tracking_tolerance;
    let all = e.iter().flatten();
    if all.clone().any(|x| !x.is_finite()) {
        return "not measured".to_string();
    }
    let small = all.clone().all(|x| *x <= tolerance);
    let raise = (e[1][0] / e[0][0]).max(e[1][1] / e[0][1]);
    format!(
        "small: {} (every error {} the {} rad tolerance); the disturbance raises it up to {} \
         times: {}",
        if small { "confirmed" } else { "contradicted" },
        if small { "within" } else { "not all within" },
        number(tolerance),
        number(raise),
        if raise <= 3.0 {
            "a little, as stated"
        } else {
            "more than \"a little\" relatively, though it stays small in absolute terms"
        }
    )
}

/// One row of the claims table.
struct Row {
    claim: String,
    paper: String,
    measured: String,
    verdict: String,
}

fn row(rows: &mut Vec<Row>, claim: &str, paper: &str, measured: String, verdict: String) {
    rows.push(Row {
        claim: claim.to_string(),
        paper: paper.to_string(),
        measured,
        verdict,
    });
}

/// `[without, with]` × `[fixed, fuzzy]` of a run figure.
fn quad_figure(quad: &Quad, f: impl Fn(&Run) -> f64) -> [[f64; 2]; 2] {
    let get = |d: usize, k: usize| quad.runs[d][k].as_ref().map_or(f64::NAN, &f);
    [[get(0, 0), get(0, 1)], [get(1, 0), get(1, 1)]]
}

fn four(v: [[f64; 2]; 2], unit: &str) -> String {
    format!(
        "without disturbance: fixed {} {unit}, fuzzy {} {unit}; with: fixed {} {unit}, fuzzy {} {unit}",
        cell(v[0][0]),
        cell(v[0][1]),
        cell(v[1][0]),
        cell(v[1][1])
    )
}

/// The claims of one law's runs.
fn law_rows(rows: &mut Vec<Row>, law: &str, bump: &Quad, sine: &Quad) {
    let e = |r: &Run| r.figure("max_abs_e_after_settle");
    let e_bump = quad_figure(bump, e);
    let e_sine = quad_figure(sine, e);
    row(
        rows,
        &format!("{law}: tracking error on the bump without disturbance (Fig. 7a)"),
        "About 1.5e-6 rad for both the fixed and the fuzzy TSMC.",
        format!("max |e| after the settle time: {}", four(e_bump, "rad")),
        format!(
            "fixed: {}; fuzzy: {}",
            against(e_bump[0][0], 1.5e-6),
            against(e_bump[0][1], 1.5e-6)
        ),
    );
    row(
        rows,
        &format!("{law}: tracking error on the bump with the disturbance (Fig. 7b)"),
        "About 2e-3 rad with the fixed TSMC; the fuzzy TSMC brings it almost to zero.",
        format!("max |e| after the settle time: {}", four(e_bump, "rad")),
        format!(
            "fixed against 2e-3 rad: {}; fuzzy smaller than fixed: {}",
            against(e_bump[1][0], 2e-3),
            fuzzy_smaller(e_bump[1][0], e_bump[1][1])
        ),
    );
    row(
        rows,
        &format!("{law}: tracking error on the sine (Fig. 13)"),
        "Small for both; the disturbance raises it only a little.",
        format!("max |e| after the settle time: {}", four(e_sine, "rad")),
        small_but_raised(e_sine),
    );
    let rate = |r: &Run| r.curves.max_abs_after("plant.theta_dot", r.settle());
    for (quad, stated, fig, trajectory) in [
        (bump, 0.1, "Fig. 9", "bump"),
        (sine, 0.04, "Fig. 15", "sine"),
    ] {
        let v = quad_figure(quad, rate);
        row(
            rows,
            &format!("{law}: hub rate on the {trajectory} ({fig})"),
            &format!("Peaks of about {stated} rad/s."),
            format!(
                "max |theta_dot| after the settle time: {}",
                four(v, "rad/s")
            ),
            format!("fuzzy, with the disturbance: {}", against(v[1][1], stated)),
        );
    }
    let tip = quad_figure(bump, |r| r.figure("max_abs_w_tip_after_settle"));
    let tip_run = quad_figure(bump, |r| r.figure("max_abs_w_tip"));
    row(
        rows,
        &format!("{law}: tip deflection on the bump (Fig. 10)"),
        "At most about 1e-7 m, back to rest quickly; the disturbance changes it little.",
        format!(
            "max |w_tip| after the settle time: {}. Over the whole run (the start-up transient): \
             {}",
            four(tip, "m"),
            four(tip_run, "m")
        ),
        format!(
            "after the settle time, fuzzy with the disturbance: {}",
            against(tip[1][1], 1e-7)
        ),
    );
    let chatter = quad_figure(bump, |r| r.figure("chattering_u_variation_per_s"));
    row(
        rows,
        &format!("{law}: chattering with the disturbance (Fig. 9b, 16b)"),
        "The fixed TSMC chatters slightly under the disturbance; the fuzzy TSMC removes it.",
        format!(
            "torque variation per second (total |u(t_k+1) - u(t_k)| / duration): {}",
            four(chatter, "N m/s")
        ),
        format!(
            "fuzzy smaller than fixed: {}",
            fuzzy_smaller(chatter[1][0], chatter[1][1])
        ),
    );
    let torque = quad_figure(bump, |r| r.figure("max_abs_u"));
    row(
        rows,
        &format!("{law}: hub torque on the bump"),
        "The paper shows no torque.",
        format!("max |u|: {}", four(torque, "N m")),
        "no figure to compare with".to_string(),
    );
    let ranges: Vec<String> = [bump, sine]
        .iter()
        .filter_map(|q| q.runs[1][1].as_ref())
        .map(|r| {
            let (p, rr) = (
                r.curves.range("controller.p"),
                r.curves.range("controller.r"),
            );
            format!(
                "{}: p in [{}, {}], r in [{}, {}]",
                r.entry.scenario_name,
                cell(p.0),
                cell(p.1),
                cell(rr.0),
                cell(rr.1)
            )
        })
        .collect();
    let inside = [bump, sine]
        .iter()
        .filter_map(|q| q.runs[1][1].as_ref())
        .all(|r| {
            let (p, rr) = (
                r.curves.range("controller.p"),
                r.curves.range("controller.r"),
            );
            p.0 >= 0.5 && p.1 <= 1.0 && rr.0 >= 0.0 && rr.1 <= 1.0
        });
    row(
        rows,
        &format!("{law}: fuzzy exponents (Fig. 11, 17)"),
        "p is chosen in [0.5, 1] and r in [0, 1].",
        ranges.join("; "),
        if ranges.is_empty() {
            "not measured".to_string()
        } else if inside {
            "agrees: both stay in their ranges".to_string()
        } else {
            "contradicted: an exponent leaves its range".to_string()
        },
    );
}

/// The robustness claims (Table 2 and the other direction), for every law run of them.
fn robustness_rows(rows: &mut Vec<Row>, entries: &[MatrixEntry]) {
    let cases = [
        (
            "Robustness to Table 2: the plant 10 % longer with a tip payload of 10 % of the \
             link's mass, the controller's model unloaded",
            "uncertainty-plant-loaded",
        ),
        (
            "Robustness the other way: the controller's model loaded, the plant unloaded",
            "uncertainty-nominal-loaded",
        ),
    ];
    for (claim, base) in cases {
        let runs: Vec<&MatrixEntry> = entries
            .iter()
            .filter(|e| {
                e.scenario_name == base
                    || e.scenario_name.starts_with(&format!("{base}-"))
                    || e.scenario_name.ends_with(&format!("-{base}"))
                    || e.scenario_name.contains(&format!("-{base}-"))
            })
            .collect();
        if runs.is_empty() {
            continue;
        }
        let measured: Vec<String> = runs
            .iter()
            .map(|e| {
                let held = |name: &str| {
                    e.verification
                        .check(name)
                        .map_or("—", |c| if c.held { "held" } else { "failed" })
                };
                format!(
                    "{}: max |e| after the settle time {} rad; tracking_bounded {}, \
                     vibration_decay {}",
                    e.scenario_name,
                    cell(
                        e.verification
                            .figures
                            .get("max_abs_e_after_settle")
                            .copied()
                            .unwrap_or(f64::NAN)
                    ),
                    held("tracking_bounded"),
                    held("vibration_decay")
                )
            })
            .collect();
        let verdict: Vec<String> = runs
            .iter()
            .map(|e| {
                let all = e.verification.checks.iter().all(|c| c.held);
                format!(
                    "{}: {}",
                    e.scenario_name,
                    if all {
                        "confirmed (every check held)"
                    } else {
                        "not confirmed (a check failed)"
                    }
                )
            })
            .collect();
        row(
            rows,
            claim,
            "The robust term keeps the tracking under this parameter uncertainty.",
            measured.join("; "),
            verdict.join("; "),
        );
    }
}

fn claims_table(out: &mut String, rows: &[Row]) {
    out.push_str(
        "<h2 id=\"claims\">The paper says, measured here, verdict</h2><table><thead><tr>\
         <th>claim</th><th>the paper says</th><th>measured here</th><th>verdict</th></tr>\
         </thead><tbody>",
    );
    for r in rows {
        let _ = write!(
            out,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&r.claim),
            escape(&r.paper),
            escape(&r.measured),
            escape(&r.verdict)
        );
    }
    out.push_str("</tbody></table>");
}

/// The HTML of the paper comparison for the matrix `entries` whose run folders are under
/// `root` (the folder of `index.html`).
pub fn paper_html(root: &Path, entries: &[MatrixEntry]) -> Result<String, ReportError> {
    let mut out = String::with_capacity(4 << 20);
    let _ = write!(
        out,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
         <title>The paper's figures, re-drawn — cosim-runner</title><style>{STYLE}\
         body{{max-width:1400px}}div.pair{{display:grid;grid-template-columns:1fr 1fr;gap:.8rem}}\
         @media (max-width:900px){{div.pair{{grid-template-columns:1fr}}}}h3{{font-size:1rem;\
         margin:1.4rem 0 .2rem}}</style></head><body><nav class=\"files\">\
         <a href=\"index.html\">scenario matrix</a></nav><h1>The paper's results, re-drawn from \
         the matrix runs</h1><p class=\"lead\">Figures 6 to 17 of the paper show the bump \
         (6 to 11) and the sine (12 to 17) trajectory: the reference, the tracking error, the \
         hub angle, the hub rate, the tip deflection and the fuzzy exponents, each without (a) \
         and with (b) the disturbance torque. Here every panel puts the fixed-exponent TSMC \
         and the fuzzy TSMC on the same axes, and the two panels of a figure share their \
         vertical scale, so that the effect of the disturbance reads directly. Magnitudes are \
         on log axes, as the maximum per pixel column, so that errors of 1e-6 are visible next \
         to the start-up transient. The paper ran its own two-channel law; that law fails \
         here (see the matrix), so the figures are drawn for the collocated law and for the \
         tip-rate law.</p><p><a href=\"#claims\">The table of claims</a> is at the end.</p>"
    );
    let mut rows = Vec::new();
    for (law, prefix, key) in [
        ("Collocated law (law 0)", "", "collocated"),
        ("Tip-rate law (law 2)", "tip-rate-", "tip-rate"),
    ] {
        let bump = quad(root, entries, prefix, "bump")?;
        let sine = quad(root, entries, prefix, "sine")?;
        let _ = write!(out, "<h2>{}</h2>", escape(law));
        law_figures(&mut out, &bump, &sine, key);
        law_rows(&mut rows, law, &bump, &sine);
    }
    robustness_rows(&mut rows, entries);
    claims_table(&mut out, &rows);
    out.push_str("</body></html>\n");
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verdicts_follow_the_figures() {
        assert_eq!(against(1e-9, 1.5e-6), "smaller than the paper's figure");
        assert_eq!(
            against(2e-6, 1.5e-6),
            "agrees with the paper's order of magnitude"
        );
        assert_eq!(against(1e-3, 1.5e-6), "larger than the paper's figure");
        assert!(fuzzy_smaller(1.0, 0.1).starts_with("confirmed"));
        assert!(fuzzy_smaller(1.0, 0.99).starts_with("not confirmed"));
        assert!(fuzzy_smaller(1.0, 3.0).starts_with("contradicted"));
    }

    #[test]
    fn curves_are_read_back_decimated() {
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("results.csv");
        let mut text = String::from("time,plant.w_tip,controller.e\n");
        for i in 0..20_000 {
            let t = f64::from(i) * 1e-3;
            let _ = writeln!(text, "{t},{},{}", (t * 50.0).sin() * 1e-5, -(-t).exp());
        }
        std::fs::write(&path, text).expect("write");
        let curves = read_curves(&path).expect("read");
        let line = curves.line("controller.e");
        assert!(line.len() <= 2 * PAPER_BUCKETS, "{}", line.len());
        assert_eq!(line.first().map(|p| p.1), Some(-1.0));
        let peak = curves.max_abs_after("plant.w_tip", 1.0);
        assert!((peak - 1e-5).abs() < 1e-8, "{peak}");
        assert!(curves.line("plant.theta").is_empty());
    }
}
