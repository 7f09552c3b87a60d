//! The FMI 2.0 co-simulation export layer (the Reference FMUs' `fmi2Functions.c`): it knows
//! no control math and calls only the public API of [`crate::control`].
//!
//! - [`variables`]: the variable table, the one source of truth for value references, names,
//!   types, start values and the GUID; [`params`] maps the parameters onto
//!   [`crate::control::Params`].
//! - [`model_description`]: `modelDescription.xml` generated from the table.
//! - [`config`]: the group size, written by `pack` into `resources/config.txt` and read at
//!   fmi2Instantiate; [`package`] writes the `.fmu`.
//! - [`machine`]: the co-simulation state machine, one table of allowed states per call.
//! - `instance`, `values`, `snapshot`: one instance's state, its variables, its FMU states.
//! - `exports`, `exports_cs`: the 34 `extern "C"` functions with their plain names
//!   (`fmi2Instantiate`, ...). They are also ordinary Rust functions of this crate, so the
//!   tests call them in-process.
//!
//! Behaviour worth knowing as an importer:
//! - Outputs before the first fmi2DoStep read 0, except `thrust_cmd`, which reads the
//!   `thrust` parameter.
//! - fmi2DoStep(t, h) needs h > 0 and t equal to the previous communication point (relative
//!   tolerance 1e-9); variable step sizes are fine. Tunable parameters set between steps
//!   take effect at the next step.
//! - A refused call (illegal in the current state, unknown value reference, wrong type,
//!   NaN or infinite value, parameter out of range, fixed parameter after initialization)
//!   returns fmi2Error, logs why naming the call and the variable, and changes nothing.
//! - No function returns fmi2Discard or fmi2Pending; fmi2Terminated status is always false.
pub(crate) mod exports;
pub(crate) mod exports_cs;
pub(crate) mod ffi;
pub(crate) mod instance;
pub(crate) mod snapshot;
pub(crate) mod values;

pub mod config;
pub mod logger;
pub mod machine;
pub mod model_description;
pub mod package;
pub mod params;
pub mod variables;

pub use exports::*;
pub use exports_cs::*;
pub use model_description::model_description_xml;
pub use package::write_fmu;
pub use variables::{VariableTable, DEFAULT_MAX_VEHICLES, MODEL_IDENTIFIER};
