//! The FMU's parameters: each one's FMU name, type, variability, unit and description, and
//! how it maps onto a field of [`Params`]. The names are the FMU's interface (README, "The controller FMU").
use super::variables::{Value, VarType};
use crate::control::{Formation, ObserverIntegrator, ObserverKind, Params};

/// One FMU parameter, i.e. one field of [`Params`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ParamSlot {
    /// [`Params::formation`].
    Formation,
    /// [`Params::use_observer`].
    UseObserver,
    /// [`Params::observer_integrator`].
    ObserverIntegrator,
    /// [`Params::observer_kind`].
    ObserverKind,
    /// [`Params::k`].
    K,
    /// [`Params::kp`].
    Kp,
    /// [`Params::omega0`].
    Omega0,
    /// [`Params::k1`].
    K1,
    /// [`Params::k2`].
    K2,
    /// [`Params::ekf_position_noise`].
    EkfPositionNoise,
    /// [`Params::ekf_accel_noise`].
    EkfAccelNoise,
    /// [`Params::gain_schedule`].
    GainSchedule,
    /// [`Params::schedule_slope`].
    ScheduleSlope,
    /// [`Params::schedule_offset`].
    ScheduleOffset,
    /// [`Params::depth_setpoint`].
    DepthSetpoint,
    /// [`Params::depth_kp`].
    DepthKp,
    /// [`Params::depth_ki`].
    DepthKi,
    /// [`Params::elevator_limit`].
    ElevatorLimit,
    /// [`Params::thrust`].
    Thrust,
    /// [`Params::turn_rate_limit`].
    TurnRateLimit,
}

impl ParamSlot {
    /// Every parameter, in the order of the variable table.
    pub const ALL: [ParamSlot; 20] = [
        Self::Formation,
        Self::UseObserver,
        Self::ObserverIntegrator,
        Self::ObserverKind,
        Self::K,
        Self::Kp,
        Self::Omega0,
        Self::K1,
        Self::K2,
        Self::EkfPositionNoise,
        Self::EkfAccelNoise,
        Self::GainSchedule,
        Self::ScheduleSlope,
        Self::ScheduleOffset,
        Self::DepthSetpoint,
        Self::DepthKp,
        Self::DepthKi,
        Self::ElevatorLimit,
        Self::Thrust,
        Self::TurnRateLimit,
    ];

    /// The FMU variable name (the README, "The controller FMU").
    pub fn name(self) -> &'static str {
        match self {
            Self::Formation => "formation",
            Self::UseObserver => "use_observer",
            Self::ObserverIntegrator => "observer_integrator",
            Self::ObserverKind => "observer_kind",
            Self::K => "K",
            Self::Kp => "Kp",
            Self::Omega0 => "omega0",
            Self::K1 => "K1",
            Self::K2 => "K2",
            Self::EkfPositionNoise => "ekf_position_noise",
            Self::EkfAccelNoise => "ekf_accel_noise",
            Self::GainSchedule => "gain_schedule",
            Self::ScheduleSlope => "schedule_slope",
            Self::ScheduleOffset => "schedule_offset",
            Self::DepthSetpoint => "depth_setpoint",
            Self::DepthKp => "depth_kp",
            Self::DepthKi => "depth_ki",
            Self::ElevatorLimit => "elevator_limit",
            Self::Thrust => "thrust",
            Self::TurnRateLimit => "turn_rate_limit",
        }
    }

    /// The FMU type: Int32 for the codes, Boolean for the switches, Float64 for the rest.
    pub fn ty(self) -> VarType {
        match self {
            Self::Formation | Self::ObserverIntegrator | Self::ObserverKind => VarType::Int32,
            Self::UseObserver | Self::GainSchedule => VarType::Boolean,
            _ => VarType::Float64,
        }
    }

    /// Structural parameters (which law, which observer) are `fixed`: set before
    /// fmi2ExitInitializationMode only. The real-valued gains are `tunable`: settable between
    /// steps, applied at the next fmi2DoStep.
    pub fn tunable(self) -> bool {
        self.ty() == VarType::Float64
    }

    /// The unit `modelDescription.xml` gives the parameter, if it has one.
    pub fn unit(self) -> Option<&'static str> {
        match self {
            Self::Kp | Self::K1 => Some("1/s"),
            Self::K2 => Some("1/s2"),
            Self::Omega0 => Some("rad/m"),
            Self::DepthSetpoint | Self::EkfPositionNoise => Some("m"),
            Self::EkfAccelNoise => Some("m2/s3"),
            Self::DepthKp => Some("1/m"),
            Self::DepthKi => Some("1/(m.s)"),
            Self::TurnRateLimit => Some("rad/s"),
            _ => None,
        }
    }

    /// The `description` attribute of the parameter's variable.
    pub fn description(self) -> &'static str {
        match self {
            Self::Formation => "1: parallel motion, law (2.2); 2: circular motion, law (2.4)/(4.4)",
            Self::UseObserver => {
                "true: relative courses estimated by the observer (3.9), (3.16); false: measured"
            }
            Self::ObserverIntegrator => {
                "1: forward Euler (section 4.3.2); 2: exact discretisation with first-order hold"
            }
            Self::ObserverKind => {
                "1: the thesis's observer (3.9); 2: ours, (3.9) with the own-turn terms fed \
                 forward; 3: ours, Kalman filter on relative position and velocity (section 6.2)"
            }
            Self::K => "formation gain K of (2.2) and (2.4): K < 0 parallel, K > 0 circular",
            Self::Kp => "turn-rate loop gain Kp of (2.6)",
            Self::Omega0 => "circle turn rate omega0 per unit speed; radius 1/|omega0|",
            Self::K1 => "observer gain K1 of (3.9)",
            Self::K2 => "observer gain K2 of (3.9)",
            Self::EkfPositionNoise => {
                "Kalman filter (observer_kind 3): std of each axis of one vehicle's measured \
                 position (relative position: sqrt(2) times it)"
            }
            Self::EkfAccelNoise => {
                "Kalman filter (observer_kind 3): power spectral density of each axis of a \
                 neighbour's white-noise acceleration, (m/s2)^2/Hz"
            }
            Self::GainSchedule => {
                "parallel law only: K = schedule_slope |p_theta_hat| + schedule_offset"
            }
            Self::ScheduleSlope => "slope a of the gain schedule (section 4.3.2)",
            Self::ScheduleOffset => "offset b of the gain schedule (section 4.3.2)",
            Self::DepthSetpoint => "depth setpoint, positive down",
            Self::DepthKp => "proportional gain of the depth PI on (depth - depth_setpoint)",
            Self::DepthKi => "integral gain of the depth PI on (depth - depth_setpoint)",
            Self::ElevatorLimit => "limit of |elevator_cmd| (normalised, at most 1)",
            Self::Thrust => "constant thrust command u_t in [0, 1]",
            Self::TurnRateLimit => "limit of |turn_rate_cmd|",
        }
    }

    /// The parameter's value in `params`.
    pub fn get(self, params: &Params) -> Value {
        match self {
            Self::Formation => Value::Int32(params.formation as i32),
            Self::UseObserver => Value::Boolean(params.use_observer),
            Self::ObserverIntegrator => Value::Int32(params.observer_integrator as i32),
            Self::ObserverKind => Value::Int32(params.observer_kind as i32),
            Self::K => Value::Float64(params.k),
            Self::Kp => Value::Float64(params.kp),
            Self::Omega0 => Value::Float64(params.omega0),
            Self::K1 => Value::Float64(params.k1),
            Self::K2 => Value::Float64(params.k2),
            Self::EkfPositionNoise => Value::Float64(params.ekf_position_noise),
            Self::EkfAccelNoise => Value::Float64(params.ekf_accel_noise),
            Self::GainSchedule => Value::Boolean(params.gain_schedule),
            Self::ScheduleSlope => Value::Float64(params.schedule_slope),
            Self::ScheduleOffset => Value::Float64(params.schedule_offset),
            Self::DepthSetpoint => Value::Float64(params.depth_setpoint),
            Self::DepthKp => Value::Float64(params.depth_kp),
            Self::DepthKi => Value::Float64(params.depth_ki),
            Self::ElevatorLimit => Value::Float64(params.elevator_limit),
            Self::Thrust => Value::Float64(params.thrust),
            Self::TurnRateLimit => Value::Float64(params.turn_rate_limit),
        }
    }

    /// Store `value` in `params`. The caller has checked the type; this refuses integer codes
    /// that name no formation, integrator or observer kind. Range checks of the reals are
    /// [`Params::validate`]'s.
    pub fn set(self, params: &mut Params, value: Value) -> Result<(), ParamSlotError> {
        let name = self.name();
        match (self, value) {
            (Self::Formation, Value::Int32(code)) => {
                params.formation = match code {
                    1 => Formation::Parallel,
                    2 => Formation::Circular,
                    _ => return Err(bad_code(name, code, "1 (parallel) or 2 (circular)")),
                }
            }
            (Self::ObserverIntegrator, Value::Int32(code)) => {
                params.observer_integrator = match code {
                    1 => ObserverIntegrator::Euler,
                    2 => ObserverIntegrator::Exact,
                    _ => return Err(bad_code(name, code, "1 (Euler) or 2 (exact)")),
                }
            }
            (Self::ObserverKind, Value::Int32(code)) => {
                params.observer_kind = match code {
                    1 => ObserverKind::Thesis,
                    2 => ObserverKind::OwnTurnFeedForward,
                    3 => ObserverKind::Ekf,
                    _ => {
                        return Err(bad_code(
                            name,
                            code,
                            "1 (thesis), 2 (own-turn feed-forward) or 3 (Kalman filter)",
                        ))
                    }
                }
            }
            (Self::UseObserver, Value::Boolean(on)) => params.use_observer = on,
            (Self::GainSchedule, Value::Boolean(on)) => params.gain_schedule = on,
            (slot, Value::Float64(x)) if slot.real_field(params).is_some() => {
                if let Some(field) = slot.real_field(params) {
                    *field = x;
                }
            }
            (slot, value) => {
                return Err(ParamSlotError::WrongType {
                    name: slot.name(),
                    slot: slot.ty().fmi2_name(),
                    value: value.ty().fmi2_name(),
                })
            }
        }
        Ok(())
    }

    fn real_field(self, params: &mut Params) -> Option<&mut f64> {
        Some(match self {
            Self::K => &mut params.k,
            Self::Kp => &mut params.kp,
            Self::Omega0 => &mut params.omega0,
            Self::K1 => &mut params.k1,
            Self::K2 => &mut params.k2,
            Self::EkfPositionNoise => &mut params.ekf_position_noise,
            Self::EkfAccelNoise => &mut params.ekf_accel_noise,
            Self::ScheduleSlope => &mut params.schedule_slope,
            Self::ScheduleOffset => &mut params.schedule_offset,
            Self::DepthSetpoint => &mut params.depth_setpoint,
            Self::DepthKp => &mut params.depth_kp,
            Self::DepthKi => &mut params.depth_ki,
            Self::ElevatorLimit => &mut params.elevator_limit,
            Self::Thrust => &mut params.thrust,
            Self::TurnRateLimit => &mut params.turn_rate_limit,
            Self::Formation
            | Self::UseObserver
            | Self::ObserverIntegrator
            | Self::ObserverKind
            | Self::GainSchedule => return None,
        })
    }
}

fn bad_code(name: &'static str, code: i32, allowed: &'static str) -> ParamSlotError {
    ParamSlotError::BadCode {
        name,
        code,
        allowed,
    }
}

/// Why [`ParamSlot::set`] refused a value.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ParamSlotError {
    /// An integer code that names no formation, integrator or observer kind.
    #[error("{name} = {code} is not allowed; use {allowed}")]
    BadCode {
        /// The parameter's FMU name.
        name: &'static str,
        /// The code given.
        code: i32,
        /// The codes that name something, with their meaning.
        allowed: &'static str,
    },
    /// A value not of the parameter's type.
    #[error("{name} is {slot}, not {value}")]
    WrongType {
        /// The parameter's FMU name.
        name: &'static str,
        /// Its type (FMI 2.0 name).
        slot: &'static str,
        /// The value's type (FMI 2.0 name).
        value: &'static str,
    },
}
