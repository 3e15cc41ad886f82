//! One FMU instance: the model, the FMI state, and the logger, the same for
//! both interfaces (the interface is a field, not a type).

use super::logger::{Category, Logger};
use super::state::{allowed, State};
use crate::fmu::interface::FmuModel;

/// Which FMI 2.0 interface an instance was instantiated for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    ModelExchange,
    CoSimulation,
}

impl Interface {
    /// The state fmi2ExitInitializationMode leads to.
    pub fn initialized_state(self) -> State {
        match self {
            Interface::ModelExchange => State::EventMode,
            Interface::CoSimulation => State::StepComplete,
        }
    }

    /// Whether `s` is a state of this interface's state machine.
    pub fn has(self, s: State) -> bool {
        match s {
            State::StepComplete | State::StepFailed => self == Interface::CoSimulation,
            State::EventMode | State::ContinuousTimeMode => self == Interface::ModelExchange,
            _ => true,
        }
    }
}

/// An FMU instance as the C API hands it out (boxed, behind `fmi2Component`).
pub struct Instance<M> {
    pub model: M,
    pub state: State,
    pub interface: Interface,
    pub logger: Logger,
    /// Time of the last completed communication point.
    pub last_successful_time: f64,
    /// fmi2SetupExperiment's stop time, if defined: no step ends after it.
    pub stop_time: Option<f64>,
}

impl<M: FmuModel> Instance<M> {
    pub fn new(logger: Logger, interface: Interface) -> Self {
        let model = M::instantiate();
        Instance {
            last_successful_time: model.time(),
            model,
            state: State::Instantiated,
            interface,
            logger,
            stop_time: None,
        }
    }

    pub fn log(&self, category: Category, message: &str) {
        self.logger.log(category, message);
    }

    pub fn error(&self, function: &str, message: &str) {
        self.log(Category::Error, &format!("{function}: {message}"));
    }

    /// Whether `function` may be called now; logs the refusal if not.
    pub fn check_state(&self, function: &str) -> bool {
        if allowed(function).contains(self.state) {
            true
        } else {
            self.error(
                function,
                &format!("not allowed in state {}", self.state.name()),
            );
            false
        }
    }
}
