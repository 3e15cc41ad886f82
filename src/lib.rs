//! ankle-fmu: a muscle-driven human ankle as an FMI 2.0 FMU (Co-Simulation
//! and Model Exchange).
//!
//! The physics is specified in the project's `MODEL.md` (section numbers are
//! cited throughout). The folders are the layers, each using only the ones
//! below it:
//!
//! - [`fmi2`]: the FMI 2.0 C API, a thin layer generic over the traits of
//!   [`fmu::interface`];
//! - [`fmu`]: the ankle behind those traits (variables by value reference,
//!   saved states);
//! - [`simulation`]: a run of the model, stepped between communication
//!   points or, for Model Exchange, its equations and exact directional
//!   derivatives;
//! - [`model`]: MODEL.md in plain Rust (curves, muscles, joint, the ODE,
//!   which it poses as a [`solver::StiffSystem`]);
//! - [`solver`]: the stiff integrators, generic over a problem;
//! - [`variables`]: the variable table generated from modelDescription.xml.
//!
//! Beside them, [`netlist`] writes the same network as an ngspice deck.

pub mod fmi2;
pub mod fmu;
pub mod model;
pub mod netlist;
pub mod simulation;
pub mod solver;
pub mod variables;
