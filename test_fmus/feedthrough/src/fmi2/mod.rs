//! The FMI 2.0 co-simulation export layer: the 34 symbols. It knows the model only through
//! [`crate::model::Feedthrough`]'s get/set/calculate. Every export is wrapped by
//! [`entry`] (null check, state table, `catch_unwind`), so a panic never unwinds into C.
#![allow(non_snake_case)]

mod instance;

use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

use fmi::*;

pub use instance::{allowed_states, Instance, Snapshot, State};

use crate::description::GUID;
use crate::faults::{resource_dir, step_contains, Faults};
use crate::model::{AccessError, Feedthrough};

/// The common entry of every function taking an instance: null check, state check, panic guard.
///
/// # Safety
/// `c` is null or a pointer returned by [`fmi2Instantiate`] and not yet freed.
unsafe fn entry(
    c: fmi2Component,
    call: &'static str,
    body: impl FnOnce(&mut Instance) -> fmi2Status,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Status::Error;
    }
    catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: by the contract of this function, c points to a live Instance owned by the
        // importer, who calls one function at a time on it.
        let instance = unsafe { &mut *(c as *mut Instance) };
        if !instance.check_state(call) {
            return fmi2Status::Error;
        }
        body(instance)
    }))
    .unwrap_or(fmi2Status::Fatal)
}

/// `vr[0..nvr]` and `value[0..nvr]` as slices; `None` (after logging) when a pointer is null.
///
/// # Safety
/// Non-null pointers point to `nvr` elements, as the standard requires.
unsafe fn slices<'a, T>(
    instance: &Instance,
    call: &str,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T,
) -> Option<(&'a [u32], *const T)> {
    if nvr == 0 {
        return Some((&[], value));
    }
    if vr.is_null() || value.is_null() {
        instance.error(format!("{call}: null array for {nvr} values"));
        return None;
    }
    // SAFETY: vr is non-null and points to nvr value references (FMI 2.0 calling convention).
    Some((unsafe { std::slice::from_raw_parts(vr, nvr) }, value))
}

fn access_error(instance: &Instance, call: &str, e: AccessError) -> fmi2Status {
    instance.error(format!("{call}: {e}"))
}

/// Setting a fixed parameter is legal only until initialization ends.
fn check_settable(instance: &Instance, call: &str, vr: u32) -> Result<(), fmi2Status> {
    if Feedthrough::is_fixed(vr)
        && !matches!(
            instance.state,
            State::Instantiated | State::InitializationMode
        )
    {
        return Err(instance.error(format!("{call}: the fixed parameter with value reference {vr} cannot be set after initialization")));
    }
    Ok(())
}

/// After a set in initialization mode, outputs follow (they are initial unknowns).
fn after_set(instance: &mut Instance) {
    if instance.state == State::InitializationMode {
        instance.model.calculate_values();
    }
}

macro_rules! getter {
    ($name:ident, $call:literal, $t:ty, $get:ident, $conv:expr) => {
        /// # Safety
        /// FMI 2.0 calling convention: `c` from `fmi2Instantiate`, arrays of `nvr` elements.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut $t,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe {
                entry(c, $call, |inst| {
                    let Some((vrs, value)) = slices(inst, $call, vr, nvr, value as *const $t)
                    else {
                        return fmi2Status::Error;
                    };
                    for (i, &r) in vrs.iter().enumerate() {
                        match inst.model.$get(r) {
                            // SAFETY: value points to nvr elements, i < nvr.
                            Ok(v) => *(value as *mut $t).add(i) = $conv(v),
                            Err(e) => return access_error(inst, $call, e),
                        }
                    }
                    fmi2Status::OK
                })
            }
        }
    };
}

macro_rules! setter {
    ($name:ident, $call:literal, $t:ty, $set:ident, $conv:expr) => {
        /// # Safety
        /// FMI 2.0 calling convention: `c` from `fmi2Instantiate`, arrays of `nvr` elements.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const $t,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe {
                entry(c, $call, |inst| {
                    let Some((vrs, value)) = slices(inst, $call, vr, nvr, value) else {
                        return fmi2Status::Error;
                    };
                    for (i, &r) in vrs.iter().enumerate() {
                        if let Err(status) = check_settable(inst, $call, r) {
                            return status;
                        }
                        // SAFETY: value points to nvr elements, i < nvr.
                        let v = *value.add(i);
                        if let Err(e) = inst.model.$set(r, $conv(v)) {
                            return access_error(inst, $call, e);
                        }
                    }
                    after_set(inst);
                    fmi2Status::OK
                })
            }
        }
    };
}

getter!(fmi2GetReal, "fmi2GetReal", fmi2Real, get_real, |v: f64| v);
getter!(
    fmi2GetInteger,
    "fmi2GetInteger",
    fmi2Integer,
    get_integer,
    |v: i32| v
);
getter!(
    fmi2GetBoolean,
    "fmi2GetBoolean",
    fmi2Boolean,
    get_boolean,
    |v: bool| if v { fmi2True } else { fmi2False }
);
setter!(fmi2SetReal, "fmi2SetReal", fmi2Real, set_real, |v: f64| v);
setter!(
    fmi2SetInteger,
    "fmi2SetInteger",
    fmi2Integer,
    set_integer,
    |v: i32| v
);
setter!(
    fmi2SetBoolean,
    "fmi2SetBoolean",
    fmi2Boolean,
    set_boolean,
    |v: fmi2Boolean| v != fmi2False
);

getter!(
    fmi2GetString,
    "fmi2GetString",
    fmi2String,
    get_string,
    |v: &'static CStr| v.as_ptr()
);
setter!(
    fmi2SetString,
    "fmi2SetString",
    fmi2String,
    set_string,
    |v: fmi2String| if v.is_null() {
        ""
    } else {
        // A non-null fmi2String is NUL-terminated and outlives the call (the setter's
        // unsafe block covers this).
        CStr::from_ptr(v).to_str().unwrap_or("")
    }
);

/// # Safety
/// Called by the importer with no arguments.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// # Safety
/// Called by the importer with no arguments.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// # Safety
/// FMI 2.0 calling convention.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() {
        return ptr::null_mut();
    }
    catch_unwind(|| {
        // SAFETY: functions is non-null and valid during this call; the struct is copied.
        let callbacks = unsafe { *functions };
        // SAFETY: non-null strings passed to fmi2Instantiate are NUL-terminated.
        let text = |s: fmi2String| {
            (!s.is_null()).then(|| unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned())
        };
        let name = CString::new(text(instanceName).unwrap_or_default()).unwrap_or_default();
        let fail = |message: String| {
            instance::log(
                &callbacks,
                &name,
                fmi2Status::Error,
                "logStatusError",
                &message,
            );
            ptr::null_mut()
        };
        if instanceName.is_null() {
            return fail("fmi2Instantiate: instanceName is NULL".into());
        }
        if fmuType != fmi2Type::CoSimulation {
            return fail(format!(
                "fmi2Instantiate: fmuType {} is not supported, this FMU is co-simulation only",
                fmuType.0
            ));
        }
        match text(fmuGUID) {
            Some(guid) if guid == GUID => {}
            Some(guid) => {
                return fail(format!(
                    "fmi2Instantiate: GUID {guid:?} does not match this FMU's GUID {GUID:?}"
                ))
            }
            None => return fail("fmi2Instantiate: fmuGUID is NULL".into()),
        }
        let faults = match text(fmuResourceLocation) {
            None => Faults::default(),
            Some(uri) => match resource_dir(&uri) {
                None => {
                    return fail(format!(
                        "fmi2Instantiate: cannot read resource location {uri:?} (want file:///...)"
                    ))
                }
                Some(dir) => match Faults::load(&dir) {
                    Ok(f) => f,
                    Err(e) => return fail(format!("fmi2Instantiate: {e}")),
                },
            },
        };
        if faults.fail_instantiate {
            return fail(
                "fmi2Instantiate: failing on purpose (instantiate = fail in resources/faults.txt)"
                    .into(),
            );
        }
        let instance = Instance::new(name, callbacks, loggingOn != fmi2False, faults);
        instance.debug("fmi2Instantiate: ok");
        Box::into_raw(Box::new(instance)) as fmi2Component
    })
    .unwrap_or(ptr::null_mut())
}

/// # Safety
/// `c` is null or from `fmi2Instantiate`, and is not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if !c.is_null() {
        // SAFETY: c was made by Box::into_raw in fmi2Instantiate and is freed once.
        let _ = catch_unwind(|| drop(unsafe { Box::from_raw(c as *mut Instance) }));
    }
}

/// # Safety
/// FMI 2.0 calling convention.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        entry(c, "fmi2SetDebugLogging", |inst| {
            if nCategories > 0 {
                if categories.is_null() {
                    return inst.error("fmi2SetDebugLogging: null categories array");
                }
                for i in 0..nCategories {
                    let s = *categories.add(i);
                    let name = if s.is_null() {
                        String::new()
                    } else {
                        CStr::from_ptr(s).to_string_lossy().into_owned()
                    };
                    if name != "logEvents" && name != "logStatusError" {
                        return inst.error(format!(
                            "fmi2SetDebugLogging: unknown log category {name:?}"
                        ));
                    }
                }
            }
            inst.logging_on = loggingOn != fmi2False;
            fmi2Status::OK
        })
    }
}

/// # Safety
/// FMI 2.0 calling convention.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _toleranceDefined: fmi2Boolean,
    _tolerance: fmi2Real,
    startTime: fmi2Real,
    _stopTimeDefined: fmi2Boolean,
    _stopTime: fmi2Real,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        entry(c, "fmi2SetupExperiment", |inst| {
            if !startTime.is_finite() {
                return inst.error(format!(
                    "fmi2SetupExperiment: startTime {startTime} is not finite"
                ));
            }
            inst.time = startTime;
            inst.debug(format!("fmi2SetupExperiment(startTime={startTime})"));
            fmi2Status::OK
        })
    }
}

/// # Safety
/// FMI 2.0 calling convention.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        entry(c, "fmi2EnterInitializationMode", |inst| {
            inst.state = State::InitializationMode;
            inst.model.calculate_values();
            fmi2Status::OK
        })
    }
}

/// # Safety
/// FMI 2.0 calling convention.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        entry(c, "fmi2ExitInitializationMode", |inst| {
            inst.model.calculate_values();
            inst.state = State::StepComplete;
            fmi2Status::OK
        })
    }
}

/// # Safety
/// FMI 2.0 calling convention.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        entry(c, "fmi2Terminate", |inst| {
            inst.state = State::Terminated;
            fmi2Status::OK
        })
    }
}

/// # Safety
/// FMI 2.0 calling convention.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        entry(c, "fmi2Reset", |inst| {
            inst.state = State::Instantiated;
            inst.time = 0.0;
            inst.terminated = false;
            inst.model = Feedthrough::default();
            fmi2Status::OK
        })
    }
}

/// Outputs are computed from the inputs and parameters set before the step (its left end).
///
/// # Safety
/// FMI 2.0 calling convention.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    let (t, h) = (currentCommunicationPoint, communicationStepSize);
    // SAFETY: forwarded contract.
    unsafe {
        entry(c, "fmi2DoStep", |inst| {
            // Formatted only when logging is on: it is most of a step's cost otherwise.
            if inst.logging_on {
                inst.debug(format!(
                    "fmi2DoStep(currentCommunicationPoint={t}, communicationStepSize={h})"
                ));
            }
            if !(h > 0.0 && h.is_finite()) {
                return inst.error(format!(
                    "fmi2DoStep: communicationStepSize {h} must be positive and finite"
                ));
            }
            if (t - inst.time).abs() > 1e-9 * inst.time.abs().max(1.0) || t.is_nan() {
                return inst.error(format!(
                    "fmi2DoStep: currentCommunicationPoint {t} is not the FMU's time {}",
                    inst.time
                ));
            }
            if step_contains(inst.faults.do_step_abort_at, t, h) {
                inst.error(format!(
                    "fmi2DoStep: aborting the process on purpose at t = {t} (do_step_abort_at)"
                ));
                std::process::abort();
            }
            if step_contains(inst.faults.do_step_segfault_at, t, h) {
                inst.error(format!(
                    "fmi2DoStep: writing to address 0x10 on purpose at t = {t} (do_step_segfault_at)"
                ));
                // The injected crash (inside the export's unsafe block): page 0 is never
                // mapped on Linux, so the volatile store faults (SIGSEGV) rather than
                // corrupt memory.
                std::ptr::write_volatile(std::ptr::without_provenance_mut::<u64>(0x10), 1);
            }
            if step_contains(inst.faults.do_step_error_at, t, h) {
                inst.state = State::StepFailed;
                return inst.error(format!("fmi2DoStep: failing on purpose at t = {t} (do_step_error_at in resources/faults.txt)"));
            }
            if step_contains(inst.faults.do_step_discard_at, t, h) {
                inst.state = State::StepFailed;
                inst.terminated = true;
                instance::log(&inst.callbacks, &inst.name, fmi2Status::Discard, "logStatusError", &format!("fmi2DoStep: discarding the step at t = {t} and terminating (do_step_discard_at)"));
                return fmi2Status::Discard;
            }
            inst.model.calculate_values();
            inst.time = t + h;
            fmi2Status::OK
        })
    }
}

macro_rules! unsupported {
    ($name:ident, $call:literal, $why:literal, ($($arg:ident : $t:ty),*)) => {
        /// Not supported by this FMU: logs why and returns `fmi2Error`.
        ///
        /// # Safety
        /// FMI 2.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: fmi2Component, $($arg: $t),*) -> fmi2Status {
            $(let _ = $arg;)*
            // SAFETY: forwarded contract.
            unsafe { entry(c, $call, |inst| inst.error(concat!($call, ": ", $why))) }
        }
    };
}

unsupported!(fmi2GetDirectionalDerivative, "fmi2GetDirectionalDerivative", "not supported (providesDirectionalDerivative is false)",
    (u: *const fmi2ValueReference, nu: usize, k: *const fmi2ValueReference, nk: usize, dk: *const fmi2Real, du: *mut fmi2Real));
unsupported!(fmi2SetRealInputDerivatives, "fmi2SetRealInputDerivatives", "not supported (canInterpolateInputs is false)",
    (vr: *const fmi2ValueReference, nvr: usize, order: *const fmi2Integer, value: *const fmi2Real));
unsupported!(fmi2GetRealOutputDerivatives, "fmi2GetRealOutputDerivatives", "not supported (maxOutputDerivativeOrder is 0)",
    (vr: *const fmi2ValueReference, nvr: usize, order: *const fmi2Integer, value: *mut fmi2Real));
unsupported!(
    fmi2CancelStep,
    "fmi2CancelStep",
    "not supported (steps are never asynchronous)",
    ()
);
unsupported!(fmi2GetStatus, "fmi2GetStatus", "not supported (steps are never asynchronous)", (kind: fmi2StatusKind, value: *mut fmi2Status));
unsupported!(fmi2GetIntegerStatus, "fmi2GetIntegerStatus", "no status kind of type Integer", (kind: fmi2StatusKind, value: *mut fmi2Integer));
unsupported!(fmi2GetStringStatus, "fmi2GetStringStatus", "not supported (steps are never asynchronous)", (kind: fmi2StatusKind, value: *mut fmi2String));

/// `fmi2LastSuccessfulTime`: the FMU's time (the left end of a discarded step).
///
/// # Safety
/// FMI 2.0 calling convention.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        entry(c, "fmi2GetRealStatus", |inst| {
            if kind != fmi2StatusKind::LastSuccessfulTime || value.is_null() {
                return inst.error(format!(
                    "fmi2GetRealStatus: status kind {} is not supported or value is NULL",
                    kind.0
                ));
            }
            *value = inst.time;
            fmi2Status::OK
        })
    }
}

/// `fmi2Terminated`: true after a discarded step.
///
/// # Safety
/// FMI 2.0 calling convention.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        entry(c, "fmi2GetBooleanStatus", |inst| {
            if kind != fmi2StatusKind::Terminated || value.is_null() {
                return inst.error(format!(
                    "fmi2GetBooleanStatus: status kind {} is not supported or value is NULL",
                    kind.0
                ));
            }
            *value = if inst.terminated { fmi2True } else { fmi2False };
            fmi2Status::OK
        })
    }
}

/// # Safety
/// FMI 2.0 calling convention; `*state` is null or a state of this instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        entry(c, "fmi2GetFMUstate", |inst| {
            if state.is_null() {
                return inst.error("fmi2GetFMUstate: FMUstate is NULL");
            }
            let snapshot = inst.snapshot();
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(snapshot)) as fmi2FMUstate;
            } else {
                // The standard lets the importer pass a previous state to overwrite.
                *(*state as *mut Snapshot) = snapshot;
            }
            fmi2Status::OK
        })
    }
}

/// # Safety
/// FMI 2.0 calling convention; `state` is a state of this FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        entry(c, "fmi2SetFMUstate", |inst| {
            if state.is_null() {
                return inst.error("fmi2SetFMUstate: FMUstate is NULL");
            }
            inst.restore(&*(state as *const Snapshot));
            fmi2Status::OK
        })
    }
}

/// # Safety
/// FMI 2.0 calling convention; `*state` is null or a state of this FMU, not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        entry(c, "fmi2FreeFMUstate", |_| {
            if !state.is_null() && !(*state).is_null() {
                drop(Box::from_raw(*state as *mut Snapshot));
                *state = ptr::null_mut();
            }
            fmi2Status::OK
        })
    }
}

/// # Safety
/// FMI 2.0 calling convention.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        entry(c, "fmi2SerializedFMUstateSize", |inst| {
            if state.is_null() || size.is_null() {
                return inst.error("fmi2SerializedFMUstateSize: FMUstate or size is NULL");
            }
            *size = Snapshot::SERIALIZED_LEN;
            fmi2Status::OK
        })
    }
}

/// # Safety
/// FMI 2.0 calling convention; `serializedState` has `size` bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    state: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        entry(c, "fmi2SerializeFMUstate", |inst| {
            if state.is_null() || serializedState.is_null() {
                return inst.error("fmi2SerializeFMUstate: FMUstate or buffer is NULL");
            }
            if size != Snapshot::SERIALIZED_LEN {
                return inst.error(format!(
                    "fmi2SerializeFMUstate: buffer has {size} bytes, the state needs {}",
                    Snapshot::SERIALIZED_LEN
                ));
            }
            let bytes = (*(state as *const Snapshot)).to_bytes();
            ptr::copy_nonoverlapping(bytes.as_ptr(), serializedState as *mut u8, size);
            fmi2Status::OK
        })
    }
}

/// # Safety
/// FMI 2.0 calling convention; `serializedState` has `size` bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        entry(c, "fmi2DeSerializeFMUstate", |inst| {
            if serializedState.is_null() || state.is_null() {
                return inst.error("fmi2DeSerializeFMUstate: buffer or FMUstate is NULL");
            }
            let bytes = std::slice::from_raw_parts(serializedState as *const u8, size);
            match Snapshot::from_bytes(bytes) {
                Ok(snapshot) => {
                    if (*state).is_null() {
                        *state = Box::into_raw(Box::new(snapshot)) as fmi2FMUstate;
                    } else {
                        *(*state as *mut Snapshot) = snapshot;
                    }
                    fmi2Status::OK
                }
                Err(e) => inst.error(format!("fmi2DeSerializeFMUstate: {e}")),
            }
        })
    }
}
