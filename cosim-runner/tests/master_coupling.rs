//! Jacobi coupling delays the controller by one communication step against Gauss-Seidel:
//! its `u` at `t_k+1` is computed from the plant at `t_k`.

mod common;

use cosim_runner::master::{self, RunOutput};
use cosim_runner::scenario::{builtin, Coupling, Scenario};
use flexlink_model::{ArmModel, ArmParameters};
use tsmc_control::{Controller, ControllerParameters, ExternalReference, Measurement};

use common::dist;

fn run(coupling: Coupling) -> RunOutput {
    let mut s: Scenario = builtin::find(builtin::DEFAULT_SCENARIO).expect("default");
    s.plant.fmu = Some(dist("FlexibleLink.fmu"));
    s.controller.fmu = Some(dist("FuzzyTSMC.fmu"));
    s.stop = 0.5;
    s.coupling = coupling;
    master::run(&s, &mut |_, _| {}).expect("runs")
}

fn column(output: &RunOutput, name: &str) -> usize {
    output
        .columns
        .iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("column {name} missing"))
}

/// Replays the controller natively on the recorded plant outputs, fed with the outputs of the
/// point `delay` steps earlier; returns the largest relative difference to the recorded `u`.
fn replay(output: &RunOutput, delay: usize) -> f64 {
    let arm = ArmModel::new(&ArmParameters::default()).expect("arm");
    let names = ["theta", "theta_dot", "q[1]", "q_dot[1]"];
    let idx: Vec<usize> = names
        .iter()
        .map(|n| column(output, &format!("plant.{n}")))
        .collect();
    let u = column(output, "controller.u");
    let m = |row: &[f64]| {
        let mut q = [0.0; 4];
        let mut q_dot = [0.0; 4];
        q[0] = row[idx[2]];
        q_dot[0] = row[idx[3]];
        Measurement {
            theta: row[idx[0]],
            theta_dot: row[idx[1]],
            q,
            q_dot,
            w_tip: arm.tip_deflection(&q),
        }
    };
    let h = output.rows[1][0] - output.rows[0][0];
    let external = ExternalReference::default();
    let mut c = Controller::new(ControllerParameters::default()).expect("controller");
    let first = c.initialize(0.0, &m(&output.rows[0]), &external);
    let mut worst = (first.u - output.rows[0][u]).abs() / first.u.abs();
    for k in 0..output.rows.len() - 1 {
        let fed = &output.rows[(k + 1).saturating_sub(delay)];
        let out = c.step(k as f64 * h, h, &m(fed), &external);
        let recorded = output.rows[k + 1][u];
        worst = worst.max((out.u - recorded).abs() / out.u.abs().max(recorded.abs()));
    }
    worst
}

#[test]
fn jacobi_is_gauss_seidel_with_one_step_of_delay() {
    let gs = run(Coupling::GaussSeidel);
    let jacobi = run(Coupling::Jacobi);
    assert_eq!(gs.rows.len(), jacobi.rows.len());
    let u = column(&gs, "controller.u");
    assert_eq!(gs.rows[0][u], jacobi.rows[0][u], "same initial exchange");
    assert_ne!(gs.rows[1][u], jacobi.rows[1][u], "Jacobi's u lags");
    assert!(
        replay(&gs, 0) <= 1e-12,
        "GS: u from the plant at the same point"
    );
    assert!(
        replay(&jacobi, 1) <= 1e-12,
        "Jacobi: u from the plant one step earlier"
    );
    assert!(replay(&jacobi, 0) > 1e-9, "Jacobi is not Gauss-Seidel");
}
