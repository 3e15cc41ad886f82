//! ankle-fmu: a muscle-driven human ankle as an FMI 2.0 Co-Simulation FMU.
//!
//! The physics is specified in the project's `MODEL.md` (section numbers are
//! cited throughout). The model is plain Rust: curves ([`activation`],
//! [`fiber`], [`tendon`], [`pennation`], [`geometry`]), one muscle
//! ([`muscle`]), the joint network ([`joint`]), the whole ODE ([`system`]),
//! and a [`simulation`] that steps it between communication points. The FMI
//! 2.0 C API in [`fmi2`] is a thin layer over [`simulation`].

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
