//! The one table of display units, shared by the CLI's text and JSON and by
//! the figures: values are SI inside and in files (with a `units`
//! attribute); at the report boundary they are shown in SI units of a
//! readable size (kN, mm) or in the field units drilling engineers use (ft,
//! in, klbf, lbf/in, psi, ppg, lbm, ft/h, klbf·ft, ft/s² and g).
//!
//! Lengths need a hint: a vibration amplitude reads in mm or in, a depth or a
//! section length in m or ft. Units not in the table are shown as stored,
//! unconverted. [`UnitSystem::from_env_or`] reads `--units` with the
//! `BITBOUNCE_UNITS` default.

use std::str::FromStr;

/// Which units a figure is drawn in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum UnitSystem {
    /// SI, with prefixes chosen for readable numbers (kN, mm, kN/m, GPa).
    #[default]
    Si,
    /// Oilfield units: ft, in, klbf, klbf·ft, lbf/in, psi, ppg, lbm, ft/h, ft/s².
    Field,
}

impl FromStr for UnitSystem {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        match text.trim().to_ascii_lowercase().as_str() {
            "si" => Ok(UnitSystem::Si),
            "field" | "oilfield" => Ok(UnitSystem::Field),
            other => Err(format!("unknown unit system {other:?}; expected si or field")),
        }
    }
}

/// What a length is, to choose between mm/in and m/ft.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LengthScale {
    /// Displacements and amplitudes: mm or in.
    Vibration,
    /// Depths, section lengths, positions along the string: m or ft.
    Geometry,
    /// Rates of penetration: m/s shown as m/h or ft/h (otherwise as Geometry).
    Penetration,
}

/// How a stored SI quantity is shown: `shown = stored / size`, labelled `label`.
#[derive(Debug, Clone, PartialEq)]
pub struct DisplayUnit {
    /// The unit as printed on an axis, e.g. `kN` or `ft/s²` (empty: dimensionless).
    pub label: String,
    /// The size of one shown unit in the stored (SI) unit.
    pub size: f64,
}

impl DisplayUnit {
    /// The stored value `si` in this unit.
    pub fn show(&self, si: f64) -> f64 {
        si / self.size
    }

    /// `name (unit)`, or `name` alone for a dimensionless quantity.
    pub fn axis_label(&self, name: &str) -> String {
        if self.label.is_empty() {
            name.to_owned()
        } else {
            format!("{name} ({})", self.label)
        }
    }
}

use crate::units::{FOOT, INCH, POUND_FORCE as LBF, POUND_MASS as LBM, STANDARD_GRAVITY, US_GALLON};
const PSI: f64 = LBF / (INCH * INCH);
const PPG: f64 = LBM / US_GALLON;

/// The unit `stored` (as written in a file's `units` attribute) is shown in, for
/// `system`; `scale` decides lengths.
pub fn display_unit(stored: &str, scale: LengthScale, system: UnitSystem) -> DisplayUnit {
    let field = system == UnitSystem::Field;
    let unit = |label: &str, size: f64| DisplayUnit { label: label.to_owned(), size };
    match normalise(stored).as_str() {
        "" | "1" => unit("", 1.0),
        "m" => match (scale, field) {
            (LengthScale::Vibration, false) => unit("mm", 1e-3),
            (LengthScale::Vibration, true) => unit("in", INCH),
            (LengthScale::Geometry | LengthScale::Penetration, false) => unit("m", 1.0),
            (LengthScale::Geometry | LengthScale::Penetration, true) => unit("ft", FOOT),
        },
        "m/s" if scale == LengthScale::Penetration && field => unit("ft/h", FOOT / 3600.0),
        "m/s" if scale == LengthScale::Penetration => unit("m/h", 1.0 / 3600.0),
        "m/s" if field => unit("ft/s", FOOT),
        "m/s^2" if field => unit("ft/s²", FOOT),
        "N" if field => unit("klbf", 1e3 * LBF),
        "N" => unit("kN", 1e3),
        "N*m" if field => unit("klbf·ft", 1e3 * LBF * FOOT),
        "N*m" => unit("kN·m", 1e3),
        "N/m" if field => unit("lbf/in", LBF / INCH),
        "N/m" => unit("kN/m", 1e3),
        "N*s/m" if field => unit("lbf·s/in", LBF / INCH),
        "N*s/m" => unit("kN·s/m", 1e3),
        "N*s/m^2" if field => unit("lbf·s/in²", LBF / (INCH * INCH)),
        "Pa" if field => unit("psi", PSI),
        "Pa" => unit("GPa", 1e9),
        "kg/m^3" if field => unit("ppg", PPG),
        "kg" if field => unit("lbm", LBM),
        "kg/m" if field => unit("lb/ft", LBM / FOOT),
        "m^2" if field => unit("in²", INCH * INCH),
        "m^2" => unit("cm²", 1e-4),
        _ => unit(&pretty(stored), 1.0),
    }
}

/// A units string in the ASCII spelling the files use: `·`→`*`, `²`→`^2`, no spaces.
fn normalise(stored: &str) -> String {
    stored.trim().replace(' ', "").replace('·', "*").replace('²', "^2").replace('³', "^3")
}

/// A stored units string for an axis: `m/s^2` → `m/s²`, `N*s/m` → `N·s/m`.
pub fn pretty(stored: &str) -> String {
    stored.trim().replace("^2", "²").replace("^3", "³").replace("^4", "⁴").replace('*', "·")
}

/// The environment variable that gives `--units` its default.
pub const UNITS_ENV: &str = "BITBOUNCE_UNITS";

impl UnitSystem {
    /// The `--units` value if given, else `BITBOUNCE_UNITS` if set, else SI;
    /// a bad value names where it came from.
    pub fn from_env_or(flag: Option<&str>) -> Result<UnitSystem, String> {
        if let Some(text) = flag {
            return text.parse().map_err(|e| format!("--units: {e}"));
        }
        match std::env::var(UNITS_ENV) {
            Ok(text) if !text.trim().is_empty() => text.parse().map_err(|e| format!("{UNITS_ENV}={text:?}: {e}")),
            _ => Ok(UnitSystem::Si),
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            UnitSystem::Si => "si",
            UnitSystem::Field => "field",
        }
    }
}

impl DisplayUnit {
    /// A JSON key for `name` in this unit: `wob` → `wob_klbf`, `damping` →
    /// `damping_lbf_s_in2`; a dimensionless value keeps its name.
    pub fn key(&self, name: &str) -> String {
        let suffix: String = self
            .label
            .replace("·", "_")
            .replace('/', "_")
            .replace('²', "2")
            .replace('³', "3")
            .replace('^', "")
            .replace('*', "_")
            .to_ascii_lowercase();
        if suffix.is_empty() {
            name.to_owned()
        } else {
            format!("{name}_{suffix}")
        }
    }

    /// `value unit` with `digits` decimals, e.g. `133.4 kN`.
    pub fn format(&self, si: f64, digits: usize) -> String {
        if self.label.is_empty() {
            format!("{:.digits$}", self.show(si))
        } else {
            format!("{:.digits$} {}", self.show(si), self.label)
        }
    }
}

/// The unit a JSON value of stored unit `stored` is written in: the SI base
/// unit itself (size 1, so SI keys read `wob_n`, `length_m`), or the field
/// unit of [`display_unit`] (`wob_klbf`, `length_ft`).
pub fn json_unit(stored: &str, scale: LengthScale, system: UnitSystem) -> DisplayUnit {
    match system {
        UnitSystem::Field => display_unit(stored, scale, system),
        UnitSystem::Si => {
            let label = match normalise(stored).as_str() {
                "" | "1" => String::new(),
                other => other.to_owned(),
            };
            DisplayUnit { label, size: 1.0 }
        }
    }
}

/// An acceleration (m/s²) shown in `system` with its multiple of standard
/// gravity, e.g. `3490.1 m/s² (355.9 g)`.
pub fn format_acceleration(si: f64, system: UnitSystem, digits: usize) -> String {
    let unit = display_unit("m/s^2", LengthScale::Geometry, system);
    format!("{} ({:.1} g)", unit.format(si, digits), si / STANDARD_GRAVITY)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shown(stored: &str, scale: LengthScale, system: UnitSystem, si: f64) -> (String, f64) {
        let unit = display_unit(stored, scale, system);
        (unit.label.clone(), unit.show(si))
    }

    #[test]
    fn field_units_match_hand_conversions() {
        use LengthScale::*;
        use UnitSystem::*;
        let close = |(label, v): (String, f64), want: &str, expected: f64| {
            assert_eq!(label, want);
            assert!((v - expected).abs() <= 1e-9 * expected.abs(), "{want}: {v} vs {expected}");
        };
        close(shown("m", Vibration, Field, 0.0254), "in", 1.0);
        close(shown("m", Geometry, Field, 3048.0), "ft", 10_000.0);
        close(shown("N", Geometry, Field, 150e3), "klbf", 150e3 / 4_448.221_615_260_5);
        close(shown("N/m", Geometry, Field, 40_000.0 * 175.126_835_246_476_4), "lbf/in", 40_000.0);
        close(shown("m/s^2", Geometry, Field, 9.80665), "ft/s²", 9.80665 / 0.3048);
        close(shown("Pa", Geometry, Field, 3e7 * 6_894.757_293_168_361), "psi", 3e7);
        close(shown("kg/m^3", Geometry, Field, 1_797.396_409_8), "ppg", 15.0);
        close(shown("N", Geometry, Si, 150e3), "kN", 150.0);
        close(shown("N*m", Geometry, Si, 19e3), "kN·m", 19.0);
        close(shown("N·m", Geometry, Field, 1_355.817_948_331_400_4), "klbf·ft", 1.0);
        close(shown("kg/m", Geometry, Field, 19.5 * 0.453_592_37 / 0.3048), "lb/ft", 19.5);
        close(shown("m", Vibration, Si, 0.0254), "mm", 25.4);
        close(shown("m", Geometry, Si, 254.0), "m", 254.0);
        close(shown("m/s", Penetration, Si, 0.01), "m/h", 36.0);
        close(shown("m/s", Penetration, Field, 0.3048 / 3600.0), "ft/h", 1.0);
        close(shown("m/s", Geometry, Field, 0.3048), "ft/s", 1.0);
    }

    #[test]
    fn json_keys_carry_the_unit() {
        use LengthScale::*;
        use UnitSystem::*;
        assert_eq!(json_unit("N", Geometry, Si).key("wob"), "wob_n");
        assert_eq!(json_unit("N*s/m^2", Geometry, Si).key("damping"), "damping_n_s_m2");
        assert_eq!(json_unit("kg/m^3", Geometry, Si).key("density"), "density_kg_m3");
        assert_eq!(json_unit("1", Geometry, Si).key("buoyancy_factor"), "buoyancy_factor");
        assert_eq!(json_unit("N", Geometry, Field).key("wob"), "wob_klbf");
        assert_eq!(json_unit("m", Geometry, Field).key("length"), "length_ft");
        assert_eq!(json_unit("N*m", Geometry, Field).key("torque"), "torque_klbf_ft");
        assert_eq!(json_unit("m^2", Geometry, Field).key("area"), "area_in2");
        assert_eq!(json_unit("N", Geometry, Si).show(150e3), 150e3);
        // 1 g = 9.80665 m/s² exactly; 32.174 ft/s².
        assert_eq!(format_acceleration(9.80665 * 2.0, Field, 2), "64.35 ft/s² (2.0 g)");
    }

    #[test]
    fn the_env_default_and_bad_values_name_their_source() {
        assert_eq!(UnitSystem::from_env_or(Some("field")), Ok(UnitSystem::Field));
        let bad = UnitSystem::from_env_or(Some("imperial")).unwrap_err();
        assert!(bad.starts_with("--units: ") && bad.contains("si or field"), "{bad}");
    }

    #[test]
    fn unknown_and_dimensionless_units_pass_through() {
        assert_eq!(display_unit("rpm", LengthScale::Geometry, UnitSystem::Field).label, "rpm");
        assert_eq!(display_unit("Hz", LengthScale::Geometry, UnitSystem::Si).size, 1.0);
        assert_eq!(display_unit("1", LengthScale::Geometry, UnitSystem::Si).axis_label("contact"), "contact");
        assert_eq!(display_unit("m/s^2", LengthScale::Geometry, UnitSystem::Si).label, "m/s²");
        assert_eq!(display_unit("N·s/m²", LengthScale::Geometry, UnitSystem::Field).label, "lbf·s/in²");
        assert_eq!("Field".parse::<UnitSystem>(), Ok(UnitSystem::Field));
        assert!("imperial".parse::<UnitSystem>().is_err());
    }
}
