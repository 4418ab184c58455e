//! From TOML text (plus `--set` overrides) to a checked [`Model`].

use crate::overrides::{apply_override, parse_override};
use crate::problem::*;
use crate::reader::TableReader;
use crate::units::Dimension as D;
use crate::well::{SectionDiameters, Well};
use crate::ConfigError;
use toml::Value;

/// A model with the exact config it came from.
#[derive(Debug, Clone)]
pub struct LoadedConfig {
    pub model: Model,
    /// The fully resolved config (after overrides), as TOML text.
    pub resolved: String,
}

/// Reads a config file and applies `--set` overrides (`KEY=VALUE` strings).
pub fn load_file(path: &std::path::Path, overrides: &[String]) -> Result<LoadedConfig, ConfigError> {
    let text = crate::text_file::read_config_text(path)?;
    let base = path.parent().unwrap_or(std::path::Path::new(""));
    load_str_in(&text, &path.display().to_string(), base, overrides)
}

/// Parses config text; `origin` names it in errors. Files it names (a well
/// survey) are relative to the current directory.
pub fn load_str(text: &str, origin: &str, overrides: &[String]) -> Result<LoadedConfig, ConfigError> {
    load_str_in(text, origin, std::path::Path::new(""), overrides)
}

/// Parses config text whose relative file names (a well survey) are relative
/// to `base`.
pub fn load_str_in(
    text: &str,
    origin: &str,
    base: &std::path::Path,
    overrides: &[String],
) -> Result<LoadedConfig, ConfigError> {
    let mut root: toml::Table = crate::text_file::strip_bom(text).parse().map_err(|e: toml::de::Error| {
        ConfigError::Toml { path: origin.to_string(), message: e.to_string().trim().to_string() }
    })?;
    for text in overrides {
        let (key, value) = parse_override(text)?;
        apply_override(&mut root, &key, value)?;
    }
    let model = read_model(&root, base)?;
    if let Some(survey) = &model.well.survey {
        crate::well::embed_survey(&mut root, survey);
    }
    if let Some(schedule) = &model.schedule {
        crate::operations::embed_schedule(&mut root, schedule);
    }
    let resolved =
        toml::to_string(&root).map_err(|e| ConfigError::Toml { path: origin.to_string(), message: e.to_string() })?;
    Ok(LoadedConfig { model, resolved })
}

fn read_model(root: &toml::Table, base: &std::path::Path) -> Result<Model, ConfigError> {
    let mut top = TableReader::new("", root);
    let title = top.optional_string("title")?.unwrap_or("untitled").to_string();
    let mut string = top.required_table("string", "a [string] table with [[string.sections]]")?;
    let (sections, diameters) = read_sections(&mut string)?;
    string.finish()?;

    let mut rig_table = top.required_table("rig", "a [rig] table with mass and stiffness")?;
    let rig = Rig {
        mass: rig_table.required_non_negative("mass", D::MASS)?,
        stiffness: rig_table.required_non_negative("stiffness", D::STIFFNESS)?,
        damping: rig_table.non_negative_quantity("damping", D::DAMPING, 0.0)?,
        top: crate::operations::read_top(&mut rig_table)?,
    };
    rig_table.finish()?;

    let shock_sub = match top.optional_table("shock_sub")? {
        None => None,
        Some(mut t) => {
            let sub = read_shock_sub(&mut t)?;
            t.finish()?;
            sub
        }
    };

    let schedule = match top.optional_table("schedule")? {
        None => None,
        Some(mut t) => {
            let schedule = crate::schedule::read_schedule(&mut t, base)?;
            t.finish()?;
            Some(schedule)
        }
    };

    let mut bit_table = top.required_table("bit", "a [bit] table with rpm, amplitude and wob")?;
    let bit = read_bit(&mut bit_table, schedule.as_ref())?;
    bit_table.finish()?;

    let autodriller = match top.optional_table("autodriller")? {
        None => None,
        Some(mut t) => {
            let autodriller = crate::operations::read_autodriller(&mut t, bit.wob)?;
            t.finish()?;
            Some(autodriller)
        }
    };

    let fluid = match top.optional_table("fluid")? {
        None => Fluid { density: 0.0, pressure_gradients: vec![0.0; sections.len()] },
        Some(mut t) => {
            let density = t.non_negative_quantity("density", D::DENSITY, 0.0)?;
            let pressure_gradients = crate::well::read_pressure_gradients(&mut t, sections.len())?;
            let fluid = Fluid { density, pressure_gradients };
            t.finish()?;
            fluid
        }
    };

    let length: f64 = sections.iter().map(|s| s.length).sum();
    let well = match top.optional_table("well")? {
        None => Well::vertical(),
        Some(mut t) => {
            let well = crate::well::read_well(&mut t, base, length)?;
            t.finish()?;
            well
        }
    };
    crate::well::require_diameters(&diameters, &well, &fluid)?;

    let (rop, rop_feed_rate) = match top.optional_table("rop")? {
        None => (None, None),
        Some(mut t) => {
            let rop = read_rop(&mut t)?;
            let feed_rate = t.optional_quantity("feed_rate", D::VELOCITY)?;
            if let Some(feed) = feed_rate {
                t.require(
                    "feed_rate",
                    feed >= 0.0,
                    "must not be negative (the block is lowered, 0 is a drill-off test)",
                )?;
            }
            t.finish()?;
            (Some(rop), feed_rate)
        }
    };

    let mut sim_table = top.required_table("simulation", "a [simulation] table with at least duration")?;
    let simulation = read_simulation(&mut sim_table)?;
    sim_table.finish()?;
    let torsion = crate::torsion::read_torsion(&mut top)?;
    top.finish()?;

    for (i, section) in sections.iter().enumerate() {
        if fluid.density >= section.density {
            return Err(ConfigError::Invalid {
                key: format!("string.sections.{i}.density"),
                reason: format!(
                    "the section ({:.1} kg/m³) would float in the fluid ({:.1} kg/m³)",
                    section.density, fluid.density
                ),
            });
        }
    }
    if simulation.elements < sections.len() {
        return Err(ConfigError::Invalid {
            key: "simulation.elements".into(),
            reason: format!("needs at least one element per section ({} sections)", sections.len()),
        });
    }
    check_unilateral(&bit, &simulation)?;
    if let Some(law) = &rop {
        check_rop_bound(law, &bit, rop_feed_rate)?;
    }
    let model = Model {
        title,
        sections,
        diameters,
        rig,
        shock_sub,
        bit,
        fluid,
        well,
        simulation,
        rop,
        rop_feed_rate,
        schedule,
        autodriller,
        torsion,
    };
    crate::operations::check_operations(&model)?;
    Ok(model)
}

fn read_sections(string: &mut TableReader) -> Result<(Vec<Section>, Vec<SectionDiameters>), ConfigError> {
    let default_modulus = string.optional_quantity("youngs_modulus", D::PRESSURE)?;
    let default_density = string.optional_quantity("density", D::DENSITY)?;
    let default_damping = string.optional_quantity("damping", D::DAMPING_PER_LENGTH)?;
    for (key, value) in [("youngs_modulus", default_modulus), ("density", default_density)] {
        string.require(key, value.is_none_or(|v| v > 0.0), "must be positive")?;
    }
    string.require("damping", default_damping.is_none_or(|v| v >= 0.0), "must not be negative")?;
    let tables = string.optional_table_array("sections")?.unwrap_or_default();
    if tables.is_empty() {
        return Err(ConfigError::Missing {
            key: "string.sections".into(),
            hint: "at least one [[string.sections]] with length and area".into(),
        });
    }
    let mut sections = Vec::with_capacity(tables.len());
    let mut diameters = Vec::with_capacity(tables.len());
    for (i, mut t) in tables.into_iter().enumerate() {
        let name = t.optional_string("name")?.map(str::to_string).unwrap_or_else(|| format!("section {i}"));
        let length = t.positive_quantity("length", D::LENGTH)?;
        let area = t.positive_quantity("area", D::AREA)?;
        let youngs_modulus = inherited(&mut t, "youngs_modulus", D::PRESSURE, default_modulus)?;
        let density = inherited(&mut t, "density", D::DENSITY, default_density)?;
        let damping = t.optional_quantity("damping", D::DAMPING_PER_LENGTH)?.or(default_damping).unwrap_or(0.0);
        t.require("damping", damping >= 0.0, "must not be negative")?;
        diameters.push(crate::well::read_diameters(&mut t, area)?);
        t.finish()?;
        sections.push(Section { name, length, area, youngs_modulus, density, damping });
    }
    Ok((sections, diameters))
}

/// A per-section value that falls back to the `[string]` default.
fn inherited(t: &mut TableReader, key: &'static str, dimension: D, default: Option<f64>) -> Result<f64, ConfigError> {
    let value = t.optional_quantity(key, dimension)?.or(default).ok_or_else(|| ConfigError::Missing {
        key: t.key_path(key),
        hint: format!("a {dimension} here or as a default in [string]"),
    })?;
    t.require(key, value > 0.0, "must be positive")?;
    Ok(value)
}

fn read_shock_sub(t: &mut TableReader) -> Result<Option<ShockSub>, ConfigError> {
    let rigid = matches!(t.raw("stiffness"), Some(Value::String(s)) if s.trim() == "rigid");
    let damping = t.non_negative_quantity("damping", D::DAMPING, 0.0)?;
    if rigid {
        return Ok(None);
    }
    let stiffness = t.positive_quantity("stiffness", D::STIFFNESS)?;
    Ok(Some(ShockSub { stiffness, damping }))
}

fn read_bit(t: &mut TableReader, schedule: Option<&crate::schedule::Schedule>) -> Result<Bit, ConfigError> {
    let (rpm, amplitude) = crate::operations::bit_set_points(t, schedule)?;
    let largest = schedule
        .and_then(|s| s.track(crate::schedule::ScheduleKey::Amplitude))
        .map_or(amplitude, |track| track.values().iter().copied().fold(amplitude, f64::max));
    let key = match schedule.filter(|s| s.track(crate::schedule::ScheduleKey::Amplitude).is_some()) {
        Some(s) => s.origin(crate::schedule::ScheduleKey::Amplitude),
        None => t.key_path("amplitude"),
    };
    if largest > Bit::MAX_AMPLITUDE {
        return Err(ConfigError::Invalid {
            key,
            reason: format!(
                "{largest:.4e} m is above {} m: a bottom-hole pattern is millimetres to centimetres high",
                Bit::MAX_AMPLITUDE
            ),
        });
    }
    let lobes = t.optional_count("lobes", 1)?.unwrap_or(3);
    let lobes = u32::try_from(lobes)
        .map_err(|_| ConfigError::Invalid { key: "bit.lobes".into(), reason: "too large".into() })?;
    let wob = t.required_non_negative("wob", D::FORCE)?;
    let contact = match t.optional_choice("contact", &["bonded", "unilateral"])? {
        None | Some("bonded") => Contact::Bonded,
        Some(_) => Contact::Unilateral,
    };
    let ramp = t.non_negative_quantity("ramp", D::TIME, 0.0)?;
    let mass = t.non_negative_quantity("mass", D::MASS, Bit::DEFAULT_MASS)?;
    let rock_stiffness = t.non_negative_quantity("rock_stiffness", D::STIFFNESS, Bit::DEFAULT_ROCK_STIFFNESS)?;
    let rock_damping = t.non_negative_quantity("rock_damping", D::DAMPING, 0.0)?;
    let inertia = t.non_negative_quantity("inertia", D::ROTARY_INERTIA, 0.0)?;
    Ok(Bit { rpm, lobes, amplitude, wob, contact, ramp, mass, rock_stiffness, rock_damping, inertia })
}

/// `[rop]`: `law = "bingham"` (coefficient K in SI, `wob_exponent` a,
/// `rpm_exponent` b, `threshold_wob`, `bit_diameter`) or `law = "detournay"`
/// (`intrinsic_specific_energy`, `cutting_ratio`, `friction_wob`,
/// `bit_diameter`).
fn read_rop(t: &mut TableReader) -> Result<RopModel, ConfigError> {
    let law = t
        .optional_choice("law", &["bingham", "detournay"])?
        .ok_or_else(|| ConfigError::Missing { key: "rop.law".into(), hint: "\"bingham\" or \"detournay\"".into() })?;
    let bit_diameter = t.positive_quantity("bit_diameter", D::LENGTH)?;
    if law == "bingham" {
        // Every key read before any is found missing, so the error names the missing one.
        let coefficient = t.optional_number("coefficient")?;
        let wob_exponent = t.optional_number("wob_exponent")?;
        let rpm_exponent = t.optional_number("rpm_exponent")?;
        let threshold_wob = t.non_negative_quantity("threshold_wob", D::FORCE, 0.0)?;
        let required = |key: &str, value: Option<f64>, hint: &str| {
            value.ok_or_else(|| ConfigError::Missing { key: format!("rop.{key}"), hint: hint.into() })
        };
        let coefficient = required(
            "coefficient",
            coefficient,
            "K of ROP = K·((W − W_t)/d_b)^a·RPM^b in SI (m/s per (N/m)^a per rpm^b)",
        )?;
        t.require("coefficient", coefficient >= 0.0, "must not be negative")?;
        let wob_exponent =
            required("wob_exponent", wob_exponent, "the WOB exponent a of the Bingham law, e.g. wob_exponent = 1")?;
        let rpm_exponent =
            required("rpm_exponent", rpm_exponent, "the RPM exponent b of the Bingham law, e.g. rpm_exponent = 0.5")?;
        Ok(RopModel::Bingham { coefficient, wob_exponent, rpm_exponent, threshold_wob, bit_diameter })
    } else {
        let intrinsic_specific_energy = t.optional_quantity("intrinsic_specific_energy", D::PRESSURE)?;
        let cutting_ratio = t.optional_number("cutting_ratio")?;
        let friction_wob = t.non_negative_quantity("friction_wob", D::FORCE, 0.0)?;
        let intrinsic_specific_energy = intrinsic_specific_energy.ok_or_else(|| ConfigError::Missing {
            key: "rop.intrinsic_specific_energy".into(),
            hint: "ε of the rock, a pressure, e.g. intrinsic_specific_energy = \"100 MPa\"".into(),
        })?;
        t.require("intrinsic_specific_energy", intrinsic_specific_energy > 0.0, "must be positive")?;
        let cutting_ratio = cutting_ratio.ok_or_else(|| ConfigError::Missing {
            key: "rop.cutting_ratio".into(),
            hint: "ζ, vertical over horizontal cutting force, e.g. cutting_ratio = 0.6".into(),
        })?;
        t.require("cutting_ratio", cutting_ratio > 0.0, "must be positive")?;
        Ok(RopModel::Detournay { intrinsic_specific_energy, cutting_ratio, friction_wob, bit_diameter })
    }
}

/// Fastest drilling accepted, m/s (3600 m/h; record rates are ~ 0.1 m/s):
/// a law whose ROP at WOB0 is above it (or not finite) has a coefficient
/// or exponent off by orders of magnitude.
pub const MAX_ROP: f64 = 1.0;

fn check_rop_bound(law: &RopModel, bit: &Bit, feed_rate: Option<f64>) -> Result<(), ConfigError> {
    let rop = law.rate(bit.wob, bit.rpm);
    if !(rop.is_finite() && rop <= MAX_ROP) {
        let key = match law {
            RopModel::Bingham { .. } => "rop.coefficient",
            RopModel::Detournay { .. } => "rop.intrinsic_specific_energy",
        };
        return Err(ConfigError::Invalid {
            key: key.into(),
            reason: format!(
                "the law gives ROP = {rop:.4e} m/s at WOB0 = {:.4e} N and {} RPM, above {MAX_ROP} m/s (3600 m/h): check the coefficient and exponents (SI units)",
                bit.wob, bit.rpm
            ),
        });
    }
    if let Some(feed) = feed_rate.filter(|&f| f > MAX_ROP) {
        return Err(ConfigError::Invalid {
            key: "rop.feed_rate".into(),
            reason: format!("{feed:.4e} m/s is above {MAX_ROP} m/s (3600 m/h)"),
        });
    }
    Ok(())
}

/// What the unilateral contact needs of the scheme: under the explicit
/// scheme a contact spring whose own stable step `2√(m_b/k_r)` is at least
/// [`Bit::MIN_CONTACT_STEP`] (the implicit scheme is stable at any k_r).
fn check_unilateral(bit: &Bit, simulation: &Simulation) -> Result<(), ConfigError> {
    if bit.contact != Contact::Unilateral || simulation.scheme == Scheme::Implicit {
        return Ok(());
    }
    let step = bit.contact_stable_step();
    if step < Bit::MIN_CONTACT_STEP {
        return Err(ConfigError::Invalid {
            key: "bit.rock_stiffness".into(),
            reason: format!(
                "k_r = {:.4e} N/m on the bit mass m_b = {:.4e} kg has a stable explicit step 2√(m_b/k_r) = {step:.4e} s, below {:.0e} s; soften the rock, raise bit.mass, or use the implicit scheme",
                bit.rock_stiffness, bit.mass, Bit::MIN_CONTACT_STEP
            ),
        });
    }
    Ok(())
}

fn read_simulation(t: &mut TableReader) -> Result<Simulation, ConfigError> {
    let duration = t.positive_quantity("duration", D::TIME)?;
    let scheme = match t.optional_choice("scheme", &["explicit", "implicit"])? {
        None | Some("explicit") => Scheme::Explicit,
        Some(_) => Scheme::Implicit,
    };
    let (time_step, rho_infinity) = read_implicit_settings(t, scheme)?;
    let linear_solver = match t.optional_choice("linear_solver", &["partitioned", "faer"])? {
        None | Some("partitioned") => LinearSolver::Partitioned,
        Some(_) => LinearSolver::Faer,
    };
    let elements = t.optional_count("elements", 1)?.unwrap_or(1000);
    let elements = usize::try_from(elements)
        .map_err(|_| ConfigError::Invalid { key: "simulation.elements".into(), reason: "too large".into() })?;
    let courant = t.optional_number("courant")?.unwrap_or(1.0);
    t.require(
        "courant",
        courant > 0.0 && courant <= 1.0,
        &format!("must be in (0, 1] for the explicit scheme (found {courant}); above 1 the central-difference scheme is unstable"),
    )?;
    let output_interval = t.optional_quantity("output_interval", D::TIME)?.unwrap_or(1e-3);
    t.require("output_interval", output_interval > 0.0, "must be positive")?;
    let steady_periods = t.optional_count("steady_periods", 2)?.unwrap_or(5);
    let steady_periods = usize::try_from(steady_periods)
        .map_err(|_| ConfigError::Invalid { key: "simulation.steady_periods".into(), reason: "too large".into() })?;
    let steady_tolerance = t.optional_number("steady_tolerance")?.unwrap_or(1e-3);
    t.require("steady_tolerance", steady_tolerance > 0.0, "must be positive")?;
    let checkpoints = read_checkpoints(t)?;
    Ok(Simulation {
        duration,
        scheme,
        elements,
        courant,
        time_step,
        rho_infinity,
        linear_solver,
        output_interval,
        steady_periods,
        steady_tolerance,
        checkpoints,
    })
}

/// `simulation.checkpoint_interval`: a positive simulated time, or `"off"`.
fn read_checkpoints(t: &mut TableReader) -> Result<Checkpoints, ConfigError> {
    if matches!(t.raw("checkpoint_interval"), Some(Value::String(s)) if s.trim() == "off") {
        return Ok(Checkpoints::Off);
    }
    match t.optional_quantity("checkpoint_interval", D::TIME)? {
        None => Ok(Checkpoints::Auto),
        Some(interval) => {
            t.require(
                "checkpoint_interval",
                interval > 0.0 && interval.is_finite(),
                "must be a positive time (or \"off\")",
            )?;
            Ok(Checkpoints::Every(interval))
        }
    }
}

/// `simulation.time_step` (s; required by the implicit scheme) and
/// `simulation.rho_infinity` (in [0, 1], default 0.9).
fn read_implicit_settings(t: &mut TableReader, scheme: Scheme) -> Result<(Option<f64>, f64), ConfigError> {
    let time_step = t.optional_quantity("time_step", D::TIME)?;
    if let Some(dt) = time_step {
        t.require("time_step", dt > 0.0, &format!("must be positive (found {dt} s)"))?;
    } else if scheme == Scheme::Implicit {
        return Err(ConfigError::Missing {
            key: "simulation.time_step".into(),
            hint: "a time step for the implicit scheme, e.g. time_step = \"1 ms\" (any size is stable; ≥ 100 steps per excitation period for 1e-3 accuracy)".into(),
        });
    }
    let rho_infinity = t.optional_number("rho_infinity")?.unwrap_or(Simulation::DEFAULT_RHO_INFINITY);
    t.require(
        "rho_infinity",
        (0.0..=1.0).contains(&rho_infinity),
        &format!("must be in [0, 1] (found {rho_infinity}): 1 is the trapezoidal rule, 0 damps the highest modes in one step"),
    )?;
    Ok((time_step, rho_infinity))
}

#[cfg(test)]
mod scheme_tests {
    use crate::{load_str, ConfigError, Scheme, Simulation};

    fn load(simulation: &str) -> Result<Simulation, ConfigError> {
        let text = format!(
            "[string]\nyoungs_modulus = \"200 GPa\"\ndensity = \"7800 kg/m^3\"\n[[string.sections]]\nlength = \"1000 m\"\narea = \"40 cm^2\"\n\
             [rig]\nmass = \"5000 kg\"\nstiffness = \"1e7 N/m\"\n[bit]\nrpm = 100\namplitude = \"1 in\"\nwob = \"100 kN\"\n\
             [simulation]\nduration = \"1 s\"\n{simulation}"
        );
        load_str(&text, "test.toml", &[]).map(|loaded| loaded.model.simulation)
    }

    #[test]
    fn explicit_by_default_implicit_with_a_time_step() {
        let explicit = load("").unwrap();
        assert_eq!((explicit.scheme, explicit.time_step), (Scheme::Explicit, None));
        assert_eq!(explicit.rho_infinity, Simulation::DEFAULT_RHO_INFINITY);
        let implicit = load("scheme = \"implicit\"\ntime_step = \"2 ms\"\n").unwrap();
        assert_eq!((implicit.scheme, implicit.time_step, implicit.rho_infinity), (Scheme::Implicit, Some(2e-3), 0.9));
        let trapezoidal = load("scheme = \"implicit\"\ntime_step = \"1 ms\"\nrho_infinity = 1\n").unwrap();
        assert_eq!(trapezoidal.rho_infinity, 1.0);
        // Kept, not refused, under the explicit scheme (a warning says it is ignored).
        assert_eq!(load("time_step = \"1 ms\"\n").unwrap().time_step, Some(1e-3));
    }

    #[test]
    fn bad_implicit_settings_name_the_key() {
        let message = |text: &str| load(text).unwrap_err().to_string();
        assert!(message("scheme = \"implicit\"\n").contains("missing key `simulation.time_step`"));
        for bad in ["0 s", "-1 ms"] {
            let text = message(&format!("scheme = \"implicit\"\ntime_step = \"{bad}\"\n"));
            assert!(text.contains("`simulation.time_step`") && text.contains("positive"), "{text}");
        }
        for bad in ["1.5", "-0.1"] {
            let text = message(&format!("scheme = \"implicit\"\ntime_step = \"1 ms\"\nrho_infinity = {bad}\n"));
            assert!(text.contains("`simulation.rho_infinity`") && text.contains("[0, 1]"), "{text}");
        }
    }
}
