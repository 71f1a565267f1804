//! The calibration table reproduces the wheels' elasticity: a fresh specimen (a seed the table
//! did not use, the wheel's own grain sizes) with the looked-up r_mu and E_mu has the wheel's
//! E_s and nu_s in the tensile test.

use grinding_contact::body::BeamMaterial;
use grinding_contact::calibration::{
    build_specimen, calibrate, lookup, shipped_table, specimen_seed, tensile_test, CalibrationSettings,
    SpecimenSettings, TABLE_POISSON_RATIOS, TABLE_VOLUME_FRACTIONS,
};
use grinding_contact::Error;

/// Every specimen seed the shipped table was made with.
fn table_seeds() -> Vec<u64> {
    let table = shipped_table().expect("shipped table parses");
    let mut seeds = Vec::new();
    for row in table.rows() {
        let sizes: Vec<usize> = row.elements.split(';').map(|n| n.parse().expect("element count")).collect();
        for &n in &sizes {
            for k in 0..row.specimens.div_ceil(sizes.len()) {
                seeds.push(specimen_seed(row.seed, n, k));
            }
        }
    }
    seeds
}

/// Size of the check specimens. The table averages specimens of 5,000 and 10,000 elements
/// and E_macro / E_mu still grows with size (a surface layer about 0.4 d_g thick is softer:
/// E ~ E_inf (1 - 0.8 d_g / R)); 7,000 elements is the radius at which that mean applies.
const TEST_ELEMENTS: usize = 7000;

/// Sinters one specimen of [`TEST_ELEMENTS`] elements with the wheel's V_g, d_g and mu_g, applies the
/// shipped calibration and returns (E_macro, nu_macro).
fn calibrated_tensile_test(
    volume_fraction: f64,
    young_modulus: f64,
    poisson_ratio: f64,
    mean_diameter: f64,
    half_range: f64,
    seed: u64,
) -> (f64, f64) {
    assert!(!table_seeds().contains(&seed), "seed {seed} was used to make the table");
    let calibration = lookup(volume_fraction, poisson_ratio).expect("inside the table");
    let specimen = build_specimen(&SpecimenSettings {
        volume_fraction,
        mean_diameter,
        half_range,
        elements: TEST_ELEMENTS,
        seed,
        ..SpecimenSettings::default()
    })
    .expect("specimen sinters");
    let material = BeamMaterial { young_modulus: calibration.modulus_ratio * young_modulus, poisson_ratio };
    let result = tensile_test(&specimen, calibration.radius_ratio, material).expect("tensile test solves");
    eprintln!(
        "V_g {volume_fraction}: r_mu {:.4}, E_mu/E_s {:.4}, {} elements: E {:.3} GPa (target {:.1}), nu {:.4}",
        calibration.radius_ratio,
        calibration.modulus_ratio,
        result.elements,
        result.young_modulus / 1e9,
        young_modulus / 1e9,
        result.poisson_ratio
    );
    (result.young_modulus, result.poisson_ratio)
}

#[test]
fn calibrated_specimen_reproduces_young_modulus_and_poisson_ratio_of_a46i8v() {
    // The seed spells the wheel (A46I8V), hence its grouping.
    #[allow(clippy::unusual_byte_groupings)]
    let (e, nu) = calibrated_tensile_test(0.48, 32e9, 0.2, 0.330e-3, 0.049e-3, 0xA46_18);
    assert!((e / 32e9 - 1.0).abs() < 0.03, "E = {} GPa, target 32 GPa +- 3%", e / 1e9);
    assert!((nu - 0.2).abs() < 0.02, "nu = {nu}, target 0.2 +- 0.02");
}

#[test]
fn calibrated_specimen_reproduces_young_modulus_and_poisson_ratio_of_a60k7v() {
    // The seed spells the wheel (A60K7V), hence its grouping.
    #[allow(clippy::unusual_byte_groupings)]
    let (e, nu) = calibrated_tensile_test(0.50, 43e9, 0.2, 0.253e-3, 0.032e-3, 0xA60_27);
    assert!((e / 43e9 - 1.0).abs() < 0.03, "E = {} GPa, target 43 GPa +- 3%", e / 1e9);
    assert!((nu - 0.2).abs() < 0.02, "nu = {nu}, target 0.2 +- 0.02");
}

#[test]
fn shipped_table_covers_the_grid_and_lookup_is_exact_at_grid_points() {
    let table = shipped_table().expect("shipped table parses");
    assert_eq!(table.volume_fractions(), &TABLE_VOLUME_FRACTIONS[..]);
    assert_eq!(table.poisson_ratios(), &TABLE_POISSON_RATIOS[..]);
    for row in table.rows() {
        let c = lookup(row.volume_fraction, row.poisson_ratio).expect("grid point");
        assert_eq!(c.radius_ratio, row.beam_radius_ratio);
        assert_eq!(c.modulus_ratio, row.modulus_ratio);
        assert_eq!(row.beam_poisson_ratio, row.poisson_ratio, "step 1: nu_mu = nu_s");
    }
}

#[test]
fn lookup_outside_the_table_is_an_out_of_range_error_naming_the_field() {
    for (vg, nu, field) in
        [(0.30, 0.2, "volume_fraction"), (0.60, 0.2, "volume_fraction"), (0.48, 0.4, "poisson_ratio")]
    {
        match lookup(vg, nu) {
            Err(Error::OutOfRange { field: f, allowed, .. }) => {
                assert_eq!(f, field);
                assert!(allowed.contains("calibration table"), "{allowed}");
            }
            other => panic!("lookup({vg}, {nu}) gave {other:?}"),
        }
    }
}

/// Regenerating the (0.48, 0.2) row takes 8 specimens of 5,000 and 10,000 elements at 7
/// radius ratios: 82-163 s on the shared 2-core machine (it passes, bit for bit), too long for
/// the test suite.
#[test]
#[ignore = "minutes: regenerates a table row (run with --ignored)"]
fn calibrate_reproduces_the_shipped_row_for_a46i8v() {
    let table = shipped_table().expect("shipped table parses");
    let shipped = table
        .rows()
        .iter()
        .find(|r| r.volume_fraction == 0.48 && r.poisson_ratio == 0.2)
        .expect("row (0.48, 0.2)")
        .clone();
    let report = calibrate(&CalibrationSettings {
        volume_fraction: 0.48,
        poisson_ratios: vec![0.2],
        sizes: vec![5000, 10000],
        table_sizes: vec![5000, 10000],
        seed: shipped.seed,
        relative_half_range: shipped.relative_half_range,
        ..CalibrationSettings::default()
    })
    .expect("calibration runs");
    assert_eq!(report.rows(), vec![shipped]);
}
