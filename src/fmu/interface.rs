//! What an FMI face needs from a model: the only coupling between
//! [`crate::fmi2`] and the ankle ([`super::AnkleFmu`]). Another model is
//! another implementation. It lives here, not in the FMI 2.0 layer, so that
//! the layers depend one way only (fmi2 -> fmu -> simulation -> model) and an
//! FMI 3.0 layer can sit beside `fmi2` on the same traits.
//!
//! [`FmuModel`] is what both interfaces use (variables, initialization,
//! saved states, directional derivatives); [`CoSimulation`] adds stepping
//! and [`ModelExchange`] the equations. An FMI 3.0 layer would call the
//! same traits (its getters, setters and derivative calls map onto these
//! methods one to one).

use crate::fmu::access::Value;
use crate::variables::VarInfo;
use std::ffi::CStr;

/// The log categories of modelDescription.xml, in its order (FMI 3.0 has
/// log categories too; the status each is logged with is the face's own).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    Warning = 0,
    Error = 1,
    Fatal = 2,
    All = 3,
}

impl Category {
    pub const ALL: [Category; 4] = [
        Category::Warning,
        Category::Error,
        Category::Fatal,
        Category::All,
    ];

    pub fn name(self) -> &'static CStr {
        match self {
            Category::Warning => c"logStatusWarning",
            Category::Error => c"logStatusError",
            Category::Fatal => c"logStatusFatal",
            Category::All => c"logAll",
        }
    }

    pub fn from_name(name: &[u8]) -> Option<Category> {
        Category::ALL
            .into_iter()
            .find(|c| c.name().to_bytes() == name)
    }
}

/// A message for the importer's logger.
pub type Log<'a> = &'a mut dyn FnMut(Category, String);

/// Why a step did not complete.
#[derive(Clone, Debug, PartialEq)]
pub enum StepFailure {
    /// The step could not be taken; the model is unchanged (fmi2Discard).
    Discard(String),
    /// The model is no longer usable (fmi2Error).
    Error(String),
}

/// A Co-Simulation model behind the generic FMI 2.0 layer.
pub trait FmuModel: Sized + Clone {
    /// The GUID compiled into the binary (from modelDescription.xml).
    const GUID: &'static str;

    /// A model with every variable at its start value.
    fn instantiate() -> Self;

    /// The variable with value reference `vr`.
    fn variable(vr: u32) -> Option<&'static VarInfo>;

    /// The value of `var`. In initialization mode outputs are the initial
    /// values the current parameters and inputs give.
    fn get(&mut self, var: &VarInfo) -> Result<Value, String>;

    /// Sets `var`, already checked by the FMI layer for type, causality,
    /// variability, finiteness and enumeration items. `Ok(Some(w))`: set with
    /// a warning.
    fn set(&mut self, var: &VarInfo, value: Value) -> Result<Option<String>, String>;

    /// Called before the values of one fmi2SetXXX call are set.
    fn begin_set(&mut self) {}

    /// Called after all values of one fmi2SetXXX call are set: what the
    /// values imply together (direct feedthrough to the outputs) is checked
    /// here. On `Err` the model puts back every value the call set.
    fn end_set(&mut self) -> Result<(), String> {
        Ok(())
    }

    /// fmi2SetRealInputDerivatives with order 1: `var` is a Real input,
    /// already checked by the FMI layer, `value` finite. The derivative
    /// holds from the current communication point until the input is set
    /// again.
    fn set_input_derivative(&mut self, var: &VarInfo, value: f64) -> Result<(), String>;

    /// fmi2SetupExperiment, the arguments checked finite (and the tolerance
    /// positive). `Some(w)`: done with a warning (a tolerance clamped into
    /// what the model can honour).
    fn setup_experiment(&mut self, tolerance: Option<f64>, start_time: f64) -> Option<String>;

    /// fmi2EnterInitializationMode.
    fn enter_initialization(&mut self);

    /// fmi2ExitInitializationMode: validates and initializes. On error the
    /// model stays in initialization mode, unchanged.
    fn exit_initialization(&mut self, log: Log) -> Result<(), String>;

    /// The model's current time.
    fn time(&self) -> f64;

    /// Whether fmi2ExitInitializationMode has initialized the model (the
    /// FMI states from stepComplete on need this; before it they exclude it).
    fn is_initialized(&self) -> bool;

    /// The model's complete state as bytes (for fmi2SerializeFMUstate).
    fn serialize(&self) -> Result<Vec<u8>, String>;

    /// A model from [`FmuModel::serialize`]'s bytes, its contents checked
    /// as strictly as the API checks the same values (a payload can be
    /// edited and re-checksummed); refused with a message otherwise.
    fn deserialize(bytes: &[u8]) -> Result<Self, String>;

    /// fmi2GetDirectionalDerivative: `dv_unknown` = J·`dv_known` with J the
    /// partial derivatives of the unknowns (state derivatives, outputs) with
    /// respect to the knowns (states, inputs) at the current point. Value
    /// references are the model's to check; sizes are checked by the layer.
    fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<(), String>;
}

/// Co-Simulation: the model integrates itself between communication points.
pub trait CoSimulation: FmuModel {
    /// Advances from the current time to `t_end` (> the current time; the
    /// FMI layer has checked it). On failure the model, its outputs
    /// included, is as it was.
    fn do_step(&mut self, t_end: f64, log: Log) -> Result<(), StepFailure>;

    /// The first time derivative of output `vr` at the current communication
    /// point (fmi2GetRealOutputDerivatives, order 1).
    fn output_derivative(&mut self, vr: u32) -> Result<f64, String>;
}

/// Model Exchange: the importer integrates the model's equations.
pub trait ModelExchange: FmuModel {
    /// Number of continuous states (fixed for the instance).
    fn state_count(&self) -> usize;
    /// Number of event indicators (fixed for the instance).
    fn event_count(&self) -> usize;
    /// fmi2SetTime.
    fn set_time(&mut self, t: f64);
    /// fmi2SetContinuousStates with `x` checked for size and finiteness.
    fn set_states(&mut self, x: &[f64]);
    /// fmi2GetContinuousStates (`x` of [`ModelExchange::state_count`]).
    fn states(&mut self, x: &mut [f64]) -> Result<(), String>;
    /// fmi2GetNominalsOfContinuousStates.
    fn nominals(&mut self, x: &mut [f64]);
    /// fmi2GetDerivatives.
    fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), String>;
    /// fmi2GetEventIndicators.
    fn event_indicators(&mut self, z: &mut [f64]) -> Result<(), String>;
    /// fmi2CompletedIntegratorStep: the one-time warnings that became due.
    fn completed_step(&mut self, log: Log);
}
