//! The crash handler: an FMU that crashes the process inside an fmi2 call (a segmentation
//! fault, an abort, ...) is reported as an error of that FMU, not as a dead tool. fmusim
//! does the same.
//!
//! [`install`] sets a `sigaction` handler for SIGSEGV, SIGBUS, SIGFPE, SIGILL and SIGABRT.
//! Around every call into an FMU the importer marks the call in progress (`CallSite::enter`:
//! a thread-local record of the FMU and instance (text formatted once per instance), the
//! fmi2 function and the simulated time; no allocation per call). When a signal arrives
//! during such a call, the handler, using only async-signal-safe operations:
//! 1. formats `harness: <fmu>: instance "<name>": the FMU crashed (<signal>) in <fmi2 call> at
//!    t = <time>` into a static buffer (`core::fmt`, which neither allocates nor locks) and
//!    writes it to stderr with `write(2)`;
//! 2. writes out the rows that writers keep in a registered buffer (`PendingOutput`:
//!    `harness simulate`'s CSV), with `write(2)`, after waiting (2 s at most) for a writer
//!    that formats on its own thread to take every row it was handed (`Drain`);
//! 3. removes the directories the open FMUs were unpacked into (`openat`, `getdents64`,
//!    `unlinkat`);
//! 4. ends the process with `_exit(`[`FMU_CRASHED`]`)`.
//!
//! What was computed before is not lost as long as the writers put each row on disk as it
//! is produced or keep it in a registered `PendingOutput` (`harness simulate` does the
//! latter; `harness run` hands each log tick to the system); an ordinary buffered writer's
//! unflushed bytes are gone, since nothing in a signal handler may touch its buffer.
//! A signal outside an FMU call is not ours: the previous handler (Rust's stack overflow
//! report, or the default action) gets it, so the harness's own bugs still dump core.
//!
//! Limits: a crash that corrupts the harness's memory before it is noticed cannot be
//! reported reliably; a signal blocked or ignored by the FMU is not seen; an FMU that
//! installs its own handlers replaces this one.

mod cleanup;
mod pending;

use std::cell::{Cell, UnsafeCell};
use std::ffi::{c_int, c_void};
use std::fmt::Write as _;
use std::sync::atomic::{compiler_fence, AtomicBool, Ordering};
use std::sync::OnceLock;

pub(crate) use cleanup::DirRegistration;
pub(crate) use pending::{Drain, DrainRegistration, PendingOutput};

/// The exit status of the harness when an FMU crashed the process (1 is an ordinary error,
/// 2 a command line mistake).
pub const FMU_CRASHED: i32 = 3;

/// The signals a crashing FMU raises.
const SIGNALS: [c_int; 5] = [
    libc::SIGSEGV,
    libc::SIGBUS,
    libc::SIGFPE,
    libc::SIGILL,
    libc::SIGABRT,
];

/// The actions in place before [`install`], in the order of [`SIGNALS`].
static PREVIOUS: OnceLock<[libc::sigaction; SIGNALS.len()]> = OnceLock::new();

/// Set by the first thread that reports a crash; any other crashing thread waits for the
/// `_exit`.
static HANDLING: AtomicBool = AtomicBool::new(false);

/// Install the handler (once per process; later calls do nothing). Call it first thing in
/// `main`.
pub fn install() {
    PREVIOUS.get_or_init(|| {
        // SAFETY: sigaction is given valid pointers to initialised structs; the handler only
        // does async-signal-safe work (see `handle`). A zeroed sigaction is a valid value.
        unsafe {
            let mut previous: [libc::sigaction; SIGNALS.len()] = std::mem::zeroed();
            let mut action: libc::sigaction = std::mem::zeroed();
            let handler: extern "C" fn(c_int, *mut libc::siginfo_t, *mut c_void) = handle;
            action.sa_sigaction = handler as usize;
            // SA_ONSTACK: a stack overflow in the FMU is handled on the thread's alternate
            // stack (the Rust runtime sets one up for its threads).
            action.sa_flags = libc::SA_SIGINFO | libc::SA_ONSTACK;
            libc::sigfillset(&mut action.sa_mask);
            for (signal, old) in SIGNALS.iter().zip(previous.iter_mut()) {
                libc::sigaction(*signal, &action, old);
            }
            previous
        }
    });
}

/// Signals that end the process by their default action (SIGPIPE on a closed stdout or
/// stderr; SIGINT and SIGTERM in the commands that do not stop their loops on them, see
/// `harness::interrupt`): remove the unpacked FMU directories first, then die of the signal
/// as the default action would (so `harness simulate X.fmu | head -1` ends quietly, as CLI
/// tools do, and leaves no `harness-fmu-*` directory behind).
pub fn clean_up_on(signals: &[c_int]) {
    // SAFETY: as in `install`; `die_cleanly` is async-signal-safe.
    unsafe {
        let mut action: libc::sigaction = std::mem::zeroed();
        let handler: extern "C" fn(c_int) = die_cleanly;
        action.sa_sigaction = handler as usize;
        action.sa_flags = libc::SA_ONSTACK;
        libc::sigfillset(&mut action.sa_mask);
        for signal in signals {
            libc::sigaction(*signal, &action, std::ptr::null_mut());
        }
    }
}

extern "C" fn die_cleanly(signal: c_int) {
    if HANDLING.swap(true, Ordering::SeqCst) {
        loop {
            // SAFETY: pause has no preconditions.
            unsafe { libc::pause() };
        }
    }
    // SAFETY: HANDLING makes this thread the only one removing directories; signal, raise
    // and sigprocmask are async-signal-safe.
    unsafe {
        cleanup::remove_registered();
        libc::signal(signal, libc::SIG_DFL);
        let mut set: libc::sigset_t = std::mem::zeroed();
        libc::sigemptyset(&mut set);
        libc::sigaddset(&mut set, signal);
        libc::pthread_sigmask(libc::SIG_UNBLOCK, &set, std::ptr::null_mut());
        libc::raise(signal);
        libc::_exit(128 + signal);
    }
}

/// Whether [`install`] has run.
pub fn installed() -> bool {
    PREVIOUS.get().is_some()
}

/// Who is being called: `<fmu file>: instance "<name>"`, formatted once.
pub(crate) struct CallSite {
    text: Box<str>,
}

/// The call in progress on this thread, as the handler reads it.
#[derive(Clone, Copy)]
struct Current {
    site: *const u8,
    site_len: usize,
    call: &'static str,
    time: f64,
}

thread_local! {
    /// `const`-initialised and without destructor: a plain TLS slot, readable in a handler.
    static CURRENT: Cell<Option<Current>> = const { Cell::new(None) };
}

impl CallSite {
    pub(crate) fn new(text: String) -> CallSite {
        CallSite {
            text: text.into_boxed_str(),
        }
    }

    /// Mark `call` (at simulated time `time`; NaN when there is none) in progress until the
    /// returned guard drops. Costs two thread-local writes.
    pub(crate) fn enter(&self, call: &'static str, time: f64) -> InCall<'_> {
        let previous = CURRENT.replace(Some(Current {
            site: self.text.as_ptr(),
            site_len: self.text.len(),
            call,
            time,
        }));
        // The handler runs on this thread: the record must be in place before the call.
        compiler_fence(Ordering::SeqCst);
        InCall {
            previous,
            _site: std::marker::PhantomData,
        }
    }
}

/// A call in progress; dropping it restores the record that was there before (calls may
/// nest: a callback of the FMU calling into another one). Not `Send`: it belongs to the
/// thread that made the call.
pub(crate) struct InCall<'a> {
    previous: Option<Current>,
    _site: std::marker::PhantomData<&'a CallSite>,
}

impl Drop for InCall<'_> {
    fn drop(&mut self) {
        compiler_fence(Ordering::SeqCst);
        CURRENT.set(self.previous);
    }
}

/// The handler's message buffer: static, so the (possibly small) alternate stack is spared.
struct Buffer(UnsafeCell<Message>);
// SAFETY: only the thread that set HANDLING touches it.
unsafe impl Sync for Buffer {}
static MESSAGE: Buffer = Buffer(UnsafeCell::new(Message {
    bytes: [0; 4096],
    len: 0,
}));

/// A fixed buffer that truncates what does not fit.
struct Message {
    bytes: [u8; 4096],
    len: usize,
}

impl Message {
    fn push(&mut self, bytes: &[u8]) {
        let n = bytes.len().min(self.bytes.len() - self.len);
        self.bytes[self.len..self.len + n].copy_from_slice(&bytes[..n]);
        self.len += n;
    }
}

impl std::fmt::Write for Message {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        self.push(s.as_bytes());
        Ok(())
    }
}

/// What the signal means, for the message.
fn describe(signal: c_int) -> &'static str {
    match signal {
        libc::SIGSEGV => "segmentation fault, SIGSEGV",
        libc::SIGBUS => "bus error, SIGBUS",
        libc::SIGFPE => "arithmetic exception, SIGFPE",
        libc::SIGILL => "illegal instruction, SIGILL",
        libc::SIGABRT => "abort, SIGABRT",
        _ => "fatal signal",
    }
}

/// The signal handler. Async-signal-safe only: thread-local and atomic reads, `core::fmt`
/// into a static buffer, `write`, `openat`, `getdents64`, `unlinkat`, `close`, `_exit`.
extern "C" fn handle(signal: c_int, info: *mut libc::siginfo_t, _context: *mut c_void) {
    let current = CURRENT.with(Cell::get);
    let Some(current) = current else {
        // SAFETY: info is the kernel's siginfo for this signal.
        unsafe { pass_on(signal, info) };
        return;
    };
    if HANDLING.swap(true, Ordering::SeqCst) {
        // Another thread is reporting a crash and will end the process.
        loop {
            // SAFETY: pause has no preconditions.
            unsafe { libc::pause() };
        }
    }
    // SAFETY: HANDLING makes this thread the only user of MESSAGE; the site text is owned by
    // the instance whose call is in progress (it outlives the call); info is the kernel's.
    unsafe {
        let message = &mut *MESSAGE.0.get();
        message.len = 0;
        message.push(b"harness: ");
        message.push(std::slice::from_raw_parts(current.site, current.site_len));
        let _ = write!(
            message,
            ": the FMU crashed ({}) in {}",
            describe(signal),
            current.call
        );
        if current.time.is_finite() {
            let _ = write!(message, " at t = {}", current.time);
        }
        if (signal == libc::SIGSEGV || signal == libc::SIGBUS) && !info.is_null() {
            let _ = write!(message, " (address {:p})", (*info).si_addr());
        }
        message.push(b"; the results written so far are kept\n");
        let mut written = 0;
        while written < message.len {
            let n = libc::write(
                2,
                message.bytes[written..].as_ptr() as *const c_void,
                message.len - written,
            );
            if n <= 0 {
                break;
            }
            written += n as usize;
        }
        pending::wait_for_drains();
        pending::write_registered();
        cleanup::remove_registered();
        libc::_exit(FMU_CRASHED);
    }
}

/// Hand a signal that arrived outside an FMU call to the action in place before ours.
///
/// # Safety
/// Called from the handler with the kernel's `info`.
unsafe fn pass_on(signal: c_int, info: *mut libc::siginfo_t) {
    let Some(previous) = PREVIOUS.get() else {
        return;
    };
    let Some(index) = SIGNALS.iter().position(|s| *s == signal) else {
        return;
    };
    // SAFETY: previous[index] is the action sigaction gave us at install.
    unsafe {
        libc::sigaction(signal, &previous[index], std::ptr::null_mut());
        // A fault re-executes the faulting instruction on return and meets the previous
        // action; a signal that was sent (raise, abort, kill: si_code <= 0) is sent again,
        // to be delivered once this handler returns.
        if info.is_null() || (*info).si_code <= 0 {
            libc::raise(signal);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_call_in_progress_is_marked_and_restored() {
        let outer = CallSite::new("a.fmu: instance \"x\"".into());
        let inner = CallSite::new("b.fmu: instance \"y\"".into());
        assert!(CURRENT.with(Cell::get).is_none());
        {
            let _a = outer.enter("fmi2DoStep", 0.5);
            {
                let _b = inner.enter("fmi2GetReal", f64::NAN);
                let c = CURRENT.with(Cell::get).unwrap();
                assert_eq!(c.call, "fmi2GetReal");
                assert_eq!(c.site_len, inner.text.len());
            }
            let c = CURRENT.with(Cell::get).unwrap();
            assert_eq!((c.call, c.time), ("fmi2DoStep", 0.5));
        }
        assert!(CURRENT.with(Cell::get).is_none());
    }
}
