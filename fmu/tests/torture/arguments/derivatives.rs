//! Wrong arguments to the derivative calls (fmi2GetDirectionalDerivative,
//! fmi2SetRealInputDerivatives, fmi2GetRealOutputDerivatives): NULL arrays, value references
//! of the wrong kind, orders other than 1 and values that are not finite are refused with a
//! message; the instance stays usable.

use crate::fmi::{vr, Fmu, Status, ERROR, OK, WARNING};
use crate::sequence::{Phase, Setup};
use crate::Recorder;

use super::{run_case, strs};

pub(super) fn run(fmu: &Fmu, rec: &mut Recorder, s: &Setup, step: Phase) {
    let (fn_, ft, lc_, nc, k) = (vr("Fn"), vr("Ft"), vr("lc"), vr("Nc"), vr("contactStiffness"));
    type Directional = (&'static str, [u32; 1], [u32; 1], f64, &'static [Status], &'static str);
    let directional: [Directional; 6] = [
        ("lc along Fn", [lc_], [fn_], 1.0, &[OK], ""),
        ("contactStiffness along Ft", [k], [ft], 1.0, &[OK], ""),
        ("an unknown vr", [9999], [fn_], 1.0, &[ERROR], "unknown value reference 9999"),
        ("a known that is an output", [lc_], [lc_], 1.0, &[ERROR], "is not an input"),
        ("an unknown that is an Integer output", [nc], [fn_], 1.0, &[ERROR], "is not a Real output"),
        ("a seed of NaN", [lc_], [fn_], f64::NAN, &[ERROR], "allowed: a finite value"),
    ];
    for (what, unknown, known, seed, expected, fragment) in directional {
        let name = format!("fmi2GetDirectionalDerivative of {what}");
        let fragments =
            if fragment.is_empty() { vec![] } else { strs(&["fmi2GetDirectionalDerivative", fragment]) };
        run_case(rec, s, step, name, expected, fragments, |a| {
            let mut out = [f64::NAN];
            // SAFETY: one-element arrays, as the counts say.
            let got = unsafe {
                (fmu.get_directional_derivative)(
                    a.c,
                    unknown.as_ptr(),
                    1,
                    known.as_ptr(),
                    1,
                    [seed].as_ptr(),
                    out.as_mut_ptr(),
                )
            };
            if got == OK && !out[0].is_finite() {
                return WARNING; // a derivative that is not a number: reported as a wrong status
            }
            got
        });
    }
    type Rate = (&'static str, [u32; 1], i32, f64, &'static [Status], &'static str);
    let inputs: [Rate; 5] = [
        ("dFn/dt", [fn_], 1, 1e3, &[OK], ""),
        ("an order of 2", [fn_], 2, 1e3, &[ERROR], "order = 2"),
        ("an order of 0", [fn_], 0, 1e3, &[ERROR], "order = 0"),
        ("an output", [lc_], 1, 1.0, &[ERROR], "is not an input"),
        ("a rate of infinity", [ft], 1, f64::INFINITY, &[ERROR], "allowed: a finite value"),
    ];
    for (what, vrs, order, value, expected, fragment) in inputs {
        let name = format!("fmi2SetRealInputDerivatives of {what}");
        let fragments =
            if fragment.is_empty() { vec![] } else { strs(&["fmi2SetRealInputDerivatives", fragment]) };
        run_case(rec, s, step, name, expected, fragments, |a| unsafe {
            // SAFETY: one-element arrays, as the count says.
            (fmu.set_real_input_derivatives)(a.c, vrs.as_ptr(), 1, [order].as_ptr(), [value].as_ptr())
        });
    }
    type Derivative = (&'static str, [u32; 1], i32, &'static [Status], &'static str);
    let outputs: [Derivative; 4] = [
        ("lc, order 1", [lc_], 1, &[OK], ""),
        ("lc, order 2", [lc_], 2, &[ERROR], "order = 2"),
        ("an input", [fn_], 1, &[ERROR], "is not a Real output"),
        ("an unknown vr", [9999], 1, &[ERROR], "unknown value reference 9999"),
    ];
    for (what, vrs, order, expected, fragment) in outputs {
        let name = format!("fmi2GetRealOutputDerivatives of {what}");
        let fragments =
            if fragment.is_empty() { vec![] } else { strs(&["fmi2GetRealOutputDerivatives", fragment]) };
        run_case(rec, s, step, name, expected, fragments, |a| {
            let mut out = [f64::NAN];
            // SAFETY: one-element arrays, as the count says.
            let got = unsafe {
                (fmu.get_real_output_derivatives)(a.c, vrs.as_ptr(), 1, [order].as_ptr(), out.as_mut_ptr())
            };
            if got == OK && !out[0].is_finite() {
                return WARNING;
            }
            got
        });
    }
    run_case(
        rec,
        s,
        step,
        "fmi2GetDirectionalDerivative all NULL".into(),
        &[ERROR],
        strs(&["fmi2GetDirectionalDerivative"]),
        |a| unsafe {
            (fmu.get_directional_derivative)(
                a.c,
                std::ptr::null(),
                5,
                std::ptr::null(),
                5,
                std::ptr::null(),
                std::ptr::null_mut(),
            )
        },
    );
    run_case(
        rec,
        s,
        step,
        "fmi2SetRealInputDerivatives all NULL".into(),
        &[ERROR],
        strs(&["fmi2SetRealInputDerivatives"]),
        |a| unsafe {
            (fmu.set_real_input_derivatives)(
                a.c,
                std::ptr::null(),
                usize::MAX,
                std::ptr::null(),
                std::ptr::null(),
            )
        },
    );
    run_case(
        rec,
        s,
        step,
        "fmi2GetRealOutputDerivatives all NULL".into(),
        &[ERROR],
        strs(&["fmi2GetRealOutputDerivatives"]),
        |a| unsafe {
            (fmu.get_real_output_derivatives)(
                a.c,
                std::ptr::null(),
                usize::MAX,
                std::ptr::null(),
                std::ptr::null_mut(),
            )
        },
    );
}
