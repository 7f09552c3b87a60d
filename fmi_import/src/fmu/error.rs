//! Errors of the importer. Each names the FMU file or the instance and the fmi2 call, and a
//! failed call carries what the FMU logged during it.

use std::path::PathBuf;

use fmi::fmi2Status;

use super::logger::{status_name, LogMessage};
use super::model_description::ModelDescriptionError;

/// Everything that can go wrong opening an FMU or calling it.
#[derive(Debug, thiserror::Error)]
pub enum FmuError {
    /// The archive cannot be read or unpacked: missing file, not a zip, an entry escaping
    /// the directory, no `modelDescription.xml`.
    #[error("{}: {message}", path.display())]
    Archive { path: PathBuf, message: String },

    /// `modelDescription.xml` is not well-formed or breaks a rule of FMI 2.0.
    #[error("{}: modelDescription.xml: {error}", path.display())]
    ModelDescription {
        path: PathBuf,
        error: Box<ModelDescriptionError>,
    },

    /// The platform binary is missing or cannot be loaded.
    #[error("{}: {library}: {message}", path.display())]
    Library {
        path: PathBuf,
        library: String,
        message: String,
    },

    /// The binary lacks fmi2 functions.
    #[error("{}: {library} does not export {}", path.display(), symbols.join(", "))]
    MissingSymbols {
        path: PathBuf,
        library: String,
        symbols: Vec<&'static str>,
    },

    /// `fmi2Instantiate` (or `fmi3InstantiateCoSimulation`) returned NULL.
    #[error("{}: {call} of instance {instance:?} returned NULL{}", path.display(), log_suffix(log))]
    Instantiate {
        path: PathBuf,
        call: &'static str,
        instance: String,
        log: Vec<LogMessage>,
    },

    /// An fmi2 (fmi3) call returned a status above fmi2Warning (fmi3Warning). The status is
    /// kept as an `fmi2Status`: both enums number OK, Warning, Discard, Error, Fatal alike.
    #[error("{call} of instance {instance:?} failed with {}{}", status_text(call, *status), log_suffix(log))]
    Call {
        call: &'static str,
        instance: String,
        status: fmi2Status,
        log: Vec<LogMessage>,
    },

    /// The caller asked for something the API cannot do (mismatched slice lengths, a
    /// string with a NUL, a state of another instance, an unknown variable name).
    #[error("instance {instance:?}: {message}")]
    Usage { instance: String, message: String },
}

impl FmuError {
    /// The fmi2 status of a failed call, `None` for errors that are not a call's.
    pub fn status(&self) -> Option<fmi2Status> {
        match self {
            FmuError::Call { status, .. } => Some(*status),
            _ => None,
        }
    }

    /// What the FMU logged during the failed call or instantiation.
    pub fn log(&self) -> &[LogMessage] {
        match self {
            FmuError::Call { log, .. } | FmuError::Instantiate { log, .. } => log,
            _ => &[],
        }
    }
}

/// The name of a call's status in the call's own version (`fmi3Error` for an fmi3 call).
fn status_text(call: &str, status: fmi2Status) -> String {
    if call.starts_with("fmi3") {
        crate::fmu::logger::status_name3(status)
    } else {
        status_name(status)
    }
}

fn log_suffix(log: &[LogMessage]) -> String {
    if log.is_empty() {
        " (the FMU logged nothing)".to_owned()
    } else {
        let lines: Vec<String> = log.iter().map(|m| format!("  {m}")).collect();
        format!("; the FMU logged:\n{}", lines.join("\n"))
    }
}
