//! A dense dual active-set backend with warm starts and block-diagonal Hessian factorisation.
//!
//! # Algorithm
//!
//! The method is the dual active-set method of Goldfarb and Idnani (*A numerically stable dual method for
//! solving strictly convex quadratic programs*, Math. Programming 27, 1983) in the range-space form of
//! DAQP (Arnström, Bemporad, Axehill, *A dual active-set solver for embedded quadratic programming using
//! recursive LDLᵀ updates*, IEEE TAC 67(8), 2022). With `H = L Lᵀ` and the unconstrained minimiser
//! `x_u = −H⁻¹ g`, the substitution `v = Lᵀ (x − x_u)` turns the QP into the least-distance problem
//!
//! $$ \min_v \tfrac12 \|v\|^2 \quad\text{s.t.}\quad l_i - a_i^\top x_u \le m_i^\top v \le u_i - a_i^\top x_u,
//! \qquad m_i = L^{-1} a_i , $$
//!
//! over every constraint row `a_i` (equalities, inequality rows and bounds alike). For a working set `W` of
//! active rows (each at one side), the multipliers solve `S λ* = −b̃_W` with `S = M_W M_Wᵀ`, whose Cholesky
//! factor is updated by one row when a constraint enters `W` and by Givens rotations when one leaves.
//! Each iteration either takes the full dual step (`λ = λ*`, then adds the most violated constraint) or a
//! partial step to the first multiplier that would change sign (and removes that constraint). A constraint
//! that is linearly dependent on `W` takes a pure dual step along the null-space direction; when no
//! multiplier blocks it, that direction is a certificate of primal infeasibility (see *Infeasibility*).
//! Equalities (and rows with `l = u`) are always in `W` and have free multipliers.
//!
//! # Structure and warm starts
//!
//! * `H` is split into its diagonal blocks (contiguous ranges with no coupling between them, found from the
//!   nonzeros of each solve), and each block is factorised separately: for a multi-robot QP the entities'
//!   acceleration blocks and the diagonal force-regularisation block factorise in a fraction of the dense
//!   cost, and a column `m_i = L⁻¹ a_i` is a forward substitution over the blocks its row touches. Columns
//!   are formed on demand, when their constraint enters the working set; the violation test of the others
//!   reads the original rows (`a_iᵀ x`), so the rows that never become active cost one dot product per
//!   iteration.
//! * With [`ActiveSetSettings::warm_start`], a solve starts from the working set of the previous solve
//!   (constraints re-added with zero multipliers, which is dual feasible), so that a tick whose active set
//!   did not change needs one factorisation and no add/remove iterations. The working set of a solve found
//!   infeasible (the rows of its certificate) is kept too: a next tick that is still infeasible finds its
//!   certificate again in a few changes instead of rebuilding it.
//!
//! # Positive semi-definite `H`
//!
//! A diagonal block whose Cholesky factorisation fails or has a pivot below
//! [`ActiveSetSettings::pivot_tolerance`] times its largest diagonal entry is factorised with
//! `ρ = `[`ActiveSetSettings::regularization`] added to its diagonal (`E = ρ I` on that block), and the
//! solve becomes a proximal-point iteration
//! `x_{k+1} = argmin ½xᵀHx + gᵀx + ½(x − x_k)ᵀE(x − x_k)` over the constraints, each pass warm-started from
//! the previous one (the factorisations do not change, only `x_u`). Its fixed point is a solution of the
//! original, unregularised problem; when the steps `x_{k+1} − x_k` settle on a direction `d` with `Hd ≈ 0`,
//! `gᵀd < 0` that keeps every constraint satisfied, the problem is reported dual infeasible (unbounded).
//! For a positive definite `H` there is a single pass and the result is exact.
//!
//! `E` changes the objective only: every pass has the original constraints, so a primal-infeasible problem
//! is already found infeasible by the first pass (below), never by passes that fail to converge.
//!
//! # Infeasibility
//!
//! Take multipliers `y` with `y_i ≥ 0` on upper sides (`a_iᵀx ≤ u_i`), `y_i ≤ 0` on lower sides
//! (`a_iᵀx ≥ l_i`), free on equalities, and `b_i` the matching side: every feasible `x` has
//! `(Aᵀy)ᵀx ≤ bᵀy`, so `Aᵀy = 0`, `bᵀy < 0` proves there is none (Farkas). The unblocked dependent step
//! supplies `y`: the violated row `j` (side sign `σ`) with `m_j = M_Wᵀ c` gives `y_j = σ`, `y_W = −σ c`
//! (`m = L⁻¹a`, so `a_j = A_Wᵀ c` too), with the signs right because no multiplier blocks, and, as `W` holds
//! with equality, `bᵀy = −σ (a_jᵀx − b_j) < 0` at the current point. Since `c` comes out of a factorisation
//! and a dependency tolerance, the certificate is checked on the original data before `PrimalInfeasible` is
//! reported: with any residual, `(Aᵀy)ᵀx ≤ bᵀy` still excludes every `x` with `‖x‖₁ < R = −bᵀy / ‖Aᵀy‖∞`,
//! and it is accepted when
//!
//! $$ R \ge \frac{1}{\varepsilon}\,\frac{\sum_i |y_i|(1 + |b_i|)}{\max_k \sum_i |y_i a_{ik}|} ,
//! \qquad \varepsilon = \texttt{infeasibility\_tolerance} , $$
//!
//! the right-hand side being `1/ε` times the size of `x` at which the rows of the certificate reach their
//! bounds. The check costs one pass over the rows of `W`, once. Reaching the certificate takes the
//! working-set changes that build it (about 160 from a cold start for the 228-variable whole-body QP of the
//! cascade squat test in `mrqp`, whose contact forces would have to pull, against one for a feasible tick),
//! so an infeasible solve costs several feasible ones; [`ActiveSetSettings::time_limit`] bounds it.
//!
//! # Redundant rows
//!
//! Rows that are linear combinations of others are common in multi-robot QPs: an object held by two hands,
//! each grasp three points of three rows each, has more equality rows than its six coordinates. Such a row
//! is skipped when the working set is built (it is dependent), and its value at the solution is that of the
//! combination it depends on, up to rounding, which can exceed the primal tolerance on its own (measured:
//! 1.3e-8 on a grasp row of norm 100 of the three-entity QP, against a tolerance of 1e-9). The dependent step
//! then finds no blocking multiplier, and the check above cannot certify an infeasibility that is not
//! there. When the certificate's margin is within the rows' own scale times the primal tolerance,
//! `−bᵀy ≤ primal_tolerance · Σ_i |y_i|(1 + |b_i|)`, the row is consistent with the working set and is left
//! out of the violation test for the rest of the solve (`b` then holds to rounding, which the reported
//! primal residual shows). A certificate that is neither accepted nor within that margin is reported as
//! [`SolveStatus::NumericalError`].
//!
//! # Cycling
//!
//! Rows nearly dependent on the working set, below [`ActiveSetSettings::dependency_tolerance`] but not in
//! exact arithmetic, can make the method cycle. Exact-cone cuts about 1e-3 rad apart at one contact point are
//! such rows: three cut normals `(a_i, −μ)` at angles `δ` apart leave the third a squared distance of about
//! `μ² δ⁴` from the plane of the other two, 1e-12 of its norm at `δ = 1e-3`. The measured case: row `j` is
//! violated, dependent, and its dependent step removes row `k`; `j` then enters; `k` is then violated,
//! dependent, and its step removes `j`; and so on without end. The inner loop stops at the third reversal
//! of such a swap in a row and the solve reports [`SolveStatus::NumericalError`], instead of running to
//! [`ActiveSetSettings::max_iterations`]. The caller decides what to do (the controller's exact cones start
//! again from their squares).
//!
//! # Allocation
//!
//! [`setup`](QpBackend::setup) allocates every workspace; [`solve`](QpBackend::solve) allocates nothing
//! (a test with a counting global allocator checks it).

use std::time::{Duration, Instant};

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{LltRegularization, cholesky_in_place, cholesky_in_place_scratch};
use faer::{Mat, MatMut, Par};

use crate::backend::{Multipliers, QpBackend, SolveReport, SolveStatus, check_problem};
use crate::error::QpError;
use crate::problem::{QpDims, QpProblem};

/// Settings of [`ActiveSetBackend`].
#[derive(Clone, Debug, PartialEq)]
pub struct ActiveSetSettings {
    /// Start each solve from the working set of the previous one.
    pub warm_start: bool,
    /// Maximum number of working-set changes (additions and removals) in one solve, over all proximal passes.
    pub max_iterations: u32,
    /// A constraint counts as violated when it is off by more than `primal_tolerance · (1 + |bound|)`.
    pub primal_tolerance: f64,
    /// A constraint is linearly dependent on the working set when its component orthogonal to the working
    /// set's rows (in the metric of `H⁻¹`) has squared norm below `dependency_tolerance` times its own.
    pub dependency_tolerance: f64,
    /// A Hessian block is treated as singular when a Cholesky pivot falls below `pivot_tolerance` times the
    /// block's largest diagonal entry.
    pub pivot_tolerance: f64,
    /// Proximal weight `ρ` added to the diagonal of singular Hessian blocks (see the module docs). Must be
    /// positive.
    pub regularization: f64,
    /// Proximal passes stop when the proximal term's share of the stationarity residual is small:
    /// `‖E (x_{k+1} − x_k)‖∞ ≤ proximal_tolerance · (1 + ‖g‖∞)`.
    pub proximal_tolerance: f64,
    /// Maximum proximal passes.
    pub max_proximal_iterations: u32,
    /// Iterative-refinement steps on the multipliers at the end of each pass: the working-set rows are
    /// re-evaluated with the original data (`A_W x − b_W`) and the multipliers corrected with the factor of
    /// `S`. Improves the working-set residuals of ill-conditioned problems (tiny force regularisation).
    pub refinement_steps: u32,
    /// Acceptance of a Farkas certificate of primal infeasibility (see the module docs, *Infeasibility*): a
    /// combination `y` of the rows with `Aᵀy ≈ 0` and `bᵀy < 0` proves that no feasible point has
    /// `‖x‖₁ < −bᵀy / ‖Aᵀy‖∞`; the problem is reported infeasible when that radius is at least
    /// `1 / infeasibility_tolerance` times the certificate's own scale
    /// `Σ |y_i| (1 + |b_i|) / max_k Σ_i |y_i a_ik|`. Must be in `(0, 1)`.
    pub infeasibility_tolerance: f64,
    /// Wall-time limit of one solve; `None` for no limit. Checked before the factorisations and at every
    /// working-set change and proximal pass; a solve that reaches it reports [`SolveStatus::MaxTime`].
    pub time_limit: Option<Duration>,
}

impl Default for ActiveSetSettings {
    fn default() -> Self {
        Self {
            warm_start: true,
            max_iterations: 10_000,
            primal_tolerance: 1e-9,
            dependency_tolerance: 1e-12,
            pivot_tolerance: 1e-12,
            regularization: 1e-4,
            proximal_tolerance: 1e-11,
            max_proximal_iterations: 500,
            refinement_steps: 3,
            infeasibility_tolerance: 1e-6,
            time_limit: None,
        }
    }
}

impl ActiveSetSettings {
    fn validate(&self) -> Result<(), QpError> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if !pos(self.primal_tolerance) {
            return Err(QpError::BadSetting("primal_tolerance"));
        }
        if !pos(self.dependency_tolerance) || self.dependency_tolerance >= 1.0 {
            return Err(QpError::BadSetting("dependency_tolerance"));
        }
        if !pos(self.pivot_tolerance) || self.pivot_tolerance >= 1.0 {
            return Err(QpError::BadSetting("pivot_tolerance"));
        }
        if !pos(self.regularization) {
            return Err(QpError::BadSetting("regularization"));
        }
        if !pos(self.proximal_tolerance) {
            return Err(QpError::BadSetting("proximal_tolerance"));
        }
        if !pos(self.infeasibility_tolerance) || self.infeasibility_tolerance >= 1.0 {
            return Err(QpError::BadSetting("infeasibility_tolerance"));
        }
        if self.max_iterations == 0 {
            return Err(QpError::BadSetting("max_iterations"));
        }
        if self.max_proximal_iterations == 0 {
            return Err(QpError::BadSetting("max_proximal_iterations"));
        }
        Ok(())
    }
}

/// Which side of a constraint is active.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum ActiveSide {
    /// At its lower side (`l_i`, `lb_j`): multiplier `≤ 0`.
    Lower,
    /// At its upper side (`u_i`, `ub_j`): multiplier `≥ 0`.
    Upper,
    /// An equality (or `l = u`): free multiplier, never leaves the working set.
    Equal,
}

impl ActiveSide {
    /// `+1` for upper, `−1` for lower, `0` for equal.
    fn sign(self) -> f64 {
        match self {
            Self::Lower => -1.0,
            Self::Upper => 1.0,
            Self::Equal => 0.0,
        }
    }
}

/// One member of a working set. Constraint indices run over equality rows `0..m_eq`, then inequality rows
/// `m_eq..m_eq + m_in`, then bounds `m_eq + m_in..m_eq + m_in + n`.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub struct ActiveConstraint {
    /// Constraint index (see the type docs).
    pub index: usize,
    /// Active side.
    pub side: ActiveSide,
}

/// What the Farkas check makes of a dependent step that no multiplier blocks.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Certificate {
    /// The rows are inconsistent: the problem is infeasible.
    Infeasible,
    /// The violated row is the working-set combination it depends on, to the primal tolerance: a redundant
    /// row that rounding left slightly violated (see the module docs, *Redundant rows*).
    Redundant,
    /// Neither shown infeasible nor consistent.
    Uncertified,
}

/// Why an inner loop stopped.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Inner {
    Optimal,
    Infeasible,
    /// A dependent step that no multiplier blocks, whose Farkas certificate did not pass the check.
    Uncertified,
    /// Two rows that are nearly dependent on the working set replaced each other by dependent steps
    /// [`CYCLE_REVERSALS`] times in a row (see the module docs, *Cycling*).
    Cycling,
    MaxIterations,
    MaxTime,
}

/// Consecutive exact reversals of one dependent swap (row `j` in for `k`, then `k` in for `j`) after which an
/// inner loop stops as cycling. In exact arithmetic the dual objective grows at every such step and no
/// reversal repeats; one reversal can be legitimate, three in a row were only seen as an endless 2-cycle.
const CYCLE_REVERSALS: u32 = 3;

/// All per-solve storage, allocated by `setup`.
struct Workspace {
    n: usize,
    n_eq: usize,
    n_gen: usize,
    n_tot: usize,
    /// Cholesky factors of the diagonal blocks of `H + E` (lower triangles, n × n).
    lh: Mat<f64>,
    /// Block boundaries: block `b` is `block_start[b]..block_start[b + 1]`.
    block_start: Vec<usize>,
    /// Block index of each variable.
    block_of: Vec<usize>,
    /// Proximal diagonal `E` (0 on positive definite blocks).
    reg: Vec<f64>,
    /// Columns `m_i = L⁻¹ a_i` for every constraint (n × n_tot), formed on demand.
    mt: Mat<f64>,
    /// The general rows `a_i` themselves as columns (n × n_gen): the original data, read contiguously by
    /// the refinement and the residuals.
    at: Mat<f64>,
    /// Nonzero column range of each general row `a_i`.
    raw_range: Vec<(usize, usize)>,
    /// The block structure and the transposed rows of this solve are formed (the residuals may use them).
    formed: bool,
    col_ready: Vec<bool>,
    /// Nonzero row range of each column of `mt`.
    col_range: Vec<(usize, usize)>,
    col_norm2: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    g_eff: Vec<f64>,
    xu: Vec<f64>,
    /// `a_iᵀ x_u` for the general rows.
    axu: Vec<f64>,
    x: Vec<f64>,
    x_center: Vec<f64>,
    step_prev: Vec<f64>,
    v: Vec<f64>,
    /// Working set.
    w_idx: Vec<usize>,
    w_side: Vec<ActiveSide>,
    lam: Vec<f64>,
    in_w: Vec<bool>,
    /// Rows found redundant in this solve (dependent on the working set and consistent with it): left out
    /// of the violation test until the next solve.
    redundant: Vec<bool>,
    /// Cholesky factor of `S = M_W M_Wᵀ`, column-major with leading dimension `n` (leading q × q used).
    ls: Vec<f64>,
    /// Unit-`∞`-norm direction for the unboundedness test.
    dir: Vec<f64>,
    lam_star: Vec<f64>,
    r: Vec<f64>,
    stack: MemBuffer,
    /// Working set kept for the next warm start.
    saved: Vec<ActiveConstraint>,
    /// Initial working-set candidates (equalities, then warm-start members).
    candidates: Vec<ActiveConstraint>,
}

impl Workspace {
    fn new(dims: QpDims) -> Self {
        let QpDims { n, n_eq, n_in, .. } = dims;
        let n_gen = n_eq + n_in;
        let n_tot = n_gen + n;
        Self {
            n,
            n_eq,
            n_gen,
            n_tot,
            lh: Mat::zeros(n, n),
            block_start: Vec::with_capacity(n + 1),
            block_of: vec![0; n],
            reg: vec![0.0; n],
            mt: Mat::zeros(n, n_tot),
            at: Mat::zeros(n, n_gen),
            raw_range: vec![(0, 0); n_gen],
            formed: false,
            col_ready: vec![false; n_tot],
            col_range: vec![(0, 0); n_tot],
            col_norm2: vec![0.0; n_tot],
            lo: vec![0.0; n_tot],
            hi: vec![0.0; n_tot],
            g_eff: vec![0.0; n],
            xu: vec![0.0; n],
            axu: vec![0.0; n_gen],
            x: vec![0.0; n],
            x_center: vec![0.0; n],
            step_prev: vec![0.0; n],
            v: vec![0.0; n],
            w_idx: Vec::with_capacity(n),
            w_side: Vec::with_capacity(n),
            lam: Vec::with_capacity(n),
            in_w: vec![false; n_tot],
            redundant: vec![false; n_tot],
            ls: vec![0.0; n * n],
            dir: vec![0.0; n],
            lam_star: vec![0.0; n],
            r: vec![0.0; n],
            stack: MemBuffer::new(cholesky_in_place_scratch::<f64>(n, Par::Seq, Default::default())),
            saved: Vec::with_capacity(n),
            candidates: Vec::with_capacity(n_tot),
        }
    }

    fn q(&self) -> usize {
        self.w_idx.len()
    }

    /// Factorises the `n × n` identity in the storage of `S` once: faer's matrix-product kernels, which its
    /// factorisation calls from some size on, make a buffer of their own on a thread's first use, so that
    /// this is done here, in `setup`, and not in a later solve (on the thread that calls `setup`).
    fn prime_kernels(&mut self) {
        let n = self.n;
        self.ls.fill(0.0);
        for k in 0..n {
            self.ls[k + k * n] = 1.0;
        }
        let s_mat = MatMut::from_column_major_slice_with_stride_mut(&mut self.ls[..], n, n, n.max(1));
        let stack = MemStack::new(&mut self.stack);
        // The identity always factorises; the result is not used.
        let _ = cholesky_in_place(
            s_mat,
            LltRegularization::default(),
            Par::Seq,
            stack,
            Default::default(),
        );
        self.ls.fill(0.0);
    }

    /// Copies the constraint sides of `problem` (equalities have `lo = hi = b`).
    fn load_sides(&mut self, problem: &QpProblem) {
        let (n_eq, n_gen) = (self.n_eq, self.n_gen);
        self.lo[..n_eq].copy_from_slice(problem.eq_rhs());
        self.hi[..n_eq].copy_from_slice(problem.eq_rhs());
        self.lo[n_eq..n_gen].copy_from_slice(problem.ineq_lower());
        self.hi[n_eq..n_gen].copy_from_slice(problem.ineq_upper());
        self.lo[n_gen..].copy_from_slice(problem.lower_bounds());
        self.hi[n_gen..].copy_from_slice(problem.upper_bounds());
    }

    /// Splits `H` into uncoupled contiguous diagonal blocks and factorises each; singular blocks get `ρ I`.
    /// Returns `false` if a block cannot be factorised even with regularisation.
    fn factor_hessian(&mut self, problem: &QpProblem, settings: &ActiveSetSettings) -> bool {
        let n = self.n;
        let h = problem.hessian();
        self.block_start.clear();
        self.block_start.push(0);
        let hm = problem.hessian_mat();
        let mut reach = 0;
        for j in 0..n {
            // Rows below the current reach cannot move it: scan only below.
            let from = reach.max(j) + 1;
            let last = if from < n {
                last_nonzero(&hm.col_as_slice(j)[from..]).map_or(j, |p| from + p)
            } else {
                j
            };
            reach = reach.max(last);
            if reach == j {
                self.block_start.push(j + 1);
            }
        }
        let stack = MemStack::new(&mut self.stack);
        for b in 0..self.block_start.len() - 1 {
            let (s, e) = (self.block_start[b], self.block_start[b + 1]);
            let len = e - s;
            self.block_of[s..e].fill(b);
            let mut max_diag: f64 = 0.0;
            for k in s..e {
                max_diag = max_diag.max(h[(k, k)].abs());
            }
            let mut ok = false;
            for attempt in 0..2 {
                let rho = if attempt == 0 {
                    0.0
                } else {
                    settings.regularization
                };
                // The block's lower triangle, a column slice at a time.
                for c in s..e {
                    let dst = &mut self.lh.col_as_slice_mut(c)[c..e];
                    dst.copy_from_slice(&hm.col_as_slice(c)[c..e]);
                    dst[0] += rho;
                }
                let mut blk = self.lh.as_mut().submatrix_mut(s, s, len, len);
                let factored = cholesky_in_place(
                    blk.as_mut(),
                    LltRegularization::default(),
                    Par::Seq,
                    stack,
                    Default::default(),
                )
                .is_ok();
                let threshold = settings.pivot_tolerance * max_diag.max(rho);
                if factored
                    && (0..len).all(|k| blk[(k, k)] * blk[(k, k)] > threshold && blk[(k, k)].is_finite())
                {
                    self.reg[s..e].fill(rho);
                    ok = true;
                    break;
                }
            }
            if !ok {
                return false;
            }
        }
        true
    }

    /// Prepares the general rows (equalities and inequality rows): transposed into `at` (stripes of rows, so
    /// that reads and writes stay in cache) with their nonzero column ranges. Their columns `m_i = L⁻¹ a_i`
    /// are formed on demand ([`ensure_column`](Self::ensure_column)): only the rows that enter the working
    /// set need them (the equalities, and the inequality rows found violated), the others are evaluated on
    /// the original data.
    fn prepare_rows(&mut self, problem: &QpProblem) {
        let (n, n_eq, n_gen) = (self.n, self.n_eq, self.n_gen);
        if let Some((eq_rows, in_rows)) = problem.row_ranges() {
            // An assembled problem: each row is zero outside its written columns, so only those are copied
            // and scanned. The entries of `at` outside a row's range are not written (they may hold an
            // earlier solve's values): every reader of `at` stays within the row's nonzero range.
            for (i, &span) in eq_rows.iter().chain(in_rows).enumerate().take(n_gen) {
                self.load_row(problem, i, span);
            }
        } else {
            transpose_into(problem.eq_mat(), &mut self.at, 0);
            transpose_into(problem.ineq_mat(), &mut self.at, n_eq);
            for i in 0..n_gen {
                let a = self.at.col_as_slice(i);
                let first = first_nonzero(a).unwrap_or(n);
                let last = last_nonzero(a).map_or(first, |p| p + 1).max(first);
                self.raw_range[i] = (first, last);
            }
        }
        self.col_ready.fill(false);
    }

    /// Copies general row `i` (an equality for `i < n_eq`, else inequality row `i − n_eq`) of `problem`,
    /// within its columns `span` (outside them the row is zero), into `at`, and sets its nonzero range.
    fn load_row(&mut self, problem: &QpProblem, i: usize, (s, e): (usize, usize)) {
        let n = self.n;
        let (src, r) = if i < self.n_eq {
            (problem.eq_mat(), i)
        } else {
            (problem.ineq_mat(), i - self.n_eq)
        };
        let (s, e) = (s.min(n), e.min(n));
        if s >= e {
            self.raw_range[i] = (n, n);
            return;
        }
        self.at
            .as_mut()
            .col_mut(i)
            .subrows_mut(s, e - s)
            .copy_from(src.as_ref().row(r).subcols(s, e - s).transpose());
        let a = &self.at.col_as_slice(i)[s..e];
        self.raw_range[i] = match first_nonzero(a) {
            Some(f) => (s + f, s + last_nonzero(a).map_or(f, |p| p) + 1),
            None => (n, n),
        };
    }

    /// Forms `m_i = L⁻¹ a_i` of general row `i` (`L⁻¹` is block diagonal: a forward substitution over the
    /// blocks its range touches, from its first nonzero on) and `a_iᵀ x_u`.
    fn form_general_column(&mut self, i: usize) {
        let (first, last) = self.raw_range[i];
        if first >= last {
            self.col_range[i] = (first, first);
            self.col_norm2[i] = 0.0;
            self.axu[i] = 0.0;
            return;
        }
        let stop = self.block_start[self.block_of[last - 1] + 1];
        let (lh, at) = (&self.lh, &self.at);
        let col = self.mt.col_as_slice_mut(i);
        // The row is zero past `last` (and `at` is only meaningful within the row's range).
        col[first..last].copy_from_slice(&at.col_as_slice(i)[first..last]);
        col[last..stop].fill(0.0);
        let mut k = first;
        while k < stop {
            let e = self.block_start[self.block_of[k] + 1];
            if e - k == 1 && self.block_start[self.block_of[k]] == k {
                // A 1 × 1 block (a diagonal force regularisation has one per coefficient).
                col[k] /= lh[(k, k)];
            } else {
                for c in k..e {
                    let yc = col[c];
                    if yc == 0.0 {
                        continue;
                    }
                    let lc = lh.col_as_slice(c);
                    let yc = yc / lc[c];
                    col[c] = yc;
                    for (r, &l) in col[c + 1..e].iter_mut().zip(&lc[c + 1..e]) {
                        *r -= l * yc;
                    }
                }
            }
            k = e;
        }
        let end = last_nonzero(&col[first..stop]).map_or(first, |p| first + p + 1);
        self.col_range[i] = (first, end);
        self.col_norm2[i] = dot(&col[first..end], &col[first..end]);
        self.axu[i] = self.row_value(i, &self.xu);
    }

    /// `a_iᵀ x` of general row `i` on the original data.
    fn row_value(&self, i: usize, x: &[f64]) -> f64 {
        let (s, e) = self.raw_range[i];
        dot(&self.at.col_as_slice(i)[s..e], &x[s..e])
    }

    /// `½ xᵀ H x + gᵀ x` over the diagonal blocks of `H` (zero outside them, as the factorisation found).
    fn objective(&self, problem: &QpProblem, x: &[f64]) -> f64 {
        let h = problem.hessian_mat();
        let mut quad = 0.0;
        for b in 0..self.block_start.len() - 1 {
            let (s, e) = (self.block_start[b], self.block_start[b + 1]);
            for j in s..e {
                let col = h.col_as_slice(j);
                quad += (0.5 * col[j] * x[j] + dot(&col[j + 1..e], &x[j + 1..e])) * x[j];
            }
        }
        quad + dot(problem.gradient(), x)
    }

    /// Largest violation of `x` over the rows (original data), the bounds and nothing else (no cone rows
    /// here), as [`QpProblem::primal_residual`].
    fn primal_residual(&self, x: &[f64]) -> f64 {
        let mut r: f64 = 0.0;
        for i in 0..self.n_tot {
            let v = if i < self.n_gen {
                self.row_value(i, x)
            } else {
                x[i - self.n_gen]
            };
            r = if i < self.n_eq {
                r.max((v - self.lo[i]).abs())
            } else {
                r.max(self.lo[i] - v).max(v - self.hi[i])
            };
        }
        r
    }

    /// Stationarity residual `‖H x + g + A_eqᵀ y + Cᵀ z + w‖∞` with the multipliers of the working set (zero
    /// elsewhere), over the blocks of `H` and the rows' ranges, as [`QpProblem::dual_residual`].
    fn dual_residual(&self, problem: &QpProblem, x: &[f64], scratch: &mut [f64]) -> f64 {
        scratch.copy_from_slice(problem.gradient());
        let h = problem.hessian_mat();
        for b in 0..self.block_start.len() - 1 {
            let (s, e) = (self.block_start[b], self.block_start[b + 1]);
            for j in s..e {
                let col = h.col_as_slice(j);
                let xj = x[j];
                scratch[j] += col[j] * xj + dot(&col[j + 1..e], &x[j + 1..e]);
                for (r, c) in scratch[j + 1..e].iter_mut().zip(&col[j + 1..e]) {
                    *r += c * xj;
                }
            }
        }
        for p in 0..self.q() {
            let (i, lam) = (self.w_idx[p], self.lam[p]);
            if i >= self.n_gen {
                scratch[i - self.n_gen] += lam;
                continue;
            }
            let (s, e) = self.raw_range[i];
            for (r, a) in scratch[s..e].iter_mut().zip(&self.at.col_as_slice(i)[s..e]) {
                *r += a * lam;
            }
        }
        scratch.iter().fold(0.0, |m: f64, v| m.max(v.abs()))
    }

    /// Forms the column `m_i` of constraint `i` if not yet done in this solve: a general row's
    /// ([`form_general_column`](Self::form_general_column)), or bound `j`'s (`L⁻¹ e_j`, nonzero in
    /// `j..block end`).
    fn ensure_column(&mut self, i: usize) {
        if self.col_ready[i] {
            return;
        }
        if i < self.n_gen {
            self.form_general_column(i);
            self.col_ready[i] = true;
            return;
        }
        let j = i - self.n_gen;
        let e = self.block_start[self.block_of[j] + 1];
        let l = &self.lh;
        let col = self.mt.col_as_slice_mut(i);
        col.fill(0.0);
        col[j] = 1.0;
        for k in j..e {
            let lk = l.col_as_slice(k);
            col[k] /= lk[k];
            let yk = col[k];
            for (c, &l) in col[k + 1..e].iter_mut().zip(&lk[k + 1..e]) {
                *c -= l * yk;
            }
        }
        self.col_range[i] = (j, e);
        self.col_norm2[i] = dot(&col[j..e], &col[j..e]);
        self.col_ready[i] = true;
    }

    /// `m_a · m_b` over the overlap of their nonzero ranges.
    fn col_dot(&self, a: usize, b: usize) -> f64 {
        let (sa, ea) = self.col_range[a];
        let (sb, eb) = self.col_range[b];
        let (s, e) = (sa.max(sb), ea.min(eb));
        if s >= e {
            return 0.0;
        }
        dot(&self.mt.col_as_slice(a)[s..e], &self.mt.col_as_slice(b)[s..e])
    }

    /// The next proximal pass centred at the current `x`: `g_eff = g − E x` and its `x_u`. `keep_step`: the
    /// pass's step `x − x_center` is kept as the previous step (the unboundedness test compares the two);
    /// otherwise the steps' history is cleared.
    fn recentre(&mut self, problem: &QpProblem, keep_step: bool) {
        for k in 0..self.n {
            self.step_prev[k] = if keep_step {
                self.x[k] - self.x_center[k]
            } else {
                0.0
            };
            self.x_center[k] = self.x[k];
            self.g_eff[k] = problem.gradient()[k] - self.reg[k] * self.x[k];
        }
        self.unconstrained();
    }

    /// `x_u = −(H + E)⁻¹ g_eff` and `a_iᵀ x_u` for the general rows whose columns are formed (the others get
    /// theirs when formed).
    fn unconstrained(&mut self) {
        for (xu, g) in self.xu.iter_mut().zip(&self.g_eff) {
            *xu = -g;
        }
        block_forward(&self.lh, &self.block_start, &mut self.xu);
        block_backward(&self.lh, &self.block_start, &mut self.xu);
        for i in 0..self.n_gen {
            if self.col_ready[i] {
                self.axu[i] = self.row_value(i, &self.xu);
            }
        }
    }

    /// The bound value of working-set member `p` in the least-distance problem: `bound − a_iᵀ x_u`.
    fn shifted_bound(&self, i: usize, side: ActiveSide) -> f64 {
        let bound = if side == ActiveSide::Upper {
            self.hi[i]
        } else {
            self.lo[i]
        };
        let base = if i < self.n_gen {
            self.axu[i]
        } else {
            self.xu[i - self.n_gen]
        };
        bound - base
    }

    /// For a candidate `i`, computes `r = L_S⁻¹ M_W m_i` into `self.r` and returns the squared norm of the
    /// component of `m_i` orthogonal to the working set.
    fn project(&mut self, i: usize) -> f64 {
        let q = self.q();
        for p in 0..q {
            self.r[p] = self.col_dot(self.w_idx[p], i);
        }
        forward(&self.ls, self.n, &mut self.r[..q]);
        self.col_norm2[i] - dot(&self.r[..q], &self.r[..q])
    }

    /// Appends `i` to the working set with multiplier `lam`, using `self.r` from [`project`] and the
    /// orthogonal squared norm `rho2 > 0`.
    fn append(&mut self, i: usize, side: ActiveSide, lam: f64, rho2: f64) {
        let (q, ld) = (self.q(), self.n);
        for p in 0..q {
            self.ls[q + p * ld] = self.r[p];
        }
        self.ls[q + q * ld] = rho2.sqrt();
        self.w_idx.push(i);
        self.w_side.push(side);
        self.lam.push(lam);
        self.in_w[i] = true;
    }

    /// Tries to add `i` (no primal check); returns `false` if it is dependent on the working set.
    fn try_append(&mut self, i: usize, side: ActiveSide, settings: &ActiveSetSettings) -> bool {
        self.ensure_column(i);
        let rho2 = self.project(i);
        if self.independent(i, rho2, settings) {
            self.append(i, side, 0.0, rho2);
            true
        } else {
            false
        }
    }

    /// `true` when `rho2` (from [`project`]) says constraint `i` is independent of the working set.
    fn independent(&self, i: usize, rho2: f64, settings: &ActiveSetSettings) -> bool {
        self.q() < self.n && rho2 > 0.0 && rho2 > settings.dependency_tolerance * self.col_norm2[i]
    }

    /// Builds the initial working set from `self.candidates`: with `S = M_Wᵀ M_W` (dot products over the
    /// columns' overlapping ranges) and one
    /// blocked Cholesky factorisation when the candidates are independent (the usual case), otherwise by
    /// appending them one at a time and skipping dependent ones. Multipliers start at zero.
    fn start_working_set(&mut self, settings: &ActiveSetSettings) {
        let (n, nc) = (self.n, self.candidates.len());
        self.w_idx.clear();
        self.w_side.clear();
        self.lam.clear();
        self.in_w.fill(false);
        if nc == 0 {
            return;
        }
        if nc <= n {
            for k in 0..nc {
                let i = self.candidates[k].index;
                self.ensure_column(i);
            }
            // The lower triangle of `S`, each entry over the overlap of the two columns' ranges (the entities'
            // rows do not overlap: most entries are skipped); the factorisation reads only that triangle.
            for c in 0..nc {
                let ic = self.candidates[c].index;
                for r in c..nc {
                    let ir = self.candidates[r].index;
                    self.ls[r + c * n] = self.col_dot(ir, ic);
                }
            }
            // faer's factorisation (its kernels use fused multiply-adds: measurably more accurate on the
            // 152-equality whole-body QP than a plain column loop). It reads the lower triangle only.
            let s_mat = MatMut::from_column_major_slice_with_stride_mut(&mut self.ls[..], nc, nc, n);
            let stack = MemStack::new(&mut self.stack);
            let factored = cholesky_in_place(
                s_mat,
                LltRegularization::default(),
                Par::Seq,
                stack,
                Default::default(),
            )
            .is_ok();
            let independent = factored
                && (0..nc).all(|k| {
                    let i = self.candidates[k].index;
                    let d = self.ls[k + k * n];
                    d.is_finite() && d * d > settings.dependency_tolerance * self.col_norm2[i]
                });
            if independent {
                for k in 0..nc {
                    let ActiveConstraint { index, side } = self.candidates[k];
                    self.w_idx.push(index);
                    self.w_side.push(side);
                    self.lam.push(0.0);
                    self.in_w[index] = true;
                }
                return;
            }
        }
        for k in 0..nc {
            let ActiveConstraint { index, side } = self.candidates[k];
            if !self.in_w[index] && self.q() < n {
                self.try_append(index, side, settings);
            }
        }
    }

    /// Removes working-set position `p`, downdating the factor of `S` with Givens rotations.
    fn remove(&mut self, p: usize) {
        let (q, ld) = (self.q(), self.n);
        let ls = &mut self.ls;
        for c in 0..q {
            ls.copy_within(c * ld + p + 1..c * ld + q, c * ld + p);
        }
        // Row r (r ≥ p) now has one entry right of the diagonal, at column r + 1: rotate it away.
        for r in p..q - 1 {
            let (left, right) = ls.split_at_mut((r + 1) * ld);
            let cr = &mut left[r * ld..r * ld + q];
            let cr1 = &mut right[..q];
            let (a, b) = (cr[r], cr1[r]);
            let h = a.hypot(b);
            if h == 0.0 {
                continue;
            }
            let (cs, sn) = (a / h, b / h);
            for k in r..q - 1 {
                let (u, w) = (cr[k], cr1[k]);
                cr[k] = cs * u + sn * w;
                cr1[k] = -sn * u + cs * w;
            }
            cr1[r] = 0.0;
        }
        let idx = self.w_idx.remove(p);
        self.w_side.remove(p);
        self.lam.remove(p);
        self.in_w[idx] = false;
    }

    /// `v = −M_Wᵀ λ` and `x = x_u + L⁻ᵀ v`.
    fn primal(&mut self) {
        self.v.fill(0.0);
        for p in 0..self.q() {
            let i = self.w_idx[p];
            let lam = self.lam[p];
            if lam == 0.0 {
                continue;
            }
            let (s, e) = self.col_range[i];
            let col = &self.mt.col_as_slice(i)[s..e];
            for (v, &c) in self.v[s..e].iter_mut().zip(col) {
                *v -= lam * c;
            }
        }
        self.x.copy_from_slice(&self.v);
        block_backward(&self.lh, &self.block_start, &mut self.x);
        for (x, xu) in self.x.iter_mut().zip(&self.xu) {
            *x += xu;
        }
    }

    /// Value `a_iᵀ x` of constraint `i` at the current primal point (after [`primal`]): for a general row
    /// with its column formed, `a_iᵀ x_u + m_iᵀ v`; for one without, on the original row.
    fn value(&self, i: usize) -> f64 {
        if i >= self.n_gen {
            return self.x[i - self.n_gen];
        }
        if !self.col_ready[i] {
            return self.row_value(i, &self.x);
        }
        let (s, e) = self.col_range[i];
        self.axu[i] + dot(&self.mt.col_as_slice(i)[s..e], &self.v[s..e])
    }

    /// Corrects the multipliers so that the working-set rows hold more exactly at `x` (see
    /// [`ActiveSetSettings::refinement_steps`]), then recomputes `x`.
    fn refine(&mut self, steps: u32) {
        let q = self.q();
        let n_gen = self.n_gen;
        for _ in 0..steps {
            for p in 0..q {
                let i = self.w_idx[p];
                let side = self.w_side[p];
                let bound = if side == ActiveSide::Upper {
                    self.hi[i]
                } else {
                    self.lo[i]
                };
                let value = if i < n_gen {
                    self.row_value(i, &self.x)
                } else {
                    self.x[i - n_gen]
                };
                self.r[p] = value - bound;
            }
            forward(&self.ls, self.n, &mut self.r[..q]);
            backward(&self.ls, self.n, &mut self.r[..q]);
            for p in 0..q {
                self.lam[p] += self.r[p];
            }
            self.primal();
        }
    }

    /// The dual active-set loop on the current `x_u` (working set, multipliers and factor carried over).
    fn inner(
        &mut self,
        problem: &QpProblem,
        settings: &ActiveSetSettings,
        iterations: &mut u32,
        deadline: Option<Instant>,
    ) -> Inner {
        let mut pending: Option<(usize, ActiveSide, f64, f64)> = None;
        // The last dependent swap (row added, row removed) and how many times in a row it was reversed.
        let mut last_swap: Option<(usize, usize)> = None;
        let mut reversals = 0u32;
        loop {
            if *iterations >= settings.max_iterations {
                return Inner::MaxIterations;
            }
            if deadline.is_some_and(|d| Instant::now() >= d) {
                return Inner::MaxTime;
            }
            if let Some((j, side, lam_j, sigma)) = pending {
                let rho2 = self.project(j);
                if self.independent(j, rho2, settings) {
                    self.append(j, side, lam_j, rho2);
                    pending = None;
                    continue;
                }
                // Dependent: pure dual step along λ_W −= σ t c, λ_j += σ t with m_j = M_Wᵀ c.
                let q = self.q();
                backward(&self.ls, self.n, &mut self.r[..q]);
                let mut best: Option<(usize, f64)> = None;
                for p in 0..q {
                    let s = self.w_side[p].sign();
                    let rate = -sigma * s * self.r[p];
                    if s != 0.0 && rate < 0.0 {
                        let t = (s * self.lam[p]).max(0.0) / (-rate);
                        if best.is_none_or(|(_, bt)| t < bt) {
                            best = Some((p, t));
                        }
                    }
                }
                let Some((k, t)) = best else {
                    match self.farkas_certified(problem, j, sigma, settings) {
                        Certificate::Infeasible => return Inner::Infeasible,
                        Certificate::Uncertified => return Inner::Uncertified,
                        Certificate::Redundant => {
                            self.redundant[j] = true;
                            pending = None;
                            continue;
                        }
                    }
                };
                let removed = self.w_idx[k];
                if last_swap == Some((removed, j)) {
                    reversals += 1;
                    if reversals >= CYCLE_REVERSALS {
                        return Inner::Cycling;
                    }
                } else {
                    reversals = 0;
                }
                last_swap = Some((j, removed));
                for p in 0..q {
                    self.lam[p] -= sigma * t * self.r[p];
                }
                self.lam[k] = 0.0;
                self.remove(k);
                pending = Some((j, side, lam_j + sigma * t, sigma));
                *iterations += 1;
                continue;
            }
            // Unconstrained multipliers of the working set: S λ* = −b̃_W.
            let q = self.q();
            for p in 0..q {
                self.lam_star[p] = -self.shifted_bound(self.w_idx[p], self.w_side[p]);
            }
            forward(&self.ls, self.n, &mut self.lam_star[..q]);
            backward(&self.ls, self.n, &mut self.lam_star[..q]);
            let mut best: Option<(usize, f64)> = None;
            for p in 0..q {
                let s = self.w_side[p].sign();
                if s * self.lam_star[p] < 0.0 {
                    let cur = (s * self.lam[p]).max(0.0);
                    let t = cur / (cur - s * self.lam_star[p]);
                    if best.is_none_or(|(_, bt)| t < bt) {
                        best = Some((p, t));
                    }
                }
            }
            if let Some((k, t)) = best {
                for p in 0..q {
                    self.lam[p] += t * (self.lam_star[p] - self.lam[p]);
                }
                self.lam[k] = 0.0;
                self.remove(k);
                *iterations += 1;
                continue;
            }
            self.lam[..q].copy_from_slice(&self.lam_star[..q]);
            self.primal();
            // Most violated constraint outside the working set.
            let mut worst: Option<(usize, ActiveSide, f64, f64)> = None;
            let mut worst_ratio = 1.0;
            for i in 0..self.n_tot {
                if self.in_w[i] || self.redundant[i] {
                    continue;
                }
                let (lo, hi) = (self.lo[i], self.hi[i]);
                if lo == f64::NEG_INFINITY && hi == f64::INFINITY {
                    continue;
                }
                let val = self.value(i);
                let (viol, side, bound, sigma) = if val > hi {
                    (
                        val - hi,
                        if lo == hi {
                            ActiveSide::Equal
                        } else {
                            ActiveSide::Upper
                        },
                        hi,
                        1.0,
                    )
                } else if val < lo {
                    (
                        lo - val,
                        if lo == hi {
                            ActiveSide::Equal
                        } else {
                            ActiveSide::Lower
                        },
                        lo,
                        -1.0,
                    )
                } else {
                    continue;
                };
                let ratio = viol / (settings.primal_tolerance * (1.0 + bound.abs()));
                if ratio > worst_ratio {
                    worst_ratio = ratio;
                    worst = Some((i, side, 0.0, sigma));
                }
            }
            match worst {
                None => {
                    self.refine(settings.refinement_steps);
                    return Inner::Optimal;
                }
                Some((i, side, lam, sigma)) => {
                    self.ensure_column(i);
                    pending = Some((i, side, lam, sigma));
                    *iterations += 1;
                }
            }
        }
    }

    /// Checks the Farkas certificate of a dependent step that no multiplier blocks (see the module docs,
    /// *Infeasibility*): `y_j = σ`, `y_W = −σ c` with `c` in `self.r` (from the dependent step), evaluated on
    /// the original rows and bounds. Uses `self.lam_star` (for `y`) and `self.dir` (for `Aᵀy`) as scratch.
    fn farkas_certified(
        &mut self,
        problem: &QpProblem,
        j: usize,
        sigma: f64,
        settings: &ActiveSetSettings,
    ) -> Certificate {
        let q = self.q();
        let (n, n_eq, n_gen) = (self.n, self.n_eq, self.n_gen);
        // bᵀy and its scale Σ |y_i| (1 + |b_i|), with b_i the side each multiplier belongs to.
        let bj = if sigma > 0.0 { self.hi[j] } else { self.lo[j] };
        let mut margin = sigma * bj;
        let mut margin_scale = 1.0 + bj.abs();
        for p in 0..q {
            let y = -sigma * self.r[p];
            self.lam_star[p] = y;
            let i = self.w_idx[p];
            let b = if self.w_side[p] == ActiveSide::Upper {
                self.hi[i]
            } else {
                self.lo[i]
            };
            margin += y * b;
            margin_scale += y.abs() * (1.0 + b.abs());
        }
        // The violated row's value at the current point is the combination `c` of the working set's rows
        // (bᵀy = −σ (a_jᵀx − b_j) at it): an inconsistency within the primal tolerance of the rows' scale
        // is rounding, and the row is redundant.
        let redundant = -margin <= settings.primal_tolerance * margin_scale;
        if margin.is_nan() {
            return Certificate::Uncertified;
        }
        if margin >= 0.0 {
            return if redundant {
                Certificate::Redundant
            } else {
                Certificate::Uncertified
            };
        }
        // ‖Aᵀy‖∞ and its scale max_k Σ_i |y_i a_ik|.
        let a_eq = problem.eq_matrix();
        let c = problem.ineq_matrix();
        let entry = |i: usize, k: usize| -> f64 {
            if i < n_eq {
                a_eq[(i, k)]
            } else if i < n_gen {
                c[(i - n_eq, k)]
            } else if i - n_gen == k {
                1.0
            } else {
                0.0
            }
        };
        let mut res_norm: f64 = 0.0;
        let mut res_scale: f64 = 0.0;
        for k in 0..n {
            let mut res = sigma * entry(j, k);
            let mut abs = res.abs();
            for p in 0..q {
                let t = self.lam_star[p] * entry(self.w_idx[p], k);
                res += t;
                abs += t.abs();
            }
            self.dir[k] = res;
            res_norm = res_norm.max(res.abs());
            res_scale = res_scale.max(abs);
        }
        // Every feasible x has ‖x‖₁ ≥ −bᵀy / ‖Aᵀy‖∞; accept when that exceeds the certificate's own scale
        // (Σ |y_i|(1 + |b_i|)) / (max_k Σ_i |y_i a_ik|) by the factor 1 / infeasibility_tolerance.
        if res_norm * margin_scale <= settings.infeasibility_tolerance * (-margin) * res_scale {
            Certificate::Infeasible
        } else if redundant {
            Certificate::Redundant
        } else {
            Certificate::Uncertified
        }
    }

    /// Tests whether `d` (in `self.dir`, normalised to `‖d‖∞ = 1`) certifies an unbounded problem.
    fn is_unbounded_direction(&self, problem: &QpProblem) -> bool {
        let QpDims { n, n_eq, n_in, .. } = problem.dims();
        let d = &self.dir;
        let tol = 1e-7;
        let h = problem.hessian();
        let mut h_scale: f64 = 1.0;
        for j in 0..n {
            let mut hd = 0.0;
            for k in 0..n {
                let hjk = if j >= k { h[(j, k)] } else { h[(k, j)] };
                h_scale = h_scale.max(hjk.abs());
                hd += hjk * d[k];
            }
            if hd.abs() > tol * h_scale {
                return false;
            }
        }
        let g = problem.gradient();
        let g_scale = g.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        if dot(g, d) >= -tol * g_scale {
            return false;
        }
        let a = problem.eq_matrix();
        for i in 0..n_eq {
            let ad: f64 = (0..n).map(|j| a[(i, j)] * d[j]).sum();
            if ad.abs() > tol {
                return false;
            }
        }
        let c = problem.ineq_matrix();
        for i in 0..n_in {
            let cd: f64 = (0..n).map(|j| c[(i, j)] * d[j]).sum();
            if (problem.ineq_upper()[i].is_finite() && cd > tol)
                || (problem.ineq_lower()[i].is_finite() && cd < -tol)
            {
                return false;
            }
        }
        for j in 0..n {
            if (problem.upper_bounds()[j].is_finite() && d[j] > tol)
                || (problem.lower_bounds()[j].is_finite() && d[j] < -tol)
            {
                return false;
            }
        }
        true
    }
}

/// `aᵀb` with eight independent partial sums: the sequential sum is bound by the latency of one addition per
/// element, which dominated the solve time (the working-set solves, the violation scan and the projections
/// are all dot products of length up to `n`).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..8 {
            acc[k] += x[k] * y[k];
        }
    }
    let mut tail = 0.0;
    for (x, y) in ra.iter().zip(rb) {
        tail += x * y;
    }
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + tail
}

/// Index of the first nonzero of `v`, tested eight at a time.
fn first_nonzero(v: &[f64]) -> Option<usize> {
    let mut base = 0;
    for c in v.chunks(8) {
        if c.iter().fold(false, |a, &x| a | (x != 0.0)) {
            return c.iter().position(|&x| x != 0.0).map(|p| base + p);
        }
        base += c.len();
    }
    None
}

/// Index of the last nonzero of `v`, tested eight at a time from the end.
fn last_nonzero(v: &[f64]) -> Option<usize> {
    let mut end = v.len();
    while end > 0 {
        let start = end.saturating_sub(8);
        let c = &v[start..end];
        if c.iter().fold(false, |a, &x| a | (x != 0.0)) {
            return c.iter().rposition(|&x| x != 0.0).map(|p| start + p);
        }
        end = start;
    }
    None
}

/// Writes the rows of `src` (m × n) as columns `offset .. offset + m` of `dst` (n × ·): faer's copy of the
/// transposed view (a plain copy, no arithmetic).
fn transpose_into(src: &Mat<f64>, dst: &mut Mat<f64>, offset: usize) {
    let (m, n) = (src.nrows(), src.ncols());
    dst.as_mut()
        .submatrix_mut(0, offset, n, m)
        .copy_from(src.as_ref().transpose());
}

/// Solves `L y = b` in place (`l` column-major with leading dimension `ld`, leading q × q used).
fn forward(l: &[f64], ld: usize, b: &mut [f64]) {
    let q = b.len();
    for k in 0..q {
        let lk = &l[k * ld..k * ld + q];
        let bk = b[k] / lk[k];
        b[k] = bk;
        for (br, &lr) in b[k + 1..].iter_mut().zip(&lk[k + 1..]) {
            *br -= lr * bk;
        }
    }
}

/// Solves `Lᵀ z = y` in place (`l` column-major with leading dimension `ld`, leading q × q used).
fn backward(l: &[f64], ld: usize, y: &mut [f64]) {
    let q = y.len();
    for k in (0..q).rev() {
        let lk = &l[k * ld..k * ld + q];
        let s = dot(&lk[k + 1..], &y[k + 1..]);
        y[k] = (y[k] - s) / lk[k];
    }
}

/// Solves `L y = b` in place with the block-diagonal factor `lh`.
fn block_forward(lh: &Mat<f64>, block_start: &[usize], y: &mut [f64]) {
    for b in 0..block_start.len() - 1 {
        let (s, e) = (block_start[b], block_start[b + 1]);
        for k in s..e {
            let lk = lh.col_as_slice(k);
            y[k] /= lk[k];
            let yk = y[k];
            for (v, &l) in y[k + 1..e].iter_mut().zip(&lk[k + 1..e]) {
                *v -= l * yk;
            }
        }
    }
}

/// Solves `Lᵀ z = y` in place with the block-diagonal factor `lh`.
fn block_backward(lh: &Mat<f64>, block_start: &[usize], y: &mut [f64]) {
    for b in 0..block_start.len() - 1 {
        let (s, e) = (block_start[b], block_start[b + 1]);
        for k in (s..e).rev() {
            let lk = lh.col_as_slice(k);
            let t = dot(&lk[k + 1..e], &y[k + 1..e]);
            y[k] = (y[k] - t) / lk[k];
        }
    }
}

/// The dense dual active-set backend. See the [module docs](self) for the method.
pub struct ActiveSetBackend {
    settings: ActiveSetSettings,
    dims: Option<QpDims>,
    ws: Option<Workspace>,
    multipliers: Multipliers,
    scratch: Vec<f64>,
    has_saved: bool,
    /// The last solve ended optimal, and its factorisations, working set and multipliers are still in the
    /// workspace: [`QpBackend::resolve`] may continue from them.
    resumable: bool,
}

impl ActiveSetBackend {
    /// A backend with the given settings; call [`QpBackend::setup`] before solving.
    pub fn new(settings: ActiveSetSettings) -> Result<Self, QpError> {
        settings.validate()?;
        Ok(Self {
            settings,
            dims: None,
            ws: None,
            multipliers: Multipliers::default(),
            scratch: Vec::new(),
            has_saved: false,
            resumable: false,
        })
    }

    /// The settings in use.
    pub fn settings(&self) -> &ActiveSetSettings {
        &self.settings
    }

    /// Changes the settings (takes effect at the next solve).
    pub fn set_settings(&mut self, settings: ActiveSetSettings) -> Result<(), QpError> {
        settings.validate()?;
        self.settings = settings;
        Ok(())
    }

    /// Sets [`ActiveSetSettings::time_limit`] alone (allocation-free: for a per-tick budget, e.g. what is left
    /// of a control period). `Some(Duration::ZERO)` makes the next solve stop at once with
    /// [`SolveStatus::MaxTime`], its warm start kept.
    pub fn set_time_limit(&mut self, limit: Option<Duration>) {
        self.settings.time_limit = limit;
    }

    /// The inequality and bound members of the working set kept for the next warm start (empty after a cold
    /// reset or a failed solve other than [`SolveStatus::PrimalInfeasible`]). Equalities are always active
    /// and not listed.
    pub fn working_set(&self) -> &[ActiveConstraint] {
        match &self.ws {
            Some(ws) if self.has_saved => &ws.saved,
            _ => &[],
        }
    }

    /// Replaces the working set used by the next warm start (entries beyond `n` are ignored; an entry that
    /// turns out dependent or refers to an infinite side is skipped at solve time).
    pub fn set_working_set(&mut self, set: &[ActiveConstraint]) {
        if let Some(ws) = self.ws.as_mut() {
            ws.saved.clear();
            let cap = ws.saved.capacity();
            ws.saved
                .extend(set.iter().filter(|c| c.index < ws.n_tot).take(cap).copied());
            self.has_saved = true;
        }
    }

    fn run(&mut self, problem: &QpProblem, start: Instant) -> (SolveStatus, u32) {
        let settings = &self.settings;
        let Some(ws) = self.ws.as_mut() else {
            return (SolveStatus::InvalidInput, 0);
        };
        let deadline = settings.time_limit.map(|t| start + t);
        ws.formed = false;
        self.resumable = false;
        if deadline.is_some_and(|d| Instant::now() >= d) {
            // Nothing done: the warm start of the previous solve stays as it was.
            self.multipliers.clear();
            return (SolveStatus::MaxTime, 0);
        }
        ws.load_sides(problem);
        ws.redundant.fill(false);
        if !ws.factor_hessian(problem, settings) {
            self.has_saved = false;
            return (SolveStatus::NumericalError, 0);
        }
        ws.prepare_rows(problem);
        ws.formed = true;
        let proximal = ws.reg.iter().any(|&r| r != 0.0);
        ws.x_center.fill(0.0);
        ws.g_eff.copy_from_slice(problem.gradient());
        ws.unconstrained();

        // Working set: every equality, then (warm start) the previous inequality members.
        ws.candidates.clear();
        for i in 0..ws.n_tot {
            if ws.lo[i] == ws.hi[i] {
                ws.candidates.push(ActiveConstraint {
                    index: i,
                    side: ActiveSide::Equal,
                });
            }
        }
        if settings.warm_start && self.has_saved {
            for s in 0..ws.saved.len() {
                let ActiveConstraint { index: i, side } = ws.saved[s];
                let usable = match side {
                    ActiveSide::Lower => ws.lo[i].is_finite() && ws.lo[i] != ws.hi[i],
                    ActiveSide::Upper => ws.hi[i].is_finite() && ws.lo[i] != ws.hi[i],
                    ActiveSide::Equal => false,
                };
                if usable && ws.candidates.len() < ws.candidates.capacity() {
                    ws.candidates.push(ws.saved[s]);
                }
            }
        }
        ws.start_working_set(settings);

        let mut iterations = 0u32;
        let status = ws.passes(problem, settings, &mut iterations, deadline, proximal);
        self.has_saved = ws.store_results(&mut self.multipliers, status);
        self.resumable = status == SolveStatus::Solved;
        (status, iterations)
    }

    /// Continues the last solve on `problem`, which differs from the last solve's problem only in the
    /// inequality rows `changed` (their coefficients and sides): the Hessian's factorisation, the columns
    /// of the other rows, the working set and its factor and multipliers are kept; a changed row in the
    /// working set leaves it, and the dual iterations (and proximal passes, centred at the last answer) go
    /// on from there. `None` when the last solve cannot be continued (not optimal, a row index out of
    /// range): then a whole solve is due.
    fn resume(
        &mut self,
        problem: &QpProblem,
        changed: &[usize],
        start: Instant,
    ) -> Option<(SolveStatus, u32)> {
        let settings = &self.settings;
        let ws = self.ws.as_mut()?;
        if !self.resumable || !ws.formed || changed.iter().any(|&k| k >= ws.n_gen - ws.n_eq) {
            return None;
        }
        self.resumable = false;
        let deadline = settings.time_limit.map(|t| start + t);
        if deadline.is_some_and(|d| Instant::now() >= d) {
            self.multipliers.clear();
            return Some((SolveStatus::MaxTime, 0));
        }
        // Redundancy was judged against the last working set: found again if it still holds.
        ws.redundant.fill(false);
        let mut removed = false;
        for &k in changed {
            let i = ws.n_eq + k;
            ws.lo[i] = problem.ineq_lower()[k];
            ws.hi[i] = problem.ineq_upper()[k];
            let span = problem.row_ranges().map_or((0, ws.n), |(_, in_rows)| in_rows[k]);
            ws.load_row(problem, i, span);
            ws.col_ready[i] = false;
            if ws.in_w[i]
                && let Some(p) = ws.w_idx.iter().position(|&w| w == i)
            {
                ws.remove(p);
                removed = true;
            }
        }
        let proximal = ws.reg.iter().any(|&r| r != 0.0);
        if proximal {
            // The proximal passes go on from the last answer: centred there, the steps' history cleared.
            ws.recentre(problem, false);
            ws.primal();
        } else if removed {
            ws.primal();
        }
        let mut iterations = 0u32;
        let status = ws.passes(problem, settings, &mut iterations, deadline, proximal);
        if matches!(
            status,
            SolveStatus::MaxIterations | SolveStatus::NumericalError | SolveStatus::DualInfeasible
        ) {
            // The continued working set went wrong (cycling on nearly dependent rows, seen with cuts that
            // are not the cone's tangents): a whole solve, warm-started by the last solve's working set
            // (still kept), decides, as it would have without the continuation.
            let (status, more) = self.run(problem, start);
            return Some((status, iterations + more));
        }
        self.has_saved = ws.store_results(&mut self.multipliers, status);
        self.resumable = status == SolveStatus::Solved;
        Some((status, iterations))
    }
}

impl Workspace {
    /// The dual active-set loop, then (`proximal`: some Hessian block regularised) proximal passes, each
    /// from the last one's point, until the proximal term's defect is within tolerance (module docs).
    fn passes(
        &mut self,
        problem: &QpProblem,
        settings: &ActiveSetSettings,
        iterations: &mut u32,
        deadline: Option<Instant>,
        proximal: bool,
    ) -> SolveStatus {
        let mut status;
        let mut pass = 0u32;
        loop {
            status = match self.inner(problem, settings, iterations, deadline) {
                Inner::Optimal => SolveStatus::Solved,
                Inner::Infeasible => SolveStatus::PrimalInfeasible,
                Inner::Uncertified | Inner::Cycling => SolveStatus::NumericalError,
                Inner::MaxIterations => SolveStatus::MaxIterations,
                Inner::MaxTime => SolveStatus::MaxTime,
            };
            if !proximal || status != SolveStatus::Solved {
                break;
            }
            pass += 1;
            // Proximal pass: step = x − x_center; its stationarity defect is E · step.
            let mut step_norm: f64 = 0.0;
            let mut defect: f64 = 0.0;
            let mut change: f64 = 0.0;
            for k in 0..self.n {
                let step = self.x[k] - self.x_center[k];
                step_norm = step_norm.max(step.abs());
                defect = defect.max((self.reg[k] * step).abs());
                change = change.max((step - self.step_prev[k]).abs());
                self.dir[k] = step;
            }
            let g_norm = problem.gradient().iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if defect <= settings.proximal_tolerance * (1.0 + g_norm) {
                break;
            }
            if pass > 2 && change <= 1e-6 * step_norm {
                for d in self.dir.iter_mut() {
                    *d /= step_norm;
                }
                if self.is_unbounded_direction(problem) {
                    status = SolveStatus::DualInfeasible;
                    break;
                }
            }
            if pass >= settings.max_proximal_iterations {
                status = SolveStatus::MaxIterations;
                break;
            }
            self.recentre(problem, true);
            *iterations += 1;
        }

        status
    }

    /// Writes the working set's multipliers into `multipliers` (the problem's convention) and keeps the
    /// working set for the next warm start; returns whether one is kept. A solve stopped at its time limit
    /// keeps its working set too: every working set of the dual method is dual feasible, so the next solve
    /// continues from where this one stopped instead of starting cold.
    fn store_results(&mut self, multipliers: &mut Multipliers, status: SolveStatus) -> bool {
        let (n_eq, n_gen) = (self.n_eq, self.n_gen);
        multipliers.clear();
        let (y, z, w) = multipliers.parts_mut();
        for p in 0..self.q() {
            let i = self.w_idx[p];
            let lam = self.lam[p];
            if i < n_eq {
                y[i] = lam;
            } else if i < n_gen {
                z[i - n_eq] = lam;
            } else {
                w[i - n_gen] = lam;
            }
        }
        self.saved.clear();
        if !matches!(
            status,
            SolveStatus::Solved | SolveStatus::PrimalInfeasible | SolveStatus::MaxTime
        ) {
            return false;
        }
        for p in 0..self.q() {
            if self.w_side[p] != ActiveSide::Equal {
                self.saved.push(ActiveConstraint {
                    index: self.w_idx[p],
                    side: self.w_side[p],
                });
            }
        }
        true
    }
}

impl QpBackend for ActiveSetBackend {
    fn name(&self) -> &'static str {
        "active_set"
    }

    fn setup(&mut self, dims: QpDims) -> Result<(), QpError> {
        crate::backend::reject_soc(dims)?;
        self.dims = Some(dims);
        let mut ws = Workspace::new(dims);
        ws.prime_kernels();
        self.ws = Some(ws);
        self.multipliers = Multipliers::new(dims);
        self.scratch = vec![0.0; dims.n];
        self.has_saved = false;
        self.resumable = false;
        Ok(())
    }

    fn solve(&mut self, problem: &QpProblem, x: &mut [f64]) -> SolveReport {
        let start = Instant::now();
        if let Err(e) = check_problem(self.dims, problem, x) {
            self.resumable = false;
            return SolveReport::invalid(e, start.elapsed());
        }
        let (status, iterations) = self.run(problem, start);
        self.report(problem, x, status, iterations, start)
    }

    /// Continues from the last solve's factorisations and working set ([`ActiveSetBackend`]'s `resume`):
    /// the Hessian is not factorised again and the rows that did not change keep their columns, so a solve
    /// after a few changed rows costs the working-set changes they cause (and, on a regularised Hessian,
    /// the proximal passes from the last answer). A whole solve when the last one did not end optimal.
    fn resolve(&mut self, problem: &QpProblem, changed_inequalities: &[usize], x: &mut [f64]) -> SolveReport {
        let start = Instant::now();
        if let Err(e) = check_problem(self.dims, problem, x) {
            self.resumable = false;
            return SolveReport::invalid(e, start.elapsed());
        }
        let (status, iterations) = match self.resume(problem, changed_inequalities, start) {
            Some(done) => done,
            None => self.run(problem, start),
        };
        self.report(problem, x, status, iterations, start)
    }

    fn multipliers(&self) -> &Multipliers {
        &self.multipliers
    }

    fn reset_warm_start(&mut self) {
        self.has_saved = false;
        self.resumable = false;
    }
}

impl ActiveSetBackend {
    /// The solve's answer into `x` and its report (objective and residuals on the original data).
    fn report(
        &mut self,
        problem: &QpProblem,
        x: &mut [f64],
        status: SolveStatus,
        iterations: u32,
        start: Instant,
    ) -> SolveReport {
        if let Some(ws) = self.ws.as_ref()
            && status != SolveStatus::NumericalError
        {
            x.copy_from_slice(&ws.x);
        }
        let (objective, primal_residual, dual_residual) = match self.ws.as_ref() {
            // The factorisation's block structure and the transposed rows serve the residuals.
            Some(ws) if ws.formed => (
                ws.objective(problem, x),
                ws.primal_residual(x),
                ws.dual_residual(problem, x, &mut self.scratch),
            ),
            _ => {
                let (y, z, w) = (
                    self.multipliers.eq(),
                    self.multipliers.ineq(),
                    self.multipliers.bounds(),
                );
                (
                    problem.objective(x),
                    problem.primal_residual(x),
                    problem.dual_residual(x, y, z, w, &mut self.scratch),
                )
            }
        };
        SolveReport {
            status,
            iterations,
            objective,
            solve_time: start.elapsed(),
            primal_residual,
            dual_residual,
            error: None,
        }
    }
}
