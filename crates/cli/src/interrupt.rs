//! Stopping on SIGINT, SIGTERM and SIGHUP (Ctrl-C, `kill`, a closed
//! terminal or a job scheduler's time limit): one handler for the whole
//! process, installed by the binary before any command runs.
//!
//! Commands with long loops (`run`, `sweep`, `validate`) *poll*: the
//! handler only raises [`flag`], and they stop at their next step or case,
//! close their files and fail with exit 1. The others are short or sit in
//! one library call (an eigen-solve, a figure): for them the handler ends
//! the process itself with exit 1 and a message — never while they hold
//! [`writing`], and after removing a file registered with
//! [`remove_on_signal`] — so an output file is either complete or absent.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

static STOP: AtomicBool = AtomicBool::new(false);
static POLLING: AtomicBool = AtomicBool::new(false);
static WRITING: Mutex<()> = Mutex::new(());

static WROTE: AtomicBool = AtomicBool::new(false);
static REMOVE: Mutex<Option<PathBuf>> = Mutex::new(None);

/// What the handler says when it ends a non-polling command.
pub const MESSAGE: &str = "interrupted by a signal (INT, TERM or HUP)";

/// Installs the handler (once; later calls do nothing).
pub fn install() {
    // Setting the handler fails only when one is already set (tests call
    // commands in process), which is what is wanted then.
    let _ = ctrlc::set_handler(|| {
        STOP.store(true, Ordering::SeqCst);
        if POLLING.load(Ordering::SeqCst) {
            return;
        }
        // Wait for a file being written to be finished (or removed).
        let _guard = WRITING.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        if let Some(path) = REMOVE.lock().unwrap_or_else(|p| p.into_inner()).take() {
            let _ = std::fs::remove_file(path);
        }
        let written =
            if WROTE.load(Ordering::SeqCst) { "the output file was complete before it" } else { "nothing was written" };
        let _ = writeln!(std::io::stderr(), "error: {MESSAGE}; {written}");
        // SAFETY: _exit ends the process without running atexit handlers
        // (the HDF5 library's would race the main thread); nothing of ours
        // is half written outside `writing`, which we hold.
        unsafe { libc::_exit(1) }
    });
}

/// The flag a polling command watches; raised by the handler.
pub fn flag() -> &'static AtomicBool {
    &STOP
}

/// Whether a signal has arrived.
pub fn raised() -> bool {
    STOP.load(Ordering::SeqCst)
}

/// Declares that this command polls [`flag`] (the handler will not end the
/// process).
pub fn poll() {
    POLLING.store(true, Ordering::SeqCst);
}

/// Held while an output file is written by a non-polling command: a signal
/// then waits until it is dropped.
pub struct Writing(#[allow(dead_code)] std::sync::MutexGuard<'static, ()>);

impl Writing {
    /// The file is complete (a signal from now on says so).
    pub fn done(self) {
        WROTE.store(true, Ordering::SeqCst);
    }
}

/// Enters the section during which a signal waits (see [`Writing`]).
pub fn writing() -> Writing {
    Writing(WRITING.lock().unwrap_or_else(|poisoned| poisoned.into_inner()))
}

/// While it lives, a signal removes `path` (a figure being drawn straight
/// into its file) before the process ends.
pub struct RemoveOnSignal(());

impl Drop for RemoveOnSignal {
    fn drop(&mut self) {
        REMOVE.lock().unwrap_or_else(|p| p.into_inner()).take();
    }
}

/// See [`RemoveOnSignal`].
pub fn remove_on_signal(path: &Path) -> RemoveOnSignal {
    *REMOVE.lock().unwrap_or_else(|p| p.into_inner()) = Some(path.to_path_buf());
    RemoveOnSignal(())
}
