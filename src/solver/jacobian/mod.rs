//! The Jacobian ∂f/∂y of the system right-hand side ẏ = f(t, y): one structural sparsity
//! pattern and one evaluator, shared by the integrator ([`super::ode`]), the static solver
//! ([`super::equilibrium`]) and the eigenvalue analysis.
//!
//! ## Pattern
//! Built from the element graph ([`structural_pattern`]): an element's loads depend on the
//! states of the bodies of its two markers and, through the signals it reads (a friction
//! surface's normal load), on those of its sources; they act on the bodies of its own two
//! markers. So column `j` of body `b` (a coordinate or a velocity) has non-zeros in the six
//! q̇ rows of `b` and in the u̇ rows of every body an element carries `b`'s motion to.
//! It is structural: every coupling is present whatever branch a unilateral element is in.
//! States after the body blocks that are not the energy accumulator (element states) are
//! taken as coupled to everything (dense row and column) until they declare their couplings.
//! The energy accumulator's row (ė = Σ power loss, a diagnostic that nothing reads) is left
//! out, and so is its column, which is zero: a dense row would forbid any column grouping.
//!
//! ## Evaluation: load channels ([`channels`])
//! Finite differences of element loads, not of the rates: each element's loads are
//! differenced by the 12 states of one body it reads, on a copy of the system holding
//! only the elements probed together; a frame-indifferent element between two bodies
//! gives the second body's columns from the first's by objectivity (a common rigid
//! motion of both moves its loads with it), so it costs 12 evaluations, not 24. Bodies
//! no channel of another reads are probed together (Curtis, Powell & Reid 1974, "On the
//! estimation of sparse Jacobian matrices", IMA J. Appl. Math. 13). The loads enter the
//! rates linearly (F/m, J⁻¹Rᵀ·M), and each body's own terms at fixed loads (kinematic
//! rows, gyroscopic and track-frame terms) are in closed form ([`body`]).
//! When element states exist (dense rows), the evaluator falls back to grouped differences
//! of the whole right-hand side over the pattern.

use std::collections::BTreeSet;

use nalgebra::DMatrix;

use crate::system::{System, Workspace};

mod body;
mod channels;

/// Sparsity pattern of a square matrix, compressed by column (row indices sorted).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Pattern {
    n: usize,
    col_start: Vec<usize>,
    rows: Vec<usize>,
}

impl Pattern {
    /// A pattern from the row sets of each column.
    pub fn from_columns(columns: &[BTreeSet<usize>]) -> Self {
        let mut col_start = Vec::with_capacity(columns.len() + 1);
        let mut rows = Vec::new();
        col_start.push(0);
        for c in columns {
            rows.extend(c.iter().copied());
            col_start.push(rows.len());
        }
        Self {
            n: columns.len(),
            col_start,
            rows,
        }
    }

    /// Dimension (rows = columns = states).
    pub fn n(&self) -> usize {
        self.n
    }

    /// Number of structural non-zeros.
    pub fn nnz(&self) -> usize {
        self.rows.len()
    }

    /// Rows of column `j` (sorted).
    pub fn column(&self, j: usize) -> &[usize] {
        &self.rows[self.col_start[j]..self.col_start[j + 1]]
    }

    /// Whether entry (i, j) is in the pattern.
    pub fn contains(&self, i: usize, j: usize) -> bool {
        self.column(j).binary_search(&i).is_ok()
    }

    /// All entries (row, column), column by column: the order of [`Jacobian::values`].
    pub fn entries(&self) -> Vec<(usize, usize)> {
        (0..self.n)
            .flat_map(|j| self.column(j).iter().map(move |&i| (i, j)))
            .collect()
    }
}

/// For each element: the bodies its loads depend on (its markers' bodies and, through the
/// signals it reads, its sources' input bodies) and the bodies its loads act on.
pub fn element_bodies(system: &System) -> (Vec<BTreeSet<usize>>, Vec<BTreeSet<usize>>) {
    let ne = system.elements.len();
    let outputs: Vec<BTreeSet<usize>> = system
        .elements
        .iter()
        .map(|e| {
            [e.i, e.j]
                .iter()
                .filter_map(|m| system.markers[m.0].body.map(|b| b.0))
                .collect()
        })
        .collect();
    let mut inputs = outputs.clone();
    // sources are evaluated first, but iterate to a fixed point so that order is not assumed
    for _ in 0..=ne {
        let mut changed = false;
        for k in 0..ne {
            let mut add = BTreeSet::new();
            for s in sources(system, k) {
                add.extend(inputs[s].iter().copied());
            }
            let before = inputs[k].len();
            inputs[k].extend(add);
            changed |= inputs[k].len() != before;
        }
        if !changed {
            break;
        }
    }
    (inputs, outputs)
}

/// Elements whose signals element `k` reads.
fn sources(system: &System, k: usize) -> Vec<usize> {
    use crate::elements::ForceElement;
    system.elements[k]
        .element
        .inputs()
        .iter()
        .map(|r| r.element.0)
        .collect()
}

/// State indices after the body blocks that are not the energy accumulator (element states).
fn extra_states(system: &System) -> Vec<usize> {
    let nbs = 12 * system.n_bodies();
    (nbs..system.n_states())
        .filter(|&i| Some(i) != system.energy_index())
        .collect()
}

/// The structural sparsity pattern of ∂f/∂y (module doc): the one place where couplings
/// are derived from the model.
pub fn structural_pattern(system: &System) -> Pattern {
    let nb = system.n_bodies();
    let n = system.n_states();
    let extra = extra_states(system);
    let (inputs, outputs) = element_bodies(system);
    // affects[b]: bodies whose u̇ depends on the state of body b
    let mut affects: Vec<BTreeSet<usize>> = (0..nb).map(|b| BTreeSet::from([b])).collect();
    for (inp, out) in inputs.iter().zip(&outputs) {
        for &b in inp {
            affects[b].extend(out.iter().copied());
        }
    }
    let mut columns = vec![BTreeSet::new(); n];
    for (j, rows) in columns.iter_mut().enumerate() {
        rows.insert(j);
        if j < 12 * nb {
            let b = (j % (6 * nb)) / 6;
            rows.extend(6 * b..6 * b + 6);
            for &a in &affects[b] {
                rows.extend(6 * nb + 6 * a..6 * nb + 6 * a + 6);
            }
            rows.extend(extra.iter().copied());
        } else if extra.contains(&j) {
            rows.extend((0..n).filter(|&i| Some(i) != system.energy_index()));
        }
        // with element states the columns cannot be grouped anyway (their rows are
        // dense): keep the energy row too, so that the accumulator converges with them
        if !extra.is_empty() {
            if let Some(ei) = system.energy_index() {
                rows.insert(ei);
            }
        }
    }
    Pattern::from_columns(&columns)
}

/// Finite-difference scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Differences {
    /// (f(y + h) − f(y)) / h with h = √ε·max(|y|, 1): one evaluation per group.
    Forward,
    /// (f(y + h) − f(y − h)) / 2h with h = 1e-7·max(|y|, 1): two per group, and at a kink
    /// of a contact law the mean of both sides rather than one of them.
    Central,
}

impl Differences {
    /// The perturbed value y + h with h = √ε·max(|y|, 1) (forward) or 1e-7·max(|y|, 1)
    /// (central); the step actually taken is its (exactly representable) difference to y.
    #[inline]
    pub fn perturbed(self, y: f64) -> f64 {
        let rel = match self {
            Differences::Forward => f64::EPSILON.sqrt(),
            Differences::Central => 1e-7,
        };
        y + rel * y.abs().max(1.0)
    }
}

/// One evaluation: columns perturbed together (disjoint row sets).
type Probe = Vec<usize>;

/// How the columns are obtained.
#[derive(Debug, Clone)]
enum Scheme {
    /// Load channels on element subsets ([`channels`]).
    Channels(Box<channels::Channels>),
    /// Grouped differences of the whole right-hand side over the pattern (with element
    /// states, whose rows and columns are dense).
    Whole(Vec<Probe>),
}

/// Evaluator of the sparse Jacobian of a system's right-hand side (module doc).
#[derive(Debug, Clone)]
pub struct Jacobian<'a> {
    system: &'a System,
    pattern: Pattern,
    scheme: Scheme,
    values: Vec<f64>,
    ws: Workspace,
    y_pert: Vec<f64>,
    f_base: Vec<f64>,
    f_plus: Vec<f64>,
    f_minus: Vec<f64>,
    steps: Vec<f64>,
    evaluations: usize,
    element_evaluations: usize,
}

impl<'a> Jacobian<'a> {
    /// An evaluator of every column of ∂f/∂y.
    pub fn new(system: &'a System) -> Self {
        let all: Vec<usize> = (0..system.n_states()).collect();
        Self::for_columns(system, &all)
    }

    /// An evaluator of the given columns only (the others stay zero), e.g. the coordinates
    /// for the static solver.
    pub fn for_columns(system: &'a System, columns: &[usize]) -> Self {
        let pattern = structural_pattern(system);
        let n = system.n_states();
        let wanted: BTreeSet<usize> = columns.iter().copied().filter(|&j| j < n).collect();
        let scheme = match channels::Channels::new(system, &pattern, &wanted) {
            Some(c) => Scheme::Channels(Box::new(c)),
            None => Scheme::Whole(greedy_probes(&pattern, &wanted)),
        };
        Self {
            system,
            values: vec![0.0; pattern.nnz()],
            pattern,
            scheme,
            ws: Workspace::new(system),
            y_pert: vec![0.0; n],
            f_base: vec![0.0; n],
            f_plus: vec![0.0; n],
            f_minus: vec![0.0; n],
            steps: vec![0.0; n],
            evaluations: 0,
            element_evaluations: 0,
        }
    }

    /// The sparsity pattern.
    pub fn pattern(&self) -> &Pattern {
        &self.pattern
    }

    /// Values in the order of [`Pattern::entries`] (column by column).
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Number of probes (perturbed evaluations) per forward-difference Jacobian.
    pub fn probes(&self) -> usize {
        match &self.scheme {
            Scheme::Channels(c) => c.probes(),
            Scheme::Whole(p) => p.len(),
        }
    }

    /// Evaluations of the right-hand side or of an element subset, since creation.
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// Element evaluations since creation, divided by the number of elements: the cost in
    /// right-hand sides of the force work (kinematics aside).
    pub fn rhs_equivalents(&self) -> f64 {
        self.element_evaluations as f64 / self.system.elements.len().max(1) as f64
    }

    /// Entry (i, j), zero outside the pattern.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let col = self.pattern.column(j);
        match col.binary_search(&i) {
            Ok(k) => self.values[self.pattern.col_start[j] + k],
            Err(_) => 0.0,
        }
    }

    /// The Jacobian as a dense matrix.
    pub fn to_dense(&self) -> DMatrix<f64> {
        let n = self.pattern.n;
        let mut m = DMatrix::zeros(n, n);
        for j in 0..n {
            for (k, &i) in self.pattern.column(j).iter().enumerate() {
                m[(i, j)] = self.values[self.pattern.col_start[j] + k];
            }
        }
        m
    }

    /// Evaluate at (t, y). `f0` = f(t, y) if the caller has it (saves one evaluation in
    /// the whole-system scheme's forward differences). Allocation-free.
    pub fn evaluate(&mut self, t: f64, y: &[f64], f0: Option<&[f64]>, scheme: Differences) {
        let system = self.system;
        let probes = match &mut self.scheme {
            Scheme::Channels(c) => {
                let (e, k) = c.evaluate(
                    system,
                    t,
                    y,
                    &mut self.ws,
                    &mut self.y_pert,
                    &mut self.values,
                    scheme,
                );
                self.evaluations += e;
                self.element_evaluations += k;
                return;
            }
            Scheme::Whole(p) => p,
        };
        let cost = system.elements.len();
        if scheme == Differences::Forward {
            match f0 {
                Some(f) => self.f_base.copy_from_slice(f),
                None => {
                    system.rhs_into(t, y, &mut self.ws, &mut self.f_base);
                    self.evaluations += 1;
                    self.element_evaluations += cost;
                }
            }
        }
        for probe in probes.iter() {
            self.y_pert.copy_from_slice(y);
            for &j in probe {
                let yp = scheme.perturbed(y[j]);
                // the step actually taken (exactly representable difference)
                self.steps[j] = yp - y[j];
                self.y_pert[j] = yp;
            }
            system.rhs_into(t, &self.y_pert, &mut self.ws, &mut self.f_plus);
            self.evaluations += 1;
            self.element_evaluations += cost;
            if scheme == Differences::Central {
                for &j in probe {
                    self.y_pert[j] = y[j] - self.steps[j];
                }
                system.rhs_into(t, &self.y_pert, &mut self.ws, &mut self.f_minus);
                self.evaluations += 1;
                self.element_evaluations += cost;
            }
            for &j in probe {
                let start = self.pattern.col_start[j];
                let rows = &self.pattern.rows[start..self.pattern.col_start[j + 1]];
                let h = self.steps[j];
                for (v, &i) in self.values[start..].iter_mut().zip(rows) {
                    *v = match scheme {
                        Differences::Forward => (self.f_plus[i] - self.f_base[i]) / h,
                        Differences::Central => (self.f_plus[i] - self.f_minus[i]) / (2.0 * h),
                    };
                }
            }
        }
    }
}

/// Greedy grouping of columns with disjoint row sets (the fallback, on the whole system).
fn greedy_probes(pattern: &Pattern, wanted: &BTreeSet<usize>) -> Vec<Probe> {
    let mut probes: Vec<(Probe, BTreeSet<usize>)> = Vec::new();
    for &j in wanted {
        let rows = pattern.column(j);
        match probes
            .iter_mut()
            .find(|(_, used)| rows.iter().all(|i| !used.contains(i)))
        {
            Some((p, used)) => {
                p.push(j);
                used.extend(rows.iter().copied());
            }
            None => probes.push((vec![j], rows.iter().copied().collect())),
        }
    }
    probes.into_iter().map(|(p, _)| p).collect()
}

/// The dense finite-difference Jacobian: one whole right-hand side per column (forward,
/// plus one at y) or two (central), with the steps of [`Differences::perturbed`]. The
/// reference the sparse evaluator is tested against (central: truncation error O(h²),
/// below either forward scheme's O(h)); forward is also the old integrator's scheme.
pub fn dense_difference(system: &System, t: f64, y: &[f64], scheme: Differences) -> DMatrix<f64> {
    let n = system.n_states();
    let mut ws = Workspace::new(system);
    // forward: f_minus holds f(y) throughout
    let (mut f_plus, mut f_minus) = (vec![0.0; n], vec![0.0; n]);
    if scheme == Differences::Forward {
        system.rhs_into(t, y, &mut ws, &mut f_minus);
    }
    let mut yp = y.to_vec();
    let mut m = DMatrix::zeros(n, n);
    for j in 0..n {
        let h = scheme.perturbed(y[j]) - y[j];
        yp[j] = y[j] + h;
        system.rhs_into(t, &yp, &mut ws, &mut f_plus);
        let span = match scheme {
            Differences::Forward => h,
            Differences::Central => {
                yp[j] = y[j] - h;
                system.rhs_into(t, &yp, &mut ws, &mut f_minus);
                2.0 * h
            }
        };
        yp[j] = y[j];
        for i in 0..n {
            m[(i, j)] = (f_plus[i] - f_minus[i]) / span;
        }
    }
    m
}
