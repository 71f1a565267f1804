//! Torture test of the FMU as a host sees it: `libGrindingContact.so` opened with dlopen and
//! driven through the raw FMI 2.0 C API with every kind of misuse (docs/ROBUSTNESS.md).
//!
//! The test binary is its own harness (`harness = false`). Run without arguments it is the
//! parent: it re-runs itself once per category (a child process, `GC_TORTURE_CHILD`), so that
//! a crash of the FMU is a counted failure of one case, not a dead test run. A child writes one
//! JSON line when a case starts and one when it ends; when a child dies (a signal, an abort) or
//! hangs, the parent records the case that was running as a crash or a hang and starts a new
//! child from the next case. At the end the parent writes the counts per category to
//! `target/robustness/torture.json` and `torture.txt` (`torture-partial.*` for a partial run)
//! and fails if any case failed.
//!
//! Environment: `GC_FMU_SO` tortures another build of the library (e.g. the one packed in the
//! FMU); `GC_TORTURE_STATE_CASES` sets the number of random state mutations (default 12,000);
//! `GC_TORTURE_ONLY=states,values` runs only some categories (`selftest`: a segfault and an
//! abort, to see them counted).

mod arguments;
mod cycles;
mod fmi;
mod instantiate;
mod sequence;
mod states;
mod threads;
mod values;

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use serde_json::{json, Value};

use fmi::{status_name, Log, Status, OK};

/// The categories, each run in its own child process(es): (name, shards).
const CATEGORIES: [(&str, usize); 7] = [
    ("values", 2),
    ("states", 1),
    ("threads", 1),
    ("sequence", 1),
    ("arguments", 1),
    ("instantiate", 1),
    ("cycles", 1),
];

/// A child that takes longer than this is killed and its running case counted as a hang.
const CHILD_TIMEOUT: Duration = Duration::from_secs(600);

/// Child processes run at the same time (the machine has few cores; each child's model build
/// is parallel too).
const PARALLEL_CHILDREN: usize = 2;

/// The result of one case.
pub struct Outcome {
    /// What the FMU returned (a status name, "NULL", "non-NULL", ...).
    pub status: String,
    /// Whether it is the documented result, with its log message, and the instance is usable.
    pub pass: bool,
    /// What was wrong, or a short note.
    pub detail: String,
}

impl Outcome {
    pub fn new(status: impl Into<String>, problems: Vec<String>) -> Self {
        Self { status: status.into(), pass: problems.is_empty(), detail: problems.join("; ") }
    }
}

/// Checks a status against the documented ones: a non-OK status needs a message with that
/// status containing every fragment.
pub fn expect_status(
    problems: &mut Vec<String>,
    got: Status,
    expected: &[Status],
    log: &Log,
    fragments: &[&str],
) {
    if !expected.contains(&got) {
        let names: Vec<String> = expected.iter().map(|&s| status_name(s)).collect();
        problems.push(format!("got {} (documented: {})", status_name(got), names.join(" or ")));
    }
    // The FMI layer catches panics; none should happen at all.
    if log.records().iter().any(|r| r.message.contains("(panic:")) {
        problems.push(format!("a panic reached the FMI layer: {:?}", truncate(&log.text(), 600)));
    }
    if got != OK && !log.has(got, fragments) {
        problems.push(format!(
            "no {} message containing {fragments:?} (log: {:?})",
            status_name(got),
            truncate(&log.text(), 600)
        ));
    }
}

pub fn truncate(s: &str, n: usize) -> String {
    if s.len() <= n {
        return s.to_string();
    }
    let mut end = n;
    while !s.is_char_boundary(end) {
        end -= 1;
    }
    format!("{}... ({} bytes)", &s[..end], s.len())
}

/// The child's side: runs the cases of one category from index `from` on and reports each.
pub struct Recorder {
    out: File,
    from: usize,
    next: usize,
    /// Shard k of n: the case-generating code may use it to split its cases.
    pub shard: (usize, usize),
    /// Figures a category wants in the report (e.g. resident memory).
    pub figures: BTreeMap<String, Value>,
}

impl Recorder {
    /// Runs case `name` unless it lies before the start index.
    pub fn case(&mut self, name: impl Into<String>, body: impl FnOnce() -> Outcome) {
        let index = self.next;
        self.next += 1;
        if index < self.from {
            return;
        }
        let name = name.into();
        self.line(json!({ "start": index, "case": name }));
        let outcome = catch_unwind(AssertUnwindSafe(body)).unwrap_or_else(|panic| {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            Outcome::new("test failure", vec![format!("the test itself panicked: {what}")])
        });
        self.line(json!({
            "done": index,
            "case": name,
            "status": outcome.status,
            "pass": outcome.pass,
            "detail": outcome.detail,
        }));
    }

    /// Whether case number `index` (the next one) will run.
    pub fn will_run_next(&self) -> bool {
        self.next >= self.from
    }

    pub fn figure(&mut self, key: &str, value: Value) {
        self.figures.insert(key.to_string(), value.clone());
        self.line(json!({ "figure": key, "value": value }));
    }

    fn line(&mut self, v: Value) {
        // One write per line, flushed: the parent reads what a crashed child left.
        let mut text = v.to_string();
        text.push('\n');
        self.out.write_all(text.as_bytes()).expect("write report");
        self.out.flush().expect("flush report");
    }
}

/// Proof that the harness counts what kills a child (`GC_TORTURE_ONLY=selftest`, not in the
/// default run): a segfault and an abort between passing cases; the run must report 2
/// crashes and 2 passes, and exit 1.
fn selftest(rec: &mut Recorder) {
    rec.case("passes", || Outcome::new("fine", vec![]));
    // SAFETY: deliberately none: the child dies here.
    rec.case("segfault", || unsafe {
        std::ptr::null_mut::<u8>().write_volatile(1);
        Outcome::new("alive?", vec!["survived SIGSEGV".into()])
    });
    rec.case("abort", || std::process::abort());
    rec.case("passes after the crashes", || Outcome::new("fine", vec![]));
}

fn child(category: &str) {
    let out_path = std::env::var("GC_TORTURE_OUT").expect("GC_TORTURE_OUT");
    let from = std::env::var("GC_TORTURE_FROM").ok().and_then(|s| s.parse().ok()).unwrap_or(0);
    let shard = std::env::var("GC_TORTURE_SHARD")
        .ok()
        .and_then(|s| {
            let (k, n) = s.split_once('/')?;
            Some((k.parse().ok()?, n.parse().ok()?))
        })
        .unwrap_or((0, 1));
    let out = OpenOptions::new().append(true).create(true).open(&out_path).expect("report file");
    let mut rec = Recorder { out, from, next: 0, shard, figures: BTreeMap::new() };
    let fmu = fmi::Fmu::load(&fmi::library_path()).unwrap_or_else(|e| panic!("{e}"));
    match category {
        "instantiate" => instantiate::run(&fmu, &mut rec),
        "sequence" => sequence::run(&fmu, &mut rec),
        "arguments" => arguments::run(&fmu, &mut rec),
        "values" => values::run(&fmu, &mut rec),
        "states" => states::run(&fmu, &mut rec),
        "threads" => threads::run(&fmu, &mut rec),
        "selftest" => selftest(&mut rec),
        // The cycles load and unload the library themselves.
        "cycles" => {
            drop(fmu);
            cycles::run(&mut rec)
        }
        other => panic!("unknown category {other}"),
    }
    rec.line(json!({ "finished": true }));
}

/// What the parent gathered of one category (all its shards and restarts).
#[derive(Default)]
struct Tally {
    cases: usize,
    passed: usize,
    statuses: BTreeMap<String, usize>,
    failures: Vec<String>,
    crashes: Vec<String>,
    hangs: Vec<String>,
    figures: BTreeMap<String, Value>,
    seconds: f64,
}

fn target_dir() -> PathBuf {
    if let Some(d) = std::env::var_os("CARGO_TARGET_DIR") {
        return PathBuf::from(d);
    }
    let exe = std::env::current_exe().expect("test binary path");
    // target/<profile>/deps/torture-<hash>
    exe.ancestors().nth(3).expect("target dir").to_path_buf()
}

/// Runs one shard of a category to its end, restarting after crashes and hangs.
fn run_job(category: &str, shard: usize, shards: usize, dir: &Path, tally: &Mutex<Tally>) {
    let stem = format!("{category}-{shard}");
    let report = dir.join(format!("{stem}.jsonl"));
    let _ = std::fs::remove_file(&report);
    let child_log = File::create(dir.join(format!("{stem}.log"))).expect("child log");
    let exe = std::env::current_exe().expect("test binary path");
    let started = Instant::now();
    let mut from = 0usize;
    let mut seen_lines = 0usize;
    loop {
        let mut child = Command::new(&exe)
            .env("GC_TORTURE_CHILD", category)
            .env("GC_TORTURE_SHARD", format!("{shard}/{shards}"))
            .env("GC_TORTURE_FROM", from.to_string())
            .env("GC_TORTURE_OUT", &report)
            .stdin(Stdio::null())
            .stdout(child_log.try_clone().expect("log"))
            .stderr(child_log.try_clone().expect("log"))
            .spawn()
            .expect("spawn child");
        let spawned = Instant::now();
        let (exit, timed_out) = loop {
            if let Some(status) = child.try_wait().expect("wait") {
                break (status, false);
            }
            if spawned.elapsed() > CHILD_TIMEOUT {
                let _ = child.kill();
                break (child.wait().expect("wait"), true);
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        let lines: Vec<Value> = BufReader::new(File::open(&report).expect("report"))
            .lines()
            .map_while(Result::ok)
            .filter_map(|l| serde_json::from_str(&l).ok())
            .collect();
        let new = &lines[seen_lines.min(lines.len())..];
        seen_lines = lines.len();
        let mut running: Option<(usize, String)> = None;
        let mut finished = false;
        let mut t = tally.lock().expect("tally");
        for v in new {
            if let Some(i) = v.get("start").and_then(Value::as_u64) {
                running = Some((i as usize, v["case"].as_str().unwrap_or("").to_string()));
            } else if v.get("done").is_some() {
                running = None;
                t.cases += 1;
                let status = v["status"].as_str().unwrap_or("?").to_string();
                *t.statuses.entry(status.clone()).or_default() += 1;
                if v["pass"].as_bool() == Some(true) {
                    t.passed += 1;
                } else {
                    t.failures.push(format!(
                        "{}: {} -> {status}: {}",
                        category,
                        v["case"].as_str().unwrap_or(""),
                        v["detail"].as_str().unwrap_or("")
                    ));
                }
            } else if let Some(key) = v.get("figure").and_then(Value::as_str) {
                t.figures.insert(key.to_string(), v["value"].clone());
            } else if v.get("finished").is_some() {
                finished = true;
            }
        }
        if finished && exit.success() {
            break;
        }
        let how =
            if timed_out { format!("hang (killed after {CHILD_TIMEOUT:?})") } else { format!("{exit}") };
        match running {
            Some((i, name)) => {
                t.cases += 1;
                *t.statuses.entry(if timed_out { "hang" } else { "crash" }.into()).or_default() += 1;
                let entry = format!("{category}: case {i} {name}: {how}");
                if timed_out {
                    t.hangs.push(entry);
                } else {
                    t.crashes.push(entry);
                }
                from = i + 1;
            }
            None => {
                // Died outside a case (setup or teardown): count it and stop this shard.
                t.crashes.push(format!("{category} shard {shard}: outside any case: {how}"));
                break;
            }
        }
    }
    tally.lock().expect("tally").seconds += started.elapsed().as_secs_f64();
}

fn parent() {
    let dir = target_dir().join("robustness");
    std::fs::create_dir_all(&dir).expect("target/robustness");
    let library = fmi::library_path();
    assert!(
        library.is_file(),
        "{} not found: cargo builds it with this test (`cargo test --release -p grinding-contact-fmu`)",
        library.display()
    );
    let only: Option<Vec<String>> =
        std::env::var("GC_TORTURE_ONLY").ok().map(|s| s.split(',').map(str::to_string).collect());
    let selftest = [("selftest", 1usize)];
    let jobs: Vec<(&str, usize, usize)> = CATEGORIES
        .iter()
        .chain(if only.as_ref().is_some_and(|o| o.iter().any(|x| x == "selftest")) {
            &selftest[..]
        } else {
            &[]
        })
        .filter(|(c, _)| only.as_ref().is_none_or(|o| o.iter().any(|x| x == c)))
        .flat_map(|&(c, n)| (0..n).map(move |k| (c, k, n)))
        .collect();
    let tallies: BTreeMap<&str, Mutex<Tally>> =
        jobs.iter().map(|&(c, _, _)| (c, Mutex::new(Tally::default()))).collect();
    let queue = Mutex::new(jobs.clone());
    let started = Instant::now();
    std::thread::scope(|s| {
        for _ in 0..PARALLEL_CHILDREN {
            s.spawn(|| loop {
                let Some((c, k, n)) = queue.lock().expect("queue").pop() else { break };
                let t0 = Instant::now();
                run_job(c, k, n, &dir, &tallies[c]);
                println!("torture: {c} shard {k}/{n} done in {:.1} s", t0.elapsed().as_secs_f64());
            });
        }
    });
    let wall = started.elapsed().as_secs_f64();

    let mut table = String::new();
    table.push_str("| category | cases | passed | statuses | crashes | hangs | child time [s] |\n");
    table.push_str("| --- | ---: | ---: | --- | ---: | ---: | ---: |\n");
    let mut report = serde_json::Map::new();
    let mut total = Tally::default();
    let order: Vec<&str> = tallies.keys().copied().collect();
    let display_order =
        ["instantiate", "sequence", "arguments", "values", "states", "threads", "cycles", "selftest"];
    for c in display_order.iter().filter(|c| order.contains(c)) {
        let t = tallies[c].lock().expect("tally");
        let statuses: Vec<String> = t.statuses.iter().map(|(k, v)| format!("{k} {v}")).collect();
        table.push_str(&format!(
            "| {c} | {} | {} | {} | {} | {} | {:.1} |\n",
            t.cases,
            t.passed,
            statuses.join(", "),
            t.crashes.len(),
            t.hangs.len(),
            t.seconds
        ));
        report.insert(
            c.to_string(),
            json!({
                "cases": t.cases,
                "passed": t.passed,
                "statuses": t.statuses,
                "failures": t.failures,
                "crashes": t.crashes,
                "hangs": t.hangs,
                "figures": t.figures,
                "seconds": t.seconds,
            }),
        );
        total.cases += t.cases;
        total.passed += t.passed;
        total.failures.extend(t.failures.iter().cloned());
        total.crashes.extend(t.crashes.iter().cloned());
        total.hangs.extend(t.hangs.iter().cloned());
        for (k, v) in &t.figures {
            table.push_str(&format!("|   {c}: {k} | {v} | | | | | |\n"));
        }
    }
    table.push_str(&format!(
        "| total | {} | {} | | {} | {} | wall {wall:.1} |\n",
        total.cases,
        total.passed,
        total.crashes.len(),
        total.hangs.len()
    ));
    report.insert(
        "total".into(),
        json!({
            "cases": total.cases,
            "passed": total.passed,
            "failed": total.failures.len(),
            "crashes": total.crashes.len(),
            "hangs": total.hangs.len(),
            "wall_seconds": wall,
            "library": library.display().to_string(),
        }),
    );
    // A partial run (GC_TORTURE_ONLY) does not overwrite the full run's figures.
    let stem = if only.is_some() { "torture-partial" } else { "torture" };
    let json_path = dir.join(format!("{stem}.json"));
    let text = serde_json::to_string_pretty(&Value::Object(report)).expect("json");
    std::fs::write(&json_path, text).expect("report json");
    std::fs::write(dir.join(format!("{stem}.txt")), &table).expect("report txt");
    println!("{table}");
    println!("torture: report in {}", json_path.display());
    for f in total.failures.iter().take(40) {
        println!("FAILED {f}");
    }
    for f in total.crashes.iter().chain(&total.hangs) {
        println!("CRASH/HANG {f}");
    }
    if !(total.failures.is_empty() && total.crashes.is_empty() && total.hangs.is_empty()) {
        eprintln!(
            "torture: {} failed, {} crashes, {} hangs of {} cases",
            total.failures.len(),
            total.crashes.len(),
            total.hangs.len(),
            total.cases
        );
        std::process::exit(1);
    }
    println!("torture: all {} cases passed, 0 crashes, 0 hangs ({wall:.1} s)", total.cases);
}

fn main() {
    match std::env::var("GC_TORTURE_CHILD") {
        Ok(category) => child(&category),
        Err(_) => {
            // `cargo test -- --list` and filters: this binary is one test.
            if std::env::args().any(|a| a == "--list") {
                println!("torture: test");
                return;
            }
            // `cargo test -- --ignored` (scripts/test --slow) runs the ignored tests only:
            // this one is not ignored, and has run already.
            if std::env::args().any(|a| a == "--ignored") {
                eprintln!("torture: not ignored, so not run under --ignored");
                return;
            }
            parent()
        }
    }
}
