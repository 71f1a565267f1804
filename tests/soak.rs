//! Soak of random valid loads: every balanced state converges, every output is finite.
//!
//! Ignored in `cargo test` (it is minutes, not seconds); run it with
//! `cargo test --release --test soak -- --ignored --nocapture`. `GC_SOAK_LOADS` sets the loads
//! per ensemble (default 20,000). The loads: F_n' uniform in 1-25 N/mm, the force ratio mu in
//! 0.3-0.7 (F_t' = mu F_n'), the set depth a = F_n'/k_m + a_e with a_e uniform in 2-20 um, on the
//! default ensemble (4 wheels) and on 16 wheels, seeded (ChaCha8, seed 25). The counts land in
//! `target/robustness/soak.json` (docs/ROBUSTNESS.md).

use grinding_contact::model::ContactModel;
use grinding_contact::parameters::{Loads, ModelParameters};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

struct Soak {
    wheels: u32,
    loads: usize,
    unconverged_steps: usize,
    unconverged_wheel_solves: u64,
    refused: usize,
    non_finite: usize,
    worst_residual: f64,
    seconds: f64,
}

fn soak(wheels: u32, loads: usize) -> Soak {
    let mut parameters = ModelParameters::default();
    parameters.ensemble.wheels = wheels;
    let mut model = ContactModel::build(&parameters).expect("the ensemble builds");
    let k_m = parameters.process.machine_stiffness;
    let mut rng = ChaCha8Rng::seed_from_u64(25);
    let started = std::time::Instant::now();
    let mut soak = Soak {
        wheels,
        loads,
        unconverged_steps: 0,
        unconverged_wheel_solves: 0,
        refused: 0,
        non_finite: 0,
        worst_residual: 0.0,
        seconds: 0.0,
    };
    for i in 0..loads {
        let normal_force = rng.random_range(1e3..=25e3);
        let force_ratio = rng.random_range(0.3..=0.7);
        let effective_depth = rng.random_range(2e-6..=20e-6);
        let loads = Loads {
            normal_force,
            tangential_force: force_ratio * normal_force,
            set_depth: normal_force / k_m + effective_depth,
        };
        match model.solve(&loads) {
            Ok(out) => {
                if !out.converged || out.unconverged_wheels > 0 {
                    soak.unconverged_steps += 1;
                    soak.unconverged_wheel_solves += u64::from(out.unconverged_wheels);
                    eprintln!(
                        "load {i}: {loads:?} unconverged in {} wheels, residual {:e}",
                        out.unconverged_wheels, out.residual
                    );
                }
                let finite =
                    [out.residual, out.contact_length, out.peak_penetration].iter().all(|x| x.is_finite());
                if !finite {
                    soak.non_finite += 1;
                }
                soak.worst_residual = soak.worst_residual.max(out.residual);
            }
            Err(e) => {
                soak.refused += 1;
                eprintln!("load {i}: {loads:?} refused: {e}");
            }
        }
    }
    soak.seconds = started.elapsed().as_secs_f64();
    soak
}

#[test]
#[ignore = "minutes: run with --ignored (docs/ROBUSTNESS.md)"]
fn random_valid_loads_all_converge_on_the_default_ensemble_and_on_sixteen_wheels() {
    let loads = std::env::var("GC_SOAK_LOADS").ok().and_then(|v| v.parse().ok()).unwrap_or(20_000);
    let default_wheels = ModelParameters::default().ensemble.wheels;
    let runs = [soak(default_wheels, loads), soak(16, loads)];
    let rows: Vec<String> = runs
        .iter()
        .map(|s| {
            format!(
                "{{\"wheels\": {}, \"loads\": {}, \"unconverged_steps\": {}, \"unconverged_wheel_solves\": {}, \"refused\": {}, \"non_finite\": {}, \"worst_residual\": {:e}, \"seconds\": {:.1}}}",
                s.wheels, s.loads, s.unconverged_steps, s.unconverged_wheel_solves, s.refused, s.non_finite, s.worst_residual, s.seconds
            )
        })
        .collect();
    let report = format!("[\n  {}\n]\n", rows.join(",\n  "));
    eprint!("{report}");
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target"));
    let out = target.join("robustness");
    let _ = std::fs::create_dir_all(&out);
    let _ = std::fs::write(out.join("soak.json"), &report);
    for s in &runs {
        assert_eq!(
            (s.unconverged_steps, s.refused, s.non_finite),
            (0, 0, 0),
            "{} wheels: {report}",
            s.wheels
        );
    }
}
