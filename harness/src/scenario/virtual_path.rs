//! Virtual vehicles: scripted paths that the controlled vehicles see as neighbours
//! (section 5.3.1). They are not controlled and are measured exactly, as on the testbed,
//! where the virtual vehicle lived in the control computer.

use plant::virtual_vehicle::VirtualVehicle;

use super::file::{VirtualKind, VirtualSection};
use super::source::{ScenarioError, SourceMap};

/// A virtual vehicle's path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum VirtualSpec {
    /// From (x, y) along `course` at `speed`.
    Straight {
        /// Start, north, m.
        x: f64,
        /// Start, east, m.
        y: f64,
        /// Course, rad.
        course: f64,
        /// Speed, m/s.
        speed: f64,
    },
    /// Around `center` at `radius`, starting at polar angle `phase` about the centre,
    /// counter-clockwise (turning from x toward y) or not, at `speed`.
    Circle {
        /// Centre (x, y), m.
        center: [f64; 2],
        /// Radius, m.
        radius: f64,
        /// Starting polar angle about the centre, rad.
        phase: f64,
        /// Turning from x toward y.
        counter_clockwise: bool,
        /// Speed along the circle, m/s.
        speed: f64,
    },
}

pub use plant::virtual_vehicle::VirtualState;

impl VirtualSpec {
    pub(super) fn from_section(
        v: &VirtualSection,
        at: &str,
        map: &SourceMap,
    ) -> Result<Self, ScenarioError> {
        let key = |field: &str| format!("{at}.{field}");
        if !(v.speed.is_finite() && v.speed >= 0.0) {
            return Err(map.error_at(
                &key("speed"),
                format!("must be a speed >= 0 m/s, got {}", v.speed),
            ));
        }
        let finite = |field: &str, value: f64| {
            if value.is_finite() {
                Ok(value)
            } else {
                Err(map.error_at(&key(field), format!("must be finite, got {value}")))
            }
        };
        match v.kind {
            VirtualKind::Straight => {
                for (field, given) in [
                    ("center", v.center.is_some()),
                    ("radius", v.radius.is_some()),
                ] {
                    if given {
                        return Err(map.error_at(
                            &key(field),
                            "belongs to kind = \"circle\", not \"straight\"",
                        ));
                    }
                }
                let need = |field: &str, value: Option<f64>| {
                    value
                        .ok_or_else(|| {
                            map.error_at(at, format!("kind = \"straight\" needs `{field}`"))
                        })
                        .and_then(|v| finite(field, v))
                };
                Ok(Self::Straight {
                    x: need("x", v.x)?,
                    y: need("y", v.y)?,
                    course: need("course", v.course)?,
                    speed: v.speed,
                })
            }
            VirtualKind::Circle => {
                for (field, given) in [
                    ("x", v.x.is_some()),
                    ("y", v.y.is_some()),
                    ("course", v.course.is_some()),
                ] {
                    if given {
                        return Err(map.error_at(&key(field), "belongs to kind = \"straight\"; a circle starts at `phase` about `center`"));
                    }
                }
                let center = v
                    .center
                    .ok_or_else(|| map.error_at(at, "kind = \"circle\" needs `center = [x, y]`"))?;
                finite("center", center[0])?;
                finite("center", center[1])?;
                let radius = v
                    .radius
                    .ok_or_else(|| map.error_at(at, "kind = \"circle\" needs `radius`"))?;
                if !(radius.is_finite() && radius > 0.0) {
                    return Err(map.error_at(
                        &key("radius"),
                        format!("must be a positive radius in m, got {radius}"),
                    ));
                }
                Ok(Self::Circle {
                    center,
                    radius,
                    phase: finite("phase", v.phase)?,
                    counter_clockwise: v.counter_clockwise,
                    speed: v.speed,
                })
            }
        }
    }

    /// The plant's scripted mover for this path.
    pub fn vehicle(&self) -> VirtualVehicle {
        match *self {
            Self::Straight {
                x,
                y,
                course,
                speed,
            } => VirtualVehicle::Straight {
                x0: x,
                y0: y,
                course,
                speed,
            },
            Self::Circle {
                center,
                radius,
                phase,
                counter_clockwise,
                speed,
            } => VirtualVehicle::Circle {
                center_x: center[0],
                center_y: center[1],
                radius,
                speed,
                phase0: phase,
                turn_rate_sign: if counter_clockwise { 1.0 } else { -1.0 },
            },
        }
    }

    /// The state at time `t`, s (`plant::virtual_vehicle`, in closed form).
    pub fn state_at(&self, t: f64) -> VirtualState {
        self.vehicle().state_at(t)
    }
}
