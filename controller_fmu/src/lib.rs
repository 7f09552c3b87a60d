//! One vehicle's formation controller from chapters 2 to 4 of the thesis.
//!
//! - [`control`]: the laws, the observer, the depth controller and the gain schedule, in pure
//!   Rust with no FFI. The harness's native mode and the tests call it directly.
//! - `fmi2`: the controller as a model of the export frame `fmi_export` (its variable table,
//!   which generates both model descriptions and the GUID, and the model behind the
//!   exported symbols) and the 34 FMI 2.0 symbols. It knows no control math beyond the
//!   public API of [`control`].
//! - `fmi3`: the FMI 3.0 export of the same model, in the same library.
//!
//! `fmi2` and `fmi3` are behind the default feature `fmu`: with `default-features = false`
//! the crate is the control maths alone, without the FMI, archive, hash and command-line
//! dependencies.
#![warn(missing_docs)]

pub mod control;
#[cfg(feature = "fmu")]
pub mod fmi2;
#[cfg(feature = "fmu")]
pub mod fmi3;
