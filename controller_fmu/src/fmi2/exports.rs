//! The 34 exported FMI 2.0 co-simulation functions, with their plain names.
//!
//! Each export: catches panics (a panic unwinding into the host would abort it), returns
//! fmi2Error for a NULL instance, checks the call against the state machine's table
//! ([`Call::allowed`]) and logs an illegal call naming it, turns C arrays into slices
//! (NULL with a non-zero length is refused), and logs every refusal with the call's name.
//! No function returns fmi2Discard or fmi2Pending.
//!
//! # Safety
//! These are C entry points. The importer must pass, as the FMI 2.0 standard requires, an
//! instance returned by [`fmi2Instantiate`] and not yet freed (or NULL, which is refused),
//! arrays of at least the given length, NUL-terminated strings, and FMU states of this
//! instance. The functions are not reentrant for one instance (the standard does not allow
//! concurrent calls on one instance); different instances are independent.
#![allow(non_snake_case)]
use super::config::{max_vehicles_for, ConfigSource};
use super::ffi::{c_string, in_slice, out_slice, run};
use super::instance::{CallResult, Instance};
use super::logger::Logger;
use super::machine::Call;
use super::snapshot::Snapshot;
use super::variables::{Value, VarType, VariableTable};
use fmi::*;
use std::ffi::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

// ---- Platform and version ----

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

// ---- Instance life cycle ----

/// # Safety
/// See the module documentation; `functions` is read only during this call.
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
    catch_unwind(AssertUnwindSafe(|| {
        if functions.is_null() {
            return ptr::null_mut();
        }
        // SAFETY: non-null; the struct is copied because the pointer is valid only now.
        let callbacks = unsafe { *functions };
        // SAFETY: the string arguments are NULL or NUL-terminated.
        let (name, guid, location) = unsafe {
            (
                c_string(instanceName),
                c_string(fmuGUID),
                c_string(fmuResourceLocation),
            )
        };
        let log = Logger::new(&callbacks, name.as_deref().unwrap_or(""), loggingOn != 0);
        match instantiate(&log, name, fmuType, guid, location.as_deref()) {
            Ok(table) => Box::into_raw(Box::new(Instance::new(log, table))) as fmi2Component,
            Err(message) => {
                log.error(&format!("fmi2Instantiate: {message}"));
                ptr::null_mut()
            }
        }
    }))
    .unwrap_or(ptr::null_mut())
}

fn instantiate(
    log: &Logger,
    name: Option<String>,
    fmu_type: fmi2Type,
    guid: Option<String>,
    location: Option<&str>,
) -> Result<VariableTable, String> {
    if name.is_none() {
        return Err("instanceName is NULL".into());
    }
    if fmu_type != fmi2Type::CoSimulation {
        return Err(format!(
            "fmuType = {} refused: this FMU implements co-simulation only (fmi2CoSimulation = 1)",
            fmu_type.0
        ));
    }
    let (max_vehicles, source) = max_vehicles_for(location)?;
    let guid = guid.ok_or("fmuGUID is NULL")?;
    table_for_guid(log, "fmi2Instantiate", "GUID", &guid, max_vehicles, source)
}

/// The variable table for `max_vehicles`, if `guid` (called `what` in the message) is its
/// GUID: the check that the model description, the binary and `resources/config.txt`
/// belong together. Shared by fmi2Instantiate and fmi3InstantiateCoSimulation.
pub(crate) fn table_for_guid(
    log: &Logger,
    call: &str,
    what: &str,
    guid: &str,
    max_vehicles: usize,
    source: ConfigSource,
) -> Result<VariableTable, String> {
    let source = match source {
        ConfigSource::NoResourceLocation => "no resource location: default".to_string(),
        ConfigSource::Missing(p) => format!("{} not found: default", p.display()),
        ConfigSource::File(p) => p.display().to_string(),
    };
    let table = VariableTable::new(max_vehicles)?;
    if guid != table.guid() {
        return Err(format!(
            "{what} {guid} does not match {} of this binary for groups of up to {max_vehicles} \
             vehicles (group size from {source}); the modelDescription.xml and the binary or \
             resources/config.txt do not belong together",
            table.guid()
        ));
    }
    log.event(&format!(
        "{call}: groups of up to {max_vehicles} vehicles ({source})"
    ));
    Ok(table)
}

/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    run(c, Call::FreeInstance, |_| Ok(fmi2Status::OK));
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: a live instance from fmi2Instantiate, freed exactly once (importer's contract).
        let instance = unsafe { Box::from_raw(c as *mut Instance) };
        for address in &instance.snapshots {
            // SAFETY: every address in `snapshots` is a Box<Snapshot> handed out and not freed.
            drop(unsafe { Box::from_raw(*address as *mut Snapshot) });
        }
    }));
}

/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    run(c, Call::SetDebugLogging, |inst| {
        // SAFETY: `categories` holds nCategories strings.
        let pointers = unsafe { in_slice(categories, nCategories, "categories[]")? };
        let mut names = Vec::with_capacity(pointers.len());
        for (i, &p) in pointers.iter().enumerate() {
            // SAFETY: each entry is NULL or NUL-terminated.
            names.push(unsafe { c_string(p) }.ok_or(format!("categories[{i}] is NULL"))?);
        }
        inst.log.set_debug_logging(loggingOn != 0, &names)?;
        Ok(fmi2Status::OK)
    })
}

/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _toleranceDefined: fmi2Boolean,
    _tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    run(c, Call::SetupExperiment, |inst| {
        inst.setup_experiment(startTime, (stopTimeDefined != 0).then_some(stopTime))
    })
}

/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    run(
        c,
        Call::EnterInitializationMode,
        Instance::enter_initialization_mode,
    )
}

/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    run(
        c,
        Call::ExitInitializationMode,
        Instance::exit_initialization_mode,
    )
}

/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    run(c, Call::Terminate, Instance::terminate)
}

/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    run(c, Call::Reset, Instance::reset)
}

// ---- Getters and setters ----

fn get<T>(
    inst: &Instance,
    vrs: &[fmi2ValueReference],
    out: &mut [T],
    ty: VarType,
    convert: impl Fn(Value) -> T,
) -> CallResult {
    for (slot, value) in out.iter_mut().zip(inst.get_values(vrs, ty)?) {
        *slot = convert(value);
    }
    Ok(fmi2Status::OK)
}

fn as_real(v: Value) -> f64 {
    match v {
        Value::Real(x) => x,
        _ => f64::NAN,
    }
}

fn as_integer(v: Value) -> i32 {
    match v {
        Value::Integer(i) => i,
        _ => 0,
    }
}

fn as_boolean(v: Value) -> fmi2Boolean {
    match v {
        Value::Boolean(b) => b as fmi2Boolean,
        _ => fmi2False,
    }
}

/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    run(c, Call::GetReal, |inst| {
        // SAFETY: both arrays hold nvr elements.
        let (vrs, out) = unsafe {
            (
                in_slice(vr, nvr, "vr[]")?,
                out_slice(value, nvr, "value[]")?,
            )
        };
        get(inst, vrs, out, VarType::Real, as_real)
    })
}

/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    run(c, Call::GetInteger, |inst| {
        // SAFETY: both arrays hold nvr elements.
        let (vrs, out) = unsafe {
            (
                in_slice(vr, nvr, "vr[]")?,
                out_slice(value, nvr, "value[]")?,
            )
        };
        get(inst, vrs, out, VarType::Integer, as_integer)
    })
}

/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    run(c, Call::GetBoolean, |inst| {
        // SAFETY: both arrays hold nvr elements.
        let (vrs, out) = unsafe {
            (
                in_slice(vr, nvr, "vr[]")?,
                out_slice(value, nvr, "value[]")?,
            )
        };
        get(inst, vrs, out, VarType::Boolean, as_boolean)
    })
}

/// This FMU has no String variables: every value reference is refused.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    run(c, Call::GetString, |inst| {
        // SAFETY: both arrays hold nvr elements.
        let (vrs, _) = unsafe {
            (
                in_slice(vr, nvr, "vr[]")?,
                out_slice(value, nvr, "value[]")?,
            )
        };
        string_refused(inst, vrs)
    })
}

fn string_refused(inst: &Instance, vrs: &[fmi2ValueReference]) -> CallResult {
    let Some(&vr) = vrs.first() else {
        return Ok(fmi2Status::OK);
    };
    let what = match inst.table.get(vr) {
        Some(v) => format!(
            "value reference {vr} is {}, a {} variable",
            v.name,
            v.ty().name()
        ),
        None => format!("unknown value reference {vr}"),
    };
    Err(format!("this FMU has no String variables; {what}"))
}

fn set(inst: &mut Instance, vrs: &[fmi2ValueReference], values: Vec<Value>) -> CallResult {
    inst.set_values(vrs, &values)
}

/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    run(c, Call::SetReal, |inst| {
        // SAFETY: both arrays hold nvr elements.
        let (vrs, vals) = unsafe { (in_slice(vr, nvr, "vr[]")?, in_slice(value, nvr, "value[]")?) };
        set(inst, vrs, vals.iter().map(|&x| Value::Real(x)).collect())
    })
}

/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    run(c, Call::SetInteger, |inst| {
        // SAFETY: both arrays hold nvr elements.
        let (vrs, vals) = unsafe { (in_slice(vr, nvr, "vr[]")?, in_slice(value, nvr, "value[]")?) };
        set(inst, vrs, vals.iter().map(|&i| Value::Integer(i)).collect())
    })
}

/// Any non-zero fmi2Boolean is true.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    run(c, Call::SetBoolean, |inst| {
        // SAFETY: both arrays hold nvr elements.
        let (vrs, vals) = unsafe { (in_slice(vr, nvr, "vr[]")?, in_slice(value, nvr, "value[]")?) };
        set(
            inst,
            vrs,
            vals.iter().map(|&b| Value::Boolean(b != 0)).collect(),
        )
    })
}

/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    run(c, Call::SetString, |inst| {
        // SAFETY: both arrays hold nvr elements.
        let (vrs, _) = unsafe { (in_slice(vr, nvr, "vr[]")?, in_slice(value, nvr, "value[]")?) };
        string_refused(inst, vrs)
    })
}
