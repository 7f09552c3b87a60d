//! The exported FMI 3.0 functions, with their plain names (`fmi3InstantiateCoSimulation`,
//! ...): the 62 of the common and co-simulation interfaces, and, refusing, the 13 of model
//! exchange and scheduled execution (fmpy 0.3.32 resolves every fmi3 symbol of the header
//! when it loads an FMI 3.0 binary, whatever interface it uses).
//!
//! Each export runs in the frame of the FMI 2.0 layer (`fmi2::ffi::guarded`): panics caught,
//! NULL instance refused, the call checked against the FMI 3.0 table ([`Call3::allowed`]) and
//! an illegal call logged naming it and the state, C arrays turned into slices, every
//! refusal logged with the call's name and answered with fmi3Error. The instance behind the
//! handle is the FMI 2.0 layer's: the same variables, controller and FMU states.
//!
//! # Safety
//! These are C entry points. The importer must pass, as the FMI 3.0 standard requires, an
//! instance returned by [`fmi3InstantiateCoSimulation`] and not yet freed (or NULL, which is
//! refused), arrays of at least the given length, NUL-terminated strings, and FMU states of
//! this instance. Calls on one instance must not overlap; different instances are independent.
#![allow(non_snake_case, clippy::missing_safety_doc)]
use super::machine::Call3;
use super::time_vr;
use crate::fmi2::config::max_vehicles_for_path;
use crate::fmi2::exports::table_for_guid;
use crate::fmi2::exports_cs::{own_snapshot, place, serialized};
use crate::fmi2::ffi::{c_string, guarded, in_slice, out_slice};
use crate::fmi2::instance::{CallResult, Instance};
use crate::fmi2::logger::Logger;
use crate::fmi2::snapshot::Snapshot;
use crate::fmi2::variables::{Value, VarType};
use fmi::fmi2Status;
use fmi::fmi3::*;
use std::ffi::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

fn status(s: fmi2Status) -> fmi3Status {
    fmi3Status(s.0)
}

/// The frame: [`guarded`] with the FMI 3.0 call table.
fn run(c: fmi3Instance, call: Call3, body: impl FnOnce(&mut Instance) -> CallResult) -> fmi3Status {
    status(guarded(c, call, body))
}

impl crate::fmi2::ffi::Gate for Call3 {
    fn name(self) -> &'static str {
        Call3::name(self)
    }
    fn is_allowed_in(self, state: super::machine::MachineState) -> bool {
        Call3::is_allowed_in(self, state)
    }
    fn allowed_state_names(self) -> Vec<&'static str> {
        Call3::allowed_state_names(self)
    }
    fn state_name(state: super::machine::MachineState) -> &'static str {
        super::machine::state_name(state)
    }
    const RECOVERY: &'static str = "fmi3Reset, fmi3SetFMUState or fmi3FreeInstance";
}

// ---- Version, logging, life cycle ----

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    run(instance, Call3::SetDebugLogging, |inst| {
        // SAFETY: `categories` holds nCategories strings.
        let pointers = unsafe { in_slice(categories, nCategories, "categories[]")? };
        let mut names = Vec::with_capacity(pointers.len());
        for (i, &p) in pointers.iter().enumerate() {
            // SAFETY: each entry is NULL or NUL-terminated.
            names.push(unsafe { c_string(p) }.ok_or(format!("categories[{i}] is NULL"))?);
        }
        inst.log.set_debug_logging(loggingOn != fmi3False, &names)?;
        Ok(fmi2Status::OK)
    })
}

/// Event mode and early return are refused (the FMU declares neither); intermediate
/// variables cannot be required (it provides no intermediate update).
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    earlyReturnAllowed: fmi3Boolean,
    _requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _intermediateUpdate: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the string arguments are NULL or NUL-terminated.
        let (name, token, path) = unsafe {
            (
                c_string(instanceName),
                c_string(instantiationToken),
                c_string(resourcePath),
            )
        };
        let log = Logger::fmi3(
            logMessage,
            instanceEnvironment,
            name.as_deref().unwrap_or(""),
            loggingOn != fmi3False,
        );
        let made = (|| {
            if name.is_none() {
                return Err("instanceName is NULL".to_string());
            }
            if eventModeUsed != fmi3False {
                return Err("eventModeUsed = true refused: this FMU has no event mode (hasEventMode=\"false\")".into());
            }
            if earlyReturnAllowed != fmi3False {
                return Err("earlyReturnAllowed = true refused: this FMU never returns early (mightReturnEarlyFromDoStep=\"false\")".into());
            }
            if nRequiredIntermediateVariables != 0 {
                return Err(format!("{nRequiredIntermediateVariables} required intermediate variables refused: this FMU provides no intermediate update"));
            }
            let (max_vehicles, source) = max_vehicles_for_path(path.as_deref())?;
            let token = token.ok_or("instantiationToken is NULL")?;
            table_for_guid(
                &log,
                "fmi3InstantiateCoSimulation",
                "instantiationToken",
                &token,
                max_vehicles,
                source,
            )
        })();
        match made {
            Ok(table) => Box::into_raw(Box::new(Instance::new(log, table))) as fmi3Instance,
            Err(message) => {
                log.error(&format!("fmi3InstantiateCoSimulation: {message}"));
                ptr::null_mut()
            }
        }
    }))
    .unwrap_or(ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    // SAFETY: the FMI 2.0 layer frees the same instance type.
    unsafe { crate::fmi2::fmi2FreeInstance(instance) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: fmi3Instance,
    _toleranceDefined: fmi3Boolean,
    _tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    run(instance, Call3::EnterInitializationMode, |inst| {
        inst.setup_experiment(
            startTime,
            (stopTimeDefined != fmi3False).then_some(stopTime),
        )?;
        inst.enter_initialization_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    run(
        instance,
        Call3::ExitInitializationMode,
        Instance::exit_initialization_mode,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status {
    run(instance, Call3::EnterEventMode, |_| {
        Err("this FMU has no event mode".into())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    run(instance, Call3::Terminate, Instance::terminate)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    run(instance, Call3::Reset, Instance::reset)
}

// ---- Getters and setters ----

/// The value references as a slice, with the check that `nValues` equals their number (this
/// FMU has no arrays: one value per reference).
///
/// # Safety
/// A non-null `vr` points to `nvr` value references.
unsafe fn refs<'a>(
    vr: *const fmi3ValueReference,
    nvr: usize,
    n_values: usize,
) -> CallResult<&'a [u32]> {
    if n_values != nvr {
        return Err(format!(
            "nValues = {n_values} for {nvr} value references: this FMU has scalar variables only"
        ));
    }
    // SAFETY: by the caller's contract.
    unsafe { in_slice(vr, nvr, "valueReferences[]") }
}

/// The values of `vrs`, all of type `ty`; the independent variable `time` reads the current
/// communication point.
fn get_values(inst: &Instance, vrs: &[u32], ty: VarType) -> CallResult<Vec<Value>> {
    let time = time_vr(&inst.table);
    if ty == VarType::Real && vrs.contains(&time) {
        return vrs
            .iter()
            .map(|&vr| {
                if vr == time {
                    Ok(Value::Real(inst.time))
                } else {
                    inst.get_values(&[vr], ty).map(|v| v[0])
                }
            })
            .collect();
    }
    inst.get_values(vrs, ty).map_err(|e| rename_types(&e))
}

/// The FMI 2.0 layer's messages name fmi2 types and calls; say them in FMI 3.0's words.
fn rename_types(message: &str) -> String {
    message
        .replace("fmi2GetReal/fmi2SetReal", "fmi3GetFloat64/fmi3SetFloat64")
        .replace("fmi2GetInteger/fmi2SetInteger", "fmi3GetInt32/fmi3SetInt32")
        .replace(
            "fmi2GetBoolean/fmi2SetBoolean",
            "fmi3GetBoolean/fmi3SetBoolean",
        )
        .replace("a Real variable", "a Float64 variable")
        .replace("a Integer variable", "an Int32 variable")
        .replace("not a Real", "not a Float64")
        .replace("not a Integer", "not an Int32")
}

fn set_values(inst: &mut Instance, vrs: &[u32], values: Vec<Value>) -> CallResult {
    if let Some(v) = vrs.iter().find(|&&vr| vr == time_vr(&inst.table)) {
        return Err(format!(
            "value reference {v} is time, the independent variable, and cannot be set"
        ));
    }
    inst.set_values(vrs, &values).map_err(|e| rename_types(&e))
}

/// The getter and the setter of one of the three types this FMU has variables of.
macro_rules! typed {
    ($get:ident, $set:ident, $t:ty, $ty:expr, $call_get:expr, $call_set:expr, $to:expr, $from:expr) => {
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *mut $t,
            nValues: usize,
        ) -> fmi3Status {
            run(instance, $call_get, |inst| {
                // SAFETY: the arrays hold nValueReferences and nValues elements.
                let (vrs, out) = unsafe {
                    (
                        refs(valueReferences, nValueReferences, nValues)?,
                        out_slice(values, nValues, "values[]")?,
                    )
                };
                for (o, v) in out.iter_mut().zip(get_values(inst, vrs, $ty)?) {
                    *o = $to(v);
                }
                Ok(fmi2Status::OK)
            })
        }

        #[no_mangle]
        pub unsafe extern "C" fn $set(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *const $t,
            nValues: usize,
        ) -> fmi3Status {
            run(instance, $call_set, |inst| {
                // SAFETY: the arrays hold nValueReferences and nValues elements.
                let (vrs, vals) = unsafe {
                    (
                        refs(valueReferences, nValueReferences, nValues)?,
                        in_slice(values, nValues, "values[]")?,
                    )
                };
                set_values(inst, vrs, vals.iter().map(|&x| $from(x)).collect())
            })
        }
    };
}

typed!(
    fmi3GetFloat64,
    fmi3SetFloat64,
    fmi3Float64,
    VarType::Real,
    Call3::GetFloat64,
    Call3::SetFloat64,
    |v| match v {
        Value::Real(x) => x,
        _ => f64::NAN,
    },
    Value::Real
);
typed!(
    fmi3GetInt32,
    fmi3SetInt32,
    fmi3Int32,
    VarType::Integer,
    Call3::GetInt32,
    Call3::SetInt32,
    |v| match v {
        Value::Integer(i) => i,
        _ => 0,
    },
    Value::Integer
);
// Any non-zero byte is true.
typed!(
    fmi3GetBoolean,
    fmi3SetBoolean,
    fmi3Boolean,
    VarType::Boolean,
    Call3::GetBoolean,
    Call3::SetBoolean,
    |v| match v {
        Value::Boolean(b) => b as fmi3Boolean,
        _ => fmi3False,
    },
    |b: fmi3Boolean| Value::Boolean(b != fmi3False)
);

/// The refusal of a getter or setter of a type this FMU has no variables of.
fn no_such_type(
    inst: &Instance,
    type_name: &str,
    vrs: *const fmi3ValueReference,
    nvr: usize,
) -> CallResult {
    if nvr == 0 {
        return Ok(fmi2Status::OK);
    }
    // SAFETY: (the importer's contract) a non-null vrs holds nvr value references.
    let first = unsafe { in_slice(vrs, nvr, "valueReferences[]")? }[0];
    let what = if first == time_vr(&inst.table) {
        format!("value reference {first} is time, a Float64 variable")
    } else {
        match inst.table.get(first) {
            Some(v) => format!(
                "value reference {first} is {}, a {} variable",
                v.name,
                super::type_name(v.ty())
            ),
            None => format!("unknown value reference {first}"),
        }
    };
    Err(format!(
        "this FMU has no {type_name} variables (only Float64, Int32 and Boolean); {what}"
    ))
}

/// Getters and setters of the types this FMU has no variables of: every value reference is
/// refused, naming the variable it does belong to.
macro_rules! no_variables_of_type {
    ($($get:ident, $set:ident, $ty:ty, $name:literal;)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            _values: *mut $ty,
            _nValues: usize,
        ) -> fmi3Status {
            run(instance, Call3::GetOther(stringify!($get)), |inst| {
                no_such_type(inst, $name, valueReferences, nValueReferences)
            })
        }

        #[no_mangle]
        pub unsafe extern "C" fn $set(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            _values: *const $ty,
            _nValues: usize,
        ) -> fmi3Status {
            run(instance, Call3::SetOther(stringify!($set)), |inst| {
                no_such_type(inst, $name, valueReferences, nValueReferences)
            })
        }
    )*};
}

no_variables_of_type! {
    fmi3GetFloat32, fmi3SetFloat32, fmi3Float32, "Float32";
    fmi3GetInt8, fmi3SetInt8, fmi3Int8, "Int8";
    fmi3GetUInt8, fmi3SetUInt8, fmi3UInt8, "UInt8";
    fmi3GetInt16, fmi3SetInt16, fmi3Int16, "Int16";
    fmi3GetUInt16, fmi3SetUInt16, fmi3UInt16, "UInt16";
    fmi3GetUInt32, fmi3SetUInt32, fmi3UInt32, "UInt32";
    fmi3GetInt64, fmi3SetInt64, fmi3Int64, "Int64";
    fmi3GetUInt64, fmi3SetUInt64, fmi3UInt64, "UInt64";
    fmi3GetString, fmi3SetString, fmi3String, "String";
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    _valueSizes: *mut usize,
    _values: *mut fmi3Binary,
    _nValues: usize,
) -> fmi3Status {
    run(instance, Call3::GetOther("fmi3GetBinary"), |inst| {
        no_such_type(inst, "Binary", valueReferences, nValueReferences)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    _valueSizes: *const usize,
    _values: *const fmi3Binary,
    _nValues: usize,
) -> fmi3Status {
    run(instance, Call3::SetOther("fmi3SetBinary"), |inst| {
        no_such_type(inst, "Binary", valueReferences, nValueReferences)
    })
}

const NO_CLOCKS: &str = "this FMU has no clocks";

#[no_mangle]
pub unsafe extern "C" fn fmi3GetClock(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _values: *mut fmi3Clock,
) -> fmi3Status {
    run(instance, Call3::GetClock, |_| Err(NO_CLOCKS.into()))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetClock(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _values: *const fmi3Clock,
) -> fmi3Status {
    run(instance, Call3::SetClock, |_| Err(NO_CLOCKS.into()))
}

// ---- Dependencies and derivatives: not provided ----

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    instance: fmi3Instance,
    _valueReference: fmi3ValueReference,
    _nDependencies: *mut usize,
) -> fmi3Status {
    run(instance, Call3::GetNumberOfVariableDependencies, |_| {
        Err("not provided by this FMU (its ModelStructure declares no dependencies)".into())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    instance: fmi3Instance,
    _dependent: fmi3ValueReference,
    _elementIndicesOfDependent: *mut usize,
    _independents: *mut fmi3ValueReference,
    _elementIndicesOfIndependents: *mut usize,
    _dependencyKinds: *mut fmi3DependencyKind,
    _nDependencies: usize,
) -> fmi3Status {
    run(instance, Call3::GetVariableDependencies, |_| {
        Err("not provided by this FMU (its ModelStructure declares no dependencies)".into())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    instance: fmi3Instance,
    _unknowns: *const fmi3ValueReference,
    _nUnknowns: usize,
    _knowns: *const fmi3ValueReference,
    _nKnowns: usize,
    _seed: *const fmi3Float64,
    _nSeed: usize,
    _sensitivity: *mut fmi3Float64,
    _nSensitivity: usize,
) -> fmi3Status {
    run(instance, Call3::GetDirectionalDerivative, |_| {
        Err("not provided by this FMU (providesDirectionalDerivatives=\"false\")".into())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    instance: fmi3Instance,
    _unknowns: *const fmi3ValueReference,
    _nUnknowns: usize,
    _knowns: *const fmi3ValueReference,
    _nKnowns: usize,
    _seed: *const fmi3Float64,
    _nSeed: usize,
    _sensitivity: *mut fmi3Float64,
    _nSensitivity: usize,
) -> fmi3Status {
    run(instance, Call3::GetAdjointDerivative, |_| {
        Err("not provided by this FMU (providesAdjointDerivatives=\"false\")".into())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetOutputDerivatives(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _orders: *const fmi3Int32,
    _values: *mut fmi3Float64,
    _nValues: usize,
) -> fmi3Status {
    run(instance, Call3::GetOutputDerivatives, |_| {
        Err("not provided by this FMU (maxOutputDerivativeOrder=\"0\")".into())
    })
}

// ---- Configuration mode, clocks, event mode: never entered ----

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    run(instance, Call3::EnterConfigurationMode, |_| {
        Err("this FMU has no structural parameters".into())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ExitConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    run(instance, Call3::ExitConfigurationMode, |_| {
        Err("this FMU has no structural parameters".into())
    })
}

/// The clock interval and shift functions: this FMU has no clocks.
macro_rules! no_clock_timing {
    ($($name:ident($($arg:ident: $ty:ty),*);)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $name(instance: fmi3Instance, $($arg: $ty),*) -> fmi3Status {
            $(let _ = $arg;)*
            run(instance, Call3::ClockTiming(stringify!($name)), |_| Err(NO_CLOCKS.into()))
        }
    )*};
}

no_clock_timing! {
    fmi3GetIntervalDecimal(vrs: *const fmi3ValueReference, n: usize, intervals: *mut fmi3Float64, qualifiers: *mut fmi3IntervalQualifier);
    fmi3GetIntervalFraction(vrs: *const fmi3ValueReference, n: usize, counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64, qualifiers: *mut fmi3IntervalQualifier);
    fmi3GetShiftDecimal(vrs: *const fmi3ValueReference, n: usize, shifts: *mut fmi3Float64);
    fmi3GetShiftFraction(vrs: *const fmi3ValueReference, n: usize, counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64);
    fmi3SetIntervalDecimal(vrs: *const fmi3ValueReference, n: usize, intervals: *const fmi3Float64);
    fmi3SetIntervalFraction(vrs: *const fmi3ValueReference, n: usize, counters: *const fmi3UInt64, resolutions: *const fmi3UInt64);
    fmi3SetShiftDecimal(vrs: *const fmi3ValueReference, n: usize, shifts: *const fmi3Float64);
    fmi3SetShiftFraction(vrs: *const fmi3ValueReference, n: usize, counters: *const fmi3UInt64, resolutions: *const fmi3UInt64);
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(instance: fmi3Instance) -> fmi3Status {
    run(instance, Call3::EvaluateDiscreteStates, |_| {
        Err("this FMU has no event mode".into())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    instance: fmi3Instance,
    _discreteStatesNeedUpdate: *mut fmi3Boolean,
    _terminateSimulation: *mut fmi3Boolean,
    _nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
    _valuesOfContinuousStatesChanged: *mut fmi3Boolean,
    _nextEventTimeDefined: *mut fmi3Boolean,
    _nextEventTime: *mut fmi3Float64,
) -> fmi3Status {
    run(instance, Call3::UpdateDiscreteStates, |_| {
        Err("this FMU has no event mode".into())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterStepMode(instance: fmi3Instance) -> fmi3Status {
    run(instance, Call3::EnterStepMode, |_| {
        Err("this FMU has no event mode: fmi3ExitInitializationMode leads to Step Mode".into())
    })
}

// ---- FMU states ----

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    run(instance, Call3::GetFMUState, |inst| {
        if FMUState.is_null() {
            return Err("FMUState (the pointer to fill) is NULL".into());
        }
        let snapshot = inst.snapshot();
        // SAFETY: non-null pointer to the importer's fmi3FMUState.
        unsafe { place(inst, FMUState, snapshot) }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
) -> fmi3Status {
    run(instance, Call3::SetFMUState, |inst| {
        let snapshot = own_snapshot(inst, FMUState)?;
        // SAFETY: a live Box<Snapshot> of this instance; cloned before the instance changes.
        let snapshot = unsafe { (*snapshot).clone() };
        inst.restore(&snapshot);
        Ok(fmi2Status::OK)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    run(instance, Call3::FreeFMUState, |inst| {
        if FMUState.is_null() {
            return Err("FMUState (the pointer to the state) is NULL".into());
        }
        // SAFETY: non-null pointer to the importer's fmi3FMUState.
        let state = unsafe { *FMUState };
        if state.is_null() {
            return Ok(fmi2Status::OK);
        }
        let snapshot = own_snapshot(inst, state)?;
        inst.snapshots.remove(&(state as usize));
        // SAFETY: a live Box<Snapshot> of this instance, now removed from the set: freed once.
        drop(unsafe { Box::from_raw(snapshot) });
        // SAFETY: as above.
        unsafe { *FMUState = ptr::null_mut() };
        Ok(fmi2Status::OK)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    run(instance, Call3::SerializedFMUStateSize, |inst| {
        if size.is_null() {
            return Err("size is NULL".into());
        }
        let bytes = serialized(inst, FMUState)?;
        // SAFETY: non-null pointer to the importer's size_t.
        unsafe { *size = bytes.len() };
        Ok(fmi2Status::OK)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    run(instance, Call3::SerializeFMUState, |inst| {
        let bytes = serialized(inst, FMUState)?;
        if size != bytes.len() {
            return Err(format!(
                "size = {size} is not the serialized size {} (see fmi3SerializedFMUStateSize)",
                bytes.len()
            ));
        }
        // SAFETY: the importer's buffer holds `size` bytes.
        let out = unsafe { out_slice(serializedState, size, "serializedState[]")? };
        out.copy_from_slice(&bytes);
        Ok(fmi2Status::OK)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    run(instance, Call3::DeserializeFMUState, |inst| {
        if FMUState.is_null() {
            return Err("FMUState (the pointer to fill) is NULL".into());
        }
        // SAFETY: the importer's buffer holds `size` bytes.
        let bytes = unsafe { in_slice(serializedState, size, "serializedState[]")? };
        let snapshot = Snapshot::deserialize(bytes, &inst.table)
            .map_err(|e| format!("serialized state refused: {e}"))?;
        // SAFETY: non-null pointer to the importer's fmi3FMUState.
        unsafe { place(inst, FMUState, snapshot) }
    })
}

// ---- Co-simulation ----

/// Never an event, a termination request or an early return: the three flags are false and
/// `lastSuccessfulTime` is the end of the step.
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
    run(instance, Call3::DoStep, |inst| {
        for (p, name) in [
            (eventHandlingNeeded, "eventHandlingNeeded"),
            (terminateSimulation, "terminateSimulation"),
            (earlyReturn, "earlyReturn"),
        ] {
            if p.is_null() {
                return Err(format!("{name} is NULL"));
            }
        }
        if lastSuccessfulTime.is_null() {
            return Err("lastSuccessfulTime is NULL".into());
        }
        let result = inst.do_step(currentCommunicationPoint, communicationStepSize);
        // SAFETY: the four pointers are non-null (checked) and point to the importer's values.
        unsafe {
            *eventHandlingNeeded = fmi3False;
            *terminateSimulation = fmi3False;
            *earlyReturn = fmi3False;
            *lastSuccessfulTime = inst.time;
        }
        result
    })
}

// ---- Model exchange and scheduled execution: not implemented, exported refusing ----

const CO_SIMULATION_ONLY: &str =
    "this FMU implements co-simulation only (no <ModelExchange> or <ScheduledExecution> element)";

/// Log through `log_message` (it may be NULL) that the interface is not implemented.
///
/// # Safety
/// `log_message` is NULL or the importer's callback, `name` NULL or NUL-terminated.
unsafe fn refuse_instantiation(
    call: &str,
    name: fmi3String,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    logging_on: fmi3Boolean,
) -> fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: NULL or NUL-terminated by the caller's contract.
        let name = unsafe { c_string(name) }.unwrap_or_default();
        Logger::fmi3(log_message, environment, &name, logging_on != fmi3False)
            .error(&format!("{call}: {CO_SIMULATION_ONLY}"));
    }));
    ptr::null_mut()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    // SAFETY: the importer's arguments, as the standard requires them.
    unsafe {
        refuse_instantiation(
            "fmi3InstantiateModelExchange",
            instanceName,
            instanceEnvironment,
            logMessage,
            loggingOn,
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _clockUpdate: fmi3ClockUpdateCallback,
    _lockPreemption: fmi3LockPreemptionCallback,
    _unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    // SAFETY: the importer's arguments, as the standard requires them.
    unsafe {
        refuse_instantiation(
            "fmi3InstantiateScheduledExecution",
            instanceName,
            instanceEnvironment,
            logMessage,
            loggingOn,
        )
    }
}

/// The functions of model exchange and scheduled execution that take an instance: refused
/// on this FMU's (co-simulation) instances.
macro_rules! other_interface {
    ($($name:ident($($arg:ident: $ty:ty),*);)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $name(instance: fmi3Instance, $($arg: $ty),*) -> fmi3Status {
            $(let _ = $arg;)*
            run(instance, Call3::OtherInterface(stringify!($name)), |_| {
                Err(CO_SIMULATION_ONLY.into())
            })
        }
    )*};
}

other_interface! {
    fmi3EnterContinuousTimeMode();
    fmi3CompletedIntegratorStep(no_set_prior: fmi3Boolean, enter_event_mode: *mut fmi3Boolean, terminate: *mut fmi3Boolean);
    fmi3SetTime(time: fmi3Float64);
    fmi3SetContinuousStates(states: *const fmi3Float64, n: usize);
    fmi3GetContinuousStateDerivatives(derivatives: *mut fmi3Float64, n: usize);
    fmi3GetEventIndicators(indicators: *mut fmi3Float64, n: usize);
    fmi3GetContinuousStates(states: *mut fmi3Float64, n: usize);
    fmi3GetNominalsOfContinuousStates(nominals: *mut fmi3Float64, n: usize);
    fmi3GetNumberOfEventIndicators(n: *mut usize);
    fmi3GetNumberOfContinuousStates(n: *mut usize);
    fmi3ActivateModelPartition(clock: fmi3ValueReference, time: fmi3Float64);
}
