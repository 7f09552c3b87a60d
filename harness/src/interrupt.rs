//! Ctrl-C and `kill`: SIGINT and SIGTERM during `harness run` and `harness sweep` stop the
//! loop at its next tick instead of killing the process, so that what was computed is
//! flushed, `summary.json` says `interrupted at t = ...`, and the unpacked FMU directories
//! are removed as the instances drop. The process then exits 130 (SIGINT) or 143 (SIGTERM),
//! as a shell reports a process killed by that signal.
//!
//! [`install`] registers the flags with `signal-hook` (only atomic stores in the handler).
//! A second signal of either kind while the first is being honoured takes the default
//! action at once (the process dies), for a user who does not want to wait.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

use signal_hook::consts::{SIGINT, SIGTERM};

struct Flags {
    requested: Arc<AtomicBool>,
    signal: Arc<AtomicUsize>,
}

static FLAGS: OnceLock<Flags> = OnceLock::new();

/// Catch SIGINT and SIGTERM from now on (once per process; later calls do nothing). Only
/// commands whose loops poll [`requested`] install it; the others keep the default action.
pub fn install() {
    FLAGS.get_or_init(|| {
        let flags = Flags {
            requested: Arc::new(AtomicBool::new(false)),
            signal: Arc::new(AtomicUsize::new(0)),
        };
        for signal in [SIGINT, SIGTERM] {
            // The order matters: the conditional default runs first and sees the flag of an
            // earlier signal; then this signal sets it.
            let registered = signal_hook::flag::register_conditional_default(
                signal,
                Arc::clone(&flags.requested),
            )
            .and_then(|_| {
                signal_hook::flag::register_usize(
                    signal,
                    Arc::clone(&flags.signal),
                    signal as usize,
                )
            })
            .and_then(|_| signal_hook::flag::register(signal, Arc::clone(&flags.requested)));
            if let Err(e) = registered {
                eprintln!("harness: cannot catch signal {signal}: {e}; an interrupt kills the run");
            }
        }
        flags
    });
}

/// Whether SIGINT or SIGTERM arrived since [`install`]. One relaxed atomic load.
pub fn requested() -> bool {
    FLAGS
        .get()
        .is_some_and(|f| f.requested.load(Ordering::Relaxed))
}

/// The signal that arrived, if any: `SIGINT` or `SIGTERM`.
pub fn signal() -> Option<i32> {
    let flags = FLAGS.get()?;
    if !flags.requested.load(Ordering::SeqCst) {
        return None;
    }
    Some(flags.signal.load(Ordering::SeqCst) as i32).filter(|&s| s != 0)
}

/// The signal's name, for messages.
pub fn name(signal: i32) -> &'static str {
    match signal {
        SIGINT => "SIGINT",
        SIGTERM => "SIGTERM",
        _ => "a signal",
    }
}

/// The exit status after `signal`: 128 + its number (130 for SIGINT, 143 for SIGTERM).
pub fn exit_status(signal: i32) -> u8 {
    (128 + signal).clamp(0, 255) as u8
}

/// The message of a run stopped by an interrupt at simulated time `t`.
pub fn message(t: f64) -> String {
    let which = signal().map_or("an interrupt", name);
    format!("interrupted at t = {t} s ({which})")
}
