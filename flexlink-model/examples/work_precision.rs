//! Work-precision of the fixed-step integrators on the free arm (model.md section 1):
//! relative energy drift over 10 s, right-hand-side evaluations and wall time.
//!
//! Run: `cargo run --release -p flexlink-model --example work_precision`.

use std::time::Instant;

use flexlink_model::integrator::{advance, IntegratorSettings, Method};
use flexlink_model::{ArmModel, ArmParameters, ArmState};

/// Communication step of the co-simulation (model.md section 6).
const COMMUNICATION_STEP: f64 = 1e-4;
const DURATION: f64 = 10.0;

fn main() {
    let candidates = [
        (Method::Rk4, 1e-4),
        (Method::Rk4, 5e-5),
        (Method::Rk4, 2.5e-5),
        (Method::Rk4, 1e-5),
        (Method::Rk6, 1e-4),
        (Method::Rk6, 5e-5),
        (Method::Rk6, 1e-4 / 3.0),
        (Method::Rk6, 2.5e-5),
    ];
    println!("method max_substep  N  max|dE/E0|   rhs/s_sim   us/ms_sim");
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
            let mut state = ArmState {
                theta_dot: 0.1,
                ..ArmState::default()
            };
            state.q[0] = 1e-4;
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
            // Timing without the energy monitor.
            let start = Instant::now();
            for k in 0..steps {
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
            let seconds = start.elapsed().as_secs_f64();
            std::hint::black_box(&state);
            println!(
                "{method:?} {max_substep:>9.1e} {n_modes:>3} {drift:>10.2e} {:>11.0} {:>10.2}",
                evaluations as f64 / DURATION,
                seconds * 1e6 / (DURATION * 1e3),
            );
        }
    }
}
