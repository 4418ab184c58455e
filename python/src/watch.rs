//! Long work with the GIL released and Ctrl-C honoured: the work runs on a
//! thread of its own while the calling (Python) thread, detached from the
//! interpreter between looks, asks Python every [`POLL`] whether a signal
//! came (`Python::check_signals`, which runs Python's handlers: SIGINT's
//! raises `KeyboardInterrupt`). A signal raises the work's stop flag — the
//! one the CLI's Ctrl-C handler raises — and the work stops at its next
//! step, closing its file as an interrupted run, as the CLI does.

use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex};
use std::time::Duration;

/// How often the caller looks for a signal: well inside the 0.1 s a
/// KeyboardInterrupt must take to stop a run (a step is microseconds to a
/// few milliseconds), and cheap (a wake-up every 10 ms).
const POLL: Duration = Duration::from_millis(10);

/// Runs `work` on another thread with the GIL released, raising `stop`
/// when Python reports a signal; returns what it returned and the Python
/// exception the signal raised (to be raised once the partial results are
/// collected).
pub fn detached<T: Send>(py: Python<'_>, stop: &AtomicBool, work: impl FnOnce() -> T + Send) -> (T, Option<PyErr>) {
    let mut pending = None;
    let finished = Finished::default();
    let result = std::thread::scope(|scope| {
        let handle = scope.spawn(|| {
            // Says so when dropped: at the end of the work, or in its panic.
            let _done = Done(&finished);
            work()
        });
        // Woken by the work's end at once, else every POLL to look for a signal.
        while !py.detach(|| finished.wait(POLL)) {
            if pending.is_none() {
                if let Err(error) = py.check_signals() {
                    stop.store(true, Ordering::SeqCst);
                    pending = Some(error);
                }
            }
        }
        handle.join()
    });
    match result {
        Ok(value) => (value, pending),
        // A panic in the work is a bug: Python sees it as a panic, not a hang.
        Err(panic) => std::panic::resume_unwind(panic),
    }
}

/// Whether the work has ended, and a condition to wait on for it.
#[derive(Default)]
struct Finished {
    done: Mutex<bool>,
    changed: Condvar,
}

impl Finished {
    /// Waits up to `timeout` for the end; whether it came.
    fn wait(&self, timeout: Duration) -> bool {
        let done = self.done.lock().unwrap_or_else(|p| p.into_inner());
        let (done, _) = self.changed.wait_timeout_while(done, timeout, |d| !*d).unwrap_or_else(|p| p.into_inner());
        *done
    }
}

struct Done<'a>(&'a Finished);

impl Drop for Done<'_> {
    fn drop(&mut self) {
        *self.0.done.lock().unwrap_or_else(|p| p.into_inner()) = true;
        self.0.changed.notify_all();
    }
}
