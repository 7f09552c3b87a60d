//! The CSV of [`CsvRows`] formatted and written on a thread of its own, so that a simulation
//! and the formatting of its result (Python's repr of every number, most of `harness
//! simulate`'s time on a wide result) share the machine's cores.
//!
//! The simulating thread copies each recorded row into a shared batch (under a lock it
//! holds only for the copy, never during an FMU call); the writing thread takes the batch
//! as a whole, formats its rows into its [`CsvRows`] and publishes them for the crash
//! handler. The two count the rows handed over and taken ([`Drain`]): when an FMU crashes
//! the process, the handler (on the simulating thread, which hands over nothing more) waits
//! until the writing thread has taken every row and is idle, then writes the buffer out, so
//! a crash loses no recorded row here either. The bytes are those of [`CsvRows`].

use std::fs::File;
use std::sync::atomic::Ordering;
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

use crate::crash::{Drain, DrainRegistration};

use super::recorder::{CsvRows, RowSink, SimulationResult};

/// Rows in the shared batch that wake the writing thread at once (else it looks every
/// [`POLL`]).
const WAKE_ROWS: usize = 256;

/// How often an idle writing thread looks for rows.
const POLL: Duration = Duration::from_millis(1);

/// The CSV of [`CsvRows`], written to a file on a second thread. Opens the file when the
/// first row arrives (nothing is created when the simulation fails before it records).
pub struct BackgroundCsv {
    state: State,
}

enum State {
    /// No row yet.
    Waiting(Box<dyn FnOnce() -> std::io::Result<File> + Send>),
    Running(Running),
    /// The file could not be opened.
    Failed(std::io::Error),
    /// Finished (only while `finish` runs).
    Done,
}

struct Running {
    shared: Arc<Shared>,
    writer: JoinHandle<std::io::Result<()>>,
    /// Rows of the result handed over so far.
    handed: usize,
    _registration: DrainRegistration,
}

struct Shared {
    queue: Mutex<Queue>,
    drain: Arc<Drain>,
}

struct Queue {
    /// Rows handed over and not taken yet, row after row, each as
    /// [`SimulationResult::push_row_bits`] writes it.
    batch: Vec<u64>,
    /// No more rows will come.
    done: bool,
}

impl BackgroundCsv {
    /// Write to the file `open` makes when the first row arrives.
    pub fn create_on_first_row(
        open: impl FnOnce() -> std::io::Result<File> + Send + 'static,
    ) -> BackgroundCsv {
        BackgroundCsv {
            state: State::Waiting(Box::new(open)),
        }
    }

    /// The rows handed to the writing thread so far.
    pub fn rows_written(&self) -> usize {
        match &self.state {
            State::Running(r) => r.handed,
            _ => 0,
        }
    }

    /// Hand over what of `result` is not handed over yet (the header too, for a result
    /// without rows), wait for the writing thread to write it all, and give the first error.
    pub fn finish(mut self, result: &SimulationResult) -> std::io::Result<()> {
        if let State::Waiting(_) = self.state {
            self.start(result);
        }
        match std::mem::replace(&mut self.state, State::Done) {
            State::Running(mut running) => {
                running.hand_over(result, true);
                running.writer.thread().unpark();
                match running.writer.join() {
                    Ok(outcome) => outcome,
                    Err(_) => Err(std::io::Error::other("the CSV writing thread panicked")),
                }
            }
            State::Failed(e) => Err(e),
            State::Waiting(_) | State::Done => Ok(()),
        }
    }

    /// Open the file and start the writing thread.
    fn start(&mut self, result: &SimulationResult) {
        let State::Waiting(open) = std::mem::replace(&mut self.state, State::Done) else {
            return;
        };
        let file = match open() {
            Ok(file) => file,
            Err(e) => {
                self.state = State::Failed(e);
                return;
            }
        };
        let drain = Arc::new(Drain::default());
        let width = 1 + result.columns.len();
        let shared = Arc::new(Shared {
            queue: Mutex::new(Queue {
                batch: Vec::with_capacity(4 * WAKE_ROWS * width),
                done: false,
            }),
            drain: Arc::clone(&drain),
        });
        let rows = result.without_rows();
        let theirs = Arc::clone(&shared);
        let spawned = std::thread::Builder::new()
            .name("csv writer".into())
            .spawn(move || write_rows(CsvRows::new(file), &theirs, rows));
        self.state = match spawned {
            Ok(writer) => State::Running(Running {
                shared,
                writer,
                handed: 0,
                _registration: DrainRegistration::new(drain),
            }),
            Err(e) => State::Failed(e),
        };
    }
}

impl Running {
    /// Copy the rows of `result` not handed over yet into the shared batch; `last`: no more
    /// rows will come.
    fn hand_over(&mut self, result: &SimulationResult, last: bool) {
        let words = {
            let Ok(mut queue) = self.shared.queue.lock() else {
                // The writing thread panicked; `finish` reports it.
                return;
            };
            for i in self.handed..result.time.len() {
                result.push_row_bits(i, &mut queue.batch);
            }
            queue.done |= last;
            queue.batch.len()
        };
        self.handed = result.time.len();
        let drain = &self.shared.drain;
        drain.handed.store(self.handed, Ordering::SeqCst);
        if words >= WAKE_ROWS * (1 + result.columns.len()) && drain.idle.load(Ordering::Relaxed) {
            self.writer.thread().unpark();
        }
    }
}

impl RowSink for BackgroundCsv {
    fn row_recorded(&mut self, result: &SimulationResult) {
        if let State::Waiting(_) = self.state {
            self.start(result);
        }
        if let State::Running(running) = &mut self.state {
            running.hand_over(result, false);
        }
    }
}

/// The writing thread: take the shared batch, write its rows, count them; idle (polling)
/// while there is none, until the last batch is written.
fn write_rows(
    mut csv: CsvRows<File>,
    shared: &Shared,
    mut rows: SimulationResult,
) -> std::io::Result<()> {
    let drain = &shared.drain;
    let width = 1 + rows.columns.len();
    let mut spare = Vec::new();
    let mut taken = 0;
    loop {
        let done = {
            let Ok(mut queue) = shared.queue.lock() else {
                break;
            };
            std::mem::swap(&mut queue.batch, &mut spare);
            queue.done
        };
        if !spare.is_empty() {
            for row in spare.chunks_exact(width) {
                rows.push_bits_row(row);
            }
            spare.clear();
            csv.write_batch(&rows);
            taken += rows.time.len();
            rows.clear_rows();
            // After the rows are published: the crash handler may write them out now.
            drain.taken.store(taken, Ordering::SeqCst);
            continue;
        }
        if done {
            break;
        }
        drain.idle.store(true, Ordering::SeqCst);
        std::thread::park_timeout(POLL);
        drain.idle.store(false, Ordering::SeqCst);
    }
    // The header of a result without rows (nothing else: `rows` holds none).
    csv.write_batch(&rows);
    // Not idle from here on: the handler must not write the buffer while this hands it on.
    csv.close()
}

impl Drop for BackgroundCsv {
    /// Without [`BackgroundCsv::finish`]: end the writing thread after the rows handed over.
    fn drop(&mut self) {
        if let State::Running(running) = std::mem::replace(&mut self.state, State::Done) {
            if let Ok(mut queue) = running.shared.queue.lock() {
                queue.done = true;
            }
            running.writer.thread().unpark();
            let _ = running.writer.join();
        }
    }
}
