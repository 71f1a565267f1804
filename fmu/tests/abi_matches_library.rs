//! The C ABI, driven as an importer would, gives exactly the library's results: every output
//! after initialisation and after a step equals `ContactModel::solve` of the same parameters
//! and loads, bit for bit.

use std::ffi::CString;

use grinding_contact::model::ContactModel;
use grinding_contact::parameters::{Loads, ModelParameters, ResponseMode};
use model_description::{variables, Causality, Value};
use GrindingContact::fmi2::*;

const OK: i32 = 0;

fn instantiate() -> fmi2Component {
    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let name = CString::new("abi").expect("no NUL");
    let guid = CString::new(model_description::guid().expect("guid")).expect("no NUL");
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data");
    let uri =
        CString::new(format!("file://{}", data.canonicalize().expect("data/").display())).expect("no NUL");
    // SAFETY: valid strings and callbacks for the duration of the call (copied by the FMU).
    let c = unsafe { fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), uri.as_ptr(), &callbacks, 0, 0) };
    assert!(!c.is_null());
    c
}

fn vr(name: &str) -> u32 {
    variables().into_iter().find(|v| v.name == name).map(|v| v.value_reference).expect("declared")
}

fn set_loads(c: fmi2Component, loads: &Loads) {
    let vrs = [vr("Fn"), vr("Ft"), vr("a")];
    let values = [loads.normal_force, loads.tangential_force, loads.set_depth];
    // SAFETY: three value references and three values.
    assert_eq!(unsafe { fmi2SetReal(c, vrs.as_ptr(), 3, values.as_ptr()) }, OK);
}

/// Every output as the FMU returns it, and as the table maps the library's answer in the
/// parameters' response mode (the default: the map).
fn compare_outputs(c: fmi2Component, parameters: &ModelParameters, loads: &Loads, model: &mut ContactModel) {
    let expected = model.respond(loads).expect("library solves").0;
    for v in variables().into_iter().filter(|v| v.causality() == Causality::Output) {
        let want = v.value(parameters, loads, Some(&expected)).expect("outputs exist");
        let r = [v.value_reference];
        let got = match want {
            Value::Real(_) => {
                let mut x = [0.0];
                // SAFETY: one value reference, one slot.
                assert_eq!(unsafe { fmi2GetReal(c, r.as_ptr(), 1, x.as_mut_ptr()) }, OK);
                Value::Real(x[0])
            }
            Value::Integer(_) => {
                let mut x = [0];
                // SAFETY: as above.
                assert_eq!(unsafe { fmi2GetInteger(c, r.as_ptr(), 1, x.as_mut_ptr()) }, OK);
                Value::Integer(x[0])
            }
            Value::Boolean(_) => {
                let mut x = [0];
                // SAFETY: as above.
                assert_eq!(unsafe { fmi2GetBoolean(c, r.as_ptr(), 1, x.as_mut_ptr()) }, OK);
                Value::Boolean(x[0] != 0)
            }
            Value::String(_) => continue,
        };
        match (&got, &want) {
            (Value::Real(a), Value::Real(b)) => assert_eq!(a.to_bits(), b.to_bits(), "{}", v.name),
            _ => assert_eq!(got, want, "{}", v.name),
        }
    }
}

#[test]
fn fmu_outputs_equal_the_library_answer_from_the_map_bit_for_bit() {
    outputs_equal_the_library_answer(ResponseMode::Map);
}

#[test]
fn fmu_outputs_equal_the_library_exact_solve_bit_for_bit() {
    outputs_equal_the_library_answer(ResponseMode::Exact);
}

fn outputs_equal_the_library_answer(mode: ResponseMode) {
    // Each side its own empty cache, so that each packs and factors the wheel (the FMU would
    // otherwise read what the library wrote).
    let guard =
        RemovedOnDrop(std::env::temp_dir().join(format!("gc-abi-test-{}-{mode:?}", std::process::id())));
    let _ = std::fs::remove_dir_all(&guard.0);
    let (library_cache, fmu_cache) = (guard.0.join("library"), guard.0.join("fmu"));
    let mut parameters = ModelParameters::default();
    parameters.ensemble.wheels = 1;
    parameters.response.mode = mode;
    parameters.packing.cache = library_cache.to_string_lossy().into_owned();
    let mut model = ContactModel::build(&parameters).expect("library builds");
    let m10 = Loads::default();
    let m20 = Loads { normal_force: 16.4e3, tangential_force: 8.2e3, set_depth: 20e-6 };

    let c = instantiate();
    let n = [vr("nWheels")];
    let cache = CString::new(fmu_cache.to_string_lossy().into_owned()).expect("no NUL in a temporary path");
    // SAFETY: valid instance, one value reference and value each call; the string outlives
    // the call.
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2SetInteger(c, n.as_ptr(), 1, [1].as_ptr()), OK);
        let item = if mode == ResponseMode::Exact { 1 } else { 2 };
        assert_eq!(fmi2SetInteger(c, [vr("responseMode")].as_ptr(), 1, [item].as_ptr()), OK);
        assert_eq!(fmi2SetString(c, [vr("packingCache")].as_ptr(), 1, [cache.as_ptr()].as_ptr()), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
    }
    compare_outputs(c, &parameters, &m10, &mut model);
    set_loads(c, &m20);
    // SAFETY: valid instance.
    assert_eq!(unsafe { fmi2DoStep(c, 0.0, 1.0, 1) }, OK);
    compare_outputs(c, &parameters, &m20, &mut model);
    // SAFETY: valid instance, freed once.
    unsafe { fmi2FreeInstance(c) };
    // Both sides built (and stored) their wheel and its response map.
    let built = |dir: &std::path::Path, kind: &str| {
        std::fs::read_dir(dir)
            .map_or(0, |d| d.flatten().filter(|e| e.path().extension().is_some_and(|x| x == kind)).count())
    };
    assert_eq!((built(&library_cache, "gcmodel"), built(&fmu_cache, "gcmodel")), (1, 1));
    let maps = usize::from(mode == ResponseMode::Map);
    assert_eq!((built(&library_cache, "gcmap"), built(&fmu_cache, "gcmap")), (maps, maps));
}

/// A directory removed when dropped (also when an assertion fails).
struct RemovedOnDrop(std::path::PathBuf);

impl Drop for RemovedOnDrop {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[test]
fn a_null_instance_or_a_null_value_array_is_refused_with_an_error_without_crashing() {
    // SAFETY: NULL is a legal (refused) argument.
    assert_eq!(unsafe { fmi2DoStep(std::ptr::null_mut(), 0.0, 1.0, 1) }, 3);
    let c = instantiate();
    let vrs = [vr("Fn")];
    // SAFETY: NULL value array with nvr = 1 must be refused, not read.
    assert_eq!(unsafe { fmi2SetReal(c, vrs.as_ptr(), 1, std::ptr::null()) }, 3);
    // SAFETY: valid instance, freed once.
    unsafe { fmi2FreeInstance(c) };
}
