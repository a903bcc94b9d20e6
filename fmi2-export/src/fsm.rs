//! The state machines of FMI 2.0, Co-Simulation (section 4.2.4) and Model Exchange (section
//! 3.2.3): the states of an instance, which function may be called in which state (and with
//! which interface), and which variable may be set or read in which state.

use crate::definition::{Causality, Initial, Variability, Variable, VariableType};

/// The interface an instance was instantiated with (`fmuType` of `fmi2Instantiate`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    /// `fmi2CoSimulation`: the FMU integrates itself between communication points
    /// (`fmi2DoStep`; FMI 2.0, chapter 4).
    CoSimulation,
    /// `fmi2ModelExchange`: the importer integrates the continuous states from the derivatives
    /// the FMU returns (`fmi2SetTime`, `fmi2SetContinuousStates`, `fmi2GetDerivatives`; FMI 2.0,
    /// chapter 3).
    ModelExchange,
}

impl Interface {
    /// The name in log messages.
    pub const fn name(self) -> &'static str {
        match self {
            Interface::CoSimulation => "Co-Simulation",
            Interface::ModelExchange => "Model Exchange",
        }
    }
}

/// State of an instance. `StepInProgress` and `StepCanceled` do not exist here: steps are never
/// asynchronous. `StepComplete` and `StepFailed` are states of Co-Simulation instances only,
/// `EventMode` and `ContinuousTimeMode` of Model Exchange instances only; the others are
/// common.
///
/// Each variant is named after the standard's state and lists the calls it allows besides the
/// five that every state but [`FsmState::Fatal`] allows (`fmi2SetDebugLogging`, `fmi2Reset`,
/// `fmi2SetFMUstate`, `fmi2FreeFMUstate`, `fmi2DeSerializeFMUstate`) and `fmi2FreeInstance`,
/// which is allowed always; [`Call::is_allowed_in`] is the table itself. "Get" is
/// `fmi2GetReal`/`Integer`/`Boolean`/`String`, "Set" the four Set functions (which variables a
/// Set may change there is [`check_set`]), "serializing" `fmi2SerializedFMUstateSize` and
/// `fmi2SerializeFMUstate`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FsmState {
    /// *instantiated*: after `fmi2Instantiate` and `fmi2Reset`. Allows `fmi2SetupExperiment`,
    /// `fmi2EnterInitializationMode`, Set, `fmi2SetRealInputDerivatives`, `fmi2GetFMUstate`,
    /// serializing and `fmi2GetNominalsOfContinuousStates`; no Get.
    Instantiated,
    /// *initializationMode*: after `fmi2EnterInitializationMode`. Allows
    /// `fmi2ExitInitializationMode`, Get, Set, `fmi2GetDirectionalDerivative`,
    /// `fmi2SetRealInputDerivatives`, `fmi2GetFMUstate`, serializing, `fmi2GetEventIndicators`
    /// and `fmi2GetContinuousStates`.
    InitializationMode,
    /// *stepComplete* (Co-Simulation): after `fmi2ExitInitializationMode` and each successful
    /// `fmi2DoStep`. Allows `fmi2DoStep`, `fmi2Terminate`, Get, Set,
    /// `fmi2GetDirectionalDerivative`, `fmi2SetRealInputDerivatives`,
    /// `fmi2GetRealOutputDerivatives`, `fmi2GetFMUstate`, serializing and the `fmi2GetStatus`
    /// functions.
    StepComplete,
    /// *stepFailed* (Co-Simulation): after an `fmi2DoStep` the model discarded
    /// (`fmi2Discard`). Allows `fmi2Terminate`, Get, `fmi2GetDirectionalDerivative`,
    /// `fmi2GetRealOutputDerivatives`, `fmi2GetFMUstate`, serializing and the `fmi2GetStatus`
    /// functions; no Set and no further step.
    StepFailed,
    /// *terminated*: after `fmi2Terminate`. Allows Get, `fmi2GetDirectionalDerivative`,
    /// `fmi2GetRealOutputDerivatives`, `fmi2GetFMUstate`, serializing, the `fmi2GetStatus`
    /// functions and the four Model Exchange Get functions (`fmi2GetEventIndicators`,
    /// `fmi2GetContinuousStates`, `fmi2GetDerivatives`, `fmi2GetNominalsOfContinuousStates`).
    Terminated,
    /// *error*: after an `fmi2Error` that leaves the instance unusable until a reset or a
    /// restored state (an error of the model, or a refusal that calls for it). Allows Get (the values the error left, for debugging), the `fmi2GetStatus`
    /// functions and the four Model Exchange Get functions; a state is neither saved nor
    /// serialized here, `fmi2SetFMUstate` and `fmi2Reset` lead out.
    Error,
    /// *fatal*: after `fmi2Fatal` (a panic of the model). Every call but `fmi2FreeInstance` is
    /// answered with `fmi2Fatal`.
    Fatal,
    /// *eventMode* (Model Exchange): after `fmi2ExitInitializationMode` and `fmi2EnterEventMode`.
    /// Allows `fmi2NewDiscreteStates`, `fmi2EnterContinuousTimeMode`, `fmi2EnterEventMode`,
    /// `fmi2SetTime`, `fmi2Terminate`, Get, Set, `fmi2GetDirectionalDerivative`,
    /// `fmi2GetFMUstate`, serializing and the four Model Exchange Get functions.
    EventMode,
    /// *continuousTimeMode* (Model Exchange): after `fmi2EnterContinuousTimeMode`. Allows
    /// `fmi2SetTime`, `fmi2SetContinuousStates`, `fmi2CompletedIntegratorStep`,
    /// `fmi2EnterEventMode`, `fmi2Terminate`, Get, `fmi2SetReal` (continuous Real inputs only),
    /// `fmi2GetDirectionalDerivative`, `fmi2GetFMUstate`, serializing and the four Model
    /// Exchange Get functions.
    ContinuousTimeMode,
}

impl FsmState {
    /// Every state.
    pub const ALL: [FsmState; 9] = [
        FsmState::Instantiated,
        FsmState::InitializationMode,
        FsmState::StepComplete,
        FsmState::StepFailed,
        FsmState::Terminated,
        FsmState::Error,
        FsmState::Fatal,
        FsmState::EventMode,
        FsmState::ContinuousTimeMode,
    ];

    /// The state's bit in the state sets of [`Call`] and [`crate::vr_index::Access`].
    pub const fn bit(self) -> u16 {
        1 << self as u16
    }

    /// Whether an instance of `interface` can be in this state.
    pub const fn belongs_to(self, interface: Interface) -> bool {
        match self {
            FsmState::StepComplete | FsmState::StepFailed => {
                matches!(interface, Interface::CoSimulation)
            }
            FsmState::EventMode | FsmState::ContinuousTimeMode => {
                matches!(interface, Interface::ModelExchange)
            }
            _ => true,
        }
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
            FsmState::EventMode => "event mode",
            FsmState::ContinuousTimeMode => "continuous-time mode",
        }
    }
}

const I: u16 = FsmState::Instantiated.bit();
const INIT: u16 = FsmState::InitializationMode.bit();
const SC: u16 = FsmState::StepComplete.bit();
const SF: u16 = FsmState::StepFailed.bit();
const T: u16 = FsmState::Terminated.bit();
const E: u16 = FsmState::Error.bit();
const EM: u16 = FsmState::EventMode.bit();
const CT: u16 = FsmState::ContinuousTimeMode.bit();

/// The functions whose admissibility depends on the state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    /// `fmi2SetDebugLogging`.
    SetDebugLogging,
    /// `fmi2SetupExperiment`.
    SetupExperiment,
    /// `fmi2EnterInitializationMode`.
    EnterInitializationMode,
    /// `fmi2ExitInitializationMode`.
    ExitInitializationMode,
    /// `fmi2Terminate`.
    Terminate,
    /// `fmi2Reset`.
    Reset,
    /// `fmi2GetReal`, `fmi2GetInteger`, `fmi2GetBoolean`, `fmi2GetString`.
    GetValues,
    /// `fmi2SetInteger`, `fmi2SetBoolean`, `fmi2SetString`.
    SetValues,
    /// `fmi2SetReal`, which continuous-time mode allows too (for continuous inputs).
    SetReal,
    /// `fmi2GetFMUstate`.
    GetFmuState,
    /// `fmi2SetFMUstate`.
    SetFmuState,
    /// `fmi2FreeFMUstate`.
    FreeFmuState,
    /// `fmi2SerializedFMUstateSize` and `fmi2SerializeFMUstate`.
    SerializeFmuState,
    /// `fmi2DeSerializeFMUstate`.
    DeSerializeFmuState,
    /// `fmi2GetDirectionalDerivative`, of both interfaces.
    GetDirectionalDerivative,
    /// `fmi2SetRealInputDerivatives` (Co-Simulation).
    SetRealInputDerivatives,
    /// `fmi2GetRealOutputDerivatives` (Co-Simulation).
    GetRealOutputDerivatives,
    /// `fmi2DoStep` (Co-Simulation).
    DoStep,
    /// `fmi2CancelStep` (Co-Simulation); allowed in no state, since no step is ever in
    /// progress.
    CancelStep,
    /// `fmi2GetStatus`, `fmi2GetRealStatus`, `fmi2GetIntegerStatus`, `fmi2GetBooleanStatus`,
    /// `fmi2GetStringStatus` (Co-Simulation).
    GetStatus,
    /// `fmi2EnterEventMode` (Model Exchange).
    EnterEventMode,
    /// `fmi2NewDiscreteStates` (Model Exchange).
    NewDiscreteStates,
    /// `fmi2EnterContinuousTimeMode` (Model Exchange).
    EnterContinuousTimeMode,
    /// `fmi2CompletedIntegratorStep` (Model Exchange).
    CompletedIntegratorStep,
    /// `fmi2SetTime` (Model Exchange).
    SetTime,
    /// `fmi2SetContinuousStates` (Model Exchange).
    SetContinuousStates,
    /// `fmi2GetEventIndicators` (Model Exchange).
    GetEventIndicators,
    /// `fmi2GetContinuousStates` (Model Exchange).
    GetContinuousStates,
    /// `fmi2GetDerivatives` (Model Exchange).
    GetDerivatives,
    /// `fmi2GetNominalsOfContinuousStates` (Model Exchange).
    GetNominalsOfContinuousStates,
}

impl Call {
    /// The states in which the call is allowed, as a bit set: the tables of FMI 2.0, sections
    /// 4.2.4 (Co-Simulation) and 3.2.3 (Model Exchange). In the error state only reset,
    /// restoring a state saved before, freeing states, the Get functions (for debugging: the
    /// values are those the error left), status queries and logging remain; a state is not
    /// saved there (FMI 2.0, section 2.1.3: a restart is from a state "called before in
    /// non-erroneous state"). After a fatal error nothing.
    const fn allowed(self) -> u16 {
        match self {
            Call::SetDebugLogging => I | INIT | SC | SF | T | E | EM | CT,
            Call::SetupExperiment | Call::EnterInitializationMode => I,
            Call::ExitInitializationMode => INIT,
            Call::Terminate => SC | SF | EM | CT,
            Call::Reset | Call::SetFmuState | Call::FreeFmuState | Call::DeSerializeFmuState => {
                I | INIT | SC | SF | T | E | EM | CT
            }
            Call::GetValues => INIT | SC | SF | T | E | EM | CT,
            Call::GetDirectionalDerivative => INIT | SC | SF | T | EM | CT,
            Call::SetValues => I | INIT | SC | EM,
            Call::SetReal => I | INIT | SC | EM | CT,
            Call::SetRealInputDerivatives => I | INIT | SC,
            Call::GetFmuState | Call::SerializeFmuState => I | INIT | SC | SF | T | EM | CT,
            Call::GetRealOutputDerivatives => SC | SF | T,
            Call::DoStep => SC,
            Call::CancelStep => 0,
            Call::GetStatus => SC | SF | T | E,
            Call::EnterEventMode => EM | CT,
            Call::NewDiscreteStates | Call::EnterContinuousTimeMode => EM,
            Call::CompletedIntegratorStep | Call::SetContinuousStates => CT,
            Call::SetTime => EM | CT,
            Call::GetEventIndicators | Call::GetContinuousStates => INIT | EM | CT | T | E,
            Call::GetDerivatives => EM | CT | T | E,
            Call::GetNominalsOfContinuousStates => I | EM | CT | T | E,
        }
    }

    /// The interface the call belongs to; `None` for the calls common to both.
    pub const fn interface(self) -> Option<Interface> {
        match self {
            Call::SetRealInputDerivatives
            | Call::GetRealOutputDerivatives
            | Call::DoStep
            | Call::CancelStep
            | Call::GetStatus => Some(Interface::CoSimulation),
            Call::EnterEventMode
            | Call::NewDiscreteStates
            | Call::EnterContinuousTimeMode
            | Call::CompletedIntegratorStep
            | Call::SetTime
            | Call::SetContinuousStates
            | Call::GetEventIndicators
            | Call::GetContinuousStates
            | Call::GetDerivatives
            | Call::GetNominalsOfContinuousStates => Some(Interface::ModelExchange),
            _ => None,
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
        FsmState::StepComplete | FsmState::EventMode => {
            let tunable_parameter = variable.causality == Causality::Parameter
                && variable.variability == Variability::Tunable;
            if is_input || tunable_parameter {
                Ok(())
            } else {
                Err("after initialization only inputs and tunable parameters can be set")
            }
        }
        FsmState::ContinuousTimeMode => {
            let continuous_real = variable.variability == Variability::Continuous
                && matches!(variable.kind, VariableType::Real { .. });
            if is_input && continuous_real {
                Ok(())
            } else {
                Err("in continuous-time mode only continuous Real inputs can be set")
            }
        }
        _ => Err("no variable can be set in this state"),
    }
}

/// Whether `variable` may be read in `state` (the call itself being allowed there). In
/// initialization mode a local can be read only if it is a state derivative (FMI 2.0, section
/// 3.2.3: outputs, continuous states and state derivatives).
pub fn check_get(state: FsmState, variable: &Variable) -> Result<(), &'static str> {
    if state == FsmState::InitializationMode
        && variable.causality == Causality::Local
        && variable.derivative_of.is_none()
    {
        return Err("a local variable cannot be read in initialization mode");
    }
    Ok(())
}
