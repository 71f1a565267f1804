//! The proof that the single-precision factor leaves the window and the balanced state as the
//! double-precision factor has them (docs/MODEL.md section 7), repeated on one wheel of each
//! designation: the same dressed wheel factored in both precisions. Its 384-wheel form is
//! `examples/single_precision.rs`.

use grinding_contact::parameters::Loads;
use grinding_contact::pipeline::{DressedWheel, PackedWheel, WheelModel};
use grinding_contact::solvers::Precision;
use grinding_contact::validation;

/// Largest relative change of a window compliance column accepted [-]: a tenth of the
/// criterion the slice cut was held to (docs/MODEL.md section 2).
const COLUMN_TOLERANCE: f64 = 5e-4;

#[test]
fn the_single_precision_factor_gives_the_window_and_the_balanced_state_of_the_double() {
    for name in ["A46I8V-F-20", "A60K7V-C-10"] {
        let case = validation::case(name).unwrap();
        let (p, loads): (_, Loads) = validation::parameters_for_case(&case).unwrap();
        let dressed = DressedWheel::from_packing(&p, &PackedWheel::pack(&p, 1).unwrap()).unwrap();
        let mut double =
            WheelModel::from_dressed_with_precision(&p, 1, dressed.clone(), Precision::Double).unwrap();
        let mut single = WheelModel::from_dressed_with_precision(&p, 1, dressed, Precision::Single).unwrap();
        let statistics = single.solver_statistics();
        assert_eq!(statistics.precision, Precision::Single, "{name}: {:?}", statistics.probe_error);
        assert_eq!(2 * statistics.factor_bytes, double.solver_statistics().factor_bytes);
        let largest = double
            .window_columns()
            .iter()
            .zip(single.window_columns())
            .map(|(a, b)| a.relative_change(b, |_| true))
            .fold(0.0, f64::max);
        eprintln!(
            "{name}: largest column change {largest:.2e}, probe error {:.2e}",
            statistics.probe_error.unwrap()
        );
        assert!(largest > 0.0 && largest < COLUMN_TOLERANCE, "{name}: a column moved by {largest:e}");
        // The spun state is refined to the double's rounding.
        assert!((single.spin_deflection / double.spin_deflection - 1.0).abs() < 1e-11);
        let (a, b) = (double.solve(&p, &loads).unwrap(), single.solve(&p, &loads).unwrap());
        assert_eq!(a.equilibrium.contacts.len(), b.equilibrium.contacts.len(), "{name}: N_c");
        let change = |x: f64, y: f64| (y / x - 1.0).abs();
        assert!(change(a.equilibrium.contact_length, b.equilibrium.contact_length) < 1e-6, "{name}: l_c");
        assert!(change(a.equilibrium.peak_penetration, b.equilibrium.peak_penetration) < COLUMN_TOLERANCE);
        assert!(change(a.deflection_max, b.deflection_max) < COLUMN_TOLERANCE);
        assert!(change(a.contact_stiffness, b.contact_stiffness) < COLUMN_TOLERANCE);
    }
}
