//! Model Exchange: the wrong-state matrix of FMI 2.0, section 3.2.3, over every state-dependent
//! call of a Model Exchange instance, the bad arguments of the Model Exchange functions and of
//! `fmi2GetDirectionalDerivative`, the Co-Simulation functions refused for it, and the
//! agreement of the state vector with the variables it is made of.

use std::ptr;

use fmi2_export::exports::*;
use fmi2_export::model_exchange::{
    fmi2CompletedIntegratorStep, fmi2EnterContinuousTimeMode, fmi2EnterEventMode,
    fmi2GetContinuousStates, fmi2GetDerivatives, fmi2GetEventIndicators,
    fmi2GetNominalsOfContinuousStates, fmi2NewDiscreteStates, fmi2SetContinuousStates,
};
use fmi2_export::sys::fmi2Status::{fmi2Error, fmi2OK};
use fmi2_export::sys::*;
use fmi2_export::{Causality, ValueReference, VariableType};

use crate::harness::TestInstance;
use crate::suite::Conformance;

/// `fmi2GetDirectionalDerivative` of one unknown along `dv` of one known, its status only.
fn raw_directional_derivative(
    instance: &TestInstance,
    unknown: ValueReference,
    known: ValueReference,
    dv: f64,
) -> fmi2Status {
    let mut out = 0.0;
    // SAFETY: one element each.
    unsafe {
        fmi2GetDirectionalDerivative(instance.component(), &unknown, 1, &known, 1, &dv, &mut out)
    }
}

/// States a Model Exchange instance is driven into.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Reach {
    Instantiated,
    Initialization,
    EventMode,
    ContinuousTime,
    Terminated,
    /// Entered by a refused `fmi2SetTime(NaN)`.
    Error,
}

const ALL: [Reach; 6] = [
    Reach::Instantiated,
    Reach::Initialization,
    Reach::EventMode,
    Reach::ContinuousTime,
    Reach::Terminated,
    Reach::Error,
];

/// A bad-argument case: what it is, the call, the texts its one error line must contain.
type Case = (
    String,
    Box<dyn Fn(&TestInstance) -> fmi2Status>,
    Vec<String>,
);

type Probe = (
    &'static str,
    Box<dyn Fn(&TestInstance) -> fmi2Status>,
    &'static [Reach],
);

impl Conformance<'_> {
    /// The continuous states and their derivatives of the table, in state-vector order.
    pub(crate) fn state_vector(&self) -> (Vec<ValueReference>, Vec<ValueReference>) {
        self.definition
            .variables
            .iter()
            .filter_map(|v| v.derivative_of.map(|state| (state, v.value_reference)))
            .unzip()
    }

    fn model_exchange_instance(&self, name: &str) -> Result<TestInstance, String> {
        TestInstance::model_exchange(self.definition, name)
    }

    fn reach_model_exchange(&self, state: Reach) -> Result<TestInstance, String> {
        let instance = self.model_exchange_instance("me-wrong-state")?;
        let t0 = self.start();
        match state {
            Reach::Instantiated => {}
            Reach::Initialization => {
                instance.expect_ok(instance.setup(t0, None), "fmi2SetupExperiment")?;
                instance.expect_ok(instance.enter(), "fmi2EnterInitializationMode")?;
            }
            Reach::EventMode => instance.initialize(t0)?,
            Reach::ContinuousTime => instance.initialize_model_exchange(t0)?,
            Reach::Terminated => {
                instance.initialize_model_exchange(t0)?;
                instance.expect_ok(instance.terminate(), "fmi2Terminate")?;
            }
            Reach::Error => {
                instance.initialize_model_exchange(t0)?;
                let status = instance.set_time(f64::NAN);
                if status != fmi2Error {
                    return Err(format!(
                        "fmi2SetTime(NaN) returned {status:?}, not fmi2Error"
                    ));
                }
            }
        }
        instance.take_lines();
        Ok(instance)
    }

    fn model_exchange_probes(&self) -> Vec<Probe> {
        use Reach::*;
        let (states, _) = self.state_vector();
        let nx = states.len();
        let t0 = self.start();
        let readable: &'static [Reach] =
            &[Initialization, EventMode, ContinuousTime, Terminated, Error];
        let mut probes: Vec<Probe> = vec![
            (
                "fmi2SetupExperiment",
                Box::new(move |i| i.setup(t0, None)),
                &[Instantiated],
            ),
            (
                "fmi2EnterInitializationMode",
                Box::new(TestInstance::enter),
                &[Instantiated],
            ),
            (
                "fmi2ExitInitializationMode",
                Box::new(TestInstance::exit),
                &[Initialization],
            ),
            (
                "fmi2SetTime",
                Box::new(move |i| i.set_time(t0)),
                &[EventMode, ContinuousTime],
            ),
            (
                "fmi2SetContinuousStates",
                Box::new(move |i| i.set_states(&vec![0.0; nx])),
                &[ContinuousTime],
            ),
            (
                "fmi2GetContinuousStates",
                // SAFETY: `x` holds `nx` elements.
                Box::new(move |i| unsafe {
                    fmi2GetContinuousStates(i.component(), vec![0.0; nx].as_mut_ptr(), nx)
                }),
                readable,
            ),
            (
                "fmi2GetDerivatives",
                // SAFETY: `dx` holds `nx` elements.
                Box::new(move |i| unsafe {
                    fmi2GetDerivatives(i.component(), vec![0.0; nx].as_mut_ptr(), nx)
                }),
                &[EventMode, ContinuousTime, Terminated, Error],
            ),
            (
                "fmi2GetNominalsOfContinuousStates",
                // SAFETY: the buffer holds `nx` elements.
                Box::new(move |i| unsafe {
                    fmi2GetNominalsOfContinuousStates(i.component(), vec![0.0; nx].as_mut_ptr(), nx)
                }),
                &[Instantiated, EventMode, ContinuousTime, Terminated, Error],
            ),
            (
                "fmi2GetEventIndicators",
                // SAFETY: no elements.
                Box::new(|i| unsafe { fmi2GetEventIndicators(i.component(), ptr::null_mut(), 0) }),
                readable,
            ),
            (
                "fmi2EnterEventMode",
                // SAFETY: a live component.
                Box::new(|i| unsafe { fmi2EnterEventMode(i.component()) }),
                &[EventMode, ContinuousTime],
            ),
            (
                "fmi2NewDiscreteStates",
                // SAFETY: a writable event info.
                Box::new(|i| unsafe {
                    fmi2NewDiscreteStates(i.component(), &mut fmi2EventInfo::default())
                }),
                &[EventMode],
            ),
            (
                "fmi2EnterContinuousTimeMode",
                // SAFETY: a live component.
                Box::new(|i| unsafe { fmi2EnterContinuousTimeMode(i.component()) }),
                &[EventMode],
            ),
            (
                "fmi2CompletedIntegratorStep",
                // SAFETY: writable flags.
                Box::new(|i| unsafe {
                    fmi2CompletedIntegratorStep(i.component(), fmi2True, &mut 0, &mut 0)
                }),
                &[ContinuousTime],
            ),
            (
                "fmi2GetDirectionalDerivative",
                // SAFETY: no elements.
                Box::new(|i| unsafe {
                    fmi2GetDirectionalDerivative(
                        i.component(),
                        ptr::null(),
                        0,
                        ptr::null(),
                        0,
                        ptr::null(),
                        ptr::null_mut(),
                    )
                }),
                &[Initialization, EventMode, ContinuousTime, Terminated],
            ),
            ("fmi2DoStep", Box::new(move |i| i.do_step(t0, 1e-3)), &[]),
            (
                "fmi2GetRealStatus",
                // SAFETY: a writable value.
                Box::new(|i| unsafe {
                    fmi2GetRealStatus(i.component(), fmi2LastSuccessfulTime, &mut 0.0)
                }),
                &[],
            ),
            (
                "fmi2Terminate",
                Box::new(TestInstance::terminate),
                &[EventMode, ContinuousTime],
            ),
            (
                "fmi2SetInteger",
                // SAFETY: no elements.
                Box::new(|i| unsafe { fmi2SetInteger(i.component(), ptr::null(), 0, ptr::null()) }),
                &[Instantiated, Initialization, EventMode],
            ),
            ("fmi2Reset", Box::new(TestInstance::reset), &ALL),
        ];
        let first = |causality: Causality| {
            self.definition
                .variables
                .iter()
                .find(|v| v.causality == causality && matches!(v.kind, VariableType::Real { .. }))
        };
        if let Some(output) = first(Causality::Output) {
            let vr = output.value_reference;
            probes.push((
                "fmi2GetReal",
                Box::new(move |i| i.get_real_vr(vr).0),
                readable,
            ));
        }
        if let Some(input) = first(Causality::Input) {
            let vr = input.value_reference;
            let value = match input.kind {
                VariableType::Real { start, .. } => start.unwrap_or(0.0),
                _ => 0.0,
            };
            probes.push((
                "fmi2SetReal",
                Box::new(move |i| i.set_real_vr(vr, value)),
                &[Instantiated, Initialization, EventMode, ContinuousTime],
            ));
        }
        probes
    }

    /// The call that must still succeed in `state` after a refused call changed nothing.
    fn still_usable_model_exchange(
        &self,
        instance: &TestInstance,
        state: Reach,
    ) -> Result<(), String> {
        let (status, what) = match state {
            Reach::Instantiated => (instance.setup(self.start(), None), "fmi2SetupExperiment"),
            Reach::Initialization => (instance.exit(), "fmi2ExitInitializationMode"),
            // SAFETY: a live component.
            Reach::EventMode => (
                unsafe { fmi2EnterContinuousTimeMode(instance.component()) },
                "fmi2EnterContinuousTimeMode",
            ),
            Reach::ContinuousTime => (instance.set_time(self.start()), "fmi2SetTime"),
            Reach::Terminated | Reach::Error => (instance.reset(), "fmi2Reset"),
        };
        instance.expect_ok(status, what)
    }

    /// The Model Exchange wrong-state matrix: allowed calls succeed without an error message,
    /// refused ones return fmi2Error with one error line starting with the function's name (in
    /// the error state naming the earlier error) and change nothing.
    pub(crate) fn model_exchange_wrong_states(&self) -> Vec<String> {
        let mut problems = Vec::new();
        for state in ALL {
            for (name, call, allowed) in self.model_exchange_probes() {
                let instance = match self.reach_model_exchange(state) {
                    Ok(instance) => instance,
                    Err(problem) => {
                        problems.push(format!("model exchange: reaching {state:?}: {problem}"));
                        continue;
                    }
                };
                let status = call(&instance);
                let errors = instance.take_errors();
                let at = format!("model exchange wrong states: {name} in {state:?}");
                if allowed.contains(&state) {
                    if status != fmi2OK || !errors.is_empty() {
                        problems.push(format!(
                            "{at} returned {status:?}, expected fmi2OK: {errors:?}"
                        ));
                    }
                    continue;
                }
                if status != fmi2Error {
                    problems.push(format!("{at} returned {status:?}, expected fmi2Error"));
                }
                let in_error = state == Reach::Error;
                match errors.as_slice() {
                    [line]
                        if line.message.starts_with(name)
                            && (!in_error || line.message.contains("earlier error")) => {}
                    _ => problems.push(format!(
                        "{at}: expected one error line starting with {name}, got {errors:?}"
                    )),
                }
                if let Err(problem) = self.still_usable_model_exchange(&instance, state) {
                    problems.push(format!("{at}: not usable afterwards: {problem}"));
                }
            }
        }
        problems
    }

    /// Bad arguments of the Model Exchange functions and of `fmi2GetDirectionalDerivative`, each
    /// refused with one line naming the argument and putting the instance into the error state
    /// (a later `fmi2SetTime` is refused naming it); the Model Exchange functions refused for a
    /// Co-Simulation instance without effect.
    pub(crate) fn model_exchange_bad_arguments(&self) -> Result<(), String> {
        let (states, derivatives) = self.state_vector();
        let nx = states.len();
        let t0 = self.start();
        let parameter = self
            .definition
            .variables
            .iter()
            .find(|v| {
                v.causality == Causality::Parameter && matches!(v.kind, VariableType::Real { .. })
            })
            .map(|v| v.value_reference);
        let input = self
            .definition
            .variables
            .iter()
            .find(|v| {
                v.causality == Causality::Input && matches!(v.kind, VariableType::Real { .. })
            })
            .map(|v| v.value_reference);
        let first_state_name = self
            .definition
            .variables
            .iter()
            .find(|v| v.value_reference == states[0])
            .map_or("?", |v| v.name);
        let mut cases: Vec<Case> = vec![
            (
                "fmi2SetContinuousStates with nx + 1".into(),
                Box::new(move |i| i.set_states(&vec![0.0; nx + 1])),
                vec![
                    "fmi2SetContinuousStates: ".into(),
                    format!("nx = {}", nx + 1),
                    format!("{nx} continuous states"),
                ],
            ),
            (
                "fmi2SetContinuousStates with NaN".into(),
                Box::new(move |i| {
                    let mut x = vec![0.0; nx];
                    x[0] = f64::NAN;
                    i.set_states(&x)
                }),
                vec![
                    "fmi2SetContinuousStates: ".into(),
                    format!("x[0] ({first_state_name}) = NaN"),
                ],
            ),
            (
                "fmi2SetContinuousStates with NULL".into(),
                // SAFETY: NULL is what is being tested.
                Box::new(move |i| unsafe {
                    fmi2SetContinuousStates(i.component(), ptr::null(), nx)
                }),
                vec!["fmi2SetContinuousStates: ".into(), "x is NULL".into()],
            ),
            (
                "fmi2GetDerivatives with nx - 1".into(),
                // SAFETY: the buffer holds `nx` elements, more than asked for.
                Box::new(move |i| unsafe {
                    fmi2GetDerivatives(i.component(), vec![0.0; nx].as_mut_ptr(), nx - 1)
                }),
                vec!["fmi2GetDerivatives: ".into(), format!("nx = {}", nx - 1)],
            ),
            (
                "fmi2GetContinuousStates with NULL".into(),
                // SAFETY: NULL is what is being tested.
                Box::new(move |i| unsafe {
                    fmi2GetContinuousStates(i.component(), ptr::null_mut(), nx)
                }),
                vec!["fmi2GetContinuousStates: ".into(), "x is NULL".into()],
            ),
            (
                "fmi2GetEventIndicators with ni = 1".into(),
                // SAFETY: one writable element.
                Box::new(|i| unsafe { fmi2GetEventIndicators(i.component(), &mut 0.0, 1) }),
                vec![
                    "fmi2GetEventIndicators: ".into(),
                    "ni = 1".into(),
                    "0 event indicators".into(),
                ],
            ),
            (
                "fmi2SetTime(inf)".into(),
                Box::new(|i| i.set_time(f64::INFINITY)),
                vec!["fmi2SetTime: ".into(), "time = inf".into()],
            ),
            (
                "fmi2CompletedIntegratorStep with NULL".into(),
                // SAFETY: NULL is what is being tested.
                Box::new(|i| unsafe {
                    fmi2CompletedIntegratorStep(i.component(), fmi2True, ptr::null_mut(), &mut 0)
                }),
                vec![
                    "fmi2CompletedIntegratorStep: ".into(),
                    "enterEventMode is NULL".into(),
                ],
            ),
            (
                "fmi2GetDirectionalDerivative of a state derivative along NaN".into(),
                {
                    let (unknown, known) = (derivatives[0], states[0]);
                    Box::new(move |i| raw_directional_derivative(i, unknown, known, f64::NAN))
                },
                vec![
                    "fmi2GetDirectionalDerivative: ".into(),
                    "dvKnown[0] = NaN".into(),
                ],
            ),
        ];
        if let Some(parameter) = parameter {
            let unknown = derivatives[0];
            cases.push((
                "fmi2GetDirectionalDerivative with respect to a parameter".into(),
                Box::new(move |i| raw_directional_derivative(i, unknown, parameter, 1.0)),
                vec![
                    "fmi2GetDirectionalDerivative: ".into(),
                    format!("vKnown_ref[0] = {parameter}"),
                ],
            ));
        }
        if let Some(input) = input {
            cases.push((
                "fmi2GetDirectionalDerivative of an input".into(),
                Box::new(move |i| raw_directional_derivative(i, input, input, 1.0)),
                vec![
                    "fmi2GetDirectionalDerivative: ".into(),
                    format!("vUnknown_ref[0] = {input}"),
                ],
            ));
        }
        for (what, call, needles) in &cases {
            let instance = self.model_exchange_instance("me-bad-arguments")?;
            instance.initialize_model_exchange(t0)?;
            instance.take_lines();
            let status = call(&instance);
            let needles: Vec<&str> = needles.iter().map(String::as_str).collect();
            Self::refused(&instance, status, what, &needles)?;
            let status = instance.set_time(t0);
            Self::refused(
                &instance,
                status,
                &format!("fmi2SetTime after {what}"),
                &["fmi2SetTime: ", "earlier error"],
            )?;
            instance.expect_ok(instance.reset(), &format!("fmi2Reset after {what}"))?;
            instance.initialize_model_exchange(t0)?;
        }
        // A Co-Simulation instance refuses the Model Exchange functions and stays usable.
        let cs = self.instance("cs-refuses-me")?;
        cs.initialize(t0)?;
        cs.take_lines();
        let status = cs.set_time(t0);
        Self::refused(
            &cs,
            status,
            "fmi2SetTime of a Co-Simulation instance",
            &["fmi2SetTime: ", "Model Exchange only"],
        )?;
        cs.expect_ok(
            cs.do_step(t0, self.step_size),
            "fmi2DoStep after the refused fmi2SetTime",
        )?;
        Ok(())
    }

    /// The state vector is the state variables: `fmi2GetContinuousStates` reads what
    /// `fmi2GetReal` reads for them, `fmi2GetDerivatives` what it reads for the state
    /// derivatives, also after `fmi2SetContinuousStates`; the nominals are positive.
    pub(crate) fn model_exchange_state_vector(&self) -> Result<(), String> {
        let (states, derivatives) = self.state_vector();
        let nx = states.len();
        let instance = self.model_exchange_instance("me-state-vector")?;
        instance.initialize_model_exchange(self.start())?;
        let check = |when: &str| -> Result<(), String> {
            let x = instance.states(nx)?;
            let dx = instance.derivatives(nx)?;
            let (x_real, dx_real) = (
                instance.get_reals(&states)?,
                instance.get_reals(&derivatives)?,
            );
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            if bits(&x) != bits(&x_real) || bits(&dx) != bits(&dx_real) {
                return Err(format!(
                    "{when}: fmi2GetContinuousStates {x:?} / fmi2GetDerivatives {dx:?} differ from fmi2GetReal {x_real:?} / {dx_real:?}"
                ));
            }
            Ok(())
        };
        check("after initialization")?;
        let mut x = instance.states(nx)?;
        for (k, value) in x.iter_mut().enumerate() {
            *value += 1e-3 * (k as f64 + 1.0) * value.abs().max(1e-3);
        }
        instance.expect_ok(instance.set_states(&x), "fmi2SetContinuousStates")?;
        if instance.states(nx)? != x {
            return Err("fmi2GetContinuousStates does not return the states just set".into());
        }
        check("after fmi2SetContinuousStates")?;
        let nominals = instance.nominals(nx)?;
        if nominals.iter().any(|n| !(n.is_finite() && *n > 0.0)) {
            return Err(format!("nominals {nominals:?} are not all finite and > 0"));
        }
        Ok(())
    }
}
