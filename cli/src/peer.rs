//! `grindcontact peer`: the same explicit time stepping here and in LAMMPS (scripts/bench-peer,
//! docs/BENCHMARKS.md "Peer: LAMMPS bpm/rotational").
//!
//! One dressed wheel slice (no factorisation) is stepped for a fixed number of steps by
//! [`ExplicitSolver`], undamped, from rest under a uniform body acceleration along +y (the
//! centrifugal acceleration of the rim, v_s² / (d_s / 2)), and timed. With `--lammps DIR` the
//! same body, load, time step and step count are written as a LAMMPS data file and input for
//! `atom_style bpm/sphere` with `bond_style bpm/rotational`, one bond type per beam with the
//! stiffnesses that make the linearised bpm/rotational bond the Euler-Bernoulli beam:
//! k_r = E A / L, k_s = 12 E I / L³, k_b = E I / L, k_t = G J / L; and the same run with one
//! bond type of the mean stiffnesses (LAMMPS's cheapest case, not quite the same system).
//! Figures are printed and written, never asserted.

use std::fmt::Write as _;
use std::path::Path;

use grinding_contact::body::beam::BeamStiffness;
use grinding_contact::body::{Body, DOFS_PER_ELEMENT};
use grinding_contact::pipeline::DressedWheel;
use grinding_contact::solvers::{ConstantLoad, ExplicitSettings, ExplicitSolver};
use grinding_contact::validation;
use serde::Serialize;

/// One set of LAMMPS files written into the `--lammps` directory.
#[derive(Debug, Clone, Copy)]
pub struct LammpsFiles {
    /// The data file (atoms and bonds).
    pub data: &'static str,
    /// The bond coefficients the input includes (one `bond_coeff` per bond type). Not in the
    /// data file: bond_style bpm/rotational cannot be set before the box exists.
    pub coefficients: &'static str,
    /// The input.
    pub input: &'static str,
    /// The dump of the final positions that the input writes (in its working directory).
    pub dump: &'static str,
}

/// The same run with one bond type per beam, each with that beam's stiffnesses: the same
/// system as this project's.
pub const PER_BEAM: LammpsFiles =
    LammpsFiles { data: "wheel.data", coefficients: "bond_coeffs.in", input: "in.peer", dump: "final.dump" };

/// The same run with one bond type for all beams, of the mean stiffnesses: not the same
/// system, but LAMMPS's cheapest case (no per-type coefficient look-up spread over memory).
pub const ONE_TYPE: LammpsFiles = LammpsFiles {
    data: "wheel-one-type.data",
    coefficients: "bond_coeffs-one-type.in",
    input: "in.peer-one-type",
    dump: "final-one-type.dump",
};

/// Critical strain (and rotation, rad) of the exported bonds: far beyond anything the small
/// load reaches, so that no bond breaks; finite, because LAMMPS derives its communication
/// cutoff from critical force over stiffness.
const CRITICAL_STRAIN: f64 = 0.1;

/// The figures of one run of this project's explicit solver.
#[derive(Debug, Serialize)]
pub struct PeerRun {
    pub case: String,
    pub wheel: String,
    pub seed: u64,
    pub n_elements: usize,
    pub n_clamped: usize,
    pub n_beams: usize,
    pub time_step_s: f64,
    pub body_acceleration_m_per_s2: f64,
    pub steps: u64,
    pub seconds: f64,
    /// CPU time of the process over the same run, all threads [s] (`None` if unknown).
    pub cpu_seconds: Option<f64>,
    pub bond_updates_per_s: f64,
    /// Largest translation of an element after the run [m].
    pub max_displacement_m: f64,
}

/// Builds the slice of `case_name`, optionally writes the LAMMPS files into `lammps_dir`, then
/// steps it `steps` times; `displacement` receives the final translations (id ux uy uz, m).
pub fn run(
    case_name: &str,
    steps: u64,
    lammps_dir: Option<&Path>,
    displacement: Option<&Path>,
) -> Result<PeerRun, String> {
    let err = |e: grinding_contact::Error| e.to_string();
    let case = validation::case(case_name).map_err(err)?;
    let (parameters, _) = validation::parameters_for_case(&case).map_err(err)?;
    let seed = parameters.packing.seed;
    let wheel = DressedWheel::build(&parameters, seed).map_err(err)?;
    let body = &wheel.body;
    let speed = parameters.process.cutting_speed;
    let acceleration = speed * speed / wheel.slice.radius;

    let settings = ExplicitSettings {
        max_steps: steps,
        damping_ratio: 0.0,
        // Never balanced: exactly `steps` steps are taken.
        tolerance: f64::MIN_POSITIVE,
        ..Default::default()
    };
    let mut solver = ExplicitSolver::new(body, settings).map_err(err)?;
    let dt = solver.stable_time_step();
    if let Some(dir) = lammps_dir {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let title = format!("GrindingContact {} seed {seed}", case.name);
        for (files, one_type) in [(PER_BEAM, false), (ONE_TYPE, true)] {
            write_file(&dir.join(files.data), &lammps_data(body, &title, one_type))?;
            write_file(&dir.join(files.coefficients), &lammps_bond_coeffs(body, one_type)?)?;
            write_file(&dir.join(files.input), &lammps_input(&title, body, &files, dt, steps, acceleration))?;
        }
    }

    let mut load = ConstantLoad(body_load(body, acceleration));
    // One thread, whatever the machine: the figure is per core.
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().map_err(|e| e.to_string())?;
    let cpu_start = process_cpu_seconds();
    let outcome = pool.install(|| solver.run(&mut load, None)).map_err(err)?;
    let cpu_seconds = process_cpu_seconds().zip(cpu_start).map(|(end, start)| end - start);
    let translations = |i: usize| {
        let k = DOFS_PER_ELEMENT * i;
        [outcome.displacement[k], outcome.displacement[k + 1], outcome.displacement[k + 2]]
    };
    let max_displacement_m = (0..body.len())
        .map(|i| translations(i).iter().map(|u| u * u).sum::<f64>().sqrt())
        .fold(0.0, f64::max);
    if let Some(path) = displacement {
        let mut text = String::from("# id ux uy uz [m] after the run (ids as in the LAMMPS data file)\n");
        for i in 0..body.len() {
            let [x, y, z] = translations(i);
            // Writing into a String cannot fail.
            let _ = writeln!(text, "{} {x:e} {y:e} {z:e}", i + 1);
        }
        write_file(path, &text)?;
    }
    Ok(PeerRun {
        case: case.name.clone(),
        wheel: case.wheel.clone(),
        seed,
        n_elements: body.len(),
        n_clamped: body.clamped.iter().filter(|&&c| c).count(),
        n_beams: body.beams.len(),
        time_step_s: dt,
        body_acceleration_m_per_s2: acceleration,
        steps: outcome.steps,
        seconds: outcome.seconds,
        cpu_seconds,
        bond_updates_per_s: outcome.bond_updates_per_second,
        max_displacement_m,
    })
}

/// Prints the figures of one run.
pub fn print(r: &PeerRun) {
    println!(
        "{} seed {}: {} elements ({} clamped), {} beams, time step {:.4e} s",
        r.case, r.seed, r.n_elements, r.n_clamped, r.n_beams, r.time_step_s
    );
    let cpu = r.cpu_seconds.map(|s| format!(" ({s:.3} s CPU)")).unwrap_or_default();
    println!(
        "  {} undamped steps in {:.3} s{cpu}: {:.3e} bond updates/s (one thread); largest displacement {:.3e} m",
        r.steps, r.seconds, r.bond_updates_per_s, r.max_displacement_m
    );
}

/// CPU time of this process so far, user and system, all threads [s] (the solver's time loop
/// runs on a rayon worker, not on the calling thread); `None` if getrusage fails.
fn process_cpu_seconds() -> Option<f64> {
    // SAFETY: getrusage writes one rusage struct into the zeroed value we own.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut usage) } != 0 {
        return None;
    }
    let seconds = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    Some(seconds(usage.ru_utime) + seconds(usage.ru_stime))
}

/// Force m a along +y on every free element (none on the clamped ones), 6 per element.
fn body_load(body: &Body, acceleration: f64) -> Vec<f64> {
    let mut load = vec![0.0; body.dofs()];
    for (i, (&m, &clamped)) in body.masses.iter().zip(&body.clamped).enumerate() {
        if !clamped {
            load[DOFS_PER_ELEMENT * i + 1] = m * acceleration;
        }
    }
    load
}

fn write_file(path: &Path, text: &str) -> Result<(), String> {
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

/// The LAMMPS data file (SI units, atom_style bpm/sphere): atom type 1 free, 2 clamped; one bond
/// type per beam, or one for all with `one_type`. Atoms: id molecule type diameter density x y z, with diameter 2 R and density
/// m / (4/3 π R³), so that LAMMPS's mass and inertia (2/5 m R²) are this body's. Numbers in
/// shortest round-trip form, so that LAMMPS starts from this body's positions exactly.
fn lammps_data(body: &Body, title: &str, one_type: bool) -> String {
    let n = body.len();
    let mut lower = [f64::INFINITY; 3];
    let mut upper = [f64::NEG_INFINITY; 3];
    for (p, &r) in body.positions.iter().zip(&body.radii) {
        for d in 0..3 {
            lower[d] = lower[d].min(p[d] - r);
            upper[d] = upper[d].max(p[d] + r);
        }
    }
    let mut text = String::new();
    // Writing into a String cannot fail: the results of writeln! are ignored below.
    let _ = writeln!(text, "{title}: wheel slice for LAMMPS bpm/rotational (SI units)\n");
    let bond_types = if one_type { 1 } else { body.beams.len() };
    let _ = writeln!(text, "{n} atoms\n2 atom types\n{} bonds\n{bond_types} bond types\n", body.beams.len());
    for (d, axis) in ["x", "y", "z"].iter().enumerate() {
        let margin = 0.1 * (upper[d] - lower[d]);
        let _ = writeln!(text, "{:e} {:e} {axis}lo {axis}hi", lower[d] - margin, upper[d] + margin);
    }
    let _ = writeln!(text, "\nAtoms # bpm/sphere\n");
    for i in 0..n {
        let r = body.radii[i];
        let density = body.masses[i] / (4.0 / 3.0 * std::f64::consts::PI * r * r * r);
        let p = &body.positions[i];
        let kind = if body.clamped[i] { 2 } else { 1 };
        let _ = writeln!(text, "{} 1 {kind} {:e} {density:e} {:e} {:e} {:e}", i + 1, 2.0 * r, p.x, p.y, p.z);
    }
    let _ = writeln!(text, "\nBonds\n");
    for (index, beam) in body.beams.iter().enumerate() {
        let kind = if one_type { 1 } else { index + 1 };
        let _ = writeln!(text, "{} {kind} {} {}", index + 1, beam.a + 1, beam.b + 1);
    }
    text
}

/// One `bond_coeff` per beam (or, with `one_type`, one of the beams' mean coefficients), in
/// bpm/rotational order: k_r k_s k_t k_b F_r,c F_s,c τ_t,c τ_b,c γ_n γ_s γ_r γ_t. The linearised
/// bpm/rotational bond is the Euler-Bernoulli beam with k_r = E A / L, k_s = 12 E I / L³,
/// k_t = G J / L, k_b = E I / L (docs/BENCHMARKS.md); the critical loads are those of
/// [`CRITICAL_STRAIN`], the dampings zero.
fn lammps_bond_coeffs(body: &Body, one_type: bool) -> Result<String, String> {
    let mut rows = Vec::with_capacity(body.beams.len());
    for beam in &body.beams {
        let s = BeamStiffness::of_beam(beam, &body.material).map_err(|e| e.to_string())?;
        let l = beam.length;
        // bending_far = 2 E I / L.
        let (kr, ks, kt, kb) = (s.axial, s.shear, s.torsion, 0.5 * s.bending_far);
        let c = CRITICAL_STRAIN;
        rows.push([kr, ks, kt, kb, kr * c * l, ks * c * l, kt * c, kb * c]);
    }
    if one_type {
        let mut mean = [0.0; 8];
        for row in &rows {
            for (m, value) in mean.iter_mut().zip(row) {
                *m += value / rows.len() as f64;
            }
        }
        rows = vec![mean];
    }
    let mut text = String::new();
    for (index, row) in rows.iter().enumerate() {
        let values: Vec<String> = row.iter().map(|v| format!("{v:e}")).collect();
        // Writing into a String cannot fail.
        let _ = writeln!(text, "bond_coeff {} {} 0 0 0 0", index + 1, values.join(" "));
    }
    Ok(text)
}

/// The LAMMPS input: serial, no pair style (bonded spheres only, so no pair neighbour list),
/// bonds that never break, the free atoms integrated by nve/bpm/sphere, the clamped ones not
/// at all, a uniform acceleration `acceleration` along +y on the free ones (fix gravity), the
/// given time step and step count, thermo output at the start and end only, and the final
/// positions dumped after the timed run.
fn lammps_input(
    title: &str,
    body: &Body,
    files: &LammpsFiles,
    dt: f64,
    steps: u64,
    acceleration: f64,
) -> String {
    let mean_diameter = 2.0 * body.radii.iter().sum::<f64>() / body.len().max(1) as f64;
    format!(
        "# {title}: written by `grindcontact peer` (scripts/bench-peer)\n\
         units           si\n\
         dimension       3\n\
         boundary        f f f\n\
         atom_style      bpm/sphere\n\
         newton          on off\n\
         comm_modify     vel yes\n\
         special_bonds   lj 0.0 1.0 1.0 coul 1.0 1.0 1.0\n\
         pair_style      none\n\
         read_data       {data}\n\
         bond_style      bpm/rotational break no smooth no\n\
         include         {coefficients}\n\
         # Spatial sorting of the atoms for cache locality (off by default without a pair cutoff).\n\
         atom_modify     sort 1000 {mean_diameter:e}\n\
         group           free type 1\n\
         group           clamped type 2\n\
         # Displacements are far below half the skin: no neighbour-list rebuild.\n\
         neighbor        {skin:e} bin\n\
         neigh_modify    every 1 delay 0 check yes\n\
         fix             integrate free nve/bpm/sphere\n\
         fix             load free gravity {acceleration:e} vector 0 1 0\n\
         timestep        {dt:e}\n\
         thermo_style    custom step ke\n\
         thermo          {steps}\n\
         run             {steps}\n\
         write_dump      free custom {dump} id x y z modify format float %.17g\n",
        skin = 0.1 * mean_diameter,
        data = files.data,
        coefficients = files.coefficients,
        dump = files.dump,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use grinding_contact::body::{Beam, BeamMaterial};

    /// Three elements in a bent chain, the first clamped, beams of different radii.
    fn chain() -> Body {
        // Through serde: the CLI does not depend on nalgebra itself.
        let positions =
            serde_json::from_str("[[0.0, 0.0, 0.0], [0.35e-3, 0.0, 0.0], [0.35e-3, 0.3e-3, 0.0]]")
                .expect("three 3-vectors");
        let beams = vec![
            Beam { a: 0, b: 1, length: 0.35e-3, radius: 0.09e-3 },
            Beam { a: 1, b: 2, length: 0.3e-3, radius: 0.07e-3 },
        ];
        let mut body = Body {
            positions,
            radii: vec![0.175e-3, 0.175e-3, 0.15e-3],
            masses: Vec::new(),
            inertias: Vec::new(),
            beams,
            clamped: vec![true, false, false],
            material: BeamMaterial { young_modulus: 100e9, poisson_ratio: 0.25 },
        };
        body.distribute_mass(1e-6);
        body
    }

    fn coefficient_rows(text: &str) -> Vec<Vec<f64>> {
        text.lines().map(|l| l.split_whitespace().skip(2).map(|v| v.parse().unwrap()).collect()).collect()
    }

    fn close(actual: f64, expected: f64) {
        assert!((actual - expected).abs() <= 1e-12 * expected.abs(), "{actual} vs {expected}");
    }

    #[test]
    fn exported_bond_coefficients_are_the_beam_stiffnesses() {
        let body = chain();
        let rows = coefficient_rows(&lammps_bond_coeffs(&body, false).unwrap());
        assert_eq!(rows.len(), 2);
        let (e, g) = (body.material.young_modulus, body.material.shear_modulus());
        for (row, beam) in rows.iter().zip(&body.beams) {
            let (r, l) = (beam.radius, beam.length);
            let area = std::f64::consts::PI * r * r;
            let inertia = area * r * r / 4.0;
            assert_eq!(row.len(), 12);
            close(row[0], e * area / l);
            close(row[1], 12.0 * e * inertia / (l * l * l));
            close(row[2], g * 2.0 * inertia / l);
            close(row[3], e * inertia / l);
            assert!(row[8..].iter().all(|&damping| damping == 0.0));
        }
        let one = coefficient_rows(&lammps_bond_coeffs(&body, true).unwrap());
        assert_eq!(one.len(), 1);
        close(one[0][0], 0.5 * (rows[0][0] + rows[1][0]));
    }

    #[test]
    fn data_file_gives_lammps_the_body_masses_clamps_and_bonds() {
        let body = chain();
        let text = lammps_data(&body, "test", false);
        let atoms = text.split("Atoms # bpm/sphere").nth(1).unwrap().split("Bonds").next().unwrap();
        let atoms: Vec<Vec<f64>> = atoms
            .lines()
            .filter(|l| !l.trim().is_empty())
            .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
            .collect();
        assert_eq!(atoms.len(), body.len());
        for (i, atom) in atoms.iter().enumerate() {
            let radius = 0.5 * atom[3];
            close(radius, body.radii[i]);
            close(atom[4] * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3), body.masses[i]);
            assert_eq!(atom[2], if body.clamped[i] { 2.0 } else { 1.0 });
            // Shortest round-trip formatting: the positions come back exactly.
            assert_eq!(
                [atom[5], atom[6], atom[7]],
                [body.positions[i].x, body.positions[i].y, body.positions[i].z]
            );
        }
        let bonds: Vec<&str> =
            text.split("Bonds\n").nth(1).unwrap().lines().filter(|l| !l.is_empty()).collect();
        assert_eq!(bonds, ["1 1 1 2", "2 2 2 3"]);
        let one = lammps_data(&body, "test", true);
        assert!(one.contains("1 bond types") && one.contains("2 1 2 3"));
    }
}
