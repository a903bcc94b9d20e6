//! Whole-state verification: `vibration_decay` on the built-in matrix, the long runs, the
//! sampled-data stability analysis against the FMU loop and against the measured growth, and
//! the tip-rate law's guarantees (docs/verification.md, sections 'vibration_decay' and
//! 'Sampled-data stability'; docs/model.md, section 'Tip-rate law').

// Test code: an unwrap that fails is the test failing (clippy.toml allows it in #[test]
// functions; this covers the helpers).
#![allow(clippy::unwrap_used)]

mod common;

use cosim_runner::master::{self, RunOptions, RunOutput};
use cosim_runner::scenario::{builtin, ParameterValue, Scenario};
use cosim_runner::stability::setup::native_setup;
use cosim_runner::stability::{analyse, Loop};
use cosim_runner::verify::Verification;
use flexlink_model::ArmState;
use tsmc_control::robust::UncertaintyBox;

use common::{cosim_runner, dist};

fn with_fmus(mut s: Scenario) -> Scenario {
    s.plant.fmu = Some(dist("FlexibleLink.fmu"));
    s.controller.fmu = Some(dist("FuzzyTSMC.fmu"));
    s
}

fn run(s: &Scenario) -> RunOutput {
    master::run_with(
        &with_fmus(s.clone()),
        RunOptions { record_rows: false },
        &mut |_, _| {},
    )
    .unwrap_or_else(|e| panic!("{}: {e}", s.name))
}

fn figure(v: &Verification, check: &str, name: &str) -> f64 {
    v.check(check)
        .unwrap_or_else(|| panic!("no check {check}"))
        .figures
        .get(name)
        .copied()
        .unwrap_or(f64::NAN)
}

fn assert_as_expected(s: &Scenario, output: &RunOutput) {
    for check in &output.verification.checks {
        assert_eq!(
            check.held,
            check.expected_to_hold,
            "{}: {} {} (expected to {}): {:?}",
            s.name,
            check.name,
            if check.held { "held" } else { "failed" },
            if check.expected_to_hold {
                "hold"
            } else {
                "fail"
            },
            check.figures
        );
    }
}

fn scenario(name: &str) -> Scenario {
    builtin::find(name).unwrap_or_else(|| panic!("built-in scenario {name}"))
}

#[test]
fn every_ten_second_scenario_keeps_its_verdicts_with_vibration_decay() {
    let short: Vec<Scenario> = builtin::matrix()
        .into_iter()
        .filter(|s| s.stop <= 10.0)
        .collect();
    assert!(short.len() >= 30);
    for s in &short {
        let output = run(s);
        assert!(output.verification.check("vibration_decay").is_some());
        assert_as_expected(s, &output);
    }
}

/// Each long run is its own test so that the harness runs them on both cores.
fn long_run_as_expected(name: &str) -> RunOutput {
    let s = scenario(name);
    assert_eq!(s.stop, builtin::LONG_HORIZON);
    let output = run(&s);
    assert_as_expected(&s, &output);
    output
}

#[test]
fn long_collocated_run_fails_vibration_decay_from_the_elastic_instability() {
    let output = long_run_as_expected("bump-disturbance-fuzzy-600s");
    let v = &output.verification;
    assert!(!v.check("vibration_decay").unwrap().held);
    let onset = figure(v, "vibration_decay", "onset_time");
    assert!((5.0..20.0).contains(&onset), "onset {onset}");
}

#[test]
fn long_collocated_run_at_1_khz_chatters_without_vibration_growth() {
    long_run_as_expected("sampling-h1e-3-600s");
}

#[test]
fn long_paper_law_runs_as_expected() {
    long_run_as_expected("paper-bump-600s");
    long_run_as_expected("paper-bump-h1e-3-600s");
}

#[test]
fn long_nominal_loaded_collocated_run_as_expected() {
    long_run_as_expected("uncertainty-nominal-loaded-600s");
}

fn tip_rate_long(name: &str) {
    let output = long_run_as_expected(name);
    let v = &output.verification;
    assert!(v.unexpected_failures().is_empty(), "{name}");
    assert_eq!(figure(v, "lyapunov_decrease", "increases"), 0.0, "{name}");
}

#[test]
fn tip_rate_law_holds_every_check_for_600_s_at_1e_4() {
    tip_rate_long("tip-rate-bump-disturbance-fuzzy-600s");
}

#[test]
fn tip_rate_law_holds_every_check_for_600_s_at_1e_3() {
    tip_rate_long("tip-rate-bump-disturbance-fuzzy-h1e-3-600s");
}

#[test]
fn tip_rate_law_holds_on_the_loaded_plant_for_600_s() {
    tip_rate_long("tip-rate-uncertainty-plant-loaded-600s");
    let output = run(&scenario("tip-rate-uncertainty-plant-loaded-600s"));
    let e = output.verification.figures["max_abs_e_after_settle"];
    assert!(e <= 5e-5, "max |e| after 1 s = {e}");
}

#[test]
fn tip_rate_law_holds_with_the_loaded_nominal_for_600_s() {
    tip_rate_long("tip-rate-uncertainty-nominal-loaded-600s");
}

#[test]
fn tip_rate_default_scenario_tracks_and_damps_the_tip() {
    let output = run(&scenario("tip-rate-bump-disturbance-fuzzy"));
    let v = &output.verification;
    assert!(
        v.checks.iter().all(|c| c.held),
        "{:?}",
        v.unexpected_failures()
    );
    let e = v.figures["max_abs_e_after_settle"];
    let w = v.figures["max_abs_w_tip_after_settle"];
    assert!(e <= 1e-5, "max |e| after 1 s = {e}");
    assert!(w <= 3e-6, "max |w_tip| after 1 s = {w}");
    // Decaying: the last window holds far less elastic energy than the largest after 1 s.
    let last = figure(v, "vibration_decay", "final_window_max_energy");
    let largest = figure(v, "vibration_decay", "max_elastic_energy_after_settle");
    assert!(last < 1e-6 * largest, "last {last}, largest {largest}");
}

fn default_scenario_file(dir: &std::path::Path, stop: f64, beta_s: f64) -> std::path::PathBuf {
    let mut s = with_fmus(scenario(builtin::DEFAULT_SCENARIO));
    s.stop = stop;
    s.output_interval = Some(0.1);
    s.plant
        .parameters
        .insert("beta_s".into(), ParameterValue::Number(beta_s));
    let file = dir.join(format!("default-{stop}-{beta_s}.json"));
    std::fs::write(&file, serde_json::to_string(&s).unwrap()).unwrap();
    file
}

fn stability_json(file: &std::path::Path) -> serde_json::Value {
    let (stdout, stderr, _) =
        cosim_runner(&["stability", "--config", file.to_str().unwrap(), "--json"]);
    serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("{e}: {stdout} {stderr}"))
}

fn vibration_rate(out: &std::path::Path) -> (bool, f64) {
    let text = std::fs::read_to_string(out.join("verification.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let check = v["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "vibration_decay")
        .unwrap()
        .clone();
    (
        check["held"].as_bool().unwrap(),
        check["figures"]["growth_rate_per_s"]
            .as_f64()
            .unwrap_or(f64::NAN),
    )
}

/// `cosim-runner run --config F` of the default scenario for 600 s with `beta_s`, rows every
/// 0.1 s: `(F, the output folder, stderr, exit code)`.
fn run_default_from_a_file(
    dir: &std::path::Path,
    beta_s: f64,
) -> (std::path::PathBuf, std::path::PathBuf, String, Option<i32>) {
    let file = default_scenario_file(dir, 600.0, beta_s);
    let out = dir.join("out");
    let (_, stderr, code) = cosim_runner(&[
        "run",
        "--config",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    (file, out, stderr, code)
}

#[test]
fn cli_600_s_default_run_fails_and_its_rate_matches_the_stability_analysis() {
    let dir = tempfile::tempdir().unwrap();
    let (file, out, stderr, code) = run_default_from_a_file(dir.path(), 0.0);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("vibration_decay"), "{stderr}");
    let (held, measured) = vibration_rate(&out);
    assert!(!held);
    let predicted = stability_json(&file);
    assert_eq!(predicted["stable"], false);
    let rate = predicted["growth_rate_per_s"].as_f64().unwrap();
    assert!(
        (measured - rate).abs() <= 0.2 * rate.abs(),
        "measured {measured} /s, predicted {rate} /s"
    );
    // A 600 s run with rows every 0.1 s stays small.
    let size = std::fs::metadata(out.join("results.csv")).unwrap().len();
    assert!(size < 5_000_000, "results.csv is {size} bytes");
}

#[test]
fn cli_600_s_default_run_with_damping_holds_and_is_stable() {
    let dir = tempfile::tempdir().unwrap();
    let (file, out, stderr, code) = run_default_from_a_file(dir.path(), 1e-3);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(vibration_rate(&out).0);
    assert_eq!(stability_json(&file)["stable"], true);
}

#[test]
fn another_unstable_setting_agrees_with_the_stability_analysis() {
    // The collocated law at twice the default step: the elastic mode grows about twice as fast.
    let mut s = scenario(builtin::DEFAULT_SCENARIO);
    s.step = 2e-4;
    s.stop = 300.0;
    let predicted = analyse(&native_setup(&s).unwrap(), s.step).unwrap();
    assert!(!predicted.stable);
    let output = run(&s);
    let v = &output.verification;
    assert!(!v.check("vibration_decay").unwrap().held);
    let measured = figure(v, "vibration_decay", "growth_rate_per_s");
    let rate = predicted.growth_rate_per_s;
    assert!(
        (measured - rate).abs() <= 0.2 * rate,
        "measured {measured} /s, predicted {rate} /s"
    );
}

#[test]
fn the_one_step_map_equals_the_fmu_loop_step() {
    for name in [
        "bump-disturbance-fuzzy",
        "tip-rate-bump-disturbance-fuzzy",
        "unmodelled-n2",
    ] {
        for h in [1e-4, 1e-3] {
            let mut s = scenario(name);
            s.step = h;
            s.stop = 2.0 * h;
            s.output_interval = None;
            s.record = vec![
                "plant.q_dot[1]".into(),
                "plant.q_dot[2]".into(),
                "controller.p".into(),
                "controller.p_fuzzy".into(),
            ];
            let rows =
                master::run_with(&with_fmus(s.clone()), RunOptions::default(), &mut |_, _| {})
                    .unwrap();
            let column = |name: &str| rows.columns.iter().position(|c| c == name).unwrap();
            let setup = native_setup(&s).unwrap();
            let mut native = Loop::new(&setup, false).unwrap();
            let mut x = native.start(
                0.0,
                ArmState {
                    theta: setup.theta_start,
                    ..ArmState::default()
                },
            );
            for k in 0..2 {
                x = native.one_step(k as f64 * h, h, &x).unwrap();
                let row = &rows.rows[k + 1];
                let pairs = [
                    ("plant.theta", x.arm.theta),
                    ("plant.theta_dot", x.arm.theta_dot),
                    ("plant.q[1]", x.arm.q[0]),
                    ("plant.q[2]", x.arm.q[1]),
                    ("plant.q_dot[1]", x.arm.q_dot[0]),
                    ("plant.q_dot[2]", x.arm.q_dot[1]),
                    ("controller.u", x.outputs.u),
                    ("controller.p", x.outputs.p),
                    ("controller.p_fuzzy", x.outputs.p_scheduled),
                ];
                for (name, value) in pairs {
                    assert_eq!(
                        row[column(name)].to_bits(),
                        value.to_bits(),
                        "{} h = {h}, step {k}: {name}",
                        s.name
                    );
                }
            }
        }
    }
}

#[test]
fn tip_rate_law_is_stable_with_a_margin_at_every_corner_of_the_box() {
    let base = scenario("tip-rate-bump-disturbance-fuzzy");
    let setup = native_setup(&base).unwrap();
    let uncertainty = UncertaintyBox::default();
    for h in [1e-4, 1e-3] {
        for corner in 0..UncertaintyBox::CORNERS {
            let mut variant = setup;
            variant.arm = uncertainty.corner(&setup.controller.nominal, corner);
            let result = analyse(&variant, h).unwrap();
            assert!(
                result.stable && result.growth_rate_per_s < -5.0,
                "corner {corner} at h = {h}: growth rate {} /s",
                result.growth_rate_per_s
            );
        }
    }
}

#[test]
fn collocated_law_is_unstable_at_the_default_step_and_stable_with_damping() {
    let s = scenario(builtin::DEFAULT_SCENARIO);
    let mut setup = native_setup(&s).unwrap();
    let undamped = analyse(&setup, 1e-4).unwrap();
    assert!(!undamped.stable);
    assert!((0.02..0.03).contains(&undamped.growth_rate_per_s));
    setup.arm.beta_s = 1e-3;
    assert!(analyse(&setup, 1e-4).unwrap().stable);
}

/// CI's sample of the robustness certificate (`make monte-carlo` runs 1000 plants for 60 s):
/// 40 plants of the uncertainty box for 20 s at both steps, every check held by each.
#[test]
fn monte_carlo_sample_of_the_box_holds_every_check_at_both_steps() {
    use cosim_runner::sweep::{run_sweep, VariationSet};
    let set = VariationSet::MonteCarlo {
        runs: 40,
        seed: 1,
        payload: [0.0, 0.1 * 0.7597 * 0.22],
        length: [0.198, 0.242],
        d0: [1e-3, 1e-3],
        stiffness: [2.152, 3.228],
        damping: [0.0, 1e-3],
    };
    for h in [1e-4, 1e-3] {
        let mut base = with_fmus(scenario("tip-rate-bump-disturbance-fuzzy"));
        base.stop = 20.0;
        base.step = h;
        let outcome = run_sweep(&base, &set.variations(), 2, &|| {}).unwrap();
        assert_eq!(outcome.rows.len(), 40);
        for row in &outcome.rows {
            assert!(
                row.error.is_none() && row.checks_held == row.checks_total,
                "h = {h}: {row:?}"
            );
        }
    }
}

#[test]
fn stability_json_has_its_keys_and_the_sweep_writes_a_stability_map() {
    let (stdout, stderr, code) =
        cosim_runner(&["stability", "tip-rate-bump-disturbance-fuzzy", "--json"]);
    assert_eq!(code, Some(0), "{stderr}");
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    for key in [
        "spectral_radius",
        "growth_rate_per_s",
        "stable",
        "margin",
        "modes",
    ] {
        assert!(json.get(key).is_some(), "{key} missing: {stdout}");
    }
    assert_eq!(json["stable"], true);
    let (_, stderr, code) = cosim_runner(&["stability", "--json"]);
    assert_eq!(code, Some(1), "an unstable loop exits 1: {stderr}");
    assert!(stderr.contains("unstable"), "{stderr}");
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("map.svg");
    let (stdout, stderr, code) = cosim_runner(&[
        "stability",
        "--sweep-steps",
        "5e-5,1e-3,4",
        "--payloads",
        "0,0.0167",
        "--svg",
        svg.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    let rows: serde_json::Value = serde_json::from_str(
        stdout
            .lines()
            .take_while(|l| !l.starts_with("stability map"))
            .collect::<Vec<_>>()
            .join("\n")
            .as_str(),
    )
    .unwrap();
    assert_eq!(rows.as_array().unwrap().len(), 8);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.starts_with("<svg") && text.contains("m_p = 0.0167 kg"),
        "{}",
        &text[..200.min(text.len())]
    );
}

/// The native setup knows every parameter both FMUs declare, and each one's start value leaves
/// the setup at the libraries' defaults: the map in `stability::setup` and the FMUs' variable
/// tables cannot drift apart unnoticed.
#[test]
fn the_native_setup_takes_every_fmu_parameter_at_its_start_value() {
    use cosim_runner::import::{Causality, Fmu, VariableKind};
    let defaults = native_setup(&Scenario::new("defaults")).unwrap();
    for (side, file) in [
        ("plant", "FlexibleLink.fmu"),
        ("controller", "FuzzyTSMC.fmu"),
    ] {
        let fmu = Fmu::open(dist(file)).unwrap();
        let mut count = 0;
        for v in &fmu.model_description().model_variables {
            if v.causality != Causality::Parameter {
                continue;
            }
            let value = match &v.kind {
                VariableKind::Real { start: Some(x), .. } => ParameterValue::Number(*x),
                VariableKind::Integer { start: Some(i), .. } => {
                    ParameterValue::Number(f64::from(*i))
                }
                VariableKind::Boolean { start: Some(b), .. } => ParameterValue::Bool(*b),
                other => panic!("{side}.{}: no start value to test: {other:?}", v.name),
            };
            let mut s = Scenario::new("one parameter");
            let parameters = match side {
                "plant" => &mut s.plant.parameters,
                _ => &mut s.controller.parameters,
            };
            parameters.insert(v.name.clone(), value);
            let setup = native_setup(&s).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(setup, defaults, "{side}.{} at its start value", v.name);
            count += 1;
        }
        assert!(count > 10, "{side}: {count} parameters");
    }
}
