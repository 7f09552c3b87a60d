//! The floor the plant is measured against: the same 6-DOF equations and the same force
//! model ([`plant::forces::body_wrench`], i.e. (4.1) plus the rotational damping), integrated
//! by one classical RK4 step per physics step, with no physics engine around it.
//!
//! The state is the position (inertial), the body velocity (u, v, w), the attitude
//! quaternion (body to inertial) and the body rates (p, q, r):
//! - x' = q v,
//! - m (v' + w x v) = F (section 4.2, body frame),
//! - q' = q (0, w) / 2,
//! - I w' = M - w x I w (the gyroscopic term).
//!
//! Commands are applied as given (ideal actuators).

use plant::forces::{body_wrench, ActuatorCommand, BodyKinematics};
use plant::vehicle::VehicleParams;
use rapier3d_f64::glamx::{DQuat, DVec3};

/// One vehicle's state for the RK4 floor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidState {
    /// Centre of mass, inertial (m).
    pub position: DVec3,
    /// Velocity along b1, b2, b3 (m/s).
    pub velocity_body: DVec3,
    /// Body to inertial.
    pub attitude: DQuat,
    /// (p, q, r) (rad/s).
    pub body_rates: DVec3,
}

/// d/dt of a [`RigidState`] (the quaternion's derivative is not a unit quaternion).
#[derive(Clone, Copy, Debug)]
struct Rate {
    position: DVec3,
    velocity_body: DVec3,
    attitude: DQuat,
    body_rates: DVec3,
}

fn derivative(p: &VehicleParams, s: &RigidState, act: &ActuatorCommand) -> Rate {
    let kin = BodyKinematics {
        velocity: s.velocity_body,
        rates: s.body_rates,
        down: s.attitude.inverse() * DVec3::Z,
        depth: s.position.z,
    };
    let w = body_wrench(p, &kin, act);
    let inertia = DVec3::from_array(p.inertia);
    let omega = s.body_rates;
    Rate {
        position: s.attitude * s.velocity_body,
        velocity_body: w.force / p.mass - omega.cross(s.velocity_body),
        attitude: s.attitude * DQuat::from_xyzw(omega.x, omega.y, omega.z, 0.0) * 0.5,
        body_rates: (w.moment - omega.cross(inertia * omega)) / inertia,
    }
}

fn advance(s: &RigidState, d: &Rate, h: f64) -> RigidState {
    RigidState {
        position: s.position + d.position * h,
        velocity_body: s.velocity_body + d.velocity_body * h,
        attitude: s.attitude + d.attitude * h,
        body_rates: s.body_rates + d.body_rates * h,
    }
}

/// One classical RK4 step of length `h` with the actuator positions `act` held; the
/// attitude is renormalised after the step.
pub fn rk4_step(p: &VehicleParams, s: &RigidState, act: &ActuatorCommand, h: f64) -> RigidState {
    let k1 = derivative(p, s, act);
    let k2 = derivative(p, &advance(s, &k1, 0.5 * h), act);
    let k3 = derivative(p, &advance(s, &k2, 0.5 * h), act);
    let k4 = derivative(p, &advance(s, &k3, h), act);
    let sixth = h / 6.0;
    RigidState {
        position: s.position
            + (k1.position + 2.0 * k2.position + 2.0 * k3.position + k4.position) * sixth,
        velocity_body: s.velocity_body
            + (k1.velocity_body
                + 2.0 * k2.velocity_body
                + 2.0 * k3.velocity_body
                + k4.velocity_body)
                * sixth,
        attitude: (s.attitude
            + (k1.attitude + k2.attitude * 2.0 + k3.attitude * 2.0 + k4.attitude) * sixth)
            .normalize(),
        body_rates: s.body_rates
            + (k1.body_rates + 2.0 * k2.body_rates + 2.0 * k3.body_rates + k4.body_rates) * sixth,
    }
}
