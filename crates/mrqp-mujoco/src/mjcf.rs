//! MJCF generated from a [`World`]: one MuJoCo body per moving link of each entity's compiled [`Model`], the
//! same inertias, joint axes and limits; box soles; coarse collision shapes derived from the tree; a motor per
//! driven joint; a weld per attachment; the floor.
//!
//! **Bodies.** A MuJoCo body is the frame after all of its joints. Pinocchio chains of joints through
//! massless links with identity placements (the generated human's `_f1`, `_f2` links: three revolute DoF at a
//! joint centre) become one MuJoCo body with several joints, which is exact: MuJoCo applies a body's joints in
//! order, each about its axis in the frame left by the previous ones. Any other massless moving link is
//! rejected with [`SimError::BadWorld`] (MuJoCo requires a positive mass and inertia for moving bodies).
//!
//! **Drives.** A PD-driven joint gets a `general` actuator with force `u − k_p q − k_d q̇` (gain 1, affine
//! bias `[0, −k_p, −k_d]`, clamped to the model's effort limit), and the simulator sets
//! `u = τ_ff + k_p q_ref + k_d v_ref`. Written this way the damping is part of the actuator, so the
//! `implicitfast` integrator treats it implicitly (stable at 1 kHz with light links and stiff gains).
//!
//! **Contacts.** Every entity geometry collides with the floor only (contype 2 / conaffinity 1 against the
//! floor's 1 / 2): entities do not collide with each other or themselves; the controller keeps them apart
//! with its collision dampers. Friction is the world's on soles and floor.
//!
//! **Collision shapes (besides soles).** For each link with mass: a capsule from its origin to each child
//! link's origin, radius `r = √(m / (ρ π L))` (the radius of a cylinder of water, ρ = 1000 kg/m³, with the
//! link's mass and length L, bounded to [0.02, 0.12] m), or a sphere of the same density at its centre of
//! mass for a leaf link. They only serve to see a fall (a knee, hand or head on the floor); links carrying a
//! sole, and their descendants, have the sole box only.

use std::fmt::Write;

use mrqp_dynamics::spatial::{Mat3, Quat, Se3, Vec3};
use mrqp_dynamics::{JointType, Model};
use mrqp_sim::{Drive, SimError, World, WorldEntity};

/// Thickness of a sole box (m); its bottom face is the sole.
pub const SOLE_THICKNESS_M: f64 = 0.02;
/// Density of the derived collision shapes (kg/m³).
const SHAPE_DENSITY: f64 = 1000.0;
/// Weld softness: MuJoCo `solref` time constant (s) and damping ratio (at least two physics steps).
pub const WELD_SOLREF: (f64, f64) = (0.01, 1.0);

/// Where one entity's parts are in the generated model.
#[derive(Clone, Debug)]
pub struct EntityLayout {
    /// MuJoCo body name of each Pinocchio joint (index = joint id; `None` for the universe).
    pub body_of_joint: Vec<Option<String>>,
    /// MuJoCo joint name of each Pinocchio joint (`None` for the universe).
    pub joint_name: Vec<Option<String>>,
    /// Actuator names, with the velocity index they drive.
    pub actuators: Vec<(String, usize)>,
    /// Names of the sole geoms (world order of the entity's soles).
    pub sole_geoms: Vec<String>,
    /// Names of the other geoms.
    pub shape_geoms: Vec<String>,
}

/// One side of a weld, resolved: the entity, the Pinocchio joint carrying the frame, the MuJoCo body.
#[derive(Clone, Debug)]
pub struct WeldSide {
    /// Entity index in the world.
    pub entity: usize,
    /// The joint whose link carries the frame.
    pub joint: usize,
    /// The MuJoCo body of that link.
    pub body: String,
}

/// The generated MJCF and the layout of every entity.
#[derive(Clone, Debug)]
pub struct Generated {
    /// The MJCF text.
    pub xml: String,
    /// One per entity, in world order.
    pub entities: Vec<EntityLayout>,
    /// One per weld, in world order: sides A and B.
    pub welds: Vec<(WeldSide, WeldSide)>,
}

fn fmt3(v: Vec3) -> String {
    format!("{:.17e} {:.17e} {:.17e}", v.x, v.y, v.z)
}

fn quat_wxyz(r: &Mat3) -> String {
    let q = Quat::from_rotation(r);
    format!("{:.17e} {:.17e} {:.17e} {:.17e}", q.w, q.x, q.y, q.z)
}

fn is_identity(p: &Se3) -> bool {
    let mut d = p.translation.norm();
    for i in 0..3 {
        for j in 0..3 {
            let e = if i == j { 1.0 } else { 0.0 };
            d = d.max((p.rotation.m[i][j] - e).abs());
        }
    }
    d < 1e-12
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The MuJoCo name of an entity's part: `entity/part`.
pub fn scoped(entity: &str, part: &str) -> String {
    format!("{entity}/{part}")
}

/// Generates the MJCF of `world`.
pub fn generate(world: &World) -> Result<Generated, SimError> {
    if !(world.timestep_s > 0.0 && world.timestep_s.is_finite()) {
        return Err(SimError::BadTimeStep(world.timestep_s));
    }
    if !(world.friction > 0.0 && world.friction.is_finite()) {
        return Err(SimError::BadWorld(format!(
            "floor friction {} must be positive and finite",
            world.friction
        )));
    }
    let mut body = String::new();
    let mut actuators = String::new();
    let mut layouts = Vec::new();
    for e in &world.entities {
        let (b, a, l) = entity(e, world.friction)?;
        body.push_str(&b);
        actuators.push_str(&a);
        layouts.push(l);
    }
    let mut eq = String::new();
    let mut welds = Vec::new();
    for w in &world.welds {
        let side = |(en, fr): &(String, String)| -> Result<WeldSide, SimError> {
            let (i, ent) = world
                .entities
                .iter()
                .enumerate()
                .find(|(_, x)| &x.name == en)
                .ok_or_else(|| SimError::BadWorld(format!("weld '{}': no entity '{en}'", w.name)))?;
            let f = ent.model.frame_id(fr).ok_or_else(|| {
                SimError::BadWorld(format!("weld '{}': entity '{en}' has no frame '{fr}'", w.name))
            })?;
            let j = ent.model.frames[f].parent_joint;
            let body = layouts[i].body_of_joint[j].clone().ok_or_else(|| {
                SimError::BadWorld(format!(
                    "weld '{}': frame '{fr}' of '{en}' is on the fixed world, not on a moving link",
                    w.name
                ))
            })?;
            Ok(WeldSide {
                entity: i,
                joint: j,
                body,
            })
        };
        let (a, b) = (side(&w.a)?, side(&w.b)?);
        let (b1, b2) = (a.body.clone(), b.body.clone());
        welds.push((a, b));
        let _ = writeln!(
            eq,
            r#"    <weld name="{}" body1="{}" body2="{}" active="{}" solref="{} {}"/>"#,
            xml_escape(&w.name),
            xml_escape(&b1),
            xml_escape(&b2),
            w.active,
            WELD_SOLREF.0,
            WELD_SOLREF.1
        );
    }
    let mut xml = String::new();
    let _ = write!(
        xml,
        r#"<mujoco model="mrqp">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option timestep="{ts}" integrator="implicitfast" solver="Newton" cone="pyramidal" jacobian="sparse"
          gravity="0 0 -9.81"/>
  <size memory="64M"/>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 0.05" contype="1" conaffinity="2" condim="3" friction="{mu} 0.005 0.0001"/>
{body}  </worldbody>
  <actuator>
{actuators}  </actuator>
  <equality>
{eq}  </equality>
</mujoco>
"#,
        ts = world.timestep_s,
        mu = world.friction,
    );
    Ok(Generated {
        xml,
        entities: layouts,
        welds,
    })
}

fn children(model: &Model, j: usize) -> Vec<usize> {
    (j + 1..model.njoints)
        .filter(|&c| model.parents[c] == j)
        .collect()
}

/// The body, actuator and layout of one entity.
fn entity(e: &WorldEntity, friction: f64) -> Result<(String, String, EntityLayout), SimError> {
    let m = &*e.model;
    let bad = |msg: String| SimError::BadWorld(format!("entity '{}': {msg}", e.name));
    if e.armature.len() != m.nv || e.damping.len() != m.nv {
        return Err(bad(format!(
            "armature ({}) and damping ({}) need one number per velocity coordinate ({})",
            e.armature.len(),
            e.damping.len(),
            m.nv
        )));
    }
    if let Drive::Pd { gains, .. } = &e.drive
        && gains.len() != m.nv
    {
        return Err(bad(format!(
            "{} PD gains for {} velocity coordinates",
            gains.len(),
            m.nv
        )));
    }
    // Which MuJoCo body carries each joint: a joint merges into its parent's body when the parent link is
    // massless, has this joint as its only child and the placement is the identity.
    let mut owner: Vec<usize> = (0..m.njoints).collect();
    for j in 1..m.njoints {
        let p = m.parents[j];
        if p >= 1
            && !matches!(m.joints[p], JointType::FreeFlyer)
            && m.inertias[p].mass == 0.0
            && children(m, p).len() == 1
            && is_identity(&m.joint_placements[j])
        {
            owner[j] = owner[p];
        }
    }
    // Each body's joints (in order) and its last joint (whose frame and inertia the body has).
    let mut last = vec![0usize; m.njoints];
    for j in 1..m.njoints {
        last[owner[j]] = j;
    }
    for j in 1..m.njoints {
        if owner[j] == j && m.inertias[last[j]].mass <= 0.0 {
            return Err(bad(format!(
                "link of joint '{}' moves and has no mass; MuJoCo rejects moving bodies without mass and \
                 inertia (give the link an inertia, or fix its joint)",
                m.names[last[j]]
            )));
        }
    }
    let sole_links: Vec<usize> = e
        .soles
        .iter()
        .map(|s| {
            m.frame_id(&s.frame)
                .map(|f| m.frames[f].parent_joint)
                .ok_or_else(|| bad(format!("sole '{}': no frame '{}'", s.name, s.frame)))
        })
        .collect::<Result<_, _>>()?;
    let under_sole = |j: usize| {
        let mut k = j;
        loop {
            if sole_links.contains(&k) {
                return true;
            }
            if k == 0 {
                return false;
            }
            k = m.parents[k];
        }
    };
    let contact_bits = if matches!(e.drive, Drive::Kinematic) {
        r#"contype="0" conaffinity="0""#.to_string()
    } else {
        format!(r#"contype="2" conaffinity="1" condim="3" friction="{friction} 0.005 0.0001""#)
    };

    let mut layout = EntityLayout {
        body_of_joint: vec![None; m.njoints],
        joint_name: vec![None; m.njoints],
        actuators: Vec::new(),
        sole_geoms: Vec::new(),
        shape_geoms: Vec::new(),
    };
    for j in 1..m.njoints {
        layout.body_of_joint[j] = Some(scoped(&e.name, &m.names[last[owner[j]]]));
        layout.joint_name[j] = Some(scoped(&e.name, &m.names[j]));
    }
    if m.njoints > 1 && matches!(m.joints[1], JointType::FreeFlyer) && !is_identity(&m.joint_placements[1]) {
        return Err(bad(
            "the free flyer's placement in the world must be the identity".into(),
        ));
    }

    let mut out = String::new();
    let mut act = String::new();
    // Depth-first over the bodies (owner[j] == j), children in joint order, as Pinocchio orders joints.
    fn emit(
        j: usize,
        depth: usize,
        e: &WorldEntity,
        owner: &[usize],
        last: &[usize],
        under_sole: &dyn Fn(usize) -> bool,
        contact_bits: &str,
        layout: &mut EntityLayout,
        out: &mut String,
        act: &mut String,
    ) -> Result<(), SimError> {
        let m = &*e.model;
        let pad = " ".repeat(4 + 2 * depth);
        let l = last[j];
        let name = scoped(&e.name, &m.names[l]);
        let p = &m.joint_placements[j];
        let _ = writeln!(
            out,
            r#"{pad}<body name="{}" pos="{}" quat="{}">"#,
            xml_escape(&name),
            fmt3(p.translation),
            quat_wxyz(&p.rotation)
        );
        let inertia = &m.inertias[l];
        let r = &inertia.rotational.m;
        let _ = writeln!(
            out,
            r#"{pad}  <inertial pos="{}" mass="{:.17e}" fullinertia="{:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e}"/>"#,
            fmt3(inertia.lever),
            inertia.mass,
            r[0][0],
            r[1][1],
            r[2][2],
            r[0][1],
            r[0][2],
            r[1][2]
        );
        // The body's joints, in chain order.
        let mut chain = vec![l];
        let mut k = l;
        while k != j {
            k = m.parents[k];
            chain.push(k);
        }
        chain.reverse();
        for &jj in &chain {
            let jname = scoped(&e.name, &m.names[jj]);
            let iv = m.idx_v[jj];
            let iq = m.idx_q[jj];
            let (ty, axis) = match m.joints[jj] {
                JointType::FreeFlyer => {
                    let _ = writeln!(out, r#"{pad}  <freejoint name="{}"/>"#, xml_escape(&jname));
                    continue;
                }
                JointType::Spherical => ("ball", None),
                JointType::Revolute(a) | JointType::RevoluteUnbounded(a) => ("hinge", Some(a.vector())),
                JointType::Prismatic(a) => ("slide", Some(a.vector())),
            };
            let mut attrs = format!(
                r#"name="{}" type="{ty}" armature="{:.17e}" damping="{:.17e}""#,
                xml_escape(&jname),
                e.armature[iv],
                e.damping[iv]
            );
            if let Some(a) = axis {
                let _ = write!(attrs, r#" axis="{}""#, fmt3(a));
            }
            if let JointType::Revolute(_) | JointType::Prismatic(_) = m.joints[jj] {
                let (lo, up) = (m.lower_position_limit[iq], m.upper_position_limit[iq]);
                if lo.is_finite() && up.is_finite() && lo < up {
                    let _ = write!(attrs, r#" range="{lo:.17e} {up:.17e}""#);
                }
            }
            let _ = writeln!(out, r#"{pad}  <joint {attrs}/>"#);
            if let Drive::Pd { gains, .. } = &e.drive {
                if !matches!(m.joints[jj], JointType::Revolute(_) | JointType::Prismatic(_)) {
                    return Err(SimError::BadWorld(format!(
                        "entity '{}': joint '{}' is not a bounded revolute or prismatic joint; only those can \
                         carry a PD motor",
                        e.name, m.names[jj]
                    )));
                }
                let g = gains[iv];
                let eff = m.effort_limit[iv];
                let limit = if eff.is_finite() && eff > 0.0 {
                    format!(r#" forcelimited="true" forcerange="{:.17e} {:.17e}""#, -eff, eff)
                } else {
                    String::new()
                };
                let aname = scoped(&e.name, &format!("{}_motor", m.names[jj]));
                let _ = writeln!(
                    act,
                    r#"    <general name="{}" joint="{}" gaintype="fixed" gainprm="1" biastype="affine" biasprm="0 {:.17e} {:.17e}"{limit}/>"#,
                    xml_escape(&aname),
                    xml_escape(&jname),
                    -g.kp,
                    -g.kd
                );
                layout.actuators.push((aname, iv));
            }
        }
        // Sites for the frames on this body's last joint.
        for f in &m.frames {
            if f.parent_joint == l {
                let _ = writeln!(
                    out,
                    r#"{pad}  <site name="{}" pos="{}" quat="{}" size="0.005"/>"#,
                    xml_escape(&scoped(&e.name, &f.name)),
                    fmt3(f.joint_from_frame.translation),
                    quat_wxyz(&f.joint_from_frame.rotation)
                );
            }
        }
        // Soles.
        for s in &e.soles {
            let Some(fid) = m.frame_id(&s.frame) else { continue };
            if m.frames[fid].parent_joint != l {
                continue;
            }
            let in_body = m.frames[fid].joint_from_frame * s.frame_from_sole;
            let centre = in_body.act_point(Vec3::new(0.0, 0.0, SOLE_THICKNESS_M * 0.5));
            let gname = scoped(&e.name, &format!("{}_sole", s.name));
            let _ = writeln!(
                out,
                r#"{pad}  <geom name="{}" type="box" size="{:.17e} {:.17e} {:.17e}" pos="{}" quat="{}" {contact_bits} rgba="0.3 0.3 0.8 1"/>"#,
                xml_escape(&gname),
                s.half_x,
                s.half_y,
                SOLE_THICKNESS_M * 0.5,
                fmt3(centre),
                quat_wxyz(&in_body.rotation)
            );
            layout.sole_geoms.push(gname);
        }
        // Derived shapes.
        let kids: Vec<usize> = (l + 1..m.njoints)
            .filter(|&c| m.parents[c] == l && owner[c] == c)
            .collect();
        if e.body_shapes && !under_sole(l) && inertia.mass > 0.0 {
            let mut n = 0;
            for &c in &kids {
                let to = m.joint_placements[c].translation;
                let len = to.norm();
                if len < 0.02 {
                    continue;
                }
                let r = (inertia.mass / kids.len() as f64 / (SHAPE_DENSITY * std::f64::consts::PI * len))
                    .sqrt()
                    .clamp(0.02, 0.12);
                let gname = scoped(&e.name, &format!("{}_shape{n}", m.names[l]));
                n += 1;
                let _ = writeln!(
                    out,
                    r#"{pad}  <geom name="{}" type="capsule" fromto="0 0 0 {}" size="{r:.6}" {contact_bits} rgba="0.7 0.7 0.7 0.5"/>"#,
                    xml_escape(&gname),
                    fmt3(to)
                );
                layout.shape_geoms.push(gname);
            }
            if n == 0 {
                let r = (3.0 * inertia.mass / (4.0 * std::f64::consts::PI * SHAPE_DENSITY))
                    .cbrt()
                    .clamp(0.02, 0.12);
                let gname = scoped(&e.name, &format!("{}_shape0", m.names[l]));
                let _ = writeln!(
                    out,
                    r#"{pad}  <geom name="{}" type="sphere" pos="{}" size="{r:.6}" {contact_bits} rgba="0.7 0.7 0.7 0.5"/>"#,
                    xml_escape(&gname),
                    fmt3(inertia.lever)
                );
                layout.shape_geoms.push(gname);
            }
        }
        for c in kids {
            emit(
                c,
                depth + 1,
                e,
                owner,
                last,
                under_sole,
                contact_bits,
                layout,
                out,
                act,
            )?;
        }
        let _ = writeln!(out, "{pad}</body>");
        Ok(())
    }
    for j in children(m, 0) {
        if owner[j] == j {
            emit(
                j,
                0,
                e,
                &owner,
                &last,
                &under_sole,
                &contact_bits,
                &mut layout,
                &mut out,
                &mut act,
            )?;
        }
    }
    Ok((out, act, layout))
}
