//! The vehicle file as written (every value with its place in the text), and its validation
//! into [`VehicleParams`].

use super::{
    ActuatorDynamics, ActuatorParams, AutopilotParams, ParamsError, RotationalDamping,
    VehicleParams,
};
use serde::Deserialize;
use serde_spanned::Spanned;
use std::ops::Range;

type S<T> = Spanned<T>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    name: String,
    table_4_1: RawTable41,
    hydrodynamics: RawHydro,
    rotational_damping: RawDamping,
    actuators: RawActuators,
    #[serde(default)]
    autopilot: Option<RawAutopilot>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAutopilot {
    gain: S<f64>,
    integral_gain: S<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTable41 {
    mass: S<f64>,
    length: S<f64>,
    width: S<f64>,
    height: S<f64>,
    inertia: S<[f64; 3]>,
    s1: S<f64>,
    s2: S<f64>,
    s3: S<f64>,
    se: S<f64>,
    sr: S<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawHydro {
    water_density: S<f64>,
    displaced_volume: S<f64>,
    gravity: S<f64>,
    drag_coefficients: S<[f64; 3]>,
    max_thrust: S<f64>,
    centre_of_buoyancy: S<[f64; 3]>,
    fin_position: S<[f64; 3]>,
    #[serde(default)]
    surface_damping_ratio: Option<S<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDamping {
    linear: S<[f64; 3]>,
    speed: S<[f64; 3]>,
    quadratic: S<[f64; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawActuators {
    fin_deflection_limit_deg: S<f64>,
    rudder: RawDynamics,
    elevator: RawDynamics,
    thrust: RawDynamics,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDynamics {
    #[serde(default)]
    rate_limit: Option<S<f64>>,
    time_constant: S<f64>,
}

/// Parses `text` (named `origin` in errors) into validated parameters.
pub(super) fn parse(text: &str, origin: &str) -> Result<VehicleParams, ParamsError> {
    let raw: RawFile = toml::from_str(text).map_err(|e| toml_error(text, origin, &e))?;
    Checker { text, origin }.build(raw)
}

/// Turns a toml error into one naming the line and, where the text shows it, the key.
fn toml_error(text: &str, origin: &str, error: &toml::de::Error) -> ParamsError {
    let message = error.message().trim().to_string();
    let Some(span) = error.span() else {
        return ParamsError::Invalid {
            origin: origin.to_string(),
            line: 0,
            key: None,
            message,
        };
    };
    let line = line_of(text, span.start);
    // "missing field `x`" points at the table; "unknown field `x`" at the key; a wrong type at
    // the value. In every case the dotted key is the table header above plus the key on the line
    // (or the missing field's name).
    let section = section_above(text, span.start);
    let key_on_line = key_on_line(text, span.start);
    let missing = field_in_message(&message, "missing field `");
    let key = match (missing, key_on_line) {
        (Some(field), _) => Some(join(&section, &field)),
        (None, Some(k)) => Some(join(&section, &k)),
        (None, None) => None,
    };
    ParamsError::Invalid {
        origin: origin.to_string(),
        line,
        key,
        message,
    }
}

fn join(section: &str, key: &str) -> String {
    if section.is_empty() {
        key.to_string()
    } else {
        format!("{section}.{key}")
    }
}

fn field_in_message(message: &str, prefix: &str) -> Option<String> {
    let start = message.find(prefix)? + prefix.len();
    let rest = &message[start..];
    Some(rest[..rest.find('`')?].to_string())
}

/// 1-based line of byte offset `at`.
fn line_of(text: &str, at: usize) -> usize {
    let at = at.min(text.len());
    text.as_bytes()[..at]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

fn line_text(text: &str, at: usize) -> &str {
    let at = at.min(text.len());
    let start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let end = text[at..].find('\n').map_or(text.len(), |i| at + i);
    &text[start..end]
}

/// The key assigned on the line holding `at` (`key = value`), if any.
fn key_on_line(text: &str, at: usize) -> Option<String> {
    let line = line_text(text, at).trim();
    if line.starts_with('[') || line.starts_with('#') {
        return None;
    }
    let eq = line.find('=')?;
    let key = line[..eq].trim().trim_matches('"');
    (!key.is_empty()).then(|| key.to_string())
}

/// The `[table]` header governing byte offset `at` ("" at the top level).
fn section_above(text: &str, at: usize) -> String {
    let at = at.min(text.len());
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    // If `at` is on a header line itself (a missing field reported on its table), use it.
    let head = line_text(text, at).trim();
    if head.starts_with('[') {
        return header_name(head);
    }
    text[..line_start]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('['))
        .map(header_name)
        .unwrap_or_default()
}

fn header_name(line: &str) -> String {
    let inner = line.trim_start_matches('[');
    inner[..inner.find(']').unwrap_or(inner.len())]
        .trim()
        .to_string()
}

struct Checker<'a> {
    text: &'a str,
    origin: &'a str,
}

impl Checker<'_> {
    fn error(&self, span: Range<usize>, key: &str, message: String) -> ParamsError {
        ParamsError::Invalid {
            origin: self.origin.to_string(),
            line: line_of(self.text, span.start),
            key: Some(key.to_string()),
            message,
        }
    }

    fn finite(&self, v: &S<f64>, key: &str) -> Result<f64, ParamsError> {
        let x = *v.get_ref();
        if x.is_finite() {
            Ok(x)
        } else {
            Err(self.error(v.span(), key, format!("must be a finite number, got {x}")))
        }
    }

    fn positive(&self, v: &S<f64>, key: &str) -> Result<f64, ParamsError> {
        let x = self.finite(v, key)?;
        if x > 0.0 {
            Ok(x)
        } else {
            Err(self.error(v.span(), key, format!("must be positive, got {x}")))
        }
    }

    fn non_negative(&self, v: &S<f64>, key: &str) -> Result<f64, ParamsError> {
        let x = self.finite(v, key)?;
        if x >= 0.0 {
            Ok(x)
        } else {
            Err(self.error(v.span(), key, format!("must not be negative, got {x}")))
        }
    }

    fn finite3(&self, v: &S<[f64; 3]>, key: &str) -> Result<[f64; 3], ParamsError> {
        let a = *v.get_ref();
        if a.iter().all(|x| x.is_finite()) {
            Ok(a)
        } else {
            Err(self.error(v.span(), key, format!("must be finite numbers, got {a:?}")))
        }
    }

    fn positive3(&self, v: &S<[f64; 3]>, key: &str) -> Result<[f64; 3], ParamsError> {
        let a = self.finite3(v, key)?;
        if a.iter().all(|&x| x > 0.0) {
            Ok(a)
        } else {
            Err(self.error(v.span(), key, format!("must all be positive, got {a:?}")))
        }
    }

    fn non_negative3(&self, v: &S<[f64; 3]>, key: &str) -> Result<[f64; 3], ParamsError> {
        let a = self.finite3(v, key)?;
        if a.iter().all(|&x| x >= 0.0) {
            Ok(a)
        } else {
            Err(self.error(v.span(), key, format!("must not be negative, got {a:?}")))
        }
    }

    fn dynamics(&self, d: &RawDynamics, section: &str) -> Result<ActuatorDynamics, ParamsError> {
        let rate_limit = match &d.rate_limit {
            Some(r) => Some(self.positive(r, &format!("{section}.rate_limit"))?),
            None => None,
        };
        Ok(ActuatorDynamics {
            rate_limit,
            time_constant: self
                .non_negative(&d.time_constant, &format!("{section}.time_constant"))?,
        })
    }

    fn build(&self, raw: RawFile) -> Result<VehicleParams, ParamsError> {
        let t = &raw.table_4_1;
        let inertia = self.positive3(&t.inertia, "table_4_1.inertia")?;
        // A rigid body's principal moments obey I_i <= I_j + I_k (each is an integral of a sum
        // of two squared coordinates).
        for i in 0..3 {
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            if inertia[i] > inertia[j] + inertia[k] {
                return Err(self.error(
                    t.inertia.span(),
                    "table_4_1.inertia",
                    format!(
                        "violates the triangle inequality: I{} = {} > I{} + I{} = {}",
                        i + 1,
                        inertia[i],
                        j + 1,
                        k + 1,
                        inertia[j] + inertia[k]
                    ),
                ));
            }
        }
        let h = &raw.hydrodynamics;
        let d = &raw.rotational_damping;
        let a = &raw.actuators;
        let limit_deg = self.positive(
            &a.fin_deflection_limit_deg,
            "actuators.fin_deflection_limit_deg",
        )?;
        if limit_deg > 90.0 {
            return Err(self.error(
                a.fin_deflection_limit_deg.span(),
                "actuators.fin_deflection_limit_deg",
                format!("must be at most 90 degrees, got {limit_deg}"),
            ));
        }
        let params = VehicleParams {
            name: raw.name.clone(),
            mass: self.positive(&t.mass, "table_4_1.mass")?,
            length: self.positive(&t.length, "table_4_1.length")?,
            width: self.positive(&t.width, "table_4_1.width")?,
            height: self.positive(&t.height, "table_4_1.height")?,
            inertia,
            reference_areas: [
                self.positive(&t.s1, "table_4_1.s1")?,
                self.positive(&t.s2, "table_4_1.s2")?,
                self.positive(&t.s3, "table_4_1.s3")?,
            ],
            elevator_area: self.non_negative(&t.se, "table_4_1.se")?,
            rudder_area: self.non_negative(&t.sr, "table_4_1.sr")?,
            water_density: self.positive(&h.water_density, "hydrodynamics.water_density")?,
            displaced_volume: self
                .positive(&h.displaced_volume, "hydrodynamics.displaced_volume")?,
            gravity: self.non_negative(&h.gravity, "hydrodynamics.gravity")?,
            drag_coefficients: self
                .non_negative3(&h.drag_coefficients, "hydrodynamics.drag_coefficients")?,
            max_thrust: self.non_negative(&h.max_thrust, "hydrodynamics.max_thrust")?,
            centre_of_buoyancy: self
                .finite3(&h.centre_of_buoyancy, "hydrodynamics.centre_of_buoyancy")?,
            fin_position: self.finite3(&h.fin_position, "hydrodynamics.fin_position")?,
            surface_damping_ratio: match &h.surface_damping_ratio {
                Some(z) => self.non_negative(z, "hydrodynamics.surface_damping_ratio")?,
                None => super::DEFAULT_SURFACE_DAMPING_RATIO,
            },
            rotational_damping: RotationalDamping {
                linear: self.non_negative3(&d.linear, "rotational_damping.linear")?,
                speed: self.non_negative3(&d.speed, "rotational_damping.speed")?,
                quadratic: self.non_negative3(&d.quadratic, "rotational_damping.quadratic")?,
            },
            actuators: ActuatorParams {
                fin_deflection_limit: limit_deg.to_radians(),
                rudder: self.dynamics(&a.rudder, "actuators.rudder")?,
                elevator: self.dynamics(&a.elevator, "actuators.elevator")?,
                thrust: self.dynamics(&a.thrust, "actuators.thrust")?,
            },
            autopilot: match &raw.autopilot {
                Some(ap) => AutopilotParams {
                    gain: self.positive(&ap.gain, "autopilot.gain")?,
                    integral_gain: self
                        .non_negative(&ap.integral_gain, "autopilot.integral_gain")?,
                },
                None => AutopilotParams::default(),
            },
        };
        Ok(params)
    }
}
