//! The damped torsional steady state under a sinusoidal fluctuation of the
//! torque on bit, `ΔTOB(t) = T₀ sin ωt = Im(T₀ e^{iωt})` (positive: the rock
//! resists more). The bit's equation `J_bit φ̈(L) = T(L) − TOB` about steady
//! rotation gives the forced bottom condition `F(L) + Z_bit φ(L) = −T₀`
//! with `Z_bit = −J_bit ω²` and `F = GJ φ_x = −T`; the top drive is held or
//! `F(0) = (J_td s² + k_p s + k_i) φ(0)`. Phasors as in the axial steady
//! state: amplitudes are peak values, phases leads over `sin ωt`.

use super::params::TorsionalModel;
use crate::error::AnalyticError;
use crate::steady::{field_steady, Phasor};
use crate::transfer::{state_at_depth, Damping, WaveState};
use num_complex::Complex64;

/// The torsional steady state at one angular frequency. `WaveState`s hold
/// the twist φ (rad) as `displacement` and `F = GJ φ_x = −T` (N·m) as
/// `force`.
#[derive(Debug, Clone)]
pub struct TorsionalSteadyState<'m> {
    model: &'m TorsionalModel,
    /// Excitation angular frequency ω, rad/s.
    pub omega: f64,
    /// Peak bit-torque fluctuation T₀, N·m.
    pub torque_amplitude: f64,
    /// At the top of the string.
    pub top: WaveState,
    /// At the bit.
    pub bit: WaveState,
}

/// Solves the torsional steady state of `model` at `omega` (rad/s, ≥ 0)
/// under a bit-torque fluctuation of peak `torque_amplitude` (N·m). At ω = 0
/// the static twist of a torque step (needs k_i > 0 or a held top).
pub fn torsional_steady_state(
    model: &TorsionalModel,
    omega: f64,
    torque_amplitude: f64,
) -> Result<TorsionalSteadyState<'_>, AnalyticError> {
    model.check()?;
    if !(omega.is_finite() && omega >= 0.0) {
        return Err(AnalyticError::InvalidFrequency { omega });
    }
    if !torque_amplitude.is_finite() {
        return Err(AnalyticError::InvalidModel {
            reason: format!("bit torque amplitude = {torque_amplitude}: must be finite"),
        });
    }
    let forcing = Complex64::new(-torque_amplitude, 0.0);
    let (top, bit) = field_steady(&model.field(0.0), omega, forcing)?;
    Ok(TorsionalSteadyState { model, omega, torque_amplitude, top, bit })
}

impl TorsionalSteadyState<'_> {
    /// φ and F at `depth` (m, 0 … L; 10⁻⁹·L of rounding past the bit accepted).
    pub fn state_at(&self, depth: f64) -> Result<WaveState, AnalyticError> {
        let length = self.model.length();
        if !(depth >= 0.0 && depth <= length * (1.0 + 1e-9)) {
            return Err(AnalyticError::DepthOutOfRange { depth, length });
        }
        Ok(state_at_depth(&self.model.sections, self.omega, Damping::Included, self.top, depth))
    }

    /// Twist φ(x), rad, at `depth` (m).
    pub fn twist_at(&self, depth: f64) -> Result<Phasor, AnalyticError> {
        Ok(Phasor(self.state_at(depth)?.displacement))
    }

    /// Angular velocity φ̇ = iωφ, rad/s, at `depth` (m).
    pub fn angular_velocity_at(&self, depth: f64) -> Result<Phasor, AnalyticError> {
        Ok(Phasor(Complex64::new(0.0, self.omega) * self.state_at(depth)?.displacement))
    }

    /// Torque `T = −GJ φ_x`, N·m, at `depth` (m): positive in the sense of
    /// rotation, applied by the string above to the string below.
    pub fn torque_at(&self, depth: f64) -> Result<Phasor, AnalyticError> {
        Ok(Phasor(-self.state_at(depth)?.force))
    }

    /// Torque into the top of the string `T(0)`, N·m.
    pub fn surface_torque(&self) -> Phasor {
        Phasor(-self.top.force)
    }

    /// Dynamic motor torque, N·m: `−(k_p s + k_i) φ(0)` under PI (what the
    /// controller adds), `T(0)` under stiff control (the inertia does not
    /// move, so the motor supplies all of it).
    pub fn motor_torque(&self) -> Phasor {
        let s = Complex64::new(0.0, self.omega);
        match self.model.top_drive.control {
            super::TopDriveControl::Stiff => self.surface_torque(),
            super::TopDriveControl::Pi { gain_p, gain_i } => Phasor(-(gain_p * s + gain_i) * self.top.displacement),
        }
    }

    /// Angular velocity of the top `iω φ(0)`, rad/s (0 under stiff control).
    pub fn surface_angular_velocity(&self) -> Phasor {
        Phasor(Complex64::new(0.0, self.omega) * self.top.displacement)
    }

    /// Angular velocity of the bit `iω φ(L)`, rad/s.
    pub fn bit_angular_velocity(&self) -> Phasor {
        Phasor(Complex64::new(0.0, self.omega) * self.bit.displacement)
    }
}
