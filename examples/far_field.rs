//! Rigid far-field clusters against the full body: window compliance and factor cost.
//! cargo run --release --example far_field -- FIRST LAST [CASE]
use grinding_contact::pipeline::{DressedWheel, PackedWheel};
use grinding_contact::solvers::reduction::NO_CLUSTER;
use grinding_contact::solvers::StaticSolver;
use grinding_contact::validation;
use nalgebra::Vector3;
use std::collections::HashMap;

fn clusters(
    body: &grinding_contact::body::Body,
    keep: &[bool],
    inner: f64,
    cell: f64,
    growth: f64,
) -> Vec<u32> {
    let mut ids: HashMap<(i64, i64, i64, i64), u32> = HashMap::new();
    let mut out = vec![NO_CLUSTER; body.len()];
    for i in 0..body.len() {
        let p = body.positions[i];
        if body.clamped[i] || keep[i] || p.z.abs() <= inner {
            continue;
        }
        // Layer along z: sizes cell, cell*growth, ...
        let s = p.z.abs() - inner;
        let layer = if growth > 1.0 {
            ((1.0 + s * (growth - 1.0) / cell).ln() / growth.ln()).floor()
        } else {
            (s / cell).floor()
        };
        let size = cell * growth.powf(layer);
        let key =
            ((p.x / size).floor() as i64, (p.y / size).floor() as i64, layer as i64, p.z.signum() as i64);
        let next = ids.len() as u32;
        out[i] = *ids.entry(key).or_insert(next);
    }
    out
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let first: u64 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(1);
    let last: u64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(1);
    let case = validation::case(args.get(3).map(String::as_str).unwrap_or("A46I8V-M-10")).unwrap();
    let (p, _) = validation::parameters_for_case(&case).unwrap();
    let configs: Vec<(f64, f64, f64)> = std::env::var("FAR_FIELD")
        .unwrap_or_else(|_| "10,1,1;12,1,1;10,0.5,1;10,0.5,1.5".into())
        .split(';')
        .map(|c| {
            let v: Vec<f64> = c.split(',').map(|x| x.trim().parse().unwrap()).collect();
            (v[0] * 1e-3, v[1] * 1e-3, v[2])
        })
        .collect();
    for seed in first..=last {
        let dressed = DressedWheel::from_packing(&p, &PackedWheel::pack(&p, seed).unwrap()).unwrap();
        let body = &dressed.body;
        let mut window: Vec<usize> = (0..dressed.dressing.grits.len())
            .filter(|&g| dressed.dressing.grits[g].peak.z.abs() <= 8e-3)
            .collect();
        window
            .sort_by(|&a, &b| dressed.dressing.grits[a].peak.z.total_cmp(&dressed.dressing.grits[b].peak.z));
        let mut elements = Vec::new();
        for &g in &window {
            let e = dressed.dressing.grits[g].element as usize;
            if !elements.contains(&e) {
                elements.push(e);
            }
        }
        let points: Vec<(usize, Vector3<f64>)> = window
            .iter()
            .map(|&g| (dressed.dressing.grits[g].element as usize, dressed.dressing.grits[g].peak_offset))
            .collect();
        let mut keep = vec![false; body.len()];
        for &e in &elements {
            keep[e] = true;
        }
        let t = std::time::Instant::now();
        let full = StaticSolver::with_window(body, &elements).unwrap();
        let full_s = t.elapsed().as_secs_f64();
        let c_full = full.window_compliance(&points).unwrap();
        let fs = *full.statistics();
        println!(
            "{{\"seed\":{seed},\"config\":\"full\",\"dofs\":{},\"factor_nnz\":{},\"numeric_s\":{:.3},\"total_s\":{full_s:.3}}}",
            fs.free_dofs, fs.factor_nonzeros, fs.numeric_seconds
        );
        drop(full);
        for &(inner, cell, growth) in &configs {
            let c = clusters(body, &keep, inner, cell, growth);
            let t = std::time::Instant::now();
            let reduced = StaticSolver::with_clusters(body, &elements, Some(&c)).unwrap();
            let total_s = t.elapsed().as_secs_f64();
            let c_red = reduced.window_compliance(&points).unwrap();
            let rs = *reduced.statistics();
            let (mut max, mut sum, mut count, mut own) = (0.0f64, 0.0, 0, 0.0f64);
            let (mut max_inner, mut zmax) = (0.0f64, 0.0);
            for j in 0..window.len() {
                for dir in [1, 2] {
                    let col = 3 * j + dir;
                    let a = c_full.column(col);
                    let b = c_red.column(col);
                    let change = (b - a).norm() / a.norm();
                    if change > max {
                        max = change;
                        zmax = dressed.dressing.grits[window[j]].peak.z;
                    }
                    if dressed.dressing.grits[window[j]].peak.z.abs() <= 5e-3 {
                        max_inner = max_inner.max(change);
                    }
                    sum += change;
                    count += 1;
                    if dir == 1 {
                        own = own.max((c_red[(col, col)] / c_full[(col, col)] - 1.0).abs());
                    }
                }
            }
            println!(
                "{{\"seed\":{seed},\"config\":\"{},{},{}\",\"dofs\":{},\"factor_nnz\":{},\"numeric_s\":{:.3},\"total_s\":{total_s:.3},\"max\":{max:.3e},\"mean\":{:.3e},\"max_5mm\":{max_inner:.3e},\"own\":{own:.3e},\"z_of_max\":{zmax:.4}}}",
                inner * 1e3, cell * 1e3, growth, rs.free_dofs, rs.factor_nonzeros, rs.numeric_seconds, sum / count as f64
            );
        }
    }
}
