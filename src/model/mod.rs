//! The model of MODEL.md, plain Rust: what the ankle computes, with no
//! integrator and no FMI in it.
//!
//! - the curves, pure functions: [`activation`], [`fiber`], [`tendon`],
//!   [`pennation`], [`geometry`] (over the number type of [`scalar`]);
//! - one musculotendon unit: the interface every formulation implements
//!   ([`mtu`]), the thesis's muscle ([`muscle`]), OpenSim's Thelen2003Muscle
//!   ([`thelen2003`]), and the choice between them per instance ([`models`]);
//! - the parameters as data ([`params`]);
//! - the joint network ([`joint`]) and the whole ODE with its exact Jacobian
//!   and event indicators ([`system`]);
//! - the initial state ([`init`]) and the outputs ([`outputs`]).

pub mod activation;
pub mod fiber;
pub mod geometry;
pub mod init;
pub mod joint;
pub mod models;
pub mod mtu;
pub mod muscle;
pub mod outputs;
pub mod params;
pub mod pennation;
pub mod scalar;
pub mod system;
pub mod tendon;
pub mod thelen2003;
