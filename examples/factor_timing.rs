//! Time of one wheel's factorisation, phase by phase, on one thread (docs/BENCHMARKS.md,
//! "Factorisation ordering"): each dressed wheel of a designation is factored as its build does
//! ([`WheelModel::from_packing`]: the window grits' elements last, then the spun state and the
//! window compliance), one JSON line per (seed, dressing, repetition) with the factor's size,
//! the ordering used, the wall time of each phase and the build's CPU time.
//!
//! cargo run --release --example factor_timing -- WHEEL FIRST_SEED LAST_SEED [REPETITIONS]
//!
//! Packings come from the cache (a cold seed is packed first, and that time is not counted).
//! To compare two revisions on a shared machine, run their binaries alternately, seed by
//! seed, and compare medians.
use grinding_contact::pipeline::{PackedWheel, WheelModel};
use grinding_contact::validation;

/// CPU time of the calling thread so far [s] (Linux: /proc/thread-self/schedstat; NaN
/// elsewhere). The factorisation runs on the calling thread (`Par::Seq`).
fn thread_cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|ns| ns.parse::<f64>().ok()))
        .map_or(f64::NAN, |ns| ns * 1e-9)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = "factor_timing WHEEL FIRST_SEED LAST_SEED [REPETITIONS]";
    let wheel = args.get(1).expect(usage).clone();
    let first: u64 = args.get(2).and_then(|s| s.parse().ok()).expect(usage);
    let last: u64 = args.get(3).and_then(|s| s.parse().ok()).expect(usage);
    let repetitions: usize = args.get(4).map_or(1, |s| s.parse().expect(usage));
    let cases: Vec<_> =
        validation::validation_cases().unwrap().into_iter().filter(|c| c.wheel == wheel).collect();
    assert!(!cases.is_empty(), "no validation case of wheel {wheel}");
    for seed in first..=last {
        let packed = PackedWheel::pack(&validation::parameters_for_case(&cases[0]).unwrap().0, seed).unwrap();
        for dressing in ['C', 'M', 'F'] {
            let case = cases.iter().find(|c| c.dressing == dressing).unwrap();
            let (parameters, _) = validation::parameters_for_case(case).unwrap();
            for repetition in 0..repetitions {
                let cpu = thread_cpu_seconds();
                let w = WheelModel::from_packing(&parameters, &packed).unwrap();
                let build_cpu_s = thread_cpu_seconds() - cpu;
                let s = w.solver_statistics();
                println!(
                    "{{\"wheel\":\"{wheel}\",\"seed\":{seed},\"dressing\":\"{dressing}\",\"repetition\":{repetition},\
                     \"free_dofs\":{},\"factor_nonzeros\":{},\"factor_mib\":{:.2},\"ordering\":\"{:?}\",\
                     \"assembly_s\":{:.4},\"ordering_s\":{:.4},\"numeric_s\":{:.4},\"factor_s\":{:.4},\
                     \"window_s\":{:.4},\"build_cpu_s\":{:.4}}}",
                    s.free_dofs,
                    s.factor_nonzeros,
                    s.factor_bytes as f64 / (1024.0 * 1024.0),
                    s.ordering,
                    s.assembly_seconds,
                    s.symbolic_seconds,
                    s.numeric_seconds,
                    w.times.factor_s,
                    w.times.window_s,
                    build_cpu_s
                );
            }
        }
    }
}
