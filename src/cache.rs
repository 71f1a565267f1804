//! The disk cache's common parts (issue 11): where it is, how an entry is written and read.
//! Its two kinds of entries have their own modules: packings (`packing::cache`, `.gcpack`)
//! and the factorisation's products of built wheels (`pipeline::model_cache`, `.gcmodel`),
//! in one directory. Every entry is checked on reading (magic, format, its key text stored in
//! it, sizes, checksum); a failure to read or write only costs a rebuild.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

use crate::error::{Error, Result};
use crate::parameters::field::PACKING_CACHE;

/// The environment variable that overrides the default cache directory: a directory, or
/// `off` to disable the cache.
pub(crate) const CACHE_ENV: &str = "GRINDING_CONTACT_CACHE";

/// Largest entry file that is read [bytes]: bounds the memory a stray file can take.
const MAX_ENTRY_BYTES: u64 = 1 << 30;

/// Age after which a temporary file of an interrupted write is removed.
const STALE_TEMPORARY: Duration = Duration::from_secs(3600);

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

/// FNV-1a, 64 bits.
pub(crate) fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// The start of an entry's bytes: `magic`, `format` (u32), the key's length (u32) and the
/// key; the entry's data follows, then [`seal_entry`].
pub(crate) fn begin_entry(magic: &[u8; 8], format: u32, key: &str, capacity: usize) -> Vec<u8> {
    let mut out = Vec::with_capacity(16 + key.len() + capacity + 8);
    out.extend_from_slice(magic);
    out.extend_from_slice(&format.to_le_bytes());
    out.extend_from_slice(&(key.len() as u32).to_le_bytes());
    out.extend_from_slice(key.as_bytes());
    out
}

/// Appends the FNV-1a 64 checksum of everything before it: the entry is complete.
pub(crate) fn seal_entry(mut out: Vec<u8>) -> Vec<u8> {
    let sum = fnv1a64(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

/// A reader of the data of an entry made by [`begin_entry`] and [`seal_entry`], if its
/// checksum, magic, format and key are those given; the checksum is not part of the data.
pub(crate) fn open_entry<'a>(bytes: &'a [u8], magic: &[u8; 8], format: u32, key: &str) -> Option<Reader<'a>> {
    if bytes.len() < 8 + 8 {
        return None;
    }
    let (body, sum) = bytes.split_at(bytes.len() - 8);
    if fnv1a64(body) != u64::from_le_bytes(sum.try_into().ok()?) {
        return None;
    }
    let mut r = Reader::new(body);
    if r.take(8)? != magic || r.u32()? != format {
        return None;
    }
    let key_length = r.u32()? as usize;
    if r.take(key_length)? != key.as_bytes() {
        return None;
    }
    Some(r)
}

/// FNV-1a, 128 bits, fed piece by piece: the hash that names the inputs of a built wheel in
/// its key (an accidental collision of two bodies is then out of reach).
pub(crate) struct Fnv1a128(pub(crate) u128);

impl Default for Fnv1a128 {
    fn default() -> Self {
        Self(0x6c62_272e_07bb_0142_62b8_2175_6295_c58d)
    }
}

impl Fnv1a128 {
    pub(crate) fn feed(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u128::from(*b);
            self.0 = self.0.wrapping_mul(0x0000_0000_0100_0000_0000_0000_0000_013b);
        }
    }
}

/// Reads along a byte slice; every read checks the length.
pub(crate) struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    pub(crate) fn new(bytes: &'a [u8]) -> Self {
        Self { bytes, at: 0 }
    }
    pub(crate) fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let end = self.at.checked_add(n)?;
        let s = self.bytes.get(self.at..end)?;
        self.at = end;
        Some(s)
    }
    pub(crate) fn u32(&mut self) -> Option<u32> {
        Some(u32::from_le_bytes(self.take(4)?.try_into().ok()?))
    }
    pub(crate) fn u64(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
    pub(crate) fn f64(&mut self) -> Option<f64> {
        Some(f64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
    /// Bytes of the data in all (read or not).
    pub(crate) fn len(&self) -> usize {
        self.bytes.len()
    }
    /// The bytes not read yet, all of them read.
    pub(crate) fn rest(&mut self) -> &'a [u8] {
        let s = &self.bytes[self.at..];
        self.at = self.bytes.len();
        s
    }
    /// Whether every byte has been read.
    pub(crate) fn at_end(&self) -> bool {
        self.at == self.bytes.len()
    }
}

/// The bytes of the regular file `path` if it has `expected` bytes (when given) and at most
/// [`MAX_ENTRY_BYTES`]: a stray, huge or special file (a FIFO) is not read.
pub(crate) fn read_entry(path: &Path, expected: Option<u64>) -> Option<Vec<u8>> {
    let meta = std::fs::metadata(path).ok()?;
    let fits = meta.is_file() && meta.len() <= MAX_ENTRY_BYTES && expected.is_none_or(|n| meta.len() == n);
    if !fits {
        return None;
    }
    std::fs::read(path).ok()
}

/// Writes `bytes` to `path` in `directory` (created if missing) through a temporary file in
/// the same directory renamed into place, so that a reader sees the whole file or none. A
/// failure leaves the directory as it was.
pub(crate) fn write_atomically(directory: &Path, path: &Path, bytes: &[u8]) -> std::io::Result<()> {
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

/// Whether `name` is a temporary file of [`write_atomically`] for an entry of this cache:
/// `.` + 16 hex digits + `.gcpack.` or `.gcmodel.` + process and thread + `.tmp`. Nothing
/// else in the directory (which may be any directory a user names) is ever removed.
fn is_entry_temporary(name: &str) -> bool {
    let Some(rest) = name.strip_prefix('.') else { return false };
    let hex = rest.get(..16).is_some_and(|h| h.bytes().all(|b| b.is_ascii_hexdigit()));
    let kind = rest.get(16..).is_some_and(|t| t.starts_with(".gcpack.") || t.starts_with(".gcmodel."));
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
    fn only_regular_files_of_the_expected_size_are_read_and_old_temporaries_go() {
        let dir = std::env::temp_dir().join(format!("gc-cache-common-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let path = dir.join("entry");
        write_atomically(&dir, &path, b"12345").unwrap();
        assert_eq!(read_entry(&path, Some(5)).as_deref(), Some(&b"12345"[..]));
        assert_eq!(read_entry(&path, None).as_deref(), Some(&b"12345"[..]));
        assert_eq!(read_entry(&path, Some(6)), None, "another size");
        assert_eq!(read_entry(&dir, None), None, "a directory");
        assert_eq!(read_entry(&dir.join("missing"), None), None);
        let old = dir.join(".0123456789abcdef.gcmodel.1.ThreadId(2).tmp");
        let new = dir.join(".0123456789abcdef.gcpack.1.ThreadId(3).tmp");
        // Old, but not ours: a user's file in a directory they named.
        let foreign = dir.join(".session.tmp");
        for p in [&old, &new, &foreign] {
            std::fs::write(p, b"x").unwrap();
        }
        for p in [&old, &foreign] {
            let file = std::fs::File::options().append(true).open(p).unwrap();
            file.set_modified(SystemTime::now() - 2 * STALE_TEMPORARY).unwrap();
        }
        remove_stale_temporaries(&dir);
        assert!(!old.exists() && new.exists() && foreign.exists() && path.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
