//! ankle-fmu: a muscle-driven human ankle as an FMI 2.0 FMU (Co-Simulation
//! and Model Exchange).
//!
//! The physics is specified in the project's `MODEL.md` (section numbers are
//! cited throughout). The model is plain Rust: curves ([`activation`],
//! [`fiber`], [`tendon`], [`pennation`], [`geometry`]), the interface every
//! muscle formulation implements ([`mtu`]: evaluation, activation dynamics,
//! switching functions) with the thesis's muscle ([`muscle`]) and OpenSim's
//! Thelen2003Muscle ([`thelen2003`]) behind it and chosen per instance in
//! [`models`], the joint network ([`joint`]), the whole ODE with its exact
//! Jacobian and event indicators ([`system`]), and a [`simulation`] that
//! steps it between communication points or, for Model Exchange, exposes
//! its equations and exact directional derivatives. The FMI 2.0 C API in
//! [`fmi2`] is a thin layer over [`simulation`] (through [`fmu`]).

pub mod access;
pub mod activation;
pub mod arrow;
pub mod fiber;
pub mod fmi2;
pub mod fmu;
pub mod geometry;
pub mod init;
pub mod joint;
pub mod models;
pub mod mtu;
pub mod muscle;
pub mod netlist;
pub mod outputs;
pub mod params;
pub mod pennation;
pub mod scalar;
pub mod simulation;
pub mod solver;
pub mod system;
pub mod tendon;
pub mod thelen2003;
pub mod variables;
