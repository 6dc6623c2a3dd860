//! The system as `diffsol` equations with our own Jacobian matrix ([`super::jacobian`]),
//! generic over the matrix type: dense (`NalgebraMat`, dense LU) or sparse
//! (`FaerSparseMat`, faer's sparse LU). `diffsol` keeps the Jacobian and the factorised
//! Newton matrix across steps while Newton converges and asks for a new one when it does
//! not (its `JacobianUpdate` schedule).

use std::cell::{Cell, RefCell};

use diffsol::{
    ConstantOp, Matrix, NonLinearOp, NonLinearOpJacobian, OdeEquations, OdeEquationsRef, Op,
    ParameterisedOp, UnitCallable, Vector, VectorIndex,
};

use diffsol::matrix::sparsity::MatrixSparsity;
use diffsol::NalgebraMat;

use super::jacobian::{Differences, Jacobian};
use crate::system::{System, Workspace};

/// Right-hand side, sparse Jacobian and initial state of a [`System`] for `diffsol`.
pub(crate) struct SystemEquations<'a, M: Matrix<T = f64>> {
    system: &'a System,
    ws: RefCell<Workspace>,
    jac: RefCell<Jacobian<'a>>,
    /// Evaluations of the whole right-hand side (solver calls).
    pub rhs_calls: Cell<usize>,
    /// Jacobian evaluations (solver calls).
    pub jacobian_calls: Cell<usize>,
    y0: Vec<f64>,
    sparsity: M::Sparsity,
    dst: <M::V as Vector>::Index,
    src: <M::V as Vector>::Index,
    /// The entries' places `dst` as a plain list: for the dense matrix type, diffsol's own
    /// column-major offsets into its storage.
    dense_places: Vec<usize>,
    values: RefCell<M::V>,
    f0: RefCell<Vec<f64>>,
    x: RefCell<Vec<f64>>,
    jv: RefCell<Vec<f64>>,
    ctx: M::C,
}

impl<'a, M: Matrix<T = f64>> SystemEquations<'a, M> {
    /// Equations of `system` from `y0`.
    pub fn new(system: &'a System, y0: &[f64]) -> Self {
        let n = system.n_states();
        let jac = Jacobian::new(system);
        let entries = jac.pattern().entries();
        let ctx = M::C::default();
        let sparsity = M::Sparsity::try_from_indices(n, n, entries.clone())
            .expect("structural pattern is a valid sparsity");
        let dst = sparsity.get_index(&entries, ctx.clone());
        let src = <M::V as Vector>::Index::from_vec((0..entries.len()).collect(), ctx.clone());
        let values = RefCell::new(M::V::zeros(entries.len(), ctx.clone()));
        let dense_places = dst.clone_as_vec();
        Self {
            system,
            ws: RefCell::new(Workspace::new(system)),
            jac: RefCell::new(jac),
            rhs_calls: Cell::new(0),
            jacobian_calls: Cell::new(0),
            y0: y0.to_vec(),
            sparsity,
            dst,
            src,
            dense_places,
            values,
            f0: RefCell::new(vec![0.0; n]),
            x: RefCell::new(vec![0.0; n]),
            jv: RefCell::new(vec![0.0; n]),
            ctx,
        }
    }

    /// The workspace of the solver's right-hand-side calls (its fault record).
    pub fn workspace(&self) -> std::cell::Ref<'_, Workspace> {
        self.ws.borrow()
    }

    /// Right-hand-side cost of the Jacobians so far, in whole right-hand sides.
    pub fn jacobian_rhs_equivalents(&self) -> f64 {
        self.jac.borrow().rhs_equivalents()
    }

    fn rhs_slice(&self, t: f64, x: &[f64], dy: &mut [f64]) {
        self.rhs_calls.set(self.rhs_calls.get() + 1);
        self.system.rhs_into(t, x, &mut self.ws.borrow_mut(), dy);
    }
}

/// The right-hand-side operator.
pub(crate) struct SystemRhs<'b, 'a, M: Matrix<T = f64>> {
    eqn: &'b SystemEquations<'a, M>,
}

/// The initial-state operator.
pub(crate) struct SystemInit<'b, 'a, M: Matrix<T = f64>> {
    eqn: &'b SystemEquations<'a, M>,
}

macro_rules! impl_op {
    ($name:ident) => {
        impl<M: Matrix<T = f64>> Op for $name<'_, '_, M> {
            type T = f64;
            type V = M::V;
            type M = M;
            type C = M::C;
            fn nstates(&self) -> usize {
                self.eqn.y0.len()
            }
            fn nout(&self) -> usize {
                self.eqn.y0.len()
            }
            fn nparams(&self) -> usize {
                0
            }
            fn context(&self) -> &Self::C {
                &self.eqn.ctx
            }
        }
    };
}

impl_op!(SystemRhs);
impl_op!(SystemInit);

impl<M: Matrix<T = f64>> NonLinearOp for SystemRhs<'_, '_, M> {
    fn call_inplace(&self, x: &M::V, t: f64, y: &mut M::V) {
        y.for_each_batch_host([x], |y, [x], _| self.eqn.rhs_slice(t, x, y));
    }
}

impl<M: Matrix<T = f64> + 'static> NonLinearOpJacobian for SystemRhs<'_, '_, M> {
    /// J·v by one forward difference along v (not used by the Newton iteration, which
    /// factorises the matrix of [`Self::jacobian_inplace`]).
    fn jac_mul_inplace(&self, x: &M::V, t: f64, v: &M::V, y: &mut M::V) {
        y.for_each_batch_host([x, v], |jv_out, [x, v], _| {
            let vn = v.iter().map(|a| a * a).sum::<f64>().sqrt();
            if vn == 0.0 {
                jv_out.fill(0.0);
                return;
            }
            let xn = x.iter().map(|a| a * a).sum::<f64>().sqrt();
            let eps = f64::EPSILON.sqrt() * (1.0 + xn) / vn;
            let mut f0 = self.eqn.f0.borrow_mut();
            let mut xp = self.eqn.x.borrow_mut();
            let mut f = self.eqn.jv.borrow_mut();
            self.eqn.rhs_slice(t, x, &mut f0);
            for ((p, a), b) in xp.iter_mut().zip(x).zip(v) {
                *p = a + eps * b;
            }
            self.eqn.rhs_slice(t, &xp, &mut f);
            for ((o, a), b) in jv_out.iter_mut().zip(f.iter()).zip(f0.iter()) {
                *o = (a - b) / eps;
            }
        });
    }

    fn jacobian_inplace(&self, x: &M::V, t: f64, y: &mut Self::M) {
        self.eqn
            .jacobian_calls
            .set(self.eqn.jacobian_calls.get() + 1);
        let mut jac = self.eqn.jac.borrow_mut();
        let xs = x.clone_as_vec();
        jac.evaluate(t, &xs, None, Differences::Forward);
        // the dense matrix takes its entries straight to their places (diffsol's indexed
        // copy divides twice per entry to find row and column)
        if let Some(dense) = (y as &mut dyn std::any::Any).downcast_mut::<NalgebraMat<f64>>() {
            write_dense(
                dense.inner_mut().as_mut_slice(),
                &self.eqn.dense_places,
                jac.values(),
            );
            return;
        }
        let mut values = self.eqn.values.borrow_mut();
        values.for_each_batch_host([], |v, [], _| v.copy_from_slice(jac.values()));
        y.set_data_with_indices(&self.eqn.dst, &self.eqn.src, &values);
    }

    fn jacobian_sparsity(&self) -> Option<M::Sparsity> {
        Some(self.eqn.sparsity.clone())
    }
}

/// The Jacobian's `values` at their `places` in a dense matrix's column-major storage.
fn write_dense(data: &mut [f64], places: &[usize], values: &[f64]) {
    debug_assert_eq!(places.len(), values.len());
    for (&k, &v) in places.iter().zip(values) {
        data[k] = v;
    }
}

impl<M: Matrix<T = f64>> ConstantOp for SystemInit<'_, '_, M> {
    fn call_inplace(&self, _t: f64, y: &mut M::V) {
        y.for_each_batch_host([], |y, [], _| y.copy_from_slice(&self.eqn.y0));
    }
}

impl<M: Matrix<T = f64>> Op for SystemEquations<'_, M> {
    type T = f64;
    type V = M::V;
    type M = M;
    type C = M::C;
    fn nstates(&self) -> usize {
        self.y0.len()
    }
    fn nout(&self) -> usize {
        self.y0.len()
    }
    fn nparams(&self) -> usize {
        0
    }
    fn context(&self) -> &Self::C {
        &self.ctx
    }
}

impl<'b, 'a, M: Matrix<T = f64>> OdeEquationsRef<'b> for SystemEquations<'a, M> {
    type Rhs = SystemRhs<'b, 'a, M>;
    type Mass = ParameterisedOp<'b, UnitCallable<M>>;
    type Init = SystemInit<'b, 'a, M>;
    type Out = ParameterisedOp<'b, UnitCallable<M>>;
    type Root = ParameterisedOp<'b, UnitCallable<M>>;
    type Reset = ParameterisedOp<'b, UnitCallable<M>>;
}

impl<'a, M: Matrix<T = f64>> OdeEquations for SystemEquations<'a, M> {
    fn rhs(&self) -> SystemRhs<'_, 'a, M> {
        SystemRhs { eqn: self }
    }
    fn mass(&self) -> Option<ParameterisedOp<'_, UnitCallable<M>>> {
        None
    }
    fn init(&self) -> SystemInit<'_, 'a, M> {
        SystemInit { eqn: self }
    }
    fn set_params(&mut self, _p: &Self::V) {}
    fn get_params(&self, _p: &mut Self::V) {}
}

#[cfg(test)]
mod tests {
    use super::*;
    use diffsol::{MatrixCommon, NalgebraVec};

    /// Catches a dense Jacobian written to the wrong places (transposed, shifted, an entry
    /// missed): it must equal, bit for bit, diffsol's indexed copy of the same values.
    #[test]
    fn dense_jacobian_lands_where_the_indexed_copy_puts_it() {
        let m = crate::model::embedded_study("axlebox_detailed").unwrap();
        let (spec, _) = crate::analysis::axlebox::case_spec(&m, "tare").unwrap();
        let sys = crate::model::validate::assemble(&spec, "axlebox_detailed").unwrap();
        let mut y0 = sys.initial_state();
        for (k, v) in y0.iter_mut().enumerate() {
            *v += 1e-4 * ((k as f64) * 0.7).sin();
        }
        let eqn = SystemEquations::<NalgebraMat<f64>>::new(&sys, &y0);
        let n = y0.len();
        let ctx = eqn.ctx;
        let x = NalgebraVec::from_vec(y0.clone(), ctx);
        let mut fast = NalgebraMat::<f64>::zeros(n, n, ctx);
        eqn.rhs().jacobian_inplace(&x, 0.1, &mut fast);
        let mut indexed = NalgebraMat::<f64>::zeros(n, n, ctx);
        let values = NalgebraVec::from_vec(eqn.jac.borrow().values().to_vec(), ctx);
        indexed.set_data_with_indices(&eqn.dst, &eqn.src, &values);
        let (a, b) = (fast.inner(), indexed.inner());
        let nonzero = a.iter().filter(|v| **v != 0.0).count();
        assert!(nonzero > 3 * n, "{nonzero} non-zeros");
        for j in 0..n {
            for i in 0..n {
                assert_eq!(a[(i, j)].to_bits(), b[(i, j)].to_bits(), "entry ({i}, {j})");
            }
        }
        // the pattern is not symmetric, so a transposed write would be caught
        assert!((0..n).any(|i| (0..n).any(|j| (a[(i, j)] != 0.0) != (a[(j, i)] != 0.0))));
    }
}
