//! Bad input to `cosim-runner run`, and FMUs that fail or diverge while it runs: each case gives
//! one clear line naming the culprit, exit code 1 (2 for usage errors) and no result files in
//! --out; a divergence the scenario expects is instead the run's finding, with the rows before
//! it.

// Test code: an unwrap that fails is the test failing (clippy.toml allows it in #[test]
// functions; this covers the helpers).
#![allow(clippy::unwrap_used)]

mod common;
mod fixture_fmus;

use std::fs;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use zip::write::SimpleFileOptions;

use common::dist;

/// Runs `cosim-runner run ARGS --out DIR/out` (with the built FMUs unless overridden) and
/// checks the failure: exit code, a single `cosim-runner: ` line containing every `expected`
/// fragment, and no `out` folder.
fn fails(dir: &Path, args: &[&str], expected: &[&str]) -> String {
    fails_with_env(dir, &[], args, expected)
}

/// [`fails`] with the environment variables `env` set for the run.
fn fails_with_env(dir: &Path, env: &[(&str, PathBuf)], args: &[&str], expected: &[&str]) -> String {
    let out = dir.join("out");
    let mut command = Command::new(env!("CARGO_BIN_EXE_cosim-runner"));
    command.arg("run").args(args).arg("--out").arg(&out);
    command.envs(env.iter().cloned());
    if !args.contains(&"--plant") {
        command.arg("--plant").arg(dist("FlexibleLink.fmu"));
    }
    if !args.contains(&"--controller") {
        command.arg("--controller").arg(dist("FuzzyTSMC.fmu"));
    }
    let output: Output = command.output().expect("the binary runs");
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(output.status.code(), Some(1), "exit code; stderr: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line on stderr: {stderr}");
    assert!(lines[0].starts_with("cosim-runner: "), "{stderr}");
    for fragment in expected {
        assert!(
            lines[0].contains(fragment),
            "{fragment:?} missing from: {stderr}"
        );
    }
    assert!(!out.exists(), "no result files after a failure: {stderr}");
    stderr
}

/// `cosim-runner run` with `plant` and the built controller; the test adds the rest.
fn run_command(plant: &Path) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_cosim-runner"));
    command
        .arg("run")
        .arg("--plant")
        .arg(plant)
        .arg("--controller")
        .arg(dist("FuzzyTSMC.fmu"));
    command
}

fn write_zip(path: &Path, entries: &[(&str, &[u8])]) {
    let mut zip = zip::ZipWriter::new(fs::File::create(path).expect("create zip"));
    for (name, bytes) in entries {
        zip.start_file(*name, SimpleFileOptions::default())
            .expect("start entry");
        zip.write_all(bytes).expect("write entry");
    }
    zip.finish().expect("finish zip");
}

/// A copy of the plant FMU with its model description edited by `edit`.
fn edited_plant(path: &Path, edit: impl Fn(&str) -> String) {
    let mut source = zip::ZipArchive::new(fs::File::open(dist("FlexibleLink.fmu")).unwrap())
        .expect("the built FMU is a zip");
    let mut entries = Vec::new();
    for i in 0..source.len() {
        let mut file = source.by_index(i).unwrap();
        if file.is_dir() {
            continue;
        }
        let mut bytes = Vec::new();
        file.read_to_end(&mut bytes).unwrap();
        let name = file.name().expect("entry name").to_string();
        if name == "modelDescription.xml" {
            bytes = edit(&String::from_utf8(bytes).unwrap()).into_bytes();
        }
        entries.push((name, bytes));
    }
    let borrowed: Vec<(&str, &[u8])> = entries
        .iter()
        .map(|(n, b)| (n.as_str(), b.as_slice()))
        .collect();
    write_zip(path, &borrowed);
}

fn config(dir: &Path, json: &str) -> String {
    let path = dir.join("scenario.json");
    fs::write(&path, json).unwrap();
    path.to_string_lossy().into_owned()
}

#[test]
fn missing_fmu_file() {
    let dir = tempfile::tempdir().unwrap();
    fails(
        dir.path(),
        &["--plant", "/no/such/Plant.fmu", "--stop", "0.01"],
        &["/no/such/Plant.fmu"],
    );
}

#[test]
fn zip_that_is_not_an_fmu() {
    let dir = tempfile::tempdir().unwrap();
    let fake = dir.path().join("fake.fmu");
    write_zip(&fake, &[("readme.txt", b"not an FMU")]);
    let fake = fake.to_string_lossy().into_owned();
    fails(
        dir.path(),
        &["--plant", &fake, "--stop", "0.01"],
        &[&fake, "modelDescription.xml"],
    );
}

#[test]
fn entry_escaping_the_folder() {
    let dir = tempfile::tempdir().unwrap();
    let evil = dir.path().join("evil.fmu");
    write_zip(
        &evil,
        &[
            ("modelDescription.xml", b"<fmiModelDescription/>"),
            ("../escaped.txt", b"outside"),
        ],
    );
    let evil_name = evil.to_string_lossy().into_owned();
    fails(
        dir.path(),
        &["--controller", &evil_name, "--stop", "0.01"],
        &[&evil_name, "../escaped.txt"],
    );
    assert!(!dir.path().join("escaped.txt").exists());
}

#[test]
fn model_description_with_a_wrong_attribute() {
    let dir = tempfile::tempdir().unwrap();
    let broken = dir.path().join("Broken.fmu");
    edited_plant(&broken, |xml| {
        xml.replacen("causality=\"output\"", "causality=\"outlet\"", 1)
    });
    let name = broken.to_string_lossy().into_owned();
    let line = fails(
        dir.path(),
        &["--plant", &name, "--stop", "0.01"],
        &[&name, "modelDescription.xml", "outlet"],
    );
    assert!(line.contains("causality"), "{line}");
}

#[test]
fn connection_to_a_missing_variable() {
    let dir = tempfile::tempdir().unwrap();
    let file = config(
        dir.path(),
        r#"{"name": "typo", "stop": 0.01,
            "connections": [["plant.theta", "controller.theta"], ["plant.thetta", "controller.theta_dot"]]}"#,
    );
    fails(
        dir.path(),
        &["--config", &file],
        &[
            "FlexibleLink.fmu",
            "\"thetta\"",
            "plant.thetta -> controller.theta_dot",
        ],
    );
}

#[test]
fn connection_from_an_input() {
    let dir = tempfile::tempdir().unwrap();
    let file = config(
        dir.path(),
        r#"{"name": "reversed", "stop": 0.01, "connections": [["controller.theta", "plant.u"]]}"#,
    );
    fails(
        dir.path(),
        &["--config", &file],
        &[
            "FuzzyTSMC.fmu",
            "\"theta\"",
            "causality input, expected output",
        ],
    );
}

#[test]
fn unknown_key_in_a_scenario_file() {
    let dir = tempfile::tempdir().unwrap();
    let file = config(dir.path(), "{\"name\": \"x\",\n \"stpo\": 1}");
    fails(
        dir.path(),
        &["--config", &file],
        &[&format!("{file}:2:"), "unknown field `stpo`"],
    );
}

#[test]
fn wrong_value_names_the_key_path() {
    let dir = tempfile::tempdir().unwrap();
    let file = config(
        dir.path(),
        r#"{"name": "x", "controller": {"parameters": {"fuzzy": "yes"}}}"#,
    );
    fails(
        dir.path(),
        &["--config", &file],
        &[&file, "controller.parameters.fuzzy"],
    );
}

#[test]
fn invalid_plant_parameter_fails_at_initialization() {
    let dir = tempfile::tempdir().unwrap();
    let file = config(
        dir.path(),
        r#"{"name": "bad-length", "stop": 0.01, "plant": {"parameters": {"L": -0.22}}}"#,
    );
    fails(
        dir.path(),
        &["--config", &file],
        &["FlexibleLink.fmu", "instance \"plant\"", "fmi2Error"],
    );
}

#[test]
fn invalid_controller_parameter_fails_at_initialization() {
    let dir = tempfile::tempdir().unwrap();
    let file = config(
        dir.path(),
        r#"{"name": "bad-gain", "stop": 0.01, "controller": {"parameters": {"k": -1}}}"#,
    );
    fails(
        dir.path(),
        &["--config", &file],
        &["FuzzyTSMC.fmu", "instance \"controller\"", "fmi2Error", "k"],
    );
}

/// The tip-rate law with two modelled modes diverged at t = 2.14 s (docs/model.md, section
/// 'Tip-rate sliding variable', paragraph "More modelled modes"); the controller refuses it
/// before the first step, naming the parameter.
#[test]
fn the_tip_rate_law_with_two_modelled_modes_is_refused_at_initialization() {
    let dir = tempfile::tempdir().unwrap();
    fails(
        dir.path(),
        &[
            "tip-rate-bump-disturbance-fuzzy",
            "--set",
            "plant.n_modes=2",
            "--set",
            "controller.nominal.n_modes=2",
        ],
        &[
            "FuzzyTSMC.fmu",
            "instance \"controller\"",
            "fmi2Error",
            "parameter nominal.n_modes = 2 is invalid with law = 2",
        ],
    );
    // The stability analysis still linearises that loop (unstable: exit 1) and says that the
    // FMU refuses it; with one modelled mode it says nothing of the kind.
    let analysis = |n_modes: &str| {
        Command::new(env!("CARGO_BIN_EXE_cosim-runner"))
            .args(["stability", "tip-rate-bump-disturbance-fuzzy", "--set"])
            .arg(format!("plant.n_modes={n_modes}"))
            .arg("--set")
            .arg(format!("controller.nominal.n_modes={n_modes}"))
            .output()
            .expect("the binary runs")
    };
    let two = analysis("2");
    let stdout = String::from_utf8_lossy(&two.stdout);
    assert_eq!(two.status.code(), Some(1), "{stdout}");
    assert!(
        stdout.contains(
            "note: the controller FMU refuses this configuration: invalid controller parameter \
             nominal.n_modes = 2"
        ),
        "{stdout}"
    );
    let one = analysis("1");
    let stdout = String::from_utf8_lossy(&one.stdout);
    assert_eq!(one.status.code(), Some(0), "{stdout}");
    assert!(!stdout.contains("refuses"), "{stdout}");
}

#[test]
fn state_going_non_finite_mid_run() {
    let dir = tempfile::tempdir().unwrap();
    let file = config(
        dir.path(),
        r#"{"name": "stiff", "stop": 1, "step": 1e-3,
            "plant": {"parameters": {"EI": 1e9, "max_substep": 1e-3}}}"#,
    );
    fails(
        dir.path(),
        &["--config", &file],
        &[
            "FlexibleLink.fmu",
            "fmi2DoStep",
            "fmi2Discard",
            "non-finite",
        ],
    );
}

#[test]
fn an_output_that_is_not_finite_is_not_passed_on() {
    // A hub rate of 1e160 rad/s is finite, but the controller's torque computed from it is
    // not (its powers overflow): the master refuses to pass the NaN to the plant, naming the
    // FMU, the output's value reference and the time, and the run leaves no files.
    let dir = tempfile::tempdir().unwrap();
    fails(
        dir.path(),
        &["--set", "plant.theta_dot_start=1e160", "--stop", "0.05"],
        &[
            "FuzzyTSMC.fmu",
            "the loop diverged",
            "output value reference 200 is NaN at t = 0",
            "cannot be passed on",
        ],
    );
}

/// The environment of the plant behind the fault shim (`fixture_fmus::faulty_plant`) whose
/// fmi2GetReal answers NaN for the hub rate `theta_dot` (value reference 201, an output the
/// controller takes) from its 500th DoStep on (t = 0.05 s at h = 1e-4 s), with `tmp` as
/// TMPDIR.
fn nan_from_the_500th_step(library: &Path, tmp: &Path) -> [(&'static str, PathBuf); 5] {
    [
        ("FAULTY_FMU_LIBRARY", library.to_path_buf()),
        ("FAULTY_FMU_AT_STEP", "500".into()),
        ("FAULTY_FMU_FAULT", "nan".into()),
        ("FAULTY_FMU_NAN_VR", "201".into()),
        ("TMPDIR", tmp.to_path_buf()),
    ]
}

/// Runs the plant of [`nan_from_the_500th_step`] with `args` and checks that the master
/// refuses to pass the NaN on after that step: exit 1, one line naming the FMU, the value
/// reference and the time, no result files (also none half written) and no extracted folder.
fn a_nan_from_the_500th_step_is_not_passed_on(args: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let tmp = dir.path().join("tmp");
    fs::create_dir(&tmp).unwrap();
    let plant = fixture_fmus::faulty_plant(dir.path());
    let env = nan_from_the_500th_step(&fixture_fmus::release("libflexible_link.so"), &tmp);
    let mut all = vec!["--plant", plant.to_str().unwrap(), "--stop", "0.2"];
    all.extend_from_slice(args);
    fails_with_env(
        dir.path(),
        &env,
        &all,
        &[
            "Faulty.fmu",
            "the loop diverged",
            "output value reference 201 is NaN at t = 0.05,",
            "cannot be passed on",
        ],
    );
    let left: Vec<_> = fs::read_dir(&tmp).unwrap().flatten().collect();
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
}

#[test]
fn a_nan_mid_run_is_not_passed_on_by_the_in_place_steps() {
    // --no-results with Gauss-Seidel: the steps that read the exchanged outputs in place.
    a_nan_from_the_500th_step_is_not_passed_on(&["--no-results"]);
}

#[test]
fn a_nan_mid_run_is_not_passed_on_by_a_run_recording_rows() {
    // Rows at every point: the general steps, with results.csv streaming when the NaN comes.
    a_nan_from_the_500th_step_is_not_passed_on(&[]);
}

#[test]
fn a_nan_mid_run_is_not_passed_on_with_jacobi_coupling() {
    a_nan_from_the_500th_step_is_not_passed_on(&["--coupling", "jacobi", "--no-results"]);
}

#[test]
fn a_nan_mid_run_is_not_passed_on_with_step_rejection() {
    // Both FMU states saved before every step; a NaN is not a discarded step to retry.
    let dir = tempfile::tempdir().unwrap();
    let file = config(
        dir.path(),
        r#"{"name": "nan-with-rejection", "step_rejection": {"max_halvings": 3}}"#,
    );
    a_nan_from_the_500th_step_is_not_passed_on(&["--config", &file]);
}

#[test]
fn a_nan_mid_run_that_the_scenario_expects_is_its_finding_with_the_rows_before_it() {
    // A scenario expecting divergence: the run stops at the NaN, reports it as its finding and
    // writes the rows of the 500 points before it (t = 0 to 0.0499 s); the checks that need a
    // longer run are expected to fail, so the run exits 0.
    let dir = tempfile::tempdir().unwrap();
    let tmp = dir.path().join("tmp");
    fs::create_dir(&tmp).unwrap();
    let plant = fixture_fmus::faulty_plant(dir.path());
    let file = config(
        dir.path(),
        r#"{"name": "nan-expected", "stop": 0.2, "expect_divergence": true,
            "checks": {"expectations": {"sliding_time": false, "tracking_bounded": false}}}"#,
    );
    let out = dir.path().join("out");
    let output = run_command(&plant)
        .args(["--config", &file, "--out"])
        .arg(&out)
        .envs(nan_from_the_500th_step(
            &fixture_fmus::release("libflexible_link.so"),
            &tmp,
        ))
        .output()
        .expect("the binary runs");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "{stdout}{stderr}");
    assert!(stdout.contains("nan-expected: 499 steps in "), "{stdout}");
    assert!(
        stdout.contains("finding: the run stopped early as expected: ",)
            && stdout.contains(
                "Faulty.fmu: the loop diverged: output value reference 201 is NaN at t = 0.05, \
             so it cannot be passed on"
            ),
        "{stdout}"
    );
    let mut files: Vec<String> = fs::read_dir(&out)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(files, ["report.html", "results.csv", "verification.json"]);
    let csv = fs::read_to_string(out.join("results.csv")).unwrap();
    let times: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|row| row.split(',').next().unwrap())
        .collect();
    assert_eq!(times.len(), 500, "rows of t = 0 to 0.0499 s");
    assert_eq!((times[0], times[499]), ("0", "0.0499"));
    let left: Vec<_> = fs::read_dir(&tmp).unwrap().flatten().collect();
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
}

#[test]
fn fmu_returning_fmi2error_while_stepping() {
    // Initialization succeeds; the plant then refuses the first DoStep with fmi2Error because a
    // 1 ms step at max_substep = 1e-11 s would need 1e8 substeps (more than one step may take).
    let dir = tempfile::tempdir().unwrap();
    let file = config(
        dir.path(),
        r#"{"name": "refused-step", "stop": 0.01, "step": 1e-3,
            "plant": {"parameters": {"max_substep": 1e-11}}}"#,
    );
    fails(
        dir.path(),
        &["--config", &file],
        &["FlexibleLink.fmu", "fmi2DoStep", "fmi2Error", "max_substep"],
    );
}

#[test]
fn unknown_scenario_name() {
    let dir = tempfile::tempdir().unwrap();
    fails(
        dir.path(),
        &["no-such-scenario"],
        &["\"no-such-scenario\"", "list"],
    );
}

#[test]
fn usage_error_exits_with_2() {
    let output = Command::new(env!("CARGO_BIN_EXE_cosim-runner"))
        .args(["run", "--no-such-flag"])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2));
}

#[test]
fn a_run_before_the_fmus_are_built_says_how_to_build_them() {
    let dir = tempfile::tempdir().unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_cosim-runner"))
        .arg("run")
        .current_dir(dir.path())
        .output()
        .expect("the binary runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("dist/FlexibleLink.fmu") && stderr.contains("make fmus"),
        "{stderr}"
    );
    assert!(!dir.path().join("out").exists());
}

#[test]
fn a_run_whose_expected_check_fails_exits_1_after_writing_its_report() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    // Shorter than the settle time: tracking_bounded fails (the run tracked nothing).
    let output = run_command(&dist("FlexibleLink.fmu"))
        .args(["--stop", "0.5", "--out"])
        .arg(&out)
        .output()
        .expect("the binary runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("tracking_bounded"), "{stderr}");
    assert!(out.join("verification.json").is_file());
}

fn command_output(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cosim-runner"))
        .args(args)
        .output()
        .expect("the binary runs")
}

#[test]
fn negative_numbers_are_values_refused_with_their_range() {
    for (args, expected) in [
        (
            &["run", "--step", "-1e-4"][..],
            "step: -0.0001 must be finite and > 0",
        ),
        (
            &["run", "--stop", "-1"][..],
            "stop: -1 must be finite and after start",
        ),
        (
            &["stability", "--step", "-1e-3"][..],
            "step: -0.001 must be finite and > 0",
        ),
        // Extreme numbers in exponent form, not written out in 300 digits.
        (
            &["run", "--step", "1e-300"][..],
            "step: 9.999999999999999e300 steps are too many",
        ),
        (
            &["run", "--stop", "1e-300"][..],
            "step: stop - start = 1e-300 is not a whole number of steps of 0.0001",
        ),
        (
            &["run", "--output-interval", "1e-300"][..],
            "output_interval: 1e-300 must be finite and a whole number (>= 1) of steps of 0.0001",
        ),
    ] {
        let output = command_output(args);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        assert!(!stderr.contains("unexpected argument"), "{stderr}");
        assert!(!stderr.contains("0000000000"), "{stderr}");
    }
}

#[test]
fn a_sweep_with_bad_input_is_refused_before_it_runs_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.json");
    fs::write(&bad, "{ not json").unwrap();
    let out = dir.path().join("sweep");
    let out_arg = out.to_str().unwrap();
    for (args, expected) in [
        (vec!["--config", bad.to_str().unwrap()], "bad.json:1:3"),
        (vec!["--length", "0"], "L = 0"),
        (vec!["--payload=-0.1"], "m_p = -0.1"),
        (vec!["--stiffness", "-2"], "EI = -2"),
        (
            vec!["--monte-carlo", "3", "--damping", "1e-3,0"],
            "--damping",
        ),
        // Counted before they are made: 10^9 variations would take 40 GB (the runner aborted
        // out of memory), 2^64 - 1 overflowed their capacity (a panic).
        (
            vec!["--monte-carlo", "1000000000"],
            "sweep: 1000000000 runs are more than 1000000",
        ),
        (
            vec!["--monte-carlo", "18446744073709551615"],
            "sweep: 18446744073709551615 runs are more than 1000000",
        ),
        (
            vec!["--payload", "0,0.01", "--repeat", "1000000"],
            "sweep: 2000000 runs are more than 1000000",
        ),
        // Each worker opens its own FMU pair: 100000 threads failed to start (a panic).
        (vec!["--threads", "100000"], "--threads 100000: at most 256"),
    ] {
        let plant = dist("FlexibleLink.fmu");
        let controller = dist("FuzzyTSMC.fmu");
        let mut all = vec![
            "sweep",
            "--out",
            out_arg,
            "--plant",
            plant.to_str().unwrap(),
            "--controller",
            controller.to_str().unwrap(),
        ];
        all.extend(args.iter().copied());
        let output = command_output(&all);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{all:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(stderr.contains(expected), "{all:?}: {stderr}");
        assert!(!out.exists(), "nothing written for {all:?}");
    }
}

#[test]
fn inspect_into_a_closed_pipe_ends_quietly() {
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_cosim-runner"))
        .arg("inspect")
        .arg(dist("FlexibleLink.fmu"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let mut stdout = child.stdout.take().unwrap();
    let mut first = [0u8; 16];
    stdout.read_exact(&mut first).unwrap();
    drop(stdout);
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_ne!(output.status.code(), Some(101), "{stderr}");
}

#[test]
fn a_400000_level_model_description_is_refused_by_inspect_at_once() {
    const LEVELS: usize = 400_000;
    let dir = tempfile::tempdir().unwrap();
    let deep = dir.path().join("Deep.fmu");
    // The line of <ModelVariables>, where the nesting starts.
    let first_line = std::cell::Cell::new(0);
    edited_plant(&deep, |xml| {
        let at = xml
            .find("<ModelVariables>")
            .expect("the plant has variables");
        first_line.set(xml[..at].lines().count());
        let mut nested = String::with_capacity(10 * LEVELS + 100);
        nested.push_str("<VendorAnnotations><Tool name=\"deep\">\n");
        nested.push_str(&"<a>\n".repeat(LEVELS));
        nested.push_str(&"</a>\n".repeat(LEVELS));
        nested.push_str("</Tool></VendorAnnotations>\n<ModelVariables>");
        xml.replacen("<ModelVariables>", &nested, 1)
    });
    let name = deep.to_string_lossy().into_owned();
    let started = std::time::Instant::now();
    let (stdout, stderr, code) = common::cosim_runner(&["inspect", &name]);
    let elapsed = started.elapsed();
    println!("inspect of {LEVELS} nested levels: refused in {elapsed:?}: {stderr}");
    assert_eq!(code, Some(1), "stdout: {stdout}; stderr: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line: {stderr}");
    // <fmiModelDescription>, <VendorAnnotations> and <Tool> are 3 levels: the 254th <a>, on
    // its own line, is the first beyond the limit of 256.
    let located = format!("modelDescription.xml:{}:", first_line.get() + 254);
    assert!(stderr.contains(&located), "{located} missing: {stderr}");
    for fragment in [name.as_str(), "<a>", "deeper than 256"] {
        assert!(
            lines[0].contains(fragment),
            "{fragment:?} missing: {stderr}"
        );
    }
    // A sanity bound, far above the fraction of a second this takes, to stay clear of a
    // loaded machine; before the depth limit it took more than 200 s.
    assert!(elapsed.as_secs() < 10, "took {elapsed:?}");
}

#[test]
fn a_command_line_argument_that_is_not_utf8_is_written_into_the_provenance() {
    use std::os::unix::ffi::OsStrExt;
    // A Unix path may hold any bytes: the run writes its files there and names the argument in
    // its provenance with U+FFFD for the invalid bytes (std::env::args panicked on it).
    let dir = tempfile::tempdir().unwrap();
    let out = dir
        .path()
        .join(std::ffi::OsStr::from_bytes(b"out-\xff\xfe"));
    let output = run_command(&dist("FlexibleLink.fmu"))
        .args(["--stop", "0.01", "--out"])
        .arg(&out)
        .output()
        .expect("the binary runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    // 0.01 s is shorter than the settle time: the run completes and fails tracking_bounded.
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.contains("tracking_bounded"), "{stderr}");
    let json = fs::read_to_string(out.join("verification.json")).unwrap();
    assert!(json.contains("/out-\u{fffd}\u{fffd}\""), "{json}");
}

/// The repository, where the commands find `dist/*.fmu` by default (`verify` has no --plant).
fn repository() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// `cosim-runner ARGS` with its standard output `stdout` (and TMPDIR `tmp`): exit code, stderr.
fn with_stdout(args: &[&str], stdout: std::process::Stdio, tmp: &Path) -> (Option<i32>, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_cosim-runner"))
        .args(args)
        .current_dir(repository())
        .env("TMPDIR", tmp)
        .stdout(stdout)
        .output()
        .expect("the binary runs");
    (
        output.status.code(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

#[test]
fn every_command_that_prints_into_a_full_disk_fails_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let tmp = dir.path().join("tmp");
    fs::create_dir(&tmp).unwrap();
    let plant = dist("FlexibleLink.fmu");
    let plant = plant.to_str().unwrap();
    let controller = dist("FuzzyTSMC.fmu");
    let controller = controller.to_str().unwrap();
    let out = |name: &str| dir.path().join(name).to_string_lossy().into_owned();
    let fmus = ["--plant", plant, "--controller", controller];
    let (run, sweep, verify, ssp) = (out("run"), out("sweep"), out("verify"), out("x.ssp"));
    let commands: Vec<Vec<&str>> = vec![
        vec!["--help"],
        vec!["--version"],
        vec!["list"],
        vec!["inspect", plant],
        vec!["stability", "--json"],
        [&["run", "--stop", "1", "--no-results"][..], &fmus].concat(),
        [&["run", "--stop", "1", "--out", &run][..], &fmus].concat(),
        [&["sweep", "--stop", "0.1", "--out", &sweep][..], &fmus].concat(),
        vec!["verify", "--stop", "0.2", "--out", &verify],
        vec!["export-ssp", "bump-disturbance-fuzzy", "--out", &ssp],
    ];
    for args in commands {
        let full = fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let (code, stderr) = with_stdout(&args, full.into(), &tmp);
        assert_eq!(code, Some(1), "{args:?}: {stderr}");
        assert_eq!(
            stderr, "cosim-runner: standard output: No space left on device (os error 28)\n",
            "{args:?}"
        );
    }
    // The run's files were complete before its summary could not be printed; the matrix is
    // not published, and nothing is left in TMPDIR.
    assert!(Path::new(&run).join("report.html").is_file());
    assert!(!Path::new(&verify).exists());
    let left: Vec<_> = fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert!(
        !left
            .iter()
            .any(|n| n.to_string_lossy().starts_with(".cosim-runner-verify-")),
        "{left:?}"
    );
    assert_eq!(fs::read_dir(&tmp).unwrap().count(), 0, "left in TMPDIR");
}

#[test]
fn verify_into_a_closed_pipe_stops_quietly_and_leaves_nothing() {
    // The reader is gone before the first scenario's line: the matrix stops there (141, as
    // SIGPIPE would), with no staging folder beside --out and nothing in TMPDIR (killed by
    // SIGPIPE, the runner left both).
    let dir = tempfile::tempdir().unwrap();
    let tmp = dir.path().join("tmp");
    fs::create_dir(&tmp).unwrap();
    let out = dir.path().join("verify");
    let mut child = Command::new(env!("CARGO_BIN_EXE_cosim-runner"))
        .args(["verify", "--stop", "0.2", "--out"])
        .arg(&out)
        .current_dir(repository())
        .env("TMPDIR", &tmp)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the binary runs");
    drop(child.stdout.take());
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(141), "{stderr}");
    assert_eq!(stderr, "");
    let left: Vec<_> = fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert_eq!(left, [std::ffi::OsString::from("tmp")]);
    assert_eq!(fs::read_dir(&tmp).unwrap().count(), 0, "left in TMPDIR");
}

#[test]
fn a_sweep_or_a_matrix_into_a_folder_it_cannot_write_is_refused_before_it_runs() {
    // Before, both ran everything first (a 1000 s run here, the whole matrix) and failed at
    // the end.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a-file");
    fs::write(&file, "").unwrap();
    let below = file.join("out");
    for (out, reason) in [
        (&file, "File exists (os error 17)"),
        (&below, "Not a directory (os error 20)"),
    ] {
        let out = out.to_str().unwrap();
        for (args, code) in [
            (vec!["sweep", "--stop", "1000", "--out", out], 2),
            (vec!["verify", "--out", out], 1),
        ] {
            let started = std::time::Instant::now();
            let output = Command::new(env!("CARGO_BIN_EXE_cosim-runner"))
                .args(&args)
                .current_dir(repository())
                .output()
                .expect("the binary runs");
            let stderr = String::from_utf8_lossy(&output.stderr);
            assert_eq!(output.status.code(), Some(code), "{args:?}: {stderr}");
            assert_eq!(
                stderr,
                format!("cosim-runner: cannot write {out}: {reason}\n"),
                "{args:?}"
            );
            assert!(started.elapsed().as_secs() < 10, "{args:?} ran first");
        }
    }
    assert_eq!(
        fs::read_dir(dir.path()).unwrap().count(),
        1,
        "only the file"
    );
}
