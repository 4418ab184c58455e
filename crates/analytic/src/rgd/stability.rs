//! The law linearised about steady drilling, with its regenerative delay,
//! and the characteristic functions of the string that carries it: the
//! rigid string of Richard, Germay & Detournay (2007) in closed form and
//! the distributed axial–torsional string through the wave fields'
//! transfer matrices.
//!
//! Perturb the steady motion, `u_b = V₀t + ū`, `φ_b = ω₀t + φ̄`. The delay
//! equation `φ_b(t) − φ_b(t − t_n) = 2π/n` gives to first order
//! `ω₀ δt_n = −(φ̄(t) − φ̄(t − τ))` with `τ = 2π/(nω₀)`, so the depth cut
//! per blade changes by `δd_n = ū(t) − ū(t − τ) − (V₀/ω₀)(φ̄(t) − φ̄(t − τ))`:
//! the delay itself varies, and that is the axial–torsional coupling. In
//! the Laplace variable, with `E(s) = 1 − e^{−sτ}`,
//! `δW = k_W E(s) (Ū − r Φ̄)`, `δT = k_T E(s) (Ū − r Φ̄)`,
//! `k_W = n ζ ε a` (N/m), `k_T = ½ n ε a²` (N), `r = V₀/ω₀ = d₀/2π` (m/rad).
//! The frictional contact is constant while the bit is in contact and
//! moving forward, so it drops out of the linearisation.
//!
//! Each field gives at the bit the generalised force `R(s)` an agent must
//! apply to hold its free motion `q(s)` (both entire, [`Field::damped_bottom`]):
//! the axial balance `R_a A = −δW`, the torsional `R_t B = −δT` (the field's
//! "force" is −torque) with `Ū = q_a A`, `Φ̄ = q_t B`. Their determinant is
//! the characteristic function, entire in s (the E² terms cancel):
//! `Δ(s) = R_a R_t + E(s) (k_W q_a R_t − r k_T q_t R_a)`.
//! For a rigid string (axial mass M under a constant hook load, rotary
//! inertia I on a torsional spring C to a table turning at ω₀) `q = 1`,
//! `R_a = M s²`, `R_t = I s² + C`.

use super::law::{RgdBit, SteadyDrilling};
use super::roots::{checked_laplace_roots, laplace_roots, LaplaceRoot, RightHalfPlane};
use crate::field::{End, Field, Lumped, WaveSegment};
use crate::torsion::TorsionalModel;
use crate::AnalyticError;
use bitbounce_model::{Model, Section};
use num_complex::Complex64;

/// The law's linearisation about a steady drilling state.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Linearised {
    /// `k_W = n ζ ε a`, N/m: WOB per metre of depth cut per blade.
    pub force_gain: f64,
    /// `k_T = ½ n ε a²`, N·m/m: TOB per metre of depth cut per blade.
    pub torque_gain: f64,
    /// `r = V₀/ω₀`, m/rad: the advance per radian turned.
    pub advance_per_radian: f64,
    /// `τ = 2π/(nω₀)`, s.
    pub delay: f64,
}

impl Linearised {
    /// The linearisation of `bit` about `steady` (see the module doc).
    pub fn new(bit: &RgdBit, steady: &SteadyDrilling) -> Self {
        let n = f64::from(bit.blades);
        Self {
            force_gain: n * bit.cutting_force(1.0),
            torque_gain: n * bit.cutting_torque(1.0),
            advance_per_radian: steady.rop / steady.angular_velocity,
            delay: steady.delay,
        }
    }

    /// The regenerative factor `E(s) = 1 − e^{−sτ}` (dimensionless).
    pub fn regeneration(&self, s: Complex64) -> Complex64 {
        1.0 - (-s * self.delay).exp()
    }

    /// `E(s)/s`, s, entire: the series `τ(1 − sτ/2 + (sτ)²/6 − (sτ)³/24)`
    /// for |sτ| < 10⁻³ (truncation < 10⁻¹³ relative), the quotient otherwise.
    fn regeneration_over_s(&self, s: Complex64) -> Complex64 {
        let z = s * self.delay;
        if z.norm() < 1e-3 {
            self.delay * (1.0 - z / 2.0 * (1.0 - z / 3.0 * (1.0 - z / 4.0)))
        } else {
            self.regeneration(s) / s
        }
    }

    /// `Δ(s) = R_a R_t + E(s)(k_W q_a R_t − r k_T q_t R_a)` from the bit-end
    /// states `(q_a, R_a)` and `(q_t, R_t)` of the axial and torsional fields.
    pub fn coupled(&self, s: Complex64, axial: (Complex64, Complex64), torsional: (Complex64, Complex64)) -> Complex64 {
        let (q_a, r_a) = axial;
        let (q_t, r_t) = torsional;
        r_a * r_t
            + self.regeneration(s)
                * (self.force_gain * q_a * r_t - self.advance_per_radian * self.torque_gain * q_t * r_a)
    }
}

/// The rigid string of Richard, Germay & Detournay (2007): one body with
/// axial mass M under a constant hook load, rotary inertia I, turned
/// through a torsional spring C by a table at constant ω₀.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RigidString {
    /// M, kg.
    pub mass: f64,
    /// I, kg·m².
    pub inertia: f64,
    /// C, N·m/rad.
    pub torsional_stiffness: f64,
}

impl RigidString {
    /// The rigid string's characteristic function with the trivial root
    /// s = 0 (a constant axial offset, which leaves the depth of cut
    /// unchanged) divided out:
    /// `Δ(s)/s = M s (I s² + C) + (E(s)/s)(k_W (I s² + C) − r k_T M s²)`.
    pub fn characteristic(&self, law: &Linearised, s: Complex64) -> Complex64 {
        let torsion = self.inertia * s * s + self.torsional_stiffness;
        self.mass * s * torsion
            + law.regeneration_over_s(s)
                * (law.force_gain * torsion - law.advance_per_radian * law.torque_gain * self.mass * s * s)
    }

    /// The frequencies the search needs: `√(C/I)`, `√(k_W/M)` and `1/τ`
    /// (rad/s); the smallest sets the start spacing.
    fn scales(&self, law: &Linearised) -> [f64; 3] {
        [(self.torsional_stiffness / self.inertia).sqrt(), (law.force_gain / self.mass).sqrt(), 1.0 / law.delay]
    }

    /// The roots of [`RigidString::characteristic`] with
    /// `0 ≤ Im s ≤ max_frequency` (rad/s) that the search finds, rightmost
    /// first.
    pub fn roots(&self, law: &Linearised, max_frequency: f64) -> Result<Vec<LaplaceRoot>, AnalyticError> {
        for (name, value) in
            [("mass", self.mass), ("inertia", self.inertia), ("torsional_stiffness", self.torsional_stiffness)]
        {
            if !(value.is_finite() && value > 0.0) {
                return Err(AnalyticError::InvalidModel {
                    reason: format!("rigid string {name} = {value}: must be positive and finite"),
                });
            }
        }
        let scale = self.scales(law).into_iter().fold(f64::INFINITY, f64::min);
        Ok(laplace_roots(|s| self.characteristic(law, s), scale, max_frequency))
    }
}

/// A free end (no mass, dashpot or spring): the bit end of a field on
/// which the bit–rock law acts.
pub(crate) const FREE_END: End = End::Lumped(Lumped { mass: 0.0, damping: 0.0, stiffness: 0.0 });

/// `Δ(s)` of the distributed string: `axial` and `torsional` are the two
/// wave fields, each with its bottom the bit (free, or the bit's own
/// mass/inertia as a lumped end); `s` the Laplace variable (1/s). The
/// fields work in `e^{iωt}`, so they are evaluated at `ω = −i s`.
pub(crate) fn distributed_characteristic<A: WaveSegment, T: WaveSegment>(
    axial: &Field<'_, A>,
    torsional: &Field<'_, T>,
    law: &Linearised,
    s: Complex64,
) -> Complex64 {
    let omega = -Complex64::i() * s;
    law.coupled(s, axial.damped_bottom(omega, 1.0), torsional.damped_bottom(omega, 1.0))
}

/// The axial field with the bit free at the collar bottom: the model's
/// sections under the rig (M, c_r, k as in every axial solution). The bit
/// below a shock sub (a second body) is not modelled here.
fn axial_field_on_the_rock(model: &Model) -> Result<Field<'_, Section>, AnalyticError> {
    crate::check_model(model)?;
    if model.shock_sub.is_some() {
        return Err(AnalyticError::InvalidModel {
            reason: "shock_sub with the RGD bit: the linearised model has the bit at the collar bottom only".into(),
        });
    }
    let axial = crate::transfer::axial_field(model);
    Ok(Field { bottom: FREE_END, ..axial })
}

/// Roots of the distributed axial–torsional characteristic function
/// `Δ(s)` (module doc) for the axial string of `model` (rig on top, bit
/// free at the collar bottom) and the torsional string `torsion` (top drive
/// on top, bit inertia at the bottom), coupled at the bit by `law`; those
/// with `0 ≤ Im s ≤ max_frequency` (rad/s) that the search finds,
/// rightmost first. The search starts are spaced a quarter of the smaller
/// of the lowest undamped torsional natural frequency and 1/τ.
pub fn distributed_roots(
    model: &Model,
    torsion: &TorsionalModel,
    law: &Linearised,
    max_frequency: f64,
) -> Result<(Vec<LaplaceRoot>, Option<RightHalfPlane>), AnalyticError> {
    let axial = axial_field_on_the_rock(model)?;
    torsion.check()?;
    let torsional = torsion.field(0.0);
    let lowest = crate::modes::field_natural_frequencies(&torsional, 1)?[0];
    let scale = lowest.min(1.0 / law.delay);
    let characteristic = |s| distributed_characteristic(&axial, &torsional, law, s);
    // Growing roots of a long delay sit near Re s ~ 1/τ; ten times that
    // bounds the box the argument principle checks.
    let re_max = 10.0 * scale.max(1.0 / law.delay);
    Ok(checked_laplace_roots(characteristic, scale, max_frequency, re_max))
}
