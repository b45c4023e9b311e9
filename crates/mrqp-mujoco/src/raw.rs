//! The only unsafe code of the project: reads and writes of MuJoCo's C structures through mujoco-rs's FFI.
//!
//! Every function takes the model and data it touches by reference, so the pointers are valid for the call;
//! array lengths come from the model's sizes (`nq`, `nv`, `nefc`, ...), as MuJoCo allocates them.
#![allow(unsafe_code)]

use mujoco_rs::mujoco_c::{
    mj_contactForce, mj_forward, mj_mulJacTVec, mj_name2id, mj_step, mj_version, mjContact, mjData, mjModel,
};

/// The loaded library's version number (`mj_version`, e.g. 3017000 for 3.17.0).
pub fn library_version() -> i32 {
    // SAFETY: mj_version reads a constant.
    unsafe { mj_version() }
}

/// `mj_step`.
pub fn step(m: &mjModel, d: &mut mjData) {
    // SAFETY: m and d are valid, d was made for m.
    unsafe { mj_step(m, d) }
}

/// `mj_forward`.
pub fn forward(m: &mjModel, d: &mut mjData) {
    // SAFETY: as above.
    unsafe { mj_forward(m, d) }
}

/// The id of the object `name` of type `obj` (`mjtObj` value), if any.
pub fn name_to_id(m: &mjModel, obj: i32, name: &str) -> Option<usize> {
    let c = std::ffi::CString::new(name).ok()?;
    // SAFETY: m valid, c NUL-terminated.
    let id = unsafe { mj_name2id(m, obj, c.as_ptr()) };
    usize::try_from(id).ok()
}

fn slice<'a, T>(p: *const T, n: impl TryInto<usize>) -> &'a [T] {
    let n: usize = n.try_into().unwrap_or(0);
    if p.is_null() || n == 0 {
        return &[];
    }
    // SAFETY: MuJoCo allocates n elements at p for the lifetime of the structure borrowed by the caller.
    unsafe { std::slice::from_raw_parts(p, n) }
}

fn slice_mut<'a, T>(p: *mut T, n: impl TryInto<usize>) -> &'a mut [T] {
    let n: usize = n.try_into().unwrap_or(0);
    if p.is_null() || n == 0 {
        return &mut [];
    }
    // SAFETY: as in `slice`, with the structure borrowed mutably by the caller.
    unsafe { std::slice::from_raw_parts_mut(p, n) }
}

/// `qpos` (nq).
pub fn qpos<'a>(m: &mjModel, d: &'a mjData) -> &'a [f64] {
    slice(d.qpos, m.nq)
}
/// `qvel` (nv).
pub fn qvel<'a>(m: &mjModel, d: &'a mjData) -> &'a [f64] {
    slice(d.qvel, m.nv)
}
/// `ctrl` (nu), mutable.
pub fn ctrl_mut<'a>(m: &mjModel, d: &'a mut mjData) -> &'a mut [f64] {
    slice_mut(d.ctrl, m.nu)
}
/// `qfrc_bias` (nv).
pub fn qfrc_bias<'a>(m: &mjModel, d: &'a mjData) -> &'a [f64] {
    slice(d.qfrc_bias, m.nv)
}
/// `eq_active` (neq), mutable.
pub fn eq_active_mut<'a>(m: &mjModel, d: &'a mut mjData) -> &'a mut [bool] {
    slice_mut(d.eq_active, m.neq)
}
/// `eq_data` of equality `i` (mjNEQDATA numbers), mutable.
pub fn eq_data_mut(m: &mut mjModel, i: usize) -> &mut [f64] {
    let n = mujoco_rs::mujoco_c::mjNEQDATA as usize;
    let all = slice_mut(m.eq_data, m.neq as usize * n);
    &mut all[i * n..(i + 1) * n]
}
/// World position of body `b` (from the last forward pass).
pub fn xpos(m: &mjModel, d: &mjData, b: usize) -> [f64; 3] {
    let a = slice(d.xpos, 3 * m.nbody);
    [a[3 * b], a[3 * b + 1], a[3 * b + 2]]
}
/// World orientation of body `b` as a quaternion `(w, x, y, z)`.
pub fn xquat(m: &mjModel, d: &mjData, b: usize) -> [f64; 4] {
    let a = slice(d.xquat, 4 * m.nbody);
    [a[4 * b], a[4 * b + 1], a[4 * b + 2], a[4 * b + 3]]
}
/// World position of geom `g`.
pub fn geom_xpos(m: &mjModel, d: &mjData, g: usize) -> [f64; 3] {
    let a = slice(d.geom_xpos, 3 * m.ngeom);
    [a[3 * g], a[3 * g + 1], a[3 * g + 2]]
}
/// World rotation of geom `g`, row-major.
pub fn geom_xmat(m: &mjModel, d: &mjData, g: usize) -> [f64; 9] {
    let a = slice(d.geom_xmat, 9 * m.ngeom);
    let mut r = [0.0; 9];
    r.copy_from_slice(&a[9 * g..9 * g + 9]);
    r
}
/// The body of each joint, its first qpos and qvel address.
pub fn joint_addresses(m: &mjModel, j: usize) -> (usize, usize) {
    let q = slice(m.jnt_qposadr, m.njnt);
    let v = slice(m.jnt_dofadr, m.njnt);
    (q[j] as usize, v[j] as usize)
}
/// The detected contacts.
pub fn contacts(d: &mjData) -> &[mjContact] {
    slice(d.contact, d.ncon)
}
/// The normal force (N, ≥ 0 when pushing) of contact `i` (`mj_contactForce`'s first component).
pub fn contact_normal_force(m: &mjModel, d: &mjData, i: usize) -> f64 {
    let mut f = [0.0f64; 6];
    // SAFETY: i < ncon (callers iterate over `contacts`), f holds 6 numbers.
    unsafe { mj_contactForce(m, d, i as i32, &mut f) };
    f[0]
}
/// Per constraint row: is it a row of equality `eq`?
pub fn equality_rows(d: &mjData, eq: usize, out: &mut Vec<bool>) {
    let t = slice(d.efc_type, d.nefc);
    let id = slice(d.efc_id, d.nefc);
    out.clear();
    for (ty, i) in t.iter().zip(id) {
        out.push(*ty == mujoco_rs::mujoco_c::mjtConstraint::mjCNSTR_EQUALITY as i32 && *i as usize == eq);
    }
}
/// The generalized force of the constraint rows selected by `rows` (nefc): `res = Jᵀ (rows ∘ efc_force)`
/// (nv), with `scratch` (resized to nefc).
pub fn rows_generalized_force(
    m: &mjModel,
    d: &mjData,
    rows: &[bool],
    scratch: &mut Vec<f64>,
    res: &mut [f64],
) {
    let f = slice(d.efc_force, d.nefc);
    scratch.clear();
    scratch.extend(f.iter().zip(rows).map(|(x, &on)| if on { *x } else { 0.0 }));
    if scratch.is_empty() {
        res.iter_mut().for_each(|x| *x = 0.0);
        return;
    }
    // SAFETY: res has nv numbers (callers), scratch nefc.
    unsafe { mj_mulJacTVec(m, d, res.as_mut_ptr(), scratch.as_ptr()) };
}
/// The number of times warning `w` (mjtWarning) was raised.
pub fn warning_count(d: &mjData, w: usize) -> i32 {
    d.warning[w].number
}
/// `qacc` (nv).
pub fn qacc<'a>(m: &mjModel, d: &'a mjData) -> &'a [f64] {
    slice(d.qacc, m.nv)
}
/// `qfrc_applied` (nv), mutable.
pub fn qfrc_applied_mut<'a>(m: &mjModel, d: &'a mut mjData) -> &'a mut [f64] {
    slice_mut(d.qfrc_applied, m.nv)
}

/// The model and the data of `data` at once (distinct allocations: the model is boxed, the data is
/// MuJoCo's own).
pub fn split(
    data: &mut mujoco_rs::wrappers::MjData<Box<mujoco_rs::wrappers::MjModel>>,
) -> (&mjModel, &mut mjData) {
    let m: *const mjModel = data.model().ffi();
    // SAFETY: `ffi_mut` is unsafe because MuJoCo's data could be made inconsistent with the model; the
    // accessors of this module keep to the model's sizes.
    let d: &mut mjData = unsafe { data.ffi_mut() };
    // SAFETY: m points to the boxed model owned by `data`, alive and not moved while `data` is borrowed,
    // and not aliased mutably (the data pointer is a different allocation).
    (unsafe { &*m }, d)
}

/// The model of `data`, mutable (for parameters MuJoCo allows to change between steps, e.g. `eq_data`).
pub fn model_mut(data: &mut mujoco_rs::wrappers::MjData<Box<mujoco_rs::wrappers::MjModel>>) -> &mut mjModel {
    // SAFETY: only `eq_data` is written through this reference (a parameter MuJoCo reads each step).
    unsafe { data.model_mut().ffi_mut() }
}

/// `body_mass` (nbody).
pub fn body_mass(m: &mjModel) -> &[f64] {
    slice(m.body_mass, m.nbody)
}

/// `qpos` (nq) and `qvel` (nv), both mutable.
pub fn qpos_qvel_mut<'a>(m: &mjModel, d: &'a mut mjData) -> (&'a mut [f64], &'a mut [f64]) {
    (slice_mut(d.qpos, m.nq), slice_mut(d.qvel, m.nv))
}
