//! The per-wheel defaults a designation and a dressing imply (docs/MODEL.md section 5, "A
//! user's own wheel"): rho_s, d_b and L from the paper's wheels and cases.

use serde::{Deserialize, Serialize};

use super::bond_fracture::{bond_fracture_depth_for_case, BondFractureReading};
use super::grit_spacing_for_case;
use super::records::{validation_cases, wheel_records, ValidationCase};
use crate::error::{Error, Result};
use crate::wheel::{Designation, WheelProperties};

/// The meshes the per-wheel defaults' rule covers ([`designation_defaults`]): the range the
/// model claims, mesh 36 to 120 (paper wheels: 46 and 60).
pub const DEFAULTS_MESH_RANGE: (u32, u32) = (36, 120);

/// The per-wheel parameters that a designation and a dressing imply when the user gives
/// none of them (docs/MODEL.md section 5, "A user's own wheel").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignationDefaults {
    /// Cutting-edge radius rho_s [m]: Table 1's for its wheels; for the others, the power law
    /// in d_g through the two paper wheels (log-log interpolation, extrapolated beyond them).
    pub sharpness_radius: f64,
    /// d_b [m]: for a paper wheel dressed as one of its validation cases, that case's d_b
    /// under the adopted reading ([`BondFractureReading::ADOPTED`]); otherwise d_g times the
    /// ratio d_b / d_g of the paper's cases, averaged over the wheels at each overlap u_d and
    /// interpolated linearly in ln u_d (held constant beyond the paper's 1 and 4).
    pub bond_fracture_depth: f64,
    /// L [m] of Eq. 18: for a paper wheel dressed as one of its cases, that case's
    /// ([`grit_spacing_for_case`]); otherwise d_g times L / d_g of the paper's cases,
    /// averaged and interpolated in ln u_d as d_b is.
    pub grit_spacing: f64,
    /// The validation case whose wheel and dressing these are, when there is one.
    pub case: Option<String>,
}

/// The validation case (the first of its two depths) dressed as `dressing` on `designation`,
/// if any: the same a_d, f_d and u_d (to 1e-9 relative).
fn case_of_dressing(
    designation: &str,
    dressing: &crate::parameters::DressingParameters,
) -> Result<Option<ValidationCase>> {
    let u_d = dressing.overlap.unwrap_or(dressing.width / dressing.feed);
    let same = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs();
    Ok(validation_cases()?.into_iter().find(|c| {
        c.wheel == designation
            && same(dressing.depth, c.dressing_depth)
            && same(dressing.feed, c.dressing_feed)
            && same(u_d, c.dressing_overlap)
    }))
}

/// Piecewise-linear interpolation of `points` (x ascending) at x, held constant beyond the ends.
fn interpolate(points: &[(f64, f64)], x: f64) -> f64 {
    let (first, last) = (points[0], points[points.len() - 1]);
    if x <= first.0 {
        return first.1;
    }
    if x >= last.0 {
        return last.1;
    }
    let k = points.windows(2).position(|w| x <= w[1].0).unwrap_or(0);
    let ((x0, y0), (x1, y1)) = (points[k], points[k + 1]);
    y0 + (y1 - y0) * (x - x0) / (x1 - x0)
}

/// The per-wheel defaults of `wheel`'s designation dressed as `dressing` (see
/// [`DesignationDefaults`]). A designation outside [`DEFAULTS_MESH_RANGE`] is refused naming
/// it: no rule covers it (give d_b or a measured G_dyn, rho_s and L instead).
pub fn designation_defaults(
    wheel: &crate::parameters::WheelParameters,
    dressing: &crate::parameters::DressingParameters,
) -> Result<DesignationDefaults> {
    let designation = Designation::parse(&wheel.designation)?;
    let properties = WheelProperties::from_parameters(wheel)?;
    let d_g = properties.mean_grain_diameter;
    // The canonical spelling, as the records and cases write it.
    let name = designation.to_string();
    let records = wheel_records()?;
    let record = records.iter().find(|r| r.designation == name);
    let (lo, hi) = DEFAULTS_MESH_RANGE;
    if record.is_none() && !(lo..=hi).contains(&designation.mesh) {
        return Err(Error::Designation {
            designation: wheel.designation.clone(),
            field: "mesh",
            value: designation.mesh.to_string(),
            allowed: format!(
                "{lo}..={hi} for the per-wheel defaults (docs/MODEL.md section 5): give \
                 dressing.bond_fracture_depth or dressing.measured_grain_density, \
                 contact.sharpness_radius and process.grit_spacing for another mesh"
            ),
        });
    }
    let sharpness_radius = match record {
        Some(r) => r.sharpness_radius_mean,
        None => {
            // d_g by Eq. 6 for every wheel, as the model uses it.
            let mut by_size: Vec<(f64, f64)> = records
                .iter()
                .map(|r| {
                    let mesh = Designation::parse(&r.designation)?.mesh;
                    Ok((
                        crate::wheel::properties::mean_grain_diameter(mesh).ln(),
                        r.sharpness_radius_mean.ln(),
                    ))
                })
                .collect::<Result<_>>()?;
            by_size.sort_by(|a, b| a.0.total_cmp(&b.0));
            let ((x0, y0), (x1, y1)) = (by_size[0], by_size[by_size.len() - 1]);
            (y0 + (y1 - y0) * (d_g.ln() - x0) / (x1 - x0)).exp()
        }
    };
    let case = case_of_dressing(&name, dressing)?;
    let (bond_fracture_depth, grit_spacing) = match &case {
        Some(c) => {
            (bond_fracture_depth_for_case(c, BondFractureReading::ADOPTED)?, grit_spacing_for_case(c)?)
        }
        None => {
            // d_b / d_g and L / d_g of the paper's cases per u_d: a paper wheel's own (so that
            // a dressing near one of its cases gives values near that case's), any other
            // wheel's averaged over the two paper wheels.
            let own_cases = record.is_some();
            let mut ratios: Vec<(f64, f64, f64, usize)> = Vec::new();
            for c in
                validation_cases()?.iter().filter(|c| c.set_depth < 15e-6 && (!own_cases || c.wheel == name))
            {
                let own = WheelProperties::from_parameters(&crate::parameters::WheelParameters {
                    designation: c.wheel.clone(),
                    ..Default::default()
                })?
                .mean_grain_diameter;
                let d_b = bond_fracture_depth_for_case(c, BondFractureReading::ADOPTED)? / own;
                let l = grit_spacing_for_case(c)? / own;
                let x = c.dressing_overlap.ln();
                match ratios.iter_mut().find(|r| (r.0 - x).abs() < 1e-12) {
                    Some(r) => *r = (r.0, r.1 + d_b, r.2 + l, r.3 + 1),
                    None => ratios.push((x, d_b, l, 1)),
                }
            }
            ratios.sort_by(|a, b| a.0.total_cmp(&b.0));
            let x = dressing.overlap.unwrap_or(dressing.width / dressing.feed).ln();
            let d_b: Vec<(f64, f64)> = ratios.iter().map(|r| (r.0, r.1 / r.3 as f64)).collect();
            let l: Vec<(f64, f64)> = ratios.iter().map(|r| (r.0, r.2 / r.3 as f64)).collect();
            (d_g * interpolate(&d_b, x), d_g * interpolate(&l, x))
        }
    };
    Ok(DesignationDefaults {
        sharpness_radius,
        bond_fracture_depth,
        grit_spacing,
        case: case.map(|c| c.name),
    })
}
