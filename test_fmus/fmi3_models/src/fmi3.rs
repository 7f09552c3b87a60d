//! The FMI 3.0 co-simulation export layer of the three models: every fmi3 function of the
//! header (fmpy resolves them all), the state machine as one table ([`allowed`]), the
//! logger, FMU states. Event mode, early return, clocks, model exchange and scheduled
//! execution are not supported and refused with a logged error.
#![allow(non_snake_case, clippy::missing_safety_doc)]

use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

use fmi::fmi3::*;

use crate::models::{by_token, Model, Ty, Val};

/// The states this FMU enters (Event and Configuration Mode never).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    Instantiated = 1,
    InitializationMode = 2,
    StepMode = 4,
    Terminated = 8,
}

const ANY: u8 = 15;
const INIT_ON: u8 = 2 | 4 | 8;

/// The states in which `call` is legal, as a mask of [`State`]s: the one table.
pub fn allowed(call: &str) -> u8 {
    match call {
        "fmi3EnterInitializationMode" => State::Instantiated as u8,
        "fmi3ExitInitializationMode" => State::InitializationMode as u8,
        "fmi3DoStep" | "fmi3Terminate" => State::StepMode as u8,
        "fmi3GetFloat64" | "fmi3GetInt32" | "fmi3GetBoolean" => INIT_ON,
        "fmi3SetFloat64" | "fmi3SetInt32" | "fmi3SetBoolean" => 1 | 2 | 4,
        // Logging, reset, free, FMU states, and the unsupported calls (refused in the body).
        _ => ANY,
    }
}

/// Everything an `fmi3Instance` points to.
pub struct Instance {
    model: &'static Model,
    name: CString,
    log_message: fmi3LogMessageCallback,
    environment: fmi3InstanceEnvironment,
    logging_on: bool,
    state: State,
    time: f64,
    values: Vec<Val>,
}

impl Instance {
    fn log(&self, status: fmi3Status, category: &str, message: &str) {
        log(
            self.log_message,
            self.environment,
            status,
            category,
            message,
        );
    }

    fn error(&self, message: String) -> fmi3Status {
        self.log(fmi3Status::Error, "logStatusError", &message);
        fmi3Status::Error
    }
}

fn log(
    callback: fmi3LogMessageCallback,
    environment: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: &str,
    message: &str,
) {
    let Some(callback) = callback else { return };
    let category = CString::new(category).unwrap_or_default();
    let message = CString::new(message.replace('\0', " ")).unwrap_or_default();
    // SAFETY: the importer's logMessage, valid for the instance's lifetime; the strings are
    // NUL-terminated and outlive the call.
    unsafe { callback(environment, status, category.as_ptr(), message.as_ptr()) };
}

/// Null check, state check, panic guard.
///
/// # Safety
/// `instance` is null or a live pointer from [`fmi3InstantiateCoSimulation`].
unsafe fn entry(
    instance: fmi3Instance,
    call: &'static str,
    body: impl FnOnce(&mut Instance) -> Result<(), String>,
) -> fmi3Status {
    if instance.is_null() {
        return fmi3Status::Error;
    }
    catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: by the contract, a live Instance, called one function at a time.
        let inst = unsafe { &mut *(instance as *mut Instance) };
        if allowed(call) & inst.state as u8 == 0 {
            return inst.error(format!(
                "{call}: illegal call sequence: not allowed in state {:?}",
                inst.state
            ));
        }
        match body(inst) {
            Ok(()) => fmi3Status::OK,
            Err(message) => inst.error(format!("{call}: {message}")),
        }
    }))
    .unwrap_or(fmi3Status::Fatal)
}

/// # Safety
/// A non-null `p` points to `n` elements.
unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], String> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(format!("{what} is NULL with {n} elements"))
    } else {
        // SAFETY: non-null with n elements by the caller's contract.
        Ok(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// # Safety
/// A non-null `p` is NUL-terminated.
unsafe fn text(p: *const c_char) -> Option<String> {
    // SAFETY: by the caller's contract.
    (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
}

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    earlyReturnAllowed: fmi3Boolean,
    _requiredIntermediateVariables: *const fmi3ValueReference,
    _nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _intermediateUpdate: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    catch_unwind(AssertUnwindSafe(|| {
        let fail = |message: String| {
            let message = format!("fmi3InstantiateCoSimulation: {message}");
            log(
                logMessage,
                instanceEnvironment,
                fmi3Status::Error,
                "logStatusError",
                &message,
            );
            ptr::null_mut()
        };
        // SAFETY: NULL or NUL-terminated strings.
        let (Some(name), token) = (unsafe { text(instanceName) }, unsafe {
            text(instantiationToken)
        }) else {
            return fail("instanceName is NULL".into());
        };
        let Some(model) = token.as_deref().and_then(by_token) else {
            return fail(format!(
                "instantiationToken {token:?} is not one of this library's models"
            ));
        };
        if eventModeUsed != fmi3False || earlyReturnAllowed != fmi3False {
            return fail("event mode and early return are not supported".into());
        }
        let instance = Instance {
            model,
            name: CString::new(name).unwrap_or_default(),
            log_message: logMessage,
            environment: instanceEnvironment,
            logging_on: loggingOn != fmi3False,
            state: State::Instantiated,
            time: 0.0,
            values: model.start_values(),
        };
        if instance.logging_on {
            instance.log(
                fmi3Status::OK,
                "logEvents",
                &format!("instantiated {} as {:?}", model.id, instance.name),
            );
        }
        Box::into_raw(Box::new(instance)) as fmi3Instance
    }))
    .unwrap_or(ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    if !instance.is_null() {
        // SAFETY: a live Instance, freed once (the importer's contract).
        let _ = catch_unwind(|| drop(unsafe { Box::from_raw(instance as *mut Instance) }));
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    _nCategories: usize,
    _categories: *const fmi3String,
) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        entry(instance, "fmi3SetDebugLogging", |inst| {
            inst.logging_on = loggingOn != fmi3False;
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: fmi3Instance,
    _toleranceDefined: fmi3Boolean,
    _tolerance: fmi3Float64,
    startTime: fmi3Float64,
    _stopTimeDefined: fmi3Boolean,
    _stopTime: fmi3Float64,
) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        entry(instance, "fmi3EnterInitializationMode", |inst| {
            if !startTime.is_finite() {
                return Err(format!("startTime {startTime} is not finite"));
            }
            inst.time = startTime;
            inst.state = State::InitializationMode;
            (inst.model.calculate)(&mut inst.values);
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        entry(instance, "fmi3ExitInitializationMode", |inst| {
            (inst.model.calculate)(&mut inst.values);
            inst.state = State::StepMode;
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        entry(instance, "fmi3Terminate", |inst| {
            inst.state = State::Terminated;
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        entry(instance, "fmi3Reset", |inst| {
            inst.state = State::Instantiated;
            inst.time = 0.0;
            inst.values = inst.model.start_values();
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    // SAFETY: forwarded contract; the four out-pointers are checked before use.
    unsafe {
        entry(instance, "fmi3DoStep", |inst| {
            let (t, h) = (currentCommunicationPoint, communicationStepSize);
            if !(h > 0.0 && h.is_finite()) {
                return Err(format!("communicationStepSize {h} must be positive"));
            }
            if (t - inst.time).abs() > 1e-9 * inst.time.abs().max(1.0) {
                return Err(format!(
                    "currentCommunicationPoint {t} is not the current time {}",
                    inst.time
                ));
            }
            if eventHandlingNeeded.is_null()
                || terminateSimulation.is_null()
                || earlyReturn.is_null()
                || lastSuccessfulTime.is_null()
            {
                return Err("an output argument is NULL".into());
            }
            (inst.model.step)(&mut inst.values, t, h);
            inst.time = t + h;
            *eventHandlingNeeded = fmi3False;
            *terminateSimulation = fmi3False;
            *earlyReturn = fmi3False;
            *lastSuccessfulTime = inst.time;
            Ok(())
        })
    }
}

/// The variable `vr` of type `ty`, or why not.
fn variable(inst: &Instance, vr: u32, ty: Ty) -> Result<usize, String> {
    let v = inst
        .model
        .vars
        .get(vr as usize)
        .ok_or_else(|| format!("unknown value reference {vr}"))?;
    if v.ty != ty {
        return Err(format!(
            "value reference {vr} is {}, a {} variable, not a {}",
            v.name,
            v.ty.name(),
            ty.name()
        ));
    }
    Ok(vr as usize)
}

macro_rules! get_set {
    ($get:ident, $set:ident, $t:ty, $ty:expr, $to:expr, $from:expr) => {
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *mut $t,
            nValues: usize,
        ) -> fmi3Status {
            // SAFETY: forwarded contract; arrays of the given lengths.
            unsafe {
                entry(instance, stringify!($get), |inst| {
                    if nValues != nValueReferences {
                        return Err(format!("nValues {nValues} != nValueReferences {nValueReferences}: scalars only"));
                    }
                    let vrs = slice(valueReferences, nValueReferences, "valueReferences")?;
                    if nValues > 0 && values.is_null() {
                        return Err("values is NULL".into());
                    }
                    for (i, &vr) in vrs.iter().enumerate() {
                        let value = if vr == 0 && $ty == Ty::Float64 {
                            Val::F(inst.time)
                        } else {
                            inst.values[variable(inst, vr, $ty)?]
                        };
                        *values.add(i) = $to(value);
                    }
                    Ok(())
                })
            }
        }

        #[no_mangle]
        pub unsafe extern "C" fn $set(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *const $t,
            nValues: usize,
        ) -> fmi3Status {
            // SAFETY: forwarded contract; arrays of the given lengths.
            unsafe {
                entry(instance, stringify!($set), |inst| {
                    if nValues != nValueReferences {
                        return Err(format!("nValues {nValues} != nValueReferences {nValueReferences}: scalars only"));
                    }
                    let vrs = slice(valueReferences, nValueReferences, "valueReferences")?;
                    let vals = slice(values, nValues, "values")?;
                    let mut next = inst.values.clone();
                    for (&vr, &x) in vrs.iter().zip(vals) {
                        let i = variable(inst, vr, $ty)?;
                        let v = &inst.model.vars[i];
                        if !v.settable() {
                            return Err(format!("{} is an output and cannot be set", v.name));
                        }
                        if v.variability == "fixed" && inst.state == State::StepMode {
                            return Err(format!("{} is a fixed parameter", v.name));
                        }
                        next[i] = $from(x);
                    }
                    (inst.model.calculate)(&mut next);
                    inst.values = next;
                    Ok(())
                })
            }
        }
    };
}

get_set!(
    fmi3GetFloat64,
    fmi3SetFloat64,
    fmi3Float64,
    Ty::Float64,
    |v: Val| v.f(),
    Val::F
);
get_set!(
    fmi3GetInt32,
    fmi3SetInt32,
    fmi3Int32,
    Ty::Int32,
    |v: Val| match v {
        Val::I(i) => i,
        _ => 0,
    },
    Val::I
);
get_set!(
    fmi3GetBoolean,
    fmi3SetBoolean,
    fmi3Boolean,
    Ty::Boolean,
    |v: Val| match v {
        Val::B(b) => b as fmi3Boolean,
        _ => fmi3False,
    },
    |b: fmi3Boolean| Val::B(b != fmi3False)
);

// ---- FMU states: a boxed copy of the state, time and values ----

struct Saved {
    state: State,
    time: f64,
    values: Vec<Val>,
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: forwarded contract; FMUState checked.
    unsafe {
        entry(instance, "fmi3GetFMUState", |inst| {
            if FMUState.is_null() {
                return Err("FMUState is NULL".into());
            }
            let saved = Saved {
                state: inst.state,
                time: inst.time,
                values: inst.values.clone(),
            };
            if (*FMUState).is_null() {
                *FMUState = Box::into_raw(Box::new(saved)) as fmi3FMUState;
            } else {
                *(*FMUState as *mut Saved) = saved;
            }
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
) -> fmi3Status {
    // SAFETY: forwarded contract: a state of this instance.
    unsafe {
        entry(instance, "fmi3SetFMUState", |inst| {
            let saved = (FMUState as *const Saved)
                .as_ref()
                .ok_or("FMUState is NULL")?;
            inst.state = saved.state;
            inst.time = saved.time;
            inst.values = saved.values.clone();
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: forwarded contract: a state of this instance, freed once.
    unsafe {
        entry(instance, "fmi3FreeFMUState", |_| {
            if !FMUState.is_null() && !(*FMUState).is_null() {
                drop(Box::from_raw(*FMUState as *mut Saved));
                *FMUState = ptr::null_mut();
            }
            Ok(())
        })
    }
}

fn serialize(model: &Model, saved: &Saved) -> Vec<u8> {
    let mut out = model.token.as_bytes()[..8].to_vec();
    out.push(saved.state as u8);
    out.extend(saved.time.to_le_bytes());
    for v in &saved.values {
        out.extend(v.f().to_le_bytes());
    }
    out
}

fn deserialize(model: &Model, bytes: &[u8]) -> Result<Saved, String> {
    let n = model.vars.len();
    if bytes.len() != 17 + 8 * n || bytes[..8] != model.token.as_bytes()[..8] {
        return Err(format!("not a serialized state of {}", model.id));
    }
    let state = match bytes[8] {
        1 => State::Instantiated,
        2 => State::InitializationMode,
        4 => State::StepMode,
        8 => State::Terminated,
        b => return Err(format!("bad state byte {b}")),
    };
    let f = |i: usize| f64::from_le_bytes(bytes[i..i + 8].try_into().unwrap_or_default());
    let start = model.start_values();
    let values = (0..n)
        .map(|i| match start[i] {
            Val::F(_) => Val::F(f(17 + 8 * i)),
            Val::I(_) => Val::I(f(17 + 8 * i) as i32),
            Val::B(_) => Val::B(f(17 + 8 * i) != 0.0),
        })
        .collect();
    Ok(Saved {
        state,
        time: f(9),
        values,
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        entry(instance, "fmi3SerializedFMUStateSize", |inst| {
            let saved = (FMUState as *const Saved)
                .as_ref()
                .ok_or("FMUState is NULL")?;
            if size.is_null() {
                return Err("size is NULL".into());
            }
            *size = serialize(inst.model, saved).len();
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    // SAFETY: forwarded contract; the buffer holds `size` bytes.
    unsafe {
        entry(instance, "fmi3SerializeFMUState", |inst| {
            let saved = (FMUState as *const Saved)
                .as_ref()
                .ok_or("FMUState is NULL")?;
            let bytes = serialize(inst.model, saved);
            if size != bytes.len() || serializedState.is_null() {
                return Err(format!("size {size} is not {}", bytes.len()));
            }
            ptr::copy_nonoverlapping(bytes.as_ptr(), serializedState, size);
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: forwarded contract; the buffer holds `size` bytes.
    unsafe {
        entry(instance, "fmi3DeserializeFMUState", |inst| {
            if FMUState.is_null() {
                return Err("FMUState is NULL".into());
            }
            let saved = deserialize(inst.model, slice(serializedState, size, "serializedState")?)?;
            *FMUState = Box::into_raw(Box::new(saved)) as fmi3FMUState;
            Ok(())
        })
    }
}

// ---- Everything else: exported, refused ----

macro_rules! refused {
    ($why:literal: $($name:ident($($arg:ident: $ty:ty),*);)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $name(instance: fmi3Instance, $($arg: $ty),*) -> fmi3Status {
            $(let _ = $arg;)*
            // SAFETY: forwarded contract.
            unsafe { entry(instance, stringify!($name), |_| Err($why.into())) }
        }
    )*};
}

type Vr = *const fmi3ValueReference;

refused! { "this FMU has no variables of this type":
    fmi3GetFloat32(v: Vr, n: usize, x: *mut fmi3Float32, m: usize);
    fmi3GetInt8(v: Vr, n: usize, x: *mut fmi3Int8, m: usize);
    fmi3GetUInt8(v: Vr, n: usize, x: *mut fmi3UInt8, m: usize);
    fmi3GetInt16(v: Vr, n: usize, x: *mut fmi3Int16, m: usize);
    fmi3GetUInt16(v: Vr, n: usize, x: *mut fmi3UInt16, m: usize);
    fmi3GetUInt32(v: Vr, n: usize, x: *mut fmi3UInt32, m: usize);
    fmi3GetInt64(v: Vr, n: usize, x: *mut fmi3Int64, m: usize);
    fmi3GetUInt64(v: Vr, n: usize, x: *mut fmi3UInt64, m: usize);
    fmi3GetString(v: Vr, n: usize, x: *mut fmi3String, m: usize);
    fmi3GetBinary(v: Vr, n: usize, s: *mut usize, x: *mut fmi3Binary, m: usize);
    fmi3SetFloat32(v: Vr, n: usize, x: *const fmi3Float32, m: usize);
    fmi3SetInt8(v: Vr, n: usize, x: *const fmi3Int8, m: usize);
    fmi3SetUInt8(v: Vr, n: usize, x: *const fmi3UInt8, m: usize);
    fmi3SetInt16(v: Vr, n: usize, x: *const fmi3Int16, m: usize);
    fmi3SetUInt16(v: Vr, n: usize, x: *const fmi3UInt16, m: usize);
    fmi3SetUInt32(v: Vr, n: usize, x: *const fmi3UInt32, m: usize);
    fmi3SetInt64(v: Vr, n: usize, x: *const fmi3Int64, m: usize);
    fmi3SetUInt64(v: Vr, n: usize, x: *const fmi3UInt64, m: usize);
    fmi3SetString(v: Vr, n: usize, x: *const fmi3String, m: usize);
    fmi3SetBinary(v: Vr, n: usize, s: *const usize, x: *const fmi3Binary, m: usize);
}

refused! { "this FMU has no clocks, event mode or configuration mode":
    fmi3GetClock(v: Vr, n: usize, x: *mut fmi3Clock);
    fmi3SetClock(v: Vr, n: usize, x: *const fmi3Clock);
    fmi3GetIntervalDecimal(v: Vr, n: usize, x: *mut fmi3Float64, q: *mut fmi3IntervalQualifier);
    fmi3GetIntervalFraction(v: Vr, n: usize, c: *mut fmi3UInt64, r: *mut fmi3UInt64, q: *mut fmi3IntervalQualifier);
    fmi3GetShiftDecimal(v: Vr, n: usize, x: *mut fmi3Float64);
    fmi3GetShiftFraction(v: Vr, n: usize, c: *mut fmi3UInt64, r: *mut fmi3UInt64);
    fmi3SetIntervalDecimal(v: Vr, n: usize, x: *const fmi3Float64);
    fmi3SetIntervalFraction(v: Vr, n: usize, c: *const fmi3UInt64, r: *const fmi3UInt64);
    fmi3SetShiftDecimal(v: Vr, n: usize, x: *const fmi3Float64);
    fmi3SetShiftFraction(v: Vr, n: usize, c: *const fmi3UInt64, r: *const fmi3UInt64);
    fmi3EnterEventMode();
    fmi3EnterStepMode();
    fmi3EvaluateDiscreteStates();
    fmi3UpdateDiscreteStates(a: *mut fmi3Boolean, b: *mut fmi3Boolean, c: *mut fmi3Boolean, d: *mut fmi3Boolean, e: *mut fmi3Boolean, t: *mut fmi3Float64);
    fmi3EnterConfigurationMode();
    fmi3ExitConfigurationMode();
}

refused! { "not provided by this FMU":
    fmi3GetNumberOfVariableDependencies(v: fmi3ValueReference, n: *mut usize);
    fmi3GetVariableDependencies(v: fmi3ValueReference, a: *mut usize, b: *mut fmi3ValueReference, c: *mut usize, d: *mut fmi3DependencyKind, n: usize);
    fmi3GetDirectionalDerivative(u: Vr, nu: usize, k: Vr, nk: usize, s: *const fmi3Float64, ns: usize, r: *mut fmi3Float64, nr: usize);
    fmi3GetAdjointDerivative(u: Vr, nu: usize, k: Vr, nk: usize, s: *const fmi3Float64, ns: usize, r: *mut fmi3Float64, nr: usize);
    fmi3GetOutputDerivatives(v: Vr, n: usize, o: *const fmi3Int32, x: *mut fmi3Float64, m: usize);
}

refused! { "this FMU implements co-simulation only":
    fmi3EnterContinuousTimeMode();
    fmi3CompletedIntegratorStep(a: fmi3Boolean, b: *mut fmi3Boolean, c: *mut fmi3Boolean);
    fmi3SetTime(t: fmi3Float64);
    fmi3SetContinuousStates(x: *const fmi3Float64, n: usize);
    fmi3GetContinuousStateDerivatives(x: *mut fmi3Float64, n: usize);
    fmi3GetEventIndicators(x: *mut fmi3Float64, n: usize);
    fmi3GetContinuousStates(x: *mut fmi3Float64, n: usize);
    fmi3GetNominalsOfContinuousStates(x: *mut fmi3Float64, n: usize);
    fmi3GetNumberOfEventIndicators(n: *mut usize);
    fmi3GetNumberOfContinuousStates(n: *mut usize);
    fmi3ActivateModelPartition(c: fmi3ValueReference, t: fmi3Float64);
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    _instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    _loggingOn: fmi3Boolean,
    _instanceEnvironment: fmi3InstanceEnvironment,
    _logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    ptr::null_mut()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    _instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    _loggingOn: fmi3Boolean,
    _instanceEnvironment: fmi3InstanceEnvironment,
    _logMessage: fmi3LogMessageCallback,
    _clockUpdate: fmi3ClockUpdateCallback,
    _lockPreemption: fmi3LockPreemptionCallback,
    _unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    ptr::null_mut()
}
