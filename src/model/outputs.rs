//! The values the FMU reports, computed from a state (MODEL.md 7 and 8).

//!
//! Generic over [`Scalar`] like the model: the FMU's outputs are the `f64`
//! instance, and dual numbers give their exact directional derivatives
//! (fmi2GetDirectionalDerivative) from the same code.

use crate::model::mtu::{MuscleParams, MuscleState};
use crate::model::scalar::{c, Scalar};
use crate::model::system::{activation_index, AnkleSystem, OMEGA, THETA};
use crate::variables::{GlobalVar, MuscleVar};

/// Everything reported about one muscle. Units as in modelDescription.xml.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MuscleOutputs<S = f64> {
    pub activation: S,
    pub tendon_force: S,
    pub fiber_force: S,
    pub active_fiber_force: S,
    pub passive_fiber_force: S,
    pub fiber_length: S,
    pub norm_fiber_length: S,
    pub fiber_velocity: S,
    pub tendon_length: S,
    pub mtu_length: S,
    pub pennation_angle: S,
    pub moment_arm: S,
    pub moment: S,
}

impl<S: Scalar> MuscleOutputs<S> {
    /// Every field `x` (buffers).
    pub fn filled(x: S) -> Self {
        MuscleOutputs {
            activation: x,
            tendon_force: x,
            fiber_force: x,
            active_fiber_force: x,
            passive_fiber_force: x,
            fiber_length: x,
            norm_fiber_length: x,
            fiber_velocity: x,
            tendon_length: x,
            mtu_length: x,
            pennation_angle: x,
            moment_arm: x,
            moment: x,
        }
    }

    /// The outputs of muscle `m` at activation `a` with evaluation `s`. A
    /// disabled muscle is out of the network: it exerts nothing; the path
    /// still follows the joint.
    pub fn of(m: &MuscleParams, a: S, s: &MuscleState<S>) -> Self {
        let mut o = MuscleOutputs {
            activation: a,
            tendon_force: s.tendon_force,
            fiber_force: s.fiber_force(),
            active_fiber_force: s.active_fiber_force,
            passive_fiber_force: s.passive_fiber_force,
            fiber_length: s.fiber_length,
            norm_fiber_length: s.fiber_length / m.optimal_fiber_length,
            fiber_velocity: s.fiber_velocity,
            tendon_length: s.tendon_length,
            mtu_length: s.mtu_length,
            pennation_angle: clamp_unit(s.cos_pennation).acos(),
            moment_arm: s.moment_arm,
            moment: s.moment,
        };
        if !m.enabled {
            let zero = c::<S>(0.0);
            o.activation = zero;
            o.tendon_force = zero;
            o.fiber_force = zero;
            o.active_fiber_force = zero;
            o.passive_fiber_force = zero;
            o.fiber_velocity = zero;
            o.moment = zero;
        }
        o
    }

    /// The output `f`, or None for a field that is not an output.
    pub fn field(&self, f: MuscleVar) -> Option<S> {
        Some(match f {
            MuscleVar::Activation => self.activation,
            MuscleVar::TendonForce => self.tendon_force,
            MuscleVar::FiberForce => self.fiber_force,
            MuscleVar::ActiveFiberForce => self.active_fiber_force,
            MuscleVar::PassiveFiberForce => self.passive_fiber_force,
            MuscleVar::FiberLength => self.fiber_length,
            MuscleVar::NormFiberLength => self.norm_fiber_length,
            MuscleVar::FiberVelocity => self.fiber_velocity,
            MuscleVar::TendonLength => self.tendon_length,
            MuscleVar::MtuLength => self.mtu_length,
            MuscleVar::PennationAngle => self.pennation_angle,
            MuscleVar::MomentArm => self.moment_arm,
            MuscleVar::Moment => self.moment,
            _ => return None,
        })
    }
}

/// `x` clamped to [-1, 1] (comparing real parts), for acos.
fn clamp_unit<S: Scalar>(x: S) -> S {
    if x.re() > 1.0 {
        c(1.0)
    } else if x.re() < -1.0 {
        c(-1.0)
    } else {
        x
    }
}

/// Everything reported about the joint.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct JointOutputs<S = f64> {
    pub angle: S,
    pub angular_velocity: S,
    /// Sum of the muscle moments in N·m.
    pub moment: S,
}

impl<S: Copy> JointOutputs<S> {
    /// The output `g`, or None for a variable that is not a joint output.
    pub fn field(&self, g: GlobalVar) -> Option<S> {
        match g {
            GlobalVar::AnkleAngle => Some(self.angle),
            GlobalVar::AnkleAngularVelocity => Some(self.angular_velocity),
            GlobalVar::AnkleMoment => Some(self.moment),
            _ => None,
        }
    }
}

/// All outputs at one instant.
#[derive(Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Outputs {
    pub joint: JointOutputs,
    pub muscles: Vec<MuscleOutputs>,
}

// By hand for `clone_from`: a failed step puts the outputs back with it, and
// the derived one would allocate a new vector every step.
impl Clone for Outputs {
    fn clone(&self) -> Self {
        Outputs {
            joint: self.joint,
            muscles: self.muscles.clone(),
        }
    }

    fn clone_from(&mut self, source: &Self) {
        let Outputs { joint, muscles } = source;
        self.joint = *joint;
        self.muscles.clone_from(muscles);
    }
}

impl Outputs {
    pub fn new(muscles: usize) -> Self {
        Outputs {
            joint: JointOutputs::default(),
            muscles: vec![MuscleOutputs::default(); muscles],
        }
    }

    /// Whether every value is finite.
    pub fn all_finite(&self) -> bool {
        let j = &self.joint;
        [j.angle, j.angular_velocity, j.moment]
            .iter()
            .all(|x| x.is_finite())
            && self.muscles.iter().all(|m| {
                [
                    m.activation,
                    m.tendon_force,
                    m.fiber_force,
                    m.active_fiber_force,
                    m.passive_fiber_force,
                    m.fiber_length,
                    m.norm_fiber_length,
                    m.fiber_velocity,
                    m.tendon_length,
                    m.mtu_length,
                    m.pennation_angle,
                    m.moment_arm,
                    m.moment,
                ]
                .iter()
                .all(|x| x.is_finite())
            })
    }

    /// Recomputes every output from the state `y`, without allocating.
    pub fn update(&mut self, sys: &AnkleSystem, y: &[f64]) {
        self.joint = evaluate(sys, y, &mut self.muscles);
    }
}

/// Every muscle's outputs at state `y` into `muscles`, and the joint's, in
/// any scalar (MODEL.md 7 and 8).
pub fn evaluate<S: Scalar>(
    sys: &AnkleSystem,
    y: &[S],
    muscles: &mut [MuscleOutputs<S>],
) -> JointOutputs<S> {
    let mut total = c::<S>(0.0);
    for (i, (m, out)) in sys.params.muscles.iter().zip(muscles).enumerate() {
        let s = sys.muscle_state(i, y);
        *out = MuscleOutputs::of(m, y[activation_index(i)], &s);
        total += out.moment;
    }
    JointOutputs {
        angle: y[THETA],
        angular_velocity: y[OMEGA],
        moment: total,
    }
}
