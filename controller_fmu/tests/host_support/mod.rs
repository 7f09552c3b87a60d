//! The in-process host of the exported functions (called through the rlib) that the
//! fmi2_*.rs tests (through fmi2_support) and the robust_*.rs tests (through robust_support)
//! share: fmi2Instantiate with any argument NULL, and a real variadic logger that records
//! every message.
//!
//! The FMI logger is a C variadic function, which stable Rust cannot define. A small C shim
//! is compiled with the system C compiler at test time and loaded with libloading; it
//! formats each message with vsnprintf, as a C importer would, and records whether the FMU
//! called it with the format "%s".
#![allow(dead_code)]
use controller_fmu::fmi2;
use fmi::*;
use std::ffi::{c_void, CStr};
use std::path::PathBuf;
use std::process::Command;
use std::sync::OnceLock;

const SHIM_C: &str = r#"
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
typedef struct { size_t len; char buf[1 << 16]; } sink_t;
void host_logger(void *env, const char *instance, int status, const char *category,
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
    else sink->len = sizeof sink->buf; /* full: take() reports the overflow */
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
        let tag = std::process::id();
        let source = dir.join(format!("host_log_shim_{tag}.c"));
        let library = dir.join(format!("host_log_shim_{tag}.so"));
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
        let f = unsafe { *lib.get::<LoggerFn>(b"host_logger").expect("host_logger") };
        (lib, f)
    })
    .1
}

/// The C sink_t of the shim.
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
    pub fn new() -> Box<Sink> {
        Box::new(Sink {
            len: 0,
            buf: [0; 1 << 16],
        })
    }

    /// The messages since the last call.
    pub fn take(&mut self) -> Vec<LogLine> {
        assert!(self.len < self.buf.len(), "the log sink overflowed");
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

    /// The callbacks struct with the shim logger writing into this sink.
    pub fn callbacks(&mut self) -> fmi2CallbackFunctions {
        fmi2CallbackFunctions {
            logger: Some(shim_logger()),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: self as *mut Sink as *mut c_void,
        }
    }
}

/// The variable table of the default FMU (groups of 16), made once.
pub fn table() -> &'static fmi2::VariableTable {
    static TABLE: OnceLock<fmi2::VariableTable> = OnceLock::new();
    TABLE.get_or_init(|| fmi2::VariableTable::new(16).unwrap())
}

/// The value reference of a variable of the default FMU, by name.
pub fn vr(name: &str) -> u32 {
    table()
        .by_name(name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .value_reference
}

/// fmi2Instantiate's arguments, each of which may be NULL.
pub struct InstantiateArgs<'a> {
    pub name: Option<&'a CStr>,
    pub fmu_type: fmi2Type,
    pub guid: Option<&'a CStr>,
    pub resource_location: Option<&'a CStr>,
    /// false: the callbacks pointer is NULL.
    pub callbacks: bool,
    pub logging_on: bool,
}

/// An instance with its log; fmi2FreeInstance on drop.
pub struct Host {
    pub c: fmi2Component,
    sink: Box<Sink>,
}

// SAFETY: an instance may be used from any thread as long as calls on it do not overlap
// (FMI 2.0; the FMU keeps no thread-local or global state); `Host` is moved, never shared.
unsafe impl Send for Host {}

/// Call fmi2Instantiate: the instance, or NULL and what was logged.
pub fn instantiate(args: &InstantiateArgs) -> Result<Host, Vec<LogLine>> {
    let mut sink = Sink::new();
    let callbacks = sink.callbacks();
    let ptr = |s: Option<&CStr>| s.map_or(std::ptr::null(), CStr::as_ptr);
    // SAFETY: NULL or NUL-terminated strings; the callbacks struct lives during the call and
    // the sink, which the logger writes to, lives as long as the instance (moved into Host).
    let c = unsafe {
        fmi2::fmi2Instantiate(
            ptr(args.name),
            args.fmu_type,
            ptr(args.guid),
            ptr(args.resource_location),
            if args.callbacks {
                &callbacks
            } else {
                std::ptr::null()
            },
            fmi2False,
            args.logging_on as fmi2Boolean,
        )
    };
    if c.is_null() {
        Err(sink.take())
    } else {
        Ok(Host { c, sink })
    }
}

impl Host {
    /// The messages logged since the last call.
    pub fn log(&mut self) -> Vec<LogLine> {
        self.sink.take()
    }
}

impl Drop for Host {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed exactly once.
        unsafe { fmi2::fmi2FreeInstance(self.c) };
    }
}
