//! The ankle as a SPICE network: writes the model, with whatever parameters
//! are set, as a self-contained ngspice deck (MODEL.md section 9, thesis
//! chapter 4, force-current analogy).
//!
//! The deck is built from the same [`ModelParams`] the FMU runs, and every
//! element is written with a comment naming its mechanical meaning and the
//! MODEL.md section it implements, so the netlist can be read as the model.
//!
//! The network, in both control modes:
//!
//! - node `w`: angular velocity omega in V; capacitor `Cw` = I to ground
//!   (the foot's inertia), one behavioural current source `Bm_<key>` per
//!   muscle injecting r·FT (the muscle moment) and a current source `Iext`
//!   for the external moment (Kirchhoff's current law is MODEL.md 9);
//! - integrator nodes: `theta` (1 F capacitor fed by a current equal to
//!   V(w)), `a_<key>` (activation, MODEL.md 4) and, in mode 1, `lm_<key>`
//!   (fiber length, MODEL.md 7); a 1 F capacitor charged by a current equal
//!   to a state's rate has the state as its voltage;
//! - algebraic nodes (B voltage sources) for every intermediate quantity
//!   (lMT, r, cos(alpha), strain, FT, fl, fpe, ...), so each equation of
//!   MODEL.md is one line of the deck and every quantity can be plotted;
//! - PWL voltage sources `Vu_<key>` for the excitations.
//!
//! ngspice starts a transient with `uic` from the capacitors' `IC=` values
//! (the states of [`crate::model::init::initial_state`]) and every other node at 0
//! volts, so every expression is written to stay inside its domain for any
//! node values (the arguments of `sqrt`, `ln` and divisions are bounded with
//! `max`/`min`); away from such start-up iterates those bounds never act.

use crate::model::geometry::AngleRange;
use crate::model::init::initial_state;
use crate::model::muscle::{force_velocity_at_rest, FiberGeometry};
use crate::model::params::{ControlMode, ModelParams, MuscleParams};
use crate::model::pennation::MAX_PENNATION;
use crate::model::system::{activation_index, fiber_length_index, OMEGA, THETA};
use crate::model::tendon::TOE_STRAIN;
use std::fmt::Write as _;

/// A piecewise-linear signal as fmpy reads an input file: linear between
/// rows, the first value before the first row and the last after the last.
/// A time given twice is a discontinuity: the first row's value holds before
/// it and the second's from it on.
#[derive(Clone, Debug, PartialEq)]
pub struct Signal {
    /// Row times, non-decreasing; at most two rows share a time.
    pub times: Vec<f64>,
    pub values: Vec<f64>,
}

impl Signal {
    /// A signal holding `value` for all time.
    pub fn constant(value: f64) -> Self {
        Signal {
            times: vec![0.0],
            values: vec![value],
        }
    }

    /// The value at `t` with the semantics above (right-continuous at a
    /// discontinuity).
    pub fn value_at(&self, t: f64) -> f64 {
        let n = self.times.len();
        if t < self.times[0] {
            return self.values[0];
        }
        // The last row whose time is <= t.
        let i = self.times.iter().rposition(|&ti| ti <= t).unwrap_or(0);
        if i + 1 >= n {
            return self.values[n - 1];
        }
        let (t0, t1) = (self.times[i], self.times[i + 1]);
        let (v0, v1) = (self.values[i], self.values[i + 1]);
        v0 + (v1 - v0) * (t - t0) / (t1 - t0)
    }

    /// The PWL points for SPICE. A discontinuity at time t becomes a linear
    /// ramp from t - `ramp`/2 to t + `ramp`/2, which has the same integral
    /// as the step (SPICE needs strictly increasing times).
    pub fn pwl_points(&self, ramp: f64) -> Vec<(f64, f64)> {
        let n = self.times.len();
        let mut pts = Vec::with_capacity(n);
        let mut i = 0;
        while i < n {
            let t = self.times[i];
            if i + 1 < n && self.times[i + 1] == t {
                pts.push(((t - 0.5 * ramp).max(0.0), self.values[i]));
                pts.push((t + 0.5 * ramp, self.values[i + 1]));
                i += 2;
            } else {
                pts.push((t, self.values[i]));
                i += 1;
            }
        }
        // A ramp clipped at t = 0 may coincide with the first point.
        pts.dedup_by(|b, a| b.0 <= a.0);
        pts
    }

    fn check(&self, name: &str, ramp: f64) -> Result<(), NetlistError> {
        let bad = |why: String| Err(NetlistError(format!("{name}: {why}")));
        if self.times.is_empty() || self.times.len() != self.values.len() {
            return bad("needs at least one row and one value per time".into());
        }
        if self
            .times
            .iter()
            .chain(&self.values)
            .any(|x| !x.is_finite())
        {
            return bad("times and values must be finite".into());
        }
        for w in self.times.windows(3) {
            if w[0] == w[1] && w[1] == w[2] {
                return bad(format!("time {} appears more than twice", w[0]));
            }
        }
        for w in self.times.windows(2) {
            if w[1] < w[0] {
                return bad(format!("times must not decrease ({} after {})", w[1], w[0]));
            }
            if w[1] > w[0] && w[1] - w[0] <= ramp {
                return bad(format!(
                    "rows {} and {} are closer than the discontinuity ramp {ramp} s",
                    w[0], w[1]
                ));
            }
        }
        Ok(())
    }
}

/// The input signals of a run: one excitation per muscle (in the order of
/// [`ModelParams::muscles`]) and the external moment.
#[derive(Clone, Debug, PartialEq)]
pub struct InputSignals {
    pub excitation: Vec<Signal>,
    pub external_moment: Signal,
}

impl InputSignals {
    /// The excitations at t = 0, clamped to [0, 1] as the FMU clamps its
    /// inputs: the values the FMU's initialization sees (MODEL.md 10).
    pub fn initial_excitation(&self) -> Vec<f64> {
        self.excitation
            .iter()
            .map(|s| s.value_at(0.0).clamp(0.0, 1.0))
            .collect()
    }
}

/// Transient-analysis settings written into the deck.
#[derive(Clone, Debug, PartialEq)]
pub struct DeckOptions {
    /// End of the simulation in s.
    pub stop_time: f64,
    /// Output interval in s (`.tran` TSTEP; with `interp` the rows of the
    /// data file are on this grid).
    pub output_step: f64,
    /// Largest internal time step in s (`.tran` TMAX).
    pub max_step: f64,
    /// ngspice RELTOL.
    pub reltol: f64,
    /// ngspice ABSTOL (currents, A): here moments in N·m and state rates.
    pub abstol: f64,
    /// ngspice VNTOL (voltages, V): here angles, velocities, lengths, forces.
    pub vntol: f64,
    /// ngspice CHGTOL (charges, C).
    pub chgtol: f64,
    /// ngspice TRTOL: the factor by which the local truncation error is
    /// assumed overestimated (default 7; 1 makes the step control strict).
    pub trtol: f64,
    /// Integration method: `gear` or `trap`.
    pub method: String,
    /// Highest order of the integration method.
    pub max_order: u32,
    /// Width in s of the ramp that stands for a discontinuity of an input.
    pub step_ramp: f64,
    /// The file `wrdata` writes (relative to ngspice's working directory).
    pub data_file: String,
}

impl Default for DeckOptions {
    fn default() -> Self {
        DeckOptions {
            stop_time: 0.2,
            output_step: 1e-3,
            max_step: 1e-4,
            reltol: 1e-8,
            abstol: 1e-12,
            vntol: 1e-12,
            chgtol: 1e-16,
            trtol: 1.0,
            method: "gear".into(),
            max_order: 2,
            step_ramp: 1e-9,
            data_file: "ankle.data".into(),
        }
    }
}

/// Why a deck could not be written.
#[derive(Clone, Debug, PartialEq)]
pub struct NetlistError(pub String);

impl std::fmt::Display for NetlistError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for NetlistError {}

/// A number as SPICE reads it, exactly (shortest round-trip form), in
/// parentheses when negative so that it can follow any operator.
pub fn num(x: f64) -> String {
    if x < 0.0 {
        format!("({x:e})")
    } else {
        format!("{x:e}")
    }
}

/// `cond ? a : b`, parenthesized (ngspice B-source syntax; LTspice writes
/// `if(cond, a, b)`).
fn tern(cond: &str, a: &str, b: &str) -> String {
    format!("(({cond}) ? ({a}) : ({b}))")
}

/// lMT(theta) and dlMT/dtheta of a path as expressions in `th`, with the
/// linear continuation outside the fitted range (MODEL.md 3).
fn path_expressions(m: &MuscleParams, range: &AngleRange, th: &str) -> (String, String) {
    let k = &m.path.coefficients;
    let poly = format!(
        "((({c4}*{th} + {c3})*{th} + {c2})*{th} + {c1})*{th} + {c0}",
        c0 = num(k[0]),
        c1 = num(k[1]),
        c2 = num(k[2]),
        c3 = num(k[3]),
        c4 = num(k[4]),
    );
    let dpoly = format!(
        "(({d4}*{th} + {d3})*{th} + {d2})*{th} + {c1}",
        d4 = num(4.0 * k[4]),
        d3 = num(3.0 * k[3]),
        d2 = num(2.0 * k[2]),
        c1 = num(k[1]),
    );
    let edge = |e: f64| {
        let (l, s) = m.path.length_and_slope::<f64>(e, range);
        (l, s)
    };
    let (l_lo, s_lo) = edge(range.min);
    let (l_hi, s_hi) = edge(range.max);
    let lmt = tern(
        &format!("{th} < {}", num(range.min)),
        &format!("{} + {}*({th} - {})", num(l_lo), num(s_lo), num(range.min)),
        &tern(
            &format!("{th} > {}", num(range.max)),
            &format!("{} + {}*({th} - {})", num(l_hi), num(s_hi), num(range.max)),
            &poly,
        ),
    );
    let slope = tern(
        &format!("{th} < {}", num(range.min)),
        &num(s_lo),
        &tern(&format!("{th} > {}", num(range.max)), &num(s_hi), &dpoly),
    );
    (lmt, slope)
}

/// A deck under construction: element lines, each with its comment.
struct Deck {
    text: String,
}

impl Deck {
    fn comment(&mut self, c: &str) {
        for line in c.lines() {
            let _ = writeln!(self.text, "* {line}");
        }
    }

    /// One element with its comment line(s) above it. Long expressions are
    /// continued on `+` lines.
    fn element(&mut self, comment: &str, line: &str) {
        self.comment(comment);
        let _ = writeln!(self.text, "{line}");
    }

    fn blank(&mut self) {
        self.text.push('\n');
    }
}

/// The node names of muscle `key` that the `.control` block writes out.
fn muscle_vectors(key: &str, mode: ControlMode) -> Vec<String> {
    let _ = mode;
    vec![
        format!("v(a_{key})"),
        format!("v(lm_{key})"),
        format!("v(ft_{key})"),
        format!("v(r_{key})"),
        format!("v(lmt_{key})"),
        format!("v(vm_{key})"),
    ]
}

/// The columns of the data file the deck writes, in order: `time`, `theta`,
/// `omega`, then for every enabled muscle `<key>.activation`,
/// `<key>.fiberLength`, `<key>.tendonForce`, `<key>.momentArm`,
/// `<key>.mtuLength`, `<key>.fiberVelocity`.
pub fn data_columns(params: &ModelParams) -> Vec<String> {
    let mut cols = vec!["time".to_string(), "theta".into(), "omega".into()];
    for m in params.muscles.iter().filter(|m| m.enabled) {
        for q in [
            "activation",
            "fiberLength",
            "tendonForce",
            "momentArm",
            "mtuLength",
            "fiberVelocity",
        ] {
            cols.push(format!("{}.{q}", m.key));
        }
    }
    cols
}

/// Writes the ngspice deck for `params` driven by `inputs`.
///
/// The initial conditions are [`initial_state`] for the inputs' values at
/// t = 0, so the deck and the FMU start from the same state.
pub fn write_deck(
    params: &ModelParams,
    inputs: &InputSignals,
    opts: &DeckOptions,
) -> Result<String, NetlistError> {
    params
        .validate()
        .map_err(|e| NetlistError(format!("invalid parameters: {e}")))?;
    if inputs.excitation.len() != params.muscles.len() {
        return Err(NetlistError(format!(
            "{} excitation signals for {} muscles",
            inputs.excitation.len(),
            params.muscles.len()
        )));
    }
    for (m, s) in params.muscles.iter().zip(&inputs.excitation) {
        s.check(&format!("{}.excitation", m.key), opts.step_ramp)?;
    }
    inputs
        .external_moment
        .check("ankle.externalMoment", opts.step_ramp)?;
    if !(opts.stop_time > 0.0 && opts.output_step > 0.0 && opts.max_step > 0.0) {
        return Err(NetlistError(
            "stop time, output step and maximum step must be > 0".into(),
        ));
    }
    if params
        .muscles
        .iter()
        .any(|m| !m.key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'))
    {
        return Err(NetlistError(
            "muscle keys must be ASCII letters, digits and '_' to serve as node names".into(),
        ));
    }

    let mode = params.control_mode;
    let (y0, _) = initial_state(params, &inputs.initial_excitation());
    let k = &params.constants;
    let mut d = Deck {
        text: String::new(),
    };

    let mode_name = match mode {
        ControlMode::Musculotendon => "1 (musculotendon-controlled, elastic tendon, MODEL.md 7)",
        ControlMode::FiberLength => "2 (fiber-length-controlled, rigid tendon, MODEL.md 8)",
    };
    let _ = writeln!(
        d.text,
        "ankle-fmu: the muscle-driven ankle as an electrical network"
    );
    d.comment(&format!(
        "Written by ankle-netlist (ankle-fmu {}) from the model's parameters.\n\
         Control mode {mode_name}.\n\
         Force-current analogy (MODEL.md 9): angular velocity = node voltage [V = rad/s],\n\
         moment = current [A = N*m], moment of inertia = capacitance [F = kg*m^2].\n\
         Integrator nodes: a 1 F capacitor charged by a current equal to a state's rate\n\
         has the state as its voltage (theta in rad, activation in 1, fiber length in m).\n\
         Algebraic nodes (B voltage sources) carry intermediate quantities in SI units.\n\
         Run: ngspice -b <this file>; results go to '{}' (columns: {}).",
        env!("CARGO_PKG_VERSION"),
        opts.data_file,
        data_columns(params).join(" ")
    ));
    d.blank();

    // ---- the joint (MODEL.md 9) ----
    d.comment("==== the joint node w: angular velocity omega [rad/s] (MODEL.md 9) ====");
    d.element(
        &format!(
            "foot inertia I = {} kg*m^2 as capacitor C = I; IC = omega(0). KCL at w:\n\
             I*domega/dt = sum_i r_i*FT_i + M_ext (MODEL.md 9)",
            params.foot_inertia
        ),
        &format!("Cw w 0 {} IC={}", num(params.foot_inertia), num(y0[OMEGA])),
    );
    let ext = &inputs.external_moment;
    let ext_src = if ext.times.len() == 1 {
        format!("DC {}", num(ext.values[0]))
    } else {
        pwl(ext, opts.step_ramp)
    };
    d.element(
        "external moment M_ext on the foot [N*m], dorsiflexion positive: current into w",
        &format!("Iext 0 w {ext_src}"),
    );
    d.element(
        "ankle angle theta [rad]: integrator dtheta/dt = omega (MODEL.md 9):\n\
         VCCS with gain 1 S feeds V(w) into a 1 F capacitor",
        "Gtheta 0 theta w 0 1",
    );
    d.element(
        "integrating capacitor of theta, IC = theta(0)",
        &format!("Ctheta theta 0 1 IC={}", num(y0[THETA])),
    );
    d.blank();

    let h_fv0 = force_velocity_at_rest();
    for (i, m) in params.muscles.iter().enumerate() {
        let key = &m.key;
        if !m.enabled {
            d.comment(&format!(
                "==== muscle {key}: disabled, removed from the network (exerts nothing) ===="
            ));
            d.blank();
            continue;
        }
        let f0 = m.max_isometric_force;
        let l0 = m.optimal_fiber_length;
        let lts = m.tendon_slack_length;
        let geo = FiberGeometry::of(m);
        let h = geo.thickness;
        let lmmin = geo.min_length;
        let v0 = k.vmax * l0;
        d.comment(&format!(
            "==== muscle {key}: F0 = {f0} N, L0 = {l0} m, lts = {lts} m, alpha0 = {} deg,\n\
             h = L0*sin(alpha0) = {h:e} m, LMmin = h/sin(89 deg) = {lmmin:e} m, v0 = vmax*L0 = {v0} m/s ====",
            m.optimal_pennation_angle.to_degrees()
        ));

        // Excitation and activation (MODEL.md 4).
        d.element(
            &format!("excitation u of {key} (normalized EMG, the FMU input {key}.excitation), PWL"),
            &format!(
                "Vu_{key} u_{key} 0 {}",
                pwl(&inputs.excitation[i], opts.step_ramp)
            ),
        );
        let u = format!("min(max(v(u_{key}), 0), 1)");
        d.element(
            &format!(
                "activation dynamics (MODEL.md 4): da/dt = (u - (beta + (1 - beta)*u)*a)/Tact,\n\
                 beta = {}, Tact = {} s; u clamped to [0, 1] as the FMU clamps its input",
                k.beta, k.t_act
            ),
            &format!(
                "Ba_{key} 0 a_{key} I=({u} - ({} + {}*{u})*v(a_{key}))/{}",
                num(k.beta),
                num(1.0 - k.beta),
                num(k.t_act)
            ),
        );
        d.element(
            &format!(
                "integrating capacitor of the activation a, IC = a(0) = {:.12} (MODEL.md 10)",
                y0[activation_index(i)]
            ),
            &format!("Ca_{key} a_{key} 0 1 IC={}", num(y0[activation_index(i)])),
        );

        // Path (MODEL.md 3).
        let (lmt, slope) = path_expressions(m, &params.angle_range, "v(theta)");
        d.element(
            &format!(
                "musculotendon length lMT(theta) [m]: quartic path on [{}, {}] rad,\n\
                 continued linearly with the edge's value and slope outside it (MODEL.md 3)",
                params.angle_range.min, params.angle_range.max
            ),
            &format!("Blmt_{key} lmt_{key} 0 V={lmt}"),
        );
        d.element(
            "moment arm r = -dlMT/dtheta [m] (MODEL.md 3), constant outside the fitted range",
            &format!("Br_{key} r_{key} 0 V=-({slope})"),
        );

        let lm = format!("v(lm_{key})");
        let cos = format!("v(ca_{key})");
        match mode {
            ControlMode::Musculotendon => {
                d.element(
                    &format!(
                        "fiber length LM [m]: the tendon inductor's state. Its integrator is fed\n\
                         dLM/dt from Bvm_{key}, except that the fiber rests at LMmin while it\n\
                         would shorten further (MODEL.md 6)"
                    ),
                    &format!(
                        "Blm_{key} 0 lm_{key} I={}",
                        tern(
                            &format!("{lm} <= {}", num(lmmin)),
                            &format!("max(v(vm_{key}), 0)"),
                            &format!("v(vm_{key})")
                        )
                    ),
                );
                d.element(
                    &format!(
                        "integrating capacitor of LM, IC = LM(0) = {:.15e} m (static equilibrium, MODEL.md 10)",
                        y0[fiber_length_index(i)]
                    ),
                    &format!(
                        "Clm_{key} lm_{key} 0 1 IC={}",
                        num(y0[fiber_length_index(i)])
                    ),
                );
                d.element(
                    "cos(alpha) = sqrt(1 - (h/LM)^2), constant thickness (MODEL.md 6)",
                    &format!(
                        "Bca_{key} ca_{key} 0 V=sqrt(max(1 - ({h}/max({lm}, {h}))*({h}/max({lm}, {h})), 0))",
                        h = num(h)
                    ),
                );
                d.element(
                    "tendon strain eps = (lT - lts)/lts with lT = lMT - LM*cos(alpha) (MODEL.md 6);\n\
                     eps*lts is the tendon inductor's flux (its elongation)",
                    &format!(
                        "Beps_{key} eps_{key} 0 V=(v(lmt_{key}) - {lm}*{cos} - {lts})/{lts}",
                        lts = num(lts)
                    ),
                );
                d.element(
                    "tendon force FT = F0*ft(eps) [N], Zajac (MODEL.md 6): the nonlinear\n\
                     inductor's current as a function of its flux",
                    &format!(
                        "Bft_{key} ft_{key} 0 V={}*{}",
                        num(f0),
                        tendon_curve(&format!("v(eps_{key})"))
                    ),
                );
            }
            ControlMode::FiberLength => {
                let thr = lmmin * MAX_PENNATION.cos();
                let al = format!("v(al_{key})");
                d.element(
                    "fiber projection on the line of action lMT - lts (rigid tendon, MODEL.md 8)",
                    &format!("Bal_{key} al_{key} 0 V=v(lmt_{key}) - {}", num(lts)),
                );
                d.element(
                    &format!(
                        "fiber length LM = sqrt((lMT - lts)^2 + h^2) [m], or LMmin when\n\
                         lMT - lts < LMmin*cos(89 deg) = {thr:e} m (the fiber rests, MODEL.md 8)"
                    ),
                    &format!(
                        "Blm_{key} lm_{key} 0 V={}",
                        tern(
                            &format!("{al} < {}", num(thr)),
                            &num(lmmin),
                            &format!("sqrt({al}*{al} + {})", num(h * h))
                        )
                    ),
                );
                d.element(
                    "cos(alpha) = (lMT - lts)/LM, or cos(89 deg) at rest (MODEL.md 8)",
                    &format!(
                        "Bca_{key} ca_{key} 0 V={}",
                        tern(
                            &format!("{al} < {}", num(thr)),
                            &num(MAX_PENNATION.cos()),
                            &format!("{al}/max({lm}, {})", num(h))
                        )
                    ),
                );
                d.element(
                    "fiber velocity vM = cos(alpha)*vMT, vMT = -r*omega [m/s], 0 at rest (MODEL.md 8)",
                    &format!(
                        "Bvm_{key} vm_{key} 0 V={}",
                        tern(
                            &format!("{al} < {}", num(thr)),
                            "0",
                            &format!("-{cos}*v(r_{key})*v(w)")
                        )
                    ),
                );
            }
        }
        d.element(
            &format!(
                "active force-length fl(l) = max(0, 1 - ((l - 1)/width)^2), l = LM/L0,\n\
                 width = {} (MODEL.md 5)",
                k.width
            ),
            &format!(
                "Bfl_{key} fl_{key} 0 V=max(0, 1 - ({lm}/{l0} - 1)*({lm}/{l0} - 1)/{w2})",
                l0 = num(l0),
                w2 = num(k.width * k.width)
            ),
        );
        d.element(
            "passive force-length fpe(l) = exp(10*(l - 1))/exp(5) (MODEL.md 5)",
            &format!(
                "Bfpe_{key} fpe_{key} 0 V=exp(10*({lm}/{l0} - 1) - 5)",
                l0 = num(l0)
            ),
        );
        match mode {
            ControlMode::Musculotendon => {
                let afl = format!("v(a_{key})*v(fl_{key})");
                d.element(
                    "force-velocity argument f = (FT/(F0*cos(alpha)) - fpe)/(a*fl), 0.01 when\n\
                     a*fl < 1e-6, clamped to [0.01, 1.79] (the thesis's guard, MODEL.md 7)",
                    &format!(
                        "Bf_{key} f_{key} 0 V=min(max({}, 0.01), 1.79)",
                        tern(
                            &format!("{afl} < 1e-6"),
                            "0.01",
                            &format!(
                                "(v(ft_{key})/({}*max({cos}, 1e-9)) - v(fpe_{key}))/max({afl}, 1e-6)",
                                num(f0)
                            )
                        )
                    ),
                );
                d.element(
                    "fiber velocity dLM/dt = fv^-1(f) = v0*(0.18*ln(f/(1.8 - f)) - 0.04) [m/s],\n\
                     Thelen's inverse, lengthening positive (MODEL.md 5, 7)",
                    &format!(
                        "Bvm_{key} vm_{key} 0 V={}*(0.18*ln(max(v(f_{key}), 0.01)/(1.8 - min(v(f_{key}), 1.79))) - 0.04)",
                        num(v0)
                    ),
                );
                d.comment(&format!(
                    "(active fiber force = a*fl*fv*F0 with fv = f, or fv(0) = {h_fv0:.6} at rest;\n\
                     FT = (active + passive)*cos(alpha) where no clamp acts, MODEL.md 7)"
                ));
            }
            ControlMode::FiberLength => {
                let g = k.gunther();
                let q = format!("v(a_{key})");
                let v = format!("v(vm_{key})");
                let fl = format!("v(fl_{key})");
                d.element(
                    "Guenther's Factor(q) = 1 for q > 0.3, else q/0.3, q = a (MODEL.md 5)",
                    &format!(
                        "Bfac_{key} fac_{key} 0 V={}",
                        tern(&format!("{q} > 0.3"), "1", &format!("{q}/0.3"))
                    ),
                );
                d.element(
                    "Hill's A = Arel*fl for LM >= L0, else Arel (MODEL.md 5)",
                    &format!(
                        "Bah_{key} ah_{key} 0 V={}",
                        tern(
                            &format!("{lm} >= {}", num(l0)),
                            &format!("{}*{fl}", num(g.arel)),
                            &num(g.arel)
                        )
                    ),
                );
                d.element(
                    "Brel*Factor*L0 [m/s] (MODEL.md 5)",
                    &format!("Bbv_{key} bv_{key} 0 V=v(fac_{key})*{}", num(g.brel * l0)),
                );
                let bv = format!("v(bv_{key})");
                let ah = format!("v(ah_{key})");
                // Concentric: -q*F0*(A*v + fl*bv)/(v - bv), clamped at >= 0;
                // v - bv < 0 for q > 0, and the 0/0 at q = 0, v = 0 gives 0.
                let conc = format!(
                    "max(0, -{q}*{f0}*({ah}*{v} + {fl}*{bv})/min({v} - {bv}, -1e-30))",
                    f0 = num(f0)
                );
                // Eccentric: q*F0*(C2 + C1/(C3 + v)), C2 = fl*Fecc,
                // C4 = C2 - fl, C3 = C4*bv/(S*(fl + A)), C1 = -C4*C3.
                let c4 = format!("({fl}*{})", num(g.fecc - 1.0));
                let c3 = format!("({c4}*{bv}/({}*max({fl} + {ah}, 1e-30)))", num(g.s));
                let ecc = format!(
                    "{q}*{f0}*({fl}*{fecc} - {c4}*{c3}/({c3} + {v}))",
                    f0 = num(f0),
                    fecc = num(g.fecc)
                );
                d.element(
                    "contractile force Fce [N], Guenther (MODEL.md 5): concentric for vM <= 0\n\
                     (clamped at >= 0), eccentric for vM > 0; the 0/0 limits are 0",
                    &format!(
                        "Bfce_{key} fce_{key} 0 V={}",
                        tern(&format!("{v} <= 0"), &conc, &ecc)
                    ),
                );
                d.element(
                    "tendon force FT = (Fce + F0*fpe)*cos(alpha) [N] (rigid tendon, MODEL.md 8)",
                    &format!(
                        "Bft_{key} ft_{key} 0 V=(v(fce_{key}) + {}*v(fpe_{key}))*{cos}",
                        num(f0)
                    ),
                );
            }
        }
        d.element(
            &format!(
                "muscle moment r*FT [N*m]: current source into the joint node w (MODEL.md 9){}",
                if mode == ControlMode::FiberLength {
                    ";\nit depends on V(w) through vM: a nonlinear conductance (damper)"
                } else {
                    ""
                }
            ),
            &format!("Bm_{key} 0 w I=v(r_{key})*v(ft_{key})"),
        );
        d.blank();
    }

    // ---- analysis ----
    d.comment("==== analysis ====");
    d.element(
        "tolerances for accuracy (tight RELTOL, strict truncation-error control with TRTOL = 1);\n\
         interp: the data file has one row per output step",
        &format!(
            ".options reltol={} abstol={} vntol={} chgtol={} trtol={} method={} maxord={} interp",
            num(opts.reltol),
            num(opts.abstol),
            num(opts.vntol),
            num(opts.chgtol),
            num(opts.trtol),
            opts.method,
            opts.max_order
        ),
    );
    d.element(
        "transient from the initial conditions (uic: the capacitors' IC= values are the\n\
         model's initial state; no operating point is solved)",
        &format!(
            ".tran {} {} 0 {} uic",
            num(opts.output_step),
            num(opts.stop_time),
            num(opts.max_step)
        ),
    );
    let mut vecs = vec!["v(theta)".to_string(), "v(w)".into()];
    for m in params.muscles.iter().filter(|m| m.enabled) {
        vecs.extend(muscle_vectors(&m.key, mode));
    }
    d.comment(&format!(
        "run the transient and write time and the vectors to {} (one header line of names)",
        opts.data_file
    ));
    let _ = writeln!(d.text, ".control");
    let _ = writeln!(d.text, "set wr_singlescale");
    let _ = writeln!(d.text, "set wr_vecnames");
    let _ = writeln!(d.text, "set numdgt=16");
    let _ = writeln!(d.text, "run");
    let _ = writeln!(d.text, "wrdata {} {}", opts.data_file, vecs.join(" "));
    // Without `quit`, `ngspice -b` exits with status 1 ("no simulations
    // run") because the analysis runs inside .control.
    let _ = writeln!(d.text, "quit 0");
    let _ = writeln!(d.text, ".endc");
    let _ = writeln!(d.text, ".end");
    Ok(d.text)
}

/// Zajac's ft(eps) as an expression (MODEL.md 6).
fn tendon_curve(eps: &str) -> String {
    tern(
        &format!("{eps} <= 0"),
        "0",
        &tern(
            &format!("{eps} < {}", num(TOE_STRAIN)),
            &format!("1480.3*{eps}*{eps}"),
            &format!("37.5*{eps} - 0.2375"),
        ),
    )
}

/// A PWL source specification for a signal.
fn pwl(s: &Signal, ramp: f64) -> String {
    let pts: Vec<String> = s
        .pwl_points(ramp)
        .iter()
        .map(|(t, v)| format!("{} {}", num(*t), num(*v)))
        .collect();
    format!("PWL({})", pts.join(" "))
}

/// The thesis's reference scenarios (MODEL.md 11) as parameters and input
/// signals: case 1 is the soleus alone (the other muscles disabled) with
/// u = 0.01 before 0.05 s and 1 from 0.05 s on; case 2 is soleus, gasmed and
/// gaslat at 0.02 and tibialis anterior at 1 from t = 0.
pub fn thesis_case(
    case: u32,
    mode: ControlMode,
) -> Result<(ModelParams, InputSignals), NetlistError> {
    let mut p = ModelParams {
        control_mode: mode,
        ..ModelParams::default()
    };
    let excitation = match case {
        1 => p
            .muscles
            .iter_mut()
            .map(|m| {
                if m.key == "soleus" {
                    Signal {
                        times: vec![0.0, 0.05, 0.05, 0.2],
                        values: vec![0.01, 0.01, 1.0, 1.0],
                    }
                } else {
                    m.enabled = false;
                    Signal::constant(0.01)
                }
            })
            .collect(),
        2 => p
            .muscles
            .iter()
            .map(|m| Signal::constant(if m.key == "tibant" { 1.0 } else { 0.02 }))
            .collect(),
        _ => return Err(NetlistError(format!("no thesis case {case} (1 or 2)"))),
    };
    Ok((
        p,
        InputSignals {
            excitation,
            external_moment: Signal::constant(0.0),
        },
    ))
}

/// Reads input signals from an fmpy-style CSV file: a `time` column, a
/// `<key>.excitation` column per muscle and optionally `ankle.externalMoment`
/// (0 when absent). A disabled muscle's column may be missing. A time given
/// twice is a discontinuity (see [`Signal`]).
pub fn read_inputs_csv(text: &str, params: &ModelParams) -> Result<InputSignals, NetlistError> {
    let mut lines = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'));
    let header: Vec<&str> = lines
        .next()
        .ok_or_else(|| NetlistError("empty CSV file".into()))?
        .split(',')
        .map(|s| s.trim().trim_matches('"'))
        .collect();
    let col = |name: &str| header.iter().position(|h| *h == name);
    let t_col = col("time").ok_or_else(|| NetlistError("CSV has no 'time' column".into()))?;
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for (n, line) in lines.enumerate() {
        let row: Result<Vec<f64>, _> = line.split(',').map(|s| s.trim().parse::<f64>()).collect();
        let row = row.map_err(|e| NetlistError(format!("CSV data row {}: {e}", n + 1)))?;
        if row.len() != header.len() {
            return Err(NetlistError(format!(
                "CSV data row {} has {} fields, the header {}",
                n + 1,
                row.len(),
                header.len()
            )));
        }
        rows.push(row);
    }
    if rows.is_empty() {
        return Err(NetlistError("CSV file has no data rows".into()));
    }
    let times: Vec<f64> = rows.iter().map(|r| r[t_col]).collect();
    let signal = |c: usize| Signal {
        times: times.clone(),
        values: rows.iter().map(|r| r[c]).collect(),
    };
    let mut excitation = Vec::with_capacity(params.muscles.len());
    for m in &params.muscles {
        let name = format!("{}.excitation", m.key);
        match col(&name) {
            Some(c) => excitation.push(signal(c)),
            None if !m.enabled => excitation.push(Signal::constant(0.0)),
            None => return Err(NetlistError(format!("CSV has no '{name}' column"))),
        }
    }
    let external_moment = col("ankle.externalMoment")
        .map(signal)
        .unwrap_or_else(|| Signal::constant(0.0));
    Ok(InputSignals {
        excitation,
        external_moment,
    })
}
