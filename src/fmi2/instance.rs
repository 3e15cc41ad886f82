//! One FMU instance: the model, the FMI state, and the logger.

use super::logger::{Category, Logger};
use super::model::CoSimModel;
use super::state::{allowed, State};

/// An FMU instance as the C API hands it out (boxed, behind `fmi2Component`).
pub struct Instance<M> {
    pub model: M,
    pub state: State,
    pub logger: Logger,
    /// Time of the last completed communication point.
    pub last_successful_time: f64,
    /// fmi2SetupExperiment's stop time, if defined: no step ends after it.
    pub stop_time: Option<f64>,
}

impl<M: CoSimModel> Instance<M> {
    pub fn new(logger: Logger) -> Self {
        let model = M::instantiate();
        Instance {
            last_successful_time: model.time(),
            model,
            state: State::Instantiated,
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
