//! Stiff ODE integration.
