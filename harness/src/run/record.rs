//! What the loop records at every log tick: one [`Sample`] with a [`VehicleRow`] per vehicle
//! (the controlled ones first, then the virtual ones). The CSV writer, the metrics and the
//! plots all read these.

use plant::submarine::ActuatorCommand;

/// A vehicle's true state (from the plant, not the sensor).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrueState {
    /// Position north, m.
    pub x: f64,
    /// Position east, m.
    pub y: f64,
    /// Depth, m (positive down); 0 for particles.
    pub depth: f64,
    /// Roll of the 3-2-1 Euler angles, rad; 0 for particles.
    pub roll: f64,
    /// Pitch of the 3-2-1 Euler angles, rad; 0 for particles.
    pub pitch: f64,
    /// Yaw of the 3-2-1 Euler angles, rad; the course for particles.
    pub yaw: f64,
    /// Direction of the horizontal velocity, rad.
    pub course: f64,
    /// Horizontal speed, m/s.
    pub speed: f64,
    /// d course / dt, rad/s (submarine: the Euler yaw rate, equal to it without changing
    /// sideslip).
    pub turn_rate: f64,
}

/// What the motion capture reported to the controllers at a sample: the plant's one
/// measurement type (a particle plant reports its truth, always valid).
pub use plant::mocap::Measurement;

/// The commands in force from this sample on (after any latency: the ones flying the plant),
/// and the order estimate and gain the controller computed at this sample.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Commands {
    /// Desired turn rate nu_k, rad/s.
    pub turn_rate_cmd: f64,
    /// Steering command u_k of (2.6), rad/s^2.
    pub steer_cmd: f64,
    /// Dive-plane command of the depth loop (positive: nose up), normalised.
    pub elevator_cmd: f64,
    /// Thrust command u_t, normalised.
    pub thrust_cmd: f64,
    /// The controller's estimate of the order parameter |p_theta|, 0 to 1.
    pub order_estimate: f64,
    /// The gain K in use (scheduled or fixed).
    pub k_effective: f64,
}

/// Neighbour j as seen from vehicle k in k's path frame B_k: position (x, y), path-frame
/// velocity (s, v) of (3.4), relative course theta_j - theta_k.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Relative {
    /// Position along k's path-frame x axis, m.
    pub x: f64,
    /// Position along k's path-frame y axis, m.
    pub y: f64,
    /// Path-frame velocity component s of (3.4), m/s.
    pub s: f64,
    /// Path-frame velocity component v of (3.4), m/s.
    pub v: f64,
    /// Relative course theta_j - theta_k, rad.
    pub rel_course: f64,
}

/// One neighbour slot of a controlled vehicle: the controller's estimate (from its outputs,
/// as computed at this sample) and the truth.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NeighbourRow {
    /// The index of the neighbour in the sample's rows.
    pub vehicle: usize,
    /// `None` where the controller had no valid measurement of it.
    pub estimate: Option<Relative>,
    /// The same quantities from the true states of both vehicles.
    pub truth: Relative,
}

/// One vehicle at one sample.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VehicleRow {
    /// A `[[virtual]]` vehicle of the scenario: scripted, seen by the others as a neighbour,
    /// flown by no controller.
    pub is_virtual: bool,
    /// The plant's true state.
    pub truth: TrueState,
    /// Controlled vehicles only.
    pub measured: Option<Measurement>,
    /// Controlled vehicles only.
    pub commands: Option<Commands>,
    /// Submarines only.
    /// Actual actuator positions of a submarine (after limits and lag), normalised.
    pub actuators: Option<ActuatorCommand>,
    /// Controlled vehicles only, in the controller's neighbour order.
    pub neighbours: Vec<NeighbourRow>,
}

/// All vehicles at one log tick.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sample {
    /// The tick of the base rate, from 0.
    pub tick: u64,
    /// Simulated time, s (tick / base rate).
    pub time: f64,
    /// One row per vehicle: the controlled ones first, then the virtual ones.
    pub rows: Vec<VehicleRow>,
    /// A tick of the log rate (`rates.log_hz`): the metrics, the plots and `timeseries.csv`
    /// take it.
    pub log: bool,
    /// A tick of the per-neighbour log (`[log] neighbours_hz`): `neighbours.csv` takes it.
    pub neighbour_log: bool,
}
