//! Frame tasks: [`FramePositionTask`] (3 rows), [`FrameOrientationTask`] (3 rows), [`FramePoseTask`]
//! (6 rows `[position; orientation]`), on one frame of one entity, with LOCAL_WORLD_ALIGNED Jacobians.
//!
//! With `p`, `R` the frame's world position and orientation, `[ṗ; ω] = J v` (LWA Jacobian, world axes) and
//! `[p̈; ω̇] = J q̈ + J̇ v`, and a target `(p*, R*)` with reference velocity `[ṗ*; ω*]` and acceleration
//! `[p̈*; ω̇*]` (world axes):
//!
//! ```text
//! position:    e_p = p − p*                 (m),   ė_p = ṗ − ṗ*
//! orientation: e_R = log3(R R*ᵀ)            (rad), ė_R ≈ ω − ω*   (world axes)
//! rows:        J_lin q̈ = −K_p e_p − K_d ė_p + p̈* − (J̇ v)_lin
//!              J_ang q̈ = −K_p e_R − K_d ė_R + ω̇* − (J̇ v)_ang
//! ```
//!
//! `e_R` is the rotation vector taking the target to the current orientation, in world axes (it equals
//! `R log3(R*ᵀ R)`, the local-axes error rotated to world). Its rate is taken to first order, `ė_R ≈ ω − ω*`
//! (exact at `e_R = 0`; the Tasks/TSID convention), which keeps the rows linear in `q̈` and makes the
//! closed loop a critically damped second-order system near the target. With [`Axes::Local`] each 3-row
//! group is pre-multiplied by `Rᵀ` (so the per-dimension weights act along the frame's own axes; the
//! orientation error is then `log3(R*ᵀ R)`).

use mrqp_dynamics::spatial::{Mat3, Motion, Se3, log3};
use mrqp_dynamics::{Data, Model};

use crate::common::{Axes, Gains, put_vec3, rows3};
use crate::error::TaskError;
use crate::kinematics::FrameState;
use crate::layout::{EntityId, VariableBlock, VariableLayout};
use crate::rows::TaskRows;
use crate::task::impl_task;

/// Target of a frame task: placement and feed-forward (world axes, LOCAL_WORLD_ALIGNED at the target).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameTarget {
    /// Desired `world_from_frame`.
    pub placement: Se3,
    /// Reference `[ṗ*; ω*]` (m/s, rad/s).
    pub velocity: Motion,
    /// Reference `[p̈*; ω̇*]` (m/s², rad/s²).
    pub acceleration: Motion,
}

impl FrameTarget {
    /// A fixed target at `placement` (zero velocity and acceleration).
    pub fn fixed(placement: Se3) -> Self {
        FrameTarget {
            placement,
            velocity: Motion::ZERO,
            acceleration: Motion::ZERO,
        }
    }
    fn is_finite(&self) -> bool {
        self.placement.is_finite() && self.velocity.is_finite() && self.acceleration.is_finite()
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Part {
    Position,
    Orientation,
    Pose,
}

#[derive(Clone, Debug)]
struct FrameCore {
    part: Part,
    state: FrameState,
    target: FrameTarget,
    gains: Gains,
    axes: Axes,
    rows: TaskRows,
    nv: usize,
}

impl FrameCore {
    fn new(
        part: Part,
        layout: &VariableLayout,
        entity: EntityId,
        model: &Model,
        frame: &str,
        gains: Gains,
        weight: f64,
    ) -> Result<Self, TaskError> {
        gains.check()?;
        let k = if part == Part::Pose { 6 } else { 3 };
        let nv = layout.entity(entity)?.nv;
        if nv != model.nv {
            return Err(TaskError::WrongSize {
                what: "model nv (entity block)",
                expected: nv,
                got: model.nv,
            });
        }
        let state = FrameState::new(model, frame)?;
        let mut rows = TaskRows::new(layout, k, &[VariableBlock::Acceleration(entity)])?;
        rows.set_weight(weight)?;
        Ok(FrameCore {
            part,
            state,
            target: FrameTarget::fixed(Se3::IDENTITY),
            gains,
            axes: Axes::World,
            rows,
            nv,
        })
    }

    fn set_target(&mut self, t: FrameTarget) -> Result<(), TaskError> {
        if !t.is_finite() {
            return Err(TaskError::NonFinite { what: "frame target" });
        }
        self.target = t;
        Ok(())
    }

    fn update(&mut self, model: &Model, data: &Data) -> Result<(), TaskError> {
        if model.nv != self.nv {
            return Err(TaskError::WrongSize {
                what: "model nv (entity block)",
                expected: self.nv,
                got: model.nv,
            });
        }
        self.state.update(model, data)?;
        let s = &self.state;
        let r = s.placement.rotation;
        let m = match self.axes {
            Axes::World => Mat3::IDENTITY,
            Axes::Local => r.transpose(),
        };
        let t = &self.target;
        let mut piece = self.rows.jacobian.piece_mut(0);
        let mut row = 0;
        if self.part != Part::Orientation {
            let e = s.placement.translation - t.placement.translation;
            let de = s.velocity.linear - t.velocity.linear;
            let rhs = self.gains.desired(e, de, t.acceleration.linear) - s.drift.linear;
            rows3(&mut piece, row, s.jacobian.as_ref(), 0, &m, 1.0, false);
            put_vec3(&mut self.rows.rhs, row, m * rhs);
            row += 3;
        }
        if self.part != Part::Position {
            let e = log3(&(r * t.placement.rotation.transpose()));
            let de = s.velocity.angular - t.velocity.angular;
            let rhs = self.gains.desired(e, de, t.acceleration.angular) - s.drift.angular;
            rows3(&mut piece, row, s.jacobian.as_ref(), 3, &m, 1.0, false);
            put_vec3(&mut self.rows.rhs, row, m * rhs);
        }
        Ok(())
    }

    fn error(&self) -> Motion {
        let s = &self.state;
        Motion::new(
            s.placement.translation - self.target.placement.translation,
            log3(&(s.placement.rotation * self.target.placement.rotation.transpose())),
        )
    }
}

macro_rules! frame_task {
    ($name:ident, $part:expr, $k:literal, $doc:literal) => {
        #[doc = $doc]
        ///
        /// See the [module docs](self) for the rows. Precondition of [`Self::update`]: the entity's `Data` was
        /// prepared by [`crate::prepare_entity`] at the current state.
        #[derive(Clone, Debug)]
        pub struct $name {
            core: FrameCore,
        }

        impl $name {
            /// Number of rows.
            pub const ROWS: usize = $k;

            /// A task on frame `frame` of `model`, whose acceleration block is `entity`'s in `layout`, with
            /// `gains`, task weight `weight` (unit per-dimension weights, world axes, target at identity).
            /// Errors: unknown frame, model nv different from the block size, negative gains or weight.
            pub fn new(
                layout: &VariableLayout,
                entity: EntityId,
                model: &Model,
                frame: &str,
                gains: Gains,
                weight: f64,
            ) -> Result<Self, TaskError> {
                Ok($name {
                    core: FrameCore::new($part, layout, entity, model, frame, gains, weight)?,
                })
            }
            /// Sets the target (finite).
            pub fn set_target(&mut self, target: FrameTarget) -> Result<(), TaskError> {
                self.core.set_target(target)
            }
            /// The target.
            pub fn target(&self) -> &FrameTarget {
                &self.core.target
            }
            /// Chooses world or local axes for the rows.
            pub fn set_axes(&mut self, axes: Axes) {
                self.core.axes = axes;
            }
            /// The controlled frame's state read at the last update.
            pub fn frame_state(&self) -> &FrameState {
                &self.core.state
            }
            /// `[e_p; e_R]` at the last update (world axes; m, rad).
            pub fn error(&self) -> Motion {
                self.core.error()
            }
            /// Writes the rows for the current state. Allocation-free.
            pub fn update(&mut self, model: &Model, data: &Data) -> Result<(), TaskError> {
                self.core.update(model, data)
            }
        }

        impl_task!($name, rows: core.rows, gains: core.gains);
    };
}

frame_task!(
    FramePositionTask,
    Part::Position,
    3,
    "Position of a frame's origin in the world (3 rows, m)."
);
frame_task!(
    FrameOrientationTask,
    Part::Orientation,
    3,
    "Orientation of a frame in the world (3 rows, rad; error `log3(R R*ᵀ)`)."
);
frame_task!(
    FramePoseTask,
    Part::Pose,
    6,
    "Position and orientation of a frame (6 rows `[position; orientation]`)."
);
