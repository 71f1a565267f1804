//! The [`Region`] trait and the two regions of the model.

use nalgebra::Vector3;

use crate::error::{check_positive, Error, Result};

/// A bounded domain to be filled with grains.
pub trait Region: Send + Sync {
    /// Signed distance of a point to the region boundary [m], negative inside (approximate
    /// away from the faces outside the region, exact in sign, exact inside).
    fn signed_distance(&self, p: &Vector3<f64>) -> f64;
    /// Volume of the region [m^3], exact.
    fn volume(&self) -> f64;
    /// Axis-aligned bounding box (min, max) of the region itself [m].
    fn bounding_box(&self) -> (Vector3<f64>, Vector3<f64>);
    /// x period used during packing [m]: the lateral faces become free surfaces cut from a
    /// periodic packing (no wall effect, no bond across the period). `None` = not periodic.
    /// A periodic region must be a prism along x spanning exactly one period.
    fn periodic_x(&self) -> Option<f64>;
    /// Index 0..8 of the one of 8 equal-volume sub-regions that contains `p` (homogeneity
    /// check).
    fn sub_region(&self, p: &Vector3<f64>) -> usize;
}

/// The circular segment of the wheel below the cutting plane (paper Fig. 2), cut at
/// |z| <= `half_length` (infinite: the whole chord):
/// `{ |x| <= width/2, |z| <= half_length, y >= cut_plane_y, (y - centre_y)^2 + z^2 <= radius^2 }`,
/// periodic in x with period `width` during packing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelSegment {
    /// y of the wheel axis [m] (-d_s/2 for a wheel touching the origin).
    pub centre_y: f64,
    /// Wheel radius [m] (d_s/2, plus about one grain for the undressed wheel).
    pub radius: f64,
    /// y of the cutting plane [m] (-h_s).
    pub cut_plane_y: f64,
    /// Axial width b_s of the slice [m].
    pub width: f64,
    /// Half-length along z of the modelled part [m]; `f64::INFINITY` keeps the whole chord.
    pub half_length: f64,
}

impl WheelSegment {
    /// Builds a whole segment (no cut along z), checking that the cutting plane crosses the
    /// wheel.
    pub fn new(centre_y: f64, radius: f64, cut_plane_y: f64, width: f64) -> Result<Self> {
        check_positive("wheel_radius_m", radius, f64::MAX)?;
        check_positive("slice_width_m", width, f64::MAX)?;
        let offset = cut_plane_y - centre_y;
        if !offset.is_finite() || offset.abs() >= radius {
            return Err(Error::out_of_range(
                "cut_plane_y_m",
                cut_plane_y,
                format!("{} < value < {}", centre_y - radius, centre_y + radius),
            ));
        }
        Ok(Self { centre_y, radius, cut_plane_y, width, half_length: f64::INFINITY })
    }

    /// Area of the part of the wheel disc with y >= `y` and |z| <= `half_length` [m^2]. With
    /// a = (y - centre_y) / R and s = sqrt(R^2 - (y - centre_y)^2) the half chord at y: the
    /// circular segment R^2 (acos a - a sqrt(1 - a^2)) when half_length >= s, else
    /// 2 F(half_length), F(z) = (z sqrt(R^2 - z^2) + R^2 asin(z / R)) / 2 - (y - centre_y) z,
    /// the integral of the column sqrt(R^2 - z^2) - (y - centre_y) over |z| <= half_length.
    pub(crate) fn disc_area_beyond(&self, y: f64) -> f64 {
        let r = self.radius;
        let a = ((y - self.centre_y) / r).clamp(-1.0, 1.0);
        let s = r * (1.0 - a * a).sqrt();
        if self.half_length >= s {
            r * r * (a.acos() - a * (1.0 - a * a).sqrt())
        } else {
            let z = self.half_length;
            (z * (r * r - z * z).sqrt() + r * r * (z / r).asin()) - 2.0 * a * r * z
        }
    }

    /// Cross-section area of the segment in the (y, z) plane [m^2].
    pub fn area(&self) -> f64 {
        self.disc_area_beyond(self.cut_plane_y)
    }

    /// Height y that splits the segment into two halves of equal area (bisection).
    pub(crate) fn half_area_height(&self) -> f64 {
        let half = 0.5 * self.area();
        let (mut lo, mut hi) = (self.cut_plane_y, self.centre_y + self.radius);
        // disc_area_beyond decreases with y; 200 halvings reach the f64 resolution.
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if self.disc_area_beyond(mid) > half {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }
}

impl Region for WheelSegment {
    fn signed_distance(&self, p: &Vector3<f64>) -> f64 {
        // Intersection of slab, half-space and disc: the max is exact inside (the complement
        // is the union of the complements) and a lower bound outside, exact near the faces.
        let d_lateral = p.x.abs() - 0.5 * self.width;
        let d_plane = self.cut_plane_y - p.y;
        let d_disc = (p.y - self.centre_y).hypot(p.z) - self.radius;
        let d_end = p.z.abs() - self.half_length;
        d_lateral.max(d_plane).max(d_disc).max(d_end)
    }

    fn volume(&self) -> f64 {
        self.area() * self.width
    }

    fn bounding_box(&self) -> (Vector3<f64>, Vector3<f64>) {
        let offset = self.cut_plane_y - self.centre_y;
        let half_chord = if offset >= 0.0 {
            (self.radius * self.radius - offset * offset).max(0.0).sqrt()
        } else {
            self.radius
        }
        .min(self.half_length);
        (
            Vector3::new(-0.5 * self.width, self.cut_plane_y, -half_chord),
            Vector3::new(0.5 * self.width, self.centre_y + self.radius, half_chord),
        )
    }

    fn periodic_x(&self) -> Option<f64> {
        Some(self.width)
    }

    fn sub_region(&self, p: &Vector3<f64>) -> usize {
        usize::from(p.x >= 0.0)
            + 2 * usize::from(p.z >= 0.0)
            + 4 * usize::from(p.y >= self.half_area_height())
    }
}

/// A cylinder of axis z centred at the origin (tensile specimens), not periodic.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cylinder {
    /// Radius [m].
    pub radius: f64,
    /// Length along z [m].
    pub length: f64,
}

impl Cylinder {
    /// Builds a cylinder, checking the dimensions.
    pub fn new(radius: f64, length: f64) -> Result<Self> {
        check_positive("specimen_radius_m", radius, f64::MAX)?;
        check_positive("specimen_length_m", length, f64::MAX)?;
        Ok(Self { radius, length })
    }
}

impl Region for Cylinder {
    fn signed_distance(&self, p: &Vector3<f64>) -> f64 {
        let d_side = p.x.hypot(p.y) - self.radius;
        let d_end = p.z.abs() - 0.5 * self.length;
        if d_side > 0.0 && d_end > 0.0 {
            d_side.hypot(d_end)
        } else {
            d_side.max(d_end)
        }
    }

    fn volume(&self) -> f64 {
        std::f64::consts::PI * self.radius * self.radius * self.length
    }

    fn bounding_box(&self) -> (Vector3<f64>, Vector3<f64>) {
        let (r, h) = (self.radius, 0.5 * self.length);
        (Vector3::new(-r, -r, -h), Vector3::new(r, r, h))
    }

    fn periodic_x(&self) -> Option<f64> {
        None
    }

    fn sub_region(&self, p: &Vector3<f64>) -> usize {
        usize::from(p.x >= 0.0) + 2 * usize::from(p.y >= 0.0) + 4 * usize::from(p.z >= 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn a46_segment() -> WheelSegment {
        WheelSegment::new(-0.15, 0.15 + 0.33e-3, -5.1e-3, 2.24e-3).expect("valid segment")
    }

    /// Monte Carlo estimate of volume and sub-region volumes inside the bounding box.
    fn monte_carlo(region: &dyn Region, samples: usize) -> (f64, [f64; 8]) {
        let (lo, hi) = region.bounding_box();
        let span = hi - lo;
        let box_volume = span.x * span.y * span.z;
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut counts = [0usize; 8];
        let mut inside = 0usize;
        for _ in 0..samples {
            let p = lo + span.component_mul(&Vector3::new(rng.random(), rng.random(), rng.random()));
            if region.signed_distance(&p) <= 0.0 {
                inside += 1;
                counts[region.sub_region(&p)] += 1;
            }
        }
        let to_volume = |c: usize| box_volume * c as f64 / samples as f64;
        (to_volume(inside), counts.map(to_volume))
    }

    #[test]
    fn segment_volume_is_circular_segment_area_times_width() {
        let seg = a46_segment();
        let (mc, _) = monte_carlo(&seg, 400_000);
        assert!((mc / seg.volume() - 1.0).abs() < 0.01, "mc {mc} exact {}", seg.volume());
        // A thin segment is close to the parabolic 4/3 * half_chord * height.
        let (lo, hi) = seg.bounding_box();
        let parabolic = 4.0 / 3.0 * hi.z * (hi.y - lo.y) * seg.width;
        assert!((seg.volume() / parabolic - 1.0).abs() < 0.01);
    }

    #[test]
    fn segment_sub_regions_have_equal_volumes() {
        let seg = a46_segment();
        let (_, sub) = monte_carlo(&seg, 400_000);
        let eighth = seg.volume() / 8.0;
        for v in sub {
            assert!((v / eighth - 1.0).abs() < 0.03, "{sub:?} vs {eighth}");
        }
        let y = seg.half_area_height();
        assert!((seg.disc_area_beyond(y) / seg.area() - 0.5).abs() < 1e-12);
    }

    #[test]
    fn a_segment_cut_along_z_has_the_exact_volume_and_equal_sub_regions() {
        let whole = a46_segment();
        let cut = WheelSegment { half_length: 12e-3, ..whole };
        let (mc, sub) = monte_carlo(&cut, 400_000);
        assert!((mc / cut.volume() - 1.0).abs() < 0.01, "mc {mc} exact {}", cut.volume());
        for v in sub {
            assert!((v / (cut.volume() / 8.0) - 1.0).abs() < 0.03, "{sub:?}");
        }
        // Thinner than the whole segment, thicker per unit length (its thick middle is kept).
        assert!(cut.volume() < whole.volume());
        assert!(cut.volume() / 24e-3 > whole.volume() / (2.0 * whole.bounding_box().1.z));
        assert!((cut.bounding_box().1.z - 12e-3).abs() < 1e-15);
        assert!((cut.signed_distance(&Vector3::new(0.0, -1e-3, 12e-3 + 1e-6)) - 1e-6).abs() < 1e-12);
        // A cut beyond the chord is the whole segment.
        let beyond = WheelSegment { half_length: 0.1, ..whole };
        assert_eq!(beyond.volume(), whole.volume());
        assert_eq!(beyond.bounding_box(), whole.bounding_box());
    }

    #[test]
    fn cylinder_sub_regions_have_equal_volumes_and_exact_volume() {
        let cyl = Cylinder::new(3e-3, 5e-3).expect("valid cylinder");
        let (vol, sub) = monte_carlo(&cyl, 400_000);
        assert!((vol / cyl.volume() - 1.0).abs() < 0.01);
        for v in sub {
            assert!((v / (cyl.volume() / 8.0) - 1.0).abs() < 0.03);
        }
    }

    #[test]
    fn signed_distance_is_exact_near_faces_and_negative_inside() {
        let seg = a46_segment();
        let bottom = seg.centre_y + seg.radius;
        let eps = 1e-6;
        // Below the bottom point, above the cutting plane, beyond a lateral face.
        assert!((seg.signed_distance(&Vector3::new(0.0, bottom + eps, 0.0)) - eps).abs() < 1e-12);
        assert!((seg.signed_distance(&Vector3::new(0.0, -5.1e-3 - eps, 0.0)) - eps).abs() < 1e-12);
        assert!((seg.signed_distance(&Vector3::new(1.12e-3 + eps, -1e-3, 0.0)) - eps).abs() < 1e-12);
        // Nearest face of (0, -1 mm, 0): a lateral face, 1.12 mm away.
        assert!((seg.signed_distance(&Vector3::new(0.0, -1e-3, 0.0)) + 1.12e-3).abs() < 1e-12);
        let cyl = Cylinder::new(1.0, 2.0).expect("valid cylinder");
        assert!((cyl.signed_distance(&Vector3::new(0.0, 0.0, 0.0)) + 1.0).abs() < 1e-15);
        assert!((cyl.signed_distance(&Vector3::new(2.0, 0.0, 2.0)) - 2f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn segment_rejects_a_cutting_plane_outside_the_wheel() {
        assert!(WheelSegment::new(-0.15, 0.15, -0.31, 2e-3).is_err());
        assert!(WheelSegment::new(-0.15, 0.15, -5e-3, 0.0).is_err());
        assert!(Cylinder::new(-1.0, 1.0).is_err());
    }
}
