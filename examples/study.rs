//! Per-wheel results of the validation cases under every combination of the open readings of
//! docs/MODEL.md, one JSON line per (case, seed, reading): the raw material of the studies in
//! docs/VALIDATION.md (scripts/study summarises them).
//!
//! cargo run --release --example study -- FIRST_SEED LAST_SEED [WHEEL] [--adopted]
//!
//! Readings varied: slice width (the data's b_s, or 8.0 d_g), Eq. 2 (overlap divides, as
//! printed), Eq. 21 (sin, cos), Eq. 16's y_p,MAX (deepest grit, largest in contact), the A-B
//! band (workpiece face, deepest tip). With --adopted only the model's defaults are run.
use grinding_contact::parameters::{CuttingArcReading, FractureAmplitudeRule, PeakDepthReading, ShawFactorReading};
use grinding_contact::validation;
use grinding_contact::wheel::properties::WheelProperties;
use grinding_contact::wheel_model::{PackedWheel, WheelModel};
use rayon::prelude::*;

fn main() {
    let args: Vec<String> = std::env::args().filter(|a| a != "--adopted").collect();
    let adopted = std::env::args().any(|a| a == "--adopted");
    let first: u64 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(1);
    let last: u64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(4);
    let wheel = args.get(3).cloned().unwrap_or_else(|| "A46I8V".into());
    let cases: Vec<_> = validation::validation_cases().unwrap().into_iter().filter(|c| c.wheel == wheel).collect();
    let widths: &[Option<f64>] = if adopted { &[None] } else { &[None, Some(8.0)] };
    let rules = if adopted { vec![None] } else { vec![Some(FractureAmplitudeRule::OverlapDivides), Some(FractureAmplitudeRule::AsPrinted)] };
    let factors = if adopted { vec![None] } else { vec![Some(ShawFactorReading::SineAsPrinted), Some(ShawFactorReading::CosineResultant)] };
    let depths = if adopted { vec![None] } else { vec![Some(PeakDepthReading::DeepestGrit), Some(PeakDepthReading::LargestInContact)] };
    let bands = if adopted { vec![None] } else { vec![Some(CuttingArcReading::WorkpieceFace), Some(CuttingArcReading::DeepestTip)] };
    let tasks: Vec<(u64, Option<f64>)> = (first..=last).flat_map(|s| widths.iter().map(move |w| (s, *w))).collect();
    let lines: Vec<String> = tasks
        .into_par_iter()
        .flat_map(|(seed, width)| {
            let inputs = |case| {
                let (mut p, loads) = validation::parameters_for_case(case).unwrap();
                if let Some(grains) = width {
                    let d_g = WheelProperties::from_parameters(&p.wheel).unwrap().mean_grain_diameter;
                    p.geometry.slice_width = Some(grains * d_g);
                }
                (p, loads)
            };
            let packed = PackedWheel::pack(&inputs(&cases[0]).0, seed).unwrap();
            let mut out = Vec::new();
            for dressing in ['C', 'M', 'F'] {
                let group: Vec<_> = cases.iter().filter(|c| c.dressing == dressing).collect();
                for rule in &rules {
                    let (mut p, _) = inputs(group[0]);
                    if let Some(r) = rule {
                        p.dressing.fracture_rule = *r;
                    }
                    let mut w = WheelModel::from_packing(&p, &packed).unwrap();
                    for case in &group {
                        let (_, loads) = inputs(case);
                        for factor in &factors {
                            for depth in &depths {
                                for band in &bands {
                                    let mut q = p.clone();
                                    if let (Some(f), Some(d), Some(b)) = (factor, depth, band) {
                                        q.contact.shaw_factor = *f;
                                        q.contact.peak_depth = *d;
                                        q.contact.cutting_arc = *b;
                                    }
                                    let reading = format!(
                                        "\"width\":\"{}\",\"rule\":\"{:?}\",\"factor\":\"{:?}\",\"depth\":\"{:?}\",\"band\":\"{:?}\"",
                                        width.map(|g| format!("{g} d_g")).unwrap_or_else(|| "data".into()),
                                        q.dressing.fracture_rule, q.contact.shaw_factor, q.contact.peak_depth, q.contact.cutting_arc
                                    );
                                    let line = match w.solve(&q, &loads) {
                                        Ok(r) => format!(
                                            "{{\"case\":\"{}\",\"seed\":{},{reading},\"lc\":{:e},\"dmax\":{:e},\"nc\":{},\"gdyn\":{:e},\"fmean\":{:e},\"fmax\":{:e},\"defl\":{:e},\"deflmean\":{:e},\"stiff\":{:e},\"converged\":{},\"residual\":{:e},\"iterations\":{}}}",
                                            case.name, seed, r.equilibrium.contact_length, r.equilibrium.peak_penetration,
                                            r.equilibrium.contacts.len(), r.grain_density, r.force_mean, r.force_max, r.deflection_max,
                                            r.deflection_mean, r.contact_stiffness, r.equilibrium.converged, r.equilibrium.residual,
                                            r.equilibrium.iterations
                                        ),
                                        Err(e) => format!("{{\"case\":\"{}\",\"seed\":{},{reading},\"error\":{:?}}}", case.name, seed, e.to_string()),
                                    };
                                    out.push(line);
                                }
                            }
                        }
                    }
                }
            }
            eprintln!("seed {seed} width {width:?} done");
            out
        })
        .collect();
    for l in lines {
        println!("{l}");
    }
}
