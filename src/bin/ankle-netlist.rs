//! ankle-netlist: writes the ankle model as an ngspice deck (see
//! `ankle::netlist` and docs/circuit.md).
//!
//!     cargo run --bin ankle-netlist -- --case 2 > ankle.cir
//!     ngspice -b ankle.cir            # writes ankle.data
//!
//! Parameters are the FMU's variables, set by name as in modelDescription.xml
//! (`--set soleus.maxIsometricForce=3000`, `--set controlMode=2`), so the deck
//! is the model the FMU would run with those start values.

use ankle::fmu::access::Value;
use ankle::model::params::{ControlMode, ModelParams};
use ankle::netlist::{read_inputs_csv, thesis_case, write_deck, DeckOptions};
use ankle::simulation::Simulation;
use ankle::variables::{by_name, VarType};
use std::process::ExitCode;

const USAGE: &str = "\
usage: ankle-netlist [--case 1|2] [--mode 1|2] [--csv FILE] [--set NAME=VALUE]...
                     [--stop-time S] [--output-step S] [--max-step S] [--reltol X]
                     [--method gear|trap] [--data-file FILE] [-o FILE]

Writes the muscle-driven ankle as a self-contained ngspice deck (stdout by default).

  --case N         the thesis's reference scenario N (MODEL.md 11): its muscles
                   (case 1: soleus alone) and, unless --csv is given, its inputs
  --mode N         control mode: 1 musculotendon-controlled (default), 2 fiber-length
  --csv FILE       input signals: time, <muscle>.excitation..., [ankle.externalMoment]
                   (fmpy's format; a repeated time is a step)
  --set NAME=VAL   an FMU parameter by its modelDescription name (repeatable),
                   applied after --case and --mode
  --stop-time S    end of the transient (default 0.2)
  --output-step S  rows of the data file (default 1e-3)
  --max-step S     largest internal time step (default 1e-4)
  --reltol X       ngspice RELTOL (default 1e-8)
  --method M       gear (default) or trap
  --data-file F    the file the deck's wrdata writes (default ankle.data)
  -o FILE          write the deck to FILE instead of stdout";

fn parse_value(ty: VarType, s: &str) -> Result<Value, String> {
    match ty {
        VarType::Real => s
            .parse::<f64>()
            .map(Value::Real)
            .map_err(|e| format!("'{s}': {e}")),
        VarType::Integer => s
            .parse::<i32>()
            .map(Value::Integer)
            .map_err(|e| format!("'{s}': {e}")),
        VarType::Boolean => match s {
            "true" | "1" => Ok(Value::Boolean(true)),
            "false" | "0" => Ok(Value::Boolean(false)),
            _ => Err(format!("'{s}' is not true/false")),
        },
        VarType::String => Err("String variables cannot be set".into()),
    }
}

fn run() -> Result<(), String> {
    let mut args = std::env::args().skip(1);
    let mut case: Option<u32> = None;
    let mut mode = ControlMode::Musculotendon;
    let mut csv: Option<String> = None;
    let mut sets: Vec<(String, String)> = Vec::new();
    let mut opts = DeckOptions::default();
    let mut out: Option<String> = None;
    while let Some(a) = args.next() {
        let mut val = |name: &str| args.next().ok_or(format!("{name} needs a value"));
        let number = |s: String| s.parse::<f64>().map_err(|e| format!("'{s}': {e}"));
        match a.as_str() {
            "-h" | "--help" => {
                println!("{USAGE}");
                return Ok(());
            }
            "--case" => case = Some(val("--case")?.parse().map_err(|e| format!("--case: {e}"))?),
            "--mode" => {
                let m: i32 = val("--mode")?.parse().map_err(|e| format!("--mode: {e}"))?;
                mode = ControlMode::try_from(m).map_err(|m| format!("--mode {m}: 1 or 2"))?;
            }
            "--csv" => csv = Some(val("--csv")?),
            "--set" => {
                let s = val("--set")?;
                let (n, v) = s
                    .split_once('=')
                    .ok_or(format!("--set {s}: expected NAME=VALUE"))?;
                sets.push((n.to_string(), v.to_string()));
            }
            "--stop-time" => opts.stop_time = number(val(&a)?)?,
            "--output-step" => opts.output_step = number(val(&a)?)?,
            "--max-step" => opts.max_step = number(val(&a)?)?,
            "--reltol" => opts.reltol = number(val(&a)?)?,
            "--method" => opts.method = val(&a)?,
            "--data-file" => opts.data_file = val(&a)?,
            "-o" => out = Some(val(&a)?),
            _ => return Err(format!("unknown argument '{a}'\n\n{USAGE}")),
        }
    }
    if !matches!(opts.method.as_str(), "gear" | "trap") {
        return Err(format!("--method {}: gear or trap", opts.method));
    }
    let (params, case_inputs) = match case {
        Some(c) => {
            let (p, i) = thesis_case(c, mode).map_err(|e| e.to_string())?;
            (p, Some(i))
        }
        None => (
            ModelParams {
                control_mode: mode,
                ..ModelParams::default()
            },
            None,
        ),
    };
    // Parameters by FMU name, through the FMU's own setter.
    let mut sim = Simulation::new(params);
    for (name, v) in &sets {
        let info = by_name(name).ok_or(format!("--set: no variable '{name}'"))?;
        let value = parse_value(info.ty, v).map_err(|e| format!("--set {name}: {e}"))?;
        sim.set(info.var, value)
            .map_err(|e| format!("--set {name}={v}: {e:?}"))?;
    }
    let params = sim.params().clone();
    let inputs = match (&csv, case_inputs) {
        (Some(path), _) => {
            let text = std::fs::read_to_string(path).map_err(|e| format!("--csv {path}: {e}"))?;
            read_inputs_csv(&text, &params).map_err(|e| format!("--csv {path}: {e}"))?
        }
        (None, Some(i)) => i,
        (None, None) => return Err("give --case N or --csv FILE for the inputs".into()),
    };
    let deck = write_deck(&params, &inputs, &opts).map_err(|e| e.to_string())?;
    match out {
        Some(path) => std::fs::write(&path, deck).map_err(|e| format!("-o {path}: {e}"))?,
        None => print!("{deck}"),
    }
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("ankle-netlist: error: {e}");
            ExitCode::FAILURE
        }
    }
}
