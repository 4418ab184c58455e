//! A hand-written Thomas (tridiagonal `LDLᵀ`) solver: the baseline the faer
//! sparse Cholesky of [`crate::cholesky`] is benchmarked against
//! (`cargo bench --bench implicit`), and an independent check of it in the
//! tests. The steppers do not use it.

use crate::cholesky::{check_entries, FactorizationError};

/// `A = L D Lᵀ` of a symmetric positive definite tridiagonal matrix, with
/// unit lower bidiagonal L (sub-diagonal `l`) and diagonal D (stored inverted).
#[derive(Debug, Clone)]
pub struct Thomas {
    /// `l_i = A[i][i−1] / d_{i−1}` for i ≥ 1 (`l_0 = 0`).
    lower: Vec<f64>,
    /// `1 / d_i`.
    inverse_pivot: Vec<f64>,
}

impl Thomas {
    /// Factors the matrix with this `diagonal` and `off_diagonal`
    /// (`A[i][i+1]`, one entry fewer): `d_0 = a_0`,
    /// `d_i = a_i − A[i][i−1]² / d_{i−1}`.
    pub fn new(diagonal: &[f64], off_diagonal: &[f64]) -> Result<Self, FactorizationError> {
        check_entries(diagonal, off_diagonal)?;
        let n = diagonal.len();
        let mut lower = vec![0.0; n];
        let mut inverse_pivot = vec![0.0; n];
        let mut pivot = diagonal[0];
        for i in 0..n {
            if i > 0 {
                lower[i] = off_diagonal[i - 1] / pivot;
                pivot = diagonal[i] - lower[i] * off_diagonal[i - 1];
            }
            if !pivot.is_finite() || pivot <= 0.0 {
                return Err(FactorizationError::NotPositiveDefinite { index: i });
            }
            inverse_pivot[i] = 1.0 / pivot;
        }
        Ok(Thomas { lower, inverse_pivot })
    }

    /// Solves `A x = rhs` in place: `y_i = r_i − l_i y_{i−1}`, then
    /// `x_i = y_i / d_i − l_{i+1} x_{i+1}`.
    pub fn solve_in_place(&self, rhs: &mut [f64]) {
        let n = rhs.len();
        assert_eq!(n, self.lower.len(), "right-hand side of the wrong length");
        let (lower, inverse_pivot) = (&self.lower[..n], &self.inverse_pivot[..n]);
        for i in 1..n {
            rhs[i] -= lower[i] * rhs[i - 1];
        }
        rhs[n - 1] *= inverse_pivot[n - 1];
        for i in (0..n - 1).rev() {
            rhs[i] = rhs[i] * inverse_pivot[i] - lower[i + 1] * rhs[i + 1];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cholesky::SparseCholesky;

    /// Thomas and faer's sparse Cholesky agree on the implicit scheme's kind
    /// of matrix (mass-dominated diagonal plus a stiffness Laplacian, with a
    /// tiny boundary mass): both backward stable, condition number ~1e4, so
    /// they agree to ~1e-12 relative.
    #[test]
    fn agrees_with_faer() {
        let n = 500;
        let diagonal: Vec<f64> = (0..n).map(|i| if i == 0 { 2.0e3 } else { 1.0 + 2.0e3 + (i % 7) as f64 }).collect();
        let off: Vec<f64> = (0..n - 1).map(|_| -1.0e3).collect();
        let b: Vec<f64> = (0..n).map(|i| (0.01 * i as f64).cos()).collect();
        let (mut x_thomas, mut x_faer) = (b.clone(), b.clone());
        Thomas::new(&diagonal, &off).unwrap().solve_in_place(&mut x_thomas);
        SparseCholesky::new(&diagonal, &off).unwrap().solve_in_place(&mut x_faer);
        let scale = x_faer.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
        for (t, f) in x_thomas.iter().zip(&x_faer) {
            assert!((t - f).abs() <= 1e-12 * scale, "{t} vs {f}");
        }
        assert!(matches!(Thomas::new(&[1.0, 1.0], &[2.0]), Err(FactorizationError::NotPositiveDefinite { index: 1 })));
    }
}
