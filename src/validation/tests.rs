//! Unit tests of the validation cases and wheels (the per-wheel defaults' are in `wheel_defaults`).

use super::csv::Table;
use super::*;
use crate::parameters::{ContactParameters, DressingParameters, ProcessParameters};
use crate::units::Unit;
use crate::wheel::WheelProperties;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn the_paper_has_twelve_cases_with_unique_names() {
    let cases = validation_cases().unwrap();
    assert_eq!(cases.len(), 12);
    let mut names: Vec<&str> = cases.iter().map(|c| c.name.as_str()).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), 12);
    for c in &cases {
        assert_eq!(
            c.name,
            format!("{}-{}-{}", c.wheel, c.dressing, crate::units::m_to_um(c.set_depth).round())
        );
    }
}

#[test]
fn only_the_a46i8v_cases_have_measured_contact_lengths_and_paper_dem_results() {
    for c in validation_cases().unwrap() {
        let a46 = c.wheel == "A46I8V";
        assert!(c.wheel == "A46I8V" || c.wheel == "A60K7V", "{}", c.name);
        assert_eq!(c.experiment.contact_length.is_some(), a46, "{}", c.name);
        assert!(c.experiment.grain_density.is_some(), "{}: measured G_dyn", c.name);
        assert_eq!(c.paper_dem.is_some(), a46, "{}", c.name);
    }
}

#[test]
fn cells_are_read_in_si_units() {
    let c = case("A46I8V-M-10").unwrap();
    assert_eq!(c.dressing, 'M');
    assert_eq!(c.dressing_depth, 20e-6);
    assert_eq!(c.dressing_feed, 0.4e-3);
    assert_eq!(c.normal_force, 9.3e3);
    assert_eq!(c.max_uncut_chip_thickness, Some(0.39e-6));
    assert_eq!(c.bond_fracture_depth, Some(243e-6));
    let e = c.experiment;
    assert!(rel(e.contact_length.unwrap(), 2.96e-3) < 1e-15 && rel(e.grain_density.unwrap(), 2.05e6) < 1e-15);
    assert_eq!(
        case("A60K7V-F-20").unwrap().experiment,
        Experiment { contact_length: None, grain_density: Some(3.23e6) }
    );
    let d = c.paper_dem.unwrap();
    assert_eq!((d.contacts, d.peak_penetration), (18.4, 4.78e-6));
    let coarse = case("A46I8V-C-10").unwrap();
    assert_eq!((coarse.max_uncut_chip_thickness, coarse.bond_fracture_depth), (None, None));
}

#[test]
fn unknown_case_name_lists_the_valid_ones() {
    let message = case("A46I8V-X-10").unwrap_err().to_string();
    assert!(message.contains("A46I8V-M-10") && message.contains("A60K7V-F-20"), "{message}");
}

#[test]
fn geometric_contact_length_with_machine_stiffness_matches_table_3_within_1_percent() {
    let k_m = ProcessParameters::default().machine_stiffness;
    for c in validation_cases().unwrap() {
        let d_s = wheel_record(&c.wheel).unwrap().diameter;
        let a_e = c.set_depth - c.normal_force / k_m; // Eq. 24
        let l_g = (d_s * a_e).sqrt(); // Eq. 5
        let error = rel(l_g, c.geometric_contact_length);
        assert!(error < 0.01, "{}: l_g {l_g} vs {} ({error})", c.name, c.geometric_contact_length);
    }
}

#[test]
fn tabulated_effective_depth_is_l_g_squared_over_d_s() {
    for c in validation_cases().unwrap() {
        let d_s = wheel_record(&c.wheel).unwrap().diameter;
        let a_e = c.geometric_contact_length.powi(2) / d_s;
        // a_e is printed to 0.01 um.
        assert!((a_e - c.effective_depth).abs() <= 0.005e-6, "{}", c.name);
    }
}

#[test]
fn coarse_a46i8v_bond_fracture_depth_from_eq_3_is_274_um() {
    let d_b =
        bond_fracture_depth_for_case(&case("A46I8V-C-10").unwrap(), BondFractureReading::TableOne).unwrap();
    assert!((d_b - 274e-6).abs() < 0.5e-6, "d_b = {d_b}");
    let (p, _) = parameters_for_case(&case("A46I8V-C-20").unwrap()).unwrap();
    assert_eq!(p.dressing.bond_fracture_depth, Some(d_b));
    assert_eq!(p.process.max_uncut_chip_thickness, None);
    // L from the wheel's medium and fine cases: about 2.1 mm (MODEL.md section 6).
    let l = p.process.grit_spacing.unwrap();
    assert!((l - 2.08e-3).abs() < 0.01e-3, "{l}");
}

#[test]
fn eq_3_with_the_measured_grain_density_reproduces_the_medium_d_b() {
    // Eq. 3 with the mean measured G_dyn of M-10 and M-20 gives Table 1's 243 um (the
    // same route for fine dressing gives 221 um against the table's 233 um, so only the
    // medium row is a check of the route).
    let c = case("A46I8V-M-10").unwrap();
    let tabulated = c.bond_fracture_depth.unwrap();
    let derived = bond_fracture_depth_for_case(&c, BondFractureReading::MeasuredDensity).unwrap();
    assert!((derived - tabulated).abs() < 1e-6, "{derived} vs {tabulated}");
}

#[test]
fn eq_3_with_the_measured_grain_density_gives_d_b_per_wheel_and_dressing() {
    // d_g (1 - G_dyn / G_o) by hand: G_o = 6 V_g / (pi d_g^2), d_g = 15.2 / M mm,
    // V_g = 2 (32 - S) %, G_dyn the mean of the two depths' measured values.
    let by_hand = |mesh: f64, structure: f64, g: [f64; 2]| {
        let d_g = 15.2e-3 / mesh;
        let g_o = 6.0 * 2.0 * (32.0 - structure) / 100.0 / (std::f64::consts::PI * d_g * d_g);
        d_g * (1.0 - (g[0] + g[1]) / 2.0 * 1e6 / g_o)
    };
    let expected = [
        ("A46I8V-F-20", by_hand(46.0, 8.0, [2.62, 2.93])),
        ("A60K7V-C-10", by_hand(60.0, 7.0, [1.83, 2.38])),
        ("A60K7V-M-20", by_hand(60.0, 7.0, [2.17, 3.0])),
        ("A60K7V-F-10", by_hand(60.0, 7.0, [2.83, 3.23])),
    ];
    for (name, d_b) in expected {
        let c = case(name).unwrap();
        let derived = bond_fracture_depth_for_case(&c, BondFractureReading::MeasuredDensity).unwrap();
        assert!(rel(derived, d_b) < 1e-12, "{name}: {derived} vs {d_b}");
        let (p, _) = parameters_for_case_with(&c, BondFractureReading::MeasuredDensity).unwrap();
        assert_eq!(p.dressing.bond_fracture_depth, Some(derived));
        let (p, _) = parameters_for_case_with(&c, BondFractureReading::TableOne).unwrap();
        if let Some(table) = c.bond_fracture_depth {
            assert_eq!(p.dressing.bond_fracture_depth, Some(table));
        }
    }
    assert_eq!(BondFractureReading::from_name("measured").unwrap(), BondFractureReading::MeasuredDensity);
    let message = BondFractureReading::from_name("x").unwrap_err().to_string();
    assert!(message.contains("bond_fracture_reading") && message.contains("table or measured"), "{message}");
}

#[test]
fn defaults_are_the_a46i8v_m_10_case() {
    let (p, loads) = parameters_for_case(&case("A46I8V-M-10").unwrap()).unwrap();
    let mut expected = ModelParameters::default();
    // Default None means b_d / f_d = 2.
    expected.dressing.overlap = Some(2.0);
    // A case is solved exactly (the paper's l_c), where the default answers from the map.
    expected.response.mode = crate::parameters::ResponseMode::Exact;
    // The per-wheel defaults are None and follow the designation and the dressing.
    assert_eq!(p, expected.resolved().unwrap());
    assert_eq!(p.resolved().unwrap(), p);
    let resolved = ModelParameters::default().resolved().unwrap();
    assert_eq!(resolved.wheel.density, Some(1854.0));
    assert_eq!(resolved.contact.sharpness_radius, Some(29e-6));
    assert_eq!(resolved.process.grit_spacing, Some(2.1431644099240625e-3));
    assert_eq!(loads, Loads::default());
}

#[test]
fn case_parameters_carry_the_case_and_its_wheel() {
    let c = case("A60K7V-F-20").unwrap();
    let (p, loads) = parameters_for_case(&c).unwrap();
    assert_eq!(p.wheel.designation, "A60K7V");
    assert_eq!(p.wheel.density, Some(2096.0));
    assert_eq!(p.geometry.slice_width, None);
    assert_eq!(p.contact.sharpness_radius, Some(27e-6));
    assert_eq!((p.dressing.feed, p.dressing.overlap), (0.2e-3, Some(4.0)));
    // d_b from the measured G_dyn (the adopted reading): 201.7 um, not Table 1's 178 um.
    let d_b = p.dressing.bond_fracture_depth.unwrap();
    assert!((d_b - 201.7e-6).abs() < 0.05e-6, "{d_b}");
    assert_eq!(
        parameters_for_case_with(&c, BondFractureReading::TableOne).unwrap().0.dressing.bond_fracture_depth,
        Some(178e-6)
    );
    assert_eq!(p.process.max_uncut_chip_thickness, None);
    // Eq. 18 with the group's mean L gives back Table 1's h_cu,MAX of the case within 5%:
    // the table's two fine A60K7V depths imply L = 1.61 and 1.76 mm.
    let a_e = crate::process::effective_depth(c.set_depth, c.normal_force, 2.2e9);
    let h = crate::process::max_uncut_chip_thickness(p.process.grit_spacing.unwrap(), 0.5, 24.0, a_e, 0.3);
    assert!(rel(h, 0.48e-6) < 0.05, "{h}");
    assert_eq!((loads.normal_force, loads.set_depth), (15.8e3, 20e-6));
    assert!(rel(loads.tangential_force, 0.49 * 15.8e3) < 1e-15);
}

#[test]
fn wheel_records_agree_with_eqs_6_8_and_the_grade_table() {
    let records = wheel_records().unwrap();
    assert_eq!(records.len(), 2);
    for r in records {
        let params =
            crate::parameters::WheelParameters { designation: r.designation.clone(), ..Default::default() };
        let p = WheelProperties::from_parameters(&params).unwrap();
        // d_g is printed to 0.001 mm.
        assert!((p.mean_grain_diameter - r.mean_grain_diameter).abs() <= 0.5e-6, "{}", r.designation);
        assert!((p.volume_fraction - r.volume_fraction).abs() < 1e-15, "{}", r.designation);
        assert_eq!(p.young_modulus, r.young_modulus, "{}", r.designation);
        assert_eq!(p.poisson_ratio, r.poisson_ratio);
    }
}

#[test]
fn parameter_defaults_match_process_csv() {
    let one = |symbol: &str| {
        let v = process_values(symbol).unwrap();
        assert_eq!(v.len(), 1, "{symbol}");
        v[0]
    };
    let process = ProcessParameters::default();
    let dressing = DressingParameters::default();
    let contact = ContactParameters::default();
    assert_eq!(one("v_s"), process.cutting_speed);
    assert_eq!(one("v_w"), process.work_speed);
    assert!(rel(one("k_m"), process.machine_stiffness) < 1e-15);
    assert_eq!(one("b_d"), dressing.width);
    assert_eq!(one("rho_d"), dressing.tip_radius);
    assert_eq!(one("a_d"), dressing.depth);
    assert_eq!(Some(one("sigma_y")), contact.yield_stress);
    assert!(process_values("no_such_symbol").is_err());
}

#[test]
fn cases_use_the_dressing_feeds_and_overlaps_of_process_csv() {
    let feeds = process_values("f_d").unwrap();
    let overlaps = process_values("u_d").unwrap();
    for c in validation_cases().unwrap() {
        let i = "CMF".find(c.dressing).unwrap();
        assert_eq!((c.dressing_feed, c.dressing_overlap), (feeds[i], overlaps[i]), "{}", c.name);
    }
}

#[test]
fn malformed_tables_are_data_errors_not_panics() {
    assert!(matches!(Table::parse("t", ""), Err(Error::Data { .. })));
    assert!(matches!(Table::parse("t", "a,b\n1\n"), Err(Error::Data { .. })));
    let table = Table::parse("t", "a,b\n1,x\n").unwrap();
    let row = table.rows().next().unwrap();
    assert!(matches!(row.number("b", Unit::Si), Err(Error::Data { .. })));
    assert!(matches!(row.number("c", Unit::Si), Err(Error::Data { .. })));
    assert_eq!(row.number("a", Unit::Si).unwrap(), 1.0);
}
