//! OpenSim 4.6's Thelen2003Muscle (src/model/thelen2003.rs): its curves against
//! values worked out by hand, its Jacobian against finite differences, and
//! the two reference cases (MODEL.md 11) against OpenSim 4.6 itself.
//!
//! The OpenSim results are `tests/validation/data/opensim_case{1,2}.csv`,
//! written by `tests/validation/opensim_model.py` (OpenSim 4.6 from PyPI,
//! RungeKuttaMerson at accuracy 1e-10). The Rust side integrates the same
//! ODE (the ankle joint of MODEL.md 9 with `thelen2003::musculotendon` and
//! `thelen2003::activation_rate` per muscle) with the crate's own RODAS4
//! integrator at rtol 1e-10, in a small dense-Jacobian system of this file
//! (the FMU's `system.rs` does not carry the Thelen model yet).
//!
//! With `THELEN_VALIDATION_OUT=DIR` the case test also writes
//! DIR/rust_case{1,2}.csv and DIR/differences.md (the table that
//! docs/validation.md shows; `tests/validation/plot_validation.py` runs it).

use ankle::model::geometry::AngleRange;
use ankle::model::params::{
    gait2392_ankle_muscles, thesis_foot_inertia, ModelParams, MuscleParams,
};
use ankle::model::scalar::{direction, gradient, seed, MuscleDual};
use ankle::model::thelen2003::{self as th, ThelenParams};
use ankle::solver::{DenseJacobian, Rosenbrock, Settings, StiffSystem};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

fn muscle(key: &str) -> MuscleParams {
    gait2392_ankle_muscles()
        .into_iter()
        .find(|m| m.key == key)
        .unwrap()
}

fn range() -> AngleRange {
    ModelParams::default().angle_range
}

// ---------------------------------------------------------------------------
// Curves
// ---------------------------------------------------------------------------

#[test]
fn gait2392_property_values() {
    let p = ThelenParams::default();
    assert_eq!(p.fmax_tendon_strain, 0.033);
    assert_eq!(p.fmax_muscle_strain, 0.6);
    assert_eq!(p.kshape_active, 0.5);
    assert_eq!(p.kshape_passive, 4.0);
    assert_eq!(p.af, 0.3);
    assert_eq!(p.flen, 1.8);
    assert_eq!(p.fv_linear_extrap_threshold, 0.95);
    assert_eq!(p.activation_time_constant, 0.01);
    assert_eq!(p.deactivation_time_constant, 0.04);
    assert_eq!(p.minimum_activation, 0.01);
    assert_eq!(p.max_contraction_velocity, 10.0);
    assert!(close(p.maximum_pennation_angle.cos(), 0.1, 1e-15));
    assert!(p.validate().is_ok());
    let mut bad = p;
    bad.flen = 1.0;
    assert_eq!(bad.validate().unwrap_err().name, "Flen");
    let mut bad = p;
    bad.minimum_activation = 0.005;
    assert_eq!(bad.validate().unwrap_err().name, "minimum_activation");
}

#[test]
fn active_force_length_is_a_gaussian_of_width_kshape_active() {
    let p = ThelenParams::default();
    assert_eq!(th::active_force_length(1.0, &p), 1.0);
    // (l - 1)² = KshapeActive gives exp(-1).
    let l = 1.0 + 0.5f64.sqrt();
    assert!(close(
        th::active_force_length(l, &p),
        (-1.0f64).exp(),
        1e-14
    ));
    assert!(close(
        th::active_force_length(2.0 - l, &p),
        (-1.0f64).exp(),
        1e-14
    ));
    // At l = 0.5: exp(-0.25/0.5) = exp(-0.5).
    assert!(close(
        th::active_force_length(0.5, &p),
        (-0.5f64).exp(),
        1e-14
    ));
}

#[test]
fn passive_force_length_is_zero_below_optimal_and_one_at_max_strain() {
    let p = ThelenParams::default();
    assert_eq!(th::passive_force_length(0.7, &p), 0.0);
    assert_eq!(th::passive_force_length(1.0, &p), 0.0);
    assert!(close(th::passive_force_length(1.6, &p), 1.0, 1e-14));
    // Half the strain: (exp(2) - 1)/(exp(4) - 1) = 1/(exp(2) + 1).
    let half = 1.0 / (2.0f64.exp() + 1.0);
    assert!(close(th::passive_force_length(1.3, &p), half, 1e-14));
}

#[test]
fn tendon_curve_toe_region_and_linear_part() {
    let p = ThelenParams::default();
    let t = th::TendonCurve::of(&p);
    // eToe = 99·e0·e³/(166·e³ - 67): about 0.609·e0, as the paper rounds it.
    assert!(close(t.e_toe / p.fmax_tendon_strain, 0.609, 2e-3));
    assert_eq!(th::tendon_force_strain(0.0, &p), 0.0);
    assert_eq!(th::tendon_force_strain(-0.01, &p), 0.0);
    // One F0 at FmaxTendonStrain, 0.33 at the end of the toe region.
    assert!(close(th::tendon_force_strain(0.033, &p), 1.0, 1e-14));
    assert!(close(th::tendon_force_strain(t.e_toe, &p), 0.33, 1e-14));
    // The slope is continuous at eToe: toe slope Ftoe·kToe/(eToe·(e³ - 1)) · e³ = klin.
    let toe_slope = 0.33 * 3.0 / (t.e_toe * (3.0f64.exp() - 1.0)) * 3.0f64.exp();
    assert!(close(toe_slope, t.k_lin, 1e-12));
    // Linear beyond: 1 + klin·0.01 at e0 + 0.01.
    assert!(close(
        th::tendon_force_strain(0.043, &p),
        1.0 + 0.01 * t.k_lin,
        1e-13
    ));
}

#[test]
fn force_velocity_isometric_concentric_and_eccentric() {
    let p = ThelenParams::default();
    for a in [0.01, 0.3, 1.0] {
        for fal in [0.4, 1.0] {
            let afl = a * fal;
            // fv(0) = 1: at fm = a·fal the fiber is at rest.
            let (v, extrap) = th::fiber_velocity_normalized(a, fal, afl, &p);
            assert_eq!(v, 0.0);
            assert!(!extrap);
            // Concentric, Thelen 2003 eq. 6/7 with b = afl + fm/Af: at fm = afl/2,
            // v = (0.25 + 0.75a)(-afl/2)/(afl(1 + 1/(2Af))).
            let (v, _) = th::fiber_velocity_normalized(a, fal, afl / 2.0, &p);
            let expect = (0.25 + 0.75 * a) * (-0.5) / (1.0 + 0.5 / p.af);
            assert!(close(v, expect, 1e-14), "{v} {expect}");
            // At fm -> 0+ the concentric curve tends to -(0.25 + 0.75a); fm = 0
            // is the extrapolation's start point with that value.
            let (v, extrap) = th::fiber_velocity_normalized(a, fal, 0.0, &p);
            assert!(close(v, -(0.25 + 0.75 * a), 1e-14));
            assert!(extrap);
            // Eccentric, b = (2 + 2/Af)(afl·Flen - fm)/(Flen - 1): at fm = 1.4·afl,
            // b = (2 + 2/Af)·0.4·afl/0.8.
            let (v, _) = th::fiber_velocity_normalized(a, fal, 1.4 * afl, &p);
            let b = (2.0 + 2.0 / p.af) * 0.4 / 0.8;
            assert!(close(v, (0.25 + 0.75 * a) * 0.4 / b, 1e-13));
            // Beyond 0.95·Flen·afl: linear, continuous in value and slope.
            let edge = 0.95 * p.flen * afl;
            let h = 1e-7 * afl;
            let (v_in, e_in) = th::fiber_velocity_normalized(a, fal, edge - h, &p);
            let (v_out, e_out) = th::fiber_velocity_normalized(a, fal, edge + h, &p);
            assert!(!e_in && e_out);
            let (v_in2, _) = th::fiber_velocity_normalized(a, fal, edge - 2.0 * h, &p);
            let (v_out2, _) = th::fiber_velocity_normalized(a, fal, edge + 2.0 * h, &p);
            let s_in = (v_in - v_in2) / h;
            let s_out = (v_out2 - v_out) / h;
            assert!(close(v_in, v_out, 1e-5));
            assert!(close(s_in, s_out, 1e-4), "{s_in} {s_out}");
        }
    }
}

#[test]
fn activation_rate_as_opensim() {
    let p = ThelenParams::default();
    // Rising: tau = Tact·(0.5 + 1.5a).
    let a = 0.2;
    let expect = (1.0 - a) / (0.01 * (0.5 + 1.5 * a));
    assert!(close(th::activation_rate(1.0, a, &p), expect, 1e-14));
    // Falling: tau = Tdeact/(0.5 + 1.5a).
    let expect = (0.05 - a) / (0.04 / (0.5 + 1.5 * a));
    assert!(close(th::activation_rate(0.05, a, &p), expect, 1e-14));
    // Steady state a = u; excitation and activation clamped to [0.01, 1].
    assert_eq!(th::activation_rate(0.3, 0.3, &p), 0.0);
    assert_eq!(th::activation_rate(0.0, 0.01, &p), 0.0);
    assert_eq!(th::activation_rate(0.0, 0.005, &p), 0.0);
    assert_eq!(th::steady_state_activation(0.0, &p), 0.01);
    assert_eq!(th::steady_state_activation(0.4, &p), 0.4);
    assert_eq!(th::clamp_activation(1.2, &p), 1.0);
}

#[test]
fn pennation_model_minimum_length_and_clamp() {
    let p = ThelenParams::default();
    let m = muscle("soleus");
    let pen = th::Pennation::of(&m, &p);
    let h = 0.05 * 25f64.to_radians().sin();
    assert!(close(pen.height, h, 1e-15));
    // h/sin(acos 0.1) = h/sqrt(0.99).
    assert!(close(pen.minimum_fiber_length, h / 0.99f64.sqrt(), 1e-14));
    assert_eq!(pen.clamp_fiber_length(0.001), pen.minimum_fiber_length);
    assert_eq!(pen.clamp_fiber_length(0.04), 0.04);
    assert!(close(pen.angle(0.05), 25f64.to_radians(), 1e-14));
    assert_eq!(
        pen.angle(0.5 * pen.minimum_fiber_length),
        p.maximum_pennation_angle
    );
}

#[test]
fn musculotendon_state_is_consistent() {
    let p = ThelenParams::default();
    let m = muscle("soleus");
    let r = range();
    let s = th::musculotendon(&m, &p, &r, 0.5, 0.048, 0.1);
    // lMT = lT + LM·cos(alpha), moment = r·FT, r = -dlMT/dθ.
    assert!(close(
        s.mtu_length,
        s.tendon_length + s.fiber_length * s.cos_pennation,
        1e-15
    ));
    assert!(close(s.moment, s.moment_arm * s.tendon_force, 1e-15));
    assert!(close(
        s.moment_arm,
        -m.path.length_and_slope(0.1, &r).1,
        1e-15
    ));
    // Equilibrium along the tendon: (active + passive)·cos(alpha) = FT.
    assert!(close(
        s.fiber_force() * s.cos_pennation,
        s.tendon_force,
        1e-12
    ));
    // A fiber below its minimum length that would shorten rests there.
    let pen = th::Pennation::of(&m, &p);
    let s = th::musculotendon(&m, &p, &r, 1.0, pen.minimum_fiber_length * 0.9, -1.5);
    assert!(s.guards.fiber_at_min_length);
    assert_eq!(s.fiber_velocity, 0.0);
    assert_eq!(s.fiber_length, pen.minimum_fiber_length);
    assert_eq!(s.active_fiber_force, 0.0);
}

#[test]
fn equilibrium_balances_fiber_and_tendon() {
    let p = ThelenParams::default();
    let r = range();
    for m in gait2392_ankle_muscles() {
        for a in [0.01, 0.02, 0.5, 1.0] {
            let lmt = m.path.length(0.0, &r);
            let e = th::equilibrium(&m, &p, lmt, a, 1.0);
            assert_eq!(
                e.status,
                th::EquilibriumStatus::Converged,
                "{} a {a}",
                m.key
            );
            assert!(e.error.abs() < 1e-8 * m.max_isometric_force);
            // At rest there, to what OpenSim's force tolerance 1e-8·F0 allows:
            // a force error e moves dLM/dt by about
            // (0.25 + 0.75a)·vmax·L0·e/(F0·a·fal·(1 + 1/Af)) <= 1e-6 m/s here.
            let s = th::musculotendon(&m, &p, &r, a, e.fiber_length, 0.0);
            assert!(
                s.fiber_velocity.abs() < 1e-6,
                "{} {}",
                m.key,
                s.fiber_velocity
            );
            assert!(close(s.tendon_force, e.tendon_force, 1e-12));
            assert_eq!(th::equilibrium_fiber_length(&m, &p, lmt, a), e.fiber_length);
        }
    }
}

#[test]
fn dual_numbers_give_the_jacobian() {
    let p = ThelenParams::default();
    let r = range();
    let m = muscle("tibant");
    let f = |a: f64, lm: f64, th_: f64| {
        let s = th::musculotendon(&m, &p, &r, a, lm, th_);
        (s.fiber_velocity, s.moment)
    };
    let (a, lm, t) = (0.6, 0.095, 0.2);
    let s = th::musculotendon(
        &m,
        &p,
        &r,
        seed(a, direction::ACTIVATION),
        seed(lm, direction::FIBER_LENGTH),
        seed(t, direction::ANGLE),
    );
    let gv = gradient(&s.fiber_velocity);
    let gm = gradient(&s.moment);
    for (i, (da, dl, dt)) in [(1e-6, 0.0, 0.0), (0.0, 1e-8, 0.0), (0.0, 0.0, 1e-7)]
        .into_iter()
        .enumerate()
    {
        let (vp, mp) = f(a + da, lm + dl, t + dt);
        let (vm, mm) = f(a - da, lm - dl, t - dt);
        let h = 2.0 * (da + dl + dt);
        let idx = [
            direction::ACTIVATION,
            direction::FIBER_LENGTH,
            direction::ANGLE,
        ][i];
        assert!(
            close(gv[idx], (vp - vm) / h, 1e-5),
            "{i}: {} {}",
            gv[idx],
            (vp - vm) / h
        );
        assert!(
            close(gm[idx], (mp - mm) / h, 1e-5),
            "{i}: {} {}",
            gm[idx],
            (mp - mm) / h
        );
    }
    let g = gradient(&th::activation_rate(
        1.0.into(),
        seed(0.3, direction::ACTIVATION),
        &p,
    ));
    let fd = (th::activation_rate(1.0, 0.3 + 1e-7, &p) - th::activation_rate(1.0, 0.3 - 1e-7, &p))
        / 2e-7;
    assert!(close(g[direction::ACTIVATION], fd, 1e-6));
}

// ---------------------------------------------------------------------------
// The reference cases against OpenSim 4.6
// ---------------------------------------------------------------------------

/// The ankle with Thelen2003 muscles: state [theta, omega, a_1, LM_1, ...].
struct ThelenAnkle {
    muscles: Vec<MuscleParams>,
    p: ThelenParams,
    range: AngleRange,
    inertia: f64,
    u: Vec<f64>,
    jac: DenseJacobian,
}

impl ThelenAnkle {
    fn new(muscles: Vec<MuscleParams>) -> Self {
        let n = 2 + 2 * muscles.len();
        ThelenAnkle {
            u: vec![0.0; muscles.len()],
            muscles,
            p: ThelenParams::default(),
            range: range(),
            inertia: thesis_foot_inertia(),
            jac: DenseJacobian::new(n),
        }
    }
}

impl StiffSystem for ThelenAnkle {
    fn dim(&self) -> usize {
        2 + 2 * self.muscles.len()
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        let mut moment = 0.0;
        for (i, m) in self.muscles.iter().enumerate() {
            let (ia, il) = (2 + 2 * i, 3 + 2 * i);
            let s = th::musculotendon(m, &self.p, &self.range, y[ia], y[il], y[0]);
            dydt[ia] = th::activation_rate(self.u[i], y[ia], &self.p);
            dydt[il] = s.fiber_velocity;
            moment += s.moment;
        }
        dydt[0] = y[1];
        dydt[1] = moment / self.inertia;
    }
    fn jacobian(&mut self, _t: f64, y: &[f64], dfdt: &mut [f64]) {
        dfdt.fill(0.0);
        let j = &mut self.jac.jac;
        j.fill(0.0);
        j[(0, 1)] = 1.0;
        use direction::*;
        for (i, m) in self.muscles.iter().enumerate() {
            let (ia, il) = (2 + 2 * i, 3 + 2 * i);
            let a: MuscleDual = seed(y[ia], ACTIVATION);
            let s = th::musculotendon(
                m,
                &self.p,
                &self.range,
                a,
                seed(y[il], FIBER_LENGTH),
                seed(y[0], ANGLE),
            );
            let ga = gradient(&th::activation_rate(self.u[i].into(), a, &self.p));
            let gv = gradient(&s.fiber_velocity);
            let gm = gradient(&s.moment);
            j[(ia, ia)] = ga[ACTIVATION];
            j[(il, ia)] = gv[ACTIVATION];
            j[(il, il)] = gv[FIBER_LENGTH];
            j[(il, 0)] = gv[ANGLE];
            j[(1, ia)] += gm[ACTIVATION] / self.inertia;
            j[(1, il)] += gm[FIBER_LENGTH] / self.inertia;
            j[(1, 0)] += gm[ANGLE] / self.inertia;
        }
    }
    fn factor(&mut self, gamma_h: f64) -> bool {
        self.jac.factor(gamma_h)
    }
    fn solve(&mut self, b: &mut [f64]) {
        self.jac.solve(b)
    }
}

/// The excitation of `key` in case `case` over the communication interval
/// that starts at `t` (MODEL.md 11; an input set at t holds from t on).
fn excitation(case: u32, key: &str, t: f64) -> f64 {
    match (case, key) {
        (1, "soleus") => {
            if t < 0.05 - 1e-12 {
                0.01
            } else {
                1.0
            }
        }
        (2, "tibant") => 1.0,
        (2, _) => 0.02,
        _ => unreachable!(),
    }
}

fn case_keys(case: u32) -> &'static [&'static str] {
    match case {
        1 => &["soleus"],
        _ => &["soleus", "gasmed", "gaslat", "tibant"],
    }
}

/// One output row: t, theta, omega, then per muscle (a, LM, FT).
type Row = Vec<f64>;

fn simulate(case: u32, rtol: f64) -> (Vec<Row>, ankle::solver::Stats) {
    let keys = case_keys(case);
    let muscles: Vec<MuscleParams> = keys.iter().map(|k| muscle(k)).collect();
    let mut sys = ThelenAnkle::new(muscles);
    let n = sys.dim();
    let mut y = vec![0.0; n];
    for (i, m) in sys.muscles.iter().enumerate() {
        // MODEL.md 10 with OpenSim's activation dynamics: a(0) = a_ss(u(0)) = u(0),
        // the fiber at OpenSim's equilibrium.
        let a0 = th::steady_state_activation(excitation(case, keys[i], 0.0), &sys.p);
        let lmt = m.path.length(0.0, &sys.range);
        y[2 + 2 * i] = a0;
        y[3 + 2 * i] = th::equilibrium_fiber_length(m, &sys.p, lmt, a0);
    }
    let mut solver = Rosenbrock::new(n, Settings::new(n, rtol, rtol * 1e-2));
    let record = |sys: &ThelenAnkle, t: f64, y: &[f64]| {
        let mut row = vec![t, y[0], y[1]];
        for (i, m) in sys.muscles.iter().enumerate() {
            let s = th::musculotendon(m, &sys.p, &sys.range, y[2 + 2 * i], y[3 + 2 * i], y[0]);
            row.extend([y[2 + 2 * i], s.fiber_length, s.tendon_force]);
        }
        row
    };
    let mut rows = vec![record(&sys, 0.0, &y)];
    let dt = 0.001;
    for k in 0..200 {
        let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
        for (i, key) in keys.iter().enumerate() {
            sys.u[i] = excitation(case, key, t0);
        }
        solver
            .integrate(&mut sys, t0, t1, &mut y)
            .unwrap_or_else(|e| panic!("case {case} at t = {t0}: {e}"));
        rows.push(record(&sys, t1, &y));
    }
    (rows, solver.stats())
}

fn read_csv(path: &str) -> (Vec<String>, Vec<Row>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect())
        .collect();
    (header, rows)
}

fn write_csv(path: &std::path::Path, header: &[String], rows: &[Row]) {
    let mut s = header.join(",") + "\n";
    for r in rows {
        s += &r
            .iter()
            .map(|x| format!("{x:e}"))
            .collect::<Vec<_>>()
            .join(",");
        s += "\n";
    }
    std::fs::write(path, s).unwrap();
}

/// Largest differences over 0..0.2 s between `ours` and OpenSim's rows:
/// angle in deg, then per muscle (FT in % of F0, LM in mm).
struct Differences {
    angle_deg: (f64, f64),
    per_muscle: Vec<(String, f64, f64, f64, f64)>, // key, dFT %F0, t, dLM mm, t
}

fn differences(case: u32, ours: &[Row], theirs: &[Row]) -> Differences {
    assert_eq!(ours.len(), theirs.len());
    let mut angle = (0.0f64, 0.0);
    let keys = case_keys(case);
    let mut per: Vec<(String, f64, f64, f64, f64)> = keys
        .iter()
        .map(|k| (k.to_string(), 0.0, 0.0, 0.0, 0.0))
        .collect();
    for (o, t) in ours.iter().zip(theirs) {
        assert!(
            (o[0] - t[0]).abs() < 1e-12,
            "time grids differ: {} {}",
            o[0],
            t[0]
        );
        let d = (o[1] - t[1]).abs().to_degrees();
        if d > angle.0 {
            angle = (d, o[0]);
        }
        for (i, k) in keys.iter().enumerate() {
            let f0 = muscle(k).max_isometric_force;
            let dft = (o[5 + 3 * i] - t[5 + 3 * i]).abs() / f0 * 100.0;
            let dlm = (o[4 + 3 * i] - t[4 + 3 * i]).abs() * 1e3;
            if dft > per[i].1 {
                per[i].1 = dft;
                per[i].2 = o[0];
            }
            if dlm > per[i].3 {
                per[i].3 = dlm;
                per[i].4 = o[0];
            }
        }
    }
    Differences {
        angle_deg: angle,
        per_muscle: per,
    }
}

#[test]
fn reference_cases_match_opensim_4_6() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/validation/data");
    let out = std::env::var_os("THELEN_VALIDATION_OUT").map(std::path::PathBuf::from);
    let mut table = String::from(
        "| case | quantity | max difference | at t [s] | target |\n|---|---|---|---|---|\n",
    );
    let mut failures = vec![];
    for case in [1u32, 2] {
        let (header, theirs) = read_csv(&format!("{dir}/opensim_case{case}.csv"));
        let (ours, stats) = simulate(case, 1e-10);
        println!(
            "case {case}: RODAS4 rtol 1e-10: {} accepted, {} rejected steps",
            stats.accepted, stats.rejected
        );
        if let Some(out) = &out {
            std::fs::create_dir_all(out).unwrap();
            write_csv(&out.join(format!("rust_case{case}.csv")), &header, &ours);
        }
        let d = differences(case, &ours, &theirs);
        println!(
            "case {case}: angle {:.3e} deg at t = {:.3}",
            d.angle_deg.0, d.angle_deg.1
        );
        table += &format!(
            "| {case} | ankle angle | {:.2e} deg | {:.3} | 0.05 deg |\n",
            d.angle_deg.0, d.angle_deg.1
        );
        if d.angle_deg.0 > 0.05 {
            failures.push(format!(
                "case {case}: angle differs by {} deg",
                d.angle_deg.0
            ));
        }
        for (k, dft, tft, dlm, tlm) in &d.per_muscle {
            println!("case {case}: {k}: FT {dft:.3e} % F0 at t = {tft:.3}, LM {dlm:.3e} mm at t = {tlm:.3}");
            table += &format!(
                "| {case} | {k} tendon force | {dft:.2e} % of F0 | {tft:.3} | 0.5 % of F0 |\n"
            );
            table += &format!("| {case} | {k} fiber length | {dlm:.2e} mm | {tlm:.3} | |\n");
            if *dft > 0.5 {
                failures.push(format!(
                    "case {case}: {k} tendon force differs by {dft} % of F0"
                ));
            }
        }
    }
    print!("{table}");
    if let Some(out) = &out {
        std::fs::write(out.join("differences.md"), &table).unwrap();
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

// ---------------------------------------------------------------------------
// The thesis model against OpenSim, difference by difference
// ---------------------------------------------------------------------------

use ankle::model::params::MuscleConstants;
use ankle::model::scalar::Scalar;

/// Which parts of the OpenSim Thelen2003 muscle are replaced by the thesis
/// model's (MODEL.md 4 to 7). All false: OpenSim's muscle; all true: the
/// thesis model of src/model/muscle.rs and src/model/activation.rs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Swap {
    /// Active force-length: Günther's parabola (width 0.6) for Thelen's Gaussian.
    fl: bool,
    /// Passive force-length: Buchanan's exponential for Thelen's.
    passive: bool,
    /// Force-velocity: the thesis's inverse of Thelen's original curve, with
    /// its guard and clamps, for OpenSim's calcdlceN with its extrapolation.
    fv: bool,
    /// Tendon: Zajac's curve for Thelen's (toe region + linear).
    tendon: bool,
    /// Activation: Zajac's dynamics and steady state (no clamp) for OpenSim's
    /// first-order model with its clamp to [0.01, 1].
    activation: bool,
    /// Pennation limit: 89° (fiber resting at LMmin) for OpenSim's acos(0.1)
    /// with its fiber length clamp.
    pennation: bool,
}

const THESIS: Swap = Swap {
    fl: true,
    passive: true,
    fv: true,
    tendon: true,
    activation: true,
    pennation: true,
};

/// The fiber velocity and tendon force of the mixed muscle; (dLM/dt, FT, LM reported).
#[allow(clippy::too_many_arguments)]
fn mixed_muscle<S: Scalar>(
    m: &MuscleParams,
    p: &ThelenParams,
    k: &MuscleConstants,
    range: &AngleRange,
    sw: Swap,
    a: S,
    lm: S,
    theta: S,
) -> (S, S, S, S) {
    use ankle::model::scalar::c;
    let f0 = m.max_isometric_force;
    let l0 = m.optimal_fiber_length;
    let lts = m.tendon_slack_length;
    let (lmt, slope) = m.path.length_and_slope(theta, range);
    let r = -slope;
    // Pennation and the fiber length the forces are computed at.
    let (lmc, cos_a, lmin) = if sw.pennation {
        let h = ankle::model::pennation::thickness(l0, m.optimal_pennation_angle);
        (
            lm,
            ankle::model::pennation::cos_pennation(lm, h),
            ankle::model::pennation::min_fiber_length(h),
        )
    } else {
        let pen = th::Pennation::of(m, p);
        let lmc = pen.clamp_fiber_length(lm);
        (lmc, pen.angle(lmc).cos(), pen.minimum_fiber_length)
    };
    let l = lmc / l0;
    let fl = if sw.fl {
        ankle::model::fiber::active_force_length(l, k.width)
    } else {
        th::active_force_length(l, p)
    };
    let fpe = if sw.passive {
        ankle::model::fiber::passive_force_length(l)
    } else {
        th::passive_force_length(l, p)
    };
    let lt = lmt - lmc * cos_a;
    let eps = lt / lts - 1.0;
    let ft = if sw.tendon {
        ankle::model::tendon::force_strain(eps)
    } else {
        th::tendon_force_strain(eps, p)
    } * f0;
    let aa = if sw.activation {
        a
    } else {
        th::clamp_activation(a, p)
    };
    let afalfv = ft / (cos_a * f0) - fpe; // a·fl·fv
    let mut vm = if sw.fv {
        // MODEL.md 7.
        let afl = aa * fl;
        let f = if afl.re() < 1e-6 {
            c(0.01)
        } else {
            afalfv / afl
        };
        let f = if f.re() < 0.01 {
            c(0.01)
        } else if f.re() > 1.79 {
            c(1.79)
        } else {
            f
        };
        ankle::model::fiber::force_velocity_inverse(f, k.vmax * l0)
    } else {
        th::fiber_velocity_normalized(aa, fl, afalfv, p).0 * (p.max_contraction_velocity * l0)
    };
    // The fiber rests at its minimum length while it would shorten.
    if lm.re() <= lmin && vm.re() <= 0.0 {
        vm = c(0.0);
    }
    (vm, ft, r * ft, lmc)
}

fn mixed_activation_rate<S: Scalar>(
    sw: Swap,
    u: f64,
    a: S,
    p: &ThelenParams,
    k: &MuscleConstants,
) -> S {
    if sw.activation {
        ankle::model::activation::activation_rate(S::from(u), a, k.t_act, k.beta)
    } else {
        th::activation_rate(S::from(u), a, p)
    }
}

/// Static equilibrium with the fiber at rest, longest root (MODEL.md 10's
/// rule; OpenSim's Newton finds the same root in both cases here).
fn mixed_equilibrium(
    m: &MuscleParams,
    p: &ThelenParams,
    k: &MuscleConstants,
    sw: Swap,
    lmt: f64,
    a: f64,
) -> f64 {
    let fv_rest = if sw.fv {
        ankle::model::muscle::force_velocity_at_rest()
    } else {
        1.0
    };
    let r = range();
    let lmin = if sw.pennation {
        ankle::model::pennation::min_fiber_length(ankle::model::pennation::thickness(
            m.optimal_fiber_length,
            m.optimal_pennation_angle,
        ))
    } else {
        th::Pennation::of(m, p).minimum_fiber_length
    };
    let aa = if sw.activation {
        a
    } else {
        th::clamp_activation(a, p)
    };
    // Residual FT - (a·fl·fv_rest + fpe)·F0·cos(alpha), from the force a fiber
    // at rest develops: invert mixed_muscle's a·fl·fv at fv = fv_rest.
    let g = |lm: f64| {
        let (_, ft, _, _) = mixed_muscle(m, p, k, &r, sw, aa, lm, 0.0);
        let l0 = m.optimal_fiber_length;
        let (cos_a, l) = if sw.pennation {
            let h = ankle::model::pennation::thickness(l0, m.optimal_pennation_angle);
            (ankle::model::pennation::cos_pennation(lm, h), lm / l0)
        } else {
            let pen = th::Pennation::of(m, p);
            (pen.angle(lm).cos(), lm / l0)
        };
        let fl = if sw.fl {
            ankle::model::fiber::active_force_length(l, k.width)
        } else {
            th::active_force_length(l, p)
        };
        let fpe = if sw.passive {
            ankle::model::fiber::passive_force_length(l)
        } else {
            th::passive_force_length(l, p)
        };
        ft - (aa * fl * fv_rest + fpe) * m.max_isometric_force * cos_a
    };
    let _ = lmt;
    let hi0 = 2.0 * m.optimal_fiber_length;
    let n = 4000;
    let step = (hi0 - lmin) / n as f64;
    let mut hi = hi0;
    assert!(g(hi) < 0.0);
    for i in 1..=n {
        let lo = hi0 - step * i as f64;
        if g(lo) >= 0.0 {
            let (mut lo, mut hi) = (lo, hi);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if g(mid) >= 0.0 {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            return if g(lo).abs() <= g(hi).abs() { lo } else { hi };
        }
        hi = lo;
    }
    lmin
}

/// The ankle with mixed muscles (dense Jacobian by dual numbers).
struct MixedAnkle {
    base: ThelenAnkle,
    k: MuscleConstants,
    sw: Swap,
}

impl StiffSystem for MixedAnkle {
    fn dim(&self) -> usize {
        self.base.dim()
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        let b = &self.base;
        let mut moment = 0.0;
        for (i, m) in b.muscles.iter().enumerate() {
            let (ia, il) = (2 + 2 * i, 3 + 2 * i);
            let (v, _, mo, _) =
                mixed_muscle(m, &b.p, &self.k, &b.range, self.sw, y[ia], y[il], y[0]);
            dydt[ia] = mixed_activation_rate(self.sw, b.u[i], y[ia], &b.p, &self.k);
            dydt[il] = v;
            moment += mo;
        }
        dydt[0] = y[1];
        dydt[1] = moment / b.inertia;
    }
    fn jacobian(&mut self, _t: f64, y: &[f64], dfdt: &mut [f64]) {
        dfdt.fill(0.0);
        use direction::*;
        let (sw, k) = (self.sw, self.k);
        let b = &mut self.base;
        let j = &mut b.jac.jac;
        j.fill(0.0);
        j[(0, 1)] = 1.0;
        for (i, m) in b.muscles.iter().enumerate() {
            let (ia, il) = (2 + 2 * i, 3 + 2 * i);
            let a: MuscleDual = seed(y[ia], ACTIVATION);
            let (v, _, mo, _) = mixed_muscle(
                m,
                &b.p,
                &k,
                &b.range,
                sw,
                a,
                seed(y[il], FIBER_LENGTH),
                seed(y[0], ANGLE),
            );
            let ga = gradient(&mixed_activation_rate(sw, b.u[i], a, &b.p, &k));
            let (gv, gm) = (gradient(&v), gradient(&mo));
            j[(ia, ia)] = ga[ACTIVATION];
            j[(il, ia)] = gv[ACTIVATION];
            j[(il, il)] = gv[FIBER_LENGTH];
            j[(il, 0)] = gv[ANGLE];
            j[(1, ia)] += gm[ACTIVATION] / b.inertia;
            j[(1, il)] += gm[FIBER_LENGTH] / b.inertia;
            j[(1, 0)] += gm[ANGLE] / b.inertia;
        }
    }
    fn factor(&mut self, gamma_h: f64) -> bool {
        self.base.jac.factor(gamma_h)
    }
    fn solve(&mut self, b: &mut [f64]) {
        self.base.jac.solve(b)
    }
}

fn simulate_mixed(case: u32, sw: Swap, rtol: f64) -> Vec<Row> {
    let keys = case_keys(case);
    let muscles: Vec<MuscleParams> = keys.iter().map(|k| muscle(k)).collect();
    let mut sys = MixedAnkle {
        base: ThelenAnkle::new(muscles),
        k: MuscleConstants::default(),
        sw,
    };
    let n = sys.dim();
    let mut y = vec![0.0; n];
    for i in 0..keys.len() {
        let u0 = excitation(case, keys[i], 0.0);
        let a0 = if sw.activation {
            ankle::model::activation::steady_state_activation(u0, sys.k.beta)
        } else {
            th::steady_state_activation(u0, &sys.base.p)
        };
        let m = &sys.base.muscles[i];
        let lmt = m.path.length(0.0, &sys.base.range);
        y[2 + 2 * i] = a0;
        y[3 + 2 * i] = mixed_equilibrium(m, &sys.base.p, &sys.k, sw, lmt, a0);
    }
    let mut solver = Rosenbrock::new(n, Settings::new(n, rtol, rtol * 1e-2));
    let record = |sys: &MixedAnkle, t: f64, y: &[f64]| {
        let b = &sys.base;
        let mut row = vec![t, y[0], y[1]];
        for (i, m) in b.muscles.iter().enumerate() {
            let (_, ft, _, lmc) = mixed_muscle(
                m,
                &b.p,
                &sys.k,
                &b.range,
                sys.sw,
                y[2 + 2 * i],
                y[3 + 2 * i],
                y[0],
            );
            row.extend([y[2 + 2 * i], lmc, ft]);
        }
        row
    };
    let mut rows = vec![record(&sys, 0.0, &y)];
    for step in 0..200 {
        let (t0, t1) = (step as f64 * 0.001, (step + 1) as f64 * 0.001);
        for (i, key) in keys.iter().enumerate() {
            sys.base.u[i] = excitation(case, key, t0);
        }
        solver
            .integrate(&mut sys, t0, t1, &mut y)
            .unwrap_or_else(|e| panic!("case {case} {sw:?} at t = {t0}: {e}"));
        rows.push(record(&sys, t1, &y));
    }
    rows
}

/// The thesis model through the crate's own Simulation (the FMU's model).
fn simulate_thesis(case: u32, rtol: f64) -> Vec<Row> {
    use ankle::simulation::Simulation;
    let keys = case_keys(case);
    let mut params = ModelParams::default();
    for m in params.muscles.iter_mut() {
        m.enabled = keys.contains(&m.key.as_str());
    }
    let idx: Vec<usize> = keys
        .iter()
        .map(|k| params.muscles.iter().position(|m| &m.key == k).unwrap())
        .collect();
    let all: Vec<String> = params.muscles.iter().map(|m| m.key.clone()).collect();
    let u = |t: f64, key: &str| {
        if keys.contains(&key) {
            excitation(case, key, t)
        } else {
            0.01
        }
    };
    let mut sim = Simulation::new(params);
    sim.set_tolerance(rtol);
    for (i, k) in all.iter().enumerate() {
        sim.set_excitation(i, u(0.0, k));
    }
    sim.initialize(0.0).unwrap();
    let record = |sim: &Simulation| {
        let o = sim.outputs();
        let mut row = vec![sim.time(), o.joint.angle, o.joint.angular_velocity];
        for &i in &idx {
            let mo = &o.muscles[i];
            row.extend([mo.activation, mo.fiber_length, mo.tendon_force]);
        }
        row
    };
    let mut rows = vec![record(&sim)];
    for step in 0..200 {
        let t0 = step as f64 * 0.001;
        for (i, k) in all.iter().enumerate() {
            sim.set_excitation(i, u(t0, k));
        }
        sim.step(0.001).unwrap();
        rows.push(record(&sim));
    }
    rows
}

#[test]
fn mixed_muscle_reproduces_both_models() {
    let p = ThelenParams::default();
    let k = MuscleConstants::default();
    let r = range();
    for m in gait2392_ankle_muscles() {
        for (a, lm, t) in [(0.3, 0.9, 0.1), (1.0, 1.05, -0.3), (0.05, 1.2, 0.4)] {
            let lm = lm * m.optimal_fiber_length;
            let o = th::musculotendon(&m, &p, &r, a, lm, t);
            let (v, ft, mo, _) = mixed_muscle(&m, &p, &k, &r, Swap::default(), a, lm, t);
            // Same formulas, evaluated in a different order (last-bit differences).
            assert!(
                close(v, o.fiber_velocity, 1e-14),
                "{} {v} {}",
                m.key,
                o.fiber_velocity
            );
            assert!(close(ft, o.tendon_force, 1e-14));
            assert!(close(mo, o.moment, 1e-14));
            let s = ankle::model::muscle::musculotendon(
                &m,
                &ankle::model::muscle::FiberGeometry::of(&m),
                &k,
                &r,
                a,
                lm,
                t,
            );
            let (v, ft, mo, _) = mixed_muscle(&m, &p, &k, &r, THESIS, a, lm, t);
            assert!(
                close(v, s.fiber_velocity, 1e-13),
                "{} {v} {}",
                m.key,
                s.fiber_velocity
            );
            assert!(close(ft, s.tendon_force, 1e-13));
            assert!(close(mo, s.moment, 1e-13));
        }
    }
}

/// Largest angle difference (deg) and largest tendon-force difference (% of
/// F0, over the muscles) between two runs.
fn max_diffs(case: u32, a: &[Row], b: &[Row]) -> (f64, f64) {
    let d = differences(case, a, b);
    (
        d.angle_deg.0,
        d.per_muscle.iter().map(|x| x.1).fold(0.0, f64::max),
    )
}

#[test]
fn thesis_model_against_opensim_difference_by_difference() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/validation/data");
    let out = std::env::var_os("THELEN_VALIDATION_OUT").map(std::path::PathBuf::from);
    let variants: [(&str, Swap); 6] = [
        (
            "active force-length",
            Swap {
                fl: true,
                ..Swap::default()
            },
        ),
        (
            "force-velocity",
            Swap {
                fv: true,
                ..Swap::default()
            },
        ),
        (
            "tendon force-strain",
            Swap {
                tendon: true,
                ..Swap::default()
            },
        ),
        (
            "activation dynamics",
            Swap {
                activation: true,
                ..Swap::default()
            },
        ),
        (
            "passive force-length",
            Swap {
                passive: true,
                ..Swap::default()
            },
        ),
        (
            "pennation limit",
            Swap {
                pennation: true,
                ..Swap::default()
            },
        ),
    ];
    let mut table = String::from(
        "| OpenSim's Thelen2003 with the thesis's ... | case 1: angle [deg] | case 1: FT [% F0] | case 2: angle [deg] | case 2: FT [% F0] |\n|---|---|---|---|---|\n",
    );
    let mut theirs = vec![];
    for case in [1u32, 2] {
        theirs.push(read_csv(&format!("{dir}/opensim_case{case}.csv")));
    }
    let thesis: Vec<Vec<Row>> = [1u32, 2]
        .iter()
        .map(|&c| simulate_thesis(c, 1e-10))
        .collect();
    let all_mixed: Vec<Vec<Row>> = [1u32, 2]
        .iter()
        .map(|&c| simulate_mixed(c, THESIS, 1e-10))
        .collect();
    for (ci, case) in [1u32, 2].into_iter().enumerate() {
        // The mixed ankle with everything swapped is the thesis model.
        let (da, dft) = max_diffs(case, &all_mixed[ci], &thesis[ci]);
        println!("case {case}: mixed(all) vs Simulation: {da:.2e} deg, {dft:.2e} % F0");
        assert!(da < 1e-4 && dft < 1e-4, "case {case}: {da} deg {dft} %");
        if let Some(out) = &out {
            std::fs::create_dir_all(out).unwrap();
            write_csv(
                &out.join(format!("thesis_case{case}.csv")),
                &theirs[ci].0,
                &thesis[ci],
            );
        }
    }
    for (name, sw) in [("all of it (the thesis model)", THESIS)]
        .into_iter()
        .chain(variants)
    {
        let mut r = [(0.0, 0.0); 2];
        for (ci, case) in [1u32, 2].into_iter().enumerate() {
            let rows = if sw == THESIS {
                thesis[ci].clone()
            } else {
                simulate_mixed(case, sw, 1e-10)
            };
            r[ci] = max_diffs(case, &rows, &theirs[ci].1);
        }
        table += &format!(
            "| {name} | {:.3} | {:.2} | {:.3} | {:.2} |\n",
            r[0].0, r[0].1, r[1].0, r[1].1
        );
    }
    print!("{table}");
    if let Some(out) = &out {
        std::fs::write(out.join("decomposition.md"), &table).unwrap();
    }
}
