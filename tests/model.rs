//! The assembled model: Jacobian, the arrow solver, the geometric identity,
//! initialization, and the XML's start values.

use ankle::fmu::access::Value;
use ankle::model::init::{equilibrium_fiber_length, equilibrium_residual, initial_state};
use ankle::model::muscle::FiberGeometry;
use ankle::model::params::{ControlMode, FiberInit, ModelParams, MuscleModel};
use ankle::model::system::{activation_index, fiber_length_index, AnkleSystem, OMEGA, THETA};
use ankle::simulation::Simulation;
use ankle::solver::StiffSystem;
use ankle::variables::{Causality, VARIABLES};

fn system(mode: ControlMode, u: [f64; 4]) -> (AnkleSystem, Vec<f64>) {
    let p = ModelParams {
        control_mode: mode,
        ..ModelParams::default()
    };
    let (y, _) = initial_state(&p, &u);
    let mut s = AnkleSystem::new(p);
    s.inputs.excitation = u.to_vec();
    (s, y)
}

/// A state away from equilibrium, still inside every domain.
fn perturbed(y: &[f64]) -> Vec<f64> {
    let mut y = y.to_vec();
    y[THETA] = 0.21;
    y[OMEGA] = -1.3;
    for i in 0..4 {
        // Away from the kink of Factor(q) at q = 0.3 (thesis 3.12).
        y[activation_index(i)] = 0.15 + 0.2 * i as f64;
        y[fiber_length_index(i)] *= 1.0 + 0.01 * (i as f64 - 1.5);
    }
    y
}

#[test]
fn exact_jacobian_matches_finite_differences() {
    for mode in [ControlMode::Musculotendon, ControlMode::FiberLength] {
        let (mut s, y0) = system(mode, [0.02, 0.02, 0.02, 1.0]);
        // In fiber-length mode the initial state has v = 0, where Günther's
        // force-velocity relation has a kink (the eccentric slope is S times
        // the concentric one): central differences there average the two.
        let states = match mode {
            ControlMode::Musculotendon => vec![y0.clone(), perturbed(&y0)],
            ControlMode::FiberLength => vec![perturbed(&y0)],
        };
        for y in states {
            let n = y.len();
            let mut dfdt = vec![0.0; n];
            s.jacobian(0.0, &y, &mut dfdt);
            let j = s.dense_jacobian();
            for c in 0..n {
                let h = 1e-6 * y[c].abs().max(1e-3);
                let (mut yp, mut ym) = (y.clone(), y.clone());
                yp[c] += h;
                ym[c] -= h;
                let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
                s.rhs(0.0, &yp, &mut fp);
                s.rhs(0.0, &ym, &mut fm);
                for r in 0..n {
                    let fd = (fp[r] - fm[r]) / (2.0 * h);
                    let scale = fd.abs().max(j[(r, c)].abs()).max(1.0);
                    assert!(
                        (fd - j[(r, c)]).abs() <= 1e-5 * scale,
                        "{mode:?} J[{r},{c}] = {} but finite differences give {fd}",
                        j[(r, c)]
                    );
                }
            }
        }
    }
}

#[test]
fn rhs_from_the_jacobian_pass_equals_the_rhs() {
    // The solver takes f at the start of each step from the dual-number
    // Jacobian pass (`rhs_and_jacobian`); it must be f, and the Jacobian the
    // one `jacobian` stores.
    let cases = [
        (MuscleModel::Thesis, ControlMode::Musculotendon),
        (MuscleModel::Thesis, ControlMode::FiberLength),
        (MuscleModel::Thelen2003, ControlMode::Musculotendon),
    ];
    for (model, mode) in cases {
        let (mut s, y0) = system(mode, [0.02, 0.3, 0.02, 1.0]);
        s.params.muscle_model = model;
        // A disabled muscle is part of the check too.
        s.params.muscles[2].enabled = false;
        s.refresh_derived();
        s.inputs.excitation_rate = vec![0.5, -1.0, 0.0, 2.0];
        s.inputs.external_moment = 3.0;
        s.inputs.external_moment_rate = -4.0;
        for y in [y0.clone(), perturbed(&y0)] {
            let n = y.len();
            let (mut f, mut f_joint) = (vec![0.0; n], vec![0.0; n]);
            let (mut dfdt, mut dfdt_joint) = (vec![0.0; n], vec![0.0; n]);
            s.rhs(0.01, &y, &mut f);
            s.jacobian(0.01, &y, &mut dfdt);
            let j = s.dense_jacobian();
            s.rhs_and_jacobian(0.01, &y, &mut f_joint, &mut dfdt_joint);
            for r in 0..n {
                // Equal up to rounding: the dual pass forms the same
                // expressions, but its divisions may round differently. At
                // rest a fiber velocity is rounding noise around 0, so the
                // scale is at least 1 (1/s, m/s, rad/s²).
                let scale = f[r].abs().max(1.0);
                assert!(
                    (f[r] - f_joint[r]).abs() <= 4.0 * f64::EPSILON * scale,
                    "{model:?} {mode:?} f[{r}]: rhs {} but the Jacobian pass gives {}",
                    f[r],
                    f_joint[r]
                );
            }
            assert_eq!(dfdt, dfdt_joint);
            assert_eq!(j, s.dense_jacobian());
        }
    }
}

#[test]
fn arrow_solve_equals_dense_solve() {
    let (mut s, y0) = system(ControlMode::Musculotendon, [0.3, 0.5, 0.7, 0.9]);
    let y = perturbed(&y0);
    let n = y.len();
    let mut dfdt = vec![0.0; n];
    s.jacobian(0.0, &y, &mut dfdt);
    let gh = 0.25 * 1e-3;
    let w = nalgebra::DMatrix::identity(n, n) - s.dense_jacobian() * gh;
    assert!(s.factor(gh));
    let b: Vec<f64> = (0..n).map(|k| (k as f64 * 0.7).sin() + 0.1).collect();
    let mut x = b.clone();
    s.solve(&mut x);
    let residual = &w * nalgebra::DVector::from_vec(x) - nalgebra::DVector::from_vec(b);
    assert!(residual.amax() < 1e-12, "residual {}", residual.amax());
}

#[test]
fn musculotendon_length_identity_holds() {
    // lMT = lT + LM*cos(alpha) to 1e-12 m, in both modes, along a run.
    for mode in [ControlMode::Musculotendon, ControlMode::FiberLength] {
        let p = ModelParams {
            control_mode: mode,
            ..ModelParams::default()
        };
        let mut sim = Simulation::new(p);
        for (i, u) in [0.02, 0.02, 0.02, 1.0].iter().enumerate() {
            sim.set_excitation(i, *u);
        }
        sim.initialize(0.0).unwrap();
        for _ in 0..50 {
            sim.step(4e-3).unwrap();
            for m in &sim.outputs().muscles {
                let lhs = m.mtu_length;
                let rhs = m.tendon_length + m.fiber_length * m.pennation_angle.cos();
                assert!((lhs - rhs).abs() < 1e-12, "{mode:?}: {lhs} vs {rhs}");
            }
        }
    }
}

#[test]
fn equilibrium_initialization_starts_the_fibers_at_rest() {
    for u in [0.01, 0.02, 0.3, 1.0] {
        let mut sim = Simulation::new(ModelParams::default());
        for i in 0..4 {
            sim.set_excitation(i, u);
        }
        sim.initialize(0.0).unwrap();
        for (m, o) in sim.params().muscles.iter().zip(&sim.outputs().muscles) {
            assert!(
                o.fiber_velocity.abs() < 1e-6,
                "{} at u = {u}: fiber velocity {} m/s",
                m.key,
                o.fiber_velocity
            );
            // Static equilibrium: FT = fiber force * cos(alpha).
            let balance = o.tendon_force - o.fiber_force * o.pennation_angle.cos();
            assert!(
                balance.abs() < 1e-6 * m.max_isometric_force,
                "{}: {balance}",
                m.key
            );
        }
    }
}

#[test]
fn equilibrium_takes_the_longest_root() {
    let p = ModelParams::default();
    for m in &p.muscles {
        let lmt = m.path.length::<f64>(0.0, &p.angle_range);
        let a = 0.0388;
        let (lm, _) = equilibrium_fiber_length(
            m,
            p.constants.width,
            lmt,
            a,
            ankle::model::muscle::force_velocity_at_rest(),
        );
        let geo = FiberGeometry::of(m);
        let along = lmt - m.tendon_slack_length;
        let slack = (along * along + geo.thickness * geo.thickness).sqrt();
        // No longer fiber up to the slack-tendon length is in equilibrium or beyond it.
        let k = 2000;
        for j in 1..=k {
            let x = lm + (slack - lm) * j as f64 / k as f64 + 1e-12;
            assert!(
                equilibrium_residual(
                    m,
                    p.constants.width,
                    lmt,
                    a,
                    ankle::model::muscle::force_velocity_at_rest(),
                    x
                ) < 0.0,
                "{} at {x}",
                m.key
            );
        }
    }
}

#[test]
fn initialization_from_tendon_force() {
    let mut p = ModelParams {
        fiber_init: FiberInit::TendonForce,
        ..ModelParams::default()
    };
    for m in p.muscles.iter_mut() {
        m.initial_tendon_force = 0.01;
    }
    let mut sim = Simulation::new(p);
    sim.initialize(0.0).unwrap();
    for (m, o) in sim.params().muscles.iter().zip(&sim.outputs().muscles) {
        // lT = lts (1 + eps(0.01)), eps = sqrt(0.01/1480.3).
        let lt = m.tendon_slack_length * (1.0 + (0.01f64 / 1480.3).sqrt());
        assert!((o.tendon_length - lt).abs() < 1e-12, "{}", m.key);
        assert!(
            (o.tendon_force / m.max_isometric_force - 0.01).abs() < 1e-9,
            "{}",
            m.key
        );
    }
}

#[test]
fn disabled_muscles_exert_nothing() {
    let mut p = ModelParams::default();
    for m in p.muscles.iter_mut().skip(1) {
        m.enabled = false;
    }
    let mut sim = Simulation::new(p);
    sim.set_excitation(0, 1.0);
    sim.initialize(0.0).unwrap();
    sim.step(0.005).unwrap();
    let o = sim.outputs();
    for m in &o.muscles[1..] {
        assert_eq!((m.tendon_force, m.moment, m.fiber_force), (0.0, 0.0, 0.0));
    }
    assert_eq!(o.joint.moment, o.muscles[0].moment);
    assert!(o.muscles[0].moment < 0.0);
}

#[test]
fn fiber_length_mode_force_is_continuous_at_the_shortest_fiber() {
    // Where lMT - lts crosses LMmin*cos(89 deg) the fiber starts resting at
    // LMmin; FT must not jump there (MODEL.md 8).
    let p = ModelParams::default();
    let m = &p.muscles[0];
    let geo = FiberGeometry::of(m);
    let switch = m.tendon_slack_length + geo.min_length * 89f64.to_radians().cos();
    // Find the angle where lMT = switch by bisection on the linear continuation.
    let (mut lo, mut hi) = (-3.0, 0.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if m.path.length::<f64>(mid, &p.angle_range) < switch {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let k = &p.constants;
    let geo = FiberGeometry::of(m);
    let f = |theta: f64| {
        ankle::model::muscle::fiber_length_controlled(m, &geo, k, &p.angle_range, 0.5, theta, 0.0)
            .tendon_force
    };
    let (a, b) = (f(lo - 1e-9), f(hi + 1e-9));
    assert!((a - b).abs() < 1e-3, "{a} vs {b}");
}

#[test]
fn xml_start_values_are_the_rust_defaults() {
    let mut sim = Simulation::new(ModelParams::default());
    // Inputs start at their XML start values in an FMU instance.
    for v in VARIABLES.iter().filter(|v| v.causality == Causality::Input) {
        let x: f64 = v.start.unwrap().parse().unwrap();
        sim.set(v.var, Value::Real(x)).unwrap();
    }
    for v in VARIABLES.iter() {
        let Some(start) = v.start else { continue };
        let got = sim.get(v.var);
        let ok = match got {
            Value::Real(x) => {
                let s: f64 = start.parse().unwrap();
                (x - s).abs() <= 1e-15 * s.abs().max(1.0)
            }
            Value::Integer(i) => start.parse::<i32>().unwrap() == i,
            Value::Boolean(b) => (start == "true" || start == "1") == b,
        };
        assert!(ok, "{}: XML start {start}, Rust default {got:?}", v.name);
    }
}

/// MODEL.md 10, a start in motion, thesis model: at t = 0 the fiber moves
/// at the velocity the dynamics give (dLM/dt of the initial state), and
/// that velocity is the fiber's share of vMT = -r·omega0 as two springs in
/// series, v = cos(alpha)·KT·vMT/(KT + KM), the stiffnesses taken here by
/// central differences of the curves (fv held at fv(v)). At omega0 = 0 the
/// fiber starts at rest.
#[test]
fn a_start_in_motion_shares_the_velocity_between_tendon_and_fiber() {
    use ankle::model::fiber::{active_force_length, force_velocity, passive_force_length};
    use ankle::model::pennation::cos_pennation;
    use ankle::model::tendon::force_strain;
    for (theta0, omega0) in [(0.0, 2.0), (0.3, -2.0), (-0.25, 4.0), (0.1, 0.0)] {
        let p = ModelParams {
            initial_angle: theta0,
            initial_angular_velocity: omega0,
            ..ModelParams::default()
        };
        let mut sim = Simulation::new(p.clone());
        for i in 0..4 {
            sim.set_excitation(i, [0.02, 0.02, 0.02, 1.0][i]);
        }
        sim.initialize(0.0).unwrap();
        let w = p.constants.width;
        for (i, m) in p.muscles.iter().enumerate() {
            let out = &sim.outputs().muscles[i];
            let v = out.fiber_velocity;
            let (lmt, slope) = m.path.length_and_slope::<f64>(theta0, &p.angle_range);
            let vmt = slope * omega0;
            if omega0 == 0.0 {
                assert!(v.abs() < 1e-9, "{}: at rest v = {v}", m.key);
                continue;
            }
            let h = FiberGeometry::of(m).thickness;
            let (f0, l0, lts) = (
                m.max_isometric_force,
                m.optimal_fiber_length,
                m.tendon_slack_length,
            );
            let fv = force_velocity(v, p.constants.vmax * l0);
            let a = out.activation;
            let fm_at = |lm: f64| {
                let l = lm / l0;
                (a * active_force_length(l, w) * fv + passive_force_length(l))
                    * f0
                    * cos_pennation(lm, h)
            };
            let along = |lm: f64| lm * cos_pennation(lm, h);
            let ft = |lt: f64| force_strain((lt - lts) / lts) * f0;
            let lm = out.fiber_length;
            let d = 1e-7 * l0;
            let km = (fm_at(lm + d) - fm_at(lm - d)) / (along(lm + d) - along(lm - d));
            let lt = lmt - along(lm);
            let kt = (ft(lt + d) - ft(lt - d)) / (2.0 * d);
            let expected = cos_pennation(lm, h) * kt * vmt / (kt + km);
            assert!(
                (v - expected).abs() <= 1e-4 * vmt.abs(),
                "{} at {theta0} rad, {omega0} rad/s: v = {v}, share {expected} of vMT {vmt}",
                m.key
            );
            // The fiber takes a share, in the direction of vMT.
            assert!(v * vmt > 0.0 && v.abs() < vmt.abs() / cos_pennation(lm, h));
        }
    }
}
