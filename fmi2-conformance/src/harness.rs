//! [`TestInstance`]: one instance of an FMU built on fmi2-export, made and driven through the
//! exported C functions exactly as an importer calls them, with its captured log; and
//! [`FmuState`], a saved state freed on drop.

use std::ffi::{CStr, CString};
use std::ptr;

use fmi2_export::exports::*;
use fmi2_export::sys::fmi2Status::{fmi2Error, fmi2OK};
use fmi2_export::sys::*;
use fmi2_export::{FmuDefinition, ValueReference, Variable};

use crate::capture::{callbacks_for, Capture, LogLine};

/// The variable of `definition` called `name`.
pub fn variable(definition: &FmuDefinition, name: &str) -> Result<&'static Variable, String> {
    let variables: &'static [Variable] = definition.variables;
    variables.iter().find(|v| v.name == name).ok_or_else(|| {
        format!(
            "{} declares no variable named {name:?}",
            definition.model_identifier
        )
    })
}

/// One FMU instance created through `fmi2Instantiate` (logging on), with its logger; freed by
/// `fmi2FreeInstance` on drop. The helpers return the `fmi2Status` of the call (the `_vr`
/// forms and the state-machine calls) or, by name, a `Result` whose error names the call, its
/// status and the messages logged.
pub struct TestInstance {
    definition: &'static FmuDefinition,
    component: fmi2Component,
    capture: Box<Capture>,
}

impl TestInstance {
    /// Instantiates `definition` as Co-Simulation with its GUID and logging on.
    pub fn new(definition: &'static FmuDefinition, name: &str) -> Result<Self, String> {
        Self::with_resource_location(definition, name, None)
    }

    /// Instantiates `definition` as Model Exchange with its GUID and logging on.
    pub fn model_exchange(definition: &'static FmuDefinition, name: &str) -> Result<Self, String> {
        Self::instantiate(definition, name, None, fmi2ModelExchange)
    }

    /// As [`TestInstance::new`], with `fmuResourceLocation` (NULL when `None`).
    pub fn with_resource_location(
        definition: &'static FmuDefinition,
        name: &str,
        resource_location: Option<&CStr>,
    ) -> Result<Self, String> {
        Self::instantiate(definition, name, resource_location, fmi2CoSimulation)
    }

    fn instantiate(
        definition: &'static FmuDefinition,
        name: &str,
        resource_location: Option<&CStr>,
        fmu_type: fmi2Type,
    ) -> Result<Self, String> {
        let capture = Box::<Capture>::default();
        let callbacks = callbacks_for(&capture);
        let name = CString::new(name).map_err(|e| format!("instance name {name:?}: {e}"))?;
        let guid = CString::new(definition.guid)
            .map_err(|e| format!("guid {:?}: {e}", definition.guid))?;
        // SAFETY: valid strings and callbacks; the capture outlives the instance (dropped after
        // `fmi2FreeInstance` in `Drop`), and the layer copies the callback struct.
        let component = unsafe {
            fmi2_export::instantiate(
                definition,
                name.as_ptr(),
                fmu_type,
                guid.as_ptr(),
                resource_location.map_or(ptr::null(), CStr::as_ptr),
                &callbacks,
                fmi2False,
                fmi2True,
            )
        };
        if component.is_null() {
            return Err(format!(
                "fmi2Instantiate of {} returned NULL: {:?}",
                definition.model_identifier,
                capture.take()
            ));
        }
        Ok(TestInstance {
            definition,
            component,
            capture,
        })
    }

    /// The definition this instance was made of.
    pub fn definition(&self) -> &'static FmuDefinition {
        self.definition
    }

    /// The raw component, for calling the C functions directly.
    pub fn component(&self) -> fmi2Component {
        self.component
    }

    /// Every message so far, emptying the record.
    pub fn take_lines(&self) -> Vec<LogLine> {
        self.capture.take()
    }

    /// The messages of status Error or Fatal so far, emptying the record of all messages.
    pub fn take_errors(&self) -> Vec<LogLine> {
        self.take_lines()
            .into_iter()
            .filter(|l| matches!(l.status, fmi2Error | fmi2Status::fmi2Fatal))
            .collect()
    }

    /// `Ok` for `fmi2OK`; otherwise an error naming `what`, the status and the messages logged.
    pub fn expect_ok(&self, status: fmi2Status, what: &str) -> Result<(), String> {
        if status == fmi2OK {
            Ok(())
        } else {
            Err(format!(
                "{what} returned {status:?}: {:?}",
                self.take_lines()
            ))
        }
    }

    /// The value reference of the variable called `name`.
    pub fn vr(&self, name: &str) -> Result<ValueReference, String> {
        variable(self.definition, name).map(|v| v.value_reference)
    }

    /// `fmi2SetupExperiment` without tolerance, with an optional stop time.
    pub fn setup(&self, start: f64, stop: Option<f64>) -> fmi2Status {
        let (defined, stop) = stop.map_or((fmi2False, 0.0), |s| (fmi2True, s));
        // SAFETY: a live component.
        unsafe { fmi2SetupExperiment(self.component, fmi2False, 0.0, start, defined, stop) }
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter(&self) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { fmi2EnterInitializationMode(self.component) }
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit(&self) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { fmi2ExitInitializationMode(self.component) }
    }

    /// Setup (no stop time), enter and exit initialization mode.
    pub fn initialize(&self, start: f64) -> Result<(), String> {
        self.initialize_until(start, None)
    }

    /// Setup with an optional stop time, enter and exit initialization mode.
    pub fn initialize_until(&self, start: f64, stop: Option<f64>) -> Result<(), String> {
        self.expect_ok(
            self.setup(start, stop),
            &format!("fmi2SetupExperiment(start = {start:?})"),
        )?;
        self.expect_ok(self.enter(), "fmi2EnterInitializationMode")?;
        self.expect_ok(self.exit(), "fmi2ExitInitializationMode")
    }

    /// Model Exchange: setup, enter and exit initialization mode, the (empty) event iteration
    /// and continuous-time mode.
    pub fn initialize_model_exchange(&self, start: f64) -> Result<(), String> {
        self.initialize(start)?;
        let mut info = fmi2EventInfo::default();
        // SAFETY: a live component and a writable event info.
        let status = unsafe {
            fmi2_export::model_exchange::fmi2NewDiscreteStates(self.component, &mut info)
        };
        self.expect_ok(status, "fmi2NewDiscreteStates")?;
        if info != fmi2EventInfo::default() {
            return Err(format!(
                "fmi2NewDiscreteStates reported {info:?}, expected nothing to do"
            ));
        }
        // SAFETY: a live component.
        let status =
            unsafe { fmi2_export::model_exchange::fmi2EnterContinuousTimeMode(self.component) };
        self.expect_ok(status, "fmi2EnterContinuousTimeMode")
    }

    /// `fmi2SetTime`.
    pub fn set_time(&self, time: f64) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { fmi2_export::model_exchange::fmi2SetTime(self.component, time) }
    }

    /// `fmi2SetContinuousStates` of `x`.
    pub fn set_states(&self, x: &[f64]) -> fmi2Status {
        // SAFETY: `x` holds `x.len()` elements.
        unsafe {
            fmi2_export::model_exchange::fmi2SetContinuousStates(
                self.component,
                x.as_ptr(),
                x.len(),
            )
        }
    }

    /// `fmi2GetContinuousStates` of `nx` states.
    pub fn states(&self, nx: usize) -> Result<Vec<f64>, String> {
        let mut x = vec![f64::NAN; nx];
        // SAFETY: `x` holds `nx` elements.
        let status = unsafe {
            fmi2_export::model_exchange::fmi2GetContinuousStates(self.component, x.as_mut_ptr(), nx)
        };
        self.expect_ok(status, "fmi2GetContinuousStates")?;
        Ok(x)
    }

    /// `fmi2GetDerivatives` of `nx` states.
    pub fn derivatives(&self, nx: usize) -> Result<Vec<f64>, String> {
        let mut dx = vec![f64::NAN; nx];
        // SAFETY: `dx` holds `nx` elements.
        let status = unsafe {
            fmi2_export::model_exchange::fmi2GetDerivatives(self.component, dx.as_mut_ptr(), nx)
        };
        self.expect_ok(status, "fmi2GetDerivatives")?;
        Ok(dx)
    }

    /// `fmi2GetNominalsOfContinuousStates` of `nx` states.
    pub fn nominals(&self, nx: usize) -> Result<Vec<f64>, String> {
        let mut nominals = vec![f64::NAN; nx];
        // SAFETY: `nominals` holds `nx` elements.
        let status = unsafe {
            fmi2_export::model_exchange::fmi2GetNominalsOfContinuousStates(
                self.component,
                nominals.as_mut_ptr(),
                nx,
            )
        };
        self.expect_ok(status, "fmi2GetNominalsOfContinuousStates")?;
        Ok(nominals)
    }

    /// `fmi2GetDirectionalDerivative` of `unknowns` along `dv_known` of `knowns`.
    pub fn directional_derivative(
        &self,
        unknowns: &[ValueReference],
        knowns: &[ValueReference],
        dv_known: &[f64],
    ) -> Result<Vec<f64>, String> {
        if knowns.len() != dv_known.len() {
            return Err(format!(
                "{} knowns but {} values",
                knowns.len(),
                dv_known.len()
            ));
        }
        let mut dv_unknown = vec![f64::NAN; unknowns.len()];
        // SAFETY: each slice holds the number of elements passed with it.
        let status = unsafe {
            fmi2GetDirectionalDerivative(
                self.component,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                dv_known.as_ptr(),
                dv_unknown.as_mut_ptr(),
            )
        };
        self.expect_ok(
            status,
            &format!("fmi2GetDirectionalDerivative({unknowns:?}, {knowns:?})"),
        )?;
        Ok(dv_unknown)
    }

    /// `fmi2DoStep(tc, h)` without discarding earlier steps.
    pub fn do_step(&self, tc: f64, h: f64) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { fmi2DoStep(self.component, tc, h, fmi2False) }
    }

    /// `fmi2Reset`.
    pub fn reset(&self) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { fmi2Reset(self.component) }
    }

    /// `fmi2Terminate`.
    pub fn terminate(&self) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { fmi2Terminate(self.component) }
    }

    /// `fmi2SetReal` of one value.
    pub fn set_real_vr(&self, vr: ValueReference, value: f64) -> fmi2Status {
        // SAFETY: one element each.
        unsafe { fmi2SetReal(self.component, &vr, 1, &value) }
    }

    /// `fmi2GetReal` of one value, NaN unless written.
    pub fn get_real_vr(&self, vr: ValueReference) -> (fmi2Status, f64) {
        let mut value = f64::NAN;
        // SAFETY: one element each.
        let status = unsafe { fmi2GetReal(self.component, &vr, 1, &mut value) };
        (status, value)
    }

    /// `fmi2SetInteger` of one value.
    pub fn set_integer_vr(&self, vr: ValueReference, value: i32) -> fmi2Status {
        // SAFETY: one element each.
        unsafe { fmi2SetInteger(self.component, &vr, 1, &value) }
    }

    /// `fmi2GetInteger` of one value, `i32::MIN` unless written.
    pub fn get_integer_vr(&self, vr: ValueReference) -> (fmi2Status, i32) {
        let mut value = i32::MIN;
        // SAFETY: one element each.
        let status = unsafe { fmi2GetInteger(self.component, &vr, 1, &mut value) };
        (status, value)
    }

    /// `fmi2SetBoolean` of one value.
    pub fn set_boolean_vr(&self, vr: ValueReference, value: bool) -> fmi2Status {
        let value = if value { fmi2True } else { fmi2False };
        // SAFETY: one element each.
        unsafe { fmi2SetBoolean(self.component, &vr, 1, &value) }
    }

    /// `fmi2GetBoolean` of one value, -1 unless written.
    pub fn get_boolean_vr(&self, vr: ValueReference) -> (fmi2Status, fmi2Boolean) {
        let mut value = -1;
        // SAFETY: one element each.
        let status = unsafe { fmi2GetBoolean(self.component, &vr, 1, &mut value) };
        (status, value)
    }

    /// `fmi2GetReal` of many value references at once.
    pub fn get_reals(&self, vrs: &[ValueReference]) -> Result<Vec<f64>, String> {
        let mut values = vec![f64::NAN; vrs.len()];
        // SAFETY: both slices hold `vrs.len()` elements.
        let status =
            unsafe { fmi2GetReal(self.component, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        self.expect_ok(status, &format!("fmi2GetReal({vrs:?})"))?;
        Ok(values)
    }

    /// `fmi2SetReal` of the variable called `name`.
    pub fn set_real(&self, name: &str, value: f64) -> Result<(), String> {
        let status = self.set_real_vr(self.vr(name)?, value);
        self.expect_ok(status, &format!("fmi2SetReal({name} = {value:?})"))
    }

    /// `fmi2GetReal` of the variable called `name`.
    pub fn get_real(&self, name: &str) -> Result<f64, String> {
        let (status, value) = self.get_real_vr(self.vr(name)?);
        self.expect_ok(status, &format!("fmi2GetReal({name})"))?;
        Ok(value)
    }

    /// `fmi2SetInteger` of the variable called `name`.
    pub fn set_integer(&self, name: &str, value: i32) -> Result<(), String> {
        let status = self.set_integer_vr(self.vr(name)?, value);
        self.expect_ok(status, &format!("fmi2SetInteger({name} = {value})"))
    }

    /// `fmi2GetInteger` of the variable called `name`.
    pub fn get_integer(&self, name: &str) -> Result<i32, String> {
        let (status, value) = self.get_integer_vr(self.vr(name)?);
        self.expect_ok(status, &format!("fmi2GetInteger({name})"))?;
        Ok(value)
    }

    /// `fmi2SetBoolean` of the variable called `name`.
    pub fn set_boolean(&self, name: &str, value: bool) -> Result<(), String> {
        let status = self.set_boolean_vr(self.vr(name)?, value);
        self.expect_ok(status, &format!("fmi2SetBoolean({name} = {value})"))
    }

    /// `fmi2GetBoolean` of the variable called `name`.
    pub fn get_boolean(&self, name: &str) -> Result<bool, String> {
        let (status, value) = self.get_boolean_vr(self.vr(name)?);
        self.expect_ok(status, &format!("fmi2GetBoolean({name})"))?;
        Ok(value != fmi2False)
    }

    /// `fmi2GetFMUstate` into a new state.
    pub fn get_state(&self) -> Result<FmuState<'_>, String> {
        let mut raw: fmi2FMUstate = ptr::null_mut();
        // SAFETY: a live component and a slot holding NULL.
        let status = unsafe { fmi2GetFMUstate(self.component, &mut raw) };
        self.expect_ok(status, "fmi2GetFMUstate")?;
        Ok(FmuState { owner: self, raw })
    }

    /// `fmi2SetFMUstate` with a state of this FMU (from any of its instances).
    pub fn set_state(&self, state: &FmuState<'_>) -> fmi2Status {
        // SAFETY: a live state of this layer.
        unsafe { fmi2SetFMUstate(self.component, state.raw) }
    }

    /// `fmi2SerializedFMUstateSize` and `fmi2SerializeFMUstate`.
    pub fn serialize(&self, state: &FmuState<'_>) -> Result<Vec<u8>, String> {
        let mut size = 0;
        // SAFETY: a live state and a writable size.
        let status = unsafe { fmi2SerializedFMUstateSize(self.component, state.raw, &mut size) };
        self.expect_ok(status, "fmi2SerializedFMUstateSize")?;
        let mut bytes = vec![0u8; size];
        // SAFETY: `bytes` holds `size` bytes.
        let status = unsafe {
            fmi2SerializeFMUstate(self.component, state.raw, bytes.as_mut_ptr().cast(), size)
        };
        self.expect_ok(status, &format!("fmi2SerializeFMUstate(size = {size})"))?;
        Ok(bytes)
    }

    /// `fmi2SerializeFMUstate` with a buffer of `size` bytes, for size checks.
    pub fn serialize_with_size(&self, state: &FmuState<'_>, size: usize) -> fmi2Status {
        let mut bytes = vec![0u8; size];
        // SAFETY: `bytes` holds `size` bytes.
        unsafe { fmi2SerializeFMUstate(self.component, state.raw, bytes.as_mut_ptr().cast(), size) }
    }

    /// `fmi2DeSerializeFMUstate` into a new state owned by this instance.
    pub fn deserialize(&self, bytes: &[u8]) -> Result<FmuState<'_>, String> {
        let mut raw: fmi2FMUstate = ptr::null_mut();
        // SAFETY: `bytes` holds `bytes.len()` bytes; the slot holds NULL.
        let status = unsafe {
            fmi2DeSerializeFMUstate(self.component, bytes.as_ptr().cast(), bytes.len(), &mut raw)
        };
        self.expect_ok(
            status,
            &format!("fmi2DeSerializeFMUstate({} bytes)", bytes.len()),
        )?;
        Ok(FmuState { owner: self, raw })
    }
}

impl Drop for TestInstance {
    fn drop(&mut self) {
        // SAFETY: the component is live and freed exactly once.
        unsafe { fmi2FreeInstance(self.component) };
        self.component = ptr::null_mut();
    }
}

/// A saved FMU state, freed through its owner's `fmi2FreeFMUstate` on drop.
pub struct FmuState<'a> {
    owner: &'a TestInstance,
    raw: fmi2FMUstate,
}

impl FmuState<'_> {
    /// The raw state, for calling the C functions directly.
    pub fn raw(&self) -> fmi2FMUstate {
        self.raw
    }
}

impl Drop for FmuState<'_> {
    fn drop(&mut self) {
        // SAFETY: a live state of the owner's FMU, freed exactly once.
        unsafe { fmi2FreeFMUstate(self.owner.component, &mut self.raw) };
    }
}
