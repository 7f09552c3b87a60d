//! An independent reference model: the 6-DOF equations of section 4.1/4.2 written out here from
//! the text, with plain arrays and its own quaternion algebra, integrated by classical RK4.
//! It reads the parameter values from `VehicleParams` but none of the plant's code.
#![allow(dead_code)]

use plant::vehicle::VehicleParams;
use std::f64::consts::PI;

pub type V3 = [f64; 3];
/// Quaternion (w, x, y, z), body to inertial.
pub type Q = [f64; 4];

pub fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
pub fn scale(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
pub fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
pub fn norm(a: V3) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}
fn qmul(a: Q, b: Q) -> Q {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}
fn qconj(a: Q) -> Q {
    [a[0], -a[1], -a[2], -a[3]]
}
/// Rotates body vector `v` to inertial with `q`.
pub fn rotate(q: Q, v: V3) -> V3 {
    let r = qmul(qmul(q, [0.0, v[0], v[1], v[2]]), qconj(q));
    [r[1], r[2], r[3]]
}
pub fn rotate_inv(q: Q, v: V3) -> V3 {
    rotate(qconj(q), v)
}
/// 3-2-1: q = qz(yaw) qy(pitch) qx(roll).
pub fn quat_from_euler(roll: f64, pitch: f64, yaw: f64) -> Q {
    let qz = [(yaw / 2.0).cos(), 0.0, 0.0, (yaw / 2.0).sin()];
    let qy = [(pitch / 2.0).cos(), 0.0, (pitch / 2.0).sin(), 0.0];
    let qx = [(roll / 2.0).cos(), (roll / 2.0).sin(), 0.0, 0.0];
    qmul(qmul(qz, qy), qx)
}
/// (roll, pitch, yaw) from the standard quaternion formulas.
pub fn euler_from_quat(q: Q) -> (f64, f64, f64) {
    let [w, x, y, z] = q;
    let roll = (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y));
    let pitch = (2.0 * (w * y - z * x)).clamp(-1.0, 1.0).asin();
    let yaw = (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z));
    (roll, pitch, yaw)
}

pub fn wrap(a: f64) -> f64 {
    let mut w = a % (2.0 * PI);
    if w > PI {
        w -= 2.0 * PI;
    }
    if w <= -PI {
        w += 2.0 * PI;
    }
    w
}

/// Inertial position, body velocity, attitude, body rates.
#[derive(Clone, Copy, Debug)]
pub struct RefState {
    pub x: V3,
    pub v: V3,
    pub q: Q,
    pub w: V3,
}

/// (thrust, rudder, elevator), normalised, applied as they are.
pub type Command = (f64, f64, f64);

/// Body force and moment of (4.1) plus the rotational damping, from the equations.
pub fn wrench(p: &VehicleParams, s: &RefState, u: Command) -> (V3, V3) {
    let rho = p.water_density;
    let g = p.gravity;
    let (ut, ur, ue) = u;
    let [uu, vv, ww] = s.v;
    // Dynamic pressures, signed.
    let q1 = 0.5 * rho * uu * uu.abs();
    let q2 = 0.5 * rho * vv * vv.abs();
    let q3 = 0.5 * rho * ww * ww.abs();
    let gz = rotate_inv(s.q, [0.0, 0.0, 1.0]);
    // F_g = m g g_z ; F_b = -rho V g g_z (at the centre of buoyancy).
    let f_g = scale(gz, p.mass * g);
    let f_b = scale(gz, -rho * p.displaced_volume * g);
    // F_t = 35 u_t b1 ; F_d per axis ; F_r = 2 q1 Sr sin(u_r pi/4) b2 ; F_e = 2 q1 Se sin(u_e pi/4) b3.
    let f_t = [p.max_thrust * ut, 0.0, 0.0];
    let f_d = [
        -q1 * p.reference_areas[0] * p.drag_coefficients[0],
        -q2 * p.reference_areas[1] * p.drag_coefficients[1],
        -q3 * p.reference_areas[2] * p.drag_coefficients[2],
    ];
    let f_r = [0.0, 2.0 * q1 * p.rudder_area * (ur * PI / 4.0).sin(), 0.0];
    let f_e = [0.0, 0.0, 2.0 * q1 * p.elevator_area * (ue * PI / 4.0).sin()];
    let force = add(add(add(f_g, f_b), add(f_t, f_d)), add(f_r, f_e));
    let m_b = cross(p.centre_of_buoyancy, f_b);
    let m_fins = cross(p.fin_position, add(f_r, f_e));
    let d = &p.rotational_damping;
    let m_d: V3 = std::array::from_fn(|i| {
        let wi = s.w[i];
        -(d.linear[i] * wi + d.speed[i] * uu.abs() * wi + d.quadratic[i] * wi * wi.abs())
    });
    (force, add(add(m_b, m_fins), m_d))
}

/// Time derivative of the state (Newton-Euler in the body frame, quaternion kinematics).
fn derivative(p: &VehicleParams, s: &RefState, u: Command) -> RefState {
    let (f, m) = wrench(p, s, u);
    let i = p.inertia;
    let xdot = rotate(s.q, s.v);
    // m (v' + w x v) = F
    let vdot = add(scale(f, 1.0 / p.mass), scale(cross(s.w, s.v), -1.0));
    // q' = q (0, w) / 2
    let qd = qmul(s.q, [0.0, s.w[0], s.w[1], s.w[2]]);
    let qdot = [qd[0] * 0.5, qd[1] * 0.5, qd[2] * 0.5, qd[3] * 0.5];
    // I w' = M - w x I w
    let iw = [i[0] * s.w[0], i[1] * s.w[1], i[2] * s.w[2]];
    let gyro = cross(s.w, iw);
    let wdot = [
        (m[0] - gyro[0]) / i[0],
        (m[1] - gyro[1]) / i[1],
        (m[2] - gyro[2]) / i[2],
    ];
    RefState {
        x: xdot,
        v: vdot,
        q: qdot,
        w: wdot,
    }
}

fn axpy(s: &RefState, d: &RefState, h: f64) -> RefState {
    RefState {
        x: add(s.x, scale(d.x, h)),
        v: add(s.v, scale(d.v, h)),
        q: [
            s.q[0] + d.q[0] * h,
            s.q[1] + d.q[1] * h,
            s.q[2] + d.q[2] * h,
            s.q[3] + d.q[3] * h,
        ],
        w: add(s.w, scale(d.w, h)),
    }
}

/// One classical RK4 step of length h with the command held.
pub fn rk4_step(p: &VehicleParams, s: &RefState, u: Command, h: f64) -> RefState {
    let k1 = derivative(p, s, u);
    let k2 = derivative(p, &axpy(s, &k1, h / 2.0), u);
    let k3 = derivative(p, &axpy(s, &k2, h / 2.0), u);
    let k4 = derivative(p, &axpy(s, &k3, h), u);
    let mut n = *s;
    for (j, v) in n.x.iter_mut().enumerate() {
        *v += h / 6.0 * (k1.x[j] + 2.0 * k2.x[j] + 2.0 * k3.x[j] + k4.x[j]);
    }
    for (j, v) in n.v.iter_mut().enumerate() {
        *v += h / 6.0 * (k1.v[j] + 2.0 * k2.v[j] + 2.0 * k3.v[j] + k4.v[j]);
    }
    for (j, v) in n.w.iter_mut().enumerate() {
        *v += h / 6.0 * (k1.w[j] + 2.0 * k2.w[j] + 2.0 * k3.w[j] + k4.w[j]);
    }
    for (j, v) in n.q.iter_mut().enumerate() {
        *v += h / 6.0 * (k1.q[j] + 2.0 * k2.q[j] + 2.0 * k3.q[j] + k4.q[j]);
    }
    let qn = (n.q.iter().map(|c| c * c).sum::<f64>()).sqrt();
    for c in n.q.iter_mut() {
        *c /= qn;
    }
    n
}
