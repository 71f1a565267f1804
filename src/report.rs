//! The validation table (MODEL.md section 9): the model's result for every case of
//! `data/validation_cases.csv`, beside the experiments, the paper's DEM model and the
//! analytic baselines. Unit conversions to the paper's units happen here, for printing.

use serde::{Deserialize, Serialize};

use crate::baselines::{contact_modulus, rowe_qi_contact_length};
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::error::Result;

use crate::model::{ContactModel, ContactOutputs};
use crate::parameters::{Loads, ModelParameters};
use crate::validation::{self, BondFractureReading, ValidationCase};
use crate::wheel::properties::WheelProperties;

/// One row of the validation table, in the paper's units (the JSON of `grindcontact validate`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseRow {
    /// Case name.
    pub case: String,
    /// Model l_c, ensemble mean [mm].
    pub l_c_mm: f64,
    /// Standard deviation of l_c over the wheels [mm].
    pub l_c_std_mm: f64,
    /// Standard error of the mean l_c, std / sqrt(converged wheels) [mm].
    pub l_c_sem_mm: f64,
    /// Wheels of the ensemble.
    pub wheels: u32,
    /// Wheels that did not converge (left out of the means).
    pub unconverged_wheels: u32,
    /// l_g [mm].
    pub l_g_mm: f64,
    /// a_e [um].
    pub a_e_um: f64,
    /// delta_MAX [um].
    pub delta_max_um: f64,
    /// N_c, ensemble mean.
    pub n_contacts: f64,
    /// G_dyn [1/mm^2].
    pub g_dyn_per_mm2: f64,
    /// d_b in use [um].
    pub d_b_um: f64,
    /// The static density that Eq. 3 with Eq. 4's G_o leaves for that d_b,
    /// G_o (d_g - d_b) / d_g [1/mm^2].
    pub g_eq3_per_mm2: f64,
    /// Largest grit deflection [um].
    pub deflection_max_um: f64,
    /// Mean grit force [N].
    pub f_grit_mean_n: f64,
    /// Largest grit force [N].
    pub f_grit_max_n: f64,
    /// Apparent pressure F_n' / l_c [MPa].
    pub p_apparent_mpa: f64,
    /// Contact stiffness [N/(mm um)].
    pub contact_stiffness_n_per_mm_um: f64,
    /// Relative force residual.
    pub residual: f64,
    /// Whether every wheel converged.
    pub converged: bool,
    /// Rowe-Qi l_c with the default R_r [mm].
    pub rowe_qi_l_c_mm: f64,
    /// Measured l_c [mm], where known.
    pub exp_l_c_mm: Option<f64>,
    /// Model error against the measurement [%].
    pub error_percent: Option<f64>,
    /// Measured G_dyn [1/mm^2], where known.
    pub exp_g_dyn_per_mm2: Option<f64>,
    /// The paper's DEM l_c [mm], where given.
    pub paper_dem_l_c_mm: Option<f64>,
    /// The paper's DEM delta_MAX [um].
    pub paper_dem_delta_max_um: Option<f64>,
    /// The paper's DEM N_c.
    pub paper_dem_n_contacts: Option<f64>,
    /// The paper's DEM G_dyn [1/mm^2].
    pub paper_dem_g_dyn_per_mm2: Option<f64>,
}

/// The row of `case` for the model outputs `outputs`.
pub fn case_row(
    case: &ValidationCase,
    parameters: &ModelParameters,
    outputs: &ContactOutputs,
) -> Result<CaseRow> {
    let parameters = &parameters.resolved()?;
    let properties = WheelProperties::from_parameters(&parameters.wheel)?;
    let e_star = contact_modulus(properties.young_modulus, properties.poisson_ratio, &parameters.baseline);
    let rowe_qi = rowe_qi_contact_length(
        outputs.geometric_contact_length,
        case.normal_force,
        parameters.geometry.wheel_diameter,
        e_star,
        parameters.baseline.roughness_factor,
    );
    let exp = case.experiment;
    let dem = case.paper_dem;
    // Resolved parameters always name their d_b.
    let d_b = parameters.dressing.bond_fracture_depth.unwrap_or(0.0);
    let g_eq3 = crate::dressing::retained_grain_density(
        properties.volume_fraction,
        properties.mean_grain_diameter,
        d_b,
    );
    Ok(CaseRow {
        case: case.name.clone(),
        l_c_mm: outputs.contact_length * 1e3,
        l_c_std_mm: outputs.contact_length_std * 1e3,
        l_c_sem_mm: outputs.contact_length_std * 1e3
            / f64::from(crate::ensemble::wheels_of_the_means(outputs, parameters.ensemble.wheels)).sqrt(),
        wheels: parameters.ensemble.wheels,
        unconverged_wheels: outputs.unconverged_wheels,
        l_g_mm: outputs.geometric_contact_length * 1e3,
        a_e_um: outputs.effective_depth * 1e6,
        delta_max_um: outputs.peak_penetration * 1e6,
        n_contacts: outputs.contacts_mean,
        g_dyn_per_mm2: outputs.grain_density * 1e-6,
        d_b_um: d_b * 1e6,
        g_eq3_per_mm2: g_eq3 * 1e-6,
        deflection_max_um: outputs.deflection_max * 1e6,
        f_grit_mean_n: outputs.force_mean,
        f_grit_max_n: outputs.force_max,
        p_apparent_mpa: outputs.apparent_pressure * 1e-6,
        contact_stiffness_n_per_mm_um: outputs.contact_stiffness * 1e-9,
        residual: outputs.residual,
        converged: outputs.converged,
        rowe_qi_l_c_mm: rowe_qi * 1e3,
        exp_l_c_mm: exp.contact_length.map(|l| l * 1e3),
        error_percent: exp.contact_length.map(|l| 100.0 * (outputs.contact_length / l - 1.0)),
        exp_g_dyn_per_mm2: exp.grain_density.map(|g| g * 1e-6),
        paper_dem_l_c_mm: dem.map(|d| d.contact_length * 1e3),
        paper_dem_delta_max_um: dem.map(|d| d.peak_penetration * 1e6),
        paper_dem_n_contacts: dem.map(|d| d.contacts),
        paper_dem_g_dyn_per_mm2: dem.map(|d| d.grain_density * 1e-6),
    })
}

/// The cases of one wheel and dressing: they share one built model.
pub fn case_groups(cases: &[ValidationCase]) -> Vec<Vec<ValidationCase>> {
    let mut groups: Vec<Vec<ValidationCase>> = Vec::new();
    for case in cases {
        match groups.iter_mut().find(|g| g[0].wheel == case.wheel && g[0].dressing == case.dressing) {
            Some(group) => group.push(case.clone()),
            None => groups.push(vec![case.clone()]),
        }
    }
    groups
}

/// Parameters and loads of a case with an ensemble of `wheels` (0 keeps the default).
pub fn case_inputs(case: &ValidationCase, wheels: u32) -> Result<(ModelParameters, Loads)> {
    case_inputs_with(case, wheels, BondFractureReading::ADOPTED)
}

/// [`case_inputs`] with d_b under `reading`.
pub fn case_inputs_with(
    case: &ValidationCase,
    wheels: u32,
    reading: BondFractureReading,
) -> Result<(ModelParameters, Loads)> {
    let (mut parameters, loads) = validation::parameters_for_case_with(case, reading)?;
    if wheels > 0 {
        parameters.ensemble.wheels = wheels;
    }
    Ok((parameters, loads))
}

/// Runs every case through the library (see [`run_cases`]).
pub fn run_validation(wheels: u32, progress: &(dyn Fn(usize, usize, &str) + Sync)) -> Result<Vec<CaseRow>> {
    run_cases(&validation::validation_cases()?, wheels, progress)
}

/// Runs `cases` as [`run_validation`] does, through the library's ensemble: per
/// designation, the wheels are packed once ([`ContactModel::pack`]) and each dressing's
/// ensemble is built from those packings ([`ContactModel::from_packings`]), so a wheel is the
/// same as [`ContactModel::build`] makes it and the rows do not depend on the thread count.
/// `progress` is told (steps done, steps, the step) as each packing and each wheel is ready,
/// from the threads that make them.
pub fn run_cases(
    cases: &[ValidationCase],
    wheels: u32,
    progress: &(dyn Fn(usize, usize, &str) + Sync),
) -> Result<Vec<CaseRow>> {
    run_cases_with_cache(cases, wheels, "", BondFractureReading::ADOPTED, progress)
}

/// [`run_cases`] with the cache setting `cache` (`ModelParameters.packing.cache`: empty for
/// the default location, `"off"`, or a directory) instead of the cases' default, and d_b
/// under `reading`.
pub fn run_cases_with_cache(
    cases: &[ValidationCase],
    wheels: u32,
    cache: &str,
    reading: BondFractureReading,
    progress: &(dyn Fn(usize, usize, &str) + Sync),
) -> Result<Vec<CaseRow>> {
    let case_inputs = |case: &ValidationCase, wheels: u32| {
        case_inputs_with(case, wheels, reading).map(|(mut parameters, loads)| {
            parameters.packing.cache = cache.to_string();
            (parameters, loads)
        })
    };
    // Cases by designation, then by dressing within it.
    let mut designations: Vec<Vec<Vec<ValidationCase>>> = Vec::new();
    for group in case_groups(cases) {
        match designations.iter_mut().find(|d| d[0][0].wheel == group[0].wheel) {
            Some(d) => d.push(group),
            None => designations.push(vec![group]),
        }
    }
    let mut steps = 0;
    for groups in &designations {
        let (parameters, _) = case_inputs(&groups[0][0], wheels)?;
        steps += parameters.ensemble.wheels as usize * (1 + groups.len());
    }
    let done = AtomicUsize::new(0);
    let tell = |what: String| progress(done.fetch_add(1, Ordering::Relaxed) + 1, steps, &what);
    let mut rows = Vec::new();
    for groups in &designations {
        let (first, _) = case_inputs(&groups[0][0], wheels)?;
        let name = &groups[0][0].wheel;
        let packings = ContactModel::pack(&first, &|seed| tell(format!("{name} seed {seed} packed")))?;
        for group in groups {
            let (parameters, _) = case_inputs(&group[0], wheels)?;
            let mut model = ContactModel::from_packings(&parameters, &packings, &|w| {
                tell(format!("{name} {} seed {} built", group[0].dressing, w.seed))
            })?;
            for case in group {
                let (_, loads) = case_inputs(case, wheels)?;
                rows.push(case_row(case, &parameters, &model.solve(&loads)?)?);
            }
        }
    }
    // Rows in the order of `cases`.
    rows.sort_by_key(|r| cases.iter().position(|c| c.name == r.case));
    Ok(rows)
}

/// Mean |error| of the model's l_c [%] over the rows of one wheel that have an experiment,
/// and its standard error from the cases' standard errors (independent wheels per case):
/// sqrt(sum (100 sem_i / exp_i)^2) / n.
pub fn mean_error_uncertainty(rows: &[CaseRow], wheel: &str) -> Option<(f64, f64)> {
    let terms: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.case.starts_with(wheel))
        .filter_map(|r| {
            Some((100.0 * (r.l_c_mm / r.exp_l_c_mm? - 1.0).abs(), 100.0 * r.l_c_sem_mm / r.exp_l_c_mm?))
        })
        .collect();
    if terms.is_empty() {
        return None;
    }
    let n = terms.len() as f64;
    Some((
        terms.iter().map(|t| t.0).sum::<f64>() / n,
        terms.iter().map(|t| t.1 * t.1).sum::<f64>().sqrt() / n,
    ))
}

/// Mean and worst |error| [%] of the rows of one wheel that have an experiment.
pub fn wheel_errors(
    rows: &[CaseRow],
    wheel: &str,
    pick: impl Fn(&CaseRow) -> Option<f64>,
) -> Option<(f64, f64)> {
    let errors: Vec<f64> = rows
        .iter()
        .filter(|r| r.case.starts_with(wheel))
        .filter_map(|r| Some((pick(r)?, r.exp_l_c_mm?)))
        .map(|(model, exp)| 100.0 * (model / exp - 1.0).abs())
        .collect();
    if errors.is_empty() {
        return None;
    }
    Some((errors.iter().sum::<f64>() / errors.len() as f64, errors.iter().cloned().fold(0.0, f64::max)))
}

/// The model's G_dyn against the measured one over the rows of one wheel that have it: mean
/// and worst |error| [%], and how many of how many rows are within 10%.
pub fn grain_density_errors(rows: &[CaseRow], wheel: &str) -> Option<(f64, f64, usize, usize)> {
    let errors: Vec<f64> = rows
        .iter()
        .filter(|r| r.case.starts_with(wheel))
        .filter_map(|r| Some(100.0 * (r.g_dyn_per_mm2 / r.exp_g_dyn_per_mm2? - 1.0).abs()))
        .collect();
    if errors.is_empty() {
        return None;
    }
    let within = errors.iter().filter(|e| **e <= 10.0).count();
    Some((
        errors.iter().sum::<f64>() / errors.len() as f64,
        errors.iter().cloned().fold(0.0, f64::max),
        within,
        errors.len(),
    ))
}

fn opt(value: Option<f64>, precision: usize) -> String {
    value.map(|v| format!("{v:.precision$}")).unwrap_or_else(|| "-".into())
}

/// The validation table as text.
pub fn format_table(rows: &[CaseRow]) -> String {
    let mut out = String::new();
    out.push_str(&format!(
        "{:<12} {:>6} {:>13} {:>5} {:>7} {:>6} {:>6} {:>7} {:>6} {:>7} {:>6} {:>6} {:>7} {:>7} {:>6} {:>6} {:>6} {:>5} {:>7} {:>5}\n",
        "case", "exp", "model l_c", "std", "err%", "paper", "l_g", "err%", "RoweQi", "err%", "dMAX", "paper", "N_c", "paper", "G_dyn", "exp", "Eq.3", "d_b", "defl", "wheel"
    ));
    out.push_str(&format!(
        "{:<12} {:>6} {:>13} {:>5} {:>7} {:>6} {:>6} {:>7} {:>6} {:>7} {:>6} {:>6} {:>7} {:>7} {:>6} {:>6} {:>6} {:>5} {:>7} {:>5}\n",
        "", "mm", "mean ± s.e.", "mm", "", "mm", "mm", "", "mm", "", "um", "um", "", "", "1/mm2", "1/mm2", "1/mm2", "um", "um", "s"
    ));
    for r in rows {
        let err = |model: f64| r.exp_l_c_mm.map(|e| 100.0 * (model / e - 1.0));
        out.push_str(&format!(
            "{:<12} {:>6} {:>6.2} ± {:<4.2} {:>5.2} {:>7} {:>6} {:>6.2} {:>7} {:>6.2} {:>7} {:>6.2} {:>6} {:>7.1} {:>7} {:>6.2} {:>6} {:>6.2} {:>5.0} {:>7.3} {:>5}\n",
            r.case,
            opt(r.exp_l_c_mm, 2),
            r.l_c_mm,
            r.l_c_sem_mm,
            r.l_c_std_mm,
            opt(r.error_percent, 1),
            opt(r.paper_dem_l_c_mm, 2),
            r.l_g_mm,
            opt(err(r.l_g_mm), 1),
            r.rowe_qi_l_c_mm,
            opt(err(r.rowe_qi_l_c_mm), 1),
            r.delta_max_um,
            opt(r.paper_dem_delta_max_um, 2),
            r.n_contacts,
            opt(r.paper_dem_n_contacts, 1),
            r.g_dyn_per_mm2,
            opt(r.exp_g_dyn_per_mm2, 2),
            r.g_eq3_per_mm2,
            r.d_b_um,
            r.deflection_max_um,
            if r.unconverged_wheels == 0 {
                r.wheels.to_string()
            } else {
                format!("{}-{}", r.wheels, r.unconverged_wheels)
            },
        ));
    }
    let mut wheels: Vec<String> = Vec::new();
    for r in rows {
        let w = r.case.split('-').next().unwrap_or("").to_string();
        if !wheels.contains(&w) {
            wheels.push(w);
        }
    }
    for w in wheels {
        let line = |name: &str, pick: &dyn Fn(&CaseRow) -> Option<f64>| match wheel_errors(rows, &w, pick) {
            Some((mean, worst)) => format!("  {name:<10} mean |error| {mean:5.1}%   worst {worst:5.1}%\n"),
            None => format!("  {name:<10} no experiments in this repository (predicted)\n"),
        };
        out.push_str(&format!("{w}:\n"));
        out.push_str(&line("DEM model", &|r| Some(r.l_c_mm)));
        if let Some((mean, se)) = mean_error_uncertainty(rows, &w) {
            out.push_str(&format!(
                "  {:<10} mean |error| {mean:5.1}% ± {se:.1}% (standard error from the wheels)\n",
                ""
            ));
        }
        if let Some((mean, worst, within, n)) = grain_density_errors(rows, &w) {
            out.push_str(&format!(
                "  {:<10} G_dyn against the measured: mean |error| {mean:5.1}%   worst {worst:5.1}%   within 10% in {within} of {n}\n",
                ""
            ));
        }
        if rows.iter().any(|r| r.case.starts_with(&w) && r.exp_l_c_mm.is_some()) {
            out.push_str(&line("paper DEM", &|r| r.paper_dem_l_c_mm));
            out.push_str(&line("l_g", &|r| Some(r.l_g_mm)));
            out.push_str(&line("Rowe-Qi", &|r| Some(r.rowe_qi_l_c_mm)));
        }
    }
    out
}
