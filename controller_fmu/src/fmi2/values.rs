//! The current value of every variable of an instance, addressed by [`Slot`].
use super::params::ParamSlotError;
use super::variables::{own_start, NeighbourInput, NeighbourOutput, Output, OwnInput, Slot, Value};
use crate::control::{Inputs, NeighbourInputs, NeighbourOutputs, Outputs, Params};

/// Parameters, inputs and the outputs of the last step.
///
/// Before the first fmi2DoStep (`outputs` is `None`) every output reads 0 except
/// `thrust_cmd`, which reads the `thrust` parameter: the controller has computed nothing yet,
/// and the thrust command is constant.
///
/// The Float64 inputs and outputs live in `cells`, plain `f64`s that
/// the export frame reads and writes itself ([`fmi_export::Model::real_cell`]): the own
/// inputs, then `x`, `y`, `course` of every neighbour slot, then the scalar outputs, then the
/// five outputs of every slot (see [`Values::cell`]). `inputs` holds the valid flags, and the
/// other inputs as the controller last took them ([`Values::sync_inputs`]); `outputs` the
/// last step's outputs, which [`Values::publish_outputs`] copies into the cells.
#[derive(Clone, Debug, PartialEq)]
pub struct Values {
    pub params: Params,
    pub inputs: Inputs,
    pub outputs: Option<Outputs>,
    cells: Vec<f64>,
    /// No neighbour slot from this one on has an output cell other than zero.
    published: usize,
    /// No neighbour slot from this one on has been set valid since the values were made: a
    /// step visits only the slots below it (a group of 5 on a 1000-vehicle FMU steps as fast
    /// as on a 5-vehicle one).
    valid_bound: usize,
}

/// The own inputs' cells.
const OWN_CELLS: usize = 6;
/// Cells per neighbour slot of the inputs (`x`, `y`, `course`) and of the outputs.
const NEIGHBOUR_IN_CELLS: usize = 3;
const NEIGHBOUR_OUT_CELLS: usize = 5;
/// The scalar outputs' cells.
const OUT_CELLS: usize = 6;

fn own_index(o: OwnInput) -> usize {
    match o {
        OwnInput::X => 0,
        OwnInput::Y => 1,
        OwnInput::Course => 2,
        OwnInput::Speed => 3,
        OwnInput::TurnRate => 4,
        OwnInput::Depth => 5,
    }
}

fn neighbour_out_index(f: NeighbourOutput) -> usize {
    match f {
        NeighbourOutput::RelCourse => 0,
        NeighbourOutput::EstX => 1,
        NeighbourOutput::EstY => 2,
        NeighbourOutput::EstS => 3,
        NeighbourOutput::EstV => 4,
    }
}

fn output_index(o: Output) -> usize {
    match o {
        Output::TurnRateCmd => 0,
        Output::SteerCmd => 1,
        Output::ElevatorCmd => 2,
        Output::ThrustCmd => 3,
        Output::OrderEstimate => 4,
        Output::KEffective => 5,
    }
}

/// The scalar outputs of `out` with their variables, in table order.
pub fn scalar_outputs(out: &Outputs) -> [(Output, f64); OUT_CELLS] {
    [
        (Output::TurnRateCmd, out.turn_rate_cmd),
        (Output::SteerCmd, out.steer_cmd),
        (Output::ElevatorCmd, out.elevator_cmd),
        (Output::ThrustCmd, out.thrust_cmd),
        (Output::OrderEstimate, out.order_estimate),
        (Output::KEffective, out.k_effective),
    ]
}

/// One neighbour slot's outputs with their variables, in table order.
pub fn neighbour_outputs(n: &NeighbourOutputs) -> [(NeighbourOutput, f64); NEIGHBOUR_OUT_CELLS] {
    [
        (NeighbourOutput::RelCourse, n.rel_course),
        (NeighbourOutput::EstX, n.est_x),
        (NeighbourOutput::EstY, n.est_y),
        (NeighbourOutput::EstS, n.est_s),
        (NeighbourOutput::EstV, n.est_v),
    ]
}

impl Values {
    /// Every variable at its start value, for `m` neighbour slots.
    pub fn start(m: usize) -> Self {
        let own = crate::control::OwnInputs {
            speed: own_start(OwnInput::Speed),
            ..Default::default()
        };
        let mut cells =
            vec![0.0; OWN_CELLS + NEIGHBOUR_IN_CELLS * m + OUT_CELLS + NEIGHBOUR_OUT_CELLS * m];
        cells[own_index(OwnInput::Speed)] = own.speed;
        let mut values = Self {
            params: Params::default(),
            inputs: Inputs {
                own,
                neighbours: vec![NeighbourInputs::default(); m],
            },
            outputs: None,
            cells,
            published: 0,
            valid_bound: 0,
        };
        values.thrust_before_first_step();
        values
    }

    /// Before the first step `thrust_cmd` reads the `thrust` parameter: its cell follows it.
    fn thrust_before_first_step(&mut self) {
        if self.outputs.is_none() {
            if let Some(i) = self.cell(Slot::Out(Output::ThrustCmd)) {
                self.cells[i] = self.params.thrust;
            }
        }
    }

    /// No neighbour slot from this one on has been set valid since the values were made.
    pub fn valid_bound(&self) -> usize {
        self.valid_bound
    }

    /// The number of neighbour slots.
    fn slots(&self) -> usize {
        self.inputs.neighbours.len()
    }

    /// The index of `slot`'s value in the cells, if it has one: every Float64 input and
    /// output (`thrust_cmd`'s cell holds the `thrust` parameter until the first step).
    pub fn cell(&self, slot: Slot) -> Option<usize> {
        let m = self.slots();
        let outputs = OWN_CELLS + NEIGHBOUR_IN_CELLS * m;
        match slot {
            Slot::Param(_) | Slot::NeighbourIn(_, NeighbourInput::Valid) => None,
            Slot::Own(o) => Some(own_index(o)),
            Slot::NeighbourIn(j, f) => (j < m).then(|| {
                OWN_CELLS
                    + NEIGHBOUR_IN_CELLS * j
                    + match f {
                        NeighbourInput::X => 0,
                        NeighbourInput::Y => 1,
                        _ => 2,
                    }
            }),
            Slot::Out(o) => Some(outputs + output_index(o)),
            Slot::NeighbourOut(j, f) => (j < m)
                .then(|| outputs + OUT_CELLS + NEIGHBOUR_OUT_CELLS * j + neighbour_out_index(f)),
        }
    }

    /// The cells (see [`Values::cell`]).
    pub fn cells(&self) -> &[f64] {
        &self.cells
    }

    /// The cells, to write.
    pub fn cells_mut(&mut self) -> &mut [f64] {
        &mut self.cells
    }

    /// Bring `inputs` up to the cells: the own inputs, and `x`, `y`, `course` of the
    /// neighbour slots below `bound` (the slots from it on have never been valid, so the
    /// controller reads nothing of them but their flags).
    pub fn sync_inputs(&mut self, bound: usize) {
        let c = &self.cells;
        let own = &mut self.inputs.own;
        own.x = c[0];
        own.y = c[1];
        own.course = c[2];
        own.speed = c[3];
        own.turn_rate = c[4];
        own.depth = c[5];
        let m = self.inputs.neighbours.len();
        let cells =
            c[OWN_CELLS..OWN_CELLS + NEIGHBOUR_IN_CELLS * m].chunks_exact(NEIGHBOUR_IN_CELLS);
        for (n, xyc) in self.inputs.neighbours.iter_mut().zip(cells).take(bound) {
            n.x = xyc[0];
            n.y = xyc[1];
            n.course = xyc[2];
        }
    }

    /// Copy the outputs of the last step into their cells: the scalars, and the neighbour
    /// slots below `in_use` (the others are zero; those that were not are cleared).
    pub fn publish_outputs(&mut self, in_use: usize) {
        let m = self.slots();
        let base = OWN_CELLS + NEIGHBOUR_IN_CELLS * m;
        let Some(out) = &self.outputs else {
            return;
        };
        let cells = &mut self.cells[base..];
        for (o, x) in scalar_outputs(out) {
            cells[output_index(o)] = x;
        }
        let slots = cells[OUT_CELLS..].chunks_exact_mut(NEIGHBOUR_OUT_CELLS);
        let upto = in_use.max(self.published).min(m);
        for (j, (cell, n)) in slots.zip(&out.neighbours).enumerate().take(upto) {
            if j < in_use {
                for (f, x) in neighbour_outputs(n) {
                    cell[neighbour_out_index(f)] = x;
                }
            } else {
                cell.fill(0.0);
            }
        }
        self.published = in_use.min(m);
    }

    /// Outputs with `m` zero neighbour entries.
    pub fn zero_outputs(m: usize) -> Outputs {
        Outputs {
            neighbours: vec![NeighbourOutputs::default(); m],
            ..Default::default()
        }
    }

    #[inline(always)]
    pub fn get(&self, slot: Slot) -> Value {
        match slot {
            Slot::Param(p) => p.get(&self.params),
            Slot::NeighbourIn(j, NeighbourInput::Valid) => {
                Value::Boolean(self.inputs.neighbours.get(j).is_some_and(|n| n.valid))
            }
            _ => Value::Float64(self.cell(slot).map_or(0.0, |i| self.cells[i])),
        }
    }

    /// Store `value` in `slot`. Refuses a value of the wrong type and integer codes that name
    /// nothing; permission (causality, variability, state) is the instance's business.
    /// Setting an output materialises the outputs (used when restoring a state).
    pub fn set(&mut self, slot: Slot, value: Value) -> Result<(), ValueError> {
        if value.ty() != slot.ty() {
            return Err(ValueError::WrongType {
                name: slot.name(),
                slot: slot.ty().fmi2_name(),
                value: value.ty().fmi2_name(),
            });
        }
        self.store(slot, value)
    }

    /// Store `value`, whose type is the slot's (the frame and [`Values::set`] check it): the
    /// fast path of a set call, which formats nothing unless it refuses.
    #[inline(always)]
    pub fn store(&mut self, slot: Slot, value: Value) -> Result<(), ValueError> {
        let m = self.slots();
        match (slot, value) {
            (Slot::Param(p), v) => {
                p.set(&mut self.params, v).map_err(ValueError::Param)?;
                self.thrust_before_first_step();
            }
            (Slot::NeighbourIn(j, NeighbourInput::Valid), Value::Boolean(b)) => {
                let Some(n) = self.inputs.neighbours.get_mut(j) else {
                    return Err(ValueError::NoSlot(slot.name()));
                };
                n.valid = b;
                if b {
                    self.valid_bound = self.valid_bound.max(j + 1);
                }
            }
            (Slot::Own(_) | Slot::NeighbourIn(..), Value::Float64(x)) => {
                let Some(i) = self.cell(slot) else {
                    return Err(ValueError::NoSlot(slot.name()));
                };
                self.cells[i] = x;
            }
            (Slot::Out(o), Value::Float64(x)) => {
                let out = self.outputs.get_or_insert_with(|| Self::zero_outputs(m));
                *match o {
                    Output::TurnRateCmd => &mut out.turn_rate_cmd,
                    Output::SteerCmd => &mut out.steer_cmd,
                    Output::ElevatorCmd => &mut out.elevator_cmd,
                    Output::ThrustCmd => &mut out.thrust_cmd,
                    Output::OrderEstimate => &mut out.order_estimate,
                    Output::KEffective => &mut out.k_effective,
                } = x;
                if let Some(i) = self.cell(slot) {
                    self.cells[i] = x;
                }
            }
            (Slot::NeighbourOut(j, f), Value::Float64(x)) => {
                let out = self.outputs.get_or_insert_with(|| Self::zero_outputs(m));
                let Some(n) = out.neighbours.get_mut(j) else {
                    return Err(ValueError::NoSlot(slot.name()));
                };
                *match f {
                    NeighbourOutput::RelCourse => &mut n.rel_course,
                    NeighbourOutput::EstX => &mut n.est_x,
                    NeighbourOutput::EstY => &mut n.est_y,
                    NeighbourOutput::EstS => &mut n.est_s,
                    NeighbourOutput::EstV => &mut n.est_v,
                } = x;
                if let Some(i) = self.cell(slot) {
                    self.cells[i] = x;
                    self.published = self.published.max(j + 1);
                }
            }
            _ => return Err(ValueError::Mismatch(slot.name())),
        }
        Ok(())
    }
}

/// Why [`Values::set`] refused a value.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ValueError {
    /// The value is not of the slot's type.
    #[error("{name} is {slot}, not {value}")]
    WrongType {
        /// The variable's name.
        name: String,
        /// Its type (FMI 2.0 name).
        slot: &'static str,
        /// The value's type.
        value: &'static str,
    },
    /// A neighbour index beyond the instance's slots.
    #[error("{0} has no slot")]
    NoSlot(String),
    /// The slot's field and the value's type do not go together.
    #[error("{0}: type mismatch")]
    Mismatch(String),
    /// A parameter's integer code that names nothing, or a value of another type.
    #[error(transparent)]
    Param(#[from] ParamSlotError),
}
