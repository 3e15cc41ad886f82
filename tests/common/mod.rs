//! A test importer: loads the FMU's shared library through its C ABI (with
//! fmi-sys's libloading bindings) and drives it as an importer would.
//!
//! The library is, in order of preference: `$ANKLE_SO`; the
//! `binaries/linux64/ankle.so` inside `$ANKLE_FMU` (the packed FMU, as
//! scripts/test sets it); the `libankle.so` cargo built next to this test.

#![allow(dead_code)]

use fmi_sys::fmi2::*;
use std::ffi::{c_void, CStr, CString};
use std::path::PathBuf;
use std::sync::{Mutex, OnceLock};

pub const OK: fmi2Status = fmi2Status_fmi2OK;
pub const WARNING: fmi2Status = fmi2Status_fmi2Warning;
pub const DISCARD: fmi2Status = fmi2Status_fmi2Discard;
pub const ERROR: fmi2Status = fmi2Status_fmi2Error;
pub const FATAL: fmi2Status = fmi2Status_fmi2Fatal;

/// One logged message: instance name, status, category, text.
#[derive(Clone, Debug)]
pub struct Message {
    pub instance: String,
    pub level: log::Level,
    pub text: String,
}

struct Capture;
static MESSAGES: Mutex<Vec<Message>> = Mutex::new(Vec::new());

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        if r.module_path() == Some("logger") {
            MESSAGES.lock().unwrap().push(Message {
                instance: r.target().to_string(),
                level: r.level(),
                text: r.args().to_string(),
            });
        }
    }
    fn flush(&self) {}
}

static LOGGER: Capture = Capture;

fn install_logger() {
    static ONCE: OnceLock<()> = OnceLock::new();
    ONCE.get_or_init(|| {
        log::set_logger(&LOGGER).expect("logger");
        log::set_max_level(log::LevelFilter::Trace);
    });
}

/// Every message logged so far, by any instance.
pub fn all_messages() -> Vec<Message> {
    MESSAGES.lock().unwrap().clone()
}

/// The messages logged so far by instance `name`.
pub fn messages(name: &str) -> Vec<Message> {
    MESSAGES
        .lock()
        .unwrap()
        .iter()
        .filter(|m| m.instance == name)
        .cloned()
        .collect()
}

/// Path of the shared library under test.
pub fn library_path() -> PathBuf {
    static PATH: OnceLock<PathBuf> = OnceLock::new();
    PATH.get_or_init(|| {
        if let Ok(p) = std::env::var("ANKLE_SO") {
            return PathBuf::from(p);
        }
        if let Ok(fmu) = std::env::var("ANKLE_FMU") {
            let file = std::fs::File::open(&fmu).unwrap_or_else(|e| panic!("{fmu}: {e}"));
            let mut zip = zip::ZipArchive::new(file).expect("FMU is a zip");
            let mut so = zip
                .by_name("binaries/linux64/ankle.so")
                .expect("ankle.so in FMU");
            let dir = std::env::temp_dir().join(format!("ankle-capi-{}", std::process::id()));
            std::fs::create_dir_all(&dir).unwrap();
            let path = dir.join("ankle.so");
            let mut out = std::fs::File::create(&path).unwrap();
            std::io::copy(&mut so, &mut out).unwrap();
            return path;
        }
        // tests run from target/<profile>/deps/
        let exe = std::env::current_exe().unwrap();
        let dir = exe.parent().unwrap().parent().unwrap();
        // `cargo test` does not rebuild the cdylib: refuse one older than
        // the sources it is built from.
        let p = dir.join("libankle.so");
        let lib_time = std::fs::metadata(&p)
            .and_then(|m| m.modified())
            .unwrap_or_else(|_| {
                panic!(
                    "{} not built: run `cargo build --lib` first, or set ANKLE_FMU",
                    p.display()
                )
            });
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        assert!(
            lib_time >= newest_source(root),
            "{} is older than the sources: run `cargo build --lib` first, or set ANKLE_FMU",
            p.display()
        );
        p
    })
    .clone()
}

/// The newest modification time of the library's sources.
fn newest_source(root: &std::path::Path) -> std::time::SystemTime {
    fn walk(dir: &std::path::Path, newest: &mut std::time::SystemTime) {
        for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
            let path = e.path();
            if path.is_dir() {
                walk(&path, newest);
            } else if let Ok(t) = e.metadata().and_then(|m| m.modified()) {
                *newest = (*newest).max(t);
            }
        }
    }
    let mut newest = std::time::SystemTime::UNIX_EPOCH;
    walk(&root.join("src"), &mut newest);
    for f in ["modelDescription.xml", "build.rs", "Cargo.toml"] {
        if let Ok(t) = std::fs::metadata(root.join(f)).and_then(|m| m.modified()) {
            newest = newest.max(t);
        }
    }
    newest
}

/// The library's functions, loaded once per test process.
pub fn lib() -> &'static Fmi2Binding {
    static LIB: OnceLock<Fmi2Binding> = OnceLock::new();
    LIB.get_or_init(|| {
        install_logger();
        // SAFETY: loading the FMU's library, whose initializers are Rust's.
        let path = library_path();
        let lib = unsafe { Fmi2Binding::new(&path) }.expect("load ankle.so");
        // A copy extracted from $ANKLE_FMU stays mapped; its folder can go.
        if std::env::var_os("ANKLE_SO").is_none() && std::env::var_os("ANKLE_FMU").is_some() {
            let _ = std::fs::remove_dir_all(path.parent().unwrap());
        }
        lib
    })
}

/// The GUID of the root modelDescription.xml (which fmu-pack copies).
pub fn guid() -> String {
    ankle::variables::GUID.to_string()
}

pub fn vr(name: &str) -> u32 {
    ankle::variables::by_name(name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .vr
}

pub fn callbacks() -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: Some(callback_logger_handler_fn()),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    }
}

/// fmi-sys's C logger, which formats like printf and forwards to `log`.
fn callback_logger_handler_fn() -> unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
) {
    fmi_sys::fmi2::logger::callback_logger_handler
}

/// An instance of the FMU under test. Frees itself on drop.
pub struct Fmu {
    pub c: fmi2Component,
    pub name: String,
    _cb: Box<fmi2CallbackFunctions>,
}

// The component is used by one thread at a time (FMI 2.0).
unsafe impl Send for Fmu {}

impl Fmu {
    /// Instantiates with the right GUID; panics if that fails.
    pub fn new(name: &str) -> Fmu {
        Fmu::try_new(name, &guid(), fmi2Type_fmi2CoSimulation, true).expect("instantiate")
    }

    pub fn try_new(name: &str, guid: &str, ty: fmi2Type, logging: bool) -> Option<Fmu> {
        let cb = Box::new(callbacks());
        let n = CString::new(name).unwrap();
        let g = CString::new(guid).unwrap();
        let c = unsafe {
            lib().fmi2Instantiate(
                n.as_ptr(),
                ty,
                g.as_ptr(),
                c"file:///tmp".as_ptr(),
                &*cb,
                0,
                logging as i32,
            )
        };
        (!c.is_null()).then(|| Fmu {
            c,
            name: name.to_string(),
            _cb: cb,
        })
    }

    pub fn messages(&self) -> Vec<Message> {
        messages(&self.name)
    }

    pub fn last_message(&self) -> String {
        self.messages()
            .last()
            .map(|m| m.text.clone())
            .unwrap_or_default()
    }

    /// The instance's FMI state, as a refused call names it: fmi2CancelStep
    /// is allowed in no state of this FMU, so it changes nothing and its
    /// message names the state.
    pub fn fmi_state(&self) -> String {
        assert_eq!(unsafe { lib().fmi2CancelStep(self.c) }, ERROR);
        let msg = self.last_message();
        let (_, state) = msg
            .split_once("not allowed in state ")
            .unwrap_or_else(|| panic!("no state in {msg:?}"));
        state.to_string()
    }

    /// Asserts that the last call put the instance into the error state (a
    /// call answered fmi2Error) and restores `saved` (FMI 2.0: after
    /// fmi2Error only fmi2SetFMUstate or fmi2Reset continue).
    pub fn restore_after_error(&self, saved: fmi2FMUstate) {
        assert_eq!(self.fmi_state(), "error");
        assert_eq!(self.set_state(saved), OK, "{}", self.last_message());
    }

    pub fn setup(&self, tol: Option<f64>, t0: f64) -> fmi2Status {
        unsafe {
            lib().fmi2SetupExperiment(self.c, tol.is_some() as i32, tol.unwrap_or(0.0), t0, 0, 0.0)
        }
    }

    pub fn enter(&self) -> fmi2Status {
        unsafe { lib().fmi2EnterInitializationMode(self.c) }
    }

    pub fn exit(&self) -> fmi2Status {
        unsafe { lib().fmi2ExitInitializationMode(self.c) }
    }

    /// setup (tolerance), enter, exit: OK expected.
    pub fn init(&self, tol: f64) {
        assert_eq!(self.setup(Some(tol), 0.0), OK);
        assert_eq!(self.enter(), OK);
        assert!(self.exit() <= WARNING, "exit: {}", self.last_message());
    }

    pub fn set_real(&self, name: &str, v: f64) -> fmi2Status {
        let r = vr(name);
        unsafe { lib().fmi2SetReal(self.c, &r, 1, &v) }
    }

    pub fn set_int(&self, name: &str, v: i32) -> fmi2Status {
        let r = vr(name);
        unsafe { lib().fmi2SetInteger(self.c, &r, 1, &v) }
    }

    pub fn set_bool(&self, name: &str, v: bool) -> fmi2Status {
        let r = vr(name);
        let b = v as i32;
        unsafe { lib().fmi2SetBoolean(self.c, &r, 1, &b) }
    }

    pub fn get_real_status(&self, name: &str) -> (fmi2Status, f64) {
        let r = vr(name);
        let mut v = f64::NAN;
        let s = unsafe { lib().fmi2GetReal(self.c, &r, 1, &mut v) };
        (s, v)
    }

    pub fn get_real(&self, name: &str) -> f64 {
        let (s, v) = self.get_real_status(name);
        assert_eq!(s, OK, "get {name}: {}", self.last_message());
        v
    }

    pub fn get_reals(&self, vrs: &[u32]) -> Vec<f64> {
        let mut v = vec![f64::NAN; vrs.len()];
        let s = unsafe { lib().fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        assert_eq!(s, OK, "{}", self.last_message());
        v
    }

    pub fn setup_stop(&self, tol: Option<f64>, t0: f64, stop: Option<f64>) -> fmi2Status {
        unsafe {
            lib().fmi2SetupExperiment(
                self.c,
                tol.is_some() as i32,
                tol.unwrap_or(0.0),
                t0,
                stop.is_some() as i32,
                stop.unwrap_or(0.0),
            )
        }
    }

    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { lib().fmi2DoStep(self.c, t, h, 1) }
    }

    pub fn get_state(&self) -> fmi2FMUstate {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(unsafe { lib().fmi2GetFMUstate(self.c, &mut s) }, OK);
        s
    }

    pub fn set_state(&self, s: fmi2FMUstate) -> fmi2Status {
        unsafe { lib().fmi2SetFMUstate(self.c, s) }
    }

    pub fn free_state(&self, mut s: fmi2FMUstate) {
        assert_eq!(unsafe { lib().fmi2FreeFMUstate(self.c, &mut s) }, OK);
        assert!(s.is_null());
    }

    pub fn serialize(&self, s: fmi2FMUstate) -> Vec<u8> {
        let mut n = 0usize;
        assert_eq!(
            unsafe { lib().fmi2SerializedFMUstateSize(self.c, s, &mut n) },
            OK
        );
        let mut buf = vec![0u8; n];
        let st =
            unsafe { lib().fmi2SerializeFMUstate(self.c, s, buf.as_mut_ptr() as *mut fmi2Byte, n) };
        assert_eq!(st, OK);
        buf
    }

    pub fn deserialize(&self, bytes: &[u8]) -> (fmi2Status, fmi2FMUstate) {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        let st = unsafe {
            lib().fmi2DeSerializeFMUstate(
                self.c,
                bytes.as_ptr() as *const fmi2Byte,
                bytes.len(),
                &mut s,
            )
        };
        (st, s)
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { lib().fmi2FreeInstance(self.c) };
        // Forget this instance's messages, so long randomized runs do not
        // scan an ever-growing log.
        MESSAGES.lock().unwrap().retain(|m| m.instance != self.name);
    }
}

/// Value references of every output, in table order.
pub fn output_vrs() -> Vec<u32> {
    ankle::variables::VARIABLES
        .iter()
        .filter(|v| v.causality == ankle::variables::Causality::Output)
        .map(|v| v.vr)
        .collect()
}

/// Case 2 (MODEL.md 11) from `t0` to `t1` at 1 ms steps on an initialized
/// instance currently at `t0`; returns every output at every step.
pub fn run_case2(f: &Fmu, t0: f64, t1: f64, u: [f64; 4]) -> Vec<Vec<f64>> {
    let outs = output_vrs();
    let names = ["soleus", "gasmed", "gaslat", "tibant"];
    let n = ((t1 - t0) / 1e-3).round() as usize;
    let mut rows = Vec::new();
    for k in 0..n {
        let t = t0 + k as f64 * 1e-3;
        for (m, x) in names.iter().zip(u) {
            assert_eq!(f.set_real(&format!("{m}.excitation"), x), OK);
        }
        let st = f.do_step(t, 1e-3);
        assert!(st == OK || st == WARNING, "{}", f.last_message());
        rows.push(f.get_reals(&outs));
    }
    rows
}

/// A fresh instance, initialized for case 2's excitations.
pub fn case2_instance(name: &str, u: [f64; 4]) -> Fmu {
    let f = Fmu::new(name);
    assert_eq!(f.setup(Some(1e-6), 0.0), OK);
    assert_eq!(f.enter(), OK);
    for (m, x) in ["soleus", "gasmed", "gaslat", "tibant"].iter().zip(u) {
        assert_eq!(f.set_real(&format!("{m}.excitation"), x), OK);
    }
    assert_eq!(f.exit(), OK, "{}", f.last_message());
    f
}

pub fn cstr(p: *const std::ffi::c_char) -> String {
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

pub fn null() -> *mut c_void {
    std::ptr::null_mut()
}
