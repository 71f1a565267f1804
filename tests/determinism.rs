//! Same inputs and seed, same outputs bit for bit, whatever the thread count.

use grinding_contact::model::ContactModel;
use grinding_contact::validation;

fn outputs_with_threads(threads: usize) -> grinding_contact::model::ContactOutputs {
    let case = validation::case("A46I8V-F-10").unwrap();
    let (mut parameters, loads) = validation::parameters_for_case(&case).unwrap();
    parameters.ensemble.wheels = 2;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| ContactModel::build(&parameters).unwrap().solve(&loads).unwrap())
}

#[test]
fn one_and_two_threads_give_identical_outputs() {
    let one = outputs_with_threads(1);
    let two = outputs_with_threads(2);
    assert!(one.contact_length > 0.0);
    assert_eq!(one, two);
}

#[test]
fn the_same_loads_give_the_same_outputs_whatever_was_solved_before() {
    let case = validation::case("A46I8V-F-10").unwrap();
    let (mut parameters, loads) = validation::parameters_for_case(&case).unwrap();
    parameters.ensemble.wheels = 1;
    let mut model = ContactModel::build(&parameters).unwrap();
    let first = model.solve(&loads).unwrap();
    let other = grinding_contact::parameters::Loads { normal_force: 1.3 * loads.normal_force, ..loads };
    model.solve(&other).unwrap();
    assert_eq!(model.solve(&loads).unwrap(), first);
}
