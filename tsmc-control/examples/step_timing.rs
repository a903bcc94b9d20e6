//! Times one `Controller::step` (collocated law, fuzzy scheduler on) and the
//! two forms of the fuzzy scheduler. Run with
//! `cargo run --release -p tsmc-control --example step_timing`.

use std::hint::black_box;
use std::time::Instant;

use tsmc_control::{
    schedule, schedule_literal, Controller, ControllerParameters, ExternalReference, Measurement,
};

fn main() {
    let mut controller = match Controller::new(ControllerParameters::default()) {
        Ok(c) => c,
        Err(err) => {
            eprintln!("{err}");
            return;
        }
    };
    let external = ExternalReference::default();
    let measurement = |k: usize| Measurement {
        theta: 0.01 * (k as f64 * 1e-3).cos(),
        theta_dot: 1e-3 * (k as f64 * 1e-2).sin(),
        q: [2e-5 * (k as f64 * 0.03).sin(), 0.0, 0.0, 0.0],
        q_dot: [5e-3 * (k as f64 * 0.03).cos(), 0.0, 0.0, 0.0],
        w_tip: 2e-5 * (k as f64 * 0.03).sin(),
    };
    controller.initialize(0.0, &measurement(0), &external);
    let steps = 1_000_000;
    let h = 1e-4;
    let inputs: Vec<Measurement> = (0..1024).map(measurement).collect();
    let start = Instant::now();
    let mut sum = 0.0;
    for k in 0..steps {
        let out = controller.step(k as f64 * h, h, &inputs[k & 1023], &external);
        sum += out.u;
    }
    let per_step = start.elapsed().as_secs_f64() / steps as f64;
    println!("Controller::step: {:.1} ns ({sum:e})", per_step * 1e9);

    let points: Vec<(f64, f64)> = (0..1024)
        .map(|i| ((i as f64 * 0.37).sin(), (i as f64 * 0.71).cos()))
        .collect();
    let time = |f: &dyn Fn(f64, f64) -> f64, n: usize| {
        let start = Instant::now();
        let mut acc = 0.0;
        for i in 0..n {
            let (x1, x2) = points[i & 1023];
            acc += f(black_box(x1), black_box(x2));
        }
        black_box(acc);
        start.elapsed().as_secs_f64() / n as f64
    };
    let fast = time(&|a, b| schedule(a, b).p, 1_000_000);
    let literal = time(&|a, b| schedule_literal(a, b).p, 20_000);
    println!(
        "fuzzy::schedule: {:.1} ns, fuzzy::schedule_literal: {:.0} ns",
        fast * 1e9,
        literal * 1e9
    );
}
