//! The one check of a user's parameters, at the boundary of the library
//! (`ModelParameters::validate`; the loads have `Loads::check`). Each value is checked here
//! once, under its [`Field`](crate::error::Field) of `parameters::field`: the error names its
//! path, its name with the unit, the value and the range. What a range depends on (the grain
//! size of the designation, the wheel diameter, the calibration grid) is resolved here too, by
//! the same functions the build uses, which report under the same fields. It sits above the
//! stages it calls, so that `parameters` depends on `error` alone.

use crate::error::{Field, Result};
use crate::geometry::Slice;
use crate::parameters::field::*;
use crate::parameters::{ModelParameters, SolverKind, MAX_WHEELS};
use crate::wheel::WheelProperties;

/// Largest cutting speed v_s accepted [m/s]: beyond high-speed grinding (about 200 m/s).
pub const MAX_CUTTING_SPEED: f64 = 500.0;

fn optional(field: Field, value: Option<f64>, check: impl Fn(Field, f64) -> Result<f64>) -> Result<()> {
    value.map_or(Ok(()), |v| check(field, v).map(|_| ()))
}

impl ModelParameters {
    /// These parameters with every per-wheel default that is `None` (density, d_b without a
    /// measured G_dyn, rho_s, L) taken from the designation and the dressing
    /// ([`crate::validation::designation_defaults`]), checked ([`ModelParameters::validate`]).
    /// Every stage works on resolved parameters; a resolved set resolves to itself.
    pub fn resolved(&self) -> Result<ModelParameters> {
        let mut p = self.clone();
        // One spelling per designation (the parser takes lower case and spaces), so that the
        // paper wheels' records and cases are found whatever the user typed.
        p.wheel.designation = crate::wheel::Designation::parse(&p.wheel.designation)?.to_string();
        if p.wheel.density.is_none() {
            // Table 1's for its wheels; for the others it stays None: estimated from V_g.
            let records = crate::validation::wheel_records()?;
            p.wheel.density =
                records.iter().find(|r| r.designation == p.wheel.designation).map(|r| r.density);
        }
        let d = &p.dressing;
        let needed = p.contact.sharpness_radius.is_none()
            || p.process.grit_spacing.is_none()
            || (d.bond_fracture_depth.is_none() && d.measured_grain_density.is_none());
        if needed {
            // The user's own values first, so that an error names what the user gave.
            self.validate()?;
            let defaults = crate::validation::designation_defaults(&p.wheel, &p.dressing)?;
            p.contact.sharpness_radius.get_or_insert(defaults.sharpness_radius);
            p.process.grit_spacing.get_or_insert(defaults.grit_spacing);
            if p.dressing.bond_fracture_depth.is_none() && p.dressing.measured_grain_density.is_none() {
                p.dressing.bond_fracture_depth = Some(defaults.bond_fracture_depth);
            }
        }
        if p.dressing.bond_fracture_depth.is_none() {
            // From the measured G_dyn by Eq. 3: the value the dressing would derive, written
            // out so that the resolved set names every per-wheel value.
            let properties = WheelProperties::from_parameters(&p.wheel)?;
            p.dressing.bond_fracture_depth = crate::dressing::bond_fracture_depth(
                &p.dressing,
                properties.mean_grain_diameter,
                properties.volume_fraction,
            )?;
        }
        p.validate()?;
        Ok(p)
    }

    /// Checks every parameter once, with its field's path in the error: the wheel (the
    /// designation and the bulk overrides against its grain size), the slice against the wheel,
    /// packing, dressing, process, contact, solver, ensemble and baselines. The build and the
    /// solves take parameters that passed.
    pub fn validate(&self) -> Result<()> {
        // The wheel: designation, E_s, nu_s (within the calibration table), density, mu_g.
        let properties = WheelProperties::from_parameters(&self.wheel)?;
        let d_g = properties.mean_grain_diameter;
        // The beams are calibrated by the shipped table (MODEL.md section 3): V_g (the
        // designation's structure) and nu_s within its grid.
        let table = crate::calibration::shipped_table()?;
        let within = |axis: &[f64], x: f64| {
            axis.first().is_some_and(|lo| x >= *lo) && axis.last().is_some_and(|hi| x <= *hi)
        };
        let grid = |axis: &[f64]| {
            format!("{} <= value <= {} (the calibration table's grid)", axis[0], axis[axis.len() - 1])
        };
        if !within(table.volume_fractions(), properties.volume_fraction) {
            return Err(crate::Error::Designation {
                designation: self.wheel.designation.clone(),
                field: "structure",
                value: format!("V_g = {}", properties.volume_fraction),
                allowed: grid(table.volume_fractions()),
            });
        }
        if !within(table.poisson_ratios(), properties.poisson_ratio) {
            return Err(POISSON_RATIO.error(properties.poisson_ratio, grid(table.poisson_ratios())));
        }
        // The slice: d_s, b_s, h_s and its length, against d_g and d_s.
        Slice::new(self, d_g)?;

        let p = &self.packing;
        PACKING_MARGIN.range(p.margin_in_grains, 0.5, 5.0)?;
        BOND_TOLERANCE.range(p.bond_tolerance, 0.0, 0.2)?;
        // The setting itself; the environment's default location is the cache's concern.
        if !p.cache.is_empty() {
            crate::cache::CacheLocation::resolve(&p.cache)?;
        }

        let d = &self.dressing;
        DRESSING_DEPTH.positive(d.depth, 1e-3)?;
        DRESSING_FEED.positive(d.feed, 10e-3)?;
        DRESSER_TIP_RADIUS.positive(d.tip_radius, 0.1)?;
        DRESSER_WIDTH.positive(d.width, 0.1)?;
        optional(DRESSING_OVERLAP, d.overlap, |f, u| f.range(u, 0.1, 100.0))?;
        if d.depth >= d.tip_radius {
            return Err(
                DRESSING_DEPTH.error(d.depth, format!("0 < value < dresser tip radius {}", d.tip_radius))
            );
        }
        // d_b given, or from the measured G_dyn through Eq. 3: both against the wheel.
        crate::dressing::bond_fracture_depth(d, d_g, properties.volume_fraction)?;
        // (A measured G_dyn beside a given d_b goes unused and unchecked.)

        let q = &self.process;
        CUTTING_SPEED.positive(q.cutting_speed, MAX_CUTTING_SPEED)?;
        WORK_SPEED.positive(q.work_speed, q.cutting_speed)?;
        // A value that an explicit alternative overrides is not used and not checked: k_m
        // when Eq. 24 is off, Johnson-Cook's state when sigma_y is given, the explicit
        // solver's settings with the static solver (as before the checks moved here).
        if q.use_machine_stiffness {
            MACHINE_STIFFNESS.positive(q.machine_stiffness, 1e15)?;
        }
        optional(MAX_UNCUT_CHIP_THICKNESS, q.max_uncut_chip_thickness, |f, h| f.range(h, 0.0, 1e-4))?;
        optional(GRIT_SPACING, q.grit_spacing, |f, l| f.positive(l, 0.1))?;

        let c = &self.contact;
        // Grit tip radii are micrometres (paper Table 2: 27-29 um); a millimetre bounds them.
        optional(SHARPNESS_RADIUS, c.sharpness_radius, |f, r| f.positive(r, 1e-3))?;
        SHARPNESS_STD.range(c.sharpness_std, 0.0, 1e-3)?;
        optional(YIELD_STRESS, c.yield_stress, |f, s| f.positive(s, 1e11))?;
        if c.yield_stress.is_none() {
            let jc = &c.johnson_cook;
            PLASTIC_STRAIN.range(jc.plastic_strain, 0.0, 100.0)?;
            STRAIN_RATE.positive(jc.strain_rate, 1e12)?;
            REFERENCE_STRAIN_RATE.positive(jc.reference_strain_rate, 1e12)?;
            TEMPERATURE.range(jc.temperature, 280.0, 1763.0)?;
        }

        let s = &self.solver;
        // The static iteration takes max(tolerance, 1e-12): 0 is allowed there.
        TOLERANCE.range(s.tolerance, 0.0, 1.0)?;
        if s.kind == SolverKind::Explicit {
            TOLERANCE.positive(s.tolerance, 1.0)?;
            if s.max_steps == 0 {
                return Err(MAX_STEPS.error(s.max_steps, ">= 1"));
            }
            TIME_STEP_FRACTION.positive(s.time_step_fraction, 1.0)?;
            DAMPING_RATIO.range(s.damping_ratio, 0.0, 100.0)?;
            CONTACT_DAMPING.range(c.damping, 0.0, 100.0)?;
        }

        let n = self.ensemble.wheels;
        if !(1..=MAX_WHEELS).contains(&n) {
            return Err(WHEELS.error(n, format!("1 <= value <= {MAX_WHEELS}")));
        }

        let b = &self.baseline;
        ROUGHNESS_FACTOR.positive(b.roughness_factor, 1e3)?;
        WORKPIECE_YOUNG_MODULUS.positive(b.workpiece_young_modulus, 2e12)?;
        WORKPIECE_POISSON_RATIO.range(b.workpiece_poisson_ratio, 0.0, 0.5)?;

        // The map's envelope, within what the loads may be (`Loads::check`, mu <= 2); a box
        // of some width in each, so that its design has distinct points.
        let r = &self.response;
        RESPONSE_NORMAL_FORCE_MIN.positive(r.normal_force_min, 1e7)?;
        let above = |min: f64| {
            move |f: Field, max: f64, top: f64| {
                if max.is_finite() && max >= 1.01 * min && max <= top {
                    Ok(max)
                } else {
                    Err(f.error(max, format!("1.01 x the minimum ({min}) <= value <= {top}")))
                }
            }
        };
        above(r.normal_force_min)(RESPONSE_NORMAL_FORCE_MAX, r.normal_force_max, 1e7)?;
        RESPONSE_FORCE_RATIO_MIN.positive(r.force_ratio_min, 2.0)?;
        above(r.force_ratio_min)(RESPONSE_FORCE_RATIO_MAX, r.force_ratio_max, 2.0)?;
        RESPONSE_EFFECTIVE_DEPTH_MIN.positive(r.effective_depth_min, 1e-3)?;
        above(r.effective_depth_min)(RESPONSE_EFFECTIVE_DEPTH_MAX, r.effective_depth_max, 1e-3)?;
        Ok(())
    }
}
