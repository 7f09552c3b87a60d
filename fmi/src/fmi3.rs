//! The FMI 3.0 C ABI (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`), written by hand.
//!
//! Types only, no logic, like the FMI 2.0 module at the crate root. Every function of the
//! standard has its pointer type here (model exchange, co-simulation and scheduled
//! execution), so an importer can resolve any of them and an exporter can check its
//! signatures against them.
//!
//! Two choices keep foreign values sound in Rust:
//! - C enums (`fmi3Status`, `fmi3DependencyKind`, `fmi3IntervalQualifier`) are transparent
//!   newtypes over `c_int` with associated constants, as in the FMI 2.0 module.
//! - `fmi3Boolean` and `fmi3Clock` are C `bool` (one byte). They are declared as `u8`: the same
//!   size, alignment and calling convention, but a byte a foreign caller sets to something
//!   other than 0 or 1 is still a valid value (a Rust `bool` holding 2 would be undefined
//!   behaviour). Anything non-zero means true.

use std::ffi::{c_char, c_int, c_void};

/// `fmi3Instance`: the instance handle returned by the `fmi3Instantiate*` functions.
pub type fmi3Instance = *mut c_void;
/// `fmi3InstanceEnvironment`: the importer's pointer handed back to every callback.
pub type fmi3InstanceEnvironment = *mut c_void;
/// `fmi3FMUState`: an opaque saved state of an instance.
pub type fmi3FMUState = *mut c_void;
/// `fmi3ValueReference`: `uint32_t`.
pub type fmi3ValueReference = u32;

/// `fmi3Float32`: `float`.
pub type fmi3Float32 = f32;
/// `fmi3Float64`: `double`.
pub type fmi3Float64 = f64;
/// `fmi3Int8`: `int8_t`.
pub type fmi3Int8 = i8;
/// `fmi3UInt8`: `uint8_t`.
pub type fmi3UInt8 = u8;
/// `fmi3Int16`: `int16_t`.
pub type fmi3Int16 = i16;
/// `fmi3UInt16`: `uint16_t`.
pub type fmi3UInt16 = u16;
/// `fmi3Int32`: `int32_t`.
pub type fmi3Int32 = i32;
/// `fmi3UInt32`: `uint32_t`.
pub type fmi3UInt32 = u32;
/// `fmi3Int64`: `int64_t`.
pub type fmi3Int64 = i64;
/// `fmi3UInt64`: `uint64_t`.
pub type fmi3UInt64 = u64;
/// `fmi3Boolean`: C `bool`, as a byte (see the module documentation).
pub type fmi3Boolean = u8;
/// `fmi3Char`: `char`.
pub type fmi3Char = c_char;
/// `fmi3String`: `const char*`, NUL-terminated UTF-8.
pub type fmi3String = *const fmi3Char;
/// `fmi3Byte`: `uint8_t`, the unit of binaries and serialized states.
pub type fmi3Byte = u8;
/// `fmi3Binary`: `const fmi3Byte*`, its length passed beside it.
pub type fmi3Binary = *const fmi3Byte;
/// `fmi3Clock`: C `bool`, as a byte.
pub type fmi3Clock = u8;

/// `fmi3True`.
pub const fmi3True: fmi3Boolean = 1;
/// `fmi3False`.
pub const fmi3False: fmi3Boolean = 0;
/// `fmi3ClockActive`.
pub const fmi3ClockActive: fmi3Clock = 1;
/// `fmi3ClockInactive`.
pub const fmi3ClockInactive: fmi3Clock = 0;

/// The standard's version string (`fmi3GetVersion`).
pub const fmi3Version: &str = "3.0";

/// `fmi3Status`, ordered from best to worst.
#[repr(transparent)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct fmi3Status(pub c_int);

impl fmi3Status {
    /// `fmi3OK`: all well.
    pub const OK: Self = Self(0);
    /// `fmi3Warning`: something is not right, but the computation continues.
    pub const Warning: Self = Self(1);
    /// `fmi3Discard`: the step or result is not usable.
    pub const Discard: Self = Self(2);
    /// `fmi3Error`: the call failed; the instance may only be reset or freed.
    pub const Error: Self = Self(3);
    /// `fmi3Fatal`: every instance of the model is unusable.
    pub const Fatal: Self = Self(4);

    /// The standard's name of the status (`fmi3OK`, ...), or `None` for a value it does not define.
    pub fn name(self) -> Option<&'static str> {
        Some(match self.0 {
            0 => "fmi3OK",
            1 => "fmi3Warning",
            2 => "fmi3Discard",
            3 => "fmi3Error",
            4 => "fmi3Fatal",
            _ => return None,
        })
    }
}

/// `fmi3DependencyKind`.
#[repr(transparent)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct fmi3DependencyKind(pub c_int);

impl fmi3DependencyKind {
    /// `fmi3Independent`: the unknown depends on no variable.
    pub const Independent: Self = Self(0);
    /// `fmi3Constant`: a constant factor of the variable.
    pub const Constant: Self = Self(1);
    /// `fmi3Fixed`: a factor fixed after initialization.
    pub const Fixed: Self = Self(2);
    /// `fmi3Tunable`: a factor that changes only at events.
    pub const Tunable: Self = Self(3);
    /// `fmi3Discrete`: a factor that changes only at events or clock ticks.
    pub const Discrete: Self = Self(4);
    /// `fmi3Dependent`: any dependency.
    pub const Dependent: Self = Self(5);
}

/// `fmi3IntervalQualifier`.
#[repr(transparent)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct fmi3IntervalQualifier(pub c_int);

impl fmi3IntervalQualifier {
    /// `fmi3IntervalNotYetKnown`: the clock's interval is not known yet.
    pub const NotYetKnown: Self = Self(0);
    /// `fmi3IntervalUnchanged`: the interval is the one reported last.
    pub const Unchanged: Self = Self(1);
    /// `fmi3IntervalChanged`: a new interval is reported.
    pub const Changed: Self = Self(2);
}

/// `fmi3LogMessageCallback(instanceEnvironment, status, category, message)`. Unlike FMI
/// 2.0's logger it is not variadic: the message arrives formatted.
pub type fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String)>;
/// `fmi3ClockUpdateCallback(instanceEnvironment)`.
pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(fmi3InstanceEnvironment)>;
/// `fmi3IntermediateUpdateCallback(instanceEnvironment, intermediateUpdateTime,
/// intermediateVariableSetRequested, intermediateVariableGetAllowed,
/// intermediateStepFinished, canReturnEarly, earlyReturnRequested, earlyReturnTime)`.
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        fmi3InstanceEnvironment,
        fmi3Float64,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    ),
>;
/// `fmi3LockPreemptionCallback`.
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
/// `fmi3UnlockPreemptionCallback`.
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;

// Common functions.

/// `fmi3GetVersion`.
pub type fmi3GetVersionTYPE = unsafe extern "C" fn() -> *const c_char;
/// `fmi3SetDebugLogging(instance, loggingOn, nCategories, categories)`.
pub type fmi3SetDebugLoggingTYPE =
    unsafe extern "C" fn(fmi3Instance, fmi3Boolean, usize, *const fmi3String) -> fmi3Status;
/// `fmi3InstantiateModelExchange(instanceName, instantiationToken, resourcePath, visible,
/// loggingOn, instanceEnvironment, logMessage)`.
pub type fmi3InstantiateModelExchangeTYPE = unsafe extern "C" fn(
    fmi3String,
    fmi3String,
    fmi3String,
    fmi3Boolean,
    fmi3Boolean,
    fmi3InstanceEnvironment,
    fmi3LogMessageCallback,
) -> fmi3Instance;
/// `fmi3InstantiateCoSimulation(instanceName, instantiationToken, resourcePath, visible,
/// loggingOn, eventModeUsed, earlyReturnAllowed, requiredIntermediateVariables,
/// nRequiredIntermediateVariables, instanceEnvironment, logMessage, intermediateUpdate)`.
pub type fmi3InstantiateCoSimulationTYPE = unsafe extern "C" fn(
    fmi3String,
    fmi3String,
    fmi3String,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    *const fmi3ValueReference,
    usize,
    fmi3InstanceEnvironment,
    fmi3LogMessageCallback,
    fmi3IntermediateUpdateCallback,
) -> fmi3Instance;
/// `fmi3InstantiateScheduledExecution(instanceName, instantiationToken, resourcePath,
/// visible, loggingOn, instanceEnvironment, logMessage, clockUpdate, lockPreemption,
/// unlockPreemption)`.
pub type fmi3InstantiateScheduledExecutionTYPE = unsafe extern "C" fn(
    fmi3String,
    fmi3String,
    fmi3String,
    fmi3Boolean,
    fmi3Boolean,
    fmi3InstanceEnvironment,
    fmi3LogMessageCallback,
    fmi3ClockUpdateCallback,
    fmi3LockPreemptionCallback,
    fmi3UnlockPreemptionCallback,
) -> fmi3Instance;
/// `fmi3FreeInstance`.
pub type fmi3FreeInstanceTYPE = unsafe extern "C" fn(fmi3Instance);
/// `fmi3EnterInitializationMode(instance, toleranceDefined, tolerance, startTime,
/// stopTimeDefined, stopTime)`: FMI 3.0 has no separate setup-experiment call.
pub type fmi3EnterInitializationModeTYPE = unsafe extern "C" fn(
    fmi3Instance,
    fmi3Boolean,
    fmi3Float64,
    fmi3Float64,
    fmi3Boolean,
    fmi3Float64,
) -> fmi3Status;
/// `fmi3ExitInitializationMode`.
pub type fmi3ExitInitializationModeTYPE = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
/// `fmi3EnterEventMode`.
pub type fmi3EnterEventModeTYPE = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
/// `fmi3Terminate`.
pub type fmi3TerminateTYPE = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
/// `fmi3Reset`.
pub type fmi3ResetTYPE = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;

// Getting and setting values: (instance, valueReferences, nValueReferences, values, nValues);
// nValues counts array elements and equals nValueReferences for scalars.
/// `fmi3GetFloat32`.
pub type fmi3GetFloat32TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3Float32,
    usize,
) -> fmi3Status;
/// `fmi3GetFloat64`.
pub type fmi3GetFloat64TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3Float64,
    usize,
) -> fmi3Status;
/// `fmi3GetInt8`.
pub type fmi3GetInt8TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3Int8,
    usize,
) -> fmi3Status;
/// `fmi3GetUInt8`.
pub type fmi3GetUInt8TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3UInt8,
    usize,
) -> fmi3Status;
/// `fmi3GetInt16`.
pub type fmi3GetInt16TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3Int16,
    usize,
) -> fmi3Status;
/// `fmi3GetUInt16`.
pub type fmi3GetUInt16TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3UInt16,
    usize,
) -> fmi3Status;
/// `fmi3GetInt32`.
pub type fmi3GetInt32TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3Int32,
    usize,
) -> fmi3Status;
/// `fmi3GetUInt32`.
pub type fmi3GetUInt32TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3UInt32,
    usize,
) -> fmi3Status;
/// `fmi3GetInt64`.
pub type fmi3GetInt64TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3Int64,
    usize,
) -> fmi3Status;
/// `fmi3GetUInt64`.
pub type fmi3GetUInt64TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3UInt64,
    usize,
) -> fmi3Status;
/// `fmi3GetBoolean`.
pub type fmi3GetBooleanTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3Boolean,
    usize,
) -> fmi3Status;
/// `fmi3GetString`.
pub type fmi3GetStringTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3String,
    usize,
) -> fmi3Status;
/// `fmi3SetFloat32`.
pub type fmi3SetFloat32TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3Float32,
    usize,
) -> fmi3Status;
/// `fmi3SetFloat64`.
pub type fmi3SetFloat64TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3Float64,
    usize,
) -> fmi3Status;
/// `fmi3SetInt8`.
pub type fmi3SetInt8TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3Int8,
    usize,
) -> fmi3Status;
/// `fmi3SetUInt8`.
pub type fmi3SetUInt8TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3UInt8,
    usize,
) -> fmi3Status;
/// `fmi3SetInt16`.
pub type fmi3SetInt16TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3Int16,
    usize,
) -> fmi3Status;
/// `fmi3SetUInt16`.
pub type fmi3SetUInt16TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3UInt16,
    usize,
) -> fmi3Status;
/// `fmi3SetInt32`.
pub type fmi3SetInt32TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3Int32,
    usize,
) -> fmi3Status;
/// `fmi3SetUInt32`.
pub type fmi3SetUInt32TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3UInt32,
    usize,
) -> fmi3Status;
/// `fmi3SetInt64`.
pub type fmi3SetInt64TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3Int64,
    usize,
) -> fmi3Status;
/// `fmi3SetUInt64`.
pub type fmi3SetUInt64TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3UInt64,
    usize,
) -> fmi3Status;
/// `fmi3SetBoolean`.
pub type fmi3SetBooleanTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3Boolean,
    usize,
) -> fmi3Status;
/// `fmi3SetString`.
pub type fmi3SetStringTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3String,
    usize,
) -> fmi3Status;
/// `fmi3GetBinary(instance, valueReferences, nValueReferences, valueSizes, values, nValues)`.
pub type fmi3GetBinaryTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut usize,
    *mut fmi3Binary,
    usize,
) -> fmi3Status;
/// `fmi3SetBinary(instance, valueReferences, nValueReferences, valueSizes, values, nValues)`.
pub type fmi3SetBinaryTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const usize,
    *const fmi3Binary,
    usize,
) -> fmi3Status;
/// `fmi3GetClock(instance, valueReferences, nValueReferences, values)`.
pub type fmi3GetClockTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3Clock,
) -> fmi3Status;
/// `fmi3SetClock(instance, valueReferences, nValueReferences, values)`.
pub type fmi3SetClockTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3Clock,
) -> fmi3Status;

// Variable dependencies.

/// `fmi3GetNumberOfVariableDependencies(instance, valueReference, nDependencies)`.
pub type fmi3GetNumberOfVariableDependenciesTYPE =
    unsafe extern "C" fn(fmi3Instance, fmi3ValueReference, *mut usize) -> fmi3Status;
/// `fmi3GetVariableDependencies(instance, dependent, elementIndicesOfDependent, independents,
/// elementIndicesOfIndependents, dependencyKinds, nDependencies)`.
pub type fmi3GetVariableDependenciesTYPE = unsafe extern "C" fn(
    fmi3Instance,
    fmi3ValueReference,
    *mut usize,
    *mut fmi3ValueReference,
    *mut usize,
    *mut fmi3DependencyKind,
    usize,
) -> fmi3Status;

// The FMU state.

/// `fmi3GetFMUState(instance, FMUState)`.
pub type fmi3GetFMUStateTYPE = unsafe extern "C" fn(fmi3Instance, *mut fmi3FMUState) -> fmi3Status;
/// `fmi3SetFMUState(instance, FMUState)`.
pub type fmi3SetFMUStateTYPE = unsafe extern "C" fn(fmi3Instance, fmi3FMUState) -> fmi3Status;
/// `fmi3FreeFMUState(instance, FMUState)`.
pub type fmi3FreeFMUStateTYPE = unsafe extern "C" fn(fmi3Instance, *mut fmi3FMUState) -> fmi3Status;
/// `fmi3SerializedFMUStateSize(instance, FMUState, size)`.
pub type fmi3SerializedFMUStateSizeTYPE =
    unsafe extern "C" fn(fmi3Instance, fmi3FMUState, *mut usize) -> fmi3Status;
/// `fmi3SerializeFMUState(instance, FMUState, serializedState, size)`.
pub type fmi3SerializeFMUStateTYPE =
    unsafe extern "C" fn(fmi3Instance, fmi3FMUState, *mut fmi3Byte, usize) -> fmi3Status;
/// `fmi3DeserializeFMUState(instance, serializedState, size, FMUState)`.
pub type fmi3DeserializeFMUStateTYPE =
    unsafe extern "C" fn(fmi3Instance, *const fmi3Byte, usize, *mut fmi3FMUState) -> fmi3Status;

// Partial derivatives.

/// `fmi3GetDirectionalDerivative(instance, unknowns, nUnknowns, knowns, nKnowns, seed, nSeed,
/// sensitivity, nSensitivity)`.
pub type fmi3GetDirectionalDerivativeTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3ValueReference,
    usize,
    *const fmi3Float64,
    usize,
    *mut fmi3Float64,
    usize,
) -> fmi3Status;
/// `fmi3GetAdjointDerivative`: the same arguments as the directional derivative.
pub type fmi3GetAdjointDerivativeTYPE = fmi3GetDirectionalDerivativeTYPE;

// Configuration mode.

/// `fmi3EnterConfigurationMode`.
pub type fmi3EnterConfigurationModeTYPE = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
/// `fmi3ExitConfigurationMode`.
pub type fmi3ExitConfigurationModeTYPE = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;

// Clocks.

/// `fmi3GetIntervalDecimal(instance, valueReferences, nValueReferences, intervals, qualifiers)`.
pub type fmi3GetIntervalDecimalTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3Float64,
    *mut fmi3IntervalQualifier,
) -> fmi3Status;
/// `fmi3GetIntervalFraction(instance, valueReferences, nValueReferences, counters,
/// resolutions, qualifiers)`.
pub type fmi3GetIntervalFractionTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3UInt64,
    *mut fmi3UInt64,
    *mut fmi3IntervalQualifier,
) -> fmi3Status;
/// `fmi3GetShiftDecimal(instance, valueReferences, nValueReferences, shifts)`.
pub type fmi3GetShiftDecimalTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3Float64,
) -> fmi3Status;
/// `fmi3GetShiftFraction(instance, valueReferences, nValueReferences, counters, resolutions)`.
pub type fmi3GetShiftFractionTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3UInt64,
    *mut fmi3UInt64,
) -> fmi3Status;
/// `fmi3SetIntervalDecimal(instance, valueReferences, nValueReferences, intervals)`.
pub type fmi3SetIntervalDecimalTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3Float64,
) -> fmi3Status;
/// `fmi3SetIntervalFraction(instance, valueReferences, nValueReferences, counters,
/// resolutions)`.
pub type fmi3SetIntervalFractionTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3UInt64,
    *const fmi3UInt64,
) -> fmi3Status;
/// `fmi3SetShiftDecimal(instance, valueReferences, nValueReferences, shifts)`.
pub type fmi3SetShiftDecimalTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3Float64,
) -> fmi3Status;
/// `fmi3SetShiftFraction(instance, valueReferences, nValueReferences, counters, resolutions)`.
pub type fmi3SetShiftFractionTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3UInt64,
    *const fmi3UInt64,
) -> fmi3Status;
/// `fmi3EvaluateDiscreteStates`.
pub type fmi3EvaluateDiscreteStatesTYPE = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
/// `fmi3UpdateDiscreteStates(instance, discreteStatesNeedUpdate, terminateSimulation,
/// nominalsOfContinuousStatesChanged, valuesOfContinuousStatesChanged, nextEventTimeDefined,
/// nextEventTime)`.
pub type fmi3UpdateDiscreteStatesTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Float64,
) -> fmi3Status;

// Model exchange.

/// `fmi3EnterContinuousTimeMode`.
pub type fmi3EnterContinuousTimeModeTYPE = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
/// `fmi3CompletedIntegratorStep(instance, noSetFMUStatePriorToCurrentPoint, enterEventMode,
/// terminateSimulation)`.
pub type fmi3CompletedIntegratorStepTYPE = unsafe extern "C" fn(
    fmi3Instance,
    fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
) -> fmi3Status;
/// `fmi3SetTime`.
pub type fmi3SetTimeTYPE = unsafe extern "C" fn(fmi3Instance, fmi3Float64) -> fmi3Status;
/// `fmi3SetContinuousStates(instance, continuousStates, nContinuousStates)`.
pub type fmi3SetContinuousStatesTYPE =
    unsafe extern "C" fn(fmi3Instance, *const fmi3Float64, usize) -> fmi3Status;
/// `fmi3GetContinuousStateDerivatives(instance, derivatives, nContinuousStates)`.
pub type fmi3GetContinuousStateDerivativesTYPE =
    unsafe extern "C" fn(fmi3Instance, *mut fmi3Float64, usize) -> fmi3Status;
/// `fmi3GetEventIndicators(instance, eventIndicators, nEventIndicators)`.
pub type fmi3GetEventIndicatorsTYPE =
    unsafe extern "C" fn(fmi3Instance, *mut fmi3Float64, usize) -> fmi3Status;
/// `fmi3GetContinuousStates(instance, continuousStates, nContinuousStates)`.
pub type fmi3GetContinuousStatesTYPE =
    unsafe extern "C" fn(fmi3Instance, *mut fmi3Float64, usize) -> fmi3Status;
/// `fmi3GetNominalsOfContinuousStates(instance, nominals, nContinuousStates)`.
pub type fmi3GetNominalsOfContinuousStatesTYPE =
    unsafe extern "C" fn(fmi3Instance, *mut fmi3Float64, usize) -> fmi3Status;
/// `fmi3GetNumberOfEventIndicators(instance, nEventIndicators)`.
pub type fmi3GetNumberOfEventIndicatorsTYPE =
    unsafe extern "C" fn(fmi3Instance, *mut usize) -> fmi3Status;
/// `fmi3GetNumberOfContinuousStates(instance, nContinuousStates)`.
pub type fmi3GetNumberOfContinuousStatesTYPE =
    unsafe extern "C" fn(fmi3Instance, *mut usize) -> fmi3Status;

// Co-simulation.

/// `fmi3EnterStepMode`.
pub type fmi3EnterStepModeTYPE = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
/// `fmi3GetOutputDerivatives(instance, valueReferences, nValueReferences, orders, values,
/// nValues)`.
pub type fmi3GetOutputDerivativesTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3Int32,
    *mut fmi3Float64,
    usize,
) -> fmi3Status;
/// `fmi3DoStep(instance, currentCommunicationPoint, communicationStepSize,
/// noSetFMUStatePriorToCurrentPoint, eventHandlingNeeded, terminateSimulation, earlyReturn,
/// lastSuccessfulTime)`.
pub type fmi3DoStepTYPE = unsafe extern "C" fn(
    fmi3Instance,
    fmi3Float64,
    fmi3Float64,
    fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Float64,
) -> fmi3Status;

// Scheduled execution.

/// `fmi3ActivateModelPartition(instance, clockReference, activationTime)`.
pub type fmi3ActivateModelPartitionTYPE =
    unsafe extern "C" fn(fmi3Instance, fmi3ValueReference, fmi3Float64) -> fmi3Status;

/// The names of the functions an FMI 3.0 co-simulation FMU exports (the common ones and
/// those of co-simulation), as `fmi3Functions.h` names them.
pub const CO_SIMULATION_SYMBOLS: &[&str] = &[
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateCoSimulation",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_match_the_header() {
        // C bool is one byte; uint32_t value references; enums are int.
        assert_eq!(std::mem::size_of::<fmi3Boolean>(), 1);
        assert_eq!(std::mem::size_of::<fmi3Clock>(), 1);
        assert_eq!(std::mem::size_of::<fmi3ValueReference>(), 4);
        assert_eq!(
            std::mem::size_of::<fmi3Status>(),
            std::mem::size_of::<c_int>()
        );
        assert_eq!(fmi3Status::Fatal.name(), Some("fmi3Fatal"));
        assert_eq!(fmi3Status(9).name(), None);
        assert!(fmi3Status::Discard < fmi3Status::Error);
    }
}
