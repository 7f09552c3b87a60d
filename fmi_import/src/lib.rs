//! Import FMI 2.0 and FMI 3.0 co-simulation FMUs and simulate one the way fmpy does.
//!
//! - [`fmu`]: open an archive ([`Fmu::open`]), read its `modelDescription.xml`
//!   ([`ModelDescription`]), load its library and drive an [`Instance`] through a safe, typed
//!   API whose errors ([`FmuError`]) name the call, the status and what the FMU logged;
//! - [`simulate`]: one FMU simulated exactly as fmpy 0.3.32's `simulate_fmu` does it (its
//!   input interpolation, its output grid, its CSV), so the two give the same numbers;
//! - [`crash`]: a handler that reports an FMU crashing the process as that FMU's error and
//!   removes the unpacked directories first.
//!
//! ```no_run
//! use fmi_import::simulate::{simulate, SimulationOptions};
//! use fmi_import::Fmu;
//!
//! let fmu = Fmu::open("Feedthrough.fmu".as_ref())?;
//! let options = SimulationOptions {
//!     stop_time: Some(2.0),
//!     output_interval: Some(0.1),
//!     ..SimulationOptions::default()
//! };
//! let result = simulate(&fmu, &options)?;
//! result.write_csv(&mut std::io::stdout())?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
pub mod crash;
pub mod fmu;
pub mod simulate;

pub use fmu::{Fmu, FmuError, Instance, ModelDescription};
pub use simulate::{simulate, SimulateError, SimulationOptions, SimulationResult};
