//! The floors of the runner benchmark: the default scenario's closed loop over `flexlink-model`
//! and `tsmc-control` directly ([`cosim_runner::native`]), no FMI boundary, no master;
//! bare (`VERIFY` 0) or feeding the runner's live verifier (`VERIFY` 1).
//!
//! Run: `cargo bench -p cosim-runner --bench native_loop -- H STOP REPEATS VERIFY`; prints one
//! JSON line with the wall time of each repeat.

use std::hint::black_box;
use std::process::ExitCode;
use std::time::Instant;

use cosim_runner::native::{run_native, run_native_verified, NativeSetup};

fn main() -> ExitCode {
    // `cargo bench` appends `--bench`; only the numbers count.
    let numbers: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let [h, stop, repeats, verify] = numbers[..] else {
        eprintln!("native_loop: usage: native_loop H STOP REPEATS VERIFY");
        return ExitCode::from(2);
    };
    let steps = (stop / h).round() as u64;
    let setup = NativeSetup::default();
    let mut seconds = Vec::new();
    let mut theta_end = 0.0;
    for _ in 0..repeats as usize {
        let started = Instant::now();
        let result = if verify != 0.0 {
            run_native_verified(&setup, h, steps).map(|v| {
                black_box(v);
            })
        } else {
            run_native(&setup, h, steps, |k, x, out| {
                black_box((x.theta, out.u));
                if k == steps {
                    theta_end = x.theta;
                }
            })
        };
        seconds.push(started.elapsed().as_secs_f64());
        if let Err(error) = result {
            eprintln!("native_loop: {error}");
            return ExitCode::from(1);
        }
    }
    let list: Vec<String> = seconds.iter().map(|s| format!("{s:e}")).collect();
    println!(
        "{{\"steps\": {steps}, \"seconds\": [{}], \"theta_end\": {theta_end:e}}}",
        list.join(", ")
    );
    ExitCode::SUCCESS
}
