//! Roots of an analytic characteristic function in the Laplace plane,
//! rightmost first. Newton's method (derivative by a complex central
//! difference) is started from a grid on the imaginary axis and on a line
//! to its right; converged roots are merged and conjugates folded onto
//! Im s ≥ 0 (the functions have real coefficients). This finds the roots
//! near the band searched, not a certified count: a root far from every
//! start can be missed (an argument-principle count is left to do).

use num_complex::Complex64;

/// One root `s = growth_rate + i angular_frequency` of a characteristic
/// function: a solution `e^{st}` of the linearised motion.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LaplaceRoot {
    /// Re s, 1/s: positive means the motion grows.
    pub growth_rate: f64,
    /// Im s ≥ 0, rad/s.
    pub angular_frequency: f64,
}

/// Newton from `start`; `None` if it does not converge in 80 steps or
/// leaves the box `|s| ≤ 100·scale`.
fn newton(f: &impl Fn(Complex64) -> Complex64, start: Complex64, scale: f64) -> Option<Complex64> {
    let mut s = start;
    for _ in 0..80 {
        let value = f(s);
        // Central difference: error O(h²|f'''|), h = 1e-6 of the scale, so
        // the Newton step is accurate to ~1e-12 relative near a simple root.
        let h = 1e-6 * (s.norm() + scale);
        let derivative = (f(s + h) - f(s - h)) / (2.0 * h);
        let step = value / derivative;
        if !step.re.is_finite() || !step.im.is_finite() {
            return None;
        }
        s -= step;
        if s.norm() > 100.0 * scale {
            return None;
        }
        if step.norm() <= 1e-12 * (s.norm() + scale) {
            return Some(s);
        }
    }
    None
}

/// The distinct roots of `f` found from starts spaced `scale/4` on
/// `Im s ∈ [0, max_frequency]` (rad/s), `Re s ∈ {0, scale/4}`, excluding
/// the trivial root s = 0 (|s| < 1e-6·scale), rightmost first. `scale`
/// (rad/s) is the smallest frequency of interest: the lowest natural
/// frequency or 1/delay.
pub fn laplace_roots(f: impl Fn(Complex64) -> Complex64, scale: f64, max_frequency: f64) -> Vec<LaplaceRoot> {
    let step = 0.25 * scale;
    let starts = (max_frequency / step).ceil() as usize;
    let mut roots: Vec<Complex64> = Vec::new();
    for j in 0..=starts {
        for re in [0.0, step] {
            let start = Complex64::new(re, j as f64 * step);
            let Some(root) = newton(&f, start, scale.max(max_frequency)) else { continue };
            let root = if root.im < 0.0 { root.conj() } else { root };
            let root = if root.im.abs() < 1e-9 * scale { Complex64::new(root.re, 0.0) } else { root };
            if root.norm() < 1e-6 * scale || root.im > 1.5 * max_frequency {
                continue;
            }
            if roots.iter().all(|r| (r - root).norm() > 1e-7 * (root.norm() + scale)) {
                roots.push(root);
            }
        }
    }
    roots.sort_by(|a, b| b.re.total_cmp(&a.re).then(a.im.total_cmp(&b.im)));
    roots.into_iter().map(|s| LaplaceRoot { growth_rate: s.re, angular_frequency: s.im }).collect()
}
