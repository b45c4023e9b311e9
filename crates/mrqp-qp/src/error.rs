//! Errors of the QP layer: bad input at setup or in the problem values. Solve outcomes are not errors: they
//! are a [`SolveStatus`](crate::SolveStatus) in the [`SolveReport`](crate::SolveReport).

/// What went wrong with a problem, a backend setup or a setting.
///
/// Every variant is plain data (no heap allocation), so reporting an invalid problem from a real-time solve
/// allocates nothing.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum QpError {
    /// A size does not match: `what` was expected to be `expected` long but is `found`.
    ///
    /// Occurs when a problem of other dimensions than the backend's setup is solved, or an output slice has
    /// the wrong length.
    #[error("dimension mismatch for {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// Which quantity.
        what: &'static str,
        /// Expected size.
        expected: usize,
        /// Actual size.
        found: usize,
    },
    /// A matrix or vector entry that must be finite is NaN or infinite (`col` is 0 for vectors).
    #[error("non-finite value in {what} at ({row}, {col})")]
    NonFinite {
        /// Which quantity.
        what: &'static str,
        /// Row (or vector index).
        row: usize,
        /// Column (0 for vectors).
        col: usize,
    },
    /// `H[row, col]` differs from `H[col, row]` by more than a relative `1e-9`.
    #[error("hessian is not symmetric at ({row}, {col})")]
    AsymmetricHessian {
        /// Row of the lower-triangle entry.
        row: usize,
        /// Column of the lower-triangle entry.
        col: usize,
    },
    /// A bound is NaN, a lower side is `+∞` or an upper side is `−∞`.
    #[error("invalid {what} bound at {index}: [{lower}, {upper}]")]
    InvalidBound {
        /// `"ineq"` (rows of `C`) or `"bounds"` (box bounds on `x`).
        what: &'static str,
        /// Row or variable index.
        index: usize,
        /// The lower side.
        lower: f64,
        /// The upper side.
        upper: f64,
    },
    /// A lower side is above its upper side (`l > u` or `lb > ub`).
    #[error("inconsistent {what} bounds at {index}: {lower} > {upper}")]
    InconsistentBounds {
        /// `"ineq"` or `"bounds"`.
        what: &'static str,
        /// Row or variable index.
        index: usize,
        /// The lower side.
        lower: f64,
        /// The upper side.
        upper: f64,
    },
    /// A setting is out of its documented range.
    #[error("bad value for setting {0}")]
    BadSetting(&'static str),
    /// `solve` was called before `setup`.
    #[error("backend used before setup")]
    NotSetUp,
    /// The underlying third-party solver refused its data at setup (the reason is its own message).
    #[error("backend setup failed: {0}")]
    BackendSetup(&'static str),
    /// Second-order cone number `index` has `size < 2` (a cone needs its `s₀` and at least one more row).
    #[error("second-order cone {index} has size {size}, at least 2 needed")]
    BadCone {
        /// Index of the cone in [`QpProblem::soc_cones`](crate::QpProblem::soc_cones).
        index: usize,
        /// Its size.
        size: usize,
    },
    /// The backend that reports it cannot solve this kind of problem (the active-set backend and
    /// second-order cone rows: `what = "second-order cone rows"`).
    #[error("the backend does not support {what}")]
    Unsupported {
        /// What it does not support.
        what: &'static str,
    },
}
