//! harness library
pub mod scenario;
