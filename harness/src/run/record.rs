//! What the loop records at every log tick: one [`Sample`] with a [`VehicleRow`] per vehicle
//! (the controlled ones first, then the virtual ones). The CSV writer, the metrics and the
//! plots all read these.

use plant::submarine::ActuatorCommand;

/// A vehicle's true state (from the plant, not the sensor).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrueState {
    /// Position, m (x north, y east).
    pub x: f64,
    pub y: f64,
    /// Depth, m (positive down); 0 for particles.
    pub depth: f64,
    /// 3-2-1 Euler angles, rad (particles: roll = pitch = 0, yaw = course).
    pub roll: f64,
    pub pitch: f64,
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
    pub turn_rate_cmd: f64,
    pub steer_cmd: f64,
    pub elevator_cmd: f64,
    pub thrust_cmd: f64,
    pub order_estimate: f64,
    pub k_effective: f64,
}

/// Neighbour j as seen from vehicle k in k's path frame B_k: position (x, y), path-frame
/// velocity (s, v) of (3.4), relative course theta_j - theta_k.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Relative {
    pub x: f64,
    pub y: f64,
    pub s: f64,
    pub v: f64,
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
    pub truth: Relative,
}

/// One vehicle at one sample.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VehicleRow {
    pub is_virtual: bool,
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
    pub tick: u64,
    /// Simulated time, s (tick / base rate).
    pub time: f64,
    pub rows: Vec<VehicleRow>,
    /// A tick of the log rate (`rates.log_hz`): the metrics, the plots and `timeseries.csv`
    /// take it.
    pub log: bool,
    /// A tick of the per-neighbour log (`[log] neighbours_hz`): `neighbours.csv` takes it.
    pub neighbour_log: bool,
}
