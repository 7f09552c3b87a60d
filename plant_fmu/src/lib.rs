//! `SubmarineFleet.fmu`: the submarine testbed of chapter 5 as one FMI 2.0 co-simulation FMU.
//! One instance is the whole fleet in one rapier world (so boats touch each other and the
//! tank walls), with each boat's onboard 50 Hz yaw-rate autopilot and the motion capture,
//! stepped by the same [`plant::testbed::Testbed`] that `harness run` flies.
//!
//! - [`variables`]: the variable table (names, value references, start values);
//! - [`vehicle_file`]: the vehicle file's numbers as parameters;
//! - [`config`]: the fleet size and vehicle file packed into `resources/`;
//! - [`model`]: the model behind the FMU (no FMI);
//! - [`fmi2`]: the 34 exported symbols, from the export frame;
//! - [`package`]: writing the `.fmu`;
//! - [`error`]: [`FleetFmuError`], the crate's one error type.
//!
//! `cargo run --release -p plant_fmu --bin pack_fleet` writes `target/fmu/SubmarineFleet.fmu`.
#![warn(missing_docs)]

pub mod config;
pub mod error;
pub mod model;
pub mod package;
pub mod variables;
pub mod vehicle_file;

/// The FMI 2.0 functions of the fleet FMU (plain `fmi2*` names).
#[allow(missing_docs)] // the FMI functions: documented by the standard
pub mod fmi2 {
    fmi_export::export_fmi2!(crate::model::FleetModel);
}

pub use error::FleetFmuError;
pub use model::FleetModel;
