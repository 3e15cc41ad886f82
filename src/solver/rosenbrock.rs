//! Adaptive Rosenbrock integrator (RODAS4, RODAS3, Rodas5P) for stiff ODEs.
//!
//! # Methods
//!
//! [`Method::Rodas4`] (default): the 6-stage, order-4, L-stable, stiffly
//! accurate Rosenbrock method of E. Hairer and G. Wanner, *Solving Ordinary
//! Differential Equations II*, 2nd ed., Springer 1996, Sects. IV.7 and VI.4
//! (code RODAS), with its embedded order-3 solution. The coefficients are
//! those of Hairer's Fortran code `rodas.f` (subroutine `ROCOE`,
//! `METH = 1`), in the "transformed" form (`a_ij`, `C_ij`, `d_i`) that
//! avoids matrix-vector products with `J`; the same numbers appear in
//! OrdinaryDiffEq.jl (`Rodas4Tableau`, `src/tableaus/rosenbrock_tableaus.jl`).
//!
//! [`Method::Rodas5P`]: the 8-stage, order-5(4) method of G. Steinebach
//! (BIT Numer. Math. 63, 2023), coefficients from OrdinaryDiffEq.jl
//! (`Rodas5PTableau`). It was built to avoid the order reduction RODAS4
//! shows on very stiff components (Prothero-Robinson problem); the tests
//! show the effect on Robertson's problem at tight tolerances.
//!
//! [`Method::Rodas3`]: the 4-stage, order-3(2), L-stable, stiffly accurate
//! method of A. Sandu, J. G. Verwer, J. G. Blom, E. J. Spee, G. R.
//! Carmichael, F. A. Potra, "Benchmarking stiff ODE solvers for atmospheric
//! chemistry problems II: Rosenbrock solvers", Atmospheric Environment 31
//! (1997) 3459 (the coefficients as in KPP's `Rosenbrock` integrator,
//! subroutine `Rodas3`). Its second stage is evaluated at the step's start
//! (`a_2j = 0`, `alpha_2 = 0`), so a step costs `f` at the start plus two
//! more evaluations, against five more for RODAS4. Its order-2 error
//! estimate asks for more steps, though: for the ankle at 1 ms
//! communication steps and tolerance 1e-6, 306 against RODAS4's 208, which
//! is why the FMU keeps RODAS4 (`docs/performance.md`).
//!
//! All three orders are verified by fixed-step convergence tests in
//! `tests/solver_canonical.rs`.
//!
//! One step from `(t, y)` with step `h`, stages `i = 1..s`:
//!
//! ```text
//! u_i  = y + sum_{j<i} a_ij k_j
//! (I/(gamma h) - J) k_i = f(t + alpha_i h, u_i) + sum_{j<i} (C_ij / h) k_j + h d_i f_t
//! ```
//!
//! with `J = df/dy(t, y)`, `f_t = df/dt(t, y)`. Both tableaus are stiffly
//! accurate: `u_s` (the last stage argument) is the embedded solution, the
//! new solution is `y_new = u_s + k_s`, and `k_s` itself is the error
//! estimate. Because the [`StiffSystem`] factors `W = I - gamma h J`, the
//! solver computes `k_i = W^{-1} (gamma h * rhs_i)`.
//!
//! # Step-size control
//!
//! Error norm: weighted RMS of `k_s` with
//! `sc_i = atol_i + rtol * max(|y_i|, |y_new_i|)`. A step is accepted when
//! the norm is `<= 1`. New step `h * clamp(0.9 * err^(-1/(q+1)), 0.2, 6)`,
//! `q` the order of the embedded solution (3 for RODAS4, 4 for Rodas5P);
//! no growth directly after a rejection (as in Hairer's `rodas.f`).
//! Failed factorizations and non-finite stage values reject the step and
//! shrink `h` by the factor 0.2. After a rejection the Jacobian and `f(t, y)`
//! are reused; only `W` is refactored.
//!
//! `f` at the start of each step is evaluated together with the Jacobian
//! ([`StiffSystem::rhs_and_jacobian`]): a system whose Jacobian comes from
//! forward-mode dual numbers has `f` as the values of that pass for free.
//! A stage whose argument is the step's start (`a_ij = 0` for all `j`,
//! `alpha_i = 0`) reuses `f(t, y)` instead of evaluating it again.
//!
//! The initial step, when none is known, comes from the heuristic of
//! Hairer, Nørsett & Wanner, *Solving ODEs I*, Sect. II.4 (`HINIT` in
//! `dopri5.f`).
//!
//! # Allocation and state
//!
//! All workspace is allocated in [`Rosenbrock::new`]; [`Rosenbrock::integrate`]
//! does not allocate. The integrator is plain data (`Clone + PartialEq`), so
//! cloning it together with the model state saves and restores the whole
//! solver state bit-identically (FMI `fmi2GetFMUstate`).

use core::fmt;

use super::StiffSystem;

/// Most stages of any tableau offered here.
const MAX_STAGES: usize = 8;

/// Which Rosenbrock tableau to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Method {
    /// RODAS4 (Hairer & Wanner), order 4(3), 6 stages, L-stable. Shows
    /// order reduction on very stiff components at tight tolerances
    /// (Prothero-Robinson type), see the tests.
    Rodas4,
    /// Rodas5P (Steinebach 2023), order 5(4), 8 stages, L-stable, designed
    /// to avoid the Prothero-Robinson order reduction of RODAS4.
    Rodas5P,
    /// RODAS3 (Sandu et al. 1997), order 3(2), 4 stages of which 3 need a
    /// new `f`, L-stable, stiffly accurate.
    Rodas3,
}

/// Coefficients of a stiffly accurate Rosenbrock method in transformed form.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct Tableau {
    /// Number of stages.
    stages: usize,
    /// Diagonal `gamma`.
    gamma: f64,
    /// `a[i][j]`, j < i: weights of `k_j` in the stage argument `u_i`.
    a: [[f64; MAX_STAGES]; MAX_STAGES],
    /// `c[i][j]`, j < i: weights of `k_j / h` in the stage right-hand side.
    c: [[f64; MAX_STAGES]; MAX_STAGES],
    /// Stage times `t + alpha[i] h`.
    alpha: [f64; MAX_STAGES],
    /// `d[i]`: weights of `h f_t` (`gamma_i` sums of the untransformed method).
    d: [f64; MAX_STAGES],
    /// Order of the method (used by the initial step heuristic).
    order: u32,
    /// Order of the embedded solution (controller exponent `1/(q+1)`).
    embedded_order: u32,
}

impl Tableau {
    /// RODAS4, `rodas.f` `ROCOE` with `METH = 1`.
    ///
    /// Stage 6 of `rodas.f` evaluates `f` at `u_5 + k_5`; that is written
    /// here as `a[5][j] = a[4][j]` for `j < 4` and `a[5][4] = 1`.
    const fn rodas4() -> Self {
        let mut a = [[0.0; MAX_STAGES]; MAX_STAGES];
        let mut c = [[0.0; MAX_STAGES]; MAX_STAGES];
        a[1][0] = 1.544;
        a[2][0] = 0.946_678_528_081_582_6;
        a[2][1] = 0.255_701_169_898_328_4;
        a[3][0] = 3.314_825_187_068_521;
        a[3][1] = 2.896_124_015_972_201;
        a[3][2] = 0.998_641_913_997_781_7;
        a[4][0] = 1.221_224_509_226_641;
        a[4][1] = 6.019_134_481_288_629;
        a[4][2] = 12.537_083_329_320_87;
        a[4][3] = -0.687_886_036_105_895;
        a[5][0] = a[4][0];
        a[5][1] = a[4][1];
        a[5][2] = a[4][2];
        a[5][3] = a[4][3];
        a[5][4] = 1.0;

        c[1][0] = -5.6688;
        c[2][0] = -2.430_093_356_833_875;
        c[2][1] = -0.206_359_915_709_191_5;
        c[3][0] = -0.107_352_905_815_137_5;
        c[3][1] = -9.594_562_251_023_355;
        c[3][2] = -20.470_286_148_096_16;
        c[4][0] = 7.496_443_313_967_647;
        c[4][1] = -10.246_804_314_643_52;
        c[4][2] = -33.999_903_528_199_05;
        c[4][3] = 11.708_908_932_061_6;
        c[5][0] = 8.083_246_795_921_522;
        c[5][1] = -7.981_132_988_064_893;
        c[5][2] = -31.521_594_328_743_71;
        c[5][3] = 16.319_305_431_231_36;
        c[5][4] = -6.058_818_238_834_054;

        Self {
            stages: 6,
            gamma: 0.25,
            a,
            c,
            alpha: [0.0, 0.386, 0.21, 0.63, 1.0, 1.0, 0.0, 0.0],
            d: [0.25, -0.1043, 0.1035, -0.0362, 0.0, 0.0, 0.0, 0.0],
            order: 4,
            embedded_order: 3,
        }
    }

    /// RODAS3, KPP `Rodas3`: `a_31 = a_41 = 2`, `a_43 = 1`; `C_21 = 4`,
    /// `C_31 = C_41 = 1`, `C_32 = C_42 = -1`, `C_43 = -8/3`; `gamma = 1/2`;
    /// nodes `(0, 0, 1, 1)`; `d = (1/2, 3/2, 0, 0)`. The new solution
    /// `M = (2, 0, 1, 1)` is `u_4 + k_4` and the error estimate `E = (0, 0,
    /// 0, 1)` is `k_4`, the stiffly accurate form this solver assumes.
    const fn rodas3() -> Self {
        let mut a = [[0.0; MAX_STAGES]; MAX_STAGES];
        let mut c = [[0.0; MAX_STAGES]; MAX_STAGES];
        a[2][0] = 2.0;
        a[3][0] = 2.0;
        a[3][2] = 1.0;
        c[1][0] = 4.0;
        c[2][0] = 1.0;
        c[2][1] = -1.0;
        c[3][0] = 1.0;
        c[3][1] = -1.0;
        c[3][2] = -8.0 / 3.0;
        Self {
            stages: 4,
            gamma: 0.5,
            a,
            c,
            alpha: [0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0],
            d: [0.5, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            order: 3,
            embedded_order: 2,
        }
    }

    /// Whether stage `i`'s argument is the step's start `(t, y)`, so that
    /// `f(t, y)` serves it (stage 1 always; stage 2 of RODAS3).
    fn stage_at_start(&self, i: usize) -> bool {
        let mut j = 0;
        while j < i {
            if self.a[i][j] != 0.0 {
                return false;
            }
            j += 1;
        }
        self.alpha[i] == 0.0
    }

    /// Rodas5P: G. Steinebach, "Construction of Rosenbrock-Wanner method
    /// Rodas5P and numerical benchmarks within the Julia Differential
    /// Equations package", BIT Numer. Math. 63 (2023) 27. Coefficients as in
    /// OrdinaryDiffEq.jl `Rodas5PTableau`; stages 7 and 8 evaluate at
    /// `u_6 + k_6` and `u_7 + k_7` (written as rows of `a` here), the new
    /// solution is `u_8 + k_8`, the error estimate `k_8`.
    const fn rodas5p() -> Self {
        let mut a = [[0.0; MAX_STAGES]; MAX_STAGES];
        let mut c = [[0.0; MAX_STAGES]; MAX_STAGES];
        a[1][0] = 3.0;
        a[2][0] = 2.849_394_379_747_939;
        a[2][1] = 0.458_422_422_044_639_23;
        a[3][0] = -6.954_028_509_809_101;
        a[3][1] = 2.489_845_061_869_568;
        a[3][2] = -10.358_996_098_473_584;
        a[4][0] = 2.802_998_627_562_896_4;
        a[4][1] = 0.507_246_473_622_820_6;
        a[4][2] = -0.398_831_254_177_052_4;
        a[4][3] = -0.047_211_872_304_046_41;
        a[5][0] = -7.502_846_399_306_121;
        a[5][1] = 2.561_846_144_803_919;
        a[5][2] = -11.627_539_656_261_098;
        a[5][3] = -0.182_687_676_599_422_56;
        a[5][4] = 0.030_198_172_008_377_946;
        let mut j = 0;
        while j < 5 {
            a[6][j] = a[5][j];
            a[7][j] = a[5][j];
            j += 1;
        }
        a[6][5] = 1.0;
        a[7][5] = 1.0;
        a[7][6] = 1.0;

        c[1][0] = -14.155_112_264_123_755;
        c[2][0] = -17.972_960_358_859_52;
        c[2][1] = -2.859_693_295_451_294;
        c[3][0] = 147.121_502_757_117_16;
        c[3][1] = -1.412_214_027_182_13;
        c[3][2] = 71.689_402_513_023_58;
        c[4][0] = 165.435_170_248_716_76;
        c[4][1] = -0.459_282_345_649_112_6;
        c[4][2] = 42.909_383_369_586_03;
        c[4][3] = -5.961_986_721_573_306;
        c[5][0] = 24.854_864_614_690_072;
        c[5][1] = -3.000_922_700_283_218_6;
        c[5][2] = 47.493_111_002_076_8;
        c[5][3] = 5.581_419_782_155_812_5;
        c[5][4] = -0.661_069_182_524_947_1;
        c[6][0] = 30.912_732_140_285_99;
        c[6][1] = -3.120_824_334_993_797_4;
        c[6][2] = 77.799_546_460_708_92;
        c[6][3] = 34.286_460_282_947_83;
        c[6][4] = -19.097_331_116_725_623;
        c[6][5] = -28.087_943_162_872_662;
        c[7][0] = 37.802_771_233_905_63;
        c[7][1] = -3.257_196_902_907_227_6;
        c[7][2] = 112.269_188_494_963_27;
        c[7][3] = 66.934_723_124_404_7;
        c[7][4] = -40.066_189_370_910_02;
        c[7][5] = -54.667_802_628_779_68;
        c[7][6] = -9.488_616_523_096_27;

        Self {
            stages: 8,
            gamma: 0.211_937_563_194_290_14,
            a,
            c,
            alpha: [
                0.0,
                0.635_812_689_582_870_4,
                0.409_579_839_339_753_5,
                0.976_930_672_506_071_6,
                0.428_840_360_955_866_4,
                1.0,
                1.0,
                1.0,
            ],
            d: [
                0.211_937_563_194_290_14,
                -0.423_875_126_388_580_27,
                -0.338_462_712_623_592_4,
                1.804_645_287_288_273_4,
                2.325_825_639_765_069,
                0.0,
                0.0,
                0.0,
            ],
            order: 5,
            embedded_order: 4,
        }
    }

    /// The method's tableau, built at compile time.
    fn for_method(m: Method) -> &'static Self {
        const RODAS4: Tableau = Tableau::rodas4();
        const RODAS5P: Tableau = Tableau::rodas5p();
        const RODAS3: Tableau = Tableau::rodas3();
        match m {
            Method::Rodas4 => &RODAS4,
            Method::Rodas5P => &RODAS5P,
            Method::Rodas3 => &RODAS3,
        }
    }
}

impl Default for Tableau {
    fn default() -> Self {
        *Tableau::for_method(Method::Rodas4)
    }
}

/// Why [`Rosenbrock::integrate`] stopped before `t_end`.
///
/// In every case the state vector holds the last accepted state (finite),
/// and `t` is the time it belongs to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SolverError {
    /// The step size needed fell below `Settings::h_min` (or below the
    /// resolution of `t`). Typical for a blow-up or a singularity.
    StepSizeTooSmall {
        /// Time reached.
        t: f64,
        /// The rejected step size.
        h: f64,
    },
    /// `Settings::max_steps` steps (accepted plus rejected) were taken in
    /// this call without reaching `t_end`.
    TooManySteps {
        /// Time reached.
        t: f64,
    },
    /// `f` is not finite at the accepted starting state of a call, so no
    /// step can start (the state is left as given).
    NonFiniteRhs {
        /// Time of the state.
        t: f64,
    },
    /// The arguments or settings are unusable (dimension mismatch, `t_end <
    /// t`, non-finite times or states, non-positive tolerances). Nothing was
    /// changed.
    InvalidInput(&'static str),
}

impl SolverError {
    /// Time the state vector belongs to, when the error occurred during
    /// integration (`None` for [`SolverError::InvalidInput`]).
    pub fn time_reached(&self) -> Option<f64> {
        match *self {
            SolverError::StepSizeTooSmall { t, .. }
            | SolverError::TooManySteps { t }
            | SolverError::NonFiniteRhs { t } => Some(t),
            SolverError::InvalidInput(_) => None,
        }
    }
}

impl fmt::Display for SolverError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SolverError::StepSizeTooSmall { t, h } => {
                write!(f, "step size too small at t = {t:e} (h = {h:e})")
            }
            SolverError::TooManySteps { t } => {
                write!(f, "too many steps in one call, stopped at t = {t:e}")
            }
            SolverError::NonFiniteRhs { t } => {
                write!(f, "right-hand side not finite at t = {t:e}")
            }
            SolverError::InvalidInput(why) => write!(f, "invalid solver input: {why}"),
        }
    }
}

impl std::error::Error for SolverError {}

/// Solver settings. Public fields; they are checked at each
/// [`Rosenbrock::integrate`] call.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Settings {
    /// Tableau.
    pub method: Method,
    /// Relative tolerance (> 0).
    pub rtol: f64,
    /// Absolute tolerance per component (each > 0), length = dimension.
    pub atol: Vec<f64>,
    /// Maximum number of step attempts (accepted + rejected) per
    /// `integrate` call.
    pub max_steps: usize,
    /// Smallest admissible step size (>= 0). Below it the call fails with
    /// [`SolverError::StepSizeTooSmall`]. Independently of this, a step that
    /// no longer changes `t` in floating point also fails.
    pub h_min: f64,
    /// Largest step size (> 0, may be infinite).
    pub h_max: f64,
    /// Testing aid: take steps of exactly this size (the last one of a call
    /// shortened) without error control. A step that fails (singular `W`,
    /// non-finite stages) returns [`SolverError::StepSizeTooSmall`].
    pub fixed_step: Option<f64>,
}

impl Settings {
    /// Defaults for `dim` states with scalar tolerances: RODAS4,
    /// `max_steps = 100_000`, `h_min = 0`, `h_max = inf`, adaptive.
    pub fn new(dim: usize, rtol: f64, atol: f64) -> Self {
        Self {
            method: Method::Rodas4,
            rtol,
            atol: vec![atol; dim],
            max_steps: 100_000,
            h_min: 0.0,
            h_max: f64::INFINITY,
            fixed_step: None,
        }
    }

    fn check(&self, dim: usize) -> Result<(), SolverError> {
        if self.atol.len() != dim {
            return Err(SolverError::InvalidInput("atol length differs from dim"));
        }
        if !(self.rtol > 0.0 && self.rtol.is_finite()) {
            return Err(SolverError::InvalidInput("rtol must be finite and > 0"));
        }
        if !self.atol.iter().all(|a| *a > 0.0 && a.is_finite()) {
            return Err(SolverError::InvalidInput("atol must be finite and > 0"));
        }
        if !(self.h_min >= 0.0 && self.h_min.is_finite()) {
            return Err(SolverError::InvalidInput("h_min must be finite and >= 0"));
        }
        if self.h_max.is_nan() || self.h_max <= 0.0 {
            return Err(SolverError::InvalidInput("h_max must be > 0"));
        }
        if let Some(h) = self.fixed_step {
            if !(h > 0.0 && h.is_finite()) {
                return Err(SolverError::InvalidInput(
                    "fixed_step must be finite and > 0",
                ));
            }
        }
        Ok(())
    }
}

/// Work counters, cumulative over calls until [`Rosenbrock::reset_stats`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Stats {
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected steps (error test failed, singular `W`, or non-finite values).
    pub rejected: u64,
    /// Evaluations of `f` on their own: stages and the initial-step
    /// heuristic. `f` at the start of each step comes with the Jacobian
    /// ([`StiffSystem::rhs_and_jacobian`]) and is counted there.
    pub rhs_evals: u64,
    /// Jacobian evaluations (each with `f` at the same point).
    pub jacobian_evals: u64,
    /// Factorizations of `W` (attempted).
    pub factorizations: u64,
    /// Linear solves with `W`.
    pub linear_solves: u64,
}

/// Adaptive Rosenbrock integrator (RODAS4 / RODAS3 / Rodas5P) with preallocated workspace.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Rosenbrock {
    settings: Settings,
    /// The tableau of `tab_method`: constant data, so it is not part of the
    /// serialized state; rebuilt from `settings.method` when they differ.
    #[serde(skip)]
    tab: Tableau,
    #[serde(skip)]
    tab_method: Option<Method>,
    dim: usize,
    /// Step size proposed for the next step (un-shortened); `None` before the
    /// first step or after [`Rosenbrock::reset`].
    h_next: Option<f64>,
    stats: Stats,
    // Workspace, each `dim` long except `k` (`MAX_STAGES * dim`).
    f0: Vec<f64>,
    dfdt: Vec<f64>,
    k: Vec<f64>,
    u: Vec<f64>,
    fu: Vec<f64>,
    y_new: Vec<f64>,
    /// Event indicators at the step's start, at the end of the located
    /// step's lower bracket, and at a trial end ([`StiffSystem::event_count`]
    /// long; sized on the first call).
    #[serde(skip)]
    z0: Vec<f64>,
    #[serde(skip)]
    z_lo: Vec<f64>,
    #[serde(skip)]
    z_hi: Vec<f64>,
    #[serde(skip)]
    z_try: Vec<f64>,
    /// Per indicator: whether its crossings are no longer located in this
    /// call, because the state slides along its switching surface (see
    /// [`Rosenbrock::integrate`], "Sliding modes"). Cleared at the start of
    /// every call, so it is scratch, not state.
    #[serde(skip)]
    sliding: Vec<bool>,
    /// Indicators found sliding, cumulative (see `sliding`).
    #[serde(skip)]
    sliding_detected: u64,
    /// Step-size brackets narrowed to an event, cumulative.
    #[serde(skip)]
    events_located: u64,
    /// The last [`RECENT_EVENTS`] located events, by count modulo the
    /// length: the time the step ended at and the index of the indicator
    /// that changed sign (a fixed ring, so that recording never allocates).
    #[serde(skip)]
    recent_events: [(f64, usize); RECENT_EVENTS],
}

/// Outcome of one step attempt.
enum Attempt {
    /// Error norm (may exceed 1); `y_new` holds the candidate.
    Done(f64),
    /// Singular `W` or non-finite stage values.
    Failed,
}

impl Rosenbrock {
    /// Integrator for `dim` states. Allocates all workspace.
    pub fn new(dim: usize, settings: Settings) -> Self {
        let tab = *Tableau::for_method(settings.method);
        Self {
            tab_method: Some(settings.method),
            settings,
            tab,
            dim,
            h_next: None,
            stats: Stats::default(),
            f0: vec![0.0; dim],
            dfdt: vec![0.0; dim],
            k: vec![0.0; MAX_STAGES * dim],
            u: vec![0.0; dim],
            fu: vec![0.0; dim],
            y_new: vec![0.0; dim],
            z0: Vec::new(),
            z_lo: Vec::new(),
            z_hi: Vec::new(),
            z_try: Vec::new(),
            sliding: Vec::new(),
            sliding_detected: 0,
            events_located: 0,
            recent_events: [(0.0, 0); RECENT_EVENTS],
        }
    }

    /// Number of states.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Whether the workspace sizes agree with the dimension and the step
    /// proposal is usable: the check a deserialized integrator must pass.
    pub fn is_consistent(&self) -> bool {
        let n = self.dim;
        [&self.f0, &self.dfdt, &self.u, &self.fu, &self.y_new]
            .iter()
            .all(|v| v.len() == n)
            && self.k.len() == MAX_STAGES * n
            && self.settings.atol.len() == n
            && self.h_next.is_none_or(|h| h.is_finite() && h > 0.0)
    }

    /// Current settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Mutable settings (validated at the next `integrate`). Changing
    /// `method` takes effect at the next `integrate`.
    pub fn settings_mut(&mut self) -> &mut Settings {
        &mut self.settings
    }

    /// Work counters.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Zero the work counters.
    pub fn reset_stats(&mut self) {
        self.stats = Stats::default();
    }

    /// Step size that the next step will try (`None`: not yet known; the
    /// initial-step heuristic will run).
    pub fn step_proposal(&self) -> Option<f64> {
        self.h_next
    }

    /// Override the next step size (`None` or a non-positive value: use the
    /// heuristic).
    pub fn set_step_proposal(&mut self, h: Option<f64>) {
        self.h_next = h.filter(|h| *h > 0.0 && h.is_finite());
    }

    /// Forget the step-size proposal (e.g. after a discontinuous state reset
    /// by an event); the counters are kept.
    pub fn reset(&mut self) {
        self.h_next = None;
    }

    /// Advance `y` from `t` to exactly `t_end` (`t_end >= t`).
    ///
    /// The last step is shortened to land on `t_end`; the un-shortened step
    /// proposal is kept for the next call. `f`, `J` are re-evaluated at the
    /// start of each call, so the system may change (inputs jump) between
    /// calls. Does not allocate.
    ///
    /// On error `y` holds the last accepted state, finite, at the time the
    /// error reports ([`SolverError::time_reached`]).
    ///
    /// Domain checks: every stage value and `f` at every stage must be
    /// finite, and within a call `f(t_new, y_new)` (evaluated anyway with the
    /// next step's Jacobian) must be finite too, else the step is rejected. For the
    /// step that ends the call `f(t_end, y)` is not evaluated (the next call
    /// evaluates it, inputs may have changed); if it is non-finite there, the
    /// next call returns [`SolverError::NonFiniteRhs`] without changing `y`.
    ///
    /// # Sliding modes
    ///
    /// A step over which an event indicator changes sign is shortened to end
    /// just past the switch. Where `f` jumps so that both sides point into
    /// the switching surface (a Filippov sliding mode: the exact solution
    /// stays on the surface), the step after the switch crosses it straight
    /// back, and locating that crossing too would end every step 1e-12 s
    /// later (Zeno). So when the step taken from a located switch crosses
    /// the same indicator back, that indicator is sliding: its crossings are
    /// no longer located for the rest of the call, and the error control
    /// steps through the chattering as it would without event location
    /// (in small steps: the jump in `f` limits them). Every call starts
    /// with all indicators located again, so the rule keeps no state across
    /// calls (a saved and restored integrator behaves the same).
    pub fn integrate(
        &mut self,
        sys: &mut impl StiffSystem,
        t: f64,
        t_end: f64,
        y: &mut [f64],
    ) -> Result<(), SolverError> {
        let n = self.dim;
        if sys.dim() != n || y.len() != n {
            return Err(SolverError::InvalidInput("dimension mismatch"));
        }
        self.settings.check(n)?;
        if !(t.is_finite() && t_end.is_finite()) {
            return Err(SolverError::InvalidInput("t and t_end must be finite"));
        }
        if t_end < t {
            return Err(SolverError::InvalidInput("t_end < t"));
        }
        if !y.iter().all(|v| v.is_finite()) {
            return Err(SolverError::InvalidInput("initial state not finite"));
        }
        if self.tab_method != Some(self.settings.method) {
            self.tab = *Tableau::for_method(self.settings.method);
            self.tab_method = Some(self.settings.method);
        }
        if t_end == t {
            return Ok(());
        }

        let mut t = t;
        // f0 = f(t, y) with J and f_t at (t, y).
        sys.rhs_and_jacobian(t, y, &mut self.f0, &mut self.dfdt);
        self.stats.jacobian_evals += 1;
        if !all_finite(&self.f0) {
            return Err(SolverError::NonFiniteRhs { t });
        }
        // Whether f0, J and f_t belong to (t, y).
        let mut jac_valid = true;
        let events = self.settings.fixed_step.is_none() && sys.event_count() > 0;
        if events {
            // After f and J at (t, y): a system may reuse that evaluation.
            self.reserve_events(sys.event_count());
            sys.event_indicators(t, y, &mut self.z0);
            self.sliding.fill(false);
        }
        // The indicator whose switch the last accepted step was shortened to.
        let mut last_event: Option<usize> = None;

        let fixed = self.settings.fixed_step;
        let mut h = match (fixed, self.h_next) {
            (Some(hf), _) => hf,
            (None, Some(h)) => h,
            (None, None) => self.initial_step(sys, t, t_end, y),
        };
        let mut rejected_last = false;
        let mut attempts: usize = 0;

        loop {
            if attempts >= self.settings.max_steps {
                self.h_next = Some(h);
                return Err(SolverError::TooManySteps { t });
            }
            attempts += 1;

            h = h.min(self.settings.h_max);
            // Smallest meaningful step at t: below it t + h == t.
            let h_floor = self.settings.h_min.max(16.0 * f64::EPSILON * t.abs());
            if h.is_nan() || h < h_floor || h == 0.0 {
                self.h_next = None;
                return Err(SolverError::StepSizeTooSmall { t, h });
            }
            // Land exactly on t_end; avoid a sliver of a last step.
            let last = t + 1.0001 * h >= t_end;
            let h_step = if last { t_end - t } else { h };

            if !jac_valid {
                sys.rhs_and_jacobian(t, y, &mut self.f0, &mut self.dfdt);
                self.stats.jacobian_evals += 1;
                jac_valid = true;
            }

            let t_new = if last { t_end } else { t + h_step };
            // The ankle's four muscles give ten states; other sizes take the
            // general path.
            let attempt = match n {
                10 => self.step::<10>(sys, t, h_step, t_new, y),
                _ => self.step::<0>(sys, t, h_step, t_new, y),
            };
            let err = match attempt {
                Attempt::Done(_) if fixed.is_some() => 0.0,
                Attempt::Done(e) => e,
                Attempt::Failed => f64::INFINITY,
            };

            let (mut h_step, mut t_new, mut last) = (h_step, t_new, last);
            let mut at_event = false;
            let mut event_index = None;
            // Whether fu, dfdt and the system's J belong to (t_new, y_new).
            let mut jac_at_new = false;
            if err <= 1.0 && events {
                // f and J at the end first (the next step needs them), then
                // the indicators there, which a system may take from that
                // evaluation.
                if !last {
                    sys.rhs_and_jacobian(t_new, &self.y_new, &mut self.fu, &mut self.dfdt);
                    self.stats.jacobian_evals += 1;
                    jac_at_new = true;
                }
                // A non-finite f at the end is rejected below, events or not.
                let end_finite = !jac_at_new || all_finite(&self.fu);
                if end_finite {
                    sys.event_indicators(t_new, &self.y_new, &mut self.z_hi);
                    if let Some(k) = last_event {
                        self.check_sliding(k);
                    }
                }
                if end_finite && Self::crossed(&self.z0, &self.z_hi, &self.sliding) {
                    if jac_at_new {
                        // The trial steps need f and J at the step's start.
                        sys.rhs_and_jacobian(t, y, &mut self.f0, &mut self.dfdt);
                        self.stats.jacobian_evals += 1;
                        jac_at_new = false;
                    }
                    // The step ends just past the first switch; y_new and
                    // z_hi are there.
                    let (h_event, k) = self.locate_event(sys, t, h_step, y);
                    h_step = h_event;
                    event_index = Some(k);
                    at_event = true;
                    t_new = t + h_step;
                    last = t_new >= t_end;
                    if last {
                        t_new = t_end;
                    }
                }
            }
            if err <= 1.0 {
                if !last {
                    // f, J and f_t at the new point start the next step; a
                    // non-finite f there means the step left the domain:
                    // reject (J and f_t now belong to the new point, so they
                    // are evaluated again at (t, y)).
                    if !jac_at_new {
                        sys.rhs_and_jacobian(t_new, &self.y_new, &mut self.fu, &mut self.dfdt);
                        self.stats.jacobian_evals += 1;
                    }
                    if !all_finite(&self.fu) {
                        self.stats.rejected += 1;
                        rejected_last = true;
                        jac_valid = false;
                        if fixed.is_some() {
                            self.h_next = None;
                            return Err(SolverError::StepSizeTooSmall { t, h });
                        }
                        h *= FAC_MIN;
                        continue;
                    }
                    core::mem::swap(&mut self.f0, &mut self.fu);
                    if at_event {
                        // Afresh: locating scaled the bracket's values.
                        sys.event_indicators(t_new, &self.y_new, &mut self.z0);
                    } else if events {
                        // The indicators at the step's end start the next
                        // step (the next call evaluates its own).
                        std::mem::swap(&mut self.z0, &mut self.z_hi);
                    }
                }
                y.copy_from_slice(&self.y_new);
                t = t_new;
                self.stats.accepted += 1;
                last_event = event_index;
                sys.accepted(t, y);

                let h_cand = if fixed.is_some() || at_event {
                    // After an event the step ended early by choice, not by
                    // the error: keep the proposal.
                    h
                } else {
                    let fac_max = if rejected_last { 1.0 } else { FAC_MAX };
                    h_step * self.controller_factor(err).min(fac_max)
                };
                rejected_last = false;
                if last {
                    // Keep the un-shortened proposal unless the controller
                    // asks for more.
                    self.h_next = Some(if h_step < h { h.max(h_cand) } else { h_cand });
                    return Ok(());
                }
                h = h_cand;
            } else {
                self.stats.rejected += 1;
                rejected_last = true;
                if fixed.is_some() {
                    self.h_next = None;
                    return Err(SolverError::StepSizeTooSmall { t, h });
                }
                let fac = if err.is_finite() {
                    self.controller_factor(err).min(1.0)
                } else {
                    FAC_MIN
                };
                h = h_step * fac;
            }
        }
    }

    /// Sizes the event indicators' workspace for `m` indicators (allocates
    /// only when the size changes; `integrate` does it on its first call
    /// otherwise).
    pub fn reserve_events(&mut self, m: usize) {
        if self.z0.len() != m {
            self.z0 = vec![0.0; m];
            self.z_lo = vec![0.0; m];
            self.z_hi = vec![0.0; m];
            self.z_try = vec![0.0; m];
            self.sliding = vec![false; m];
        }
    }

    /// How many times an indicator was found sliding (its switching surface
    /// attracts the state from both sides) and its crossings were no longer
    /// located for the rest of that call.
    pub fn sliding_modes_detected(&self) -> u64 {
        self.sliding_detected
    }

    /// Number of steps that were shortened to end at an event.
    pub fn events_located(&self) -> u64 {
        self.events_located
    }

    /// Located event number `k` (counting from 0 since the integrator was
    /// made), if it is among the last [`RECENT_EVENTS`]: the time the
    /// shortened step ended at (just past the switch) and the index of the
    /// indicator that changed sign.
    pub fn located_event(&self, k: u64) -> Option<(f64, usize)> {
        (k < self.events_located && self.events_located - k <= RECENT_EVENTS as u64)
            .then(|| self.recent_events[k as usize % RECENT_EVENTS])
    }

    /// Whether an indicator at `z` is on the other side of zero than at the
    /// step's start (`z > 0` versus `z <= 0`, FMI's convention), among
    /// those not `sliding`.
    fn crossed(z0: &[f64], z: &[f64], sliding: &[bool]) -> bool {
        z0.iter()
            .zip(z)
            .zip(sliding)
            .any(|((a, b), s)| !s && (*a > 0.0) != (*b > 0.0))
    }

    /// After an accepted step of size `h` from (t, y) over which an event
    /// indicator changed sign (`z0` at the start, `z_hi` at the end, `f0`
    /// and J at the start): the size of a step from (t, y) that ends just
    /// past the first sign change (within [`EVENT_TIME_TOLERANCE`]), with
    /// that step's end left in `y_new` and its indicators in `z_hi`.
    ///
    /// The crossing is bracketed between a step that crosses nothing and one
    /// that crosses, and the bracket is narrowed by the secant through the
    /// indicators that crossed (the earliest crossing of their linear
    /// interpolants) with the Illinois modification (regula falsi that
    /// converges from both sides). Each trial is a full step of the method from (t, y), reusing
    /// f and J there, so the located end is as accurate as any step.
    /// Returns the step size and the index of the indicator that switched.
    fn locate_event(
        &mut self,
        sys: &mut impl StiffSystem,
        t: f64,
        h: f64,
        y: &[f64],
    ) -> (f64, usize) {
        let (mut lo, mut hi) = (0.0, h);
        self.z_lo.copy_from_slice(&self.z0);
        let tol = EVENT_TIME_TOLERANCE * (1.0 + t.abs());
        // Which end the last trial replaced (Illinois: when the same end is
        // replaced twice running, the other end's values are halved, so
        // that the secant closes in from both sides).
        let mut last_side: Option<bool> = None;
        // Whether y_new holds the step to `hi`.
        let mut at_hi = true;
        for _ in 0..MAX_EVENT_ITERATIONS {
            if hi - lo <= tol {
                break;
            }
            let secant = earliest_crossing(&self.z_lo, &self.z_hi, &self.sliding, lo, hi);
            let mid = if secant > lo && secant < hi {
                secant.clamp(lo + 0.25 * tol, hi - 0.25 * tol)
            } else {
                0.5 * (lo + hi)
            };
            if !matches!(self.attempt(sys, t, mid, y), Attempt::Done(_)) {
                break;
            }
            sys.event_indicators(t + mid, &self.y_new, &mut self.z_try);
            let crossed = Self::crossed(&self.z0, &self.z_try, &self.sliding);
            if crossed {
                hi = mid;
                std::mem::swap(&mut self.z_hi, &mut self.z_try);
                if last_side == Some(true) {
                    self.z_lo.iter_mut().for_each(|z| *z *= 0.5);
                }
            } else {
                lo = mid;
                std::mem::swap(&mut self.z_lo, &mut self.z_try);
                if last_side == Some(false) {
                    self.z_hi.iter_mut().for_each(|z| *z *= 0.5);
                }
            }
            at_hi = crossed;
            last_side = Some(crossed);
        }
        if !at_hi {
            let _ = self.attempt(sys, t, hi, y);
        }
        let index = self
            .z_lo
            .iter()
            .zip(&self.z_hi)
            .zip(&self.sliding)
            .position(|((a, b), s)| !s && (*a > 0.0) != (*b > 0.0))
            .unwrap_or(0);
        self.recent_events[self.events_located as usize % RECENT_EVENTS] = (t + hi, index);
        self.events_located += 1;
        (hi, index)
    }

    /// Indicator `k`'s switch was the end of the last accepted step (just
    /// past it); if the step just taken from there (`z0` at its start,
    /// `z_hi` at its end) crosses `k` back, the state is sliding along `k`'s
    /// switching surface: `k` is no longer located in this call.
    fn check_sliding(&mut self, k: usize) {
        if !self.sliding[k] && (self.z0[k] > 0.0) != (self.z_hi[k] > 0.0) {
            self.sliding[k] = true;
            self.sliding_detected += 1;
        }
    }

    /// One step attempt of size `h` from (t, y) (see [`Rosenbrock::step`]).
    fn attempt(&mut self, sys: &mut impl StiffSystem, t: f64, h: f64, y: &[f64]) -> Attempt {
        match self.dim {
            10 => self.step::<10>(sys, t, h, t + h, y),
            _ => self.step::<0>(sys, t, h, t + h, y),
        }
    }

    /// `clamp(0.9 * err^(-1/(q+1)), FAC_MIN, FAC_MAX)`.
    fn controller_factor(&self, err: f64) -> f64 {
        let q1 = f64::from(self.tab.embedded_order + 1);
        let fac = if err > 0.0 {
            SAFETY * err.powf(-1.0 / q1)
        } else {
            FAC_MAX
        };
        fac.clamp(FAC_MIN, FAC_MAX)
    }

    /// One step attempt of size `h` from `(t, y)`, using `self.f0 = f(t, y)`
    /// and the Jacobian stored in `sys`. Leaves the candidate in `y_new`.
    ///
    /// `t_new` is the end of the step (`t_end` exactly for the last step of
    /// a call); stages with node 1 are evaluated there so that `f` is never
    /// sampled past `t_end` by rounding.
    ///
    /// `N` is the dimension when it is known at compile time (0: read it at
    /// run time). With ten states every vector operation here is a loop of
    /// ten; compiled for a constant length they unroll and lose their
    /// bounds and remainder handling, which was a fifth of a step's cost.
    fn step<const N: usize>(
        &mut self,
        sys: &mut impl StiffSystem,
        t: f64,
        h: f64,
        t_new: f64,
        y: &[f64],
    ) -> Attempt {
        let n = if N == 0 { self.dim } else { N };
        // Borrow the fields apart: the tableau is read in place, not copied.
        let Rosenbrock {
            settings,
            tab,
            stats,
            f0,
            dfdt,
            k,
            u,
            fu,
            y_new,
            ..
        } = self;
        let (y, f0, dfdt, u, fu, y_new) = (
            &y[..n],
            &f0[..n],
            &dfdt[..n],
            &mut u[..n],
            &mut fu[..n],
            &mut y_new[..n],
        );
        let atol = &settings.atol[..n];
        let gh = tab.gamma * h;
        let inv_h = 1.0 / h;
        stats.factorizations += 1;
        if !sys.factor(gh) {
            return Attempt::Failed;
        }
        let s = tab.stages;
        for i in 0..s {
            // Stage argument u_i and f(t + alpha_i h, u_i).
            if tab.stage_at_start(i) {
                fu.copy_from_slice(f0);
            } else {
                u.copy_from_slice(y);
                for j in 0..i {
                    let a = tab.a[i][j];
                    if a != 0.0 {
                        let kj = &k[j * n..(j + 1) * n];
                        for (u, k) in u.iter_mut().zip(kj) {
                            *u += a * k;
                        }
                    }
                }
                if !all_finite(u) {
                    return Attempt::Failed;
                }
                let ti = if tab.alpha[i] == 1.0 {
                    t_new
                } else {
                    t + tab.alpha[i] * h
                };
                sys.rhs(ti, u, fu);
                stats.rhs_evals += 1;
                if !all_finite(fu) {
                    return Attempt::Failed;
                }
            }
            // rhs_i = f + sum_j (C_ij/h) k_j + h d_i f_t, times gamma h.
            let (done, rest) = k.split_at_mut(i * n);
            let ki = &mut rest[..n];
            let hd = h * tab.d[i];
            for ((kim, fum), dm) in ki.iter_mut().zip(fu.iter()).zip(dfdt.iter()) {
                *kim = fum + hd * dm;
            }
            for j in 0..i {
                let c = tab.c[i][j] * inv_h;
                if c != 0.0 {
                    for (kim, kj) in ki.iter_mut().zip(&done[j * n..(j + 1) * n]) {
                        *kim += c * kj;
                    }
                }
            }
            for kim in ki.iter_mut() {
                *kim *= gh;
            }
            sys.solve(ki);
            stats.linear_solves += 1;
            if !all_finite(ki) {
                return Attempt::Failed;
            }
        }
        // y_new = u_s + k_s; the error estimate is k_s.
        let ks = &k[(s - 1) * n..s * n];
        let mut sum = 0.0;
        for m in 0..n {
            let yn = u[m] + ks[m];
            y_new[m] = yn;
            let sc = atol[m] + settings.rtol * y[m].abs().max(yn.abs());
            let e = ks[m] / sc;
            sum += e * e;
        }
        let err = (sum / n.max(1) as f64).sqrt();
        if !(err.is_finite() && all_finite(y_new)) {
            return Attempt::Failed;
        }
        Attempt::Done(err)
    }

    /// Initial step size (Hairer, Nørsett & Wanner, Vol. I, II.4): from
    /// `||y||`, `||f||` and a difference estimate of `||f'||`, bounded by the
    /// interval length and `h_max`. Uses `u`, `fu` as scratch.
    // Several equally long slices are indexed together; index loops read best.
    #[allow(clippy::needless_range_loop)]
    fn initial_step(&mut self, sys: &mut impl StiffSystem, t: f64, t_end: f64, y: &[f64]) -> f64 {
        let n = self.dim.max(1) as f64;
        let span = t_end - t;
        let rtol = self.settings.rtol;
        let mut d0 = 0.0;
        let mut d1 = 0.0;
        for m in 0..self.dim {
            let sc = self.settings.atol[m] + rtol * y[m].abs();
            d0 += (y[m] / sc).powi(2);
            d1 += (self.f0[m] / sc).powi(2);
        }
        let d0 = (d0 / n).sqrt();
        let d1 = (d1 / n).sqrt();
        let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        h0 = h0.min(span).min(self.settings.h_max);
        // Explicit Euler probe; shrink if it leaves the domain of f.
        let mut d2 = f64::NAN;
        for _ in 0..20 {
            for m in 0..self.dim {
                self.u[m] = y[m] + h0 * self.f0[m];
            }
            sys.rhs(t + h0, &self.u, &mut self.fu);
            self.stats.rhs_evals += 1;
            if all_finite(&self.fu) {
                let mut s = 0.0;
                for m in 0..self.dim {
                    let sc = self.settings.atol[m] + rtol * y[m].abs();
                    s += ((self.fu[m] - self.f0[m]) / sc).powi(2);
                }
                d2 = (s / n).sqrt() / h0;
                break;
            }
            h0 *= 0.1;
        }
        if !d2.is_finite() {
            return h0;
        }
        let p1 = f64::from(self.tab.order + 1);
        let dmax = d1.max(d2);
        let h1 = if dmax <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / dmax).powf(1.0 / p1)
        };
        (100.0 * h0).min(h1).min(span).min(self.settings.h_max)
    }
}

/// Step-size safety factor.
const SAFETY: f64 = 0.9;
/// Width (relative to 1 + |t|) to which a step's end is narrowed onto an
/// event: the switch is located to about 1e-12 s.
const EVENT_TIME_TOLERANCE: f64 = 1e-12;
/// How many located events [`Rosenbrock::located_event`] remembers.
pub const RECENT_EVENTS: usize = 16;
/// Trial steps per located event at most (Illinois: typically ten or so).
const MAX_EVENT_ITERATIONS: usize = 60;

/// The earliest zero in (lo, hi) of the linear interpolants of the
/// indicators not `sliding` that change sign between `z_lo` (at lo) and
/// `z_hi` (at hi).
fn earliest_crossing(z_lo: &[f64], z_hi: &[f64], sliding: &[bool], lo: f64, hi: f64) -> f64 {
    z_lo.iter()
        .zip(z_hi)
        .zip(sliding)
        .filter(|((a, b), s)| !**s && (**a > 0.0) != (**b > 0.0))
        .map(|((a, b), _)| lo + (hi - lo) * a / (a - b))
        .fold(hi, f64::min)
}
/// Smallest step-size ratio per step (also the shrink factor on failure).
const FAC_MIN: f64 = 0.2;
/// Largest step-size ratio per step.
const FAC_MAX: f64 = 6.0;

fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}
