//! The thesis's reference scenarios (MODEL.md 11) on the Rust model directly.

use ankle::model::params::{ControlMode, ModelParams};
use ankle::simulation::Simulation;

/// Runs 0..0.2 s with communication step `dt`; `u(t)` gives the excitations
/// held over each step. Returns (t, outputs) at each communication point.
fn run(
    params: ModelParams,
    dt: f64,
    rtol: f64,
    u: impl Fn(f64) -> [f64; 4],
) -> Vec<(f64, ankle::model::outputs::Outputs)> {
    let mut sim = Simulation::new(params);
    sim.set_tolerance(rtol);
    for (i, x) in u(0.0).iter().enumerate() {
        sim.set_excitation(i, *x);
    }
    sim.initialize(0.0).expect("valid parameters");
    let mut rows = vec![(0.0, sim.outputs().clone())];
    let n = (0.2 / dt).round() as usize;
    for k in 0..n {
        let t = k as f64 * dt;
        for (i, x) in u(t).iter().enumerate() {
            sim.set_excitation(i, *x);
        }
        sim.step(dt)
            .unwrap_or_else(|e| panic!("step at t = {t}: {e}"));
        rows.push((sim.time(), sim.outputs().clone()));
    }
    let s = sim.solver_stats();
    println!(
        "dt {dt} rtol {rtol}: accepted {} rejected {} rhs {} jac {}",
        s.accepted, s.rejected, s.rhs_evals, s.jacobian_evals
    );
    rows
}

fn case1(mode: ControlMode) -> ModelParams {
    let mut p = ModelParams {
        control_mode: mode,
        ..ModelParams::default()
    };
    for m in p.muscles.iter_mut().skip(1) {
        m.enabled = false;
    }
    p
}

fn case1_u(t: f64) -> [f64; 4] {
    [if t < 0.05 { 0.01 } else { 1.0 }, 0.01, 0.01, 0.01]
}

fn case2_u(_t: f64) -> [f64; 4] {
    [0.02, 0.02, 0.02, 1.0]
}

#[test]
fn case2_dorsiflexes() {
    let rows = run(ModelParams::default(), 1e-3, 1e-6, case2_u);
    let (t, last) = rows.last().unwrap();
    println!("t {t} angle {} deg", last.joint.angle.to_degrees());
    for (_, o) in rows.iter().step_by(20) {
        println!(
            "angle {:8.3} deg  FT {:8.2} {:8.2} {:8.2} {:8.2}  vM {:+.4} {:+.4} {:+.4} {:+.4}",
            o.joint.angle.to_degrees(),
            o.muscles[0].tendon_force,
            o.muscles[1].tendon_force,
            o.muscles[2].tendon_force,
            o.muscles[3].tendon_force,
            o.muscles[0].fiber_velocity,
            o.muscles[1].fiber_velocity,
            o.muscles[2].fiber_velocity,
            o.muscles[3].fiber_velocity
        );
    }
    assert!(last.joint.angle > 0.0);
}

#[test]
fn case1_plantarflexes_both_modes() {
    for mode in [ControlMode::Musculotendon, ControlMode::FiberLength] {
        let rows = run(case1(mode), 1e-3, 1e-6, case1_u);
        for (t, o) in rows.iter().step_by(20) {
            println!(
                "{mode:?} t {t:.3} angle {:8.3} deg FT {:8.2} LM {:.5} vM {:+.4}",
                o.joint.angle.to_degrees(),
                o.muscles[0].tendon_force,
                o.muscles[0].fiber_length,
                o.muscles[0].fiber_velocity
            );
        }
        let n = rows.len();
        let (a1, a0) = (rows[n - 1].1.joint.angle, rows[n - 2].1.joint.angle);
        assert!(
            a1 < 0.0 && a1 < a0,
            "{mode:?}: angle {a1} not negative and falling"
        );
    }
}

#[test]
fn thelen2003_model_runs_both_cases() {
    use ankle::model::params::MuscleModel;
    let mut p2 = ModelParams {
        muscle_model: MuscleModel::Thelen2003,
        ..ModelParams::default()
    };
    let rows = run(p2.clone(), 1e-3, 1e-8, case2_u);
    let last = &rows.last().unwrap().1;
    println!("thelen case 2 angle {} deg", last.joint.angle.to_degrees());
    assert!(last.joint.angle > 0.0);
    p2.muscles
        .iter_mut()
        .skip(1)
        .for_each(|m| m.enabled = false);
    let rows = run(p2, 1e-3, 1e-8, case1_u);
    let last = &rows.last().unwrap().1;
    println!("thelen case 1 angle {} deg", last.joint.angle.to_degrees());
    assert!(last.joint.angle < 0.0);
}
