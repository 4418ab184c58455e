//! Why a command failed, and the exit code that says so: 2 for bad input
//! (config, arguments, files), 1 for a failure while running.

use std::fmt::Display;

#[derive(Debug)]
pub enum Failure {
    /// The user's input is wrong: exit 2.
    BadInput(anyhow::Error),
    /// Something went wrong while running (blow-up, I/O, interruption): exit 1.
    Runtime(anyhow::Error),
}

impl Failure {
    pub fn exit_code(&self) -> u8 {
        match self {
            Failure::BadInput(_) => 2,
            Failure::Runtime(_) => 1,
        }
    }

    pub fn message(&self) -> String {
        let error = match self {
            Failure::BadInput(e) | Failure::Runtime(e) => e,
        };
        format!("{error:#}")
    }
}

/// Marks an error as the user's (exit 2) or the run's (exit 1).
pub trait Classify<T> {
    fn bad_input(self) -> Result<T, Failure>;
    fn runtime(self) -> Result<T, Failure>;
    fn bad_input_with(self, context: impl Display) -> Result<T, Failure>;
}

impl<T, E: Into<anyhow::Error>> Classify<T> for Result<T, E> {
    fn bad_input(self) -> Result<T, Failure> {
        self.map_err(|e| Failure::BadInput(e.into()))
    }
    fn runtime(self) -> Result<T, Failure> {
        self.map_err(|e| Failure::Runtime(e.into()))
    }
    fn bad_input_with(self, context: impl Display) -> Result<T, Failure> {
        self.map_err(|e| Failure::BadInput(e.into().context(context.to_string())))
    }
}
