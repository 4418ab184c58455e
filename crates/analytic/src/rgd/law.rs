//! The bit–rock interaction law of Richard, Germay & Detournay (J. Sound
//! Vib. 305, 2007) for a drag bit, and the steady drilling state it implies.
//! The law splits the bit's force and torque into a cutting part,
//! proportional to the depth of cut per revolution `d`, and a frictional
//! contact part on the wear flats, independent of `d` while the bit is in
//! contact and moving forward.

use crate::error::AnalyticError;
use std::f64::consts::TAU;

/// The parameters of the law, SI.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RgdBit {
    /// Number of blades `n` (the delay is the time to turn `2π/n`).
    pub blades: u32,
    /// Bit radius `a`, m.
    pub radius: f64,
    /// Intrinsic specific energy `ε` of the rock, Pa (J/m³).
    pub intrinsic_specific_energy: f64,
    /// Cutting ratio `ζ` (dimensionless): vertical over horizontal cutting force.
    pub cutting_ratio: f64,
    /// Contact strength `σ`, Pa: normal stress under the wear flats.
    pub contact_strength: f64,
    /// Total wear-flat length `l`, m.
    pub wear_flat_length: f64,
    /// Friction coefficient `μ` of the wear flats on the rock.
    pub friction: f64,
    /// Bit geometry factor `γ` (dimensionless, ≈ 1 for a flat-faced bit).
    pub geometry: f64,
}

impl RgdBit {
    /// Checks what the law relies on: at least one blade, positive finite
    /// `a`, `ε`, `ζ`; finite non-negative `σ`, `l`, `μ`, `γ`.
    pub fn check(&self) -> Result<(), AnalyticError> {
        let invalid = |reason: String| Err(AnalyticError::InvalidModel { reason });
        if self.blades == 0 {
            return invalid("bit.blades = 0: the bit needs at least one blade".into());
        }
        for (name, value) in [
            ("radius", self.radius),
            ("intrinsic_specific_energy", self.intrinsic_specific_energy),
            ("cutting_ratio", self.cutting_ratio),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return invalid(format!("bit.{name} = {value}: must be positive and finite"));
            }
        }
        for (name, value) in [
            ("contact_strength", self.contact_strength),
            ("wear_flat_length", self.wear_flat_length),
            ("friction", self.friction),
            ("geometry", self.geometry),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return invalid(format!("bit.{name} = {value}: must be finite and not negative"));
            }
        }
        Ok(())
    }

    /// Cutting force `W_c = ζ ε a d` (RGD 2007 eq. for the cutting
    /// component), N, for the depth of cut per revolution `depth` (m, the
    /// sum `n d_n` over the blades).
    pub fn cutting_force(&self, depth: f64) -> f64 {
        self.cutting_ratio * self.intrinsic_specific_energy * self.radius * depth
    }

    /// Cutting torque `T_c = ½ ε a² d`, N·m, for the depth of cut per
    /// revolution `depth` (m).
    pub fn cutting_torque(&self, depth: f64) -> f64 {
        0.5 * self.intrinsic_specific_energy * self.radius * self.radius * depth
    }

    /// Fully mobilised frictional contact force `W_f = σ a l`, N: the
    /// wear flats pressed on the rock at the contact strength.
    pub fn contact_force(&self) -> f64 {
        self.contact_strength * self.radius * self.wear_flat_length
    }

    /// Frictional contact torque `T_f = ½ μ γ a W_f`, N·m, for a contact
    /// force `contact_force` (N) on the wear flats.
    pub fn contact_torque(&self, contact_force: f64) -> f64 {
        0.5 * self.friction * self.geometry * self.radius * contact_force
    }

    /// Delay `t_n = 2π/(n ω)`, s: the time the bit takes to turn from one
    /// blade to the next at constant angular velocity `omega` (rad/s).
    pub fn delay(&self, omega: f64) -> f64 {
        TAU / (f64::from(self.blades) * omega)
    }
}

/// Mechanical specific energy (Teale 1965) `MSE = W/A + ω T/(A V)`, Pa:
/// the work the bit does per unit volume of rock removed, from the weight
/// on bit `wob` (N), the torque on bit `tob` (N·m), the bit's angular
/// velocity `omega` (rad/s, = 2π·RPM with RPM in rev/s), its rate of
/// penetration `rop` (m/s) and the bit's face area `area` (m², πa²).
/// `None` when `rop ≤ 0` (or any input is not finite): no rock was removed,
/// so there is no energy per volume — never a negative or infinite one.
pub fn mechanical_specific_energy(wob: f64, tob: f64, omega: f64, rop: f64, area: f64) -> Option<f64> {
    let finite = [wob, tob, omega, rop, area].iter().all(|v| v.is_finite());
    (finite && rop > 0.0 && area > 0.0).then(|| wob / area + omega * tob / (area * rop))
}

/// Steady drilling at constant WOB and angular velocity.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SteadyDrilling {
    /// Weight on bit W₀, N.
    pub wob: f64,
    /// Bit angular velocity ω₀, rad/s.
    pub angular_velocity: f64,
    /// Depth of cut per revolution d₀ = n d_n, m.
    pub depth_of_cut: f64,
    /// Rate of penetration V₀ = d₀ ω₀ / 2π, m/s.
    pub rop: f64,
    /// Torque on bit T₀, N·m.
    pub tob: f64,
    /// Contact force carried by the wear flats, N (≤ σ a l).
    pub contact_force: f64,
    /// Delay t_n = 2π/(n ω₀), s.
    pub delay: f64,
}

impl SteadyDrilling {
    /// Its mechanical specific energy ([`mechanical_specific_energy`]) on
    /// the face of a bit of radius `radius` (m), Pa; `None` without
    /// penetration (W₀ ≤ σal). In closed form
    /// `W₀/(πa²) + ε + μγσl/d₀`: the cutting part of the torque costs ε per
    /// volume, the flats' friction `μγσl/d₀`.
    pub fn mechanical_specific_energy(&self, radius: f64) -> Option<f64> {
        let area = std::f64::consts::PI * radius * radius;
        mechanical_specific_energy(self.wob, self.tob, self.angular_velocity, self.rop, area)
    }
}

/// The steady drilling state of `bit` under WOB `wob` (N) turning at
/// `omega` (rad/s).
///
/// With `u_b = V₀ t` and `φ_b = ω₀ t` the delay equation
/// `φ_b(t) − φ_b(t − t_n) = 2π/n` gives `t_n = 2π/(n ω₀)`, each blade cuts
/// `d_n = u_b(t) − u_b(t − t_n) = V₀ t_n`, and the depth per revolution is
/// `d₀ = n d_n = 2π V₀/ω₀`, i.e. `V₀ = d₀ ω₀ / 2π`. The axial balance of the
/// bit `W₀ = W_c + W_f = ζ ε a d₀ + σ a l` gives
/// `d₀ = (W₀ − σ a l)/(ζ ε a)` and the torque `T₀ = ½ ε a² d₀ + ½ μ γ a σ a l`.
/// Below `W₀ = σ a l` the flats carry the whole WOB without being fully
/// mobilised (the contact force is set-valued in `[0, σ a l]` in the
/// paper): `d₀ = 0`, no penetration, `W_f = W₀`, `T₀ = ½ μ γ a W₀`.
pub fn steady_drilling(bit: &RgdBit, wob: f64, omega: f64) -> Result<SteadyDrilling, AnalyticError> {
    bit.check()?;
    if !(wob.is_finite() && wob >= 0.0) {
        return Err(AnalyticError::InvalidModel { reason: format!("wob = {wob} N: must be finite and not negative") });
    }
    if !(omega.is_finite() && omega > 0.0) {
        return Err(AnalyticError::InvalidModel {
            reason: format!("bit angular velocity = {omega} rad/s: must be positive and finite"),
        });
    }
    let contact_force = wob.min(bit.contact_force());
    let depth_of_cut = (wob - contact_force) / (bit.cutting_ratio * bit.intrinsic_specific_energy * bit.radius);
    Ok(SteadyDrilling {
        wob,
        angular_velocity: omega,
        depth_of_cut,
        rop: depth_of_cut * omega / TAU,
        tob: bit.cutting_torque(depth_of_cut) + bit.contact_torque(contact_force),
        contact_force,
        delay: bit.delay(omega),
    })
}
