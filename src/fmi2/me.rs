//! The FMI 2.0 Model Exchange functions (FMI 2.0.4 specification, chapter 3).
//!
//! The same instance, state table and checks as Co-Simulation ([`super`]):
//! each function checks the instance and its state, the sizes and values
//! it is given, then calls the model's [`ModelExchange`] methods. The
//! model's events are state events only (its equations switch form where
//! an event indicator crosses zero); it has no time events and no discrete
//! states, so fmi2NewDiscreteStates reports nothing to do and an importer
//! simply restarts its integrator after each event.

use super::logger::Category;
use super::state::State;
use super::{slice, slice_mut, with_instance, Model, DISCARD, ERROR, OK, WARNING};
use crate::fmu::interface::{FmuModel, ModelExchange};
use fmi_sys::fmi2::*;

/// Checks that `n` is the expected count, logging the refusal otherwise.
fn check_size<M: FmuModel>(
    inst: &super::Instance<M>,
    function: &str,
    what: &str,
    n: usize,
    expected: usize,
) -> bool {
    if n == expected {
        return true;
    }
    inst.error(
        function,
        &format!("{what} = {n}, but this FMU has {expected}; refused"),
    );
    false
}

#[no_mangle]
pub extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    with_instance::<Model>(c, "fmi2SetTime", |inst| {
        if !time.is_finite() {
            inst.error(
                "fmi2SetTime",
                &format!("time = {time} is not finite; refused"),
            );
            return ERROR;
        }
        inst.model.set_time(time);
        OK
    })
}

#[no_mangle]
pub extern "C" fn fmi2SetContinuousStates(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    const F: &str = "fmi2SetContinuousStates";
    with_instance::<Model>(c, F, |inst| {
        if !check_size(inst, F, "nx", nx, inst.model.state_count()) {
            return ERROR;
        }
        let Some(x) = slice(x, nx) else {
            inst.error(F, "x is null");
            return ERROR;
        };
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            inst.error(F, &format!("x[{k}] = {} is not finite; refused", x[k]));
            return ERROR;
        }
        inst.model.set_states(x);
        OK
    })
}

/// The common shape of the getters that fill an importer's array of a
/// fixed size: check the size and the pointer, then let `fill` write it.
fn get_array(
    c: fmi2Component,
    function: &str,
    what: &str,
    p: *mut fmi2Real,
    n: usize,
    expected: fn(&Model) -> usize,
    fill: impl FnOnce(&mut Model, &mut [f64]) -> Result<(), String>,
) -> fmi2Status {
    with_instance::<Model>(c, function, |inst| {
        if !check_size(inst, function, what, n, expected(&inst.model)) {
            return ERROR;
        }
        let Some(out) = slice_mut(p, n) else {
            inst.error(function, "the array is null");
            return ERROR;
        };
        match fill(&mut inst.model, out) {
            Ok(()) => OK,
            Err(msg) => {
                // FMI 2.0 3.2.2: Discard asks the importer for a smaller step.
                inst.error(function, &msg);
                DISCARD
            }
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi2GetDerivatives(
    c: fmi2Component,
    derivatives: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    get_array(
        c,
        "fmi2GetDerivatives",
        "nx",
        derivatives,
        nx,
        |m| m.state_count(),
        |m, dx| m.derivatives(dx),
    )
}

#[no_mangle]
pub extern "C" fn fmi2GetEventIndicators(
    c: fmi2Component,
    event_indicators: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    get_array(
        c,
        "fmi2GetEventIndicators",
        "ni",
        event_indicators,
        ni,
        |m| m.event_count(),
        |m, z| m.event_indicators(z),
    )
}

#[no_mangle]
pub extern "C" fn fmi2GetContinuousStates(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    get_array(
        c,
        "fmi2GetContinuousStates",
        "nx",
        x,
        nx,
        |m| m.state_count(),
        |m, x| m.states(x),
    )
}

#[no_mangle]
pub extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    get_array(
        c,
        "fmi2GetNominalsOfContinuousStates",
        "nx",
        x_nominal,
        nx,
        |m| m.state_count(),
        |m, x| {
            m.nominals(x);
            Ok(())
        },
    )
}

#[no_mangle]
pub extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    with_instance::<Model>(c, "fmi2EnterEventMode", |inst| {
        inst.state = State::EventMode;
        OK
    })
}

/// # Safety
///
/// `event_info` is null or points to an `fmi2EventInfo` the importer owns.
#[no_mangle]
pub unsafe extern "C" fn fmi2NewDiscreteStates(
    c: fmi2Component,
    event_info: *mut fmi2EventInfo,
) -> fmi2Status {
    with_instance::<Model>(c, "fmi2NewDiscreteStates", |inst| {
        let Some(info) = slice_mut(event_info, 1) else {
            inst.error("fmi2NewDiscreteStates", "fmi2EventInfo is null");
            return ERROR;
        };
        // No discrete states, no state resets, no time events: the
        // equations are continuous in the states across every event.
        info[0] = fmi2EventInfo {
            newDiscreteStatesNeeded: 0,
            terminateSimulation: 0,
            nominalsOfContinuousStatesChanged: 0,
            valuesOfContinuousStatesChanged: 0,
            nextEventTimeDefined: 0,
            nextEventTime: 0.0,
        };
        OK
    })
}

#[no_mangle]
pub extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    with_instance::<Model>(c, "fmi2EnterContinuousTimeMode", |inst| {
        inst.state = State::ContinuousTimeMode;
        OK
    })
}

/// # Safety
///
/// `enter_event_mode` and `terminate_simulation` are null or point to an
/// `fmi2Boolean` each.
#[no_mangle]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    _no_set_fmu_state_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate_simulation: *mut fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2CompletedIntegratorStep";
    with_instance::<Model>(c, F, |inst| {
        let (Some(enter), Some(terminate)) = (
            slice_mut(enter_event_mode, 1),
            slice_mut(terminate_simulation, 1),
        ) else {
            inst.error(F, "enterEventMode or terminateSimulation is null");
            return ERROR;
        };
        enter[0] = 0;
        terminate[0] = 0;
        let mut warned = false;
        let (logger, model) = (&inst.logger, &mut inst.model);
        model.completed_step(&mut |cat: Category, msg: String| {
            warned |= cat == Category::Warning;
            logger.log(cat, &format!("{F}: {msg}"));
        });
        if warned {
            WARNING
        } else {
            OK
        }
    })
}

// Every exported function has the signature the official header declares.
const _: fmi2SetTimeTYPE = Some(fmi2SetTime);
const _: fmi2SetContinuousStatesTYPE = Some(fmi2SetContinuousStates);
const _: fmi2GetDerivativesTYPE = Some(fmi2GetDerivatives);
const _: fmi2GetEventIndicatorsTYPE = Some(fmi2GetEventIndicators);
const _: fmi2GetContinuousStatesTYPE = Some(fmi2GetContinuousStates);
const _: fmi2GetNominalsOfContinuousStatesTYPE = Some(fmi2GetNominalsOfContinuousStates);
const _: fmi2EnterEventModeTYPE = Some(fmi2EnterEventMode);
const _: fmi2NewDiscreteStatesTYPE = Some(fmi2NewDiscreteStates);
const _: fmi2EnterContinuousTimeModeTYPE = Some(fmi2EnterContinuousTimeMode);
const _: fmi2CompletedIntegratorStepTYPE = Some(fmi2CompletedIntegratorStep);
