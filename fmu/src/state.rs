//! The FMU state (fmi2GetFMUstate and friends) and its serialised form.
//!
//! The model is a pure function of (parameters, loads), so the state is the parameters, the
//! current inputs, the time, the FMI phase and the last outputs. In-process snapshots also
//! keep a clone of the built `ContactModel`, so that restoring costs no rebuild; a
//! deserialised snapshot rebuilds it from the parameters when next needed.
//!
//! Serialised layout (little-endian): magic `GCFMUST\0` (8 bytes), format version (u32),
//! payload length (u64), payload (JSON), checksum (u64 FNV-1a of all preceding bytes).

use grinding_contact::model::{ContactModel, ContactOutputs};
use grinding_contact::parameters::{Loads, ModelParameters};
use model_description::{Access, Causality, Value, Variable};
use serde::{Deserialize, Serialize};

use crate::phase::Phase;

/// First bytes of every serialised state.
pub const MAGIC: &[u8; 8] = b"GCFMUST\0";
/// Version of the serialised format; other versions are refused.
pub const FORMAT_VERSION: u32 = 1;
const HEADER: usize = 8 + 4 + 8;
const TRAILER: usize = 8;

/// Tag that marks a live snapshot allocation (guards against foreign pointers).
pub(crate) const SNAPSHOT_TAG: u64 = 0x4743_534e_4150_5348;

/// One saved FMU state.
#[derive(Debug, Clone)]
pub(crate) struct Snapshot {
    /// [`SNAPSHOT_TAG`] while the allocation is live.
    pub tag: u64,
    /// What is serialised.
    pub data: SnapshotData,
    /// The built model at the time of the snapshot (in-process only).
    pub model: Option<ContactModel>,
}

/// The serialisable part of a snapshot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnapshotData {
    /// GUID of the FMU that wrote it.
    pub guid: String,
    /// FMI phase.
    pub phase: Phase,
    /// Parameters.
    pub parameters: ModelParameters,
    /// Current inputs.
    pub loads: Loads,
    /// Current communication point, as f64 bits (exact).
    pub time_bits: u64,
    /// Start time given to fmi2SetupExperiment, as f64 bits.
    pub start_time_bits: u64,
    /// Stop time given to fmi2SetupExperiment, as f64 bits.
    pub stop_time_bits: Option<u64>,
    /// The outputs of the last balanced state.
    pub outputs: Option<ContactOutputs>,
    /// Whether those outputs are stale (parameters or inputs changed in initialisation mode).
    pub outputs_stale: bool,
    /// Input derivatives set for the next step (None: zero).
    #[serde(default)]
    pub input_derivatives: Option<Loads>,
    /// The outputs' time derivatives at the current time (None: zero).
    #[serde(default)]
    pub output_derivatives: Option<ContactOutputs>,
    /// The response map of the model (map mode), so that a restored state needs no new map.
    #[serde(default)]
    pub response_map: Option<grinding_contact::response::ResponseMap>,
}

/// 64-bit FNV-1a (the `fnv` crate's hasher): every step is a bijection of the hash state, so
/// any change of one byte changes the result.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    use std::hash::Hasher;
    let mut hasher = fnv::FnvHasher::default();
    hasher.write(bytes);
    hasher.finish()
}

impl SnapshotData {
    /// The serialised bytes.
    pub fn serialize(&self) -> Result<Vec<u8>, String> {
        let payload = serde_json::to_vec(self).map_err(|e| format!("cannot serialise the FMU state: {e}"))?;
        let mut out = Vec::with_capacity(HEADER + payload.len() + TRAILER);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&payload);
        let checksum = fnv1a64(&out);
        out.extend_from_slice(&checksum.to_le_bytes());
        Ok(out)
    }

    /// Reads serialised bytes; refuses foreign, truncated, corrupt or other-version bytes and
    /// states of another FMU (`guid`).
    pub fn deserialize(bytes: &[u8], guid: &str) -> Result<Self, String> {
        if bytes.len() < HEADER + TRAILER {
            return Err(format!(
                "serialised FMU state has {} bytes (allowed: at least {}): truncated or foreign",
                bytes.len(),
                HEADER + TRAILER
            ));
        }
        if &bytes[..8] != MAGIC {
            return Err(
                "serialised FMU state does not start with the magic GCFMUST: not a GrindingContact state"
                    .into(),
            );
        }
        let mut word4 = [0u8; 4];
        word4.copy_from_slice(&bytes[8..12]);
        let version = u32::from_le_bytes(word4);
        if version != FORMAT_VERSION {
            return Err(format!(
                "serialised FMU state has format version {version} (allowed: {FORMAT_VERSION})"
            ));
        }
        let mut word8 = [0u8; 8];
        word8.copy_from_slice(&bytes[12..20]);
        let length = u64::from_le_bytes(word8);
        let available = (bytes.len() - HEADER - TRAILER) as u64;
        if length != available {
            return Err(format!(
                "serialised FMU state declares a payload of {length} bytes but {available} follow (allowed: equal): truncated or corrupt"
            ));
        }
        let body = bytes.len() - TRAILER;
        word8.copy_from_slice(&bytes[body..]);
        let stored = u64::from_le_bytes(word8);
        let actual = fnv1a64(&bytes[..body]);
        if stored != actual {
            return Err(format!(
                "serialised FMU state is corrupt: checksum {actual:#018x} does not match the stored {stored:#018x}"
            ));
        }
        let data: SnapshotData = serde_json::from_slice(&bytes[HEADER..body])
            .map_err(|e| format!("serialised FMU state does not decode: {e}"))?;
        if data.guid != guid {
            return Err(format!(
                "serialised FMU state was written by an FMU with guid {} (allowed: {guid})",
                data.guid
            ));
        }
        data.check_meaning(&model_description::variables())?;
        Ok(data)
    }

    /// Refuses a state that no instance of this FMU can be in: a value outside its variable's
    /// declared range, a parameter field that no variable sets, a time that is not finite. A
    /// state with a valid checksum may still have been written by hand.
    fn check_meaning(&self, variables: &[Variable]) -> Result<(), String> {
        let time = f64::from_bits(self.time_bits);
        let start = f64::from_bits(self.start_time_bits);
        let stop = self.stop_time_bits.map(f64::from_bits);
        if !time.is_finite() || !start.is_finite() || stop.is_some_and(f64::is_nan) {
            return Err(format!(
                "serialised FMU state has time {time}, start time {start}, stop time {stop:?} (allowed: finite values)"
            ));
        }
        let mut reachable = ModelParameters::default();
        for v in variables.iter().filter(|v| v.causality() != Causality::Output) {
            let value = v.value(&self.parameters, &self.loads, None);
            if let Some(x) = match value {
                Some(Value::Real(x)) => Some(x),
                Some(Value::Integer(i)) if matches!(v.access, Access::ParameterInteger { .. }) => {
                    Some(f64::from(i))
                }
                _ => None,
            } {
                if !v.in_range(x) {
                    return Err(format!(
                        "serialised FMU state has {} = {x} (allowed: {})",
                        v.name,
                        v.range_text()
                    ));
                }
            }
            match (v.access, value) {
                (Access::ParameterReal { set, .. }, Some(Value::Real(x))) => set(&mut reachable, x),
                (Access::ParameterInteger { set, .. }, Some(Value::Integer(i))) => set(&mut reachable, i),
                (Access::ParameterBoolean { set, .. }, Some(Value::Boolean(b))) => set(&mut reachable, b),
                (Access::ParameterString { set, .. }, Some(Value::String(t))) => set(&mut reachable, &t),
                (Access::ParameterEnumeration { set, .. }, Some(Value::Integer(i))) => {
                    set(&mut reachable, i);
                }
                _ => {}
            }
        }
        if reachable != self.parameters {
            return Err("serialised FMU state holds parameters that no FMU variable can set (allowed: the values the variables reach from the defaults)".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> SnapshotData {
        let mut parameters = ModelParameters::default();
        parameters.contact.yield_stress = Some(0.1 + 0.2);
        SnapshotData {
            guid: "{g}".into(),
            phase: Phase::StepComplete,
            parameters,
            loads: Loads { normal_force: 1.0 / 3.0, ..Loads::default() },
            time_bits: (0.1f64 + 0.7).to_bits(),
            start_time_bits: 0,
            stop_time_bits: Some(2.5f64.to_bits()),
            outputs: None,
            outputs_stale: true,
            input_derivatives: None,
            output_derivatives: None,
            response_map: None,
        }
    }

    #[test]
    fn serialised_state_reads_back_bit_for_bit() {
        let s = sample();
        let bytes = s.serialize().expect("serialises");
        assert_eq!(SnapshotData::deserialize(&bytes, "{g}").expect("reads"), s);
    }

    #[test]
    fn every_truncation_and_every_single_bit_flip_is_refused() {
        let bytes = sample().serialize().expect("serialises");
        for n in 0..bytes.len() {
            assert!(SnapshotData::deserialize(&bytes[..n], "{g}").is_err(), "truncated to {n}");
        }
        for i in 0..bytes.len() {
            for bit in 0..8 {
                let mut b = bytes.clone();
                b[i] ^= 1 << bit;
                assert!(SnapshotData::deserialize(&b, "{g}").is_err(), "flip byte {i} bit {bit}");
            }
        }
    }

    #[test]
    fn states_of_another_fmu_or_version_are_refused() {
        let mut bytes = sample().serialize().expect("serialises");
        assert!(SnapshotData::deserialize(&bytes, "{other}").unwrap_err().contains("guid"));
        bytes[8] = 2;
        let n = bytes.len() - 8;
        let c = fnv1a64(&bytes[..n]).to_le_bytes();
        bytes[n..].copy_from_slice(&c);
        assert!(SnapshotData::deserialize(&bytes, "{g}").unwrap_err().contains("version 2"));
    }

    #[test]
    fn states_no_instance_can_be_in_are_refused_naming_the_value() {
        let refused = |edit: fn(&mut SnapshotData)| {
            let mut s = sample();
            edit(&mut s);
            SnapshotData::deserialize(&s.serialize().expect("serialises"), "{g}").unwrap_err()
        };
        assert!(refused(|s| s.loads.set_depth = -1.0).contains("a = -1"));
        assert!(refused(|s| s.parameters.ensemble.wheels = 0).contains("nWheels = 0"));
        assert!(refused(|s| s.time_bits = f64::NAN.to_bits()).contains("time NaN"));
        assert!(refused(|s| s.parameters.packing.seed = u64::MAX).contains("no FMU variable"));
        assert!(refused(|s| s.parameters.wheel.density = Some(0.0)).contains("no FMU variable"));
    }
}
