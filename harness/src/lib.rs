//! harness library
