//! Eight instances in eight threads at once against the same eight run one by one: every
//! output after initialisation and after two steps, and the serialised end state, identical
//! bit for bit.

use serde_json::json;

use crate::fmi::{status_name, Fmu, Instance, LOADS_M10, LOADS_M20, OK, WARNING};
use crate::{Outcome, Recorder};

const INSTANCES: usize = 8;

/// One instance's life: seed k, initialisation (its wheels cached in `cache`), two steps;
/// what it produced.
fn life(fmu: &Fmu, k: usize, cache: &std::path::Path) -> Result<(Vec<u64>, Vec<u8>), String> {
    let a = Instance::new(fmu, &format!("thread{k}"));
    let fail = |what: &str, s| format!("instance {k}: {what}: {}: {}", status_name(s), a.log.text());
    let s = a.initialise_in(k as i32 + 1, Some(&cache.to_string_lossy()));
    if s != OK && s != WARNING {
        return Err(fail("fmi2ExitInitializationMode", s));
    }
    let mut out = a.outputs()?;
    a.set_loads(LOADS_M20);
    let s = a.do_step(0.0, 1.0);
    if s != OK && s != WARNING {
        return Err(fail("fmi2DoStep", s));
    }
    out.extend(a.outputs()?);
    let mut loads = LOADS_M10;
    loads[0] *= 1.0 + k as f64 / 10.0;
    loads[1] = loads[0] * 0.5;
    a.set_loads(loads);
    let s = a.do_step(1.0, 0.5);
    if s != OK && s != WARNING {
        return Err(fail("fmi2DoStep", s));
    }
    out.extend(a.outputs()?);
    let st = a.get_state();
    let bytes = a.serialize(st);
    a.free_state(st);
    Ok((out, bytes))
}

/// A directory removed when dropped (also when a pass panics).
struct EmptiedOnDrop(std::path::PathBuf);

impl Drop for EmptiedOnDrop {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

pub fn run(fmu: &Fmu, rec: &mut Recorder) {
    // Each pass starts from an empty cache, so that the threaded pass builds its eight wheels
    // at once instead of reading what the first pass wrote. The same directory for both (it
    // is emptied between them): the cache setting is part of the serialised state.
    let guard =
        EmptiedOnDrop(std::env::temp_dir().join(format!("gc-torture-threads-{}", std::process::id())));
    let cache = guard.0.clone();
    let _ = std::fs::remove_dir_all(&cache);
    let t0 = std::time::Instant::now();
    let one_by_one: Vec<_> = (0..INSTANCES).map(|k| life(fmu, k, &cache)).collect();
    let sequential = t0.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&cache);
    assert!(!cache.exists(), "{} could not be emptied between the passes", cache.display());
    let t1 = std::time::Instant::now();
    let parallel: Vec<_> = std::thread::scope(|s| {
        let cache = &cache;
        let handles: Vec<_> = (0..INSTANCES).map(|k| s.spawn(move || life(fmu, k, cache))).collect();
        handles.into_iter().map(|h| h.join().unwrap_or_else(|_| Err("thread panicked".into()))).collect()
    });
    let threaded = t1.elapsed().as_secs_f64();
    drop(guard);
    rec.figure("one_by_one_seconds", json!((sequential * 10.0).round() / 10.0));
    rec.figure("eight_threads_seconds", json!((threaded * 10.0).round() / 10.0));
    for k in 0..INSTANCES {
        rec.case(format!("instance {k} (seed {}) in a thread = one by one", k + 1), || {
            match (&one_by_one[k], &parallel[k]) {
                (Ok((o1, b1)), Ok((o2, b2))) => {
                    let mut problems = Vec::new();
                    if o1 != o2 {
                        let n = o1.iter().zip(o2).filter(|(x, y)| x != y).count();
                        problems.push(format!("{n} of {} output values differ", o1.len()));
                    }
                    if b1 != b2 {
                        problems.push("the serialised end states differ".into());
                    }
                    let status = if problems.is_empty() {
                        format!("identical ({} values)", o1.len())
                    } else {
                        "different".into()
                    };
                    Outcome::new(status, problems)
                }
                (Err(e), _) | (_, Err(e)) => Outcome::new("failed", vec![e.clone()]),
            }
        });
    }
    rec.case("the eight wheels differ from each other (the seeds count)", || {
        let firsts: Vec<u64> = one_by_one.iter().filter_map(|r| r.as_ref().ok().map(|(o, _)| o[0])).collect();
        let mut distinct = firsts.clone();
        distinct.sort();
        distinct.dedup();
        let problems = if distinct.len() == INSTANCES {
            vec![]
        } else {
            vec![format!("only {} distinct l_c", distinct.len())]
        };
        Outcome::new(format!("{} distinct", distinct.len()), problems)
    });
    let _ = OK;
}
