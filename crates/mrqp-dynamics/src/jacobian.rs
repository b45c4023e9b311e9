//! Joint and frame Jacobians, frame velocities and accelerations, in three reference frames.
//!
//! The joint Jacobians `J` (6 × nv, [`Data::joint_jacobians`]) hold, in column `k`, the spatial motion axis of
//! velocity coordinate `k` in the WORLD convention: expressed in world axes at the world origin. The Jacobian
//! of a frame `f` on the body of joint `j` keeps the columns of the joints supporting `j` (zero elsewhere):
//! `v_f = J_f v`, in the [`ReferenceFrame`] asked for.

use faer::MatMut;
use mrqp_spatial::{Motion, Se3};

use crate::check;
use crate::data::Data;
use crate::error::DynamicsError;
use crate::kinematics::joint_placement;
use crate::model::{FrameId, JointId, Model};

/// The frame in which a spatial quantity of a frame `f` is expressed (Pinocchio's `ReferenceFrame`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReferenceFrame {
    /// World axes, moment point at the world origin (the "spatial" velocity).
    World,
    /// The axes of `f`, at the origin of `f` (the "body" velocity).
    Local,
    /// World axes, at the origin of `f`: the linear part is the velocity of the frame's origin in the world.
    LocalWorldAligned,
}

/// Computes forward kinematics and the joint Jacobians `J` (6 × nv, WORLD convention). `q`: nq.
pub fn compute_joint_jacobians(model: &Model, data: &mut Data, q: &[f64]) -> Result<(), DynamicsError> {
    check::configuration(model, q)?;
    let mut o = Se3::IDENTITY;
    for i in 1..model.njoints {
        o = joint_placement(model, data, q, i, &o);
        write_world_columns(model, data, i, &o);
    }
    Ok(())
}

/// Writes the columns of joint `i` of the joint Jacobians (`world_from_joint · S`) from its world placement `o`.
#[inline(always)]
pub(crate) fn write_world_columns(model: &Model, data: &mut Data, i: usize, o: &Se3) {
    let (jt, axis) = (model.joints[i], model.joint_axes[i]);
    let (iv, nvi) = (model.idx_v[i], model.nvs[i]);
    let (cols, _) = data.jacobian_world[6 * iv..6 * (iv + nvi)].as_chunks_mut::<6>();
    for (k, c) in cols.iter_mut().enumerate() {
        *c = jt.world_subspace_column_on(axis, o, k).to_array();
    }
}

/// Writes the Jacobian (6 × nv) of a frame on the body of joint `joint` into `out`: for each column of a joint
/// supporting `joint`, `column` of the world column (world axes, world origin), every other column zero.
/// Generic over `column` so that each reference frame gets its own loop (no per-column branch on the frame,
/// the placement kept in registers).
#[inline(always)]
fn jacobian_of<F: Fn(&[f64; 6]) -> [f64; 6]>(
    model: &Model,
    data: &Data,
    joint: JointId,
    mut out: MatMut<'_, f64>,
    column: F,
) -> Result<(), DynamicsError> {
    if out.nrows() != 6 || out.ncols() != model.nv {
        return Err(DynamicsError::WrongLength {
            what: "jacobian (6 x nv)",
            expected: 6 * model.nv,
            got: out.nrows() * out.ncols(),
        });
    }
    // The supporting columns, walked from the joint's last one down through `dof_parent` (decreasing).
    let first = if joint == 0 {
        None
    } else {
        Some(model.idx_v[joint] + model.nvs[joint] - 1)
    };
    let (world, _) = data.jacobian_world.as_chunks::<6>();
    if out.row_stride() == 1
        && let Some(out) = out.as_mut().try_as_col_major_mut()
    {
        // Each column written once, from the last: the next supporting column expressed, any other zero.
        let mut next = first;
        for (j, col) in out.col_iter_mut().enumerate().rev() {
            let Some(col) = col.as_slice_mut().first_chunk_mut::<6>() else {
                continue;
            };
            if next == Some(j) {
                *col = world.get(j).map_or([0.0; 6], &column);
                next = model.dof_parent[j];
            } else {
                *col = [0.0; 6];
            }
        }
        return Ok(());
    }
    out.fill(0.0);
    let mut k = first;
    while let Some(c) = k {
        if let Some(w) = world.get(c) {
            let col = column(w);
            for r in 0..6 {
                out[(r, c)] = col[r];
            }
        }
        k = model.dof_parent[c];
    }
    Ok(())
}

/// The Jacobian of a frame placed at `world_from_joint * joint_from_frame` on the body of joint `joint`, in
/// `rf`. LOCAL_WORLD_ALIGNED needs only the frame's origin: the translation of that product, the same
/// operations without the rotation product.
#[inline(always)]
fn placed_jacobian(
    model: &Model,
    data: &Data,
    joint: JointId,
    world_from_joint: &Se3,
    joint_from_frame: Option<&Se3>,
    rf: ReferenceFrame,
    out: MatMut<'_, f64>,
) -> Result<(), DynamicsError> {
    match rf {
        ReferenceFrame::World => jacobian_of(model, data, joint, out, |c| *c),
        ReferenceFrame::Local => {
            let x = match joint_from_frame {
                Some(f) => *world_from_joint * *f,
                None => *world_from_joint,
            };
            jacobian_of(model, data, joint, out, |c| {
                x.act_inv_motion(&Motion::from_slice(c)).to_array()
            })
        }
        ReferenceFrame::LocalWorldAligned => {
            let p = match joint_from_frame {
                Some(f) => world_from_joint.rotation * f.translation + world_from_joint.translation,
                None => world_from_joint.translation,
            };
            jacobian_of(model, data, joint, out, |c| {
                Motion::from_slice(c).at_point(p).to_array()
            })
        }
    }
}

/// The Jacobian `J_f` (6 × nv) of frame `frame` in reference frame `rf`, written into `out`: `v_f = J_f v`,
/// rows `[linear; angular]` (m/s and rad/s per unit of velocity coordinate).
///
/// Requires a fresh [`compute_joint_jacobians`]. Columns of joints that do not support the frame are zero.
pub fn frame_jacobian(
    model: &Model,
    data: &Data,
    frame: FrameId,
    rf: ReferenceFrame,
    out: MatMut<'_, f64>,
) -> Result<(), DynamicsError> {
    check::frame(model, frame)?;
    let f = &model.frames[frame];
    let o = &data.world_from_joint[f.parent_joint];
    placed_jacobian(model, data, f.parent_joint, o, Some(&f.joint_from_frame), rf, out)
}

/// The Jacobian (6 × nv) of joint `joint`'s frame in reference frame `rf`, written into `out`.
/// Requires a fresh [`compute_joint_jacobians`].
pub fn joint_jacobian(
    model: &Model,
    data: &Data,
    joint: JointId,
    rf: ReferenceFrame,
    out: MatMut<'_, f64>,
) -> Result<(), DynamicsError> {
    check::joint(model, joint)?;
    let o = &data.world_from_joint[joint];
    placed_jacobian(model, data, joint, o, None, rf, out)
}

fn frame_motion(
    model: &Model,
    data: &Data,
    frame: FrameId,
    rf: ReferenceFrame,
    local: &[Motion],
) -> Result<Motion, DynamicsError> {
    check::frame(model, frame)?;
    let f = &model.frames[frame];
    let m_frame_local = f.joint_from_frame.act_inv_motion(&local[f.parent_joint]);
    Ok(match rf {
        ReferenceFrame::Local => m_frame_local,
        ReferenceFrame::World => {
            (data.world_from_joint[f.parent_joint] * f.joint_from_frame).act_motion(&m_frame_local)
        }
        ReferenceFrame::LocalWorldAligned => {
            let r = data.world_from_joint[f.parent_joint].rotation * f.joint_from_frame.rotation;
            Motion::new(r * m_frame_local.linear, r * m_frame_local.angular)
        }
    })
}

/// Spatial velocity of a frame in `rf` (m/s, rad/s). Requires a fresh [`crate::forward_kinematics_velocity`]
/// (or acceleration variant).
pub fn frame_velocity(
    model: &Model,
    data: &Data,
    frame: FrameId,
    rf: ReferenceFrame,
) -> Result<Motion, DynamicsError> {
    frame_motion(model, data, frame, rf, &data.v)
}

/// Spatial acceleration of a frame in `rf` (m/s², rad/s²), without gravity. Requires a fresh
/// [`crate::forward_kinematics_acceleration`].
pub fn frame_acceleration(
    model: &Model,
    data: &Data,
    frame: FrameId,
    rf: ReferenceFrame,
) -> Result<Motion, DynamicsError> {
    frame_motion(model, data, frame, rf, &data.a)
}

/// Classical acceleration of a frame in `rf`: the spatial acceleration with `ω × v` added to its linear part,
/// i.e. the second time derivative of the frame origin's position when `rf` is
/// [`ReferenceFrame::LocalWorldAligned`]. With the acceleration from forward kinematics at `v̇ = 0`, this is
/// the drift `J̇ v` of position tasks. Requires a fresh [`crate::forward_kinematics_acceleration`].
pub fn frame_classical_acceleration(
    model: &Model,
    data: &Data,
    frame: FrameId,
    rf: ReferenceFrame,
) -> Result<Motion, DynamicsError> {
    let v = frame_velocity(model, data, frame, rf)?;
    let mut a = frame_acceleration(model, data, frame, rf)?;
    a.linear += v.angular.cross(v.linear);
    Ok(a)
}
