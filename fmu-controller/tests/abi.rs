//! FuzzyTSMC through its C functions: the export layer's generic conformance checks and the
//! controller's own cases (non-finite inputs, unknown value references, bad steps, exact step
//! ends).

use fmi2_export::sys::fmi2Status::{fmi2Error, fmi2OK};
use fmi2_export::testing::{exported_instantiate_problems, Conformance, TestInstance};
use fuzzy_tsmc::DEFINITION;
use tsmc_control::{Controller, ControllerParameters, ExternalReference, Measurement};

fn initialized(name: &str) -> TestInstance {
    let instance = TestInstance::new(&DEFINITION, name).expect("instantiate FuzzyTSMC");
    instance.initialize(0.0).expect("initialize FuzzyTSMC");
    instance
}

/// A synthetic measurement before `fmi2DoStep(tc, h)`: the hub lagging a small sinusoid and a
/// vibrating tip, so that every branch of the law sees changing values.
fn measurement(instance: &TestInstance, tc: f64) -> Result<(), String> {
    let omega = 279.69;
    instance.set_real("theta", 0.01 * (3.0 * tc).sin())?;
    instance.set_real("theta_dot", 0.03 * (3.0 * tc).cos())?;
    instance.set_real("q[1]", 1e-4 * (omega * tc).cos())?;
    instance.set_real("q_dot[1]", -1e-4 * omega * (omega * tc).sin())?;
    instance.set_real("w_tip", 1e-4 * (omega * tc).cos())
}

#[test]
fn the_controller_passes_the_generic_conformance_checks() {
    let break_initialization = |i: &TestInstance| {
        i.set_real("tau_p", 0.0)
            .map_err(|e| format!("tau_p = 0: {e}"))
    };
    let problems = Conformance {
        scenario: &measurement,
        varied_parameter: Some("lambda"),
        break_initialization: Some(&break_initialization),
        ..Conformance::new(&DEFINITION)
    }
    .run();
    assert!(problems.is_empty(), "{problems:#?}");
}

#[test]
fn the_controller_passes_them_with_the_generic_inputs_too() {
    // The default choice, p_fixed, only acts with fuzzy = false.
    let problems = Conformance {
        varied_parameter: Some("k"),
        ..Conformance::new(&DEFINITION)
    }
    .run();
    assert!(problems.is_empty(), "{problems:#?}");
}

#[test]
fn the_exported_instantiate_checks_the_guid_and_returns_a_usable_instance() {
    let problems = exported_instantiate_problems(&DEFINITION, fuzzy_tsmc::fmi2Instantiate);
    assert!(problems.is_empty(), "{problems:#?}");
}

#[test]
fn non_finite_inputs_are_rejected_naming_the_input() {
    let controller = initialized("nan");
    for name in ["theta", "theta_dot", "q[1]", "w_tip", "theta_d_in"] {
        let vr = controller.vr(name).expect("declared input");
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(controller.set_real_vr(vr, bad), fmi2Error, "{name} = {bad}");
            let errors = controller.take_errors();
            assert!(
                errors.len() == 1
                    && errors[0].message.starts_with("fmi2SetReal: ")
                    && errors[0].message.contains(&format!("({name})")),
                "{name} = {bad}: {errors:?}"
            );
        }
        assert_eq!(controller.get_real(name), Ok(0.0), "{name} kept its value");
    }
    assert_eq!(controller.do_step(0.0, 1e-4), fmi2OK);
    assert!(controller.get_real("u").expect("u").is_finite());
}

#[test]
fn unknown_value_references_are_errors_naming_them() {
    let controller = initialized("vr");
    assert_eq!(controller.get_real_vr(9999).0, fmi2Error);
    assert_eq!(controller.set_real_vr(9999, 1.0), fmi2Error);
    assert_eq!(controller.get_integer_vr(9999).0, fmi2Error);
    assert_eq!(controller.set_boolean_vr(9999, true), fmi2Error);
    let errors = controller.take_errors();
    assert_eq!(errors.len(), 4, "{errors:?}");
    for line in &errors {
        assert!(
            line.message.contains("unknown value reference 9999"),
            "{line:?}"
        );
    }
}

#[test]
fn bad_step_sizes_and_communication_points_are_errors() {
    let controller = initialized("steps");
    for (tc, h, needle) in [
        (0.0, 0.0, "communicationStepSize = 0.0"),
        (0.0, -1e-4, "communicationStepSize = -0.0001"),
        (1e-4, 1e-4, "currentCommunicationPoint = 0.0001"),
    ] {
        assert_eq!(controller.do_step(tc, h), fmi2Error, "{needle}");
        let errors = controller.take_errors();
        assert!(
            errors.len() == 1
                && errors[0].message.starts_with("fmi2DoStep: ")
                && errors[0].message.contains(needle),
            "{needle}: {errors:?}"
        );
    }
    let u = controller.get_real("u").expect("u");
    assert_eq!(
        controller.get_real("u"),
        Ok(u),
        "refused steps changed nothing"
    );
    assert_eq!(controller.do_step(0.0, 1e-4), fmi2OK);
}

#[test]
fn steps_of_one_sixtieth_sample_at_tc_plus_h() {
    let controller = initialized("sixtieth");
    let mut reference =
        Controller::new(ControllerParameters::default()).expect("default parameters");
    let external = ExternalReference::default();
    reference.initialize(0.0, &Measurement::default(), &external);
    let h = 1.0 / 60.0;
    for k in 0..90u32 {
        let tc = f64::from(k) * h;
        measurement(&controller, tc + h).expect("set the measurement");
        let m = Measurement {
            theta: controller.get_real("theta").expect("theta"),
            theta_dot: controller.get_real("theta_dot").expect("theta_dot"),
            q: [controller.get_real("q[1]").expect("q[1]"), 0.0, 0.0, 0.0],
            q_dot: [
                controller.get_real("q_dot[1]").expect("q_dot[1]"),
                0.0,
                0.0,
                0.0,
            ],
            w_tip: controller.get_real("w_tip").expect("w_tip"),
        };
        assert_eq!(
            controller.do_step(tc, h),
            fmi2OK,
            "{:?}",
            controller.take_lines()
        );
        let expected = reference.step(tc, h, &m, &external);
        let got = ["u", "theta_d", "p"].map(|name| controller.get_real(name).expect(name));
        assert_eq!(
            got.map(f64::to_bits),
            [expected.u, expected.theta_d, expected.p].map(f64::to_bits),
            "step {k}: {got:?} vs {expected:?}"
        );
        assert_eq!(expected.time, tc + h, "the sample is at tc + h");
    }
}
