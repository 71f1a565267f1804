//! The dressed surface against Malkin's bond-fracture law (paper Eqs. 3-4): the static surface
//! density of the built wheels, and the bearing-ratio ordering of the dressings (Fig. 13).

use grinding_contact::dressing::{bearing_ratio, retained_grain_density, surface_density};
use grinding_contact::pipeline::DressedWheel;
use grinding_contact::validation;
use rayon::prelude::*;

/// The six wheel-dressing pairs, at the d_b the cases use (from the measured G_dyn,
/// docs/MODEL.md section 5), medium depth cases.
const PAIRS: [&str; 6] =
    ["A46I8V-C-10", "A46I8V-M-10", "A46I8V-F-10", "A60K7V-C-10", "A60K7V-M-10", "A60K7V-F-10"];

/// Random wheels per pair: one slice holds 350-500 surface grits, a Poisson scatter of about
/// 5%; the model's ensemble (4 wheels) brings it to about 2.5%.
const WHEELS: u64 = 4;

#[test]
fn static_surface_density_matches_malkins_law_at_the_bond_fracture_depth_in_use() {
    let mut errors = Vec::new();
    for name in PAIRS {
        let case = validation::case(name).unwrap();
        let (parameters, _) = validation::parameters_for_case(&case).unwrap();
        let wheels: Vec<DressedWheel> = (0..WHEELS)
            .into_par_iter()
            .map(|k| DressedWheel::build(&parameters, parameters.packing.seed + k).unwrap())
            .collect();
        let wheel = &wheels[0];
        let d_g = wheel.properties.mean_grain_diameter;
        let d_b = parameters.dressing.bond_fracture_depth.unwrap();
        let expected = retained_grain_density(wheel.properties.volume_fraction, d_g, d_b);
        // The whole modelled arc but 2 mm at each end of the chord, where the cutting plane
        // meets the surface, or 1 mm at each end plane of a slice cut along z.
        let half = (wheel.slice.half_chord() - 2e-3).min(wheel.slice.half_length - 1e-3);
        let density = wheels
            .iter()
            .map(|w| surface_density(&w.dressing.grits, w.slice.frame(), w.slice.width, half))
            .sum::<f64>()
            / WHEELS as f64;
        let error = density / expected - 1.0;
        eprintln!(
            "{name}: {:.3} /mm2 against G_o (d_g - d_b)/d_g = {:.3} /mm2 ({:+.1}%)",
            density * 1e-6,
            expected * 1e-6,
            100.0 * error
        );
        errors.push((name, error));
    }
    for (name, error) in errors {
        assert!(error.abs() < 0.05, "{name}: {:+.1}%", 100.0 * error);
    }
}

#[test]
fn fine_dressing_bears_more_than_medium_and_medium_more_than_coarse() {
    let depths = [2e-6, 5e-6, 10e-6];
    let ratio = |name: &str| {
        let case = validation::case(name).unwrap();
        let (parameters, _) = validation::parameters_for_case(&case).unwrap();
        let wheel = DressedWheel::build(&parameters, parameters.packing.seed).unwrap();
        bearing_ratio(&wheel.dressing.grits, &depths)
    };
    let (coarse, medium, fine) = (ratio("A46I8V-C-10"), ratio("A46I8V-M-10"), ratio("A46I8V-F-10"));
    eprintln!("bearing ratio at 2, 5, 10 um: coarse {coarse:.2?}, medium {medium:.2?}, fine {fine:.2?}");
    for k in 0..depths.len() {
        // A ratio saturates at 1: strictly ordered until the finer surfaces are all within reach.
        assert!(fine[k] >= medium[k] && medium[k] >= coarse[k], "at {} um", depths[k] * 1e6);
        assert!(medium[k] > coarse[k], "at {} um", depths[k] * 1e6);
        assert!(fine[k] > medium[k] || fine[k] == 1.0, "at {} um", depths[k] * 1e6);
    }
}
