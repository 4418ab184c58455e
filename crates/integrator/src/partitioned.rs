//! A partitioned `LDLᵀ` solver for the implicit scheme's symmetric positive
//! definite tridiagonal effective matrix: the per-step solve.
//!
//! A tridiagonal solve is a recurrence: each unknown waits for the one
//! before it, so one substitution sweep runs at one fused multiply-add
//! *latency* per unknown (about 4 cycles), whatever the processor's width —
//! faer's sparse solve ([`crate::cholesky`]) and the [`crate::Thomas`]
//! baseline both sit there. Cutting the unknowns into P blocks by P − 1
//! single separator unknowns makes P independent recurrences, swept
//! together row by row so their latencies overlap:
//!
//! 1. each block's own `LDLᵀ` substitution (its rows only), all blocks at once;
//! 2. the separators: their Schur complement `Σ = A_ss − A_sI A_I⁻¹ A_Is` is
//!    tridiagonal and positive definite (a Schur complement of one), P − 1
//!    unknowns, factored once with the matrix;
//! 3. each block's rows corrected by its two spikes `A_I⁻¹ A_Is` (computed
//!    once) times the separators' values: a multiply-add per spike entry,
//!    contiguous, vectorised, and only where the spike has not decayed to
//!    nothing (at large steps a spike falls by e every ~Courant rows).
//!
//! Exact (no iteration), backward stable like `LDLᵀ` itself: agrees with
//! faer and Thomas to rounding (tests below). Everything is computed once
//! per matrix; a solve allocates nothing.

use crate::cholesky::{check_entries, FactorizationError, SINGULAR_PIVOT};

/// Blocks of a partitioned matrix: enough independent recurrences to cover
/// a multiply-add's latency on a core that issues two a cycle. (Smaller
/// matrices take one block, a plain `LDLᵀ` solve.)
const BLOCKS: usize = 8;

/// Spike entries below this fraction of the spike's largest are left out
/// of the correction: 2⁻⁶⁰, far below the rounding of the solution's
/// largest entries (a row whose own value is that small may lose relative
/// digits; its absolute error stays below 2⁻⁶⁰ of the separator's value).
const SPIKE_CUTOFF: f64 = 8.673617379884035e-19;

/// Fewest rows a block is worth (below this the separators' work dominates).
const MIN_BLOCK_ROWS: usize = 32;

/// `A = LDLᵀ` by blocks and separators, with the spikes and the separators'
/// factored Schur complement.
#[derive(Debug, Clone)]
pub struct PartitionedLdlt {
    n: usize,
    /// P blocks; block k starts at `k·stride`, is `rows` long (the last
    /// `last_rows`, at least one more), and separator k sits at
    /// `k·stride + rows` between blocks k and k+1.
    blocks: usize,
    rows: usize,
    stride: usize,
    last_rows: usize,
    /// Block-local factor: `l_i` (0 on each block's first row and on the
    /// separators, so sweeps may run across them) and `1/d_i`.
    lower: Vec<f64>,
    inverse_pivot: Vec<f64>,
    /// The same by row across the blocks, `[i][k]` = row i of block k (rows
    /// `0..=rows` of `lower`, `0..rows` of `1/d`), for the side-by-side sweeps.
    lower_by_row: Vec<[f64; BLOCKS]>,
    inverse_pivot_by_row: Vec<[f64; BLOCKS]>,
    /// `A_I⁻¹ A_Is` for the separator before and after each block's rows.
    left_spike: Vec<f64>,
    right_spike: Vec<f64>,
    /// Per block, where its spikes have decayed below [`SPIKE_CUTOFF`]: the
    /// left spike acts on rows `start..left_end`, the right on
    /// `right_start..end` (at steps well above the wave limit a spike decays
    /// by e every ~Courant rows, so a long block's middle needs no correction).
    spike_reach: Vec<(usize, usize)>,
    /// `A[i][i+1]`.
    off_diagonal: Vec<f64>,
    /// The separators' Schur complement: `l` and `1/d`, and a workspace.
    separator_lower: Vec<f64>,
    separator_inverse_pivot: Vec<f64>,
    separator_values: Vec<f64>,
}

impl PartitionedLdlt {
    /// Factors the SPD tridiagonal matrix with `diagonal` and `off_diagonal`
    /// (`A[i][i+1]`), refusing it as faer's factorisation does: a pivot that
    /// is not positive, or below [`SINGULAR_PIVOT`] of its diagonal entry.
    pub fn new(diagonal: &[f64], off_diagonal: &[f64]) -> Result<Self, FactorizationError> {
        check_entries(diagonal, off_diagonal)?;
        let n = diagonal.len();
        // P blocks of `rows`, the last with at least one more (so no sweep runs past the end).
        let blocks = if n >= BLOCKS * MIN_BLOCK_ROWS { BLOCKS } else { 1 };
        let rows = (n - (blocks - 1) - 1) / blocks;
        let stride = rows + 1;
        let last_rows = n - (blocks - 1) * stride;
        let mut solver = PartitionedLdlt {
            n,
            blocks,
            rows,
            stride,
            last_rows,
            lower: vec![0.0; n],
            inverse_pivot: vec![0.0; n],
            lower_by_row: vec![],
            inverse_pivot_by_row: vec![],
            left_spike: vec![0.0; n],
            right_spike: vec![0.0; n],
            spike_reach: vec![],
            off_diagonal: off_diagonal.to_vec(),
            separator_lower: vec![0.0; blocks - 1],
            separator_inverse_pivot: vec![0.0; blocks - 1],
            separator_values: vec![0.0; blocks - 1],
        };
        solver.factor_blocks(diagonal)?;
        if blocks == BLOCKS {
            let by_row = |values: &[f64], count: usize| -> Vec<[f64; BLOCKS]> {
                (0..count).map(|i| std::array::from_fn(|k| values[k * stride + i])).collect()
            };
            solver.lower_by_row = by_row(&solver.lower, rows + 1);
            solver.inverse_pivot_by_row = by_row(&solver.inverse_pivot, rows);
        }
        solver.compute_spikes();
        solver.factor_separators(diagonal)?;
        Ok(solver)
    }

    pub fn size(&self) -> usize {
        self.n
    }

    /// Rows `start..end` of block k.
    fn block(&self, k: usize) -> (usize, usize) {
        let start = k * self.stride;
        (start, start + if k + 1 == self.blocks { self.last_rows } else { self.rows })
    }

    /// Each block's `LDLᵀ` on its own rows.
    fn factor_blocks(&mut self, diagonal: &[f64]) -> Result<(), FactorizationError> {
        for k in 0..self.blocks {
            let (start, end) = self.block(k);
            let mut pivot = diagonal[start];
            for (i, &entry) in diagonal.iter().enumerate().take(end).skip(start) {
                if i > start {
                    let coupling = self.off_diagonal[i - 1];
                    self.lower[i] = coupling / pivot;
                    pivot = entry - self.lower[i] * coupling;
                }
                check_pivot(pivot, entry, i)?;
                self.inverse_pivot[i] = 1.0 / pivot;
            }
        }
        Ok(())
    }

    /// Block-local substitution of rows `start..end` of `x` in place.
    fn block_solve(&self, x: &mut [f64], start: usize, end: usize) {
        for i in start + 1..end {
            x[i] -= self.lower[i] * x[i - 1];
        }
        x[end - 1] *= self.inverse_pivot[end - 1];
        for i in (start..end - 1).rev() {
            x[i] = x[i] * self.inverse_pivot[i] - self.lower[i + 1] * x[i + 1];
        }
    }

    /// The spikes: `A_I⁻¹` of the coupling to the separator before (first
    /// row) and after (last row) each block.
    fn compute_spikes(&mut self) {
        let (mut left, mut right) = (std::mem::take(&mut self.left_spike), std::mem::take(&mut self.right_spike));
        for k in 0..self.blocks {
            let (start, end) = self.block(k);
            if k > 0 {
                left[start] = self.off_diagonal[start - 1];
                self.block_solve(&mut left, start, end);
            }
            if k + 1 < self.blocks {
                right[end - 1] = self.off_diagonal[end - 1];
                self.block_solve(&mut right, start, end);
            }
        }
        self.spike_reach = (0..self.blocks)
            .map(|k| {
                let (start, end) = self.block(k);
                let reach = |spike: &[f64]| spike.iter().fold(0.0, |m: f64, g| m.max(g.abs())) * SPIKE_CUTOFF;
                let (left_cutoff, right_cutoff) = (reach(&left[start..end]), reach(&right[start..end]));
                let left_end = (start..end).rev().find(|&i| left[i].abs() > left_cutoff).map_or(start, |i| i + 1);
                let right_start = (start..end).find(|&i| right[i].abs() > right_cutoff).unwrap_or(end);
                (left_end, right_start)
            })
            .collect();
        (self.left_spike, self.right_spike) = (left, right);
    }

    /// `Σ = A_ss − A_sI A_I⁻¹ A_Is` on the separators (tridiagonal), factored.
    fn factor_separators(&mut self, diagonal: &[f64]) -> Result<(), FactorizationError> {
        let mut pivot = 0.0;
        for j in 0..self.blocks - 1 {
            let s = (j + 1) * self.stride - 1;
            let (before, after) = (self.off_diagonal[s - 1], self.off_diagonal[s]);
            let entry = diagonal[s] - before * self.right_spike[s - 1] - after * self.left_spike[s + 1];
            if j == 0 {
                pivot = entry;
            } else {
                // Σ[j−1][j] = −A[s'][s'+1]·(A_I⁻¹)... through the block between: its left spike's last row.
                let coupling = -before * self.left_spike[s - 1];
                self.separator_lower[j] = coupling / pivot;
                pivot = entry - self.separator_lower[j] * coupling;
            }
            check_pivot(pivot, diagonal[s], s)?;
            self.separator_inverse_pivot[j] = 1.0 / pivot;
        }
        Ok(())
    }

    /// Solves `A x = rhs` in place (`rhs` becomes x). Allocates nothing.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) {
        assert_eq!(rhs.len(), self.n, "right-hand side of the wrong length");
        let (p, rows, stride) = (self.blocks, self.rows, self.stride);
        let (lower, inverse_pivot) = (&self.lower[..], &self.inverse_pivot[..]);
        let last_start = (p - 1) * stride;
        // 1. Every block's forward and backward sweep, the P recurrences side by side.
        if p == BLOCKS {
            forward_sweeps(rhs, &self.lower_by_row, stride, rows);
        } else {
            for i in last_start + 1..last_start + rows {
                rhs[i] -= lower[i] * rhs[i - 1];
            }
        }
        // The last block's extra rows, and back up through them.
        let end = self.n;
        for j in last_start + rows.max(1)..end {
            rhs[j] -= lower[j] * rhs[j - 1];
        }
        rhs[end - 1] *= inverse_pivot[end - 1];
        for j in (last_start + rows..end - 1).rev() {
            rhs[j] = rhs[j] * inverse_pivot[j] - lower[j + 1] * rhs[j + 1];
        }
        if p == BLOCKS {
            backward_sweeps(rhs, &self.lower_by_row, &self.inverse_pivot_by_row, stride, rows);
        } else {
            for j in (last_start..last_start + rows).rev() {
                rhs[j] = rhs[j] * inverse_pivot[j] - lower[j + 1] * rhs[j + 1];
            }
        }
        if p == 1 {
            return;
        }
        // 2. The separators: ρ_j = r_s − A[s][s−1] y[s−1] − A[s][s+1] y[s+1], then Σ x_s = ρ.
        let separators = &mut self.separator_values;
        for (j, value) in separators.iter_mut().enumerate() {
            let s = (j + 1) * stride - 1;
            *value = rhs[s] - self.off_diagonal[s - 1] * rhs[s - 1] - self.off_diagonal[s] * rhs[s + 1];
        }
        for j in 1..p - 1 {
            separators[j] -= self.separator_lower[j] * separators[j - 1];
        }
        separators[p - 2] *= self.separator_inverse_pivot[p - 2];
        for j in (0..p - 2).rev() {
            separators[j] =
                separators[j] * self.separator_inverse_pivot[j] - self.separator_lower[j + 1] * separators[j + 1];
        }
        // 3. Each block's rows corrected by its spikes: x_I = y_I − g_L x_before − g_R x_after.
        for k in 0..p {
            let start = k * stride;
            let end = start + if k + 1 == p { self.last_rows } else { rows };
            let before = if k > 0 { separators[k - 1] } else { 0.0 };
            let after = if k + 1 < p { separators[k] } else { 0.0 };
            let (left_end, right_start) = self.spike_reach[k];
            for (x, g) in rhs[start..left_end].iter_mut().zip(&self.left_spike[start..left_end]) {
                *x -= g * before;
            }
            for (x, g) in rhs[right_start..end].iter_mut().zip(&self.right_spike[right_start..end]) {
                *x -= g * after;
            }
            if k + 1 < p {
                rhs[end] = after;
            }
        }
    }
}

/// The forward substitution of all [`BLOCKS`] blocks, row by row: block k's
/// row i is `x[k·stride + i]`, `y_i = x_i − l_i y_{i−1}` from row 1 to
/// `rows − 1`, each block's previous value kept in a register and its row
/// reached through its own base pointer (no per-block index arithmetic);
/// `lower[i]` holds row i of every block.
#[inline]
fn forward_sweeps(x: &mut [f64], lower: &[[f64; BLOCKS]], stride: usize, rows: usize) {
    assert!(BLOCKS * stride <= x.len() && rows < stride && lower.len() > rows);
    let base = x.as_mut_ptr();
    // SAFETY (here and below): block k's rows k·stride + i, i < stride,
    // lie below BLOCKS·stride ≤ x.len() (asserted).
    let lanes: [*mut f64; BLOCKS] = std::array::from_fn(|k| unsafe { base.add(k * stride) });
    let mut previous: [f64; BLOCKS] = std::array::from_fn(|k| unsafe { *lanes[k] });
    for (i, l) in lower.iter().enumerate().take(rows).skip(1) {
        for k in 0..BLOCKS {
            unsafe {
                let row = lanes[k].add(i);
                let y = *row - l[k] * previous[k];
                *row = y;
                previous[k] = y;
            }
        }
    }
}

/// The backward substitution of all [`BLOCKS`] blocks from row `rows − 1`
/// to 0, `x_i = y_i/d_i − l_{i+1} x_{i+1}`: row `rows` (a separator, whose
/// `l` is 0, or the last block's next row, already done) starts each;
/// `lower[i]`, `inverse_pivot[i]` hold row i of every block.
#[inline]
fn backward_sweeps(
    x: &mut [f64],
    lower: &[[f64; BLOCKS]],
    inverse_pivot: &[[f64; BLOCKS]],
    stride: usize,
    rows: usize,
) {
    assert!(rows < stride && (BLOCKS - 1) * stride + rows < x.len());
    assert!(lower.len() > rows && inverse_pivot.len() >= rows);
    let base = x.as_mut_ptr();
    // SAFETY (here and below): rows k·stride + i, i ≤ rows, lie at or below
    // (BLOCKS − 1)·stride + rows < x.len() (asserted).
    let lanes: [*mut f64; BLOCKS] = std::array::from_fn(|k| unsafe { base.add(k * stride) });
    let mut next: [f64; BLOCKS] = std::array::from_fn(|k| lower[rows][k] * unsafe { *lanes[k].add(rows) });
    for i in (0..rows).rev() {
        let (l, inverse) = (&lower[i], &inverse_pivot[i]);
        for k in 0..BLOCKS {
            unsafe {
                let row = lanes[k].add(i);
                let y = *row * inverse[k] - next[k];
                *row = y;
                next[k] = l[k] * y;
            }
        }
    }
}

/// A pivot must be positive and not rounding noise of its diagonal entry.
fn check_pivot(pivot: f64, diagonal: f64, index: usize) -> Result<(), FactorizationError> {
    if pivot.is_nan() || pivot <= 0.0 || !diagonal.is_finite() {
        return Err(FactorizationError::NotPositiveDefinite { index });
    }
    let ratio = pivot / diagonal;
    if ratio < SINGULAR_PIVOT {
        return Err(FactorizationError::Singular { index, ratio, limit: SINGULAR_PIVOT });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Thomas;

    /// The implicit scheme's kind of matrix: a mass diagonal plus κ times a
    /// stiffness Laplacian with varying springs, a heavy first row (the rig).
    fn matrix(n: usize, kappa: f64) -> (Vec<f64>, Vec<f64>) {
        let spring = |i: usize| 1.0 + 0.5 * ((i * 7919) % 13) as f64;
        let off: Vec<f64> = (0..n - 1).map(|i| -kappa * spring(i)).collect();
        let diagonal = (0..n)
            .map(|i| {
                let mass = if i == 0 { 50.0 } else { 1.0 + (i % 5) as f64 };
                let left = if i > 0 { kappa * spring(i - 1) } else { 0.0 };
                let right = if i + 1 < n { kappa * spring(i) } else { 0.0 };
                mass + left + right
            })
            .collect();
        (diagonal, off)
    }

    /// Agrees with the Thomas baseline to rounding for every size from one
    /// row to several blocks with remainders, mass-dominated (κ = 1) and
    /// stiffness-dominated (κ = 1e6: condition ~1e6·n², the 1000×-limit
    /// regime): 1e-9 relative covers cond·ε at κ = 1e6, n = 1000.
    #[test]
    fn agrees_with_thomas() {
        for kappa in [1.0, 1e6] {
            for n in [1, 2, 3, 31, 64, 65, 255, 256, 257, 263, 300, 1000, 1001, 2047, 4099] {
                let (diagonal, off) = matrix(n, kappa);
                let b: Vec<f64> = (0..n).map(|i| (0.37 * i as f64).sin() + 0.1).collect();
                let (mut x, mut reference) = (b.clone(), b.clone());
                PartitionedLdlt::new(&diagonal, &off).unwrap().solve_in_place(&mut x);
                Thomas::new(&diagonal, &off).unwrap().solve_in_place(&mut reference);
                let scale = reference.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
                let worst = x.iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                let tolerance = if kappa > 1.0 { 1e-9 } else { 1e-13 };
                assert!(worst <= tolerance * scale, "n = {n}, κ = {kappa}: off by {worst} (scale {scale})");
            }
        }
    }

    /// The residual `A x − b` is rounding-small, 1e-13 of `diag·max|x|` (a
    /// backward-stable solve leaves a few ε of it; measured ~1e-16), a
    /// check that does not lean on another solver.
    #[test]
    fn residual_is_rounding() {
        let n = 1000;
        let (diagonal, off) = matrix(n, 1e3);
        let b: Vec<f64> = (0..n).map(|i| (0.01 * i as f64).cos()).collect();
        let mut x = b.clone();
        PartitionedLdlt::new(&diagonal, &off).unwrap().solve_in_place(&mut x);
        for i in 0..n {
            let mut ax = diagonal[i] * x[i];
            if i > 0 {
                ax += off[i - 1] * x[i - 1];
            }
            if i + 1 < n {
                ax += off[i] * x[i + 1];
            }
            assert!(
                (ax - b[i]).abs() < 1e-13 * diagonal[i] * x.iter().fold(0.0, |m: f64, v| m.max(v.abs())),
                "row {i}"
            );
        }
    }

    #[test]
    fn refuses_what_faer_refuses() {
        assert!(matches!(PartitionedLdlt::new(&[], &[]), Err(FactorizationError::Empty)));
        assert!(matches!(
            PartitionedLdlt::new(&[1.0, 1.0], &[2.0]),
            Err(FactorizationError::NotPositiveDefinite { index: 1 })
        ));
        // A free-free Laplacian (no support): singular, the last pivot rounding noise.
        let n = 500;
        let diagonal: Vec<f64> = (0..n).map(|i| if i == 0 || i == n - 1 { 1.0 } else { 2.0 }).collect();
        let off = vec![-1.0; n - 1];
        assert!(PartitionedLdlt::new(&diagonal, &off).is_err());
    }
}
