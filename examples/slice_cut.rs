//! The proof that a slice cut along z leaves the window unchanged (docs/MODEL.md section 2):
//! each A46I8V wheel is packed and dressed over the whole chord, then cut to |z| <= L with the
//! same elements, beams and grits ([`DressedWheel::cut`]), ends free or clamped. One JSON line
//! per (seed, dressing, L, ends) with the change of the window compliance columns, and one per
//! (case, seed, L, ends) with the balanced state (L = "whole" for the uncut wheel).
//!
//! cargo run --release --example slice_cut -- FIRST_SEED LAST_SEED [WHEEL]
//! Half-lengths in mm from SLICE_CUT_HALF_LENGTHS (default "10,12,16,20").
use grinding_contact::contact::GritColumn;
use grinding_contact::pipeline::{DressedWheel, PackedWheel, WheelModel, WheelResult};
use grinding_contact::validation;
use rayon::prelude::*;

/// Relative change of the compliance columns: (largest, mean) over the window columns of
/// ||c_cut - c_whole|| / ||c_whole||, and the same for the self-compliance (normal response
/// of a grit to its own normal force).
/// Only the grits in `zone` (rows and columns) count.
fn column_change(whole: &[GritColumn], cut: &[GritColumn], zone: &[bool]) -> [f64; 4] {
    let mut column = Vec::new();
    let mut own = Vec::new();
    for (j, (a, b)) in whole.iter().zip(cut).enumerate().filter(|(j, _)| zone[*j]) {
        column.push(a.relative_change(b, |i| zone[i]));
        own.push((b.normal[j].y / a.normal[j].y - 1.0).abs());
    }
    let max = |v: &[f64]| v.iter().cloned().fold(0.0, f64::max);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    [max(&column), mean(&column), max(&own), mean(&own)]
}

/// Half-length of the contact zone of the validation cases [m].
const CONTACT_ZONE: f64 = 5e-3;

fn state_line(case: &str, seed: u64, cut: &str, r: grinding_contact::Result<WheelResult>) -> String {
    match r {
        Ok(r) => format!(
            "{{\"case\":\"{case}\",\"seed\":{seed},\"cut\":\"{cut}\",\"lc\":{:e},\"dmax\":{:e},\"nc\":{},\"defl\":{:e},\"fmean\":{:e},\"stiff\":{:e},\"converged\":{}}}",
            r.equilibrium.contact_length,
            r.equilibrium.peak_penetration,
            r.equilibrium.contacts.len(),
            r.deflection_max,
            r.force_mean,
            r.contact_stiffness,
            r.equilibrium.converged
        ),
        Err(e) => format!("{{\"case\":\"{case}\",\"seed\":{seed},\"cut\":\"{cut}\",\"error\":{:?}}}", e.to_string()),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let first: u64 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(1);
    let last: u64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(2);
    let wheel = args.get(3).cloned().unwrap_or_else(|| "A46I8V".into());
    let half_lengths: Vec<f64> = std::env::var("SLICE_CUT_HALF_LENGTHS")
        .unwrap_or_else(|_| "10,12,16,20".into())
        .split(',')
        .map(|v| v.trim().parse::<f64>().unwrap() * 1e-3)
        .collect();
    let cases: Vec<_> =
        validation::validation_cases().unwrap().into_iter().filter(|c| c.wheel == wheel).collect();
    let lines: Vec<String> = (first..=last)
        .into_par_iter()
        .flat_map(|seed| {
            let mut out = Vec::new();
            // The whole chord, whatever the model's default length.
            let whole_chord = |case| {
                let (mut p, loads) = validation::parameters_for_case(case).unwrap();
                p.geometry.slice_length = None;
                (p, loads)
            };
            let packed = PackedWheel::pack(&whole_chord(&cases[0]).0, seed).unwrap();
            for dressing in ['C', 'M', 'F'] {
                let group: Vec<_> = cases.iter().filter(|c| c.dressing == dressing).collect();
                let (p, _) = whole_chord(group[0]);
                let dressed = DressedWheel::from_packing(&p, &packed).unwrap();
                let mut whole = WheelModel::from_dressed(&p, seed, dressed.clone()).unwrap();
                for case in &group {
                    let (p, loads) = whole_chord(case);
                    out.push(state_line(&case.name, seed, "whole", whole.solve(&p, &loads)));
                }
                for &l in &half_lengths {
                    for clamp in [false, true] {
                        let ends = if clamp { "clamped" } else { "free" };
                        let name = format!("{:.0} mm {ends}", 2e3 * l);
                        let mut cut = WheelModel::from_dressed(&p, seed, dressed.cut(l, clamp).unwrap()).unwrap();
                        let same = cut.window.len() == whole.window.len()
                            && cut.candidates.iter().zip(&whole.candidates).all(|(a, b)| a.depth == b.depth);
                        let zone = |half: f64| -> Vec<bool> {
                            whole.candidates.iter().map(|c| c.peak.z.abs() <= half).collect()
                        };
                        let [col_max, col_mean, own_max, own_mean] = if same {
                            column_change(whole.window_columns(), cut.window_columns(), &zone(f64::INFINITY))
                        } else {
                            [f64::NAN; 4]
                        };
                        // The contact zone: every contact of the validation cases lies within
                        // |z| < 5 mm.
                        let [zone_max, zone_mean, zone_own_max, zone_own_mean] = if same {
                            column_change(whole.window_columns(), cut.window_columns(), &zone(CONTACT_ZONE))
                        } else {
                            [f64::NAN; 4]
                        };
                        out.push(format!(
                            "{{\"dressing\":\"{dressing}\",\"seed\":{seed},\"cut\":\"{name}\",\"same_window\":{same},\"elements\":{},\"elements_whole\":{},\"factor_s\":{:e},\"factor_s_whole\":{:e},\"column_max\":{col_max:e},\"column_mean\":{col_mean:e},\"own_max\":{own_max:e},\"own_mean\":{own_mean:e},\"zone_max\":{zone_max:e},\"zone_mean\":{zone_mean:e},\"zone_own_max\":{zone_own_max:e},\"zone_own_mean\":{zone_own_mean:e},\"spin\":{:e},\"spin_whole\":{:e}}}",
                            cut.body.len(),
                            whole.body.len(),
                            cut.times.factor_s,
                            whole.times.factor_s,
                            cut.spin_deflection,
                            whole.spin_deflection
                        ));
                        for case in &group {
                            let (p, loads) = whole_chord(case);
                            out.push(state_line(&case.name, seed, &name, cut.solve(&p, &loads)));
                        }
                    }
                }
            }
            eprintln!("seed {seed} done");
            out
        })
        .collect();
    for l in lines {
        println!("{l}");
    }
}
