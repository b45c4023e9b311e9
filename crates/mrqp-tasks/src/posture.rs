//! [`PostureTask`]: joint-space tracking of a configuration `q*` on an entity's manifold.
//!
//! ```text
//! e = q ⊖ q*  = difference(q*, q)   (nv: rad, m; the free-flyer part in the base frame)
//! rows (selected coordinates c):  q̈_c = −K_p e_c − K_d (v_c − v*_c) + a*_c
//! ```
//!
//! `J` is a selection of the entity's acceleration block (drift 0). By default every coordinate is
//! selected; `skip_free_flyer` leaves out the six free-flyer coordinates, as Tasks' PostureTask does.
//! Per-joint weights are per selected coordinate.

use mrqp_dynamics::{JointType, Model, difference};

use crate::common::Gains;
use crate::error::{TaskError, sized};
use crate::layout::{EntityId, VariableBlock, VariableLayout};
use crate::rows::TaskRows;
use crate::task::impl_task;

/// Joint-space posture task (see the [module docs](self)).
#[derive(Clone, Debug)]
pub struct PostureTask {
    coords: Vec<usize>,
    target: Vec<f64>,
    velocity: Vec<f64>,
    acceleration: Vec<f64>,
    error: Vec<f64>,
    gains: Gains,
    rows: TaskRows,
    nq: usize,
    nv: usize,
}

impl PostureTask {
    /// A posture task for `entity` (whose model is `model`), target the configuration `target` (nq),
    /// zero reference velocity and acceleration. Errors: block/model size mismatch, invalid target.
    pub fn new(
        layout: &VariableLayout,
        entity: EntityId,
        model: &Model,
        target: &[f64],
        skip_free_flyer: bool,
        gains: Gains,
        weight: f64,
    ) -> Result<Self, TaskError> {
        gains.check()?;
        let nv = layout.entity(entity)?.nv;
        if nv != model.nv {
            return Err(TaskError::WrongSize {
                what: "model nv (entity block)",
                expected: nv,
                got: model.nv,
            });
        }
        let skip = skip_free_flyer && model.njoints > 1 && model.joints[1] == JointType::FreeFlyer;
        let first = if skip { 6 } else { 0 };
        let coords: Vec<usize> = (first..nv).collect();
        let k = coords.len();
        let mut rows = TaskRows::new(layout, k, &[VariableBlock::Acceleration(entity)])?;
        {
            let mut p = rows.jacobian.piece_mut(0);
            for (i, &c) in coords.iter().enumerate() {
                p[(i, c)] = 1.0;
            }
        }
        rows.set_weight(weight)?;
        let mut t = PostureTask {
            coords,
            target: vec![0.0; model.nq],
            velocity: vec![0.0; nv],
            acceleration: vec![0.0; nv],
            error: vec![0.0; nv],
            gains,
            rows,
            nq: model.nq,
            nv,
        };
        t.set_target(model, target)?;
        Ok(t)
    }

    /// Number of rows (selected coordinates).
    pub fn nrows(&self) -> usize {
        self.coords.len()
    }
    /// The selected velocity coordinates of the entity, one per row.
    pub fn coordinates(&self) -> &[usize] {
        &self.coords
    }
    /// Sets `q*` (nq, a valid configuration of `model`: unit quaternions).
    pub fn set_target(&mut self, model: &Model, q: &[f64]) -> Result<(), TaskError> {
        sized("posture target", q, self.nq)?;
        // Validates quaternions through the dynamics crate's own checks.
        difference(model, q, q, &mut self.error)?;
        self.target.copy_from_slice(q);
        Ok(())
    }
    /// Sets the reference velocity `v*` (nv) and acceleration `a*` (nv).
    pub fn set_reference(&mut self, v: &[f64], a: &[f64]) -> Result<(), TaskError> {
        sized("posture reference velocity", v, self.nv)?;
        sized("posture reference acceleration", a, self.nv)?;
        self.velocity.copy_from_slice(v);
        self.acceleration.copy_from_slice(a);
        Ok(())
    }
    /// `q ⊖ q*` (nv) at the last update.
    pub fn error(&self) -> &[f64] {
        &self.error
    }
    /// Writes the rows at state `(q, v)` (nq, nv). Allocation-free.
    pub fn update(&mut self, model: &Model, q: &[f64], v: &[f64]) -> Result<(), TaskError> {
        if model.nq != self.nq || model.nv != self.nv {
            return Err(TaskError::WrongSize {
                what: "model nv (entity block)",
                expected: self.nv,
                got: model.nv,
            });
        }
        sized("v", v, self.nv)?;
        difference(model, &self.target, q, &mut self.error)?;
        let g = self.gains;
        for (i, &c) in self.coords.iter().enumerate() {
            self.rows.rhs[i] =
                -g.stiffness * self.error[c] - g.damping * (v[c] - self.velocity[c]) + self.acceleration[c];
        }
        Ok(())
    }
}

impl_task!(PostureTask, rows: rows, gains: gains);
