//! The number type the muscle equations are written in.
//!
//! Every curve and the muscle and joint equations are generic over [`Scalar`],
//! so the same code runs on `f64` (simulation, outputs) and on forward-mode
//! dual numbers from `num-dual` (the exact Jacobian the stiff integrator
//! needs). Branches compare real parts only, so a dual number takes the branch
//! its value takes and carries that branch's derivative.

use num_dual::{DualNum, DualSVec64};

/// A real number or a dual number over `f64`.
pub trait Scalar: DualNum<Primitive = f64> + Copy {}
impl<T: DualNum<Primitive = f64> + Copy> Scalar for T {}

/// Dual number carrying the partial derivatives with respect to one muscle's
/// four independent variables: activation, fiber length, joint angle and
/// joint angular velocity (in that order, see [`seed`]).
pub type MuscleDual = DualSVec64<4>;

/// Index of each independent variable in a [`MuscleDual`]'s gradient.
pub mod direction {
    pub const ACTIVATION: usize = 0;
    pub const FIBER_LENGTH: usize = 1;
    pub const ANGLE: usize = 2;
    pub const ANGULAR_VELOCITY: usize = 3;
}

/// The dual number with value `x` and unit derivative in direction `dir`.
pub fn seed(x: f64, dir: usize) -> MuscleDual {
    let mut eps = nalgebra::SVector::<f64, 4>::zeros();
    eps[dir] = 1.0;
    MuscleDual::new(x, num_dual::Derivative::some(eps))
}

/// The gradient of a [`MuscleDual`] (zeros when it does not depend on any
/// seeded variable).
pub fn gradient(x: &MuscleDual) -> [f64; 4] {
    match &x.eps.0 {
        Some(v) => [v[0], v[1], v[2], v[3]],
        None => [0.0; 4],
    }
}

/// A constant in the scalar type.
#[inline]
pub fn c<S: Scalar>(x: f64) -> S {
    S::from(x)
}

/// `max(x, lo)` comparing real parts; the derivative is that of the branch taken.
#[inline]
pub fn max_re<S: Scalar>(x: S, lo: f64) -> S {
    if x.re() < lo {
        c(lo)
    } else {
        x
    }
}

/// `min(x, hi)` comparing real parts.
#[inline]
pub fn min_re<S: Scalar>(x: S, hi: f64) -> S {
    if x.re() > hi {
        c(hi)
    } else {
        x
    }
}
