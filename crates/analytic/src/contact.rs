//! The linear prediction of bit lift-off. While the bit stays on the rock
//! the unilateral model is linear, so its contact force is `WOB0 + ΔF(t)`
//! with `ΔF` the dynamic contact force of the same model with the bit held
//! on the rock (bilaterally); the bit starts to lift off where the steady
//! amplitude `|ΔF|` reaches the static WOB0. `|ΔF|` is linear in the
//! rock-surface amplitude a0, so the onset is `|ΔF/a0|·a0 = WOB0`.
//!
//! Bonded contact: `ΔF` is the seed eq. 10 dynamic WOB `−N(L)`
//! ([`crate::SteadyState::wob`]). Unilateral contact (docs/model.md, issue
//! 5): the bit is a body of mass m_b on the rock spring and dashpot
//! `Z_r = k_r + iωc_r`, below the shock sub `Z_s = K + iωc_s` or lumped with
//! the collar bottom when there is none, and `ΔF = Z_r (U_bit − S)`. For
//! m_b → 0 and k_r → ∞ this is the bonded `−N(L)`; the bit's inertia
//! `m_b ω² a0` and the rock's compliance are the difference.

use crate::error::{check_model, AnalyticError};
use crate::steady::{steady_state, Phasor};
use crate::transfer::{shock_sub_impedance, state_at_bottom, top_impedance, Damping, WaveState};
use bitbounce_model::{Bit, Contact, Model};
use num_complex::Complex64;
use std::f64::consts::TAU;

/// Rock impedance under the bit `Z_r = k_r + iωc_r`, N/m.
fn rock_impedance(bit: &Bit, omega: f64) -> Complex64 {
    Complex64::new(bit.rock_stiffness, omega * bit.rock_damping)
}

/// The dynamic contact force `ΔF` (N, compression positive; `ΔF(t) =
/// Im(ΔF e^{iωt})`) of `model` at angular frequency `omega` (rad/s, ≥ 0)
/// with the bit held on the rock: bonded, seed eq. 10's `−N(L)`; unilateral,
/// `ΔF = Z_r (U_bit − S)` of the bit body on the rock (module docs).
///
/// With the string's response to `[U, N](0) = [1, Z_top]` carried to the
/// collar bottom as `[U₁, N₁]` and `μ = m_b ω²` (N/m):
/// - shock sub: `ΔF = Z_r S (Z_s μ U₁ − (Z_s − μ) N₁) / ((Z_s + Z_r − μ) N₁ + Z_s (Z_r − μ) U₁)`;
/// - no shock sub (bit lumped with the collar bottom): `ΔF = Z_r S (μ U₁ − N₁) / (N₁ + (Z_r − μ) U₁)`,
///
/// both written without the difference `U_bit − S`, which cancels for a
/// stiff rock.
pub fn contact_force(model: &Model, omega: f64) -> Result<Phasor, AnalyticError> {
    if model.bit.contact == Contact::Bonded {
        return Ok(steady_state(model, omega)?.wob());
    }
    check_model(model)?;
    check_bit(&model.bit)?;
    if !(omega.is_finite() && omega >= 0.0) {
        return Err(AnalyticError::InvalidFrequency { omega });
    }
    let frequency_hz = omega / TAU;
    let damping = Damping::Included;
    let unit_top =
        WaveState { displacement: Complex64::new(1.0, 0.0), force: top_impedance(&model.rig, omega, damping) };
    let WaveState { displacement: u1, force: n1 } = state_at_bottom(&model.sections, omega, damping, unit_top);
    let rock = Complex64::new(model.bit.amplitude, 0.0);
    let zr = rock_impedance(&model.bit, omega);
    let mu = Complex64::new(model.bit.mass * omega * omega, 0.0);
    let (numerator, denominator) = match &model.shock_sub {
        Some(sub) => {
            let zs = shock_sub_impedance(sub, omega, damping);
            (zr * rock * (zs * mu * u1 - (zs - mu) * n1), (zs + zr - mu) * n1 + zs * (zr - mu) * u1)
        }
        None => (zr * rock * (mu * u1 - n1), n1 + (zr - mu) * u1),
    };
    let finite = |c: Complex64| c.re.is_finite() && c.im.is_finite();
    if !(finite(numerator) && finite(denominator)) {
        return Err(AnalyticError::NonFinite { what: "transfer through the string and bit", frequency_hz });
    }
    if denominator == Complex64::new(0.0, 0.0) {
        return Err(AnalyticError::Resonance { frequency_hz });
    }
    let force = numerator / denominator;
    if !finite(force) {
        return Err(AnalyticError::NonFinite { what: "contact force", frequency_hz });
    }
    Ok(Phasor(force))
}

/// The linear lift-off onset ratio `|ΔF(ω)| / WOB0` (dimensionless) of
/// `model` at its own excitation `ω = lobes · RPM · 2π/60`: above 1 the
/// linear model's contact force turns tensile once a period, so a bit that
/// may lift off does. Linear in a0; 0 without excitation, +∞ for a zero
/// WOB0 under any excitation.
pub fn lift_off_onset_ratio(model: &Model) -> Result<f64, AnalyticError> {
    let amplitude = contact_force(model, model.bit.excitation_angular_frequency())?.amplitude();
    Ok(if amplitude == 0.0 { 0.0 } else { amplitude / model.bit.wob })
}

/// The bit values the contact law relies on: finite, not negative.
fn check_bit(bit: &Bit) -> Result<(), AnalyticError> {
    for (name, value) in
        [("mass", bit.mass), ("rock_stiffness", bit.rock_stiffness), ("rock_damping", bit.rock_damping)]
    {
        if !(value.is_finite() && value >= 0.0) {
            return Err(AnalyticError::InvalidModel {
                reason: format!("bit.{name} = {value}: must be finite and not negative"),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_models::{dot, model, rig, steel, two_section_waves};
    use bitbounce_model::ShockSub;
    use nalgebra::{DMatrix, DVector};

    /// Two damped sections on a damped rig, unilateral, bit m_b on a damped rock.
    fn unilateral(shock_sub: Option<ShockSub>, mass: f64, rock_stiffness: f64, rock_damping: f64) -> Model {
        let mut m = model(
            vec![steel("pipe", 900.0, 3.8e-3, 80.0), steel("collars", 150.0, 1.9e-2, 120.0)],
            rig(5000.0, 1.1e7, 4.0e3),
            shock_sub,
        );
        m.bit = Bit { contact: Contact::Unilateral, mass, rock_stiffness, rock_damping, wob: 1.2e5, ..m.bit };
        m
    }

    /// Against an independent solve: the standing-wave form
    /// `U_j = A_j cos λ_j ξ + B_j sin λ_j ξ` per section, the top impedance,
    /// interface continuity, and the bit's own equation
    /// `−ω² m_b U_b = Z_s (U(L) − U_b) − Z_r (U_b − S)` with the shock sub
    /// `N(L) = −Z_s (U(L) − U_b)` (or, without one, the bit lumped with the
    /// collar bottom: `N(L) = μ U(L) − Z_r (U(L) − S)`), as a 5×5 (4×4)
    /// complex LU solve. Agreement to 1e-9 of |ΔF|: the system is well
    /// conditioned away from resonance (rounding ~1e-13 with k_r = 1e9).
    #[test]
    fn matches_a_direct_solve_with_the_bit_as_a_degree_of_freedom() {
        let sub = ShockSub { stiffness: 7.0e6, damping: 3.0e3 };
        for shock_sub in [None, Some(sub)] {
            let m = unilateral(shock_sub, 250.0, 1e9, 2e4);
            for omega in [0.3, 17.0, 41.0, 95.0] {
                let force = contact_force(&m, omega).unwrap().0;
                let waves = two_section_waves(&m, omega);
                let zr = Complex64::new(m.bit.rock_stiffness, omega * m.bit.rock_damping);
                let mu = Complex64::from(m.bit.mass * omega * omega);
                let zero = Complex64::from(0.0);
                let a0 = Complex64::from(m.bit.amplitude);
                // U2(l2) and N2(l2) as rows over [A1, B1, A2, B2].
                let (u_l, n_l) = (waves.bottom_displacement, waves.bottom_force);
                let mut rows: Vec<Vec<Complex64>> = waves.interface_rows.iter().map(|row| row.to_vec()).collect();
                let mut rhs = vec![zero, zero, zero];
                let expected = match &m.shock_sub {
                    Some(sub) => {
                        let zs = Complex64::new(sub.stiffness, omega * sub.damping);
                        for row in rows.iter_mut() {
                            row.push(zero);
                        }
                        // N(L) + Z_s U(L) − Z_s U_b = 0.
                        rows.push((0..4).map(|j| n_l[j] + zs * u_l[j]).chain([-zs]).collect());
                        // Z_s U(L) − (Z_s + Z_r − μ) U_b = −Z_r S.
                        rows.push((0..4).map(|j| zs * u_l[j]).chain([-(zs + zr - mu)]).collect());
                        rhs.extend([zero, -zr * a0]);
                        let x = DMatrix::from_fn(5, 5, |i, j| rows[i][j]).lu().solve(&DVector::from_vec(rhs)).unwrap();
                        zr * (x[4] - a0)
                    }
                    None => {
                        // N(L) − μ U(L) + Z_r U(L) = Z_r S.
                        rows.push((0..4).map(|j| n_l[j] + (zr - mu) * u_l[j]).collect());
                        rhs.push(zr * a0);
                        let x = DMatrix::from_fn(4, 4, |i, j| rows[i][j]).lu().solve(&DVector::from_vec(rhs)).unwrap();
                        zr * (dot(&u_l, x.as_slice()) - a0)
                    }
                };
                assert!((force - expected).norm() < 1e-9 * expected.norm(), "ω = {omega}: {force} vs {expected}");
            }
        }
    }

    /// A massless bit on an ever stiffer rock is the bonded model: ΔF → −N(L)
    /// with the relative difference falling like (string stiffness)/k_r
    /// (below 1e-5 at k_r = 1e13 N/m here), with and without shock sub.
    #[test]
    fn a_massless_bit_on_stiff_rock_is_the_bonded_wob() {
        for shock_sub in [None, Some(ShockSub { stiffness: 7.0e6, damping: 0.0 })] {
            for omega in [5.0, 30.0] {
                let m = unilateral(shock_sub.clone(), 0.0, 1e13, 0.0);
                let bonded = Model { bit: Bit { contact: Contact::Bonded, ..m.bit.clone() }, ..m.clone() };
                let wob = steady_state(&bonded, omega).unwrap().wob().0;
                assert_eq!(contact_force(&bonded, omega).unwrap().0, wob);
                let held = contact_force(&m, omega).unwrap().0;
                assert!((held - wob).norm() < 1e-5 * wob.norm(), "ω = {omega}: {held} vs {wob}");
            }
        }
    }

    /// The ratio is |ΔF|/WOB0, linear in a0, 0 without excitation.
    #[test]
    fn onset_ratio_is_linear_in_the_amplitude() {
        let mut m = unilateral(Some(ShockSub { stiffness: 7.0e6, damping: 0.0 }), 100.0, 1e10, 0.0);
        m.bit.rpm = 90.0;
        let omega = m.bit.excitation_angular_frequency();
        let ratio = lift_off_onset_ratio(&m).unwrap();
        assert_eq!(ratio, contact_force(&m, omega).unwrap().amplitude() / m.bit.wob);
        m.bit.amplitude *= 3.0;
        assert!((lift_off_onset_ratio(&m).unwrap() - 3.0 * ratio).abs() < 1e-13 * ratio);
        m.bit.amplitude = 0.0;
        assert_eq!(lift_off_onset_ratio(&m).unwrap(), 0.0);
        m.bit.amplitude = 0.01;
        m.bit.wob = 0.0;
        assert_eq!(lift_off_onset_ratio(&m).unwrap(), f64::INFINITY);
        m.bit.mass = -1.0;
        assert!(matches!(lift_off_onset_ratio(&m), Err(AnalyticError::InvalidModel { .. })));
        m.bit.mass = 1.0;
        assert!(matches!(contact_force(&m, f64::NAN), Err(AnalyticError::InvalidFrequency { .. })));
    }
}
