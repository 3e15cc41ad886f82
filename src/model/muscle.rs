//! One musculotendon unit: fiber, pennation and tendon together, in both
//! control modes (MODEL.md sections 7 and 8).
//!
//! The functions here are pure: given a muscle's parameters, its states and
//! the joint's angle and velocity, they return everything about the muscle at
//! that instant. They are generic over [`Scalar`] so that the same code yields
//! the exact Jacobian.

use crate::model::activation::activation_rate;
use crate::model::fiber::GuntherParams;
use crate::model::fiber::{
    active_force_length, force_velocity, force_velocity_inverse, gunther_force,
    passive_force_length,
};
use crate::model::geometry::AngleRange;
pub use crate::model::mtu::{Guards, MuscleParams, MuscleState};
use crate::model::mtu::{MuscleModel, ACTIVATION_SWITCHES};
use crate::model::pennation::{cos_pennation, min_fiber_length, thickness, COS_MAX_PENNATION};
use crate::model::scalar::{c, Scalar};
use crate::model::tendon::{force_strain, TOE_STRAIN};

/// The thesis's guard on the normalized force-velocity argument (thesis 5.5,
/// MODEL.md 7): below this a·fl the force-velocity inverse is not used.
const MIN_ACTIVE_FORCE_LENGTH: f64 = 1e-6;
/// The range the force-velocity argument is clamped to (MODEL.md 7).
const FV_ARG_MIN: f64 = 0.01;
const FV_ARG_MAX: f64 = 1.79;

/// Constants shared by all muscles (MODEL.md 2, thesis table 3.1).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MuscleConstants {
    /// Width of the active force-length parabola.
    pub width: f64,
    /// Hill's a/F0.
    pub arel: f64,
    /// Maximum contraction velocity in optimal fiber lengths per second.
    pub vmax: f64,
    /// Activation time constant Tact in s.
    pub t_act: f64,
    /// Tact/Tdeact.
    pub beta: f64,
    /// Maximum eccentric force over F0·fl.
    pub fecc: f64,
    /// Eccentric slope factor S.
    pub s: f64,
}

impl MuscleConstants {
    /// Hill's b/L0 = Arel·vmax in 1/s.
    pub fn brel(&self) -> f64 {
        self.arel * self.vmax
    }

    /// The parameters of Günther's force-velocity relation.
    pub fn gunther(&self) -> GuntherParams {
        GuntherParams {
            arel: self.arel,
            brel: self.brel(),
            fecc: self.fecc,
            s: self.s,
        }
    }
}

impl Default for MuscleConstants {
    fn default() -> Self {
        MuscleConstants {
            width: 0.6,
            arel: 0.25,
            vmax: 10.0,
            t_act: 0.01,
            beta: 0.25,
            fecc: 1.8,
            s: 5.0,
        }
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
    let eps = (lt - lts) / lts;
    let ft = force_strain(eps) * f0;
    let l = lm / l0;
    let fl = active_force_length(l, k.width);
    let fpe = passive_force_length(l);

    // The force-velocity argument f = (FT/(F0·cos(alpha)) - fpe)/(a·fl), with
    // the thesis's guard (5.5) kept as written (MODEL.md 7).
    let mut guards = Guards::default();
    let afl = a * fl;
    // The unclamped argument, for the clamp's switching functions (with
    // a·fl floored at the guard, so that it stays continuous where the
    // guard acts).
    let f_raw = (ft / (cos_a * f0) - fpe) / afl.re().max(MIN_ACTIVE_FORCE_LENGTH);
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
    // The fiber rests at LMmin while it would shorten further (MODEL.md 6):
    // resting <=> max(LM - LMmin, vm) <= 0.
    let rest = (lm.re() - geo.min_length).max(vm.re());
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
        // Slots: tendon taut (eps > 0), tendon in its linear region
        // (eps > 0.0127, where the branches also jump by 7.6e-6), fl > 0
        // (|l - 1| < width), a·fl above the guard, f above 0.01, f below
        // 1.79, the LMmin rest (<= 0 while resting).
        switches: [
            eps.re(),
            eps.re() - TOE_STRAIN,
            k.width - (l.re() - 1.0).abs(),
            afl.re() - MIN_ACTIVE_FORCE_LENGTH,
            f_raw.re() - FV_ARG_MIN,
            FV_ARG_MAX - f_raw.re(),
            rest,
            1.0,
        ],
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
    let above_optimal = lm.re() >= l0;
    let g = k.gunther();
    let fce = gunther_force(a, vm, fl, above_optimal, f0, l0, &g);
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
        // Slots: the fiber above its LMmin rest, fl > 0, Günther's
        // Factor(q) = 1 (q > 0.3), A = Arel·fl (LM >= L0), eccentric
        // (v > 0), the concentric force above its floor at 0.
        switches: [
            along.re() - geo.min_length * COS_MAX_PENNATION,
            k.width - (l.re() - 1.0).abs(),
            a.re() - 0.3,
            lm.re() - l0,
            vm.re(),
            gunther_floor_switch(a.re(), vm.re(), fl.re(), above_optimal, l0, &g),
            1.0,
            1.0,
        ],
    }
}

/// The sign of Günther's concentric force before its floor at 0
/// (thesis 3.10: Fce = -q·F0·(A·v + Brel·fl·Factor·L0)/(v - Brel·Factor·L0),
/// whose denominator is negative for v <= 0): A·v + Brel·fl·Factor·L0.
/// Eccentric (v > 0): 1, no floor.
fn gunther_floor_switch(q: f64, v: f64, fl: f64, above: bool, l0: f64, p: &GuntherParams) -> f64 {
    if v > 0.0 {
        return 1.0;
    }
    let factor = if q > 0.3 { 1.0 } else { q / 0.3 };
    let a_hill = if above { fl * p.arel } else { p.arel };
    a_hill * v + fl * factor * p.brel * l0
}

/// The thesis's muscle (MODEL.md 4 to 8) as a [`MuscleModel`]: Zajac's
/// activation, and the musculotendon or the fiber-length-controlled mode.
#[derive(Clone, Debug, PartialEq)]
pub struct ThesisMuscle {
    pub params: MuscleParams,
    pub geometry: FiberGeometry,
    pub constants: MuscleConstants,
    pub range: AngleRange,
    /// Rigid tendon (MODEL.md 8) rather than elastic (MODEL.md 7).
    pub rigid_tendon: bool,
}

impl MuscleModel for ThesisMuscle {
    fn evaluate<S: Scalar>(&self, a: S, lm: S, theta: S, omega: S) -> MuscleState<S> {
        let (p, geo, k, range) = (&self.params, &self.geometry, &self.constants, &self.range);
        if self.rigid_tendon {
            fiber_length_controlled(p, geo, k, range, a, theta, omega)
        } else {
            musculotendon(p, geo, k, range, a, lm, theta)
        }
    }

    fn activation_rate<S: Scalar>(&self, u: S, a: S) -> S {
        activation_rate(u, a, self.constants.t_act, self.constants.beta)
    }

    /// Zajac's activation is smooth: no switches.
    fn activation_switches(&self, _u: f64, _a: f64) -> [f64; ACTIVATION_SWITCHES] {
        [1.0; ACTIVATION_SWITCHES]
    }

    fn fiber_length_is_state(&self) -> bool {
        !self.rigid_tendon
    }
}
