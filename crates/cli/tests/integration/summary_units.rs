//! `/summary/units`: every `/summary` attribute has its units.

use super::{bitbounce, config};
use bitbounce_store::{AttrValue, RunReader};

/// A bonded run and a bouncing, drilling one (every optional attribute
/// family: steady state, bounces, ROP): each `/summary` attribute has a
/// units entry, none unknown (`?`), and a sample of them is the right one.
#[test]
fn every_summary_attribute_has_units() {
    let dir = tempfile::tempdir().unwrap();
    for (name, cfg, sets) in [
        ("bonded", "seed-table1.toml", vec!["simulation.duration=2 s"]),
        ("drill-off", "drill-off.toml", vec!["simulation.duration=4 s"]),
    ] {
        let out = dir.path().join(format!("{name}.h5"));
        let sets: Vec<String> = sets.iter().map(|s| format!("--set={s}")).collect();
        bitbounce().args(["run", "--quiet", "-o"]).arg(&out).arg(config(cfg)).args(&sets).assert().success();
        let file = RunReader::open(&out).unwrap();
        let names = file.attribute_names("/summary").unwrap();
        assert!(names.len() > 40, "{name}: {names:?}");
        for attribute in &names {
            let units =
                file.attribute_string("/summary/units", attribute).unwrap_or_else(|e| panic!("{attribute}: {e}"));
            assert!(units != "?" && !units.is_empty(), "{name}: /summary/{attribute} has units {units:?}");
        }
        for (attribute, expected) in [
            ("wob_max", "N"),
            ("wob_fluctuation_percent", "%"),
            ("dt", "s"),
            ("peak_acceleration_bit", "m/s^2"),
            ("steady_displacement_top_amplitude", "m"),
            ("steady_acceleration_top_peak", "m/s^2"),
            ("steady_wob_phase", "rad"),
            ("steady_decay_rate", "1/s"),
        ] {
            assert_eq!(file.attribute_string("/summary/units", attribute).unwrap(), expected, "{attribute}");
        }
        // The table holds nothing but the summary's names.
        assert_eq!(file.attribute_names("/summary/units").unwrap().len(), names.len());
        if name == "drill-off" {
            for (attribute, expected) in [("bounces_per_second", "1/s"), ("rop_mean", "m/s"), ("drilled_depth", "m")] {
                assert!(matches!(file.attribute("/summary", attribute).unwrap(), AttrValue::F64(_)), "{attribute}");
                assert_eq!(file.attribute_string("/summary/units", attribute).unwrap(), expected, "{attribute}");
            }
        }
    }
}
