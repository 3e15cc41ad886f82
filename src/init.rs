//! Initial states (MODEL.md section 10).

use crate::activation::steady_state_activation;
use crate::fiber::{active_force_length, passive_force_length};
use crate::muscle::{force_velocity_at_rest, FiberGeometry};
use crate::params::{
    ActivationInit, ControlMode, FiberInit, ModelParams, MuscleModel, MuscleParams,
};
use crate::pennation::{cos_pennation, COS_MAX_PENNATION};
use crate::system::{activation_index, fiber_length_index, OMEGA, THETA};
use crate::tendon::{force_strain, strain_at_force};
use crate::thelen2003::{self, EquilibriumStatus};

/// Number of samples the equilibrium search scans between the slack-tendon
/// fiber length and LMmin before bisecting; fine enough to separate the roots
/// of the smooth curves of MODEL.md 5 and 6.
const EQUILIBRIUM_SCAN: usize = 4000;

/// How a muscle's initial fiber length was found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FiberStart {
    /// A root of the static equilibrium.
    Equilibrium,
    /// No equilibrium exists between LMmin and the slack-tendon length: the
    /// fiber is stronger than the tendon can be stretched, so it rests at LMmin.
    AtMinimum,
    /// From the given tendon force.
    FromTendonForce,
    /// The Thelen2003 equilibrium iteration did not converge (OpenSim throws
    /// `MuscleCannotEquilibrate` here).
    NoEquilibrium,
}

/// The static-equilibrium residual at fiber length `lm` (MODEL.md 10):
/// FT(lMT - LM·cos(alpha)) - (a·fl·fv(0)·F0 + fpe·F0)·cos(alpha).
pub fn equilibrium_residual(m: &MuscleParams, width: f64, lmt: f64, a: f64, lm: f64) -> f64 {
    let geo = FiberGeometry::of(m);
    let f0 = m.max_isometric_force;
    let cos_a = cos_pennation(lm, geo.thickness);
    let lt = lmt - lm * cos_a;
    let ft = force_strain((lt - m.tendon_slack_length) / m.tendon_slack_length) * f0;
    let l = lm / m.optimal_fiber_length;
    let fiber = a * active_force_length(l, width) * force_velocity_at_rest() * f0
        + passive_force_length(l) * f0;
    ft - fiber * cos_a
}

/// The longest fiber length in static equilibrium with the fiber at rest
/// (MODEL.md 10), for activation `a` at musculotendon length `lmt`.
pub fn equilibrium_fiber_length(
    m: &MuscleParams,
    width: f64,
    lmt: f64,
    a: f64,
) -> (f64, FiberStart) {
    let geo = FiberGeometry::of(m);
    let h = geo.thickness;
    let along = (lmt - m.tendon_slack_length).max(geo.min_length * COS_MAX_PENNATION);
    // At this length the tendon is exactly slack, so the residual is minus the
    // fiber force (< 0); every longer fiber keeps the tendon slack.
    let lm_slack = (along * along + h * h).sqrt().max(geo.min_length);
    let g = |lm: f64| equilibrium_residual(m, width, lmt, a, lm);
    let step = (lm_slack - geo.min_length) / EQUILIBRIUM_SCAN as f64;
    let mut hi = lm_slack; // residual < 0 here
    for k in 1..=EQUILIBRIUM_SCAN {
        let lo = lm_slack - step * k as f64;
        if g(lo) >= 0.0 {
            // Bisect [lo, hi] down to adjacent floating-point numbers.
            let mut lo = lo;
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if g(mid) >= 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            // Of the two brackets, the one with the smaller residual.
            let x = if g(lo).abs() <= g(hi).abs() { lo } else { hi };
            return (x, FiberStart::Equilibrium);
        }
        hi = lo;
    }
    (geo.min_length, FiberStart::AtMinimum)
}

/// The fiber length for a given normalized tendon force ft0 (the thesis's way,
/// MODEL.md 10): lT = lts·(1 + eps(ft0)), LM = max(sqrt((lMT - lT)² + h²), LMmin).
/// A tendon longer than the whole unit leaves no fiber projection; the
/// projection is then taken as 0, which yields LMmin.
pub fn fiber_length_from_tendon_force(m: &MuscleParams, lmt: f64, ft0: f64) -> f64 {
    let geo = FiberGeometry::of(m);
    let lt = m.tendon_slack_length * (1.0 + strain_at_force(ft0));
    let along = (lmt - lt).max(0.0);
    (along * along + geo.thickness * geo.thickness)
        .sqrt()
        .max(geo.min_length)
}

/// The initial state vector for `excitation` (the inputs' values when
/// initialization mode is exited) and the way each muscle's fiber started.
pub fn initial_state(p: &ModelParams, excitation: &[f64]) -> (Vec<f64>, Vec<FiberStart>) {
    let n = p.muscles.len();
    let mut y = vec![0.0; 2 + 2 * n];
    let mut starts = Vec::with_capacity(n);
    y[THETA] = p.initial_angle;
    y[OMEGA] = p.initial_angular_velocity;
    for (i, m) in p.muscles.iter().enumerate() {
        let a = match (p.activation_init, p.muscle_model) {
            (ActivationInit::Given, _) => m.initial_activation,
            (ActivationInit::SteadyState, MuscleModel::Thesis) => {
                steady_state_activation(excitation[i], p.constants.beta)
            }
            (ActivationInit::SteadyState, MuscleModel::Thelen2003) => {
                thelen2003::steady_state_activation(excitation[i], &p.thelen)
            }
        };
        let lmt = m.path.length::<f64>(p.initial_angle, &p.angle_range);
        let (lm, start) = match (p.control_mode, p.fiber_init) {
            // OpenSim's own equilibrium (Model::equilibrateMuscles).
            _ if p.muscle_model == MuscleModel::Thelen2003
                && p.fiber_init == FiberInit::Equilibrium =>
            {
                let e = thelen2003::equilibrium(m, &p.thelen, lmt, a);
                match e.status {
                    EquilibriumStatus::Converged => (e.fiber_length, FiberStart::Equilibrium),
                    EquilibriumStatus::FiberAtLowerBound => (e.fiber_length, FiberStart::AtMinimum),
                    EquilibriumStatus::Failed => {
                        (lmt - m.tendon_slack_length, FiberStart::NoEquilibrium)
                    }
                }
            }
            (ControlMode::FiberLength, _) => {
                let geo = FiberGeometry::of(m);
                let along = lmt - m.tendon_slack_length;
                let lm = (along * along + geo.thickness * geo.thickness)
                    .sqrt()
                    .max(geo.min_length);
                (lm, FiberStart::Equilibrium)
            }
            (ControlMode::Musculotendon, FiberInit::Equilibrium) => {
                equilibrium_fiber_length(m, p.constants.width, lmt, a)
            }
            (ControlMode::Musculotendon, FiberInit::TendonForce) => (
                fiber_length_from_tendon_force(m, lmt, m.initial_tendon_force),
                FiberStart::FromTendonForce,
            ),
        };
        y[activation_index(i)] = a;
        y[fiber_length_index(i)] = lm;
        starts.push(start);
    }
    (y, starts)
}
