//! ankle-fmu: a muscle-driven human ankle as an FMI 2.0 Co-Simulation FMU.
//!
//! The model (see `MODEL.md` of the project's shared specification) is plain
//! Rust; [`fmi2`] is the thin C layer over it.

pub mod solver;
