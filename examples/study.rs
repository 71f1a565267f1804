//! Per-wheel results of the validation cases under every combination of the open readings of
//! docs/MODEL.md, one JSON line per (case, seed, reading): the raw material of the studies in
//! docs/VALIDATION.md (scripts/study summarises them).
//!
//! cargo run --release --example study -- FIRST_SEED LAST_SEED [WHEEL] [--adopted]
//!
//! Readings varied: slice width (the data's b_s, or 8.0 d_g), Eq. 2 (overlap divides, as
//! printed), Eq. 21 (sin, cos), Eq. 16's y_p,MAX (deepest grit, largest in contact), the A-B
//! band (workpiece face, deepest tip). With --adopted only the model's defaults are run, with
//! two probes of the wheel's compliance beside them: the same wheels rigid (`wheel: "rigid"`)
//! and built with E_s / 4 (`wheel: "soft4"`). STUDY_WHOLE_CHORD=1 models the whole chord (no
//! probes) instead of the default 40 mm slice.
use grinding_contact::contact::{self, RigidWheel};
use grinding_contact::parameters::{
    CuttingArcReading, FractureAmplitudeRule, PeakDepthReading, ShawFactorReading,
};
use grinding_contact::pipeline::{PackedWheel, WheelModel};
use grinding_contact::validation;
use grinding_contact::wheel::properties::WheelProperties;
use rayon::prelude::*;

fn main() {
    let args: Vec<String> = std::env::args().filter(|a| a != "--adopted").collect();
    let adopted = std::env::args().any(|a| a == "--adopted");
    let first: u64 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(1);
    let last: u64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(4);
    let wheel = args.get(3).cloned().unwrap_or_else(|| "A46I8V".into());
    let cases: Vec<_> =
        validation::validation_cases().unwrap().into_iter().filter(|c| c.wheel == wheel).collect();
    // Slice widths: the model's default (None), Table 1's b_s (0.0 here), or k d_g.
    // STUDY_WIDTHS_GRAINS="6.8,8.0,10" runs the adopted readings at those widths instead.
    let swept: Vec<Option<f64>> = std::env::var("STUDY_WIDTHS_GRAINS")
        .map(|v| v.split(',').map(|w| Some(w.trim().parse::<f64>().unwrap())).collect())
        .unwrap_or_default();
    // STUDY_WHOLE_CHORD=1 models the whole chord instead of the default 40 mm slice.
    let whole_chord = std::env::var("STUDY_WHOLE_CHORD").is_ok_and(|v| v == "1");
    let probes = adopted && swept.is_empty() && !whole_chord;
    let widths: &[Option<f64>] = if !swept.is_empty() {
        &swept
    } else if adopted {
        &[None]
    } else {
        &[Some(0.0), Some(8.0)]
    };
    let rules = if adopted {
        vec![None]
    } else {
        vec![Some(FractureAmplitudeRule::OverlapDivides), Some(FractureAmplitudeRule::AsPrinted)]
    };
    let factors = if adopted {
        vec![None]
    } else {
        vec![Some(ShawFactorReading::SineAsPrinted), Some(ShawFactorReading::CosineResultant)]
    };
    let depths = if adopted {
        vec![None]
    } else {
        vec![Some(PeakDepthReading::DeepestGrit), Some(PeakDepthReading::LargestInContact)]
    };
    let bands = if adopted {
        vec![None]
    } else {
        vec![Some(CuttingArcReading::WorkpieceFace), Some(CuttingArcReading::DeepestTip)]
    };
    let tasks: Vec<(u64, Option<f64>)> =
        (first..=last).flat_map(|s| widths.iter().map(move |w| (s, *w))).collect();
    let line = |case: &str,
                seed: u64,
                reading: &str,
                r: Result<grinding_contact::pipeline::WheelResult, grinding_contact::Error>| {
        match r {
        Ok(r) => format!(
            "{{\"case\":\"{}\",\"seed\":{},{reading},\"lc\":{:e},\"dmax\":{:e},\"nc\":{},\"gdyn\":{:e},\"fmean\":{:e},\"fmax\":{:e},\"defl\":{:e},\"deflmean\":{:e},\"stiff\":{:e},\"converged\":{},\"residual\":{:e},\"iterations\":{}}}",
            case, seed, r.equilibrium.contact_length, r.equilibrium.peak_penetration,
            r.equilibrium.contacts.len(), r.grain_density, r.force_mean, r.force_max, r.deflection_max,
            r.deflection_mean, r.contact_stiffness, r.equilibrium.converged, r.equilibrium.residual,
            r.equilibrium.iterations
        ),
        Err(e) => format!("{{\"case\":\"{}\",\"seed\":{},{reading},\"error\":{:?}}}", case, seed, e.to_string()),
    }
    };
    let lines: Vec<String> = tasks
        .into_par_iter()
        .flat_map(|(seed, width)| {
            let inputs = |case| {
                let (mut p, loads) = validation::parameters_for_case(case).unwrap();
                if whole_chord {
                    p.geometry.slice_length = None;
                }
                match width {
                    Some(0.0) => p.geometry.slice_width = Some(validation::wheel_record(&wheel).unwrap().model_width),
                    Some(grains) => {
                        let d_g = WheelProperties::from_parameters(&p.wheel).unwrap().mean_grain_diameter;
                        p.geometry.slice_width = Some(grains * d_g);
                    }
                    None => {}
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
                    let mut soft = probes.then(|| {
                        let mut p = p.clone();
                        let e_s = WheelProperties::from_parameters(&p.wheel).unwrap().young_modulus;
                        p.wheel.young_modulus = Some(e_s / 4.0);
                        // E_s does not enter the packing: the same packing, from the cache.
                        (WheelModel::from_packing(&p, &PackedWheel::pack(&p, seed).unwrap()).unwrap(), p)
                    });
                    for case in &group {
                        if let Some((ws, ps)) = soft.as_mut() {
                            let (_, loads) = inputs(case);
                            let reading = format!(
                                "\"width\":\"default\",\"rule\":\"{:?}\",\"factor\":\"{:?}\",\"depth\":\"{:?}\",\"band\":\"{:?}\",\"wheel\":\"soft4\"",
                                ps.dressing.fracture_rule, ps.contact.shaw_factor, ps.contact.peak_depth, ps.contact.cutting_arc
                            );
                            out.push(line(&case.name, seed, &reading, ws.solve(ps, &loads)));
                        }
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
                                        match width {
                                            Some(0.0) => "data".to_string(),
                                            Some(g) => format!("{g} d_g"),
                                            None => "default".to_string(),
                                        },
                                        q.dressing.fracture_rule, q.contact.shaw_factor, q.contact.peak_depth, q.contact.cutting_arc
                                    );
                                    out.push(line(&case.name, seed, &format!("{reading},\"wheel\":\"dem\""), w.solve(&q, &loads)));
                                    if probes {
                                        // The same wheel rigid: Eq. 15-17 on the unloaded peaks.
                                        let rigid = w.contact_settings(&q, &loads).and_then(|s| {
                                            let state = contact::solve(&w.candidates, &mut RigidWheel, &s)?;
                                            let n_c = state.contacts.len() as f64;
                                            Ok(grinding_contact::pipeline::WheelResult {
                                                force_mean: state.contacts.iter().map(|c| c.force).sum::<f64>() / n_c.max(1.0),
                                                force_max: state.contacts.iter().map(|c| c.force).fold(0.0, f64::max),
                                                grain_density: n_c / (state.contact_length * w.slice.width),
                                                deflection_max: 0.0,
                                                deflection_mean: 0.0,
                                                contact_stiffness: 0.0,
                                                pressure_profile: [0.0; grinding_contact::model::PRESSURE_PROFILE_POINTS],
                                                equilibrium: state,
                                            })
                                        });
                                        out.push(line(&case.name, seed, &format!("{reading},\"wheel\":\"rigid\""), rigid));
                                    }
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
