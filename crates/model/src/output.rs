//! The `[output]` table: extra probes along the string (`[[output.probes]]`),
//! snapshots of the whole string (`profile_interval`) and the storage
//! precision of the series. Probe places are resolved to measured depths
//! here, against the sections, so a probe outside the string is a config
//! error naming its key.

use crate::problem::Section;
use crate::reader::TableReader;
use crate::units::Dimension as D;
use crate::ConfigError;

/// Where a probe sits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ProbePoint {
    /// On the string at this measured depth below the top of the pipe, m
    /// (0 … string length).
    Depth(f64),
    /// The bit itself: the rock surface while bonded, the bit body under
    /// unilateral contact (`at = "bit"`).
    Bit,
}

/// One `[[output.probes]]` entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Probe {
    /// The group under `/probes/`.
    pub name: String,
    pub point: ProbePoint,
}

/// How the series' floats are stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Precision {
    /// 64-bit floats (the default).
    #[default]
    Double,
    /// 32-bit floats (`output.precision = "single"`): half the file, about
    /// seven significant digits.
    Single,
}

/// `[output]`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Output {
    /// The user's probes, besides the three of every run (top, collar
    /// bottom, bit).
    pub probes: Vec<Probe>,
    /// Time between snapshots of the whole string under `/profiles`, s
    /// (`None`: no profiles).
    pub profile_interval: Option<f64>,
    pub precision: Precision,
    /// `output.energy = true`: the scheme's energy budget under `/energy`
    /// (every step's dashpot losses are summed, so it costs a pass over the
    /// nodes a step: off by default).
    pub energy: bool,
}

/// The probes every run stores, in this order.
pub const DEFAULT_PROBES: [&str; 3] = ["top", "collar_bottom", "bit"];

/// Reads `[output]` (absent: the defaults).
pub fn read_output(t: Option<TableReader>, sections: &[Section]) -> Result<Output, ConfigError> {
    let Some(mut t) = t else {
        return Ok(Output::default());
    };
    let mut probes: Vec<Probe> = Vec::new();
    for mut p in t.optional_table_array("probes")?.unwrap_or_default() {
        let name = p.optional_string("name")?.map(str::trim).unwrap_or("");
        let valid = !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c));
        p.require(
            "name",
            valid,
            "every probe needs a name of letters, digits, '_', '-' or '.' (it names /probes/<name>)",
        )?;
        p.require(
            "name",
            !DEFAULT_PROBES.contains(&name) && !probes.iter().any(|q| q.name == name),
            &format!("{name:?} is already a probe (top, collar_bottom and bit are always stored)"),
        )?;
        let depth = p.optional_quantity("depth", D::LENGTH)?;
        let at = p.optional_string("at")?;
        // A misspelt key is the better message than the missing one it was meant to be.
        let key = |k: &str| p.key_path(k);
        let (depth_key, at_key) = (key("depth"), key("at"));
        p.finish()?;
        let point = match (depth, at) {
            (Some(_), Some(_)) => {
                return Err(ConfigError::Invalid {
                    key: at_key,
                    reason: "give either depth or at, not both".into(),
                })
            }
            (None, None) => {
                return Err(ConfigError::Missing {
                    key: depth_key,
                    hint: "a measured depth (depth = \"1200 m\") or a place (at = \"top\" | \"collar_bottom\" | \"bit\" | \"<section name> top|bottom\")".into(),
                })
            }
            (Some(depth), None) => ProbePoint::Depth(depth),
            (None, Some(at)) => resolve_at(at, sections).ok_or_else(|| ConfigError::Invalid {
                key: at_key,
                reason: format!(
                    "{at:?} is not a place on the string: use \"top\", \"collar_bottom\", \"bit\" or \"<section name> top|bottom\" with a section of {}",
                    sections.iter().map(|s| format!("{:?}", s.name)).collect::<Vec<_>>().join(", ")
                ),
            })?,
        };
        if let ProbePoint::Depth(depth) = point {
            let length: f64 = sections.iter().map(|s| s.length).sum();
            if !(0.0..=length).contains(&depth) {
                return Err(ConfigError::Invalid {
                    key: depth_key,
                    reason: format!("{depth} m is outside the string (0 … {length} m measured depth)"),
                });
            }
        }
        probes.push(Probe { name: name.to_string(), point });
    }
    let profile_interval = t.optional_quantity("profile_interval", D::TIME)?;
    if let Some(interval) = profile_interval {
        t.require("profile_interval", interval > 0.0 && interval.is_finite(), "must be a positive time")?;
    }
    let precision = match t.optional_choice("precision", &["double", "single"])? {
        None | Some("double") => Precision::Double,
        Some(_) => Precision::Single,
    };
    let energy = match t.raw("energy") {
        None => false,
        Some(toml::Value::Boolean(on)) => *on,
        Some(other) => {
            return Err(ConfigError::Invalid {
                key: t.key_path("energy"),
                reason: format!("expected true or false, found {other}"),
            })
        }
    };
    t.finish()?;
    Ok(Output { probes, profile_interval, precision, energy })
}

/// `output.energy` needs a run the discrete account covers: the rig on
/// the drawworks and no autodriller (a schedule's rpm, amplitude, block and
/// pressure gradient are followed, on either scheme, bonded or unilateral).
/// An implicit run's unilateral bit below a shock sub that the step
/// sub-cycles outside the system is refused where the step is known (the
/// CLI's prepare). Under `bit.model = "rgd"` the law couples the axial and
/// torsional fields at the bit and its work is not in the account, so the
/// budget would not close: refused rather than written wrong.
pub fn check_energy(model: &crate::Model) -> Result<(), ConfigError> {
    if !model.output.energy {
        return Ok(());
    }
    let blocker = if model.rig.top != crate::TopBoundary::Drawworks {
        Some("a prescribed top (rig.top)")
    } else if model.autodriller.is_some() {
        Some("an autodriller")
    } else if matches!(model.bit.model, crate::BitModel::Rgd(_)) {
        Some(
            "bit.model = \"rgd\", whose bit–rock work on the axial and torsional fields the account does not yet carry",
        )
    } else {
        None
    };
    match blocker {
        None => Ok(()),
        Some(what) => Err(ConfigError::Invalid {
            key: "output.energy".into(),
            reason: format!(
                "the energy budget is the scheme's own account, for runs on the drawworks without an autodriller (a schedule may set rpm, amplitude, the block and the pressure gradient); this run has {what}"
            ),
        }),
    }
}

/// `top`, `collar_bottom`, `bit` or `<section name> top|bottom` as a point.
fn resolve_at(at: &str, sections: &[Section]) -> Option<ProbePoint> {
    let length: f64 = sections.iter().map(|s| s.length).sum();
    match at.trim() {
        "top" => return Some(ProbePoint::Depth(0.0)),
        "collar_bottom" => return Some(ProbePoint::Depth(length)),
        "bit" => return Some(ProbePoint::Bit),
        _ => {}
    }
    let (name, end) = at.trim().rsplit_once(' ')?;
    let mut top = 0.0;
    for section in sections {
        if section.name == name.trim() {
            return match end {
                "top" => Some(ProbePoint::Depth(top)),
                "bottom" => Some(ProbePoint::Depth(top + section.length)),
                _ => None,
            };
        }
        top += section.length;
    }
    None
}

#[cfg(test)]
mod tests {
    use crate::{load_str, ConfigError, Output, Precision, ProbePoint};

    fn load(output: &str) -> Result<Output, ConfigError> {
        let text = format!(
            "[string]\nyoungs_modulus = \"200 GPa\"\ndensity = \"7800 kg/m^3\"\n\
             [[string.sections]]\nname = \"drill pipe\"\nlength = \"1000 m\"\narea = \"40 cm^2\"\n\
             [[string.sections]]\nname = \"collars\"\nlength = \"100 m\"\narea = \"100 cm^2\"\n\
             [rig]\nmass = \"5000 kg\"\nstiffness = \"1e7 N/m\"\n[bit]\nrpm = 100\namplitude = \"1 in\"\nwob = \"100 kN\"\n\
             [simulation]\nduration = \"1 s\"\n{output}"
        );
        load_str(&text, "test.toml", &[]).map(|loaded| loaded.model.output)
    }

    #[test]
    fn probes_by_depth_and_place() {
        let output = load(
            "[output]\nprofile_interval = \"10 ms\"\nprecision = \"single\"\n\
             [[output.probes]]\nname = \"mid\"\ndepth = \"1640.42 ft\"\n\
             [[output.probes]]\nname = \"crossover\"\nat = \"collars top\"\n\
             [[output.probes]]\nname = \"end\"\nat = \"collars bottom\"\n\
             [[output.probes]]\nname = \"b\"\nat = \"bit\"\n",
        )
        .unwrap();
        let points: Vec<_> = output.probes.iter().map(|p| p.point).collect();
        let ProbePoint::Depth(mid) = points[0] else { panic!("{points:?}") };
        // 1640.42 ft = 500.000 m to the 0.3048 m/ft definition.
        assert!((mid - 500.0).abs() < 1e-3, "{mid}");
        assert_eq!(points[1..], [ProbePoint::Depth(1000.0), ProbePoint::Depth(1100.0), ProbePoint::Bit]);
        assert_eq!((output.profile_interval, output.precision), (Some(0.01), Precision::Single));
        assert!(!output.energy && load("[output]\nenergy = true\n").unwrap().energy);
        assert_eq!(load("").unwrap(), Output::default());
    }

    #[test]
    fn bad_probes_name_the_key() {
        let message = |probe: &str| load(&format!("[[output.probes]]\n{probe}")).unwrap_err().to_string();
        for (probe, expected) in [
            ("name = \"deep\"\ndepth = \"1101 m\"\n", "`output.probes.0.depth`: 1101 m is outside the string"),
            ("name = \"up\"\ndepth = \"-1 m\"\n", "outside the string"),
            ("name = \"x\"\nat = \"casing top\"\n", "`output.probes.0.at`: \"casing top\" is not a place"),
            ("name = \"x\"\n", "missing key `output.probes.0.depth`"),
            ("depth = \"1 m\"\n", "`output.probes.0.name`"),
            ("name = \"top\"\ndepth = \"1 m\"\n", "already a probe"),
            ("name = \"a/b\"\ndepth = \"1 m\"\n", "`output.probes.0.name`"),
            ("name = \"x\"\ndepth = \"1 m\"\nat = \"top\"\n", "either depth or at"),
            ("name = \"x\"\ndepth = \"1 s\"\n", "output.probes.0.depth"),
            ("name = \"x\"\ndepht = \"1 m\"\n", "unknown key `output.probes.0.depht`"),
        ] {
            let text = message(probe);
            assert!(text.contains(expected), "{probe}: {text}");
        }
        let text = load("[output]\nprofile_interval = \"0 s\"\n").unwrap_err().to_string();
        assert!(text.contains("`output.profile_interval`"), "{text}");
        let text = load("[output]\nenergy = \"yes\"\n").unwrap_err().to_string();
        assert!(text.contains("`output.energy`"), "{text}");
        let text = load("[output]\nprecision = \"half\"\n").unwrap_err().to_string();
        assert!(text.contains("`output.precision`"), "{text}");
    }
}
