//! Numerical sintering (paper Section 3.1, ref. [21]; MODEL.md Section 3): a dense, random,
//! homogeneous and isotropic packing of polydisperse spheres, its bonds and the shrink of
//! Eq. 11.
//!
//! Algorithm. The final diameters d_i are drawn uniform on [d_g - mu_g, d_g + mu_g] (Eq. 7,
//! stratified: one draw per 1/N quantile slot, which keeps the size histogram exact, then
//! shuffled). The packing box is the region's bounding box grown by `margin` in every non-periodic direction
//! (in x it is exactly the region's period when [`Region::periodic_x`] is set), and it is
//! *triply periodic*: there is no wall, so no layering and no density or fabric bias near the
//! box faces; the region is then cut out of this homogeneous packing, so all its faces are
//! free surfaces. (This costs more elements than packing the region grown by `margin` inside a
//! wall, 1.7x for the wheel slice, but a wall's layering would bias V_g by about 1-2% in a
//! slice only ~17 grains high.) N = V_g x (box volume) / E[pi d^3 / 6], centres uniform at
//! random in the box.
//! Spheres of diameter s d_i repel harmonically when they overlap; the overlap energy is
//! minimised with FIRE (neighbours from a Verlet list on a cell grid). The first relaxation
//! quenches the random centres at a nominal fraction of 0.70 (over-jammed, which converges
//! fast); s is then corrected by secant steps on the relaxed mean relative overlap m(s)
//! until the relaxed packing has m = `JAMMING_OVERLAP` = 0.5% +- 15%: just above the jamming
//! point of a frictionless random packing (nominal fraction about 0.655), where the
//! coordination is about 6. Relaxations far from the target stop at a looser force tolerance.
//! Pairs whose gap is below tol (R_i + R_j) in this dense state (overlapping ones included) are
//! bonded, except pairs across a period. Elements whose centre lies in the region are kept;
//! final radius = d_i / 2 = dense radius x r, r = 1/s (Eq. 11: r = d_g / d_DE with d_g the mean
//! of the drawn sizes). Centres do not move, so the kept volume fraction is V_g.
//! Kept elements are sorted by (z, y, x), which gives the long thin wheel slice a small
//! bandwidth. Everything is sequential and seeded (ChaCha8): bit-identical for a seed.

pub mod cache;
mod relax;
mod statistics;
#[cfg(test)]
mod tests;

use nalgebra::Vector3;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{Error, Result};
use crate::geometry::Region;
use relax::SoftSpheres;

pub use statistics::{
    coordination, fabric_eigenvalues, mean_diameter, sub_region_volume_fractions, volume_fraction,
    PackingReport,
};

/// Mean relative overlap (overlap / (R_i + R_j) over touching pairs) of the relaxed dense
/// packing that defines "jammed".
pub(crate) const JAMMING_OVERLAP: f64 = 0.005;

/// Largest volume fraction accepted (random close packing of spheres).
pub(crate) const MAX_VOLUME_FRACTION: f64 = 0.64;

/// Nominal packing fraction of the first relaxation.
const START_FRACTION: f64 = 0.70;
/// Relative tolerance on the jamming overlap.
const OVERLAP_TOLERANCE: f64 = 0.15;
/// Rms force below which a relaxation is converged [mean diameters, unit stiffness].
const FORCE_TOLERANCE: f64 = 0.05 * JAMMING_OVERLAP;
/// Rms force tolerance of the first quench, relative to [`FORCE_TOLERANCE`].
const QUENCH_TOLERANCE_FACTOR: f64 = 4.0;
/// FIRE steps per relaxation at most.
const MAX_RELAX_STEPS: usize = 4000;
/// Growth/relaxation cycles at most.
const MAX_CYCLES: usize = 200;
/// Growth step of s while the relaxed packing has no overlap.
const FREE_GROWTH: f64 = 0.01;
/// Largest relative change of s per cycle once the packing has overlaps.
const MAX_STEP: f64 = 0.02;

/// Grain size distribution: diameters uniform on [d_g - mu_g, d_g + mu_g] (Eq. 7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GrainSizes {
    /// Mean grain diameter d_g [m] (Eq. 6).
    pub mean_diameter: f64,
    /// Half range mu_g [m] (Eq. 7), 0 <= mu_g < d_g.
    pub half_range: f64,
}

impl GrainSizes {
    /// E[d^3] of the uniform distribution [m^3]: d_g^3 + d_g mu_g^2.
    pub(crate) fn mean_cubed_diameter(&self) -> f64 {
        let (d, mu) = (self.mean_diameter, self.half_range);
        d * d * d + d * mu * mu
    }

    /// Mean grain volume E[pi d^3 / 6] [m^3] (Eq. 10's v_g for a polydisperse mix).
    pub(crate) fn mean_grain_volume(&self) -> f64 {
        std::f64::consts::PI / 6.0 * self.mean_cubed_diameter()
    }
}

/// Inputs of [`sinter`].
pub struct SinteringRequest<'a> {
    /// The domain to fill.
    pub region: &'a dyn Region,
    /// Grain sizes of the final model.
    pub sizes: GrainSizes,
    /// Volume fraction V_g of the final model (Eq. 8), 0 < V_g < 0.64.
    pub volume_fraction: f64,
    /// Growth of the packing box beyond the region's bounding box in non-periodic directions
    /// [m] (e.g. 1.5 d_g), >= 0.
    pub margin: f64,
    /// Pairs whose gap in the dense packing is below tol (R_i + R_j) are bonded (e.g. 0.01).
    pub bond_tolerance: f64,
    /// Seed of the random packing.
    pub seed: u64,
}

/// The sintered body.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Packing {
    /// Centres of the kept elements (signed distance <= 0) [m], sorted by (z, y, x).
    pub positions: Vec<Vector3<f64>>,
    /// Final radii after the shrink of Eq. 11 [m] (mean diameter = d_g).
    pub radii: Vec<f64>,
    /// Pairs touching in the dense packing, both ends kept, none across a period; i < j, sorted.
    pub bonds: Vec<[u32; 2]>,
    /// Nominal packing fraction of the box reached before the shrink (overlaps counted twice).
    pub dense_volume_fraction: f64,
    /// r = d_g / d_DE (Eq. 11) = 1 / s.
    pub shrink_factor: f64,
}

fn check_request(request: &SinteringRequest) -> Result<()> {
    let GrainSizes { mean_diameter: d, half_range: mu } = request.sizes;
    if !(d.is_finite() && d > 0.0) {
        return Err(Error::out_of_range("mean_grain_diameter_m", d, "0 < value < inf"));
    }
    if !(mu.is_finite() && mu >= 0.0 && mu < d) {
        return Err(Error::out_of_range(
            "grain_size_half_range_m",
            mu,
            format!("0 <= value < mean_grain_diameter_m = {d}"),
        ));
    }
    let vg = request.volume_fraction;
    if !(vg.is_finite() && vg > 0.0 && vg < MAX_VOLUME_FRACTION) {
        return Err(Error::out_of_range("volume_fraction", vg, format!("0 < value < {MAX_VOLUME_FRACTION}")));
    }
    if !(request.margin.is_finite() && request.margin >= 0.0) {
        return Err(Error::out_of_range("margin_m", request.margin, "0 <= value < inf"));
    }
    let tol = request.bond_tolerance;
    if !(tol.is_finite() && (0.0..=0.2).contains(&tol)) {
        return Err(Error::out_of_range("bond_tolerance", tol, "0 <= value <= 0.2"));
    }
    let volume = request.region.volume();
    let grain = request.sizes.mean_grain_volume();
    if !(volume.is_finite() && volume * vg >= grain) {
        return Err(Error::out_of_range(
            "region_volume_m3",
            volume,
            format!("value >= one grain / V_g = {}", grain / vg),
        ));
    }
    Ok(())
}

/// The periodic packing box (low corner, lengths) [m].
fn packing_box(request: &SinteringRequest) -> Result<(Vector3<f64>, Vector3<f64>)> {
    let (mut lo, mut hi) = request.region.bounding_box();
    let centre_x = 0.5 * (lo.x + hi.x);
    for k in 0..3 {
        lo[k] -= request.margin;
        hi[k] += request.margin;
    }
    if let Some(period) = request.region.periodic_x() {
        if !(period.is_finite() && period > 0.0) {
            return Err(Error::out_of_range("periodic_x_m", period, "0 < value < inf"));
        }
        let centre = centre_x;
        lo.x = centre - 0.5 * period;
        hi.x = centre + 0.5 * period;
    }
    let len = hi - lo;
    // Min-image needs every box side longer than two interaction ranges (about 1.5 d_max
    // at jamming, plus the neighbour-list skin).
    let d_max = request.sizes.mean_diameter + request.sizes.half_range;
    let min_side = 2.0 * (1.5 * d_max + relax_skin(request));
    for k in 0..3 {
        if !(len[k].is_finite() && len[k] > min_side) {
            return Err(Error::out_of_range(
                ["region_size_x_m", "region_size_y_m", "region_size_z_m"][k],
                len[k],
                format!("value > {min_side} (packing box side, margin included)"),
            ));
        }
    }
    Ok((lo, len))
}

fn relax_skin(request: &SinteringRequest) -> f64 {
    0.3 * request.sizes.mean_diameter
}

/// Builds the packing, its bonds and the shrunk radii (see the module doc).
pub(crate) fn sinter(request: &SinteringRequest) -> Result<Packing> {
    check_request(request)?;
    let (lo, len) = packing_box(request)?;
    let sizes = request.sizes;
    let unit = sizes.mean_diameter;
    let box_volume = len.x * len.y * len.z;
    let n = (request.volume_fraction * box_volume / sizes.mean_grain_volume()).round() as usize;
    if n > u32::MAX as usize / 2 {
        return Err(Error::out_of_range("element_count", n as f64, "value < 2^31"));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(request.seed);
    // Stratified uniform diameters (positions are independent, so their order is irrelevant).
    let lo_d = sizes.mean_diameter - sizes.half_range;
    let span_d = 2.0 * sizes.half_range;
    let mut diameters: Vec<f64> =
        (0..n).map(|k| lo_d + span_d * (k as f64 + rng.random::<f64>()) / n as f64).collect();
    diameters.shuffle(&mut rng);
    let box_len = [len.x / unit, len.y / unit, len.z / unit];
    let mut positions: Vec<[f64; 3]> =
        (0..n).map(|_| std::array::from_fn(|k| box_len[k] * rng.random::<f64>())).collect();
    // Memory order along the space (cells of 2 mean diameters, z slowest) keeps the pair loop
    // cache-friendly; the order is deterministic.
    let cell_key = |p: &[f64; 3]| -> [u64; 3] { [p[2] as u64 / 2, p[1] as u64 / 2, p[0] as u64 / 2] };
    positions.sort_by(|a, b| cell_key(a).cmp(&cell_key(b)).then(a[2].total_cmp(&b[2])));
    let base_radius: Vec<f64> = diameters.iter().map(|d| 0.5 * d / unit).collect();
    let mut spheres = SoftSpheres::new(positions, base_radius, box_len);

    let solid_fraction =
        diameters.iter().map(|d| d * d * d).sum::<f64>() * std::f64::consts::PI / 6.0 / box_volume;
    let mut scale = (START_FRACTION / solid_fraction).cbrt();
    let mut jammed = false;
    // Last relaxed (s, mean overlap) with overlaps, for a secant step on m(s).
    let mut previous: Option<(f64, f64)> = None;
    let mut previous_overlap: Option<f64> = None;
    for _ in 0..MAX_CYCLES {
        // Relaxations far from the target overlap only need to get near their minimum.
        let distance = previous_overlap.map_or(f64::INFINITY, |m| (m / JAMMING_OVERLAP - 1.0).abs());
        let tolerance = FORCE_TOLERANCE * (10.0 * distance).clamp(1.0, QUENCH_TOLERANCE_FACTOR);
        let relaxed = spheres.relax(scale, tolerance, MAX_RELAX_STEPS);
        let m = relaxed.mean_overlap;
        previous_overlap = Some(m);
        if tolerance <= FORCE_TOLERANCE
            && relaxed.converged
            && (m - JAMMING_OVERLAP).abs() <= OVERLAP_TOLERANCE * JAMMING_OVERLAP
        {
            jammed = true;
            break;
        }
        // Above jamming the relaxed overlap grows about linearly with s, m ~ s / s_J - 1.
        let slope = match previous {
            Some((s0, m0)) if m > 0.0 && scale != s0 && (m - m0) / (scale - s0) > 0.0 => {
                (m - m0) / (scale - s0)
            }
            _ => 1.0 / scale,
        };
        let step = if relaxed.contacts == 0 {
            FREE_GROWTH
        } else {
            ((JAMMING_OVERLAP - m) / slope / scale).clamp(-MAX_STEP, MAX_STEP)
        };
        if m > 0.0 {
            previous = Some((scale, m));
        }
        scale *= 1.0 + step;
    }
    if !jammed {
        return Err(Error::Solver(format!(
            "packing did not reach the jamming overlap {JAMMING_OVERLAP} in {MAX_CYCLES} cycles"
        )));
    }

    // Bonds in the dense state.
    let tol = request.bond_tolerance;
    let mut candidates = Vec::new();
    spheres.collect_pairs(scale, 1.0 + tol, 0.0, &mut candidates);
    let wrapped: Vec<[f64; 3]> = (0..n).map(|i| spheres.wrapped(i)).collect();
    let world: Vec<Vector3<f64>> =
        wrapped.iter().map(|u| lo + Vector3::new(u[0], u[1], u[2]) * unit).collect();
    let keep: Vec<bool> = world.iter().map(|p| request.region.signed_distance(p) <= 0.0).collect();
    let mut order: Vec<usize> = (0..n).filter(|&i| keep[i]).collect();
    order.sort_by(|&a, &b| {
        let (p, q) = (&world[a], &world[b]);
        p.z.total_cmp(&q.z).then(p.y.total_cmp(&q.y)).then(p.x.total_cmp(&q.x)).then(a.cmp(&b))
    });
    let mut new_index = vec![u32::MAX; n];
    for (k, &i) in order.iter().enumerate() {
        new_index[i] = k as u32;
    }
    let mut bonds: Vec<[u32; 2]> = candidates
        .iter()
        .filter_map(|&[i, j]| {
            let (a, b) = (new_index[i as usize], new_index[j as usize]);
            if a == u32::MAX || b == u32::MAX {
                return None;
            }
            let (ui, uj) = (wrapped[i as usize], wrapped[j as usize]);
            // A pair whose direct separation is not the minimum image lies across a period.
            let across = (0..3).any(|k| (uj[k] - ui[k]).abs() > 0.5 * box_len[k]);
            (!across).then_some(if a < b { [a, b] } else { [b, a] })
        })
        .collect();
    bonds.sort_unstable();

    let dense_volume_fraction = solid_fraction * scale.powi(3);
    Ok(Packing {
        positions: order.iter().map(|&i| world[i]).collect(),
        radii: order.iter().map(|&i| 0.5 * diameters[i]).collect(),
        bonds,
        dense_volume_fraction,
        shrink_factor: 1.0 / scale,
    })
}
