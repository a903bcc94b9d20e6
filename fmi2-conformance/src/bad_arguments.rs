//! Bad arguments: non-finite parameters and inputs, NULL pointers, unknown value references,
//! bad step sizes and communication points, NULL components and states.

use std::ptr;

use fmi2_export::exports::*;
use fmi2_export::sys::fmi2Status::{fmi2Error, fmi2OK};
use fmi2_export::sys::*;
use fmi2_export::{Causality, ValueReference, VariableType};

use crate::harness::{FmuState, TestInstance};
use crate::suite::Conformance;

impl Conformance<'_> {
    /// An unknown value reference: 9999, or one past the largest declared.
    fn unknown_vr(&self) -> ValueReference {
        let declared = |vr| {
            self.definition
                .variables
                .iter()
                .any(|v| v.value_reference == vr)
        };
        if declared(9999) {
            self.definition
                .variables
                .iter()
                .map(|v| v.value_reference)
                .max()
                .map_or(0, |m| m.saturating_add(1))
        } else {
            9999
        }
    }

    /// After a refused call: the instance is in the error state (a DoStep is refused, naming
    /// the earlier error, docs/fmi.md), and `saved` (or, for `None`, fmi2Reset) makes it usable.
    fn in_error_state(
        &self,
        instance: &TestInstance,
        what: &str,
        saved: Option<&FmuState<'_>>,
    ) -> Result<(), String> {
        let status = instance.do_step(self.start(), self.step_size);
        let needles = ["fmi2DoStep: ", "earlier error"];
        let after = format!("fmi2DoStep after {what}");
        Self::refused(instance, status, &after, &needles)?;
        match saved {
            Some(state) => instance.expect_ok(
                instance.set_state(state),
                &format!("fmi2SetFMUstate after {what}"),
            ),
            None => instance.expect_ok(instance.reset(), &format!("fmi2Reset after {what}")),
        }
    }

    /// Bad arguments of `fmi2SetupExperiment` (a tolerance that is not finite and positive, a
    /// start time that is not finite, a stop time that is not finite or before the start) are
    /// refused with one error line naming the value as it reads back (`-1e-300`, not hundreds
    /// of digits) and put the instance into the error state, which fmi2Reset leaves.
    fn setup_arguments_refused(&self) -> Result<(), String> {
        let instance = self.instance("setup-arguments")?;
        let none = f64::NAN;
        for (tolerance, start, stop, needle) in [
            (
                Some(f64::NAN),
                0.0,
                None,
                "tolerance = NaN must be finite and > 0",
            ),
            (
                Some(0.0),
                0.0,
                None,
                "tolerance = 0.0 must be finite and > 0",
            ),
            (
                Some(-1e-300),
                0.0,
                None,
                "tolerance = -1e-300 must be finite and > 0",
            ),
            (None, f64::INFINITY, None, "startTime = inf is not finite"),
            (None, f64::NAN, None, "startTime = NaN is not finite"),
            (None, 0.0, Some(f64::NAN), "stopTime = NaN must be finite"),
            (
                None,
                1.0,
                Some(0.5),
                "stopTime = 0.5 must be finite and not before startTime = 1.0",
            ),
            (None, 0.0, Some(-1e300), "stopTime = -1e300 must be finite"),
        ] {
            let (tolerance_defined, tol) = tolerance.map_or((fmi2False, none), |t| (fmi2True, t));
            let (stop_defined, stop_time) = stop.map_or((fmi2False, none), |t| (fmi2True, t));
            // SAFETY: the live component of `instance`; no pointer arguments.
            let status = unsafe {
                fmi2SetupExperiment(
                    instance.component(),
                    tolerance_defined,
                    tol,
                    start,
                    stop_defined,
                    stop_time,
                )
            };
            let what = format!(
                "fmi2SetupExperiment(tolerance {tolerance:?}, start {start:?}, stop {stop:?})"
            );
            Self::refused(&instance, status, &what, &["fmi2SetupExperiment: ", needle])?;
            self.in_error_state(&instance, &what, None)?;
        }
        Ok(())
    }

    /// Extreme values that a Set may accept (each Real parameter and Real input, one at a
    /// time, at `+-f64::MAX`, `+-1e300`, `+-5e-324`, `+-1e-300`, `-1` and `-0`, set while
    /// instantiated), then initialization, three steps of the default size with every Real
    /// output read after each: no call is answered with `fmi2Fatal` (a panic of the model)
    /// nor with a status outside `fmi2OK`, `fmi2Warning`, `fmi2Discard` and `fmi2Error`. An
    /// extreme value may well be refused or make a step fail; it must not bring the instance
    /// down.
    pub(crate) fn extreme_values(&self) -> Result<(), String> {
        const EXTREMES: [f64; 10] = [
            f64::MAX,
            -f64::MAX,
            1e300,
            -1e300,
            5e-324,
            -5e-324,
            1e-300,
            -1e-300,
            -1.0,
            -0.0,
        ];
        let (outputs, _) = self.outputs();
        let settable = self.definition.variables.iter().filter(|v| {
            matches!(v.causality, Causality::Parameter | Causality::Input)
                && matches!(v.kind, VariableType::Real { .. })
                && v.variability != fmi2_export::Variability::Constant
                && v.effective_initial() != Some(fmi2_export::Initial::Calculated)
        });
        for v in settable {
            for value in EXTREMES {
                let instance = self.instance("extreme")?;
                let what = format!("{} = {value:?}", v.name);
                let mut statuses = vec![(
                    "fmi2SetReal",
                    instance.set_real_vr(v.value_reference, value),
                )];
                statuses.push(("fmi2SetupExperiment", instance.setup(self.start(), None)));
                statuses.push(("fmi2EnterInitializationMode", instance.enter()));
                statuses.push(("fmi2ExitInitializationMode", instance.exit()));
                for k in 0..3 {
                    let tc = self.start() + f64::from(k) * self.step_size;
                    statuses.push(("fmi2DoStep", instance.do_step(tc, self.step_size)));
                    let mut values = vec![0.0; outputs.len()];
                    // SAFETY: the live component of `instance`; both arrays hold
                    // `outputs.len()` elements.
                    let status = unsafe {
                        fmi2GetReal(
                            instance.component(),
                            outputs.as_ptr(),
                            outputs.len(),
                            values.as_mut_ptr(),
                        )
                    };
                    statuses.push(("fmi2GetReal", status));
                }
                let answered = |s: &fmi2Status| {
                    matches!(
                        s,
                        fmi2Status::fmi2OK
                            | fmi2Status::fmi2Warning
                            | fmi2Status::fmi2Discard
                            | fmi2Error
                    )
                };
                if let Some((call, status)) = statuses.iter().find(|(_, s)| !answered(s)) {
                    let fatal: Vec<_> = instance.take_errors();
                    return Err(format!(
                        "with {what}: {call} returned {status:?}: {fatal:?}"
                    ));
                }
            }
        }
        Ok(())
    }

    /// A step whose end `tc + h` overflows to infinity (from `startTime = f64::MAX`, with and
    /// without a stop time) is refused naming the end, before the model runs, and puts the
    /// instance into the error state: accepted, it made the expected communication point
    /// infinite, which every later `tc` then matched.
    fn step_to_infinity_refused(&self) -> Result<(), String> {
        let far = self.instance("step-to-infinity")?;
        for stop in [None, Some(f64::MAX)] {
            far.initialize_until(f64::MAX, stop)?;
            let status = far.do_step(f64::MAX, f64::MAX);
            let what = format!("fmi2DoStep(tc = f64::MAX, h = f64::MAX), stopTime {stop:?}");
            Self::refused(&far, status, &what, &["fmi2DoStep: ", "ends at inf"])?;
            let status = far.do_step(0.0, self.step_size);
            Self::refused(
                &far,
                status,
                &format!("fmi2DoStep after {what}"),
                &["earlier error"],
            )?;
            far.expect_ok(far.reset(), &format!("fmi2Reset after {what}"))?;
        }
        Ok(())
    }

    /// Every bad argument refused with one error line naming the function and the culprit,
    /// putting the instance into the error state (left by a restored state or a reset), and
    /// nothing changed by it.
    pub(crate) fn bad_arguments(&self) -> Result<(), String> {
        let instance = self.instance("bad-arguments")?;
        // Non-finite parameters are refused at Set, naming the parameter.
        for v in self.definition.variables {
            if v.causality == Causality::Parameter && matches!(v.kind, VariableType::Real { .. }) {
                for bad in [f64::NAN, f64::INFINITY] {
                    let status = instance.set_real_vr(v.value_reference, bad);
                    let what = format!("fmi2SetReal({} = {bad:?}) when instantiated", v.name);
                    Self::refused(&instance, status, &what, &["fmi2SetReal", v.name])?;
                    self.in_error_state(&instance, &what, None)?;
                }
            }
        }
        self.setup_arguments_refused()?;
        instance.initialize(self.start())?;
        let saved = instance.get_state()?;
        let unknown = self.unknown_vr();
        let unknown_text = format!("unknown value reference {unknown}");
        let c = instance.component();
        let (mut real, mut int) = (0.0, 0);
        let u = &unknown_text;
        let check = |what: &str, status: fmi2Status, needles: &[&str]| {
            Self::refused(&instance, status, what, needles)?;
            self.in_error_state(&instance, what, Some(&saved))
        };
        // Each call below passes the live component `c` of `instance` (alive until the end of
        // this function) and nvr = 1; each pointer that is not NULL on purpose points to one
        // element on this stack frame, writable where the function writes.
        // SAFETY: `vr` is NULL on purpose (the layer must refuse it before reading); `value`
        // is one writable f64.
        let status = unsafe { fmi2GetReal(c, ptr::null(), 1, &mut real) };
        check("fmi2GetReal(vr NULL)", status, &["fmi2GetReal", "vr"])?;
        // SAFETY: `vr` is one value reference; `value` is NULL on purpose (the layer must
        // refuse it before writing).
        let status = unsafe { fmi2GetReal(c, &unknown, 1, ptr::null_mut()) };
        check("fmi2GetReal(value NULL)", status, &["fmi2GetReal", "value"])?;
        // SAFETY: `vr` is one value reference; `value` is NULL on purpose (the layer must
        // refuse it before reading).
        let status = unsafe { fmi2SetReal(c, &unknown, 1, ptr::null()) };
        check("fmi2SetReal(value NULL)", status, &["fmi2SetReal", "value"])?;
        // SAFETY: `vr` is one value reference, unknown on purpose; `value` is one writable f64.
        let status = unsafe { fmi2GetReal(c, &unknown, 1, &mut real) };
        check("fmi2GetReal(unknown vr)", status, &["fmi2GetReal", u])?;
        // SAFETY: `vr` is one value reference, unknown on purpose; `value` is one f64.
        let status = unsafe { fmi2SetReal(c, &unknown, 1, &0.0) };
        check("fmi2SetReal(unknown vr)", status, &["fmi2SetReal", u])?;
        // SAFETY: `vr` is one value reference, unknown on purpose; `value` is one writable
        // fmi2Integer.
        let status = unsafe { fmi2GetInteger(c, &unknown, 1, &mut int) };
        check("fmi2GetInteger(unknown vr)", status, &["fmi2GetInteger", u])?;
        // SAFETY: `vr` is one value reference, unknown on purpose; `value` is one fmi2Integer.
        let status = unsafe { fmi2SetInteger(c, &unknown, 1, &0) };
        check("fmi2SetInteger(unknown vr)", status, &["fmi2SetInteger", u])?;
        // SAFETY: `vr` is one value reference, unknown on purpose; `value` is one writable
        // fmi2Boolean.
        let status = unsafe { fmi2GetBoolean(c, &unknown, 1, &mut int) };
        check("fmi2GetBoolean(unknown vr)", status, &["fmi2GetBoolean", u])?;
        // SAFETY: `vr` is one value reference, unknown on purpose; `value` is one fmi2Boolean.
        let status = unsafe { fmi2SetBoolean(c, &unknown, 1, &0) };
        check("fmi2SetBoolean(unknown vr)", status, &["fmi2SetBoolean", u])?;
        // Non-finite inputs are refused naming the input, and leave its value unchanged.
        for v in self.definition.variables {
            if v.causality != Causality::Input || !matches!(v.kind, VariableType::Real { .. }) {
                continue;
            }
            let before = instance.get_real(v.name)?;
            let named = format!("({})", v.name);
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let status = instance.set_real_vr(v.value_reference, bad);
                let what = format!("fmi2SetReal({} = {bad:?})", v.name);
                Self::refused(&instance, status, &what, &["fmi2SetReal: ", &named])?;
                // Read in the error state, where the Get functions are allowed for debugging.
                let after = instance.get_real(v.name)?;
                if after.to_bits() != before.to_bits() {
                    return Err(format!(
                        "{} changed from {before:?} to {after:?} by a refused Set",
                        v.name
                    ));
                }
                self.in_error_state(&instance, &what, Some(&saved))?;
            }
        }
        // Bad step sizes and communication points are refused, naming the value, and change
        // nothing.
        let (t0, h) = (self.start(), self.step_size);
        for (tc, step) in [
            (t0, 0.0),
            (t0, -h),
            (t0, f64::NAN),
            (t0, f64::INFINITY),
            (t0 + 10.0 * h, h),
            (t0 - h, h),
            (f64::NAN, h),
        ] {
            let status = instance.do_step(tc, step);
            let what = format!("fmi2DoStep(tc = {tc:?}, h = {step:?})");
            let named = if step.is_finite() && step > 0.0 {
                format!("currentCommunicationPoint = {tc:?}")
            } else {
                format!("communicationStepSize = {step:?}")
            };
            check(&what, status, &["fmi2DoStep: ", &named])?;
        }
        instance.expect_ok(
            instance.do_step(t0, h),
            "fmi2DoStep at the right point after refusals and restored states",
        )?;
        let status = instance.do_step(t0, h);
        let expected = format!("expected communication point is {:?}", t0 + h);
        let what = "fmi2DoStep repeated at the point just left";
        Self::refused(&instance, status, what, &["fmi2DoStep: ", &expected])?;
        self.step_to_infinity_refused()?;
        // The outputs below are read in the error state this refusal entered.
        // After the refused Sets and the step, every Real output is finite.
        for v in self.definition.variables {
            if v.causality == Causality::Output && matches!(v.kind, VariableType::Real { .. }) {
                let value = instance.get_real(v.name)?;
                if !value.is_finite() {
                    return Err(format!("output {} is {value:?} after the refusals", v.name));
                }
            }
        }
        // NULL components and states are harmless.
        // SAFETY: the NULL components and NULL states are what is tested (the layer must
        // check them before any dereference); `c` is the live component of `instance`.
        unsafe {
            fmi2FreeInstance(ptr::null_mut());
            if fmi2DoStep(ptr::null_mut(), t0, h, fmi2False) != fmi2Error {
                return Err("fmi2DoStep(NULL component) is not fmi2Error".into());
            }
            if fmi2FreeFMUstate(c, ptr::null_mut()) != fmi2OK {
                return Err("fmi2FreeFMUstate(NULL) is not fmi2OK".into());
            }
            if fmi2SetFMUstate(c, ptr::null_mut()) != fmi2Error {
                return Err("fmi2SetFMUstate(NULL) is not fmi2Error".into());
            }
        }
        instance.take_lines();
        Ok(())
    }
}
