//! Every designation of the range the model claims (mesh 36-120, grade G-P, structure 4-12,
//! vitrified) builds, converges and gives finite outputs at one load case, with the per-wheel
//! defaults of the designation (`ModelParameters::resolved`, docs/MODEL.md section 5) and no
//! other parameter set. One wheel each of a shallow, short slice, so that the spread stays
//! cheap; `grindcontact designations` runs the full slice.
use grinding_contact::model::ContactModel;
use grinding_contact::parameters::{Loads, ModelParameters};

/// Corners and middle of the claimed range: every mesh end, grade end and structure end.
const SPREAD: [&str; 8] =
    ["A36G4V", "A120P12V", "A36P12V", "A120G4V", "A54M10V", "A80H6V", "A100K8V", "A70N5V"];

#[test]
fn a_spread_of_the_claimed_designations_builds_converges_and_answers_finite_outputs() {
    for designation in SPREAD {
        let mut p = ModelParameters::default();
        p.wheel.designation = designation.to_string();
        p.ensemble.wheels = 1;
        p.geometry.slice_height = 2.0e-3;
        p.geometry.slice_length = Some(20e-3);
        p.packing.cache = "off".into();
        let resolved = p.resolved().unwrap_or_else(|e| panic!("{designation}: {e}"));
        let d_b = resolved.dressing.bond_fracture_depth.unwrap();
        let d_g = 15.2e-3 / f64::from(grinding_contact::wheel::Designation::parse(designation).unwrap().mesh);
        assert!(d_b > 0.5 * d_g && d_b < d_g, "{designation}: d_b = {d_b} against d_g = {d_g}");
        let mut model = ContactModel::build(&p).unwrap_or_else(|e| panic!("{designation}: {e}"));
        let o = model.solve(&Loads::default()).unwrap_or_else(|e| panic!("{designation}: {e}"));
        assert!(o.converged && o.unconverged_wheels == 0, "{designation}: residual {}", o.residual);
        let finite = [
            o.contact_length,
            o.peak_penetration,
            o.deflection_max,
            o.contacts_mean,
            o.grain_density,
            o.force_mean,
            o.apparent_pressure,
            o.contact_stiffness,
        ];
        assert!(finite.iter().all(|v| v.is_finite() && *v > 0.0), "{designation}: {finite:?}");
        assert!(
            o.contact_length > o.geometric_contact_length,
            "{designation}: l_c {} <= l_g",
            o.contact_length
        );
    }
}

#[test]
fn a_designation_no_rule_covers_is_refused_naming_it() {
    let mut p = ModelParameters::default();
    p.wheel.designation = "A220K7V".into();
    let message = ContactModel::build(&p).expect_err("mesh 220 has no per-wheel defaults").to_string();
    assert!(message.contains("A220K7V") && message.contains("mesh"), "{message}");
}
