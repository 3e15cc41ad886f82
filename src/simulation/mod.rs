//! One simulation of the ankle: parameters, inputs, state, time, and the
//! integrator that steps it from one communication point to the next.
//!
//! Everything here is plain owned data (`Clone`), so an FMU instance is a
//! `Simulation` plus FMI bookkeeping, many instances run side by side, and a
//! saved state is a clone.

mod exchange;

pub use exchange::{Known, Scratch, Unknown};

use crate::model::init::{initial_state, FiberStart};
use crate::model::outputs::Outputs;
use crate::model::params::{ControlMode, JointMode, ModelParams, ParamError};
use crate::model::system::{
    activation_index, fiber_length_index, AnkleSystem, Observed, OMEGA, THETA,
};
use crate::solver::{Rosenbrock, Settings, SolverError, Stats};

/// Relative tolerance when the importer gives none (fmi2SetupExperiment).
pub const DEFAULT_TOLERANCE: f64 = 1e-6;

/// The relative tolerances the integrator can honour: below 1e-12 the
/// absolute tolerances derived from it (times L0, a few cm) approach the
/// spacing of doubles and steps fail (5e-324 makes them 0); above 0.1 the
/// error control no longer means anything. fmi2SetupExperiment clamps into
/// this range with a warning.
pub const TOLERANCE_RANGE: (f64, f64) = (1e-12, 0.1);

/// Why a step could not be taken. The simulation is unchanged by a failed
/// step: time, state and outputs are those of the last communication point.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    /// The integrator could not meet its tolerance.
    Solver(SolverError),
    /// The step ended in a state with non-finite outputs.
    NonFinite,
}

impl std::fmt::Display for StepError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StepError::Solver(e) => write!(f, "the integrator failed: {e}"),
            StepError::NonFinite => write!(f, "the step produced non-finite values"),
        }
    }
}

/// Why a simulation could not be initialized.
#[derive(Clone, Debug, PartialEq)]
pub enum InitError {
    /// A parameter makes the model meaningless.
    Param(ParamError),
    /// No initial fiber length satisfies the muscle's equilibrium.
    NoEquilibrium { muscle: String },
    /// The parameters give a non-finite initial state or output.
    NotFinite,
}

impl std::fmt::Display for InitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            InitError::Param(e) => e.fmt(f),
            InitError::NoEquilibrium { muscle } => write!(
                f,
                "{muscle}: the fiber-tendon equilibrium iteration did not converge at the initial angle"
            ),
            InitError::NotFinite => write!(
                f,
                "the parameters give a non-finite initial state or output (a parameter far outside its physical range); refused"
            ),
        }
    }
}

/// One-time reports (a warning per instance, MODEL.md 3 and 7).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
struct Reported {
    left_angle_range: bool,
    force_velocity_clamped: Vec<bool>,
    fiber_at_min_length: Vec<bool>,
}

/// What a step saves before it starts, to put back if it fails: scratch
/// space kept between steps so that a step allocates nothing. Not part of
/// the simulation's state: not serialized, and equal to any other.
#[derive(Clone, Debug, Default)]
struct Saved {
    outputs: Outputs,
    observed: Observed,
}

impl PartialEq for Saved {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// A simulation of the ankle.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Simulation {
    system: AnkleSystem,
    solver: Rosenbrock,
    y: Vec<f64>,
    y_saved: Vec<f64>,
    t: f64,
    outputs: Outputs,
    tolerance: f64,
    reported: Reported,
    #[serde(skip)]
    saved: Saved,
}

impl Simulation {
    /// A simulation with parameters `params`, not yet initialized.
    pub fn new(params: ModelParams) -> Self {
        let n = params.muscles.len();
        let system = AnkleSystem::new(params);
        let dim = system.state_dim();
        Simulation {
            solver: Rosenbrock::new(
                dim,
                Settings::new(dim, DEFAULT_TOLERANCE, DEFAULT_TOLERANCE),
            ),
            y: vec![0.0; dim],
            y_saved: vec![0.0; dim],
            t: 0.0,
            outputs: Outputs::new(n),
            tolerance: DEFAULT_TOLERANCE,
            reported: Reported {
                left_angle_range: false,
                force_velocity_clamped: vec![false; n],
                fiber_at_min_length: vec![false; n],
            },
            saved: Saved {
                outputs: Outputs::new(n),
                observed: system.observed.clone(),
            },
            system,
        }
    }

    /// The parameters.
    pub fn params(&self) -> &ModelParams {
        &self.system.params
    }

    /// The parameters, for changing them before [`Simulation::initialize`]
    /// (changes take effect there).
    pub fn params_mut(&mut self) -> &mut ModelParams {
        &mut self.system.params
    }

    /// Sets muscle `i`'s excitation (clamped to [0, 1] by the caller's
    /// rules) from now on; its derivative becomes 0.
    pub fn set_excitation(&mut self, i: usize, u: f64) {
        self.system.inputs.excitation[i] = u;
        self.system.inputs.excitation_rate[i] = 0.0;
    }

    pub fn excitation(&self, i: usize) -> f64 {
        self.system.inputs.excitation[i]
    }

    /// Sets the external moment from now on; its derivative becomes 0.
    pub fn set_external_moment(&mut self, m: f64) {
        self.system.inputs.external_moment = m;
        self.system.inputs.external_moment_rate = 0.0;
    }

    pub fn external_moment(&self) -> f64 {
        self.system.inputs.external_moment
    }

    /// Sets the prescribed angle (prescribed kinematics) from now on; its
    /// derivative becomes 0.
    pub fn set_angle_in(&mut self, theta: f64) {
        self.system.inputs.angle = theta;
        self.system.inputs.angle_rate = 0.0;
    }

    pub fn angle_in(&self) -> f64 {
        self.system.inputs.angle
    }

    /// Sets the prescribed angular velocity (prescribed kinematics) from now
    /// on; its derivative becomes 0.
    pub fn set_angular_velocity_in(&mut self, omega: f64) {
        self.system.inputs.angular_velocity = omega;
        self.system.inputs.angular_velocity_rate = 0.0;
    }

    pub fn angular_velocity_in(&self) -> f64 {
        self.system.inputs.angular_velocity
    }

    /// The inputs with their derivatives.
    pub fn inputs(&self) -> &crate::model::system::Inputs {
        &self.system.inputs
    }

    /// The inputs, for setting derivatives ([`Simulation::set_derivative`]).
    pub(crate) fn inputs_mut(&mut self) -> &mut crate::model::system::Inputs {
        &mut self.system.inputs
    }

    /// The joint mode.
    pub fn joint_mode(&self) -> JointMode {
        self.system.params.joint_mode
    }

    /// In prescribed kinematics, puts the prescribed angle and angular
    /// velocity into the state and recomputes the outputs, so outputs read
    /// after setting the angle inputs are those at the new angle (the angle
    /// has direct feedthrough to lengths, forces and the moment). Does
    /// nothing in forward dynamics. Call only on an initialized simulation.
    ///
    /// No output may be non-finite, whatever computes it: if the prescribed
    /// angle and velocity give a non-finite output (an angle of 1e305 rad
    /// makes the path polynomials overflow), nothing changes and
    /// [`StepError::NonFinite`] is returned; the caller refuses the inputs.
    pub fn apply_prescribed_kinematics(&mut self) -> Result<(), StepError> {
        if self.system.forward_dynamics() {
            return Ok(());
        }
        let (theta, omega) = (
            self.system.inputs.angle,
            self.system.inputs.angular_velocity,
        );
        if self.y[THETA] == theta && self.y[OMEGA] == omega {
            return Ok(());
        }
        self.saved.outputs.clone_from(&self.outputs);
        let old = (self.y[THETA], self.y[OMEGA]);
        (self.y[THETA], self.y[OMEGA]) = (theta, omega);
        self.outputs.update(&self.system, &self.y);
        if self.outputs.all_finite() {
            return Ok(());
        }
        (self.y[THETA], self.y[OMEGA]) = old;
        self.outputs.clone_from(&self.saved.outputs);
        Err(StepError::NonFinite)
    }

    /// Sets the relative tolerance used from the next initialization on.
    pub fn set_tolerance(&mut self, rtol: f64) {
        self.tolerance = rtol;
    }

    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// The current time.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The state vector `[theta, omega, a_1, LM_1, ...]`.
    pub fn state(&self) -> &[f64] {
        &self.y
    }

    /// The outputs at the current time.
    pub fn outputs(&self) -> &Outputs {
        &self.outputs
    }

    /// Integrator work counters since initialization.
    pub fn solver_stats(&self) -> Stats {
        self.solver.stats()
    }

    /// Steps the integrator shortened to end at a switch of the equations
    /// (an event indicator's sign change) since initialization.
    pub fn events_located(&self) -> u64 {
        self.solver.events_located()
    }

    /// How many times the integrator found the state sliding along a
    /// switching surface (an indicator crossed back by the step after its
    /// located switch) and stopped locating that indicator for the rest of
    /// the communication step.
    pub fn sliding_modes_detected(&self) -> u64 {
        self.solver.sliding_modes_detected()
    }

    /// Switch number `k` the integrator located (among the last few): its
    /// time and the index of the event indicator
    /// ([`crate::model::system::AnkleSystem`]'s layout).
    pub fn located_event(&self, k: u64) -> Option<(f64, usize)> {
        self.solver.located_event(k)
    }

    /// The integrator settings [`Simulation::initialize`] gives.
    fn solver_settings(&self) -> Settings {
        let dim = self.system.state_dim();
        let mut settings = Settings::new(dim, self.tolerance, self.tolerance);
        settings.atol = self.absolute_tolerances();
        settings
    }

    /// Absolute tolerances per state: the relative tolerance times a nominal
    /// magnitude (1 rad, 1 rad/s, activation 1, fiber length L0).
    fn absolute_tolerances(&self) -> Vec<f64> {
        let rtol = self.tolerance;
        let mut atol = vec![rtol; self.system.state_dim()];
        for (i, m) in self.system.params.muscles.iter().enumerate() {
            atol[activation_index(i)] = rtol;
            atol[fiber_length_index(i)] = rtol * m.optimal_fiber_length;
        }
        atol[THETA] = rtol;
        atol[OMEGA] = rtol;
        atol
    }

    /// Validates the parameters, computes the initial state from the current
    /// inputs (MODEL.md 10) and the initial outputs, and sets the time.
    /// Returns the way each muscle's fiber started.
    pub fn initialize(&mut self, start_time: f64) -> Result<Vec<FiberStart>, InitError> {
        self.system.params.validate().map_err(InitError::Param)?;
        self.system.refresh_derived();
        let (y, starts) = if self.system.forward_dynamics() {
            initial_state(&self.system.params, &self.system.inputs.excitation)
        } else {
            // Prescribed kinematics: the plant's angle inputs are the
            // initial angle and angular velocity.
            let mut p = self.system.params.clone();
            p.initial_angle = self.system.inputs.angle;
            p.initial_angular_velocity = self.system.inputs.angular_velocity;
            initial_state(&p, &self.system.inputs.excitation)
        };
        if let Some(i) = starts.iter().position(|s| *s == FiberStart::NoEquilibrium) {
            return Err(InitError::NoEquilibrium {
                muscle: self.system.params.muscles[i].key.clone(),
            });
        }
        let dim = y.len();
        self.solver = Rosenbrock::new(dim, self.solver_settings());
        // The event indicators' workspace, so that no step allocates.
        self.solver
            .reserve_events(crate::solver::StiffSystem::event_count(&self.system));
        self.y = y;
        self.y_saved = self.y.clone();
        self.t = start_time;
        self.system.inputs.t_ref = start_time;
        self.outputs.update(&self.system, &self.y);
        self.system.observe_solution(&self.y);
        // Parameters can each pass their checks and still be far outside any
        // physical range together (a ratio of 1e16, a coefficient of 1e300);
        // a non-finite start is refused rather than handed to the integrator.
        if !(self.y.iter().all(|x| x.is_finite()) && self.outputs.all_finite()) {
            return Err(InitError::NotFinite);
        }
        Ok(starts)
    }

    /// Advances from the current time by `h` (> 0) with the inputs held.
    /// On error the simulation stays at the last communication point.
    pub fn step(&mut self, h: f64) -> Result<(), StepError> {
        self.step_to(self.t, self.t + h)
    }

    /// Advances from `t` (the current time, as the importer counts it) to
    /// `t_end`, each input following its value and derivative from `t`. On
    /// error the simulation stays at the last communication point: state,
    /// outputs and what was observed for the warnings are as before.
    pub fn step_to(&mut self, t: f64, t_end: f64) -> Result<(), StepError> {
        let t_saved = self.t;
        self.t = t;
        self.system.inputs.t_ref = t;
        self.saved.outputs.clone_from(&self.outputs);
        self.saved.observed.clone_from(&self.system.observed);
        self.y_saved.copy_from_slice(&self.y);
        let saved_solver_h = self.solver.step_proposal();
        let result = self.integrate_to(t_end);
        if result.is_err() {
            self.t = t_saved;
            self.system.inputs.t_ref = t_saved;
            self.y.copy_from_slice(&self.y_saved);
            self.solver.set_step_proposal(saved_solver_h);
            self.outputs.clone_from(&self.saved.outputs);
            self.system.observed.clone_from(&self.saved.observed);
            return result;
        }
        let prescribed =
            (!self.system.forward_dynamics()).then_some((self.y[THETA], self.y[OMEGA]));
        self.system.inputs.advance_to(t_end, prescribed);
        self.t = t_end;
        Ok(())
    }

    /// [`Simulation::step_to`]'s work from `self.t`, leaving the restoring
    /// on failure to it.
    fn integrate_to(&mut self, t_end: f64) -> Result<(), StepError> {
        self.apply_prescribed_kinematics()?;
        self.solver
            .integrate(&mut self.system, self.t, t_end, &mut self.y)
            .map_err(StepError::Solver)?;
        self.outputs.update(&self.system, &self.y);
        if !(self.outputs.all_finite() && self.system.inputs.finite_at(t_end)) {
            return Err(StepError::NonFinite);
        }
        Ok(())
    }

    /// The one-time warnings that became due since the last call (MODEL.md 3
    /// and 7: leaving the fitted angle range, the force-velocity guard, the
    /// LMmin rest), each reported once per instance.
    pub fn take_new_warnings(&mut self, mut report: impl FnMut(String)) {
        let obs = &self.system.observed;
        if obs.left_angle_range && !self.reported.left_angle_range {
            self.reported.left_angle_range = true;
            let r = self.system.params.angle_range;
            report(format!(
                "the ankle angle left the range the muscle paths were fitted on ({:.1} to {:.1} deg) near t = {} s; lengths continue linearly beyond it (MODEL.md 3)",
                r.min.to_degrees(),
                r.max.to_degrees(),
                self.t
            ));
        }
        for (i, m) in self.system.params.muscles.iter().enumerate() {
            let g = obs.guards[i];
            // Thelen2003's force-velocity extrapolation is part of its normal
            // behaviour (OpenSim's), not a guard worth a warning.
            let thesis =
                self.system.params.muscle_model == crate::model::params::MuscleModel::Thesis;
            if thesis && g.force_velocity_clamped && !self.reported.force_velocity_clamped[i] {
                self.reported.force_velocity_clamped[i] = true;
                report(format!(
                    "{}: the force-velocity argument was clamped to [0.01, 1.79] or a*fl fell below 1e-6 (the thesis's guard, MODEL.md 7) near t = {} s",
                    m.key, self.t
                ));
            }
            if g.fiber_at_min_length && !self.reported.fiber_at_min_length[i] {
                self.reported.fiber_at_min_length[i] = true;
                report(format!(
                    "{}: the fiber reached its minimum length (the largest pennation angle) and rests there while it would shorten (MODEL.md 6) near t = {} s",
                    m.key, self.t
                ));
            }
        }
    }

    /// Whether the simulation is in fiber-length-controlled mode.
    pub fn control_mode(&self) -> ControlMode {
        self.system.params.control_mode
    }

    /// Recomputes what the system derives from the parameters (after
    /// deserializing, where derived data is not stored).
    pub fn refresh_derived(&mut self) {
        self.system.refresh_derived();
    }

    /// Whether sizes agree with the number of muscles and the state is
    /// finite: the check a deserialized simulation must pass before use.
    pub fn is_consistent(&self) -> bool {
        let n = self.system.params.muscles.len();
        let dim = 2 + 2 * n;
        self.system.is_consistent()
            && self.y.len() == dim
            && self.y_saved.len() == dim
            && self.solver.dim() == dim
            && self.solver.is_consistent()
            && self.outputs.muscles.len() == n
            && self.reported.force_velocity_clamped.len() == n
            && self.reported.fiber_at_min_length.len() == n
            && self.y.iter().all(|x| x.is_finite())
            && self.t.is_finite()
            && self.tolerance.is_finite()
            && self.tolerance > 0.0
    }

    /// The checks a deserialized simulation must pass before use: its bytes
    /// come from outside and may have been edited (and re-checksummed), so
    /// what the API would refuse is refused here too. Always: sizes, a
    /// finite state, time and inputs, excitations in [0, 1], the tolerance
    /// in [`TOLERANCE_RANGE`]. Once `initialized`: the parameters pass
    /// [`ModelParams::validate`] (fmi2ExitInitializationMode's checks), the
    /// integrator's settings are those the tolerance gives, the inputs
    /// start at the current time, the prescribed angle inputs are the
    /// state's, and the cached outputs are exactly those of the state.
    pub fn check_restored(&self, initialized: bool) -> Result<(), String> {
        if !self.is_consistent() {
            return Err(
                "sizes or values are inconsistent, or the state or time is not finite".into(),
            );
        }
        let (lo, hi) = TOLERANCE_RANGE;
        if !(lo..=hi).contains(&self.tolerance) {
            return Err(format!(
                "tolerance {} is outside [{lo:e}, {hi}]",
                self.tolerance
            ));
        }
        if !initialized {
            return Ok(());
        }
        self.system.params.validate().map_err(|e| e.to_string())?;
        if *self.solver.settings() != self.solver_settings() {
            return Err("the integrator settings are not those of the tolerance".into());
        }
        if self.system.inputs.t_ref != self.t {
            return Err("the inputs do not start at the current time".into());
        }
        let prescribed = !self.system.forward_dynamics();
        let (theta, omega) = (
            self.system.inputs.angle,
            self.system.inputs.angular_velocity,
        );
        if prescribed && (self.y[THETA] != theta || self.y[OMEGA] != omega) {
            return Err(
                "the prescribed angle inputs are not the state's angle and velocity".into(),
            );
        }
        let mut outputs = self.outputs.clone();
        outputs.update(&self.system, &self.y);
        if !(self.outputs.all_finite() && outputs == self.outputs) {
            return Err("the cached outputs are not those of the state".into());
        }
        Ok(())
    }

    /// The system (for tests and tools that evaluate the right-hand side).
    pub fn system(&self) -> &AnkleSystem {
        &self.system
    }
}
