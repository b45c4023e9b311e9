//! The dense QP problem type, its dimensions, validation and solution residuals.
//!
//! $$
//! \min_x \tfrac12 x^\top H x + g^\top x \quad\text{s.t.}\quad
//! A_{eq} x = b_{eq},\quad l \le C x \le u,\quad lb \le x \le ub,\quad
//! D x + e \in \mathcal K_{k_1} \times \dots \times \mathcal K_{k_p} ,
//! $$
//!
//! with the second-order (Lorentz) cones `K_k = { (s₀, s₁, …, s_{k−1}) | ‖(s₁, …, s_{k−1})‖ ≤ s₀ }`. The cone
//! rows are optional: a problem from [`QpProblem::new`] with [`QpDims::new`] has none, and it is then a plain
//! QP. Only the interior-point backend ([`ClarabelBackend`](crate::ClarabelBackend)) solves cone rows; the
//! active-set backend rejects them with [`QpError::Unsupported`].
//!
//! All storage is dense and column-major ([`faer::Mat`]); it is sized once by [`QpProblem::new`] (or
//! [`QpProblem::with_soc`]) and only its values are overwritten afterwards, so filling a problem each control
//! tick allocates nothing.

use faer::{Mat, MatMut, MatRef};
use mrqp_tasks::all_finite;

use crate::error::QpError;

/// Sizes of a [`QpProblem`].
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub struct QpDims {
    /// Number of variables `n`.
    pub n: usize,
    /// Number of equality rows `m_eq` (rows of `A_eq`).
    pub n_eq: usize,
    /// Number of two-sided inequality rows `m_in` (rows of `C`).
    pub n_in: usize,
    /// Number of second-order-cone rows `m_soc` (rows of `D`), the sum of the cone sizes of the problem
    /// (see [`QpProblem::with_soc`]). 0 for a plain QP.
    pub n_soc: usize,
}

impl QpDims {
    /// Dimensions `n` variables, `n_eq` equality rows, `n_in` two-sided inequality rows, no cone rows.
    pub fn new(n: usize, n_eq: usize, n_in: usize) -> Self {
        Self {
            n,
            n_eq,
            n_in,
            n_soc: 0,
        }
    }

    /// The same dimensions with `n_soc` second-order-cone rows (the sum of the cone sizes).
    #[must_use]
    pub fn with_soc(self, n_soc: usize) -> Self {
        Self { n_soc, ..self }
    }

    /// Total number of constraint rows seen by a solver: equalities, inequalities, one bound per variable and
    /// the cone rows.
    pub fn n_constraints(&self) -> usize {
        self.n_eq + self.n_in + self.n + self.n_soc
    }
}

/// A dense convex QP with equalities, two-sided inequality rows, box bounds and optional second-order cones.
///
/// Field meanings and shapes (`n = dims.n`, `m_eq = dims.n_eq`, `m_in = dims.n_in`, `m_soc = dims.n_soc`):
///
/// | accessor | symbol | shape | allowed values |
/// |---|---|---|---|
/// | [`hessian`](Self::hessian) | `H` | n × n | finite, symmetric (positive semi-definite) |
/// | [`gradient`](Self::gradient) | `g` | n | finite |
/// | [`eq_matrix`](Self::eq_matrix) | `A_eq` | m_eq × n | finite |
/// | [`eq_rhs`](Self::eq_rhs) | `b_eq` | m_eq | finite |
/// | [`ineq_matrix`](Self::ineq_matrix) | `C` | m_in × n | finite |
/// | [`ineq_lower`](Self::ineq_lower), [`ineq_upper`](Self::ineq_upper) | `l`, `u` | m_in | `l ≤ u`, `l < +∞`, `u > −∞`, ±∞ otherwise allowed |
/// | [`lower_bounds`](Self::lower_bounds), [`upper_bounds`](Self::upper_bounds) | `lb`, `ub` | n | same rules as `l`, `u` |
/// | [`soc_matrix`](Self::soc_matrix) | `D` | m_soc × n | finite |
/// | [`soc_offset`](Self::soc_offset) | `e` | m_soc | finite |
/// | [`soc_cones`](Self::soc_cones) | `k_1, …, k_p` | p | every `k_i ≥ 2`, `Σ k_i = m_soc`; fixed at construction |
///
/// The cone constraint is `D x + e ∈ K_{k_1} × … × K_{k_p}`: rows `r_i .. r_i + k_i` of `D x + e`
/// (`r_i = k_1 + … + k_{i−1}`) form the cone variable `s = (s₀, s₁, …)` of cone `i`, with `‖(s₁, …)‖ ≤ s₀`.
/// The cone sizes belong to the problem (they are not `Copy` data like [`QpDims`]); `dims.n_soc` only
/// counts the rows. A new problem has `D = 0`, `e = 0`, so every cone holds trivially (`s = 0` is the apex).
///
/// `H` is stored in full; backends read its **lower triangle** (entries `H[i, j]`, `i ≥ j`), and
/// [`validate`](Self::validate) checks that the upper triangle mirrors it.
/// A row with `l = u` is an equality; a row with both sides infinite is inactive.
/// A new problem is all zeros with infinite bounds and inequality sides.
#[derive(Clone, Debug)]
pub struct QpProblem {
    dims: QpDims,
    hessian: Mat<f64>,
    gradient: Vec<f64>,
    eq_matrix: Mat<f64>,
    eq_rhs: Vec<f64>,
    ineq_matrix: Mat<f64>,
    ineq_lower: Vec<f64>,
    ineq_upper: Vec<f64>,
    lower_bounds: Vec<f64>,
    upper_bounds: Vec<f64>,
    soc_matrix: Mat<f64>,
    soc_offset: Vec<f64>,
    soc_cones: Vec<usize>,
    /// `H` is symmetric by construction: zeros, or written since by mirrored updates only (the assembler's,
    /// through [`hessian_tracked`](Self::hessian_tracked)); [`hessian_mut`](Self::hessian_mut)
    /// clears it, and [`validate`](Self::validate) then checks the symmetry entry by entry.
    mirrored: bool,
    /// Per column of `H`, `A_eq`, `C` and `D`, the rows that may be nonzero, when tracked (an assembler's
    /// problem: written only through the crate-private tracked writers since it was zero); `None` when any
    /// entry may be nonzero (the public writers clear it). [`validate`](Self::validate) checks only the
    /// tracked rows, and [`clear_rows`](Self::clear_rows) zeroes only those.
    written: Option<Written>,
}

/// Per column of each matrix of a [`QpProblem`], the row range `[start, end)` written since it was zero
/// ([`NONE`] when none).
#[derive(Clone, Debug)]
pub(crate) struct Written {
    pub(crate) hessian: Vec<(usize, usize)>,
    pub(crate) eq: Vec<(usize, usize)>,
    pub(crate) ineq: Vec<(usize, usize)>,
    pub(crate) soc: Vec<(usize, usize)>,
    /// Per row of `A_eq`, the column range `[start, end)` written (the rest of the row is zero).
    pub(crate) eq_rows: Vec<(usize, usize)>,
    /// Per row of `C`, the column range `[start, end)` written.
    pub(crate) ineq_rows: Vec<(usize, usize)>,
}

/// A range `[start, end)` of rows (of a column) or of columns (of a row).
pub(crate) type Span = (usize, usize);

/// A matrix's tracked ranges for a writer: per column the rows, per row (when kept) the columns.
pub(crate) type Tracked<'a> = (&'a mut [(usize, usize)], Option<&'a mut [(usize, usize)]>);

/// No row written.
pub(crate) const NONE: (usize, usize) = (usize::MAX, 0);

/// Widens the written range `r` to cover `rows`.
pub(crate) fn widen(r: &mut (usize, usize), rows: std::ops::Range<usize>) {
    r.0 = r.0.min(rows.start);
    r.1 = r.1.max(rows.end);
}

impl QpProblem {
    /// Allocates a problem of the given dimensions: zero matrices and vectors, infinite bounds, no cones.
    ///
    /// With `dims.n_soc > 0` the cone rows are allocated but no cone is declared, which
    /// [`validate`](Self::validate) rejects: use [`with_soc`](Self::with_soc) for cone rows.
    pub fn new(dims: QpDims) -> Self {
        Self::with_soc(dims, &[])
    }

    /// Allocates a problem with second-order-cone rows: `cone_sizes` are `k_1, …, k_p`, in row order of
    /// `D`, and should sum to `dims.n_soc` (build `dims` with [`QpDims::with_soc`]). Zero values, infinite
    /// bounds, as [`new`](Self::new).
    ///
    /// The sizes are not checked here: [`validate`](Self::validate) (called by every backend's `solve`)
    /// rejects a cone of size below 2 ([`QpError::BadCone`]) and sizes whose sum is not `dims.n_soc`
    /// ([`QpError::DimensionMismatch`]).
    pub fn with_soc(dims: QpDims, cone_sizes: &[usize]) -> Self {
        let QpDims { n, n_eq, n_in, n_soc } = dims;
        Self {
            dims,
            hessian: Mat::zeros(n, n),
            gradient: vec![0.0; n],
            eq_matrix: Mat::zeros(n_eq, n),
            eq_rhs: vec![0.0; n_eq],
            ineq_matrix: Mat::zeros(n_in, n),
            ineq_lower: vec![f64::NEG_INFINITY; n_in],
            ineq_upper: vec![f64::INFINITY; n_in],
            lower_bounds: vec![f64::NEG_INFINITY; n],
            upper_bounds: vec![f64::INFINITY; n],
            soc_matrix: Mat::zeros(n_soc, n),
            soc_offset: vec![0.0; n_soc],
            soc_cones: cone_sizes.to_vec(),
            mirrored: true,
            written: None,
        }
    }

    /// Starts tracking the written rows of every column (the problem must be all zeros: a new or cleared
    /// one). Allocates the four range vectors (`n` each).
    pub(crate) fn track_writes(&mut self) {
        let n = self.dims.n;
        self.written = Some(Written {
            hessian: vec![NONE; n],
            eq: vec![NONE; n],
            ineq: vec![NONE; n],
            soc: vec![NONE; n],
            eq_rows: vec![NONE; self.dims.n_eq],
            ineq_rows: vec![NONE; self.dims.n_in],
        });
    }

    /// The written column range of every row of `A_eq` and of `C` when tracked (outside it a row is zero).
    pub(crate) fn row_ranges(&self) -> Option<(&[Span], &[Span])> {
        self.written.as_ref().map(|w| (&w.eq_rows[..], &w.ineq_rows[..]))
    }

    /// `H` (n × n), writable, for writers that keep it symmetric (every off-diagonal update written to both
    /// `H[i, j]` and `H[j, i]` with the same value: [`validate`](Self::validate) then skips its
    /// entry-by-entry symmetry check), with its tracked row ranges, which the writer widens over what it
    /// writes.
    pub(crate) fn hessian_tracked(&mut self) -> (MatMut<'_, f64>, Option<&mut [Span]>) {
        (
            self.hessian.as_mut(),
            self.written.as_mut().map(|w| &mut w.hessian[..]),
        )
    }

    /// `A_eq` with its tracked row ranges per column and column ranges per row, which the writer widens
    /// over what it writes.
    pub(crate) fn eq_tracked(&mut self) -> (MatMut<'_, f64>, Option<Tracked<'_>>) {
        (
            self.eq_matrix.as_mut(),
            self.written
                .as_mut()
                .map(|w| (&mut w.eq[..], Some(&mut w.eq_rows[..]))),
        )
    }

    /// `C` with its tracked ranges, as [`eq_tracked`](Self::eq_tracked).
    pub(crate) fn ineq_tracked(&mut self) -> (MatMut<'_, f64>, Option<Tracked<'_>>) {
        (
            self.ineq_matrix.as_mut(),
            self.written
                .as_mut()
                .map(|w| (&mut w.ineq[..], Some(&mut w.ineq_rows[..]))),
        )
    }

    /// `D` with its tracked row ranges per column (no column ranges per row).
    pub(crate) fn soc_tracked(&mut self) -> (MatMut<'_, f64>, Option<Tracked<'_>>) {
        (
            self.soc_matrix.as_mut(),
            self.written.as_mut().map(|w| (&mut w.soc[..], None)),
        )
    }

    /// The dimensions this problem was allocated with.
    pub fn dims(&self) -> QpDims {
        self.dims
    }

    /// `H` (n × n).
    pub fn hessian(&self) -> MatRef<'_, f64> {
        self.hessian.as_ref()
    }
    /// `H` (n × n), writable.
    pub fn hessian_mut(&mut self) -> MatMut<'_, f64> {
        self.mirrored = false;
        self.written = None;
        self.hessian.as_mut()
    }
    /// `H` as its owned dense storage (contiguous columns).
    pub(crate) fn hessian_mat(&self) -> &Mat<f64> {
        &self.hessian
    }
    /// `A_eq` as its owned dense storage (contiguous columns).
    pub(crate) fn eq_mat(&self) -> &Mat<f64> {
        &self.eq_matrix
    }
    /// `C` as its owned dense storage (contiguous columns).
    pub(crate) fn ineq_mat(&self) -> &Mat<f64> {
        &self.ineq_matrix
    }
    /// `g` (n).
    pub fn gradient(&self) -> &[f64] {
        &self.gradient
    }
    /// `g` (n), writable.
    pub fn gradient_mut(&mut self) -> &mut [f64] {
        &mut self.gradient
    }
    /// `A_eq` (m_eq × n).
    pub fn eq_matrix(&self) -> MatRef<'_, f64> {
        self.eq_matrix.as_ref()
    }
    /// `A_eq` (m_eq × n), writable.
    pub fn eq_matrix_mut(&mut self) -> MatMut<'_, f64> {
        self.written = None;
        self.eq_matrix.as_mut()
    }
    /// `b_eq` (m_eq).
    pub fn eq_rhs(&self) -> &[f64] {
        &self.eq_rhs
    }
    /// `b_eq` (m_eq), writable.
    pub fn eq_rhs_mut(&mut self) -> &mut [f64] {
        &mut self.eq_rhs
    }
    /// `C` (m_in × n).
    pub fn ineq_matrix(&self) -> MatRef<'_, f64> {
        self.ineq_matrix.as_ref()
    }
    /// `C` (m_in × n), writable.
    pub fn ineq_matrix_mut(&mut self) -> MatMut<'_, f64> {
        self.written = None;
        self.ineq_matrix.as_mut()
    }
    /// `l` (m_in).
    pub fn ineq_lower(&self) -> &[f64] {
        &self.ineq_lower
    }
    /// `l` (m_in), writable.
    pub fn ineq_lower_mut(&mut self) -> &mut [f64] {
        &mut self.ineq_lower
    }
    /// `u` (m_in).
    pub fn ineq_upper(&self) -> &[f64] {
        &self.ineq_upper
    }
    /// `u` (m_in), writable.
    pub fn ineq_upper_mut(&mut self) -> &mut [f64] {
        &mut self.ineq_upper
    }
    /// `lb` (n).
    pub fn lower_bounds(&self) -> &[f64] {
        &self.lower_bounds
    }
    /// `lb` (n), writable.
    pub fn lower_bounds_mut(&mut self) -> &mut [f64] {
        &mut self.lower_bounds
    }
    /// `ub` (n).
    pub fn upper_bounds(&self) -> &[f64] {
        &self.upper_bounds
    }
    /// `ub` (n), writable.
    pub fn upper_bounds_mut(&mut self) -> &mut [f64] {
        &mut self.upper_bounds
    }
    /// `D` (m_soc × n).
    pub fn soc_matrix(&self) -> MatRef<'_, f64> {
        self.soc_matrix.as_ref()
    }
    /// `D` (m_soc × n), writable.
    pub fn soc_matrix_mut(&mut self) -> MatMut<'_, f64> {
        self.written = None;
        self.soc_matrix.as_mut()
    }
    /// `e` (m_soc).
    pub fn soc_offset(&self) -> &[f64] {
        &self.soc_offset
    }
    /// `e` (m_soc), writable.
    pub fn soc_offset_mut(&mut self) -> &mut [f64] {
        &mut self.soc_offset
    }
    /// The cone sizes `k_1, …, k_p` in row order of `D` (empty for a plain QP).
    pub fn soc_cones(&self) -> &[usize] {
        &self.soc_cones
    }
    /// `true` when the problem has cone rows (`m_soc > 0` or a declared cone).
    pub fn has_soc(&self) -> bool {
        self.dims.n_soc > 0 || !self.soc_cones.is_empty()
    }

    /// Resets every value to the state of [`QpProblem::new`] (zeros, infinite bounds), without allocating.
    pub fn clear(&mut self) {
        self.hessian.fill(0.0);
        self.gradient.fill(0.0);
        self.eq_matrix.fill(0.0);
        self.eq_rhs.fill(0.0);
        self.ineq_matrix.fill(0.0);
        self.ineq_lower.fill(f64::NEG_INFINITY);
        self.ineq_upper.fill(f64::INFINITY);
        self.lower_bounds.fill(f64::NEG_INFINITY);
        self.upper_bounds.fill(f64::INFINITY);
        self.soc_matrix.fill(0.0);
        self.soc_offset.fill(0.0);
        self.mirrored = true;
        if let Some(w) = &mut self.written {
            for v in [
                &mut w.hessian,
                &mut w.eq,
                &mut w.ineq,
                &mut w.soc,
                &mut w.eq_rows,
                &mut w.ineq_rows,
            ] {
                v.fill(NONE);
            }
        }
    }

    /// As [`clear`](Self::clear), but when the written rows are tracked (an assembler's problem) zeroing
    /// only those rows of each column of `H`, `A_eq`, `C` and `D` (every other entry is zero already).
    pub(crate) fn clear_rows(&mut self) {
        let Some(w) = &mut self.written else {
            self.clear();
            return;
        };
        for (m, ranges) in [
            (&mut self.hessian, &mut w.hessian),
            (&mut self.eq_matrix, &mut w.eq),
            (&mut self.ineq_matrix, &mut w.ineq),
            (&mut self.soc_matrix, &mut w.soc),
        ] {
            for (j, &(s, e)) in ranges.iter().enumerate().take(m.ncols()) {
                if s < e {
                    m.col_as_slice_mut(j)[s..e].fill(0.0);
                }
            }
            ranges.fill(NONE);
        }
        w.eq_rows.fill(NONE);
        w.ineq_rows.fill(NONE);
        self.gradient.fill(0.0);
        self.eq_rhs.fill(0.0);
        self.ineq_lower.fill(f64::NEG_INFINITY);
        self.ineq_upper.fill(f64::INFINITY);
        self.lower_bounds.fill(f64::NEG_INFINITY);
        self.upper_bounds.fill(f64::INFINITY);
        self.soc_offset.fill(0.0);
        self.mirrored = true;
    }

    /// Tasks-style static Hessian regularisation: adds `added` to every diagonal entry `H[i, i] < threshold`.
    ///
    /// This changes the problem (it biases the solution); it is what the Tasks library does with
    /// `threshold = added = 1e-4`. The active-set backend does not need it for a positive semi-definite `H`
    /// (see [`ActiveSetSettings::regularization`](crate::ActiveSetSettings::regularization)).
    pub fn add_to_small_diagonal(&mut self, threshold: f64, added: f64) {
        for i in 0..self.dims.n {
            if self.hessian[(i, i)] < threshold {
                self.hessian[(i, i)] += added;
            }
        }
    }

    /// Checks the values: all matrix and vector entries finite where required, `H` symmetric (to a relative
    /// `1e-9`), every `l ≤ u` and `lb ≤ ub` with no NaN, no `+∞` lower side and no `−∞` upper side; `D` and
    /// `e` finite, every cone of size at least 2 ([`QpError::BadCone`]) and the cone sizes summing to
    /// `m_soc` ([`QpError::DimensionMismatch`] with `what = "soc cone sizes"`).
    ///
    /// Allocates nothing; on failure the error names the first offending entry.
    pub fn validate(&self) -> Result<(), QpError> {
        let n = self.dims.n;
        let w = self.written.as_ref();
        check_finite_mat("hessian", &self.hessian, w.map(|w| &w.hessian[..]))?;
        for j in 0..n {
            if self.mirrored {
                break;
            }
            for i in (j + 1)..n {
                let a = self.hessian[(i, j)];
                let b = self.hessian[(j, i)];
                if (a - b).abs() > 1e-9 * (1.0 + a.abs().max(b.abs())) {
                    return Err(QpError::AsymmetricHessian { row: i, col: j });
                }
            }
        }
        check_finite_vec("gradient", &self.gradient)?;
        check_finite_mat("eq_matrix", &self.eq_matrix, w.map(|w| &w.eq[..]))?;
        check_finite_vec("eq_rhs", &self.eq_rhs)?;
        check_finite_mat("ineq_matrix", &self.ineq_matrix, w.map(|w| &w.ineq[..]))?;
        check_sides("ineq", &self.ineq_lower, &self.ineq_upper)?;
        check_sides("bounds", &self.lower_bounds, &self.upper_bounds)?;
        if let Some(index) = self.soc_cones.iter().position(|&k| k < 2) {
            return Err(QpError::BadCone {
                index,
                size: self.soc_cones[index],
            });
        }
        let total: usize = self.soc_cones.iter().sum();
        if total != self.dims.n_soc {
            return Err(QpError::DimensionMismatch {
                what: "soc cone sizes",
                expected: self.dims.n_soc,
                found: total,
            });
        }
        check_finite_mat("soc_matrix", &self.soc_matrix, w.map(|w| &w.soc[..]))?;
        check_finite_vec("soc_offset", &self.soc_offset)?;
        Ok(())
    }

    /// Objective `½ xᵀ H x + gᵀ x` (uses the lower triangle of `H`). `x` must have length `n`.
    pub fn objective(&self, x: &[f64]) -> f64 {
        let n = self.dims.n;
        let mut quad = 0.0;
        for j in 0..n {
            let col = self.hessian.col_as_slice(j);
            let mut s = 0.5 * col[j] * x[j];
            for i in (j + 1)..n {
                s += col[i] * x[i];
            }
            quad += s * x[j];
        }
        quad + dot(&self.gradient, x)
    }

    /// Largest constraint violation of `x` (∞-norm over equalities, inequality rows and bounds; absolute),
    /// and over the cones `max(0, ‖(s₁, …)‖ − s₀)` with `s = D x + e` restricted to each cone.
    ///
    /// The cone part assumes valid cone sizes (see [`validate`](Self::validate)); cones past the rows of `D`
    /// are ignored.
    pub fn primal_residual(&self, x: &[f64]) -> f64 {
        let n = self.dims.n;
        let mut r: f64 = 0.0;
        rows_times(&self.eq_matrix, x, |i, v| {
            r = r.max((v - self.eq_rhs[i]).abs());
        });
        rows_times(&self.ineq_matrix, x, |i, c| {
            r = r.max(self.ineq_lower[i] - c).max(c - self.ineq_upper[i]);
        });
        for j in 0..n {
            r = r
                .max(self.lower_bounds[j] - x[j])
                .max(x[j] - self.upper_bounds[j]);
        }
        r.max(self.soc_violation(x))
    }

    /// Largest cone violation `max_i max(0, ‖(s₁, …)‖ − s₀)` of `s = D x + e` (0 without cones).
    pub fn soc_violation(&self, x: &[f64]) -> f64 {
        let d = self.soc_matrix.as_ref();
        let mut r: f64 = 0.0;
        let mut r0 = 0;
        for &k in &self.soc_cones {
            if k == 0 || r0 + k > self.dims.n_soc {
                break;
            }
            let s0 = row_dot(d, r0, x) + self.soc_offset[r0];
            let mut t2 = 0.0;
            for i in (r0 + 1)..(r0 + k) {
                let si = row_dot(d, i, x) + self.soc_offset[i];
                t2 += si * si;
            }
            r = r.max(t2.sqrt() - s0);
            r0 += k;
        }
        r
    }

    /// Stationarity residual `‖H x + g + A_eqᵀ y + Cᵀ z + w‖∞` for multipliers `y` (m_eq), `z` (m_in), `w` (n),
    /// written into `scratch` (length `n`) on the way. This is the sign convention of [`Multipliers`].
    ///
    /// The cone multipliers are taken as zero: for a problem with cone rows use
    /// [`dual_residual_soc`](Self::dual_residual_soc).
    ///
    /// [`Multipliers`]: crate::Multipliers
    pub fn dual_residual(&self, x: &[f64], y: &[f64], z: &[f64], w: &[f64], scratch: &mut [f64]) -> f64 {
        self.dual_residual_soc(x, y, z, w, &[], scratch)
    }

    /// Stationarity residual `‖H x + g + A_eqᵀ y + Cᵀ z + w − Dᵀ λ‖∞` with the cone multipliers `λ` (m_soc,
    /// each cone's part in its cone; an empty slice stands for `λ = 0`), written into `scratch` (length `n`).
    /// This is the sign convention of [`Multipliers`](crate::Multipliers).
    pub fn dual_residual_soc(
        &self,
        x: &[f64],
        y: &[f64],
        z: &[f64],
        w: &[f64],
        lambda: &[f64],
        scratch: &mut [f64],
    ) -> f64 {
        let QpDims { n, n_eq, n_in, .. } = self.dims;
        let n_soc = lambda.len().min(self.dims.n_soc);
        scratch.copy_from_slice(&self.gradient);
        for j in 0..n {
            let col = self.hessian.col_as_slice(j);
            // Column j of H from its lower triangle: H[i, j] for i ≥ j, H[j, i] for i < j.
            let xj = x[j];
            let mut s = col[j] * xj;
            for i in (j + 1)..n {
                scratch[i] += col[i] * xj;
                s += col[i] * x[i];
            }
            scratch[j] += s;
        }
        for j in 0..n {
            let mut s = w[j];
            let ce = self.eq_matrix.col_as_slice(j);
            for i in 0..n_eq {
                s += ce[i] * y[i];
            }
            let ci = self.ineq_matrix.col_as_slice(j);
            for i in 0..n_in {
                s += ci[i] * z[i];
            }
            let cd = self.soc_matrix.col_as_slice(j);
            for i in 0..n_soc {
                s -= cd[i] * lambda[i];
            }
            scratch[j] += s;
        }
        scratch.iter().fold(0.0, |m: f64, v| m.max(v.abs()))
    }
}

/// `Σ a_i b_i`.
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Row `i` of a column-major matrix times `x`.
pub(crate) fn row_dot(m: MatRef<'_, f64>, i: usize, x: &[f64]) -> f64 {
    let mut s = 0.0;
    for (j, xj) in x.iter().enumerate() {
        s += m[(i, j)] * xj;
    }
    s
}

/// The products of every row of `m` with `x`, row `i`'s given to `each(i, value)` in row order, each summed
/// over `j` in order like [`row_dot`], but read in stripes of 8 rows so that every cache line of a column is
/// used once (a row at a time strides through the column-major storage).
pub(crate) fn rows_times(m: &Mat<f64>, x: &[f64], mut each: impl FnMut(usize, f64)) {
    const STRIPE: usize = 8;
    let rows = m.nrows();
    let mut r0 = 0;
    while r0 < rows {
        let len = STRIPE.min(rows - r0);
        let mut acc = [0.0f64; STRIPE];
        for (j, &xj) in x.iter().enumerate().take(m.ncols()) {
            let col = &m.col_as_slice(j)[r0..r0 + len];
            for (a, c) in acc.iter_mut().zip(col) {
                *a += c * xj;
            }
        }
        for (k, a) in acc.iter().enumerate().take(len) {
            each(r0 + k, *a);
        }
        r0 += len;
    }
}

/// Checks every entry of `m`, or with `rows` (tracked writes) only each column's written rows: the others
/// are zero.
fn check_finite_mat(
    what: &'static str,
    m: &Mat<f64>,
    rows: Option<&[(usize, usize)]>,
) -> Result<(), QpError> {
    for j in 0..m.ncols() {
        let col = m.col_as_slice(j);
        let (s, e) = match rows {
            Some(r) => {
                let (s, e) = r.get(j).copied().unwrap_or((0, col.len()));
                (s.min(col.len()), e.min(col.len()))
            }
            None => (0, col.len()),
        };
        if s >= e || all_finite(&col[s..e]) {
            continue;
        }
        if let Some(i) = col[s..e].iter().position(|x| !x.is_finite()).map(|i| s + i) {
            return Err(QpError::NonFinite { what, row: i, col: j });
        }
    }
    Ok(())
}

fn check_finite_vec(what: &'static str, v: &[f64]) -> Result<(), QpError> {
    if all_finite(v) {
        return Ok(());
    }
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(QpError::NonFinite { what, row: i, col: 0 }),
        None => Ok(()),
    }
}

fn check_sides(what: &'static str, lo: &[f64], hi: &[f64]) -> Result<(), QpError> {
    for (i, (&l, &u)) in lo.iter().zip(hi).enumerate() {
        if l.is_nan() || u.is_nan() || l == f64::INFINITY || u == f64::NEG_INFINITY {
            return Err(QpError::InvalidBound {
                what,
                index: i,
                lower: l,
                upper: u,
            });
        }
        if l > u {
            return Err(QpError::InconsistentBounds {
                what,
                index: i,
                lower: l,
                upper: u,
            });
        }
    }
    Ok(())
}
