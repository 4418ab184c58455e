//! The exceptions: `ConfigError` (a `ValueError`: the CLI's exit 2, with
//! its message) and `SimulationError` (the CLI's exit 1 while running).

use bitbounce::failure::Failure;
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::PyErr;

create_exception!(bitbounce, ConfigError, PyValueError, "Bad input: the message `bitbounce` prints with exit 2.");
create_exception!(
    bitbounce,
    SimulationError,
    PyRuntimeError,
    "A failure while running (the CLI's exit 1); `step` and `time` say where, `run` holds the samples before it."
);

/// A CLI failure as the Python exception of its class, with the CLI's message.
pub fn to_py(failure: Failure) -> PyErr {
    let message = failure.message();
    match failure {
        Failure::BadInput(_) => ConfigError::new_err(message),
        Failure::Runtime(_) => SimulationError::new_err(message),
    }
}

/// Where a [`bitbounce_integrator::RunError`] stopped, read back from its
/// message (`… at step N (t = T s) …`): the run command formats the error
/// into its text, so this is how the step and time reach Python without
/// changing the CLI's messages.
pub fn step_and_time(message: &str) -> Option<(u64, f64)> {
    let after = &message[message.find("step ")? + 5..];
    let (step, rest) = after.split_once(' ')?;
    let step = step.parse().ok()?;
    let rest = rest.strip_prefix("(t = ")?;
    let (time, _) = rest.split_once(' ')?;
    Some((step, time.parse().ok()?))
}
