//! The FMI 2.0 state machines of Co-Simulation (FMI 2.0.4 specification,
//! section 4.2.4) and Model Exchange (section 3.2.3) as one table: which
//! function may be called in which state. The two interfaces share the
//! states before and after simulating; stepComplete and stepFailed belong to
//! Co-Simulation, eventMode and continuousTimeMode to Model Exchange, so a
//! function of one interface is refused in the other by the same table.
//! An FMI 3.0 layer would add its states (configurationMode, ...) and its
//! function names here and reuse the rest of the layer.
//!
//! How the state changes on refusals (FMI 2.0 section 2.1.3: after
//! fmi2Error "the simulation cannot be continued with this FMU instance"
//! until fmi2SetFMUstate or fmi2Reset):
//! - a function answering fmi2Error enters [`State::Error`] (the call itself
//!   changed nothing else), where [`allowed`] leaves the reads, the
//!   FMU-state functions, fmi2Reset, fmi2FreeInstance and
//!   fmi2SetDebugLogging;
//! - a call this table does not allow in the current state, and a function
//!   the FMU does not provide, are not run and keep the state (as the
//!   Reference FMUs' `allowedState` does);
//! - fmi2Discard from fmi2DoStep enters [`State::StepFailed`]; a panic
//!   enters [`State::Fatal`].

/// The states of an FMU instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
    Fatal,
}

impl State {
    /// Every state.
    pub const ALL: [State; 9] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::StepFailed,
        State::EventMode,
        State::ContinuousTimeMode,
        State::Terminated,
        State::Error,
        State::Fatal,
    ];

    const fn bit(self) -> u16 {
        1 << (self as u8)
    }

    /// The state's name as the standard writes it.
    pub fn name(self) -> &'static str {
        match self {
            State::Instantiated => "instantiated",
            State::InitializationMode => "initializationMode",
            State::StepComplete => "stepComplete",
            State::StepFailed => "stepFailed",
            State::EventMode => "eventMode",
            State::ContinuousTimeMode => "continuousTimeMode",
            State::Terminated => "terminated",
            State::Error => "error",
            State::Fatal => "fatal",
        }
    }
}

/// A set of states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct States(u16);

impl States {
    pub const fn of(states: &[State]) -> States {
        let mut bits = 0;
        let mut i = 0;
        while i < states.len() {
            bits |= states[i].bit();
            i += 1;
        }
        States(bits)
    }

    pub fn contains(self, s: State) -> bool {
        self.0 & s.bit() != 0
    }

    /// This set without `s`.
    pub const fn without(self, s: State) -> States {
        States(self.0 & !s.bit())
    }
}

use State::*;

/// Every state but fatal.
pub const ANY_BUT_FATAL: States = States::of(&State::ALL).without(Fatal);

/// The states each API function is allowed in (the standard's table; there
/// is no stepInProgress or stepCanceled here, since fmi2DoStep is synchronous).
pub fn allowed(function: &str) -> States {
    match function {
        "fmi2SetDebugLogging"
        | "fmi2FreeInstance"
        | "fmi2Reset"
        | "fmi2GetFMUstate"
        | "fmi2SetFMUstate"
        | "fmi2FreeFMUstate"
        | "fmi2SerializedFMUstateSize"
        | "fmi2SerializeFMUstate"
        | "fmi2DeSerializeFMUstate" => ANY_BUT_FATAL,
        "fmi2SetupExperiment" | "fmi2EnterInitializationMode" => States::of(&[Instantiated]),
        "fmi2ExitInitializationMode" => States::of(&[InitializationMode]),
        "fmi2Terminate" => States::of(&[StepComplete, StepFailed, EventMode, ContinuousTimeMode]),
        "fmi2GetReal"
        | "fmi2GetInteger"
        | "fmi2GetBoolean"
        | "fmi2GetString"
        | "fmi2GetDirectionalDerivative" => States::of(&[
            InitializationMode,
            StepComplete,
            StepFailed,
            EventMode,
            ContinuousTimeMode,
            Terminated,
            Error,
        ]),
        "fmi2SetReal" | "fmi2SetInteger" | "fmi2SetBoolean" | "fmi2SetString" => States::of(&[
            Instantiated,
            InitializationMode,
            StepComplete,
            EventMode,
            ContinuousTimeMode,
        ]),
        "fmi2SetRealInputDerivatives" => {
            States::of(&[Instantiated, InitializationMode, StepComplete])
        }
        // Model Exchange.
        "fmi2EnterEventMode" => States::of(&[EventMode, ContinuousTimeMode]),
        "fmi2NewDiscreteStates" | "fmi2EnterContinuousTimeMode" => States::of(&[EventMode]),
        "fmi2CompletedIntegratorStep" | "fmi2SetContinuousStates" => {
            States::of(&[ContinuousTimeMode])
        }
        "fmi2SetTime" => States::of(&[EventMode, ContinuousTimeMode]),
        "fmi2GetEventIndicators" | "fmi2GetContinuousStates" => States::of(&[
            InitializationMode,
            EventMode,
            ContinuousTimeMode,
            Terminated,
            Error,
        ]),
        "fmi2GetDerivatives" => States::of(&[EventMode, ContinuousTimeMode, Terminated, Error]),
        "fmi2GetNominalsOfContinuousStates" => States::of(&[
            Instantiated,
            EventMode,
            ContinuousTimeMode,
            Terminated,
            Error,
        ]),
        "fmi2GetRealOutputDerivatives" => {
            States::of(&[StepComplete, StepFailed, Terminated, Error])
        }
        "fmi2DoStep" => States::of(&[StepComplete]),
        "fmi2CancelStep" => States::of(&[]),
        "fmi2GetStatus"
        | "fmi2GetRealStatus"
        | "fmi2GetIntegerStatus"
        | "fmi2GetBooleanStatus"
        | "fmi2GetStringStatus" => States::of(&[StepComplete, StepFailed, Terminated]),
        _ => States::of(&[]),
    }
}
