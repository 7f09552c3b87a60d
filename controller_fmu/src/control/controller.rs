//! SKELETON: the interface is fixed; the bodies are being written (issue 2).
use super::{Inputs, Outputs, Params};

/// A parameter value that the controller refuses, naming the parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamError {
    /// The parameter's FMU name (`K`, `omega0`, `depth_kp`, ...).
    pub name: &'static str,
    pub message: String,
}

/// A serialized state that cannot be restored.
#[derive(Clone, Debug, PartialEq)]
pub struct StateError(pub String);

/// One vehicle's controller: parameters, the per-neighbour observers, the depth integrator.
#[derive(Clone, Debug)]
pub struct Controller {
    params: Params,
    capacity: usize,
}

impl Controller {
    /// A controller for a vehicle with up to `capacity` neighbours.
    pub fn new(params: Params, capacity: usize) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self { params, capacity })
    }
    pub fn params(&self) -> &Params {
        &self.params
    }
    pub fn capacity(&self) -> usize {
        self.capacity
    }
    /// Change parameters between steps (tunable gains).
    pub fn set_params(&mut self, params: Params) -> Result<(), ParamError> {
        params.validate()?;
        self.params = params;
        Ok(())
    }
    /// Forget all observer and integrator state, as after construction.
    pub fn reset(&mut self) {
        todo!()
    }
    /// One sample: advance the observers to `t`, compute the commands at `t`.
    /// `inputs.neighbours.len()` must equal `capacity()`.
    pub fn step(&mut self, _t: f64, _inputs: &Inputs) -> Outputs {
        todo!()
    }
    /// Append the dynamic state (not the parameters) as bytes.
    pub fn serialize_state(&self, _out: &mut Vec<u8>) {
        todo!()
    }
    /// Restore the dynamic state written by [`Controller::serialize_state`] of a controller
    /// with the same capacity; returns the number of bytes read.
    pub fn restore_state(&mut self, _bytes: &[u8]) -> Result<usize, StateError> {
        todo!()
    }
}

impl Params {
    /// Refuse values out of range, naming the parameter.
    pub fn validate(&self) -> Result<(), ParamError> {
        Ok(())
    }
}

impl Default for Params {
    fn default() -> Self {
        todo!()
    }
}
