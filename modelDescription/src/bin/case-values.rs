//! `case-values`: the FMU values of one validation case, as JSON, so that a host (the fmpy
//! scripts) needs no knowledge of the variable table. The parameters and loads come from
//! `report::case_inputs` (i.e. `validation::parameters_for_case`) and reach the FMU names
//! through the table's own getters; the output map names the library field of every output.
//!
//! ```text
//! case-values A46I8V-C-10 [--wheels N]   {"parameters": {..}, "inputs": {..}, "outputs": {..},
//!                                          "integer_outputs": {..}}
//! case-values --list                     [{"case": "A46I8V-C-10", "group": "A46I8V-C"}, ..]
//! ```
//!
//! `outputs` maps the Real and Boolean outputs to the `ContactOutputs` field they equal
//! (`pressure_profile[i]` for the profile); `integer_outputs` the Integer outputs to the field
//! they are the nearest integer of. Before printing, the values are set through the table's
//! setters into the library defaults and must give back the case exactly: the FMU, which
//! starts from the same defaults, then holds the same parameters.

use std::process::ExitCode;

use grinding_contact::parameters::{Loads, ModelParameters};
use grinding_contact::{report, validation};
use model_description::{variables, Access, Causality, Value, Variable};

const USAGE: &str = "usage: case-values CASE [--wheels N] | case-values --list";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(text) => {
            println!("{text}");
            ExitCode::SUCCESS
        }
        Err(message) => {
            eprintln!("case-values: error: {message}");
            ExitCode::FAILURE
        }
    }
}

fn run(args: &[String]) -> Result<String, String> {
    let mut case_name = None;
    let mut wheels = 0u32;
    let mut list = false;
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        match arg.as_str() {
            "--list" => list = true,
            "--wheels" => {
                let n = it.next().ok_or_else(|| format!("--wheels needs a value; {USAGE}"))?;
                wheels = n.parse().map_err(|_| format!("--wheels {n}: not a whole number >= 1"))?;
                if wheels == 0 {
                    return Err("--wheels 0: the ensemble needs at least one wheel".into());
                }
            }
            "-h" | "--help" => return Ok(USAGE.into()),
            other if other.starts_with('-') => return Err(format!("unknown option {other}; {USAGE}")),
            other if case_name.is_none() => case_name = Some(other.to_string()),
            other => return Err(format!("a second case {other}; {USAGE}")),
        }
    }
    if list {
        return list_cases();
    }
    let name = case_name.ok_or_else(|| USAGE.to_string())?;
    case_values(&name, wheels)
}

/// Every validation case with its group (wheel and dressing: one built model), in file order.
fn list_cases() -> Result<String, String> {
    let cases = validation::validation_cases().map_err(|e| e.to_string())?;
    let mut rows = Vec::new();
    for group in report::case_groups(&cases) {
        let label = format!("{}-{}", group[0].wheel, group[0].dressing);
        for case in &group {
            rows.push(format!("  {{\"case\": {}, \"group\": {}}}", string(&case.name), string(&label)));
        }
    }
    Ok(format!("[\n{}\n]", rows.join(",\n")))
}

fn case_values(name: &str, wheels: u32) -> Result<String, String> {
    let case = validation::case(name).map_err(|e| e.to_string())?;
    let (parameters, loads) = report::case_inputs(&case, wheels).map_err(|e| e.to_string())?;
    let vars = variables();
    let mut parameter_values = Vec::new();
    let mut input_values = Vec::new();
    let mut outputs = Vec::new();
    let mut integer_outputs = Vec::new();
    for v in &vars {
        match v.causality() {
            Causality::Parameter | Causality::Input => {
                let value = v
                    .value(&parameters, &loads, None)
                    .ok_or_else(|| format!("{}: no value without outputs", v.name))?;
                let entry = (v.name.clone(), json_value(&v.name, &value)?);
                if v.causality() == Causality::Parameter {
                    parameter_values.push((entry, value));
                } else {
                    input_values.push((entry, value));
                }
            }
            Causality::Output => {
                let field = v.field.strip_prefix("ContactOutputs.");
                match (v.access, field) {
                    (
                        Access::OutputReal(_) | Access::OutputPressure(_) | Access::OutputBoolean(_),
                        Some(f),
                    ) => {
                        outputs.push((v.name.clone(), string(f)));
                    }
                    (Access::OutputInteger(_), Some(f)) => integer_outputs.push((v.name.clone(), string(f))),
                    // The constants (pressureZ) are no field of ContactOutputs.
                    (Access::ConstantReal(_), _) => {}
                    (_, _) => {
                        return Err(format!("output {} maps to {}, no ContactOutputs field", v.name, v.field))
                    }
                }
            }
        }
    }
    check_round_trip(&vars, &parameter_values, &input_values, &parameters, &loads)?;
    let entries = |values: &[((String, String), Value)]| -> Vec<(String, String)> {
        values.iter().map(|(entry, _)| entry.clone()).collect()
    };
    Ok(format!(
        "{{\n  \"case\": {},\n  \"parameters\": {},\n  \"inputs\": {},\n  \"outputs\": {},\n  \"integer_outputs\": {}\n}}",
        string(name),
        object(&entries(&parameter_values)),
        object(&entries(&input_values)),
        object(&outputs),
        object(&integer_outputs),
    ))
}

/// Sets the printed values through the table's setters into the library defaults (as the FMU
/// does) and checks that this gives the case's parameters and loads exactly.
fn check_round_trip(
    vars: &[Variable],
    parameter_values: &[((String, String), Value)],
    input_values: &[((String, String), Value)],
    parameters: &ModelParameters,
    loads: &Loads,
) -> Result<(), String> {
    let mut p = ModelParameters::default();
    let mut l = Loads::default();
    for ((name, _), value) in parameter_values.iter().chain(input_values) {
        let v = vars.iter().find(|v| &v.name == name).ok_or_else(|| format!("{name}: not in the table"))?;
        let ok = match (v.access, value) {
            (Access::ParameterReal { set, .. }, Value::Real(x)) => {
                set(&mut p, *x);
                true
            }
            (Access::ParameterInteger { set, .. }, Value::Integer(x)) => {
                set(&mut p, *x);
                true
            }
            (Access::ParameterBoolean { set, .. }, Value::Boolean(x)) => {
                set(&mut p, *x);
                true
            }
            (Access::ParameterString { set, .. }, Value::String(x)) => {
                set(&mut p, x);
                true
            }
            (Access::ParameterEnumeration { set, .. }, Value::Integer(x)) => set(&mut p, *x),
            (Access::Input { set, .. }, Value::Real(x)) => {
                set(&mut l, *x);
                true
            }
            _ => false,
        };
        if !ok {
            return Err(format!("{name} = {value:?}: its setter does not take the value its getter gave"));
        }
    }
    if &p != parameters {
        return Err(format!(
            "the case sets a parameter the variable table does not reach (or reaches inexactly):\n\
             case {parameters:?}\nvia the table {p:?}"
        ));
    }
    if &l != loads {
        return Err(format!("the loads do not survive the table: case {loads:?}, via the table {l:?}"));
    }
    Ok(())
}

/// A JSON value. Reals are printed with `{:?}`, the shortest text that reads back to the same
/// f64 (so Python's float() gives the value bit for bit).
fn json_value(name: &str, value: &Value) -> Result<String, String> {
    Ok(match value {
        Value::Real(x) if x.is_finite() => format!("{x:?}"),
        Value::Real(x) => return Err(format!("{name} = {x}: JSON has no non-finite numbers")),
        Value::Integer(i) => i.to_string(),
        Value::Boolean(b) => b.to_string(),
        Value::String(s) => string(s),
    })
}

/// A JSON string literal.
fn string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if u32::from(c) < 0x20 => out.push_str(&format!("\\u{:04x}", u32::from(c))),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A JSON object of already-encoded values, keys in table order.
fn object(entries: &[(String, String)]) -> String {
    if entries.is_empty() {
        return "{}".into();
    }
    let body: Vec<String> = entries.iter().map(|(k, v)| format!("    {}: {v}", string(k))).collect();
    format!("{{\n{}\n  }}", body.join(",\n"))
}
