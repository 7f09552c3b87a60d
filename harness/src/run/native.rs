//! The `native` controller backend: `controller_fmu::control::Controller` linked in, one per
//! vehicle. It flies exactly what the FMU flies: the same parameter conversion, the same
//! inputs, the same `step(t)`.

use controller_fmu::control::{Controller, Inputs, Outputs, ParamError, Params};

use super::backend::{ControllerBank, StepError};

/// A vehicle's parameters that the controller refuses.
#[derive(Debug, thiserror::Error)]
#[error("vehicle {vehicle}: controller parameter `{}`: {}", error.name, error.message)]
pub struct ParamRejected {
    /// The vehicle.
    pub vehicle: usize,
    /// The controller's refusal.
    pub error: ParamError,
}

/// One native controller per vehicle.
pub struct NativeBank {
    controllers: Vec<Controller>,
    capacity: usize,
}

impl NativeBank {
    /// Controllers with `params[k]` for vehicle k, each with `capacity` neighbour slots.
    pub fn new(params: Vec<Params>, capacity: usize) -> Result<Self, ParamRejected> {
        let controllers = params
            .into_iter()
            .enumerate()
            .map(|(vehicle, p)| {
                Controller::new(p, capacity).map_err(|error| ParamRejected { vehicle, error })
            })
            .collect::<Result<_, _>>()?;
        Ok(Self {
            controllers,
            capacity,
        })
    }
}

impl ControllerBank for NativeBank {
    fn backend(&self) -> &'static str {
        "native"
    }
    fn capacity(&self) -> usize {
        self.capacity
    }
    fn step(
        &mut self,
        t: f64,
        _h: f64,
        inputs: &[Inputs],
        outputs: &mut [Outputs],
    ) -> Result<(), StepError> {
        for ((c, i), out) in self.controllers.iter_mut().zip(inputs).zip(outputs) {
            c.step_into(t, i, out);
        }
        Ok(())
    }
}
