//! The observation the verifier gets at every communication point is the same whether the
//! master's Gets write it in place (only the observed signals are read: no rows, or rows of
//! observed signals only) or it is gathered from the values read (rows of other variables
//! too), in both couplings and with step rejection; and a run reading in place without rows
//! (Gauss-Seidel, no step rejection: the master's in-place steps) ends at the same step, with
//! the same divergence or error and the same progress calls, as the same run with rows; rows
//! far apart, whose other variables are read only where a row is due, are those of a row at
//! every step.

mod common;

use cosim_runner::master::{self, RunOptions, RunOutput};
use cosim_runner::scenario::{builtin, Coupling, Scenario, StepRejection};

use common::dist;

fn scenario(coupling: Coupling, step: f64, rejection: Option<StepRejection>) -> Scenario {
    let mut s: Scenario = builtin::find(builtin::DEFAULT_SCENARIO).expect("default");
    s.plant.fmu = Some(dist("FlexibleLink.fmu"));
    s.controller.fmu = Some(dist("FuzzyTSMC.fmu"));
    s.stop = 0.4;
    s.step = step;
    s.coupling = coupling;
    s.step_rejection = rejection;
    s
}

fn run(s: &Scenario, record_rows: bool) -> RunOutput {
    master::run_with(s, RunOptions { record_rows }, &mut |_, _| {}).expect("runs")
}

/// The verification's checks and figures as text: `{:?}` of an `f64` is its shortest
/// round-trip form, so equal texts are equal values (and the same sign of zero).
fn verdict(output: &RunOutput) -> String {
    format!(
        "{:?} {:?} steps {} rejected {}",
        output.verification.checks,
        output.verification.figures,
        output.steps,
        output.rejected_steps
    )
}

#[test]
fn the_observation_read_in_place_is_the_gathered_one() {
    let cases = [
        (Coupling::GaussSeidel, 1e-4, None),
        (Coupling::Jacobi, 1e-4, None),
        (
            Coupling::GaussSeidel,
            1e-3,
            Some(StepRejection { max_halvings: 3 }),
        ),
        (
            Coupling::Jacobi,
            1e-3,
            Some(StepRejection { max_halvings: 3 }),
        ),
    ];
    for (coupling, step, rejection) in cases {
        let s = scenario(coupling, step, rejection);
        let case = format!("{coupling:?}, h = {step}, rejection {rejection:?}");
        // The default record has variables the verifier does not observe: gathered.
        let gathered = run(&s, true);
        assert!(!gathered.rows.is_empty(), "{case}");
        // No rows: only the observed signals are read, in place.
        let in_place = run(&s, false);
        assert!(in_place.rows.is_empty(), "{case}");
        assert_eq!(verdict(&in_place), verdict(&gathered), "{case}");
        // Rows of observed signals only: read in place, the rows taken from the observation.
        let mut observed_only = s.clone();
        observed_only.record = vec!["plant.theta".into(), "controller.band".into()];
        let rows_in_place = run(&observed_only, true);
        assert_eq!(verdict(&rows_in_place), verdict(&gathered), "{case}");
        let column = |output: &RunOutput, name: &str| {
            let at = output
                .columns
                .iter()
                .position(|c| c == name)
                .unwrap_or_else(|| panic!("{case}: no column {name}"));
            output.rows.iter().map(|row| row[at]).collect::<Vec<f64>>()
        };
        for name in ["time", "plant.theta", "controller.band"] {
            let (a, b) = (column(&rows_in_place, name), column(&gathered, name));
            assert_eq!(a.len(), b.len(), "{case}: {name}");
            assert!(
                a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()),
                "{case}: {name} differs"
            );
        }
    }
}

/// A run's end as text: the verdict and the divergence that stopped it, or its error.
fn ending(s: &Scenario, record_rows: bool) -> (String, Vec<(u64, u64)>) {
    let mut calls = Vec::new();
    let result = master::run_with(s, RunOptions { record_rows }, &mut |done, total| {
        calls.push((done, total))
    });
    let text = match result {
        Ok(output) => format!("{} divergence {:?}", verdict(&output), output.divergence),
        Err(error) => format!("error {error}"),
    };
    (text, calls)
}

#[test]
fn a_run_reading_in_place_ends_where_and_as_the_gathered_one() {
    // The default scenario to its end (4123 steps: progress at every 500th and at the last);
    // the paper law with the paper's gain, whose plant discards a step: a divergence the
    // scenario expects, ending the run early, or, not expected, the run's error.
    let mut complete = scenario(Coupling::GaussSeidel, 1e-4, None);
    complete.stop = 0.4123;
    let mut diverging: Scenario = builtin::find("paper-bump-rho-xi-25963").expect("builtin");
    diverging.plant.fmu = Some(dist("FlexibleLink.fmu"));
    diverging.controller.fmu = Some(dist("FuzzyTSMC.fmu"));
    diverging.stop = 2.0;
    assert!(diverging.expect_divergence);
    let mut failing = diverging.clone();
    failing.expect_divergence = false;
    let discarded = "returned fmi2Discard for the step from t = ";
    let progress: Vec<(u64, u64)> = (500..=4000)
        .step_by(500)
        .chain([4123])
        .map(|done| (done, 4123))
        .collect();
    for (s, starts, ends, calls) in [
        (&complete, "[", "divergence None", Some(progress)),
        (&diverging, "[", discarded, None),
        (&failing, "error ", discarded, None),
    ] {
        // With rows: gathered, the general steps; without: in place, the in-place steps.
        let (gathered, gathered_calls) = ending(s, true);
        let (in_place, in_place_calls) = ending(s, false);
        assert!(
            gathered.starts_with(starts) && gathered.contains(ends),
            "{gathered}"
        );
        assert_eq!(in_place, gathered);
        assert_eq!(in_place_calls, gathered_calls);
        if let Some(calls) = calls {
            assert_eq!(in_place_calls, calls);
        }
    }
}

/// The rows of `output` at every `every`-th communication point and at the last one, as the
/// bits of their values.
fn rows_every(output: &RunOutput, every: usize) -> Vec<Vec<u64>> {
    let last = output.rows.len() - 1;
    output
        .rows
        .iter()
        .enumerate()
        .filter(|&(k, _)| k % every == 0 || k == last)
        .map(|(_, row)| row.iter().map(|x| x.to_bits()).collect())
        .collect()
}

#[test]
fn rows_apart_from_the_steps_reads_are_the_rows_read_with_them() {
    // Rows every 20 steps read their other variables by Gets of their own where due (in the
    // in-place steps for Gauss-Seidel without rejection, in the general ones with rejection
    // on and nothing rejected, and in Jacobi); rows at every step read them with the others.
    // 4123 steps: the last row is not on the 20-step grid.
    for (coupling, rejection) in [
        (Coupling::GaussSeidel, None),
        (
            Coupling::GaussSeidel,
            Some(StepRejection { max_halvings: 3 }),
        ),
        (Coupling::Jacobi, None),
    ] {
        let case = format!("{coupling:?}, rejection {rejection:?}");
        let mut every_step = scenario(coupling, 1e-4, rejection);
        every_step.stop = 0.4123;
        let mut apart = every_step.clone();
        apart.output_interval = Some(20.0 * every_step.step);
        let (mut calls, mut apart_calls) = (Vec::new(), Vec::new());
        let with = master::run_with(&every_step, RunOptions::default(), &mut |done, total| {
            calls.push((done, total))
        })
        .expect("runs");
        let without = master::run_with(&apart, RunOptions::default(), &mut |done, total| {
            apart_calls.push((done, total))
        })
        .expect("runs");
        assert_eq!(with.rows.len(), 4124, "{case}");
        assert_eq!(without.rows.len(), 1 + 4123 / 20 + 1, "{case}");
        assert_eq!(without.columns, with.columns, "{case}");
        assert_eq!(verdict(&without), verdict(&with), "{case}");
        assert_eq!(apart_calls, calls, "{case}");
        let apart_rows: Vec<Vec<u64>> = rows_every(&without, 1);
        assert_eq!(apart_rows, rows_every(&with, 20), "{case}");
    }
}
