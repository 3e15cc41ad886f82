//! Dense Jacobian storage with nalgebra's LU, for generic (test) problems.
//!
//! A problem that has no structure worth exploiting embeds a
//! [`DenseJacobian`], fills [`DenseJacobian::jac`] in its
//! [`StiffSystem::jacobian`](super::StiffSystem::jacobian), and forwards
//! `factor`/`solve` to it. It allocates on every factorization (nalgebra's
//! `DMatrix::lu` takes the matrix by value); the ankle model does not use it.

use nalgebra::{DMatrix, DVectorViewMut, Dyn, LU};

/// Dense `n x n` Jacobian plus the LU factorization of `W = I - gamma_h * J`.
#[derive(Clone, Debug)]
pub struct DenseJacobian {
    /// The Jacobian `df/dy`, row `i` = derivatives of `f_i`. Written by the
    /// problem, read by [`DenseJacobian::factor`].
    pub jac: DMatrix<f64>,
    lu: Option<LU<f64, Dyn, Dyn>>,
}

impl DenseJacobian {
    /// A zero `n x n` Jacobian with no factorization.
    pub fn new(n: usize) -> Self {
        Self {
            jac: DMatrix::zeros(n, n),
            lu: None,
        }
    }

    /// Dimension `n`.
    pub fn dim(&self) -> usize {
        self.jac.nrows()
    }

    /// Factor `W = I - gamma_h * J` by partial-pivoting LU. Returns false (and
    /// forgets any earlier factorization) when `W` has a non-finite entry or
    /// an exactly zero pivot.
    pub fn factor(&mut self, gamma_h: f64) -> bool {
        self.lu = None;
        let n = self.dim();
        let mut w = &self.jac * (-gamma_h);
        for i in 0..n {
            w[(i, i)] += 1.0;
        }
        if !w.iter().all(|v| v.is_finite()) {
            return false;
        }
        let lu = w.lu();
        if !lu.is_invertible() {
            return false;
        }
        self.lu = Some(lu);
        true
    }

    /// Solve `W x = b` in place with the last successful factorization.
    ///
    /// Without a valid factorization (never factored, or the last `factor`
    /// failed) `b` is filled with NaN, which the solver rejects as a failed
    /// step; it does not panic.
    pub fn solve(&self, b: &mut [f64]) {
        let n = self.dim();
        let ok = match (&self.lu, b.len() == n) {
            (Some(lu), true) => {
                let mut v = DVectorViewMut::from_slice(b, n);
                lu.solve_mut(&mut v)
            }
            _ => false,
        };
        if !ok {
            b.iter_mut().for_each(|v| *v = f64::NAN);
        }
    }
}
