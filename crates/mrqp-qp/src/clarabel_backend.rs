//! The reference backend: Clarabel's interior-point method, behind [`QpBackend`].
//!
//! Mapping onto Clarabel's conic form `min ½xᵀPx + qᵀx s.t. Ax + s = b, s ∈ K`:
//!
//! * `A_eq x = b_eq`, every row with `l_i = u_i` and every bound with `lb_j = ub_j` become zero-cone rows;
//! * each finite upper side `C_i x ≤ u_i` is a non-negative-cone row, each finite lower side a row
//!   `−C_i x ≤ −l_i`; infinite sides are left out; bounds the same with unit rows;
//! * the cone rows `D x + e ∈ K_{k_1} × …` come last, one `SecondOrderConeT(k_i)` per cone, as
//!   `A = −D`, `b = e` (so that Clarabel's slack `s = b − A x` is the cone variable `D x + e`);
//! * `P` is the upper triangle of `H` (read from its lower triangle), `q = g`.
//!
//! Clarabel's duals map onto [`Multipliers`] directly for the cone rows (`λ = z`, which lies in the cone), and
//! with the side signs above for the others.
//!
//! **Structure.** The sparsity pattern of `P` and `A` is fixed when the Clarabel solver is built and then
//! only values are updated (Clarabel's `update_P/q/A/b`, which reuse the symbolic factorisation and the
//! equilibration of the first build). With [`PatternSource::Dense`] every entry of the dense blocks is
//! structural; with [`PatternSource::FirstProblem`] (the default) the structural entries are the nonzeros of
//! the first problem solved after [`setup`](QpBackend::setup) (`D` included). A later problem with a nonzero
//! outside the pattern, whose bounds change which sides are finite or equal, or with other cone sizes,
//! triggers a rebuild (which allocates);
//! [`ClarabelBackend::rebuilds`] counts them. Clarabel's presolve and zero dropping are disabled so that
//! data updates stay allowed; chordal decomposition is compiled out (the `sdp` feature is off).
//!
//! Clarabel's `solve` allocates on the heap (see `docs/adr/0003-qp-solvers.md`); this backend is the
//! reference, not the real-time path.

use std::time::{Duration, Instant};

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

use crate::backend::{Multipliers, QpBackend, SolveReport, SolveStatus, check_conic_problem};
use crate::error::QpError;
use crate::problem::{QpDims, QpProblem};

/// Which entries of `H`, `A_eq`, `C` and `D` are structural (kept in Clarabel's sparse matrices).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Default)]
pub enum PatternSource {
    /// Every entry of the dense blocks: always valid, slow (the KKT system becomes dense).
    Dense,
    /// The nonzeros of the first problem solved after setup, extended (with a rebuild) when a later
    /// problem has a nonzero outside them.
    #[default]
    FirstProblem,
}

/// Settings of [`ClarabelBackend`]. Tolerances are Clarabel's (see its `DefaultSettings`).
#[derive(Clone, Debug, PartialEq)]
pub struct ClarabelSettings {
    /// Maximum interior-point iterations.
    pub max_iter: u32,
    /// Wall-time limit of one solve; `None` for no limit. A solve that reaches it reports
    /// [`SolveStatus::MaxTime`].
    pub time_limit: Option<Duration>,
    /// Absolute duality-gap tolerance.
    pub tol_gap_abs: f64,
    /// Relative duality-gap tolerance.
    pub tol_gap_rel: f64,
    /// Feasibility tolerance.
    pub tol_feas: f64,
    /// Constant static regularisation of the KKT system (Clarabel's `static_regularization_constant`).
    pub static_regularization: f64,
    /// Iterative refinement steps per KKT solve (Clarabel's `iterative_refinement_max_iter`).
    pub refinement_steps: u32,
    /// Structural pattern of the sparse matrices.
    pub pattern: PatternSource,
    /// `true`: update values in place between solves (Clarabel's data-updating API); `false`: build a new
    /// Clarabel solver for every solve.
    pub update_data: bool,
}

impl Default for ClarabelSettings {
    fn default() -> Self {
        Self {
            max_iter: 200,
            time_limit: None,
            tol_gap_abs: 1e-8,
            tol_gap_rel: 1e-8,
            tol_feas: 1e-8,
            static_regularization: 1e-8,
            refinement_steps: 10,
            pattern: PatternSource::FirstProblem,
            update_data: true,
        }
    }
}

impl ClarabelSettings {
    /// Tight tolerances (1e-12, up to 500 iterations) for reference solutions in tests: with force
    /// regularisations of `1e-5` the objective is flat in the forces, and Clarabel's default tolerances
    /// leave errors of a fraction of a newton in them.
    pub fn tight() -> Self {
        Self {
            max_iter: 500,
            tol_gap_abs: 1e-12,
            tol_gap_rel: 1e-12,
            tol_feas: 1e-12,
            static_regularization: 1e-8,
            refinement_steps: 50,
            ..Self::default()
        }
    }

    fn validate(&self) -> Result<(), QpError> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if !ok(self.tol_gap_abs) {
            return Err(QpError::BadSetting("tol_gap_abs"));
        }
        if !ok(self.tol_gap_rel) {
            return Err(QpError::BadSetting("tol_gap_rel"));
        }
        if !ok(self.tol_feas) {
            return Err(QpError::BadSetting("tol_feas"));
        }
        if !ok(self.static_regularization) {
            return Err(QpError::BadSetting("static_regularization"));
        }
        if self.max_iter == 0 {
            return Err(QpError::BadSetting("max_iter"));
        }
        Ok(())
    }

    fn to_clarabel(&self) -> Result<DefaultSettings<f64>, QpError> {
        let time_limit = self.time_limit.map_or(f64::INFINITY, |t| t.as_secs_f64());
        DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .max_iter(self.max_iter)
            .time_limit(time_limit)
            .tol_gap_abs(self.tol_gap_abs)
            .tol_gap_rel(self.tol_gap_rel)
            .tol_feas(self.tol_feas)
            .static_regularization_constant(self.static_regularization)
            .iterative_refinement_max_iter(self.refinement_steps)
            .iterative_refinement_reltol(if self.refinement_steps > 10 { 1e-15 } else { 1e-13 })
            .iterative_refinement_abstol(if self.refinement_steps > 10 { 1e-15 } else { 1e-12 })
            .build()
            .map_err(|_| QpError::BackendSetup("clarabel rejected the settings"))
    }
}

/// Which sides of a two-sided row (or bound) are present.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Sides {
    None,
    Lower,
    Upper,
    Both,
    Equal,
}

fn classify(l: f64, u: f64) -> Sides {
    match (l.is_finite(), u.is_finite()) {
        _ if l == u => Sides::Equal,
        (false, false) => Sides::None,
        (true, false) => Sides::Lower,
        (false, true) => Sides::Upper,
        (true, true) => Sides::Both,
    }
}

/// One row of Clarabel's `A`.
#[derive(Copy, Clone, Debug)]
enum Row {
    Eq(usize),
    InEqual(usize),
    InUpper(usize),
    InLower(usize),
    BoundEqual(usize),
    BoundUpper(usize),
    BoundLower(usize),
    Soc(usize),
}

/// Source of one structural entry of `A`.
#[derive(Copy, Clone, Debug)]
enum Entry {
    Eq { row: usize, col: usize },
    Ineq { row: usize, col: usize, sign: f64 },
    Unit { sign: f64 },
    Soc { row: usize, col: usize },
}

/// Cone layout, sparsity pattern and value buffers of one built Clarabel problem.
#[derive(Debug)]
struct Layout {
    ineq_sides: Vec<Sides>,
    bound_sides: Vec<Sides>,
    h_pattern: Vec<bool>,
    eq_pattern: Vec<bool>,
    in_pattern: Vec<bool>,
    soc_pattern: Vec<bool>,
    soc_cones: Vec<usize>,
    rows: Vec<Row>,
    n_zero_rows: usize,
    n_nonneg_rows: usize,
    p_colptr: Vec<usize>,
    p_rowval: Vec<usize>,
    p_source: Vec<(usize, usize)>,
    a_colptr: Vec<usize>,
    a_rowval: Vec<usize>,
    a_source: Vec<Entry>,
    p_values: Vec<f64>,
    a_values: Vec<f64>,
    q_values: Vec<f64>,
    b_values: Vec<f64>,
}

impl Layout {
    fn new(problem: &QpProblem, pattern: PatternSource, previous: Option<&Layout>) -> Self {
        let QpDims { n, n_eq, n_in, n_soc } = problem.dims();
        let dense = pattern == PatternSource::Dense;
        let mark = |v: f64, old: Option<bool>| dense || v != 0.0 || old.unwrap_or(false);
        let h = problem.hessian();
        let mut h_pattern = vec![false; n * n];
        for j in 0..n {
            for i in j..n {
                h_pattern[i + j * n] = mark(h[(i, j)], previous.map(|p| p.h_pattern[i + j * n]));
            }
        }
        let a_eq = problem.eq_matrix();
        let mut eq_pattern = vec![false; n_eq * n];
        for j in 0..n {
            for i in 0..n_eq {
                eq_pattern[i + j * n_eq] = mark(a_eq[(i, j)], previous.map(|p| p.eq_pattern[i + j * n_eq]));
            }
        }
        let c = problem.ineq_matrix();
        let mut in_pattern = vec![false; n_in * n];
        for j in 0..n {
            for i in 0..n_in {
                in_pattern[i + j * n_in] = mark(c[(i, j)], previous.map(|p| p.in_pattern[i + j * n_in]));
            }
        }
        let d = problem.soc_matrix();
        let mut soc_pattern = vec![false; n_soc * n];
        for j in 0..n {
            for i in 0..n_soc {
                soc_pattern[i + j * n_soc] = mark(d[(i, j)], previous.map(|p| p.soc_pattern[i + j * n_soc]));
            }
        }
        let ineq_sides: Vec<Sides> = (0..n_in)
            .map(|i| classify(problem.ineq_lower()[i], problem.ineq_upper()[i]))
            .collect();
        let bound_sides: Vec<Sides> = (0..n)
            .map(|j| classify(problem.lower_bounds()[j], problem.upper_bounds()[j]))
            .collect();

        let mut rows = Vec::new();
        rows.extend((0..n_eq).map(Row::Eq));
        rows.extend(
            (0..n_in)
                .filter(|&i| ineq_sides[i] == Sides::Equal)
                .map(Row::InEqual),
        );
        rows.extend(
            (0..n)
                .filter(|&j| bound_sides[j] == Sides::Equal)
                .map(Row::BoundEqual),
        );
        let n_zero_rows = rows.len();
        for (i, s) in ineq_sides.iter().enumerate() {
            if matches!(s, Sides::Upper | Sides::Both) {
                rows.push(Row::InUpper(i));
            }
            if matches!(s, Sides::Lower | Sides::Both) {
                rows.push(Row::InLower(i));
            }
        }
        for (j, s) in bound_sides.iter().enumerate() {
            if matches!(s, Sides::Upper | Sides::Both) {
                rows.push(Row::BoundUpper(j));
            }
            if matches!(s, Sides::Lower | Sides::Both) {
                rows.push(Row::BoundLower(j));
            }
        }
        let n_nonneg_rows = rows.len() - n_zero_rows;
        rows.extend((0..n_soc).map(Row::Soc));

        // P: upper triangle in CSC order; entry (i, j), i ≤ j, takes H[j, i] from the lower triangle.
        let mut p_colptr = Vec::with_capacity(n + 1);
        let mut p_rowval = Vec::new();
        let mut p_source = Vec::new();
        p_colptr.push(0);
        for j in 0..n {
            for i in 0..=j {
                if h_pattern[j + i * n] {
                    p_rowval.push(i);
                    p_source.push((j, i));
                }
            }
            p_colptr.push(p_rowval.len());
        }
        let mut a_colptr = Vec::with_capacity(n + 1);
        let mut a_rowval = Vec::new();
        let mut a_source = Vec::new();
        a_colptr.push(0);
        for j in 0..n {
            for (r, row) in rows.iter().enumerate() {
                let entry = match *row {
                    Row::Eq(i) => eq_pattern[i + j * n_eq].then_some(Entry::Eq { row: i, col: j }),
                    Row::InEqual(i) | Row::InUpper(i) => in_pattern[i + j * n_in].then_some(Entry::Ineq {
                        row: i,
                        col: j,
                        sign: 1.0,
                    }),
                    Row::InLower(i) => in_pattern[i + j * n_in].then_some(Entry::Ineq {
                        row: i,
                        col: j,
                        sign: -1.0,
                    }),
                    Row::BoundEqual(k) | Row::BoundUpper(k) => (k == j).then_some(Entry::Unit { sign: 1.0 }),
                    Row::BoundLower(k) => (k == j).then_some(Entry::Unit { sign: -1.0 }),
                    Row::Soc(i) => soc_pattern[i + j * n_soc].then_some(Entry::Soc { row: i, col: j }),
                };
                if let Some(e) = entry {
                    a_rowval.push(r);
                    a_source.push(e);
                }
            }
            a_colptr.push(a_rowval.len());
        }
        let (np, na, m) = (p_rowval.len(), a_rowval.len(), rows.len());
        Self {
            ineq_sides,
            bound_sides,
            h_pattern,
            eq_pattern,
            in_pattern,
            soc_pattern,
            soc_cones: problem.soc_cones().to_vec(),
            rows,
            n_zero_rows,
            n_nonneg_rows,
            p_colptr,
            p_rowval,
            p_source,
            a_colptr,
            a_rowval,
            a_source,
            p_values: vec![0.0; np],
            a_values: vec![0.0; na],
            q_values: vec![0.0; n],
            b_values: vec![0.0; m],
        }
    }

    /// `true` when `problem` fits this layout: same finite/equal sides, same cones and no nonzero outside the
    /// pattern.
    fn fits(&self, problem: &QpProblem) -> bool {
        let QpDims { n, n_eq, n_in, n_soc } = problem.dims();
        if problem.soc_cones() != self.soc_cones.as_slice() {
            return false;
        }
        for i in 0..n_in {
            if classify(problem.ineq_lower()[i], problem.ineq_upper()[i]) != self.ineq_sides[i] {
                return false;
            }
        }
        for j in 0..n {
            if classify(problem.lower_bounds()[j], problem.upper_bounds()[j]) != self.bound_sides[j] {
                return false;
            }
        }
        let h = problem.hessian();
        let a_eq = problem.eq_matrix();
        let c = problem.ineq_matrix();
        let d = problem.soc_matrix();
        for j in 0..n {
            for i in j..n {
                if !self.h_pattern[i + j * n] && h[(i, j)] != 0.0 {
                    return false;
                }
            }
            for i in 0..n_eq {
                if !self.eq_pattern[i + j * n_eq] && a_eq[(i, j)] != 0.0 {
                    return false;
                }
            }
            for i in 0..n_in {
                if !self.in_pattern[i + j * n_in] && c[(i, j)] != 0.0 {
                    return false;
                }
            }
            for i in 0..n_soc {
                if !self.soc_pattern[i + j * n_soc] && d[(i, j)] != 0.0 {
                    return false;
                }
            }
        }
        true
    }

    /// Copies the values of `problem` into the CSC value buffers and `q`, `b` (no allocation).
    fn fill(&mut self, problem: &QpProblem) {
        let h = problem.hessian();
        for (v, &(i, j)) in self.p_values.iter_mut().zip(&self.p_source) {
            *v = h[(i, j)];
        }
        let a_eq = problem.eq_matrix();
        let c = problem.ineq_matrix();
        let d = problem.soc_matrix();
        for (v, e) in self.a_values.iter_mut().zip(&self.a_source) {
            *v = match *e {
                Entry::Eq { row, col } => a_eq[(row, col)],
                Entry::Ineq { row, col, sign } => sign * c[(row, col)],
                Entry::Unit { sign } => sign,
                Entry::Soc { row, col } => -d[(row, col)],
            };
        }
        self.q_values.copy_from_slice(problem.gradient());
        let (l, u) = (problem.ineq_lower(), problem.ineq_upper());
        let (lb, ub) = (problem.lower_bounds(), problem.upper_bounds());
        for (b, row) in self.b_values.iter_mut().zip(&self.rows) {
            *b = match *row {
                Row::Eq(i) => problem.eq_rhs()[i],
                Row::InEqual(i) => l[i],
                Row::InUpper(i) => u[i],
                Row::InLower(i) => -l[i],
                Row::BoundEqual(j) => lb[j],
                Row::BoundUpper(j) => ub[j],
                Row::BoundLower(j) => -lb[j],
                Row::Soc(i) => problem.soc_offset()[i],
            };
        }
    }

    /// Clarabel's cones: zero, non-negative (each left out when empty), then the second-order cones.
    /// Allocates (only called when a solver is built).
    fn cones(&self) -> Vec<SupportedConeT<f64>> {
        let mut cones = Vec::with_capacity(2 + self.soc_cones.len());
        if self.n_zero_rows > 0 {
            cones.push(SupportedConeT::ZeroConeT(self.n_zero_rows));
        }
        if self.n_nonneg_rows > 0 {
            cones.push(SupportedConeT::NonnegativeConeT(self.n_nonneg_rows));
        }
        cones.extend(
            self.soc_cones
                .iter()
                .map(|&k| SupportedConeT::SecondOrderConeT(k)),
        );
        cones
    }

    fn build_solver(&self, settings: DefaultSettings<f64>) -> Result<DefaultSolver<f64>, QpError> {
        let n = self.q_values.len();
        let p = CscMatrix::new(
            n,
            n,
            self.p_colptr.clone(),
            self.p_rowval.clone(),
            self.p_values.clone(),
        );
        let a = CscMatrix::new(
            self.rows.len(),
            n,
            self.a_colptr.clone(),
            self.a_rowval.clone(),
            self.a_values.clone(),
        );
        let cones = self.cones();
        DefaultSolver::new(&p, &self.q_values, &a, &self.b_values, &cones, settings)
            .map_err(|_| QpError::BackendSetup("clarabel rejected the problem data"))
    }

    fn multipliers(&self, z: &[f64], out: &mut Multipliers) {
        out.clear();
        let (y, zin, w, soc) = out.all_parts_mut();
        for (row, &zr) in self.rows.iter().zip(z) {
            match *row {
                Row::Eq(i) => y[i] = zr,
                Row::InEqual(i) | Row::InUpper(i) => zin[i] += zr,
                Row::InLower(i) => zin[i] -= zr,
                Row::BoundEqual(j) | Row::BoundUpper(j) => w[j] += zr,
                Row::BoundLower(j) => w[j] -= zr,
                Row::Soc(i) => soc[i] = zr,
            }
        }
    }
}

/// Clarabel (interior point) behind [`QpBackend`]. See the [module docs](self) for the mapping.
pub struct ClarabelBackend {
    settings: ClarabelSettings,
    dims: Option<QpDims>,
    layout: Option<Layout>,
    solver: Option<DefaultSolver<f64>>,
    multipliers: Multipliers,
    scratch: Vec<f64>,
    rebuilds: u64,
}

impl ClarabelBackend {
    /// A backend with the given settings; call [`QpBackend::setup`] before solving.
    pub fn new(settings: ClarabelSettings) -> Result<Self, QpError> {
        settings.validate()?;
        Ok(Self {
            settings,
            dims: None,
            layout: None,
            solver: None,
            multipliers: Multipliers::default(),
            scratch: Vec::new(),
            rebuilds: 0,
        })
    }

    /// The settings in use.
    pub fn settings(&self) -> &ClarabelSettings {
        &self.settings
    }

    /// How many times the Clarabel solver was built (first solve included): pattern or cone-layout changes,
    /// or every solve when [`ClarabelSettings::update_data`] is off.
    pub fn rebuilds(&self) -> u64 {
        self.rebuilds
    }

    fn prepare(&mut self, problem: &QpProblem) -> Result<(), QpError> {
        let fits = self.layout.as_ref().is_some_and(|l| l.fits(problem));
        if !fits {
            let layout = Layout::new(problem, self.settings.pattern, self.layout.as_ref());
            self.layout = Some(layout);
            self.solver = None;
        }
        let Some(layout) = self.layout.as_mut() else {
            return Err(QpError::NotSetUp);
        };
        layout.fill(problem);
        if self.settings.update_data
            && let Some(solver) = self.solver.as_mut()
        {
            let updated = solver
                .update_P(&layout.p_values)
                .and_then(|()| solver.update_q(&layout.q_values))
                .and_then(|()| solver.update_A(&layout.a_values))
                .and_then(|()| solver.update_b(&layout.b_values));
            if updated.is_ok() {
                return Ok(());
            }
        }
        self.solver = Some(layout.build_solver(self.settings.to_clarabel()?)?);
        self.rebuilds += 1;
        Ok(())
    }
}

impl QpBackend for ClarabelBackend {
    fn name(&self) -> &'static str {
        "clarabel"
    }

    fn setup(&mut self, dims: QpDims) -> Result<(), QpError> {
        self.dims = Some(dims);
        self.layout = None;
        self.solver = None;
        self.multipliers = Multipliers::new(dims);
        self.scratch = vec![0.0; dims.n];
        Ok(())
    }

    fn solve(&mut self, problem: &QpProblem, x: &mut [f64]) -> SolveReport {
        let start = Instant::now();
        if let Err(e) = check_conic_problem(self.dims, problem, x) {
            return SolveReport::invalid(e, start.elapsed());
        }
        if let Err(e) = self.prepare(problem) {
            return SolveReport::invalid(e, start.elapsed());
        }
        let (Some(solver), Some(layout)) = (self.solver.as_mut(), self.layout.as_ref()) else {
            return SolveReport::invalid(QpError::NotSetUp, start.elapsed());
        };
        solver.solve();
        let solution = &solver.solution;
        let status = match solution.status {
            SolverStatus::Solved => SolveStatus::Solved,
            SolverStatus::AlmostSolved => SolveStatus::AlmostSolved,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                SolveStatus::PrimalInfeasible
            }
            SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => SolveStatus::DualInfeasible,
            SolverStatus::MaxIterations => SolveStatus::MaxIterations,
            SolverStatus::MaxTime => SolveStatus::MaxTime,
            _ => SolveStatus::NumericalError,
        };
        x.copy_from_slice(&solution.x);
        layout.multipliers(&solution.z, &mut self.multipliers);
        let m = &self.multipliers;
        let dual_residual =
            problem.dual_residual_soc(x, m.eq(), m.ineq(), m.bounds(), m.soc(), &mut self.scratch);
        SolveReport {
            status,
            iterations: solution.iterations,
            objective: problem.objective(x),
            solve_time: start.elapsed(),
            primal_residual: problem.primal_residual(x),
            dual_residual,
            error: None,
        }
    }

    fn multipliers(&self) -> &Multipliers {
        &self.multipliers
    }
}
