//! The export layer through its C functions, driven like an importer would (and like one should
//! not).

// Test code: an unwrap that fails is the test failing (clippy.toml allows it in #[test]
// functions; this covers the helpers).
#![allow(clippy::unwrap_used)]

mod common;

use std::ffi::{c_void, CStr, CString};
use std::ptr;

use common::*;
use fmi2_export::exports::*;
use fmi2_export::sys::fmi2Status::{fmi2Discard, fmi2Error, fmi2Fatal, fmi2OK, fmi2Warning};
use fmi2_export::sys::*;

#[test]
fn version_and_types_platform() {
    assert_eq!(unsafe { CStr::from_ptr(fmi2GetVersion()) }, c"2.0");
    assert_eq!(
        unsafe { CStr::from_ptr(fmi2GetTypesPlatform()) },
        c"default"
    );
}

/// Calls `instantiate` with the given arguments; returns the component and the log.
fn try_instantiate(
    name: Option<&CStr>,
    fmu_type: fmi2Type,
    guid: Option<&CStr>,
    resources: Option<&CStr>,
    with_logger: bool,
) -> (fmi2Component, Vec<Line>) {
    let capture = Box::<Capture>::default();
    let mut functions = Box::new(callbacks_for(&capture));
    if !with_logger {
        functions.logger = None;
    }
    let ptr_of = |s: Option<&CStr>| s.map_or(ptr::null(), CStr::as_ptr);
    let c = unsafe {
        fmi2_export::instantiate(
            &DEFINITION,
            ptr_of(name),
            fmu_type,
            ptr_of(guid),
            ptr_of(resources),
            &*functions,
            fmi2False,
            fmi2False,
        )
    };
    (c, capture.take())
}

#[test]
fn instantiate_refuses_bad_arguments_with_a_log_line() {
    let guid = CString::new(GUID).unwrap();
    let g = Some(guid.as_c_str());
    let cases: [(Option<&CStr>, fmi2Type, Option<&CStr>, &str); 6] = [
        (None, fmi2CoSimulation, g, "instanceName"),
        (Some(c"  "), fmi2CoSimulation, g, "instanceName"),
        (
            Some(c"a"),
            fmi2CoSimulation,
            Some(c"{wrong}"),
            "fmuGUID \"{wrong}\" does not match",
        ),
        (
            Some(c"a"),
            fmi2CoSimulation,
            None,
            "fmuGUID NULL does not match",
        ),
        (Some(c"a"), fmi2ModelExchange, g, "fmi2ModelExchange"),
        (Some(c"a"), 7, g, "fmuType 7"),
    ];
    for (name, fmu_type, guid, expected) in cases {
        let (c, lines) = try_instantiate(name, fmu_type, guid, None, true);
        assert!(c.is_null(), "{expected}");
        assert_eq!(lines.len(), 1, "{expected}: {lines:?}");
        assert_eq!(lines[0].status, fmi2Error);
        assert_eq!(lines[0].category, "logStatusError");
        assert!(
            lines[0].message.starts_with("fmi2Instantiate: "),
            "{lines:?}"
        );
        assert!(lines[0].message.contains(expected), "{expected}: {lines:?}");
    }
    let (c, lines) = try_instantiate(Some(c"a"), fmi2CoSimulation, g, None, false);
    assert!(c.is_null() && lines.is_empty());
    let no_functions = unsafe {
        fmi2_export::instantiate(
            &DEFINITION,
            c"a".as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            ptr::null(),
            ptr::null(),
            fmi2False,
            fmi2False,
        )
    };
    assert!(no_functions.is_null());
}

#[test]
fn instantiate_accepts_resource_uris_and_null() {
    let guid = CString::new(GUID).unwrap();
    for uri in [
        None,
        Some(c"file:///tmp/a%20b"),
        Some(c"file:/tmp/a%20b"),
        Some(c"ftp://host/x"),
    ] {
        let (c, lines) = try_instantiate(Some(c"ok"), fmi2CoSimulation, Some(&guid), uri, true);
        assert!(!c.is_null(), "{uri:?}: {lines:?}");
        assert!(lines.iter().all(|l| l.status != fmi2Error), "{lines:?}");
        unsafe { fmi2FreeInstance(c) };
    }
}

#[test]
fn an_undecodable_resource_location_is_ignored_with_a_warning() {
    for (uri, why) in [
        (c"\xff\xfe", "fmuResourceLocation is not UTF-8"),
        (c"file:", "has a relative path"),
        (c"file:///a%2", "invalid percent escape"),
        (c"relative/path", "is not a file URI"),
    ] {
        // Logging on, so that the warning is passed on.
        let fmu = TestInstance::with_resource_location(&DEFINITION, "ok", Some(uri))
            .unwrap_or_else(|e| panic!("{uri:?}: {e}"));
        let lines = fmu.take_lines();
        assert!(
            matches!(lines.as_slice(), [line] if line.status == fmi2Warning
                && line.message.starts_with("fmi2Instantiate: fmuResourceLocation ignored: ")
                && line.message.contains(why)),
            "{uri:?}: {lines:?}"
        );
        // SAFETY: the component of a live instance is the layer's `Instance`.
        let instance = unsafe { &*fmu.component().cast::<fmi2_export::instance::Instance>() };
        assert_eq!(instance.resource_location(), None, "{uri:?}");
    }
}

#[test]
fn null_instances_and_states_are_harmless() {
    unsafe {
        fmi2FreeInstance(ptr::null_mut());
        assert_eq!(fmi2DoStep(ptr::null_mut(), 0.0, 1.0, fmi2False), fmi2Error);
        assert_eq!(fmi2Reset(ptr::null_mut()), fmi2Error);
        assert_eq!(fmi2FreeFMUstate(ptr::null_mut(), ptr::null_mut()), fmi2OK);
        let fmu = oscillator("nulls");
        let mut state: fmi2FMUstate = ptr::null_mut();
        assert_eq!(fmi2FreeFMUstate(fmu.component(), &mut state), fmi2OK);
        assert_eq!(fmi2FreeFMUstate(fmu.component(), ptr::null_mut()), fmi2OK);
        assert_eq!(fmi2SetFMUstate(fmu.component(), ptr::null_mut()), fmi2Error);
        assert_eq!(fmi2GetFMUstate(fmu.component(), ptr::null_mut()), fmi2Error);
        // A pointer that is no instance of this layer is refused without being used.
        let mut not_an_instance = [0u64; 16];
        let bogus = not_an_instance.as_mut_ptr().cast::<c_void>();
        assert_eq!(fmi2EnterInitializationMode(bogus), fmi2Error);
        fmi2FreeInstance(bogus);
    }
}

/// The states an instance can be driven into for the state-machine test.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Reach {
    Instantiated,
    Initialization,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
}

fn reach(state: Reach) -> TestInstance {
    let fmu = oscillator("fsm");
    match state {
        Reach::Instantiated => {}
        Reach::Initialization => unsafe {
            assert_eq!(fmu.setup(0.0, None), fmi2OK);
            assert_eq!(fmi2EnterInitializationMode(fmu.component()), fmi2OK);
        },
        Reach::StepComplete => fmu.initialize(0.0).unwrap(),
        Reach::StepFailed => {
            assert_eq!(fmu.set_integer_vr(DISCARD_AT, 1), fmi2OK);
            fmu.initialize(0.0).unwrap();
            assert_eq!(fmu.do_step(0.0, 0.1), fmi2Discard);
        }
        Reach::Terminated => {
            fmu.initialize(0.0).unwrap();
            assert_eq!(unsafe { fmi2Terminate(fmu.component()) }, fmi2OK);
        }
        Reach::Error => unsafe {
            assert_eq!(fmu.set_real_vr(K, -1.0), fmi2OK);
            assert_eq!(fmu.setup(0.0, None), fmi2OK);
            assert_eq!(fmi2EnterInitializationMode(fmu.component()), fmi2OK);
            assert_eq!(fmi2ExitInitializationMode(fmu.component()), fmi2Error);
        },
    }
    fmu.take_lines();
    fmu
}

type Probe = fn(fmi2Component) -> fmi2Status;

/// Every state-dependent function with valid arguments, and the states that allow it.
fn probes() -> Vec<(&'static str, Probe, &'static [Reach])> {
    use Reach::*;
    let live: &'static [Reach] = &[
        Instantiated,
        Initialization,
        StepComplete,
        StepFailed,
        Terminated,
        Error,
    ];
    // The Get functions stay allowed in the error state, for debugging (docs/fmi.md).
    let readable: &'static [Reach] = &[Initialization, StepComplete, StepFailed, Terminated, Error];
    let settable: &'static [Reach] = &[Instantiated, Initialization, StepComplete];
    let savable: &'static [Reach] = &[
        Instantiated,
        Initialization,
        StepComplete,
        StepFailed,
        Terminated,
    ];
    let status: &'static [Reach] = &[StepComplete, StepFailed, Terminated, Error];
    vec![
        (
            "fmi2SetupExperiment",
            |c| unsafe { fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) },
            &[Instantiated],
        ),
        (
            "fmi2EnterInitializationMode",
            |c| unsafe { fmi2EnterInitializationMode(c) },
            &[Instantiated],
        ),
        (
            "fmi2ExitInitializationMode",
            |c| unsafe { fmi2ExitInitializationMode(c) },
            &[Initialization],
        ),
        (
            "fmi2Terminate",
            |c| unsafe { fmi2Terminate(c) },
            &[StepComplete, StepFailed],
        ),
        (
            "fmi2DoStep",
            |c| unsafe { fmi2DoStep(c, 0.0, 0.1, fmi2False) },
            &[StepComplete],
        ),
        ("fmi2CancelStep", |c| unsafe { fmi2CancelStep(c) }, &[]),
        (
            "fmi2GetReal",
            |c| unsafe { fmi2GetReal(c, &X, 1, &mut 0.0) },
            readable,
        ),
        (
            "fmi2GetInteger",
            |c| unsafe { fmi2GetInteger(c, &STEPS, 1, &mut 0) },
            readable,
        ),
        (
            "fmi2GetBoolean",
            |c| unsafe { fmi2GetBoolean(c, &DAMPING_ON, 1, &mut 0) },
            readable,
        ),
        (
            "fmi2SetReal",
            |c| unsafe { fmi2SetReal(c, &F, 1, &0.5) },
            settable,
        ),
        (
            "fmi2SetInteger",
            |c| unsafe { fmi2SetInteger(c, &DISCARD_AT, 0, ptr::null()) },
            settable,
        ),
        (
            "fmi2SetBoolean",
            |c| unsafe { fmi2SetBoolean(c, ptr::null(), 0, ptr::null()) },
            settable,
        ),
        (
            "fmi2GetString",
            |c| unsafe { fmi2GetString(c, ptr::null(), 0, ptr::null_mut()) },
            readable,
        ),
        (
            "fmi2SetString",
            |c| unsafe { fmi2SetString(c, ptr::null(), 0, ptr::null()) },
            settable,
        ),
        (
            "fmi2GetFMUstate",
            |c| unsafe {
                let mut s = ptr::null_mut();
                let status = fmi2GetFMUstate(c, &mut s);
                fmi2FreeFMUstate(c, &mut s);
                status
            },
            savable,
        ),
        (
            "fmi2GetRealStatus",
            |c| unsafe { fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &mut 0.0) },
            status,
        ),
        (
            "fmi2GetBooleanStatus",
            |c| unsafe { fmi2GetBooleanStatus(c, fmi2Terminated, &mut 0) },
            status,
        ),
        (
            "fmi2SetDebugLogging",
            |c| unsafe { fmi2SetDebugLogging(c, fmi2True, 0, ptr::null()) },
            live,
        ),
        ("fmi2Reset", |c| unsafe { fmi2Reset(c) }, live),
    ]
}

#[test]
fn every_function_in_every_wrong_state_is_an_error_with_a_log_line() {
    use Reach::*;
    for state in [
        Instantiated,
        Initialization,
        StepComplete,
        StepFailed,
        Terminated,
        Error,
    ] {
        for (name, probe, allowed) in probes() {
            let fmu = reach(state);
            let status = probe(fmu.component());
            let errors = fmu.take_errors();
            if allowed.contains(&state) {
                assert_eq!(status, fmi2OK, "{name} in {state:?}: {errors:?}");
                assert!(errors.is_empty(), "{name} in {state:?}: {errors:?}");
            } else {
                assert_eq!(status, fmi2Error, "{name} in {state:?}");
                assert_eq!(errors.len(), 1, "{name} in {state:?}: {errors:?}");
                assert!(errors[0].message.starts_with(name), "{errors:?}");
                assert_eq!(errors[0].category, "logStatusError");
                if state == Error {
                    assert!(
                        errors[0].message.contains("earlier error")
                            && errors[0].message.contains("k must be > 0"),
                        "{name} in the error state names the error: {errors:?}"
                    );
                }
                // The refused call changed nothing: Reset still works from here.
                assert_eq!(
                    unsafe { fmi2Reset(fmu.component()) },
                    fmi2OK,
                    "{name} in {state:?}"
                );
            }
        }
    }
}

#[test]
fn functions_never_supported_are_errors() {
    let fmu = reach(Reach::StepComplete);
    let saved = fmu.get_state().unwrap();
    let vr = [X];
    let orders = [0];
    let mut value = [0.0];
    let statuses = unsafe {
        [
            // Never allowed, so it changes nothing.
            fmi2CancelStep(fmu.component()),
            // Each of these puts the instance into the error state (a state saved before
            // leaves it).
            fmi2GetDirectionalDerivative(
                fmu.component(),
                vr.as_ptr(),
                1,
                [F].as_ptr(),
                1,
                [1.0].as_ptr(),
                value.as_mut_ptr(),
            ),
            fmu.set_state(&saved),
            fmi2SetRealInputDerivatives(
                fmu.component(),
                [F].as_ptr(),
                1,
                [1].as_ptr(),
                [1.0].as_ptr(),
            ),
            fmu.set_state(&saved),
            fmi2GetRealOutputDerivatives(
                fmu.component(),
                vr.as_ptr(),
                1,
                orders.as_ptr(),
                value.as_mut_ptr(),
            ),
        ]
    };
    use fmi2Status::fmi2OK as OK;
    assert_eq!(
        statuses,
        [fmi2Error, fmi2Error, OK, fmi2Error, OK, fmi2Error]
    );
    let errors = fmu.take_errors();
    let names = [
        "fmi2CancelStep",
        "fmi2GetDirectionalDerivative",
        "fmi2SetRealInputDerivatives",
        "fmi2GetRealOutputDerivatives",
    ];
    assert_eq!(errors.len(), 4, "{errors:?}");
    for (line, name) in errors.iter().zip(names) {
        assert!(line.message.starts_with(name), "{line:?}");
    }
    assert!(errors[3].message.contains("order 0"), "{:?}", errors[3]);
}

#[test]
fn bad_pointers_references_types_and_values_are_errors_naming_them() {
    let fmu = reach(Reach::StepComplete);
    let saved = fmu.get_state().unwrap();
    let mut value = 0.0;
    let mut int = 0;
    // Each bad argument puts the instance into the error state: a step is refused, naming the
    // error, until the saved state is restored.
    let expect_error = |status: fmi2Status, needle: &str| {
        assert_eq!(status, fmi2Error, "{needle}");
        let errors = fmu.take_errors();
        assert_eq!(errors.len(), 1, "{needle}: {errors:?}");
        assert!(errors[0].message.contains(needle), "{needle}: {errors:?}");
        assert_eq!(
            fmu.do_step(0.0, 0.1),
            fmi2Error,
            "{needle}: step after the error"
        );
        let errors = fmu.take_errors();
        assert!(
            errors.len() == 1 && errors[0].message.contains("earlier error"),
            "{needle}: {errors:?}"
        );
        assert_eq!(fmu.set_state(&saved), fmi2OK, "{needle}: restore");
    };
    unsafe {
        expect_error(
            fmi2GetReal(fmu.component(), ptr::null(), 1, &mut value),
            "fmi2GetReal: vr is NULL",
        );
        expect_error(
            fmi2GetReal(fmu.component(), &X, 1, ptr::null_mut()),
            "value is NULL",
        );
        expect_error(
            fmi2SetReal(fmu.component(), &F, 1, ptr::null()),
            "fmi2SetReal: value is NULL",
        );
        expect_error(
            fmi2GetReal(fmu.component(), &9999, 1, &mut value),
            "fmi2GetReal: unknown value reference 9999",
        );
        expect_error(
            fmi2GetInteger(fmu.component(), &X, 1, &mut int),
            "value reference 6 (x) is of type Real",
        );
        expect_error(
            fmi2GetBoolean(fmu.component(), &STEPS, 1, &mut int),
            "fmi2GetBoolean",
        );
        expect_error(fmi2SetReal(fmu.component(), &F, 1, &f64::NAN), "(F): NaN");
        expect_error(
            fmi2SetReal(fmu.component(), &F, 1, &f64::INFINITY),
            "(F): inf",
        );
        expect_error(
            fmi2GetString(fmu.component(), &X, 1, &mut ptr::null()),
            "fmi2GetString: value reference 6",
        );
        expect_error(
            fmi2SetString(fmu.component(), &X, 1, &c"s".as_ptr()),
            "fmi2SetString: value reference 6",
        );
        expect_error(
            fmi2GetString(fmu.component(), &X, 1, ptr::null_mut()),
            "fmi2GetString: value is NULL",
        );
        expect_error(
            fmi2GetRealStatus(fmu.component(), fmi2LastSuccessfulTime, ptr::null_mut()),
            "value is NULL",
        );
        expect_error(
            fmi2GetRealStatus(fmu.component(), 42, &mut value),
            "fmi2GetRealStatus: unknown fmi2StatusKind 42",
        );
        // A length whose bytes cannot be one array is refused before anything is read, for a
        // NULL array (named with its length) and for one that is not NULL.
        expect_error(
            fmi2GetReal(fmu.component(), ptr::null(), usize::MAX, &mut value),
            "fmi2GetReal: vr is NULL for 18446744073709551615 elements",
        );
        expect_error(
            fmi2SetReal(fmu.component(), &F, usize::MAX / 4, &value),
            "fmi2SetReal: vr cannot hold 4611686018427387903 elements",
        );
        expect_error(
            fmi2GetInteger(fmu.component(), &STEPS, usize::MAX / 2, &mut int),
            "fmi2GetInteger: vr cannot hold 9223372036854775807 elements",
        );
        expect_error(
            fmi2SetBoolean(fmu.component(), &DAMPING_ON, 1 << 62, &int),
            "fmi2SetBoolean: vr cannot hold 4611686018427387904 elements",
        );
        assert_eq!(
            fmi2GetReal(fmu.component(), ptr::null(), 0, ptr::null_mut()),
            fmi2OK
        );
        assert_eq!(
            fmi2SetReal(fmu.component(), ptr::null(), 0, ptr::null()),
            fmi2OK
        );
    }
    // A failed multi-value Set applies nothing.
    let vrs = [F, C];
    let values = [0.25, f64::NAN];
    assert_eq!(
        unsafe { fmi2SetReal(fmu.component(), vrs.as_ptr(), 2, values.as_ptr()) },
        fmi2Error
    );
    assert_eq!(fmu.get_real_vr(F), (fmi2OK, 0.0));
    // Ranges are checked before instantiation ends too.
    let fresh = oscillator("range");
    assert_eq!(fresh.set_real_vr(M, 0.0), fmi2Error);
    assert!(fresh.take_errors()[0].message.contains("outside"));
}

#[test]
fn set_and_get_rules_follow_causality_variability_and_state() {
    let fmu = oscillator("rules");
    // Instantiated: parameters and (as fmpy does) inputs; no reads.
    assert_eq!(fmu.set_real_vr(F, 0.5), fmi2OK);
    assert_eq!(fmu.set_real_vr(X0, 1.0), fmi2OK);
    assert_eq!(fmu.get_real_vr(X).0, fmi2Error);
    for vr in [TIME, X, OMEGA, ENERGY] {
        assert_eq!(fmu.set_real_vr(vr, 1.0), fmi2Error, "vr {vr}");
    }
    assert_eq!(fmu.set_integer_vr(REVISION, 4), fmi2Error);
    assert_eq!(fmu.set_integer_vr(STEPS, 4), fmi2Error);
    fmu.take_lines();
    // Initialization mode: initial unknowns are computed lazily after a Set.
    assert_eq!(fmu.setup(0.0, None), fmi2OK);
    assert_eq!(
        unsafe { fmi2EnterInitializationMode(fmu.component()) },
        fmi2OK
    );
    assert_eq!(fmu.get_real_vr(X), (fmi2OK, 1.0));
    assert_eq!(fmu.set_real_vr(X0, 2.0), fmi2OK);
    assert_eq!(fmu.get_real_vr(X), (fmi2OK, 2.0));
    assert_eq!(fmu.get_real_vr(OMEGA), (fmi2OK, 2.0));
    assert_eq!(
        fmu.get_real_vr(ENERGY).0,
        fmi2Error,
        "locals are no initial unknowns"
    );
    assert_eq!(
        unsafe { fmi2ExitInitializationMode(fmu.component()) },
        fmi2OK
    );
    // After initialization: inputs and tunable parameters only.
    fmu.take_lines();
    assert_eq!(fmu.set_real_vr(F, 1.0), fmi2OK);
    assert_eq!(fmu.set_real_vr(C, 0.2), fmi2OK);
    assert_eq!(fmu.set_real_vr(M, 2.0), fmi2Error);
    assert_eq!(fmu.set_real_vr(TIME, 2.0), fmi2Error);
    assert_eq!(fmu.set_real_vr(OMEGA, 2.0), fmi2Error);
    assert_eq!(fmu.set_integer_vr(REVISION, 4), fmi2Error);
    let errors = fmu.take_errors();
    assert_eq!(errors.len(), 4);
    assert!(
        errors[0].message.contains("(m)") && errors[0].message.contains("tunable"),
        "{errors:?}"
    );
    assert!(errors[1].message.contains("independent"), "{errors:?}");
    assert!(errors[2].message.contains("calculated"), "{errors:?}");
    assert!(errors[3].message.contains("constant"), "{errors:?}");
    assert_eq!(fmu.get_real_vr(ENERGY).0, fmi2OK);
    assert_eq!(fmu.get_integer_vr(REVISION), (fmi2OK, 3));
    let mut on = -1;
    assert_eq!(
        unsafe { fmi2GetBoolean(fmu.component(), &DAMPING_ON, 1, &mut on) },
        fmi2OK
    );
    assert_eq!(on, fmi2True);
}

#[test]
fn exit_initialization_reports_the_models_error_and_reset_recovers() {
    let fmu = reach(Reach::Instantiated);
    assert_eq!(fmu.set_real_vr(K, -2.0), fmi2OK);
    assert_eq!(fmu.setup(0.0, None), fmi2OK);
    assert_eq!(
        unsafe { fmi2EnterInitializationMode(fmu.component()) },
        fmi2OK
    );
    assert_eq!(
        unsafe { fmi2ExitInitializationMode(fmu.component()) },
        fmi2Error
    );
    let errors = fmu.take_errors();
    assert!(
        errors[0].message.contains("fmi2ExitInitializationMode")
            && errors[0].message.contains("k must be > 0, got -2.0"),
        "{errors:?}"
    );
    assert_eq!(fmu.get_real_vr(X).0, fmi2OK, "debug reads after an error");
    assert_eq!(fmu.do_step(0.0, 0.1), fmi2Error, "no step after an error");
    let errors = fmu.take_errors();
    assert!(
        errors[0].message.contains("earlier error") && errors[0].message.contains("k must be > 0"),
        "{errors:?}"
    );
    assert_eq!(unsafe { fmi2Reset(fmu.component()) }, fmi2OK);
    assert_eq!(fmu.get_real_vr(K).0, fmi2Error, "instantiated again");
    fmu.initialize(0.0).unwrap();
    assert_eq!(fmu.get_real_vr(K), (fmi2OK, 4.0), "start values restored");
}

#[test]
fn do_step_checks_step_size_communication_point_and_stop_time() {
    let fmu = oscillator("steps");
    fmu.initialize_until(1.0, Some(2.0)).unwrap();
    let saved = fmu.get_state().unwrap();
    for (t, h, needle) in [
        (1.0, 0.0, "communicationStepSize = 0.0"),
        (1.0, -0.1, "communicationStepSize = -0.1"),
        (1.0, f64::NAN, "communicationStepSize = NaN"),
        (1.0, f64::INFINITY, "communicationStepSize = inf"),
        (0.0, 0.1, "currentCommunicationPoint = 0.0"),
        (f64::NAN, 0.1, "currentCommunicationPoint = NaN"),
        (1.0, 1.5, "past stopTime = 2.0"),
    ] {
        assert_eq!(fmu.do_step(t, h), fmi2Error, "{needle}");
        let errors = fmu.take_errors();
        assert!(
            errors.len() == 1
                && errors[0].message.starts_with("fmi2DoStep: ")
                && errors[0].message.contains(needle),
            "{needle}: {errors:?}"
        );
        // The refused step put the instance into the error state: even a valid step is refused
        // until the state saved before is restored.
        assert_eq!(fmu.do_step(1.0, 0.1), fmi2Error, "{needle}: next step");
        let errors = fmu.take_errors();
        assert!(
            errors.len() == 1
                && errors[0].message.contains("earlier error")
                && errors[0].message.contains(needle),
            "{needle}: {errors:?}"
        );
        assert_eq!(fmu.set_state(&saved), fmi2OK, "{needle}: restore");
    }
    // h = 1/60: t_k = t0 + k h is accepted although it differs from the running sum in the last bits.
    let h = 1.0 / 60.0;
    let mut sum = 1.0;
    for k in 0..60u32 {
        let t = 1.0 + f64::from(k) * h;
        assert!((t - sum).abs() < 1e-12);
        assert_eq!(
            fmu.do_step(t, h),
            fmi2OK,
            "step {k}: {:?}",
            fmu.take_lines()
        );
        sum += h;
    }
    let mut time = 0.0;
    assert_eq!(
        unsafe { fmi2GetRealStatus(fmu.component(), fmi2LastSuccessfulTime, &mut time) },
        fmi2OK
    );
    assert!((time - 2.0).abs() < 1e-12);
    assert_eq!(fmu.do_step(time, 1e-3), fmi2Error, "past the stop time");
    assert_eq!(fmu.get_integer_vr(STEPS), (fmi2OK, 60));
    // A wrong communication point later on.
    let free = oscillator("free");
    free.initialize(0.0).unwrap();
    assert_eq!(free.do_step(0.0, 0.5), fmi2OK);
    let after_first = free.get_state().unwrap();
    assert_eq!(free.do_step(0.4, 0.5), fmi2Error);
    assert!(free.take_errors()[0]
        .message
        .contains("expected communication point is 0.5"));
    assert_eq!(free.do_step(0.5, 0.5), fmi2Error, "in the error state");
    assert_eq!(free.set_state(&after_first), fmi2OK);
    assert_eq!(
        free.do_step(0.5 + 1e-13, 0.5),
        fmi2OK,
        "within the relative tolerance"
    );
}

/// A step larger than the magnitude of the stop time has the tolerance of its size: one that
/// ends past `stop + 1e-9 |stop|` but within `stop + 1e-9 h` is accepted (the bound of the
/// passing path's single test fails, the checks one by one pass), one that ends past that is
/// refused.
#[test]
fn a_step_larger_than_the_stop_time_has_the_tolerance_of_its_size() {
    let within = oscillator("within");
    within.initialize_until(-1.0, Some(1e-3)).unwrap();
    // Ends at about 1e-3 + 5e-10: past 1e-3 + 1e-12, before 1e-3 + 1.001e-9.
    assert_eq!(
        within.do_step(-1.0, 1.001 + 5e-10),
        fmi2OK,
        "{:?}",
        within.take_lines()
    );
    assert_eq!(within.get_integer_vr(STEPS), (fmi2OK, 1));
    let past = oscillator("past");
    past.initialize_until(-1.0, Some(1e-3)).unwrap();
    // Ends at about 1e-3 + 2e-9.
    assert_eq!(past.do_step(-1.0, 1.001 + 2e-9), fmi2Error);
    let errors = past.take_errors();
    assert!(
        errors.len() == 1 && errors[0].message.contains("past stopTime = 0.001"),
        "{errors:?}"
    );
}

#[test]
fn discard_is_answered_by_the_status_functions() {
    let fmu = oscillator("discard");
    assert_eq!(fmu.set_integer_vr(DISCARD_AT, 3), fmi2OK);
    fmu.initialize(0.0).unwrap();
    let mut status = fmi2OK;
    let mut real = -1.0;
    let mut int = -1;
    let mut text: fmi2String = ptr::null();
    unsafe {
        assert_eq!(
            fmi2GetRealStatus(fmu.component(), fmi2LastSuccessfulTime, &mut real),
            fmi2OK
        );
        assert_eq!(real, 0.0);
        assert_eq!(
            fmi2GetBooleanStatus(fmu.component(), fmi2Terminated, &mut int),
            fmi2OK
        );
        assert_eq!(int, fmi2False);
        assert_eq!(
            fmi2GetStatus(fmu.component(), fmi2DoStepStatus, &mut status),
            fmi2Discard
        );
        assert_eq!(
            fmi2GetIntegerStatus(fmu.component(), fmi2LastSuccessfulTime, &mut int),
            fmi2Discard
        );
        assert_eq!(
            fmi2GetStringStatus(fmu.component(), fmi2PendingStatus, &mut text),
            fmi2Discard
        );
        assert_eq!(
            fmi2GetRealStatus(fmu.component(), fmi2Terminated, &mut real),
            fmi2Discard
        );
    }
    fmu.run(0.0, 0.25, 0, 2);
    assert_eq!(fmu.do_step(0.5, 0.25), fmi2Discard);
    unsafe {
        assert_eq!(
            fmi2GetRealStatus(fmu.component(), fmi2LastSuccessfulTime, &mut real),
            fmi2OK
        );
        assert_eq!(real, 0.5);
        assert_eq!(
            fmi2GetBooleanStatus(fmu.component(), fmi2Terminated, &mut int),
            fmi2OK
        );
        assert_eq!(int, fmi2True);
    }
    assert_eq!(
        fmu.do_step(0.5, 0.25),
        fmi2Error,
        "no steps after a failed one"
    );
    assert_eq!(fmu.outputs().len(), 3, "values can still be read");
    assert_eq!(unsafe { fmi2Terminate(fmu.component()) }, fmi2OK);
}

#[test]
fn messages_reach_the_logger_verbatim_as_data() {
    let fmu = oscillator("log %s %n");
    assert_eq!(fmu.set_integer_vr(DISCARD_AT, 1), fmi2OK);
    fmu.initialize(0.0).unwrap();
    fmu.take_lines();
    assert_eq!(fmu.do_step(0.0, 0.1), fmi2Discard);
    let lines = fmu.take_lines();
    assert_eq!(lines.len(), 1, "{lines:?}");
    let line = &lines[0];
    assert_eq!(line.format, "%s");
    assert_eq!(line.instance, "log %s %n");
    assert_eq!(line.status, fmi2Discard);
    assert_eq!(line.category, "logStatusDiscard");
    assert!(
        line.message
            .starts_with("fmi2DoStep: the step from t = 0.0 by 0.1 failed: "),
        "{line:?}"
    );
    assert!(
        line.message
            .ends_with("step 1 discarded: 100% %s %n %d\\0after NUL"),
        "{line:?}"
    );
}

#[test]
fn debug_logging_selects_categories_and_errors_always_pass() {
    let fmu = oscillator("cats");
    let discard = [c"logStatusDiscard".as_ptr()];
    let unknown = [c"logNothing".as_ptr()];
    unsafe {
        assert_eq!(
            fmi2SetDebugLogging(fmu.component(), fmi2False, 0, ptr::null()),
            fmi2OK
        );
        assert_eq!(
            fmi2SetDebugLogging(fmu.component(), fmi2True, 1, unknown.as_ptr()),
            fmi2Error
        );
        assert!(fmu.take_errors()[0].message.contains("\"logNothing\""));
        assert_eq!(
            fmi2SetDebugLogging(fmu.component(), fmi2True, 1, ptr::null()),
            fmi2Error
        );
        assert_eq!(
            fmi2SetDebugLogging(fmu.component(), fmi2True, 1, [ptr::null()].as_ptr()),
            fmi2Error
        );
        // The bad arguments put the instance into the error state; Reset leaves it.
        assert_eq!(fmi2Reset(fmu.component()), fmi2OK);
        fmu.take_lines();
        fmu.initialize(0.0).unwrap();
        assert!(fmu.take_lines().is_empty(), "logEvents is off");
        assert_eq!(fmu.do_step(1.0, 0.1), fmi2Error);
        assert_eq!(
            fmu.take_lines().len(),
            1,
            "errors are logged with logging off"
        );
        assert_eq!(
            fmi2SetDebugLogging(fmu.component(), fmi2True, 1, discard.as_ptr()),
            fmi2OK
        );
        // SetDebugLogging is allowed in the error state the bad step entered.
        assert_eq!(fmi2Reset(fmu.component()), fmi2OK);
        assert!(fmu.take_lines().is_empty(), "logEvents is still off");
        fmu.initialize(0.0).unwrap();
        assert_eq!(fmi2Terminate(fmu.component()), fmi2OK);
        assert_eq!(
            fmi2SetDebugLogging(fmu.component(), fmi2True, 1, [c"logAll".as_ptr()].as_ptr()),
            fmi2OK
        );
        assert_eq!(fmi2Reset(fmu.component()), fmi2OK);
        let lines = fmu.take_lines();
        assert!(
            lines.len() == 1 && lines[0].category == "logEvents",
            "{lines:?}"
        );
    }
}

#[test]
fn a_panicking_model_gives_fatal_and_no_crash() {
    let fmu = oscillator("panic");
    assert_eq!(fmu.set_integer_vr(PANIC_AT, 2), fmi2OK);
    fmu.initialize(0.0).unwrap();
    fmu.run(0.0, 0.1, 0, 1);
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let status = fmu.do_step(0.1, 0.1);
    std::panic::set_hook(previous);
    assert_eq!(status, fmi2Fatal);
    let lines = fmu.take_errors();
    assert!(
        lines[0].category == "logStatusFatal"
            && lines[0].message.contains("deliberate panic in step 2"),
        "{lines:?}"
    );
    assert_eq!(fmu.do_step(0.2, 0.1), fmi2Fatal);
    assert_eq!(unsafe { fmi2Reset(fmu.component()) }, fmi2Fatal);
    assert_eq!(fmu.take_errors().len(), 2);
}

#[test]
fn reset_then_rerun_is_identical() {
    let fmu = oscillator("reset");
    assert_eq!(fmu.set_real_vr(X0, 0.7), fmi2OK);
    fmu.initialize(0.0).unwrap();
    assert_eq!(fmu.set_real_vr(F, 0.3), fmi2OK);
    let first = fmu.run(0.0, 0.05, 0, 40);
    assert_eq!(unsafe { fmi2Terminate(fmu.component()) }, fmi2OK);
    assert_eq!(unsafe { fmi2Reset(fmu.component()) }, fmi2OK);
    assert_eq!(fmu.set_real_vr(X0, 0.7), fmi2OK);
    fmu.initialize(0.0).unwrap();
    assert_eq!(fmu.set_real_vr(F, 0.3), fmi2OK);
    assert_eq!(fmu.run(0.0, 0.05, 0, 40), first);
    // Without the Sets the start values apply again: a different run.
    assert_eq!(unsafe { fmi2Reset(fmu.component()) }, fmi2OK);
    fmu.initialize(0.0).unwrap();
    assert_ne!(fmu.run(0.0, 0.05, 0, 40), first);
}

fn configured(name: &str, x0: f64) -> TestInstance {
    let fmu = oscillator(name);
    assert_eq!(fmu.set_real_vr(X0, x0), fmi2OK);
    fmu.initialize(0.0).unwrap();
    fmu
}

#[test]
fn instances_are_independent_interleaved_and_on_threads() {
    let alone_a = configured("a", 0.1).run(0.0, 0.01, 0, 200);
    let alone_b = configured("b", 0.9).run(0.0, 0.01, 0, 200);
    assert_ne!(alone_a, alone_b);
    let (a, b) = (configured("a", 0.1), configured("b", 0.9));
    let mut mixed_a = Vec::new();
    let mut mixed_b = Vec::new();
    for k in 0..200 {
        mixed_a.extend(a.run(0.0, 0.01, k, 1));
        mixed_b.extend(b.run(0.0, 0.01, k, 1));
    }
    assert_eq!((&mixed_a, &mixed_b), (&alone_a, &alone_b));
    let threads =
        [0.1, 0.9].map(|x0| std::thread::spawn(move || configured("t", x0).run(0.0, 0.01, 0, 200)));
    let [ta, tb] = threads.map(|t| t.join().unwrap());
    assert_eq!((ta, tb), (alone_a, alone_b));
}

/// An FMU crate's one-line `fmi2Instantiate`, as `flexible_link` and `fuzzy_tsmc` write it.
unsafe extern "C" fn forwarding_instantiate(
    name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resources: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    unsafe {
        fmi2_export::instantiate(
            &DEFINITION,
            name,
            fmu_type,
            guid,
            resources,
            functions,
            visible,
            logging_on,
        )
    }
}

/// A broken one that passes the right GUID whatever it is given.
unsafe extern "C" fn guid_ignoring_instantiate(
    name: fmi2String,
    fmu_type: fmi2Type,
    _guid: fmi2String,
    resources: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let guid = std::ffi::CString::new(DEFINITION.guid).expect("GUID without NUL");
    unsafe {
        fmi2_export::instantiate(
            &DEFINITION,
            name,
            fmu_type,
            guid.as_ptr(),
            resources,
            functions,
            visible,
            logging_on,
        )
    }
}

#[test]
fn the_exported_instantiate_check_passes_a_forwarder_and_catches_one_ignoring_the_guid() {
    use fmi2_conformance::exported_instantiate_problems;
    let problems = exported_instantiate_problems(&DEFINITION, forwarding_instantiate);
    assert!(problems.is_empty(), "{problems:#?}");
    let problems = exported_instantiate_problems(&DEFINITION, guid_ignoring_instantiate);
    assert!(
        problems
            .iter()
            .any(|p| p.contains("wrong GUID gave an instance")),
        "{problems:#?}"
    );
}

#[test]
fn a_null_pointer_in_a_state_that_forbids_the_call_changes_nothing() {
    // Each call below is not allowed in the state it is made in, and passes a NULL pointer as
    // well: it is refused as a wrong-state call (docs/fmi.md: nothing changed), not as a bad
    // argument (which would put the instance into the error state).
    let fmu = oscillator("null-in-wrong-state");
    let c = fmu.component();
    let expect_wrong_state = |status: fmi2Status, what: &str, needle: &str| {
        assert_eq!(status, fmi2Error, "{what}");
        let errors = fmu.take_errors();
        assert!(
            errors.len() == 1 && errors[0].message.contains(needle),
            "{what}: {errors:?}"
        );
    };
    let null_f64: *mut f64 = ptr::null_mut();
    let null_int: *mut fmi2Integer = ptr::null_mut();
    type Call<'a> = (&'a str, Box<dyn Fn() -> fmi2Status>);
    // SAFETY (every call): the live component of `fmu`; the NULL pointers are what is tested,
    // refused before any dereference.
    let instantiated: [Call; 9] = unsafe {
        [
            (
                "fmi2GetReal",
                Box::new(move || fmi2GetReal(c, ptr::null(), 1, null_f64)),
            ),
            (
                "fmi2GetInteger",
                Box::new(move || fmi2GetInteger(c, ptr::null(), 1, null_int)),
            ),
            (
                "fmi2GetBoolean",
                Box::new(move || fmi2GetBoolean(c, ptr::null(), 1, null_int)),
            ),
            (
                "fmi2GetString",
                Box::new(move || fmi2GetString(c, ptr::null(), 1, ptr::null_mut())),
            ),
            (
                "fmi2GetStatus",
                Box::new(move || fmi2GetStatus(c, fmi2DoStepStatus, ptr::null_mut())),
            ),
            (
                "fmi2GetRealStatus",
                Box::new(move || fmi2GetRealStatus(c, fmi2LastSuccessfulTime, null_f64)),
            ),
            (
                "fmi2GetIntegerStatus",
                Box::new(move || fmi2GetIntegerStatus(c, fmi2DoStepStatus, null_int)),
            ),
            (
                "fmi2GetBooleanStatus",
                Box::new(move || fmi2GetBooleanStatus(c, fmi2Terminated, null_int)),
            ),
            (
                "fmi2GetStringStatus",
                Box::new(move || fmi2GetStringStatus(c, fmi2PendingStatus, ptr::null_mut())),
            ),
        ]
    };
    for (what, call) in instantiated {
        expect_wrong_state(
            call(),
            what,
            &format!("{what}: not allowed in state instantiated"),
        );
        assert_eq!(fmu.setup(0.0, None), fmi2OK, "{what}: still instantiated");
    }
    // A Model Exchange function on this Co-Simulation instance, with a NULL array.
    let status = unsafe { fmi2_export::model_exchange::fmi2SetContinuousStates(c, ptr::null(), 2) };
    expect_wrong_state(status, "fmi2SetContinuousStates", "of Model Exchange only");
    assert_eq!(fmu.setup(0.0, None), fmi2OK, "still instantiated");
    fmu.initialize(0.0).unwrap();
    assert_eq!(unsafe { fmi2Terminate(c) }, fmi2OK);
    fmu.take_lines();
    let terminated: [Call; 4] = unsafe {
        [
            (
                "fmi2SetReal",
                Box::new(move || fmi2SetReal(c, &F, 1, ptr::null())),
            ),
            (
                "fmi2SetInteger",
                Box::new(move || fmi2SetInteger(c, &PANIC_AT, 1, ptr::null())),
            ),
            (
                "fmi2SetBoolean",
                Box::new(move || fmi2SetBoolean(c, &DAMPING_ON, 1, ptr::null())),
            ),
            (
                "fmi2SetString",
                Box::new(move || fmi2SetString(c, &X, 1, ptr::null())),
            ),
        ]
    };
    for (what, call) in terminated {
        expect_wrong_state(
            call(),
            what,
            &format!("{what}: not allowed in state terminated"),
        );
        // Still terminated: a state is saved there (not in the error state).
        let state = fmu.get_state();
        assert!(state.is_ok(), "{what}: {:?}", fmu.take_lines());
    }
}
