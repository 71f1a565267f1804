//! Packs `GrindingContact.fmu`: modelDescription.xml (from the variable table), the built
//! shared library, resources/ (the repository's data/*.csv), the icon model.png and
//! documentation/index.html.
//!
//! Usage: `cargo run --release -p grinding-contact-fmu --bin package-fmu [-- --out PATH]
//! [--library PATH] [--icon PATH]`.
//! The library is `--library` (scripts/build-fmu-library builds the glibc 2.17 one and the
//! scripts pass it), else the one beside this executable (same profile), else
//! `$CARGO_TARGET_DIR/release` or `target/release`. The icon is `--icon`, else drawn by the
//! `grindcontact icon` beside this executable. generationDateAndTime is `$SOURCE_DATE_EPOCH`
//! when set, else the time of the repository's HEAD commit (reproducible builds). Default
//! output: `target/fmu/GrindingContact.fmu` under the repository root.

use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use model_description::{
    date_time_utc, model_description_xml, variables, Causality, Value, VarType, Variable, GENERATION_TOOL,
    MODEL_IDENTIFIER,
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

/// The icon: `grindcontact icon` from beside this executable, written next to `out`.
fn draw_icon(out: &Path) -> Result<PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| format!("cannot find this executable: {e}"))?;
    let cli = exe.with_file_name("grindcontact");
    if !cli.is_file() {
        return Err(format!(
            "{} not found: build the workspace (cargo build --release --workspace) or pass --icon PATH",
            cli.display()
        ));
    }
    let icon = out.with_file_name("model.png");
    let status = std::process::Command::new(&cli)
        .arg("icon")
        .arg(&icon)
        .stdout(std::process::Stdio::null())
        .status()
        .map_err(|e| format!("{}: {e}", cli.display()))?;
    if !status.success() {
        return Err(format!("{} icon {} failed ({status})", cli.display(), icon.display()));
    }
    Ok(icon)
}

/// generationDateAndTime: `$SOURCE_DATE_EPOCH` (Unix seconds), else the committer time of
/// the repository's HEAD, so that packing the same commit twice gives the same description.
fn generation_date(root: &Path) -> Result<String, String> {
    let (seconds, source) = match std::env::var("SOURCE_DATE_EPOCH") {
        Ok(text) => (text, "SOURCE_DATE_EPOCH".to_string()),
        Err(_) => {
            let output = std::process::Command::new("git")
                .arg("-C")
                .arg(root)
                .args(["log", "-1", "--format=%ct"])
                .output()
                .map_err(|e| format!("git (for the commit time): {e}; set SOURCE_DATE_EPOCH"))?;
            if !output.status.success() {
                return Err(format!(
                    "git log -1 in {} failed ({}): not a git checkout? set SOURCE_DATE_EPOCH",
                    root.display(),
                    String::from_utf8_lossy(&output.stderr).trim()
                ));
            }
            (String::from_utf8_lossy(&output.stdout).trim().to_string(), "the HEAD commit time".to_string())
        }
    };
    let seconds: i64 = seconds.parse().map_err(|_| {
        format!("{source} = '{seconds}' is no Unix time (whole seconds since 1970-01-01T00:00:00Z)")
    })?;
    Ok(date_time_utc(seconds))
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
            let items: Vec<String> = ty.items.iter().map(|(n, x, _)| format!("{x} = {n}")).collect();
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

fn documentation(root: &Path, generation_date: &str) -> String {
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
    html.push_str(&format!("<p>Generated {} by {}.</p>\n", escape(generation_date), escape(GENERATION_TOOL)));
    html.push_str(
        "<p>The default experiment is one step of 1 s from 0 s; its tolerance is the default of the \
         <code>tolerance</code> parameter (the relative equilibrium residual). The FMU does not read \
         the tolerance of fmi2SetupExperiment: set the parameter instead.</p>\n\
         <p>Loads: give each load change its own time point. The loads of a step are those set \
         before it; a host that reads an input table with a repeated time point as a step change \
         (fmpy, fmusim) and one that takes the first row at that time (PyFMI, the FMU Compliance \
         Checker) both apply a change that sits at its own time point.</p>\n",
    );
    let enumerations: Vec<String> = variables()
        .iter()
        .filter(|v| matches!(v.var_type(), VarType::Enumeration(_)))
        .map(|v| format!("<code>{}</code>", escape(&v.name)))
        .collect();
    html.push_str(&format!(
        "<p>The Enumeration parameters ({}) have defaults that need no setting. Hosts that do not support \
         FMI 2.0 Enumerations (libcosim / OSP) leave them at those defaults.</p>\n",
        enumerations.join(", ")
    ));
    for (title, causality) in
        [("Inputs", Causality::Input), ("Outputs", Causality::Output), ("Parameters", Causality::Parameter)]
    {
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
            html.push_str(
                "<p>The FMU's contact lengths against the paper's experiments (scripts/validate).</p>\n<pre>",
            );
            html.push_str(&escape(&table));
            html.push_str("</pre>\n");
        }
        Err(_) => {
            html.push_str("<p>No validation table was generated for this build (run scripts/validate).</p>\n")
        }
    }
    html.push_str("</body>\n</html>\n");
    html
}

/// What to pack, from the command line.
struct Options {
    out: PathBuf,
    library: Option<PathBuf>,
    icon: Option<PathBuf>,
}

fn package(options: &Options) -> Result<(), String> {
    let out = options.out.as_path();
    let root = repository_root();
    let library = match &options.library {
        Some(path) if path.is_file() => path.clone(),
        Some(path) => return Err(format!("--library {}: no such file", path.display())),
        None => find_library()?,
    };
    let date = generation_date(&root)?;
    let xml = model_description_xml(Some(&date)).map_err(|e| format!("model description: {e}"))?;
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    // Every entry is read before the archive is written: bad input leaves no FMU behind.
    let mut entries: Vec<(String, Vec<u8>, u32)> =
        vec![("modelDescription.xml".into(), xml.into_bytes(), 0o644)];
    let so = fs::read(&library).map_err(|e| format!("{}: {e}", library.display()))?;
    entries.push((format!("binaries/linux64/{MODEL_IDENTIFIER}.so"), so, 0o755));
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
        entries.push((format!("resources/{name}"), bytes, 0o644));
    }
    let icon = match &options.icon {
        Some(path) => path.clone(),
        None => draw_icon(out)?,
    };
    let png = fs::read(&icon).map_err(|e| format!("icon {}: {e}", icon.display()))?;
    if !png.starts_with(b"\x89PNG\r\n\x1a\n") {
        return Err(format!("icon {}: not a PNG file", icon.display()));
    }
    entries.push(("model.png".into(), png, 0o644));
    entries.push(("documentation/index.html".into(), documentation(&root, &date).into_bytes(), 0o644));

    // Written beside the output and renamed: a reader never sees half an FMU.
    let partial = out.with_extension("fmu.partial");
    let write = || -> Result<(), String> {
        let file = File::create(&partial).map_err(|e| format!("{}: {e}", partial.display()))?;
        let mut zip = ZipWriter::new(file);
        let entry = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated);
        for (name, bytes, mode) in &entries {
            zip.start_file(name.as_str(), entry.unix_permissions(*mode))
                .map_err(|e| format!("{name}: {e}"))?;
            zip.write_all(bytes).map_err(|e| format!("{name}: {e}"))?;
        }
        zip.finish().map_err(|e| format!("{}: {e}", partial.display()))?;
        fs::rename(&partial, out).map_err(|e| format!("{} -> {}: {e}", partial.display(), out.display()))
    };
    if let Err(e) = write() {
        let _ = fs::remove_file(&partial);
        return Err(e);
    }
    println!("wrote {} (library {})", out.display(), library.display());
    Ok(())
}

fn main() -> ExitCode {
    const USAGE: &str = "usage: package-fmu [--out PATH] [--library PATH] [--icon PATH]";
    let mut options =
        Options { out: repository_root().join("target/fmu/GrindingContact.fmu"), library: None, icon: None };
    let mut args = std::env::args().skip(1);
    while let Some(flag) = args.next() {
        let slot = match flag.as_str() {
            "--out" => None,
            "--library" => Some(&mut options.library),
            "--icon" => Some(&mut options.icon),
            "-h" | "--help" => {
                println!("{USAGE}");
                return ExitCode::SUCCESS;
            }
            _ => {
                eprintln!("package-fmu: unknown argument '{flag}'\n{USAGE}");
                return ExitCode::from(2);
            }
        };
        let Some(value) = args.next() else {
            eprintln!("package-fmu: {flag} needs a path\n{USAGE}");
            return ExitCode::from(2);
        };
        match slot {
            None => options.out = PathBuf::from(value),
            Some(slot) => *slot = Some(PathBuf::from(value)),
        }
    }
    match package(&options) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("package-fmu: {e}");
            ExitCode::FAILURE
        }
    }
}
