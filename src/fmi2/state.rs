//! The FMI 2.0 Co-Simulation state machine (FMI 2.0.4 specification,
//! section 4.2.4): which function may be called in which state, as one table.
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

/// The states of a Co-Simulation slave.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    Fatal,
}

impl State {
    /// Every state.
    pub const ALL: [State; 7] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::StepFailed,
        State::Terminated,
        State::Error,
        State::Fatal,
    ];

    const fn bit(self) -> u8 {
        1 << (self as u8)
    }

    /// The state's name as the standard writes it.
    pub fn name(self) -> &'static str {
        match self {
            State::Instantiated => "instantiated",
            State::InitializationMode => "initializationMode",
            State::StepComplete => "stepComplete",
            State::StepFailed => "stepFailed",
            State::Terminated => "terminated",
            State::Error => "error",
            State::Fatal => "fatal",
        }
    }
}

/// A set of states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct States(u8);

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
        "fmi2Terminate" => States::of(&[StepComplete, StepFailed]),
        "fmi2GetReal"
        | "fmi2GetInteger"
        | "fmi2GetBoolean"
        | "fmi2GetString"
        | "fmi2GetDirectionalDerivative" => States::of(&[
            InitializationMode,
            StepComplete,
            StepFailed,
            Terminated,
            Error,
        ]),
        "fmi2SetReal"
        | "fmi2SetInteger"
        | "fmi2SetBoolean"
        | "fmi2SetString"
        | "fmi2SetRealInputDerivatives" => {
            States::of(&[Instantiated, InitializationMode, StepComplete])
        }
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
