//! How stiff the ankle is: the largest |eigenvalue| of the exact Jacobian
//! along the thesis's two scenarios, and the step an explicit method would
//! be limited to there (Dormand-Prince's stability interval on the negative
//! real axis is about 3.3/|lambda|).
//!
//!     cargo run --release --example stiffness

use ankle::model::params::ModelParams;
use ankle::simulation::Simulation;
use ankle::solver::StiffSystem;

fn largest_eigenvalue(sim: &Simulation) -> f64 {
    let mut sys = sim.system().clone();
    let y = sim.state().to_vec();
    let mut dfdt = vec![0.0; y.len()];
    sys.jacobian(sim.time(), &y, &mut dfdt);
    sys.dense_jacobian()
        .complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

fn scan(name: &str, mut p: ModelParams, only_soleus: bool, u: impl Fn(f64) -> [f64; 4]) {
    if only_soleus {
        p.muscles.iter_mut().skip(1).for_each(|m| m.enabled = false);
    }
    let mut sim = Simulation::new(p);
    sim.set_tolerance(1e-8);
    for (i, x) in u(0.0).iter().enumerate() {
        sim.set_excitation(i, *x);
    }
    sim.initialize(0.0).unwrap();
    let h = 1e-4;
    let (mut worst, mut at) = (largest_eigenvalue(&sim), 0.0);
    let mut start = worst;
    for k in 0..2000 {
        let t = k as f64 * h;
        for (i, x) in u(t).iter().enumerate() {
            sim.set_excitation(i, *x);
        }
        sim.step_to(t, t + h).unwrap();
        let l = largest_eigenvalue(&sim);
        if k == 0 {
            start = start.max(l);
        }
        if l > worst {
            worst = l;
            at = sim.time();
        }
    }
    println!(
        "{name}: largest |eigenvalue| {start:.0} /s at the start, {worst:.3e} /s at most (t = {at:.4} s); an explicit method would need steps below {:.1e} s there",
        3.3 / worst
    );
}

fn main() {
    scan("case 1", ModelParams::default(), true, |t| {
        [if t < 0.05 { 0.01 } else { 1.0 }, 0.01, 0.01, 0.01]
    });
    scan("case 2", ModelParams::default(), false, |_| {
        [0.02, 0.02, 0.02, 1.0]
    });
}
