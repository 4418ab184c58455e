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
use crate::field::{Field, WaveSegment};
use crate::modes::natural_frequencies;
use crate::transfer::axial_field;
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

/// Newton's method on the field's damped characteristic function from
/// `start`, with the derivative by a central difference (the function is
/// entire; a step of 1e-6 of |ω| leaves an error far below the root's
/// precision needs). `floor` (rad/s) is the smallest |ω| the step tolerance
/// is relative to, so a root at or near 0 (a rigid-body mode) converges.
fn newton<S: WaveSegment>(field: &Field<'_, S>, start: Complex64, scale: f64, floor: f64) -> Option<Complex64> {
    let f = |omega: Complex64| field.damped_characteristic(omega, scale);
    let mut omega = start;
    for _ in 0..NEWTON_ITERATIONS {
        let h = 1e-6 * omega.norm().max(1e-3);
        let value = f(omega);
        let df = (f(omega + h) - f(omega - h)) / (2.0 * h);
        if !(value.is_finite() && df.is_finite()) || df.norm() == 0.0 {
            return None;
        }
        let delta = value / df;
        omega -= delta;
        if delta.norm() <= 1e-13 * omega.norm().max(floor) {
            return Some(omega);
        }
    }
    // Converged to rounding but not below the threshold: accept a small residual step.
    let value = f(omega);
    let df = if omega.norm() >= floor {
        (f(omega * (1.0 + 1e-6)) - value) / (omega * 1e-6)
    } else {
        let h = floor * 1e-6;
        (f(omega + h) - value) / h
    };
    ((value / df).norm() <= 1e-9 * omega.norm().max(floor)).then_some(omega)
}

/// Follows each undamped root `undamped` (rad/s; 0 for a rigid-body mode)
/// of `field` as every dashpot is scaled from 0 to its value: the damped
/// modes in the same order. `floor` as for [`newton`].
pub(crate) fn field_damped_modes<S: WaveSegment>(
    field: &Field<'_, S>,
    undamped: &[f64],
    floor: f64,
) -> Result<Vec<DampedMode>, AnalyticError> {
    let mut modes = Vec::with_capacity(undamped.len());
    for &w0 in undamped {
        let mut omega = Complex64::new(w0, 0.0);
        for step in 1..=CONTINUATION_STEPS {
            let scale = step as f64 / CONTINUATION_STEPS as f64;
            omega = newton(field, omega, scale, floor)
                .ok_or(AnalyticError::DampedModeNotFound { frequency_hz: w0 / std::f64::consts::TAU })?;
        }
        modes.push(DampedMode { undamped: w0, angular_frequency: omega.re, decay_rate: omega.im });
    }
    Ok(modes)
}

/// The lowest `count` damped modes, in the order of their undamped
/// frequencies.
pub fn damped_modes(model: &Model, count: usize) -> Result<Vec<DampedMode>, AnalyticError> {
    check_model(model)?;
    let undamped: Vec<f64> = natural_frequencies(model, count)?.iter().map(|m| m.angular_frequency).collect();
    // The axial field has no rigid-body mode (the collar bottom is held or
    // on the shock-sub spring): no floor below the roots' own size.
    field_damped_modes(&axial_field(model), &undamped, 0.0)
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
