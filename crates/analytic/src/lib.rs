//! The frequency-domain side of bitbounce: the exact damped steady state of
//! the drill-string axial model (docs/model.md; seed eq. 7a/7b with the rig
//! mass-spring on top and a rigid or shock-sub bottom, Kreisle & Vance's
//! solution) for any number of sections, its frequency response over RPM,
//! the natural frequencies, critical RPMs and mode shapes of the undamped,
//! bit-held system, and the same frequencies of the discretised mesh for
//! cross-checks. The transfer matrices, root search, mode shapes, damped
//! modes and steady state are written once over a wave field
//! (`field.rs`): the axial model is one instance, the torsional
//! model ([`TorsionalModel`]: top drive, bit inertia, stability of steady
//! rotation under a velocity-weakening bit torque) the other.
//!
//! Conventions: SI throughout; x downward from the top of the pipe, u
//! downward from static equilibrium, N = EA u_x tension positive; the rock
//! surface moves as `s(t) = a0 sin ωt = Im(a0 e^{iωt})` and every harmonic
//! quantity is `q(t) = Im(Q e^{iωt})`, so amplitudes `|Q|` are peak values
//! and `arg Q` is the phase lead over the rock motion.

mod contact;
mod decay;
mod discrete;
mod error;
mod field;
mod modes;
mod response;
mod rgd;
mod roots;
mod steady;
mod torsion;
mod transfer;

#[cfg(test)]
mod test_models;

pub use contact::{contact_force, lift_off_onset_ratio};
pub use decay::{damped_modes, slowest_decay_rate, DampedMode, DECAY_MODES};
pub use discrete::{discrete_natural_frequencies, EigenSolver, LumpedChain, DENSE_LIMIT, DENSE_MAX};
pub use error::{check_model, AnalyticError};
pub use modes::{characteristic_function, critical_rpm, natural_frequencies, natural_frequencies_below, NaturalMode};
pub use num_complex::Complex64;
pub use response::{frequency_response, resonance_peak, response_at_rpm, ResponsePoint};
pub use rgd::{
    distributed_roots, laplace_roots, mechanical_specific_energy, steady_drilling, zeros_in_box, LaplaceRoot,
    Linearised, RgdBit, RightHalfPlane, RigidString, SteadyDrilling,
};
pub use steady::{steady_state, Phasor, SteadyState};
pub use torsion::{
    default_shear_modulus, linear_stability, polar_moment, resolve_soft_speed, section_bore, soft_speed_tuning,
    torsional_model, torsional_steady_state, SectionBore, SoftSpeedTuning, StabilityCheck, StribeckLaw, TopDrive,
    TopDriveControl, TorsionInputs, TorsionalModel, TorsionalSection, TorsionalSteadyState, DEFAULT_POISSON_RATIO,
    STABILITY_MODES,
};
pub use transfer::WaveState;
