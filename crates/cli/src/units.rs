//! The unit system of every command's text and JSON: `--units si|field`,
//! else `BITBOUNCE_UNITS`, else SI, chosen once per process by the binary.
//! Values stay SI inside; these helpers show one at the edge through the
//! shared table of `bitbounce_model::display`.

use bitbounce_model::display::{display_unit, json_unit, DisplayUnit, LengthScale, UnitSystem};
use std::sync::OnceLock;

static UNITS: OnceLock<UnitSystem> = OnceLock::new();

/// Chooses the unit system of this process's output (first call wins).
pub fn set(system: UnitSystem) {
    let _ = UNITS.set(system);
}

/// The unit system of the output (SI unless [`set`]).
pub fn current() -> UnitSystem {
    UNITS.get().copied().unwrap_or_default()
}

/// The text unit of a quantity stored in `stored` (an SI units string).
pub fn unit(stored: &str, scale: LengthScale) -> DisplayUnit {
    display_unit(stored, scale, current())
}

/// `value unit` of an SI value in the output's units.
pub fn text(si: f64, stored: &str, scale: LengthScale, digits: usize) -> String {
    unit(stored, scale).format(si, digits)
}

/// `value unit` of a geometry-scale SI value (a depth in m or ft).
pub fn geometry(si: f64, stored: &str, digits: usize) -> String {
    text(si, stored, LengthScale::Geometry, digits)
}

/// JSON entries `name_unit: value` in the output's units (SI base units,
/// or field units), for each `(name, SI value, stored unit)`.
pub fn json_entries(entries: &[(&str, f64, &str)]) -> serde_json::Map<String, serde_json::Value> {
    entries
        .iter()
        .map(|(name, si, stored)| {
            let unit = json_unit(stored, LengthScale::Geometry, current());
            (unit.key(name), serde_json::Value::from(unit.show(*si)))
        })
        .collect()
}
