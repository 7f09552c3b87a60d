//! Shared by the fmi2_*.rs tests: an in-process importer of the exported functions (called
//! through the rlib) with a real variadic logger.
//!
//! The FMI logger is a C variadic function, which stable Rust cannot define. A ten-line C
//! shim is compiled with the system C compiler at test time and loaded with libloading; it
//! formats each message with vsnprintf, as a C importer would, and records whether the
//! FMU called it with the format "%s".
#![allow(dead_code)]
use controller_fmu::fmi2::{self, VariableTable};
use fmi::*;
use std::ffi::{c_char, c_void, CStr, CString};
use std::path::PathBuf;
use std::process::Command;
use std::sync::OnceLock;

const SHIM_C: &str = r#"
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
typedef struct { size_t len; char buf[1 << 16]; } sink_t;
void shim_logger(void *env, const char *instance, int status, const char *category,
                 const char *format, ...) {
    sink_t *sink = (sink_t *)env;
    char text[8192];
    va_list ap;
    if (!sink) return;
    va_start(ap, format);
    vsnprintf(text, sizeof text, format, ap);
    va_end(ap);
    int n = snprintf(sink->buf + sink->len, sizeof sink->buf - sink->len,
                     "%d\x1f%s\x1f%s\x1f%s\x1f%s\x1e", status, instance ? instance : "(null)",
                     category ? category : "(null)",
                     strcmp(format, "%s") == 0 ? "fmt-ok" : "fmt-BAD", text);
    if (n > 0 && (size_t)n < sizeof sink->buf - sink->len) sink->len += (size_t)n;
}
"#;

type LoggerFn = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
);

fn shim_logger() -> LoggerFn {
    static SHIM: OnceLock<(libloading::Library, LoggerFn)> = OnceLock::new();
    SHIM.get_or_init(|| {
        let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
        let tag = format!("{}_{:?}", std::process::id(), std::thread::current().id())
            .replace(|c: char| !c.is_ascii_alphanumeric(), "_");
        let source = dir.join(format!("fmi2_log_shim_{tag}.c"));
        let library = dir.join(format!("fmi2_log_shim_{tag}.so"));
        std::fs::write(&source, SHIM_C).expect("write the logger shim source");
        let status = Command::new("cc")
            .args(["-shared", "-fPIC", "-O1", "-o"])
            .arg(&library)
            .arg(&source)
            .status()
            .expect("the logger shim needs a C compiler `cc`");
        assert!(status.success(), "cc failed on the logger shim");
        // SAFETY: our own shim, with no initialisers.
        let lib = unsafe { libloading::Library::new(&library) }.expect("load the logger shim");
        // SAFETY: the symbol has exactly the fmi2CallbackLogger signature.
        let f = unsafe { *lib.get::<LoggerFn>(b"shim_logger").expect("shim_logger") };
        (lib, f)
    })
    .1
}

#[repr(C)]
pub struct Sink {
    len: usize,
    buf: [u8; 1 << 16],
}

/// One message the FMU logged.
#[derive(Clone, Debug)]
pub struct LogLine {
    pub status: i32,
    pub instance: String,
    pub category: String,
    /// True when the FMU passed "%s" as the format.
    pub format_ok: bool,
    pub message: String,
}

impl Sink {
    fn new() -> Box<Sink> {
        Box::new(Sink {
            len: 0,
            buf: [0; 1 << 16],
        })
    }

    fn take(&mut self) -> Vec<LogLine> {
        let text = String::from_utf8_lossy(&self.buf[..self.len]).into_owned();
        self.len = 0;
        text.split('\u{1e}')
            .filter(|r| !r.is_empty())
            .map(|record| {
                let f: Vec<&str> = record.split('\u{1f}').collect();
                LogLine {
                    status: f[0].parse().unwrap(),
                    instance: f[1].into(),
                    category: f[2].into(),
                    format_ok: f[3] == "fmt-ok",
                    message: f[4].into(),
                }
            })
            .collect()
    }
}

/// The callbacks struct with the shim logger writing into `sink`.
pub fn callbacks(sink: &mut Sink) -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: Some(shim_logger()),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: sink as *mut Sink as *mut c_void,
    }
}

/// The default FMU's table (groups of 16).
pub fn table() -> VariableTable {
    VariableTable::new(16).unwrap()
}

pub fn vr(name: &str) -> u32 {
    table()
        .by_name(name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .value_reference
}

/// An instance of the FMU, freed on drop.
pub struct Fmu {
    pub c: fmi2Component,
    sink: Box<Sink>,
}

/// What fmi2Instantiate returned: the instance or the log of its refusal.
pub fn instantiate_with(
    name: &str,
    fmu_type: fmi2Type,
    guid: &str,
    resource_location: Option<&str>,
    logging_on: bool,
) -> Result<Fmu, Vec<LogLine>> {
    let mut sink = Sink::new();
    let cb = callbacks(&mut sink);
    let name = CString::new(name).unwrap();
    let guid = CString::new(guid).unwrap();
    let location = resource_location.map(|l| CString::new(l).unwrap());
    // SAFETY: valid strings and callbacks; the sink outlives the instance (moved into Fmu).
    let c = unsafe {
        fmi2::fmi2Instantiate(
            name.as_ptr(),
            fmu_type,
            guid.as_ptr(),
            location.as_ref().map_or(std::ptr::null(), |l| l.as_ptr()),
            &cb,
            fmi2False,
            logging_on as fmi2Boolean,
        )
    };
    if c.is_null() {
        Err(sink.take())
    } else {
        Ok(Fmu { c, sink })
    }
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

    pub fn log(&mut self) -> Vec<LogLine> {
        self.sink.take()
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

impl Drop for Fmu {
    fn drop(&mut self) {
        // SAFETY: live instance, freed once.
        unsafe { fmi2::fmi2FreeInstance(self.c) };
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

/// The outputs in the FMU's output order (apis.md): the six scalars, then per neighbour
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
