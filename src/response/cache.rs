//! The response maps in the disk cache (`.gcmap`, beside the packings and built wheels of
//! `crate::cache`): a warm start of the same model reads its map instead of solving its design
//! again. An entry is checked on reading (magic, format, its key text, checksum); a failure to
//! read or write only costs a rebuild.

use std::path::{Path, PathBuf};

use super::ResponseMap;
use crate::cache::{begin_entry, fnv1a64, open_entry, read_entry, seal_entry, write_atomically};
use crate::parameters::ModelParameters;

const MAGIC: &[u8; 8] = b"GCRMAP\0\0";
const FORMAT: u32 = 1;
const EXTENSION: &str = "gcmap";

/// The key of the map of a model: the build of the code (`GC_SOURCE_HASH`) and the resolved
/// parameters, which fix the wheels, the solves and the envelope (the cache's location aside).
pub(crate) fn key(parameters: &ModelParameters) -> String {
    let mut p = parameters.clone();
    p.packing.cache.clear();
    let text = serde_json::to_string(&p).unwrap_or_default();
    format!("response map; build {}; parameters {text}", env!("GC_SOURCE_HASH"))
}

fn entry_path(directory: &Path, key: &str) -> PathBuf {
    directory.join(format!("{:016x}.{EXTENSION}", fnv1a64(key.as_bytes())))
}

/// The map of `key` in `directory`, if there is a good entry.
pub(crate) fn load(directory: &Path, key: &str) -> Option<ResponseMap> {
    let bytes = read_entry(&entry_path(directory, key), None)?;
    let mut reader = open_entry(&bytes, MAGIC, FORMAT, key)?;
    serde_json::from_slice::<ResponseMap>(reader.rest()).ok().filter(ResponseMap::is_whole)
}

/// Stores `map` under `key`. A failure leaves the cache as it was and is returned; callers
/// may ignore it (the map is good either way).
pub(crate) fn store(directory: &Path, key: &str, map: &ResponseMap) -> std::io::Result<()> {
    let payload = serde_json::to_vec(map).map_err(std::io::Error::other)?;
    let mut out = begin_entry(MAGIC, FORMAT, key, payload.len());
    out.extend_from_slice(&payload);
    write_atomically(directory, &entry_path(directory, key), &seal_entry(out))
}
