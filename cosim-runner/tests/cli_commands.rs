//! `list`, `inspect` and a successful `run` of the command-line interface.

// Test code: an unwrap that fails is the test failing (clippy.toml allows it in #[test]
// functions; this covers the helpers).
#![allow(clippy::unwrap_used)]

mod common;

use common::{cosim_runner, dist};

#[test]
fn list_shows_the_matrix() {
    let (stdout, stderr, code) = cosim_runner(&["list"]);
    assert_eq!(code, Some(0), "{stderr}");
    for name in [
        "bump-disturbance-fuzzy (default)",
        "bump-no-disturbance-fixed",
        "sine-disturbance-fuzzy",
        "paper-bump",
        "paper-bump-rho-xi-25963",
        "uncertainty-nominal-loaded",
        "uncertainty-plant-loaded",
        "unmodelled-n2",
        "unmodelled-n4",
        "sampling-h1e-3",
    ] {
        assert!(stdout.contains(name), "{name} missing from:\n{stdout}");
    }
}

#[test]
fn inspect_prints_variables_and_capabilities() {
    let fmu = dist("FuzzyTSMC.fmu");
    let (stdout, stderr, code) = cosim_runner(&["inspect", &fmu.to_string_lossy()]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stdout.contains("model: FuzzyTSMC"), "{stdout}");
    assert!(stdout.contains("canGetAndSetFMUstate = true"), "{stdout}");
    let u = stdout
        .lines()
        .find(|l| l.trim_start().starts_with("u "))
        .expect("a line for u");
    assert!(
        u.contains("output") && u.contains("Real") && u.contains("N.m"),
        "{u}"
    );
    let fuzzy = stdout
        .lines()
        .find(|l| l.trim_start().starts_with("fuzzy "))
        .expect("a line for fuzzy");
    assert!(
        fuzzy.contains("parameter") && fuzzy.contains("Boolean"),
        "{fuzzy}"
    );
}

#[test]
fn run_writes_the_results_and_says_where_the_report_is() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let (stdout, stderr, code) = cosim_runner(&[
        "run",
        "--plant",
        &dist("FlexibleLink.fmu").to_string_lossy(),
        "--controller",
        &dist("FuzzyTSMC.fmu").to_string_lossy(),
        "--stop",
        "1.2",
        "--coupling",
        "jacobi",
        "--out",
        &out.to_string_lossy(),
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    let report = out.join("report.html");
    assert!(
        stdout.contains(&format!("report: {}", report.display())),
        "{stdout}"
    );
    for file in ["results.csv", "verification.json", "report.html"] {
        assert!(out.join(file).is_file(), "{file} missing");
    }
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("time,"), "{header}");
    assert!(
        header.contains("plant.theta") && header.contains("controller.u"),
        "{header}"
    );
    assert_eq!(csv.lines().count(), 1 + 12001, "header and t0..1.2 at 1e-4");
}

#[test]
fn set_gives_parameters_on_the_command_line_and_refuses_bad_ones() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let plant = dist("FlexibleLink.fmu");
    let controller = dist("FuzzyTSMC.fmu");
    let common = [
        "--plant",
        plant.to_str().unwrap(),
        "--controller",
        controller.to_str().unwrap(),
        "--stop",
        "1.5",
        "--out",
        out.to_str().unwrap(),
    ];
    let mut args = vec![
        "run",
        "--set",
        "controller.law=2",
        "--set",
        "plant.beta_s=1e-3",
    ];
    args.extend(common);
    let (_, stderr, code) = cosim_runner(&args);
    assert_eq!(code, Some(0), "{stderr}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("verification.json")).unwrap())
            .unwrap();
    assert_eq!(json["settings"]["law"], "TipRate");
    for (set, expected) in [
        ("law=2", "must start with plant. or controller."),
        ("controller.law", "expected SIDE.NAME=VALUE"),
        ("plant.L=long", "not a number, true or false"),
        ("controller.nope=1", "\"nope\""),
        // Parsed as numbers, refused before any FMU is opened (they reached fmi2SetReal).
        (
            "plant.L=1e999",
            "--set plant.L=1e999: the value is not a finite number",
        ),
        (
            "plant.L=nan",
            "--set plant.L=nan: the value is not a finite number",
        ),
        (
            "plant.L=-inf",
            "--set plant.L=-inf: the value is not a finite number",
        ),
    ] {
        let mut args = vec!["run", "--set", set];
        args.extend(common);
        let (_, stderr, code) = cosim_runner(&args);
        assert_eq!(code, Some(1), "{set}: {stderr}");
        assert!(stderr.contains(expected), "{set}: {stderr}");
    }
}
