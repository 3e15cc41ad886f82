//! A sweep of demanding scenarios through the Co-Simulation integrator, to
//! find runs that stall (too many steps in one call) or crawl: for each,
//! at communication steps of 0.2 s, 20 ms and 1 ms to 0.2 s, whether it
//! completed, the step attempts (accepted plus rejected), the located
//! events, the sliding modes detected and the wall-clock time.
//!
//!     cargo run --release --example event_sweep

use ankle::model::params::{ControlMode, JointMode, ModelParams, MuscleModel};
use ankle::simulation::Simulation;
use std::time::Instant;

/// One scenario: the parameters, the excitations, the external moment
/// and, for prescribed kinematics, the angle and its rate at time t.
struct Scenario {
    name: &'static str,
    params: fn() -> ModelParams,
    excitation: [f64; 4],
    moment: f64,
    prescribed: Option<fn(f64) -> (f64, f64)>,
}

fn thesis() -> ModelParams {
    ModelParams::default()
}
fn without_gasmed() -> ModelParams {
    let mut p = ModelParams::default();
    p.muscles[1].enabled = false;
    p
}
fn thelen_without_gasmed() -> ModelParams {
    let mut p = without_gasmed();
    p.muscle_model = MuscleModel::Thelen2003;
    p
}
fn thelen() -> ModelParams {
    let mut p = thesis();
    p.muscle_model = MuscleModel::Thelen2003;
    p
}
fn fiber_length() -> ModelParams {
    let mut p = thesis();
    p.control_mode = ControlMode::FiberLength;
    p
}
fn fiber_length_without_gasmed() -> ModelParams {
    let mut p = without_gasmed();
    p.control_mode = ControlMode::FiberLength;
    p
}
fn prescribed() -> ModelParams {
    let mut p = thesis();
    p.joint_mode = JointMode::PrescribedKinematics;
    p
}
fn prescribed_thelen() -> ModelParams {
    let mut p = prescribed();
    p.muscle_model = MuscleModel::Thelen2003;
    p
}
/// 0.6 rad at 10 Hz: up to 38 rad/s.
fn fast_angle(t: f64) -> (f64, f64) {
    let w = 2.0 * std::f64::consts::PI * 10.0;
    (0.6 * (w * t).sin(), 0.6 * w * (w * t).cos())
}

const CASE2: [f64; 4] = [0.02, 0.02, 0.02, 1.0];
const PLANTAR: [f64; 4] = [1.0, 1.0, 1.0, 0.02];

fn scenarios() -> Vec<Scenario> {
    let s = |name, params, excitation, moment| Scenario {
        name,
        params,
        excitation,
        moment,
        prescribed: None,
    };
    let mut v = vec![
        s(
            "case 2, no gasmed, +150 N.m",
            without_gasmed as fn() -> ModelParams,
            CASE2,
            150.0,
        ),
        s("case 2, +150 N.m", thesis, CASE2, 150.0),
        s("case 2, +300 N.m", thesis, CASE2, 300.0),
        s("case 2, no gasmed, +300 N.m", without_gasmed, CASE2, 300.0),
        s("case 2, -300 N.m", thesis, CASE2, -300.0),
        s("plantarflexors 1, -150 N.m", thesis, PLANTAR, -150.0),
        s("plantarflexors 1, -300 N.m", thesis, PLANTAR, -300.0),
        s("plantarflexors 1, +300 N.m", thesis, PLANTAR, 300.0),
        s(
            "thelen, case 2, no gasmed, +150 N.m",
            thelen_without_gasmed,
            CASE2,
            150.0,
        ),
        s("thelen, case 2, +300 N.m", thelen, CASE2, 300.0),
        s(
            "thelen, plantarflexors 1, -300 N.m",
            thelen,
            PLANTAR,
            -300.0,
        ),
        s(
            "fiber length, case 2, no gasmed, +150 N.m",
            fiber_length_without_gasmed,
            CASE2,
            150.0,
        ),
        s("fiber length, case 2, +300 N.m", fiber_length, CASE2, 300.0),
        s(
            "fiber length, plantarflexors 1, -300 N.m",
            fiber_length,
            PLANTAR,
            -300.0,
        ),
    ];
    for (name, params, excitation) in [
        (
            "prescribed 0.6 rad at 10 Hz, case 2",
            prescribed as fn() -> ModelParams,
            CASE2,
        ),
        (
            "prescribed 0.6 rad at 10 Hz, plantarflexors 1",
            prescribed,
            PLANTAR,
        ),
        (
            "prescribed thelen 0.6 rad at 10 Hz, case 2",
            prescribed_thelen,
            CASE2,
        ),
    ] {
        v.push(Scenario {
            name,
            params,
            excitation,
            moment: 0.0,
            prescribed: Some(fast_angle),
        });
    }
    v
}

/// Runs `sc` to 0.2 s at step `h`: Ok(angle) or the error, and the counts.
fn run(sc: &Scenario, h: f64) -> (Result<f64, String>, u64, u64, u64) {
    let mut sim = Simulation::new((sc.params)());
    for (i, u) in sc.excitation.iter().enumerate() {
        sim.set_excitation(i, *u);
    }
    sim.set_external_moment(sc.moment);
    let set_angle = |sim: &mut Simulation, t: f64| {
        if let Some(f) = sc.prescribed {
            let (theta, omega) = f(t);
            sim.set_angle_in(theta);
            sim.set_angular_velocity_in(omega);
        }
    };
    set_angle(&mut sim, 0.0);
    let mut result = sim
        .initialize(0.0)
        .map(|_| 0.0)
        .map_err(|e| format!("{e:?}"));
    let n = (0.2 / h).round() as usize;
    for k in 0..n {
        if result.is_err() {
            break;
        }
        let t = k as f64 * h;
        set_angle(&mut sim, t);
        result = sim
            .step_to(t, t + h)
            .map(|_| sim.state()[0])
            .map_err(|e| format!("at t = {t}: {e}"));
    }
    let s = sim.solver_stats();
    (
        result,
        s.accepted + s.rejected,
        sim.events_located(),
        sim.sliding_modes_detected(),
    )
}

fn main() {
    for sc in scenarios() {
        for h in [0.2, 0.02, 0.001] {
            let t0 = Instant::now();
            let (r, attempts, events, sliding) = run(&sc, h);
            let ms = t0.elapsed().as_secs_f64() * 1e3;
            let what = match r {
                Ok(a) => format!("ok, angle {a:.6} rad"),
                Err(e) => format!("FAILED {e}"),
            };
            println!(
                "{:<46} h {h:<5} {what}; {attempts} attempts, {events} events, {sliding} sliding, {ms:.1} ms",
                sc.name
            );
        }
    }
}
