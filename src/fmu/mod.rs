//! The ankle as the FMI layer's model ([`FmuModel`], [`CoSimulation`],
//! [`ModelExchange`]): variables by value reference, initialization,
//! stepping, and the equations of a [`Simulation`].

use crate::fmu::access::{known_of, unknown_of, SetWarning, Value};
use crate::fmu::interface::{Category, CoSimulation, FmuModel, Log, ModelExchange, StepFailure};
use crate::model::init::FiberStart;
use crate::model::params::{JointMode, ModelParams};
use crate::model::system::Inputs;
use crate::simulation::{Scratch, Simulation, Unknown, DEFAULT_TOLERANCE, TOLERANCE_RANGE};
use crate::variables::{self, Causality, VarInfo};
use bincode::Options;

pub mod access;
pub mod interface;
use std::cell::RefCell;

/// The encoding of a serialized model state: bincode with fixed-width
/// integers (f64 as their exact bits) and a size limit, so malformed bytes
/// cannot make it allocate without bound.
fn encoding() -> impl Options {
    bincode::DefaultOptions::new()
        .with_fixint_encoding()
        .with_limit(1 << 24)
}

/// Where the instance is in its life, as far as the model cares.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
enum Phase {
    /// Before fmi2ExitInitializationMode: parameters may change.
    Configuring,
    /// Initialized: stepping.
    Running,
}

/// An FMU instance's model: a simulation of the default ankle.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct AnkleFmu {
    sim: Simulation,
    phase: Phase,
    start_time: f64,
    /// The initialized simulation (or why initialization fails) that the
    /// current parameters and inputs give, computed on the first output
    /// read in initialization mode and dropped whenever `sim` or the start
    /// time changes: reading every output then costs one initialization,
    /// not one per output.
    #[serde(skip)]
    preview: RefCell<Option<Result<Simulation, String>>>,
    /// Whether the outputs must be recomputed before they are read (Model
    /// Exchange: the importer set states, time or inputs).
    #[serde(default)]
    outputs_stale: bool,
    /// Buffers for the equations and directional derivatives.
    #[serde(skip)]
    scratch: Scratch,
    /// The inputs as they were when the current fmi2SetXXX call began (see
    /// [`FmuModel::begin_set`]); scratch space, not part of the state.
    #[serde(skip)]
    inputs_before_set: Option<Inputs>,
}

impl AnkleFmu {
    /// The simulation (tests, tools).
    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }

    /// Drops the preview (the values it was computed from changed). Checks
    /// first: taking the empty cell would still move a whole `Simulation`'s
    /// worth of bytes, on every fmi2SetReal while stepping.
    fn forget_preview(&mut self) {
        let preview = self.preview.get_mut();
        if preview.is_some() {
            *preview = None;
        }
    }

    /// `var`'s value in the simulation that initialization would give now
    /// (initial outputs in initialization mode).
    fn preview_value(&self, var: &VarInfo) -> Result<Value, String> {
        let mut preview = self.preview.borrow_mut();
        let initialized = preview.get_or_insert_with(|| {
            let mut s = self.sim.clone();
            s.initialize(self.start_time).map_err(|e| e.to_string())?;
            Ok(s)
        });
        match initialized {
            Ok(s) => Ok(s.get(var.var)),
            Err(msg) => Err(msg.clone()),
        }
    }

    /// Runs `f` on the initialized simulation: the running one, or before
    /// initialization the preview of what initialization would give.
    fn evaluated<R>(
        &mut self,
        f: impl FnOnce(&mut Simulation, &mut Scratch) -> R,
    ) -> Result<R, String> {
        if self.phase == Phase::Running {
            return Ok(f(&mut self.sim, &mut self.scratch));
        }
        let (sim, start) = (&self.sim, self.start_time);
        let preview = self.preview.get_mut().get_or_insert_with(|| {
            let mut s = sim.clone();
            s.initialize(start).map_err(|e| e.to_string())?;
            Ok(s)
        });
        match preview {
            Ok(s) => Ok(f(s, &mut self.scratch)),
            Err(msg) => Err(msg.clone()),
        }
    }
}

/// The variable with value reference `vr`, mapped by `of`, or a message.
fn lookup<T>(vr: u32, of: fn(&VarInfo) -> Option<T>, what: &str) -> Result<T, String> {
    let var = variables::lookup(vr).ok_or_else(|| format!("unknown value reference {vr}"))?;
    of(var).ok_or_else(|| format!("{} (value reference {vr}) is not {what}", var.name))
}

impl AnkleFmu {
    /// Whether setting inputs changes outputs at once: in prescribed
    /// kinematics after initialization the angle inputs feed through.
    fn feeds_through(&self) -> bool {
        self.phase == Phase::Running && self.sim.joint_mode() == JointMode::PrescribedKinematics
    }
}

impl FmuModel for AnkleFmu {
    const GUID: &'static str = variables::GUID;

    fn instantiate() -> Self {
        let mut sim = Simulation::new(ModelParams::default());
        // Inputs start at their XML start values.
        for v in variables::VARIABLES.iter() {
            if v.causality == Causality::Input {
                if let Some(x) = v.start.and_then(|s| s.parse::<f64>().ok()) {
                    let _ = sim.set(v.var, Value::Real(x));
                }
            }
        }
        AnkleFmu {
            sim,
            phase: Phase::Configuring,
            start_time: 0.0,
            preview: RefCell::new(None),
            outputs_stale: false,
            scratch: Scratch::default(),
            inputs_before_set: None,
        }
    }

    #[inline]
    fn variable(vr: u32) -> Option<&'static VarInfo> {
        variables::lookup(vr)
    }

    #[inline]
    fn get(&mut self, var: &VarInfo) -> Result<Value, String> {
        let needs_state = matches!(var.causality, Causality::Output | Causality::Local);
        if needs_state && self.phase == Phase::Configuring {
            return self.preview_value(var);
        }
        if self.outputs_stale && var.causality == Causality::Output {
            self.sim.refresh_outputs(&mut self.scratch);
            self.outputs_stale = false;
        }
        Ok(self.sim.get(var.var))
    }

    fn begin_set(&mut self) {
        if !self.feeds_through() {
            return;
        }
        let inputs = self.sim.inputs();
        match &mut self.inputs_before_set {
            Some(before) => before.clone_from(inputs),
            None => self.inputs_before_set = Some(inputs.clone()),
        }
    }

    fn end_set(&mut self) -> Result<(), String> {
        if !self.feeds_through() {
            return Ok(());
        }
        // Direct feedthrough: outputs read next are at the new angle, and
        // none of them may be non-finite.
        if self.sim.apply_prescribed_kinematics().is_ok() {
            return Ok(());
        }
        let (angle, omega) = (self.sim.inputs().angle, self.sim.inputs().angular_velocity);
        if let Some(before) = &self.inputs_before_set {
            self.sim.inputs_mut().clone_from(before);
        }
        Err(format!(
            "ankle.angleIn = {angle} rad with ankle.angularVelocityIn = {omega} rad/s gives non-finite outputs (far outside any ankle's motion); refused, the inputs keep their values"
        ))
    }

    fn set(&mut self, var: &VarInfo, value: Value) -> Result<Option<String>, String> {
        self.forget_preview();
        let result = self.sim.set(var.var, value);
        match result {
            Ok(None) => Ok(None),
            Ok(Some(SetWarning::Clamped { given, used })) => Ok(Some(format!(
                "{} = {given} is outside its range; clamped to {used}",
                var.name
            ))),
            Err(e) => Err(format!("value refused: {e:?}")),
        }
    }

    fn set_input_derivative(&mut self, var: &VarInfo, value: f64) -> Result<(), String> {
        self.forget_preview();
        self.sim
            .set_derivative(var.var, value)
            .map_err(|e| format!("derivative refused: {e:?}"))
    }

    fn setup_experiment(&mut self, tolerance: Option<f64>, start_time: f64) -> Option<String> {
        self.forget_preview();
        let given = tolerance.unwrap_or(DEFAULT_TOLERANCE);
        let (lo, hi) = TOLERANCE_RANGE;
        let used = given.clamp(lo, hi);
        self.sim.set_tolerance(used);
        self.start_time = start_time;
        (used != given).then(|| format!(
            "tolerance = {given} is outside [{lo:e}, {hi}], the relative tolerances the integrator can honour; clamped to {used:e}"
        ))
    }

    fn enter_initialization(&mut self) {}

    fn exit_initialization(&mut self, log: Log) -> Result<(), String> {
        let mut trial = self.sim.clone();
        let starts = trial
            .initialize(self.start_time)
            .map_err(|e| e.to_string())?;
        for (m, s) in trial.params().muscles.iter().zip(&starts) {
            if *s == FiberStart::AtRestInstead && m.enabled {
                log(
                    Category::Warning,
                    format!(
                        "{}: the force balance cannot carry the fiber's share of the initial musculotendon velocity (MODEL.md 10); the fiber starts at rest",
                        m.key
                    ),
                );
            }
            if *s == FiberStart::AtMinimum && m.enabled {
                log(
                    Category::Warning,
                    format!(
                        "{}: no static equilibrium between the shortest fiber and a slack tendon; the fiber starts at its minimum length",
                        m.key
                    ),
                );
            }
        }
        self.sim = trial;
        self.forget_preview();
        self.phase = Phase::Running;
        log(
            Category::All,
            format!(
                "initialized at t = {} with relative tolerance {}",
                self.start_time,
                self.sim.tolerance()
            ),
        );
        Ok(())
    }

    fn is_initialized(&self) -> bool {
        self.phase == Phase::Running
    }

    fn time(&self) -> f64 {
        match self.phase {
            Phase::Configuring => self.start_time,
            Phase::Running => self.sim.time(),
        }
    }

    fn serialize(&self) -> Result<Vec<u8>, String> {
        encoding()
            .serialize(self)
            .map_err(|e| format!("cannot serialize the model state: {e}"))
    }

    fn deserialize(bytes: &[u8]) -> Result<Self, String> {
        let mut m: AnkleFmu = encoding()
            .deserialize(bytes)
            .map_err(|e| format!("serialized model state is malformed: {e}"))?;
        let keys: Vec<&str> = m
            .sim
            .params()
            .muscles
            .iter()
            .map(|m| m.key.as_str())
            .collect();
        if keys != variables::MUSCLE_KEYS {
            return Err(format!(
                "serialized model state has muscles {keys:?}, this FMU {:?}",
                variables::MUSCLE_KEYS
            ));
        }
        m.sim.refresh_derived();
        let invalid = |why: String| format!("serialized model state is invalid: {why}");
        if !m.start_time.is_finite() {
            return Err(invalid(format!(
                "start time {} is not finite",
                m.start_time
            )));
        }
        // Every parameter as fmi2SetXXX checks it (finite; enumerations are
        // items by their encoding).
        for v in variables::VARIABLES.iter() {
            let parameter = matches!(
                v.causality,
                Causality::Parameter | Causality::CalculatedParameter
            );
            if let (true, Value::Real(x)) = (parameter, m.sim.get(v.var)) {
                if !x.is_finite() {
                    return Err(invalid(format!("{} = {x} is not finite", v.name)));
                }
            }
        }
        let initialized = m.phase == Phase::Running;
        if initialized && m.sim.time() < m.start_time {
            return Err(invalid(format!(
                "time {} is before the start time {}",
                m.sim.time(),
                m.start_time
            )));
        }
        m.sim.check_restored(initialized).map_err(invalid)?;
        Ok(m)
    }

    fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<(), String> {
        const UNKNOWN: &str = "a state derivative or an output";
        const KNOWN: &str = "a state or an input";
        // Check everything first, so a refused call writes nothing.
        for &vr in unknowns {
            lookup(vr, |v| unknown_of(v.var, v.causality), UNKNOWN)?;
        }
        for &vr in knowns {
            lookup(vr, |v| known_of(v.var), KNOWN)?;
        }
        let k = knowns.iter().zip(dv_known).filter_map(|(&vr, &dv)| {
            let known = lookup(vr, |v| known_of(v.var), KNOWN).ok()?;
            Some((known, dv))
        });
        let u = unknowns
            .iter()
            .filter_map(|&vr| lookup(vr, |v| unknown_of(v.var, v.causality), UNKNOWN).ok());
        self.evaluated(|sim, scratch| sim.directional_derivative(scratch, k, u, dv_unknown))
    }
}

impl CoSimulation for AnkleFmu {
    fn do_step(&mut self, t_end: f64, log: Log) -> Result<(), StepFailure> {
        let result = self.sim.step_to(self.sim.time(), t_end);
        self.sim
            .take_new_warnings(|msg| log(Category::Warning, msg));
        result.map_err(|e| StepFailure::Discard(e.to_string()))
    }

    fn output_derivative(&mut self, vr: u32) -> Result<f64, String> {
        let unknown = lookup(vr, |v| unknown_of(v.var, v.causality), "an output")?;
        let Unknown::Output(var) = unknown else {
            return Err(format!("value reference {vr} is not an output"));
        };
        self.evaluated(|sim, scratch| sim.output_rate(scratch, var))
    }
}

impl ModelExchange for AnkleFmu {
    fn state_count(&self) -> usize {
        self.sim.state().len()
    }

    fn event_count(&self) -> usize {
        self.sim.event_count()
    }

    fn set_time(&mut self, t: f64) {
        self.sim.set_time(t);
        self.outputs_stale = true;
    }

    fn set_states(&mut self, x: &[f64]) {
        self.sim.set_states(x);
        self.outputs_stale = true;
    }

    fn states(&mut self, x: &mut [f64]) -> Result<(), String> {
        self.evaluated(|sim, _| x.copy_from_slice(sim.state()))
    }

    fn nominals(&mut self, x: &mut [f64]) {
        self.sim.nominals(x);
    }

    fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), String> {
        self.evaluated(|sim, scratch| sim.derivatives(scratch, dx))?;
        finite("the derivatives", dx)
    }

    fn event_indicators(&mut self, z: &mut [f64]) -> Result<(), String> {
        self.evaluated(|sim, scratch| sim.event_indicators(scratch, z))?;
        finite("the event indicators", z)
    }

    fn completed_step(&mut self, log: Log) {
        self.sim.observe_solution(&mut self.scratch);
        self.sim
            .take_new_warnings(|msg| log(Category::Warning, msg));
    }
}

/// Ok if every value of `x` is finite; otherwise a message naming `what`.
fn finite(what: &str, x: &[f64]) -> Result<(), String> {
    match x.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(k) => Err(format!(
            "{what} are not finite at this state ([{k}] = {}); try a smaller step",
            x[k]
        )),
    }
}
