//! The exact solution of one uniform section in the frequency domain. With
//! `u(x,t) = Im(U(x) e^{iωt})` the section equation `ρA u_tt + c u_t =
//! (EA u_x)_x` (seed eq. 7a/7b) becomes `U'' + λ²U = 0`, and the pair
//! `[U, N]` (`N = EA U'`) is carried across a length `l` by a 2×2 transfer
//! matrix. The matrix is written with the entire functions `cos √z` and
//! `sin √z / √z` of `z = λ²l²`, so it is exact and finite at ω = 0 (the
//! static limit) and never divides by λ. The rig (top) and shock sub
//! (bottom) enter as impedances `N = Z U`.

use crate::field::{End, Field, Lumped, WaveSegment};
use bitbounce_model::{Model, Rig, Section, ShockSub};
use num_complex::Complex64;

/// Whether viscous damping terms are kept: the forced steady state keeps
/// them, the natural frequencies are those of the undamped system.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Damping {
    Included,
    Ignored,
}

/// Complex amplitudes of displacement `U` (m) and axial force `N` (N,
/// tension positive) at one depth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaveState {
    /// `U`, m: `u(t) = Im(U e^{iωt})`.
    pub displacement: Complex64,
    /// `N = EA U'`, N, tension positive: `N(t) = Im(N e^{iωt})`.
    pub force: Complex64,
}

/// The axial field's segments are the model's sections (seed eq. 7a/7b).
impl WaveSegment for Section {
    fn length(&self) -> f64 {
        self.length
    }
    fn stiffness(&self) -> f64 {
        self.axial_stiffness()
    }
    fn inertia(&self) -> f64 {
        self.mass_per_length()
    }
    fn damping(&self) -> f64 {
        self.damping
    }
    fn wave_speed(&self) -> f64 {
        Section::wave_speed(self)
    }
}

/// The field equation `I q_tt + C q_t = (S q_x)_x` in the frequency domain
/// (axial: seed eq. 7a/7b): the squared complex wavenumber
/// `λ² = (Iω² − iωC)/S`, 1/m².
pub(crate) fn wavenumber_squared<S: WaveSegment>(section: &S, omega: f64, damping: Damping) -> Complex64 {
    let c = match damping {
        Damping::Included => section.damping(),
        Damping::Ignored => 0.0,
    };
    let ea = section.stiffness();
    Complex64::new(section.inertia() * omega * omega / ea, -omega * c / ea)
}

/// `(cos √z, sin √z / √z)` for complex `z` (dimensionless); both are entire
/// in `z`, so the branch of `√z` does not matter. Taylor series for
/// `|z| ≤ 10⁻²` (truncation below 3·10⁻¹⁷), the closed form otherwise.
pub(crate) fn cos_sinc(z: Complex64) -> (Complex64, Complex64) {
    if z.norm_sqr() <= 1e-4 {
        let cos = 1.0 - z / 2.0 * (1.0 - z / 12.0 * (1.0 - z / 30.0 * (1.0 - z / 56.0)));
        let sinc = 1.0 - z / 6.0 * (1.0 - z / 20.0 * (1.0 - z / 42.0 * (1.0 - z / 72.0)));
        return (cos, sinc);
    }
    let w = z.sqrt();
    let (sin_re, cos_re) = w.re.sin_cos();
    let (cosh_im, sinh_im) = (w.im.cosh(), w.im.sinh());
    let cos = Complex64::new(cos_re * cosh_im, -sin_re * sinh_im);
    let sin = Complex64::new(sin_re * cosh_im, cos_re * sinh_im);
    (cos, sin / w)
}

/// Section transfer matrix over a length `l` (m) of `section`:
/// `U(l) = U₀ cos λl + N₀ sin(λl)/(Sλ)`, `N(l) = −Sλ U₀ sin λl + N₀ cos λl`,
/// written as `sin(λl)/(Sλ) = l·sinc/S` and `Sλ sin λl = S λ² l·sinc`
/// (S = EA axially, GJ in torsion).
pub(crate) fn propagate<S: WaveSegment>(
    section: &S,
    omega: f64,
    damping: Damping,
    length: f64,
    start: WaveState,
) -> WaveState {
    let ea = section.stiffness();
    let lambda2 = wavenumber_squared(section, omega, damping);
    let (cos, sinc) = cos_sinc(lambda2 * (length * length));
    WaveState {
        displacement: cos * start.displacement + sinc * (length / ea) * start.force,
        force: -(lambda2 * sinc) * (ea * length) * start.displacement + cos * start.force,
    }
}

/// The rig as the axial field's top end: `M ü(0) = N(0) − k u(0) − c_r u̇(0)`,
/// i.e. `N(0) = (k + iωc_r − Mω²) U(0)`.
pub(crate) fn rig_end(rig: &Rig) -> Lumped {
    Lumped { mass: rig.mass, damping: rig.damping, stiffness: rig.stiffness }
}

/// The shock sub as the axial field's bottom end (bit held):
/// `N(L) = −K u(L) − c_s u̇(L)`, a massless spring and dashpot.
pub(crate) fn shock_sub_end(sub: &ShockSub) -> Lumped {
    Lumped { mass: 0.0, damping: sub.damping, stiffness: sub.stiffness }
}

/// The axial field of `model`: its sections, the rig on top, the collar
/// bottom held (rigid, bit on the rock) or on the shock sub.
pub(crate) fn axial_field(model: &Model) -> Field<'_, Section> {
    Field {
        segments: &model.sections,
        top: End::Lumped(rig_end(&model.rig)),
        bottom: model.shock_sub.as_ref().map_or(End::Held, |sub| End::Lumped(shock_sub_end(sub))),
    }
}

/// Top condition `M ü(0) = N(0) − k u(0) − c_r u̇(0)` in the frequency
/// domain: `N(0) = (k + iωc_r − Mω²) U(0)`; returns the impedance, N/m.
pub(crate) fn top_impedance(rig: &Rig, omega: f64, damping: Damping) -> Complex64 {
    rig_end(rig).impedance(omega, damping)
}

/// Shock-sub law `N(L) = −K (u(L) − s) − c_s (u̇(L) − ṡ)` in the frequency
/// domain, `N(L) = −(K + iωc_s)(U(L) − S)`; returns `K + iωc_s`, N/m.
pub(crate) fn shock_sub_impedance(sub: &ShockSub, omega: f64, damping: Damping) -> Complex64 {
    shock_sub_end(sub).impedance(omega, damping)
}

/// Carries `top` (the state at x = 0) down to `depth` (m, clamped to the
/// string) through the sections in order.
pub(crate) fn state_at_depth<S: WaveSegment>(
    sections: &[S],
    omega: f64,
    damping: Damping,
    top: WaveState,
    depth: f64,
) -> WaveState {
    let mut state = top;
    let mut remaining = depth.max(0.0);
    for (i, section) in sections.iter().enumerate() {
        let last = i + 1 == sections.len();
        if remaining < section.length() || last {
            return propagate(section, omega, damping, remaining.min(section.length()), state);
        }
        state = propagate(section, omega, damping, section.length(), state);
        remaining -= section.length();
    }
    state
}

/// Carries `top` through the whole string to the collar bottom.
pub(crate) fn state_at_bottom<S: WaveSegment>(
    sections: &[S],
    omega: f64,
    damping: Damping,
    top: WaveState,
) -> WaveState {
    sections.iter().fold(top, |state, section| propagate(section, omega, damping, section.length(), state))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The series and the closed form agree at the switch-over |z| = 10⁻²
    /// to rounding (3·10⁻¹⁶): no visible seam.
    #[test]
    fn series_matches_closed_form_at_the_seam() {
        for arg in [0.0, 0.7, 1.6, 3.0] {
            // Just inside the series branch, against num-complex's closed form.
            let z = Complex64::from_polar(0.01 * (1.0 - 1e-12), arg);
            let w = z.sqrt();
            let (cos, sinc) = cos_sinc(z);
            assert!((cos - w.cos()).norm() < 3e-16, "{arg}");
            assert!((sinc - w.sin() / w).norm() < 3e-16, "{arg}");
        }
        assert_eq!(cos_sinc(Complex64::new(0.0, 0.0)), (Complex64::new(1.0, 0.0), Complex64::new(1.0, 0.0)));
    }

    /// The transfer matrix has determinant 1 (it conserves the Wronskian):
    /// checked on a damped section to 1e-13 (rounding of O(1) products).
    #[test]
    fn transfer_matrix_is_unimodular() {
        let s = Section {
            name: "pipe".into(),
            length: 300.0,
            area: 3.8e-3,
            youngs_modulus: 2.07e11,
            density: 7850.0,
            damping: 60.0,
            ..Section::default()
        };
        for omega in [0.0, 1e-3, 5.0, 80.0] {
            let ea = s.axial_stiffness();
            let a = propagate(
                &s,
                omega,
                Damping::Included,
                s.length,
                WaveState { displacement: 1.0.into(), force: 0.0.into() },
            );
            let b = propagate(
                &s,
                omega,
                Damping::Included,
                s.length,
                WaveState { displacement: 0.0.into(), force: ea.into() },
            );
            let det = a.displacement * b.force / ea - b.displacement * a.force / ea;
            assert!((det - 1.0).norm() < 1e-13, "ω = {omega}: det = {det}");
        }
    }
}
