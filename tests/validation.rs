//! The model against the experiments of the visible wheel (A46I8V), at convergence: 32 random
//! wheels per case (seeds 1-32), every one of which must converge. The accuracy reached is
//! pinned, so that a change that makes it worse by more than one point fails. The numbers are
//! those of docs/VALIDATION.md (where the 64-wheel table is).
//!
//! Seeds 8, 16, 19 (and 23 with the readings now taken) once ended unconverged: a loosely
//! held or band-edge cutting-arc grit made the contact iteration cycle (docs/MODEL.md
//! section 7).

use grinding_contact::report::{self, mean_error_uncertainty, wheel_errors};
use grinding_contact::validation;

/// Wheels per case of this test.
const WHEELS: u32 = 32;

/// Mean |error| of l_c against the A46I8V experiments reached by the model with its
/// defaults, 32 wheels (seeds 1-32) [%]: 4.0% ± 1.0% with d_b from the measured G_dyn (5.1%
/// with Table 1's d_b). docs/VALIDATION.md.
const REACHED_MEAN_ERROR_PERCENT: f64 = 4.0;

#[test]
fn a46i8v_contact_lengths_at_convergence_stay_as_close_to_the_experiments_as_reached() {
    let cases: Vec<_> =
        validation::validation_cases().unwrap().into_iter().filter(|c| c.wheel == "A46I8V").collect();
    let rows =
        report::run_cases(&cases, WHEELS, &|done, total, task| eprintln!("{task} done ({done} of {total})"))
            .unwrap();
    eprint!("{}", report::format_table(&rows));
    let (mean, worst) = wheel_errors(&rows, "A46I8V", |r| Some(r.l_c_mm)).unwrap();
    let (_, se) = mean_error_uncertainty(&rows, "A46I8V").unwrap();
    eprintln!("A46I8V, {WHEELS} wheels: mean |error| {mean:.2}% ± {se:.2}%, worst {worst:.2}%");
    for r in &rows {
        assert_eq!(r.wheels, WHEELS);
        assert!(
            r.converged && r.unconverged_wheels == 0 && r.residual < 1e-5,
            "{}: {} of {WHEELS} wheels unconverged, worst residual {:e}",
            r.case,
            r.unconverged_wheels,
            r.residual
        );
    }
    assert!(
        mean <= REACHED_MEAN_ERROR_PERCENT + 1.0,
        "mean |error| {mean:.2}% is more than one point worse than the {REACHED_MEAN_ERROR_PERCENT}% reached"
    );
}

#[test]
fn the_withheld_wheel_is_predicted_without_its_contact_lengths_in_the_repository() {
    for case in validation::validation_cases().unwrap().iter().filter(|c| c.wheel == "A60K7V") {
        assert!(case.experiment.contact_length.is_none() && case.paper_dem.is_none(), "{}", case.name);
    }
}
