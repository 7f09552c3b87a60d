//! Why a simulation could not start, or stopped outside the FMU's own failures, and why a CSV
//! of signals was refused.

use std::path::PathBuf;

use crate::fmu::{FmuError, UnsupportedType, ValueError, VariableType};

/// What an integer input must be.
fn integer_kind(ty: VariableType) -> String {
    match ty {
        VariableType::Integer | VariableType::Enumeration | VariableType::Boolean => {
            "a 32-bit integer".to_owned()
        }
        ty => format!("a number whose integer part fits in {ty}"),
    }
}

/// Bad options or input, found before the FMU ran, or a rule of fmpy's loop the FMU broke.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    /// The start or stop time is NaN or infinite.
    #[error("the start time {start} and stop time {stop} must be finite")]
    NotFinite {
        /// The start time.
        start: f64,
        /// The stop time.
        stop: f64,
    },
    /// The stop time is before the start time.
    #[error("the stop time {stop} is before the start time {start}")]
    StopBeforeStart {
        /// The start time.
        start: f64,
        /// The stop time.
        stop: f64,
    },
    /// The output interval is not positive and finite.
    #[error("the output interval {0} must be positive and finite")]
    OutputInterval(f64),
    /// A start value for a variable the model does not have.
    #[error("--start-value {name}={text}: the model {model:?} has no variable {name:?}")]
    NoStartVariable {
        /// The variable's name.
        name: String,
        /// The value given.
        text: String,
        /// The model's name.
        model: String,
    },
    /// A start value that is not of its variable's type.
    #[error("--start-value {name}={text}: {error}")]
    StartValue {
        /// The variable's name.
        name: String,
        /// The value given.
        text: String,
        /// Why it does not parse.
        error: ValueError,
    },
    /// Start values the FMU did not let the loop set (fmpy's rule).
    #[error("the start values for the following variables could not be set: {}", .0.join(", "))]
    StartValuesNotSet(Vec<String>),
    /// An input column of a type this importer does not write.
    #[error("the input column {column:?}: {error}")]
    InputUnsupported {
        /// The column's name.
        column: String,
        /// The variable's type.
        error: UnsupportedType,
    },
    /// An input column for a variable of a type a CSV cannot set.
    #[error("the input column {column:?} {why}")]
    InputType {
        /// The column's name.
        column: String,
        /// Why ("is a String variable; a CSV input cannot set it", ...).
        why: &'static str,
    },
    /// An integer or Boolean input whose value its C type cannot hold.
    #[error("the input column {column:?} at time {time}: {value} is not {}", integer_kind(*ty))]
    InputNotInteger {
        /// The column's name.
        column: String,
        /// The row's time.
        time: f64,
        /// The value.
        value: f64,
        /// The variable's type (Integer and Boolean are C int, Int8 ... UInt64 their own).
        ty: VariableType,
    },
    /// An output variable the model does not have.
    #[error("the model {model:?} has no variable {name:?} to record")]
    NoOutputVariable {
        /// The name asked for.
        name: String,
        /// The model's name.
        model: String,
    },
    /// An output variable of a type this importer does not read.
    #[error("{0} (it cannot be recorded)")]
    OutputUnsupported(UnsupportedType),
    /// An FMI 3.0 FMU returned early from `fmi3DoStep` though early return was not allowed.
    #[error("the FMU returned early from fmi3DoStep but early return is not allowed")]
    EarlyReturn,
    /// An FMI 2.0 FMU discarded a step without reporting `fmi2Terminated`.
    #[error("{0}\nThe FMU discarded the step without reporting fmi2Terminated; fmpy would retry it forever")]
    DiscardedForever(Box<FmuError>),
}

/// A CSV file of signals that cannot be read or breaks a rule of the format.
#[derive(Debug, thiserror::Error)]
pub enum SignalsError {
    /// The file cannot be read.
    #[error("{}: {error}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
    /// The file's text breaks a rule.
    #[error("{}: {error}", path.display())]
    InFile {
        /// The file.
        path: PathBuf,
        /// The rule it breaks.
        error: Box<SignalsError>,
    },
    /// No lines at all.
    #[error("the file is empty")]
    Empty,
    /// A header but no rows.
    #[error("the file has a header but no rows")]
    NoRows,
    /// An empty column name in the header.
    #[error("line 1: an empty column name in {header:?}")]
    EmptyName {
        /// The header line.
        header: String,
    },
    /// Two columns of one name.
    #[error("line 1: the column {0:?} appears twice")]
    DuplicateColumn(String),
    /// A cell that is not a number.
    #[error("line {line}, column {column:?}: {cell:?} is not a number")]
    NotANumber {
        /// The line, counting from 1.
        line: usize,
        /// The column's name.
        column: String,
        /// The cell's text.
        cell: String,
    },
    /// A time that is NaN.
    #[error("line {0}: the time is NaN")]
    NanTime(usize),
    /// A time before the previous row's.
    #[error("line {line}: the time {cell} is before the previous row's")]
    TimeDecreases {
        /// The line, counting from 1.
        line: usize,
        /// The time's text.
        cell: String,
    },
    /// A row with a number of cells other than the header's.
    #[error("line {line}: {values} values for {columns} columns")]
    RowLength {
        /// The line, counting from 1.
        line: usize,
        /// The row's number of values.
        values: usize,
        /// The header's number of columns.
        columns: usize,
    },
}
