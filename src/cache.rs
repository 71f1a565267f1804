//! The disk cache: where it is, and the one store of its entries. Three kinds of entries share
//! a directory: packings (`packing::cache`, `.gcpack`), the factorisation's products of built
//! wheels (`pipeline::model_cache`, `.gcmodel`) and response maps (`response::cache`,
//! `.gcmap`). A kind is its payload type, with serde derives and an [`Entry`] impl; the store
//! owns the file around it. A failure to read or write only costs a rebuild, never a wrong
//! value.
//!
//! An entry's file is named by the FNV-1a 64 hash of its key text and its kind's extension,
//! and holds:
//!
//! | bytes | content |
//! | --- | --- |
//! | 8 | the kind's magic |
//! | 4 | the kind's format version, u32 little-endian |
//! | varint + n | the key text |
//! | rest | the payload |
//! | 8 | FNV-1a 64 of everything before it, little-endian |
//!
//! The key and the payload are in postcard 1's wire format: a float is its 8 bytes
//! little-endian (every bit reads back, NaN payloads too), an integer or a length a varint.
//! A read serves the payload only if the file is a regular one within the size given, the
//! checksum holds, the magic and format are the kind's, the stored key is the one asked for
//! (the file name is only a hash of it, so a collision cannot serve another entry) and the
//! payload decodes to its last byte; anything else is a miss, which the caller's rebuild
//! writes over. A write goes to a temporary file in the same directory, synced, then renamed
//! into place, so that a reader sees a whole entry or none.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::error::{Error, Result};
use crate::parameters::field::PACKING_CACHE;

/// The environment variable that overrides the default cache directory: a directory, or
/// `off` to disable the cache.
pub(crate) const CACHE_ENV: &str = "GRINDING_CONTACT_CACHE";

/// Largest entry file that is read [bytes]: bounds the memory a stray file can take.
pub(crate) const LARGEST_ENTRY: u64 = 1 << 30;

/// Age after which a temporary file of an interrupted write is removed.
const STALE_TEMPORARY: Duration = Duration::from_secs(3600);

/// Bytes of the magic and the format version.
const HEADER: usize = 8 + 4;

/// Bytes of the checksum.
const CHECKSUM: usize = 8;

/// One kind of entry, whose payload is the implementing type.
pub(crate) trait Entry: Serialize + DeserializeOwned {
    /// The first bytes of its files.
    const MAGIC: [u8; 8];
    /// Version of the payload's layout: bump it whenever the serde form of the payload
    /// changes (a field added, removed, moved or retyped, here or in a type it holds), so
    /// that older files are misses instead of misread.
    const FORMAT: u32;
    /// Extension of its files.
    const EXTENSION: &'static str;
}

/// Where packings and built wheels are cached.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum CacheLocation {
    /// No cache.
    Off,
    /// This directory.
    Directory(PathBuf),
}

impl CacheLocation {
    /// The location for a setting: `"off"` disables the cache, another non-empty text is the
    /// directory, which must be absolute (a relative one would depend on the working directory
    /// of the process that loads the model); an empty one takes `$GRINDING_CONTACT_CACHE` (same
    /// rules), else `$XDG_CACHE_HOME/grinding-contact/packings`, else
    /// `$HOME/.cache/grinding-contact/packings`, else no cache.
    pub(crate) fn resolve(setting: &str) -> Result<Self> {
        const ALLOWED: &str = "empty (the default location), \"off\" (no cache) or an absolute directory";
        let from = |text: &str| {
            if text == "off" {
                Some(Self::Off)
            } else if Path::new(text).is_absolute() {
                Some(Self::Directory(PathBuf::from(text)))
            } else {
                None
            }
        };
        if !setting.is_empty() {
            return from(setting).ok_or_else(|| PACKING_CACHE.error(format!("{setting:?}"), ALLOWED));
        }
        if let Some(v) = std::env::var_os(CACHE_ENV).filter(|v| !v.is_empty()) {
            let text = v.to_string_lossy();
            return from(&text).ok_or_else(|| Error::OutOfRange {
                field: "GRINDING_CONTACT_CACHE",
                value: format!("{text:?}"),
                allowed: ALLOWED.into(),
            });
        }
        let base = std::env::var_os("XDG_CACHE_HOME")
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
            .filter(|p| p.is_absolute())
            .or_else(|| {
                std::env::var_os("HOME").filter(|v| !v.is_empty()).map(|h| PathBuf::from(h).join(".cache"))
            })
            .filter(|p| p.is_absolute());
        Ok(match base {
            Some(b) => Self::Directory(b.join("grinding-contact").join("packings")),
            None => Self::Off,
        })
    }
}

/// FNV-1a, 64 bits (the `fnv` crate's hasher).
pub(crate) fn fnv1a64(bytes: &[u8]) -> u64 {
    use std::hash::Hasher;
    let mut hasher = fnv::FnvHasher::default();
    hasher.write(bytes);
    hasher.finish()
}

/// The file of the entry of `key` in `directory`.
pub(crate) fn entry_path<E: Entry>(directory: &Path, key: &str) -> PathBuf {
    directory.join(format!("{:016x}.{}", fnv1a64(key.as_bytes()), E::EXTENSION))
}

/// The bytes of the entry of `payload` under `key` (the module doc's layout).
pub(crate) fn encode<E: Entry>(key: &str, payload: &E) -> postcard::Result<Vec<u8>> {
    let mut out = Vec::with_capacity(HEADER + 10 + key.len());
    out.extend_from_slice(&E::MAGIC);
    out.extend_from_slice(&E::FORMAT.to_le_bytes());
    let mut out = postcard::to_extend(&(key, payload), out)?;
    let sum = fnv1a64(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    Ok(out)
}

/// The payload of an entry's bytes, if they are a whole, uncorrupted entry of this kind and
/// format for exactly `key`.
pub(crate) fn decode<E: Entry>(bytes: &[u8], key: &str) -> Option<E> {
    let (body, sum) = bytes.split_at(bytes.len().checked_sub(CHECKSUM)?);
    if body.len() < HEADER || fnv1a64(body).to_le_bytes()[..] != *sum {
        return None;
    }
    let (magic, rest) = body.split_at(8);
    let (format, rest) = rest.split_at(4);
    if *magic != E::MAGIC || *format != E::FORMAT.to_le_bytes() {
        return None;
    }
    let (stored_key, rest) = postcard::take_from_bytes::<&str>(rest).ok()?;
    if stored_key != key {
        return None;
    }
    match postcard::take_from_bytes::<E>(rest) {
        Ok((payload, [])) => Some(payload),
        _ => None,
    }
}

/// The payload stored under `key` in `directory`, if its file is a regular one of at most
/// `largest` bytes (and [`LARGEST_ENTRY`]) holding a good entry: a stray, huge or special
/// file (a FIFO) is not read. A read refreshes the file's modification time, so that
/// [`trim`] removes the entries in use last.
pub(crate) fn load<E: Entry>(directory: &Path, key: &str, largest: u64) -> Option<E> {
    let path = entry_path::<E>(directory, key);
    let limit = largest.min(LARGEST_ENTRY);
    let meta = std::fs::metadata(&path).ok()?;
    if !meta.is_file() || meta.len() > limit {
        return None;
    }
    // The limit holds even if another file took this one's place since.
    let mut bytes = Vec::with_capacity(usize::try_from(meta.len()).ok()?);
    std::fs::File::open(&path).ok()?.take(limit + 1).read_to_end(&mut bytes).ok()?;
    if bytes.len() as u64 > limit {
        return None;
    }
    let payload = decode(&bytes, key)?;
    if let Ok(file) = std::fs::File::options().append(true).open(&path) {
        let _ = file.set_modified(SystemTime::now());
    }
    Some(payload)
}

/// Stores `payload` under `key` in `directory` (created if missing), atomically. A failure
/// leaves the directory as it was and is returned; callers may ignore it (what they built is
/// good either way).
pub(crate) fn store<E: Entry>(directory: &Path, key: &str, payload: &E) -> std::io::Result<()> {
    let bytes = encode(key, payload).map_err(std::io::Error::other)?;
    write_atomically(directory, &entry_path::<E>(directory, key), &bytes)
}

/// Writes `bytes` to `path` in `directory` (created if missing) through a temporary file in
/// the same directory renamed into place, so that a reader sees the whole file or none. A
/// failure leaves the directory as it was.
fn write_atomically(directory: &Path, path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    std::fs::create_dir_all(directory)?;
    // The process and a random number, so that concurrent writers never share a temporary
    // file: not the thread's id, which every copy of the library a host loads counts from 1
    // again (and which would make std register a thread-exit destructor on the thread).
    let nonce = std::hash::BuildHasher::hash_one(&std::collections::hash_map::RandomState::new(), path);
    let tmp = directory.join(format!(
        ".{}.{}.{nonce:016x}.tmp",
        path.file_name().and_then(|n| n.to_str()).unwrap_or("entry"),
        std::process::id(),
    ));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Removes the oldest entries of kind `E` (by modification time) of `directory` until they
/// take at most `limit` bytes. Entries another process removes meanwhile are skipped.
pub(crate) fn trim<E: Entry>(directory: &Path, limit: u64) {
    let Ok(listing) = std::fs::read_dir(directory) else { return };
    let mut entries: Vec<(SystemTime, u64, PathBuf)> = listing
        .flatten()
        .filter(|e| e.path().extension().is_some_and(|x| x == E::EXTENSION))
        .filter_map(|e| {
            let meta = e.metadata().ok()?;
            Some((meta.modified().ok()?, meta.len(), e.path()))
        })
        .collect();
    let mut total: u64 = entries.iter().map(|e| e.1).sum();
    if total <= limit {
        return;
    }
    entries.sort();
    for (_, size, path) in entries {
        if total <= limit {
            break;
        }
        if std::fs::remove_file(&path).is_ok() {
            total = total.saturating_sub(size);
        }
    }
}

/// Whether `name` is a temporary file of [`write_atomically`] for an entry of this cache:
/// `.` + 16 hex digits + `.gc` + the rest of the extension + `.` + ... + `.tmp`. Nothing else
/// in the directory (which may be any directory a user names) is ever removed.
fn is_entry_temporary(name: &str) -> bool {
    let Some(rest) = name.strip_prefix('.') else { return false };
    let hex = rest.get(..16).is_some_and(|h| h.bytes().all(|b| b.is_ascii_hexdigit()));
    let kind =
        rest.get(16..).and_then(|t| t.strip_prefix(".gc")).and_then(|t| t.split_once('.')).is_some_and(
            |(extension, _)| !extension.is_empty() && extension.bytes().all(|b| b.is_ascii_lowercase()),
        );
    hex && kind && name.ends_with(".tmp")
}

/// Removes this cache's temporary files in `directory` older than [`STALE_TEMPORARY`]: those
/// of writers that were killed before their rename.
pub(crate) fn remove_stale_temporaries(directory: &Path) {
    let Ok(listing) = std::fs::read_dir(directory) else { return };
    let now = SystemTime::now();
    for entry in listing.flatten() {
        let name = entry.file_name();
        if !is_entry_temporary(&name.to_string_lossy()) {
            continue;
        }
        let old = entry
            .metadata()
            .and_then(|m| m.modified())
            .is_ok_and(|t| now.duration_since(t).is_ok_and(|age| age > STALE_TEMPORARY));
        if old {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    /// The published FNV-1a 64 test vectors (Fowler, Noll and Vo; the IETF draft
    /// draft-eastlake-fnv): the entries' file names and checksums are FNV-1a 64's.
    #[test]
    fn the_hash_is_fnv_1a_64() {
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }

    /// A payload of every kind of field the caches store.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    struct Sample {
        values: Vec<f64>,
        pairs: Vec<[u32; 2]>,
        count: usize,
        flag: bool,
        note: Option<String>,
    }

    impl Entry for Sample {
        const MAGIC: [u8; 8] = *b"GCTEST\0\0";
        const FORMAT: u32 = 3;
        const EXTENSION: &'static str = "gctest";
    }

    /// The same payload type under the next format version.
    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct NextFormat(Sample);

    impl Entry for NextFormat {
        const MAGIC: [u8; 8] = Sample::MAGIC;
        const FORMAT: u32 = Sample::FORMAT + 1;
        const EXTENSION: &'static str = Sample::EXTENSION;
    }

    /// The same payload type as another kind of entry.
    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct OtherKind(Sample);

    impl Entry for OtherKind {
        const MAGIC: [u8; 8] = *b"GCOTHER\0";
        const FORMAT: u32 = Sample::FORMAT;
        const EXTENSION: &'static str = Sample::EXTENSION;
    }

    fn sample() -> Sample {
        Sample {
            values: vec![
                1.5e-4,
                -0.0,
                f64::MIN_POSITIVE / 3.0,
                f64::INFINITY,
                f64::from_bits(0x7ff8_dead_beef_0001),
                f64::from_bits(0xfff0_0000_0000_0001),
            ],
            pairs: vec![[0, 1], [1, 2]],
            count: 300,
            flag: true,
            note: Some("narrowed".into()),
        }
    }

    fn bits(s: &Sample) -> Vec<u64> {
        s.values.iter().map(|v| v.to_bits()).collect()
    }

    /// The bytes of `body` sealed with its checksum: an entry the checksum cannot tell from a
    /// written one.
    fn sealed(mut body: Vec<u8>) -> Vec<u8> {
        let sum = fnv1a64(&body);
        body.extend_from_slice(&sum.to_le_bytes());
        body
    }

    #[test]
    fn an_entry_reads_back_bit_for_bit_nan_payloads_too() {
        let s = sample();
        let back: Sample = decode(&encode("k", &s).unwrap(), "k").unwrap();
        assert_eq!(bits(&back), bits(&s));
        assert_eq!((back.pairs, back.count, back.flag, back.note), (s.pairs, s.count, s.flag, s.note));
    }

    #[test]
    fn every_truncation_is_a_miss() {
        let bytes = encode("key A", &sample()).unwrap();
        for n in 0..bytes.len() {
            assert_eq!(decode::<Sample>(&bytes[..n], "key A"), None, "truncated to {n}");
        }
    }

    #[test]
    fn every_flipped_byte_is_a_miss() {
        let bytes = encode("key A", &sample()).unwrap();
        for i in 0..bytes.len() {
            let mut b = bytes.clone();
            b[i] ^= 0x5a;
            assert_eq!(decode::<Sample>(&b, "key A"), None, "byte {i} flipped");
        }
    }

    #[test]
    fn another_key_is_a_miss() {
        let bytes = encode("key A", &sample()).unwrap();
        assert_eq!(decode::<Sample>(&bytes, "key B"), None);
        assert_eq!(decode::<Sample>(&bytes, "key A "), None);
        assert_eq!(decode::<Sample>(&bytes, ""), None);
    }

    #[test]
    fn another_format_version_or_kind_is_a_miss() {
        let s = sample();
        let next = encode("k", &NextFormat(s.clone())).unwrap();
        assert_eq!(decode::<Sample>(&next, "k"), None, "a newer format");
        assert_eq!(decode::<NextFormat>(&encode("k", &s).unwrap(), "k"), None, "an older format");
        assert_eq!(decode::<Sample>(&encode("k", &OtherKind(s)).unwrap(), "k"), None, "another kind");
    }

    #[test]
    fn a_sealed_entry_with_bytes_after_its_payload_is_a_miss() {
        let mut bytes = encode("k", &sample()).unwrap();
        bytes.truncate(bytes.len() - CHECKSUM);
        bytes.push(0);
        assert_eq!(decode::<Sample>(&sealed(bytes), "k"), None);
    }

    #[test]
    fn the_location_follows_the_setting_then_the_environment() {
        assert_eq!(CacheLocation::resolve("off").unwrap(), CacheLocation::Off);
        assert_eq!(
            CacheLocation::resolve("/tmp/x").unwrap(),
            CacheLocation::Directory(PathBuf::from("/tmp/x"))
        );
        // A relative directory would follow the process's working directory: refused, named.
        let e = CacheLocation::resolve("ZZZ").unwrap_err().to_string();
        assert!(e.contains("packing_cache") && e.contains("ZZZ") && e.contains("absolute"), "{e}");
    }

    #[test]
    fn store_and_load_go_through_a_directory_and_a_bad_file_is_replaced() {
        let dir = std::env::temp_dir().join(format!("gc-cache-store-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let s = sample();
        assert_eq!(load::<Sample>(&dir, "k", LARGEST_ENTRY), None);
        store(&dir, "k", &s).unwrap();
        let size = std::fs::metadata(entry_path::<Sample>(&dir, "k")).unwrap().len();
        assert_eq!(bits(&load::<Sample>(&dir, "k", size).unwrap()), bits(&s));
        assert_eq!(load::<Sample>(&dir, "k", size - 1), None, "beyond the size given");
        assert_eq!(load::<NextFormat>(&dir, "k", LARGEST_ENTRY), None, "an entry of another format");
        std::fs::write(entry_path::<Sample>(&dir, "k"), b"garbage").unwrap();
        assert_eq!(load::<Sample>(&dir, "k", LARGEST_ENTRY), None);
        store(&dir, "k", &s).unwrap();
        assert!(load::<Sample>(&dir, "k", LARGEST_ENTRY).is_some());
        // No temporary file is left behind.
        let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names.len(), 1, "{names:?}");
        // A directory in an entry's place is not read.
        std::fs::remove_file(entry_path::<Sample>(&dir, "k")).unwrap();
        std::fs::create_dir(entry_path::<Sample>(&dir, "k")).unwrap();
        assert_eq!(load::<Sample>(&dir, "k", LARGEST_ENTRY), None);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn old_temporaries_of_this_cache_go_and_nothing_else() {
        let dir = std::env::temp_dir().join(format!("gc-cache-common-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("0123456789abcdef.gcmap");
        std::fs::write(&path, b"entry").unwrap();
        let old = [
            dir.join(".0123456789abcdef.gcmodel.1.ThreadId(2).tmp"),
            dir.join(".0123456789abcdef.gcmap.12.0123456789abcdef.tmp"),
        ];
        let new = dir.join(".0123456789abcdef.gcpack.1.ThreadId(3).tmp");
        // Old, but not ours: a user's files in a directory they named.
        let foreign = [dir.join(".session.tmp"), dir.join(".0123456789abcdef.gc.tmp")];
        for p in old.iter().chain([&new]).chain(&foreign) {
            std::fs::write(p, b"x").unwrap();
        }
        for p in old.iter().chain(&foreign) {
            let file = std::fs::File::options().append(true).open(p).unwrap();
            file.set_modified(SystemTime::now() - 2 * STALE_TEMPORARY).unwrap();
        }
        remove_stale_temporaries(&dir);
        assert!(old.iter().all(|p| !p.exists()));
        assert!(new.exists() && foreign.iter().all(|p| p.exists()) && path.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
