//! The result files: bit-exact CSV, the verification.json schema, a
//! self-contained report.html, the matrix and atomic writes.

use cosim_runner::report::{
    write_atomically, write_matrix_report, write_report_html, write_results_csv,
    write_verification_json, MatrixEntry, ReportError, Series,
};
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
    write_verification_json(&path, "synthetic", &v).expect("written");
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
    };
    write_report_html(&path, "bump <default>", "A & B", &series, &verification()).expect("written");
    let html = std::fs::read_to_string(&path).expect("read");
    assert_eq!(svg_count(&html), (8, 8));
    assert_eq!(html.matches("<figure>").count(), 8);
    assert_eq!(html.matches("<figcaption>").count(), 8);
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
    };
    write_report_html(&path, "partial", "", &series, &verification()).expect("written");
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
    write_matrix_report(&path, &[entry]).expect("written");
    let html = std::fs::read_to_string(&path).expect("read");
    assert!(html.contains("href=\"bump/report.html\""));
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
