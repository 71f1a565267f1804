//! The response maps in the disk cache (`.gcmap`, in the store of `crate::cache`): a warm
//! start of the same model reads its map instead of solving its design again. A map read back
//! is served only if its parts fit together ([`ResponseMap::is_whole`]). Every model a host
//! builds leaves its map (about 80 kB), so the maps are trimmed as the built wheels are: the
//! least recently used go first once they take more than [`MAP_CACHE_LIMIT`].

use std::path::Path;

use super::ResponseMap;
use crate::cache::{self, Entry, LARGEST_ENTRY};
use crate::parameters::ModelParameters;

/// The most bytes the maps of one cache directory take (a few thousand maps).
pub(crate) const MAP_CACHE_LIMIT: u64 = 256 << 20;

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

/// Stores `map` under `key`, then trims the directory's maps to [`MAP_CACHE_LIMIT`]. A failure
/// leaves the cache as it was and is returned; callers may ignore it (the map is good either
/// way).
pub(crate) fn store(directory: &Path, key: &str, map: &ResponseMap) -> std::io::Result<()> {
    cache::store(directory, key, map)?;
    cache::trim::<ResponseMap>(directory, MAP_CACHE_LIMIT);
    Ok(())
}

#[cfg(test)]
mod tests {
    use std::time::{Duration, SystemTime};

    use super::*;

    #[test]
    fn the_maps_are_trimmed_oldest_first_and_nothing_else_is_touched() {
        let dir = std::env::temp_dir().join(format!("gc-map-trim-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let now = SystemTime::now();
        for (name, age) in [("a.gcmap", 30), ("b.gcmap", 20), ("c.gcmap", 10), ("d.gcmodel", 40)] {
            let path = dir.join(name);
            std::fs::write(&path, vec![0u8; 1000]).unwrap();
            let file = std::fs::File::options().write(true).open(&path).unwrap();
            file.set_modified(now - Duration::from_secs(age)).unwrap();
        }
        cache::trim::<ResponseMap>(&dir, 2500);
        let left: Vec<bool> =
            ["a.gcmap", "b.gcmap", "c.gcmap", "d.gcmodel"].iter().map(|n| dir.join(n).exists()).collect();
        assert_eq!(left, [false, true, true, true], "the oldest map goes, the built wheel stays");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
