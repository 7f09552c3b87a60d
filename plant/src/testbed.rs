//! The testbed of chapter 5 as one object: a [`Fleet`] of submarines in one rapier world,
//! one onboard yaw-rate autopilot per boat (section 5.1: turn-rate command in, rudder out)
//! and the motion capture of section 5.2 with its per-vehicle random streams.
//!
//! `harness run` and the `SubmarineFleet` FMU both fly the plant through this object, so the
//! two step it with the same code. Everything runs on integer ticks of the physics rate; the
//! autopilot and the motion capture run every [`TickRates::autopilot_every`] and
//! [`TickRates::mocap_every`] ticks, and the time of tick i is i / physics_hz.
//!
//! Order inside tick i (the harness's scheduler interleaves the controllers at the marks):
//! measure on a mocap tick (controllers, commands), the autopilot update on an autopilot
//! tick, then one physics step. [`Testbed::advance`] runs whole ticks in that order for a
//! master that hands the commands over before the ticks of a communication step.
use crate::autopilot::YawRateAutopilot;
use crate::mocap::{Measurement, MocapConfig, MocapConfigError, MotionCapture};
use crate::state::VehicleState;
use crate::submarine::{
    ActuatorCommand, BuildError, Fleet, FleetBuilder, InitialState, PlantFault,
};
use crate::tank::ContactCounts;
use crate::tank::TankSpec;
use crate::vehicle::VehicleParams;

/// `a` wrapped to (-pi, pi] by `a - 2 pi floor((a + pi) / 2 pi)`: the course difference of
/// the turn rate (and the harness's angle wrap). It can differ from
/// [`crate::state::wrap_angle`] in the last bits, so the testbed keeps this one.
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let w = a - TAU * ((a + PI) / TAU).floor();
    if w <= -PI {
        w + TAU
    } else {
        w
    }
}

/// The rates of the testbed: the physics rate and, as whole numbers of its ticks, the
/// autopilot's and the motion capture's periods.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TickRates {
    /// The physics rate (Hz).
    pub physics_hz: u32,
    /// Physics ticks per autopilot update.
    pub autopilot_every: u64,
    /// Physics ticks per motion-capture sample.
    pub mocap_every: u64,
}

/// A testbed that cannot be built or stepped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TestbedError {
    /// The physics rate is 0.
    #[error("physics_hz must be positive")]
    ZeroPhysicsRate,
    /// The autopilot or motion-capture rate does not divide the physics rate.
    #[error("{name} = {hz} must be positive and divide physics_hz = {physics_hz}")]
    Rate {
        /// `autopilot_hz` or `mocap_hz`.
        name: &'static str,
        /// Its value (Hz).
        hz: u32,
        /// The physics rate (Hz).
        physics_hz: u32,
    },
    /// The fleet cannot be built.
    #[error("cannot build the fleet: {0}")]
    Build(BuildError),
    /// The motion capture's configuration is unusable.
    #[error("{0}")]
    Mocap(MocapConfigError),
    /// A vehicle's state became non-finite or ran away.
    #[error("{0}")]
    Fault(Box<PlantFault>),
}

impl TickRates {
    /// The rates for `physics_hz`, `autopilot_hz` and `mocap_hz`; each must divide the
    /// physics rate.
    pub fn new(physics_hz: u32, autopilot_hz: u32, mocap_hz: u32) -> Result<Self, TestbedError> {
        if physics_hz == 0 {
            return Err(TestbedError::ZeroPhysicsRate);
        }
        let every = |name: &'static str, hz: u32| {
            if hz == 0 || !physics_hz.is_multiple_of(hz) {
                Err(TestbedError::Rate {
                    name,
                    hz,
                    physics_hz,
                })
            } else {
                Ok(u64::from(physics_hz / hz))
            }
        };
        Ok(Self {
            physics_hz,
            autopilot_every: every("autopilot_hz", autopilot_hz)?,
            mocap_every: every("mocap_hz", mocap_hz)?,
        })
    }

    /// The time of tick `tick`, s: one division, never an accumulated sum.
    pub fn time(&self, tick: u64) -> f64 {
        tick as f64 / f64::from(self.physics_hz)
    }

    /// The autopilot's rate, Hz.
    pub fn autopilot_hz(&self) -> u32 {
        self.physics_hz / self.autopilot_every as u32
    }

    /// The physics step, s.
    pub fn dt(&self) -> f64 {
        1.0 / f64::from(self.physics_hz)
    }
}

/// Everything a testbed is built from.
#[derive(Clone, Debug, PartialEq)]
pub struct TestbedConfig {
    /// The boats' model (all alike).
    pub vehicle: VehicleParams,
    /// One per boat.
    pub initial: Vec<InitialState>,
    /// The 50 ft tank of chapter 5 around the boats.
    pub tank: bool,
    /// The physics, autopilot and motion-capture rates.
    pub rates: TickRates,
    /// `None`: ideal measurements (the true states).
    pub mocap: Option<MocapConfig>,
    /// Seeds the motion capture's streams.
    pub seed: u64,
}

/// What a boat acts on: the thrust and elevator commands go to the actuators, the turn-rate
/// command to the autopilot (`None`: none received, the autopilot holds its last one).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BoatCommand {
    /// Propeller thrust command (N), to the actuators.
    pub thrust: f64,
    /// Elevator (stern plane) angle command (rad), to the actuators.
    pub elevator: f64,
    /// Turn-rate command (rad/s), to the autopilot.
    pub turn_rate: Option<f64>,
}

/// The fleet, its autopilots and the motion capture.
pub struct Testbed {
    fleet: Fleet,
    autopilots: Vec<YawRateAutopilot>,
    mocap: Option<MotionCapture>,
    rates: TickRates,
    acting: Vec<BoatCommand>,
    rudder: Vec<f64>,
    /// Per boat: d course / dt by the backward difference over the last physics step (the
    /// plant reports the Euler yaw rate, which differs from the course rate while the
    /// sideslip changes). Zero before the first step.
    course_rate: Vec<f64>,
    /// Per boat: the course after the last physics step, the left end of the next difference.
    course: Vec<f64>,
    /// The physics ticks taken.
    tick: u64,
    /// The last motion-capture sample.
    measured: Vec<Measurement>,
}

impl Testbed {
    /// The boats of `config` at their initial states, with their autopilots and the motion capture, at tick 0.
    pub fn new(config: &TestbedConfig) -> Result<Self, TestbedError> {
        let mut builder = FleetBuilder::new(config.rates.dt());
        for initial in &config.initial {
            builder = builder.vehicle(config.vehicle.clone(), *initial);
        }
        let fleet = builder
            .tank(config.tank.then(TankSpec::default))
            .build()
            .map_err(TestbedError::Build)?;
        let n = fleet.len();
        let mocap = config
            .mocap
            .map(|m| MotionCapture::try_new(m, n, config.seed))
            .transpose()
            .map_err(TestbedError::Mocap)?;
        let course = fleet.states().iter().map(|s| s.course).collect();
        let autopilot_period = 1.0 / f64::from(config.rates.autopilot_hz());
        Ok(Self {
            fleet,
            autopilots: (0..n)
                .map(|_| {
                    let mut a = YawRateAutopilot::new(&config.vehicle);
                    a.period = autopilot_period;
                    a
                })
                .collect(),
            mocap,
            rates: config.rates,
            acting: vec![BoatCommand::default(); n],
            rudder: vec![0.0; n],
            course_rate: vec![0.0; n],
            course,
            tick: 0,
            measured: Vec::new(),
        })
    }

    /// The number of boats.
    pub fn len(&self) -> usize {
        self.fleet.len()
    }

    /// Whether there is no boat.
    pub fn is_empty(&self) -> bool {
        self.fleet.is_empty()
    }

    /// The tick rates it runs at.
    pub fn rates(&self) -> TickRates {
        self.rates
    }

    /// The fleet the boats are simulated in.
    pub fn fleet(&self) -> &Fleet {
        &self.fleet
    }

    /// The physics ticks taken so far.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// The true state of boat `k`.
    pub fn state(&self, k: usize) -> VehicleState {
        self.fleet.state(k)
    }

    /// The depth of boat `k` (m): [`VehicleState::depth`] of [`Testbed::state`].
    pub fn depth(&self, k: usize) -> f64 {
        self.fleet.depth(k)
    }

    /// Boat `k`'s course rate over the last physics step (0 before the first).
    pub fn course_rate(&self, k: usize) -> f64 {
        self.course_rate[k]
    }

    /// What boat `k` acts on now.
    pub fn acting(&self, k: usize) -> BoatCommand {
        self.acting[k]
    }

    /// The actuator positions of boat `k`.
    pub fn actuators(&self, k: usize) -> ActuatorCommand {
        self.fleet.actuators(k)
    }

    /// The contacts counted so far (hull to hull, wall, floor).
    pub fn contacts(&self) -> ContactCounts {
        self.fleet.contacts()
    }

    /// The motion capture's sample of every boat at time `t` (the true states, with the
    /// course rate as turn rate, without a motion capture); also kept as [`Testbed::measured`].
    pub fn measure(&mut self, t: f64) -> &[Measurement] {
        self.measured = match &mut self.mocap {
            Some(mocap) => mocap.measure(t, &self.fleet.states()),
            None => (0..self.fleet.len())
                .map(|k| {
                    let s = self.fleet.state(k);
                    Measurement {
                        valid: true,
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
                })
                .collect(),
        };
        &self.measured
    }

    /// The last sample of [`Testbed::measure`] (empty before the first).
    pub fn measured(&self) -> &[Measurement] {
        &self.measured
    }

    /// Hand boat `k` the command it acts on from now on.
    pub fn command(&mut self, k: usize, command: BoatCommand) {
        self.acting[k] = command;
        self.send(k);
    }

    fn send(&mut self, k: usize) {
        let c = self.acting[k];
        self.fleet.set_command(
            k,
            ActuatorCommand {
                thrust: c.thrust,
                rudder: self.rudder[k],
                elevator: c.elevator,
            },
        );
    }

    /// One update of every boat's autopilot from its turn-rate command and its gyro.
    pub fn autopilot(&mut self) {
        for k in 0..self.fleet.len() {
            let gyro_yaw_rate = self.fleet.yaw_body_rate(k);
            self.rudder[k] = self.autopilots[k].update(self.acting[k].turn_rate, gyro_yaw_rate);
            self.send(k);
        }
    }

    /// One physics step of every boat.
    pub fn step(&mut self) -> Result<(), TestbedError> {
        self.fleet
            .step()
            .map_err(|f| TestbedError::Fault(Box::new(f)))?;
        let dt = self.rates.dt();
        for k in 0..self.fleet.len() {
            let course = self.fleet.course(k);
            self.course_rate[k] = wrap_angle(course - self.course[k]) / dt;
            self.course[k] = course;
        }
        self.tick += 1;
        Ok(())
    }

    /// `ticks` whole ticks from the current one, in the order of the module documentation:
    /// the autopilot on its ticks, the physics step, and the motion capture at the end of a
    /// tick that lands on a mocap tick (so the sample at the end of a communication step is
    /// the one taken at its end). The commands in force are the ones handed over last.
    pub fn advance(&mut self, ticks: u64) -> Result<(), TestbedError> {
        for _ in 0..ticks {
            if self.tick.is_multiple_of(self.rates.autopilot_every) {
                self.autopilot();
            }
            self.step()?;
            if self.tick.is_multiple_of(self.rates.mocap_every) {
                self.measure(self.rates.time(self.tick));
            }
        }
        Ok(())
    }
}
