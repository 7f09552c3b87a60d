//! Building a [`Fleet`]: vehicles, their initial states, the tank.

use super::{Fleet, Motion, Proximity, RunawayLimits, Stepping, Vehicle};
use crate::actuators::Actuators;
use crate::contacts::{hull_capsule, ContactBook, ContactMaterial};
use crate::state::attitude_from_euler;
use crate::submarine::{ActuatorCommand, DEFAULT_PHYSICS_DT};
use crate::tank::{Outside, Tank, TankError, TankSpec};
use crate::vehicle::VehicleParams;
use rapier3d_f64::glamx::DVec3;
use rapier3d_f64::prelude::*;

/// Where and how a vehicle starts: at rest in rotation, moving `forward_speed` along its nose.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InitialState {
    /// Centre of mass (m), inertial (z down).
    pub position: [f64; 3],
    /// Roll (rad).
    pub roll: f64,
    /// Pitch (rad).
    pub pitch: f64,
    /// Yaw (rad).
    pub yaw: f64,
    /// Speed along b1 (m/s).
    pub forward_speed: f64,
}

/// Optional initial motion beyond [`InitialState`]: body-frame velocity and rates.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InitialMotion {
    /// (u, v, w) along b1, b2, b3 (m/s); replaces `forward_speed`.
    pub velocity_body: [f64; 3],
    /// (p, q, r) (rad/s).
    pub body_rates: [f64; 3],
}

/// A fleet that cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BuildError {
    /// The physics step is not a positive finite number.
    #[error("physics dt must be positive and finite, got {0}")]
    BadDt(f64),
    /// A vehicle's initial state has a non-finite number.
    #[error("vehicle {0}: initial state is not finite")]
    BadInitialState(usize),
    /// A vehicle starts outside the tank.
    #[error("vehicle {vehicle}: starts outside the tank: {reason}")]
    OutsideTank {
        /// Index of the vehicle.
        vehicle: usize,
        /// Which boundary.
        reason: Outside,
    },
    /// A vehicle starts out of the water: its centre of mass above the free surface z = 0.
    #[error("vehicle {vehicle}: starts out of the water: depth {depth} m is above the surface (depth 0); a boat starts in the water, floating at the least")]
    OutOfWater {
        /// Index of the vehicle.
        vehicle: usize,
        /// The initial depth of its centre of mass (m).
        depth: f64,
    },
    /// The tank description is unusable.
    #[error("tank: {0}")]
    BadTank(TankError),
}

/// Builds a [`Fleet`]: `FleetBuilder::new(dt).vehicle(params, initial).tank(None).build()`.
///
/// One Albacore at 2 m depth, heading along x at 1 m/s with its propeller stopped and its
/// planes level, coasts: after one second it is ahead of where it started, has not turned,
/// and is slower than at the start (the hull's drag, nothing drives it).
///
/// ```
/// use plant::submarine::{ActuatorCommand, FleetBuilder, InitialState};
/// use plant::vehicle::VehicleParams;
///
/// let start = InitialState { position: [0.0, 0.0, 2.0], forward_speed: 1.0, ..InitialState::default() };
/// let mut fleet = FleetBuilder::default()
///     .vehicle(VehicleParams::albacore(), start)
///     .build()?;
/// fleet.set_command(0, ActuatorCommand { thrust: 0.0, rudder: 0.0, elevator: 0.0 });
/// for _ in 0..200 {
///     fleet.step()?; // 200 steps of 1/200 s
/// }
/// let s = fleet.state(0);
/// assert!(s.position[0] > 0.5 && s.position[0] < 1.0, "{:?}", s.position);
/// assert!(s.yaw.abs() < 1e-6);
/// assert!(s.velocity_body[0] < 1.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
#[must_use = "a builder does nothing until `build` is called"]
pub struct FleetBuilder {
    dt: f64,
    vehicles: Vec<(VehicleParams, InitialState, Option<InitialMotion>)>,
    tank: Option<TankSpec>,
    hull_contacts: bool,
    stepping: Stepping,
    limits: RunawayLimits,
}

impl Default for FleetBuilder {
    fn default() -> Self {
        Self::new(DEFAULT_PHYSICS_DT)
    }
}

impl FleetBuilder {
    /// A builder for a fleet stepped at `physics_dt` seconds.
    pub fn new(physics_dt: f64) -> Self {
        FleetBuilder {
            dt: physics_dt,
            vehicles: Vec::new(),
            tank: None,
            hull_contacts: true,
            stepping: Stepping::Auto,
            limits: RunawayLimits::default(),
        }
    }

    /// Adds a vehicle.
    pub fn vehicle(mut self, params: VehicleParams, initial: InitialState) -> Self {
        self.vehicles.push((params, initial, None));
        self
    }

    /// Adds a vehicle with an initial body velocity and body rates.
    pub fn vehicle_in_motion(
        mut self,
        params: VehicleParams,
        initial: InitialState,
        motion: InitialMotion,
    ) -> Self {
        self.vehicles.push((params, initial, Some(motion)));
        self
    }

    /// Puts the fleet in a tank (walls, floor, free surface), or in open water with `None`.
    pub fn tank(mut self, tank: Option<TankSpec>) -> Self {
        self.tank = tank;
        self
    }

    /// With `false`, open water without hull colliders: the hulls pass through each other and
    /// no contact is counted (the tank always gives its vehicles their hulls). Default `true`.
    pub fn hull_contacts(mut self, on: bool) -> Self {
        self.hull_contacts = on;
        self
    }

    /// How the fleet takes its steps. Default [`Stepping::Auto`].
    pub fn stepping(mut self, stepping: Stepping) -> Self {
        self.stepping = stepping;
        self
    }

    /// Overrides the runaway limits.
    pub fn runaway_limits(mut self, limits: RunawayLimits) -> Self {
        self.limits = limits;
        self
    }

    /// Builds the rapier world.
    pub fn build(self) -> Result<Fleet, BuildError> {
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(BuildError::BadDt(self.dt));
        }
        let mut world = PhysicsWorld::new();
        // Weight is applied as a force with the rest of (4.1).
        world.gravity = Vector::ZERO;
        world.integration_parameters.dt = self.dt;
        // No continuous collision detection: nothing here is thin enough to tunnel through. A
        // hull would have to cross another's 0.165 m diameter in one step (33 m/s at 200 Hz,
        // 25 times the cruise speed) or the 0.5 m boundary slabs of the tank.
        world.integration_parameters.max_ccd_substeps = 0;
        let mut book = match &self.tank {
            Some(spec) => Some(ContactBook::new(spec.material())),
            None => self
                .hull_contacts
                .then(|| ContactBook::new(ContactMaterial::default())),
        };
        let tank = match (&self.tank, &mut book) {
            (Some(spec), Some(book)) => {
                Some(Tank::new(spec.clone(), &mut world, book).map_err(BuildError::BadTank)?)
            }
            _ => None,
        };
        let mut reach = Vec::new();
        let mut vehicles = Vec::with_capacity(self.vehicles.len());
        for (k, (params, init, motion)) in self.vehicles.into_iter().enumerate() {
            let attitude = attitude_from_euler(init.roll, init.pitch, init.yaw);
            let position = DVec3::from_array(init.position);
            let (velocity_body, rates_body) = match motion {
                Some(m) => (
                    DVec3::from_array(m.velocity_body),
                    DVec3::from_array(m.body_rates),
                ),
                None => (DVec3::X * init.forward_speed, DVec3::ZERO),
            };
            let finite = position.is_finite()
                && attitude.is_finite()
                && velocity_body.is_finite()
                && rates_body.is_finite();
            if !finite {
                return Err(BuildError::BadInitialState(k));
            }
            if position.z < 0.0 {
                return Err(BuildError::OutOfWater {
                    vehicle: k,
                    depth: position.z,
                });
            }
            if let Some(t) = &tank {
                t.check_inside(position, &params)
                    .map_err(|reason| BuildError::OutsideTank { vehicle: k, reason })?;
            }
            let body = RigidBodyBuilder::dynamic()
                .pose(Pose::from_parts(position, attitude))
                .linvel(attitude * velocity_body)
                .angvel(attitude * rates_body)
                .additional_mass_properties(MassProperties::new(
                    Vector::ZERO,
                    params.mass,
                    DVec3::from_array(params.inertia),
                ))
                .can_sleep(false)
                .user_data(k as u128);
            let handle = world.insert_body(body);
            if let Some(book) = &mut book {
                book.add_vehicle(&mut world, handle, &params, k);
                let (half_length, radius) = hull_capsule(&params);
                reach.push(half_length + radius);
            }
            // rapier computes the mass properties in its first step; the fast path needs them
            // before (the same function, so the pipeline's first step finds the same values).
            let PhysicsWorld {
                bodies, colliders, ..
            } = &mut world;
            bodies[handle].recompute_mass_properties_from_colliders(colliders);
            vehicles.push(Vehicle {
                params,
                handle,
                actuators: Actuators::new(ActuatorCommand::default()),
                command: ActuatorCommand::default(),
                last_good: Motion {
                    position,
                    velocity: attitude * velocity_body,
                    attitude,
                    angvel: attitude * rates_body,
                },
            });
        }
        Ok(Fleet {
            world,
            vehicles,
            dt: self.dt,
            steps: 0,
            pipeline_steps: 0,
            stepping: self.stepping,
            contacts: book,
            tank,
            proximity: Proximity::new(reach),
            limits: self.limits,
            fault: None,
        })
    }
}
