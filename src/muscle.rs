//! One musculotendon unit: fiber, pennation and tendon together, in both
//! control modes (MODEL.md sections 7 and 8).
//!
//! The functions here are pure: given a muscle's parameters, its states and
//! the joint's angle and velocity, they return everything about the muscle at
//! that instant. They are generic over [`Scalar`] so that the same code yields
//! the exact Jacobian.

use crate::fiber::{
    active_force_length, force_velocity, force_velocity_inverse, gunther_force,
    passive_force_length,
};
use crate::geometry::AngleRange;
use crate::params::{MuscleConstants, MuscleParams};
use crate::pennation::{cos_pennation, min_fiber_length, thickness, COS_MAX_PENNATION};
use crate::scalar::{c, Scalar};
use crate::tendon::force_strain;

/// The thesis's guard on the normalized force-velocity argument (thesis 5.5,
/// MODEL.md 7): below this a·fl the force-velocity inverse is not used.
const MIN_ACTIVE_FORCE_LENGTH: f64 = 1e-6;
/// The range the force-velocity argument is clamped to (MODEL.md 7).
const FV_ARG_MIN: f64 = 0.01;
const FV_ARG_MAX: f64 = 1.79;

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
}

impl<S: Scalar> MuscleState<S> {
    /// Active plus passive fiber force.
    pub fn fiber_force(&self) -> S {
        self.active_fiber_force + self.passive_fiber_force
    }
}

/// The fixed geometric quantities of a muscle derived from its parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FiberGeometry {
    /// Constant thickness h = L0·sin(alpha0).
    pub thickness: f64,
    /// LMmin = h/sin(89°).
    pub min_length: f64,
}

impl FiberGeometry {
    pub fn of(p: &MuscleParams) -> Self {
        let h = thickness(p.optimal_fiber_length, p.optimal_pennation_angle);
        FiberGeometry {
            thickness: h,
            min_length: min_fiber_length(h),
        }
    }
}

/// fv(0) = 0.99959..., the normalized force of a fiber at rest.
pub fn force_velocity_at_rest() -> f64 {
    force_velocity::<f64>(0.0, 1.0)
}

/// Musculotendon-controlled mode (MODEL.md 7): the fiber length `lm` is a
/// state and the tendon is elastic. Returns the muscle's state including
/// dLM/dt. `geo` is [`FiberGeometry::of`] the muscle, computed once by the
/// caller (the simulation keeps it, sparing a sine per evaluation).
#[allow(clippy::too_many_arguments)]
pub fn musculotendon<S: Scalar>(
    p: &MuscleParams,
    geo: &FiberGeometry,
    k: &MuscleConstants,
    range: &AngleRange,
    a: S,
    lm: S,
    theta: S,
) -> MuscleState<S> {
    let f0 = p.max_isometric_force;
    let l0 = p.optimal_fiber_length;
    let lts = p.tendon_slack_length;
    let v0 = k.vmax * l0;

    let (lmt, slope) = p.path.length_and_slope(theta, range);
    let r = -slope;
    let cos_a = cos_pennation(lm, geo.thickness);
    // lMT = lT + LM·cos(alpha) (thesis figure 3.13, MODEL.md 6).
    let lt = lmt - lm * cos_a;
    let ft = force_strain((lt - lts) / lts) * f0;
    let l = lm / l0;
    let fl = active_force_length(l, k.width);
    let fpe = passive_force_length(l);

    // The force-velocity argument f = (FT/(F0·cos(alpha)) - fpe)/(a·fl), with
    // the thesis's guard (5.5) kept as written (MODEL.md 7).
    let mut guards = Guards::default();
    let afl = a * fl;
    let mut f = if afl.re() < MIN_ACTIVE_FORCE_LENGTH {
        guards.force_velocity_clamped = true;
        c(FV_ARG_MIN)
    } else {
        (ft / (cos_a * f0) - fpe) / afl
    };
    if f.re() < FV_ARG_MIN {
        guards.force_velocity_clamped = true;
        f = c(FV_ARG_MIN);
    } else if f.re() > FV_ARG_MAX {
        guards.force_velocity_clamped = true;
        f = c(FV_ARG_MAX);
    }
    let mut vm = force_velocity_inverse(f, v0);
    // The fiber rests at LMmin while it would shorten further (MODEL.md 6).
    let mut fv = f;
    if lm.re() <= geo.min_length && vm.re() < 0.0 {
        guards.fiber_at_min_length = true;
        vm = c(0.0);
        fv = c(force_velocity_at_rest());
    }
    MuscleState {
        mtu_length: lmt,
        moment_arm: r,
        tendon_length: lt,
        fiber_length: lm,
        fiber_velocity: vm,
        cos_pennation: cos_a,
        active_fiber_force: afl * fv * f0,
        passive_fiber_force: fpe * f0,
        tendon_force: ft,
        moment: r * ft,
        guards,
    }
}

/// Fiber-length-controlled mode (MODEL.md 8): the tendon is rigid at its
/// slack length and the fiber follows the joint; Günther's force-velocity
/// relation gives the contractile force. `geo` as for [`musculotendon`].
#[allow(clippy::too_many_arguments)]
pub fn fiber_length_controlled<S: Scalar>(
    p: &MuscleParams,
    geo: &FiberGeometry,
    k: &MuscleConstants,
    range: &AngleRange,
    a: S,
    theta: S,
    omega: S,
) -> MuscleState<S> {
    let f0 = p.max_isometric_force;
    let l0 = p.optimal_fiber_length;
    let lts = p.tendon_slack_length;

    let (lmt, slope) = p.path.length_and_slope(theta, range);
    let r = -slope;
    // vMT = (dlMT/dtheta)·omega = -r·omega (MODEL.md 3).
    let vmt = slope * omega;
    let along = lmt - lts; // the fiber's projection on the line of action
    let mut guards = Guards::default();
    let (lm, cos_a, vm) = if along.re() < geo.min_length * COS_MAX_PENNATION {
        // Shorter than the rigid tendon and the shortest fiber allow: the
        // fiber rests at LMmin (MODEL.md 8).
        guards.fiber_at_min_length = true;
        (c(geo.min_length), c(COS_MAX_PENNATION), c(0.0))
    } else {
        let lm = (along * along + geo.thickness * geo.thickness).sqrt();
        let cos_a = along / lm;
        (lm, cos_a, cos_a * vmt)
    };
    let l = lm / l0;
    let fl = active_force_length(l, k.width);
    let fpe = passive_force_length(l);
    let fce = gunther_force(a, vm, fl, lm.re() >= l0, f0, l0, &k.gunther());
    let passive = fpe * f0;
    let ft = (fce + passive) * cos_a;
    MuscleState {
        mtu_length: lmt,
        moment_arm: r,
        tendon_length: lmt - lm * cos_a,
        fiber_length: lm,
        fiber_velocity: vm,
        cos_pennation: cos_a,
        active_fiber_force: fce,
        passive_fiber_force: passive,
        tendon_force: ft,
        moment: r * ft,
        guards,
    }
}
