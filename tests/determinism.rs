//! Same inputs and seed, same outputs bit for bit, whatever the thread count.

use grinding_contact::model::ContactModel;
use grinding_contact::validation;

/// A fresh cache directory of this test process, removed when dropped: a build through it
/// packs and factors (an entry another test wrote is never read instead).
struct FreshCache(std::path::PathBuf);

impl FreshCache {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("gc-determinism-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        Self(dir)
    }
    fn setting(&self) -> String {
        self.0.to_str().unwrap().to_string()
    }
}

impl Drop for FreshCache {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn outputs_with_threads(threads: usize) -> grinding_contact::model::ContactOutputs {
    let case = validation::case("A46I8V-F-10").unwrap();
    let (mut parameters, loads) = validation::parameters_for_case(&case).unwrap();
    parameters.ensemble.wheels = 2;
    let cache = FreshCache::new(&format!("threads-{threads}"));
    parameters.packing.cache = cache.setting();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| ContactModel::build(&parameters).unwrap().solve(&loads).unwrap())
}

#[test]
fn one_two_and_three_threads_give_identical_outputs() {
    let one = outputs_with_threads(1);
    assert!(one.contact_length > 0.0);
    assert_eq!(outputs_with_threads(2), one);
    assert_eq!(outputs_with_threads(3), one);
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

/// An ensemble frees each wheel's factor; a displacement field then factors the stiffness
/// again, and it is the same field, bit for bit.
#[test]
fn a_released_factor_is_rebuilt_to_the_same_bits() {
    use grinding_contact::pipeline::WheelModel;
    let case = validation::case("A46I8V-M-10").unwrap();
    let (parameters, loads) = validation::parameters_for_case(&case).unwrap();
    let mut wheel = WheelModel::build(&parameters, 2).unwrap();
    let before = wheel.loaded_displacement(&parameters, &loads).unwrap();
    let solved = wheel.solve(&parameters, &loads).unwrap();
    wheel.release_factor();
    assert_eq!(wheel.solve(&parameters, &loads).unwrap(), solved);
    let after = wheel.loaded_displacement(&parameters, &loads).unwrap();
    assert!(before.iter().any(|u| *u != 0.0));
    assert!(before.iter().zip(&after).all(|(a, b)| a.to_bits() == b.to_bits()));
}

/// The explicit solver's beam loop runs on the rayon pool: 200 steps of a wheel body under its
/// own weight, scaled up, give the same displacements with 1 and 2 threads.
#[test]
fn explicit_steps_are_identical_with_one_and_two_threads() {
    use grinding_contact::pipeline::DressedWheel;
    use grinding_contact::solvers::{ConstantLoad, ExplicitSettings, ExplicitSolver};
    let case = validation::case("A46I8V-M-10").unwrap();
    let (parameters, _) = validation::parameters_for_case(&case).unwrap();
    let wheel = DressedWheel::build(&parameters, 3).unwrap();
    let mut load = vec![0.0; wheel.body.dofs()];
    for (i, m) in wheel.body.masses.iter().enumerate() {
        load[6 * i + 1] = -1e4 * m;
    }
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let settings = ExplicitSettings { max_steps: 200, tolerance: 1e-300, ..Default::default() };
            let mut solver = ExplicitSolver::new(&wheel.body, settings).unwrap();
            solver.run(&mut ConstantLoad(load.clone()), None).unwrap().displacement
        })
    };
    let (one, two) = (run(1), run(2));
    assert!(one.iter().any(|u| *u != 0.0));
    assert!(one.iter().zip(&two).all(|(a, b)| a.to_bits() == b.to_bits()));
}

/// The validation run packs each wheel once and dresses it for every dressing, the (wheel,
/// seed) tasks in parallel: its rows equal those of a model built per case, with 1 or 2
/// threads.
#[test]
fn the_validation_run_with_shared_packings_equals_separate_builds_on_any_thread_count() {
    use grinding_contact::report::{case_inputs, case_row, run_cases_with_cache};
    let cases: Vec<_> =
        ["A46I8V-C-10", "A46I8V-F-20"].iter().map(|name| validation::case(name).unwrap()).collect();
    let wheels = 2;
    let with_threads = |threads: usize| {
        let cache = FreshCache::new(&format!("validation-threads-{threads}"));
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            run_cases_with_cache(
                &cases,
                wheels,
                &cache.setting(),
                grinding_contact::validation::BondFractureReading::ADOPTED,
                &|_, _, _| {},
            )
            .unwrap()
        })
    };
    let cache = FreshCache::new("validation-separate");
    let separate: Vec<_> = cases
        .iter()
        .map(|case| {
            let (mut parameters, loads) = case_inputs(case, wheels).unwrap();
            parameters.packing.cache = cache.setting();
            let outputs = ContactModel::build(&parameters).unwrap().solve(&loads).unwrap();
            case_row(case, &parameters, &outputs).unwrap()
        })
        .collect();
    let one = with_threads(1);
    assert_eq!(one, separate);
    assert_eq!(with_threads(2), one);
}

/// A wheel whose packing comes from the disk cache is the wheel that sintering builds: the
/// same outputs bit for bit, cold (entry written) and warm (entry read); a corrupt entry is
/// rebuilt, never read.
#[test]
fn a_cached_wheel_is_the_built_wheel() {
    let case = validation::case("A46I8V-C-10").unwrap();
    let (mut parameters, loads) = validation::parameters_for_case(&case).unwrap();
    parameters.ensemble.wheels = 1;
    parameters.packing.seed = 5;
    let dir = std::env::temp_dir().join(format!("gc-determinism-cache-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let solve = |cache: &str| {
        let mut p = parameters.clone();
        p.packing.cache = cache.to_string();
        let packed = grinding_contact::pipeline::PackedWheel::pack(&p, p.packing.seed).unwrap();
        let from_cache = packed.from_cache;
        let mut wheel = grinding_contact::pipeline::WheelModel::from_packing(&p, &packed).unwrap();
        (wheel.solve(&p, &loads).unwrap(), from_cache)
    };
    let directory = dir.to_str().unwrap();
    let (built, c0) = solve("off");
    let (cold, c1) = solve(directory);
    let (warm, c2) = solve(directory);
    assert_eq!((c0, c1, c2), (false, false, true));
    assert_eq!(built, cold);
    assert_eq!(built, warm);
    // Corrupt every entry: the next build sintering again gives the same wheel.
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let mut bytes = std::fs::read(&path).unwrap();
        let mid = bytes.len() / 2;
        bytes[mid] ^= 1;
        std::fs::write(&path, bytes).unwrap();
    }
    let (rebuilt, c3) = solve(directory);
    assert!(!c3);
    assert_eq!(built, rebuilt);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A wheel whose factorisation's products come from the cache of built wheels is the wheel
/// that the factorisation builds: the ensemble gives the same outputs bit for bit, cold
/// (entries written), warm (entries read: no factorisation) and with the cache off; the
/// wheel's spun window grits and columns are the same numbers, its displacement field (which
/// factors again) is the same field; a corrupt entry is rebuilt, never read; another dressing
/// is not served, another contact law (the same wheels) is.
#[test]
fn a_wheel_from_the_cache_of_built_wheels_is_the_built_wheel() {
    use grinding_contact::model::WheelBuilt;
    use std::sync::Mutex;
    let case = validation::case("A46I8V-M-20").unwrap();
    let (mut parameters, loads) = validation::parameters_for_case(&case).unwrap();
    parameters.ensemble.wheels = 2;
    parameters.packing.seed = 7;
    let cache = FreshCache::new("models");
    // An ensemble of `p` through the cache `setting`, with each wheel's (packing from the
    // cache, built wheel from the cache), sorted.
    let build_with = |p: &grinding_contact::parameters::ModelParameters, setting: &str| {
        let mut p = p.clone();
        p.packing.cache = setting.to_string();
        let reports = Mutex::new(Vec::new());
        let model = ContactModel::build_with_progress(&p, &|w: &WheelBuilt| {
            reports.lock().unwrap().push((w.packing_from_cache, w.model_from_cache))
        })
        .unwrap();
        let mut reports = reports.into_inner().unwrap();
        reports.sort();
        (model, reports)
    };
    let build = |setting: &str| build_with(&parameters, setting);
    let models_served = |reports: &[(bool, bool)]| reports.iter().map(|r| r.1).collect::<Vec<_>>();
    let (mut cold, cold_reports) = build(&cache.setting());
    let (mut warm, warm_reports) = build(&cache.setting());
    assert_eq!(cold_reports, [(false, false); 2]);
    assert_eq!(warm_reports, [(true, true); 2]);
    let outputs = cold.solve(&loads).unwrap();
    assert!(outputs.contact_length > 0.0);
    assert_eq!(warm.solve(&loads).unwrap(), outputs);
    for (a, b) in cold.wheels().iter().zip(warm.wheels()) {
        assert!(b.times.model_from_cache && !a.times.model_from_cache);
        assert_eq!(a.candidates, b.candidates);
        assert_eq!(a.window_columns(), b.window_columns());
        assert_eq!(a.spin_deflection.to_bits(), b.spin_deflection.to_bits());
        assert_eq!(a.solver_statistics().factor_nonzeros, b.solver_statistics().factor_nonzeros);
    }
    let field = |model: &ContactModel| {
        let mut wheel = model.wheels()[1].clone();
        wheel.loaded_displacement(model.parameters(), &loads).unwrap()
    };
    let (u_cold, u_warm) = (field(&cold), field(&warm));
    assert!(u_cold.iter().any(|u| *u != 0.0));
    assert!(u_cold.iter().zip(&u_warm).all(|(a, b)| a.to_bits() == b.to_bits()));
    // Corrupt every entry of built wheels: the next build factors again, to the same wheels.
    let mut corrupted = 0;
    for entry in std::fs::read_dir(&cache.0).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|x| x == "gcmodel") {
            let mut bytes = std::fs::read(&path).unwrap();
            let mid = bytes.len() / 2;
            bytes[mid] ^= 1;
            std::fs::write(&path, bytes).unwrap();
            corrupted += 1;
        }
    }
    assert_eq!(corrupted, 2);
    let (mut rebuilt, rebuilt_reports) = build(&cache.setting());
    assert_eq!(rebuilt_reports, [(true, false); 2]);
    assert_eq!(rebuilt.solve(&loads).unwrap(), outputs);
    // Another dressing is another wheel: not served from these entries.
    let mut other = parameters.clone();
    other.dressing.feed *= 1.5;
    assert_eq!(models_served(&build_with(&other, &cache.setting()).1), [false; 2]);
    let (mut off, off_reports) = build("off");
    assert_eq!(off_reports, [(false, false); 2]);
    assert_eq!(off.solve(&loads).unwrap(), outputs);
    // Another contact law and work speed make the same wheels: served, and the outputs those
    // of a build without the cache.
    let mut law = parameters.clone();
    law.contact.yield_stress = Some(1.3e9);
    law.process.work_speed *= 1.5;
    let served = |setting: &str| {
        let (mut model, reports) = build_with(&law, setting);
        (model.solve(&loads).unwrap(), models_served(&reports))
    };
    let (with_cache, reports) = served(&cache.setting());
    assert_eq!(reports, [true; 2]);
    let (without, _) = served("off");
    assert_ne!(with_cache, outputs, "another law gives other outputs");
    assert_eq!(with_cache, without);
}
