//! Co-simulation with an external plant (issue 6): `jointMode =
//! prescribedKinematics`, input derivatives (`fmi2SetRealInputDerivatives`),
//! and the non-autonomous right-hand side they make (df/dt).

mod common;
use ankle::model::init::initial_state;
use ankle::model::params::{JointMode, ModelParams, MuscleModel};
use ankle::model::system::{activation_index, fiber_length_index, AnkleSystem, OMEGA, THETA};
use ankle::solver::StiffSystem;
use common::*;
use fmi_sys::fmi2::fmi2Status;

const CASE2: [f64; 4] = [0.02, 0.02, 0.02, 1.0];
const MUSCLES: [&str; 4] = ["soleus", "gasmed", "gaslat", "tibant"];

/// The system at a state away from equilibrium, with every input a ramp.
fn ramped_system(joint: JointMode, model: MuscleModel) -> (AnkleSystem, Vec<f64>) {
    let p = ModelParams {
        joint_mode: joint,
        muscle_model: model,
        ..ModelParams::default()
    };
    let (mut y, _) = initial_state(&p, &CASE2);
    let mut s = AnkleSystem::new(p);
    s.inputs.excitation = vec![0.2, 0.4, 0.6, 0.5];
    s.inputs.excitation_rate = vec![3.0, -2.0, 1.5, -4.0];
    s.inputs.external_moment = 1.5;
    s.inputs.external_moment_rate = -20.0;
    s.inputs.angle = 0.1;
    s.inputs.angular_velocity = 0.7;
    s.inputs.angle_rate = 0.7;
    s.inputs.angular_velocity_rate = -9.0;
    s.inputs.t_ref = 0.01;
    y[THETA] = 0.11;
    y[OMEGA] = 0.6;
    for i in 0..4 {
        y[activation_index(i)] = 0.15 + 0.2 * i as f64;
        y[fiber_length_index(i)] *= 1.0 + 0.01 * (i as f64 - 1.5);
    }
    (s, y)
}

#[test]
fn jacobian_and_df_dt_match_finite_differences_with_input_derivatives() {
    for joint in [JointMode::ForwardDynamics, JointMode::PrescribedKinematics] {
        for model in [MuscleModel::Thesis, MuscleModel::Thelen2003] {
            let (mut s, y) = ramped_system(joint, model);
            let n = y.len();
            let t = 0.0123;
            let mut dfdt = vec![0.0; n];
            s.jacobian(t, &y, &mut dfdt);
            let j = s.dense_jacobian();
            let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
            // df/dt
            let ht = 1e-7;
            s.rhs(t + ht, &y, &mut fp);
            s.rhs(t - ht, &y, &mut fm);
            for r in 0..n {
                let fd = (fp[r] - fm[r]) / (2.0 * ht);
                let scale = fd.abs().max(dfdt[r].abs()).max(1.0);
                assert!(
                    (fd - dfdt[r]).abs() <= 1e-5 * scale,
                    "{joint:?} {model:?}: df/dt[{r}] = {} but finite differences give {fd}",
                    dfdt[r]
                );
            }
            // df/dy
            for c in 0..n {
                let h = 1e-6 * y[c].abs().max(1e-3);
                let (mut yp, mut ym) = (y.clone(), y.clone());
                yp[c] += h;
                ym[c] -= h;
                s.rhs(t, &yp, &mut fp);
                s.rhs(t, &ym, &mut fm);
                for r in 0..n {
                    let fd = (fp[r] - fm[r]) / (2.0 * h);
                    let scale = fd.abs().max(j[(r, c)].abs()).max(1.0);
                    assert!(
                        (fd - j[(r, c)]).abs() <= 1e-5 * scale,
                        "{joint:?} {model:?}: J[{r},{c}] = {} but finite differences give {fd}",
                        j[(r, c)]
                    );
                }
            }
            if joint == JointMode::PrescribedKinematics {
                // No muscle moves the joint, and the joint rows have no t.
                for c in 2..n {
                    assert_eq!(j[(OMEGA, c)], 0.0);
                }
                assert_eq!((dfdt[THETA], dfdt[OMEGA]), (0.0, 0.0));
            }
        }
    }
}

#[test]
fn an_excitation_ramp_is_clamped_to_0_1_and_its_rate_vanishes_there() {
    let (s, _) = ramped_system(JointMode::ForwardDynamics, MuscleModel::Thesis);
    // soleus: 0.2 + 3·(t - 0.01) reaches 1 at t = 0.2767.
    assert_eq!(s.inputs.excitation_at(0, 0.3), (1.0, 0.0));
    let (u, du) = s.inputs.excitation_at(0, 0.11);
    assert!((u - 0.5).abs() < 1e-12 && du == 3.0);
    // tibant: 0.5 - 4·(t - 0.01) reaches 0 at t = 0.135.
    assert_eq!(s.inputs.excitation_at(3, 0.2), (0.0, 0.0));
}

fn prescribed_instance(name: &str, theta0: f64, omega0: f64) -> Fmu {
    let f = Fmu::new(name);
    assert_eq!(f.setup(Some(1e-8), 0.0), OK);
    assert_eq!(f.set_int("jointMode", 2), OK);
    assert_eq!(f.enter(), OK);
    for (m, u) in MUSCLES.iter().zip(CASE2) {
        assert_eq!(f.set_real(&format!("{m}.excitation"), u), OK);
    }
    assert_eq!(f.set_real("ankle.angleIn", theta0), OK);
    assert_eq!(f.set_real("ankle.angularVelocityIn", omega0), OK);
    assert_eq!(f.exit(), OK, "{}", f.last_message());
    f
}

fn set_derivative(f: &Fmu, name: &str, order: i32, d: f64) -> fmi2Status {
    let r = vr(name);
    unsafe { lib().fmi2SetRealInputDerivatives(f.c, &r, 1, &order, &d) }
}

#[test]
fn input_derivatives_are_refused_for_other_orders_and_non_inputs() {
    let f = case2_instance("derivative-refusals", CASE2);
    let saved = f.get_state();
    let cases = [
        ("soleus.excitation", 2, 1.0, "order = 2"),
        ("soleus.excitation", 0, 1.0, "order = 0"),
        ("ankle.moment", 1, 1.0, "not an input"),
        ("foot.inertia", 1, 1.0, "not an input"),
        ("ankle.angleIn", 1, f64::NAN, "not finite"),
    ];
    for (name, order, d, why) in cases {
        assert_eq!(set_derivative(&f, name, order, d), ERROR, "{name}");
        let msg = f.last_message();
        assert!(
            msg.contains(name) && msg.contains(why),
            "{name}: message {msg:?} should say {why:?}"
        );
        f.restore_after_error(saved);
    }
    // A Boolean is refused by type.
    assert_eq!(set_derivative(&f, "soleus.enabled", 1, 1.0), ERROR);
    f.restore_after_error(saved);
    // Refused calls changed nothing: the run equals a fresh one.
    let g = case2_instance("derivative-refusals-ref", CASE2);
    assert_eq!(
        run_case2(&f, 0.0, 0.02, CASE2),
        run_case2(&g, 0.0, 0.02, CASE2)
    );
    // A mixed call with one bad entry sets nothing either.
    f.free_state(saved);
    let saved = f.get_state();
    let vrs = [vr("tibant.excitation"), vr("ankle.moment")];
    let orders = [1, 1];
    let ds = [-10.0, 0.0];
    let st = unsafe {
        lib().fmi2SetRealInputDerivatives(f.c, vrs.as_ptr(), 2, orders.as_ptr(), ds.as_ptr())
    };
    assert_eq!(st, ERROR);
    f.restore_after_error(saved);
    f.free_state(saved);
    assert_eq!(f.do_step(0.02, 1e-3), OK);
    assert_eq!(g.do_step(0.02, 1e-3), OK);
    assert_eq!(f.get_reals(&output_vrs()), g.get_reals(&output_vrs()));
}

/// Runs tibant's excitation as the ramp 0.2 + 20·t from t = 0 to 40 ms:
/// either with one value and one derivative at t = 0 and steps of `h`, or
/// with the value set at every step of `h`.
fn ramp_run(name: &str, h: f64, with_derivative: bool) -> Vec<f64> {
    let f = Fmu::new(name);
    assert_eq!(f.setup(Some(1e-9), 0.0), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(f.set_real("tibant.excitation", 0.2), OK);
    assert_eq!(f.exit(), OK);
    if with_derivative {
        assert_eq!(set_derivative(&f, "tibant.excitation", 1, 20.0), OK);
    }
    let n = (0.04 / h).round() as usize;
    for k in 0..n {
        let t = k as f64 * h;
        if !with_derivative {
            // The ramp's mean over the step: the midpoint value.
            assert_eq!(
                f.set_real("tibant.excitation", 0.2 + 20.0 * (t + h / 2.0)),
                OK
            );
        }
        assert_eq!(f.do_step(t, h), OK, "{}", f.last_message());
    }
    // The FMU reports the extrapolated input at the current time.
    if with_derivative {
        let u = f.get_real("tibant.excitation");
        assert!((u - 1.0).abs() < 1e-12, "u(40 ms) = {u}");
    }
    f.get_reals(&output_vrs())
}

#[test]
fn an_input_derivative_makes_the_input_a_ramp_within_and_across_steps() {
    // One derivative at t = 0, steps of 10 ms, against midpoint values at
    // steps of 0.05 ms (O(h²) close to the true ramp).
    let ramp = ramp_run("ramp-derivative", 1e-2, true);
    let fine = ramp_run("ramp-fine", 5e-5, false);
    let held = ramp_run("ramp-coarse-held", 1e-2, false);
    let i = output_vrs()
        .iter()
        .position(|&r| r == vr("tibant.activation"))
        .unwrap();
    let j = output_vrs()
        .iter()
        .position(|&r| r == vr("ankle.angle"))
        .unwrap();
    let err = (ramp[i] - fine[i]).abs();
    let err_held = (held[i] - fine[i]).abs();
    assert!(
        err < 1e-6,
        "activation: ramp {} vs fine {}",
        ramp[i],
        fine[i]
    );
    assert!(
        err_held > 100.0 * err,
        "held inputs should be much worse: {err_held} vs {err}"
    );
    assert!(
        (ramp[j] - fine[j]).abs() < 1e-6,
        "angle {} vs {}",
        ramp[j],
        fine[j]
    );
}

#[test]
fn setting_an_input_again_resets_its_derivative() {
    let f = case2_instance("derivative-reset", CASE2);
    let g = case2_instance("derivative-reset-ref", CASE2);
    assert_eq!(set_derivative(&f, "soleus.excitation", 1, 5.0), OK);
    assert_eq!(set_derivative(&f, "ankle.externalMoment", 1, 100.0), OK);
    assert_eq!(f.do_step(0.0, 1e-3), OK);
    let u = f.get_real("soleus.excitation");
    assert!((u - 0.025).abs() < 1e-15, "u(1 ms) = {u}");
    assert!((f.get_real("ankle.externalMoment") - 0.1).abs() < 1e-15);
    // Set again without a derivative: constant from here on.
    assert_eq!(f.set_real("soleus.excitation", 0.02), OK);
    assert_eq!(f.set_real("ankle.externalMoment", 0.0), OK);
    assert_eq!(g.do_step(0.0, 1e-3), OK);
    for k in 1..10 {
        let t = k as f64 * 1e-3;
        assert_eq!(f.do_step(t, 1e-3), OK);
        assert_eq!(g.do_step(t, 1e-3), OK);
        assert_eq!(f.get_real("soleus.excitation"), 0.02);
    }
    // Only the first step differed, so the two stay close but not equal.
    let (a, b) = (f.get_real("ankle.angle"), g.get_real("ankle.angle"));
    assert!(a != b && (a - b).abs() < 1e-4, "{a} vs {b}");
}

#[test]
fn prescribed_kinematics_follow_the_inputs_within_and_after_a_step() {
    // (The jump from 0.05 to 0.1 rad at 2 rad/s stretches the weakly
    // excited gastrocnemii fast enough for the thesis's force-velocity
    // guard to act: a warning.)
    let f = prescribed_instance("prescribed", 0.05, 0.0);
    // The initial angle is the input's, not ankle.initialAngle.
    assert_eq!(f.get_real("ankle.angle"), 0.05);
    // The angle is angleIn + angularVelocityIn·(t - t_k) within the step.
    assert_eq!(f.set_real("ankle.angleIn", 0.1), OK);
    assert_eq!(f.set_real("ankle.angularVelocityIn", 2.0), OK);
    // Direct feedthrough: the outputs are at the new angle at once.
    assert_eq!(f.get_real("ankle.angle"), 0.1);
    assert_eq!(f.get_real("ankle.angularVelocity"), 2.0);
    let lmt = f.get_real("tibant.mtuLength");
    assert!(f.do_step(0.0, 1e-3) <= WARNING, "{}", f.last_message());
    let theta = f.get_real("ankle.angle");
    assert!((theta - 0.102).abs() < 1e-12, "theta(1 ms) = {theta}");
    assert_eq!(f.get_real("ankle.angularVelocity"), 2.0);
    // Dorsiflexion shortens tibialis anterior (r = -dlMT/dtheta > 0).
    assert!(f.get_real("tibant.mtuLength") < lmt);
    // With an angular acceleration (the derivative of angularVelocityIn) the
    // angle is the exact quadratic.
    assert_eq!(set_derivative(&f, "ankle.angularVelocityIn", 1, -100.0), OK);
    assert!(f.do_step(1e-3, 2e-3) <= WARNING);
    let theta = f.get_real("ankle.angle");
    let expected = 0.102 + 2.0 * 2e-3 - 0.5 * 100.0 * 4e-6;
    assert!((theta - expected).abs() < 1e-12, "{theta} vs {expected}");
    let omega = f.get_real("ankle.angularVelocity");
    assert!((omega - 1.8).abs() < 1e-12, "{omega}");
    // The inputs read back at the new time.
    assert!((f.get_real("ankle.angleIn") - expected).abs() < 1e-12);
    // The external moment and the inertia do not enter: same run with them.
    let g = prescribed_instance("prescribed-moment", 0.05, 0.0);
    assert_eq!(g.set_real("ankle.externalMoment", 50.0), OK);
    assert_eq!(g.set_real("ankle.angleIn", 0.1), OK);
    assert_eq!(g.set_real("ankle.angularVelocityIn", 2.0), OK);
    assert!(g.do_step(0.0, 1e-3) <= WARNING);
    assert_eq!(set_derivative(&g, "ankle.angularVelocityIn", 1, -100.0), OK);
    assert!(g.do_step(1e-3, 2e-3) <= WARNING);
    assert_eq!(f.get_reals(&output_vrs()), g.get_reals(&output_vrs()));
}

#[test]
fn joint_mode_is_fixed_and_checked() {
    let f = Fmu::new("joint-mode");
    assert_eq!(f.set_int("jointMode", 3), ERROR);
    assert!(f.last_message().contains("prescribedKinematics"));
    assert_eq!(f.fmi_state(), "error");
    assert_eq!(unsafe { lib().fmi2Reset(f.c) }, OK);
    f.init(1e-6);
    assert_eq!(f.set_int("jointMode", 2), ERROR);
    assert!(f.last_message().contains("fixed parameter"));
    // The angle inputs are accepted and ignored in forward dynamics.
    let g = case2_instance("joint-mode-ref", CASE2);
    let h = case2_instance("joint-mode-ignored", CASE2);
    assert_eq!(h.set_real("ankle.angleIn", 0.3), OK);
    assert_eq!(h.set_real("ankle.angularVelocityIn", 3.0), OK);
    assert_eq!(
        run_case2(&g, 0.0, 0.01, CASE2),
        run_case2(&h, 0.0, 0.01, CASE2)
    );
}

#[test]
fn prescribed_kinematics_save_restore_is_bit_identical() {
    let f = prescribed_instance("prescribed-state", 0.0, 0.5);
    assert_eq!(set_derivative(&f, "tibant.excitation", 1, -5.0), OK);
    assert_eq!(set_derivative(&f, "ankle.angularVelocityIn", 1, 3.0), OK);
    assert_eq!(f.do_step(0.0, 1e-3), OK);
    let s = f.get_state();
    let bytes = f.serialize(s);
    assert_eq!(f.do_step(1e-3, 1e-3), OK);
    let first = f.get_reals(&output_vrs());
    let (st, s2) = f.deserialize(&bytes);
    assert_eq!(st, OK);
    assert_eq!(f.set_state(s2), OK);
    assert_eq!(f.do_step(1e-3, 1e-3), OK);
    assert_eq!(f.get_reals(&output_vrs()), first);
    f.free_state(s);
    f.free_state(s2);
}

#[test]
fn external_moment_and_its_derivative_drive_the_foot_in_forward_dynamics() {
    // Every muscle out of the network: the foot is the inertia alone, and
    // M(t) = M0 + dM·t gives theta = M0·t²/(2I) + dM·t³/(6I) exactly.
    let f = Fmu::new("external-moment");
    assert_eq!(f.setup(Some(1e-10), 0.0), OK);
    assert_eq!(f.enter(), OK);
    for m in MUSCLES {
        assert_eq!(f.set_bool(&format!("{m}.enabled"), false), OK);
    }
    assert_eq!(f.set_real("ankle.externalMoment", 0.5), OK);
    assert_eq!(f.exit(), OK, "{}", f.last_message());
    assert_eq!(set_derivative(&f, "ankle.externalMoment", 1, -20.0), OK);
    let inertia = f.get_real("foot.inertia");
    for k in 0..20 {
        assert_eq!(f.do_step(k as f64 * 5e-3, 5e-3), OK, "{}", f.last_message());
    }
    let t: f64 = 0.1;
    let theta = 0.5 * t * t / (2.0 * inertia) - 20.0 * t.powi(3) / (6.0 * inertia);
    let omega = 0.5 * t / inertia - 20.0 * t * t / (2.0 * inertia);
    let (a, w) = (
        f.get_real("ankle.angle"),
        f.get_real("ankle.angularVelocity"),
    );
    assert!(
        (a - theta).abs() < 1e-9 * theta.abs().max(1.0),
        "theta {a} vs {theta}"
    );
    assert!(
        (w - omega).abs() < 1e-9 * omega.abs().max(1.0),
        "omega {w} vs {omega}"
    );
    assert!((f.get_real("ankle.externalMoment") - (0.5 - 20.0 * t)).abs() < 1e-12);
    assert_eq!(f.get_real("ankle.moment"), 0.0);
}
