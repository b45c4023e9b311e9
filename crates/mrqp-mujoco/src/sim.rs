//! [`MujocoSim`]: the [`Simulator`] backed by MuJoCo.

use std::sync::Arc;
use std::time::Instant;

use mrqp_dynamics::spatial::{Mat3, Quat, Se3, Vec3};
use mrqp_dynamics::{JointType, Model, integrate, normalize};
use mrqp_sim::{
    Drive, EntityCommand, EntityState, Feedforward, Measurements, ReferenceSource, SimError, Simulator,
    SoleReading, WeldReading, World,
};
use mujoco_rs::wrappers::{MjData, MjModel};

use crate::mjcf::{self, Generated};
use crate::raw;

/// The MuJoCo version this crate is built for (mujoco-rs 7.0.0), as `mj_version` reports it
/// (`major·10⁶ + minor·10³ + patch`).
pub const MUJOCO_VERSION: i32 = 3_017_000;

const OBJ_BODY: i32 = 1;
const OBJ_GEOM: i32 = 5;
const OBJ_EQUALITY: i32 = 17;
const OBJ_ACTUATOR: i32 = 19;
const OBJ_JOINT: i32 = 3;
/// mjWARN_BADQPOS, mjWARN_BADQVEL, mjWARN_BADQACC, mjWARN_BADCTRL: MuJoCo resets the state (or zeroes the
/// control) and goes on; here they end the run.
const DIVERGENCE_WARNINGS: [usize; 4] = [3, 4, 5, 6];

struct Ent {
    name: String,
    model: Arc<Model>,
    drive: Drive,
    /// Per Pinocchio joint (index = joint id, 0 unused): MuJoCo qpos and qvel addresses.
    addr: Vec<(usize, usize)>,
    /// Actuator id and the velocity index it drives.
    actuators: Vec<(usize, usize)>,
    q_ref: Vec<f64>,
    v_ref: Vec<f64>,
    q_hold: Vec<f64>,
    acc: Vec<f64>,
    tau: Vec<f64>,
    cmd_q: Vec<f64>,
    cmd_v: Vec<f64>,
    has_cmd_ref: bool,
    dq: Vec<f64>,
    q_tmp: Vec<f64>,
    v_tmp: Vec<f64>,
}

struct WeldRt {
    name: String,
    eq: usize,
    body1: usize,
    body2: usize,
    /// qvel address of body 2's free joint (the wrench on it is measured there), if it has one.
    body2_free_dof: Option<usize>,
    active: bool,
    sum: [f64; 6],
    rows: Vec<bool>,
}

struct SoleRt {
    name: String,
    geom: usize,
    half: (f64, f64),
    sum_f: f64,
    min_margin: f64,
    sum_fp: [f64; 3],
}

/// MuJoCo closed-loop simulation of a [`World`] (see the crate docs).
pub struct MujocoSim {
    data: MjData<Box<MjModel>>,
    generated: Generated,
    names: Vec<String>,
    ents: Vec<Ent>,
    states: Vec<EntityState>,
    welds: Vec<WeldRt>,
    soles: Vec<SoleRt>,
    /// Entity of each geom (`None`: floor or other).
    geom_entity: Vec<Option<usize>>,
    /// Sole index of each geom.
    geom_sole: Vec<Option<usize>>,
    floor: usize,
    timestep: f64,
    time: f64,
    meas: Measurements,
    /// Per geom: touched the floor in the physics step being accumulated (geoms other than soles).
    stray: Vec<bool>,
    scratch_efc: Vec<f64>,
    scratch_nv: Vec<f64>,
    scratch_bias: Vec<f64>,
    scratch_sole: Vec<f64>,
}

fn engine(msg: String) -> SimError {
    SimError::Engine(msg)
}

/// The rotation of a free flyer's configuration `q[iq..iq + 7]` (`[x, y, z, qx, qy, qz, qw]`).
fn base_rotation(q: &[f64], iq: usize) -> Mat3 {
    Quat::new(q[iq + 3], q[iq + 4], q[iq + 5], q[iq + 6]).to_rotation()
}

/// `world_from_body` of MuJoCo body `b` (from the last kinematics pass).
fn body_pose(m: &mujoco_rs::mujoco_c::mjModel, d: &mujoco_rs::mujoco_c::mjData, b: usize) -> Se3 {
    let (p, q) = (raw::xpos(m, d, b), raw::xquat(m, d, b));
    Se3::new(
        Quat::new(q[1], q[2], q[3], q[0]).to_rotation(),
        Vec3::new(p[0], p[1], p[2]),
    )
}

/// Writes a Pinocchio state of `ent` into MuJoCo's qpos/qvel.
fn write_state(e: &Ent, q: &[f64], v: &[f64], qpos: &mut [f64], qvel: &mut [f64]) {
    let m = &*e.model;
    for j in 1..m.njoints {
        let (a, b) = e.addr[j];
        let (iq, iv) = (m.idx_q[j], m.idx_v[j]);
        match m.joints[j] {
            JointType::FreeFlyer => {
                qpos[a..a + 3].copy_from_slice(&q[iq..iq + 3]);
                qpos[a + 3] = q[iq + 6];
                qpos[a + 4..a + 7].copy_from_slice(&q[iq + 3..iq + 6]);
                let lin = base_rotation(q, iq) * Vec3::new(v[iv], v[iv + 1], v[iv + 2]);
                qvel[b..b + 3].copy_from_slice(&[lin.x, lin.y, lin.z]);
                qvel[b + 3..b + 6].copy_from_slice(&v[iv + 3..iv + 6]);
            }
            JointType::Spherical => {
                qpos[a] = q[iq + 3];
                qpos[a + 1..a + 4].copy_from_slice(&q[iq..iq + 3]);
                qvel[b..b + 3].copy_from_slice(&v[iv..iv + 3]);
            }
            JointType::Revolute(_) | JointType::Prismatic(_) => {
                qpos[a] = q[iq];
                qvel[b] = v[iv];
            }
            JointType::RevoluteUnbounded(_) => {
                qpos[a] = q[iq + 1].atan2(q[iq]);
                qvel[b] = v[iv];
            }
        }
    }
}

/// Reads MuJoCo's qpos/qvel into a Pinocchio state of `ent`.
fn read_state(e: &Ent, qpos: &[f64], qvel: &[f64], q: &mut [f64], v: &mut [f64]) {
    let m = &*e.model;
    for j in 1..m.njoints {
        let (a, b) = e.addr[j];
        let (iq, iv) = (m.idx_q[j], m.idx_v[j]);
        match m.joints[j] {
            JointType::FreeFlyer => {
                q[iq..iq + 3].copy_from_slice(&qpos[a..a + 3]);
                q[iq + 3..iq + 6].copy_from_slice(&qpos[a + 4..a + 7]);
                q[iq + 6] = qpos[a + 3];
                let lin =
                    base_rotation(q, iq).transpose_mul_vec(Vec3::new(qvel[b], qvel[b + 1], qvel[b + 2]));
                v[iv..iv + 3].copy_from_slice(&[lin.x, lin.y, lin.z]);
                v[iv + 3..iv + 6].copy_from_slice(&qvel[b + 3..b + 6]);
            }
            JointType::Spherical => {
                q[iq..iq + 3].copy_from_slice(&qpos[a + 1..a + 4]);
                q[iq + 3] = qpos[a];
                v[iv..iv + 3].copy_from_slice(&qvel[b..b + 3]);
            }
            JointType::Revolute(_) | JointType::Prismatic(_) => {
                q[iq] = qpos[a];
                v[iv] = qvel[b];
            }
            JointType::RevoluteUnbounded(_) => {
                q[iq] = qpos[a].cos();
                q[iq + 1] = qpos[a].sin();
                v[iv] = qvel[b];
            }
        }
    }
}

fn rot_from_rows(r: &[f64; 9]) -> Mat3 {
    Mat3::from_rows([[r[0], r[1], r[2]], [r[3], r[4], r[5]], [r[6], r[7], r[8]]])
}

fn check_finite(what: &'static str, entity: &str, x: &[f64]) -> Result<(), SimError> {
    if let Some((i, v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(SimError::Dynamics {
            entity: entity.to_string(),
            source: mrqp_dynamics::DynamicsError::NonFinite {
                what,
                index: i,
                value: *v,
            },
        });
    }
    Ok(())
}

impl MujocoSim {
    /// Generates the MJCF of `world`, compiles it with MuJoCo and places every entity at its initial state.
    ///
    /// Errors: [`SimError::Engine`] when the loaded MuJoCo library is not 3.17.0 or MuJoCo rejects the
    /// generated model (MuJoCo's message is kept); [`SimError::BadWorld`] for descriptions MuJoCo cannot
    /// represent (a massless moving link, a PD motor on a ball joint, a weld on an unknown frame).
    pub fn new(world: &World) -> Result<Self, SimError> {
        let version = raw::library_version();
        if version != MUJOCO_VERSION {
            return Err(engine(format!(
                "the loaded MuJoCo library is version {}.{}.{}, mrqp-mujoco needs exactly 3.17.0 (run `cargo \
                 xtask models`, which installs it in target/mujoco-3.17.0/lib)",
                version / 1_000_000,
                (version / 1000) % 1000,
                version % 1000
            )));
        }
        let generated = mjcf::generate(world)?;
        let model = MjModel::from_xml_string(&generated.xml)
            .map_err(|e| engine(format!("MuJoCo rejected the generated model: {e:?}")))?;
        let mut data = MjData::new(Box::new(model));
        let nv = data.model().ffi().nv as usize;
        let mut ents = Vec::new();
        let mut states = Vec::new();
        let mut names = Vec::new();
        for (we, lay) in world.entities.iter().zip(&generated.entities) {
            let m = &*we.model;
            if we.initial.q.len() != m.nq || we.initial.v.len() != m.nv {
                return Err(SimError::BadWorld(format!(
                    "entity '{}': initial state of sizes ({}, {}) for a model of ({}, {})",
                    we.name,
                    we.initial.q.len(),
                    we.initial.v.len(),
                    m.nq,
                    m.nv
                )));
            }
            let mm = data.model().ffi();
            let mut addr = vec![(0, 0); m.njoints];
            for j in 1..m.njoints {
                let jn = lay.joint_name[j].as_deref().unwrap_or("");
                let id = raw::name_to_id(mm, OBJ_JOINT, jn)
                    .ok_or_else(|| engine(format!("joint '{jn}' missing from the compiled model")))?;
                addr[j] = raw::joint_addresses(mm, id);
            }
            let mut actuators = Vec::new();
            for (an, iv) in &lay.actuators {
                let id = raw::name_to_id(mm, OBJ_ACTUATOR, an)
                    .ok_or_else(|| engine(format!("actuator '{an}' missing from the compiled model")))?;
                actuators.push((id, *iv));
            }
            ents.push(Ent {
                name: we.name.clone(),
                model: we.model.clone(),
                drive: we.drive.clone(),
                addr,
                actuators,
                q_ref: we.initial.q.clone(),
                v_ref: we.initial.v.clone(),
                q_hold: we.initial.q.clone(),
                acc: vec![0.0; m.nv],
                tau: vec![0.0; m.nv],
                cmd_q: we.initial.q.clone(),
                cmd_v: we.initial.v.clone(),
                has_cmd_ref: false,
                dq: vec![0.0; m.nv],
                q_tmp: vec![0.0; m.nq],
                v_tmp: vec![0.0; m.nv],
            });
            states.push(we.initial.clone());
            names.push(we.name.clone());
        }
        // Initial state.
        {
            let (m, d) = raw::split(&mut data);
            let (qpos, qvel) = raw::qpos_qvel_mut(m, d);
            for (e, s) in ents.iter().zip(&states) {
                write_state(e, &s.q, &s.v, qpos, qvel);
            }
            raw::forward(m, d);
        }
        let m = data.model().ffi();
        let ngeom = m.ngeom as usize;
        let floor = raw::name_to_id(m, OBJ_GEOM, "floor").ok_or_else(|| engine("no floor geom".into()))?;
        let mut geom_entity = vec![None; ngeom];
        let mut geom_sole = vec![None; ngeom];
        let mut soles = Vec::new();
        for (ei, (we, lay)) in world.entities.iter().zip(&generated.entities).enumerate() {
            for (si, gname) in lay.sole_geoms.iter().enumerate() {
                let g = raw::name_to_id(m, OBJ_GEOM, gname)
                    .ok_or_else(|| engine(format!("geom '{gname}' missing")))?;
                geom_entity[g] = Some(ei);
                geom_sole[g] = Some(soles.len());
                let s = &we.soles[si];
                soles.push(SoleRt {
                    name: s.name.clone(),
                    geom: g,
                    half: (s.half_x, s.half_y),
                    sum_f: 0.0,
                    min_margin: f64::INFINITY,
                    sum_fp: [0.0; 3],
                });
            }
            for gname in &lay.shape_geoms {
                let g = raw::name_to_id(m, OBJ_GEOM, gname)
                    .ok_or_else(|| engine(format!("geom '{gname}' missing")))?;
                geom_entity[g] = Some(ei);
            }
        }
        let mut welds = Vec::new();
        for (w, (a, b)) in world.welds.iter().zip(&generated.welds) {
            let id = |kind: i32, name: &str| {
                raw::name_to_id(m, kind, name)
                    .ok_or_else(|| engine(format!("'{name}' missing from the compiled model")))
            };
            // The wrench on body 2 is measured on its free joint (the object's).
            let b_model = &world.entities[b.entity].model;
            let body2_free_dof = matches!(b_model.joints[b.joint], JointType::FreeFlyer)
                .then(|| ents[b.entity].addr[b.joint].1);
            welds.push(WeldRt {
                name: w.name.clone(),
                eq: id(OBJ_EQUALITY, &w.name)?,
                body1: id(OBJ_BODY, &a.body)?,
                body2: id(OBJ_BODY, &b.body)?,
                body2_free_dof,
                active: false,
                sum: [0.0; 6],
                rows: Vec::new(),
            });
        }
        let n_ent = ents.len();
        let mut sim = MujocoSim {
            data,
            generated,
            names,
            ents,
            states,
            welds,
            soles,
            geom_entity,
            geom_sole,
            floor,
            timestep: world.timestep_s,
            time: 0.0,
            meas: Measurements::default(),
            stray: vec![false; ngeom],
            scratch_efc: Vec::new(),
            scratch_nv: vec![0.0; nv],
            scratch_bias: vec![0.0; nv],
            scratch_sole: Vec::new(),
        };
        sim.scratch_sole = vec![0.0; sim.soles.len()];
        for (i, w) in world.welds.iter().enumerate() {
            sim.set_weld(i, w.active);
        }
        sim.meas = Measurements {
            physics_step_us: 0.0,
            substeps: 0,
            welds: sim
                .welds
                .iter()
                .map(|w| WeldReading {
                    name: w.name.clone(),
                    active: w.active,
                    wrench_on_b_world: [0.0; 6],
                })
                .collect(),
            soles: sim
                .soles
                .iter()
                .map(|s| SoleReading {
                    name: s.name.clone(),
                    normal_force_n: 0.0,
                    cop_margin_m: f64::NAN,
                    position_world: [0.0; 3],
                })
                .collect(),
            other_floor_contacts: vec![0; n_ent],
        };
        Ok(sim)
    }

    /// The generated MJCF (for inspection and for loading it elsewhere, e.g. MuJoCo's viewer).
    pub fn mjcf(&self) -> &str {
        &self.generated.xml
    }

    /// MuJoCo's model sizes `(nq, nv, nu, nbody)`.
    pub fn sizes(&self) -> (usize, usize, usize, usize) {
        let m = self.data.model().ffi();
        (m.nq as usize, m.nv as usize, m.nu as usize, m.nbody as usize)
    }

    /// Total mass of MuJoCo's model (kg).
    pub fn total_mass(&self) -> f64 {
        let m = self.data.model().ffi();
        raw::body_mass(m).iter().sum()
    }

    /// MuJoCo's forward dynamics at the given states with generalized forces `tau[e]` (nv each, applied as
    /// `qfrc_applied`, actuators off), in Pinocchio's conventions: the accelerations `q̈` (nv each), with the
    /// free flyer's linear part the local frame's spatial acceleration, `Rᵀ a_world − ω × v_local`. An oracle
    /// check of the generated model: without armature, damping, contacts or active welds it equals ABA.
    /// MuJoCo's state is left at `states`.
    pub fn forward_accelerations(
        &mut self,
        states: &[EntityState],
        tau: &[&[f64]],
    ) -> Result<Vec<Vec<f64>>, SimError> {
        if states.len() != self.ents.len() || tau.len() != self.ents.len() {
            return Err(SimError::EntityCount {
                expected: self.ents.len(),
                got: states.len().min(tau.len()),
            });
        }
        let (m, d) = raw::split(&mut self.data);
        {
            let (qpos, qvel) = raw::qpos_qvel_mut(m, d);
            for (e, s) in self.ents.iter().zip(states) {
                write_state(e, &s.q, &s.v, qpos, qvel);
            }
        }
        raw::ctrl_mut(m, d).iter_mut().for_each(|x| *x = 0.0);
        let applied = raw::qfrc_applied_mut(m, d);
        applied.iter_mut().for_each(|x| *x = 0.0);
        for ((e, t), s) in self.ents.iter().zip(tau).zip(states) {
            let mm = &*e.model;
            for j in 1..mm.njoints {
                let (_, b) = e.addr[j];
                let iv = mm.idx_v[j];
                let n = mm.joints[j].nv();
                applied[b..b + n].copy_from_slice(&t[iv..iv + n]);
                if let JointType::FreeFlyer = mm.joints[j] {
                    // Pinocchio's free-flyer force is in the local frame, MuJoCo's in the world.
                    let f = base_rotation(&s.q, mm.idx_q[j]) * Vec3::new(t[iv], t[iv + 1], t[iv + 2]);
                    applied[b..b + 3].copy_from_slice(&[f.x, f.y, f.z]);
                }
            }
        }
        raw::forward(m, d);
        let qacc = raw::qacc(m, d);
        let qvel = raw::qvel(m, d);
        let mut out = Vec::new();
        for (e, s) in self.ents.iter().zip(states) {
            let mm = &*e.model;
            let mut a = vec![0.0; mm.nv];
            for j in 1..mm.njoints {
                let (_, b) = e.addr[j];
                let iv = mm.idx_v[j];
                if let JointType::FreeFlyer = mm.joints[j] {
                    let r = base_rotation(&s.q, mm.idx_q[j]);
                    let w = Vec3::new(qvel[b + 3], qvel[b + 4], qvel[b + 5]);
                    let v_local = Vec3::new(s.v[iv], s.v[iv + 1], s.v[iv + 2]);
                    let lin =
                        r.transpose_mul_vec(Vec3::new(qacc[b], qacc[b + 1], qacc[b + 2])) - w.cross(v_local);
                    a[iv..iv + 3].copy_from_slice(&[lin.x, lin.y, lin.z]);
                    a[iv + 3..iv + 6].copy_from_slice(&qacc[b + 3..b + 6]);
                } else {
                    let n = mm.joints[j].nv();
                    a[iv..iv + n].copy_from_slice(&qacc[b..b + n]);
                }
            }
            out.push(a);
        }
        raw::qfrc_applied_mut(m, d).iter_mut().for_each(|x| *x = 0.0);
        Ok(out)
    }

    fn set_weld(&mut self, i: usize, active: bool) {
        let (b1, b2, eq) = {
            let w = &self.welds[i];
            (w.body1, w.body2, w.eq)
        };
        if active {
            let (m, d) = raw::split(&mut self.data);
            raw::forward(m, d);
            // The relative pose of body 2 in body 1 at this instant; the error is measured at body 2's
            // origin (anchor 0: MuJoCo's anchor, with a relative pose given, is not a point of either body).
            let rel = body_pose(m, d, b1).inverse() * body_pose(m, d, b2);
            let qr = Quat::from_rotation(&rel.rotation);
            let mm = raw::model_mut(&mut self.data);
            let data = raw::eq_data_mut(mm, eq);
            data[0..3].copy_from_slice(&[0.0, 0.0, 0.0]);
            data[3..6].copy_from_slice(&[rel.translation.x, rel.translation.y, rel.translation.z]);
            data[6..10].copy_from_slice(&[qr.w, qr.x, qr.y, qr.z]);
        }
        let (m, d) = raw::split(&mut self.data);
        raw::eq_active_mut(m, d)[eq] = active;
        self.welds[i].active = active;
    }

    fn reference_at(e: &mut Ent, s: f64) -> Result<(), SimError> {
        let m = &*e.model;
        let err = |source| SimError::Dynamics {
            entity: e.name.clone(),
            source,
        };
        match &e.drive {
            Drive::Pd {
                reference: ReferenceSource::Integrated,
                ..
            } => {
                for k in 0..m.nv {
                    e.dq[k] = e.v_ref[k] * s + 0.5 * e.acc[k] * s * s;
                    e.v_tmp[k] = e.v_ref[k] + e.acc[k] * s;
                }
                integrate(m, &e.q_ref, &e.dq, &mut e.q_tmp).map_err(err)?;
            }
            Drive::Pd {
                reference: ReferenceSource::Held,
                ..
            } => {
                e.q_tmp.copy_from_slice(&e.q_hold);
                e.v_tmp.iter_mut().for_each(|x| *x = 0.0);
            }
            Drive::Kinematic
            | Drive::Pd {
                reference: ReferenceSource::Commanded,
                ..
            } => {
                for k in 0..m.nv {
                    e.dq[k] = e.cmd_v[k] * s;
                    e.v_tmp[k] = e.cmd_v[k];
                }
                integrate(m, &e.cmd_q, &e.dq, &mut e.q_tmp).map_err(err)?;
            }
            Drive::Passive => {}
        }
        Ok(())
    }

    fn diverged(&self, what: String) -> SimError {
        SimError::Diverged {
            time_s: self.time,
            what,
        }
    }

    /// Accumulates the measurements of the physics step just taken (MuJoCo's kinematics and forces of its
    /// start).
    fn accumulate(&mut self) {
        let (m, d) = raw::split(&mut self.data);
        let d = &*d;
        for w in &mut self.welds {
            if !w.active {
                continue;
            }
            let Some(dof) = w.body2_free_dof else {
                w.sum = [f64::NAN; 6];
                continue;
            };
            raw::equality_rows(d, w.eq, &mut w.rows);
            raw::rows_generalized_force(m, d, &w.rows, &mut self.scratch_efc, &mut self.scratch_nv);
            let g = &self.scratch_nv[dof..dof + 6];
            let pose = body_pose(m, d, w.body2);
            let f = Vec3::new(g[0], g[1], g[2]);
            let n = pose.translation.cross(f) + pose.rotation * Vec3::new(g[3], g[4], g[5]);
            for (s, x) in w.sum.iter_mut().zip([f.x, f.y, f.z, n.x, n.y, n.z]) {
                *s += x;
            }
        }
        for s in &mut self.soles {
            s.sum_fp = [0.0; 3];
        }
        let step_f = &mut self.scratch_sole;
        step_f.iter_mut().for_each(|x| *x = 0.0);
        self.stray.iter_mut().for_each(|x| *x = false);
        for (i, c) in raw::contacts(d).iter().enumerate() {
            let (g1, g2) = (c.geom[0] as usize, c.geom[1] as usize);
            let other = if g1 == self.floor {
                g2
            } else if g2 == self.floor {
                g1
            } else {
                continue;
            };
            if let Some(si) = self.geom_sole.get(other).copied().flatten() {
                let fnorm = raw::contact_normal_force(m, d, i);
                step_f[si] += fnorm;
                for k in 0..3 {
                    self.soles[si].sum_fp[k] += fnorm * c.pos[k];
                }
            } else if self.geom_entity.get(other).copied().flatten().is_some() {
                self.stray[other] = true;
            }
        }
        for (si, s) in self.soles.iter_mut().enumerate() {
            let f = step_f[si];
            s.sum_f += f;
            if f > 1e-6 {
                let cop = Vec3::new(s.sum_fp[0] / f, s.sum_fp[1] / f, s.sum_fp[2] / f);
                let gp = raw::geom_xpos(m, d, s.geom);
                let gr = rot_from_rows(&raw::geom_xmat(m, d, s.geom));
                let local = gr.transpose_mul_vec(cop - Vec3::new(gp[0], gp[1], gp[2]));
                let margin = (s.half.0 - local.x.abs()).min(s.half.1 - local.y.abs());
                s.min_margin = s.min_margin.min(margin);
            }
        }
        for (ei, most) in self.meas.other_floor_contacts.iter_mut().enumerate() {
            let n = (self.stray.iter().zip(&self.geom_entity))
                .filter(|(touched, e)| **touched && **e == Some(ei))
                .count();
            *most = (*most).max(n);
        }
    }
}

impl Simulator for MujocoSim {
    fn entity_names(&self) -> &[String] {
        &self.names
    }
    fn states(&self) -> &[EntityState] {
        &self.states
    }
    fn time(&self) -> f64 {
        self.time
    }
    fn step(&mut self, accelerations: &[&[f64]], dt: f64) -> Result<(), SimError> {
        if accelerations.len() != self.ents.len() {
            return Err(SimError::EntityCount {
                expected: self.ents.len(),
                got: accelerations.len(),
            });
        }
        let mut cmds = Vec::with_capacity(accelerations.len());
        for a in accelerations {
            cmds.push(EntityCommand {
                acceleration: a,
                torque: &[],
                reference: None,
            });
        }
        self.step_with(&cmds, dt)
    }

    fn step_with(&mut self, commands: &[EntityCommand<'_>], dt: f64) -> Result<(), SimError> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(SimError::BadTimeStep(dt));
        }
        if commands.len() != self.ents.len() {
            return Err(SimError::EntityCount {
                expected: self.ents.len(),
                got: commands.len(),
            });
        }
        let n_sub = (dt / self.timestep).round();
        if n_sub < 1.0 || (n_sub * self.timestep - dt).abs() > 1e-9 * dt.max(1.0) {
            return Err(SimError::BadWorld(format!(
                "the control period {dt} s is not a whole multiple of the physics step {} s",
                self.timestep
            )));
        }
        let n_sub = n_sub as usize;
        // Validate and copy the commands.
        for (e, c) in self.ents.iter_mut().zip(commands) {
            let m = &*e.model;
            let err = |what: &'static str, expected: usize, got: usize| SimError::Dynamics {
                entity: e.name.clone(),
                source: mrqp_dynamics::DynamicsError::WrongLength { what, expected, got },
            };
            if c.acceleration.len() != m.nv {
                return Err(err("acceleration", m.nv, c.acceleration.len()));
            }
            check_finite("acceleration", &e.name, c.acceleration)?;
            e.acc.copy_from_slice(c.acceleration);
            let needs_tau = matches!(
                e.drive,
                Drive::Pd {
                    feedforward: Feedforward::Commanded,
                    ..
                }
            );
            if needs_tau {
                if c.torque.len() != m.nv {
                    return Err(err("torque", m.nv, c.torque.len()));
                }
                check_finite("torque", &e.name, c.torque)?;
                e.tau.copy_from_slice(c.torque);
            }
            let needs_ref = matches!(
                e.drive,
                Drive::Kinematic
                    | Drive::Pd {
                        reference: ReferenceSource::Commanded,
                        ..
                    }
            );
            match c.reference {
                Some((q, v)) => {
                    if q.len() != m.nq {
                        return Err(err("reference q", m.nq, q.len()));
                    }
                    if v.len() != m.nv {
                        return Err(err("reference v", m.nv, v.len()));
                    }
                    check_finite("reference v", &e.name, v)?;
                    e.cmd_q.copy_from_slice(q);
                    normalize(m, &mut e.cmd_q).map_err(|source| SimError::Dynamics {
                        entity: e.name.clone(),
                        source,
                    })?;
                    e.cmd_v.copy_from_slice(v);
                    e.has_cmd_ref = true;
                }
                None if needs_ref && !e.has_cmd_ref => {
                    return Err(SimError::BadWorld(format!(
                        "entity '{}' is driven by a commanded reference, and the command has none",
                        e.name
                    )));
                }
                None => {}
            }
        }
        let start = Instant::now();
        for w in &mut self.welds {
            w.sum = [0.0; 6];
        }
        for s in &mut self.soles {
            s.sum_f = 0.0;
            s.min_margin = f64::INFINITY;
        }
        self.meas.other_floor_contacts.iter_mut().for_each(|x| *x = 0);
        let warnings_before = DIVERGENCE_WARNINGS.map(|w| raw::warning_count(self.data.ffi(), w));
        for sub in 0..n_sub {
            let s = sub as f64 * self.timestep;
            for ei in 0..self.ents.len() {
                Self::reference_at(&mut self.ents[ei], s)?;
                let e = &self.ents[ei];
                let (m, d) = raw::split(&mut self.data);
                match &e.drive {
                    Drive::Kinematic => {
                        // Impose the reference on this entity.
                        let (qpos, qvel) = raw::qpos_qvel_mut(m, d);
                        write_state(e, &e.q_tmp, &e.v_tmp, qpos, qvel);
                    }
                    Drive::Pd {
                        gains, feedforward, ..
                    } => {
                        let mm = &*e.model;
                        if *feedforward == Feedforward::Bias {
                            self.scratch_bias.copy_from_slice(raw::qfrc_bias(m, d));
                        }
                        let bias = &self.scratch_bias;
                        let ctrl = raw::ctrl_mut(m, d);
                        for &(act, iv) in &e.actuators {
                            let j = mm.dof_joint[iv];
                            let iq = mm.idx_q[j] + (iv - mm.idx_v[j]);
                            let g = gains[iv];
                            let ff = match feedforward {
                                Feedforward::None => 0.0,
                                Feedforward::Commanded => e.tau[iv],
                                Feedforward::Bias => bias[e.addr[j].1 + (iv - mm.idx_v[j])],
                            };
                            ctrl[act] = ff + g.kp * e.q_tmp[iq] + g.kd * e.v_tmp[iv];
                        }
                    }
                    Drive::Passive => {}
                }
            }
            let (m, d) = raw::split(&mut self.data);
            raw::step(m, d);
            self.time += self.timestep;
            for (k, &w) in DIVERGENCE_WARNINGS.iter().enumerate() {
                if raw::warning_count(self.data.ffi(), w) > warnings_before[k] {
                    return Err(self.diverged(
                        [
                            "MuJoCo found a bad qpos (NaN, infinite or huge) and reset its state",
                            "MuJoCo found a bad qvel (NaN, infinite or huge) and reset its state",
                            "MuJoCo found a bad qacc (NaN, infinite or huge) and reset its state",
                            "MuJoCo found a motor command beyond 1e10 and zeroed it",
                        ][k]
                            .to_string(),
                    ));
                }
            }
            let (m, d) = raw::split(&mut self.data);
            let d = &*d;
            if let Some(i) = raw::qvel(m, d)
                .iter()
                .position(|x| !x.is_finite() || x.abs() > 1e4)
            {
                let what = format!("MuJoCo velocity coordinate {i} is {}", raw::qvel(m, d)[i]);
                return Err(self.diverged(what));
            }
            self.accumulate();
        }
        // The new states, the integrated references, the measurements.
        let (m, d) = raw::split(&mut self.data);
        let d = &*d;
        for (e, st) in self.ents.iter_mut().zip(self.states.iter_mut()) {
            read_state(e, raw::qpos(m, d), raw::qvel(m, d), &mut st.q, &mut st.v);
            normalize(&e.model, &mut st.q).map_err(|source| SimError::Dynamics {
                entity: e.name.clone(),
                source,
            })?;
            if let Drive::Pd {
                reference: ReferenceSource::Integrated,
                ..
            } = e.drive
            {
                Self::reference_at(e, dt)?;
                e.q_ref.copy_from_slice(&e.q_tmp);
                e.v_ref.copy_from_slice(&e.v_tmp);
            }
            if let Drive::Kinematic = e.drive {
                Self::reference_at(e, dt)?;
                st.q.copy_from_slice(&e.q_tmp);
                st.v.copy_from_slice(&e.v_tmp);
            }
        }
        let inv = 1.0 / n_sub as f64;
        for (w, r) in self.welds.iter().zip(self.meas.welds.iter_mut()) {
            r.active = w.active;
            for k in 0..6 {
                r.wrench_on_b_world[k] = if w.active { w.sum[k] * inv } else { 0.0 };
            }
        }
        for (s, r) in self.soles.iter().zip(self.meas.soles.iter_mut()) {
            r.normal_force_n = s.sum_f * inv;
            r.cop_margin_m = if s.min_margin.is_finite() {
                s.min_margin
            } else {
                f64::NAN
            };
            r.position_world = raw::geom_xpos(m, d, s.geom);
        }
        self.meas.substeps = n_sub;
        self.meas.physics_step_us = start.elapsed().as_secs_f64() * 1e6;
        Ok(())
    }

    fn set_weld_active(&mut self, name: &str, active: bool) -> Result<(), SimError> {
        let i = self
            .welds
            .iter()
            .position(|w| w.name == name)
            .ok_or_else(|| SimError::UnknownWeld(name.to_string()))?;
        if self.welds[i].active != active {
            self.set_weld(i, active);
        }
        Ok(())
    }

    fn measurements(&self) -> Option<&Measurements> {
        Some(&self.meas)
    }
}
