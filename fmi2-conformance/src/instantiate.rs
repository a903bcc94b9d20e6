//! The check of an FMU crate's own exported `fmi2Instantiate`.

use std::ffi::{CStr, CString};
use std::ptr;

use fmi2_export::exports::*;
use fmi2_export::sys::fmi2Status::fmi2Error;
use fmi2_export::sys::*;
use fmi2_export::FmuDefinition;

use crate::capture::{callbacks_for, Capture};

/// The signature of `fmi2Instantiate`, the one function each FMU crate exports itself.
pub type InstantiateFn = unsafe extern "C" fn(
    fmi2String,
    fmi2Type,
    fmi2String,
    fmi2String,
    *const fmi2CallbackFunctions,
    fmi2Boolean,
    fmi2Boolean,
) -> fmi2Component;

/// Checks an FMU crate's own exported `fmi2Instantiate` (`instantiate`) for `definition`: a
/// wrong GUID gives NULL and one log line naming `fmuGUID`, and the right one gives an instance
/// in the instantiated state (fmi2DoStep refused as not allowed). Returns what failed.
pub fn exported_instantiate_problems(
    definition: &FmuDefinition,
    instantiate: InstantiateFn,
) -> Vec<String> {
    let mut problems = Vec::new();
    let capture = Capture::default();
    let callbacks = callbacks_for(&capture);
    let Ok(guid) = CString::new(definition.guid) else {
        return vec![format!("GUID {:?} holds a NUL byte", definition.guid)];
    };
    // SAFETY: valid strings and callbacks that outlive every instance made here.
    let make = |guid: &CStr| unsafe {
        instantiate(
            c"exported".as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            ptr::null(),
            &callbacks,
            fmi2False,
            fmi2False,
        )
    };
    let wrong = make(c"{00000000-0000-0000-0000-000000000000}");
    if !wrong.is_null() {
        problems.push("a wrong GUID gave an instance".to_string());
        // SAFETY: an instance this function made, freed once.
        unsafe { fmi2FreeInstance(wrong) };
    }
    let lines = capture.take();
    if !(lines.len() == 1 && lines[0].message.starts_with("fmi2Instantiate: fmuGUID")) {
        problems.push(format!(
            "a wrong GUID logged {lines:?}, not one line naming fmuGUID"
        ));
    }
    let c = make(&guid);
    if c.is_null() {
        problems.push(format!("the right GUID gave NULL: {:?}", capture.take()));
        return problems;
    }
    // SAFETY: a live instance made above.
    let status = unsafe { fmi2DoStep(c, 0.0, definition.default_experiment.step_size, fmi2False) };
    let lines = capture.take();
    if status != fmi2Error
        || !lines
            .first()
            .is_some_and(|l| l.message.starts_with("fmi2DoStep: not allowed"))
    {
        problems.push(format!(
            "fmi2DoStep right after instantiation returned {status:?} and logged {lines:?}"
        ));
    }
    // SAFETY: freed once.
    unsafe { fmi2FreeInstance(c) };
    problems
}
