//! The model's static surface grain density against Eq. 3 with Eq. 4 (docs/MODEL.md section
//! 5, docs/VALIDATION.md "The reading of d_b"): for each wheel and dressing of the validation
//! cases, the grits left on the dressed surface per unit area of the window (|z| <= 8 mm),
//! over seeds 1..=N, at the d_b of each reading; and the d_b at which the model's own static
//! density equals the mean measured G_dyn (the reading "the model's surface density in place
//! of Eq. 4"). Dressing only: no factorisation, a few seconds per wheel and dressing.
//!
//! cargo run --release --example surface_density [wheels]
use grinding_contact::dressing::{retained_grain_density, surface_density, theoretical_grain_density};
use grinding_contact::geometry::WINDOW_HALF_LENGTH;
use grinding_contact::parameters::ModelParameters;
use grinding_contact::pipeline::{DressedWheel, PackedWheel};
use grinding_contact::validation::{self, BondFractureReading};
use rayon::prelude::*;

/// Mean and standard error of the static surface density over the packings at d_b [1/m^2].
fn density(parameters: &ModelParameters, packings: &[PackedWheel], d_b: f64) -> (f64, f64) {
    let mut p = parameters.clone();
    p.dressing.bond_fracture_depth = Some(d_b);
    let values: Vec<f64> = packings
        .par_iter()
        .map(|packed| {
            let w = DressedWheel::from_packing(&p, packed).unwrap();
            surface_density(&w.dressing.grits, w.slice.frame(), w.slice.width, WINDOW_HALF_LENGTH)
        })
        .collect();
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (mean, (var / n).sqrt())
}

fn main() {
    let wheels: u64 = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(32);
    let cases = validation::validation_cases().unwrap();
    println!(
        "{:<10} {:>8} {:>7} {:>9} {:>7} {:>14} {:>9} {:>14} {:>9}",
        "wheel", "G_meas", "G_o", "reading", "d_b um", "model static", "Eq.3", "model/Eq.3", "d_b(own)"
    );
    let mut last_wheel = String::new();
    let mut packings = Vec::new();
    for case in cases.iter().filter(|c| c.set_depth < 15e-6) {
        let (parameters, _) = validation::parameters_for_case(case).unwrap();
        if case.wheel != last_wheel {
            packings = (0..wheels)
                .into_par_iter()
                .map(|k| PackedWheel::pack(&parameters, 1 + k).unwrap())
                .collect::<Vec<_>>();
            last_wheel = case.wheel.clone();
        }
        let g_meas = validation::mean_measured_grain_density(case).unwrap().unwrap();
        let props = &packings[0].properties;
        let (d_g, v_g) = (props.mean_grain_diameter, props.volume_fraction);
        let g_o = theoretical_grain_density(v_g, d_g);
        // The d_b at which the model's own mean static density is the measured one
        // (bisection; the density falls with d_b).
        let (mut lo, mut hi) = (0.5 * d_g, 0.99 * d_g);
        for _ in 0..30 {
            let mid = 0.5 * (lo + hi);
            if density(&parameters, &packings, mid).0 > g_meas {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let own = 0.5 * (lo + hi);
        for reading in BondFractureReading::ALL {
            let d_b = validation::bond_fracture_depth_for_case(case, reading).unwrap();
            let (g, se) = density(&parameters, &packings, d_b);
            let eq3 = retained_grain_density(v_g, d_g, d_b);
            println!(
                "{:<10} {:>8.3} {:>7.2} {:>9} {:>7.1} {:>8.3} ± {:.3} {:>9.3} {:>14.3} {:>9.1}",
                format!("{}-{}", case.wheel, case.dressing),
                g_meas * 1e-6,
                g_o * 1e-6,
                reading.name(),
                d_b * 1e6,
                g * 1e-6,
                se * 1e-6,
                eq3 * 1e-6,
                g / eq3,
                own * 1e6
            );
        }
    }
}
