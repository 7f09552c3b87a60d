//! The controller FMU on the export frame (`fmi_export`, the Reference FMUs'
//! `fmi2Functions.c`): this module holds only what is the controller's own and calls only the
//! public API of [`crate::control`].
//!
//! - [`variables`]: the variable table, the one source of truth for value references, names,
//!   types, start values and the GUID; [`params`] maps the parameters onto
//!   [`crate::control::Params`].
//! - [`model_description`]: `modelDescription.xml` generated from the table.
//! - [`config`]: the group size, written by `pack` into `resources/config.txt` and read at
//!   fmi2Instantiate; [`package`] writes the `.fmu`.
//! - [`model`]: the controller as the frame's model (values, controller, its FMU state).
//! - the 34 `extern "C"` functions with their plain names (`fmi2Instantiate`, ...), generated
//!   by `fmi_export::export_fmi2!`. They are also ordinary Rust functions of this crate, so
//!   the tests call them in-process.
//!
//! Behaviour worth knowing as an importer (the frame's common behaviour is documented in
//! `fmi_export`):
//! - Outputs before the first fmi2DoStep read 0, except `thrust_cmd`, which reads the
//!   `thrust` parameter.
//! - fmi2DoStep(t, h) needs h > 0 and t equal to the previous communication point (relative
//!   tolerance 1e-9); variable step sizes are fine. Tunable parameters set between steps
//!   take effect at the next step.
//! - A refused call (illegal in the current state, unknown value reference, wrong type,
//!   NaN or infinite value, parameter out of range, fixed parameter after initialization)
//!   returns fmi2Error, logs why naming the call and the variable, and changes nothing.
//! - No function returns fmi2Discard or fmi2Pending; fmi2Terminated status is always false.
//!   A controller whose outputs turn non-finite puts the instance in the error state.
mod values;

pub mod config;
pub mod model;
pub mod model_description;
pub mod package;
pub mod params;
pub mod variables;

// The FMI functions the frame generates: documented by the standard.
#[allow(missing_docs)]
mod exports {
    fmi_export::export_fmi2!(super::model::ControllerModel);
}

pub use exports::*;
pub use model_description::model_description_xml;
pub use package::{write_fmu, PackError};
pub use variables::{VariableTable, DEFAULT_MAX_VEHICLES, MODEL_IDENTIFIER};
