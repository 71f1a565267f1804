//! The reading of d_b, decided by the criterion of docs/VALIDATION.md ("The reading of d_b"):
//! every validation case under each `BondFractureReading`, seeds 1..=N, the score S of the
//! model's G_dyn against the measured one (12 cases) and of N_c and delta_MAX against the
//! paper's DEM (6 A46I8V cases), with its bootstrap standard error over the seeds. l_c is
//! printed after the score, not part of it.
//!
//! cargo run --release --example bond_fracture_study [wheels] [per-wheel.jsonl]
use grinding_contact::model::ContactModel;
use grinding_contact::report;
use grinding_contact::validation::{self, BondFractureReading, ValidationCase};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::io::Write;

/// One wheel's balanced state in one case.
#[derive(Clone, Copy)]
struct Wheel {
    converged: bool,
    contact_length: f64,
    contacts: f64,
    grain_density: f64,
    peak_penetration: f64,
}

/// Ensemble means over the converged wheels of `draw` (indices into `wheels`):
/// (l_c, N_c, G_dyn, delta_MAX).
fn means(wheels: &[Wheel], draw: &[usize]) -> [f64; 4] {
    let used: Vec<&Wheel> = draw.iter().map(|&k| &wheels[k]).filter(|w| w.converged).collect();
    let n = used.len().max(1) as f64;
    let m = |f: &dyn Fn(&Wheel) -> f64| used.iter().map(|w| f(w)).sum::<f64>() / n;
    [m(&|w| w.contact_length), m(&|w| w.contacts), m(&|w| w.grain_density), m(&|w| w.peak_penetration)]
}

/// The score S of the criterion: the mean of the 24 terms.
fn score(cases: &[ValidationCase], results: &[Vec<Wheel>], draw: &[usize]) -> f64 {
    let mut terms = Vec::new();
    for (case, wheels) in cases.iter().zip(results) {
        let [_, n_c, g, d] = means(wheels, draw);
        if let Some(g_meas) = case.experiment.grain_density {
            terms.push((g / g_meas - 1.0).abs() / 0.10);
        }
        if let Some(dem) = case.paper_dem {
            terms.push((n_c / dem.contacts - 1.0).abs() / 0.15);
            terms.push((d / dem.peak_penetration - 1.0).abs() / 0.25);
        }
    }
    terms.iter().sum::<f64>() / terms.len() as f64
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let wheels: u32 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(64);
    let mut lines = args.get(2).map(|p| std::io::BufWriter::new(std::fs::File::create(p).unwrap()));
    let cases = validation::validation_cases().unwrap();
    let mut all: Vec<Vec<Vec<Wheel>>> = Vec::new();
    for reading in BondFractureReading::ALL {
        let mut results: Vec<Vec<Wheel>> = vec![Vec::new(); cases.len()];
        for groups in report::case_groups(&cases).chunk_by(|a, b| a[0].wheel == b[0].wheel) {
            let (first, _) = report::case_inputs_with(&groups[0][0], wheels, reading).unwrap();
            let packings = ContactModel::pack(&first, &|_| {}).unwrap();
            for group in groups {
                let (parameters, _) = report::case_inputs_with(&group[0], wheels, reading).unwrap();
                let mut model = ContactModel::from_packings(&parameters, &packings, &|_| {}).unwrap();
                for case in group {
                    let (_, loads) = report::case_inputs_with(case, wheels, reading).unwrap();
                    let solved = model.solve_wheels(&loads).unwrap();
                    let ci = cases.iter().position(|c| c.name == case.name).unwrap();
                    for (k, r) in solved.iter().enumerate() {
                        let w = Wheel {
                            converged: r.equilibrium.converged,
                            contact_length: r.equilibrium.contact_length,
                            contacts: r.equilibrium.contacts.len() as f64,
                            grain_density: r.grain_density,
                            peak_penetration: r.equilibrium.peak_penetration,
                        };
                        if let Some(out) = lines.as_mut() {
                            writeln!(
                                out,
                                "{{\"reading\":\"{}\",\"case\":\"{}\",\"seed\":{},\"converged\":{},\"l_c\":{:e},\"N_c\":{},\"G_dyn\":{:e},\"delta_max\":{:e},\"d_b\":{:e}}}",
                                reading.name(),
                                case.name,
                                parameters.packing.seed + k as u64,
                                w.converged,
                                w.contact_length,
                                w.contacts,
                                w.grain_density,
                                w.peak_penetration,
                                parameters.dressing.bond_fracture_depth.unwrap_or(0.0)
                            )
                            .unwrap();
                        }
                        results[ci].push(w);
                    }
                    eprintln!("{} {} done", reading.name(), case.name);
                }
            }
        }
        all.push(results);
    }

    let n = wheels as usize;
    let full: Vec<usize> = (0..n).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(20_261_219);
    let draws: Vec<Vec<usize>> =
        (0..1000).map(|_| (0..n).map(|_| rng.random_range(0..n)).collect()).collect();
    let scores: Vec<Vec<f64>> =
        all.iter().map(|results| draws.iter().map(|d| score(&cases, results, d)).collect()).collect();
    let sd = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
    };
    println!("seeds 1-{wheels}; S = mean of the 24 terms (G_dyn 12 cases /0.10, N_c and delta_MAX 6 A46I8V cases /0.15, /0.25)");
    for (r, reading) in BondFractureReading::ALL.iter().enumerate() {
        let unconverged: usize = all[r].iter().map(|ws| ws.iter().filter(|w| !w.converged).count()).sum();
        println!(
            "{:<9} S = {:.3} ± {:.3}   unconverged wheels {unconverged}",
            reading.name(),
            score(&cases, &all[r], &full),
            sd(&scores[r])
        );
    }
    let diff: Vec<f64> = scores[1].iter().zip(&scores[0]).map(|(b, a)| b - a).collect();
    println!(
        "S({}) - S({}) = {:.3} ± {:.3}",
        BondFractureReading::ALL[1].name(),
        BondFractureReading::ALL[0].name(),
        score(&cases, &all[1], &full) - score(&cases, &all[0], &full),
        sd(&diff)
    );
    println!();
    println!(
        "{:<12} {:>9} {:>6} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7}   (l_c after the choice: model mm / exp mm)",
        "case", "reading", "d_b", "G_dyn", "meas", "err%", "N_c", "paper", "dMAX", "paper", "l_c"
    );
    for (ci, case) in cases.iter().enumerate() {
        for (r, reading) in BondFractureReading::ALL.iter().enumerate() {
            let [l, n_c, g, d] = means(&all[r][ci], &full);
            let d_b = validation::bond_fracture_depth_for_case(case, *reading).unwrap();
            let g_meas = case.experiment.grain_density;
            println!(
                "{:<12} {:>9} {:>6.1} {:>7.3} {:>7} {:>7} {:>7.1} {:>7} {:>7.2} {:>7} {:>7.3} {:>7}",
                case.name,
                reading.name(),
                d_b * 1e6,
                g * 1e-6,
                g_meas.map(|m| format!("{:.2}", m * 1e-6)).unwrap_or("-".into()),
                g_meas.map(|m| format!("{:+.1}", 100.0 * (g / m - 1.0))).unwrap_or("-".into()),
                n_c,
                case.paper_dem.map(|p| format!("{:.1}", p.contacts)).unwrap_or("-".into()),
                d * 1e6,
                case.paper_dem.map(|p| format!("{:.2}", p.peak_penetration * 1e6)).unwrap_or("-".into()),
                l * 1e3,
                case.experiment.contact_length.map(|e| format!("{:.2}", e * 1e3)).unwrap_or("-".into()),
            );
        }
    }
}
