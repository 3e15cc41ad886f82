//! Reading and writing the FMU's variables on a [`Simulation`].
//!
//! The `match`es here are exhaustive over the variables that `build.rs`
//! generates from `modelDescription.xml`: a variable added to the XML and not
//! handled here, or handled here and removed from the XML, fails the build.
//! Checks of causality, variability and FMI state are the FMI layer's; this
//! module checks values.

use crate::model::params::{ActivationInit, ControlMode, FiberInit, JointMode, MuscleModel};
use crate::model::system::{activation_index, fiber_length_index, OMEGA, THETA};
use crate::simulation::{Known, Simulation, Unknown};
use crate::variables::{Causality, GlobalVar, MuscleVar, Var};

/// `var` as a known of a directional derivative: a state or an input.
pub fn known_of(var: Var) -> Option<Known> {
    if let Some(k) = state_index(var) {
        return Some(Known::State(k));
    }
    match var {
        Var::Muscle(i, MuscleVar::Excitation) => Some(Known::Excitation(i)),
        Var::Global(GlobalVar::AnkleExternalMoment) => Some(Known::ExternalMoment),
        Var::Global(GlobalVar::AnkleAngleIn) => Some(Known::AngleIn),
        Var::Global(GlobalVar::AnkleAngularVelocityIn) => Some(Known::AngularVelocityIn),
        _ => None,
    }
}

/// `var` as an unknown of a directional derivative: a state derivative or
/// an output.
pub fn unknown_of(var: Var, causality: Causality) -> Option<Unknown> {
    match derivative_index(var) {
        Some(k) => Some(Unknown::Derivative(k)),
        None => (causality == Causality::Output).then_some(Unknown::Output(var)),
    }
}

/// The index in the state vector of the state variable `var`.
pub fn state_index(var: Var) -> Option<usize> {
    match var {
        Var::Global(GlobalVar::AnkleStateAngle) => Some(THETA),
        Var::Global(GlobalVar::AnkleStateAngularVelocity) => Some(OMEGA),
        Var::Muscle(i, MuscleVar::StateActivation) => Some(activation_index(i)),
        Var::Muscle(i, MuscleVar::StateFiberLength) => Some(fiber_length_index(i)),
        _ => None,
    }
}

/// The index in the state vector of the state whose derivative `var` is.
pub fn derivative_index(var: Var) -> Option<usize> {
    match var {
        Var::Global(GlobalVar::DerAnkleStateAngle) => Some(THETA),
        Var::Global(GlobalVar::DerAnkleStateAngularVelocity) => Some(OMEGA),
        Var::Muscle(i, MuscleVar::DerStateActivation) => Some(activation_index(i)),
        Var::Muscle(i, MuscleVar::DerStateFiberLength) => Some(fiber_length_index(i)),
        _ => None,
    }
}

/// A variable's value at the API (Enumerations are Integers).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

/// Why a value was not accepted.
#[derive(Clone, Debug, PartialEq)]
pub enum SetError {
    /// The value is not of the variable's type.
    WrongType,
    /// The variable cannot be set (an output or calculated parameter).
    NotSettable,
    /// NaN or infinite.
    NotFinite,
    /// Not one of the enumeration's items.
    NotAnItem(&'static str),
    /// A derivative for a variable that is not a Real input.
    NotAnInput,
}

/// A value that was accepted after a change, to be reported as a warning.
#[derive(Clone, Debug, PartialEq)]
pub enum SetWarning {
    /// Clamped into the variable's range.
    Clamped { given: f64, used: f64 },
}

fn real(v: Value) -> Result<f64, SetError> {
    match v {
        Value::Real(x) if x.is_finite() => Ok(x),
        Value::Real(_) => Err(SetError::NotFinite),
        _ => Err(SetError::WrongType),
    }
}

fn boolean(v: Value) -> Result<bool, SetError> {
    match v {
        Value::Boolean(b) => Ok(b),
        _ => Err(SetError::WrongType),
    }
}

fn integer(v: Value) -> Result<i32, SetError> {
    match v {
        Value::Integer(i) => Ok(i),
        _ => Err(SetError::WrongType),
    }
}

impl Simulation {
    /// The value of `var`. Outputs are those of the current time.
    #[inline]
    pub fn get(&self, var: Var) -> Value {
        use Value::*;
        let p = self.params();
        let k = &p.constants;
        let o = self.outputs();
        match var {
            Var::Global(g) => match g {
                GlobalVar::ControlMode => Integer(p.control_mode as i32),
                GlobalVar::MuscleModel => Integer(p.muscle_model as i32),
                GlobalVar::JointMode => Integer(p.joint_mode as i32),
                GlobalVar::Thelen2003FmaxTendonStrain => Real(p.thelen.fmax_tendon_strain),
                GlobalVar::Thelen2003FmaxMuscleStrain => Real(p.thelen.fmax_muscle_strain),
                GlobalVar::Thelen2003KShapeActive => Real(p.thelen.kshape_active),
                GlobalVar::Thelen2003KShapePassive => Real(p.thelen.kshape_passive),
                GlobalVar::Thelen2003Af => Real(p.thelen.af),
                GlobalVar::Thelen2003Flen => Real(p.thelen.flen),
                GlobalVar::Thelen2003FvLinearExtrapThreshold => {
                    Real(p.thelen.fv_linear_extrap_threshold)
                }
                GlobalVar::Thelen2003ActivationTimeConstant => {
                    Real(p.thelen.activation_time_constant)
                }
                GlobalVar::Thelen2003DeactivationTimeConstant => {
                    Real(p.thelen.deactivation_time_constant)
                }
                GlobalVar::Thelen2003MinimumActivation => Real(p.thelen.minimum_activation),
                GlobalVar::Thelen2003MaxContractionVelocity => {
                    Real(p.thelen.max_contraction_velocity)
                }
                GlobalVar::Thelen2003MaximumPennationAngle => {
                    Real(p.thelen.maximum_pennation_angle)
                }
                GlobalVar::ActivationInitialization => Integer(p.activation_init as i32),
                GlobalVar::FiberInitialization => Integer(p.fiber_init as i32),
                GlobalVar::AnkleInitialAngle => Real(p.initial_angle),
                GlobalVar::AnkleInitialAngularVelocity => Real(p.initial_angular_velocity),
                GlobalVar::AnkleAngleRangeMin => Real(p.angle_range.min),
                GlobalVar::AnkleAngleRangeMax => Real(p.angle_range.max),
                GlobalVar::FootInertia => Real(p.foot_inertia),
                GlobalVar::MusclesForceLengthWidth => Real(k.width),
                GlobalVar::MusclesHillArel => Real(k.arel),
                GlobalVar::MusclesMaxContractionVelocity => Real(k.vmax),
                GlobalVar::MusclesHillBrel => Real(k.brel()),
                GlobalVar::MusclesActivationTimeConstant => Real(k.t_act),
                GlobalVar::MusclesActivationDeactivationRatio => Real(k.beta),
                GlobalVar::MusclesEccentricForceRatio => Real(k.fecc),
                GlobalVar::MusclesEccentricSlopeFactor => Real(k.s),
                GlobalVar::AnkleExternalMoment => Real(self.external_moment()),
                GlobalVar::AnkleAngleIn => Real(self.angle_in()),
                GlobalVar::AnkleAngularVelocityIn => Real(self.angular_velocity_in()),
                GlobalVar::AnkleAngle => Real(o.joint.angle),
                GlobalVar::AnkleAngularVelocity => Real(o.joint.angular_velocity),
                GlobalVar::AnkleMoment => Real(o.joint.moment),
                GlobalVar::AnkleStateAngle | GlobalVar::AnkleStateAngularVelocity => {
                    Real(self.state()[state_index(var).unwrap_or(THETA)])
                }
                GlobalVar::DerAnkleStateAngle | GlobalVar::DerAnkleStateAngularVelocity => {
                    Real(self.derivative(derivative_index(var).unwrap_or(THETA)))
                }
            },
            Var::Muscle(i, f) => {
                let m = &p.muscles[i];
                let mo = &o.muscles[i];
                match f {
                    MuscleVar::Enabled => Boolean(m.enabled),
                    MuscleVar::MaxIsometricForce => Real(m.max_isometric_force),
                    MuscleVar::OptimalFiberLength => Real(m.optimal_fiber_length),
                    MuscleVar::TendonSlackLength => Real(m.tendon_slack_length),
                    MuscleVar::OptimalPennationAngle => Real(m.optimal_pennation_angle),
                    MuscleVar::PathC0 => Real(m.path.coefficients[0]),
                    MuscleVar::PathC1 => Real(m.path.coefficients[1]),
                    MuscleVar::PathC2 => Real(m.path.coefficients[2]),
                    MuscleVar::PathC3 => Real(m.path.coefficients[3]),
                    MuscleVar::PathC4 => Real(m.path.coefficients[4]),
                    MuscleVar::InitialActivation => Real(m.initial_activation),
                    MuscleVar::InitialTendonForce => Real(m.initial_tendon_force),
                    MuscleVar::Excitation => Real(self.excitation(i)),
                    MuscleVar::Activation => Real(mo.activation),
                    MuscleVar::TendonForce => Real(mo.tendon_force),
                    MuscleVar::FiberForce => Real(mo.fiber_force),
                    MuscleVar::ActiveFiberForce => Real(mo.active_fiber_force),
                    MuscleVar::PassiveFiberForce => Real(mo.passive_fiber_force),
                    MuscleVar::FiberLength => Real(mo.fiber_length),
                    MuscleVar::NormFiberLength => Real(mo.norm_fiber_length),
                    MuscleVar::FiberVelocity => Real(mo.fiber_velocity),
                    MuscleVar::TendonLength => Real(mo.tendon_length),
                    MuscleVar::MtuLength => Real(mo.mtu_length),
                    MuscleVar::PennationAngle => Real(mo.pennation_angle),
                    MuscleVar::MomentArm => Real(mo.moment_arm),
                    MuscleVar::Moment => Real(mo.moment),
                    MuscleVar::StateActivation => Real(self.state()[activation_index(i)]),
                    MuscleVar::StateFiberLength => Real(self.state()[fiber_length_index(i)]),
                    MuscleVar::DerStateActivation => Real(self.derivative(activation_index(i))),
                    MuscleVar::DerStateFiberLength => Real(self.derivative(fiber_length_index(i))),
                }
            }
        }
    }

    /// Sets `var` to `v`. Physical validity of parameters is checked when
    /// the simulation is initialized ([`crate::model::params::ModelParams::validate`]);
    /// here only types, finiteness, enumeration items and input ranges.
    pub fn set(&mut self, var: Var, v: Value) -> Result<Option<SetWarning>, SetError> {
        match var {
            Var::Global(g) => {
                let p = self.params_mut();
                match g {
                    GlobalVar::ControlMode => {
                        p.control_mode = ControlMode::try_from(integer(v)?).map_err(|_| {
                            SetError::NotAnItem("1 (musculotendon) or 2 (fiberLength)")
                        })?
                    }
                    GlobalVar::MuscleModel => {
                        p.muscle_model = MuscleModel::try_from(integer(v)?)
                            .map_err(|_| SetError::NotAnItem("1 (thesis) or 2 (thelen2003)"))?
                    }
                    GlobalVar::JointMode => {
                        p.joint_mode = JointMode::try_from(integer(v)?).map_err(|_| {
                            SetError::NotAnItem("1 (forwardDynamics) or 2 (prescribedKinematics)")
                        })?
                    }
                    GlobalVar::Thelen2003FmaxTendonStrain => p.thelen.fmax_tendon_strain = real(v)?,
                    GlobalVar::Thelen2003FmaxMuscleStrain => p.thelen.fmax_muscle_strain = real(v)?,
                    GlobalVar::Thelen2003KShapeActive => p.thelen.kshape_active = real(v)?,
                    GlobalVar::Thelen2003KShapePassive => p.thelen.kshape_passive = real(v)?,
                    GlobalVar::Thelen2003Af => p.thelen.af = real(v)?,
                    GlobalVar::Thelen2003Flen => p.thelen.flen = real(v)?,
                    GlobalVar::Thelen2003FvLinearExtrapThreshold => {
                        p.thelen.fv_linear_extrap_threshold = real(v)?
                    }
                    GlobalVar::Thelen2003ActivationTimeConstant => {
                        p.thelen.activation_time_constant = real(v)?
                    }
                    GlobalVar::Thelen2003DeactivationTimeConstant => {
                        p.thelen.deactivation_time_constant = real(v)?
                    }
                    GlobalVar::Thelen2003MinimumActivation => {
                        p.thelen.minimum_activation = real(v)?
                    }
                    GlobalVar::Thelen2003MaxContractionVelocity => {
                        p.thelen.max_contraction_velocity = real(v)?
                    }
                    GlobalVar::Thelen2003MaximumPennationAngle => {
                        p.thelen.maximum_pennation_angle = real(v)?
                    }
                    GlobalVar::ActivationInitialization => {
                        p.activation_init = ActivationInit::try_from(integer(v)?)
                            .map_err(|_| SetError::NotAnItem("1 (steadyState) or 2 (given)"))?
                    }
                    GlobalVar::FiberInitialization => {
                        p.fiber_init = FiberInit::try_from(integer(v)?).map_err(|_| {
                            SetError::NotAnItem("1 (equilibrium) or 2 (tendonForce)")
                        })?
                    }
                    GlobalVar::AnkleInitialAngle => p.initial_angle = real(v)?,
                    GlobalVar::AnkleInitialAngularVelocity => p.initial_angular_velocity = real(v)?,
                    GlobalVar::AnkleAngleRangeMin => p.angle_range.min = real(v)?,
                    GlobalVar::AnkleAngleRangeMax => p.angle_range.max = real(v)?,
                    GlobalVar::FootInertia => p.foot_inertia = real(v)?,
                    GlobalVar::MusclesForceLengthWidth => p.constants.width = real(v)?,
                    GlobalVar::MusclesHillArel => p.constants.arel = real(v)?,
                    GlobalVar::MusclesMaxContractionVelocity => p.constants.vmax = real(v)?,
                    GlobalVar::MusclesActivationTimeConstant => p.constants.t_act = real(v)?,
                    GlobalVar::MusclesActivationDeactivationRatio => p.constants.beta = real(v)?,
                    GlobalVar::MusclesEccentricForceRatio => p.constants.fecc = real(v)?,
                    GlobalVar::MusclesEccentricSlopeFactor => p.constants.s = real(v)?,
                    GlobalVar::AnkleExternalMoment => {
                        let m = real(v)?;
                        self.set_external_moment(m);
                    }
                    GlobalVar::AnkleAngleIn => {
                        let x = real(v)?;
                        self.set_angle_in(x);
                    }
                    GlobalVar::AnkleAngularVelocityIn => {
                        let x = real(v)?;
                        self.set_angular_velocity_in(x);
                    }
                    GlobalVar::MusclesHillBrel
                    | GlobalVar::AnkleStateAngle
                    | GlobalVar::AnkleStateAngularVelocity
                    | GlobalVar::DerAnkleStateAngle
                    | GlobalVar::DerAnkleStateAngularVelocity
                    | GlobalVar::AnkleAngle
                    | GlobalVar::AnkleAngularVelocity
                    | GlobalVar::AnkleMoment => return Err(SetError::NotSettable),
                }
            }
            Var::Muscle(i, f) => {
                if f == MuscleVar::Excitation {
                    let u = real(v)?;
                    let used = u.clamp(0.0, 1.0);
                    self.set_excitation(i, used);
                    return Ok((used != u).then_some(SetWarning::Clamped { given: u, used }));
                }
                let m = &mut self.params_mut().muscles[i];
                match f {
                    MuscleVar::Enabled => m.enabled = boolean(v)?,
                    MuscleVar::MaxIsometricForce => m.max_isometric_force = real(v)?,
                    MuscleVar::OptimalFiberLength => m.optimal_fiber_length = real(v)?,
                    MuscleVar::TendonSlackLength => m.tendon_slack_length = real(v)?,
                    MuscleVar::OptimalPennationAngle => m.optimal_pennation_angle = real(v)?,
                    MuscleVar::PathC0 => m.path.coefficients[0] = real(v)?,
                    MuscleVar::PathC1 => m.path.coefficients[1] = real(v)?,
                    MuscleVar::PathC2 => m.path.coefficients[2] = real(v)?,
                    MuscleVar::PathC3 => m.path.coefficients[3] = real(v)?,
                    MuscleVar::PathC4 => m.path.coefficients[4] = real(v)?,
                    MuscleVar::InitialActivation => m.initial_activation = real(v)?,
                    MuscleVar::InitialTendonForce => m.initial_tendon_force = real(v)?,
                    MuscleVar::Excitation => {} // an input, set above
                    MuscleVar::Activation
                    | MuscleVar::TendonForce
                    | MuscleVar::FiberForce
                    | MuscleVar::ActiveFiberForce
                    | MuscleVar::PassiveFiberForce
                    | MuscleVar::FiberLength
                    | MuscleVar::NormFiberLength
                    | MuscleVar::FiberVelocity
                    | MuscleVar::TendonLength
                    | MuscleVar::MtuLength
                    | MuscleVar::PennationAngle
                    | MuscleVar::MomentArm
                    | MuscleVar::Moment
                    | MuscleVar::StateActivation
                    | MuscleVar::StateFiberLength
                    | MuscleVar::DerStateActivation
                    | MuscleVar::DerStateFiberLength => return Err(SetError::NotSettable),
                }
            }
        }
        Ok(None)
    }

    /// Sets the first time derivative of input `var` at the current
    /// communication point (fmi2SetRealInputDerivatives, order 1): from now
    /// on the input is its current value plus `d`·(t - now), until its value
    /// is set again (which resets the derivative to 0) or a new derivative is
    /// given.
    pub fn set_derivative(&mut self, var: Var, d: f64) -> Result<(), SetError> {
        if !d.is_finite() {
            return Err(SetError::NotFinite);
        }
        let inputs = self.inputs_mut();
        match var {
            Var::Muscle(i, MuscleVar::Excitation) => inputs.excitation_rate[i] = d,
            Var::Global(GlobalVar::AnkleExternalMoment) => inputs.external_moment_rate = d,
            Var::Global(GlobalVar::AnkleAngleIn) => inputs.angle_rate = d,
            Var::Global(GlobalVar::AnkleAngularVelocityIn) => inputs.angular_velocity_rate = d,
            _ => return Err(SetError::NotAnInput),
        }
        Ok(())
    }
}
