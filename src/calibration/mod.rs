//! Calibration of the beam micro-parameters (paper Section 3.2, Fig. 5, Table 2; MODEL.md
//! Section 4) by numerical tensile tests on cylindrical specimens sintered as the wheel.
//!
//! Two steps: nu_mu := nu_s; r_mu is where the mean macroscopic Poisson's ratio of the
//! specimens equals nu_s (monotone cubic interpolation of an r_mu sweep); then, the response
//! being linear in E_mu, E_mu / E_s = 1 / (E_macro / E_mu at that r_mu). The results for a
//! grid of (V_g, nu_s) ship as `data/calibration.csv`, compiled in and read at run time by
//! [`lookup`] (here and in `table.rs`); [`calibrate`] regenerates rows of it offline
//! (`calibrate.rs`, on the tensile tests of `tensile.rs` and the helpers of `fit.rs`). The run
//! time never fits.

mod calibrate;
mod fit;
mod table;
mod tensile;

use std::sync::OnceLock;

use crate::error::Result;

pub use calibrate::{
    calibrate, calibrate_grid, specimen_seed, CalibrationReport, CalibrationSettings, PoissonCalibration,
    SizeStatistics,
};
pub use fit::MonotoneCubic;
pub use table::{table_csv, write_table, BeamCalibration, CalibrationRow, CalibrationTable, TABLE_COLUMNS};
pub use tensile::{
    build_specimen, specimen_radius, tensile_test, Specimen, SpecimenSettings, TensileResult, TensileRig,
};

/// The shipped calibration table, compiled in.
pub(crate) const SHIPPED_TABLE: &str = include_str!("../../data/calibration.csv");

/// The grid of the shipped table: volume fractions V_g [-].
pub const TABLE_VOLUME_FRACTIONS: [f64; 6] = [0.40, 0.44, 0.48, 0.50, 0.52, 0.56];
/// The grid of the shipped table: Poisson's ratios nu_s [-].
pub const TABLE_POISSON_RATIOS: [f64; 3] = [0.15, 0.20, 0.25];

/// The shipped table, parsed once.
pub fn shipped_table() -> Result<&'static CalibrationTable> {
    static TABLE: OnceLock<Result<CalibrationTable>> = OnceLock::new();
    TABLE.get_or_init(|| CalibrationTable::parse(SHIPPED_TABLE)).as_ref().map_err(Clone::clone)
}

/// r_mu and E_mu / E_s for a wheel of volume fraction V_g and Poisson's ratio nu_s, bilinear
/// in the shipped table; [`Error::OutOfRange`] outside its grid.
pub fn lookup(volume_fraction: f64, poisson_ratio: f64) -> Result<BeamCalibration> {
    shipped_table()?.lookup(volume_fraction, poisson_ratio)
}
