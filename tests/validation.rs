//! The model against the experiments of the visible wheel (A46I8V): the accuracy reached is
//! pinned, so that a change that makes it worse by more than one point fails. The numbers
//! are those of docs/VALIDATION.md.

use grinding_contact::report::{self, wheel_errors};
use grinding_contact::validation;

/// Mean |error| of l_c against the A46I8V experiments reached by the model with its
/// defaults (4 wheels) [%]. docs/VALIDATION.md.
const REACHED_MEAN_ERROR_PERCENT: f64 = 3.6;

#[test]
fn a46i8v_contact_lengths_stay_as_close_to_the_experiments_as_reached() {
    let cases: Vec<_> = validation::validation_cases()
        .unwrap()
        .into_iter()
        .filter(|c| c.wheel == "A46I8V")
        .collect();
    let rows = report::run_cases(&cases, 0, &|name| eprintln!("{name} done")).unwrap();
    eprint!("{}", report::format_table(&rows));
    let (mean, worst) = wheel_errors(&rows, "A46I8V", |r| Some(r.l_c_mm)).unwrap();
    eprintln!("A46I8V: mean |error| {mean:.2}%, worst {worst:.2}%");
    assert!(rows.iter().all(|r| r.converged && r.residual < 1e-5));
    assert!(
        mean <= REACHED_MEAN_ERROR_PERCENT + 1.0,
        "mean |error| {mean:.2}% is more than one point worse than the {REACHED_MEAN_ERROR_PERCENT}% reached"
    );
}

#[test]
fn the_withheld_wheel_is_predicted_without_experiments_in_the_repository() {
    for case in validation::validation_cases().unwrap().iter().filter(|c| c.wheel == "A60K7V") {
        assert!(case.experiment.is_none() && case.paper_dem.is_none(), "{}", case.name);
    }
}
