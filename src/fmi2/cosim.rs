//! The FMI 2.0 Co-Simulation functions (FMI 2.0.4 specification, chapter
//! 4): stepping, input and output derivatives, status. The same instance,
//! state table and checks as the common functions ([`super`]); the model's
//! side is [`CoSimulation`].

use super::logger::Category;
use super::state::State;
use super::{
    refuse, slice, slice_mut, variable, with_instance, Model, DISCARD, ERROR, OK, WARNING,
};
use crate::fmu::interface::{CoSimulation, FmuModel, StepFailure};
use crate::variables::{Causality, VarType};
use fmi_sys::fmi2::*;

#[no_mangle]
pub extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetRealInputDerivatives";
    with_instance::<Model>(c, F, |inst| {
        let (Some(vrs), Some(orders), Some(vals)) =
            (slice(vr, nvr), slice(order, nvr), slice(value, nvr))
        else {
            inst.error(F, "null vr, order or value array with nvr > 0");
            return ERROR;
        };
        // Check everything first, so a refused call changes nothing.
        for ((&r, &k), &x) in vrs.iter().zip(orders).zip(vals) {
            let Some(var) = variable(inst, F, r, VarType::Real) else {
                return ERROR;
            };
            if var.causality != Causality::Input {
                inst.error(
                    F,
                    &format!(
                        "{} (value reference {r}) is not an input; derivatives can be set for inputs only",
                        var.name
                    ),
                );
                return ERROR;
            }
            if k != 1 {
                inst.error(
                    F,
                    &format!(
                        "{}: order = {k} refused; this FMU interpolates inputs linearly and takes first derivatives (order 1) only",
                        var.name
                    ),
                );
                return ERROR;
            }
            if !x.is_finite() {
                inst.error(
                    F,
                    &format!("{}: derivative {x} is not finite; refused", var.name),
                );
                return ERROR;
            }
        }
        for (&r, &x) in vrs.iter().zip(vals) {
            let Some(var) = Model::variable(r) else {
                return ERROR; // looked up above; cannot happen
            };
            if let Err(msg) = inst.model.set_input_derivative(var, x) {
                inst.error(F, &format!("{}: {msg}", var.name));
                return ERROR;
            }
        }
        OK
    })
}

#[no_mangle]
pub extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetRealOutputDerivatives";
    with_instance::<Model>(c, F, |inst| {
        let (Some(vrs), Some(orders), Some(out)) =
            (slice(vr, nvr), slice(order, nvr), slice_mut(value, nvr))
        else {
            inst.error(F, "null vr, order or value array with nvr > 0");
            return ERROR;
        };
        for ((&r, &k), o) in vrs.iter().zip(orders).zip(out.iter_mut()) {
            if k != 1 {
                inst.error(
                    F,
                    &format!(
                        "value reference {r}: order = {k} refused; maxOutputDerivativeOrder is 1"
                    ),
                );
                return ERROR;
            }
            match inst.model.output_derivative(r) {
                Ok(x) => *o = x,
                Err(msg) => {
                    inst.error(F, &msg);
                    return ERROR;
                }
            }
        }
        OK
    })
}

/// How far `currentCommunicationPoint` may be from the FMU's time (relative
/// to the time's magnitude) and still be taken as equal: importers that sum
/// step sizes and importers that multiply them differ by rounding. The same
/// tolerance lets a step end on the stop time that rounding put just past it.
const TIME_MATCH: f64 = 1e-9;

/// The time rule of fmi2DoStep: the step starts at the FMU's own time `now`
/// (`t` only has to match it within [`TIME_MATCH`]) and ends at `t + h`,
/// which must be later than `now` (the FMU's time never decreases, and a
/// step starts where the last one ended) and not after the stop time (a
/// step ending within [`TIME_MATCH`] past it ends exactly on it). The end
/// time, or why the step is refused.
fn step_end(now: f64, t: f64, h: f64, stop: Option<f64>) -> Result<f64, String> {
    if !(h.is_finite() && h > 0.0) {
        return Err(format!(
            "communicationStepSize = {h} must be finite and > 0"
        ));
    }
    let slack = |x: f64| TIME_MATCH * x.abs().max(h).max(1.0);
    if !t.is_finite() || (t - now).abs() > slack(now) {
        return Err(format!(
            "currentCommunicationPoint = {t} is not the FMU's current time {now}"
        ));
    }
    let end = t + h;
    // Not later by at least what the integrator can resolve at `now` (below
    // it, now + dt == now for its steps): no step.
    // (`end` is finite: `t` and `h` are; NaN cannot reach this comparison.)
    if end - now <= 16.0 * f64::EPSILON * now.abs() {
        return Err(format!(
            "the step would end at {end}, not later than the FMU's current time {now} (currentCommunicationPoint = {t}, communicationStepSize = {h}); the FMU's time never decreases"
        ));
    }
    match stop {
        Some(stop) if end > stop + slack(stop) => Err(format!(
            "the step would end at {end}, after stopTime = {stop} set by fmi2SetupExperiment"
        )),
        Some(stop) if end > stop => Ok(stop.max(now)),
        _ => Ok(end),
    }
}

#[no_mangle]
pub extern "C" fn fmi2DoStep(
    c: fmi2Component,
    current_communication_point: fmi2Real,
    communication_step_size: fmi2Real,
    _no_set_fmu_state_prior: fmi2Boolean,
) -> fmi2Status {
    with_instance::<Model>(c, "fmi2DoStep", |inst| {
        let now = inst.model.time();
        let t_end = match step_end(
            now,
            current_communication_point,
            communication_step_size,
            inst.stop_time,
        ) {
            Ok(t_end) if t_end > now => t_end,
            Ok(_) => {
                inst.error("fmi2DoStep", &format!("the FMU is at its stop time {now}"));
                return ERROR;
            }
            Err(msg) => {
                inst.error("fmi2DoStep", &msg);
                return ERROR;
            }
        };
        let mut warned = false;
        // Borrow the logger and the model separately: no clone, no allocation.
        let (logger, model) = (&inst.logger, &mut inst.model);
        let mut log = |cat: Category, msg: String| {
            warned |= cat == Category::Warning;
            logger.log(cat, &format!("fmi2DoStep: {msg}"));
        };
        let result = model.do_step(t_end, &mut log);
        match result {
            Ok(()) => {
                inst.last_successful_time = inst.model.time();
                if warned {
                    WARNING
                } else {
                    OK
                }
            }
            Err(StepFailure::Discard(msg)) => {
                inst.state = State::StepFailed;
                inst.error(
                    "fmi2DoStep",
                    &format!("{msg}; the outputs keep their values at t = {now}"),
                );
                DISCARD
            }
            Err(StepFailure::Error(msg)) => {
                inst.error("fmi2DoStep", &msg);
                ERROR
            }
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    refuse::<Model>(
        c,
        "fmi2CancelStep",
        "fmi2DoStep is synchronous; there is no step to cancel",
    )
}

#[no_mangle]
pub extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    _kind: fmi2StatusKind,
    _value: *mut fmi2Status,
) -> fmi2Status {
    refuse::<Model>(
        c,
        "fmi2GetStatus",
        "fmi2DoStep is synchronous: there is no pending or asynchronous status",
    )
}

#[no_mangle]
pub extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    with_instance::<Model>(c, "fmi2GetRealStatus", |inst| {
        if kind != fmi2StatusKind_fmi2LastSuccessfulTime {
            inst.error(
                "fmi2GetRealStatus",
                "only fmi2LastSuccessfulTime is available",
            );
            return ERROR;
        }
        match slice_mut(value, 1) {
            Some(v) => {
                v[0] = inst.last_successful_time;
                OK
            }
            None => {
                inst.error("fmi2GetRealStatus", "value is null");
                ERROR
            }
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    _kind: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    refuse::<Model>(
        c,
        "fmi2GetIntegerStatus",
        "no integer status is defined by FMI 2.0",
    )
}

#[no_mangle]
pub extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    with_instance::<Model>(c, "fmi2GetBooleanStatus", |inst| {
        if kind != fmi2StatusKind_fmi2Terminated {
            inst.error("fmi2GetBooleanStatus", "only fmi2Terminated is available");
            return ERROR;
        }
        match slice_mut(value, 1) {
            Some(v) => {
                // The slave never asks to end the simulation.
                v[0] = 0;
                OK
            }
            None => {
                inst.error("fmi2GetBooleanStatus", "value is null");
                ERROR
            }
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    _kind: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    refuse::<Model>(
        c,
        "fmi2GetStringStatus",
        "fmi2DoStep is synchronous: there is no pending status",
    )
}

// Every exported function has the signature the official header declares.
const _: fmi2SetRealInputDerivativesTYPE = Some(fmi2SetRealInputDerivatives);
const _: fmi2GetRealOutputDerivativesTYPE = Some(fmi2GetRealOutputDerivatives);
const _: fmi2DoStepTYPE = Some(fmi2DoStep);
const _: fmi2CancelStepTYPE = Some(fmi2CancelStep);
const _: fmi2GetStatusTYPE = Some(fmi2GetStatus);
const _: fmi2GetRealStatusTYPE = Some(fmi2GetRealStatus);
const _: fmi2GetIntegerStatusTYPE = Some(fmi2GetIntegerStatus);
const _: fmi2GetBooleanStatusTYPE = Some(fmi2GetBooleanStatus);
const _: fmi2GetStringStatusTYPE = Some(fmi2GetStringStatus);
