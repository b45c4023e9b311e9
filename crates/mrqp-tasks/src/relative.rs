//! [`RelativePoseTask`]: the pose of frame `a` (entity A) relative to frame `b` (entity B), 6 rows.
//!
//! Target `b_from_a*` = `(R*, p*)`. With `r = R_b p*` (world) the desired position of `a` is `p_b + r`:
//!
//! ```text
//! e_p = p_a − p_b − r,              ė_p = ṗ_a − ṗ_b − ω_b × r
//! ë_p = p̈_a − p̈_b − ω̇_b × r − ω_b × (ω_b × r)
//! e_R = log3(R_a (R_b R*)ᵀ),        ė_R ≈ ω_a − ω_b          (world axes, first order as in crate::frame)
//! rows:  [J_a,lin]  q̈_A − [J_b,lin − [r]× J_b,ang] q̈_B = −K_p e_p − K_d ė_p − drift_p
//!        [J_a,ang]  q̈_A − [J_b,ang]                q̈_B = −K_p e_R − K_d ė_R − drift_R
//! drift_p = (J̇v)_a,lin − (J̇v)_b,lin − (J̇v)_b,ang × r − ω_b × (ω_b × r),  drift_R = (J̇v)_a,ang − (J̇v)_b,ang
//! ```
//!
//! **Cross-entity coupling.** Unlike Tasks' MultiRobotTransformTask (which keeps only the diagonal blocks
//! `J_Aᵀ W J_A` and `J_Bᵀ W J_B`), one row set spans both acceleration blocks, so the assembly's
//! `Jᵀ W J` contains the off-diagonal blocks `−J_Aᵀ W J_B`: the cost is exactly the weighted squared
//! error of the relative acceleration, and both entities share the correction instead of each
//! pretending the other stands still. When A and B are the same entity, a single block holds
//! `J_a − J_b`.

use mrqp_dynamics::spatial::{Mat3, Se3, Vec3, log3};
use mrqp_dynamics::{Data, Model};

use crate::common::{Gains, put_vec3, rows3};
use crate::error::TaskError;
use crate::kinematics::FrameState;
use crate::layout::{EntityId, VariableBlock, VariableLayout};
use crate::rows::TaskRows;
use crate::task::impl_task;

/// Relative pose task between frames of two entities (see the [module docs](self)).
#[derive(Clone, Debug)]
pub struct RelativePoseTask {
    a: FrameState,
    b: FrameState,
    same_entity: bool,
    target: Se3,
    gains: Gains,
    rows: TaskRows,
}

impl RelativePoseTask {
    /// A task on frame `frame_a` of entity `entity_a` (model `model_a`) relative to frame `frame_b` of
    /// entity `entity_b` (model `model_b`), target `b_from_a* = identity` (the frames coincide).
    pub fn new(
        layout: &VariableLayout,
        (entity_a, model_a, frame_a): (EntityId, &Model, &str),
        (entity_b, model_b, frame_b): (EntityId, &Model, &str),
        gains: Gains,
        weight: f64,
    ) -> Result<Self, TaskError> {
        gains.check()?;
        for (e, m) in [(entity_a, model_a), (entity_b, model_b)] {
            let nv = layout.entity(e)?.nv;
            if nv != m.nv {
                return Err(TaskError::WrongSize {
                    what: "model nv (entity block)",
                    expected: nv,
                    got: m.nv,
                });
            }
        }
        let same_entity = entity_a == entity_b;
        let blocks_two = [
            VariableBlock::Acceleration(entity_a),
            VariableBlock::Acceleration(entity_b),
        ];
        let blocks: &[VariableBlock] = if same_entity {
            &blocks_two[..1]
        } else {
            &blocks_two
        };
        let mut rows = TaskRows::new(layout, 6, blocks)?;
        rows.set_weight(weight)?;
        Ok(RelativePoseTask {
            a: FrameState::new(model_a, frame_a)?,
            b: FrameState::new(model_b, frame_b)?,
            same_entity,
            target: Se3::IDENTITY,
            gains,
            rows,
        })
    }
    /// Sets `b_from_a*`.
    pub fn set_target(&mut self, b_from_a: Se3) -> Result<(), TaskError> {
        if !b_from_a.is_finite() {
            return Err(TaskError::NonFinite {
                what: "relative pose target",
            });
        }
        self.target = b_from_a;
        Ok(())
    }
    /// `[e_p; e_R]` at the last update (world; m, rad).
    pub fn error(&self) -> [f64; 6] {
        let (ep, er) = self.errors();
        [ep.x, ep.y, ep.z, er.x, er.y, er.z]
    }
    fn errors(&self) -> (Vec3, Vec3) {
        let (pa, pb) = (&self.a.placement, &self.b.placement);
        let r = pb.rotation * self.target.translation;
        let ep = pa.translation - pb.translation - r;
        let er = log3(&(pa.rotation * (pb.rotation * self.target.rotation).transpose()));
        (ep, er)
    }
    /// Writes the rows from both entities' `Data` (each prepared by [`crate::prepare_entity`]).
    /// Allocation-free.
    pub fn update(
        &mut self,
        model_a: &Model,
        data_a: &Data,
        model_b: &Model,
        data_b: &Data,
    ) -> Result<(), TaskError> {
        self.a.update(model_a, data_a)?;
        self.b.update(model_b, data_b)?;
        let r = self.b.placement.rotation * self.target.translation;
        let (ep, er) = self.errors();
        let (va, vb) = (self.a.velocity, self.b.velocity);
        let (da, db) = (self.a.drift, self.b.drift);
        let wb = vb.angular;
        let dep = va.linear - vb.linear - wb.cross(r);
        let der = va.angular - vb.angular;
        let drift_p = da.linear - db.linear - db.angular.cross(r) - wb.cross(wb.cross(r));
        let drift_r = da.angular - db.angular;
        let g = self.gains;
        put_vec3(&mut self.rows.rhs, 0, g.desired(ep, dep, Vec3::ZERO) - drift_p);
        put_vec3(&mut self.rows.rhs, 3, g.desired(er, der, Vec3::ZERO) - drift_r);
        let id = Mat3::IDENTITY;
        let skew = Mat3::skew(r);
        let ja = self.a.jacobian.as_ref();
        let jb = self.b.jacobian.as_ref();
        {
            let mut p = self.rows.jacobian.piece_mut(0);
            rows3(&mut p, 0, ja, 0, &id, 1.0, false);
            rows3(&mut p, 3, ja, 3, &id, 1.0, false);
        }
        let ib = if self.same_entity { 0 } else { 1 };
        let acc = self.same_entity;
        let mut p = self.rows.jacobian.piece_mut(ib);
        rows3(&mut p, 0, jb, 0, &id, -1.0, acc);
        rows3(&mut p, 0, jb, 3, &skew, 1.0, true);
        rows3(&mut p, 3, jb, 3, &id, -1.0, acc);
        Ok(())
    }
}

impl_task!(RelativePoseTask, rows: rows, gains: gains);
