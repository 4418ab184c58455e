//! Printing that never panics: `outln!` panics when stdout is a full disk
//! (`> /dev/full`) or a closed pipe. [`outln!`] and [`errln!`] write through
//! `std::io::Write`, remember the first stdout error, and the binary ends
//! with exit 1 and the reason when the command's output was lost.

use std::sync::Mutex;

static STDOUT_ERROR: Mutex<Option<String>> = Mutex::new(None);

/// Records a failed write to stdout (the first one is kept).
pub fn stdout_failed(error: &std::io::Error) {
    let mut slot = STDOUT_ERROR.lock().unwrap_or_else(|p| p.into_inner());
    slot.get_or_insert_with(|| error.to_string());
}

/// Flushes stdout; the first write error, if any.
pub fn stdout_error() -> Option<String> {
    if let Err(error) = std::io::Write::flush(&mut std::io::stdout()) {
        stdout_failed(&error);
    }
    STDOUT_ERROR.lock().unwrap_or_else(|p| p.into_inner()).clone()
}

/// `outln!` that records an error instead of panicking.
#[macro_export]
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        if let Err(error) = writeln!(std::io::stdout(), $($arg)*) {
            $crate::output::stdout_failed(&error);
        }
    }};
}

/// `errln!` that ignores a failed write (there is nowhere left to say it).
#[macro_export]
macro_rules! errln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}
