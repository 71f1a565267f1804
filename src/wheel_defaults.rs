//! The per-wheel parameters a designation and a dressing imply when the user gives none of
//! them (docs/MODEL.md section 5, "A user's own wheel"): rho_s, d_b and L, from the paper's
//! wheels and validation cases (`validation`) for a paper wheel dressed as one of its cases,
//! and by the rule through them for any other wheel of [`DEFAULTS_MESH_RANGE`].
//! `ModelParameters::resolved` fills what the user left `None` from here.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::validation::{
    bond_fracture_depth_for_case, cases, grit_spacing_for_case, wheel_records, BondFractureReading,
    ValidationCase,
};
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
    /// ([`validation::grit_spacing_for_case`](crate::validation)); otherwise d_g times L / d_g of the paper's cases,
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
    Ok(cases()?
        .iter()
        .find(|c| {
            c.wheel == designation
                && same(dressing.depth, c.dressing_depth)
                && same(dressing.feed, c.dressing_feed)
                && same(u_d, c.dressing_overlap)
        })
        .cloned())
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
            for c in cases()?.iter().filter(|c| c.set_depth < 15e-6 && (!own_cases || c.wheel == name)) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parameters::{DressingParameters, ModelParameters};
    use crate::validation::{case, parameters_for_case, validation_cases, wheel_record};

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    fn defaults_of(designation: &str, feed: f64) -> DesignationDefaults {
        let wheel =
            crate::parameters::WheelParameters { designation: designation.into(), ..Default::default() };
        let dressing = DressingParameters { feed, ..Default::default() };
        designation_defaults(&wheel, &dressing).unwrap()
    }

    #[test]
    fn a_paper_wheel_dressed_as_a_case_takes_that_cases_per_wheel_values() {
        for c in validation_cases().unwrap() {
            let d = defaults_of(&c.wheel, c.dressing_feed);
            assert_eq!(d.case.as_deref().map(|n| &n[..8]), Some(&c.name[..8]), "{}", c.name);
            assert_eq!(
                d.bond_fracture_depth,
                bond_fracture_depth_for_case(&c, BondFractureReading::ADOPTED).unwrap()
            );
            assert_eq!(d.grit_spacing, grit_spacing_for_case(&c).unwrap());
            assert_eq!(d.sharpness_radius, wheel_record(&c.wheel).unwrap().sharpness_radius_mean);
        }
        // Setting only the designation: A60K7V gets its own medium d_b, rho_s and density,
        // not A46I8V's (the defaults' dressing is medium).
        let mut p = ModelParameters::default();
        p.wheel.designation = "A60K7V".into();
        let r = p.resolved().unwrap();
        let (m, _) = parameters_for_case(&case("A60K7V-M-10").unwrap()).unwrap();
        assert_eq!(r.dressing.bond_fracture_depth, m.dressing.bond_fracture_depth);
        assert_eq!((r.contact.sharpness_radius, r.wheel.density), (Some(27e-6), Some(2096.0)));
        assert_eq!(r.process.grit_spacing, m.process.grit_spacing);
    }

    #[test]
    fn a_paper_wheels_defaults_are_continuous_around_its_cases_and_ignore_the_spelling() {
        let exact = defaults_of("A46I8V", 0.4e-3);
        let near = defaults_of("A46I8V", 0.4001e-3);
        assert_eq!(near.case, None);
        assert!(rel(near.bond_fracture_depth, exact.bond_fracture_depth) < 1e-3, "{near:?} vs {exact:?}");
        assert!(rel(near.grit_spacing, exact.grit_spacing) < 1e-3, "{near:?} vs {exact:?}");
        assert_eq!(defaults_of(" a46i8v ", 0.4e-3), exact);
        let mut p = ModelParameters::default();
        p.wheel.designation = "a46i8v".into();
        assert_eq!(p.resolved().unwrap(), ModelParameters::default().resolved().unwrap());
        // A measured G_dyn is written out as its d_b (Eq. 3).
        p.dressing.measured_grain_density = Some(2.5e6);
        let r = p.resolved().unwrap();
        let d_g = 15.2e-3 / 46.0;
        let g_o = 6.0 * 0.48 / (std::f64::consts::PI * d_g * d_g);
        assert!(rel(r.dressing.bond_fracture_depth.unwrap(), d_g * (1.0 - 2.5e6 / g_o)) < 1e-12);
    }

    #[test]
    fn another_designation_follows_the_rule_and_one_no_rule_covers_is_refused() {
        // A80K7V (d_g = 0.19 mm), medium: d_b = d_g times the paper wheels' mean d_b / d_g at
        // u_d = 2, below d_g.
        let d = defaults_of("A80K7V", 0.4e-3);
        assert_eq!(d.case, None);
        let d_g = 15.2e-3 / 80.0;
        let ratio = |name: &str| {
            let c = case(name).unwrap();
            let own = 15.2e-3 / f64::from(Designation::parse(&c.wheel).unwrap().mesh);
            bond_fracture_depth_for_case(&c, BondFractureReading::ADOPTED).unwrap() / own
        };
        let expected = d_g * (ratio("A46I8V-M-10") + ratio("A60K7V-M-10")) / 2.0;
        assert!(rel(d.bond_fracture_depth, expected) < 1e-12, "{} vs {expected}", d.bond_fracture_depth);
        assert!(d.bond_fracture_depth < d_g);
        // rho_s: the power law through (0.330 mm, 29 um) and (0.2533 mm, 27 um).
        let k = (29.0f64 / 27.0).ln() / ((15.2 / 46.0) / (15.2f64 / 60.0)).ln();
        let rho = 27e-6 * (d_g / (15.2e-3 / 60.0)).powf(k);
        assert!(rel(d.sharpness_radius, rho) < 1e-12, "{} vs {rho}", d.sharpness_radius);
        // Between the paper's overlaps, the ratio is interpolated in ln u_d; beyond, held.
        let (c, m, f) =
            (defaults_of("A70J6V", 0.8e-3), defaults_of("A70J6V", 0.4e-3), defaults_of("A70J6V", 0.2e-3));
        let mid = defaults_of("A70J6V", 0.4e-3 / 2f64.sqrt());
        assert!(rel(mid.bond_fracture_depth, (m.bond_fracture_depth + f.bond_fracture_depth) / 2.0) < 1e-12);
        assert_eq!(defaults_of("A70J6V", 0.1e-3).bond_fracture_depth, f.bond_fracture_depth);
        assert_eq!(defaults_of("A70J6V", 1.6e-3).bond_fracture_depth, c.bond_fracture_depth);
        // Mesh 150 is beyond the rule: refused naming the designation, unless the user gives
        // the per-wheel values.
        let wheel =
            crate::parameters::WheelParameters { designation: "A150K7V".into(), ..Default::default() };
        let message = designation_defaults(&wheel, &DressingParameters::default()).unwrap_err().to_string();
        assert!(
            message.contains("A150K7V") && message.contains("mesh") && message.contains("36..=120"),
            "{message}"
        );
        let mut p = ModelParameters { wheel, ..Default::default() };
        assert!(p.resolved().unwrap_err().to_string().contains("A150K7V"));
        p.dressing.measured_grain_density = Some(4e6);
        p.contact.sharpness_radius = Some(20e-6);
        p.process.grit_spacing = Some(1e-3);
        assert!(p.resolved().is_ok());
    }
}
