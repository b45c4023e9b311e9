//! Assembly of the multi-robot QP from the task and constraint rows of `mrqp-tasks`.
//!
//! A [`QpAssembler`] owns one preallocated [`QpProblem`] over a [`VariableLayout`]. Each control tick:
//!
//! 1. [`clear`](QpAssembler::clear) resets the values (no allocation);
//! 2. [`add_task`](QpAssembler::add_task) adds a task's cost `Σ_i w_i (J x − r)_i²`, halved to the QP form
//!    `½ xᵀ H x + gᵀ x`:
//!
//!    ```text
//!    H += Jᵀ diag(w) J,      g −= Jᵀ diag(w) r
//!    ```
//!
//!    (so the QP objective is `½ Σ_tasks cost − ½ Σ_tasks rᵀ diag(w) r`). `J` is stored as pieces over an
//!    explicit list of variable blocks (`mrqp_tasks::BlockRows`); only the blocks `H[B_i, B_j]` of pairs of
//!    the task's blocks are touched, and columns of a piece that are entirely zero are skipped;
//! 3. [`add_equality`](QpAssembler::add_equality) appends rows `J x = b` to `A_eq` (every row must have
//!    `lower == upper`), [`add_inequality`](QpAssembler::add_inequality) appends two-sided rows
//!    `l ≤ J x ≤ u` to `C`, [`add_bounds`](QpAssembler::add_bounds) intersects `lb ≤ x ≤ ub` on a block
//!    with the bounds already present, [`add_cone`](QpAssembler::add_cone) writes the next second-order
//!    cone `J x + e ∈ K_k` (rows of `D`, `e`) of an assembler built [`with_cones`](QpAssembler::with_cones);
//! 4. [`add_force_regularisation`](QpAssembler::add_force_regularisation) adds `w` to the diagonal of every
//!    force block (`½ w ‖λ‖²` in the objective) and
//!    [`add_diagonal_regularisation`](QpAssembler::add_diagonal_regularisation) a small `ε` to the whole
//!    diagonal;
//! 5. [`finish`](QpAssembler::finish) checks that every equality row was written and returns the filled
//!    problem for a [`QpBackend`](crate::QpBackend).
//!
//! The row counts (equalities, inequalities, cone sizes) are fixed at construction, like the rows of the
//! tasks themselves (ADR 0006: rows are never added or removed; an inactive inequality has infinite sides).
//! Inequality rows not written in a tick stay inactive; a cone not written in a tick is `0 ∈ K` (its rows of
//! `D` and `e` are zero), which every `x` satisfies. Nothing here allocates after [`QpAssembler::new`] or
//! [`QpAssembler::with_cones`].

use std::ops::Range;

use mrqp_tasks::{BlockRows, BoundRows, ConstraintRows, TaskRows, VariableBlock, VariableLayout};

use crate::problem::{QpDims, QpProblem, Tracked, widen};

/// An inconsistency between the rows given to a [`QpAssembler`] and its layout or capacity.
///
/// Plain data (no heap allocation), so that reporting it from the control loop allocates nothing.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AssemblyError {
    /// The rows were built over a layout with another number of variables.
    #[error("rows over {found} variables given to an assembler over {expected}")]
    LayoutMismatch {
        /// The assembler's `n`.
        expected: usize,
        /// The rows' `n`.
        found: usize,
    },
    /// A piece's columns do not fit in `x` or do not match the piece's width.
    #[error("variable block {block:?} has columns outside x or of the wrong width")]
    BadBlock {
        /// The block.
        block: VariableBlock,
    },
    /// A vector of the rows (right-hand side, weights, bounds) has another length than the rows.
    #[error("{what} has length {found}, expected {expected}")]
    WrongLength {
        /// Which vector.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Found length.
        found: usize,
    },
    /// More rows were added than the assembler was sized for.
    #[error("{what}: {requested} rows requested, {capacity} allocated")]
    CapacityExceeded {
        /// `"equality"`, `"inequality"` or `"cone"`.
        what: &'static str,
        /// Rows that would be used after this call.
        requested: usize,
        /// Rows allocated.
        capacity: usize,
    },
    /// A row passed to [`QpAssembler::add_equality`] has `lower != upper`.
    #[error("row {row} given as an equality has lower != upper")]
    NotAnEquality {
        /// Index of the row in the given rows.
        row: usize,
    },
    /// [`QpAssembler::finish`] found fewer equality rows than allocated.
    #[error("{written} of {capacity} equality rows written")]
    MissingEqualities {
        /// Rows written this tick.
        written: usize,
        /// Rows allocated.
        capacity: usize,
    },
    /// The rows given to [`QpAssembler::add_cone`] do not have the size of the next cone.
    #[error("cone {cone} has {expected} rows, {found} given")]
    ConeSize {
        /// Index of the cone being written.
        cone: usize,
        /// Its size.
        expected: usize,
        /// Rows given.
        found: usize,
    },
    /// A regularisation weight is negative or not finite.
    #[error("regularisation weight {0} must be finite and >= 0")]
    BadWeight(f64),
}

/// Builds the dense MRQP of one tick from task and constraint rows into a preallocated [`QpProblem`]
/// (see the [module docs](self)).
#[derive(Clone, Debug)]
pub struct QpAssembler {
    problem: QpProblem,
    force_columns: Vec<Range<usize>>,
    n_eq_used: usize,
    n_in_used: usize,
    n_cones_used: usize,
    n_soc_used: usize,
    /// Per column of `x`: the rows `[first, end)` holding the nonzeros of the task being added.
    spans: Vec<(usize, usize)>,
}

impl QpAssembler {
    /// An assembler over `layout` with exactly `n_eq` equality rows and room for `n_in` inequality rows per
    /// tick. Allocates the problem (`n × n` Hessian, `n_eq × n` and `n_in × n` constraint matrices).
    pub fn new(layout: &VariableLayout, n_eq: usize, n_in: usize) -> Self {
        Self::with_cones(layout, n_eq, n_in, &[])
    }

    /// As [`new`](Self::new), with second-order cones of the given sizes (`D` is `Σ k × n`), written each
    /// tick in this order by [`add_cone`](Self::add_cone).
    ///
    /// Sizes below 2 are not rejected here: the problem's [`validate`](QpProblem::validate) reports them
    /// ([`QpError::BadCone`](crate::QpError::BadCone)) when it is solved.
    pub fn with_cones(layout: &VariableLayout, n_eq: usize, n_in: usize, cone_sizes: &[usize]) -> Self {
        let force_columns = (0..layout.contacts().len())
            .filter_map(|c| layout.block(VariableBlock::Force(c)).ok())
            .collect();
        let n_soc = cone_sizes.iter().sum();
        // The problem tracks, per column of `H`, `A_eq`, `C`, `D`, the rows written since the last clear, so
        // that `clear` zeroes and `validate` checks only those (the rest of the dense problem stays zero).
        let mut problem =
            QpProblem::with_soc(QpDims::new(layout.n(), n_eq, n_in).with_soc(n_soc), cone_sizes);
        problem.track_writes();
        QpAssembler {
            problem,
            force_columns,
            n_eq_used: 0,
            n_in_used: 0,
            n_cones_used: 0,
            n_soc_used: 0,
            spans: vec![(0, 0); layout.n()],
        }
    }

    /// The problem's dimensions.
    pub fn dims(&self) -> QpDims {
        self.problem.dims()
    }

    /// Equality rows written since the last [`clear`](Self::clear).
    pub fn equality_rows_used(&self) -> usize {
        self.n_eq_used
    }

    /// Inequality rows written since the last [`clear`](Self::clear).
    pub fn inequality_rows_used(&self) -> usize {
        self.n_in_used
    }

    /// Cones written since the last [`clear`](Self::clear).
    pub fn cones_used(&self) -> usize {
        self.n_cones_used
    }

    /// Resets the problem (zero `H`, `g`, matrices, cone offsets; infinite bounds) and the row and cone
    /// counters. Only the entries written since the last clear are zeroed (the rows of each column that the
    /// tasks, rows and regularisations wrote): the dense problem is mostly zeros, which stay.
    pub fn clear(&mut self) {
        self.problem.clear_rows();
        self.n_eq_used = 0;
        self.n_in_used = 0;
        self.n_cones_used = 0;
        self.n_soc_used = 0;
    }

    fn check_rows(&self, j: &BlockRows) -> Result<(), AssemblyError> {
        let n = self.problem.dims().n;
        if j.ncols() != n {
            return Err(AssemblyError::LayoutMismatch {
                expected: n,
                found: j.ncols(),
            });
        }
        for b in j.blocks() {
            if b.columns.end > n || b.columns.len() != b.matrix.ncols() || b.matrix.nrows() != j.nrows() {
                return Err(AssemblyError::BadBlock { block: b.block });
            }
        }
        Ok(())
    }

    /// Adds a task's cost: `H += Jᵀ diag(w) J`, `g −= Jᵀ diag(w) r` over the task's blocks only.
    pub fn add_task(&mut self, task: &TaskRows) -> Result<(), AssemblyError> {
        let j = &task.jacobian;
        self.check_rows(j)?;
        let k = j.nrows();
        for (what, len) in [("task rhs", task.rhs.len()), ("task weights", task.weights.len())] {
            if len != k {
                return Err(AssemblyError::WrongLength {
                    what,
                    expected: k,
                    found: len,
                });
            }
        }
        let w = &task.weights;
        let r = &task.rhs;
        let blocks = j.blocks();
        // The nonzero row span of every column: task Jacobians are often sparse (a posture task is a
        // selection), and products of columns whose spans do not overlap are skipped.
        for p in blocks {
            for (a, c) in p.columns.clone().enumerate() {
                let col = p.matrix.col_as_slice(a);
                let first = col.iter().position(|&v| v != 0.0).unwrap_or(k);
                let end = col.iter().rposition(|&v| v != 0.0).map_or(first, |e| e + 1);
                self.spans[c] = (first, end);
            }
        }
        let spans = &self.spans;
        let (mut h, written) = self.problem.hessian_tracked();
        if let Some(written) = written {
            for (bi, pi) in blocks.iter().enumerate() {
                for pj in &blocks[..=bi] {
                    for c in pj.columns.clone() {
                        widen(&mut written[c], pi.columns.clone());
                    }
                    for c in pi.columns.clone() {
                        widen(&mut written[c], pj.columns.clone());
                    }
                }
            }
        }
        for (bi, pi) in blocks.iter().enumerate() {
            for pj in &blocks[..=bi] {
                // H[cols_i, cols_j] += P_iᵀ diag(w) P_j, mirrored into H[cols_j, cols_i].
                let same = std::ptr::eq(pi, pj);
                for (b, cb) in pj.columns.clone().enumerate() {
                    let (fj, ej) = spans[cb];
                    if fj >= ej {
                        continue;
                    }
                    let col_j = pj.matrix.col_as_slice(b);
                    let a_end = if same { b + 1 } else { pi.columns.len() };
                    for (a, ca) in pi.columns.clone().enumerate().take(a_end) {
                        let (fi, ei) = spans[ca];
                        let (lo, hi) = (fi.max(fj), ei.min(ej));
                        if lo >= hi {
                            continue;
                        }
                        let col_i = &pi.matrix.col_as_slice(a)[lo..hi];
                        let s = weighted_dot(col_i, &w[lo..hi], &col_j[lo..hi]);
                        if s != 0.0 {
                            h[(ca, cb)] += s;
                            if ca != cb {
                                h[(cb, ca)] += s;
                            }
                        }
                    }
                }
            }
        }
        let g = self.problem.gradient_mut();
        for p in blocks {
            for (a, ca) in p.columns.clone().enumerate() {
                let col = p.matrix.col_as_slice(a);
                let mut s = 0.0;
                for ((x, wt), ri) in col.iter().zip(w).zip(r) {
                    s += x * wt * ri;
                }
                g[ca] -= s;
            }
        }
        Ok(())
    }

    fn check_constraint(&self, c: &ConstraintRows) -> Result<(), AssemblyError> {
        self.check_rows(&c.jacobian)?;
        let k = c.jacobian.nrows();
        for (what, len) in [("lower sides", c.lower.len()), ("upper sides", c.upper.len())] {
            if len != k {
                return Err(AssemblyError::WrongLength {
                    what,
                    expected: k,
                    found: len,
                });
            }
        }
        Ok(())
    }

    /// Appends the rows `J x = b` (`b = lower = upper`, checked row by row) to `A_eq`, `b_eq`.
    pub fn add_equality(&mut self, rows: &ConstraintRows) -> Result<(), AssemblyError> {
        self.check_constraint(rows)?;
        let k = rows.nrows();
        let cap = self.problem.dims().n_eq;
        if self.n_eq_used + k > cap {
            return Err(AssemblyError::CapacityExceeded {
                what: "equality",
                requested: self.n_eq_used + k,
                capacity: cap,
            });
        }
        if let Some(row) = (0..k).find(|&i| rows.lower[i] != rows.upper[i]) {
            return Err(AssemblyError::NotAnEquality { row });
        }
        let r0 = self.n_eq_used;
        let (out, written) = self.problem.eq_tracked();
        copy_rows(&rows.jacobian, out, r0, written);
        self.problem.eq_rhs_mut()[r0..r0 + k].copy_from_slice(&rows.lower);
        self.n_eq_used += k;
        Ok(())
    }

    /// Appends the rows `lower ≤ J x ≤ upper` to `C`, `l`, `u`.
    pub fn add_inequality(&mut self, rows: &ConstraintRows) -> Result<(), AssemblyError> {
        self.check_constraint(rows)?;
        let k = rows.nrows();
        let cap = self.problem.dims().n_in;
        if self.n_in_used + k > cap {
            return Err(AssemblyError::CapacityExceeded {
                what: "inequality",
                requested: self.n_in_used + k,
                capacity: cap,
            });
        }
        let r0 = self.n_in_used;
        let (out, written) = self.problem.ineq_tracked();
        copy_rows(&rows.jacobian, out, r0, written);
        self.problem.ineq_lower_mut()[r0..r0 + k].copy_from_slice(&rows.lower);
        self.problem.ineq_upper_mut()[r0..r0 + k].copy_from_slice(&rows.upper);
        self.n_in_used += k;
        Ok(())
    }

    /// Writes `rows` again over the inequality rows `first .. first + k` (`k = rows.nrows()`) written this
    /// tick by an [`add_inequality`](Self::add_inequality) of rows with the same blocks (their columns are
    /// overwritten; the rows' other columns stay zero). For a refinement that changes a few rows of the
    /// assembled problem between two solves of one tick (the exact friction cones' cuts), without
    /// assembling it again. Error: rows past those written this tick.
    pub fn rewrite_inequality(&mut self, first: usize, rows: &ConstraintRows) -> Result<(), AssemblyError> {
        self.check_constraint(rows)?;
        let k = rows.nrows();
        if first + k > self.n_in_used {
            return Err(AssemblyError::CapacityExceeded {
                what: "rewritten inequality",
                requested: first + k,
                capacity: self.n_in_used,
            });
        }
        let (out, written) = self.problem.ineq_tracked();
        copy_rows(&rows.jacobian, out, first, written);
        self.problem.ineq_lower_mut()[first..first + k].copy_from_slice(&rows.lower);
        self.problem.ineq_upper_mut()[first..first + k].copy_from_slice(&rows.upper);
        Ok(())
    }

    /// Writes the next cone (in the order given to [`with_cones`](Self::with_cones)): its rows of `D` are
    /// `jacobian` (k × n, pieces over its blocks) and its part of `e` is `offset` (k), so that the constraint
    /// is `J x + e ∈ K_k`, i.e. `‖(J x + e)_{1..}‖ ≤ (J x + e)_0`.
    ///
    /// For the exact friction cone of a contact whose force variables are the force in the contact frame
    /// (tangential `x`, `y`, normal `z` components): `J = [[0, 0, μ], [1, 0, 0], [0, 1, 0]]` on the force
    /// block and `e = 0`.
    pub fn add_cone(&mut self, jacobian: &BlockRows, offset: &[f64]) -> Result<(), AssemblyError> {
        self.check_rows(jacobian)?;
        let k = jacobian.nrows();
        if offset.len() != k {
            return Err(AssemblyError::WrongLength {
                what: "cone offset",
                expected: k,
                found: offset.len(),
            });
        }
        let cap = self.problem.dims().n_soc;
        let Some(&size) = self.problem.soc_cones().get(self.n_cones_used) else {
            return Err(AssemblyError::CapacityExceeded {
                what: "cone",
                requested: self.n_soc_used + k,
                capacity: cap,
            });
        };
        if size != k {
            return Err(AssemblyError::ConeSize {
                cone: self.n_cones_used,
                expected: size,
                found: k,
            });
        }
        let r0 = self.n_soc_used;
        let (out, written) = self.problem.soc_tracked();
        copy_rows(jacobian, out, r0, written);
        self.problem.soc_offset_mut()[r0..r0 + k].copy_from_slice(offset);
        self.n_soc_used += k;
        self.n_cones_used += 1;
        Ok(())
    }

    /// Intersects the bounds on `bounds.block` with those already present: `lb = max(lb, lower)`,
    /// `ub = min(ub, upper)`.
    pub fn add_bounds(&mut self, bounds: &BoundRows) -> Result<(), AssemblyError> {
        let n = self.problem.dims().n;
        let k = bounds.columns.len();
        if bounds.columns.end > n {
            return Err(AssemblyError::BadBlock { block: bounds.block });
        }
        for (what, len) in [
            ("lower bounds", bounds.lower.len()),
            ("upper bounds", bounds.upper.len()),
        ] {
            if len != k {
                return Err(AssemblyError::WrongLength {
                    what,
                    expected: k,
                    found: len,
                });
            }
        }
        let cols = bounds.columns.clone();
        for (lb, &l) in self.problem.lower_bounds_mut()[cols.clone()]
            .iter_mut()
            .zip(&bounds.lower)
        {
            *lb = lb.max(l);
        }
        for (ub, &u) in self.problem.upper_bounds_mut()[cols]
            .iter_mut()
            .zip(&bounds.upper)
        {
            *ub = ub.min(u);
        }
        Ok(())
    }

    /// Adds `weight` to the diagonal of every force block of the layout (`½ w ‖λ‖²` in the objective).
    pub fn add_force_regularisation(&mut self, weight: f64) -> Result<(), AssemblyError> {
        if !(weight.is_finite() && weight >= 0.0) {
            return Err(AssemblyError::BadWeight(weight));
        }
        let (mut h, mut written) = self.problem.hessian_tracked();
        for cols in &self.force_columns {
            for c in cols.clone() {
                h[(c, c)] += weight;
                if let Some(w) = written.as_deref_mut() {
                    widen(&mut w[c], c..c + 1);
                }
            }
        }
        Ok(())
    }

    /// Adds `epsilon` to every diagonal entry of `H` (a small bias that keeps `H` positive definite).
    pub fn add_diagonal_regularisation(&mut self, epsilon: f64) -> Result<(), AssemblyError> {
        if !(epsilon.is_finite() && epsilon >= 0.0) {
            return Err(AssemblyError::BadWeight(epsilon));
        }
        let n = self.problem.dims().n;
        let (mut h, mut written) = self.problem.hessian_tracked();
        for i in 0..n {
            h[(i, i)] += epsilon;
            if let Some(w) = written.as_deref_mut() {
                widen(&mut w[i], i..i + 1);
            }
        }
        Ok(())
    }

    /// The problem as filled so far (for inspection; use [`finish`](Self::finish) before solving).
    pub fn problem(&self) -> &QpProblem {
        &self.problem
    }

    /// Checks that every equality row was written this tick and returns the problem.
    pub fn finish(&self) -> Result<&QpProblem, AssemblyError> {
        let cap = self.problem.dims().n_eq;
        if self.n_eq_used != cap {
            return Err(AssemblyError::MissingEqualities {
                written: self.n_eq_used,
                capacity: cap,
            });
        }
        Ok(&self.problem)
    }
}

/// `Σ a_i w_i b_i` with four partial sums (a single running sum is bound by the latency of one addition per
/// row; the task products of `H` are sums over up to a few hundred rows).
fn weighted_dot(a: &[f64], w: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(w.len()).min(b.len());
    let (a, w, b) = (&a[..n], &w[..n], &b[..n]);
    let mut acc = [0.0f64; 4];
    let (ca, cw, cb) = (a.chunks_exact(4), w.chunks_exact(4), b.chunks_exact(4));
    let (ra, rw, rb) = (ca.remainder(), cw.remainder(), cb.remainder());
    for ((x, wt), y) in ca.zip(cw).zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * wt[k] * y[k];
        }
    }
    let mut tail = 0.0;
    for ((x, wt), y) in ra.iter().zip(rw).zip(rb) {
        tail += x * wt * y;
    }
    (acc[0] + acc[2]) + (acc[1] + acc[3]) + tail
}

/// Writes the pieces of `j` into rows `r0 .. r0 + k` of `out` (the other columns of those rows stay as they
/// are: zero after a clear), widening each written column's row range and each written row's column range in
/// `written`.
fn copy_rows(j: &BlockRows, mut out: faer::MatMut<'_, f64>, r0: usize, mut written: Option<Tracked<'_>>) {
    let k = j.nrows();
    for p in j.blocks() {
        for (a, c) in p.columns.clone().enumerate() {
            let src = p.matrix.col_as_slice(a);
            if let Some(dst) = out.as_mut().col_mut(c).try_as_col_major_mut() {
                dst.as_slice_mut()[r0..r0 + k].copy_from_slice(&src[..k]);
            } else {
                for i in 0..k {
                    out[(r0 + i, c)] = src[i];
                }
            }
            if let Some((cols, _)) = written.as_mut() {
                widen(&mut cols[c], r0..r0 + k);
            }
        }
        if let Some((_, Some(rows))) = written.as_mut() {
            for r in &mut rows[r0..r0 + k] {
                widen(r, p.columns.clone());
            }
        }
    }
}
