//! Event location in the FMU's own integrator (issue 12): the Co-Simulation
//! error against a tight run follows the tolerance across the switches of
//! the right-hand side (case 1: the fiber reaches its minimum length and the
//! angle leaves the fitted range), at 0.1, 1 and 10 ms communication steps;
//! and the located switch times agree between step sizes.

use ankle::model::params::ModelParams;
use ankle::simulation::Simulation;

/// Case 1 (MODEL.md 11): the soleus alone, u = 0.01 before 0.05 s, then 1.
fn case1() -> Simulation {
    let mut p = ModelParams::default();
    p.muscles.iter_mut().skip(1).for_each(|m| m.enabled = false);
    Simulation::new(p)
}

/// The angle at every communication point of case 1 with step `h` and
/// relative tolerance `tol`, and the number of located events.
fn run(h: f64, tol: f64) -> (Vec<f64>, u64) {
    let mut sim = case1();
    sim.set_tolerance(tol);
    sim.set_excitation(0, 0.01);
    sim.initialize(0.0).unwrap();
    let n = (0.2 / h).round() as usize;
    let mut angles = Vec::with_capacity(n);
    for k in 0..n {
        let t = k as f64 * h;
        sim.set_excitation(0, if t < 0.05 - 1e-12 { 0.01 } else { 1.0 });
        sim.step_to(t, t + h).unwrap();
        angles.push(sim.state()[0]);
    }
    (angles, sim.events_located())
}

fn max_error(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn co_simulation_error_falls_with_the_tolerance_across_the_switches() {
    for h in [1e-4f64, 1e-3, 1e-2] {
        let (tight, _) = run(h, 1e-12);
        let mut errors = Vec::new();
        for tol in [1e-4, 1e-6, 1e-8] {
            let (angles, events) = run(h, tol);
            let e = max_error(&angles, &tight);
            println!("case 1, step {h} s, tol {tol:e}: max angle error {e:.2e} rad, {events} located events");
            assert!(events > 0, "no switch was located");
            errors.push(e);
        }
        // The error stays within the tolerance (angles of about 2 rad,
        // nominal 1) and does not grow as it tightens (before: 3.5e-5 rad at
        // 0.1 ms steps for 1e-4 and 1e-6 alike, above the tolerance 1e-6).
        for (e, tol) in errors.iter().zip([1e-4, 1e-6, 1e-8]) {
            assert!(*e < 10.0 * tol, "h = {h}: {errors:?}");
        }
        assert!(
            errors[1] <= errors[0] * 1.01 && errors[2] < errors[1],
            "h = {h}: {errors:?}"
        );
    }
}

/// Every switch case 1 passes, as (time, indicator index), located by the
/// integrator with communication step `h` and tolerance `tol`.
fn switches(h: f64, tol: f64) -> Vec<(f64, usize)> {
    let mut sim = case1();
    sim.set_tolerance(tol);
    sim.set_excitation(0, 0.01);
    sim.initialize(0.0).unwrap();
    let n = (0.2 / h).round() as usize;
    let mut found: Vec<(f64, usize)> = Vec::new();
    for k in 0..n {
        let t = k as f64 * h;
        sim.set_excitation(0, if t < 0.05 - 1e-12 { 0.01 } else { 1.0 });
        sim.step_to(t, t + h).unwrap();
        while let Some(e) = sim.located_event(found.len() as u64) {
            found.push(e);
        }
    }
    assert_eq!(found.len() as u64, sim.events_located());
    found
}

/// Indicator 0: the angle at the lower end of the fitted range; 2 + 6:
/// the soleus's LMmin rest (MODEL.md 6; [`ankle::model::mtu::MTU_SWITCHES`]).
const ANGLE_RANGE_MIN: usize = 0;
const SOLEUS_REST: usize = 2 + 6;

#[test]
fn switches_are_located_at_the_same_times_at_every_step_size() {
    let reference = switches(1e-4, 1e-12);
    println!("tight: {reference:?}");
    let kinds: Vec<usize> = reference.iter().map(|e| e.1).collect();
    assert!(kinds.contains(&ANGLE_RANGE_MIN), "{reference:?}");
    assert!(kinds.contains(&SOLEUS_REST), "{reference:?}");
    for h in [1e-4, 1e-3, 1e-2] {
        for tol in [1e-6, 1e-8] {
            let found = switches(h, tol);
            println!("step {h} s, tol {tol:e}: {found:?}");
            assert_eq!(found.len(), reference.len(), "{found:?}");
            for (e, r) in found.iter().zip(&reference) {
                assert_eq!(e.1, r.1);
                // The angle moves at up to ~15 rad/s there, so an error of
                // tol in the state is tol/15 s in time; slower indicators (the LMmin rest) more: 100·tol.
                assert!((e.0 - r.0).abs() < 100.0 * tol, "{e:?} vs {r:?}");
            }
        }
    }
}

/// Case 2's excitations (soleus, gaslat 0.02, tibant 1; gasmed disabled)
/// against an external moment of 150 N·m, run to 0.2 s with communication
/// step `h`: the angle there, the integrator's step attempts (accepted plus
/// rejected), the located events and the sliding modes detected.
fn case2_against_150_nm(h: f64) -> (f64, u64, u64, u64) {
    let mut p = ModelParams::default();
    p.muscles[1].enabled = false;
    let mut sim = Simulation::new(p);
    for (i, u) in [0.02, 0.02, 0.02, 1.0].into_iter().enumerate() {
        sim.set_excitation(i, u);
    }
    sim.set_external_moment(150.0);
    sim.initialize(0.0).unwrap();
    let n = (0.2 / h).round() as usize;
    for k in 0..n {
        let t = k as f64 * h;
        if let Err(e) = sim.step_to(t, t + h) {
            panic!("step {h} s: the step from t = {t} failed: {e}");
        }
    }
    let s = sim.solver_stats();
    (
        sim.state()[0],
        s.accepted + s.rejected,
        sim.events_located(),
        sim.sliding_modes_detected(),
    )
}

/// From t = 0.1037 s the soleus is stretched until a·fl reaches the
/// thesis's guard (1e-6, MODEL.md 7): above it the clamped argument 1.79
/// lengthens the fiber at +0.45 m/s, below it f = 0.01 shortens it at
/// -0.49 m/s, so the state slides along a·fl = 1e-6. Locating each crossing
/// ended every step 1e-12 s past the switch and the next one crossed back:
/// 100,000 steps (99,944 located events) in one call without passing
/// t = 0.10371 s, at any communication step. The integrator now stops
/// locating an indicator that the step after its switch crosses back, for
/// the rest of the call, and steps through the chattering under error
/// control (measured: 241,576 step attempts at 1 ms, 241,557 at 20 ms,
/// 94 and 60 located events, 36 and 10 sliding modes; angles at 0.2 s
/// 1.6452401 and 1.6452473 rad).
#[test]
fn a_sliding_mode_on_the_force_velocity_guard_does_not_stall_the_integrator() {
    let mut angles = Vec::new();
    for h in [1e-3, 2e-2] {
        let (angle, attempts, events, sliding) = case2_against_150_nm(h);
        println!(
            "step {h} s: angle {angle} rad at 0.2 s, {attempts} step attempts, \
             {events} located events, {sliding} sliding modes"
        );
        assert!(angle.is_finite());
        assert!(sliding > 0, "no sliding mode detected at step {h} s");
        // Zeno before: ~1e5 located events in one call.
        assert!(events < 1000, "step {h} s: {events} located events");
        // The chattering costs ~2.4e5 attempts; a stall would be unbounded
        // (and fail the call at 1e5 attempts).
        assert!(attempts < 400_000, "step {h} s: {attempts} attempts");
        angles.push(angle);
    }
    assert!((angles[0] - angles[1]).abs() < 1e-4, "{angles:?}");
}

/// y' = -1 where y > 0 and +1 where y <= 0 (`relay`), or y' = -1
/// everywhere; the indicator is y. The relay's surface y = 0 attracts from
/// both sides: the exact solution reaches it at t = 1 and stays there.
struct Relay {
    relay: bool,
    lin: ankle::solver::DenseJacobian,
}

impl ankle::solver::StiffSystem for Relay {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        dydt[0] = if y[0] > 0.0 || !self.relay { -1.0 } else { 1.0 };
    }
    fn jacobian(&mut self, _t: f64, _y: &[f64], dfdt: &mut [f64]) {
        dfdt[0] = 0.0;
        self.lin.jac[(0, 0)] = 0.0;
    }
    fn factor(&mut self, gamma_h: f64) -> bool {
        self.lin.factor(gamma_h)
    }
    fn solve(&mut self, b: &mut [f64]) {
        self.lin.solve(b)
    }
    fn event_count(&self) -> usize {
        1
    }
    fn event_indicators(&self, _t: f64, y: &[f64], z: &mut [f64]) {
        z[0] = y[0];
    }
}

/// Integrates `Relay` from y = 1 over (0, 1.001) in `calls` calls: y at
/// the end, the step attempts, located events and sliding modes.
fn relay(relay: bool, calls: usize) -> (f64, u64, u64, u64) {
    use ankle::solver::{Rosenbrock, Settings};
    let mut sys = Relay {
        relay,
        lin: ankle::solver::DenseJacobian::new(1),
    };
    let mut solver = Rosenbrock::new(1, Settings::new(1, 1e-6, 1e-6));
    let mut y = [1.0];
    let h = 1.001 / calls as f64;
    for k in 0..calls {
        let t = k as f64 * h;
        solver.integrate(&mut sys, t, t + h, &mut y).unwrap();
    }
    let s = solver.stats();
    (
        y[0],
        s.accepted + s.rejected,
        solver.events_located(),
        solver.sliding_modes_detected(),
    )
}

#[test]
fn a_relay_slides_on_its_surface_and_a_crossing_is_still_located() {
    for calls in [1, 10] {
        // A transversal crossing: located once, no sliding, exact.
        let (y, _, events, sliding) = relay(false, calls);
        println!("y' = -1, {calls} calls: y = {y:e}, {events} events, {sliding} sliding");
        assert_eq!((events, sliding), (1, 0));
        assert!((y + 0.001).abs() < 1e-9, "{y}");
        // The relay: the first crossing is located, the step after it
        // crosses back, and the last millisecond is stepped through under
        // error control (before, every step ended 1e-12 s past the switch:
        // 1e5 steps covered 1e-7 s). The chattering itself is costly: the
        // jump in f limits the steps to ~1e-7 s at tolerance 1e-6.
        let (y, attempts, events, sliding) = relay(true, calls);
        println!(
            "relay, {calls} calls: y = {y:e}, {attempts} attempts, {events} events, {sliding} sliding"
        );
        assert!(
            sliding >= 1 && events <= 2 * calls as u64,
            "{events} {sliding}"
        );
        assert!(y.abs() < 1e-5, "{y}");
        assert!(attempts < 50_000, "{attempts}");
    }
}
