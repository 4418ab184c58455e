//! Linear stability of steady rotation on bottom under a velocity-weakening
//! bit-torque law. About the operating bit speed Ω₀ the law
//! `TOB(φ̇(L))` is linearised, `ΔTOB = c_b Δφ̇(L)` with `c_b = dTOB/dω(Ω₀)`,
//! a dashpot between the bit and the rock: negative (energy fed into the
//! string) on the weakening branch. The damped modes of the string with it
//! (string damping c_t, the PI controller's k_p as a dashpot at the top)
//! are the roots `ω = ω_d + iσ` of the field's characteristic function; a
//! mode grows as `e^{−σt}`, so steady rotation is stable when every
//! growth rate `−σ` is negative. The rightmost mode (largest growth rate)
//! is reported: its frequency is the stick-slip frequency at onset.
//!
//! Modes are followed from the undamped roots as every dashpot (c_b
//! included) grows from 0 (continuation, [`crate::decay`]); the lowest
//! [`STABILITY_MODES`] are examined. With bit inertia the negative dashpot
//! acts less on each higher mode (the bit is nearly a node there), so the
//! low modes decide. An overdamped pair (both roots on the imaginary ω axis)
//! is followed along one branch only.

use super::params::TorsionalModel;
use crate::decay::DampedMode;
use crate::error::AnalyticError;
use std::f64::consts::TAU;

/// Modes examined by [`linear_stability`].
pub const STABILITY_MODES: usize = 12;

/// The classic velocity-weakening bit-torque law (Coulomb friction with a
/// Stribeck decay) for ω > 0: `TOB(ω) = WOB·r_b·(μ_d + (μ_s − μ_d) e^{−ω/ω_s})`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StribeckLaw {
    /// Weight on bit, N.
    pub wob: f64,
    /// Effective bit radius r_b, m (TOB = μ·WOB·r_b).
    pub bit_radius: f64,
    /// Static friction coefficient μ_s.
    pub static_friction: f64,
    /// Dynamic friction coefficient μ_d.
    pub dynamic_friction: f64,
    /// Stribeck angular velocity ω_s of the bit, rad/s.
    pub stribeck_velocity: f64,
}

impl StribeckLaw {
    /// Torque on bit at bit speed `omega` > 0 (rad/s), N·m.
    pub fn torque(&self, omega: f64) -> f64 {
        let mu = self.dynamic_friction
            + (self.static_friction - self.dynamic_friction) * (-omega / self.stribeck_velocity).exp();
        self.wob * self.bit_radius * mu
    }

    /// `dTOB/dω` at `omega` > 0 (rad/s), N·m·s/rad:
    /// `−WOB·r_b·(μ_s − μ_d)/ω_s · e^{−ω/ω_s}`; negative when μ_s > μ_d.
    pub fn slope(&self, omega: f64) -> f64 {
        -self.wob * self.bit_radius * (self.static_friction - self.dynamic_friction) / self.stribeck_velocity
            * (-omega / self.stribeck_velocity).exp()
    }
}

/// The verdict of [`linear_stability`].
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StabilityCheck {
    /// Every examined mode decays (growth rate < 0).
    pub stable: bool,
    /// The bit-end dashpot `c_b = dTOB/dω` used, N·m·s/rad.
    pub bit_damping: f64,
    /// Damped angular frequency of the rightmost mode, rad/s.
    pub angular_frequency: f64,
    /// Its frequency, Hz.
    pub frequency: f64,
    /// Its growth rate `−σ`, 1/s (negative: it decays).
    pub growth_rate: f64,
    /// Every mode examined, in the order of the undamped frequencies (a
    /// rigid-body mode first, when the controller has no integral gain).
    pub modes: Vec<DampedMode>,
}

/// Stability of steady rotation of `model` with the bit-torque slope
/// `bit_damping` = dTOB/dω (N·m·s/rad) at the operating point, e.g.
/// [`StribeckLaw::slope`] at the bit speed.
pub fn linear_stability(model: &TorsionalModel, bit_damping: f64) -> Result<StabilityCheck, AnalyticError> {
    if !bit_damping.is_finite() {
        return Err(AnalyticError::InvalidModel {
            reason: format!("bit torque slope = {bit_damping}: must be finite"),
        });
    }
    let modes = model.damped_modes_with_bit_damping(STABILITY_MODES, bit_damping)?;
    // Rightmost: the largest growth rate −σ; ties to the lower frequency.
    let rightmost = modes
        .iter()
        .copied()
        .min_by(|a, b| {
            a.decay_rate.total_cmp(&b.decay_rate).then(a.angular_frequency.abs().total_cmp(&b.angular_frequency.abs()))
        })
        .ok_or(AnalyticError::NoModesRequested)?;
    let growth_rate = -rightmost.decay_rate;
    Ok(StabilityCheck {
        stable: growth_rate < 0.0,
        bit_damping,
        angular_frequency: rightmost.angular_frequency.abs(),
        frequency: rightmost.angular_frequency.abs() / TAU,
        growth_rate,
        modes,
    })
}
