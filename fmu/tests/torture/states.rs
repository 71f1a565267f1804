//! Serialised FMU states, corrupt in every way: every truncation, seeded random bit flips,
//! byte edits, random bytes, other versions and GUIDs, lying lengths, and payloads that pass
//! the envelope (recomputed checksum) but say something odd. fmi2DeSerializeFMUstate must
//! refuse the corrupt ones with fmi2Error and a message, leave the host's slot as it was, and
//! the instance must go on from the good state.
//!
//! The layout is the documented one (fmu/src/state.rs): magic `GCFMUST\0`, format version
//! (u32 LE), payload length (u64 LE), JSON payload, FNV-1a 64 of all preceding bytes (u64
//! LE). It is re-implemented here, not borrowed from the FMU.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};

use crate::fmi::{status_name, Fmu, State, Status, ERROR, OK, WARNING};
use crate::sequence::{setup, usable};
use crate::{expect_status, Outcome, Recorder};

const HEADER: usize = 20;
const TRAILER: usize = 8;

fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// The envelope around `payload` with the given version.
pub fn envelope(version: u32, payload: &[u8]) -> Vec<u8> {
    let mut out = b"GCFMUST\0".to_vec();
    out.extend_from_slice(&version.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload);
    let c = fnv1a64(&out);
    out.extend_from_slice(&c.to_le_bytes());
    out
}

/// Recomputes the checksum after an edit.
fn reseal(mut bytes: Vec<u8>) -> Vec<u8> {
    let n = bytes.len() - TRAILER;
    let c = fnv1a64(&bytes[..n]);
    bytes[n..].copy_from_slice(&c.to_le_bytes());
    bytes
}

pub fn payload(bytes: &[u8]) -> Value {
    serde_json::from_slice(&bytes[HEADER..bytes.len() - TRAILER]).expect("a good state's payload is JSON")
}

/// The good state with its JSON payload edited (and a valid envelope).
pub fn with_payload(bytes: &[u8], edit: impl FnOnce(&mut Value)) -> Vec<u8> {
    let mut p = payload(bytes);
    edit(&mut p);
    envelope(1, &serde_json::to_vec(&p).expect("json"))
}

/// Every JSON pointer of the payload (objects' members and arrays' elements).
fn pointers(v: &Value, at: String, out: &mut Vec<String>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                let p = format!("{at}/{k}");
                out.push(p.clone());
                pointers(x, p, out);
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                let p = format!("{at}/{i}");
                out.push(p.clone());
                pointers(x, p, out);
            }
        }
        _ => {}
    }
}

/// One random structure-aware edit of the payload: (description, new payload bytes, whether
/// the edit touched the parameters).
fn json_mutation(good: &Value, rng: &mut ChaCha8Rng) -> (String, Vec<u8>, bool) {
    let mut all = Vec::new();
    pointers(good, String::new(), &mut all);
    let target = all[rng.random_range(0..all.len())].clone();
    let mut p = good.clone();
    let replacements = [
        json!(null),
        json!(true),
        json!(0),
        json!(-1),
        json!(1.5),
        json!(1e308),
        json!(-1e308),
        json!(u64::MAX),
        json!(""),
        json!("x"),
        json!("Error"),
        json!("Bogus"),
        json!([]),
        json!({}),
        json!("A".repeat(100_000)),
    ];
    let op = rng.random_range(0..replacements.len() + 2);
    let description;
    if op < replacements.len() {
        let r = replacements[op].clone();
        description = format!("{target} = {}", crate::truncate(&r.to_string(), 40));
        if let Some(slot) = p.pointer_mut(&target) {
            *slot = r;
        }
    } else if op == replacements.len() {
        description = format!("{target} removed");
        let (parent, key) = target.rsplit_once('/').expect("pointer");
        let holder = if parent.is_empty() { Some(&mut p) } else { p.pointer_mut(parent) };
        match holder {
            Some(Value::Object(m)) => {
                m.remove(key);
            }
            Some(Value::Array(a)) => {
                if let Some(i) = key.parse::<usize>().ok().filter(|&i| i < a.len()) {
                    a.remove(i);
                }
            }
            _ => {}
        }
    } else {
        description = format!("unknown member added beside {target}");
        let (parent, _) = target.rsplit_once('/').expect("pointer");
        let holder = if parent.is_empty() { Some(&mut p) } else { p.pointer_mut(parent) };
        if let Some(Value::Object(m)) = holder {
            m.insert("zzUnknown".into(), json!(1));
        }
    }
    let touched_parameters = target.starts_with("/parameters") || target.starts_with("/guid");
    (description, serde_json::to_vec(&p).expect("json"), touched_parameters)
}

/// What the FMU did with one serialised state.
struct Probe {
    status: Status,
    problems: Vec<String>,
}

/// Deserialises `bytes` (into a NULL slot, or into a live state when `into_live`), checks the
/// result against `expect_refused`, and, when accepted, restores and exercises the state.
fn probe(
    fmu: &Fmu,
    s: &crate::sequence::Setup,
    bytes: &[u8],
    expect_refused: bool,
    step_if_accepted: bool,
    into_live: bool,
) -> Probe {
    let a = &s.a;
    let mut problems = Vec::new();
    a.log.clear();
    let live = if into_live { a.get_state() } else { std::ptr::null_mut() };
    let mut slot: State = live;
    // SAFETY: bytes.len() readable bytes; slot NULL or a live state of this FMU.
    let status = unsafe { (fmu.deserialize)(a.c, bytes.as_ptr().cast(), bytes.len(), &mut slot) };
    if expect_refused {
        expect_status(&mut problems, status, &[ERROR], &a.log, &["fmi2DeSerializeFMUstate", "FMU state"]);
    } else {
        expect_status(&mut problems, status, &[OK, ERROR], &a.log, &["fmi2DeSerializeFMUstate"]);
    }
    if status != OK && slot != live {
        problems.push(format!("refused, but the slot changed from {live:?} to {slot:?}"));
    }
    if status == OK && !slot.is_null() {
        // Accepted: restoring it and reading outputs must work or be refused with a message.
        a.log.clear();
        let r = a.set_state(slot);
        expect_status(&mut problems, r, &[OK, ERROR], &a.log, &["fmi2SetFMUstate"]);
        if r == OK {
            let mut x = [0.0];
            a.log.clear();
            // SAFETY: one value reference, one slot.
            let g = unsafe { (fmu.get_real)(a.c, [crate::fmi::vr("lc")].as_ptr(), 1, x.as_mut_ptr()) };
            expect_status(&mut problems, g, &[OK, ERROR], &a.log, &["fmi2GetReal"]);
            if step_if_accepted {
                a.log.clear();
                let d = a.do_step(a.time(), 1.0);
                expect_status(&mut problems, d, &[OK, WARNING, ERROR], &a.log, &["fmi2DoStep"]);
            }
        }
    }
    if !slot.is_null() && (status == OK || into_live) {
        a.free_state(slot);
    }
    Probe { status, problems }
}

/// Cheap check after every case (the reference state restores and gives the reference lc);
/// the full one (a step) every `FULL_EVERY` cases.
const FULL_EVERY: usize = 250;

fn after(s: &crate::sequence::Setup, index: usize, problems: &mut Vec<String>) {
    if index % FULL_EVERY == 0 {
        if let Err(e) = usable(&s.a, s.step_state, &s.reference) {
            problems.push(e);
        }
        return;
    }
    if s.a.set_state(s.step_state) != OK {
        problems.push(format!("the reference state does not restore: {}", s.a.log.text()));
        return;
    }
    match s.a.outputs() {
        Ok(o) if o == s.reference => {}
        Ok(_) => problems.push("outputs after restoring the reference state differ".into()),
        Err(e) => problems.push(e),
    }
}

pub fn run(fmu: &Fmu, rec: &mut Recorder) {
    let s = setup(fmu);
    let good = s.bytes.clone();
    let good_payload = payload(&good);
    let n = good.len();
    rec.figure("serialised_state_bytes", json!(n));
    let mut index = 0usize;
    let mut case = |rec: &mut Recorder, name: String, bytes: Vec<u8>, refused: bool, step: bool| {
        let i = index;
        index += 1;
        rec.case(name, || {
            let mut p = probe(fmu, &s, &bytes, refused, step, i % 4 == 3);
            after(&s, i, &mut p.problems);
            Outcome::new(status_name(p.status), p.problems)
        });
    };

    case(rec, "the good state (accepted)".into(), good.clone(), false, true);
    for len in 0..n {
        case(rec, format!("truncated to {len} of {n} bytes"), good[..len].to_vec(), true, false);
    }
    case(rec, "one byte appended".into(), [good.as_slice(), &[0]].concat(), true, false);
    for version in [0u32, 2, 3, 255, 0x0100_0000, u32::MAX] {
        let mut b = good.clone();
        b[8..12].copy_from_slice(&version.to_le_bytes());
        case(rec, format!("format version {version} (checksum recomputed)"), reseal(b), true, false);
    }
    for magic in [*b"GCFMUST\x01", *b"gcfmust\0", [0u8; 8], *b"\x89PNG\r\n\x1a\n"] {
        let mut b = good.clone();
        b[..8].copy_from_slice(&magic);
        case(
            rec,
            format!("magic {:?} (checksum recomputed)", String::from_utf8_lossy(&magic)),
            reseal(b),
            true,
            false,
        );
    }
    let length = (n - HEADER - TRAILER) as u64;
    for declared in [0, length - 1, length + 1, u64::MAX, 1 << 40] {
        let mut b = good.clone();
        b[12..20].copy_from_slice(&declared.to_le_bytes());
        case(
            rec,
            format!("declared payload length {declared} (checksum recomputed)"),
            reseal(b),
            true,
            false,
        );
    }
    for guid in ["{00000000-0000-0000-0000-000000000000}", "", "GrindingContact"] {
        let b = with_payload(&good, |p| p["guid"] = json!(guid));
        case(rec, format!("written by an FMU with guid {guid:?}"), b, true, false);
    }
    let deep = envelope(1, &vec![b'['; 100_000]);
    case(rec, "payload of 100,000 nested arrays".into(), deep, true, false);
    case(rec, "payload of 10 MB of spaces".into(), envelope(1, &vec![b' '; 10 << 20]), true, false);
    case(rec, "empty JSON object".into(), envelope(1, b"{}"), true, false);
    case(rec, "payload not UTF-8".into(), envelope(1, b"{\"guid\": \"\xff\xfe\"}"), true, false);
    // Valid envelopes whose content decodes. A state no instance can be in (a value outside
    // its declared range, a time that is not finite) is refused; the others are accepted and
    // the instance must then refuse what it cannot do with a message.
    for (what, edit) in [
        ("phase Error", json!("Error")),
        ("phase InitializationMode", json!("InitializationMode")),
        ("phase Instantiated", json!("Instantiated")),
        ("phase Terminated", json!("Terminated")),
        ("phase Bogus", json!("Bogus")),
    ] {
        let b = with_payload(&good, |p| p["phase"] = edit);
        case(rec, format!("state with {what}"), b, false, true);
    }
    let nan_time = with_payload(&good, |p| p["time_bits"] = json!(f64::NAN.to_bits()));
    case(rec, "state with time NaN".into(), nan_time, true, false);
    let inf_time = with_payload(&good, |p| p["time_bits"] = json!(f64::INFINITY.to_bits()));
    case(rec, "state with time +inf".into(), inf_time, true, false);
    let no_outputs = with_payload(&good, |p| p["outputs"] = json!(null));
    case(rec, "state without outputs".into(), no_outputs, false, true);
    let wheels0 = with_payload(&good, |p| p["parameters"]["ensemble"]["wheels"] = json!(0));
    case(rec, "state with nWheels 0".into(), wheels0, true, false);
    let bad_wheel = with_payload(&good, |p| p["parameters"]["wheel"]["designation"] = json!("Q9%n#r1#"));
    case(rec, "state with designation Q9%n#r1#".into(), bad_wheel, false, true);
    let huge_load = with_payload(&good, |p| p["loads"]["normal_force"] = json!(1e300));
    case(rec, "state with Fn 1e300".into(), huge_load, false, true);
    let negative_depth = with_payload(&good, |p| p["loads"]["set_depth"] = json!(-1.0));
    case(rec, "state with a = -1 m".into(), negative_depth, true, false);

    // Seeded random corruption.
    let cases: usize =
        std::env::var("GC_TORTURE_STATE_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(12_000);
    let mut rng = ChaCha8Rng::seed_from_u64(0x6763_7374);
    let mut rebuilds = 0usize;
    for k in 0..cases {
        let kind = k % 8;
        let mut b = good.clone();
        let (name, refused, step) = match kind {
            0 | 1 => {
                let i = rng.random_range(0..n);
                let bit = rng.random_range(0..8);
                b[i] ^= 1 << bit;
                (format!("random {k}: bit {bit} of byte {i} flipped"), true, false)
            }
            2 => {
                let flips = rng.random_range(2..16);
                for _ in 0..flips {
                    let i = rng.random_range(0..n);
                    b[i] = rng.random();
                }
                (format!("random {k}: {flips} bytes overwritten"), true, false)
            }
            3 => {
                let i = rng.random_range(0..n);
                if rng.random_bool(0.5) {
                    b.remove(i);
                    (format!("random {k}: byte {i} deleted"), true, false)
                } else {
                    b.insert(i, rng.random());
                    (format!("random {k}: a byte inserted at {i}"), true, false)
                }
            }
            4 => {
                let len = rng.random_range(0..2 * n);
                b = (0..len).map(|_| rng.random()).collect();
                (format!("random {k}: {len} random bytes"), true, false)
            }
            5 => {
                let len = rng.random_range(0..n);
                let mut tail: Vec<u8> = (0..len).map(|_| rng.random()).collect();
                b.truncate(12);
                b.append(&mut tail);
                (format!("random {k}: magic and version, then {len} random bytes"), true, false)
            }
            6 => {
                // A valid envelope around the payload with random text edits.
                let mut p = b[HEADER..n - TRAILER].to_vec();
                for _ in 0..rng.random_range(1..4) {
                    let i = rng.random_range(0..p.len());
                    p[i] = *b"{}[],:\"0-e.9aZ\\ ".get(rng.random_range(0..16)).expect("in range");
                }
                b = envelope(1, &p);
                (format!("random {k}: payload text edited, checksum recomputed"), false, false)
            }
            _ => {
                let (what, p, touched) = json_mutation(&good_payload, &mut rng);
                b = envelope(1, &p);
                // Stepping a state with other parameters rebuilds the wheel: a few of them.
                let step = !touched || rebuilds < 8;
                if touched && step {
                    rebuilds += 1;
                }
                (format!("random {k}: {what}, checksum recomputed"), false, step)
            }
        };
        case(rec, name, b, refused, step);
    }
    rec.figure("random_cases", json!(cases));
    rec.figure("rebuilding_steps_of_accepted_states", json!(rebuilds));
}
