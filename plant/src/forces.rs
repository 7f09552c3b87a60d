//! The forces and moments of (4.1) on one submarine, as pure functions of its state and its
//! actuator positions. Everything is in the body frame (b1 nose, b2 starboard, b3 belly),
//! about the centre of mass.
//!
//! Signs are those of (4.1) as written. With the fins at the stern (x_f < 0):
//! u_r > 0 gives F_r along +b2 at the stern, a negative yaw moment, and the boat turns to port;
//! u_e > 0 gives F_e along +b3 at the stern, a positive (nose-up) pitch moment, and a moving boat
//! rises.
//!
//! The free surface is the plane z = 0 (depth 0; depth < 0 is above the water), in open water
//! and in the tank alike. (4.1) is written for a hull under water; near the surface
//! [`immersion`] cuts the hull (a capsule, [`VehicleParams::hull_capsule`], centred at the
//! centre of buoyancy) into [`HULL_SLICES`] slices along b1 and finds, slice by slice in
//! closed form, the part of each circular cross-section below the water (a circular segment):
//! - buoyancy is rho V f g, f the submerged fraction of the capsule's volume (V stays the
//!   vehicle file's displaced volume: the capsule is only the hull's shape), acting at the
//!   centre of buoyancy moved by the centroid of the submerged part;
//! - drag, fin forces and rotational damping are scaled by f (the part out of the water
//!   feels no water; air is neglected);
//! - the motion of a hull that pierces the surface makes waves, which (4.1) has no term for:
//!   heave and pitch get a linear damping of ratio `surface_damping_ratio` against the
//!   hydrostatic stiffness of the waterplane, c_h = 2 zeta sqrt(rho g A_wp m) on the vertical
//!   velocity and c_p = 2 zeta sqrt(rho g I_wp I2) on the pitch rate, with A_wp and I_wp the
//!   waterplane's area and its second moment about the hull centre (b2 axis). Both vanish
//!   with the waterplane, so the terms fade in as the hull breaks the surface.
//!
//! A hull entirely below the surface takes the branch of (4.1) as written (f = 1 exactly,
//! no surface terms): the forces deep down are bit for bit those without a surface.

use crate::vehicle::VehicleParams;
use rapier3d_f64::glamx::DVec3;
use std::f64::consts::FRAC_PI_4;

/// Normalised actuator values: thrust u_t, rudder u_r, dive planes (elevator) u_e, each in
/// [-1, 1]. Signs as in (4.1): u_r > 0 turns the boat to port, u_e > 0 pitches the nose up.
///
/// One type for what is asked and what is reached: as a command (`Fleet::set_command`)
/// values outside [-1, 1] are clamped; as the positions the forces see
/// ([`body_wrench`], [`crate::actuators::Actuators::positions`]) they are the actuators'
/// state after clamping, deflection limits and lag.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActuatorCommand {
    /// u_t.
    pub thrust: f64,
    /// u_r.
    pub rudder: f64,
    /// u_e.
    pub elevator: f64,
}

/// What the forces depend on, all in the body frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyKinematics {
    /// Velocity of the centre of mass relative to the water, (u, v, w) along b1, b2, b3 (m/s).
    pub velocity: DVec3,
    /// Body rates (p, q, r) about b1, b2, b3 (rad/s).
    pub rates: DVec3,
    /// The inertial down direction g_z expressed in the body frame (unit vector).
    pub down: DVec3,
    /// Depth of the centre of mass below the free surface z = 0 (m; negative above it).
    pub depth: f64,
}

/// A force and a moment about the centre of mass, in the body frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wrench {
    /// N.
    pub force: DVec3,
    /// N m.
    pub moment: DVec3,
}

impl std::ops::Add for Wrench {
    type Output = Wrench;
    fn add(self, o: Wrench) -> Wrench {
        Wrench {
            force: self.force + o.force,
            moment: self.moment + o.moment,
        }
    }
}

impl Wrench {
    /// A force acting at `point` (body frame, from the centre of mass).
    pub fn at(force: DVec3, point: DVec3) -> Wrench {
        Wrench {
            force,
            moment: point.cross(force),
        }
    }

    /// True when every component is finite.
    pub fn is_finite(&self) -> bool {
        self.force.is_finite() && self.moment.is_finite()
    }
}

/// Every term of (4.1) plus rotational damping, separately (for tests and logging).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WrenchTerms {
    /// F_g = m g g_z, at the centre of mass.
    pub gravity: Wrench,
    /// F_b = -rho V g g_z, at the centre of buoyancy.
    pub buoyancy: Wrench,
    /// F_t = 35 u_t b1, along the axis.
    pub thrust: Wrench,
    /// F_d = -sum_i q_i S_i Cd_i b_i, at the centre of mass.
    pub drag: Wrench,
    /// F_r = 2 q_1 Sr sin(u_r pi/4) b2, at the fins.
    pub rudder: Wrench,
    /// F_e = 2 q_1 Se sin(u_e pi/4) b3, at the fins.
    pub elevator: Wrench,
    /// Rotational damping (not in (4.1)).
    pub damping: Wrench,
    /// Heave and pitch damping of a hull that pierces the surface (not in (4.1); zero when
    /// the hull is under water).
    pub surface: Wrench,
}

impl WrenchTerms {
    /// The sum of all terms.
    pub fn total(&self) -> Wrench {
        self.gravity
            + self.buoyancy
            + self.thrust
            + self.drag
            + self.rudder
            + self.elevator
            + self.damping
            + self.surface
    }
}

/// Dynamic pressure along one body axis, signed: q_i = rho v_i |v_i| / 2 (never v_i^2).
pub fn dynamic_pressure(water_density: f64, v: f64) -> f64 {
    0.5 * water_density * v * v.abs()
}

/// Slices of the hull's quadrature at the surface (midpoint rule along b1).
pub const HULL_SLICES: usize = 48;

/// How much of the hull is under water, from [`immersion`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Immersion {
    /// Submerged fraction f of the hull's volume, 0 to 1.
    pub fraction: f64,
    /// Centroid of the submerged part relative to the hull centre (the centre of buoyancy of
    /// the vehicle file), body frame (m); zero when fully submerged.
    pub centroid: DVec3,
    /// Waterplane area A_wp (m^2): the sum over slices of chord x slice length.
    pub waterplane_area: f64,
    /// Second moment of the waterplane about the hull centre along b1, I_wp (m^4).
    pub waterplane_inertia: f64,
}

impl Immersion {
    /// Entirely under water.
    pub const SUBMERGED: Immersion = Immersion {
        fraction: 1.0,
        centroid: DVec3::ZERO,
        waterplane_area: 0.0,
        waterplane_inertia: 0.0,
    };
}

/// Area and first moment (along the unit direction n) of the part {s > a} of a disk of
/// radius r, s the coordinate along n from the centre: a circular segment.
fn segment(r: f64, a: f64) -> (f64, f64) {
    if a <= -r {
        (std::f64::consts::PI * r * r, 0.0)
    } else if a >= r {
        (0.0, 0.0)
    } else {
        let c = (r * r - a * a).sqrt();
        let area = r * r * (a / r).acos() - a * c;
        (area, 2.0 / 3.0 * c * c * c)
    }
}

/// The submerged part of the hull of `params` whose centre of mass is at `depth` (m) with the
/// inertial down direction `down` in body axes. The hull is the capsule
/// [`VehicleParams::hull_capsule`] centred at the centre of buoyancy, cut into [`HULL_SLICES`]
/// disks across b1; each disk's wet part is a circular segment (closed form), its depth taken
/// at the disk's centre line.
pub fn immersion(params: &VehicleParams, depth: f64, down: DVec3) -> Immersion {
    let (half_cylinder, radius) = params.hull_capsule();
    let half = half_cylinder + radius;
    let cb = DVec3::from_array(params.centre_of_buoyancy);
    let centre_depth = depth + cb.dot(down);
    // The deepest the surface can cut: every point of the capsule is within `half` of its
    // centre along b1 and `radius` across.
    if centre_depth > half {
        return Immersion::SUBMERGED;
    }
    let across = DVec3::new(0.0, down.y, down.z);
    let c = across.length();
    let n = if c > 1e-12 { across / c } else { DVec3::Z };
    let dx = 2.0 * half / HULL_SLICES as f64;
    let (mut full, mut wet, mut moment) = (0.0, 0.0, DVec3::ZERO);
    let (mut area_wp, mut inertia_wp) = (0.0, 0.0);
    for i in 0..HULL_SLICES {
        let x = -half + (i as f64 + 0.5) * dx;
        let beyond = x.abs() - half_cylinder;
        let r = if beyond > 0.0 {
            (radius * radius - beyond * beyond).max(0.0).sqrt()
        } else {
            radius
        };
        full += std::f64::consts::PI * r * r * dx;
        let d = centre_depth + x * down.x;
        // Points of the disk at s along n are at depth d + s c: wet where s > -d / c.
        let (area, first) = if c > 1e-12 {
            segment(r, -d / c)
        } else if d > 0.0 {
            segment(r, -r)
        } else {
            (0.0, 0.0)
        };
        wet += area * dx;
        moment += (area * x * DVec3::X + first * n) * dx;
        if c > 1e-12 && (d / c).abs() < r {
            let chord = 2.0 * (r * r - (d / c) * (d / c)).sqrt();
            area_wp += chord * dx;
            inertia_wp += chord * x * x * dx;
        }
    }
    if wet >= full {
        return Immersion::SUBMERGED;
    }
    Immersion {
        fraction: wet / full,
        centroid: if wet > 0.0 { moment / wet } else { DVec3::ZERO },
        waterplane_area: area_wp,
        waterplane_inertia: inertia_wp,
    }
}

/// All terms of (4.1), the rotational damping and the surface terms for `params` in state
/// `kin` with actuator positions `act` (taken as given: clamping and limits are the actuator
/// model's job).
pub fn wrench_terms(
    params: &VehicleParams,
    kin: &BodyKinematics,
    act: &ActuatorCommand,
) -> WrenchTerms {
    let wet = immersion(params, kin.depth, kin.down);
    let mut t = submerged_terms(params, kin, act);
    if wet == Immersion::SUBMERGED {
        return t;
    }
    let f = wet.fraction;
    let rho = params.water_density;
    let g = params.gravity;
    let cb = DVec3::from_array(params.centre_of_buoyancy);
    t.buoyancy = Wrench::at(
        -rho * params.displaced_volume * f * g * kin.down,
        cb + wet.centroid,
    );
    for w in [&mut t.drag, &mut t.rudder, &mut t.elevator, &mut t.damping] {
        w.force *= f;
        w.moment *= f;
    }
    let zeta = params.surface_damping_ratio;
    let heave = 2.0 * zeta * (rho * g * wet.waterplane_area * params.mass).sqrt();
    let pitch = 2.0 * zeta * (rho * g * wet.waterplane_inertia * params.inertia[1]).sqrt();
    let vertical = kin.velocity.dot(kin.down);
    t.surface = Wrench {
        force: -heave * vertical * kin.down,
        moment: DVec3::new(0.0, -pitch * kin.rates.y, 0.0),
    };
    t
}

/// The terms of (4.1) as written, for a hull entirely under water.
fn submerged_terms(
    params: &VehicleParams,
    kin: &BodyKinematics,
    act: &ActuatorCommand,
) -> WrenchTerms {
    let rho = params.water_density;
    let g = params.gravity;
    let q = DVec3::new(
        dynamic_pressure(rho, kin.velocity.x),
        dynamic_pressure(rho, kin.velocity.y),
        dynamic_pressure(rho, kin.velocity.z),
    );
    let [s1, s2, s3] = params.reference_areas;
    let [cd1, cd2, cd3] = params.drag_coefficients;
    let fins = DVec3::from_array(params.fin_position);
    let cb = DVec3::from_array(params.centre_of_buoyancy);
    // (4.1), term by term.
    let gravity = Wrench::at(params.mass * g * kin.down, DVec3::ZERO);
    let buoyancy = Wrench::at(-rho * params.displaced_volume * g * kin.down, cb);
    let thrust = Wrench::at(DVec3::X * params.max_thrust * act.thrust, DVec3::ZERO);
    let drag = Wrench::at(
        -DVec3::new(q.x * s1 * cd1, q.y * s2 * cd2, q.z * s3 * cd3),
        DVec3::ZERO,
    );
    let rudder = Wrench::at(
        DVec3::Y * 2.0 * q.x * params.rudder_area * (act.rudder * FRAC_PI_4).sin(),
        fins,
    );
    let elevator = Wrench::at(
        DVec3::Z * 2.0 * q.x * params.elevator_area * (act.elevator * FRAC_PI_4).sin(),
        fins,
    );
    let damping = Wrench {
        force: DVec3::ZERO,
        moment: rotational_damping(params, kin.velocity.x, kin.rates),
    };
    WrenchTerms {
        gravity,
        buoyancy,
        thrust,
        drag,
        rudder,
        elevator,
        damping,
        surface: Wrench::default(),
    }
}

/// The total body wrench: the sum of [`wrench_terms`].
pub fn body_wrench(params: &VehicleParams, kin: &BodyKinematics, act: &ActuatorCommand) -> Wrench {
    wrench_terms(params, kin, act).total()
}

/// Rotational damping moment: tau_i = -(linear_i w_i + speed_i |u| w_i + quadratic_i w_i |w_i|).
pub fn rotational_damping(params: &VehicleParams, forward_speed: f64, rates: DVec3) -> DVec3 {
    let d = &params.rotational_damping;
    let w = rates.to_array();
    let tau: [f64; 3] = std::array::from_fn(|i| {
        -(d.linear[i] * w[i]
            + d.speed[i] * forward_speed.abs() * w[i]
            + d.quadratic[i] * w[i] * w[i].abs())
    });
    DVec3::from_array(tau)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn level(velocity: DVec3) -> BodyKinematics {
        BodyKinematics {
            velocity,
            rates: DVec3::ZERO,
            down: DVec3::Z,
            depth: 2.0,
        }
    }

    #[test]
    fn fin_signs_are_those_of_4_1() {
        let p = VehicleParams::albacore();
        let kin = level(DVec3::X * 1.3);
        let rudder = wrench_terms(
            &p,
            &kin,
            &ActuatorCommand {
                rudder: 0.5,
                ..Default::default()
            },
        )
        .rudder;
        // Stern pushed to starboard, nose to port: negative yaw moment.
        assert!(rudder.force.y > 0.0 && rudder.moment.z < 0.0);
        let q1 = 0.5 * 998.0 * 1.3 * 1.3;
        assert!((rudder.force.y - 2.0 * q1 * 0.0019 * (0.5 * FRAC_PI_4).sin()).abs() < 1e-12);
        assert!((rudder.moment.z - (-0.42 * rudder.force.y)).abs() < 1e-12);
        let elevator = wrench_terms(
            &p,
            &kin,
            &ActuatorCommand {
                elevator: 0.5,
                ..Default::default()
            },
        )
        .elevator;
        // Stern pushed down (+b3), nose up: positive pitch moment.
        assert!(elevator.force.z > 0.0 && elevator.moment.y > 0.0);
    }

    #[test]
    fn drag_uses_v_abs_v_and_buoyancy_restores() {
        let p = VehicleParams::albacore();
        let back = wrench_terms(
            &p,
            &level(DVec3::new(-2.0, 0.5, -0.3)),
            &ActuatorCommand::default(),
        );
        assert!(back.drag.force.x > 0.0 && back.drag.force.y < 0.0 && back.drag.force.z > 0.0);
        assert!((back.drag.force.x - 0.5 * 998.0 * 4.0 * 0.0214 * 0.2).abs() < 1e-12);
        // Rolled to starboard (g_z has a +b2 component): the moment rolls it back.
        let roll = 0.2_f64;
        let kin = BodyKinematics {
            velocity: DVec3::ZERO,
            rates: DVec3::ZERO,
            down: DVec3::new(0.0, roll.sin(), roll.cos()),
            depth: 2.0,
        };
        let t = wrench_terms(&p, &kin, &ActuatorCommand::default());
        assert!(t.buoyancy.moment.x < 0.0);
        let hand = -998.0 * 7.845e-3 * 9.81 * 0.01 * roll.sin();
        assert!((t.buoyancy.moment.x - hand).abs() < 1e-12);
        // Gravity and buoyancy net to the 0.38 N lift, upward (against g_z).
        let net = t.gravity.force + t.buoyancy.force;
        assert!((net + p.net_lift() * kin.down).length() < 1e-12);
    }
}
