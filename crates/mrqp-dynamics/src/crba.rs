//! Composite rigid-body algorithm: the joint-space mass matrix `M(q)` (nv × nv), world-frame variant.
//!
//! With `J_k` the world-frame motion axis of coordinate `k` and `Y_i^c` the composite inertia of the subtree of
//! joint `i` in the world frame, `M[c, r] = J_rᵀ Y^c_{j(c)} J_c` for `r` on the path of `c` to the root. The
//! backward pass accumulates `Y^c_λ += Y^c_i` and fills, for each joint, its column over its subtree's rows
//! and the mirrored row; entries between unrelated branches are structural zeros, never written.

use mrqp_spatial::{Motion, OriginInertia, Se3};

use crate::check;
use crate::data::Data;
use crate::error::DynamicsError;
use crate::kinematics::joint_placement;
use crate::model::Model;

pub(crate) fn composite_inertias_and_jacobians(model: &Model, data: &mut Data, q: &[f64]) {
    let mut o = Se3::IDENTITY;
    for i in 1..model.njoints {
        o = joint_placement(model, data, q, i, &o);
        data.world_composite_inertia[i] = OriginInertia::from_placed(&o, &model.inertias[i]);
        crate::jacobian::write_world_columns(model, data, i, &o);
    }
    data.world_composite_inertia[0] = OriginInertia::ZERO;
}

/// Computes the mass matrix `M(q)` into [`Data::mass_matrix`] (full, symmetric: both triangles written, the
/// mirrored entries bit for bit equal). `q`: nq.
/// Also writes the joint placements, the joint Jacobians and the composite inertias (world frame).
pub fn crba(model: &Model, data: &mut Data, q: &[f64]) -> Result<(), DynamicsError> {
    check::configuration(model, q)?;
    composite_inertias_and_jacobians(model, data, q);
    let nv = model.nv;
    if data.mass_matrix_dirty {
        // Entries between unrelated branches are structural zeros that this algorithm never writes.
        data.mass_matrix.fill(0.0);
        data.mass_matrix_dirty = false;
    }
    for i in (1..model.njoints).rev() {
        let (iv, nvi) = (model.idx_v[i], model.nvs[i]);
        let end = iv + model.subtree_nv[i];
        let y = data.world_composite_inertia[i];
        // F_k = Y_i J_k for the joint's coordinates, one 6-vector per coordinate (`scratch6[6k..6k + 6]`);
        // the F of the deeper coordinates were written when their joints were visited.
        for k in iv..iv + nvi {
            let col = Motion::from_slice(&data.jacobian_world[6 * k..6 * k + 6]);
            data.scratch6[6 * k..6 * k + 6].copy_from_slice(&y.mul_motion(&col).to_array());
        }
        let (jac, f) = (
            &data.jacobian_world[6 * iv..6 * (iv + nvi)],
            &data.scratch6[6 * iv..6 * end],
        );
        let m = &mut data.mass_matrix[..nv * nv];
        match nvi {
            1 => joint_rows::<1>(m, nv, iv, jac, f),
            3 => joint_rows::<3>(m, nv, iv, jac, f),
            6 => joint_rows::<6>(m, nv, iv, jac, f),
            _ => joint_rows_any(m, nv, iv, nvi, jac, f),
        }
        let p = model.parents[i];
        let yi = data.world_composite_inertia[i];
        data.world_composite_inertia[p] += yi;
    }
    Ok(())
}

/// The rows `iv..iv + N` of `M` over the joint's subtree and their mirror: `M[r, c] = M[c, r] = J_rᵀ F_c` for
/// the joint's coordinates r and the subtree's coordinates c >= r. `jac`: the joint's N world columns
/// (6 N), `f`: the F of the subtree's coordinates from `iv` on (6 per coordinate). `m`: nv x nv, column-major.
///
/// For each c the N products run as one 6 x N product with the columns of J transposed into component rows
/// (`jt[j][r]`), fixed sizes that the compiler keeps in registers and vectorises over r.
#[inline(always)]
fn joint_rows<const N: usize>(m: &mut [f64], nv: usize, iv: usize, jac: &[f64], f: &[f64]) {
    let mut jt = [[0.0; N]; 6];
    for (r, col) in jac.chunks_exact(6).enumerate().take(N) {
        for (j, x) in col.iter().enumerate() {
            jt[j][r] = *x;
        }
    }
    let (fc, _) = f.as_chunks::<6>();
    for (t, fc) in fc.iter().enumerate() {
        let c = iv + t;
        let mut out = [0.0; N];
        for (jj, fj) in jt.iter().zip(fc) {
            for (o, x) in out.iter_mut().zip(jj) {
                *o += x * fj;
            }
        }
        if t < N {
            // The diagonal block: rows r <= c of column c and their mirror (exactly symmetric).
            for (r, x) in out.iter().enumerate().take(t + 1) {
                m[c * nv + iv + r] = *x;
                m[(iv + r) * nv + c] = *x;
            }
        } else {
            m[c * nv + iv..][..N].copy_from_slice(&out);
            for (r, x) in out.iter().enumerate() {
                m[(iv + r) * nv + c] = *x;
            }
        }
    }
}

/// [`joint_rows`] for a joint of any number of coordinates.
fn joint_rows_any(m: &mut [f64], nv: usize, iv: usize, nvi: usize, jac: &[f64], f: &[f64]) {
    for (t, fc) in f.chunks_exact(6).enumerate() {
        let c = iv + t;
        for (r, jr) in jac.chunks_exact(6).enumerate().take(nvi.min(t + 1)) {
            let x: f64 = jr.iter().zip(fc).map(|(a, b)| a * b).sum();
            m[c * nv + iv + r] = x;
            m[(iv + r) * nv + c] = x;
        }
    }
}
