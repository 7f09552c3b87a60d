//! The current value of every variable of an instance, addressed by [`Slot`].
use super::variables::{
    NeighbourInput, NeighbourOutput, Output, OwnInput, Slot, Value, VariableTable,
};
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
    /// Every variable at its start value of `table`.
    pub fn start(table: &VariableTable) -> Self {
        let mut values = Self {
            params: Params::default(),
            inputs: Inputs {
                own: Default::default(),
                neighbours: vec![NeighbourInputs::default(); table.neighbours()],
            },
            outputs: None,
        };
        for v in table.variables() {
            if let Some(start) = v.start {
                // Start values come from the same table, so their types always match.
                let _ = values.set(v.slot, start);
            }
        }
        values
    }

    /// Outputs with `m` zero neighbour entries.
    pub fn zero_outputs(m: usize) -> Outputs {
        Outputs {
            neighbours: vec![NeighbourOutputs::default(); m],
            ..Default::default()
        }
    }

    pub fn get(&self, slot: Slot) -> Value {
        match slot {
            Slot::Param(p) => p.get(&self.params),
            Slot::Own(o) => {
                let own = &self.inputs.own;
                Value::Real(match o {
                    OwnInput::X => own.x,
                    OwnInput::Y => own.y,
                    OwnInput::Course => own.course,
                    OwnInput::Speed => own.speed,
                    OwnInput::TurnRate => own.turn_rate,
                    OwnInput::Depth => own.depth,
                })
            }
            Slot::NeighbourIn(j, f) => {
                let n = self.inputs.neighbours.get(j).copied().unwrap_or_default();
                match f {
                    NeighbourInput::X => Value::Real(n.x),
                    NeighbourInput::Y => Value::Real(n.y),
                    NeighbourInput::Course => Value::Real(n.course),
                    NeighbourInput::Valid => Value::Boolean(n.valid),
                }
            }
            Slot::Out(o) => Value::Real(match &self.outputs {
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
            Slot::NeighbourOut(j, f) => {
                let n = self
                    .outputs
                    .as_ref()
                    .and_then(|out| out.neighbours.get(j).copied())
                    .unwrap_or_default();
                Value::Real(match f {
                    NeighbourOutput::RelCourse => n.rel_course,
                    NeighbourOutput::EstX => n.est_x,
                    NeighbourOutput::EstY => n.est_y,
                    NeighbourOutput::EstS => n.est_s,
                    NeighbourOutput::EstV => n.est_v,
                })
            }
        }
    }

    /// Store `value` in `slot`. Refuses a value of the wrong type and integer codes that name
    /// nothing; permission (causality, variability, state) is the instance's business.
    /// Setting an output materialises the outputs (used when restoring a state).
    pub fn set(&mut self, slot: Slot, value: Value) -> Result<(), String> {
        if value.ty() != slot.ty() {
            return Err(format!(
                "{} is {}, not {}",
                slot.name(),
                slot.ty().name(),
                value.ty().name()
            ));
        }
        match (slot, value) {
            (Slot::Param(p), v) => p.set(&mut self.params, v)?,
            (Slot::Own(o), Value::Real(x)) => {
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
                let n = self
                    .inputs
                    .neighbours
                    .get_mut(j)
                    .ok_or_else(|| format!("{} has no slot", slot.name()))?;
                match (f, v) {
                    (NeighbourInput::X, Value::Real(x)) => n.x = x,
                    (NeighbourInput::Y, Value::Real(y)) => n.y = y,
                    (NeighbourInput::Course, Value::Real(c)) => n.course = c,
                    (NeighbourInput::Valid, Value::Boolean(b)) => n.valid = b,
                    _ => return Err(format!("{}: type mismatch", slot.name())),
                }
            }
            (Slot::Out(o), Value::Real(x)) => {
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
            (Slot::NeighbourOut(j, f), Value::Real(x)) => {
                let m = self.inputs.neighbours.len();
                let out = self.outputs.get_or_insert_with(|| Self::zero_outputs(m));
                let n = out
                    .neighbours
                    .get_mut(j)
                    .ok_or_else(|| format!("{} has no slot", slot.name()))?;
                *match f {
                    NeighbourOutput::RelCourse => &mut n.rel_course,
                    NeighbourOutput::EstX => &mut n.est_x,
                    NeighbourOutput::EstY => &mut n.est_y,
                    NeighbourOutput::EstS => &mut n.est_s,
                    NeighbourOutput::EstV => &mut n.est_v,
                } = x;
            }
            _ => return Err(format!("{}: type mismatch", slot.name())),
        }
        Ok(())
    }
}
