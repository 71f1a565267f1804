//! Seeded fuzzer of the wheel-designation parser (cargo-fuzz needs a nightly toolchain; this
//! runs on stable, in `cargo test`). Inputs are grammar-aware (valid parts, near misses,
//! case and whitespace changes) and then mutated byte by byte (insertions, deletions,
//! non-ASCII, control characters, long runs). The oracle is an independent formulation of
//! the accepted language: after trimming whitespace and upper-casing ASCII, exactly five runs
//! "abrasive code, FEPA F mesh, one grade letter G..T, structure 0..16 without leading zero,
//! V". Checked for every input: no panic, accepted exactly when the oracle accepts, an
//! accepted designation prints back to its normal form, a refused one quotes the input in
//! its message.
//!
//! `GC_FUZZ_CASES=1000000 cargo test --release --test fuzz_designation -- --nocapture` for a
//! long run (docs/ROBUSTNESS.md); the default is 20,000 cases.

use std::panic::{catch_unwind, AssertUnwindSafe};

use grinding_contact::wheel::designation::{FEPA_F_MACROGRITS, MAX_STRUCTURE};
use grinding_contact::wheel::Designation;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const CODES: [&str; 9] = ["A", "WA", "PA", "RA", "SA", "MA", "ZA", "C", "GC"];

/// The oracle: whether `text` is a supported designation, by runs of letters and digits.
fn oracle_accepts(text: &str) -> bool {
    let t = text.trim().to_ascii_uppercase();
    if t.is_empty() || !t.chars().all(|c| c.is_ascii_alphanumeric()) {
        return false;
    }
    let mut runs: Vec<String> = Vec::new();
    for c in t.chars() {
        match runs.last_mut() {
            Some(r) if r.chars().next().is_some_and(|f| f.is_ascii_digit() == c.is_ascii_digit()) => {
                r.push(c)
            }
            _ => runs.push(c.to_string()),
        }
    }
    if runs.len() != 5 {
        return false;
    }
    let structure_ok = runs[3].parse::<u32>().is_ok_and(|s| s <= MAX_STRUCTURE && s.to_string() == runs[3]);
    CODES.contains(&runs[0].as_str())
        && FEPA_F_MACROGRITS.iter().any(|m| m.to_string() == runs[1])
        && runs[2].len() == 1
        && ('G'..='T').contains(&runs[2].chars().next().unwrap_or('?'))
        && structure_ok
        && runs[4] == "V"
}

/// A grammar-aware candidate: each part valid or a near miss.
fn candidate(rng: &mut ChaCha8Rng) -> String {
    let pick = |rng: &mut ChaCha8Rng, v: &[&str]| v[rng.random_range(0..v.len())].to_string();
    let abrasive = if rng.random_bool(0.8) {
        pick(rng, &CODES)
    } else {
        pick(rng, &["", "X", "AA", "W", "Z", "GCA", "a", "wa"])
    };
    let mesh = if rng.random_bool(0.8) {
        FEPA_F_MACROGRITS[rng.random_range(0..FEPA_F_MACROGRITS.len())].to_string()
    } else {
        pick(rng, &["", "0", "046", "47", "221", "4294967296", "99999999999999999999999", "1"])
    };
    let grade = if rng.random_bool(0.8) {
        char::from(b'G' + rng.random_range(0..14u8)).to_string()
    } else {
        pick(rng, &["", "A", "F", "U", "Z", "GG", "g", "t", "\u{130}"])
    };
    let structure = if rng.random_bool(0.8) {
        rng.random_range(0..=MAX_STRUCTURE).to_string()
    } else {
        pick(rng, &["", "00", "08", "17", "99", "100", "-1", "4294967296"])
    };
    let bond = if rng.random_bool(0.8) {
        "V".to_string()
    } else {
        pick(rng, &["", "B", "v", "VV", "R", "MG", "V1"])
    };
    let mut text = format!("{abrasive}{mesh}{grade}{structure}{bond}");
    if rng.random_bool(0.2) {
        text = text.to_ascii_lowercase();
    }
    if rng.random_bool(0.1) {
        let ws = ["", " ", "\t", "\n", "\u{a0}", "\u{2003}", "\u{feff}"];
        text = format!("{}{text}{}", pick(rng, &ws), pick(rng, &ws));
    }
    text
}

/// Random byte-level edits that keep the text UTF-8 (the FMU hands the parser lossy UTF-8).
fn mutate(text: &mut String, rng: &mut ChaCha8Rng) {
    let alphabet: Vec<char> =
        "AGIKTVW0123456789 _-.%#\0\u{7f}\u{e9}\u{130}\u{1F600}\u{fffd}\t".chars().collect();
    for _ in 0..rng.random_range(1..4) {
        let mut chars: Vec<char> = text.chars().collect();
        let at = rng.random_range(0..=chars.len());
        match rng.random_range(0..5) {
            0 => chars.insert(at, alphabet[rng.random_range(0..alphabet.len())]),
            1 if at < chars.len() => {
                chars.remove(at);
            }
            2 if at < chars.len() => chars[at] = alphabet[rng.random_range(0..alphabet.len())],
            3 => {
                let run = rng.random_range(1..200);
                let c = alphabet[rng.random_range(0..alphabet.len())];
                chars.splice(at..at, std::iter::repeat_n(c, run));
            }
            4 if chars.len() >= 2 => {
                let (i, j) = (rng.random_range(0..chars.len()), rng.random_range(0..chars.len()));
                chars.swap(i, j);
            }
            _ => {}
        }
        *text = chars.into_iter().collect();
    }
}

#[test]
fn designation_parser_survives_seeded_fuzzing_and_accepts_exactly_the_grammar() {
    let cases: usize = std::env::var("GC_FUZZ_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(20_000);
    let mut rng = ChaCha8Rng::seed_from_u64(0x4134_3649_3856);
    let (mut accepted, mut refused, mut panics) = (0usize, 0usize, 0usize);
    let mut disagreements = Vec::new();
    let started = std::time::Instant::now();
    for k in 0..cases {
        let mut text = candidate(&mut rng);
        if k % 2 == 1 {
            mutate(&mut text, &mut rng);
        }
        match catch_unwind(AssertUnwindSafe(|| Designation::parse(&text))) {
            Err(_) => {
                panics += 1;
                disagreements.push(format!("panic on {text:?}"));
            }
            Ok(Ok(d)) => {
                accepted += 1;
                if !oracle_accepts(&text) {
                    disagreements.push(format!("accepted {text:?}, the grammar refuses it"));
                }
                if d.to_string() != text.trim().to_ascii_uppercase() {
                    disagreements.push(format!("{text:?} prints back as {d}"));
                }
            }
            Ok(Err(e)) => {
                refused += 1;
                if oracle_accepts(&text) {
                    disagreements.push(format!("refused {text:?} ({e}), the grammar accepts it"));
                }
                // The message quotes the input as Rust does ({:?}: escapes control characters).
                if !e.to_string().contains(&format!("{text:?}")) {
                    disagreements.push(format!("the error for {text:?} does not quote it: {e}"));
                }
            }
        }
    }
    println!(
        "fuzz_designation: {cases} cases in {:.2} s: {accepted} accepted, {refused} refused, {panics} panics, {} disagreements with the grammar",
        started.elapsed().as_secs_f64(),
        disagreements.len()
    );
    if let Some(dir) =
        std::env::current_exe().ok().and_then(|e| e.ancestors().nth(3).map(|d| d.join("robustness")))
    {
        if std::fs::create_dir_all(&dir).is_ok() {
            let report = serde_json::json!({
                "cases": cases, "accepted": accepted, "refused": refused, "panics": panics,
                "disagreements": disagreements.len(),
            });
            let _ = std::fs::write(dir.join("fuzz_designation.json"), report.to_string());
        }
    }
    assert!(accepted > cases / 10 && refused > cases / 10, "the generator covers both sides");
    assert!(
        disagreements.is_empty(),
        "{} problems, first: {:#?}",
        disagreements.len(),
        &disagreements[..disagreements.len().min(10)]
    );
}
