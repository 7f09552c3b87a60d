//! Why the Feedthrough FMU refuses its faults file, its variable table or a saved state: one
//! enum for the crate. The export frame shows the text; a message already holds the errors
//! inside it, so none is also a `source`.

use std::path::PathBuf;

/// An error of the Feedthrough FMU.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A line of `faults.txt` that is not `key = value`.
    #[error("line {line}: expected `key = value`, got {text:?}")]
    FaultSyntax {
        /// The line, from 1.
        line: usize,
        /// The line without its comment.
        text: String,
    },
    /// A `do_step_*_at` key whose value is not a finite time.
    #[error("line {line}: {key} needs a finite time, got {value:?}")]
    FaultTime {
        /// The line, from 1.
        line: usize,
        /// The key.
        key: String,
        /// The value given.
        value: String,
    },
    /// `instantiate = ` anything but `fail`.
    #[error("line {line}: instantiate can only be `fail`, got {value:?}")]
    FaultInstantiate {
        /// The line, from 1.
        line: usize,
        /// The value given.
        value: String,
    },
    /// A key that names no fault.
    #[error("line {line}: unknown key {key:?}")]
    FaultKey {
        /// The line, from 1.
        line: usize,
        /// The key.
        key: String,
    },
    /// `faults.txt` refused (the line's error) or unreadable (the system's).
    #[error("{}: {error}", path.display())]
    FaultsFile {
        /// The file.
        path: PathBuf,
        /// Why.
        error: Box<dyn std::error::Error + Send + Sync>,
    },
    /// `instantiate = fail`: the injected failure of fmi2Instantiate.
    #[error("failing on purpose (instantiate = fail in resources/faults.txt)")]
    InstantiateOnPurpose,
    /// A variable whose value reference does not follow the one before it.
    #[error("{0}: value references must be consecutive")]
    NotConsecutive(&'static str),
    /// The export frame refused the variable table.
    #[error(transparent)]
    Table(#[from] fmi_export::Error),
    /// The model's bytes of a saved state do not read back.
    #[error("invalid model values")]
    State,
}
