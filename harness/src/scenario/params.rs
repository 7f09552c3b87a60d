//! The controller's parameters by FMU variable name (the FMU's interface), their FMI
//! types, and how a value is written into [`Params`] for the native backend.

use controller_fmu::control::{Formation, ObserverIntegrator, ObserverKind, Params};
use controller_fmu::fmi2::params::ParamSlot;
use controller_fmu::fmi2::variables::VarType;
use std::sync::LazyLock;

/// The FMI type of a parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamType {
    /// FMI Real (Float64).
    Real,
    /// FMI Integer (Int32).
    Integer,
    /// FMI Boolean.
    Boolean,
}

/// A parameter value, typed as the FMU declares it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamValue {
    /// An FMI Real.
    Real(f64),
    /// An FMI Integer.
    Integer(i32),
    /// An FMI Boolean.
    Boolean(bool),
}

/// Every parameter of the controller FMU, by its variable name, with its type: read from
/// the FMU's variable table, in its order (the controller has no String parameters, and a
/// scenario could not set one).
pub static PARAMETERS: LazyLock<Vec<(&'static str, ParamType)>> = LazyLock::new(|| {
    ParamSlot::ALL
        .into_iter()
        .filter_map(|p| {
            let ty = match p.ty() {
                VarType::Float64 => ParamType::Real,
                VarType::Int32 => ParamType::Integer,
                VarType::Boolean => ParamType::Boolean,
                VarType::String => return None,
            };
            Some((p.name(), ty))
        })
        .collect()
});

/// The type of parameter `name`, or `None` when the controller has no such parameter.
pub fn param_type(name: &str) -> Option<ParamType> {
    PARAMETERS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// Why a controller parameter of a scenario or sweep is refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// The controller has no parameter of this name.
    #[error(
        "unknown controller parameter `{name}`, expected one of {}",
        expected_names()
    )]
    Unknown {
        /// The name given.
        name: String,
    },
    /// A Real that is NaN or infinite.
    #[error("`{name}` must be finite, got {value}")]
    NotFinite {
        /// The parameter.
        name: String,
        /// The value given.
        value: f64,
    },
    /// An Integer outside `i32`.
    #[error("`{name}` = {value} does not fit a 32-bit FMI Integer")]
    NotI32 {
        /// The parameter.
        name: String,
        /// The value given.
        value: i64,
    },
    /// A TOML value of another type than the parameter's.
    #[error("invalid type: {got} for `{name}`, expected {expected}")]
    WrongType {
        /// The parameter.
        name: String,
        /// The TOML type given.
        got: &'static str,
        /// The type wanted, in words.
        expected: &'static str,
    },
    /// An enumeration code that names nothing.
    #[error("{name} = {value}: expected {expected}")]
    BadCode {
        /// The parameter.
        name: &'static str,
        /// The code given.
        value: i32,
        /// The codes it takes, in words.
        expected: &'static str,
    },
    /// A value whose type is not the parameter's (a caller's mistake, not a file's).
    #[error("no controller parameter `{name}` of type {value:?}")]
    NoSuchSlot {
        /// The parameter.
        name: String,
        /// The value given.
        value: ParamValue,
    },
    /// The controller's own check refused the value (its range, or how it fits the others).
    #[error("{0}")]
    Refused(String),
}

/// The names [`ParamError::Unknown`] lists.
fn expected_names() -> String {
    let names: Vec<&str> = PARAMETERS.iter().map(|(n, _)| *n).collect();
    names.join(", ")
}

/// A parameter refused while resolving a vehicle's assignments: which one, and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("controller parameter `{name}`: {error}")]
pub struct ResolveError {
    /// The parameter at fault, so that a scenario error can point at the line that set it.
    pub name: String,
    /// What is wrong with it.
    pub error: ParamError,
}

/// Convert a TOML value to the parameter's type: Reals take floats and integers, Integers
/// take integers that fit an `i32`, Booleans take booleans. The error says what was expected.
pub fn convert(name: &str, value: &toml::Value) -> Result<ParamValue, ParamError> {
    let Some(ty) = param_type(name) else {
        return Err(ParamError::Unknown {
            name: name.to_owned(),
        });
    };
    match (ty, value) {
        (ParamType::Real, toml::Value::Float(v)) if v.is_finite() => Ok(ParamValue::Real(*v)),
        (ParamType::Real, toml::Value::Float(v)) => Err(ParamError::NotFinite {
            name: name.to_owned(),
            value: *v,
        }),
        (ParamType::Real, toml::Value::Integer(v)) => Ok(ParamValue::Real(*v as f64)),
        (ParamType::Integer, toml::Value::Integer(v)) => i32::try_from(*v)
            .map(ParamValue::Integer)
            .map_err(|_| ParamError::NotI32 {
                name: name.to_owned(),
                value: *v,
            }),
        (ParamType::Boolean, toml::Value::Boolean(v)) => Ok(ParamValue::Boolean(*v)),
        (ty, other) => Err(ParamError::WrongType {
            name: name.to_owned(),
            got: other.type_str(),
            expected: match ty {
                ParamType::Real => "a float (FMI Real)",
                ParamType::Integer => "an integer (FMI Integer)",
                ParamType::Boolean => "a boolean (FMI Boolean)",
            },
        }),
    }
}

/// Write `value` into `params` as the FMU would: the same conversion, so the native and the
/// FMU backends fly identical controllers. Integer enumerations out of range are errors.
pub fn apply(params: &mut Params, name: &str, value: ParamValue) -> Result<(), ParamError> {
    use ParamValue::{Boolean, Integer, Real};
    let bad = |name, value, expected| {
        Err(ParamError::BadCode {
            name,
            value,
            expected,
        })
    };
    match (name, value) {
        ("formation", Integer(v)) => {
            params.formation = match v {
                1 => Formation::Parallel,
                2 => Formation::Circular,
                _ => return bad("formation", v, "1 (parallel) or 2 (circular)"),
            }
        }
        ("observer_integrator", Integer(v)) => {
            params.observer_integrator = match v {
                1 => ObserverIntegrator::Euler,
                2 => ObserverIntegrator::Exact,
                _ => return bad("observer_integrator", v, "1 (Euler) or 2 (exact)"),
            }
        }
        ("observer_kind", Integer(v)) => {
            params.observer_kind = match v {
                1 => ObserverKind::Thesis,
                2 => ObserverKind::OwnTurnFeedForward,
                3 => ObserverKind::Ekf,
                _ => {
                    return bad(
                        "observer_kind",
                        v,
                        "1 (thesis), 2 (own-turn feed-forward) or 3 (Kalman filter)",
                    )
                }
            }
        }
        ("use_observer", Boolean(v)) => params.use_observer = v,
        ("gain_schedule", Boolean(v)) => params.gain_schedule = v,
        ("K", Real(v)) => params.k = v,
        ("Kp", Real(v)) => params.kp = v,
        ("omega0", Real(v)) => params.omega0 = v,
        ("K1", Real(v)) => params.k1 = v,
        ("K2", Real(v)) => params.k2 = v,
        ("ekf_position_noise", Real(v)) => params.ekf_position_noise = v,
        ("ekf_accel_noise", Real(v)) => params.ekf_accel_noise = v,
        ("schedule_slope", Real(v)) => params.schedule_slope = v,
        ("schedule_offset", Real(v)) => params.schedule_offset = v,
        ("depth_setpoint", Real(v)) => params.depth_setpoint = v,
        ("depth_kp", Real(v)) => params.depth_kp = v,
        ("depth_ki", Real(v)) => params.depth_ki = v,
        ("elevator_limit", Real(v)) => params.elevator_limit = v,
        ("thrust", Real(v)) => params.thrust = v,
        ("turn_rate_limit", Real(v)) => params.turn_rate_limit = v,
        (name, value) => {
            return Err(ParamError::NoSuchSlot {
                name: name.to_owned(),
                value,
            })
        }
    }
    Ok(())
}

/// The controller's defaults with `assignments` applied in order: the parameters the native
/// backend flies, and those the FMU holds after the same assignments on its start values.
/// The error names the parameter at fault, so that a scenario error can point at the line
/// where it was set.
pub fn resolve(assignments: &[(String, ParamValue)]) -> Result<Params, ResolveError> {
    let mut params = Params::default();
    for (name, value) in assignments {
        apply(&mut params, name, *value).map_err(|error| ResolveError {
            name: name.clone(),
            error,
        })?;
    }
    params.validate().map_err(|e| ResolveError {
        name: e.name.to_owned(),
        error: ParamError::Refused(e.message),
    })?;
    Ok(params)
}
