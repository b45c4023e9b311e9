//! Forward kinematics: placements, velocities and accelerations of every joint, and frame placements.
//!
//! For joint `i` with parent `λ`: `λ_from_i = P_i M_i(q_i)`, `world_from_i = world_from_λ · λ_from_i`,
//! `v_i = i_from_λ · v_λ + S_i q̇_i`, `a_i = i_from_λ · a_λ + S_i q̈_i + v_i × (S_i q̇_i)`, all in the local
//! (joint) frame, `v_0 = a_0 = 0`.

use mrqp_spatial::{Motion, Se3};

use crate::check;
use crate::data::Data;
use crate::error::DynamicsError;
use crate::model::{FrameId, Model};

/// Writes `parent_from_joint[i]` and `world_from_joint[i]` and returns the latter. `prev` is
/// `world_from_joint[i - 1]`, just computed by the caller: along a chain (parent `i - 1`, the common case of
/// the depth-first order) the parent's placement is taken from registers instead of being read back from the
/// store that has just written it.
#[inline(always)]
pub(crate) fn joint_placement(model: &Model, data: &mut Data, q: &[f64], i: usize, prev: &Se3) -> Se3 {
    let jt = &model.joints[i];
    let iq = model.idx_q[i];
    let li = jt.placed_transform(&model.joint_placements[i], &q[iq..iq + model.nqs[i]]);
    data.parent_from_joint[i] = li;
    let p = model.parents[i];
    let o = if p == 0 {
        li
    } else if p + 1 == i {
        *prev * li
    } else {
        data.world_from_joint[p] * li
    };
    data.world_from_joint[i] = o;
    o
}

/// Computes `parent_from_joint` and `world_from_joint` of every joint. `q`: nq.
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) -> Result<(), DynamicsError> {
    check::configuration(model, q)?;
    let mut o = Se3::IDENTITY;
    for i in 1..model.njoints {
        o = joint_placement(model, data, q, i, &o);
    }
    Ok(())
}

/// Forward kinematics of placements and velocities: also writes `data.v` (local frames). `q`: nq, `v`: nv.
pub fn forward_kinematics_velocity(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
) -> Result<(), DynamicsError> {
    check::configuration(model, q)?;
    check::vector("v", v, model.nv)?;
    let mut o = Se3::IDENTITY;
    for i in 1..model.njoints {
        o = joint_placement(model, data, q, i, &o);
        let iv = model.idx_v[i];
        let vj = model.joints[i].motion(&v[iv..iv + model.nvs[i]]);
        let p = model.parents[i];
        data.v[i] = if p == 0 {
            vj
        } else {
            data.parent_from_joint[i].act_inv_motion(&data.v[p]) + vj
        };
    }
    Ok(())
}

/// Forward kinematics of placements, velocities and accelerations: writes `data.v` and `data.a` (local frames,
/// spatial accelerations without gravity). `q`: nq, `v`, `a`: nv.
pub fn forward_kinematics_acceleration(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
) -> Result<(), DynamicsError> {
    check::configuration(model, q)?;
    check::vector("v", v, model.nv)?;
    check::vector("a", a, model.nv)?;
    let mut o = Se3::IDENTITY;
    for i in 1..model.njoints {
        o = joint_placement(model, data, q, i, &o);
        let (iv, nvi) = (model.idx_v[i], model.nvs[i]);
        let jt = &model.joints[i];
        let vj = jt.motion(&v[iv..iv + nvi]);
        let aj = jt.motion(&a[iv..iv + nvi]);
        let p = model.parents[i];
        let li = &data.parent_from_joint[i];
        let (vp, ap) = if p == 0 {
            (Motion::ZERO, Motion::ZERO)
        } else {
            (data.v[p], data.a[p])
        };
        let vi = li.act_inv_motion(&vp) + vj;
        data.v[i] = vi;
        data.a[i] = li.act_inv_motion(&ap) + aj + vi.cross_motion(&vj);
    }
    Ok(())
}

/// Writes `data.world_from_frame` for every frame from the joint placements. Requires a fresh
/// [`forward_kinematics`] (or one of its velocity/acceleration variants).
pub fn update_frame_placements(model: &Model, data: &mut Data) {
    for (k, f) in model.frames.iter().enumerate() {
        data.world_from_frame[k] = data.world_from_joint[f.parent_joint] * f.joint_from_frame;
    }
}

/// `world_from_frame` of one frame, computed from the joint placements (requires fresh forward kinematics).
pub fn frame_placement(model: &Model, data: &Data, frame: FrameId) -> Result<Se3, DynamicsError> {
    check::frame(model, frame)?;
    let f = &model.frames[frame];
    Ok(data.world_from_joint[f.parent_joint] * f.joint_from_frame)
}
