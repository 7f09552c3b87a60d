//! The FMU's shared library and its functions, resolved once at load: the 34 fmi2 functions
//! of an FMI 2.0 binary, or the 62 common and co-simulation fmi3 functions of an FMI 3.0 one.

use std::ffi::c_void;
use std::path::Path;

use fmi::fmi3::*;
use fmi::*;

/// Declares a struct with one typed pointer per function, its loader and its symbol list.
macro_rules! functions {
    ($(#[$doc:meta])* $name:ident, $symbols:ident; $($field:ident: $ty:ident = $symbol:literal,)*) => {
        $(#[$doc])*
        // Every function is resolved (a binary lacking one is refused), not every one called.
        #[allow(non_snake_case, dead_code)]
        pub(crate) struct $name {
            $(pub $field: $ty,)*
        }

        /// The symbols the struct resolves, in declaration order.
        #[cfg(test)]
        pub(crate) const $symbols: &[&str] = &[$($symbol),*];

        impl $name {
            /// Resolve every function.
            ///
            /// # Safety
            /// Each symbol the library exports has the signature of its type (the standard fixes them).
            unsafe fn resolve(lib: &libloading::Library) -> Result<$name, &'static str> {
                Ok($name {
                    // SAFETY: by this function's contract each symbol has the declared type;
                    // the pointer is copied out and stays valid while `lib` is loaded.
                    $($field: unsafe { *lib.get::<$ty>(concat!($symbol, "\0").as_bytes()).map_err(|_| $symbol)? },)*
                })
            }
        }
    };
}

functions! {
    /// Every function of the FMI 2.0 co-simulation interface.
    Functions, SYMBOLS;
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

functions! {
    /// Every function of the FMI 3.0 common and co-simulation interfaces.
    Functions3, SYMBOLS3;
    get_version: fmi3GetVersionTYPE = "fmi3GetVersion",
    set_debug_logging: fmi3SetDebugLoggingTYPE = "fmi3SetDebugLogging",
    instantiate_co_simulation: fmi3InstantiateCoSimulationTYPE = "fmi3InstantiateCoSimulation",
    free_instance: fmi3FreeInstanceTYPE = "fmi3FreeInstance",
    enter_initialization_mode: fmi3EnterInitializationModeTYPE = "fmi3EnterInitializationMode",
    exit_initialization_mode: fmi3ExitInitializationModeTYPE = "fmi3ExitInitializationMode",
    enter_event_mode: fmi3EnterEventModeTYPE = "fmi3EnterEventMode",
    terminate: fmi3TerminateTYPE = "fmi3Terminate",
    reset: fmi3ResetTYPE = "fmi3Reset",
    get_float32: fmi3GetFloat32TYPE = "fmi3GetFloat32",
    get_float64: fmi3GetFloat64TYPE = "fmi3GetFloat64",
    get_int8: fmi3GetInt8TYPE = "fmi3GetInt8",
    get_uint8: fmi3GetUInt8TYPE = "fmi3GetUInt8",
    get_int16: fmi3GetInt16TYPE = "fmi3GetInt16",
    get_uint16: fmi3GetUInt16TYPE = "fmi3GetUInt16",
    get_int32: fmi3GetInt32TYPE = "fmi3GetInt32",
    get_uint32: fmi3GetUInt32TYPE = "fmi3GetUInt32",
    get_int64: fmi3GetInt64TYPE = "fmi3GetInt64",
    get_uint64: fmi3GetUInt64TYPE = "fmi3GetUInt64",
    get_boolean: fmi3GetBooleanTYPE = "fmi3GetBoolean",
    get_string: fmi3GetStringTYPE = "fmi3GetString",
    get_binary: fmi3GetBinaryTYPE = "fmi3GetBinary",
    get_clock: fmi3GetClockTYPE = "fmi3GetClock",
    set_float32: fmi3SetFloat32TYPE = "fmi3SetFloat32",
    set_float64: fmi3SetFloat64TYPE = "fmi3SetFloat64",
    set_int8: fmi3SetInt8TYPE = "fmi3SetInt8",
    set_uint8: fmi3SetUInt8TYPE = "fmi3SetUInt8",
    set_int16: fmi3SetInt16TYPE = "fmi3SetInt16",
    set_uint16: fmi3SetUInt16TYPE = "fmi3SetUInt16",
    set_int32: fmi3SetInt32TYPE = "fmi3SetInt32",
    set_uint32: fmi3SetUInt32TYPE = "fmi3SetUInt32",
    set_int64: fmi3SetInt64TYPE = "fmi3SetInt64",
    set_uint64: fmi3SetUInt64TYPE = "fmi3SetUInt64",
    set_boolean: fmi3SetBooleanTYPE = "fmi3SetBoolean",
    set_string: fmi3SetStringTYPE = "fmi3SetString",
    set_binary: fmi3SetBinaryTYPE = "fmi3SetBinary",
    set_clock: fmi3SetClockTYPE = "fmi3SetClock",
    get_number_of_variable_dependencies: fmi3GetNumberOfVariableDependenciesTYPE = "fmi3GetNumberOfVariableDependencies",
    get_variable_dependencies: fmi3GetVariableDependenciesTYPE = "fmi3GetVariableDependencies",
    get_fmu_state: fmi3GetFMUStateTYPE = "fmi3GetFMUState",
    set_fmu_state: fmi3SetFMUStateTYPE = "fmi3SetFMUState",
    free_fmu_state: fmi3FreeFMUStateTYPE = "fmi3FreeFMUState",
    serialized_fmu_state_size: fmi3SerializedFMUStateSizeTYPE = "fmi3SerializedFMUStateSize",
    serialize_fmu_state: fmi3SerializeFMUStateTYPE = "fmi3SerializeFMUState",
    deserialize_fmu_state: fmi3DeserializeFMUStateTYPE = "fmi3DeserializeFMUState",
    get_directional_derivative: fmi3GetDirectionalDerivativeTYPE = "fmi3GetDirectionalDerivative",
    get_adjoint_derivative: fmi3GetAdjointDerivativeTYPE = "fmi3GetAdjointDerivative",
    enter_configuration_mode: fmi3EnterConfigurationModeTYPE = "fmi3EnterConfigurationMode",
    exit_configuration_mode: fmi3ExitConfigurationModeTYPE = "fmi3ExitConfigurationMode",
    get_interval_decimal: fmi3GetIntervalDecimalTYPE = "fmi3GetIntervalDecimal",
    get_interval_fraction: fmi3GetIntervalFractionTYPE = "fmi3GetIntervalFraction",
    get_shift_decimal: fmi3GetShiftDecimalTYPE = "fmi3GetShiftDecimal",
    get_shift_fraction: fmi3GetShiftFractionTYPE = "fmi3GetShiftFraction",
    set_interval_decimal: fmi3SetIntervalDecimalTYPE = "fmi3SetIntervalDecimal",
    set_interval_fraction: fmi3SetIntervalFractionTYPE = "fmi3SetIntervalFraction",
    set_shift_decimal: fmi3SetShiftDecimalTYPE = "fmi3SetShiftDecimal",
    set_shift_fraction: fmi3SetShiftFractionTYPE = "fmi3SetShiftFraction",
    evaluate_discrete_states: fmi3EvaluateDiscreteStatesTYPE = "fmi3EvaluateDiscreteStates",
    update_discrete_states: fmi3UpdateDiscreteStatesTYPE = "fmi3UpdateDiscreteStates",
    enter_step_mode: fmi3EnterStepModeTYPE = "fmi3EnterStepMode",
    get_output_derivatives: fmi3GetOutputDerivativesTYPE = "fmi3GetOutputDerivatives",
    do_step: fmi3DoStepTYPE = "fmi3DoStep",
}

/// The function table of a loaded binary, by version.
pub(crate) enum Api {
    Fmi2(Box<Functions>),
    Fmi3(Box<Functions3>),
}

/// A loaded FMU binary. The functions are valid as long as this lives.
pub(crate) struct Library {
    pub api: Api,
    _library: libloading::Library,
}

impl Library {
    /// The FMI 2.0 functions; only called for instances of an FMI 2.0 binary.
    pub fn functions(&self) -> &Functions {
        match &self.api {
            Api::Fmi2(f) => f,
            Api::Fmi3(_) => unreachable!("an FMI 2.0 call on an FMI 3.0 binary"),
        }
    }

    /// The FMI 3.0 functions; only called for instances of an FMI 3.0 binary.
    pub fn functions3(&self) -> &Functions3 {
        match &self.api {
            Api::Fmi3(f) => f,
            Api::Fmi2(_) => unreachable!("an FMI 3.0 call on an FMI 2.0 binary"),
        }
    }
}

/// Why a binary could not be used.
pub(crate) enum LoadError {
    /// `dlopen` failed.
    Open(String),
    /// These fmi2 functions are missing.
    Missing(Vec<&'static str>),
}

impl Library {
    /// `dlopen` the binary (binding every symbol now) and resolve all 34 fmi2 functions, or
    /// (`fmi3`) the 62 fmi3 functions of the common and co-simulation interfaces.
    pub fn load(path: &Path, fmi3: bool) -> Result<Library, LoadError> {
        #[cfg(unix)]
        // SAFETY: loading runs the library's initialisers; an FMU binary is trusted code the
        // user asked to run. RTLD_NOW reports unresolved dependencies here, not mid-run.
        let library: libloading::Library = unsafe {
            libloading::os::unix::Library::open(
                Some(path),
                libloading::os::unix::RTLD_NOW | libloading::os::unix::RTLD_LOCAL,
            )
        }
        .map_err(|e| LoadError::Open(explain_load_error(path, with_sources(&e))))?
        .into();
        #[cfg(not(unix))]
        // SAFETY: as above.
        let library = unsafe { libloading::Library::new(path) }
            .map_err(|e| LoadError::Open(explain_load_error(path, with_sources(&e))))?;

        // Report every missing symbol at once, in the standard's order.
        let symbols: Vec<&'static str> = if fmi3 {
            CO_SIMULATION_SYMBOLS.to_vec()
        } else {
            co_simulation_symbols().collect()
        };
        let missing: Vec<&'static str> = symbols
            .into_iter()
            .filter(|name| {
                let symbol = format!("{name}\0");
                // SAFETY: only the address is looked up, nothing is called.
                unsafe { library.get::<*const c_void>(symbol.as_bytes()) }.is_err()
            })
            .collect();
        if !missing.is_empty() {
            return Err(LoadError::Missing(missing));
        }
        // SAFETY: the library exports every symbol of its version; FMI fixes their signatures.
        let api = if fmi3 {
            Api::Fmi3(Box::new(
                unsafe { Functions3::resolve(&library) }
                    .map_err(|name| LoadError::Missing(vec![name]))?,
            ))
        } else {
            Api::Fmi2(Box::new(
                unsafe { Functions::resolve(&library) }
                    .map_err(|name| LoadError::Missing(vec![name]))?,
            ))
        };
        Ok(Library {
            api,
            _library: library,
        })
    }
}

/// An error with its sources: libloading's `dlopen failed` keeps the loader's message (what
/// is wrong) in its source.
fn with_sources(error: &dyn std::error::Error) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(e) = source {
        text = format!("{text}: {e}");
        source = e.source();
    }
    text
}

/// The `dlopen` error, with what the file's header says it is when that explains it: not an
/// ELF file (a Windows DLL, a macOS library, text), an ELF of another word size or machine,
/// an executable or object file instead of a shared object.
fn explain_load_error(path: &Path, error: String) -> String {
    // The loader names the unpacked file by its temporary path; the caller names it already.
    let error = error.replace(&format!("{}: ", path.display()), "");
    let mut header = [0u8; 20];
    let read = std::fs::File::open(path)
        .and_then(|mut f| std::io::Read::read(&mut f, &mut header))
        .unwrap_or(0);
    match describe_binary(&header[..read]) {
        Some(what) => format!("{error} ({what})"),
        None => error,
    }
}

/// What an FMU binary is when it cannot be this platform's shared library, from its first
/// 20 bytes; `None` when the header looks right (the error is elsewhere, e.g. a dependency).
fn describe_binary(header: &[u8]) -> Option<String> {
    const ELF: &[u8] = b"\x7fELF";
    if !header.starts_with(ELF) {
        let what = if header.starts_with(b"MZ") {
            "a Windows DLL"
        } else if [
            &[0xCF, 0xFA, 0xED, 0xFE][..],
            &[0xCE, 0xFA, 0xED, 0xFE],
            &[0xCA, 0xFE, 0xBA, 0xBE],
        ]
        .iter()
        .any(|magic| header.starts_with(magic))
        {
            "a macOS Mach-O library"
        } else if header.is_empty() {
            "an empty file"
        } else {
            "not an ELF file at all"
        };
        return Some(format!(
            "the file is {what}; binaries/{} needs an ELF shared object",
            super::PLATFORM
        ));
    }
    if header.len() < 20 {
        return Some("the ELF header is truncated".into());
    }
    if header[4] != 2 {
        return Some(format!(
            "it is a {}-bit ELF; this harness is 64-bit",
            if header[4] == 1 { "32" } else { "?" }
        ));
    }
    if header[5] != 1 {
        return Some("it is a big-endian ELF; this machine is little-endian".into());
    }
    let e_type = u16::from_le_bytes([header[16], header[17]]);
    let e_machine = u16::from_le_bytes([header[18], header[19]]);
    let machine = |m: u16| match m {
        3 => "x86 (i386)".to_owned(),
        40 => "32-bit ARM".to_owned(),
        62 => "x86_64".to_owned(),
        183 => "aarch64".to_owned(),
        243 => "RISC-V".to_owned(),
        other => format!("machine {other}"),
    };
    let ours: u16 = if cfg!(target_arch = "x86_64") {
        62
    } else if cfg!(target_arch = "aarch64") {
        183
    } else {
        e_machine
    };
    if e_machine != ours {
        return Some(format!(
            "it is an ELF for {}; this harness runs on {}",
            machine(e_machine),
            machine(ours)
        ));
    }
    match e_type {
        1 => Some("it is a relocatable object file (.o), not a shared object".into()),
        2 => Some("it is an executable, not a shared object".into()),
        3 => None,
        4 => Some("it is a core dump, not a shared object".into()),
        other => Some(format!("its ELF type is {other}, not a shared object (3)")),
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
        let mut ours3: Vec<&str> = SYMBOLS3.to_vec();
        let mut standard3: Vec<&str> = CO_SIMULATION_SYMBOLS.to_vec();
        ours3.sort_unstable();
        standard3.sort_unstable();
        assert_eq!(ours3, standard3);
        assert_eq!(ours3.len(), 62);
    }

    #[test]
    fn binary_headers_are_described() {
        let elf = |class: u8, e_type: u16, machine: u16| {
            let mut h = vec![0x7f, b'E', b'L', b'F', class, 1, 1, 0];
            h.extend([0; 8]);
            h.extend(e_type.to_le_bytes());
            h.extend(machine.to_le_bytes());
            h
        };
        let here = if cfg!(target_arch = "aarch64") {
            183
        } else {
            62
        };
        assert_eq!(describe_binary(&elf(2, 3, here)), None);
        let describe = |h: &[u8]| describe_binary(h).unwrap();
        assert!(describe(&elf(1, 3, here)).contains("32-bit ELF"));
        assert!(describe(&elf(2, 1, here)).contains("relocatable object"));
        assert!(describe(&elf(2, 2, here)).contains("an executable"));
        assert!(describe(&elf(2, 3, 243)).contains("ELF for RISC-V"));
        assert!(describe(b"MZ\x90\x00").contains("Windows DLL"));
        assert!(describe(&[0xCF, 0xFA, 0xED, 0xFE]).contains("Mach-O"));
        assert!(describe(b"hello").contains("not an ELF file"));
        assert!(describe(b"\x7fELF\x02").contains("truncated"));
    }
}
