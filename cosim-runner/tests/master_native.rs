//! The runner over the FMUs equals a direct native closed loop over the same code
//! (`flexlink-model` + `tsmc-control`, Gauss-Seidel sampling, `cosim_runner::native`)
//! to 1e-12 relative.

mod common;

use cosim_runner::master::RunOptions;
use cosim_runner::master::{self, RunOutput};
use cosim_runner::native::{run_native, run_native_verified, NativeSetup};
use cosim_runner::scenario::{builtin, Scenario};

use common::dist;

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

/// `(theta, u, s)` at every communication point of the default scenario, natively: the
/// library's native loop, which is also the floor `make bench` measures.
fn native(steps: u64, h: f64) -> Vec<[f64; 3]> {
    let mut points = Vec::with_capacity(steps as usize + 1);
    run_native(&NativeSetup::default(), h, steps, |_, x, out| {
        points.push([x.theta, out.u, out.s])
    })
    .expect("the default scenario's parameters are valid");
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

/// The native floor with the verifier does the runner's whole job: the same checks and figures,
/// to the bit, with and without recorded rows (the runner reads its observation in the same
/// Get as the exchange when the model descriptions allow it).
#[test]
fn the_native_verified_loop_reaches_the_runners_verdict() {
    let s = scenario(2.0);
    let native = run_native_verified(&NativeSetup::default(), s.step, 20_000)
        .expect("the default scenario's parameters are valid");
    for record_rows in [true, false] {
        let output = master::run_with(&s, RunOptions { record_rows }, &mut |_, _| {})
            .expect("default scenario runs");
        assert_eq!(
            output.verification.figures, native.figures,
            "rows {record_rows}"
        );
        assert_eq!(output.verification.checks.len(), native.checks.len());
        for (fmi, native) in output.verification.checks.iter().zip(&native.checks) {
            assert_eq!(fmi.name, native.name);
            assert_eq!(fmi.held, native.held, "{}", fmi.name);
            // Bit for bit, a NaN figure (a fit with too few windows) included.
            let bits = |figures: &std::collections::BTreeMap<String, f64>| {
                figures
                    .iter()
                    .map(|(k, v)| (k.clone(), v.to_bits()))
                    .collect::<Vec<_>>()
            };
            assert_eq!(bits(&fmi.figures), bits(&native.figures), "{}", fmi.name);
        }
    }
    assert!(
        native.figures["reaching_time"] > 0.0,
        "{:?}",
        native.figures
    );
}
