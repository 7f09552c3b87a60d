//! A small pool of scoped worker threads (std only): `jobs` workers take the next item from a
//! shared counter; the results reach the caller's thread in item order, whatever the order
//! in which they finish. Used by `harness sweep` and `harness report`.

use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;

/// The number of workers when none is asked for: the machine's cores.
pub fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// Work on items `0..count` with `jobs` threads. `done(i, result)` is called on the calling
/// thread for i = 0, 1, 2, ... in order, each as soon as it and every earlier item are
/// finished; `finished(n)` after each item finishes (n items so far, any order), for a
/// progress bar. A panic inside `work` becomes that item's `Err` with the panic's message.
pub fn run_ordered<T, W, D, F>(count: usize, jobs: usize, work: W, mut done: D, mut finished: F)
where
    T: Send,
    W: Fn(usize) -> T + Sync,
    D: FnMut(usize, Result<T, Panicked>),
    F: FnMut(usize),
{
    let jobs = jobs.clamp(1, count.max(1));
    let next = AtomicUsize::new(0);
    let (send, receive) = mpsc::channel::<(usize, Result<T, Panicked>)>();
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            let send = send.clone();
            let (next, work) = (&next, &work);
            scope.spawn(move || loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= count {
                    break;
                }
                let result = catch_unwind(AssertUnwindSafe(|| work(i))).map_err(panic_message);
                if send.send((i, result)).is_err() {
                    break;
                }
            });
        }
        drop(send);
        let mut pending = BTreeMap::new();
        let mut emitted = 0;
        for (n, (i, result)) in receive.iter().enumerate() {
            finished(n + 1);
            pending.insert(i, result);
            while let Some(result) = pending.remove(&emitted) {
                done(emitted, result);
                emitted += 1;
            }
        }
    });
}

/// A work item that panicked: the panic's message.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("internal error (panic): {0}")]
pub struct Panicked(pub String);

fn panic_message(payload: Box<dyn std::any::Any + Send>) -> Panicked {
    let text = payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into());
    Panicked(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_arrive_in_item_order_with_any_number_of_workers() {
        for jobs in [1, 2, 3, 8] {
            let mut seen = Vec::new();
            let mut finished = 0;
            run_ordered(
                20,
                jobs,
                |i| {
                    // Later items finish first.
                    std::thread::sleep(std::time::Duration::from_millis((20 - i as u64) % 4));
                    i * i
                },
                |i, r| seen.push((i, r.unwrap())),
                |n| finished = n,
            );
            assert_eq!(seen, (0..20).map(|i| (i, i * i)).collect::<Vec<_>>());
            assert_eq!(finished, 20);
        }
    }

    #[test]
    fn a_panic_is_that_items_error() {
        let mut results = Vec::new();
        run_ordered(
            3,
            2,
            |i| {
                if i == 1 {
                    panic!("item one broke");
                }
                i
            },
            |_, r| results.push(r),
            |_| {},
        );
        assert_eq!(results[0], Ok(0));
        assert!(results[1]
            .as_ref()
            .unwrap_err()
            .to_string()
            .contains("item one broke"));
        assert_eq!(results[2], Ok(2));
    }
}
