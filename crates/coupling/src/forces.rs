//! The coupled forces each step (docs/model.md), all in N.

use crate::statics::StaticState;

/// Seed eq. 10: coupled WOB `wob(t) = WOB0 − N(L,t)`, compression positive
/// (tension at the collar bottom unloads the bit).
pub fn coupled_wob(static_wob: f64, bottom_force: f64) -> f64 {
    static_wob - bottom_force
}

/// Seed eq. 9: scenario-1 coupled hook load `HL0 + N(L,t)`.
pub fn hook_load_scenario1(static_hook_load: f64, bottom_force: f64) -> f64 {
    static_hook_load + bottom_force
}

/// Seed eq. 11: scenario-2 coupled hook load `HL0 + N(L,t) + N(0,t)`.
pub fn hook_load_scenario2(static_hook_load: f64, bottom_force: f64, top_force: f64) -> f64 {
    static_hook_load + bottom_force + top_force
}

/// The force in the cable/derrick spring and dashpot, what a deadline sensor
/// sees: `HL0 + k u(0,t) + c_r u̇(0,t)`.
pub fn deadline_hook_load(static_hook_load: f64, rig_force: f64) -> f64 {
    static_hook_load + rig_force
}

/// The dynamic end forces of one step, from the integrator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceInputs {
    /// N(0,t), tension positive.
    pub top: f64,
    /// N(L,t), tension positive.
    pub bottom: f64,
    /// k u(0,t) + c_r u̇(0,t).
    pub rig: f64,
}

/// The four coupled forces of docs/model.md at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoupledForces {
    pub wob: f64,
    pub hook_load: f64,
    pub hook_load_scenario1: f64,
    pub hook_load_scenario2: f64,
}

impl CoupledForces {
    pub fn new(state: &StaticState, ends: ForceInputs) -> Self {
        CoupledForces {
            wob: coupled_wob(state.wob, ends.bottom),
            hook_load: deadline_hook_load(state.hook_load, ends.rig),
            hook_load_scenario1: hook_load_scenario1(state.hook_load, ends.bottom),
            hook_load_scenario2: hook_load_scenario2(state.hook_load, ends.bottom, ends.top),
        }
    }
}
