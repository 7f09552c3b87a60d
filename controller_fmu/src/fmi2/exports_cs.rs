//! The exported FMU-state functions, the functions this FMU declares it does not provide,
//! and the co-simulation functions (fmi2DoStep and the status family). The safety contract
//! is the one of `exports.rs`.
#![allow(non_snake_case)]
use super::ffi::{in_slice, out_slice, run};
use super::instance::{CallResult, Instance};
use super::machine::Call;
use super::snapshot::Snapshot;
use fmi::*;

// ---- FMU states ----

/// The snapshot behind `state`, if it is one this instance handed out and has not freed.
pub(crate) fn own_snapshot(inst: &Instance, state: fmi2FMUstate) -> CallResult<*mut Snapshot> {
    if state.is_null() {
        return Err("FMUstate is NULL".into());
    }
    if inst.snapshots.contains(&(state as usize)) {
        Ok(state as *mut Snapshot)
    } else {
        Err("FMUstate is not an FMU state of this instance (or was freed)".into())
    }
}

/// Store `snapshot` in `*target`: a new allocation when `*target` is NULL, otherwise
/// overwriting the instance's own state there (FMI 2.0, 2.1.8).
///
/// # Safety
/// `target` is non-null and points to a writable fmi2FMUstate.
pub(crate) unsafe fn place(
    inst: &mut Instance,
    target: *mut fmi2FMUstate,
    snapshot: Snapshot,
) -> CallResult {
    // SAFETY: `target` is valid for reads and writes by the caller's contract.
    let current = unsafe { *target };
    if current.is_null() {
        let address = Box::into_raw(Box::new(snapshot));
        inst.snapshots.insert(address as usize);
        // SAFETY: as above.
        unsafe { *target = address as fmi2FMUstate };
    } else {
        let existing = own_snapshot(inst, current)
            .map_err(|_| "*FMUstate is neither NULL nor an FMU state of this instance")?;
        // SAFETY: a live Box<Snapshot> of this instance, not aliased during the call.
        unsafe { *existing = snapshot };
    }
    Ok(fmi2Status::OK)
}

/// # Safety
/// See the module documentation of `exports.rs`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    run(c, Call::GetFMUstate, |inst| {
        if FMUstate.is_null() {
            return Err("FMUstate (the pointer to fill) is NULL".into());
        }
        let snapshot = inst.snapshot();
        // SAFETY: non-null pointer to the importer's fmi2FMUstate.
        unsafe { place(inst, FMUstate, snapshot) }
    })
}

/// # Safety
/// See the module documentation of `exports.rs`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    run(c, Call::SetFMUstate, |inst| {
        let snapshot = own_snapshot(inst, FMUstate)?;
        // SAFETY: a live Box<Snapshot> of this instance; cloned before the instance changes.
        let snapshot = unsafe { (*snapshot).clone() };
        inst.restore(&snapshot);
        Ok(fmi2Status::OK)
    })
}

/// # Safety
/// See the module documentation of `exports.rs`.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    run(c, Call::FreeFMUstate, |inst| {
        if FMUstate.is_null() {
            return Err("FMUstate (the pointer to the state) is NULL".into());
        }
        // SAFETY: non-null pointer to the importer's fmi2FMUstate.
        let state = unsafe { *FMUstate };
        if state.is_null() {
            return Ok(fmi2Status::OK);
        }
        let snapshot = own_snapshot(inst, state)?;
        inst.snapshots.remove(&(state as usize));
        // SAFETY: a live Box<Snapshot> of this instance, now removed from the set: freed once.
        drop(unsafe { Box::from_raw(snapshot) });
        // SAFETY: as above.
        unsafe { *FMUstate = std::ptr::null_mut() };
        Ok(fmi2Status::OK)
    })
}

pub(crate) fn serialized(inst: &Instance, state: fmi2FMUstate) -> CallResult<Vec<u8>> {
    let snapshot = own_snapshot(inst, state)?;
    // SAFETY: a live Box<Snapshot> of this instance.
    Ok(unsafe { &*snapshot }.serialize(&inst.table))
}

/// # Safety
/// See the module documentation of `exports.rs`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    run(c, Call::SerializedFMUstateSize, |inst| {
        if size.is_null() {
            return Err("size is NULL".into());
        }
        let bytes = serialized(inst, FMUstate)?;
        // SAFETY: non-null pointer to the importer's size_t.
        unsafe { *size = bytes.len() };
        Ok(fmi2Status::OK)
    })
}

/// # Safety
/// See the module documentation of `exports.rs`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    run(c, Call::SerializeFMUstate, |inst| {
        let bytes = serialized(inst, FMUstate)?;
        if size != bytes.len() {
            return Err(format!(
                "size = {size} is not the serialized size {} (see fmi2SerializedFMUstateSize)",
                bytes.len()
            ));
        }
        // SAFETY: the importer's buffer holds `size` bytes.
        let out = unsafe { out_slice(serializedState as *mut u8, size, "serializedState[]")? };
        out.copy_from_slice(&bytes);
        Ok(fmi2Status::OK)
    })
}

/// # Safety
/// See the module documentation of `exports.rs`.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    run(c, Call::DeSerializeFMUstate, |inst| {
        if FMUstate.is_null() {
            return Err("FMUstate (the pointer to fill) is NULL".into());
        }
        // SAFETY: the importer's buffer holds `size` bytes.
        let bytes = unsafe { in_slice(serializedState as *const u8, size, "serializedState[]")? };
        let snapshot = Snapshot::deserialize(bytes, &inst.table)
            .map_err(|e| format!("serialized state refused: {e}"))?;
        // SAFETY: non-null pointer to the importer's fmi2FMUstate.
        unsafe { place(inst, FMUstate, snapshot) }
    })
}

// ---- Declared as not provided ----

/// Not provided (`providesDirectionalDerivative="false"`): fmi2Error.
///
/// # Safety
/// See the module documentation of `exports.rs`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _vUnknown_ref: *const fmi2ValueReference,
    _nUnknown: usize,
    _vKnown_ref: *const fmi2ValueReference,
    _nKnown: usize,
    _dvKnown: *const fmi2Real,
    _dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    run(c, Call::GetDirectionalDerivative, |_| {
        Err("not provided by this FMU (providesDirectionalDerivative=\"false\")".into())
    })
}

/// Not provided (`canInterpolateInputs="false"`): fmi2Error.
///
/// # Safety
/// See the module documentation of `exports.rs`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    run(c, Call::SetRealInputDerivatives, |_| {
        Err("not provided by this FMU (canInterpolateInputs=\"false\")".into())
    })
}

/// Not provided (`maxOutputDerivativeOrder="0"`): fmi2Error.
///
/// # Safety
/// See the module documentation of `exports.rs`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    run(c, Call::GetRealOutputDerivatives, |_| {
        Err("not provided by this FMU (maxOutputDerivativeOrder=\"0\")".into())
    })
}

// ---- Co-simulation ----

/// # Safety
/// See the module documentation of `exports.rs`.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    run(c, Call::DoStep, |inst| {
        inst.do_step(currentCommunicationPoint, communicationStepSize)
    })
}

/// fmi2DoStep is synchronous, so there is never a step to cancel: always an illegal call.
///
/// # Safety
/// See the module documentation of `exports.rs`.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    run(c, Call::CancelStep, |_| {
        Err("no asynchronous step to cancel".into())
    })
}

/// fmi2DoStepStatus and fmi2PendingStatus exist only after fmi2DoStep returned fmi2Pending,
/// which this FMU never does: fmi2Error.
///
/// # Safety
/// See the module documentation of `exports.rs`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2Status,
) -> fmi2Status {
    run(c, Call::GetStatus, |_| {
        Err(format!(
            "status kind {} refused: fmi2GetStatus answers only after fmi2DoStep returned \
             fmi2Pending, which this FMU never does",
            s.0
        ))
    })
}

/// fmi2LastSuccessfulTime: the end of the last completed step (the start time before any).
///
/// # Safety
/// See the module documentation of `exports.rs`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    run(c, Call::GetRealStatus, |inst| {
        if value.is_null() {
            return Err("value is NULL".into());
        }
        let time = inst.real_status(s)?;
        // SAFETY: non-null pointer to the importer's double.
        unsafe { *value = time };
        Ok(fmi2Status::OK)
    })
}

/// No status kind is defined for Integer: fmi2Error.
///
/// # Safety
/// See the module documentation of `exports.rs`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    run(c, Call::GetIntegerStatus, |_| {
        Err(format!(
            "status kind {} refused: the standard defines no Integer status",
            s.0
        ))
    })
}

/// fmi2Terminated: always false, the FMU never asks the master to stop.
///
/// # Safety
/// See the module documentation of `exports.rs`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    run(c, Call::GetBooleanStatus, |inst| {
        if value.is_null() {
            return Err("value is NULL".into());
        }
        let terminated = inst.boolean_status(s)?;
        // SAFETY: non-null pointer to the importer's int.
        unsafe { *value = terminated as fmi2Boolean };
        Ok(fmi2Status::OK)
    })
}

/// fmi2PendingStatus exists only during an asynchronous step: fmi2Error.
///
/// # Safety
/// See the module documentation of `exports.rs`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    run(c, Call::GetStringStatus, |_| {
        Err(format!(
            "status kind {} refused: fmi2PendingStatus exists only during an asynchronous \
             step, which this FMU never runs",
            s.0
        ))
    })
}
