//! Output the crash handler writes out before the process ends: a writer that keeps rows in
//! its own buffer instead of a `write(2)` per row registers the buffer here, and the handler
//! writes what is in it (whole rows only) to the writer's file descriptor. So rows produced
//! before an FMU crashed are on disk without a system call per row.
//!
//! The buffer's address is fixed (a boxed slice) and its length is published after each
//! whole row; the handler reads both with atomics. The writer's thread is the one inside the
//! FMU call when the handler runs, so the buffer is not being changed then; a crash on
//! another thread while the writer is mid-row would see the length of the last whole row.

//!
//! A writer may format its rows on a thread of its own ([`Drain`]): the simulating thread
//! counts the rows it hands over, the writing thread the rows it has put into its buffer, and
//! says when it is idle (waiting for rows, not touching the buffer). The handler runs on the
//! simulating thread, which hands over nothing more; it waits (a bounded time) until the
//! writing thread has taken every row and is idle, then writes the buffer out.

use std::os::fd::RawFd;
use std::sync::atomic::{AtomicBool, AtomicI32, AtomicPtr, AtomicUsize, Ordering};
use std::sync::Arc;

/// Buffers registered at once (more are simply written out at every row, unregistered).
const MAX_PENDING: usize = 16;

struct Slot {
    fd: AtomicI32,
    ptr: AtomicPtr<u8>,
    len: AtomicUsize,
}

static SLOTS: [Slot; MAX_PENDING] = [const {
    Slot {
        fd: AtomicI32::new(-1),
        ptr: AtomicPtr::new(std::ptr::null_mut()),
        len: AtomicUsize::new(0),
    }
}; MAX_PENDING];

/// A byte buffer of fixed capacity whose complete contents the crash handler writes to `fd`.
pub(crate) struct PendingOutput {
    buffer: Box<[u8]>,
    len: usize,
    slot: Option<usize>,
}

impl PendingOutput {
    /// A buffer of `capacity` bytes for the file descriptor `fd`.
    pub(crate) fn new(fd: RawFd, capacity: usize) -> PendingOutput {
        let mut buffer = vec![0u8; capacity.max(1)].into_boxed_slice();
        let ptr = buffer.as_mut_ptr();
        let slot = SLOTS.iter().position(|s| {
            s.ptr
                .compare_exchange(
                    std::ptr::null_mut(),
                    ptr,
                    Ordering::SeqCst,
                    Ordering::SeqCst,
                )
                .is_ok()
        });
        if let Some(i) = slot {
            SLOTS[i].len.store(0, Ordering::SeqCst);
            SLOTS[i].fd.store(fd, Ordering::SeqCst);
        }
        PendingOutput {
            buffer,
            len: 0,
            slot,
        }
    }

    /// Whether `bytes` more fit.
    pub(crate) fn fits(&self, bytes: usize) -> bool {
        self.len + bytes <= self.buffer.len()
    }

    /// Whether the handler would write it (a slot was free).
    pub(crate) fn registered(&self) -> bool {
        self.slot.is_some()
    }

    /// Append bytes (they must fit; see [`Self::fits`]). The handler sees them after
    /// [`Self::publish`].
    pub(crate) fn push(&mut self, bytes: &[u8]) {
        self.buffer[self.len..self.len + bytes.len()].copy_from_slice(bytes);
        self.len += bytes.len();
    }

    /// Everything pushed so far is whole rows: the handler may write it.
    pub(crate) fn publish(&self) {
        if let Some(i) = self.slot {
            SLOTS[i].len.store(self.len, Ordering::Release);
        }
    }

    /// The bytes not yet handed on.
    pub(crate) fn contents(&self) -> &[u8] {
        &self.buffer[..self.len]
    }

    /// Forget the contents (after the caller wrote them).
    pub(crate) fn clear(&mut self) {
        self.len = 0;
        self.publish();
    }
}

impl Drop for PendingOutput {
    fn drop(&mut self) {
        if let Some(i) = self.slot {
            SLOTS[i].len.store(0, Ordering::SeqCst);
            SLOTS[i].fd.store(-1, Ordering::SeqCst);
            SLOTS[i].ptr.store(std::ptr::null_mut(), Ordering::SeqCst);
        }
    }
}

/// The rows a writing thread has been handed and has put into its registered
/// [`PendingOutput`] (see the module documentation).
#[derive(Debug, Default)]
pub(crate) struct Drain {
    /// Rows handed over by the simulating thread.
    pub(crate) handed: AtomicUsize,
    /// Rows the writing thread has put into its buffer and published.
    pub(crate) taken: AtomicUsize,
    /// The writing thread is waiting for rows and does not touch its buffer.
    pub(crate) idle: AtomicBool,
}

impl Drain {
    /// Whether every row handed over is in the buffer and the writing thread is idle.
    fn settled(&self) -> bool {
        let handed = self.handed.load(Ordering::SeqCst);
        self.idle.load(Ordering::SeqCst) && self.taken.load(Ordering::SeqCst) >= handed
    }
}

static DRAINS: [AtomicPtr<Drain>; MAX_PENDING] =
    [const { AtomicPtr::new(std::ptr::null_mut()) }; MAX_PENDING];

/// A [`Drain`] the handler waits for, while this lives (it holds the drain alive).
pub(crate) struct DrainRegistration {
    _drain: Arc<Drain>,
    slot: Option<usize>,
}

impl DrainRegistration {
    /// Register `drain` (unregistered when all slots are taken: the handler then does not
    /// wait for it, and rows it had not taken yet are lost in a crash).
    pub(crate) fn new(drain: Arc<Drain>) -> DrainRegistration {
        let ptr = Arc::as_ptr(&drain) as *mut Drain;
        let slot = DRAINS.iter().position(|s| {
            s.compare_exchange(
                std::ptr::null_mut(),
                ptr,
                Ordering::SeqCst,
                Ordering::SeqCst,
            )
            .is_ok()
        });
        DrainRegistration {
            _drain: drain,
            slot,
        }
    }
}

impl Drop for DrainRegistration {
    fn drop(&mut self) {
        if let Some(i) = self.slot {
            DRAINS[i].store(std::ptr::null_mut(), Ordering::SeqCst);
        }
    }
}

/// How long the handler waits for writing threads to settle.
const SETTLE_MS: i64 = 2000;

/// Wait until every registered drain has settled, or [`SETTLE_MS`] have passed.
///
/// # Safety
/// Called by the thread that set `HANDLING`, from the handler (`clock_gettime` and `poll`
/// are async-signal-safe).
pub(super) unsafe fn wait_for_drains() {
    let now_ms = || {
        let mut ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: ts is a valid timespec to write.
        unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
        ts.tv_sec * 1000 + ts.tv_nsec / 1_000_000
    };
    let deadline = now_ms() + SETTLE_MS;
    for slot in &DRAINS {
        loop {
            let ptr = slot.load(Ordering::SeqCst);
            // SAFETY: a registered drain is alive while registered (its registration holds
            // it), and the simulating thread, which would drop the registration, is here.
            if ptr.is_null() || unsafe { &*ptr }.settled() || now_ms() > deadline {
                break;
            }
            // SAFETY: poll with no descriptors only sleeps (1 ms).
            unsafe { libc::poll(std::ptr::null_mut(), 0, 1) };
        }
    }
}

/// Write every registered buffer's published contents to its descriptor.
///
/// # Safety
/// Called by the thread that set `HANDLING`, from the handler.
pub(super) unsafe fn write_registered() {
    for slot in &SLOTS {
        let ptr = slot.ptr.load(Ordering::SeqCst);
        let fd = slot.fd.load(Ordering::SeqCst);
        let len = slot.len.load(Ordering::Acquire);
        if ptr.is_null() || fd < 0 {
            continue;
        }
        let mut written = 0;
        while written < len {
            // SAFETY: ptr..ptr + len is the registered buffer (alive while registered).
            let n =
                unsafe { libc::write(fd, ptr.add(written) as *const libc::c_void, len - written) };
            if n <= 0 {
                break;
            }
            written += n as usize;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read;
    use std::os::fd::AsRawFd;

    #[test]
    fn the_handler_writes_the_published_rows_only() {
        let mut file = tempfile::tempfile().unwrap();
        let mut pending = PendingOutput::new(file.as_raw_fd(), 64);
        assert!(pending.registered());
        pending.push(b"1,2\n");
        pending.publish();
        pending.push(b"3,"); // a row in progress
                             // SAFETY: no handler runs in this test; nothing else writes these slots' files.
        unsafe { write_registered() };
        drop(pending);
        let mut text = String::new();
        use std::io::Seek;
        file.seek(std::io::SeekFrom::Start(0)).unwrap();
        file.read_to_string(&mut text).unwrap();
        assert_eq!(text, "1,2\n");
    }
}
