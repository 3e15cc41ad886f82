//! Constant-thickness pennation after Scott and Winter (MODEL.md section 6, thesis 3.22).

use crate::model::scalar::Scalar;

/// The largest pennation angle the fiber may reach, 89 degrees.
pub const MAX_PENNATION: f64 = 89.0 * std::f64::consts::PI / 180.0;
/// sin(89°), written out because `sin` is not a const fn (the tests check
/// it against `MAX_PENNATION.sin()`); evaluated on every right-hand side.
pub const SIN_MAX_PENNATION: f64 = 0.999_847_695_156_391_3;
/// cos(89°), likewise.
pub const COS_MAX_PENNATION: f64 = 0.017_452_406_437_283_376;

/// The constant thickness h = L0·sin(alpha0) of the muscle belly.
pub fn thickness(l0: f64, alpha0: f64) -> f64 {
    l0 * alpha0.sin()
}

/// The shortest fiber allowed, LMmin = h/sin(89°), at which alpha = 89°.
pub fn min_fiber_length(h: f64) -> f64 {
    h / SIN_MAX_PENNATION
}

/// cos(alpha) for fiber length `lm` >= h: sin(alpha) = h/LM, so
/// cos(alpha) = sqrt(1 - (h/LM)²).
pub fn cos_pennation<S: Scalar>(lm: S, h: f64) -> S {
    let s = lm.recip() * h;
    (-(s * s) + 1.0).sqrt()
}
