//! The law and its steady state against hand closed forms and Detournay's
//! drilling response line; the rigid string's stability boundary against
//! its closed form on the imaginary axis; the distributed characteristic
//! function against the rigid one in the stiff limit.

use super::stability::{distributed_characteristic, FREE_END};
use super::*;
use crate::field::{End, Field, Lumped};
use crate::test_models::section;
use crate::torsion::TorsionalSection;
use num_complex::Complex64;
use std::f64::consts::{PI, TAU};

/// Illustrative drag-bit values of the order used in the RGD literature
/// (ε = σ = 60 MPa, ζ = 0.6, μγ = 0.6, l = 1.2 mm, a = 0.1 m, 4 blades);
/// not checked against the 2007 paper's table.
fn bit() -> RgdBit {
    RgdBit {
        blades: 4,
        radius: 0.1,
        intrinsic_specific_energy: 60e6,
        cutting_ratio: 0.6,
        contact_strength: 60e6,
        wear_flat_length: 1.2e-3,
        friction: 0.6,
        geometry: 1.0,
    }
}

/// Rounding only: every quantity is a few products (1e-14 relative).
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-14 * b.abs().max(1e-300)
}

#[test]
fn law_equations_match_hand_values() {
    let b = bit();
    // W_c = ζεa d = 0.6·60e6·0.1·1e-3 = 3600 N; T_c = ½εa²d = 300 N·m.
    assert!(close(b.cutting_force(1e-3), 3600.0));
    assert!(close(b.cutting_torque(1e-3), 300.0));
    // W_f = σal = 60e6·0.1·1.2e-3 = 7200 N; T_f = ½μγa W_f = 216 N·m.
    assert!(close(b.contact_force(), 7200.0));
    assert!(close(b.contact_torque(7200.0), 216.0));
    // t_n = 2π/(4·10) s.
    assert!(close(b.delay(10.0), TAU / 40.0));
}

#[test]
fn steady_drilling_matches_its_closed_form() {
    let b = bit();
    let s = steady_drilling(&b, 50e3, 10.0).unwrap();
    // d₀ = (50000 − 7200)/(0.6·60e6·0.1) m per revolution.
    let d0 = 42_800.0 / 3.6e6;
    assert!(close(s.depth_of_cut, d0));
    assert!(close(s.rop, d0 * 10.0 / TAU));
    assert!(close(s.tob, 3e5 * d0 + 216.0));
    assert!(close(s.contact_force, 7200.0));
    // The kinematics the doc derives: over one delay the bit turns 2π/n
    // and advances d_n = V₀ t_n, and n d_n is the depth per revolution.
    assert!(close(s.angular_velocity * s.delay, TAU / 4.0));
    assert!(close(4.0 * s.rop * s.delay, d0));
}

/// Detournay's drilling response line, an identity of the law written in
/// other variables: the specific energy `E = 2T/(a²d)` and drilling
/// strength `S = W/(ad)` satisfy `E = ε(1 − μγζ) + μγ S` at every WOB
/// above the contact threshold.
#[test]
fn steady_states_lie_on_the_drilling_response_line() {
    let b = bit();
    for wob in [8e3, 20e3, 80e3, 200e3] {
        let s = steady_drilling(&b, wob, 7.0).unwrap();
        let energy = 2.0 * s.tob / (b.radius * b.radius * s.depth_of_cut);
        let strength = s.wob / (b.radius * s.depth_of_cut);
        let line = b.intrinsic_specific_energy * (1.0 - b.friction * b.geometry * b.cutting_ratio)
            + b.friction * b.geometry * strength;
        // Cancellation in d₀ = (W₀ − σal)/(ζεa) near the threshold (8 kN vs
        // 7.2 kN loses a decade): 1e-12.
        assert!((energy - line).abs() <= 1e-12 * line, "wob {wob}: {energy} vs {line}");
    }
}

#[test]
fn below_the_contact_threshold_the_bit_does_not_penetrate() {
    let b = bit();
    let s = steady_drilling(&b, 5e3, 10.0).unwrap();
    assert_eq!(s.depth_of_cut, 0.0);
    assert_eq!(s.rop, 0.0);
    assert!(close(s.contact_force, 5e3));
    assert!(close(s.tob, 0.5 * 0.6 * 0.1 * 5e3));
}

#[test]
fn bad_parameters_name_the_key() {
    let mut b = bit();
    b.cutting_ratio = f64::NAN;
    let e = steady_drilling(&b, 1e4, 1.0).unwrap_err().to_string();
    assert!(e.contains("bit.cutting_ratio"), "{e}");
    let e = steady_drilling(&bit(), 1e4, 0.0).unwrap_err().to_string();
    assert!(e.contains("angular velocity"), "{e}");
    b = bit();
    b.blades = 0;
    assert!(steady_drilling(&b, 1e4, 1.0).unwrap_err().to_string().contains("bit.blades"));
}

/// A rigid BHA of the RGD kind: 30 t, 1 000 kg·m²... small inertia to keep
/// the torsional frequency near the axial one: I = 500 kg·m², C = 500 N·m/rad.
fn rigid() -> RigidString {
    RigidString { mass: 3.0e4, inertia: 500.0, torsional_stiffness: 500.0 }
}

/// On the imaginary axis `s = iw` the rigid characteristic function is zero
/// only where `E(iw)` is real: `wτ = (2m+1)π` (E = 2) with
/// `MI w⁴ − (MC + 2k_W I − 2r k_T M) w² + 2k_W C = 0`, a quadratic in w²;
/// `τ = (2m+1)π/w` fixes ω₀ = 2π/(nτ) (r = d₀/2π does not depend on ω₀).
fn crossings(string: &RigidString, law: &Linearised, blades: f64, harmonics: u32) -> Vec<(f64, f64)> {
    let (m, i, c) = (string.mass, string.inertia, string.torsional_stiffness);
    let (kw, kt, r) = (law.force_gain, law.torque_gain, law.advance_per_radian);
    let (qa, qb, qc) = (m * i, -(m * c + 2.0 * kw * i - 2.0 * r * kt * m), 2.0 * kw * c);
    let disc = qb * qb - 4.0 * qa * qc;
    let mut out = Vec::new();
    if disc < 0.0 {
        return out;
    }
    for w2 in [(-qb + disc.sqrt()) / (2.0 * qa), (-qb - disc.sqrt()) / (2.0 * qa)] {
        if w2 > 0.0 {
            let w = w2.sqrt();
            for k in 0..harmonics {
                let tau = f64::from(2 * k + 1) * PI / w;
                out.push((TAU / (blades * tau), w));
            }
        }
    }
    out
}

#[test]
fn rigid_string_roots_cross_where_the_closed_form_says() {
    let b = bit();
    let string = rigid();
    let steady = steady_drilling(&b, 50e3, 10.0).unwrap();
    let law = Linearised::new(&b, &steady);
    let found = crossings(&string, &law, 4.0, 2);
    assert!(!found.is_empty());
    for (omega0, w) in found {
        let steady = steady_drilling(&b, 50e3, omega0).unwrap();
        let law = Linearised::new(&b, &steady);
        // The closed-form point is a root of the function under test …
        let value = string.characteristic(&law, Complex64::new(0.0, w));
        let size = string.mass * w * string.torsional_stiffness;
        assert!(value.norm() <= 1e-9 * size, "ω₀ {omega0}: |Δ| = {}", value.norm());
        // … and the search finds it: on the axis to 1e-8 of w.
        let roots = string.roots(&law, 3.0 * w).unwrap();
        let near = roots
            .iter()
            .min_by(|a, b| (a.angular_frequency - w).abs().total_cmp(&(b.angular_frequency - w).abs()))
            .unwrap();
        assert!(near.growth_rate.abs() <= 1e-8 * w, "ω₀ {omega0}: {near:?}");
        assert!((near.angular_frequency - w).abs() <= 1e-8 * w, "ω₀ {omega0}: {near:?} vs {w}");
    }
}

/// The regenerative effect destabilises slow rotation: across the highest
/// closed-form crossing (ω₀ ≈ 15.4 rad/s here, the axial branch at
/// w ≈ 30.8 rad/s) the root near w has a positive growth rate 2 % below
/// and a negative one 2 % above.
#[test]
fn rigid_string_axial_branch_is_unstable_below_the_crossing() {
    let b = bit();
    let string = rigid();
    let law0 = Linearised::new(&b, &steady_drilling(&b, 50e3, 10.0).unwrap());
    let (critical, w) =
        crossings(&string, &law0, 4.0, 1).into_iter().fold((0.0, 0.0), |best, c| if c.0 > best.0 { c } else { best });
    for (factor, unstable) in [(0.98, true), (1.02, false)] {
        let law = Linearised::new(&b, &steady_drilling(&b, 50e3, factor * critical).unwrap());
        let roots = string.roots(&law, 3.0 * w).unwrap();
        let near = roots
            .iter()
            .min_by(|a, b| (a.angular_frequency - w).abs().total_cmp(&(b.angular_frequency - w).abs()))
            .unwrap();
        assert!((near.angular_frequency - w).abs() < 0.1 * w, "{factor}: {near:?}");
        assert_eq!(near.growth_rate > 0.0, unstable, "{factor}·ω₀c: {near:?}");
    }
}

/// The torsional mode, neutral on its own (no torsional damping in the
/// rigid model), is pushed into the right half-plane by the coupling r:
/// with r = 0, Δ = (Is² + C)(Ms² + k_W E) has the root i w_t, w_t = √(C/I);
/// to first order in r the root moves by
/// `δ = E r k_T Y / (2I s₀ (Y + k_W E))`, `Y = −M w_t²`, `s₀ = i w_t`. The
/// search agrees to O(δ/w_t) ≈ 1e-4 relative: 1e-2 allowed.
#[test]
fn coupling_destabilises_the_torsional_mode_as_first_order_theory_says() {
    let b = bit();
    let string = rigid();
    let w_t = (string.torsional_stiffness / string.inertia).sqrt();
    for omega0 in [5.0, 20.0, 50.0] {
        let law = Linearised::new(&b, &steady_drilling(&b, 50e3, omega0).unwrap());
        let s0 = Complex64::new(0.0, w_t);
        let e = law.regeneration(s0);
        let y = -string.mass * w_t * w_t;
        let delta =
            e * law.advance_per_radian * law.torque_gain * y / (2.0 * string.inertia * s0 * (y + law.force_gain * e));
        let roots = string.roots(&law, 3.0 * w_t.max(1.0 / law.delay)).unwrap();
        let near = roots
            .iter()
            .min_by(|a, b| (a.angular_frequency - w_t).abs().total_cmp(&(b.angular_frequency - w_t).abs()))
            .unwrap();
        assert!(delta.re > 0.0, "ω₀ {omega0}: first-order growth {delta}");
        assert!((near.growth_rate - delta.re).abs() <= 1e-2 * delta.norm(), "ω₀ {omega0}: {near:?} vs {delta}");
        assert!((near.angular_frequency - w_t - delta.im).abs() <= 1e-2 * delta.norm(), "ω₀ {omega0}: {near:?}");
    }
}

/// The distributed characteristic function in the stiff limit: one section
/// a million times stiffer than steel, axial top free (constant hook
/// load), torsional top on the spring C, both bits free. Its rightmost
/// roots are the rigid string's to the order (w/w_elastic)² ≈ 1e-9; 1e-6.
#[test]
fn distributed_string_tends_to_the_rigid_one() {
    let b = bit();
    let length = 100.0;
    let axial = [section("stiff", length, 0.01, 2.07e17, 7850.0, 0.0)];
    let rho_j = rigid().inertia / length;
    let torsion = [TorsionalSection {
        name: "stiff".into(),
        length,
        shear_modulus: 8e16,
        density: 7850.0,
        polar_moment: rho_j / 7850.0,
        damping: 0.0,
    }];
    let string = RigidString { mass: 7850.0 * 0.01 * length, ..rigid() };
    let axial_field = Field { segments: &axial, top: FREE_END, bottom: FREE_END };
    let top = End::Lumped(Lumped { mass: 0.0, damping: 0.0, stiffness: string.torsional_stiffness });
    let torsional_field = Field { segments: &torsion, top, bottom: FREE_END };
    for omega0 in [2.0, 10.0] {
        let law = Linearised::new(&b, &steady_drilling(&b, 50e3, omega0).unwrap());
        let w_max = 10.0 / law.delay;
        let rigid_roots = string.roots(&law, w_max).unwrap();
        let scale = (string.torsional_stiffness / string.inertia).sqrt().min(1.0 / law.delay);
        let distributed =
            laplace_roots(|s| distributed_characteristic(&axial_field, &torsional_field, &law, s), scale, w_max);
        for r in rigid_roots.iter().take(3) {
            let near = distributed
                .iter()
                .map(|d| {
                    Complex64::new(d.growth_rate - r.growth_rate, d.angular_frequency - r.angular_frequency).norm()
                })
                .fold(f64::INFINITY, f64::min);
            let size = r.growth_rate.hypot(r.angular_frequency);
            assert!(near <= 1e-6 * size, "ω₀ {omega0}: rigid {r:?} not among the distributed roots ({near})");
        }
    }
}

/// Decoupled limit of the distributed function on a realistic string
/// (3 000 m of 5" pipe, PI top drive, bit inertia, damped): with r = 0,
/// `Δ = R_t (R_a + k_W E q_a)`, so every damped torsional mode the
/// torsional model finds by continuation (`ω = ω_d + iσ`, i.e.
/// `s = −σ + iω_d`) is a root; Newton to 1e-12, so 1e-8 relative.
#[test]
fn distributed_roots_contain_the_torsional_modes_when_decoupled() {
    use crate::test_models::{model, rig, steel};
    use crate::torsion::{polar_moment, TopDrive, TopDriveControl, TorsionalModel};
    let b = bit();
    let pipe = TorsionalSection {
        name: "pipe".into(),
        length: 3000.0,
        shear_modulus: 7.96e10,
        density: 7850.0,
        polar_moment: polar_moment(0.127, 0.1086),
        damping: 2.0,
    };
    let torsion = TorsionalModel {
        sections: vec![pipe],
        top_drive: TopDrive { inertia: 2000.0, control: TopDriveControl::Pi { gain_p: 500.0, gain_i: 50.0 } },
        bit_inertia: 50.0,
        lobes: 3,
    };
    let axial = model(vec![steel("pipe", 3000.0, 3.8e-3, 60.0)], rig(6.8e3, 1.14e7, 2.0e3), None);
    let mut law = Linearised::new(&b, &steady_drilling(&b, 50e3, 10.0).unwrap());
    law.advance_per_radian = 0.0;
    let modes = torsion.damped_modes(3).unwrap();
    let w_max = 1.2 * modes.last().unwrap().undamped;
    let (roots, _) = distributed_roots(&axial, &torsion, &law, w_max).unwrap();
    for mode in &modes {
        let s = Complex64::new(-mode.decay_rate, mode.angular_frequency);
        let near = roots
            .iter()
            .map(|r| Complex64::new(r.growth_rate - s.re, r.angular_frequency - s.im).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(near <= 1e-8 * s.norm(), "torsional mode {mode:?} not among the roots ({near})");
    }
    // A shock sub is refused by name.
    let with_sub = model(
        vec![steel("pipe", 3000.0, 3.8e-3, 60.0)],
        rig(6.8e3, 1.14e7, 2.0e3),
        Some(bitbounce_model::ShockSub { stiffness: 1e6, damping: 1e3 }),
    );
    let e = distributed_roots(&with_sub, &torsion, &law, w_max).unwrap_err().to_string();
    assert!(e.contains("shock_sub"), "{e}");
}

/// The argument principle on a box around the imaginary axis counts as
/// many zeros as the Newton search lists there (each complex root with its
/// conjugate), for the rigid string at three speeds; and a box around one
/// listed root alone counts exactly one.
#[test]
fn root_search_is_complete_in_a_box_by_the_argument_principle() {
    let b = bit();
    let string = rigid();
    for omega0 in [5.0, 10.0, 20.0] {
        let law = Linearised::new(&b, &steady_drilling(&b, 50e3, omega0).unwrap());
        let w_max = 10.0 / law.delay;
        let roots = string.roots(&law, w_max).unwrap();
        let (re_lo, re_hi, im_hi) = (-2.0, 10.0, 0.8 * w_max);
        let listed: usize = roots
            .iter()
            .filter(|r| r.growth_rate > re_lo && r.growth_rate < re_hi && r.angular_frequency < im_hi)
            .map(|r| if r.angular_frequency == 0.0 { 1 } else { 2 })
            .sum();
        let counted = zeros_in_box(|s| string.characteristic(&law, s), re_lo, re_hi, im_hi);
        assert_eq!(counted, Some(listed), "ω₀ {omega0}: roots {roots:?}");
        let r = roots[0];
        let single = zeros_in_box(
            |s| string.characteristic(&law, s - Complex64::new(0.0, r.angular_frequency)),
            r.growth_rate - 0.1,
            r.growth_rate + 0.1,
            0.1,
        );
        assert_eq!(single, Some(1), "ω₀ {omega0}: {r:?}");
    }
}

/// Teale's MSE of the steady state is the law's closed form
/// `W₀/(πa²) + ε + μγσl/d₀` (the cutting torque costs ε per volume, the
/// flats' friction μγσl/d₀); without penetration (W₀ ≤ σal) or with a
/// negative ROP there is none. Rounding only (a few products: 1e-14).
#[test]
fn steady_mse_is_the_closed_form_and_undefined_without_penetration() {
    let b = bit();
    let (wob, omega) = (100e3, 12.0);
    let steady = steady_drilling(&b, wob, omega).unwrap();
    let d0 = (wob - b.contact_strength * b.radius * b.wear_flat_length)
        / (b.cutting_ratio * b.intrinsic_specific_energy * b.radius);
    let closed = wob / (PI * b.radius * b.radius)
        + b.intrinsic_specific_energy
        + b.friction * b.geometry * b.contact_strength * b.wear_flat_length / d0;
    let mse = steady.mechanical_specific_energy(b.radius).unwrap();
    assert!((mse - closed).abs() <= 1e-14 * closed, "{mse} vs {closed}");
    // Below σal = 7.2 kN the flats carry the WOB: no rock is removed.
    assert_eq!(steady_drilling(&b, 5e3, omega).unwrap().mechanical_specific_energy(b.radius), None);
    assert_eq!(mechanical_specific_energy(wob, 1e3, omega, -1e-3, 0.03), None);
    assert_eq!(mechanical_specific_energy(wob, 1e3, omega, f64::NAN, 0.03), None);
}
