//! Seeded fuzzer of the serialised FMU state (cargo-fuzz needs a nightly toolchain; this runs
//! on stable, in `cargo test`). Seeds: states of every phase, with and without outputs. Each
//! case applies one to four random edits (bit flips, byte writes, insertions, deletions,
//! truncations, splices of another seed, random bytes) and then, for half of the cases,
//! repairs the envelope (payload length and checksum), so that the JSON decoder and the
//! GUID check see the damage too. Checked for every case: no panic; a damaged envelope is
//! always refused; an accepted state serialises again to bytes that read back to the same
//! state.
//!
//! `GC_FUZZ_CASES=1000000 cargo test --release -p grinding-contact-fmu --test fuzz_state --
//! --nocapture` for a long run (docs/ROBUSTNESS.md); the default is 20,000 cases.

use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};

use grinding_contact::model::{ContactOutputs, PRESSURE_PROFILE_POINTS};
use grinding_contact::parameters::{Loads, ModelParameters};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use GrindingContact::phase::Phase;
use GrindingContact::state::{fnv1a64, SnapshotData};

const GUID: &str = "{fuzz-0000}";
const HEADER: usize = 20;
const TRAILER: usize = 8;

fn seeds() -> Vec<Vec<u8>> {
    let outputs = ContactOutputs {
        contact_length: 2.8e-3,
        contact_length_std: 1e-4,
        geometric_contact_length: 1.7e-3,
        effective_depth: 5.8e-6,
        peak_penetration: 1.1e-6,
        peak_penetration_std: 1e-7,
        deflection_max: 2e-6,
        deflection_mean: 1e-6,
        contacts_mean: 11.0,
        grain_density: 1.4e6,
        force_mean: 1.16,
        force_max: 1.8,
        apparent_pressure: 3.3e6,
        contact_stiffness: 1.27e9,
        residual: 2.2e-8,
        converged: true,
        unconverged_wheels: 0,
        tip_overloaded: false,
        pressure_profile: [1e6; PRESSURE_PROFILE_POINTS],
    };
    let mut out = Vec::new();
    for (k, phase) in
        [Phase::Instantiated, Phase::InitializationMode, Phase::StepComplete, Phase::Terminated, Phase::Error]
            .into_iter()
            .enumerate()
    {
        let mut parameters = ModelParameters::default();
        parameters.ensemble.wheels = 1 + k as u32;
        let data = SnapshotData {
            guid: GUID.into(),
            phase,
            parameters,
            loads: Loads::default(),
            time_bits: (k as f64 * 0.1).to_bits(),
            start_time_bits: 0,
            stop_time_bits: (k % 2 == 0).then(|| 10f64.to_bits()),
            outputs: (k > 1).then(|| outputs.clone()),
            outputs_stale: k == 1,
            input_derivatives: (k == 2).then_some(Loads {
                normal_force: 1.0,
                tangential_force: 0.5,
                set_depth: 0.0,
            }),
            output_derivatives: (k == 3).then(|| outputs.clone()),
            response_map: None,
        };
        out.push(data.serialize().expect("serialises"));
    }
    out
}

/// Repairs the envelope around whatever payload the bytes hold now.
fn reseal(bytes: &mut [u8]) {
    if bytes.len() < HEADER + TRAILER {
        return;
    }
    let payload = (bytes.len() - HEADER - TRAILER) as u64;
    bytes[12..20].copy_from_slice(&payload.to_le_bytes());
    let n = bytes.len() - TRAILER;
    let c = fnv1a64(&bytes[..n]);
    bytes[n..].copy_from_slice(&c.to_le_bytes());
}

fn mutate(bytes: &mut Vec<u8>, seeds: &[Vec<u8>], rng: &mut ChaCha8Rng) {
    for _ in 0..rng.random_range(1..5) {
        let n = bytes.len();
        match rng.random_range(0..8) {
            0 if n > 0 => {
                let i = rng.random_range(0..n);
                bytes[i] ^= 1 << rng.random_range(0..8);
            }
            1 if n > 0 => {
                let i = rng.random_range(0..n);
                bytes[i] =
                    *b"{}[]:,\"0123456789-+.eE ntrufalsUTF\\".get(rng.random_range(0..36)).unwrap_or(&0);
            }
            2 => {
                let i = rng.random_range(0..=n);
                bytes.insert(i, rng.random());
            }
            3 if n > 0 => {
                bytes.remove(rng.random_range(0..n));
            }
            4 => bytes.truncate(rng.random_range(0..=n)),
            5 => {
                let other = &seeds[rng.random_range(0..seeds.len())];
                let (a, b) = (rng.random_range(0..other.len()), rng.random_range(0..other.len()));
                let at = rng.random_range(0..=n);
                bytes.splice(at..at, other[a.min(b)..a.max(b)].iter().copied());
            }
            6 => {
                let len = rng.random_range(0..64);
                let at = rng.random_range(0..=n);
                let noise: Vec<u8> = (0..len).map(|_| rng.random()).collect();
                bytes.splice(at..at, noise);
            }
            _ => {
                let len = rng.random_range(0..4096);
                *bytes = (0..len).map(|_| rng.random()).collect();
            }
        }
    }
}

/// The reason of a refusal, for the tally.
fn kind(e: &str) -> &'static str {
    [
        ("at least", "too short"),
        ("magic", "no magic"),
        ("format version", "other format version"),
        ("declares a payload", "payload length mismatch"),
        ("checksum", "checksum mismatch"),
        ("does not decode", "JSON does not decode"),
        ("guid", "other GUID"),
        ("has time", "time not finite"),
        ("no FMU variable can set", "parameters no variable sets"),
        ("FMU state has ", "value outside its declared range"),
    ]
    .into_iter()
    .find(|(phrase, _)| e.contains(phrase))
    .map_or("other", |(_, k)| k)
}

#[test]
fn serialised_state_reader_survives_seeded_fuzzing() {
    let cases: usize = std::env::var("GC_FUZZ_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(20_000);
    let seeds = seeds();
    let mut rng = ChaCha8Rng::seed_from_u64(0x5354_4154_4546);
    let mut tally: BTreeMap<String, usize> = BTreeMap::new();
    let mut problems = Vec::new();
    let started = std::time::Instant::now();
    for k in 0..cases {
        let seed = &seeds[rng.random_range(0..seeds.len())];
        let mut bytes = seed.clone();
        mutate(&mut bytes, &seeds, &mut rng);
        let resealed = k % 2 == 1;
        if resealed {
            reseal(&mut bytes);
        }
        let result = catch_unwind(AssertUnwindSafe(|| SnapshotData::deserialize(&bytes, GUID)));
        match result {
            Err(_) => {
                *tally.entry("panic".into()).or_default() += 1;
                problems.push(format!("case {k}: panic"));
            }
            Ok(Ok(data)) => {
                *tally
                    .entry(if &bytes == seed { "accepted (unchanged)" } else { "accepted (changed)" }.into())
                    .or_default() += 1;
                if !resealed && &bytes != seed {
                    problems.push(format!("case {k}: a damaged envelope was accepted"));
                }
                match data.serialize().map(|b| SnapshotData::deserialize(&b, GUID)) {
                    Ok(Ok(again)) if again == data => {}
                    other => {
                        problems.push(format!("case {k}: an accepted state does not round-trip: {other:?}"))
                    }
                }
            }
            Ok(Err(e)) => *tally.entry(format!("refused: {}", kind(&e))).or_default() += 1,
        }
    }
    println!("fuzz_state: {cases} cases in {:.2} s:", started.elapsed().as_secs_f64());
    for (k, n) in &tally {
        println!("  {n:>8}  {k}");
    }
    if let Some(dir) =
        std::env::current_exe().ok().and_then(|e| e.ancestors().nth(3).map(|d| d.join("robustness")))
    {
        if std::fs::create_dir_all(&dir).is_ok() {
            let report = serde_json::json!({ "cases": cases, "outcomes": tally, "problems": problems.len() });
            let _ = std::fs::write(dir.join("fuzz_state.json"), report.to_string());
        }
    }
    assert!(
        problems.is_empty(),
        "{} problems, first: {:#?}",
        problems.len(),
        &problems[..problems.len().min(10)]
    );
}
