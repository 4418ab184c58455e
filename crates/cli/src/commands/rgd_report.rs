//! What `check` says about `bit.model = "rgd"` (issue 19): the steady
//! drilling state of the Richard–Germay–Detournay law at the set WOB and
//! speed ([`bitbounce_analytic::steady_drilling`]: ω₀, V₀, the depth of cut,
//! the WOB and TOB split into cutting and contact) and the paper's
//! dimensionless groups (Richard, Germay & Detournay, J. Sound Vib. 305,
//! 2007): the time scale `t_* = √(I/C)`, the length scale `L_* = 2C/(εa²)`,
//! `ψ = ζεa t_*²/M` (the axial stiffness of the cutting process on the bit
//! mass), the blade count n, and the steady state scaled by them, `ω₀t_*`,
//! `v₀ = V₀t_*/L_*`, `δ₀ = d₀/L_*`, with the wear-flat ratio `σal/W₀`. The
//! rigid-string quantities of the paper are read off the distributed
//! string: M the mass of the bottom section (the BHA), I its rotary inertia
//! ρJL plus `bit.inertia`, C the torsional stiffness `1/Σ L/GJ` of the
//! sections above it (one section: C = GJ/L and I = ρJL/3 + `bit.inertia`,
//! the equivalent inertia of a spring's own mass).

use crate::commands::torsion_report::{set_speed, speed_entry, speed_text};
use crate::units;
use bitbounce_analytic::{steady_drilling, AnalyticError, RgdBit, SteadyDrilling, TorsionalModel};
use bitbounce_model::display::LengthScale;
use bitbounce_model::{BitModel, Model};
use serde_json::json;

/// The RGD law of `bit.model = "rgd"`; `None` for the lobed bit.
pub fn rgd_bit(model: &Model) -> Option<RgdBit> {
    let BitModel::Rgd(p) = model.bit.model else { return None };
    Some(RgdBit {
        blades: p.blades,
        radius: model.bit.radius.unwrap_or(0.0),
        intrinsic_specific_energy: p.intrinsic_specific_energy,
        cutting_ratio: p.cutting_ratio,
        contact_strength: p.contact_strength,
        wear_flat_length: p.wear_flat_length,
        friction: p.friction,
        geometry: p.geometry,
    })
}

/// The rigid-string M (kg), I (kg·m²), C (N·m/rad) of the paper, from the
/// distributed string (module doc).
pub fn rigid_equivalent(model: &Model, torsion: &TorsionalModel) -> (f64, f64, f64) {
    let last = torsion.sections.len() - 1;
    let bha = &torsion.sections[last];
    let mass = model.sections[last].mass();
    if last == 0 {
        let stiffness = bha.torsional_stiffness() / bha.length;
        return (mass, bha.inertia_per_length() * bha.length / 3.0 + torsion.bit_inertia, stiffness);
    }
    let compliance: f64 = torsion.sections[..last].iter().map(|s| s.length / s.torsional_stiffness()).sum();
    (mass, bha.inertia_per_length() * bha.length + torsion.bit_inertia, 1.0 / compliance)
}

/// The steady state and the groups.
pub struct RgdReport {
    pub bit: RgdBit,
    pub steady: SteadyDrilling,
    /// (name, symbol, value) of each dimensionless group or scale.
    pub groups: Vec<(&'static str, &'static str, f64)>,
}

impl RgdReport {
    pub fn of(model: &Model, torsion: &TorsionalModel) -> Option<Result<Self, AnalyticError>> {
        let bit = rgd_bit(model)?;
        Some(steady_drilling(&bit, model.bit.wob, set_speed(model)).map(|steady| {
            let (mass, inertia, stiffness) = rigid_equivalent(model, torsion);
            let time = (inertia / stiffness).sqrt();
            let length = 2.0 * stiffness / (bit.intrinsic_specific_energy * bit.radius * bit.radius);
            let psi = bit.cutting_ratio * bit.intrinsic_specific_energy * bit.radius * time * time / mass;
            let groups = vec![
                ("time scale", "t_* = √(I/C) (s)", time),
                ("length scale", "L_* = 2C/(εa²) (m)", length),
                ("cutting stiffness on the bit mass", "ψ = ζεa t_*²/M", psi),
                ("blades", "n", f64::from(bit.blades)),
                ("scaled speed", "ω₀ t_*", steady.angular_velocity * time),
                ("scaled ROP", "v₀ = V₀ t_*/L_*", steady.rop * time / length),
                ("scaled depth of cut", "δ₀ = d₀/L_*", steady.depth_of_cut / length),
                ("wear-flat ratio", "σal/W₀", bit.contact_force() / steady.wob),
                ("rigid-string mass (BHA)", "M (kg)", mass),
                ("rigid-string inertia", "I (kg·m²)", inertia),
                ("rigid-string torsional stiffness", "C (N·m/rad)", stiffness),
            ];
            RgdReport { bit, steady, groups }
        }))
    }

    /// The group named `name` (as listed in `groups`), NaN for a name not there.
    pub fn group(&self, name: &str) -> f64 {
        self.groups.iter().find(|(n, _, _)| *n == name).map_or(f64::NAN, |(_, _, v)| *v)
    }

    pub fn print(&self) {
        let s = &self.steady;
        let force = |v: f64| units::text(v, "N", LengthScale::Geometry, 4);
        let torque = |v: f64| units::text(v, "N*m", LengthScale::Geometry, 4);
        outln!(
            "RGD bit (Richard, Germay & Detournay 2007): n = {}, a = {}, ε = {:.4e} Pa, ζ = {}, σ = {:.4e} Pa, l = {}, μ = {}, γ = {}",
            self.bit.blades,
            units::text(self.bit.radius, "m", LengthScale::Vibration, 4),
            self.bit.intrinsic_specific_energy,
            self.bit.cutting_ratio,
            self.bit.contact_strength,
            units::text(self.bit.wear_flat_length, "m", LengthScale::Vibration, 4),
            self.bit.friction,
            self.bit.geometry
        );
        outln!(
            "  steady drilling: ω₀ = {}, V₀ = {}, depth of cut d₀ = {} per revolution, delay t_n = {:.5} s",
            speed_text(s.angular_velocity),
            units::text(s.rop, "m/s", LengthScale::Penetration, 4),
            units::text(s.depth_of_cut, "m", LengthScale::Vibration, 4),
            s.delay
        );
        outln!(
            "  WOB {} = cutting {} + contact {}; TOB {} = cutting {} + contact {}",
            force(s.wob),
            force(s.wob - s.contact_force),
            force(s.contact_force),
            torque(s.tob),
            torque(self.bit.cutting_torque(s.depth_of_cut)),
            torque(self.bit.contact_torque(s.contact_force))
        );
        outln!("  dimensionless groups (the paper's symbols):");
        for (name, symbol, value) in &self.groups {
            outln!("    {symbol:<22} = {value:<14.6e} {name}");
        }
    }

    pub fn json(&self) -> serde_json::Value {
        let s = &self.steady;
        let mut steady = units::json_entries(&[
            ("wob", s.wob, "N"),
            ("contact_force", s.contact_force, "N"),
            ("tob", s.tob, "N*m"),
            ("cutting_torque", self.bit.cutting_torque(s.depth_of_cut), "N*m"),
        ]);
        steady.extend([speed_entry("angular_velocity", s.angular_velocity)]);
        steady.insert("rop_m_s".into(), s.rop.into());
        steady.insert("depth_of_cut_m".into(), s.depth_of_cut.into());
        steady.insert("delay_s".into(), s.delay.into());
        let groups: Vec<_> = self
            .groups
            .iter()
            .map(|(name, symbol, value)| json!({ "name": name, "symbol": symbol, "value": value }))
            .collect();
        json!({ "parameters": self.bit, "steady_drilling": steady, "groups": groups })
    }
}
