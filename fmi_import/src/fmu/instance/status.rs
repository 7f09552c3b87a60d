//! Status queries, step cancelling and derivatives: the rarely used calls.

use fmi::*;

use super::{same_len, Instance};
use crate::fmu::FmuError;

impl Instance {
    /// `fmi2GetStatus`.
    pub fn get_status(&mut self, kind: fmi2StatusKind) -> Result<fmi2Status, FmuError> {
        let mut value = fmi2Status::OK;
        // SAFETY: value is writable.
        self.call("fmi2GetStatus", |f, c| unsafe {
            (f.get_status)(c, kind, &mut value)
        })?;
        Ok(value)
    }

    /// `fmi2GetRealStatus` (e.g. `fmi2LastSuccessfulTime`).
    pub fn get_real_status(&mut self, kind: fmi2StatusKind) -> Result<f64, FmuError> {
        let mut value = 0.0;
        // SAFETY: value is writable.
        self.call("fmi2GetRealStatus", |f, c| unsafe {
            (f.get_real_status)(c, kind, &mut value)
        })?;
        Ok(value)
    }

    /// `fmi2GetBooleanStatus` (e.g. `fmi2Terminated`).
    pub fn get_boolean_status(&mut self, kind: fmi2StatusKind) -> Result<bool, FmuError> {
        let mut value = fmi2False;
        // SAFETY: value is writable.
        self.call("fmi2GetBooleanStatus", |f, c| unsafe {
            (f.get_boolean_status)(c, kind, &mut value)
        })?;
        Ok(value != fmi2False)
    }

    /// `fmi2GetIntegerStatus`.
    pub fn get_integer_status(&mut self, kind: fmi2StatusKind) -> Result<i32, FmuError> {
        let mut value = 0;
        // SAFETY: value is writable.
        self.call("fmi2GetIntegerStatus", |f, c| unsafe {
            (f.get_integer_status)(c, kind, &mut value)
        })?;
        Ok(value)
    }

    /// `fmi2GetStringStatus`; the text is copied.
    pub fn get_string_status(&mut self, kind: fmi2StatusKind) -> Result<String, FmuError> {
        let mut value: fmi2String = std::ptr::null();
        // SAFETY: value is writable.
        self.call("fmi2GetStringStatus", |f, c| unsafe {
            (f.get_string_status)(c, kind, &mut value)
        })?;
        // SAFETY: the FMU returned a NUL-terminated string or NULL, valid until its next call.
        Ok(unsafe { crate::fmu::text(value) })
    }

    /// `fmi2CancelStep` (asynchronous steps only).
    pub fn cancel_step(&mut self) -> Result<(), FmuError> {
        // SAFETY: no arguments besides the component.
        self.call("fmi2CancelStep", |f, c| unsafe { (f.cancel_step)(c) })?;
        Ok(())
    }

    /// `fmi2SetRealInputDerivatives(vr, order, value)`.
    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<(), FmuError> {
        same_len(self.name(), vrs.len(), orders.len())?;
        same_len(self.name(), vrs.len(), values.len())?;
        // SAFETY: the three arrays have vrs.len() elements.
        self.call("fmi2SetRealInputDerivatives", |f, c| unsafe {
            (f.set_real_input_derivatives)(
                c,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                values.as_ptr(),
            )
        })?;
        Ok(())
    }

    /// `fmi2GetRealOutputDerivatives(vr, order, value)`.
    pub fn get_real_output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &mut [f64],
    ) -> Result<(), FmuError> {
        same_len(self.name(), vrs.len(), orders.len())?;
        same_len(self.name(), vrs.len(), values.len())?;
        // SAFETY: the three arrays have vrs.len() elements; values is writable.
        self.call("fmi2GetRealOutputDerivatives", |f, c| unsafe {
            (f.get_real_output_derivatives)(
                c,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                values.as_mut_ptr(),
            )
        })?;
        Ok(())
    }

    /// `fmi2GetDirectionalDerivative(unknowns, knowns, seed, sensitivity)`.
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<(), FmuError> {
        same_len(self.name(), knowns.len(), seed.len())?;
        same_len(self.name(), unknowns.len(), sensitivity.len())?;
        // SAFETY: each array has the length passed with it; sensitivity is writable.
        self.call("fmi2GetDirectionalDerivative", |f, c| unsafe {
            (f.get_directional_derivative)(
                c,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                sensitivity.as_mut_ptr(),
            )
        })?;
        Ok(())
    }
}
