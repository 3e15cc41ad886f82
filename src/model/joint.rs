//! The ankle joint as the one-node electrical network of the thesis
//! (MODEL.md section 9, thesis chapter 4; force-current analogy).
//!
//! | mechanics | electronics |
//! |---|---|
//! | angular velocity omega | node voltage |
//! | moment | current |
//! | moment of inertia I | capacitance C = I |
//! | muscle moment r·FT | current source |
//! | tendon | flux-controlled nonlinear inductor |
//!
//! Kirchhoff's current law at the joint node: the capacitor's current
//! I·domega/dt equals the sum of the muscles' current sources plus the
//! external moment source.

use crate::model::scalar::Scalar;

/// domega/dt = (sum_i r_i·FT_i + M_ext)/I (MODEL.md 9).
pub fn angular_acceleration<S: Scalar>(muscle_moment: S, external_moment: S, inertia: f64) -> S {
    (muscle_moment + external_moment) / inertia
}
