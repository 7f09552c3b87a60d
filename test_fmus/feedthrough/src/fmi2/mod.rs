//! The Feedthrough model on the export frame: the frame's [`Model`] around
//! [`crate::model::Feedthrough`] and the injected [`Faults`], and the 34 exported symbols.
//!
//! Outputs follow the inputs in initialization mode and at fmi2DoStep (from the inputs set
//! before it, the left end of the step). A fault from `resources/faults.txt` fails the
//! instantiation, fails a step (fmi2Error: the error state), discards it for good
//! (fmi2Discard with fmi2Terminated true: stepFailed), aborts the process or segfaults.
use std::ffi::CStr;
use std::path::Path;

use fmi_export::{Failure, Log, Model, Status, Value, VarType, VariableTable};

use crate::description::{variable_table, GUID};
use crate::error::Error;
use crate::faults::{step_contains, Faults};
use crate::model::Feedthrough;

/// One instance's model: the values and the faults of its FMU.
pub struct FeedthroughModel {
    pub values: Feedthrough,
    faults: Faults,
}

impl Model for FeedthroughModel {
    /// The value reference.
    type Slot = u32;
    type Config = Faults;
    type Error = Error;

    const IDENTIFIER: &'static str = crate::description::MODEL_IDENTIFIER;
    const STATE_MAGIC: [u8; 8] = *b"FTFMUST1";

    fn configure(resources: Option<&Path>) -> Result<Faults, Error> {
        let faults = match resources {
            None => Faults::default(),
            Some(dir) => Faults::load(dir)?,
        };
        if faults.fail_instantiate {
            return Err(Error::InstantiateOnPurpose);
        }
        Ok(faults)
    }

    fn describe(faults: &Faults) -> String {
        if *faults == Faults::default() {
            "without faults".into()
        } else {
            format!("with the faults {faults:?}")
        }
    }

    fn table(_faults: &Faults) -> Result<VariableTable<u32>, Error> {
        variable_table(GUID)
    }

    fn new(faults: &Faults, _table: &VariableTable<u32>) -> Self {
        Self {
            values: Feedthrough::default(),
            faults: *faults,
        }
    }

    fn get(&self, vr: u32) -> Value {
        let m = &self.values;
        // The frame resolved `vr` to a variable of the table, whose type decides the getter.
        match (m.get_real(vr), m.get_integer(vr), m.get_boolean(vr)) {
            (Ok(x), _, _) => Value::Float64(x),
            (_, Ok(i), _) => Value::Int32(i),
            (_, _, Ok(b)) => Value::Boolean(b),
            _ => Value::Float64(f64::NAN),
        }
    }

    fn set(&mut self, vr: u32, value: Value) {
        // Outputs and fixed parameters after initialization are refused by the frame.
        let _ = match value.ty() {
            VarType::Float64 => self.values.set_real(vr, value.as_f64()),
            VarType::Int32 => self.values.set_integer(vr, value.as_i32()),
            VarType::Boolean => self.values.set_boolean(vr, value.as_bool()),
            VarType::String => Ok(()),
        };
    }

    /// `String_output`, the only String variable (an output: never set).
    fn get_string(&self, vr: u32) -> &CStr {
        self.values.get_string(vr).unwrap_or(c"")
    }

    fn values_set(&mut self, initializing: bool) {
        // Outputs are initial unknowns: they follow the inputs during initialization.
        if initializing {
            self.values.calculate_values();
        }
    }

    fn enter_initialization(
        &mut self,
        _start_time: f64,
        _log: &dyn Log,
    ) -> Result<Status, Failure> {
        self.values.calculate_values();
        Ok(Status::Ok)
    }

    fn exit_initialization(&mut self, _start_time: f64, _log: &dyn Log) -> Result<Status, Failure> {
        self.values.calculate_values();
        Ok(Status::Ok)
    }

    fn do_step(&mut self, t: f64, h: f64, log: &dyn Log) -> Result<Status, Failure> {
        if log.events_enabled() {
            log.event(&format!(
                "fmi2DoStep(currentCommunicationPoint={t}, communicationStepSize={h})"
            ));
        }
        let faults = self.faults;
        if step_contains(faults.do_step_abort_at, t, h) {
            log.warning(&format!(
                "fmi2DoStep: aborting the process on purpose at t = {t} (do_step_abort_at)"
            ));
            std::process::abort();
        }
        if step_contains(faults.do_step_segfault_at, t, h) {
            log.warning(&format!(
                "fmi2DoStep: writing to address 0x10 on purpose at t = {t} (do_step_segfault_at)"
            ));
            // SAFETY: none; this is the injected crash. Page 0 is never mapped on Linux, so
            // the volatile store faults (SIGSEGV) rather than corrupt memory.
            unsafe { std::ptr::write_volatile(std::ptr::without_provenance_mut::<u64>(0x10), 1) };
        }
        if step_contains(faults.do_step_error_at, t, h) {
            return Err(Failure::Error(format!(
                "failing on purpose at t = {t} (do_step_error_at in resources/faults.txt)"
            )));
        }
        if step_contains(faults.do_step_discard_at, t, h) {
            return Err(Failure::Discard {
                message: format!(
                    "discarding the step at t = {t} and terminating (do_step_discard_at)"
                ),
                terminate: true,
            });
        }
        self.values.calculate_values();
        Ok(Status::Ok)
    }

    fn save(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.values.to_bytes());
    }

    fn restore(&mut self, bytes: &[u8], _stepping: bool) -> Result<(), Error> {
        self.values = Feedthrough::from_bytes(bytes).ok_or(Error::State)?;
        Ok(())
    }
}

mod exports {
    fmi_export::export_fmi2!(super::FeedthroughModel);
}

pub use exports::*;
