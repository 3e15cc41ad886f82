//! Regression tests for what a hostile tester found (issue 13), through the
//! C ABI as an importer meets it: each test names the defect it guards.

mod common;
use common::*;
use fmi_sys::fmi2::*;

const CASE2: [f64; 4] = [0.02, 0.02, 0.02, 1.0];
const MUSCLES: [&str; 4] = ["soleus", "gasmed", "gaslat", "tibant"];

/// Every output, bit for bit.
fn output_bits(f: &Fmu) -> Vec<u64> {
    f.get_reals(&output_vrs())
        .iter()
        .map(|x| x.to_bits())
        .collect()
}

fn assert_outputs_finite(f: &Fmu) {
    let names: Vec<&str> = ankle::variables::VARIABLES
        .iter()
        .filter(|v| v.causality == ankle::variables::Causality::Output)
        .map(|v| v.name)
        .collect();
    for (name, x) in names.iter().zip(f.get_reals(&output_vrs())) {
        assert!(x.is_finite(), "{name} = {x}");
    }
}

fn set_reals(f: &Fmu, names: &[&str], values: &[f64]) -> fmi2Status {
    let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
    unsafe { lib().fmi2SetReal(f.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
}

fn set_derivative(f: &Fmu, name: &str, d: f64) -> fmi2Status {
    let r = vr(name);
    let order = 1;
    unsafe { lib().fmi2SetRealInputDerivatives(f.c, &r, 1, &order, &d) }
}

fn last_successful_time(f: &Fmu) -> f64 {
    let mut t = f64::NAN;
    let st = unsafe { lib().fmi2GetRealStatus(f.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t) };
    assert_eq!(st, OK, "{}", f.last_message());
    t
}

/// An initialized instance in prescribed kinematics (`control_mode` 1 or 2).
fn prescribed_instance(name: &str, control_mode: i32) -> Fmu {
    let f = Fmu::new(name);
    assert_eq!(f.set_int("jointMode", 2), OK);
    assert_eq!(f.set_int("controlMode", control_mode), OK);
    f.init(1e-6);
    f
}

// 1. Direct feedthrough lets infinity out --------------------------------

#[test]
fn prescribed_angle_inputs_never_make_an_output_non_finite() {
    for control_mode in [1, 2] {
        let f = prescribed_instance(&format!("feedthrough-{control_mode}"), control_mode);
        assert_eq!(f.do_step(0.0, 1e-3), OK);
        let saved = f.get_state();
        let before = output_bits(&f);
        for (names, values) in [
            (&["ankle.angleIn"][..], &[1e305][..]),
            (&["ankle.angleIn"][..], &[-1e200][..]),
            (&["ankle.angularVelocityIn"][..], &[1e305][..]),
            // In one array with a valid value: none of them is taken.
            (
                &["soleus.excitation", "ankle.angleIn"][..],
                &[0.5, 1e305][..],
            ),
            (
                &["ankle.angleIn", "ankle.angularVelocityIn"][..],
                &[1e154, 1e154][..],
            ),
        ] {
            let st = set_reals(&f, names, values);
            if st == ERROR {
                assert!(
                    f.last_message().contains("non-finite outputs"),
                    "{}",
                    f.last_message()
                );
                // Nothing changed: outputs and inputs are as before.
                assert_eq!(output_bits(&f), before, "{names:?} = {values:?}");
                assert_eq!(f.get_real("soleus.excitation"), 0.01);
                assert_eq!(f.get_real("ankle.angleIn"), 0.0);
                f.restore_after_error(saved);
            } else {
                assert!(st <= WARNING, "{names:?}: {st}");
                assert_outputs_finite(&f);
                assert_eq!(f.set_state(saved), OK);
            }
        }
        // The angle that overflowed the path polynomials is refused in any case.
        assert_eq!(f.set_real("ankle.angleIn", 1e305), ERROR);
        f.restore_after_error(saved);
        // A real angle feeds through at once, and the step goes on from it.
        assert_eq!(f.set_real("ankle.angleIn", 0.1), OK);
        assert_eq!(f.get_real("ankle.angle"), 0.1);
        assert_ne!(output_bits(&f), before);
        // (a jump of the angle may act a guard: a warning, no failure)
        assert!(f.do_step(1e-3, 1e-3) <= WARNING, "{}", f.last_message());
        assert_outputs_finite(&f);
        f.free_state(saved);
    }
}

#[test]
fn the_same_angle_is_refused_at_initialization() {
    let f = Fmu::new("feedthrough-init");
    assert_eq!(f.set_int("jointMode", 2), OK);
    assert_eq!(f.setup(Some(1e-6), 0.0), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(f.set_real("ankle.angleIn", 1e305), OK);
    assert_eq!(f.exit(), ERROR);
    assert!(
        f.last_message().contains("non-finite"),
        "{}",
        f.last_message()
    );
    assert_eq!(f.fmi_state(), "error");
}

// 2. A serialized state is trusted once its checksum matches ------------

/// `bytes` with the f64 `old` at its `nth` occurrence (from the end when
/// `from_end`) replaced by `new`, and the CRC fixed: an edited state a
/// checksum cannot tell from a real one.
fn edit_f64(bytes: &[u8], old: f64, new: f64, from_end: bool) -> Vec<u8> {
    let pat = old.to_le_bytes();
    let body = bytes.len() - 4;
    let hits: Vec<usize> = (0..body - 8).filter(|&i| bytes[i..i + 8] == pat).collect();
    let at = if from_end { hits.last() } else { hits.first() };
    let at = *at.unwrap_or_else(|| panic!("{old} not in the state"));
    let mut out = bytes.to_vec();
    out[at..at + 8].copy_from_slice(&new.to_le_bytes());
    fix_crc(out)
}

fn fix_crc(mut bytes: Vec<u8>) -> Vec<u8> {
    let n = bytes.len() - 4;
    let crc = crc32fast::hash(&bytes[..n]).to_le_bytes();
    bytes[n..].copy_from_slice(&crc);
    bytes
}

/// Offset of the FMI state byte: magic 8, version 4, GUID length 4, GUID.
fn state_byte_offset() -> usize {
    16 + guid().len()
}

fn assert_refused(f: &Fmu, what: &str, bytes: &[u8], expect: &str, saved: fmi2FMUstate) {
    let (st, s) = f.deserialize(bytes);
    assert_eq!(st, ERROR, "{what} accepted");
    assert!(s.is_null());
    assert!(
        f.last_message().contains(expect),
        "{what}: {}",
        f.last_message()
    );
    f.restore_after_error(saved);
}

#[test]
fn an_edited_and_rechecksummed_state_is_checked_like_the_api() {
    let f = case2_instance("edited", CASE2);
    run_case2(&f, 0.0, 0.01, CASE2);
    let saved = f.get_state();
    let good = f.serialize(saved);
    // Re-checksummed but unchanged: accepted.
    let (st, s) = f.deserialize(&fix_crc(good.clone()));
    assert_eq!(st, OK, "{}", f.last_message());
    f.free_state(s);
    let angle = f.get_real("ankle.angle");
    let t = 0.01;
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        (
            "NaN cached output",
            edit_f64(&good, angle, f64::NAN, true),
            "cached outputs",
        ),
        (
            "F0 NaN",
            edit_f64(&good, 3549.0, f64::NAN, false),
            "soleus.maxIsometricForce = NaN",
        ),
        (
            "F0 0",
            edit_f64(&good, 3549.0, 0.0, false),
            "soleus.maxIsometricForce = 0",
        ),
        (
            "F0 -1",
            edit_f64(&good, 3549.0, -1.0, false),
            "soleus.maxIsometricForce = -1",
        ),
        (
            "L0 0",
            edit_f64(&good, 0.05, 0.0, false),
            "soleus.optimalFiberLength = 0",
        ),
        (
            "lastSuccessfulTime NaN",
            {
                let at = state_byte_offset() + 1;
                let mut b = good.clone();
                b[at..at + 8].copy_from_slice(&f64::NAN.to_le_bytes());
                fix_crc(b)
            },
            "last successful time",
        ),
        (
            "model time NaN",
            edit_f64(&good, t, f64::NAN, true),
            "not finite",
        ),
        (
            "instantiated with a running model",
            {
                let mut b = good.clone();
                b[state_byte_offset()] = 0;
                fix_crc(b)
            },
            "FMI state instantiated",
        ),
    ];
    for (what, bytes, expect) in &cases {
        assert_refused(&f, what, bytes, expect, saved);
    }
    // A state saved in initialization mode cannot claim to be stepping.
    let g = Fmu::new("edited-init");
    assert_eq!(g.setup(Some(1e-6), 0.0), OK);
    assert_eq!(g.enter(), OK);
    let init = g.get_state();
    let mut b = g.serialize(init);
    b[state_byte_offset()] = 2; // stepComplete
    assert_refused(
        &g,
        "stepComplete before initialization",
        &fix_crc(b),
        "not initialized",
        init,
    );
    g.free_state(init);
    // Nothing was taken: the instance goes on exactly as before.
    assert_eq!(f.get_real("ankle.angle"), angle);
    assert_eq!(f.do_step(t, 1e-3), OK);
    f.free_state(saved);
}

// 3. fmi2Discard leaves every output as it was ---------------------------

#[test]
fn a_discarded_step_leaves_every_output_as_it_was() {
    // Forward dynamics: an absurd external moment; prescribed kinematics: an
    // absurd angular acceleration (the velocity input's derivative).
    let fd = case2_instance("discard-fd", CASE2);
    let pk = prescribed_instance("discard-pk", 1);
    for (f, input, deriv) in [
        (&fd, "ankle.externalMoment", false),
        (&pk, "ankle.angularVelocityIn", true),
    ] {
        assert_eq!(f.do_step(0.0, 1e-3), OK);
        let before = output_bits(f);
        let st = if deriv {
            set_derivative(f, input, 1e308)
        } else {
            f.set_real(input, 1e308)
        };
        assert_eq!(st, OK, "{}", f.last_message());
        assert_eq!(f.do_step(1e-3, 1e-3), DISCARD, "{input}");
        assert!(f.last_message().contains("keep their values"));
        assert_eq!(output_bits(f), before, "{input}: outputs changed");
        assert_eq!(last_successful_time(f), 1e-3);
    }
}

// 4. The stop time is enforced ---------------------------------------------

#[test]
fn no_step_ends_after_the_stop_time() {
    let f = Fmu::new("stop");
    assert_eq!(f.setup_stop(Some(1e-6), 0.0, Some(0.1)), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(f.exit(), OK);
    // 100 steps summed in floating point land on 0.1 within rounding.
    let mut t = 0.0;
    for _ in 0..100 {
        assert_eq!(f.do_step(t, 1e-3), OK, "{}", f.last_message());
        t += 1e-3;
    }
    assert_eq!(last_successful_time(&f), 0.1);
    let saved = f.get_state();
    assert_eq!(f.do_step(t, 1e-3), ERROR);
    assert!(
        f.last_message().contains("stopTime"),
        "{}",
        f.last_message()
    );
    f.restore_after_error(saved);
    assert_eq!(last_successful_time(&f), 0.1);
    f.free_state(saved);
    // A stop time that is NaN, infinite or before the start is refused.
    for stop in [f64::NAN, f64::INFINITY, -0.5] {
        let g = Fmu::new("stop-bad");
        assert_eq!(g.setup_stop(None, 0.0, Some(stop)), ERROR, "{stop}");
        assert!(g.last_message().contains("stopTime"));
    }
    // An undefined stop time's value is not looked at.
    let g = Fmu::new("stop-undefined");
    let st = unsafe { lib().fmi2SetupExperiment(g.c, 0, 0.0, 0.0, 0, f64::NAN) };
    assert_eq!(st, OK);
}

#[test]
fn the_stop_time_travels_with_a_saved_state() {
    let f = Fmu::new("stop-saved");
    assert_eq!(f.setup_stop(None, 0.0, Some(2e-3)), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(f.exit(), OK);
    let s = f.get_state();
    let bytes = f.serialize(s);
    f.free_state(s);
    let g = Fmu::new("stop-restored");
    let (st, s2) = g.deserialize(&bytes);
    assert_eq!(st, OK, "{}", g.last_message());
    assert_eq!(g.set_state(s2), OK);
    g.free_state(s2);
    assert_eq!(g.do_step(0.0, 2e-3), OK);
    assert_eq!(g.do_step(2e-3, 1e-3), ERROR);
    assert!(g.last_message().contains("stopTime"));
}

// 5. Time never runs backwards ---------------------------------------------

#[test]
fn the_fmus_time_never_decreases_and_a_step_starts_where_the_last_ended() {
    let f = case2_instance("time", CASE2);
    assert_eq!(f.do_step(0.0, 1e-3), OK);
    let saved = f.get_state();
    let t = 1e-3;
    // Inside the communication-point tolerance, but ending before now.
    assert_eq!(f.do_step(t - 9e-10, 5e-10), ERROR);
    assert!(
        f.last_message().contains("never decreases"),
        "{}",
        f.last_message()
    );
    assert_eq!(f.get_real("ankle.angle").to_bits(), {
        f.restore_after_error(saved);
        f.get_real("ankle.angle").to_bits()
    });
    assert_eq!(last_successful_time(&f), t);
    // Ending exactly now is no step either.
    assert_eq!(f.do_step(t - 5e-10, 5e-10), ERROR);
    f.restore_after_error(saved);
    // Within the tolerance and ending later: the step starts at the FMU's
    // own time and ends at t + h as the importer counts.
    let angle = f.get_real("ankle.angle");
    assert_eq!(f.do_step(t - 5e-10, 1e-3), OK);
    assert_eq!(last_successful_time(&f), t - 5e-10 + 1e-3);
    assert_ne!(f.get_real("ankle.angle"), angle);
    // Repeated sub-tolerance steps cannot walk the time back.
    let mut now = last_successful_time(&f);
    for _ in 0..20 {
        let st = f.do_step(now - 9e-10, 5e-10);
        assert_eq!(st, ERROR);
        assert_eq!(f.fmi_state(), "error");
        assert_eq!(f.set_state(saved), OK);
        assert!(last_successful_time(&f) >= now.min(t));
        assert_eq!(f.do_step(t, 1e-3), OK);
        assert!(last_successful_time(&f) > now.min(t));
        now = last_successful_time(&f);
    }
    f.free_state(saved);
}

// 6. Warnings report the accepted solution, not trial stages ---------------

#[test]
fn huge_excitation_derivatives_raise_no_false_warnings() {
    for d in [1e14, 1e28, 1e300] {
        let f = case2_instance(&format!("derivative-{d:e}"), CASE2);
        for m in MUSCLES {
            assert_eq!(set_derivative(&f, &format!("{m}.excitation"), d), OK);
        }
        for k in 0..20 {
            let st = f.do_step(k as f64 * 1e-3, 1e-3);
            assert_eq!(st, OK, "d = {d:e}, step {k}: {}", f.last_message());
            assert!(f.get_real("ankle.angle").to_degrees() > -8.0);
        }
        assert!(
            f.messages().iter().all(|m| m.level > log::Level::Warn),
            "d = {d:e}: {:?}",
            f.messages()
        );
        assert_eq!(f.get_real("soleus.excitation"), 1.0);
    }
}

#[test]
fn a_real_excursion_is_reported_when_it_happens() {
    // Case 1's soleus alone, its excitation jumping to 1 through a huge
    // derivative: the ankle plantarflexes out of the fitted range.
    let f = Fmu::new("excursion");
    for m in ["gasmed", "gaslat", "tibant"] {
        assert_eq!(f.set_bool(&format!("{m}.enabled"), false), OK);
    }
    f.init(1e-6);
    assert_eq!(set_derivative(&f, "soleus.excitation", 1e14), OK);
    let min = f.get_real("ankle.angleRangeMin");
    let mut previous = f.get_real("ankle.angle");
    let mut reported_at = None;
    for k in 0..400 {
        let n = f.messages().len();
        let st = f.do_step(k as f64 * 1e-3, 1e-3);
        assert!(st <= WARNING, "{}", f.last_message());
        let angle = f.get_real("ankle.angle");
        let new: Vec<String> = f.messages()[n..].iter().map(|m| m.text.clone()).collect();
        if new.iter().any(|m| m.contains("left the range")) {
            assert!(reported_at.is_none(), "reported twice");
            assert!(
                angle < min && previous >= min,
                "reported at {angle} rad (previous {previous})"
            );
            reported_at = Some(k);
        }
        previous = angle;
    }
    assert!(
        reported_at.is_some(),
        "the excursion to {previous} rad was never reported"
    );
}

// 7. A tolerance the integrator cannot honour ------------------------------

#[test]
fn a_tolerance_outside_what_the_integrator_honours_is_clamped_with_a_warning() {
    for (tol, used) in [(5e-324, "1e-12"), (1e-300, "1e-12"), (1e300, "1e-1")] {
        let f = Fmu::new("tolerance");
        assert_eq!(f.setup(Some(tol), 0.0), WARNING, "{tol}");
        assert!(
            f.last_message().contains("clamped to") && f.last_message().contains(used),
            "{}",
            f.last_message()
        );
        assert_eq!(f.enter(), OK);
        for (m, u) in MUSCLES.iter().zip(CASE2) {
            assert_eq!(f.set_real(&format!("{m}.excitation"), u), OK);
        }
        assert_eq!(f.exit(), OK);
        for k in 0..5 {
            assert_eq!(
                f.do_step(k as f64 * 1e-3, 1e-3),
                OK,
                "{tol}: {}",
                f.last_message()
            );
        }
    }
}

// 8. Instance names that are not UTF-8 ---------------------------------------

#[test]
fn an_instance_name_that_is_not_utf8_is_named_as_such() {
    let g = std::ffi::CString::new(guid()).unwrap();
    let cb = callbacks();
    let name = c"bad\xff\xfename";
    let c = unsafe {
        lib().fmi2Instantiate(
            name.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            g.as_ptr(),
            null() as _,
            &cb,
            0,
            0,
        )
    };
    assert!(c.is_null());
    let all = all_messages();
    let m = all
        .iter()
        .find(|m| m.text.contains("bad\u{fffd}\u{fffd}name"))
        .expect("a message naming the instance");
    assert!(m.text.contains("not valid UTF-8"), "{}", m.text);
    // An empty name and a GUID that is not UTF-8 get their own messages.
    let c = unsafe {
        lib().fmi2Instantiate(
            c"".as_ptr(),
            fmi2Type_fmi2CoSimulation,
            g.as_ptr(),
            null() as _,
            &cb,
            0,
            0,
        )
    };
    assert!(c.is_null());
    assert!(all_messages()
        .iter()
        .any(|m| m.text.contains("instanceName is empty")));
    let c = unsafe {
        lib().fmi2Instantiate(
            c"utf8-guid".as_ptr(),
            fmi2Type_fmi2CoSimulation,
            c"{\xff}".as_ptr(),
            null() as _,
            &cb,
            0,
            0,
        )
    };
    assert!(c.is_null());
    assert!(messages("utf8-guid")
        .iter()
        .any(|m| m.text.contains("does not match")));
}

// 9. fmi2Error puts the instance into the error state ---------------------

#[test]
fn after_fmi2error_only_a_restore_or_reset_continues() {
    let f = case2_instance("error-state", CASE2);
    assert_eq!(f.do_step(0.0, 1e-3), OK);
    let saved = f.get_state();
    let angle = f.get_real("ankle.angle");
    assert_eq!(f.set_real("soleus.excitation", f64::NAN), ERROR);
    assert_eq!(f.fmi_state(), "error");
    // No step, no input, no terminate; outputs can be read, unchanged.
    assert_eq!(f.do_step(1e-3, 1e-3), ERROR);
    assert!(f.last_message().contains("not allowed in state error"));
    assert_eq!(f.set_real("soleus.excitation", 0.5), ERROR);
    assert_eq!(unsafe { lib().fmi2Terminate(f.c) }, ERROR);
    assert_eq!(f.get_real("ankle.angle"), angle);
    assert_eq!(f.get_real("soleus.excitation"), 0.02);
    // A state saved before the error brings it back ...
    assert_eq!(f.set_state(saved), OK);
    assert_eq!(f.do_step(1e-3, 1e-3), OK);
    // ... and so does fmi2Reset.
    assert_eq!(f.set_real("foot.inertia", 1.0), ERROR);
    assert_eq!(unsafe { lib().fmi2Reset(f.c) }, OK);
    assert_eq!(f.fmi_state(), "instantiated");
    f.init(1e-6);
    assert_eq!(f.do_step(0.0, 1e-3), OK);
    f.free_state(saved);
}

#[test]
fn a_call_not_allowed_now_or_not_provided_leaves_the_state() {
    let f = case2_instance("not-allowed", CASE2);
    // Not allowed in stepComplete: refused, nothing done, still stepping.
    assert_eq!(f.setup(None, 0.0), ERROR);
    assert_eq!(f.enter(), ERROR);
    assert_eq!(f.fmi_state(), "stepComplete");
    // Not provided (fmi2DoStep is synchronous: nothing to cancel): the same.
    let st = unsafe { lib().fmi2CancelStep(f.c) };
    assert_eq!(st, ERROR);
    assert_eq!(f.fmi_state(), "stepComplete");
    assert_eq!(f.do_step(0.0, 1e-3), OK);
}

// A start in motion: in prescribed kinematics the plant's velocity ----------

#[test]
fn prescribed_kinematics_starts_in_motion_like_forward_dynamics() {
    for model in [1, 2] {
        let (theta0, omega0) = (0.2, -2.0);
        let fd = Fmu::new("motion-fd");
        assert_eq!(fd.set_int("muscleModel", model), OK);
        assert_eq!(fd.set_real("ankle.initialAngle", theta0), OK);
        assert_eq!(fd.set_real("ankle.initialAngularVelocity", omega0), OK);
        let pk = Fmu::new("motion-pk");
        assert_eq!(pk.set_int("muscleModel", model), OK);
        assert_eq!(pk.set_int("jointMode", 2), OK);
        for f in [&fd, &pk] {
            assert_eq!(f.setup(Some(1e-8), 0.0), OK);
            assert_eq!(f.enter(), OK);
            for (m, u) in MUSCLES.iter().zip(CASE2) {
                assert_eq!(f.set_real(&format!("{m}.excitation"), u), OK);
            }
        }
        assert_eq!(pk.set_real("ankle.angleIn", theta0), OK);
        assert_eq!(pk.set_real("ankle.angularVelocityIn", omega0), OK);
        assert_eq!(fd.exit(), OK, "{}", fd.last_message());
        assert_eq!(pk.exit(), OK, "{}", pk.last_message());
        for m in MUSCLES {
            let name = format!("{m}.fiberVelocity");
            let (a, b) = (fd.get_real(&name), pk.get_real(&name));
            assert_eq!(a.to_bits(), b.to_bits(), "model {model}: {name}");
            // Not at rest: the fiber moves with the path (MODEL.md 10).
            assert!(a.abs() > 1e-4, "model {model}: {name} = {a}");
            let len = format!("{m}.fiberLength");
            assert_eq!(fd.get_real(&len).to_bits(), pk.get_real(&len).to_bits());
        }
    }
}

#[test]
fn a_step_ending_where_an_input_overflows_is_discarded() {
    // Found by the randomized test: an input derivative of 1e14 over a step
    // of 1e300 s makes the (unused) external moment infinite at the step's
    // end; the step is discarded rather than leaving a state that its own
    // deserialization would refuse.
    let f = prescribed_instance("input-overflow", 1);
    assert_eq!(set_derivative(&f, "ankle.externalMoment", 1e14), OK);
    let before = output_bits(&f);
    assert_eq!(f.do_step(0.0, 1e300), DISCARD);
    assert_eq!(output_bits(&f), before);
    let s = f.get_state();
    let (st, s2) = f.deserialize(&f.serialize(s));
    assert_eq!(st, OK, "{}", f.last_message());
    f.free_state(s2);
    f.free_state(s);
}

#[test]
fn a_start_in_motion_the_balance_cannot_carry_starts_at_rest_with_a_warning() {
    // 200 rad/s: the fibers' share is far beyond the thesis model's
    // force-velocity range (MODEL.md 10: fall back to the rest equilibrium).
    let f = Fmu::new("motion-fallback");
    assert_eq!(f.set_real("ankle.initialAngularVelocity", 200.0), OK);
    assert_eq!(f.setup(Some(1e-6), 0.0), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(f.exit(), WARNING);
    assert!(
        f.messages()
            .iter()
            .any(|m| m.text.contains("cannot carry") && m.text.contains("starts at rest")),
        "{:?}",
        f.messages()
    );
    let rest = Fmu::new("motion-fallback-rest");
    rest.init(1e-6);
    let fell_back = MUSCLES.iter().any(|m| {
        let name = format!("{m}.fiberLength");
        f.get_real(&name) == rest.get_real(&name)
    });
    assert!(fell_back, "no fiber started at its rest length");
}
