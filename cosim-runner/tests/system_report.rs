//! `report.html` of a general system plots what the system records, whatever its instances
//! are called: one plot per column of `results.csv`, grouped per instance, each holding that
//! column's series (its legend and one vertex per row, in the direction the values move); with
//! a `FlexibleLink` instance, the plant-side plots under that instance's name.

// Test code: an unwrap that fails is the test failing (clippy.toml allows it in #[test]
// functions; this covers the helpers).
#![allow(clippy::unwrap_used)]

mod common;
mod fixture_fmus;

use std::fs;
use std::path::Path;

/// Runs the system file `text` (written into `dir`) into `dir/out`; returns the report and the
/// header of `results.csv`.
fn run(dir: &Path, text: &str) -> (String, Vec<String>) {
    let file = dir.join("system.json");
    fs::write(&file, text).unwrap();
    let out = dir.join("out");
    let (stdout, stderr, code) = common::run_config(&file, &out);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    assert!(stdout.contains("report.html"), "{stdout}");
    let csv = fs::read_to_string(out.join("results.csv")).unwrap();
    let header = csv.lines().next().unwrap().split(',').map(String::from);
    (
        fs::read_to_string(out.join("report.html")).unwrap(),
        header.collect(),
    )
}

/// The `<svg>` of plot `key`.
fn plot<'a>(html: &'a str, key: &str) -> &'a str {
    let tag = format!("data-plot=\"{key}\"");
    let start = html
        .find(&tag)
        .unwrap_or_else(|| panic!("no plot {key} in the report"));
    let end = html[start..].find("</svg>").unwrap();
    &html[start..start + end]
}

/// The vertices `(x, y)` of every trace of an `<svg>`, one list per `<path>`.
fn paths(svg: &str) -> Vec<Vec<(f64, f64)>> {
    svg.split("<path d=\"")
        .skip(1)
        .map(|rest| {
            let d = &rest[..rest.find('"').unwrap()];
            d.split(['M', 'L'])
                .filter(|p| !p.is_empty())
                .map(|p| {
                    let (x, y) = p.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect()
        })
        .collect()
}

/// The legend labels of an `<svg>`.
fn legend(svg: &str) -> Vec<&str> {
    svg.split("class=\"legend\">")
        .skip(1)
        .map(|rest| &rest[..rest.find("</text>").unwrap()])
        .collect()
}

#[test]
fn a_dahlquist_system_report_plots_every_recorded_variable_per_instance() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = fixture_fmus::dahlquist(dir.path());
    let text = format!(
        r#"{{
  "name": "dahlquist-pair",
  "instances": [
    {{ "name": "first", "fmu": "{fmu}", "parameters": {{ "k": 0.5 }} }},
    {{ "name": "second", "fmu": "{fmu}", "parameters": {{ "k": 2, "x0": -1 }} }}
  ],
  "connections": [["first.x", "second.u"], ["first.positive", "second.hold"]],
  "record": ["second.u"],
  "stop": 2, "step": 0.01
}}"#,
        fmu = fmu.display()
    );
    let (html, header) = run(dir.path(), &text);
    assert_eq!(
        header,
        [
            "time",
            "first.x",
            "first.steps",
            "first.positive",
            "second.x",
            "second.steps",
            "second.positive",
            "second.u"
        ]
    );
    assert!(html.contains("no checks: no instance is a FlexibleLink"));
    assert!(!html.contains("href=\"verification.json\""));
    let first = html.find("id=\"instance-first\"").unwrap();
    let second = html.find("id=\"instance-second\"").unwrap();
    for column in &header[1..] {
        let key = format!("var-{column}");
        let at = html.find(&format!("data-plot=\"{key}\"")).unwrap();
        // Under its own instance's heading.
        let under_first = (first..second).contains(&at);
        assert_eq!(under_first, column.starts_with("first."), "{column}");
        let svg = plot(&html, &key);
        assert_eq!(legend(svg), [column.as_str()], "{column}");
        let traces = paths(svg);
        assert_eq!(traces.len(), 1, "{column}");
        // One vertex per row (201 rows, fewer than the decimation's buckets), left to right.
        let trace = &traces[0];
        assert_eq!(trace.len(), 201, "{column}");
        assert!(trace.windows(2).all(|w| w[0].0 < w[1].0), "{column}");
    }
    // The series are the columns' own: x decays (drawn downwards: SVG y grows), the step count
    // grows, first.positive stays true (a flat line); second is held by first.positive, so its
    // x stays at its start x0 = -1 and second.positive false (its step count still grows).
    let y = |column: &str| -> Vec<f64> {
        paths(plot(&html, &format!("var-{column}")))[0]
            .iter()
            .map(|p| p.1)
            .collect()
    };
    let decays = y("first.x");
    assert!(decays.windows(2).all(|w| w[0] <= w[1]), "{decays:?}");
    assert!(decays[0] < decays[200], "{decays:?}");
    for steps in ["first.steps", "second.steps"] {
        let counts = y(steps);
        assert!(
            counts.windows(2).all(|w| w[0] > w[1]),
            "{steps}: {counts:?}"
        );
    }
    for flat in ["first.positive", "second.x", "second.positive"] {
        let ys = y(flat);
        assert!(ys.iter().all(|&v| v == ys[0]), "{flat}: {ys:?}");
    }
    let driven = y("second.u");
    assert_eq!(
        driven, decays,
        "second.u is first.x, on the same axis range"
    );
}

#[test]
fn a_pd_system_report_has_the_plant_side_plots_under_the_instance_names() {
    let dir = tempfile::tempdir().unwrap();
    let pd = fixture_fmus::pd(dir.path());
    let text = format!(
        r#"{{
  "name": "pd-flexible-link",
  "instances": [
    {{ "name": "pd", "fmu": "{}", "parameters": {{ "kp": 2.0, "kd": 0.2, "theta_ref": 0.2 }} }},
    {{ "name": "arm", "fmu": "{}", "parameters": {{ "disturbance": 0 }} }}
  ],
  "connections": [["arm.theta", "pd.theta"], ["arm.theta_dot", "pd.theta_dot"], ["pd.u", "arm.u"]],
  "stop": 4, "step": 1e-3, "settle_time": 3,
  "reference": {{ "from": 0.2, "to": 0.2 }},
  "bounds": {{ "torque": 1, "deflection": 0.01, "tracking": 0.01 }}
}}"#,
        pd.display(),
        common::dist("FlexibleLink.fmu").display()
    );
    let (html, header) = run(dir.path(), &text);
    assert!(html.contains("href=\"verification.json\""));
    assert!(html.contains("torque_bounded") && html.contains("not applicable"));
    let expected: [(&str, &[&str]); 6] = [
        (
            "plant-theta",
            &["arm.theta", "reference theta_d (declared by the system)"],
        ),
        ("plant-theta-dot", &["arm.theta_dot"]),
        ("plant-u", &["pd.u"]),
        ("plant-w-tip", &["arm.w_tip"]),
        ("plant-abs-w-tip", &["|arm.w_tip|"]),
        ("plant-tau-d", &["arm.tau_d_total"]),
    ];
    for (key, labels) in expected {
        let svg = plot(&html, key);
        assert_eq!(legend(svg), labels, "{key}");
        // The rows the report keeps of 4001, decimated to at most 800 buckets: one or two
        // vertices per bucket (a log plot: the largest magnitude), the declared reference at
        // 401 points.
        let traces = paths(svg);
        assert_eq!(traces.len(), labels.len(), "{key}");
        assert!(
            traces.iter().all(|p| (401..=1600).contains(&p.len())),
            "{key}: {:?}",
            traces.iter().map(Vec::len).collect::<Vec<_>>()
        );
    }
    // The declared reference is the constant 0.2 rad: a flat dashed line.
    let reference = &paths(plot(&html, "plant-theta"))[1];
    assert!(reference.iter().all(|p| p.1 == reference[0].1));
    assert!(header.len() > 20, "{header:?}");
    for column in &header[1..] {
        let svg = plot(&html, &format!("var-{column}"));
        assert_eq!(legend(svg), [column.as_str()], "{column}");
        let vertices = paths(svg)[0].len();
        assert!((401..=1600).contains(&vertices), "{column}: {vertices}");
    }
    // No plot looks its columns up under the two-FMU form's names.
    let labels = legend(&html);
    assert!(
        labels
            .iter()
            .all(|l| !l.contains("plant.") && !l.contains("controller.")),
        "{labels:?}"
    );
}
