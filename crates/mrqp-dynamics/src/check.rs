//! Input validation shared by the algorithms (Pinocchio's `PINOCCHIO_CHECK_ARGUMENT_SIZE`, plus finiteness
//! and unit-norm checks). Cost: O(nq + nv), negligible next to the algorithms.

use crate::error::DynamicsError;
use crate::model::Model;

/// Tolerance on the norm of configuration quaternions and `(cos, sin)` pairs.
pub const UNIT_NORM_TOLERANCE: f64 = 1e-6;
/// `(1 - tol)²` and `(1 + tol)²`, slightly inside the exact bounds so that a squared norm between them is
/// certainly within the tolerance; the rare value outside them is decided on the norm itself.
const UNIT_NORM_LOW2: f64 = (1.0 - UNIT_NORM_TOLERANCE) * (1.0 - UNIT_NORM_TOLERANCE) * (1.0 + 1e-12);
const UNIT_NORM_HIGH2: f64 = (1.0 + UNIT_NORM_TOLERANCE) * (1.0 + UNIT_NORM_TOLERANCE) * (1.0 - 1e-12);

pub(crate) fn vector(what: &'static str, x: &[f64], expected: usize) -> Result<(), DynamicsError> {
    if x.len() != expected {
        return Err(DynamicsError::WrongLength {
            what,
            expected,
            got: x.len(),
        });
    }
    // One branch-free pass (it vectorises); the index is searched only when something is wrong.
    if x.iter().fold(false, |bad, v| bad | !v.is_finite())
        && let Some((index, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite())
    {
        return Err(DynamicsError::NonFinite { what, index, value });
    }
    Ok(())
}

pub(crate) fn configuration(model: &Model, q: &[f64]) -> Result<(), DynamicsError> {
    vector("q", q, model.nq)?;
    for &(j, start, len) in &model.unit_norm_slices {
        let quat = len == 4;
        let n2 = q[start..start + len].iter().map(|x| x * x).sum::<f64>();
        // |‖x‖ - 1| ≤ tol  ⟺  (1 - tol)² ≤ ‖x‖² ≤ (1 + tol)²: no square root on the valid path.
        if (UNIT_NORM_LOW2..=UNIT_NORM_HIGH2).contains(&n2) {
            continue;
        }
        let norm = n2.sqrt();
        if (norm - 1.0).abs() > UNIT_NORM_TOLERANCE {
            let joint = model.names[j].clone();
            return Err(if quat {
                DynamicsError::UnnormalizedQuaternion {
                    joint,
                    index: start,
                    norm,
                }
            } else {
                DynamicsError::UnnormalizedAngle {
                    joint,
                    index: start,
                    norm,
                }
            });
        }
    }
    Ok(())
}

pub(crate) fn frame(model: &Model, frame: usize) -> Result<(), DynamicsError> {
    if frame >= model.frames.len() {
        return Err(DynamicsError::BadIndex {
            what: "frame",
            index: frame,
            count: model.frames.len(),
        });
    }
    Ok(())
}

pub(crate) fn joint(model: &Model, joint: usize) -> Result<(), DynamicsError> {
    if joint >= model.njoints {
        return Err(DynamicsError::BadIndex {
            what: "joint",
            index: joint,
            count: model.njoints,
        });
    }
    Ok(())
}
