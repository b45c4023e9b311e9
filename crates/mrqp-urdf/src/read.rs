//! URDF text -> [`ModelSpec`], following urdfdom and Pinocchio's `buildModel`.
//!
//! Reading happens in two passes over one parse of the text (ADR 0014):
//! 1. [`crate::xml`] checks that the text is well-formed XML and keeps the position of every element and
//!    attribute;
//! 2. `Scan` walks the element tree, checks every URDF element this crate uses (required attributes and
//!    elements, number syntax, finiteness, joint types), applies urdfdom's defaults, records what is
//!    ignored, and builds the [`ModelSpec`]; the spec is then compiled once by [`Model::compile`] to validate
//!    the tree (names, parents, roots, cycles, inertias), and compile errors are given the position of the
//!    element at fault.

use std::collections::{HashMap, HashSet, VecDeque};
use std::path::Path;

use mrqp_dynamics::{
    InertialSpec, JointKind, JointLimits, JointSpec, LinkSpec, Model, ModelError, ModelSpec, RootJoint,
};
use mrqp_spatial::{Mat3, Quat, Se3, Vec3};

use crate::error::{Location, UrdfError};
use crate::xml::{self, Attr, Element, Pos};

/// A URDF document read into a [`ModelSpec`], with the list of what the reader did not use.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfModel {
    /// The links and joints; joints sorted by name so that [`Model::compile`] numbers them as Pinocchio does.
    /// The spec is valid: [`Model::compile`] succeeds on it.
    pub spec: ModelSpec,
    /// The elements and attributes that were read but not used, in document order.
    pub ignored: Vec<Ignored>,
}

/// What kind of URDF content the reader ignored.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum IgnoredKind {
    /// `<visual>` of a link (geometry, material, mesh file names).
    Visual,
    /// `<collision>` of a link.
    Collision,
    /// A top-level `<material>`.
    Material,
    /// A `<transmission>`.
    Transmission,
    /// A `<gazebo>` extension.
    Gazebo,
    /// `<mimic>` of a joint: the joint is loaded as an independent joint (Pinocchio's default).
    Mimic,
    /// `<dynamics>` of a joint (damping, friction).
    Dynamics,
    /// `<safety_controller>` of a joint.
    SafetyController,
    /// `<calibration>` of a joint.
    Calibration,
    /// Any other element, by name (`sensor`, `ros2_control`, unexpanded `xacro:*`, ...).
    Element(String),
    /// An attribute that is not used, as `element@attribute` (`limit@acceleration`; `origin@quat_xyzw` in
    /// documents older than URDF 1.1, as urdfdom).
    Attribute(String),
}

/// One ignored element or attribute.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Ignored {
    /// What was ignored.
    pub kind: IgnoredKind,
    /// Where it was: `link 'name'`, `joint 'name'` or `robot 'name'`.
    pub owner: String,
    /// Line of the element or attribute (1-based).
    pub line: u32,
}

/// URDF version, from `<robot version="M.m">`; a missing or malformed value means 1.0, as urdfdom.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Version(u32, u32);

impl Version {
    fn of(robot: &Element) -> Version {
        robot
            .attr("version")
            .and_then(|a| {
                let (major, minor) = a.value.trim().split_once('.')?;
                Some(Version(major.parse().ok()?, minor.parse().ok()?))
            })
            .unwrap_or(Version(1, 0))
    }
}

fn loc(p: Pos) -> Location {
    Location {
        file: None,
        line: p.line,
        column: p.column,
    }
}

/// Where a link's elements are, for the errors found after the scan.
struct LinkInfo {
    name: String,
    pos: Pos,
    /// Position of `<inertial>`.
    inertial: Option<Pos>,
}

/// Where a joint's elements are, for the errors found after the scan.
struct JointInfo {
    name: String,
    pos: Pos,
    parent_pos: Pos,
    child_pos: Pos,
}

struct Scan {
    version: Version,
    robot_pos: Pos,
    robot_owner: String,
    links: Vec<LinkInfo>,
    joints: Vec<JointInfo>,
    ignored: Vec<Ignored>,
    spec: ModelSpec,
}

fn single<'a>(parent: &'a Element, name: &str, owner: &str) -> Result<Option<&'a Element>, UrdfError> {
    let mut it = parent.children.iter().filter(|c| c.name == name);
    let first = it.next();
    if let Some(second) = it.next() {
        return Err(UrdfError::DuplicateElement {
            at: loc(second.pos),
            element: name.to_string(),
            owner: owner.to_string(),
        });
    }
    Ok(first)
}

fn required<'a>(parent: &'a Element, name: &str, owner: &str) -> Result<&'a Element, UrdfError> {
    single(parent, name, owner)?.ok_or_else(|| UrdfError::MissingElement {
        at: loc(parent.pos),
        element: name.to_string(),
        owner: owner.to_string(),
        detail: None,
    })
}

fn required_attr<'a>(e: &'a Element, name: &str, owner: &str) -> Result<&'a Attr, UrdfError> {
    e.attr(name).ok_or_else(|| UrdfError::MissingAttribute {
        at: loc(e.pos),
        element: e.name.clone(),
        owner: owner.to_string(),
        attribute: name.to_string(),
    })
}

/// Parses `N` finite numbers separated by white space.
fn numbers<const N: usize>(e: &Element, a: &Attr, owner: &str) -> Result<[f64; N], UrdfError> {
    let bad = |reason: String| UrdfError::InvalidNumber {
        at: loc(a.pos),
        element: e.name.clone(),
        attribute: a.name.clone(),
        owner: owner.to_string(),
        value: a.value.clone(),
        reason,
    };
    let mut out = [0.0; N];
    let mut n = 0;
    for tok in a.value.split_whitespace() {
        let x: f64 = tok.parse().map_err(|_| bad(format!("'{tok}' is not a number")))?;
        if !x.is_finite() {
            return Err(bad(format!("'{tok}' is not a finite number")));
        }
        if n < N {
            out[n] = x;
        }
        n += 1;
    }
    if n != N {
        let what = if N == 1 { "one number" } else { "numbers" };
        return Err(bad(format!("expected {N} {what}, found {n}")));
    }
    Ok(out)
}

fn number(e: &Element, a: &Attr, owner: &str) -> Result<f64, UrdfError> {
    numbers::<1>(e, a, owner).map(|[x]| x)
}

impl Scan {
    fn ignore(&mut self, kind: IgnoredKind, owner: &str, pos: Pos) {
        self.ignored.push(Ignored {
            kind,
            owner: owner.to_string(),
            line: pos.line,
        });
    }

    /// Reads `<origin>`: `xyz` (default 0) and the rotation, `Rz(yaw) Ry(pitch) Rx(roll)` from `rpy` (default
    /// 0) or, from URDF 1.1 on, the normalised `quat_xyzw` used as is (as urdfdom).
    fn origin(&mut self, o: &Element, owner: &str) -> Result<Se3, UrdfError> {
        let xyz = o.attr("xyz").map(|a| numbers::<3>(o, a, owner)).transpose()?;
        let rpy = o.attr("rpy").map(|a| numbers::<3>(o, a, owner)).transpose()?;
        let mut quat_rotation = None;
        if let Some(qa) = o.attr("quat_xyzw") {
            if self.version >= Version(1, 1) {
                if rpy.is_some() {
                    return Err(UrdfError::ConflictingAttributes {
                        at: loc(o.pos),
                        element: "origin".into(),
                        owner: owner.to_string(),
                        first: "rpy".into(),
                        second: "quat_xyzw".into(),
                    });
                }
                let q = numbers::<4>(o, qa, owner)?;
                let q = Quat::from_xyzw(&q);
                if q.norm() < 1e-12 {
                    return Err(UrdfError::InvalidNumber {
                        at: loc(qa.pos),
                        element: "origin".into(),
                        attribute: "quat_xyzw".into(),
                        owner: owner.to_string(),
                        value: qa.value.clone(),
                        reason: "a rotation quaternion cannot be zero".into(),
                    });
                }
                quat_rotation = Some(q.normalized().to_rotation());
            } else {
                self.ignore(IgnoredKind::Attribute("origin@quat_xyzw".into()), owner, qa.pos);
            }
        }
        let [roll, pitch, yaw] = rpy.unwrap_or([0.0; 3]);
        let rotation = quat_rotation.unwrap_or_else(|| Mat3::from_rpy(roll, pitch, yaw));
        Ok(Se3::new(rotation, Vec3::from_array(xyz.unwrap_or([0.0; 3]))))
    }

    /// Reads a `<link>`: its name and `<inertial>` (mass, centre of mass = origin `xyz`, tensor rotated into the
    /// link frame, `I_link = R I Rᵀ`).
    fn link(&mut self, l: &Element) -> Result<(), UrdfError> {
        let name = required_attr(l, "name", &self.robot_owner)?.value.clone();
        let owner = format!("link '{name}'");
        let mut inertial = None;
        let mut inertial_pos = None;
        if let Some(i) = single(l, "inertial", &owner)? {
            let origin = match single(i, "origin", &owner)? {
                Some(o) => self.origin(o, &owner)?,
                None => Se3::IDENTITY,
            };
            let mass = required(i, "mass", &owner)?;
            let mass_value = number(mass, required_attr(mass, "value", &owner)?, &owner)?;
            let inertia = required(i, "inertia", &owner)?;
            let mut t = [0.0; 6];
            for (k, key) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"].into_iter().enumerate() {
                t[k] = number(inertia, required_attr(inertia, key, &owner)?, &owner)?;
            }
            let tensor = Mat3::symmetric(t[0], t[1], t[2], t[3], t[4], t[5]);
            let r = origin.rotation;
            inertial = Some(InertialSpec {
                mass: mass_value,
                com: origin.translation,
                inertia: r * tensor * r.transpose(),
            });
            inertial_pos = Some(i.pos);
        }
        for c in &l.children {
            let kind = match c.name.as_str() {
                "inertial" => continue,
                "visual" => IgnoredKind::Visual,
                "collision" => IgnoredKind::Collision,
                other => IgnoredKind::Element(other.to_string()),
            };
            self.ignore(kind, &owner, c.pos);
        }
        self.links.push(LinkInfo {
            name: name.clone(),
            pos: l.pos,
            inertial: inertial_pos,
        });
        self.spec.links.push(LinkSpec { name, inertial });
        Ok(())
    }

    /// Reads a `<joint>`: type, `<origin>`, parent and child links, `<axis>` (default `(1, 0, 0)`,
    /// normalised) and `<limit>`.
    fn joint(&mut self, j: &Element) -> Result<(), UrdfError> {
        let name = required_attr(j, "name", &self.robot_owner)?.value.clone();
        let owner = format!("joint '{name}'");
        let kind = required_attr(j, "type", &owner)?.value.clone();
        match kind.as_str() {
            "revolute" | "continuous" | "prismatic" | "fixed" => {}
            "floating" | "planar" => {
                return Err(UrdfError::UnsupportedJointType {
                    at: loc(j.pos),
                    joint: name,
                    kind,
                });
            }
            _ => {
                return Err(UrdfError::UnknownJointType {
                    at: loc(j.pos),
                    joint: name,
                    kind,
                });
            }
        }
        let parent_from_joint = match single(j, "origin", &owner)? {
            Some(o) => self.origin(o, &owner)?,
            None => Se3::IDENTITY,
        };
        let link_ref = |role: &str| -> Result<(String, Pos), UrdfError> {
            let e = required(j, role, &owner)?;
            let link = required_attr(e, "link", &owner)?.value.clone();
            Ok((link, e.pos))
        };
        let (parent, parent_pos) = link_ref("parent")?;
        let (child, child_pos) = link_ref("child")?;
        let axis = match single(j, "axis", &owner)? {
            Some(a) => Vec3::from_array(numbers::<3>(a, required_attr(a, "xyz", &owner)?, &owner)?),
            None => Vec3::X,
        };
        // A zero axis is left as is: `Model::compile` rejects it, naming the joint.
        let axis = if axis.norm() > 0.0 {
            axis.normalized()
        } else {
            axis
        };
        let bounded = matches!(kind.as_str(), "revolute" | "prismatic");
        let limits = match single(j, "limit", &owner)? {
            Some(l) => Some(self.limit(l, &owner, bounded)?),
            None if bounded => {
                return Err(UrdfError::MissingElement {
                    at: loc(j.pos),
                    element: "limit".into(),
                    owner,
                    detail: Some(format!("a {kind} joint must have limits")),
                });
            }
            None => None,
        };
        let (kind, limits) = match (kind.as_str(), limits) {
            ("revolute", Some(l)) => (JointKind::Revolute { axis }, l),
            ("prismatic", Some(l)) => (JointKind::Prismatic { axis }, l),
            // A continuous joint keeps only the effort and velocity of its `<limit>` (Pinocchio's reading).
            ("continuous", l) => {
                let mut limits = JointLimits::default();
                if let Some(l) = l {
                    limits.velocity = l.velocity;
                    limits.effort = l.effort;
                }
                (JointKind::Continuous { axis }, limits)
            }
            _ => (JointKind::Fixed, JointLimits::default()),
        };
        for c in &j.children {
            let kind = match c.name.as_str() {
                "origin" | "parent" | "child" | "axis" | "limit" => continue,
                "mimic" => IgnoredKind::Mimic,
                "dynamics" => IgnoredKind::Dynamics,
                "safety_controller" => IgnoredKind::SafetyController,
                "calibration" => IgnoredKind::Calibration,
                other => IgnoredKind::Element(other.to_string()),
            };
            self.ignore(kind, &owner, c.pos);
        }
        self.joints.push(JointInfo {
            name: name.clone(),
            pos: j.pos,
            parent_pos,
            child_pos,
        });
        self.spec.joints.push(JointSpec {
            name,
            kind,
            parent,
            child,
            parent_from_joint,
            limits,
        });
        Ok(())
    }

    /// Checks `<limit>` and resolves urdfdom's defaults: before URDF 1.2, `effort` and `velocity` are
    /// required and `lower`, `upper` default to 0; from 1.2 on, revolute and prismatic joints need `lower` and
    /// `upper`, omitted values mean no limit. Negative effort or velocity limits are errors in every version
    /// (urdfdom: from 1.2 on).
    fn limit(&mut self, l: &Element, owner: &str, bounded: bool) -> Result<JointLimits, UrdfError> {
        let v12 = self.version >= Version(1, 2);
        let mut vals = [0.0; 4];
        for (k, key) in ["lower", "upper", "effort", "velocity"].into_iter().enumerate() {
            vals[k] = match l.attr(key) {
                Some(a) => {
                    let x = number(l, a, owner)?;
                    // urdfdom checks this from URDF 1.2 on; before, a negative effort or velocity would
                    // give the joint empty bounds (|τ| ≤ −2), so it is refused in every version.
                    if k >= 2 && x < 0.0 {
                        return Err(UrdfError::InvalidNumber {
                            at: loc(a.pos),
                            element: "limit".into(),
                            attribute: key.into(),
                            owner: owner.to_string(),
                            value: a.value.clone(),
                            reason: "an effort or velocity limit cannot be negative".into(),
                        });
                    }
                    x
                }
                None => match (v12, k) {
                    (false, 0 | 1) => 0.0,
                    (true, 0 | 1) if !bounded => {
                        if k == 0 {
                            f64::NEG_INFINITY
                        } else {
                            f64::INFINITY
                        }
                    }
                    (true, 2 | 3) => f64::INFINITY,
                    _ => {
                        return Err(UrdfError::MissingAttribute {
                            at: loc(l.pos),
                            element: "limit".into(),
                            owner: owner.to_string(),
                            attribute: key.into(),
                        });
                    }
                },
            };
        }
        for key in ["acceleration", "deceleration", "jerk"] {
            if let Some(a) = l.attr(key) {
                self.ignore(IgnoredKind::Attribute(format!("limit@{key}")), owner, a.pos);
            }
        }
        let [lower, upper, effort, velocity] = vals;
        Ok(JointLimits {
            lower,
            upper,
            velocity,
            effort,
        })
    }

    /// Scans the document into a spec (joints in document order) and the positions of its elements.
    fn run(robot: &Element, root: RootJoint) -> Result<Scan, UrdfError> {
        if robot.name != "robot" {
            return Err(UrdfError::NotARobot {
                at: loc(robot.pos),
                found: robot.name.clone(),
            });
        }
        let name = required_attr(robot, "name", "the document")?.value.clone();
        let mut spec = ModelSpec::new(name.clone());
        spec.root_joint = root;
        let mut scan = Scan {
            version: Version::of(robot),
            robot_pos: robot.pos,
            robot_owner: format!("robot '{name}'"),
            links: Vec::new(),
            joints: Vec::new(),
            ignored: Vec::new(),
            spec,
        };
        let owner = scan.robot_owner.clone();
        for c in &robot.children {
            let kind = match c.name.as_str() {
                "link" => {
                    scan.link(c)?;
                    continue;
                }
                "joint" => {
                    scan.joint(c)?;
                    continue;
                }
                "material" => IgnoredKind::Material,
                "transmission" => IgnoredKind::Transmission,
                "gazebo" => IgnoredKind::Gazebo,
                other => IgnoredKind::Element(other.to_string()),
            };
            scan.ignore(kind, &owner, c.pos);
        }
        Ok(scan)
    }

    /// The position of the element a model error is about.
    fn locate(&self, e: &ModelError) -> Option<Pos> {
        let link = |n: &str| self.links.iter().find(|l| l.name == n);
        let joint = |n: &str| self.joints.iter().find(|j| j.name == n);
        match e {
            ModelError::Empty { .. } => Some(self.robot_pos),
            // No parentless link: every link is on a cycle; otherwise point at the second root.
            ModelError::RootCount { found } => match found.get(1) {
                Some(n) => link(n).map(|l| l.pos),
                None => Some(self.robot_pos),
            },
            ModelError::DuplicateName { what, name } => {
                if *what == "link" {
                    self.links
                        .iter()
                        .filter(|l| &l.name == name)
                        .nth(1)
                        .map(|l| l.pos)
                } else {
                    let mut it = self.joints.iter().filter(|j| &j.name == name);
                    let first = it.next();
                    it.next().or(first).map(|j| j.pos)
                }
            }
            ModelError::MissingLink { what, name, .. } => joint(name).map(|j| {
                if what.ends_with("parent") {
                    j.parent_pos
                } else {
                    j.child_pos
                }
            }),
            ModelError::MultipleParents { second, .. } => joint(second).map(|j| j.pos),
            ModelError::Cycle { link: l } => link(l).map(|l| l.pos),
            ModelError::InvalidInertia { link: l, .. } => link(l).map(|l| l.inertial.unwrap_or(l.pos)),
            ModelError::InvalidJoint { joint: j, .. } => joint(j).map(|j| j.pos),
            _ => None,
        }
    }
}

/// The longest chain of joints from the root that the reader accepts.
///
/// [`Model::compile`] visits the tree recursively; this bound keeps that recursion far from the stack size
/// of any thread (real robots are a few tens of joints deep).
pub const MAX_TREE_DEPTH: usize = 256;

/// The first link found more than [`MAX_TREE_DEPTH`] joints from a parentless link (breadth-first; links on
/// cycles are not reached, and are left to [`Model::compile`], which reports them).
pub(crate) fn too_deep(spec: &ModelSpec) -> Option<&str> {
    let mut children: HashMap<&str, Vec<&str>> = HashMap::new();
    let mut has_parent = HashSet::new();
    for j in &spec.joints {
        children
            .entry(j.parent.as_str())
            .or_default()
            .push(j.child.as_str());
        has_parent.insert(j.child.as_str());
    }
    let mut queue: VecDeque<(&str, usize)> = spec
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|n| !has_parent.contains(n))
        .map(|n| (n, 0))
        .collect();
    let mut seen: HashSet<&str> = queue.iter().map(|(n, _)| *n).collect();
    while let Some((link, depth)) = queue.pop_front() {
        if depth > MAX_TREE_DEPTH {
            return Some(link);
        }
        for &c in children.get(link).map_or(&[][..], Vec::as_slice) {
            if seen.insert(c) {
                queue.push_back((c, depth + 1));
            }
        }
    }
    None
}

/// Reads a URDF document from a string. No IO: mesh file names (`package://...`) are never resolved.
///
/// The root link is attached to the world by `root` (a free-flyer named `root_joint`, as
/// `pinocchio.buildModelFromUrdf(path, pinocchio.JointModelFreeFlyer())`, or fixed). The returned spec is
/// valid ([`Model::compile`] succeeds) and compiles to the joint order, `nq`, `nv`, placements, inertias and
/// limits Pinocchio builds from the same file.
///
/// # Errors
///
/// Every [`UrdfError`] variant except `Io` and `Unrepresentable`; each gives the line and column of the
/// offending element and names the link or joint.
pub fn parse_str(xml: &str, root: RootJoint) -> Result<UrdfModel, UrdfError> {
    let doc = xml::parse(xml).map_err(|e| UrdfError::Xml {
        at: loc(e.pos),
        message: e.message,
    })?;
    let mut scan = Scan::run(&doc, root)?;
    let mut spec = std::mem::replace(&mut scan.spec, ModelSpec::new(String::new()));
    crate::sort_joints_by_name(&mut spec);
    if let Some(link) = too_deep(&spec) {
        let pos = scan
            .links
            .iter()
            .find(|l| l.name == link)
            .map_or(scan.robot_pos, |l| l.pos);
        return Err(UrdfError::TooDeep {
            at: loc(pos),
            link: link.to_string(),
            limit: MAX_TREE_DEPTH,
        });
    }
    if let Err(source) = Model::compile(&spec) {
        let at = scan.locate(&source).map(loc);
        return Err(UrdfError::Model { at, source });
    }
    Ok(UrdfModel {
        spec,
        ignored: scan.ignored,
    })
}

/// Reads a URDF file: [`parse_str`] on its contents, with the file's path in every error location.
///
/// # Errors
///
/// [`UrdfError::Io`] (with the path) when the file cannot be read; otherwise as [`parse_str`].
pub fn load_file(path: impl AsRef<Path>, root: RootJoint) -> Result<UrdfModel, UrdfError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| UrdfError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_str(&text, root).map_err(|e| e.in_file(path))
}
