//! The fleet model behind the FMU: parameters and commands in, [`Testbed`] ticks, measured
//! and true states out. It knows nothing of FMI; [`crate::fmi2`] exports it through the frame.
//!
//! - fmi2ExitInitializationMode builds the testbed from the parameters (every one checked,
//!   the vehicle file's numbers by the vehicle-file check) and takes the motion-capture
//!   sample of tick 0, so outputs read before the first step are those at the start.
//! - fmi2DoStep(t, h) hands each boat its commands, then runs h * physics_hz whole ticks
//!   ([`Testbed::advance`]); a step that is not a whole number of physics steps is refused.
//! - The FMU state is the parameters, the inputs and the log of the steps taken (their tick
//!   counts and commands); restoring rebuilds the testbed and replays the log, which gives
//!   the same world bit for bit because every step is deterministic. The log grows by 24
//!   bytes per boat and step (a 16-boat fleet at 20 Hz: 7.7 kB per simulated second).
use crate::config::FleetConfig;
use crate::error::FleetFmuError;
use crate::variables::{
    fleet_table, Actuator, Command, FleetParam, Initial, Measured, Slot, Truth,
};
use fmi_export::{Failure, Log, Model, Reader, Status, Value, VariableTable};
use plant::mocap::MocapConfig;
use plant::state::VehicleState;
use plant::submarine::InitialState;
use plant::testbed::{BoatCommand, Testbed, TestbedConfig, TickRates};
use std::path::Path;

/// Relative tolerance of "h is a whole number of physics steps".
const TICK_TOLERANCE: f64 = 1e-9;

/// The fleet's parameters as set.
#[derive(Clone, Debug, PartialEq)]
struct Parameters {
    vehicles: i32,
    tank: bool,
    physics_hz: i32,
    autopilot_hz: i32,
    mocap_hz: i32,
    seed: i32,
    mocap: bool,
    mocap_position_noise_std: f64,
    mocap_attitude_noise_std: f64,
    mocap_dropout_probability: f64,
    mocap_dropout_mean_duration: f64,
    mocap_derived: bool,
    /// One per number of the vehicle file.
    vehicle: Vec<f64>,
    /// Per boat: x0, y0, depth0, course0, speed0.
    initial: Vec<[f64; 5]>,
}

fn initial_index(f: Initial) -> usize {
    match f {
        Initial::X0 => 0,
        Initial::Y0 => 1,
        Initial::Depth0 => 2,
        Initial::Course0 => 3,
        Initial::Speed0 => 4,
    }
}

fn command_index(f: Command) -> usize {
    match f {
        Command::TurnRate => 0,
        Command::Elevator => 1,
        Command::Thrust => 2,
    }
}

/// The steps taken since initialization: enough to rebuild the world.
#[derive(Clone, Debug, Default, PartialEq)]
struct StepLog {
    /// Physics ticks of each step.
    ticks: Vec<u64>,
    /// Per step, per boat flown: turn rate, elevator and thrust commands.
    commands: Vec<[f64; 3]>,
}

/// The fleet as the export frame's model: its parameters, inputs, the testbed once built,
/// and the log of steps that rebuilds it from an FMU state.
pub struct FleetModel {
    config: FleetConfig,
    params: Parameters,
    /// Per boat (all MAX): turn rate, elevator and thrust commands.
    inputs: Vec<[f64; 3]>,
    testbed: Option<Testbed>,
    /// The true states after the last step, per boat flown.
    truth: Vec<VehicleState>,
    log: StepLog,
}

impl FleetModel {
    fn start(config: &FleetConfig, table: &VariableTable<Slot>) -> Self {
        let n = config.max_vehicles;
        let mut model = Self {
            config: config.clone(),
            params: Parameters {
                vehicles: n as i32,
                tank: false,
                physics_hz: 200,
                autopilot_hz: 50,
                mocap_hz: 20,
                seed: 1,
                mocap: false,
                mocap_position_noise_std: 0.0,
                mocap_attitude_noise_std: 0.0,
                mocap_dropout_probability: 0.0,
                mocap_dropout_mean_duration: 0.0,
                mocap_derived: false,
                vehicle: config.vehicle.numbers().iter().map(|n| n.value).collect(),
                initial: vec![[0.0; 5]; n],
            },
            inputs: vec![[0.0; 3]; n],
            testbed: None,
            truth: Vec::new(),
            log: StepLog::default(),
        };
        for v in table.variables() {
            if let Some(start) = v.start {
                model.set(v.slot, start);
            }
        }
        model
    }

    /// The testbed's configuration from the parameters, every one checked.
    fn testbed_config(&self) -> Result<TestbedConfig, FleetFmuError> {
        let p = &self.params;
        let hz = |name: &'static str, value: i32| {
            u32::try_from(value)
                .ok()
                .filter(|&x| x > 0)
                .ok_or(FleetFmuError::NotPositive { name, value })
        };
        let rates = TickRates::new(
            hz("physics_hz", p.physics_hz)?,
            hz("autopilot_hz", p.autopilot_hz)?,
            hz("mocap_hz", p.mocap_hz)?,
        )?;
        let vehicle = self.config.vehicle.params(&p.vehicle)?;
        let n = p.vehicles as usize;
        let initial = p.initial[..n]
            .iter()
            .map(|i| InitialState {
                position: [i[0], i[1], i[2]],
                roll: 0.0,
                pitch: 0.0,
                yaw: i[3],
                forward_speed: i[4],
            })
            .collect();
        Ok(TestbedConfig {
            vehicle,
            initial,
            tank: p.tank,
            rates,
            mocap: p.mocap.then_some(MocapConfig {
                position_noise_std: p.mocap_position_noise_std,
                attitude_noise_std: p.mocap_attitude_noise_std,
                dropout_probability: p.mocap_dropout_probability,
                dropout_mean_duration: p.mocap_dropout_mean_duration,
                derived: p.mocap_derived,
            }),
            seed: p.seed as u64,
        })
    }

    /// Build the testbed and measure at tick 0.
    fn build(&mut self) -> Result<(), FleetFmuError> {
        let config = self.testbed_config()?;
        let mut testbed = Testbed::new(&config)?;
        testbed.measure(config.rates.time(0));
        self.truth = (0..testbed.len()).map(|k| testbed.state(k)).collect();
        self.testbed = Some(testbed);
        self.log = StepLog::default();
        Ok(())
    }

    /// One step of `ticks` physics ticks with `commands` (one per boat flown).
    fn advance(&mut self, ticks: u64, commands: &[[f64; 3]]) -> Result<(), FleetFmuError> {
        let Some(testbed) = self.testbed.as_mut() else {
            return Err(FleetFmuError::NotBuilt);
        };
        for (k, c) in commands.iter().enumerate() {
            testbed.command(
                k,
                BoatCommand {
                    turn_rate: Some(c[0]),
                    elevator: c[1],
                    thrust: c[2],
                },
            );
        }
        testbed.advance(ticks)?;
        for (k, s) in self.truth.iter_mut().enumerate() {
            *s = testbed.state(k);
        }
        self.log.ticks.push(ticks);
        self.log.commands.extend_from_slice(commands);
        Ok(())
    }

    fn flown(&self) -> usize {
        self.testbed.as_ref().map_or(0, Testbed::len)
    }
}

impl Model for FleetModel {
    type Slot = Slot;
    type Config = FleetConfig;
    type Error = FleetFmuError;

    const IDENTIFIER: &'static str = crate::variables::MODEL_IDENTIFIER;
    const STATE_MAGIC: [u8; 8] = *b"SFFMUST1";

    fn configure(resources: Option<&Path>) -> Result<FleetConfig, FleetFmuError> {
        crate::config::load(resources)
    }

    fn describe(config: &FleetConfig) -> String {
        format!(
            "for fleets of up to {} boats of {}",
            config.max_vehicles,
            config.vehicle.origin()
        )
    }

    fn table(config: &FleetConfig) -> Result<VariableTable<Slot>, FleetFmuError> {
        fleet_table(config.max_vehicles, &config.vehicle)
    }

    fn new(config: &FleetConfig, table: &VariableTable<Slot>) -> Self {
        Self::start(config, table)
    }

    fn get(&self, slot: Slot) -> Value {
        let p = &self.params;
        let real = Value::Float64;
        match slot {
            Slot::Fleet(f) => match f {
                FleetParam::Vehicles => Value::Int32(p.vehicles),
                FleetParam::Tank => Value::Boolean(p.tank),
                FleetParam::PhysicsHz => Value::Int32(p.physics_hz),
                FleetParam::AutopilotHz => Value::Int32(p.autopilot_hz),
                FleetParam::MocapHz => Value::Int32(p.mocap_hz),
                FleetParam::Seed => Value::Int32(p.seed),
                FleetParam::Mocap => Value::Boolean(p.mocap),
                FleetParam::MocapPositionNoiseStd => real(p.mocap_position_noise_std),
                FleetParam::MocapAttitudeNoiseStd => real(p.mocap_attitude_noise_std),
                FleetParam::MocapDropoutProbability => real(p.mocap_dropout_probability),
                FleetParam::MocapDropoutMeanDuration => real(p.mocap_dropout_mean_duration),
                FleetParam::MocapDerived => Value::Boolean(p.mocap_derived),
            },
            Slot::Vehicle(i) => real(p.vehicle[i]),
            Slot::Initial(k, f) => real(p.initial[k][initial_index(f)]),
            Slot::Command(k, f) => real(self.inputs[k][command_index(f)]),
            Slot::ContactsVehicleVehicle | Slot::ContactsVehicleWall => {
                let c = self
                    .testbed
                    .as_ref()
                    .map(Testbed::contacts)
                    .unwrap_or_default();
                let n = if matches!(slot, Slot::ContactsVehicleVehicle) {
                    c.vehicle_vehicle
                } else {
                    c.vehicle_wall + c.vehicle_floor
                };
                Value::Int32(i32::try_from(n).unwrap_or(i32::MAX))
            }
            Slot::Measured(k, f) => {
                let m = self
                    .testbed
                    .as_ref()
                    .and_then(|t| t.measured().get(k).copied())
                    .unwrap_or_default();
                match f {
                    Measured::X => real(m.x),
                    Measured::Y => real(m.y),
                    Measured::Course => real(m.course),
                    Measured::Speed => real(m.speed),
                    Measured::TurnRate => real(m.turn_rate),
                    Measured::Depth => real(m.depth),
                    Measured::Valid => Value::Boolean(m.valid),
                }
            }
            Slot::Truth(k, f) => {
                let s = self.truth.get(k).copied().unwrap_or_default();
                real(match f {
                    Truth::X => s.position[0],
                    Truth::Y => s.position[1],
                    Truth::Depth => s.depth,
                    Truth::Roll => s.roll,
                    Truth::Pitch => s.pitch,
                    Truth::Yaw => s.yaw,
                    Truth::Course => s.course,
                    Truth::Speed => s.speed,
                    Truth::TurnRate => self
                        .testbed
                        .as_ref()
                        .filter(|_| k < self.flown())
                        .map_or(0.0, |t| t.course_rate(k)),
                    Truth::U => s.velocity_body[0],
                    Truth::V => s.velocity_body[1],
                    Truth::W => s.velocity_body[2],
                    Truth::P => s.body_rates[0],
                    Truth::Q => s.body_rates[1],
                    Truth::R => s.body_rates[2],
                })
            }
            Slot::Actuator(k, f) => {
                let a = self
                    .testbed
                    .as_ref()
                    .filter(|_| k < self.flown())
                    .map(|t| t.actuators(k))
                    .unwrap_or_default();
                real(match f {
                    Actuator::Rudder => a.rudder,
                    Actuator::Elevator => a.elevator,
                    Actuator::Thrust => a.thrust,
                })
            }
        }
    }

    fn check(&self, slot: Slot, value: Value) -> Result<(), FleetFmuError> {
        let max = self.config.max_vehicles;
        match (slot, value) {
            (Slot::Fleet(FleetParam::Vehicles), Value::Int32(n))
                if !(1..=max as i64).contains(&i64::from(n)) =>
            {
                Err(FleetFmuError::Vehicles { vehicles: n, max })
            }
            (
                Slot::Fleet(FleetParam::PhysicsHz | FleetParam::AutopilotHz | FleetParam::MocapHz),
                Value::Int32(hz),
            ) if hz <= 0 => Err(FleetFmuError::Rate(hz)),
            (Slot::Fleet(FleetParam::Seed), Value::Int32(s)) if s < 0 => {
                Err(FleetFmuError::Seed(s))
            }
            _ => Ok(()),
        }
    }

    fn set(&mut self, slot: Slot, value: Value) {
        let p = &mut self.params;
        match slot {
            Slot::Fleet(f) => match f {
                FleetParam::Vehicles => p.vehicles = value.as_i32(),
                FleetParam::Tank => p.tank = value.as_bool(),
                FleetParam::PhysicsHz => p.physics_hz = value.as_i32(),
                FleetParam::AutopilotHz => p.autopilot_hz = value.as_i32(),
                FleetParam::MocapHz => p.mocap_hz = value.as_i32(),
                FleetParam::Seed => p.seed = value.as_i32(),
                FleetParam::Mocap => p.mocap = value.as_bool(),
                FleetParam::MocapPositionNoiseStd => p.mocap_position_noise_std = value.as_f64(),
                FleetParam::MocapAttitudeNoiseStd => p.mocap_attitude_noise_std = value.as_f64(),
                FleetParam::MocapDropoutProbability => p.mocap_dropout_probability = value.as_f64(),
                FleetParam::MocapDropoutMeanDuration => {
                    p.mocap_dropout_mean_duration = value.as_f64()
                }
                FleetParam::MocapDerived => p.mocap_derived = value.as_bool(),
            },
            Slot::Vehicle(i) => p.vehicle[i] = value.as_f64(),
            Slot::Initial(k, f) => p.initial[k][initial_index(f)] = value.as_f64(),
            Slot::Command(k, f) => self.inputs[k][command_index(f)] = value.as_f64(),
            // Outputs are never set (the frame refuses them).
            _ => {}
        }
    }

    fn exit_initialization(&mut self, _start_time: f64, log: &dyn Log) -> Result<Status, Failure> {
        self.build().map_err(|e| Failure::Refused(e.to_string()))?;
        if log.events_enabled() {
            log.event(&format!(
                "fmi2ExitInitializationMode: {} boats built{}",
                self.flown(),
                if self.params.tank { " in the tank" } else { "" }
            ));
        }
        Ok(Status::Ok)
    }

    fn do_step(&mut self, t: f64, h: f64, _log: &dyn Log) -> Result<Status, Failure> {
        let hz = f64::from(self.params.physics_hz);
        let ticks = (h * hz).round();
        if ticks < 1.0 || (h * hz - ticks).abs() > TICK_TOLERANCE * ticks {
            return Err(Failure::Refused(format!(
                "communicationStepSize = {h} is not a whole number of physics steps of 1/{} s \
                 (h * physics_hz = {}); the fleet steps only whole physics steps",
                self.params.physics_hz,
                h * hz
            )));
        }
        let n = self.flown();
        // Copied so that the log and the inputs are not borrowed together; no allocation
        // beyond the log's growth.
        let commands: Vec<[f64; 3]> = self.inputs[..n].to_vec();
        self.advance(ticks as u64, &commands).map_err(|e| {
            Failure::Error(format!(
                "the plant stopped in the step from t = {t}: {e}; the instance is now in the error state"
            ))
        })?;
        Ok(Status::Ok)
    }

    fn save(&self, out: &mut Vec<u8>) {
        let p = &self.params;
        for i in [p.vehicles, p.physics_hz, p.autopilot_hz, p.mocap_hz, p.seed] {
            out.extend_from_slice(&i.to_le_bytes());
        }
        out.extend_from_slice(&[p.tank as u8, p.mocap as u8, p.mocap_derived as u8]);
        let reals = [
            p.mocap_position_noise_std,
            p.mocap_attitude_noise_std,
            p.mocap_dropout_probability,
            p.mocap_dropout_mean_duration,
        ];
        let all = reals
            .iter()
            .chain(&p.vehicle)
            .chain(p.initial.iter().flatten())
            .chain(self.inputs.iter().flatten());
        for x in all {
            out.extend_from_slice(&x.to_le_bytes());
        }
        out.push(self.testbed.is_some() as u8);
        out.extend_from_slice(&(self.log.ticks.len() as u64).to_le_bytes());
        for t in &self.log.ticks {
            out.extend_from_slice(&t.to_le_bytes());
        }
        for x in self.log.commands.iter().flatten() {
            out.extend_from_slice(&x.to_le_bytes());
        }
    }

    fn restore(&mut self, bytes: &[u8], stepping: bool) -> Result<(), FleetFmuError> {
        let mut r = Reader::new(bytes);
        let p = &mut self.params;
        p.vehicles = r.i32()?;
        p.physics_hz = r.i32()?;
        p.autopilot_hz = r.i32()?;
        p.mocap_hz = r.i32()?;
        p.seed = r.i32()?;
        p.tank = r.flag("tank")?;
        p.mocap = r.flag("mocap")?;
        p.mocap_derived = r.flag("mocap_derived")?;
        p.mocap_position_noise_std = r.finite("mocap_position_noise_std")?;
        p.mocap_attitude_noise_std = r.finite("mocap_attitude_noise_std")?;
        p.mocap_dropout_probability = r.finite("mocap_dropout_probability")?;
        p.mocap_dropout_mean_duration = r.finite("mocap_dropout_mean_duration")?;
        for x in p.vehicle.iter_mut().chain(p.initial.iter_mut().flatten()) {
            *x = r.finite("a parameter")?;
        }
        for x in self.inputs.iter_mut().flatten() {
            *x = r.finite("an input")?;
        }
        if !(1..=self.config.max_vehicles as i64).contains(&i64::from(self.params.vehicles)) {
            return Err(FleetFmuError::StateVehicles(self.params.vehicles));
        }
        let built = r.flag("fleet")?;
        let steps = r.u64()? as usize;
        let mut log = StepLog::default();
        for _ in 0..steps {
            log.ticks.push(r.u64()?);
        }
        if built {
            self.build()?;
            let n = self.flown();
            let mut commands = vec![[0.0; 3]; n];
            for &ticks in &log.ticks {
                for c in commands.iter_mut() {
                    for x in c.iter_mut() {
                        *x = r.finite("a logged command")?;
                    }
                }
                self.advance(ticks, &commands)
                    .map_err(|e| FleetFmuError::Replay(Box::new(e)))?;
            }
        } else if steps > 0 {
            return Err(FleetFmuError::StepsWithoutFleet);
        } else if stepping {
            return Err(FleetFmuError::StepCompleteWithoutFleet);
        }
        Ok(r.finished()?)
    }
}
