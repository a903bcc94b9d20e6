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
