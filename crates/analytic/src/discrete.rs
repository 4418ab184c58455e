//! Natural frequencies of the discretised string (the mesh the time stepper
//! uses), for checking the mesh against the continuum and the continuum root
//! finder against an independent method.
//!
//! Stiffness K: the element springs EA/dx, the rig spring k at node 0, and
//! for a shock sub the spring K at the last node (rigid bottom: the last node
//! is held, so it is removed). Mass M: the lumped node masses plus the rig
//! mass at node 0. `K φ = ω² M φ` with diagonal M becomes the symmetric
//! tridiagonal `A = M^{-1/2} K M^{-1/2}`. Writing the springs above each free
//! node as `s_0 … s_{F-1}` and the one below the last as `s_F`, K is
//! `Bᵀ diag(s) B` with B bidiagonal, so `A = GᵀG` with `G = diag(s)^{1/2} B
//! M^{-1/2}` bidiagonal, and ω are the singular values of G.
//!
//! Two solvers:
//! - [`EigenSolver::Dense`]: A as a dense matrix, faer's self-adjoint
//!   eigensolver (all eigenvalues, O(F³) work and O(F²) memory; accurate to
//!   ε‖A‖ absolutely, i.e. the lowest ω² only to ~ε·(4F/π)² relative);
//! - [`EigenSolver::Sturm`]: bisection with Sturm counts on the
//!   zero-diagonal Golub–Kahan form of G, whose off-diagonals are
//!   `√(s_i/m_i)`, `√(s_{i+1}/m_i)`, … (O(F) per count, ~75 counts per
//!   frequency). The count recurrence is backward stable in the relative
//!   sense (Demmel & Kahan 1990), so every ω comes out with high *relative*
//!   accuracy (~F·ε worst case), which the O(dx²) convergence study needs.
//!
//! [`EigenSolver::Auto`] uses Dense up to [`DENSE_LIMIT`] free nodes and
//! Sturm above.

use crate::error::{check_model, AnalyticError};
use crate::modes::NaturalMode;
use bitbounce_mesh::Mesh;
use bitbounce_model::Model;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{self, ComputeEigenvectors};
use faer::{diag::Diag, Mat, Par};

/// Largest number of free nodes [`EigenSolver::Auto`] hands to the dense
/// solver (about 10 ms in a release build on 2 cores; O(F³) above).
pub const DENSE_LIMIT: usize = 400;

/// Largest number of free nodes [`EigenSolver::Dense`] accepts (an
/// 8000² matrix is 512 MB and minutes of work).
pub const DENSE_MAX: usize = 8000;

/// Which eigensolver computes the discrete frequencies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EigenSolver {
    /// Dense up to [`DENSE_LIMIT`] free nodes, Sturm bisection above.
    Auto,
    /// faer's dense self-adjoint eigensolver on `M^{-1/2} K M^{-1/2}`.
    Dense,
    /// Sturm-count bisection on the bidiagonal factor (lowest modes only).
    Sturm,
}

/// The springs and masses of the lumped chain, top to bottom.
#[derive(Debug, Clone, PartialEq)]
pub struct LumpedChain {
    /// Mass of each free node, kg (rig mass added at node 0).
    pub node_mass: Vec<f64>,
    /// Spring above each free node, N/m: the rig spring k for node 0, the
    /// element EA/dx above for the others.
    pub spring_above: Vec<f64>,
    /// Spring below the last free node to ground, N/m: the last element
    /// (rigid bottom, the collar-bottom node held) or the shock sub K.
    pub spring_below: f64,
}

impl LumpedChain {
    /// Assembles the chain of `model` meshed with `elements` elements.
    pub fn new(model: &Model, elements: usize) -> Result<Self, AnalyticError> {
        check_model(model)?;
        let mesh = Mesh::new(&model.sections, elements)?;
        let free = match model.shock_sub {
            None => mesh.nodes() - 1,
            Some(_) => mesh.nodes(),
        };
        let mut node_mass = mesh.node_mass[..free].to_vec();
        node_mass[0] += model.rig.mass;
        let mut spring_above = Vec::with_capacity(free);
        spring_above.push(model.rig.stiffness);
        spring_above.extend_from_slice(&mesh.element_stiffness[..free - 1]);
        let spring_below = match &model.shock_sub {
            None => mesh.element_stiffness[free - 1],
            Some(sub) => sub.stiffness,
        };
        Ok(LumpedChain { node_mass, spring_above, spring_below })
    }

    /// Number of free nodes (degrees of freedom).
    pub fn free_nodes(&self) -> usize {
        self.node_mass.len()
    }

    fn spring(&self, i: usize) -> f64 {
        self.spring_above.get(i).copied().unwrap_or(self.spring_below)
    }

    /// Diagonal `(s_i + s_{i+1})/m_i` and off-diagonal `−s_{i+1}/√(m_i m_{i+1})`
    /// of `A = M^{-1/2} K M^{-1/2}`, 1/s².
    pub fn tridiagonal(&self) -> (Vec<f64>, Vec<f64>) {
        let m = &self.node_mass;
        let diagonal = (0..m.len()).map(|i| (self.spring(i) + self.spring(i + 1)) / m[i]).collect();
        let off = (0..m.len() - 1).map(|i| -self.spring(i + 1) / (m[i] * m[i + 1]).sqrt()).collect();
        (diagonal, off)
    }

    /// Squared off-diagonals of the zero-diagonal Golub–Kahan matrix of G:
    /// `s_0/m_0, s_1/m_0, s_1/m_1, s_2/m_1, …, s_F/m_{F-1}`, 1/s².
    fn golub_kahan_squares(&self) -> Vec<f64> {
        (0..self.free_nodes())
            .flat_map(|i| [self.spring(i) / self.node_mass[i], self.spring(i + 1) / self.node_mass[i]])
            .collect()
    }
}

/// Number of the chain's angular frequencies below `omega` (rad/s): Sturm
/// count of the Golub–Kahan matrix (size 2F+1, eigenvalues ±ω_i and one 0)
/// minus the F+1 non-positive ones. `squares` from `golub_kahan_squares`.
fn count_below(squares: &[f64], omega: f64) -> usize {
    let mut q = -omega;
    let mut negative = 1usize;
    for &e2 in squares {
        let previous = if q == 0.0 { -f64::MIN_POSITIVE } else { q };
        q = -omega - e2 / previous;
        negative += usize::from(q < 0.0);
    }
    negative.saturating_sub(squares.len() / 2 + 1)
}

/// The lowest `count` angular frequencies by bisection on the Sturm count,
/// each to full precision (bracket ≤ 2ε·ω), rad/s.
fn sturm_lowest(chain: &LumpedChain, count: usize) -> Vec<f64> {
    let squares = chain.golub_kahan_squares();
    // Gershgorin: |eigenvalue| ≤ max row sum of |off-diagonals|.
    let roots: Vec<f64> = squares.iter().map(|e2| e2.sqrt()).collect();
    let upper = (0..=roots.len())
        .map(|i| roots.get(i.wrapping_sub(1)).copied().unwrap_or(0.0) + roots.get(i).copied().unwrap_or(0.0))
        .fold(0.0, f64::max)
        * (1.0 + 1e-12);
    let mut found = Vec::with_capacity(count);
    let mut lower = 0.0;
    for index in 0..count {
        // Smallest ω with more than `index` frequencies below it.
        let (mut lo, mut hi) = (lower, upper);
        for _ in 0..2100 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi || hi - lo <= 2.0 * f64::EPSILON * hi {
                break;
            }
            if count_below(&squares, mid) > index {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let omega = 0.5 * (lo + hi);
        found.push(omega);
        lower = lo;
    }
    found
}

/// All angular frequencies, ascending, from faer's dense self-adjoint
/// eigensolver (sequential), rad/s.
fn dense_all(chain: &LumpedChain) -> Result<Vec<f64>, AnalyticError> {
    let (diagonal, off) = chain.tridiagonal();
    let n = diagonal.len();
    let a = Mat::<f64>::from_fn(n, n, |i, j| {
        if i == j {
            diagonal[i]
        } else if i == j + 1 {
            off[j]
        } else if j == i + 1 {
            off[i]
        } else {
            0.0
        }
    });
    let mut eigenvalues = Diag::<f64>::zeros(n);
    let scratch = evd::self_adjoint_evd_scratch::<f64>(n, ComputeEigenvectors::No, Par::Seq, Default::default());
    let mut buffer = MemBuffer::new(scratch);
    evd::self_adjoint_evd(
        a.as_ref(),
        eigenvalues.as_mut(),
        None,
        Par::Seq,
        MemStack::new(&mut buffer),
        Default::default(),
    )
    .map_err(|_| AnalyticError::EigenNoConvergence)?;
    let mut omegas: Vec<f64> = eigenvalues.column_vector().iter().map(|&l| l.max(0.0).sqrt()).collect();
    omegas.sort_by(f64::total_cmp);
    Ok(omegas)
}

/// The lowest `count` natural modes of `model` meshed with `elements`
/// elements (the discrete counterpart of [`crate::natural_frequencies`]).
pub fn discrete_natural_frequencies(
    model: &Model,
    elements: usize,
    count: usize,
    solver: EigenSolver,
) -> Result<Vec<NaturalMode>, AnalyticError> {
    if count == 0 {
        return Err(AnalyticError::NoModesRequested);
    }
    if model.bit.lobes == 0 {
        return Err(AnalyticError::NoLobes);
    }
    let chain = LumpedChain::new(model, elements)?;
    let available = chain.free_nodes();
    if count > available {
        return Err(AnalyticError::TooManyModes { requested: count, available });
    }
    let dense = match solver {
        EigenSolver::Auto => available <= DENSE_LIMIT,
        EigenSolver::Dense => true,
        EigenSolver::Sturm => false,
    };
    if dense && available > DENSE_MAX {
        return Err(AnalyticError::DenseTooLarge { nodes: available, limit: DENSE_MAX });
    }
    let omegas = if dense {
        let mut all = dense_all(&chain)?;
        all.truncate(count);
        all
    } else {
        sturm_lowest(&chain, count)
    };
    Ok(omegas.into_iter().map(|w| NaturalMode::new(w, model.bit.lobes)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::natural_frequencies;
    use crate::test_models::{config, three_materials};
    use bitbounce_model::ShockSub;

    fn relative_errors(model: &Model, elements: usize, exact: &[NaturalMode]) -> Vec<f64> {
        discrete_natural_frequencies(model, elements, exact.len(), EigenSolver::Sturm)
            .unwrap()
            .iter()
            .zip(exact)
            .map(|(d, c)| (d.frequency - c.frequency).abs() / c.frequency)
            .collect()
    }

    /// The two discrete solvers agree on a moderate mesh (100 elements, kept
    /// small because faer's dense solver is slow in debug builds): the dense
    /// one is accurate to ε‖A‖, ~ε(4F/π)² ≈ 4e-12 relative in ω², so 1e-10.
    #[test]
    fn dense_and_sturm_agree() {
        for model in [config("seed-table1.toml"), config("seed-table1-no-shock-sub.toml"), three_materials(None)] {
            let dense = discrete_natural_frequencies(&model, 100, 8, EigenSolver::Dense).unwrap();
            let sturm = discrete_natural_frequencies(&model, 100, 8, EigenSolver::Sturm).unwrap();
            let auto = discrete_natural_frequencies(&model, 100, 8, EigenSolver::Auto).unwrap();
            assert_eq!(auto, dense, "Auto is Dense at 100 elements");
            for (d, s) in dense.iter().zip(&sturm) {
                assert!((d.frequency - s.frequency).abs() < 1e-10 * s.frequency, "{d:?} vs {s:?}");
            }
        }
    }

    /// Continuum vs mesh for the shipped seed configs (both readings, with and
    /// without shock sub) and the three-material string: below 1e-4 relative
    /// at 4000 elements (observed ≤ 6e-7 for the first five modes), and the
    /// error falls as dx²: observed order log2(err(N)/err(2N)) = 2 ± 0.1 for
    /// N = 250 … 4000. The Sturm frequencies are relatively accurate to
    /// ~1e-13, far below the smallest error measured (~2e-9).
    #[test]
    fn mesh_converges_to_the_continuum_at_second_order() {
        let models = [
            config("seed-table1.toml"),
            config("seed-table1-no-shock-sub.toml"),
            config("seed-table1-feet.toml"),
            three_materials(None),
            three_materials(Some(ShockSub { stiffness: 5e6, damping: 0.0 })),
        ];
        for model in &models {
            let exact = natural_frequencies(model, 5).unwrap();
            let errors: Vec<Vec<f64>> =
                [250, 500, 1000, 2000, 4000].iter().map(|&n| relative_errors(model, n, &exact)).collect();
            for (mode, error) in errors[4].iter().enumerate() {
                assert!(*error < 1e-4, "{}: mode {mode} off by {error} at 4000 elements", model.title);
            }
            for pair in errors.windows(2) {
                for (mode, (coarse, fine)) in pair[0].iter().zip(&pair[1]).enumerate() {
                    let order = (coarse / fine).log2();
                    assert!((order - 2.0).abs() < 0.1, "{}: mode {mode}: order {order}", model.title);
                }
            }
        }
    }

    #[test]
    fn chain_assembly_and_errors() {
        let model = config("seed-table1-no-shock-sub.toml");
        let chain = LumpedChain::new(&model, 10).unwrap();
        // Rigid bottom: 11 nodes, the held collar-bottom node removed.
        assert_eq!(chain.free_nodes(), 10);
        assert_eq!(chain.spring_above[0], model.rig.stiffness);
        let mesh = Mesh::new(&model.sections, 10).unwrap();
        assert_eq!(chain.node_mass[0], mesh.node_mass[0] + model.rig.mass);
        assert_eq!(chain.spring_below, mesh.element_stiffness[9]);
        let with_sub = LumpedChain::new(&config("seed-table1.toml"), 10).unwrap();
        assert_eq!(with_sub.free_nodes(), 11);
        assert_eq!(with_sub.spring_below, config("seed-table1.toml").shock_sub.unwrap().stiffness);
        assert_eq!(
            discrete_natural_frequencies(&model, 10, 11, EigenSolver::Auto),
            Err(AnalyticError::TooManyModes { requested: 11, available: 10 })
        );
        assert!(matches!(discrete_natural_frequencies(&model, 1, 1, EigenSolver::Auto), Err(AnalyticError::Mesh(_))));
        assert_eq!(
            discrete_natural_frequencies(&model, 10, 0, EigenSolver::Auto),
            Err(AnalyticError::NoModesRequested)
        );
    }
}
