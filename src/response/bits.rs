//! Serde for `Vec<f64>` as the values' bits: a map read back from the cache or a serialised
//! FMU state gives the same outputs, bit for bit, whatever a text format does to floats.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

pub(crate) fn serialize<S: Serializer>(values: &[f64], s: S) -> Result<S::Ok, S::Error> {
    values.iter().map(|v| v.to_bits()).collect::<Vec<u64>>().serialize(s)
}

pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    Ok(Vec::<u64>::deserialize(d)?.into_iter().map(f64::from_bits).collect())
}
