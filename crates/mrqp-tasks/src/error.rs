//! [`TaskError`]: every invalid input of this crate, as a typed error (never a panic).

use mrqp_dynamics::DynamicsError;

use crate::layout::VariableBlock;

/// Invalid construction or update input of a layout, task or constraint.
///
/// Variants raised by per-tick `update` calls carry only `&'static str` and numbers, so that reporting an
/// error on the hot path does not allocate (except [`TaskError::Dynamics`], which forwards the dynamics
/// crate's error).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TaskError {
    /// Two entities or two contacts share a name.
    #[error("duplicate {what} name '{name}'")]
    DuplicateName {
        /// "entity" or "contact".
        what: &'static str,
        /// The repeated name.
        name: String,
    },
    /// A name that the layout or the model does not know.
    #[error("unknown {what} '{name}'")]
    UnknownName {
        /// "entity", "contact" or "frame".
        what: &'static str,
        /// The name.
        name: String,
    },
    /// A variable block that is not part of the layout (bad index, or a torque block of an entity without
    /// torque variables).
    #[error("variable block {0:?} is not in the layout")]
    UnknownBlock(VariableBlock),
    /// A vector or matrix has the wrong size.
    #[error("{what} has size {got}, expected {expected}")]
    WrongSize {
        /// Argument name.
        what: &'static str,
        /// Expected number of entries (or rows, or columns).
        expected: usize,
        /// Given number.
        got: usize,
    },
    /// A value is NaN or infinite where a finite number is required.
    #[error("{what} is not finite")]
    NonFinite {
        /// Argument name.
        what: &'static str,
    },
    /// A parameter is outside its valid range (negative gain, `d_i <= d_s`, non-positive time step, ...).
    #[error("invalid {what}: {reason}")]
    InvalidParameter {
        /// Parameter name.
        what: &'static str,
        /// What is wrong.
        reason: &'static str,
    },
    /// An error of the dynamics crate (bad frame index, unnormalised quaternion, ...).
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
}

pub(crate) fn finite(what: &'static str, x: &[f64]) -> Result<(), TaskError> {
    if x.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(TaskError::NonFinite { what })
    }
}

pub(crate) fn sized(what: &'static str, x: &[f64], expected: usize) -> Result<(), TaskError> {
    if x.len() != expected {
        return Err(TaskError::WrongSize {
            what,
            expected,
            got: x.len(),
        });
    }
    finite(what, x)
}

pub(crate) fn finite_mat(what: &'static str, m: faer::MatRef<'_, f64>) -> Result<(), TaskError> {
    for j in 0..m.ncols() {
        let finite = match m.col(j).try_as_col_major() {
            Some(col) => all_finite(col.as_slice()),
            None => (0..m.nrows()).all(|i| m[(i, j)].is_finite()),
        };
        if !finite {
            return Err(TaskError::NonFinite { what });
        }
    }
    Ok(())
}

/// Whether every entry of `v` is finite: `0 · v_i` is `0` for a finite entry and NaN otherwise, summed in
/// eight independent partial sums (no branch per entry; the mass matrices and `JᵀG` maps are checked every
/// tick, and `mrqp-qp` checks the assembled problem with it).
pub fn all_finite(v: &[f64]) -> bool {
    let mut acc = [0.0f64; 8];
    let chunks = v.chunks_exact(8);
    let tail = chunks.remainder();
    for c in chunks {
        for k in 0..8 {
            acc[k] += c[k] * 0.0;
        }
    }
    for (k, t) in tail.iter().enumerate() {
        acc[k] += t * 0.0;
    }
    acc.iter().all(|a| *a == 0.0)
}

pub(crate) fn shaped(
    what: &'static str,
    m: faer::MatRef<'_, f64>,
    rows: usize,
    cols: usize,
) -> Result<(), TaskError> {
    if m.nrows() != rows {
        return Err(TaskError::WrongSize {
            what,
            expected: rows,
            got: m.nrows(),
        });
    }
    if m.ncols() != cols {
        return Err(TaskError::WrongSize {
            what,
            expected: cols,
            got: m.ncols(),
        });
    }
    finite_mat(what, m)
}

pub(crate) fn non_negative(what: &'static str, x: f64) -> Result<(), TaskError> {
    if !x.is_finite() {
        return Err(TaskError::NonFinite { what });
    }
    if x < 0.0 {
        return Err(TaskError::InvalidParameter {
            what,
            reason: "must be >= 0",
        });
    }
    Ok(())
}

pub(crate) fn positive(what: &'static str, x: f64) -> Result<(), TaskError> {
    if !x.is_finite() {
        return Err(TaskError::NonFinite { what });
    }
    if x <= 0.0 {
        return Err(TaskError::InvalidParameter {
            what,
            reason: "must be > 0",
        });
    }
    Ok(())
}
