//! The current value of every variable of an instance, addressed by [`Slot`].
use super::params::ParamSlotError;
use super::variables::{own_start, NeighbourInput, NeighbourOutput, Output, OwnInput, Slot, Value};
use crate::control::{Inputs, NeighbourInputs, NeighbourOutputs, Outputs, Params};

/// Parameters, inputs and the outputs of the last step.
///
/// Before the first fmi2DoStep (`outputs` is `None`) every output reads 0 except
/// `thrust_cmd`, which reads the `thrust` parameter: the controller has computed nothing yet,
/// and the thrust command is constant.
#[derive(Clone, Debug, PartialEq)]
pub struct Values {
    pub params: Params,
    pub inputs: Inputs,
    pub outputs: Option<Outputs>,
}

impl Values {
    /// Every variable at its start value, for `m` neighbour slots.
    pub fn start(m: usize) -> Self {
        let own = crate::control::OwnInputs {
            speed: own_start(OwnInput::Speed),
            ..Default::default()
        };
        Self {
            params: Params::default(),
            inputs: Inputs {
                own,
                neighbours: vec![NeighbourInputs::default(); m],
            },
            outputs: None,
        }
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
            Slot::Own(o) => {
                let own = &self.inputs.own;
                Value::Float64(match o {
                    OwnInput::X => own.x,
                    OwnInput::Y => own.y,
                    OwnInput::Course => own.course,
                    OwnInput::Speed => own.speed,
                    OwnInput::TurnRate => own.turn_rate,
                    OwnInput::Depth => own.depth,
                })
            }
            Slot::NeighbourIn(j, f) => match (self.inputs.neighbours.get(j), f) {
                (Some(n), NeighbourInput::X) => Value::Float64(n.x),
                (Some(n), NeighbourInput::Y) => Value::Float64(n.y),
                (Some(n), NeighbourInput::Course) => Value::Float64(n.course),
                (Some(n), NeighbourInput::Valid) => Value::Boolean(n.valid),
                (None, NeighbourInput::Valid) => Value::Boolean(false),
                (None, _) => Value::Float64(0.0),
            },
            Slot::Out(o) => Value::Float64(match &self.outputs {
                None => match o {
                    Output::ThrustCmd => self.params.thrust,
                    _ => 0.0,
                },
                Some(out) => match o {
                    Output::TurnRateCmd => out.turn_rate_cmd,
                    Output::SteerCmd => out.steer_cmd,
                    Output::ElevatorCmd => out.elevator_cmd,
                    Output::ThrustCmd => out.thrust_cmd,
                    Output::OrderEstimate => out.order_estimate,
                    Output::KEffective => out.k_effective,
                },
            }),
            Slot::NeighbourOut(j, f) => Value::Float64(
                match self.outputs.as_ref().and_then(|out| out.neighbours.get(j)) {
                    None => 0.0,
                    Some(n) => match f {
                        NeighbourOutput::RelCourse => n.rel_course,
                        NeighbourOutput::EstX => n.est_x,
                        NeighbourOutput::EstY => n.est_y,
                        NeighbourOutput::EstS => n.est_s,
                        NeighbourOutput::EstV => n.est_v,
                    },
                },
            ),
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
        match (slot, value) {
            (Slot::Param(p), v) => p.set(&mut self.params, v).map_err(ValueError::Param)?,
            (Slot::Own(o), Value::Float64(x)) => {
                let own = &mut self.inputs.own;
                *match o {
                    OwnInput::X => &mut own.x,
                    OwnInput::Y => &mut own.y,
                    OwnInput::Course => &mut own.course,
                    OwnInput::Speed => &mut own.speed,
                    OwnInput::TurnRate => &mut own.turn_rate,
                    OwnInput::Depth => &mut own.depth,
                } = x;
            }
            (Slot::NeighbourIn(j, f), v) => {
                let Some(n) = self.inputs.neighbours.get_mut(j) else {
                    return Err(ValueError::NoSlot(slot.name()));
                };
                match (f, v) {
                    (NeighbourInput::X, Value::Float64(x)) => n.x = x,
                    (NeighbourInput::Y, Value::Float64(y)) => n.y = y,
                    (NeighbourInput::Course, Value::Float64(c)) => n.course = c,
                    (NeighbourInput::Valid, Value::Boolean(b)) => n.valid = b,
                    _ => return Err(ValueError::Mismatch(slot.name())),
                }
            }
            (Slot::Out(o), Value::Float64(x)) => {
                let m = self.inputs.neighbours.len();
                let out = self.outputs.get_or_insert_with(|| Self::zero_outputs(m));
                *match o {
                    Output::TurnRateCmd => &mut out.turn_rate_cmd,
                    Output::SteerCmd => &mut out.steer_cmd,
                    Output::ElevatorCmd => &mut out.elevator_cmd,
                    Output::ThrustCmd => &mut out.thrust_cmd,
                    Output::OrderEstimate => &mut out.order_estimate,
                    Output::KEffective => &mut out.k_effective,
                } = x;
            }
            (Slot::NeighbourOut(j, f), Value::Float64(x)) => {
                let m = self.inputs.neighbours.len();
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
