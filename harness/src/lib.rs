//! The harness: an FMI 2.0 co-simulation master.
//!
//! - [`fmu`]: the importer (unpack, modelDescription.xml, dlopen, the safe instance API);
//! - [`info`]: `harness info`, what an FMU declares.
pub mod fmu;
pub mod info;
