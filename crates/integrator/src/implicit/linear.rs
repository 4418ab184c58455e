//! The implicit step's factorisation: faer's sparse `LDLᵀ` (the reference,
//! [`crate::cholesky`]) or the partitioned `LDLᵀ` ([`crate::partitioned`],
//! the default), chosen by `simulation.linear_solver`. Both factor once per
//! step size, refuse the same singular systems and solve in place without
//! allocating.

use crate::cholesky::{FactorizationError, SparseCholesky};
use crate::partitioned::PartitionedLdlt;
use bitbounce_model::LinearSolver;

#[derive(Debug)]
pub(super) enum Factorization {
    Faer(Box<SparseCholesky>),
    Partitioned(Box<PartitionedLdlt>),
}

impl Factorization {
    pub fn new(kind: LinearSolver, diagonal: &[f64], off_diagonal: &[f64]) -> Result<Self, FactorizationError> {
        Ok(match kind {
            LinearSolver::Faer => Factorization::Faer(Box::new(SparseCholesky::new(diagonal, off_diagonal)?)),
            LinearSolver::Partitioned => {
                Factorization::Partitioned(Box::new(PartitionedLdlt::new(diagonal, off_diagonal)?))
            }
        })
    }

    pub fn kind(&self) -> LinearSolver {
        match self {
            Factorization::Faer(_) => LinearSolver::Faer,
            Factorization::Partitioned(_) => LinearSolver::Partitioned,
        }
    }

    /// New values, same structure (a new step size); unchanged on error.
    pub fn refactorize(&mut self, diagonal: &[f64], off_diagonal: &[f64]) -> Result<(), FactorizationError> {
        match self {
            Factorization::Faer(faer) => faer.refactorize(diagonal, off_diagonal),
            Factorization::Partitioned(partitioned) => {
                **partitioned = PartitionedLdlt::new(diagonal, off_diagonal)?;
                Ok(())
            }
        }
    }

    pub fn solve_in_place(&mut self, rhs: &mut [f64]) {
        match self {
            Factorization::Faer(faer) => faer.solve_in_place(rhs),
            Factorization::Partitioned(partitioned) => partitioned.solve_in_place(rhs),
        }
    }
}
