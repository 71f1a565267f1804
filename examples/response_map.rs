//! The response map against the exact ensemble (docs/MODEL.md section 10, docs/BENCHMARKS.md):
//! its build time, the smoothness of two 400-load sweeps in both modes (F_n' 2 -> 20 N/mm at
//! a = 10 um, and a 4 -> 20 um at F_n' = 10 N/mm, mu 0.55, a_e = a), the
//! time of one evaluation, and at the 12 validation loads the map's value against the exact
//! ensemble mean of the same wheels, in standard errors of that mean.
//!
//! cargo run --release --example response_map [wheels] [cases: all | sweeps | validation]
use std::time::Instant;

use grinding_contact::model::{ContactModel, ContactOutputs};
use grinding_contact::parameters::{Loads, ModelParameters, ResponseMode};
use grinding_contact::validation::{parameters_for_case, validation_cases};

/// Slope reversals of a sequence and the largest relative change between neighbours.
fn roughness(values: &[f64]) -> (usize, f64) {
    let slopes: Vec<f64> = values.windows(2).map(|w| w[1] - w[0]).filter(|d| *d != 0.0).collect();
    let reversals = slopes.windows(2).filter(|w| w[0].signum() != w[1].signum()).count();
    let jump = values.windows(2).map(|w| ((w[1] - w[0]) / w[0]).abs()).fold(0.0, f64::max);
    (reversals, jump)
}

fn sweep(model: &mut ContactModel, label: &str, loads: &[Loads]) {
    let mut rows: Vec<(Vec<f64>, Vec<f64>)> = Vec::new();
    for mode in [ResponseMode::Exact, ResponseMode::Map] {
        let outputs: Vec<ContactOutputs> = loads
            .iter()
            .map(|l| {
                let (o, source) = respond_in(model, mode, l);
                assert!(
                    mode == ResponseMode::Exact || source == grinding_contact::response::Source::Map,
                    "{source:?}"
                );
                o
            })
            .collect();
        rows.push((
            outputs.iter().map(|o| o.contact_length).collect(),
            outputs.iter().map(|o| o.contact_stiffness).collect(),
        ));
    }
    for (mode, (lc, k)) in ["exact", "map"].iter().zip(&rows) {
        let (rev, jump) = roughness(lc);
        let (krev, kjump) = roughness(k);
        println!(
            "{label:<26} {mode:<5}  l_c {:.3} -> {:.3} mm, slope reversals {rev:>3}, largest step {:>5.2}%;  stiffness reversals {krev:>3}, largest step {:>6.2}%",
            lc[0] * 1e3,
            lc[lc.len() - 1] * 1e3,
            jump * 100.0,
            kjump * 100.0
        );
    }
    let worst = rows[0].0.iter().zip(&rows[1].0).map(|(e, m)| ((m - e) / e).abs()).fold(0.0, f64::max);
    println!(
        "{label:<26} map against exact along the sweep: largest |difference| {:.2}% of l_c",
        worst * 100.0
    );
}

/// The outputs in `mode` (the model's parameters keep theirs; this sets the mode for the call).
fn respond_in(
    model: &mut ContactModel,
    mode: ResponseMode,
    loads: &Loads,
) -> (ContactOutputs, grinding_contact::response::Source) {
    match mode {
        ResponseMode::Exact => (model.solve(loads).unwrap(), grinding_contact::response::Source::Exact),
        ResponseMode::Map => model.respond(loads).unwrap(),
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let wheels: u32 = args.next().map(|s| s.parse().unwrap()).unwrap_or(4);
    let what = args.next().unwrap_or_else(|| "all".into());
    if what == "all" || what == "sweeps" {
        let mut p = ModelParameters::default();
        p.ensemble.wheels = wheels;
        p.process.use_machine_stiffness = false;
        p.packing.cache = "off".into();
        let start = Instant::now();
        let mut model = ContactModel::build(&p).unwrap();
        let built = start.elapsed().as_secs_f64();
        let start = Instant::now();
        let map = model.response_map().unwrap().clone();
        let mapped = start.elapsed().as_secs_f64();
        println!(
            "A46I8V-M defaults, {wheels} wheels, a_e = a: ensemble {built:.2} s, map {mapped:.3} s ({} design loads x {wheels} wheels; GCV smoothing of l_c {:?}; residual {:.1e}, unconverged wheels at a design load at most {})",
            map.design_points,
            map.contact_length_smoothing(),
            map.residual,
            map.unconverged_wheels
        );
        let n = 400;
        let forces: Vec<Loads> = (0..n)
            .map(|i| {
                let f = (2.0 + 18.0 * i as f64 / (n - 1) as f64) * 1e3;
                Loads { normal_force: f, tangential_force: 0.55 * f, set_depth: 10e-6 }
            })
            .collect();
        sweep(&mut model, "F_n' 2 -> 20 N/mm, a 10 um", &forces);
        let depths: Vec<Loads> = (0..n)
            .map(|i| Loads {
                normal_force: 10e3,
                tangential_force: 5.5e3,
                set_depth: (4.0 + 16.0 * i as f64 / (n - 1) as f64) * 1e-6,
            })
            .collect();
        sweep(&mut model, "a 4 -> 20 um, F_n' 10 N/mm", &depths);
        let start = Instant::now();
        let mut sink = 0.0;
        let evaluations = 20_000;
        for i in 0..evaluations {
            let l = &forces[i % n];
            sink += model.respond(l).unwrap().0.contact_length;
        }
        println!(
            "one map evaluation (respond, all outputs): {:.2} us (checksum {sink:.3e})",
            start.elapsed().as_secs_f64() / evaluations as f64 * 1e6
        );
        let start = Instant::now();
        let direction = Loads { normal_force: 1.0, tangential_force: 0.55, set_depth: 0.0 };
        for i in 0..evaluations {
            sink += model.tangent(&forces[i % n], &direction).unwrap().0.contact_length;
        }
        println!(
            "one map directional derivative (all outputs): {:.2} us (checksum {sink:.3e})",
            start.elapsed().as_secs_f64() / evaluations as f64 * 1e6
        );
    }
    if what == "all" || what == "validation" {
        println!(
            "\nat the 12 validation loads, {wheels} wheels (z = (map - exact) / s.e. of the exact mean):"
        );
        println!(
            "{:<12} {:>8} {:>8} {:>6} {:>6} | {:>8} {:>8} {:>6} | {:>6} {:>6} {:>6} | {:>8} {:>8} {:>6}",
            "case",
            "lc ex",
            "lc map",
            "se %",
            "z",
            "dMAX ex",
            "dMAX map",
            "z",
            "Nc ex",
            "Nc map",
            "z",
            "k ex",
            "k map",
            "z"
        );
        let mut worst: f64 = 0.0;
        let mut within = 0;
        for case in validation_cases().unwrap() {
            let (mut p, loads) = parameters_for_case(&case).unwrap();
            p.ensemble.wheels = wheels;
            p.response.mode = ResponseMode::Map;
            let mut model = ContactModel::build(&p).unwrap();
            let results = model.solve_wheels(&loads).unwrap();
            let n = results.len() as f64;
            let stats = |f: &dyn Fn(&grinding_contact::pipeline::WheelResult) -> f64| {
                let v: Vec<f64> = results.iter().map(f).collect();
                let mean = v.iter().sum::<f64>() / n;
                let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
                (mean, (var / n).sqrt())
            };
            let (map, source) = model.respond(&loads).unwrap();
            assert_eq!(source, grinding_contact::response::Source::Map);
            let lc = stats(&|r| r.equilibrium.contact_length);
            let dm = stats(&|r| r.equilibrium.peak_penetration);
            let nc = stats(&|r| r.equilibrium.contacts.len() as f64);
            let k = stats(&|r| r.contact_stiffness);
            // The map's stiffness is that of the ensemble's mean face level: set beside it the
            // exact mode's +-10% difference quotient taken of the mean face (same mu and a_e).
            let km = p.process.machine_stiffness;
            let case_ae = loads.set_depth - loads.normal_force / km;
            let mut face = |factor: f64| {
                let f = loads.normal_force * factor;
                let moved = Loads {
                    normal_force: f,
                    tangential_force: loads.tangential_force * factor,
                    set_depth: case_ae + f / km,
                };
                let r = model.solve_wheels(&moved).unwrap();
                r.iter().map(|w| w.equilibrium.face).sum::<f64>() / r.len() as f64
            };
            let mean_face_stiffness = 0.2 * loads.normal_force / (face(0.9) - face(1.1));
            let z = |m: f64, (mean, se): (f64, f64)| (m - mean) / se;
            let zs = [
                z(map.contact_length, lc),
                z(map.peak_penetration, dm),
                z(map.contacts_mean, nc),
                z(map.contact_stiffness, k),
            ];
            worst = worst.max(zs[0].abs());
            within += usize::from(zs[0].abs() <= 1.0);
            println!(
                "{:<12} {:>8.3} {:>8.3} {:>6.1} {:>6.2} | {:>8.2} {:>8.2} {:>6.2} | {:>6.1} {:>6.1} {:>6.2} | {:>8.2} {:>8.2} {:>6.2} {:>8.2} {:>6.3}",
                case.name,
                lc.0 * 1e3,
                map.contact_length * 1e3,
                lc.1 / lc.0 * 100.0,
                zs[0],
                dm.0 * 1e6,
                map.peak_penetration * 1e6,
                zs[1],
                nc.0,
                map.contacts_mean,
                zs[2],
                k.0 * 1e-9,
                map.contact_stiffness * 1e-9,
                zs[3],
                mean_face_stiffness * 1e-9,
                map.contact_stiffness / mean_face_stiffness
            );
        }
        println!("l_c within 1 s.e. in {within} of 12 cases; largest |z| {worst:.2}");
    }
}
