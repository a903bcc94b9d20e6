//! Work-precision of the fixed-step integrators on the free arm (docs/model.md, section 'Plant'):
//! maximum relative energy drift over 10 s, right-hand-side evaluations per simulated
//! second and wall time per simulated millisecond (minimum of repeated runs, so that a
//! loaded machine disturbs it less). The figures behind `IntegratorSettings::default`.
//!
//! Run: `cargo run --release -p flexlink-model --example work_precision`.

use std::hint::black_box;
use std::time::Instant;

use flexlink_model::integrator::{advance, IntegratorSettings, Method};
use flexlink_model::{ArmModel, ArmParameters, ArmState};

/// Default communication step of the co-simulation (docs/verification.md, section
/// 'Sampling effects').
const COMMUNICATION_STEP: f64 = 1e-4;
const DURATION: f64 = 10.0;
/// Communication steps per timing run (0.1 s simulated) and runs per figure.
const TIMING_STEPS: u64 = 1000;
const TIMING_RUNS: usize = 20;

/// Free motion exercising the flexible modes: `theta_dot(0) = 0.1 rad/s`, `q_1(0) = 1e-4 m`.
fn initial_state() -> ArmState {
    let mut state = ArmState {
        theta_dot: 0.1,
        ..ArmState::default()
    };
    state.q[0] = 1e-4;
    state
}

fn main() {
    let candidates = [
        (Method::Rk4, 1e-4),
        (Method::Rk4, 5e-5),
        (Method::Rk4, 2.5e-5),
        (Method::Rk4, 1.25e-5),
        (Method::Rk4, 1e-5),
        (Method::Rk6, 1e-4),
        (Method::Rk6, 5e-5),
        (Method::Rk6, 1e-4 / 3.0),
        (Method::Rk6, 2.5e-5),
    ];
    println!("method max_substep  N  max|dE/E0|  rhs/s_sim  us/ms_sim  ns/rhs");
    for (method, max_substep) in candidates {
        let settings = IntegratorSettings {
            method,
            max_substep,
        };
        for n_modes in 1..=4 {
            let params = ArmParameters {
                n_modes,
                ..ArmParameters::default()
            };
            let Ok(model) = ArmModel::new(&params) else {
                eprintln!("invalid parameters for N = {n_modes}");
                return;
            };
            let mut state = initial_state();
            let e0 = model.energy(&state);
            let steps = (DURATION / COMMUNICATION_STEP).round() as u64;
            let mut evaluations = 0;
            let mut drift: f64 = 0.0;
            for k in 0..steps {
                let t = k as f64 * COMMUNICATION_STEP;
                evaluations += advance(
                    &model,
                    &mut state,
                    t,
                    COMMUNICATION_STEP,
                    &|_| 0.0,
                    &settings,
                );
                drift = drift.max(((model.energy(&state) - e0) / e0).abs());
            }
            let seconds = (0..TIMING_RUNS)
                .map(|_| {
                    let mut state = initial_state();
                    let start = Instant::now();
                    for k in 0..TIMING_STEPS {
                        let t = k as f64 * COMMUNICATION_STEP;
                        advance(
                            &model,
                            &mut state,
                            t,
                            COMMUNICATION_STEP,
                            &|_| 0.0,
                            &settings,
                        );
                    }
                    black_box(&state);
                    start.elapsed().as_secs_f64()
                })
                .fold(f64::INFINITY, f64::min);
            let simulated_ms = TIMING_STEPS as f64 * COMMUNICATION_STEP * 1e3;
            let rhs_per_second = evaluations as f64 / DURATION;
            println!(
                "{method:?} {max_substep:>9.2e} {n_modes:>3} {drift:>10.2e} {rhs_per_second:>10.0} {:>10.2} {:>7.1}",
                seconds * 1e6 / simulated_ms,
                seconds * 1e9 / (rhs_per_second * simulated_ms * 1e-3),
            );
        }
    }
}
