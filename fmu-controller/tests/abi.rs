//! FuzzyTSMC through its C functions: the export layer's generic conformance checks (wrong
//! states, NULL arguments, unknown value references, non-finite inputs, bad steps, ...), its
//! exported `fmi2Instantiate`, and the controller's own sampling at exact step ends.

use fmi2_conformance::{exported_instantiate_problems, Conformance, TestInstance};
use fmi2_export::sys::fmi2Status::fmi2OK;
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
        input_schedule: &measurement,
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
