//! General systems (any FMUs, any wiring) on FMUs built here from C (`tests/fixtures/`): a
//! Dahlquist FMU alone and in two-FMU loops (Gauss-Seidel and Jacobi, Real, Integer and Boolean
//! connections) against the same recurrence computed here, the wiring errors named before
//! anything runs, the derived step order and its cycles, and a PD controller FMU against
//! `FlexibleLink.fmu` with the plant-side checks judged and the Lyapunov checks not applicable.

// Test code: an unwrap that fails is the test failing (clippy.toml allows it in #[test]
// functions; this covers the helpers).
#![allow(clippy::unwrap_used)]

mod common;
mod fixture_fmus;

use std::fs;
use std::path::{Path, PathBuf};

use cosim_runner::scenario::Coupling;
use cosim_runner::scenario::ParameterValue;
use cosim_runner::system::{run_system, InstanceSpec, System};

fn instance(name: &str, fmu: &Path, parameters: &[(&str, f64)]) -> InstanceSpec {
    InstanceSpec {
        name: name.to_string(),
        fmu: fmu.to_path_buf(),
        parameters: parameters
            .iter()
            .map(|(n, v)| (n.to_string(), ParameterValue::Number(*v)))
            .collect(),
    }
}

fn system(instances: Vec<InstanceSpec>, connections: &[[&str; 2]]) -> System {
    let text = r#"{"name": "test", "instances": [{"name": "x", "fmu": "x.fmu"}]}"#;
    let mut s = System::from_json(text, Path::new("test.json")).unwrap();
    s.instances = instances;
    s.connections = connections
        .iter()
        .map(|[a, b]| [a.to_string(), b.to_string()])
        .collect();
    s.stop = 2.0;
    s.step = 0.1;
    s
}

fn column(columns: &[String], name: &str) -> usize {
    columns
        .iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no column {name} in {columns:?}"))
}

/// The fixture's step: `x + h (-k (1 + g) x + u)`, unchanged while `hold`.
fn euler(x: f64, u: f64, k: f64, g: i32, hold: bool, h: f64) -> f64 {
    if hold {
        x
    } else {
        let k = k * (1.0 + f64::from(g));
        x + h * (-k * x + u)
    }
}

#[test]
fn one_dahlquist_fmu_runs_alone_and_matches_the_recurrence() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = fixture_fmus::dahlquist(dir.path());
    let s = system(vec![instance("d", &fmu, &[("k", 0.5)])], &[]);
    let out = run_system(&s).unwrap();
    assert_eq!(out.steps, 20);
    assert_eq!(out.rows.len(), 21);
    assert!(out.verification.is_none());
    let (x, steps, positive) = (
        column(&out.columns, "d.x"),
        column(&out.columns, "d.steps"),
        column(&out.columns, "d.positive"),
    );
    let mut expected = 1.0_f64;
    for (k, row) in out.rows.iter().enumerate() {
        assert_eq!(row[0], k as f64 * 0.1, "time at row {k}");
        assert_eq!(row[x].to_bits(), expected.to_bits(), "x at row {k}");
        assert_eq!(row[steps], k as f64);
        assert_eq!(row[positive], 1.0);
        // The unconnected input u keeps its start value 0.
        expected = euler(expected, 0.0, 0.5, 0, false, 0.1);
    }
}

/// Two Dahlquist FMUs feeding each other's `u`; `b.steps` drives `a.gain_index` (Integer)
/// and `a.positive` drives `b.hold` (Boolean).
fn loop_system(fmu: &Path, coupling: Coupling) -> System {
    let mut s = system(
        vec![
            instance("a", fmu, &[("k", 0.5)]),
            instance("b", fmu, &[("k", 2.0), ("x0", -1.0)]),
        ],
        &[
            ["a.x", "b.u"],
            ["b.x", "a.u"],
            ["b.steps", "a.gain_index"],
            ["a.positive", "b.hold"],
        ],
    );
    s.coupling = coupling;
    s
}

#[test]
fn a_two_fmu_loop_matches_gauss_seidel_and_jacobi_by_hand() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = fixture_fmus::dahlquist(dir.path());
    for coupling in [Coupling::GaussSeidel, Coupling::Jacobi] {
        let out = run_system(&loop_system(&fmu, coupling)).unwrap();
        assert_eq!(
            out.order,
            ["a", "b"],
            "no feedthrough: the instances' order"
        );
        let (ax, bx) = (column(&out.columns, "a.x"), column(&out.columns, "b.x"));
        let (mut a, mut b) = (1.0_f64, -1.0_f64);
        // Initialization passes a's outputs, then b's: b.hold = (a.x > 0), a.gain_index = 0.
        let (mut b_steps, mut a_positive) = (0, a > 0.0);
        let (h, mut a_u, mut b_u) = (0.1, b, a);
        for (k, row) in out.rows.iter().enumerate() {
            assert_eq!(row[ax].to_bits(), a.to_bits(), "{coupling}: a.x at row {k}");
            assert_eq!(row[bx].to_bits(), b.to_bits(), "{coupling}: b.x at row {k}");
            let gain = b_steps;
            match coupling {
                Coupling::GaussSeidel => {
                    a = euler(a, a_u, 0.5, gain, false, h);
                    a_positive = a > 0.0;
                    b_u = a;
                    b = euler(b, b_u, 2.0, 0, a_positive, h);
                    b_steps += 1;
                    a_u = b;
                }
                Coupling::Jacobi => {
                    let hold = a_positive;
                    let (a_next, b_next) = (
                        euler(a, a_u, 0.5, gain, false, h),
                        euler(b, b_u, 2.0, 0, hold, h),
                    );
                    (a, b) = (a_next, b_next);
                    a_positive = a > 0.0;
                    b_steps += 1;
                    (a_u, b_u) = (b, a);
                }
            }
        }
        let last = out.rows.last().unwrap();
        assert_eq!(last[column(&out.columns, "b.steps")], 20.0);
    }
}

fn error(s: &System) -> String {
    run_system(s).map(|_| ()).unwrap_err().to_string()
}

#[test]
fn wiring_errors_name_the_culprit_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = fixture_fmus::dahlquist(dir.path());
    let two = || vec![instance("a", &fmu, &[]), instance("b", &fmu, &[])];
    let e = error(&system(two(), &[["a.x", "b.gain_index"]]));
    assert!(
        e.contains("connection a.x -> b.gain_index: a.x is Real but b.gain_index is Integer"),
        "{e}"
    );
    let e = error(&system(two(), &[["a.u", "b.u"]]));
    assert!(
        e.contains("instance \"a\": variable \"u\" (connection a.u -> b.u): has causality input"),
        "{e}"
    );
    let e = error(&system(two(), &[["a.x", "b.nope"]]));
    assert!(
        e.contains("variable \"nope\"") && e.contains("model \"Dahlquist\" has no such variable"),
        "{e}"
    );
    let e = error(&system(two(), &[["c.x", "b.u"]]));
    assert!(
        e.contains("connection c.x -> b.u: \"c\" is not an instance"),
        "{e}"
    );
    let e = error(&system(two(), &[["a.x", "b.u"], ["b.x", "b.u"]]));
    assert!(e.contains("b.u is already connected"), "{e}");
    let e = error(&system(two(), &[["ax", "b.u"]]));
    assert!(e.contains("\"ax\" is not \"instance.variable\""), "{e}");
    let mut bad = system(vec![instance("a", &fmu, &[("hold", 2.0)])], &[]);
    let e = error(&bad);
    assert!(
        e.contains("variable \"hold\" (parameter): is Boolean, 2 is not true or false"),
        "{e}"
    );
    bad.instances[0].parameters.clear();
    bad.record = vec!["a.k".into(), "a.missing".into()];
    assert!(error(&bad).contains("variable \"missing\" (recorded variable)"));
}

#[test]
fn feedthrough_sets_the_order_and_a_cycle_without_an_order_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let pd = fixture_fmus::pd(dir.path());
    let dahlquist = fixture_fmus::dahlquist(dir.path());
    // d.x feeds the PD's theta, which u depends on directly: d before the PD even when the
    // PD is listed first.
    let s = system(
        vec![instance("pd", &pd, &[]), instance("d", &dahlquist, &[])],
        &[["d.x", "pd.theta"], ["pd.u", "d.u"]],
    );
    assert_eq!(run_system(&s).unwrap().order, ["d", "pd"]);
    let mut cycle = system(
        vec![instance("p1", &pd, &[]), instance("p2", &pd, &[])],
        &[["p1.u", "p2.theta"], ["p2.u", "p1.theta"]],
    );
    let e = error(&cycle);
    assert!(
        e.contains("cycle of direct feedthrough (p1 -> p2 -> p1)")
            || e.contains("(p2 -> p1 -> p2)"),
        "{e}"
    );
    cycle.order = Some(vec!["p2".into(), "p1".into()]);
    assert_eq!(run_system(&cycle).unwrap().order, ["p2", "p1"]);
    cycle.order = None;
    cycle.coupling = Coupling::Jacobi;
    // Jacobi needs no order: the initial exchange follows the instances.
    assert_eq!(run_system(&cycle).unwrap().order, ["p1", "p2"]);
}

/// A system file of the PD controller against `FlexibleLink.fmu`.
fn pd_against_plant(dir: &Path, bounds: &str) -> PathBuf {
    let pd = fixture_fmus::pd(dir);
    let plant = common::dist("FlexibleLink.fmu");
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
  "bounds": {bounds}
}}"#,
        pd.display(),
        plant.display()
    );
    let file = dir.join("pd.json");
    fs::write(&file, text).unwrap();
    file
}

#[test]
fn a_pd_controller_against_the_plant_is_judged_by_the_checks_that_apply() {
    let dir = tempfile::tempdir().unwrap();
    let file = pd_against_plant(
        dir.path(),
        r#"{ "torque": 1, "deflection": 0.01, "tracking": 0.01 }"#,
    );
    let out = dir.path().join("out");
    let (stdout, stderr, code) = common::run_config(&file, &out);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    assert!(stdout.contains("step order arm, pd"), "{stdout}");
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("verification.json")).unwrap()).unwrap();
    let check = |name: &str| {
        json["checks"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == name)
            .unwrap_or_else(|| panic!("no check {name}"))
            .clone()
    };
    for name in [
        "lyapunov_decrease",
        "finite_time_rate",
        "reaching_time",
        "sliding_time",
        "s_consistency",
    ] {
        let c = check(name);
        assert_eq!(c["applicable"], false, "{name}: {c}");
        assert!(
            c["description"]
                .as_str()
                .unwrap()
                .contains("controller.m_hat"),
            "{c}"
        );
        assert!(
            stdout.contains(&format!("{name}: not applicable")),
            "{stdout}"
        );
    }
    for name in [
        "tracking_bounded",
        "vibration_decay",
        "torque_bounded",
        "deflection_bounded",
    ] {
        let c = check(name);
        assert_eq!(c["applicable"], true, "{name}: {c}");
        assert_eq!(c["held"], true, "{name}: {c}");
    }
    assert_eq!(json["summary"]["not_applicable"], 5);
    assert_eq!(json["summary"]["failed"], 0);
    let max_u = check("torque_bounded")["figures"]["max_abs_u"]
        .as_f64()
        .unwrap();
    // The PD torque at t = 0: kp (0.2 - 0.01) with theta(0) = 0.01 rad.
    assert!((max_u - 2.0 * 0.19).abs() < 1e-9, "{max_u}");
    let html = fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("not applicable"));
    let csv = fs::read_to_string(out.join("results.csv")).unwrap();
    assert!(csv.starts_with("time,"), "{}", &csv[..80]);
    assert!(csv.lines().next().unwrap().contains("pd.u"));
    assert_eq!(csv.lines().count(), 1 + 4001);

    // A torque bound the PD breaks: the applicable check fails, the exit code says so, and the
    // not-applicable Lyapunov checks are not counted.
    let file = pd_against_plant(dir.path(), r#"{ "torque": 0.1, "tracking": 0.01 }"#);
    let (stdout, stderr, code) = common::run_config(&file, &out);
    assert_eq!(code, Some(1), "{stdout}\n{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("1 applicable checks expected to hold failed: torque_bounded"),
        "{stderr}"
    );
    assert!(
        stdout.contains("deflection_bounded: not applicable"),
        "{stdout}"
    );
}
