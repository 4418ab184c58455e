//! Decay rates against a closed form (proportional damping) and against an
//! independent eigen-solve of the mesh's damped chain (non-proportional).

use super::*;
use crate::test_models::{config, model, rig, steel, three_materials};
use bitbounce_mesh::Mesh;
use bitbounce_model::ShockSub;
use nalgebra::DMatrix;

/// A free-top, fixed-bottom uniform bar with uniform c: every mode decays at
/// exactly `σ = c/(2ρA)` with `ω_d = √(ω_n² − σ²)`, ω_n = (2n−1)πa/(2L).
#[test]
fn uniform_bar_decays_at_c_over_two_rho_a() {
    let bar = steel("bar", 1000.0, 3.8e-3, 120.0);
    let sigma = bar.damping / (2.0 * bar.mass_per_length());
    let (a, l) = (bar.wave_speed(), bar.length);
    let m = model(vec![bar], rig(0.0, 0.0, 0.0), None);
    let modes = damped_modes(&m, 6).unwrap();
    for (n, mode) in modes.iter().enumerate() {
        let wn = (2 * n + 1) as f64 * std::f64::consts::PI * a / (2.0 * l);
        // Roots to Newton's precision: 1e-10 relative.
        assert!((mode.decay_rate - sigma).abs() < 1e-10 * wn, "mode {n}: σ = {} vs {sigma}", mode.decay_rate);
        let wd = (wn * wn - sigma * sigma).sqrt();
        assert!((mode.angular_frequency - wd).abs() < 1e-10 * wn, "mode {n}: {} vs {wd}", mode.angular_frequency);
    }
    assert!((slowest_decay_rate(&m, 10.0).unwrap() - sigma).abs() < 1e-10);
}

/// Complex eigenvalues of the lumped mesh's damped chain, `M ẍ + C ẋ + K x = 0`
/// with the rig on node 0 and a rigid (node removed) or shock-sub bottom, as
/// the state matrix `[0 I; −M⁻¹K −M⁻¹C]` (nalgebra's dense Schur form): the
/// slowest few σ with their frequencies, ascending in frequency.
fn mesh_modes(model: &Model, elements: usize, count: usize) -> Vec<(f64, f64)> {
    let mesh = Mesh::new(&model.sections, elements).unwrap();
    let free = if model.shock_sub.is_some() { mesh.nodes() } else { mesh.nodes() - 1 };
    let mut mass = mesh.node_mass.clone();
    let (mut k, mut c) = (DMatrix::<f64>::zeros(free, free), DMatrix::<f64>::zeros(free, free));
    for (i, ke) in mesh.element_stiffness.iter().enumerate() {
        for (a, b, v) in [(i, i, *ke), (i + 1, i + 1, *ke), (i, i + 1, -ke), (i + 1, i, -ke)] {
            if a < free && b < free {
                k[(a, b)] += v;
            }
        }
    }
    for i in 0..free {
        c[(i, i)] += mesh.node_damping[i];
    }
    mass[0] += model.rig.mass;
    k[(0, 0)] += model.rig.stiffness;
    c[(0, 0)] += model.rig.damping;
    if let Some(sub) = &model.shock_sub {
        k[(free - 1, free - 1)] += sub.stiffness;
        c[(free - 1, free - 1)] += sub.damping;
    }
    let mut state = DMatrix::<f64>::zeros(2 * free, 2 * free);
    for i in 0..free {
        state[(i, free + i)] = 1.0;
        for j in 0..free {
            state[(free + i, j)] = -k[(i, j)] / mass[i];
            state[(free + i, free + j)] = -c[(i, j)] / mass[i];
        }
    }
    // s = −σ ± iω_d.
    let mut modes: Vec<(f64, f64)> =
        state.complex_eigenvalues().iter().filter(|s| s.im > 0.0).map(|s| (s.im, -s.re)).collect();
    modes.sort_by(|a, b| a.0.total_cmp(&b.0));
    modes.truncate(count);
    modes
}

/// Non-proportional damping (a rig mass without dashpot over a damped pipe,
/// shock-sub dashpots): the root search and an independent eigen-solve of
/// the mesh agree on σ and ω_d of the lowest modes to 1e-3 (the 300-element
/// mesh's own error on these modes is ~1e-5).
#[test]
fn decay_rates_match_the_mesh_eigenvalues() {
    let sub = ShockSub { stiffness: 7.0e6, damping: 3.5e4 };
    for (name, m) in [
        ("table 1 no shock sub", config("seed-table1-no-shock-sub.toml")),
        ("table 1 shock sub", config("seed-table1.toml")),
        ("three materials, dashpot sub", three_materials(Some(sub))),
    ] {
        let roots = damped_modes(&m, 4).unwrap();
        let mesh = mesh_modes(&m, 300, 4);
        for (root, (wd, sigma)) in roots.iter().zip(&mesh) {
            assert!((root.angular_frequency - wd).abs() < 1e-3 * wd, "{name}: ω {} vs {wd}", root.angular_frequency);
            assert!(
                (root.decay_rate - sigma).abs() < 1e-3 * sigma.max(1e-3 * wd),
                "{name}: σ {} vs {sigma} at ω {wd}",
                root.decay_rate
            );
        }
    }
}

/// The number: Table 1 as printed without shock sub, first mode
/// (carried by the undamped rig mass) decays at about 0.40 1/s, the slowest.
#[test]
fn table1_first_mode_is_the_slow_one() {
    let m = config("seed-table1-no-shock-sub.toml");
    let modes = damped_modes(&m, 4).unwrap();
    let slowest = slowest_decay_rate(&m, m.bit.excitation_angular_frequency()).unwrap();
    assert!((modes[0].decay_rate - 0.40).abs() < 0.01, "{:?}", modes[0]);
    assert_eq!(slowest, modes.iter().map(|m| m.decay_rate).fold(f64::INFINITY, f64::min));
}

/// No damping anywhere: σ = 0, the transient never decays.
#[test]
fn undamped_string_never_decays() {
    let m = model(vec![steel("pipe", 1500.0, 3.8e-3, 0.0)], rig(6.8e3, 1.14e7, 0.0), None);
    assert!(slowest_decay_rate(&m, 20.0).unwrap().abs() < 1e-9);
}
