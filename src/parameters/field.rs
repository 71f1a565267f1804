//! The identity of every parameter and load (MODEL.md; docs/ARCHITECTURE.md): one [`Field`]
//! each, with the path the FMU's variable table gives it (modelDescription) and the name with
//! the unit that the messages use. Every check of a user's value reports under one of these;
//! `ModelParameters::validate` (src/pipeline/validate.rs) and [`Loads::check`] are where the
//! values are checked.

use super::Loads;
use crate::error::{Field, Result};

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
    RESPONSE_NORMAL_FORCE_MIN = "ModelParameters.response.normal_force_min", "response_normal_force_min_n_per_m";
    RESPONSE_NORMAL_FORCE_MAX = "ModelParameters.response.normal_force_max", "response_normal_force_max_n_per_m";
    RESPONSE_FORCE_RATIO_MIN = "ModelParameters.response.force_ratio_min", "response_force_ratio_min";
    RESPONSE_FORCE_RATIO_MAX = "ModelParameters.response.force_ratio_max", "response_force_ratio_max";
    RESPONSE_EFFECTIVE_DEPTH_MIN = "ModelParameters.response.effective_depth_min", "response_effective_depth_min_m";
    RESPONSE_EFFECTIVE_DEPTH_MAX = "ModelParameters.response.effective_depth_max", "response_effective_depth_max_m";
    NORMAL_FORCE = "Loads.normal_force", "normal_force_n_per_m";
    TANGENTIAL_FORCE = "Loads.tangential_force", "tangential_force_n_per_m";
    SET_DEPTH = "Loads.set_depth", "set_depth_m";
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
