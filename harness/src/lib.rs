//! The harness: an FMI 2.0 co-simulation master.
//!
//! - [`fmu`]: the importer (unpack, modelDescription.xml, dlopen, the safe instance API);
//! - [`simulate`]: `harness simulate`, one FMU the way fmpy's `simulate_fmu` does it;
//! - [`info`]: `harness info`, what an FMU declares.
pub mod bench;
pub mod fmu;
pub mod info;
pub mod simulate;
