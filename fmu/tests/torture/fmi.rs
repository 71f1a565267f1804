//! The FMU as a host sees it: `libGrindingContact.so` opened with dlopen, every FMI 2.0
//! function looked up with dlsym, a logger that records what the FMU says, and small helpers
//! that call the raw C API with valid arguments.

use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use model_description::{variables, Variable};

pub type Component = *mut c_void;
pub type State = *mut c_void;
pub type Status = c_int;

pub const OK: Status = 0;
pub const WARNING: Status = 1;
pub const DISCARD: Status = 2;
pub const ERROR: Status = 3;

/// A status as the FMI standard names it.
pub fn status_name(s: Status) -> String {
    match s {
        0 => "fmi2OK".into(),
        1 => "fmi2Warning".into(),
        2 => "fmi2Discard".into(),
        3 => "fmi2Error".into(),
        4 => "fmi2Fatal".into(),
        5 => "fmi2Pending".into(),
        other => format!("status {other}"),
    }
}

/// The logger type of FMI 2.0 (C-variadic).
pub type LoggerFn =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);

#[repr(C)]
pub struct Callbacks {
    pub logger: Option<LoggerFn>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    pub environment: *mut c_void,
}

/// One message of the FMU.
#[derive(Debug, Clone)]
pub struct Record {
    pub status: Status,
    pub category: String,
    pub message: String,
}

/// What the FMU logged through one instance's callbacks.
#[derive(Default)]
pub struct Log {
    records: Mutex<Vec<Record>>,
}

impl Log {
    pub fn clear(&self) {
        self.records.lock().expect("log lock").clear();
    }

    pub fn records(&self) -> Vec<Record> {
        self.records.lock().expect("log lock").clone()
    }

    /// Every message, one a line.
    pub fn text(&self) -> String {
        self.records().iter().map(|r| r.message.as_str()).collect::<Vec<_>>().join("\n")
    }

    /// Whether a message logged with `status` contains every fragment.
    pub fn has(&self, status: Status, fragments: &[&str]) -> bool {
        self.records().iter().any(|r| r.status == status && fragments.iter().all(|f| r.message.contains(f)))
    }
}

/// The recording logger. Defined without the trailing `...`: the FMU passes the message as a
/// format string without arguments, and on x86-64 System V a variadic call reaches a
/// non-variadic function with the same fixed arguments intact (what ctypes hosts do too).
unsafe extern "C" fn record(
    environment: *mut c_void,
    _instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    if environment.is_null() {
        return;
    }
    // SAFETY: the environment is the `Log` the test passed with these callbacks.
    let log = unsafe { &*(environment as *const Log) };
    let text = |p: *const c_char| {
        if p.is_null() {
            "<NULL>".to_string()
        } else {
            // SAFETY: the FMU passes NUL-terminated strings.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    log.records.lock().expect("log lock").push(Record {
        status,
        category: text(category),
        message: text(message),
    });
}

impl Callbacks {
    /// Callbacks that log into `log`.
    pub fn logging_into(log: &Log) -> Self {
        type Fixed = unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);
        // SAFETY: see `record`: same fixed arguments, C calling convention.
        let logger: LoggerFn = unsafe { std::mem::transmute::<Fixed, LoggerFn>(record) };
        Self {
            logger: Some(logger),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            environment: log as *const Log as *mut c_void,
        }
    }
}

macro_rules! api {
    ($($field:ident: $name:literal => fn($($arg:ty),*) $(-> $ret:ty)?;)*) => {
        /// The loaded shared library and its FMI functions.
        pub struct Fmu {
            handle: *mut c_void,
            $(pub $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)*
        }

        impl Fmu {
            /// dlopen + dlsym of every FMI 2.0 Co-Simulation function.
            pub fn load(path: &Path) -> Result<Self, String> {
                let cpath = CString::new(path.as_os_str().as_encoded_bytes())
                    .map_err(|e| e.to_string())?;
                // SAFETY: a valid path; the library's initialisers are Rust's (none of ours).
                let handle = unsafe { libc::dlopen(cpath.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
                if handle.is_null() {
                    // SAFETY: dlerror returns a valid string after a failed dlopen.
                    let e = unsafe { CStr::from_ptr(libc::dlerror()) };
                    return Err(format!("dlopen {}: {}", path.display(), e.to_string_lossy()));
                }
                $(
                    // SAFETY: a NUL-terminated symbol name; the symbol is the C function of
                    // this signature (FMI 2.0 headers).
                    let $field = unsafe {
                        let p = libc::dlsym(handle, concat!($name, "\0").as_ptr().cast());
                        if p.is_null() {
                            return Err(format!("{} does not export {}", path.display(), $name));
                        }
                        std::mem::transmute::<*mut c_void, unsafe extern "C" fn($($arg),*) $(-> $ret)?>(p)
                    };
                )*
                Ok(Self { handle, $($field,)* })
            }
        }
    };
}

api! {
    get_types_platform: "fmi2GetTypesPlatform" => fn() -> *const c_char;
    get_version: "fmi2GetVersion" => fn() -> *const c_char;
    set_debug_logging: "fmi2SetDebugLogging" => fn(Component, c_int, usize, *const *const c_char) -> Status;
    instantiate: "fmi2Instantiate" => fn(*const c_char, c_int, *const c_char, *const c_char, *const Callbacks, c_int, c_int) -> Component;
    free_instance: "fmi2FreeInstance" => fn(Component);
    setup_experiment: "fmi2SetupExperiment" => fn(Component, c_int, f64, f64, c_int, f64) -> Status;
    enter_initialization_mode: "fmi2EnterInitializationMode" => fn(Component) -> Status;
    exit_initialization_mode: "fmi2ExitInitializationMode" => fn(Component) -> Status;
    terminate: "fmi2Terminate" => fn(Component) -> Status;
    reset: "fmi2Reset" => fn(Component) -> Status;
    get_real: "fmi2GetReal" => fn(Component, *const c_uint, usize, *mut f64) -> Status;
    get_integer: "fmi2GetInteger" => fn(Component, *const c_uint, usize, *mut c_int) -> Status;
    get_boolean: "fmi2GetBoolean" => fn(Component, *const c_uint, usize, *mut c_int) -> Status;
    get_string: "fmi2GetString" => fn(Component, *const c_uint, usize, *mut *const c_char) -> Status;
    set_real: "fmi2SetReal" => fn(Component, *const c_uint, usize, *const f64) -> Status;
    set_integer: "fmi2SetInteger" => fn(Component, *const c_uint, usize, *const c_int) -> Status;
    set_boolean: "fmi2SetBoolean" => fn(Component, *const c_uint, usize, *const c_int) -> Status;
    set_string: "fmi2SetString" => fn(Component, *const c_uint, usize, *const *const c_char) -> Status;
    get_fmu_state: "fmi2GetFMUstate" => fn(Component, *mut State) -> Status;
    set_fmu_state: "fmi2SetFMUstate" => fn(Component, State) -> Status;
    free_fmu_state: "fmi2FreeFMUstate" => fn(Component, *mut State) -> Status;
    serialized_size: "fmi2SerializedFMUstateSize" => fn(Component, State, *mut usize) -> Status;
    serialize: "fmi2SerializeFMUstate" => fn(Component, State, *mut c_char, usize) -> Status;
    deserialize: "fmi2DeSerializeFMUstate" => fn(Component, *const c_char, usize, *mut State) -> Status;
    get_directional_derivative: "fmi2GetDirectionalDerivative" => fn(Component, *const c_uint, usize, *const c_uint, usize, *const f64, *mut f64) -> Status;
    set_real_input_derivatives: "fmi2SetRealInputDerivatives" => fn(Component, *const c_uint, usize, *const c_int, *const f64) -> Status;
    get_real_output_derivatives: "fmi2GetRealOutputDerivatives" => fn(Component, *const c_uint, usize, *const c_int, *mut f64) -> Status;
    do_step: "fmi2DoStep" => fn(Component, f64, f64, c_int) -> Status;
    cancel_step: "fmi2CancelStep" => fn(Component) -> Status;
    get_status: "fmi2GetStatus" => fn(Component, c_int, *mut Status) -> Status;
    get_real_status: "fmi2GetRealStatus" => fn(Component, c_int, *mut f64) -> Status;
    get_integer_status: "fmi2GetIntegerStatus" => fn(Component, c_int, *mut c_int) -> Status;
    get_boolean_status: "fmi2GetBooleanStatus" => fn(Component, c_int, *mut c_int) -> Status;
    get_string_status: "fmi2GetStringStatus" => fn(Component, c_int, *mut *const c_char) -> Status;
}

// SAFETY: function pointers and a dlopen handle; FMI allows calls from any thread as long as
// one instance is not used by two threads at once, which the tests respect.
unsafe impl Send for Fmu {}
unsafe impl Sync for Fmu {}

impl Drop for Fmu {
    fn drop(&mut self) {
        // SAFETY: the handle came from dlopen and every instance of it is freed by now.
        unsafe { libc::dlclose(self.handle) };
    }
}

/// The shared library under test: $GC_FMU_SO, else the `libGrindingContact.so` beside this
/// test binary in `target/<profile>/deps/`: cargo builds the cdylib there with the rlib the
/// test links, from the same sources. (The copy in `target/<profile>/` is refreshed only by
/// `cargo build`, not by `cargo test`, so it may be stale.)
pub fn library_path() -> PathBuf {
    if let Some(p) = std::env::var_os("GC_FMU_SO") {
        return PathBuf::from(p);
    }
    let exe = std::env::current_exe().expect("test binary path");
    exe.parent().expect("target/<profile>/deps").join("libGrindingContact.so")
}

pub fn guid() -> String {
    model_description::guid().expect("guid")
}

/// The FMU's variable of that name.
pub fn var(name: &str) -> Variable {
    variables().into_iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no variable {name}"))
}

pub fn vr(name: &str) -> u32 {
    var(name).value_reference
}

/// A file URI of an existing directory (the FMU reads no resources; any folder will do).
pub fn resource_uri() -> String {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data");
    format!("file://{}", data.canonicalize().expect("data/").display())
}

/// The smallest legal configuration: one wheel, a narrow, shallow slice of a 100 mm wheel
/// (the wheel builds in about half a second instead of five).
pub const BASE_REALS: [(&str, f64); 3] = [("b_s", 1.4e-3), ("h_s", 1.4e-3), ("d_s", 0.1)];
pub const BASE_WHEELS: i32 = 1;

/// Loads of the validation cases A46I8V-M-10 and -M-20 (Fn, Ft, a).
pub const LOADS_M10: [f64; 3] = [9.3e3, 9.3e3 * 0.55, 10e-6];
pub const LOADS_M20: [f64; 3] = [16.4e3, 8.2e3, 20e-6];

/// One instance with its own log.
pub struct Instance<'a> {
    pub fmu: &'a Fmu,
    pub c: Component,
    pub log: Box<Log>,
    // Kept alive for the FMU's lifetime of the instance (it copies them, but a careless FMU
    // would not crash the test on them either).
    _callbacks: Box<Callbacks>,
}

// SAFETY: an instance is used by one thread at a time (moved, never shared).
unsafe impl Send for Instance<'_> {}

impl<'a> Instance<'a> {
    /// fmi2Instantiate with valid arguments.
    pub fn new(fmu: &'a Fmu, name: &str) -> Self {
        Self::try_new(fmu, name, &guid(), &resource_uri(), false).expect("fmi2Instantiate")
    }

    pub fn try_new(
        fmu: &'a Fmu,
        name: &str,
        guid: &str,
        uri: &str,
        logging_on: bool,
    ) -> Result<Self, String> {
        let log = Box::new(Log::default());
        let callbacks = Box::new(Callbacks::logging_into(&log));
        let name = CString::new(name).expect("no NUL");
        let guid = CString::new(guid).expect("no NUL");
        let uri = CString::new(uri).expect("no NUL");
        // SAFETY: valid strings and callbacks.
        let c = unsafe {
            (fmu.instantiate)(
                name.as_ptr(),
                1,
                guid.as_ptr(),
                uri.as_ptr(),
                &*callbacks,
                0,
                c_int::from(logging_on),
            )
        };
        if c.is_null() {
            return Err(log.text());
        }
        Ok(Self { fmu, c, log, _callbacks: callbacks })
    }

    pub fn set_real(&self, name: &str, x: f64) -> Status {
        let r = [vr(name)];
        // SAFETY: one value reference, one value.
        unsafe { (self.fmu.set_real)(self.c, r.as_ptr(), 1, [x].as_ptr()) }
    }

    pub fn set_integer(&self, name: &str, x: i32) -> Status {
        let r = [vr(name)];
        // SAFETY: as above.
        unsafe { (self.fmu.set_integer)(self.c, r.as_ptr(), 1, [x].as_ptr()) }
    }

    pub fn set_string(&self, name: &str, text: &str) -> Status {
        let r = [vr(name)];
        let Ok(text) = CString::new(text) else { return ERROR };
        // SAFETY: one value reference and one NUL-terminated string, alive during the call.
        unsafe { (self.fmu.set_string)(self.c, r.as_ptr(), 1, [text.as_ptr()].as_ptr()) }
    }

    pub fn get_real_vr(&self, r: u32) -> (Status, f64) {
        let mut x = [f64::NAN];
        // SAFETY: one value reference, one slot.
        let s = unsafe { (self.fmu.get_real)(self.c, [r].as_ptr(), 1, x.as_mut_ptr()) };
        (s, x[0])
    }

    pub fn set_loads(&self, loads: [f64; 3]) -> Status {
        let r = [vr("Fn"), vr("Ft"), vr("a")];
        // SAFETY: three value references, three values.
        unsafe { (self.fmu.set_real)(self.c, r.as_ptr(), 3, loads.as_ptr()) }
    }

    /// Setup, the base configuration (and `seed`), enter and exit initialisation: the status
    /// of fmi2ExitInitializationMode.
    pub fn initialise(&self, seed: i32) -> Status {
        self.initialise_in(seed, None)
    }

    /// [`Instance::initialise`] with `packingCache` set to `cache` when given.
    pub fn initialise_in(&self, seed: i32, cache: Option<&str>) -> Status {
        // SAFETY: valid instance.
        unsafe {
            assert_eq!((self.fmu.setup_experiment)(self.c, 0, 0.0, 0.0, 0, 0.0), OK, "setup");
        }
        self.set_base(seed);
        if let Some(cache) = cache {
            assert_eq!(self.set_string("packingCache", cache), OK, "packingCache");
        }
        // SAFETY: valid instance.
        unsafe {
            assert_eq!((self.fmu.enter_initialization_mode)(self.c), OK, "enter");
            (self.fmu.exit_initialization_mode)(self.c)
        }
    }

    pub fn set_base(&self, seed: i32) {
        for (name, x) in BASE_REALS {
            assert_eq!(self.set_real(name, x), OK, "{name}");
        }
        assert_eq!(self.set_integer("nWheels", BASE_WHEELS), OK, "nWheels");
        assert_eq!(self.set_integer("seed", seed), OK, "seed");
        assert_eq!(self.set_loads(LOADS_M10), OK, "loads");
    }

    pub fn do_step(&self, t: f64, h: f64) -> Status {
        // SAFETY: valid instance.
        unsafe { (self.fmu.do_step)(self.c, t, h, 0) }
    }

    /// fmi2LastSuccessfulTime.
    pub fn time(&self) -> f64 {
        let mut t = f64::NAN;
        // SAFETY: valid instance and slot.
        unsafe { (self.fmu.get_real_status)(self.c, 2, &mut t) };
        t
    }

    pub fn get_state(&self) -> State {
        let mut s: State = std::ptr::null_mut();
        // SAFETY: valid instance and slot.
        assert_eq!(unsafe { (self.fmu.get_fmu_state)(self.c, &mut s) }, OK, "{}", self.log.text());
        s
    }

    pub fn set_state(&self, s: State) -> Status {
        // SAFETY: s is a state of this FMU (or deliberately not: the FMU must refuse it).
        unsafe { (self.fmu.set_fmu_state)(self.c, s) }
    }

    pub fn free_state(&self, mut s: State) {
        // SAFETY: valid instance; s from this FMU.
        assert_eq!(unsafe { (self.fmu.free_fmu_state)(self.c, &mut s) }, OK);
    }

    pub fn serialize(&self, s: State) -> Vec<u8> {
        let mut n = 0usize;
        // SAFETY: valid instance and state.
        assert_eq!(unsafe { (self.fmu.serialized_size)(self.c, s, &mut n) }, OK);
        let mut bytes = vec![0u8; n];
        // SAFETY: a buffer of n bytes.
        assert_eq!(unsafe { (self.fmu.serialize)(self.c, s, bytes.as_mut_ptr().cast(), n) }, OK);
        bytes
    }

    /// fmi2DeSerializeFMUstate into a fresh slot.
    pub fn deserialize(&self, bytes: &[u8]) -> (Status, State) {
        let mut s: State = std::ptr::null_mut();
        // SAFETY: bytes.len() readable bytes.
        let st = unsafe { (self.fmu.deserialize)(self.c, bytes.as_ptr().cast(), bytes.len(), &mut s) };
        (st, s)
    }

    /// Every Real output, as bits (exact comparison), plus Nc and converged.
    pub fn outputs(&self) -> Result<Vec<u64>, String> {
        let mut out = Vec::new();
        for v in variables().into_iter().filter(|v| v.causality() == model_description::Causality::Output) {
            match v.var_type() {
                model_description::VarType::Real => {
                    let (s, x) = self.get_real_vr(v.value_reference);
                    if s != OK {
                        return Err(format!("fmi2GetReal({}) = {}", v.name, status_name(s)));
                    }
                    out.push(x.to_bits());
                }
                model_description::VarType::Integer => {
                    let mut x = [0];
                    // SAFETY: one value reference, one slot.
                    let s = unsafe {
                        (self.fmu.get_integer)(self.c, [v.value_reference].as_ptr(), 1, x.as_mut_ptr())
                    };
                    if s != OK {
                        return Err(format!("fmi2GetInteger({}) = {}", v.name, status_name(s)));
                    }
                    out.push(x[0] as u64);
                }
                _ => {
                    let mut x = [0];
                    // SAFETY: as above.
                    let s = unsafe {
                        (self.fmu.get_boolean)(self.c, [v.value_reference].as_ptr(), 1, x.as_mut_ptr())
                    };
                    if s != OK {
                        return Err(format!("fmi2GetBoolean({}) = {}", v.name, status_name(s)));
                    }
                    out.push(x[0] as u64);
                }
            }
        }
        Ok(out)
    }

    /// fmi2FreeInstance now (Drop then does nothing).
    pub fn free(&mut self) {
        if !self.c.is_null() {
            // SAFETY: a live instance, freed once.
            unsafe { (self.fmu.free_instance)(self.c) };
            self.c = std::ptr::null_mut();
        }
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        self.free();
    }
}
