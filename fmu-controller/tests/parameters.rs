//! FuzzyTSMC parameters through the C functions: invalid values are refused (at Set when the
//! table declares a range, otherwise at fmi2ExitInitializationMode) with a message naming the
//! variable; `u` in initialization mode and after each step equals `tsmc-control`'s
//! `Controller` bit for bit.

use fmi2_conformance::TestInstance;
use fmi2_export::sys::fmi2Status::{fmi2Error, fmi2OK};
use fuzzy_tsmc::DEFINITION;
use tsmc_control::{Controller, ControllerParameters, ExternalReference, Measurement};

fn instance(name: &str) -> TestInstance {
    TestInstance::new(&DEFINITION, name).expect("instantiate FuzzyTSMC")
}

/// A parameter value to try.
#[derive(Clone, Copy, Debug)]
enum Value {
    Real(f64),
    Integer(i32),
}

fn set(controller: &TestInstance, name: &str, value: Value) -> fmi2_export::sys::fmi2Status {
    let vr = controller.vr(name).expect("declared parameter");
    match value {
        Value::Real(x) => controller.set_real_vr(vr, x),
        Value::Integer(n) => controller.set_integer_vr(vr, n),
    }
}

/// Asserts one error line that names `name` as a variable, `(name)` or `parameter name =`.
fn assert_one_error_naming(controller: &TestInstance, function: &str, name: &str, case: &str) {
    let errors = controller.take_errors();
    assert_eq!(errors.len(), 1, "{case}: {errors:?}");
    let message = &errors[0].message;
    assert!(message.starts_with(function), "{case}: {message}");
    assert!(
        message.contains(&format!("({name})")) || message.contains(&format!("parameter {name} =")),
        "{case}: the message does not name {name}: {message}"
    );
}

#[test]
fn invalid_parameters_fail_exit_initialization_naming_them() {
    let cases = [
        ("p_fixed", Value::Real(0.5)),
        ("p_fixed", Value::Real(1.2)),
        ("r_fixed", Value::Real(0.0)),
        ("tau_p", Value::Real(0.0)),
        ("tau_p", Value::Real(-1.0)),
        ("lambda", Value::Real(-1.0)),
        ("k", Value::Real(-1.0)),
        ("phi_b", Value::Real(-1e-3)),
        ("eps_e", Value::Real(-1e-4)),
        ("eps_s", Value::Real(-1e-3)),
        ("E1", Value::Real(0.0)),
        ("E2", Value::Real(0.0)),
        ("nominal.L", Value::Real(-1.0)),
        ("bump.duration", Value::Real(0.0)),
        ("sine.window", Value::Real(0.0)),
    ];
    for (name, value) in cases {
        let case = format!("{name} = {value:?}");
        let controller = instance("bad");
        assert_eq!(
            set(&controller, name, value),
            fmi2OK,
            "{case}: accepted at Set"
        );
        assert_eq!(controller.setup(0.0, None), fmi2OK);
        assert_eq!(controller.enter(), fmi2OK);
        controller.take_lines();
        assert_eq!(controller.exit(), fmi2Error, "{case}");
        assert_one_error_naming(&controller, "fmi2ExitInitializationMode: ", name, &case);
        assert_eq!(controller.do_step(0.0, 1e-4), fmi2Error, "{case}: no steps");
        assert_eq!(controller.reset(), fmi2OK, "{case}: reset recovers");
        controller
            .initialize(0.0)
            .expect("the start values are valid");
    }
}

#[test]
fn the_tip_rate_law_with_more_than_one_modelled_mode_is_refused_naming_nominal_n_modes() {
    for n_modes in 2..=4 {
        let case = format!("law = 2, nominal.n_modes = {n_modes}");
        let controller = instance("tip-rate-modes");
        assert_eq!(set(&controller, "law", Value::Integer(2)), fmi2OK, "{case}");
        assert_eq!(
            set(&controller, "nominal.n_modes", Value::Integer(n_modes)),
            fmi2OK,
            "{case}: in range, accepted at Set"
        );
        assert_eq!(controller.setup(0.0, None), fmi2OK);
        assert_eq!(controller.enter(), fmi2OK);
        controller.take_lines();
        assert_eq!(controller.exit(), fmi2Error, "{case}");
        assert_one_error_naming(
            &controller,
            "fmi2ExitInitializationMode: ",
            "nominal.n_modes",
            &case,
        );
        assert_eq!(controller.do_step(0.0, 1e-4), fmi2Error, "{case}: no steps");
    }
    // One modelled mode is the law's design, and the other laws take any nominal.n_modes.
    for (law, n_modes) in [(2, 1), (0, 4), (1, 2)] {
        let controller = instance("tip-rate-modes-ok");
        controller.set_integer("law", law).expect("in range");
        controller
            .set_integer("nominal.n_modes", n_modes)
            .expect("in range");
        controller
            .initialize(0.0)
            .unwrap_or_else(|e| panic!("law = {law}, nominal.n_modes = {n_modes}: {e}"));
    }
}

#[test]
fn out_of_range_codes_are_refused_at_set_naming_them() {
    for (name, value) in [
        ("law", 5),
        ("trajectory", 7),
        ("nominal.n_modes", 0),
        ("nominal.n_modes", 5),
    ] {
        let case = format!("{name} = {value}");
        let controller = instance("range");
        assert_eq!(
            set(&controller, name, Value::Integer(value)),
            fmi2Error,
            "{case}"
        );
        assert_one_error_naming(&controller, "fmi2SetInteger: ", name, &case);
        // The refused Set put the instance into the error state (docs/fmi.md), where reads are
        // allowed for debugging and steps are not; Reset leaves it.
        assert_ne!(
            controller.get_integer(name),
            Ok(value),
            "{case}: not applied"
        );
        assert_eq!(controller.do_step(0.0, 1e-4), fmi2Error, "{case}: no steps");
        assert_eq!(controller.reset(), fmi2OK, "{case}: reset recovers");
        controller
            .initialize(0.0)
            .expect("the refused Set changed nothing");
        assert_ne!(
            controller.get_integer(name),
            Ok(value),
            "{case} was not applied"
        );
    }
}

#[test]
fn the_defaults_and_valid_boundaries_pass() {
    let controller = instance("defaults");
    controller.initialize(0.0).expect("defaults are valid");
    assert!(controller.get_real("u").expect("u").is_finite());
    for (name, value) in [
        ("p_fixed", 1.0),
        ("r_fixed", 1.0),
        ("k_b", 0.0),
        ("rho_xi", 0.0),
    ] {
        let controller = instance("boundary");
        controller.set_real(name, value).expect("settable");
        controller
            .initialize(0.0)
            .unwrap_or_else(|e| panic!("{name} = {value}: {e}"));
    }
    for (name, value) in [("law", 1), ("trajectory", 2), ("nominal.n_modes", 4)] {
        let controller = instance("codes");
        controller.set_integer(name, value).expect("in range");
        controller
            .initialize(0.0)
            .unwrap_or_else(|e| panic!("{name} = {value}: {e}"));
        assert_eq!(controller.get_integer(name), Ok(value));
    }
}

/// The measurement the tests set, as the controller receives it.
fn measurement_at(t: f64) -> Measurement {
    Measurement {
        theta: 0.01 + 0.02 * t,
        theta_dot: 0.02 + 0.1 * (10.0 * t).sin(),
        q: [1e-4 * (279.69 * t).cos(), 0.0, 0.0, 0.0],
        q_dot: [-0.028 * (279.69 * t).sin(), 0.0, 0.0, 0.0],
        w_tip: 1e-4 * (279.69 * t).cos(),
    }
}

fn set_measurement(controller: &TestInstance, m: &Measurement) {
    for (name, value) in [
        ("theta", m.theta),
        ("theta_dot", m.theta_dot),
        ("q[1]", m.q[0]),
        ("q_dot[1]", m.q_dot[0]),
        ("w_tip", m.w_tip),
    ] {
        controller.set_real(name, value).expect("set an input");
    }
}

#[test]
fn u_in_initialization_mode_is_computed_from_the_inputs_at_the_start_time() {
    let start = 0.5;
    let controller = instance("init");
    assert_eq!(controller.setup(start, None), fmi2OK);
    assert_eq!(controller.enter(), fmi2OK);
    let u_before = controller.get_real("u").expect("u is an initial unknown");
    controller.set_real("theta", 0.01).expect("set theta");
    let u = controller.get_real("u").expect("u after a Set");
    let mut reference =
        Controller::new(ControllerParameters::default()).expect("default parameters");
    let m = Measurement {
        theta: 0.01,
        ..Measurement::default()
    };
    let expected = reference.initialize(start, &m, &ExternalReference::default());
    assert_eq!(u.to_bits(), expected.u.to_bits(), "{u} vs {}", expected.u);
    assert_ne!(u, u_before, "theta changes u");
    assert_eq!(controller.exit(), fmi2OK);
    assert_eq!(controller.get_real("u"), Ok(u), "exit keeps the initial u");
}

#[test]
fn do_step_is_the_sampled_controller_step_with_the_same_inputs() {
    let controller = instance("sampled");
    let mut reference =
        Controller::new(ControllerParameters::default()).expect("default parameters");
    let external = ExternalReference::default();
    let m0 = measurement_at(0.0);
    set_measurement(&controller, &m0);
    controller.initialize(0.0).expect("initialize");
    let initial = reference.initialize(0.0, &m0, &external);
    assert_eq!(
        controller.get_real("u").map(f64::to_bits),
        Ok(initial.u.to_bits())
    );
    let h = 1e-3;
    for k in 0..2000u32 {
        let tc = f64::from(k) * h;
        let m = measurement_at(tc + h);
        set_measurement(&controller, &m);
        assert_eq!(
            controller.do_step(tc, h),
            fmi2OK,
            "{:?}",
            controller.take_lines()
        );
        let expected = reference.step(tc, h, &m, &external);
        for (name, value) in [
            ("u", expected.u),
            ("e", expected.e),
            ("s", expected.s),
            ("p", expected.p),
            ("r", expected.r),
            ("p_fuzzy", expected.p_scheduled),
        ] {
            let got = controller.get_real(name).expect(name);
            assert_eq!(
                got.to_bits(),
                value.to_bits(),
                "step {k}: {name} = {got} vs {value}"
            );
        }
    }
}
