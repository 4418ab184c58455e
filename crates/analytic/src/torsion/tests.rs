//! The torsional analytic model against closed forms: quarter-wave and
//! bit-inertia frequencies, uniform-damping decay, the steady state of a
//! uniform section, the PI top drive's reflection ratio, the static twist,
//! and the stability boundary of a section between two dashpots.

use super::*;
use crate::test_models::{model, rig, steel};
use num_complex::Complex64;
use std::f64::consts::{PI, TAU};

/// 5" drill pipe body (OD 127 mm, ID 108.6 mm), steel in shear.
fn pipe(length: f64, damping: f64) -> TorsionalSection {
    TorsionalSection {
        name: "pipe".into(),
        length,
        shear_modulus: 7.96e10,
        density: 7850.0,
        polar_moment: polar_moment(0.127, 0.1086),
        damping,
    }
}

fn torsional(
    sections: Vec<TorsionalSection>,
    control: TopDriveControl,
    top_inertia: f64,
    bit_inertia: f64,
) -> TorsionalModel {
    TorsionalModel { sections, top_drive: TopDrive { inertia: top_inertia, control }, bit_inertia, lobes: 3 }
}

/// Bisection for the root of `h` in `[lo, hi]` (a sign change), 200 halvings.
fn bisect(h: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let negative_at_lo = h(lo) < 0.0;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if (h(mid) < 0.0) == negative_at_lo {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Top drive held (stiff control), bit free without inertia: the
/// fixed–free string, f_n = (2n−1) c/(4L), c = √(G/ρ). The issue asks for
/// 1e-6; the roots are refined to full precision and the closed form
/// rounds at ~1e-16, so 1e-10 relative is asserted. Mode 1 is sin(πx/2L).
#[test]
fn fixed_free_string_has_odd_quarter_wave_frequencies() {
    let section = pipe(3000.0, 0.0);
    let (c, l) = (section.wave_speed(), section.length);
    let m = torsional(vec![section], TopDriveControl::Stiff, 800.0, 0.0);
    let modes = m.natural_frequencies(8).unwrap();
    for (n, mode) in modes.iter().enumerate() {
        let expected = (2 * n + 1) as f64 * c / (4.0 * l);
        assert!((mode.frequency - expected).abs() < 1e-10 * expected, "mode {n}: {} vs {expected}", mode.frequency);
    }
    let shape = m.shape(&modes[0], &[0.0, l / 2.0, l]).unwrap();
    assert!(
        shape[0].abs() < 1e-12 && (shape[1] - 0.5f64.sqrt()).abs() < 1e-12 && (shape[2] - 1.0).abs() < 1e-12,
        "{shape:?}"
    );
}

/// Top held, bit inertia J_bit on the free end: β tan β = ρJL/J_bit with
/// β = ωL/c, solved independently by bisection on β sin β − r cos β in
/// ((n−1)π, (n−½)π). 1e-10 relative as above (the issue asks 1e-6).
#[test]
fn bit_inertia_root_solves_beta_tan_beta() {
    let section = pipe(2500.0, 0.0);
    let (c, l, inertia) = (section.wave_speed(), section.length, section.inertia_per_length() * section.length);
    for ratio in [0.3, 1.0, 4.0] {
        let m = torsional(vec![section.clone()], TopDriveControl::Stiff, 0.0, inertia / ratio);
        let modes = m.natural_frequencies(6).unwrap();
        for (n, mode) in modes.iter().enumerate() {
            let lo = n as f64 * PI;
            let beta = bisect(|b| b * b.sin() - ratio * b.cos(), lo + 1e-12, lo + 0.5 * PI);
            let expected = beta * c / (TAU * l);
            assert!((mode.frequency - expected).abs() < 1e-10 * expected, "r = {ratio}, mode {n}");
        }
    }
}

/// Uniform c_t, top held, bit free: the mode shapes do not change with
/// damping, so every mode decays at exactly σ = c_t/(2ρJ) with
/// ω_d = √(ω_n² − σ²). Newton's precision: 1e-10 of ω_n.
#[test]
fn uniform_damping_decays_at_ct_over_two_rho_j() {
    let section = pipe(3000.0, 0.05);
    let sigma = section.damping / (2.0 * section.inertia_per_length());
    let (c, l) = (section.wave_speed(), section.length);
    let m = torsional(vec![section], TopDriveControl::Stiff, 0.0, 0.0);
    for (n, mode) in m.damped_modes(6).unwrap().iter().enumerate() {
        let wn = (2 * n + 1) as f64 * PI * c / (2.0 * l);
        assert!((mode.decay_rate - sigma).abs() < 1e-10 * wn, "mode {n}: σ = {} vs {sigma}", mode.decay_rate);
        let wd = (wn * wn - sigma * sigma).sqrt();
        assert!((mode.angular_frequency - wd).abs() < 1e-10 * wn, "mode {n}");
    }
}

/// Top held, bit inertia, damped uniform section under ΔTOB = T₀ sin ωt:
/// φ = B sin λx with λ² = (ρJω² − iωc_t)/GJ, and the bit's equation
/// GJλB cos λL − J_bit ω² B sin λL = −T₀ fixes B. The transfer solution
/// agrees to 1e-10 of the largest value (rounding of O(1) products, well
/// away from resonance), and T = −GJ φ_x.
#[test]
fn steady_state_of_a_uniform_section_matches_the_closed_form() {
    let section = pipe(2000.0, 0.8);
    let (gj, rho_j, ct, l) =
        (section.torsional_stiffness(), section.inertia_per_length(), section.damping, section.length);
    let bit_inertia = 60.0;
    let m = torsional(vec![section], TopDriveControl::Stiff, 0.0, bit_inertia);
    let t0 = 1500.0;
    for omega in [0.3, 2.9, 11.0] {
        let s = torsional_steady_state(&m, omega, t0).unwrap();
        let lambda = (Complex64::new(rho_j * omega * omega, -omega * ct) / gj).sqrt();
        let b = -t0 / (gj * lambda * (lambda * l).cos() - bit_inertia * omega * omega * (lambda * l).sin());
        let phi = |x: f64| b * (lambda * x).sin();
        let torque = |x: f64| -gj * lambda * b * (lambda * x).cos();
        let scale = phi(l).norm().max(phi(l / 3.0).norm());
        for x in [0.0, l / 3.0, l] {
            assert!((s.twist_at(x).unwrap().0 - phi(x)).norm() < 1e-10 * scale, "ω = {omega}, x = {x}");
            assert!((s.torque_at(x).unwrap().0 - torque(x)).norm() < 1e-10 * t0.max(torque(0.0).norm()));
        }
        assert!((s.bit_angular_velocity().0 - Complex64::new(0.0, omega) * phi(l)).norm() < 1e-10 * omega * scale);
        assert_eq!(s.surface_angular_velocity().0, Complex64::new(0.0, 0.0));
    }
}

/// ω = 0 under PI control: a step ΔTOB = T₀ is carried unchanged up the
/// string (T = T₀ everywhere), the integral term holds it with
/// φ(0) = −T₀/k_i, and the twist grows by Σ T₀ l/GJ down to the bit.
/// Exact at ω = 0 to rounding: 1e-12.
#[test]
fn static_twist_of_a_bit_torque_step_under_pi() {
    let (upper, lower) = (pipe(2400.0, 0.5), TorsionalSection { polar_moment: 6.0e-5, ..pipe(600.0, 0.5) });
    let compliance = upper.length / upper.torsional_stiffness() + lower.length / lower.torsional_stiffness();
    let (gain_p, gain_i) = (2.0e4, 8.0e3);
    let m = torsional(vec![upper, lower], TopDriveControl::Pi { gain_p, gain_i }, 900.0, 40.0);
    let t0 = 2000.0;
    let s = torsional_steady_state(&m, 0.0, t0).unwrap();
    let top = -t0 / gain_i;
    assert!((s.top.displacement - top).norm() < 1e-12 * top.abs());
    assert!((s.bit.displacement - (top - t0 * compliance)).norm() < 1e-12 * top.abs());
    for x in [0.0, 1000.0, 2400.0, 2900.0, 3000.0] {
        assert!((s.torque_at(x).unwrap().0 - t0).norm() < 1e-12 * t0, "x = {x}");
    }
    assert!((s.motor_torque().0 - t0).norm() < 1e-12 * t0);
}

/// A torque wave reaching the PI top drive reflects with the ratio its
/// impedance gives. In a lossless uniform section φ = A e^{−ikx} + B e^{ikx}
/// (k = ω/c): the upgoing torque wave is −Z_c·iωB, the reflected downgoing
/// one Z_c·iωA, and the top condition T(0) = −iω Z(iω) φ(0) gives
/// T_reflected / T_incident = (Z − Z_c)/(Z + Z_c), Z = J_td s + k_p + k_i/s,
/// Z_c = J√(Gρ). The steady solution's wave split at x = 0 must give that
/// to 1e-10 (a 2×2 split of O(1) numbers). With J_td = 0 and k_i = 0 the
/// ratio (k_p − Z_c)/(k_p + Z_c) is the same at every ω: a torque step
/// reflects with it. Under PI it tends to +1 at high and at low frequency
/// (the inertia, then the integral term, hold the top).
#[test]
fn pi_top_drive_reflects_a_torque_wave_with_its_impedance_ratio() {
    let section = pipe(1500.0, 0.0);
    let (zc, c) = (section.impedance(), section.wave_speed());
    let ratio_of = |m: &TorsionalModel, omega: f64| {
        let s = torsional_steady_state(m, omega, 1000.0).unwrap();
        let iw = Complex64::new(0.0, omega);
        let (phi, torque) = (s.top.displacement, -s.top.force);
        let a = 0.5 * (phi + torque / (iw * zc));
        let b = 0.5 * (phi - torque / (iw * zc));
        -a / b
    };
    let pi = TopDriveControl::Pi { gain_p: 3.0 * zc, gain_i: 40.0 * zc };
    let m = torsional(vec![section.clone()], pi, 2.0 * zc, 30.0);
    for omega in [0.05, 0.7, 3.1, 19.0] {
        let z = m.top_drive.impedance(Complex64::new(0.0, omega)).unwrap();
        let expected = (z - zc) / (z + zc);
        let got = ratio_of(&m, omega);
        assert!((got - expected).norm() < 1e-10, "ω = {omega}: {got} vs {expected}");
    }
    for omega in [1e-4, 1e5] {
        assert!((ratio_of(&m, omega) - 1.0).norm() < 1e-3, "ω = {omega}: {}", ratio_of(&m, omega));
    }
    let _ = c;
    let proportional = torsional(vec![section], TopDriveControl::Pi { gain_p: 0.4 * zc, gain_i: 0.0 }, 0.0, 30.0);
    let step = (0.4 * zc - zc) / (0.4 * zc + zc);
    for omega in [0.2, 1.3, 7.7, 40.0] {
        assert!((ratio_of(&proportional, omega) - step).norm() < 1e-10, "ω = {omega}");
    }
}

/// Stability boundary of one lossless uniform section between two dashpots:
/// a P-only top drive k_p (J_td = 0, k_i = 0) and the bit-torque slope c_b
/// at a bit without inertia. With φ = A e^{−κx} + B e^{κx}, κ = s/c and
/// F = Z_c s (−A e^{−κx} + B e^{κx}) the end conditions F(0) = k_p s φ(0),
/// F(L) = −c_b s φ(L) give
///
///   e^{2sL/c} = ρ_t ρ_b,  ρ_t = (Z_c − k_p)/(Z_c + k_p),  ρ_b = (Z_c − c_b)/(Z_c + c_b),
///
/// so every mode grows at Re s = (c/2L)·ln|ρ_t ρ_b| and, for −Z_c < c_b < 0,
/// steady rotation is stable iff |c_b| < min(k_p, Z_c²/k_p): the boundary
/// is |c_b| = k_p below the matched gain k_p = Z_c and Z_c²/k_p above it.
/// When ρ_t ρ_b > 0 (k_p < Z_c) the frequencies are n·c/(2L) (n = 0: the
/// rigid-body rotation). Growth rates to 1e-9·c/L (Newton's precision); the
/// verdict flips within 0.1 % of the boundary on either side.
///
/// Above the matched gain the continuation from the undamped modes has to
/// pass k_p = Z_c, where the top absorbs every wave and every root leaves
/// to infinite decay: the check says so (an error, not a verdict), and
/// there the closed-form roots s = (c/2L)(ln|ρ_tρ_b| + iπ(2n+1)) are
/// checked to be roots of the damped characteristic function instead
/// (|f| below 1e-9 of its size |Z_c s| nearby).
#[test]
fn stability_boundary_of_a_section_between_two_dashpots() {
    let section = pipe(1000.0, 0.0);
    let (zc, c, l) = (section.impedance(), section.wave_speed(), section.length);
    for gain in [0.4, 2.5] {
        let k_p = gain * zc;
        let boundary = k_p.min(zc * zc / k_p);
        let m = torsional(vec![section.clone()], TopDriveControl::Pi { gain_p: k_p, gain_i: 0.0 }, 0.0, 0.0);
        let rho = |c_b: f64| (zc - k_p) / (zc + k_p) * (zc - c_b) / (zc + c_b);
        let growth = |c_b: f64| c / (2.0 * l) * rho(c_b).abs().ln();
        for fraction in [0.2, 0.9, 0.999, 1.001, 1.3] {
            let c_b = -fraction * boundary;
            assert_eq!(growth(c_b) < 0.0, fraction < 1.0, "the closed form itself");
            if gain > 1.0 {
                assert!(matches!(linear_stability(&m, c_b), Err(AnalyticError::DampedModeNotFound { .. })));
                let field = m.field(c_b);
                for n in 0..4 {
                    let s = Complex64::new(growth(c_b), PI * (2 * n + 1) as f64 * c / (2.0 * l));
                    let omega = -Complex64::i() * s;
                    let residual = field.damped_characteristic(omega, 1.0);
                    assert!(residual.norm() < 1e-9 * zc * s.norm(), "n = {n}: |f| = {}", residual.norm());
                }
                continue;
            }
            let check = linear_stability(&m, c_b).unwrap();
            assert_eq!(check.stable, fraction < 1.0, "k_p = {gain} Z_c, c_b = {fraction} of the boundary: {check:?}");
            assert!(
                (check.growth_rate - growth(c_b)).abs() < 1e-9 * c / l,
                "k_p = {gain} Z_c, c_b = {fraction}: {} vs {}",
                check.growth_rate,
                growth(c_b)
            );
            let harmonic = check.frequency * 2.0 * l / c;
            assert!((harmonic - harmonic.round()).abs() < 1e-8, "{harmonic}");
        }
    }
}

/// The realistic case: top drive held, damped uniform pipe (c_t), bit
/// inertia, bit-torque slope c_b. At the boundary a mode sits on the real ω
/// axis: φ = sinh κx, κ² = (ρJ s² + c_t s)/GJ, s = iω, and the bit's
/// condition GJκ cosh κL + (J_bit s² + c_b s) sinh κL = 0 gives
/// c_b = i(Y − ωJ_bit) with Y = GJκ coth(κL)/ω, real only where
/// Re Y = ωJ_bit; there c_b* = −Im Y. That ω is bisected near the first
/// mode (independently of the transfer matrices, with num-complex's coth),
/// and the check must flip from stable to unstable across c_b* (±0.1 %); at
/// c_b* itself the rightmost mode is at that ω with zero growth (1e-9 of ω:
/// Newton's and the bisection's precision).
#[test]
fn stability_boundary_with_bit_inertia_and_string_damping() {
    let section = pipe(3000.0, 0.03);
    let (gj, rho_j, ct, l) =
        (section.torsional_stiffness(), section.inertia_per_length(), section.damping, section.length);
    let bit_inertia = 0.5 * rho_j * l;
    let m = torsional(vec![section], TopDriveControl::Stiff, 0.0, bit_inertia);
    let y = |omega: f64| {
        let s = Complex64::new(0.0, omega);
        let kappa = ((rho_j * s * s + ct * s) / gj).sqrt();
        gj * kappa / (kappa * l).tanh() / omega
    };
    let first = m.natural_frequencies(1).unwrap()[0].angular_frequency;
    let g = |omega: f64| y(omega).re - omega * bit_inertia;
    let (lo, hi) = (0.8 * first, 1.2 * first);
    assert!((g(lo) > 0.0) != (g(hi) > 0.0), "no boundary frequency bracketed");
    let omega = bisect(g, lo, hi);
    let critical = -y(omega).im;
    assert!(critical < 0.0, "{critical}");
    let below = linear_stability(&m, 0.999 * critical).unwrap();
    let above = linear_stability(&m, 1.001 * critical).unwrap();
    assert!(below.stable && !above.stable, "{below:?}\n{above:?}");
    let at = linear_stability(&m, critical).unwrap();
    assert!((at.angular_frequency - omega).abs() < 1e-9 * omega, "{} vs {omega}", at.angular_frequency);
    assert!(at.growth_rate.abs() < 1e-9 * omega, "{}", at.growth_rate);
}

/// The law's slope is its derivative: against a central difference
/// (h = 1e-4 ω_s: truncation ~h²/6·|T'''| ≈ 2e-9 relative).
#[test]
fn stribeck_slope_is_the_derivative_of_the_law() {
    let law = StribeckLaw {
        wob: 1.2e5,
        bit_radius: 0.1,
        static_friction: 0.8,
        dynamic_friction: 0.5,
        stribeck_velocity: 1.5,
    };
    for omega in [0.5, 2.0, 9.0] {
        let h = 1e-4 * law.stribeck_velocity;
        let difference = (law.torque(omega + h) - law.torque(omega - h)) / (2.0 * h);
        assert!((law.slope(omega) - difference).abs() < 1e-7 * law.slope(omega).abs(), "ω = {omega}");
        assert!(law.slope(omega) < 0.0);
    }
    assert!((law.torque(0.0) - 1.2e5 * 0.1 * 0.8).abs() < 1e-9);
}

/// From the model's sections: G = E/(2(1 + ν)), J from the outer diameter
/// and the bore the steel area leaves, `J = π(OD⁴ − ID⁴)/32`, which must
/// equal the independent `A (OD² + ID²)/8` (since OD² − ID² = 4A/π) to
/// rounding; a missing diameter is an error naming its key.
#[test]
fn torsional_model_from_the_sections() {
    let mut m = model(
        vec![steel("pipe", 2800.0, 3.64e-3, 0.0), steel("collars", 200.0, 1.9e-2, 0.0)],
        rig(0.0, 0.0, 0.0),
        None,
    );
    m.sections[0].outer_diameter = Some(0.127);
    m.sections[0].tool_joint_od = Some(0.165);
    let inputs = TorsionInputs { damping: 0.2, bit_inertia: 25.0, ..TorsionInputs::default() };
    let error = torsional_model(&m, &inputs).unwrap_err().to_string();
    assert!(error.contains("string.sections.1.outer_diameter"), "{error}");
    m.sections[1].outer_diameter = Some(0.2032);
    let t = torsional_model(&m, &inputs).unwrap();
    for (section, axial) in t.sections.iter().zip(&m.sections) {
        let od = if section.name == "pipe" { 0.127 } else { 0.2032 };
        let id2 = od * od - 4.0 * axial.area / PI;
        assert!((section.polar_moment - axial.area * (od * od + id2) / 8.0).abs() < 1e-12 * section.polar_moment);
        assert!((section.shear_modulus - 2.07e11 / 2.6).abs() < 1e-3);
        assert_eq!((section.damping, section.density, section.length), (0.2, axial.density, axial.length));
    }
    assert_eq!(t.bit_inertia, 25.0);
    let g = TorsionInputs { shear_modulus: Some(8.0e10), ..inputs.clone() };
    assert!(torsional_model(&m, &g).unwrap().sections.iter().all(|s| s.shear_modulus == 8.0e10));
    m.sections[0].outer_diameter = Some(0.05);
    assert!(torsional_model(&m, &inputs).unwrap_err().to_string().contains("string.sections.0.outer_diameter"));
}

#[test]
fn invalid_torsional_input_is_an_error() {
    let bad_gain = torsional(vec![pipe(1000.0, 0.0)], TopDriveControl::Pi { gain_p: -1.0, gain_i: 0.0 }, 0.0, 0.0);
    assert!(bad_gain.natural_frequencies(2).unwrap_err().to_string().contains("top_drive.gain_p"));
    let ok = torsional(vec![pipe(1000.0, 0.0)], TopDriveControl::Stiff, 0.0, 0.0);
    assert!(matches!(torsional_steady_state(&ok, f64::NAN, 1.0), Err(AnalyticError::InvalidFrequency { .. })));
    assert!(matches!(linear_stability(&ok, f64::INFINITY), Err(AnalyticError::InvalidModel { .. })));
    assert!(matches!(ok.natural_frequencies(0), Err(AnalyticError::NoModesRequested)));
}
