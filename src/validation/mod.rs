//! The paper's validation cases (Tables 1 and 3) and wheels, read from the CSV files shipped
//! in `data/` (embedded at compile time), in SI units, and the model parameters of each case.
//!
//! Empty cells read as `None`. Every unit conversion goes through [`crate::units`]. The
//! records and their reading are in `records.rs` (on the CSV reader of `csv.rs`), d_b and its
//! readings in `bond_fracture.rs`, the per-wheel defaults of any designation in
//! `defaults.rs`; the parameters of a case here.

mod bond_fracture;
mod csv;
mod records;

pub use bond_fracture::{bond_fracture_depth_for_case, mean_measured_grain_density, BondFractureReading};
pub use records::{
    case, process_quantities, process_values, validation_cases, wheel_record, Experiment, PaperDem,
    ProcessQuantity, ValidationCase, WheelRecord,
};
pub(crate) use records::{cases, wheel_records};

use crate::error::{Error, Result};
use crate::parameters::{Loads, ModelParameters};

/// The mean grit spacing L [m] that makes Eq. 18, h_cu,MAX = 2 L (v_w/v_s) sqrt(a_e/d_s),
/// give Table 1's h_cu,MAX for the cases of the same wheel and dressing (mean over them, a_e
/// from Eq. 24 with the default k_m); where the table gives none (A46I8V coarse), the mean
/// over the wheel's other cases. L is a property of the dressed wheel, h_cu,MAX one of the
/// load: so one model serves both depths of cut of a wheel and dressing.
pub(crate) fn grit_spacing_for_case(case: &ValidationCase) -> Result<f64> {
    let process = crate::parameters::ProcessParameters::default();
    let wheel = wheel_record(&case.wheel)?;
    let spacing = |c: &ValidationCase| {
        c.max_uncut_chip_thickness.map(|h| {
            let a_e = crate::process::effective_depth(c.set_depth, c.normal_force, process.machine_stiffness);
            h / (2.0 * process.work_speed / process.cutting_speed * (a_e / wheel.model_diameter).sqrt())
        })
    };
    let cases = validation_cases()?;
    let mean = |pick: &dyn Fn(&ValidationCase) -> bool| {
        let values: Vec<f64> = cases.iter().filter(|c| pick(c)).filter_map(spacing).collect();
        (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
    };
    mean(&|c| c.wheel == case.wheel && c.dressing == case.dressing)
        .or_else(|| mean(&|c| c.wheel == case.wheel))
        .ok_or_else(|| Error::Data {
            name: "validation_cases.csv",
            message: format!("no h_cu,MAX for wheel {} to derive the grit spacing L from", case.wheel),
        })
}

/// The model parameters and loads of a validation case: [`ModelParameters::default`] with the
/// case's wheel (designation, density, nu_s, slice d_s x h_s, sharpness radius rho_s),
/// dressing (a_d, f_d, u_d, d_b from [`bond_fracture_depth_for_case`] under the adopted
/// reading) and h_cu,MAX (`None` where the table gives none, so that the model computes
/// Eq. 18 from the grit spacing L); loads F_n', F_t' = mu F_n' and a.
pub fn parameters_for_case(case: &ValidationCase) -> Result<(ModelParameters, Loads)> {
    parameters_for_case_with(case, BondFractureReading::ADOPTED)
}

/// [`parameters_for_case`] with d_b under `reading`.
pub fn parameters_for_case_with(
    case: &ValidationCase,
    reading: BondFractureReading,
) -> Result<(ModelParameters, Loads)> {
    let wheel = wheel_record(&case.wheel)?;
    let mut p = ModelParameters::default();
    p.wheel.designation = case.wheel.clone();
    p.wheel.density = Some(wheel.density);
    p.wheel.poisson_ratio = wheel.poisson_ratio;
    p.geometry.wheel_diameter = wheel.model_diameter;
    // The slice width is the model's 8.0 d_g, not Table 1's b_s (`model_width`, kept in
    // data/wheels.csv for reference): docs/MODEL.md section 2.
    p.geometry.slice_width = None;
    p.geometry.slice_height = wheel.model_height;
    p.contact.sharpness_radius = Some(wheel.sharpness_radius_mean);
    p.dressing.depth = case.dressing_depth;
    p.dressing.feed = case.dressing_feed;
    p.dressing.overlap = Some(case.dressing_overlap);
    p.dressing.bond_fracture_depth = Some(bond_fracture_depth_for_case(case, reading)?);
    p.dressing.measured_grain_density = None;
    // h_cu,MAX follows the load through Eq. 18; the grit spacing L that reproduces Table 1's
    // values for this wheel and dressing is what the case carries.
    p.process.max_uncut_chip_thickness = None;
    p.process.grit_spacing = Some(grit_spacing_for_case(case)?);
    // A case is judged on the paper's l_c: exact solves at its loads, not the response map
    // (docs/MODEL.md section 10 compares the two there).
    p.response.mode = crate::parameters::ResponseMode::Exact;
    let loads = Loads {
        normal_force: case.normal_force,
        tangential_force: case.force_ratio * case.normal_force,
        set_depth: case.set_depth,
    };
    Ok((p, loads))
}

#[cfg(test)]
mod tests;
