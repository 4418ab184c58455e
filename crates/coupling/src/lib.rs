//! Couples the string's vibration to what the driller sees: the static,
//! vibration-uncoupled state (seed eq. 3–5: buoyancy, buoyed weight, static
//! hook load), the coupled WOB and hook loads each step (seed eq. 9–11 and
//! the deadline reading), and the statistics of a run (extremes,
//! fluctuations, lift-off of the linear model).

pub mod forces;
pub mod statics;
pub mod statistics;
pub mod steady;

pub use forces::{CoupledForces, ForceInputs};
pub use statics::{StaticState, StaticWarning};
pub use statistics::{RunStatistics, SeriesStatistics};
pub use steady::{Harmonic, SteadyState, SteadyStateTracker};
