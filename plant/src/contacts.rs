//! Hull colliders and contact counting, in the tank and in open water.
//!
//! Every vehicle carries a capsule of its hull; the tank adds its fixed colliders
//! ([`crate::tank`]). Contacts are resolved by rapier's contact solver and counted here.
//!
//! A contact episode is a time in contact between a vehicle and another vehicle, or between a
//! vehicle and one boundary (all the wall's boxes count as one wall). A new episode starts when
//! the pair touches again after being apart for more than [`ContactMaterial::episode_gap`]
//! seconds, so one collision that rattles (touch, part, touch within milliseconds) counts once.
//! rapier calls a pair touching when the narrow phase holds a contact point for it, that is when
//! the shapes are closer than its prediction distance (2 cm by default).

use crate::vehicle::VehicleParams;
use rapier3d_f64::prelude::*;
use std::collections::BTreeMap;
use std::collections::HashMap;
use std::sync::Mutex;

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

/// The surface properties of every contact and the episode rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ContactMaterial {
    /// Coulomb friction coefficient.
    pub friction: f64,
    /// Restitution coefficient.
    pub restitution: f64,
    /// Two touches of one pair separated by less than this (s) are one episode.
    pub episode_gap: f64,
}

impl Default for ContactMaterial {
    /// A painted hull on a painted hull or on tiles, wet: friction 0.3, restitution 0.2 (water
    /// damps the bounce), touches less than 0.25 s apart are one episode.
    fn default() -> Self {
        ContactMaterial {
            friction: 0.3,
            restitution: 0.2,
            episode_gap: 0.25,
        }
    }
}

/// What a collider belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Part {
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

/// The colliders of a fleet's world and the contact bookkeeping.
pub(crate) struct ContactBook {
    material: ContactMaterial,
    parts: HashMap<ColliderHandle, Part>,
    pairs: BTreeMap<(Part, Part), PairContact>,
    counts: ContactCounts,
    collector: Collector,
}

impl ContactBook {
    pub(crate) fn new(material: ContactMaterial) -> ContactBook {
        ContactBook {
            material,
            parts: HashMap::new(),
            pairs: BTreeMap::new(),
            counts: ContactCounts::default(),
            collector: Collector::default(),
        }
    }

    /// Adds a fixed collider (a tank boundary) with the book's material.
    pub(crate) fn add_fixed(
        &mut self,
        world: &mut PhysicsWorld,
        builder: ColliderBuilder,
        part: Part,
    ) {
        let collider = builder
            .friction(self.material.friction)
            .restitution(self.material.restitution)
            .build();
        let handle = world.insert_collider(collider, None);
        self.parts.insert(handle, part);
    }

    /// Gives vehicle `index` (body `body`) a capsule collider of its hull ([`hull_capsule`]),
    /// with zero density (the mass properties come from the vehicle file).
    pub(crate) fn add_vehicle(
        &mut self,
        world: &mut PhysicsWorld,
        body: RigidBodyHandle,
        params: &VehicleParams,
        index: usize,
    ) {
        let (half_length, radius) = hull_capsule(params);
        let collider = ColliderBuilder::capsule_x(half_length, radius)
            .density(0.0)
            .friction(self.material.friction)
            .restitution(self.material.restitution)
            .active_events(ActiveEvents::COLLISION_EVENTS)
            .build();
        let handle = world.insert_collider(collider, Some(body));
        self.parts.insert(handle, Part::Vehicle(index));
    }

    /// Steps `world` through rapier's pipeline and counts the contact episodes that began;
    /// `time` is the time at the end of the step (s).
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
            let gap = self.material.episode_gap;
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

    /// True while some pair of colliders is touching (the narrow phase holds a contact point).
    pub(crate) fn any_touching(&self) -> bool {
        self.pairs.values().any(|p| p.touching_colliders > 0)
    }

    /// Episodes so far.
    pub(crate) fn counts(&self) -> ContactCounts {
        self.counts
    }
}

/// (half length of the cylinder part, radius) of the capsule around a hull: radius half the
/// larger of width and height, end to end the hull length, along b1, centred on the centre of
/// mass.
pub(crate) fn hull_capsule(params: &VehicleParams) -> (f64, f64) {
    params.hull_capsule()
}
