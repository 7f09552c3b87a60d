//! Removing the directories of the unpacked FMUs from the crash handler, with system calls
//! only (`opendir` and `std::fs` allocate, which a signal handler must not).

use std::cell::UnsafeCell;
use std::ffi::{c_char, c_int, CStr, CString};
use std::sync::atomic::{AtomicPtr, Ordering};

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

/// Remove every registered directory.
///
/// # Safety
/// Called by the thread that set `HANDLING`, from the handler.
pub(super) unsafe fn remove_registered() {
    for slot in &DIRS {
        let path = slot.load(Ordering::SeqCst);
        if !path.is_null() {
            // SAFETY: a registered path is a live NUL-terminated CString; the caller's contract.
            unsafe { remove_tree(path) };
        }
    }
}

/// Deepest directory level [`remove_tree`] descends into (an unpacked FMU has three).
const MAX_DEPTH: usize = 8;

/// `getdents64` buffers, one per level: static, to spare the (possibly small) alternate
/// signal stack.
struct Listings(UnsafeCell<[[u8; 2048]; MAX_DEPTH]>);
// SAFETY: only the thread that set `HANDLING` touches it.
unsafe impl Sync for Listings {}
static LISTINGS: Listings = Listings(UnsafeCell::new([[0; 2048]; MAX_DEPTH]));

/// Remove the directory `path` and everything in it, with system calls only.
///
/// # Safety
/// `path` is NUL-terminated; the caller is the thread that set `HANDLING` (or no handler can run).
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
/// `fd` is an open directory; the caller is the thread that set `HANDLING` (or no handler can run).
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
