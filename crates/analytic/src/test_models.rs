//! Models the tests share: a uniform bar with chosen end conditions, the
//! seed Table 1 configs as shipped, and a three-material string.

use bitbounce_model::{load_file, Model, Rig, Section, ShockSub};
use num_complex::Complex64;

pub(crate) fn section(name: &str, length: f64, area: f64, youngs_modulus: f64, density: f64, damping: f64) -> Section {
    Section::bar(name, length, area, youngs_modulus, density, damping)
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
    Rig { mass, stiffness, damping, top: bitbounce_model::TopBoundary::Drawworks }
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

/// The wave solution of a two-section string in closed form, for direct
/// solves of its interface conditions: per section `U = A cos λx + B sin λx`
/// and `N = EAλ (−A sin λx + B cos λx)`, `λ² = (ρAω² − iωc)/(EA)`, over the
/// unknowns `[A1, B1, A2, B2]` (x from each section's top).
pub(crate) struct TwoSectionWaves {
    /// λ of the first section (the pipe), 1/m.
    pub lambda_pipe: Complex64,
    /// `N1(0) = Z_top U1(0)`, `U1(l1) = U2(0)`, `N1(l1) = N2(0)`, each `row · x = 0`.
    pub interface_rows: [[Complex64; 4]; 3],
    /// `U2(l2)` and `N2(l2)` (the collar bottom) as rows.
    pub bottom_displacement: [Complex64; 4],
    pub bottom_force: [Complex64; 4],
}

pub(crate) fn two_section_waves(m: &Model, omega: f64) -> TwoSectionWaves {
    let (p, c) = (&m.sections[0], &m.sections[1]);
    let lambda = |sec: &Section| {
        Complex64::new(sec.mass_per_length() * omega * omega, -omega * sec.damping).sqrt()
            / sec.axial_stiffness().sqrt()
    };
    let (l1, l2) = (lambda(p), lambda(c));
    let (e1, e2) = (p.axial_stiffness() * l1, c.axial_stiffness() * l2);
    let (c1, s1) = ((l1 * p.length).cos(), (l1 * p.length).sin());
    let (c2, s2) = ((l2 * c.length).cos(), (l2 * c.length).sin());
    let z_top = Complex64::new(m.rig.stiffness - m.rig.mass * omega * omega, omega * m.rig.damping);
    let (zero, one) = (Complex64::from(0.0), Complex64::from(1.0));
    TwoSectionWaves {
        lambda_pipe: l1,
        interface_rows: [[-z_top, e1, zero, zero], [c1, s1, -one, zero], [-e1 * s1, e1 * c1, zero, -e2]],
        bottom_displacement: [zero, zero, c2, s2],
        bottom_force: [zero, zero, -e2 * s2, e2 * c2],
    }
}

/// `row · x`.
pub(crate) fn dot(row: &[Complex64; 4], x: &[Complex64]) -> Complex64 {
    row.iter().zip(x).map(|(r, x)| r * x).sum()
}
