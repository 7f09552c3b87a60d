//! The onboard yaw-rate autopilot of figure 5.4: the arduIMU+ reads the commanded turn rate
//! from the radio, the yaw rate from its gyro, and sets the rudder; when the radio link drops
//! it keeps the previous command.
//!
//! The thesis's loop is proportional: `rudder = sat(k * sign * (cmd - r))`. `sign` makes a
//! positive command give a positive yaw rate: under (4.1) a positive rudder input gives a yaw
//! moment x_f F_r, negative with the fins aft (x_f < 0), so `sign = sign(x_f) = -1`.
//!
//! A proportional loop leaves a steady-state error of `1 / (1 + k G)`, with G the steady yaw
//! rate per unit rudder: G is about 1.4 rad/s per unit for small rudder at cruise (thrust 0.1,
//! 1.28 m/s) and falls to 0.9 at u_r = 0.3. Tracking within 5 % would need k G >= 19, a loop
//! gain the 50 Hz sampling and the servo's slew rate (6.7 units/s) cannot carry without
//! chattering. So the default adds an integral term (with anti-windup at the rudder limit),
//! which removes the steady-state error whatever G is; set `integral_gain = 0` for the thesis's
//! pure proportional loop.

use crate::vehicle::VehicleParams;

/// Default proportional gain k (units of rudder per rad/s of yaw-rate error): k G is about 1
/// at cruise.
pub const DEFAULT_GAIN: f64 = 0.8;
/// Default integral gain (units of rudder per rad of accumulated yaw-rate error): an integral
/// time k / ki = 0.4 s, about the yaw-rate time constant of the boat at cruise.
pub const DEFAULT_INTEGRAL_GAIN: f64 = 2.0;
/// The testbed's onboard loop rate: 50 Hz (section 4.2, figure 5.4).
pub const DEFAULT_PERIOD: f64 = 1.0 / 50.0;

/// Yaw-rate autopilot; call [`YawRateAutopilot::update`] once per `period`.
#[derive(Debug, Clone, PartialEq)]
pub struct YawRateAutopilot {
    /// Proportional gain k (rudder units per rad/s).
    pub gain: f64,
    /// Integral gain (rudder units per rad); 0 for the thesis's proportional loop.
    pub integral_gain: f64,
    /// The period the caller runs the loop at (s), for the integral.
    pub period: f64,
    /// +1 or -1: the sign that makes a positive command give a positive yaw rate.
    pub sign: f64,
    /// Largest rudder output (normalised): the vehicle's fin input limit.
    pub limit: f64,
    command: f64,
    integral: f64,
}

impl YawRateAutopilot {
    /// The autopilot for a vehicle, with the gains of its file's `[autopilot]` section (the
    /// defaults when it has none) and the default period.
    pub fn new(params: &VehicleParams) -> Self {
        let sign = if params.fin_position[0] < 0.0 {
            -1.0
        } else {
            1.0
        };
        YawRateAutopilot {
            gain: params.autopilot.gain,
            integral_gain: params.autopilot.integral_gain,
            period: DEFAULT_PERIOD,
            sign,
            limit: params.fin_input_limit(),
            command: 0.0,
            integral: 0.0,
        }
    }

    /// The turn-rate command in force (the last one received).
    pub fn command(&self) -> f64 {
        self.command
    }

    /// One loop iteration: `turn_rate_cmd` is the commanded yaw rate (rad/s) or `None` when
    /// the link is down (the previous command is kept, as in figure 5.4); `gyro_yaw_rate` is
    /// the measured yaw rate (rad/s). Returns the normalised rudder command. A non-finite
    /// command is treated as a lost link; a non-finite gyro reading leaves the integral alone
    /// and returns the rudder of the current integral.
    pub fn update(&mut self, turn_rate_cmd: Option<f64>, gyro_yaw_rate: f64) -> f64 {
        if let Some(c) = turn_rate_cmd.filter(|c| c.is_finite()) {
            self.command = c;
        }
        let error = if gyro_yaw_rate.is_finite() {
            self.command - gyro_yaw_rate
        } else {
            0.0
        };
        let proportional = self.gain * error;
        let candidate = self.integral + self.integral_gain * error * self.period;
        // Anti-windup: integrate only while the output is not pushed further into saturation.
        let unsaturated = (proportional + candidate).abs() <= self.limit;
        let relieving = (proportional + candidate).abs() < (proportional + self.integral).abs();
        if unsaturated || relieving {
            self.integral = candidate;
        }
        (self.sign * (proportional + self.integral)).clamp(-self.limit, self.limit)
    }

    /// Forgets the integral and the last command.
    pub fn reset(&mut self) {
        self.command = 0.0;
        self.integral = 0.0;
    }
}
