//! The guard around every export of either FMI version: panic catching, the state-machine
//! check, logging and escalation of failures, and C arrays and strings turned into Rust
//! values. Each version's calls answer the state machine through [`Gate`].
use crate::instance::{CallResult, Instance};
use crate::machine::{Call, MachineState};
use crate::model::{Failure, Model};
use fmi::fmi2Status;
use std::ffi::{c_char, c_void, CStr};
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

/// A call as the guard sees it: its name and the state machine's verdict on it, in the
/// words of its FMI version.
pub trait Gate: Copy {
    /// The function's name (`fmi2DoStep`).
    fn name(self) -> &'static str;
    /// Whether the state machine allows the call in `state`.
    fn is_allowed_in(self, state: MachineState) -> bool;
    /// The names of the states in which the call is legal (for the log of an illegal call).
    fn allowed_state_names(self) -> Vec<&'static str>;
    /// The name of a state in this version's words.
    fn state_name(state: MachineState) -> &'static str;
    /// The calls that lead out of the error state, for the log.
    const RECOVERY: &'static str;
}

impl Gate for Call {
    fn name(self) -> &'static str {
        Call::name(self)
    }
    fn is_allowed_in(self, state: MachineState) -> bool {
        Call::is_allowed_in(self, state)
    }
    fn allowed_state_names(self) -> Vec<&'static str> {
        Call::allowed_state_names(self)
    }
    fn state_name(state: MachineState) -> &'static str {
        state.name()
    }
    const RECOVERY: &'static str = "fmi2Reset, fmi2SetFMUstate or fmi2FreeInstance";
}

/// The common frame of every call on an instance: NULL check, the state table, the body,
/// the escalation of its failure (refused: state unchanged; discard: stepFailed; error:
/// error; fatal: fatal), every refusal logged with the call's name, panics caught. The
/// status is numbered as FMI 2.0 numbers it (FMI 3.0 numbers it the same).
#[inline]
pub fn run<M: Model, G: Gate>(
    c: *mut c_void,
    call: G,
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Status::Error;
    }
    let instance = c as *mut Instance<M>;
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `c` is non-null and, by the importer's contract, a live instance made by
        // fmi2Instantiate or fmi3InstantiateCoSimulation; no other reference to it exists
        // during this call.
        let inst = unsafe { &mut *instance };
        if !call.is_allowed_in(inst.state()) {
            let allowed = call.allowed_state_names();
            inst.log.error(&format!(
                "{}: illegal call sequence: not allowed in state {} (allowed in: {})",
                call.name(),
                G::state_name(inst.state()),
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
                "{}: internal error: {text}; the instance is now in the error state ({})",
                call.name(),
                G::RECOVERY
            ));
        }));
        fmi2Status::Error
    })
}

/// `n` elements at `p`; NULL is accepted only for `n == 0`.
///
/// # Safety
/// A non-null `p` points to `n` readable elements.
pub unsafe fn in_slice<'a, T>(p: *const T, n: usize, what: &str) -> crate::Result<&'a [T]> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(crate::Error::NullArray {
            what: what.to_string(),
            n,
        })
    } else {
        // SAFETY: non-null, n elements by the caller's contract.
        Ok(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// # Safety
/// A non-null `p` points to `n` writable elements.
pub unsafe fn out_slice<'a, T>(p: *mut T, n: usize, what: &str) -> crate::Result<&'a mut [T]> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(crate::Error::NullArray {
            what: what.to_string(),
            n,
        })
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

/// The text of a NUL-terminated UTF-8 string, borrowed (no copy); `what` names it in the
/// error for NULL or bytes that are not UTF-8.
///
/// # Safety
/// A non-null `p` is a NUL-terminated string that outlives `'a`.
pub unsafe fn c_str<'a>(p: *const c_char, what: &dyn Fn() -> String) -> crate::Result<&'a str> {
    if p.is_null() {
        return Err(crate::Error::Null(what()));
    }
    // SAFETY: non-null and NUL-terminated by the caller's contract.
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .map_err(|error| crate::Error::ArgumentNotUtf8 {
            what: what(),
            error,
        })
}
