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
        .map_err(|e| LoadError::Open(explain_load_error(path, with_sources(&e))))?
        .into();
        #[cfg(not(unix))]
        // SAFETY: as above.
        let library = unsafe { libloading::Library::new(path) }
            .map_err(|e| LoadError::Open(explain_load_error(path, with_sources(&e))))?;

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
