//! The physical problem bitbounce solves, in SI units: the string's sections,
//! the rig (drawworks mass and spring), the shock sub, the bit and its
//! excitation, the drilling fluid and the simulation settings. It reads the
//! TOML config of docs/contract.md (every dimensional value a string with a unit),
//! applies `--set` overrides, rejects unknown keys with a suggestion and
//! checks every value, naming the key in each error.

mod error;
#[cfg(test)]
mod field_units;
mod load;
mod operations;
mod overrides;
mod problem;
mod reader;
pub mod rop;
pub mod schedule;
pub mod text_file;
mod torsion;
pub mod units;
pub mod well;

pub use error::ConfigError;
pub use load::{load_file, load_str, load_str_in, LoadedConfig};
pub use overrides::{apply_override, parse_override};
pub use problem::{
    Autodriller, Bit, Checkpoints, Contact, Fluid, LinearSolver, Model, Rig, RopModel, Scheme, Section, ShockSub,
    Simulation, TopBoundary,
};
pub use text_file::read_config_text;
pub use torsion::{TopDrive, TopDriveControl, Torsion};
pub use units::STANDARD_GRAVITY;
pub use well::{Friction, FrictionInterval, SectionDiameters, Station, Survey, Well};
