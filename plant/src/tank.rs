//! The Neutral Buoyancy Research Facility tank of chapter 5 (50 ft across, 25 ft deep) as rapier
//! colliders: a cylinder wall and a floor, plus a capsule of the hull on every vehicle. Contacts
//! happen physically (rapier's contact solver) and are counted per run.
//!
//! The wall is a ring of thin fixed boxes whose inner faces are tangent to the cylinder. The
//! water surface z = 0 is not a collider: it is the free surface of the force model
//! ([`crate::forces`]), the same as in open water, so a positively buoyant boat that stops
//! floats up and lies in the surface with the freeboard its buoyancy gives. (Earlier versions
//! had a rigid lid at z = 0; there is none now, and the wall stands 0.5 m above the water.)
//!
//! A contact episode is a time in contact between a vehicle and another vehicle, or between a
//! vehicle and one boundary (all the wall's boxes count as one wall). A new episode starts when
//! the pair touches again after being apart for more than [`TankSpec::episode_gap`] seconds, so
//! one collision that rattles (touch, part, touch within milliseconds) counts once.

use crate::vehicle::VehicleParams;
use rapier3d_f64::glamx::DVec3;
use rapier3d_f64::prelude::*;
use std::collections::BTreeMap;
use std::collections::HashMap;
use std::f64::consts::PI;
use std::sync::Mutex;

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
        TankSpec {
            radius: 7.62,
            depth: 7.62,
            wall_segments: 128,
            friction: 0.3,
            restitution: 0.2,
            episode_gap: 0.25,
        }
    }
}

/// Contact episodes counted so far in a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ContactCounts {
    /// Between two vehicles.
    pub vehicle_vehicle: u64,
    /// Between a vehicle and the cylinder wall.
    pub vehicle_wall: u64,
    /// Between a vehicle and the floor.
    pub vehicle_floor: u64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Part {
    Vehicle(usize),
    Wall,
    Floor,
}

#[derive(Debug, Clone, Copy, Default)]
struct PairContact {
    touching_colliders: u32,
    last_end: Option<f64>,
}

/// Collects collision events during a step (rapier wants a `Sync` handler).
#[derive(Default)]
struct Collector(Mutex<Vec<CollisionEvent>>);

impl EventHandler for Collector {
    fn handle_collision_event(
        &self,
        _bodies: &RigidBodySet,
        _colliders: &ColliderSet,
        event: CollisionEvent,
        _contact_pair: Option<&ContactPair>,
    ) {
        if let Ok(mut events) = self.0.lock() {
            events.push(event);
        }
    }

    fn handle_contact_force_event(
        &self,
        _dt: Real,
        _bodies: &RigidBodySet,
        _colliders: &ColliderSet,
        _contact_pair: &ContactPair,
        _total_force_magnitude: Real,
    ) {
    }

    fn handle_soft_body_tear_event(&self, _soft_bodies: &SoftBodySet, _event: &SoftBodyTearEvent) {}
}

/// The tank inside a fleet's world: its colliders and the contact bookkeeping.
pub(crate) struct Tank {
    spec: TankSpec,
    parts: HashMap<ColliderHandle, Part>,
    pairs: BTreeMap<(Part, Part), PairContact>,
    counts: ContactCounts,
    collector: Collector,
}

/// Wall and floor thickness (m); thick enough that nothing tunnels at these speeds.
const SLAB: f64 = 0.5;

impl Tank {
    /// Adds the tank's fixed colliders to `world`.
    pub(crate) fn new(spec: TankSpec, world: &mut PhysicsWorld) -> Result<Tank, String> {
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !positive(spec.radius) || !positive(spec.depth) {
            return Err(format!(
                "radius and depth must be positive, got {} and {}",
                spec.radius, spec.depth
            ));
        }
        if spec.wall_segments < 8 {
            return Err(format!(
                "wall_segments must be at least 8, got {}",
                spec.wall_segments
            ));
        }
        if !(spec.friction >= 0.0 && spec.restitution >= 0.0 && spec.episode_gap >= 0.0) {
            return Err("friction, restitution and episode_gap must not be negative".to_string());
        }
        let mut tank = Tank {
            spec,
            parts: HashMap::new(),
            pairs: BTreeMap::new(),
            counts: ContactCounts::default(),
            collector: Collector::default(),
        };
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
            tank.add_fixed(world, box_, Part::Wall);
        }
        let span = s.radius + SLAB;
        let floor = ColliderBuilder::cuboid(span, span, 0.5 * SLAB)
            .translation(DVec3::Z * (s.depth + 0.5 * SLAB));
        tank.add_fixed(world, floor, Part::Floor);
        Ok(tank)
    }

    fn add_fixed(&mut self, world: &mut PhysicsWorld, builder: ColliderBuilder, part: Part) {
        let collider = builder
            .friction(self.spec.friction)
            .restitution(self.spec.restitution)
            .build();
        let handle = world.insert_collider(collider, None);
        self.parts.insert(handle, part);
    }

    /// Gives vehicle `index` (body `body`) a capsule collider of its hull: radius half the
    /// larger of width and height, end to end the hull length, along b1, with zero density (the
    /// mass properties come from the vehicle file).
    pub(crate) fn add_vehicle(
        &mut self,
        world: &mut PhysicsWorld,
        body: RigidBodyHandle,
        params: &VehicleParams,
        index: usize,
    ) {
        let (half_length, radius) = params.hull_capsule();
        let collider = ColliderBuilder::capsule_x(half_length, radius)
            .density(0.0)
            .friction(self.spec.friction)
            .restitution(self.spec.restitution)
            .active_events(ActiveEvents::COLLISION_EVENTS)
            .build();
        let handle = world.insert_collider(collider, Some(body));
        self.parts.insert(handle, Part::Vehicle(index));
    }

    /// Checks that a vehicle's centre at `position` leaves its capsule inside the tank.
    pub(crate) fn check_inside(
        &self,
        position: DVec3,
        params: &VehicleParams,
    ) -> Result<(), String> {
        let (half_length, radius) = params.hull_capsule();
        let reach = half_length + radius;
        let r = position.x.hypot(position.y);
        if r + reach > self.spec.radius {
            return Err(format!(
                "{r:.3} m from the axis, hull reaches {:.3} m, wall at {} m",
                r + reach,
                self.spec.radius
            ));
        }
        if position.z + reach > self.spec.depth {
            return Err(format!(
                "depth {} m leaves the hull below the floor at {} m",
                position.z, self.spec.depth
            ));
        }
        Ok(())
    }

    /// Steps `world` and counts the contact episodes that began; `time` is the time at the end
    /// of the step (s).
    pub(crate) fn step(&mut self, world: &mut PhysicsWorld, time: f64) {
        world.step_with_events(&(), &self.collector);
        let events = match self.collector.0.lock() {
            Ok(mut e) => std::mem::take(&mut *e),
            Err(_) => Vec::new(),
        };
        for event in events {
            let (h1, h2, started) = match event {
                CollisionEvent::Started(a, b, _) => (a, b, true),
                CollisionEvent::Stopped(a, b, _) => (a, b, false),
            };
            let (Some(&a), Some(&b)) = (self.parts.get(&h1), self.parts.get(&h2)) else {
                continue;
            };
            let key = if a <= b { (a, b) } else { (b, a) };
            let gap = self.spec.episode_gap;
            let pair = self.pairs.entry(key).or_default();
            if started {
                let new_episode = pair.touching_colliders == 0
                    && pair.last_end.is_none_or(|end| time - end > gap);
                pair.touching_colliders += 1;
                if new_episode {
                    let c = &mut self.counts;
                    match key {
                        (Part::Vehicle(_), Part::Vehicle(_)) => c.vehicle_vehicle += 1,
                        (Part::Vehicle(_), Part::Wall) => c.vehicle_wall += 1,
                        (Part::Vehicle(_), Part::Floor) => c.vehicle_floor += 1,
                        _ => {}
                    }
                }
            } else {
                pair.touching_colliders = pair.touching_colliders.saturating_sub(1);
                if pair.touching_colliders == 0 {
                    pair.last_end = Some(time);
                }
            }
        }
    }

    /// Episodes so far.
    pub(crate) fn counts(&self) -> ContactCounts {
        self.counts
    }
}
