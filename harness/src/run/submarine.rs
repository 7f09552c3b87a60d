//! The submarine plant of chapter 4: `plant::submarine::Fleet` with one onboard yaw-rate
//! autopilot per boat (50 Hz, section 5.1: turn-rate command in, rudder out) and the motion
//! capture of section 5.2. The controller's thrust and elevator commands go straight to the
//! actuators; its turn-rate command goes to the autopilot.
//!
//! With a `[radio]` table the commands travel over the radio link of section 5.1
//! ([`RadioLink`]). In a control period with the link down the boat receives nothing: the
//! motor's failsafe sets the thrust to 0, the autopilot is updated with `None` and so holds
//! the last turn-rate command it received (figure 5.4), and the elevator stays at the last
//! received command. The thesis says only that the motor stops; holding the elevator is our
//! choice (the servo keeps its last pulse width). The logged commands are the ones the boat
//! acts on.

use controller_fmu::control::Params;
use plant::mocap::MocapConfig;
use plant::submarine::InitialState;
use plant::testbed::{BoatCommand, Testbed, TestbedConfig, TickRates};
use plant::vehicle::VehicleParams;

use super::backend::{ControlCommand, Plant, PlantExtras, StepError, StepFault, VehicleExtras};
use super::execute::RunError;
use super::radio::RadioLink;
use super::record::{Measurement, TrueState};
use crate::scenario::{PlantConfig, Scenario};

/// N submarines with their autopilots and the motion capture ([`Testbed`]), and the radio.
pub struct SubmarinePlant {
    testbed: Testbed,
    /// `None`: no `[radio]`, every command arrives.
    radio: Option<RadioLink>,
    /// Per boat: the last commands received over the radio.
    held: Vec<ControlCommand>,
}

/// The testbed of a submarine scenario: its vehicle file, initial states (depth: the
/// scenario's, else the vehicle's `depth_setpoint`), tank, rates, motion capture and seed.
pub fn testbed_config(scenario: &Scenario, params: &[Params]) -> Result<TestbedConfig, RunError> {
    let PlantConfig::Submarine { vehicle, tank } = &scenario.plant else {
        return Err(RunError::setup(
            "SubmarinePlant needs plant = \"submarine\"",
        ));
    };
    let vehicle_params = VehicleParams::from_file(vehicle).map_err(|e| {
        RunError::setup(format!("{}: vehicle file: {e}", scenario.source.display()))
    })?;
    let r = scenario.rates;
    let rates = TickRates::new(r.physics_hz, r.autopilot_hz, r.mocap_hz)
        .map_err(|e| RunError::setup(format!("{}: {e}", scenario.source.display())))?;
    Ok(TestbedConfig {
        vehicle: vehicle_params,
        initial: scenario
            .initial
            .iter()
            .zip(params)
            .map(|(i, p)| InitialState {
                position: [i.x, i.y, i.depth.unwrap_or(p.depth_setpoint)],
                roll: 0.0,
                pitch: 0.0,
                yaw: i.course,
                forward_speed: i.speed.unwrap_or(0.0),
            })
            .collect(),
        tank: *tank,
        rates,
        mocap: scenario.mocap.map(|m| MocapConfig {
            position_noise_std: m.position_noise_std,
            attitude_noise_std: m.attitude_noise_std,
            dropout_probability: m.dropout_probability,
            dropout_mean_duration: m.dropout_mean_duration,
            derived: m.derived,
        }),
        seed: scenario.seed,
    })
}

impl SubmarinePlant {
    pub fn new(scenario: &Scenario, params: &[Params]) -> Result<Self, RunError> {
        let config = testbed_config(scenario, params)?;
        let testbed = Testbed::new(&config)
            .map_err(|e| RunError::setup(format!("{}: {e}", scenario.source.display())))?;
        let n = scenario.vehicles();
        Ok(Self {
            testbed,
            radio: scenario.radio.map(|r| RadioLink::new(r, n, scenario.seed)),
            held: vec![ControlCommand::default(); n],
        })
    }

    /// Whether vehicle `k`'s radio link is up this control period.
    fn link_up(&self, k: usize) -> bool {
        self.radio.as_ref().is_none_or(|r| r.is_up(k))
    }

    /// The commands vehicle `k` acts on: the last received ones, with the thrust at 0 while
    /// the link is down (failsafe).
    fn acting(&self, k: usize) -> ControlCommand {
        let mut c = self.held[k];
        if !self.link_up(k) {
            c.thrust_cmd = 0.0;
        }
        c
    }
}

impl Plant for SubmarinePlant {
    fn vehicles(&self) -> usize {
        self.testbed.len()
    }

    fn truth(&self, k: usize) -> TrueState {
        let s = self.testbed.state(k);
        TrueState {
            x: s.position[0],
            y: s.position[1],
            depth: s.depth,
            roll: s.roll,
            pitch: s.pitch,
            yaw: s.yaw,
            course: s.course,
            speed: s.speed,
            turn_rate: self.testbed.course_rate(k),
        }
    }

    fn measure(&mut self, t: f64) -> Vec<Measurement> {
        self.testbed.measure(t).to_vec()
    }

    fn command(&mut self, k: usize, c: &ControlCommand) {
        let depth = self.testbed.depth(k);
        let received = self.radio.as_mut().is_none_or(|r| r.period(k, depth));
        if received {
            self.held[k] = *c;
        }
        let acting = self.acting(k);
        let turn_rate = self.link_up(k).then_some(acting.turn_rate_cmd);
        self.testbed.command(
            k,
            BoatCommand {
                thrust: acting.thrust_cmd,
                elevator: acting.elevator_cmd,
                turn_rate,
            },
        );
    }

    fn autopilot(&mut self) {
        self.testbed.autopilot();
    }

    fn step(&mut self) -> Result<(), StepError> {
        Ok(self.testbed.step().map_err(StepFault::Testbed)?)
    }

    fn vehicle_extras(&self, k: usize) -> VehicleExtras {
        VehicleExtras {
            actuators: Some(self.testbed.actuators(k)),
            acting: Some(self.acting(k)),
        }
    }

    fn extras(&self) -> PlantExtras {
        let c = self.testbed.contacts();
        PlantExtras {
            collisions: Some(c.vehicle_vehicle),
            wall_contacts: Some(c.vehicle_wall + c.vehicle_floor),
            radio_loss_periods: self.radio.as_ref().map(|r| r.loss_periods().to_vec()),
        }
    }
}
