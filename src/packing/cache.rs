//! The packings in the disk cache (`.gcpack`, in the store of `crate::cache`): a study that
//! re-instantiates the same wheel pays for its packing only the first time.
//!
//! An entry is keyed by everything the packing depends on: the packing code's version
//! ([`PACKING_VERSION`] and the crate version), the wheel segment, the grain sizes, V_g, the
//! margin, the bond tolerance and the seed, written out as a text whose floats are their exact
//! bits. The payload is the [`Packing`] itself; one whose bonds or radii do not fit its
//! elements is refused like any bad entry: a bad cache costs a rebuild, never a wrong wheel.

use std::path::Path;

use super::{Packing, SinteringRequest};
use crate::cache::{self, Entry, LARGEST_ENTRY};
use crate::geometry::WheelSegment;

/// Version of the packing algorithm: bump it whenever a change to `packing` (sintering,
/// relaxation, bonding, shrink) can change the packing of a request, so that old entries are
/// not served. The file layout has its own version, [`Entry::FORMAT`].
pub(crate) const PACKING_VERSION: u32 = 1;

impl Entry for Packing {
    const MAGIC: [u8; 8] = *b"GCPACK\0\0";
    const FORMAT: u32 = 2;
    const EXTENSION: &'static str = "gcpack";
}

/// The key text of a request on a wheel segment: every input of the packing, floats as their
/// bits. The half-length of a segment cut along z is appended only when it is finite: a whole
/// segment's key has none.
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

/// Whether the parts of `packing` fit together: a radius per element, bonds `i < j` between
/// elements there are.
fn is_whole(packing: &Packing) -> bool {
    let n = packing.positions.len();
    packing.radii.len() == n && packing.bonds.iter().all(|&[i, j]| i < j && (j as usize) < n)
}

/// The packing of an entry's bytes, if they are a whole, uncorrupted entry of this format
/// for exactly `key`.
pub fn decode(bytes: &[u8], key: &str) -> Option<Packing> {
    cache::decode(bytes, key).filter(is_whole)
}

/// The cached packing of `key` in `directory`, if there is a good entry.
pub fn load(directory: &Path, key: &str) -> Option<Packing> {
    cache::load(directory, key, LARGEST_ENTRY).filter(is_whole)
}

/// Stores a packing under `key` (atomically: a temporary file renamed into place). A failure
/// to write leaves the cache as it was and is returned; callers may ignore it (the packing is
/// good either way).
pub fn store(directory: &Path, key: &str, packing: &Packing) -> std::io::Result<()> {
    cache::store(directory, key, packing)
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;
    use crate::cache::{encode, entry_path, fnv1a64};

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
        assert_eq!(decode(&encode("k", &p).unwrap(), "k"), Some(p));
    }

    /// The packing cache's key does not follow the build (only [`PACKING_VERSION`] and the
    /// crate version), so a change of [`Packing`]'s fields must bump [`Entry::FORMAT`]: this
    /// checksum of a sample entry changes with them and says so.
    #[test]
    fn the_entry_layout_is_the_one_of_its_format_version() {
        let bytes = encode("k", &sample()).unwrap();
        assert_eq!(
            (bytes.len(), fnv1a64(&bytes)),
            (141, 0x8643_165f_7660_b1ee),
            "the layout of a packing entry changed: bump Packing's FORMAT, then update this figure"
        );
    }

    #[test]
    fn bad_entries_are_ignored_never_misread() {
        let p = sample();
        let bytes = encode("key A", &p).unwrap();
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
    fn a_packing_whose_parts_do_not_fit_is_refused() {
        let bad: [fn(&mut Packing); 4] = [
            |p| {
                p.radii.pop();
            },
            |p| p.bonds[0] = [1, 0],
            |p| p.bonds[1] = [1, 1],
            |p| p.bonds[1] = [1, 3],
        ];
        for (k, change) in bad.iter().enumerate() {
            let mut p = sample();
            change(&mut p);
            assert_eq!(decode(&encode("k", &p).unwrap(), "k"), None, "change {k}");
        }
    }

    #[test]
    fn store_and_load_go_through_a_directory_and_a_corrupt_file_is_replaced() {
        let dir = std::env::temp_dir().join(format!("gc-cache-test-{}", std::process::id()));
        let p = sample();
        assert_eq!(load(&dir, "k"), None);
        store(&dir, "k", &p).unwrap();
        assert_eq!(load(&dir, "k"), Some(p.clone()));
        std::fs::write(entry_path::<Packing>(&dir, "k"), b"garbage").unwrap();
        assert_eq!(load(&dir, "k"), None);
        store(&dir, "k", &p).unwrap();
        assert_eq!(load(&dir, "k"), Some(p));
        // No temporary file is left behind.
        let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names.len(), 1, "{names:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
