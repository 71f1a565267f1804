//! Every FMI function in every phase, against the calling-sequence table of FMI 2.0
//! Co-Simulation (section 4.2.4), not against the FMU's own masks: where the standard forbids a
//! call, fmi2Error and a message naming the function; where it allows it, the documented
//! result. Then every function on a NULL and on a freed instance, and double frees. After each
//! case the instance is restored to a step-complete state and must step again to the
//! reference outputs.

use std::ffi::{c_char, c_int, CString};

use crate::fmi::{
    status_name, vr, Component, Fmu, Instance, State, Status, DISCARD, ERROR, LOADS_M10, OK, WARNING,
};
use crate::{expect_status, Outcome, Recorder};

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Phase {
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
}

/// Every instance function of FMI 2.0 Co-Simulation (fmi2FreeInstance separately).
pub const FUNCTIONS: [&str; 30] = [
    "fmi2SetDebugLogging",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// Phases in which FMI 2.0 allows the call (I, N = initialization mode, S = step complete,
/// T = terminated, E = error), and the documented result there: statuses and a message
/// fragment for a non-OK status. The one deliberate difference from the standard: the
/// fmi2Get*Status functions also answer in the Error phase (diagnostics; docs/ROBUSTNESS.md).
fn rule(f: &str, p: Phase) -> Option<(&'static [Status], &'static str)> {
    use Phase::*;
    let all = [Instantiated, InitializationMode, StepComplete, Terminated, Error];
    let (phases, result): (&[Phase], (&'static [Status], &'static str)) = match f {
        "fmi2SetDebugLogging"
        | "fmi2Reset"
        | "fmi2GetFMUstate"
        | "fmi2SetFMUstate"
        | "fmi2FreeFMUstate"
        | "fmi2SerializedFMUstateSize"
        | "fmi2SerializeFMUstate"
        | "fmi2DeSerializeFMUstate" => (&all, (&[OK], "")),
        "fmi2SetupExperiment" | "fmi2EnterInitializationMode" => (&[Instantiated], (&[OK], "")),
        "fmi2ExitInitializationMode" => {
            (&[InitializationMode], (&[OK, WARNING], "fmi2ExitInitializationMode"))
        }
        "fmi2Terminate" => (&[StepComplete], (&[OK], "")),
        "fmi2GetReal" | "fmi2GetInteger" | "fmi2GetBoolean" | "fmi2GetString" => {
            (&[InitializationMode, StepComplete, Terminated, Error], (&[OK], ""))
        }
        "fmi2SetReal" => (&[Instantiated, InitializationMode, StepComplete], (&[OK], "")),
        // The variables these set are parameters: fixed after initialisation.
        "fmi2SetInteger" | "fmi2SetBoolean" | "fmi2SetString" => (
            &[Instantiated, InitializationMode, StepComplete],
            if p == StepComplete { (&[ERROR], "fixed parameter") } else { (&[OK], "") },
        ),
        "fmi2GetDirectionalDerivative" => {
            (&[InitializationMode, StepComplete, Terminated, Error], (&[OK], ""))
        }
        "fmi2SetRealInputDerivatives" => (&[Instantiated, InitializationMode, StepComplete], (&[OK], "")),
        "fmi2GetRealOutputDerivatives" => (&[StepComplete, Terminated, Error], (&[OK], "")),
        "fmi2DoStep" => (&[StepComplete], (&[OK, WARNING], "fmi2DoStep")),
        // Only while an asynchronous step runs, which never happens.
        "fmi2CancelStep" => (&[], (&[ERROR], "")),
        "fmi2GetStatus" | "fmi2GetStringStatus" => {
            (&[StepComplete, Terminated, Error], (&[DISCARD], "no asynchronous step"))
        }
        "fmi2GetIntegerStatus" => (&[StepComplete, Terminated, Error], (&[DISCARD], "no Integer value")),
        "fmi2GetRealStatus" | "fmi2GetBooleanStatus" => (&[StepComplete, Terminated, Error], (&[OK], "")),
        other => panic!("no rule for {other}"),
    };
    phases.contains(&p).then_some(result)
}

/// Valid arguments for each function.
pub struct Context {
    /// A state in phase StepComplete (for fmi2SetFMUstate, fmi2Serialize*).
    pub state: State,
    /// Its serialised bytes.
    pub bytes: Vec<u8>,
}

/// Calls `f` on `c` with valid arguments; states it creates are freed through `cleanup`.
pub fn call(fmu: &Fmu, c: Component, f: &str, ctx: &Context, cleanup: &Instance) -> Status {
    let one = |name: &str| [vr(name)];
    let wheel = CString::new("A46I8V").expect("no NUL");
    let mut fresh: State = std::ptr::null_mut();
    let mut real = [0.0f64];
    let mut int = [0 as c_int];
    let mut string: [*const c_char; 1] = [std::ptr::null()];
    let mut size = 0usize;
    let mut buffer = vec![0u8; ctx.bytes.len() + 16];
    // SAFETY: valid arguments for each function (c may deliberately be NULL, freed or in any
    // phase: the FMU must refuse without touching it).
    let status = unsafe {
        match f {
            // Switches on what is on already: logging must stay as it was for the next case.
            "fmi2SetDebugLogging" => {
                let category = CString::new("logStatusError").expect("no NUL");
                (fmu.set_debug_logging)(c, 1, 1, [category.as_ptr()].as_ptr())
            }
            "fmi2SetupExperiment" => (fmu.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0),
            "fmi2EnterInitializationMode" => (fmu.enter_initialization_mode)(c),
            "fmi2ExitInitializationMode" => (fmu.exit_initialization_mode)(c),
            "fmi2Terminate" => (fmu.terminate)(c),
            "fmi2Reset" => (fmu.reset)(c),
            "fmi2GetReal" => (fmu.get_real)(c, one("lc").as_ptr(), 1, real.as_mut_ptr()),
            "fmi2GetInteger" => (fmu.get_integer)(c, one("Nc").as_ptr(), 1, int.as_mut_ptr()),
            "fmi2GetBoolean" => (fmu.get_boolean)(c, one("converged").as_ptr(), 1, int.as_mut_ptr()),
            "fmi2GetString" => (fmu.get_string)(c, one("wheel").as_ptr(), 1, string.as_mut_ptr()),
            "fmi2SetReal" => (fmu.set_real)(c, one("Fn").as_ptr(), 1, [LOADS_M10[0]].as_ptr()),
            "fmi2SetInteger" => (fmu.set_integer)(c, one("nWheels").as_ptr(), 1, [1].as_ptr()),
            "fmi2SetBoolean" => (fmu.set_boolean)(c, one("helixShift").as_ptr(), 1, [1].as_ptr()),
            "fmi2SetString" => (fmu.set_string)(c, one("wheel").as_ptr(), 1, [wheel.as_ptr()].as_ptr()),
            "fmi2GetFMUstate" => (fmu.get_fmu_state)(c, &mut fresh),
            "fmi2SetFMUstate" => (fmu.set_fmu_state)(c, ctx.state),
            "fmi2FreeFMUstate" => {
                fresh = cleanup.get_state();
                let s = (fmu.free_fmu_state)(c, &mut fresh);
                if s == OK && !fresh.is_null() {
                    return ERROR + 100; // freed but the slot was not cleared: reported below
                }
                s
            }
            "fmi2SerializedFMUstateSize" => (fmu.serialized_size)(c, ctx.state, &mut size),
            "fmi2SerializeFMUstate" => {
                (fmu.serialize)(c, ctx.state, buffer.as_mut_ptr().cast(), buffer.len())
            }
            "fmi2DeSerializeFMUstate" => {
                (fmu.deserialize)(c, ctx.bytes.as_ptr().cast(), ctx.bytes.len(), &mut fresh)
            }
            "fmi2GetDirectionalDerivative" => {
                let (u, k) = (one("lc"), one("Fn"));
                (fmu.get_directional_derivative)(
                    c,
                    u.as_ptr(),
                    1,
                    k.as_ptr(),
                    1,
                    [1.0].as_ptr(),
                    real.as_mut_ptr(),
                )
            }
            "fmi2SetRealInputDerivatives" => {
                (fmu.set_real_input_derivatives)(c, one("Fn").as_ptr(), 1, [1].as_ptr(), [1.0].as_ptr())
            }
            "fmi2GetRealOutputDerivatives" => {
                (fmu.get_real_output_derivatives)(c, one("lc").as_ptr(), 1, [1].as_ptr(), real.as_mut_ptr())
            }
            "fmi2DoStep" => {
                let mut t = 0.0;
                (fmu.get_real_status)(c, 2, &mut t);
                (fmu.do_step)(c, t, 1.0, 0)
            }
            "fmi2CancelStep" => (fmu.cancel_step)(c),
            "fmi2GetStatus" => {
                let mut s = 0;
                (fmu.get_status)(c, 0, &mut s)
            }
            "fmi2GetRealStatus" => (fmu.get_real_status)(c, 2, real.as_mut_ptr()),
            "fmi2GetIntegerStatus" => (fmu.get_integer_status)(c, 0, int.as_mut_ptr()),
            "fmi2GetBooleanStatus" => (fmu.get_boolean_status)(c, 3, int.as_mut_ptr()),
            "fmi2GetStringStatus" => (fmu.get_string_status)(c, 1, string.as_mut_ptr()),
            other => panic!("no call for {other}"),
        }
    };
    if !fresh.is_null() {
        cleanup.free_state(fresh);
    }
    status
}

/// The instance steps from the reference state again to the reference outputs.
pub fn usable(a: &Instance, reference_state: State, reference: &[u64]) -> Result<(), String> {
    let s = a.set_state(reference_state);
    if s != OK {
        return Err(format!("fmi2SetFMUstate of the reference state: {}: {}", status_name(s), a.log.text()));
    }
    let s = a.do_step(a.time(), 1.0);
    if s != OK {
        return Err(format!("fmi2DoStep after restore: {}: {}", status_name(s), a.log.text()));
    }
    match a.outputs() {
        Ok(o) if o == reference => Ok(()),
        Ok(_) => Err("outputs after restore and step differ from the reference".into()),
        Err(e) => Err(e),
    }
}

/// An instance initialised in the base configuration, its states in every phase, its
/// reference outputs. The Error phase is reached the only way a host can: a state whose
/// phase says Error (a panic is the FMU's own way).
pub struct Setup<'a> {
    pub a: Instance<'a>,
    pub states: Vec<(Phase, State)>,
    pub step_state: State,
    pub bytes: Vec<u8>,
    pub reference: Vec<u64>,
}

pub fn setup(fmu: &Fmu) -> Setup<'_> {
    let a = Instance::new(fmu, "sequence");
    // SAFETY: valid instance.
    unsafe { assert_eq!((fmu.setup_experiment)(a.c, 0, 0.0, 0.0, 0, 0.0), OK) };
    a.set_base(1);
    let instantiated = a.get_state();
    // SAFETY: valid instance.
    assert_eq!(unsafe { (fmu.enter_initialization_mode)(a.c) }, OK);
    let init = a.get_state();
    // SAFETY: valid instance.
    let s = unsafe { (fmu.exit_initialization_mode)(a.c) };
    assert!(s == OK || s == WARNING, "{}", a.log.text());
    assert_eq!(a.do_step(0.0, 1.0), OK, "{}", a.log.text());
    let step = a.get_state();
    let reference = a.outputs().expect("outputs");
    let bytes = a.serialize(step);
    // SAFETY: valid instance.
    assert_eq!(unsafe { (fmu.terminate)(a.c) }, OK);
    let terminated = a.get_state();
    let error_bytes = crate::states::with_payload(&bytes, |p| {
        p["phase"] = serde_json::json!("Error");
    });
    let (s, error) = a.deserialize(&error_bytes);
    assert_eq!(s, OK, "{}", a.log.text());
    let states = vec![
        (Phase::Instantiated, instantiated),
        (Phase::InitializationMode, init),
        (Phase::StepComplete, step),
        (Phase::Terminated, terminated),
        (Phase::Error, error),
    ];
    assert_eq!(a.set_state(step), OK);
    Setup { a, states, step_state: step, bytes, reference }
}

pub fn run(fmu: &Fmu, rec: &mut Recorder) {
    // SAFETY (both): strings owned by the library.
    rec.case("fmi2GetTypesPlatform", || {
        let p = unsafe { std::ffi::CStr::from_ptr((fmu.get_types_platform)()) };
        Outcome::new(
            p.to_string_lossy(),
            if p.to_bytes() == b"default" { vec![] } else { vec!["not \"default\"".into()] },
        )
    });
    rec.case("fmi2GetVersion", || {
        let p = unsafe { std::ffi::CStr::from_ptr((fmu.get_version)()) };
        Outcome::new(
            p.to_string_lossy(),
            if p.to_bytes() == b"2.0" { vec![] } else { vec!["not \"2.0\"".into()] },
        )
    });

    let s = setup(fmu);
    let ctx = Context { state: s.step_state, bytes: s.bytes.clone() };
    let a = &s.a;

    for &(phase, state) in &s.states {
        for f in FUNCTIONS {
            rec.case(format!("{f} in phase {phase:?}"), || {
                let mut problems = Vec::new();
                assert_eq!(a.set_state(state), OK, "{}", a.log.text());
                a.log.clear();
                let got = call(fmu, a.c, f, &ctx, a);
                if got == ERROR + 100 {
                    return Outcome::new(
                        "fmi2OK",
                        vec!["fmi2FreeFMUstate did not set *FMUstate to NULL".into()],
                    );
                }
                match rule(f, phase) {
                    Some((statuses, fragment)) => {
                        let fragments: Vec<&str> = if fragment.is_empty() { vec![] } else { vec![fragment] };
                        expect_status(&mut problems, got, statuses, &a.log, &fragments);
                    }
                    None => expect_status(&mut problems, got, &[ERROR], &a.log, &[f, "must not be called"]),
                }
                if let Err(e) = usable(a, s.step_state, &s.reference) {
                    problems.push(e);
                }
                Outcome::new(status_name(got), problems)
            });
        }
        rec.case(format!("fmi2FreeInstance in phase {phase:?}"), || {
            let mut b = Instance::new(fmu, "freed");
            assert_eq!(b.set_state(state), OK);
            b.free();
            let mut problems = Vec::new();
            if let Err(e) = usable(a, s.step_state, &s.reference) {
                problems.push(format!("another instance: {e}"));
            }
            Outcome::new("void", problems)
        });
    }

    // "Terminate after an error": a value error keeps the instance in its phase (documented
    // difference), so fmi2Terminate is legal after it; in the Error phase it is refused above.
    rec.case("fmi2Terminate after fmi2DoStep returned fmi2Error", || {
        let mut problems = Vec::new();
        assert_eq!(a.set_state(s.step_state), OK);
        // Within the declared range (0 <= a), but a load the model cannot balance: a = 0 under
        // the normal force leaves a_e = a - F_n'/k_m <= 0 (Eq. 24).
        assert_eq!(a.set_real("a", 0.0), OK, "{}", a.log.text());
        a.log.clear();
        let got = a.do_step(a.time(), 1.0);
        expect_status(&mut problems, got, &[ERROR], &a.log, &["fmi2DoStep", "(FMU variable a)"]);
        a.log.clear();
        // SAFETY: valid instance.
        let t = unsafe { (fmu.terminate)(a.c) };
        expect_status(&mut problems, t, &[OK], &a.log, &[]);
        if let Err(e) = usable(a, s.step_state, &s.reference) {
            problems.push(e);
        }
        Outcome::new(status_name(t), problems)
    });

    // NULL instance: nothing to log through (the logger belongs to an instance).
    for f in FUNCTIONS {
        rec.case(format!("{f} with a NULL instance"), || {
            let got = call(fmu, std::ptr::null_mut(), f, &ctx, a);
            let problems = if got == ERROR { vec![] } else { vec![format!("got {}", status_name(got))] };
            Outcome::new(status_name(got), problems)
        });
    }
    rec.case("fmi2FreeInstance(NULL)", || {
        // SAFETY: NULL is ignored by the standard.
        unsafe { (fmu.free_instance)(std::ptr::null_mut()) };
        Outcome::new("void", vec![])
    });

    // Freed instance: the FMU clears the instance's tag before it frees it, so a stale
    // pointer is refused as long as the allocator has not handed the block to a new instance
    // (a read of freed memory by the letter: the host's error; docs/ROBUSTNESS.md).
    let mut stale = Instance::new(fmu, "stale");
    let stale_c = stale.c;
    stale.free();
    for f in FUNCTIONS {
        rec.case(format!("{f} on a freed instance"), || {
            let got = call(fmu, stale_c, f, &ctx, a);
            let mut problems = if got == ERROR { vec![] } else { vec![format!("got {}", status_name(got))] };
            if let Err(e) = usable(a, s.step_state, &s.reference) {
                problems.push(e);
            }
            Outcome::new(status_name(got), problems)
        });
    }
    rec.case("fmi2FreeInstance twice (double free)", || {
        let b = Instance::new(fmu, "double");
        let c = b.c;
        // SAFETY: the first free is legal; the second is the misuse under test.
        unsafe {
            (fmu.free_instance)(c);
            (fmu.free_instance)(c);
        }
        std::mem::forget(b);
        let mut problems = Vec::new();
        if let Err(e) = usable(a, s.step_state, &s.reference) {
            problems.push(e);
        }
        Outcome::new("void", problems)
    });
    rec.case("fmi2FreeFMUstate twice through the same slot", || {
        let mut st = a.get_state();
        // SAFETY: valid instance; the slot is set to NULL by the first call.
        let (s1, s2) = unsafe { ((fmu.free_fmu_state)(a.c, &mut st), (fmu.free_fmu_state)(a.c, &mut st)) };
        let mut problems = Vec::new();
        if (s1, s2) != (OK, OK) || !st.is_null() {
            problems.push(format!("{} then {}, slot {:?}", status_name(s1), status_name(s2), st));
        }
        Outcome::new(status_name(s2), problems)
    });
    rec.case("fmi2FreeFMUstate twice through a copy of the pointer", || {
        let mut st = a.get_state();
        let mut copy = st;
        a.log.clear();
        // SAFETY: the second call passes a freed state: the misuse under test.
        let (s1, s2) = unsafe { ((fmu.free_fmu_state)(a.c, &mut st), (fmu.free_fmu_state)(a.c, &mut copy)) };
        let mut problems = Vec::new();
        if s1 != OK {
            problems.push(format!("first free: {}", status_name(s1)));
        }
        expect_status(&mut problems, s2, &[ERROR], &a.log, &["fmi2FreeFMUstate", "not a state"]);
        if let Err(e) = usable(a, s.step_state, &s.reference) {
            problems.push(e);
        }
        Outcome::new(status_name(s2), problems)
    });
    rec.case("fmi2SetFMUstate with a freed state", || {
        let mut st = a.get_state();
        let copy = st;
        a.free_state(st);
        st = copy;
        a.log.clear();
        let got = a.set_state(st);
        let mut problems = Vec::new();
        expect_status(&mut problems, got, &[ERROR], &a.log, &["fmi2SetFMUstate", "not a state"]);
        if let Err(e) = usable(a, s.step_state, &s.reference) {
            problems.push(e);
        }
        Outcome::new(status_name(got), problems)
    });
    for &(_, st) in &s.states {
        a.free_state(st);
    }
}
