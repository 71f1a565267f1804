//! Every input and parameter set to NaN, +-inf, negative, zero, tiny, huge and its declared
//! bounds (strings: empty, overlong, non-UTF-8, format directives): a refused value gets
//! fmi2Error with a message naming the variable and leaves the old value; an accepted one is
//! then used (parameters: initialisation, which builds the wheel; inputs: a step) and gives
//! fmi2OK, fmi2Warning or fmi2Error with a message. Afterwards the instance steps again from
//! the reference state.

use std::ffi::{c_char, CString};

use model_description::{variables, Access, Causality, Value, VarType, Variable};

use crate::fmi::{status_name, Fmu, Instance, Status, ERROR, OK, WARNING};
use crate::sequence::{setup, usable, Phase, Setup};
use crate::{expect_status, Outcome, Recorder};

/// A value to try, as the C API takes it.
#[derive(Clone)]
enum Try {
    Real(f64),
    Integer(i32),
    Boolean(i32),
    String(Vec<u8>),
}

impl Try {
    fn describe(&self) -> String {
        match self {
            Try::Real(x) => format!("{x:e}"),
            Try::Integer(i) | Try::Boolean(i) => i.to_string(),
            Try::String(b) => format!("{:?}", crate::truncate(&String::from_utf8_lossy(b), 24)),
        }
    }
}

fn tries(v: &Variable) -> Vec<Try> {
    match v.var_type() {
        VarType::Real => {
            let mut t = vec![
                f64::NAN,
                -f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                -1.0,
                -1e-300,
                -0.0,
                0.0,
                5e-324,
                1e300,
                f64::MAX,
            ];
            if let Some(max) = v.max {
                t.extend([max, max * (1.0 + 1e-15) + f64::EPSILON]);
            }
            t.into_iter().map(Try::Real).collect()
        }
        VarType::Integer => {
            let mut t = vec![i32::MIN, -1, 0, 1, i32::MAX];
            if let Some(max) = v.max.filter(|&m| m < f64::from(i32::MAX)) {
                t.extend([max as i32, max as i32 + 1]);
            }
            t.into_iter().map(Try::Integer).collect()
        }
        VarType::Enumeration(_) => [i32::MIN, -1, 0, 3, 99, i32::MAX].into_iter().map(Try::Integer).collect(),
        VarType::Boolean => [0, 1, 2, -1, i32::MIN].into_iter().map(Try::Boolean).collect(),
        VarType::String => vec![
            Try::String(b"".to_vec()),
            Try::String(b"   ".to_vec()),
            Try::String(vec![b'A'; 1 << 20]),
            Try::String(b"\xff\xfe\xfd".to_vec()),
            Try::String(b"A46I8V\xff".to_vec()),
            Try::String(b"%s%n%x#r1#".to_vec()),
            Try::String(b"ZZZ".to_vec()),
            Try::String(b"A46I8B".to_vec()),
            Try::String(b"A99999999999999999999I8V".to_vec()),
            Try::String(b" a46i8v ".to_vec()),
        ],
    }
}

/// Sets `v` to `t` through the C API.
fn set(fmu: &Fmu, a: &Instance, v: &Variable, t: &Try) -> Status {
    let r = [v.value_reference];
    // SAFETY: one reference, one value of the function's type.
    unsafe {
        match t {
            Try::Real(x) => (fmu.set_real)(a.c, r.as_ptr(), 1, [*x].as_ptr()),
            Try::Integer(i) => (fmu.set_integer)(a.c, r.as_ptr(), 1, [*i].as_ptr()),
            Try::Boolean(b) => (fmu.set_boolean)(a.c, r.as_ptr(), 1, [*b].as_ptr()),
            Try::String(bytes) => {
                let s = CString::new(bytes.clone()).expect("no NUL in test strings");
                let p: [*const c_char; 1] = [s.as_ptr()];
                (fmu.set_string)(a.c, r.as_ptr(), 1, p.as_ptr())
            }
        }
    }
}

/// The value of `v` as the FMU reports it (in a phase where Get is legal).
fn get(fmu: &Fmu, a: &Instance, v: &Variable) -> Option<Value> {
    let r = [v.value_reference];
    // SAFETY: one reference, one slot of the function's type.
    unsafe {
        match v.var_type() {
            VarType::Real => {
                let mut x = [0.0];
                ((fmu.get_real)(a.c, r.as_ptr(), 1, x.as_mut_ptr()) == OK).then(|| Value::Real(x[0]))
            }
            VarType::Integer | VarType::Enumeration(_) => {
                let mut x = [0];
                ((fmu.get_integer)(a.c, r.as_ptr(), 1, x.as_mut_ptr()) == OK).then(|| Value::Integer(x[0]))
            }
            VarType::Boolean => {
                let mut x = [0];
                ((fmu.get_boolean)(a.c, r.as_ptr(), 1, x.as_mut_ptr()) == OK)
                    .then(|| Value::Boolean(x[0] != 0))
            }
            VarType::String => {
                let mut x: [*const c_char; 1] = [std::ptr::null()];
                ((fmu.get_string)(a.c, r.as_ptr(), 1, x.as_mut_ptr()) == OK && !x[0].is_null())
                    .then(|| Value::String(std::ffi::CStr::from_ptr(x[0]).to_string_lossy().into_owned()))
            }
        }
    }
}

fn same(a: &Option<Value>, b: &Option<Value>) -> bool {
    match (a, b) {
        (Some(Value::Real(x)), Some(Value::Real(y))) => x.to_bits() == y.to_bits(),
        _ => a == b,
    }
}

/// Parameters whose absurd values fail deep in the build, where the library's message names
/// the quantity that broke, not the FMU variable (docs/ROBUSTNESS.md, known gaps): none since
/// the build checks v_s (1e300 failed as "forces_n = NaN" before).
const KNOWN_UNNAMED: [&str; 0] = [];

fn parameter_case(fmu: &Fmu, s: &Setup, v: &Variable, t: &Try) -> Outcome {
    let a = &s.a;
    let state = |p: Phase| s.states.iter().find(|(q, _)| *q == p).expect("phase").1;
    let mut problems = Vec::new();
    // Before: the value in initialisation mode of the base configuration.
    assert_eq!(a.set_state(state(Phase::InitializationMode)), OK);
    let before = get(fmu, a, v);
    assert_eq!(a.set_state(state(Phase::Instantiated)), OK);
    a.log.clear();
    let got = set(fmu, a, v, t);
    let mut status = status_name(got);
    if got == OK {
        // Accepted: initialisation uses it (and builds the wheel unless the value changes
        // nothing).
        // SAFETY: valid instance.
        unsafe { assert_eq!((fmu.enter_initialization_mode)(a.c), OK) };
        a.log.clear();
        // SAFETY: valid instance.
        let exit = unsafe { (fmu.exit_initialization_mode)(a.c) };
        status = format!("set fmi2OK, init {}", status_name(exit));
        expect_status(&mut problems, exit, &[OK, WARNING, ERROR], &a.log, &["fmi2ExitInitializationMode"]);
        if exit == ERROR && !a.log.text().contains("FMU variable") {
            if KNOWN_UNNAMED.contains(&v.name.as_str()) {
                status.push_str(" (known gap: names no FMU variable)");
            } else {
                problems.push(format!("the initialisation error names no FMU variable: {}", a.log.text()));
            }
        }
    } else {
        expect_status(&mut problems, got, &[ERROR], &a.log, &[&v.name]);
        // SAFETY: valid instance.
        unsafe { assert_eq!((fmu.enter_initialization_mode)(a.c), OK) };
        let after = get(fmu, a, v);
        if !same(&before, &after) {
            problems.push(format!("refused, but the value changed from {before:?} to {after:?}"));
        }
    }
    if let Err(e) = usable(a, s.step_state, &s.reference) {
        problems.push(e);
    }
    Outcome::new(status, problems)
}

fn input_case(fmu: &Fmu, s: &Setup, v: &Variable, t: &Try) -> Outcome {
    let a = &s.a;
    let mut problems = Vec::new();
    assert_eq!(a.set_state(s.step_state), OK);
    let before = get(fmu, a, v);
    a.log.clear();
    let got = set(fmu, a, v, t);
    let mut status = status_name(got);
    if got == OK {
        a.log.clear();
        let step = a.do_step(a.time(), 1.0);
        status = format!("set fmi2OK, step {}", status_name(step));
        expect_status(&mut problems, step, &[OK, WARNING, ERROR], &a.log, &["fmi2DoStep"]);
    } else {
        expect_status(&mut problems, got, &[ERROR], &a.log, &[&v.name]);
        let after = get(fmu, a, v);
        if !same(&before, &after) {
            problems.push(format!("refused, but the value changed from {before:?} to {after:?}"));
        }
    }
    if let Err(e) = usable(a, s.step_state, &s.reference) {
        problems.push(e);
    }
    Outcome::new(status, problems)
}

pub fn run(fmu: &Fmu, rec: &mut Recorder) {
    let s = setup(fmu);
    let (shard, shards) = rec.shard;
    let settable: Vec<Variable> = variables()
        .into_iter()
        .filter(|v| v.causality() != Causality::Output && !matches!(v.access, Access::ConstantReal(_)))
        .collect();
    for (k, v) in settable.iter().enumerate() {
        if k % shards != shard {
            continue;
        }
        for t in tries(v) {
            let name = format!("{} = {}", v.name, t.describe());
            match v.causality() {
                Causality::Input => rec.case(format!("input {name}"), || input_case(fmu, &s, v, &t)),
                _ => rec.case(format!("parameter {name}"), || parameter_case(fmu, &s, v, &t)),
            }
        }
        if v.causality() == Causality::Parameter {
            // A parameter after initialisation: fixed.
            rec.case(format!("parameter {} set in phase StepComplete", v.name), || {
                let a = &s.a;
                assert_eq!(a.set_state(s.step_state), OK);
                let value = tries(v)
                    .into_iter()
                    .nth(if v.var_type() == VarType::Boolean { 1 } else { 4 })
                    .expect("a try");
                a.log.clear();
                let got = set(fmu, a, v, &value);
                let mut problems = Vec::new();
                expect_status(&mut problems, got, &[ERROR], &a.log, &[&v.name]);
                if let Err(e) = usable(a, s.step_state, &s.reference) {
                    problems.push(e);
                }
                Outcome::new(status_name(got), problems)
            });
        }
    }
    for &(_, st) in &s.states {
        s.a.free_state(st);
    }
}
