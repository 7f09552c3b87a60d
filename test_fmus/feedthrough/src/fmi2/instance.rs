//! One FMU instance: the model, the state of the FMI 2.0 co-simulation state machine, the
//! copied callbacks and the logger. Which call is legal in which state is one table,
//! [`allowed_states`], checked once on entry by [`crate::fmi2`]'s entry helper.

use std::ffi::CString;

use fmi::{fmi2CallbackFunctions, fmi2Status};

use crate::faults::Faults;
use crate::model::Feedthrough;

/// The states of the co-simulation state machine (FMI 2.0, section 4.2.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    StepComplete = 1 << 2,
    StepFailed = 1 << 3,
    Terminated = 1 << 4,
}

const INSTANTIATED: u8 = State::Instantiated as u8;
const INITIALIZATION_MODE: u8 = State::InitializationMode as u8;
const STEP_COMPLETE: u8 = State::StepComplete as u8;
const STEP_FAILED: u8 = State::StepFailed as u8;
const TERMINATED: u8 = State::Terminated as u8;
const ANY: u8 = INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE | STEP_FAILED | TERMINATED;

/// The states in which `call` is legal, as a bit mask of [`State`]s.
pub fn allowed_states(call: &str) -> u8 {
    match call {
        "fmi2SetupExperiment" | "fmi2EnterInitializationMode" => INSTANTIATED,
        "fmi2ExitInitializationMode" => INITIALIZATION_MODE,
        "fmi2DoStep" => STEP_COMPLETE,
        "fmi2Terminate" => STEP_COMPLETE | STEP_FAILED,
        "fmi2GetReal" | "fmi2GetInteger" | "fmi2GetBoolean" | "fmi2GetString" => {
            INITIALIZATION_MODE | STEP_COMPLETE | STEP_FAILED | TERMINATED
        }
        "fmi2SetReal" | "fmi2SetInteger" | "fmi2SetBoolean" | "fmi2SetString" => {
            INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE
        }
        "fmi2GetStatus"
        | "fmi2GetRealStatus"
        | "fmi2GetIntegerStatus"
        | "fmi2GetBooleanStatus"
        | "fmi2GetStringStatus" => STEP_COMPLETE | STEP_FAILED | TERMINATED,
        // fmi2SetDebugLogging, fmi2Reset, fmi2FreeInstance, the FMU-state functions and the
        // unsupported ones (which refuse in their body).
        _ => ANY,
    }
}

/// A saved FMU state (`fmi2FMUstate` points to one).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Snapshot {
    pub state: State,
    pub time: f64,
    pub terminated: bool,
    pub model: Feedthrough,
}

const MAGIC: &[u8; 4] = b"FT01";

impl Snapshot {
    /// Serialized form: magic, state bit, time, terminated flag, model values.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = MAGIC.to_vec();
        out.push(self.state as u8);
        out.extend_from_slice(&self.time.to_le_bytes());
        out.push(self.terminated as u8);
        out.extend_from_slice(&self.model.to_bytes());
        out
    }

    pub const SERIALIZED_LEN: usize = 4 + 1 + 8 + 1 + Feedthrough::SERIALIZED_LEN;

    pub fn from_bytes(bytes: &[u8]) -> Result<Snapshot, String> {
        if bytes.len() != Self::SERIALIZED_LEN {
            return Err(format!(
                "a serialized state of this FMU has {} bytes, got {}",
                Self::SERIALIZED_LEN,
                bytes.len()
            ));
        }
        if &bytes[..4] != MAGIC {
            return Err("the bytes are not a serialized state of this FMU".into());
        }
        let state = match bytes[4] {
            b if b == INSTANTIATED => State::Instantiated,
            b if b == INITIALIZATION_MODE => State::InitializationMode,
            b if b == STEP_COMPLETE => State::StepComplete,
            b if b == STEP_FAILED => State::StepFailed,
            b if b == TERMINATED => State::Terminated,
            b => return Err(format!("invalid state byte {b}")),
        };
        let time = f64::from_le_bytes(bytes[5..13].try_into().expect("8 bytes"));
        let terminated = match bytes[13] {
            0 => false,
            1 => true,
            b => return Err(format!("invalid terminated byte {b}")),
        };
        let model = Feedthrough::from_bytes(&bytes[14..]).ok_or("invalid model values")?;
        Ok(Snapshot {
            state,
            time,
            terminated,
            model,
        })
    }
}

/// Everything one `fmi2Component` points to.
pub struct Instance {
    pub name: CString,
    pub callbacks: fmi2CallbackFunctions,
    pub logging_on: bool,
    pub state: State,
    pub time: f64,
    /// Set when a step was discarded for good (`fmi2Terminated`).
    pub terminated: bool,
    pub model: Feedthrough,
    pub faults: Faults,
}

impl Instance {
    pub fn new(
        name: CString,
        callbacks: fmi2CallbackFunctions,
        logging_on: bool,
        faults: Faults,
    ) -> Self {
        Instance {
            name,
            callbacks,
            logging_on,
            state: State::Instantiated,
            time: 0.0,
            terminated: false,
            model: Feedthrough::default(),
            faults,
        }
    }

    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            state: self.state,
            time: self.time,
            terminated: self.terminated,
            model: self.model,
        }
    }

    pub fn restore(&mut self, s: &Snapshot) {
        self.state = s.state;
        self.time = s.time;
        self.terminated = s.terminated;
        self.model = s.model;
    }

    /// Is `call` legal now? Logs the illegal call sequence when it is not.
    pub fn check_state(&self, call: &str) -> bool {
        let ok = allowed_states(call) & self.state as u8 != 0;
        if !ok {
            self.error(format!(
                "{call} must not be called in state {:?}",
                self.state
            ));
        }
        ok
    }

    /// Log an error (always shown) and return `fmi2Error`.
    pub fn error(&self, message: impl AsRef<str>) -> fmi2Status {
        log(
            &self.callbacks,
            &self.name,
            fmi2Status::Error,
            "logStatusError",
            message.as_ref(),
        );
        fmi2Status::Error
    }

    /// Log a debug message (only with logging on).
    pub fn debug(&self, message: impl AsRef<str>) {
        if self.logging_on {
            log(
                &self.callbacks,
                &self.name,
                fmi2Status::OK,
                "logEvents",
                message.as_ref(),
            );
        }
    }
}

/// Send one message to the importer's logger, as `"%s"` with the text as its argument.
pub fn log(
    callbacks: &fmi2CallbackFunctions,
    instance: &CString,
    status: fmi2Status,
    category: &str,
    message: &str,
) {
    let Some(logger) = callbacks.logger else {
        return;
    };
    let message = CString::new(message.replace('\0', " ")).expect("NULs replaced");
    let category = CString::new(category).unwrap_or_default();
    // SAFETY: the logger is the importer's fmi2CallbackLogger; every string is NUL-terminated
    // and outlives the call, and the format "%s" consumes exactly the one string argument.
    unsafe {
        logger(
            callbacks.componentEnvironment,
            instance.as_ptr(),
            status,
            category.as_ptr(),
            c"%s".as_ptr(),
            message.as_ptr(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_table_follows_the_standard() {
        assert_eq!(allowed_states("fmi2DoStep"), STEP_COMPLETE);
        assert_eq!(allowed_states("fmi2GetReal") & INSTANTIATED, 0);
        assert_ne!(allowed_states("fmi2SetReal") & INSTANTIATED, 0);
        assert_eq!(allowed_states("fmi2SetReal") & TERMINATED, 0);
        assert_eq!(allowed_states("fmi2Reset"), ANY);
    }

    #[test]
    fn snapshot_bytes_round_trip() {
        let model = Feedthrough {
            discrete_output: 3.25,
            ..Default::default()
        };
        let s = Snapshot {
            state: State::StepComplete,
            time: 0.30000000000000004,
            terminated: false,
            model,
        };
        let bytes = s.to_bytes();
        assert_eq!(bytes.len(), Snapshot::SERIALIZED_LEN);
        assert_eq!(Snapshot::from_bytes(&bytes), Ok(s));
        let mut bad = bytes.clone();
        bad[0] = b'X';
        assert!(Snapshot::from_bytes(&bad).is_err());
        assert!(Snapshot::from_bytes(&bytes[..10]).is_err());
    }
}
