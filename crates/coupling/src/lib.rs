//! Couples the string's vibration to what the driller sees: the static,
//! vibration-uncoupled state (seed eq. 3–5: buoyancy, buoyed weight, static
//! hook load; in a deviated well the soft-string torque & drag of eq. 1 with
//! the fluid-flow force of eq. 2 and the minimum-curvature trajectory), the
//! coupled WOB and hook loads each step (seed eq. 9–11 and the deadline
//! reading), and the statistics of a run (extremes, fluctuations, lift-off
//! of the linear model).

pub mod bounce;
pub mod forces;
pub mod rop;
pub mod statics;
pub mod statistics;
pub mod steady;
pub mod torque_drag;

pub use forces::{CoupledForces, ForceInputs};
pub use statics::{HookLoadModel, StaticState, StaticWarning};
pub use statistics::{RunStatistics, SeriesStatistics};
pub use steady::{transient_decay_time, Harmonic, SteadyState, SteadyStateTracker, Verdict, MIN_SAMPLES_PER_PERIOD};
pub use torque_drag::trajectory::{Trajectory, TrajectoryPoint};
pub use torque_drag::{Mode, ModeProfile, NeutralPoint, StringProfile, TorqueDrag};
