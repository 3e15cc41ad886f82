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

use crate::model::joint::angular_acceleration;
use crate::model::models::AnyMuscle;
use crate::model::mtu::{Guards, MuscleModel, MuscleState, EVENTS_PER_MUSCLE, MTU_SWITCHES};
use crate::model::params::{JointMode, ModelParams};
use crate::model::scalar::{c, direction, gradient, seed, MuscleDual, Scalar};
use crate::solver::arrow::{muscle_offset, ArrowJacobian};
use crate::solver::StiffSystem;
use nalgebra::Matrix2;
use num_dual::Dual64;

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

    fn clone_from(&mut self, source: &Self) {
        // Destructured, so that a field added later cannot be forgotten.
        let Inputs {
            excitation,
            external_moment,
            angle,
            angular_velocity,
            excitation_rate,
            external_moment_rate,
            angle_rate,
            angular_velocity_rate,
            t_ref,
        } = source;
        self.excitation.clone_from(excitation);
        self.excitation_rate.clone_from(excitation_rate);
        self.external_moment = *external_moment;
        self.angle = *angle;
        self.angular_velocity = *angular_velocity;
        self.external_moment_rate = *external_moment_rate;
        self.angle_rate = *angle_rate;
        self.angular_velocity_rate = *angular_velocity_rate;
        self.t_ref = *t_ref;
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
        let Observed {
            guards,
            left_angle_range,
        } = source;
        self.guards.clone_from(guards);
        self.left_angle_range = *left_angle_range;
    }
}

/// The ankle as a stiff system: parameters, inputs, and Jacobian storage.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AnkleSystem {
    pub params: ModelParams,
    pub inputs: Inputs,
    pub observed: Observed,
    jacobian: ArrowJacobian,
    /// Each muscle in its formulation with its derived data (fiber
    /// geometry), built from `params` by [`AnkleSystem::refresh_derived`];
    /// not serialized.
    #[serde(skip)]
    muscles: Vec<AnyMuscle>,
    /// The musculotendon switching functions of the last Jacobian pass and
    /// the state it was at: the event indicators at the same state reuse
    /// them (they depend on the state only). Scratch, not state.
    #[serde(skip)]
    switch_cache: SwitchCache,
}

/// See `AnkleSystem::switch_cache`. Compares equal to any other: it is a
/// by-product of evaluations, not part of what a system is.
#[derive(Clone, Debug, Default)]
struct SwitchCache {
    y: Vec<f64>,
    switches: Vec<[f64; MTU_SWITCHES]>,
}

impl SwitchCache {
    /// Empty, with room for `p`'s state and muscles.
    fn sized(p: &ModelParams) -> Self {
        let n = p.muscles.len();
        SwitchCache {
            y: Vec::with_capacity(2 + 2 * n),
            switches: vec![[1.0; MTU_SWITCHES]; n],
        }
    }
}

impl PartialEq for SwitchCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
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
            muscles: AnyMuscle::all(&params),
            switch_cache: SwitchCache::sized(&params),
            params,
        }
    }

    /// Recomputes what is derived from the parameters; call after changing
    /// them (the simulation does at initialization and after deserializing).
    pub fn refresh_derived(&mut self) {
        self.muscles = AnyMuscle::all(&self.params);
        self.switch_cache = SwitchCache::sized(&self.params);
    }

    /// Whether the per-muscle sizes agree.
    pub fn is_consistent(&self) -> bool {
        let n = self.params.muscles.len();
        self.inputs.is_consistent(n)
            && self.observed.guards.len() == n
            && self.jacobian.muscle_count() == n
            && self.muscles.len() == n
    }

    /// Number of states.
    pub fn state_dim(&self) -> usize {
        2 + 2 * self.params.muscles.len()
    }

    /// Muscle `i` at activation `a`, fiber length `lm` (unused in
    /// fiber-length mode), angle `theta` and velocity `omega`, in the chosen
    /// muscle formulation and control mode. Generic so that dual numbers give
    /// the Jacobian from the same code.
    #[inline]
    fn muscle<S: Scalar>(&self, i: usize, a: S, lm: S, theta: S, omega: S) -> MuscleState<S> {
        self.muscles[i].evaluate(a, lm, theta, omega)
    }

    /// Whether the joint equation is in the system (forward dynamics) or the
    /// angle and angular velocity follow the inputs (prescribed kinematics).
    pub fn forward_dynamics(&self) -> bool {
        self.params.joint_mode == JointMode::ForwardDynamics
    }

    /// Whether the fiber length is a state (musculotendon mode) or follows
    /// the joint (fiber-length mode).
    fn fiber_length_is_state(&self, i: usize) -> bool {
        self.muscles[i].fiber_length_is_state()
    }

    /// Muscle `i`'s state at `y` (also for a disabled muscle, whose forces
    /// the caller ignores).
    pub fn muscle_state<S: Scalar>(&self, i: usize, y: &[S]) -> MuscleState<S> {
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
        self.joint_rates_at(y, moment, self.inputs.external_moment_at(t))
    }

    /// theta' and omega' at state `y` with the muscles' total moment and
    /// the external moment `m_ext`, in any scalar.
    fn joint_rates_at<S: Scalar>(&self, y: &[S], moment: S, m_ext: S) -> (S, S) {
        let omega_rate = if self.forward_dynamics() {
            angular_acceleration(moment, m_ext, self.params.foot_inertia)
        } else {
            // Prescribed kinematics: omega follows its input's line, theta
            // integrates it (the angle's quadratic within the step).
            c(self.inputs.angular_velocity_rate)
        };
        (y[OMEGA], omega_rate)
    }

    /// f at state `y`, excitations `u(i)` and external moment `m_ext`, in
    /// any scalar (dual numbers: directional derivatives with respect to
    /// states and inputs); `visit` sees each enabled muscle's evaluation.
    /// Records nothing; [`StiffSystem::rhs`] is this plus the guards.
    pub fn rates<S: Scalar>(
        &self,
        y: &[S],
        u: impl Fn(usize) -> S,
        m_ext: S,
        dydt: &mut [S],
        visit: impl FnMut(usize, &MuscleState<S>),
    ) {
        let moment = muscle_rates(&self.muscles, &self.params, y, u, dydt, visit);
        (dydt[THETA], dydt[OMEGA]) = self.joint_rates_at(y, moment, m_ext);
    }

    /// Number of event indicators: the two ends of the fitted angle range,
    /// then [`EVENTS_PER_MUSCLE`] per muscle.
    fn events(&self) -> usize {
        2 + EVENTS_PER_MUSCLE * self.params.muscles.len()
    }

    /// The event indicators at (t, y) into `z` (length
    /// [`AnkleSystem::events`]): every switch of the right-hand side
    /// as a function that is > 0 on one side and <= 0 on the other
    /// ([`crate::model::mtu::MTU_SWITCHES`]; each formulation documents its
    /// slots). `z[0]` = theta - min and `z[1]` = max - theta of the fitted
    /// angle range (MODEL.md 3: the paths continue linearly beyond it). A
    /// disabled muscle's slots hold 1.
    fn indicators(&self, t: f64, y: &[f64], z: &mut [f64]) {
        let r = &self.params.angle_range;
        z[0] = y[THETA] - r.min;
        z[1] = r.max - y[THETA];
        for (i, zi) in z[2..].chunks_exact_mut(EVENTS_PER_MUSCLE).enumerate() {
            if !self.params.muscles[i].enabled {
                zi.fill(1.0);
                continue;
            }
            let cache = &self.switch_cache;
            zi[..MTU_SWITCHES].copy_from_slice(&if cache.y == y {
                cache.switches[i]
            } else {
                self.muscle_state(i, y).switches
            });
        }
        self.activation_indicators(t, y, z);
    }

    /// The activation dynamics' indicators (the only ones that depend on an
    /// input, the excitation) into their slots of `z`.
    fn activation_indicators(&self, t: f64, y: &[f64], z: &mut [f64]) {
        for (i, zi) in z[2..].chunks_exact_mut(EVENTS_PER_MUSCLE).enumerate() {
            if self.params.muscles[i].enabled {
                let (u, _) = self.inputs.excitation_at(i, t);
                let a = y[activation_index(i)];
                zi[MTU_SWITCHES..].copy_from_slice(&self.muscles[i].activation_switches(u, a));
            }
        }
    }

    /// The nominal magnitude of state `k`, for error control: 1 rad,
    /// 1 rad/s, activation 1, fiber length L0.
    pub fn nominal(&self, k: usize) -> f64 {
        if k < muscle_offset(0) {
            return 1.0;
        }
        let i = (k - muscle_offset(0)) / 2;
        if k == fiber_length_index(i) {
            self.params.muscles[i].optimal_fiber_length
        } else {
            1.0
        }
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
        self.switch_cache.y.clear();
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
            self.switch_cache.switches[i] = s.switches;
            let moment_i = s.moment;
            let rate_lm = if self.fiber_length_is_state(i) {
                s.fiber_velocity
            } else {
                MuscleDual::from(0.0)
            };
            let (u, du_dt) = self.inputs.excitation_at(i, t);
            if du_dt != 0.0 {
                // d(da/dt)/du from a dual number seeded in u.
                let du = self.muscles[i].activation_rate(Dual64::new(u, 1.0), Dual64::from(y[ia]));
                dfdt[ia] = du.eps * du_dt;
            }
            let rate_a = self.muscles[i].activation_rate(MuscleDual::from(u), a);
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
        // Sized in `refresh_derived`: no allocation here.
        self.switch_cache.y.extend_from_slice(y);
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

/// The muscles' rates (da/dt, dLM/dt) into `dydt` at state `y` and
/// excitations `u(i)`, in any scalar; returns their total moment. A
/// disabled muscle is out of the network: frozen (rates 0), exerting
/// nothing. `visit` sees each enabled muscle's evaluation.
fn muscle_rates<S: Scalar>(
    muscles: &[AnyMuscle],
    params: &ModelParams,
    y: &[S],
    u: impl Fn(usize) -> S,
    dydt: &mut [S],
    mut visit: impl FnMut(usize, &MuscleState<S>),
) -> S {
    let mut moment = c::<S>(0.0);
    for (i, m) in muscles.iter().enumerate() {
        let (ia, il) = (activation_index(i), fiber_length_index(i));
        if !params.muscles[i].enabled {
            dydt[ia] = c(0.0);
            dydt[il] = c(0.0);
            continue;
        }
        let s = m.evaluate(y[ia], y[il], y[THETA], y[OMEGA]);
        visit(i, &s);
        dydt[ia] = m.activation_rate(u(i), y[ia]);
        dydt[il] = if m.fiber_length_is_state() {
            s.fiber_velocity
        } else {
            c(0.0)
        };
        moment += s.moment;
    }
    moment
}

impl StiffSystem for AnkleSystem {
    fn dim(&self) -> usize {
        self.state_dim()
    }

    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        let inputs = &self.inputs;
        let moment = muscle_rates::<f64>(
            &self.muscles,
            &self.params,
            y,
            |i| inputs.excitation_at(i, t).0,
            dydt,
            |_, _| {},
        );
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

    fn event_count(&self) -> usize {
        self.events()
    }

    fn event_indicators(&self, t: f64, y: &[f64], z: &mut [f64]) {
        self.indicators(t, y, z)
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
