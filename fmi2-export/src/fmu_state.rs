//! FMU states: in-memory snapshots for `fmi2GetFMUstate`/`fmi2SetFMUstate` and their portable
//! serialization.
//!
//! Serialized layout (all integers little-endian):
//! `magic "FLXFMI2S"`, `format version: u32`, `model identifier: u32 length + UTF-8`,
//! `guid: u32 length + UTF-8`, `payload length: u64`, `payload checksum: u32` (32-bit FNV-1a
//! of the payload), then the payload: the layer's [`Progress`] followed by
//! [`crate::Model::serialize_state`]. Reading checks every one of these exactly; a truncated or
//! oversized buffer is an error, and so is any change of the payload (the checksum changes with
//! every single changed byte, see [`fnv1a`]). A payload with a recomputed checksum is checked
//! for what it holds: the layer's times (`read_progress`) and the values of the parameters and
//! inputs, as the Set functions check them. Version 1 had no checksum; version 2 wrote the
//! model's variables in an order each FMU crate listed by hand.

use std::ptr::NonNull;

use crate::definition::{
    Causality, FmuDefinition, Initial, Model, ModelError, Variability, VariableType,
};
use crate::fsm::FsmState;
use crate::instance::{check_integer, check_real, fresh_model, Progress, StopTime};
use crate::state::{StateReader, StateWriter};

/// What the tag of a [`SavedState`] is made of, as for an instance's: a static whose address
/// differs between libraries.
static SAVED_STATE_TAG_SITE: [u8; 8] = *b"FLXFMI2F";

/// Tag at the start of every live [`SavedState`]: the address of [`SAVED_STATE_TAG_SITE`] in
/// this library, so that a state made by another library (another FMU on this layer, or another
/// copy of this one, whose model code it calls) is refused.
fn saved_state_tag() -> u64 {
    std::ptr::addr_of!(SAVED_STATE_TAG_SITE).addr() as u64
}
/// First bytes of a serialized state.
pub const MAGIC: &[u8; 8] = b"FLXFMI2S";
/// Version of the serialized layout (2: with the payload checksum; 3: the FMU crates write
/// their variables in the order of their variable tables, [`crate::fmu_variables!`]).
pub const FORMAT_VERSION: u32 = 3;

/// The 32-bit FNV-1a hash of `bytes`. Every step, `h -> (h ^ byte) * prime`, is a bijection of
/// `h` for a fixed byte and gives different results for different bytes at the same `h`, so two
/// inputs of the same length that differ in exactly one byte always hash differently: one
/// corrupted byte (or bit) of a payload is always detected.
pub fn fnv1a(bytes: &[u8]) -> u32 {
    const OFFSET: u32 = 0x811c_9dc5;
    const PRIME: u32 = 0x0100_0193;
    bytes
        .iter()
        .fold(OFFSET, |h, &b| (h ^ u32::from(b)).wrapping_mul(PRIME))
}

/// A snapshot of an instance. `repr(C)` keeps the tag at offset 0.
#[repr(C)]
pub struct SavedState {
    tag: u64,
    /// The GUID of the FMU that took it: a state is only restored into the same FMU.
    pub(crate) guid: &'static str,
    pub(crate) progress: Progress,
    pub(crate) model: Box<dyn Model>,
}

impl SavedState {
    /// A snapshot of `model` and `progress`.
    pub fn capture(definition: &FmuDefinition, progress: Progress, model: &dyn Model) -> Self {
        SavedState {
            tag: saved_state_tag(),
            guid: definition.guid,
            progress,
            model: model.clone_box(),
        }
    }

    /// Whether the tag is intact and the state belongs to `definition`.
    pub(crate) fn belongs_to(&self, definition: &FmuDefinition) -> bool {
        self.tag == saved_state_tag() && self.guid == definition.guid
    }

    /// Invalidates the tag before the state is freed.
    pub(crate) fn clear_tag(&mut self) {
        self.tag = 0;
    }

    /// The portable encoding.
    pub fn serialize(&self, definition: &FmuDefinition) -> Vec<u8> {
        let mut payload = StateWriter::new();
        write_progress(&mut payload, &self.progress);
        self.model.serialize_state(&mut payload);
        let payload = payload.into_bytes();

        let mut out = StateWriter::new();
        out.bytes(MAGIC);
        out.u32(FORMAT_VERSION);
        write_text(&mut out, definition.model_identifier);
        write_text(&mut out, definition.guid);
        out.u64(payload.len() as u64);
        out.u32(fnv1a(&payload));
        out.bytes(&payload);
        out.into_bytes()
    }

    /// Reads what [`SavedState::serialize`] wrote, for the FMU `definition`.
    pub fn deserialize(definition: &FmuDefinition, bytes: &[u8]) -> Result<Self, String> {
        let mut input = StateReader::new(bytes);
        let magic = input.bytes(MAGIC.len()).map_err(message)?;
        if magic != MAGIC {
            return Err("the buffer is no serialized FMU state of this layer (wrong magic)".into());
        }
        let version = input.u32().map_err(message)?;
        if version != FORMAT_VERSION {
            return Err(format!(
                "serialized FMU state has format version {version}, expected {FORMAT_VERSION}"
            ));
        }
        let identifier = read_text(&mut input)?;
        if identifier != definition.model_identifier {
            return Err(format!(
                "serialized FMU state belongs to model {identifier:?}, not {:?}",
                definition.model_identifier
            ));
        }
        let guid = read_text(&mut input)?;
        if guid != definition.guid {
            return Err(format!(
                "serialized FMU state has GUID {guid:?}, this FMU has {:?}",
                definition.guid
            ));
        }
        let declared = input.u64().map_err(message)?;
        let checksum = input.u32().map_err(message)?;
        let remaining = input.remaining() as u64;
        if declared != remaining {
            return Err(format!(
                "serialized FMU state declares a payload of {declared} bytes, the buffer holds {remaining}"
            ));
        }
        let actual = fnv1a(&bytes[bytes.len() - input.remaining()..]);
        if actual != checksum {
            return Err(format!(
                "serialized FMU state is corrupt: its payload checksum is {actual:#010x}, the header says {checksum:#010x}"
            ));
        }
        let progress = read_progress(&mut input)?;
        let mut model = fresh_model(definition)?;
        model.deserialize_state(&mut input).map_err(message)?;
        if input.remaining() != 0 {
            return Err(format!(
                "serialized FMU state has {} bytes the model did not read",
                input.remaining()
            ));
        }
        check_settable_values(definition, &*model)?;
        Ok(SavedState {
            tag: saved_state_tag(),
            guid: definition.guid,
            progress,
            model,
        })
    }
}

/// Checks the values of the variables a Set may write (parameters and inputs, not constants or
/// calculated ones) in a deserialized `model` as the Set functions do: a Real finite and within
/// `min`/`max`, an Integer within them. A state serialized by this layer passes (its values
/// came from the table's start values or through those checks); a buffer whose checksum was
/// recomputed over other values could otherwise restore an input or a parameter that
/// `fmi2SetReal` refuses (a NaN input, integrated by the next step).
fn check_settable_values(definition: &FmuDefinition, model: &dyn Model) -> Result<(), String> {
    for variable in definition.variables {
        let settable = matches!(variable.causality, Causality::Parameter | Causality::Input)
            && variable.variability != Variability::Constant
            && variable.effective_initial() != Some(Initial::Calculated);
        if !settable {
            continue;
        }
        let vr = variable.value_reference;
        let checked = match variable.kind {
            VariableType::Real { .. } => model.get_real(vr).map(|v| check_real(variable, v)),
            VariableType::Integer { .. } => {
                model.get_integer(vr).map(|v| check_integer(variable, v))
            }
            VariableType::Boolean { .. } => None,
        };
        if let Some(Err(why)) = checked {
            return Err(format!(
                "serialized FMU state holds a value of {} (vr {vr}) that a Set refuses: {why}",
                variable.name
            ));
        }
    }
    Ok(())
}

/// The FMU states an instance has handed out and not yet seen freed. FMI 2.0 makes the instance
/// own its states: `fmi2FreeFMUstate` frees one, and `fmi2FreeInstance` frees every one still
/// held (dropping the registry frees them).
#[derive(Default)]
pub(crate) struct OwnedStates {
    live: Vec<NonNull<SavedState>>,
}

impl OwnedStates {
    /// Moves `state` to the heap, records it and returns the pointer handed to the importer.
    pub(crate) fn adopt(&mut self, state: SavedState) -> NonNull<SavedState> {
        let raw = NonNull::from(Box::leak(Box::new(state)));
        self.live.push(raw);
        raw
    }

    /// Frees `state` if this instance owns it; false (and nothing freed) otherwise.
    pub(crate) fn free(&mut self, state: *const SavedState) -> bool {
        let Some(at) = self
            .live
            .iter()
            .position(|p| std::ptr::eq(p.as_ptr(), state))
        else {
            return false;
        };
        let raw = self.live.swap_remove(at);
        // SAFETY: `raw` came from `Box::leak` in `adopt` and was removed from the registry, so it
        // is freed exactly once.
        let mut boxed = unsafe { Box::from_raw(raw.as_ptr()) };
        boxed.clear_tag();
        true
    }

    /// How many states are live.
    pub(crate) fn len(&self) -> usize {
        self.live.len()
    }
}

impl Drop for OwnedStates {
    fn drop(&mut self) {
        for raw in self.live.drain(..) {
            // SAFETY: as in `free`: every pointer of the registry is a leaked box freed only here.
            let mut boxed = unsafe { Box::from_raw(raw.as_ptr()) };
            boxed.clear_tag();
        }
    }
}

fn message(error: ModelError) -> String {
    match error {
        ModelError::Discard(m) | ModelError::Error(m) => m,
    }
}

fn write_text(out: &mut StateWriter, text: &str) {
    out.u32(text.len() as u32);
    out.bytes(text.as_bytes());
}

fn read_text(input: &mut StateReader<'_>) -> Result<String, String> {
    let len = input.u32().map_err(message)? as usize;
    let bytes = input.bytes(len).map_err(message)?;
    String::from_utf8(bytes.to_vec())
        .map_err(|_| "serialized FMU state holds a name that is not UTF-8".to_string())
}

fn write_optional(out: &mut StateWriter, value: Option<f64>) {
    out.bool(value.is_some());
    out.f64(value.unwrap_or(0.0));
}

fn read_optional(input: &mut StateReader<'_>) -> Result<Option<f64>, String> {
    let present = input.bool().map_err(message)?;
    let value = input.f64().map_err(message)?;
    Ok(present.then_some(value))
}

fn write_progress(out: &mut StateWriter, p: &Progress) {
    out.u32(p.state.code());
    out.f64(p.start_time);
    write_optional(out, p.stop_time.time());
    write_optional(out, p.tolerance);
    out.f64(p.next_time);
    out.f64(p.last_successful_time);
    out.bool(p.terminated);
    out.bool(p.needs_initialize);
}

/// Reads the layer's [`Progress`] and checks its times as `fmi2SetupExperiment` and
/// `fmi2DoStep` would have: a finite start time, a stop time (if any) finite and not before
/// it, a tolerance (if any) finite and positive, finite communication points. A payload
/// whose checksum was recomputed over other values (a crafted buffer) is refused with the
/// field it names, instead of restoring an infinite expected communication point, which
/// every `tc` would then match, or a NaN one, which none would.
fn read_progress(input: &mut StateReader<'_>) -> Result<Progress, String> {
    let code = input.u32().map_err(message)?;
    let state = FsmState::from_code(code)
        .filter(|s| !matches!(s, FsmState::Error | FsmState::Fatal))
        .ok_or_else(|| format!("serialized FMU state holds the invalid state code {code}"))?;
    let start_time = input.f64().map_err(message)?;
    let stop_time = read_optional(input)?;
    let tolerance = read_optional(input)?;
    let next_time = input.f64().map_err(message)?;
    let last_successful_time = input.f64().map_err(message)?;
    let invalid = |what: String| Err(format!("serialized FMU state holds {what}"));
    for (name, time) in [
        ("startTime", start_time),
        ("the next communication point", next_time),
        ("the last successful time", last_successful_time),
    ] {
        if !time.is_finite() {
            return invalid(format!("{name} = {time:?}, which is not finite"));
        }
    }
    if let Some(stop) = stop_time.filter(|&stop| !(stop.is_finite() && stop >= start_time)) {
        return invalid(format!(
            "stopTime = {stop:?}, which is not finite and at or after startTime = {start_time:?}"
        ));
    }
    if let Some(tol) = tolerance.filter(|&tol| !(tol.is_finite() && tol > 0.0)) {
        return invalid(format!("tolerance = {tol:?}, which is not finite and > 0"));
    }
    Ok(Progress {
        state,
        start_time,
        stop_time: StopTime::new(stop_time),
        tolerance,
        next_time,
        last_successful_time,
        terminated: input.bool().map_err(message)?,
        needs_initialize: input.bool().map_err(message)?,
    })
}

impl crate::instance::Instance {
    /// `fmi2GetFMUstate` into a new snapshot.
    pub fn capture_state(&self) -> crate::instance::Outcome<SavedState> {
        self.require(crate::fsm::Call::GetFmuState)?;
        Ok(SavedState::capture(
            self.definition,
            self.progress,
            &*self.model,
        ))
    }

    /// `fmi2SetFMUstate`: restores the model and the layer's bookkeeping.
    pub fn restore_state(&mut self, saved: &SavedState) -> crate::instance::Outcome {
        self.require(crate::fsm::Call::SetFmuState)?;
        if !saved.progress.state.belongs_to(self.interface) {
            return Err(crate::instance::Refusal::error(format!(
                "FMUstate was taken in state {} of an instance of another interface; this is a {} instance",
                saved.progress.state.name(),
                self.interface.name()
            )));
        }
        self.model = crate::definition::ModelBox::new(saved.model.clone_box());
        self.progress = saved.progress;
        if self.interface == crate::fsm::Interface::ModelExchange {
            // The time of `fmi2SetTime` is the layer's; the model gets it back.
            let time = self.progress.next_time;
            self.continuous_mut()?.set_time(time);
        }
        // A state is never captured in the error state (`Call::GetFmuState`), so restoring one
        // leaves it.
        self.clear_error();
        Ok(())
    }
}
