//! The FMU's shared library and its 34 fmi2 functions, resolved once at load.

use std::ffi::c_void;
use std::path::Path;

use fmi::*;

/// Declares [`Functions`] with one typed pointer per fmi2 function and its loader.
macro_rules! functions {
    ($($field:ident: $ty:ident = $symbol:literal,)*) => {
        /// Every function of the FMI 2.0 co-simulation interface.
        #[allow(non_snake_case)]
        pub(crate) struct Functions {
            $(pub $field: $ty,)*
        }

        /// The symbols [`Functions`] resolves, in declaration order.
        #[cfg(test)]
        pub(crate) const SYMBOLS: &[&str] = &[$($symbol),*];

        impl Functions {
            /// Resolve every function.
            ///
            /// # Safety
            /// The library is an FMI 2.0 binary: each symbol has the signature of its type.
            unsafe fn resolve(lib: &libloading::Library) -> Result<Functions, &'static str> {
                Ok(Functions {
                    // SAFETY: by this function's contract each symbol has the declared type;
                    // the pointer is copied out and stays valid while `lib` is loaded.
                    $($field: unsafe { *lib.get::<$ty>(concat!($symbol, "\0").as_bytes()).map_err(|_| $symbol)? },)*
                })
            }
        }
    };
}

functions! {
    get_types_platform: fmi2GetTypesPlatformTYPE = "fmi2GetTypesPlatform",
    get_version: fmi2GetVersionTYPE = "fmi2GetVersion",
    set_debug_logging: fmi2SetDebugLoggingTYPE = "fmi2SetDebugLogging",
    instantiate: fmi2InstantiateTYPE = "fmi2Instantiate",
    free_instance: fmi2FreeInstanceTYPE = "fmi2FreeInstance",
    setup_experiment: fmi2SetupExperimentTYPE = "fmi2SetupExperiment",
    enter_initialization_mode: fmi2EnterInitializationModeTYPE = "fmi2EnterInitializationMode",
    exit_initialization_mode: fmi2ExitInitializationModeTYPE = "fmi2ExitInitializationMode",
    terminate: fmi2TerminateTYPE = "fmi2Terminate",
    reset: fmi2ResetTYPE = "fmi2Reset",
    get_real: fmi2GetRealTYPE = "fmi2GetReal",
    get_integer: fmi2GetIntegerTYPE = "fmi2GetInteger",
    get_boolean: fmi2GetBooleanTYPE = "fmi2GetBoolean",
    get_string: fmi2GetStringTYPE = "fmi2GetString",
    set_real: fmi2SetRealTYPE = "fmi2SetReal",
    set_integer: fmi2SetIntegerTYPE = "fmi2SetInteger",
    set_boolean: fmi2SetBooleanTYPE = "fmi2SetBoolean",
    set_string: fmi2SetStringTYPE = "fmi2SetString",
    get_fmu_state: fmi2GetFMUstateTYPE = "fmi2GetFMUstate",
    set_fmu_state: fmi2SetFMUstateTYPE = "fmi2SetFMUstate",
    free_fmu_state: fmi2FreeFMUstateTYPE = "fmi2FreeFMUstate",
    serialized_fmu_state_size: fmi2SerializedFMUstateSizeTYPE = "fmi2SerializedFMUstateSize",
    serialize_fmu_state: fmi2SerializeFMUstateTYPE = "fmi2SerializeFMUstate",
    de_serialize_fmu_state: fmi2DeSerializeFMUstateTYPE = "fmi2DeSerializeFMUstate",
    get_directional_derivative: fmi2GetDirectionalDerivativeTYPE = "fmi2GetDirectionalDerivative",
    set_real_input_derivatives: fmi2SetRealInputDerivativesTYPE = "fmi2SetRealInputDerivatives",
    get_real_output_derivatives: fmi2GetRealOutputDerivativesTYPE = "fmi2GetRealOutputDerivatives",
    do_step: fmi2DoStepTYPE = "fmi2DoStep",
    cancel_step: fmi2CancelStepTYPE = "fmi2CancelStep",
    get_status: fmi2GetStatusTYPE = "fmi2GetStatus",
    get_real_status: fmi2GetRealStatusTYPE = "fmi2GetRealStatus",
    get_integer_status: fmi2GetIntegerStatusTYPE = "fmi2GetIntegerStatus",
    get_boolean_status: fmi2GetBooleanStatusTYPE = "fmi2GetBooleanStatus",
    get_string_status: fmi2GetStringStatusTYPE = "fmi2GetStringStatus",
}

/// A loaded FMU binary. The functions are valid as long as this lives.
pub(crate) struct Library {
    pub functions: Functions,
    _library: libloading::Library,
}

/// Why a binary could not be used.
pub(crate) enum LoadError {
    /// `dlopen` failed.
    Open(String),
    /// These fmi2 functions are missing.
    Missing(Vec<&'static str>),
}

impl Library {
    /// `dlopen` the binary (binding every symbol now) and resolve all 34 fmi2 functions.
    pub fn load(path: &Path) -> Result<Library, LoadError> {
        #[cfg(unix)]
        // SAFETY: loading runs the library's initialisers; an FMU binary is trusted code the
        // user asked to run. RTLD_NOW reports unresolved dependencies here, not mid-run.
        let library: libloading::Library = unsafe {
            libloading::os::unix::Library::open(
                Some(path),
                libloading::os::unix::RTLD_NOW | libloading::os::unix::RTLD_LOCAL,
            )
        }
        .map_err(|e| LoadError::Open(e.to_string()))?
        .into();
        #[cfg(not(unix))]
        // SAFETY: as above.
        let library = unsafe { libloading::Library::new(path) }
            .map_err(|e| LoadError::Open(e.to_string()))?;

        // Report every missing symbol at once, in the standard's order.
        let missing: Vec<&'static str> = co_simulation_symbols()
            .filter(|name| {
                let symbol = format!("{name}\0");
                // SAFETY: only the address is looked up, nothing is called.
                unsafe { library.get::<*const c_void>(symbol.as_bytes()) }.is_err()
            })
            .collect();
        if !missing.is_empty() {
            return Err(LoadError::Missing(missing));
        }
        // SAFETY: the library exports every FMI 2.0 symbol; FMI fixes their signatures.
        let functions = unsafe { Functions::resolve(&library) }
            .map_err(|name| LoadError::Missing(vec![name]))?;
        Ok(Library {
            functions,
            _library: library,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolves_exactly_the_34_symbols_of_the_standard() {
        let mut ours: Vec<&str> = SYMBOLS.to_vec();
        let mut standard: Vec<&str> = co_simulation_symbols().collect();
        ours.sort_unstable();
        standard.sort_unstable();
        assert_eq!(ours, standard);
    }
}
