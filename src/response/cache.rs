//! The response maps in the disk cache (`.gcmap`, in the store of `crate::cache`): a warm
//! start of the same model reads its map instead of solving its design again. A map read back
//! is served only if its parts fit together ([`ResponseMap::is_whole`]).

use std::path::Path;

use super::ResponseMap;
use crate::cache::{self, Entry, LARGEST_ENTRY};
use crate::parameters::ModelParameters;

impl Entry for ResponseMap {
    const MAGIC: [u8; 8] = *b"GCRMAP\0\0";
    const FORMAT: u32 = 2;
    const EXTENSION: &'static str = "gcmap";
}

/// The key of the map of a model: the build of the code (`GC_SOURCE_HASH`) and the resolved
/// parameters, which fix the wheels, the solves and the envelope (the cache's location aside).
pub(crate) fn key(parameters: &ModelParameters) -> String {
    let mut p = parameters.clone();
    p.packing.cache.clear();
    let text = serde_json::to_string(&p).unwrap_or_default();
    format!("response map; build {}; parameters {text}", env!("GC_SOURCE_HASH"))
}

/// The map of `key` in `directory`, if there is a good entry.
pub(crate) fn load(directory: &Path, key: &str) -> Option<ResponseMap> {
    cache::load(directory, key, LARGEST_ENTRY).filter(ResponseMap::is_whole)
}

/// Stores `map` under `key`. A failure leaves the cache as it was and is returned; callers
/// may ignore it (the map is good either way).
pub(crate) fn store(directory: &Path, key: &str, map: &ResponseMap) -> std::io::Result<()> {
    cache::store(directory, key, map)
}
