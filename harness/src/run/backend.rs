//! The two sides of the loop as small traits, so the scheduler knows neither the FMI nor
//! rapier: a [`Plant`] (the particle fleet or the submarine fleet with its autopilots and
//! motion capture) and a [`ControllerBank`] (one controller per vehicle, native or FMU).

use controller_fmu::control::{Inputs, Outputs};

use plant::submarine::ActuatorCommand;

use super::record::{Measurement, TrueState};

/// Why the plant or a controller bank could not take a step, or the logger could not take a
/// sample: any error, whose message names the vehicle, the FMU instance or the call. The
/// crate's own plants and banks give a [`StepFault`]; a plant or bank from outside (a test's
/// mock, a user's own) gives its own type.
pub type StepError = Box<dyn std::error::Error + Send + Sync + 'static>;

/// The failures of this crate's plants and controller banks.
#[derive(Debug, thiserror::Error)]
pub enum StepFault {
    /// A call of a controller FMU instance failed.
    #[error("controller FMU instance {instance}: {error}")]
    Fmu {
        /// The instance's name.
        instance: String,
        /// What the call returned.
        error: crate::fmu::FmuError,
    },
    /// The scheduler handed a controller FMU instance fewer neighbours than it uses.
    #[error(
        "controller FMU instance {instance}: {given} neighbour inputs for {used} slots in use"
    )]
    NeighbourInputs {
        /// The instance's name.
        instance: String,
        /// Neighbour inputs given.
        given: usize,
        /// Neighbour slots in use.
        used: usize,
    },
    /// A particle's controller commanded a value that is not finite.
    #[error("particle {vehicle}: the controller commanded {value}")]
    Command {
        /// The particle.
        vehicle: usize,
        /// The command.
        value: f64,
    },
    /// A particle's state is no longer finite.
    #[error("particle {vehicle}: the state is no longer finite")]
    NotFinite {
        /// The particle.
        vehicle: usize,
    },
    /// The submarine test bed failed its step.
    #[error("{0}")]
    Testbed(plant::testbed::TestbedError),
}

/// The vehicles being flown.
pub trait Plant {
    /// Number of controlled vehicles.
    fn vehicles(&self) -> usize;
    /// True state of vehicle `k` now.
    fn truth(&self, k: usize) -> TrueState;
    /// What the motion capture reports now, at time `t`, for every vehicle.
    fn measure(&mut self, t: f64) -> Vec<Measurement>;
    /// The controller's commands for vehicle `k`, held until the next call:
    /// `turn_rate_cmd` / `steer_cmd` for steering, `thrust_cmd` and `elevator_cmd`.
    fn command(&mut self, k: usize, outputs: &ControlCommand);
    /// One tick of the onboard autopilots (the submarine's yaw-rate loop); planar plants
    /// have none.
    fn autopilot(&mut self) {}
    /// Advance one physics step.
    fn step(&mut self) -> Result<(), StepError>;
    /// What vehicle `k` reports now beyond its state (none by default).
    fn vehicle_extras(&self, _k: usize) -> VehicleExtras {
        VehicleExtras::default()
    }
    /// What the plant reports of the run so far beyond the states (none by default).
    fn extras(&self) -> PlantExtras {
        PlantExtras::default()
    }
}

/// What a plant reports of one vehicle beyond its state, each field where the plant has it.
/// A new kind of report is a new field here, not a new method of [`Plant`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VehicleExtras {
    /// Actuator positions, where the plant has actuators.
    pub actuators: Option<ActuatorCommand>,
    /// The commands the vehicle acts on now, where they can differ from the ones handed to
    /// [`Plant::command`] (the submarine's radio link); `None`: those.
    pub acting: Option<ControlCommand>,
}

/// What a plant reports of the whole run so far, each field where the plant has it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlantExtras {
    /// Vehicle-vehicle contacts, where the plant has bodies.
    pub collisions: Option<u64>,
    /// Vehicle-wall and vehicle-floor contacts, where the plant has bodies.
    pub wall_contacts: Option<u64>,
    /// Per vehicle, the control periods with the command link down, where the plant has a
    /// radio (`[radio]`).
    pub radio_loss_periods: Option<Vec<u64>>,
}

/// The commands a controller sends to its vehicle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControlCommand {
    /// Desired turn rate nu_k, rad/s (what a particle's turn rate follows).
    pub turn_rate_cmd: f64,
    /// Steering command u_k of (2.6), rad/s^2.
    pub steer_cmd: f64,
    /// Dive-plane command (positive: nose up), normalised.
    pub elevator_cmd: f64,
    /// Thrust command u_t, normalised.
    pub thrust_cmd: f64,
}

impl ControlCommand {
    /// The four commands of a controller's outputs.
    pub fn from_outputs(o: &Outputs) -> Self {
        Self {
            turn_rate_cmd: o.turn_rate_cmd,
            steer_cmd: o.steer_cmd,
            elevator_cmd: o.elevator_cmd,
            thrust_cmd: o.thrust_cmd,
        }
    }
}

/// One controller per vehicle.
pub trait ControllerBank {
    /// `"native"` or `"fmu"`.
    fn backend(&self) -> &'static str;
    /// Neighbour slots per controller (M).
    fn capacity(&self) -> usize;
    /// One sample for every vehicle: set `inputs[k]` on controller k, step it from `t` over
    /// the control period `h`, read its outputs into `outputs[k]` (as long as `inputs`;
    /// overwritten in place, so a bank need not allocate per period). A bank may fill only
    /// the neighbour slots in use (the scheduler reads no others).
    fn step(
        &mut self,
        t: f64,
        h: f64,
        inputs: &[Inputs],
        outputs: &mut [Outputs],
    ) -> Result<(), StepError>;
}
