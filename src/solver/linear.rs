//! The Newton matrix solver of the implicit integrator, exploiting the structure of the
//! multibody equations (docs/multibody.md §5).
//!
//! The states are ordered positions P (6 per body: translation and Cardan angles), then
//! velocities, element states and the energy accumulator (R). A position's rate depends only
//! on its own body's positions and velocities (q̇ = v, θ̇ = T(θ)ω), so in the Newton matrix
//! N = I − cJ the block N_PP is block diagonal (one 6 × 6 block A_k per body) and N_PR is
//! non-zero only in each body's own velocity columns (B_k). Eliminating the positions
//! leaves the Schur complement
//!
//! S = N_RR − N_RP·D,  D = blockdiag(A_k⁻¹B_k) (in the velocity columns),
//!
//! of half the size, factorised by faer's partial-pivoting LU (SIMD, chosen at run time).
//! A solve is x_R = S⁻¹(b_R − N_RP·A⁻¹b_P), x_P = A⁻¹b_P − D·x_R. For the 7-body wagon
//! (about 90 states) the factorisation drops from ~86 µs (dense LU) to ~15 µs.
//!
//! The structure is checked on every factorisation (the entries outside the blocks must be
//! exactly zero); where it does not hold, or no body count was given, the whole matrix is
//! factorised instead, so the result never depends on the assumption.

use std::cell::{Cell, RefCell};

use diffsol::{
    LaError, LaLinearOp as LinearOp, Matrix, MatrixCommon, NalgebraContext, NalgebraMat,
    NalgebraVec, Vector,
};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::factor;
use faer::{Mat, Par};
use nalgebra::{Matrix6, Vector6};

thread_local! {
    /// Number of bodies of the system the next solver on this thread is built for
    /// (`diffsol` builds its linear solver through `Default`, without arguments).
    static BODIES: Cell<usize> = const { Cell::new(0) };
}

/// Declare that the solvers built on this thread until the guard drops are for a system of
/// `n_bodies` bodies (state layout of [`crate::system::System`]).
pub(crate) fn for_bodies(n_bodies: usize) -> BodiesGuard {
    BODIES.with(|b| b.set(n_bodies));
    BodiesGuard
}

/// Resets the body count of [`for_bodies`] when dropped.
pub(crate) struct BodiesGuard;

impl Drop for BodiesGuard {
    fn drop(&mut self) {
        BODIES.with(|b| b.set(0));
    }
}

/// LU factors of the reduced matrix and the per-body elimination blocks.
struct Factors {
    /// The Newton matrix as `diffsol` writes it.
    a: NalgebraMat<f64>,
    /// Bodies eliminated (0: the whole matrix is factorised).
    bodies: usize,
    /// A_k⁻¹ per body.
    a_inv: Vec<Matrix6<f64>>,
    /// D_k = A_k⁻¹B_k per body.
    d: Vec<Matrix6<f64>>,
    /// Packed LU of S (strict lower L with unit diagonal, upper U).
    lu: Mat<f64>,
    /// Row permutation of the LU: row i of P·S is row `perm[i]` of S.
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    /// 1/U_ii: the back substitution multiplies (a chain of divisions is latency-bound).
    u_diag_inv: Vec<f64>,
    scratch: MemBuffer,
    /// Work vector of the solve (length of R).
    work: RefCell<Vec<f64>>,
    /// The factorisation met a zero pivot.
    singular: bool,
}

/// Newton-matrix solver: per-body elimination of the positions, then faer LU.
#[derive(Default)]
pub struct BlockedLu {
    f: Option<Factors>,
}

impl Factors {
    fn new(n: usize, bodies: usize) -> Self {
        let bodies = if 12 * bodies <= n { bodies } else { 0 };
        let nr = n - 6 * bodies;
        Self {
            a: NalgebraMat::zeros(n, n, NalgebraContext::default()),
            bodies,
            a_inv: vec![Matrix6::zeros(); bodies],
            d: vec![Matrix6::zeros(); bodies],
            lu: Mat::zeros(nr, nr),
            perm: vec![0; nr],
            perm_inv: vec![0; nr],
            u_diag_inv: vec![0.0; nr],
            scratch: MemBuffer::new(factor::lu_in_place_scratch::<usize, f64>(
                nr,
                nr,
                Par::Seq,
                Default::default(),
            )),
            work: RefCell::new(vec![0.0; nr]),
            singular: false,
        }
    }

    /// The position rows couple only to their own body's positions and velocities.
    fn has_block_structure(&self) -> bool {
        let a = self.a.inner();
        let (n, np) = (a.nrows(), 6 * self.bodies);
        let data = a.as_slice(); // column-major: column j's position rows are contiguous
        (0..n).all(|j| {
            let col = &data[j * n..j * n + np];
            // the body whose position rows may be non-zero in column j
            let own = match j {
                j if j < np => Some(j / 6),
                j if j < 2 * np => Some((j - np) / 6),
                _ => None,
            };
            // zero outside the own block: two contiguous runs (no per-entry division)
            let (before, after) = match own {
                Some(k) => (&col[..6 * k], &col[6 * k + 6..]),
                None => (col, &col[..0]),
            };
            let zero = |run: &[f64]| run.iter().fold(true, |z, &v| z & (v == 0.0));
            zero(before) && zero(after)
        })
    }

    /// Fill the matrix with `fill`, eliminate the bodies' positions (if the structure holds;
    /// otherwise fall back for good to the whole matrix) and factorise the rest.
    fn factorise(&mut self, fill: impl Fn(&mut NalgebraMat<f64>)) {
        fill(&mut self.a);
        let n = self.a.nrows();
        if self.bodies > 0 && !self.has_block_structure() {
            *self = Self::new(n, 0);
            fill(&mut self.a);
        }
        let a = self.a.inner();
        let np = 6 * self.bodies;
        let nr = n - np;
        self.singular = false;
        for k in 0..self.bodies {
            let (p, u) = (6 * k, np + 6 * k);
            let ak = Matrix6::from_fn(|i, j| a[(p + i, p + j)]);
            let bk = Matrix6::from_fn(|i, j| a[(p + i, u + j)]);
            match ak.try_inverse() {
                Some(inv) => {
                    self.a_inv[k] = inv;
                    self.d[k] = inv * bk;
                }
                None => self.singular = true,
            }
        }
        // S = N_RR − Σ_k N_R,P_k · D_k (into the columns of body k's velocities)
        let data = a.as_slice(); // column-major, n rows
        for j in 0..nr {
            let src = &data[(np + j) * n + np..(np + j + 1) * n];
            self.lu.col_as_slice_mut(j).copy_from_slice(src);
        }
        for k in 0..self.bodies {
            let (p, dk) = (6 * k, &self.d[k]);
            for c in 0..6 {
                let dst = self.lu.col_as_slice_mut(6 * k + c); // body k's velocity, R numbering
                for m in 0..6 {
                    let f = dk[(m, c)];
                    if f != 0.0 {
                        let src = &data[(p + m) * n + np..(p + m + 1) * n];
                        for (d, s) in dst.iter_mut().zip(src) {
                            *d -= s * f;
                        }
                    }
                }
            }
        }
        // a zero or non-finite pivot is found on the diagonal below
        factor::lu_in_place(
            self.lu.as_mut(),
            &mut self.perm,
            &mut self.perm_inv,
            Par::Seq,
            MemStack::new(&mut self.scratch),
            Default::default(),
        );
        if (0..nr).any(|i| self.lu[(i, i)] == 0.0 || !self.lu[(i, i)].is_finite()) {
            self.singular = true;
        }
        for (i, d) in self.u_diag_inv.iter_mut().enumerate() {
            *d = 1.0 / self.lu[(i, i)];
        }
    }

    /// Solve N x = b in place.
    fn solve(&self, b: &mut [f64]) -> Result<(), LaError> {
        if self.singular {
            return Err(LaError::Other("singular Newton matrix".into()));
        }
        struct Kernel<'a> {
            f: &'a Factors,
            b: &'a mut [f64],
        }
        impl pulp::WithSimd for Kernel<'_> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _: S) {
                self.f.solve_kernel(self.b)
            }
        }
        pulp::Arch::new().dispatch(Kernel { f: self, b });
        Ok(())
    }

    /// The body of [`Self::solve`] (inlined into each instruction-set variant).
    #[inline(always)]
    fn solve_kernel(&self, b: &mut [f64]) {
        let a = self.a.inner();
        let n = b.len();
        let np = 6 * self.bodies;
        let nr = n - np;
        // z_k = A_k⁻¹ b_P_k, kept in b's position rows
        for k in 0..self.bodies {
            let p = 6 * k;
            let z = self.a_inv[k] * Vector6::from_column_slice(&b[p..p + 6]);
            b[p..p + 6].copy_from_slice(z.as_slice());
        }
        let mut w = self.work.borrow_mut();
        // b_R − N_RP z, permuted
        let data = a.as_slice(); // column-major, n rows
        w.copy_from_slice(&b[np..]);
        let rows = |j: usize| &data[j * n + np..(j + 1) * n];
        let mut j = 0;
        while j + 4 <= np {
            let z = [b[j], b[j + 1], b[j + 2], b[j + 3]];
            axpy4(&mut w, [rows(j), rows(j + 1), rows(j + 2), rows(j + 3)], z);
            j += 4;
        }
        for (j, &z) in b.iter().enumerate().take(np).skip(j) {
            for (wi, c) in w.iter_mut().zip(rows(j)) {
                *wi -= c * z;
            }
        }
        let rhs = &mut b[np..];
        for (r, &pi) in rhs.iter_mut().zip(&self.perm) {
            *r = w[pi];
        }
        // L (unit diagonal) then U, four columns at a time: the 4 × 4 diagonal block by
        // substitution, then one pass over the rest of the vector for all four. A block
        // shorter than four is the last one of its sweep, with nothing beyond it.
        let col = |j: usize| self.lu.col_as_slice(j);
        let mut j = 0;
        while j < nr {
            let m = (nr - j).min(4);
            for c in 0..m {
                let x = rhs[j + c];
                for r in c + 1..m {
                    rhs[j + r] -= col(j + c)[j + r] * x;
                }
            }
            if m == 4 {
                let (head, tail) = rhs.split_at_mut(j + 4);
                let x = [head[j], head[j + 1], head[j + 2], head[j + 3]];
                let e = j + 4;
                let c = [
                    &col(j)[e..],
                    &col(j + 1)[e..],
                    &col(j + 2)[e..],
                    &col(j + 3)[e..],
                ];
                axpy4(tail, c, x);
            }
            j += m;
        }
        let mut end = nr;
        while end > 0 {
            let m = end.min(4);
            let s0 = end - m;
            for c in (0..m).rev() {
                let cj = col(s0 + c);
                rhs[s0 + c] *= self.u_diag_inv[s0 + c];
                let x = rhs[s0 + c];
                for r in 0..c {
                    rhs[s0 + r] -= cj[s0 + r] * x;
                }
            }
            if m == 4 {
                let (head, rest) = rhs.split_at_mut(s0);
                let x = [rest[0], rest[1], rest[2], rest[3]];
                let c = [
                    &col(s0)[..s0],
                    &col(s0 + 1)[..s0],
                    &col(s0 + 2)[..s0],
                    &col(s0 + 3)[..s0],
                ];
                axpy4(head, c, x);
            }
            end = s0;
        }
        // x_P_k = z_k − D_k x_R(body k's velocities)
        for k in 0..self.bodies {
            let p = 6 * k;
            let xu = Vector6::from_column_slice(&b[np + p..np + p + 6]);
            let dx = self.d[k] * xu;
            for (bi, di) in b[p..p + 6].iter_mut().zip(dx.iter()) {
                *bi -= di;
            }
        }
    }
}

/// y −= c₀x₀ + c₁x₁ + c₂x₂ + c₃x₃ over y's length: one load and store of y for four
/// columns (the solve's inner loop; the columns are at least as long as y).
#[inline(always)]
fn axpy4(y: &mut [f64], c: [&[f64]; 4], x: [f64; 4]) {
    let n = y.len();
    let (c0, c1, c2, c3) = (&c[0][..n], &c[1][..n], &c[2][..n], &c[3][..n]);
    for i in 0..n {
        y[i] -= (c0[i] * x[0] + c1[i] * x[1]) + (c2[i] * x[2] + c3[i] * x[3]);
    }
}

impl diffsol_la::LinearSolver<NalgebraMat<f64>> for BlockedLu {
    fn set_linearisation<
        C: LinearOp<T = f64, V = NalgebraVec<f64>, M = NalgebraMat<f64>, C = NalgebraContext>,
    >(
        &mut self,
        op: &C,
    ) {
        let f = self
            .f
            .as_mut()
            .expect("set_sparsity before set_linearisation");
        f.factorise(|a| op.matrix_inplace(a));
    }

    fn set_sparsity<
        C: LinearOp<T = f64, V = NalgebraVec<f64>, M = NalgebraMat<f64>, C = NalgebraContext>,
    >(
        &mut self,
        op: &C,
    ) {
        let n = op.nrows();
        self.f = Some(Factors::new(n, BODIES.with(|b| b.get())));
    }

    fn solve_in_place(&self, b: &mut NalgebraVec<f64>) -> Result<(), LaError> {
        let f = self
            .f
            .as_ref()
            .ok_or_else(|| LaError::Other("Newton matrix not factorised".into()))?;
        let data = b.inner_mut();
        if data.ncols() != 1 {
            return Err(LaError::Other("batched solves are not supported".into()));
        }
        f.solve(data.as_mut_slice())
    }

    fn solve_transpose_in_place(&self, _b: &mut NalgebraVec<f64>) -> Result<(), LaError> {
        Err(LaError::Other(
            "transposed solves (adjoint sensitivities) are not supported".into(),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    }

    /// A Newton-like matrix of `bodies` bodies and `extra` element states: position rows
    /// I − c·(own angles, own velocities), the other rows dense.
    fn newton_matrix(bodies: usize, extra: usize, seed: u64) -> nalgebra::DMatrix<f64> {
        let n = 12 * bodies + extra;
        let np = 6 * bodies;
        let mut s = seed;
        let c = 1e-3;
        nalgebra::DMatrix::from_fn(n, n, |i, j| {
            let v = lcg(&mut s);
            if i < np {
                let k = i / 6;
                let own_p = (6 * k..6 * k + 6).contains(&j);
                let own_u = (np + 6 * k..np + 6 * k + 6).contains(&j);
                match (own_p, own_u) {
                    (true, _) => f64::from(i == j) - c * v * f64::from(i % 6 >= 3 && j % 6 >= 3),
                    (_, true) => -c * (f64::from(i - 6 * k == j - np - 6 * k) + 0.3 * v),
                    _ => 0.0,
                }
            } else {
                f64::from(i == j) + 50.0 * c * v
            }
        })
    }

    fn solve_with(m: &nalgebra::DMatrix<f64>, bodies: usize) -> (Vec<f64>, usize) {
        let n = m.nrows();
        let mut f = Factors::new(n, bodies);
        f.factorise(|a| {
            for j in 0..n {
                for i in 0..n {
                    a[(i, j)] = m[(i, j)];
                }
            }
        });
        let mut b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin()).collect();
        f.solve(&mut b).expect("regular matrix");
        (b, f.bodies)
    }

    fn residual(m: &nalgebra::DMatrix<f64>, x: &[f64]) -> f64 {
        let n = m.nrows();
        let b = nalgebra::DVector::from_fn(n, |i, _| (i as f64 * 0.7).sin());
        (m * nalgebra::DVector::from_column_slice(x) - b).amax()
    }

    /// The blocked solve gives the solution of the whole system (residual at round-off),
    /// with the elimination used.
    #[test]
    fn blocked_solve_solves_the_whole_system() {
        for (bodies, extra) in [(1, 0), (3, 5), (7, 6)] {
            let m = newton_matrix(bodies, extra, 11 + bodies as u64);
            let (x, used) = solve_with(&m, bodies);
            assert_eq!(used, bodies, "structure recognised");
            assert!(
                residual(&m, &x) < 1e-12,
                "{bodies} bodies: {}",
                residual(&m, &x)
            );
        }
    }

    /// A position row coupled to another body breaks the structure: the solver falls back to
    /// the whole matrix and still solves it.
    #[test]
    fn broken_structure_falls_back_to_whole_matrix() {
        let mut m = newton_matrix(3, 4, 5);
        m[(2, 13)] = 0.01; // body 0's z row depends on body 2's position
        let (x, used) = solve_with(&m, 3);
        assert_eq!(used, 0, "fallback");
        assert!(residual(&m, &x) < 1e-12, "{}", residual(&m, &x));
        // a body count larger than the state allows is not used either
        let m = newton_matrix(1, 0, 3);
        let (x, used) = solve_with(&m, 2);
        assert_eq!(used, 0);
        assert!(residual(&m, &x) < 1e-12);
    }

    /// A singular matrix is reported, not solved into NaN.
    #[test]
    fn singular_matrix_is_an_error() {
        let mut m = newton_matrix(2, 2, 9);
        for j in 0..m.ncols() {
            m[(25, j)] = 0.0;
        }
        let n = m.nrows();
        let mut f = Factors::new(n, 2);
        f.factorise(|a| {
            for j in 0..n {
                for i in 0..n {
                    a[(i, j)] = m[(i, j)];
                }
            }
        });
        let mut b = vec![1.0; n];
        assert!(f.solve(&mut b).is_err());
    }
}
