//! A fleet of submarines, one rapier3d-f64 dynamic body each, advanced together by one
//! [`Fleet::step`] at the physics rate.
//!
//! Every step the forces of (4.1) ([`crate::forces`]) are recomputed, in the body frame, from
//! each body's state and actuator positions, and applied as a world-frame force and torque that
//! rapier holds constant over the step. A body-fixed wrench held constant in the world frame
//! lags a turning body (a 20 degree heading error in 40 s at full rudder and dt = 0.01 s), so
//! the wrench is evaluated at the predicted mid-step state instead (explicit midpoint rule): the
//! attitude `exp(dt/2 omega) q`, the velocity and body rates advanced half a step with the
//! accelerations at the start of the step. The torque is also corrected for rapier applying it
//! through the start-of-step world inertia. Weight is one of those forces: the rapier world has
//! no gravity of its own.
//!
//! Every vehicle carries a capsule of its hull (`contacts`), in open water as in the
//! tank ([`crate::tank`]), and contacts happen physically: rapier's contact solver resolves them
//! and the fleet counts the episodes ([`Fleet::contacts`]).
//!
//! # Two ways through a step
//!
//! A step runs through rapier's pipeline (`PhysicsWorld::step`: broad phase, narrow phase,
//! islands, the contact solver) or, in open water when no two hulls can touch, through the
//! direct per-body integration of `open_water`: the same substep loop rapier's solver runs
//! for a body no constraint touches, without the pipeline's fixed cost.
//!
//! - **Why the two agree to the bit.** The fast path repeats the solver's operations in its
//!   order on the bodies held in the world's `RigidBodySet`: the velocity increments from the
//!   start-of-step world inertia, the gyroscopic correction every substep at the substep's
//!   attitude, the speed caps, the linearised pose update, the damping of the write-back and
//!   the world mass properties of the new pose. The mass properties are computed from the
//!   colliders when the fleet is built (rapier would do it only in its first step), and the
//!   effective force is recomputed from the user force each step (the body's own copy is the
//!   previous step's until the pipeline runs). Tests compare the two paths with `==`.
//! - **Where the switch happens.** At the start of every step, after the forces are applied:
//!   the pipeline runs when the fleet is in the tank, when [`Stepping::Pipeline`] is asked for,
//!   when some pair of vehicles is near, or while some pair still touches. A pair is near when
//!   the bounding spheres of its hulls (about the centres of mass) are closer than rapier's
//!   prediction distance plus the distance both can travel in one step; rapier creates contact
//!   points only for shapes closer than that prediction distance at the start of a step, so a
//!   step that is not near could not have touched anything. The pairs are found by a sweep
//!   along x over the vehicles kept sorted by x.
//! - **The solver's warm start.** rapier warm-starts a contact from the impulses its manifold
//!   kept from the last step. The fleet leaves the pipeline only once no pair touches, that is
//!   once the narrow phase holds no contact point and so no impulse; back on the pipeline
//!   later, a contact starts cold, as every new contact does in rapier. Bodies moved by the
//!   fast path are moved as by a user (`set_position`), so the pipeline's next step refreshes
//!   their colliders, their bounding boxes and the pairs.

mod builder;
mod open_water;

pub use builder::{BuildError, FleetBuilder, InitialMotion, InitialState};

use crate::actuators::Actuators;
use crate::contacts::{ContactBook, ContactCounts};
pub use crate::forces::ActuatorCommand;
use crate::forces::{body_wrench, BodyKinematics, Wrench};
use crate::state::VehicleState;
use crate::tank::Tank;
use crate::vehicle::VehicleParams;
use rapier3d_f64::glamx::{DQuat, DVec3};
use rapier3d_f64::prelude::*;

/// Default physics rate: 200 Hz.
pub const DEFAULT_PHYSICS_DT: f64 = 1.0 / 200.0;

/// A vehicle whose state became non-finite or ran away. The fleet refuses to step after it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("plant fault: vehicle {vehicle} at t = {time} s: {message}")]
pub struct PlantFault {
    /// Index of the vehicle.
    pub vehicle: usize,
    /// Time of the step that failed (s): the state was good at this time and bad after the step.
    pub time: f64,
    /// The last state that passed the checks.
    pub last_good: VehicleState,
    /// What went wrong.
    pub message: String,
}

/// A NaN or infinite number on its way to rapier: the fleet records it as a [`PlantFault`].
#[derive(Debug, thiserror::Error)]
enum NonFinite {
    #[error("actuator command is not finite: {0:?}")]
    Command(ActuatorCommand),
    #[error("force or moment is not finite: {0:?}")]
    Wrench(Wrench),
}

/// How the fleet takes its steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Stepping {
    /// rapier's pipeline where contacts are possible (the tank, near pairs), the direct
    /// per-body integration elsewhere; the same trajectory as [`Stepping::Pipeline`].
    #[default]
    Auto,
    /// Every step through rapier's pipeline (`PhysicsWorld::step`).
    Pipeline,
}

/// Beyond these a state is a fault, not a result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunawayLimits {
    /// Largest believable speed (m/s). Default 50 (the boat cruises at 1 to 4 m/s).
    pub max_speed: f64,
    /// Largest believable angular rate (rad/s). Default 100.
    pub max_rate: f64,
}

impl Default for RunawayLimits {
    fn default() -> Self {
        RunawayLimits {
            max_speed: 50.0,
            max_rate: 100.0,
        }
    }
}

#[derive(Debug)]
struct Vehicle {
    params: VehicleParams,
    handle: RigidBodyHandle,
    actuators: Actuators,
    command: ActuatorCommand,
    /// The body's motion after the last step that passed the checks; turned into a
    /// [`VehicleState`] only when a fault needs it (the conversion costs more than the checks).
    last_good: Motion,
}

/// A rigid body's motion as rapier holds it: inertial position, velocity, attitude and
/// angular velocity.
#[derive(Debug, Clone, Copy)]
struct Motion {
    position: DVec3,
    velocity: DVec3,
    attitude: DQuat,
    angvel: DVec3,
}

impl Motion {
    fn of(rb: &RigidBody) -> Motion {
        Motion {
            position: rb.translation(),
            velocity: rb.linvel(),
            attitude: *rb.rotation(),
            angvel: rb.angvel(),
        }
    }

    fn state(&self) -> VehicleState {
        VehicleState::from_motion(self.position, self.velocity, self.attitude, self.angvel)
    }

    /// Why this motion is not believable, if it is not.
    fn runaway(&self, limits: &RunawayLimits) -> Option<String> {
        let finite = self.position.is_finite()
            && self.velocity.is_finite()
            && self.attitude.is_finite()
            && self.angvel.is_finite();
        if !finite {
            return Some("state became non-finite (NaN or infinite)".to_string());
        }
        let speed = self.velocity.length();
        if speed > limits.max_speed {
            return Some(format!(
                "speed {speed:.3} m/s exceeds the runaway limit {} m/s",
                limits.max_speed
            ));
        }
        let rate = (self.attitude.inverse() * self.angvel).length();
        if rate > limits.max_rate {
            return Some(format!(
                "angular rate {rate:.3} rad/s exceeds the runaway limit {} rad/s",
                limits.max_rate
            ));
        }
        None
    }
}

/// N submarines in one rapier world, addressed by index.
pub struct Fleet {
    world: PhysicsWorld,
    vehicles: Vec<Vehicle>,
    dt: f64,
    steps: u64,
    /// Steps taken through rapier's pipeline.
    pipeline_steps: u64,
    stepping: Stepping,
    /// The hull colliders and the contact episodes; `None` without hull contacts.
    contacts: Option<ContactBook>,
    tank: Option<Tank>,
    proximity: Proximity,
    limits: RunawayLimits,
    fault: Option<PlantFault>,
}

/// Finds the pairs of vehicles whose hulls may touch within a step: a sweep along x over the
/// vehicles sorted by x (the order of the last step, re-sorted by insertion: nearly sorted
/// already), then the distance of the bounding spheres.
#[derive(Debug, Clone)]
struct Proximity {
    /// Radius of each vehicle's bounding sphere about its centre of mass (m); empty without
    /// hull contacts.
    reach: Vec<f64>,
    /// Vehicle indices sorted by x.
    order: Vec<usize>,
    /// Scratch: each vehicle's position and speed at the start of the step.
    motion: Vec<(DVec3, f64)>,
}

impl Proximity {
    fn new(reach: Vec<f64>) -> Proximity {
        let n = reach.len();
        Proximity {
            reach,
            order: (0..n).collect(),
            motion: Vec::with_capacity(n),
        }
    }

    /// True when some pair's bounding spheres are closer than `prediction` plus the distance
    /// both travel in `dt` at their present speeds.
    fn any_near(
        &mut self,
        world: &PhysicsWorld,
        vehicles: &[Vehicle],
        dt: f64,
        prediction: f64,
    ) -> bool {
        if self.reach.len() < 2 {
            return false;
        }
        self.motion.clear();
        let mut max_speed: f64 = 0.0;
        for v in vehicles {
            let rb = &world.bodies[v.handle];
            let speed = rb.linvel().length();
            max_speed = max_speed.max(speed);
            self.motion.push((rb.translation(), speed));
        }
        let motion = &self.motion;
        // Insertion sort by x (a NaN position sorts anywhere; the fault check catches it).
        for i in 1..self.order.len() {
            let mut j = i;
            while j > 0 && motion[self.order[j - 1]].0.x > motion[self.order[j]].0.x {
                self.order.swap(j - 1, j);
                j -= 1;
            }
        }
        let max_reach = self.reach.iter().copied().fold(0.0, f64::max);
        for (a, &i) in self.order.iter().enumerate() {
            let (pi, si) = motion[i];
            let window = self.reach[i] + max_reach + prediction + dt * (si + max_speed);
            for &j in &self.order[a + 1..] {
                let (pj, sj) = motion[j];
                if pj.x - pi.x >= window {
                    break;
                }
                let limit = self.reach[i] + self.reach[j] + prediction + dt * (si + sj);
                if pi.distance_squared(pj) < limit * limit {
                    return true;
                }
            }
        }
        // A non-finite position never compares as near: the fault check reports it.
        false
    }
}

impl Fleet {
    /// Number of vehicles.
    pub fn len(&self) -> usize {
        self.vehicles.len()
    }

    /// True when the fleet has no vehicles.
    pub fn is_empty(&self) -> bool {
        self.vehicles.is_empty()
    }

    /// The physics step (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Simulated time (s): steps taken times dt (counted, not accumulated).
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.dt
    }

    /// Number of steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The parameters of `vehicle`.
    pub fn params(&self, vehicle: usize) -> &VehicleParams {
        &self.vehicles[vehicle].params
    }

    /// Sets the command `vehicle` follows from the next step on (held until changed).
    /// Panics if `vehicle` is out of range (a programming error, not user input).
    pub fn set_command(&mut self, vehicle: usize, cmd: ActuatorCommand) {
        self.vehicles[vehicle].command = cmd;
    }

    /// The command last set for `vehicle`.
    pub fn command(&self, vehicle: usize) -> ActuatorCommand {
        self.vehicles[vehicle].command
    }

    /// The actual actuator positions of `vehicle` after clamping, limits and lag.
    pub fn actuators(&self, vehicle: usize) -> ActuatorCommand {
        self.vehicles[vehicle].actuators.positions()
    }

    /// The current state of `vehicle`.
    pub fn state(&self, vehicle: usize) -> VehicleState {
        let rb = &self.world.bodies[self.vehicles[vehicle].handle];
        VehicleState::from_motion(rb.translation(), rb.linvel(), *rb.rotation(), rb.angvel())
    }

    /// The course of `vehicle` (rad): [`VehicleState::course`] of [`Fleet::state`], the same
    /// bits, without the rest of the state.
    pub fn course(&self, vehicle: usize) -> f64 {
        let rb = &self.world.bodies[self.vehicles[vehicle].handle];
        crate::state::course_of_motion(rb.linvel(), *rb.rotation())
    }

    /// The body rate r of `vehicle` about b3 (rad/s): `body_rates[2]` of [`Fleet::state`],
    /// the same bits, without the rest of the state.
    pub fn yaw_body_rate(&self, vehicle: usize) -> f64 {
        let rb = &self.world.bodies[self.vehicles[vehicle].handle];
        (rb.rotation().inverse() * rb.angvel()).z
    }

    /// The depth of `vehicle` (m): [`VehicleState::depth`] of [`Fleet::state`].
    pub fn depth(&self, vehicle: usize) -> f64 {
        self.world.bodies[self.vehicles[vehicle].handle]
            .translation()
            .z
    }

    /// The states of all vehicles.
    pub fn states(&self) -> Vec<VehicleState> {
        (0..self.len()).map(|k| self.state(k)).collect()
    }

    /// Contact episodes counted so far (all zero without hull contacts).
    pub fn contacts(&self) -> ContactCounts {
        self.contacts
            .as_ref()
            .map(ContactBook::counts)
            .unwrap_or_default()
    }

    /// Number of colliders in the rapier world: one hull capsule per vehicle, plus the tank's
    /// boundaries; zero without hull contacts.
    pub fn collider_count(&self) -> usize {
        self.world.colliders.len()
    }

    /// Steps taken through rapier's pipeline; the others took the open-water fast path.
    pub fn pipeline_steps(&self) -> u64 {
        self.pipeline_steps
    }

    /// How the fleet takes its steps.
    pub fn stepping(&self) -> Stepping {
        self.stepping
    }

    /// The fault that stopped the fleet, if any.
    pub fn fault(&self) -> Option<&PlantFault> {
        self.fault.as_ref()
    }

    /// Advances every vehicle by one physics step. After a fault the fleet stays stopped and
    /// every further call returns the same fault.
    // The fault carries the last good state by value, as the API contract says; it is rare.
    #[allow(clippy::result_large_err)]
    pub fn step(&mut self) -> Result<(), PlantFault> {
        if let Some(f) = &self.fault {
            return Err(f.clone());
        }
        let dt = self.dt;
        let time = self.time();
        for k in 0..self.vehicles.len() {
            if let Err(bad) = self.apply_forces(k) {
                return Err(self.record_fault(k, time, bad.to_string()));
            }
        }
        let pipeline = self.needs_pipeline();
        let mut non_finite = None;
        if pipeline {
            match &mut self.contacts {
                Some(book) => book.step(&mut self.world, time + dt),
                None => self.world.step(),
            }
            self.pipeline_steps += 1;
        } else {
            let PhysicsWorld {
                bodies,
                integration_parameters,
                gravity,
                ..
            } = &mut self.world;
            for (k, v) in self.vehicles.iter().enumerate() {
                let advanced = open_water::advance_body(
                    &mut bodies[v.handle],
                    integration_parameters,
                    *gravity,
                );
                if !advanced && non_finite.is_none() {
                    non_finite = Some(k);
                }
            }
        }
        self.steps += 1;
        let quarantined = if pipeline {
            self.world.quarantine().bodies()
        } else {
            &[]
        };
        let mut problem = None;
        for (k, v) in self.vehicles.iter_mut().enumerate() {
            let motion = Motion::of(&self.world.bodies[v.handle]);
            let why = if quarantined.contains(&v.handle) {
                Some("rapier quarantined the body: its state became non-finite".to_string())
            } else if non_finite == Some(k) {
                Some("the integrated state became non-finite (NaN or infinite)".to_string())
            } else {
                motion.runaway(&self.limits)
            };
            if let Some(message) = why {
                problem = Some((k, message));
                break;
            }
            v.last_good = motion;
        }
        match problem {
            Some((k, message)) => Err(self.record_fault(k, time, message)),
            None => Ok(()),
        }
    }

    /// Whether this step must run through rapier's pipeline (see the module documentation).
    fn needs_pipeline(&mut self) -> bool {
        if self.stepping == Stepping::Pipeline || self.tank.is_some() {
            return true;
        }
        let Some(book) = &self.contacts else {
            return false;
        };
        if book.any_touching() {
            return true;
        }
        let prediction = self.world.integration_parameters.prediction_distance();
        self.proximity
            .any_near(&self.world, &self.vehicles, self.dt, prediction)
    }

    fn record_fault(&mut self, vehicle: usize, time: f64, message: String) -> PlantFault {
        let fault = PlantFault {
            vehicle,
            time,
            last_good: self.vehicles[vehicle].last_good.state(),
            message,
        };
        self.fault = Some(fault.clone());
        fault
    }

    /// Computes vehicle `k`'s wrench at the predicted mid-step state and hands it to rapier.
    fn apply_forces(&mut self, k: usize) -> Result<(), NonFinite> {
        let dt = self.dt;
        let v = &mut self.vehicles[k];
        let cmd = v.command;
        if ![cmd.thrust, cmd.rudder, cmd.elevator]
            .iter()
            .all(|x| x.is_finite())
        {
            return Err(NonFinite::Command(cmd));
        }
        let params = &v.params;
        let target = Actuators::target(params, &cmd);
        // The actuators at mid-step drive the forces; their state advances a full step.
        let mut half = v.actuators;
        half.step(params, &target, 0.5 * dt);
        let act = half.positions();
        v.actuators.step(params, &target, dt);

        let rb = &self.world.bodies[v.handle];
        let q0 = *rb.rotation();
        let vel0 = rb.linvel();
        let omega0 = rb.angvel();
        let inertia = DVec3::from_array(params.inertia);
        let pos0 = rb.translation();
        let kin0 = kinematics(q0, vel0, omega0, pos0.z);
        let w0 = body_wrench(params, &kin0, &act);
        // Predict the mid-step state with the start-of-step accelerations.
        let alpha_body = (w0.moment - kin0.rates.cross(inertia * kin0.rates)) / inertia;
        let rates_mid = kin0.rates + 0.5 * dt * alpha_body;
        let q_mid = (DQuat::from_scaled_axis(0.5 * dt * omega0) * q0).normalize();
        let vel_mid = vel0 + 0.5 * dt * (q0 * w0.force) / params.mass;
        let depth_mid = pos0.z + 0.5 * dt * vel0.z;
        let kin_mid = kinematics(q_mid, vel_mid, q_mid * rates_mid, depth_mid);
        let w = body_wrench(params, &kin_mid, &act);
        if !w.is_finite() {
            return Err(NonFinite::Wrench(w));
        }
        let force = q_mid * w.force;
        // rapier turns the torque into d omega / dt = I_world(q0)^-1 torque. Ask for the angular
        // acceleration the mid-step attitude gives: I_world(q_mid)^-1 q_mid M.
        let omega_dot = q_mid * (w.moment / inertia);
        let torque = q0 * (inertia * (q0.inverse() * omega_dot));
        let rb = &mut self.world.bodies[v.handle];
        rb.reset_forces(false);
        rb.reset_torques(false);
        rb.add_force(force, false);
        rb.add_torque(torque, false);
        Ok(())
    }
}

/// Body-frame kinematics of a body with attitude `q`, inertial velocity `vel` and inertial
/// angular velocity `omega`, its centre of mass at `depth`.
fn kinematics(q: DQuat, vel: DVec3, omega: DVec3, depth: f64) -> BodyKinematics {
    let inv = q.inverse();
    BodyKinematics {
        velocity: inv * vel,
        rates: inv * omega,
        down: inv * DVec3::Z,
        depth,
    }
}
