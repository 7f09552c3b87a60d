//! The bodies of the 34 FMI 2.0 co-simulation functions, generic over the model.
//! [`crate::export_fmi2!`] wraps each in an `extern "C"` function with its plain name.
//!
//! Each body: catches panics (a panic unwinding into the host would abort it), returns
//! fmi2Error for a NULL instance, checks the call against the state machine's table
//! ([`Call::allowed`]) and logs an illegal call naming it, turns C arrays into slices (NULL
//! with a non-zero length is refused), and logs every refusal with the call's name.
//!
//! # Safety
//! These back C entry points. The importer must pass, as the FMI 2.0 standard requires, an
//! instance returned by [`instantiate`] and not yet freed (or NULL, which is refused), arrays
//! of at least the given length, NUL-terminated strings, and FMU states of this instance. The
//! functions are not reentrant for one instance (the standard does not allow concurrent calls
//! on one instance); different instances are independent.
//!
//! Each public function is the body of the export of its name (`get_real` of
//! `fmi2GetReal`), documented by the standard; only the helpers say more.
#![allow(missing_docs)]
#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
use crate::guard::{c_str, c_string, in_slice, out_slice};
use crate::instance::{configured, CallResult, Configured, Instance, Version};
use crate::logger::Logger;
use crate::machine::Call;
use crate::model::{Model, Value, VarType};
use crate::resources::resource_dir;
use crate::state;
use fmi::*;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

// ---- Instance life cycle ----

pub unsafe fn instantiate<M: Model>(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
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
        match configure::<M>(&log, name, fmuType, guid, location.as_deref()) {
            Ok((config, table)) => Box::into_raw(Box::new(Instance::<M>::new(
                Version::Fmi2,
                log,
                config,
                table,
            ))) as fmi2Component,
            Err(message) => {
                log.error(&format!("fmi2Instantiate: {message}"));
                ptr::null_mut()
            }
        }
    }))
    .unwrap_or(ptr::null_mut())
}

fn configure<M: Model>(
    log: &Logger,
    name: Option<String>,
    fmu_type: fmi2Type,
    guid: Option<String>,
    location: Option<&str>,
) -> crate::Result<Configured<M>> {
    if name.is_none() {
        return Err(crate::Error::Null("instanceName".into()));
    }
    if fmu_type != fmi2Type::CoSimulation {
        return Err(crate::Error::FmuType(fmu_type.0));
    }
    let resources = match location.filter(|u| !u.is_empty()) {
        None => None,
        Some(uri) => Some(resource_dir(uri)?),
    };
    let guid = guid.ok_or_else(|| crate::Error::Null("fmuGUID".into()))?;
    configured::<M>(log, "fmi2Instantiate", "GUID", &guid, resources.as_deref())
}

pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    run::<M>(c, Call::FreeInstance, |_| Ok(fmi2Status::OK));
    // SAFETY: forwarded contract.
    unsafe { crate::instance::free::<M>(c) }
}

/// The guard with the FMI 2.0 table.
#[inline]
fn run<M: Model>(
    c: fmi2Component,
    call: Call,
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi2Status {
    crate::guard::run::<M, Call>(c, call, body)
}

pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    run::<M>(c, Call::SetDebugLogging, |inst| {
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

pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    run::<M>(c, Call::SetupExperiment, |inst| {
        inst.setup_experiment(startTime, (stopTimeDefined != 0).then_some(stopTime))
    })
}

pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    run::<M>(
        c,
        Call::EnterInitializationMode,
        Instance::enter_initialization_mode,
    )
}

pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    run::<M>(
        c,
        Call::ExitInitializationMode,
        Instance::exit_initialization_mode,
    )
}

pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    run::<M>(c, Call::Terminate, Instance::terminate)
}

pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    run::<M>(c, Call::Reset, Instance::reset)
}

// ---- Getters and setters ----

#[inline]
pub unsafe fn get<M: Model, T>(
    c: fmi2Component,
    call: Call,
    ty: VarType,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T,
    convert: impl Fn(Value) -> T,
) -> fmi2Status {
    run::<M>(c, call, |inst| {
        // SAFETY: both arrays hold nvr elements.
        let (vrs, out) = unsafe {
            (
                in_slice(vr, nvr, "vr[]")?,
                out_slice(value, nvr, "value[]")?,
            )
        };
        inst.get_values(vrs, out, ty, None, convert)
    })
}

#[inline]
pub unsafe fn set<M: Model, T: Copy>(
    c: fmi2Component,
    call: Call,
    ty: VarType,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T,
    convert: impl Fn(T) -> Value,
) -> fmi2Status {
    run::<M>(c, call, |inst| {
        // SAFETY: both arrays hold nvr elements.
        let (vrs, vals) = unsafe { (in_slice(vr, nvr, "vr[]")?, in_slice(value, nvr, "value[]")?) };
        inst.set_values(vrs, ty, None, |i| convert(vals[i]))
    })
}

pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        get::<M, _>(
            c,
            Call::GetReal,
            VarType::Float64,
            vr,
            nvr,
            value,
            Value::as_f64,
        )
    }
}

pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        get::<M, _>(
            c,
            Call::GetInteger,
            VarType::Int32,
            vr,
            nvr,
            value,
            Value::as_i32,
        )
    }
}

pub unsafe fn get_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        get::<M, _>(c, Call::GetBoolean, VarType::Boolean, vr, nvr, value, |v| {
            v.as_bool() as fmi2Boolean
        })
    }
}

pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        set::<M, _>(
            c,
            Call::SetReal,
            VarType::Float64,
            vr,
            nvr,
            value,
            Value::Float64,
        )
    }
}

pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe {
        set::<M, _>(
            c,
            Call::SetInteger,
            VarType::Int32,
            vr,
            nvr,
            value,
            Value::Int32,
        )
    }
}

/// Any non-zero fmi2Boolean is true.
pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe {
        set::<M, _>(c, Call::SetBoolean, VarType::Boolean, vr, nvr, value, |b| {
            Value::Boolean(b != 0)
        })
    }
}

/// The texts of String variables: pointers into the model, valid until the next call on
/// the instance.
pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    run::<M>(c, Call::GetString, |inst| {
        // SAFETY: both arrays hold nvr elements.
        let (vrs, out) = unsafe {
            (
                in_slice(vr, nvr, "vr[]")?,
                out_slice(value, nvr, "value[]")?,
            )
        };
        inst.get_strings(vrs, out)
    })
}

/// Each value a NUL-terminated UTF-8 string (NULL refused), copied by the model.
pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    run::<M>(c, Call::SetString, |inst| {
        // SAFETY: both arrays hold nvr elements.
        let (vrs, vals) = unsafe { (in_slice(vr, nvr, "vr[]")?, in_slice(value, nvr, "value[]")?) };
        // SAFETY: each entry is NULL or a NUL-terminated string valid during the call.
        inst.set_strings(vrs, &|i| unsafe {
            c_str(vals[i], &|| format!("value[{i}]"))
        })
    })
}

// ---- FMU states ----

pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: forwarded contract.
    run::<M>(c, Call::GetFMUstate, |inst| unsafe {
        state::get(inst, FMUstate)
    })
}

pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    run::<M>(c, Call::SetFMUstate, |inst| state::set(inst, FMUstate))
}

pub unsafe fn free_fmu_state<M: Model>(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    run::<M>(c, Call::FreeFMUstate, |inst| unsafe {
        state::free(inst, FMUstate)
    })
}

pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    run::<M>(c, Call::SerializedFMUstateSize, |inst| unsafe {
        state::size(inst, FMUstate, size)
    })
}

pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    run::<M>(c, Call::SerializeFMUstate, |inst| unsafe {
        state::serialize(inst, FMUstate, serializedState as *mut u8, size)
    })
}

pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    run::<M>(c, Call::DeSerializeFMUstate, |inst| unsafe {
        state::deserialize(inst, serializedState as *const u8, size, FMUstate)
    })
}

// ---- Declared as not provided ----

pub unsafe fn not_provided<M: Model>(
    c: fmi2Component,
    call: Call,
    why: &'static str,
) -> fmi2Status {
    run::<M>(c, call, |_| Err(why.into()))
}

// ---- Co-simulation ----

pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
) -> fmi2Status {
    run::<M>(c, Call::DoStep, |inst| {
        inst.do_step(currentCommunicationPoint, communicationStepSize)
    })
}

pub unsafe fn get_status<M: Model>(c: fmi2Component, s: fmi2StatusKind) -> fmi2Status {
    run::<M>(c, Call::GetStatus, |_| {
        Err(format!(
            "status kind {} refused: fmi2GetStatus answers only after fmi2DoStep returned \
             fmi2Pending, which this FMU never does",
            s.0
        )
        .into())
    })
}

pub unsafe fn get_real_status<M: Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    run::<M>(c, Call::GetRealStatus, |inst| {
        if value.is_null() {
            return Err("value is NULL".into());
        }
        let time = inst.real_status(s)?;
        // SAFETY: non-null pointer to the importer's double.
        unsafe { *value = time };
        Ok(fmi2Status::OK)
    })
}

pub unsafe fn get_integer_status<M: Model>(c: fmi2Component, s: fmi2StatusKind) -> fmi2Status {
    run::<M>(c, Call::GetIntegerStatus, |_| {
        Err(format!(
            "status kind {} refused: the standard defines no Integer status",
            s.0
        )
        .into())
    })
}

pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    run::<M>(c, Call::GetBooleanStatus, |inst| {
        if value.is_null() {
            return Err("value is NULL".into());
        }
        let terminated = inst.boolean_status(s)?;
        // SAFETY: non-null pointer to the importer's int.
        unsafe { *value = terminated as fmi2Boolean };
        Ok(fmi2Status::OK)
    })
}

pub unsafe fn get_string_status<M: Model>(c: fmi2Component, s: fmi2StatusKind) -> fmi2Status {
    run::<M>(c, Call::GetStringStatus, |_| {
        Err(format!(
            "status kind {} refused: fmi2PendingStatus exists only during an asynchronous \
             step, which this FMU never runs",
            s.0
        )
        .into())
    })
}
