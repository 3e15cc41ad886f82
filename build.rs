//! Reads `modelDescription.xml`, the single source of truth for the FMU's
//! variables, checks it, and generates the Rust variable table
//! (`$OUT_DIR/variables.rs`): one enum variant per variable, so a variable
//! added to the XML and not handled in Rust fails the build at the
//! exhaustive `match` that maps variables to the model, and a variable
//! handled in Rust but missing from the XML fails it at the unknown variant.
//!
//! Variables named `<key>.<field>` belong to a muscle when the XML declares a
//! `<key>.excitation`; every muscle must have the same fields, which become
//! one `MuscleVar` enum shared by all muscles (muscles are data). All other
//! variables become `GlobalVar` variants.
//!
//! The GUID is derived from the variable list: the build fails, printing the
//! GUID to write into the XML, whenever the list changes and the GUID does not.

use quick_xml::events::Event;
use quick_xml::Reader;
use std::collections::BTreeMap;
use std::fmt::Write as _;

#[derive(Debug, Clone)]
struct Var {
    name: String,
    vr: u32,
    ty: String,
    causality: String,
    variability: String,
    start: Option<String>,
    declared_type: Option<String>,
    /// The 1-based index of the state this variable is the derivative of.
    derivative: Option<usize>,
}

fn attrs(e: &quick_xml::events::BytesStart) -> BTreeMap<String, String> {
    e.attributes()
        .map(|a| {
            let a = a.expect("malformed XML attribute");
            (
                a.key.as_ref().to_string(),
                a.normalized_value(quick_xml::XmlVersion::Implicit1_0)
                    .expect("bad attribute value")
                    .into_owned(),
            )
        })
        .collect()
}

fn camel(s: &str) -> String {
    let mut out = String::new();
    let mut up = true;
    for ch in s.chars() {
        if matches!(ch, '.' | '_' | '[' | ']' | '(' | ')') {
            up = true;
        } else if up {
            out.extend(ch.to_uppercase());
            up = false;
        } else {
            out.push(ch);
        }
    }
    out
}

/// 128-bit FNV-1a, formatted as a UUID: stable across platforms and Rust
/// versions (std's hashers are not), and needs no extra dependency.
fn fnv128_uuid(data: &str) -> String {
    let mut h: u128 = 0x6c62272e07bb014262b821756295c58d;
    let prime: u128 = 0x0000000001000000000000000000013B;
    for b in data.bytes() {
        h ^= b as u128;
        h = h.wrapping_mul(prime);
    }
    let x = format!("{h:032x}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &x[0..8],
        &x[8..12],
        &x[12..16],
        &x[16..20],
        &x[20..32]
    )
}

fn fail(msg: String) -> ! {
    panic!("modelDescription.xml: {msg}");
}

fn main() {
    println!("cargo:rerun-if-changed=modelDescription.xml");
    println!("cargo:rerun-if-changed=build.rs");
    let xml = std::fs::read_to_string("modelDescription.xml").expect("read modelDescription.xml");
    let mut reader = Reader::from_str(&xml);
    let mut vars: Vec<Var> = Vec::new();
    let mut guid = None;
    let mut model_identifier = None;
    let mut current: Option<BTreeMap<String, String>> = None;
    let mut section = String::new();
    let mut me_model_identifier = None;
    let mut event_indicators: Option<usize> = None;
    let mut derivatives_idx: Vec<usize> = Vec::new();
    let mut outputs_idx: Vec<usize> = Vec::new();
    let mut initial_idx: Vec<usize> = Vec::new();
    let mut enum_items: BTreeMap<String, Vec<(String, i64)>> = BTreeMap::new();
    let mut simple_type: Option<String> = None;
    let mut log_categories: Vec<String> = Vec::new();
    loop {
        match reader.read_event() {
            Err(e) => fail(format!("XML error at {}: {e}", reader.buffer_position())),
            Ok(Event::Eof) => break,
            Ok(Event::Start(e)) | Ok(Event::Empty(e)) => {
                let name = e.name().as_ref().to_string();
                let a = attrs(&e);
                match name.as_str() {
                    "fmiModelDescription" => {
                        guid = a.get("guid").cloned();
                        event_indicators = a
                            .get("numberOfEventIndicators")
                            .map(|n| n.parse().expect("numberOfEventIndicators"));
                    }
                    "CoSimulation" => model_identifier = a.get("modelIdentifier").cloned(),
                    "ModelExchange" => me_model_identifier = a.get("modelIdentifier").cloned(),
                    "ScalarVariable" => current = Some(a),
                    "SimpleType" => simple_type = a.get("name").cloned(),
                    "Item" => {
                        let t = simple_type.clone().unwrap_or_default();
                        let v: i64 = a["value"].parse().expect("Item value");
                        enum_items
                            .entry(t)
                            .or_default()
                            .push((a["name"].clone(), v));
                    }
                    "Category" => log_categories.push(a["name"].clone()),
                    "Real" | "Integer" | "Boolean" | "String" | "Enumeration"
                        if current.is_some() =>
                    {
                        let sv = current.take().unwrap();
                        let get = |k: &str| sv.get(k).cloned();
                        vars.push(Var {
                            name: get("name").expect("ScalarVariable without name"),
                            vr: get("valueReference")
                                .expect("no valueReference")
                                .parse()
                                .expect("vr"),
                            ty: name.clone(),
                            causality: get("causality").unwrap_or_else(|| "local".into()),
                            variability: get("variability").unwrap_or_else(|| "continuous".into()),
                            start: a.get("start").cloned(),
                            declared_type: a.get("declaredType").cloned(),
                            derivative: a
                                .get("derivative")
                                .map(|d| d.parse().expect("derivative index")),
                        });
                    }
                    "Outputs" | "InitialUnknowns" | "Derivatives" => section = name.clone(),
                    "Unknown" => {
                        let i: usize = a["index"].parse().expect("Unknown index");
                        match section.as_str() {
                            "Outputs" => outputs_idx.push(i),
                            "InitialUnknowns" => initial_idx.push(i),
                            "Derivatives" => derivatives_idx.push(i),
                            _ => {}
                        }
                    }
                    _ => {}
                }
            }
            _ => {}
        }
    }
    let guid = guid.unwrap_or_else(|| fail("no guid".into()));
    let model_identifier =
        model_identifier.unwrap_or_else(|| fail("no CoSimulation modelIdentifier".into()));

    // Unique names and value references.
    let mut seen_vr = BTreeMap::new();
    let mut seen_name = BTreeMap::new();
    for v in &vars {
        if let Some(o) = seen_vr.insert(v.vr, v.name.clone()) {
            fail(format!(
                "valueReference {} used by both {} and {}",
                v.vr, o, v.name
            ));
        }
        if seen_name.insert(v.name.clone(), v.vr).is_some() {
            fail(format!("variable {} declared twice", v.name));
        }
    }

    if me_model_identifier.as_ref() != Some(&model_identifier) {
        fail("ModelExchange and CoSimulation must share one modelIdentifier (one binary)".into());
    }
    let event_indicators =
        event_indicators.unwrap_or_else(|| fail("no numberOfEventIndicators".into()));

    // The states, in the order ModelStructure/Derivatives lists their
    // derivatives (FMI 2.0, section 2.2.8: that order is the state vector's).
    let expect_der: Vec<usize> = (1..=vars.len())
        .filter(|&i| vars[i - 1].derivative.is_some())
        .collect();
    let mut sorted_der = derivatives_idx.clone();
    sorted_der.sort();
    if sorted_der != expect_der {
        fail(format!(
            "ModelStructure/Derivatives must list the variables with a derivative attribute {expect_der:?}, it lists {derivatives_idx:?}"
        ));
    }
    let state_idx: Vec<usize> = derivatives_idx
        .iter()
        .map(|&d| {
            let s = vars[d - 1].derivative.unwrap();
            if s == 0 || s > vars.len() || vars[s - 1].ty != "Real" {
                fail(format!(
                    "{}: derivative=\"{s}\" is not a Real variable",
                    vars[d - 1].name
                ));
            }
            s
        })
        .collect();

    // ModelStructure must list exactly the outputs, and as initial unknowns
    // the outputs, the calculated parameters, the states and their
    // derivatives (FMI 2.0, section 2.2.8).
    let expect_out: Vec<usize> = (1..=vars.len())
        .filter(|&i| vars[i - 1].causality == "output")
        .collect();
    let expect_init: Vec<usize> = (1..=vars.len())
        .filter(|&i| {
            matches!(
                vars[i - 1].causality.as_str(),
                "output" | "calculatedParameter"
            ) || state_idx.contains(&i)
                || expect_der.contains(&i)
        })
        .collect();
    if outputs_idx != expect_out {
        fail(format!(
            "ModelStructure/Outputs must list indices {expect_out:?}, it lists {outputs_idx:?}"
        ));
    }
    if initial_idx != expect_init {
        fail(format!("ModelStructure/InitialUnknowns must list indices {expect_init:?}, it lists {initial_idx:?}"));
    }

    // The GUID follows the variable list.
    let mut canon = String::new();
    for v in &vars {
        writeln!(
            canon,
            "{}|{}|{}|{}|{}|{}",
            v.name,
            v.vr,
            v.ty,
            v.causality,
            v.variability,
            v.declared_type.clone().unwrap_or_default()
        )
        .unwrap();
    }
    let expected_guid = fnv128_uuid(&canon);
    if guid != expected_guid {
        fail(format!(
            "the variable list changed: set guid=\"{expected_guid}\" in modelDescription.xml (it is \"{guid}\")"
        ));
    }

    // Muscles: keys with an `excitation` variable.
    let mut muscle_keys: Vec<String> = Vec::new();
    for v in &vars {
        if let Some(k) = v.name.strip_suffix(".excitation") {
            if !k.contains('.') && !muscle_keys.iter().any(|m| m == k) {
                muscle_keys.push(k.to_string());
            }
        }
    }
    // A muscle's variable `<key>.<field>`, or its derivative
    // `der(<key>.<field>)` (field `der(<field>)`).
    let muscle_of = |name: &str| -> Option<(usize, String)> {
        if let Some(inner) = name.strip_prefix("der(").and_then(|n| n.strip_suffix(')')) {
            let (k, field) = inner.split_once('.')?;
            let i = muscle_keys.iter().position(|m| m == k)?;
            return Some((i, format!("der({field})")));
        }
        let (k, field) = name.split_once('.')?;
        let i = muscle_keys.iter().position(|m| m == k)?;
        Some((i, field.to_string()))
    };
    // Fields of the first muscle, in declaration order, with type/causality/variability.
    let mut fields: Vec<(String, String, String, String)> = Vec::new();
    let mut per_muscle: Vec<Vec<(String, String, String, String)>> =
        vec![Vec::new(); muscle_keys.len()];
    for v in &vars {
        if let Some((i, f)) = muscle_of(&v.name) {
            per_muscle[i].push((f, v.ty.clone(), v.causality.clone(), v.variability.clone()));
        }
    }
    if let Some(first) = per_muscle.first() {
        fields = first.clone();
    }
    for (i, pm) in per_muscle.iter().enumerate() {
        if *pm != fields {
            fail(format!(
                "muscle {} does not declare the same fields (in the same order, with the same types) as muscle {}",
                muscle_keys[i], muscle_keys[0]
            ));
        }
    }

    let mut out = String::new();
    writeln!(
        out,
        "// Generated by build.rs from modelDescription.xml. Do not edit."
    )
    .unwrap();
    writeln!(
        out,
        "/// The GUID of modelDescription.xml.\npub const GUID: &str = {guid:?};"
    )
    .unwrap();
    writeln!(out, "/// The modelIdentifier of the Co-Simulation interface.\npub const MODEL_IDENTIFIER: &str = {model_identifier:?};").unwrap();
    writeln!(
        out,
        "/// The muscle keys, in declaration order.\npub const MUSCLE_KEYS: [&str; {}] = {:?};",
        muscle_keys.len(),
        muscle_keys
    )
    .unwrap();
    writeln!(
        out,
        "/// numberOfEventIndicators.\npub const NUMBER_OF_EVENT_INDICATORS: usize = {event_indicators};"
    )
    .unwrap();
    let vr_list = |idx: &[usize]| -> Vec<u32> { idx.iter().map(|&i| vars[i - 1].vr).collect() };
    let state_names: Vec<&str> = state_idx
        .iter()
        .map(|&i| vars[i - 1].name.as_str())
        .collect();
    writeln!(
        out,
        "/// The continuous states' value references, in state-vector order.\npub const STATE_VRS: [u32; {n}] = {:?};\n/// Their names.\npub const STATE_NAMES: [&str; {n}] = {:?};\n/// The derivatives' value references, in the same order.\npub const DERIVATIVE_VRS: [u32; {n}] = {:?};",
        vr_list(&state_idx),
        state_names,
        vr_list(&derivatives_idx),
        n = state_idx.len()
    )
    .unwrap();
    writeln!(
        out,
        "/// The log categories declared in the XML.\npub const LOG_CATEGORIES: [&str; {}] = {:?};",
        log_categories.len(),
        log_categories
    )
    .unwrap();

    writeln!(out, "/// A variable that is not per muscle.\n#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]\npub enum GlobalVar {{").unwrap();
    for v in &vars {
        if muscle_of(&v.name).is_none() {
            writeln!(out, "    /// `{}`\n    {},", v.name, camel(&v.name)).unwrap();
        }
    }
    writeln!(out, "}}").unwrap();
    writeln!(out, "/// A per-muscle variable's field.\n#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]\npub enum MuscleVar {{").unwrap();
    for (f, ..) in &fields {
        writeln!(out, "    /// `<muscle>.{}`\n    {},", f, camel(f)).unwrap();
    }
    writeln!(out, "}}").unwrap();

    writeln!(out, "/// The table of all variables, sorted by value reference.\npub static VARIABLES: [VarInfo; {}] = [", vars.len()).unwrap();
    let mut sorted = vars.clone();
    sorted.sort_by_key(|v| v.vr);
    for v in &sorted {
        let var = match muscle_of(&v.name) {
            Some((i, f)) => format!("Var::Muscle({i}, MuscleVar::{})", camel(&f)),
            None => format!("Var::Global(GlobalVar::{})", camel(&v.name)),
        };
        let ty = match v.ty.as_str() {
            "Real" => "VarType::Real",
            "Integer" => "VarType::Integer",
            "Enumeration" => "VarType::Integer",
            "Boolean" => "VarType::Boolean",
            "String" => "VarType::String",
            t => fail(format!("unsupported type {t}")),
        };
        let caus = camel(&v.causality);
        let varb = camel(&v.variability);
        writeln!(
            out,
            "    VarInfo {{ vr: {}, name: {:?}, var: {var}, ty: {ty}, causality: Causality::{caus}, variability: Variability::{varb}, start: {:?}, declared_type: {:?} }},",
            v.vr, v.name, v.start, v.declared_type
        )
        .unwrap();
    }
    writeln!(out, "];").unwrap();

    // Dense index from value reference to table row (+1; 0 = no variable):
    // value references are small, so lookup is one array access.
    let max_vr = sorted.last().map(|v| v.vr).unwrap_or(0) as usize;
    if max_vr > 65_535 {
        fail(format!(
            "value references above 65535 are not supported (found {max_vr})"
        ));
    }
    let mut index = vec![0u16; max_vr + 1];
    for (i, v) in sorted.iter().enumerate() {
        index[v.vr as usize] = (i + 1) as u16;
    }
    writeln!(out, "/// Row+1 of each value reference in [`VARIABLES`] (0: none).\npub static VR_INDEX: [u16; {}] = {:?};", index.len(), index).unwrap();

    // Enumeration items, so Rust enums can be checked against the XML.
    writeln!(out, "/// Enumeration items declared in TypeDefinitions: (type, item, value).\npub static ENUM_ITEMS: &[(&str, &str, i32)] = &[").unwrap();
    for (t, items) in &enum_items {
        for (n, v) in items {
            writeln!(out, "    ({t:?}, {n:?}, {v}),").unwrap();
        }
    }
    writeln!(out, "];").unwrap();

    let dest = std::path::Path::new(&std::env::var("OUT_DIR").unwrap()).join("variables.rs");
    std::fs::write(dest, out).expect("write variables.rs");
}
