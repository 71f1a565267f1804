//! The proof that the single-precision factor leaves every wheel's window and balanced state
//! as the double-precision factor has them (docs/MODEL.md section 7): each wheel of each
//! designation and dressing is built twice from the same dressed wheel, its factor in double
//! and in single precision (`WheelModel::from_dressed_with_precision`), and solved in every validation case
//! of its dressing. One JSON line per (wheel, seed, dressing) with the change of the window
//! compliance columns and the factor figures, one per (case, seed) with both balanced states.
//!
//! cargo run --release --example single_precision -- FIRST_SEED LAST_SEED [WHEEL ...]
use grinding_contact::contact::GritColumn;
use grinding_contact::pipeline::{DressedWheel, PackedWheel, WheelModel, WheelResult};
use grinding_contact::solvers::Precision;
use grinding_contact::validation;
use rayon::prelude::*;

/// (largest, mean) over the window columns of ||c_single - c_double|| / ||c_double||, and the
/// largest change of a grit's normal self-compliance.
fn column_change(double: &[GritColumn], single: &[GritColumn]) -> [f64; 3] {
    let mut column = Vec::new();
    let mut own = 0.0f64;
    for (j, (a, b)) in double.iter().zip(single).enumerate() {
        column.push(a.relative_change(b, |_| true));
        own = own.max((b.normal[j].y / a.normal[j].y - 1.0).abs());
    }
    let max = column.iter().cloned().fold(0.0, f64::max);
    [max, column.iter().sum::<f64>() / column.len() as f64, own]
}

fn state(r: &grinding_contact::Result<WheelResult>) -> String {
    match r {
        Ok(r) => format!(
            "{{\"lc\":{:e},\"dmax\":{:e},\"nc\":{},\"defl\":{:e},\"fmean\":{:e},\"stiff\":{:e},\"converged\":{}}}",
            r.equilibrium.contact_length,
            r.equilibrium.peak_penetration,
            r.equilibrium.contacts.len(),
            r.deflection_max,
            r.force_mean,
            r.contact_stiffness,
            r.equilibrium.converged
        ),
        Err(e) => format!("{{\"error\":{:?}}}", e.to_string()),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let first: u64 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(1);
    let last: u64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(2);
    let wheels: Vec<String> =
        if args.len() > 3 { args[3..].to_vec() } else { vec!["A46I8V".into(), "A60K7V".into()] };
    let all = validation::validation_cases().unwrap();
    for wheel in &wheels {
        let cases: Vec<_> = all.iter().filter(|c| &c.wheel == wheel).collect();
        let lines: Vec<String> = (first..=last)
            .into_par_iter()
            .flat_map(|seed| {
                let mut out = Vec::new();
                let (p0, _) = validation::parameters_for_case(cases[0]).unwrap();
                let packed = PackedWheel::pack(&p0, seed).unwrap();
                for dressing in ['C', 'M', 'F'] {
                    let group: Vec<_> = cases.iter().filter(|c| c.dressing == dressing).collect();
                    let (p, _) = validation::parameters_for_case(group[0]).unwrap();
                    let dressed = DressedWheel::from_packing(&p, &packed).unwrap();
                    let mut built = Vec::new();
                    for precision in [Precision::Double, Precision::Single] {
                        let mut model = WheelModel::from_dressed_with_precision(&p, seed, dressed.clone(), precision).unwrap();
                        model.release_factor();
                        built.push(model);
                    }
                    let (double, single) = (&built[0], &built[1]);
                    let [col_max, col_mean, own] = column_change(double.window_columns(), single.window_columns());
                    let (sd, ss) = (double.solver_statistics(), single.solver_statistics());
                    out.push(format!(
                        "{{\"wheel\":\"{wheel}\",\"dressing\":\"{dressing}\",\"seed\":{seed},\"precision\":\"{:?}\",\"probe_error\":{:e},\"body_probe_error\":{:e},\"column_max\":{col_max:e},\"column_mean\":{col_mean:e},\"own_max\":{own:e},\"spin\":{:e},\"spin_double\":{:e},\"numeric_s\":{:e},\"numeric_s_double\":{:e},\"factor_s\":{:e},\"factor_s_double\":{:e},\"spin_s\":{:e},\"spin_s_double\":{:e},\"factor_bytes\":{},\"factor_bytes_double\":{}}}",
                        ss.precision,
                        ss.probe_error.unwrap_or(f64::NAN),
                        ss.body_probe_error.unwrap_or(f64::NAN),
                        single.spin_deflection,
                        double.spin_deflection,
                        ss.numeric_seconds,
                        sd.numeric_seconds,
                        single.times.factor_s,
                        double.times.factor_s,
                        single.times.spin_s,
                        double.times.spin_s,
                        ss.factor_bytes,
                        sd.factor_bytes
                    ));
                    let mut single = built.pop().unwrap();
                    let mut double = built.pop().unwrap();
                    for case in &group {
                        let (p, loads) = validation::parameters_for_case(case).unwrap();
                        out.push(format!(
                            "{{\"case\":\"{}\",\"seed\":{seed},\"double\":{},\"single\":{}}}",
                            case.name,
                            state(&double.solve(&p, &loads)),
                            state(&single.solve(&p, &loads))
                        ));
                    }
                }
                eprintln!("{wheel} seed {seed} done");
                out
            })
            .collect();
        for l in lines {
            println!("{l}");
        }
    }
}
