//! Shared by the fmi2_*.rs tests: the in-process host of host_support (the exported
//! functions called through the rlib, with a real variadic logger) as [`Fmu`], with a method
//! per FMI call.
#![allow(dead_code)]
#[path = "../host_support/mod.rs"]
mod host_support;
pub use host_support::*;

use controller_fmu::fmi2;
use fmi::*;
use std::ffi::{c_char, CStr, CString};

/// An instance of the FMU, freed on drop.
pub type Fmu = Host;

/// What fmi2Instantiate returned: the instance or the log of its refusal.
pub fn instantiate_with(
    name: &str,
    fmu_type: fmi2Type,
    guid: &str,
    resource_location: Option<&str>,
    logging_on: bool,
) -> Result<Fmu, Vec<LogLine>> {
    let name = CString::new(name).unwrap();
    let guid = CString::new(guid).unwrap();
    let location = resource_location.map(|l| CString::new(l).unwrap());
    instantiate(&InstantiateArgs {
        name: Some(&name),
        fmu_type,
        guid: Some(&guid),
        resource_location: location.as_deref(),
        callbacks: true,
        logging_on,
    })
}

impl Fmu {
    /// Groups of 16, no resource location, debug logging off.
    pub fn new() -> Fmu {
        instantiate_with(
            "vehicle",
            fmi2Type::CoSimulation,
            table().guid(),
            None,
            false,
        )
        .expect("instantiate")
    }

    /// The messages since the last call, one string each.
    pub fn messages(&mut self) -> Vec<String> {
        let lines = self.log();
        assert!(
            lines.iter().all(|l| l.format_ok),
            "logger not called with %s: {lines:?}"
        );
        lines.into_iter().map(|l| l.message).collect()
    }

    /// Assert the last call failed with a message containing every one of `parts`.
    pub fn assert_error(&mut self, status: fmi2Status, parts: &[&str]) {
        let messages = self.messages();
        assert_eq!(
            status,
            fmi2Status::Error,
            "expected fmi2Error; log {messages:?}"
        );
        assert!(
            messages.iter().any(|m| parts.iter().all(|p| m.contains(p))),
            "no message with {parts:?} in {messages:?}"
        );
    }

    pub fn setup(&self, start: f64) -> fmi2Status {
        // SAFETY: live instance.
        unsafe { fmi2::fmi2SetupExperiment(self.c, fmi2False, 0.0, start, fmi2False, 0.0) }
    }
    pub fn enter_init(&self) -> fmi2Status {
        // SAFETY: live instance.
        unsafe { fmi2::fmi2EnterInitializationMode(self.c) }
    }
    pub fn exit_init(&self) -> fmi2Status {
        // SAFETY: live instance.
        unsafe { fmi2::fmi2ExitInitializationMode(self.c) }
    }
    /// Setup at `start`, enter and exit initialization: ready to step.
    pub fn initialize(&mut self, start: f64) {
        assert_eq!(self.setup(start), fmi2Status::OK);
        assert_eq!(self.enter_init(), fmi2Status::OK);
        let status = self.exit_init();
        assert_eq!(status, fmi2Status::OK, "{:?}", self.messages());
    }
    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        // SAFETY: live instance.
        unsafe { fmi2::fmi2DoStep(self.c, t, h, fmi2True) }
    }
    pub fn terminate(&self) -> fmi2Status {
        // SAFETY: live instance.
        unsafe { fmi2::fmi2Terminate(self.c) }
    }
    pub fn reset(&self) -> fmi2Status {
        // SAFETY: live instance.
        unsafe { fmi2::fmi2Reset(self.c) }
    }

    pub fn set_real(&self, vrs: &[u32], values: &[f64]) -> fmi2Status {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: arrays of nvr elements.
        unsafe { fmi2::fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    pub fn set_integer(&self, vrs: &[u32], values: &[i32]) -> fmi2Status {
        // SAFETY: arrays of nvr elements.
        unsafe { fmi2::fmi2SetInteger(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    pub fn set_boolean(&self, vrs: &[u32], values: &[bool]) -> fmi2Status {
        let values: Vec<fmi2Boolean> = values.iter().map(|&b| b as fmi2Boolean).collect();
        // SAFETY: arrays of nvr elements.
        unsafe { fmi2::fmi2SetBoolean(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    pub fn get_real(&self, vrs: &[u32]) -> Result<Vec<f64>, fmi2Status> {
        let mut out = vec![f64::NAN; vrs.len()];
        // SAFETY: arrays of nvr elements.
        let s = unsafe { fmi2::fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        if s == fmi2Status::OK {
            Ok(out)
        } else {
            Err(s)
        }
    }
    pub fn get_integer(&self, vrs: &[u32]) -> Result<Vec<i32>, fmi2Status> {
        let mut out = vec![-99; vrs.len()];
        // SAFETY: arrays of nvr elements.
        let s = unsafe { fmi2::fmi2GetInteger(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        if s == fmi2Status::OK {
            Ok(out)
        } else {
            Err(s)
        }
    }
    pub fn get_boolean(&self, vrs: &[u32]) -> Result<Vec<bool>, fmi2Status> {
        let mut out = vec![-99; vrs.len()];
        // SAFETY: arrays of nvr elements.
        let s = unsafe { fmi2::fmi2GetBoolean(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        if s == fmi2Status::OK {
            Ok(out.into_iter().map(|b| b != 0).collect())
        } else {
            Err(s)
        }
    }

    pub fn get_fmu_state(&self) -> Result<fmi2FMUstate, fmi2Status> {
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: pointer to a local.
        let s = unsafe { fmi2::fmi2GetFMUstate(self.c, &mut state) };
        if s == fmi2Status::OK {
            Ok(state)
        } else {
            Err(s)
        }
    }
    pub fn set_fmu_state(&self, state: fmi2FMUstate) -> fmi2Status {
        // SAFETY: live instance; the state pointer is checked by the FMU.
        unsafe { fmi2::fmi2SetFMUstate(self.c, state) }
    }
    pub fn free_fmu_state(&self, mut state: fmi2FMUstate) -> fmi2Status {
        // SAFETY: pointer to a local.
        unsafe { fmi2::fmi2FreeFMUstate(self.c, &mut state) }
    }
    pub fn serialize(&self, state: fmi2FMUstate) -> Result<Vec<u8>, fmi2Status> {
        let mut size = 0usize;
        // SAFETY: pointer to a local.
        let s = unsafe { fmi2::fmi2SerializedFMUstateSize(self.c, state, &mut size) };
        if s != fmi2Status::OK {
            return Err(s);
        }
        let mut bytes = vec![0u8; size];
        // SAFETY: buffer of `size` bytes.
        let s = unsafe {
            fmi2::fmi2SerializeFMUstate(self.c, state, bytes.as_mut_ptr() as *mut c_char, size)
        };
        if s == fmi2Status::OK {
            Ok(bytes)
        } else {
            Err(s)
        }
    }
    pub fn deserialize(&self, bytes: &[u8]) -> Result<fmi2FMUstate, fmi2Status> {
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: buffer of bytes.len() bytes, pointer to a local.
        let s = unsafe {
            fmi2::fmi2DeSerializeFMUstate(
                self.c,
                bytes.as_ptr() as *const c_char,
                bytes.len(),
                &mut state,
            )
        };
        if s == fmi2Status::OK {
            Ok(state)
        } else {
            Err(s)
        }
    }
}

/// The names of the outputs in table order.
pub fn output_names() -> Vec<String> {
    table()
        .variables()
        .iter()
        .filter(|v| v.causality() == controller_fmu::fmi2::variables::Causality::Output)
        .map(|v| v.name.clone())
        .collect()
}

pub fn c_str(p: *const c_char) -> String {
    // SAFETY: the FMU's static strings.
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

/// The outputs in the FMU's output order (the README, "The controller FMU"): the six scalars, then per neighbour
/// rel_course, est_x, est_y, est_s, est_v.
pub fn flatten(o: &controller_fmu::control::Outputs) -> Vec<f64> {
    let mut v = vec![
        o.turn_rate_cmd,
        o.steer_cmd,
        o.elevator_cmd,
        o.thrust_cmd,
        o.order_estimate,
        o.k_effective,
    ];
    for n in &o.neighbours {
        v.extend([n.rel_course, n.est_x, n.est_y, n.est_s, n.est_v]);
    }
    v
}
