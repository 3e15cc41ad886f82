//! The simulation seen as equations rather than as a stepper: what FMI
//! Model Exchange asks of a model (time and states set from outside,
//! derivatives, event indicators, nominals) and the exact directional
//! derivatives both interfaces provide.
//!
//! The state vector is the system's, `[theta, omega, a_1, LM_1, ...]`, of a
//! size fixed by the number of muscles:
//!
//! - fiberLength mode (MODEL.md 8): the fiber follows the joint; each
//!   `LM_i` slot is held at its initial value (derivative 0) and unused.
//! - A disabled muscle: its `a_i` and `LM_i` are held (derivatives 0).
//! - prescribedKinematics: the muscles follow the inputs `ankle.angleIn` and
//!   `ankle.angularVelocityIn`; the `theta` and `omega` slots have
//!   derivative 0 and are unused (setting the angle inputs copies them
//!   there, as in Co-Simulation), and `ankle.angle` and
//!   `ankle.angularVelocity` report the inputs.
//!
//! Directional derivatives come from one forward-mode dual-number pass
//! ([`num_dual::Dual64`]) through the same right-hand side and outputs the
//! simulation uses: exact, not finite differences.

use super::Simulation;
use crate::model::outputs::MuscleOutputs;
use crate::model::scalar::c;
use crate::model::system::{OMEGA, THETA};
use crate::solver::StiffSystem;
use crate::variables::Var;
use num_dual::Dual64;

/// A known of a directional derivative (FMI 2.0: states and inputs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Known {
    /// State `k` of the state vector.
    State(usize),
    /// Muscle `i`'s excitation.
    Excitation(usize),
    ExternalMoment,
    AngleIn,
    AngularVelocityIn,
}

/// An unknown of a directional derivative: a state's derivative or an output.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unknown {
    /// The derivative of state `k`.
    Derivative(usize),
    /// An output variable.
    Output(Var),
}

/// Buffers for the Model Exchange evaluations, sized once per instance so
/// that no call allocates.
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    y: Vec<f64>,
    f: Vec<f64>,
    yd: Vec<Dual64>,
    fd: Vec<Dual64>,
    outs: Vec<MuscleOutputs<Dual64>>,
    seeds_u: Vec<f64>,
}

impl Scratch {
    /// Sizes the buffers for `dim` states and `n` muscles (allocates only
    /// when the sizes change).
    fn fit(&mut self, dim: usize, n: usize) {
        if self.y.len() != dim || self.outs.len() != n {
            self.y = vec![0.0; dim];
            self.f = vec![0.0; dim];
            self.yd = vec![c(0.0); dim];
            self.fd = vec![c(0.0); dim];
            self.outs = vec![MuscleOutputs::filled(c(0.0)); n];
            self.seeds_u = vec![0.0; n];
        }
    }
}

impl Simulation {
    /// Model Exchange: sets the time (fmi2SetTime); the inputs hold their
    /// values from it on.
    pub fn set_time(&mut self, t: f64) {
        self.t = t;
        self.system.inputs.t_ref = t;
    }

    /// Model Exchange: sets the state vector (fmi2SetContinuousStates).
    /// `x` has [`crate::model::system::AnkleSystem::state_dim`] finite entries
    /// (checked by the caller).
    pub fn set_states(&mut self, x: &[f64]) {
        self.y.copy_from_slice(x);
    }

    /// Whether the muscles follow the angle inputs rather than the joint states.
    fn prescribed(&self) -> bool {
        !self.system.forward_dynamics()
    }

    /// The point the equations are evaluated at: the state, with theta and
    /// omega from the inputs in prescribed kinematics.
    fn evaluation_point(&self, y: &mut [f64]) {
        y.copy_from_slice(&self.y);
        if self.prescribed() {
            y[THETA] = self.system.inputs.angle;
            y[OMEGA] = self.system.inputs.angular_velocity;
        }
    }

    /// The state derivatives at the current time, state and inputs into
    /// `dx` (fmi2GetDerivatives).
    pub fn derivatives(&mut self, scratch: &mut Scratch, dx: &mut [f64]) {
        scratch.fit(self.y.len(), self.system.params.muscles.len());
        self.evaluation_point(&mut scratch.y);
        self.system.rhs(self.t, &scratch.y, dx);
        if self.prescribed() {
            dx[THETA] = 0.0;
            dx[OMEGA] = 0.0;
        }
    }

    /// Records the guards that act at the current state (an importer's
    /// accepted step, fmi2CompletedIntegratorStep), for the one-time warnings.
    pub fn observe_solution(&mut self, scratch: &mut Scratch) {
        scratch.fit(self.y.len(), self.system.params.muscles.len());
        self.evaluation_point(&mut scratch.y);
        self.system.observe_solution(&scratch.y);
    }

    /// The derivative of state `k` alone (fmi2GetReal of a derivative
    /// variable): [`Simulation::derivatives`] without recording guards, in
    /// stack buffers (a heap buffer only beyond 32 states).
    pub fn derivative(&self, k: usize) -> f64 {
        const CAP: usize = 32;
        let dim = self.y.len();
        let (mut ys, mut fs) = ([0.0; CAP], [0.0; CAP]);
        let (mut yh, mut fh);
        let (y, f): (&mut [f64], &mut [f64]) = if dim <= CAP {
            (&mut ys[..dim], &mut fs[..dim])
        } else {
            (yh, fh) = (vec![0.0; dim], vec![0.0; dim]);
            (&mut yh, &mut fh)
        };
        self.evaluation_point(y);
        let inputs = &self.system.inputs;
        let t = self.t;
        let m_ext = inputs.external_moment_at(t);
        self.system
            .rates(y, |i| inputs.excitation_at(i, t).0, m_ext, f, |_, _| {});
        if self.prescribed() && (k == THETA || k == OMEGA) {
            return 0.0;
        }
        f[k]
    }

    /// The event indicators at the current time, state and inputs into `z`
    /// (`AnkleSystem::indicators`).
    pub fn event_indicators(&self, scratch: &mut Scratch, z: &mut [f64]) {
        scratch.fit(self.y.len(), self.system.params.muscles.len());
        self.evaluation_point(&mut scratch.y);
        self.system.event_indicators(self.t, &scratch.y, z);
    }

    /// Number of event indicators.
    pub fn event_count(&self) -> usize {
        self.system.event_count()
    }

    /// The states' nominal magnitudes into `out`.
    pub fn nominals(&self, out: &mut [f64]) {
        for (k, x) in out.iter_mut().enumerate() {
            *x = self.system.nominal(k);
        }
    }

    /// Recomputes the outputs at the current state and inputs (after
    /// fmi2SetContinuousStates or fmi2SetTime).
    pub fn refresh_outputs(&mut self, scratch: &mut Scratch) {
        scratch.fit(self.y.len(), self.system.params.muscles.len());
        self.evaluation_point(&mut scratch.y);
        self.outputs.update(&self.system, &scratch.y);
    }

    /// The directional derivative d(unknowns) = J·d(knowns) at the current
    /// time, state and inputs: `dv_unknown[j]` = sum over k of
    /// `d unknowns[j] / d knowns[k]` · `dv_known[k]`. Exact (one dual-number
    /// pass). Sizes and indices are checked by the caller.
    pub fn directional_derivative(
        &self,
        scratch: &mut Scratch,
        knowns: impl Iterator<Item = (Known, f64)>,
        unknowns: impl Iterator<Item = Unknown> + Clone,
        dv_unknown: &mut [f64],
    ) {
        let n = self.system.params.muscles.len();
        scratch.fit(self.y.len(), n);
        let inputs = &self.system.inputs;
        let (mut d_ext, mut d_angle, mut d_omega) = (0.0, 0.0, 0.0);
        scratch.seeds_u.fill(0.0);
        for (y, yd) in self.y.iter().zip(scratch.yd.iter_mut()) {
            *yd = Dual64::new(*y, 0.0);
        }
        for (known, dv) in knowns {
            match known {
                Known::State(k) => scratch.yd[k].eps += dv,
                Known::Excitation(i) => scratch.seeds_u[i] += dv,
                Known::ExternalMoment => d_ext += dv,
                Known::AngleIn => d_angle += dv,
                Known::AngularVelocityIn => d_omega += dv,
            }
        }
        if self.prescribed() {
            scratch.yd[THETA] = Dual64::new(inputs.angle, d_angle);
            scratch.yd[OMEGA] = Dual64::new(inputs.angular_velocity, d_omega);
        }
        let t = self.t;
        let seeds_u = &scratch.seeds_u;
        let u = |i: usize| Dual64::new(inputs.excitation_at(i, t).0, seeds_u[i]);
        let m_ext = Dual64::new(inputs.external_moment_at(t), d_ext);
        self.system
            .rates(&scratch.yd, u, m_ext, &mut scratch.fd, |_, _| {});
        if self.prescribed() {
            scratch.fd[THETA] = c(0.0);
            scratch.fd[OMEGA] = c(0.0);
        }
        // The outputs' pass only when an output is asked for.
        let joint = if unknowns.clone().any(|u| matches!(u, Unknown::Output(_))) {
            crate::model::outputs::evaluate(&self.system, &scratch.yd, &mut scratch.outs)
        } else {
            crate::model::outputs::JointOutputs {
                angle: scratch.yd[THETA],
                angular_velocity: scratch.yd[OMEGA],
                moment: c(0.0),
            }
        };
        for (out, unknown) in dv_unknown.iter_mut().zip(unknowns) {
            let value = match unknown {
                Unknown::Derivative(k) => Some(scratch.fd[k]),
                Unknown::Output(Var::Global(g)) => joint.field(g),
                Unknown::Output(Var::Muscle(i, f)) => scratch.outs[i].field(f),
            };
            *out = value.map_or(0.0, |v| v.eps);
        }
    }

    /// The first time derivative of output `var` at the current time
    /// (fmi2GetRealOutputDerivatives): its directional derivative along
    /// the state derivatives and the inputs' rates (in prescribed
    /// kinematics the angle input moves at the angular-velocity input).
    pub fn output_rate(&mut self, scratch: &mut Scratch, var: Var) -> f64 {
        scratch.fit(self.y.len(), self.system.params.muscles.len());
        let mut f = std::mem::take(&mut scratch.f);
        self.derivatives(scratch, &mut f);
        let (inputs, t) = (&self.system.inputs, self.t);
        let n = self.system.params.muscles.len();
        let states = f.iter().enumerate().map(|(k, &dx)| (Known::State(k), dx));
        let excitations = (0..n).map(|i| (Known::Excitation(i), inputs.excitation_at(i, t).1));
        let others = [
            (Known::ExternalMoment, inputs.external_moment_rate),
            (Known::AngleIn, inputs.angular_velocity),
            (Known::AngularVelocityIn, inputs.angular_velocity_rate),
        ];
        let knowns = states.chain(excitations).chain(others);
        let mut out = [0.0];
        self.directional_derivative(
            scratch,
            knowns,
            std::iter::once(Unknown::Output(var)),
            &mut out,
        );
        scratch.f = f;
        out[0]
    }
}
