//! `grindcontact bench`: the speed and memory figures of one wheel (docs/BENCHMARKS.md).
//! Figures are printed and written, never asserted.

use std::time::Instant;

use grinding_contact::model::ContactModel;
use grinding_contact::solvers::{ConstantLoad, ExplicitSettings, ExplicitSolver};
use grinding_contact::validation;
use grinding_contact::wheel_model::WheelModel;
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
    pub pack_bond_s: f64,
    pub build_s: f64,
    pub factor_assembly_s: f64,
    pub factor_symbolic_s: f64,
    pub factor_numeric_s: f64,
    pub factor_nonzeros: usize,
    pub factor_mib: f64,
    pub free_dofs: usize,
    pub peak_rss_mib: f64,
    pub equilibrium_cold_s: f64,
    pub equilibrium_warm_s: f64,
    pub explicit_time_step_s: f64,
    pub explicit_steps_per_s: f64,
    pub explicit_bond_updates_per_s: f64,
    pub explicit_equilibrium_s: Option<f64>,
    pub explicit_equilibrium_steps: Option<u64>,
    pub explicit_over_static: Option<f64>,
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

/// Measures one wheel on the validation case `case_name`.
pub fn bench_wheel(case_name: &str, explicit_equilibrium: bool) -> Result<WheelBench, String> {
    let err = |e: grinding_contact::Error| e.to_string();
    let case = validation::case(case_name).map_err(err)?;
    let (parameters, loads) = validation::parameters_for_case(&case).map_err(err)?;
    let start = Instant::now();
    let mut wheel = WheelModel::build(&parameters, parameters.packing.seed).map_err(err)?;
    let build_s = start.elapsed().as_secs_f64();
    let stats = wheel.solver_statistics().clone();
    let peak_rss_mib = peak_rss_mib();

    let start = Instant::now();
    wheel.solve(&parameters, &loads).map_err(err)?;
    let equilibrium_cold_s = start.elapsed().as_secs_f64();
    let start = Instant::now();
    wheel.solve(&parameters, &loads).map_err(err)?;
    let equilibrium_warm_s = start.elapsed().as_secs_f64();

    let settings = ExplicitSettings { max_steps: THROUGHPUT_STEPS, tolerance: 1e-300, ..Default::default() };
    let mut explicit = ExplicitSolver::new(&wheel.body, settings).map_err(err)?;
    let mut load = ConstantLoad(wheel.centrifugal_load().to_vec());
    let outcome = explicit.run(&mut load, None).map_err(err)?;
    let (explicit_equilibrium_s, explicit_equilibrium_steps, explicit_over_static) = if explicit_equilibrium {
        let start = Instant::now();
        let (_, outcome) = wheel.solve_explicit(&parameters, &loads).map_err(err)?;
        let seconds = start.elapsed().as_secs_f64();
        (Some(seconds), Some(outcome.steps), Some(seconds / equilibrium_cold_s))
    } else {
        (None, None, None)
    };

    let mut ensemble = parameters.clone();
    ensemble.ensemble.wheels = 4;
    let start = Instant::now();
    ContactModel::build(&ensemble).map_err(err)?.solve(&loads).map_err(err)?;
    let ensemble_build_and_solve_s = start.elapsed().as_secs_f64();

    Ok(WheelBench {
        wheel: case.wheel.clone(),
        case: case.name.clone(),
        n_elements: wheel.body.len(),
        n_beams: wheel.body.beams.len(),
        pack_bond_s: wheel.report.build_s,
        build_s,
        factor_assembly_s: stats.assembly_seconds,
        factor_symbolic_s: stats.symbolic_seconds,
        factor_numeric_s: stats.numeric_seconds,
        factor_nonzeros: stats.factor_nonzeros,
        factor_mib: stats.factor_bytes as f64 / (1024.0 * 1024.0),
        free_dofs: stats.free_dofs,
        peak_rss_mib,
        equilibrium_cold_s,
        equilibrium_warm_s,
        explicit_time_step_s: explicit.stable_time_step(),
        explicit_steps_per_s: outcome.steps as f64 / outcome.seconds,
        explicit_bond_updates_per_s: outcome.bond_updates_per_second,
        explicit_equilibrium_s,
        explicit_equilibrium_steps,
        explicit_over_static,
        ensemble_build_and_solve_s,
    })
}

/// Prints the figures of one wheel.
pub fn print(b: &WheelBench) {
    println!("{} ({}): {} elements, {} beams", b.wheel, b.case, b.n_elements, b.n_beams);
    println!("  pack + bond              {:8.2} s", b.pack_bond_s);
    println!("  whole build              {:8.2} s (pack, dress, factor, spin)", b.build_s);
    println!(
        "  factorisation            {:8.2} s (assembly {:.2}, ordering {:.2}, numeric {:.2}); {} free DOFs",
        b.factor_assembly_s + b.factor_symbolic_s + b.factor_numeric_s,
        b.factor_assembly_s,
        b.factor_symbolic_s,
        b.factor_numeric_s,
        b.free_dofs
    );
    println!("  factor                   {:8.1} MiB ({} entries)", b.factor_mib, b.factor_nonzeros);
    println!("  peak resident memory     {:8.1} MiB (after the build)", b.peak_rss_mib);
    println!(
        "  one equilibrium (static) {:8.4} s first, {:.4} s again",
        b.equilibrium_cold_s, b.equilibrium_warm_s
    );
    println!(
        "  explicit                 {:8.3e} s step, {:.0} steps/s, {:.3e} bond updates/s (one thread)",
        b.explicit_time_step_s, b.explicit_steps_per_s, b.explicit_bond_updates_per_s
    );
    if let (Some(s), Some(n), Some(r)) = (b.explicit_equilibrium_s, b.explicit_equilibrium_steps, b.explicit_over_static) {
        println!("  explicit equilibrium     {s:8.2} s ({n} steps): {r:.0} x the static one");
    }
    println!("  4-wheel build + solve    {:8.2} s", b.ensemble_build_and_solve_s);
}
