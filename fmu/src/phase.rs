//! The FMI 2.0 Co-Simulation phases of an instance and the one table of which call is legal
//! in which phase.
//!
//! As the Reference FMUs' `MASK_fmi2...` constants in `fmi2Functions.c`: each call has a bit
//! mask of the phases it may be called in ([`Call::phases`]); [`crate::fmi2`] checks it before
//! anything else, and a call in another phase gets fmi2Error and a message and changes
//! nothing. fmi2Instantiate (no instance yet), fmi2FreeInstance (legal in every phase),
//! fmi2GetTypesPlatform and fmi2GetVersion (no instance) are not in the table.

use serde::{Deserialize, Serialize};

/// The FMI phases of a Co-Simulation instance (FMI 2.0, Fig. 9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    /// After fmi2Instantiate.
    Instantiated,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode,
    /// Ready for fmi2DoStep.
    StepComplete,
    /// After fmi2Terminate.
    Terminated,
    /// After a panic or an inconsistency: only Get, state restore, Reset and Free remain.
    Error,
}

/// Bits of the phase masks.
pub mod mask {
    /// fmi2Instantiated.
    pub const INSTANTIATED: u32 = 1 << 0;
    /// Initialization mode.
    pub const INIT: u32 = 1 << 1;
    /// Step complete.
    pub const STEP_COMPLETE: u32 = 1 << 2;
    /// Terminated.
    pub const TERMINATED: u32 = 1 << 3;
    /// Error.
    pub const ERROR: u32 = 1 << 4;
    /// Every phase of a live instance.
    pub const ANY: u32 = INSTANTIATED | INIT | STEP_COMPLETE | TERMINATED | ERROR;
    /// Phases in which variables can be read.
    pub const GET: u32 = INIT | STEP_COMPLETE | TERMINATED | ERROR;
    /// Phases in which variables can be set (each variable restricts further).
    pub const SET: u32 = INSTANTIATED | INIT | STEP_COMPLETE;
    /// Phases after initialisation: output derivatives and the status of a step exist.
    pub const AFTER_INIT: u32 = STEP_COMPLETE | TERMINATED | ERROR;
    /// A phase that never occurs (fmi2CancelStep needs a step in progress).
    pub const NEVER: u32 = 0;
}

impl Phase {
    /// The mask bit of the phase.
    pub fn bit(self) -> u32 {
        match self {
            Phase::Instantiated => mask::INSTANTIATED,
            Phase::InitializationMode => mask::INIT,
            Phase::StepComplete => mask::STEP_COMPLETE,
            Phase::Terminated => mask::TERMINATED,
            Phase::Error => mask::ERROR,
        }
    }

    /// Whether `call` is legal in this phase.
    pub fn allows(self, call: Call) -> bool {
        call.phases() & self.bit() != 0
    }
}

/// The FMI calls on a live instance that are checked against the phase: `DoStep` is
/// fmi2DoStep, and so on ([`Call::name`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

impl Call {
    /// The table: the C name of each call and the phases it is legal in.
    const fn entry(self) -> (&'static str, u32) {
        use mask::*;
        match self {
            Call::SetDebugLogging => ("fmi2SetDebugLogging", ANY),
            Call::SetupExperiment => ("fmi2SetupExperiment", INSTANTIATED),
            Call::EnterInitializationMode => ("fmi2EnterInitializationMode", INSTANTIATED),
            Call::ExitInitializationMode => ("fmi2ExitInitializationMode", INIT),
            Call::Terminate => ("fmi2Terminate", STEP_COMPLETE),
            Call::Reset => ("fmi2Reset", ANY),
            Call::GetReal => ("fmi2GetReal", GET),
            Call::GetInteger => ("fmi2GetInteger", GET),
            Call::GetBoolean => ("fmi2GetBoolean", GET),
            Call::GetString => ("fmi2GetString", GET),
            Call::SetReal => ("fmi2SetReal", SET),
            Call::SetInteger => ("fmi2SetInteger", SET),
            Call::SetBoolean => ("fmi2SetBoolean", SET),
            Call::SetString => ("fmi2SetString", SET),
            Call::GetFMUstate => ("fmi2GetFMUstate", ANY),
            Call::SetFMUstate => ("fmi2SetFMUstate", ANY),
            Call::FreeFMUstate => ("fmi2FreeFMUstate", ANY),
            Call::SerializedFMUstateSize => ("fmi2SerializedFMUstateSize", ANY),
            Call::SerializeFMUstate => ("fmi2SerializeFMUstate", ANY),
            Call::DeSerializeFMUstate => ("fmi2DeSerializeFMUstate", ANY),
            Call::GetDirectionalDerivative => ("fmi2GetDirectionalDerivative", GET),
            Call::SetRealInputDerivatives => ("fmi2SetRealInputDerivatives", SET),
            // FMI 2.0 allows it after initialisation only (no derivatives exist before a step).
            Call::GetRealOutputDerivatives => ("fmi2GetRealOutputDerivatives", AFTER_INIT),
            Call::DoStep => ("fmi2DoStep", STEP_COMPLETE),
            // Steps never run asynchronously, so there is never a step to cancel.
            Call::CancelStep => ("fmi2CancelStep", NEVER),
            Call::GetStatus => ("fmi2GetStatus", AFTER_INIT),
            Call::GetRealStatus => ("fmi2GetRealStatus", AFTER_INIT),
            Call::GetIntegerStatus => ("fmi2GetIntegerStatus", AFTER_INIT),
            Call::GetBooleanStatus => ("fmi2GetBooleanStatus", AFTER_INIT),
            Call::GetStringStatus => ("fmi2GetStringStatus", AFTER_INIT),
        }
    }

    /// The C name of the call (`fmi2DoStep`), for messages.
    pub const fn name(self) -> &'static str {
        self.entry().0
    }

    /// The mask of the phases the call is legal in.
    pub const fn phases(self) -> u32 {
        self.entry().1
    }
}
