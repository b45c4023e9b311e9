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

/// Computes the mass matrix `M(q)` into [`Data::mass_matrix`] (full, symmetric). `q`: nq.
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
        let y = data.world_composite_inertia[i];
        // F_k = Y_i J_k, stored by component (`scratch6[j·nv + k]` is component j of F_k) so that the
        // products below run along contiguous rows of F.
        for k in iv..iv + nvi {
            let col = Motion::from_slice(&data.jacobian_world[6 * k..6 * k + 6]);
            let f = y.mul_motion(&col).to_array();
            for (j, fj) in f.iter().enumerate() {
                data.scratch6[j * nv + k] = *fj;
            }
        }
        // M[c, r] = M[r, c] = J_rᵀ F_c for the coordinates c of the subtree: column r (rows r..end,
        // contiguous) as six multiply-adds along rows of F, then mirrored into row r (the entries c·nv + r
        // of the columns after r). Slices and iterators throughout: no bounds check in the inner loops.
        let end = iv + model.subtree_nv[i];
        let (f0, rest) = data.scratch6.split_at(nv);
        let (f1, rest) = rest.split_at(nv);
        let (f2, rest) = rest.split_at(nv);
        let (f3, rest) = rest.split_at(nv);
        let (f4, f5) = rest.split_at(nv);
        for r in iv..iv + nvi {
            let j: [f64; 6] = data.jacobian_world[6 * r..6 * r + 6]
                .try_into()
                .unwrap_or([0.0; 6]);
            let (left, right) = data.mass_matrix.split_at_mut((r + 1) * nv);
            let n = end - r;
            let col = &mut left[r * nv + r..][..n];
            // Every slice has length n: the indexing below is proven in bounds and vectorises.
            let (a, b, c) = (&f0[r..][..n], &f1[r..][..n], &f2[r..][..n]);
            let (d, e, f) = (&f3[r..][..n], &f4[r..][..n], &f5[r..][..n]);
            for t in 0..n {
                col[t] = j[0] * a[t] + j[1] * b[t] + j[2] * c[t] + j[3] * d[t] + j[4] * e[t] + j[5] * f[t];
            }
            for (later_col, &x) in right.chunks_exact_mut(nv).zip(&col[1..]) {
                if let Some(m) = later_col.get_mut(r) {
                    *m = x;
                }
            }
        }
        let p = model.parents[i];
        let yi = data.world_composite_inertia[i];
        data.world_composite_inertia[p] += yi;
    }
    Ok(())
}
