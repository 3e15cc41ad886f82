//! Model Exchange and directional derivatives through the exported C API
//! (issue 12): the ME state machine and its refusals, derivatives equal to
//! the crate's right-hand side, `fmi2GetDirectionalDerivative` against
//! central finite differences at random states and inputs in both
//! interfaces, and the full Jacobian assembled from it equal to the one the
//! integrator uses.

mod common;

use ankle::simulation::Simulation;
use ankle::solver::StiffSystem;
use ankle::variables::{by_name, STATE_NAMES, STATE_VRS};
use common::*;
use fmi_sys::fmi2::*;

const OK: fmi2Status = fmi2Status_fmi2OK;
const WARNING: fmi2Status = fmi2Status_fmi2Warning;
const ERROR: fmi2Status = fmi2Status_fmi2Error;
const MUSCLES: [&str; 4] = ["soleus", "gasmed", "gaslat", "tibant"];
const N: usize = 10;
const NZ: usize = 46;

/// A small deterministic generator (tests need repeatable samples, not a
/// statistical quality).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// A Model Exchange instance of case 2, initialized and in continuous-time mode.
fn me_instance(name: &str) -> Fmu {
    let f = Fmu::try_new(name, &guid(), fmi2Type_fmi2ModelExchange, true).expect("instantiate ME");
    assert_eq!(f.setup(Some(1e-6), 0.0), OK);
    assert_eq!(f.enter(), OK);
    for (m, u) in MUSCLES.iter().zip([0.02, 0.02, 0.02, 1.0]) {
        assert_eq!(f.set_real(&format!("{m}.excitation"), u), OK);
    }
    assert!(f.exit() <= WARNING, "{}", f.last_message());
    unsafe {
        let mut info = std::mem::zeroed::<fmi2EventInfo>();
        assert_eq!(lib().fmi2NewDiscreteStates(f.c, &mut info), OK);
        assert_eq!(info.newDiscreteStatesNeeded, 0);
        assert_eq!(info.nextEventTimeDefined, 0);
        assert_eq!(lib().fmi2EnterContinuousTimeMode(f.c), OK);
    }
    f
}

fn states(f: &Fmu) -> Vec<f64> {
    let mut x = vec![0.0; N];
    assert_eq!(
        unsafe { lib().fmi2GetContinuousStates(f.c, x.as_mut_ptr(), N) },
        OK
    );
    x
}

fn set_states(f: &Fmu, x: &[f64]) -> fmi2Status {
    unsafe { lib().fmi2SetContinuousStates(f.c, x.as_ptr(), x.len()) }
}

fn derivatives(f: &Fmu) -> Vec<f64> {
    let mut dx = vec![0.0; N];
    let st = unsafe { lib().fmi2GetDerivatives(f.c, dx.as_mut_ptr(), N) };
    assert_eq!(st, OK, "{}", f.last_message());
    dx
}

fn directional(f: &Fmu, unknowns: &[u32], knowns: &[u32], dv: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; unknowns.len()];
    let st = unsafe {
        lib().fmi2GetDirectionalDerivative(
            f.c,
            unknowns.as_ptr(),
            unknowns.len(),
            knowns.as_ptr(),
            knowns.len(),
            dv.as_ptr(),
            out.as_mut_ptr(),
        )
    };
    assert_eq!(st, OK, "{}", f.last_message());
    out
}

fn derivative_vrs() -> Vec<u32> {
    STATE_NAMES
        .iter()
        .map(|s| vr(&format!("der({s})")))
        .collect()
}

fn input_vrs() -> Vec<u32> {
    let mut v: Vec<u32> = MUSCLES
        .iter()
        .map(|m| vr(&format!("{m}.excitation")))
        .collect();
    v.extend([
        vr("ankle.externalMoment"),
        vr("ankle.angleIn"),
        vr("ankle.angularVelocityIn"),
    ]);
    v
}

#[test]
fn state_order_is_the_systems_layout() {
    let mut expected = vec![
        "ankle.state.angle".to_string(),
        "ankle.state.angularVelocity".into(),
    ];
    for m in MUSCLES {
        expected.push(format!("{m}.state.activation"));
        expected.push(format!("{m}.state.fiberLength"));
    }
    assert_eq!(STATE_NAMES.to_vec(), expected);
    for (vr, name) in STATE_VRS.iter().zip(STATE_NAMES) {
        assert_eq!(by_name(name).unwrap().vr, *vr);
    }
}

/// A call on an instance, answering a status.
type Call<'a> = dyn Fn(&Fmu) -> fmi2Status + 'a;

#[test]
fn model_exchange_state_machine_and_refusals() {
    let f = me_instance("me-states");
    let x = states(&f);
    unsafe {
        // A Co-Simulation function in Model Exchange: refused by the table,
        // not run, the state kept.
        assert_eq!(lib().fmi2DoStep(f.c, 0.0, 1e-3, 1), ERROR);
        assert!(
            f.last_message().contains("not allowed"),
            "{}",
            f.last_message()
        );
        let mut z = vec![0.0; NZ];
        assert_eq!(lib().fmi2GetEventIndicators(f.c, z.as_mut_ptr(), NZ), OK);
        assert!(z.iter().all(|v| v.is_finite()));
        let mut nominal = vec![0.0; N];
        assert_eq!(
            lib().fmi2GetNominalsOfContinuousStates(f.c, nominal.as_mut_ptr(), N),
            OK
        );
        assert_eq!(nominal[3], 0.05); // the soleus's L0
                                      // Event mode: no continuous-state setting there (refused, not run).
        assert_eq!(lib().fmi2EnterEventMode(f.c), OK);
        assert_eq!(set_states(&f, &x), ERROR);
        let mut info = std::mem::zeroed::<fmi2EventInfo>();
        assert_eq!(lib().fmi2NewDiscreteStates(f.c, &mut info), OK);
        assert_eq!(lib().fmi2EnterContinuousTimeMode(f.c), OK);
        let (mut enter, mut term) = (1, 1);
        assert_eq!(
            lib().fmi2CompletedIntegratorStep(f.c, 1, &mut enter, &mut term),
            OK
        );
        assert_eq!((enter, term), (0, 0));
        // A Model Exchange function in Co-Simulation: refused.
        let cs = case2_instance("me-in-cs", [0.02, 0.02, 0.02, 1.0]);
        assert_eq!(lib().fmi2SetTime(cs.c, 0.0), ERROR);
        assert_eq!(lib().fmi2Terminate(f.c), OK);
    }
    // Bad arguments: refused with a message, the states unchanged; the
    // instance is then in the error state (FMI 2.0 2.1.3), where the states
    // can still be read.
    let mut nan = x.clone();
    nan[3] = f64::NAN;
    let refusals: [(&str, &Call); 5] = [
        ("nx = 3", &|f| unsafe {
            lib().fmi2SetContinuousStates(f.c, x.as_ptr(), 3)
        }),
        ("null", &|f| unsafe {
            lib().fmi2SetContinuousStates(f.c, std::ptr::null(), N)
        }),
        ("not finite", &|f| set_states(f, &nan)),
        ("ni = 45", &|f| unsafe {
            let mut z = vec![0.0; NZ];
            lib().fmi2GetEventIndicators(f.c, z.as_mut_ptr(), NZ - 1)
        }),
        ("not finite", &|f| unsafe {
            lib().fmi2SetTime(f.c, f64::INFINITY)
        }),
    ];
    for (k, (message, call)) in refusals.iter().enumerate() {
        let f = me_instance(&format!("me-refuse-{k}"));
        assert_eq!(call(&f), ERROR);
        assert!(f.last_message().contains(message), "{}", f.last_message());
        assert_eq!(states(&f), x);
    }
}

/// The crate's simulation of case 2, initialized as [`me_instance`] is.
fn case2_simulation() -> Simulation {
    let mut sim = Simulation::new(ankle::model::params::ModelParams::default());
    for (i, u) in [0.02, 0.02, 0.02, 1.0].iter().enumerate() {
        sim.set_excitation(i, *u);
    }
    sim.initialize(0.0).unwrap();
    sim
}

#[test]
fn derivatives_are_the_crates_right_hand_side() {
    let f = me_instance("me-rhs");
    let sim = case2_simulation();
    assert_eq!(states(&f), sim.state());
    let mut rng = Lcg(7);
    for _ in 0..20 {
        let mut x = sim.state().to_vec();
        for (k, v) in x.iter_mut().enumerate() {
            *v += 0.01 * rng.range(-1.0, 1.0) * if k < 2 { 10.0 } else { v.abs() };
        }
        let t = rng.range(0.0, 0.2);
        unsafe { assert_eq!(lib().fmi2SetTime(f.c, t), OK) };
        assert_eq!(set_states(&f, &x), OK);
        let mut sys = sim.system().clone();
        let mut expected = vec![0.0; N];
        sys.rhs(t, &x, &mut expected);
        assert_eq!(derivatives(&f), expected);
        // The outputs follow the states at once.
        assert_eq!(f.get_real("ankle.angle"), x[0]);
    }
}

/// Random states around case 2's start and random inputs, set on `f` (ME).
fn random_point(f: &Fmu, x0: &[f64], rng: &mut Lcg) -> Vec<f64> {
    let mut x = x0.to_vec();
    x[0] = rng.range(-0.6, 0.5);
    x[1] = rng.range(-5.0, 5.0);
    for i in 0..4 {
        x[2 + 2 * i] = rng.range(0.05, 1.0);
        x[3 + 2 * i] *= rng.range(0.9, 1.1);
    }
    assert_eq!(set_states(f, &x), OK);
    for m in MUSCLES {
        assert_eq!(
            f.set_real(&format!("{m}.excitation"), rng.range(0.05, 0.95)),
            OK
        );
    }
    assert_eq!(
        f.set_real("ankle.externalMoment", rng.range(-20.0, 20.0)),
        OK
    );
    x
}

/// Whether every event indicator keeps its sign between the two states (the
/// finite difference does not straddle a switch).
fn same_side(f: &Fmu, a: &[f64], b: &[f64]) -> bool {
    let mut za = vec![0.0; NZ];
    let mut zb = vec![0.0; NZ];
    unsafe {
        set_states(f, a);
        lib().fmi2GetEventIndicators(f.c, za.as_mut_ptr(), NZ);
        set_states(f, b);
        lib().fmi2GetEventIndicators(f.c, zb.as_mut_ptr(), NZ);
    }
    za.iter().zip(&zb).all(|(p, q)| (*p > 0.0) == (*q > 0.0))
}

/// Central differences agree with the exact column to `rel` of the larger
/// of the two (plus 1e-9 of the column's largest entry, for entries that
/// are zero up to rounding).
fn assert_close(exact: &[f64], fd: &[f64], rel: f64, what: &str) {
    let scale = exact.iter().chain(fd).fold(0.0f64, |m, v| m.max(v.abs()));
    for (j, (e, d)) in exact.iter().zip(fd).enumerate() {
        let tol = rel * e.abs().max(d.abs()) + 1e-9 * scale;
        assert!(
            (e - d).abs() <= tol,
            "{what}, row {j}: exact {e}, central difference {d}"
        );
    }
}

#[test]
fn directional_derivatives_match_central_differences_in_model_exchange() {
    let f = me_instance("me-dd");
    let x0 = states(&f);
    let ders = derivative_vrs();
    let outs = output_vrs();
    let unknowns: Vec<u32> = ders.iter().chain(&outs).copied().collect();
    let read = |f: &Fmu| -> Vec<f64> {
        let mut v = derivatives(f);
        v.extend(f.get_reals(&outs));
        v
    };
    let mut rng = Lcg(12);
    let (mut columns, mut skipped) = (0, 0);
    for _ in 0..30 {
        let x = random_point(&f, &x0, &mut rng);
        // With respect to each state.
        for k in 0..N {
            let h = 1e-6 * if k < 2 { 1.0 } else { x[k].abs() };
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[k] += h;
            xm[k] -= h;
            if !same_side(&f, &xp, &xm) {
                skipped += 1;
                continue;
            }
            set_states(&f, &xp);
            let fp = read(&f);
            set_states(&f, &xm);
            let fm = read(&f);
            set_states(&f, &x);
            let fd: Vec<f64> = fp
                .iter()
                .zip(&fm)
                .map(|(p, m)| (p - m) / (2.0 * h))
                .collect();
            let exact = directional(&f, &unknowns, &[STATE_VRS[k]], &[1.0]);
            assert_close(&exact, &fd, 1e-6, STATE_NAMES[k]);
            columns += 1;
        }
        // With respect to the excitations and the external moment.
        for (i, name) in MUSCLES
            .iter()
            .map(|m| format!("{m}.excitation"))
            .chain(["ankle.externalMoment".to_string()])
            .enumerate()
        {
            let u = f.get_real(&name);
            let h = if i < 4 { 1e-6 } else { 1e-4 };
            f.set_real(&name, u + h);
            let fp = read(&f);
            f.set_real(&name, u - h);
            let fm = read(&f);
            f.set_real(&name, u);
            let fd: Vec<f64> = fp
                .iter()
                .zip(&fm)
                .map(|(p, m)| (p - m) / (2.0 * h))
                .collect();
            let exact = directional(&f, &unknowns, &[vr(&name)], &[1.0]);
            assert_close(&exact, &fd, 1e-6, &name);
            columns += 1;
        }
    }
    println!("{columns} columns checked, {skipped} skipped (a switch within the difference)");
    assert!(columns > 10 * skipped);
}

#[test]
fn the_jacobian_from_directional_derivatives_is_the_integrators() {
    let f = me_instance("me-jac");
    let sim = case2_simulation();
    let x0 = states(&f);
    let ders = derivative_vrs();
    let mut rng = Lcg(99);
    for _ in 0..20 {
        let x = random_point(&f, &x0, &mut rng);
        let mut sys = sim.system().clone();
        for (i, m) in MUSCLES.iter().enumerate() {
            sys.inputs.excitation[i] = f.get_real(&format!("{m}.excitation"));
        }
        sys.inputs.external_moment = f.get_real("ankle.externalMoment");
        let mut dfdt = vec![0.0; N];
        sys.jacobian(0.0, &x, &mut dfdt);
        let j = sys.dense_jacobian();
        for k in 0..N {
            let column = directional(&f, &ders, &[STATE_VRS[k]], &[1.0]);
            for r in 0..N {
                let e = j[(r, k)];
                assert!(
                    (column[r] - e).abs() <= 1e-12 * e.abs().max(1.0),
                    "J[{r}][{k}]: directional {} vs integrator {e}",
                    column[r]
                );
            }
        }
    }
}

#[test]
fn directional_derivatives_in_co_simulation_match_central_differences() {
    // Prescribed kinematics: the outputs feed through from the angle inputs.
    let f = Fmu::new("cs-dd");
    assert_eq!(f.setup(Some(1e-6), 0.0), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(f.set_int("jointMode", 2), OK);
    assert_eq!(f.exit(), OK, "{}", f.last_message());
    let ders = derivative_vrs();
    let outs = output_vrs();
    let unknowns: Vec<u32> = ders.iter().chain(&outs).copied().collect();
    let inputs = input_vrs();
    let mut rng = Lcg(3);
    let mut t = 0.0;
    for _ in 0..20 {
        for m in MUSCLES {
            f.set_real(&format!("{m}.excitation"), rng.range(0.05, 0.95));
        }
        f.set_real("ankle.angleIn", rng.range(-0.5, 0.4));
        f.set_real("ankle.angularVelocityIn", rng.range(-3.0, 3.0));
        assert!(f.do_step(t, 1e-3) <= WARNING, "{}", f.last_message());
        t += 1e-3;
        for &known in &inputs {
            let name = ankle::variables::lookup(known).unwrap().name;
            let v = f.get_real(name);
            let h = 1e-6;
            f.set_real(name, v + h);
            let fp = f.get_reals(&unknowns);
            f.set_real(name, v - h);
            let fm = f.get_reals(&unknowns);
            f.set_real(name, v);
            let fd: Vec<f64> = fp
                .iter()
                .zip(&fm)
                .map(|(p, m)| (p - m) / (2.0 * h))
                .collect();
            let exact = directional(&f, &unknowns, &[known], &[1.0]);
            assert_close(&exact, &fd, 1e-6, name);
        }
    }
}

#[test]
fn directional_derivative_refusals() {
    let f = me_instance("me-dd-refuse");
    let mut out = [0.0];
    let param = vr("soleus.maxIsometricForce");
    let der = vr("der(ankle.state.angle)");
    unsafe {
        let st =
            lib().fmi2GetDirectionalDerivative(f.c, &der, 1, &param, 1, &1.0, out.as_mut_ptr());
        assert_eq!(st, ERROR);
        assert!(
            f.last_message().contains("not a state or an input"),
            "{}",
            f.last_message()
        );
        let st =
            lib().fmi2GetDirectionalDerivative(f.c, &param, 1, &der, 1, &1.0, out.as_mut_ptr());
        assert_eq!(st, ERROR);
        let st = lib().fmi2GetDirectionalDerivative(
            f.c,
            &der,
            1,
            &STATE_VRS[1],
            1,
            &f64::NAN,
            out.as_mut_ptr(),
        );
        assert_eq!(st, ERROR);
    }
}

fn output_derivative(f: &Fmu, name: &str) -> f64 {
    let (r, order, mut v) = (vr(name), 1, 0.0);
    let st = unsafe { lib().fmi2GetRealOutputDerivatives(f.c, &r, 1, &order, &mut v) };
    assert_eq!(st, OK, "{}", f.last_message());
    v
}

#[test]
fn output_derivatives_in_co_simulation_are_the_outputs_rates() {
    let f = case2_instance("cs-output-derivatives", [0.02, 0.02, 0.02, 1.0]);
    assert_eq!(f.do_step(0.0, 0.01), OK);
    let t = 0.01;
    // Exactly the state equations where an output is a state.
    assert_eq!(
        output_derivative(&f, "ankle.angle"),
        f.get_real("ankle.angularVelocity")
    );
    assert_eq!(
        output_derivative(&f, "soleus.activation"),
        f.get_real("der(soleus.state.activation)")
    );
    // The others against a difference quotient over a short step from a
    // saved state.
    let names = [
        "ankle.moment",
        "tibant.tendonForce",
        "soleus.fiberLength",
        "gasmed.pennationAngle",
    ];
    let rates: Vec<f64> = names.iter().map(|n| output_derivative(&f, n)).collect();
    let saved = f.get_state();
    let h = 1e-6;
    let now: Vec<f64> = names.iter().map(|n| f.get_real(n)).collect();
    assert_eq!(f.do_step(t, h), OK);
    let later: Vec<f64> = names.iter().map(|n| f.get_real(n)).collect();
    assert_eq!(f.set_state(saved), OK);
    f.free_state(saved);
    for (k, name) in names.iter().enumerate() {
        let fd = (later[k] - now[k]) / h;
        // First-order quotient: its error is about h/2 times the second
        // derivative; 1e-3 relative is far above that here.
        assert!(
            (fd - rates[k]).abs() <= 1e-3 * rates[k].abs().max(1e-6),
            "{name}: derivative {} vs difference quotient {fd}",
            rates[k]
        );
    }
    // Order 2 is refused.
    let (r, order, mut v) = (vr("ankle.moment"), 2, 0.0);
    assert_eq!(
        unsafe { lib().fmi2GetRealOutputDerivatives(f.c, &r, 1, &order, &mut v) },
        ERROR
    );
}
