//! Natural frequencies and mode shapes of the undamped string with the bit
//! held still (rock surface `s = 0`): rigid bottom `U(L) = 0`, or the shock
//! sub as a spring K to ground at the collar bottom; the rig mass-spring on
//! top.
//!
//! The characteristic function carries `[U, N](0) = [1, k − Mω²]` (the top
//! condition, U(0) = 1) to the bottom and evaluates the bottom condition:
//! `f(ω) = U(L)` (rigid) or `f(ω) = N(L) + K U(L)` (shock sub). Every mode has
//! U(0) ≠ 0 (U(0) = 0 would force N(0) = 0 and the whole solution to vanish),
//! so the roots of f are exactly the natural frequencies. The formulation is
//! **entire** in ω — products and sums of `cos √z`, `sin √z/√z` — so f has no
//! poles and every sign change is a root; the roots are simple (a
//! self-adjoint problem whose solution space at the top is one-dimensional),
//! so every root is a sign change.
//!
//! Roots are bracketed by scanning ω upward with a step of
//! `π·min(a)/L_total / 64` (1/64 of the fixed-free spacing of the slowest
//! material over the whole length), refined by Brent's method to full
//! precision. Two roots closer than one step show no sign change; a local
//! minimum of |f| between three same-signed samples is therefore searched
//! (golden section) for a sign change, which splits such a pair. For `count`
//! modes the scan stops at `count·π·min_j(a_j/l_j)`: fixing U at the top, at
//! every interface and at the collar bottom leaves independent fixed-fixed
//! sections with frequencies `mπ a_j/l_j` and can only raise the spectrum
//! (min-max principle), so at least `count` modes lie below; finding fewer is
//! reported as [`AnalyticError::MissedModes`].
//!
//! The scan, the shapes and that guarantee are written over the wave field
//! (`field.rs`; the argument holds for any end conditions), so the
//! torsional model's modes come from the same lines.

use crate::error::{check_model, AnalyticError};
use crate::field::{Field, WaveSegment};
use crate::roots::{brent, golden_section_minimum};
use crate::transfer::{axial_field, state_at_depth, Damping};
use bitbounce_model::Model;
use std::f64::consts::{PI, TAU};

/// Scan samples per fixed-free spacing `π·min(a)/L_total`.
const SAMPLES_PER_SPACING: f64 = 64.0;
/// Refuse scans longer than this (a band absurdly wide for the string).
const MAX_SCAN_STEPS: usize = 4_000_000;

/// One natural mode of the undamped, bit-held system.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct NaturalMode {
    /// ω, rad/s.
    pub angular_frequency: f64,
    /// f = ω/2π, Hz.
    pub frequency: f64,
    /// Rotary speed at which the bit excites this mode, `60·f/lobes`, RPM.
    pub critical_rpm: f64,
}

/// Critical rotary speed `RPM = 60·f/lobes` for a natural frequency `f` (Hz):
/// the inverse of `ω = lobes · RPM · 2π/60`.
pub fn critical_rpm(frequency_hz: f64, lobes: u32) -> f64 {
    60.0 * frequency_hz / f64::from(lobes)
}

impl NaturalMode {
    pub(crate) fn new(angular_frequency: f64, lobes: u32) -> Self {
        let frequency = angular_frequency / TAU;
        NaturalMode { angular_frequency, frequency, critical_rpm: critical_rpm(frequency, lobes) }
    }

    /// Mode shape `U(x)` at `depths` (m, 0 … L), scaled so that the largest
    /// |U| among these depths is 1 and positive. All zero (e.g. only the
    /// held collar bottom of a rigid string) is returned unscaled.
    pub fn shape(&self, model: &Model, depths: &[f64]) -> Result<Vec<f64>, AnalyticError> {
        check_model(model)?;
        field_shape(&axial_field(model), self.angular_frequency, depths)
    }
}

/// Mode shape `q(x)` of `field` at the natural angular frequency `omega`
/// (rad/s) at `depths` (m, 0 … L), the largest |q| among them scaled to 1.
pub(crate) fn field_shape<S: WaveSegment>(
    field: &Field<'_, S>,
    omega: f64,
    depths: &[f64],
) -> Result<Vec<f64>, AnalyticError> {
    let length = field.length();
    let top = field.unit_top(omega, Damping::Ignored);
    let mut shape = Vec::with_capacity(depths.len());
    for &depth in depths {
        if !(depth >= 0.0 && depth <= length * (1.0 + 1e-9)) {
            return Err(AnalyticError::DepthOutOfRange { depth, length });
        }
        let state = state_at_depth(field.segments, omega, Damping::Ignored, top, depth);
        shape.push(state.displacement.re);
    }
    let peak = shape.iter().copied().fold(0.0, |p: f64, u| if u.abs() > p.abs() { u } else { p });
    if peak != 0.0 {
        shape.iter_mut().for_each(|u| *u /= peak);
    }
    Ok(shape)
}

/// The characteristic function of the undamped, bit-held system (real):
/// `U(L)` (rigid) or `N(L) + K U(L)` (shock sub, N) with `U(0) = 1`.
fn characteristic(model: &Model, omega: f64) -> f64 {
    axial_field(model).characteristic(omega)
}

/// The characteristic function at `omega` (rad/s): zero exactly at the
/// natural frequencies (m for a rigid bottom, N with a shock sub).
pub fn characteristic_function(model: &Model, omega: f64) -> Result<f64, AnalyticError> {
    check_model(model)?;
    if !(omega.is_finite() && omega >= 0.0) {
        return Err(AnalyticError::InvalidFrequency { omega });
    }
    Ok(characteristic(model, omega))
}

/// The lowest `count` natural modes, ascending.
pub fn natural_frequencies(model: &Model, count: usize) -> Result<Vec<NaturalMode>, AnalyticError> {
    check_model(model)?;
    if count == 0 {
        return Err(AnalyticError::NoModesRequested);
    }
    if model.bit.lobes == 0 {
        return Err(AnalyticError::NoLobes);
    }
    let roots = field_natural_frequencies(&axial_field(model), count)?;
    Ok(roots.into_iter().map(|w| NaturalMode::new(w, model.bit.lobes)).collect())
}

/// The lowest `count` natural angular frequencies of `field` (rad/s),
/// ascending, with the min-max guarantee of the module doc.
pub(crate) fn field_natural_frequencies<S: WaveSegment>(
    field: &Field<'_, S>,
    count: usize,
) -> Result<Vec<f64>, AnalyticError> {
    let slowest_section = field.segments.iter().map(|s| s.wave_speed() / s.length()).fold(f64::INFINITY, f64::min);
    let band = count as f64 * PI * slowest_section * (1.0 + 1e-9);
    let roots = scan(field, band, Some(count))?;
    if roots.len() < count {
        return Err(AnalyticError::MissedModes { requested: count, found: roots.len(), max_frequency_hz: band / TAU });
    }
    Ok(roots)
}

/// Every natural mode below `max_frequency_hz` (Hz), ascending; an error if
/// there is none.
pub fn natural_frequencies_below(model: &Model, max_frequency_hz: f64) -> Result<Vec<NaturalMode>, AnalyticError> {
    check_model(model)?;
    if !(max_frequency_hz.is_finite() && max_frequency_hz > 0.0) {
        return Err(AnalyticError::InvalidFrequency { omega: max_frequency_hz * TAU });
    }
    if model.bit.lobes == 0 {
        return Err(AnalyticError::NoLobes);
    }
    let roots = scan(&axial_field(model), max_frequency_hz * TAU, None)?;
    if roots.is_empty() {
        return Err(AnalyticError::NoModesInBand { max_frequency_hz });
    }
    Ok(roots.into_iter().map(|w| NaturalMode::new(w, model.bit.lobes)).collect())
}

/// Roots of the characteristic function in `(0, band]` (rad/s), ascending,
/// stopping once `wanted` are found.
pub(crate) fn scan<S: WaveSegment>(
    field: &Field<'_, S>,
    band: f64,
    wanted: Option<usize>,
) -> Result<Vec<f64>, AnalyticError> {
    let slowest = field.segments.iter().map(|s| s.wave_speed()).fold(f64::INFINITY, f64::min);
    let step = PI * slowest / field.length() / SAMPLES_PER_SPACING;
    let steps = (band / step).ceil();
    if steps.is_nan() || steps > MAX_SCAN_STEPS as f64 {
        return Err(AnalyticError::BandTooWide { max_frequency_hz: band / TAU, limit: MAX_SCAN_STEPS });
    }
    let steps = (steps as usize).max(1);
    let f = |omega: f64| -> Result<f64, AnalyticError> {
        let value = field.characteristic(omega);
        if value.is_finite() {
            Ok(value)
        } else {
            Err(AnalyticError::NonFinite { what: "characteristic function", frequency_hz: omega / TAU })
        }
    };
    let g = |omega: f64| field.characteristic(omega);
    let mut roots = Vec::new();
    let mut before: Option<(f64, f64)> = None;
    let (mut x0, mut f0) = (0.0, f(0.0)?);
    for i in 1..=steps {
        let x1 = band * i as f64 / steps as f64;
        let f1 = f(x1)?;
        if f0 == 0.0 {
            if x0 > 0.0 {
                roots.push(x0);
            }
        } else if f1 != 0.0 && (f0 > 0.0) != (f1 > 0.0) {
            roots.push(brent(g, x0, x1, f0, f1));
        } else if let Some((xb, fb)) = before {
            // Same sign at three samples with |f| dipping in the middle: look
            // for a closely spaced pair of roots.
            let same = (fb > 0.0) == (f0 > 0.0) && (f0 > 0.0) == (f1 > 0.0) && fb != 0.0 && f1 != 0.0;
            if same && f0.abs() < fb.abs() && f0.abs() < f1.abs() {
                let sign = f0.signum();
                let xm = golden_section_minimum(|w| sign * g(w), xb, x1);
                let fm = f(xm)?;
                if fm != 0.0 && (fm > 0.0) != (f0 > 0.0) {
                    roots.push(brent(g, xb, xm, fb, fm));
                    roots.push(brent(g, xm, x1, fm, f1));
                } else if fm == 0.0 {
                    roots.push(xm);
                }
            }
        }
        before = Some((x0, f0));
        (x0, f0) = (x1, f1);
        if wanted.is_some_and(|n| roots.len() >= n) {
            break;
        }
    }
    if f0 == 0.0 && x0 > 0.0 {
        roots.push(x0);
    }
    roots.sort_by(f64::total_cmp);
    roots.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * b.abs());
    if let Some(n) = wanted {
        roots.truncate(n);
    }
    Ok(roots)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_models::{config, model, rig, section, steel};
    use bitbounce_model::{Section, ShockSub};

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

    /// Uniform bar, free top (k = 0, M = 0), fixed bottom: f_n = (2n−1)a/4L.
    /// Roots are refined to full precision; the closed form's rounding is
    /// ~1e-16, so 1e-10 relative leaves room only for a wrong root.
    #[test]
    fn fixed_free_bar() {
        let bar = steel("bar", 1234.0, 4e-3, 50.0);
        let (a, l) = (bar.wave_speed(), bar.length);
        let m = model(vec![bar], rig(0.0, 0.0, 0.0), None);
        let modes = natural_frequencies(&m, 8).unwrap();
        for (n, mode) in modes.iter().enumerate() {
            let expected = (2 * n + 1) as f64 * a / (4.0 * l);
            assert!((mode.frequency - expected).abs() < 1e-10 * expected, "mode {n}: {} vs {expected}", mode.frequency);
            assert!((mode.critical_rpm - 20.0 * expected).abs() < 1e-10 * 20.0 * expected);
        }
        // Mode 1 is cos(πx/2L): 1 at the top, cos(π/4) halfway, 0 at the bottom.
        let shape = modes[0].shape(&m, &[0.0, l / 2.0, l]).unwrap();
        assert!(
            (shape[0] - 1.0).abs() < 1e-12 && (shape[1] - 0.5f64.sqrt()).abs() < 1e-12 && shape[2].abs() < 1e-12,
            "{shape:?}"
        );
    }

    /// Pipe whose mass per length with its tool joints is 1.2 ρA (stiffness
    /// of the body): free top, fixed bottom, f_n = (2n−1)a/4L with
    /// a = √(EA/m′) = √(2.07e11/(1.2·7850)) by hand, not √(E/ρ) (9.5 % off).
    /// 1e-10 relative, as above.
    #[test]
    fn fixed_free_jointed_pipe_follows_its_weight() {
        let area = 4e-3;
        let bar = Section { linear_mass: Some(1.2 * 7850.0 * area), ..steel("pipe", 1234.0, area, 50.0) };
        let a = (2.07e11f64 / (1.2 * 7850.0)).sqrt();
        let m = model(vec![bar], rig(0.0, 0.0, 0.0), None);
        let modes = natural_frequencies(&m, 4).unwrap();
        for (n, mode) in modes.iter().enumerate() {
            let expected = (2 * n + 1) as f64 * a / (4.0 * 1234.0);
            assert!((mode.frequency - expected).abs() < 1e-10 * expected, "mode {n}: {} vs {expected}", mode.frequency);
        }
    }

    /// Uniform bar fixed at the bottom with a mass M on its free top (k = 0):
    /// β tan β = m_bar/M with β = ωL/a, solved here independently by bisection
    /// on β sin β − r cos β in ((n−1)π, (n−½)π). 1e-10 relative, as above.
    #[test]
    fn bar_with_tip_mass() {
        let bar = steel("bar", 800.0, 3e-3, 0.0);
        let (a, l, mass) = (bar.wave_speed(), bar.length, bar.mass());
        for ratio in [0.3, 1.0, 4.0] {
            let m = model(vec![bar.clone()], rig(mass / ratio, 0.0, 0.0), None);
            let modes = natural_frequencies(&m, 6).unwrap();
            for (n, mode) in modes.iter().enumerate() {
                let lo = n as f64 * PI;
                let beta = bisect(|b| b * b.sin() - ratio * b.cos(), lo + 1e-12, lo + 0.5 * PI);
                let expected = beta * a / (TAU * l);
                assert!((mode.frequency - expected).abs() < 1e-10 * expected, "r = {ratio}, mode {n}");
            }
        }
    }

    /// Uniform bar, free top, spring K to ground at the bottom (a shock sub
    /// with the bit held): EA κ tan κL = K, κ = ω/a, by bisection on
    /// EA κ sin κL − K cos κL in ((n−1)π, (n−½)π)/L. 1e-10 relative.
    #[test]
    fn bar_on_a_bottom_spring() {
        let bar = steel("bar", 600.0, 5e-3, 0.0);
        let (a, l, ea) = (bar.wave_speed(), bar.length, bar.axial_stiffness());
        let stiffness = 3e6;
        let m = model(vec![bar], rig(0.0, 0.0, 0.0), Some(ShockSub { stiffness, damping: 0.0 }));
        let modes = natural_frequencies(&m, 5).unwrap();
        for (n, mode) in modes.iter().enumerate() {
            let lo = n as f64 * PI / l;
            let kappa = bisect(|k| ea * k * (k * l).sin() - stiffness * (k * l).cos(), lo + 1e-15, lo + 0.5 * PI / l);
            let expected = kappa * a / TAU;
            assert!((mode.frequency - expected).abs() < 1e-10 * expected, "mode {n}");
        }
    }

    /// Two sections, free top, fixed bottom: matching the impedances
    /// `N/U` seen from above and below the interface gives
    /// `Z₁ tan θ₁ tan θ₂ = Z₂`, θ_j = ω l_j/a_j, Z_j = A_j√(E_jρ_j). Each root
    /// of the continuum solver must satisfy the entire form
    /// `Z₁ sin θ₁ sin θ₂ − Z₂ cos θ₁ cos θ₂ = 0` to rounding (relative to
    /// Z₁ + Z₂, 1e-12), and the roots must be all of them: the entire form is
    /// sampled densely and its sign changes counted.
    #[test]
    fn two_sections_satisfy_the_impedance_condition() {
        let upper = steel("pipe", 700.0, 3.8e-3, 0.0);
        let lower = section("alu", 300.0, 1.1e-2, 7e10, 2800.0, 0.0);
        let (z1, z2) = (upper.impedance(), lower.impedance());
        let (t1, t2) = (upper.travel_time(), lower.travel_time());
        let m = model(vec![upper, lower], rig(0.0, 0.0, 0.0), None);
        let modes = natural_frequencies(&m, 10).unwrap();
        let g = |w: f64| z1 * (w * t1).sin() * (w * t2).sin() - z2 * (w * t1).cos() * (w * t2).cos();
        for mode in &modes {
            assert!(g(mode.angular_frequency).abs() < 1e-12 * (z1 + z2), "{mode:?}");
        }
        let top = modes[9].angular_frequency * (1.0 + 1e-9);
        let changes = (0..=200_000)
            .map(|i| g(top * f64::from(i) / 200_000.0))
            .collect::<Vec<_>>()
            .windows(2)
            .filter(|w| (w[0] > 0.0) != (w[1] > 0.0))
            .count();
        assert_eq!(changes, 10);
    }

    /// Seed Table 1 as printed, no shock sub, 3 lobes: the first critical
    /// speed is near 122 RPM (the seed's resonance is "about 126 RPM"); the
    /// damped top-amplitude peak lies within 0.5 RPM of it (light damping).
    #[test]
    fn seed_as_printed_first_critical_speed() {
        let m = config("seed-table1-no-shock-sub.toml");
        let first = natural_frequencies(&m, 1).unwrap()[0];
        assert!((first.critical_rpm - 122.0).abs() < 1.0, "{first:?}");
        let peak = crate::resonance_peak(&m, 100.0, 140.0, 401).unwrap();
        assert!((peak.rpm - first.critical_rpm).abs() < 0.5, "{peak:?} vs {first:?}");
        println!(
            "seed as printed, rigid: f1 = {:.6} Hz, critical RPM = {:.4}; damped amplitude_top peak at {:.4} RPM, {:.4} m",
            first.frequency, first.critical_rpm, peak.rpm, peak.amplitude_top
        );
    }

    /// Two equal-length sections joined with an area ratio of 10⁻⁶ (free
    /// top, fixed bottom): the thick one is nearly free-free (mπa/l, its
    /// "rigid" mode held by the thin one's spring at ~5e-3 rad/s), the thin
    /// one nearly fixed-fixed (mπa/l), so the spectra pair up and split by
    /// ~√(Z₂/Z₁) = 10⁻³ relative, less than one scan step. Both members of each pair must be
    /// found (the |f| dip search) and agree with the independent Sturm
    /// bisection on a 4000-element mesh to 1e-6 (its O(dx²) error is ~1e-8).
    #[test]
    fn closely_spaced_pair_within_one_scan_step_is_resolved() {
        let big = steel("big", 1000.0, 1e-2, 0.0);
        let small = steel("small", 1000.0, 1e-8, 0.0);
        let a = big.wave_speed();
        let m = model(vec![big, small], rig(0.0, 0.0, 0.0), None);
        let modes = natural_frequencies(&m, 5).unwrap();
        let step = PI * a / 2000.0 / SAMPLES_PER_SPACING;
        let gap = modes[2].angular_frequency - modes[1].angular_frequency;
        assert!(gap < step, "the pair is {gap} apart, the step {step}: the test does not exercise the dip search");
        let discrete = crate::discrete_natural_frequencies(&m, 4000, 5, crate::EigenSolver::Sturm).unwrap();
        for (c, d) in modes.iter().zip(&discrete) {
            assert!((c.frequency - d.frequency).abs() < 1e-6 * c.frequency, "{c:?} vs {d:?}");
        }
    }

    #[test]
    fn no_root_in_band_is_an_error() {
        let m = config("seed-table1.toml");
        let first = natural_frequencies(&m, 1).unwrap()[0].frequency;
        assert_eq!(
            natural_frequencies_below(&m, 0.5 * first),
            Err(AnalyticError::NoModesInBand { max_frequency_hz: 0.5 * first })
        );
        let below = natural_frequencies_below(&m, 20.0).unwrap();
        assert_eq!(below.len(), natural_frequencies(&m, below.len()).unwrap().len());
        assert!(below.iter().all(|mode| mode.frequency < 20.0));
        assert_eq!(natural_frequencies(&m, 0), Err(AnalyticError::NoModesRequested));
        assert!(matches!(natural_frequencies_below(&m, f64::NAN), Err(AnalyticError::InvalidFrequency { .. })));
        let mut no_lobes = m.clone();
        no_lobes.bit.lobes = 0;
        assert_eq!(natural_frequencies(&no_lobes, 2), Err(AnalyticError::NoLobes));
    }
}
