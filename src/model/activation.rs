//! Activation dynamics after Zajac (MODEL.md section 4, thesis equation 3.26).

use crate::model::scalar::Scalar;

/// da/dt = (u - (beta + (1 - beta)·u)·a) / Tact.
///
/// `u` is the excitation (normalized EMG) in [0, 1], `t_act` the activation
/// time constant and `beta` = Tact/Tdeact. For u >= 0 and a(0) > 0, a stays
/// in (0, 1].
pub fn activation_rate<S: Scalar>(u: S, a: S, t_act: f64, beta: f64) -> S {
    (a * -(u * (1.0 - beta) + beta) + u) / t_act
}

/// d(da/dt)/du = (1 - (1 - beta)·a) / Tact: how the activation rate
/// responds to the excitation (for df/dt when the excitation is a ramp).
pub fn activation_rate_du(a: f64, t_act: f64, beta: f64) -> f64 {
    (1.0 - (1.0 - beta) * a) / t_act
}

/// The activation a constant excitation settles to: a_ss = u/(beta + (1 - beta)·u).
pub fn steady_state_activation(u: f64, beta: f64) -> f64 {
    u / (beta + (1.0 - beta) * u)
}
