//! The ankle's ODE: joint plus muscles, with the state layout, the
//! right-hand side and its exact Jacobian.
//!
//! State vector: `[theta, omega, a_1, LM_1, a_2, LM_2, ...]`. In
//! fiber-length-controlled mode (MODEL.md 8) the fiber length follows the
//! joint algebraically; its slot is then held constant (rate 0) and unused,
//! so both modes share one layout and one Jacobian structure.
//!
//! In prescribed kinematics (`jointMode = prescribedKinematics`) the joint
//! equation is dropped but the layout stays: theta' = omega and omega' = the
//! prescribed angular acceleration, with theta and omega set from the inputs
//! at every communication point, so the muscle equations are unchanged and
//! the Jacobian is still an arrow (its joint row no longer sees the muscles).

use crate::activation::{activation_rate, activation_rate_du};
use crate::arrow::{muscle_offset, ArrowJacobian};
use crate::joint::angular_acceleration;
use crate::muscle::{fiber_length_controlled, musculotendon, FiberGeometry, Guards, MuscleState};
use crate::params::{ControlMode, JointMode, ModelParams, MuscleModel};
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

/// The inputs over a communication step. Each input is a first-order
/// polynomial from the communication point `t_ref` (the step's start):
/// `x(t) = x + dx·(t - t_ref)`. The derivatives `dx` are zero unless the
/// importer set them with fmi2SetRealInputDerivatives (canInterpolateInputs);
/// setting an input's value resets its derivative to zero (MODEL.md 10: an
/// input set at t holds from t on).
#[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Inputs {
    /// Excitation u of each muscle at `t_ref`, in [0, 1].
    pub excitation: Vec<f64>,
    /// External moment on the foot in N·m at `t_ref`, dorsiflexion positive
    /// (forward dynamics only).
    pub external_moment: f64,
    /// Prescribed angle in rad at `t_ref` (prescribed kinematics only).
    pub angle: f64,
    /// Prescribed angular velocity in rad/s at `t_ref` (prescribed kinematics only).
    pub angular_velocity: f64,
    /// d/dt of each excitation, 1/s.
    pub excitation_rate: Vec<f64>,
    /// d/dt of the external moment, N·m/s.
    pub external_moment_rate: f64,
    /// d/dt of the prescribed angle, rad/s. Accepted for completeness; the
    /// angle's rate within a step is the prescribed angular velocity.
    pub angle_rate: f64,
    /// d/dt of the prescribed angular velocity (the angular acceleration), rad/s².
    pub angular_velocity_rate: f64,
    /// The time the values above hold at.
    pub t_ref: f64,
}

// By hand for `clone_from`, which every fmi2SetXXX in prescribed
// kinematics calls to keep the inputs it may have to put back: the derived
// one would allocate two vectors each time.
impl Clone for Inputs {
    fn clone(&self) -> Self {
        let mut c = Inputs::new(0);
        c.clone_from(self);
        c
    }

    fn clone_from(&mut self, s: &Self) {
        self.excitation.clone_from(&s.excitation);
        self.excitation_rate.clone_from(&s.excitation_rate);
        self.external_moment = s.external_moment;
        self.angle = s.angle;
        self.angular_velocity = s.angular_velocity;
        self.external_moment_rate = s.external_moment_rate;
        self.angle_rate = s.angle_rate;
        self.angular_velocity_rate = s.angular_velocity_rate;
        self.t_ref = s.t_ref;
    }
}

impl Inputs {
    fn new(n: usize) -> Self {
        Inputs {
            excitation: vec![0.0; n],
            external_moment: 0.0,
            angle: 0.0,
            angular_velocity: 0.0,
            excitation_rate: vec![0.0; n],
            external_moment_rate: 0.0,
            angle_rate: 0.0,
            angular_velocity_rate: 0.0,
            t_ref: 0.0,
        }
    }

    /// Muscle `i`'s excitation at `t` and its time derivative there: the
    /// line from `t_ref`, clamped to [0, 1]. Where it is clamped the
    /// derivative is 0, also on the bound itself when the line points out
    /// of [0, 1] (the derivative from the right: an excitation held at 1
    /// with a rising line is constant, and the integrator must not see the
    /// line's slope there).
    ///
    /// A line that leaves [0, 1] within the smallest time step the
    /// integrator can resolve at `t` (16 ulp of t) is at its bound already:
    /// a derivative of 1e300 is a jump, and its slope must not reach the
    /// integrator either.
    pub fn excitation_at(&self, i: usize, t: f64) -> (f64, f64) {
        let du = self.excitation_rate[i];
        let u = self.excitation[i] + du * (t - self.t_ref);
        let ahead = u + du * (16.0 * f64::EPSILON * t.abs());
        if u < 0.0 || ahead < 0.0 || (u <= 0.0 && du <= 0.0) {
            (0.0, 0.0)
        } else if u > 1.0 || ahead > 1.0 || (u >= 1.0 && du >= 0.0) {
            (1.0, 0.0)
        } else {
            (u, du)
        }
    }

    /// The external moment at `t`.
    pub fn external_moment_at(&self, t: f64) -> f64 {
        self.external_moment + self.external_moment_rate * (t - self.t_ref)
    }

    /// Whether every value is finite and the sizes are `n`.
    fn is_consistent(&self, n: usize) -> bool {
        self.excitation.len() == n
            && self.excitation_rate.len() == n
            && self.excitation.iter().all(|u| (0.0..=1.0).contains(u))
            && self.excitation_rate.iter().all(|x| x.is_finite())
            && [
                self.external_moment,
                self.angle,
                self.angular_velocity,
                self.external_moment_rate,
                self.angle_rate,
                self.angular_velocity_rate,
                self.t_ref,
            ]
            .iter()
            .all(|x| x.is_finite())
    }

    /// Whether every input's line is still finite at `t` (a derivative of
    /// 1e14 over a step of 1e300 s is not): a step must not end where an
    /// input, used or not, cannot be represented.
    pub fn finite_at(&self, t: f64) -> bool {
        let dt = t - self.t_ref;
        [
            self.external_moment_at(t),
            self.angle + self.angle_rate * dt,
            self.angular_velocity + self.angular_velocity_rate * dt,
        ]
        .iter()
        .all(|x| x.is_finite())
    }

    /// Moves the reference time to `t` (the next communication point),
    /// keeping every polynomial: values become those at `t`, derivatives
    /// stay. In prescribed kinematics `prescribed` is the (theta, omega) the
    /// step ended in, which the angle inputs become (the angle's exact
    /// quadratic); otherwise they follow their own lines.
    pub fn advance_to(&mut self, t: f64, prescribed: Option<(f64, f64)>) {
        let dt = t - self.t_ref;
        for i in 0..self.excitation.len() {
            self.excitation[i] = self.excitation_at(i, t).0;
        }
        self.external_moment = self.external_moment_at(t);
        (self.angle, self.angular_velocity) = prescribed.unwrap_or((
            self.angle + self.angle_rate * dt,
            self.angular_velocity + self.angular_velocity_rate * dt,
        ));
        self.t_ref = t;
    }
}

/// What the right-hand side noticed since the last time it was asked: the
/// guards that acted per muscle and whether the angle left the fitted range.
#[derive(Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Observed {
    pub guards: Vec<Guards>,
    pub left_angle_range: bool,
}

// By hand for `clone_from`, which a step calls to save what it restores on
// failure: the derived one would allocate every step.
impl Clone for Observed {
    fn clone(&self) -> Self {
        Observed {
            guards: self.guards.clone(),
            left_angle_range: self.left_angle_range,
        }
    }

    fn clone_from(&mut self, source: &Self) {
        self.guards.clone_from(&source.guards);
        self.left_angle_range = source.left_angle_range;
    }
}

/// The ankle as a stiff system: parameters, inputs, and Jacobian storage.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AnkleSystem {
    pub params: ModelParams,
    pub inputs: Inputs,
    pub observed: Observed,
    jacobian: ArrowJacobian,
    /// Each muscle's fiber geometry (thickness, LMmin), derived from
    /// `params` by [`AnkleSystem::refresh_derived`]; not serialized.
    #[serde(skip)]
    geometry: Vec<FiberGeometry>,
}

impl AnkleSystem {
    pub fn new(params: ModelParams) -> Self {
        let n = params.muscles.len();
        AnkleSystem {
            inputs: Inputs::new(n),
            observed: Observed {
                guards: vec![Guards::default(); n],
                left_angle_range: false,
            },
            jacobian: ArrowJacobian::new(n),
            geometry: params.muscles.iter().map(FiberGeometry::of).collect(),
            params,
        }
    }

    /// Recomputes what is derived from the parameters; call after changing
    /// them (the simulation does at initialization and after deserializing).
    pub fn refresh_derived(&mut self) {
        self.geometry = self.params.muscles.iter().map(FiberGeometry::of).collect();
    }

    /// Whether the per-muscle sizes agree.
    pub fn is_consistent(&self) -> bool {
        let n = self.params.muscles.len();
        self.inputs.is_consistent(n)
            && self.observed.guards.len() == n
            && self.jacobian.muscle_count() == n
            && self.geometry.len() == n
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
            (MuscleModel::Thesis, ControlMode::Musculotendon) => musculotendon(
                m,
                &self.geometry[i],
                &p.constants,
                &p.angle_range,
                a,
                lm,
                theta,
            ),
            (MuscleModel::Thesis, ControlMode::FiberLength) => fiber_length_controlled(
                m,
                &self.geometry[i],
                &p.constants,
                &p.angle_range,
                a,
                theta,
                omega,
            ),
            // Thelen2003 has no rigid-tendon form; validation refuses that
            // combination before a simulation starts.
            (MuscleModel::Thelen2003, _) => {
                thelen2003::musculotendon(m, &p.thelen, &p.angle_range, a, lm, theta)
            }
        }
    }

    /// da/dt of muscle `i` at excitation `u` in the chosen formulation.
    fn activation_rate<S: Scalar>(&self, u: f64, a: S) -> S {
        let p = &self.params;
        match p.muscle_model {
            MuscleModel::Thesis => activation_rate(u, a, p.constants.t_act, p.constants.beta),
            MuscleModel::Thelen2003 => thelen2003::activation_rate(u, a, &p.thelen),
        }
    }

    /// d(da/dt)/du at excitation `u` and activation `a`.
    fn activation_rate_du(&self, u: f64, a: f64) -> f64 {
        let p = &self.params;
        match p.muscle_model {
            MuscleModel::Thesis => activation_rate_du(a, p.constants.t_act, p.constants.beta),
            MuscleModel::Thelen2003 => thelen2003::activation_rate_du(u, a, &p.thelen),
        }
    }

    /// Whether the joint equation is in the system (forward dynamics) or the
    /// angle and angular velocity follow the inputs (prescribed kinematics).
    pub fn forward_dynamics(&self) -> bool {
        self.params.joint_mode == JointMode::ForwardDynamics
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

    /// Records which guards act at the accepted solution `y` and whether
    /// its angle is outside the fitted range (for the one-time warnings:
    /// trial stages and rejected steps, which may wander far, are not seen).
    pub fn observe_solution(&mut self, y: &[f64]) {
        for i in 0..self.params.muscles.len() {
            if !self.params.muscles[i].enabled {
                continue;
            }
            let guards = self.muscle_state(i, y).guards;
            let g = &mut self.observed.guards[i];
            g.force_velocity_clamped |= guards.force_velocity_clamped;
            g.fiber_at_min_length |= guards.fiber_at_min_length;
        }
        if !self.params.angle_range.contains(y[THETA]) {
            self.observed.left_angle_range = true;
        }
    }

    /// theta' and omega' given the muscles' total moment.
    fn joint_rates(&self, t: f64, y: &[f64], moment: f64) -> (f64, f64) {
        let omega_rate = if self.forward_dynamics() {
            angular_acceleration(
                moment,
                self.inputs.external_moment_at(t),
                self.params.foot_inertia,
            )
        } else {
            // Prescribed kinematics: omega follows its input's line, theta
            // integrates it (the angle's quadratic within the step).
            self.inputs.angular_velocity_rate
        };
        (y[OMEGA], omega_rate)
    }

    /// The Jacobian (stored), df/dt into `dfdt` and, when asked, f into
    /// `dydt`: the values of the same dual-number pass.
    fn evaluate_jacobian(
        &mut self,
        t: f64,
        y: &[f64],
        dfdt: &mut [f64],
        mut dydt: Option<&mut [f64]>,
    ) {
        // The inputs are lines in t within a step (input derivatives), so
        // the system is not autonomous: df/dt comes from the excitations'
        // rates through the activation dynamics and, in forward dynamics,
        // from the external moment's rate. In prescribed kinematics the joint
        // rows are theta' = omega, omega' = const: no explicit t.
        dfdt.fill(0.0);
        let forward = self.forward_dynamics();
        let inertia = self.params.foot_inertia;
        if forward {
            dfdt[OMEGA] = self.inputs.external_moment_rate / inertia;
        }
        let mut moment = 0.0;
        let mut dm_dtheta = 0.0;
        let mut dm_domega = 0.0;
        for i in 0..self.params.muscles.len() {
            let (ia, il) = (activation_index(i), fiber_length_index(i));
            if !self.params.muscles[i].enabled {
                self.jacobian
                    .set_muscle(i, Matrix2::zeros(), Matrix2::zeros(), Matrix2::zeros());
                if let Some(f) = dydt.as_deref_mut() {
                    f[ia] = 0.0;
                    f[il] = 0.0;
                }
                continue;
            }
            use direction::*;
            let a = seed(y[ia], ACTIVATION);
            let s = self.muscle(
                i,
                a,
                seed(y[il], FIBER_LENGTH),
                seed(y[THETA], ANGLE),
                seed(y[OMEGA], ANGULAR_VELOCITY),
            );
            let moment_i = s.moment;
            let rate_lm = if self.fiber_length_is_state() {
                s.fiber_velocity
            } else {
                MuscleDual::from(0.0)
            };
            let (u, du_dt) = self.inputs.excitation_at(i, t);
            dfdt[ia] = self.activation_rate_du(u, y[ia]) * du_dt;
            let rate_a = self.activation_rate(u, a);
            if let Some(f) = dydt.as_deref_mut() {
                f[ia] = rate_a.re;
                f[il] = rate_lm.re;
            }
            moment += moment_i.re;
            let da = gradient(&rate_a);
            let dl = gradient(&rate_lm);
            let dm = gradient(&moment_i);
            let jmm = Matrix2::new(da[ACTIVATION], 0.0, dl[ACTIVATION], dl[FIBER_LENGTH]);
            let jmj = Matrix2::new(0.0, 0.0, dl[ANGLE], dl[ANGULAR_VELOCITY]);
            if !forward {
                // The muscles do not move the joint.
                self.jacobian.set_muscle(i, jmm, jmj, Matrix2::zeros());
                continue;
            }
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
        if let Some(f) = dydt {
            (f[THETA], f[OMEGA]) = self.joint_rates(t, y, moment);
        }
    }
}

impl StiffSystem for AnkleSystem {
    fn dim(&self) -> usize {
        self.state_dim()
    }

    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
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
            let (u, _) = self.inputs.excitation_at(i, t);
            dydt[ia] = self.activation_rate(u, y[ia]);
            dydt[il] = if self.fiber_length_is_state() {
                s.fiber_velocity
            } else {
                0.0
            };
            moment += s.moment;
        }
        (dydt[THETA], dydt[OMEGA]) = self.joint_rates(t, y, moment);
    }

    fn jacobian(&mut self, t: f64, y: &[f64], dfdt: &mut [f64]) {
        self.evaluate_jacobian(t, y, dfdt, None);
    }

    fn rhs_and_jacobian(&mut self, t: f64, y: &[f64], dydt: &mut [f64], dfdt: &mut [f64]) {
        self.evaluate_jacobian(t, y, dfdt, Some(dydt));
    }

    fn factor(&mut self, gamma_h: f64) -> bool {
        self.jacobian.factor(gamma_h)
    }

    fn solve(&mut self, b: &mut [f64]) {
        self.jacobian.solve(b)
    }

    fn accepted(&mut self, _t: f64, y: &[f64]) {
        self.observe_solution(y);
    }
}

impl AnkleSystem {
    /// The Jacobian last evaluated, as a dense matrix (tests, diagnostics).
    pub fn dense_jacobian(&self) -> nalgebra::DMatrix<f64> {
        self.jacobian.to_dense()
    }
}
