//! The arrow-shaped Jacobian of the ankle and its factorization.
//!
//! Each muscle's states couple only to themselves and to the joint, so with
//! the states ordered [joint (theta, omega), muscle 1 (a, LM), muscle 2, ...]
//! the Jacobian is an arrow: a 2x2 joint block, a 2x2 block per muscle on the
//! diagonal, and 2x2 couplings in the first block row and column. W = I -
//! gamma·h·J is solved by eliminating every muscle block onto the joint (a
//! Schur complement of size 2), which costs O(number of muscles) instead of a
//! dense LU's O(n³) and allocates nothing. The 2x2 blocks use nalgebra's
//! fixed-size matrices; nalgebra has no bordered-block solver, hence this
//! module.

use nalgebra::{Matrix2, Vector2};

/// The Jacobian's blocks and W's factorization for one muscle.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct MuscleBlocks {
    /// d(muscle rates)/d(muscle states).
    jmm: Matrix2<f64>,
    /// d(muscle rates)/d(theta, omega).
    jmj: Matrix2<f64>,
    /// d(joint rates)/d(muscle states).
    jjm: Matrix2<f64>,
    /// W_mm⁻¹.
    wmm_inv: Matrix2<f64>,
    /// W_mm⁻¹·W_mj.
    g: Matrix2<f64>,
    /// W_jm = -gamma·h·J_jm.
    wjm: Matrix2<f64>,
}

impl Default for MuscleBlocks {
    fn default() -> Self {
        MuscleBlocks {
            jmm: Matrix2::zeros(),
            jmj: Matrix2::zeros(),
            jjm: Matrix2::zeros(),
            wmm_inv: Matrix2::identity(),
            g: Matrix2::zeros(),
            wjm: Matrix2::zeros(),
        }
    }
}

/// Arrow Jacobian of a system with a 2-state joint and `n` 2-state muscles.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ArrowJacobian {
    jjj: Matrix2<f64>,
    muscles: Vec<MuscleBlocks>,
    /// Inverse of the Schur complement S = W_jj - sum W_jm·W_mm⁻¹·W_mj.
    schur_inv: Matrix2<f64>,
}

/// Index of muscle `i`'s first state in the state vector.
pub fn muscle_offset(i: usize) -> usize {
    2 + 2 * i
}

impl ArrowJacobian {
    pub fn new(muscles: usize) -> Self {
        ArrowJacobian {
            jjj: Matrix2::zeros(),
            muscles: vec![MuscleBlocks::default(); muscles],
            schur_inv: Matrix2::identity(),
        }
    }

    /// Number of muscle blocks.
    pub fn muscle_count(&self) -> usize {
        self.muscles.len()
    }

    /// Sets the joint block d(theta', omega')/d(theta, omega).
    pub fn set_joint(&mut self, jjj: Matrix2<f64>) {
        self.jjj = jjj;
    }

    /// Sets muscle `i`'s blocks: its own block, its dependence on the joint,
    /// and the joint's dependence on it.
    pub fn set_muscle(
        &mut self,
        i: usize,
        jmm: Matrix2<f64>,
        jmj: Matrix2<f64>,
        jjm: Matrix2<f64>,
    ) {
        let b = &mut self.muscles[i];
        b.jmm = jmm;
        b.jmj = jmj;
        b.jjm = jjm;
    }

    /// Factors W = I - gamma_h·J. Returns false if a block is singular or the
    /// factorization is not finite.
    pub fn factor(&mut self, gamma_h: f64) -> bool {
        let id = Matrix2::identity();
        let mut schur = id - self.jjj * gamma_h;
        for b in &mut self.muscles {
            let wmm = id - b.jmm * gamma_h;
            let Some(inv) = wmm.try_inverse() else {
                return false;
            };
            b.wmm_inv = inv;
            b.g = inv * (b.jmj * -gamma_h);
            b.wjm = b.jjm * -gamma_h;
            schur -= b.wjm * b.g;
        }
        match schur.try_inverse() {
            Some(inv) if inv.iter().all(|x| x.is_finite()) => {
                self.schur_inv = inv;
                true
            }
            _ => false,
        }
    }

    /// Solves W·x = b in place with the last factorization.
    pub fn solve(&self, b: &mut [f64]) {
        // Forward: z_m = W_mm⁻¹·b_m (kept in b's muscle slots), and the
        // joint's right-hand side reduced by every W_jm·z_m.
        let mut bj = Vector2::new(b[0], b[1]);
        for (i, m) in self.muscles.iter().enumerate() {
            let k = muscle_offset(i);
            let z = m.wmm_inv * Vector2::new(b[k], b[k + 1]);
            bj -= m.wjm * z;
            b[k] = z[0];
            b[k + 1] = z[1];
        }
        // The joint, then back: x_m = z_m - W_mm⁻¹·W_mj·x_j.
        let xj = self.schur_inv * bj;
        b[0] = xj[0];
        b[1] = xj[1];
        for (i, m) in self.muscles.iter().enumerate() {
            let k = muscle_offset(i);
            let xm = Vector2::new(b[k], b[k + 1]) - m.g * xj;
            b[k] = xm[0];
            b[k + 1] = xm[1];
        }
    }

    /// The full dense Jacobian, for tests and diagnostics.
    pub fn to_dense(&self) -> nalgebra::DMatrix<f64> {
        let n = 2 + 2 * self.muscles.len();
        let mut d = nalgebra::DMatrix::zeros(n, n);
        d.fixed_view_mut::<2, 2>(0, 0).copy_from(&self.jjj);
        for (i, m) in self.muscles.iter().enumerate() {
            let k = muscle_offset(i);
            d.fixed_view_mut::<2, 2>(k, k).copy_from(&m.jmm);
            d.fixed_view_mut::<2, 2>(k, 0).copy_from(&m.jmj);
            d.fixed_view_mut::<2, 2>(0, k).copy_from(&m.jjm);
        }
        d
    }
}
