//! The bodies of the FMI 3.0 co-simulation functions, generic over the model, on the same
//! instance, guard, logger and FMU states as the FMI 2.0 ones. [`crate::export_fmi3!`] wraps
//! each in an `extern "C"` function with its plain name.
//!
//! # Safety
//! These back C entry points. The importer must pass, as the FMI 3.0 standard requires, an
//! instance returned by [`instantiate_co_simulation`] and not yet freed (or NULL, which is
//! refused), arrays of at least the given length, NUL-terminated strings, and FMU states of
//! this instance. Calls on one instance must not overlap; different instances are
//! independent.
//!
//! Each public function is the body of the export of its name (`get_real` of
//! `fmi3GetReal`), documented by the standard; only the helpers say more.
#![allow(missing_docs)]
#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
use super::machine::Call3;
use crate::guard::{c_str, c_string, in_slice, out_slice};
use crate::instance::{configured, CallResult, Instance, Version};
use crate::logger::Logger;
use crate::model::{Failure, Model, Value, VarType};
use crate::state;
use fmi::fmi2Status;
use fmi::fmi3::*;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::ptr;

fn status(s: fmi2Status) -> fmi3Status {
    fmi3Status(s.0)
}

impl crate::guard::Gate for Call3 {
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

/// The guard with the FMI 3.0 table.
#[inline]
fn run<M: Model>(
    c: fmi3Instance,
    call: Call3,
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi3Status {
    status(crate::guard::run::<M, Call3>(c, call, body))
}

/// The value reference of `time`, the independent variable FMI 3.0 requires: the first
/// after the table's.
pub fn time_vr<S>(table: &crate::VariableTable<S>) -> u32 {
    table.vr_range().1 + 1
}

// ---- Logging, life cycle ----

pub unsafe fn set_debug_logging<M: Model>(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    run::<M>(instance, Call3::SetDebugLogging, |inst| {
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
/// variables cannot be required (it provides no intermediate update). `resourcePath` is a
/// directory path (FMI 3.0 passes a path, not a URI).
pub unsafe fn instantiate_co_simulation<M: Model>(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    earlyReturnAllowed: fmi3Boolean,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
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
                return Err(crate::Error::Null("instanceName".into()));
            }
            if eventModeUsed != fmi3False {
                return Err(crate::Error::Unsupported(
                    "eventModeUsed = true refused: this FMU has no event mode \
                     (hasEventMode=\"false\")",
                ));
            }
            if earlyReturnAllowed != fmi3False {
                return Err(crate::Error::Unsupported(
                    "earlyReturnAllowed = true refused: this FMU never returns early \
                     (mightReturnEarlyFromDoStep=\"false\")",
                ));
            }
            if nRequiredIntermediateVariables != 0 {
                return Err(crate::Error::IntermediateVariables(
                    nRequiredIntermediateVariables,
                ));
            }
            let token = token.ok_or_else(|| crate::Error::Null("instantiationToken".into()))?;
            let resources = path.as_deref().filter(|p| !p.is_empty()).map(Path::new);
            configured::<M>(
                &log,
                "fmi3InstantiateCoSimulation",
                "instantiationToken",
                &token,
                resources,
            )
        })();
        match made {
            Ok((config, table)) => Box::into_raw(Box::new(Instance::<M>::new(
                Version::Fmi3,
                log,
                config,
                table,
            ))) as fmi3Instance,
            Err(message) => {
                log.error(&format!("fmi3InstantiateCoSimulation: {message}"));
                ptr::null_mut()
            }
        }
    }))
    .unwrap_or(ptr::null_mut())
}

pub unsafe fn free_instance<M: Model>(instance: fmi3Instance) {
    run::<M>(instance, Call3::FreeInstance, |_| Ok(fmi2Status::OK));
    // SAFETY: forwarded contract.
    unsafe { crate::instance::free::<M>(instance) }
}

pub unsafe fn enter_initialization_mode<M: Model>(
    instance: fmi3Instance,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    run::<M>(instance, Call3::EnterInitializationMode, |inst| {
        inst.setup_experiment(
            startTime,
            (stopTimeDefined != fmi3False).then_some(stopTime),
        )?;
        inst.enter_initialization_mode()
    })
}

pub unsafe fn exit_initialization_mode<M: Model>(instance: fmi3Instance) -> fmi3Status {
    run::<M>(
        instance,
        Call3::ExitInitializationMode,
        Instance::exit_initialization_mode,
    )
}

pub unsafe fn terminate<M: Model>(instance: fmi3Instance) -> fmi3Status {
    run::<M>(instance, Call3::Terminate, Instance::terminate)
}

pub unsafe fn reset<M: Model>(instance: fmi3Instance) -> fmi3Status {
    run::<M>(instance, Call3::Reset, Instance::reset)
}

/// A call that is refused whatever its arguments, saying why.
pub unsafe fn refuse<M: Model>(
    instance: fmi3Instance,
    call: Call3,
    why: &'static str,
) -> fmi3Status {
    run::<M>(instance, call, |_| Err(why.into()))
}

// ---- Getters and setters ----

/// The value references as a slice, with the check that `nValues` equals their number (the
/// frame has no arrays: one value per reference).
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
        )
        .into());
    }
    // SAFETY: by the caller's contract.
    Ok(unsafe { in_slice(vr, nvr, "valueReferences[]")? })
}

/// The values of `vrs`, all of type `ty`; `time` reads the current communication point.
/// Allocates nothing.
#[inline]
pub unsafe fn get<M: Model, T>(
    instance: fmi3Instance,
    call: Call3,
    ty: VarType,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut T,
    nValues: usize,
    convert: impl Fn(Value) -> T,
) -> fmi3Status {
    run::<M>(instance, call, |inst| {
        // SAFETY: the arrays hold nValueReferences and nValues elements.
        let (vrs, out) = unsafe {
            (
                refs(valueReferences, nValueReferences, nValues)?,
                out_slice(values, nValues, "values[]")?,
            )
        };
        let time = time_vr(&inst.table);
        inst.get_values(vrs, out, ty, Some(time), convert)
    })
}

/// The refusal of a set of `time`, the independent variable.
fn not_time<M: Model>(inst: &Instance<M>, vrs: &[u32]) -> CallResult<()> {
    let time = time_vr(&inst.table);
    match vrs.iter().find(|&&vr| vr == time) {
        Some(vr) => Err(format!(
            "value reference {vr} is time, the independent variable, and cannot be set"
        )
        .into()),
        None => Ok(()),
    }
}

/// Set `values` to `vrs`, all or nothing (see [`Instance::set_values`]). Allocates nothing.
#[inline]
pub unsafe fn set<M: Model, T: Copy>(
    instance: fmi3Instance,
    call: Call3,
    ty: VarType,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const T,
    nValues: usize,
    convert: impl Fn(T) -> Value,
) -> fmi3Status {
    run::<M>(instance, call, |inst| {
        // SAFETY: the arrays hold nValueReferences and nValues elements.
        let (vrs, vals) = unsafe {
            (
                refs(valueReferences, nValueReferences, nValues)?,
                in_slice(values, nValues, "values[]")?,
            )
        };
        inst.set_values(vrs, ty, Some(time_vr(&inst.table)), |i| convert(vals[i]))
    })
}

/// The texts of String variables: pointers into the model, valid until the next call.
pub unsafe fn get_string<M: Model>(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3String,
    nValues: usize,
) -> fmi3Status {
    run::<M>(instance, Call3::GetString, |inst| {
        // SAFETY: the arrays hold nValueReferences and nValues elements.
        let (vrs, out) = unsafe {
            (
                refs(valueReferences, nValueReferences, nValues)?,
                out_slice(values, nValues, "values[]")?,
            )
        };
        inst.get_strings(vrs, out)
    })
}

/// Each value a NUL-terminated UTF-8 string (NULL refused), copied by the model.
pub unsafe fn set_string<M: Model>(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3String,
    nValues: usize,
) -> fmi3Status {
    run::<M>(instance, Call3::SetString, |inst| {
        // SAFETY: the arrays hold nValueReferences and nValues elements.
        let (vrs, vals) = unsafe {
            (
                refs(valueReferences, nValueReferences, nValues)?,
                in_slice(values, nValues, "values[]")?,
            )
        };
        not_time(inst, vrs)?;
        // SAFETY: each entry is NULL or a NUL-terminated string valid during the call.
        inst.set_strings(vrs, &|i| unsafe {
            c_str(vals[i], &|| format!("values[{i}]"))
        })
    })
}

/// A getter or setter of a type the frame has no variables of: every value reference is
/// refused, naming the variable it does belong to.
pub unsafe fn no_such_type<M: Model>(
    instance: fmi3Instance,
    call: Call3,
    type_name: &'static str,
    vrs: *const fmi3ValueReference,
    nvr: usize,
) -> fmi3Status {
    run::<M>(instance, call, |inst| {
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
                    v.ty().fmi3_name()
                ),
                None => format!("unknown value reference {first}"),
            }
        };
        Err(format!(
            "this FMU has no {type_name} variables (only Float64, Int32, Boolean and String); \
             {what}"
        )
        .into())
    })
}

// ---- FMU states ----

pub unsafe fn get_fmu_state<M: Model>(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: forwarded contract.
    run::<M>(instance, Call3::GetFMUState, |inst| unsafe {
        state::get(inst, FMUState)
    })
}

pub unsafe fn set_fmu_state<M: Model>(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
) -> fmi3Status {
    run::<M>(instance, Call3::SetFMUState, |inst| {
        state::set(inst, FMUState)
    })
}

pub unsafe fn free_fmu_state<M: Model>(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: forwarded contract.
    run::<M>(instance, Call3::FreeFMUState, |inst| unsafe {
        state::free(inst, FMUState)
    })
}

pub unsafe fn serialized_fmu_state_size<M: Model>(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    // SAFETY: forwarded contract.
    run::<M>(instance, Call3::SerializedFMUStateSize, |inst| unsafe {
        state::size(inst, FMUState, size)
    })
}

pub unsafe fn serialize_fmu_state<M: Model>(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    // SAFETY: forwarded contract.
    run::<M>(instance, Call3::SerializeFMUState, |inst| unsafe {
        state::serialize(inst, FMUState, serializedState, size)
    })
}

pub unsafe fn deserialize_fmu_state<M: Model>(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: forwarded contract.
    run::<M>(instance, Call3::DeserializeFMUState, |inst| unsafe {
        state::deserialize(inst, serializedState, size, FMUState)
    })
}

// ---- Co-simulation ----

/// Never an event or an early return; `terminateSimulation` after a step the model
/// discarded for good; `lastSuccessfulTime` the end of the step (its start when discarded).
pub unsafe fn do_step<M: Model>(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    run::<M>(instance, Call3::DoStep, |inst| {
        for (p, name) in [
            (eventHandlingNeeded, "eventHandlingNeeded"),
            (terminateSimulation, "terminateSimulation"),
            (earlyReturn, "earlyReturn"),
        ] {
            if p.is_null() {
                return Err(format!("{name} is NULL").into());
            }
        }
        if lastSuccessfulTime.is_null() {
            return Err("lastSuccessfulTime is NULL".into());
        }
        let result = inst.do_step(currentCommunicationPoint, communicationStepSize);
        let terminate = matches!(
            result,
            Err(Failure::Discard {
                terminate: true,
                ..
            })
        );
        // SAFETY: the four pointers are non-null (checked) and point to the importer's values.
        unsafe {
            *eventHandlingNeeded = fmi3False;
            *terminateSimulation = terminate as fmi3Boolean;
            *earlyReturn = fmi3False;
            *lastSuccessfulTime = inst.time;
        }
        result
    })
}

// ---- Model exchange and scheduled execution: not implemented, exported refusing ----

/// Why the functions of the other interfaces are refused.
pub const CO_SIMULATION_ONLY: &str =
    "this FMU implements co-simulation only (no <ModelExchange> or <ScheduledExecution> element)";

/// Log through `log_message` (it may be NULL) that the interface is not implemented, and
/// return NULL.
///
/// # Safety
/// `log_message` is NULL or the importer's callback, `name` NULL or NUL-terminated.
pub unsafe fn refuse_instantiation(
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
