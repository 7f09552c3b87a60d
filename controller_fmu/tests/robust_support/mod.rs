//! Shared by the robust_*.rs tests: the in-process host of host_support (fmi2Instantiate
//! with any argument NULL, a real variadic logger), default instances, and resource URIs.
#![allow(dead_code)]
#[path = "../host_support/mod.rs"]
mod host_support;
pub use host_support::*;

use fmi::*;
use std::ffi::{CStr, CString};
use std::path::Path;

/// The value references of all outputs of the default FMU, in table order.
pub fn output_vrs() -> Vec<u32> {
    use controller_fmu::fmi2::variables::Causality;
    let outputs = table()
        .variables()
        .iter()
        .filter(|v| v.causality() == Causality::Output);
    outputs.map(|v| v.value_reference).collect()
}

/// The GUID of the default FMU (groups of 16).
pub fn guid() -> String {
    table().guid().to_string()
}

impl Host {
    /// A default instance named `name`, without resources.
    pub fn new(name: &str, logging_on: bool) -> Host {
        let name = CString::new(name).unwrap();
        let guid = CString::new(guid()).unwrap();
        Self::with(&name, &guid, None, logging_on)
    }

    pub fn with(name: &CStr, guid: &CStr, location: Option<&CStr>, logging_on: bool) -> Host {
        instantiate(&InstantiateArgs {
            name: Some(name),
            fmu_type: fmi2Type::CoSimulation,
            guid: Some(guid),
            resource_location: location,
            callbacks: true,
            logging_on,
        })
        .unwrap_or_else(|log| panic!("fmi2Instantiate failed: {log:?}"))
    }
}

impl Host {
    /// The instance's current FMU state as bytes (fmi2GetFMUstate, fmi2SerializedFMUstateSize,
    /// fmi2SerializeFMUstate, fmi2FreeFMUstate, each fmi2OK); the log of these calls is dropped.
    pub fn state_bytes(&mut self) -> Vec<u8> {
        use controller_fmu::fmi2;
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        let mut size = 0usize;
        // SAFETY: a live instance, pointers to locals, a buffer of `size` bytes.
        let bytes = unsafe {
            assert_eq!(fmi2::fmi2GetFMUstate(self.c, &mut state), fmi2Status::OK);
            assert_eq!(
                fmi2::fmi2SerializedFMUstateSize(self.c, state, &mut size),
                fmi2Status::OK
            );
            let mut bytes = vec![0u8; size];
            let s = fmi2::fmi2SerializeFMUstate(self.c, state, bytes.as_mut_ptr() as *mut _, size);
            assert_eq!(s, fmi2Status::OK);
            assert_eq!(fmi2::fmi2FreeFMUstate(self.c, &mut state), fmi2Status::OK);
            bytes
        };
        self.log();
        bytes
    }

    /// A default instance in stepComplete whose outputs will diverge: the forward-Euler
    /// observer at K2 = 1e4, neighbour 1 valid. Step it while moving that neighbour.
    pub fn diverging(name: &str) -> Host {
        use controller_fmu::fmi2;
        let host = Host::new(name, false);
        // SAFETY: a live instance; arrays of one element.
        unsafe {
            fmi2::fmi2SetInteger(host.c, &vr("observer_integrator"), 1, &1);
            fmi2::fmi2SetReal(host.c, &vr("K2"), 1, &1e4);
            fmi2::fmi2EnterInitializationMode(host.c);
            fmi2::fmi2ExitInitializationMode(host.c);
            fmi2::fmi2SetBoolean(host.c, &vr("nbr[1].valid"), 1, &1);
        }
        host
    }
}

/// `file://` URI of a directory, with the path percent-encoded where needed.
pub fn file_uri(dir: &Path) -> String {
    let mut uri = String::from("file://");
    for b in dir.to_str().expect("UTF-8 path").bytes() {
        if b.is_ascii_alphanumeric() || b"/-_.~".contains(&b) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}
