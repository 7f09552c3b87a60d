//! `harness run`: the closed loop of plant, motion capture and controllers.
//!
//! - [`closed_loop`]: the scheduler on an integer tick clock (its doc comment fixes the order
//!   inside a control period);
//! - [`backend`]: the [`Plant`] and [`ControllerBank`] traits it drives;
//! - [`native`]: controllers linked in; the FMU backend loads the controller FMU;
//! - [`record`]: what is logged at every log tick.

pub mod backend;
pub mod cli;
pub mod closed_loop;
pub mod execute;
mod fmu_bank;
pub mod native;
mod particle;
mod radio;
pub mod record;
pub mod setup;
mod submarine;

pub use backend::{
    ControlCommand, ControllerBank, Plant, PlantExtras, StepError, StepFault, VehicleExtras,
};
pub use closed_loop::{fly, LoopError, Schedule};
pub use execute::{default_out_dir, run_with, vehicle_params, RunError, RunReport};
pub use fmu_bank::FmuBank;
