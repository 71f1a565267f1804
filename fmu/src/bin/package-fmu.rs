//! Packs `GrindingContact.fmu`: modelDescription.xml (from the variable table), the built
//! shared library, resources/ (the repository's data/*.csv) and documentation/index.html.
//!
//! Usage: `cargo run --release -p grinding-contact-fmu --bin package-fmu [-- --out PATH]`.
//! The library is taken from beside this executable (same profile), else from
//! `$CARGO_TARGET_DIR/release` or `target/release`. Default output:
//! `target/fmu/GrindingContact.fmu` under the repository root.

use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use model_description::{
    model_description_xml, variables, Causality, Value, VarType, Variable, MODEL_IDENTIFIER,
};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipWriter};

fn repository_root() -> PathBuf {
    // fmu/ sits directly under the repository root.
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

fn library_name() -> String {
    format!("lib{MODEL_IDENTIFIER}.so")
}

/// The built cdylib: beside this executable first (same profile), then the target dirs.
fn find_library() -> Result<PathBuf, String> {
    let mut candidates = Vec::new();
    if let Ok(exe) = std::env::current_exe() {
        if let Some(dir) = exe.parent() {
            candidates.push(dir.join(library_name()));
        }
    }
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| repository_root().join("target"));
    candidates.push(target.join("release").join(library_name()));
    candidates
        .iter()
        .find(|p| p.is_file())
        .cloned()
        .ok_or_else(|| format!("{} not found (looked at {candidates:?}); build with cargo build --release -p grinding-contact-fmu", library_name()))
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn type_name(v: &Variable) -> String {
    match v.var_type() {
        VarType::Real => "Real".into(),
        VarType::Integer => "Integer".into(),
        VarType::Boolean => "Boolean".into(),
        VarType::String => "String".into(),
        VarType::Enumeration(ty) => {
            let items: Vec<String> =
                ty.items.iter().map(|(n, x, _)| format!("{x} = {n}")).collect();
            format!("Enumeration {} ({})", ty.name, items.join(", "))
        }
    }
}

/// A display value with at most 10 decimals (2.2399999999999998 mm reads 2.24 mm).
fn pretty(x: f64) -> String {
    let s = format!("{x:.10}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.') } else { &s };
    s.to_string()
}

fn start_text(v: &Variable) -> String {
    match v.start() {
        None => String::new(),
        Some(Value::Real(x)) => match (v.unit, v.display_unit) {
            (Some(u), Some(d)) => match model_description::units::to_display(x, u, d) {
                Some(y) => format!("{x} {u} ({} {d})", pretty(y)),
                None => format!("{x} {u}"),
            },
            (Some(u), None) => format!("{x} {u}"),
            _ => format!("{x}"),
        },
        Some(Value::Integer(i)) => i.to_string(),
        Some(Value::Boolean(b)) => b.to_string(),
        Some(Value::String(s)) => s,
    }
}

fn documentation(root: &Path) -> String {
    let vars = variables();
    let mut html = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head><meta charset=\"utf-8\"><title>GrindingContact</title>\n\
         <style>body{font-family:sans-serif;max-width:70em;margin:2em auto}table{border-collapse:collapse}\
         td,th{border:1px solid #ccc;padding:0.2em 0.5em;text-align:left;vertical-align:top}</style></head>\n<body>\n\
         <h1>GrindingContact</h1>\n\
         <p>A discrete-element model of the contact between a vitrified grinding wheel and the workpiece in \
         surface grinding, as an FMI 2.0 Co-Simulation FMU. At initialisation it builds an ensemble of random \
         wheels from the designation, the dressing and the process parameters; at every communication step \
         it returns the balanced (quasi-static) contact state for the loads given as inputs: contact length, \
         grit penetration and deflection, grits in contact, forces per grit and the pressure profile along z. \
         The step size only advances time. Units are SI; display units follow the paper (mm, um, N/mm, GPa, MPa).</p>\n",
    );
    for (title, causality) in [
        ("Inputs", Causality::Input),
        ("Outputs", Causality::Output),
        ("Parameters", Causality::Parameter),
    ] {
        html.push_str(&format!(
            "<h2>{title}</h2>\n<table>\n<tr><th>name</th><th>vr</th><th>type</th><th>unit</th><th>display unit</th>\
             <th>start</th><th>description</th><th>library field</th></tr>\n"
        ));
        for v in vars.iter().filter(|v| v.causality() == causality) {
            html.push_str(&format!(
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td><code>{}</code></td></tr>\n",
                escape(&v.name),
                v.value_reference,
                escape(&type_name(v)),
                escape(v.unit.unwrap_or(if v.var_type() == VarType::Real { "1" } else { "" })),
                escape(v.display_unit.unwrap_or("")),
                escape(&start_text(v)),
                escape(&v.description),
                escape(&v.field),
            ));
        }
        html.push_str("</table>\n");
    }
    html.push_str("<h2>Validation</h2>\n");
    // The table scripts/validate printed from this FMU's outputs, when it ran before packing.
    match fs::read_to_string(root.join("target/validation/table.txt")) {
        Ok(table) => {
            html.push_str("<p>The FMU's contact lengths against the paper's experiments (scripts/validate).</p>\n<pre>");
            html.push_str(&escape(&table));
            html.push_str("</pre>\n");
        }
        Err(_) => html.push_str("<p>No validation table was generated for this build (run scripts/validate).</p>\n"),
    }
    html.push_str("</body>\n</html>\n");
    html
}

fn package(out: &Path) -> Result<(), String> {
    let root = repository_root();
    let library = find_library()?;
    let xml = model_description_xml().map_err(|e| format!("model description: {e}"))?;
    if let Some(dir) = out.parent() {
        fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let file = File::create(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut zip = ZipWriter::new(file);
    let options = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let mut add = |name: &str, bytes: &[u8], mode: u32| -> Result<(), String> {
        zip.start_file(name, options.unix_permissions(mode)).map_err(|e| format!("{name}: {e}"))?;
        zip.write_all(bytes).map_err(|e| format!("{name}: {e}"))
    };
    add("modelDescription.xml", xml.as_bytes(), 0o644)?;
    let so = fs::read(&library).map_err(|e| format!("{}: {e}", library.display()))?;
    add(&format!("binaries/linux64/{MODEL_IDENTIFIER}.so"), &so, 0o755)?;
    let data = root.join("data");
    let mut csv: Vec<PathBuf> = fs::read_dir(&data)
        .map_err(|e| format!("{}: {e}", data.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "csv") && p.is_file())
        .collect();
    csv.sort();
    for path in csv {
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .ok_or_else(|| format!("{}: not UTF-8", path.display()))?;
        let bytes = fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        add(&format!("resources/{name}"), &bytes, 0o644)?;
    }
    add("documentation/index.html", documentation(&root).as_bytes(), 0o644)?;
    zip.finish().map_err(|e| format!("{}: {e}", out.display()))?;
    println!("wrote {} (library {})", out.display(), library.display());
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = match args.as_slice() {
        [] => repository_root().join("target/fmu/GrindingContact.fmu"),
        [flag, path] if flag == "--out" => PathBuf::from(path),
        _ => {
            eprintln!("usage: package-fmu [--out PATH]");
            return ExitCode::from(2);
        }
    };
    match package(&out) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("package-fmu: {e}");
            ExitCode::FAILURE
        }
    }
}
