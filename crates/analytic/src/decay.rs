//! Decay rates of the damped, bit-held system: the complex natural
//! frequencies `ω = ω_d + iσ` of free vibration `u = Re(U e^{iωt})`, so a
//! mode decays as `e^{−σt}`. The damping is non-proportional (rig dashpot,
//! shock-sub dashpot, per-section c), so the modes are found as roots of the
//! damped characteristic function in the complex plane, not from the
//! undamped shapes.
//!
//! The characteristic function is that of [`crate::modes`] with ω complex:
//! `[U, N](0) = [1, k + iωc_r − Mω²]` carried to the bottom through each
//! section's `λ² = (ρAω² − iωc)/(EA)`, then `U(L)` (rigid) or
//! `N(L) + (K + iωc_s) U(L)` (shock sub). It is entire in ω, so Newton's
//! method converges quadratically near a simple root. Each undamped root is
//! followed as every dashpot is scaled from 0 to its value in steps
//! (continuation), so the root found is that mode's and not a neighbour's,
//! however strong the damping. The start-up transient of a run from rest
//! is a sum of these modes; the slowest σ bounds how long it takes to decay.

use crate::error::{check_model, AnalyticError};
use crate::modes::natural_frequencies;
use crate::transfer::cos_sinc;
use bitbounce_model::Model;
use num_complex::Complex64;

/// One damped mode.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DampedMode {
    /// Undamped natural angular frequency, rad/s.
    pub undamped: f64,
    /// Damped angular frequency `Re ω`, rad/s.
    pub angular_frequency: f64,
    /// Decay rate `σ = Im ω`, 1/s: the mode's amplitude falls as `e^{−σt}`.
    pub decay_rate: f64,
}

/// Continuation steps from the undamped root to the full damping.
const CONTINUATION_STEPS: usize = 16;
/// Newton iterations per continuation step.
const NEWTON_ITERATIONS: usize = 40;

/// The damped characteristic function at complex `omega` (rad/s), every
/// dashpot scaled by `scale`: zero exactly at the complex natural
/// frequencies of the bit-held system (m rigid, N with a shock sub).
fn damped_characteristic(model: &Model, omega: Complex64, scale: f64) -> Complex64 {
    let i = Complex64::i();
    let rig = &model.rig;
    let mut u = Complex64::new(1.0, 0.0);
    let mut n = rig.stiffness + i * omega * (scale * rig.damping) - rig.mass * omega * omega;
    for section in &model.sections {
        let ea = section.axial_stiffness();
        let lambda2 = (section.mass_per_length() * omega * omega - i * omega * (scale * section.damping)) / ea;
        let l = section.length;
        let (cos, sinc) = cos_sinc(lambda2 * (l * l));
        let next_u = cos * u + sinc * (l / ea) * n;
        n = -(lambda2 * sinc) * (ea * l) * u + cos * n;
        u = next_u;
    }
    match &model.shock_sub {
        None => u,
        Some(sub) => n + (sub.stiffness + i * omega * (scale * sub.damping)) * u,
    }
}

/// Newton's method on [`damped_characteristic`] from `start`, with the
/// derivative by a central difference (the function is entire; a step of
/// 1e-6 of |ω| leaves an error far below the root's precision needs).
fn newton(model: &Model, start: Complex64, scale: f64) -> Option<Complex64> {
    let mut omega = start;
    for _ in 0..NEWTON_ITERATIONS {
        let h = 1e-6 * omega.norm().max(1e-3);
        let f = damped_characteristic(model, omega, scale);
        let df = (damped_characteristic(model, omega + h, scale) - damped_characteristic(model, omega - h, scale))
            / (2.0 * h);
        if !(f.is_finite() && df.is_finite()) || df.norm() == 0.0 {
            return None;
        }
        let delta = f / df;
        omega -= delta;
        if delta.norm() <= 1e-13 * omega.norm() {
            return Some(omega);
        }
    }
    // Converged to rounding but not below the threshold: accept a small residual step.
    let f = damped_characteristic(model, omega, scale);
    let df = (damped_characteristic(model, omega * (1.0 + 1e-6), scale) - f) / (omega * 1e-6);
    ((f / df).norm() <= 1e-9 * omega.norm()).then_some(omega)
}

/// The lowest `count` damped modes, in the order of their undamped
/// frequencies.
pub fn damped_modes(model: &Model, count: usize) -> Result<Vec<DampedMode>, AnalyticError> {
    check_model(model)?;
    let undamped = natural_frequencies(model, count)?;
    let mut modes = Vec::with_capacity(undamped.len());
    for mode in &undamped {
        let w0 = mode.angular_frequency;
        let mut omega = Complex64::new(w0, 0.0);
        for step in 1..=CONTINUATION_STEPS {
            let scale = step as f64 / CONTINUATION_STEPS as f64;
            omega = newton(model, omega, scale)
                .ok_or(AnalyticError::DampedModeNotFound { frequency_hz: mode.frequency })?;
        }
        modes.push(DampedMode { undamped: w0, angular_frequency: omega.re, decay_rate: omega.im });
    }
    Ok(modes)
}

/// Modes the start-up transient is taken over by [`slowest_decay_rate`].
pub const DECAY_MODES: usize = 12;

/// The slowest decay rate `min σ` (1/s) over the lowest [`DECAY_MODES`]
/// damped modes and every mode below twice the excitation `omega` (rad/s):
/// the start-up transient of a run from rest falls at least as fast as
/// `e^{−σt}` in the modes a first-harmonic fit at ω can see. 0 for an
/// undamped string (the transient never decays).
pub fn slowest_decay_rate(model: &Model, omega: f64) -> Result<f64, AnalyticError> {
    check_model(model)?;
    let mut count = DECAY_MODES;
    loop {
        let modes = damped_modes(model, count)?;
        let highest = modes.last().map_or(0.0, |m| m.undamped);
        if highest > 2.0 * omega || count >= 400 {
            return Ok(modes.iter().map(|m| m.decay_rate).fold(f64::INFINITY, f64::min).max(0.0));
        }
        count *= 2;
    }
}

#[cfg(test)]
mod tests;
