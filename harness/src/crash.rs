//! The crash handler: an FMU that crashes the process inside an fmi2 call (a segmentation
//! fault, an abort, ...) is reported as an error of that FMU, not as a dead tool. fmusim
//! does the same.
//!
//! [`install`] sets a `sigaction` handler for SIGSEGV, SIGBUS, SIGFPE, SIGILL and SIGABRT.
//! Around every call into an FMU the importer marks the call in progress ([`CallSite::enter`]:
//! a thread-local record of the FMU and instance (text formatted once per instance), the
//! fmi2 function and the simulated time; no allocation per call). When a signal arrives
//! during such a call, the handler, using only async-signal-safe operations:
//! 1. formats `harness: <fmu>: instance "<name>": the FMU crashed (<signal>) in <fmi2 call> at
//!    t = <time>` into a static buffer (`core::fmt`, which neither allocates nor locks) and
//!    writes it to stderr with `write(2)`;
//! 2. removes the directories the open FMUs were unpacked into (`openat`, `getdents64`,
//!    `unlinkat`);
//! 3. ends the process with `_exit(`[`FMU_CRASHED`]`)`.
//!
//! What was computed before is not lost as long as the writers put each row on disk as it
//! is produced (`harness simulate` writes and flushes every CSV row; a buffered writer's
//! unflushed bytes are gone, since nothing in a signal handler may touch its buffer).
//! A signal outside an FMU call is not ours: the previous handler (Rust's stack overflow
//! report, or the default action) gets it, so the harness's own bugs still dump core.
//!
//! Limits: a crash that corrupts the harness's memory before it is noticed cannot be
//! reported reliably; a signal blocked or ignored by the FMU is not seen; an FMU that
//! installs its own handlers replaces this one.

use std::cell::{Cell, UnsafeCell};
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::fmt::Write as _;
use std::sync::atomic::{compiler_fence, AtomicBool, AtomicPtr, Ordering};
use std::sync::OnceLock;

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

/// The directories unpacked FMUs live in, for the handler to remove. A fixed table of
/// atomics, since the handler may take no lock.
const MAX_DIRS: usize = 256;
static DIRS: [AtomicPtr<c_char>; MAX_DIRS] =
    [const { AtomicPtr::new(std::ptr::null_mut()) }; MAX_DIRS];

/// An unpacked FMU's directory registered for removal after a crash; unregistered on drop
/// (drop it before the directory itself is removed).
pub(crate) struct DirRegistration {
    slot: Option<usize>,
    path: CString,
}

impl DirRegistration {
    /// Register `path` (when the table is full it is simply not removed after a crash).
    pub(crate) fn new(path: &std::path::Path) -> DirRegistration {
        use std::os::unix::ffi::OsStrExt;
        let path = CString::new(path.as_os_str().as_bytes()).unwrap_or_default();
        let pointer = path.as_ptr() as *mut c_char;
        let slot = (!path.is_empty())
            .then(|| {
                DIRS.iter().position(|s| {
                    s.compare_exchange(
                        std::ptr::null_mut(),
                        pointer,
                        Ordering::SeqCst,
                        Ordering::SeqCst,
                    )
                    .is_ok()
                })
            })
            .flatten();
        DirRegistration { slot, path }
    }
}

impl Drop for DirRegistration {
    fn drop(&mut self) {
        if let Some(slot) = self.slot {
            DIRS[slot].store(std::ptr::null_mut(), Ordering::SeqCst);
        }
        let _ = &self.path; // freed after it left the table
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
        for slot in &DIRS {
            let path = slot.load(Ordering::SeqCst);
            if !path.is_null() {
                remove_tree(path);
            }
        }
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

/// Deepest directory level [`remove_tree`] descends into (an unpacked FMU has three).
const MAX_DEPTH: usize = 8;

/// `getdents64` buffers, one per level: static, for the same reason as [`MESSAGE`].
struct Listings(UnsafeCell<[[u8; 2048]; MAX_DEPTH]>);
// SAFETY: only the thread that set HANDLING touches it.
unsafe impl Sync for Listings {}
static LISTINGS: Listings = Listings(UnsafeCell::new([[0; 2048]; MAX_DEPTH]));

/// Remove the directory `path` and everything in it, with system calls only.
///
/// # Safety
/// `path` is NUL-terminated; the caller is the thread that set HANDLING.
unsafe fn remove_tree(path: *const c_char) {
    // SAFETY: by the contract above.
    unsafe {
        let fd = libc::open(
            path,
            libc::O_RDONLY | libc::O_DIRECTORY | libc::O_NOFOLLOW | libc::O_CLOEXEC,
        );
        if fd < 0 {
            return;
        }
        empty_directory(fd, 0);
        libc::close(fd);
        libc::rmdir(path);
    }
}

/// Remove everything in the open directory `fd`, `depth` levels below the top.
///
/// # Safety
/// `fd` is an open directory; the caller is the thread that set HANDLING.
unsafe fn empty_directory(fd: c_int, depth: usize) {
    if depth >= MAX_DEPTH {
        return;
    }
    // SAFETY: LISTINGS[depth] is used by this level only; the kernel fills at most its length
    // with linux_dirent64 records, each read within the bytes it returned.
    unsafe {
        let buffer = &mut (*LISTINGS.0.get())[depth];
        // Entries removed while listing may shift the rest: list again until a pass removes
        // nothing (at most a few passes).
        for _pass in 0..8 {
            libc::lseek(fd, 0, libc::SEEK_SET);
            let mut removed = 0;
            loop {
                let n = libc::syscall(libc::SYS_getdents64, fd, buffer.as_mut_ptr(), buffer.len());
                if n <= 0 {
                    break;
                }
                let mut offset = 0usize;
                while offset < n as usize {
                    let record = buffer.as_ptr().add(offset);
                    // struct linux_dirent64 { u64 d_ino; i64 d_off; u16 d_reclen; u8 d_type; char d_name[]; }
                    let reclen = u16::from_ne_bytes([*record.add(16), *record.add(17)]) as usize;
                    let kind = *record.add(18);
                    let name = record.add(19) as *const c_char;
                    offset += reclen.max(1);
                    let bytes = CStr::from_ptr(name).to_bytes();
                    if bytes == b"." || bytes == b".." {
                        continue;
                    }
                    if kind == libc::DT_DIR
                        || (kind == libc::DT_UNKNOWN && libc::unlinkat(fd, name, 0) != 0)
                    {
                        let sub = libc::openat(
                            fd,
                            name,
                            libc::O_RDONLY | libc::O_DIRECTORY | libc::O_NOFOLLOW | libc::O_CLOEXEC,
                        );
                        if sub >= 0 {
                            empty_directory(sub, depth + 1);
                            libc::close(sub);
                        }
                        if libc::unlinkat(fd, name, libc::AT_REMOVEDIR) == 0 {
                            removed += 1;
                        }
                    } else if kind == libc::DT_UNKNOWN || libc::unlinkat(fd, name, 0) == 0 {
                        removed += 1;
                    }
                }
            }
            if removed == 0 {
                break;
            }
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

    #[test]
    fn remove_tree_removes_nested_directories() {
        let dir = tempfile::tempdir().unwrap();
        let top = dir.path().join("unpacked");
        std::fs::create_dir_all(top.join("binaries/linux64")).unwrap();
        std::fs::create_dir_all(top.join("resources/deep/er")).unwrap();
        for i in 0..200 {
            // More entries than one getdents64 buffer holds.
            std::fs::write(
                top.join(format!("resources/file_{i:03}_with_a_long_name.txt")),
                "x",
            )
            .unwrap();
        }
        std::fs::write(top.join("binaries/linux64/A.so"), "elf").unwrap();
        std::fs::write(top.join("resources/deep/er/x"), "x").unwrap();
        std::os::unix::fs::symlink("/etc", top.join("resources/link")).unwrap();
        let path = CString::new(top.to_str().unwrap()).unwrap();
        // SAFETY: a NUL-terminated path; no handler runs in this test process.
        unsafe { remove_tree(path.as_ptr()) };
        assert!(!top.exists());
        assert!(
            std::path::Path::new("/etc").is_dir(),
            "links are not followed"
        );
    }

    #[test]
    fn registrations_take_and_free_a_slot() {
        let r = DirRegistration::new(std::path::Path::new("/tmp/harness-test-registration"));
        let slot = r.slot.unwrap();
        assert_eq!(
            DIRS[slot].load(Ordering::SeqCst) as *const c_char,
            r.path.as_ptr()
        );
        drop(r);
        assert!(DIRS[slot].load(Ordering::SeqCst).is_null());
    }
}
