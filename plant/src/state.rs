//! The state a vehicle reports, and the attitude conventions: 3-2-1 Euler angles (yaw psi,
//! pitch theta, roll phi; section 4.2), course = direction of the horizontal velocity,
//! sideslip = yaw - course (eq. 4.4 uses psi - beta as the course).

use rapier3d_f64::glamx::{DQuat, DVec3};
use std::f64::consts::PI;

/// One vehicle's state in the inertial frame (x north, y east, z down) and its body frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VehicleState {
    /// Centre of mass (m), inertial.
    pub position: [f64; 3],
    /// Velocity of the centre of mass (m/s), inertial.
    pub velocity: [f64; 3],
    /// Velocity (u, v, w) along b1, b2, b3 (m/s).
    pub velocity_body: [f64; 3],
    /// Roll phi (rad), 3-2-1 sequence.
    pub roll: f64,
    /// Pitch theta (rad), 3-2-1 sequence, positive nose up.
    pub pitch: f64,
    /// Yaw psi (rad) in (-pi, pi], from x toward y.
    pub yaw: f64,
    /// Body rates (p, q, r) about b1, b2, b3 (rad/s).
    pub body_rates: [f64; 3],
    /// Course (rad): the direction of the horizontal velocity, from x toward y, in (-pi, pi].
    /// Equal to the yaw when the boat is not moving horizontally.
    pub course: f64,
    /// Horizontal speed (m/s).
    pub speed: f64,
    /// Sideslip yaw - course (rad), wrapped to (-pi, pi].
    pub sideslip: f64,
    /// Depth (m): the z coordinate (down positive; the free surface is z = 0).
    pub depth: f64,
    /// Euler yaw rate d psi / dt = (q sin phi + r cos phi) / cos theta (rad/s) (section 4.2).
    pub yaw_rate: f64,
}

/// Wraps an angle to (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * PI);
    if w > PI {
        w - 2.0 * PI
    } else {
        w
    }
}

/// The attitude quaternion (body to inertial) of 3-2-1 Euler angles: R = Rz(yaw) Ry(pitch) Rx(roll).
pub fn attitude_from_euler(roll: f64, pitch: f64, yaw: f64) -> DQuat {
    DQuat::from_rotation_z(yaw) * DQuat::from_rotation_y(pitch) * DQuat::from_rotation_x(roll)
}

/// 3-2-1 Euler angles (roll, pitch, yaw) of an attitude quaternion (body to inertial).
pub fn euler_from_attitude(q: DQuat) -> (f64, f64, f64) {
    // Columns of R are the body axes in inertial coordinates.
    let b1 = q * DVec3::X;
    let b2 = q * DVec3::Y;
    let b3 = q * DVec3::Z;
    // R = Rz Ry Rx: R31 = -sin(pitch), R21 / R11 = tan(yaw), R32 / R33 = tan(roll).
    let pitch = (-b1.z).clamp(-1.0, 1.0).asin();
    let yaw = yaw_of_axis(b1);
    let roll = b2.z.atan2(b3.z);
    (roll, pitch, yaw)
}

/// The yaw of a body whose b1 axis is `b1` (inertial components), wrapped to (-pi, pi].
fn yaw_of_axis(b1: DVec3) -> f64 {
    wrap_angle(b1.y.atan2(b1.x))
}

/// The course of [`VehicleState::from_motion`] alone (the same operations, so the same bits):
/// the direction of the horizontal `velocity`, or the yaw of `attitude` when the body is not
/// moving horizontally. A fraction of the cost of the whole state, for the per-step course rate.
pub fn course_of_motion(velocity: DVec3, attitude: DQuat) -> f64 {
    course_given_yaw(velocity, || yaw_of_axis(attitude * DVec3::X))
}

/// The course of a body moving at `velocity` whose yaw `yaw` gives (called only at rest).
fn course_given_yaw(velocity: DVec3, yaw: impl FnOnce() -> f64) -> f64 {
    let speed = velocity.x.hypot(velocity.y);
    if speed > 1e-12 {
        velocity.y.atan2(velocity.x)
    } else {
        yaw()
    }
}

impl VehicleState {
    /// The state of a body at `position` with inertial `velocity`, `attitude` (body to
    /// inertial) and inertial angular velocity `angvel`.
    pub fn from_motion(position: DVec3, velocity: DVec3, attitude: DQuat, angvel: DVec3) -> Self {
        let inv = attitude.inverse();
        let velocity_body = inv * velocity;
        let rates = inv * angvel;
        let (roll, pitch, yaw) = euler_from_attitude(attitude);
        let speed = velocity.x.hypot(velocity.y);
        let course = course_given_yaw(velocity, || yaw);
        let yaw_rate = (rates.y * roll.sin() + rates.z * roll.cos()) / pitch.cos();
        VehicleState {
            position: position.to_array(),
            velocity: velocity.to_array(),
            velocity_body: velocity_body.to_array(),
            roll,
            pitch,
            yaw,
            body_rates: rates.to_array(),
            course,
            speed,
            sideslip: wrap_angle(yaw - course),
            depth: position.z,
            yaw_rate,
        }
    }

    /// The attitude quaternion (body to inertial) of this state's Euler angles.
    pub fn attitude(&self) -> DQuat {
        attitude_from_euler(self.roll, self.pitch, self.yaw)
    }

    /// True when every number is finite.
    pub fn is_finite(&self) -> bool {
        self.position
            .iter()
            .chain(&self.velocity)
            .chain(&self.velocity_body)
            .chain(&self.body_rates)
            .chain(&[
                self.roll,
                self.pitch,
                self.yaw,
                self.course,
                self.speed,
                self.yaw_rate,
            ])
            .all(|x| x.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_round_trip_and_course() {
        for &(r, p, y) in &[(0.1, -0.2, 2.9), (-1.0, 0.7, -3.0), (0.0, 0.0, 0.0)] {
            let (r2, p2, y2) = euler_from_attitude(attitude_from_euler(r, p, y));
            assert!(
                (r - r2).abs() < 1e-12
                    && (p - p2).abs() < 1e-12
                    && wrap_angle(y - y2).abs() < 1e-12
            );
        }
        // Nose up is positive pitch: b1 points up (negative z).
        assert!((attitude_from_euler(0.0, 0.3, 0.0) * DVec3::X).z < 0.0);
        let q = attitude_from_euler(0.0, 0.0, 1.0);
        // Moving along y with the nose at yaw 1: course pi/2, sideslip 1 - pi/2.
        let s =
            VehicleState::from_motion(DVec3::new(0.0, 0.0, 2.0), DVec3::Y * 2.0, q, DVec3::ZERO);
        assert!((s.course - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((s.sideslip - (1.0 - std::f64::consts::FRAC_PI_2)).abs() < 1e-12);
        assert_eq!((s.speed, s.depth), (2.0, 2.0));
        assert_eq!(wrap_angle(3.0 * PI), PI);
    }
}
