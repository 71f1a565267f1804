//! The hand-written model description of python/tests (a subset of the FMU's, so that the
//! Python unit tests need no FMU) declares each of its variables, units and enumerations
//! exactly as the generated modelDescription.xml does: a changed range, value reference or
//! default in the library fails here, naming the variable and the attribute, instead of
//! leaving the Python tests to pass against values the FMU no longer has.

use std::collections::BTreeMap;
use std::path::PathBuf;

use model_description::model_description_xml;
use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

/// The fixture, relative to this crate.
const FIXTURE: &str = "../python/tests/data/modelDescription.xml";

/// One XML element: its tag, its attributes (unescaped) and its child elements.
struct Element {
    tag: String,
    attributes: BTreeMap<String, String>,
    children: Vec<Element>,
}

impl Element {
    fn new(start: &BytesStart) -> Element {
        let attributes = start
            .attributes()
            .map(|a| {
                let a = a.expect("well-formed attribute");
                let value = a.unescape_value().expect("attribute value unescapes").to_string();
                (String::from_utf8_lossy(a.key.as_ref()).to_string(), value)
            })
            .collect();
        Element {
            tag: String::from_utf8_lossy(start.name().as_ref()).to_string(),
            attributes,
            children: Vec::new(),
        }
    }

    /// The children with this tag.
    fn all(&self, tag: &str) -> Vec<&Element> {
        self.children.iter().filter(|c| c.tag == tag).collect()
    }

    /// The first child with this tag, if there is one.
    fn child(&self, tag: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.tag == tag)
    }

    /// The children with this tag keyed by their `name` attribute.
    fn by_name(&self, tag: &str) -> BTreeMap<&str, &Element> {
        self.all(tag).into_iter().map(|e| (e.attributes.get("name").map_or("", String::as_str), e)).collect()
    }

    /// The `tag` elements in the child `section`, keyed by their `name` (none without it).
    fn section(&self, section: &str, tag: &str) -> BTreeMap<&str, &Element> {
        self.child(section).map(|s| s.by_name(tag)).unwrap_or_default()
    }
}

/// The root element of a document (comments, declaration and text left out).
fn parse(xml: &str, what: &str) -> Element {
    let mut reader = Reader::from_str(xml);
    let mut open: Vec<Element> = Vec::new();
    loop {
        match reader.read_event() {
            Ok(Event::Start(e)) => open.push(Element::new(&e)),
            Ok(Event::Empty(e)) => {
                let element = Element::new(&e);
                match open.last_mut() {
                    Some(parent) => parent.children.push(element),
                    None => return element,
                }
            }
            Ok(Event::End(_)) => {
                let element = open.pop().expect("an end tag closes an open element");
                match open.last_mut() {
                    Some(parent) => parent.children.push(element),
                    None => return element,
                }
            }
            Ok(Event::Eof) => panic!("{what}: no root element"),
            Err(e) => panic!("{what} does not parse: {e}"),
            Ok(_) => {}
        }
    }
}

fn fixture_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(FIXTURE)
}

/// (fixture root, generated root).
fn documents() -> (Element, Element) {
    let path = fixture_path();
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let generated = model_description_xml(None).expect("the model description writes");
    (parse(&text, &path.display().to_string()), parse(&generated, "the generated model description"))
}

/// The same value: the same text, or numbers that read to the same f64 (`1e-3` and `0.001`).
fn same_value(a: &str, b: &str) -> bool {
    a == b || matches!((a.parse::<f64>(), b.parse::<f64>()), (Ok(x), Ok(y)) if x == y)
}

/// The differences of a fixture element from the generated one, each naming `what` and the
/// attribute: every attribute the fixture writes must have the generated value, and every
/// generated attribute but the optional ones must be in the fixture.
fn compare_attributes(what: &str, fixture: &Element, generated: &Element, optional: &[&str]) -> Vec<String> {
    let mut problems = Vec::new();
    for (key, value) in &fixture.attributes {
        match generated.attributes.get(key) {
            Some(real) if same_value(value, real) => {}
            Some(real) => {
                problems.push(format!("{what}: {key} = {value:?} in the fixture, {real:?} in the FMU"))
            }
            None => problems.push(format!("{what}: {key} = {value:?} in the fixture, the FMU has no {key}")),
        }
    }
    for (key, real) in &generated.attributes {
        if !fixture.attributes.contains_key(key) && !optional.contains(&key.as_str()) {
            problems.push(format!("{what}: the fixture lacks {key} = {real:?}"));
        }
    }
    problems
}

fn assert_none(problems: Vec<String>) {
    assert!(
        problems.is_empty(),
        "{} drifted from the FMU's modelDescription.xml:\n  {}",
        fixture_path().display(),
        problems.join("\n  ")
    );
}

#[test]
fn python_fixture_declares_each_of_its_variables_as_the_fmu_does() {
    let (fixture, generated) = documents();
    let real = generated.section("ModelVariables", "ScalarVariable");
    let listed: Vec<&Element> =
        fixture.child("ModelVariables").expect("ModelVariables").all("ScalarVariable");
    assert!(!listed.is_empty(), "the fixture lists no ScalarVariable");
    let mut problems = Vec::new();
    for v in listed {
        let name = v.attributes.get("name").map_or("", String::as_str);
        let Some(r) = real.get(name) else {
            problems.push(format!("{name}: no variable of the FMU"));
            continue;
        };
        problems.extend(compare_attributes(name, v, r, &["description"]));
        match (v.children.as_slice(), r.children.as_slice()) {
            ([t], [rt]) if t.tag == rt.tag => {
                problems.extend(compare_attributes(&format!("{name} <{}>", t.tag), t, rt, &[]))
            }
            ([t], [rt]) => {
                problems.push(format!("{name}: type {} in the fixture, {} in the FMU", t.tag, rt.tag))
            }
            _ => problems.push(format!("{name}: needs exactly one type element (Real, Integer, ..)")),
        }
    }
    assert_none(problems);
}

#[test]
fn python_fixture_enumerations_have_the_fmus_items() {
    let (fixture, generated) = documents();
    let declared = fixture.section("TypeDefinitions", "SimpleType");
    let real = generated.section("TypeDefinitions", "SimpleType");
    let mut problems = Vec::new();
    // Every declared type a fixture variable uses is defined in the fixture.
    for v in fixture.child("ModelVariables").expect("ModelVariables").all("ScalarVariable") {
        for ty in v.children.iter().filter_map(|t| t.attributes.get("declaredType")) {
            if !declared.contains_key(ty.as_str()) {
                problems.push(format!(
                    "{}: declaredType {ty} is not in the fixture's TypeDefinitions",
                    v.attributes["name"]
                ));
            }
        }
    }
    for (name, ty) in &declared {
        let Some(r) = real.get(name) else {
            problems.push(format!("type {name}: no type of the FMU"));
            continue;
        };
        let items: Vec<&Element> = ty.child("Enumeration").map(|e| e.all("Item")).unwrap_or_default();
        let real_items: Vec<&Element> = r.child("Enumeration").map(|e| e.all("Item")).unwrap_or_default();
        let names = |items: &[&Element]| -> Vec<String> {
            items.iter().map(|i| format!("{}={}", i.attributes["name"], i.attributes["value"])).collect()
        };
        if names(&items) != names(&real_items) {
            problems.push(format!(
                "type {name}: items {:?} in the fixture, {:?} in the FMU",
                names(&items),
                names(&real_items)
            ));
            continue;
        }
        for (item, real_item) in items.iter().zip(&real_items) {
            let what = format!("type {name} item {}", item.attributes["name"]);
            problems.extend(compare_attributes(&what, item, real_item, &["description"]));
        }
    }
    assert_none(problems);
}

#[test]
fn python_fixture_units_have_the_fmus_base_and_display_units() {
    let (fixture, generated) = documents();
    let declared = fixture.section("UnitDefinitions", "Unit");
    let real = generated.section("UnitDefinitions", "Unit");
    let mut problems = Vec::new();
    // Every unit and display unit a fixture variable uses is defined in the fixture.
    for v in fixture.child("ModelVariables").expect("ModelVariables").all("ScalarVariable") {
        for t in &v.children {
            let Some(unit) = t.attributes.get("unit") else { continue };
            let variable = &v.attributes["name"];
            let Some(u) = declared.get(unit.as_str()) else {
                problems.push(format!("{variable}: unit {unit} is not in the fixture's UnitDefinitions"));
                continue;
            };
            if let Some(d) = t.attributes.get("displayUnit") {
                if !u.by_name("DisplayUnit").contains_key(d.as_str()) {
                    problems.push(format!(
                        "{variable}: displayUnit {d} is not a DisplayUnit of {unit} in the fixture"
                    ));
                }
            }
        }
    }
    for (name, unit) in &declared {
        let Some(r) = real.get(name) else {
            problems.push(format!("unit {name}: no unit of the FMU"));
            continue;
        };
        match (unit.child("BaseUnit"), r.child("BaseUnit")) {
            (Some(b), Some(rb)) => {
                problems.extend(compare_attributes(&format!("unit {name} BaseUnit"), b, rb, &[]))
            }
            (None, Some(_)) => problems.push(format!("unit {name}: the fixture lacks its BaseUnit")),
            (Some(_), None) => {
                problems.push(format!("unit {name}: a BaseUnit in the fixture, none in the FMU"))
            }
            (None, None) => {}
        }
        let (display, real_display) = (unit.by_name("DisplayUnit"), r.by_name("DisplayUnit"));
        for (d, e) in &display {
            match real_display.get(d) {
                Some(rd) => {
                    problems.extend(compare_attributes(&format!("unit {name} DisplayUnit {d}"), e, rd, &[]))
                }
                None => problems.push(format!("unit {name}: DisplayUnit {d} is not one of the FMU")),
            }
        }
    }
    assert_none(problems);
}
