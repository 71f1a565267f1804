//! The C ABI: every FMI 2.0 common and Co-Simulation function, and nothing else.
//!
//! Each entry checks its pointers, checks the phase of the instance against the table in
//! [`crate::phase`], and runs inside `catch_unwind`, so that no panic crosses the boundary (a
//! panic puts the instance into the Error phase and is reported as fmi2Error).

#![allow(non_camel_case_types, non_snake_case, clippy::missing_safety_doc)]

use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use model_description::Value;

use crate::instance::{category, status, Host, Instance, Logger, INSTANCE_TAG};
use crate::phase::Call;
use crate::state::{Snapshot, SnapshotData, SNAPSHOT_TAG};
use crate::uri::resource_directory;

/// fmi2Component.
pub type fmi2Component = *mut c_void;
/// fmi2ComponentEnvironment.
pub type fmi2ComponentEnvironment = *mut c_void;
/// fmi2FMUstate.
pub type fmi2FMUstate = *mut c_void;
/// fmi2ValueReference.
pub type fmi2ValueReference = c_uint;
/// fmi2Real.
pub type fmi2Real = f64;
/// fmi2Integer.
pub type fmi2Integer = c_int;
/// fmi2Boolean.
pub type fmi2Boolean = c_int;
/// fmi2String.
pub type fmi2String = *const c_char;
/// fmi2Byte.
pub type fmi2Byte = c_char;
/// fmi2Status.
pub type fmi2Status = c_int;
/// fmi2Type.
pub type fmi2Type = c_int;
/// fmi2StatusKind.
pub type fmi2StatusKind = c_int;

const FMI2_CO_SIMULATION: fmi2Type = 1;
const FMI2_DO_STEP_STATUS: fmi2StatusKind = 0;
const FMI2_PENDING_STATUS: fmi2StatusKind = 1;
const FMI2_LAST_SUCCESSFUL_TIME: fmi2StatusKind = 2;
const FMI2_TERMINATED: fmi2StatusKind = 3;

/// fmi2CallbackFunctions.
#[repr(C)]
pub struct fmi2CallbackFunctions {
    /// logger.
    pub logger: Option<Logger>,
    /// allocateMemory (unused: canNotUseMemoryManagementFunctions).
    pub allocateMemory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// freeMemory (unused).
    pub freeMemory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// stepFinished (unused: no asynchronous steps).
    pub stepFinished: Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>,
    /// componentEnvironment.
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// The live instance behind `c`, if `c` is one.
///
/// SAFETY: `c` is NULL or a pointer returned by fmi2Instantiate and not yet freed (FMI rule).
unsafe fn instance<'a>(c: fmi2Component) -> Option<&'a mut Instance> {
    let p = c as *mut Instance;
    if p.is_null() {
        return None;
    }
    let i = unsafe { &mut *p };
    (i.tag == INSTANCE_TAG).then_some(i)
}

/// The message a panic was raised with.
fn panic_message(panic: &(dyn std::any::Any + Send)) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown".into())
}

/// Runs `body` on the instance after the pointer and phase checks, catching panics.
fn guarded(c: fmi2Component, call: Call, body: impl FnOnce(&mut Instance) -> fmi2Status) -> fmi2Status {
    let function = call.name();
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: see `instance`.
        let Some(i) = (unsafe { instance(c) }) else { return status::ERROR };
        if !i.allowed(call) {
            return status::ERROR;
        }
        body(i)
    }));
    result.unwrap_or_else(|panic| {
        let what = panic_message(&*panic);
        // SAFETY: see `instance`; the borrow of the panicked closure has ended.
        if let Some(i) = unsafe { instance(c) } {
            i.after_panic(function, &what);
        }
        status::ERROR
    })
}

/// Why an array argument cannot be read.
#[derive(Debug, Clone, Copy)]
enum BadArray {
    /// NULL with a count > 0.
    Null,
    /// More elements than fit in memory: a negative size converted to size_t.
    TooLarge,
}

/// What is wrong with array `pointers` of `count` = `n` elements of `function`, in words.
fn bad_array(function: &str, pointers: &str, count: &str, n: usize, why: BadArray) -> String {
    match why {
        BadArray::Null => format!("{function}: {pointers} is NULL with {count} = {n} > 0"),
        BadArray::TooLarge => format!(
            "{function}: {count} = {n} is larger than any array (allowed: {count} times the element size <= {}; a negative size?)",
            isize::MAX
        ),
    }
}

/// Checks `n` elements at `p`: NULL is allowed for n = 0 only, and no array holds more than
/// isize::MAX bytes (so a negative size is refused before anything is read).
fn check_array<T>(p: *const T, n: usize) -> Result<(), BadArray> {
    if n > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        Err(BadArray::TooLarge)
    } else if n > 0 && p.is_null() {
        Err(BadArray::Null)
    } else {
        Ok(())
    }
}

/// The `n` elements at `p` (an empty slice for n = 0).
///
/// SAFETY: `p` points to `n` valid elements (FMI rule) or is NULL.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Result<&'a [T], BadArray> {
    check_array(p, n)?;
    Ok(if n == 0 { &[] } else { unsafe { std::slice::from_raw_parts(p, n) } })
}

/// SAFETY: as `slice`, writable.
unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Result<&'a mut [T], BadArray> {
    check_array(p, n)?;
    Ok(if n == 0 { &mut [] } else { unsafe { std::slice::from_raw_parts_mut(p, n) } })
}

/// The string at `p` (lossy UTF-8), None for NULL.
///
/// SAFETY: `p` is NULL or a NUL-terminated string (FMI rule).
unsafe fn string(p: *const c_char) -> Option<String> {
    (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
}

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    guarded(c, Call::SetDebugLogging, |i| {
        let list = match unsafe { slice(categories, nCategories) } {
            Ok(list) => list,
            Err(why) => {
                let name = "fmi2SetDebugLogging";
                return i.fail(&bad_array(name, "categories", "nCategories", nCategories, why));
            }
        };
        let mut names = Vec::new();
        for &p in list {
            match unsafe { string(p) } {
                Some(s) => names.push(s),
                None => return i.fail("fmi2SetDebugLogging: a category name is NULL"),
            }
        }
        i.set_debug_logging(loggingOn != 0, &names)
    })
}

/// Logs through the host before an instance exists.
fn log_without_instance(host: &Host, name: &str, message: &str) {
    let name = CString::new(name.replace('\0', " ")).unwrap_or_default();
    host.log(&name, status::ERROR, category::ERROR, message);
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    // SAFETY: non-NULL, points to the host's callback struct; copied here.
    let f = unsafe { &*functions };
    let host = Host { logger: f.logger, environment: f.componentEnvironment };
    // SAFETY: NULL or a NUL-terminated string of the host's.
    let name = unsafe { string(instanceName) }.unwrap_or_default();
    let result = catch_unwind(AssertUnwindSafe(|| {
        if name.is_empty() {
            log_without_instance(
                &host,
                "",
                "fmi2Instantiate: instanceName is NULL or empty (allowed: a non-empty string)",
            );
            return std::ptr::null_mut();
        }
        if fmuType != FMI2_CO_SIMULATION {
            log_without_instance(&host, &name, &format!(
                "fmi2Instantiate: fmuType = {fmuType} (allowed: {FMI2_CO_SIMULATION}, fmi2CoSimulation; this FMU has no Model Exchange interface)"
            ));
            return std::ptr::null_mut();
        }
        let expected = match model_description::guid() {
            Ok(g) => g,
            Err(e) => {
                log_without_instance(&host, &name, &format!("fmi2Instantiate: cannot derive the GUID: {e}"));
                return std::ptr::null_mut();
            }
        };
        let given = unsafe { string(fmuGUID) };
        if given.as_deref() != Some(expected.as_str()) {
            log_without_instance(&host, &name, &format!(
                "fmi2Instantiate: fmuGUID = {:?} does not match the GUID of this binary (allowed: {expected})",
                given.unwrap_or_else(|| "NULL".into())
            ));
            return std::ptr::null_mut();
        }
        let resources = match unsafe { string(fmuResourceLocation) } {
            None => None,
            Some(s) if s.is_empty() => None,
            Some(uri) => match resource_directory(&uri) {
                Ok(dir) => Some(dir),
                Err(e) => {
                    log_without_instance(&host, &name, &format!("fmi2Instantiate: {e}"));
                    return std::ptr::null_mut();
                }
            },
        };
        let Ok(cname) = CString::new(name.clone()) else {
            // `string` stops at the first NUL, so `name` has none.
            return std::ptr::null_mut();
        };
        let instance = Instance::new(cname, host, loggingOn != 0, resources, expected);
        if instance.resources.is_none() {
            instance.report(
                status::WARNING,
                "fmi2Instantiate: no fmuResourceLocation given: the model has no resources",
            );
        }
        instance.log(status::OK, category::EVENTS, &format!("instantiated {name}"));
        Box::into_raw(Box::new(instance)) as fmi2Component
    }));
    result.unwrap_or_else(|panic| {
        log_without_instance(
            &host,
            &name,
            &format!(
                "fmi2Instantiate: internal error (panic: {}); no instance was made",
                panic_message(&*panic)
            ),
        );
        std::ptr::null_mut()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: see `instance`.
        if let Some(i) = unsafe { instance(c) } {
            i.log(status::OK, category::EVENTS, "freed");
            i.tag = 0;
            // SAFETY: created by Box::into_raw in fmi2Instantiate, freed once (tag cleared).
            drop(unsafe { Box::from_raw(c as *mut Instance) });
        }
    }));
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _toleranceDefined: fmi2Boolean,
    _tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    let stop = (stopTimeDefined != 0).then_some(stopTime);
    guarded(c, Call::SetupExperiment, |i| i.setup_experiment(startTime, stop))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    guarded(c, Call::EnterInitializationMode, |i| i.enter_initialization_mode())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    guarded(c, Call::ExitInitializationMode, |i| i.exit_initialization_mode())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    guarded(c, Call::Terminate, |i| i.terminate())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    guarded(c, Call::Reset, |i| i.reset())
}

macro_rules! getter {
    ($name:ident, $call:expr, $ty:ty, $wanted:literal, $convert:expr) => {
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut $ty,
        ) -> fmi2Status {
            guarded(c, $call, |i| {
                let (vrs, out) = match (unsafe { slice(vr, nvr) }, unsafe { slice_mut(value, nvr) }) {
                    (Ok(vrs), Ok(out)) => (vrs, out),
                    (Err(why), _) | (_, Err(why)) => {
                        return i.fail(&bad_array(stringify!($name), "vr or value", "nvr", nvr, why))
                    }
                };
                // Not sized by nvr: a huge nvr must not make an allocation fail (an abort).
                let mut values = Vec::new();
                let s = i.get_values(stringify!($name), $wanted, vrs, |_, v| values.push(v));
                let convert: fn(&mut Instance, Value) -> $ty = $convert;
                for (slot, v) in out.iter_mut().zip(values) {
                    *slot = convert(i, v);
                }
                s
            })
        }
    };
}

getter!(fmi2GetReal, Call::GetReal, fmi2Real, "Real", |_, v| match v {
    Value::Real(x) => x,
    _ => f64::NAN,
});
getter!(fmi2GetInteger, Call::GetInteger, fmi2Integer, "Integer", |_, v| match v {
    Value::Integer(x) => x,
    _ => 0,
});
getter!(fmi2GetBoolean, Call::GetBoolean, fmi2Boolean, "Boolean", |_, v| match v {
    Value::Boolean(b) => c_int::from(b),
    _ => 0,
});
getter!(fmi2GetString, Call::GetString, fmi2String, "String", |i, v| match v {
    Value::String(s) => i.keep_string(s),
    _ => std::ptr::null(),
});

macro_rules! setter {
    ($name:ident, $call:expr, $ty:ty, $convert:expr) => {
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const $ty,
        ) -> fmi2Status {
            guarded(c, $call, |i| {
                let (vrs, values) = match (unsafe { slice(vr, nvr) }, unsafe { slice(value, nvr) }) {
                    (Ok(vrs), Ok(values)) => (vrs, values),
                    (Err(why), _) | (_, Err(why)) => {
                        return i.fail(&bad_array(stringify!($name), "vr or value", "nvr", nvr, why))
                    }
                };
                let convert: fn(&$ty) -> Option<Value> = $convert;
                // Not sized by nvr (see the getters).
                let mut pairs = Vec::new();
                for (&r, v) in vrs.iter().zip(values) {
                    match convert(v) {
                        Some(v) => pairs.push((r, v)),
                        None => return i.fail(concat!(stringify!($name), ": a value is NULL")),
                    }
                }
                i.set_values(stringify!($name), pairs)
            })
        }
    };
}

setter!(fmi2SetReal, Call::SetReal, fmi2Real, |x| Some(Value::Real(*x)));
setter!(fmi2SetInteger, Call::SetInteger, fmi2Integer, |x| Some(Value::Integer(*x)));
setter!(fmi2SetBoolean, Call::SetBoolean, fmi2Boolean, |x| Some(Value::Boolean(*x != 0)));
// SAFETY (in the closure): each value is NULL or a NUL-terminated string (FMI rule).
setter!(fmi2SetString, Call::SetString, fmi2String, |p| unsafe { string(*p) }.map(Value::String));

/// The live snapshot behind `s`, if it is one.
///
/// SAFETY: `s` is NULL or a state returned by this FMU and not yet freed (FMI rule).
unsafe fn snapshot<'a>(s: fmi2FMUstate) -> Option<&'a mut Snapshot> {
    let p = s as *mut Snapshot;
    if p.is_null() {
        return None;
    }
    let snap = unsafe { &mut *p };
    (snap.tag == SNAPSHOT_TAG).then_some(snap)
}

/// Stores `new` at `*state`, reusing the allocation a non-NULL `*state` points to.
///
/// SAFETY: `state` is a valid pointer; `*state` is NULL or a live snapshot of this FMU.
unsafe fn store(state: *mut fmi2FMUstate, new: Snapshot) -> bool {
    let current = unsafe { *state };
    if current.is_null() {
        unsafe { *state = Box::into_raw(Box::new(new)) as fmi2FMUstate };
        return true;
    }
    match unsafe { snapshot(current) } {
        Some(old) => {
            *old = new;
            true
        }
        None => false,
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    guarded(c, Call::GetFMUstate, |i| {
        if FMUstate.is_null() {
            return i.fail("fmi2GetFMUstate: FMUstate is NULL");
        }
        if unsafe { store(FMUstate, i.snapshot()) } {
            status::OK
        } else {
            i.fail("fmi2GetFMUstate: *FMUstate is neither NULL nor a state of this FMU")
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    guarded(c, Call::SetFMUstate, |i| match unsafe { snapshot(FMUstate) } {
        Some(s) => {
            if s.data.guid != i.guid() {
                return i.fail(&format!(
                    "fmi2SetFMUstate: the state belongs to an FMU with guid {}",
                    s.data.guid
                ));
            }
            i.restore(s);
            status::OK
        }
        None => i.fail("fmi2SetFMUstate: FMUstate is NULL or not a state of this FMU"),
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    guarded(c, Call::FreeFMUstate, |i| {
        if FMUstate.is_null() {
            return i.fail("fmi2FreeFMUstate: FMUstate is NULL");
        }
        let p = unsafe { *FMUstate };
        if p.is_null() {
            return status::OK;
        }
        match unsafe { snapshot(p) } {
            Some(s) => {
                s.tag = 0;
                // SAFETY: created by Box::into_raw in `store`; the tag is cleared first, so a
                // second free of the same pointer is refused above.
                drop(unsafe { Box::from_raw(p as *mut Snapshot) });
                unsafe { *FMUstate = std::ptr::null_mut() };
                status::OK
            }
            None => i.fail("fmi2FreeFMUstate: *FMUstate is not a state of this FMU"),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    guarded(c, Call::SerializedFMUstateSize, |i| {
        let Some(s) = (unsafe { snapshot(FMUstate) }) else {
            return i.fail("fmi2SerializedFMUstateSize: FMUstate is NULL or not a state of this FMU");
        };
        if size.is_null() {
            return i.fail("fmi2SerializedFMUstateSize: size is NULL");
        }
        match s.data.serialize() {
            Ok(bytes) => {
                unsafe { *size = bytes.len() };
                status::OK
            }
            Err(e) => i.fail(&format!("fmi2SerializedFMUstateSize: {e}")),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    guarded(c, Call::SerializeFMUstate, |i| {
        let Some(s) = (unsafe { snapshot(FMUstate) }) else {
            return i.fail("fmi2SerializeFMUstate: FMUstate is NULL or not a state of this FMU");
        };
        let bytes = match s.data.serialize() {
            Ok(b) => b,
            Err(e) => return i.fail(&format!("fmi2SerializeFMUstate: {e}")),
        };
        if size < bytes.len() || serializedState.is_null() {
            return i.fail(&format!(
                "fmi2SerializeFMUstate: size = {size} (allowed: >= {}, from fmi2SerializedFMUstateSize, with a non-NULL buffer)",
                bytes.len()
            ));
        }
        // SAFETY: the host provides `size` >= bytes.len() writable bytes.
        unsafe { std::ptr::copy_nonoverlapping(bytes.as_ptr(), serializedState as *mut u8, bytes.len()) };
        status::OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    guarded(c, Call::DeSerializeFMUstate, |i| {
        let bytes = match unsafe { slice(serializedState as *const u8, size) } {
            Ok(bytes) => bytes,
            Err(why) => {
                let name = "fmi2DeSerializeFMUstate";
                return i.fail(&bad_array(name, "serializedState", "size", size, why));
            }
        };
        if FMUstate.is_null() {
            return i.fail("fmi2DeSerializeFMUstate: FMUstate is NULL");
        }
        match SnapshotData::deserialize(bytes, i.guid()) {
            Ok(data) => {
                let snap = Snapshot { tag: SNAPSHOT_TAG, data, model: None };
                if unsafe { store(FMUstate, snap) } {
                    status::OK
                } else {
                    i.fail("fmi2DeSerializeFMUstate: *FMUstate is neither NULL nor a state of this FMU")
                }
            }
            Err(e) => i.fail(&format!("fmi2DeSerializeFMUstate: {e}")),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    guarded(c, Call::GetDirectionalDerivative, |i| {
        const F: &str = "fmi2GetDirectionalDerivative";
        let unknowns = match unsafe { slice(vUnknown_ref, nUnknown) } {
            Ok(v) => v,
            Err(why) => return i.fail(&bad_array(F, "vUnknown_ref", "nUnknown", nUnknown, why)),
        };
        let (knowns, seed) = match (unsafe { slice(vKnown_ref, nKnown) }, unsafe { slice(dvKnown, nKnown) }) {
            (Ok(k), Ok(d)) => (k, d),
            (Err(why), _) | (_, Err(why)) => {
                return i.fail(&bad_array(F, "vKnown_ref or dvKnown", "nKnown", nKnown, why))
            }
        };
        let out = match unsafe { slice_mut(dvUnknown, nUnknown) } {
            Ok(o) => o,
            Err(why) => return i.fail(&bad_array(F, "dvUnknown", "nUnknown", nUnknown, why)),
        };
        i.directional_derivative(unknowns, knowns, seed, out)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    guarded(c, Call::SetRealInputDerivatives, |i| {
        const F: &str = "fmi2SetRealInputDerivatives";
        match (unsafe { slice(vr, nvr) }, unsafe { slice(order, nvr) }, unsafe { slice(value, nvr) }) {
            (Ok(vrs), Ok(orders), Ok(values)) => i.set_input_derivatives(vrs, orders, values),
            (Err(why), _, _) | (_, Err(why), _) | (_, _, Err(why)) => {
                i.fail(&bad_array(F, "vr, order or value", "nvr", nvr, why))
            }
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    guarded(c, Call::GetRealOutputDerivatives, |i| {
        const F: &str = "fmi2GetRealOutputDerivatives";
        let (vrs, orders) = match (unsafe { slice(vr, nvr) }, unsafe { slice(order, nvr) }) {
            (Ok(v), Ok(o)) => (v, o),
            (Err(why), _) | (_, Err(why)) => return i.fail(&bad_array(F, "vr or order", "nvr", nvr, why)),
        };
        match unsafe { slice_mut(value, nvr) } {
            Ok(out) => i.get_output_derivatives(vrs, orders, out),
            Err(why) => i.fail(&bad_array(F, "value", "nvr", nvr, why)),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    guarded(c, Call::DoStep, |i| i.do_step(currentCommunicationPoint, communicationStepSize))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    // Steps never run asynchronously, so there is never a step to cancel (Call::CancelStep
    // is legal in no phase).
    guarded(c, Call::CancelStep, |_| status::ERROR)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    guarded(c, Call::GetStatus, |i| {
        if value.is_null() {
            return i.fail("fmi2GetStatus: value is NULL");
        }
        match s {
            FMI2_DO_STEP_STATUS | FMI2_PENDING_STATUS => i.report(
                status::DISCARD,
                "fmi2GetStatus: no asynchronous step exists (fmi2DoStep never returns fmi2Pending)",
            ),
            _ => i.fail(&format!("fmi2GetStatus: status kind {s} has no fmi2Status value (allowed: fmi2DoStepStatus, fmi2PendingStatus)")),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    guarded(c, Call::GetRealStatus, |i| {
        if value.is_null() {
            return i.fail("fmi2GetRealStatus: value is NULL");
        }
        if s == FMI2_LAST_SUCCESSFUL_TIME {
            unsafe { *value = i.time() };
            status::OK
        } else {
            i.fail(&format!(
                "fmi2GetRealStatus: status kind {s} has no Real value (allowed: fmi2LastSuccessfulTime)"
            ))
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    guarded(c, Call::GetIntegerStatus, |i| {
        i.report(
            status::DISCARD,
            &format!("fmi2GetIntegerStatus: status kind {s} has no Integer value in FMI 2.0"),
        )
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    guarded(c, Call::GetBooleanStatus, |i| {
        if value.is_null() {
            return i.fail("fmi2GetBooleanStatus: value is NULL");
        }
        if s == FMI2_TERMINATED {
            // The FMU never asks the master to end the simulation.
            unsafe { *value = 0 };
            status::OK
        } else {
            i.report(
                status::DISCARD,
                &format!(
                    "fmi2GetBooleanStatus: status kind {s} has no Boolean value (allowed: fmi2Terminated)"
                ),
            )
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    guarded(c, Call::GetStringStatus, |i| {
        i.report(
            status::DISCARD,
            &format!("fmi2GetStringStatus: status kind {s}: no asynchronous step exists"),
        )
    })
}

// The recording logger is reached through the variadic logger type, which is sound on the
// x86-64 System V ABI (see `record`).
#[cfg(all(test, target_arch = "x86_64", target_os = "linux"))]
mod tests {
    use super::*;
    use std::sync::Mutex;

    static MESSAGES: Mutex<Vec<String>> = Mutex::new(Vec::new());

    /// A logger that records the messages. Defined without the trailing `...`: the FMU passes
    /// the message as a format string without arguments, and on x86-64 System V a variadic
    /// call reaches a non-variadic function with the same fixed arguments intact.
    unsafe extern "C" fn record(
        _environment: *mut c_void,
        _instance_name: *const c_char,
        _status: c_int,
        _category: *const c_char,
        message: *const c_char,
    ) {
        // SAFETY: the FMU passes a NUL-terminated message.
        let text = unsafe { CStr::from_ptr(message) }.to_string_lossy().into_owned();
        MESSAGES.lock().unwrap_or_else(|e| e.into_inner()).push(text);
    }

    fn vr(name: &str) -> fmi2ValueReference {
        model_description::variables().iter().find(|v| v.name == name).expect(name).value_reference
    }

    #[test]
    fn a_panic_inside_a_call_is_an_error_that_discards_the_model_and_leaves_the_instance_usable() {
        let _alone = crate::workers::tests::STARTS_WORKERS.lock().unwrap_or_else(|e| e.into_inner());
        // SAFETY: the recording logger has the logger's fixed arguments (see `record`).
        let logger: Logger = unsafe {
            std::mem::transmute::<
                unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char),
                Logger,
            >(record)
        };
        let functions = fmi2CallbackFunctions {
            logger: Some(logger),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        };
        let name = CString::new("panicking").unwrap();
        let guid = CString::new(model_description::guid().unwrap()).unwrap();
        let cache = std::env::temp_dir().join(format!("gc-fmi2-panic-{}", std::process::id()));
        let cache_c = CString::new(cache.to_str().unwrap()).unwrap();
        // SAFETY: valid arguments throughout; the instance is freed at the end.
        unsafe {
            let c = fmi2Instantiate(
                name.as_ptr(),
                FMI2_CO_SIMULATION,
                guid.as_ptr(),
                std::ptr::null(),
                &functions,
                0,
                1,
            );
            assert!(!c.is_null());
            let initialise = |c: fmi2Component| {
                // The smallest legal wheel (the torture test's base configuration).
                let reals = [(vr("b_s"), 1.4e-3), (vr("h_s"), 1.4e-3), (vr("d_s"), 0.1)];
                for (r, v) in reals {
                    assert_eq!(fmi2SetReal(c, &r, 1, &v), status::OK);
                }
                assert_eq!(fmi2SetInteger(c, &vr("nWheels"), 1, &1), status::OK);
                assert_eq!(fmi2SetString(c, &vr("packingCache"), 1, &cache_c.as_ptr()), status::OK);
                assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), status::OK);
                assert_eq!(fmi2EnterInitializationMode(c), status::OK);
                assert_eq!(fmi2ExitInitializationMode(c), status::OK);
            };
            initialise(c);
            assert!((*(c as *mut Instance)).has_model());
            let mut state: fmi2FMUstate = std::ptr::null_mut();
            assert_eq!(fmi2GetFMUstate(c, &mut state), status::OK);

            let result = guarded(c, Call::DoStep, |_| panic!("injected by the test"));
            assert_eq!(result, status::ERROR);
            let i = &*(c as *mut Instance);
            assert_eq!(i.phase, crate::phase::Phase::Error);
            assert!(!i.has_model(), "the model a panic may have left half-updated is dropped");
            let said = MESSAGES.lock().unwrap().join("\n");
            assert!(
                said.contains("fmi2DoStep: internal error (panic: injected by the test)"),
                "the panic is logged with its function and message: {said}"
            );
            // In the Error phase only the calls that may recover are taken, and nothing is
            // built from the parameters the panic may have left half-set.
            assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), status::ERROR);
            let (unknown, known, seed, mut value) = (vr("lc"), vr("Fn"), 1.0, 0.0);
            let derivative = fmi2GetDirectionalDerivative(c, &unknown, 1, &known, 1, &seed, &mut value);
            assert_eq!(derivative, status::ERROR);
            assert!(!(*(c as *mut Instance)).has_model());
            // A state taken before the panic restores the model and the step goes on.
            assert_eq!(fmi2SetFMUstate(c, state), status::OK);
            assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), status::OK);
            assert_eq!(fmi2FreeFMUstate(c, &mut state), status::OK);
            // After fmi2Reset the model is built again.
            assert_eq!(guarded(c, Call::DoStep, |_| panic!("again")), status::ERROR);
            assert_eq!(fmi2Reset(c), status::OK);
            initialise(c);
            assert!((*(c as *mut Instance)).has_model());
            fmi2FreeInstance(c);
        }
        let _ = std::fs::remove_dir_all(cache);
    }
}
