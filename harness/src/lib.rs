//! harness library
pub mod metrics;
pub mod output;
pub mod run;
pub mod scenario;
