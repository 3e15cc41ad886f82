//! The FMI 2.0 C API: a thin layer over a model ([`FmuModel`],
//! [`crate::fmu::interface::CoSimulation`],
//! [`crate::fmu::interface::ModelExchange`]).
//!
//! One instance type ([`Instance`]), one state table ([`state::allowed`])
//! and one variable access path (`get_values`, `set_values`) serve both
//! interfaces: this module holds the functions common to both and
//! Co-Simulation's; [`me`] holds Model Exchange's. An FMI 3.0 layer would be
//! a sibling module `fmi3` calling the same model traits, with its own
//! entry points and state table entries; the instance, the logger and the
//! snapshot code would move to a shared parent instead of being copied.
//!
//! Every exported function does the same few things, in the style of the
//! FMI Reference FMUs: check the instance pointer, check the call against
//! the state table ([`state::allowed`]), check the arguments, call the
//! model, and translate the result into an `fmi2Status` with a message
//! through the importer's logger. A panic never crosses the boundary: it is
//! caught, logged, and answered with `fmi2Fatal`.
//!
//! Each exported function is checked at compile time against the header's
//! `fmi2...TYPE` (see the `const _` items at the end).

pub mod cosim;
pub mod instance;
pub mod logger;
pub mod me;
pub mod snapshot;
pub mod state;

use crate::fmu::access::Value;
use crate::fmu::AnkleFmu;
use crate::variables::{Causality, VarInfo, VarType, Variability};
pub use cosim::*;
use fmi_sys::fmi2::*;
pub use me::*;

use crate::fmu::interface::FmuModel;
use instance::{Instance, Interface};
use logger::{Category, Logger};
use snapshot::Snapshot;
use state::State;
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// The model behind the exported functions.
type Model = AnkleFmu;

const OK: fmi2Status = fmi2Status_fmi2OK;
const WARNING: fmi2Status = fmi2Status_fmi2Warning;
const DISCARD: fmi2Status = fmi2Status_fmi2Discard;
const ERROR: fmi2Status = fmi2Status_fmi2Error;
const FATAL: fmi2Status = fmi2Status_fmi2Fatal;

/// Runs `f` on the instance behind `c` if `function` is allowed in its
/// state, catching panics. When `f` answers `fmi2Error` the instance enters
/// the error state (FMI 2.0 section 2.1.3: after fmi2Error "the simulation
/// cannot be continued with this FMU instance" until fmi2SetFMUstate or
/// fmi2Reset); `f` has changed nothing else. A call refused because it is
/// not allowed in the current state is not run at all and leaves the state
/// as it was (as the Reference FMUs do).
fn with_instance<M: FmuModel>(
    c: fmi2Component,
    function: &str,
    f: impl FnOnce(&mut Instance<M>) -> fmi2Status,
) -> fmi2Status {
    run_on_instance(c, function, true, f)
}

/// [`with_instance`], with `error_state` choosing whether an `fmi2Error`
/// from `f` enters the error state.
fn run_on_instance<M: FmuModel>(
    c: fmi2Component,
    function: &str,
    error_state: bool,
    f: impl FnOnce(&mut Instance<M>) -> fmi2Status,
) -> fmi2Status {
    if c.is_null() {
        return ERROR;
    }
    let ptr = c as *mut Instance<M>;
    // SAFETY: a non-null fmi2Component is one this library handed out in
    // fmi2Instantiate and that has not been freed (FMI 2.0 calling rules).
    let inst = unsafe { &mut *ptr };
    if !inst.check_state(function) {
        return ERROR;
    }
    match catch_unwind(AssertUnwindSafe(|| f(inst))) {
        Ok(ERROR) => {
            if error_state {
                // SAFETY: as above; the closure holding the borrow has ended.
                unsafe { &mut *ptr }.state = State::Error;
            }
            ERROR
        }
        Ok(status) => status,
        Err(payload) => {
            // SAFETY: as above; the closure holding the borrow has ended.
            let inst = unsafe { &mut *ptr };
            inst.state = State::Fatal;
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".into());
            inst.log(
                Category::Fatal,
                &format!(
                    "{function}: internal error (panic: {what}); the instance can only be freed"
                ),
            );
            FATAL
        }
    }
}

/// The C string at `p`, or None for a null pointer or invalid UTF-8.
fn c_str<'a>(p: *const c_char) -> Option<&'a str> {
    c_string(p).ok()
}

/// Why a C string argument could not be read.
#[derive(Clone, Copy, Debug, PartialEq)]
enum BadString {
    Null,
    NotUtf8,
}

/// The C string at `p`, or why it cannot be read: the two causes get
/// different messages.
fn c_string<'a>(p: *const c_char) -> Result<&'a str, BadString> {
    if p.is_null() {
        return Err(BadString::Null);
    }
    // SAFETY: the importer passes NUL-terminated strings (FMI 2.0).
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .map_err(|_| BadString::NotUtf8)
}

/// The C string at `p` for a message: lossy, so invalid UTF-8 still shows.
fn c_str_lossy(p: *const c_char) -> String {
    if p.is_null() {
        return "(null)".into();
    }
    // SAFETY: as in `c_string`.
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

/// `n` elements at `p`, or None for a null pointer with n > 0.
fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the importer guarantees `n` valid elements at `p`.
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: as in `slice`, and the importer does not alias the buffer.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

fn type_name(t: VarType) -> &'static str {
    match t {
        VarType::Real => "Real",
        VarType::Integer => "Integer",
        VarType::Boolean => "Boolean",
        VarType::String => "String",
    }
}

/// Looks up `vr` and checks that it is of type `ty`.
#[inline]
fn variable<M: FmuModel>(
    inst: &Instance<M>,
    function: &str,
    vr: u32,
    ty: VarType,
) -> Option<&'static VarInfo> {
    match M::variable(vr) {
        Some(v) if v.ty == ty => Some(v),
        found => {
            refuse_variable(inst, function, vr, ty, found);
            None
        }
    }
}

/// The message for [`variable`]'s refusals, kept out of its inlined fast path.
#[cold]
#[inline(never)]
fn refuse_variable<M: FmuModel>(
    inst: &Instance<M>,
    function: &str,
    vr: u32,
    ty: VarType,
    found: Option<&'static VarInfo>,
) {
    match found {
        None => inst.error(function, &format!("unknown value reference {vr}")),
        Some(v) => inst.error(
            function,
            &format!(
                "{} (value reference {vr}) is a {}, not a {}",
                v.name,
                type_name(v.ty),
                type_name(ty)
            ),
        ),
    }
}

// `convert` is a generic closure, not a function pointer, so that the
// per-value path inlines into one loop (fmi2GetReal of every output after
// every step is a fifth of an importer's cost otherwise).
#[allow(clippy::too_many_arguments)]
fn get_values<M: FmuModel, T>(
    c: fmi2Component,
    function: &str,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T,
    ty: VarType,
    convert: impl Fn(Value) -> Option<T>,
) -> fmi2Status {
    with_instance::<M>(c, function, |inst| {
        let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(value, nvr)) else {
            inst.error(function, "null vr or value array with nvr > 0");
            return ERROR;
        };
        for (k, &r) in vrs.iter().enumerate() {
            let Some(var) = variable(inst, function, r, ty) else {
                return ERROR;
            };
            match inst.model.get(var).map(&convert) {
                Ok(Some(x)) => out[k] = x,
                Ok(None) => {
                    inst.error(function, &format!("{}: value of unexpected type", var.name));
                    return ERROR;
                }
                Err(msg) => {
                    inst.error(function, &format!("{}: {msg}", var.name));
                    return ERROR;
                }
            }
        }
        OK
    })
}

/// Whether `var` may be set in `state` (FMI 2.0 section 2.2.7): fixed
/// parameters before initialization ends, inputs whenever fmi2SetXXX is
/// allowed, outputs and calculated parameters never.
fn settable(var: &VarInfo, state: State) -> Result<(), String> {
    match (var.causality, var.variability) {
        (Causality::Input, _) => Ok(()),
        (Causality::Parameter, Variability::Fixed) => {
            if matches!(state, State::Instantiated | State::InitializationMode) {
                Ok(())
            } else {
                Err(format!(
                    "{} is a fixed parameter: it can be set only before fmi2ExitInitializationMode (state is {})",
                    var.name,
                    state.name()
                ))
            }
        }
        (Causality::Parameter, _) => Ok(()),
        (Causality::Output, _) => Err(format!("{} is an output and cannot be set", var.name)),
        (Causality::CalculatedParameter, _) => Err(format!(
            "{} is a calculated parameter and cannot be set",
            var.name
        )),
        _ => Err(format!("{} cannot be set", var.name)),
    }
}

fn set_values<M: FmuModel, T: Copy>(
    c: fmi2Component,
    function: &str,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T,
    ty: VarType,
    convert: fn(T) -> Value,
) -> fmi2Status {
    with_instance::<M>(c, function, |inst| {
        let (Some(vrs), Some(vals)) = (slice(vr, nvr), slice(value, nvr)) else {
            inst.error(function, "null vr or value array with nvr > 0");
            return ERROR;
        };
        // Check everything first, so a refused call changes nothing.
        for (&r, &x) in vrs.iter().zip(vals) {
            let Some(var) = variable(inst, function, r, ty) else {
                return ERROR;
            };
            if let Err(msg) = settable(var, inst.state) {
                inst.error(function, &msg);
                return ERROR;
            }
            match convert(x) {
                Value::Real(v) if !v.is_finite() => {
                    inst.error(
                        function,
                        &format!("{} = {v} is not finite; refused", var.name),
                    );
                    return ERROR;
                }
                Value::Integer(i) if !var.is_enumeration_item(i) => {
                    inst.error(
                        function,
                        &format!(
                            "{} = {i} is not one of {}",
                            var.name,
                            var.enumeration_items()
                        ),
                    );
                    return ERROR;
                }
                _ => {}
            }
        }
        let mut status = OK;
        inst.model.begin_set();
        for (&r, &x) in vrs.iter().zip(vals) {
            let Some(var) = M::variable(r) else {
                return ERROR; // looked up above; cannot happen
            };
            match inst.model.set(var, convert(x)) {
                Ok(None) => {}
                Ok(Some(w)) => {
                    inst.log(Category::Warning, &format!("{function}: {w}"));
                    status = WARNING;
                }
                Err(msg) => {
                    inst.error(function, &format!("{}: {msg}", var.name));
                    return ERROR;
                }
            }
        }
        if let Err(msg) = inst.model.end_set() {
            inst.error(function, &msg);
            return ERROR;
        }
        status
    })
}

/// Answers a function the FMU does not provide (its capability flag is
/// false): fmi2Error with a message; like a call in the wrong state, nothing
/// was done, so the instance keeps its state.
fn refuse<M: FmuModel>(c: fmi2Component, function: &str, why: &str) -> fmi2Status {
    run_on_instance::<M>(c, function, false, |inst| {
        inst.error(function, why);
        ERROR
    })
}

// ---------------------------------------------------------------------------
// Exported functions
// ---------------------------------------------------------------------------

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// # Safety
///
/// The arguments are as FMI 2.0 defines them: `functions` is null or points
/// to a valid `fmi2CallbackFunctions`, the strings are null or
/// NUL-terminated.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    _fmu_resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let result = catch_unwind(|| {
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        // SAFETY: non-null and pointing at the importer's callback struct,
        // which is copied here and not kept.
        let cb = unsafe { std::ptr::read(functions) };
        let name = c_string(instance_name);
        // An invalid name is still shown as the importer gave it (lossily).
        let shown = match name {
            Ok(n) => n.to_string(),
            Err(BadString::NotUtf8) => c_str_lossy(instance_name),
            Err(BadString::Null) => String::new(),
        };
        let logger = Logger::new(cb.logger, cb.componentEnvironment, &shown, logging_on != 0);
        let fail = |msg: &str| {
            logger.log(Category::Error, &format!("fmi2Instantiate: {msg}"));
            std::ptr::null_mut()
        };
        match name {
            Ok("") => return fail("instanceName is empty; it must be a non-empty string"),
            Err(BadString::Null) => return fail("instanceName is null"),
            Err(BadString::NotUtf8) => {
                return fail(&format!(
                    "instanceName \"{}\" is not valid UTF-8",
                    c_str_lossy(instance_name)
                ))
            }
            Ok(_) => {}
        }
        #[allow(non_upper_case_globals)]
        let interface = match fmu_type {
            fmi2Type_fmi2CoSimulation => Interface::CoSimulation,
            fmi2Type_fmi2ModelExchange => Interface::ModelExchange,
            t => {
                return fail(&format!(
                    "fmuType = {t} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"
                ))
            }
        };
        match c_string(fmu_guid) {
            Ok(g) if g == Model::GUID => {}
            Ok(_) | Err(BadString::NotUtf8) => {
                return fail(&format!(
                    "GUID {} does not match this binary's {}; the modelDescription.xml belongs to another build",
                    c_str_lossy(fmu_guid),
                    Model::GUID
                ))
            }
            Err(BadString::Null) => return fail("fmuGUID is null"),
        }
        let inst: Box<Instance<Model>> = Box::new(Instance::new(logger, interface));
        Box::into_raw(inst) as fmi2Component
    });
    result.unwrap_or(std::ptr::null_mut())
}

#[no_mangle]
pub extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(|| {
        // SAFETY: handed out by fmi2Instantiate and not freed before.
        drop(unsafe { Box::from_raw(c as *mut Instance<Model>) });
    });
}

#[no_mangle]
pub extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n_categories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    with_instance::<Model>(c, "fmi2SetDebugLogging", |inst| {
        let on = logging_on != 0;
        let Some(cats) = slice(categories, n_categories) else {
            inst.error(
                "fmi2SetDebugLogging",
                "null categories with nCategories > 0",
            );
            return ERROR;
        };
        if cats.is_empty() {
            inst.logger.set_all(on);
            return OK;
        }
        let mut parsed = Vec::with_capacity(cats.len());
        for &p in cats {
            let name = c_str_lossy(p);
            match c_str(p).and_then(|n| Category::from_name(n.as_bytes())) {
                Some(cat) => parsed.push(cat),
                None => {
                    inst.error(
                        "fmi2SetDebugLogging",
                        &format!("unknown log category \"{name}\" (known: logStatusWarning, logStatusError, logStatusFatal, logAll)"),
                    );
                    return ERROR;
                }
            }
        }
        for cat in parsed {
            inst.logger.set(cat, on);
        }
        OK
    })
}

#[no_mangle]
pub extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetupExperiment";
    with_instance::<Model>(c, F, |inst| {
        if tolerance_defined != 0 && !(tolerance.is_finite() && tolerance > 0.0) {
            inst.error(
                F,
                &format!("tolerance = {tolerance} must be finite and > 0"),
            );
            return ERROR;
        }
        if !start_time.is_finite() {
            inst.error(F, &format!("startTime = {start_time} must be finite"));
            return ERROR;
        }
        if stop_time_defined != 0 && !(stop_time.is_finite() && stop_time >= start_time) {
            inst.error(
                F,
                &format!("stopTime = {stop_time} must be finite and >= startTime = {start_time}"),
            );
            return ERROR;
        }
        let tolerance = (tolerance_defined != 0).then_some(tolerance);
        let mut status = OK;
        if let Some(w) = inst.model.setup_experiment(tolerance, start_time) {
            inst.log(Category::Warning, &format!("{F}: {w}"));
            status = WARNING;
        }
        inst.last_successful_time = start_time;
        inst.stop_time = (stop_time_defined != 0).then_some(stop_time);
        status
    })
}

#[no_mangle]
pub extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    with_instance::<Model>(c, "fmi2EnterInitializationMode", |inst| {
        inst.model.enter_initialization();
        inst.state = State::InitializationMode;
        OK
    })
}

#[no_mangle]
pub extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    with_instance::<Model>(c, "fmi2ExitInitializationMode", |inst| {
        let logger = inst.logger.clone();
        let mut warned = false;
        let mut log = |cat: Category, msg: String| {
            warned |= cat == Category::Warning;
            logger.log(cat, &format!("fmi2ExitInitializationMode: {msg}"));
        };
        match inst.model.exit_initialization(&mut log) {
            Ok(()) => {
                inst.state = inst.interface.initialized_state();
                inst.last_successful_time = inst.model.time();
                if warned {
                    WARNING
                } else {
                    OK
                }
            }
            Err(msg) => {
                inst.error("fmi2ExitInitializationMode", &msg);
                ERROR
            }
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    with_instance::<Model>(c, "fmi2Terminate", |inst| {
        inst.state = State::Terminated;
        OK
    })
}

#[no_mangle]
pub extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    with_instance::<Model>(c, "fmi2Reset", |inst| {
        inst.model = Model::instantiate();
        inst.state = State::Instantiated;
        inst.last_successful_time = inst.model.time();
        inst.stop_time = None;
        OK
    })
}

#[no_mangle]
pub extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    get_values::<Model, f64>(
        c,
        "fmi2GetReal",
        vr,
        nvr,
        value,
        VarType::Real,
        |v| match v {
            Value::Real(x) => Some(x),
            _ => None,
        },
    )
}

#[no_mangle]
pub extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    get_values::<Model, fmi2Integer>(c, "fmi2GetInteger", vr, nvr, value, VarType::Integer, |v| {
        match v {
            Value::Integer(x) => Some(x),
            _ => None,
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    get_values::<Model, fmi2Boolean>(c, "fmi2GetBoolean", vr, nvr, value, VarType::Boolean, |v| {
        match v {
            Value::Boolean(b) => Some(b as fmi2Boolean),
            _ => None,
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    // The model has no String variables: any value reference is refused.
    get_values::<Model, fmi2String>(c, "fmi2GetString", vr, nvr, value, VarType::String, |_| {
        None
    })
}

#[no_mangle]
pub extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    set_values::<Model, f64>(c, "fmi2SetReal", vr, nvr, value, VarType::Real, Value::Real)
}

#[no_mangle]
pub extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    set_values::<Model, fmi2Integer>(
        c,
        "fmi2SetInteger",
        vr,
        nvr,
        value,
        VarType::Integer,
        Value::Integer,
    )
}

#[no_mangle]
pub extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    set_values::<Model, fmi2Boolean>(c, "fmi2SetBoolean", vr, nvr, value, VarType::Boolean, |b| {
        Value::Boolean(b != 0)
    })
}

#[no_mangle]
pub extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    set_values::<Model, fmi2String>(c, "fmi2SetString", vr, nvr, value, VarType::String, |_| {
        Value::Boolean(false)
    })
}

/// The snapshot behind an `fmi2FMUstate`, if it is one of ours.
fn snapshot<'a, M>(s: fmi2FMUstate) -> Option<&'a mut Snapshot<M>> {
    if s.is_null() {
        return None;
    }
    // SAFETY: a non-null fmi2FMUstate given to this FMU must be one it handed
    // out (FMI 2.0); the tag check refuses stale or foreign ones it can see.
    let snap = unsafe { &mut *(s as *mut Snapshot<M>) };
    snap.is_valid().then_some(snap)
}

/// Stores `snap` at `*out`: into the existing snapshot if `*out` already
/// holds one (FMI 2.0 lets the importer reuse it), else in a new allocation.
fn store_snapshot<M>(out: &mut fmi2FMUstate, snap: Snapshot<M>) {
    match snapshot::<M>(*out) {
        Some(existing) => *existing = snap,
        None => *out = Box::into_raw(Box::new(snap)) as fmi2FMUstate,
    }
}

#[no_mangle]
pub extern "C" fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    with_instance::<Model>(c, "fmi2GetFMUstate", |inst| {
        let Some(out) = slice_mut(state, 1) else {
            inst.error("fmi2GetFMUstate", "FMUstate is null");
            return ERROR;
        };
        let snap = Snapshot::new(
            inst.model.clone(),
            inst.state,
            inst.last_successful_time,
            inst.stop_time,
        );
        store_snapshot(&mut out[0], snap);
        OK
    })
}

#[no_mangle]
pub extern "C" fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    with_instance::<Model>(c, "fmi2SetFMUstate", |inst| {
        let Some(snap) = snapshot::<Model>(state) else {
            inst.error(
                "fmi2SetFMUstate",
                "FMUstate is null or not a state of this FMU",
            );
            return ERROR;
        };
        if !inst.interface.has(snap.state) {
            inst.error(
                "fmi2SetFMUstate",
                &format!(
                    "the state was saved in {} by an instance of the other interface; refused",
                    snap.state.name()
                ),
            );
            return ERROR;
        }
        inst.model = snap.model.clone();
        inst.state = snap.state;
        inst.last_successful_time = snap.last_successful_time;
        inst.stop_time = snap.stop_time;
        OK
    })
}

#[no_mangle]
pub extern "C" fn fmi2FreeFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    with_instance::<Model>(c, "fmi2FreeFMUstate", |inst| {
        let Some(s) = slice_mut(state, 1) else {
            inst.error("fmi2FreeFMUstate", "FMUstate is null");
            return ERROR;
        };
        if s[0].is_null() {
            return OK;
        }
        let Some(snap) = snapshot::<Model>(s[0]) else {
            inst.error("fmi2FreeFMUstate", "FMUstate is not a state of this FMU");
            return ERROR;
        };
        snap.invalidate();
        // SAFETY: allocated by store_snapshot as a Box<Snapshot<Model>>.
        drop(unsafe { Box::from_raw(s[0] as *mut Snapshot<Model>) });
        s[0] = std::ptr::null_mut();
        OK
    })
}

#[no_mangle]
pub extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    with_instance::<Model>(c, "fmi2SerializedFMUstateSize", |inst| {
        let (Some(snap), Some(out)) = (snapshot::<Model>(state), slice_mut(size, 1)) else {
            inst.error(
                "fmi2SerializedFMUstateSize",
                "FMUstate or size is null, or not a state of this FMU",
            );
            return ERROR;
        };
        match snap.serialize() {
            Ok(bytes) => {
                out[0] = bytes.len();
                OK
            }
            Err(msg) => {
                inst.error("fmi2SerializedFMUstateSize", &msg);
                ERROR
            }
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    with_instance::<Model>(c, "fmi2SerializeFMUstate", |inst| {
        let (Some(snap), Some(out)) = (snapshot::<Model>(state), slice_mut(bytes, size)) else {
            inst.error(
                "fmi2SerializeFMUstate",
                "FMUstate or serializedState is null, or not a state of this FMU",
            );
            return ERROR;
        };
        match snap.serialize() {
            Ok(data) if data.len() == size => {
                for (o, b) in out.iter_mut().zip(&data) {
                    *o = *b as fmi2Byte;
                }
                OK
            }
            Ok(data) => {
                inst.error(
                    "fmi2SerializeFMUstate",
                    &format!(
                        "size = {size}, but the state needs {} bytes (fmi2SerializedFMUstateSize)",
                        data.len()
                    ),
                );
                ERROR
            }
            Err(msg) => {
                inst.error("fmi2SerializeFMUstate", &msg);
                ERROR
            }
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    with_instance::<Model>(c, "fmi2DeSerializeFMUstate", |inst| {
        let (Some(data), Some(out)) = (slice(bytes as *const u8, size), slice_mut(state, 1)) else {
            inst.error(
                "fmi2DeSerializeFMUstate",
                "serializedState or FMUstate is null",
            );
            return ERROR;
        };
        match Snapshot::<Model>::deserialize(data) {
            Ok(snap) => {
                store_snapshot(&mut out[0], snap);
                OK
            }
            Err(msg) => {
                inst.error("fmi2DeSerializeFMUstate", &format!("{msg}; refused"));
                ERROR
            }
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    v_unknown: *const fmi2ValueReference,
    n_unknown: usize,
    v_known: *const fmi2ValueReference,
    n_known: usize,
    dv_known: *const fmi2Real,
    dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetDirectionalDerivative";
    with_instance::<Model>(c, F, |inst| {
        let (Some(unknowns), Some(knowns), Some(dk), Some(du)) = (
            slice(v_unknown, n_unknown),
            slice(v_known, n_known),
            slice(dv_known, n_known),
            slice_mut(dv_unknown, n_unknown),
        ) else {
            inst.error(F, "null array with a size > 0");
            return ERROR;
        };
        if let Some(x) = dk.iter().find(|x| !x.is_finite()) {
            inst.error(F, &format!("dvKnown holds {x}, not finite; refused"));
            return ERROR;
        }
        match inst.model.directional_derivative(unknowns, knowns, dk, du) {
            Ok(()) => OK,
            Err(msg) => {
                inst.error(F, &msg);
                ERROR
            }
        }
    })
}

// Every exported function has the signature the official header declares.
const _: fmi2GetTypesPlatformTYPE = Some(fmi2GetTypesPlatform);
const _: fmi2GetVersionTYPE = Some(fmi2GetVersion);
const _: fmi2SetDebugLoggingTYPE = Some(fmi2SetDebugLogging);
const _: fmi2InstantiateTYPE = Some(fmi2Instantiate);
const _: fmi2FreeInstanceTYPE = Some(fmi2FreeInstance);
const _: fmi2SetupExperimentTYPE = Some(fmi2SetupExperiment);
const _: fmi2EnterInitializationModeTYPE = Some(fmi2EnterInitializationMode);
const _: fmi2ExitInitializationModeTYPE = Some(fmi2ExitInitializationMode);
const _: fmi2TerminateTYPE = Some(fmi2Terminate);
const _: fmi2ResetTYPE = Some(fmi2Reset);
const _: fmi2GetRealTYPE = Some(fmi2GetReal);
const _: fmi2GetIntegerTYPE = Some(fmi2GetInteger);
const _: fmi2GetBooleanTYPE = Some(fmi2GetBoolean);
const _: fmi2GetStringTYPE = Some(fmi2GetString);
const _: fmi2SetRealTYPE = Some(fmi2SetReal);
const _: fmi2SetIntegerTYPE = Some(fmi2SetInteger);
const _: fmi2SetBooleanTYPE = Some(fmi2SetBoolean);
const _: fmi2SetStringTYPE = Some(fmi2SetString);
const _: fmi2GetFMUstateTYPE = Some(fmi2GetFMUstate);
const _: fmi2SetFMUstateTYPE = Some(fmi2SetFMUstate);
const _: fmi2FreeFMUstateTYPE = Some(fmi2FreeFMUstate);
const _: fmi2SerializedFMUstateSizeTYPE = Some(fmi2SerializedFMUstateSize);
const _: fmi2SerializeFMUstateTYPE = Some(fmi2SerializeFMUstate);
const _: fmi2DeSerializeFMUstateTYPE = Some(fmi2DeSerializeFMUstate);
const _: fmi2GetDirectionalDerivativeTYPE = Some(fmi2GetDirectionalDerivative);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_in_the_model_is_caught_and_answered_with_fatal() {
        let logger = Logger::new(None, std::ptr::null_mut(), "panic", false);
        let c = Box::into_raw(Box::new(Instance::<Model>::new(
            logger,
            Interface::CoSimulation,
        ))) as fmi2Component;
        let status = with_instance::<Model>(c, "fmi2Reset", |_| panic!("deliberate"));
        assert_eq!(status, FATAL);
        // Fatal: nothing but fmi2FreeInstance is accepted any more.
        assert_eq!(fmi2Reset(c), ERROR);
        assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 0), ERROR);
        fmi2FreeInstance(c);
    }
}
