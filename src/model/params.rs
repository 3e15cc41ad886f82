//! Model parameters as data: one struct per muscle, a list of them, and the
//! constants shared by all muscles (MODEL.md section 2). The default is the
//! thesis's gait2392 ankle; another muscle set is another list.

use crate::model::geometry::{AngleRange, PathPolynomial};
pub use crate::model::mtu::MuscleParams;
pub use crate::model::muscle::MuscleConstants;
use crate::model::thelen2003::ThelenParams;

/// How the fiber and tendon share the musculotendon length (MODEL.md 7, 8).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ControlMode {
    /// Elastic tendon; the fiber length is a state (MODEL.md 7).
    Musculotendon = 1,
    /// Rigid tendon; the fiber follows the joint (MODEL.md 8).
    FiberLength = 2,
}

/// Which muscle formulation the muscles follow.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum MuscleModel {
    /// The thesis's Hill-type muscle as MODEL.md specifies it.
    Thesis = 1,
    /// OpenSim 4.6's Thelen2003Muscle ([`crate::model::thelen2003`]).
    Thelen2003 = 2,
}

/// What moves the joint: the FMU's own foot (MODEL.md 9) or an external
/// plant that prescribes the angle and angular velocity through inputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum JointMode {
    /// The joint equation I·domega/dt = sum r·FT + M_ext (MODEL.md 9).
    ForwardDynamics = 1,
    /// No joint equation: `ankle.angleIn` and `ankle.angularVelocityIn`
    /// drive the geometry; the plant applies `ankle.moment`.
    PrescribedKinematics = 2,
}

/// Where the initial activation comes from (MODEL.md 10).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ActivationInit {
    /// The steady state of the excitation when initialization mode is exited.
    SteadyState = 1,
    /// Each muscle's `initialActivation` parameter.
    Given = 2,
}

/// Where the initial fiber length comes from in musculotendon mode (MODEL.md 10).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum FiberInit {
    /// Static equilibrium with the fiber at rest (longest root).
    Equilibrium = 1,
    /// The thesis's way: from each muscle's given normalized tendon force.
    TendonForce = 2,
}

macro_rules! enum_from_i32 {
    ($t:ty, $($v:ident = $n:literal),+) => {
        impl TryFrom<i32> for $t {
            type Error = i32;
            fn try_from(x: i32) -> Result<Self, i32> {
                match x { $($n => Ok(<$t>::$v),)+ _ => Err(x) }
            }
        }
    };
}
enum_from_i32!(ControlMode, Musculotendon = 1, FiberLength = 2);
enum_from_i32!(MuscleModel, Thesis = 1, Thelen2003 = 2);
enum_from_i32!(JointMode, ForwardDynamics = 1, PrescribedKinematics = 2);
enum_from_i32!(ActivationInit, SteadyState = 1, Given = 2);
enum_from_i32!(FiberInit, Equilibrium = 1, TendonForce = 2);

/// Everything that defines one simulation of the ankle.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ModelParams {
    pub control_mode: ControlMode,
    pub joint_mode: JointMode,
    pub muscle_model: MuscleModel,
    /// The Thelen2003 properties (used when `muscle_model` is Thelen2003).
    pub thelen: ThelenParams,
    pub activation_init: ActivationInit,
    pub fiber_init: FiberInit,
    pub muscles: Vec<MuscleParams>,
    pub constants: MuscleConstants,
    /// Moment of inertia of the foot about the ankle axis in kg·m² (MODEL.md 2).
    pub foot_inertia: f64,
    /// theta(0) in rad, dorsiflexion positive.
    pub initial_angle: f64,
    /// omega(0) in rad/s.
    pub initial_angular_velocity: f64,
    /// Where the path polynomials hold (MODEL.md 3).
    pub angle_range: AngleRange,
}

/// Degrees to radians.
pub fn deg(x: f64) -> f64 {
    x.to_radians()
}

/// The thesis's foot inertia, I = 0.001 + 0.0041 + 1.25·0.052² + 0.0001 +
/// 0.2166·0.169² kg·m² (thesis table 3.3, equation 3.27).
pub fn thesis_foot_inertia() -> f64 {
    0.001 + 0.0041 + 1.25 * 0.052 * 0.052 + 0.0001 + 0.2166 * 0.169 * 0.169
}

/// One row of thesis table 3.2 plus its path from `ankle-geometry.md`.
fn muscle(key: &str, f0: f64, l0: f64, lts: f64, alpha0_deg: f64, c: [f64; 5]) -> MuscleParams {
    MuscleParams {
        key: key.to_string(),
        enabled: true,
        max_isometric_force: f0,
        optimal_fiber_length: l0,
        tendon_slack_length: lts,
        optimal_pennation_angle: deg(alpha0_deg),
        path: PathPolynomial { coefficients: c },
        initial_activation: 0.01,
        initial_tendon_force: 0.01,
    }
}

/// The four ankle muscles of gait2392 (thesis table 3.2) with the path fits of
/// `ankle-geometry.md`.
pub fn gait2392_ankle_muscles() -> Vec<MuscleParams> {
    vec![
        muscle(
            "soleus",
            3549.0,
            0.050,
            0.250,
            25.0,
            [
                0.29139751683288073,
                0.04534370660494229,
                -0.007806019569823896,
                -0.006326981409095924,
                0.0011784543079407415,
            ],
        ),
        muscle(
            "gasmed",
            1558.0,
            0.060,
            0.390,
            17.0,
            [
                0.45070591539529126,
                0.04627246028914325,
                -0.005326062546341797,
                -0.007046945843611918,
                0.000816186695984113,
            ],
        ),
        muscle(
            "gaslat",
            683.0,
            0.064,
            0.380,
            8.0,
            [
                0.4470604432159143,
                0.04719230250697834,
                -0.005840594027578147,
                -0.007137809703434099,
                0.0008717051326403749,
            ],
        ),
        muscle(
            "tibant",
            905.0,
            0.098,
            0.223,
            5.0,
            [
                0.30378197711173516,
                -0.04204461661933878,
                -0.004636330078195738,
                0.004629960931529099,
                0.0016558434614523233,
            ],
        ),
    ]
}

impl Default for ModelParams {
    fn default() -> Self {
        ModelParams {
            control_mode: ControlMode::Musculotendon,
            joint_mode: JointMode::ForwardDynamics,
            muscle_model: MuscleModel::Thesis,
            thelen: ThelenParams::default(),
            activation_init: ActivationInit::SteadyState,
            fiber_init: FiberInit::Equilibrium,
            muscles: gait2392_ankle_muscles(),
            constants: MuscleConstants::default(),
            foot_inertia: thesis_foot_inertia(),
            initial_angle: 0.0,
            initial_angular_velocity: 0.0,
            angle_range: AngleRange {
                min: -std::f64::consts::FRAC_PI_4,
                max: 0.6108652381980153,
            },
        }
    }
}

/// A parameter whose value makes the model meaningless.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamError {
    /// The variable name, as in modelDescription.xml.
    pub name: String,
    pub value: f64,
    /// What the value must satisfy.
    pub requirement: &'static str,
}

impl std::fmt::Display for ParamError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} = {} is invalid: {}",
            self.name, self.value, self.requirement
        )
    }
}

impl ModelParams {
    /// Checks that every parameter is finite and physically meaningful; the
    /// error names the first offending variable and its value.
    pub fn validate(&self) -> Result<(), ParamError> {
        let err = |name: String, value: f64, requirement| {
            Err(ParamError {
                name,
                value,
                requirement,
            })
        };
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                err(name.to_string(), v, "must be finite and > 0")
            }
        };
        let k = &self.constants;
        positive("foot.inertia", self.foot_inertia)?;
        if self.muscle_model == MuscleModel::Thelen2003 {
            if self.control_mode == ControlMode::FiberLength {
                return err(
                    "controlMode".into(),
                    self.control_mode as i32 as f64,
                    "fiberLength (rigid tendon) is defined for muscleModel = thesis only; use musculotendon with thelen2003",
                );
            }
            if let Err(e) = self.thelen.validate() {
                return err(
                    format!("thelen2003 property {}", e.name),
                    e.value,
                    e.requirement,
                );
            }
        }
        positive("muscles.forceLengthWidth", k.width)?;
        positive("muscles.activationTimeConstant", k.t_act)?;
        positive("muscles.activationDeactivationRatio", k.beta)?;
        positive("muscles.hillArel", k.arel)?;
        positive("muscles.maxContractionVelocity", k.vmax)?;
        positive("muscles.eccentricForceRatio", k.fecc)?;
        positive("muscles.eccentricSlopeFactor", k.s)?;
        if k.fecc <= 1.0 {
            return err(
                "muscles.eccentricForceRatio".into(),
                k.fecc,
                "must be > 1 (eccentric force exceeds isometric)",
            );
        }
        for (name, v) in [
            ("ankle.initialAngle", self.initial_angle),
            (
                "ankle.initialAngularVelocity",
                self.initial_angular_velocity,
            ),
            ("ankle.angleRangeMin", self.angle_range.min),
            ("ankle.angleRangeMax", self.angle_range.max),
        ] {
            if !v.is_finite() {
                return err(name.into(), v, "must be finite");
            }
        }
        if self.angle_range.min >= self.angle_range.max {
            return err(
                "ankle.angleRangeMin".into(),
                self.angle_range.min,
                "must be below ankle.angleRangeMax",
            );
        }
        for m in &self.muscles {
            let key = &m.key;
            positive(&format!("{key}.maxIsometricForce"), m.max_isometric_force)?;
            positive(&format!("{key}.optimalFiberLength"), m.optimal_fiber_length)?;
            positive(&format!("{key}.tendonSlackLength"), m.tendon_slack_length)?;
            let a0 = m.optimal_pennation_angle;
            if !(a0.is_finite() && (0.0..crate::model::pennation::MAX_PENNATION).contains(&a0)) {
                return err(
                    format!("{key}.optimalPennationAngle"),
                    a0,
                    "must be in [0, 89 deg)",
                );
            }
            for (i, c) in m.path.coefficients.iter().enumerate() {
                if !c.is_finite() {
                    return err(format!("{key}.path.c{i}"), *c, "must be finite");
                }
            }
            let lmt = m.path.length::<f64>(self.initial_angle, &self.angle_range);
            if lmt - m.tendon_slack_length <= 0.0 {
                return err(
                    format!("{key}.tendonSlackLength"),
                    m.tendon_slack_length,
                    "must be shorter than the musculotendon length at the initial angle",
                );
            }
            if self.activation_init == ActivationInit::Given
                && !(m.initial_activation > 0.0 && m.initial_activation <= 1.0)
            {
                return err(
                    format!("{key}.initialActivation"),
                    m.initial_activation,
                    "must be in (0, 1]",
                );
            }
            if self.fiber_init == FiberInit::TendonForce
                && !(m.initial_tendon_force.is_finite() && m.initial_tendon_force >= 0.0)
            {
                return err(
                    format!("{key}.initialTendonForce"),
                    m.initial_tendon_force,
                    "must be finite and >= 0",
                );
            }
        }
        Ok(())
    }
}
