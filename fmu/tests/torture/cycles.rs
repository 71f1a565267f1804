//! Load, instantiate, use, free, unload, 1,000 times: the process's resident memory stays
//! flat. Then 1,000 instantiate/free cycles within one load. The first cycle initialises (the
//! instance's worker threads start) so that unloading after real work is tried too: after it
//! no thread of the library runs and the library is no longer mapped.

use serde_json::json;

use crate::fmi::{library_path, status_name, Fmu, Instance, OK, WARNING};
use crate::{Outcome, Recorder};

const CYCLES: usize = 1000;
/// Largest allowed growth of the resident memory between cycle 100 and cycle 1000.
const FLAT_BYTES: i64 = 2 << 20;

fn resident_bytes() -> i64 {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("/proc/self/statm");
    let pages: i64 = statm.split_whitespace().nth(1).and_then(|s| s.parse().ok()).expect("resident pages");
    // SAFETY: sysconf has no preconditions.
    pages * unsafe { libc::sysconf(libc::_SC_PAGESIZE) } as i64
}

fn library_mapped(path: &std::path::Path) -> bool {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    std::fs::read_to_string("/proc/self/maps").is_ok_and(|m| m.contains(&name))
}

fn threads() -> usize {
    std::fs::read_dir("/proc/self/task").map(|d| d.count()).unwrap_or(0)
}

/// One use of an instance without initialisation: parameters, a state, its bytes, back.
fn use_once(fmu: &Fmu, k: usize) -> Result<(), String> {
    let mut a = Instance::new(fmu, &format!("cycle{k}"));
    a.set_base(k as i32 % 100 + 1);
    let st = a.get_state();
    let bytes = a.serialize(st);
    let (s, back) = a.deserialize(&bytes);
    if s != OK {
        return Err(format!("fmi2DeSerializeFMUstate: {}: {}", status_name(s), a.log.text()));
    }
    if a.set_state(back) != OK {
        return Err(format!("fmi2SetFMUstate: {}", a.log.text()));
    }
    a.free_state(back);
    a.free_state(st);
    a.free();
    Ok(())
}

pub fn run(rec: &mut Recorder) {
    let path = library_path();
    let threads_before = threads();
    rec.case("load, initialise, step, free, unload", || {
        let fmu = Fmu::load(&path).expect("dlopen");
        let a = Instance::new(&fmu, "first");
        let s = a.initialise(1);
        let mut problems = Vec::new();
        if s != OK && s != WARNING {
            problems.push(format!("init: {}: {}", status_name(s), a.log.text()));
        }
        if a.do_step(0.0, 1.0) != OK {
            problems.push(format!("step: {}", a.log.text()));
        }
        let with_instance = threads();
        drop(a);
        if threads() != threads_before {
            problems.push(format!(
                "{} threads after fmi2FreeInstance, {threads_before} before the load ({with_instance} with the instance)",
                threads()
            ));
        }
        drop(fmu);
        if library_mapped(&path) {
            problems.push("the library is still mapped after dlclose".into());
        }
        Outcome::new("done", problems)
    });
    rec.figure("library_still_mapped_after_dlclose", json!(library_mapped(&path)));
    let mut samples = Vec::new();
    for k in 0..CYCLES {
        if matches!(k, 0 | 10 | 100 | 250 | 500 | 750) {
            samples.push((k, resident_bytes()));
        }
        rec.case(format!("load/instantiate/free/unload cycle {k}"), || {
            let fmu = match Fmu::load(&path) {
                Ok(f) => f,
                Err(e) => return Outcome::new("dlopen failed", vec![e]),
            };
            let r = use_once(&fmu, k);
            drop(fmu);
            Outcome::new(if r.is_ok() { "done" } else { "failed" }, r.err().into_iter().collect())
        });
    }
    samples.push((CYCLES, resident_bytes()));
    let fmu = Fmu::load(&path).expect("dlopen");
    let mut in_load = Vec::new();
    for k in 0..CYCLES {
        if matches!(k, 0 | 100 | 500) {
            in_load.push((k, resident_bytes()));
        }
        rec.case(format!("instantiate/free cycle {k} within one load"), || {
            let r = use_once(&fmu, k);
            Outcome::new(if r.is_ok() { "done" } else { "failed" }, r.err().into_iter().collect())
        });
    }
    in_load.push((CYCLES, resident_bytes()));
    drop(fmu);
    let mib = |b: i64| (b as f64 / (1 << 20) as f64 * 100.0).round() / 100.0;
    let growth = |s: &[(usize, i64)]| {
        let at = |k| s.iter().find(|(c, _)| *c == k).map(|x| x.1).expect("sample");
        at(CYCLES) - at(100)
    };
    rec.figure(
        "resident_MiB_load_cycles",
        json!(samples.iter().map(|(k, b)| json!({ "cycle": k, "MiB": mib(*b) })).collect::<Vec<_>>()),
    );
    rec.figure(
        "resident_MiB_instance_cycles",
        json!(in_load.iter().map(|(k, b)| json!({ "cycle": k, "MiB": mib(*b) })).collect::<Vec<_>>()),
    );
    for (what, s) in [("load/unload", &samples), ("instantiate/free", &in_load)] {
        let g = growth(s);
        rec.figure(&format!("growth_MiB_cycles_100_to_1000_{}", what.replace('/', "_")), json!(mib(g)));
        rec.case(format!("resident memory flat over {what} cycles 100..1000"), || {
            let problems = if g <= FLAT_BYTES { vec![] } else { vec![format!("grew {:.2} MiB", mib(g))] };
            Outcome::new(format!("{:+.2} MiB", mib(g)), problems)
        });
    }
}
