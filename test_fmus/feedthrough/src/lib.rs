//! A small FMI 2.0 co-simulation FMU for testing masters, like the Modelica Reference FMU
//! Feedthrough: a fixed and a tunable Real parameter, continuous and discrete Real, Integer
//! and Boolean inputs, each fed through to an output, and a String output.
//!
//! The outputs are computed in `fmi2DoStep` from the inputs set before it (the left end of
//! the step) and in initialization mode, so under fmpy's co-simulation loop the output
//! recorded at `t(k+1)` is the input applied at `t(k)`.
//!
//! - [`model`]: the model, no FMI;
//! - [`description`]: the variable table and the generated `modelDescription.xml`;
//! - [`fmi2`]: the model on the export frame `fmi_export` and the 34 exported symbols;
//! - [`faults`]: faults injected through `resources/faults.txt`, for robustness tests;
//! - [`error`]: why the faults file, the table or a saved state is refused;
//! - [`pack`]: writing `Feedthrough.fmu` (and broken variants).
//!
//! `cargo run --release -p feedthrough_fmu --bin pack_feedthrough` writes
//! `target/fmu/Feedthrough.fmu` (`$CARGO_TARGET_DIR/fmu/` when that is set).
pub mod description;
pub mod error;
pub mod faults;
pub mod fmi2;
pub mod model;
pub mod pack;
