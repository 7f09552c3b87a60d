//! The FMI 2.0 C ABI (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`), written by hand, and
//! the FMI 3.0 one in [`fmi3`].
//!
//! Types only, no logic. Both sides of the project use it: `controller_fmu` exports
//! functions with these signatures, `harness` resolves symbols to these pointer types.
//!
//! C enums cross the ABI as `int`. A Rust `enum` that receives a value it does not list is
//! undefined behaviour, so every FMI enum here is a transparent newtype over `c_int` with
//! associated constants: any integer a foreign caller passes is a valid value of the type,
//! and the code that uses it decides what to do with the ones it does not know.
#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]
#![warn(missing_docs)]

pub mod fmi3;

use std::ffi::{c_char, c_int, c_uint, c_void};

/// `fmi2Component`: the instance handle returned by `fmi2Instantiate`.
pub type fmi2Component = *mut c_void;
/// `fmi2ComponentEnvironment`: the importer's pointer handed back to every callback.
pub type fmi2ComponentEnvironment = *mut c_void;
/// `fmi2FMUstate`: an opaque saved state of an instance.
pub type fmi2FMUstate = *mut c_void;
/// `fmi2ValueReference`: `unsigned int`.
pub type fmi2ValueReference = c_uint;
/// `fmi2Real`: `double`.
pub type fmi2Real = f64;
/// `fmi2Integer`: `int`.
pub type fmi2Integer = c_int;
/// `fmi2Boolean`: `int`, see [`fmi2True`] and [`fmi2False`].
pub type fmi2Boolean = c_int;
/// `fmi2Char`: `char`.
pub type fmi2Char = c_char;
/// `fmi2String`: `const char*`, NUL-terminated.
pub type fmi2String = *const c_char;
/// `fmi2Byte`: `char`, the unit of serialized FMU states.
pub type fmi2Byte = c_char;

/// `fmi2True`.
pub const fmi2True: fmi2Boolean = 1;
/// `fmi2False`.
pub const fmi2False: fmi2Boolean = 0;

/// The platform string of the default types header (`fmi2GetTypesPlatform`).
pub const fmi2TypesPlatform: &str = "default";
/// The standard's version string (`fmi2GetVersion`).
pub const fmi2Version: &str = "2.0";

/// `fmi2Status`, ordered from best to worst.
#[repr(transparent)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct fmi2Status(pub c_int);

impl fmi2Status {
    /// `fmi2OK`: all well.
    pub const OK: Self = Self(0);
    /// `fmi2Warning`: something is not right, but the computation continues.
    pub const Warning: Self = Self(1);
    /// `fmi2Discard`: the step or result is not usable (e.g. a step it could not take).
    pub const Discard: Self = Self(2);
    /// `fmi2Error`: the call failed; the instance may only be reset or freed.
    pub const Error: Self = Self(3);
    /// `fmi2Fatal`: every instance of the model is unusable.
    pub const Fatal: Self = Self(4);
    /// `fmi2Pending`: an asynchronous `fmi2DoStep` is still running.
    pub const Pending: Self = Self(5);

    /// The standard's name of the status (`fmi2OK`, ...), or `None` for a value it does not define.
    pub fn name(self) -> Option<&'static str> {
        Some(match self.0 {
            0 => "fmi2OK",
            1 => "fmi2Warning",
            2 => "fmi2Discard",
            3 => "fmi2Error",
            4 => "fmi2Fatal",
            5 => "fmi2Pending",
            _ => return None,
        })
    }
}

/// `fmi2Type`: which interface `fmi2Instantiate` is asked for.
#[repr(transparent)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct fmi2Type(pub c_int);

impl fmi2Type {
    /// `fmi2ModelExchange`.
    pub const ModelExchange: Self = Self(0);
    /// `fmi2CoSimulation`.
    pub const CoSimulation: Self = Self(1);
}

/// `fmi2StatusKind`: what `fmi2Get*Status` is asked about.
#[repr(transparent)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct fmi2StatusKind(pub c_int);

impl fmi2StatusKind {
    /// `fmi2DoStepStatus`: the status of an asynchronous step.
    pub const DoStepStatus: Self = Self(0);
    /// `fmi2PendingStatus`: what a pending step is doing (a string).
    pub const PendingStatus: Self = Self(1);
    /// `fmi2LastSuccessfulTime`: the time the last successful step reached.
    pub const LastSuccessfulTime: Self = Self(2);
    /// `fmi2Terminated`: whether the FMU wants the simulation to end.
    pub const Terminated: Self = Self(3);
}

/// `fmi2CallbackLogger`: a C variadic function `(env, instanceName, status, category, message, ...)`.
///
/// Calling it from Rust is stable; defining one in Rust is not, so an importer written in Rust
/// needs a small C shim to format the message. Call it with `"%s"` as `message` and the text as
/// the one variadic argument, never with the text as the format.
pub type fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        ...
    ),
>;
/// `fmi2CallbackAllocateMemory`: `calloc`-like.
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
/// `fmi2CallbackFreeMemory`: `free`-like.
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
/// `fmi2StepFinished`: called when an asynchronous `fmi2DoStep` ends.
pub type fmi2StepFinished = Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>;

/// `fmi2CallbackFunctions`. The pointer passed to `fmi2Instantiate` is valid only during that
/// call: an FMU copies the struct.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct fmi2CallbackFunctions {
    /// Called by the FMU to log a message.
    pub logger: fmi2CallbackLogger,
    /// The FMU's `calloc`.
    pub allocateMemory: fmi2CallbackAllocateMemory,
    /// The FMU's `free`.
    pub freeMemory: fmi2CallbackFreeMemory,
    /// Called when an asynchronous step ends (NULL: none is asked for).
    pub stepFinished: fmi2StepFinished,
    /// The importer's pointer, passed back as the logger's first argument.
    pub componentEnvironment: fmi2ComponentEnvironment,
}

// ---- Function-pointer types of every fmi2 call (fmi2FunctionTypes.h) ----

/// `fmi2GetTypesPlatform`.
pub type fmi2GetTypesPlatformTYPE = unsafe extern "C" fn() -> *const c_char;
/// `fmi2GetVersion`.
pub type fmi2GetVersionTYPE = unsafe extern "C" fn() -> *const c_char;
/// `fmi2SetDebugLogging(c, loggingOn, nCategories, categories)`.
pub type fmi2SetDebugLoggingTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2Boolean, usize, *const fmi2String) -> fmi2Status;
/// `fmi2Instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation, functions, visible, loggingOn)`.
pub type fmi2InstantiateTYPE = unsafe extern "C" fn(
    fmi2String,
    fmi2Type,
    fmi2String,
    fmi2String,
    *const fmi2CallbackFunctions,
    fmi2Boolean,
    fmi2Boolean,
) -> fmi2Component;
/// `fmi2FreeInstance`.
pub type fmi2FreeInstanceTYPE = unsafe extern "C" fn(fmi2Component);
/// `fmi2SetupExperiment(c, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime)`.
pub type fmi2SetupExperimentTYPE = unsafe extern "C" fn(
    fmi2Component,
    fmi2Boolean,
    fmi2Real,
    fmi2Real,
    fmi2Boolean,
    fmi2Real,
) -> fmi2Status;
/// `fmi2EnterInitializationMode`.
pub type fmi2EnterInitializationModeTYPE = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
/// `fmi2ExitInitializationMode`.
pub type fmi2ExitInitializationModeTYPE = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
/// `fmi2Terminate`.
pub type fmi2TerminateTYPE = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
/// `fmi2Reset`.
pub type fmi2ResetTYPE = unsafe extern "C" fn(fmi2Component) -> fmi2Status;

/// `fmi2GetReal(c, vr[], nvr, value[])`.
pub type fmi2GetRealTYPE = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *mut fmi2Real,
) -> fmi2Status;
/// `fmi2GetInteger(c, vr[], nvr, value[])`.
pub type fmi2GetIntegerTYPE = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *mut fmi2Integer,
) -> fmi2Status;
/// `fmi2GetBoolean(c, vr[], nvr, value[])`.
pub type fmi2GetBooleanTYPE = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *mut fmi2Boolean,
) -> fmi2Status;
/// `fmi2GetString(c, vr[], nvr, value[])`.
pub type fmi2GetStringTYPE = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *mut fmi2String,
) -> fmi2Status;
/// `fmi2SetReal(c, vr[], nvr, value[])`.
pub type fmi2SetRealTYPE = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Real,
) -> fmi2Status;
/// `fmi2SetInteger(c, vr[], nvr, value[])`.
pub type fmi2SetIntegerTYPE = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Integer,
) -> fmi2Status;
/// `fmi2SetBoolean(c, vr[], nvr, value[])`.
pub type fmi2SetBooleanTYPE = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Boolean,
) -> fmi2Status;
/// `fmi2SetString(c, vr[], nvr, value[])`.
pub type fmi2SetStringTYPE = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2String,
) -> fmi2Status;

/// `fmi2GetFMUstate(c, &state)`.
pub type fmi2GetFMUstateTYPE = unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
/// `fmi2SetFMUstate(c, state)`.
pub type fmi2SetFMUstateTYPE = unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> fmi2Status;
/// `fmi2FreeFMUstate(c, &state)`.
pub type fmi2FreeFMUstateTYPE =
    unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
/// `fmi2SerializedFMUstateSize(c, state, &size)`.
pub type fmi2SerializedFMUstateSizeTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status;
/// `fmi2SerializeFMUstate(c, state, bytes[], size)`.
pub type fmi2SerializeFMUstateTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status;
/// `fmi2DeSerializeFMUstate(c, bytes[], size, &state)`.
pub type fmi2DeSerializeFMUstateTYPE =
    unsafe extern "C" fn(fmi2Component, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status;
/// `fmi2GetDirectionalDerivative(c, vUnknown_ref[], nUnknown, vKnown_ref[], nKnown, dvKnown[], dvUnknown[])`.
pub type fmi2GetDirectionalDerivativeTYPE = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2ValueReference,
    usize,
    *const fmi2Real,
    *mut fmi2Real,
) -> fmi2Status;

// ---- Co-simulation ----

/// `fmi2SetRealInputDerivatives(c, vr[], nvr, order[], value[])`.
pub type fmi2SetRealInputDerivativesTYPE = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Integer,
    *const fmi2Real,
) -> fmi2Status;
/// `fmi2GetRealOutputDerivatives(c, vr[], nvr, order[], value[])`.
pub type fmi2GetRealOutputDerivativesTYPE = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Integer,
    *mut fmi2Real,
) -> fmi2Status;
/// `fmi2DoStep(c, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint)`.
pub type fmi2DoStepTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;
/// `fmi2CancelStep`.
pub type fmi2CancelStepTYPE = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
/// `fmi2GetStatus(c, kind, &value)`.
pub type fmi2GetStatusTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Status) -> fmi2Status;
/// `fmi2GetRealStatus(c, kind, &value)`.
pub type fmi2GetRealStatusTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Real) -> fmi2Status;
/// `fmi2GetIntegerStatus(c, kind, &value)`.
pub type fmi2GetIntegerStatusTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Integer) -> fmi2Status;
/// `fmi2GetBooleanStatus(c, kind, &value)`.
pub type fmi2GetBooleanStatusTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Boolean) -> fmi2Status;
/// `fmi2GetStringStatus(c, kind, &value)`.
pub type fmi2GetStringStatusTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2String) -> fmi2Status;

/// The 25 functions common to both interfaces, in the order of the standard's header.
pub const COMMON_FUNCTION_NAMES: [&str; 25] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
];

/// The 9 functions of the co-simulation interface.
pub const CO_SIMULATION_FUNCTION_NAMES: [&str; 9] = [
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// All 34 symbols a co-simulation FMU exports (fmpy looks up every one).
pub fn co_simulation_symbols() -> impl Iterator<Item = &'static str> {
    COMMON_FUNCTION_NAMES
        .iter()
        .chain(CO_SIMULATION_FUNCTION_NAMES.iter())
        .copied()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thirty_four_distinct_symbols() {
        let mut names: Vec<_> = co_simulation_symbols().collect();
        assert_eq!(names.len(), 34);
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 34);
    }

    #[test]
    fn status_names_and_order() {
        assert_eq!(fmi2Status::OK.name(), Some("fmi2OK"));
        assert_eq!(fmi2Status::Pending.name(), Some("fmi2Pending"));
        assert_eq!(fmi2Status(17).name(), None);
        assert!(fmi2Status::Warning < fmi2Status::Error);
    }

    #[test]
    fn callbacks_struct_has_the_c_layout() {
        // Five pointers, no padding, on every platform with pointer-sized function pointers.
        assert_eq!(
            std::mem::size_of::<fmi2CallbackFunctions>(),
            5 * std::mem::size_of::<*const c_void>()
        );
    }
}
