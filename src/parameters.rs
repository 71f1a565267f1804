//! Every parameter of the model, each declared once.
//!
//! A parameter is one entry of the [`parameter_group!`] of its struct (one file per group
//! here): its doc comment (meaning, unit, default, the paper's equation or table), its
//! default, its [`Field`](crate::error::Field) (path, name with unit, static range), when it
//! is used, and its FMU variable (value reference, name, unit and display unit,
//! description). The struct, its `Default`, the constants of [`field`], the range checks of
//! `ModelParameters::check` and `Loads::check`, and the FMU's variable table
//! (`modelDescription`) are generated from it. The defaults describe the validation case
//! A46I8V-M-10 (paper Table 1 and Table 3); the per-wheel ones (density, d_b, L, rho_s) are
//! `None` and follow the designation and the dressing (`ModelParameters::resolved`).

use std::sync::OnceLock;

#[macro_use]
pub mod declaration;
pub mod field;

mod baseline;
mod contact;
mod dressing;
mod ensemble;
mod geometry;
mod johnson_cook;
mod loads;
mod model;
mod packing;
mod process;
mod response;
mod solver;
mod wheel;

pub use baseline::BaselineParameters;
pub use contact::{ContactParameters, CuttingArcReading, PeakDepthReading, ShawFactorReading};
pub use dressing::{DressingParameters, FractureAmplitudeRule};
pub use ensemble::{EnsembleParameters, MAX_WHEELS};
pub(crate) use geometry::SLICE_WIDTH_IN_GRAINS;
pub use geometry::{GeometryParameters, MAX_ELEMENTS, SLICE_LENGTH};
pub use johnson_cook::JohnsonCookState;
pub use loads::{Loads, MAX_FORCE_RATIO, MAX_NORMAL_FORCE, MAX_SET_DEPTH};
pub use model::ModelParameters;
pub use packing::PackingParameters;
pub use process::{ProcessParameters, MAX_CUTTING_SPEED};
pub use response::{ResponseMode, ResponseParameters, ENVELOPE_WIDTH};
pub use solver::{SolverKind, SolverParameters, MIN_TOLERANCE};
pub use wheel::WheelParameters;

use declaration::{Declared, Parameter};

/// Every declared parameter of [`ModelParameters`], in field order.
pub fn declared() -> &'static [&'static Parameter<ModelParameters>] {
    static ALL: OnceLock<Vec<&'static Parameter<ModelParameters>>> = OnceLock::new();
    ALL.get_or_init(|| {
        let mut out = Vec::new();
        ModelParameters::declare(&mut out);
        out
    })
}

/// Every declared field of [`Loads`], in field order.
pub fn declared_loads() -> &'static [&'static Parameter<Loads>] {
    static ALL: OnceLock<Vec<&'static Parameter<Loads>>> = OnceLock::new();
    ALL.get_or_init(|| {
        let mut out = Vec::new();
        Loads::declare(&mut out);
        out
    })
}

#[cfg(test)]
mod tests {
    use super::declaration::{Access, Variable};
    use super::*;
    use crate::error::{Bound, Error, Field};

    /// The defaults, with the option on under which `p`'s value is used (Johnson-Cook's state
    /// without a given sigma_y, the explicit solver's settings with that solver).
    fn using(p: &Parameter<ModelParameters>) -> ModelParameters {
        let mut m = ModelParameters::default();
        if !(p.applies)(&m) {
            m.contact.yield_stress = None;
            m.solver.kind = SolverKind::Explicit;
        }
        assert!((p.applies)(&m), "{}: no defaults use it", p.field.path);
        m
    }

    /// The values of the other fields under which a bound of `v` meets the rules between
    /// fields: v_w <= v_s, a_d < rho_d, h_s <= d_s / 4 with a chord that holds the window,
    /// l_s <= d_s, each envelope's maximum at least 1.01 times its minimum.
    fn context(v: &Variable<ModelParameters>, x: f64, m: &mut ModelParameters) {
        match v.name {
            "v_s" => m.process.work_speed = m.process.work_speed.min(0.5 * x),
            "v_w" => m.process.cutting_speed = MAX_CUTTING_SPEED,
            "rho_d" => m.dressing.depth = m.dressing.depth.min(0.5 * x),
            "d_s" => {
                m.geometry.slice_height = m.geometry.slice_height.min(0.25 * x);
                m.geometry.slice_length = None;
            }
            "h_s" | "l_s" => m.geometry.wheel_diameter = WHEEL_DIAMETER_MAX,
            "mapFnMax" => m.response.normal_force_min = m.response.normal_force_min.min(0.5 * x),
            "mapMuMax" => m.response.force_ratio_min = m.response.force_ratio_min.min(0.5 * x),
            "mapAeMax" => m.response.effective_depth_min = m.response.effective_depth_min.min(0.5 * x),
            "mapFnMin" => m.response.normal_force_max = MAX_NORMAL_FORCE,
            "mapMuMin" => m.response.force_ratio_max = MAX_FORCE_RATIO,
            "mapAeMin" => m.response.effective_depth_max = MAX_SET_DEPTH,
            _ => {}
        }
    }

    const WHEEL_DIAMETER_MAX: f64 = 2.0;

    /// Bounds that a rule between fields makes unreachable whatever the other fields: no
    /// designation takes a cutting plane near 0 (h_s >= 4 d_g, a chord that holds the window).
    const RULE_LIMITED: &[&str] = &["h_s min"];

    /// The value of `v` set to `x` through its FMU setter; None for a type without numbers.
    fn with<R: Clone>(v: &Variable<R>, base: &R, x: f64) -> Option<R> {
        let mut r = base.clone();
        match v.access {
            Access::Real { set, .. } => set(&mut r, x),
            Access::Integer { set, .. } => set(&mut r, x as i32),
            _ => return None,
        }
        Some(r)
    }

    /// The bounds of a variable to try: (label, value that must pass, values just outside
    /// that must fail). An exclusive bound is tried just inside (the smallest positive normal
    /// number for an exclusive 0); 0 is "none" for an optional field, whose own range may
    /// start above it; a bound of an integer that its FMI type sets, not the declared range,
    /// has no outside.
    fn bounds<R>(p: &Parameter<R>, v: &Variable<R>) -> Vec<(&'static str, f64, Vec<f64>)> {
        let integer = matches!(v.access, Access::Integer { .. });
        let step = |x: f64, up: bool| match (integer, up) {
            (true, true) => x + 1.0,
            (true, false) => x - 1.0,
            (false, true) => x.next_up(),
            (false, false) => x.next_down(),
        };
        let just_inside = |m: f64, up: bool| if m == 0.0 && up { f64::MIN_POSITIVE } else { step(m, up) };
        let range = p.field.range;
        let mut out = Vec::new();
        if v.optional {
            out.push(("none", 0.0, vec![-f64::MIN_POSITIVE]));
            if let Bound::Inclusive(m) = range.min {
                if m > 0.0 {
                    out.push(("range min", m, vec![m.next_down()]));
                }
            }
        } else if let Some(min) = v.min {
            out.push(match range.min {
                Bound::Inclusive(m) => ("min", m, vec![step(m, false)]),
                Bound::Exclusive(m) => ("min", just_inside(m, true), vec![m, step(m, false)]),
                Bound::Unbounded => ("min", min, vec![]),
            });
        }
        if let Some(max) = v.max {
            out.push(match range.max {
                Bound::Inclusive(m) => ("max", m, vec![step(m, true)]),
                Bound::Exclusive(m) => ("max", just_inside(m, false), vec![m, step(m, true)]),
                Bound::Unbounded => ("max", max, vec![]),
            });
        }
        out
    }

    fn refused_naming(e: Option<Error>, field: &Field) -> bool {
        matches!(e, Some(Error::Parameter { path, .. }) if path == field.path)
    }

    #[test]
    fn every_declared_bound_is_accepted_and_every_value_just_outside_it_refused_naming_its_variable() {
        let mut tried = 0;
        for p in declared() {
            let Some(v) = &p.variable else { continue };
            for (label, inside, outside) in bounds(p, v) {
                let mut base = using(p);
                context(v, inside, &mut base);
                let Some(m) = with(v, &base, inside) else { continue };
                let result = m.check().err();
                if RULE_LIMITED.contains(&format!("{} {label}", v.name).as_str()) {
                    assert!(refused_naming(result, &p.field), "{} {label} = {inside}", v.name);
                } else {
                    assert!(result.is_none(), "{} {label} = {inside}: {result:?}", v.name);
                }
                for x in outside {
                    let m = with(v, &using(p), x).expect("a number");
                    assert!(refused_naming(m.check().err(), &p.field), "{} = {x} ({label})", v.name);
                }
                tried += 1;
            }
        }
        for p in declared_loads() {
            let Some(v) = &p.variable else { continue };
            for (label, inside, outside) in bounds(p, v) {
                let l = with(v, &Loads::default(), inside).expect("a Real");
                assert!(l.check().is_ok(), "{} {label} = {inside}", v.name);
                for x in outside {
                    let l = with(v, &Loads::default(), x).expect("a Real");
                    assert!(refused_naming(l.check().err(), &p.field), "{} = {x}", v.name);
                }
                tried += 1;
            }
        }
        assert!(tried >= 80, "only {tried} bounds tried");
    }

    #[test]
    fn descriptions_that_quote_a_constant_or_a_default_quote_its_value() {
        let description = |name: &str| {
            declared()
                .iter()
                .filter_map(|p| p.variable.as_ref())
                .find(|v| v.name == name)
                .unwrap_or_else(|| panic!("{name}"))
                .description
        };
        let width = format!("{SLICE_WIDTH_IN_GRAINS:.1} mean grain diameters");
        assert!(description("b_s").contains(&width), "b_s: {width}");
        let wheels = format!("the default {} (the paper's)", ModelParameters::default().ensemble.wheels);
        assert!(description("nWheels").contains(&wheels), "nWheels: {wheels}");
    }

    #[test]
    fn the_shortest_declared_slice_holds_the_window_and_its_guards() {
        use crate::geometry::{WINDOW_GUARD, WINDOW_HALF_LENGTH};
        assert_eq!(geometry::SHORTEST_SLICE, 2.0 * (WINDOW_HALF_LENGTH + 2.0 * WINDOW_GUARD));
        assert_eq!(field::SLICE_LENGTH.range.min, Bound::Inclusive(geometry::SHORTEST_SLICE));
    }

    #[test]
    fn the_declared_poisson_ratio_is_the_calibration_grid() {
        let table = crate::calibration::shipped_table().unwrap();
        let grid = table.poisson_ratios();
        let range = field::POISSON_RATIO.range;
        assert_eq!(range.min, Bound::Inclusive(grid[0]));
        assert_eq!(range.max, Bound::Inclusive(grid[grid.len() - 1]));
    }

    #[test]
    fn every_parameter_is_declared_once_with_a_unique_path_and_value_reference() {
        let all = declared();
        for (i, a) in all.iter().enumerate() {
            for b in &all[i + 1..] {
                assert_ne!(a.field.path, b.field.path);
                if let (Some(x), Some(y)) = (&a.variable, &b.variable) {
                    assert_ne!(x.value_reference, y.value_reference, "{} / {}", x.name, y.name);
                }
            }
        }
        assert!(ModelParameters::default().check().is_ok());
        assert!(Loads::default().check().is_ok());
    }
}
