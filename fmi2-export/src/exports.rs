//! The exported C functions of FMI 2.0 Co-Simulation (all but `fmi2Instantiate`, which each FMU
//! crate defines in one line through [`instantiate`]); the Model Exchange functions are in
//! [`crate::model_exchange`].
//!
//! Every function checks its component pointer (NULL, then the instance tag), translates the C
//! arguments into slices and values with NULL checks, and runs the operation of
//! [`crate::instance::Instance`] inside `catch_unwind`: a panic never crosses the C ABI, it is
//! logged, answered with `fmi2Fatal` and leaves the instance in the fatal state. A refused call
//! is logged as one line naming the function and the offending argument.
//!
//! Parameter and constant names follow the C headers.
//!
//! # Safety
//!
//! Every exported function but the two version queries is `unsafe`: its `# Safety` section is
//! the FMI 2.0 calling convention for its arguments, which the importer promises. The component
//! `c` is NULL or a pointer that `fmi2Instantiate` returned and `fmi2FreeInstance` has not yet
//! freed; an array argument of `n` elements is NULL only for `n = 0`, or points to `n` valid,
//! aligned elements (writable for an output) that nothing else uses during the call; a single
//! value is NULL or valid (writable for an output); a string is NULL or NUL-terminated; an FMU
//! state is NULL or one this layer handed out and not yet freed.
//!
//! On that promise the layer checks the rest before it dereferences anything: `guard` refuses a
//! NULL `c` and one whose instance tag is wrong (a freed or foreign pointer caught as far as a
//! tag can catch it; the tag differs between libraries, so that a component of another FMU
//! built on this layer is foreign too) and every call after a fatal error; `input` and `output` refuse NULL for a
//! non-empty array and a length whose bytes do not fit in one slice, and only then make the
//! slice; `single` refuses NULL; `saved_state` refuses NULL and a state of another FMU. So each
//! `unsafe` block's SAFETY comment below only names the pointer arguments it passes and which of
//! these helpers needs the caller's promise for them.
#![allow(non_snake_case, non_upper_case_globals)]

use std::any::Any;
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

use crate::definition::FmuDefinition;
use crate::fmu_state::SavedState;
use crate::fsm::{Call, FsmState, Interface};
use crate::instance::{Instance, Outcome, Refusal};
use crate::logging::{self, category_of, Logger, LOG_STATUS_ERROR, LOG_STATUS_FATAL};
use crate::sys::*;
use crate::uri::resource_path;
use crate::vr_index::UNROLLED;

/// The text of a panic payload.
fn panic_text(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic without a message".to_string()
    }
}

/// The instance behind `c`, unless `c` is NULL or obviously no instance of this layer.
///
/// # Safety
/// `c` must be NULL or a pointer returned by [`instantiate`] and not yet freed.
unsafe fn instance<'a>(c: fmi2Component) -> Option<&'a mut Instance> {
    // SAFETY: `c` is NULL or came from `instantiate` and is not freed (this function's contract),
    // so it is NULL or points to a live, aligned `Instance`; `as_mut` maps NULL to `None`.
    let instance = unsafe { c.cast::<Instance>().as_mut()? };
    instance.has_valid_tag().then_some(instance)
}

/// Runs `body` on the instance behind `c` with the checks and panic handling described in the
/// module documentation. The passing path is a few tests; the refusals are logged out of line.
///
/// # Safety
/// As for [`instance`].
#[inline(always)]
pub(crate) unsafe fn guard(
    c: fmi2Component,
    function: &str,
    body: impl FnOnce(&mut Instance) -> Outcome,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance, as this function's caller promises; `instance` needs
    // no more.
    let Some(instance) = (unsafe { self::instance(c) }) else {
        return fmi2Status::fmi2Error;
    };
    if instance.state() == FsmState::Fatal {
        return after_fatal(instance, function);
    }
    match catch_unwind(AssertUnwindSafe(|| body(&mut *instance))) {
        Ok(Ok(())) => fmi2Status::fmi2OK,
        Ok(Err(refusal)) => refused(instance, function, refusal),
        Err(payload) => panicked(instance, function, payload),
    }
}

/// Any call after a fatal error: logged and answered with `fmi2Fatal`.
#[cold]
#[inline(never)]
fn after_fatal(instance: &Instance, function: &str) -> fmi2Status {
    let message = format!("{function}: not allowed after a fatal error");
    instance
        .logger
        .emit(fmi2Status::fmi2Fatal, LOG_STATUS_FATAL, &message);
    fmi2Status::fmi2Fatal
}

/// A refused call: logged, and the instance put into the error state where the refusal calls
/// for it.
#[cold]
#[inline(never)]
fn refused(instance: &mut Instance, function: &str, refusal: Refusal) -> fmi2Status {
    let message = format!("{function}: {}", refusal.message);
    if refusal.status == fmi2Status::fmi2Error && refusal.enters_error_state {
        instance.enter_error_state(&message);
    }
    instance
        .logger
        .log(refusal.status, category_of(refusal.status), &message);
    refusal.status
}

/// A panic of the model: the instance becomes unusable, the panic is logged and answered with
/// `fmi2Fatal`. The payload is taken (and dropped) here, so that the caller keeps nothing of it
/// across the call: its passing path saves no registers for the panic's.
#[cold]
#[inline(never)]
fn panicked(instance: &mut Instance, function: &str, payload: Box<dyn Any + Send>) -> fmi2Status {
    instance.mark_fatal();
    let message = format!("{function}: the model panicked: {}", panic_text(&*payload));
    instance
        .logger
        .emit(fmi2Status::fmi2Fatal, LOG_STATUS_FATAL, &message);
    fmi2Status::fmi2Fatal
}

/// Whether `n` elements of `T` fit in one slice (at most `isize::MAX` bytes).
#[inline(always)]
fn fits<T>(n: usize) -> bool {
    n <= isize::MAX as usize / size_of::<T>().max(1)
}

/// The refusal of an array argument `name` of `n` elements that is NULL or too long.
#[cold]
#[inline(never)]
fn bad_array(name: &str, n: usize, null: bool) -> Refusal {
    if null {
        Refusal::error(format!("{name} is NULL for {n} elements"))
    } else {
        Refusal::error(format!("{name} cannot hold {n} elements"))
    }
}

/// `n` elements at `ptr` as a slice; NULL is fine only for `n == 0`.
///
/// # Safety
/// A non-NULL `ptr` must point to `n` valid, aligned elements.
#[inline(always)]
pub(crate) unsafe fn input<'a, T>(ptr: *const T, n: usize, name: &str) -> Outcome<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() || !fits::<T>(n) {
        return Err(bad_array(name, n, ptr.is_null()));
    }
    // SAFETY: `ptr` is not NULL, `n` elements fit in one slice (`fits`), and the caller promises
    // `n` valid, aligned elements there.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// Mutable counterpart of [`input`].
///
/// # Safety
/// A non-NULL `ptr` must point to `n` valid, aligned, writable elements.
#[inline(always)]
pub(crate) unsafe fn output<'a, T>(ptr: *mut T, n: usize, name: &str) -> Outcome<&'a mut [T]> {
    if n == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() || !fits::<T>(n) {
        return Err(bad_array(name, n, ptr.is_null()));
    }
    // SAFETY: as in `input`; the caller also promises the elements are writable and not otherwise
    // borrowed.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// Whether an array argument of `n` elements of `A` and one of `n` elements of `B` need no
/// other check than their pointers: `n` at least 1 and `n` elements of each fit in one slice
/// ([`fits`]; for `n = 0` the wrapped `n - 1` is `usize::MAX`). One comparison on the passing
/// path of a Get or Set.
#[inline(always)]
fn plain_length<A, B>(n: usize) -> bool {
    n.wrapping_sub(1) < isize::MAX as usize / size_of::<A>().max(size_of::<B>()).max(1)
}

/// Whether the arrays of a Get or Set of `n` values are those of its passing path: `n` from 1
/// to [`UNROLLED`] (whose elements fit in a slice) and neither pointer NULL; everything else
/// goes to [`get_arrays`] or [`set_arrays`]. One test of the length, which the jump on it in
/// [`Remembered::read_in_place`](crate::vr_index::Remembered::read_in_place) shares.
#[inline(always)]
fn short_arrays<T>(vr: *const fmi2ValueReference, n: usize, value: *const T) -> bool {
    n.wrapping_sub(1) < UNROLLED && !vr.is_null() && !value.is_null()
}

/// The value-reference and value arrays of a Get of `n` values (`vr` read, `value` written):
/// the checks of [`input`] and then [`output`], with their refusals, made in one test of the
/// length and one of each pointer when they pass.
///
/// # Safety
/// As for [`input`] and [`output`].
#[inline(always)]
unsafe fn get_arrays<'a, T>(
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut T,
) -> Outcome<(&'a [fmi2ValueReference], &'a mut [T])> {
    if plain_length::<fmi2ValueReference, T>(n) && !vr.is_null() && !value.is_null() {
        // SAFETY: non-NULL, and `n` elements of each fit in a slice (the caller promises
        // they are valid).
        return Ok(unsafe {
            (
                std::slice::from_raw_parts(vr, n),
                std::slice::from_raw_parts_mut(value, n),
            )
        });
    }
    // SAFETY: the caller's promise, which `input` and `output` need.
    Ok(unsafe { (input(vr, n, "vr")?, output(value, n, "value")?) })
}

/// The arrays of a Set of `n` values (both read), as [`get_arrays`].
///
/// # Safety
/// As for [`input`].
#[inline(always)]
unsafe fn set_arrays<'a, T>(
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const T,
) -> Outcome<(&'a [fmi2ValueReference], &'a [T])> {
    if plain_length::<fmi2ValueReference, T>(n) && !vr.is_null() && !value.is_null() {
        // SAFETY: as for `get_arrays`.
        return Ok(unsafe {
            (
                std::slice::from_raw_parts(vr, n),
                std::slice::from_raw_parts(value, n),
            )
        });
    }
    // SAFETY: the caller's promise, which `input` needs.
    Ok(unsafe { (input(vr, n, "vr")?, input(value, n, "value")?) })
}

/// The single value at `ptr`, which must not be NULL.
///
/// # Safety
/// A non-NULL `ptr` must be valid for writes.
pub(crate) unsafe fn single<'a, T>(ptr: *mut T, name: &str) -> Outcome<&'a mut T> {
    // SAFETY: the caller promises a non-NULL `ptr` is valid for writes; `as_mut` maps NULL to
    // `None`.
    unsafe { ptr.as_mut() }.ok_or_else(|| Refusal::error(format!("{name} is NULL")))
}

/// A C string argument as UTF-8 text; `None` for NULL.
///
/// # Safety
/// A non-NULL `s` must be NUL-terminated.
unsafe fn text<'a>(s: fmi2String, name: &str) -> Outcome<Option<&'a str>> {
    if s.is_null() {
        return Ok(None);
    }
    // SAFETY: `s` is not NULL (tested above) and, by the caller's contract, NUL-terminated.
    unsafe { CStr::from_ptr(s) }
        .to_str()
        .map(Some)
        .map_err(|_| Refusal::error(format!("{name} is not UTF-8")))
}

/// The saved state behind `state`, if it is one of `definition`'s.
///
/// # Safety
/// `state` must be NULL or a pointer produced by this layer's `fmi2GetFMUstate` or
/// `fmi2DeSerializeFMUstate` and not yet freed.
unsafe fn saved_state<'a>(
    state: fmi2FMUstate,
    definition: &FmuDefinition,
    name: &str,
) -> Outcome<&'a mut SavedState> {
    // SAFETY: `state` is NULL or a live `SavedState` of this layer (the caller's contract);
    // `as_mut` maps NULL to `None`.
    let saved = unsafe { state.cast::<SavedState>().as_mut() }
        .ok_or_else(|| Refusal::error(format!("{name} is NULL")))?;
    if !saved.belongs_to(definition) {
        return Err(Refusal::error(format!(
            "{name} is no FMU state of {}",
            definition.model_identifier
        )));
    }
    Ok(saved)
}

/// Stores `new` at `*slot`: in a fresh allocation that `instance` owns when `*slot` is NULL, in
/// place otherwise.
///
/// # Safety
/// As for [`saved_state`], for `*slot`.
unsafe fn store_state(
    slot: &mut fmi2FMUstate,
    new: SavedState,
    instance: &mut Instance,
) -> Outcome {
    if slot.is_null() {
        *slot = instance.states.adopt(new).as_ptr().cast();
    } else {
        // SAFETY: `*slot` is not NULL here and, by this function's contract, a live state of this
        // layer.
        *unsafe { saved_state(*slot, instance.definition, "*FMUstate")? } = new;
    }
    Ok(())
}

/// `fmi2Instantiate` for the FMU `definition`. Refuses (logs through the importer's logger when
/// there is one, and returns NULL) a NULL or blank instance name, a GUID other than
/// `definition.guid`, NULL callbacks or logger, and `fmi2ModelExchange` for a definition without
/// state derivatives (Co-Simulation only). `fmuResourceLocation`
/// may be NULL; otherwise it is decoded as a `file` URI and kept with the instance (an
/// undecodable one is reported as a warning and ignored, since nothing here reads resources).
///
/// Each FMU crate exports it with one macro call, [`export_fmi2_instantiate!`](crate::export_fmi2_instantiate):
///
/// ```no_run
/// # use fmi2_export::{FmuDefinition, Model, ModelError, ValueReference, VariableAccess, DefaultExperiment, StateWriter, StateReader, STANDARD_LOG_CATEGORIES};
/// # #[derive(Clone)] struct Empty;
/// # impl VariableAccess for Empty {
/// #     fn get_real(&self, _: ValueReference) -> Option<f64> { None }
/// #     fn set_real(&mut self, _: ValueReference, _: f64) -> bool { false }
/// #     fn get_integer(&self, _: ValueReference) -> Option<i32> { None }
/// #     fn set_integer(&mut self, _: ValueReference, _: i32) -> bool { false }
/// #     fn get_boolean(&self, _: ValueReference) -> Option<bool> { None }
/// #     fn set_boolean(&mut self, _: ValueReference, _: bool) -> bool { false }
/// # }
/// # impl Model for Empty {
/// #     fn initialize(&mut self, _: f64) -> Result<(), ModelError> { Ok(()) }
/// #     fn do_step(&mut self, _: f64, _: f64) -> fmi2_export::StepResult { Ok(()) }
/// #     fn clone_box(&self) -> Box<dyn Model> { Box::new(self.clone()) }
/// #     fn serialize_state(&self, _: &mut StateWriter) {}
/// #     fn deserialize_state(&mut self, _: &mut StateReader<'_>) -> Result<(), ModelError> { Ok(()) }
/// # }
/// static DEFINITION: FmuDefinition = FmuDefinition {
/// #   model_identifier: "empty", model_name: "Empty", description: "", guid: "{0}",
/// #   version: "0", variables: &[], log_categories: STANDARD_LOG_CATEGORIES,
/// #   default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 1.0, tolerance: 1e-6, step_size: 1e-3 },
///     // ...
///     new_model: || Box::new(Empty),
/// };
/// fmi2_export::export_fmi2_instantiate!(DEFINITION);
/// ```
///
/// # Safety
/// The arguments must be what the FMI 2.0 standard promises: NULL or NUL-terminated strings,
/// and `functions` NULL or pointing to callbacks that stay callable until `fmi2FreeInstance`.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate(
    definition: &'static FmuDefinition,
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    fmu_resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    // SAFETY: `functions` is NULL or points to the importer's callbacks (this function's contract);
    // `as_ref` maps NULL to `None`.
    let Some(functions) = (unsafe { functions.as_ref() }).copied() else {
        return ptr::null_mut();
    };
    if functions.logger.is_none() {
        return ptr::null_mut();
    }
    let raw_name = if instance_name.is_null() {
        c""
    } else {
        // SAFETY: `instance_name` is not NULL here and, by the FMI 2.0 contract, NUL-terminated.
        unsafe { CStr::from_ptr(instance_name) }
    };
    let refuse = |message: String| {
        logging::emit(
            functions.logger,
            functions.componentEnvironment,
            raw_name,
            fmi2Status::fmi2Error,
            LOG_STATUS_ERROR,
            &format!("fmi2Instantiate: {message}"),
        );
        ptr::null_mut()
    };
    let result = catch_unwind(AssertUnwindSafe(|| -> Result<fmi2Component, String> {
        // SAFETY: `instance_name` is NULL or NUL-terminated (this function's contract).
        let name = match unsafe { text(instance_name, "instanceName") } {
            Ok(Some(name)) if !name.trim().is_empty() => name,
            Ok(_) => return Err("instanceName is NULL or blank".into()),
            Err(refusal) => return Err(refusal.message),
        };
        let interface = match fmu_type {
            fmi2CoSimulation => Interface::CoSimulation,
            fmi2ModelExchange => Interface::ModelExchange,
            other => return Err(format!("fmuType {other} is no fmi2Type")),
        };
        // SAFETY: `fmu_guid` is NULL or NUL-terminated (this function's contract).
        let guid = unsafe { text(fmu_guid, "fmuGUID") }.map_err(|r| r.message)?;
        if guid != Some(definition.guid) {
            let given = guid.map_or_else(|| "NULL".to_string(), |g| format!("{g:?}"));
            return Err(format!(
                "fmuGUID {given} does not match the model description's guid {:?}",
                definition.guid
            ));
        }
        let logger = Logger::new(
            functions.logger,
            functions.componentEnvironment,
            name,
            definition.log_categories,
            logging_on != fmi2False,
        );
        // SAFETY: `fmu_resource_location` is NULL or NUL-terminated (this function's contract).
        let uri = unsafe { text(fmu_resource_location, "fmuResourceLocation") };
        // An undecodable URI, one that is not UTF-8 included (a URI is ASCII), is ignored.
        let decoded = match uri {
            Ok(None | Some("")) => Ok(None),
            Ok(Some(uri)) => resource_path(uri).map(Some),
            Err(refusal) => Err(refusal.message),
        };
        let resources = decoded.unwrap_or_else(|why| {
            logger.log(
                fmi2Status::fmi2Warning,
                logging::LOG_STATUS_WARNING,
                &format!("fmi2Instantiate: fmuResourceLocation ignored: {why}"),
            );
            None
        });
        let instance = Instance::new(
            definition,
            interface,
            logger,
            resources,
            visible != fmi2False,
        )?;
        Ok(Box::into_raw(Box::new(instance)).cast())
    }));
    match result {
        Ok(Ok(component)) => component,
        Ok(Err(message)) => refuse(message),
        Err(payload) => refuse(format!("the model panicked: {}", panic_text(&*payload))),
    }
}

/// `fmi2GetTypesPlatform`: `"default"`.
#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    fmi2TypesPlatform.as_ptr()
}

/// `fmi2GetVersion`: `"2.0"`.
#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    fmi2Version.as_ptr()
}

/// `fmi2SetDebugLogging`.
///
/// # Safety
/// FMI 2.0 calling conventions (valid component, `nCategories` valid strings).
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); `categories` holds
    // `nCategories` pointers, each NULL or NUL-terminated, which `input` and `text` need.
    unsafe {
        guard(c, "fmi2SetDebugLogging", |i| {
            let pointers = input(categories, nCategories, "categories")?;
            let mut names = Vec::with_capacity(pointers.len());
            for (k, &p) in pointers.iter().enumerate() {
                let name = text(p, "category")?
                    .ok_or_else(|| Refusal::error(format!("categories[{k}] is NULL")))?;
                names.push(name);
            }
            i.set_debug_logging(loggingOn != fmi2False, &names)
        })
    }
}

/// `fmi2FreeInstance`: NULL or a foreign pointer does nothing. Frees, with the instance, every
/// FMU state it handed out that was not freed with `fmi2FreeFMUstate` (the instance owns them).
///
/// # Safety
/// `c` must be NULL or an instance not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    // SAFETY: `c` is NULL or an instance not yet freed (this function's contract).
    let Some(instance) = (unsafe { instance(c) }) else {
        return;
    };
    // The tag is cleared before the importer's logger runs: a logger that calls back into the
    // FMU with this component (fmi2FreeInstance again, say) finds no instance, instead of
    // freeing it under this call, which then freed it a second time.
    instance.clear_tag();
    let held = instance.states.len();
    if held > 0 {
        let message = format!("fmi2FreeInstance: frees the {held} FMU state(s) still held");
        instance
            .logger
            .log(fmi2Status::fmi2OK, logging::LOG_EVENTS, &message);
    }
    // SAFETY: `c` is the live instance just found, made by `Box::into_raw` in `instantiate`; its
    // tag is cleared so no later call takes it for an instance.
    let boxed = unsafe { Box::from_raw(c.cast::<Instance>()) };
    // A model whose destructor panics must not unwind into C; the memory is released either way.
    let _ = catch_unwind(AssertUnwindSafe(move || drop(boxed)));
}

/// `fmi2SetupExperiment`.
///
/// # Safety
/// `c` must be NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    let tolerance = (toleranceDefined != fmi2False).then_some(tolerance);
    let stop = (stopTimeDefined != fmi2False).then_some(stopTime);
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); no pointer arguments.
    unsafe {
        guard(c, "fmi2SetupExperiment", |i| {
            i.setup_experiment(tolerance, startTime, stop)
        })
    }
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// `c` must be NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); no pointer arguments.
    unsafe {
        guard(
            c,
            "fmi2EnterInitializationMode",
            Instance::enter_initialization_mode,
        )
    }
}

/// `fmi2ExitInitializationMode`: the model computes its initial state.
///
/// # Safety
/// `c` must be NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); no pointer arguments.
    unsafe {
        guard(
            c,
            "fmi2ExitInitializationMode",
            Instance::exit_initialization_mode,
        )
    }
}

/// `fmi2Terminate`.
///
/// # Safety
/// `c` must be NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); no pointer arguments.
    unsafe { guard(c, "fmi2Terminate", Instance::terminate) }
}

/// `fmi2Reset`.
///
/// # Safety
/// `c` must be NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); no pointer arguments.
    unsafe { guard(c, "fmi2Reset", Instance::reset) }
}

/// `fmi2GetReal`.
///
/// # Safety
/// `vr` and `value` must hold `nvr` elements (or be NULL with `nvr == 0`).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); `vr` and `value` hold `nvr`
    // elements each, which `from_raw_parts` (for a short array) and `get_arrays` need.
    unsafe {
        guard(c, "fmi2GetReal", |i| {
            if short_arrays(vr, nvr, value.cast_const())
                && i.get_real_in_place(
                    std::slice::from_raw_parts(vr, nvr),
                    std::slice::from_raw_parts_mut(value, nvr),
                )
            {
                return Ok(());
            }
            get_real_checked(i, vr, nvr, value)
        })
    }
}

/// `fmi2GetReal` but for its passing path: the checks of the arrays, then
/// [`Instance::get_real_checked`].
///
/// # Safety
/// As for [`fmi2GetReal`].
#[inline(never)]
unsafe fn get_real_checked(
    i: &mut Instance,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> Outcome {
    // The state first: a call the state does not allow changes nothing, whatever its arrays.
    i.require(Call::GetValues)?;
    // SAFETY: `vr` and `value` hold `nvr` elements each, which `get_arrays` needs.
    let (vrs, values) = unsafe { get_arrays(vr, nvr, value)? };
    i.get_real_checked(vrs, values)
}

/// `fmi2GetInteger`.
///
/// # Safety
/// As for [`fmi2GetReal`].
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); `vr` and `value` hold `nvr`
    // elements each, which `get_arrays` needs.
    unsafe {
        guard(c, "fmi2GetInteger", |i| {
            i.require(Call::GetValues)?;
            let (vrs, values) = get_arrays(vr, nvr, value)?;
            i.get_integer(vrs, values)
        })
    }
}

/// `fmi2GetBoolean`.
///
/// # Safety
/// As for [`fmi2GetReal`].
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); `vr` and `value` hold `nvr`
    // elements each, which `get_arrays` needs.
    unsafe {
        guard(c, "fmi2GetBoolean", |i| {
            i.require(Call::GetValues)?;
            let (vrs, values) = get_arrays(vr, nvr, value)?;
            i.get_boolean(vrs, values)
        })
    }
}

/// `fmi2GetString`: no variable is a String, so any value reference is an error.
///
/// # Safety
/// As for [`fmi2GetReal`].
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); `vr` and `value` hold `nvr`
    // elements each, which `input` and `output` need.
    unsafe {
        guard(c, "fmi2GetString", |i| {
            i.require(Call::GetValues)?;
            let vrs = input(vr, nvr, "vr")?;
            output(value, nvr, "value")?;
            i.get_string(vrs)
        })
    }
}

/// `fmi2SetReal`.
///
/// # Safety
/// `vr` and `value` must hold `nvr` elements (or be NULL with `nvr == 0`).
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); `vr` and `value` hold `nvr`
    // elements each, which `from_raw_parts` (for a short array) and `set_arrays` need.
    unsafe {
        guard(c, "fmi2SetReal", |i| {
            if short_arrays(vr, nvr, value)
                && i.set_real_in_place(
                    std::slice::from_raw_parts(vr, nvr),
                    std::slice::from_raw_parts(value, nvr),
                )
            {
                return Ok(());
            }
            set_real_checked(i, vr, nvr, value)
        })
    }
}

/// `fmi2SetReal` but for its passing path: the checks of the arrays, then
/// [`Instance::set_real_checked`].
///
/// # Safety
/// As for [`fmi2SetReal`].
#[inline(never)]
unsafe fn set_real_checked(
    i: &mut Instance,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> Outcome {
    // The state first, as for a Get.
    i.require(Call::SetReal)?;
    // SAFETY: `vr` and `value` hold `nvr` elements each, which `set_arrays` needs.
    let (vrs, values) = unsafe { set_arrays(vr, nvr, value)? };
    i.set_real_checked(vrs, values)
}

/// `fmi2SetInteger`.
///
/// # Safety
/// As for [`fmi2SetReal`].
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); `vr` and `value` hold `nvr`
    // elements each, which `set_arrays` needs.
    unsafe {
        guard(c, "fmi2SetInteger", |i| {
            i.require(Call::SetValues)?;
            let (vrs, values) = set_arrays(vr, nvr, value)?;
            i.set_integer(vrs, values)
        })
    }
}

/// `fmi2SetBoolean`.
///
/// # Safety
/// As for [`fmi2SetReal`].
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); `vr` and `value` hold `nvr`
    // elements each, which `set_arrays` needs.
    unsafe {
        guard(c, "fmi2SetBoolean", |i| {
            i.require(Call::SetValues)?;
            let (vrs, values) = set_arrays(vr, nvr, value)?;
            i.set_boolean(vrs, values)
        })
    }
}

/// `fmi2SetString`: no variable is a String, so any value reference is an error.
///
/// # Safety
/// As for [`fmi2SetReal`].
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); `vr` and `value` hold `nvr`
    // elements each, which `input` needs.
    unsafe {
        guard(c, "fmi2SetString", |i| {
            i.require(Call::SetValues)?;
            let vrs = input(vr, nvr, "vr")?;
            input(value, nvr, "value")?;
            i.set_string(vrs)
        })
    }
}

/// `fmi2GetFMUstate`: allocates when `*FMUstate` is NULL, overwrites the given state otherwise.
///
/// # Safety
/// `FMUstate` must be NULL or point to NULL or to a state of this FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); `FMUstate` is NULL or
    // writable, `*FMUstate` NULL or a state of this FMU, which `single` and `store_state` need.
    unsafe {
        guard(c, "fmi2GetFMUstate", |i| {
            i.require(Call::GetFmuState)?;
            let slot = single(FMUstate, "FMUstate")?;
            let saved = i.capture_state()?;
            store_state(slot, saved, i)
        })
    }
}

/// `fmi2SetFMUstate`.
///
/// # Safety
/// `FMUstate` must be NULL or a state of this FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); `FMUstate` is NULL or a
    // state of this FMU, which `saved_state` needs.
    unsafe {
        guard(c, "fmi2SetFMUstate", |i| {
            let saved = saved_state(FMUstate, i.definition, "FMUstate")?;
            i.restore_state(saved)
        })
    }
}

/// `fmi2FreeFMUstate`: NULL (or a pointer to NULL) does nothing; sets `*FMUstate` to NULL.
///
/// # Safety
/// `FMUstate` must be NULL or point to NULL or to a state of this FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: `FMUstate` is not NULL (tested first) and, by this function's contract, points to a
    // readable `fmi2FMUstate`.
    if FMUstate.is_null() || unsafe { (*FMUstate).is_null() } {
        return fmi2Status::fmi2OK;
    }
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); `*FMUstate` is a state of
    // this FMU, which `saved_state` needs, and writable.
    unsafe {
        guard(c, "fmi2FreeFMUstate", |i| {
            i.require(Call::FreeFmuState)?;
            let saved = saved_state(*FMUstate, i.definition, "*FMUstate")?;
            if !i.states.free(ptr::from_mut(saved)) {
                return Err(Refusal::error(
                    "*FMUstate is no live state of this instance (a state is freed by the instance that made it)",
                ));
            }
            *FMUstate = ptr::null_mut();
            Ok(())
        })
    }
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// `FMUstate` must be NULL or a state of this FMU; `size` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); `FMUstate` is NULL or a
    // state of this FMU, `size` NULL or writable, which `saved_state` and `single` need.
    unsafe {
        guard(c, "fmi2SerializedFMUstateSize", |i| {
            i.require(Call::SerializeFmuState)?;
            let saved = saved_state(FMUstate, i.definition, "FMUstate")?;
            *single(size, "size")? = saved.serialize(i.definition).len();
            Ok(())
        })
    }
}

/// `fmi2SerializeFMUstate`: `size` must be exactly what `fmi2SerializedFMUstateSize` said.
///
/// # Safety
/// `serializedState` must hold `size` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); `FMUstate` is NULL or a
    // state of this FMU, `serializedState` holds `size` writable bytes, which `saved_state` and
    // `output` need.
    unsafe {
        guard(c, "fmi2SerializeFMUstate", |i| {
            i.require(Call::SerializeFmuState)?;
            let saved = saved_state(FMUstate, i.definition, "FMUstate")?;
            let bytes = saved.serialize(i.definition);
            if size != bytes.len() {
                return Err(Refusal::error(format!(
                    "size = {size}, but the serialized state takes {} bytes",
                    bytes.len()
                )));
            }
            let buffer = output(serializedState.cast::<u8>(), size, "serializedState")?;
            buffer.copy_from_slice(&bytes);
            Ok(())
        })
    }
}

/// `fmi2DeSerializeFMUstate`: checks magic, format version, model, GUID, size and the payload
/// checksum exactly.
///
/// # Safety
/// `serializedState` must hold `size` bytes; `FMUstate` must be NULL or point to NULL or to a
/// state of this FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); `serializedState` holds
    // `size` bytes, `FMUstate` is NULL or points to NULL or a state of this FMU, which `input`,
    // `single` and `store_state` need.
    unsafe {
        guard(c, "fmi2DeSerializeFMUstate", |i| {
            i.require(Call::DeSerializeFmuState)?;
            let bytes = input(serializedState.cast::<u8>(), size, "serializedState")?;
            let slot = single(FMUstate, "FMUstate")?;
            let saved = SavedState::deserialize(i.definition, bytes).map_err(Refusal::error)?;
            store_state(slot, saved, i)
        })
    }
}

/// `fmi2GetDirectionalDerivative`, of both interfaces: exact derivatives of the state
/// derivatives and Real outputs with respect to the continuous states and Real inputs for a
/// table with state derivatives, refused otherwise (`providesDirectionalDerivative="false"`);
/// see [`crate::instance::Instance::get_directional_derivative`].
///
/// # Safety
/// `vUnknown_ref` and `dvUnknown` must hold `nUnknown` elements, `vKnown_ref` and `dvKnown`
/// `nKnown` (or be NULL for 0).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: the caller's promise is the one that function's `# Safety` asks for.
    unsafe {
        crate::model_exchange::fmi2GetDirectionalDerivative(
            c,
            vUnknown_ref,
            nUnknown,
            vKnown_ref,
            nKnown,
            dvKnown,
            dvUnknown,
        )
    }
}

/// Describes orders below 1, which are invalid for the derivative functions.
fn invalid_orders(vrs: &[fmi2ValueReference], orders: &[fmi2Integer]) -> String {
    vrs.iter()
        .zip(orders)
        .filter(|(_, &o)| o < 1)
        .map(|(vr, o)| {
            format!("; order {o} for value reference {vr} is invalid (orders start at 1)")
        })
        .collect()
}

/// `fmi2SetRealInputDerivatives`: not supported (`canInterpolateInputs="false"`).
///
/// # Safety
/// `vr`, `order` and `value` must hold `nvr` elements (or be NULL with `nvr == 0`).
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); `vr`, `order` and `value`
    // hold `nvr` elements each, which `input` needs.
    unsafe {
        guard(c, "fmi2SetRealInputDerivatives", |i| {
            i.require(Call::SetRealInputDerivatives)?;
            let vrs = input(vr, nvr, "vr")?;
            let orders = input(order, nvr, "order")?;
            input(value, nvr, "value")?;
            Err(Refusal::error(format!(
                "input derivatives are not supported (canInterpolateInputs=\"false\"){}",
                invalid_orders(vrs, orders)
            )))
        })
    }
}

/// `fmi2GetRealOutputDerivatives`: not supported (`maxOutputDerivativeOrder="0"`).
///
/// # Safety
/// `vr`, `order` and `value` must hold `nvr` elements (or be NULL with `nvr == 0`).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); `vr`, `order` and `value`
    // hold `nvr` elements each, which `input` and `output` need.
    unsafe {
        guard(c, "fmi2GetRealOutputDerivatives", |i| {
            i.require(Call::GetRealOutputDerivatives)?;
            let vrs = input(vr, nvr, "vr")?;
            let orders = input(order, nvr, "order")?;
            output(value, nvr, "value")?;
            Err(Refusal::error(format!(
                "output derivatives are not provided (maxOutputDerivativeOrder=\"0\"){}",
                invalid_orders(vrs, orders)
            )))
        })
    }
}

/// `fmi2DoStep`. `noSetFMUStatePriorToCurrentPoint` is ignored: every state stays restorable.
///
/// # Safety
/// `c` must be NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    let _ = noSetFMUStatePriorToCurrentPoint;
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); no pointer arguments.
    unsafe {
        guard(c, "fmi2DoStep", |i| {
            i.do_step(currentCommunicationPoint, communicationStepSize)
        })
    }
}

/// `fmi2CancelStep`: always an error, steps are never asynchronous.
///
/// # Safety
/// `c` must be NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); no pointer arguments.
    unsafe { guard(c, "fmi2CancelStep", |i| i.cancel_step()) }
}

/// `fmi2GetStatus`: no kind has an `fmi2Status` value here (`fmi2Discard`).
///
/// # Safety
/// `value` must be NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); `value` is NULL or
    // writable, which `single` needs.
    unsafe {
        guard(c, "fmi2GetStatus", |i| {
            i.require(Call::GetStatus)?;
            let slot = single(value, "value")?;
            *slot = i.get_status(s)?;
            Ok(())
        })
    }
}

/// `fmi2GetRealStatus`: answers `fmi2LastSuccessfulTime`.
///
/// # Safety
/// `value` must be NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); `value` is NULL or
    // writable, which `single` needs.
    unsafe {
        guard(c, "fmi2GetRealStatus", |i| {
            i.require(Call::GetStatus)?;
            let slot = single(value, "value")?;
            *slot = i.get_real_status(s)?;
            Ok(())
        })
    }
}

/// `fmi2GetIntegerStatus`: no kind has an Integer value (`fmi2Discard`).
///
/// # Safety
/// `value` must be NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); `value` is NULL or
    // writable, which `single` needs.
    unsafe {
        guard(c, "fmi2GetIntegerStatus", |i| {
            i.require(Call::GetStatus)?;
            let slot = single(value, "value")?;
            *slot = i.get_integer_status(s)?;
            Ok(())
        })
    }
}

/// `fmi2GetBooleanStatus`: answers `fmi2Terminated`.
///
/// # Safety
/// `value` must be NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); `value` is NULL or
    // writable, which `single` needs.
    unsafe {
        guard(c, "fmi2GetBooleanStatus", |i| {
            i.require(Call::GetStatus)?;
            let slot = single(value, "value")?;
            *slot = if i.get_boolean_status(s)? {
                fmi2True
            } else {
                fmi2False
            };
            Ok(())
        })
    }
}

/// `fmi2GetStringStatus`: no kind has a String value (`fmi2Discard`).
///
/// # Safety
/// `value` must be NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module docs, `# Safety`); `value` is NULL or
    // writable, which `single` needs.
    unsafe {
        guard(c, "fmi2GetStringStatus", |i| {
            i.require(Call::GetStatus)?;
            single(value, "value")?;
            i.get_string_status(s)
        })
    }
}
