//! How much the default closed loop's `theta` and `w_tip` at 10 s move with the plant's RK6
//! substep, against a reference with 30 substeps per 1e-4 s, at communication steps of 5e-4 s
//! and 1e-3 s (the errors are relative to each signal's largest magnitude over the run, as in
//! `make bench`'s work-precision). At 1e-3 s the sampled loop chatters and amplifies any
//! difference, so no substep gets close to 1e-9 there. Also the energy drift of each substep on
//! the free arm (N = 1, `theta_dot(0) = 0.1 rad/s`, `q_1(0) = 1e-4 m`, 10 s, sampled every
//! 1e-3 s), the criterion of `IntegratorSettings::for_modes`.
//!
//! Run: `cargo run --release -p cosim-runner --example substep_sensitivity`.

use cosim_runner::native::{run_native, NativeSetup};
use flexlink_model::integrator::{advance, IntegratorSettings, Method};
use flexlink_model::{ArmModel, ArmState};

const SUBSTEPS: [f64; 4] = [1e-4, 1.25e-4, 1e-3 / 6.0, 2e-4];

fn rk6(max_substep: f64) -> IntegratorSettings {
    IntegratorSettings {
        method: Method::Rk6,
        max_substep,
    }
}

/// Largest `|E(t) - E(0)| / E(0)` of the free arm over 10 s in steps of 1e-3 s.
fn energy_drift(arm: &ArmModel, max_substep: f64) -> f64 {
    let h = 1e-3;
    let mut state = ArmState {
        theta_dot: 0.1,
        ..ArmState::default()
    };
    state.q[0] = 1e-4;
    let e0 = arm.energy(&state);
    let mut drift: f64 = 0.0;
    for k in 0..10_000 {
        advance(
            arm,
            &mut state,
            k as f64 * h,
            h,
            &|_| 0.0,
            &rk6(max_substep),
        );
        drift = drift.max(((arm.energy(&state) - e0) / e0).abs());
    }
    drift
}

/// `(theta(10 s), w_tip(10 s), max |theta|, max |w_tip|)` of the default scenario.
fn run(max_substep: f64, h: f64) -> [f64; 4] {
    let setup = NativeSetup {
        integrator: rk6(max_substep),
        ..NativeSetup::default()
    };
    let arm = ArmModel::new(&setup.arm).expect("the default arm is valid");
    let steps = (10.0 / h).round() as u64;
    let mut figures = [0.0_f64; 4];
    run_native(&setup, h, steps, |k, x, _| {
        let w_tip = arm.tip_deflection(&x.q);
        figures[2] = figures[2].max(x.theta.abs());
        figures[3] = figures[3].max(w_tip.abs());
        if k == steps {
            figures[0] = x.theta;
            figures[1] = w_tip;
        }
    })
    .expect("the default scenario is valid");
    figures
}

fn main() {
    let arm = ArmModel::new(&NativeSetup::default().arm).expect("the default arm is valid");
    println!("max_substep (s)  energy drift");
    for max_substep in SUBSTEPS {
        println!(
            "{max_substep:<16.3e} {:.2e}",
            energy_drift(&arm, max_substep)
        );
    }
    println!("h (s)    max_substep (s)  theta error  w_tip error");
    for h in [5e-4, 1e-3] {
        let [theta, w_tip, theta_range, w_tip_range] = run(1e-4 / 30.0, h);
        for max_substep in SUBSTEPS {
            let [t, w, _, _] = run(max_substep, h);
            println!(
                "{h:<8.0e} {max_substep:<16.3e} {:<12.2e} {:.2e}",
                (t - theta).abs() / theta_range,
                (w - w_tip).abs() / w_tip_range
            );
        }
    }
}
