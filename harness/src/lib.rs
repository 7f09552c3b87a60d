//! The harness: an FMI 2.0 co-simulation master.
//!
//! - [`fmu`]: the importer (unpack, modelDescription.xml, dlopen, the safe instance API);
//! - [`simulate`]: `harness simulate`, one FMU the way fmpy's `simulate_fmu` does it;
//! - [`info`]: `harness info`, what an FMU declares;
//! - [`run`]: `harness run`, closed-loop scenarios ([`scenario`], [`metrics`], [`output`]);
//! - [`export`]: `harness export`, a scenario as an SSP system for other masters (libcosim);
//! - [`report`]: `harness report`, every scenario and sweep into one HTML page;
//! - [`sweep`]: `harness sweep`, Monte-Carlo and gain sweeps, one CSV row per run;
//! - [`crash`]: the handler that reports an FMU crashing the process as that FMU's error.
pub mod bench;
pub mod crash;
pub mod export;
pub mod fmu;
pub mod info;
pub mod metrics;
pub mod output;
pub mod report;
pub mod run;
pub mod scenario;
pub mod simulate;
pub mod sweep;
