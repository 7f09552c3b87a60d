//! The plant: everything that moves.
//!
//! - [`particle`]: the planar unit-speed particle models (2.1) and (2.5) of chapter 2.
//! - [`vehicle`]: the submarine's parameters (Table 4.1 and the open constants), from TOML.
//! - [`forces`]: the forces and moments of (4.1), pure functions of state and command.
//! - [`actuators`]: clamping, deflection limit, lag and rate limit of the three actuators.
//! - [`state`]: the reported vehicle state and the attitude conventions.
//! - [`submarine`]: a fleet of submarines on rapier3d-f64, stepped at the physics rate.
//! - [`tank`]: the test tank as colliders; contact counting ([`tank::ContactCounts`]) covers
//!   open water too.
//! - [`testbed`]: the fleet with its autopilots and the motion capture, on integer ticks:
//!   what `harness run` and the fleet FMU step.
//! - [`autopilot`]: the onboard yaw-rate autopilot of figure 5.4.
//! - [`mocap`]: the motion-capture sensor of section 5.2.
//! - [`virtual_vehicle`]: the scripted movers of section 5.3.1.
#![warn(missing_docs)]

pub mod actuators;
pub mod autopilot;
mod contacts;
pub mod forces;
pub mod mocap;
pub mod particle;
pub mod state;
pub mod submarine;
pub mod tank;
pub mod testbed;
pub mod vehicle;
pub mod virtual_vehicle;
