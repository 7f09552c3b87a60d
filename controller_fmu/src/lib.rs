//! One vehicle's formation controller from chapters 2 to 4 of the thesis.
//!
//! - [`control`]: the laws, the observer, the depth controller and the gain schedule, in pure
//!   Rust with no FFI. The harness's native mode and the tests call it directly.
//! - [`fmi2`]: the FMI 2.0 co-simulation export layer (variable table, state machine, the 34
//!   exported symbols). It knows no control math.
pub mod control;
pub mod fmi2;
pub mod fmi3;
