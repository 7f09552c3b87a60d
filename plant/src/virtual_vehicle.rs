//! Scripted virtual vehicles (section 5.3.1): movers that the submarines "see" and that hold
//! their own motion regardless of the others, a straight line along a course or a circle.

use crate::state::{wrap_angle, VehicleState};

/// A virtual vehicle's planar state at one time.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VirtualState {
    /// m.
    pub x: f64,
    /// m.
    pub y: f64,
    /// Direction of travel (rad), from x toward y, in (-pi, pi].
    pub course: f64,
    /// m/s.
    pub speed: f64,
    /// d course / dt (rad/s).
    pub turn_rate: f64,
}

impl VirtualState {
    /// The state as a [`VehicleState`] at `depth` (level, no sideslip), e.g. to feed the
    /// motion-capture model alongside real vehicles.
    pub fn to_vehicle_state(&self, depth: f64) -> VehicleState {
        let (s, c) = self.course.sin_cos();
        VehicleState {
            position: [self.x, self.y, depth],
            velocity: [self.speed * c, self.speed * s, 0.0],
            velocity_body: [self.speed, 0.0, 0.0],
            roll: 0.0,
            pitch: 0.0,
            yaw: self.course,
            body_rates: [0.0, 0.0, self.turn_rate],
            course: self.course,
            speed: self.speed,
            sideslip: 0.0,
            depth,
            yaw_rate: self.turn_rate,
        }
    }
}

/// A scripted mover.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VirtualVehicle {
    /// Constant velocity from (x0, y0) at t = 0.
    Straight {
        /// Start x (m).
        x0: f64,
        /// Start y (m).
        y0: f64,
        /// Course (rad).
        course: f64,
        /// Speed (m/s).
        speed: f64,
    },
    /// Uniform circular motion about (center_x, center_y): position angle `phase0` at t = 0,
    /// counterclockwise in the (x, y) plane (positive turn rate, turning from x toward y) when
    /// `turn_rate_sign` > 0, clockwise when < 0.
    Circle {
        /// Centre x (m).
        center_x: f64,
        /// Centre y (m).
        center_y: f64,
        /// Radius (m), positive.
        radius: f64,
        /// Speed along the circle (m/s).
        speed: f64,
        /// Angle of the position about the centre at t = 0 (rad).
        phase0: f64,
        /// +1: turning from x toward y (positive turn rate); -1: the other way.
        turn_rate_sign: f64,
    },
}

impl VirtualVehicle {
    /// The state at time `t` (s).
    pub fn state_at(&self, t: f64) -> VirtualState {
        match *self {
            VirtualVehicle::Straight {
                x0,
                y0,
                course,
                speed,
            } => VirtualState {
                x: x0 + speed * t * course.cos(),
                y: y0 + speed * t * course.sin(),
                course: wrap_angle(course),
                speed,
                turn_rate: 0.0,
            },
            VirtualVehicle::Circle {
                center_x,
                center_y,
                radius,
                speed,
                phase0,
                turn_rate_sign,
            } => {
                let sign = if turn_rate_sign < 0.0 { -1.0 } else { 1.0 };
                let turn_rate = sign * speed / radius;
                let phase = phase0 + turn_rate * t;
                // The velocity is the derivative of the position: tangent, 90 degrees ahead of
                // the radius in the direction of travel.
                VirtualState {
                    x: center_x + radius * phase.cos(),
                    y: center_y + radius * phase.sin(),
                    course: wrap_angle(phase + sign * std::f64::consts::FRAC_PI_2),
                    speed,
                    turn_rate,
                }
            }
        }
    }
}
