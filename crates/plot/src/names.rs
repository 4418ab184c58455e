//! Axis names in the field's words: dataset names (`wob_fluctuation_percent`)
//! and config keys (`shock_sub.stiffness`) as a drilling engineer would label
//! them, with the length scale their values are shown in. Names not listed
//! are shown as stored, underscores as spaces.

use crate::units::LengthScale;

/// The axis name of a result quantity (a sweep or frequency-response dataset).
pub(crate) fn quantity(name: &str) -> (String, LengthScale) {
    let vibration = |s: &str| (s.to_owned(), LengthScale::Vibration);
    let plain = |s: &str| (s.to_owned(), LengthScale::Geometry);
    match name {
        "amplitude_top" => vibration("displacement amplitude at top"),
        "amplitude_collar_bottom" => vibration("displacement amplitude at collar bottom"),
        "amplitude_bit" => vibration("displacement amplitude at bit"),
        "wob_amplitude" => plain("WOB amplitude"),
        "wob_fluctuation" => plain("WOB fluctuation"),
        "wob_fluctuation_percent" => plain("WOB fluctuation / static WOB"),
        "hook_load_amplitude" => plain("hook load amplitude"),
        "hook_load_scenario1_amplitude" => plain("hook load amplitude, scenario 1 (eq. 9)"),
        "hook_load_scenario2_amplitude" => plain("hook load amplitude, scenario 2 (eq. 11)"),
        "hook_load_fluctuation" => plain("hook load fluctuation"),
        "hook_load_scenario1_fluctuation" => plain("hook load fluctuation, scenario 1 (eq. 9)"),
        "hook_load_scenario2_fluctuation" => plain("hook load fluctuation, scenario 2 (eq. 11)"),
        "acceleration_top" => plain("acceleration amplitude at top"),
        "acceleration_collar_bottom" => plain("acceleration amplitude at collar bottom"),
        "acceleration_bit" => plain("acceleration amplitude at bit"),
        "lift_off_fraction" => plain("fraction of time off bottom"),
        "liftoff_onset_ratio" => plain("linear onset ratio |ΔWOB|·a0/WOB0"),
        "rop_mean" => (String::from("mean ROP"), LengthScale::Penetration),
        "rop_static" => (String::from("ROP at static WOB0"), LengthScale::Penetration),
        "rop_reduction_percent" => plain("ROP reduction from static WOB0"),
        "settled" => plain("steady state reached (1 = yes)"),
        "simulated_time" => plain("simulated time"),
        "frequency" => plain("excitation frequency"),
        "phase_top" => plain("phase at top"),
        "stick_fraction" => plain("fraction of time the bit stuck"),
        "stick_slip_severity" => plain("stick-slip severity (ω_max − ω_min)/2ω_mean"),
        "bit_rpm_min" => plain("least bit RPM"),
        "bit_rpm_max" => plain("largest bit RPM"),
        "bit_bounce_fraction" => plain("fraction of time the bit is off the rock"),
        "mse" => plain("mechanical specific energy"),
        "rgd_rop_mean" => (String::from("mean ROP (bit's advance)"), LengthScale::Penetration),
        other => {
            let scale = if other.contains("amplitude") || other.contains("displacement") {
                LengthScale::Vibration
            } else {
                LengthScale::Geometry
            };
            (other.replace('_', " "), scale)
        }
    }
}

/// The axis name of a varied config key; `config` (the sweep's base config)
/// supplies section names for `string.sections.N.…`.
pub(crate) fn parameter(key: &str, config: Option<&toml::Table>) -> (String, LengthScale) {
    let scale = if key.ends_with("amplitude") { LengthScale::Vibration } else { LengthScale::Geometry };
    let name = match key {
        "bit.rpm" => "rotary speed".to_owned(),
        "bit.amplitude" => "excitation amplitude a0".to_owned(),
        "bit.wob" => "static WOB".to_owned(),
        "bit.lobes" => "lobes".to_owned(),
        "bit.ramp" => "excitation ramp time".to_owned(),
        "shock_sub.stiffness" => "shock-sub stiffness K".to_owned(),
        "shock_sub.damping" => "shock-sub damping".to_owned(),
        "rig.stiffness" => "rig stiffness k".to_owned(),
        "rig.mass" => "rig mass M".to_owned(),
        "rig.damping" => "rig damping".to_owned(),
        "fluid.density" => "fluid density".to_owned(),
        "simulation.elements" => "elements".to_owned(),
        "simulation.courant" => "Courant number".to_owned(),
        _ => section_parameter(key, config).unwrap_or_else(|| key.to_owned()),
    };
    (name, scale)
}

/// `string.sections.0.length` → `drill pipe length` (the section's name from
/// the config, or `section 1`); `string.damping` → `damping, every section`.
fn section_parameter(key: &str, config: Option<&toml::Table>) -> Option<String> {
    let property = |p: &str| match p {
        "youngs_modulus" => "Young's modulus".to_owned(),
        other => other.replace('_', " "),
    };
    let parts: Vec<&str> = key.split('.').collect();
    match parts.as_slice() {
        ["string", "sections", index, field] => {
            let index: usize = index.parse().ok()?;
            let name = config
                .and_then(|c| c.get("string")?.get("sections")?.get(index)?.get("name")?.as_str().map(str::to_owned))
                .unwrap_or_else(|| format!("section {}", index + 1));
            Some(format!("{name} {}", property(field)))
        }
        ["string", field] => Some(format!("{}, every section", property(field))),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn section_keys_use_the_section_names() {
        let config: toml::Table = "[[string.sections]]\nname = \"drill pipe\"\n".parse().unwrap();
        assert_eq!(parameter("string.sections.0.length", Some(&config)).0, "drill pipe length");
        assert_eq!(parameter("string.sections.1.youngs_modulus", Some(&config)).0, "section 2 Young's modulus");
        assert_eq!(parameter("bit.rpm", None).0, "rotary speed");
        assert_eq!(parameter("bit.amplitude", None).1, LengthScale::Vibration);
        assert_eq!(parameter("some.new_key", None).0, "some.new_key");
        assert_eq!(quantity("amplitude_top").1, LengthScale::Vibration);
        assert_eq!(quantity("new_thing").0, "new thing");
    }
}
