//! One FMU instance: the FMI 2.0 Co-Simulation state machine, logging through the host's
//! callback, variable access through the variable table, and the calls into the library.
//!
//! Like the Reference FMUs, every FMI function has the phases it may be called in (a bit mask,
//! the one table in [`crate::phase`]); a call in another phase gets fmi2Error and a message
//! and changes nothing.
//!
//! Where this differs from the letter of FMI 2.0: an fmi2Error caused by a bad value (a set
//! outside the declared range, a step whose loads the model refuses, a failed
//! initialisation) leaves the instance in its phase with its previous state, so the importer
//! may correct the value and go on; the standard allows an importer to stop there.

use std::ffi::{c_char, c_int, c_void, CString};
use std::path::PathBuf;

use grinding_contact::model::{ContactModel, ContactOutputs, WheelBuilt};
use grinding_contact::parameters::{Loads, ModelParameters};
use grinding_contact::response::{ResponseMap, Source};
use grinding_contact::solvers::Precision;
use model_description::{Variable, LOG_CATEGORIES};

use crate::phase::{Call, Phase};
use crate::state::{Snapshot, SnapshotData, SNAPSHOT_TAG};
use crate::workers::Workers;

mod derivatives;
mod values;

/// fmi2Status values.
pub mod status {
    /// All well.
    pub const OK: i32 = 0;
    /// Done, with a warning.
    pub const WARNING: i32 = 1;
    /// Not done, the instance may go on.
    pub const DISCARD: i32 = 2;
    /// Error.
    pub const ERROR: i32 = 3;
    /// Fatal error.
    pub const FATAL: i32 = 4;
}

/// The host's logger (C-variadic; called with the message as the only format string).
pub type Logger = unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);

/// Tag of a live instance allocation (guards against foreign pointers).
pub const INSTANCE_TAG: u64 = 0x4743_494e_5354_414e;

/// Index of each log category in [`LOG_CATEGORIES`].
pub mod category {
    /// logEvents.
    pub const EVENTS: usize = 0;
    /// logSolver.
    pub const SOLVER: usize = 1;
    /// logStatusWarning.
    pub const WARNING: usize = 2;
    /// logStatusDiscard.
    pub const DISCARD: usize = 3;
    /// logStatusError.
    pub const ERROR: usize = 4;
    /// logStatusFatal.
    pub const FATAL: usize = 5;
    /// logAll (switches all the others).
    pub const ALL: usize = 6;
}

/// The host's callbacks, copied at instantiation.
#[derive(Clone, Copy)]
pub struct Host {
    /// Logger, if any.
    pub logger: Option<Logger>,
    /// componentEnvironment.
    pub environment: *mut c_void,
}

impl Host {
    /// Logs `message` (escaped for the printf-style logger: `%` -> `%%`; `#` -> `##`, since
    /// FMI reads `#r12#` as a variable reference).
    pub fn log(&self, instance_name: &CString, status: i32, category: usize, message: &str) {
        let Some(logger) = self.logger else { return };
        let escaped = message.replace('%', "%%").replace('#', "##").replace('\0', " ");
        // Interior NULs were replaced above, so CString::new cannot fail; fall back to silence.
        let Ok(text) = CString::new(escaped) else { return };
        let Ok(cat) = CString::new(LOG_CATEGORIES[category].0) else { return };
        // SAFETY: the logger was given by the host for this purpose; every pointer is a valid
        // NUL-terminated string that lives for the call.
        unsafe { logger(self.environment, instance_name.as_ptr(), status, cat.as_ptr(), text.as_ptr()) }
    }
}

/// One instance of the FMU.
pub struct Instance {
    /// [`INSTANCE_TAG`] while live.
    pub tag: u64,
    /// Copy of instanceName.
    pub name: CString,
    host: Host,
    /// Enabled log categories (indexed like [`LOG_CATEGORIES`]).
    enabled: [bool; 7],
    /// The directory fmuResourceLocation names (None when the host gave none).
    pub resources: Option<PathBuf>,
    guid: String,
    /// FMI phase.
    pub phase: Phase,
    variables: Vec<Variable>,
    parameters: ModelParameters,
    loads: Loads,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    model: Option<ContactModel>,
    outputs: Option<ContactOutputs>,
    /// Whether `outputs` is stale (parameters or inputs changed in initialisation mode).
    dirty: bool,
    /// The parameters whose model build failed, and its message: a host that goes on after the
    /// error (Ecos does) and reads outputs gets the same error at once, not the build again.
    failed_build: Option<(ModelParameters, String)>,
    /// The loads `outputs` were solved for, with the model's parameters (None: unknown). A
    /// step whose inputs were set to the values they had is not solved again: the outputs are
    /// a pure function of the parameters and the loads.
    solved_for: Option<Loads>,
    /// First time derivatives of the inputs (fmi2SetRealInputDerivatives) for the next step,
    /// with respect to its beginning: the step's loads are u + h du/dt. Consumed by the step.
    input_derivatives: Loads,
    /// First time derivatives of the outputs at the current time (fmi2GetRealOutputDerivatives):
    /// J du/dt of the last step, None for zero (no input derivatives were set).
    output_derivatives: Option<ContactOutputs>,
    /// A response map from a deserialised state, used when the model of its parameters is
    /// rebuilt (instead of building the map again).
    pending_map: Option<(ModelParameters, ResponseMap)>,
    /// Where the last solve's outputs came from (None before it, and after a reset or a
    /// restore): the map's envelope warning is given when the loads leave it, not at every
    /// step outside, and the start note names the map's fit of the scatter.
    source: Option<Source>,
    /// Strings returned by fmi2GetString, valid until the next call.
    strings: Vec<CString>,
    /// The threads that build and solve the model: the instance's own, joined when it is
    /// dropped (fmi2FreeInstance), so that none outlives it.
    workers: Workers,
}

/// Loads of zero: the input derivatives when none are set.
const ZERO_LOADS: Loads = Loads { normal_force: 0.0, tangential_force: 0.0, set_depth: 0.0 };

/// Where a build run by the workers posts each wheel and its result for the host's thread.
#[derive(Default)]
struct Mailbox {
    inbox: std::sync::Mutex<Inbox>,
    posted: std::sync::Condvar,
}

#[derive(Default)]
struct Inbox {
    wheels: Vec<WheelBuilt>,
    built: Option<grinding_contact::Result<ContactModel>>,
}

impl Mailbox {
    fn post(&self, post: impl FnOnce(&mut Inbox)) {
        // A poisoned lock only means a panic elsewhere while it was held; the inbox is whole.
        post(&mut self.inbox.lock().unwrap_or_else(|e| e.into_inner()));
        self.posted.notify_one();
    }

    /// Waits for posts: the wheels built since the last call, and the result once there.
    fn wait(&self) -> (Vec<WheelBuilt>, Option<grinding_contact::Result<ContactModel>>) {
        let mut inbox = self.inbox.lock().unwrap_or_else(|e| e.into_inner());
        while inbox.wheels.is_empty() && inbox.built.is_none() {
            inbox = self.posted.wait(inbox).unwrap_or_else(|e| e.into_inner());
        }
        (std::mem::take(&mut inbox.wheels), inbox.built.take())
    }
}

/// " (FMU variable X)" when the library error concerns a parameter or load: its path is the
/// table's field of that variable (`grinding_contact::parameters::field`), so the lookup is
/// exact. Errors about anything else (a solver failure, an internal check) name no variable.
fn variable_of(variables: &[Variable], e: &grinding_contact::Error) -> String {
    let path = match e {
        grinding_contact::Error::Parameter { path, .. } => *path,
        grinding_contact::Error::Designation { .. } => grinding_contact::parameters::field::DESIGNATION.path,
        _ => return String::new(),
    };
    variables
        .iter()
        .find(|v| v.field == path)
        .map(|v| format!(" (FMU variable {})", v.name))
        .unwrap_or_default()
}

/// The result of a variable access: Ok, or the status and message to report.
type Outcome<T> = Result<T, (i32, String)>;

fn error<T>(message: String) -> Outcome<T> {
    Err((status::ERROR, message))
}

impl Instance {
    /// A new instance with the library defaults (nothing heavy is built).
    pub fn new(
        name: CString,
        host: Host,
        logging_on: bool,
        resources: Option<PathBuf>,
        guid: String,
    ) -> Self {
        // Status messages reach the host unless switched off; debug messages (events, solver)
        // only with loggingOn.
        let mut enabled = [logging_on; 7];
        for c in [category::WARNING, category::DISCARD, category::ERROR, category::FATAL] {
            enabled[c] = true;
        }
        Self {
            tag: INSTANCE_TAG,
            name,
            host,
            enabled,
            resources,
            guid,
            phase: Phase::Instantiated,
            variables: model_description::variables(),
            parameters: ModelParameters::default(),
            loads: Loads::default(),
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            model: None,
            outputs: None,
            solved_for: None,
            dirty: true,
            failed_build: None,
            input_derivatives: ZERO_LOADS,
            output_derivatives: None,
            pending_map: None,
            source: None,
            strings: Vec::new(),
            workers: Workers::default(),
        }
    }

    /// Logs in `category` when it is enabled.
    pub fn log(&self, status: i32, category: usize, message: &str) {
        if self.enabled[category] {
            self.host.log(&self.name, status, category, message);
        }
    }

    /// Logs an error message and returns fmi2Error.
    pub fn fail(&self, message: &str) -> i32 {
        self.log(status::ERROR, category::ERROR, message);
        status::ERROR
    }

    /// After a panic caught at the C boundary: the Error phase, and everything that a call cut
    /// short may have left half-updated dropped (the model, its outputs and derivatives, a
    /// pending map). fmi2Reset or fmi2SetFMUstate then starts from a clean instance, and the
    /// model is built again (from the cache of built wheels when its entries are there).
    pub fn after_panic(&mut self, function: &str, what: &str) {
        self.phase = Phase::Error;
        self.model = None;
        self.outputs = None;
        self.output_derivatives = None;
        self.pending_map = None;
        self.failed_build = None;
        self.solved_for = None;
        self.dirty = true;
        self.fail(&format!(
            "{function}: internal error (panic: {what}); the instance is now in the Error phase and its model was discarded"
        ));
    }

    /// Whether a built model is held (for the tests of the C boundary).
    #[cfg(test)]
    pub(crate) fn has_model(&self) -> bool {
        self.model.is_some()
    }

    /// Reports a status with its message in the matching category.
    pub fn report(&self, status: i32, message: &str) -> i32 {
        let category = match status {
            status::WARNING => category::WARNING,
            status::DISCARD => category::DISCARD,
            status::FATAL => category::FATAL,
            _ => category::ERROR,
        };
        self.log(status, category, message);
        status
    }

    /// Checks that `call` may be called in the current phase (the table in [`crate::phase`]).
    pub fn allowed(&self, call: Call) -> bool {
        if self.phase.allows(call) {
            return true;
        }
        self.fail(&format!(
            "{} must not be called in phase {:?} (illegal call sequence)",
            call.name(),
            self.phase
        ));
        false
    }

    /// Builds the ensemble on the instance's workers. With logSolver on, each wheel is logged
    /// as it is built: the build runs as a job of the workers that build the wheels anyway (a
    /// panic comes back as an error), and this, the host's thread, makes the logger calls.
    fn build_model(&mut self) -> grinding_contact::Result<ContactModel> {
        let parameters = &self.parameters;
        if !self.enabled[category::SOLVER] {
            return self
                .workers
                .install(|| ContactModel::build(parameters))
                .map_err(grinding_contact::Error::Solver)?;
        }
        let mailbox = Mailbox::default();
        let (host, name) = (&self.host, &self.name);
        self.workers
            .in_place_scope(|scope| {
                scope.spawn(|_| {
                    let built = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                        ContactModel::build_with_progress(parameters, &|w| {
                            mailbox.post(|inbox| inbox.wheels.push(*w))
                        })
                    }))
                    .unwrap_or_else(|_| {
                        Err(grinding_contact::Error::Solver("the model build panicked".into()))
                    });
                    mailbox.post(|inbox| inbox.built = Some(built));
                });
                loop {
                    let (wheels, built) = mailbox.wait();
                    for w in wheels {
                        let source = match (w.model_from_cache, w.packing_from_cache) {
                            (true, _) => ", from the cache of built wheels",
                            (false, true) => ", packing from the cache",
                            (false, false) => "",
                        };
                        let precision = match w.precision {
                            Precision::Single => "",
                            Precision::Double => {
                                ", factored in double precision: the single-precision factorisation failed or missed its probe bound"
                            }
                        };
                        host.log(
                            name,
                            status::OK,
                            category::SOLVER,
                            &format!(
                                "wheel {} of {} built (seed {}, {:.2} s{source}{precision})",
                                w.built, w.total, w.seed, w.seconds
                            ),
                        );
                    }
                    if let Some(built) = built {
                        return built;
                    }
                }
            })
            .map_err(grinding_contact::Error::Solver)?
    }

    /// fmi2SetDebugLogging.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> i32 {
        if categories.is_empty() {
            self.enabled = [on; 7];
            return status::OK;
        }
        let mut result = status::OK;
        for name in categories {
            match LOG_CATEGORIES.iter().position(|(c, _)| c == name) {
                Some(category::ALL) => self.enabled = [on; 7],
                Some(i) => self.enabled[i] = on,
                None => {
                    let declared: Vec<&str> = LOG_CATEGORIES.iter().map(|c| c.0).collect();
                    result = self.fail(&format!(
                        "fmi2SetDebugLogging: unknown log category {name:?} (allowed: {})",
                        declared.join(", ")
                    ));
                }
            }
        }
        result
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(&mut self, start_time: f64, stop_time: Option<f64>) -> i32 {
        if !start_time.is_finite() {
            return self
                .fail(&format!("fmi2SetupExperiment: startTime = {start_time} (allowed: a finite value)"));
        }
        if let Some(stop) = stop_time.filter(|&s| s.is_nan() || s < start_time) {
            return self.fail(&format!(
                "fmi2SetupExperiment: stopTime = {stop} (allowed: stopTime >= startTime = {start_time})"
            ));
        }
        self.start_time = start_time;
        self.time = start_time;
        self.stop_time = stop_time;
        status::OK
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> i32 {
        self.phase = Phase::InitializationMode;
        self.log(status::OK, category::EVENTS, "entered initialization mode");
        status::OK
    }

    /// Builds the model when none matches the parameters (and, in map mode, its response
    /// map). The state is left as it was on error. Returns whether a model was built.
    fn ensure_model(&mut self) -> Result<bool, String> {
        let needs_build = self.model.as_ref().is_none_or(|m| *m.parameters() != self.parameters);
        if needs_build && self.phase == Phase::Error {
            // After a panic the parameters may be half-set: nothing is built from them.
            return Err("the instance is in the Error phase after an internal error: call fmi2Reset or fmi2SetFMUstate first".into());
        }
        if needs_build {
            if let Some((parameters, message)) = &self.failed_build {
                if *parameters == self.parameters {
                    return Err(message.clone());
                }
            }
            self.log(
                status::OK,
                category::SOLVER,
                &format!("building {} random wheels", self.parameters.ensemble.wheels),
            );
            let started = std::time::Instant::now();
            let mut model = match self.build_model() {
                Ok(m) => m,
                Err(e) => {
                    let message = format!("model build failed: {e}{}", self.variable_of(&e));
                    self.failed_build = Some((self.parameters.clone(), message.clone()));
                    return Err(message);
                }
            };
            self.log(
                status::OK,
                category::SOLVER,
                &format!("built in {:.3} s", started.elapsed().as_secs_f64()),
            );
            self.log(
                status::OK,
                category::SOLVER,
                &per_wheel_values(&self.parameters, model.resolved_parameters()),
            );
            if model.answers_from_map() {
                let started = std::time::Instant::now();
                let from_state = self
                    .pending_map
                    .take()
                    .filter(|(p, _)| *p == self.parameters)
                    .is_some_and(|(_, map)| model.set_response_map(map).is_ok());
                if !from_state {
                    if let Err(e) = self.workers.install(|| model.response_map().map(|_| ()))? {
                        let message = format!(
                            "response map failed: {e}{} (FMU variables mapFnMin, mapFnMax, mapMuMin, mapMuMax, mapAeMin, mapAeMax: the envelope; or responseMode = exact)",
                            variable_of(&self.variables, &e)
                        );
                        self.failed_build = Some((self.parameters.clone(), message.clone()));
                        return Err(message);
                    }
                }
                let map =
                    model.built_response_map().ok_or_else(|| "no response map (internal)".to_string())?;
                self.log(
                    status::OK,
                    category::SOLVER,
                    &format!(
                        "response map over F_n' {}..{} N/m, mu {}..{}, a_e {}..{} m: {} design loads, largest residual {:e}, ready in {:.3} s{}",
                        map.envelope.normal_force_min,
                        map.envelope.normal_force_max,
                        map.envelope.force_ratio_min,
                        map.envelope.force_ratio_max,
                        map.envelope.effective_depth_min,
                        map.envelope.effective_depth_max,
                        map.design_points,
                        map.residual,
                        started.elapsed().as_secs_f64(),
                        if from_state {
                            " (from the restored state)"
                        } else if model.response_map_from_cache() {
                            " (from the disk cache)"
                        } else {
                            ""
                        }
                    ),
                );
                if let Some(why) = &map.narrowed {
                    self.log(
                        status::WARNING,
                        category::WARNING,
                        &format!("the response map's envelope was narrowed ({why}); loads beyond it are solved exactly"),
                    );
                }
            }
            self.failed_build = None;
            self.model = Some(model);
            self.dirty = true;
        }
        Ok(needs_build)
    }

    /// Builds the model when none matches the parameters, and solves it for `loads` when the
    /// outputs are stale. The state is left as it was on error.
    fn ensure_solved_at(&mut self, loads: Loads) -> Result<(), String> {
        let built = self.ensure_model()?;
        let current = !built && self.outputs.is_some() && self.solved_for == Some(loads);
        if current && self.dirty {
            self.log(status::OK, category::SOLVER, "the loads are those of the balanced state: outputs kept");
        } else if self.dirty || self.outputs.is_none() {
            let outputs = self.solve(loads)?;
            self.outputs = Some(outputs);
            self.solved_for = Some(loads);
        }
        self.dirty = false;
        Ok(())
    }

    /// [`Self::ensure_solved_at`] the inputs as set.
    fn ensure_solved(&mut self) -> Result<(), String> {
        self.ensure_solved_at(self.loads)
    }

    /// The outputs for `loads` in the response mode (the model must exist): exact, or from the
    /// map; loads outside its envelope are solved exactly, with a warning when they leave it.
    fn solve(&mut self, loads: Loads) -> Result<ContactOutputs, String> {
        let model = self.model.as_mut().ok_or_else(|| "no model built (internal)".to_string())?;
        let started = std::time::Instant::now();
        let (outputs, source) = self.workers.install(|| model.respond(&loads))?.map_err(|e| {
            format!(
                "no balanced state for Fn = {} N/m, Ft = {} N/m, a = {} m: {e}{}",
                loads.normal_force,
                loads.tangential_force,
                loads.set_depth,
                variable_of(&self.variables, &e)
            )
        })?;
        let was_outside = matches!(self.source, Some(Source::OutsideEnvelope(_)));
        if let Source::OutsideEnvelope(why) = &source {
            if !was_outside {
                self.log(
                    status::WARNING,
                    category::WARNING,
                    &format!("the loads left the response map's envelope ({why}): solved exactly until they return (a staircase in the loads; widen the envelope with mapFnMin..mapAeMax)"),
                );
            }
        } else if was_outside && source == Source::Map {
            self.log(status::OK, category::SOLVER, "the loads are back inside the response map's envelope");
        }
        self.log(
            status::OK,
            category::SOLVER,
            &format!(
                "balanced state for Fn = {} N/m, a = {} m in {:.6} s ({}): residual {:e}, converged {}",
                loads.normal_force,
                loads.set_depth,
                started.elapsed().as_secs_f64(),
                match source {
                    Source::Map => "response map",
                    Source::Exact => "exact",
                    Source::OutsideEnvelope(_) => "exact, outside the map's envelope",
                },
                outputs.residual,
                outputs.converged
            ),
        );
        self.source = Some(source);
        Ok(outputs)
    }

    fn variable_of(&self, e: &grinding_contact::Error) -> String {
        variable_of(&self.variables, e)
    }

    /// fmi2ExitInitializationMode: the heavy build and the first equilibrium.
    pub fn exit_initialization_mode(&mut self) -> i32 {
        if let Err(e) = self.ensure_solved() {
            return self.fail(&format!("fmi2ExitInitializationMode: {e}"));
        }
        self.phase = Phase::StepComplete;
        self.log(status::OK, category::EVENTS, "initialised: outputs valid at the start time");
        if let Some(o) = &self.outputs {
            let from_map = self.source == Some(Source::Map);
            let note = standard_error_note(o, self.parameters.ensemble.wheels, from_map);
            self.log(status::OK, category::SOLVER, &note);
        }
        self.convergence_status("fmi2ExitInitializationMode")
    }

    fn convergence_status(&self, function: &str) -> i32 {
        match &self.outputs {
            Some(o) if !o.converged => self.report(
                status::WARNING,
                &format!(
                    "{function}: the equilibrium did not reach the tolerance in {} of {} wheels ({}): forceResidual = {:e} (allowed: <= {:e})",
                    o.unconverged_wheels,
                    self.parameters.ensemble.wheels,
                    if o.unconverged_wheels == self.parameters.ensemble.wheels {
                        "all of them: the outputs are their means"
                    } else {
                        "left out of the means"
                    },
                    o.residual,
                    self.parameters.solver.tolerance
                ),
            ),
            Some(o) if o.tip_overloaded => self.report(
                status::WARNING,
                &format!(
                    "{function}: in at least one wheel a grit penetrates deeper than its own cutting-edge radius (the radii scatter about rho_s = {:e} m; the ensemble's mean deltaMax is {:e} m): the spherical-tip law no longer holds there and that grit's force is capped",
                    self.model.as_ref().and_then(|m| m.resolved_parameters().contact.sharpness_radius).unwrap_or(f64::NAN),
                    o.peak_penetration
                ),
            ),
            _ => status::OK,
        }
    }

    /// fmi2DoStep: the balanced state for the inputs set before; h only advances time.
    pub fn do_step(&mut self, t: f64, h: f64) -> i32 {
        if !(h.is_finite() && h > 0.0) {
            return self
                .fail(&format!("fmi2DoStep: communicationStepSize = {h} (allowed: 0 < value, finite)"));
        }
        let tolerance = 1e-9 * self.time.abs().max(1.0);
        if !t.is_finite() || (t - self.time).abs() > tolerance {
            return self.fail(&format!(
                "fmi2DoStep: currentCommunicationPoint = {t} (allowed: the current time {} of the FMU)",
                self.time
            ));
        }
        if self.model.as_ref().is_none_or(|m| *m.parameters() != self.parameters) {
            // After a deserialised state: rebuild from the restored parameters.
            self.dirty = true;
        }
        // The inputs interpolated to the end of the step, u + h du/dt (canInterpolateInputs).
        let d = self.input_derivatives;
        let interpolated = d != ZERO_LOADS;
        let loads = Loads {
            normal_force: self.loads.normal_force + h * d.normal_force,
            tangential_force: self.loads.tangential_force + h * d.tangential_force,
            set_depth: self.loads.set_depth + h * d.set_depth,
        };
        let previous_dirty = self.dirty;
        self.dirty = true;
        if let Err(e) = self.ensure_solved_at(loads) {
            self.dirty = previous_dirty;
            return self.fail(&format!("fmi2DoStep at t = {t}: {e}"));
        }
        // The outputs' time derivatives at the end of the step: J du/dt there.
        self.output_derivatives = None;
        if interpolated {
            match self.tangent(loads, d) {
                Ok(tangent) => self.output_derivatives = Some(tangent),
                Err(e) => return self.fail(&format!("fmi2DoStep at t = {t}: the outputs' derivatives: {e}")),
            }
        }
        self.input_derivatives = ZERO_LOADS;
        self.time = t + h;
        self.log(status::OK, category::EVENTS, &format!("step {t} -> {}", self.time));
        let converged = self.convergence_status("fmi2DoStep");
        match self.stop_time {
            // The balanced state is still valid past stopTime (quasi-static), hence a warning.
            Some(stop) if self.time > stop + 1e-9 * stop.abs().max(1.0) => self.report(
                status::WARNING,
                &format!("fmi2DoStep: the step ends at t = {} (allowed: <= stopTime = {stop})", self.time),
            ),
            _ => converged,
        }
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> i32 {
        self.phase = Phase::Terminated;
        self.log(status::OK, category::EVENTS, "terminated");
        status::OK
    }

    /// fmi2Reset: back to the state after fmi2Instantiate (the built model is kept as a cache,
    /// used again only if the parameters match).
    pub fn reset(&mut self) -> i32 {
        self.phase = Phase::Instantiated;
        self.parameters = ModelParameters::default();
        self.loads = Loads::default();
        self.time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        self.outputs = None;
        self.solved_for = None;
        self.dirty = true;
        self.input_derivatives = ZERO_LOADS;
        self.output_derivatives = None;
        self.source = None;
        self.log(status::OK, category::EVENTS, "reset");
        status::OK
    }

    /// Current time.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// fmi2GetFMUstate.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            tag: SNAPSHOT_TAG,
            data: SnapshotData {
                guid: self.guid.clone(),
                phase: self.phase,
                parameters: self.parameters.clone(),
                loads: self.loads,
                time_bits: self.time.to_bits(),
                start_time_bits: self.start_time.to_bits(),
                stop_time_bits: self.stop_time.map(f64::to_bits),
                outputs: self.outputs.clone(),
                outputs_stale: self.dirty,
                input_derivatives: Some(self.input_derivatives).filter(|d| *d != ZERO_LOADS),
                output_derivatives: self.output_derivatives.clone(),
                response_map: self
                    .model
                    .as_ref()
                    .filter(|m| *m.parameters() == self.parameters)
                    .and_then(|m| m.built_response_map().cloned()),
            },
            model: self.model.clone(),
        }
    }

    /// fmi2SetFMUstate. Keeps the current model when it was built from the same parameters.
    pub fn restore(&mut self, snapshot: &Snapshot) {
        let d = &snapshot.data;
        let current_matches = self.model.as_ref().is_some_and(|m| *m.parameters() == d.parameters);
        if !current_matches {
            self.model = snapshot.model.clone().filter(|m| *m.parameters() == d.parameters);
        }
        self.phase = d.phase;
        self.parameters = d.parameters.clone();
        self.loads = d.loads;
        self.time = f64::from_bits(d.time_bits);
        self.start_time = f64::from_bits(d.start_time_bits);
        self.stop_time = d.stop_time_bits.map(f64::from_bits);
        self.outputs = d.outputs.clone();
        self.input_derivatives = d.input_derivatives.unwrap_or(ZERO_LOADS);
        self.output_derivatives = d.output_derivatives.clone();
        self.pending_map = d.response_map.clone().map(|map| (d.parameters.clone(), map));
        self.source = None;
        self.solved_for = None;
        self.dirty = d.outputs_stale || self.outputs.is_none();
        self.log(status::OK, category::EVENTS, &format!("FMU state restored at t = {}", self.time));
    }

    /// The GUID the instance was created for.
    pub fn guid(&self) -> &str {
        &self.guid
    }
}

/// What the ensemble's l_c carries at the start: its standard error std / sqrt(n) over the n
/// wheels of the means (those that converged; all of them when none did), and how many wheels
/// would bring it to 3%, (std / 3%)^2. From the map, the std is the map's fit of the scatter.
fn standard_error_note(o: &ContactOutputs, ensemble: u32, from_map: bool) -> String {
    let n = grinding_contact::ensemble::wheels_of_the_means(o, ensemble);
    let valid = o.contact_length > 0.0 && o.contact_length_std.is_finite() && o.contact_length.is_finite();
    if n < 2 || !valid {
        return format!(
            "lc = {:e} m from {n} wheel(s): no standard error (it needs nWheels >= 2 and a contact)",
            o.contact_length
        );
    }
    let error = o.contact_length_std / f64::from(n).sqrt();
    let relative = error / o.contact_length;
    // Rounded up, past the rounding of the ratio (a ratio of exactly 4 takes 16 wheels).
    let needed = ((o.contact_length_std / o.contact_length / 0.03).powi(2) - 1e-9).ceil().max(2.0);
    let advice = if needed <= f64::from(grinding_contact::parameters::MAX_WHEELS) {
        format!("about {needed} wheels at these loads (nWheels)")
    } else {
        format!(
            "about {needed} wheels at these loads, more than nWheels allows ({})",
            grinding_contact::parameters::MAX_WHEELS
        )
    };
    let converged = if o.unconverged_wheels >= ensemble { ", none converged" } else { "" };
    let source = if from_map { " (the response map's fit of the scatter)" } else { "" };
    // "per cent", not the sign: the message is escaped for printf-style loggers (% -> %%),
    // which a host that shows it unformatted prints doubled.
    format!(
        "lc = {:.4e} m, standard error {:.2e} m ({:.1} per cent) over {n} wheels{converged}{source}; by this scatter a standard error of 3 per cent takes {advice}",
        o.contact_length, error, 100.0 * relative,
    )
}

/// The per-wheel values a build used and where each came from (given, or the designation's:
/// docs/MODEL.md section 5), for the log.
fn per_wheel_values(given: &ModelParameters, resolved: &ModelParameters) -> String {
    let source = |was_given: bool| if was_given { "given" } else { "from the designation" };
    let d = &given.dressing;
    let d_b_source = match (d.bond_fracture_depth, d.measured_grain_density) {
        (Some(_), _) => "given",
        (None, Some(_)) => "from GdynMeasured by Eq. 3",
        (None, None) => "from the designation",
    };
    let rule = grinding_contact::wheel_defaults::designation_defaults(&given.wheel, &given.dressing)
        .map(|defaults| match defaults.case {
            Some(case) => format!("the designation's values are those of validation case {case}"),
            None => "the designation's values come from the rule of the two paper wheels (docs/MODEL.md section 5): \
                     give GdynMeasured (or d_b), rho_s and L when they are known"
                .to_string(),
        })
        .unwrap_or_default();
    format!(
        "per-wheel values: d_b = {:e} m ({d_b_source}), rho_s = {:e} m ({}), L = {:e} m ({}), rho_wheel = {} ({}); {rule}",
        resolved.dressing.bond_fracture_depth.unwrap_or(0.0),
        resolved.contact.sharpness_radius.unwrap_or(0.0),
        source(given.contact.sharpness_radius.is_some()),
        resolved.process.grit_spacing.unwrap_or(0.0),
        source(given.process.grit_spacing.is_some()),
        resolved.wheel.density.map_or("estimated from V_g".to_string(), |rho| format!("{rho} kg/m3")),
        source(given.wheel.density.is_some()),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use grinding_contact::Error;

    #[test]
    fn the_start_note_gives_the_standard_error_of_lc_and_the_wheels_for_three_percent() {
        let mut o: ContactOutputs = serde_json::from_value(serde_json::json!({
            "contact_length": 3.0e-3, "contact_length_std": 0.36e-3, "geometric_contact_length": 1.3e-3,
            "effective_depth": 1e-5, "peak_penetration": 7e-6, "peak_penetration_std": 1e-6,
            "deflection_max": 2e-6, "deflection_mean": 1e-6, "contacts_mean": 19.0, "grain_density": 2.4e6,
            "force_mean": 1.2, "force_max": 2.0, "apparent_pressure": 3e6, "contact_stiffness": 1e12,
            "residual": 1e-7, "converged": true, "unconverged_wheels": 0, "tip_overloaded": false,
            "pressure_profile": vec![0.0; grinding_contact::model::PRESSURE_PROFILE_POINTS],
        }))
        .expect("outputs");
        // std 12% of l_c: 6.0% over 4 wheels, (12 / 3)^2 = 16 wheels for 3%.
        let note = standard_error_note(&o, 4, false);
        assert!(note.contains("(6.0 per cent) over 4 wheels;") && note.contains("about 16 wheels"), "{note}");
        assert!(standard_error_note(&o, 4, true).contains("over 4 wheels (the response map's fit"));
        assert!(standard_error_note(&o, 1, false).contains("no standard error"));
        // Unconverged wheels are left out of the means, unless none converged.
        o.unconverged_wheels = 1;
        assert!(standard_error_note(&o, 4, false).contains("over 3 wheels;"));
        o.unconverged_wheels = 4;
        assert!(standard_error_note(&o, 4, false).contains("over 4 wheels, none converged"));
        o.unconverged_wheels = 0;
        // A scatter no ensemble of nWheels can average to 3%.
        o.contact_length_std = 1.0e-3;
        assert!(standard_error_note(&o, 4, false).contains("more than nWheels allows"));
        for bad in [0.0, f64::NAN] {
            o.contact_length = bad;
            assert!(standard_error_note(&o, 4, false).contains("no standard error"));
        }
    }

    #[test]
    fn library_errors_are_traced_to_the_fmu_variable_of_their_field() {
        use grinding_contact::parameters::field;
        let vars = model_description::variables();
        let of = |e: Error| variable_of(&vars, &e);
        assert_eq!(of(field::NORMAL_FORCE.error(-1.0, "0 <= value")), " (FMU variable Fn)");
        assert_eq!(of(field::WHEEL_DIAMETER.error(0.0, "0 < value")), " (FMU variable d_s)");
        let designation = Error::Designation {
            designation: "Q9".into(),
            field: "mesh",
            value: "9".into(),
            allowed: "FEPA F".into(),
        };
        assert_eq!(of(designation), " (FMU variable wheel)");
        assert_eq!(of(field::DRESSER_WIDTH.error(0.0, "0 < value")), " (FMU variable b_d)");
        assert_eq!(of(field::SLICE_WIDTH.error(0.0, "0 < value")), " (FMU variable b_s)");
        assert_eq!(of(field::PACKING_MARGIN.error(0.0, "0.5 <= value")), " (FMU variable packingMargin)");
        assert_eq!(of(field::WHEELS.error(0, "1 <= value")), " (FMU variable nWheels)");
        // A field of the library that no FMU variable sets, and errors about no field.
        assert_eq!(of(Error::out_of_range("forces_n", f64::NAN, "finite")), "");
        assert_eq!(of(Error::Solver("singular".into())), "");
    }

    #[test]
    fn every_parameter_and_load_of_the_table_has_a_field_of_the_library() {
        use grinding_contact::parameters::field;
        let vars = model_description::variables();
        for v in
            vars.iter().filter(|v| v.field.starts_with("ModelParameters.") || v.field.starts_with("Loads."))
        {
            // Enumerations, Booleans and the seed take every value the table allows.
            let checked = field::ALL.iter().any(|f| f.path == v.field);
            let unchecked = [
                "seed",
                "helixShift",
                "fractureRule",
                "useMachineStiffness",
                "cuttingArc",
                "shawFactor",
                "peakDepth",
                "solver",
                "responseMode",
            ];
            assert!(
                checked || unchecked.contains(&v.name.as_str()),
                "{} ({}) has no library field",
                v.name,
                v.field
            );
        }
    }
}
