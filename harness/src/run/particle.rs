//! The particle plant of chapter 2 (`plant::particle::ParticleFleet`): the controller's
//! `turn_rate_cmd` drives the first-order model (2.1), its `steer_cmd` the second-order one
//! (2.5), held over each RK4 step. No autopilot, no depth; the motion capture is exact.

use controller_fmu::control::Params;
use plant::particle::{ParticleFleet, ParticleState, SteeringOrder};

use super::backend::{ControlCommand, Plant, StepError, StepFault};
use super::record::{Measurement, TrueState};
use crate::scenario::{ParticleOrder, Scenario};

/// N particles at one speed.
pub struct ParticlePlant {
    fleet: ParticleFleet,
    order: ParticleOrder,
    /// Per particle, the held control: turn rate (2.1) or turn acceleration (2.5).
    control: Vec<f64>,
    dt: f64,
}

impl ParticlePlant {
    pub fn new(order: ParticleOrder, speed: f64, scenario: &Scenario, _params: &[Params]) -> Self {
        let states = scenario
            .initial
            .iter()
            .map(|i| ParticleState {
                x: i.x,
                y: i.y,
                course: i.course,
                turn_rate: i.turn_rate,
            })
            .collect();
        let steering = match order {
            ParticleOrder::First => SteeringOrder::First,
            ParticleOrder::Second => SteeringOrder::Second,
        };
        Self {
            fleet: ParticleFleet::new(steering, speed, states),
            order,
            control: vec![0.0; scenario.vehicles()],
            dt: 1.0 / f64::from(scenario.rates.physics_hz),
        }
    }
}

impl Plant for ParticlePlant {
    fn vehicles(&self) -> usize {
        self.fleet.states.len()
    }

    fn truth(&self, k: usize) -> TrueState {
        let s = &self.fleet.states[k];
        TrueState {
            x: s.x,
            y: s.y,
            depth: 0.0,
            roll: 0.0,
            pitch: 0.0,
            yaw: s.course,
            course: s.course,
            speed: self.fleet.speed,
            turn_rate: s.turn_rate,
        }
    }

    fn measure(&mut self, _t: f64) -> Vec<Measurement> {
        (0..self.vehicles())
            .map(|k| {
                let s = self.truth(k);
                Measurement {
                    valid: true,
                    x: s.x,
                    y: s.y,
                    depth: 0.0,
                    roll: s.roll,
                    pitch: s.pitch,
                    yaw: s.yaw,
                    course: s.course,
                    speed: s.speed,
                    turn_rate: s.turn_rate,
                }
            })
            .collect()
    }

    fn command(&mut self, k: usize, c: &ControlCommand) {
        self.control[k] = match self.order {
            ParticleOrder::First => c.turn_rate_cmd,
            ParticleOrder::Second => c.steer_cmd,
        };
    }

    fn step(&mut self) -> Result<(), StepError> {
        if let Some(k) = self.control.iter().position(|u| !u.is_finite()) {
            return Err(StepFault::Command {
                vehicle: k,
                value: self.control[k],
            }
            .into());
        }
        self.fleet.step(self.dt, &self.control);
        match self.fleet.states.iter().position(|s| {
            ![s.x, s.y, s.course, s.turn_rate]
                .iter()
                .all(|v| v.is_finite())
        }) {
            Some(k) => Err(StepFault::NotFinite { vehicle: k }.into()),
            None => Ok(()),
        }
    }
}
