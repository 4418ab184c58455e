//! The generalized-α method of Chung & Hulbert (1993, "A time integration
//! algorithm for structural dynamics with improved numerical dissipation",
//! J. Appl. Mech. 60, 371–375) for `M ü + C u̇ + K u = F(t)`:
//!
//! ```text
//! M a_{n+1−αm} + C v_{n+1−αf} + K d_{n+1−αf} = F_{n+1−αf},   x_{n+1−α} = (1−α) x_{n+1} + α x_n
//! d_{n+1} = d_n + dt v_n + dt² ((½ − β) a_n + β a_{n+1})
//! v_{n+1} = v_n + dt ((1 − γ) a_n + γ a_{n+1})
//! ```
//!
//! With the parameters of [`GeneralizedAlpha::new`] it is second-order
//! accurate and unconditionally stable for any ρ∞ ∈ [0, 1], the spectral
//! radius its amplification matrix tends to as `ω dt → ∞` (the numerical
//! damping of unresolved modes; the resolved ones are damped only to third
//! order in `ω dt`). ρ∞ = 1 gives αm = αf = ½, γ = ½, β = ¼: the
//! trapezoidal (average-acceleration Newmark) rule, which conserves energy.

/// Why the parameters cannot be formed.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum AlphaError {
    #[error("rho_infinity = {0} is outside [0, 1]")]
    RhoInfinityOutOfRange(f64),
}

/// The four parameters of the method, from ρ∞.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeneralizedAlpha {
    /// ρ∞, spectral radius as `ω dt → ∞`.
    pub rho_infinity: f64,
    /// αm, weight of level n in the inertia term.
    pub alpha_m: f64,
    /// αf, weight of level n in the damping, stiffness and force terms.
    pub alpha_f: f64,
    /// γ, Newmark velocity parameter.
    pub gamma: f64,
    /// β, Newmark displacement parameter.
    pub beta: f64,
}

impl GeneralizedAlpha {
    /// Chung & Hulbert's optimal choice for a given ρ∞: `αm = (2ρ∞ − 1)/(ρ∞ + 1)`,
    /// `αf = ρ∞/(ρ∞ + 1)` (high-frequency dissipation maximal, low-frequency
    /// minimal), `γ = ½ − αm + αf` (second order), `β = ¼ (1 − αm + αf)²`
    /// (unconditional stability). Dimensionless.
    pub fn new(rho_infinity: f64) -> Result<Self, AlphaError> {
        if !(0.0..=1.0).contains(&rho_infinity) {
            return Err(AlphaError::RhoInfinityOutOfRange(rho_infinity));
        }
        let alpha_m = (2.0 * rho_infinity - 1.0) / (rho_infinity + 1.0);
        let alpha_f = rho_infinity / (rho_infinity + 1.0);
        let gamma = 0.5 - alpha_m + alpha_f;
        let beta = 0.25 * (1.0 - alpha_m + alpha_f).powi(2);
        Ok(GeneralizedAlpha { rho_infinity, alpha_m, alpha_f, gamma, beta })
    }

    /// The effective matrix's weights `(μ, η, κ)` of the mass, damping and
    /// stiffness for a step `dt`: `S = μ M + η C + κ K` with
    /// `μ = 1 − αm` (1), `η = (1 − αf) γ dt` (s), `κ = (1 − αf) β dt²` (s²);
    /// `S a_{n+1} = r` is the step's equation for the new acceleration.
    pub fn effective_weights(&self, dt: f64) -> (f64, f64, f64) {
        let c = 1.0 - self.alpha_f;
        (1.0 - self.alpha_m, c * self.gamma * dt, c * self.beta * dt * dt)
    }

    /// The leading relative period elongation of an undamped mode,
    /// `T̃/T − 1 = c (ω dt)² + O((ω dt)⁴)` with `c = 1/12 + (3/8)(αf − αm)²`
    /// (1/12 for the trapezoidal rule, 0.0844 at ρ∞ = 0.9): the method sees
    /// every resolved mode that much slower, so a steady response forced at
    /// ω is, to leading order, the exact one at `ω (1 + c (ω dt)²)`. (The
    /// coefficient is checked against the amplification matrix in the tests.)
    pub fn period_elongation_coefficient(&self) -> f64 {
        1.0 / 12.0 + 0.375 * (self.alpha_f - self.alpha_m).powi(2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One step of the method on the undamped oscillator `ü + ω² u = 0`
    /// (unit mass), state (d, v, a).
    fn step(p: &GeneralizedAlpha, omega: f64, dt: f64, (d, v, a): (f64, f64, f64)) -> (f64, f64, f64) {
        let (mu, _, kappa) = p.effective_weights(dt);
        let c = 1.0 - p.alpha_f;
        let d_pred = d + dt * v + dt * dt * (0.5 - p.beta) * a;
        let rhs = -p.alpha_m * a - omega * omega * (c * d_pred + p.alpha_f * d);
        let a_new = rhs / (mu + kappa * omega * omega);
        (d_pred + p.beta * dt * dt * a_new, v + dt * ((1.0 - p.gamma) * a + p.gamma * a_new), a_new)
    }

    #[test]
    fn trapezoidal_rule_at_rho_one() {
        let p = GeneralizedAlpha::new(1.0).unwrap();
        assert_eq!((p.alpha_m, p.alpha_f, p.gamma, p.beta), (0.5, 0.5, 0.5, 0.25));
        assert!(GeneralizedAlpha::new(1.01).is_err() && GeneralizedAlpha::new(-0.1).is_err());
        assert!(GeneralizedAlpha::new(f64::NAN).is_err());
    }

    /// Spectral radius of the amplification matrix of one step (dt = 1) in
    /// the balanced state (d, v/ω, a/ω²), for `ω dt`.
    fn spectral_radius(p: &GeneralizedAlpha, omega_dt: f64) -> f64 {
        let w = omega_dt;
        let columns: Vec<(f64, f64, f64)> = (0..3)
            .map(|k| {
                let unit = [(1.0, 0.0, 0.0), (0.0, w, 0.0), (0.0, 0.0, w * w)][k];
                let (d, v, a) = step(p, w, 1.0, unit);
                (d, v / w, a / (w * w))
            })
            .collect();
        let matrix = faer::Mat::<f64>::from_fn(3, 3, |i, j| {
            let (d, v, a) = columns[j];
            [d, v, a][i]
        });
        matrix.eigenvalues().unwrap().iter().map(|z| z.re.hypot(z.im)).fold(0.0, f64::max)
    }

    /// Far above the resolved band (ω dt = 10⁶) the spectral radius is ρ∞ to
    /// 2e-4: the eigenvalues at ω dt = ∞ coincide (a defective root), so at
    /// finite ω dt they split like (ω dt)^(−2/3) = 1e-4 (measured: 6.8e-5 at
    /// 10⁶, 1.4e-3 at 10⁴). And the radius never exceeds 1 for ω dt from 10⁻³
    /// to 10⁶ (unconditional stability), to 1e-5: at large ω dt all three
    /// eigenvalues crowd near −ρ∞, and a nearly triple eigenvalue is computed
    /// only to ~ε^(1/3) ≈ 6e-6 (a real instability, e.g. a wrong β, shows as
    /// a radius above 1.01).
    #[test]
    fn spectral_radius_is_rho_infinity_at_high_frequency_and_never_above_one() {
        for rho in [0.0, 0.3, 0.9, 1.0] {
            let p = GeneralizedAlpha::new(rho).unwrap();
            let high = spectral_radius(&p, 1e6);
            assert!((high - rho).abs() < 2e-4, "ρ∞ = {rho}: spectral radius {high} at ω dt = 1e6");
            for k in -30..=60 {
                let omega_dt = 10f64.powf(k as f64 / 10.0);
                let radius = spectral_radius(&p, omega_dt);
                assert!(radius <= 1.0 + 1e-5, "ρ∞ = {rho}: spectral radius {radius} at ω dt = {omega_dt}");
            }
        }
    }

    /// The principal eigenvalue pair's angle θ per step at ω dt = 2π/1000
    /// gives the discrete period `2π/θ`: `(ω dt/θ − 1)/(ω dt)²` is the
    /// elongation coefficient, to 1e-4 relative (the next term is
    /// O((ω dt)²) = 4e-5 of it).
    #[test]
    fn period_elongation_matches_the_amplification_matrix() {
        for rho in [0.0, 0.5, 0.9, 1.0] {
            let p = GeneralizedAlpha::new(rho).unwrap();
            let w = std::f64::consts::TAU / 1000.0;
            let columns: Vec<(f64, f64, f64)> = [(1.0, 0.0, 0.0), (0.0, w, 0.0), (0.0, 0.0, w * w)]
                .iter()
                .map(|&unit| step(&p, w, 1.0, unit))
                .collect();
            let matrix = faer::Mat::<f64>::from_fn(3, 3, |i, j| {
                let (d, v, a) = columns[j];
                [d, v / w, a / (w * w)][i]
            });
            let eigenvalues = matrix.eigenvalues().unwrap();
            let principal = eigenvalues.iter().max_by(|a, b| a.im.abs().total_cmp(&b.im.abs())).unwrap();
            let theta = principal.im.atan2(principal.re).abs();
            let measured = (w / theta - 1.0) / (w * w);
            let c = p.period_elongation_coefficient();
            assert!((measured / c - 1.0).abs() < 1e-4, "ρ∞ = {rho}: amplification matrix {measured}, formula {c}");
        }
    }

    /// Second order: the error of u(T) for `ü + u = 0` over one period falls
    /// by 4 ± 0.3 per halving of dt (ratio of errors at 64 → 128 steps).
    #[test]
    fn second_order_on_the_oscillator() {
        for rho in [0.0, 0.5, 0.9, 1.0] {
            let p = GeneralizedAlpha::new(rho).unwrap();
            let error = |steps: usize| {
                let dt = std::f64::consts::TAU / steps as f64;
                let mut state = (1.0, 0.0, -1.0);
                for _ in 0..steps {
                    state = step(&p, 1.0, dt, state);
                }
                ((state.0 - 1.0).powi(2) + state.1.powi(2)).sqrt()
            };
            let ratio = error(64) / error(128);
            assert!((ratio - 4.0).abs() < 0.3, "ρ∞ = {rho}: error ratio {ratio}");
        }
    }
}
