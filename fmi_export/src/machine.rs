//! The state machine of FMI 2.0 co-simulation (section 4.2.4 of the standard), declared
//! once: which call is legal in which state ([`Call::allowed`]).
//!
//! fmi2DoStep is synchronous and never returns fmi2Pending, so the states stepInProgress and
//! stepCanceled are never entered and do not appear here. A call refused for an argument
//! (bad value reference, NaN, wrong time) has no effect and leaves the state as it was; a
//! failure of the model (a panic caught at the export, a step the model reports as failed)
//! moves the instance to `Error`, from which only the getters, the FMU-state functions,
//! fmi2Reset and fmi2FreeInstance lead on; a fatal one to `Fatal`, from which only
//! fmi2FreeInstance does; a discarded step to `StepFailed`.

/// The states an instance can be in: FMI 2.0's co-simulation states by their names
/// (section 4.2.4), which FMI 3.0's map onto.
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MachineState {
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
    StepFailed,
    Fatal,
}

impl MachineState {
    /// Every state.
    pub const ALL: [MachineState; 7] = [
        Self::Instantiated,
        Self::InitializationMode,
        Self::StepComplete,
        Self::Terminated,
        Self::Error,
        Self::StepFailed,
        Self::Fatal,
    ];

    /// The state's bit in a mask of allowed states.
    pub(crate) fn bit(self) -> u8 {
        match self {
            Self::Instantiated => INSTANTIATED,
            Self::InitializationMode => INIT,
            Self::StepComplete => STEP,
            Self::Terminated => TERMINATED,
            Self::Error => ERROR,
            Self::StepFailed => FAILED,
            Self::Fatal => FATAL,
        }
    }

    /// The standard's name of the state.
    pub fn name(self) -> &'static str {
        match self {
            Self::Instantiated => "instantiated",
            Self::InitializationMode => "initializationMode",
            Self::StepComplete => "stepComplete",
            Self::Terminated => "terminated",
            Self::Error => "error",
            Self::StepFailed => "stepFailed",
            Self::Fatal => "fatal",
        }
    }

    /// Code used in serialized FMU states.
    pub fn code(self) -> u8 {
        self.bit()
    }

    /// The state of a code written by [`MachineState::code`], if any.
    pub fn from_code(code: u8) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.code() == code)
    }
}

/// Every exported call that takes an instance: each variant is the function `fmi2<Variant>`.
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    FreeInstance,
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

// The states as bits of a mask (the FMI 3.0 table uses the same).
pub(crate) const INSTANTIATED: u8 = 1;
pub(crate) const INIT: u8 = 2;
pub(crate) const STEP: u8 = 4;
pub(crate) const TERMINATED: u8 = 8;
pub(crate) const ERROR: u8 = 16;
pub(crate) const FAILED: u8 = 32;
/// Every state but fatal.
pub(crate) const ANY: u8 = INSTANTIATED | INIT | STEP | TERMINATED | ERROR | FAILED;
pub(crate) const FATAL: u8 = 64;
pub(crate) const NONE: u8 = 0;

impl Call {
    /// The mask of states in which the call is legal: the one table of the state machine.
    pub fn allowed(self) -> u8 {
        use Call::*;
        match self {
            // fmi2FreeInstance is legal even after fmi2Fatal (to release the memory).
            FreeInstance => ANY | FATAL,
            SetDebugLogging | Reset => ANY,
            SetupExperiment | EnterInitializationMode => INSTANTIATED,
            ExitInitializationMode => INIT,
            Terminate => STEP | FAILED,
            GetReal | GetInteger | GetBoolean | GetString => {
                INIT | STEP | TERMINATED | ERROR | FAILED
            }
            SetReal | SetInteger | SetBoolean | SetString => INSTANTIATED | INIT | STEP,
            GetFMUstate | SetFMUstate | FreeFMUstate => ANY,
            SerializedFMUstateSize | SerializeFMUstate | DeSerializeFMUstate => ANY,
            GetDirectionalDerivative => INIT | STEP | TERMINATED | ERROR | FAILED,
            SetRealInputDerivatives => INSTANTIATED | INIT | STEP,
            GetRealOutputDerivatives => STEP | TERMINATED | ERROR | FAILED,
            DoStep => STEP,
            // Only during an asynchronous step, which no FMU of the frame runs.
            CancelStep => NONE,
            GetStatus | GetRealStatus | GetIntegerStatus | GetBooleanStatus | GetStringStatus => {
                STEP | TERMINATED | FAILED
            }
        }
    }

    /// Whether the state machine allows the call in `state`.
    pub fn is_allowed_in(self, state: MachineState) -> bool {
        self.allowed() & state.bit() != 0
    }

    /// The names of the states in which the call is legal, for the log.
    pub fn allowed_state_names(self) -> Vec<&'static str> {
        MachineState::ALL
            .into_iter()
            .filter(|s| self.is_allowed_in(*s))
            .map(MachineState::name)
            .collect()
    }

    /// The exported symbol's name.
    pub fn name(self) -> &'static str {
        use Call::*;
        match self {
            SetDebugLogging => "fmi2SetDebugLogging",
            FreeInstance => "fmi2FreeInstance",
            SetupExperiment => "fmi2SetupExperiment",
            EnterInitializationMode => "fmi2EnterInitializationMode",
            ExitInitializationMode => "fmi2ExitInitializationMode",
            Terminate => "fmi2Terminate",
            Reset => "fmi2Reset",
            GetReal => "fmi2GetReal",
            GetInteger => "fmi2GetInteger",
            GetBoolean => "fmi2GetBoolean",
            GetString => "fmi2GetString",
            SetReal => "fmi2SetReal",
            SetInteger => "fmi2SetInteger",
            SetBoolean => "fmi2SetBoolean",
            SetString => "fmi2SetString",
            GetFMUstate => "fmi2GetFMUstate",
            SetFMUstate => "fmi2SetFMUstate",
            FreeFMUstate => "fmi2FreeFMUstate",
            SerializedFMUstateSize => "fmi2SerializedFMUstateSize",
            SerializeFMUstate => "fmi2SerializeFMUstate",
            DeSerializeFMUstate => "fmi2DeSerializeFMUstate",
            GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            DoStep => "fmi2DoStep",
            CancelStep => "fmi2CancelStep",
            GetStatus => "fmi2GetStatus",
            GetRealStatus => "fmi2GetRealStatus",
            GetIntegerStatus => "fmi2GetIntegerStatus",
            GetBooleanStatus => "fmi2GetBooleanStatus",
            GetStringStatus => "fmi2GetStringStatus",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn do_step_only_after_initialization() {
        assert!(!Call::DoStep.is_allowed_in(MachineState::Instantiated));
        assert!(!Call::DoStep.is_allowed_in(MachineState::InitializationMode));
        assert!(Call::DoStep.is_allowed_in(MachineState::StepComplete));
        assert!(!Call::DoStep.is_allowed_in(MachineState::Terminated));
        assert!(!Call::DoStep.is_allowed_in(MachineState::Error));
    }

    #[test]
    fn state_codes_round_trip() {
        for s in MachineState::ALL {
            assert_eq!(MachineState::from_code(s.code()), Some(s));
        }
        assert_eq!(MachineState::from_code(3), None);
    }
}
