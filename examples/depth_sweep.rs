//! l_c against the depth of cut at a fixed normal force (docs/VALIDATION.md, "Beyond two
//! wheels"): the A46I8V defaults, a_e = a (Eq. 24 off, as an FMU user with
//! `useMachineStiffness = false`), F_n' = 10 N/mm, mu = 0.55, seeds 1..=N. Per depth: the
//! ensemble means of l_c, of the extent of each side (A'-A: -z_min, A-B: z_max), of the force
//! each side carries and of delta_MAX, beside l_g = sqrt(d_s a_e).
//!
//! cargo run --release --example depth_sweep [wheels]
use grinding_contact::model::ContactModel;
use grinding_contact::parameters::{Loads, ModelParameters};

fn main() {
    let wheels: u32 = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(16);
    let mut p = ModelParameters::default();
    p.ensemble.wheels = wheels;
    p.process.use_machine_stiffness = false;
    let mut model = ContactModel::build(&p).unwrap();
    println!(
        "{:>5} {:>7} {:>7} {:>9} {:>9} {:>8} {:>8} {:>9} {:>9}",
        "a um", "l_g mm", "l_c mm", "A'-A mm", "A-B mm", "N A'-A", "N A-B", "F_AB/F", "dMAX um"
    );
    for a in [4.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 18.0, 20.0] {
        let loads = Loads { normal_force: 10e3, tangential_force: 5.5e3, set_depth: a * 1e-6 };
        let results = model.solve_wheels(&loads).unwrap();
        let n = results.len() as f64;
        let mut sums = [0.0; 7];
        for r in &results {
            let e = &r.equilibrium;
            let z_min = e.contacts.iter().map(|c| c.z).fold(f64::INFINITY, f64::min);
            let z_max = e.contacts.iter().map(|c| c.z).fold(f64::NEG_INFINITY, f64::max);
            let total: f64 = e.contacts.iter().map(|c| c.force).sum();
            let arc: f64 = e.contacts.iter().filter(|c| c.cutting_arc).map(|c| c.force).sum();
            let on_arc = e.contacts.iter().filter(|c| c.cutting_arc).count() as f64;
            sums[0] += e.contact_length;
            sums[1] += -z_min.min(0.0);
            sums[2] += z_max.max(0.0);
            sums[3] += e.contacts.len() as f64 - on_arc;
            sums[4] += on_arc;
            sums[5] += arc / total;
            sums[6] += e.peak_penetration;
        }
        let m = sums.map(|s| s / n);
        println!(
            "{:>5.0} {:>7.3} {:>7.3} {:>9.3} {:>9.3} {:>8.1} {:>8.1} {:>9.3} {:>9.2}",
            a,
            (0.300 * a * 1e-6f64).sqrt() * 1e3,
            m[0] * 1e3,
            m[1] * 1e3,
            m[2] * 1e3,
            m[3],
            m[4],
            m[5],
            m[6] * 1e6
        );
    }
}
