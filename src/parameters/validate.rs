//! The one check of a user's parameters and loads, at the boundary of the library
//! (`ModelParameters::validate`, `Loads::check`). Each value is checked here once, under its
//! [`Field`]: the error names its path, its name with the unit, the value and the range.
//! What a range depends on (the grain size of the designation, the wheel diameter) is
//! resolved here too, by the same functions the build uses, which report under the same
//! fields.

use super::{Loads, ModelParameters};
use crate::error::{Field, Result};
use crate::geometry::Slice;
use crate::model::MAX_WHEELS;
use crate::wheel::WheelProperties;

/// The fields of [`ModelParameters`] and [`Loads`]; `path` is the one the FMU's variable
/// table gives each (modelDescription), `name` the one the messages use.
pub mod field {
    use crate::error::Field;

    macro_rules! fields {
        ($($id:ident = $path:literal, $name:literal;)*) => {
            $(
                #[doc = concat!("`", $path, "`")]
                pub const $id: Field = Field { path: $path, name: $name };
            )*
            /// Every field, in declaration order.
            pub const ALL: &[Field] = &[$($id),*];
        };
    }

    fields! {
        DESIGNATION = "ModelParameters.wheel.designation", "designation";
        YOUNG_MODULUS = "ModelParameters.wheel.young_modulus", "young_modulus_pa";
        POISSON_RATIO = "ModelParameters.wheel.poisson_ratio", "poisson_ratio";
        DENSITY = "ModelParameters.wheel.density", "density_kg_per_m3";
        GRAIN_SIZE_HALF_RANGE = "ModelParameters.wheel.grain_size_half_range", "grain_size_half_range_m";
        WHEEL_DIAMETER = "ModelParameters.geometry.wheel_diameter", "wheel_diameter_m";
        SLICE_WIDTH = "ModelParameters.geometry.slice_width", "slice_width_m";
        SLICE_HEIGHT = "ModelParameters.geometry.slice_height", "slice_height_m";
        SLICE_LENGTH = "ModelParameters.geometry.slice_length", "slice_length_m";
        PACKING_MARGIN = "ModelParameters.packing.margin_in_grains", "packing_margin_in_grains";
        BOND_TOLERANCE = "ModelParameters.packing.bond_tolerance", "bond_tolerance";
        PACKING_CACHE = "ModelParameters.packing.cache", "packing_cache";
        DRESSING_DEPTH = "ModelParameters.dressing.depth", "dressing_depth_m";
        DRESSING_FEED = "ModelParameters.dressing.feed", "dressing_feed_m";
        DRESSING_OVERLAP = "ModelParameters.dressing.overlap", "dressing_overlap";
        DRESSER_TIP_RADIUS = "ModelParameters.dressing.tip_radius", "dresser_tip_radius_m";
        DRESSER_WIDTH = "ModelParameters.dressing.width", "dresser_width_m";
        BOND_FRACTURE_DEPTH = "ModelParameters.dressing.bond_fracture_depth", "bond_fracture_depth_m";
        MEASURED_GRAIN_DENSITY = "ModelParameters.dressing.measured_grain_density", "measured_grain_density_per_m2";
        CUTTING_SPEED = "ModelParameters.process.cutting_speed", "cutting_speed_m_per_s";
        WORK_SPEED = "ModelParameters.process.work_speed", "work_speed_m_per_s";
        MACHINE_STIFFNESS = "ModelParameters.process.machine_stiffness", "machine_stiffness_n_per_m2";
        MAX_UNCUT_CHIP_THICKNESS = "ModelParameters.process.max_uncut_chip_thickness", "max_uncut_chip_thickness_m";
        GRIT_SPACING = "ModelParameters.process.grit_spacing", "grit_spacing_m";
        SHARPNESS_RADIUS = "ModelParameters.contact.sharpness_radius", "sharpness_radius_m";
        SHARPNESS_STD = "ModelParameters.contact.sharpness_std", "sharpness_std_m";
        YIELD_STRESS = "ModelParameters.contact.yield_stress", "yield_stress_pa";
        PLASTIC_STRAIN = "ModelParameters.contact.johnson_cook.plastic_strain", "plastic_strain";
        STRAIN_RATE = "ModelParameters.contact.johnson_cook.strain_rate", "strain_rate_per_s";
        REFERENCE_STRAIN_RATE = "ModelParameters.contact.johnson_cook.reference_strain_rate", "reference_strain_rate_per_s";
        TEMPERATURE = "ModelParameters.contact.johnson_cook.temperature", "temperature_k";
        CONTACT_DAMPING = "ModelParameters.contact.damping", "contact_damping";
        TOLERANCE = "ModelParameters.solver.tolerance", "tolerance";
        MAX_STEPS = "ModelParameters.solver.max_steps", "max_steps";
        TIME_STEP_FRACTION = "ModelParameters.solver.time_step_fraction", "time_step_fraction";
        DAMPING_RATIO = "ModelParameters.solver.damping_ratio", "damping_ratio";
        WHEELS = "ModelParameters.ensemble.wheels", "ensemble_wheels";
        ROUGHNESS_FACTOR = "ModelParameters.baseline.roughness_factor", "roughness_factor";
        WORKPIECE_YOUNG_MODULUS = "ModelParameters.baseline.workpiece_young_modulus", "workpiece_young_modulus_pa";
        WORKPIECE_POISSON_RATIO = "ModelParameters.baseline.workpiece_poisson_ratio", "workpiece_poisson_ratio";
        NORMAL_FORCE = "Loads.normal_force", "normal_force_n_per_m";
        TANGENTIAL_FORCE = "Loads.tangential_force", "tangential_force_n_per_m";
        SET_DEPTH = "Loads.set_depth", "set_depth_m";
    }
}

use field::*;

/// Largest cutting speed v_s accepted [m/s]: beyond high-speed grinding (about 200 m/s).
pub const MAX_CUTTING_SPEED: f64 = 500.0;

fn optional(field: Field, value: Option<f64>, check: impl Fn(Field, f64) -> Result<f64>) -> Result<()> {
    value.map_or(Ok(()), |v| check(field, v).map(|_| ()))
}

impl ModelParameters {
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
        crate::packing::cache::CacheLocation::resolve(&p.cache)?;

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
        if d.measured_grain_density.is_some() {
            // A measured G_dyn beside a given d_b goes unused, but is checked all the same.
            let measured = super::DressingParameters { bond_fracture_depth: None, ..d.clone() };
            crate::dressing::bond_fracture_depth(&measured, d_g, properties.volume_fraction)?;
        }

        let q = &self.process;
        CUTTING_SPEED.positive(q.cutting_speed, MAX_CUTTING_SPEED)?;
        WORK_SPEED.positive(q.work_speed, q.cutting_speed)?;
        // k_m is checked even when Eq. 24 is off and it goes unused.
        MACHINE_STIFFNESS.positive(q.machine_stiffness, 1e15)?;
        optional(MAX_UNCUT_CHIP_THICKNESS, q.max_uncut_chip_thickness, |f, h| f.range(h, 0.0, 1e-4))?;
        GRIT_SPACING.positive(q.grit_spacing, 0.1)?;

        let c = &self.contact;
        // Grit tip radii are micrometres (paper Table 2: 27-29 um); a millimetre bounds them.
        SHARPNESS_RADIUS.positive(c.sharpness_radius, 1e-3)?;
        SHARPNESS_STD.range(c.sharpness_std, 0.0, 1e-3)?;
        optional(YIELD_STRESS, c.yield_stress, |f, s| f.positive(s, 1e11))?;
        // Johnson-Cook's state is checked even when sigma_y is given and it goes unused.
        let jc = &c.johnson_cook;
        PLASTIC_STRAIN.range(jc.plastic_strain, 0.0, 100.0)?;
        STRAIN_RATE.positive(jc.strain_rate, 1e12)?;
        REFERENCE_STRAIN_RATE.positive(jc.reference_strain_rate, 1e12)?;
        TEMPERATURE.range(jc.temperature, 280.0, 1763.0)?;
        CONTACT_DAMPING.range(c.damping, 0.0, 100.0)?;

        let s = &self.solver;
        TOLERANCE.positive(s.tolerance, 1.0)?;
        if s.max_steps == 0 {
            return Err(MAX_STEPS.error(s.max_steps, ">= 1"));
        }
        TIME_STEP_FRACTION.positive(s.time_step_fraction, 1.0)?;
        DAMPING_RATIO.range(s.damping_ratio, 0.0, 100.0)?;

        let n = self.ensemble.wheels;
        if !(1..=MAX_WHEELS).contains(&n) {
            return Err(WHEELS.error(n, format!("1 <= value <= {MAX_WHEELS}")));
        }

        let b = &self.baseline;
        ROUGHNESS_FACTOR.positive(b.roughness_factor, 1e3)?;
        WORKPIECE_YOUNG_MODULUS.positive(b.workpiece_young_modulus, 2e12)?;
        WORKPIECE_POISSON_RATIO.range(b.workpiece_poisson_ratio, 0.0, 0.5)?;
        Ok(())
    }
}

impl Loads {
    /// Checks the loads: finite, F_n' >= 0, F_t' >= 0, 0 <= a <= 1 mm.
    pub fn check(&self) -> Result<()> {
        NORMAL_FORCE.range(self.normal_force, 0.0, 1e7)?;
        TANGENTIAL_FORCE.range(self.tangential_force, 0.0, 2e7)?;
        SET_DEPTH.range(self.set_depth, 0.0, 1e-3)?;
        Ok(())
    }
}
