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
    Setup(Option<f64>, f64),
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

fn call() -> impl Strategy<Value = Call> {
    let n = ankle::variables::VARIABLES.len();
    prop_oneof![
        1 => (proptest::option::of(1e-10..1e-2f64), -1.0..1.0f64).prop_map(|(t, s)| Call::Setup(t, s)),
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
    fn random_call_sequences_never_break_the_fmu(calls in proptest::collection::vec(call(), 1..40)) {
        static COUNT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let id = COUNT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let f = Fmu::new(&format!("random-{id}"));
        let l = lib();
        let mut saved: fmi2FMUstate = std::ptr::null_mut();
        let mut time = 0.0;
        let outs = output_vrs();
        for c in &calls {
            let before = f.messages().len();
            let status = unsafe {
                match *c {
                    Call::Setup(tol, t0) => f.setup(tol, t0),
                    Call::Enter => f.enter(),
                    Call::Exit => f.exit(),
                    Call::Step(t, h) => f.do_step(t, h),
                    Call::StepNow(h) => {
                        let mut t = 0.0;
                        let st = l.fmi2GetRealStatus(f.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t);
                        if st == OK { time = t; }
                        f.do_step(time, h)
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
                            if corrupt.is_some() { prop_assert_eq!(st2, ERROR); }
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
