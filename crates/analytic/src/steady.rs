//! The exact damped steady state of the whole string under the rock-surface
//! excitation `s(t) = a0 sin ωt`, any number of sections (Kreisle & Vance's
//! frequency-domain solution, seed eq. 7a/7b with the rig on top and the
//! rigid or shock-sub bottom).
//!
//! Convention: every harmonic quantity is `q(t) = Im(Q e^{iωt})`, so the rock
//! surface is `S = a0` (real) and `q(t) = |Q| sin(ωt + arg Q)`: amplitudes
//! are peak values and phases are leads over the rock motion, rad. The
//! solution satisfying the top condition is one-dimensional, `[U, N](0) =
//! α·[1, Z_top]`; carrying `[1, Z_top]` to the bottom and imposing the bottom
//! condition fixes α. Nothing is allocated: a [`SteadyState`] borrows the
//! model and re-walks the sections when asked for a depth.

use crate::error::{check_model, AnalyticError};
use crate::field::{Field, WaveSegment};
#[cfg(test)]
use crate::transfer::top_impedance;
use crate::transfer::{axial_field, shock_sub_impedance, state_at_bottom, state_at_depth, Damping, WaveState};
use bitbounce_model::Model;
use num_complex::Complex64;
use std::f64::consts::TAU;

/// A harmonic quantity `q(t) = Im(Q e^{iωt})`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Phasor(pub Complex64);

impl Phasor {
    /// Peak value `|Q|`, in the quantity's units.
    pub fn amplitude(self) -> f64 {
        self.0.norm()
    }
    /// Phase lead over the rock motion `a0 sin ωt`, rad in (−π, π].
    pub fn phase(self) -> f64 {
        self.0.arg()
    }
    /// The convention itself: `q(t) = Im(Q e^{iωt})` at time `t` (s) for
    /// angular frequency `omega` (rad/s).
    pub fn value_at(self, omega: f64, t: f64) -> f64 {
        (self.0 * Complex64::cis(omega * t)).im
    }
}

/// Harmonic acceleration `ü = −ω² U`, m/s², of a displacement phasor (m).
fn acceleration(omega: f64, displacement: Complex64) -> Phasor {
    Phasor(-omega * omega * displacement)
}

/// The steady state at one angular frequency.
#[derive(Debug, Clone, Copy)]
pub struct SteadyState<'m> {
    model: &'m Model,
    /// Excitation angular frequency ω, rad/s.
    pub omega: f64,
    /// `U(0)`, `N(0)` at the top of the drill pipe.
    pub top: WaveState,
    /// `U(L)`, `N(L)` at the collar bottom.
    pub collar_bottom: WaveState,
    /// Displacement of the bit, m: bonded, it rides the rock surface, so
    /// this is `S = a0` with or without a shock sub.
    pub bit: Complex64,
}

/// Solves the damped steady state at angular frequency `omega` (rad/s, ≥ 0;
/// 0 gives the static limit). Errors: an invalid model or frequency, an
/// undamped system exactly at resonance, or overflow.
pub fn steady_state(model: &Model, omega: f64) -> Result<SteadyState<'_>, AnalyticError> {
    check_model(model)?;
    if !(omega.is_finite() && omega >= 0.0) {
        return Err(AnalyticError::InvalidFrequency { omega });
    }
    let field = axial_field(model);
    let rock = Complex64::new(model.bit.amplitude, 0.0);
    // Bottom condition: U(L) = S (rigid), or N(L) = −Z_s (U(L) − S)  ⇔
    // N(L) + Z_s U(L) = Z_s S (shock sub).
    let forcing = match &model.shock_sub {
        None => rock,
        Some(sub) => shock_sub_impedance(sub, omega, Damping::Included) * rock,
    };
    let (top, collar_bottom) = field_steady(&field, omega, forcing)?;
    Ok(SteadyState { model, omega, top, collar_bottom, bit: rock })
}

/// The damped steady state of `field` at `omega` (rad/s) whose bottom
/// condition is forced: `q(L) = forcing` (held end) or `F(L) + Z q(L) =
/// forcing` (lumped end). Returns the states at the top and the bottom.
/// Errors: an undamped field exactly at resonance, or overflow.
pub(crate) fn field_steady<S: WaveSegment>(
    field: &Field<'_, S>,
    omega: f64,
    forcing: Complex64,
) -> Result<(WaveState, WaveState), AnalyticError> {
    let frequency_hz = omega / TAU;
    let damping = Damping::Included;
    let unit_top = field.unit_top(omega, damping);
    let unit_bottom = state_at_bottom(field.segments, omega, damping, unit_top);
    let denominator = field.bottom_residual(unit_bottom, omega, damping);
    if !(denominator.re.is_finite() && denominator.im.is_finite()) {
        return Err(AnalyticError::NonFinite { what: "transfer through the string", frequency_hz });
    }
    if denominator == Complex64::new(0.0, 0.0) {
        return Err(AnalyticError::Resonance { frequency_hz });
    }
    let alpha = forcing / denominator;
    let scale = |s: WaveState| WaveState { displacement: alpha * s.displacement, force: alpha * s.force };
    let (top, bottom) = (scale(unit_top), scale(unit_bottom));
    let finite = |c: Complex64| c.re.is_finite() && c.im.is_finite();
    if ![top.displacement, top.force, bottom.displacement, bottom.force].into_iter().all(finite) {
        return Err(AnalyticError::NonFinite { what: "steady state", frequency_hz });
    }
    Ok((top, bottom))
}

impl SteadyState<'_> {
    /// Excitation frequency, Hz.
    pub fn frequency(&self) -> f64 {
        self.omega / TAU
    }

    /// `U` and `N` at `depth` (m below the top of the pipe, 0 … L; a
    /// rounding excess of 10⁻⁹·L past the collar bottom is accepted).
    pub fn state_at(&self, depth: f64) -> Result<WaveState, AnalyticError> {
        let length = self.model.string_length();
        if !(depth >= 0.0 && depth <= length * (1.0 + 1e-9)) {
            return Err(AnalyticError::DepthOutOfRange { depth, length });
        }
        Ok(state_at_depth(&self.model.sections, self.omega, Damping::Included, self.top, depth))
    }

    /// Displacement phasor `U(x)`, m, at `depth` (m).
    pub fn displacement_at(&self, depth: f64) -> Result<Phasor, AnalyticError> {
        Ok(Phasor(self.state_at(depth)?.displacement))
    }

    /// Axial-force phasor `N(x)`, N (tension positive), at `depth` (m).
    pub fn force_at(&self, depth: f64) -> Result<Phasor, AnalyticError> {
        Ok(Phasor(self.state_at(depth)?.force))
    }

    /// Peak displacement of the top of the pipe `|U(0)|`, m.
    pub fn amplitude_top(&self) -> f64 {
        self.top.displacement.norm()
    }

    /// Phase lead of the top over the rock motion, rad.
    pub fn phase_top(&self) -> f64 {
        self.top.displacement.arg()
    }

    /// Peak displacement of the collar bottom `|U(L)|`, m.
    pub fn amplitude_collar_bottom(&self) -> f64 {
        self.collar_bottom.displacement.norm()
    }

    /// Phase lead of the collar bottom over the rock motion, rad.
    pub fn phase_collar_bottom(&self) -> f64 {
        self.collar_bottom.displacement.arg()
    }

    /// Acceleration of the top `−ω² U(0)`, m/s².
    pub fn acceleration_top(&self) -> Phasor {
        acceleration(self.omega, self.top.displacement)
    }

    /// Acceleration of the collar bottom `−ω² U(L)`, m/s².
    pub fn acceleration_collar_bottom(&self) -> Phasor {
        acceleration(self.omega, self.collar_bottom.displacement)
    }

    /// Seed eq. 10, dynamic part: `wob(t) − WOB0 = −N(L,t)`, N (compression
    /// positive).
    pub fn wob(&self) -> Phasor {
        Phasor(-self.collar_bottom.force)
    }

    /// Dynamic deadline hook load `hook_load(t) − HL0 = k u(0) + c_r u̇(0)`,
    /// i.e. `(k + iωc_r) U(0)`, N.
    pub fn hook_load(&self) -> Phasor {
        let rig = &self.model.rig;
        Phasor(Complex64::new(rig.stiffness, self.omega * rig.damping) * self.top.displacement)
    }

    /// Seed eq. 9, dynamic part: `hook_load_scenario1 − HL0 = N(L)`, N.
    pub fn hook_load_scenario1(&self) -> Phasor {
        Phasor(self.collar_bottom.force)
    }

    /// Seed eq. 11, dynamic part: `hook_load_scenario2 − HL0 = N(L) + N(0)`, N.
    pub fn hook_load_scenario2(&self) -> Phasor {
        Phasor(self.collar_bottom.force + self.top.force)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_models::{config, dot, model, rig, section, steel, three_materials, two_section_waves};
    use bitbounce_mesh::Mesh;
    use bitbounce_model::ShockSub;
    use nalgebra::{DMatrix, DVector};

    /// Series spring rate of the string `1/k_s = Σ l/(EA)`, N/m.
    fn string_spring(model: &Model) -> f64 {
        1.0 / model.sections.iter().map(|s| s.length / s.axial_stiffness()).sum::<f64>()
    }

    /// Rigid bottom, ω → 0: the string and the rig spring are springs in
    /// series, U(0) = a0·k_s/(k_s + k), and N is uniform, N = k U(0). At ω = 0
    /// exactly the transfer matrices are exact to rounding (1e-12 allowed);
    /// at ω = 1e-6 rad/s the leading correction is the damping one,
    /// O(ω·Σc·l/k) ≈ 1.4e-9 relative for the seed, so 1e-8 there.
    #[test]
    fn quasi_static_limit_rigid_bottom() {
        let m = config("seed-table1-no-shock-sub.toml");
        let (ks, k, a0) = (string_spring(&m), m.rig.stiffness, m.bit.amplitude);
        let expected = a0 * ks / (ks + k);
        for (omega, tol) in [(0.0, 1e-12), (1e-6, 1e-8)] {
            let s = steady_state(&m, omega).unwrap();
            assert!((s.top.displacement - expected).norm() < tol * expected, "ω = {omega}: {:?}", s.top);
            assert!((s.top.force - k * expected).norm() < tol * k * expected);
            assert!((s.collar_bottom.force - s.top.force).norm() < tol * k * expected);
            assert!((s.collar_bottom.displacement - a0).norm() < 1e-15);
        }
    }

    /// Shock sub, ω → 0: U(0) = a0·(1/k)/(1/K + Σl/(EA) + 1/k), same
    /// tolerances and reasoning as the rigid case.
    #[test]
    fn quasi_static_limit_shock_sub() {
        let m = config("seed-table1.toml");
        let big_k = m.shock_sub.as_ref().unwrap().stiffness;
        let (ks, k, a0) = (string_spring(&m), m.rig.stiffness, m.bit.amplitude);
        let expected = a0 * (1.0 / k) / (1.0 / big_k + 1.0 / ks + 1.0 / k);
        for (omega, tol) in [(0.0, 1e-12), (1e-6, 1e-8)] {
            let s = steady_state(&m, omega).unwrap();
            assert!((s.top.displacement - expected).norm() < tol * expected, "ω = {omega}: {:?}", s.top);
            assert!((s.collar_bottom.force + big_k * (s.collar_bottom.displacement - a0)).norm() < tol * k * expected);
        }
    }

    /// Two damped sections with rig damping and a damped shock sub (and the
    /// same string with a rigid bottom) against an independent solution: the
    /// standing-wave form `U_j = A_j cos λ_j ξ + B_j sin λ_j ξ` in each
    /// section, the top impedance, interface continuity of U and N and the
    /// bottom condition as a 4×4 complex system solved by LU. Agreement to
    /// 1e-10 of the largest value (the 4×4 system is well conditioned away
    /// from resonance; rounding is ~1e-14).
    #[test]
    fn two_sections_match_a_direct_solve_of_the_interface_conditions() {
        let sub = ShockSub { stiffness: 7.0e6, damping: 3.0e3 };
        for shock_sub in [None, Some(sub)] {
            let m = model(
                vec![steel("pipe", 900.0, 3.8e-3, 80.0), steel("collars", 150.0, 1.9e-2, 120.0)],
                rig(5000.0, 1.1e7, 4.0e3),
                shock_sub,
            );
            for omega in [0.3, 17.0, 41.0, 95.0] {
                let s = steady_state(&m, omega).unwrap();
                let waves = two_section_waves(&m, omega);
                let (zero, a0) = (Complex64::new(0.0, 0.0), Complex64::new(m.bit.amplitude, 0.0));
                let (u_l, n_l) = (waves.bottom_displacement, waves.bottom_force);
                let mut rows = waves.interface_rows.to_vec();
                // Bottom: U2(l2) = a0 (rigid) or N2(l2) + Z_s U2(l2) = Z_s a0.
                let (bottom_row, rhs_bottom) = match &m.shock_sub {
                    None => (u_l, a0),
                    Some(sub) => {
                        let zs = Complex64::new(sub.stiffness, omega * sub.damping);
                        (std::array::from_fn(|j| n_l[j] + zs * u_l[j]), zs * a0)
                    }
                };
                rows.push(bottom_row);
                let a = DMatrix::from_fn(4, 4, |i, j| rows[i][j]);
                let b = DVector::from_vec(vec![zero, zero, zero, rhs_bottom]);
                let x = a.lu().solve(&b).unwrap();
                let x = x.as_slice();
                let u_top = x[0];
                let (n_bottom, u_bottom) = (dot(&n_l, x), dot(&u_l, x));
                let l1 = waves.lambda_pipe;
                let u_mid = x[0] * (l1 * 450.0).cos() + x[1] * (l1 * 450.0).sin();
                let scale_u = u_top.norm().max(u_bottom.norm());
                assert!((s.top.displacement - u_top).norm() < 1e-10 * scale_u, "ω = {omega}");
                assert!((s.collar_bottom.displacement - u_bottom).norm() < 1e-10 * scale_u, "ω = {omega}");
                assert!((s.displacement_at(450.0).unwrap().0 - u_mid).norm() < 1e-10 * scale_u, "ω = {omega}");
                assert!((s.collar_bottom.force - n_bottom).norm() < 1e-10 * n_bottom.norm().max(1.0), "ω = {omega}");
            }
        }
    }

    /// Complex amplitude U(0) of the damped mesh (lumped mass and damping,
    /// element springs, rig at node 0) solved directly in the frequency
    /// domain, `(K + iωC − ω²M) U = F`, by the Thomas algorithm.
    fn mesh_top_displacement(model: &Model, elements: usize, omega: f64) -> Complex64 {
        let mesh = Mesh::new(&model.sections, elements).unwrap();
        let a0 = Complex64::new(model.bit.amplitude, 0.0);
        let n = mesh.nodes();
        let free = if model.shock_sub.is_some() { n } else { n - 1 };
        let ke = &mesh.element_stiffness;
        let mut diag: Vec<Complex64> = (0..free)
            .map(|i| {
                let springs = if i > 0 { ke[i - 1] } else { 0.0 } + if i < n - 1 { ke[i] } else { 0.0 };
                Complex64::new(springs - omega * omega * mesh.node_mass[i], omega * mesh.node_damping[i])
            })
            .collect();
        diag[0] += top_impedance(&model.rig, omega, Damping::Included);
        let mut rhs = vec![Complex64::new(0.0, 0.0); free];
        match &model.shock_sub {
            None => rhs[free - 1] = ke[free - 1] * a0,
            Some(sub) => {
                let z = shock_sub_impedance(sub, omega, Damping::Included);
                diag[free - 1] += z;
                rhs[free - 1] = z * a0;
            }
        }
        // Forward elimination with off-diagonals −ke[i], then back substitution.
        for i in 1..free {
            let w = -ke[i - 1] / diag[i - 1];
            diag[i] -= w * -ke[i - 1];
            let carried = w * rhs[i - 1];
            rhs[i] -= carried;
        }
        let mut u = rhs[free - 1] / diag[free - 1];
        for i in (0..free - 1).rev() {
            u = (rhs[i] + ke[i] * u) / diag[i];
        }
        u
    }

    /// Three materials (steel, aluminium, steel collars), damped, both
    /// bottoms: the damped mesh solved in the frequency domain converges to
    /// the exact U(0) at order 2 (observed order 2 ± 0.1 between 1000 and
    /// 2000 elements) and is within 1e-4 at 2000 elements.
    #[test]
    fn three_materials_damped_mesh_converges_to_the_exact_steady_state() {
        for shock_sub in [None, Some(ShockSub { stiffness: 5e6, damping: 1e3 })] {
            let m = three_materials(shock_sub);
            for omega in [8.0, 23.0] {
                let exact = steady_state(&m, omega).unwrap().top.displacement;
                let error = |n| (mesh_top_displacement(&m, n, omega) - exact).norm() / exact.norm();
                let (coarse, fine) = (error(1000), error(2000));
                let order = (coarse / fine).log2();
                assert!(fine < 1e-4, "ω = {omega}: {fine}");
                assert!((order - 2.0).abs() < 0.1, "ω = {omega}: order {order} ({coarse}, {fine})");
            }
        }
    }

    #[test]
    fn depth_queries_meet_the_ends_and_reject_outside_depths() {
        let m = three_materials(None);
        let s = steady_state(&m, 12.0).unwrap();
        let l = m.string_length();
        assert_eq!(s.state_at(0.0).unwrap(), s.top);
        let bottom = s.state_at(l).unwrap();
        assert!((bottom.displacement - s.collar_bottom.displacement).norm() < 1e-15 * s.amplitude_top().max(1.0));
        assert!(matches!(s.state_at(-1.0), Err(AnalyticError::DepthOutOfRange { .. })));
        assert!(matches!(s.state_at(l + 1.0), Err(AnalyticError::DepthOutOfRange { .. })));
        assert!(matches!(s.state_at(f64::NAN), Err(AnalyticError::DepthOutOfRange { .. })));
        // Continuity of U and N across the aluminium/collar interface (exact
        // to rounding, 1e-12 of the local scale).
        let interface = m.sections[0].length + m.sections[1].length;
        let above = s.state_at(interface * (1.0 - 1e-15)).unwrap();
        let at = s.state_at(interface).unwrap();
        assert!((above.force - at.force).norm() < 1e-12 * at.force.norm());
        assert!((above.displacement - at.displacement).norm() < 1e-12 * at.displacement.norm());
    }

    /// Phasor convention: `q(t) = Im(Q e^{iωt})`, the rock surface `a0 sin ωt`.
    #[test]
    fn phasor_convention_gives_the_rock_motion() {
        let m = config("seed-table1.toml");
        let s = steady_state(&m, 10.0).unwrap();
        let rock = Phasor(s.bit);
        for t in [0.0, 0.05, 0.13] {
            assert!((rock.value_at(10.0, t) - m.bit.amplitude * (10.0 * t).sin()).abs() < 1e-15);
        }
        assert_eq!(rock.phase(), 0.0);
        assert!(
            (s.acceleration_top().amplitude() - 100.0 * s.amplitude_top()).abs() < 1e-12 * s.amplitude_top() * 100.0
        );
    }

    #[test]
    fn invalid_input_is_an_error_not_a_nan() {
        let m = config("seed-table1.toml");
        for omega in [-1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(steady_state(&m, omega), Err(AnalyticError::InvalidFrequency { .. })));
        }
        let mut empty = m.clone();
        empty.sections.clear();
        assert!(matches!(steady_state(&empty, 1.0), Err(AnalyticError::InvalidModel { .. })));
        let mut broken = m.clone();
        broken.sections[0].length = f64::NAN;
        assert!(matches!(steady_state(&broken, 1.0), Err(AnalyticError::InvalidModel { .. })));
        // Absurd damping: cosh overflows; reported, not returned as inf/NaN.
        let overdamped = model(vec![section("tar", 5000.0, 1e-3, 1e9, 8000.0, 1e12)], rig(0.0, 0.0, 0.0), None);
        assert!(matches!(steady_state(&overdamped, 50.0), Err(AnalyticError::NonFinite { .. })));
    }
}
