//! A cache of sintered wheel packings on disk (issue 11): a study that re-instantiates the
//! same wheel pays for its packing only the first time.
//!
//! An entry is keyed by everything the packing depends on: the packing code's version
//! ([`PACKING_VERSION`] and the crate version), the wheel segment, the grain sizes, V_g, the margin,
//! the bond tolerance and the seed, written out as a text whose floats are their exact bits.
//! The file name is a 64-bit hash of that text; the text itself is stored in the entry and
//! compared on reading, so a hash collision cannot give a wrong wheel. Entries are written to
//! a temporary file in the same directory and renamed into place (atomic on POSIX file
//! systems). An entry that is truncated, corrupt (checksum), of another format or of another
//! key is ignored and rewritten: a bad cache costs a rebuild, never a wrong wheel.
//!
//! Layout (little-endian): magic `GCPACK\0\0`, format u32, key length u32, key bytes, element
//! count u64, positions (3 f64 each), radii (f64 each), bond count u64, bonds (2 u32 each),
//! dense volume fraction f64, shrink factor f64, FNV-1a 64 checksum of everything before it.

use std::path::{Path, PathBuf};

use nalgebra::Vector3;

use super::{Packing, SinteringRequest};
use crate::cache::{begin_entry, fnv1a64, open_entry, read_entry, seal_entry, write_atomically};
use crate::geometry::WheelSegment;

/// Version of the packing algorithm: bump it whenever a change to `packing` (sintering,
/// relaxation, bonding, shrink) can change the packing of a request, so that old entries are
/// not served.
pub(crate) const PACKING_VERSION: u32 = 1;

/// Version of the file layout.
const FORMAT: u32 = 1;

const MAGIC: &[u8; 8] = b"GCPACK\0\0";

/// The key text of a request on a wheel segment: every input of the packing, floats as their
/// bits. The half-length of a segment cut along z is appended only when it is finite, so that
/// the whole segment keeps the key it had before the cut existed.
pub fn key(region: &WheelSegment, request: &SinteringRequest) -> String {
    let bits = |x: f64| format!("{:016x}", x.to_bits());
    let cut = if region.half_length.is_finite() {
        format!("; half-length {}", bits(region.half_length))
    } else {
        String::new()
    };
    format!(
        "grinding-contact {} packing {PACKING_VERSION}; wheel segment centre_y {} radius {} cut_plane_y {} width {}; \
         d_g {} half-range {}; V_g {}; margin {}; bond tolerance {}; seed {}{cut}",
        env!("CARGO_PKG_VERSION"),
        bits(region.centre_y),
        bits(region.radius),
        bits(region.cut_plane_y),
        bits(region.width),
        bits(request.sizes.mean_diameter),
        bits(request.sizes.half_range),
        bits(request.volume_fraction),
        bits(request.margin),
        bits(request.bond_tolerance),
        request.seed
    )
}

/// The entry's path for a key.
pub(crate) fn entry_path(directory: &Path, key: &str) -> PathBuf {
    directory.join(format!("{:016x}.gcpack", fnv1a64(key.as_bytes())))
}

/// The bytes of an entry.
pub(crate) fn encode(key: &str, packing: &Packing) -> Vec<u8> {
    let mut out =
        begin_entry(MAGIC, FORMAT, key, 32 + packing.positions.len() * 32 + packing.bonds.len() * 8);
    out.extend_from_slice(&(packing.positions.len() as u64).to_le_bytes());
    for p in &packing.positions {
        for c in [p.x, p.y, p.z] {
            out.extend_from_slice(&c.to_le_bytes());
        }
    }
    for r in &packing.radii {
        out.extend_from_slice(&r.to_le_bytes());
    }
    out.extend_from_slice(&(packing.bonds.len() as u64).to_le_bytes());
    for [i, j] in &packing.bonds {
        out.extend_from_slice(&i.to_le_bytes());
        out.extend_from_slice(&j.to_le_bytes());
    }
    out.extend_from_slice(&packing.dense_volume_fraction.to_le_bytes());
    out.extend_from_slice(&packing.shrink_factor.to_le_bytes());
    seal_entry(out)
}

/// The packing of an entry's bytes, if they are a whole, uncorrupted entry of this format
/// for exactly `key`.
pub fn decode(bytes: &[u8], key: &str) -> Option<Packing> {
    let mut r = open_entry(bytes, MAGIC, FORMAT, key)?;
    let n = usize::try_from(r.u64()?).ok()?;
    // Bound the counts by the bytes there are before allocating.
    if n.checked_mul(32)? > r.len() {
        return None;
    }
    let mut positions = Vec::with_capacity(n);
    for _ in 0..n {
        positions.push(Vector3::new(r.f64()?, r.f64()?, r.f64()?));
    }
    let mut radii = Vec::with_capacity(n);
    for _ in 0..n {
        radii.push(r.f64()?);
    }
    let m = usize::try_from(r.u64()?).ok()?;
    if m.checked_mul(8)? > r.len() {
        return None;
    }
    let mut bonds = Vec::with_capacity(m);
    for _ in 0..m {
        let (i, j) = (r.u32()?, r.u32()?);
        if i >= j || j as usize >= n {
            return None;
        }
        bonds.push([i, j]);
    }
    let dense_volume_fraction = r.f64()?;
    let shrink_factor = r.f64()?;
    if !r.at_end() {
        return None;
    }
    Some(Packing { positions, radii, bonds, dense_volume_fraction, shrink_factor })
}

/// The cached packing of `key` in `directory`, if there is a good entry.
pub fn load(directory: &Path, key: &str) -> Option<Packing> {
    let bytes = read_entry(&entry_path(directory, key), None)?;
    decode(&bytes, key)
}

/// Stores a packing under `key` (atomically: a temporary file renamed into place). A failure
/// to write leaves the cache as it was and is returned; callers may ignore it (the packing is
/// good either way).
pub fn store(directory: &Path, key: &str, packing: &Packing) -> std::io::Result<()> {
    write_atomically(directory, &entry_path(directory, key), &encode(key, packing))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Packing {
        Packing {
            positions: vec![
                Vector3::new(1e-3, -2e-3, 0.5e-3),
                Vector3::new(0.1, 0.2, 0.3),
                Vector3::new(-1.0, 0.0, 1.0),
            ],
            radii: vec![1.5e-4, 1.6e-4, 1.7e-4],
            bonds: vec![[0, 1], [1, 2]],
            dense_volume_fraction: 0.61,
            shrink_factor: 1.02,
        }
    }

    #[test]
    fn an_entry_reads_back_bit_for_bit() {
        let p = sample();
        assert_eq!(decode(&encode("k", &p), "k"), Some(p));
    }

    #[test]
    fn bad_entries_are_ignored_never_misread() {
        let p = sample();
        let bytes = encode("key A", &p);
        // Another key, every truncation, every single flipped byte.
        assert_eq!(decode(&bytes, "key B"), None);
        for n in 0..bytes.len() {
            assert_eq!(decode(&bytes[..n], "key A"), None, "truncated to {n}");
        }
        for i in 0..bytes.len() {
            let mut b = bytes.clone();
            b[i] ^= 0x5a;
            assert_eq!(decode(&b, "key A"), None, "byte {i} flipped");
        }
    }

    #[test]
    fn store_and_load_go_through_a_directory_and_a_corrupt_file_is_replaced() {
        let dir = std::env::temp_dir().join(format!("gc-cache-test-{}", std::process::id()));
        let p = sample();
        assert_eq!(load(&dir, "k"), None);
        store(&dir, "k", &p).unwrap();
        assert_eq!(load(&dir, "k"), Some(p.clone()));
        std::fs::write(entry_path(&dir, "k"), b"garbage").unwrap();
        assert_eq!(load(&dir, "k"), None);
        store(&dir, "k", &p).unwrap();
        assert_eq!(load(&dir, "k"), Some(p));
        // No temporary file is left behind.
        let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names.len(), 1, "{names:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
