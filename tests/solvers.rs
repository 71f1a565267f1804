//! The two equilibrium solvers on a bonded lattice block (a stand-in for the wheel packing):
//! FCC lattice, nearest neighbours bonded, bottom layer clamped, wheel-like beam properties
//! (R_mu = 0.538 × mean radius, E = 175 GPa, ν = 0.2, element size 0.35 mm, 1854 kg/m³).

use grinding_contact::body::{Beam, BeamMaterial, Body};
use grinding_contact::solvers::{ConstantLoad, ExplicitSettings, ExplicitSolver, Precision, StaticSolver};
use nalgebra::Vector3;
use rand::Rng;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const SPACING: f64 = 0.35e-3;
const DENSITY: f64 = 1854.0;
const YOUNG: f64 = 175e9;
const RADIUS_RATIO: f64 = 0.538;

/// FCC block of `cells` conventional cells (y vertical), neighbour distance [`SPACING`];
/// `jitter` moves each centre by up to that fraction of the spacing per axis and shrinks the
/// radii randomly by up to that fraction. Bottom plane (y = 0) clamped.
fn fcc_block(cells: [usize; 3], jitter: f64, seed: u64) -> Body {
    let a = SPACING * 2f64.sqrt();
    let basis = [[0.0, 0.0, 0.0], [0.5, 0.5, 0.0], [0.5, 0.0, 0.5], [0.0, 0.5, 0.5]];
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut positions = Vec::new();
    let mut clamped = Vec::new();
    let mut radii = Vec::new();
    for i in 0..cells[0] {
        for j in 0..cells[1] {
            for k in 0..cells[2] {
                for b in &basis {
                    let mut p =
                        Vector3::new((i as f64 + b[0]) * a, (j as f64 + b[1]) * a, (k as f64 + b[2]) * a);
                    clamped.push(j == 0 && b[1] == 0.0);
                    if jitter > 0.0 {
                        for c in 0..3 {
                            p[c] += rng.random_range(-jitter..jitter) * SPACING;
                        }
                    }
                    positions.push(p);
                    let shrink = if jitter > 0.0 { rng.random_range(0.0..jitter) } else { 0.0 };
                    radii.push(0.5 * SPACING * (1.0 - shrink));
                }
            }
        }
    }
    let n = positions.len();
    let mut beams = Vec::new();
    for p in 0..n {
        for q in p + 1..n {
            let distance = (positions[q] - positions[p]).norm();
            if distance < 1.2 * SPACING {
                beams.push(Beam {
                    a: p as u32,
                    b: q as u32,
                    length: distance,
                    radius: RADIUS_RATIO * 0.5 * (radii[p] + radii[q]),
                });
            }
        }
    }
    let volume = cells.iter().map(|&c| c as f64 * a).product::<f64>();
    let cubes: f64 = radii.iter().map(|r| r * r * r).sum();
    let masses: Vec<f64> = radii.iter().map(|r| DENSITY * volume * r * r * r / cubes).collect();
    let inertias = masses.iter().zip(&radii).map(|(m, r)| 0.4 * m * r * r).collect();
    Body {
        positions,
        radii,
        masses,
        inertias,
        beams,
        clamped,
        material: BeamMaterial { young_modulus: YOUNG, poisson_ratio: 0.2 },
    }
}

/// A downward force on the `count` top elements closest to the top-face centre.
fn top_point_load(body: &Body, count: usize, force: f64) -> Vec<f64> {
    let top = body.positions.iter().map(|p| p.y).fold(f64::MIN, f64::max);
    let (cx, cz) = {
        let xs = body.positions.iter().map(|p| p.x);
        let zs = body.positions.iter().map(|p| p.z);
        let mid = |v: Vec<f64>| {
            (v.iter().copied().fold(f64::MAX, f64::min) + v.iter().copied().fold(f64::MIN, f64::max)) / 2.0
        };
        (mid(xs.collect()), mid(zs.collect()))
    };
    let mut candidates: Vec<(f64, usize)> = body
        .positions
        .iter()
        .enumerate()
        .filter(|(_, p)| p.y > top - 0.3 * SPACING)
        .map(|(i, p)| ((p.x - cx).powi(2) + (p.z - cz).powi(2), i))
        .collect();
    candidates.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    let mut f = vec![0.0; body.dofs()];
    for &(_, i) in candidates.iter().take(count) {
        f[6 * i + 1] = -force;
    }
    f
}

/// Prints the size and timing of a factorisation (figures, not assertions).
fn print_factor(solver: &StaticSolver) {
    let s = solver.statistics();
    eprintln!(
        "static: free dofs {}, nnz(K) {}, nnz(L) {} ({:.1} MB), assembly {:.3} s, \
         symbolic {:.3} s, numeric {:.3} s",
        s.free_dofs,
        s.matrix_nonzeros,
        s.factor_nonzeros,
        s.factor_bytes as f64 / 1e6,
        s.assembly_seconds,
        s.symbolic_seconds,
        s.numeric_seconds
    );
}

fn max_abs(values: &[f64]) -> f64 {
    values.iter().fold(0.0, |m, v| m.max(v.abs()))
}

#[test]
fn explicit_and_static_solvers_find_the_same_equilibrium() {
    let body = fcc_block([5, 6, 5], 0.05, 7);
    assert!(body.len() >= 500, "{} elements", body.len());
    let forces = top_point_load(&body, 4, 1.0);
    let static_solver = StaticSolver::new(&body).unwrap();
    let u_static = static_solver.solve(&forces).unwrap();
    let settings = ExplicitSettings { tolerance: 1e-5, ..ExplicitSettings::default() };
    let mut explicit = ExplicitSolver::new(&body, settings).unwrap();
    let outcome = explicit.run(&mut ConstantLoad(forces.clone()), None).unwrap();
    let scale = max_abs(&u_static);
    let difference: Vec<f64> = outcome.displacement.iter().zip(&u_static).map(|(a, b)| a - b).collect();
    let error = max_abs(&difference) / scale;
    eprintln!(
        "elements {} beams {} steps {} residual {:.2e} dt {:.3e} s, max |u| {:.3e} m, \
         relative difference {:.2e}, {:.3e} bond updates/s",
        body.len(),
        body.beams.len(),
        outcome.steps,
        outcome.residual,
        explicit.stable_time_step(),
        scale,
        error,
        outcome.bond_updates_per_second
    );
    assert!(outcome.converged, "explicit run did not converge: residual {}", outcome.residual);
    assert!(error < 0.01, "explicit vs static differ by {error} of the max displacement");
}

#[test]
fn static_solution_satisfies_k_u_equals_f_to_1e_9() {
    let body = fcc_block([6, 6, 6], 0.05, 11);
    let solver = StaticSolver::new(&body).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    // Random forces and moments on every DOF (moments scaled by the spacing).
    let forces: Vec<f64> = (0..body.dofs())
        .map(|i| rng.random_range(-1.0..1.0) * if i % 6 < 3 { 1.0 } else { SPACING })
        .collect();
    let second: Vec<f64> = forces.iter().rev().copied().collect();
    let many = solver.solve_many(&[&forces, &second]).unwrap();
    for (u, f) in many.iter().zip([&forces, &second]) {
        let residual = solver.relative_residual(u, f).unwrap();
        assert!(residual < 1e-9, "relative residual {residual}");
    }
    let single = solver.solve(&forces).unwrap();
    let scale = max_abs(&single);
    let gap = many[0].iter().zip(&single).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(gap <= 1e-12 * scale, "blocked and single solves differ by {gap} (scale {scale})");
    print_factor(&solver);
}

/// The compliance between top-face points from the factor's trailing block (the window
/// elements ordered last) equals the responses of full solves, on a block large enough for a
/// supernodal factor (a double-precision factor: the single-precision one's trailing block is
/// unrefined, compared with the double's in `solvers::factor`); and ordering a window last
/// leaves every solve's answer as it was.
#[test]
fn window_compliance_of_a_lattice_block_equals_full_solves() {
    use grinding_contact::body::{add_offset_force, offset_displacement};
    let body = fcc_block([8, 6, 8], 0.05, 5);
    let top = body.positions.iter().map(|p| p.y).fold(f64::MIN, f64::max);
    let window: Vec<usize> =
        (0..body.len()).filter(|&i| body.positions[i].y > top - 0.3 * SPACING).step_by(3).collect();
    assert!(window.len() >= 20, "{} window elements", window.len());
    let solver = StaticSolver::with_window_and_precision(&body, &window, Precision::Double).unwrap();
    let plain = StaticSolver::new(&body).unwrap();
    let offset = Vector3::new(0.1, 0.45, -0.05) * SPACING;
    let points: Vec<(usize, Vector3<f64>)> = window.iter().map(|&e| (e, offset)).collect();
    let c = solver.window_compliance(&points).unwrap();
    let scale = c.abs().max();
    let mut gap = 0.0f64;
    for (j, &(element, offset)) in points.iter().enumerate().step_by(4) {
        for direction in 0..3 {
            let mut force = Vector3::zeros();
            force[direction] = 1.0;
            let mut load = vec![0.0; body.dofs()];
            add_offset_force(&mut load, element, &offset, &force);
            let u = plain.solve(&load).unwrap();
            for (i, &(e, o)) in points.iter().enumerate() {
                let expected = offset_displacement(&u, e, &o);
                for k in 0..3 {
                    gap = gap.max((c[(3 * i + k, 3 * j + direction)] - expected[k]).abs());
                }
            }
        }
    }
    assert!(gap <= 1e-9 * scale, "window compliance and full solves differ by {gap} (scale {scale})");
    let forces = top_point_load(&body, 5, 1.0);
    let (u, v) = (solver.solve(&forces).unwrap(), plain.solve(&forces).unwrap());
    let difference = u.iter().zip(&v).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(difference <= 1e-9 * max_abs(&v), "solves differ by {difference}");
}

/// Young's modulus along [100] of an FCC lattice of beams under affine strain (exact for a
/// Bravais lattice; the elements do not rotate under symmetric strain): with k_n = EA/L,
/// k_s = 12EI/L³, C11 = 2(k_n + k_s)/a, C12 = C44-like (k_n - k_s)/a, and
/// E = (C11 - C12)(C11 + 2 C12)/(C11 + C12) = 4 k_n (k_n + 3 k_s) / (a (3 k_n + k_s)).
fn fcc_beam_lattice_modulus() -> f64 {
    let a = SPACING * 2f64.sqrt();
    let radius = RADIUS_RATIO * 0.5 * SPACING;
    let area = std::f64::consts::PI * radius * radius;
    let inertia = area * radius * radius / 4.0;
    let kn = YOUNG * area / SPACING;
    let ks = 12.0 * YOUNG * inertia / SPACING.powi(3);
    4.0 * kn * (kn + 3.0 * ks) / (a * (3.0 * kn + ks))
}

#[test]
fn uniform_tension_of_a_lattice_block_follows_the_lattice_young_modulus() {
    let cells = [5, 10, 5];
    let body = fcc_block(cells, 0.0, 0);
    let a = SPACING * 2f64.sqrt();
    let top = body.positions.iter().map(|p| p.y).fold(f64::MIN, f64::max);
    let top_elements: Vec<usize> =
        (0..body.len()).filter(|&i| body.positions[i].y > top - 0.1 * SPACING).collect();
    let stress = 1e6; // 1 MPa, strain ~ 1e-5
    let area = cells[0] as f64 * a * cells[2] as f64 * a;
    let mut forces = vec![0.0; body.dofs()];
    for &i in &top_elements {
        forces[6 * i + 1] = stress * area / top_elements.len() as f64;
    }
    let solver = StaticSolver::new(&body).unwrap();
    let u = solver.solve(&forces).unwrap();
    // Strain: least-squares slope of u_y against y over the middle third of the height.
    let height = top;
    let (mut n, mut sy, mut su, mut syy, mut syu) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (i, p) in body.positions.iter().enumerate() {
        if p.y > height / 3.0 && p.y < 2.0 * height / 3.0 {
            let uy = u[6 * i + 1];
            n += 1.0;
            sy += p.y;
            su += uy;
            syy += p.y * p.y;
            syu += p.y * uy;
        }
    }
    let strain = (n * syu - sy * su) / (n * syy - sy * sy);
    let modulus = stress / strain;
    let expected = fcc_beam_lattice_modulus();
    eprintln!(
        "block modulus {:.3} GPa, affine FCC lattice {:.3} GPa, ratio {:.3}",
        modulus / 1e9,
        expected / 1e9,
        modulus / expected
    );
    // Twice the stress, twice the strain: the network is linear.
    let doubled: Vec<f64> = forces.iter().map(|f| 2.0 * f).collect();
    let u2 = solver.solve(&doubled).unwrap();
    let i = top_elements[0];
    assert!((u2[6 * i + 1] / u[6 * i + 1] - 2.0).abs() < 1e-9);
    assert!(strain > 0.0);
    // The block is softer than the affine lattice (free surfaces, relaxation that is not
    // affine): the measured ratio is 0.888 (51.284 against 57.755 GPa). A check within 15% of
    // the formula (a ratio of 0.85-1.15) would let an error that moved the block's stiffness by
    // several percent (a factor 2 in the beams' bending stiffness, say) pass at the edge; the
    // recorded ratio holds it to 0.5%.
    let ratio = modulus / expected;
    assert!((ratio - 0.888).abs() < 0.005, "modulus ratio {ratio} (recorded 0.888)");
}

#[test]
fn a_floating_element_is_a_solver_error_not_a_panic() {
    let mut body = fcc_block([2, 2, 2], 0.0, 0);
    body.beams.retain(|beam| beam.a != 5 && beam.b != 5);
    assert!(StaticSolver::new(&body).is_err());
    body.remove_floating();
    let solver = StaticSolver::new(&body).unwrap();
    assert!(solver.solve(&[0.0; 3]).is_err(), "wrong length is an error");
}

#[test]
fn explicit_run_is_bit_reproducible_and_starts_balanced_from_the_static_solution() {
    let body = fcc_block([3, 3, 3], 0.05, 5);
    let forces = top_point_load(&body, 2, 0.5);
    let settings = ExplicitSettings { max_steps: 300, ..ExplicitSettings::default() };
    let mut explicit = ExplicitSolver::new(&body, settings).unwrap();
    let first = explicit.run(&mut ConstantLoad(forces.clone()), None).unwrap();
    let second = explicit.run(&mut ConstantLoad(forces.clone()), None).unwrap();
    assert_eq!(first.displacement, second.displacement);
    assert_eq!(first.steps, second.steps);
    // The static solution is already balanced for the explicit criteria: no step needed.
    let u_static = StaticSolver::new(&body).unwrap().solve(&forces).unwrap();
    let warm = explicit.run(&mut ConstantLoad(forces.clone()), Some(&u_static)).unwrap();
    assert!(warm.converged && warm.steps == 0, "{} steps, residual {}", warm.steps, warm.residual);
    assert!(explicit.run(&mut ConstantLoad(forces), Some(&[0.0; 5])).is_err());
    assert!(explicit.run(&mut ConstantLoad(vec![1.0; 7]), None).is_err());
    let bad = ExplicitSettings { time_step_fraction: 1.5, ..ExplicitSettings::default() };
    assert!(ExplicitSolver::new(&body, bad).is_err());
}

#[test]
fn explicit_solver_with_a_given_fundamental_frequency_reaches_the_static_equilibrium() {
    let body = fcc_block([3, 4, 3], 0.05, 9);
    let forces = top_point_load(&body, 2, 0.5);
    let u_static = StaticSolver::new(&body).unwrap().solve(&forces).unwrap();
    // Rayleigh quotient of the static shape: ω² = uᵀKu / uᵀMu = uᵀf / uᵀMu.
    let (mut work, mut modal_mass) = (0.0, 0.0);
    for (i, (&u, &f)) in u_static.iter().zip(&forces).enumerate() {
        let element = i / 6;
        let m = if body.clamped[element] {
            0.0
        } else if i % 6 < 3 {
            body.masses[element]
        } else {
            body.inertias[element]
        };
        work += u * f;
        modal_mass += m * u * u;
    }
    let settings = ExplicitSettings {
        fundamental_angular_frequency: Some((work / modal_mass).sqrt()),
        ..ExplicitSettings::default()
    };
    let mut explicit = ExplicitSolver::new(&body, settings).unwrap();
    let outcome = explicit.run(&mut ConstantLoad(forces), None).unwrap();
    assert!(outcome.converged, "residual {}", outcome.residual);
    let gap = outcome.displacement.iter().zip(&u_static).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(gap < 0.01 * max_abs(&u_static), "gap {gap} after {} steps", outcome.steps);
}

/// Throughput figure in release: `cargo test --release --test solvers -- --ignored --nocapture`.
#[test]
#[ignore]
fn explicit_solver_throughput_benchmark() {
    let body = fcc_block([12, 12, 12], 0.05, 1);
    let forces = top_point_load(&body, 16, 1.0);
    let factor = StaticSolver::new(&body).unwrap();
    print_factor(&factor);
    let start = std::time::Instant::now();
    let _ = factor.solve(&forces).unwrap();
    eprintln!("static: one solve {:.3} s", start.elapsed().as_secs_f64());
    let settings = ExplicitSettings { max_steps: 2000, ..ExplicitSettings::default() };
    let mut explicit = ExplicitSolver::new(&body, settings).unwrap();
    let outcome = explicit.run(&mut ConstantLoad(forces), None).unwrap();
    eprintln!(
        "{} elements, {} beams, {} steps in {:.3} s: {:.3e} bond updates per second",
        body.len(),
        body.beams.len(),
        outcome.steps,
        outcome.seconds,
        outcome.bond_updates_per_second
    );
}

/// Factor size for a slab shaped like the wheel segment (2.5 × 5 × 30 mm, ~12,000 elements):
/// `cargo test --release --test solvers -- --ignored --nocapture slab`.
#[test]
#[ignore]
fn static_factorisation_of_a_wheel_like_slab_benchmark() {
    let body = fcc_block([5, 10, 60], 0.05, 2);
    let factor = StaticSolver::new(&body).unwrap();
    let s = factor.statistics();
    eprintln!(
        "slab: {} elements, {:?}, free dofs {}, nnz(K) {}, nnz(L) {} ({:.1} MB), assembly {:.3} s, \
         symbolic {:.3} s, numeric {:.3} s",
        body.len(),
        s.ordering,
        s.free_dofs,
        s.matrix_nonzeros,
        s.factor_nonzeros,
        s.factor_bytes as f64 / 1e6,
        s.assembly_seconds,
        s.symbolic_seconds,
        s.numeric_seconds
    );
}
