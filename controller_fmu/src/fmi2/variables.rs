//! The variable table: the one source of truth for names, value references, types,
//! causality, variability, start values, units and descriptions (the Reference FMUs'
//! `config.h`). `modelDescription.xml` is generated from it, the instance resolves value
//! references through it, and the GUID is a hash of it.
//!
//! Layout of the value references: the vehicle's own variables first (the 20 parameters,
//! the 6 own inputs, the 6 scalar outputs: VR 0 to 31 whatever the group size), then one
//! block of 9 per neighbour j = 1..M (`nbr[j].x`, `.y`, `.course`, `.valid`, `.rel_course`,
//! `.est_x`, `.est_y`, `.est_s`, `.est_v`). The value reference of a variable is its index
//! in the table, so the references are dense and unique by construction.
use super::params::ParamSlot;
use crate::control::Params;
pub use fmi_export::{Causality, Value, VarType, Variability};
use fmi_export::{Guid, TableBuilder};

/// The model identifier: the library is `binaries/linux64/FormationController.so`.
pub const MODEL_IDENTIFIER: &str = "FormationController";
/// The group size when `resources/config.txt` does not say otherwise.
pub const DEFAULT_MAX_VEHICLES: usize = 16;
/// The largest group size `pack` accepts (9 value references per neighbour).
pub const MAX_MAX_VEHICLES: usize = 1000;

/// The vehicle's own inputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum OwnInput {
    /// Position north, m (`x`).
    X,
    /// Position east, m (`y`).
    Y,
    /// Course, rad (`course`).
    Course,
    /// Horizontal speed s_k, m/s (`speed`).
    Speed,
    /// Turn rate omega_k, rad/s (`turn_rate`).
    TurnRate,
    /// Depth, m, positive down (`depth`).
    Depth,
}

impl OwnInput {
    /// In the order of the table.
    pub const ALL: [OwnInput; 6] = [
        Self::X,
        Self::Y,
        Self::Course,
        Self::Speed,
        Self::TurnRate,
        Self::Depth,
    ];
}

/// The inputs per neighbour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NeighbourInput {
    /// The neighbour's position north, m (`nbr[j].x`).
    X,
    /// The neighbour's position east, m (`nbr[j].y`).
    Y,
    /// The neighbour's course, rad, read only without the observer (`nbr[j].course`).
    Course,
    /// Whether the neighbour is tracked now (`nbr[j].valid`).
    Valid,
}

impl NeighbourInput {
    /// In the order of the table.
    pub const ALL: [NeighbourInput; 4] = [Self::X, Self::Y, Self::Course, Self::Valid];
}

/// The scalar outputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Output {
    /// The desired turn rate nu_k, rad/s (`turn_rate_cmd`).
    TurnRateCmd,
    /// The second-order steering command u_k of (2.6), rad/s^2 (`steer_cmd`).
    SteerCmd,
    /// The dive-plane command (`elevator_cmd`).
    ElevatorCmd,
    /// The thrust command u_t (`thrust_cmd`).
    ThrustCmd,
    /// The order parameter |p_theta| from the relative courses in use (`order_estimate`).
    OrderEstimate,
    /// The formation gain K in use (`K_effective`).
    KEffective,
}

impl Output {
    /// In the order of the table.
    pub const ALL: [Output; 6] = [
        Self::TurnRateCmd,
        Self::SteerCmd,
        Self::ElevatorCmd,
        Self::ThrustCmd,
        Self::OrderEstimate,
        Self::KEffective,
    ];
}

/// The outputs per neighbour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NeighbourOutput {
    /// The relative course to the neighbour in use, rad (`nbr[j].rel_course`).
    RelCourse,
    /// The observer's state x of the neighbour, in the vehicle's body frame B_k, m
    /// (`nbr[j].est_x`).
    EstX,
    /// The observer's state y of the neighbour, in B_k, m (`nbr[j].est_y`).
    EstY,
    /// The observer's state s of the neighbour, in B_k, m/s (`nbr[j].est_s`).
    EstS,
    /// The observer's state v of the neighbour, in B_k, m/s (`nbr[j].est_v`).
    EstV,
}

impl NeighbourOutput {
    /// In the order of the table.
    pub const ALL: [NeighbourOutput; 5] = [
        Self::RelCourse,
        Self::EstX,
        Self::EstY,
        Self::EstS,
        Self::EstV,
    ];
}

/// Where a variable's value lives. Neighbour indices are 0-based here (`nbr[j]` is index
/// j - 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Slot {
    /// A parameter.
    Param(ParamSlot),
    /// One of the vehicle's own inputs.
    Own(OwnInput),
    /// An input of neighbour slot `.0` (0-based).
    NeighbourIn(usize, NeighbourInput),
    /// A scalar output.
    Out(Output),
    /// An output of neighbour slot `.0` (0-based).
    NeighbourOut(usize, NeighbourOutput),
}

impl Slot {
    /// The FMI type of the variable.
    pub fn ty(self) -> VarType {
        match self {
            Self::Param(p) => p.ty(),
            Self::NeighbourIn(_, NeighbourInput::Valid) => VarType::Boolean,
            _ => VarType::Float64,
        }
    }

    /// Parameter, input or output.
    pub fn causality(self) -> Causality {
        match self {
            Self::Param(_) => Causality::Parameter,
            Self::Own(_) | Self::NeighbourIn(..) => Causality::Input,
            Self::Out(_) | Self::NeighbourOut(..) => Causality::Output,
        }
    }

    /// Parameters fixed or tunable; Real inputs continuous (fmpy interpolates them), the
    /// Boolean `valid` discrete; outputs discrete: they change only at fmi2DoStep.
    pub fn variability(self) -> Variability {
        match self {
            Self::Param(p) if p.tunable() => Variability::Tunable,
            Self::Param(_) => Variability::Fixed,
            Self::NeighbourIn(_, NeighbourInput::Valid) => Variability::Discrete,
            Self::Own(_) | Self::NeighbourIn(..) => Variability::Continuous,
            Self::Out(_) | Self::NeighbourOut(..) => Variability::Discrete,
        }
    }

    /// The unit the model description declares, if any.
    pub fn unit(self) -> Option<&'static str> {
        match self {
            Self::Param(p) => p.unit(),
            Self::Own(OwnInput::X | OwnInput::Y | OwnInput::Depth) => Some("m"),
            Self::Own(OwnInput::Course) => Some("rad"),
            Self::Own(OwnInput::Speed) => Some("m/s"),
            Self::Own(OwnInput::TurnRate) => Some("rad/s"),
            Self::NeighbourIn(_, NeighbourInput::X | NeighbourInput::Y) => Some("m"),
            Self::NeighbourIn(_, NeighbourInput::Course) => Some("rad"),
            Self::NeighbourIn(_, NeighbourInput::Valid) => None,
            Self::Out(Output::TurnRateCmd) => Some("rad/s"),
            Self::Out(Output::SteerCmd) => Some("rad/s2"),
            Self::Out(_) => None,
            Self::NeighbourOut(_, NeighbourOutput::RelCourse) => Some("rad"),
            Self::NeighbourOut(_, NeighbourOutput::EstX | NeighbourOutput::EstY) => Some("m"),
            Self::NeighbourOut(_, NeighbourOutput::EstS | NeighbourOutput::EstV) => Some("m/s"),
        }
    }

    /// The structured FMU name: `K`, `x`, `nbr[3].est_v`, ...
    pub fn name(self) -> String {
        let nbr = |j: usize, field: &str| format!("nbr[{}].{field}", j + 1);
        match self {
            Self::Param(p) => p.name().to_string(),
            Self::Own(o) => match o {
                OwnInput::X => "x",
                OwnInput::Y => "y",
                OwnInput::Course => "course",
                OwnInput::Speed => "speed",
                OwnInput::TurnRate => "turn_rate",
                OwnInput::Depth => "depth",
            }
            .to_string(),
            Self::NeighbourIn(j, f) => nbr(
                j,
                match f {
                    NeighbourInput::X => "x",
                    NeighbourInput::Y => "y",
                    NeighbourInput::Course => "course",
                    NeighbourInput::Valid => "valid",
                },
            ),
            Self::Out(o) => match o {
                Output::TurnRateCmd => "turn_rate_cmd",
                Output::SteerCmd => "steer_cmd",
                Output::ElevatorCmd => "elevator_cmd",
                Output::ThrustCmd => "thrust_cmd",
                Output::OrderEstimate => "order_estimate",
                Output::KEffective => "K_effective",
            }
            .to_string(),
            Self::NeighbourOut(j, f) => nbr(
                j,
                match f {
                    NeighbourOutput::RelCourse => "rel_course",
                    NeighbourOutput::EstX => "est_x",
                    NeighbourOutput::EstY => "est_y",
                    NeighbourOutput::EstS => "est_s",
                    NeighbourOutput::EstV => "est_v",
                },
            ),
        }
    }

    /// The description the model description gives.
    pub fn description(self) -> String {
        match self {
            Self::Param(p) => p.description().to_string(),
            Self::Own(o) => match o {
                OwnInput::X => "own position x (north)",
                OwnInput::Y => "own position y (east)",
                OwnInput::Course => "own course: direction of the horizontal velocity",
                OwnInput::Speed => "own horizontal speed s_k",
                OwnInput::TurnRate => "own turn rate omega_k",
                OwnInput::Depth => "own depth, positive down",
            }
            .to_string(),
            Self::NeighbourIn(j, f) => match f {
                NeighbourInput::X => format!("neighbour {} position x", j + 1),
                NeighbourInput::Y => format!("neighbour {} position y", j + 1),
                NeighbourInput::Course => {
                    format!(
                        "neighbour {} course (used only without the observer)",
                        j + 1
                    )
                }
                NeighbourInput::Valid => format!(
                    "neighbour {} tracked; false: tracking loss or absent vehicle",
                    j + 1
                ),
            },
            Self::Out(o) => match o {
                Output::TurnRateCmd => "desired turn rate nu_k, limited to +-turn_rate_limit",
                Output::SteerCmd => "second-order steering command u_k = Kp (nu_k - omega_k) (2.6)",
                Output::ElevatorCmd => "dive-plane command, positive (nose up) when too deep",
                Output::ThrustCmd => "thrust command u_t",
                Output::OrderEstimate => "|p_theta| from the relative courses in use",
                Output::KEffective => "the formation gain K in use (scheduled or fixed)",
            }
            .to_string(),
            Self::NeighbourOut(j, f) => match f {
                NeighbourOutput::RelCourse => format!(
                    "relative course of neighbour {} in use, wrapped to (-pi, pi]",
                    j + 1
                ),
                NeighbourOutput::EstX => format!("observer state x of neighbour {} in B_k", j + 1),
                NeighbourOutput::EstY => format!("observer state y of neighbour {} in B_k", j + 1),
                NeighbourOutput::EstS => format!("observer state s of neighbour {} in B_k", j + 1),
                NeighbourOutput::EstV => format!("observer state v of neighbour {} in B_k", j + 1),
            },
        }
    }
}

/// One row of the table.
pub type Variable = fmi_export::Variable<Slot>;

/// Start value of an own input. Speed starts at 1 m/s, the unit-speed vehicle of chapter 2;
/// everything else at 0.
pub(super) fn own_start(input: OwnInput) -> f64 {
    match input {
        OwnInput::Speed => 1.0,
        _ => 0.0,
    }
}

/// Every slot of an FMU with `m` neighbour slots, in the order of the table (the order of
/// the value references).
pub fn slots(m: usize) -> impl Iterator<Item = Slot> {
    ParamSlot::ALL
        .into_iter()
        .map(Slot::Param)
        .chain(OwnInput::ALL.into_iter().map(Slot::Own))
        .chain(Output::ALL.into_iter().map(Slot::Out))
        .chain((0..m).flat_map(|j| {
            NeighbourInput::ALL
                .into_iter()
                .map(move |f| Slot::NeighbourIn(j, f))
                .chain(
                    NeighbourOutput::ALL
                        .into_iter()
                        .map(move |f| Slot::NeighbourOut(j, f)),
                )
        }))
}

/// Why [`VariableTable::new`] made no table.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// A group size the FMU cannot be made for.
    #[error("max_vehicles = {0} is out of range 1..={MAX_MAX_VEHICLES}")]
    GroupSize(usize),
    /// The frame refused the table.
    #[error(transparent)]
    Frame(#[from] fmi_export::Error),
}

/// The message, for the pack tools, which keep messages as text.
impl From<TableError> for String {
    fn from(e: TableError) -> String {
        e.to_string()
    }
}

/// The variables of an FMU for groups of up to `max_vehicles` vehicles.
#[derive(Clone, Debug)]
pub struct VariableTable {
    max_vehicles: usize,
    table: fmi_export::VariableTable<Slot>,
}

impl VariableTable {
    /// The table for groups of up to `max_vehicles` (M = max_vehicles - 1 neighbours).
    /// Parameter start values are [`Params::default`].
    pub fn new(max_vehicles: usize) -> Result<Self, TableError> {
        if !(1..=MAX_MAX_VEHICLES).contains(&max_vehicles) {
            return Err(TableError::GroupSize(max_vehicles));
        }
        let defaults = Params::default();
        let mut builder = TableBuilder::new(MODEL_IDENTIFIER, 0);
        for slot in slots(max_vehicles - 1) {
            let start = match slot {
                Slot::Param(p) => Some(p.get(&defaults)),
                Slot::Own(o) => Some(Value::Float64(own_start(o))),
                Slot::NeighbourIn(_, NeighbourInput::Valid) => Some(Value::Boolean(false)),
                Slot::NeighbourIn(..) => Some(Value::Float64(0.0)),
                Slot::Out(_) | Slot::NeighbourOut(..) => None,
            };
            builder.add(
                slot.name(),
                slot,
                slot.ty(),
                slot.causality(),
                slot.variability(),
                start,
                slot.unit(),
                slot.description(),
            );
        }
        Ok(Self {
            max_vehicles,
            table: builder.build(Guid::Hash)?,
        })
    }

    /// The largest group the table serves, the vehicle itself included.
    pub fn max_vehicles(&self) -> usize {
        self.max_vehicles
    }

    /// M, the number of neighbour slots.
    pub fn neighbours(&self) -> usize {
        self.max_vehicles - 1
    }

    /// The frame's table (what the export layer resolves value references through).
    pub fn table(&self) -> &fmi_export::VariableTable<Slot> {
        &self.table
    }

    /// Every variable, in value-reference order.
    pub fn variables(&self) -> &[Variable] {
        self.table.variables()
    }

    /// The variable with value reference `vr`, if any.
    pub fn get(&self, vr: u32) -> Option<&Variable> {
        self.table.get(vr)
    }

    /// The variable called `name`, if any.
    pub fn by_name(&self, name: &str) -> Option<&Variable> {
        self.table.by_name(name)
    }

    /// `{8-4-4-4-12}` hex digits of the SHA-256 of the table's canonical text.
    pub fn guid(&self) -> &str {
        self.table.guid()
    }
}
