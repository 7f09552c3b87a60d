//! The state machine of FMI 3.0 co-simulation (section 4.2 of the standard) as the frame
//! implements it, declared once: which call is legal in which state ([`Call3::allowed`]).
//!
//! An FMU of the frame declares no event mode (`hasEventMode="false"`), no early return, no
//! intermediate update, no clocks and no structural parameters, so of the standard's states
//! only Instantiated, Initialization Mode, Step Mode, Terminated and the error and fatal
//! states are entered (and Step Mode after a discarded step, from which the importer can
//! only read, save or restore a state, terminate, reset or free); Event Mode, Configuration
//! Mode, Reconfiguration Mode, Intermediate Update Mode and Clock Activation Mode never are,
//! and the calls that only those states allow are refused in every state. The states are
//! those of the FMI 2.0 table's [`MachineState`] (FMI 2.0's Step Complete is FMI 3.0's Step
//! Mode): one instance type serves both versions, and an FMU state saved by either restores
//! the same state.

pub use crate::machine::MachineState;
use crate::machine::{ANY, ERROR, FAILED, FATAL, INIT, INSTANTIATED, NONE, STEP, TERMINATED};

/// The FMI 3.0 name of a state.
pub fn state_name(state: MachineState) -> &'static str {
    match state {
        MachineState::Instantiated => "Instantiated",
        MachineState::InitializationMode => "Initialization Mode",
        MachineState::StepComplete => "Step Mode",
        MachineState::Terminated => "Terminated",
        MachineState::Error => "the error state",
        MachineState::StepFailed => "Step Mode after a discarded step",
        MachineState::Fatal => "the fatal state",
    }
}

/// Every exported fmi3 call that takes an instance. The typed getters and setters of the
/// types the frame has no variables of are one call each ([`Call3::GetOther`] and
/// [`Call3::SetOther`], named by the caller).
///
/// Each other variant is the function `fmi3<Variant>`.
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call3 {
    SetDebugLogging,
    FreeInstance,
    EnterInitializationMode,
    ExitInitializationMode,
    EnterEventMode,
    Terminate,
    Reset,
    GetFloat64,
    GetInt32,
    GetBoolean,
    GetString,
    GetOther(&'static str),
    SetFloat64,
    SetInt32,
    SetBoolean,
    SetString,
    SetOther(&'static str),
    GetClock,
    SetClock,
    GetNumberOfVariableDependencies,
    GetVariableDependencies,
    GetFMUState,
    SetFMUState,
    FreeFMUState,
    SerializedFMUStateSize,
    SerializeFMUState,
    DeserializeFMUState,
    GetDirectionalDerivative,
    GetAdjointDerivative,
    EnterConfigurationMode,
    ExitConfigurationMode,
    /// The clock interval and shift functions (named by the caller).
    ClockTiming(&'static str),
    EvaluateDiscreteStates,
    UpdateDiscreteStates,
    EnterStepMode,
    GetOutputDerivatives,
    DoStep,
    /// A function of model exchange or scheduled execution (named by the caller), which this
    /// co-simulation-only FMU exports because importers resolve every fmi3 symbol.
    OtherInterface(&'static str),
}

impl Call3 {
    /// The mask of states in which the call is legal: the one table of the state machine.
    pub fn allowed(self) -> u8 {
        use Call3::*;
        match self {
            // fmi3FreeInstance is legal even after fmi3Fatal (to release the memory).
            FreeInstance => ANY | FATAL,
            SetDebugLogging | Reset => ANY,
            EnterInitializationMode => INSTANTIATED,
            ExitInitializationMode => INIT,
            Terminate => STEP | FAILED,
            GetFloat64 | GetInt32 | GetBoolean | GetString | GetOther(_) => {
                INIT | STEP | TERMINATED | ERROR | FAILED
            }
            SetFloat64 | SetInt32 | SetBoolean | SetString | SetOther(_) => {
                INSTANTIATED | INIT | STEP
            }
            GetFMUState | SetFMUState | FreeFMUState => ANY,
            SerializedFMUStateSize | SerializeFMUState | DeserializeFMUState => ANY,
            // Answered (with an error: the FMU declares no dependencies or derivatives) where
            // the standard allows asking.
            GetNumberOfVariableDependencies | GetVariableDependencies => {
                INIT | STEP | TERMINATED | ERROR | FAILED
            }
            GetDirectionalDerivative | GetAdjointDerivative => {
                INIT | STEP | TERMINATED | ERROR | FAILED
            }
            GetOutputDerivatives => STEP | TERMINATED | ERROR | FAILED,
            DoStep => STEP,
            // Event Mode (hasEventMode="false"), Configuration Mode (no structural
            // parameters), clocks (none): never entered, never legal.
            EnterEventMode | EnterStepMode | EvaluateDiscreteStates | UpdateDiscreteStates => NONE,
            EnterConfigurationMode | ExitConfigurationMode => NONE,
            GetClock | SetClock | ClockTiming(_) => NONE,
            // Refused in the body, whatever the state, saying why.
            OtherInterface(_) => ANY,
        }
    }

    /// Whether the FMI 3.0 state machine allows the call in `state`.
    pub fn is_allowed_in(self, state: MachineState) -> bool {
        self.allowed() & state.bit() != 0
    }

    /// The names of the states in which the call is legal, for the log.
    pub fn allowed_state_names(self) -> Vec<&'static str> {
        MachineState::ALL
            .into_iter()
            .filter(|s| self.is_allowed_in(*s))
            .map(state_name)
            .collect()
    }

    /// The exported symbol's name.
    pub fn name(self) -> &'static str {
        use Call3::*;
        match self {
            SetDebugLogging => "fmi3SetDebugLogging",
            FreeInstance => "fmi3FreeInstance",
            EnterInitializationMode => "fmi3EnterInitializationMode",
            ExitInitializationMode => "fmi3ExitInitializationMode",
            EnterEventMode => "fmi3EnterEventMode",
            Terminate => "fmi3Terminate",
            Reset => "fmi3Reset",
            GetFloat64 => "fmi3GetFloat64",
            GetInt32 => "fmi3GetInt32",
            GetBoolean => "fmi3GetBoolean",
            GetString => "fmi3GetString",
            SetString => "fmi3SetString",
            SetFloat64 => "fmi3SetFloat64",
            SetInt32 => "fmi3SetInt32",
            SetBoolean => "fmi3SetBoolean",
            GetOther(name) | SetOther(name) | ClockTiming(name) | OtherInterface(name) => name,
            GetClock => "fmi3GetClock",
            SetClock => "fmi3SetClock",
            GetNumberOfVariableDependencies => "fmi3GetNumberOfVariableDependencies",
            GetVariableDependencies => "fmi3GetVariableDependencies",
            GetFMUState => "fmi3GetFMUState",
            SetFMUState => "fmi3SetFMUState",
            FreeFMUState => "fmi3FreeFMUState",
            SerializedFMUStateSize => "fmi3SerializedFMUStateSize",
            SerializeFMUState => "fmi3SerializeFMUState",
            DeserializeFMUState => "fmi3DeserializeFMUState",
            GetDirectionalDerivative => "fmi3GetDirectionalDerivative",
            GetAdjointDerivative => "fmi3GetAdjointDerivative",
            EnterConfigurationMode => "fmi3EnterConfigurationMode",
            ExitConfigurationMode => "fmi3ExitConfigurationMode",
            EvaluateDiscreteStates => "fmi3EvaluateDiscreteStates",
            UpdateDiscreteStates => "fmi3UpdateDiscreteStates",
            EnterStepMode => "fmi3EnterStepMode",
            GetOutputDerivatives => "fmi3GetOutputDerivatives",
            DoStep => "fmi3DoStep",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_follows_the_standard() {
        use MachineState as S;
        assert!(Call3::EnterInitializationMode.is_allowed_in(S::Instantiated));
        assert!(!Call3::EnterInitializationMode.is_allowed_in(S::StepComplete));
        assert!(Call3::DoStep.is_allowed_in(S::StepComplete));
        for s in [
            S::Instantiated,
            S::InitializationMode,
            S::Terminated,
            S::Error,
            S::StepFailed,
            S::Fatal,
        ] {
            assert!(!Call3::DoStep.is_allowed_in(s), "{s:?}");
        }
        // Without event mode there is no state in which these are legal.
        for call in [
            Call3::EnterEventMode,
            Call3::EnterStepMode,
            Call3::UpdateDiscreteStates,
            Call3::GetClock,
        ] {
            assert!(call.allowed_state_names().is_empty(), "{call:?}");
        }
        assert_eq!(
            Call3::Terminate.allowed_state_names(),
            vec!["Step Mode", "Step Mode after a discarded step"]
        );
    }
}
