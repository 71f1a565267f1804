//! The static solver (the production path) against the explicit one (the paper's way, the
//! reference) on one validation case: the same balanced state.

use grinding_contact::pipeline::WheelModel;
use grinding_contact::validation;

#[test]
fn explicit_and_static_solvers_agree_on_contact_length_and_peak_penetration() {
    let case = validation::case("A46I8V-M-10").unwrap();
    let (parameters, loads) = validation::parameters_for_case(&case).unwrap();
    let mut wheel = WheelModel::build(&parameters, parameters.packing.seed).unwrap();
    let static_state = wheel.solve(&parameters, &loads).unwrap().equilibrium;
    let (explicit_result, outcome) = wheel.solve_explicit(&parameters, &loads).unwrap();
    let explicit_state = explicit_result.equilibrium;
    eprintln!(
        "static: l_c {:.4} mm, delta_MAX {:.4} um, N_c {}; explicit: l_c {:.4} mm, delta_MAX {:.4} um, N_c {}, {} steps, {:.1} s, residual {:.1e}",
        static_state.contact_length * 1e3,
        static_state.peak_penetration * 1e6,
        static_state.contacts.len(),
        explicit_state.contact_length * 1e3,
        explicit_state.peak_penetration * 1e6,
        explicit_state.contacts.len(),
        outcome.steps,
        outcome.seconds,
        explicit_state.residual,
    );
    assert!(outcome.converged, "explicit solver did not converge in {} steps", outcome.steps);
    let relative = |a: f64, b: f64| (a - b).abs() / b;
    assert!(relative(explicit_state.contact_length, static_state.contact_length) < 0.01);
    assert!(relative(explicit_state.peak_penetration, static_state.peak_penetration) < 0.01);
}
