//! The implicit scheme's linear algebra with faer: the symmetric positive
//! definite tridiagonal effective matrix assembled once as a sparse matrix
//! (upper triangle, compressed columns), its symbolic Cholesky analysis done
//! once, the numeric `LDLᵀ` factorisation redone only when the values change
//! (a new step size), and each step's solve in place in workspace allocated
//! up front. faer runs sequentially (`Par::Seq`): sweeps parallelise across
//! runs, and a tridiagonal solve is a recurrence anyway.
//!
//! The elimination order is "from both ends inwards" (node 0, node n−1,
//! node 1, node n−2, …), assembled that way with faer's identity ordering:
//! a tridiagonal matrix factors without fill in it, as in the natural order,
//! but its triangular solves are two independent recurrences, one from each
//! end, interleaved column by column, so the processor overlaps their
//! latencies (a twisted, or "burn at both ends", factorisation); the
//! natural order's single recurrence is latency-bound and about 1.6× slower
//! through faer. `LDLᵀ` rather than `LLᵀ`: one division per unknown and
//! solve instead of two. The right-hand side is reordered into a workspace
//! and back, two copies per solve.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::ldlt::factor::{LdltError, LdltRegularization};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LdltRef, SymbolicCholesky, SymbolicCholeskyRaw,
    SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par, Side};

/// Smallest pivot `D_jj` relative to its diagonal entry `A_jj` that is not
/// rounding noise: about 1000 ε. (The implicit scheme's pivots are at least
/// ~1/(ω_max dt)² of their diagonal, 1e-7 at 1000× the explicit limit.)
pub const SINGULAR_PIVOT: f64 = 1e3 * f64::EPSILON;

/// Why the effective matrix could not be factorised.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FactorizationError {
    #[error("the matrix has no rows")]
    Empty,
    #[error("the diagonal has {diagonal} entries but the off-diagonal {off_diagonal} (expected {expected})")]
    Shape { diagonal: usize, off_diagonal: usize, expected: usize },
    #[error("entry {index} of the {which} is {value:e}, not a finite number")]
    NonFinite { which: &'static str, index: usize, value: f64 },
    #[error("the matrix is not positive definite: the pivot of unknown {index} is not positive")]
    NotPositiveDefinite { index: usize },
    #[error("the matrix is numerically singular: the pivot of unknown {index} is {ratio:.1e} of its diagonal entry (below {limit:.0e})")]
    Singular { index: usize, ratio: f64, limit: f64 },
    #[error("faer: {0}")]
    Faer(String),
}

/// `A = LDLᵀ` of a symmetric positive definite tridiagonal matrix, with faer.
pub struct SparseCholesky {
    /// A's upper triangle in elimination order (see the module docs).
    matrix: SparseColMat<usize, f64>,
    symbolic: SymbolicCholesky<usize>,
    /// Values of the factor (D on the diagonal, L below), in the symbolic layout.
    factor: Vec<f64>,
    /// The right-hand side in elimination order.
    ordered: Vec<f64>,
    /// Scratch for factorisation and solves, allocated once.
    workspace: MemBuffer,
}

impl std::fmt::Debug for SparseCholesky {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SparseCholesky").field("size", &self.size()).field("factor", &self.factor).finish()
    }
}

/// Where unknown `i` of `n` is eliminated: the first half at the even
/// positions from the top, the rest at the odd positions from the bottom.
fn position(i: usize, n: usize) -> usize {
    if 2 * i < n {
        2 * i
    } else {
        2 * (n - 1 - i) + 1
    }
}

impl SparseCholesky {
    /// Assembles the matrix with this `diagonal` (n entries) and
    /// `off_diagonal` (n − 1 entries, `A[i][i+1]`), analyses it and factors it.
    pub fn new(diagonal: &[f64], off_diagonal: &[f64]) -> Result<Self, FactorizationError> {
        let n = diagonal.len();
        check_entries(diagonal, off_diagonal)?;
        // Column c of the upper triangle: the neighbours eliminated before c, then c.
        let mut columns: Vec<Vec<usize>> = vec![Vec::with_capacity(3); n];
        for i in 0..n {
            let c = position(i, n);
            columns[c].push(c);
            for neighbour in [i.wrapping_sub(1), i + 1] {
                if neighbour < n && position(neighbour, n) < c {
                    columns[c].push(position(neighbour, n));
                }
            }
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(2 * n - 1);
        col_ptr.push(0usize);
        for rows in &mut columns {
            rows.sort_unstable();
            row_idx.extend_from_slice(rows);
            col_ptr.push(row_idx.len());
        }
        let structure = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        let values = vec![0.0; structure.row_idx().len()];
        let mut matrix = SparseColMat::new(structure, values);
        write_values(&mut matrix, diagonal, off_diagonal);
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SIMPLICIAL,
            ..Default::default()
        };
        let symbolic = factorize_symbolic_cholesky(matrix.symbolic(), Side::Upper, SymmetricOrdering::Identity, params)
            .map_err(|e| FactorizationError::Faer(format!("{e:?}")))?;
        let scratch = StackReq::any_of(&[
            symbolic.factorize_numeric_ldlt_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        let workspace = MemBuffer::try_new(scratch).map_err(|e| FactorizationError::Faer(format!("{e:?}")))?;
        let factor = vec![0.0; symbolic.len_val()];
        let mut cholesky = SparseCholesky { matrix, symbolic, factor, ordered: vec![0.0; n], workspace };
        cholesky.factorize()?;
        Ok(cholesky)
    }

    /// Number of unknowns.
    pub fn size(&self) -> usize {
        self.symbolic.nrows()
    }

    /// New values in the same structure (a new step size): numeric
    /// factorisation only, the symbolic analysis is kept.
    pub fn refactorize(&mut self, diagonal: &[f64], off_diagonal: &[f64]) -> Result<(), FactorizationError> {
        if diagonal.len() != self.size() {
            return Err(FactorizationError::Shape {
                diagonal: diagonal.len(),
                off_diagonal: off_diagonal.len(),
                expected: self.size(),
            });
        }
        check_entries(diagonal, off_diagonal)?;
        write_values(&mut self.matrix, diagonal, off_diagonal);
        self.factorize()
    }

    fn factorize(&mut self) -> Result<(), FactorizationError> {
        let result = self.symbolic.factorize_numeric_ldlt::<f64>(
            &mut self.factor,
            self.matrix.as_ref(),
            Side::Upper,
            LdltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut self.workspace),
            Default::default(),
        );
        if let Err(LdltError::ZeroPivot { index }) = result {
            return Err(FactorizationError::NotPositiveDefinite { index: self.unknown_at(index.saturating_sub(1)) });
        }
        self.check_pivots()
    }

    /// The unknown eliminated at position `k`.
    fn unknown_at(&self, k: usize) -> usize {
        let n = self.size();
        if k % 2 == 0 {
            k / 2
        } else {
            n - 1 - k / 2
        }
    }

    /// The pivots `D_jj` must be positive (LDLᵀ itself accepts any sign),
    /// and not rounding noise: a singular matrix factors through rounding
    /// into a pivot ~ε of its diagonal; refuse it rather than solve with it.
    fn check_pivots(&self) -> Result<(), FactorizationError> {
        let SymbolicCholeskyRaw::Simplicial(structure) = self.symbolic.raw() else {
            return Err(FactorizationError::Faer("expected a simplicial factorisation".into()));
        };
        let (col_ptr, a_col_ptr, a_values) = (structure.col_ptr(), self.matrix.symbolic().col_ptr(), self.matrix.val());
        for k in 0..self.size() {
            // D is the first entry of each column of the factor; A's diagonal the last of its upper column.
            let pivot = self.factor[col_ptr[k]];
            let ratio = pivot / a_values[a_col_ptr[k + 1] - 1];
            // Also catches NaN.
            if pivot.is_nan() || pivot <= 0.0 {
                return Err(FactorizationError::NotPositiveDefinite { index: self.unknown_at(k) });
            }
            if ratio < SINGULAR_PIVOT {
                return Err(FactorizationError::Singular { index: self.unknown_at(k), ratio, limit: SINGULAR_PIVOT });
            }
        }
        Ok(())
    }

    /// Solves `A x = rhs` in place (`rhs` becomes x). Allocates nothing.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) {
        let n = rhs.len();
        assert_eq!(n, self.size(), "right-hand side of the wrong length");
        let ordered = &mut self.ordered;
        // Pairs (i, n−1−i) go to positions (2i, 2i+1); an odd n leaves the middle last.
        let (top, bottom) = rhs.split_at_mut(n.div_ceil(2));
        for (pair, (t, b)) in ordered.chunks_exact_mut(2).zip(top.iter().zip(bottom.iter().rev())) {
            pair[0] = *t;
            pair[1] = *b;
        }
        if n % 2 == 1 {
            ordered[n - 1] = top[top.len() - 1];
        }
        LdltRef::new(&self.symbolic, &self.factor).solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(ordered, n, 1),
            Par::Seq,
            MemStack::new(&mut self.workspace),
        );
        for (pair, (t, b)) in ordered.chunks_exact(2).zip(top.iter_mut().zip(bottom.iter_mut().rev())) {
            *t = pair[0];
            *b = pair[1];
        }
        if n % 2 == 1 {
            top[top.len() - 1] = ordered[n - 1];
        }
    }
}

/// Writes the diagonal and off-diagonal into the upper triangle in
/// elimination order (each column's rows are sorted).
fn write_values(matrix: &mut SparseColMat<usize, f64>, diagonal: &[f64], off_diagonal: &[f64]) {
    let n = diagonal.len();
    let (structure, values) = matrix.parts_mut();
    let (col_ptr, row_idx) = (structure.col_ptr(), structure.row_idx());
    let mut set = |row: usize, col: usize, value: f64| {
        let range = col_ptr[col]..col_ptr[col + 1];
        if let Some(offset) = row_idx[range.clone()].iter().position(|&r| r == row) {
            values[range.start + offset] = value;
        }
    };
    for i in 0..n {
        set(position(i, n), position(i, n), diagonal[i]);
        if i + 1 < n {
            let (a, b) = (position(i, n), position(i + 1, n));
            set(a.min(b), a.max(b), off_diagonal[i]);
        }
    }
}

/// A tridiagonal matrix the factorisations can take: at least one row, one
/// off-diagonal entry fewer than diagonal ones, every entry finite.
pub(crate) fn check_entries(diagonal: &[f64], off_diagonal: &[f64]) -> Result<(), FactorizationError> {
    let n = diagonal.len();
    if n == 0 {
        return Err(FactorizationError::Empty);
    }
    if off_diagonal.len() != n - 1 {
        return Err(FactorizationError::Shape { diagonal: n, off_diagonal: off_diagonal.len(), expected: n });
    }
    for (which, values) in [("diagonal", diagonal), ("off-diagonal", off_diagonal)] {
        if let Some((index, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(FactorizationError::NonFinite { which, index, value });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `A x` for the tridiagonal matrix.
    fn multiply(diagonal: &[f64], off: &[f64], x: &[f64]) -> Vec<f64> {
        (0..x.len())
            .map(|i| {
                let mut y = diagonal[i] * x[i];
                if i > 0 {
                    y += off[i - 1] * x[i - 1];
                }
                if i + 1 < x.len() {
                    y += off[i] * x[i + 1];
                }
                y
            })
            .collect()
    }

    /// A diagonally dominant SPD matrix, solved and multiplied back: the
    /// residual is rounding, ‖r‖∞ ≤ 1e-12 ‖b‖∞ (condition number < 3 here).
    #[test]
    fn solves_a_tridiagonal_system() {
        for n in [1usize, 2, 3, 17, 1000] {
            let diagonal: Vec<f64> = (0..n).map(|i| 4.0 + (i % 3) as f64).collect();
            let off: Vec<f64> = (0..n.saturating_sub(1)).map(|i| -1.0 - 0.1 * (i % 5) as f64).collect();
            let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin() + 0.5).collect();
            let mut cholesky = SparseCholesky::new(&diagonal, &off).unwrap();
            let mut x = b.clone();
            cholesky.solve_in_place(&mut x);
            let back = multiply(&diagonal, &off, &x);
            let worst = back.iter().zip(&b).map(|(y, b)| (y - b).abs()).fold(0.0, f64::max);
            assert!(worst < 1e-12, "n = {n}: residual {worst:e}");
            // Refactorising with doubled values halves the solution.
            let doubled: Vec<f64> = diagonal.iter().map(|d| 2.0 * d).collect();
            let doubled_off: Vec<f64> = off.iter().map(|d| 2.0 * d).collect();
            cholesky.refactorize(&doubled, &doubled_off).unwrap();
            let mut half = b.clone();
            cholesky.solve_in_place(&mut half);
            for (h, x) in half.iter().zip(&x) {
                assert!((2.0 * h - x).abs() < 1e-12, "n = {n}");
            }
        }
    }

    #[test]
    fn refuses_indefinite_and_non_finite_matrices() {
        // Eigenvalues 1 ± 2: indefinite, the second pivot is 1 − 4 < 0.
        assert_eq!(
            SparseCholesky::new(&[1.0, 1.0], &[2.0]).unwrap_err(),
            FactorizationError::NotPositiveDefinite { index: 1 }
        );
        assert_eq!(SparseCholesky::new(&[0.0], &[]).unwrap_err(), FactorizationError::NotPositiveDefinite { index: 0 });
        assert!(matches!(
            SparseCholesky::new(&[1.0, f64::INFINITY], &[0.0]),
            Err(FactorizationError::NonFinite { which: "diagonal", index: 1, .. })
        ));
        assert!(matches!(SparseCholesky::new(&[1.0, 1.0], &[f64::NAN]), Err(FactorizationError::NonFinite { .. })));
        assert_eq!(SparseCholesky::new(&[], &[]).unwrap_err(), FactorizationError::Empty);
        // A free–free spring chain, singular: its last pivot is rounding noise.
        let n = 50;
        let mut diagonal = vec![2.0; n];
        diagonal[0] = 1.0;
        diagonal[n - 1] = 1.0;
        assert!(matches!(
            SparseCholesky::new(&diagonal, &vec![-1.0; n - 1]),
            Err(FactorizationError::Singular { .. } | FactorizationError::NotPositiveDefinite { .. })
        ));
        assert!(matches!(SparseCholesky::new(&[1.0, 1.0], &[]), Err(FactorizationError::Shape { .. })));
    }
}
