//! Centre of mass `c = Σ m_i c_i / m`, its velocity and acceleration, and its Jacobian `J_com` (3 × nv) with
//! `ċ = J_com v`.
//!
//! For coordinate `k` of joint `j`, with world motion axis `[v_k; ω_k]` (at the world origin) and `m_j`, `c_j`
//! the mass and world CoM of the subtree of `j`: `J_com[:, k] = (m_j / m) (v_k + ω_k × c_j)`.

use mrqp_spatial::{Se3, Vec3};

use crate::check;
use crate::data::Data;
use crate::error::DynamicsError;
use crate::kinematics::{forward_kinematics, forward_kinematics_acceleration, forward_kinematics_velocity};
use crate::model::Model;

fn subtree_coms(model: &Model, data: &mut Data) {
    for i in 0..model.njoints {
        let inertia = &model.inertias[i];
        data.subtree_mass[i] = inertia.mass;
        data.subtree_com[i] = if i == 0 {
            Vec3::ZERO
        } else {
            data.world_from_joint[i].act_point(inertia.lever) * inertia.mass
        };
    }
    for i in (1..model.njoints).rev() {
        let p = model.parents[i];
        let (m, c) = (data.subtree_mass[i], data.subtree_com[i]);
        data.subtree_mass[p] += m;
        data.subtree_com[p] += c;
    }
    for i in 0..model.njoints {
        let m = data.subtree_mass[i];
        data.subtree_com[i] = if m > 0.0 {
            data.subtree_com[i] * (1.0 / m)
        } else {
            data.world_from_joint[i].translation
        };
    }
}

/// Centre of mass (world, m) into `data.subtree_com[0]` (and of every subtree), plus its velocity and
/// acceleration (world) when `v` and `a` are given. `q`: nq, `v`, `a`: nv. Returns the CoM.
pub fn center_of_mass(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: Option<&[f64]>,
    a: Option<&[f64]>,
) -> Result<Vec3, DynamicsError> {
    match (v, a) {
        (Some(v), Some(a)) => forward_kinematics_acceleration(model, data, q, v, a)?,
        (Some(v), None) => forward_kinematics_velocity(model, data, q, v)?,
        (None, None) => forward_kinematics(model, data, q)?,
        (None, Some(_)) => {
            return Err(DynamicsError::WrongLength {
                what: "v (required with a)",
                expected: model.nv,
                got: 0,
            });
        }
    }
    subtree_coms(model, data);
    let total = data.subtree_mass[0];
    let inv = if total > 0.0 { 1.0 / total } else { 0.0 };
    if v.is_some() {
        let mut vc = Vec3::ZERO;
        let mut ac = Vec3::ZERO;
        for i in 1..model.njoints {
            let inertia = &model.inertias[i];
            let c = inertia.lever;
            let vi = &data.v[i];
            let v_point = vi.linear + vi.angular.cross(c);
            let r = &data.world_from_joint[i].rotation;
            vc += (*r * v_point) * inertia.mass;
            if a.is_some() {
                let ai = &data.a[i];
                let a_point = ai.linear + ai.angular.cross(c) + vi.angular.cross(v_point);
                ac += (*r * a_point) * inertia.mass;
            }
        }
        data.com_velocity = vc * inv;
        data.com_acceleration = if a.is_some() { ac * inv } else { Vec3::ZERO };
    }
    Ok(data.subtree_com[0])
}

/// The CoM Jacobian `J_com` (3 × nv, world) into [`Data::com_jacobian`], with the CoM, the subtree CoMs and
/// the joint Jacobians as by-products. `q`: nq. Returns the CoM.
pub fn jacobian_center_of_mass(model: &Model, data: &mut Data, q: &[f64]) -> Result<Vec3, DynamicsError> {
    check::configuration(model, q)?;
    let mut o = Se3::IDENTITY;
    for i in 1..model.njoints {
        o = crate::kinematics::joint_placement(model, data, q, i, &o);
    }
    subtree_coms(model, data);
    let total = data.subtree_mass[0];
    let inv = if total > 0.0 { 1.0 / total } else { 0.0 };
    for i in 1..model.njoints {
        let o = data.world_from_joint[i];
        let jt = model.joints[i];
        let iv = model.idx_v[i];
        let w = data.subtree_mass[i] * inv;
        let c = data.subtree_com[i];
        for k in 0..model.nvs[i] {
            let col = jt.world_subspace_column_on(model.joint_axes[i], &o, k);
            col.write_to(&mut data.jacobian_world[6 * (iv + k)..6 * (iv + k) + 6]);
            let jc = (col.linear + col.angular.cross(c)) * w;
            jc.write_to(&mut data.com_jacobian[3 * (iv + k)..3 * (iv + k) + 3]);
        }
    }
    Ok(data.subtree_com[0])
}
