//! The two synthetic motions, their clips and their MVNX files.

use std::path::Path;

use mrqp_dynamics::spatial::{Quat, Se3, Vec3};
use mrqp_dynamics::{Data, FrameId, FrameKind as ModelFrameKind, Model, forward_kinematics, frame_placement};
use mrqp_human::{HumanModel, HumanParams, Segment, Sex, build_human, standing_configuration};
use mrqp_mocap::mvnx::{AngleOutput, MvnxVersion, MvnxWriteOptions, write_mvnx_to};
use mrqp_mocap::retarget::subject_from_human;
use mrqp_mocap::{Clip, ClipHeader, Frame, FrameKind, IsbOffsetSource, SourceFormat, mvn};

use super::SynthError;
use super::ik::{IkReport, IkTargets, IkWeights, WholeBodyIk};
use super::layout::{Hand, SynthLayout};
use super::profile::Keyframes;

/// Frame rate of the synthetic clips (Hz).
pub const FRAME_RATE: f64 = 60.0;

/// Digits after the decimal point in the MVNX files: 0.1 µm and about 1e-7 rad, far below what the
/// controller can see, and half the size of the exact round-trip text.
pub const MVNX_DECIMALS: usize = 7;

/// Lateral excursion (m) of the pole to each side in `pole-placement`.
pub const PLACEMENT_EXCURSION: f64 = 0.28;

/// How far behind the heels (m) the CoM's ground projection goes in `balance-assist`.
pub const LEAN_BEYOND_HEELS: f64 = 0.045;

/// How far the pole follows the human (m, towards it, world `+x`) in `balance-assist`.
pub const LEAN_POLE_SHIFT: f64 = 0.05;

/// Share of the pole's lateral offset the CoM follows in `pole-placement` (the torso shifts a little towards
/// the load).
pub const PLACEMENT_COM_FOLLOW: f64 = 0.1;

/// The synthetic motions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MotionKind {
    /// Experiment 1 of the paper: the pole moved side to side.
    PolePlacement,
    /// Experiment 2: the human leans back beyond its heels, holding the pole.
    BalanceAssist,
}

impl MotionKind {
    /// Both motions.
    pub const ALL: [MotionKind; 2] = [MotionKind::PolePlacement, MotionKind::BalanceAssist];

    /// `pole-placement` or `balance-assist` (the fixture's file stem and the scenario's name).
    pub fn name(self) -> &'static str {
        match self {
            MotionKind::PolePlacement => "pole-placement",
            MotionKind::BalanceAssist => "balance-assist",
        }
    }

    /// The motion with this [`MotionKind::name`].
    pub fn parse(name: &str) -> Option<MotionKind> {
        MotionKind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// Keyframes of the motion's time law (s, value): the pole's lateral offset (m) for `pole-placement`, the
    /// lean fraction in `[0, 1]` for `balance-assist`.
    pub fn keyframes(self) -> Vec<(f64, f64)> {
        let a = PLACEMENT_EXCURSION;
        match self {
            MotionKind::PolePlacement => vec![
                (0.0, 0.0),
                (1.0, 0.0),
                (3.0, a),
                (3.5, a),
                (6.5, -a),
                (7.0, -a),
                (8.5, 0.0),
                (9.0, 0.0),
            ],
            MotionKind::BalanceAssist => {
                vec![
                    (0.0, 0.0),
                    (1.0, 0.0),
                    (3.5, 1.0),
                    (4.5, 1.0),
                    (7.0, 0.0),
                    (8.0, 0.0),
                ]
            }
        }
    }
}

/// A generated motion: the clip to write, and what the generator computed along the way.
#[derive(Clone, Debug)]
pub struct SynthMotion {
    /// Which motion.
    pub kind: MotionKind,
    /// The layout it was made in.
    pub layout: SynthLayout,
    /// The MVN clip (23 segment poses per frame, the CoM, four foot contacts), at [`FRAME_RATE`].
    pub clip: Clip,
    /// Frame times (s): `i / FRAME_RATE`.
    pub times: Vec<f64>,
    /// The IK configurations (nq = 73 each), one per frame.
    pub q: Vec<Vec<f64>>,
    /// World placement of the pole frame at each frame.
    pub pole: Vec<Se3>,
    /// The whole-body CoM at each frame (world, m).
    pub com: Vec<Vec3>,
    /// The worst IK residuals over the frames (largest of each field).
    pub worst: IkReport,
}

/// The generated human of the synthetic motions: 1.75 m, 70 kg, male.
pub fn default_human() -> Result<HumanModel, SynthError> {
    Ok(build_human(&HumanParams::new(1.75, 70.0, Sex::Male))?)
}

/// Forward kinematics helper over the segment links.
struct Segments {
    model: Model,
    data: Data,
    frames: [FrameId; 23],
}

impl Segments {
    fn new(human: &HumanModel) -> Result<Self, SynthError> {
        let model = Model::compile(&human.spec)?;
        let mut frames = [0; 23];
        for s in Segment::ALL {
            frames[s.index()] = model
                .frame_id_of_kind(s.label(), ModelFrameKind::Body)
                .ok_or_else(|| SynthError::ModelMismatch {
                    problem: format!("the human model has no link `{}`", s.label()),
                })?;
        }
        let data = Data::new(&model);
        Ok(Segments { model, data, frames })
    }

    /// The MVN frame of configuration `q`: orientations and origins of the 23 segments.
    fn frame(&mut self, q: &[f64], kind: FrameKind) -> Result<Frame, SynthError> {
        forward_kinematics(&self.model, &mut self.data, q)?;
        let mut f = Frame::new(kind, 23);
        for s in 0..23 {
            let m = frame_placement(&self.model, &self.data, self.frames[s])?;
            f.orientation[s] = Quat::from_rotation(&m.rotation).normalized();
            f.position[s] = m.translation;
        }
        Ok(f)
    }
}

/// Sets the free-flyer of `q` to the human's standing pelvis placed by `world_from_human`.
fn place_pelvis(q: &mut [f64], layout: &SynthLayout, pelvis_height: f64) {
    let m = layout.world_from_human() * Se3::from_translation(Vec3::new(0.0, 0.0, pelvis_height));
    m.translation.write_to(&mut q[0..3]);
    Quat::from_rotation(&m.rotation)
        .normalized()
        .write_xyzw(&mut q[3..7]);
}

/// The seed of the grip posture: the standing T-pose with the arms brought forward (shoulders flexed 80°
/// horizontally) and the elbows bent 30°.
fn arms_forward(model: &Model, q: &mut [f64]) -> Result<(), SynthError> {
    for (name, deg) in [
        ("jRightShoulder_rotz", 80.0),
        ("jLeftShoulder_rotz", -80.0),
        ("jRightElbow_rotz", 30.0),
        ("jLeftElbow_rotz", -30.0),
    ] {
        let j = model.joint_id(name).ok_or_else(|| SynthError::ModelMismatch {
            problem: format!("the human model has no joint `{name}`"),
        })?;
        q[model.idx_q[j]] = f64::to_radians(deg);
    }
    Ok(())
}

/// The human standing in `layout` and gripping the pole at its initial placement: the IK from the arms-forward
/// seed (also its posture reference) with both soles where the standing pose puts them and the CoM over the
/// middle of the soles. Returns the configuration and the IK, whose posture reference is then that
/// configuration.
pub fn grip_posture(
    human: &HumanModel,
    layout: &SynthLayout,
) -> Result<(Vec<f64>, WholeBodyIk, IkTargets), SynthError> {
    layout.validate()?;
    let mut q = standing_configuration(human);
    place_pelvis(&mut q, layout, human.standing_pelvis_height);
    let model = Model::compile(&human.spec)?;
    arms_forward(&model, &mut q)?;
    let mut ik = WholeBodyIk::new(human, &q, IkWeights::default())?;
    let right_sole = ik.contact_placement(&q, 0)?;
    let left_sole = ik.contact_placement(&q, 1)?;
    let mid = (right_sole.translation + left_sole.translation) * 0.5;
    let targets = IkTargets {
        contacts: [
            right_sole,
            left_sole,
            layout.world_from_palm(Hand::Right),
            layout.world_from_palm(Hand::Left),
        ],
        com_xy: [mid.x, mid.y],
        pelvis: None,
    };
    ik.solve(&mut q, &targets)?;
    ik.set_reference(&q)?;
    ik.set_weights(motion_weights())?;
    Ok((q, ik, targets))
}

/// The IK weights along a motion: the defaults plus [`IkWeights::continuity`] 10 (each frame stays near the
/// previous one ten times as strongly as near the reference posture, which keeps the Gauss–Newton iterations
/// contracting fast).
pub fn motion_weights() -> IkWeights {
    IkWeights {
        continuity: 10.0,
        tolerance: 1e-10,
        ..IkWeights::default()
    }
}

fn worst(a: IkReport, b: IkReport) -> IkReport {
    IkReport {
        iterations: a.iterations.max(b.iterations),
        position_error: a.position_error.max(b.position_error),
        rotation_error: a.rotation_error.max(b.rotation_error),
        com_error: a.com_error.max(b.com_error),
        at_limits: a.at_limits.max(b.at_limits),
    }
}

/// The clip header of a synthetic motion: the subject from the human's geometry, MVN's default ISB
/// offsets, `identity` and `tpose` frames of the standing T-pose at the world origin.
fn header(human: &HumanModel, segments: &mut Segments, kind: MotionKind) -> Result<ClipHeader, SynthError> {
    let mut subject = subject_from_human(human, FRAME_RATE);
    subject.label = format!("mrqp synthetic {}", kind.name());
    subject.comment = Some(format!(
        "{} generated by mrqp_scenario::synth (whole-body IK on {})",
        kind.name(),
        human.spec.name
    ));
    let standing = standing_configuration(human);
    let identity = segments.frame(&standing, FrameKind::Identity)?;
    let mut tpose = identity.clone();
    tpose.kind = FrameKind::TPose;
    Ok(ClipHeader {
        source: SourceFormat::Synthetic,
        mvn_version: Some("mrqp-synth".to_string()),
        mvn_build: None,
        comment: Some(format!(
            "synthetic motion `{}` (mrqp, cargo xtask mocap synth {})",
            kind.name(),
            kind.name()
        )),
        subject,
        isb_offsets: (0..mvn::SEGMENT_COUNT).map(mvn::default_isb_offset).collect(),
        isb_offset_source: IsbOffsetSource::MvnDefault,
        special_frames: vec![identity, tpose],
    })
}

/// Generates a motion of `kind` for `human` in `layout` (see the [module documentation](crate::synth)).
///
/// Errors: an invalid layout, a human model that is not a generated one, or an IK that does not converge
/// (targets out of reach).
pub fn generate(
    kind: MotionKind,
    human: &HumanModel,
    layout: &SynthLayout,
) -> Result<SynthMotion, SynthError> {
    let (mut q, mut ik, start) = grip_posture(human, layout)?;
    let mut segments = Segments::new(human)?;
    let law = Keyframes::new(&kind.keyframes()).ok_or_else(|| SynthError::InvalidSetting {
        problem: "the motion's keyframes are not increasing".to_string(),
    })?;
    let n = (law.end_time() * FRAME_RATE).round() as usize + 1;
    let pole0 = layout.world_from_pole();
    let pole_from_palm = Hand::BOTH.map(|h| layout.pole_from_palm(h));
    // The heels: the sole corners farthest behind the human (world +x, since it faces −x).
    let heel_x = heel_line(human, &mut ik, &q)?;

    let mut clip_frames = Vec::with_capacity(n);
    let (mut times, mut qs, mut poles, mut coms) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    let mut worst_report = IkReport::default();
    for i in 0..n {
        let t = i as f64 / FRAME_RATE;
        let s = law.value(t);
        let (pole_offset, com_xy) = match kind {
            MotionKind::PolePlacement => (
                Vec3::new(0.0, s, 0.0),
                [start.com_xy[0], start.com_xy[1] + PLACEMENT_COM_FOLLOW * s],
            ),
            MotionKind::BalanceAssist => (
                Vec3::new(LEAN_POLE_SHIFT * s, 0.0, 0.0),
                [
                    start.com_xy[0] + (heel_x + LEAN_BEYOND_HEELS - start.com_xy[0]) * s,
                    start.com_xy[1],
                ],
            ),
        };
        let pole = Se3::new(pole0.rotation, pole0.translation + pole_offset);
        let targets = IkTargets {
            contacts: [
                start.contacts[0],
                start.contacts[1],
                pole * pole_from_palm[0],
                pole * pole_from_palm[1],
            ],
            com_xy,
            pelvis: None,
        };
        let report = ik.solve(&mut q, &targets).map_err(|e| match e {
            SynthError::IkNotConverged { .. } => SynthError::MotionFailed {
                motion: kind.name(),
                time_s: t,
                source: Box::new(e),
            },
            other => other,
        })?;
        worst_report = worst(worst_report, report);
        let com = ik.com(&q)?;
        let mut frame = segments.frame(&q, FrameKind::Normal)?;
        frame.index = Some(i as i64);
        frame.time_ms = (t * 1000.0).round();
        frame.center_of_mass = Some(com);
        frame.foot_contacts = Some(vec![true; mvn::FOOT_CONTACT_LABELS.len()]);
        clip_frames.push(frame);
        times.push(t);
        qs.push(q.clone());
        poles.push(pole);
        coms.push(com);
    }
    let clip = Clip {
        header: header(human, &mut segments, kind)?,
        frames: clip_frames,
        fields: Vec::new(),
    };
    Ok(SynthMotion {
        kind,
        layout: layout.clone(),
        clip,
        times,
        q: qs,
        pole: poles,
        com: coms,
        worst: worst_report,
    })
}

/// World `x` of the heels: the largest `x` of the sole corners at `q` (the human faces `−x`).
fn heel_line(human: &HumanModel, ik: &mut WholeBodyIk, q: &[f64]) -> Result<f64, SynthError> {
    let mut x = f64::NEG_INFINITY;
    for (k, name) in ["RightSole", "LeftSole"].into_iter().enumerate() {
        let surface = human.contact(name).ok_or_else(|| SynthError::ModelMismatch {
            problem: format!("the human model has no contact surface `{name}`"),
        })?;
        let world_from_sole = ik.contact_placement(q, k)?;
        let (a, b) = (surface.half_extent_x, surface.half_extent_y);
        for (cx, cy) in [(-a, -b), (a, -b), (a, b), (-a, b)] {
            x = x.max(world_from_sole.act_point(Vec3::new(cx, cy, 0.0)).x);
        }
    }
    Ok(x)
}

/// The writer settings of the synthetic MVNX files: v4, [`MVNX_DECIMALS`] digits, no joint angles (the
/// readers compute them from the orientations).
pub fn mvnx_options() -> MvnxWriteOptions {
    MvnxWriteOptions {
        version: MvnxVersion::V4,
        decimals: Some(MVNX_DECIMALS),
        joint_angles: AngleOutput::Omit,
    }
}

/// The MVNX v4 document of a motion, in memory.
pub fn mvnx_bytes(motion: &SynthMotion) -> Result<Vec<u8>, SynthError> {
    let name = format!("{}.mvnx", motion.kind.name());
    Ok(write_mvnx_to(Vec::new(), &motion.clip, &mvnx_options(), name)?)
}

/// Writes a motion's MVNX v4 file to `path` (replacing it), under a temporary name renamed when complete
/// ([`crate::report::write_atomic`]): a failed write leaves no partial take.
pub fn write_motion_mvnx(motion: &SynthMotion, path: impl AsRef<Path>) -> Result<(), SynthError> {
    let path = path.as_ref();
    let bytes = mvnx_bytes(motion)?;
    Ok(crate::report::write_atomic(path, &bytes)?)
}
