//! The wheel's compliance at the candidate peaks: the columns (displacement of every peak
//! under a unit load on one grit, from the static solver's window block) and the trait the
//! contact iteration reads them through.

use nalgebra::Vector3;

use crate::error::Result;

/// Displacement of every candidate's peak under a unit load on one grit.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GritColumn {
    /// Under a unit normal force on the grit's peak (1 N towards the wheel, -y) [m/N].
    pub normal: Vec<Vector3<f64>>,
    /// Under a unit tangential force on the grit's peak (1 N along -z) [m/N].
    pub tangential: Vec<Vector3<f64>>,
}

impl GritColumn {
    /// ||other - self|| / ||self|| over the peaks `rows` keeps, normal and tangential
    /// responses together: how far another model of the same wheel moves this column (the
    /// proof of the cut slice, docs/MODEL.md section 2).
    pub fn relative_change(&self, other: &GritColumn, rows: impl Fn(usize) -> bool) -> f64 {
        let (mut diff, mut norm) = (0.0, 0.0);
        for i in (0..self.normal.len()).filter(|&i| rows(i)) {
            diff += (self.normal[i] - other.normal[i]).norm_squared()
                + (self.tangential[i] - other.tangential[i]).norm_squared();
            norm += self.normal[i].norm_squared() + self.tangential[i].norm_squared();
        }
        (diff / norm).sqrt()
    }
}

/// The wheel's compliance at the candidate peaks.
pub trait Compliance {
    /// Makes the columns of the listed candidates available (computing them if needed).
    /// The values must not depend on which columns were computed before or together.
    fn ensure_columns(&mut self, candidates: &[usize]) -> Result<()>;
    /// The column of a candidate, if available, with one entry per candidate in its normal
    /// and its tangential part. A rigid wheel has none. A column, once returned, stays the
    /// same for the life of the value (a balance keeps combinations of it).
    fn column(&self, candidate: usize) -> Option<&GritColumn>;
    /// Whether the wheel is rigid (no column is ever needed).
    fn is_rigid(&self) -> bool {
        false
    }
}

/// A rigid wheel: grits do not move under load. The baseline of MODEL.md section 9.
#[derive(Debug, Clone, Copy, Default)]
pub struct RigidWheel;

impl Compliance for RigidWheel {
    fn ensure_columns(&mut self, _: &[usize]) -> Result<()> {
        Ok(())
    }
    fn column(&self, _: usize) -> Option<&GritColumn> {
        None
    }
    fn is_rigid(&self) -> bool {
        true
    }
}

/// A compliance whose every column is known beforehand (a built wheel's window columns,
/// one per candidate in candidate order).
#[derive(Debug, Clone, Copy)]
pub struct KnownColumns<'a> {
    /// One column per candidate.
    pub columns: &'a [GritColumn],
}

impl Compliance for KnownColumns<'_> {
    fn ensure_columns(&mut self, _candidates: &[usize]) -> Result<()> {
        Ok(())
    }

    fn column(&self, candidate: usize) -> Option<&GritColumn> {
        self.columns.get(candidate)
    }
}
