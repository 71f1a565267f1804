//! Acceptance tests of the sintered bodies (MODEL.md Section 3): the two validation wheels at
//! full size and a tensile specimen.

use std::time::Instant;

use super::*;
use crate::geometry::{Cylinder, WheelSegment};

const MM: f64 = 1e-3;

struct Wheel {
    name: &'static str,
    sizes: GrainSizes,
    volume_fraction: f64,
    width: f64,
}

/// A46I8V and A60K7V (paper Table 1; d_g Eq. 6, mu_g Eq. 7 from the neighbouring F grits).
fn a46i8v() -> Wheel {
    Wheel {
        name: "A46I8V",
        sizes: GrainSizes {
            mean_diameter: 15.2 / 46.0 * MM,
            half_range: (15.2 / 40.0 - 15.2 / 54.0) / 2.0 * MM,
        },
        volume_fraction: 0.48,
        width: 2.24 * MM,
    }
}

fn a60k7v() -> Wheel {
    Wheel {
        name: "A60K7V",
        sizes: GrainSizes {
            mean_diameter: 15.2 / 60.0 * MM,
            half_range: (15.2 / 54.0 - 15.2 / 70.0) / 2.0 * MM,
        },
        volume_fraction: 0.50,
        width: 1.7 * MM,
    }
}

/// The undressed wheel (radius d_s/2 + d_g) below the cutting plane h_s = 5.1 mm.
fn segment(wheel: &Wheel) -> WheelSegment {
    WheelSegment {
        centre_y: -0.15,
        radius: 0.15 + wheel.sizes.mean_diameter,
        cut_plane_y: -5.1 * MM,
        width: wheel.width,
        half_length: f64::INFINITY,
    }
}

fn request<'a>(region: &'a dyn Region, wheel: &Wheel, seed: u64) -> SinteringRequest<'a> {
    SinteringRequest {
        region,
        sizes: wheel.sizes,
        volume_fraction: wheel.volume_fraction,
        margin: 1.5 * wheel.sizes.mean_diameter,
        bond_tolerance: 0.01,
        seed,
    }
}

fn build(request: &SinteringRequest, name: &str) -> (Packing, PackingReport) {
    let start = Instant::now();
    let packing = sinter(request).expect("valid request");
    let seconds = start.elapsed().as_secs_f64();
    let report = PackingReport::new(&packing, request.region, seconds);
    eprintln!(
        "{name}: N = {}, bonds = {}, V_g = {:.5}, d_g = {:.5} mm, Z = {:.3}, fabric = {:.4?}, \
         sub-region V_g = {:.4?} (spread {:.2}%), dense fraction = {:.4}, r = {:.4}, {:.2} s",
        report.n_elements,
        report.n_bonds,
        report.volume_fraction,
        report.mean_diameter / MM,
        report.coordination,
        report.fabric_eigenvalues,
        report.sub_region_volume_fractions,
        100.0 * report.sub_region_spread,
        report.dense_volume_fraction,
        report.shrink_factor,
        seconds
    );
    (packing, report)
}

/// The checks of MODEL.md Section 3 on one packing.
fn check_acceptance(report: &PackingReport, sizes: &GrainSizes, volume_fraction: f64) {
    let vg_error = report.volume_fraction / volume_fraction - 1.0;
    assert!(vg_error.abs() < 0.01, "V_g {} vs {volume_fraction}", report.volume_fraction);
    let dg_error = report.mean_diameter / sizes.mean_diameter - 1.0;
    assert!(dg_error.abs() < 0.01, "d_g {} vs {}", report.mean_diameter, sizes.mean_diameter);
    assert!((5.0..8.0).contains(&report.coordination), "coordination {}", report.coordination);
    for e in report.fabric_eigenvalues {
        assert!((e - 1.0 / 3.0).abs() < 0.03, "fabric {:?}", report.fabric_eigenvalues);
    }
    assert!(report.sub_region_spread < 0.03, "sub-regions {:?}", report.sub_region_volume_fractions);
    assert!((0.6..0.67).contains(&report.dense_volume_fraction));
}

fn check_seeds(first: &Packing, region: &dyn Region, wheel: &Wheel, name: &str) {
    let again = sinter(&request(region, wheel, 1)).expect("valid request");
    let same = first.positions.len() == again.positions.len()
        && first
            .positions
            .iter()
            .zip(&again.positions)
            .all(|(a, b)| a.iter().zip(b.iter()).all(|(x, y)| x.to_bits() == y.to_bits()))
        && first.radii.iter().zip(&again.radii).all(|(a, b)| a.to_bits() == b.to_bits())
        && first.bonds == again.bonds;
    assert!(same, "{name}: same seed gave a different packing");
    let other = sinter(&request(region, wheel, 2)).expect("valid request");
    assert_ne!(first.positions, other.positions, "{name}: another seed gave the same packing");
}

fn wheel_body_is_dense_homogeneous_isotropic_and_reproducible(wheel: Wheel) {
    let region = segment(&wheel);
    let (packing, report) = build(&request(&region, &wheel, 1), wheel.name);
    check_acceptance(&report, &wheel.sizes, wheel.volume_fraction);
    check_seeds(&packing, &region, &wheel, wheel.name);
}

#[test]
fn a46i8v_wheel_body_matches_vg_dg_and_is_homogeneous_isotropic_reproducible() {
    wheel_body_is_dense_homogeneous_isotropic_and_reproducible(a46i8v());
}

#[test]
fn a60k7v_wheel_body_matches_vg_dg_and_is_homogeneous_isotropic_reproducible() {
    wheel_body_is_dense_homogeneous_isotropic_and_reproducible(a60k7v());
}

#[test]
fn tensile_specimen_matches_vg_dg_and_is_homogeneous_isotropic_reproducible() {
    let wheel = a46i8v();
    // About 5,000 elements: volume 5000 v_g / V_g, length = diameter.
    let volume = 5000.0 * wheel.sizes.mean_grain_volume() / wheel.volume_fraction;
    let radius = (volume / (2.0 * std::f64::consts::PI)).cbrt();
    let region = Cylinder { radius, length: 2.0 * radius };
    let (packing, report) = build(&request(&region, &wheel, 1), "cylinder");
    check_acceptance(&report, &wheel.sizes, wheel.volume_fraction);
    check_seeds(&packing, &region, &wheel, "cylinder");
    // Bonds only between kept elements, i < j, sorted, none duplicated.
    assert!(packing.bonds.windows(2).all(|w| w[0] < w[1]));
    assert!(packing.bonds.iter().all(|&[i, j]| i < j && (j as usize) < packing.positions.len()));
}

#[test]
fn bonds_never_cross_the_axial_period() {
    let wheel = a60k7v();
    let region = WheelSegment { cut_plane_y: -MM, ..segment(&wheel) };
    let packing = sinter(&request(&region, &wheel, 3)).expect("valid request");
    for &[i, j] in &packing.bonds {
        let dx = (packing.positions[j as usize].x - packing.positions[i as usize].x).abs();
        assert!(dx < 2.0 * wheel.sizes.mean_diameter, "bond spans {dx} m in x");
    }
}

#[test]
fn invalid_requests_are_rejected_with_the_field_named() {
    let wheel = a46i8v();
    let region = segment(&wheel);
    let field_of = |r: SinteringRequest| match sinter(&r) {
        Err(Error::OutOfRange { field, .. }) => field,
        other => panic!("expected an out-of-range error, got {other:?}"),
    };
    let base = || request(&region, &wheel, 1);
    assert_eq!(field_of(SinteringRequest { volume_fraction: 0.7, ..base() }), "volume_fraction");
    assert_eq!(field_of(SinteringRequest { volume_fraction: 0.0, ..base() }), "volume_fraction");
    assert_eq!(field_of(SinteringRequest { margin: -1.0, ..base() }), "margin_m");
    assert_eq!(field_of(SinteringRequest { bond_tolerance: f64::NAN, ..base() }), "bond_tolerance");
    let sizes = GrainSizes { mean_diameter: 1e-4, half_range: 2e-4 };
    assert_eq!(field_of(SinteringRequest { sizes, ..base() }), "grain_size_half_range_m");
    let sizes = GrainSizes { mean_diameter: -1e-4, half_range: 0.0 };
    assert_eq!(field_of(SinteringRequest { sizes, ..base() }), "mean_grain_diameter_m");
    let tiny = Cylinder { radius: 0.1 * MM, length: 0.1 * MM };
    assert_eq!(field_of(SinteringRequest { region: &tiny, ..base() }), "region_volume_m3");
    let thin = WheelSegment { width: 0.5 * MM, ..region };
    assert_eq!(field_of(SinteringRequest { region: &thin, ..base() }), "region_size_x_m");
}
