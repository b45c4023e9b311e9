//! An MVN take written as a BVH file of another skeleton convention: CMU's (BVH conversion names, Y-up, CMU's
//! ASF length unit), Mixamo's (`mixamorig:` names, Y-up, centimetres) or a Z-up game-engine rig (Unreal
//! mannequin names, metres, no clavicles, no toes). The joint names are those listed in [`crate::skeleton`]'s
//! table; the rest pose is MVN's identity pose with the arms lowered by [`ConventionOptions::arm_drop_deg`]
//! (0: a T-pose, 40: an A-pose).
//!
//! Each BVH joint follows one MVN segment (its *driver*) and sits at a point of the MVN rest pose; its global
//! rotation is the driver's rotation from its rest orientation, `R_j(t) = Q_s(t) B_sᵀ`, written in the file's
//! axes and Euler order. Joints that MVN lacks (CMU's `LHipJoint` and `Neck1`, the end joints) ride on a
//! segment; MVN segments the convention lacks (L3 in Mixamo's rig, the clavicles and toes of the Z-up rig)
//! are frozen in their parent. So the file is a faithful motion of its own skeleton, and the segments it does
//! have keep MVN's orientations exactly (to the text's precision): what [`crate::skeleton`]'s map must give
//! back. Used by the tests of the map and of scenarios driven by non-MVN files.

use crate::angles::{Axis, EulerSequence};
use crate::clip::{Clip, SegmentPoint};
use crate::error::MocapError;
use crate::mvn;
use mrqp_spatial::{Mat3, Vec3};
use std::io::Write;
use std::path::PathBuf;

/// A BVH skeleton convention.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BvhConvention {
    /// CMU's BVH conversion: `Hips, LHipJoint, LeftUpLeg, .., LowerBack, Spine, Spine1, Neck, Neck1, Head`;
    /// Y-up, facing −X, `Zrotation Yrotation Xrotation`.
    Cmu,
    /// Mixamo: `mixamorig:Hips, Spine, Spine1, Spine2, Neck, Head, HeadTop_End, ..`; Y-up, facing +Z,
    /// `Zrotation Xrotation Yrotation`.
    Mixamo,
    /// Unreal-mannequin names on a Z-up rig facing −Y (Blender's convention): `pelvis, spine_01, spine_02,
    /// neck_01, head, upperarm_l, lowerarm_l, hand_l, thigh_l, calf_l, foot_l`; `Xrotation Yrotation
    /// Zrotation`.
    ZUpGame,
}

/// Writer settings.
#[derive(Clone, Debug, PartialEq)]
pub struct ConventionOptions {
    /// The convention.
    pub convention: BvhConvention,
    /// Metres per file unit.
    pub length_unit_m: f64,
    /// The rest pose's arms lowered from MVN's horizontal T-pose by this much (degrees).
    pub arm_drop_deg: f64,
    /// The subject's stature (m), for the end landmarks the subject lacks (`pTopOfHead` 0.13 H above the head
    /// joint, `pRightTopOfHand` 0.108 H beyond the wrist, from Drillis & Contini via Winter, reference §3.3;
    /// `pRightToe` 0.05 H beyond the ball of the foot, an estimate).
    pub stature_m: f64,
}

#[derive(Clone, Copy)]
enum At {
    /// The origin of a segment.
    Origin(usize),
    /// Between two segment origins.
    Between(usize, usize, f64),
    /// This fraction of the way from a segment's origin to its tip (the end segments' landmarks).
    Tip(usize, f64),
}

struct Def {
    name: &'static str,
    parent: Option<usize>,
    driver: usize,
    at: At,
    end: Option<At>,
}

/// The right-side joint names of a convention, mirrored for the left by `side`.
fn defs(c: BvhConvention) -> Vec<Def> {
    let mut d: Vec<Def> = Vec::new();
    let mut add = |name: &'static str, parent: Option<usize>, driver: usize, at: At, end: Option<At>| {
        d.push(Def {
            name,
            parent,
            driver,
            at,
            end,
        });
        d.len() - 1
    };
    let head_top = At::Tip(6, 1.0);
    let toe = |s: usize| At::Tip(s, 1.0);
    let hand = |s: usize, part: f64| At::Tip(s, part);
    match c {
        BvhConvention::Cmu => {
            let hips = add("Hips", None, 0, At::Origin(0), None);
            for (side, hj, ul, ll, ft, tb) in [
                (
                    "L",
                    "LHipJoint",
                    "LeftUpLeg",
                    "LeftLeg",
                    "LeftFoot",
                    "LeftToeBase",
                ),
                (
                    "R",
                    "RHipJoint",
                    "RightUpLeg",
                    "RightLeg",
                    "RightFoot",
                    "RightToeBase",
                ),
            ] {
                let base = if side == "L" { 19 } else { 15 };
                let j = add(hj, Some(hips), 0, At::Origin(0), None);
                let j = add(ul, Some(j), base, At::Origin(base), None);
                let j = add(ll, Some(j), base + 1, At::Origin(base + 1), None);
                let j = add(ft, Some(j), base + 2, At::Origin(base + 2), None);
                add(tb, Some(j), base + 3, At::Origin(base + 3), Some(toe(base + 3)));
            }
            let j = add("LowerBack", Some(hips), 1, At::Origin(1), None);
            let j = add("Spine", Some(j), 3, At::Origin(3), None);
            let chest = add("Spine1", Some(j), 4, At::Origin(4), None);
            let j = add("Neck", Some(chest), 5, At::Origin(5), None);
            let j = add("Neck1", Some(j), 5, At::Between(5, 6, 0.5), None);
            add("Head", Some(j), 6, At::Origin(6), Some(head_top));
            for (sign, sh, ua, fa, hd, fb) in [
                (
                    1.0,
                    "LeftShoulder",
                    "LeftArm",
                    "LeftForeArm",
                    "LeftHand",
                    "LeftFingerBase",
                ),
                (
                    -1.0,
                    "RightShoulder",
                    "RightArm",
                    "RightForeArm",
                    "RightHand",
                    "RightFingerBase",
                ),
            ] {
                let base = if sign > 0.0 { 11 } else { 7 };
                let j = add(sh, Some(chest), base, At::Origin(base), None);
                let j = add(ua, Some(j), base + 1, At::Origin(base + 1), None);
                let j = add(fa, Some(j), base + 2, At::Origin(base + 2), None);
                let j = add(hd, Some(j), base + 3, At::Origin(base + 3), None);
                add(
                    fb,
                    Some(j),
                    base + 3,
                    hand(base + 3, 0.5),
                    Some(hand(base + 3, 1.0)),
                );
            }
        }
        BvhConvention::Mixamo => {
            let hips = add("mixamorig:Hips", None, 0, At::Origin(0), None);
            let j = add("mixamorig:Spine", Some(hips), 1, At::Origin(1), None);
            let j = add("mixamorig:Spine1", Some(j), 3, At::Origin(3), None);
            let chest = add("mixamorig:Spine2", Some(j), 4, At::Origin(4), None);
            let j = add("mixamorig:Neck", Some(chest), 5, At::Origin(5), None);
            let j = add("mixamorig:Head", Some(j), 6, At::Origin(6), None);
            add("mixamorig:HeadTop_End", Some(j), 6, head_top, Some(head_top));
            for (sign, sh, ua, fa, hd, ix) in [
                (
                    1.0,
                    "mixamorig:LeftShoulder",
                    "mixamorig:LeftArm",
                    "mixamorig:LeftForeArm",
                    "mixamorig:LeftHand",
                    "mixamorig:LeftHandIndex1",
                ),
                (
                    -1.0,
                    "mixamorig:RightShoulder",
                    "mixamorig:RightArm",
                    "mixamorig:RightForeArm",
                    "mixamorig:RightHand",
                    "mixamorig:RightHandIndex1",
                ),
            ] {
                let base = if sign > 0.0 { 11 } else { 7 };
                let j = add(sh, Some(chest), base, At::Origin(base), None);
                let j = add(ua, Some(j), base + 1, At::Origin(base + 1), None);
                let j = add(fa, Some(j), base + 2, At::Origin(base + 2), None);
                let j = add(hd, Some(j), base + 3, At::Origin(base + 3), None);
                add(
                    ix,
                    Some(j),
                    base + 3,
                    hand(base + 3, 0.6),
                    Some(hand(base + 3, 1.0)),
                );
            }
            for (base, ul, ll, ft, tb, te) in [
                (
                    19,
                    "mixamorig:LeftUpLeg",
                    "mixamorig:LeftLeg",
                    "mixamorig:LeftFoot",
                    "mixamorig:LeftToeBase",
                    "mixamorig:LeftToe_End",
                ),
                (
                    15,
                    "mixamorig:RightUpLeg",
                    "mixamorig:RightLeg",
                    "mixamorig:RightFoot",
                    "mixamorig:RightToeBase",
                    "mixamorig:RightToe_End",
                ),
            ] {
                let j = add(ul, Some(hips), base, At::Origin(base), None);
                let j = add(ll, Some(j), base + 1, At::Origin(base + 1), None);
                let j = add(ft, Some(j), base + 2, At::Origin(base + 2), None);
                let j = add(tb, Some(j), base + 3, At::Origin(base + 3), None);
                add(te, Some(j), base + 3, toe(base + 3), Some(toe(base + 3)));
            }
        }
        BvhConvention::ZUpGame => {
            let pelvis = add("pelvis", None, 0, At::Origin(0), None);
            let j = add("spine_01", Some(pelvis), 2, At::Origin(2), None);
            let chest = add("spine_02", Some(j), 4, At::Origin(4), None);
            let j = add("neck_01", Some(chest), 5, At::Origin(5), None);
            add("head", Some(j), 6, At::Origin(6), Some(head_top));
            for (sign, ua, fa, hd) in [
                (1.0, "upperarm_l", "lowerarm_l", "hand_l"),
                (-1.0, "upperarm_r", "lowerarm_r", "hand_r"),
            ] {
                let base = if sign > 0.0 { 12 } else { 8 };
                let j = add(ua, Some(chest), base, At::Origin(base), None);
                let j = add(fa, Some(j), base + 1, At::Origin(base + 1), None);
                add(
                    hd,
                    Some(j),
                    base + 2,
                    At::Origin(base + 2),
                    Some(hand(base + 2, 1.0)),
                );
            }
            for (base, ul, ll, ft) in [
                (19, "thigh_l", "calf_l", "foot_l"),
                (15, "thigh_r", "calf_r", "foot_r"),
            ] {
                let j = add(ul, Some(pelvis), base, At::Origin(base), None);
                let j = add(ll, Some(j), base + 1, At::Origin(base + 1), None);
                add(ft, Some(j), base + 2, At::Origin(base + 2), Some(toe(base + 3)));
            }
        }
    }
    d
}

/// `(file axes <- MVN world, root channels, joint channels)` of a convention.
fn layout(c: BvhConvention) -> (Mat3, EulerSequence) {
    match c {
        // Y-up facing −X: forward -> −X, left -> +Z, up -> +Y.
        BvhConvention::Cmu => (
            Mat3::from_rows([[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]),
            EulerSequence([Axis::Z, Axis::Y, Axis::X]),
        ),
        // Y-up facing +Z: forward -> +Z, left -> +X, up -> +Y.
        BvhConvention::Mixamo => (
            Mat3::from_rows([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]]),
            EulerSequence([Axis::Z, Axis::X, Axis::Y]),
        ),
        // Z-up facing −Y: forward -> −Y, left -> +X, up -> +Z.
        BvhConvention::ZUpGame => (
            Mat3::from_rows([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]),
            EulerSequence([Axis::X, Axis::Y, Axis::Z]),
        ),
    }
}

fn axis_name(a: Axis) -> &'static str {
    match a {
        Axis::X => "Xrotation",
        Axis::Y => "Yrotation",
        Axis::Z => "Zrotation",
    }
}

/// Writes `clip` (MVN's 23 segments) as a BVH file of `opts.convention` (see the module docs).
///
/// Errors: the clip is not MVN's 23 segments with their joints; bad settings; the output fails.
pub fn write_convention_bvh<W: Write>(
    mut out: W,
    clip: &Clip,
    opts: &ConventionOptions,
) -> Result<W, MocapError> {
    let invalid = |p: String| MocapError::InvalidClip { problem: p };
    let subject = clip.subject();
    if subject.segments.len() != mvn::SEGMENT_COUNT
        || subject
            .segments
            .iter()
            .zip(mvn::SEGMENT_LABELS)
            .any(|(s, l)| s.label != l)
    {
        return Err(invalid("the clip's subject is not MVN's 23 segments".to_string()));
    }
    if !(opts.length_unit_m.is_finite()
        && opts.length_unit_m > 0.0
        && opts.stature_m.is_finite()
        && opts.stature_m > 0.0)
    {
        return Err(invalid(
            "the length unit and the stature must be positive".to_string(),
        ));
    }
    // Joint points of each child in its parent.
    let mut point = [Vec3::ZERO; mvn::SEGMENT_COUNT];
    for mj in mvn::JOINTS.iter() {
        let j = subject
            .joints
            .iter()
            .find(|j| j.child.segment == mj.child && j.parent.segment == mj.parent)
            .ok_or_else(|| invalid(format!("the subject has no joint `{}`", mj.label_v4)))?;
        point[mj.child] = subject
            .point(SegmentPoint {
                segment: mj.parent,
                point: j.parent.point,
            })
            .ok_or_else(|| invalid(format!("the joint `{}` has no point", mj.label_v4)))?;
    }
    // Rest pose: MVN identity, arms lowered.
    let drop = opts.arm_drop_deg.to_radians();
    let mut b = [Mat3::IDENTITY; mvn::SEGMENT_COUNT];
    for s in 8..=10 {
        b[s] = Mat3::rot_x(drop);
    }
    for s in 12..=14 {
        b[s] = Mat3::rot_x(-drop);
    }
    let mut o = [Vec3::ZERO; mvn::SEGMENT_COUNT];
    for mj in mvn::JOINTS.iter() {
        o[mj.child] = o[mj.parent] + b[mj.parent] * point[mj.child];
    }
    let h = opts.stature_m;
    // The tip of an end segment: the subject's landmark, else the anthropometric default (module docs).
    let tip = |s: usize| -> Vec3 {
        let (label, default) = match s {
            6 => ("pTopOfHead", Vec3::Z * (0.13 * h)),
            10 => ("pRightTopOfHand", Vec3::Y * (-0.108 * h)),
            14 => ("pLeftTopOfHand", Vec3::Y * (0.108 * h)),
            18 => ("pRightToe", Vec3::X * (0.05 * h)),
            22 => ("pLeftToe", Vec3::X * (0.05 * h)),
            _ => ("", Vec3::Z * (0.05 * h)),
        };
        subject.segments[s].point(label).unwrap_or(default)
    };
    let place = |a: At| match a {
        At::Origin(s) => o[s],
        At::Between(p, q, f) => o[p] + (o[q] - o[p]) * f,
        At::Tip(s, part) => o[s] + b[s] * (tip(s) * part),
    };
    let defs = defs(opts.convention);
    let (m, seq) = layout(opts.convention);
    let to_file = |v: Vec3| m * v * (1.0 / opts.length_unit_m);
    let fmt = |v: f64| format!("{v:?}");
    let rot = seq.0.map(axis_name).join(" ");
    let rest: Vec<Vec3> = defs.iter().map(|d| place(d.at)).collect();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); defs.len()];
    for (i, d) in defs.iter().enumerate() {
        if let Some(p) = d.parent {
            children[p].push(i);
        }
    }
    let mut text = String::from("HIERARCHY\n");
    let mut order = Vec::new();
    let mut stack = vec![(0usize, 0usize, false)];
    while let Some((j, depth, closing)) = stack.pop() {
        let ind = "  ".repeat(depth);
        if closing {
            text.push_str(&format!("{ind}}}\n"));
            continue;
        }
        order.push(j);
        let d = &defs[j];
        let off = match d.parent {
            Some(p) => to_file(rest[j] - rest[p]),
            None => Vec3::ZERO,
        };
        if d.parent.is_none() {
            text.push_str(&format!("ROOT {}\n{{\n", d.name));
            text.push_str(&format!(
                "{ind}  OFFSET {} {} {}\n",
                fmt(off.x),
                fmt(off.y),
                fmt(off.z)
            ));
            text.push_str(&format!(
                "{ind}  CHANNELS 6 Xposition Yposition Zposition {rot}\n"
            ));
        } else {
            text.push_str(&format!("{ind}JOINT {}\n{ind}{{\n", d.name));
            text.push_str(&format!(
                "{ind}  OFFSET {} {} {}\n",
                fmt(off.x),
                fmt(off.y),
                fmt(off.z)
            ));
            text.push_str(&format!("{ind}  CHANNELS 3 {rot}\n"));
        }
        if let Some(e) = d.end {
            let mut e = to_file(place(e) - rest[j]);
            if e.norm() == 0.0 {
                // An end joint at its own tip: a short end site along the same direction.
                e = to_file(b[d.driver] * Vec3::Z * (0.01 * h));
            }
            text.push_str(&format!(
                "{ind}  End Site\n{ind}  {{\n{ind}    OFFSET {} {} {}\n{ind}  }}\n",
                fmt(e.x),
                fmt(e.y),
                fmt(e.z)
            ));
        }
        stack.push((j, depth, true));
        for &c in children[j].iter().rev() {
            stack.push((c, depth + 1, false));
        }
    }
    let rate = if clip.frame_rate() > 0.0 {
        clip.frame_rate()
    } else {
        60.0
    };
    text.push_str(&format!(
        "MOTION\nFrames: {}\nFrame Time: {}\n",
        clip.frames.len(),
        fmt(1.0 / rate)
    ));
    let io = |e: std::io::Error| MocapError::Io {
        file: PathBuf::from("<bvh output>"),
        source: e,
    };
    out.write_all(text.as_bytes()).map_err(io)?;
    let mut line = String::new();
    let mut g = vec![Mat3::IDENTITY; defs.len()];
    for f in &clip.frames {
        if f.orientation.len() != mvn::SEGMENT_COUNT || f.position.len() != mvn::SEGMENT_COUNT {
            return Err(invalid("a frame's size does not match the subject".to_string()));
        }
        for (j, d) in defs.iter().enumerate() {
            let r = f.orientation[d.driver].to_rotation().mul_transpose(&b[d.driver]);
            g[j] = (m * r).mul_transpose(&m);
        }
        line.clear();
        let p = to_file(f.position[0]);
        line.push_str(&format!("{} {} {}", fmt(p.x), fmt(p.y), fmt(p.z)));
        for &j in &order {
            let local = match defs[j].parent {
                Some(p) => g[p].transpose_mul(&g[j]),
                None => g[j],
            };
            for a in seq.decompose(&local) {
                line.push(' ');
                line.push_str(&fmt(a.to_degrees()));
            }
        }
        line.push('\n');
        out.write_all(line.as_bytes()).map_err(io)?;
    }
    out.flush().map_err(io)?;
    Ok(out)
}
