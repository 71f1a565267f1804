//! Wrong arguments to legal calls: NULL pointers, zero and negative (wrapped) sizes, value
//! references out of range or of the wrong type, foreign state pointers, step sizes <= 0,
//! communication points that do not follow, status kinds that do not exist. fmi2Error (or the
//! documented fmi2Discard) with a message that names the problem; the instance steps on.

use std::ffi::{c_char, c_int, CString};

use crate::fmi::{status_name, vr, Fmu, Instance, State, Status, DISCARD, ERROR, OK, WARNING};
use crate::sequence::{setup, usable, Phase, Setup};
use crate::{expect_status, Outcome, Recorder};

mod derivatives;

/// Sizes a host may pass by mistake: a negative int converted to size_t, and beyond
/// isize::MAX bytes.
const NEGATIVE_SIZES: [usize; 4] = [usize::MAX, usize::MAX - 7, 1 << 63, (1 << 61) + 1];

fn run_case(
    rec: &mut Recorder,
    s: &Setup,
    phase: Phase,
    name: String,
    expected: &'static [Status],
    fragments: Vec<String>,
    body: impl FnOnce(&Instance) -> Status,
) {
    rec.case(name, || {
        let a = &s.a;
        let state = s.states.iter().find(|(p, _)| *p == phase).expect("phase state").1;
        assert_eq!(a.set_state(state), OK);
        a.log.clear();
        let got = body(a);
        let mut problems = Vec::new();
        let f: Vec<&str> = fragments.iter().map(String::as_str).collect();
        expect_status(&mut problems, got, expected, &a.log, &f);
        if let Err(e) = usable(a, s.step_state, &s.reference) {
            problems.push(e);
        }
        Outcome::new(status_name(got), problems)
    });
}

/// A case on FMU states: its name, the statuses allowed, the message fragments expected and
/// the call.
type StateCase<'a> = (&'a str, &'static [Status], &'a [&'a str], Box<dyn Fn(&Instance) -> Status + 'a>);

fn strs(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

pub fn run(fmu: &Fmu, rec: &mut Recorder) {
    let s = setup(fmu);
    let step = Phase::StepComplete;
    let lc = vr("lc");

    // Value references that do not exist (inputs 1..3, outputs 10..27, 101..120, 201..220,
    // parameters 1000..1070 with gaps).
    let unknown =
        [0u32, 4, 9, 28, 100, 121, 200, 221, 999, 1005, 1071, 65_535, i32::MAX as u32 + 1, u32::MAX];
    for r in unknown {
        run_case(
            rec,
            &s,
            step,
            format!("fmi2GetReal vr {r} (unknown)"),
            &[ERROR],
            strs(&["fmi2GetReal", &format!("unknown value reference {r}")]),
            |a| {
                let mut x = [0.0];
                // SAFETY: one value reference, one slot.
                unsafe { (fmu.get_real)(a.c, [r].as_ptr(), 1, x.as_mut_ptr()) }
            },
        );
        run_case(
            rec,
            &s,
            step,
            format!("fmi2SetReal vr {r} (unknown)"),
            &[ERROR],
            strs(&["fmi2SetReal", &format!("unknown value reference {r}")]),
            |a| {
                // SAFETY: as above.
                unsafe { (fmu.set_real)(a.c, [r].as_ptr(), 1, [1.0].as_ptr()) }
            },
        );
    }
    run_case(
        rec,
        &s,
        step,
        "fmi2GetReal [lc, unknown 4]".into(),
        &[ERROR],
        strs(&["unknown value reference 4"]),
        |a| {
            let mut x = [0.0; 2];
            // SAFETY: two value references, two slots.
            unsafe { (fmu.get_real)(a.c, [lc, 4].as_ptr(), 2, x.as_mut_ptr()) }
        },
    );
    run_case(
        rec,
        &s,
        step,
        "fmi2GetReal [lc, lc] (a repeated reference is legal)".into(),
        &[OK],
        vec![],
        |a| {
            let mut x = [0.0; 2];
            // SAFETY: as above.
            unsafe { (fmu.get_real)(a.c, [lc, lc].as_ptr(), 2, x.as_mut_ptr()) }
        },
    );
    run_case(
        rec,
        &s,
        step,
        "fmi2GetReal of 100,000 unknown references".into(),
        &[ERROR],
        strs(&["unknown value reference 4"]),
        |a| {
            let r = vec![4u32; 100_000];
            let mut x = vec![0.0; 100_000];
            // SAFETY: 100,000 references and slots.
            unsafe { (fmu.get_real)(a.c, r.as_ptr(), r.len(), x.as_mut_ptr()) }
        },
    );

    // Wrong types.
    let wrong_type: [(&str, &str); 8] = [
        ("fmi2GetInteger", "lc"),
        ("fmi2GetBoolean", "lc"),
        ("fmi2GetString", "lc"),
        ("fmi2GetReal", "Nc"),
        ("fmi2GetReal", "wheel"),
        ("fmi2GetInteger", "converged"),
        ("fmi2SetInteger", "Fn"),
        ("fmi2SetString", "Fn"),
    ];
    for (f, name) in wrong_type {
        let r = vr(name);
        run_case(
            rec,
            &s,
            Phase::InitializationMode,
            format!("{f} of {name} (wrong type)"),
            &[ERROR],
            strs(&[f, name]),
            |a| {
                let mut x = [0.0];
                let mut i = [0 as c_int];
                let mut p: [*const c_char; 1] = [std::ptr::null()];
                let text = CString::new("x").expect("no NUL");
                // SAFETY: one reference, one slot of the function's type.
                unsafe {
                    match f {
                        "fmi2GetInteger" => (fmu.get_integer)(a.c, [r].as_ptr(), 1, i.as_mut_ptr()),
                        "fmi2GetBoolean" => (fmu.get_boolean)(a.c, [r].as_ptr(), 1, i.as_mut_ptr()),
                        "fmi2GetString" => (fmu.get_string)(a.c, [r].as_ptr(), 1, p.as_mut_ptr()),
                        "fmi2GetReal" => (fmu.get_real)(a.c, [r].as_ptr(), 1, x.as_mut_ptr()),
                        "fmi2SetInteger" => (fmu.set_integer)(a.c, [r].as_ptr(), 1, [1].as_ptr()),
                        _ => (fmu.set_string)(a.c, [r].as_ptr(), 1, [text.as_ptr()].as_ptr()),
                    }
                }
            },
        );
    }
    for name in ["lc", "pressureZ[1]", "converged"] {
        let r = vr(name);
        run_case(rec, &s, step, format!("fmi2SetReal of output {name}"), &[ERROR], strs(&[name]), |a| {
            // SAFETY: one reference, one value.
            unsafe { (fmu.set_real)(a.c, [r].as_ptr(), 1, [1.0].as_ptr()) }
        });
    }

    // NULL pointers and sizes for the getters and setters.
    type Raw = fn(&Fmu, &Instance, *const u32, usize, bool) -> Status;
    let accessors: [(&str, Raw); 8] = [
        ("fmi2GetReal", |f, a, r, n, null| {
            let mut x = [0.0];
            // SAFETY: under test: r/x NULL or of 1 element, n possibly a lie.
            unsafe { (f.get_real)(a.c, r, n, if null { std::ptr::null_mut() } else { x.as_mut_ptr() }) }
        }),
        ("fmi2GetInteger", |f, a, r, n, null| {
            let mut x = [0];
            // SAFETY: as above.
            unsafe { (f.get_integer)(a.c, r, n, if null { std::ptr::null_mut() } else { x.as_mut_ptr() }) }
        }),
        ("fmi2GetBoolean", |f, a, r, n, null| {
            let mut x = [0];
            // SAFETY: as above.
            unsafe { (f.get_boolean)(a.c, r, n, if null { std::ptr::null_mut() } else { x.as_mut_ptr() }) }
        }),
        ("fmi2GetString", |f, a, r, n, null| {
            let mut x: [*const c_char; 1] = [std::ptr::null()];
            // SAFETY: as above.
            unsafe { (f.get_string)(a.c, r, n, if null { std::ptr::null_mut() } else { x.as_mut_ptr() }) }
        }),
        ("fmi2SetReal", |f, a, r, n, null| {
            let x = [9.3e3];
            // SAFETY: as above.
            unsafe { (f.set_real)(a.c, r, n, if null { std::ptr::null() } else { x.as_ptr() }) }
        }),
        ("fmi2SetInteger", |f, a, r, n, null| {
            let x = [1];
            // SAFETY: as above.
            unsafe { (f.set_integer)(a.c, r, n, if null { std::ptr::null() } else { x.as_ptr() }) }
        }),
        ("fmi2SetBoolean", |f, a, r, n, null| {
            let x = [1];
            // SAFETY: as above.
            unsafe { (f.set_boolean)(a.c, r, n, if null { std::ptr::null() } else { x.as_ptr() }) }
        }),
        ("fmi2SetString", |f, a, r, n, null| {
            let text = CString::new("A46I8V").expect("no NUL");
            let x = [text.as_ptr()];
            // SAFETY: as above.
            unsafe { (f.set_string)(a.c, r, n, if null { std::ptr::null() } else { x.as_ptr() }) }
        }),
    ];
    for (f, call) in accessors {
        // A variable of the accessor's type, settable in initialisation mode.
        let var = match f {
            "fmi2GetReal" => "lc",
            "fmi2GetInteger" => "Nc",
            "fmi2GetBoolean" => "converged",
            "fmi2GetString" | "fmi2SetString" => "wheel",
            "fmi2SetReal" => "Fn",
            "fmi2SetInteger" => "nWheels",
            _ => "helixShift",
        };
        let r = [vr(var)];
        let init = Phase::InitializationMode;
        run_case(rec, &s, init, format!("{f} vr NULL, nvr 1"), &[ERROR], strs(&[f, "NULL"]), |a| {
            call(fmu, a, std::ptr::null(), 1, false)
        });
        run_case(rec, &s, init, format!("{f} value NULL, nvr 1"), &[ERROR], strs(&[f, "NULL"]), |a| {
            call(fmu, a, r.as_ptr(), 1, true)
        });
        run_case(rec, &s, init, format!("{f} both NULL, nvr 0 (nothing to do)"), &[OK], vec![], |a| {
            call(fmu, a, std::ptr::null(), 0, true)
        });
        run_case(rec, &s, init, format!("{f} nvr 0 with valid arrays"), &[OK], vec![], |a| {
            call(fmu, a, r.as_ptr(), 0, false)
        });
        for n in NEGATIVE_SIZES {
            run_case(
                rec,
                &s,
                init,
                format!("{f} nvr {n} (negative as a signed size)"),
                &[ERROR],
                strs(&[f, &format!("{n}")]),
                |a| call(fmu, a, r.as_ptr(), n, false),
            );
        }
    }
    run_case(
        rec,
        &s,
        Phase::InitializationMode,
        "fmi2SetString with a NULL string".into(),
        &[ERROR],
        strs(&["fmi2SetString", "NULL"]),
        |a| {
            let p: [*const c_char; 1] = [std::ptr::null()];
            // SAFETY: one reference, one (NULL) string.
            unsafe { (fmu.set_string)(a.c, [vr("wheel")].as_ptr(), 1, p.as_ptr()) }
        },
    );

    // fmi2SetDebugLogging.
    let cat = |s: &str| CString::new(s).expect("no NUL");
    let (all, bogus, empty) = (cat("logAll"), cat("logBogus%n"), cat(""));
    run_case(
        rec,
        &s,
        step,
        "fmi2SetDebugLogging categories NULL, n 1".into(),
        &[ERROR],
        strs(&["fmi2SetDebugLogging", "NULL"]),
        |a| {
            // SAFETY: under test.
            unsafe { (fmu.set_debug_logging)(a.c, 1, 1, std::ptr::null()) }
        },
    );
    run_case(
        rec,
        &s,
        step,
        "fmi2SetDebugLogging a NULL category".into(),
        &[ERROR],
        strs(&["fmi2SetDebugLogging", "NULL"]),
        |a| {
            let p: [*const c_char; 1] = [std::ptr::null()];
            // SAFETY: one (NULL) category.
            unsafe { (fmu.set_debug_logging)(a.c, 1, 1, p.as_ptr()) }
        },
    );
    run_case(
        rec,
        &s,
        step,
        "fmi2SetDebugLogging unknown category logBogus%n".into(),
        &[ERROR],
        strs(&["unknown log category", "logBogus%%n"]),
        |a| {
            // SAFETY: one category.
            unsafe { (fmu.set_debug_logging)(a.c, 1, 1, [bogus.as_ptr()].as_ptr()) }
        },
    );
    run_case(
        rec,
        &s,
        step,
        "fmi2SetDebugLogging empty category name".into(),
        &[ERROR],
        strs(&["unknown log category"]),
        |a| {
            // SAFETY: one category.
            unsafe { (fmu.set_debug_logging)(a.c, 1, 1, [empty.as_ptr()].as_ptr()) }
        },
    );
    run_case(rec, &s, step, "fmi2SetDebugLogging logAll".into(), &[OK], vec![], |a| {
        // SAFETY: one category.
        unsafe { (fmu.set_debug_logging)(a.c, 1, 1, [all.as_ptr()].as_ptr()) }
    });
    for n in NEGATIVE_SIZES {
        run_case(
            rec,
            &s,
            step,
            format!("fmi2SetDebugLogging nCategories {n}"),
            &[ERROR],
            strs(&["fmi2SetDebugLogging", &format!("{n}")]),
            |a| {
                // SAFETY: one valid category, n a lie.
                unsafe { (fmu.set_debug_logging)(a.c, 1, n, [all.as_ptr()].as_ptr()) }
            },
        );
    }

    // FMU states: NULL and foreign pointers, wrong sizes.
    let foreign = Box::into_raw(Box::new([0x5a5a_5a5a_5a5a_5a5au64; 32])) as State;
    let st = s.step_state;
    let bytes = s.bytes.clone();
    let state_cases: Vec<StateCase> = vec![
        (
            "fmi2GetFMUstate FMUstate NULL",
            &[ERROR],
            &["fmi2GetFMUstate", "NULL"],
            Box::new(|a| unsafe { (fmu.get_fmu_state)(a.c, std::ptr::null_mut()) }),
        ),
        (
            "fmi2GetFMUstate *FMUstate foreign",
            &[ERROR],
            &["fmi2GetFMUstate", "neither NULL nor a state"],
            Box::new(|a| {
                let mut p = foreign;
                unsafe { (fmu.get_fmu_state)(a.c, &mut p) }
            }),
        ),
        (
            "fmi2SetFMUstate NULL",
            &[ERROR],
            &["fmi2SetFMUstate", "NULL"],
            Box::new(|a| unsafe { (fmu.set_fmu_state)(a.c, std::ptr::null_mut()) }),
        ),
        (
            "fmi2SetFMUstate foreign",
            &[ERROR],
            &["fmi2SetFMUstate", "not a state"],
            Box::new(|a| unsafe { (fmu.set_fmu_state)(a.c, foreign) }),
        ),
        (
            "fmi2SetFMUstate the instance pointer",
            &[ERROR],
            &["fmi2SetFMUstate", "not a state"],
            Box::new(|a| unsafe { (fmu.set_fmu_state)(a.c, a.c) }),
        ),
        (
            "fmi2FreeFMUstate FMUstate NULL",
            &[ERROR],
            &["fmi2FreeFMUstate", "NULL"],
            Box::new(|a| unsafe { (fmu.free_fmu_state)(a.c, std::ptr::null_mut()) }),
        ),
        (
            "fmi2FreeFMUstate *FMUstate NULL (ignored)",
            &[OK],
            &[],
            Box::new(|a| {
                let mut p: State = std::ptr::null_mut();
                unsafe { (fmu.free_fmu_state)(a.c, &mut p) }
            }),
        ),
        (
            "fmi2FreeFMUstate *FMUstate foreign",
            &[ERROR],
            &["fmi2FreeFMUstate", "not a state"],
            Box::new(|a| {
                let mut p = foreign;
                unsafe { (fmu.free_fmu_state)(a.c, &mut p) }
            }),
        ),
        (
            "fmi2SerializedFMUstateSize state NULL",
            &[ERROR],
            &["fmi2SerializedFMUstateSize", "NULL"],
            Box::new(|a| {
                let mut n = 0;
                unsafe { (fmu.serialized_size)(a.c, std::ptr::null_mut(), &mut n) }
            }),
        ),
        (
            "fmi2SerializedFMUstateSize state foreign",
            &[ERROR],
            &["fmi2SerializedFMUstateSize", "not a state"],
            Box::new(|a| {
                let mut n = 0;
                unsafe { (fmu.serialized_size)(a.c, foreign, &mut n) }
            }),
        ),
        (
            "fmi2SerializedFMUstateSize size NULL",
            &[ERROR],
            &["fmi2SerializedFMUstateSize", "NULL"],
            Box::new(|a| unsafe { (fmu.serialized_size)(a.c, st, std::ptr::null_mut()) }),
        ),
        (
            "fmi2SerializeFMUstate buffer NULL",
            &[ERROR],
            &["fmi2SerializeFMUstate", "non-NULL"],
            Box::new(|a| unsafe { (fmu.serialize)(a.c, st, std::ptr::null_mut(), 1 << 20) }),
        ),
        (
            "fmi2SerializeFMUstate size 0",
            &[ERROR],
            &["fmi2SerializeFMUstate", "size = 0"],
            Box::new(|a| {
                let mut b = [0u8; 1];
                unsafe { (fmu.serialize)(a.c, st, b.as_mut_ptr().cast(), 0) }
            }),
        ),
        (
            "fmi2SerializeFMUstate size one short",
            &[ERROR],
            &["fmi2SerializeFMUstate", "allowed: >="],
            Box::new(|a| {
                let n = bytes.len() - 1;
                let mut b = vec![0u8; n];
                unsafe { (fmu.serialize)(a.c, st, b.as_mut_ptr().cast(), n) }
            }),
        ),
        (
            "fmi2SerializeFMUstate size larger than needed",
            &[OK],
            &[],
            Box::new(|a| {
                let mut b = vec![0u8; bytes.len() * 2];
                unsafe { (fmu.serialize)(a.c, st, b.as_mut_ptr().cast(), b.len()) }
            }),
        ),
        (
            "fmi2SerializeFMUstate state foreign",
            &[ERROR],
            &["fmi2SerializeFMUstate", "not a state"],
            Box::new(|a| {
                let mut b = vec![0u8; bytes.len()];
                unsafe { (fmu.serialize)(a.c, foreign, b.as_mut_ptr().cast(), b.len()) }
            }),
        ),
        (
            "fmi2DeSerializeFMUstate bytes NULL",
            &[ERROR],
            &["fmi2DeSerializeFMUstate", "NULL"],
            Box::new(|a| {
                let mut p: State = std::ptr::null_mut();
                unsafe { (fmu.deserialize)(a.c, std::ptr::null(), 100, &mut p) }
            }),
        ),
        (
            "fmi2DeSerializeFMUstate size 0",
            &[ERROR],
            &["fmi2DeSerializeFMUstate", "0 bytes"],
            Box::new(|a| {
                let mut p: State = std::ptr::null_mut();
                unsafe { (fmu.deserialize)(a.c, bytes.as_ptr().cast(), 0, &mut p) }
            }),
        ),
        (
            "fmi2DeSerializeFMUstate FMUstate NULL",
            &[ERROR],
            &["fmi2DeSerializeFMUstate", "NULL"],
            Box::new(|a| unsafe {
                (fmu.deserialize)(a.c, bytes.as_ptr().cast(), bytes.len(), std::ptr::null_mut())
            }),
        ),
        (
            "fmi2DeSerializeFMUstate *FMUstate foreign",
            &[ERROR],
            &["fmi2DeSerializeFMUstate", "neither NULL nor a state"],
            Box::new(|a| {
                let mut p = foreign;
                unsafe { (fmu.deserialize)(a.c, bytes.as_ptr().cast(), bytes.len(), &mut p) }
            }),
        ),
        (
            "fmi2DeSerializeFMUstate into a live state (reused)",
            &[OK],
            &[],
            Box::new(|a| {
                let mut p = a.get_state();
                let r = unsafe { (fmu.deserialize)(a.c, bytes.as_ptr().cast(), bytes.len(), &mut p) };
                a.free_state(p);
                r
            }),
        ),
    ];
    for (name, expected, fragments, body) in state_cases {
        run_case(rec, &s, step, name.into(), expected, strs(fragments), |a| body(a));
    }
    // For bytes, only sizes beyond isize::MAX are impossible.
    for n in &NEGATIVE_SIZES[..3] {
        let n = *n;
        run_case(
            rec,
            &s,
            step,
            format!("fmi2DeSerializeFMUstate size {n}"),
            &[ERROR],
            strs(&["fmi2DeSerializeFMUstate", &format!("{n}")]),
            |a| {
                let mut p: State = std::ptr::null_mut();
                // SAFETY: under test: the size is a lie; a correct FMU reads nothing.
                unsafe { (fmu.deserialize)(a.c, bytes.as_ptr().cast(), n, &mut p) }
            },
        );
    }

    // Steps: sizes and communication points.
    for h in [0.0, -0.0, -1.0, -1e-300, f64::MIN, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        run_case(
            rec,
            &s,
            step,
            format!("fmi2DoStep h = {h}"),
            &[ERROR],
            strs(&["fmi2DoStep", "communicationStepSize"]),
            |a| a.do_step(a.time(), h),
        );
    }
    for h in [1e-300, 5e-324, 1e300] {
        run_case(
            rec,
            &s,
            step,
            format!("fmi2DoStep h = {h} (legal)"),
            &[OK, WARNING],
            strs(&["fmi2DoStep"]),
            |a| a.do_step(a.time(), h),
        );
    }
    for dt in [-1.0, 1.0, -1e-6, 1e-6, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        run_case(
            rec,
            &s,
            step,
            format!("fmi2DoStep at the current time {dt:+}"),
            &[ERROR],
            strs(&["fmi2DoStep", "currentCommunicationPoint"]),
            |a| a.do_step(a.time() + dt, 1.0),
        );
    }
    run_case(
        rec,
        &s,
        step,
        "fmi2DoStep twice at the same point".into(),
        &[ERROR],
        strs(&["currentCommunicationPoint"]),
        |a| {
            let t = a.time();
            assert_eq!(a.do_step(t, 1.0), OK);
            a.log.clear();
            a.do_step(t, 1.0)
        },
    );
    run_case(
        rec,
        &s,
        Phase::Instantiated,
        "fmi2DoStep past stopTime".into(),
        &[WARNING],
        strs(&["stopTime"]),
        |a| {
            // SAFETY: valid instance.
            unsafe {
                assert_eq!((fmu.setup_experiment)(a.c, 0, 0.0, 0.0, 1, 0.5), OK);
                assert_eq!((fmu.enter_initialization_mode)(a.c), OK);
                assert!(matches!((fmu.exit_initialization_mode)(a.c), OK | WARNING));
            }
            a.log.clear();
            a.do_step(0.0, 1.0)
        },
    );

    // fmi2SetupExperiment.
    for (what, start, stop_defined, stop) in [
        ("startTime NaN", f64::NAN, 0, 0.0),
        ("startTime +inf", f64::INFINITY, 0, 0.0),
        ("startTime -inf", f64::NEG_INFINITY, 0, 0.0),
        ("stopTime < startTime", 1.0, 1, 0.5),
        ("stopTime NaN", 0.0, 1, f64::NAN),
    ] {
        run_case(
            rec,
            &s,
            Phase::Instantiated,
            format!("fmi2SetupExperiment {what}"),
            &[ERROR],
            strs(&["fmi2SetupExperiment"]),
            |a| {
                // SAFETY: valid instance.
                unsafe { (fmu.setup_experiment)(a.c, 0, 0.0, start, stop_defined, stop) }
            },
        );
    }
    run_case(
        rec,
        &s,
        Phase::Instantiated,
        "fmi2SetupExperiment tolerance NaN (a hint, ignored)".into(),
        &[OK],
        vec![],
        |a| {
            // SAFETY: valid instance.
            unsafe { (fmu.setup_experiment)(a.c, 1, f64::NAN, 0.0, 0, 0.0) }
        },
    );
    run_case(
        rec,
        &s,
        Phase::Instantiated,
        "fmi2SetupExperiment stopTime -inf ignored when not defined".into(),
        &[OK],
        vec![],
        |a| {
            // SAFETY: valid instance.
            unsafe { (fmu.setup_experiment)(a.c, 0, 0.0, 0.0, 0, f64::NEG_INFINITY) }
        },
    );

    // Status queries.
    for kind in [-1, 4, 99, i32::MIN, i32::MAX] {
        run_case(
            rec,
            &s,
            step,
            format!("fmi2GetRealStatus kind {kind}"),
            &[ERROR],
            strs(&["fmi2GetRealStatus", &format!("{kind}")]),
            |a| {
                let mut x = 0.0;
                // SAFETY: valid slot.
                unsafe { (fmu.get_real_status)(a.c, kind, &mut x) }
            },
        );
        run_case(
            rec,
            &s,
            step,
            format!("fmi2GetStatus kind {kind}"),
            &[ERROR],
            strs(&["fmi2GetStatus", &format!("{kind}")]),
            |a| {
                let mut x = 0;
                // SAFETY: valid slot.
                unsafe { (fmu.get_status)(a.c, kind, &mut x) }
            },
        );
        run_case(
            rec,
            &s,
            step,
            format!("fmi2GetBooleanStatus kind {kind}"),
            &[DISCARD],
            strs(&["fmi2GetBooleanStatus"]),
            |a| {
                let mut x = 0;
                // SAFETY: valid slot.
                unsafe { (fmu.get_boolean_status)(a.c, kind, &mut x) }
            },
        );
    }
    for (f, kind) in [("fmi2GetStatus", 0), ("fmi2GetRealStatus", 2), ("fmi2GetBooleanStatus", 3)] {
        run_case(rec, &s, step, format!("{f} value NULL"), &[ERROR], strs(&[f, "NULL"]), |a| {
            // SAFETY: under test: NULL slots.
            unsafe {
                match f {
                    "fmi2GetStatus" => (fmu.get_status)(a.c, kind, std::ptr::null_mut()),
                    "fmi2GetRealStatus" => (fmu.get_real_status)(a.c, kind, std::ptr::null_mut()),
                    _ => (fmu.get_boolean_status)(a.c, kind, std::ptr::null_mut()),
                }
            }
        });
    }
    for (f, kind) in [("fmi2GetIntegerStatus", 0), ("fmi2GetStringStatus", 0)] {
        run_case(rec, &s, step, format!("{f} value NULL (writes nothing)"), &[DISCARD], strs(&[f]), |a| {
            // SAFETY: under test: NULL slots (these write nothing).
            unsafe {
                match f {
                    "fmi2GetIntegerStatus" => (fmu.get_integer_status)(a.c, kind, std::ptr::null_mut()),
                    _ => (fmu.get_string_status)(a.c, kind, std::ptr::null_mut()),
                }
            }
        });
    }
    derivatives::run(fmu, rec, &s, step);
    // SAFETY: allocated above as a Box of that type; no FMU holds it.
    drop(unsafe { Box::from_raw(foreign as *mut [u64; 32]) });
    for &(_, st) in &s.states {
        s.a.free_state(st);
    }
}
