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
use plant::autopilot::YawRateAutopilot;
use plant::mocap::{MocapConfig, MotionCapture};
use plant::submarine::{ActuatorCommand, Fleet, FleetBuilder, InitialState};
use plant::tank::TankSpec;
use plant::vehicle::VehicleParams;

use super::backend::{ControlCommand, Plant};
use super::execute::RunError;
use super::radio::RadioLink;
use super::record::{Actuators, Measured, TrueState};
use crate::metrics::wrap_angle;
use crate::scenario::{PlantConfig, Scenario};

/// N submarines with their autopilots and the motion capture.
pub struct SubmarinePlant {
    fleet: Fleet,
    autopilots: Vec<YawRateAutopilot>,
    /// `None`: ideal measurements (the true states).
    mocap: Option<MotionCapture>,
    /// `None`: no `[radio]`, every command arrives.
    radio: Option<RadioLink>,
    /// Per boat: the last commands received over the radio and the autopilot's rudder.
    held: Vec<ControlCommand>,
    rudder: Vec<f64>,
    /// Per boat: d course / dt by the backward difference over the last physics step (the
    /// plant reports the Euler yaw rate, which differs from the course rate while the
    /// sideslip changes). Zero before the first step.
    course_rate: Vec<f64>,
    /// Per boat: the course after the last physics step (only `step` moves the fleet), the
    /// left end of the next difference.
    course: Vec<f64>,
    dt: f64,
}

impl SubmarinePlant {
    pub fn new(scenario: &Scenario, params: &[Params]) -> Result<Self, RunError> {
        let PlantConfig::Submarine { vehicle, tank } = &scenario.plant else {
            return Err(RunError::setup(
                "SubmarinePlant needs plant = \"submarine\"",
            ));
        };
        let vehicle_params = VehicleParams::from_file(vehicle).map_err(|e| {
            RunError::setup(format!("{}: vehicle file: {e}", scenario.source.display()))
        })?;
        let mut builder = FleetBuilder::new(1.0 / f64::from(scenario.rates.physics_hz));
        for (i, p) in scenario.initial.iter().zip(params) {
            builder = builder.vehicle(
                vehicle_params.clone(),
                InitialState {
                    position: [i.x, i.y, i.depth.unwrap_or(p.depth_setpoint)],
                    roll: 0.0,
                    pitch: 0.0,
                    yaw: i.course,
                    forward_speed: i.speed.unwrap_or(0.0),
                },
            );
        }
        let fleet = builder
            .tank(tank.then(TankSpec::default))
            .build()
            .map_err(|e| {
                RunError::setup(format!(
                    "{}: cannot build the fleet: {e}",
                    scenario.source.display()
                ))
            })?;
        let n = scenario.vehicles();
        let course = fleet.states().iter().map(|s| s.course).collect();
        let mocap = scenario.mocap.map(|m| {
            MotionCapture::new(
                MocapConfig {
                    position_noise_std: m.position_noise_std,
                    attitude_noise_std: m.attitude_noise_std,
                    dropout_probability: m.dropout_probability,
                    dropout_mean_duration: m.dropout_mean_duration,
                    derived: m.derived,
                },
                n,
                scenario.seed,
            )
        });
        Ok(Self {
            fleet,
            autopilots: (0..n)
                .map(|_| {
                    let mut a = YawRateAutopilot::new(&vehicle_params);
                    a.period = 1.0 / f64::from(scenario.rates.autopilot_hz);
                    a
                })
                .collect(),
            mocap,
            radio: scenario.radio.map(|r| RadioLink::new(r, n, scenario.seed)),
            held: vec![ControlCommand::default(); n],
            rudder: vec![0.0; n],
            course_rate: vec![0.0; n],
            course,
            dt: 1.0 / f64::from(scenario.rates.physics_hz),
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

    fn send(&mut self, k: usize) {
        let c = self.acting(k);
        self.fleet.set_command(
            k,
            ActuatorCommand {
                thrust: c.thrust_cmd,
                rudder: self.rudder[k],
                elevator: c.elevator_cmd,
            },
        );
    }
}

impl Plant for SubmarinePlant {
    fn vehicles(&self) -> usize {
        self.fleet.len()
    }

    fn truth(&self, k: usize) -> TrueState {
        let s = self.fleet.state(k);
        TrueState {
            x: s.position[0],
            y: s.position[1],
            depth: s.depth,
            roll: s.roll,
            pitch: s.pitch,
            yaw: s.yaw,
            course: s.course,
            speed: s.speed,
            turn_rate: self.course_rate[k],
        }
    }

    fn measure(&mut self, t: f64) -> Vec<Measured> {
        match &mut self.mocap {
            Some(mocap) => mocap
                .measure(t, &self.fleet.states())
                .into_iter()
                .map(|m| Measured {
                    valid: m.valid,
                    x: m.x,
                    y: m.y,
                    depth: m.depth,
                    course: m.course,
                    speed: m.speed,
                    turn_rate: m.turn_rate,
                })
                .collect(),
            None => (0..self.vehicles())
                .map(|k| {
                    let s = self.truth(k);
                    Measured {
                        valid: true,
                        x: s.x,
                        y: s.y,
                        depth: s.depth,
                        course: s.course,
                        speed: s.speed,
                        turn_rate: s.turn_rate,
                    }
                })
                .collect(),
        }
    }

    fn command(&mut self, k: usize, c: &ControlCommand) {
        let depth = self.fleet.state(k).depth;
        let received = self.radio.as_mut().is_none_or(|r| r.period(k, depth));
        if received {
            self.held[k] = *c;
        }
        self.send(k);
    }

    fn autopilot(&mut self) {
        for k in 0..self.vehicles() {
            let gyro_yaw_rate = self.fleet.state(k).body_rates[2];
            let turn_rate_cmd = self.link_up(k).then_some(self.held[k].turn_rate_cmd);
            self.rudder[k] = self.autopilots[k].update(turn_rate_cmd, gyro_yaw_rate);
            self.send(k);
        }
    }

    fn acting_command(&self, k: usize) -> Option<ControlCommand> {
        Some(self.acting(k))
    }

    fn radio_loss_periods(&self) -> Option<Vec<u64>> {
        self.radio.as_ref().map(|r| r.loss_periods().to_vec())
    }

    fn step(&mut self) -> Result<(), String> {
        self.fleet.step().map_err(|f| f.to_string())?;
        for k in 0..self.fleet.len() {
            let course = self.fleet.state(k).course;
            self.course_rate[k] = wrap_angle(course - self.course[k]) / self.dt;
            self.course[k] = course;
        }
        Ok(())
    }

    fn actuators(&self, k: usize) -> Option<Actuators> {
        let a = self.fleet.actuators(k);
        Some(Actuators {
            thrust: a.thrust,
            rudder: a.rudder,
            elevator: a.elevator,
        })
    }

    fn contacts(&self) -> (Option<u64>, Option<u64>) {
        let c = self.fleet.contacts();
        (
            Some(c.vehicle_vehicle),
            Some(c.vehicle_wall + c.vehicle_floor),
        )
    }
}
