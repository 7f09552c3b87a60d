//! The vehicle parameter set: Table 4.1 of the thesis plus every constant (4.1) leaves open.
//!
//! A vehicle file (`models/albacore.toml`) has the sections `[table_4_1]` (the thesis's table,
//! verbatim), `[hydrodynamics]`, `[rotational_damping]`, `[actuators]` and, optionally, `[autopilot]`. Unknown keys, wrong
//! types and impossible values are errors that name the file, the line and the key.

mod raw;

use std::path::Path;

/// Everything the plant needs to know about one vehicle. SI units, body axes b1 (nose),
/// b2 (starboard), b3 (belly); positions are relative to the centre of mass.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleParams {
    /// A human-readable name.
    pub name: String,
    /// Mass m (kg), Table 4.1.
    pub mass: f64,
    /// Hull length (m), Table 4.1.
    pub length: f64,
    /// Hull width (m), Table 4.1.
    pub width: f64,
    /// Hull height (m), Table 4.1.
    pub height: f64,
    /// Principal moments of inertia (I1, I2, I3) about b1, b2, b3 (kg m^2), Table 4.1.
    pub inertia: [f64; 3],
    /// Reference areas (S1, S2, S3) for the drag along b1, b2, b3 (m^2), Table 4.1.
    pub reference_areas: [f64; 3],
    /// Dive-plane area Se (m^2), Table 4.1.
    pub elevator_area: f64,
    /// Rudder area Sr (m^2), Table 4.1.
    pub rudder_area: f64,
    /// Water density rho_w (kg/m^3).
    pub water_density: f64,
    /// Displaced volume V (m^3); buoyancy rho_w V g of (4.1).
    pub displaced_volume: f64,
    /// Gravitational acceleration g (m/s^2).
    pub gravity: f64,
    /// Drag coefficients (Cd1, Cd2, Cd3) per body axis; (4.1) writes a single C_d.
    pub drag_coefficients: [f64; 3],
    /// Thrust at u_t = 1 (N): the 35 of F_t = 35 u_t b1 in (4.1).
    pub max_thrust: f64,
    /// Centre of buoyancy in body axes relative to the centre of mass (m).
    pub centre_of_buoyancy: [f64; 3],
    /// Point where the rudder and dive-plane forces act, body axes (m).
    pub fin_position: [f64; 3],
    /// Damping ratio of the heave and pitch motion of a hull that pierces the water surface
    /// (the wave-making damping (4.1) has no term for), see [`crate::forces`]. Optional key
    /// `hydrodynamics.surface_damping_ratio`, default [`DEFAULT_SURFACE_DAMPING_RATIO`].
    pub surface_damping_ratio: f64,
    /// Rotational damping, which (4.1) omits.
    pub rotational_damping: RotationalDamping,
    /// Fin deflection limit and actuator dynamics.
    pub actuators: ActuatorParams,
    /// Gains of the onboard yaw-rate autopilot (figure 5.4), optional section `[autopilot]`.
    pub autopilot: AutopilotParams,
}

/// The surface damping ratio when the vehicle file gives none.
pub const DEFAULT_SURFACE_DAMPING_RATIO: f64 = 0.5;

/// Gains of the onboard yaw-rate loop of figure 5.4, see [`crate::autopilot`]:
/// `rudder = sat(sign (gain e + integral_gain * integral of e))`, e = commanded - gyro yaw rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AutopilotParams {
    /// Proportional gain (rudder units per rad/s), positive.
    pub gain: f64,
    /// Integral gain (rudder units per rad); 0 is the thesis's proportional loop.
    pub integral_gain: f64,
}

impl Default for AutopilotParams {
    /// [`crate::autopilot::DEFAULT_GAIN`] and [`crate::autopilot::DEFAULT_INTEGRAL_GAIN`].
    fn default() -> Self {
        AutopilotParams {
            gain: crate::autopilot::DEFAULT_GAIN,
            integral_gain: crate::autopilot::DEFAULT_INTEGRAL_GAIN,
        }
    }
}

/// Rotational damping moment about each body axis i (roll, pitch, yaw):
/// `tau_i = -(linear_i w_i + speed_i |u| w_i + quadratic_i w_i |w_i|)`, with w_i the body rate
/// and u the forward speed along b1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotationalDamping {
    /// N m s per rad.
    pub linear: [f64; 3],
    /// N s per rad (multiplied by the forward speed in m/s).
    pub speed: [f64; 3],
    /// N m s^2 per rad^2.
    pub quadratic: [f64; 3],
}

/// Deflection limit and the dynamics of the three actuators.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorParams {
    /// Largest fin deflection (rad). In (4.1) a normalised input of 1 means pi/4 (45 degrees);
    /// a smaller limit caps |u_r| and |u_e| at `fin_deflection_limit / (pi/4)`.
    pub fin_deflection_limit: f64,
    /// Rudder servo.
    pub rudder: ActuatorDynamics,
    /// Dive-plane servo.
    pub elevator: ActuatorDynamics,
    /// Propeller motor.
    pub thrust: ActuatorDynamics,
}

/// First-order lag followed by a rate limit, on the normalised actuator position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorDynamics {
    /// Largest rate of change of the normalised position (1/s); `None`: unlimited.
    pub rate_limit: Option<f64>,
    /// Time constant of the first-order lag (s); 0: none.
    pub time_constant: f64,
}

impl ActuatorDynamics {
    /// No lag and no rate limit: the position follows the command instantly.
    pub const IDEAL: ActuatorDynamics = ActuatorDynamics {
        rate_limit: None,
        time_constant: 0.0,
    };
}

/// A vehicle file that could not be used. The message names the file, the line and the key.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamsError {
    /// The file could not be read.
    #[error("{origin}: cannot read the vehicle file: {message}")]
    Io {
        /// The path.
        origin: String,
        /// The operating system's reason.
        message: String,
    },
    /// Malformed TOML, an unknown key, a missing key or a value of the wrong type or range.
    #[error("{origin}:{line}: {}{message}", key.as_ref().map(|k| format!("key `{k}`: ")).unwrap_or_default())]
    Invalid {
        /// The file (or whatever the caller named as the origin of the text).
        origin: String,
        /// 1-based line of the offending key or value (0 when unknown).
        line: usize,
        /// Dotted key (`table_4_1.mass`) when known.
        key: Option<String>,
        /// What is wrong.
        message: String,
    },
}

impl ParamsError {
    /// The dotted key the error is about, if known.
    pub fn key(&self) -> Option<&str> {
        match self {
            ParamsError::Invalid { key, .. } => key.as_deref(),
            ParamsError::Io { .. } => None,
        }
    }

    /// The 1-based line the error is about (0 if unknown or not applicable).
    pub fn line(&self) -> usize {
        match self {
            ParamsError::Invalid { line, .. } => *line,
            ParamsError::Io { .. } => 0,
        }
    }
}

/// The text of `models/albacore.toml`, compiled in so that [`VehicleParams::albacore`] needs no
/// file at run time (a test checks that the two agree).
const ALBACORE_TOML: &str = include_str!("../../models/albacore.toml");

impl VehicleParams {
    /// Reads and validates a vehicle file.
    pub fn from_file(path: &Path) -> Result<Self, ParamsError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ParamsError::Io {
            origin: origin.clone(),
            message: e.to_string(),
        })?;
        Self::from_toml_str(&text, &origin)
    }

    /// Parses and validates vehicle TOML; `origin` names the source in error messages.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ParamsError> {
        raw::parse(text, origin)
    }

    /// The 1:60 USS Albacore of Table 4.1 with the open constants of `models/albacore.toml`.
    #[expect(
        clippy::expect_used,
        reason = "the file is compiled in and parsed by the tests: it cannot fail at run time"
    )]
    pub fn albacore() -> Self {
        Self::from_toml_str(ALBACORE_TOML, "models/albacore.toml")
            .expect("the compiled-in models/albacore.toml is valid (tested)")
    }

    /// Net buoyancy minus weight (N): positive when the boat is lighter than the water it
    /// displaces (section 5.1: "slightly positive").
    pub fn net_lift(&self) -> f64 {
        (self.water_density * self.displaced_volume - self.mass) * self.gravity
    }

    /// The hull as the free surface sees it: a capsule along b1 of radius half the larger of
    /// width and height, end to end the hull length, centred at the centre of buoyancy.
    /// (half length of its cylinder part, radius), m.
    pub fn hull_capsule(&self) -> (f64, f64) {
        let radius = 0.5 * self.width.max(self.height);
        let half_length = (0.5 * self.length - radius).max(0.0);
        (half_length, radius)
    }

    /// The largest normalised fin input allowed by the deflection limit (at most 1).
    pub fn fin_input_limit(&self) -> f64 {
        (self.actuators.fin_deflection_limit / std::f64::consts::FRAC_PI_4).min(1.0)
    }

    /// Steady forward speed at thrust `u_t` in straight, level, zero-incidence motion:
    /// 35 u_t = q1 S1 Cd1 with q1 = rho u^2 / 2, so u = sqrt(2 * 35 u_t / (rho S1 Cd1)).
    pub fn steady_speed(&self, thrust: f64) -> f64 {
        let k = self.water_density * self.reference_areas[0] * self.drag_coefficients[0];
        thrust.signum() * (2.0 * self.max_thrust * thrust.abs() / k).sqrt()
    }
}
