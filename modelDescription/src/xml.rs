//! The writer of `modelDescription.xml` (FMI 2.0 Co-Simulation), generated from the variable
//! table with quick-xml. The GUID is derived from the content: a 128-bit FNV-1a hash of the
//! document written without the guid attribute and without generationDateAndTime (so that the
//! GUID names the model's interface, which the shared library checks, not the packing time).

use std::io;

use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::Writer;

use crate::table::{enumerations, variables, Causality, Initial, Value, VarType, Variability, Variable};
use crate::units::UNITS;
use grinding_contact::parameters::ModelParameters;

/// The model identifier (name of the shared library and of the C symbols' prefix-less FMU).
pub const MODEL_IDENTIFIER: &str = "GrindingContact";
/// The model name.
pub const MODEL_NAME: &str = "GrindingContact";

/// The log categories the FMU declares: (name, description).
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    ("logEvents", "instance life cycle: instantiation, initialisation, steps, reset, state"),
    ("logSolver", "the model build and the equilibrium solves"),
    ("logStatusWarning", "messages with status fmi2Warning (on by default)"),
    ("logStatusDiscard", "messages with status fmi2Discard (on by default)"),
    ("logStatusError", "messages with status fmi2Error (on by default)"),
    ("logStatusFatal", "messages with status fmi2Fatal (on by default)"),
    ("logAll", "every category"),
];

/// Formats a Real for XML: shortest text that reads back to the same f64.
pub fn format_real(x: f64) -> String {
    if x == 0.0 || (1e-3..1e7).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::Input => "input",
        Causality::Output => "output",
    }
}

fn variability_name(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

fn initial_name(i: Initial) -> &'static str {
    match i {
        Initial::Exact => "exact",
        Initial::Calculated => "calculated",
    }
}

struct Xml {
    writer: Writer<Vec<u8>>,
}

impl Xml {
    fn open(&mut self, name: &str, attributes: &[(&str, String)]) -> io::Result<()> {
        let e = BytesStart::new(name).with_attributes(attributes.iter().map(|(k, v)| (*k, v.as_str())));
        self.writer.write_event(Event::Start(e))
    }

    fn empty(&mut self, name: &str, attributes: &[(&str, String)]) -> io::Result<()> {
        let e = BytesStart::new(name).with_attributes(attributes.iter().map(|(k, v)| (*k, v.as_str())));
        self.writer.write_event(Event::Empty(e))
    }

    fn close(&mut self, name: &str) -> io::Result<()> {
        self.writer.write_event(Event::End(BytesEnd::new(name)))
    }
}

fn attr(name: &'static str, value: impl Into<String>) -> (&'static str, String) {
    (name, value.into())
}

fn write_variable(xml: &mut Xml, v: &Variable) -> io::Result<()> {
    let mut a = vec![
        attr("name", v.name.clone()),
        attr("valueReference", v.value_reference.to_string()),
        attr("description", v.description.clone()),
        attr("causality", causality_name(v.causality())),
        attr("variability", variability_name(v.variability())),
    ];
    if let Some(i) = v.initial() {
        a.push(attr("initial", initial_name(i)));
    }
    xml.open("ScalarVariable", &a)?;
    let mut t = Vec::new();
    let type_name = match v.var_type() {
        VarType::Real => "Real",
        VarType::Integer => "Integer",
        VarType::Boolean => "Boolean",
        VarType::String => "String",
        VarType::Enumeration(ty) => {
            t.push(attr("declaredType", ty.name));
            "Enumeration"
        }
    };
    if let Some(u) = v.unit {
        t.push(attr("unit", u));
    }
    if let Some(d) = v.display_unit {
        t.push(attr("displayUnit", d));
    }
    let integer = matches!(v.var_type(), VarType::Integer | VarType::Enumeration(_));
    for (name, bound) in [("min", v.min), ("max", v.max)] {
        if let Some(b) = bound {
            // Integer bounds are exact integers (the table declares only those).
            let text = if integer { format!("{}", b as i64) } else { format_real(b) };
            t.push(attr(name, text));
        }
    }
    if let Some(start) = v.start() {
        t.push(attr(
            "start",
            match start {
                Value::Real(x) => format_real(x),
                Value::Integer(i) => i.to_string(),
                Value::Boolean(b) => b.to_string(),
                Value::String(s) => s,
            },
        ));
    }
    xml.empty(type_name, &t)?;
    xml.close("ScalarVariable")
}

/// The generation tool, with the version of the crate that writes the description.
pub const GENERATION_TOOL: &str = concat!(
    "GrindingContact package-fmu (grinding-contact-model-description ",
    env!("CARGO_PKG_VERSION"),
    ")"
);

fn write_document(guid: Option<&str>, generation_date: Option<&str>) -> io::Result<String> {
    let vars = variables();
    let mut xml = Xml { writer: Writer::new_with_indent(Vec::new(), b' ', 2) };
    xml.writer.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let mut root = vec![attr("fmiVersion", "2.0"), attr("modelName", MODEL_NAME)];
    if let Some(g) = guid {
        root.push(attr("guid", g));
    }
    root.extend([
        attr("description", "DEM model of the grinding wheel-workpiece contact in surface grinding (quasi-static: every step is the balanced state for its loads)"),
        attr("version", env!("CARGO_PKG_VERSION")),
        attr("generationTool", GENERATION_TOOL),
    ]);
    if let Some(date) = generation_date {
        root.push(attr("generationDateAndTime", date));
    }
    root.extend([attr("variableNamingConvention", "structured"), attr("numberOfEventIndicators", "0")]);
    xml.open("fmiModelDescription", &root)?;
    xml.empty(
        "CoSimulation",
        &[
            attr("modelIdentifier", MODEL_IDENTIFIER),
            attr("needsExecutionTool", "false"),
            attr("canHandleVariableCommunicationStepSize", "true"),
            attr("canInterpolateInputs", "true"),
            attr("maxOutputDerivativeOrder", "1"),
            attr("canRunAsynchronuously", "false"),
            attr("canBeInstantiatedOnlyOncePerProcess", "false"),
            attr("canNotUseMemoryManagementFunctions", "true"),
            attr("canGetAndSetFMUstate", "true"),
            attr("canSerializeFMUstate", "true"),
            attr("providesDirectionalDerivative", "true"),
        ],
    )?;

    xml.open("UnitDefinitions", &[])?;
    for u in UNITS {
        xml.open("Unit", &[attr("name", u.name)])?;
        let mut b = Vec::new();
        for (name, e) in [("kg", u.base.kg), ("m", u.base.m), ("s", u.base.s), ("K", u.base.k)] {
            if e != 0 {
                b.push(attr(name, e.to_string()));
            }
        }
        xml.empty("BaseUnit", &b)?;
        for d in u.display_units {
            xml.empty("DisplayUnit", &[attr("name", d.name), attr("factor", format_real(d.factor))])?;
        }
        xml.close("Unit")?;
    }
    xml.close("UnitDefinitions")?;

    xml.open("TypeDefinitions", &[])?;
    for ty in enumerations() {
        xml.open("SimpleType", &[attr("name", ty.name)])?;
        xml.open("Enumeration", &[])?;
        for (name, value, description) in ty.items {
            xml.empty(
                "Item",
                &[attr("name", *name), attr("value", value.to_string()), attr("description", *description)],
            )?;
        }
        xml.close("Enumeration")?;
        xml.close("SimpleType")?;
    }
    xml.close("TypeDefinitions")?;

    xml.open("LogCategories", &[])?;
    for (name, description) in LOG_CATEGORIES {
        xml.empty("Category", &[attr("name", *name), attr("description", *description)])?;
    }
    xml.close("LogCategories")?;

    // The tolerance is the default of the `tolerance` parameter (the equilibrium residual):
    // hosts that show or pass a DefaultExperiment tolerance see the one the model uses. The
    // FMU does not take fmi2SetupExperiment's tolerance; the parameter sets it.
    let tolerance = ModelParameters::default().solver.tolerance;
    xml.empty(
        "DefaultExperiment",
        &[
            attr("startTime", "0"),
            attr("stopTime", "1"),
            attr("stepSize", "1"),
            attr("tolerance", format_real(tolerance)),
        ],
    )?;

    xml.open("ModelVariables", &[])?;
    for v in &vars {
        write_variable(&mut xml, v)?;
    }
    xml.close("ModelVariables")?;

    // ModelStructure: indices are 1-based positions in ModelVariables. Outputs depend on the
    // inputs (the constant pressure positions on nothing); initial unknowns are the
    // calculated outputs (dependencies left out: all knowns).
    let index = |i: usize| (i + 1).to_string();
    let inputs: Vec<String> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality() == Causality::Input)
        .map(|(i, _)| index(i))
        .collect();
    xml.open("ModelStructure", &[])?;
    xml.open("Outputs", &[])?;
    for (i, v) in vars.iter().enumerate().filter(|(_, v)| v.causality() == Causality::Output) {
        let deps = if v.variability() == Variability::Constant { String::new() } else { inputs.join(" ") };
        xml.empty("Unknown", &[attr("index", index(i)), attr("dependencies", deps)])?;
    }
    xml.close("Outputs")?;
    xml.open("InitialUnknowns", &[])?;
    for (i, _) in vars.iter().enumerate().filter(|(_, v)| v.initial() == Some(Initial::Calculated)) {
        xml.empty("Unknown", &[attr("index", index(i))])?;
    }
    xml.close("InitialUnknowns")?;
    xml.close("ModelStructure")?;
    xml.close("fmiModelDescription")?;

    String::from_utf8(xml.writer.into_inner()).map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e))
}

/// 128-bit FNV-1a hash.
fn fnv1a128(bytes: &[u8]) -> u128 {
    const OFFSET: u128 = 0x6c62272e07bb014262b821756295c58d;
    const PRIME: u128 = 0x0000000001000000000000000000013B;
    bytes.iter().fold(OFFSET, |h, &b| (h ^ u128::from(b)).wrapping_mul(PRIME))
}

/// The GUID of the FMU: the hash of the model description written without a guid, formatted
/// as `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}`.
pub fn guid() -> io::Result<String> {
    let h = fnv1a128(write_document(None, None)?.as_bytes());
    let hex = format!("{h:032x}");
    Ok(format!("{{{}-{}-{}-{}-{}}}", &hex[0..8], &hex[8..12], &hex[12..16], &hex[16..20], &hex[20..32]))
}

/// The complete `modelDescription.xml`; `generation_date` is its generationDateAndTime
/// (xs:dateTime, e.g. from [`date_time_utc`]), left out when None.
pub fn model_description_xml(generation_date: Option<&str>) -> io::Result<String> {
    write_document(Some(&guid()?), generation_date)
}

/// A Unix time (seconds since 1970-01-01T00:00:00Z) as the xs:dateTime
/// `YYYY-MM-DDThh:mm:ssZ` (the proleptic Gregorian calendar, days from the civil-date
/// algorithm of H. Hinnant).
pub fn date_time_utc(unix_seconds: i64) -> String {
    let days = unix_seconds.div_euclid(86_400);
    let second_of_day = unix_seconds.rem_euclid(86_400);
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let day_of_era = z.rem_euclid(146_097);
    let year_of_era = (day_of_era - day_of_era / 1460 + day_of_era / 36_524 - day_of_era / 146_096) / 365;
    let day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
    let month_index = (5 * day_of_year + 2) / 153;
    let day = day_of_year - (153 * month_index + 2) / 5 + 1;
    let month = if month_index < 10 { month_index + 3 } else { month_index - 9 };
    let year = year_of_era + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        second_of_day / 3600,
        second_of_day % 3600 / 60,
        second_of_day % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use grinding_contact::parameters::{Loads, ModelParameters};
    use quick_xml::events::Event;
    use quick_xml::Reader;
    use std::collections::BTreeMap;

    /// name -> (type element, attributes) of every ScalarVariable in the document.
    fn scalar_variables(xml: &str) -> BTreeMap<String, (String, BTreeMap<String, String>)> {
        let mut reader = Reader::from_str(xml);
        let mut out = BTreeMap::new();
        let mut current: Option<String> = None;
        loop {
            match reader.read_event() {
                Ok(Event::Start(e)) | Ok(Event::Empty(e)) => {
                    let tag = String::from_utf8_lossy(e.name().as_ref()).to_string();
                    let attrs: BTreeMap<String, String> = e
                        .attributes()
                        .filter_map(|a| a.ok())
                        .map(|a| {
                            (
                                String::from_utf8_lossy(a.key.as_ref()).to_string(),
                                a.unescape_value().map(|v| v.to_string()).unwrap_or_default(),
                            )
                        })
                        .collect();
                    if tag == "ScalarVariable" {
                        current = attrs.get("name").cloned();
                    } else if let Some(name) = current.take() {
                        out.insert(name, (tag, attrs));
                    }
                }
                Ok(Event::Eof) => break,
                Err(e) => panic!("model description does not parse: {e}"),
                _ => {}
            }
        }
        out
    }

    #[test]
    fn every_parameter_start_in_the_xml_is_the_library_default() {
        let xml = model_description_xml(None).expect("writes");
        let declared = scalar_variables(&xml);
        let defaults = ModelParameters::default();
        let loads = Loads::default();
        // Apply each start value as the XML states it, through the setters, to parameters that
        // differ from the default everywhere they can: the result must be the default again.
        let vars = variables();
        let mut p = ModelParameters::default();
        for v in &vars {
            match v.access {
                crate::Access::ParameterReal { get, set } => set(&mut p, get(&defaults) + 1.0),
                crate::Access::ParameterInteger { get, set } => set(&mut p, get(&defaults) + 1),
                crate::Access::ParameterBoolean { get, set } => set(&mut p, !get(&defaults)),
                crate::Access::ParameterString { set, .. } => set(&mut p, "X"),
                crate::Access::ParameterEnumeration { ty, get, set } => {
                    let other = ty.items.iter().map(|i| i.1).find(|&x| x != get(&defaults));
                    assert!(set(&mut p, other.unwrap_or(0)));
                }
                _ => {}
            }
        }
        assert_ne!(p, defaults);
        let mut l = Loads { normal_force: -1.0, tangential_force: -1.0, set_depth: -1.0 };
        for v in &vars {
            let (_, attrs) = declared.get(&v.name).unwrap_or_else(|| panic!("{} not written", v.name));
            let Some(start) = attrs.get("start") else {
                assert!(v.start().is_none(), "{} has no start", v.name);
                continue;
            };
            match v.access {
                crate::Access::ParameterReal { get, set } => {
                    let x: f64 = start.parse().expect("real");
                    assert_eq!(x, get(&defaults), "{}", v.name);
                    set(&mut p, x);
                }
                crate::Access::ParameterInteger { get, set } => {
                    let x: i64 = start.parse().expect("integer");
                    assert_eq!(x, i64::from(get(&defaults)), "{}", v.name);
                    set(&mut p, x as i32);
                }
                crate::Access::ParameterEnumeration { get, set, .. } => {
                    let x: i32 = start.parse().expect("integer");
                    assert_eq!(x, get(&defaults), "{}", v.name);
                    assert!(set(&mut p, x));
                }
                crate::Access::ParameterBoolean { get, set } => {
                    let x: bool = start.parse().expect("boolean");
                    assert_eq!(x, get(&defaults), "{}", v.name);
                    set(&mut p, x);
                }
                crate::Access::ParameterString { get, set } => {
                    assert_eq!(start, get(&defaults), "{}", v.name);
                    set(&mut p, start);
                }
                crate::Access::Input { get, set } => {
                    let x: f64 = start.parse().expect("real");
                    assert_eq!(x, get(&loads), "{}", v.name);
                    set(&mut l, x);
                }
                _ => {}
            }
        }
        assert_eq!(p, defaults, "the start values do not reproduce ModelParameters::default()");
        assert_eq!(l, loads);
        // The library defaults of the case A46I8V-M-10, as the XML reads.
        assert_eq!(declared["wheel"].1["start"], "A46I8V");
        assert_eq!(declared["Fn"].1["start"].parse::<f64>().ok(), Some(9.3e3));
    }

    #[test]
    fn every_parameter_and_input_has_a_start_and_every_unit_is_declared() {
        let xml = model_description_xml(None).expect("writes");
        for v in variables() {
            if v.causality() != Causality::Output || v.variability() == Variability::Constant {
                assert!(v.start().is_some(), "{} needs a start value", v.name);
            }
            if let Some(u) = v.unit {
                let unit = crate::units::unit(u).unwrap_or_else(|| panic!("unit {u} of {}", v.name));
                if let Some(d) = v.display_unit {
                    assert!(unit.display_units.iter().any(|x| x.name == d), "{d} of {}", v.name);
                }
            }
        }
        assert!(xml.contains("canGetAndSetFMUstate=\"true\""));
    }

    #[test]
    fn guid_is_derived_from_the_content_and_stable() {
        let a = guid().expect("writes");
        assert_eq!(a, guid().expect("writes"));
        assert_eq!(a.len(), 38);
        let xml = model_description_xml(None).expect("writes");
        assert!(xml.contains(&format!("guid=\"{a}\"")));
        // Another document gives another hash.
        assert_ne!(
            fnv1a128(xml.as_bytes()),
            fnv1a128(write_document(None, None).expect("writes").as_bytes())
        );
        // The generation date is written but is no part of the GUID.
        let dated = model_description_xml(Some("2026-01-02T03:04:05Z")).expect("writes");
        assert!(dated.contains("generationDateAndTime=\"2026-01-02T03:04:05Z\""));
        assert!(dated.contains(&format!("guid=\"{a}\"")));
        assert!(!xml.contains("generationDateAndTime"));
    }

    #[test]
    fn unix_times_are_written_as_utc_date_times() {
        assert_eq!(date_time_utc(0), "1970-01-01T00:00:00Z");
        // `date -u -d @951782400`: the leap day of 2000, a year divisible by 400.
        assert_eq!(date_time_utc(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(date_time_utc(1_700_000_000), "2023-11-14T22:13:20Z");
        assert_eq!(date_time_utc(4_107_542_399), "2100-02-28T23:59:59Z");
        assert_eq!(date_time_utc(-1), "1969-12-31T23:59:59Z");
    }

    #[test]
    fn default_experiment_carries_the_tolerance_parameter_default() {
        let xml = model_description_xml(None).expect("writes");
        let tolerance = format_real(ModelParameters::default().solver.tolerance);
        assert!(
            xml.contains(&format!("<DefaultExperiment startTime=\"0\" stopTime=\"1\" stepSize=\"1\" tolerance=\"{tolerance}\"/>")),
            "{xml}"
        );
    }

    #[test]
    fn reals_are_written_so_that_they_read_back_exactly() {
        for x in [9.3e3, 2.2e9, 0.39e-6, 243e-6, 1e-6, 0.2, 1854.0, 5.115e3, -4.75e-3, 2.24e-3] {
            assert_eq!(format_real(x).parse::<f64>().ok(), Some(x), "{x}");
        }
    }
}
