//! Composite rigid-body algorithm: the joint-space mass matrix `M(q)` (nv × nv), each tree in the frame of its
//! root joint.
//!
//! With `J_k` the motion axis of coordinate `k` and `Y_i^c` the composite inertia of the subtree of joint `i`,
//! both in one frame, `M[c, r] = J_rᵀ Y^c_{j(c)} J_c` for `r` on the path of `c` to the root. The product does
//! not depend on the frame (`J → X J`, `Y → X⁻ᵀ Y X⁻¹`), and coordinates of different trees never couple, so
//! each tree (a joint whose parent is the universe and its descendants) is computed in the frame of its root
//! joint: there the root's columns are its motion subspace `S` (a free flyer's are the identity, so its rows
//! are the `F_c` themselves), and the placements chain from the root's children on without the root's world
//! placement. The backward pass accumulates `Y^c_λ += Y^c_i` and fills, for each joint, its rows over its
//! subtree's columns (`F_c = Y^c_{j(c)} J_c` kept from the deeper joints) and the mirrored columns; entries
//! between unrelated branches are structural zeros, never written.

use mrqp_spatial::{Motion, OriginInertia, Se3, Vec3};

use crate::check;
use crate::data::Data;
use crate::error::DynamicsError;
use crate::joint::JointType;
use crate::model::Model;

/// The forward pass: each joint's placement in its root joint's frame (`root_from_joint`, the identity for a
/// root), its body's inertia and its columns of `J` in that frame; `parent_from_joint` too. The same steps as
/// the world pass of [`crate::ccrba`], from the identity at each root.
#[inline(never)]
fn root_frame_pass(model: &Model, data: &mut Data, q: &[f64]) {
    let mut o = Se3::IDENTITY;
    for i in 1..model.njoints {
        o = root_placement(model, data, q, i, &o);
        data.root_composite_inertia[i] = model.placed_inertia(i, &o);
        let (jt, axis) = (model.joints[i], model.joint_axes[i]);
        if matches!(jt, JointType::Spherical) && model.parents[i] != 0 {
            // A non-root ball joint's F comes from its placement (`ball_forces`), its columns are not read.
            continue;
        }
        let (iv, nvi) = (model.idx_v[i], model.nvs[i]);
        let (cols, _) = data.root_jacobian[6 * iv..6 * (iv + nvi)].as_chunks_mut::<6>();
        for (k, c) in cols.iter_mut().enumerate() {
            *c = jt.world_subspace_column_on(axis, &o, k).to_array();
        }
    }
}

/// The `F_k = Y J_k` of a non-root ball joint's three columns `J_k = [p × R_k; R_k]` (R, p its placement in
/// its root's frame) for its composite inertia `Y = (m, h, I)`: `F_k = [d × R_k; B R_k]` with `d = m p - h`
/// and `B = I - (h·p) 1 + p hᵀ` (as `h × (p × R_k) = p (h·R_k) - (h·p) R_k`): about 104 flops for the three,
/// against 153 for the columns and three products `Y J_k`. `f`: the joint's three F.
#[inline(always)]
fn ball_forces(y: &OriginInertia, o: &Se3, f: &mut [[f64; 6]]) {
    let (r, p, h) = (&o.rotation.m, o.translation, y.first_moment);
    let d = p * y.mass - h;
    let hp = h.dot(p);
    let mut b = y.rotational.m;
    for i in 0..3 {
        for j in 0..3 {
            b[i][j] += p[i] * h[j];
        }
        b[i][i] -= hp;
    }
    for (k, fk) in f.iter_mut().enumerate().take(3) {
        let rk = Vec3::new(r[0][k], r[1][k], r[2][k]);
        let lin = d.cross(rk);
        let ang = |row: &[f64; 3]| row[0] * rk.x + row[1] * rk.y + row[2] * rk.z;
        *fk = [lin.x, lin.y, lin.z, ang(&b[0]), ang(&b[1]), ang(&b[2])];
    }
}

/// [`crate::kinematics::joint_placement`] in the root's frame: writes `parent_from_joint[i]` and
/// `root_from_joint[i]` and returns the latter (the identity for a root; `parent_from_joint` for a root's
/// child). `prev`: `root_from_joint[i - 1]`.
#[inline(always)]
fn root_placement(model: &Model, data: &mut Data, q: &[f64], i: usize, prev: &Se3) -> Se3 {
    let jt = &model.joints[i];
    let iq = model.idx_q[i];
    let (placement, qi) = (&model.joint_placements[i], &q[iq..iq + model.nqs[i]]);
    let unrotated = model.placement_unrotated[i];
    let p = model.parents[i];
    let (li, o) = if p == 0 {
        (jt.placed_transform(placement, qi), Se3::IDENTITY)
    } else if model.parents[p] == 0 {
        let li = jt.placed_transform(placement, qi);
        (li, li)
    } else if p + 1 == i {
        jt.placed_and_chained(placement, unrotated, prev, qi)
    } else {
        jt.placed_and_chained(placement, unrotated, &data.root_from_joint[p], qi)
    };
    data.parent_from_joint[i] = li;
    data.root_from_joint[i] = o;
    o
}

/// Computes the mass matrix `M(q)` into [`Data::mass_matrix`] (full, symmetric: both triangles written, the
/// mirrored entries bit for bit equal). `q`: nq.
/// Also writes `parent_from_joint`; not the world placements, the joint Jacobians or the world composite
/// inertias (see [`crate::compute_joint_jacobians`] and [`crate::ccrba`]).
pub fn crba(model: &Model, data: &mut Data, q: &[f64]) -> Result<(), DynamicsError> {
    check::configuration(model, q)?;
    root_frame_pass(model, data, q);
    let nv = model.nv;
    if data.mass_matrix_dirty {
        // Entries between unrelated branches are structural zeros that this algorithm never writes.
        data.mass_matrix.fill(0.0);
        data.mass_matrix_dirty = false;
    }
    // The joint Jacobian's columns and the columns' F as 6-vectors (`F_k = fcols[k]`), taken apart once: the
    // loops below index whole columns, with no slice arithmetic per joint.
    let Data {
        root_jacobian,
        scratch6,
        mass_matrix,
        root_composite_inertia: ycrb,
        root_from_joint,
        ..
    } = data;
    let (jcols, _) = root_jacobian.as_chunks::<6>();
    let (fcols, _) = scratch6.as_chunks_mut::<6>();
    let m = &mut mass_matrix[..nv * nv];
    for i in (1..model.njoints).rev() {
        let (iv, nvi) = (model.idx_v[i], model.nvs[i]);
        let end = iv + model.subtree_nv[i];
        let y = ycrb[i];
        // F_k = Y_i J_k for the joint's coordinates (written first in each arm); the F of the deeper
        // coordinates were written when their joints were visited.
        let p = model.parents[i];
        let jac = &jcols[iv..iv + nvi];
        let products = |fcols: &mut [[f64; 6]]| {
            for (fk, jk) in fcols[iv..iv + nvi].iter_mut().zip(jac) {
                *fk = y.mul_motion(&Motion::from_slice(jk)).to_array();
            }
        };
        let ball = matches!(model.joints[i], JointType::Spherical);
        let free = matches!(model.joints[i], JointType::FreeFlyer);
        match nvi {
            1 => {
                fcols[iv] = y.mul_motion(&Motion::from_slice(&jac[0])).to_array();
                joint_row(m, nv, iv, &jac[0], &fcols[iv..end])
            }
            // A root's columns are `S`: a ball joint's `[0; 1]`, a free flyer's the identity.
            3 if ball && p == 0 => {
                products(fcols);
                rows_with::<3>(m, nv, iv, &fcols[iv..end], |fc| [fc[3], fc[4], fc[5]])
            }
            3 if ball => {
                ball_forces(&y, &root_from_joint[i], &mut fcols[iv..iv + 3]);
                spherical_rows(m, nv, iv, &root_from_joint[i], &fcols[iv..end])
            }
            6 if free && p == 0 => {
                products(fcols);
                rows_with::<6>(m, nv, iv, &fcols[iv..end], |fc| *fc)
            }
            6 if free => {
                products(fcols);
                free_flyer_rows(m, nv, iv, &root_from_joint[i], &fcols[iv..end])
            }
            n => {
                products(fcols);
                let f = &fcols[iv..end];
                match n {
                    3 => joint_rows::<3>(m, nv, iv, jac, f),
                    6 => joint_rows::<6>(m, nv, iv, jac, f),
                    _ => joint_rows_any(m, nv, iv, jac, f),
                }
            }
        }
        if p != 0 {
            // A root's composite inertia stays in its own frame; the universe's is never read.
            ycrb[p] += y;
        }
    }
    Ok(())
}

/// The rows `iv..iv + N` of `M` over the joint's subtree and their mirror: `M[r, c] = M[c, r] = J_rᵀ F_c` for
/// the joint's coordinates r and the subtree's coordinates c >= r. `jac`: the joint's N world columns, `f`: the
/// F of the subtree's coordinates from `iv` on. `m`: nv x nv, column-major.
///
/// For each c the N products run as one 6 x N product with the columns of J transposed into component rows
/// (`jt[j][r]`), fixed sizes that the compiler keeps in registers and vectorises over r.
#[inline(always)]
fn joint_rows<const N: usize>(m: &mut [f64], nv: usize, iv: usize, jac: &[[f64; 6]], f: &[[f64; 6]]) {
    let mut jt = [[0.0; N]; 6];
    for (r, col) in jac.iter().enumerate().take(N) {
        for j in 0..6 {
            jt[j][r] = col[j];
        }
    }
    rows_with::<N>(m, nv, iv, f, |fc| {
        let mut out = [0.0; N];
        for j in 0..6 {
            for r in 0..N {
                out[r] += jt[j][r] * fc[j];
            }
        }
        out
    });
}

/// A non-root free flyer's six rows: its columns are `[R_k; 0]` and `[p × R_k; R_k]` (R, p its placement in
/// its root's frame), so `J_kᵀ F = R_kᵀ f` and `R_kᵀ (n + f × p)` for `F = (f, n)`: 24 products per column
/// instead of 36.
#[inline(always)]
fn free_flyer_rows(m: &mut [f64], nv: usize, iv: usize, o: &Se3, f: &[[f64; 6]]) {
    let (r, p) = (&o.rotation, o.translation);
    let prod = |fc: &[f64; 6]| {
        let lin = Vec3::new(fc[0], fc[1], fc[2]);
        let g = Vec3::new(fc[3], fc[4], fc[5]) + lin.cross(p);
        let (a, b) = (r.transpose_mul_vec(lin), r.transpose_mul_vec(g));
        [a.x, a.y, a.z, b.x, b.y, b.z]
    };
    let (diag, rest) = f.split_at(6.min(f.len()));
    rows_with::<6>(m, nv, iv, diag, prod);
    let rm = &r.m;
    later_columns_in_pairs::<6>(m, nv, iv, rest, prod, |a, b| {
        let g = |x: &[f64; 6]| {
            [
                x[3] + (x[1] * p.z - x[2] * p.y),
                x[4] + (x[2] * p.x - x[0] * p.z),
                x[5] + (x[0] * p.y - x[1] * p.x),
            ]
        };
        let (ga, gb) = (g(a), g(b));
        let mut out = [[0.0; 2]; 6];
        for j in 0..3 {
            out[j] = [
                rm[0][j] * a[0] + rm[1][j] * a[1] + rm[2][j] * a[2],
                rm[0][j] * b[0] + rm[1][j] * b[1] + rm[2][j] * b[2],
            ];
            out[3 + j] = [
                rm[0][j] * ga[0] + rm[1][j] * ga[1] + rm[2][j] * ga[2],
                rm[0][j] * gb[0] + rm[1][j] * gb[1] + rm[2][j] * gb[2],
            ];
        }
        out
    });
}

/// The columns after a joint's own (`rest`: their F, from column `iv + N` on), two at a time: `prod2(F_c,
/// F_c+1)` gives the N rows of both as pairs `[column c, column c + 1]` (the same operations in the same
/// order as `prod`, so the same bits), which the compiler keeps in one SSE2 register each; the mirror's
/// entries c, c + 1 of the columns iv..iv + N are contiguous pairs, stored whole. An odd last column goes
/// through `prod`. `m`: nv x nv, column-major.
#[inline(always)]
fn later_columns_in_pairs<const N: usize>(
    m: &mut [f64],
    nv: usize,
    iv: usize,
    rest: &[[f64; 6]],
    prod: impl Fn(&[f64; 6]) -> [f64; N],
    prod2: impl Fn(&[f64; 6], &[f64; 6]) -> [[f64; 2]; N],
) {
    let len = rest.len();
    if len == 0 {
        return;
    }
    let (left, right) = m.split_at_mut((iv + N) * nv);
    let (lo, hi) = (iv + N, iv + N + len);
    // The mirror: entries lo..hi of the columns iv..iv + N.
    let mut runs = left[iv * nv..].chunks_exact_mut(nv);
    let mut mirror: [&mut [f64]; N] = std::array::from_fn(|_| match runs.next() {
        Some(col) => &mut col[lo..hi],
        None => &mut [],
    });
    let (pairs, odd) = rest.as_chunks::<2>();
    let (cols, cols_odd) = right[..len * nv].split_at_mut(2 * pairs.len() * nv);
    for (t, (fp, two)) in pairs.iter().zip(cols.chunks_exact_mut(2 * nv)).enumerate() {
        let out = prod2(&fp[0], &fp[1]);
        for (run, x) in mirror.iter_mut().zip(&out) {
            run[2 * t..2 * t + 2].copy_from_slice(x);
        }
        let (ca, cb) = two.split_at_mut(nv);
        for (r, x) in out.iter().enumerate() {
            ca[iv + r] = x[0];
            cb[iv + r] = x[1];
        }
    }
    if let [fc] = odd {
        let out = prod(fc);
        cols_odd[iv..iv + N].copy_from_slice(&out);
        for (run, x) in mirror.iter_mut().zip(out) {
            run[len - 1] = x;
        }
    }
}

/// A non-root ball joint's three rows: its columns are `[p × R_k; R_k]` (R, p its placement in its root's
/// frame), so `J_kᵀ F = R_k · (n + f × p)` for `F = (f, n)`: 15 products per column instead of 18, and no
/// transposed copy of the columns.
#[inline(always)]
fn spherical_rows(m: &mut [f64], nv: usize, iv: usize, o: &Se3, f: &[[f64; 6]]) {
    let (r, p) = (&o.rotation, o.translation);
    let prod = |fc: &[f64; 6]| {
        let g = Vec3::new(fc[3], fc[4], fc[5]) + Vec3::new(fc[0], fc[1], fc[2]).cross(p);
        r.transpose_mul_vec(g).to_array()
    };
    let (diag, rest) = f.split_at(3.min(f.len()));
    rows_with::<3>(m, nv, iv, diag, prod);
    if rest.is_empty() {
        return;
    }
    // The columns after the joint's own, two at a time: the same operations as `prod`, in the same order (the
    // same bits), on pairs `[column c, column c + 1]` that the compiler keeps in one SSE2 register each; the
    // mirror's entries c, c + 1 of columns iv..iv + 3 are contiguous pairs.
    let len = rest.len();
    let (left, right) = m.split_at_mut((iv + 3) * nv);
    let (c0, tail) = left[iv * nv..].split_at_mut(nv);
    let (c1, c2) = tail.split_at_mut(nv);
    let (lo, hi) = (iv + 3, iv + 3 + len);
    let (d0, d1, d2) = (&mut c0[lo..hi], &mut c1[lo..hi], &mut c2[lo..hi]);
    let rm = &r.m;
    let (pairs, odd) = rest.as_chunks::<2>();
    let (cols, cols_odd) = right[..len * nv].split_at_mut(2 * pairs.len() * nv);
    let mirror = d0
        .chunks_exact_mut(2)
        .zip(d1.chunks_exact_mut(2))
        .zip(d2.chunks_exact_mut(2));
    for ((fp, two), ((e0, e1), e2)) in pairs.iter().zip(cols.chunks_exact_mut(2 * nv)).zip(mirror) {
        let (a, b) = (&fp[0], &fp[1]);
        let gx = [a[3] + (a[1] * p.z - a[2] * p.y), b[3] + (b[1] * p.z - b[2] * p.y)];
        let gy = [a[4] + (a[2] * p.x - a[0] * p.z), b[4] + (b[2] * p.x - b[0] * p.z)];
        let gz = [a[5] + (a[0] * p.y - a[1] * p.x), b[5] + (b[0] * p.y - b[1] * p.x)];
        let mut out = [[0.0; 2]; 3];
        for (j, oj) in out.iter_mut().enumerate() {
            for l in 0..2 {
                oj[l] = rm[0][j] * gx[l] + rm[1][j] * gy[l] + rm[2][j] * gz[l];
            }
        }
        e0.copy_from_slice(&out[0]);
        e1.copy_from_slice(&out[1]);
        e2.copy_from_slice(&out[2]);
        let (ca, cb) = two.split_at_mut(nv);
        ca[iv..iv + 3].copy_from_slice(&[out[0][0], out[1][0], out[2][0]]);
        cb[iv..iv + 3].copy_from_slice(&[out[0][1], out[1][1], out[2][1]]);
    }
    if let [fc] = odd {
        let out = prod(fc);
        cols_odd[iv..iv + 3].copy_from_slice(&out);
        let t = len - 1;
        (d0[t], d1[t], d2[t]) = (out[0], out[1], out[2]);
    }
}

/// The rows `iv..iv + N` of `M` over the subtree from the products `prod(F_c) = (J_rᵀ F_c)_r`, and their
/// mirror.
#[inline(always)]
fn rows_with<const N: usize>(
    m: &mut [f64],
    nv: usize,
    iv: usize,
    f: &[[f64; 6]],
    prod: impl Fn(&[f64; 6]) -> [f64; N],
) {
    let (diag, rest) = f.split_at(N.min(f.len()));
    // The diagonal block: rows r <= c of column c and their mirror (exactly symmetric). Three or six rows
    // (measured: 1.6k instructions fewer on the 22-ball-joint human this way for three rows): assembled in a
    // local N x N block and written one column of N contiguous entries at a time.
    if (N == 6 || N == 3) && diag.len() == N {
        let mut block = [[0.0; N]; N];
        for (t, fc) in diag.iter().enumerate() {
            let out = prod(fc);
            for (r, x) in out.iter().enumerate().take(t + 1) {
                block[t][r] = *x;
                block[r][t] = *x;
            }
        }
        for (t, col) in block.iter().enumerate() {
            m[(iv + t) * nv + iv..][..N].copy_from_slice(col);
        }
    } else {
        for (t, fc) in diag.iter().enumerate() {
            let out = prod(fc);
            let c = iv + t;
            for (r, x) in out.iter().enumerate().take(t + 1) {
                m[c * nv + iv + r] = *x;
                m[(iv + r) * nv + c] = *x;
            }
        }
    }
    if N == 3 {
        // The columns after the joint's own: 3 contiguous entries of column c, and their mirror, entry c of
        // columns iv, iv + 1, iv + 2 (three contiguous runs below the diagonal block, walked by iterators: no
        // bounds check per entry).
        let len = rest.len();
        let (left, right) = m.split_at_mut((iv + N) * nv);
        let (c0, tail) = left[iv * nv..].split_at_mut(nv);
        let (c1, c2) = tail.split_at_mut(nv);
        let (lo, hi) = (iv + N, iv + N + len);
        let mirror = c0[lo..hi].iter_mut().zip(&mut c1[lo..hi]).zip(&mut c2[lo..hi]);
        for ((col, fc), ((d0, d1), d2)) in right.chunks_exact_mut(nv).zip(rest).zip(mirror) {
            let out = prod(fc);
            col[iv..iv + N].copy_from_slice(&out);
            (*d0, *d1, *d2) = (out[0], out[1], out[2]);
        }
        return;
    }
    if N < 6 {
        // The columns after the joint's own: N contiguous entries of column c, and row r's entry c.
        for (t, fc) in rest.iter().enumerate() {
            let out = prod(fc);
            let c = iv + N + t;
            m[c * nv + iv..][..N].copy_from_slice(&out);
            for (r, x) in out.iter().enumerate() {
                m[(iv + r) * nv + c] = *x;
            }
        }
        return;
    }
    // Six rows (measured: fewer instructions this way from six rows on, more for three): the N contiguous
    // entries of each later column c first, then the mirror row by row, row iv + r of those columns being the
    // contiguous run of column iv + r below the diagonal block.
    let len = rest.len();
    let (left, right) = m.split_at_mut((iv + N) * nv);
    for (col, fc) in right.chunks_exact_mut(nv).zip(rest) {
        col[iv..iv + N].copy_from_slice(&prod(fc));
    }
    for r in 0..N {
        let dst = &mut left[(iv + r) * nv + iv + N..][..len];
        for (d, col) in dst.iter_mut().zip(right.chunks_exact(nv)) {
            *d = col[iv + r];
        }
    }
}

/// [`joint_rows`] for a one-coordinate joint: `M[c, iv] = M[iv, c] = J_ivᵀ F_c` for the subtree's
/// coordinates c (column `iv` contiguous, row `iv` every nv-th entry).
#[inline(always)]
fn joint_row(m: &mut [f64], nv: usize, iv: usize, j: &[f64; 6], f: &[[f64; 6]]) {
    let base = iv * nv + iv;
    for (t, fc) in f.iter().enumerate() {
        let x = j[0] * fc[0] + j[1] * fc[1] + j[2] * fc[2] + j[3] * fc[3] + j[4] * fc[4] + j[5] * fc[5];
        m[base + t] = x;
        m[base + t * nv] = x;
    }
}

/// [`joint_rows`] for a joint of any number of coordinates.
fn joint_rows_any(m: &mut [f64], nv: usize, iv: usize, jac: &[[f64; 6]], f: &[[f64; 6]]) {
    for (t, fc) in f.iter().enumerate() {
        let c = iv + t;
        for (r, jr) in jac.iter().enumerate().take(t + 1) {
            let x: f64 = jr.iter().zip(fc).map(|(a, b)| a * b).sum();
            m[c * nv + iv + r] = x;
            m[(iv + r) * nv + c] = x;
        }
    }
}
