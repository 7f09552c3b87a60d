//! The variable table of `SubmarineFleet`: the one source of its names, value references,
//! types, start values and units. `modelDescription.xml` and the GUID are generated from it.
//!
//! Layout of the value references (from 0, in this order): the fleet's parameters
//! ([`FleetParam::ALL`]), one parameter per number of the vehicle file (`vehicle.<toml
//! path>`, arrays 1-based), the two contact counters, then one block per boat k = 1..MAX:
//! its initial state (`veh[k].x0`, ...), its three command inputs, its measured outputs, its
//! true state and its actuator positions.
use crate::error::FleetFmuError;
use crate::vehicle_file::VehicleFile;
use fmi_export::{Causality, Guid, TableBuilder, Value, VarType, Variability, VariableTable};

/// The model identifier: the library is `binaries/linux64/SubmarineFleet.so`.
pub const MODEL_IDENTIFIER: &str = "SubmarineFleet";
/// The largest fleet when `resources/config.txt` does not say otherwise.
pub const DEFAULT_MAX_VEHICLES: usize = 16;
/// The largest fleet `pack` accepts.
pub const MAX_MAX_VEHICLES: usize = 1024;

/// The fleet-wide parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FleetParam {
    /// `vehicles`: how many boats fly (at most the packed size).
    Vehicles,
    /// `tank`: the 50 ft tank's walls and floor as colliders.
    Tank,
    /// `physics_hz`: the physics rate, Hz.
    PhysicsHz,
    /// `autopilot_hz`: the onboard yaw-rate autopilot's rate, Hz.
    AutopilotHz,
    /// `mocap_hz`: the motion capture's rate, Hz.
    MocapHz,
    /// `seed`: the seed of the motion capture's noise and dropouts.
    Seed,
    /// `mocap`: measure through the motion capture (else the true state).
    Mocap,
    /// `mocap_position_noise_std`: position noise, m.
    MocapPositionNoiseStd,
    /// `mocap_attitude_noise_std`: attitude noise, rad.
    MocapAttitudeNoiseStd,
    /// `mocap_dropout_probability`: chance per sample that tracking is lost.
    MocapDropoutProbability,
    /// `mocap_dropout_mean_duration`: mean length of a tracking loss, s.
    MocapDropoutMeanDuration,
    /// `mocap_derived`: speed, course and turn rate differenced from positions.
    MocapDerived,
}

impl FleetParam {
    /// Every fleet parameter, in the table's order.
    pub const ALL: [FleetParam; 12] = [
        Self::Vehicles,
        Self::Tank,
        Self::PhysicsHz,
        Self::AutopilotHz,
        Self::MocapHz,
        Self::Seed,
        Self::Mocap,
        Self::MocapPositionNoiseStd,
        Self::MocapAttitudeNoiseStd,
        Self::MocapDropoutProbability,
        Self::MocapDropoutMeanDuration,
        Self::MocapDerived,
    ];

    /// The FMU variable name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Vehicles => "vehicles",
            Self::Tank => "tank",
            Self::PhysicsHz => "physics_hz",
            Self::AutopilotHz => "autopilot_hz",
            Self::MocapHz => "mocap_hz",
            Self::Seed => "seed",
            Self::Mocap => "mocap",
            Self::MocapPositionNoiseStd => "mocap_position_noise_std",
            Self::MocapAttitudeNoiseStd => "mocap_attitude_noise_std",
            Self::MocapDropoutProbability => "mocap_dropout_probability",
            Self::MocapDropoutMeanDuration => "mocap_dropout_mean_duration",
            Self::MocapDerived => "mocap_derived",
        }
    }

    /// The FMU type.
    pub fn ty(self) -> VarType {
        match self {
            Self::Vehicles | Self::PhysicsHz | Self::AutopilotHz | Self::MocapHz | Self::Seed => {
                VarType::Int32
            }
            Self::Tank | Self::Mocap | Self::MocapDerived => VarType::Boolean,
            _ => VarType::Float64,
        }
    }

    /// The start value for a fleet of up to `max_vehicles`: every boat, the testbed's rates
    /// (200, 50 and 20 Hz), open water, ideal measurements, seed 1.
    pub fn start(self, max_vehicles: usize) -> Value {
        match self {
            Self::Vehicles => Value::Int32(max_vehicles as i32),
            Self::PhysicsHz => Value::Int32(200),
            Self::AutopilotHz => Value::Int32(50),
            Self::MocapHz => Value::Int32(20),
            Self::Seed => Value::Int32(1),
            Self::Tank | Self::Mocap | Self::MocapDerived => Value::Boolean(false),
            _ => Value::Float64(0.0),
        }
    }

    /// The unit in `modelDescription.xml`, if any.
    pub fn unit(self) -> Option<&'static str> {
        match self {
            Self::MocapPositionNoiseStd => Some("m"),
            Self::MocapAttitudeNoiseStd => Some("rad"),
            Self::MocapDropoutMeanDuration => Some("s"),
            _ => None,
        }
    }

    /// The `description` attribute.
    pub fn description(self) -> &'static str {
        match self {
            Self::Vehicles => {
                "boats flown, 1 to the packed maximum; the blocks of the others read 0"
            }
            Self::Tank => "true: the walls and floor of the 50 ft tank of chapter 5",
            Self::PhysicsHz => {
                "physics rate, Hz; a communication step is a whole number of its steps"
            }
            Self::AutopilotHz => {
                "rate of the onboard yaw-rate autopilot (figure 5.4), Hz; divides physics_hz"
            }
            Self::MocapHz => "rate of the motion capture (section 5.2), Hz; divides physics_hz",
            Self::Seed => "seeds the motion capture's per-boat random streams (0 to 2147483647)",
            Self::Mocap => {
                "false: ideal measurements (the true state); true: the motion-capture model"
            }
            Self::MocapPositionNoiseStd => {
                "motion capture: standard deviation of the noise on x, y and depth"
            }
            Self::MocapAttitudeNoiseStd => {
                "motion capture: standard deviation of the noise on roll, pitch and yaw"
            }
            Self::MocapDropoutProbability => {
                "motion capture: probability per sample that a tracking loss starts"
            }
            Self::MocapDropoutMeanDuration => "motion capture: mean duration of a tracking loss",
            Self::MocapDerived => {
                "motion capture: course, speed and turn rate by differencing the measured poses"
            }
        }
    }
}

/// A boat's initial state (parameters).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Initial {
    /// `x0`: north, m.
    X0,
    /// `y0`: east, m.
    Y0,
    /// `depth0`: depth, m (positive down).
    Depth0,
    /// `course0`: heading, rad.
    Course0,
    /// `speed0`: forward speed, m/s.
    Speed0,
}

/// A boat's commands (inputs): the controller FMU's outputs of the same names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Command {
    /// `turn_rate_cmd`: the autopilot's yaw-rate setpoint, rad/s.
    TurnRate,
    /// `elevator_cmd`: the dive-plane command.
    Elevator,
    /// `thrust_cmd`: the thrust command.
    Thrust,
}

/// What the motion capture reports of a boat (outputs): the controller FMU's inputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Measured {
    /// North, m.
    X,
    /// East, m.
    Y,
    /// Course, rad.
    Course,
    /// Horizontal speed, m/s.
    Speed,
    /// Turn rate, rad/s.
    TurnRate,
    /// Depth, m.
    Depth,
    /// False while tracking is lost.
    Valid,
}

/// A boat's true state (outputs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Truth {
    /// North, m.
    X,
    /// East, m.
    Y,
    /// Depth, m.
    Depth,
    /// Roll, rad.
    Roll,
    /// Pitch, rad.
    Pitch,
    /// Yaw, rad.
    Yaw,
    /// Course of the horizontal velocity, rad.
    Course,
    /// Horizontal speed, m/s.
    Speed,
    /// Turn rate of the course, rad/s.
    TurnRate,
    /// Surge velocity (body x), m/s.
    U,
    /// Sway velocity (body y), m/s.
    V,
    /// Heave velocity (body z), m/s.
    W,
    /// Roll rate, rad/s.
    P,
    /// Pitch rate, rad/s.
    Q,
    /// Yaw rate, rad/s.
    R,
}

/// A boat's actuator positions after limits and lag (outputs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Actuator {
    /// The rudder angle.
    Rudder,
    /// The dive-plane angle.
    Elevator,
    /// The thrust.
    Thrust,
}

/// Where a variable's value lives. Boat indices are 0-based here (`veh[k]` is k - 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Slot {
    /// A fleet-wide parameter.
    Fleet(FleetParam),
    /// The i-th number of the vehicle file ([`VehicleFile::numbers`]).
    Vehicle(usize),
    /// `contacts_vehicle_vehicle`: boat-boat contacts so far.
    ContactsVehicleVehicle,
    /// `contacts_vehicle_wall`: boat-tank contacts so far.
    ContactsVehicleWall,
    /// Boat k's initial state.
    Initial(usize, Initial),
    /// Boat k's command input.
    Command(usize, Command),
    /// What the motion capture reports of boat k.
    Measured(usize, Measured),
    /// Boat k's true state.
    Truth(usize, Truth),
    /// Boat k's actuator positions.
    Actuator(usize, Actuator),
}

const INITIAL: [(Initial, &str, Option<&str>, &str); 5] = [
    (Initial::X0, "x0", Some("m"), "initial position north"),
    (Initial::Y0, "y0", Some("m"), "initial position east"),
    (
        Initial::Depth0,
        "depth0",
        Some("m"),
        "initial depth, positive down",
    ),
    (
        Initial::Course0,
        "course0",
        Some("rad"),
        "initial course = yaw (no sideslip)",
    ),
    (
        Initial::Speed0,
        "speed0",
        Some("m/s"),
        "initial forward speed",
    ),
];

const COMMANDS: [(Command, &str, Option<&str>, &str); 3] = [
    (
        Command::TurnRate,
        "turn_rate_cmd",
        Some("rad/s"),
        "commanded turn rate, to the onboard autopilot (the controller's turn_rate_cmd)",
    ),
    (
        Command::Elevator,
        "elevator_cmd",
        None,
        "dive-plane command, normalised (the controller's elevator_cmd)",
    ),
    (
        Command::Thrust,
        "thrust_cmd",
        None,
        "thrust command u_t, normalised (the controller's thrust_cmd)",
    ),
];

const MEASURED: [(Measured, &str, Option<&str>, &str); 7] = [
    (Measured::X, "x", Some("m"), "measured position north"),
    (Measured::Y, "y", Some("m"), "measured position east"),
    (Measured::Course, "course", Some("rad"), "measured course"),
    (
        Measured::Speed,
        "speed",
        Some("m/s"),
        "measured horizontal speed",
    ),
    (
        Measured::TurnRate,
        "turn_rate",
        Some("rad/s"),
        "measured turn rate",
    ),
    (Measured::Depth, "depth", Some("m"), "measured depth"),
    (
        Measured::Valid,
        "valid",
        None,
        "tracked; false: tracking loss (the other measured values are stale)",
    ),
];

const TRUTH: [(Truth, &str, Option<&str>, &str); 15] = [
    (Truth::X, "true_x", Some("m"), "true position north"),
    (Truth::Y, "true_y", Some("m"), "true position east"),
    (
        Truth::Depth,
        "true_depth",
        Some("m"),
        "true depth, positive down",
    ),
    (
        Truth::Roll,
        "true_roll",
        Some("rad"),
        "true roll phi (3-2-1 Euler angles)",
    ),
    (
        Truth::Pitch,
        "true_pitch",
        Some("rad"),
        "true pitch theta, positive nose up",
    ),
    (Truth::Yaw, "true_yaw", Some("rad"), "true yaw psi"),
    (
        Truth::Course,
        "true_course",
        Some("rad"),
        "true course: direction of the horizontal velocity",
    ),
    (
        Truth::Speed,
        "true_speed",
        Some("m/s"),
        "true horizontal speed",
    ),
    (
        Truth::TurnRate,
        "true_turn_rate",
        Some("rad/s"),
        "true course rate over the last physics step",
    ),
    (
        Truth::U,
        "true_u",
        Some("m/s"),
        "true velocity along b1 (nose)",
    ),
    (
        Truth::V,
        "true_v",
        Some("m/s"),
        "true velocity along b2 (starboard)",
    ),
    (
        Truth::W,
        "true_w",
        Some("m/s"),
        "true velocity along b3 (belly)",
    ),
    (Truth::P, "true_p", Some("rad/s"), "true body rate about b1"),
    (Truth::Q, "true_q", Some("rad/s"), "true body rate about b2"),
    (Truth::R, "true_r", Some("rad/s"), "true body rate about b3"),
];

const ACTUATORS: [(Actuator, &str, &str); 3] = [
    (
        Actuator::Rudder,
        "rudder",
        "rudder position u_r after the autopilot, limits and servo",
    ),
    (
        Actuator::Elevator,
        "elevator",
        "dive-plane position u_e after limits and servo",
    ),
    (
        Actuator::Thrust,
        "thrust",
        "thrust u_t after the motor's lag",
    ),
];

/// Start value of boat k's (0-based) initial state: abreast 2 m apart at the controller's
/// default depth setpoint (2 m), heading north, at rest.
fn initial_start(k: usize, field: Initial) -> f64 {
    match field {
        Initial::Y0 => 2.0 * k as f64,
        Initial::Depth0 => 2.0,
        _ => 0.0,
    }
}

/// The table of an FMU for fleets of up to `max_vehicles` boats whose vehicle-file start
/// values are `vehicle`'s.
pub fn fleet_table(
    max_vehicles: usize,
    vehicle: &VehicleFile,
) -> Result<VariableTable<Slot>, FleetFmuError> {
    if !(1..=MAX_MAX_VEHICLES).contains(&max_vehicles) {
        return Err(FleetFmuError::MaxVehicles(max_vehicles));
    }
    use Causality as C;
    use Variability as V;
    let mut t = TableBuilder::new(MODEL_IDENTIFIER, 0);
    for p in FleetParam::ALL {
        t.add(
            p.name(),
            Slot::Fleet(p),
            p.ty(),
            C::Parameter,
            V::Fixed,
            Some(p.start(max_vehicles)),
            p.unit(),
            p.description(),
        );
    }
    for (i, n) in vehicle.numbers().iter().enumerate() {
        t.add(
            format!("vehicle.{}", n.path),
            Slot::Vehicle(i),
            VarType::Float64,
            C::Parameter,
            V::Fixed,
            Some(Value::Float64(n.value)),
            n.unit,
            format!(
                "vehicle file value {} (every boat; start: the packed vehicle file)",
                n.path
            ),
        );
    }
    t.add(
        "contacts_vehicle_vehicle",
        Slot::ContactsVehicleVehicle,
        VarType::Int32,
        C::Output,
        V::Discrete,
        None,
        None,
        "boat-boat contact episodes so far",
    );
    t.add(
        "contacts_vehicle_wall",
        Slot::ContactsVehicleWall,
        VarType::Int32,
        C::Output,
        V::Discrete,
        None,
        None,
        "boat-wall and boat-floor contact episodes so far (tank only)",
    );
    for k in 0..max_vehicles {
        let name = |field: &str| format!("veh[{}].{field}", k + 1);
        let boat = |text: &str| format!("boat {}: {text}", k + 1);
        for (f, field, unit, text) in INITIAL {
            t.add(
                name(field),
                Slot::Initial(k, f),
                VarType::Float64,
                C::Parameter,
                V::Fixed,
                Some(Value::Float64(initial_start(k, f))),
                unit,
                boat(text),
            );
        }
        for (f, field, unit, text) in COMMANDS {
            t.add(
                name(field),
                Slot::Command(k, f),
                VarType::Float64,
                C::Input,
                V::Continuous,
                Some(Value::Float64(0.0)),
                unit,
                boat(text),
            );
        }
        for (f, field, unit, text) in MEASURED {
            let ty = if f == Measured::Valid {
                VarType::Boolean
            } else {
                VarType::Float64
            };
            t.add(
                name(field),
                Slot::Measured(k, f),
                ty,
                C::Output,
                V::Discrete,
                None,
                unit,
                boat(text),
            );
        }
        for (f, field, unit, text) in TRUTH {
            t.add(
                name(field),
                Slot::Truth(k, f),
                VarType::Float64,
                C::Output,
                V::Discrete,
                None,
                unit,
                boat(text),
            );
        }
        for (f, field, text) in ACTUATORS {
            t.add(
                name(field),
                Slot::Actuator(k, f),
                VarType::Float64,
                C::Output,
                V::Discrete,
                None,
                None,
                boat(text),
            );
        }
    }
    t.build(Guid::Hash).map_err(FleetFmuError::Export)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_of_the_variable_list() {
        let table = fleet_table(3, &VehicleFile::albacore()).unwrap();
        for name in [
            "vehicles",
            "tank",
            "physics_hz",
            "autopilot_hz",
            "mocap_hz",
            "seed",
            "mocap_dropout_probability",
            "vehicle.table_4_1.mass",
            "vehicle.table_4_1.inertia[1]",
            "vehicle.hydrodynamics.drag_coefficients[3]",
            "vehicle.actuators.rudder.rate_limit",
            "veh[1].x0",
            "veh[3].course0",
            "veh[2].turn_rate_cmd",
            "veh[2].elevator_cmd",
            "veh[2].thrust_cmd",
            "veh[3].valid",
            "veh[3].true_r",
            "veh[1].rudder",
        ] {
            assert!(table.by_name(name).is_some(), "{name}");
        }
        assert!(table.by_name("veh[4].x").is_none());
        assert!(table
            .by_name("vehicle.actuators.thrust.rate_limit")
            .is_none());
        let mass = table.by_name("vehicle.table_4_1.mass").unwrap();
        assert_eq!(mass.start, Some(Value::Float64(7.79)));
        assert_eq!(mass.unit(), Some("kg"));
    }

    #[test]
    fn the_guid_follows_the_size_and_the_start_values() {
        let albacore = VehicleFile::albacore();
        let a = fleet_table(4, &albacore).unwrap();
        assert_eq!(a.guid(), fleet_table(4, &albacore).unwrap().guid());
        assert_ne!(a.guid(), fleet_table(5, &albacore).unwrap().guid());
        // A changed start value changes the GUID.
        let other = VehicleFile::parse(
            &crate::vehicle_file::ALBACORE_TOML.replace("mass = 7.79", "mass = 7.8"),
            "other.toml",
        )
        .unwrap();
        assert_ne!(a.guid(), fleet_table(4, &other).unwrap().guid());
    }
}
