//! The skeleton map: a generic BVH humanoid (CMU's, Mixamo's, a game-engine or Blender rig, Y-up or Z-up, any
//! length unit) onto MVN's 23 segments, so that any such recording drives the generated MVN human.
//!
//! # 1. Joint names
//!
//! A joint name is normalised before matching: a namespace prefix up to the last `:` (Mixamo's
//! `mixamorig:`) or a leading `mixamorig_` is dropped, the side is taken out (`Left`/`Right` anywhere, a
//! `_l`/`.l`/`_r`/`.r` suffix, an `l_`/`r_` prefix, or CMU's single leading `l`/`r` when the rest is a known
//! word: `lfemur`, `rhumerus`), and separators (`_ . - space`) are removed. The words, per MVN segment:
//!
//! | MVN segment | words (after normalising) | from |
//! |---|---|---|
//! | UpperLeg | `upleg upperleg thigh femur hip` | Mixamo/CMU BVH `LeftUpLeg`; CMU ASF `lfemur`; UE/Blender `thigh_l`; MVN BVH `LeftHip` |
//! | LowerLeg | `leg lowerleg shin calf knee tibia shank` | `LeftLeg`; `ltibia`; `calf_l`; `LeftKnee` |
//! | Foot | `foot ankle` | `LeftFoot`; `lfoot`; `foot_l`; `LeftAnkle` |
//! | Toe | `toebase toe toes ball` | `LeftToeBase`; `ltoes`; `ball_l`; `LeftToe` |
//! | Shoulder (clavicle) | `clavicle collar shoulder` (when its child is the upper arm) | `LeftShoulder`; `lclavicle`; `clavicle_l`; `LeftCollar` |
//! | UpperArm | `arm upperarm humerus uparm`, else `shoulder` | `LeftArm`; `lhumerus`; `upperarm_l`; MVN BVH `LeftShoulder` |
//! | ForeArm | `forearm lowerarm elbow radius loarm` | `LeftForeArm`; `lradius`; `lowerarm_l`; `LeftElbow` |
//! | Hand | `hand wrist` | `LeftHand`; `lwrist`; `hand_l`; `LeftWrist` |
//! | Head | `head` (unsided) | every convention |
//!
//! Sources of the names: the CMU Graphics Lab Motion Capture Database's ASF skeletons (`root, lhipjoint,
//! lfemur, ltibia, lfoot, ltoes, lowerback, upperback, thorax, lowerneck, upperneck, head, lclavicle, lhumerus,
//! lradius, lwrist, lhand, lfingers, lthumb`, mocap.cs.cmu.edu) and their BVH conversion (`Hips, LHipJoint,
//! LeftUpLeg, LeftLeg, LeftFoot, LeftToeBase, LowerBack, Spine, Spine1, Neck, Neck1, Head, LeftShoulder, LeftArm,
//! LeftForeArm, LeftHand, LeftFingerBase, LThumb`, B. Hahne's "cgspeed" release, 2008); Adobe Mixamo's rig
//! (`mixamorig:Hips, Spine, Spine1, Spine2, Neck, Head, HeadTop_End, LeftShoulder, LeftArm, LeftForeArm,
//! LeftHand, LeftUpLeg, LeftLeg, LeftFoot, LeftToeBase, LeftToe_End`); Unreal Engine's mannequin (`pelvis,
//! spine_01, neck_01, head, clavicle_l, upperarm_l, lowerarm_l, hand_l, thigh_l, calf_l, foot_l, ball_l`);
//! MVN's export (reference §1.9 of `human-and-mocap.md`). The limbs are found chain by chain: the upper leg
//! is the first sided joint with an upper-leg word, the lower leg its first descendant with a lower-leg word,
//! and so on down to the toe; the arm likewise from the upper arm, whose parent is the clavicle when named so.
//!
//! The axial segments are found by the tree, not by name: the **Pelvis** is the lowest common ancestor of
//! the two upper legs and the chest, the **chest** (MVN's T8) the lowest common ancestor of the two upper arms
//! and the head, the **spine** the joints from the pelvis to the chest, the **neck** the first joint from the
//! chest towards the head.
//!
//! A skeleton without both legs (upper leg, lower leg, foot), both arms (upper arm, forearm, hand) or a head
//! is refused, naming the MVN segments it lacks.
//!
//! # 2. Unmapped segments (interpolated)
//!
//! * **L5, L3, T12** (and T8 when the spine has fewer joints): MVN's origins are put at 1/4, 1/2 and 3/4 of the
//!   rest-pose length of the spine polyline from the pelvis to the chest. Their orientations are interpolated
//!   along that polyline: the BVH spine joints `J0` (pelvis) .. `Jk` (chest) at arc fractions `a0 = 0 .. ak =
//!   1`; a segment at fraction `f` with `ai <= f <= ai+1` gets `slerp(R_Ji, R_Ji+1, (f - ai)/(ai+1 - ai))`. The
//!   bend of the spine is thus spread over MVN's four joints as the recording's joints spread it; with a single
//!   spine joint it is split evenly (1/4 each).
//! * **Neck** without a neck joint: origin half way from the chest to the head, orientation `slerp(T8, Head,
//!   1/2)`.
//! * **Shoulder** (clavicle) without a clavicle joint: rigid with the chest; origin at the upper arm's height,
//!   15 % of the way from the midline to the shoulder joint.
//! * **Toe** without a toe joint: rigid with the foot; origin 70 % of the way from the ankle to the foot's tip
//!   (its end site or child), or, without a tip, 0.7 × 0.152 H forward and 0.039 H down from the ankle (foot
//!   length 0.152 H and ankle height 0.039 H, Drillis & Contini via Winter, reference §3.3).
//!
//! # 3. Axes, unit, rest pose
//!
//! All of this is decided from the rest pose (every channel zero, where BVH puts every joint frame parallel to
//! the file's axes):
//!
//! * **Up** is the file axis nearest to the pelvis -> head direction; it must be +Y or +Z and within 35° of
//!   it (else: declare it, [`SkeletonOptions::up`]). A declared axis more than 45° from the pelvis -> head
//!   direction is refused (a wrong declaration would otherwise lay the person on the floor).
//! * **Left** is the right-to-left upper-leg vector made perpendicular to up; forward = left × up. So the
//!   MVN world is `x` forward, `y` left, `z` up in the rest pose, whatever way the file's character faces.
//! * **Unit**: the stature in file units (below) times each of m, cm, mm, inch and CMU's ASF unit (`length
//!   0.45` of an inch: 1/0.45 in = 0.05644 m) — the unit whose stature falls in [1.0, 2.3] m, nearest to 1.70
//!   m, is taken (else: declare it, [`SkeletonOptions::length_unit_m`]).
//! * **Stature**: the rest-pose height from the lowest foot point (toe tip, toe, foot joint or end site) to the
//!   top of the head (the head's child or end site); without a head top the head joint is taken at 0.87 H (chin
//!   height 0.870 H, reference §3.3), and when the lowest foot point is the ankle it is at 0.039 H.
//! * **Rest-pose calibration**: each mapped segment gets a constant offset so that the rest pose maps to MVN's
//!   identity pose up to the limbs' own directions: `Q_s(t) = C R_j(t) Cᵀ B_s`, with `C` the file -> MVN axes
//!   above, `R_j(t)` the BVH joint's global rotation and `B_s` the segment's rest orientation in MVN's world:
//!   the identity for the pelvis, spine, neck, head and clavicles (the rest pose stands upright); for the upper
//!   arm and forearm the smallest rotation taking MVN's identity direction (the right arm along −y, the left
//!   along +y) onto the rest-pose bone, and for the upper and lower leg the smallest rotation from −z onto it;
//!   the hand takes its forearm's, the foot and toe their lower leg's. A bone within
//!   [`CALIBRATION_THRESHOLD_DEG`] (10°) of MVN's direction is taken as MVN's identity (rigs' T-poses, and
//!   MVN's own identity pose, have bones a few degrees off the axes: MVN's knee sits 0.007° in front of the
//!   hip, reference §1.3), so a T-pose rest maps to the identity exactly. So an A-pose rest (arms 40° down) is an
//!   MVN pose with the shoulders adducted by 40°, not a second identity, and the joint angles come out as MVN
//!   defines them.
//!
//! The subject's segment points are the rest-pose joint centres in the calibrated segment frames,
//! `B_pᵀ (o_c − o_p)`, plus `pTopOfHead` and `pRightToe`/`pLeftToe`; the generated human takes its segment
//! lengths from them ([`crate::retarget::params_for_subject`]). Segment positions are forward kinematics of
//! these points from the pelvis, so the mapped clip is exactly a pose sequence of that subject.

use crate::bvh::BvhSkeleton;
use crate::clip::{Clip, ClipHeader, Frame, IsbOffsetSource, Joint, Point, Segment, SegmentPoint, Subject};
use crate::error::{Location, MocapError};
use crate::mvn;
use mrqp_spatial::{Mat3, Quat, Vec3};
use std::path::Path;

/// `x_reader = P x_bvh`: the fixed axes change the BVH reader applies ([`crate::bvh`]).
const P_BVH_TO_MVN: Mat3 = Mat3::from_rows([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);

/// Candidate length units (m per unit) with their names, tried in this order.
pub const LENGTH_UNITS: [(&str, f64); 5] = [
    ("m", 1.0),
    ("cm", 0.01),
    ("mm", 0.001),
    ("inch", 0.0254),
    // CMU's ASF files declare `:units length 0.45`: one unit is 1/0.45 inch.
    ("CMU ASF unit (1/0.45 inch)", 0.0254 / 0.45),
];

/// Statures (m) a detected length unit must give.
pub const STATURE_RANGE_M: (f64, f64) = (1.0, 2.3);

/// Head joint (skull base) height as a fraction of stature (chin 0.870 H, Drillis & Contini via Winter,
/// reference §3.3).
const HEAD_JOINT_FRACTION: f64 = 0.87;
/// Ankle height as a fraction of stature (same source).
const ANKLE_FRACTION: f64 = 0.039;
/// Foot length as a fraction of stature (same source).
const FOOT_FRACTION: f64 = 0.152;

/// A file's up axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UpAxis {
    /// +Y up (BVH's usual convention: MVN's export, CMU, Mixamo).
    Y,
    /// +Z up (Blender and some game-engine exports).
    Z,
}

impl UpAxis {
    fn vector(self) -> Vec3 {
        match self {
            UpAxis::Y => Vec3::Y,
            UpAxis::Z => Vec3::Z,
        }
    }
    /// `"Y"` or `"Z"`.
    pub fn name(self) -> &'static str {
        match self {
            UpAxis::Y => "Y",
            UpAxis::Z => "Z",
        }
    }
}

impl UpAxis {
    /// `y` or `z` (either case); `None` for anything else.
    pub fn parse(s: &str) -> Option<UpAxis> {
        match s {
            "y" | "Y" => Some(UpAxis::Y),
            "z" | "Z" => Some(UpAxis::Z),
            _ => None,
        }
    }
}

/// The length units a BVH take may be declared in (`--mocap-unit`), with their size in metres: the SI
/// ones, the international inch and foot (exactly 0.0254 m and 0.3048 m since 1959), and CMU's ASF unit
/// (`:units length 0.45`: 1/0.45 inch).
pub const UNIT_NAMES: [(&str, f64); 7] = [
    ("m", 1.0),
    ("dm", 0.1),
    ("cm", 0.01),
    ("mm", 0.001),
    ("inch", 0.0254),
    ("ft", 0.3048),
    ("cmu", 0.0254 / 0.45),
];

/// Metres per `name` ([`UNIT_NAMES`]; `in` and `foot` also accepted); `None` for an unknown unit.
pub fn length_unit_m(name: &str) -> Option<f64> {
    let name = match name {
        "in" => "inch",
        "foot" | "feet" => "ft",
        other => other,
    };
    UNIT_NAMES.iter().find(|(n, _)| *n == name).map(|(_, m)| *m)
}

/// Overrides of what the skeleton map detects.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SkeletonOptions {
    /// The file's up axis; `None`: detected from the rest pose.
    pub up: Option<UpAxis>,
    /// Metres per file length unit; `None`: detected from the stature (MVN's export: 0.01).
    pub length_unit_m: Option<f64>,
}

/// Which naming convention the joint names follow (informational: matching uses every table at once).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Convention {
    /// CMU's ASF names or their BVH conversion.
    Cmu,
    /// Adobe Mixamo (`mixamorig:`).
    Mixamo,
    /// Anything else, matched by synonyms.
    Generic,
}

/// How one MVN segment is obtained from the BVH skeleton.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SegmentSource {
    /// The BVH joint with this index.
    Joint(usize),
    /// Interpolated along the spine at this arc fraction (L5, L3, T12; see the module docs).
    Spine(f64),
    /// Half way between T8 and the head (no neck joint).
    NeckBetween,
    /// Rigid with the BVH joint of this index (a clavicle on the chest, a toe on the foot).
    Rigid(usize),
}

/// The skeleton map of one BVH hierarchy: what each MVN segment comes from, the axes, unit and stature.
#[derive(Clone, Debug, PartialEq)]
pub struct SkeletonMap {
    /// The naming convention recognised.
    pub convention: Convention,
    /// For each MVN segment (MVN order), where it comes from.
    pub sources: [SegmentSource; mvn::SEGMENT_COUNT],
    /// The BVH spine joints from the pelvis to the chest, with their rest-pose arc fractions.
    pub spine: Vec<(usize, f64)>,
    /// The file's up axis (detected or declared).
    pub up: UpAxis,
    /// Metres per file unit (detected or declared).
    pub length_unit_m: f64,
    /// The rest pose's stature (m).
    pub stature_m: f64,
    /// File axes -> MVN world (rows: forward, left, up in file coordinates).
    pub axes: Mat3,
    /// Rest orientation of each MVN segment in MVN's world (`B_s`).
    pub rest: [Mat3; mvn::SEGMENT_COUNT],
    /// The MVN subject (23 segments, 22 joints) with the skeleton's geometry (m).
    pub subject: Subject,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Side {
    Left,
    Right,
}

/// Every word of the tables (for CMU's one-letter side prefix).
const SIDED_WORDS: [&str; 31] = [
    "upleg", "upperleg", "thigh", "femur", "hip", "leg", "lowerleg", "shin", "calf", "knee", "tibia",
    "shank", "foot", "ankle", "toebase", "toe", "toes", "ball", "clavicle", "collar", "shoulder", "arm",
    "upperarm", "humerus", "uparm", "forearm", "lowerarm", "elbow", "radius", "hand", "wrist",
];
const UPPER_LEG: [&str; 5] = ["upleg", "upperleg", "thigh", "femur", "hip"];
const LOWER_LEG: [&str; 7] = ["leg", "lowerleg", "shin", "calf", "knee", "tibia", "shank"];
const FOOT: [&str; 2] = ["foot", "ankle"];
const TOE: [&str; 4] = ["toebase", "toe", "toes", "ball"];
const CLAVICLE: [&str; 3] = ["clavicle", "collar", "shoulder"];
const UPPER_ARM: [&str; 4] = ["arm", "upperarm", "humerus", "uparm"];
const FORE_ARM: [&str; 5] = ["forearm", "lowerarm", "elbow", "radius", "loarm"];
const HAND: [&str; 2] = ["hand", "wrist"];

/// A joint name's side and normalised word (see the module docs).
fn normalise(name: &str) -> (Option<Side>, String) {
    let base = name.rsplit(':').next().unwrap_or(name);
    let lower = base.to_ascii_lowercase();
    let mut s = lower.strip_prefix("mixamorig_").unwrap_or(&lower).to_string();
    let mut side = None;
    for (word, sd) in [("left", Side::Left), ("right", Side::Right)] {
        if let Some(i) = s.find(word) {
            s.replace_range(i..i + word.len(), "");
            side = Some(sd);
            break;
        }
    }
    if side.is_none() {
        for (suffix, sd) in [
            ("_l", Side::Left),
            (".l", Side::Left),
            (" l", Side::Left),
            ("-l", Side::Left),
            ("_r", Side::Right),
            (".r", Side::Right),
            (" r", Side::Right),
            ("-r", Side::Right),
        ] {
            if let Some(rest) = s.strip_suffix(suffix) {
                s = rest.to_string();
                side = Some(sd);
                break;
            }
        }
    }
    if side.is_none() {
        for (prefix, sd) in [("l_", Side::Left), ("r_", Side::Right)] {
            if let Some(rest) = s.strip_prefix(prefix) {
                s = rest.to_string();
                side = Some(sd);
                break;
            }
        }
    }
    let word: String = s
        .chars()
        .filter(|c| !matches!(c, '_' | '.' | '-' | ' '))
        .collect();
    if side.is_none() {
        for (c, sd) in [('l', Side::Left), ('r', Side::Right)] {
            if let Some(rest) = word.strip_prefix(c)
                && (SIDED_WORDS.contains(&rest) || rest == "hipjoint")
            {
                return (Some(sd), rest.to_string());
            }
        }
    }
    (side, word)
}

fn format_error(file: &Path, problem: String) -> MocapError {
    MocapError::Format {
        file: file.to_path_buf(),
        at: Location::default(),
        problem,
    }
}

/// The smallest rotation taking unit `u` onto unit `v`.
fn min_rotation(u: Vec3, v: Vec3) -> Mat3 {
    let (u, v) = (u.normalized(), v.normalized());
    let c = u.cross(v);
    let s = c.norm();
    let d = u.dot(v);
    if s < 1e-12 {
        if d > 0.0 {
            return Mat3::IDENTITY;
        }
        let perp = if u.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
        return Mat3::from_axis_angle(u.cross(perp).normalized(), std::f64::consts::PI);
    }
    Mat3::from_axis_angle(c * (1.0 / s), s.atan2(d))
}

/// Bones within this angle (degrees) of MVN's identity direction are taken as in MVN's identity pose.
pub const CALIBRATION_THRESHOLD_DEG: f64 = 10.0;

/// A limb's rest orientation: the identity when its rest bone `d` is within [`CALIBRATION_THRESHOLD_DEG`] of
/// MVN's identity direction `canon`, else the smallest rotation from `canon` onto `d`.
fn calibration(canon: Vec3, d: Vec3) -> Mat3 {
    let c = canon.normalized().dot(d.normalized()).clamp(-1.0, 1.0);
    if c.acos().to_degrees() < CALIBRATION_THRESHOLD_DEG {
        Mat3::IDENTITY
    } else {
        min_rotation(canon, d)
    }
}

/// Spherical interpolation from `a` (t = 0) to `b` (t = 1), the shorter way.
pub fn slerp(a: Quat, b: Quat, t: f64) -> Quat {
    let mut d = a.dot(&b);
    let b = if d < 0.0 {
        d = -d;
        Quat::new(-b.x, -b.y, -b.z, -b.w)
    } else {
        b
    };
    let (wa, wb) = if d > 1.0 - 1e-12 {
        (1.0 - t, t)
    } else {
        let th = d.min(1.0).acos();
        let s = th.sin();
        (((1.0 - t) * th).sin() / s, (t * th).sin() / s)
    };
    Quat::new(
        wa * a.x + wb * b.x,
        wa * a.y + wb * b.y,
        wa * a.z + wb * b.z,
        wa * a.w + wb * b.w,
    )
    .normalized()
}

struct Tree<'a> {
    sk: &'a BvhSkeleton,
    children: Vec<Vec<usize>>,
    words: Vec<(Option<Side>, String)>,
}

impl Tree<'_> {
    /// The first joint below `j` (breadth first, file order) whose word is in `set`.
    fn descendant(&self, j: usize, set: &[&str]) -> Option<usize> {
        let mut queue: std::collections::VecDeque<usize> = self.children[j].iter().copied().collect();
        while let Some(k) = queue.pop_front() {
            if set.contains(&self.words[k].1.as_str()) {
                return Some(k);
            }
            queue.extend(self.children[k].iter().copied());
        }
        None
    }
    fn ancestors(&self, mut j: usize) -> Vec<usize> {
        let mut out = vec![j];
        while let Some(p) = self.sk.joints[j].parent {
            out.push(p);
            j = p;
        }
        out
    }
    fn lca(&self, joints: &[usize]) -> Option<usize> {
        let first = self.ancestors(*joints.first()?);
        first
            .into_iter()
            .find(|a| joints[1..].iter().all(|&j| self.ancestors(j).contains(a)))
    }
    /// The joints from `from` (exclusive) down to `to` (inclusive); `None` when `to` is not below `from`.
    fn path(&self, from: usize, to: usize) -> Option<Vec<usize>> {
        let mut up = self.ancestors(to);
        let k = up.iter().position(|&a| a == from)?;
        up.truncate(k);
        up.reverse();
        Some(up)
    }
}

#[derive(Default, Clone, Copy)]
struct Limb {
    root: Option<usize>,
    mid: Option<usize>,
    end: Option<usize>,
    extra: Option<usize>,
}

/// Builds the skeleton map of a hierarchy (see the module docs). `file` names the file in errors.
///
/// Errors ([`MocapError::Format`]): missing limbs or head (naming the MVN segments), an up axis that cannot be
/// told or contradicts the declared one, an undetectable length unit, a rest pose too small or degenerate.
pub fn map_skeleton(
    file: &Path,
    sk: &BvhSkeleton,
    opts: &SkeletonOptions,
) -> Result<SkeletonMap, MocapError> {
    let n = sk.joints.len();
    let mut children = vec![Vec::new(); n];
    for (i, j) in sk.joints.iter().enumerate() {
        if let Some(p) = j.parent {
            children[p].push(i);
        }
    }
    let words: Vec<_> = sk.joints.iter().map(|j| normalise(&j.name)).collect();
    let tree = Tree { sk, children, words };
    let convention = if sk
        .joints
        .iter()
        .any(|j| j.name.to_ascii_lowercase().starts_with("mixamorig"))
    {
        Convention::Mixamo
    } else if tree
        .words
        .iter()
        .any(|(_, w)| w == "hipjoint" || w == "femur" || w == "humerus")
    {
        Convention::Cmu
    } else {
        Convention::Generic
    };
    let sided = |side: Side, set: &[&str]| {
        (0..n).find(|&j| tree.words[j].0 == Some(side) && set.contains(&tree.words[j].1.as_str()))
    };
    let mut legs = [Limb::default(); 2];
    let mut arms = [Limb::default(); 2];
    let mut clavicles = [None; 2];
    for (k, side) in [Side::Right, Side::Left].into_iter().enumerate() {
        let ul = sided(side, &UPPER_LEG);
        let ll = ul.and_then(|j| tree.descendant(j, &LOWER_LEG));
        let ft = ll.and_then(|j| tree.descendant(j, &FOOT));
        let toe = ft.and_then(|j| tree.descendant(j, &TOE));
        legs[k] = Limb {
            root: ul,
            mid: ll,
            end: ft,
            extra: toe,
        };
        let mut ua = sided(side, &UPPER_ARM);
        if ua.is_none() {
            ua = (0..n).find(|&j| {
                tree.words[j] == (Some(side), "shoulder".to_string())
                    && tree.descendant(j, &FORE_ARM).is_some()
            });
        }
        let fa = ua.and_then(|j| tree.descendant(j, &FORE_ARM));
        let hd = fa.and_then(|j| tree.descendant(j, &HAND));
        arms[k] = Limb {
            root: ua,
            mid: fa,
            end: hd,
            extra: None,
        };
        clavicles[k] = ua
            .and_then(|j| sk.joints[j].parent)
            .filter(|&p| tree.words[p].0 == Some(side) && CLAVICLE.contains(&tree.words[p].1.as_str()));
    }
    let head = (0..n).find(|&j| tree.words[j].0.is_none() && tree.words[j].1 == "head");
    // Missing segments, named.
    let mut missing = Vec::new();
    for (k, side) in ["Right", "Left"].into_iter().enumerate() {
        let l = legs[k];
        if l.root.is_none() || l.mid.is_none() || l.end.is_none() {
            let from = if l.root.is_none() {
                0
            } else if l.mid.is_none() {
                1
            } else {
                2
            };
            for part in &["UpperLeg", "LowerLeg", "Foot", "Toe"][from..] {
                missing.push(format!("{side}{part}"));
            }
        }
        let a = arms[k];
        if a.root.is_none() || a.mid.is_none() || a.end.is_none() {
            let from = if a.root.is_none() {
                0
            } else if a.mid.is_none() {
                1
            } else {
                2
            };
            for part in &["UpperArm", "ForeArm", "Hand"][from..] {
                missing.push(format!("{side}{part}"));
            }
        }
    }
    if head.is_none() {
        missing.push("Head".to_string());
    }
    if !missing.is_empty() {
        return Err(format_error(
            file,
            format!(
                "the BVH skeleton has no joint for the MVN segments {} (looked for names like LeftUpLeg, \
                 lfemur, thigh_l; LeftLeg, ltibia, calf_l; LeftFoot; LeftArm, lhumerus, upperarm_l; \
                 LeftForeArm, lradius, lowerarm_l; LeftHand, lwrist, hand_l; Head); the take needs a full \
                 body: rename the joints or give a full-body recording",
                missing.join(", ")
            ),
        ));
    }
    // All present from here on.
    let j = |o: Option<usize>| o.unwrap_or(0);
    let (head, ua_r, ua_l) = (j(head), j(arms[0].root), j(arms[1].root));
    let (ul_r, ul_l) = (j(legs[0].root), j(legs[1].root));
    let chest = tree
        .lca(&[ua_r, ua_l, head])
        .ok_or_else(|| format_error(file, "the arms and the head share no ancestor".to_string()))?;
    let pelvis = tree
        .lca(&[ul_r, ul_l, chest])
        .ok_or_else(|| format_error(file, "the legs and the chest share no ancestor".to_string()))?;
    if pelvis == chest {
        return Err(format_error(
            file,
            format!(
                "the BVH skeleton has no spine: the legs and the arms hang from the same joint `{}`",
                sk.joints[pelvis].name
            ),
        ));
    }
    let spine_path = tree
        .path(pelvis, chest)
        .ok_or_else(|| format_error(file, "the chest is not below the pelvis".to_string()))?;
    let neck = tree.path(chest, head).and_then(|p| (p.len() > 1).then(|| p[0]));

    // Rest pose, file coordinates and units.
    let mut rest = vec![Vec3::ZERO; n];
    for (i, jt) in sk.joints.iter().enumerate() {
        rest[i] = match jt.parent {
            Some(p) => rest[p] + jt.offset,
            None => jt.offset,
        };
    }
    let tip = |jt: usize| -> Option<Vec3> {
        tree.children[jt]
            .first()
            .map(|&c| rest[c])
            .or_else(|| sk.joints[jt].end_site.map(|e| rest[jt] + e))
    };
    // Up axis.
    let axial = rest[head] - rest[pelvis];
    if axial.norm() < 1e-9 {
        return Err(format_error(
            file,
            "the rest pose puts the head at the pelvis".to_string(),
        ));
    }
    let a = axial.normalized();
    let detected = {
        let (ax, comp) = [(0, a.x), (1, a.y), (2, a.z)]
            .into_iter()
            .fold((0, 0.0), |b, c| if c.1.abs() > f64::abs(b.1) { c } else { b });
        match ax {
            1 if comp > 35f64.to_radians().cos() => Some(UpAxis::Y),
            2 if comp > 35f64.to_radians().cos() => Some(UpAxis::Z),
            _ => None,
        }
    };
    let up = match (opts.up, detected) {
        (Some(u), _) => {
            if a.dot(u.vector()) < 45f64.to_radians().cos() {
                return Err(format_error(
                    file,
                    format!(
                        "the declared up axis +{} is {:.0}° from the rest pose's pelvis -> head direction ({:.2}, \
                         {:.2}, {:.2}): the axis is wrong; declare the file's real up axis or leave it to detection",
                        u.name(),
                        a.dot(u.vector()).clamp(-1.0, 1.0).acos().to_degrees(),
                        a.x,
                        a.y,
                        a.z
                    ),
                ));
            }
            u
        }
        (None, Some(u)) => u,
        (None, None) => {
            return Err(format_error(
                file,
                format!(
                    "cannot tell the up axis: the rest pose's pelvis -> head direction is ({:.2}, {:.2}, {:.2}) in \
                     the file's axes, neither +Y nor +Z; declare the up axis",
                    a.x, a.y, a.z
                ),
            ));
        }
    };
    let upv = up.vector();
    let hips = rest[ul_l] - rest[ul_r];
    let left = hips - upv * hips.dot(upv);
    if left.norm() < 1e-9 * (1.0 + axial.norm()) {
        return Err(format_error(file, "the rest pose's hips coincide".to_string()));
    }
    let left = left.normalized();
    let fwd = left.cross(upv);
    let axes = Mat3::from_rows([fwd.to_array(), left.to_array(), upv.to_array()]);
    // Stature in file units.
    let height = |v: Vec3| v.dot(upv);
    let head_top = tip(head);
    let mut low = f64::INFINITY;
    let mut low_is_ankle = false;
    for k in 0..2 {
        let ft = j(legs[k].end);
        let mut cands = vec![(height(rest[ft]), true)];
        if let Some(t) = legs[k].extra {
            cands.push((height(rest[t]), false));
            if let Some(tt) = tip(t) {
                cands.push((height(tt), false));
            }
        } else if let Some(tt) = tip(ft) {
            cands.push((height(tt), false));
        }
        for (h, ankle) in cands {
            if h < low {
                low = h;
                low_is_ankle = ankle;
            }
        }
    }
    let (top, head_frac) = match head_top {
        Some(t) => (height(t), 0.0),
        None => (height(rest[head]), 1.0 - HEAD_JOINT_FRACTION),
    };
    let ankle_frac = if low_is_ankle { ANKLE_FRACTION } else { 0.0 };
    let stature_units = (top - low) / (1.0 - head_frac - ankle_frac);
    if !(stature_units.is_finite() && stature_units > 0.0) {
        return Err(format_error(
            file,
            "the rest pose has no height (head not above the feet)".to_string(),
        ));
    }
    let unit = match opts.length_unit_m {
        Some(u) if u.is_finite() && u > 0.0 => u,
        Some(u) => return Err(format_error(file, format!("length unit {u} m must be positive"))),
        None => LENGTH_UNITS
            .iter()
            .map(|(_, u)| *u)
            .filter(|u| {
                let h = stature_units * u;
                h >= STATURE_RANGE_M.0 && h <= STATURE_RANGE_M.1
            })
            .min_by(|a, b| {
                let da = (stature_units * a / 1.7).ln().abs();
                let db = (stature_units * b / 1.7).ln().abs();
                da.total_cmp(&db)
            })
            .ok_or_else(|| {
                format_error(
                    file,
                    format!(
                        "cannot tell the length unit: the rest pose is {stature_units:.4} file units tall, which is no \
                         plausible stature ({}–{} m) in m, cm, mm, inches or CMU's ASF unit; declare the unit",
                        STATURE_RANGE_M.0, STATURE_RANGE_M.1
                    ),
                )
            })?,
    };
    let stature = stature_units * unit;
    let w = |v: Vec3| axes * v * unit;

    // MVN origins (MVN world, m) and sources.
    use SegmentSource as Src;
    let mut sources = [Src::Joint(pelvis); mvn::SEGMENT_COUNT];
    let mut o = [Vec3::ZERO; mvn::SEGMENT_COUNT];
    let mut spine = vec![(pelvis, 0.0)];
    {
        let mut pts = vec![rest[pelvis]];
        pts.extend(spine_path.iter().map(|&k| rest[k]));
        let mut acc = vec![0.0];
        for k in 1..pts.len() {
            acc.push(acc[k - 1] + (pts[k] - pts[k - 1]).norm());
        }
        let total = acc[acc.len() - 1].max(1e-12);
        for (k, &jt) in spine_path.iter().enumerate() {
            spine.push((jt, acc[k + 1] / total));
        }
        o[0] = w(rest[pelvis]);
        for (s, f) in [(1, 0.25), (2, 0.5), (3, 0.75)] {
            sources[s] = Src::Spine(f);
            let d = f * total;
            let k = (1..acc.len()).find(|&k| acc[k] >= d).unwrap_or(acc.len() - 1);
            let seg = (acc[k] - acc[k - 1]).max(1e-12);
            let u = ((d - acc[k - 1]) / seg).clamp(0.0, 1.0);
            o[s] = w(pts[k - 1] + (pts[k] - pts[k - 1]) * u);
        }
        sources[4] = Src::Joint(chest);
        o[4] = w(rest[chest]);
    }
    match neck {
        Some(nk) => {
            sources[5] = Src::Joint(nk);
            o[5] = w(rest[nk]);
        }
        None => {
            sources[5] = Src::NeckBetween;
            o[5] = w((rest[chest] + rest[head]) * 0.5);
        }
    }
    sources[6] = Src::Joint(head);
    o[6] = w(rest[head]);
    let floor_z = low * unit
        - if low_is_ankle {
            ANKLE_FRACTION * stature
        } else {
            0.0
        };
    let top_of_head = match head_top {
        Some(t) => w(t),
        None => {
            let h = w(rest[head]);
            Vec3::new(h.x, h.y, floor_z + stature)
        }
    };
    let mut toe_tips = [Vec3::ZERO; 2];
    for (k, (sh, ua, fa, hd, ul, ll, ft, toe)) in
        [(7, 8, 9, 10, 15, 16, 17, 18), (11, 12, 13, 14, 19, 20, 21, 22)]
            .into_iter()
            .enumerate()
    {
        let arm = arms[k];
        let leg = legs[k];
        match clavicles[k] {
            Some(c) => {
                sources[sh] = Src::Joint(c);
                o[sh] = w(rest[c]);
            }
            None => {
                sources[sh] = Src::Rigid(chest);
                let c = w(rest[chest]);
                let d = w(rest[j(arm.root)]) - c;
                let lat = Vec3::Y * d.y;
                o[sh] = c + d - lat * 0.85;
            }
        }
        for (s, jt) in [
            (ua, arm.root),
            (fa, arm.mid),
            (hd, arm.end),
            (ul, leg.root),
            (ll, leg.mid),
            (ft, leg.end),
        ] {
            sources[s] = Src::Joint(j(jt));
            o[s] = w(rest[j(jt)]);
        }
        let fj = j(leg.end);
        match leg.extra {
            Some(t) => {
                sources[toe] = Src::Joint(t);
                o[toe] = w(rest[t]);
                toe_tips[k] = tip(t)
                    .map(w)
                    .unwrap_or(o[toe] + Vec3::X * (0.3 * FOOT_FRACTION * stature));
            }
            None => {
                sources[toe] = Src::Rigid(fj);
                match tip(fj) {
                    Some(t) => {
                        let (a, b) = (o[ft], w(t));
                        o[toe] = a + (b - a) * 0.7;
                        toe_tips[k] = b;
                    }
                    None => {
                        o[toe] =
                            o[ft] + Vec3::new(0.7 * FOOT_FRACTION * stature, 0.0, -ANKLE_FRACTION * stature);
                        toe_tips[k] = o[toe] + Vec3::X * (0.3 * FOOT_FRACTION * stature);
                    }
                }
            }
        }
    }
    // Rest orientations.
    let mut b = [Mat3::IDENTITY; mvn::SEGMENT_COUNT];
    for (sign, ua, fa, hd, ul, ll, ft, toe) in [
        (-1.0, 8, 9, 10, 15, 16, 17, 18),
        (1.0, 12, 13, 14, 19, 20, 21, 22),
    ] {
        b[ua] = calibration(Vec3::Y * sign, o[fa] - o[ua]);
        b[fa] = calibration(Vec3::Y * sign, o[hd] - o[fa]);
        b[hd] = b[fa];
        b[ul] = calibration(-Vec3::Z, o[ll] - o[ul]);
        b[ll] = calibration(-Vec3::Z, o[ft] - o[ll]);
        b[ft] = b[ll];
        b[toe] = b[ft];
    }
    // The subject.
    let mut segments: Vec<Segment> = (0..mvn::SEGMENT_COUNT)
        .map(|s| Segment {
            label: mvn::SEGMENT_LABELS[s].to_string(),
            id: Some(s as u32 + 1),
            points: vec![Point {
                label: mvn::origin_point(s).to_string(),
                position: Vec3::ZERO,
            }],
        })
        .collect();
    let mut joints = Vec::with_capacity(mvn::JOINT_COUNT);
    for mj in mvn::JOINTS.iter() {
        let (p, c) = (mj.parent, mj.child);
        let pi = segments[p].points.len();
        segments[p].points.push(Point {
            label: mj.label_v4.to_string(),
            position: b[p].transpose_mul_vec(o[c] - o[p]),
        });
        joints.push(Joint {
            label: mj.label_v4.to_string(),
            parent: SegmentPoint {
                segment: p,
                point: pi,
            },
            child: SegmentPoint { segment: c, point: 0 },
        });
    }
    segments[6].points.push(Point {
        label: "pTopOfHead".to_string(),
        position: b[6].transpose_mul_vec(top_of_head - o[6]),
    });
    for (k, (toe, label)) in [(18, "pRightToe"), (22, "pLeftToe")].into_iter().enumerate() {
        segments[toe].points.push(Point {
            label: label.to_string(),
            position: b[toe].transpose_mul_vec(toe_tips[k] - o[toe]),
        });
    }
    let subject = Subject {
        label: String::new(),
        frame_rate: 0.0,
        configuration: Some("FullBody".to_string()),
        comment: Some(format!(
            "mapped from a {convention:?} BVH skeleton ({}-up, {unit} m per unit)",
            up.name()
        )),
        segments,
        joints,
        ..Default::default()
    };
    Ok(SkeletonMap {
        convention,
        sources,
        spine,
        up,
        length_unit_m: unit,
        stature_m: stature,
        axes,
        rest: b,
        subject,
    })
}

impl SkeletonMap {
    /// One mapped frame from a frame the BVH reader produced with a length unit of 1 (its orientations
    /// `P R_bvh Pᵀ` and positions `P x_bvh`, see [`crate::bvh`]): MVN orientations and forward-kinematics
    /// positions (m) of the 23 segments. Errors when the frame's size is not the skeleton's.
    pub fn map_frame(&self, raw: &Frame) -> Result<Frame, MocapError> {
        let n = raw.orientation.len();
        let need = self.max_joint() + 1;
        if n < need || raw.position.len() < need {
            return Err(MocapError::InvalidClip {
                problem: format!("a BVH frame has {n} joints, the skeleton map needs {need}"),
            });
        }
        let c = self.axes;
        // Global joint rotation in MVN's world, rest-calibrated below.
        let world = |jt: usize| -> Mat3 {
            let rg = P_BVH_TO_MVN.transpose_mul(&(raw.orientation[jt].to_rotation() * P_BVH_TO_MVN));
            (c * rg).mul_transpose(&c)
        };
        let mut q = [Quat::IDENTITY; mvn::SEGMENT_COUNT];
        for s in 0..mvn::SEGMENT_COUNT {
            if let SegmentSource::Joint(jt) | SegmentSource::Rigid(jt) = self.sources[s] {
                q[s] = Quat::from_rotation(&(world(jt) * self.rest[s]));
            }
        }
        let spine_q: Vec<(Quat, f64)> = self
            .spine
            .iter()
            .map(|&(jt, a)| (Quat::from_rotation(&world(jt)), a))
            .collect();
        for s in 1..4 {
            if let SegmentSource::Spine(f) = self.sources[s] {
                let k = (1..spine_q.len())
                    .find(|&k| spine_q[k].1 >= f)
                    .unwrap_or(spine_q.len() - 1);
                let (a0, a1) = (spine_q[k - 1].1, spine_q[k].1);
                let u = if a1 - a0 > 1e-12 {
                    (f - a0) / (a1 - a0)
                } else {
                    1.0
                };
                q[s] = slerp(spine_q[k - 1].0, spine_q[k].0, u.clamp(0.0, 1.0));
            }
        }
        if self.sources[5] == SegmentSource::NeckBetween {
            q[5] = slerp(q[4], q[6], 0.5);
        }
        let SegmentSource::Joint(pelvis) = self.sources[0] else {
            return Err(MocapError::InvalidClip {
                problem: "the skeleton map has no pelvis joint".to_string(),
            });
        };
        let p_bvh = P_BVH_TO_MVN.transpose_mul_vec(raw.position[pelvis]);
        let mut pos = [Vec3::ZERO; mvn::SEGMENT_COUNT];
        pos[0] = c * p_bvh * self.length_unit_m;
        for mj in mvn::JOINTS.iter() {
            let pt = self.subject.point(SegmentPoint {
                segment: mj.parent,
                point: self.subject.joints[mj.child - 1].parent.point,
            });
            pos[mj.child] = pos[mj.parent] + q[mj.parent].rotate(pt.unwrap_or(Vec3::ZERO));
        }
        let mut f = Frame::new(raw.kind.clone(), 0);
        f.index = raw.index;
        f.time_ms = raw.time_ms;
        f.orientation = q.to_vec();
        f.position = pos.to_vec();
        Ok(f)
    }

    fn max_joint(&self) -> usize {
        self.sources
            .iter()
            .filter_map(|s| match s {
                SegmentSource::Joint(j) | SegmentSource::Rigid(j) => Some(*j),
                _ => None,
            })
            .chain(self.spine.iter().map(|s| s.0))
            .max()
            .unwrap_or(0)
    }
}

/// Maps a generic BVH clip (read with a length unit of 1) onto MVN's segments: the clip in MVN's labels,
/// world and units, with the map's subject. `skeleton` and `frame_time` are the reader's.
pub fn map_bvh(
    file: &Path,
    skeleton: &BvhSkeleton,
    frame_time: f64,
    raw: &Clip,
    opts: &SkeletonOptions,
) -> Result<Clip, MocapError> {
    let map = map_skeleton(file, skeleton, opts)?;
    let mut subject = map.subject.clone();
    subject.frame_rate = 1.0 / frame_time;
    subject.label = raw.subject().label.clone();
    let frames = raw
        .frames
        .iter()
        .map(|f| map.map_frame(f))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Clip {
        header: ClipHeader {
            subject,
            isb_offsets: (0..mvn::SEGMENT_COUNT).map(mvn::default_isb_offset).collect(),
            isb_offset_source: IsbOffsetSource::MvnDefault,
            special_frames: Vec::new(),
            ..raw.header.clone()
        },
        frames,
        fields: vec!["orientation".to_string(), "position".to_string()],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_normalise_to_side_and_word() {
        assert_eq!(
            normalise("mixamorig:LeftUpLeg"),
            (Some(Side::Left), "upleg".to_string())
        );
        assert_eq!(normalise("lfemur"), (Some(Side::Left), "femur".to_string()));
        assert_eq!(
            normalise("RHipJoint"),
            (Some(Side::Right), "hipjoint".to_string())
        );
        assert_eq!(
            normalise("upperarm_r"),
            (Some(Side::Right), "upperarm".to_string())
        );
        assert_eq!(normalise("LowerBack"), (None, "lowerback".to_string()));
        assert_eq!(normalise("root"), (None, "root".to_string()));
        assert_eq!(
            normalise("mixamorig:HeadTop_End"),
            (None, "headtopend".to_string())
        );
        assert_eq!(normalise("LThumb"), (None, "lthumb".to_string()));
    }

    #[test]
    fn min_rotation_and_slerp() {
        let r = min_rotation(-Vec3::Y, Vec3::new(0.0, -1.0, -1.0));
        assert!((r * -Vec3::Y - Vec3::new(0.0, -1.0, -1.0).normalized()).norm() < 1e-12);
        let a = Quat::IDENTITY;
        let b = Quat::from_axis_angle(Vec3::Z, 1.0);
        let m = slerp(a, b, 0.25);
        assert!((m.dot(&Quat::from_axis_angle(Vec3::Z, 0.25)).abs() - 1.0).abs() < 1e-12);
    }
}
