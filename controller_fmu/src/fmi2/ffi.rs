//! The frame shared by every export: panic catching, the state-machine check, logging of
//! refusals, and C arrays and strings turned into Rust values. The FMI 3.0 layer
//! (`crate::fmi3`) uses the same frame with its own table of calls ([`Gate`]).
use super::instance::{CallResult, Instance};
use super::machine::{Call, MachineState};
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

/// A call as the frame sees it: its name and the state machine's verdict on it.
pub(crate) trait Gate: Copy {
    fn name(self) -> &'static str;
    fn is_allowed_in(self, state: MachineState) -> bool;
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

/// The common frame of every call on an instance.
pub(super) fn run(
    c: fmi2Component,
    call: Call,
    body: impl FnOnce(&mut Instance) -> CallResult,
) -> fmi2Status {
    guarded(c, call, body)
}

/// [`run`] for any version's calls; the status is FMI 2.0's numbering (FMI 3.0's is the same).
pub(crate) fn guarded<G: Gate>(
    c: fmi2Component,
    call: G,
    body: impl FnOnce(&mut Instance) -> CallResult,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Status::Error;
    }
    let instance = c as *mut Instance;
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `c` is non-null and, by the importer's contract, a live instance made by
        // fmi2Instantiate; no other reference to it exists during this call.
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
            Err(message) => {
                inst.log.error(&format!("{}: {message}", call.name()));
                fmi2Status::Error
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
pub(crate) unsafe fn in_slice<'a, T>(p: *const T, n: usize, what: &str) -> CallResult<&'a [T]> {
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
pub(crate) unsafe fn out_slice<'a, T>(p: *mut T, n: usize, what: &str) -> CallResult<&'a mut [T]> {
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
pub(crate) unsafe fn c_string(p: *const c_char) -> Option<String> {
    if p.is_null() {
        None
    } else {
        // SAFETY: non-null and NUL-terminated by the caller's contract.
        Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    }
}
