//! The built wheels in the disk cache (`.gcmodel`, in the store of `crate::cache`): what a
//! wheel's factorisation gives, the spun state, the window grits' compliance columns and the
//! factor's figures. With it, a study that re-instantiates the same ensemble pays for its
//! factorisations only the first time; the body and the dressing are rebuilt from the
//! (cached) packing, which costs milliseconds.
//!
//! An entry is keyed by everything those products depend on:
//! - what they are computed from: a 128-bit hash of the bits of the arguments of the
//!   build's `factor_products` (the dressed body, the window grits in window order, the
//!   centrifugal load), which reads nothing else. So the wheel's parameters and seed enter
//!   only through what they made: two parameter sets that make the same body (a study of the
//!   contact law, the work speed, the machine stiffness, the loads) share their entries, and
//!   whatever made a body (another libm, a changed packing), a different body is another
//!   entry;
//! - the build: `GC_SOURCE_HASH` (build.rs), a hash of every file of src/ and data/, of
//!   Cargo.lock and the workspace's Cargo.toml files, of the compiler's version, the target,
//!   the profile, the target features and the rustc flags, so that any change of the code,
//!   the shipped tables, a dependency or the way it is compiled makes new entries (old ones
//!   are never served, and age out);
//! - the processor's vector extensions, which the factorisation's kernels choose at run time
//!   (another choice may round differently).
//!
//! An entry whose sizes do not match the wheel it is read for is refused like any bad entry
//! and rewritten; a file larger than the wheel's entry can be is not read.
//!
//! The cache of built wheels is bounded: after a write, its oldest entries (by modification
//! time; a read refreshes it) are removed until they take at most [`MODEL_CACHE_LIMIT`]
//! bytes (the packings, 0.6-1.1 MB per seed, are not counted), and temporary files of
//! interrupted writes older than an hour go.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::body::{Beam, BeamMaterial, Body};
use crate::cache::{self, Entry};
use crate::contact::GritColumn;
use crate::dressing::Grit;
use crate::solvers::FactorStatistics;

/// Largest total size of the entries of one cache directory [bytes] (about 2,000 wheels of
/// A46I8V at about 1 MB each, or 1,000 of A60K7V at about 2 MB).
pub(crate) const MODEL_CACHE_LIMIT: u64 = 2 << 30;

/// What a wheel's factorisation gives that its balanced states need.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct FactorProducts {
    /// Figures of the factorisation made when the entry was written.
    pub statistics: FactorStatistics,
    /// Spun state, 6 per element [m, rad].
    pub spin: Vec<f64>,
    /// Compliance column of every window grit.
    pub columns: Vec<GritColumn>,
}

impl Entry for FactorProducts {
    const MAGIC: [u8; 8] = *b"GCMODEL\0";
    const FORMAT: u32 = 3;
    const EXTENSION: &'static str = "gcmodel";
}

impl FactorProducts {
    /// Whether these are the products of a wheel of `dofs` DOFs and `window` window grits.
    fn fit(&self, dofs: usize, window: usize) -> bool {
        self.spin.len() == dofs
            && self.columns.len() == window
            && self.columns.iter().all(|c| c.normal.len() == window && c.tangential.len() == window)
    }
}

/// FNV-1a, 128 bits, fed piece by piece: the hash that names the inputs of a built wheel in
/// its key (an accidental collision of two bodies is then out of reach).
struct Fnv1a128(u128);

impl Default for Fnv1a128 {
    fn default() -> Self {
        Self(0x6c62_272e_07bb_0142_62b8_2175_6295_c58d)
    }
}

impl Fnv1a128 {
    fn feed(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u128::from(*b);
            self.0 = self.0.wrapping_mul(0x0000_0000_0100_0000_0000_0000_0000_013b);
        }
    }
}

/// The processor's vector extensions that the factorisation's kernels may use: those that
/// pulp's x86-v3 (AVX2) and x86-v4 (AVX-512) paths test for, and AVX, which
/// matrixmultiply's kernel choice (the window compliance's G^T G) also tests.
fn vector_extensions() -> String {
    #[cfg(target_arch = "x86_64")]
    {
        macro_rules! detected {
            ($($feature:tt),*) => {
                [$((std::arch::is_x86_feature_detected!($feature), $feature)),*]
            };
        }
        let found: Vec<&str> = detected!(
            "sse4.2", "popcnt", "lzcnt", "bmi1", "bmi2", "avx", "fma", "f16c", "avx2", "avx512f", "avx512bw",
            "avx512cd", "avx512dq", "avx512vl"
        )
        .into_iter()
        .filter_map(|(present, name)| present.then_some(name))
        .collect();
        format!("x86_64 {}", found.join(" "))
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        std::env::consts::ARCH.to_string()
    }
}

/// A hash of the bits of everything [`FactorProducts`] are computed from (the arguments of
/// the build's `factor_products`): the body (elements, masses, inertias, beams, clamps,
/// material), the window grits in window order and the centrifugal load. Every field is
/// named, so that a field added to one of these types fails to compile here.
fn inputs_hash(body: &Body, window: &[&Grit], centrifugal: &[f64]) -> u128 {
    let Body { positions, radii, masses, inertias, beams, clamped, material } = body;
    let mut h = Fnv1a128::default();
    let float = |h: &mut Fnv1a128, x: f64| h.feed(&x.to_le_bytes());
    // The counts first, so that no two inputs' sequences run together alike.
    for n in [
        positions.len(),
        radii.len(),
        masses.len(),
        inertias.len(),
        clamped.len(),
        beams.len(),
        window.len(),
        centrifugal.len(),
    ] {
        h.feed(&(n as u64).to_le_bytes());
    }
    for p in positions {
        for c in [p.x, p.y, p.z] {
            float(&mut h, c);
        }
    }
    for x in radii.iter().chain(masses).chain(inertias) {
        float(&mut h, *x);
    }
    for Beam { a, b, length, radius } in beams {
        h.feed(&a.to_le_bytes());
        h.feed(&b.to_le_bytes());
        float(&mut h, *length);
        float(&mut h, *radius);
    }
    h.feed(&clamped.iter().map(|&c| u8::from(c)).collect::<Vec<_>>());
    let BeamMaterial { young_modulus, poisson_ratio } = material;
    float(&mut h, *young_modulus);
    float(&mut h, *poisson_ratio);
    for &&Grit { element, peak, peak_offset, depth, sharpness } in window {
        h.feed(&element.to_le_bytes());
        for c in [peak, peak_offset].iter().flat_map(|v| [v.x, v.y, v.z]) {
            float(&mut h, c);
        }
        float(&mut h, depth);
        float(&mut h, sharpness);
    }
    for x in centrifugal {
        float(&mut h, *x);
    }
    h.0
}

/// The key text of the products of `body`, its `window` grits and the `centrifugal` load
/// (see the module doc).
pub(crate) fn key(body: &Body, window: &[&Grit], centrifugal: &[f64]) -> String {
    format!(
        "grinding-contact {} wheel model {}; build {}; {}; inputs {:032x}",
        env!("CARGO_PKG_VERSION"),
        FactorProducts::FORMAT,
        env!("GC_SOURCE_HASH"),
        vector_extensions(),
        inputs_hash(body, window, centrifugal),
    )
}

/// The most bytes an entry of `key` for `dofs` DOFs and `window` window grits can take (a
/// varint takes at most 10): a larger file is not read.
fn largest_entry(key: &str, dofs: usize, window: usize) -> u64 {
    const VARINT: u64 = 10;
    let (key, dofs, window) = (key.len() as u64, dofs as u64, window as u64);
    // Four sizes, the ordering and the precision; two probe errors (each a tag and an f64);
    // three times.
    let statistics = 6 * VARINT + 2 * (1 + 8) + 3 * 8;
    let columns = VARINT + window * 2 * (VARINT + 24 * window);
    8 + 4 + VARINT + key + statistics + VARINT + 8 * dofs + columns + 8
}

/// The cached products of `key` in `directory` for a wheel of `dofs` DOFs and `window`
/// window grits, if there is a good entry of those sizes (a read refreshes its modification
/// time, so that the entries in use are the last to go).
pub(crate) fn load(directory: &Path, key: &str, dofs: usize, window: usize) -> Option<FactorProducts> {
    cache::load::<FactorProducts>(directory, key, largest_entry(key, dofs, window))
        .filter(|p| p.fit(dofs, window))
}

/// Stores the products under `key`, then trims the directory's entries of built wheels to
/// [`MODEL_CACHE_LIMIT`] and removes stale temporary files. A failure leaves the cache as it
/// was and is returned; callers may ignore it (the wheel is good either way).
pub(crate) fn store(directory: &Path, key: &str, products: &FactorProducts) -> std::io::Result<()> {
    cache::store(directory, key, products)?;
    cache::trim::<FactorProducts>(directory, MODEL_CACHE_LIMIT);
    cache::remove_stale_temporaries(directory);
    Ok(())
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;
    use crate::cache::{encode, entry_path};
    use crate::solvers::{Ordering, Precision};

    /// What [`load`] serves of an entry's bytes.
    fn decode(bytes: &[u8], key: &str, dofs: usize, window: usize) -> Option<FactorProducts> {
        cache::decode::<FactorProducts>(bytes, key).filter(|p| p.fit(dofs, window))
    }

    fn sample() -> FactorProducts {
        let v = |a: f64| Vector3::new(a, -2.0 * a, 1e-9 * a);
        FactorProducts {
            statistics: FactorStatistics {
                free_dofs: 12,
                matrix_nonzeros: 100,
                factor_nonzeros: 70,
                factor_bytes: 280,
                precision: Precision::Single,
                probe_error: Some(2e-6),
                body_probe_error: Some(3e-5),
                ordering: Ordering::MinimumDegreeReversed,
                assembly_seconds: 0.01,
                symbolic_seconds: 0.02,
                numeric_seconds: 0.03,
            },
            spin: (0..18).map(|k| 1e-7 * k as f64 - 3e-7).collect(),
            columns: (0..2)
                .map(|j| GritColumn {
                    normal: (0..2).map(|i| v(1e-9 * (1 + i + 2 * j) as f64)).collect(),
                    tangential: (0..2).map(|i| v(-1e-10 * (1 + i + 2 * j) as f64)).collect(),
                })
                .collect(),
        }
    }

    #[test]
    fn an_entry_reads_back_bit_for_bit() {
        let p = sample();
        assert_eq!(decode(&encode("k", &p).unwrap(), "k", 18, 2), Some(p));
    }

    #[test]
    fn bad_entries_are_ignored_never_misread() {
        let p = sample();
        let bytes = encode("key A", &p).unwrap();
        // Another key, other sizes, every truncation, every single flipped byte.
        assert_eq!(decode(&bytes, "key B", 18, 2), None);
        assert_eq!(decode(&bytes, "key A", 12, 2), None);
        assert_eq!(decode(&bytes, "key A", 18, 3), None);
        for n in 0..bytes.len() {
            assert_eq!(decode(&bytes[..n], "key A", 18, 2), None, "truncated to {n}");
        }
        for i in 0..bytes.len() {
            let mut b = bytes.clone();
            b[i] ^= 0x5a;
            assert_eq!(decode(&b, "key A", 18, 2), None, "byte {i} flipped");
        }
    }

    #[test]
    fn an_entry_of_other_sizes_is_not_served_and_the_size_bound_admits_every_entry() {
        let dir = std::env::temp_dir().join(format!("gc-model-cache-sizes-test-{}", std::process::id()));
        let p = sample();
        store(&dir, "k", &p).unwrap();
        assert_eq!(load(&dir, "k", 12, 2), None);
        assert_eq!(load(&dir, "k", 18, 1), None);
        let mut ragged = p.clone();
        ragged.columns[1].tangential.pop();
        store(&dir, "k", &ragged).unwrap();
        assert_eq!(load(&dir, "k", 18, 2), None, "a column of another length");
        store(&dir, "k", &p).unwrap();
        assert_eq!(load(&dir, "k", 18, 2), Some(p.clone()));
        std::fs::remove_dir_all(&dir).unwrap();
        // Every count at its largest varint: the bound still holds.
        let mut large = p;
        large.statistics.free_dofs = usize::MAX;
        large.statistics.matrix_nonzeros = usize::MAX;
        large.statistics.factor_nonzeros = usize::MAX;
        large.statistics.factor_bytes = usize::MAX;
        let key = "k".repeat(300);
        assert!(encode(&key, &large).unwrap().len() as u64 <= largest_entry(&key, 18, 2));
    }

    #[test]
    fn the_key_follows_every_bit_of_the_inputs() {
        let body = Body {
            positions: (0..3).map(|i| Vector3::new(0.0, 0.0, i as f64 * 1e-3)).collect(),
            radii: vec![0.5e-3; 3],
            masses: vec![1e-6; 3],
            inertias: vec![1e-13; 3],
            beams: vec![
                Beam { a: 0, b: 1, length: 1e-3, radius: 0.2e-3 },
                Beam { a: 1, b: 2, length: 1e-3, radius: 0.2e-3 },
            ],
            clamped: vec![true, false, false],
            material: BeamMaterial { young_modulus: 1e9, poisson_ratio: 0.2 },
        };
        let grit = Grit {
            element: 2,
            peak: Vector3::new(0.0, 0.6e-3, 2e-3),
            peak_offset: Vector3::new(0.0, 0.6e-3, 0.0),
            depth: 1e-6,
            sharpness: 5e-6,
        };
        let spin: Vec<f64> = (0..18).map(|k| 1e-3 * k as f64).collect();
        let k = key(&body, &[&grit], &spin);
        assert_eq!(key(&body.clone(), &[&grit.clone()], &spin.clone()), k, "the same inputs");
        let ulp = 1.0 + f64::EPSILON;
        // Every input the hash takes, changed alone (floats by one ulp).
        type Change<T> = (&'static str, fn(&mut T));
        let bodies: Vec<Change<Body>> = vec![
            ("a position", |b| b.positions[1].x += 1e-19),
            ("a radius", |b| b.radii[0] *= 1.0 + f64::EPSILON),
            ("a mass", |b| b.masses[2] *= 1.0 + f64::EPSILON),
            ("an inertia", |b| b.inertias[1] *= 1.0 + f64::EPSILON),
            ("a beam's first element", |b| b.beams[0].a = 2),
            ("a beam's second element", |b| b.beams[1].b = 0),
            ("a beam's length", |b| b.beams[0].length *= 1.0 + f64::EPSILON),
            ("a beam's radius", |b| b.beams[1].radius *= 1.0 + f64::EPSILON),
            ("a clamp", |b| b.clamped[1] = true),
            ("E_mu", |b| b.material.young_modulus *= 1.0 + f64::EPSILON),
            ("nu_mu", |b| b.material.poisson_ratio *= 1.0 + f64::EPSILON),
        ];
        for (what, change) in bodies {
            let mut other = body.clone();
            change(&mut other);
            assert_ne!(key(&other, &[&grit], &spin), k, "{what}");
        }
        let grits: Vec<Change<Grit>> = vec![
            ("a grit's element", |g| g.element = 1),
            ("a grit's peak", |g| g.peak.z *= 1.0 + f64::EPSILON),
            ("a grit's peak offset", |g| g.peak_offset.y *= 1.0 + f64::EPSILON),
            ("a grit's depth", |g| g.depth *= 1.0 + f64::EPSILON),
            ("a grit's sharpness", |g| g.sharpness *= 1.0 + f64::EPSILON),
        ];
        for (what, change) in grits {
            let mut other = grit;
            change(&mut other);
            assert_ne!(key(&body, &[&other], &spin), k, "{what}");
        }
        let other_element = Grit { element: 1, ..grit };
        assert_ne!(
            key(&body, &[&grit, &other_element], &spin),
            key(&body, &[&other_element, &grit], &spin),
            "the window's order"
        );
        let mut faster = spin.clone();
        faster[7] *= ulp;
        assert_ne!(key(&body, &[&grit], &faster), k, "the centrifugal load (the cutting speed)");
    }

    #[test]
    fn the_directory_is_trimmed_oldest_first() {
        let dir = std::env::temp_dir().join(format!("gc-model-cache-test-{}", std::process::id()));
        let p = sample();
        let size = encode("key 0", &p).unwrap().len() as u64;
        for k in 0..4 {
            store(&dir, &format!("key {k}"), &p).unwrap();
            // Distinct modification times, oldest first.
            let file = std::fs::File::options()
                .append(true)
                .open(entry_path::<FactorProducts>(&dir, &format!("key {k}")))
                .unwrap();
            file.set_modified(std::time::UNIX_EPOCH + std::time::Duration::from_secs(1_000 + k)).unwrap();
        }
        // Reading key 0 makes it the newest.
        assert_eq!(load(&dir, "key 0", 18, 2), Some(p.clone()));
        cache::trim::<FactorProducts>(&dir, 2 * size);
        let left: Vec<bool> =
            (0..4).map(|k| entry_path::<FactorProducts>(&dir, &format!("key {k}")).exists()).collect();
        assert_eq!(left, [true, false, false, true]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
