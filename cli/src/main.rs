//! `grindcontact`: the command-line front end of GrindingContact. A thin layer over the
//! library: it parses options into the library's parameters, calls it, and prints.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use grinding_contact::model::ContactModel;
use grinding_contact::parameters::{Loads, ModelParameters, SolverKind};
use grinding_contact::pipeline::{BodyReport, WheelModel};
use grinding_contact::report::{self, CaseRow};
use grinding_contact::validation;
use grinding_contact::{calibration, Error};
use indicatif::{ProgressBar, ProgressStyle};

/// The validation case `bench` and `peer` measure unless told another.
const BENCH_CASE: &str = "A46I8V-M-10";

mod bench;
mod designations;
mod peer;
mod plots;
mod vtk;

#[derive(Parser)]
#[command(name = "grindcontact", version, about = "DEM model of the grinding wheel-workpiece contact")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Build one wheel body and print its report.
    Wheel {
        /// Wheel designation, e.g. A46I8V.
        designation: String,
        /// Seed of the random wheel.
        #[arg(long, default_value_t = ModelParameters::default().packing.seed)]
        seed: u64,
        /// Also write the report as JSON.
        #[arg(long)]
        json: Option<PathBuf>,
    },
    /// Run the tensile-test calibration of the beam micro-parameters: one volume fraction,
    /// or (with --write) every row of the shipped table's grid.
    Calibrate {
        /// Volume fraction V_g to calibrate (without --write).
        #[arg(long, default_value_t = calibration::CalibrationSettings::default().volume_fraction)]
        volume_fraction: f64,
        /// Write the reports as JSON.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Regenerate the whole table (every V_g and nu_s of the shipped grid) into this CSV,
        /// e.g. data/calibration.csv.
        #[arg(long)]
        write: Option<PathBuf>,
    },
    /// Export a wheel body (elements and beams) as a VTK file for ParaView.
    Export {
        /// Wheel designation.
        designation: String,
        /// Seed of the random wheel.
        #[arg(long, default_value_t = ModelParameters::default().packing.seed)]
        seed: u64,
        /// The VTK file to write.
        #[arg(long)]
        vtk: PathBuf,
        /// Load the wheel with this validation case and export the loaded displacement.
        #[arg(long)]
        case: Option<String>,
    },
    /// Solve one load case and print the result.
    Run {
        /// A validation case (e.g. A46I8V-M-10) giving every input.
        #[arg(long)]
        case: Option<String>,
        /// Wheel designation (without --case).
        #[arg(long)]
        wheel: Option<String>,
        // Each load and parameter flag is the library's name of the quantity with its display
        // unit; the short names by paper symbol (--fn-n-per-mm, --mu, ...) are hidden aliases.
        /// Specific normal force F_n' [N/mm].
        #[arg(long, alias = "fn-n-per-mm")]
        normal_force_n_per_mm: Option<f64>,
        /// Force ratio mu = F_t' / F_n' [-].
        #[arg(long, alias = "mu")]
        force_ratio: Option<f64>,
        /// Set depth of cut a [um].
        #[arg(long, alias = "a-um")]
        set_depth_um: Option<f64>,
        /// Dressing feed f_d [mm/rev].
        #[arg(long, alias = "feed-mm")]
        dressing_feed_mm: Option<f64>,
        /// Bond-fracture dimension d_b [um].
        #[arg(long, alias = "d-b-um", conflicts_with = "measured_grain_density_per_mm2")]
        bond_fracture_depth_um: Option<f64>,
        /// Measured dynamic grain density G_dyn of the dressed wheel [1/mm^2]: d_b follows
        /// from it by Eq. 3 (the paper's way in, Section 2.2).
        #[arg(long, alias = "gdyn-per-mm2")]
        measured_grain_density_per_mm2: Option<f64>,
        /// Number of random wheels.
        #[arg(long)]
        wheels: Option<u32>,
        /// Base seed.
        #[arg(long)]
        seed: Option<u64>,
        /// Use the explicit (time-stepping) solver instead of the static one.
        #[arg(long)]
        explicit: bool,
        /// Write the outputs as JSON.
        #[arg(long)]
        json: Option<PathBuf>,
    },
    /// Print the speed and memory figures of one wheel (docs/BENCHMARKS.md).
    Bench {
        /// The validation case whose wheel and loads are measured.
        #[arg(long, default_value = BENCH_CASE)]
        case: String,
        /// Also time one equilibrium with the explicit solver (slow).
        #[arg(long)]
        explicit: bool,
        /// Write the figures as JSON.
        #[arg(long)]
        json: Option<PathBuf>,
    },
    /// Time a fixed number of undamped explicit steps on one wheel slice (one thread) and
    /// optionally write the same run as LAMMPS bpm/rotational input (scripts/bench-peer).
    Peer {
        /// The validation case whose wheel slice is stepped.
        #[arg(long, default_value = BENCH_CASE)]
        case: String,
        /// Number of time steps.
        #[arg(long, default_value_t = 2000)]
        steps: u64,
        /// Write the LAMMPS data file and input into this directory.
        #[arg(long)]
        lammps: Option<PathBuf>,
        /// Write the final element translations (id ux uy uz, m) to this file.
        #[arg(long)]
        displacement: Option<PathBuf>,
        /// Write the figures as JSON.
        #[arg(long)]
        json: Option<PathBuf>,
    },
    /// Draw the FMU's icon (model.png: a wheel on a workpiece), as package-fmu packs it.
    Icon {
        /// The PNG file to write.
        path: PathBuf,
    },
    /// The model over the claimed designations (mesh, grade and structure swept around
    /// A60K7V, each with its designation's per-wheel defaults): l_c and G_dyn at a = 10 and
    /// 20 um (docs/VALIDATION.md, "Beyond two wheels").
    Designations {
        /// Number of random wheels per designation.
        #[arg(long, default_value_t = ModelParameters::default().ensemble.wheels)]
        wheels: u32,
        /// Write the rows as JSON.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Write designations.png into this folder.
        #[arg(long)]
        plots: Option<PathBuf>,
    },
    /// Run the twelve validation cases and print the table against the experiments.
    Validate {
        /// Number of random wheels per case (default: the model's).
        #[arg(long, default_value_t = 0)]
        wheels: u32,
        /// Read the outputs per case from this JSON (e.g. written by the FMU run of
        /// scripts/validate) instead of running the library.
        #[arg(long)]
        from: Option<PathBuf>,
        /// Write the rows as JSON.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Write the plots (PNG) into this folder.
        #[arg(long)]
        plots: Option<PathBuf>,
        /// Where each case's d_b comes from: `table` (paper Table 1) or `measured` (Eq. 3 with
        /// Eq. 4 and the wheel's and dressing's mean measured G_dyn); default: the adopted one
        /// (docs/MODEL.md section 5).
        #[arg(long, value_enum, default_value_t = BondFracture(validation::BondFractureReading::ADOPTED))]
        bond_fracture: BondFracture,
    },
}

/// `--bond-fracture`: a reading of d_b by the name the library gives it
/// (`BondFractureReading::name`), so that clap lists and checks the names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct BondFracture(validation::BondFractureReading);

impl clap::ValueEnum for BondFracture {
    fn value_variants<'a>() -> &'a [Self] {
        const READINGS: [BondFracture; validation::BondFractureReading::ALL.len()] = {
            let all = validation::BondFractureReading::ALL;
            [BondFracture(all[0]), BondFracture(all[1])]
        };
        &READINGS
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        Some(clap::builder::PossibleValue::new(self.0.name()))
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("grindcontact: error: {message}");
            ExitCode::FAILURE
        }
    }
}

/// Parameters of a wheel given by its designation: the model's defaults (medium dressing),
/// whose per-wheel values (density, d_b, rho_s, L) follow the designation
/// (`ModelParameters::resolved`; for a paper wheel, those of its medium validation case).
fn wheel_parameters(designation: &str, seed: u64) -> Result<ModelParameters, Error> {
    let mut parameters = ModelParameters::default();
    parameters.wheel.designation = designation.to_string();
    parameters.packing.seed = seed;
    parameters.resolved()?;
    Ok(parameters)
}

fn write_json<T: serde::Serialize>(path: &PathBuf, value: &T) -> Result<(), String> {
    let text = serde_json::to_string_pretty(value).map_err(|e| e.to_string())?;
    std::fs::write(path, text + "\n").map_err(|e| format!("{}: {e}", path.display()))
}

fn run(command: Command) -> Result<(), String> {
    match command {
        Command::Wheel { designation, seed, json } => {
            let parameters = wheel_parameters(&designation, seed).map_err(|e| e.to_string())?;
            let wheel = WheelModel::build(&parameters, seed).map_err(|e| e.to_string())?;
            let paper = validation::wheel_record(&designation).ok().map(|r| r.model_elements);
            print_body_report(&wheel.report, paper);
            if let Some(path) = json {
                write_json(&path, &wheel.report)?;
            }
        }
        Command::Calibrate { volume_fraction, json, write } => {
            let shipped = calibration::shipped_table().map_err(|e| e.to_string())?;
            let (fractions, poisson_ratios) = match write {
                Some(_) => (shipped.volume_fractions().to_vec(), shipped.poisson_ratios().to_vec()),
                None => (vec![volume_fraction], vec![ModelParameters::default().wheel.poisson_ratio]),
            };
            let progress = |line: &str| eprintln!("  {line}");
            let mut reports = Vec::new();
            let mut rows = Vec::new();
            for v_g in fractions {
                let settings = calibration::CalibrationSettings {
                    volume_fraction: v_g,
                    poisson_ratios: poisson_ratios.clone(),
                    progress: Some(&progress),
                    ..Default::default()
                };
                let report = calibration::calibrate(&settings).map_err(|e| e.to_string())?;
                print_calibration(&report);
                rows.extend(report.rows());
                reports.push(report);
            }
            if let Some(path) = json {
                write_json(&path, &reports)?;
            }
            if let Some(path) = write {
                calibration::write_table(&path, &rows).map_err(|e| e.to_string())?;
                println!("wrote {}", path.display());
            }
        }
        Command::Export { designation, seed, vtk: path, case } => {
            let parameters = wheel_parameters(&designation, seed).map_err(|e| e.to_string())?;
            let mut wheel = WheelModel::build(&parameters, seed).map_err(|e| e.to_string())?;
            let displacement = match case {
                Some(name) => {
                    let case = validation::case(&name).map_err(|e| e.to_string())?;
                    let (_, loads) = validation::parameters_for_case(&case).map_err(|e| e.to_string())?;
                    Some(wheel.loaded_displacement(&parameters, &loads).map_err(|e| e.to_string())?)
                }
                None => None,
            };
            vtk::write_body(&path, &wheel.body, displacement.as_deref())?;
            println!(
                "wrote {} ({} elements, {} beams)",
                path.display(),
                wheel.body.len(),
                wheel.body.beams.len()
            );
        }
        Command::Run {
            case,
            wheel,
            normal_force_n_per_mm,
            force_ratio,
            set_depth_um,
            dressing_feed_mm,
            bond_fracture_depth_um,
            measured_grain_density_per_mm2,
            wheels,
            seed,
            explicit,
            json,
        } => {
            let (mut parameters, mut loads) = match &case {
                Some(name) => {
                    let case = validation::case(name).map_err(|e| e.to_string())?;
                    validation::parameters_for_case(&case).map_err(|e| e.to_string())?
                }
                None => {
                    let designation =
                        wheel.clone().unwrap_or_else(|| ModelParameters::default().wheel.designation);
                    (
                        wheel_parameters(&designation, ModelParameters::default().packing.seed)
                            .map_err(|e| e.to_string())?,
                        Loads::default(),
                    )
                }
            };
            let ratio = loads.tangential_force / loads.normal_force.max(f64::MIN_POSITIVE);
            if let Some(f) = normal_force_n_per_mm {
                loads.normal_force = grinding_contact::units::n_per_mm_to_n_per_m(f);
                loads.tangential_force = ratio * loads.normal_force;
            }
            if let Some(mu) = force_ratio {
                loads.tangential_force = mu * loads.normal_force;
            }
            if let Some(a) = set_depth_um {
                loads.set_depth = grinding_contact::units::um_to_m(a);
            }
            if let Some(f) = dressing_feed_mm {
                parameters.dressing.feed = grinding_contact::units::mm_to_m(f);
            }
            if let Some(d) = bond_fracture_depth_um {
                parameters.dressing.bond_fracture_depth = Some(grinding_contact::units::um_to_m(d));
            }
            if let Some(g) = measured_grain_density_per_mm2 {
                parameters.dressing.bond_fracture_depth = None;
                parameters.dressing.measured_grain_density =
                    Some(grinding_contact::units::per_mm2_to_per_m2(g));
            }
            if let Some(n) = wheels {
                parameters.ensemble.wheels = n;
            }
            if let Some(s) = seed {
                parameters.packing.seed = s;
            }
            if explicit {
                parameters.solver.kind = SolverKind::Explicit;
            }
            let start = std::time::Instant::now();
            let bar = ProgressBar::new(u64::from(parameters.ensemble.wheels));
            bar.set_style(
                ProgressStyle::with_template("{bar:40} {pos}/{len} wheels built {elapsed} {msg}")
                    .map_err(|e| e.to_string())?,
            );
            let mut model = ContactModel::build_with_progress(&parameters, &|w| {
                bar.set_position(w.built as u64);
                bar.set_message(format!("seed {} in {:.1} s", w.seed, w.seconds));
            })
            .map_err(|e| e.to_string())?;
            bar.finish_and_clear();
            let built = start.elapsed().as_secs_f64();
            let outputs = model.solve(&loads).map_err(|e| e.to_string())?;
            let solved = start.elapsed().as_secs_f64() - built;
            print_outputs(&outputs, parameters.ensemble.wheels);
            println!("build {built:.2} s, solve {solved:.3} s");
            if let Some(path) = json {
                write_json(&path, &outputs)?;
            }
        }
        Command::Bench { case, explicit, json } => {
            let figures = bench::bench_wheel(&case, explicit)?;
            bench::print(&figures);
            if let Some(path) = json {
                write_json(&path, &figures)?;
            }
        }
        Command::Peer { case, steps, lammps, displacement, json } => {
            let figures = peer::run(&case, steps, lammps.as_deref(), displacement.as_deref())?;
            peer::print(&figures);
            if let Some(dir) = &lammps {
                for files in [peer::PER_BEAM, peer::ONE_TYPE] {
                    println!(
                        "wrote {} (with {} and {})",
                        dir.join(files.input).display(),
                        files.data,
                        files.coefficients
                    );
                }
            }
            if let Some(path) = json {
                write_json(&path, &figures)?;
            }
        }
        Command::Designations { wheels, json, plots: plot_dir } => {
            let rows = designations::run(wheels, &|d| eprintln!("{d} done"))?;
            print!("{}", designations::format_table(&rows));
            if let Some(path) = json {
                write_json(&path, &rows)?;
            }
            if let Some(dir) = plot_dir {
                designations::write_plots(&dir, &rows)?;
                println!("plots in {}", dir.display());
            }
        }
        Command::Icon { path } => {
            plots::write_icon(&path)?;
            println!("wrote {}", path.display());
        }
        Command::Validate { wheels, from, json, plots: plot_dir, bond_fracture: BondFracture(reading) } => {
            if from.is_some() && reading != validation::BondFractureReading::ADOPTED {
                // The outputs of an external run (the FMU's case values) use the adopted d_b.
                return Err(format!(
                    "--bond-fracture {} with --from: the outputs read were computed with d_b \
                     `{}` (allowed: --bond-fracture {} or no --from)",
                    reading.name(),
                    validation::BondFractureReading::ADOPTED.name(),
                    validation::BondFractureReading::ADOPTED.name()
                ));
            }
            let rows: Vec<CaseRow> = match from {
                Some(path) => rows_from_outputs(&path, wheels, reading)?,
                None => {
                    let bar = ProgressBar::new(0);
                    bar.set_style(
                        ProgressStyle::with_template(
                            "{bar:40} {pos}/{len} packings and wheels {elapsed} (eta {eta}) {msg}",
                        )
                        .map_err(|e| e.to_string())?,
                    );
                    let cases = validation::validation_cases().map_err(|e| e.to_string())?;
                    let rows =
                        report::run_cases_with_cache(&cases, wheels, "", reading, &|done, total, task| {
                            bar.set_length(total as u64);
                            bar.set_position(done as u64);
                            bar.set_message(task.to_string());
                        })
                        .map_err(|e| e.to_string())?;
                    bar.finish_and_clear();
                    rows
                }
            };
            print!("{}", report::format_table(&rows));
            if let Some(path) = json {
                write_json(&path, &rows)?;
            }
            if let Some(dir) = plot_dir {
                plots::write_validation_plots(&dir, &rows, wheels)?;
                println!("plots in {}", dir.display());
            }
        }
    }
    Ok(())
}

/// Rows from the outputs of an external run (a JSON object: case name -> ContactOutputs).
fn rows_from_outputs(
    path: &PathBuf,
    wheels: u32,
    reading: validation::BondFractureReading,
) -> Result<Vec<CaseRow>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let outputs: std::collections::BTreeMap<String, grinding_contact::model::ContactOutputs> =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut rows = Vec::new();
    for case in validation::validation_cases().map_err(|e| e.to_string())? {
        if let Some(out) = outputs.get(&case.name) {
            let (parameters, _) =
                report::case_inputs_with(&case, wheels, reading).map_err(|e| e.to_string())?;
            rows.push(report::case_row(&case, &parameters, out).map_err(|e| e.to_string())?);
        }
    }
    Ok(rows)
}

fn print_calibration(r: &calibration::CalibrationReport) {
    println!(
        "V_g {:.3}: mean coordination {:.2}, shrink factor {:.4}, {:.0} s",
        r.volume_fraction, r.mean_coordination, r.mean_shrink_factor, r.seconds
    );
    for c in &r.calibrations {
        println!(
            "  nu_s {:.3}: r_mu {:.4}, E_mu/E_s {:.3} (std {:.3}, from {} specimens of {})",
            c.poisson_ratio,
            c.row.beam_radius_ratio,
            c.row.modulus_ratio,
            c.row.modulus_ratio_std,
            c.row.specimens,
            c.row.elements
        );
        println!(
            "    {:>8} {:>9} {:>10} {:>8} {:>8} {:>8}",
            "size", "elements", "E/E_mu", "std", "nu", "std"
        );
        for s in &c.sizes {
            println!(
                "    {:>8} {:>9.0} {:>10.5} {:>8.5} {:>8.4} {:>8.4}",
                s.n_elements,
                s.mean_elements,
                s.modulus_ratio_mean,
                s.modulus_ratio_std,
                s.poisson_ratio_mean,
                s.poisson_ratio_std
            );
        }
    }
}

fn print_body_report(r: &BodyReport, paper_elements: Option<f64>) {
    let paper = paper_elements.map(|n| format!(" (paper: {n:.0})")).unwrap_or_default();
    println!("wheel {} seed {}", r.designation, r.seed);
    println!(
        "  elements N_DE          {} in {:.1} mm of slice; packed with margins: {}",
        r.n_elements, r.slice_length_mm, r.n_elements_packed
    );
    println!("  N_DE of the whole chord {:.0}{paper}", r.n_elements_whole_chord);
    println!("  volume fraction V_g    {:.4} (target {:.4})", r.volume_fraction, r.volume_fraction_target);
    println!(
        "  mean diameter          {:.4} mm (target {:.4} mm)",
        r.mean_diameter_mm, r.mean_diameter_target_mm
    );
    println!("  grain-size range       {:.4} .. {:.4} mm", r.diameter_range_mm[0], r.diameter_range_mm[1]);
    println!("  mean coordination      {:.2}", r.coordination);
    println!(
        "  fabric eigenvalues     {:.4} {:.4} {:.4}",
        r.fabric_eigenvalues[0], r.fabric_eigenvalues[1], r.fabric_eigenvalues[2]
    );
    println!("  sub-region V_g spread  {:.2}% (largest |V_k/mean - 1| of 8)", 100.0 * r.sub_region_spread);
    println!("  beams                  {}", r.n_beams);
    println!(
        "  dense packing fraction {:.4}, shrink factor r {:.4}",
        r.dense_volume_fraction, r.shrink_factor
    );
    println!(
        "  beams: r_mu {:.4}, E_mu {:.1} GPa (E_s {:.1} GPa)",
        r.beam_radius_ratio, r.beam_modulus_gpa, r.young_modulus_gpa
    );
    println!("  build (pack + bond)    {:.2} s", r.build_s);
}

/// The outputs of an ensemble of `wheels`: means over the wheels that converged (all of them
/// when none did), with the per-wheel standard deviation, and for l_c its standard error.
fn print_outputs(o: &grinding_contact::model::ContactOutputs, wheels: u32) {
    let n = grinding_contact::ensemble::wheels_of_the_means(o, wheels);
    let over = if n == 1 { "1 wheel".to_string() } else { format!("{n} wheels") };
    let error = if n >= 2 {
        format!(", standard error {:.3} mm", o.contact_length_std * 1e3 / f64::from(n).sqrt())
    } else {
        String::new()
    };
    println!(
        "contact length l_c       {:.3} mm, std {:.3} mm over {over}{error}",
        o.contact_length * 1e3,
        o.contact_length_std * 1e3
    );
    println!("geometric length l_g     {:.3} mm", o.geometric_contact_length * 1e3);
    println!("effective depth a_e      {:.2} um", o.effective_depth * 1e6);
    println!(
        "max penetration dMAX     {:.2} um, std {:.2} um",
        o.peak_penetration * 1e6,
        o.peak_penetration_std * 1e6
    );
    println!("grit deflection max/mean {:.3} / {:.3} um", o.deflection_max * 1e6, o.deflection_mean * 1e6);
    println!("grits in contact N_c     {:.1}", o.contacts_mean);
    println!("dynamic density G_dyn    {:.2} 1/mm2", o.grain_density * 1e-6);
    println!("grit force mean/max      {:.2} / {:.2} N", o.force_mean, o.force_max);
    println!("apparent pressure        {:.2} MPa", o.apparent_pressure * 1e-6);
    println!("contact stiffness        {:.3} N/(mm um)", o.contact_stiffness * 1e-9);
    println!("residual                 {:.1e} (converged: {})", o.residual, o.converged);
    if o.tip_overloaded {
        println!("warning: a grit penetrated beyond its tip radius rho_s (force capped)");
    }
}
