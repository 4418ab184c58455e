//! Units at the report boundary: the files hold SI values with a `units`
//! attribute; a figure shows them in SI units of a readable size (kN, mm) or in
//! the field units drilling engineers use (klbf, ft·lbf, in, lbf/in, ft/s²).
//!
//! Lengths need a hint: a vibration amplitude reads in mm or in, a depth or a
//! section length in m or ft. Units not in the table are shown as stored,
//! unconverted.

use std::str::FromStr;

/// Which units a figure is drawn in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum UnitSystem {
    /// SI, with prefixes chosen for readable numbers (kN, mm, kN/m, GPa).
    #[default]
    Si,
    /// Oilfield units: ft, in, klbf, ft·lbf, lbf/in, psi, ppg, ft/s².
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

const INCH: f64 = 0.0254;
const FOOT: f64 = 0.3048;
const LBF: f64 = 4.448_221_615_260_5;
const PSI: f64 = LBF / (INCH * INCH);
const LBM: f64 = 0.453_592_37;
const PPG: f64 = LBM / 3.785_411_784e-3;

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
        "N*m" if field => unit("ft·lbf", LBF * FOOT),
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
        close(shown("N·m", Geometry, Field, 1_355.817_948_331_400_4), "ft·lbf", 1_000.0);
        close(shown("m", Vibration, Si, 0.0254), "mm", 25.4);
        close(shown("m", Geometry, Si, 254.0), "m", 254.0);
        close(shown("m/s", Penetration, Si, 0.01), "m/h", 36.0);
        close(shown("m/s", Penetration, Field, 0.3048 / 3600.0), "ft/h", 1.0);
        close(shown("m/s", Geometry, Field, 0.3048), "ft/s", 1.0);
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
