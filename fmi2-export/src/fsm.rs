//! The Co-Simulation state machine of FMI 2.0 (section 4.2.4): the states of an instance, which
//! function may be called in which state, and which variable may be set or read in which state.

use crate::definition::{Causality, Initial, Variability, Variable};

/// State of an instance. `StepInProgress` and `StepCanceled` do not exist here: steps are never
/// asynchronous.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FsmState {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    Fatal,
}

impl FsmState {
    /// Every state.
    pub const ALL: [FsmState; 7] = [
        FsmState::Instantiated,
        FsmState::InitializationMode,
        FsmState::StepComplete,
        FsmState::StepFailed,
        FsmState::Terminated,
        FsmState::Error,
        FsmState::Fatal,
    ];

    /// The state's bit in the state sets of [`Call`] and [`crate::vr_index::Access`].
    pub const fn bit(self) -> u8 {
        1 << self as u8
    }

    /// Stable code used in serialized FMU states.
    pub const fn code(self) -> u32 {
        self as u32
    }

    /// Inverse of [`FsmState::code`].
    pub fn from_code(code: u32) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.code() == code)
    }

    /// Human-readable name for log messages.
    pub const fn name(self) -> &'static str {
        match self {
            FsmState::Instantiated => "instantiated",
            FsmState::InitializationMode => "initialization mode",
            FsmState::StepComplete => "step complete",
            FsmState::StepFailed => "step failed",
            FsmState::Terminated => "terminated",
            FsmState::Error => "error",
            FsmState::Fatal => "fatal",
        }
    }
}

const I: u8 = FsmState::Instantiated.bit();
const INIT: u8 = FsmState::InitializationMode.bit();
const SC: u8 = FsmState::StepComplete.bit();
const SF: u8 = FsmState::StepFailed.bit();
const T: u8 = FsmState::Terminated.bit();
const E: u8 = FsmState::Error.bit();

/// The functions whose admissibility depends on the state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetValues,
    SetValues,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializeFmuState,
    DeSerializeFmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
}

impl Call {
    /// The states in which the call is allowed, as a bit set: the table of FMI 2.0, section
    /// 4.2.4. In the error state only reset, restoring a state saved before, freeing states,
    /// the Get functions (for debugging: the values are those the error left), status queries
    /// and logging remain; a state is not saved there (FMI 2.0, section 2.1.3: a restart is
    /// from a state "called before in non-erroneous state"). After a fatal error nothing.
    const fn allowed(self) -> u8 {
        match self {
            Call::SetDebugLogging => I | INIT | SC | SF | T | E,
            Call::SetupExperiment | Call::EnterInitializationMode => I,
            Call::ExitInitializationMode => INIT,
            Call::Terminate => SC | SF,
            Call::Reset | Call::SetFmuState | Call::FreeFmuState | Call::DeSerializeFmuState => {
                I | INIT | SC | SF | T | E
            }
            Call::GetValues => INIT | SC | SF | T | E,
            Call::GetDirectionalDerivative => INIT | SC | SF | T,
            Call::SetValues | Call::SetRealInputDerivatives => I | INIT | SC,
            Call::GetFmuState | Call::SerializeFmuState => I | INIT | SC | SF | T,
            Call::GetRealOutputDerivatives => SC | SF | T,
            Call::DoStep => SC,
            Call::CancelStep => 0,
            Call::GetStatus => SC | SF | T | E,
        }
    }

    /// Whether the call is allowed in `state`.
    pub const fn is_allowed_in(self, state: FsmState) -> bool {
        self.allowed() & state.bit() != 0
    }
}

/// Whether `variable` may be set in `state` (the call itself being allowed there); the error
/// says why not.
pub fn check_set(state: FsmState, variable: &Variable) -> Result<(), &'static str> {
    if variable.causality == Causality::Independent {
        return Err("the independent variable cannot be set");
    }
    if variable.variability == Variability::Constant {
        return Err("a constant cannot be set");
    }
    let initial = variable.effective_initial();
    if initial == Some(Initial::Calculated) {
        return Err("a calculated variable cannot be set");
    }
    let is_input = variable.causality == Causality::Input;
    match state {
        // Inputs are accepted while instantiated too: fmpy sets their start values there.
        FsmState::Instantiated | FsmState::InitializationMode => {
            if is_input || matches!(initial, Some(Initial::Exact | Initial::Approx)) {
                Ok(())
            } else {
                Err("only inputs and variables with initial exact or approx can be set before initialization ends")
            }
        }
        FsmState::StepComplete => {
            let tunable_parameter = variable.causality == Causality::Parameter
                && variable.variability == Variability::Tunable;
            if is_input || tunable_parameter {
                Ok(())
            } else {
                Err("after initialization only inputs and tunable parameters can be set")
            }
        }
        _ => Err("no variable can be set in this state"),
    }
}

/// Whether `variable` may be read in `state` (the call itself being allowed there).
pub fn check_get(state: FsmState, variable: &Variable) -> Result<(), &'static str> {
    if state == FsmState::InitializationMode && variable.causality == Causality::Local {
        return Err("a local variable cannot be read in initialization mode");
    }
    Ok(())
}
