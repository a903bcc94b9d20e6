//! A damped oscillator FMU on the export layer, the fixture of the integration tests, which
//! drive it through `fmi2-conformance`'s harness.
#![allow(dead_code)]

use std::ffi::CStr;

use fmi2_export::sys::*;
use fmi2_export::{
    Causality, DefaultExperiment, FmuDefinition, Initial, Model, ModelError, StateReader,
    StateWriter, ValueReference, Variability, Variable, VariableAccess, VariableType,
    STANDARD_LOG_CATEGORIES,
};

pub const TIME: ValueReference = 0;
pub const M: ValueReference = 1;
pub const K: ValueReference = 2;
pub const C: ValueReference = 3;
pub const X0: ValueReference = 4;
pub const F: ValueReference = 5;
pub const X: ValueReference = 6;
pub const V: ValueReference = 7;
pub const A: ValueReference = 8;
pub const OMEGA: ValueReference = 9;
pub const STEPS: ValueReference = 10;
pub const PANIC_AT: ValueReference = 11;
pub const DISCARD_AT: ValueReference = 12;
pub const DAMPING_ON: ValueReference = 13;
pub const REVISION: ValueReference = 14;
pub const ENERGY: ValueReference = 15;

pub const GUID: &str = "{5b7f3c2e-0d2a-4f0e-9a77-oscillator-test}";

pub static VARIABLES: [Variable; 16] = [
    Variable {
        name: "time",
        value_reference: TIME,
        description: "Simulation time",
        causality: Causality::Independent,
        variability: Variability::Continuous,
        initial: None,
        kind: VariableType::Real {
            start: None,
            unit: Some("s"),
            min: None,
            max: None,
        },
        output_dependencies: &[],
        initial_dependencies: None,
        derivative_of: None,
        nominal: None,
    },
    Variable::real_parameter(M, "m", 1.0, Some("kg"), "Mass").with_range(1e-3, 1e3),
    Variable::real_parameter(K, "k", 4.0, Some("N/m"), "Stiffness (must be > 0)"),
    Variable::real_parameter(C, "c", 0.1, Some("N.s/m"), "Damping").tunable(),
    Variable::real_parameter(X0, "x0", 0.30000000000000004, Some("m"), "Initial position"),
    Variable::real_input(F, "F", 0.0, Some("N"), "External force"),
    Variable::real_output(X, "x", Some("m"), "Position"),
    Variable::real_output(V, "v", Some("m/s"), "Velocity"),
    Variable::real_output(A, "a", Some("m/s2"), "Acceleration")
        .output_depends_on(&[F])
        .initially_depends_on(&[M, K, X0, F]),
    Variable {
        name: "omega",
        value_reference: OMEGA,
        description: "Undamped natural frequency",
        causality: Causality::CalculatedParameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Calculated),
        kind: VariableType::Real {
            start: None,
            unit: Some("rad/s"),
            min: None,
            max: None,
        },
        output_dependencies: &[],
        initial_dependencies: Some(&[M, K]),
        derivative_of: None,
        nominal: None,
    },
    Variable::integer_output(STEPS, "steps", "Completed communication steps"),
    Variable::integer_parameter(
        PANIC_AT,
        "panic_at_step",
        0,
        "Panic in this step (0: never)",
    ),
    Variable::integer_parameter(
        DISCARD_AT,
        "discard_at_step",
        0,
        "Discard this step (0: never)",
    ),
    Variable::boolean_parameter(DAMPING_ON, "damping_on", true, "Whether c acts"),
    Variable {
        name: "revision",
        value_reference: REVISION,
        description: "Model revision",
        causality: Causality::Local,
        variability: Variability::Constant,
        initial: Some(Initial::Exact),
        kind: VariableType::Integer {
            start: Some(3),
            min: None,
            max: None,
        },
        output_dependencies: &[],
        initial_dependencies: None,
        derivative_of: None,
        nominal: None,
    },
    Variable {
        name: "energy",
        value_reference: ENERGY,
        description: "Mechanical energy",
        causality: Causality::Local,
        variability: Variability::Continuous,
        initial: None,
        kind: VariableType::Real {
            start: None,
            unit: Some("J"),
            min: None,
            max: None,
        },
        output_dependencies: &[],
        initial_dependencies: None,
        derivative_of: None,
        nominal: None,
    },
];

pub static DEFINITION: FmuDefinition = FmuDefinition {
    model_identifier: "oscillator",
    model_name: "Oscillator",
    description: "Damped oscillator <test> & \"friends\"",
    guid: GUID,
    version: "1.0",
    variables: &VARIABLES,
    log_categories: STANDARD_LOG_CATEGORIES,
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: 10.0,
        tolerance: 1e-6,
        step_size: 1e-2,
    },
    new_model: || Box::new(Oscillator::default()),
};

/// The same model under another identity, to check that states do not cross FMUs.
pub static OTHER_DEFINITION: FmuDefinition = FmuDefinition {
    model_identifier: "oscillator2",
    guid: "{another-guid}",
    ..DEFINITION
};

#[derive(Clone, Debug, Default)]
pub struct Oscillator {
    m: f64,
    k: f64,
    c: f64,
    x0: f64,
    f: f64,
    x: f64,
    v: f64,
    a: f64,
    omega: f64,
    steps: i32,
    panic_at: i32,
    discard_at: i32,
    damping_on: bool,
}

impl Oscillator {
    fn acceleration(&self) -> f64 {
        let c = if self.damping_on { self.c } else { 0.0 };
        (self.f - self.k * self.x - c * self.v) / self.m
    }
}

impl VariableAccess for Oscillator {
    fn get_real(&self, vr: ValueReference) -> Option<f64> {
        Some(match vr {
            M => self.m,
            K => self.k,
            C => self.c,
            X0 => self.x0,
            F => self.f,
            X => self.x,
            V => self.v,
            A => self.a,
            OMEGA => self.omega,
            ENERGY => 0.5 * self.m * self.v * self.v + 0.5 * self.k * self.x * self.x,
            _ => return None,
        })
    }

    fn set_real(&mut self, vr: ValueReference, value: f64) -> bool {
        match vr {
            M => self.m = value,
            K => self.k = value,
            C => self.c = value,
            X0 => self.x0 = value,
            F => self.f = value,
            _ => return false,
        }
        true
    }

    fn get_integer(&self, vr: ValueReference) -> Option<i32> {
        match vr {
            STEPS => Some(self.steps),
            PANIC_AT => Some(self.panic_at),
            DISCARD_AT => Some(self.discard_at),
            REVISION => Some(3),
            _ => None,
        }
    }

    fn set_integer(&mut self, vr: ValueReference, value: i32) -> bool {
        match vr {
            PANIC_AT => self.panic_at = value,
            DISCARD_AT => self.discard_at = value,
            _ => return false,
        }
        true
    }

    fn get_boolean(&self, vr: ValueReference) -> Option<bool> {
        (vr == DAMPING_ON).then_some(self.damping_on)
    }

    fn set_boolean(&mut self, vr: ValueReference, value: bool) -> bool {
        if vr == DAMPING_ON {
            self.damping_on = value;
        }
        vr == DAMPING_ON
    }
}

impl Model for Oscillator {
    fn initialize(&mut self, _start_time: f64) -> Result<(), ModelError> {
        if self.k.is_nan() || self.k <= 0.0 {
            return Err(ModelError::Error(format!(
                "k must be > 0, got {:?}",
                self.k
            )));
        }
        self.omega = (self.k / self.m).sqrt();
        self.x = self.x0;
        self.v = 0.0;
        self.steps = 0;
        self.a = self.acceleration();
        Ok(())
    }

    fn do_step(&mut self, _current_time: f64, step: f64) -> fmi2_export::StepResult {
        self.steps += 1;
        if self.steps == self.panic_at {
            panic!("deliberate panic in step {}", self.steps);
        }
        if self.steps == self.discard_at {
            return Err(Box::new(ModelError::Discard(format!(
                "step {} discarded: 100% %s %n %d\0after NUL",
                self.steps
            ))));
        }
        let n = (step / 1e-3).ceil().max(1.0);
        let dt = step / n;
        for _ in 0..n as u64 {
            self.v += dt * self.acceleration();
            self.x += dt * self.v;
        }
        self.a = self.acceleration();
        Ok(())
    }

    fn clone_box(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }

    fn serialize_state(&self, out: &mut StateWriter) {
        out.f64s(&[
            self.m, self.k, self.c, self.x0, self.f, self.x, self.v, self.a, self.omega,
        ]);
        out.i32(self.steps);
        out.i32(self.panic_at);
        out.i32(self.discard_at);
        out.bool(self.damping_on);
    }

    fn deserialize_state(&mut self, input: &mut StateReader<'_>) -> Result<(), ModelError> {
        let mut reals = [0.0; 9];
        input.f64s(&mut reals)?;
        [
            self.m, self.k, self.c, self.x0, self.f, self.x, self.v, self.a, self.omega,
        ] = reals;
        self.steps = input.i32()?;
        self.panic_at = input.i32()?;
        self.discard_at = input.i32()?;
        self.damping_on = input.bool()?;
        Ok(())
    }
}

/// The harness and the capturing logger come from `fmi2-conformance`.
#[allow(unused_imports)] // each test file uses a part of it
pub use fmi2_conformance::{callbacks_for, Capture, LogLine as Line, TestInstance};

/// The resource location the oscillator's instances are given.
pub const RESOURCES: &CStr = c"file:///tmp/some%20where/resources";

/// An instance of `definition` (logging on) with [`RESOURCES`], or a panic.
pub fn instance_of(definition: &'static FmuDefinition, name: &str) -> TestInstance {
    TestInstance::with_resource_location(definition, name, Some(RESOURCES))
        .unwrap_or_else(|problem| panic!("{problem}"))
}

/// An instance of the oscillator, or a panic.
pub fn oscillator(name: &str) -> TestInstance {
    instance_of(&DEFINITION, name)
}

/// What the tests read of an oscillator instance.
pub trait OscillatorOutputs {
    /// Position, velocity and acceleration, asserting success.
    fn outputs(&self) -> [f64; 3];
    /// `n` steps of `h` from `t0` (time of step k is t0 + k h), the bits of the outputs after
    /// each, asserting success.
    fn run(&self, t0: f64, h: f64, from: u32, n: u32) -> Vec<[u64; 3]>;
}

impl OscillatorOutputs for TestInstance {
    fn outputs(&self) -> [f64; 3] {
        let values = self.get_reals(&[X, V, A]).unwrap_or_else(|e| panic!("{e}"));
        [values[0], values[1], values[2]]
    }

    fn run(&self, t0: f64, h: f64, from: u32, n: u32) -> Vec<[u64; 3]> {
        (from..from + n)
            .map(|k| {
                let t = t0 + f64::from(k) * h;
                assert_eq!(
                    self.do_step(t, h),
                    fmi2Status::fmi2OK,
                    "step {k}: {:?}",
                    self.take_lines()
                );
                self.outputs().map(f64::to_bits)
            })
            .collect()
    }
}
