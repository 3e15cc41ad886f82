//! Tests of the SPICE netlist writer (`ankle::netlist`, issue 7): the deck
//! carries the model's initial state and parameters exactly, the inputs'
//! discontinuities become ramps with the step's integral, and, where ngspice
//! is installed, the deck simulates to the Rust model's trajectory.

use ankle::model::init::initial_state;
use ankle::model::params::ControlMode;
use ankle::model::system::{activation_index, fiber_length_index, THETA};
use ankle::netlist::{
    data_columns, num, read_inputs_csv, thesis_case, write_deck, DeckOptions, InputSignals, Signal,
};
use ankle::simulation::Simulation;
use std::path::Path;
use std::process::Command;

/// The value after `IC=` on the element line starting with `prefix`.
fn ic_of(deck: &str, prefix: &str) -> f64 {
    let line = deck
        .lines()
        .find(|l| l.starts_with(prefix))
        .unwrap_or_else(|| panic!("no element {prefix}"));
    line.split("IC=").nth(1).unwrap().trim().parse().unwrap()
}

#[test]
fn numbers_round_trip_and_negatives_are_parenthesized() {
    for x in [
        0.29139751683288073,
        -0.007806019569823896,
        3549.0,
        1e-300,
        0.0,
    ] {
        let s = num(x);
        let inner = s.trim_start_matches('(').trim_end_matches(')');
        assert_eq!(inner.parse::<f64>().unwrap(), x, "{s}");
        assert_eq!(s.starts_with('('), x < 0.0);
    }
}

#[test]
fn initial_conditions_are_the_models_initial_state() {
    for mode in [ControlMode::Musculotendon, ControlMode::FiberLength] {
        let (p, inputs) = thesis_case(2, mode).unwrap();
        let deck = write_deck(&p, &inputs, &DeckOptions::default()).unwrap();
        let (y0, _) = initial_state(&p, &inputs.initial_excitation());
        assert_eq!(ic_of(&deck, "Ctheta "), y0[THETA]);
        for (i, m) in p.muscles.iter().enumerate() {
            assert_eq!(
                ic_of(&deck, &format!("Ca_{} ", m.key)),
                y0[activation_index(i)]
            );
            let clm = format!("Clm_{} ", m.key);
            match mode {
                ControlMode::Musculotendon => {
                    assert_eq!(ic_of(&deck, &clm), y0[fiber_length_index(i)])
                }
                // Mode 2: the fiber follows the joint, no integrator.
                ControlMode::FiberLength => assert!(!deck.contains(&clm)),
            }
        }
    }
}

#[test]
fn disabled_muscles_are_out_of_the_network() {
    let (p, inputs) = thesis_case(1, ControlMode::Musculotendon).unwrap();
    let deck = write_deck(&p, &inputs, &DeckOptions::default()).unwrap();
    assert!(deck.contains("Bm_soleus 0 w I="));
    for key in ["gasmed", "gaslat", "tibant"] {
        assert!(!deck.contains(&format!("_{key} ")), "{key} has elements");
        assert!(deck.contains(&format!("muscle {key}: disabled")));
    }
    assert_eq!(data_columns(&p).len(), 3 + 6);
}

#[test]
fn every_element_has_a_comment_and_the_parameters_appear_exactly() {
    let (p, inputs) = thesis_case(2, ControlMode::FiberLength).unwrap();
    let deck = write_deck(&p, &inputs, &DeckOptions::default()).unwrap();
    let lines: Vec<&str> = deck
        .lines()
        .skip(1)
        .take_while(|l| *l != ".control")
        .collect();
    for (i, l) in lines.iter().enumerate() {
        if l.starts_with(|c: char| c.is_ascii_alphabetic() || c == '.') {
            assert!(i > 0 && lines[i - 1].starts_with('*'), "uncommented: {l}");
        }
    }
    assert!(deck.contains(&format!("Cw w 0 {} ", num(p.foot_inertia))));
    for m in &p.muscles {
        for c in m.path.coefficients.iter().skip(1) {
            assert!(deck.contains(&num(*c)), "{}: coefficient {c}", m.key);
        }
        assert!(deck.contains(&format!("Bfce_{} ", m.key)));
    }
}

#[test]
fn a_repeated_time_becomes_a_centred_ramp() {
    let s = Signal {
        times: vec![0.0, 0.05, 0.05, 0.2],
        values: vec![0.01, 0.01, 1.0, 1.0],
    };
    assert_eq!(s.value_at(0.05 - 1e-12), 0.01);
    assert_eq!(s.value_at(0.05), 1.0);
    assert_eq!(s.value_at(0.3), 1.0);
    let pts = s.pwl_points(1e-9);
    assert_eq!(
        pts,
        vec![
            (0.0, 0.01),
            (0.05 - 0.5e-9, 0.01),
            (0.05 + 0.5e-9, 1.0),
            (0.2, 1.0)
        ]
    );
}

#[test]
fn the_case_files_give_the_builtin_cases() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for case in [1, 2] {
        let (p, builtin) = thesis_case(case, ControlMode::Musculotendon).unwrap();
        let text = std::fs::read_to_string(root.join(format!("data/case{case}.csv"))).unwrap();
        let read = read_inputs_csv(&text, &p).unwrap();
        for t in [0.0, 0.01, 0.0499, 0.05, 0.1, 0.2, 0.25] {
            for (i, m) in p.muscles.iter().enumerate().filter(|(_, m)| m.enabled) {
                assert_eq!(
                    read.excitation[i].value_at(t),
                    builtin.excitation[i].value_at(t),
                    "case {case}, {} at {t}",
                    m.key
                );
            }
        }
    }
}

#[test]
fn bad_inputs_are_refused() {
    let (p, mut inputs) = thesis_case(2, ControlMode::Musculotendon).unwrap();
    inputs.excitation[0] = Signal {
        times: vec![0.0, 0.1, 0.05],
        values: vec![0.0, 1.0, 1.0],
    };
    assert!(write_deck(&p, &inputs, &DeckOptions::default()).is_err());
    let short = InputSignals {
        excitation: vec![Signal::constant(0.0)],
        external_moment: Signal::constant(0.0),
    };
    assert!(write_deck(&p, &short, &DeckOptions::default()).is_err());
    assert!(read_inputs_csv("time,soleus.excitation\n0,1\n", &p).is_err());
}

/// The Rust model at relative tolerance 1e-8 on the 1 ms grid: (t, theta,
/// tendon forces of the enabled muscles).
fn rust_run(case: u32, mode: ControlMode) -> Vec<(f64, f64, Vec<f64>)> {
    let (p, inputs) = thesis_case(case, mode).unwrap();
    let mut sim = Simulation::new(p.clone());
    sim.set_tolerance(1e-8);
    for (i, s) in inputs.excitation.iter().enumerate() {
        sim.set_excitation(i, s.value_at(0.0));
    }
    sim.initialize(0.0).unwrap();
    let mut out = Vec::new();
    for n in 0..200 {
        let t = n as f64 * 1e-3;
        // The FMU's semantics: the input at a communication point holds
        // through the step.
        for (i, s) in inputs.excitation.iter().enumerate() {
            sim.set_excitation(i, s.value_at(t));
        }
        sim.step_to(t, (n + 1) as f64 * 1e-3).unwrap();
        let o = sim.outputs();
        let ft = p
            .muscles
            .iter()
            .zip(&o.muscles)
            .filter(|(m, _)| m.enabled)
            .map(|(_, mo)| mo.tendon_force)
            .collect();
        out.push(((n + 1) as f64 * 1e-3, o.joint.angle, ft));
    }
    out
}

/// Where ngspice is installed: the deck against the Rust model (the Python
/// test in tests/circuit compares against the packed FMU through fmpy).
#[test]
fn ngspice_runs_the_deck_to_the_rust_trajectory() {
    if Command::new("ngspice").arg("--version").output().is_err() {
        eprintln!("ngspice not installed: skipping the ngspice comparison");
        return;
    }
    let dir = std::env::temp_dir().join(format!("ankle-netlist-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (case, mode) in [
        (2, ControlMode::Musculotendon),
        (1, ControlMode::Musculotendon),
        (1, ControlMode::FiberLength),
    ] {
        let (p, inputs) = thesis_case(case, mode).unwrap();
        let opts = DeckOptions {
            data_file: format!("case{case}_{}.data", mode as i32),
            ..DeckOptions::default()
        };
        let deck = write_deck(&p, &inputs, &opts).unwrap();
        let cir = dir.join(format!("case{case}_{}.cir", mode as i32));
        std::fs::write(&cir, deck).unwrap();
        let status = Command::new("ngspice")
            .arg("-b")
            .arg(&cir)
            .current_dir(&dir)
            .output()
            .unwrap();
        assert!(status.status.success(), "ngspice failed on {cir:?}");
        let text = std::fs::read_to_string(dir.join(&opts.data_file)).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split_whitespace().collect();
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
            .collect();
        let rust = rust_run(case, mode);
        assert_eq!(rows.len(), rust.len());
        let enabled: Vec<_> = p.muscles.iter().filter(|m| m.enabled).collect();
        let (mut worst_angle, mut worst_force) = (0.0f64, 0.0f64);
        for (row, (t, theta, ft)) in rows.iter().zip(&rust) {
            assert!((row[0] - t).abs() < 1e-12);
            let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
            worst_angle = worst_angle.max((row[col("v(theta)")] - theta).abs().to_degrees());
            for (m, f) in enabled.iter().zip(ft) {
                let d = (row[col(&format!("v(ft_{})", m.key))] - f).abs();
                worst_force = worst_force.max(d / m.max_isometric_force);
            }
        }
        eprintln!("case {case} mode {}: max angle diff {worst_angle:.2e} deg, max tendon force diff {worst_force:.2e} F0", mode as i32);
        assert!(worst_angle < 0.01, "case {case}: {worst_angle} deg");
        assert!(worst_force < 1e-3, "case {case}: {worst_force} F0");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
