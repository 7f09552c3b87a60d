//! The formation controller of one vehicle, free of FMI.
//!
//! This module fixes the interface that the FMI layer, the harness's native mode and the
//! tests bind to: [`Params`], [`Inputs`], [`Outputs`] and [`Controller`].
//!
//! Timing (docs/design.md, "The controller's timing"): [`Controller::step`]`(t, inputs)` first
//! brings every neighbour's observer from the previous sample time up to `t` (Euler: with the
//! sample taken at the previous time; exact: along the straight line between the previous and
//! the current sample), then computes the commands from the estimates at `t` and the inputs at
//! `t`. The returned outputs are those commands and those estimates.

/// Which formation the controller steers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Formation {
    /// Parallel motion, law (2.2) / (3.17), FMU value 1.
    Parallel = 1,
    /// Circular motion, law (2.4) generalised as (4.4), FMU value 2.
    Circular = 2,
}

/// How the observer (3.9) is integrated between samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObserverIntegrator {
    /// Forward Euler with the sample at the previous time, as in section 4.3.2. FMU value 1.
    Euler = 1,
    /// Exact discretisation of (3.9) driven by the first-order hold between samples. FMU value 2.
    Exact = 2,
}

/// Which estimator supplies the relative velocities.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObserverKind {
    /// The thesis's observer (3.9). FMU value 1.
    Thesis = 1,
    /// Ours, not the thesis's: (3.9) with the observing vehicle's known own-turn terms fed
    /// forward into the velocity-estimate equations. FMU value 2. Removes the lag behind
    /// distant neighbours while the vehicle turns; leaves a small steady bias in circular
    /// formations (see [`observer`]).
    OwnTurnFeedForward = 2,
    /// Ours, not the thesis's: the Kalman filter of its section 6.2 (future work) on the
    /// relative position and velocity, with the own-motion terms of the feed-forward kind, a
    /// white-noise acceleration of the neighbour and the motion-capture noise level
    /// (`ekf_position_noise`, `ekf_accel_noise`). FMU value 3. Linear given the own samples,
    /// so a Kalman filter, not linearised (see [`kalman`]); discretised exactly whatever
    /// `observer_integrator` says.
    Ekf = 3,
}

/// The controller's parameters. Defaults are the thesis's values (see [`Params::default`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    /// The formation steered to (FMU parameter `formation`).
    pub formation: Formation,
    /// Estimate the neighbours' relative velocities by an observer (chapter 3) instead of
    /// using their measured courses.
    pub use_observer: bool,
    /// How the observer is integrated between samples.
    pub observer_integrator: ObserverIntegrator,
    /// Which estimator the observer is.
    pub observer_kind: ObserverKind,
    /// Formation gain K of (2.2) and (2.4): K < 0 parallel, K > 0 circular.
    pub k: f64,
    /// Turn-rate loop gain Kp of (2.6) and (2.11), 1/s.
    pub kp: f64,
    /// Circle turn rate omega0 of (2.3), (2.4), rad/s per (m/s); radius 1/|omega0| m.
    pub omega0: f64,
    /// Observer gain K1 of (3.9), on the position error, 1/s.
    pub k1: f64,
    /// Observer gain K2 of (3.9), on the position error into the velocity estimate, 1/s^2.
    pub k2: f64,
    /// Kalman filter (observer kind 3): standard deviation of each axis of one vehicle's
    /// measured position, m (the relative position has sqrt(2) times it).
    pub ekf_position_noise: f64,
    /// Kalman filter (observer kind 3): power spectral density of each axis of a neighbour's
    /// acceleration, modelled as white noise, m^2/s^3 = (m/s^2)^2/Hz.
    pub ekf_accel_noise: f64,
    /// Gain schedule of section 4.3.2: K = schedule_slope |p_theta_hat| + schedule_offset,
    /// in the parallel law only.
    pub gain_schedule: bool,
    /// Slope of the gain schedule (per unit of |p_theta_hat|).
    pub schedule_slope: f64,
    /// Offset of the gain schedule: the K at |p_theta_hat| = 0.
    pub schedule_offset: f64,
    /// Depth PI of section 4.2: the setpoint, m (positive down).
    pub depth_setpoint: f64,
    /// Depth PI: proportional gain on (depth - setpoint), 1/m.
    pub depth_kp: f64,
    /// Depth PI: integral gain on (depth - setpoint), 1/(m s).
    pub depth_ki: f64,
    /// Limit of |elevator_cmd| (normalised dive-plane command, at most 1).
    pub elevator_limit: f64,
    /// Constant thrust command u_t in [0, 1].
    pub thrust: f64,
    /// Limit of |turn_rate_cmd|, rad/s.
    pub turn_rate_limit: f64,
}

/// The vehicle's own measurements at a sample time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OwnInputs {
    /// Position north, m (inertial x).
    pub x: f64,
    /// Position east, m (inertial y).
    pub y: f64,
    /// Course theta_k: direction of the horizontal velocity from x toward y, rad.
    pub course: f64,
    /// Horizontal speed s_k, m/s.
    pub speed: f64,
    /// Turn rate omega_k = d course / dt, rad/s.
    pub turn_rate: f64,
    /// Depth, m (positive down).
    pub depth: f64,
}

/// What vehicle k measures of neighbour j at a sample time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NeighbourInputs {
    /// Position north, m, in the same inertial frame as [`OwnInputs`].
    pub x: f64,
    /// Position east, m.
    pub y: f64,
    /// Course, rad; used only without the observer.
    pub course: f64,
    /// False on tracking loss or for an absent vehicle: left out of the laws and of N.
    pub valid: bool,
}

/// All inputs at one sample time. `neighbours.len()` is the controller's capacity.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Inputs {
    /// The vehicle's own measurements.
    pub own: OwnInputs,
    /// What it measures of each neighbour slot.
    pub neighbours: Vec<NeighbourInputs>,
}

/// Per-neighbour outputs. All zero for an invalid neighbour.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NeighbourOutputs {
    /// Relative course theta_j - theta_k in use, wrapped to (-pi, pi].
    pub rel_course: f64,
    /// Observer state (x, y, s, v) of (3.9) in the path frame B_k (for the Kalman kind, the
    /// filter's mean of the same quantities): the relative position along the path, m.
    pub est_x: f64,
    /// The relative position across the path, m.
    pub est_y: f64,
    /// The relative velocity along the path, m/s.
    pub est_s: f64,
    /// The relative velocity across the path, m/s.
    pub est_v: f64,
}

/// The controller's outputs after a step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Outputs {
    /// Desired turn rate nu_k, limited to +-turn_rate_limit, rad/s.
    pub turn_rate_cmd: f64,
    /// Second-order steering command u_k = Kp (nu_k - omega_k) of (2.6), rad/s^2.
    pub steer_cmd: f64,
    /// Dive-plane command, positive (nose up) when deeper than the setpoint.
    pub elevator_cmd: f64,
    /// Thrust command u_t.
    pub thrust_cmd: f64,
    /// |p_theta| from the relative courses in use, the vehicle itself included.
    pub order_estimate: f64,
    /// The K in use (scheduled or fixed).
    pub k_effective: f64,
    /// Per neighbour slot, in the order of [`Inputs::neighbours`].
    pub neighbours: Vec<NeighbourOutputs>,
}

mod controller;
pub mod depth;
pub mod kalman;
pub mod laws;
pub mod lti;
pub mod observer;
mod params;
mod state;
pub use controller::{Controller, ParamError, StateError, StateFault};
