//! The calibration table (data/calibration.csv): one row per (V_g, nu_s) grid point, read at
//! run time from the copy compiled into the library, and interpolated bilinearly.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Name of the table in [`Error::Data`] messages.
const TABLE_NAME: &str = "calibration table (data/calibration.csv)";

/// Column names, in order.
pub const TABLE_COLUMNS: [&str; 11] = [
    "volume_fraction",
    "poisson_ratio",
    "beam_poisson_ratio",
    "beam_radius_ratio",
    "modulus_ratio",
    "modulus_ratio_std",
    "macro_poisson_ratio_std",
    "relative_half_range",
    "specimens",
    "elements",
    "seed",
];

/// One calibrated grid point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CalibrationRow {
    /// Volume fraction V_g of the grains [-].
    pub volume_fraction: f64,
    /// Target macroscopic Poisson's ratio nu_s [-].
    pub poisson_ratio: f64,
    /// Beam Poisson's ratio nu_mu (= nu_s, the first step of paper Section 3.2) [-].
    pub beam_poisson_ratio: f64,
    /// Beam radius ratio r_mu at which the mean nu_macro equals nu_s [-].
    pub beam_radius_ratio: f64,
    /// E_mu / E_s = 1 / (mean E_macro / E_mu at r_mu) [-].
    pub modulus_ratio: f64,
    /// Sample standard deviation of E_mu / E_s over the specimens [-].
    pub modulus_ratio_std: f64,
    /// Sample standard deviation of nu_macro at r_mu over the specimens [-].
    pub macro_poisson_ratio_std: f64,
    /// mu_g / d_g of the specimens' grain sizes [-].
    pub relative_half_range: f64,
    /// Number of specimens averaged [-].
    pub specimens: usize,
    /// Target element counts of those specimens, `;`-separated (e.g. `5000;10000`).
    pub elements: String,
    /// Base seed of the specimens.
    pub seed: u64,
}

/// r_mu and E_mu / E_s for one wheel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BeamCalibration {
    /// Beam radius ratio r_mu [-].
    pub radius_ratio: f64,
    /// E_mu / E_s [-].
    pub modulus_ratio: f64,
}

/// A rectangular (V_g x nu_s) calibration grid.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationTable {
    volume_fractions: Vec<f64>,
    poisson_ratios: Vec<f64>,
    /// Row-major: index = i_vg * poisson_ratios.len() + i_nu.
    cells: Vec<BeamCalibration>,
    rows: Vec<CalibrationRow>,
}

impl CalibrationTable {
    /// Parses the CSV text (header line [`TABLE_COLUMNS`], one row per grid point, every
    /// (V_g, nu_s) pair of the grid present exactly once).
    pub fn parse(text: &str) -> Result<Self> {
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let header = lines.next().ok_or_else(|| data_error("empty file".into()))?;
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        if names != TABLE_COLUMNS {
            return Err(data_error(format!(
                "header {header:?} differs from the expected {:?}",
                TABLE_COLUMNS.join(",")
            )));
        }
        let mut rows = Vec::new();
        for (k, line) in lines.enumerate() {
            rows.push(parse_row(line).map_err(|m| data_error(format!("row {}: {m}", k + 1)))?);
        }
        Self::from_rows(rows)
    }

    /// Builds the grid from rows (any order).
    pub(crate) fn from_rows(rows: Vec<CalibrationRow>) -> Result<Self> {
        let mut volume_fractions: Vec<f64> = rows.iter().map(|r| r.volume_fraction).collect();
        let mut poisson_ratios: Vec<f64> = rows.iter().map(|r| r.poisson_ratio).collect();
        for axis in [&mut volume_fractions, &mut poisson_ratios] {
            axis.sort_by(f64::total_cmp);
            axis.dedup();
        }
        if volume_fractions.len() < 2 || poisson_ratios.len() < 2 {
            return Err(data_error(format!(
                "need at least 2 volume fractions and 2 Poisson's ratios (have {} and {})",
                volume_fractions.len(),
                poisson_ratios.len()
            )));
        }
        let n_nu = poisson_ratios.len();
        let mut cells: Vec<Option<BeamCalibration>> = vec![None; volume_fractions.len() * n_nu];
        for row in &rows {
            if !(row.beam_radius_ratio > 0.0 && row.modulus_ratio > 0.0) {
                return Err(data_error(format!(
                    "V_g {} nu {}: r_mu {} and E_mu/E_s {} must be positive",
                    row.volume_fraction, row.poisson_ratio, row.beam_radius_ratio, row.modulus_ratio
                )));
            }
            // Both values come from the sorted axes built from these rows: found.
            let i = volume_fractions.partition_point(|&v| v < row.volume_fraction);
            let j = poisson_ratios.partition_point(|&v| v < row.poisson_ratio);
            let cell = &mut cells[i * n_nu + j];
            if cell.is_some() {
                return Err(data_error(format!(
                    "V_g {} nu {} appears twice",
                    row.volume_fraction, row.poisson_ratio
                )));
            }
            *cell = Some(BeamCalibration {
                radius_ratio: row.beam_radius_ratio,
                modulus_ratio: row.modulus_ratio,
            });
        }
        let cells = cells
            .iter()
            .enumerate()
            .map(|(k, c)| {
                c.ok_or_else(|| {
                    data_error(format!(
                        "grid point V_g {} nu {} is missing",
                        volume_fractions[k / n_nu],
                        poisson_ratios[k % n_nu]
                    ))
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self { volume_fractions, poisson_ratios, cells, rows })
    }

    /// The grid's volume fractions, increasing.
    pub fn volume_fractions(&self) -> &[f64] {
        &self.volume_fractions
    }

    /// The grid's Poisson's ratios, increasing.
    pub fn poisson_ratios(&self) -> &[f64] {
        &self.poisson_ratios
    }

    /// The rows as read.
    pub fn rows(&self) -> &[CalibrationRow] {
        &self.rows
    }

    /// r_mu and E_mu / E_s at (V_g, nu_s), bilinear between the grid points; an
    /// [`Error::OutOfRange`] naming the field and the grid's range outside it.
    pub fn lookup(&self, volume_fraction: f64, poisson_ratio: f64) -> Result<BeamCalibration> {
        let (i, s) = locate("volume_fraction", &self.volume_fractions, volume_fraction)?;
        let (j, t) = locate("poisson_ratio", &self.poisson_ratios, poisson_ratio)?;
        let n_nu = self.poisson_ratios.len();
        let at = |a: usize, b: usize| self.cells[a * n_nu + b];
        let blend = |f: fn(&BeamCalibration) -> f64| {
            (1.0 - s) * ((1.0 - t) * f(&at(i, j)) + t * f(&at(i, j + 1)))
                + s * ((1.0 - t) * f(&at(i + 1, j)) + t * f(&at(i + 1, j + 1)))
        };
        Ok(BeamCalibration {
            radius_ratio: blend(|c| c.radius_ratio),
            modulus_ratio: blend(|c| c.modulus_ratio),
        })
    }
}

/// Interval index i and fraction in [0, 1] of `value` on the increasing `axis`.
fn locate(field: &'static str, axis: &[f64], value: f64) -> Result<(usize, f64)> {
    let (lo, hi) = (axis[0], axis[axis.len() - 1]);
    if !(value.is_finite() && value >= lo && value <= hi) {
        return Err(Error::out_of_range(
            field,
            value,
            format!("{lo} <= value <= {hi} (range of the calibration table)"),
        ));
    }
    let i = axis.partition_point(|&v| v <= value).saturating_sub(1).min(axis.len() - 2);
    Ok((i, (value - axis[i]) / (axis[i + 1] - axis[i])))
}

fn data_error(message: String) -> Error {
    Error::Data { name: TABLE_NAME, message }
}

fn parse_row(line: &str) -> std::result::Result<CalibrationRow, String> {
    let cells: Vec<&str> = line.split(',').map(str::trim).collect();
    if cells.len() != TABLE_COLUMNS.len() {
        return Err(format!("{} columns, expected {}", cells.len(), TABLE_COLUMNS.len()));
    }
    let number = |k: usize| -> std::result::Result<f64, String> {
        cells[k]
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("{} = {:?} is not a finite number", TABLE_COLUMNS[k], cells[k]))
    };
    let integer = |k: usize| -> std::result::Result<u64, String> {
        cells[k]
            .parse::<u64>()
            .map_err(|_| format!("{} = {:?} is not a non-negative integer", TABLE_COLUMNS[k], cells[k]))
    };
    Ok(CalibrationRow {
        volume_fraction: number(0)?,
        poisson_ratio: number(1)?,
        beam_poisson_ratio: number(2)?,
        beam_radius_ratio: number(3)?,
        modulus_ratio: number(4)?,
        modulus_ratio_std: number(5)?,
        macro_poisson_ratio_std: number(6)?,
        relative_half_range: number(7)?,
        specimens: integer(8)? as usize,
        elements: cells[9].to_string(),
        seed: integer(10)?,
    })
}

/// The CSV text of a table (header and one line per row, in the order given). Floats are
/// written with Rust's shortest round-trip formatting, so parsing gives the same bits back.
pub fn table_csv(rows: &[CalibrationRow]) -> String {
    let mut text = TABLE_COLUMNS.join(",");
    text.push('\n');
    for r in rows {
        text.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{}\n",
            r.volume_fraction,
            r.poisson_ratio,
            r.beam_poisson_ratio,
            r.beam_radius_ratio,
            r.modulus_ratio,
            r.modulus_ratio_std,
            r.macro_poisson_ratio_std,
            r.relative_half_range,
            r.specimens,
            r.elements,
            r.seed
        ));
    }
    text
}

/// Writes [`table_csv`] of the rows to `path` (e.g. `data/calibration.csv`).
pub fn write_table(path: &std::path::Path, rows: &[CalibrationRow]) -> Result<()> {
    std::fs::write(path, table_csv(rows))
        .map_err(|e| Error::Data { name: TABLE_NAME, message: format!("writing {}: {e}", path.display()) })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(vg: f64, nu: f64, r: f64, e: f64) -> CalibrationRow {
        CalibrationRow {
            volume_fraction: vg,
            poisson_ratio: nu,
            beam_poisson_ratio: nu,
            beam_radius_ratio: r,
            modulus_ratio: e,
            modulus_ratio_std: 0.1,
            macro_poisson_ratio_std: 0.01,
            relative_half_range: 0.14,
            specimens: 8,
            elements: "5000;10000".into(),
            seed: 1,
        }
    }

    fn grid() -> Vec<CalibrationRow> {
        vec![
            row(0.4, 0.2, 0.5, 6.0),
            row(0.4, 0.1, 0.7, 5.0),
            row(0.5, 0.1, 0.6, 4.0),
            row(0.5, 0.2, 0.4, 3.0),
        ]
    }

    #[test]
    fn table_round_trips_through_csv_bit_for_bit() {
        let text = table_csv(&grid());
        let table = CalibrationTable::parse(&text).expect("valid table");
        assert_eq!(table.rows(), &grid()[..]);
        assert_eq!(table_csv(table.rows()), text);
    }

    #[test]
    fn bilinear_lookup_is_exact_at_corners_and_linear_on_edges() {
        let table = CalibrationTable::from_rows(grid()).expect("valid grid");
        let c = table.lookup(0.5, 0.1).expect("grid point");
        assert_eq!((c.radius_ratio, c.modulus_ratio), (0.6, 4.0));
        let m = table.lookup(0.45, 0.15).expect("inside");
        assert!((m.modulus_ratio - 4.5).abs() < 1e-12);
        assert!((m.radius_ratio - 0.55).abs() < 1e-12);
    }

    #[test]
    fn lookup_outside_the_grid_names_the_field_and_the_range() {
        let table = CalibrationTable::from_rows(grid()).expect("valid grid");
        match table.lookup(0.3, 0.15) {
            Err(Error::OutOfRange { field, allowed, .. }) => {
                assert_eq!(field, "volume_fraction");
                assert!(allowed.contains("0.4") && allowed.contains("0.5"), "{allowed}");
            }
            other => panic!("expected OutOfRange, got {other:?}"),
        }
        assert!(matches!(
            table.lookup(0.45, f64::NAN),
            Err(Error::OutOfRange { field: "poisson_ratio", .. })
        ));
    }

    #[test]
    fn a_grid_with_a_missing_point_is_rejected() {
        let mut rows = grid();
        rows.pop();
        rows.push(row(0.6, 0.3, 0.5, 1.0));
        assert!(matches!(CalibrationTable::from_rows(rows), Err(Error::Data { .. })));
    }
}
