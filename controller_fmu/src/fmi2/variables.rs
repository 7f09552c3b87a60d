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
use sha2::{Digest, Sha256};

/// The model identifier: the library is `binaries/linux64/FormationController.so`.
pub const MODEL_IDENTIFIER: &str = "FormationController";
/// The group size when `resources/config.txt` does not say otherwise.
pub const DEFAULT_MAX_VEHICLES: usize = 16;
/// The largest group size `pack` accepts (9 value references per neighbour).
pub const MAX_MAX_VEHICLES: usize = 1000;

/// The FMI 2.0 scalar types this FMU uses (no String variables).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
}

impl VarType {
    /// The XML element name (`Real`, `Integer`, `Boolean`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Real => "Real",
            Self::Integer => "Integer",
            Self::Boolean => "Boolean",
        }
    }
}

/// A value of one of the [`VarType`]s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

impl Value {
    pub fn ty(self) -> VarType {
        match self {
            Self::Real(_) => VarType::Real,
            Self::Integer(_) => VarType::Integer,
            Self::Boolean(_) => VarType::Boolean,
        }
    }

    /// The start attribute as written in the XML: integers as integer literals, reals in
    /// Rust's shortest round-trip form, booleans as `true`/`false`.
    pub fn xml_literal(self) -> String {
        match self {
            Self::Real(x) => format!("{x:?}"),
            Self::Integer(i) => i.to_string(),
            Self::Boolean(b) => b.to_string(),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Causality {
    Parameter,
    Input,
    Output,
}

impl Causality {
    pub fn name(self) -> &'static str {
        match self {
            Self::Parameter => "parameter",
            Self::Input => "input",
            Self::Output => "output",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Variability {
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

impl Variability {
    pub fn name(self) -> &'static str {
        match self {
            Self::Fixed => "fixed",
            Self::Tunable => "tunable",
            Self::Discrete => "discrete",
            Self::Continuous => "continuous",
        }
    }
}

/// The vehicle's own inputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum OwnInput {
    X,
    Y,
    Course,
    Speed,
    TurnRate,
    Depth,
}

/// The inputs per neighbour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NeighbourInput {
    X,
    Y,
    Course,
    Valid,
}

/// The scalar outputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Output {
    TurnRateCmd,
    SteerCmd,
    ElevatorCmd,
    ThrustCmd,
    OrderEstimate,
    KEffective,
}

/// The outputs per neighbour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NeighbourOutput {
    RelCourse,
    EstX,
    EstY,
    EstS,
    EstV,
}

/// Where a variable's value lives. Neighbour indices are 0-based here (`nbr[j]` is index
/// j - 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Slot {
    Param(ParamSlot),
    Own(OwnInput),
    NeighbourIn(usize, NeighbourInput),
    Out(Output),
    NeighbourOut(usize, NeighbourOutput),
}

impl Slot {
    pub fn ty(self) -> VarType {
        match self {
            Self::Param(p) => p.ty(),
            Self::NeighbourIn(_, NeighbourInput::Valid) => VarType::Boolean,
            _ => VarType::Real,
        }
    }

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

    /// `initial`: parameters exact, outputs calculated, inputs none (fmpy requires that).
    pub fn initial(self) -> Option<&'static str> {
        match self.causality() {
            Causality::Parameter => Some("exact"),
            Causality::Input => None,
            Causality::Output => Some("calculated"),
        }
    }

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
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub slot: Slot,
    /// Parameters and inputs carry a start value; outputs (initial="calculated") none.
    pub start: Option<Value>,
    pub description: String,
}

impl Variable {
    pub fn ty(&self) -> VarType {
        self.slot.ty()
    }
    pub fn causality(&self) -> Causality {
        self.slot.causality()
    }
    pub fn variability(&self) -> Variability {
        self.slot.variability()
    }
    pub fn initial(&self) -> Option<&'static str> {
        self.slot.initial()
    }
    pub fn unit(&self) -> Option<&'static str> {
        self.slot.unit()
    }
}

/// Start value of an own input. Speed starts at 1 m/s, the unit-speed vehicle of chapter 2;
/// everything else at 0.
fn own_start(input: OwnInput) -> f64 {
    match input {
        OwnInput::Speed => 1.0,
        _ => 0.0,
    }
}

/// The variables of an FMU for groups of up to `max_vehicles` vehicles.
#[derive(Clone, Debug)]
pub struct VariableTable {
    max_vehicles: usize,
    variables: Vec<Variable>,
    guid: String,
}

impl VariableTable {
    /// The table for groups of up to `max_vehicles` (M = max_vehicles - 1 neighbours).
    /// Parameter start values are [`Params::default`].
    pub fn new(max_vehicles: usize) -> Result<Self, String> {
        if !(1..=MAX_MAX_VEHICLES).contains(&max_vehicles) {
            return Err(format!(
                "max_vehicles = {max_vehicles} is out of range 1..={MAX_MAX_VEHICLES}"
            ));
        }
        let defaults = Params::default();
        let mut slots: Vec<(Slot, Option<Value>)> = Vec::new();
        for p in ParamSlot::ALL {
            slots.push((Slot::Param(p), Some(p.get(&defaults))));
        }
        use OwnInput as O;
        for o in [O::X, O::Y, O::Course, O::Speed, O::TurnRate, O::Depth] {
            slots.push((Slot::Own(o), Some(Value::Real(own_start(o)))));
        }
        use Output as Out;
        for o in [
            Out::TurnRateCmd,
            Out::SteerCmd,
            Out::ElevatorCmd,
            Out::ThrustCmd,
            Out::OrderEstimate,
            Out::KEffective,
        ] {
            slots.push((Slot::Out(o), None));
        }
        for j in 0..max_vehicles - 1 {
            use NeighbourInput as N;
            for f in [N::X, N::Y, N::Course] {
                slots.push((Slot::NeighbourIn(j, f), Some(Value::Real(0.0))));
            }
            slots.push((Slot::NeighbourIn(j, N::Valid), Some(Value::Boolean(false))));
            use NeighbourOutput as NO;
            for f in [NO::RelCourse, NO::EstX, NO::EstY, NO::EstS, NO::EstV] {
                slots.push((Slot::NeighbourOut(j, f), None));
            }
        }
        let variables: Vec<Variable> = slots
            .into_iter()
            .enumerate()
            .map(|(index, (slot, start))| Variable {
                name: slot.name(),
                value_reference: index as u32,
                slot,
                start,
                description: slot.description(),
            })
            .collect();
        let guid = guid_of(&variables);
        Ok(Self {
            max_vehicles,
            variables,
            guid,
        })
    }

    pub fn max_vehicles(&self) -> usize {
        self.max_vehicles
    }

    /// M, the number of neighbour slots.
    pub fn neighbours(&self) -> usize {
        self.max_vehicles - 1
    }

    pub fn variables(&self) -> &[Variable] {
        &self.variables
    }

    /// The variable with value reference `vr`, if any.
    pub fn get(&self, vr: u32) -> Option<&Variable> {
        self.variables.get(vr as usize)
    }

    /// The variable called `name`, if any.
    pub fn by_name(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// `{8-4-4-4-12}` hex digits of the SHA-256 of the table's canonical text.
    pub fn guid(&self) -> &str {
        &self.guid
    }
}

/// The GUID: SHA-256 over one line per variable with everything the model description says
/// about it, so that any change of the table (a name, a reference, a start value, the group
/// size) changes the GUID.
fn guid_of(variables: &[Variable]) -> String {
    let mut hasher = Sha256::new();
    hasher.update(format!("{MODEL_IDENTIFIER} fmi 2.0 variable table v1\n"));
    for v in variables {
        hasher.update(format!(
            "{}|{}|{}|{}|{}|{:?}|{:?}|{:?}|{}\n",
            v.value_reference,
            v.name,
            v.ty().name(),
            v.causality().name(),
            v.variability().name(),
            v.initial(),
            v.start.map(Value::xml_literal),
            v.unit(),
            v.description,
        ));
    }
    let digest = hasher.finalize();
    let hex: String = digest[..16].iter().map(|b| format!("{b:02x}")).collect();
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}
