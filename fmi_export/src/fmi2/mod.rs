//! The FMI 2.0 co-simulation layer: the generic bodies of the 34 functions around the shared
//! [`crate::instance::Instance`] (with the guard, the logger and the FMU states of the
//! crate root) and the generated `modelDescription.xml`.
//!
//! Behaviour worth knowing as an importer, common to every FMU of the frame:
//! - No function returns fmi2Pending; fmi2CancelStep is never legal.
//! - fmi2GetDirectionalDerivative, fmi2SetRealInputDerivatives and
//!   fmi2GetRealOutputDerivatives are declared as not provided and return fmi2Error.
//! - The log categories are `logEvents` (debug logging), `logStatusWarning` and
//!   `logStatusError`; the logger is always called with `"%s"` as the format.
pub mod functions;
pub mod model_description;

pub use crate::instance::Instance;
pub use model_description::{model_description_xml, Description};

/// The FMI 2.0 C types, for the code [`crate::export_fmi2!`] generates.
pub use fmi as ffi;

#[doc(hidden)]
#[macro_export]
macro_rules! __export_fmi2_body {
    ($model:ty) => {
        use $crate::fmi2::ffi::*;
        use $crate::fmi2::functions as __f;
        use $crate::machine::Call as __Call;

        #[no_mangle]
        pub extern "C" fn fmi2GetTypesPlatform() -> *const ::std::ffi::c_char {
            c"default".as_ptr()
        }

        #[no_mangle]
        pub extern "C" fn fmi2GetVersion() -> *const ::std::ffi::c_char {
            c"2.0".as_ptr()
        }

        /// # Safety
        /// FMI 2.0 calling convention; `functions` is read only during this call.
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
            // SAFETY: forwarded contract.
            unsafe {
                __f::instantiate::<$model>(
                    instanceName,
                    fmuType,
                    fmuGUID,
                    fmuResourceLocation,
                    functions,
                    loggingOn,
                )
            }
        }

        /// # Safety
        /// FMI 2.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
            // SAFETY: forwarded contract.
            unsafe { __f::free_instance::<$model>(c) }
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
            unsafe { __f::set_debug_logging::<$model>(c, loggingOn, nCategories, categories) }
        }

        /// # Safety
        /// FMI 2.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetupExperiment(
            c: fmi2Component,
            _toleranceDefined: fmi2Boolean,
            _tolerance: fmi2Real,
            startTime: fmi2Real,
            stopTimeDefined: fmi2Boolean,
            stopTime: fmi2Real,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::setup_experiment::<$model>(c, startTime, stopTimeDefined, stopTime) }
        }

        /// # Safety
        /// FMI 2.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::enter_initialization_mode::<$model>(c) }
        }

        /// # Safety
        /// FMI 2.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::exit_initialization_mode::<$model>(c) }
        }

        /// # Safety
        /// FMI 2.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::terminate::<$model>(c) }
        }

        /// # Safety
        /// FMI 2.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::reset::<$model>(c) }
        }

        /// # Safety
        /// FMI 2.0 calling convention: both arrays hold nvr elements.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetReal(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut fmi2Real,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::get_real::<$model>(c, vr, nvr, value) }
        }

        /// # Safety
        /// FMI 2.0 calling convention: both arrays hold nvr elements.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetInteger(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut fmi2Integer,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::get_integer::<$model>(c, vr, nvr, value) }
        }

        /// # Safety
        /// FMI 2.0 calling convention: both arrays hold nvr elements.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetBoolean(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut fmi2Boolean,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::get_boolean::<$model>(c, vr, nvr, value) }
        }

        /// The pointers stay valid until the next call on the instance.
        ///
        /// # Safety
        /// FMI 2.0 calling convention: both arrays hold nvr elements.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetString(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut fmi2String,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::get_string::<$model>(c, vr, nvr, value) }
        }

        /// # Safety
        /// FMI 2.0 calling convention: both arrays hold nvr elements.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetReal(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const fmi2Real,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::set_real::<$model>(c, vr, nvr, value) }
        }

        /// # Safety
        /// FMI 2.0 calling convention: both arrays hold nvr elements.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetInteger(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const fmi2Integer,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::set_integer::<$model>(c, vr, nvr, value) }
        }

        /// Any non-zero fmi2Boolean is true.
        ///
        /// # Safety
        /// FMI 2.0 calling convention: both arrays hold nvr elements.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetBoolean(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const fmi2Boolean,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::set_boolean::<$model>(c, vr, nvr, value) }
        }

        /// # Safety
        /// FMI 2.0 calling convention: both arrays hold nvr elements.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetString(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const fmi2String,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::set_string::<$model>(c, vr, nvr, value) }
        }

        /// # Safety
        /// FMI 2.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetFMUstate(
            c: fmi2Component,
            FMUstate: *mut fmi2FMUstate,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::get_fmu_state::<$model>(c, FMUstate) }
        }

        /// # Safety
        /// FMI 2.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetFMUstate(
            c: fmi2Component,
            FMUstate: fmi2FMUstate,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::set_fmu_state::<$model>(c, FMUstate) }
        }

        /// # Safety
        /// FMI 2.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2FreeFMUstate(
            c: fmi2Component,
            FMUstate: *mut fmi2FMUstate,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::free_fmu_state::<$model>(c, FMUstate) }
        }

        /// # Safety
        /// FMI 2.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
            c: fmi2Component,
            FMUstate: fmi2FMUstate,
            size: *mut usize,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::serialized_fmu_state_size::<$model>(c, FMUstate, size) }
        }

        /// # Safety
        /// FMI 2.0 calling convention: the buffer holds `size` bytes.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SerializeFMUstate(
            c: fmi2Component,
            FMUstate: fmi2FMUstate,
            serializedState: *mut fmi2Byte,
            size: usize,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::serialize_fmu_state::<$model>(c, FMUstate, serializedState, size) }
        }

        /// # Safety
        /// FMI 2.0 calling convention: the buffer holds `size` bytes.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
            c: fmi2Component,
            serializedState: *const fmi2Byte,
            size: usize,
            FMUstate: *mut fmi2FMUstate,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::deserialize_fmu_state::<$model>(c, serializedState, size, FMUstate) }
        }

        /// Not provided (`providesDirectionalDerivative="false"`): fmi2Error.
        ///
        /// # Safety
        /// FMI 2.0 calling convention.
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
            // SAFETY: forwarded contract.
            unsafe {
                __f::not_provided::<$model>(
                    c,
                    __Call::GetDirectionalDerivative,
                    "not provided by this FMU (providesDirectionalDerivative=\"false\")",
                )
            }
        }

        /// Not provided (`canInterpolateInputs="false"`): fmi2Error.
        ///
        /// # Safety
        /// FMI 2.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
            c: fmi2Component,
            _vr: *const fmi2ValueReference,
            _nvr: usize,
            _order: *const fmi2Integer,
            _value: *const fmi2Real,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe {
                __f::not_provided::<$model>(
                    c,
                    __Call::SetRealInputDerivatives,
                    "not provided by this FMU (canInterpolateInputs=\"false\")",
                )
            }
        }

        /// Not provided (`maxOutputDerivativeOrder="0"`): fmi2Error.
        ///
        /// # Safety
        /// FMI 2.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
            c: fmi2Component,
            _vr: *const fmi2ValueReference,
            _nvr: usize,
            _order: *const fmi2Integer,
            _value: *mut fmi2Real,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe {
                __f::not_provided::<$model>(
                    c,
                    __Call::GetRealOutputDerivatives,
                    "not provided by this FMU (maxOutputDerivativeOrder=\"0\")",
                )
            }
        }

        /// # Safety
        /// FMI 2.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2DoStep(
            c: fmi2Component,
            currentCommunicationPoint: fmi2Real,
            communicationStepSize: fmi2Real,
            _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::do_step::<$model>(c, currentCommunicationPoint, communicationStepSize) }
        }

        /// fmi2DoStep is synchronous, so there is never a step to cancel: always illegal.
        ///
        /// # Safety
        /// FMI 2.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe {
                __f::not_provided::<$model>(c, __Call::CancelStep, "no asynchronous step to cancel")
            }
        }

        /// Only after fmi2DoStep returned fmi2Pending, which never happens: fmi2Error.
        ///
        /// # Safety
        /// FMI 2.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetStatus(
            c: fmi2Component,
            s: fmi2StatusKind,
            _value: *mut fmi2Status,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::get_status::<$model>(c, s) }
        }

        /// fmi2LastSuccessfulTime: the end of the last completed step (the start time before
        /// any).
        ///
        /// # Safety
        /// FMI 2.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetRealStatus(
            c: fmi2Component,
            s: fmi2StatusKind,
            value: *mut fmi2Real,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::get_real_status::<$model>(c, s, value) }
        }

        /// No status kind is defined for Integer: fmi2Error.
        ///
        /// # Safety
        /// FMI 2.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetIntegerStatus(
            c: fmi2Component,
            s: fmi2StatusKind,
            _value: *mut fmi2Integer,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::get_integer_status::<$model>(c, s) }
        }

        /// fmi2Terminated: true after a step discarded for good.
        ///
        /// # Safety
        /// FMI 2.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetBooleanStatus(
            c: fmi2Component,
            s: fmi2StatusKind,
            value: *mut fmi2Boolean,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::get_boolean_status::<$model>(c, s, value) }
        }

        /// fmi2PendingStatus exists only during an asynchronous step: fmi2Error.
        ///
        /// # Safety
        /// FMI 2.0 calling convention.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetStringStatus(
            c: fmi2Component,
            s: fmi2StatusKind,
            _value: *mut fmi2String,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { __f::get_string_status::<$model>(c, s) }
        }
    };
}
