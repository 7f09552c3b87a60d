//! The Neutral Buoyancy Research Facility tank of chapter 5 (50 ft across, 25 ft deep) as rapier
//! colliders: a cylinder wall and a floor. The vehicles carry their hull capsules here as in
//! open water (`contacts`); contacts happen physically (rapier's contact solver) and
//! are counted per run.
//!
//! The wall is a ring of thin fixed boxes whose inner faces are tangent to the cylinder. The
//! water surface z = 0 is not a collider: it is the free surface of the force model
//! ([`crate::forces`]), the same as in open water, so a positively buoyant boat that stops
//! floats up and lies in the surface with the freeboard its buoyancy gives. (Earlier versions
//! had a rigid lid at z = 0; there is none now, and the wall stands 0.5 m above the water.)
//!
//! Contact episodes are counted as `contacts` says, with the tank's
//! [`TankSpec::episode_gap`].

pub use crate::contacts::ContactCounts;

use crate::contacts::{hull_capsule, ContactBook, ContactMaterial, Part};
use crate::vehicle::VehicleParams;
use rapier3d_f64::glamx::DVec3;
use rapier3d_f64::prelude::*;
use std::f64::consts::PI;

/// The tank's geometry and contact properties.
#[derive(Debug, Clone, PartialEq)]
pub struct TankSpec {
    /// Inner radius of the cylinder wall (m). Default 7.62 (50 ft across).
    pub radius: f64,
    /// Depth of the floor below the free surface z = 0 (m). Default 7.62 (25 ft).
    pub depth: f64,
    /// Number of flat boxes approximating the wall. Default 128 (the polygon's inner faces
    /// stand at most R (1 / cos(pi/128) - 1) = 2 mm outside the cylinder at their edges).
    pub wall_segments: usize,
    /// Coulomb friction coefficient of every contact. Default 0.3 (a painted hull on
    /// tiles, wet).
    pub friction: f64,
    /// Restitution coefficient of every contact. Default 0.2 (water damps the bounce).
    pub restitution: f64,
    /// Two touches of one pair separated by less than this (s) are one episode. Default 0.25.
    pub episode_gap: f64,
}

impl Default for TankSpec {
    fn default() -> Self {
        let m = ContactMaterial::default();
        TankSpec {
            radius: 7.62,
            depth: 7.62,
            wall_segments: 128,
            friction: m.friction,
            restitution: m.restitution,
            episode_gap: m.episode_gap,
        }
    }
}

impl TankSpec {
    /// The material of every contact in this tank.
    pub(crate) fn material(&self) -> ContactMaterial {
        ContactMaterial {
            friction: self.friction,
            restitution: self.restitution,
            episode_gap: self.episode_gap,
        }
    }
}

/// The tank inside a fleet's world: its geometry (its colliders are in the fleet's
/// [`ContactBook`]).
pub(crate) struct Tank {
    spec: TankSpec,
}

/// Wall, floor and lid thickness (m); thick enough that nothing tunnels at these speeds.
const SLAB: f64 = 0.5;

/// A [`TankSpec`] the tank cannot be built from.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TankError {
    /// The radius or depth is not positive and finite.
    #[error("radius and depth must be positive, got {radius} and {depth}")]
    Size {
        /// The radius asked for (m).
        radius: f64,
        /// The depth asked for (m).
        depth: f64,
    },
    /// Too few wall segments to approximate the cylinder.
    #[error("wall_segments must be at least 8, got {0}")]
    WallSegments(usize),
    /// A negative friction, restitution or episode gap.
    #[error("friction, restitution and episode_gap must not be negative")]
    Negative,
}

/// Which boundary of the tank a starting hull crosses.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Outside {
    /// The hull reaches past the wall.
    #[error("{r:.3} m from the axis, hull reaches {reach:.3} m, wall at {wall} m")]
    Wall {
        /// The centre's distance from the axis (m).
        r: f64,
        /// How far from the axis the hull reaches (m).
        reach: f64,
        /// The wall's radius (m).
        wall: f64,
    },
    /// The hull reaches below the floor.
    #[error("depth {depth} m leaves the hull below the floor at {floor} m")]
    Floor {
        /// The centre's depth (m).
        depth: f64,
        /// The floor's depth (m).
        floor: f64,
    },
}

impl Tank {
    /// Adds the tank's fixed colliders to `world`, registered in `book`.
    pub(crate) fn new(
        spec: TankSpec,
        world: &mut PhysicsWorld,
        book: &mut ContactBook,
    ) -> Result<Tank, TankError> {
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !positive(spec.radius) || !positive(spec.depth) {
            return Err(TankError::Size {
                radius: spec.radius,
                depth: spec.depth,
            });
        }
        if spec.wall_segments < 8 {
            return Err(TankError::WallSegments(spec.wall_segments));
        }
        if !(spec.friction >= 0.0 && spec.restitution >= 0.0 && spec.episode_gap >= 0.0) {
            return Err(TankError::Negative);
        }
        let tank = Tank { spec };
        let s = tank.spec.clone();
        let n = s.wall_segments;
        // Each box's inner face is tangent to the cylinder at its middle; its half-width
        // reaches the polygon's corner at the outer face, plus 5 % overlap with its neighbours.
        let half_width = (s.radius + SLAB) * (PI / n as f64).tan() * 1.05;
        let half_height = 0.5 * s.depth + SLAB;
        for i in 0..n {
            let angle = 2.0 * PI * i as f64 / n as f64;
            let centre = (s.radius + 0.5 * SLAB) * DVec3::new(angle.cos(), angle.sin(), 0.0)
                + DVec3::Z * 0.5 * s.depth;
            let box_ = ColliderBuilder::cuboid(0.5 * SLAB, half_width, half_height)
                .translation(centre)
                .rotation(DVec3::Z * angle);
            book.add_fixed(world, box_, Part::Wall);
        }
        let span = s.radius + SLAB;
        let floor = ColliderBuilder::cuboid(span, span, 0.5 * SLAB)
            .translation(DVec3::Z * (s.depth + 0.5 * SLAB));
        book.add_fixed(world, floor, Part::Floor);
        Ok(tank)
    }

    /// Checks that a vehicle's centre at `position` leaves its capsule inside the tank.
    pub(crate) fn check_inside(
        &self,
        position: DVec3,
        params: &VehicleParams,
    ) -> Result<(), Outside> {
        let (half_length, radius) = hull_capsule(params);
        let reach = half_length + radius;
        let r = position.x.hypot(position.y);
        if r + reach > self.spec.radius {
            return Err(Outside::Wall {
                r,
                reach: r + reach,
                wall: self.spec.radius,
            });
        }
        if position.z + reach > self.spec.depth {
            return Err(Outside::Floor {
                depth: position.z,
                floor: self.spec.depth,
            });
        }
        Ok(())
    }
}
