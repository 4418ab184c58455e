//! The exact damped steady state of the whole string under the rock-surface
//! excitation `s(t) = a0 sin ωt`, any number of sections (Kreisle & Vance's
//! frequency-domain solution, seed eq. 7a/7b with the rig on top and the
//! rigid or shock-sub bottom).
//!
//! Convention: every harmonic quantity is `q(t) = Im(Q e^{iωt})`, so the rock
//! surface is `S = a0` (real) and `q(t) = |Q| sin(ωt + arg Q)`: amplitudes
//! are peak values and phases are leads over the rock motion, rad. The
//! solution satisfying the top condition is one-dimensional, `[U, N](0) =
//! α·[1, Z_top]`; carrying `[1, Z_top]` to the bottom and imposing the bottom
//! condition fixes α. Nothing is allocated: a [`SteadyState`] borrows the
//! model and re-walks the sections when asked for a depth.

use crate::error::{check_model, AnalyticError};
use crate::transfer::{shock_sub_impedance, state_at_bottom, state_at_depth, top_impedance, Damping, WaveState};
use bitbounce_model::Model;
use num_complex::Complex64;
use std::f64::consts::TAU;

/// A harmonic quantity `q(t) = Im(Q e^{iωt})`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Phasor(pub Complex64);

impl Phasor {
    /// Peak value `|Q|`, in the quantity's units.
    pub fn amplitude(self) -> f64 {
        self.0.norm()
    }
    /// Phase lead over the rock motion `a0 sin ωt`, rad in (−π, π].
    pub fn phase(self) -> f64 {
        self.0.arg()
    }
    /// The convention itself: `q(t) = Im(Q e^{iωt})` at time `t` (s) for
    /// angular frequency `omega` (rad/s).
    pub fn value_at(self, omega: f64, t: f64) -> f64 {
        (self.0 * Complex64::cis(omega * t)).im
    }
}

/// Harmonic acceleration `ü = −ω² U`, m/s², of a displacement phasor (m).
fn acceleration(omega: f64, displacement: Complex64) -> Phasor {
    Phasor(-omega * omega * displacement)
}

/// The steady state at one angular frequency.
#[derive(Debug, Clone, Copy)]
pub struct SteadyState<'m> {
    model: &'m Model,
    /// Excitation angular frequency ω, rad/s.
    pub omega: f64,
    /// `U(0)`, `N(0)` at the top of the drill pipe.
    pub top: WaveState,
    /// `U(L)`, `N(L)` at the collar bottom.
    pub collar_bottom: WaveState,
    /// Displacement of the bit, m: bonded, it rides the rock surface, so
    /// this is `S = a0` with or without a shock sub.
    pub bit: Complex64,
}

/// Solves the damped steady state at angular frequency `omega` (rad/s, ≥ 0;
/// 0 gives the static limit). Errors: an invalid model or frequency, an
/// undamped system exactly at resonance, or overflow.
pub fn steady_state(model: &Model, omega: f64) -> Result<SteadyState<'_>, AnalyticError> {
    check_model(model)?;
    if !(omega.is_finite() && omega >= 0.0) {
        return Err(AnalyticError::InvalidFrequency { omega });
    }
    let frequency_hz = omega / TAU;
    let damping = Damping::Included;
    let unit_top = WaveState { displacement: Complex64::new(1.0, 0.0), force: top_impedance(&model.rig, omega, damping) };
    let unit_bottom = state_at_bottom(&model.sections, omega, damping, unit_top);
    let rock = Complex64::new(model.bit.amplitude, 0.0);
    // Bottom condition on α·unit_bottom.
    let (numerator, denominator) = match &model.shock_sub {
        // Rigid: U(L) = S.
        None => (rock, unit_bottom.displacement),
        // Shock sub: N(L) = −Z_s (U(L) − S)  ⇔  α (N₁ + Z_s U₁) = Z_s S.
        Some(sub) => {
            let z = shock_sub_impedance(sub, omega, damping);
            (z * rock, unit_bottom.force + z * unit_bottom.displacement)
        }
    };
    if !(denominator.re.is_finite() && denominator.im.is_finite()) {
        return Err(AnalyticError::NonFinite { what: "transfer through the string", frequency_hz });
    }
    if denominator == Complex64::new(0.0, 0.0) {
        return Err(AnalyticError::Resonance { frequency_hz });
    }
    let alpha = numerator / denominator;
    let scale = |s: WaveState| WaveState { displacement: alpha * s.displacement, force: alpha * s.force };
    let state = SteadyState { model, omega, top: scale(unit_top), collar_bottom: scale(unit_bottom), bit: rock };
    let finite = |c: Complex64| c.re.is_finite() && c.im.is_finite();
    if ![state.top.displacement, state.top.force, state.collar_bottom.displacement, state.collar_bottom.force]
        .into_iter()
        .all(finite)
    {
        return Err(AnalyticError::NonFinite { what: "steady state", frequency_hz });
    }
    Ok(state)
}

impl SteadyState<'_> {
    /// Excitation frequency, Hz.
    pub fn frequency(&self) -> f64 {
        self.omega / TAU
    }

    /// `U` and `N` at `depth` (m below the top of the pipe, 0 … L; a
    /// rounding excess of 10⁻⁹·L past the collar bottom is accepted).
    pub fn state_at(&self, depth: f64) -> Result<WaveState, AnalyticError> {
        let length = self.model.string_length();
        if !(depth >= 0.0 && depth <= length * (1.0 + 1e-9)) {
            return Err(AnalyticError::DepthOutOfRange { depth, length });
        }
        Ok(state_at_depth(&self.model.sections, self.omega, Damping::Included, self.top, depth))
    }

    /// Displacement phasor `U(x)`, m, at `depth` (m).
    pub fn displacement_at(&self, depth: f64) -> Result<Phasor, AnalyticError> {
        Ok(Phasor(self.state_at(depth)?.displacement))
    }

    /// Axial-force phasor `N(x)`, N (tension positive), at `depth` (m).
    pub fn force_at(&self, depth: f64) -> Result<Phasor, AnalyticError> {
        Ok(Phasor(self.state_at(depth)?.force))
    }

    /// Peak displacement of the top of the pipe `|U(0)|`, m.
    pub fn amplitude_top(&self) -> f64 {
        self.top.displacement.norm()
    }

    /// Phase lead of the top over the rock motion, rad.
    pub fn phase_top(&self) -> f64 {
        self.top.displacement.arg()
    }

    /// Peak displacement of the collar bottom `|U(L)|`, m.
    pub fn amplitude_collar_bottom(&self) -> f64 {
        self.collar_bottom.displacement.norm()
    }

    /// Phase lead of the collar bottom over the rock motion, rad.
    pub fn phase_collar_bottom(&self) -> f64 {
        self.collar_bottom.displacement.arg()
    }

    /// Acceleration of the top `−ω² U(0)`, m/s².
    pub fn acceleration_top(&self) -> Phasor {
        acceleration(self.omega, self.top.displacement)
    }

    /// Acceleration of the collar bottom `−ω² U(L)`, m/s².
    pub fn acceleration_collar_bottom(&self) -> Phasor {
        acceleration(self.omega, self.collar_bottom.displacement)
    }

    /// Seed eq. 10, dynamic part: `wob(t) − WOB0 = −N(L,t)`, N (compression
    /// positive).
    pub fn wob(&self) -> Phasor {
        Phasor(-self.collar_bottom.force)
    }

    /// Dynamic deadline hook load `hook_load(t) − HL0 = k u(0) + c_r u̇(0)`,
    /// i.e. `(k + iωc_r) U(0)`, N.
    pub fn hook_load(&self) -> Phasor {
        let rig = &self.model.rig;
        Phasor(Complex64::new(rig.stiffness, self.omega * rig.damping) * self.top.displacement)
    }

    /// Seed eq. 9, dynamic part: `hook_load_scenario1 − HL0 = N(L)`, N.
    pub fn hook_load_scenario1(&self) -> Phasor {
        Phasor(self.collar_bottom.force)
    }

    /// Seed eq. 11, dynamic part: `hook_load_scenario2 − HL0 = N(L) + N(0)`, N.
    pub fn hook_load_scenario2(&self) -> Phasor {
        Phasor(self.collar_bottom.force + self.top.force)
    }
}
