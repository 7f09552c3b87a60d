//! The FMI export frame (the Reference FMUs' `fmi2Functions.c` with `model.h` as its
//! contract), for FMI 2.0 and FMI 3.0 co-simulation: every FMU of the project is one
//! [`Model`] plus one line, [`export_fmi2!`], that generates the 34 `extern "C"` `fmi2*`
//! symbols with their plain names; [`export_fmi3!`] adds the `fmi3*` ones to the same
//! library, on the same model, table and instance.
//!
//! - [`model`]: the [`Model`] trait and the plain values it trades in (`f64`, `i32`, `bool`,
//!   text); a model knows nothing of FMI.
//! - [`variables`]: the variable table, the one source of names, value references, types,
//!   causality, variability, start values, units and the GUID.
//! - [`machine`]: the FMI 2.0 co-simulation state machine, one table of allowed states per
//!   call; [`fmi3::machine`] the FMI 3.0 one over the same states.
//! - [`instance`], [`guard`], [`logger`], [`state`]: one instance (either version's), the
//!   call guard (panics caught, statuses escalated), the logger, FMU states and their bytes.
//! - [`fmi2`], [`fmi3`]: the generic bodies of each version's functions and its
//!   `modelDescription.xml`.
//! - [`resources`]: the `fmuResourceLocation` URI and small `key = value` files in it.
//! - [`package`]: the `.fmu` archive and building a cdylib for it.
//!
//! Behaviour shared by every FMU built on the frame:
//! - DoStep(t, h) needs h > 0 and t equal to the previous communication point (relative
//!   tolerance 1e-9); the model decides what else it refuses.
//! - A refused call (illegal in the current state, unknown value reference, wrong type, NaN
//!   or infinite Real, a value the model refuses, a fixed parameter after initialization)
//!   returns Error, logs why naming the call and the variable, and changes nothing: a set
//!   is checked in full before anything is written.
//! - A failure of the model (its step reports an error, or a panic caught at the export)
//!   moves the instance to the error state, a fatal one to the fatal state; a discarded step
//!   to stepFailed (FMI 2.0, section 4.2.4).
//! - Getting and setting values allocates nothing (only a refusal, which formats its
//!   message, and String sets, which the model copies).
#![warn(missing_docs)]
pub mod bytes;
pub mod error;
pub mod fmi2;
pub mod fmi3;
pub mod guard;
pub mod instance;
pub mod logger;
pub mod machine;
pub mod model;
pub mod package;
pub mod resources;
pub mod state;
pub mod variables;

pub use bytes::Reader;
pub use error::{Error, Result};
pub use model::{Failure, Log, Model, SetBatch, Status, Value, VarType};
pub use variables::{Causality, Guid, TableBuilder, Variability, Variable, VariableTable};

/// Export the 34 FMI 2.0 co-simulation functions for the model type `$model` in the module
/// where the macro is invoked (call it once per cdylib: the names are the plain `fmi2*`
/// symbols). They are also ordinary Rust functions of that module, so tests call them
/// in-process.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        $crate::__export_fmi2_body!($model);
    };
}
