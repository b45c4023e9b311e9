//! [`ComTask`] (centre of mass, 3 rows, m) and [`MomentumTask`] (centroidal momentum, 6 rows).
//!
//! CoM: with `c = com(q)`, `ċ = J_com v`, `c̈ = J_com q̈ + J̇_com v`, where the drift `J̇_com v` is the CoM
//! acceleration at `q̈ = 0` (`center_of_mass(q, v, 0)`, see [`crate::prepare_entity`]):
//!
//! ```text
//! J_com q̈ = −K_p (c − c*) − K_d (ċ − ċ*) + c̈* − J̇_com v        (world axes)
//! ```
//!
//! Momentum: `h_G = A_G v = [p; L_G]` (kg·m/s; kg·m²/s about the CoM, world axes),
//! `ḣ_G = A_G q̈ + Ȧ_G v`. The momentum is a velocity-level quantity, so the task is first order with a
//! gain `K` (1/s):
//!
//! ```text
//! A_G q̈ = ḣ* − K (h_G − h*) − Ȧ_G v
//! ```

use mrqp_dynamics::spatial::{Force, Vec3};
use mrqp_dynamics::{Data, Model};

use crate::common::{Gains, put_vec3};
use crate::error::{TaskError, non_negative};
use crate::layout::{EntityId, VariableBlock, VariableLayout};
use crate::rows::TaskRows;
use crate::task::impl_task;

fn check_nv(layout: &VariableLayout, entity: EntityId, model: &Model) -> Result<usize, TaskError> {
    let nv = layout.entity(entity)?.nv;
    if nv != model.nv {
        return Err(TaskError::WrongSize {
            what: "model nv (entity block)",
            expected: nv,
            got: model.nv,
        });
    }
    Ok(nv)
}

/// Centre-of-mass task (see the [module docs](self)). Precondition of [`Self::update`]: `Data` prepared by
/// [`crate::prepare_entity`].
#[derive(Clone, Debug)]
pub struct ComTask {
    target: Vec3,
    velocity: Vec3,
    acceleration: Vec3,
    gains: Gains,
    rows: TaskRows,
    nv: usize,
    com: Vec3,
}

impl ComTask {
    /// A CoM task for `entity` with target `c*` = `target` (world, m).
    pub fn new(
        layout: &VariableLayout,
        entity: EntityId,
        model: &Model,
        target: Vec3,
        gains: Gains,
        weight: f64,
    ) -> Result<Self, TaskError> {
        gains.check()?;
        let nv = check_nv(layout, entity, model)?;
        let mut rows = TaskRows::new(layout, 3, &[VariableBlock::Acceleration(entity)])?;
        rows.set_weight(weight)?;
        let mut t = ComTask {
            target: Vec3::ZERO,
            velocity: Vec3::ZERO,
            acceleration: Vec3::ZERO,
            gains,
            rows,
            nv,
            com: Vec3::ZERO,
        };
        t.set_target(target, Vec3::ZERO, Vec3::ZERO)?;
        Ok(t)
    }
    /// Sets `c*` (m), `ċ*` (m/s), `c̈*` (m/s²), world.
    pub fn set_target(&mut self, c: Vec3, dc: Vec3, ddc: Vec3) -> Result<(), TaskError> {
        if !(c.is_finite() && dc.is_finite() && ddc.is_finite()) {
            return Err(TaskError::NonFinite { what: "CoM target" });
        }
        self.target = c;
        self.velocity = dc;
        self.acceleration = ddc;
        Ok(())
    }
    /// The CoM at the last update (world, m).
    pub fn com(&self) -> Vec3 {
        self.com
    }
    /// Writes the rows. Allocation-free.
    pub fn update(&mut self, model: &Model, data: &Data) -> Result<(), TaskError> {
        if model.nv != self.nv {
            return Err(TaskError::WrongSize {
                what: "model nv (entity block)",
                expected: self.nv,
                got: model.nv,
            });
        }
        let j = data.com_jacobian();
        let mut p = self.rows.jacobian.piece_mut(0);
        for c in 0..self.nv {
            for r in 0..3 {
                p[(r, c)] = j[(r, c)];
            }
        }
        self.com = data.com();
        let e = self.com - self.target;
        let de = data.com_velocity - self.velocity;
        let rhs = self.gains.desired(e, de, self.acceleration) - data.com_acceleration;
        if !rhs.is_finite() {
            return Err(TaskError::NonFinite { what: "CoM state" });
        }
        put_vec3(&mut self.rows.rhs, 0, rhs);
        Ok(())
    }
}

/// Centroidal momentum task (see the [module docs](self)). Precondition of [`Self::update`]: `Data`
/// prepared by [`crate::prepare_entity`] with `centroidal = true`.
#[derive(Clone, Debug)]
pub struct MomentumTask {
    target: Force,
    rate: Force,
    gain: f64,
    rows: TaskRows,
    nv: usize,
}

impl MomentumTask {
    /// A momentum task for `entity` with target `h*` = 0, `ḣ*` = 0, gain `K = gain` (1/s).
    pub fn new(
        layout: &VariableLayout,
        entity: EntityId,
        model: &Model,
        gain: f64,
        weight: f64,
    ) -> Result<Self, TaskError> {
        non_negative("momentum gain", gain)?;
        let nv = check_nv(layout, entity, model)?;
        let mut rows = TaskRows::new(layout, 6, &[VariableBlock::Acceleration(entity)])?;
        rows.set_weight(weight)?;
        Ok(MomentumTask {
            target: Force::ZERO,
            rate: Force::ZERO,
            gain,
            rows,
            nv,
        })
    }
    /// Sets `h*` and `ḣ*` (`[linear; angular]`, world axes, angular about the CoM).
    pub fn set_target(&mut self, h: Force, hdot: Force) -> Result<(), TaskError> {
        if !(h.is_finite() && hdot.is_finite()) {
            return Err(TaskError::NonFinite {
                what: "momentum target",
            });
        }
        self.target = h;
        self.rate = hdot;
        Ok(())
    }
    /// Sets the gain `K` (1/s).
    pub fn set_gain(&mut self, gain: f64) -> Result<(), TaskError> {
        non_negative("momentum gain", gain)?;
        self.gain = gain;
        Ok(())
    }
    /// Writes the rows. Allocation-free.
    pub fn update(&mut self, model: &Model, data: &Data) -> Result<(), TaskError> {
        if model.nv != self.nv {
            return Err(TaskError::WrongSize {
                what: "model nv (entity block)",
                expected: self.nv,
                got: model.nv,
            });
        }
        let a = data.centroidal_momentum_matrix();
        let mut p = self.rows.jacobian.piece_mut(0);
        for c in 0..self.nv {
            for r in 0..6 {
                p[(r, c)] = a[(r, c)];
            }
        }
        let h = data.centroidal_momentum;
        let d = data.centroidal_drift;
        let lin = self.rate.linear - (h.linear - self.target.linear) * self.gain - d.linear;
        let ang = self.rate.angular - (h.angular - self.target.angular) * self.gain - d.angular;
        if !(lin.is_finite() && ang.is_finite()) {
            return Err(TaskError::NonFinite {
                what: "momentum state",
            });
        }
        put_vec3(&mut self.rows.rhs, 0, lin);
        put_vec3(&mut self.rows.rhs, 3, ang);
        Ok(())
    }
}

impl_task!(ComTask, rows: rows, gains: gains);
impl_task!(MomentumTask, rows: rows);
