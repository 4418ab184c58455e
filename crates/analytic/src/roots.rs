//! One-dimensional root finding and minimisation on a bracket: Brent's
//! method (inverse quadratic interpolation safeguarded by bisection) to full
//! double precision, and golden-section search for a local minimum.

/// Brent's method for a root of `f` in `[a, b]`, where `fa = f(a)` and
/// `fb = f(b)` have opposite signs (or one is zero). Converges to within
/// `2ε|x|` (full precision); at most 200 evaluations.
pub(crate) fn brent(mut f: impl FnMut(f64) -> f64, a: f64, b: f64, fa: f64, fb: f64) -> f64 {
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 {
        return b;
    }
    let (mut a, mut b, mut fa, mut fb) = (a, b, fa, fb);
    let (mut c, mut fc) = (b, fb);
    let (mut d, mut e) = (b - a, b - a);
    for _ in 0..200 {
        if (fb > 0.0) == (fc > 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            (a, b, c) = (b, c, b);
            (fa, fb, fc) = (fb, fc, fb);
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + f64::MIN_POSITIVE;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return b;
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q) = if a == c {
                (2.0 * m * s, 1.0 - s)
            } else {
                let q = fa / fc;
                let r = fb / fc;
                (s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0)), (q - 1.0) * (r - 1.0) * (s - 1.0))
            };
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b);
    }
    b
}

/// Golden-section search for a local minimum of `f` on `[a, b]`; 100
/// iterations shrink the bracket by 0.618¹⁰⁰ ≈ 10⁻²¹, i.e. to rounding.
pub(crate) fn golden_section_minimum(mut f: impl FnMut(f64) -> f64, a: f64, b: f64) -> f64 {
    let ratio = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (a, b);
    let mut x1 = b - ratio * (b - a);
    let mut x2 = a + ratio * (b - a);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..100 {
        if f1 <= f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - ratio * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + ratio * (b - a);
            f2 = f(x2);
        }
        if b - a <= 4.0 * f64::EPSILON * a.abs().max(b.abs()) {
            break;
        }
    }
    if f1 <= f2 {
        x1
    } else {
        x2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// cos has a root at π/2; Brent reaches it to 1 ulp-ish (4e-16 relative).
    #[test]
    fn brent_finds_a_root_to_full_precision() {
        let root = brent(f64::cos, 1.0, 2.0, 1f64.cos(), 2f64.cos());
        assert!((root - std::f64::consts::FRAC_PI_2).abs() <= 4e-16 * root);
        // A root at a bracket end is returned as is.
        assert_eq!(brent(|x| x - 1.0, 1.0, 2.0, 0.0, 1.0), 1.0);
    }

    /// A parabola's minimum to √ε-level: a smooth minimum is only defined
    /// to ~√ε relative by function values, so 1e-7.
    #[test]
    fn golden_section_finds_a_minimum() {
        let x = golden_section_minimum(|x| (x - 1.3).powi(2) + 2.0, 0.0, 3.0);
        assert!((x - 1.3).abs() < 1e-7, "{x}");
    }
}
