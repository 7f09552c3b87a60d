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
    Archive {
        /// The FMU file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },

    /// `modelDescription.xml` is not well-formed or breaks a rule of FMI 2.0.
    #[error("{}: modelDescription.xml: {error}", path.display())]
    ModelDescription {
        /// The FMU file.
        path: PathBuf,
        /// Where and what.
        error: Box<ModelDescriptionError>,
    },

    /// The platform binary is missing or cannot be loaded.
    #[error("{}: {library}: {message}", path.display())]
    Library {
        /// The FMU file.
        path: PathBuf,
        /// The binary's path inside the archive.
        library: String,
        /// The loader's message.
        message: String,
    },

    /// The binary lacks fmi2 functions.
    #[error("{}: {library} does not export {}", path.display(), symbols.join(", "))]
    MissingSymbols {
        /// The FMU file.
        path: PathBuf,
        /// The binary's path inside the archive.
        library: String,
        /// The functions it lacks.
        symbols: Vec<&'static str>,
    },

    /// `fmi2Instantiate` (or `fmi3InstantiateCoSimulation`) returned NULL.
    #[error("{}: {call} of instance {instance:?} returned NULL{}", path.display(), log_suffix(log))]
    Instantiate {
        /// The FMU file.
        path: PathBuf,
        /// The instantiate function called.
        call: &'static str,
        /// The instance name asked for.
        instance: String,
        /// What the FMU logged during the call.
        log: Vec<LogMessage>,
    },

    /// An fmi2 (fmi3) call returned a status above fmi2Warning (fmi3Warning). The status is
    /// kept as an `fmi2Status`: both enums number OK, Warning, Discard, Error, Fatal alike.
    #[error("{call} of instance {instance:?} failed with {}{}", status_text(call, *status), log_suffix(log))]
    Call {
        /// The function called.
        call: &'static str,
        /// The instance's name.
        instance: String,
        /// The status it returned.
        status: fmi2Status,
        /// What the FMU logged during the call.
        log: Vec<LogMessage>,
    },

    /// The caller asked for something the API cannot do (mismatched slice lengths, a
    /// string with a NUL, a state of another instance, an unknown variable name).
    #[error("instance {instance:?}: {message}")]
    Usage {
        /// The instance's name.
        instance: String,
        /// What was asked that cannot be done.
        message: String,
    },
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
