//! The immutable, compiled [`Model`] of a kinematic tree (Pinocchio's `Model`).

use std::collections::HashMap;

use mrqp_spatial::{Inertia, Mat3, Motion, OriginInertia, Se3, Vec3};

use crate::error::ModelError;
use crate::joint::{Axis, JointType};
use crate::spec::{InertialSpec, JointKind, ModelSpec, RootJoint};

/// Index of a joint in a [`Model`] (0 is the universe).
pub type JointId = usize;
/// Index of a frame in a [`Model`].
pub type FrameId = usize;

/// What a frame stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameKind {
    /// The frame of a moving joint (coincides with its child link).
    Joint,
    /// The frame of a fixed joint (merged away).
    FixedJoint,
    /// The frame of a link.
    Body,
    /// An operational frame added by [`crate::FrameSpec`].
    Operational,
}

/// A frame rigidly attached to a joint's body.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Frame name.
    pub name: String,
    /// Kind.
    pub kind: FrameKind,
    /// The joint whose body carries the frame.
    pub parent_joint: JointId,
    /// Placement of the frame in the joint frame.
    pub joint_from_frame: Se3,
}

/// A compiled kinematic tree. Immutable; every per-call buffer lives in [`crate::Data`].
///
/// Joints are numbered depth-first from the root; joint 0 is the universe (no DoF). Joint `i` owns
/// `q[idx_q[i] .. idx_q[i] + nq(i)]` and `v[idx_v[i] .. idx_v[i] + nv(i)]`. Because of the depth-first order,
/// the joints of the subtree rooted at `i` are `i .. i + subtree_len[i]` and their velocity coordinates are
/// `idx_v[i] .. idx_v[i] + subtree_nv[i]`.
#[derive(Clone, Debug)]
pub struct Model {
    /// Model name.
    pub name: String,
    /// Configuration size.
    pub nq: usize,
    /// Velocity size.
    pub nv: usize,
    /// Number of joints, universe included.
    pub njoints: usize,
    /// Joint names (`names[0] == "universe"`).
    pub names: Vec<String>,
    /// Joint types (`joints[0]` is unused).
    pub joints: Vec<JointType>,
    /// Parent joint of each joint (`parents[0] == 0`).
    pub parents: Vec<JointId>,
    /// `parent_from_joint` at rest: placement of joint `i`'s frame in its parent joint's frame.
    pub joint_placements: Vec<Se3>,
    /// Spatial inertia of each joint's body (fixed children merged), in the joint frame.
    pub inertias: Vec<Inertia>,
    /// First configuration index of each joint.
    pub idx_q: Vec<usize>,
    /// First velocity index of each joint.
    pub idx_v: Vec<usize>,
    /// Configuration size of each joint.
    pub nqs: Vec<usize>,
    /// Velocity size of each joint.
    pub nvs: Vec<usize>,
    /// Number of joints in the subtree of each joint (itself included).
    pub subtree_len: Vec<usize>,
    /// Number of velocity coordinates in the subtree of each joint.
    pub subtree_nv: Vec<usize>,
    /// For each velocity index `k`, the previous velocity index on the path to the root (`None` at the root);
    /// Pinocchio's `parents_fromRow`.
    pub dof_parent: Vec<Option<usize>>,
    /// For each velocity index, the joint it belongs to.
    pub dof_joint: Vec<JointId>,
    /// Frames: joints, fixed joints, links, operational frames.
    pub frames: Vec<Frame>,
    /// Lower position limits (nq); `-inf` where unbounded.
    pub lower_position_limit: Vec<f64>,
    /// Upper position limits (nq); `+inf` where unbounded.
    pub upper_position_limit: Vec<f64>,
    /// Velocity limits (nv).
    pub velocity_limit: Vec<f64>,
    /// Effort limits (nv).
    pub effort_limit: Vec<f64>,
    /// Gravity as a spatial acceleration in the world frame, `[g; 0]`.
    pub gravity: Motion,
    /// Each joint's unit axis (zero for free-flyer and ball joints): the axis of `joints` as initialised
    /// floats, for the loops that must not read the enum's payload (`JointType::world_subspace_column_on`).
    pub(crate) joint_axes: Vec<Vec3>,
    /// The slices of q that must have unit norm, in joint order: `(joint, first index, length)` for each
    /// free flyer's quaternion (4), ball joint's quaternion (4) and continuous joint's `(cos, sin)` (2). The
    /// configuration check walks these and not every joint.
    pub(crate) unit_norm_slices: Vec<(JointId, usize, usize)>,
    /// Whether each joint's placement rotation is exactly the identity (a URDF origin without `rpy`), for
    /// `JointType::placed_and_chained`. Derived from `joint_placements` at compile time, as `joint_axes` from
    /// `joints`.
    pub(crate) placement_unrotated: Vec<bool>,
    /// The lower Cholesky factor of each body's rotational inertia (`Inertia::rotational_cholesky`), for
    /// `OriginInertia::from_placed_factored`; `None` where it has none. Derived from `inertias` at compile time.
    pub(crate) inertia_factors: Vec<Option<[f64; 6]>>,
    frame_index: HashMap<String, FrameId>,
    joint_index: HashMap<String, JointId>,
}

fn inertia_from_spec(link: &str, i: &InertialSpec) -> Result<Inertia, ModelError> {
    let bad = |reason: String| ModelError::InvalidInertia {
        link: link.to_string(),
        reason,
    };
    if !i.mass.is_finite() || !i.com.is_finite() || !i.inertia.is_finite() {
        return Err(bad("mass, centre of mass and tensor must be finite".into()));
    }
    if i.mass < 0.0 {
        return Err(bad(format!("negative mass {}", i.mass)));
    }
    let asym = (i.inertia - i.inertia.transpose()).max_abs();
    let scale = i.inertia.max_abs().max(1e-12);
    if asym > 1e-9 * scale.max(1.0) {
        return Err(bad(format!("tensor is not symmetric (asymmetry {asym:e})")));
    }
    let ev = i.inertia.symmetric_eigenvalues();
    if !ev.iter().all(|e| e.is_finite()) {
        return Err(bad(format!(
            "tensor entries too large: its eigenvalues overflow (largest entry {scale:e})"
        )));
    }
    if ev[0] < -1e-12 * scale.max(1.0) {
        return Err(bad(format!(
            "tensor is not positive semi-definite (eigenvalues {ev:?})"
        )));
    }
    let inertia = Inertia::from_parts(i.mass, i.com, i.inertia.symmetric_part());
    if !inertia.is_finite() {
        return Err(bad(
            "mass, centre of mass and tensor too large: the spatial inertia overflows".into(),
        ));
    }
    Ok(inertia)
}

/// The joint's axis from the spec's vector `a`: refused when zero or not finite, normalised, and classified
/// (x, y, z or unaligned, [`Axis::from_unit`]).
fn checked_axis(joint: &str, a: Vec3) -> Result<Axis, ModelError> {
    let n = a.norm();
    if !n.is_finite() || n < 1e-9 {
        return Err(ModelError::InvalidJoint {
            joint: joint.to_string(),
            reason: format!("invalid axis {a:?}"),
        });
    }
    let u = if (n - 1.0).abs() < 1e-12 { a } else { a * (1.0 / n) };
    Ok(Axis::from_unit(u))
}

struct Builder<'s> {
    spec: &'s ModelSpec,
    children: HashMap<&'s str, Vec<usize>>,
    link_inertia: HashMap<&'s str, Inertia>,
    m: Model,
}

impl<'s> Builder<'s> {
    fn add_frame(&mut self, name: &str, kind: FrameKind, parent: JointId, placement: Se3) {
        self.m.frames.push(Frame {
            name: name.to_string(),
            kind,
            parent_joint: parent,
            joint_from_frame: placement,
        });
    }

    /// Visits the tree from `link`, whose frame is `joint_from_link` in the frame of moving joint `joint`,
    /// depth-first, children in the order of `spec.joints`. Iterative (an explicit stack), so arbitrarily deep
    /// chains cannot overflow the call stack.
    fn visit(&mut self, link: &'s str, joint: JointId, joint_from_link: Se3) -> Result<(), ModelError> {
        // Each stack entry: (link, moving joint carrying it, placement of the link in that joint's frame,
        // index of the next child to visit).
        let mut stack: Vec<(&'s str, JointId, Se3, usize)> = vec![(link, joint, joint_from_link, 0)];
        while let Some(top) = stack.last_mut() {
            let (link, joint, joint_from_link, next) = *top;
            let Some(&ji) = self.children.get(link).and_then(|k| k.get(next)) else {
                stack.pop();
                continue;
            };
            top.3 += 1;
            let spec = self.spec;
            let js = &spec.joints[ji];
            let placement = joint_from_link * js.parent_from_joint;
            let child_inertia = self
                .link_inertia
                .get(js.child.as_str())
                .copied()
                .unwrap_or(Inertia::ZERO);
            let jt = match js.kind {
                JointKind::Fixed => None,
                JointKind::Revolute { axis } => Some(JointType::Revolute(checked_axis(&js.name, axis)?)),
                JointKind::Continuous { axis } => {
                    Some(JointType::RevoluteUnbounded(checked_axis(&js.name, axis)?))
                }
                JointKind::Prismatic { axis } => Some(JointType::Prismatic(checked_axis(&js.name, axis)?)),
                JointKind::Spherical => Some(JointType::Spherical),
            };
            match jt {
                None => {
                    self.add_frame(&js.name, FrameKind::FixedJoint, joint, placement);
                    self.add_frame(&js.child, FrameKind::Body, joint, placement);
                    if joint != 0 {
                        let moved = placement.act_inertia(&child_inertia);
                        self.m.inertias[joint] += moved;
                    }
                    stack.push((js.child.as_str(), joint, placement, 0));
                }
                Some(jt) => {
                    let id = self.push_joint(&js.name, jt, joint, placement, child_inertia, &js.limits);
                    self.add_frame(&js.name, FrameKind::Joint, id, Se3::IDENTITY);
                    self.add_frame(&js.child, FrameKind::Body, id, Se3::IDENTITY);
                    stack.push((js.child.as_str(), id, Se3::IDENTITY, 0));
                }
            }
        }
        Ok(())
    }

    fn push_joint(
        &mut self,
        name: &str,
        jt: JointType,
        parent: JointId,
        placement: Se3,
        inertia: Inertia,
        limits: &crate::spec::JointLimits,
    ) -> JointId {
        let m = &mut self.m;
        let id = m.joints.len();
        m.names.push(name.to_string());
        m.joints.push(jt);
        m.joint_axes.push(jt.unit_axis());
        match jt {
            JointType::FreeFlyer => m.unit_norm_slices.push((id, m.nq + 3, 4)),
            JointType::Spherical => m.unit_norm_slices.push((id, m.nq, 4)),
            JointType::RevoluteUnbounded(_) => m.unit_norm_slices.push((id, m.nq, 2)),
            JointType::Revolute(_) | JointType::Prismatic(_) => {}
        }
        m.parents.push(parent);
        m.placement_unrotated.push(placement.rotation == Mat3::IDENTITY);
        m.joint_placements.push(placement);
        m.inertias.push(inertia);
        m.idx_q.push(m.nq);
        m.idx_v.push(m.nv);
        m.nqs.push(jt.nq());
        m.nvs.push(jt.nv());
        m.nq += jt.nq();
        m.nv += jt.nv();
        let inf = f64::INFINITY;
        match jt {
            JointType::Revolute(_) | JointType::Prismatic(_) => {
                m.lower_position_limit.push(limits.lower);
                m.upper_position_limit.push(limits.upper);
            }
            JointType::RevoluteUnbounded(_) => {
                m.lower_position_limit.extend([-1.0, -1.0]);
                m.upper_position_limit.extend([1.0, 1.0]);
            }
            JointType::Spherical => {
                m.lower_position_limit.extend([-1.0; 4]);
                m.upper_position_limit.extend([1.0; 4]);
            }
            JointType::FreeFlyer => {
                m.lower_position_limit
                    .extend([-inf, -inf, -inf, -1.0, -1.0, -1.0, -1.0]);
                m.upper_position_limit.extend([inf, inf, inf, 1.0, 1.0, 1.0, 1.0]);
            }
        }
        for _ in 0..jt.nv() {
            m.velocity_limit.push(limits.velocity);
            m.effort_limit.push(limits.effort);
        }
        id
    }
}

impl Model {
    /// Body `i`'s inertia in origin form in the frame in which joint `i` is placed at `x`
    /// (`OriginInertia::from_placed_factored` with the body's Cholesky factor, `from_placed` without one).
    #[inline(always)]
    pub(crate) fn placed_inertia(&self, i: JointId, x: &Se3) -> OriginInertia {
        match &self.inertia_factors[i] {
            Some(l) => OriginInertia::from_placed_factored(x, &self.inertias[i], l),
            None => OriginInertia::from_placed(x, &self.inertias[i]),
        }
    }
    /// Compiles a spec: validates it, orders joints depth-first, merges fixed joints into frames and their
    /// children's inertias into the moving parent body, and precomputes the tree's index tables.
    ///
    /// Errors name the link, joint or frame at fault: duplicate names, missing parent or child links, two
    /// parents, no or several roots, cycles, negative or non-symmetric or non-PSD inertias, bad axes,
    /// non-finite placements, inverted limits.
    pub fn compile(spec: &ModelSpec) -> Result<Model, ModelError> {
        if spec.links.is_empty() {
            return Err(ModelError::Empty {
                model: spec.name.clone(),
            });
        }
        if !spec.gravity.is_finite() {
            return Err(ModelError::InvalidGravity);
        }
        let mut link_inertia = HashMap::new();
        for l in &spec.links {
            let inertia = match &l.inertial {
                Some(i) => inertia_from_spec(&l.name, i)?,
                None => Inertia::ZERO,
            };
            if link_inertia.insert(l.name.as_str(), inertia).is_some() {
                return Err(ModelError::DuplicateName {
                    what: "link",
                    name: l.name.clone(),
                });
            }
        }
        let mut joint_names = HashMap::new();
        let mut parent_of: HashMap<&str, &str> = HashMap::new();
        let mut children: HashMap<&str, Vec<usize>> = HashMap::new();
        for (ji, j) in spec.joints.iter().enumerate() {
            if joint_names.insert(j.name.as_str(), ji).is_some()
                || j.name == "universe"
                || j.name == "root_joint"
            {
                return Err(ModelError::DuplicateName {
                    what: "joint",
                    name: j.name.clone(),
                });
            }
            for (what, link) in [("joint parent", &j.parent), ("joint child", &j.child)] {
                if !link_inertia.contains_key(link.as_str()) {
                    return Err(ModelError::MissingLink {
                        what,
                        name: j.name.clone(),
                        link: link.clone(),
                    });
                }
            }
            if !j.parent_from_joint.is_finite() {
                return Err(ModelError::InvalidJoint {
                    joint: j.name.clone(),
                    reason: "non-finite origin".into(),
                });
            }
            let l = &j.limits;
            if l.lower.is_nan() || l.upper.is_nan() || l.velocity.is_nan() || l.effort.is_nan() {
                return Err(ModelError::InvalidJoint {
                    joint: j.name.clone(),
                    reason: "NaN limit".into(),
                });
            }
            if matches!(j.kind, JointKind::Revolute { .. } | JointKind::Prismatic { .. }) && l.lower > l.upper
            {
                return Err(ModelError::InvalidJoint {
                    joint: j.name.clone(),
                    reason: format!("lower limit {} above upper limit {}", l.lower, l.upper),
                });
            }
            if let Some(first) = parent_of.insert(j.child.as_str(), j.name.as_str()) {
                return Err(ModelError::MultipleParents {
                    link: j.child.clone(),
                    first: first.to_string(),
                    second: j.name.clone(),
                });
            }
            children.entry(j.parent.as_str()).or_default().push(ji);
        }
        let roots: Vec<&str> = spec
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|n| !parent_of.contains_key(n))
            .collect();
        if roots.len() != 1 {
            return Err(ModelError::RootCount {
                found: roots.iter().map(|s| s.to_string()).collect(),
            });
        }
        let root = roots[0];

        let nfr = spec.frames.len() + 2 * spec.joints.len() + 4;
        let mut b = Builder {
            spec,
            children,
            link_inertia,
            m: Model {
                name: spec.name.clone(),
                nq: 0,
                nv: 0,
                njoints: 1,
                names: vec!["universe".to_string()],
                joints: vec![JointType::Prismatic(Axis::X)],
                parents: vec![0],
                joint_placements: vec![Se3::IDENTITY],
                inertias: vec![Inertia::ZERO],
                idx_q: vec![0],
                idx_v: vec![0],
                nqs: vec![0],
                nvs: vec![0],
                subtree_len: Vec::new(),
                subtree_nv: Vec::new(),
                dof_parent: Vec::new(),
                dof_joint: Vec::new(),
                frames: Vec::with_capacity(nfr),
                lower_position_limit: Vec::new(),
                upper_position_limit: Vec::new(),
                velocity_limit: Vec::new(),
                effort_limit: Vec::new(),
                gravity: Motion::new(spec.gravity, Vec3::ZERO),
                joint_axes: vec![Vec3::ZERO],
                unit_norm_slices: Vec::new(),
                placement_unrotated: vec![true],
                inertia_factors: Vec::new(),
                frame_index: HashMap::new(),
                joint_index: HashMap::new(),
            },
        };
        b.add_frame("universe", FrameKind::FixedJoint, 0, Se3::IDENTITY);
        let root_inertia = b.link_inertia.get(root).copied().unwrap_or(Inertia::ZERO);
        let root_joint = match spec.root_joint {
            RootJoint::Fixed => 0,
            RootJoint::FreeFlyer => {
                let id = b.push_joint(
                    "root_joint",
                    JointType::FreeFlyer,
                    0,
                    Se3::IDENTITY,
                    root_inertia,
                    &crate::spec::JointLimits::default(),
                );
                b.add_frame("root_joint", FrameKind::Joint, id, Se3::IDENTITY);
                id
            }
        };
        b.add_frame(root, FrameKind::Body, root_joint, Se3::IDENTITY);
        b.visit(root, root_joint, Se3::IDENTITY)?;
        let mut m = b.m;
        // Every link must have been reached (a cycle leaves some unreachable).
        let reached: std::collections::HashSet<&str> = m
            .frames
            .iter()
            .filter(|f| f.kind == FrameKind::Body)
            .map(|f| f.name.as_str())
            .collect();
        if let Some(l) = spec.links.iter().find(|l| !reached.contains(l.name.as_str())) {
            return Err(ModelError::Cycle { link: l.name.clone() });
        }
        // Each link's inertia is finite, but moving fixed children into their parent body can overflow.
        if let Some(j) = (1..m.njoints).find(|&j| !m.inertias[j].is_finite()) {
            let link = m
                .frames
                .iter()
                .find(|f| f.kind == FrameKind::Body && f.parent_joint == j)
                .map_or_else(|| m.names[j].clone(), |f| f.name.clone());
            return Err(ModelError::InvalidInertia {
                link,
                reason: "the inertia of the link and its fixed children overflows (values too large)".into(),
            });
        }
        // Operational frames.
        for fs in &spec.frames {
            if !fs.link_from_frame.is_finite() {
                return Err(ModelError::InvalidJoint {
                    joint: fs.name.clone(),
                    reason: "non-finite frame placement".into(),
                });
            }
            let Some(lf) = m
                .frames
                .iter()
                .find(|f| f.kind == FrameKind::Body && f.name == fs.link)
            else {
                return Err(ModelError::MissingLink {
                    what: "frame",
                    name: fs.name.clone(),
                    link: fs.link.clone(),
                });
            };
            let (parent, placement) = (lf.parent_joint, lf.joint_from_frame * fs.link_from_frame);
            m.frames.push(Frame {
                name: fs.name.clone(),
                kind: FrameKind::Operational,
                parent_joint: parent,
                joint_from_frame: placement,
            });
        }
        m.njoints = m.joints.len();
        // After the fixed children's inertias are merged into their joints'.
        m.inertia_factors = m.inertias.iter().map(Inertia::rotational_cholesky).collect();
        // Subtree tables (depth-first order: children have larger ids than their parent).
        m.subtree_len = vec![1; m.njoints];
        m.subtree_nv = m.nvs.clone();
        for i in (1..m.njoints).rev() {
            let p = m.parents[i];
            if p != i {
                m.subtree_len[p] += m.subtree_len[i];
                m.subtree_nv[p] += m.subtree_nv[i];
            }
        }
        m.subtree_len[0] = m.njoints;
        m.dof_parent = vec![None; m.nv];
        m.dof_joint = vec![0; m.nv];
        for i in 1..m.njoints {
            let p = m.parents[i];
            let first = m.idx_v[i];
            for k in 0..m.nvs[i] {
                m.dof_joint[first + k] = i;
                m.dof_parent[first + k] = if k > 0 {
                    Some(first + k - 1)
                } else if p == 0 {
                    None
                } else {
                    Some(m.idx_v[p] + m.nvs[p] - 1)
                };
            }
        }
        for (i, f) in m.frames.iter().enumerate() {
            let e = m.frame_index.entry(f.name.clone()).or_insert(i);
            // Prefer a link (Body) frame when a joint and a link share a name.
            if f.kind == FrameKind::Body && m.frames[*e].kind != FrameKind::Body {
                *e = i;
            }
        }
        for (i, n) in m.names.iter().enumerate() {
            m.joint_index.insert(n.clone(), i);
        }
        if m.frames
            .iter()
            .filter(|f| f.kind == FrameKind::Operational)
            .count()
            > 0
        {
            let mut seen = std::collections::HashSet::new();
            for f in m.frames.iter().filter(|f| f.kind == FrameKind::Operational) {
                if !seen.insert(&f.name) || spec.link(&f.name).is_some() || spec.joint(&f.name).is_some() {
                    return Err(ModelError::DuplicateName {
                        what: "frame",
                        name: f.name.clone(),
                    });
                }
            }
        }
        Ok(m)
    }

    /// The frame with this name (a link's frame when a joint and a link share the name).
    pub fn frame_id(&self, name: &str) -> Option<FrameId> {
        self.frame_index.get(name).copied()
    }
    /// The frame with this name and kind.
    pub fn frame_id_of_kind(&self, name: &str, kind: FrameKind) -> Option<FrameId> {
        self.frames.iter().position(|f| f.kind == kind && f.name == name)
    }
    /// The joint with this name (`"universe"` is 0, a free-flyer root is `"root_joint"`).
    pub fn joint_id(&self, name: &str) -> Option<JointId> {
        self.joint_index.get(name).copied()
    }
    /// Total mass (kg).
    pub fn total_mass(&self) -> f64 {
        self.inertias.iter().skip(1).map(|i| i.mass).sum()
    }
    /// True when joint 1 is a free-flyer root.
    pub fn has_free_flyer(&self) -> bool {
        self.njoints > 1 && matches!(self.joints[1], JointType::FreeFlyer)
    }
    /// True when joint `ancestor` is on the path from joint `j` to the root (or `j` itself).
    pub fn is_ancestor(&self, ancestor: JointId, j: JointId) -> bool {
        ancestor <= j && j < ancestor + self.subtree_len[ancestor]
    }
    /// The rotation part of a joint's rest placement (helper for tests and exporters).
    pub fn joint_rest_rotation(&self, j: JointId) -> Mat3 {
        self.joint_placements[j].rotation
    }
}
