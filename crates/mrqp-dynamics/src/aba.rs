//! Articulated-body algorithm: forward dynamics `v̇ = M(q)⁻¹ (τ - b(q, v) + Σ J_iᵀ f_ext,i)` in O(n).
//!
//! Featherstone's three passes in local frames. Pass 1: velocities `v_i`, bias accelerations
//! `c_i = v_i × S_i q̇_i`, `I^A_i = I_i`, `p^A_i = v_i ×* I_i v_i - f_ext,i`. Pass 2 (leaves to root):
//! `U_i = I^A_i S_i`, `D_i = S_iᵀ U_i`, `u_i = τ_i - S_iᵀ p^A_i`, and the parent receives
//! `λ_from_i* (I^A_i - U_i D_i⁻¹ U_iᵀ) i_from_λ` and `λ_from_i* (p^A_i + I^a_i c_i + U_i D_i⁻¹ u_i)`.
//! Pass 3 (root to leaves): `a'_i = i_from_λ a_λ + c_i` (`a_0 = -g`), `q̈_i = D_i⁻¹ (u_i - U_iᵀ a'_i)`,
//! `a_i = a'_i + S_i q̈_i`.

use mrqp_spatial::{Force, Motion, Se3};

use crate::check;
use crate::data::Data;
use crate::error::DynamicsError;
use crate::kinematics::joint_placement;
use crate::model::Model;

/// In-place inverse of a small SPD matrix (k ≤ 6, row-major in `d[..k*k]`) by Cholesky; returns the smallest
/// pivot, or `None` when a pivot is not positive beyond `tol`.
fn spd_inverse(d: &mut [f64; 36], k: usize, tol: f64) -> Result<(), f64> {
    if k == 1 {
        if d[0].is_nan() || d[0] <= tol {
            return Err(d[0]);
        }
        d[0] = 1.0 / d[0];
        return Ok(());
    }
    if k == 3 {
        // Ball joints: the same pivots as the Cholesky factorisation below (its squared diagonal, LDLᵀ's D:
        // d₀₀, m₂ / d₀₀, det / m₂ with m₂ the leading 2 × 2 minor), then the inverse by cofactors (no square
        // root, one division).
        let m = *d;
        let (a, b, c, e, f, i) = (m[0], m[1], m[2], m[4], m[5], m[8]);
        if a.is_nan() || a <= tol {
            return Err(a);
        }
        let m2 = a * e - b * b;
        let p2 = m2 / a;
        if p2.is_nan() || p2 <= tol {
            return Err(p2);
        }
        let (c00, c01, c02) = (e * i - f * f, c * f - b * i, b * f - c * e);
        let det = a * c00 + b * c01 + c * c02;
        let p3 = det / m2;
        if p3.is_nan() || p3 <= tol {
            return Err(p3);
        }
        let inv = 1.0 / det;
        let (c11, c12, c22) = (a * i - c * c, b * c - a * f, m2);
        d[..9].copy_from_slice(&[
            c00 * inv,
            c01 * inv,
            c02 * inv,
            c01 * inv,
            c11 * inv,
            c12 * inv,
            c02 * inv,
            c12 * inv,
            c22 * inv,
        ]);
        return Ok(());
    }
    // Cholesky L (lower) in l.
    let mut l = [0.0; 36];
    for i in 0..k {
        for j in 0..=i {
            let mut s = d[i * k + j];
            for p in 0..j {
                s -= l[i * k + p] * l[j * k + p];
            }
            if i == j {
                if s.is_nan() || s <= tol {
                    return Err(s);
                }
                l[i * k + i] = s.sqrt();
            } else {
                l[i * k + j] = s / l[j * k + j];
            }
        }
    }
    // Inverse of L.
    let mut li = [0.0; 36];
    for i in 0..k {
        li[i * k + i] = 1.0 / l[i * k + i];
        for j in 0..i {
            let mut s = 0.0;
            for p in j..i {
                s -= l[i * k + p] * li[p * k + j];
            }
            li[i * k + j] = s / l[i * k + i];
        }
    }
    // D⁻¹ = L⁻ᵀ L⁻¹.
    for i in 0..k {
        for j in 0..=i {
            let mut s = 0.0;
            for p in i..k {
                s += li[p * k + i] * li[p * k + j];
            }
            d[i * k + j] = s;
            d[j * k + i] = s;
        }
    }
    Ok(())
}

fn aba_impl(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
    fext: Option<&[Force]>,
) -> Result<(), DynamicsError> {
    // Pass 1.
    let mut o = Se3::IDENTITY;
    for i in 1..model.njoints {
        o = joint_placement(model, data, q, i, &o);
        let (iv, nvi) = (model.idx_v[i], model.nvs[i]);
        let jt = &model.joints[i];
        let p = model.parents[i];
        let vj = jt.motion(&v[iv..iv + nvi]);
        let vi = if p == 0 {
            vj
        } else {
            data.parent_from_joint[i].act_inv_motion(&data.v[p]) + vj
        };
        data.v[i] = vi;
        // data.a holds the bias acceleration c_i until pass 3.
        data.a[i] = vi.cross_motion(&vj);
        let inertia = &model.inertias[i];
        data.articulated_inertia[i] = inertia.to_mat6();
        let mut pa = inertia.bias_force(&vi);
        if let Some(fe) = fext {
            pa -= fe[i];
        }
        data.bias_force[i] = pa;
    }
    // Pass 2.
    for i in (1..model.njoints).rev() {
        let (iv, nvi) = (model.idx_v[i], model.nvs[i]);
        let jt = model.joints[i];
        let ia = data.articulated_inertia[i];
        let scale = (0..6).fold(1.0_f64, |m, k| m.max(ia.m[k][k].abs()));
        // U = I^A S (columns), D = Sᵀ U, u = τ - Sᵀ p^A, written in place into the joint's store (only its
        // first nv_i columns and nv_i² entries are read: no zeroing, no copy of the 6 x 6 blocks).
        let u_cols = &mut data.aba_u[i];
        let d = &mut data.aba_dinv[i];
        let mut st_pa = [0.0; 6];
        jt.project_force(&data.bias_force[i], &mut st_pa);
        match jt.subspace_start() {
            Some(k0) => {
                for k in 0..nvi {
                    for r in 0..6 {
                        u_cols[k][r] = ia.m[r][k0 + k];
                    }
                    for r in 0..nvi {
                        d[r * nvi + k] = ia.m[k0 + r][k0 + k];
                    }
                }
            }
            None => {
                for k in 0..nvi {
                    u_cols[k] = ia.mul_motion(&jt.subspace_column(k)).to_array();
                    let mut col = [0.0; 6];
                    jt.project_force(&Force::from_slice(&u_cols[k]), &mut col);
                    for r in 0..nvi {
                        d[r * nvi + k] = col[r];
                    }
                }
            }
        }
        for k in 0..nvi {
            data.aba_tau[iv + k] = tau[iv + k] - st_pa[k];
        }
        if let Err(pivot) = spd_inverse(d, nvi, f64::EPSILON * scale) {
            return Err(DynamicsError::SingularMassMatrix {
                joint: model.names[i].clone(),
                pivot,
            });
        }
        let (u_cols, d) = (&data.aba_u[i], &data.aba_dinv[i]);
        let p = model.parents[i];
        if p > 0 {
            let mut ia_red = ia;
            // W = U D⁻¹ (6 × nv_i), then I^a = I^A - W Uᵀ (symmetric: the upper triangle, mirrored):
            // 6·k² + 21·k products instead of 21·2k² for the entries one by one.
            let mut w = [[0.0; 6]; 6];
            for (c, wc) in w.iter_mut().enumerate().take(nvi) {
                for (b, ub) in u_cols.iter().enumerate().take(nvi) {
                    let dbc = d[b * nvi + c];
                    for r in 0..6 {
                        wc[r] += ub[r] * dbc;
                    }
                }
            }
            for r in 0..6 {
                for c in r..6 {
                    let mut s = 0.0;
                    for k in 0..nvi {
                        s += w[k][r] * u_cols[k][c];
                    }
                    ia_red.m[r][c] -= s;
                    if c != r {
                        ia_red.m[c][r] -= s;
                    }
                }
            }
            // p^a = p^A + I^a c + U D⁻¹ u = p^A + I^a c + W u
            let mut pa = data.bias_force[i] + ia_red.mul_motion(&data.a[i]);
            for (k, wk) in w.iter().enumerate().take(nvi) {
                pa += Force::from_slice(wk) * data.aba_tau[iv + k];
            }
            let li = data.parent_from_joint[i];
            let moved = ia_red.congruence_force_motion(&li);
            data.articulated_inertia[p] += moved;
            let fp = li.act_force(&pa);
            data.bias_force[p] += fp;
        }
    }
    // Pass 3.
    let g0 = -model.gravity;
    for i in 1..model.njoints {
        let (iv, nvi) = (model.idx_v[i], model.nvs[i]);
        let jt = &model.joints[i];
        let p = model.parents[i];
        let ap = if p == 0 { g0 } else { data.a_gf[p] };
        let li = data.parent_from_joint[i];
        let c = data.a[i];
        let a_prime = li.act_inv_motion(&ap) + c;
        let u_cols = &data.aba_u[i];
        let d = &data.aba_dinv[i];
        let mut rhs = [0.0; 6];
        for k in 0..nvi {
            rhs[k] = data.aba_tau[iv + k] - a_prime.dot(&Force::from_slice(&u_cols[k]));
        }
        for r in 0..nvi {
            let mut s = 0.0;
            for k in 0..nvi {
                s += d[r * nvi + k] * rhs[k];
            }
            data.ddq[iv + r] = s;
        }
        let sqdd = jt.motion(&data.ddq[iv..iv + nvi]);
        data.a_gf[i] = a_prime + sqdd;
        let a_parent = if p == 0 { Motion::ZERO } else { data.a[p] };
        data.a[i] = li.act_inv_motion(&a_parent) + c + sqdd;
    }
    Ok(())
}

/// Forward dynamics: writes `data.ddq = M(q)⁻¹ (τ - b(q, v))` (nv). `q`: nq, `v`, `tau`: nv.
///
/// Returns [`DynamicsError::SingularMassMatrix`] when a joint's articulated inertia is singular (a moving
/// subtree without mass or rotational inertia), instead of dividing by zero.
pub fn aba(model: &Model, data: &mut Data, q: &[f64], v: &[f64], tau: &[f64]) -> Result<(), DynamicsError> {
    check::configuration(model, q)?;
    check::vector("v", v, model.nv)?;
    check::vector("tau", tau, model.nv)?;
    aba_impl(model, data, q, v, tau, None)
}

/// Forward dynamics with external wrenches `fext` (njoints entries in the joints' local frames, `fext[0]`
/// ignored): `data.ddq = M⁻¹ (τ - b + Σ J_iᵀ f_ext,i)`.
pub fn aba_with_external_forces(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
    fext: &[Force],
) -> Result<(), DynamicsError> {
    check::configuration(model, q)?;
    check::vector("v", v, model.nv)?;
    check::vector("tau", tau, model.nv)?;
    if fext.len() != model.njoints {
        return Err(DynamicsError::WrongLength {
            what: "fext",
            expected: model.njoints,
            got: fext.len(),
        });
    }
    aba_impl(model, data, q, v, tau, Some(fext))
}
