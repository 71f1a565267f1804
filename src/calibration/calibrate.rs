//! The offline fitting of the calibration (paper Section 3.2, Fig. 5, Table 2; MODEL.md
//! Section 4): tensile tests of random specimens over an r_mu sweep, r_mu where their mean
//! Poisson's ratio is nu_s, E_mu / E_s from their modulus there; what regenerates rows of
//! `data/calibration.csv`. The run time reads that table ([`super::lookup`]) and never
//! calls this.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::fit::{mean_and_std, MonotoneCubic};
use super::table::CalibrationRow;
use super::tensile::{build_specimen, SpecimenSettings, TensileResult, TensileRig};
use super::TABLE_POISSON_RATIOS;
use crate::body::BeamMaterial;
use crate::error::{check_range, Error, Result};

/// Settings of a calibration run at one volume fraction.
#[derive(Clone)]
pub struct CalibrationSettings<'a> {
    /// Volume fraction V_g [-]. Default 0.48.
    pub volume_fraction: f64,
    /// Target Poisson's ratios nu_s, one table row each (the packings are shared) [-].
    /// Default [0.2].
    pub poisson_ratios: Vec<f64>,
    /// Relative half range mu_g / d_g of the grain sizes [-]. Default 0.14 (between A46I8V's
    /// 0.148 and A60K7V's 0.127; Eq. 7 gives 0.12 to 0.15 over the F series).
    pub relative_half_range: f64,
    /// Specimen sizes (target element counts) [-]. Default [500, 1000, 2000, 5000, 10000].
    pub sizes: Vec<usize>,
    /// Random specimens per size [-]. Default 4 (as the paper).
    pub specimens_per_size: usize,
    /// The sizes whose specimens give the table row (the large ones, free of surface
    /// effects) [-]. Default [5000, 10000].
    pub table_sizes: Vec<usize>,
    /// The r_mu sweep, increasing [-]. Default 0.4, 0.5, ..., 1.0 (covers nu_s 0.15 to 0.25
    /// over V_g 0.40 to 0.56).
    pub radius_ratios: Vec<f64>,
    /// Base seed; specimen k of size n has seed [`specimen_seed`]`(seed, n, k)`. Default 1.
    pub seed: u64,
    /// Length over diameter of the specimens [-]. Default 2.
    pub aspect_ratio: f64,
    /// Called with a line of text after each specimen (from worker threads).
    pub progress: Option<&'a (dyn Fn(&str) + Sync)>,
}

impl Default for CalibrationSettings<'_> {
    fn default() -> Self {
        Self {
            volume_fraction: 0.48,
            poisson_ratios: vec![0.2],
            relative_half_range: 0.14,
            sizes: vec![500, 1000, 2000, 5000, 10000],
            specimens_per_size: 4,
            table_sizes: vec![5000, 10000],
            radius_ratios: (4..=10).map(|k| k as f64 / 10.0).collect(),
            seed: 1,
            aspect_ratio: 2.0,
            progress: None,
        }
    }
}

impl CalibrationSettings<'_> {
    /// The settings that made the shipped table's rows at one V_g: every nu_s of
    /// [`TABLE_POISSON_RATIOS`], the other fields at their defaults.
    pub fn for_table(volume_fraction: f64) -> Self {
        Self { volume_fraction, poisson_ratios: TABLE_POISSON_RATIOS.to_vec(), ..Self::default() }
    }
}

/// Runs [`calibrate`] at each volume fraction with `base`'s other settings, in order (what
/// regenerates `data/calibration.csv`: `calibrate_grid(&CalibrationSettings::for_table(0.0),
/// &TABLE_VOLUME_FRACTIONS)`, then [`super::write_table`] of the reports' rows).
pub fn calibrate_grid(
    base: &CalibrationSettings,
    volume_fractions: &[f64],
) -> Result<Vec<CalibrationReport>> {
    volume_fractions
        .iter()
        .map(|&volume_fraction| calibrate(&CalibrationSettings { volume_fraction, ..base.clone() }))
        .collect()
}

/// Mean grain diameter of the calibration specimens [m]; E_macro / E_mu does not depend on it.
pub(crate) const SPECIMEN_MEAN_DIAMETER: f64 = 0.3e-3;
/// E_mu of the calibration specimens [Pa]; E_macro is proportional to it.
pub(crate) const SPECIMEN_BEAM_MODULUS: f64 = 100e9;

/// Seed of specimen `k` of size `elements` in a run of base seed `seed`.
pub fn specimen_seed(seed: u64, elements: usize, k: usize) -> u64 {
    seed.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(((elements as u64) << 8) + k as u64)
}

/// Statistics of one specimen size at the chosen r_mu.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SizeStatistics {
    /// Target element count [-].
    pub n_elements: usize,
    /// Mean element count actually tested (after floating elements are removed) [-].
    pub mean_elements: f64,
    /// Specimens [-].
    pub specimens: usize,
    /// Mean of E_macro / E_mu [-].
    pub modulus_ratio_mean: f64,
    /// Sample standard deviation of E_macro / E_mu [-].
    pub modulus_ratio_std: f64,
    /// Mean of nu_macro [-].
    pub poisson_ratio_mean: f64,
    /// Sample standard deviation of nu_macro [-].
    pub poisson_ratio_std: f64,
    /// Mean nu_macro of the specimens at each r_mu of the sweep [-].
    pub sweep_poisson_ratio: Vec<f64>,
    /// Mean E_macro / E_mu of the specimens at each r_mu of the sweep [-].
    pub sweep_modulus_ratio: Vec<f64>,
}

/// The calibration of one target nu_s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoissonCalibration {
    /// Target nu_s = nu_mu [-].
    pub poisson_ratio: f64,
    /// The table row.
    pub row: CalibrationRow,
    /// Per size, at the chosen r_mu.
    pub sizes: Vec<SizeStatistics>,
}

/// What [`calibrate`] found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CalibrationReport {
    /// Volume fraction V_g [-].
    pub volume_fraction: f64,
    /// mu_g / d_g [-].
    pub relative_half_range: f64,
    /// The r_mu sweep [-].
    pub radius_ratios: Vec<f64>,
    /// Mean shrink factor of Eq. 11 over the specimens [-].
    pub mean_shrink_factor: f64,
    /// Mean coordination number of the specimens (beams per element, both ends) [-].
    pub mean_coordination: f64,
    /// One entry per target nu_s.
    pub calibrations: Vec<PoissonCalibration>,
    /// Wall time [s].
    pub seconds: f64,
}

impl CalibrationReport {
    /// The table rows, in the order of the settings' Poisson's ratios.
    pub fn rows(&self) -> Vec<CalibrationRow> {
        self.calibrations.iter().map(|c| c.row.clone()).collect()
    }
}

/// One specimen's sweep: [nu index][r index] -> tensile result.
struct SpecimenSweep {
    n_elements: usize,
    shrink_factor: f64,
    coordination: f64,
    results: Vec<Vec<TensileResult>>,
}

fn check_settings(settings: &CalibrationSettings) -> Result<()> {
    check_range("volume_fraction", settings.volume_fraction, 0.05, 0.64)?;
    check_range("relative_half_range", settings.relative_half_range, 0.0, 0.9)?;
    if settings.poisson_ratios.is_empty() {
        return Err(Error::OutOfRange {
            field: "poisson_ratios",
            value: "none".into(),
            allowed: "at least one".into(),
        });
    }
    for &nu in &settings.poisson_ratios {
        check_range("poisson_ratio", nu, 0.0, 0.49)?;
    }
    if settings.radius_ratios.len() < 2 || settings.radius_ratios.windows(2).any(|w| !(w[1] > w[0])) {
        return Err(Error::OutOfRange {
            field: "radius_ratios",
            value: format!("{:?}", settings.radius_ratios),
            allowed: "at least 2 values, strictly increasing".into(),
        });
    }
    if settings.specimens_per_size == 0 {
        return Err(Error::out_of_range("specimens_per_size", 0.0, ">= 1"));
    }
    if settings.table_sizes.is_empty() || settings.table_sizes.iter().any(|n| !settings.sizes.contains(n)) {
        return Err(Error::OutOfRange {
            field: "table_sizes",
            value: format!("{:?}", settings.table_sizes),
            allowed: format!("a non-empty subset of sizes {:?}", settings.sizes),
        });
    }
    Ok(())
}

/// Runs the calibration at one V_g for every target nu_s of the settings: every specimen
/// (sizes x specimens_per_size, in parallel, collected in order so that the result does not
/// depend on the thread count) is sintered once and tested at every (nu_mu = nu_s, r_mu).
/// The row's r_mu solves mean nu_macro(r_mu) = nu_s over the table sizes' specimens; its
/// E_mu / E_s is 1 / mean (E_macro / E_mu) there (interpolated in log-log).
pub fn calibrate(settings: &CalibrationSettings) -> Result<CalibrationReport> {
    check_settings(settings)?;
    let start = std::time::Instant::now();
    let jobs: Vec<(usize, usize)> =
        settings.sizes.iter().flat_map(|&n| (0..settings.specimens_per_size).map(move |k| (n, k))).collect();
    let total = jobs.len();
    let sweeps: Vec<SpecimenSweep> =
        jobs.par_iter().map(|&(n, k)| run_specimen(settings, n, k, total)).collect::<Result<Vec<_>>>()?;
    let mean_shrink_factor = sweeps.iter().map(|s| s.shrink_factor).sum::<f64>() / sweeps.len() as f64;
    let mean_coordination = sweeps.iter().map(|s| s.coordination).sum::<f64>() / sweeps.len() as f64;
    let r = &settings.radius_ratios;
    let log_r: Vec<f64> = r.iter().map(|x| x.ln()).collect();
    let mut calibrations = Vec::new();
    for (q, &nu_s) in settings.poisson_ratios.iter().enumerate() {
        let table: Vec<&SpecimenSweep> =
            sweeps.iter().filter(|s| settings.table_sizes.contains(&s.n_elements)).collect();
        let (nu_curve, e_curve) = mean_curves(&table, q, r.len());
        let nu_fit = MonotoneCubic::new(r, &nu_curve)?;
        let chosen = nu_fit.first_crossing(nu_s).ok_or_else(|| Error::OutOfRange {
            field: "poisson_ratio",
            value: format!("{nu_s}"),
            allowed: format!(
                "a value the sweep r_mu {:?} reaches at V_g {}: mean nu_macro runs {:?}",
                r, settings.volume_fraction, nu_curve
            ),
        })?;
        let e_fit = MonotoneCubic::new(&log_r, &e_curve.iter().map(|e| e.ln()).collect::<Vec<_>>())?;
        let modulus_ratio = 1.0 / e_fit.eval(chosen.ln()).exp();
        // Per specimen, at the chosen r_mu: its own interpolated curves.
        let at_chosen = |s: &SpecimenSweep| -> Result<(f64, f64)> {
            let nu: Vec<f64> = s.results[q].iter().map(|t| t.poisson_ratio).collect();
            let le: Vec<f64> =
                s.results[q].iter().map(|t| (t.young_modulus / SPECIMEN_BEAM_MODULUS).ln()).collect();
            Ok((
                MonotoneCubic::new(r, &nu)?.eval(chosen),
                MonotoneCubic::new(&log_r, &le)?.eval(chosen.ln()).exp(),
            ))
        };
        let mut sizes = Vec::new();
        for &n in &settings.sizes {
            let group: Vec<&SpecimenSweep> = sweeps.iter().filter(|s| s.n_elements == n).collect();
            let values = group.iter().map(|s| at_chosen(s)).collect::<Result<Vec<_>>>()?;
            let (nu_mean, nu_std) = mean_and_std(&values.iter().map(|v| v.0).collect::<Vec<_>>());
            let (e_mean, e_std) = mean_and_std(&values.iter().map(|v| v.1).collect::<Vec<_>>());
            let (sweep_poisson_ratio, sweep_modulus_ratio) = mean_curves(&group, q, r.len());
            let mean_elements = group
                .iter()
                .map(|s| s.results[q].iter().map(|t| t.elements as f64).sum::<f64>() / r.len() as f64)
                .sum::<f64>()
                / group.len() as f64;
            sizes.push(SizeStatistics {
                n_elements: n,
                mean_elements,
                specimens: group.len(),
                modulus_ratio_mean: e_mean,
                modulus_ratio_std: e_std,
                poisson_ratio_mean: nu_mean,
                poisson_ratio_std: nu_std,
                sweep_poisson_ratio,
                sweep_modulus_ratio,
            });
        }
        let table_values = table.iter().map(|s| at_chosen(s)).collect::<Result<Vec<_>>>()?;
        let (_, modulus_ratio_std) =
            mean_and_std(&table_values.iter().map(|v| 1.0 / v.1).collect::<Vec<_>>());
        let (_, macro_poisson_ratio_std) =
            mean_and_std(&table_values.iter().map(|v| v.0).collect::<Vec<_>>());
        let row = CalibrationRow {
            volume_fraction: settings.volume_fraction,
            poisson_ratio: nu_s,
            beam_poisson_ratio: nu_s,
            beam_radius_ratio: chosen,
            modulus_ratio,
            modulus_ratio_std,
            macro_poisson_ratio_std,
            relative_half_range: settings.relative_half_range,
            specimens: table.len(),
            elements: settings.table_sizes.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(";"),
            seed: settings.seed,
        };
        calibrations.push(PoissonCalibration { poisson_ratio: nu_s, row, sizes });
    }
    Ok(CalibrationReport {
        volume_fraction: settings.volume_fraction,
        relative_half_range: settings.relative_half_range,
        radius_ratios: r.clone(),
        mean_shrink_factor,
        mean_coordination,
        calibrations,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// Mean nu_macro and mean E_macro / E_mu over specimens, per sweep point, for nu index q.
fn mean_curves(group: &[&SpecimenSweep], q: usize, points: usize) -> (Vec<f64>, Vec<f64>) {
    let count = group.len() as f64;
    let nu = (0..points)
        .map(|i| group.iter().map(|s| s.results[q][i].poisson_ratio).sum::<f64>() / count)
        .collect();
    let e = (0..points)
        .map(|i| {
            group.iter().map(|s| s.results[q][i].young_modulus / SPECIMEN_BEAM_MODULUS).sum::<f64>() / count
        })
        .collect();
    (nu, e)
}

fn run_specimen(settings: &CalibrationSettings, n: usize, k: usize, total: usize) -> Result<SpecimenSweep> {
    let start = std::time::Instant::now();
    let seed = specimen_seed(settings.seed, n, k);
    let specimen = build_specimen(&SpecimenSettings {
        volume_fraction: settings.volume_fraction,
        mean_diameter: SPECIMEN_MEAN_DIAMETER,
        half_range: settings.relative_half_range * SPECIMEN_MEAN_DIAMETER,
        elements: n,
        aspect_ratio: settings.aspect_ratio,
        seed,
        ..SpecimenSettings::default()
    })?;
    let built = start.elapsed().as_secs_f64();
    // One factorisation per specimen, at the geometric middle of the sweep and the mean nu;
    // every sweep point is then a preconditioned conjugate-gradient solve.
    let r = &settings.radius_ratios;
    let reference_r = (r[0] * r[r.len() - 1]).sqrt();
    let reference_nu = settings.poisson_ratios.iter().sum::<f64>() / settings.poisson_ratios.len() as f64;
    let material = |nu: f64| BeamMaterial { young_modulus: SPECIMEN_BEAM_MODULUS, poisson_ratio: nu };
    let rig = TensileRig::new(&specimen, reference_r, material(reference_nu))?;
    let results = settings
        .poisson_ratios
        .iter()
        .map(|&nu| r.iter().map(|&r_mu| rig.test(r_mu, material(nu))).collect())
        .collect::<Result<Vec<Vec<_>>>>()?;
    if let Some(progress) = settings.progress {
        progress(&format!(
            "V_g {}: specimen {} of {} elements (seed {seed}; {total} in the run) sintered in \
             {built:.1} s, tested in {:.1} s",
            settings.volume_fraction,
            k + 1,
            n,
            start.elapsed().as_secs_f64() - built
        ));
    }
    Ok(SpecimenSweep {
        n_elements: n,
        shrink_factor: specimen.shrink_factor,
        coordination: 2.0 * specimen.bonds.len() as f64 / specimen.positions.len().max(1) as f64,
        results,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small_run() -> CalibrationSettings<'static> {
        CalibrationSettings {
            sizes: vec![500],
            table_sizes: vec![500],
            specimens_per_size: 2,
            poisson_ratios: vec![0.2, 0.25],
            ..CalibrationSettings::default()
        }
    }

    fn run_with_threads(threads: usize) -> CalibrationReport {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("thread pool");
        let mut report = pool.install(|| calibrate(&small_run())).expect("calibration runs");
        report.seconds = 0.0;
        report
    }

    #[test]
    fn calibration_is_bit_identical_for_any_thread_count() {
        assert_eq!(run_with_threads(1), run_with_threads(2));
    }

    #[test]
    fn calibrated_row_is_consistent_with_the_specimens_it_was_fitted_on() {
        // A consistency check of the fit's bookkeeping, not a validation: it re-reads the
        // specimens the row was fitted on. The row's r_mu is where their mean curve crosses
        // nu_s, so each specimen's own interpolated nu there must average to nu_s, and the
        // row's E_mu / E_s must undo the specimens' mean modulus ratio.
        let report = run_with_threads(2);
        for c in &report.calibrations {
            let size = &c.sizes[0];
            assert!((size.poisson_ratio_mean - c.poisson_ratio).abs() < 1e-3, "{size:?}");
            assert!((c.row.modulus_ratio * size.modulus_ratio_mean - 1.0).abs() < 0.01, "{:?}", c.row);
        }
    }
}
