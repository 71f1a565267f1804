//! The response map (docs/MODEL.md section 10): smooth where the exact ensemble steps, close
//! to the exact ensemble mean, its derivatives those of its surfaces, the same map however it
//! is obtained, and exact solves where it does not reach.

use grinding_contact::model::{ContactModel, ContactOutputs};
use grinding_contact::parameters::{Loads, ModelParameters, ResponseMode};
use grinding_contact::response::Source;

/// Two wheels of the A46I8V-M defaults with a_e = a (Eq. 24 off), as in the sweeps of
/// examples/response_map.rs.
fn model(mode: ResponseMode, cache: &str) -> ContactModel {
    let mut p = ModelParameters::default();
    p.ensemble.wheels = 2;
    p.process.use_machine_stiffness = false;
    p.response.mode = mode;
    p.packing.cache = cache.into();
    ContactModel::build(&p).expect("builds")
}

fn loads(normal_force: f64, set_depth: f64) -> Loads {
    Loads { normal_force, tangential_force: 0.55 * normal_force, set_depth }
}

/// Sign changes of the slope of a sequence (flat steps skipped).
fn reversals(values: &[f64]) -> usize {
    let slopes: Vec<f64> = values.windows(2).map(|w| w[1] - w[0]).filter(|d| *d != 0.0).collect();
    slopes.windows(2).filter(|w| w[0].signum() != w[1].signum()).count()
}

#[test]
fn the_map_is_smooth_where_the_exact_ensemble_steps() {
    let mut exact = model(ResponseMode::Exact, "");
    let mut map = model(ResponseMode::Map, "");
    let sweep: Vec<Loads> =
        (0..120).map(|i| loads((2.0 + 18.0 * f64::from(i) / 119.0) * 1e3, 10e-6)).collect();
    let answer = |m: &mut ContactModel| -> Vec<ContactOutputs> {
        sweep.iter().map(|l| m.respond(l).expect("solves").0).collect()
    };
    let (e, m) = (answer(&mut exact), answer(&mut map));
    let lc = |o: &[ContactOutputs]| o.iter().map(|x| x.contact_length).collect::<Vec<_>>();
    // The staircase of two wheels turns back many times; the map not once.
    assert!(reversals(&lc(&e)) >= 10, "exact: {} reversals", reversals(&lc(&e)));
    assert_eq!(reversals(&lc(&m)), 0, "map");
    let step = m
        .windows(2)
        .map(|w| ((w[1].contact_stiffness - w[0].contact_stiffness) / w[0].contact_stiffness).abs())
        .fold(0.0, f64::max);
    assert!(step <= 0.05, "the map's stiffness moves by {:.1}% between neighbouring loads", step * 100.0);
    assert!(m.iter().all(|o| o.contact_stiffness > 0.0 && o.converged));
}

#[test]
fn exact_mode_is_the_exact_solve_bit_for_bit() {
    let mut a = model(ResponseMode::Exact, "");
    let l = loads(9.3e3, 10e-6);
    let (answer, source) = a.respond(&l).expect("solves");
    assert_eq!(source, Source::Exact);
    assert_eq!(answer, a.solve(&l).expect("solves"));
    assert!(a.built_response_map().is_none(), "exact mode builds no map");
}

#[test]
fn outside_the_envelope_and_without_load_the_loads_are_solved_exactly() {
    let mut m = model(ResponseMode::Map, "");
    for (l, outside) in [(loads(26e3, 20e-6), true), (loads(9.3e3, 30e-6), true), (loads(0.0, 10e-6), false)]
    {
        let (answer, source) = m.respond(&l).expect("solves");
        match source {
            Source::OutsideEnvelope(why) => {
                assert!(outside && why.contains("outside the map's envelope"), "{why}")
            }
            Source::Exact => assert!(!outside),
            Source::Map => panic!("{l:?} answered from the map"),
        }
        assert_eq!(answer, m.solve(&l).expect("solves"));
    }
    let mut mu = loads(9.3e3, 10e-6);
    mu.tangential_force = 0.9 * mu.normal_force;
    assert!(matches!(m.respond(&mu).expect("solves").1, Source::OutsideEnvelope(_)));
}

#[test]
fn directional_derivatives_are_those_of_the_map() {
    let mut m = model(ResponseMode::Map, "");
    // Points inside the envelope, directions along each input and a mixed one.
    let points = [loads(3e3, 6e-6), loads(9.3e3, 10e-6), loads(17e3, 21e-6)];
    let directions = [
        Loads { normal_force: 1.0, tangential_force: 0.0, set_depth: 0.0 },
        Loads { normal_force: 0.0, tangential_force: 1.0, set_depth: 0.0 },
        Loads { normal_force: 0.0, tangential_force: 0.0, set_depth: 1e-6 },
        Loads { normal_force: 1.0, tangential_force: 0.55, set_depth: -1e-7 },
    ];
    type Get = fn(&ContactOutputs) -> f64;
    let outputs: [(&str, Get); 8] = [
        ("l_c", |o| o.contact_length),
        ("l_g", |o| o.geometric_contact_length),
        ("delta_MAX", |o| o.peak_penetration),
        ("N_c", |o| o.contacts_mean),
        ("G_dyn", |o| o.grain_density),
        ("f_max", |o| o.force_max),
        ("pressure", |o| o.apparent_pressure),
        ("stiffness", |o| o.contact_stiffness),
    ];
    for p in points {
        for d in directions {
            let (tangent, source) = m.tangent(&p, &d).expect("derivative");
            assert_eq!(source, Source::Map);
            let h = 1e-3 * p.normal_force
                / d.normal_force.abs().max(d.tangential_force.abs()).max(d.set_depth.abs() * 1e9);
            let at = |s: f64, m: &mut ContactModel| {
                let l = Loads {
                    normal_force: p.normal_force + s * d.normal_force,
                    tangential_force: p.tangential_force + s * d.tangential_force,
                    set_depth: p.set_depth + s * d.set_depth,
                };
                m.respond(&l).expect("inside").0
            };
            let (plus, minus) = (at(h, &mut m), at(-h, &mut m));
            for (name, get) in outputs {
                let central = (get(&plus) - get(&minus)) / (2.0 * h);
                let scale = get(&at(0.0, &mut m)).abs() / p.normal_force.max(1.0);
                let error = (get(&tangent) - central).abs();
                assert!(
                    error <= 0.02 * central.abs() || error <= 1e-6 * scale,
                    "{name} at {p:?} along {d:?}: derivative {} against central difference {central}",
                    get(&tangent)
                );
            }
        }
    }
}

#[test]
fn a_map_read_from_the_cache_or_built_by_one_thread_is_the_same_map() {
    let dir = std::env::temp_dir().join(format!("gc-response-map-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let cache = dir.to_str().expect("utf-8").to_string();
    let mut first = model(ResponseMode::Map, &cache);
    let built = first.response_map().expect("builds").clone();
    assert!(!first.response_map_from_cache());
    let mut second = model(ResponseMode::Map, &cache);
    let read = second.response_map().expect("reads").clone();
    assert!(second.response_map_from_cache(), "the second model reads the first one's map");
    assert_eq!(built, read);
    // A damaged entry is not served: the map is built again, the same.
    let entries: Vec<_> = std::fs::read_dir(&dir)
        .expect("the cache directory")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "gcmap"))
        .collect();
    assert_eq!(entries.len(), 1, "{entries:?}");
    let bytes = std::fs::read(&entries[0]).expect("the entry");
    std::fs::write(&entries[0], &bytes[..bytes.len() / 2]).expect("truncated");
    let mut damaged = model(ResponseMode::Map, &cache);
    assert_eq!(*damaged.response_map().expect("builds again"), built);
    assert!(!damaged.response_map_from_cache());
    let one_thread = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("pool");
    let mut third = model(ResponseMode::Map, "off");
    let alone = one_thread.install(|| third.response_map().expect("builds").clone());
    assert_eq!(built, alone);
    let l = loads(9.3e3, 10e-6);
    assert_eq!(first.respond(&l).expect("map").0, third.respond(&l).expect("map").0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_envelope_beyond_the_window_is_narrowed_in_force() {
    // At 60 N/mm and a_e = 25 um the contact reaches past the 16 mm window of grits.
    let mut p = ModelParameters::default();
    p.ensemble.wheels = 2;
    p.response.normal_force_max = 60e3;
    let mut m = ContactModel::build(&p).expect("builds");
    let map = m.response_map().expect("builds, narrowed").clone();
    let why = map.narrowed.as_deref().expect("narrowed");
    assert!(why.contains("F_n' narrowed to at most") && why.contains("|z| <"), "{why}");
    assert!(
        map.envelope.normal_force_max < 60e3 && map.envelope.normal_force_max > p.response.normal_force_min
    );
    assert_eq!(map.requested, p.resolved().expect("resolves").response);
    let beyond = loads(0.5 * (map.envelope.normal_force_max + 60e3), 30e-6);
    assert!(matches!(
        m.respond(&loads(beyond.normal_force, 10e-6)),
        Ok((_, Source::OutsideEnvelope(_))) | Err(_)
    ));
}

#[test]
fn the_explicit_solver_solves_every_step_itself() {
    let mut p = ModelParameters::default();
    p.ensemble.wheels = 1;
    p.solver.kind = grinding_contact::parameters::SolverKind::Explicit;
    p.solver.max_steps = 10;
    let mut m = ContactModel::build(&p).expect("builds");
    let l = loads(9.3e3, 10e-6);
    let (answer, source) = m.respond(&l).expect("steps");
    assert_eq!(source, Source::Exact);
    assert!(!answer.converged, "ten time steps do not balance the wheel");
    assert!(m.built_response_map().is_none());
}

#[test]
fn a_map_whose_parts_do_not_fit_together_is_refused() {
    // As a hand-written FMU state could carry it: one coefficient short.
    let mut m = model(ResponseMode::Map, "");
    let map = m.response_map().expect("builds").clone();
    let mut value = serde_json::to_value(&map).expect("serialises");
    let coefficients = value["surfaces"][0]["surface"]["coefficients"].as_array_mut().expect("an array");
    coefficients.pop();
    let damaged: grinding_contact::response::ResponseMap = serde_json::from_value(value).expect("reads");
    let message = m.set_response_map(damaged).expect_err("refused").to_string();
    assert!(message.contains("do not fit together"), "{message}");
    assert!(m.set_response_map(map).is_ok());
}
