//! The FMU through its C ABI, as an importer drives it: the state machine,
//! every refusal, saving and restoring, and many instances at once.

mod common;
use common::*;
use fmi_sys::fmi2::*;

const CASE2: [f64; 4] = [0.02, 0.02, 0.02, 1.0];

#[test]
fn version_and_platform() {
    assert_eq!(cstr(unsafe { lib().fmi2GetVersion() }), "2.0");
    assert_eq!(cstr(unsafe { lib().fmi2GetTypesPlatform() }), "default");
}

#[test]
fn instantiation_refuses_wrong_guid_type_and_null_arguments() {
    assert!(Fmu::try_new(
        "wrong-guid",
        "{not-the-guid}",
        fmi2Type_fmi2CoSimulation,
        true
    )
    .is_none());
    assert!(messages("wrong-guid")
        .iter()
        .any(|m| m.text.contains("GUID")));
    assert!(Fmu::try_new("wrong-type", &guid(), 7, true).is_none());
    assert!(messages("wrong-type")
        .iter()
        .any(|m| m.text.contains("fmuType")));
    let g = std::ffi::CString::new(guid()).unwrap();
    let cb = callbacks();
    unsafe {
        // No callbacks at all, no name, no GUID: NULL, no crash.
        let c = lib().fmi2Instantiate(
            c"x".as_ptr(),
            fmi2Type_fmi2CoSimulation,
            g.as_ptr(),
            null() as _,
            std::ptr::null(),
            0,
            0,
        );
        assert!(c.is_null());
        let c = lib().fmi2Instantiate(
            std::ptr::null(),
            fmi2Type_fmi2CoSimulation,
            g.as_ptr(),
            null() as _,
            &cb,
            0,
            0,
        );
        assert!(c.is_null());
        let c = lib().fmi2Instantiate(
            c"x".as_ptr(),
            fmi2Type_fmi2CoSimulation,
            std::ptr::null(),
            null() as _,
            &cb,
            0,
            0,
        );
        assert!(c.is_null());
        // A NULL logger is tolerated (and never called).
        let quiet = fmi2CallbackFunctions {
            logger: None,
            ..callbacks()
        };
        let c = lib().fmi2Instantiate(
            c"quiet".as_ptr(),
            fmi2Type_fmi2CoSimulation,
            g.as_ptr(),
            null() as _,
            &quiet,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(lib().fmi2DoStep(c, 0.0, 1e-3, 0), ERROR);
        lib().fmi2FreeInstance(c);
    }
}

#[test]
fn null_instance_is_refused_by_every_function() {
    let c = null();
    let mut x = 0.0;
    let r = 0u32;
    unsafe {
        let l = lib();
        assert_eq!(l.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), ERROR);
        assert_eq!(l.fmi2EnterInitializationMode(c), ERROR);
        assert_eq!(l.fmi2ExitInitializationMode(c), ERROR);
        assert_eq!(l.fmi2DoStep(c, 0.0, 1e-3, 0), ERROR);
        assert_eq!(l.fmi2GetReal(c, &r, 1, &mut x), ERROR);
        assert_eq!(l.fmi2SetReal(c, &r, 1, &x), ERROR);
        assert_eq!(l.fmi2Terminate(c), ERROR);
        assert_eq!(l.fmi2Reset(c), ERROR);
        assert_eq!(l.fmi2SetDebugLogging(c, 1, 0, std::ptr::null()), ERROR);
        let mut s: fmi2FMUstate = null();
        assert_eq!(l.fmi2GetFMUstate(c, &mut s), ERROR);
        l.fmi2FreeInstance(c);
    }
}

#[test]
fn calls_in_the_wrong_state_are_refused_and_named() {
    let f = Fmu::new("states");
    assert_eq!(f.do_step(0.0, 1e-3), ERROR);
    assert!(f.last_message().contains("fmi2DoStep") && f.last_message().contains("instantiated"));
    assert_eq!(f.get_real_status("ankle.angle").0, ERROR);
    assert_eq!(f.exit(), ERROR);
    f.init(1e-6);
    assert_eq!(f.setup(Some(1e-6), 0.0), ERROR);
    assert!(f.last_message().contains("stepComplete"));
    assert_eq!(f.enter(), ERROR);
    assert_eq!(f.exit(), ERROR);
    assert_eq!(f.do_step(0.0, 1e-3), OK);
    assert_eq!(unsafe { lib().fmi2Terminate(f.c) }, OK);
    assert_eq!(f.do_step(1e-3, 1e-3), ERROR);
    assert!(f.last_message().contains("terminated"));
    // Inputs cannot be set once terminated; outputs can still be read.
    assert_eq!(f.set_real("soleus.excitation", 0.5), ERROR);
    assert!(f.get_real("ankle.angle").is_finite());
}

#[test]
fn fixed_parameters_after_initialization_and_outputs_are_refused() {
    let f = Fmu::new("fixed");
    assert_eq!(f.set_real("foot.inertia", 0.02), OK);
    f.init(1e-6);
    let saved = f.get_state();
    assert_eq!(f.set_real("foot.inertia", 0.03), ERROR);
    assert!(
        f.last_message().contains("foot.inertia") && f.last_message().contains("fixed parameter")
    );
    assert_eq!(f.get_real("foot.inertia"), 0.02);
    f.restore_after_error(saved);
    assert_eq!(f.set_real("ankle.angle", 0.1), ERROR);
    assert!(f.last_message().contains("output"));
    f.restore_after_error(saved);
    assert_eq!(f.set_real("muscles.hillBrel", 1.0), ERROR);
    f.restore_after_error(saved);
    assert_eq!(f.set_int("controlMode", 2), ERROR);
    f.restore_after_error(saved);
    f.free_state(saved);
}

#[test]
fn non_finite_values_are_refused_and_change_nothing() {
    let f = Fmu::new("nan");
    assert_eq!(f.enter(), OK);
    let saved = f.get_state();
    for (name, bad) in [
        ("soleus.excitation", f64::NAN),
        ("ankle.externalMoment", f64::INFINITY),
        ("soleus.maxIsometricForce", f64::NEG_INFINITY),
        ("foot.inertia", f64::NAN),
    ] {
        let before = { f.enter_peek(name) };
        assert_eq!(f.set_real(name, bad), ERROR, "{name}");
        assert!(f.last_message().contains(name) && f.last_message().contains("not finite"));
        assert_eq!(
            f.enter_peek(name).to_bits(),
            before.to_bits(),
            "{name} changed"
        );
        f.restore_after_error(saved);
    }
    // A refused array call changes nothing, not even its valid elements.
    let vrs = [vr("soleus.excitation"), vr("tibant.excitation")];
    let vals = [0.5, f64::NAN];
    assert_eq!(
        unsafe { lib().fmi2SetReal(f.c, vrs.as_ptr(), 2, vals.as_ptr()) },
        ERROR
    );
    assert_eq!(f.enter_peek("soleus.excitation"), 0.01);
    assert_eq!(f.get_real("tibant.excitation"), 0.01);
    f.restore_after_error(saved);
    f.free_state(saved);
}

trait Peek {
    fn enter_peek(&self, name: &str) -> f64;
}

impl Peek for Fmu {
    /// Reads a value, entering initialization mode if needed (values cannot
    /// be read in the instantiated state).
    fn enter_peek(&self, name: &str) -> f64 {
        let (s, v) = self.get_real_status(name);
        if s == OK {
            return v;
        }
        assert_eq!(self.enter(), OK);
        self.get_real(name)
    }
}

#[test]
fn excitation_outside_range_is_clamped_with_a_warning() {
    let f = Fmu::new("clamp");
    f.init(1e-6);
    assert_eq!(f.set_real("tibant.excitation", 1.5), WARNING);
    assert!(
        f.last_message().contains("tibant.excitation") && f.last_message().contains("clamped to 1")
    );
    assert_eq!(f.get_real("tibant.excitation"), 1.0);
    assert_eq!(f.set_real("soleus.excitation", -0.2), WARNING);
    assert_eq!(f.get_real("soleus.excitation"), 0.0);
}

#[test]
fn unknown_references_wrong_types_and_null_arrays() {
    let f = Fmu::new("refs");
    f.init(1e-6);
    let saved = f.get_state();
    let mut x = 0.0;
    let bad = 999_999u32;
    assert_eq!(unsafe { lib().fmi2GetReal(f.c, &bad, 1, &mut x) }, ERROR);
    assert!(f.last_message().contains("unknown value reference 999999"));
    f.restore_after_error(saved);
    let cm = vr("controlMode");
    assert_eq!(unsafe { lib().fmi2GetReal(f.c, &cm, 1, &mut x) }, ERROR);
    assert!(f.last_message().contains("controlMode") && f.last_message().contains("Integer"));
    f.restore_after_error(saved);
    assert_eq!(
        unsafe { lib().fmi2GetReal(f.c, std::ptr::null(), 1, &mut x) },
        ERROR
    );
    f.restore_after_error(saved);
    assert_eq!(
        unsafe { lib().fmi2GetReal(f.c, &cm, 1, std::ptr::null_mut()) },
        ERROR
    );
    f.restore_after_error(saved);
    assert_eq!(
        unsafe { lib().fmi2GetReal(f.c, std::ptr::null(), 0, std::ptr::null_mut()) },
        OK
    );
    let mut s: fmi2String = std::ptr::null();
    assert_eq!(unsafe { lib().fmi2GetString(f.c, &cm, 1, &mut s) }, ERROR);
    f.restore_after_error(saved);
    f.free_state(saved);
    let mut i = 0;
    assert_eq!(unsafe { lib().fmi2GetInteger(f.c, &cm, 1, &mut i) }, OK);
    assert_eq!(i, 1);
}

#[test]
fn enumerations_refuse_values_that_are_not_items() {
    let f = Fmu::new("enum");
    assert_eq!(f.set_int("controlMode", 3), ERROR);
    assert!(f
        .last_message()
        .contains("1 (musculotendon), 2 (fiberLength)"));
    assert_eq!(f.fmi_state(), "error");
    assert_eq!(unsafe { lib().fmi2Reset(f.c) }, OK);
    assert_eq!(f.set_int("controlMode", 2), OK);
}

#[test]
fn bad_step_sizes_and_times_are_refused_and_the_instance_goes_on() {
    let f = case2_instance("steps", CASE2);
    let saved = f.get_state();
    for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert_eq!(f.do_step(0.0, h), ERROR, "h = {h}");
        assert!(f.last_message().contains("communicationStepSize"));
        f.restore_after_error(saved);
    }
    assert_eq!(f.do_step(0.5, 1e-3), ERROR);
    assert!(f.last_message().contains("currentCommunicationPoint"));
    f.restore_after_error(saved);
    assert_eq!(f.do_step(f64::NAN, 1e-3), ERROR);
    f.restore_after_error(saved);
    f.free_state(saved);
    assert_eq!(f.do_step(0.0, 1e-3), OK);
    assert!(f.get_real("ankle.angle") > 0.0);
    let mut t = 0.0;
    assert_eq!(
        unsafe { lib().fmi2GetRealStatus(f.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t) },
        OK
    );
    assert_eq!(t, 1e-3);
}

#[test]
fn meaningless_parameters_are_refused_at_exit_with_their_name_and_value() {
    let cases: [(&str, f64, &str); 9] = [
        (
            "soleus.maxIsometricForce",
            -1.0,
            "soleus.maxIsometricForce = -1",
        ),
        (
            "gasmed.optimalFiberLength",
            0.0,
            "gasmed.optimalFiberLength = 0",
        ),
        (
            "tibant.tendonSlackLength",
            -0.2,
            "tibant.tendonSlackLength = -0.2",
        ),
        ("foot.inertia", 0.0, "foot.inertia = 0"),
        (
            "muscles.forceLengthWidth",
            -0.6,
            "muscles.forceLengthWidth = -0.6",
        ),
        (
            "muscles.activationTimeConstant",
            0.0,
            "muscles.activationTimeConstant = 0",
        ),
        (
            "muscles.activationDeactivationRatio",
            -0.25,
            "muscles.activationDeactivationRatio = -0.25",
        ),
        (
            "gaslat.optimalPennationAngle",
            1.6,
            "gaslat.optimalPennationAngle = 1.6",
        ),
        (
            "soleus.tendonSlackLength",
            0.4,
            "soleus.tendonSlackLength = 0.4",
        ),
    ];
    for (name, value, expect) in cases {
        let f = Fmu::new(&format!("param-{name}"));
        assert_eq!(f.setup(None, 0.0), OK);
        assert_eq!(f.enter(), OK);
        let good = f.get_real(name);
        assert_eq!(f.set_real(name, value), OK);
        let saved = f.get_state();
        assert_eq!(f.exit(), ERROR, "{name}");
        assert!(
            f.last_message().contains(expect),
            "{name}: {}",
            f.last_message()
        );
        // The error state; the state saved in initialization mode brings
        // the instance back there: fix it and go on.
        f.restore_after_error(saved);
        f.free_state(saved);
        assert_eq!(f.set_real(name, good), OK);
        assert_eq!(f.exit(), OK, "{}", f.last_message());
        assert_eq!(f.do_step(0.0, 1e-3), OK);
    }
}

#[test]
fn a_step_the_integrator_cannot_take_is_discarded_and_outputs_stay() {
    let f = case2_instance("discard", CASE2);
    assert_eq!(f.do_step(0.0, 1e-3), OK);
    let outs = output_vrs();
    let before = f.get_reals(&outs);
    // A finite but absurd moment drives the state to infinity.
    assert_eq!(f.set_real("ankle.externalMoment", 1e308), OK);
    assert_eq!(f.do_step(1e-3, 1e-3), DISCARD);
    assert!(
        f.last_message().contains("integrator"),
        "{}",
        f.last_message()
    );
    let after = f.get_reals(&outs);
    assert!(after.iter().all(|x| x.is_finite()));
    assert_eq!(before, after);
    // Discard leaves the slave in stepFailed: no further steps, but reset works.
    assert_eq!(f.do_step(1e-3, 1e-3), ERROR);
    assert_eq!(unsafe { lib().fmi2Reset(f.c) }, OK);
    f.init(1e-6);
    assert_eq!(f.do_step(0.0, 1e-3), OK);
}

#[test]
fn reset_returns_to_the_start_values() {
    let f = Fmu::new("reset");
    assert_eq!(f.set_real("foot.inertia", 0.5), OK);
    assert_eq!(f.set_bool("gasmed.enabled", false), OK);
    f.init(1e-6);
    assert_eq!(f.do_step(0.0, 1e-3), OK);
    assert_eq!(unsafe { lib().fmi2Reset(f.c) }, OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(
        f.get_real("foot.inertia"),
        0.0147663
            + (0.001 + 0.0041 + 1.25 * 0.052 * 0.052 + 0.0001 + 0.2166 * 0.169 * 0.169 - 0.0147663)
    );
    assert_eq!(f.get_real("soleus.excitation"), 0.01);
    let r = vr("gasmed.enabled");
    let mut b = 0;
    assert_eq!(unsafe { lib().fmi2GetBoolean(f.c, &r, 1, &mut b) }, OK);
    assert_eq!(b, 1);
}

#[test]
fn debug_logging_categories_are_honoured() {
    let f = Fmu::new("logging");
    f.init(1e-6);
    let saved = f.get_state();
    let count = || f.messages().len();
    let n0 = count();
    unsafe {
        let cats = [c"logStatusWarning".as_ptr()];
        assert_eq!(lib().fmi2SetDebugLogging(f.c, 0, 1, cats.as_ptr()), OK);
    }
    assert_eq!(f.set_real("soleus.excitation", 2.0), WARNING);
    assert_eq!(
        count(),
        n0,
        "warning logged although logStatusWarning is off"
    );
    unsafe {
        let cats = [c"logStatusWarning".as_ptr()];
        assert_eq!(lib().fmi2SetDebugLogging(f.c, 1, 1, cats.as_ptr()), OK);
        let bad = [c"noSuchCategory".as_ptr()];
        assert_eq!(lib().fmi2SetDebugLogging(f.c, 1, 1, bad.as_ptr()), ERROR);
    }
    f.restore_after_error(saved);
    f.free_state(saved);
    assert_eq!(f.set_real("soleus.excitation", 2.0), WARNING);
    assert!(f.last_message().contains("clamped"));
    // Messages reach printf-style loggers as finished text: no conversion specifiers.
    assert!(f.messages().iter().all(|m| !m.text.contains('%')));
}

#[test]
fn save_restore_and_serialize_are_bit_identical() {
    let f = case2_instance("save", CASE2);
    run_case2(&f, 0.0, 0.1, CASE2);
    let s = f.get_state();
    let a = run_case2(&f, 0.1, 0.2, CASE2);
    assert_eq!(f.set_state(s), OK);
    let b = run_case2(&f, 0.1, 0.2, CASE2);
    let bytes = f.serialize(s);
    f.free_state(s);
    let g = Fmu::new("save-fresh");
    let (st, s2) = g.deserialize(&bytes);
    assert_eq!(st, OK, "{}", g.last_message());
    assert_eq!(g.set_state(s2), OK);
    let c = run_case2(&g, 0.1, 0.2, CASE2);
    g.free_state(s2);
    let bits = |r: &Vec<Vec<f64>>| r.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(a.len(), 100);
    assert_eq!(bits(&a), bits(&b), "restore differs");
    assert_eq!(bits(&a), bits(&c), "deserialized restore differs");
}

#[test]
fn corrupt_serialized_states_are_refused_and_change_nothing() {
    let f = case2_instance("corrupt", CASE2);
    run_case2(&f, 0.0, 0.01, CASE2);
    let s = f.get_state();
    let good = f.serialize(s);
    let angle = f.get_real("ankle.angle");
    let mut bad_magic = good.clone();
    bad_magic[0] ^= 1;
    let mut bad_version = good.clone();
    bad_version[8] ^= 1;
    let mut flipped = good.clone();
    let mid = good.len() / 2;
    flipped[mid] ^= 0x40;
    let truncated = good[..good.len() - 9].to_vec();
    for (what, bytes, expect) in [
        ("magic", bad_magic, "magic"),
        ("version", bad_version, "version"),
        ("payload", flipped, "checksum"),
        ("truncated", truncated, ""),
        ("empty", vec![], ""),
    ] {
        let (st, s2) = f.deserialize(&bytes);
        assert_eq!(st, ERROR, "{what}");
        assert!(s2.is_null());
        assert!(
            f.last_message().contains(expect),
            "{what}: {}",
            f.last_message()
        );
        assert_eq!(f.get_real("ankle.angle"), angle);
        f.restore_after_error(s);
    }
    // A GUID from another build: rewrite it and fix the checksum.
    let mut other = good.clone();
    let at = 16; // magic 8, version 4, GUID length 4
    other[at + 1] = if other[at + 1] == b'0' { b'1' } else { b'0' };
    let n = other.len() - 4;
    let crc = crc32fast::hash(&other[..n]).to_le_bytes();
    other[n..].copy_from_slice(&crc);
    let (st, _) = f.deserialize(&other);
    assert_eq!(st, ERROR);
    assert!(f.last_message().contains("GUID"), "{}", f.last_message());
    f.restore_after_error(s);
    // The instance goes on from where it was.
    assert_eq!(f.do_step(0.01, 1e-3), OK);
    f.free_state(s);
}

#[test]
fn eight_instances_on_eight_threads_equal_sequential_runs() {
    let inputs: Vec<[f64; 4]> = (0..8)
        .map(|k| {
            let x = k as f64 / 7.0;
            [0.02 + 0.5 * x, 0.02, 0.3 * (1.0 - x), 1.0 - 0.6 * x]
        })
        .collect();
    let run = |k: usize, u: [f64; 4]| {
        let f = case2_instance(&format!("thread-{k}"), u);
        run_case2(&f, 0.0, 0.2, u)
    };
    let sequential: Vec<_> = inputs.iter().enumerate().map(|(k, u)| run(k, *u)).collect();
    let parallel: Vec<_> = std::thread::scope(|s| {
        let handles: Vec<_> = inputs
            .iter()
            .enumerate()
            .map(|(k, u)| s.spawn(move || run(k + 100, *u)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for k in 0..8 {
        let a: Vec<u64> = sequential[k]
            .iter()
            .flatten()
            .map(|x| x.to_bits())
            .collect();
        let b: Vec<u64> = parallel[k].iter().flatten().map(|x| x.to_bits()).collect();
        assert_eq!(a, b, "instance {k}");
    }
    // and the runs differ from each other (the inputs mattered)
    assert_ne!(sequential[0].last(), sequential[7].last());
}

#[test]
fn unsupported_functions_answer_error_with_a_message() {
    let f = case2_instance("unsupported", CASE2);
    let r = vr("ankle.moment");
    let order = 2;
    let mut v = 0.0;
    unsafe {
        assert_eq!(
            lib().fmi2GetRealOutputDerivatives(f.c, &r, 1, &order, &mut v),
            ERROR
        );
        assert!(f.last_message().contains("maxOutputDerivativeOrder"));
        assert_eq!(lib().fmi2CancelStep(f.c), ERROR);
        let mut st = 0;
        assert_eq!(
            lib().fmi2GetStatus(f.c, fmi2StatusKind_fmi2DoStepStatus, &mut st),
            ERROR
        );
    }
}
