//! Roots of an analytic characteristic function in the Laplace plane,
//! rightmost first. Newton's method (derivative by a complex central
//! difference) is started from a grid on the imaginary axis and on a line
//! to its right; converged roots are merged and conjugates folded onto
//! Im s ≥ 0 (the functions have real coefficients). The search alone can
//! miss a root far from every start; [`zeros_in_box`] counts the zeros in a
//! rectangle by the argument principle, so a caller can check the list.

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

/// [`laplace_roots`] checked by the argument principle in the right
/// half-plane: the zeros of `f` in `re_floor < Re s < re_max`,
/// `|Im s| < max_frequency` are counted ([`zeros_in_box`]); where the
/// search found fewer there (a root with Im s > 0 stands for its conjugate
/// too), Newton is restarted from a grid over that box (Im spaced `scale/4`,
/// Re in 32 levels) and the new roots merged. A growing root far from the
/// imaginary axis (a long delay's, Re s ~ 1/τ) is what the line starts
/// miss. The count, when the boundary could be resolved, comes back beside
/// the roots so a caller can tell a checked verdict from an unchecked one.
pub fn checked_laplace_roots(
    f: impl Fn(Complex64) -> Complex64,
    scale: f64,
    max_frequency: f64,
    re_max: f64,
) -> (Vec<LaplaceRoot>, Option<RightHalfPlane>) {
    let mut roots = laplace_roots(&f, scale, max_frequency);
    // Just right of the axis: a root on it is marginal, not growing.
    let re_floor = 1e-6 * scale;
    let Some(counted) = zeros_in_box(&f, re_floor, re_max, max_frequency) else { return (roots, None) };
    let found = |roots: &[LaplaceRoot]| {
        roots
            .iter()
            .filter(|r| r.growth_rate > re_floor && r.growth_rate < re_max && r.angular_frequency < max_frequency)
            .map(|r| if r.angular_frequency > 0.0 { 2 } else { 1 })
            .sum::<usize>()
    };
    if found(&roots) < counted {
        let step = 0.25 * scale;
        let rows = (max_frequency / step).ceil() as usize;
        let mut more: Vec<Complex64> =
            roots.iter().map(|r| Complex64::new(r.growth_rate, r.angular_frequency)).collect();
        for j in 0..=rows {
            for level in 1..=32 {
                let start = Complex64::new(re_max * level as f64 / 32.0, j as f64 * step);
                let Some(root) = newton(&f, start, scale.max(max_frequency).max(re_max)) else { continue };
                let root = if root.im < 0.0 { root.conj() } else { root };
                let root = if root.im.abs() < 1e-9 * scale { Complex64::new(root.re, 0.0) } else { root };
                if root.norm() < 1e-6 * scale || root.im > 1.5 * max_frequency {
                    continue;
                }
                if more.iter().all(|r| (r - root).norm() > 1e-7 * (root.norm() + scale)) {
                    more.push(root);
                }
            }
        }
        more.sort_by(|a, b| b.re.total_cmp(&a.re).then(a.im.total_cmp(&b.im)));
        roots = more.into_iter().map(|s| LaplaceRoot { growth_rate: s.re, angular_frequency: s.im }).collect();
    }
    let found = found(&roots);
    (roots, Some(RightHalfPlane { counted, found, re_max }))
}

/// The argument principle's count of growing roots against the search's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RightHalfPlane {
    /// Zeros with 0 < Re s < `re_max`, |Im s| below the search's limit
    /// (conjugates counted), by the argument principle.
    pub counted: usize,
    /// Of those, the ones the search found.
    pub found: usize,
    /// The box's right edge, 1/s.
    pub re_max: f64,
}

/// The number of zeros of `f` (analytic) inside the rectangle
/// `re_lo < Re s < re_hi`, `|Im s| < im_hi`, by the argument principle: the
/// change of `arg f` around the boundary over 2π. Each boundary piece is
/// halved until `arg f` turns by less than π/8 across it (at most 2⁻³⁰ of
/// an edge). `None` when `f` is zero or not finite on the boundary, a piece
/// cannot be resolved, or the winding is not within 0.1 of an integer.
pub fn zeros_in_box(f: impl Fn(Complex64) -> Complex64, re_lo: f64, re_hi: f64, im_hi: f64) -> Option<usize> {
    let corners = [
        Complex64::new(re_lo, -im_hi),
        Complex64::new(re_hi, -im_hi),
        Complex64::new(re_hi, im_hi),
        Complex64::new(re_lo, im_hi),
    ];
    let mut winding = 0.0;
    for k in 0..4 {
        let (a, b) = (corners[k], corners[(k + 1) % 4]);
        // 256 pieces per edge to start; refined where arg f turns fast.
        let pieces = 256;
        let mut fa = f(a);
        for j in 0..pieces {
            let s0 = a + (b - a) * (j as f64 / pieces as f64);
            let s1 = a + (b - a) * ((j + 1) as f64 / pieces as f64);
            let fb = f(s1);
            winding += turn(&f, s0, s1, fa, fb, 0)?;
            fa = fb;
        }
    }
    let count = winding / std::f64::consts::TAU;
    let rounded = count.round();
    ((count - rounded).abs() < 0.1 && rounded >= 0.0).then_some(rounded as usize)
}

/// The change of `arg f` from `a` to `b` (values `fa`, `fb`), halving the
/// piece until each turn is below π/8.
fn turn(
    f: &impl Fn(Complex64) -> Complex64,
    a: Complex64,
    b: Complex64,
    fa: Complex64,
    fb: Complex64,
    depth: u32,
) -> Option<f64> {
    if !(fa.norm().is_finite() && fb.norm().is_finite()) || fa.norm() == 0.0 || fb.norm() == 0.0 {
        return None;
    }
    let step = (fb / fa).arg();
    if step.abs() < std::f64::consts::PI / 8.0 {
        return Some(step);
    }
    if depth >= 30 {
        return None;
    }
    let mid = 0.5 * (a + b);
    let fm = f(mid);
    Some(turn(f, a, mid, fa, fm, depth + 1)? + turn(f, mid, b, fm, fb, depth + 1)?)
}
