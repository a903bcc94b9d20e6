//! Optional step rejection: saving and restoring FMU states does not perturb a run, and a
//! discarded step is undone and retried with halved steps up to the limit.

mod common;

use cosim_runner::master::{self, MasterError};
use cosim_runner::scenario::{builtin, Scenario, StepRejection};

use common::dist;

fn scenario(stop: f64) -> Scenario {
    let mut s = builtin::find(builtin::DEFAULT_SCENARIO).expect("default");
    s.plant.fmu = Some(dist("FlexibleLink.fmu"));
    s.controller.fmu = Some(dist("FuzzyTSMC.fmu"));
    s.stop = stop;
    s
}

#[test]
fn rejection_on_without_discards_changes_nothing() {
    let plain = master::run(&scenario(0.3), &mut |_, _| {}).expect("runs");
    let mut s = scenario(0.3);
    s.step_rejection = Some(StepRejection { max_halvings: 3 });
    let guarded = master::run(&s, &mut |_, _| {}).expect("runs");
    assert_eq!(guarded.rejected_steps, 0);
    assert_eq!(plain.rows, guarded.rows);
}

#[test]
fn a_discarded_step_is_retried_with_halved_steps_up_to_the_limit() {
    let mut s = scenario(1.0);
    s.step = 1e-3;
    s.plant.parameters.insert(
        "EI".into(),
        cosim_runner::scenario::ParameterValue::Number(1e9),
    );
    s.plant.parameters.insert(
        "max_substep".into(),
        cosim_runner::scenario::ParameterValue::Number(1e-3),
    );
    s.step_rejection = Some(StepRejection { max_halvings: 3 });
    match master::run(&s, &mut |_, _| {}) {
        Err(MasterError::Discarded { step, .. }) => {
            assert_eq!(step, 1e-3 / 8.0, "the last attempt used three halvings")
        }
        other => panic!("expected a discard after the retries, got {other:?}"),
    }
    s.step_rejection = None;
    match master::run(&s, &mut |_, _| {}) {
        Err(MasterError::Discarded { step, .. }) => assert_eq!(step, 1e-3),
        other => panic!("expected a discard, got {other:?}"),
    }
}

#[test]
fn a_step_that_raises_v_is_redone_in_smaller_pieces() {
    // At h = 1e-3 s the default gains let V rise at thousands of samples (k_b h / phi_b = 3);
    // redoing those steps in up to 8 pieces lets the controller sample often enough.
    let violations = |rejection: Option<StepRejection>| {
        let mut s = scenario(2.0);
        s.step = 1e-3;
        s.step_rejection = rejection;
        let output = master::run(&s, &mut |_, _| {}).expect("runs");
        let decrease = output
            .verification
            .check("lyapunov_decrease")
            .expect("decrease check")
            .violation_count;
        (decrease, output.rejected_steps, output.rows.len())
    };
    let (plain, plain_rejected, plain_rows) = violations(None);
    let (guarded, rejected, rows) = violations(Some(StepRejection { max_halvings: 3 }));
    assert!(plain > 100, "{plain} violations without rejection");
    assert_eq!(plain_rejected, 0);
    assert!(rejected > 0, "steps were redone");
    assert!(
        guarded < plain / 10,
        "{guarded} violations with rejection vs {plain} without"
    );
    assert_eq!(
        rows, plain_rows,
        "the results stay on the communication grid"
    );
}
