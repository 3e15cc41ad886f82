//! The values the FMU reports, computed from a state (MODEL.md 7 and 8).

use crate::system::{activation_index, AnkleSystem, OMEGA, THETA};

/// Everything reported about one muscle. Units as in modelDescription.xml.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MuscleOutputs {
    pub activation: f64,
    pub tendon_force: f64,
    pub fiber_force: f64,
    pub active_fiber_force: f64,
    pub passive_fiber_force: f64,
    pub fiber_length: f64,
    pub norm_fiber_length: f64,
    pub fiber_velocity: f64,
    pub tendon_length: f64,
    pub mtu_length: f64,
    pub pennation_angle: f64,
    pub moment_arm: f64,
    pub moment: f64,
}

/// Everything reported about the joint.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct JointOutputs {
    pub angle: f64,
    pub angular_velocity: f64,
    /// Sum of the muscle moments in N·m.
    pub moment: f64,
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
        self.joint = source.joint;
        self.muscles.clone_from(&source.muscles);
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
        let mut total = 0.0;
        for (i, (m, out)) in sys
            .params
            .muscles
            .iter()
            .zip(self.muscles.iter_mut())
            .enumerate()
        {
            let s = sys.muscle_state(i, y);
            let mut o = MuscleOutputs {
                activation: y[activation_index(i)],
                tendon_force: s.tendon_force,
                fiber_force: s.fiber_force(),
                active_fiber_force: s.active_fiber_force,
                passive_fiber_force: s.passive_fiber_force,
                fiber_length: s.fiber_length,
                norm_fiber_length: s.fiber_length / m.optimal_fiber_length,
                fiber_velocity: s.fiber_velocity,
                tendon_length: s.tendon_length,
                mtu_length: s.mtu_length,
                pennation_angle: s.cos_pennation.clamp(-1.0, 1.0).acos(),
                moment_arm: s.moment_arm,
                moment: s.moment,
            };
            if !m.enabled {
                // Out of the network: it exerts nothing; the path still follows the joint.
                o.activation = 0.0;
                o.tendon_force = 0.0;
                o.fiber_force = 0.0;
                o.active_fiber_force = 0.0;
                o.passive_fiber_force = 0.0;
                o.fiber_velocity = 0.0;
                o.moment = 0.0;
            }
            total += o.moment;
            *out = o;
        }
        self.joint = JointOutputs {
            angle: y[THETA],
            angular_velocity: y[OMEGA],
            moment: total,
        };
    }
}
