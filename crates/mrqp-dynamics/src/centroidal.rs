//! Centroidal dynamics: the centroidal momentum matrix `A_G` (6 × nv) with `h_G = A_G v`, and the momentum
//! rate `ḣ_G = A_G v̇ + Ȧ_G v`.
//!
//! `h_G = [p; L_G]` is the total linear momentum and the angular momentum about the CoM `c`, in world axes.
//! Column `k` of joint `j`: `A_G[:, k] = shift_c(Y^c_j J_k)` with `Y^c_j` the world composite inertia and
//! `shift_c([f; n]) = [f; n - c × f]`. The rate follows from Newton–Euler on each body:
//! `ḣ_O = Σ_i world_from_i (I_i a_i + v_i ×* I_i v_i)` and `ḣ_G = [ṗ; ṅ_O - c × ṗ]` (since `ċ × p = 0`).

use mrqp_spatial::{Force, Motion, OriginInertia, Se3, Vec3};

use crate::check;
use crate::data::Data;
use crate::error::DynamicsError;
use crate::kinematics::joint_placement;
use crate::model::Model;

/// Each joint's world placement, its body's world inertia (origin form) and its world Jacobian columns.
#[inline(never)]
fn composite_inertias_and_jacobians(model: &Model, data: &mut Data, q: &[f64]) {
    let mut o = Se3::IDENTITY;
    for i in 1..model.njoints {
        o = joint_placement(model, data, q, i, &o);
        data.world_composite_inertia[i] = model.placed_inertia(i, &o);
        crate::jacobian::write_world_columns(model, data, i, &o);
    }
    data.world_composite_inertia[0] = OriginInertia::ZERO;
}

/// Computes `A_G` into [`Data::centroidal_momentum_matrix`], `h_G = A_G v` into `data.centroidal_momentum`
/// and the CoM into `data.subtree_com[0]`. `q`: nq, `v`: nv. Also writes the world composite inertias and
/// the joint Jacobians.
pub fn ccrba(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<(), DynamicsError> {
    check::configuration(model, q)?;
    check::vector("v", v, model.nv)?;
    composite_inertias_and_jacobians(model, data, q);
    for i in (1..model.njoints).rev() {
        let p = model.parents[i];
        let yi = data.world_composite_inertia[i];
        data.world_composite_inertia[p] += yi;
    }
    let total = data.world_composite_inertia[0];
    let c = total.com();
    data.subtree_com[0] = c;
    data.subtree_mass[0] = total.mass;
    let mut h = Force::ZERO;
    for i in 1..model.njoints {
        let y = data.world_composite_inertia[i];
        let iv = model.idx_v[i];
        for k in iv..iv + model.nvs[i] {
            let col = Motion::from_slice(&data.jacobian_world[6 * k..6 * k + 6]);
            let f = y.mul_motion(&col).about_point(c);
            f.write_to(&mut data.centroidal_matrix[6 * k..6 * k + 6]);
            h += f * v[k];
        }
    }
    data.centroidal_momentum = h;
    Ok(())
}

/// Computes `h_G` and `ḣ_G` into `data.centroidal_momentum` and `data.centroidal_momentum_rate`, and the drift
/// `Ȧ_G v` (the rate at `v̇ = 0`) into `data.centroidal_drift` (N, N·m: linear part; angular part about the
/// CoM; world axes, without gravity). `q`: nq, `v`, `a`: nv.
///
/// One forward pass: per body its velocity `v_i`, its acceleration `a_i` (with `a`) and its drift
/// acceleration `a⁰_i` (the same recursion at `a = 0`), and the three sums `Σ world_from_i (I_i v_i)`,
/// `Σ world_from_i (I_i a_i + v_i ×* I_i v_i)` and the same with `a⁰_i`, moved to the CoM at the end. Also
/// writes the joint placements, `data.v` and `data.a` (local frames, without gravity); not `data.tau`,
/// `data.f` or `data.a_gf`.
pub fn centroidal_momentum_time_variation(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
) -> Result<(), DynamicsError> {
    check::configuration(model, q)?;
    check::vector("v", v, model.nv)?;
    check::vector("a", a, model.nv)?;
    let mut h = Force::ZERO;
    let mut hdot = Force::ZERO;
    let mut drift = Force::ZERO;
    let mut mc = Vec3::ZERO;
    let mut m = 0.0;
    let mut o = Se3::IDENTITY;
    for i in 1..model.njoints {
        o = joint_placement(model, data, q, i, &o);
        let (iv, nvi) = (model.idx_v[i], model.nvs[i]);
        let jt = &model.joints[i];
        let p = model.parents[i];
        let vj = jt.motion(&v[iv..iv + nvi]);
        // `v_i × S q̇`: the acceleration's velocity product, shared by `a_i` and `a⁰_i`.
        let (vi, ai, a0) = if p == 0 {
            let c = vj.cross_motion(&vj);
            (vj, c + jt.motion(&a[iv..iv + nvi]), c)
        } else {
            let li = &data.parent_from_joint[i];
            let vi = li.act_inv_motion(&data.v[p]) + vj;
            let c = vi.cross_motion(&vj);
            let ai = li.act_inv_motion(&data.a[p]) + (c + jt.motion(&a[iv..iv + nvi]));
            let a0 = li.act_inv_motion(&data.drift_acceleration[p]) + c;
            (vi, ai, a0)
        };
        data.v[i] = vi;
        data.a[i] = ai;
        data.drift_acceleration[i] = a0;
        let inertia = &model.inertias[i];
        let b = inertia.bias_force(&vi);
        h += o.act_force(&inertia.mul_motion(&vi));
        hdot += o.act_force(&(inertia.mul_motion(&ai) + b));
        drift += o.act_force(&(inertia.mul_motion(&a0) + b));
        mc += o.act_point(inertia.lever) * inertia.mass;
        m += inertia.mass;
    }
    let c = if m > 0.0 { mc * (1.0 / m) } else { Vec3::ZERO };
    data.centroidal_momentum = h.about_point(c);
    data.centroidal_momentum_rate = hdot.about_point(c);
    data.centroidal_drift = drift.about_point(c);
    Ok(())
}
