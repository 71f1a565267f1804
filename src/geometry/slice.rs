//! The modelled slice of the wheel (paper Section 3.1, Fig. 2; MODEL.md section 2), its window
//! of grits that may touch, and the frame of the dressed wheel.

use nalgebra::Vector3;

use super::WheelSegment;
use crate::error::Result;
use crate::parameters::field::{SLICE_HEIGHT, SLICE_LENGTH, SLICE_WIDTH, WHEEL_DIAMETER};
use crate::parameters::{ModelParameters, SLICE_WIDTH_IN_GRAINS};

/// Half-length along z of the window of surface grits that may touch the workpiece [m]. A
/// contact closer than [`WINDOW_GUARD`] to its ends is an error (the load is beyond what the
/// window was sized for).
pub const WINDOW_HALF_LENGTH: f64 = 8e-3;

/// Distance from the window ends inside which a contact is refused [m].
pub const WINDOW_GUARD: f64 = 1e-3;

/// Geometry of the dressed wheel, in the body frame (see [`crate::body`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelFrame {
    /// y of the wheel centre (-d_s / 2) [m].
    pub centre_y: f64,
    /// Dressed radius d_s / 2 [m].
    pub radius: f64,
}

impl WheelFrame {
    /// Distance of a point from the wheel axis [m].
    pub(crate) fn radial_distance(&self, p: &Vector3<f64>) -> f64 {
        ((p.y - self.centre_y).powi(2) + p.z * p.z).sqrt()
    }

    /// Unit vector from the wheel axis to `p`, in the (y, z) plane.
    pub(crate) fn radial_direction(&self, p: &Vector3<f64>) -> Vector3<f64> {
        let r = Vector3::new(0.0, p.y - self.centre_y, p.z);
        let n = r.norm();
        if n > 0.0 {
            r / n
        } else {
            Vector3::y()
        }
    }

    /// Angular position phi of `p` from the bottom point A, positive towards +z [rad].
    pub fn angle(&self, p: &Vector3<f64>) -> f64 {
        p.z.atan2(p.y - self.centre_y)
    }
}

/// Geometry of the slice, resolved from the parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slice {
    /// d_s / 2 [m].
    pub radius: f64,
    /// b_s [m].
    pub width: f64,
    /// h_s [m].
    pub height: f64,
    /// Half-length along z of the modelled part of the segment [m]: the half chord, or less
    /// when the slice is cut along z (MODEL.md section 2).
    pub half_length: f64,
}

impl Slice {
    /// Resolves and checks the slice of `parameters` for grains of diameter `grain_diameter`.
    pub fn new(parameters: &ModelParameters, grain_diameter: f64) -> Result<Self> {
        let g = &parameters.geometry;
        let d_s = WHEEL_DIAMETER.check(g.wheel_diameter)?;
        let width = g.slice_width.unwrap_or(SLICE_WIDTH_IN_GRAINS * grain_diameter);
        SLICE_WIDTH.at_least(width, 3.0 * grain_diameter)?;
        SLICE_HEIGHT.check(g.slice_height)?;
        let height = SLICE_HEIGHT.range(g.slice_height, 4.0 * grain_diameter, 0.25 * d_s)?;
        let mut slice = Self { radius: 0.5 * d_s, width, height, half_length: f64::INFINITY };
        slice.half_length = slice.half_chord();
        if let Some(length) = g.slice_length {
            let length = SLICE_LENGTH.at_most(length, 2.0 * slice.radius)?;
            slice.half_length = slice.half_length.min(0.5 * length);
        }
        if slice.half_chord() < WINDOW_HALF_LENGTH + 2.0 * WINDOW_GUARD {
            return Err(SLICE_HEIGHT.error(
                height,
                format!(
                    "a height whose chord is longer than {} m",
                    2.0 * (WINDOW_HALF_LENGTH + 2.0 * WINDOW_GUARD)
                ),
            ));
        }
        Ok(slice)
    }

    /// Half-length of the chord of the segment at the cutting plane [m].
    pub fn half_chord(&self) -> f64 {
        (2.0 * self.radius * self.height - self.height * self.height).sqrt()
    }

    /// Whether the slice is shorter than the chord (cut along z).
    pub fn is_cut(&self) -> bool {
        self.half_length < self.half_chord()
    }

    /// Volume of the modelled dressed segment (its cross-section area times b_s) [m^3].
    pub fn volume(&self) -> f64 {
        if self.is_cut() {
            crate::geometry::Region::volume(&self.region(0.0))
        } else {
            // The whole chord keeps the expression it had before the cut existed, so that its
            // masses, and its outputs, stay the same bits.
            let (r, h) = (self.radius, self.height);
            let area = r * r * ((r - h) / r).acos() - (r - h) * self.half_chord();
            area * self.width
        }
    }

    /// The modelled segment as a packing region of radius `radius + extra` (cut along z when
    /// the slice is).
    pub fn region(&self, extra: f64) -> WheelSegment {
        WheelSegment {
            centre_y: -self.radius,
            radius: self.radius + extra,
            cut_plane_y: -self.height,
            width: self.width,
            half_length: if self.is_cut() { self.half_length } else { f64::INFINITY },
        }
    }

    /// The dressed wheel's frame.
    pub fn frame(&self) -> WheelFrame {
        WheelFrame { centre_y: -self.radius, radius: self.radius }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const D_G: f64 = 0.33e-3;

    #[test]
    fn the_default_slice_is_cut_to_its_length_and_a_longer_one_is_the_whole_chord() {
        let mut p = ModelParameters::default();
        let cut = Slice::new(&p, D_G).unwrap();
        assert!(cut.is_cut() && (cut.half_length - 0.5 * crate::parameters::SLICE_LENGTH).abs() < 1e-15);
        p.geometry.slice_length = Some(0.25);
        let long = Slice::new(&p, D_G).unwrap();
        assert!(!long.is_cut() && long.half_length == long.half_chord());
        p.geometry.slice_length = None;
        let whole = Slice::new(&p, D_G).unwrap();
        assert!(!whole.is_cut() && (whole.volume() - long.volume()).abs() <= 1e-12 * whole.volume());
        // The cut keeps the thick middle: more than its share of the whole segment's volume.
        assert!(cut.volume() / whole.volume() > cut.half_length / whole.half_chord());
    }

    #[test]
    fn a_slice_shorter_than_the_window_needs_is_refused_naming_the_field() {
        let mut p = ModelParameters::default();
        p.geometry.slice_length = Some(10e-3);
        let e = Slice::new(&p, D_G).unwrap_err().to_string();
        assert!(e.contains("slice_length_m") && e.contains("0.02"), "{e}");
        p.geometry.slice_length = Some(f64::NAN);
        assert!(Slice::new(&p, D_G).unwrap_err().to_string().contains("slice_length_m"));
    }
}
