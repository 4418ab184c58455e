//! The `bitbounce` command line as a library: the commands, and the
//! pipeline they wire together (config → model → mesh → integrator →
//! coupling → store). The binary in `main.rs` only parses arguments and maps
//! failures to exit codes; benches and tests call the same code.

pub mod commands;
pub mod failure;
pub mod prepare;
pub mod progress;
pub mod recorder;
pub mod simulation;
pub mod summary;
pub mod sweep;
pub mod validation;
