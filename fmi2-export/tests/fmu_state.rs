//! Saving, restoring and serializing FMU states through the C functions.

// Test code: an unwrap that fails is the test failing (clippy.toml allows it in #[test]
// functions; this covers the helpers).
#![allow(clippy::unwrap_used)]

mod common;

use std::ptr;

use common::*;
use fmi2_export::exports::*;
use fmi2_export::sys::fmi2Status::{fmi2Error, fmi2OK};
use fmi2_export::sys::*;

fn running(name: &str) -> TestInstance {
    let fmu = oscillator(name);
    assert_eq!(fmu.set_real_vr(X0, 0.4), fmi2OK);
    fmu.initialize_until(0.0, Some(5.0)).unwrap();
    assert_eq!(fmu.set_real_vr(F, 0.2), fmi2OK);
    fmu
}

fn serialize(fmu: &TestInstance, state: fmi2FMUstate) -> Vec<u8> {
    let mut size = 0;
    assert_eq!(
        unsafe { fmi2SerializedFMUstateSize(fmu.component(), state, &mut size) },
        fmi2OK
    );
    let mut bytes = vec![0u8; size];
    let status =
        unsafe { fmi2SerializeFMUstate(fmu.component(), state, bytes.as_mut_ptr().cast(), size) };
    assert_eq!(status, fmi2OK);
    bytes
}

fn deserialize(fmu: &TestInstance, bytes: &[u8], state: &mut fmi2FMUstate) -> fmi2Status {
    unsafe { fmi2DeSerializeFMUstate(fmu.component(), bytes.as_ptr().cast(), bytes.len(), state) }
}

#[test]
fn restore_and_rerun_is_bit_identical() {
    let fmu = running("save");
    fmu.run(0.0, 0.01, 0, 50);
    let mut state = ptr::null_mut();
    assert_eq!(
        unsafe { fmi2GetFMUstate(fmu.component(), &mut state) },
        fmi2OK
    );
    assert!(!state.is_null());
    let first = fmu.run(0.0, 0.01, 50, 100);
    assert_eq!(unsafe { fmi2SetFMUstate(fmu.component(), state) }, fmi2OK);
    assert_eq!(fmu.get_integer_vr(STEPS), (fmi2OK, 50));
    assert_eq!(
        fmu.run(0.0, 0.01, 50, 100),
        first,
        "same outputs, same expected time"
    );
    // The restored layer state includes the next communication point.
    assert_eq!(unsafe { fmi2SetFMUstate(fmu.component(), state) }, fmi2OK);
    assert_eq!(fmu.do_step(1.5, 0.01), fmi2Error);
    // The refused step put the instance into the error state; the state leaves it again.
    assert_eq!(fmu.do_step(0.5, 0.01), fmi2Error);
    assert_eq!(unsafe { fmi2SetFMUstate(fmu.component(), state) }, fmi2OK);
    // Reuse: GetFMUstate into the existing state overwrites it in place.
    assert_eq!(fmu.do_step(0.5, 0.01), fmi2OK);
    let before = state;
    assert_eq!(
        unsafe { fmi2GetFMUstate(fmu.component(), &mut state) },
        fmi2OK
    );
    assert_eq!(state, before);
    let again = fmu.run(0.0, 0.01, 51, 10);
    assert_eq!(unsafe { fmi2SetFMUstate(fmu.component(), state) }, fmi2OK);
    assert_eq!(fmu.run(0.0, 0.01, 51, 10), again);
    assert_eq!(
        unsafe { fmi2FreeFMUstate(fmu.component(), &mut state) },
        fmi2OK
    );
    assert!(state.is_null());
}

#[test]
fn a_state_restores_an_instance_in_the_error_or_terminated_state() {
    let fmu = running("recover");
    fmu.run(0.0, 0.01, 0, 5);
    let mut state = ptr::null_mut();
    assert_eq!(
        unsafe { fmi2GetFMUstate(fmu.component(), &mut state) },
        fmi2OK
    );
    let expected = fmu.run(0.0, 0.01, 5, 5);
    assert_eq!(unsafe { fmi2Terminate(fmu.component()) }, fmi2OK);
    assert_eq!(unsafe { fmi2SetFMUstate(fmu.component(), state) }, fmi2OK);
    assert_eq!(fmu.run(0.0, 0.01, 5, 5), expected);
    // A second instance that failed to initialize is revived by the first one's state.
    let failed = oscillator("failed");
    assert_eq!(failed.set_real_vr(K, -1.0), fmi2OK);
    assert_eq!(failed.setup(0.0, None), fmi2OK);
    assert_eq!(
        unsafe { fmi2EnterInitializationMode(failed.component()) },
        fmi2OK
    );
    assert_eq!(
        unsafe { fmi2ExitInitializationMode(failed.component()) },
        fmi2Error
    );
    assert_eq!(failed.do_step(0.05, 0.01), fmi2Error);
    assert_eq!(
        unsafe { fmi2SetFMUstate(failed.component(), state) },
        fmi2OK
    );
    assert_eq!(failed.run(0.0, 0.01, 5, 5), expected);
    unsafe { fmi2FreeFMUstate(fmu.component(), &mut state) };
}

#[test]
fn serialized_states_carry_over_to_a_fresh_instance() {
    let fmu = running("origin");
    fmu.run(0.0, 0.02, 0, 30);
    let mut state = ptr::null_mut();
    assert_eq!(
        unsafe { fmi2GetFMUstate(fmu.component(), &mut state) },
        fmi2OK
    );
    let bytes = serialize(&fmu, state);
    assert!(bytes.starts_with(b"FLXFMI2S"));
    let expected = fmu.run(0.0, 0.02, 30, 60);

    let fresh = oscillator("copy");
    let mut copy = ptr::null_mut();
    assert_eq!(
        deserialize(&fresh, &bytes, &mut copy),
        fmi2OK,
        "{:?}",
        fresh.take_lines()
    );
    assert_eq!(
        serialize(&fresh, copy),
        bytes,
        "serialization is deterministic"
    );
    assert_eq!(unsafe { fmi2SetFMUstate(fresh.component(), copy) }, fmi2OK);
    assert_eq!(fresh.run(0.0, 0.02, 30, 60), expected);
    // Deserializing into an existing state reuses it.
    let before = copy;
    assert_eq!(deserialize(&fresh, &bytes, &mut copy), fmi2OK);
    assert_eq!(copy, before);
    unsafe {
        fmi2FreeFMUstate(fresh.component(), &mut copy);
        fmi2FreeFMUstate(fmu.component(), &mut state);
    }
}

#[test]
fn wrong_sizes_garbage_and_foreign_states_are_rejected() {
    let fmu = running("checks");
    let mut state = ptr::null_mut();
    assert_eq!(
        unsafe { fmi2GetFMUstate(fmu.component(), &mut state) },
        fmi2OK
    );
    let bytes = serialize(&fmu, state);
    fmu.take_lines();
    let n = bytes.len();
    let mut buffer = vec![0u8; n + 1];
    unsafe {
        for size in [n - 1, n + 1, 0] {
            let status =
                fmi2SerializeFMUstate(fmu.component(), state, buffer.as_mut_ptr().cast(), size);
            assert_eq!(status, fmi2Error, "size {size}");
        }
        assert_eq!(
            fmi2SerializeFMUstate(fmu.component(), state, ptr::null_mut(), n),
            fmi2Error
        );
        assert_eq!(
            fmi2SerializedFMUstateSize(fmu.component(), state, ptr::null_mut()),
            fmi2Error
        );
        assert_eq!(
            fmi2SerializedFMUstateSize(fmu.component(), ptr::null_mut(), &mut 0),
            fmi2Error
        );
    }
    assert_eq!(fmu.take_errors().len(), 6);

    let mut flipped_magic = bytes.clone();
    flipped_magic[0] ^= 1;
    let mut version = bytes.clone();
    version[8] = 9;
    let mut bad_bool = bytes.clone();
    *bad_bool.last_mut().unwrap() = 7;
    let mut longer = bytes.clone();
    longer.push(0);
    let foreign = {
        let other = instance_of(&OTHER_DEFINITION, "other");
        let mut s = ptr::null_mut();
        assert_eq!(
            unsafe { fmi2GetFMUstate(other.component(), &mut s) },
            fmi2OK
        );
        let b = serialize(&other, s);
        unsafe { fmi2FreeFMUstate(other.component(), &mut s) };
        b
    };
    let cases: [(&str, &[u8], &str); 8] = [
        ("magic", &flipped_magic, "wrong magic"),
        ("version", &version, "format version 9"),
        ("truncated", &bytes[..n - 3], "declares a payload"),
        ("header only", &bytes[..10], "truncated"),
        ("oversized", &longer, "declares a payload"),
        ("changed last byte", &bad_bool, "checksum"),
        ("empty", &[], "truncated"),
        ("other FMU", &foreign, "oscillator2"),
    ];
    for (what, data, needle) in cases {
        let mut target = ptr::null_mut();
        assert_eq!(deserialize(&fmu, data, &mut target), fmi2Error, "{what}");
        assert!(target.is_null(), "{what}");
        let errors = fmu.take_errors();
        assert!(
            errors.len() == 1
                && errors[0].message.starts_with("fmi2DeSerializeFMUstate: ")
                && errors[0].message.contains(needle),
            "{what}: {errors:?}"
        );
    }
    // A state of another FMU's definition is refused by SetFMUstate as well.
    let other = instance_of(&OTHER_DEFINITION, "other");
    assert_eq!(
        unsafe { fmi2SetFMUstate(other.component(), state) },
        fmi2Error
    );
    assert!(other.take_errors()[0]
        .message
        .contains("no FMU state of oscillator2"));
    // One flipped bit anywhere, or one changed byte, is refused with a message.
    for at in 0..n {
        for flip in [0x01u8, 0x80, 0xff] {
            let mut corrupt = bytes.clone();
            corrupt[at] ^= flip;
            let mut target = ptr::null_mut();
            assert_eq!(
                deserialize(&fmu, &corrupt, &mut target),
                fmi2Error,
                "byte {at} of {n} xor {flip:#04x}"
            );
            assert!(target.is_null());
            let errors = fmu.take_errors();
            assert!(
                errors.len() == 1 && errors[0].message.starts_with("fmi2DeSerializeFMUstate: "),
                "byte {at} xor {flip:#04x}: {errors:?}"
            );
        }
    }
    let mut garbage = [0u64; 8];
    assert_eq!(
        unsafe { fmi2SetFMUstate(fmu.component(), garbage.as_mut_ptr().cast()) },
        fmi2Error
    );
    unsafe { fmi2FreeFMUstate(fmu.component(), &mut state) };
}

/// Where the payload of serialized `bytes` starts: after the magic (8 bytes), the format
/// version (4), the model identifier and the GUID (each a u32 length and its bytes), the
/// payload length (8) and the checksum (4).
fn payload_start(bytes: &[u8]) -> usize {
    let text_end = |at: usize| {
        let len = u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
        at + 4 + len as usize
    };
    text_end(text_end(12)) + 12
}

/// `bytes` with `patch` written at `offset` of the payload and the checksum recomputed over
/// the changed payload: what a crafted buffer looks like to the checks.
fn crafted(bytes: &[u8], offset: usize, patch: &[u8]) -> Vec<u8> {
    let start = payload_start(bytes);
    let mut out = bytes.to_vec();
    out[start + offset..start + offset + patch.len()].copy_from_slice(patch);
    let checksum = fmi2_export::fmu_state::fnv1a(&out[start..]);
    out[start - 4..start].copy_from_slice(&checksum.to_le_bytes());
    out
}

/// Checks that fmi2DeSerializeFMUstate refuses the crafted payload `data` (the case `what`):
/// fmi2Error, no state made, one error line of that function containing `needle`; then
/// restores `state` on `fmu` (the refusal put the instance into the error state).
fn assert_refused(fmu: &TestInstance, state: fmi2FMUstate, data: &[u8], what: &str, needle: &str) {
    let mut target = ptr::null_mut();
    assert_eq!(deserialize(fmu, data, &mut target), fmi2Error, "{what}");
    assert!(target.is_null(), "{what}");
    let errors = fmu.take_errors();
    assert!(
        errors.len() == 1
            && errors[0].message.starts_with("fmi2DeSerializeFMUstate: ")
            && errors[0].message.contains(needle),
        "{what}: {errors:?}"
    );
    assert_eq!(unsafe { fmi2SetFMUstate(fmu.component(), state) }, fmi2OK);
}

#[test]
fn crafted_payloads_with_impossible_times_are_rejected() {
    let fmu = running("crafted");
    let mut state = ptr::null_mut();
    assert_eq!(
        unsafe { fmi2GetFMUstate(fmu.component(), &mut state) },
        fmi2OK
    );
    let bytes = serialize(&fmu, state);
    fmu.take_lines();
    // The payload starts with the layer's progress: state code (u32), startTime (f64),
    // stopTime and tolerance (each a Boolean and an f64), the next communication point and
    // the last successful time (f64 each).
    let (start, stop, tolerance, next, last) = (4, 4 + 8, 4 + 8 + 9, 4 + 8 + 18, 4 + 8 + 18 + 8);
    let f = |x: f64| x.to_le_bytes().to_vec();
    let present = |x: f64| [vec![1u8], f(x)].concat();
    // A crafted buffer with possible times is accepted: the crafting itself is sound.
    let mut target = ptr::null_mut();
    let possible = crafted(&bytes, next, &f(0.5));
    assert_eq!(deserialize(&fmu, &possible, &mut target), fmi2OK);
    assert_eq!(unsafe { fmi2SetFMUstate(fmu.component(), target) }, fmi2OK);
    assert_eq!(fmu.do_step(0.5, 0.1), fmi2OK, "{:?}", fmu.take_lines());
    let cases: [(&str, usize, Vec<u8>, &str); 9] = [
        ("startTime NaN", start, f(f64::NAN), "startTime = NaN"),
        (
            "startTime -inf",
            start,
            f(f64::NEG_INFINITY),
            "startTime = -inf",
        ),
        ("stopTime NaN", stop, present(f64::NAN), "stopTime = NaN"),
        (
            "stopTime before startTime",
            stop,
            present(-1.0),
            "stopTime = -1.0",
        ),
        ("tolerance 0", tolerance, present(0.0), "tolerance = 0.0"),
        (
            "tolerance NaN",
            tolerance,
            present(f64::NAN),
            "tolerance = NaN",
        ),
        (
            "next point inf",
            next,
            f(f64::INFINITY),
            "next communication point = inf",
        ),
        (
            "next point NaN",
            next,
            f(f64::NAN),
            "next communication point = NaN",
        ),
        (
            "last time NaN",
            last,
            f(f64::NAN),
            "last successful time = NaN",
        ),
    ];
    for (what, offset, patch, needle) in cases {
        assert_refused(&fmu, state, &crafted(&bytes, offset, &patch), what, needle);
    }
    unsafe { fmi2FreeFMUstate(fmu.component(), &mut state) };
}

#[test]
fn crafted_payloads_with_values_a_set_refuses_are_rejected() {
    let fmu = running("crafted-values");
    let mut state = ptr::null_mut();
    assert_eq!(
        unsafe { fmi2GetFMUstate(fmu.component(), &mut state) },
        fmi2OK
    );
    let bytes = serialize(&fmu, state);
    fmu.take_lines();
    // After the layer's progress (48 bytes) the oscillator writes m, k, c, x0, F, x, ... as
    // f64 and then its Integers (the test model's `serialize_state`).
    let (m, f_input, x_output) = (48, 48 + 4 * 8, 48 + 5 * 8);
    let f = |x: f64| x.to_le_bytes().to_vec();
    // Values a Set accepts, and an output (which no Set writes), are restored.
    for (what, offset, value) in [("F = 0.25", f_input, 0.25), ("x = NaN", x_output, f64::NAN)] {
        let mut target = ptr::null_mut();
        let data = crafted(&bytes, offset, &f(value));
        assert_eq!(deserialize(&fmu, &data, &mut target), fmi2OK, "{what}");
        unsafe { fmi2FreeFMUstate(fmu.component(), &mut target) };
    }
    for (what, offset, value, needle) in [
        (
            "input F = NaN",
            f_input,
            f64::NAN,
            "F (vr 5) that a Set refuses: NaN",
        ),
        (
            "input F = inf",
            f_input,
            f64::INFINITY,
            "F (vr 5) that a Set refuses: inf",
        ),
        (
            "parameter m = 1e4",
            m,
            1e4,
            "m (vr 1) that a Set refuses: 10000.0 is outside",
        ),
    ] {
        assert_refused(
            &fmu,
            state,
            &crafted(&bytes, offset, &f(value)),
            what,
            needle,
        );
    }
    unsafe { fmi2FreeFMUstate(fmu.component(), &mut state) };
}

#[test]
fn a_state_is_freed_only_by_the_instance_that_made_it() {
    let maker = running("maker");
    let other = running("other");
    let mut state = ptr::null_mut();
    assert_eq!(
        unsafe { fmi2GetFMUstate(maker.component(), &mut state) },
        fmi2OK
    );
    let made = state;
    // Another instance of the same FMU may restore it, but not free it (its maker would free it
    // a second time).
    assert_eq!(unsafe { fmi2SetFMUstate(other.component(), state) }, fmi2OK);
    assert_eq!(
        unsafe { fmi2FreeFMUstate(other.component(), &mut state) },
        fmi2Error
    );
    assert_eq!(state, made, "a refused free leaves the pointer");
    let errors = other.take_errors();
    assert!(
        errors.len() == 1
            && errors[0].message
                == "fmi2FreeFMUstate: *FMUstate is no live state of this instance (a state is freed by the instance that made it)",
        "{errors:?}"
    );
    // The state is intact: its maker restores and frees it.
    assert_eq!(unsafe { fmi2SetFMUstate(maker.component(), state) }, fmi2OK);
    assert_eq!(
        unsafe { fmi2FreeFMUstate(maker.component(), &mut state) },
        fmi2OK
    );
    assert!(state.is_null());
    // A state of another FMU is refused as the slot of fmi2GetFMUstate and by fmi2FreeFMUstate.
    let foreign_fmu = instance_of(&OTHER_DEFINITION, "foreign");
    let mut foreign = ptr::null_mut();
    assert_eq!(
        unsafe { fmi2GetFMUstate(foreign_fmu.component(), &mut foreign) },
        fmi2OK
    );
    let mut slot = foreign;
    for what in ["fmi2GetFMUstate", "fmi2FreeFMUstate"] {
        let status = unsafe {
            if what == "fmi2GetFMUstate" {
                fmi2GetFMUstate(maker.component(), &mut slot)
            } else {
                fmi2FreeFMUstate(maker.component(), &mut slot)
            }
        };
        assert_eq!(status, fmi2Error, "{what}");
        assert_eq!(slot, foreign, "{what} leaves the slot");
        let errors = maker.take_errors();
        assert!(
            errors.len() == 1
                && errors[0].message.starts_with(what)
                && errors[0]
                    .message
                    .ends_with("*FMUstate is no FMU state of oscillator"),
            "{what}: {errors:?}"
        );
        assert_eq!(maker.reset(), fmi2OK, "{what}: reset from the error state");
    }
    unsafe { fmi2FreeFMUstate(foreign_fmu.component(), &mut foreign) };
}
