//! Build: one wheel from its parameters and seed to a dressed body (packing through the disk
//! cache, calibration lookup, dressing), and the body report.

use std::time::Instant;

use nalgebra::Vector3;
use serde::Serialize;

use super::IntoValid;
use crate::body::{BeamMaterial, Body};
use crate::calibration;
use crate::dressing::{self, DressingOutcome};
use crate::error::{check_positive, Error, Result};
use crate::geometry::{Slice, WheelSegment};
use crate::packing::{self, GrainSizes, SinteringRequest};
use crate::parameters::ModelParameters;
use crate::wheel::properties::WheelProperties;

/// The body report of one wheel (`grindcontact wheel`): what the packing built.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BodyReport {
    /// Wheel designation.
    pub designation: String,
    /// Seed of this wheel.
    pub seed: u64,
    /// N_DE: elements of the wheel body within the d_s cylinder, before bond-fracture release.
    pub n_elements: usize,
    /// Length along z of the modelled slice [mm] (the chord, or less when it is cut).
    pub slice_length_mm: f64,
    /// N_DE scaled to the whole chord (n_elements times the whole segment's volume over the
    /// modelled one): the figure to hold against the paper's N_DE [-].
    pub n_elements_whole_chord: f64,
    /// Elements packed, the margins included.
    pub n_elements_packed: usize,
    /// V_g of the built body in the segment [-].
    pub volume_fraction: f64,
    /// V_g asked for (Eq. 8) [-].
    pub volume_fraction_target: f64,
    /// Mean grain diameter of the body [mm].
    pub mean_diameter_mm: f64,
    /// d_g asked for (Eq. 6) [mm].
    pub mean_diameter_target_mm: f64,
    /// Smallest and largest grain diameter [mm].
    pub diameter_range_mm: [f64; 2],
    /// Mean coordination number (beams per element) [-].
    pub coordination: f64,
    /// Eigenvalues of the fabric tensor of the bond directions [-].
    pub fabric_eigenvalues: [f64; 3],
    /// Volume fractions of the 8 equal sub-regions [-].
    pub sub_region_volume_fractions: [f64; 8],
    /// Largest |V_g,k / mean - 1| over the sub-regions [-].
    pub sub_region_spread: f64,
    /// Beams of the body.
    pub n_beams: usize,
    /// Packing fraction of the dense packing before the shrink [-].
    pub dense_volume_fraction: f64,
    /// r = d_g / d_DE (Eq. 11) [-].
    pub shrink_factor: f64,
    /// r_mu used [-].
    pub beam_radius_ratio: f64,
    /// E_mu used [GPa].
    pub beam_modulus_gpa: f64,
    /// E_s the beams were calibrated to [GPa].
    pub young_modulus_gpa: f64,
    /// Packing and bonding time [s].
    pub build_s: f64,
}

/// Wall times of the stages of one wheel's build [s] (`grindcontact bench`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct BuildTimes {
    /// Packing and bonding.
    pub pack_s: f64,
    /// Calibration table lookup.
    pub lookup_s: f64,
    /// Body from the bonded spheres, dressing, masses.
    pub dress_s: f64,
    /// Assembly, ordering and numeric factorisation of K (window last), the probe of the
    /// factor's error (and the factorisation again in double precision when it says so),
    /// trailing block.
    pub factor_s: f64,
    /// Spun state (one refined solve).
    pub spin_s: f64,
    /// Compliance columns of the window grits from the trailing block.
    pub window_s: f64,
    /// Whether the packing was read from the disk cache (`pack_s` is then the read).
    pub packing_from_cache: bool,
    /// Whether the factorisation's products (spun state, window columns) were read from the
    /// cache of built wheels (`factor_s` is then the read; `spin_s` and `window_s` are 0).
    pub model_from_cache: bool,
}

/// A packed and bonded wheel body, before calibration and dressing: what the dressings of one
/// wheel and seed share (the packing depends on the designation, the geometry, the packing
/// parameters and the seed only).
#[derive(Debug, Clone)]
pub struct PackedWheel {
    /// Seed of this wheel.
    pub seed: u64,
    /// Bulk properties from the designation.
    pub properties: WheelProperties,
    /// The slice.
    pub slice: Slice,
    /// The sintered, bonded elements.
    pub packing: packing::Packing,
    /// Wall time of the packing and bonding, or of reading it from the cache [s].
    pub build_s: f64,
    /// Whether the packing was read from the cache.
    pub from_cache: bool,
    /// The parameters the packing was made from.
    inputs: (
        crate::parameters::WheelParameters,
        crate::parameters::GeometryParameters,
        crate::parameters::PackingParameters,
    ),
}

impl PackedWheel {
    /// Packs and bonds wheel number `seed` of `parameters` (MODEL.md section 3).
    pub fn pack(parameters: &impl IntoValid, seed: u64) -> Result<Self> {
        let parameters = &*parameters.valid()?;
        let properties = WheelProperties::from_parameters(&parameters.wheel)?;
        let d_g = properties.mean_grain_diameter;
        let slice = Slice::new(parameters, d_g)?;
        let pack = &parameters.packing;

        // The undressed wheel: one grain beyond d_s / 2 (MODEL.md section 3).
        let start = Instant::now();
        let region = slice.region(d_g);
        let request = SinteringRequest {
            region: &region,
            sizes: GrainSizes { mean_diameter: d_g, half_range: properties.grain_size_half_range },
            volume_fraction: properties.volume_fraction,
            margin: pack.margin_in_grains * d_g,
            bond_tolerance: pack.bond_tolerance,
            seed,
        };
        // The cache gives the packing that sintering would give, bit for bit, or nothing.
        let cache = match crate::cache::CacheLocation::resolve(&pack.cache)? {
            crate::cache::CacheLocation::Directory(d) => Some((d, packing::cache::key(&region, &request))),
            crate::cache::CacheLocation::Off => None,
        };
        let cached = cache.as_ref().and_then(|(dir, key)| packing::cache::load(dir, key));
        let from_cache = cached.is_some();
        let packing = match cached {
            Some(p) => p,
            None => {
                let p = packing::sinter(&request)?;
                if let Some((dir, key)) = &cache {
                    // A cache that cannot be written costs the next build its packing again.
                    let _ = packing::cache::store(dir, key, &p);
                }
                p
            }
        };
        let build_s = start.elapsed().as_secs_f64();
        let mut packing_inputs = parameters.packing.clone();
        packing_inputs.cache.clear();
        let inputs = (parameters.wheel.clone(), parameters.geometry.clone(), packing_inputs);
        Ok(Self { seed, properties, slice, packing, build_s, from_cache, inputs })
    }

    /// Whether `parameters` ask for this packing (same designation, geometry and packing
    /// parameters but the cache location; the dressing, process and contact may differ).
    pub(crate) fn serves(&self, parameters: &ModelParameters) -> bool {
        let same_packing = self.inputs.2.seed == parameters.packing.seed
            && self.inputs.2.margin_in_grains == parameters.packing.margin_in_grains
            && self.inputs.2.bond_tolerance == parameters.packing.bond_tolerance;
        self.inputs.0 == parameters.wheel && self.inputs.1 == parameters.geometry && same_packing
    }
}

/// A wheel body dressed and ready to be factorised: the stages before the solvers.
#[derive(Debug, Clone)]
pub struct DressedWheel {
    /// Bulk properties from the designation.
    pub properties: WheelProperties,
    /// The slice.
    pub slice: Slice,
    /// The dressed body.
    pub body: Body,
    /// What dressing did, with the surface grits.
    pub dressing: DressingOutcome,
    /// What the packing built.
    pub report: BodyReport,
    /// Wall times of the stages so far.
    pub times: BuildTimes,
}

impl DressedWheel {
    /// Packs, bonds, calibrates and dresses wheel number `seed` of `parameters`.
    pub fn build(parameters: &impl IntoValid, seed: u64) -> Result<Self> {
        let parameters = &*parameters.valid()?;
        Self::from_packing(parameters, &PackedWheel::pack(parameters, seed)?)
    }

    /// Calibrates and dresses a packed wheel with the dressing of `parameters`; an error when
    /// the packing was made from other wheel, geometry or packing parameters.
    pub fn from_packing(parameters: &impl IntoValid, packed: &PackedWheel) -> Result<Self> {
        let parameters = &*parameters.valid()?;
        if !packed.serves(parameters) {
            return Err(Error::Usage(
                "the packing was made from other wheel, geometry or packing parameters".into(),
            ));
        }
        let PackedWheel { seed, properties, slice, packing: ref packed, build_s, from_cache, .. } = *packed;
        let d_g = properties.mean_grain_diameter;
        let start = Instant::now();
        let beams = calibration::lookup(properties.volume_fraction, properties.poisson_ratio)?;
        let lookup_s = start.elapsed().as_secs_f64();
        let start = Instant::now();
        let material = BeamMaterial {
            young_modulus: beams.modulus_ratio * properties.young_modulus,
            poisson_ratio: properties.poisson_ratio,
        };
        let cut_plane = -slice.height;
        let clamped = packed.positions.iter().zip(&packed.radii).map(|(p, r)| p.y - r < cut_plane).collect();
        let n_packed = packed.positions.len();
        let dressed_region = slice.region(0.0);
        let report =
            body_report(parameters, &properties, packed, &dressed_region, seed, n_packed, &beams, build_s);
        let mut body = Body::from_bonded_spheres(
            packed.positions.clone(),
            packed.radii.clone(),
            &packed.bonds,
            beams.radius_ratio,
            material,
            1.0,
            clamped,
        );

        let dressing = dressing::dress(
            &mut body,
            slice.frame(),
            &parameters.dressing,
            &parameters.contact,
            d_g,
            properties.volume_fraction,
            seed,
        )?;
        body.distribute_mass(properties.density * slice.volume());
        let times = BuildTimes {
            pack_s: build_s,
            lookup_s,
            dress_s: start.elapsed().as_secs_f64(),
            packing_from_cache: from_cache,
            ..BuildTimes::default()
        };
        Ok(Self { properties, slice, body, dressing, report, times })
    }

    /// This wheel cut to |z| <= `half_length` after dressing, with the same elements, beams
    /// and grits where they are kept: the comparison that proves a shorter slice leaves the
    /// window unchanged (MODEL.md section 2). `clamp_ends` also clamps the elements that the
    /// end planes cut (|z| + R > half_length); otherwise the ends are free. Elements left
    /// without a beam chain to a clamped one are removed; masses are shared anew from the
    /// modelled volume.
    pub fn cut(&self, half_length: f64, clamp_ends: bool) -> Result<Self> {
        let half_length = check_positive("slice_half_length_m", half_length, self.slice.half_chord())?;
        let mut body = self.body.clone();
        let keep: Vec<bool> = body.positions.iter().map(|p| p.z.abs() <= half_length).collect();
        let first = body.retain(&keep);
        if clamp_ends {
            for i in 0..body.len() {
                body.clamped[i] |= body.positions[i].z.abs() + body.radii[i] > half_length;
            }
        }
        let second = body.remove_floating();
        let grits = self
            .dressing
            .grits
            .iter()
            .filter_map(|g| {
                let element = first[g.element as usize].and_then(|e| second[e as usize])?;
                Some(dressing::Grit { element, ..*g })
            })
            .collect();
        let slice = Slice { half_length, ..self.slice };
        body.distribute_mass(self.properties.density * slice.volume());
        let dressing = DressingOutcome { grits, ..self.dressing.clone() };
        Ok(Self {
            properties: self.properties,
            slice,
            body,
            dressing,
            report: self.report.clone(),
            times: self.times,
        })
    }
}

#[allow(clippy::too_many_arguments)]
fn body_report(
    parameters: &ModelParameters,
    properties: &WheelProperties,
    packed: &packing::Packing,
    dressed: &WheelSegment,
    seed: u64,
    n_packed: usize,
    beams: &calibration::BeamCalibration,
    build_s: f64,
) -> BodyReport {
    use crate::geometry::Region;
    let inside: Vec<usize> = (0..packed.positions.len())
        .filter(|&i| dressed.signed_distance(&packed.positions[i]) <= 0.0)
        .collect();
    let radii: Vec<f64> = inside.iter().map(|&i| packed.radii[i]).collect();
    let positions: Vec<Vector3<f64>> = inside.iter().map(|&i| packed.positions[i]).collect();
    let sub = packing::sub_region_volume_fractions(&positions, &radii, dressed);
    let sub_mean = sub.iter().sum::<f64>() / 8.0;
    let spread = sub.iter().map(|v| (v / sub_mean - 1.0).abs()).fold(0.0, f64::max);
    let (lo, hi) = radii.iter().fold((f64::MAX, 0.0f64), |(lo, hi), &r| (lo.min(r), hi.max(r)));
    let whole = WheelSegment { half_length: f64::INFINITY, ..*dressed };
    BodyReport {
        designation: parameters.wheel.designation.clone(),
        seed,
        n_elements: inside.len(),
        slice_length_mm: 2e3 * dressed.bounding_box().1.z,
        n_elements_whole_chord: inside.len() as f64 * whole.volume() / dressed.volume(),
        n_elements_packed: n_packed,
        volume_fraction: packing::volume_fraction(&positions, &radii, dressed),
        volume_fraction_target: properties.volume_fraction,
        mean_diameter_mm: packing::mean_diameter(&radii) * 1e3,
        mean_diameter_target_mm: properties.mean_grain_diameter * 1e3,
        diameter_range_mm: [2.0 * lo * 1e3, 2.0 * hi * 1e3],
        coordination: packing::coordination(packed.positions.len(), &packed.bonds),
        fabric_eigenvalues: packing::fabric_eigenvalues(&packed.positions, &packed.bonds, None),
        sub_region_volume_fractions: sub,
        sub_region_spread: spread,
        n_beams: packed.bonds.len(),
        dense_volume_fraction: packed.dense_volume_fraction,
        shrink_factor: packed.shrink_factor,
        beam_radius_ratio: beams.radius_ratio,
        beam_modulus_gpa: beams.modulus_ratio * properties.young_modulus * 1e-9,
        young_modulus_gpa: properties.young_modulus * 1e-9,
        build_s,
    }
}
