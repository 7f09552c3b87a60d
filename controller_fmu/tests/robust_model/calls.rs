//! The co-simulation state machine of FMI 2.0 (section 4.2.4) as the model knows it: which
//! call is legal in which state, written from the standard independently of the FMU's table.

/// The states of FMI 2.0 co-simulation this FMU enters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum St {
    Instantiated,
    Init,
    Step,
    Terminated,
    Error,
}

/// Every call that takes an instance, for the legality table and the log check.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    SetupExperiment,
    EnterInit,
    ExitInit,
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
    GetState,
    SetState,
    FreeState,
    StateSize,
    Serialize,
    Deserialize,
    DirectionalDerivative,
    SetInputDerivatives,
    GetOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

impl Call {
    pub fn name(self) -> &'static str {
        use Call::*;
        match self {
            SetDebugLogging => "fmi2SetDebugLogging",
            SetupExperiment => "fmi2SetupExperiment",
            EnterInit => "fmi2EnterInitializationMode",
            ExitInit => "fmi2ExitInitializationMode",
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
            GetState => "fmi2GetFMUstate",
            SetState => "fmi2SetFMUstate",
            FreeState => "fmi2FreeFMUstate",
            StateSize => "fmi2SerializedFMUstateSize",
            Serialize => "fmi2SerializeFMUstate",
            Deserialize => "fmi2DeSerializeFMUstate",
            DirectionalDerivative => "fmi2GetDirectionalDerivative",
            SetInputDerivatives => "fmi2SetRealInputDerivatives",
            GetOutputDerivatives => "fmi2GetRealOutputDerivatives",
            DoStep => "fmi2DoStep",
            CancelStep => "fmi2CancelStep",
            GetStatus => "fmi2GetStatus",
            GetRealStatus => "fmi2GetRealStatus",
            GetIntegerStatus => "fmi2GetIntegerStatus",
            GetBooleanStatus => "fmi2GetBooleanStatus",
            GetStringStatus => "fmi2GetStringStatus",
        }
    }

    /// The standard's table (FMI 2.0, 4.2.4), restricted to the states this FMU enters
    /// (no asynchronous steps: stepInProgress, stepFailed, stepCanceled never occur).
    pub fn legal(self, s: St) -> bool {
        use Call::*;
        use St::*;
        match self {
            SetDebugLogging | Reset | GetState | SetState | FreeState | StateSize | Serialize
            | Deserialize => true,
            SetupExperiment | EnterInit => s == Instantiated,
            ExitInit => s == Init,
            Terminate | DoStep => s == Step,
            GetReal | GetInteger | GetBoolean | GetString | DirectionalDerivative => {
                matches!(s, Init | Step | Terminated | Error)
            }
            SetReal | SetInteger | SetBoolean | SetString | SetInputDerivatives => {
                matches!(s, Instantiated | Init | Step)
            }
            GetOutputDerivatives => matches!(s, Step | Terminated | Error),
            CancelStep => false,
            GetStatus | GetRealStatus | GetIntegerStatus | GetBooleanStatus | GetStringStatus => {
                matches!(s, Step | Terminated)
            }
        }
    }
}
