//! FlexibleLink through its C functions: the export layer's generic conformance checks (wrong
//! states, NULL arguments, unknown value references, non-finite inputs, bad steps, ...), its
//! exported `fmi2Instantiate`, and the plant's own exact step ends.

use flexible_link::DEFINITION;
use flexlink_model::integrator::{self, IntegratorSettings, Method};
use flexlink_model::{ArmModel, ArmParameters, ArmState};
use fmi2_conformance::{exported_instantiate_problems, Conformance, TestInstance};
use fmi2_export::sys::fmi2Status::fmi2OK;

fn initialized(name: &str) -> TestInstance {
    let instance = TestInstance::new(&DEFINITION, name).expect("instantiate FlexibleLink");
    instance.initialize(0.0).expect("initialize FlexibleLink");
    instance
}

#[test]
fn the_plant_passes_the_generic_conformance_checks() {
    let break_initialization =
        |i: &TestInstance| i.set_real("L", -1.0).map_err(|e| format!("L = -1: {e}"));
    let problems = Conformance {
        break_initialization: Some(&break_initialization),
        ..Conformance::new(&DEFINITION)
    }
    .run();
    assert!(problems.is_empty(), "{problems:#?}");
}

#[test]
fn the_exported_instantiate_checks_the_guid_and_returns_a_usable_instance() {
    let problems = exported_instantiate_problems(&DEFINITION, flexible_link::fmi2Instantiate);
    assert!(problems.is_empty(), "{problems:#?}");
}

/// The plant's own arm model and integrator settings for the table's start values.
fn reference_arm() -> (ArmModel, IntegratorSettings) {
    let instance = initialized("reference");
    let real = |name: &str| instance.get_real(name).expect(name);
    let parameters = ArmParameters {
        n_modes: 1,
        rho: real("rho"),
        length: real("L"),
        ei: real("EI"),
        iz: real("Iz"),
        m_p: real("m_p"),
        j_p: real("J_p"),
        beta_s: real("beta_s"),
    };
    assert_eq!(instance.get_integer("integrator"), Ok(1), "RK6 by default");
    assert_eq!(real("max_substep"), 0.0, "automatic substep by default");
    let settings = IntegratorSettings::for_modes(1);
    assert_eq!(settings.method, Method::Rk6);
    (ArmModel::new(&parameters).expect("default arm"), settings)
}

#[test]
fn steps_of_one_sixtieth_integrate_exactly_to_tc_plus_h() {
    let (arm, settings) = reference_arm();
    let plant = initialized("sixtieth");
    let u = 2e-3;
    plant.set_real("u", u).expect("set u");
    let mut state = ArmState {
        theta: plant.get_real("theta").expect("theta"),
        ..ArmState::default()
    };
    assert_eq!(state.theta, 0.01, "theta_start");
    let h = 1.0 / 60.0;
    for k in 0..6u32 {
        let tc = f64::from(k) * h;
        assert_eq!(plant.do_step(tc, h), fmi2OK, "{:?}", plant.take_lines());
        integrator::advance(&arm, &mut state, tc, h, &|_t: f64| u, &settings);
        let got = ["theta", "theta_dot", "q[1]", "q_dot[1]"]
            .map(|name| plant.get_real(name).expect(name).to_bits());
        let expected = [state.theta, state.theta_dot, state.q[0], state.q_dot[0]].map(f64::to_bits);
        assert_eq!(got, expected, "step {k} ends at tc + h bit for bit");
    }
}

#[test]
fn the_conformance_checks_report_what_they_cannot_confirm() {
    // d0 only acts with disturbance = 1, so varying it changes no output; L = 0.5 is valid, so
    // initialization does not fail and the error state is not reached through a model error.
    let harmless = |i: &TestInstance| i.set_real("L", 0.5);
    let problems = Conformance {
        varied_parameter: Some("d0"),
        break_initialization: Some(&harmless),
        ..Conformance::new(&DEFINITION)
    }
    .run();
    assert!(
        problems
            .iter()
            .any(|p| p.starts_with("independent instances: ") && p.contains("d0")),
        "{problems:#?}"
    );
    assert!(
        problems
            .iter()
            .any(|p| p.starts_with("wrong states: reaching ModelError")),
        "{problems:#?}"
    );
}
