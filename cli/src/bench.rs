//! `grindcontact bench`: the speed and memory figures of one wheel (docs/BENCHMARKS.md).
//! Figures are printed and written, never asserted.

use std::time::Instant;

use grinding_contact::model::ContactModel;
use grinding_contact::pipeline::{BuildTimes, WheelModel};
use grinding_contact::solvers::{ConstantLoad, ExplicitSettings, ExplicitSolver, Precision};
use grinding_contact::validation;
use serde::Serialize;

/// Time steps of the explicit throughput measurement.
const THROUGHPUT_STEPS: u64 = 300;

/// The figures of one wheel.
#[derive(Debug, Serialize)]
pub struct WheelBench {
    pub wheel: String,
    pub case: String,
    pub n_elements: usize,
    pub n_beams: usize,
    pub window_grits: usize,
    /// Stage times of the build [s].
    pub stages: BuildTimes,
    pub build_s: f64,
    pub factor_assembly_s: f64,
    pub factor_symbolic_s: f64,
    pub factor_numeric_s: f64,
    pub factor_nonzeros: usize,
    /// The fill-reducing ordering that won.
    pub factor_ordering: String,
    pub factor_mib: f64,
    /// The arithmetic of the factor.
    pub factor_precision: Precision,
    /// The single-precision factor's error on the window under the probe load, if one was
    /// made [-].
    pub factor_probe_error: Option<f64>,
    pub free_dofs: usize,
    pub peak_rss_mib: f64,
    /// One static solve of the case's loads: the balanced state and the two states of the
    /// stiffness secant, first time and again [s].
    pub equilibrium_cold_s: f64,
    pub equilibrium_warm_s: f64,
    pub explicit_time_step_s: f64,
    pub explicit_bond_updates_per_s: f64,
    pub explicit_bond_updates_per_s_two_threads: f64,
    pub explicit_equilibrium_s: Option<f64>,
    pub explicit_equilibrium_steps: Option<u64>,
    pub explicit_over_static: Option<f64>,
    pub explicit_over_static_with_factorisation: Option<f64>,
    /// Wheels of the ensemble built and solved (the model's default).
    pub ensemble_wheels: u32,
    pub ensemble_build_and_solve_s: f64,
}

/// Peak resident memory of this process so far [MiB] (VmHWM).
pub fn peak_rss_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|kb| kb.parse::<f64>().ok())
        .map(|kb| kb / 1024.0)
        .unwrap_or(f64::NAN)
}

/// Bond updates per second of [`THROUGHPUT_STEPS`] explicit steps under the centrifugal
/// load, on a rayon pool of `threads`.
fn explicit_throughput(wheel: &WheelModel, threads: usize) -> Result<(f64, f64), String> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| e.to_string())?;
    pool.install(|| {
        let settings =
            ExplicitSettings { max_steps: THROUGHPUT_STEPS, tolerance: 1e-300, ..Default::default() };
        let mut explicit = ExplicitSolver::new(&wheel.body, settings).map_err(|e| e.to_string())?;
        let mut load = ConstantLoad(wheel.centrifugal_load().to_vec());
        let outcome = explicit.run(&mut load, None).map_err(|e| e.to_string())?;
        Ok((explicit.stable_time_step(), outcome.bond_updates_per_second))
    })
}

/// Measures one wheel on the validation case `case_name`.
pub fn bench_wheel(case_name: &str, explicit_equilibrium: bool) -> Result<WheelBench, String> {
    let err = |e: grinding_contact::Error| e.to_string();
    let case = validation::case(case_name).map_err(err)?;
    let (parameters, loads) = validation::parameters_for_case(&case).map_err(err)?;
    let start = Instant::now();
    let mut wheel = WheelModel::build(&parameters, parameters.packing.seed).map_err(err)?;
    let build_s = start.elapsed().as_secs_f64();
    let stats = *wheel.solver_statistics();
    let peak_rss_mib = peak_rss_mib();

    let start = Instant::now();
    wheel.solve(&parameters, &loads).map_err(err)?;
    let equilibrium_cold_s = start.elapsed().as_secs_f64();
    let start = Instant::now();
    wheel.solve(&parameters, &loads).map_err(err)?;
    let equilibrium_warm_s = start.elapsed().as_secs_f64();

    let (explicit_time_step_s, explicit_bond_updates_per_s) = explicit_throughput(&wheel, 1)?;
    let (_, explicit_bond_updates_per_s_two_threads) = explicit_throughput(&wheel, 2)?;
    let (explicit_equilibrium_s, explicit_equilibrium_steps) = if explicit_equilibrium {
        let start = Instant::now();
        let (_, outcome) = wheel.solve_explicit(&parameters, &loads).map_err(err)?;
        (Some(start.elapsed().as_secs_f64()), Some(outcome.steps))
    } else {
        (None, None)
    };
    // The static side: the solve (3 equilibria), and that solve with the factorisation and
    // the window columns it needs (both sides are given the built, spun wheel).
    let with_factorisation = equilibrium_cold_s + wheel.times.factor_s + wheel.times.window_s;

    // The default ensemble, as the case's parameters have it.
    let ensemble_wheels = parameters.ensemble.wheels;
    let start = Instant::now();
    ContactModel::build_factoring(&parameters).map_err(err)?.solve(&loads).map_err(err)?;
    let ensemble_build_and_solve_s = start.elapsed().as_secs_f64();

    Ok(WheelBench {
        wheel: case.wheel.clone(),
        case: case.name.clone(),
        n_elements: wheel.body.len(),
        n_beams: wheel.body.beams.len(),
        window_grits: wheel.window.len(),
        stages: wheel.times,
        build_s,
        factor_assembly_s: stats.assembly_seconds,
        factor_symbolic_s: stats.symbolic_seconds,
        factor_numeric_s: stats.numeric_seconds,
        factor_nonzeros: stats.factor_nonzeros,
        factor_ordering: format!("{:?}", stats.ordering),
        factor_mib: stats.factor_bytes as f64 / (1024.0 * 1024.0),
        factor_precision: stats.precision,
        factor_probe_error: stats.probe_error,
        free_dofs: stats.free_dofs,
        peak_rss_mib,
        equilibrium_cold_s,
        equilibrium_warm_s,
        explicit_time_step_s,
        explicit_bond_updates_per_s,
        explicit_bond_updates_per_s_two_threads,
        explicit_equilibrium_s,
        explicit_equilibrium_steps,
        explicit_over_static: explicit_equilibrium_s.map(|s| s / equilibrium_cold_s),
        explicit_over_static_with_factorisation: explicit_equilibrium_s.map(|s| s / with_factorisation),
        ensemble_wheels,
        ensemble_build_and_solve_s,
    })
}

/// Prints the figures of one wheel.
pub fn print(b: &WheelBench) {
    let t = &b.stages;
    println!(
        "{} ({}): {} elements, {} beams, {} window grits",
        b.wheel, b.case, b.n_elements, b.n_beams, b.window_grits
    );
    println!("  build                    {:8.3} s, of which", b.build_s);
    println!("    pack + bond            {:8.3} s", t.pack_s);
    println!("    calibration lookup     {:8.6} s", t.lookup_s);
    println!("    body + dressing        {:8.3} s", t.dress_s);
    println!(
        "    factorisation          {:8.3} s (assembly {:.3}, ordering {:.3}, numeric {:.3}); {} free DOFs",
        t.factor_s, b.factor_assembly_s, b.factor_symbolic_s, b.factor_numeric_s, b.free_dofs
    );
    println!("    spun state             {:8.3} s", t.spin_s);
    println!("    window compliance      {:8.3} s", t.window_s);
    println!(
        "  factor                   {:8.1} MiB ({} entries, ordering {}, {} precision{})",
        b.factor_mib,
        b.factor_nonzeros,
        b.factor_ordering,
        format!("{:?}", b.factor_precision).to_lowercase(),
        b.factor_probe_error.map(|e| format!(", probe error {e:.1e}")).unwrap_or_default()
    );
    println!("  peak resident memory     {:8.1} MiB (after the build)", b.peak_rss_mib);
    println!(
        "  static solve (3 equil.)  {:8.5} s first, {:.5} s again",
        b.equilibrium_cold_s, b.equilibrium_warm_s
    );
    println!(
        "  explicit                 {:8.3e} s step, {:.3e} bond updates/s on one thread, {:.3e} on two",
        b.explicit_time_step_s, b.explicit_bond_updates_per_s, b.explicit_bond_updates_per_s_two_threads
    );
    if let (Some(s), Some(n), Some(r), Some(f)) = (
        b.explicit_equilibrium_s,
        b.explicit_equilibrium_steps,
        b.explicit_over_static,
        b.explicit_over_static_with_factorisation,
    ) {
        println!("  explicit equilibrium     {s:8.2} s ({n} steps): {r:.0} x the static solve, {f:.1} x it with the factorisation");
    }
    let label = format!("{}-wheel build + solve", b.ensemble_wheels);
    println!("  {label:<25}{:8.2} s", b.ensemble_build_and_solve_s);
}
