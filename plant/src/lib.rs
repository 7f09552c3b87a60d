//! The plant: everything that moves.
//!
//! - [`particle`]: the planar unit-speed particle models (2.1) and (2.5) of chapter 2.
pub mod particle;
