//! Canonical stiff test problems for the RODAS4 integrator, checked against
//! exact solutions, published reference values, or tight-tolerance runs.
//!
//! Run with `--nocapture` to see the work statistics of each problem.

use ankle::solver::{DenseJacobian, Method, Rosenbrock, Settings, SolverError, StiffSystem};
use nalgebra::DMatrix;

/// A problem given by its right-hand side and analytic Jacobian.
trait Model {
    const DIM: usize;
    fn f(&mut self, t: f64, y: &[f64], dy: &mut [f64]);
    /// Fill `jac` (df/dy) and `dfdt`.
    fn jac(&mut self, t: f64, y: &[f64], jac: &mut DMatrix<f64>, dfdt: &mut [f64]);
}

/// Adapter: a [`Model`] with dense LU linear algebra.
#[derive(Clone, Debug)]
struct Dense<M> {
    m: M,
    lin: DenseJacobian,
    /// Largest time at which `f` was evaluated.
    t_max_seen: f64,
}

impl<M: Model> Dense<M> {
    fn new(m: M) -> Self {
        Self {
            m,
            lin: DenseJacobian::new(M::DIM),
            t_max_seen: f64::NEG_INFINITY,
        }
    }
}

impl<M: Model> StiffSystem for Dense<M> {
    fn dim(&self) -> usize {
        M::DIM
    }
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        self.t_max_seen = self.t_max_seen.max(t);
        self.m.f(t, y, dydt);
    }
    fn jacobian(&mut self, t: f64, y: &[f64], dfdt: &mut [f64]) {
        dfdt.iter_mut().for_each(|v| *v = 0.0);
        self.m.jac(t, y, &mut self.lin.jac, dfdt);
    }
    fn factor(&mut self, gamma_h: f64) -> bool {
        self.lin.factor(gamma_h)
    }
    fn solve(&mut self, b: &mut [f64]) {
        self.lin.solve(b)
    }
}

fn solver(dim: usize, rtol: f64, atol: f64) -> Rosenbrock {
    Rosenbrock::new(dim, Settings::new(dim, rtol, atol))
}

fn print_stats(name: &str, s: &Rosenbrock) {
    let st = s.stats();
    println!(
        "{name:<44} accepted {:>6}  rejected {:>4}  rhs {:>7}  jac {:>6}  factor {:>6}  solve {:>7}",
        st.accepted, st.rejected, st.rhs_evals, st.jacobian_evals, st.factorizations, st.linear_solves
    );
}

// ---------------------------------------------------------------- problems

/// `y' = -lambda (y - cos t) - sin t`, exact `y = cos t + (y0 - 1) e^{-lambda t}`.
/// Non-autonomous, so it exercises the `h d_i f_t` terms.
#[derive(Clone, Debug)]
struct Prothero {
    lambda: f64,
}
impl Prothero {
    fn exact(&self, t: f64, y0: f64) -> f64 {
        t.cos() + (y0 - 1.0) * (-self.lambda * t).exp()
    }
}
impl Model for Prothero {
    const DIM: usize = 1;
    fn f(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = -self.lambda * (y[0] - t.cos()) - t.sin();
    }
    fn jac(&mut self, t: f64, _y: &[f64], j: &mut DMatrix<f64>, dfdt: &mut [f64]) {
        j[(0, 0)] = -self.lambda;
        dfdt[0] = -self.lambda * t.sin() - t.cos();
    }
}

/// Linear stiff 2x2 system with eigenvalues -2 and -1000:
/// `y = c1 e^{-2t} (1, 1) + c2 e^{-1000 t} (1, -1)`.
#[derive(Clone, Debug)]
struct Linear2;
impl Linear2 {
    fn exact(t: f64, y0: [f64; 2]) -> [f64; 2] {
        let c1 = 0.5 * (y0[0] + y0[1]);
        let c2 = 0.5 * (y0[0] - y0[1]);
        let e1 = (-2.0 * t).exp();
        let e2 = (-1000.0 * t).exp();
        [c1 * e1 + c2 * e2, c1 * e1 - c2 * e2]
    }
}
impl Model for Linear2 {
    const DIM: usize = 2;
    fn f(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = -501.0 * y[0] + 499.0 * y[1];
        dy[1] = 499.0 * y[0] - 501.0 * y[1];
    }
    fn jac(&mut self, _t: f64, _y: &[f64], j: &mut DMatrix<f64>, _dfdt: &mut [f64]) {
        j[(0, 0)] = -501.0;
        j[(0, 1)] = 499.0;
        j[(1, 0)] = 499.0;
        j[(1, 1)] = -501.0;
    }
}

/// `y' = 1 - y^2`, `y(0) = 0`, exact `y = tanh t` (nonlinear).
#[derive(Clone, Debug)]
struct Riccati;
impl Model for Riccati {
    const DIM: usize = 1;
    fn f(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = 1.0 - y[0] * y[0];
    }
    fn jac(&mut self, _t: f64, y: &[f64], j: &mut DMatrix<f64>, _dfdt: &mut [f64]) {
        j[(0, 0)] = -2.0 * y[0];
    }
}

/// Robertson's chemical kinetics (Hairer & Wanner II, Sect. IV.1).
#[derive(Clone, Debug)]
struct Robertson;
impl Model for Robertson {
    const DIM: usize = 3;
    fn f(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
        dy[2] = 3e7 * y[1] * y[1];
        dy[1] = -dy[0] - dy[2];
    }
    fn jac(&mut self, _t: f64, y: &[f64], j: &mut DMatrix<f64>, _dfdt: &mut [f64]) {
        j[(0, 0)] = -0.04;
        j[(0, 1)] = 1e4 * y[2];
        j[(0, 2)] = 1e4 * y[1];
        j[(2, 0)] = 0.0;
        j[(2, 1)] = 6e7 * y[1];
        j[(2, 2)] = 0.0;
        for c in 0..3 {
            j[(1, c)] = -j[(0, c)] - j[(2, c)];
        }
    }
}

/// Van der Pol in its standard form `y1' = y2`, `y2' = mu (1 - y1^2) y2 - y1`
/// (period about `(3 - 2 ln 2) mu`, i.e. ~1614 for `mu = 1000`).
#[derive(Clone, Debug)]
struct VanDerPol {
    mu: f64,
}
impl Model for VanDerPol {
    const DIM: usize = 2;
    fn f(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[1];
        dy[1] = self.mu * (1.0 - y[0] * y[0]) * y[1] - y[0];
    }
    fn jac(&mut self, _t: f64, y: &[f64], j: &mut DMatrix<f64>, _dfdt: &mut [f64]) {
        j[(0, 0)] = 0.0;
        j[(0, 1)] = 1.0;
        j[(1, 0)] = -2.0 * self.mu * y[0] * y[1] - 1.0;
        j[(1, 1)] = self.mu * (1.0 - y[0] * y[0]);
    }
}

/// Five uncoupled copies of Van der Pol: ten states, the size the solver
/// compiles a fixed-length step for (the ankle's).
#[derive(Clone, Debug)]
struct FiveVanDerPol {
    mu: f64,
}
impl Model for FiveVanDerPol {
    const DIM: usize = 10;
    fn f(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        for c in 0..5 {
            VanDerPol { mu: self.mu }.f(t, &y[2 * c..2 * c + 2], &mut dy[2 * c..2 * c + 2]);
        }
    }
    fn jac(&mut self, _t: f64, y: &[f64], j: &mut DMatrix<f64>, _dfdt: &mut [f64]) {
        j.fill(0.0);
        for c in 0..5 {
            let (a, b) = (2 * c, 2 * c + 1);
            j[(a, b)] = 1.0;
            j[(b, a)] = -2.0 * self.mu * y[a] * y[b] - 1.0;
            j[(b, b)] = self.mu * (1.0 - y[a] * y[a]);
        }
    }
}

/// `y' = lambda (1 - y)`, defined only for `y <= 1`: returns NaN above.
/// Large steps overshoot in the stages (a21 = 1.544), so the solver must
/// reject and shrink.
#[derive(Clone, Debug)]
struct Domain {
    lambda: f64,
    nan_returned: u64,
}
impl Model for Domain {
    const DIM: usize = 1;
    fn f(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        if y[0] > 1.0 {
            self.nan_returned += 1;
            dy[0] = f64::NAN;
        } else {
            dy[0] = self.lambda * (1.0 - y[0]);
        }
    }
    fn jac(&mut self, _t: f64, _y: &[f64], j: &mut DMatrix<f64>, _dfdt: &mut [f64]) {
        j[(0, 0)] = -self.lambda;
    }
}

/// `y' = y^2`, `y(0) = 1`: blows up at t = 1.
#[derive(Clone, Debug)]
struct BlowUp;
impl Model for BlowUp {
    const DIM: usize = 1;
    fn f(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[0] * y[0];
    }
    fn jac(&mut self, _t: f64, y: &[f64], j: &mut DMatrix<f64>, _dfdt: &mut [f64]) {
        j[(0, 0)] = 2.0 * y[0];
    }
}

// ------------------------------------------------------------------- tests

const METHODS: [Method; 3] = [Method::Rodas4, Method::Rodas5P, Method::Rodas3];

/// The tolerances a method is tested at: 1e-4, 1e-6, 1e-8 and `tightest`.
/// RODAS3, being of order 3 (and reduced to lower order on the stiff
/// Prothero-Robinson component), is a method for moderate tolerances: at
/// 1e-8 it already takes 11 000 steps on these problems where RODAS4 takes
/// a few hundred, and tighter runs exceed `max_steps`; it is tested down to
/// 1e-8.
fn tolerances(method: Method, tightest: f64) -> Vec<f64> {
    let mut tols = vec![1e-4, 1e-6, 1e-8];
    if method != Method::Rodas3 {
        tols.push(tightest);
    }
    tols
}

fn solver_m(method: Method, dim: usize, rtol: f64, atol: f64) -> Rosenbrock {
    let mut set = Settings::new(dim, rtol, atol);
    set.method = method;
    Rosenbrock::new(dim, set)
}

#[test]
fn prothero_error_scales_with_tolerance() {
    // Prothero-Robinson problem, stiff (lambda = 1e4). RODAS4 is known to
    // suffer order reduction here (more steps at tight tolerances); Rodas5P
    // was designed not to.
    let p = Prothero { lambda: 1e4 };
    let y0 = 2.0;
    for method in METHODS {
        let mut errs = Vec::new();
        for tol in tolerances(method, 1e-10) {
            let mut sys = Dense::new(p.clone());
            let mut s = solver_m(method, 1, tol, tol);
            let mut y = [y0];
            s.integrate(&mut sys, 0.0, 10.0, &mut y).unwrap();
            let err = (y[0] - p.exact(10.0, y0)).abs();
            print_stats(
                &format!("{method:?} prothero lambda=1e4 tol={tol:e} err={err:.2e}"),
                &s,
            );
            assert!(err < 10.0 * tol, "{method:?} tol {tol}: err {err}");
            errs.push(err);
        }
        // Over four or six decades of tolerance the error falls by at least three.
        assert!(
            *errs.last().unwrap() < 1e-3 * errs[0],
            "{method:?} {errs:?}"
        );
    }
}

#[test]
fn linear_stiff_system_matches_exact() {
    let y0 = [2.0, 0.0];
    for &tol in &[1e-5, 1e-8] {
        let mut sys = Dense::new(Linear2);
        let mut s = solver(2, tol, tol);
        let mut y = y0;
        s.integrate(&mut sys, 0.0, 5.0, &mut y).unwrap();
        let ex = Linear2::exact(5.0, y0);
        let err = (y[0] - ex[0]).abs().max((y[1] - ex[1]).abs());
        print_stats(
            &format!("linear 2x2 (-2,-1000) tol={tol:e} err={err:.2e}"),
            &s,
        );
        // Solution ~ 4.5e-5: error relative to atol scale.
        assert!(err < 10.0 * tol, "tol {tol}: err {err}");
    }
}

/// Fixed-step errors at t_end for N, 2N, 4N, ... steps; returns the observed
/// orders log2(e_N / e_2N).
fn observed_orders<M: Model + Clone>(
    method: Method,
    m: M,
    y0: &[f64],
    t_end: f64,
    exact: &[f64],
) -> Vec<f64> {
    let mut errs = Vec::new();
    let ns: &[usize] = match method {
        Method::Rodas4 | Method::Rodas3 => &[10, 20, 40, 80, 160],
        _ => &[5, 10, 20, 40, 80],
    };
    for &nsteps in ns {
        let mut sys = Dense::new(m.clone());
        let mut set = Settings::new(M::DIM, 1e-6, 1e-6);
        set.method = method;
        set.fixed_step = Some(t_end / nsteps as f64);
        let mut s = Rosenbrock::new(M::DIM, set);
        let mut y = y0.to_vec();
        s.integrate(&mut sys, 0.0, t_end, &mut y).unwrap();
        assert_eq!(s.stats().accepted, nsteps as u64);
        let e = y
            .iter()
            .zip(exact)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        errs.push(e);
    }
    let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    let e: Vec<String> = errs.iter().map(|e| format!("{e:.2e}")).collect();
    println!("{method:?} fixed-step errors {e:?} observed orders {orders:.3?}");
    orders
}

fn check_orders(method: Method, lo: f64, hi: f64) {
    // Nonlinear autonomous.
    let orders = observed_orders(method, Riccati, &[0.0], 2.0, &[2.0f64.tanh()]);
    let last = *orders.last().unwrap();
    assert!((lo..hi).contains(&last), "Riccati orders {orders:?}");
    // Non-autonomous (tests the d_i f_t terms), non-stiff lambda.
    let p = Prothero { lambda: 1.0 };
    let ex = p.exact(2.0, 2.0);
    let orders = observed_orders(method, p, &[2.0], 2.0, &[ex]);
    let last = *orders.last().unwrap();
    assert!((lo..hi).contains(&last), "Prothero orders {orders:?}");
    // Nonlinear 2D (Van der Pol, mu = 1), reference by a tight run.
    let mut rs = solver(2, 1e-14, 1e-14);
    rs.settings_mut().method = Method::Rodas5P;
    let mut yref = [2.0, 0.0];
    rs.integrate(&mut Dense::new(VanDerPol { mu: 1.0 }), 0.0, 1.0, &mut yref)
        .unwrap();
    let orders = observed_orders(method, VanDerPol { mu: 1.0 }, &[2.0, 0.0], 1.0, &yref);
    let last = *orders.last().unwrap();
    assert!((lo..hi).contains(&last), "VdP orders {orders:?}");
}

#[test]
fn fixed_step_convergence_rodas4_is_fourth_order() {
    check_orders(Method::Rodas4, 3.7, 4.4);
}

#[test]
fn fixed_step_convergence_rodas3_is_third_order() {
    check_orders(Method::Rodas3, 2.7, 3.4);
}

#[test]
fn fixed_step_convergence_rodas5p_is_fifth_order() {
    check_orders(Method::Rodas5P, 4.6, 5.5);
}

#[test]
fn robertson_to_40_matches_reference() {
    // Reference values at t = 40 (Hairer & Wanner's test set, widely
    // quoted); the tight runs below reproduce all printed digits.
    let reference = [0.715_827_068_7, 9.185_534_764e-6, 0.284_163_745_7];
    for method in METHODS {
        for &(rtol, atol, rel_ok) in &[(1e-6, 1e-10, 1e-4), (1e-10, 1e-16, 1e-8)] {
            let mut sys = Dense::new(Robertson);
            let mut set = Settings::new(3, rtol, atol);
            set.method = method;
            set.atol[1] = atol * 1e-4; // y2 ~ 1e-5
            let mut s = Rosenbrock::new(3, set);
            let mut y = [1.0, 0.0, 0.0];
            s.integrate(&mut sys, 0.0, 40.0, &mut y).unwrap();
            let rel: Vec<f64> = y
                .iter()
                .zip(&reference)
                .map(|(a, b)| ((a - b) / b).abs())
                .collect();
            let worst = rel.iter().cloned().fold(0.0, f64::max);
            print_stats(
                &format!("{method:?} robertson t=40 rtol={rtol:e} relerr={worst:.1e}"),
                &s,
            );
            println!("  y(40) = [{:.10e}, {:.10e}, {:.10e}]", y[0], y[1], y[2]);
            assert!(
                worst < rel_ok,
                "{method:?} rtol {rtol}: relative errors {rel:?}"
            );
            assert!((y.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
    }
}

#[test]
fn robertson_to_1e5_matches_tight_run() {
    let run = |method: Method, rtol: f64| {
        let mut sys = Dense::new(Robertson);
        let mut set = Settings::new(3, rtol, rtol * 1e-4);
        set.method = method;
        set.atol[1] = rtol * 1e-8;
        let mut s = Rosenbrock::new(3, set);
        let mut y = [1.0, 0.0, 0.0];
        s.integrate(&mut sys, 0.0, 1e5, &mut y).unwrap();
        (y, s)
    };
    let (yref, sref) = run(Method::Rodas5P, 1e-11);
    print_stats("Rodas5P robertson t=1e5 rtol=1e-11 (reference)", &sref);
    println!(
        "  y(1e5) = [{:.10e}, {:.10e}, {:.10e}]",
        yref[0], yref[1], yref[2]
    );
    for method in METHODS {
        let (y, s) = run(method, 1e-6);
        print_stats(&format!("{method:?} robertson t=1e5 rtol=1e-6"), &s);
        for i in 0..3 {
            let rel = ((y[i] - yref[i]) / yref[i]).abs();
            assert!(rel < 1e-4, "{method:?} component {i}: rel {rel}");
        }
        assert!((y.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }
    // The two methods agree on the tight reference.
    let (y4, s4) = run(Method::Rodas4, 1e-11);
    print_stats("Rodas4 robertson t=1e5 rtol=1e-11", &s4);
    for i in 0..3 {
        assert!(((y4[i] - yref[i]) / yref[i]).abs() < 1e-8);
    }
}

#[test]
fn van_der_pol_mu_1000_matches_tight_run() {
    let t_end = 3000.0;
    let run = |method: Method, tol: f64| {
        let mut sys = Dense::new(VanDerPol { mu: 1000.0 });
        let mut s = solver_m(method, 2, tol, tol);
        let mut y = [2.0, 0.0];
        s.integrate(&mut sys, 0.0, t_end, &mut y).unwrap();
        (y, s)
    };
    let (yref, sref) = run(Method::Rodas5P, 1e-12);
    print_stats("Rodas5P van der pol mu=1000 t=3000 tol=1e-12 (ref)", &sref);
    println!("  y(3000) = [{:.10e}, {:.10e}]", yref[0], yref[1]);
    for method in METHODS {
        for tol in tolerances(method, 1e-11) {
            let (y, s) = run(method, tol);
            let err = (y[0] - yref[0]).abs();
            print_stats(
                &format!("{method:?} van der pol mu=1000 tol={tol:e} err1={err:.1e}"),
                &s,
            );
            // y1 ~ O(1); the global error of a stiff limit-cycle run may be a
            // modest multiple of the tolerance.
            assert!(
                err < 100.0 * tol,
                "{method:?} tol {tol}: |y1 - ref| = {err}"
            );
        }
    }
}

#[test]
fn exact_stop_over_many_calls() {
    let y0 = [2.0, 0.0];
    let run_calls = |calls: usize| {
        let mut sys = Dense::new(VanDerPol { mu: 10.0 });
        let mut s = solver(2, 1e-8, 1e-8);
        let mut y = y0;
        let mut t = 0.0;
        for k in 1..=calls {
            let t_end = k as f64 / calls as f64;
            s.integrate(&mut sys, t, t_end, &mut y).unwrap();
            // No f evaluation past t_end, and the last stage sits exactly on it.
            assert_eq!(sys.t_max_seen, t_end, "call {k}");
            t = t_end;
        }
        (y, s, sys)
    };
    let (y1, s1, _) = run_calls(1);
    let (y1000, s1000, _) = run_calls(1000);
    print_stats("van der pol mu=10, 0..1 in one call", &s1);
    print_stats("van der pol mu=10, 0..1 in 1000 calls", &s1000);
    let diff = (y1[0] - y1000[0]).abs().max((y1[1] - y1000[1]).abs());
    println!("  |y(1) one call - y(1) 1000 calls| = {diff:.2e} (tol 1e-8)");
    assert!(diff < 1e-8, "{y1:?} vs {y1000:?}");
    // Repeatable bit for bit.
    let (y1000b, s1000b, _) = run_calls(1000);
    assert_eq!(y1000.map(f64::to_bits), y1000b.map(f64::to_bits));
    assert_eq!(s1000.stats(), s1000b.stats());
    // The step proposal survives calls: no restarts, so far fewer steps than
    // one per call would be if each call restarted with a tiny step... each
    // call needs at least one step; it must not need many more.
    assert!(s1000.stats().accepted < 1400, "{:?}", s1000.stats());
}

#[test]
fn cloned_integrator_continues_bit_identically() {
    let mut sys = Dense::new(VanDerPol { mu: 1000.0 });
    let mut s = solver(2, 1e-6, 1e-6);
    let mut y = [2.0, 0.0];
    let dt = 1.0;
    for k in 0..500 {
        s.integrate(&mut sys, k as f64 * dt, (k + 1) as f64 * dt, &mut y)
            .unwrap();
    }
    let (mut s2, mut sys2, mut y2) = (s.clone(), sys.clone(), y);
    assert_eq!(s, s2);
    for k in 500..1500 {
        let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
        s.integrate(&mut sys, t0, t1, &mut y).unwrap();
        s2.integrate(&mut sys2, t0, t1, &mut y2).unwrap();
    }
    assert_eq!(y.map(f64::to_bits), y2.map(f64::to_bits));
    assert_eq!(s, s2);
    print_stats("van der pol mu=1000, 1500 calls of 1.0", &s);
}

#[test]
fn nan_outside_domain_is_rejected_not_returned() {
    let lambda = 1000.0;
    let mut sys = Dense::new(Domain {
        lambda,
        nan_returned: 0,
    });
    let mut s = solver(1, 1e-6, 1e-6);
    let mut y = [0.0];
    for k in 0..100 {
        s.integrate(&mut sys, k as f64 * 0.01, (k + 1) as f64 * 0.01, &mut y)
            .unwrap();
        assert!(y[0].is_finite() && y[0] <= 1.0, "y = {}", y[0]);
    }
    print_stats(
        &format!("domain y<=1 (NaN above), {} NaNs seen", sys.m.nan_returned),
        &s,
    );
    assert!(sys.m.nan_returned > 0, "test did not provoke NaN");
    assert!(s.stats().rejected > 0);
    let exact = 1.0 - (-lambda * 1.0f64).exp();
    assert!((y[0] - exact).abs() < 1e-5);
}

#[test]
fn blow_up_fails_cleanly_with_finite_state() {
    let mut sys = Dense::new(BlowUp);
    let mut s = solver(1, 1e-6, 1e-6);
    let mut y = [1.0];
    let r = s.integrate(&mut sys, 0.0, 2.0, &mut y);
    print_stats("blow-up y'=y^2 to t=2", &s);
    println!("  result {r:?}, y = {}", y[0]);
    let err = r.unwrap_err();
    assert!(matches!(
        err,
        SolverError::StepSizeTooSmall { .. } | SolverError::TooManySteps { .. }
    ));
    let t = err.time_reached().unwrap();
    // The numerical blow-up time is the exact one (t = 1) to within the
    // tolerance scale.
    assert!((t - 1.0).abs() < 1e-4, "t reached {t}");
    assert!(y[0].is_finite() && y[0] > 1e4, "y = {}", y[0]);
    assert!(!err.to_string().is_empty());
}

#[test]
fn too_many_steps_reports_time_and_keeps_state() {
    let mut sys = Dense::new(VanDerPol { mu: 1000.0 });
    let mut set = Settings::new(2, 1e-8, 1e-8);
    set.max_steps = 50;
    let mut s = Rosenbrock::new(2, set);
    let mut y = [2.0, 0.0];
    let err = s.integrate(&mut sys, 0.0, 3000.0, &mut y).unwrap_err();
    let SolverError::TooManySteps { t } = err else {
        panic!("expected TooManySteps, got {err:?}");
    };
    assert!(t > 0.0 && t < 3000.0);
    // Continue from where it stopped and compare with an uninterrupted run.
    s.settings_mut().max_steps = 100_000;
    s.integrate(&mut sys, t, 3000.0, &mut y).unwrap();
    let mut y2 = [2.0, 0.0];
    let mut s2 = solver(2, 1e-8, 1e-8);
    s2.integrate(
        &mut Dense::new(VanDerPol { mu: 1000.0 }),
        0.0,
        3000.0,
        &mut y2,
    )
    .unwrap();
    assert!((y[0] - y2[0]).abs() < 1e-5, "{y:?} vs {y2:?}");
}

#[test]
fn invalid_input_is_an_error_not_a_panic() {
    let mut sys = Dense::new(Riccati);
    let mut s = solver(1, 1e-6, 1e-6);
    let mut y = [0.0];
    assert!(matches!(
        s.integrate(&mut sys, 1.0, 0.0, &mut y),
        Err(SolverError::InvalidInput(_))
    ));
    let mut y2 = [0.0, 0.0];
    assert!(matches!(
        s.integrate(&mut sys, 0.0, 1.0, &mut y2),
        Err(SolverError::InvalidInput(_))
    ));
    let mut ynan = [f64::NAN];
    assert!(matches!(
        s.integrate(&mut sys, 0.0, 1.0, &mut ynan),
        Err(SolverError::InvalidInput(_))
    ));
    s.settings_mut().rtol = -1.0;
    assert!(matches!(
        s.integrate(&mut sys, 0.0, 1.0, &mut y),
        Err(SolverError::InvalidInput(_))
    ));
    s.settings_mut().rtol = 1e-6;
    assert_eq!(s.integrate(&mut sys, 0.5, 0.5, &mut y), Ok(()));
    assert_eq!(y[0], 0.0);
}

#[test]
fn fixed_size_step_agrees_with_the_general_one() {
    // Ten identical copies of a two-state problem take the fixed-size
    // (ten-state) path; one copy takes the general path. The error norm is
    // the same RMS, so both runs take the same steps and give the same
    // values up to the rounding of the norm's sum.
    for method in METHODS {
        let mut one = solver_m(method, 2, 1e-8, 1e-8);
        let mut y1 = [2.0, 0.0];
        one.integrate(&mut Dense::new(VanDerPol { mu: 10.0 }), 0.0, 5.0, &mut y1)
            .unwrap();
        let mut five = solver_m(method, 10, 1e-8, 1e-8);
        let mut y5 = [2.0, 0.0].repeat(5);
        five.integrate(
            &mut Dense::new(FiveVanDerPol { mu: 10.0 }),
            0.0,
            5.0,
            &mut y5,
        )
        .unwrap();
        let (s1, s5) = (one.stats(), five.stats());
        assert_eq!(
            (s1.accepted, s1.rejected),
            (s5.accepted, s5.rejected),
            "{method:?}"
        );
        for c in 0..5 {
            for m in 0..2 {
                let (a, b) = (y1[m], y5[2 * c + m]);
                assert!(
                    (a - b).abs() <= 1e-12 * a.abs().max(1.0),
                    "{method:?}: {a} vs {b}"
                );
            }
        }
    }
}
