//! The FMI 3.0 co-simulation layer, beside the FMI 2.0 one and on the same [`crate::Model`],
//! variable table, instance, guard, logger and FMU states: a model exported with both
//! [`crate::export_fmi2!`] and [`crate::export_fmi3!`] is one library that an importer of
//! either version loads. What is FMI 3.0's own:
//!
//! - [`machine`]: the FMI 3.0 co-simulation state machine as one table;
//! - [`functions`]: the generic bodies of the 62 functions of the common and co-simulation
//!   interfaces, and of the 13 of model exchange and scheduled execution, which refuse
//!   (fmpy 0.3.32 resolves every fmi3 symbol of the header when it loads an FMI 3.0 binary);
//! - [`model_description`]: `modelDescription.xml` for FMI 3.0 from the same table
//!   (`instantiationToken` = the table's GUID, `Float64`/`Int32`/`Boolean`/`String`
//!   elements, and `time`, the independent variable FMI 3.0 requires, after the table's
//!   value references).
//!
//! Event mode, early return, intermediate update, clocks and structural parameters are
//! declared as not supported (`hasEventMode`, `mightReturnEarlyFromDoStep`,
//! `providesIntermediateUpdate`, `canReturnEarlyAfterIntermediateUpdate` all false);
//! `fmi3InstantiateCoSimulation` refuses `eventModeUsed` or `earlyReturnAllowed` true, and
//! the calls of those modes are illegal in every state. Arrays are not supported: one value
//! per value reference.
pub mod functions;
pub mod machine;
pub mod model_description;

pub use functions::time_vr;
pub use model_description::model_description_xml3;

/// The path of the library inside an FMI 3.0 archive (FMI 3.0's platform tuple).
pub fn library_path_in_fmu3(model_identifier: &str) -> String {
    format!("binaries/x86_64-linux/{model_identifier}.so")
}

/// Export the FMI 3.0 co-simulation functions (and the refusing ones of the other
/// interfaces) for the model type `$model` in the module where the macro is invoked, with
/// their plain `fmi3*` names; once per cdylib. They are also ordinary Rust functions of that
/// module, so tests call them in-process.
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        $crate::__export_fmi3_body!($model);
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __export_fmi3_body {
    ($model:ty) => {
        use $crate::fmi2::ffi::fmi3::*;
        use $crate::fmi3::functions as __f3;
        use $crate::fmi3::machine::Call3 as __Call3;
        use $crate::VarType as __VarType;

        #[no_mangle]
        pub extern "C" fn fmi3GetVersion() -> *const ::std::ffi::c_char {
            c"3.0".as_ptr()
        }

        /// # Safety
        /// FMI 3.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetDebugLogging(
            instance: fmi3Instance,
            loggingOn: fmi3Boolean,
            nCategories: usize,
            categories: *const fmi3String,
        ) -> fmi3Status {
            // SAFETY: forwarded contract.
            unsafe {
                __f3::set_debug_logging::<$model>(instance, loggingOn, nCategories, categories)
            }
        }

        /// # Safety
        /// FMI 3.0 calling convention.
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
            // SAFETY: forwarded contract.
            unsafe {
                __f3::instantiate_co_simulation::<$model>(
                    instanceName,
                    instantiationToken,
                    resourcePath,
                    loggingOn,
                    eventModeUsed,
                    earlyReturnAllowed,
                    nRequiredIntermediateVariables,
                    instanceEnvironment,
                    logMessage,
                )
            }
        }

        /// # Safety
        /// FMI 3.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
            // SAFETY: forwarded contract.
            unsafe { __f3::free_instance::<$model>(instance) }
        }

        /// # Safety
        /// FMI 3.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3EnterInitializationMode(
            instance: fmi3Instance,
            _toleranceDefined: fmi3Boolean,
            _tolerance: fmi3Float64,
            startTime: fmi3Float64,
            stopTimeDefined: fmi3Boolean,
            stopTime: fmi3Float64,
        ) -> fmi3Status {
            // SAFETY: forwarded contract.
            unsafe {
                __f3::enter_initialization_mode::<$model>(
                    instance,
                    startTime,
                    stopTimeDefined,
                    stopTime,
                )
            }
        }

        /// # Safety
        /// FMI 3.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
            // SAFETY: forwarded contract.
            unsafe { __f3::exit_initialization_mode::<$model>(instance) }
        }

        /// # Safety
        /// FMI 3.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
            // SAFETY: forwarded contract.
            unsafe { __f3::terminate::<$model>(instance) }
        }

        /// # Safety
        /// FMI 3.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
            // SAFETY: forwarded contract.
            unsafe { __f3::reset::<$model>(instance) }
        }

        $crate::__fmi3_typed! { $model;
            fmi3GetFloat64, fmi3SetFloat64, fmi3Float64, __VarType::Float64,
                __Call3::GetFloat64, __Call3::SetFloat64,
                |v: $crate::Value| v.as_f64(), |x: fmi3Float64| $crate::Value::Float64(x);
            fmi3GetInt32, fmi3SetInt32, fmi3Int32, __VarType::Int32,
                __Call3::GetInt32, __Call3::SetInt32,
                |v: $crate::Value| v.as_i32(), |x: fmi3Int32| $crate::Value::Int32(x);
            fmi3GetBoolean, fmi3SetBoolean, fmi3Boolean, __VarType::Boolean,
                __Call3::GetBoolean, __Call3::SetBoolean,
                |v: $crate::Value| v.as_bool() as fmi3Boolean,
                |b: fmi3Boolean| $crate::Value::Boolean(b != fmi3False);
        }

        /// The pointers stay valid until the next call on the instance.
        ///
        /// # Safety
        /// FMI 3.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetString(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *mut fmi3String,
            nValues: usize,
        ) -> fmi3Status {
            // SAFETY: forwarded contract.
            unsafe {
                __f3::get_string::<$model>(
                    instance,
                    valueReferences,
                    nValueReferences,
                    values,
                    nValues,
                )
            }
        }

        /// # Safety
        /// FMI 3.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetString(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *const fmi3String,
            nValues: usize,
        ) -> fmi3Status {
            // SAFETY: forwarded contract.
            unsafe {
                __f3::set_string::<$model>(
                    instance,
                    valueReferences,
                    nValueReferences,
                    values,
                    nValues,
                )
            }
        }

        $crate::__fmi3_no_variables_of_type! { $model;
            fmi3GetFloat32, fmi3SetFloat32, fmi3Float32, "Float32";
            fmi3GetInt8, fmi3SetInt8, fmi3Int8, "Int8";
            fmi3GetUInt8, fmi3SetUInt8, fmi3UInt8, "UInt8";
            fmi3GetInt16, fmi3SetInt16, fmi3Int16, "Int16";
            fmi3GetUInt16, fmi3SetUInt16, fmi3UInt16, "UInt16";
            fmi3GetUInt32, fmi3SetUInt32, fmi3UInt32, "UInt32";
            fmi3GetInt64, fmi3SetInt64, fmi3Int64, "Int64";
            fmi3GetUInt64, fmi3SetUInt64, fmi3UInt64, "UInt64";
        }

        /// # Safety
        /// FMI 3.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetBinary(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            _valueSizes: *mut usize,
            _values: *mut fmi3Binary,
            _nValues: usize,
        ) -> fmi3Status {
            // SAFETY: forwarded contract.
            unsafe {
                __f3::no_such_type::<$model>(
                    instance,
                    __Call3::GetOther("fmi3GetBinary"),
                    "Binary",
                    valueReferences,
                    nValueReferences,
                )
            }
        }

        /// # Safety
        /// FMI 3.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetBinary(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            _valueSizes: *const usize,
            _values: *const fmi3Binary,
            _nValues: usize,
        ) -> fmi3Status {
            // SAFETY: forwarded contract.
            unsafe {
                __f3::no_such_type::<$model>(
                    instance,
                    __Call3::SetOther("fmi3SetBinary"),
                    "Binary",
                    valueReferences,
                    nValueReferences,
                )
            }
        }

        $crate::__fmi3_refused! { $model;
            fmi3GetClock, __Call3::GetClock, "this FMU has no clocks",
                (vrs: *const fmi3ValueReference, n: usize, values: *mut fmi3Clock);
            fmi3SetClock, __Call3::SetClock, "this FMU has no clocks",
                (vrs: *const fmi3ValueReference, n: usize, values: *const fmi3Clock);
            fmi3GetNumberOfVariableDependencies, __Call3::GetNumberOfVariableDependencies,
                "not provided by this FMU (its ModelStructure declares no dependencies)",
                (vr: fmi3ValueReference, n: *mut usize);
            fmi3GetVariableDependencies, __Call3::GetVariableDependencies,
                "not provided by this FMU (its ModelStructure declares no dependencies)",
                (dependent: fmi3ValueReference, element_indices_of_dependent: *mut usize,
                 independents: *mut fmi3ValueReference,
                 element_indices_of_independents: *mut usize,
                 dependency_kinds: *mut fmi3DependencyKind, n: usize);
            fmi3GetDirectionalDerivative, __Call3::GetDirectionalDerivative,
                "not provided by this FMU (providesDirectionalDerivatives=\"false\")",
                (unknowns: *const fmi3ValueReference, n_unknowns: usize,
                 knowns: *const fmi3ValueReference, n_knowns: usize, seed: *const fmi3Float64,
                 n_seed: usize, sensitivity: *mut fmi3Float64, n_sensitivity: usize);
            fmi3GetAdjointDerivative, __Call3::GetAdjointDerivative,
                "not provided by this FMU (providesAdjointDerivatives=\"false\")",
                (unknowns: *const fmi3ValueReference, n_unknowns: usize,
                 knowns: *const fmi3ValueReference, n_knowns: usize, seed: *const fmi3Float64,
                 n_seed: usize, sensitivity: *mut fmi3Float64, n_sensitivity: usize);
            fmi3GetOutputDerivatives, __Call3::GetOutputDerivatives,
                "not provided by this FMU (maxOutputDerivativeOrder=\"0\")",
                (vrs: *const fmi3ValueReference, n_vrs: usize, orders: *const fmi3Int32,
                 values: *mut fmi3Float64, n_values: usize);
            fmi3EnterConfigurationMode, __Call3::EnterConfigurationMode,
                "this FMU has no structural parameters", ();
            fmi3ExitConfigurationMode, __Call3::ExitConfigurationMode,
                "this FMU has no structural parameters", ();
            fmi3GetIntervalDecimal, __Call3::ClockTiming("fmi3GetIntervalDecimal"),
                "this FMU has no clocks",
                (vrs: *const fmi3ValueReference, n: usize, intervals: *mut fmi3Float64,
                 qualifiers: *mut fmi3IntervalQualifier);
            fmi3GetIntervalFraction, __Call3::ClockTiming("fmi3GetIntervalFraction"),
                "this FMU has no clocks",
                (vrs: *const fmi3ValueReference, n: usize, counters: *mut fmi3UInt64,
                 resolutions: *mut fmi3UInt64, qualifiers: *mut fmi3IntervalQualifier);
            fmi3GetShiftDecimal, __Call3::ClockTiming("fmi3GetShiftDecimal"),
                "this FMU has no clocks",
                (vrs: *const fmi3ValueReference, n: usize, shifts: *mut fmi3Float64);
            fmi3GetShiftFraction, __Call3::ClockTiming("fmi3GetShiftFraction"),
                "this FMU has no clocks",
                (vrs: *const fmi3ValueReference, n: usize, counters: *mut fmi3UInt64,
                 resolutions: *mut fmi3UInt64);
            fmi3SetIntervalDecimal, __Call3::ClockTiming("fmi3SetIntervalDecimal"),
                "this FMU has no clocks",
                (vrs: *const fmi3ValueReference, n: usize, intervals: *const fmi3Float64);
            fmi3SetIntervalFraction, __Call3::ClockTiming("fmi3SetIntervalFraction"),
                "this FMU has no clocks",
                (vrs: *const fmi3ValueReference, n: usize, counters: *const fmi3UInt64,
                 resolutions: *const fmi3UInt64);
            fmi3SetShiftDecimal, __Call3::ClockTiming("fmi3SetShiftDecimal"),
                "this FMU has no clocks",
                (vrs: *const fmi3ValueReference, n: usize, shifts: *const fmi3Float64);
            fmi3SetShiftFraction, __Call3::ClockTiming("fmi3SetShiftFraction"),
                "this FMU has no clocks",
                (vrs: *const fmi3ValueReference, n: usize, counters: *const fmi3UInt64,
                 resolutions: *const fmi3UInt64);
            fmi3EnterEventMode, __Call3::EnterEventMode, "this FMU has no event mode", ();
            fmi3EvaluateDiscreteStates, __Call3::EvaluateDiscreteStates,
                "this FMU has no event mode", ();
            fmi3UpdateDiscreteStates, __Call3::UpdateDiscreteStates,
                "this FMU has no event mode",
                (discrete_states_need_update: *mut fmi3Boolean,
                 terminate_simulation: *mut fmi3Boolean,
                 nominals_of_continuous_states_changed: *mut fmi3Boolean,
                 values_of_continuous_states_changed: *mut fmi3Boolean,
                 next_event_time_defined: *mut fmi3Boolean, next_event_time: *mut fmi3Float64);
            fmi3EnterStepMode, __Call3::EnterStepMode,
                "this FMU has no event mode: fmi3ExitInitializationMode leads to Step Mode", ();
            fmi3EnterContinuousTimeMode, __Call3::OtherInterface("fmi3EnterContinuousTimeMode"),
                __f3::CO_SIMULATION_ONLY, ();
            fmi3CompletedIntegratorStep, __Call3::OtherInterface("fmi3CompletedIntegratorStep"),
                __f3::CO_SIMULATION_ONLY,
                (no_set_prior: fmi3Boolean, enter_event_mode: *mut fmi3Boolean,
                 terminate: *mut fmi3Boolean);
            fmi3SetTime, __Call3::OtherInterface("fmi3SetTime"), __f3::CO_SIMULATION_ONLY,
                (time: fmi3Float64);
            fmi3SetContinuousStates, __Call3::OtherInterface("fmi3SetContinuousStates"),
                __f3::CO_SIMULATION_ONLY, (states: *const fmi3Float64, n: usize);
            fmi3GetContinuousStateDerivatives,
                __Call3::OtherInterface("fmi3GetContinuousStateDerivatives"),
                __f3::CO_SIMULATION_ONLY, (derivatives: *mut fmi3Float64, n: usize);
            fmi3GetEventIndicators, __Call3::OtherInterface("fmi3GetEventIndicators"),
                __f3::CO_SIMULATION_ONLY, (indicators: *mut fmi3Float64, n: usize);
            fmi3GetContinuousStates, __Call3::OtherInterface("fmi3GetContinuousStates"),
                __f3::CO_SIMULATION_ONLY, (states: *mut fmi3Float64, n: usize);
            fmi3GetNominalsOfContinuousStates,
                __Call3::OtherInterface("fmi3GetNominalsOfContinuousStates"),
                __f3::CO_SIMULATION_ONLY, (nominals: *mut fmi3Float64, n: usize);
            fmi3GetNumberOfEventIndicators,
                __Call3::OtherInterface("fmi3GetNumberOfEventIndicators"),
                __f3::CO_SIMULATION_ONLY, (n: *mut usize);
            fmi3GetNumberOfContinuousStates,
                __Call3::OtherInterface("fmi3GetNumberOfContinuousStates"),
                __f3::CO_SIMULATION_ONLY, (n: *mut usize);
            fmi3ActivateModelPartition, __Call3::OtherInterface("fmi3ActivateModelPartition"),
                __f3::CO_SIMULATION_ONLY, (clock: fmi3ValueReference, time: fmi3Float64);
        }

        /// # Safety
        /// FMI 3.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetFMUState(
            instance: fmi3Instance,
            FMUState: *mut fmi3FMUState,
        ) -> fmi3Status {
            // SAFETY: forwarded contract.
            unsafe { __f3::get_fmu_state::<$model>(instance, FMUState) }
        }

        /// # Safety
        /// FMI 3.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetFMUState(
            instance: fmi3Instance,
            FMUState: fmi3FMUState,
        ) -> fmi3Status {
            // SAFETY: forwarded contract.
            unsafe { __f3::set_fmu_state::<$model>(instance, FMUState) }
        }

        /// # Safety
        /// FMI 3.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3FreeFMUState(
            instance: fmi3Instance,
            FMUState: *mut fmi3FMUState,
        ) -> fmi3Status {
            // SAFETY: forwarded contract.
            unsafe { __f3::free_fmu_state::<$model>(instance, FMUState) }
        }

        /// # Safety
        /// FMI 3.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
            instance: fmi3Instance,
            FMUState: fmi3FMUState,
            size: *mut usize,
        ) -> fmi3Status {
            // SAFETY: forwarded contract.
            unsafe { __f3::serialized_fmu_state_size::<$model>(instance, FMUState, size) }
        }

        /// # Safety
        /// FMI 3.0 calling convention: the buffer holds `size` bytes.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SerializeFMUState(
            instance: fmi3Instance,
            FMUState: fmi3FMUState,
            serializedState: *mut fmi3Byte,
            size: usize,
        ) -> fmi3Status {
            // SAFETY: forwarded contract.
            unsafe {
                __f3::serialize_fmu_state::<$model>(instance, FMUState, serializedState, size)
            }
        }

        /// # Safety
        /// FMI 3.0 calling convention: the buffer holds `size` bytes.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3DeserializeFMUState(
            instance: fmi3Instance,
            serializedState: *const fmi3Byte,
            size: usize,
            FMUState: *mut fmi3FMUState,
        ) -> fmi3Status {
            // SAFETY: forwarded contract.
            unsafe {
                __f3::deserialize_fmu_state::<$model>(instance, serializedState, size, FMUState)
            }
        }

        /// # Safety
        /// FMI 3.0 calling convention.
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
            // SAFETY: forwarded contract.
            unsafe {
                __f3::do_step::<$model>(
                    instance,
                    currentCommunicationPoint,
                    communicationStepSize,
                    eventHandlingNeeded,
                    terminateSimulation,
                    earlyReturn,
                    lastSuccessfulTime,
                )
            }
        }

        /// Model exchange is not implemented: logs why and returns NULL.
        ///
        /// # Safety
        /// FMI 3.0 calling convention.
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
            // SAFETY: forwarded contract.
            unsafe {
                __f3::refuse_instantiation(
                    "fmi3InstantiateModelExchange",
                    instanceName,
                    instanceEnvironment,
                    logMessage,
                    loggingOn,
                )
            }
        }

        /// Scheduled execution is not implemented: logs why and returns NULL.
        ///
        /// # Safety
        /// FMI 3.0 calling convention.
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
            // SAFETY: forwarded contract.
            unsafe {
                __f3::refuse_instantiation(
                    "fmi3InstantiateScheduledExecution",
                    instanceName,
                    instanceEnvironment,
                    logMessage,
                    loggingOn,
                )
            }
        }
    };
}

/// The getter and the setter of each type the frame has variables of.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_typed {
    ($model:ty; $($get:ident, $set:ident, $t:ty, $ty:expr, $call_get:expr, $call_set:expr, $to:expr, $from:expr;)*) => {$(
        /// # Safety
        /// FMI 3.0 calling convention: the arrays hold nValueReferences and nValues elements.
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *mut $t,
            nValues: usize,
        ) -> fmi3Status {
            // SAFETY: forwarded contract.
            unsafe {
                __f3::get::<$model, $t>(
                    instance, $call_get, $ty, valueReferences, nValueReferences, values, nValues, $to,
                )
            }
        }

        /// # Safety
        /// FMI 3.0 calling convention: the arrays hold nValueReferences and nValues elements.
        #[no_mangle]
        pub unsafe extern "C" fn $set(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *const $t,
            nValues: usize,
        ) -> fmi3Status {
            // SAFETY: forwarded contract.
            unsafe {
                __f3::set::<$model, $t>(
                    instance, $call_set, $ty, valueReferences, nValueReferences, values, nValues, $from,
                )
            }
        }
    )*};
}

/// Getters and setters of the types the frame has no variables of: every value reference is
/// refused, naming the variable it does belong to.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_no_variables_of_type {
    ($model:ty; $($get:ident, $set:ident, $t:ty, $name:literal;)*) => {$(
        /// # Safety
        /// FMI 3.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            _values: *mut $t,
            _nValues: usize,
        ) -> fmi3Status {
            // SAFETY: forwarded contract.
            unsafe {
                __f3::no_such_type::<$model>(
                    instance, __Call3::GetOther(stringify!($get)), $name, valueReferences,
                    nValueReferences,
                )
            }
        }

        /// # Safety
        /// FMI 3.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn $set(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            _values: *const $t,
            _nValues: usize,
        ) -> fmi3Status {
            // SAFETY: forwarded contract.
            unsafe {
                __f3::no_such_type::<$model>(
                    instance, __Call3::SetOther(stringify!($set)), $name, valueReferences,
                    nValueReferences,
                )
            }
        }
    )*};
}

/// Calls on an instance that are refused whatever their arguments, saying why (modes the
/// FMU has not, derivatives it does not provide, other interfaces).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_refused {
    ($model:ty; $($name:ident, $call:expr, $why:expr, ($($arg:ident: $t:ty),*);)*) => {$(
        /// Refused (see the message).
        ///
        /// # Safety
        /// FMI 3.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn $name(instance: fmi3Instance, $($arg: $t),*) -> fmi3Status {
            $(let _ = $arg;)*
            // SAFETY: forwarded contract.
            unsafe { __f3::refuse::<$model>(instance, $call, $why) }
        }
    )*};
}
