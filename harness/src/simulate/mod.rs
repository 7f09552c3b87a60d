//! `harness simulate FMU`: the command line over
//! [`fmi_import::simulate`](fn@fmi_import::simulate), which simulates one co-simulation FMU
//! exactly as fmpy 0.3.32's `simulate_fmu` does it.

mod cli;

pub use cli::{run, SimulateArgs};
pub use fmi_import::simulate::*;
