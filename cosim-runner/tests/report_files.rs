//! The result files: bit-exact CSV, the verification.json schema, a
//! self-contained report.html, the matrix and atomic writes.

mod common;

use cosim_runner::master::{output, RunOutput};
use cosim_runner::report::provenance::{FmuProvenance, GIT_REVISION, VERSION};
use cosim_runner::report::{
    write_atomically, write_matrix_report, write_report_html, write_results_csv,
    write_verification_json, MatrixEntry, Provenance, ReportError, Series,
};
use cosim_runner::scenario::{builtin, Coupling};
use cosim_runner::verify::{Observation, Verification, Verifier, VerifierSettings};

fn columns(names: &[&str]) -> Vec<String> {
    names.iter().map(|s| s.to_string()).collect()
}

/// A small verification with a failure (a lying `s`) so violations appear.
fn verification() -> Verification {
    let mut verifier = Verifier::new(VerifierSettings::default());
    for i in 0..200 {
        let t = i as f64 * 1e-4;
        let s = 0.05 * (1.0 - t * 20.0).max(0.0);
        verifier.observe(&Observation {
            t,
            theta_dot: s,
            m_eff: 1.0,
            m_hat: 1.0,
            p: 0.75,
            r: 0.5,
            s_reported: if i == 3 { s + 1.0 } else { s },
            ..Observation::default()
        });
    }
    verifier.finish()
}

/// A provenance with recognisable GUIDs.
fn provenance() -> Provenance {
    let fmu = |name: &str, guid: &str| FmuProvenance {
        path: format!("dist/{name}.fmu"),
        model_name: name.to_string(),
        guid: guid.to_string(),
    };
    Provenance {
        command_line: vec!["cosim-runner".into(), "run".into(), "a b".into()],
        version: VERSION.to_string(),
        git_revision: GIT_REVISION.to_string(),
        date: "2026-12-15T21:00:00Z".to_string(),
        plant: fmu("FlexibleLink", "{plant-guid}"),
        controller: fmu("FuzzyTSMC", "{controller-guid}"),
        coupling: "jacobi".to_string(),
        step: 5e-4,
        start: 0.0,
        stop: 10.0,
        output_interval: 5e-4,
        changed_parameters: Vec::new(),
    }
}

const PLOT_COLUMNS: [&str; 11] = [
    "time",
    "plant.theta",
    "plant.theta_dot",
    "plant.w_tip",
    "controller.theta_d",
    "controller.u",
    "controller.s",
    "controller.V",
    "controller.p",
    "controller.r",
    "controller.e",
];

fn rows(n: usize) -> Vec<Vec<f64>> {
    (0..n)
        .map(|i| {
            let t = i as f64 * 1e-4;
            let s = 0.1 * (-20.0 * t).exp() * (1.0 + 0.1 * (300.0 * t).sin());
            vec![
                t,
                0.01 * (-3.0 * t).exp(),
                -0.03 * (-3.0 * t).exp(),
                1e-5 * (280.0 * t).sin(),
                0.0,
                if i % 97 == 0 {
                    5e-3
                } else {
                    1e-4 * (t * 10.0).cos()
                },
                s,
                0.5 * s * s,
                0.75,
                0.5,
                0.01 * (-3.0 * t).exp(),
            ]
        })
        .collect()
}

#[test]
fn csv_round_trips_bit_exactly() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("results.csv");
    let names = columns(&["time", "a", "weird,\"name\""]);
    let specials = [
        0.0,
        -0.0,
        0.1 + 0.2,
        1e-300,
        5e-324,
        f64::MIN_POSITIVE,
        f64::MAX,
        -f64::MAX,
        1.0 / 3.0,
        123_456_789.123_456_79,
        1e16,
        9.999_999_999_999_998e15,
        1e-5,
        9.99999e-6,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        std::f64::consts::PI * 1e-7,
    ];
    let data: Vec<Vec<f64>> = specials
        .iter()
        .enumerate()
        .map(|(i, &x)| vec![i as f64 * 1e-4, x, -x * 7.0])
        .collect();
    write_results_csv(
        &path,
        &Series {
            columns: &names,
            rows: &data,
            recorded: data.len(),
        },
    )
    .expect("written");
    let text = std::fs::read_to_string(&path).expect("read");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("time,a,\"weird,\"\"name\"\"\""));
    let parsed: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse::<f64>().expect(x)).collect())
        .collect();
    assert_eq!(parsed.len(), data.len());
    for (a, b) in parsed.iter().zip(&data) {
        let bits = |r: &Vec<f64>| r.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(a), bits(b), "{a:?} vs {b:?}");
    }
}

#[test]
fn csv_rejects_a_ragged_series_naming_the_file() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("results.csv");
    let names = columns(&["time", "a"]);
    let data = vec![vec![0.0, 1.0], vec![1.0]];
    let err = write_results_csv(
        &path,
        &Series {
            columns: &names,
            rows: &data,
            recorded: data.len(),
        },
    )
    .expect_err("ragged");
    assert!(matches!(err, ReportError::InvalidSeries { .. }));
    assert!(err.to_string().contains("results.csv"), "{err}");
    assert!(!path.exists());
}

#[test]
fn verification_json_has_the_schema_keys() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("verification.json");
    let v = verification();
    write_verification_json(&path, "synthetic", &v, &provenance()).expect("written");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).expect("read")).expect("json");
    assert_eq!(doc["schema"], "cosim-runner/verification/1");
    assert_eq!(doc["scenario"], "synthetic");
    for key in [
        "checks",
        "held",
        "failed",
        "as_expected",
        "unexpected_failures",
        "unexpected_passes",
    ] {
        assert!(doc["summary"].get(key).is_some(), "summary.{key}");
    }
    let failures = doc["summary"]["unexpected_failures"]
        .as_array()
        .expect("array");
    assert!(
        failures.iter().any(|name| name == "s_consistency"),
        "{failures:?}"
    );
    for key in [
        "law",
        "lambda",
        "lambda2",
        "k",
        "k2",
        "eps_e",
        "eps_s",
        "phi_b",
        "step",
        "decrease_tolerance",
        "rate_tolerance",
        "settle_time",
        "tracking_tolerance",
        "vibration_window",
        "gamma",
        "nominal_modes",
        "expectations",
    ] {
        assert!(doc["settings"].get(key).is_some(), "settings.{key}");
    }
    let checks = doc["checks"].as_array().expect("array");
    let names: Vec<&str> = checks.iter().filter_map(|c| c["name"].as_str()).collect();
    assert_eq!(
        names,
        [
            "lyapunov_decrease",
            "finite_time_rate",
            "reaching_time",
            "sliding_time",
            "s_consistency",
            "tracking_bounded",
            "vibration_decay"
        ]
    );
    for check in checks {
        for key in [
            "name",
            "description",
            "expected_to_hold",
            "held",
            "figures",
            "violations",
            "violation_count",
        ] {
            assert!(check.get(key).is_some(), "check.{key}");
        }
    }
    let consistency = checks
        .iter()
        .find(|c| c["name"] == "s_consistency")
        .expect("check");
    let violation = &consistency["violations"][0];
    assert!((violation["t"].as_f64().expect("t") - 3e-4).abs() < 1e-15);
    assert!(violation["margin"].as_f64().expect("margin") > 0.0);
    assert!(violation["values"]["s_reported"].is_number());
    assert!(doc["figures"]["samples"].as_f64() == Some(200.0));
}

fn entry_unexpected() -> usize {
    verification().unexpected_failures().len()
}

fn svg_count(html: &str) -> (usize, usize) {
    (html.matches("<svg").count(), html.matches("</svg>").count())
}

#[test]
fn report_html_is_self_contained_with_one_svg_per_plot() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("report.html");
    let names = columns(&PLOT_COLUMNS);
    let data = rows(100_000);
    let series = Series {
        columns: &names,
        rows: &data,
        recorded: data.len(),
    };
    write_report_html(
        &path,
        "bump <default>",
        "A & B",
        &series,
        &verification(),
        &provenance(),
    )
    .expect("written");
    let html = std::fs::read_to_string(&path).expect("read");
    // Every plot but the disturbance torque's, whose column the synthetic series lacks.
    assert_eq!(svg_count(&html), (11, 11));
    assert_eq!(html.matches("<figure>").count(), 11);
    assert_eq!(html.matches("<figcaption>").count(), 11);
    for key in ["abs-e", "abs-s", "abs-w-tip", "v"] {
        let tag = format!("data-plot=\"{key}\" data-x-scale=\"linear\" data-y-scale=\"log\"");
        assert!(html.contains(&tag), "no log plot {key}");
    }
    assert!(html.contains("data-plot=\"phase\""));
    assert!(html.contains("href=\"results.csv\"") && html.contains("href=\"verification.json\""));
    assert!(html.contains("{plant-guid}") && html.contains("{controller-guid}"));
    assert!(html.contains("Jacobi coupling") && html.contains("step h = 5e-4 s"));
    assert!(
        html.contains("run &#39;a b&#39;"),
        "the command line is quoted"
    );
    assert!(html.contains("bump &lt;default&gt;") && html.contains("A &amp; B"));
    let without_xmlns = html.replace("xmlns=\"http://www.w3.org/2000/svg\"", "");
    assert!(!without_xmlns.contains("http"), "external reference");
    assert!(!html.contains("<script"));
    assert!(html.contains("s_consistency") && html.contains("FAILED"));
    assert!(html.contains("finite-time bound"));
    // Decimated: 8 plots of 1e5 rows stay well under a few MB.
    assert!(html.len() < 3_000_000, "{} bytes", html.len());
}

#[test]
fn report_html_skips_plots_of_missing_columns_with_a_note() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("report.html");
    let names = columns(&["time", "plant.theta", "controller.theta_d", "controller.u"]);
    let data: Vec<Vec<f64>> = (0..50).map(|i| vec![i as f64, 0.1, 0.0, -1.0]).collect();
    let series = Series {
        columns: &names,
        rows: &data,
        recorded: data.len(),
    };
    write_report_html(
        &path,
        "partial",
        "",
        &series,
        &verification(),
        &provenance(),
    )
    .expect("written");
    let html = std::fs::read_to_string(&path).expect("read");
    assert_eq!(svg_count(&html), (2, 2));
    assert!(html.contains("column plant.w_tip is not in the results"));
}

#[test]
fn matrix_links_the_reports_and_shows_claims() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("index.html");
    let entry = MatrixEntry {
        scenario_name: "bump".to_string(),
        description: "default bump".to_string(),
        paper_claim: "finite-time convergence".to_string(),
        verification: verification(),
        report_file: "bump/report.html".to_string(),
    };
    let names = columns(&PLOT_COLUMNS);
    let data = rows(2_000);
    let series = Series {
        columns: &names,
        rows: &data,
        recorded: data.len(),
    };
    std::fs::create_dir(dir.path().join("bump")).expect("run folder");
    let report = dir.path().join("bump/report.html");
    write_report_html(&report, "bump", "", &series, &verification(), &provenance())
        .expect("written");
    assert!(!std::fs::read_to_string(&report)
        .expect("read")
        .contains("index.html"));
    write_matrix_report(&path, &[entry]).expect("written");
    let html = std::fs::read_to_string(&path).expect("read");
    assert!(html.contains("href=\"bump/report.html\""));
    assert!(
        html.contains("href=\"paper.html\""),
        "the index links the paper page"
    );
    let paper = std::fs::read_to_string(dir.path().join("paper.html")).expect("paper.html");
    assert!(paper.contains("the paper says") && paper.contains("href=\"index.html\""));
    let linked = std::fs::read_to_string(&report).expect("read");
    assert!(linked.contains("href=\"../index.html\"") && linked.contains("href=\"../paper.html\""));
    assert!(
        linked.contains("href=\"results.csv\""),
        "the run's own links stay"
    );
    assert!(html.contains("finite-time convergence"));
    let unexpected = entry_unexpected();
    assert!(html.contains(&format!("{unexpected} check(s) not as expected")));
    assert!(!html.contains("http"));
}

#[test]
fn atomic_write_leaves_only_the_target_or_nothing() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("out.txt");
    write_atomically(&path, b"first").expect("written");
    write_atomically(&path, b"second").expect("replaced");
    assert_eq!(std::fs::read(&path).expect("read"), b"second");
    let mode = std::os::unix::fs::PermissionsExt::mode(
        &std::fs::metadata(&path).expect("metadata").permissions(),
    );
    assert_eq!(mode & 0o777, 0o644, "result files are readable by others");
    let entries: Vec<_> = std::fs::read_dir(dir.path()).expect("dir").collect();
    assert_eq!(entries.len(), 1, "temporary file left behind");

    let missing = dir.path().join("no-such-dir").join("out.txt");
    let err = write_atomically(&missing, b"x").expect_err("missing directory");
    assert!(err.to_string().contains("no-such-dir"), "{err}");
    assert!(!missing.exists());
    assert_eq!(std::fs::read_dir(dir.path()).expect("dir").count(), 1);

    // A directory in the way: the rename fails, the temporary file goes away.
    let blocked = dir.path().join("blocked");
    std::fs::create_dir_all(blocked.join("inner")).expect("mkdir");
    let err = write_atomically(&blocked, b"x").expect_err("directory in the way");
    assert!(err.to_string().contains("blocked"), "{err}");
    assert!(blocked.is_dir());
    assert_eq!(std::fs::read_dir(dir.path()).expect("dir").count(), 2);
}

#[test]
fn verification_json_gains_only_the_provenance_with_every_key() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("verification.json");
    write_verification_json(&path, "synthetic", &verification(), &provenance()).expect("written");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).expect("read")).expect("json");
    let keys: Vec<&String> = doc.as_object().expect("object").keys().collect();
    assert_eq!(
        keys,
        [
            "checks",
            "figures",
            "provenance",
            "scenario",
            "schema",
            "settings",
            "summary"
        ]
    );
    let p = &doc["provenance"];
    for key in [
        "command_line",
        "version",
        "git_revision",
        "date",
        "plant",
        "controller",
        "coupling",
        "step",
        "start",
        "stop",
        "output_interval",
        "changed_parameters",
    ] {
        assert!(p.get(key).is_some(), "provenance.{key}");
    }
    for fmu in ["plant", "controller"] {
        for key in ["path", "model_name", "guid"] {
            assert!(p[fmu].get(key).is_some(), "provenance.{fmu}.{key}");
        }
    }
    assert_eq!(p["coupling"], "jacobi");
    assert_eq!(p["step"], 5e-4);
    assert_eq!(p["version"], env!("CARGO_PKG_VERSION"));
}

#[test]
fn provenance_of_a_run_names_both_guids_and_only_changed_parameters() {
    let mut scenario = builtin::find(builtin::DEFAULT_SCENARIO).expect("default");
    scenario.plant.fmu = Some(common::dist("FlexibleLink.fmu"));
    scenario.controller.fmu = Some(common::dist("FuzzyTSMC.fmu"));
    scenario.coupling = Coupling::Jacobi;
    let p = Provenance::of_run(&scenario).expect("provenance");
    let xml = |file: &str| {
        std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../modelDescription")
                .join(file),
        )
        .expect("model description")
    };
    assert!(p.plant.guid.starts_with('{') && xml("FlexibleLink.xml").contains(&p.plant.guid));
    assert!(xml("FuzzyTSMC.xml").contains(&p.controller.guid));
    assert_ne!(p.plant.guid, p.controller.guid);
    assert_eq!(p.coupling, "jacobi");
    assert!(p.date.ends_with('Z') && p.date.len() == 20, "{}", p.date);
    // The default scenario sets theta_start, n_modes, disturbance, law, fuzzy, trajectory;
    // only the disturbance differs from the FMUs' start values.
    let changed: Vec<(&str, &str)> = p
        .changed_parameters
        .iter()
        .map(|c| (c.fmu, c.name.as_str()))
        .collect();
    assert_eq!(changed, [("plant", "disturbance")]);
    scenario.controller.parameters.insert(
        "lambda".to_string(),
        cosim_runner::scenario::ParameterValue::Number(3.5),
    );
    let p = Provenance::of_run(&scenario).expect("provenance");
    assert!(p
        .changed_parameters
        .iter()
        .any(|c| c.fmu == "controller" && c.name == "lambda"));
}

#[test]
fn the_run_description_states_the_step_and_coupling_run() {
    let mut scenario = builtin::find(builtin::DEFAULT_SCENARIO).expect("default");
    assert!(scenario.description.contains("h = 1e-4 s"));
    scenario.step = 5e-4;
    scenario.coupling = Coupling::Jacobi;
    let run = RunOutput {
        columns: Vec::new(),
        rows: Vec::new(),
        verification: verification(),
        steps: 0,
        rejected_steps: 0,
        divergence: None,
        elapsed: std::time::Duration::ZERO,
    };
    let text = output::description(&scenario, &run);
    assert!(!text.contains("1e-4"), "{text}");
    assert!(text.contains("h = 5e-4 s"), "{text}");
    assert!(text.contains("Jacobi coupling"), "{text}");
}
