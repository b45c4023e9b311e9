//! The mirrored hand pose of the paper (eqs. 8–12) and [`MirroredHandTask`], a [`FramePoseTask`] on the
//! robot's hand whose target is the mirrored human hand.
//!
//! Both reference frames (`world_from_href`, `world_from_rref`) sit between the feet with x forward, y left,
//! z up; the human and the robot face each other. For the human hand `href_from_hhand = (R_H, p_H)`:
//!
//! ```text
//! (8)  q_H = {w, x, y, z}  →  q_M = {z, y, x, w}          (orientation, coefficients renamed)
//! (9)  x_M = x_H      (10) z_M = z_H
//! (11) y_M = y_H                        without contact
//!      y_M = y_0^R + (y_0^H − y_H)      with contact (y_0: both hands' y at contact onset, own ref frames)
//! (12) world_from_rhand* = world_from_rref · Mirror(href_from_hhand)
//! ```
//!
//! **What eq. 8 is.** The map `L: (w, x, y, z) ↦ (z, y, x, w)` is an orthogonal map of R⁴ with determinant
//! +1 (two transpositions), so it is `q ↦ a q b` for unit quaternions `a`, `b`: from `L(1) = k`,
//! `L(i) = j`, `L(j) = i`, `L(k) = 1` one finds `a = j`, `b = −i`, i.e. `L(q) = −j q i`. As rotations
//! (the sign is irrelevant): `R_M = R_y(π) R_H R_x(π)`. Since the reflection `S = diag(1, −1, 1)` across
//! the sagittal (xz) plane acts on rotations as `S R S = R_y(π) R R_y(π)`, this is
//!
//! ```text
//! R_M = (S R_H S) · R_z(π)
//! ```
//!
//! the orientation mirrored across the sagittal plane, followed by a half turn about the hand's own z
//! axis (a change of hand-frame convention between the human's hand and the robot's hand). It is always a
//! proper rotation, so the literal mapping is implemented as printed ([`mirror_quaternion`]) and
//! [`mirror_rotation`] computes the same rotation from `S R S R_z(π)` (the tests check both agree). The
//! product in eq. 12 is written in the paper as `Mirror(·) · T_W^{R ref}`; it is implemented as the
//! composition that maps hand coordinates to world, `world_from_rref · rref_from_rhand*`.

use mrqp_dynamics::spatial::{Mat3, Quat, Se3, Vec3};
use mrqp_dynamics::{Data, Model};

use crate::common::Gains;
use crate::error::TaskError;
use crate::frame::{FramePoseTask, FrameTarget};
use crate::layout::{EntityId, VariableLayout};
use crate::rows::TaskRows;
use crate::task::{Task, WeightsMut};

/// Eq. 8 literally: `{w, x, y, z} → {z, y, x, w}` (new `w` = old `z`, new `x` = old `y`, new `y` = old `x`,
/// new `z` = old `w`).
pub fn mirror_quaternion(q: Quat) -> Quat {
    Quat {
        w: q.z,
        x: q.y,
        y: q.x,
        z: q.w,
    }
}

/// The rotation of eq. 8 written geometrically: `S R S · R_z(π)` with `S = diag(1, −1, 1)`.
pub fn mirror_rotation(r: &Mat3) -> Mat3 {
    let s = Mat3::diag(Vec3::new(1.0, -1.0, 1.0));
    s * *r * s * Mat3::rot_z(std::f64::consts::PI)
}

/// The mirroring operation of eqs. 8–11, with the contact state of eq. 11.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct HandMirror {
    /// `(y_0^R, y_0^H)` (m) when in contact.
    contact: Option<(f64, f64)>,
}

impl HandMirror {
    /// A mirror without contact.
    pub fn new() -> Self {
        HandMirror::default()
    }
    /// Enters the contact mode of eq. 11 with the robot hand's `y_0^R` (in `rref`) and the human hand's
    /// `y_0^H` (in `href`) at contact onset (m).
    pub fn begin_contact(&mut self, y0_robot: f64, y0_human: f64) -> Result<(), TaskError> {
        if !(y0_robot.is_finite() && y0_human.is_finite()) {
            return Err(TaskError::NonFinite {
                what: "contact onset y",
            });
        }
        self.contact = Some((y0_robot, y0_human));
        Ok(())
    }
    /// Leaves the contact mode.
    pub fn end_contact(&mut self) {
        self.contact = None;
    }
    /// Whether the contact mode is on.
    pub fn in_contact(&self) -> bool {
        self.contact.is_some()
    }
    /// `rref_from_rhand*` = Mirror(`href_from_hhand`) (eqs. 8–11).
    pub fn mirror(&self, href_from_hhand: &Se3) -> Result<Se3, TaskError> {
        if !href_from_hhand.is_finite() {
            return Err(TaskError::NonFinite {
                what: "human hand pose",
            });
        }
        let p = href_from_hhand.translation;
        let y = match self.contact {
            None => p.y,
            Some((y0r, y0h)) => y0r + (y0h - p.y),
        };
        let q = mirror_quaternion(Quat::from_rotation(&href_from_hhand.rotation));
        Ok(Se3::from_quat(&q, Vec3::new(p.x, y, p.z)))
    }
}

/// A [`FramePoseTask`] on the robot hand whose target is eq. 12 (see the [module docs](self)). The
/// reference velocity and acceleration of the target are zero (the target moves with the mocap stream;
/// the PD gains track it).
#[derive(Clone, Debug)]
pub struct MirroredHandTask {
    pose: FramePoseTask,
    mirror: HandMirror,
    world_from_rref: Se3,
    href_from_hhand: Se3,
}

impl MirroredHandTask {
    /// A task on the robot hand frame `hand_frame` of entity `entity` (model `model`).
    pub fn new(
        layout: &VariableLayout,
        entity: EntityId,
        model: &Model,
        hand_frame: &str,
        gains: Gains,
        weight: f64,
    ) -> Result<Self, TaskError> {
        Ok(MirroredHandTask {
            pose: FramePoseTask::new(layout, entity, model, hand_frame, gains, weight)?,
            mirror: HandMirror::new(),
            world_from_rref: Se3::IDENTITY,
            href_from_hhand: Se3::IDENTITY,
        })
    }
    /// Sets the robot reference frame `world_from_rref` and the human hand `href_from_hhand` (the latter
    /// from the human model or the mocap, in the human reference frame).
    pub fn set_inputs(&mut self, world_from_rref: Se3, href_from_hhand: Se3) -> Result<(), TaskError> {
        if !(world_from_rref.is_finite() && href_from_hhand.is_finite()) {
            return Err(TaskError::NonFinite {
                what: "mirrored hand inputs",
            });
        }
        self.world_from_rref = world_from_rref;
        self.href_from_hhand = href_from_hhand;
        Ok(())
    }
    /// Begins the contact mode with the robot hand's `y` in `rref` taken from its placement at the last
    /// [`Self::update`] and the human hand's `y` from the current inputs.
    pub fn begin_contact(&mut self) -> Result<(), TaskError> {
        let hand = self.pose.frame_state().placement;
        let y0r = self.world_from_rref.act_inv_point(hand.translation).y;
        self.mirror.begin_contact(y0r, self.href_from_hhand.translation.y)
    }
    /// Ends the contact mode.
    pub fn end_contact(&mut self) {
        self.mirror.end_contact();
    }
    /// The mirror (contact state).
    pub fn mirror(&self) -> &HandMirror {
        &self.mirror
    }
    /// The desired `world_from_rhand` of eq. 12 for the current inputs.
    pub fn desired(&self) -> Result<Se3, TaskError> {
        Ok(self.world_from_rref * self.mirror.mirror(&self.href_from_hhand)?)
    }
    /// The wrapped pose task (gains, weights, axes).
    pub fn pose_task_mut(&mut self) -> &mut FramePoseTask {
        &mut self.pose
    }
    /// Computes the target (eq. 12) and writes the pose task's rows. Allocation-free.
    pub fn update(&mut self, model: &Model, data: &Data) -> Result<(), TaskError> {
        let t = self.desired()?;
        self.pose.set_target(FrameTarget::fixed(t))?;
        self.pose.update(model, data)
    }
}

/// The weights and gains are the wrapped pose task's.
impl Task for MirroredHandTask {
    fn rows(&self) -> &TaskRows {
        self.pose.rows()
    }
    fn weights_mut(&mut self) -> WeightsMut<'_> {
        self.pose.weights_mut()
    }
    fn gains(&self) -> Option<Gains> {
        self.pose.gains()
    }
    fn set_gains(&mut self, gains: Gains) -> Result<(), TaskError> {
        self.pose.set_gains(gains)
    }
}
