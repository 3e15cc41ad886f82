//! The muscle formulations an instance can choose (`muscleModel`), behind
//! the one interface [`MuscleModel`].
//!
//! [`AnyMuscle`] is the closed set the FMU switches between at run time (a
//! parameter, so not a type parameter of the system); the system, the event
//! indicators and the outputs see only [`MuscleModel`]. Adding a formulation
//! is a module implementing the trait, one variant here and its arm in
//! [`AnyMuscle::of`].

use crate::model::mtu::{MuscleModel, MuscleState, ACTIVATION_SWITCHES};
use crate::model::muscle::{FiberGeometry, ThesisMuscle};
use crate::model::params::{ControlMode, ModelParams, MuscleModel as ModelChoice};
use crate::model::scalar::Scalar;
use crate::model::thelen2003::ThelenMuscle;

/// One muscle in the formulation the parameters choose.
#[derive(Clone, Debug, PartialEq)]
pub enum AnyMuscle {
    Thesis(ThesisMuscle),
    Thelen2003(ThelenMuscle),
}

impl AnyMuscle {
    /// Muscle `i` of `p`, in `p`'s formulation and control mode.
    /// Thelen2003 has no rigid-tendon form; validation refuses that
    /// combination before a simulation starts.
    pub fn of(p: &ModelParams, i: usize) -> Self {
        let m = &p.muscles[i];
        match p.muscle_model {
            ModelChoice::Thesis => AnyMuscle::Thesis(ThesisMuscle {
                params: m.clone(),
                geometry: FiberGeometry::of(m),
                constants: p.constants,
                range: p.angle_range,
                rigid_tendon: p.control_mode == ControlMode::FiberLength,
            }),
            ModelChoice::Thelen2003 => AnyMuscle::Thelen2003(ThelenMuscle {
                muscle: m.clone(),
                properties: p.thelen,
                range: p.angle_range,
            }),
        }
    }

    /// Every muscle of `p`.
    pub fn all(p: &ModelParams) -> Vec<Self> {
        (0..p.muscles.len()).map(|i| AnyMuscle::of(p, i)).collect()
    }
}

/// Forwards a [`MuscleModel`] call to the variant's implementation.
macro_rules! dispatch {
    ($self:ident, $m:ident => $call:expr) => {
        match $self {
            AnyMuscle::Thesis($m) => $call,
            AnyMuscle::Thelen2003($m) => $call,
        }
    };
}

impl MuscleModel for AnyMuscle {
    #[inline]
    fn evaluate<S: Scalar>(&self, a: S, lm: S, theta: S, omega: S) -> MuscleState<S> {
        dispatch!(self, m => m.evaluate(a, lm, theta, omega))
    }

    #[inline]
    fn activation_rate<S: Scalar>(&self, u: S, a: S) -> S {
        dispatch!(self, m => m.activation_rate(u, a))
    }

    fn activation_switches(&self, u: f64, a: f64) -> [f64; ACTIVATION_SWITCHES] {
        dispatch!(self, m => m.activation_switches(u, a))
    }

    #[inline]
    fn fiber_length_is_state(&self) -> bool {
        dispatch!(self, m => m.fiber_length_is_state())
    }
}
