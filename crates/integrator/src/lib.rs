//! Time integration of the discretised string: the boundary conditions of
//! design.md §1 (drawworks mass–spring–dashpot on top; rigid or shock-sub
//! bottom riding the moving rock surface), the explicit central-difference
//! stepper, and the run loop that advances it and calls observers (output,
//! progress, checks) on a schedule. The stepper does no I/O and allocates
//! nothing per step.

pub mod boundary;
pub mod explicit;
pub mod plan;
pub mod run;
pub mod state;

pub use boundary::{Bottom, RockMotion, RockSurface, Top};
pub use explicit::ExplicitStepper;
pub use plan::{PlanError, StepPlan};
pub use run::{run, Observer, ObserverError, RunError, RunOutcome, Scheduled};
pub use state::{EndForces, StateView};
