//! Study of the open readings on the A46I8V cases (docs/MODEL.md, docs/VALIDATION.md):
//! l_c per case and mean |error| for the adopted model and its alternatives.
//! cargo run --release --example readings [wheels]
use grinding_contact::contact::{self, RigidWheel};
use grinding_contact::parameters::{CuttingArcReading, FractureAmplitudeRule};
use grinding_contact::pipeline::WheelModel;
use grinding_contact::validation;
use rayon::prelude::*;

fn main() {
    let wheels: u64 = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(4);
    let cases: Vec<_> = validation::validation_cases()
        .unwrap()
        .into_iter()
        .filter(|c| c.experiment.contact_length.is_some())
        .collect();
    let variants = ["adopted", "rigid wheel", "A-B band from tip", "Eq. 2 as printed"];
    let mut table = vec![vec![0.0; cases.len()]; variants.len()];
    let mut dmax = vec![vec![0.0; cases.len()]; variants.len()];
    for (ci, case) in cases.iter().enumerate() {
        let (p, loads) = validation::parameters_for_case(case).unwrap();
        let mut printed = p.clone();
        printed.dressing.fracture_rule = FractureAmplitudeRule::AsPrinted;
        let runs: Vec<[(f64, f64); 4]> = (0..wheels)
            .into_par_iter()
            .map(|k| {
                let seed = p.packing.seed + k;
                let mut w = WheelModel::build(&p, seed).unwrap();
                let base = w.solve(&p, &loads).unwrap().equilibrium;
                let s = w.contact_settings(&p, &loads).unwrap();
                let rigid = contact::solve(&w.candidates, &mut RigidWheel, &s).unwrap();
                let mut face = p.clone();
                face.contact.cutting_arc = CuttingArcReading::DeepestTip;
                let face = w.solve(&face, &loads).unwrap().equilibrium;
                let mut wp = WheelModel::build(&printed, seed).unwrap();
                let pr = wp.solve(&printed, &loads).unwrap().equilibrium;
                [base, rigid, face, pr].map(|e| (e.contact_length, e.peak_penetration))
            })
            .collect();
        for v in 0..variants.len() {
            table[v][ci] = runs.iter().map(|r| r[v].0).sum::<f64>() / wheels as f64;
            dmax[v][ci] = runs.iter().map(|r| r[v].1).sum::<f64>() / wheels as f64;
        }
        eprintln!("{} done", case.name);
    }
    print!("{:<22}", "reading");
    for c in &cases {
        print!(" {:>12}", c.name);
    }
    println!(" {:>8} {:>8}", "mean|e|", "worst");
    print!("{:<22}", "experiment l_c mm");
    for c in &cases {
        print!(" {:>12.2}", c.experiment.contact_length.unwrap() * 1e3);
    }
    println!();
    for (v, name) in variants.iter().enumerate() {
        print!("{:<22}", name);
        let mut errs = Vec::new();
        for (ci, c) in cases.iter().enumerate() {
            let e = 100.0 * (table[v][ci] / c.experiment.contact_length.unwrap() - 1.0);
            errs.push(e.abs());
            print!(" {:>5.2} ({:+4.0}%)", table[v][ci] * 1e3, e);
        }
        println!(
            " {:>7.1}% {:>7.1}%",
            errs.iter().sum::<f64>() / errs.len() as f64,
            errs.iter().cloned().fold(0.0, f64::max)
        );
        print!("{:<22}", "  delta_MAX um");
        for d in &dmax[v] {
            print!(" {:>12.2}", d * 1e6);
        }
        println!();
    }
}
