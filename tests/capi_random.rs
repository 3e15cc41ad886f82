//! Random call sequences through the C ABI: whatever an importer does, the
//! FMU answers with a status (and a message for every refusal), never
//! crashes, and never returns a non-finite output.
//!
//! The suite runs a bounded number of sequences; a longer run:
//! `PROPTEST_CASES=20000 cargo test --release --test capi_random`.

mod common;
use common::*;
use fmi_sys::fmi2::*;
use proptest::prelude::*;

#[derive(Clone, Debug)]
enum Call {
    Setup(Option<f64>, f64, Option<f64>),
    Prescribed,
    SetAngle(bool, f64),
    SetDerivative(usize, f64),
    StepNear(f64, f64),
    Mutate(usize, f64),
    Recover,
    Enter,
    Exit,
    Step(f64, f64),
    StepNow(f64),
    SetReal(usize, f64),
    SetInt(usize, i32),
    SetBool(usize, bool),
    GetAll,
    GetState,
    SetState,
    Serialize(Option<usize>),
    Terminate,
    Reset,
}

fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -2.0..2.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(-1e9),
        1 => Just(1e300),
        1 => Just(0.0),
    ]
}

/// Angles and velocities for the prescribed inputs: plausible and absurd.
fn extreme() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => -3.0..3.0f64,
        1 => Just(1e305),
        1 => Just(-1e305),
        1 => Just(1e154),
        1 => Just(-1e30),
        1 => Just(1e3),
    ]
}

/// Input derivatives, up to the ones that broke steps (1e28) and beyond.
fn derivative() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => -100.0..100.0f64,
        1 => Just(1e14),
        1 => Just(-1e28),
        1 => Just(1e300),
        1 => Just(f64::NAN),
    ]
}

/// Tolerances: usable, the ones the integrator cannot honour, and NaN.
fn tolerance() -> impl Strategy<Value = Option<f64>> {
    proptest::option::of(prop_oneof![
        4 => 1e-10..1e-2f64,
        1 => Just(5e-324),
        1 => Just(1e300),
        1 => Just(f64::NAN),
    ])
}

/// Stop times: after the start, before it, NaN.
fn stop_time() -> impl Strategy<Value = Option<f64>> {
    proptest::option::of(prop_oneof![
        4 => 0.0..0.05f64,
        1 => Just(-2.0),
        1 => Just(f64::NAN),
    ])
}

/// The four inputs with derivatives and their value references.
fn input_vr(i: usize) -> u32 {
    let names = [
        "soleus.excitation",
        "tibant.excitation",
        "ankle.externalMoment",
        "ankle.angleIn",
        "ankle.angularVelocityIn",
    ];
    vr(names[i % names.len()])
}

fn call() -> impl Strategy<Value = Call> {
    let n = ankle::variables::VARIABLES.len();
    prop_oneof![
        1 => (tolerance(), -1.0..1.0f64, stop_time()).prop_map(|(t, s, e)| Call::Setup(t, s, e)),
        1 => Just(Call::Prescribed),
        4 => Just(Call::Recover),
        3 => (any::<bool>(), extreme()).prop_map(|(a, v)| Call::SetAngle(a, v)),
        2 => (0..5usize, derivative()).prop_map(|(i, d)| Call::SetDerivative(i, d)),
        2 => (prop_oneof![Just(-9e-10), Just(-5e-10), Just(5e-10), Just(0.0)],
              prop_oneof![Just(5e-10), Just(1e-3), Just(1e-12)]).prop_map(|(dt, h)| Call::StepNear(dt, h)),
        2 => (0..100_000usize, prop_oneof![Just(f64::NAN), Just(0.0), Just(-1.0), Just(1e300), Just(f64::INFINITY)])
            .prop_map(|(at, x)| Call::Mutate(at, x)),
        2 => Just(Call::Enter),
        2 => Just(Call::Exit),
        2 => (value(), value()).prop_map(|(t, h)| Call::Step(t, h)),
        6 => prop_oneof![Just(1e-3), Just(1e-2), Just(1e-5), -1e-3..5e-2f64].prop_map(Call::StepNow),
        6 => (0..n + 2, value()).prop_map(|(i, v)| Call::SetReal(i, v)),
        1 => (0..n + 2, -2..5i32).prop_map(|(i, v)| Call::SetInt(i, v)),
        1 => (0..n + 2, any::<bool>()).prop_map(|(i, v)| Call::SetBool(i, v)),
        3 => Just(Call::GetAll),
        1 => Just(Call::GetState),
        1 => Just(Call::SetState),
        1 => proptest::option::of(0..4000usize).prop_map(Call::Serialize),
        1 => Just(Call::Terminate),
        1 => Just(Call::Reset),
    ]
}

fn vr_of(i: usize) -> u32 {
    ankle::variables::VARIABLES
        .get(i)
        .map(|v| v.vr)
        .unwrap_or(77_777 + i as u32)
}

proptest! {
    // 256 sequences by default (PROPTEST_CASES overrides).
    #![proptest_config(ProptestConfig::default())]

    #[test]
    fn random_call_sequences_never_break_the_fmu(
        start in 0..4u8,
        calls in proptest::collection::vec(call(), 1..40),
    ) {
        static COUNT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let id = COUNT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let f = Fmu::new(&format!("random-{id}"));
        let l = lib();
        let mut saved: fmi2FMUstate = std::ptr::null_mut();
        let mut time = 0.0;
        let outs = output_vrs();
        // Three sequences in four start initialized (forward dynamics, or
        // prescribed kinematics in either control mode) with that state
        // saved, so the calls reach the stepping paths and a recovery
        // returns there; the fourth starts from the instantiated state.
        if start > 0 {
            if start > 1 {
                prop_assert_eq!(f.set_int("jointMode", 2), OK);
                prop_assert_eq!(f.set_int("controlMode", (start - 1) as i32), OK);
            }
            f.init(1e-6);
            prop_assert_eq!(unsafe { l.fmi2GetFMUstate(f.c, &mut saved) }, OK);
        }
        for c in &calls {
            let before = f.messages().len();
            let status = unsafe {
                match *c {
                    Call::Setup(tol, t0, stop) => f.setup_stop(tol, t0, stop),
                    Call::Prescribed => f.set_int("jointMode", 2),
                    // Out of the error state, as an importer would: the
                    // saved state if there is one (it may itself be refused
                    // or be one in the error state), else fmi2Reset.
                    Call::Recover => {
                        if saved.is_null() || l.fmi2SetFMUstate(f.c, saved) != OK {
                            l.fmi2Reset(f.c)
                        } else {
                            OK
                        }
                    }
                    Call::SetAngle(angle, v) => {
                        f.set_real(if angle { "ankle.angleIn" } else { "ankle.angularVelocityIn" }, v)
                    }
                    Call::SetDerivative(i, d) => {
                        let (r, order) = (input_vr(i), 1);
                        l.fmi2SetRealInputDerivatives(f.c, &r, 1, &order, &d)
                    }
                    Call::StepNear(dt, h) => {
                        let mut t = 0.0;
                        let st = l.fmi2GetRealStatus(f.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t);
                        if st == OK { time = t; }
                        let before = read_outputs(&f, &outs);
                        let st = f.do_step(time + dt, h);
                        check_step(&f, &outs, st, before, time)?;
                        st
                    }
                    Call::Mutate(at, x) => {
                        // A serialized state edited and re-checksummed: refused,
                        // or harmless (checked by the calls that follow).
                        let mut n = 0usize;
                        let st = l.fmi2SerializedFMUstateSize(f.c, saved, &mut n);
                        if st == OK && n > 16 {
                            let mut buf = vec![0 as fmi2Byte; n];
                            prop_assert_eq!(l.fmi2SerializeFMUstate(f.c, saved, buf.as_mut_ptr(), n), OK);
                            let at = at % (n - 12);
                            for (k, b) in x.to_le_bytes().iter().enumerate() {
                                buf[at + k] = *b as fmi2Byte;
                            }
                            let body = n - 4;
                            let bytes: Vec<u8> = buf.iter().map(|b| *b as u8).collect();
                            let crc = crc32fast::hash(&bytes[..body]).to_le_bytes();
                            for k in 0..4 { buf[body + k] = crc[k] as fmi2Byte; }
                            let mut s2: fmi2FMUstate = std::ptr::null_mut();
                            let st2 = l.fmi2DeSerializeFMUstate(f.c, buf.as_ptr(), n, &mut s2);
                            if st2 == OK {
                                let st3 = l.fmi2SetFMUstate(f.c, s2);
                                prop_assert!(st3 <= ERROR);
                            }
                            if !s2.is_null() { l.fmi2FreeFMUstate(f.c, &mut s2); }
                            st2
                        } else { st }
                    }
                    Call::Enter => f.enter(),
                    Call::Exit => f.exit(),
                    Call::Step(t, h) => f.do_step(t, h),
                    Call::StepNow(h) => {
                        let mut t = 0.0;
                        let st = l.fmi2GetRealStatus(f.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t);
                        if st == OK { time = t; }
                        let before = read_outputs(&f, &outs);
                        let st = f.do_step(time, h);
                        check_step(&f, &outs, st, before, time)?;
                        st
                    }
                    Call::SetReal(i, v) => { let r = vr_of(i); l.fmi2SetReal(f.c, &r, 1, &v) }
                    Call::SetInt(i, v) => { let r = vr_of(i); l.fmi2SetInteger(f.c, &r, 1, &v) }
                    Call::SetBool(i, v) => { let r = vr_of(i); let b = v as i32; l.fmi2SetBoolean(f.c, &r, 1, &b) }
                    Call::GetAll => {
                        let mut v = vec![0.0; outs.len()];
                        let st = l.fmi2GetReal(f.c, outs.as_ptr(), outs.len(), v.as_mut_ptr());
                        if st == OK {
                            prop_assert!(v.iter().all(|x| x.is_finite()), "non-finite output after {calls:?}");
                        }
                        st
                    }
                    Call::GetState => l.fmi2GetFMUstate(f.c, &mut saved),
                    Call::SetState => l.fmi2SetFMUstate(f.c, saved),
                    Call::Serialize(corrupt) => {
                        let mut n = 0usize;
                        let st = l.fmi2SerializedFMUstateSize(f.c, saved, &mut n);
                        if st == OK {
                            let mut buf = vec![0 as fmi2Byte; n];
                            prop_assert_eq!(l.fmi2SerializeFMUstate(f.c, saved, buf.as_mut_ptr(), n), OK);
                            if let Some(k) = corrupt { if n > 0 { buf[k % n] ^= 0x21; } }
                            let mut s2: fmi2FMUstate = std::ptr::null_mut();
                            let st2 = l.fmi2DeSerializeFMUstate(f.c, buf.as_ptr(), n, &mut s2);
                            if corrupt.is_some() {
                                prop_assert_eq!(st2, ERROR);
                            } else {
                                // A state the FMU wrote itself passes every check.
                                prop_assert_eq!(st2, OK, "own state refused: {}", f.last_message());
                            }
                            if !s2.is_null() { l.fmi2FreeFMUstate(f.c, &mut s2); }
                            st2
                        } else { st }
                    }
                    Call::Terminate => l.fmi2Terminate(f.c),
                    Call::Reset => l.fmi2Reset(f.c),
                }
            };
            prop_assert!(status <= FATAL, "status {status}");
            prop_assert!(status != FATAL, "fatal after {c:?}");
            if status >= WARNING {
                prop_assert!(f.messages().len() > before, "{c:?} answered {status} without a message");
            }
        }
        if !saved.is_null() {
            unsafe { l.fmi2FreeFMUstate(f.c, &mut saved) };
        }
    }
}

/// Every output, or None where they cannot be read now.
fn read_outputs(f: &Fmu, outs: &[u32]) -> Option<Vec<u64>> {
    let mut v = vec![0.0; outs.len()];
    let st = unsafe { lib().fmi2GetReal(f.c, outs.as_ptr(), outs.len(), v.as_mut_ptr()) };
    (st == OK).then(|| v.iter().map(|x| x.to_bits()).collect())
}

/// What every fmi2DoStep must keep: a discarded step leaves every output
/// as it was; a completed one moves the time forward; outputs stay finite.
fn check_step(
    f: &Fmu,
    outs: &[u32],
    st: fmi2Status,
    before: Option<Vec<u64>>,
    time: f64,
) -> Result<(), TestCaseError> {
    if st == DISCARD {
        prop_assert_eq!(
            read_outputs(f, outs),
            before,
            "a discarded step changed outputs"
        );
    }
    if st <= WARNING {
        let mut t = f64::NAN;
        let s =
            unsafe { lib().fmi2GetRealStatus(f.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t) };
        prop_assert_eq!(s, OK);
        prop_assert!(t > time, "time went from {} to {}", time, t);
        let now = read_outputs(f, outs).expect("outputs after a step");
        prop_assert!(
            now.iter().all(|b| f64::from_bits(*b).is_finite()),
            "non-finite output after a step"
        );
    }
    Ok(())
}
