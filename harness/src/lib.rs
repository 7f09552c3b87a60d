//! The harness: a co-simulation master, the application over the importer [`fmi_import`].
//!
//! - [`fmu`]: the importer (unpack, modelDescription.xml, dlopen, the safe instance API),
//!   re-exported from [`fmi_import`];
//! - [`simulate`]: `harness simulate`, one FMU the way fmpy's `simulate_fmu` does it (the
//!   command line; the simulation is [`fmi_import::simulate`](fn@fmi_import::simulate));
//! - [`info`]: `harness info`, what an FMU declares;
//! - [`run`]: `harness run`, closed-loop scenarios ([`scenario`], [`metrics`], [`output`]);
//! - [`export`]: `harness export`, a scenario as an SSP system for other masters (libcosim);
//! - [`report`]: `harness report`, every scenario and sweep into one HTML page;
//! - [`sweep`]: `harness sweep`, Monte-Carlo and gain sweeps, one CSV row per run;
//! - [`crash`]: the handler that reports an FMU crashing the process as that FMU's error
//!   (re-exported from [`fmi_import`]);
//! - [`interrupt`]: SIGINT and SIGTERM stop `run` and `sweep` at the next tick.
#![warn(missing_docs)]

pub use fmi_import::{crash, fmu};

pub mod bench;
pub mod export;
pub mod info;
pub mod interrupt;
pub mod metrics;
pub mod output;
pub mod report;
pub mod run;
pub mod scenario;
pub mod simulate;
pub mod sweep;
