//! The runner over the FMUs equals a direct native closed loop over the same code
//! (`flexlink-model` + `tsmc-control`, Gauss-Seidel sampling) to 1e-12 relative.

use std::path::PathBuf;

use cosim_runner::master::{self, RunOutput};
use cosim_runner::scenario::{builtin, Scenario};
use flexlink_model::disturbance::DisturbanceProfile;
use flexlink_model::integrator::{advance, IntegratorSettings};
use flexlink_model::{ArmModel, ArmParameters, ArmState};
use tsmc_control::{Controller, ControllerParameters, ExternalReference, Measurement};

fn dist(file: &str) -> PathBuf {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../dist")
        .join(file);
    assert!(
        path.is_file(),
        "{} is missing: run `make fmus` first",
        path.display()
    );
    path
}

fn scenario(stop: f64) -> Scenario {
    let mut s = builtin::find(builtin::DEFAULT_SCENARIO).expect("the default scenario");
    s.plant.fmu = Some(dist("FlexibleLink.fmu"));
    s.controller.fmu = Some(dist("FuzzyTSMC.fmu"));
    s.stop = stop;
    s
}

fn column(output: &RunOutput, name: &str) -> usize {
    output
        .columns
        .iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("column {name} missing from {:?}", output.columns))
}

fn measurement(arm: &ArmModel, x: &ArmState) -> Measurement {
    Measurement {
        theta: x.theta,
        theta_dot: x.theta_dot,
        q: x.q,
        q_dot: x.q_dot,
        w_tip: arm.tip_deflection(&x.q),
    }
}

/// `(theta, u, s)` at every communication point of the default scenario, natively.
fn native(steps: u64, h: f64) -> Vec<[f64; 3]> {
    let arm = ArmModel::new(&ArmParameters::default()).expect("default arm");
    let settings = IntegratorSettings::default();
    let profile = DisturbanceProfile::default();
    let mut controller = Controller::new(ControllerParameters::default()).expect("default gains");
    let external = ExternalReference::default();
    let mut x = ArmState {
        theta: 0.01,
        ..ArmState::default()
    };
    let mut out = controller.initialize(0.0, &measurement(&arm, &x), &external);
    let mut points = vec![[x.theta, out.u, out.s]];
    for k in 0..steps {
        let tc = k as f64 * h;
        let held = out.u + 0.0;
        let torque = |t: f64| held + profile.torque(t);
        advance(&arm, &mut x, tc, h, &torque, &settings);
        out = controller.step(tc, h, &measurement(&arm, &x), &external);
        points.push([x.theta, out.u, out.s]);
    }
    points
}

fn relative(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / a.abs().max(b.abs())
    }
}

#[test]
fn fmi_run_equals_the_native_closed_loop() {
    let s = scenario(2.0);
    let output = master::run(&s, &mut |_, _| {}).expect("default scenario runs");
    assert_eq!(output.steps, 20_000);
    let expected = native(output.steps, s.step);
    assert_eq!(output.rows.len(), expected.len());
    let columns = [
        column(&output, "plant.theta"),
        column(&output, "controller.u"),
        column(&output, "controller.s"),
    ];
    let mut worst = 0.0_f64;
    for (k, (row, native)) in output.rows.iter().zip(&expected).enumerate() {
        assert_eq!(row[0], k as f64 * s.step, "time of point {k} is t0 + k h");
        for (name, (&c, &n)) in ["theta", "u", "s"].iter().zip(columns.iter().zip(native)) {
            let d = relative(row[c], n);
            assert!(
                d <= 1e-12,
                "{name} at t = {}: FMI {} vs native {n} (relative {d:e})",
                row[0],
                row[c]
            );
            worst = worst.max(d);
        }
    }
    eprintln!("max relative difference FMI vs native: {worst:e}");
    let u = column(&output, "controller.u");
    assert!(
        output.rows.iter().any(|r| r[u] != output.rows[0][u]),
        "u must change over the run"
    );
}
