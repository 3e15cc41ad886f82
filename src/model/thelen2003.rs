//! OpenSim 4.6's `Thelen2003Muscle`, as OpenSim computes it (issue 4).
//!
//! This is the second muscle model of the FMU: the same musculotendon unit
//! as [`crate::model::muscle`] (fiber length and activation as states, elastic
//! tendon, constant-width pennation, the geometry of MODEL.md 3), but with
//! every curve, the activation dynamics and the handling of the singular
//! cases taken from OpenSim's source rather than from the thesis:
//!
//! - `OpenSim/Actuators/Thelen2003Muscle.cpp`: `calcfal`, `calcfpe`,
//!   `calcfse`, `calcdlceN` (the force-velocity relation solved for the
//!   fiber velocity, with its linear extrapolation), `calcMuscleLengthInfo`,
//!   `calcFiberVelocityInfo` (including `isFiberStateClamped`),
//!   `calcMuscleDynamicsInfo`, `initMuscleState` and
//!   `computeInitialFiberEquilibrium`;
//! - `OpenSim/Simulation/Model/MuscleFixedWidthPennationModel.cpp`: the
//!   minimum fiber length, `clampFiberLength`, `calcPennationAngle`,
//!   `calcTendonLength`;
//! - `OpenSim/Simulation/Model/MuscleFirstOrderActivationDynamicModel.cpp`:
//!   `clampActivation`, `calcDerivative`.
//!
//! Like [`crate::model::muscle::musculotendon`], the functions are generic over
//! [`Scalar`], so dual numbers give the exact Jacobian. Branches compare real
//! parts; a clamped quantity is a constant (derivative 0), as it is in OpenSim.
//!
//! Conventions are those of MODEL.md 1 (lengthening positive, r = -dlMT/dθ,
//! moments dorsiflexion positive), which are also OpenSim's: a
//! `FunctionBasedPath` with length lMT(q) applies the generalized force
//! -FT·dlMT/dq to its coordinate.

use crate::model::geometry::AngleRange;
use crate::model::mtu::{Guards, MuscleModel, MuscleParams, MuscleState, ACTIVATION_SWITCHES};
use crate::model::scalar::{c, max_re, Scalar};

/// The properties of OpenSim's `Thelen2003Muscle` that the ankle uses, named
/// as in OpenSim. [`Default`] gives the values gait2392 sets for the four
/// ankle muscles (issue 4), which differ from OpenSim's constructor defaults
/// (FmaxTendonStrain 0.04, KshapeActive 0.45, KshapePassive 5, Af 0.25,
/// Flen 1.4, time constants 0.015/0.05 s).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ThelenParams {
    /// Tendon strain at F0 (`FmaxTendonStrain`).
    pub fmax_tendon_strain: f64,
    /// Passive fiber strain at F0 (`FmaxMuscleStrain`).
    pub fmax_muscle_strain: f64,
    /// Width of the Gaussian active force-length curve (`KshapeActive`).
    pub kshape_active: f64,
    /// Exponential shape factor of the passive curve (`KshapePassive`).
    pub kshape_passive: f64,
    /// Force-velocity shape factor (`Af`).
    pub af: f64,
    /// Maximum normalized lengthening force (`Flen`).
    pub flen: f64,
    /// Fraction of the eccentric asymptote a·fal·Flen beyond which the
    /// force-velocity curve is continued linearly (`fv_linear_extrap_threshold`).
    pub fv_linear_extrap_threshold: f64,
    /// `activation_time_constant` in s.
    pub activation_time_constant: f64,
    /// `deactivation_time_constant` in s.
    pub deactivation_time_constant: f64,
    /// `minimum_activation`: activation and excitation are clamped to
    /// [minimum_activation, 1].
    pub minimum_activation: f64,
    /// `max_contraction_velocity` in optimal fiber lengths per second.
    pub max_contraction_velocity: f64,
    /// `maximum_pennation_angle` in rad; fixes the minimum fiber length.
    pub maximum_pennation_angle: f64,
}

impl Default for ThelenParams {
    fn default() -> Self {
        ThelenParams {
            fmax_tendon_strain: 0.033,
            fmax_muscle_strain: 0.6,
            kshape_active: 0.5,
            kshape_passive: 4.0,
            af: 0.3,
            flen: 1.8,
            fv_linear_extrap_threshold: 0.95,
            activation_time_constant: 0.01,
            deactivation_time_constant: 0.04,
            minimum_activation: 0.01,
            max_contraction_velocity: 10.0,
            maximum_pennation_angle: 0.1f64.acos(),
        }
    }
}

/// A property value OpenSim rejects (`Thelen2003Muscle::
/// extendFinalizeFromProperties` and the pennation and activation models').
#[derive(Clone, Debug, PartialEq)]
pub struct InvalidProperty {
    /// The OpenSim property name.
    pub name: &'static str,
    pub value: f64,
    pub requirement: &'static str,
}

impl std::fmt::Display for InvalidProperty {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} = {} is invalid: {}",
            self.name, self.value, self.requirement
        )
    }
}

impl ThelenParams {
    /// The checks OpenSim makes when the model is finalized
    /// (`Thelen2003Muscle::extendFinalizeFromProperties`,
    /// `MuscleFixedWidthPennationModel::extendFinalizeFromProperties`,
    /// `MuscleFirstOrderActivationDynamicModel::extendFinalizeFromProperties`),
    /// plus finiteness.
    pub fn validate(&self) -> Result<(), InvalidProperty> {
        let bad = |name, value, requirement| {
            Err(InvalidProperty {
                name,
                value,
                requirement,
            })
        };
        for (name, v) in [
            ("FmaxTendonStrain", self.fmax_tendon_strain),
            ("FmaxMuscleStrain", self.fmax_muscle_strain),
            ("KshapeActive", self.kshape_active),
            ("KshapePassive", self.kshape_passive),
            ("Af", self.af),
            ("activation_time_constant", self.activation_time_constant),
            (
                "deactivation_time_constant",
                self.deactivation_time_constant,
            ),
            ("max_contraction_velocity", self.max_contraction_velocity),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(name, v, "must be finite and > 0");
            }
        }
        if !(self.flen.is_finite() && self.flen > 1.0) {
            return bad("Flen", self.flen, "must be > 1");
        }
        let t = self.fv_linear_extrap_threshold;
        if !(t.is_finite() && t > 1.0 / self.flen) {
            return bad("fv_linear_extrap_threshold", t, "must be > 1/Flen");
        }
        let m = self.minimum_activation;
        if !(m.is_finite() && (0.01..1.0).contains(&m)) {
            return bad("minimum_activation", m, "must be in [0.01, 1)");
        }
        let p = self.maximum_pennation_angle;
        if !(p.is_finite() && (0.0..=std::f64::consts::FRAC_PI_2).contains(&p)) {
            return bad("maximum_pennation_angle", p, "must be in [0, pi/2]");
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------
// Curves
// ---------------------------------------------------------------------------

/// Active force-length multiplier, `Thelen2003Muscle::calcfal`:
/// fal(l) = exp(-(l - 1)²/KshapeActive), l = LM/L0.
pub fn active_force_length<S: Scalar>(l: S, p: &ThelenParams) -> S {
    let x = l - 1.0;
    (-(x * x) / p.kshape_active).exp()
}

/// Passive force-length multiplier, `Thelen2003Muscle::calcfpe`:
/// fpe(l) = (exp(KshapePassive·(l - 1)/FmaxMuscleStrain) - 1)/(exp(KshapePassive) - 1)
/// for l > 1, else 0.
pub fn passive_force_length<S: Scalar>(l: S, p: &ThelenParams) -> S {
    if l.re() > 1.0 {
        let k = p.kshape_passive;
        (((l - 1.0) * (k / p.fmax_muscle_strain)).exp() - 1.0) / (k.exp() - 1.0)
    } else {
        c(0.0)
    }
}

/// The tendon curve's constants (`Thelen2003Muscle::calcfse`): toe shape
/// kToe = 3, force at the end of the toe region Ftoe = 0.33, and the exact
/// toe strain eToe = 99·e0·e³/(166·e³ - 67) and linear stiffness
/// klin = 0.67/(e0 - eToe) that make the curve pass through (e0, 1) with a
/// continuous slope (OpenSim's comment: the paper's eToe = 0.609·e0 is a
/// rounded value of this).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TendonCurve {
    pub k_toe: f64,
    pub f_toe: f64,
    pub e_toe: f64,
    pub k_lin: f64,
}

impl TendonCurve {
    pub fn of(p: &ThelenParams) -> Self {
        let e0 = p.fmax_tendon_strain;
        let t1 = 3.0f64.exp();
        let e_toe = (99.0 * e0 * t1) / (166.0 * t1 - 67.0);
        TendonCurve {
            k_toe: 3.0,
            f_toe: 33.0 / 100.0,
            e_toe,
            k_lin: (67.0 / 100.0) / (e0 - e_toe),
        }
    }
}

/// Normalized tendon force fse(strain), `Thelen2003Muscle::calcfse` with
/// x = lT/lts - 1: 0 for x <= 0; Ftoe/(exp(kToe) - 1)·(exp(kToe·x/eToe) - 1)
/// in the toe region 0 < x <= eToe; klin·(x - eToe) + Ftoe beyond.
pub fn tendon_force_strain<S: Scalar>(strain: S, p: &ThelenParams) -> S {
    let t = TendonCurve::of(p);
    let x = strain.re();
    if x > t.e_toe {
        (strain - t.e_toe) * t.k_lin + t.f_toe
    } else if x > 0.0 {
        ((strain * (t.k_toe / t.e_toe)).exp() - 1.0) * (t.f_toe / (t.k_toe.exp() - 1.0))
    } else {
        c(0.0)
    }
}

/// The normalized fiber velocity dLM/dt/(vmax·L0) at which the fiber
/// develops the active force `fm` = a·fal·fv (normalized by F0), for
/// activation `a` and active force-length value `fal`:
/// `Thelen2003Muscle::calcdlceN`, Thelen (2003) equations 6 and 7 as OpenSim
/// writes them, with the activation-dependent maximum velocity (0.25 + 0.75·a).
///
/// Inside 0 < fm < threshold·a·fal·Flen the curve is used as is
/// (concentric for fm <= a·fal, eccentric above); outside it is continued
/// linearly with the value and slope at the nearer end (fm = 0, or
/// fm = threshold·a·fal·Flen). The second return value says whether the
/// linear extrapolation acted.
pub fn fiber_velocity_normalized<S: Scalar>(a: S, fal: S, fm: S, p: &ThelenParams) -> (S, bool) {
    let af = p.af;
    let flen = p.flen;
    let afl = a * fal;
    let vscale = a * 0.75 + 0.25;
    let asym_e = afl * flen;
    let thresh = p.fv_linear_extrap_threshold;
    // b of Thelen's equation 7 and its derivative with respect to fm, for a
    // force f in the concentric (f <= afl) or the eccentric branch.
    let b_of = |f: S, concentric: bool| -> (S, f64) {
        if concentric {
            (afl + f / af, 1.0 / af)
        } else {
            (
                (afl * flen - f) * ((2.0 + 2.0 / af) / (flen - 1.0)),
                -(2.0 + 2.0 / af) / (flen - 1.0),
            )
        }
    };
    if fm.re() > 0.0 && fm.re() < (asym_e * thresh).re() {
        let (b, _) = b_of(fm, fm.re() <= afl.re());
        (vscale * (fm - afl) / b, false)
    } else {
        let (fm0, concentric) = if fm.re() <= 0.0 {
            (c::<S>(0.0), true)
        } else {
            (asym_e * thresh, false)
        };
        let (b, db) = b_of(fm0, concentric);
        let v0 = vscale * (fm0 - afl) / b;
        let dv_dfm = vscale / b - vscale * (fm0 - afl) / (b * b) * db;
        (v0 + dv_dfm * (fm - fm0), true)
    }
}

// ---------------------------------------------------------------------------
// Activation dynamics
// ---------------------------------------------------------------------------

/// Activation clamped to [minimum_activation, 1]
/// (`MuscleFirstOrderActivationDynamicModel::clampActivation`). OpenSim
/// computes all forces and velocities with this clamped value; the state
/// itself is not clamped.
pub fn clamp_activation<S: Scalar>(a: S, p: &ThelenParams) -> S {
    let lo = p.minimum_activation;
    if a.re() < lo {
        c(lo)
    } else if a.re() > 1.0 {
        c(1.0)
    } else {
        a
    }
}

/// da/dt as OpenSim computes it (`Thelen2003Muscle::calcActivationRate` ->
/// `MuscleFirstOrderActivationDynamicModel::calcDerivative`): excitation and
/// activation are clamped to [minimum_activation, 1], then
/// da/dt = (u - a)/tau with tau = Tact·(0.5 + 1.5·a) when u > a, else
/// tau = Tdeact/(0.5 + 1.5·a). The steady state for a constant u is
/// a = clamp(u).
pub fn activation_rate<S: Scalar>(u: S, a: S, p: &ThelenParams) -> S {
    let u = clamp_activation(u, p);
    let a = clamp_activation(a, p);
    let k = a * 1.5 + 0.5;
    let tau = if u.re() > a.re() {
        k * p.activation_time_constant
    } else {
        k.recip() * p.deactivation_time_constant
    };
    (-a + u) / tau
}

/// d(activation_rate)/du at excitation `u` and activation `a`: 1/tau inside
/// the excitation's clamp range, 0 where the clamp holds it. (Where u crosses
/// a, tau switches; the derivative is that of the side `u` is on.)
pub fn activation_rate_du(u: f64, a: f64, p: &ThelenParams) -> f64 {
    let lo = p.minimum_activation;
    if u < lo || u > 1.0 {
        return 0.0;
    }
    let a = clamp_activation(a, p);
    let k = a * 1.5 + 0.5;
    let tau = if u > a {
        k * p.activation_time_constant
    } else {
        p.deactivation_time_constant / k
    };
    1.0 / tau
}

/// The activation a constant excitation settles to under [`activation_rate`].
pub fn steady_state_activation(u: f64, p: &ThelenParams) -> f64 {
    u.clamp(p.minimum_activation, 1.0)
}

// ---------------------------------------------------------------------------
// Pennation (MuscleFixedWidthPennationModel)
// ---------------------------------------------------------------------------

/// The fixed-width pennation model of one muscle
/// (`MuscleFixedWidthPennationModel::extendFinalizeFromProperties`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pennation {
    /// Pennation angle at optimal fiber length, rad.
    pub optimal_angle: f64,
    /// Maximum pennation angle, rad.
    pub maximum_angle: f64,
    /// Parallelogram height h = L0·sin(alpha0).
    pub height: f64,
    /// sin(maximum angle).
    pub maximum_sin: f64,
    /// Minimum fiber length h/sin(maximum angle) (pennated), or 0.01·L0
    /// (straight: maximum angle 0).
    pub minimum_fiber_length: f64,
}

impl Pennation {
    pub fn of(m: &MuscleParams, p: &ThelenParams) -> Self {
        let l0 = m.optimal_fiber_length;
        let a0 = m.optimal_pennation_angle;
        let h = l0 * a0.sin();
        let max_sin = p.maximum_pennation_angle.sin();
        // SimTK::SignificantReal = Eps^(7/8) ~ 1.8e-14.
        let min_len = if p.maximum_pennation_angle > SIGNIFICANT_REAL {
            h / max_sin
        } else {
            0.01 * l0
        };
        Pennation {
            optimal_angle: a0,
            maximum_angle: p.maximum_pennation_angle,
            height: h,
            maximum_sin: max_sin,
            minimum_fiber_length: min_len,
        }
    }

    /// `clampFiberLength`: max(minimum fiber length, lm).
    pub fn clamp_fiber_length<S: Scalar>(&self, lm: S) -> S {
        max_re(lm, self.minimum_fiber_length)
    }

    /// `calcPennationAngle`: asin(h/lm), or the maximum angle at and below
    /// the minimum length; 0 for a straight muscle.
    pub fn angle<S: Scalar>(&self, lm: S) -> S {
        if self.optimal_angle > f64::EPSILON {
            if lm.re() > self.minimum_fiber_length {
                let s = lm.recip() * self.height;
                if s.re() < self.maximum_sin {
                    s.asin()
                } else {
                    c(self.maximum_angle)
                }
            } else {
                c(self.maximum_angle)
            }
        } else {
            c(0.0)
        }
    }
}

/// SimTK::SignificantReal for double: Eps^(7/8).
const SIGNIFICANT_REAL: f64 = 1.8189894035458565e-14;

// ---------------------------------------------------------------------------
// The musculotendon unit
// ---------------------------------------------------------------------------

/// The muscle as OpenSim computes it for activation `a`, fiber length `lm`
/// (both the raw states) and joint angle `theta`: `calcMuscleLengthInfo`,
/// `calcFiberVelocityInfo` and `calcMuscleDynamicsInfo` of
/// `Thelen2003Muscle`, with lMT and its slope from the muscle's path
/// (MODEL.md 3, the same geometry as the thesis model).
///
/// - The fiber length is clamped to the pennation model's minimum
///   (`clampFiberLength`) before anything is computed from it;
///   `fiber_length` reports the clamped value.
/// - The activation is clamped to [minimum_activation, 1].
/// - fse is the tendon curve at lT = lMT - LM·cos(alpha); the fiber's active
///   force a·fal·fv = fse/cos(alpha) - fpe is turned into dLM/dt by
///   [`fiber_velocity_normalized`] times vmax·L0 (`calcFiberVelocityInfo`);
///   `guards.force_velocity_clamped` reports its linear extrapolation.
/// - While the raw fiber length is at or below the minimum and the computed
///   velocity is not positive (`isFiberStateClamped`), dLM/dt = 0 and the
///   active fiber force is 0 (OpenSim sets fv = 1 but zeroes the fiber
///   force in `calcMuscleDynamicsInfo`); `guards.fiber_at_min_length`.
/// - `tendon_force` = fse·F0 always (`computeActuation`), `moment` = r·FT.
pub fn musculotendon<S: Scalar>(
    m: &MuscleParams,
    p: &ThelenParams,
    range: &AngleRange,
    a: S,
    lm: S,
    theta: S,
) -> MuscleState<S> {
    let pen = Pennation::of(m, p);
    let f0 = m.max_isometric_force;
    let l0 = m.optimal_fiber_length;
    let lts = m.tendon_slack_length;

    let (lmt, slope) = m.path.length_and_slope(theta, range);
    let r = -slope;

    // calcMuscleLengthInfo.
    let lmc = pen.clamp_fiber_length(lm);
    let l = lmc / l0;
    let phi = pen.angle(lmc);
    let cos_phi = phi.cos();
    let lt = lmt - lmc * cos_phi;
    let fal = active_force_length(l, p);
    let fpe = passive_force_length(l, p);

    // calcFiberVelocityInfo.
    let ac = clamp_activation(a, p);
    let strain = lt / lts - 1.0;
    let fse = tendon_force_strain(strain, p);
    let afalfv = fse / cos_phi - fpe;
    let (mut dlce_n, extrapolated) = fiber_velocity_normalized(ac, fal, afalfv, p);
    let mut fv = afalfv / (ac * fal);
    let mut guards = Guards {
        force_velocity_clamped: extrapolated,
        fiber_at_min_length: false,
    };
    // isFiberStateClamped: the raw state, not the clamped length; clamped
    // <=> max(LM - LMmin, dlceN) <= 0.
    let rest = (lm.re() - pen.minimum_fiber_length).max(dlce_n.re());
    let clamped = lm.re() <= pen.minimum_fiber_length && dlce_n.re() <= 0.0;
    if clamped {
        dlce_n = c(0.0);
        fv = c(1.0);
        guards.fiber_at_min_length = true;
    }
    let dlce = dlce_n * (p.max_contraction_velocity * l0);

    // calcMuscleDynamicsInfo.
    let active = if clamped { c(0.0) } else { ac * fal * fv * f0 };
    let ft = fse * f0;
    let afl = (ac * fal).re();
    let e_toe = TendonCurve::of(p).e_toe;
    MuscleState {
        mtu_length: lmt,
        moment_arm: r,
        tendon_length: lt,
        fiber_length: lmc,
        fiber_velocity: dlce,
        cos_pennation: cos_phi,
        active_fiber_force: active,
        passive_fiber_force: fpe * f0,
        tendon_force: ft,
        moment: r * ft,
        guards,
        // Slots: the fiber above its minimum length (clampFiberLength and
        // the pennation angle's cap), the passive curve on (l > 1), the
        // tendon taut, the tendon past its toe region, calcdlceN's force
        // above 0, below the extrapolation threshold, eccentric
        // (fm > a·fal), the fiber state not clamped at the minimum.
        switches: [
            lm.re() - pen.minimum_fiber_length,
            l.re() - 1.0,
            strain.re(),
            strain.re() - e_toe,
            afalfv.re(),
            afl * p.flen * p.fv_linear_extrap_threshold - afalfv.re(),
            afalfv.re() - afl,
            rest,
        ],
    }
}

/// OpenSim's Thelen2003Muscle (this module) as a [`MuscleModel`].
#[derive(Clone, Debug, PartialEq)]
pub struct ThelenMuscle {
    pub muscle: MuscleParams,
    pub properties: ThelenParams,
    pub range: AngleRange,
}

impl MuscleModel for ThelenMuscle {
    fn evaluate<S: Scalar>(&self, a: S, lm: S, theta: S, _omega: S) -> MuscleState<S> {
        musculotendon(&self.muscle, &self.properties, &self.range, a, lm, theta)
    }

    fn activation_rate<S: Scalar>(&self, u: S, a: S) -> S {
        activation_rate(u, a, &self.properties)
    }

    /// Slots: the activation above its minimum (clampActivation), the
    /// activating time constant (u > a), the excitation above the minimum
    /// (its clamp). The upper clamps at 1 are not indicators: excitation
    /// and activation reach 1 but never exceed it.
    fn activation_switches(&self, u: f64, a: f64) -> [f64; ACTIVATION_SWITCHES] {
        let lo = self.properties.minimum_activation;
        let (uc, ac) = (u.clamp(lo, 1.0), a.clamp(lo, 1.0));
        [a - lo, uc - ac, u - lo]
    }

    fn fiber_length_is_state(&self) -> bool {
        true
    }
}

// ---------------------------------------------------------------------------
// Initialization
// ---------------------------------------------------------------------------

/// How OpenSim's equilibrium initialization ended (`initMuscleState`'s
/// status).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EquilibriumStatus {
    /// `Success_Converged`.
    Converged,
    /// `Warning_FiberAtLowerBound`: the fiber sits at its minimum length
    /// (OpenSim logs a warning and uses it).
    FiberAtLowerBound,
    /// `Failure_MaxIterationsReached`: OpenSim throws
    /// `MuscleCannotEquilibrate`.
    Failed,
}

/// The result of [`equilibrium`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Equilibrium {
    pub status: EquilibriumStatus,
    /// Fiber length in m (NaN when [`EquilibriumStatus::Failed`]).
    pub fiber_length: f64,
    /// Tendon force in N.
    pub tendon_force: f64,
    /// Remaining force error (fiber force along the tendon minus tendon force) in N.
    pub error: f64,
    pub iterations: usize,
}

/// OpenSim's equilibrium initialization (`Thelen2003Muscle::
/// computeInitialFiberEquilibrium` -> `initMuscleState`, as
/// `Model::equilibrateMuscles` calls it): the fiber length at which
/// (a·fal·fv + fpe)·F0·cos(alpha) = fse·F0 for the force-velocity factor
/// `fv`. At rest fv = 1 (at zero velocity OpenSim's velocity estimate is 0
/// and `calcfvInv` returns exactly 1); a start in motion (MODEL.md 10) gives
/// the fv of the fiber's share of the musculotendon velocity
/// ([`force_velocity_at`], [`series_stiffness`]).
///
/// Same algorithm: start from lT = 1.01·lts (fiber from
/// `MuscleFixedWidthPennationModel::calcFiberLength`), Newton steps on the
/// force error with step halving while the error does not decrease, the
/// fiber length floored at the minimum, tolerance max(1e-8·F0,
/// 10·SignificantReal) N, at most 20 iterations. The activation is used as
/// given (OpenSim passes the unclamped state). The derivative is the exact
/// one (dual numbers), which is the expression OpenSim writes out in
/// `calcDFmATDlce` and `calcDFseDlce`.
pub fn equilibrium(m: &MuscleParams, p: &ThelenParams, lmt: f64, a: f64, fv: f64) -> Equilibrium {
    use num_dual::Dual64;
    let pen = Pennation::of(m, p);
    let f0 = m.max_isometric_force;
    let lts = m.tendon_slack_length;
    let tol = (1e-8 * f0).max(SIGNIFICANT_REAL * 10.0);
    let max_iter = 20;

    // Force error FmAT - Ft and its derivative with respect to lce.
    let ferr = |lce: f64| -> (f64, f64) {
        let (fm_at, ft, _) = balance(&pen, m, p, (lmt, a, fv), Dual64::new(lce, 1.0));
        let e = fm_at - ft;
        (e.re, e.eps)
    };
    let tendon_force = |lce: f64| -> f64 {
        let phi = pen.angle(lce);
        tendon_force_strain((lmt - lce * phi.cos()) / lts - 1.0, p) * f0
    };

    // calcFiberLength(ml, 1.01·lts).
    let at = lmt - 1.01 * lts;
    let min_at = pen.minimum_fiber_length * pen.maximum_angle.cos();
    let mut lce = if at >= min_at {
        (pen.height * pen.height + at * at).sqrt()
    } else {
        pen.minimum_fiber_length
    };
    let (mut err, mut derr) = ferr(lce);
    let mut err_prev = err;
    let mut lce_prev = lce;
    let mut iter = 0;
    while err.abs() > tol && iter < max_iter {
        let slope = derr;
        let mut h = 1.0;
        while err.abs() >= err_prev.abs() {
            let delta = -h * err_prev / slope;
            if delta.abs() > SIGNIFICANT_REAL {
                lce = lce_prev + delta;
            } else {
                lce = lce_prev - delta.signum() * f64::EPSILON.sqrt();
                h = 0.0;
            }
            if lce < pen.minimum_fiber_length {
                lce = pen.minimum_fiber_length;
            }
            (err, derr) = ferr(lce);
            if h <= f64::EPSILON.sqrt() {
                break;
            }
            h *= 0.5;
        }
        err_prev = err;
        lce_prev = lce;
        iter += 1;
    }
    if err.abs() < tol {
        return Equilibrium {
            status: EquilibriumStatus::Converged,
            fiber_length: lce,
            tendon_force: tendon_force(lce),
            error: err,
            iterations: iter,
        };
    }
    if lce <= pen.minimum_fiber_length {
        let lce = pen.minimum_fiber_length;
        return Equilibrium {
            status: EquilibriumStatus::FiberAtLowerBound,
            fiber_length: lce,
            tendon_force: tendon_force(lce),
            error: err,
            iterations: iter,
        };
    }
    Equilibrium {
        status: EquilibriumStatus::Failed,
        fiber_length: f64::NAN,
        tendon_force: f64::NAN,
        error: err,
        iterations: iter,
    }
}

/// The fiber length of [`equilibrium`] at rest (NaN where OpenSim would
/// throw `MuscleCannotEquilibrate`).
pub fn equilibrium_fiber_length(m: &MuscleParams, p: &ThelenParams, lmt: f64, a: f64) -> f64 {
    equilibrium(m, p, lmt, a, 1.0).fiber_length
}

/// The force-velocity factor fv = fm/(a·fal) at which Thelen's relation
/// ([`fiber_velocity_normalized`], OpenSim's `calcdlceN`) gives the fiber
/// velocity `v` (m/s, lengthening positive) at fiber length `lm`, for
/// activation `a` (clamped as the dynamics clamp it): OpenSim's `calcfvInv`.
/// The relation is increasing in fm and continued linearly at both ends,
/// so a root always exists; it is bracketed and bisected to adjacent
/// doubles. `None` where a·fal vanishes (no active force to scale).
pub fn force_velocity_at(
    m: &MuscleParams,
    p: &ThelenParams,
    a: f64,
    lm: f64,
    v: f64,
) -> Option<f64> {
    let pen = Pennation::of(m, p);
    let l0 = m.optimal_fiber_length;
    let ac = clamp_activation(a, p);
    let fal = active_force_length(pen.clamp_fiber_length(lm) / l0, p);
    let afl = ac * fal;
    if !(afl > 1e-12 && v.is_finite()) {
        return None;
    }
    let target = v / (p.max_contraction_velocity * l0);
    let g = |fm: f64| fiber_velocity_normalized(ac, fal, fm, p).0 - target;
    let (mut lo, mut hi) = (0.0, afl * p.flen);
    let mut width = afl;
    while g(lo) > 0.0 {
        lo -= width;
        width *= 2.0;
        if !lo.is_finite() {
            return None;
        }
    }
    width = afl;
    while g(hi) < 0.0 {
        hi += width;
        width *= 2.0;
        if !hi.is_finite() {
            return None;
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if g(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi) / afl)
}

/// The two sides of the force balance at fiber length `x` (a dual number:
/// derivatives with respect to LM), for musculotendon length, activation
/// and force-velocity factor `(lmt, a, fv)`: the fiber's force along the
/// tendon (a·fal·fv + fpe)·F0·cos(alpha), the tendon force fse·F0, and the
/// fiber's length along the tendon LM·cos(alpha) (`initMuscleState`'s
/// expressions).
fn balance(
    pen: &Pennation,
    m: &MuscleParams,
    p: &ThelenParams,
    (lmt, a, fv): (f64, f64, f64),
    x: num_dual::Dual64,
) -> (num_dual::Dual64, num_dual::Dual64, num_dual::Dual64) {
    use num_dual::DualNum;
    let f0 = m.max_isometric_force;
    let cos_phi = pen.angle(x).cos();
    let along = x * cos_phi;
    let tl = -along + lmt;
    let ln = x / m.optimal_fiber_length;
    let fal = active_force_length(ln, p);
    let fpe = passive_force_length(ln, p);
    let fse = tendon_force_strain(tl / m.tendon_slack_length - 1.0, p);
    ((fal * (a * fv) + fpe) * cos_phi * f0, fse * f0, along)
}

/// The two springs in series of a start in motion (MODEL.md 10) at fiber
/// length `lm` with force-velocity factor `fv` held: (KT, KM, cos(alpha)),
/// KT = dFT/dlT the tendon's stiffness, KM = d(FM·cos(alpha))/d(LM·cos(alpha))
/// the fiber's along the tendon, from one dual-number pass of `balance`
/// (lT = lMT - LM·cos(alpha), so dFT/dLM = -KT·d(LM·cos(alpha))/dLM).
pub fn series_stiffness(
    m: &MuscleParams,
    p: &ThelenParams,
    lmt: f64,
    a: f64,
    fv: f64,
    lm: f64,
) -> (f64, f64, f64) {
    let pen = Pennation::of(m, p);
    let (fm_at, ft, along) = balance(&pen, m, p, (lmt, a, fv), num_dual::Dual64::new(lm, 1.0));
    (-ft.eps / along.eps, fm_at.eps / along.eps, along.re / lm)
}
