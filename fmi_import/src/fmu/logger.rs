//! The FMU's log: every instance gets a [`LogSink`] that the C shim (`logger.c`) feeds with
//! formatted messages. Messages are kept for [`crate::fmu::Instance::take_log`] and for the
//! errors of the call that logged them, and echoed to stderr with the instance name:
//! warnings and errors by default, everything with [`LogEcho::All`].

use std::collections::VecDeque;
use std::ffi::{c_char, c_void, CStr};
use std::io::Write;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicU64, AtomicU8, Ordering};
use std::sync::Mutex;

use fmi::{fmi2CallbackFunctions, fmi2Status};

/// One message an FMU logged.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LogMessage {
    /// The instance name the FMU passed (normally the name given at instantiation).
    pub instance: String,
    /// The status the FMU logged it with.
    pub status: fmi2Status,
    /// The log category (`logStatusError`, ...), as the FMU passed it.
    pub category: String,
    /// The message text, formatted.
    pub message: String,
    /// Logged by an FMI 3.0 FMU (its status is named `fmi3...`).
    pub fmi3: bool,
}

impl std::fmt::Display for LogMessage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let status = if self.fmi3 {
            status_name3(self.status)
        } else {
            status_name(self.status)
        };
        write!(f, "[{}] {}", self.instance, status)?;
        if !self.category.is_empty() {
            write!(f, " {}", self.category)?;
        }
        write!(f, ": {}", self.message)
    }
}

/// The standard's name of a status, or `status N` for one it does not define.
pub fn status_name(status: fmi2Status) -> String {
    status
        .name()
        .map(str::to_owned)
        .unwrap_or_else(|| format!("status {}", status.0))
}

/// The FMI 3.0 name of a status (the numbers are FMI 2.0's), or `status N`.
pub fn status_name3(status: fmi2Status) -> String {
    fmi::fmi3::fmi3Status(status.0)
        .name()
        .map(str::to_owned)
        .unwrap_or_else(|| format!("status {}", status.0))
}

/// Which messages of an instance are also written to the harness's stderr.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LogEcho {
    /// None (they are still kept for `take_log` and errors).
    Silent = 0,
    /// Warnings and worse (the default).
    #[default]
    WarningsAndErrors = 1,
    /// Every message, including the FMU's debug (fmi2OK) messages.
    All = 2,
}

/// At most this many messages are kept between two `take_log`s; older ones are dropped.
pub const MAX_KEPT_MESSAGES: usize = 100_000;

type Callback =
    unsafe extern "C" fn(*const c_void, *const c_char, fmi2Status, *const c_char, *const c_char);

/// What `componentEnvironment` points to. `#[repr(C)]` with the callback first: the C shim
/// reads that field and calls it with the sink.
#[repr(C)]
pub(crate) struct LogSink {
    callback: Callback,
    instance: String,
    echo: AtomicU8,
    inner: Mutex<Kept>,
    /// How many messages were ever pushed (`first + messages.len()` of `inner`, kept apart so
    /// that a call's [`Mark`] is one load, not a lock: every call into the FMU takes one).
    pushed: AtomicU64,
}

struct Kept {
    messages: VecDeque<LogMessage>,
    /// Sequence number of `messages[0]`.
    first: u64,
}

/// A position in the log, to collect what one call logged.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Mark(u64);

unsafe extern "C" {
    /// The variadic `fmi2CallbackLogger` of `logger.c`.
    fn harness_fmu_logger(
        env: *mut c_void,
        instance: *const c_char,
        status: fmi2Status,
        category: *const c_char,
        message: *const c_char,
        ...
    );
    fn calloc(count: usize, size: usize) -> *mut c_void;
    fn free(pointer: *mut c_void);
}

impl LogSink {
    pub(crate) fn new(instance: &str, echo: LogEcho) -> Box<LogSink> {
        Box::new(LogSink {
            callback: receive,
            instance: instance.to_owned(),
            echo: AtomicU8::new(echo as u8),
            inner: Mutex::new(Kept {
                messages: VecDeque::new(),
                first: 0,
            }),
            pushed: AtomicU64::new(0),
        })
    }

    /// The callbacks struct for `fmi2Instantiate`, with this sink as `componentEnvironment`.
    /// The sink must outlive the instance (it is boxed, so its address is stable).
    pub(crate) fn callbacks(&self) -> fmi2CallbackFunctions {
        fmi2CallbackFunctions {
            logger: Some(harness_fmu_logger),
            allocateMemory: Some(calloc),
            freeMemory: Some(free),
            stepFinished: None,
            componentEnvironment: self as *const LogSink as *mut c_void,
        }
    }

    pub(crate) fn set_echo(&self, echo: LogEcho) {
        self.echo.store(echo as u8, Ordering::Relaxed);
    }

    fn kept(&self) -> std::sync::MutexGuard<'_, Kept> {
        self.inner
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    #[inline]
    pub(crate) fn mark(&self) -> Mark {
        Mark(self.pushed.load(Ordering::Acquire))
    }

    /// The messages logged since `mark` that are still kept.
    pub(crate) fn since(&self, mark: Mark) -> Vec<LogMessage> {
        let kept = self.kept();
        let skip = mark.0.saturating_sub(kept.first) as usize;
        kept.messages.iter().skip(skip).cloned().collect()
    }

    pub(crate) fn take(&self) -> Vec<LogMessage> {
        let mut kept = self.kept();
        kept.first += kept.messages.len() as u64;
        kept.messages.drain(..).collect()
    }

    fn push(&self, message: LogMessage) {
        let echo = match self.echo.load(Ordering::Relaxed) {
            0 => false,
            1 => message.status != fmi2Status::OK,
            _ => true,
        };
        if echo {
            let mut line = message.to_string();
            if message.instance != self.instance {
                // The FMU passed another name than ours: say which instance it was.
                line = format!("{line} (instance {})", self.instance);
            }
            let _ = writeln!(std::io::stderr().lock(), "{line}");
        }
        let mut kept = self.kept();
        kept.messages.push_back(message);
        if kept.messages.len() > MAX_KEPT_MESSAGES {
            kept.messages.pop_front();
            kept.first += 1;
        }
        // Under the lock, so `since` never sees a mark beyond the messages it holds.
        self.pushed
            .store(kept.first + kept.messages.len() as u64, Ordering::Release);
    }
}

/// Text of a C string the FMU passed, empty for NULL.
///
/// # Safety
/// `s` is null or NUL-terminated.
unsafe fn text(s: *const c_char) -> String {
    if s.is_null() {
        String::new()
    } else {
        // SAFETY: non-null and NUL-terminated by the caller's contract.
        unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned()
    }
}

/// Called by `logger.c` with the formatted message.
unsafe extern "C" fn receive(
    sink: *const c_void,
    instance: *const c_char,
    status: fmi2Status,
    category: *const c_char,
    message: *const c_char,
) {
    // A panic must not unwind into C.
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: sink is the componentEnvironment we passed, a live LogSink (the instance
        // that owns it is freed before it); the strings come from the FMU or the shim and
        // are NUL-terminated or null.
        unsafe {
            let sink = &*(sink as *const LogSink);
            sink.push(LogMessage {
                instance: text(instance),
                status,
                category: text(category),
                message: text(message),
                fmi3: false,
            });
        }
    }));
}

/// The `fmi3LogMessageCallback` handed to `fmi3InstantiateCoSimulation`: FMI 3.0 passes the
/// message formatted and no instance name (the sink knows it), so no C shim is needed.
pub(crate) unsafe extern "C" fn receive3(
    sink: *mut c_void,
    status: fmi::fmi3::fmi3Status,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if sink.is_null() {
            return;
        }
        // SAFETY: sink is the instanceEnvironment we passed, a live LogSink (the instance that
        // owns it is freed before it); the strings are NUL-terminated or null.
        unsafe {
            let sink = &*(sink as *const LogSink);
            sink.push(LogMessage {
                instance: sink.instance.clone(),
                status: fmi2Status(status.0),
                category: text(category),
                message: text(message),
                fmi3: true,
            });
        }
    }));
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Calls the C shim the way an FMU does, with a printf format and arguments.
    #[test]
    fn the_shim_formats_and_routes_messages() {
        let sink = LogSink::new("inst", LogEcho::Silent);
        let callbacks = sink.callbacks();
        let logger = callbacks.logger.unwrap();
        let mark = sink.mark();
        let long = "x".repeat(3000);
        // SAFETY: the callbacks point to our shim and sink; formats match their arguments.
        unsafe {
            logger(
                callbacks.componentEnvironment,
                c"inst".as_ptr(),
                fmi2Status::Warning,
                c"cat".as_ptr(),
                c"%s=%d, %.3f".as_ptr(),
                c"k".as_ptr(),
                42i32,
                1.5f64,
            );
            let long_c = std::ffi::CString::new(long.clone()).unwrap();
            logger(
                callbacks.componentEnvironment,
                c"other".as_ptr(),
                fmi2Status::OK,
                std::ptr::null(),
                c"%s".as_ptr(),
                long_c.as_ptr(),
            );
        }
        let got = sink.since(mark);
        assert_eq!(got.len(), 2);
        assert_eq!(got[0].message, "k=42, 1.500");
        assert_eq!(got[0].status, fmi2Status::Warning);
        assert_eq!(got[0].category, "cat");
        assert_eq!(
            got[1].message, long,
            "a message longer than the shim's stack buffer"
        );
        assert_eq!(got[1].instance, "other");
        let mark = sink.mark();
        assert!(sink.since(mark).is_empty());
        assert_eq!(sink.take().len(), 2);
        assert!(sink.take().is_empty());
    }

    #[test]
    fn display_names_instance_status_and_category() {
        let m = LogMessage {
            instance: "a".into(),
            status: fmi2Status::Error,
            category: "logStatusError".into(),
            message: "boom".into(),
            fmi3: false,
        };
        assert_eq!(m.to_string(), "[a] fmi2Error logStatusError: boom");
        assert_eq!(status_name(fmi2Status(9)), "status 9");
    }
}
