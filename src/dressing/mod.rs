//! Dressing: the surface topography of the wheel (paper Section 3.3, Eqs. 1-4, 12-14, Figs.
//! 6-7; MODEL.md section 5).
//!
//! In order: levelling at the dressed diameter d_s, release of the poorly anchored grains
//! (bond fracture, Malkin's Eq. 3), the radial depth of each remaining grit's peak (dresser
//! helix, Eq. 13, plus grain fracture, Eq. 14) and its cutting-edge sharpness radius.

use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::body::Body;
use crate::error::{Error, Result};
use crate::geometry::WheelFrame;
use crate::parameters::field::{BOND_FRACTURE_DEPTH, MEASURED_GRAIN_DENSITY};
use crate::parameters::{ContactParameters, DressingParameters, FractureAmplitudeRule};

/// Random stream of the dressing (the packing uses stream 0 of the same seed).
const DRESSING_STREAM: u64 = 7;

/// One surface grit: a remaining intercepted element and its single cutting edge.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Grit {
    /// Index of the element in the body.
    pub element: u32,
    /// Peak position in the undeformed, unspun wheel [m].
    pub peak: Vector3<f64>,
    /// r_p: peak position relative to the element centre [m]; it moves and turns with the
    /// element (Eq. 15).
    pub peak_offset: Vector3<f64>,
    /// y_p: radial depth of the peak below the levelled cylinder d_s (Eq. 12) [m].
    pub depth: f64,
    /// rho_s: radius of the spherical cutting edge [m].
    pub sharpness: f64,
}

/// What dressing did to one wheel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DressingOutcome {
    /// The surface grits, in element order.
    pub grits: Vec<Grit>,
    /// Elements removed by levelling (centre outside the d_s cylinder).
    pub levelled: usize,
    /// Intercepted elements released by bond fracture.
    pub released: usize,
    /// Elements removed afterwards because no beam chain tied them to the cutting plane.
    pub floating: usize,
    /// d_b used [m] (0 when none).
    pub bond_fracture_depth: f64,
    /// A_d: intersection of the diamond and one grain [m^2].
    pub intersection_area: f64,
    /// u_d used [-].
    pub overlap: f64,
    /// h_f: amplitude of the fracture term (Eq. 2, read as `fracture_rule`) [m].
    pub fracture_amplitude: f64,
}

/// u_d: the dressing overlap, given or b_d / f_d (paper Table 1: 1, 2, 4) [-].
pub fn overlap(params: &DressingParameters) -> f64 {
    params.overlap.unwrap_or(params.width / params.feed)
}

/// A_d: the area of the dresser's engaged cross-section (a circular segment of radius rho_d
/// cut at depth a_d, no wider than b_d) that falls within the axial extent of one grain of
/// diameter d_g centred on the dresser path [m^2]:
/// A_d = integral over |x| <= min(d_g, b_d)/2 of max(0, sqrt(rho_d^2 - x^2) - (rho_d - a_d)) dx.
pub(crate) fn intersection_area(tip_radius: f64, width: f64, depth: f64, grain_diameter: f64) -> f64 {
    let half = 0.5 * grain_diameter.min(width);
    // The engaged chord: sqrt(rho_d^2 - x^2) >= rho_d - a_d.
    let chord_half = (tip_radius * tip_radius - (tip_radius - depth).powi(2)).max(0.0).sqrt();
    let x1 = half.min(chord_half);
    // Closed form of the integral of sqrt(rho^2 - x^2) from -x1 to x1.
    let rho2 = tip_radius * tip_radius;
    let circle = x1 * (rho2 - x1 * x1).sqrt() + rho2 * (x1 / tip_radius).asin();
    circle - 2.0 * x1 * (tip_radius - depth)
}

/// h_f: amplitude of the grain-fracture term (Chen and Rowe, paper Eq. 2) [m].
pub(crate) fn fracture_amplitude(rule: FractureAmplitudeRule, area: f64, overlap: f64, feed: f64) -> f64 {
    match rule {
        FractureAmplitudeRule::AsPrinted => area * overlap / (4.0 * feed),
        FractureAmplitudeRule::OverlapDivides => area / (4.0 * feed * overlap),
    }
}

/// y_d: the depth cut by the dresser helix at axial position x (paper Eq. 13, with the
/// dresser centre at height y_c = rho_d - a_d, so that the cut is a_d on the dresser path and
/// shallower between passes) [m]. `phi` is the angular position of the grain, used for the
/// helix shift f_d phi / (2 pi) when `helix_shift` is set.
pub(crate) fn helix_depth(x: f64, phi: f64, params: &DressingParameters) -> f64 {
    let shift = if params.helix_shift { params.feed * phi / (2.0 * std::f64::consts::PI) } else { 0.0 };
    let centre = ((x - shift) / params.feed).round() * params.feed + shift;
    let dx = x - centre;
    let rho = params.tip_radius;
    (rho * rho - dx * dx).max(0.0).sqrt() - (rho - params.depth)
}

/// G_o: theoretical static grain density of a plane cut through the wheel (Eq. 4) [1/m^2].
pub fn theoretical_grain_density(volume_fraction: f64, grain_diameter: f64) -> f64 {
    6.0 * volume_fraction / (std::f64::consts::PI * grain_diameter * grain_diameter)
}

/// G = G_o (1 - d_b / d_g): the static grain density that bond fracture leaves (Malkin,
/// Eq. 3, with Eq. 4's G_o) [1/m^2].
pub fn retained_grain_density(volume_fraction: f64, grain_diameter: f64, bond_fracture_depth: f64) -> f64 {
    theoretical_grain_density(volume_fraction, grain_diameter) * (1.0 - bond_fracture_depth / grain_diameter)
}

/// d_b used for a wheel: given, or derived from a measured G_dyn through Eq. 3,
/// d_b = d_g (1 - G_dyn / G_o); `None` when neither is given [m].
pub fn bond_fracture_depth(
    params: &DressingParameters,
    grain_diameter: f64,
    volume_fraction: f64,
) -> Result<Option<f64>> {
    if let Some(d_b) = params.bond_fracture_depth {
        if !(d_b.is_finite() && d_b >= 0.0 && d_b < grain_diameter) {
            return Err(BOND_FRACTURE_DEPTH.error(d_b, format!("0 <= value < d_g = {grain_diameter}")));
        }
        return Ok(Some(d_b));
    }
    if let Some(g_dyn) = params.measured_grain_density {
        let g_o = theoretical_grain_density(volume_fraction, grain_diameter);
        if !(g_dyn.is_finite() && g_dyn > 0.0 && g_dyn <= g_o) {
            return Err(MEASURED_GRAIN_DENSITY.error(g_dyn, format!("0 < value <= G_o = {g_o}")));
        }
        return Ok(Some(grain_diameter * (1.0 - g_dyn / g_o)));
    }
    Ok(None)
}

/// Dresses `body`: levels it at `frame.radius`, releases the grains bond fracture pulls out,
/// drops what no longer hangs on the cutting plane, and gives every remaining intercepted
/// element its peak. Elements are removed from `body`; grit indices refer to the new body.
///
/// Bond-fracture reading (MODEL.md section 5): an intercepted element is released when the
/// part of it inside the d_s cylinder, measured radially (R - rho_i + R_i), is shorter than
/// d_b. With every element whose centre lies outside already levelled away, this keeps
/// G_o (d_g - d_b) / d_g grains per unit area (Eq. 3) whenever d_b >= d_g / 2 (every case of
/// paper Table 1).
#[allow(clippy::too_many_arguments)]
pub(crate) fn dress(
    body: &mut Body,
    frame: WheelFrame,
    params: &DressingParameters,
    contact: &ContactParameters,
    grain_diameter: f64,
    volume_fraction: f64,
    seed: u64,
) -> Result<DressingOutcome> {
    let d_b = bond_fracture_depth(params, grain_diameter, volume_fraction)?.unwrap_or(0.0);
    let rho_s = contact.sharpness_radius.ok_or_else(|| Error::unresolved("contact.sharpness_radius"))?;
    let u_d = overlap(params);
    let area = intersection_area(params.tip_radius, params.width, params.depth, grain_diameter);
    let h_f = fracture_amplitude(params.fracture_rule, area, u_d, params.feed);

    let n = body.len();
    let mut keep = vec![true; n];
    let mut intercepted = vec![false; n];
    let (mut levelled, mut released) = (0, 0);
    for i in 0..n {
        let rho = frame.radial_distance(&body.positions[i]);
        let radius = body.radii[i];
        if rho > frame.radius {
            keep[i] = false;
            levelled += 1;
        } else if rho + radius > frame.radius {
            let inside = frame.radius - rho + radius;
            if inside < d_b {
                keep[i] = false;
                released += 1;
            } else {
                intercepted[i] = true;
            }
        }
    }
    let map = body.retain(&keep);
    let mut surface: Vec<bool> = vec![false; body.len()];
    for (old, new) in map.iter().enumerate() {
        if let Some(new) = new {
            surface[*new as usize] = intercepted[old];
        }
    }
    let before = body.len();
    let map = body.remove_floating();
    let floating = before - body.len();
    let mut is_surface = vec![false; body.len()];
    for (old, new) in map.iter().enumerate() {
        if let Some(new) = new {
            is_surface[*new as usize] = surface[old];
        }
    }

    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(DRESSING_STREAM);
    let mut grits = Vec::new();
    for (i, _) in is_surface.iter().enumerate().filter(|(_, &s)| s) {
        let centre = body.positions[i];
        let phi = frame.angle(&centre);
        let fracture: f64 = rng.random::<f64>();
        let scatter: f64 = standard_normal(&mut rng);
        let depth = helix_depth(centre.x, phi, params) + h_f * fracture;
        let direction = frame.radial_direction(&centre);
        let axis = Vector3::new(centre.x, frame.centre_y, 0.0);
        let peak = axis + direction * (frame.radius - depth);
        let sharpness = (rho_s + contact.sharpness_std * scatter).max(0.1 * rho_s);
        grits.push(Grit { element: i as u32, peak, peak_offset: peak - centre, depth, sharpness });
    }
    Ok(DressingOutcome {
        grits,
        levelled,
        released,
        floating,
        bond_fracture_depth: d_b,
        intersection_area: area,
        overlap: u_d,
        fracture_amplitude: h_f,
    })
}

/// A standard normal deviate (Box-Muller; both draws are always taken so that the stream
/// does not depend on the value).
fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.random::<f64>().max(f64::MIN_POSITIVE);
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// Bearing ratio (paper Fig. 13): for each depth y of `depths`, the fraction of grits whose
/// peak lies within y of the outermost peak [-].
pub fn bearing_ratio(grits: &[Grit], depths: &[f64]) -> Vec<f64> {
    if grits.is_empty() {
        return vec![0.0; depths.len()];
    }
    let top = grits.iter().map(|g| g.depth).fold(f64::INFINITY, f64::min);
    depths
        .iter()
        .map(|&y| grits.iter().filter(|g| g.depth - top <= y).count() as f64 / grits.len() as f64)
        .collect()
}

/// Static surface grain density: grits per unit area of the d_s cylinder, counted over the
/// arc |z| <= `half_length` of a slice `width` wide [1/m^2].
pub fn surface_density(grits: &[Grit], frame: WheelFrame, width: f64, half_length: f64) -> f64 {
    let count = grits.iter().filter(|g| g.peak.z.abs() <= half_length).count();
    let arc = 2.0 * frame.radius * (half_length / frame.radius).asin();
    count as f64 / (arc * width)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parameters::DressingParameters;

    #[test]
    fn helix_cut_is_the_dressing_depth_on_the_dresser_path_and_shallower_between() {
        let p = DressingParameters { helix_shift: false, feed: 0.8e-3, ..Default::default() };
        assert!((helix_depth(1.6e-3, 0.0, &p) - 20e-6).abs() < 1e-12);
        // Half-way between passes: sqrt(4.06^2 - 0.4^2) - 4.04 mm = 0.2475 um.
        let between = helix_depth(2.0e-3, 0.0, &p);
        let expected = ((4.06e-3f64).powi(2) - (0.4e-3f64).powi(2)).sqrt() - 4.04e-3;
        assert!((between - expected).abs() < 1e-15);
        assert!((between - 0.2475e-6).abs() < 0.001e-6, "{between}");
    }

    #[test]
    fn helix_shift_moves_the_dresser_path_by_one_feed_per_revolution() {
        let p = DressingParameters { helix_shift: true, feed: 0.4e-3, ..Default::default() };
        let phi = std::f64::consts::PI / 2.0; // a quarter turn: shift f_d / 4
        assert!((helix_depth(0.1e-3, phi, &p) - 20e-6).abs() < 1e-12);
    }

    #[test]
    fn intersection_area_of_a_flat_dresser_is_depth_times_grain_width() {
        // rho_d huge: the segment is flat, A_d -> a_d d_g (to within d_g^3 / (24 rho_d)).
        let a = intersection_area(1e3, 1e-3, 20e-6, 0.33e-3);
        assert!((a / (20e-6 * 0.33e-3) - 1.0).abs() < 1e-6, "{a}");
        // Paper dresser: a_d d_g - d_g^3 / (24 rho_d) to first order.
        let a = intersection_area(4.06e-3, 0.8e-3, 20e-6, 0.33e-3);
        let approx = 20e-6 * 0.33e-3 - (0.33e-3f64).powi(3) / (24.0 * 4.06e-3);
        assert!((a / approx - 1.0).abs() < 1e-3, "{a} vs {approx}");
    }

    #[test]
    fn eq2_as_printed_grows_with_overlap_and_the_other_reading_does_not() {
        let a = 6.2e-9;
        let coarse = fracture_amplitude(FractureAmplitudeRule::AsPrinted, a, 1.0, 0.8e-3);
        let fine = fracture_amplitude(FractureAmplitudeRule::AsPrinted, a, 4.0, 0.2e-3);
        assert!((fine / coarse - 16.0).abs() < 1e-12);
        let coarse = fracture_amplitude(FractureAmplitudeRule::OverlapDivides, a, 1.0, 0.8e-3);
        let fine = fracture_amplitude(FractureAmplitudeRule::OverlapDivides, a, 4.0, 0.2e-3);
        assert!((fine / coarse - 1.0).abs() < 1e-12);
    }

    #[test]
    fn eq3_gives_the_bond_fracture_depth_of_a_measured_grain_density() {
        let d_g = 15.2e-3 / 46.0;
        let g_o = theoretical_grain_density(0.48, d_g);
        let p = DressingParameters {
            bond_fracture_depth: None,
            measured_grain_density: Some(0.25 * g_o),
            ..Default::default()
        };
        let d_b = bond_fracture_depth(&p, d_g, 0.48).unwrap().unwrap();
        assert!((d_b - 0.75 * d_g).abs() < 1e-15);
    }

    #[test]
    fn bond_fracture_depth_not_below_the_grain_size_is_an_error() {
        let p = DressingParameters { bond_fracture_depth: Some(0.4e-3), ..Default::default() };
        let err = bond_fracture_depth(&p, 0.33e-3, 0.48).unwrap_err();
        assert!(err.to_string().contains("bond_fracture_depth_m"), "{err}");
    }

    #[test]
    fn bearing_ratio_counts_grits_from_the_outermost_peak() {
        let grit = |depth| Grit {
            element: 0,
            peak: Vector3::zeros(),
            peak_offset: Vector3::zeros(),
            depth,
            sharpness: 29e-6,
        };
        let grits = [grit(5e-6), grit(7e-6), grit(15e-6), grit(30e-6)];
        let ratio = bearing_ratio(&grits, &[0.0, 2e-6, 10e-6, 25e-6]);
        assert_eq!(ratio, vec![0.25, 0.5, 0.75, 1.0]);
    }
}
