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
