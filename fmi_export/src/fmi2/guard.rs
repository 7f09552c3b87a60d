//! The guard around every export: panic catching, the state-machine check, logging and
//! escalation of failures, and C arrays and strings turned into Rust values.
use super::instance::{CallResult, Instance};
use crate::machine::{Call, MachineState};
use crate::model::{Failure, Model};
use fmi::{fmi2Component, fmi2Status};
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".into()
    }
}

/// The common frame of every call on an instance: NULL check, the state table, the body,
/// the escalation of its failure (refused: state unchanged; discard: stepFailed; error:
/// error; fatal: fatal), every refusal logged with the call's name, panics caught.
#[inline]
pub fn run<M: Model>(
    c: fmi2Component,
    call: Call,
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Status::Error;
    }
    let instance = c as *mut Instance<M>;
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `c` is non-null and, by the importer's contract, a live instance made by
        // fmi2Instantiate; no other reference to it exists during this call.
        let inst = unsafe { &mut *instance };
        if !call.is_allowed_in(inst.state()) {
            let allowed = call.allowed_state_names();
            inst.log.error(&format!(
                "{}: illegal call sequence: not allowed in state {} (allowed in: {})",
                call.name(),
                inst.state().name(),
                if allowed.is_empty() {
                    "no state of this FMU".to_string()
                } else {
                    allowed.join(", ")
                }
            ));
            return fmi2Status::Error;
        }
        match body(inst) {
            Ok(status) => status,
            Err(Failure::Refused(message)) => {
                inst.log.error(&format!("{}: {message}", call.name()));
                fmi2Status::Error
            }
            Err(Failure::Error(message)) => {
                inst.state = MachineState::Error;
                inst.log.error(&format!("{}: {message}", call.name()));
                fmi2Status::Error
            }
            Err(Failure::Discard { message, terminate }) => {
                inst.state = MachineState::StepFailed;
                inst.terminated |= terminate;
                inst.log.discard(&format!("{}: {message}", call.name()));
                fmi2Status::Discard
            }
            Err(Failure::Fatal(message)) => {
                inst.state = MachineState::Fatal;
                inst.log.fatal(&format!("{}: {message}", call.name()));
                fmi2Status::Fatal
            }
        }
    }));
    outcome.unwrap_or_else(|payload| {
        let text = panic_text(payload.as_ref());
        let _ = catch_unwind(AssertUnwindSafe(|| {
            // SAFETY: as above; the panicking borrow ended with the unwinding.
            let inst = unsafe { &mut *instance };
            inst.state = MachineState::Error;
            inst.log.error(&format!(
                "{}: internal error: {text}; the instance is now in the error state \
                 (fmi2Reset, fmi2SetFMUstate or fmi2FreeInstance)",
                call.name()
            ));
        }));
        fmi2Status::Error
    })
}

/// `n` elements at `p`; NULL is accepted only for `n == 0`.
///
/// # Safety
/// A non-null `p` points to `n` readable elements.
pub unsafe fn in_slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], String> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(format!("{what} is NULL with {n} elements"))
    } else {
        // SAFETY: non-null, n elements by the caller's contract.
        Ok(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// # Safety
/// A non-null `p` points to `n` writable elements.
pub unsafe fn out_slice<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], String> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(format!("{what} is NULL with {n} elements"))
    } else {
        // SAFETY: non-null, n elements by the caller's contract.
        Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// # Safety
/// A non-null `p` is a NUL-terminated string.
pub unsafe fn c_string(p: *const c_char) -> Option<String> {
    if p.is_null() {
        None
    } else {
        // SAFETY: non-null and NUL-terminated by the caller's contract.
        Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    }
}
