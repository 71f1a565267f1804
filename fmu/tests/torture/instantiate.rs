//! fmi2Instantiate with wrong GUIDs, names, types, callbacks and resource locations: NULL and a
//! message for what is wrong, an instance for what is right; a valid instantiation still
//! works after each.

use std::ffi::{c_char, CString};
use std::os::unix::ffi::OsStrExt;

use crate::fmi::{guid, resource_uri, Callbacks, Fmu, Log, ERROR, WARNING};
use crate::{truncate, Outcome, Recorder};

/// A byte string passed as a C string (None: NULL).
type Arg = Option<Vec<u8>>;

fn c(s: &str) -> Arg {
    Some(s.as_bytes().to_vec())
}

struct Call {
    name: Arg,
    fmu_type: i32,
    guid: Arg,
    uri: Arg,
    callbacks: bool,
    logger: bool,
    logging_on: i32,
}

fn valid() -> Call {
    Call {
        name: c("torture"),
        fmu_type: 1,
        guid: c(&guid()),
        uri: c(&resource_uri()),
        callbacks: true,
        logger: true,
        logging_on: 0,
    }
}

/// Whether a valid instantiation works (the FMU kept no damage from the previous call).
fn valid_instantiation_works(fmu: &Fmu) -> Result<(), String> {
    let (p, _) = call(fmu, &valid());
    if p.is_null() {
        return Err("a valid fmi2Instantiate afterwards returned NULL".into());
    }
    // SAFETY: live instance.
    unsafe { (fmu.free_instance)(p) };
    Ok(())
}

fn call(fmu: &Fmu, k: &Call) -> (*mut std::ffi::c_void, Box<Log>) {
    // Boxed: the instance keeps the address as its componentEnvironment.
    let log = Box::new(Log::default());
    let mut callbacks = Callbacks::logging_into(&log);
    if !k.logger {
        callbacks.logger = None;
    }
    let cs = |a: &Arg| a.as_ref().map(|b| CString::new(b.clone()).expect("no NUL in test strings"));
    let (name, guid, uri) = (cs(&k.name), cs(&k.guid), cs(&k.uri));
    let ptr = |s: &Option<CString>| s.as_ref().map_or(std::ptr::null(), |s| s.as_ptr()) as *const c_char;
    let cb: *const Callbacks = if k.callbacks { &callbacks } else { std::ptr::null() };
    // SAFETY: NULL or valid strings; NULL or valid callbacks.
    let p = unsafe { (fmu.instantiate)(ptr(&name), k.fmu_type, ptr(&guid), ptr(&uri), cb, 0, k.logging_on) };
    (p, log)
}

/// The case: NULL with an Error message containing `fragment`, or an instance (optionally
/// with a Warning message containing `fragment`).
fn case(fmu: &Fmu, k: Call, want_null: bool, fragment: &str) -> Outcome {
    let (p, log) = call(fmu, &k);
    let mut problems = Vec::new();
    let status = if p.is_null() { "NULL" } else { "instance" };
    if want_null != p.is_null() {
        problems.push(format!("got {status} (documented: {})", if want_null { "NULL" } else { "instance" }));
    }
    if !fragment.is_empty() {
        let level = if want_null { ERROR } else { WARNING };
        if !log.has(level, &[fragment]) {
            problems
                .push(format!("no message containing {fragment:?} (log: {:?})", truncate(&log.text(), 400)));
        }
    }
    if !p.is_null() {
        // SAFETY: live instance, freed once.
        unsafe { (fmu.free_instance)(p) };
    }
    if let Err(e) = valid_instantiation_works(fmu) {
        problems.push(e);
    }
    Outcome::new(status, problems)
}

pub fn run(fmu: &Fmu, rec: &mut Recorder) {
    let g = guid();
    let tmp = std::env::temp_dir().join(format!("gc-torture-{}", std::process::id()));
    let spaced = tmp.join("x y");
    let non_utf8 = tmp.join(std::ffi::OsStr::from_bytes(b"r\xffs"));
    std::fs::create_dir_all(&spaced).expect("temp dir");
    std::fs::create_dir_all(&non_utf8).expect("temp dir");
    let file = tmp.join("plain-file");
    std::fs::write(&file, b"not a directory").expect("temp file");
    let t = tmp.display().to_string();

    // GUIDs.
    let mut flipped_case = g.clone();
    if let Some(i) = flipped_case.find(|ch: char| ch.is_ascii_lowercase()) {
        flipped_case.replace_range(i..i + 1, &flipped_case[i..i + 1].to_ascii_uppercase());
    }
    let guids: Vec<(&str, Arg)> = vec![
        ("NULL", None),
        ("empty", c("")),
        ("zeros", c("{00000000-0000-0000-0000-000000000000}")),
        ("one letter's case changed", c(&flipped_case)),
        ("without braces", c(g.trim_matches(|ch| ch == '{' || ch == '}'))),
        ("trailing space", c(&format!("{g} "))),
        ("1 MB long", Some(vec![b'{'; 1 << 20])),
        ("non-UTF-8", Some(b"{\xff\xfe-not-utf8}".to_vec())),
    ];
    for (what, guid) in guids {
        rec.case(format!("fmuGUID {what}"), || case(fmu, Call { guid, ..valid() }, true, "fmuGUID"));
    }
    rec.case("fmuGUID right", || case(fmu, valid(), false, ""));

    // Instance names.
    rec.case("instanceName NULL", || case(fmu, Call { name: None, ..valid() }, true, "instanceName"));
    rec.case("instanceName empty", || case(fmu, Call { name: c(""), ..valid() }, true, "instanceName"));
    rec.case("instanceName 1 MB long", || {
        case(fmu, Call { name: Some(vec![b'n'; 1 << 20]), ..valid() }, false, "")
    });
    rec.case("instanceName non-UTF-8", || {
        case(fmu, Call { name: Some(b"n\xff\xfe".to_vec()), ..valid() }, false, "")
    });
    rec.case("instanceName with printf and FMI escapes, logged escaped", || {
        let k = Call { name: c("%s%n%x#r1#"), logging_on: 1, ..valid() };
        let (p, log) = call(fmu, &k);
        let mut problems = Vec::new();
        if p.is_null() {
            problems.push("NULL".into());
        } else {
            // SAFETY: live instance.
            unsafe { (fmu.free_instance)(p) };
        }
        if !log.has(0, &["%%s%%n%%x##r1##"]) {
            problems.push(format!("the name is not escaped in the log: {:?}", log.text()));
        }
        Outcome::new(if p.is_null() { "NULL" } else { "instance" }, problems)
    });

    // FMU types and callbacks.
    for t in [0, 2, -1, i32::MAX, i32::MIN] {
        rec.case(format!("fmuType {t}"), || case(fmu, Call { fmu_type: t, ..valid() }, true, "fmuType"));
    }
    // No callbacks: no logger to name the problem through.
    rec.case("functions NULL (no logger to report through)", || {
        case(fmu, Call { callbacks: false, ..valid() }, true, "")
    });
    rec.case("logger NULL (silent instance)", || case(fmu, Call { logger: false, ..valid() }, false, ""));
    rec.case("loggingOn 2 (not fmi2True)", || case(fmu, Call { logging_on: 2, ..valid() }, false, ""));

    // Resource locations.
    let refused = |uri: &str| (c(uri), true, "fmuResourceLocation");
    let accepted = |uri: &str| (c(uri), false, "");
    let uris: Vec<(String, (Arg, bool, &str))> = vec![
        ("NULL (accepted, warning)".into(), (None, false, "fmuResourceLocation")),
        ("empty (accepted, warning)".into(), (c(""), false, "fmuResourceLocation")),
        ("file:///x%20y/ (missing)".into(), refused("file:///x%20y/")),
        ("file:/x (missing)".into(), refused("file:/x")),
        ("file:///no/such/folder".into(), refused("file:///no/such/folder")),
        ("plain absolute path of an existing folder".into(), refused(&t)),
        ("plain relative path".into(), refused("resources")),
        ("plain path of a missing folder".into(), refused("/no/such/folder")),
        ("file://otherhost/tmp".into(), refused("file://otherhost/tmp")),
        ("http://example.org/resources".into(), refused("http://example.org/resources")),
        ("file: alone".into(), refused("file:")),
        ("file:// alone".into(), refused("file://")),
        ("invalid escape %zz".into(), refused(&format!("file://{t}/%zz"))),
        ("truncated escape %2".into(), refused(&format!("file://{t}/%2"))),
        ("lone %".into(), refused(&format!("file://{t}/%"))),
        ("escaped NUL %00".into(), refused(&format!("file://{t}/x%00y"))),
        ("escaped non-UTF-8 bytes of a missing folder".into(), refused("file:///no/%FF%FE")),
        ("a regular file".into(), refused(&format!("file://{}", file.display()))),
        ("1 MB long".into(), refused(&format!("file:///{}", "a".repeat(1 << 20)))),
        ("file:///x%20y/ (existing)".into(), accepted(&format!("file://{t}/x%20y/"))),
        ("file:/ form (existing)".into(), accepted(&format!("file:{t}/x%20y"))),
        ("file://localhost/ form (existing)".into(), accepted(&format!("file://localhost{t}/x%20y"))),
        ("escaped non-UTF-8 name (existing)".into(), accepted(&format!("file://{t}/r%FFs"))),
        ("file:/// (the root folder)".into(), accepted("file:///")),
    ];
    for (what, (uri, want_null, fragment)) in uris {
        rec.case(format!("fmuResourceLocation {what}"), || {
            case(fmu, Call { uri, ..valid() }, want_null, fragment)
        });
    }
    rec.case("fmuResourceLocation non-UTF-8 bytes (not escaped)", || {
        case(fmu, Call { uri: Some(b"file:///no/\xff\xfe".to_vec()), ..valid() }, true, "fmuResourceLocation")
    });
    let _ = std::fs::remove_dir_all(&tmp);
}
