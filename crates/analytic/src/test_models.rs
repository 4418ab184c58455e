//! Models the tests share: a uniform bar with chosen end conditions, the
//! seed Table 1 configs as shipped, and a three-material string.

use bitbounce_model::{load_file, Model, Rig, Section, ShockSub};

pub(crate) fn section(name: &str, length: f64, area: f64, youngs_modulus: f64, density: f64, damping: f64) -> Section {
    Section { name: name.into(), length, area, youngs_modulus, density, damping }
}

pub(crate) fn steel(name: &str, length: f64, area: f64, damping: f64) -> Section {
    section(name, length, area, 2.07e11, 7850.0, damping)
}

/// A model around `sections` with the given rig and optional shock sub, 3
/// lobes, a0 = 1 cm; everything else from the shipped seed config (so the
/// tests do not depend on every field of `Model`).
pub(crate) fn model(sections: Vec<Section>, rig: Rig, shock_sub: Option<ShockSub>) -> Model {
    let mut model = config("seed-table1.toml");
    model.title = "test".into();
    model.sections = sections;
    model.rig = rig;
    model.shock_sub = shock_sub;
    model.bit.lobes = 3;
    model.bit.amplitude = 0.01;
    model
}

pub(crate) fn rig(mass: f64, stiffness: f64, damping: f64) -> Rig {
    Rig { mass, stiffness, damping }
}

/// One of the shipped configs, e.g. `seed-table1.toml`.
pub(crate) fn config(name: &str) -> Model {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs").join(name);
    load_file(&path, &[]).unwrap_or_else(|e| panic!("{name}: {e}")).model
}

/// Steel pipe, aluminium pipe (E = 70 GPa, ρ = 2800 kg/m³), steel collars on
/// a rig like the seed's, damped. The wave travel times are 6 : 3 : 1, so a
/// mesh of 250·2^j elements splits exactly 150 : 75 : 25 (·2^j) and doubling
/// the element count halves every dx (a clean convergence study).
pub(crate) fn three_materials(shock_sub: Option<ShockSub>) -> Model {
    let pipe = steel("steel pipe", 1500.0, 3.8e-3, 60.0);
    let aluminium_length = 750.0 * (7.0e10f64 / 2800.0).sqrt() / pipe.wave_speed();
    let sections = vec![
        pipe,
        section("aluminium pipe", aluminium_length, 6.5e-3, 7.0e10, 2800.0, 40.0),
        steel("collars", 250.0, 1.9e-2, 90.0),
    ];
    model(sections, rig(6.8e3, 1.14e7, 2.0e3), shock_sub)
}
