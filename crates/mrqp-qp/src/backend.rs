//! The [`QpBackend`] trait, the solve report and the multipliers shared by every backend.

use std::time::Duration;

use crate::error::QpError;
use crate::problem::{QpDims, QpProblem};

/// Outcome of one solve. These are results, not errors: the controller chooses a fallback from them.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, Default)]
pub enum SolveStatus {
    /// Converged to the requested accuracy.
    Solved,
    /// Converged to a reduced accuracy (interior-point backends only).
    AlmostSolved,
    /// The constraints have no common point.
    PrimalInfeasible,
    /// The objective is unbounded below on the feasible set.
    DualInfeasible,
    /// Stopped at the iteration limit.
    MaxIterations,
    /// Stopped at the time limit.
    MaxTime,
    /// A factorisation or step failed numerically.
    NumericalError,
    /// The problem failed validation; see [`SolveReport::error`].
    #[default]
    InvalidInput,
}

impl SolveStatus {
    /// `true` for [`Solved`](Self::Solved) and [`AlmostSolved`](Self::AlmostSolved): the returned `x` is a
    /// usable solution.
    pub fn is_solved(self) -> bool {
        matches!(self, Self::Solved | Self::AlmostSolved)
    }
}

/// What one call of [`QpBackend::solve`] did.
#[derive(Copy, Clone, Debug, PartialEq, Default)]
pub struct SolveReport {
    /// Outcome.
    pub status: SolveStatus,
    /// Backend iterations: interior-point iterations for Clarabel; working-set changes (additions, removals and
    /// proximal outer passes) for the active-set backend.
    pub iterations: u32,
    /// Objective `½ xᵀ H x + gᵀ x` at the returned `x` (NaN when no `x` was produced).
    pub objective: f64,
    /// Wall time of the solve call (validation and data transfer included).
    pub solve_time: Duration,
    /// Largest absolute constraint violation of the returned `x` ([`QpProblem::primal_residual`]).
    pub primal_residual: f64,
    /// Stationarity residual `‖H x + g + A_eqᵀ y + Cᵀ z + w − Dᵀ λ‖∞` of the returned `x` and multipliers
    /// ([`QpProblem::dual_residual_soc`]; `λ` is absent without cone rows).
    pub dual_residual: f64,
    /// Set when `status` is [`SolveStatus::InvalidInput`].
    pub error: Option<QpError>,
}

impl SolveReport {
    /// A report for input rejected before any solving.
    pub fn invalid(error: QpError, solve_time: Duration) -> Self {
        Self {
            status: SolveStatus::InvalidInput,
            iterations: 0,
            objective: f64::NAN,
            solve_time,
            primal_residual: f64::NAN,
            dual_residual: f64::NAN,
            error: Some(error),
        }
    }
}

/// Lagrange multipliers of the last solve, in one sign convention for every backend:
///
/// $$ H x + g + A_{eq}^\top y + C^\top z + w = 0, $$
///
/// with `y` free, `z_i ≥ 0` when row `i` is at its upper side `u_i`, `z_i ≤ 0` at its lower side `l_i`,
/// `z_i = 0` when inactive (free when `l_i = u_i`), and the same for the bound multipliers `w` with `ub`, `lb`.
///
/// With second-order-cone rows `D x + e ∈ K` the stationarity condition gains `− Dᵀ λ`:
///
/// $$ H x + g + A_{eq}^\top y + C^\top z + w - D^\top \lambda = 0, $$
///
/// with each cone's part of `λ` ([`soc`](Self::soc)) in that (self-dual) cone and complementary to it,
/// `λ_iᵀ (D x + e)_i = 0`. For a friction cone over a contact force, `λ` is a force-like vector in the cone;
/// it is zero when the cone constraint is inactive (the force strictly inside).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Multipliers {
    eq: Vec<f64>,
    ineq: Vec<f64>,
    bounds: Vec<f64>,
    soc: Vec<f64>,
}

impl Multipliers {
    /// Zero multipliers for problems of size `dims`.
    pub fn new(dims: QpDims) -> Self {
        Self {
            eq: vec![0.0; dims.n_eq],
            ineq: vec![0.0; dims.n_in],
            bounds: vec![0.0; dims.n],
            soc: vec![0.0; dims.n_soc],
        }
    }
    /// `y` (m_eq): multipliers of `A_eq x = b_eq`.
    pub fn eq(&self) -> &[f64] {
        &self.eq
    }
    /// `z` (m_in): multipliers of `l ≤ C x ≤ u`.
    pub fn ineq(&self) -> &[f64] {
        &self.ineq
    }
    /// `w` (n): multipliers of `lb ≤ x ≤ ub`.
    pub fn bounds(&self) -> &[f64] {
        &self.bounds
    }
    /// `λ` (m_soc): multipliers of the cone rows `D x + e ∈ K`, each cone's part in its cone (empty without
    /// cone rows).
    pub fn soc(&self) -> &[f64] {
        &self.soc
    }
    /// `y`, `z`, `w`, writable (for backends).
    pub fn parts_mut(&mut self) -> (&mut [f64], &mut [f64], &mut [f64]) {
        (&mut self.eq, &mut self.ineq, &mut self.bounds)
    }
    /// `y`, `z`, `w`, `λ`, writable (for backends).
    pub fn all_parts_mut(&mut self) -> (&mut [f64], &mut [f64], &mut [f64], &mut [f64]) {
        (&mut self.eq, &mut self.ineq, &mut self.bounds, &mut self.soc)
    }
    /// Sets all multipliers to zero.
    pub fn clear(&mut self) {
        self.eq.fill(0.0);
        self.ineq.fill(0.0);
        self.bounds.fill(0.0);
        self.soc.fill(0.0);
    }
}

/// A QP solver behind one interface.
///
/// Life cycle: [`setup`](Self::setup) once for the dimensions (allocates every workspace), then
/// [`solve`](Self::solve) once per tick with a [`QpProblem`] of those dimensions.
///
/// `Any` is a supertrait so that a `&dyn QpBackend` can be downcast to its concrete backend (e.g. to read
/// [`ActiveSetBackend::working_set`](crate::ActiveSetBackend::working_set) behind a controller's boxed
/// backend).
pub trait QpBackend: std::any::Any + Send + Sync {
    /// Short name for reports and benchmarks (`"clarabel"`, `"active_set"`).
    fn name(&self) -> &'static str;

    /// Allocates the workspaces for problems of size `dims`. Calling it again re-sizes and forgets warm-start
    /// information.
    fn setup(&mut self, dims: QpDims) -> Result<(), QpError>;

    /// Solves `problem` and writes the primal solution into `x` (length `n`).
    ///
    /// `x` is an output. Warm starts are backend-specific: the active-set backend starts from the working
    /// set of its previous solve (when enabled in its settings); the interior-point backend starts cold.
    /// On a status other than solved, `x` holds the backend's last iterate (or is left unchanged for
    /// [`SolveStatus::InvalidInput`]). Invalid input is a status, never a panic.
    fn solve(&mut self, problem: &QpProblem, x: &mut [f64]) -> SolveReport;

    /// Solves `problem` after a solve of the same problem but for the inequality rows
    /// `changed_inequalities` (indices into `C`; their coefficients and sides may differ, nothing else
    /// does): for refinements that add or move a few rows, e.g. the exact friction cones' cuts. A backend
    /// may continue from its last solve (the active set keeps its factorisations and working set); the
    /// default solves anew. The answer is that of [`solve`](Self::solve) on `problem` up to rounding.
    fn resolve(&mut self, problem: &QpProblem, changed_inequalities: &[usize], x: &mut [f64]) -> SolveReport {
        let _ = changed_inequalities;
        self.solve(problem, x)
    }

    /// Multipliers of the last solve (see [`Multipliers`] for the sign convention).
    fn multipliers(&self) -> &Multipliers;

    /// Forgets warm-start information, so that the next solve is cold.
    fn reset_warm_start(&mut self) {}
}

/// The error of a backend without cone support given cone rows.
const NO_SOC: QpError = QpError::Unsupported {
    what: "second-order cone rows",
};

/// For the `setup` of a backend that cannot solve cone rows: [`QpError::Unsupported`] when `dims` has some.
pub(crate) fn reject_soc(dims: QpDims) -> Result<(), QpError> {
    if dims.n_soc > 0 { Err(NO_SOC) } else { Ok(()) }
}

/// Checks `problem` against the dimensions a backend **without cone support** was set up with and its own
/// values: a problem with cone rows is [`QpError::Unsupported`].
pub(crate) fn check_problem(dims: Option<QpDims>, problem: &QpProblem, x: &[f64]) -> Result<QpDims, QpError> {
    let dims = dims.ok_or(QpError::NotSetUp)?;
    if problem.has_soc() {
        return Err(NO_SOC);
    }
    check_conic_problem(Some(dims), problem, x)
}

/// Checks `problem` against the dimensions a backend that solves cone rows was set up with (cone rows
/// included) and its own values.
pub(crate) fn check_conic_problem(
    dims: Option<QpDims>,
    problem: &QpProblem,
    x: &[f64],
) -> Result<QpDims, QpError> {
    let dims = dims.ok_or(QpError::NotSetUp)?;
    let pd = problem.dims();
    if pd.n != dims.n {
        return Err(QpError::DimensionMismatch {
            what: "variables",
            expected: dims.n,
            found: pd.n,
        });
    }
    if pd.n_eq != dims.n_eq {
        return Err(QpError::DimensionMismatch {
            what: "equality rows",
            expected: dims.n_eq,
            found: pd.n_eq,
        });
    }
    if pd.n_in != dims.n_in {
        return Err(QpError::DimensionMismatch {
            what: "inequality rows",
            expected: dims.n_in,
            found: pd.n_in,
        });
    }
    if pd.n_soc != dims.n_soc {
        return Err(QpError::DimensionMismatch {
            what: "cone rows",
            expected: dims.n_soc,
            found: pd.n_soc,
        });
    }
    if x.len() != dims.n {
        return Err(QpError::DimensionMismatch {
            what: "x",
            expected: dims.n,
            found: x.len(),
        });
    }
    problem.validate()?;
    Ok(dims)
}
