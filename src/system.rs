//! The ankle's ODE: joint plus muscles, with the state layout, the
//! right-hand side and its exact Jacobian.
//!
//! State vector: `[theta, omega, a_1, LM_1, a_2, LM_2, ...]`. In
//! fiber-length-controlled mode (MODEL.md 8) the fiber length follows the
//! joint algebraically; its slot is then held constant (rate 0) and unused,
//! so both modes share one layout and one Jacobian structure.

use crate::activation::activation_rate;
use crate::arrow::{muscle_offset, ArrowJacobian};
use crate::joint::angular_acceleration;
use crate::muscle::{fiber_length_controlled, musculotendon, Guards, MuscleState};
use crate::params::{ControlMode, ModelParams, MuscleModel};
use crate::scalar::Scalar;
use crate::scalar::{direction, gradient, seed, MuscleDual};
use crate::solver::StiffSystem;
use crate::thelen2003;
use nalgebra::Matrix2;

/// Index of theta in the state vector.
pub const THETA: usize = 0;
/// Index of omega in the state vector.
pub const OMEGA: usize = 1;

/// Index of muscle `i`'s activation.
pub fn activation_index(i: usize) -> usize {
    muscle_offset(i)
}

/// Index of muscle `i`'s fiber length.
pub fn fiber_length_index(i: usize) -> usize {
    muscle_offset(i) + 1
}

/// The inputs, held constant over a communication step (MODEL.md 10).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Inputs {
    /// Excitation u of each muscle, in [0, 1].
    pub excitation: Vec<f64>,
    /// External moment on the foot in N·m, dorsiflexion positive.
    pub external_moment: f64,
}

/// What the right-hand side noticed since the last time it was asked: the
/// guards that acted per muscle and whether the angle left the fitted range.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Observed {
    pub guards: Vec<Guards>,
    pub left_angle_range: bool,
}

/// The ankle as a stiff system: parameters, inputs, and Jacobian storage.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AnkleSystem {
    pub params: ModelParams,
    pub inputs: Inputs,
    pub observed: Observed,
    jacobian: ArrowJacobian,
}

impl AnkleSystem {
    pub fn new(params: ModelParams) -> Self {
        let n = params.muscles.len();
        AnkleSystem {
            inputs: Inputs {
                excitation: vec![0.0; n],
                external_moment: 0.0,
            },
            observed: Observed {
                guards: vec![Guards::default(); n],
                left_angle_range: false,
            },
            jacobian: ArrowJacobian::new(n),
            params,
        }
    }

    /// Whether the per-muscle sizes agree.
    pub fn is_consistent(&self) -> bool {
        let n = self.params.muscles.len();
        self.inputs.excitation.len() == n
            && self.observed.guards.len() == n
            && self.jacobian.muscle_count() == n
            && self
                .inputs
                .excitation
                .iter()
                .all(|u| (0.0..=1.0).contains(u))
            && self.inputs.external_moment.is_finite()
    }

    /// Number of states.
    pub fn state_dim(&self) -> usize {
        2 + 2 * self.params.muscles.len()
    }

    /// Muscle `i` at activation `a`, fiber length `lm` (unused in
    /// fiber-length mode), angle `theta` and velocity `omega`, in the chosen
    /// muscle formulation and control mode. Generic so that dual numbers give
    /// the Jacobian from the same code.
    fn muscle<S: Scalar>(&self, i: usize, a: S, lm: S, theta: S, omega: S) -> MuscleState<S> {
        let p = &self.params;
        let m = &p.muscles[i];
        match (p.muscle_model, p.control_mode) {
            (MuscleModel::Thesis, ControlMode::Musculotendon) => {
                musculotendon(m, &p.constants, &p.angle_range, a, lm, theta)
            }
            (MuscleModel::Thesis, ControlMode::FiberLength) => {
                fiber_length_controlled(m, &p.constants, &p.angle_range, a, theta, omega)
            }
            // Thelen2003 has no rigid-tendon form; validation refuses that
            // combination before a simulation starts.
            (MuscleModel::Thelen2003, _) => {
                thelen2003::musculotendon(m, &p.thelen, &p.angle_range, a, lm, theta)
            }
        }
    }

    /// da/dt of muscle `i` in the chosen formulation.
    fn activation_rate<S: Scalar>(&self, i: usize, a: S) -> S {
        let p = &self.params;
        let u = self.inputs.excitation[i];
        match p.muscle_model {
            MuscleModel::Thesis => activation_rate(u, a, p.constants.t_act, p.constants.beta),
            MuscleModel::Thelen2003 => thelen2003::activation_rate(u, a, &p.thelen),
        }
    }

    /// Whether the fiber length is a state (musculotendon mode) or follows
    /// the joint (fiber-length mode).
    fn fiber_length_is_state(&self) -> bool {
        self.params.control_mode == ControlMode::Musculotendon
    }

    /// Muscle `i`'s state at `y` (also for a disabled muscle, whose forces
    /// the caller ignores).
    pub fn muscle_state(&self, i: usize, y: &[f64]) -> MuscleState<f64> {
        self.muscle(
            i,
            y[activation_index(i)],
            y[fiber_length_index(i)],
            y[THETA],
            y[OMEGA],
        )
    }
}

impl StiffSystem for AnkleSystem {
    fn dim(&self) -> usize {
        self.state_dim()
    }

    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        let mut moment = 0.0;
        for i in 0..self.params.muscles.len() {
            let (ia, il) = (activation_index(i), fiber_length_index(i));
            if !self.params.muscles[i].enabled {
                // A disabled muscle is out of the network: frozen, exerting nothing.
                dydt[ia] = 0.0;
                dydt[il] = 0.0;
                continue;
            }
            let s = self.muscle_state(i, y);
            let g = &mut self.observed.guards[i];
            g.force_velocity_clamped |= s.guards.force_velocity_clamped;
            g.fiber_at_min_length |= s.guards.fiber_at_min_length;
            dydt[ia] = self.activation_rate(i, y[ia]);
            dydt[il] = if self.fiber_length_is_state() {
                s.fiber_velocity
            } else {
                0.0
            };
            moment += s.moment;
        }
        if !self.params.angle_range.contains(y[THETA]) {
            self.observed.left_angle_range = true;
        }
        dydt[THETA] = y[OMEGA];
        dydt[OMEGA] = angular_acceleration(
            moment,
            self.inputs.external_moment,
            self.params.foot_inertia,
        );
    }

    fn jacobian(&mut self, _t: f64, y: &[f64], dfdt: &mut [f64]) {
        // The inputs are constant within a step: the system is autonomous.
        dfdt.fill(0.0);
        let inertia = self.params.foot_inertia;
        let mut dm_dtheta = 0.0;
        let mut dm_domega = 0.0;
        for i in 0..self.params.muscles.len() {
            if !self.params.muscles[i].enabled {
                self.jacobian
                    .set_muscle(i, Matrix2::zeros(), Matrix2::zeros(), Matrix2::zeros());
                continue;
            }
            use direction::*;
            let a = seed(y[activation_index(i)], ACTIVATION);
            let lm = seed(y[fiber_length_index(i)], FIBER_LENGTH);
            let theta = seed(y[THETA], ANGLE);
            let omega = seed(y[OMEGA], ANGULAR_VELOCITY);
            let s = self.muscle(i, a, lm, theta, omega);
            let rate_lm = if self.fiber_length_is_state() {
                s.fiber_velocity
            } else {
                MuscleDual::from(0.0)
            };
            let da = gradient(&self.activation_rate(i, a));
            let dl = gradient(&rate_lm);
            let dm = gradient(&s.moment);
            let jmm = Matrix2::new(da[ACTIVATION], 0.0, dl[ACTIVATION], dl[FIBER_LENGTH]);
            let jmj = Matrix2::new(0.0, 0.0, dl[ANGLE], dl[ANGULAR_VELOCITY]);
            let jjm = Matrix2::new(
                0.0,
                0.0,
                dm[ACTIVATION] / inertia,
                dm[FIBER_LENGTH] / inertia,
            );
            self.jacobian.set_muscle(i, jmm, jmj, jjm);
            dm_dtheta += dm[ANGLE];
            dm_domega += dm[ANGULAR_VELOCITY];
        }
        self.jacobian.set_joint(Matrix2::new(
            0.0,
            1.0,
            dm_dtheta / inertia,
            dm_domega / inertia,
        ));
    }

    fn factor(&mut self, gamma_h: f64) -> bool {
        self.jacobian.factor(gamma_h)
    }

    fn solve(&mut self, b: &mut [f64]) {
        self.jacobian.solve(b)
    }
}

impl AnkleSystem {
    /// The Jacobian last evaluated, as a dense matrix (tests, diagnostics).
    pub fn dense_jacobian(&self) -> nalgebra::DMatrix<f64> {
        self.jacobian.to_dense()
    }
}
