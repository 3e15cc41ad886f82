//! What every muscle formulation shares: the musculotendon unit's
//! parameters, what an evaluation returns, and the interface
//! ([`MuscleModel`]) through which the system, the event indicators and the
//! outputs use a formulation.
//!
//! This module depends on no formulation. The thesis's muscle
//! ([`crate::model::muscle`]) and OpenSim's Thelen2003Muscle ([`crate::model::thelen2003`])
//! each implement [`MuscleModel`]; [`crate::model::models`] picks one per instance.
//! A third formulation is a third module implementing the trait plus one
//! variant in [`crate::model::models::AnyMuscle`].

use crate::model::geometry::PathPolynomial;
use crate::model::scalar::Scalar;

/// One musculotendon unit's properties, common to every formulation
/// (MODEL.md 2 and 3).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MuscleParams {
    /// The key the muscle's variables are named with (`soleus`, ...).
    pub key: String,
    /// A disabled muscle is removed from the network: it exerts nothing.
    pub enabled: bool,
    /// F0, maximum isometric force in N.
    pub max_isometric_force: f64,
    /// L0, optimal fiber length in m.
    pub optimal_fiber_length: f64,
    /// lts, tendon slack length in m.
    pub tendon_slack_length: f64,
    /// alpha0, pennation angle at optimal fiber length in rad.
    pub optimal_pennation_angle: f64,
    /// lMT(theta).
    pub path: PathPolynomial,
    /// a(0) when the activation is given (MODEL.md 10).
    pub initial_activation: f64,
    /// FT(0)/F0 when the fiber starts from a given tendon force (MODEL.md 10).
    pub initial_tendon_force: f64,
}

/// Which of the model's guards acted in an evaluation (MODEL.md 6 and 7);
/// the FMU reports each once per instance and muscle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Guards {
    /// The force-velocity argument was replaced or clamped (a·fl < 1e-6 or
    /// f outside [0.01, 1.79]).
    pub force_velocity_clamped: bool,
    /// The fiber rests at its minimum length LMmin (pennation 89°).
    pub fiber_at_min_length: bool,
}

/// Switching functions of one musculotendon evaluation: each slot is a
/// continuous function of the state that is > 0 on one side of a branch of
/// the equations and <= 0 on the other, computed where the branch is taken.
/// A formulation documents its slots; unused slots hold 1.
pub const MTU_SWITCHES: usize = 8;
/// Switching functions of a formulation's activation dynamics (slots as
/// for [`MTU_SWITCHES`]).
pub const ACTIVATION_SWITCHES: usize = 3;
/// Event indicators per muscle: the musculotendon's, then the activation's.
pub const EVENTS_PER_MUSCLE: usize = MTU_SWITCHES + ACTIVATION_SWITCHES;

/// Everything about one muscle at one instant. Forces in N, lengths in m,
/// velocities in m/s (positive lengthening), angles in rad.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MuscleState<S> {
    pub mtu_length: S,
    pub moment_arm: S,
    pub tendon_length: S,
    pub fiber_length: S,
    /// dLM/dt.
    pub fiber_velocity: S,
    pub cos_pennation: S,
    pub active_fiber_force: S,
    pub passive_fiber_force: S,
    pub tendon_force: S,
    /// r·FT in N·m (dorsiflexion positive).
    pub moment: S,
    pub guards: Guards,
    /// The evaluation's switching functions (see [`MTU_SWITCHES`]).
    pub switches: [f64; MTU_SWITCHES],
}

impl<S: Scalar> MuscleState<S> {
    /// Active plus passive fiber force.
    pub fn fiber_force(&self) -> S {
        self.active_fiber_force + self.passive_fiber_force
    }
}

/// One muscle in one formulation, with everything it needs (parameters,
/// derived geometry, the angle range) bound in. Generic over [`Scalar`] so
/// that dual numbers give exact derivatives from the same code.
pub trait MuscleModel {
    /// The muscle at activation `a`, fiber-length state `lm`, joint angle
    /// `theta` and angular velocity `omega`. A formulation whose fiber
    /// follows the joint ignores `lm` ([`MuscleModel::fiber_length_is_state`]).
    fn evaluate<S: Scalar>(&self, a: S, lm: S, theta: S, omega: S) -> MuscleState<S>;

    /// da/dt at excitation `u` and activation `a`.
    fn activation_rate<S: Scalar>(&self, u: S, a: S) -> S;

    /// The activation dynamics' switching functions at (`u`, `a`).
    fn activation_switches(&self, u: f64, a: f64) -> [f64; ACTIVATION_SWITCHES];

    /// Whether the fiber length is a state (elastic tendon) or follows the
    /// joint (rigid tendon); in the latter case its state slot is held
    /// constant (rate 0).
    fn fiber_length_is_state(&self) -> bool;
}
