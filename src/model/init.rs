//! Initial states (MODEL.md section 10).

use crate::model::activation::steady_state_activation;
use crate::model::fiber::{active_force_length, force_velocity, passive_force_length};
use crate::model::muscle::{force_velocity_at_rest, FiberGeometry};
use crate::model::params::{
    ActivationInit, ControlMode, FiberInit, ModelParams, MuscleModel, MuscleParams,
};
use crate::model::pennation::{cos_pennation, COS_MAX_PENNATION};
use crate::model::scalar::Scalar;
use crate::model::system::{activation_index, fiber_length_index, OMEGA, THETA};
use crate::model::tendon::{force_strain, strain_at_force};
use crate::model::thelen2003::{self, EquilibriumStatus};
use num_dual::Dual64;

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
    /// A start in motion whose fiber velocity the force balance cannot
    /// carry (MODEL.md 10): the fiber starts at rest instead, with a warning.
    AtRestInstead,
}

/// Iterations of the start in motion's fixed point (velocity share, then
/// force balance); it settles in a handful.
const MOTION_ITERATIONS: usize = 100;

/// The two sides of the force balance at fiber length `lm` (MODEL.md 10):
/// the tendon force FT(lMT - LM·cos(alpha)), the fiber's force along the
/// tendon (a·fl·fv·F0 + fpe·F0)·cos(alpha) with fv the force-velocity
/// factor (fv(0) for a fiber at rest), and the fiber's length along the
/// tendon LM·cos(alpha). Generic, so that dual numbers give the springs'
/// stiffnesses from the same expressions ([`series_stiffness`]).
fn balance<S: Scalar>(m: &MuscleParams, width: f64, lmt: f64, a: f64, fv: f64, lm: S) -> (S, S, S) {
    let geo = FiberGeometry::of(m);
    let f0 = m.max_isometric_force;
    let lts = m.tendon_slack_length;
    let cos_a = cos_pennation(lm, geo.thickness);
    let along = lm * cos_a;
    let ft = force_strain((-along + lmt - lts) / lts) * f0;
    let l = lm / m.optimal_fiber_length;
    // (a·fl)·fv·F0 in this order: the rest equilibrium's rounding as before.
    let fiber = active_force_length(l, width) * a * fv * f0 + passive_force_length(l) * f0;
    (ft, fiber * cos_a, along)
}

/// The equilibrium residual at fiber length `lm` (MODEL.md 10):
/// FT(lMT - LM·cos(alpha)) - (a·fl·fv·F0 + fpe·F0)·cos(alpha), with fv the
/// force-velocity factor: fv(0) for a fiber at rest.
pub fn equilibrium_residual(
    m: &MuscleParams,
    width: f64,
    lmt: f64,
    a: f64,
    fv: f64,
    lm: f64,
) -> f64 {
    let (ft, fiber, _) = balance(m, width, lmt, a, fv, lm);
    ft - fiber
}

/// The longest fiber length in equilibrium (MODEL.md 10) with force-velocity
/// factor `fv` (fv(0) = [`force_velocity_at_rest`] for a fiber at rest), for
/// activation `a` at musculotendon length `lmt`.
pub fn equilibrium_fiber_length(
    m: &MuscleParams,
    width: f64,
    lmt: f64,
    a: f64,
    fv: f64,
) -> (f64, FiberStart) {
    let geo = FiberGeometry::of(m);
    let h = geo.thickness;
    let along = (lmt - m.tendon_slack_length).max(geo.min_length * COS_MAX_PENNATION);
    // At this length the tendon is exactly slack, so the residual is minus the
    // fiber force (< 0); every longer fiber keeps the tendon slack.
    let lm_slack = (along * along + h * h).sqrt().max(geo.min_length);
    let g = |lm: f64| equilibrium_residual(m, width, lmt, a, fv, lm);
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

/// The thesis model's springs in series (MODEL.md 10) at fiber length `lm`
/// with force-velocity factor `fv` held: (KT, KM, cos(alpha)), KT = dFT/dlT,
/// KM = d(FM·cos(alpha))/d(LM·cos(alpha)). Both from one dual-number pass
/// of [`balance`]: lT = lMT - LM·cos(alpha), so dFT/dLM = -KT·d(LM·cos)/dLM.
fn series_stiffness(
    m: &MuscleParams,
    width: f64,
    lmt: f64,
    a: f64,
    fv: f64,
    lm: f64,
) -> (f64, f64, f64) {
    let (ft, fiber, along) = balance(m, width, lmt, a, fv, Dual64::new(lm, 1.0));
    (-ft.eps / along.eps, fiber.eps / along.eps, along.re / lm)
}

/// A start in motion (MODEL.md 10): the fiber length at which the force
/// balance holds with the fiber moving at its share of the musculotendon
/// velocity `vmt` (m/s), tendon and fiber sharing it as two springs in
/// series: v = cos(alpha)·KT·vMT/(KT + KM). A fixed point from the rest
/// equilibrium `lm_rest`: each round takes the velocity share at the
/// current length, the force-velocity factor at that velocity (`fv_at(v,
/// lm)`, `None` where the model's relation cannot give it) and the balance
/// with that factor (`balance(fv)`, `None` where it has no root). `None`:
/// the balance cannot carry the velocity (the caller starts at rest).
fn start_in_motion(
    vmt: f64,
    (lm_rest, fv_rest): (f64, f64),
    tolerance: f64,
    stiffness: impl Fn(f64, f64) -> (f64, f64, f64),
    fv_at: impl Fn(f64, f64) -> Option<f64>,
    balance: impl Fn(f64) -> Option<f64>,
) -> Option<f64> {
    let (mut lm, mut fv) = (lm_rest, fv_rest);
    for _ in 0..MOTION_ITERATIONS {
        let (kt, km, cos_a) = stiffness(lm, fv);
        // vAT = K·vMT/KM with K = KT·KM/(KT + KM).
        let v = if kt + km != 0.0 {
            cos_a * kt * vmt / (kt + km)
        } else {
            0.0
        };
        let fv_new = fv_at(v, lm).filter(|f| f.is_finite())?;
        let lm_new = balance(fv_new).filter(|l| l.is_finite())?;
        let settled = (lm_new - lm).abs() <= tolerance && (fv_new - fv).abs() <= 1e-12;
        (lm, fv) = (lm_new, fv_new);
        if settled {
            return Some(lm);
        }
    }
    None
}

/// Muscle `m`'s fiber length at a start in motion with musculotendon
/// velocity `vmt` (m/s), from its rest equilibrium `lm_rest` (MODEL.md 10),
/// in the muscle model `p` chooses; `None` where the balance cannot carry
/// the velocity.
fn moving_fiber_length(
    p: &ModelParams,
    m: &MuscleParams,
    (lmt, vmt): (f64, f64),
    a: f64,
    lm_rest: f64,
) -> Option<f64> {
    let tolerance = 1e-12 * m.optimal_fiber_length;
    match p.muscle_model {
        MuscleModel::Thesis => {
            let width = p.constants.width;
            let v0 = p.constants.vmax * m.optimal_fiber_length;
            start_in_motion(
                vmt,
                (lm_rest, force_velocity_at_rest()),
                tolerance,
                |lm, fv| series_stiffness(m, width, lmt, a, fv, lm),
                // The dynamics' force-velocity argument lives in [0.01, 1.79]
                // (MODEL.md 7): a velocity beyond it cannot be carried.
                |v, _| Some(force_velocity(v, v0)).filter(|f| (0.01..=1.79).contains(f)),
                |fv| match equilibrium_fiber_length(m, width, lmt, a, fv) {
                    (lm, FiberStart::Equilibrium) => Some(lm),
                    _ => None,
                },
            )
        }
        MuscleModel::Thelen2003 => start_in_motion(
            vmt,
            (lm_rest, 1.0),
            tolerance,
            |lm, fv| thelen2003::series_stiffness(m, &p.thelen, lmt, a, fv, lm),
            |v, lm| thelen2003::force_velocity_at(m, &p.thelen, a, lm, v),
            |fv| {
                let e = thelen2003::equilibrium(m, &p.thelen, lmt, a, fv);
                (e.status == EquilibriumStatus::Converged).then_some(e.fiber_length)
            },
        ),
    }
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
        let (lmt, slope) = m
            .path
            .length_and_slope::<f64>(p.initial_angle, &p.angle_range);
        let (lm, start) = match (p.control_mode, p.fiber_init) {
            // OpenSim's own equilibrium (Model::equilibrateMuscles).
            _ if p.muscle_model == MuscleModel::Thelen2003
                && p.fiber_init == FiberInit::Equilibrium =>
            {
                let e = thelen2003::equilibrium(m, &p.thelen, lmt, a, 1.0);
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
                equilibrium_fiber_length(m, p.constants.width, lmt, a, force_velocity_at_rest())
            }
            (ControlMode::Musculotendon, FiberInit::TendonForce) => (
                fiber_length_from_tendon_force(m, lmt, m.initial_tendon_force),
                FiberStart::FromTendonForce,
            ),
        };
        // A start in motion (MODEL.md 10): vMT = (dlMT/dtheta)·omega0 = -r·omega0.
        let vmt = slope * p.initial_angular_velocity;
        let moving = p.control_mode == ControlMode::Musculotendon
            && p.fiber_init == FiberInit::Equilibrium
            && start == FiberStart::Equilibrium
            && vmt != 0.0;
        let (lm, start) = if moving {
            match moving_fiber_length(p, m, (lmt, vmt), a, lm) {
                Some(lm) => (lm, FiberStart::Equilibrium),
                None => (lm, FiberStart::AtRestInstead),
            }
        } else {
            (lm, start)
        };
        y[activation_index(i)] = a;
        y[fiber_length_index(i)] = lm;
        starts.push(start);
    }
    (y, starts)
}
