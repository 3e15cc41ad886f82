//! The contractile and parallel elastic curves of the fiber (MODEL.md section 5).
//!
//! Lengths are normalized by the optimal fiber length L0 where the argument is
//! called `l`; velocities are in m/s and positive when the fiber lengthens.

use crate::model::scalar::{c, Scalar};

/// Active force-length relation after Günther (thesis 3.4):
/// fl(l) = max(0, 1 - ((l - 1)/width)²).
pub fn active_force_length<S: Scalar>(l: S, width: f64) -> S {
    let x = (l - 1.0) / width;
    let fl = -(x * x) + 1.0;
    if fl.re() <= 0.0 {
        c(0.0)
    } else {
        fl
    }
}

/// exp(5), the normalization of the passive curve.
const EXP5: f64 = 148.413_159_102_576_6;

/// Passive force-length relation after Buchanan (thesis 3.16):
/// fpe(l) = exp(10·(l - 1))/exp(5), applied at every length (MODEL.md 5: the
/// thesis's "starts at l = 1" is not applied as a cut, which would put a jump
/// into the right-hand side).
pub fn passive_force_length<S: Scalar>(l: S) -> S {
    ((l - 1.0) * 10.0).exp() / EXP5
}

/// Thelen's force-velocity relation (thesis 3.8, restated lengthening
/// positive): fv(v) = 1.8 - 1.8/(1 + exp((0.04 + v/v0)/0.18)).
///
/// `v0` = vmax·L0 is the maximum contraction velocity in m/s.
pub fn force_velocity<S: Scalar>(v: S, v0: f64) -> S {
    let e = ((v / v0 + 0.04) / 0.18).exp();
    -((e + 1.0).recip() * 1.8) + 1.8
}

/// The exact inverse of [`force_velocity`]:
/// fv⁻¹(f) = v0·(0.18·ln(f/(1.8 - f)) - 0.04), defined for 0 < f < 1.8.
///
/// (The thesis's equation 5.6 is an approximation of this; MODEL.md 5.)
pub fn force_velocity_inverse<S: Scalar>(f: S, v0: f64) -> S {
    ((f / (-f + 1.8)).ln() * 0.18 - 0.04) * v0
}

/// Günther's force-velocity relation for the fiber-length-controlled mode
/// (thesis 3.10 to 3.14, MODEL.md 5).
///
/// Returns the contractile force Fce in N for activation `q`, fiber velocity
/// `v` (m/s, lengthening positive), the active force-length value `fl`, and
/// whether the fiber is at or above its optimal length (which selects A).
#[allow(clippy::too_many_arguments)]
pub fn gunther_force<S: Scalar>(
    q: S,
    v: S,
    fl: S,
    at_or_above_optimal: bool,
    f0: f64,
    l0: f64,
    p: &GuntherParams,
) -> S {
    // Factor(q) = 1 for q > 0.3, else q/0.3 (thesis 3.12).
    let factor = if q.re() > 0.3 { c(1.0) } else { q / 0.3 };
    // A = Arel·fl at or above optimal length, else Arel (thesis 3.13).
    let a_hill: S = if at_or_above_optimal {
        fl * p.arel
    } else {
        c(p.arel)
    };
    let b_v = factor * (p.brel * l0); // Brel·Factor·L0, m/s
    if v.re() <= 0.0 {
        // Concentric (thesis 3.10): Fce = -q·F0·(A·v + Brel·fl·Factor·L0)/(v - Brel·Factor·L0).
        let den = v - b_v;
        if den.re() == 0.0 {
            // q = 0 at v = 0: the formula is 0/0 and its limit is 0 (MODEL.md 5).
            return c(0.0);
        }
        let fce = -(q * f0) * (a_hill * v + fl * b_v) / den;
        if fce.re() < 0.0 {
            c(0.0)
        } else {
            fce
        }
    } else {
        // Eccentric (thesis 3.11, 3.14): Fce = q·F0·(C2 + C1/(C3 + v)).
        let c2 = fl * p.fecc;
        let c4 = c2 - fl;
        let fl_plus_a = fl + a_hill;
        if fl_plus_a.re() == 0.0 {
            return c(0.0);
        }
        let c3 = c4 * b_v / (fl_plus_a * p.s);
        let c1 = -(c4 * c3);
        q * f0 * (c2 + c1 / (c3 + v))
    }
}

/// The parameters of Günther's force-velocity relation (MODEL.md section 2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GuntherParams {
    /// Hill's a/F0.
    pub arel: f64,
    /// Hill's b/L0 in 1/s.
    pub brel: f64,
    /// Maximum eccentric force over F0·fl.
    pub fecc: f64,
    /// Eccentric slope factor: the eccentric slope at v = 0 is S times the concentric one.
    pub s: f64,
}
