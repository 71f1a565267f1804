//! The proof that the default slice, cut to SLICE_LENGTH along z, leaves the window as the
//! whole chord has it (docs/MODEL.md section 2), repeated on a few wheels: the same packed and
//! dressed wheel over the whole chord and cut after dressing, with the same elements, beams and
//! grits where they are kept and free ends. Its 32-wheel form is `examples/slice_cut.rs`.

use grinding_contact::parameters::SLICE_LENGTH;
use grinding_contact::pipeline::{DressedWheel, PackedWheel, WheelModel};
use grinding_contact::validation;

/// Largest relative change of a window compliance column accepted [-].
const COLUMN_TOLERANCE: f64 = 5e-3;

#[test]
fn the_cut_slice_has_the_window_compliance_and_the_balanced_state_of_the_whole_chord() {
    let case = validation::case("A46I8V-M-10").unwrap();
    let (mut p, loads) = validation::parameters_for_case(&case).unwrap();
    p.geometry.slice_length = None;
    for seed in [1, 2] {
        let dressed = DressedWheel::from_packing(&p, &PackedWheel::pack(&p, seed).unwrap()).unwrap();
        assert!(!dressed.slice.is_cut());
        let cut = dressed.cut(0.5 * SLICE_LENGTH, false).unwrap();
        assert!(cut.slice.is_cut() && cut.body.len() < dressed.body.len() * 3 / 4, "{}", cut.body.len());
        let whole_dressed = dressed.clone();
        let mut whole = WheelModel::from_dressed(&p, seed, dressed).unwrap();
        let mut short = WheelModel::from_dressed(&p, seed, cut).unwrap();
        // The same grits, in the same order.
        assert_eq!(whole.window.len(), short.window.len());
        for (a, b) in whole.candidates.iter().zip(&short.candidates) {
            assert_eq!(a.depth, b.depth);
        }
        let largest = largest_column_change(&whole, &short);
        eprintln!("seed {seed}: largest column change {:.4}%", 100.0 * largest);
        assert!(largest < COLUMN_TOLERANCE, "seed {seed}: a column moved by {:.3}%", 100.0 * largest);
        // The measure sees a cut too close to the window: 24 mm moves the columns by percents.
        if seed == 1 {
            let near = WheelModel::from_dressed(&p, seed, whole_dressed.cut(12e-3, false).unwrap()).unwrap();
            let moved = largest_column_change(&whole, &near);
            assert!(
                moved > 4.0 * COLUMN_TOLERANCE,
                "a 24 mm slice moved the columns by only {:.3}%",
                100.0 * moved
            );
        }
        // The balanced state of the validation case (l_c is a count of grits: it may jump by a
        // grit spacing on one wheel; the 32-wheel means are in docs/MODEL.md).
        let (a, b) = (whole.solve(&p, &loads).unwrap(), short.solve(&p, &loads).unwrap());
        let change = |x: f64, y: f64| (y / x - 1.0).abs();
        eprintln!(
            "seed {seed}: l_c {:.4} -> {:.4} mm, delta_MAX {:.3} -> {:.3} um",
            a.equilibrium.contact_length * 1e3,
            b.equilibrium.contact_length * 1e3,
            a.equilibrium.peak_penetration * 1e6,
            b.equilibrium.peak_penetration * 1e6
        );
        assert!(change(a.equilibrium.peak_penetration, b.equilibrium.peak_penetration) < COLUMN_TOLERANCE);
        assert!(change(a.deflection_max, b.deflection_max) < COLUMN_TOLERANCE);
    }
}

/// Largest relative change ||c_b - c_a|| / ||c_a|| over the window's compliance columns.
fn largest_column_change(a: &WheelModel, b: &WheelModel) -> f64 {
    a.window_columns()
        .iter()
        .zip(b.window_columns())
        .map(|(a, b)| a.relative_change(b, |_| true))
        .fold(0.0, f64::max)
}
