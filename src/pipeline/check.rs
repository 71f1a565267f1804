//! The one check of a user's parameters, at the boundary of the library
//! (`ModelParameters::check`; the loads have `Loads::check`). Each value is checked here
//! once against the static range its declaration gives it (`parameters::declaration`), then
//! against the rules that depend on other fields, under the same
//! [`Field`](crate::error::Field) of `parameters::field`: the error names its path, its name
//! with the unit, the value and the range. What a range depends on (the grain size of the
//! designation, the wheel diameter, the calibration grid) is resolved here too, by the same
//! functions the build uses, which report under the same fields. It sits above the stages it
//! calls, so that `parameters` needs no stage to declare its ranges.

use std::borrow::Cow;

use crate::error::{Field, Result};
use crate::geometry::Slice;
use crate::parameters::field::*;
use crate::parameters::{ModelParameters, ENVELOPE_WIDTH, MAX_ELEMENTS};
use crate::wheel::WheelProperties;

pub use crate::parameters::MAX_CUTTING_SPEED;

/// Parameters that passed [`ModelParameters::resolved`]: every per-wheel default filled in and
/// every value checked. Only `resolved` makes one, so a stage that takes it reads the values
/// without checking them again; it reads as the parameters it holds (`Deref`).
#[derive(Debug, Clone, PartialEq)]
pub struct Valid<T>(T);

impl<T> Valid<T> {
    /// The parameters.
    pub fn into_inner(self) -> T {
        self.0
    }
}

impl<T> std::ops::Deref for Valid<T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.0
    }
}

impl PartialEq<ModelParameters> for Valid<ModelParameters> {
    fn eq(&self, other: &ModelParameters) -> bool {
        self.0 == *other
    }
}

impl PartialEq<Valid<ModelParameters>> for ModelParameters {
    fn eq(&self, other: &Valid<ModelParameters>) -> bool {
        *self == other.0
    }
}

/// What a public entry takes: parameters as given, resolved and checked on the way in, or
/// parameters already [`Valid`], taken as they are.
pub trait IntoValid {
    /// These parameters, resolved and checked.
    fn valid(&self) -> Result<Cow<'_, Valid<ModelParameters>>>;
}

impl IntoValid for ModelParameters {
    fn valid(&self) -> Result<Cow<'_, Valid<ModelParameters>>> {
        self.resolved().map(Cow::Owned)
    }
}

impl IntoValid for Valid<ModelParameters> {
    fn valid(&self) -> Result<Cow<'_, Valid<ModelParameters>>> {
        Ok(Cow::Borrowed(self))
    }
}

impl ModelParameters {
    /// These parameters with every per-wheel default that is `None` (density, d_b without a
    /// measured G_dyn, rho_s, L) taken from the designation and the dressing
    /// ([`crate::wheel_defaults::designation_defaults`]), checked
    /// ([`ModelParameters::check`]): the [`Valid`] parameters every stage takes. A
    /// resolved set resolves to itself.
    pub fn resolved(&self) -> Result<Valid<ModelParameters>> {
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
            self.check()?;
            let defaults = crate::wheel_defaults::designation_defaults(&p.wheel, &p.dressing)?;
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
        p.check()?;
        p.check_size()?;
        Ok(Valid(p))
    }

    /// The number of elements the slice holds, estimated as V_g V / (pi d_g^3 / 6), against
    /// [`MAX_ELEMENTS`]: checked last, so that a designation outside the rule of the per-wheel
    /// defaults is named as such first.
    fn check_size(&self) -> Result<()> {
        let properties = WheelProperties::from_parameters(&self.wheel)?;
        let d_g = properties.mean_grain_diameter;
        let slice = Slice::new(self, d_g)?;
        let elements = estimated_elements(&slice, properties.volume_fraction, d_g);
        if elements > MAX_ELEMENTS {
            return Err(SLICE_LENGTH.error(
                self.geometry.slice_length.unwrap_or(0.0),
                format!(
                    "a slice of at most {MAX_ELEMENTS} elements: this one ({} x {} m, {} m long) holds about {elements:.0} grains of d_g = {d_g} m at V_g = {}; shorten it, or narrow b_s or lower h_s",
                    slice.width,
                    slice.height,
                    2.0 * slice.half_length,
                    properties.volume_fraction
                ),
            ));
        }
        Ok(())
    }

    /// Checks every parameter once, with its field's path in the error: first each declared
    /// value that is used against its declared range, then the rules between fields: the wheel
    /// (the designation and the bulk overrides against its grain size), the slice against the
    /// wheel, the dressing, the process, the explicit solver and the response map's envelope.
    /// The build and the solves take parameters that passed, through [`ModelParameters::resolved`]
    /// (which checks the size of the slice last).
    pub fn check(&self) -> Result<()> {
        for p in crate::parameters::declared() {
            if (p.applies)(self) {
                (p.check)(self)?;
            }
        }

        // The wheel: designation, E_s, nu_s, density, mu_g against d_g.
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
        // The slice: b_s, h_s and its length, against d_g and d_s.
        Slice::new(self, d_g)?;

        // The setting itself; the environment's default location is the cache's concern.
        if !self.packing.cache.is_empty() {
            crate::cache::CacheLocation::resolve(&self.packing.cache)?;
        }

        let d = &self.dressing;
        if d.depth >= d.tip_radius {
            return Err(
                DRESSING_DEPTH.error(d.depth, format!("0 < value < dresser tip radius {}", d.tip_radius))
            );
        }
        // d_b given, or from the measured G_dyn through Eq. 3: both against the wheel.
        crate::dressing::bond_fracture_depth(d, d_g, properties.volume_fraction)?;

        let q = &self.process;
        if q.work_speed > q.cutting_speed {
            return Err(
                WORK_SPEED.error(q.work_speed, format!("0 < value <= cutting speed {}", q.cutting_speed))
            );
        }

        // The map's envelope: a box of some width in each load, so that its design has
        // distinct points.
        let r = &self.response;
        let above = |f: Field, max: f64, min: f64| {
            if max >= ENVELOPE_WIDTH * min {
                Ok(())
            } else {
                let top = f.range.max.value().unwrap_or(f64::INFINITY);
                Err(f.error(max, format!("{ENVELOPE_WIDTH} x the minimum ({min}) <= value <= {top}")))
            }
        };
        above(RESPONSE_NORMAL_FORCE_MAX, r.normal_force_max, r.normal_force_min)?;
        above(RESPONSE_FORCE_RATIO_MAX, r.force_ratio_max, r.force_ratio_min)?;
        above(RESPONSE_EFFECTIVE_DEPTH_MAX, r.effective_depth_max, r.effective_depth_min)?;
        Ok(())
    }
}

/// The elements `slice` holds with grains of mean diameter `d_g` at volume fraction `v_g`:
/// V_g V / (pi d_g^3 / 6) [-].
fn estimated_elements(slice: &Slice, v_g: f64, d_g: f64) -> f64 {
    v_g * slice.volume() / (std::f64::consts::PI / 6.0 * d_g.powi(3))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with_slice(
        designation: &str,
        d_s: f64,
        b_s: Option<f64>,
        h_s: f64,
        l_s: Option<f64>,
    ) -> ModelParameters {
        let mut p = ModelParameters::default();
        p.wheel.designation = designation.into();
        p.geometry.wheel_diameter = d_s;
        p.geometry.slice_width = b_s;
        p.geometry.slice_height = h_s;
        p.geometry.slice_length = l_s;
        p
    }

    #[test]
    fn a_slice_of_more_elements_than_the_bound_is_refused_under_its_length() {
        // Every body of the claimed range with the paper's geometry passes: the validation
        // wheels cut and whole, and the finest mesh at every structure over the whole chord.
        let mut largest = 0.0f64;
        let structures = (4..=12).map(|s| format!("A120K{s}V"));
        for designation in ["A46I8V".to_string(), "A60K7V".to_string()].into_iter().chain(structures) {
            for l_s in [Some(crate::parameters::SLICE_LENGTH), None] {
                let p = with_slice(&designation, 0.3, None, 5.1e-3, l_s);
                let resolved = p.resolved().unwrap_or_else(|e| panic!("{designation}, l_s = {l_s:?}: {e}"));
                let w = WheelProperties::from_parameters(&resolved.wheel).unwrap();
                let slice = Slice::new(&resolved, w.mean_grain_diameter).unwrap();
                largest = largest.max(estimated_elements(&slice, w.volume_fraction, w.mean_grain_diameter));
            }
        }
        assert!(largest < MAX_ELEMENTS);
        // The largest the declared ranges allow: a 2 m wheel, a 50 mm wide, 0.5 m deep chord.
        let huge = with_slice("A120K7V", 2.0, Some(50e-3), 0.5, None);
        let message = huge.resolved().unwrap_err().to_string();
        assert!(message.contains("slice_length_m") && message.contains("= 0"), "{message}");
        assert!(message.contains(&format!("at most {MAX_ELEMENTS} elements")), "{message}");
        // The same with a length: refused under the length given.
        let long = with_slice("A46I8V", 2.0, Some(20e-3), 0.2, Some(1.5));
        let message = long.resolved().unwrap_err().to_string();
        assert!(message.contains("slice_length_m = 1.5"), "{message}");
        // Just inside and just outside the bound, by the width of a 40 mm slice of A46I8V.
        let w = WheelProperties::from_parameters(&ModelParameters::default().wheel).unwrap();
        let count = |b_s: f64| {
            let p = with_slice("A46I8V", 0.3, Some(b_s), 5.1e-3, Some(40e-3));
            let slice = Slice::new(&p, w.mean_grain_diameter).unwrap();
            estimated_elements(&slice, w.volume_fraction, w.mean_grain_diameter)
        };
        let default_width = crate::parameters::SLICE_WIDTH_IN_GRAINS * w.mean_grain_diameter;
        // The estimate against what a packing holds: 12,500 for the 12,014 elements of seed 1.
        assert!((count(default_width) / 12_014.0 - 1.0).abs() < 0.05);
        let widest = default_width * MAX_ELEMENTS / count(default_width);
        assert!(widest < 50e-3, "the bound is reached within b_s's range");
        assert!(with_slice("A46I8V", 0.3, Some(0.99 * widest), 5.1e-3, Some(40e-3)).resolved().is_ok());
        assert!(with_slice("A46I8V", 0.3, Some(1.01 * widest), 5.1e-3, Some(40e-3)).resolved().is_err());
        // A designation outside the claimed range is named as such, before its size.
        let fine = with_slice("A220K7V", 0.3, None, 5.1e-3, Some(40e-3));
        let message = fine.resolved().unwrap_err().to_string();
        assert!(message.contains("A220K7V") && message.contains("mesh"), "{message}");
    }
}
