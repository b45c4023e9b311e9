//! Recursive Newton–Euler: inverse dynamics `τ = M(q) v̇ + b(q, v) - Σ J_iᵀ f_ext,i`.
//!
//! Forward pass (local frames): `v_i = i_from_λ v_λ + S_i q̇_i`,
//! `a_i = i_from_λ a_λ + S_i q̈_i + v_i × S_i q̇_i` with `a_0 = -g`, `f_i = I_i a_i + v_i ×* I_i v_i - f_ext,i`.
//! Backward pass: `τ_i = S_iᵀ f_i`, `f_λ += λ_from_i f_i`.

use mrqp_spatial::{Force, Motion, Se3};

use crate::check;
use crate::data::Data;
use crate::error::DynamicsError;
use crate::kinematics::joint_placement;
use crate::model::Model;

pub(crate) fn rnea_impl(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: Option<&[f64]>,
    a: Option<&[f64]>,
    fext: Option<&[Force]>,
    gravity: bool,
) {
    let g0 = if gravity { -model.gravity } else { Motion::ZERO };
    let mut o = Se3::IDENTITY;
    for i in 1..model.njoints {
        o = joint_placement(model, data, q, i, &o);
        let (iv, nvi) = (model.idx_v[i], model.nvs[i]);
        let jt = &model.joints[i];
        let p = model.parents[i];
        let li = data.parent_from_joint[i];
        let (vp, agp, ap) = if p == 0 {
            (Motion::ZERO, g0, Motion::ZERO)
        } else {
            (data.v[p], data.a_gf[p], data.a[p])
        };
        let vj = match v {
            Some(v) => jt.motion(&v[iv..iv + nvi]),
            None => Motion::ZERO,
        };
        let vi = if p == 0 { vj } else { li.act_inv_motion(&vp) + vj };
        let mut ai_rel = vi.cross_motion(&vj);
        if let Some(a) = a {
            ai_rel += jt.motion(&a[iv..iv + nvi]);
        }
        let agf = li.act_inv_motion(&agp) + ai_rel;
        data.v[i] = vi;
        data.a[i] = li.act_inv_motion(&ap) + ai_rel;
        data.a_gf[i] = agf;
        let inertia = &model.inertias[i];
        let mut f = inertia.mul_motion(&agf) + inertia.bias_force(&vi);
        if let Some(fe) = fext {
            f -= fe[i];
        }
        data.f[i] = f;
    }
    for i in (1..model.njoints).rev() {
        let (iv, nvi) = (model.idx_v[i], model.nvs[i]);
        model.joints[i].project_force(&data.f[i], &mut data.tau[iv..iv + nvi]);
        let p = model.parents[i];
        if p > 0 {
            let fp = data.parent_from_joint[i].act_force(&data.f[i]);
            data.f[p] += fp;
        }
    }
}

/// Inverse dynamics: writes `data.tau = M(q) a + b(q, v)` (N·m or N, nv). `q`: nq, `v`, `a`: nv.
/// Also writes `data.v`, `data.a`, `data.a_gf`, `data.f` and the joint placements.
pub fn rnea(model: &Model, data: &mut Data, q: &[f64], v: &[f64], a: &[f64]) -> Result<(), DynamicsError> {
    check::configuration(model, q)?;
    check::vector("v", v, model.nv)?;
    check::vector("a", a, model.nv)?;
    rnea_impl(model, data, q, Some(v), Some(a), None, true);
    Ok(())
}

/// Inverse dynamics with external forces: `data.tau = M a + b - Σ_i J_iᵀ f_ext,i`, where `fext[i]` (njoints
/// entries, `fext[0]` ignored) is the wrench applied to joint `i`'s body, in the joint's local frame.
pub fn rnea_with_external_forces(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    fext: &[Force],
) -> Result<(), DynamicsError> {
    check::configuration(model, q)?;
    check::vector("v", v, model.nv)?;
    check::vector("a", a, model.nv)?;
    if fext.len() != model.njoints {
        return Err(DynamicsError::WrongLength {
            what: "fext",
            expected: model.njoints,
            got: fext.len(),
        });
    }
    if let Some(index) = fext.iter().position(|f| !f.is_finite()) {
        return Err(DynamicsError::NonFinite {
            what: "fext",
            index,
            value: f64::NAN,
        });
    }
    rnea_impl(model, data, q, Some(v), Some(a), Some(fext), true);
    Ok(())
}

/// Non-linear effects `b(q, v) = C(q, v) v + g(q)` into `data.tau` (nv). `q`: nq, `v`: nv.
pub fn nonlinear_effects(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<(), DynamicsError> {
    check::configuration(model, q)?;
    check::vector("v", v, model.nv)?;
    rnea_impl(model, data, q, Some(v), None, None, true);
    Ok(())
}

/// Generalised gravity `g(q)` into `data.tau` (nv). `q`: nq.
pub fn generalized_gravity(model: &Model, data: &mut Data, q: &[f64]) -> Result<(), DynamicsError> {
    check::configuration(model, q)?;
    rnea_impl(model, data, q, None, None, None, true);
    Ok(())
}
