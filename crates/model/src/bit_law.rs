//! The bit's torque and bit–rock laws (issues 18 and 19), SI: `bit.torque_law`
//! (a constant torque on bit, or Coulomb friction on the WOB with a Stribeck
//! decay, the classic velocity-weakening source of stick-slip),
//! `bit.radius`, and `bit.model` (the seed's lobed rock surface, or the
//! cutting and frictional-contact law of Richard, Germay & Detournay 2007,
//! its parameters in a `[bit.rgd]` table). Every bad key is reported, not
//! the first only.

use crate::reader::TableReader;
use crate::units::{parse_quantity, Dimension as D};
use crate::{ConfigError, Problems};
use toml::Value;

/// `bit.torque_law`: the torque on bit TOB as the bit turns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TorqueLaw {
    /// `"constant"`: TOB = `torque` (N·m, `bit.torque`) whenever the bit turns.
    Constant { torque: f64 },
    /// `"coulomb_stribeck"`: for a turning bit
    /// `TOB(ω) = WOB·r_b·(μ_d + (μ_s − μ_d) e^{−|ω|/ω_s})·sign ω`, r_b the
    /// `bit.radius`; set-valued up to `μ_s·WOB·r_b` at ω = 0.
    CoulombStribeck {
        /// μ_s (`bit.static_friction`).
        static_friction: f64,
        /// μ_d (`bit.dynamic_friction`), ≤ μ_s.
        dynamic_friction: f64,
        /// ω_s, rad/s (`bit.stribeck_velocity`, a rotary speed: rpm or rad/s).
        stribeck_velocity: f64,
    },
}

impl TorqueLaw {
    /// The `bit.torque_law` name.
    pub fn as_str(&self) -> &'static str {
        match self {
            TorqueLaw::Constant { .. } => "constant",
            TorqueLaw::CoulombStribeck { .. } => "coulomb_stribeck",
        }
    }
}

/// `bit.model`: how the bit meets the rock.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BitModel {
    /// `"lobes"` (the default): the seed's rock surface `a0 sin(lobes·φ)`.
    Lobes,
    /// `"rgd"`: Richard, Germay & Detournay (J. Sound Vib. 305, 2007).
    Rgd(RgdParameters),
}

impl BitModel {
    pub fn as_str(&self) -> &'static str {
        match self {
            BitModel::Lobes => "lobes",
            BitModel::Rgd(_) => "rgd",
        }
    }
}

/// `[bit.rgd]`, SI; the bit radius `a` is `bit.radius`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RgdParameters {
    /// Blades n (`bit.rgd.blades`).
    pub blades: u32,
    /// Intrinsic specific energy ε, Pa (`intrinsic_specific_energy`).
    pub intrinsic_specific_energy: f64,
    /// Cutting ratio ζ (`cutting_ratio`).
    pub cutting_ratio: f64,
    /// Contact strength σ, Pa (`contact_strength`).
    pub contact_strength: f64,
    /// Total wear-flat length l, m (`wear_flat_length`).
    pub wear_flat_length: f64,
    /// Wear-flat friction coefficient μ (`friction`).
    pub friction: f64,
    /// Bit geometry factor γ (`geometry`, default 1).
    pub geometry: f64,
    /// Not the law's: a downward velocity given to the whole string at
    /// t = 0, m/s (`initial_kick`, default 0: the run starts exactly in
    /// steady drilling and a linearly unstable state grows only from
    /// rounding). A sweep's regime map kicks every case alike.
    pub initial_kick: f64,
}

/// What [`read_bit_laws`] reads from `[bit]`.
pub(crate) struct BitLaws {
    pub torque_law: TorqueLaw,
    pub radius: Option<f64>,
    pub model: BitModel,
}

/// A rotary speed in rad/s: `"… rad/s"`, or rpm as [`TableReader::optional_rpm`]
/// reads it (a plain number is rpm).
fn optional_rotary_speed(t: &mut TableReader, key: &'static str) -> Result<Option<f64>, ConfigError> {
    if let Some(Value::String(text)) = t.raw(key) {
        if let Some(number) = text.trim().strip_suffix("rad/s") {
            return match number.trim().parse::<f64>() {
                Ok(value) if value.is_finite() => Ok(Some(value)),
                _ => Err(ConfigError::Invalid {
                    key: t.key_path(key),
                    reason: format!("{text:?} is not a rotary speed (e.g. \"2 rad/s\" or \"20 rpm\")"),
                }),
            };
        }
        if parse_quantity(text).is_err() {
            return Err(ConfigError::Invalid {
                key: t.key_path(key),
                reason: format!("{text:?} is not a rotary speed (e.g. \"2 rad/s\" or \"20 rpm\")"),
            });
        }
    }
    Ok(t.optional_rpm(key)?.map(|rpm| rpm * std::f64::consts::TAU / 60.0))
}

/// Reads `torque_law` with `torque`, `static_friction`, `dynamic_friction`,
/// `stribeck_velocity`; `radius`; `model` and `[bit.rgd]` from `[bit]`,
/// every problem kept in `problems`.
pub(crate) fn read_bit_laws(t: &mut TableReader, problems: &Problems) -> Option<BitLaws> {
    let before = problems.count();
    let radius = problems.keep(t.optional_quantity("radius", D::LENGTH)).flatten();
    if let Some(r) = radius {
        problems.keep(t.require("radius", r > 0.0, "must be positive"));
    }
    let law = problems.keep(t.optional_choice("torque_law", &["constant", "coulomb_stribeck"])).flatten();
    let torque = problems.keep(t.optional_quantity("torque", D::TORQUE)).flatten();
    let static_friction = problems.keep(t.optional_number("static_friction")).flatten();
    let dynamic_friction = problems.keep(t.optional_number("dynamic_friction")).flatten();
    let stribeck = problems.keep(optional_rotary_speed(t, "stribeck_velocity")).flatten();
    let prefix = t.key_path("");
    let invalid = |key: &str, reason: &str| {
        problems.keep(Err::<(), _>(ConfigError::Invalid { key: format!("{prefix}{key}"), reason: reason.into() }));
    };
    let torque_law = if law == Some("coulomb_stribeck") {
        if torque.is_some() {
            invalid("torque", "is the constant law's torque; coulomb_stribeck takes it from WOB and the friction");
        }
        let missing = |key: &str, hint: &str| {
            problems.keep(Err::<(), _>(ConfigError::Missing { key: format!("{prefix}{key}"), hint: hint.into() }));
        };
        if radius.is_none() {
            missing("radius", "the bit radius r_b of TOB = μ·WOB·r_b, e.g. radius = \"4.25 in\"");
        }
        let (mu_s, mu_d) = (static_friction, dynamic_friction);
        if mu_s.is_none() {
            missing("static_friction", "μ_s, e.g. static_friction = 0.8");
        }
        if mu_d.is_none() {
            missing("dynamic_friction", "μ_d ≤ μ_s, e.g. dynamic_friction = 0.5");
        }
        if stribeck.is_none() {
            missing("stribeck_velocity", "ω_s, a rotary speed, e.g. stribeck_velocity = \"1 rad/s\" or \"10 rpm\"");
        }
        if let Some(mu) = mu_s.filter(|mu| *mu < 0.0) {
            invalid("static_friction", &format!("{mu} must not be negative"));
        }
        if let Some(mu) = mu_d.filter(|mu| *mu < 0.0) {
            invalid("dynamic_friction", &format!("{mu} must not be negative"));
        }
        if let (Some(s), Some(d)) = (mu_s, mu_d) {
            if d > s {
                invalid("dynamic_friction", &format!("μ_d = {d} is above μ_s = {s}: the law must weaken with speed"));
            }
        }
        if let Some(w) = stribeck.filter(|w| *w <= 0.0) {
            invalid("stribeck_velocity", &format!("{w} rad/s must be positive"));
        }
        TorqueLaw::CoulombStribeck {
            static_friction: mu_s.unwrap_or(0.0),
            dynamic_friction: mu_d.unwrap_or(0.0),
            stribeck_velocity: stribeck.unwrap_or(1.0),
        }
    } else {
        for (key, given) in [
            ("static_friction", static_friction.is_some()),
            ("dynamic_friction", dynamic_friction.is_some()),
            ("stribeck_velocity", stribeck.is_some()),
        ] {
            if given {
                invalid(key, "is only used with torque_law = \"coulomb_stribeck\"");
            }
        }
        if let Some(torque) = torque.filter(|v| *v < 0.0) {
            invalid("torque", &format!("{torque} N·m must not be negative (it resists the rotation)"));
        }
        TorqueLaw::Constant { torque: torque.unwrap_or(0.0) }
    };
    let model = match problems.keep(t.optional_choice("model", &["lobes", "rgd"])).flatten() {
        Some("rgd") => {
            if law.is_some() || torque.is_some() {
                invalid(
                    "torque_law",
                    "the RGD law gives the torque on bit (bit.model = \"rgd\"): drop torque_law and torque",
                );
            }
            if radius.is_none() {
                problems.keep(Err::<(), _>(ConfigError::Missing {
                    key: format!("{prefix}radius"),
                    hint: "the bit radius a of the RGD law, e.g. radius = \"4.25 in\"".into(),
                }));
            }
            match problems.keep(t.required_table("rgd", "a [bit.rgd] table with blades, intrinsic_specific_energy, cutting_ratio, contact_strength, wear_flat_length, friction")) {
                Some(mut rgd) => {
                    let read = read_rgd(&mut rgd, problems);
                    problems.keep(rgd.finish());
                    read.map(BitModel::Rgd)
                }
                None => None,
            }
        }
        _ => {
            if problems.keep(t.optional_table("rgd")).flatten().is_some() {
                invalid("rgd", "is only used with bit.model = \"rgd\"");
            }
            Some(BitModel::Lobes)
        }
    };
    (problems.count() == before).then_some(BitLaws { torque_law, radius, model: model? })
}

/// `[bit.rgd]`: every key read, every problem kept.
fn read_rgd(t: &mut TableReader, problems: &Problems) -> Option<RgdParameters> {
    let blades = match t.optional_count("blades", 1) {
        Ok(Some(n)) => Some(n),
        Ok(None) => problems.keep(Err(ConfigError::Missing {
            key: t.key_path("blades"),
            hint: "the number of blades n, e.g. blades = 4".into(),
        })),
        Err(error) => problems.keep(Err(error)),
    };
    let blades = blades.and_then(|n| {
        problems.keep(
            u32::try_from(n)
                .map_err(|_| ConfigError::Invalid { key: t.key_path("blades"), reason: "too large".into() }),
        )
    });
    let energy = problems.keep(t.positive_quantity("intrinsic_specific_energy", D::PRESSURE));
    let ratio = problems.keep(t.number("cutting_ratio", "ζ, vertical over horizontal cutting force, e.g. 0.6"));
    if let Some(z) = ratio {
        problems.keep(t.require("cutting_ratio", z > 0.0, "must be positive"));
    }
    let strength = problems.keep(t.required_non_negative("contact_strength", D::PRESSURE));
    let flat = problems.keep(t.required_non_negative("wear_flat_length", D::LENGTH));
    let friction = problems.keep(t.number("friction", "μ of the wear flats on the rock, e.g. 0.6"));
    if let Some(mu) = friction {
        problems.keep(t.require("friction", mu >= 0.0, "must not be negative"));
    }
    let geometry = problems.keep(t.optional_number("geometry")).map(|g| g.unwrap_or(1.0));
    if let Some(g) = geometry {
        problems.keep(t.require("geometry", g >= 0.0, "must not be negative"));
    }
    let kick = problems.keep(t.optional_quantity("initial_kick", D::VELOCITY)).map(|k| k.unwrap_or(0.0));
    if let Some(k) = kick {
        problems.keep(t.require("initial_kick", k.is_finite(), "must be finite"));
    }
    Some(RgdParameters {
        initial_kick: kick?,
        blades: blades?,
        intrinsic_specific_energy: energy?,
        cutting_ratio: ratio?,
        contact_strength: strength?,
        wear_flat_length: flat?,
        friction: friction?,
        geometry: geometry?,
    })
}

/// `bit.torque_law = "coulomb_stribeck"` and `bit.model = "rgd"` act on the
/// torsional wave: without `[torsion]` they would be read and ignored.
pub(crate) fn check_needs_torsion(model: &crate::Model) -> Result<(), ConfigError> {
    if model.torsion.is_some() {
        return Ok(());
    }
    let found = Problems::default();
    if matches!(model.bit.torque_law, TorqueLaw::CoulombStribeck { .. }) {
        found.keep(Err::<(), _>(ConfigError::Invalid {
            key: "bit.torque_law".into(),
            reason: "\"coulomb_stribeck\" needs a [torsion] table (the bit torque acts on the torsional wave)".into(),
        }));
    }
    if matches!(model.bit.model, BitModel::Rgd(_)) {
        found.keep(Err::<(), _>(ConfigError::Invalid {
            key: "bit.model".into(),
            reason: "\"rgd\" needs a [torsion] table (the law couples the axial and torsional waves)".into(),
        }));
    }
    found.into_result()
}

/// The largest implicit time step as a fraction of the RGD delay at the
/// set speed, `t_n = 60/(n·rpm)`: the step reads the delayed terms from the
/// bit's past, which needs t_n > dt at every step; a quarter leaves room
/// for the bit to turn four times faster than set in a slip phase (beyond,
/// the run stops naming the cause).
pub const RGD_STEP_FRACTION: f64 = 0.25;

/// What the RGD law's time domain needs (issue 19): on the implicit scheme
/// a step below [`RGD_STEP_FRACTION`] of the delay, the bit lumped with
/// the collar bottom (no unilateral contact body, no shock sub: the law is
/// the contact), and a turning bit (`bit.rpm` > 0: its steady state and
/// delay). Every problem is reported.
pub(crate) fn check_rgd_run(model: &crate::Model) -> Result<(), ConfigError> {
    if !matches!(model.bit.model, BitModel::Rgd(_)) {
        return Ok(());
    }
    let found = Problems::default();
    let invalid = |key: &str, reason: &str| {
        found.keep(Err::<(), _>(ConfigError::Invalid { key: key.into(), reason: reason.into() }));
    };
    if let (crate::Scheme::Implicit, Some(dt), BitModel::Rgd(rgd)) =
        (model.simulation.scheme, model.simulation.time_step, model.bit.model)
    {
        // The delayed time must lie in the known past: t_n > dt.
        let delay = 60.0 / (f64::from(rgd.blades) * model.bit.rpm);
        if model.bit.rpm > 0.0 && dt > RGD_STEP_FRACTION * delay {
            invalid(
                "simulation.time_step",
                &format!(
                    "{dt} s is above {RGD_STEP_FRACTION} of the RGD delay t_n = 60/(n·rpm) = {delay:.4} s: the implicit step takes the delayed terms from the bit's past, so it must be much shorter than the time to turn one blade spacing"
                ),
            );
        }
    }
    if model.bit.contact != crate::Contact::Bonded {
        invalid(
            "bit.contact",
            "bit.model = \"rgd\" is itself the bit's contact with the rock: drop bit.contact = \"unilateral\"",
        );
    }
    if model.shock_sub.is_some() {
        invalid(
            "shock_sub",
            "bit.model = \"rgd\" has the bit at the collar bottom: a shock sub is not modelled with it",
        );
    }
    if model.bit.rpm.is_nan() || model.bit.rpm <= 0.0 {
        invalid(
            "bit.rpm",
            "bit.model = \"rgd\" needs a turning bit (rpm > 0): the law's delay is the time to turn 2π/n",
        );
    }
    found.into_result()
}

/// `well.bit_torque` (torque & drag's torque on bit) and `bit.torque` (the
/// constant law's) are one torque: without `bit.torque` the constant law
/// takes `well.bit_torque`; both given and different is an error.
pub(crate) fn share_bit_torque(model: &mut crate::Model, root: &toml::Table) -> Result<(), ConfigError> {
    let given = root.get("bit").and_then(|b| b.get("torque")).is_some();
    let well = model.well.bit_torque;
    match &mut model.bit.torque_law {
        TorqueLaw::Constant { torque } if !given => *torque = well,
        TorqueLaw::Constant { torque } if well != 0.0 && (*torque - well).abs() > 1e-9 * well.abs() => {
            return Err(ConfigError::Invalid {
                key: "bit.torque".into(),
                reason: format!(
                    "{torque} N·m differs from well.bit_torque = {well} N·m: they are the same torque on bit; give one"
                ),
            })
        }
        _ => {}
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load_str;

    const BASE: &str = "[string]\nyoungs_modulus = \"207 GPa\"\ndensity = \"7850 kg/m^3\"\n[[string.sections]]\n\
        length = \"1000 m\"\narea = \"3.6e-3 m^2\"\nouter_diameter = \"5 in\"\n[rig]\nmass = \"1000 kg\"\n\
        stiffness = \"1e7 N/m\"\n[simulation]\nduration = \"1 s\"\n[torsion]\n[bit]\nrpm = 100\namplitude = \"1 mm\"\n\
        wob = \"50 kN\"\n";

    fn load(bit: &str) -> Result<crate::Model, ConfigError> {
        load_str(&format!("{BASE}{bit}"), "test", &[]).map(|c| c.model)
    }

    /// Defaults, each law in SI (20 rpm = 20·2π/60 rad/s; 4.25 in = 0.10795 m).
    #[test]
    fn torque_laws_and_rgd_are_read_in_si() {
        let m = load("").unwrap();
        assert_eq!(
            (m.bit.torque_law, m.bit.radius, m.bit.model),
            (TorqueLaw::Constant { torque: 0.0 }, None, BitModel::Lobes)
        );
        let m = load("torque = \"10 kN*m\"\n").unwrap();
        assert_eq!(m.bit.torque_law, TorqueLaw::Constant { torque: 1e4 });
        let m = load(
            "torque_law = \"coulomb_stribeck\"\nradius = \"4.25 in\"\nstatic_friction = 0.8\ndynamic_friction = 0.5\n\
             stribeck_velocity = \"20 rpm\"\n",
        )
        .unwrap();
        let TorqueLaw::CoulombStribeck { static_friction, dynamic_friction, stribeck_velocity } = m.bit.torque_law
        else {
            panic!("{:?}", m.bit.torque_law)
        };
        assert_eq!((static_friction, dynamic_friction), (0.8, 0.5));
        assert!((stribeck_velocity - 20.0 * std::f64::consts::TAU / 60.0).abs() < 1e-12);
        assert!((m.bit.radius.unwrap() - 0.10795).abs() < 1e-12);
        let m = load("torque_law = \"coulomb_stribeck\"\nradius = \"0.1 m\"\nstatic_friction = 0.8\ndynamic_friction = 0.5\nstribeck_velocity = \"1.5 rad/s\"\n").unwrap();
        assert!(
            matches!(m.bit.torque_law, TorqueLaw::CoulombStribeck { stribeck_velocity, .. } if stribeck_velocity == 1.5)
        );
        let m = load(
            "model = \"rgd\"\nradius = \"0.1 m\"\n[bit.rgd]\nblades = 4\nintrinsic_specific_energy = \"60 MPa\"\n\
             cutting_ratio = 0.6\ncontact_strength = \"60 MPa\"\nwear_flat_length = \"1 mm\"\nfriction = 0.6\n",
        )
        .unwrap();
        assert_eq!(
            m.bit.model,
            BitModel::Rgd(RgdParameters {
                blades: 4,
                intrinsic_specific_energy: 6e7,
                cutting_ratio: 0.6,
                contact_strength: 6e7,
                wear_flat_length: 1e-3,
                friction: 0.6,
                geometry: 1.0,
                initial_kick: 0.0,
            })
        );
    }

    /// Every problem of one `[bit]` is reported at once, each naming its key.
    #[test]
    fn bad_bit_laws_are_all_reported_by_key() {
        let error = load(
            "torque_law = \"coulomb_stribeck\"\nstatic_friction = 0.4\ndynamic_friction = 0.5\n\
             stribeck_velocity = \"-1 rad/s\"\ntorque = \"1 kN*m\"\n",
        )
        .unwrap_err()
        .to_string();
        for key in ["bit.radius", "bit.dynamic_friction", "bit.stribeck_velocity", "bit.torque"] {
            assert!(error.contains(key), "{key} not in {error}");
        }
        for (bit, key) in [
            ("torque_law = \"viscous\"\n", "bit.torque_law"),
            ("static_friction = 0.5\n", "bit.static_friction"),
            ("torque = \"-1 kN*m\"\n", "bit.torque"),
            ("radius = \"0 m\"\n", "bit.radius"),
            ("torque_law = \"coulomb_stribeck\"\nradius = \"0.1 m\"\nstatic_friction = 0.8\ndynamic_friction = 0.5\nstribeck_velocity = \"fast\"\n", "bit.stribeck_velocity"),
            ("model = \"rgd\"\nradius = \"0.1 m\"\n", "bit.rgd"),
            ("model = \"pdc\"\n", "bit.model"),
            ("[bit.rgd]\nblades = 4\n", "bit.rgd"),
        ] {
            let error = load(bit).unwrap_err().to_string();
            assert!(error.contains(key), "{bit:?}: {error}");
        }
        let error = load(
            "model = \"rgd\"\nradius = \"0.1 m\"\n[bit.rgd]\nblades = 0\nintrinsic_specific_energy = \"-1 MPa\"\n\
             contact_strength = \"60 MPa\"\nwear_flat_length = \"1 mm\"\nfriction = -0.1\nbladez = 3\n",
        )
        .unwrap_err()
        .to_string();
        for key in [
            "bit.rgd.blades",
            "bit.rgd.intrinsic_specific_energy",
            "bit.rgd.cutting_ratio",
            "bit.rgd.friction",
            "bit.rgd.bladez",
        ] {
            assert!(error.contains(key), "{key} not in {error}");
        }
        let no_torsion = BASE.replace("[torsion]\n", "");
        let error = load_str(&format!("{no_torsion}torque_law = \"coulomb_stribeck\"\nradius = \"0.1 m\"\nstatic_friction = 0.8\ndynamic_friction = 0.5\nstribeck_velocity = \"1 rad/s\"\n"), "test", &[])
            .unwrap_err()
            .to_string();
        assert!(error.contains("bit.torque_law") && error.contains("[torsion]"), "{error}");
    }
}
