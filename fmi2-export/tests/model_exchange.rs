//! Model Exchange and directional derivatives of the export layer, on a forced oscillator
//! `x' = v`, `v' = F + sin(t) - k x - c v` (unit mass) with exact derivatives: the conformance
//! suite (the Co-Simulation checks and the Model Exchange wrong-state matrix, bad arguments and
//! state vector), the generated `<ModelExchange>`/`<Derivatives>`, the time of `fmi2SetTime`
//! in the derivatives, the directional derivatives against central differences through the C
//! ABI, and a Co-Simulation-only definition refused as Model Exchange.

use fmi2_conformance::{audit_model_description_xml, Conformance, TestInstance};
use fmi2_export::{
    model_description_xml, validate_definition, ContinuousModel, DefaultExperiment, FmuDefinition,
    Model, ModelError, StateReader, StateWriter, ValueReference, Variable, VariableAccess,
    STANDARD_LOG_CATEGORIES,
};

const K: ValueReference = 0;
const C: ValueReference = 1;
const F: ValueReference = 2;
const X: ValueReference = 3;
const V: ValueReference = 4;
const ENERGY: ValueReference = 5;
const DER_X: ValueReference = 6;
const DER_V: ValueReference = 7;

static VARIABLES: [Variable; 8] = [
    Variable::real_parameter(K, "k", 4.0, Some("N/m"), "Stiffness"),
    Variable::real_parameter(C, "c", 0.1, Some("N.s/m"), "Damping"),
    Variable::real_input(F, "F", 0.0, Some("N"), "Force"),
    Variable::real_output(X, "x", Some("m"), "Position")
        .output_depends_on(&[X])
        .with_nominal(0.5),
    Variable::real_output(V, "v", Some("m/s"), "Velocity").output_depends_on(&[V]),
    Variable::real_output(ENERGY, "energy", Some("J"), "1/2 v^2 + 1/2 k x^2")
        .output_depends_on(&[X, V]),
    Variable::state_derivative(DER_X, "der(x)", X, &[V], Some("m/s"), "dx/dt = v"),
    Variable::state_derivative(
        DER_V,
        "der(v)",
        V,
        &[F, X, V],
        Some("m/s2"),
        "dv/dt = F + sin(t) - k x - c v",
    ),
];

static DEFINITION: FmuDefinition = FmuDefinition {
    model_identifier: "oscillator_me",
    model_name: "Oscillator",
    description: "A forced oscillator with Model Exchange",
    guid: "{oscillator-model-exchange}",
    version: "1",
    variables: &VARIABLES,
    log_categories: STANDARD_LOG_CATEGORIES,
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: 1.0,
        tolerance: 1e-8,
        step_size: 1e-2,
    },
    new_model: || Box::new(Oscillator::default()),
};

#[derive(Clone, Debug, Default)]
struct Oscillator {
    k: f64,
    c: f64,
    force: f64,
    x: f64,
    v: f64,
    time: f64,
}

impl Oscillator {
    fn acceleration(&self) -> f64 {
        self.force + self.time.sin() - self.k * self.x - self.c * self.v
    }
}

impl VariableAccess for Oscillator {
    fn get_real(&self, vr: ValueReference) -> Option<f64> {
        Some(match vr {
            K => self.k,
            C => self.c,
            F => self.force,
            X => self.x,
            V => self.v,
            ENERGY => 0.5 * self.v * self.v + 0.5 * self.k * self.x * self.x,
            DER_X => self.v,
            DER_V => self.acceleration(),
            _ => return None,
        })
    }
    fn set_real(&mut self, vr: ValueReference, value: f64) -> bool {
        match vr {
            K => self.k = value,
            C => self.c = value,
            F => self.force = value,
            _ => return false,
        }
        true
    }
    fn get_integer(&self, _: ValueReference) -> Option<i32> {
        None
    }
    fn set_integer(&mut self, _: ValueReference, _: i32) -> bool {
        false
    }
    fn get_boolean(&self, _: ValueReference) -> Option<bool> {
        None
    }
    fn set_boolean(&mut self, _: ValueReference, _: bool) -> bool {
        false
    }
}

impl Model for Oscillator {
    fn initialize(&mut self, start_time: f64) -> Result<(), ModelError> {
        if self.k.is_nan() || self.k <= 0.0 {
            return Err(ModelError::Error(format!("k = {} must be > 0", self.k)));
        }
        (self.x, self.v, self.time) = (0.5, 0.0, start_time);
        Ok(())
    }
    fn do_step(&mut self, current_time: f64, step: f64) -> fmi2_export::StepResult {
        // Explicit Euler in 100 substeps: a Co-Simulation step for the shared checks.
        let h = step / 100.0;
        for i in 0..100 {
            self.time = current_time + i as f64 * h;
            let a = self.acceleration();
            (self.x, self.v) = (self.x + h * self.v, self.v + h * a);
        }
        self.time = current_time + step;
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }
    fn serialize_state(&self, out: &mut StateWriter) {
        out.f64s(&[self.k, self.c, self.force, self.x, self.v, self.time]);
    }
    fn deserialize_state(&mut self, input: &mut StateReader<'_>) -> Result<(), ModelError> {
        let mut values = [0.0; 6];
        input.f64s(&mut values)?;
        [self.k, self.c, self.force, self.x, self.v, self.time] = values;
        Ok(())
    }
    fn continuous(&self) -> Option<&dyn ContinuousModel> {
        Some(self)
    }
    fn continuous_mut(&mut self) -> Option<&mut dyn ContinuousModel> {
        Some(self)
    }
}

impl ContinuousModel for Oscillator {
    fn set_time(&mut self, time: f64) {
        self.time = time;
    }
    fn continuous_states(&self, x: &mut [f64]) {
        x.copy_from_slice(&[self.x, self.v]);
    }
    fn set_continuous_states(&mut self, x: &[f64]) {
        (self.x, self.v) = (x[0], x[1]);
    }
    fn derivatives(&self, dx: &mut [f64]) {
        dx.copy_from_slice(&[self.v, self.acceleration()]);
    }
    fn directional_derivative(
        &self,
        unknowns: &[ValueReference],
        knowns: &[ValueReference],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<(), ValueReference> {
        let along = |vr: ValueReference| {
            knowns
                .iter()
                .zip(dv_known)
                .filter(|(&k, _)| k == vr)
                .map(|(_, d)| d)
                .sum::<f64>()
        };
        let (dx, dv, df) = (along(X), along(V), along(F));
        for (slot, &vr) in dv_unknown.iter_mut().zip(unknowns) {
            *slot = match vr {
                X => dx,
                V | DER_X => dv,
                ENERGY => self.v * dv + self.k * self.x * dx,
                DER_V => df - self.k * dx - self.c * dv,
                other => return Err(other),
            };
        }
        Ok(())
    }
}

#[test]
fn the_oscillator_passes_the_conformance_checks_of_both_interfaces() {
    let problems = Conformance {
        varied_parameter: Some("k"),
        ..Conformance::new(&DEFINITION)
    }
    .run();
    assert!(problems.is_empty(), "{problems:#?}");
}

#[test]
fn the_model_description_declares_model_exchange_states_and_derivatives() {
    assert_eq!(validate_definition(&DEFINITION), Vec::<String>::new());
    let xml = model_description_xml(&DEFINITION);
    assert_eq!(audit_model_description_xml(&xml), Vec::<String>::new());
    for needle in [
        "<ModelExchange modelIdentifier=\"oscillator_me\"",
        "completedIntegratorStepNotNeeded=\"true\"",
        "<Real unit=\"m\" nominal=\"0.5\"/>",
        "<Real unit=\"m/s\" derivative=\"4\"/>",
        "<Real unit=\"m/s2\" derivative=\"5\"/>",
        "<Derivatives>\n      <Unknown index=\"7\" dependencies=\"5\" dependenciesKind=\"dependent\"/>\n      <Unknown index=\"8\" dependencies=\"3 4 5\"",
        "<Unknown index=\"6\" dependencies=\"4 5\"",
    ] {
        assert!(xml.contains(needle), "{needle:?} missing in\n{xml}");
    }
    assert_eq!(
        xml.matches("providesDirectionalDerivative=\"true\"")
            .count(),
        2
    );
    // The states and derivatives are initial unknowns.
    let initial = &xml[xml.find("<InitialUnknowns>").expect("initial unknowns")..];
    for index in [4, 5, 6, 7, 8] {
        assert!(
            initial.contains(&format!("<Unknown index=\"{index}\"")),
            "{index} in {initial}"
        );
    }
}

#[test]
fn derivatives_follow_the_time_of_set_time_and_the_states_set() {
    let instance = TestInstance::model_exchange(&DEFINITION, "time").expect("instantiate");
    instance.initialize_model_exchange(0.0).expect("initialize");
    assert_eq!(instance.states(2), Ok(vec![0.5, 0.0]));
    assert_eq!(instance.nominals(2), Ok(vec![0.5, 1.0]));
    assert_eq!(instance.derivatives(2), Ok(vec![0.0, -2.0]));
    assert_eq!(instance.set_time(1.5), fmi2_export::sys::fmi2Status::fmi2OK);
    assert_eq!(
        instance.set_states(&[0.25, 2.0]),
        fmi2_export::sys::fmi2Status::fmi2OK
    );
    instance
        .set_real("F", 0.75)
        .expect("F in continuous-time mode");
    let expected = 0.75 + 1.5f64.sin() - 4.0 * 0.25 - 0.1 * 2.0;
    assert_eq!(instance.derivatives(2), Ok(vec![2.0, expected]));
    assert_eq!(instance.get_real("der(v)"), Ok(expected));
}

#[test]
fn directional_derivatives_equal_central_differences_through_the_c_abi() {
    let instance = TestInstance::model_exchange(&DEFINITION, "jacobian").expect("instantiate");
    instance.initialize_model_exchange(0.0).expect("initialize");
    let x0 = [0.3, -1.2];
    assert_eq!(
        instance.set_states(&x0),
        fmi2_export::sys::fmi2Status::fmi2OK
    );
    let unknowns = [DER_X, DER_V, ENERGY, X];
    for (known, direction) in [(X, [1.0, 0.0]), (V, [0.0, 1.0])] {
        let exact = instance
            .directional_derivative(&unknowns, &[known], &[1.0])
            .expect("directional derivative");
        let h = 1e-6;
        let at = |sign: f64| {
            let x = [
                x0[0] + sign * h * direction[0],
                x0[1] + sign * h * direction[1],
            ];
            instance.set_states(&x);
            instance.get_reals(&unknowns).expect("values")
        };
        let (plus, minus) = (at(1.0), at(-1.0));
        for (k, e) in exact.iter().enumerate() {
            let difference = (plus[k] - minus[k]) / (2.0 * h);
            assert!(
                (e - difference).abs() <= 1e-7 * e.abs().max(1.0),
                "{k}: {e} vs {difference}"
            );
        }
        instance.set_states(&x0);
    }
    // With respect to the input, as a Co-Simulation instance after a step too.
    let cs = TestInstance::new(&DEFINITION, "cs").expect("instantiate");
    cs.initialize(0.0).expect("initialize");
    assert_eq!(cs.do_step(0.0, 0.01), fmi2_export::sys::fmi2Status::fmi2OK);
    assert_eq!(
        cs.directional_derivative(&[DER_V, X], &[F, V], &[2.0, 1.0]),
        Ok(vec![2.0 - 0.1, 0.0])
    );
}

static CO_SIMULATION_ONLY: FmuDefinition = FmuDefinition {
    variables: &[Variable::real_parameter(0, "k", 1.0, None, "Stiffness")],
    guid: "{co-simulation-only}",
    ..DEFINITION
};

#[test]
fn a_table_without_state_derivatives_is_co_simulation_only() {
    assert!(TestInstance::model_exchange(&CO_SIMULATION_ONLY, "me")
        .is_err_and(|e| e.contains("supports Co-Simulation only")));
    let xml = model_description_xml(&CO_SIMULATION_ONLY);
    assert!(!xml.contains("<ModelExchange"));
    assert!(xml.contains("providesDirectionalDerivative=\"false\""));
}
