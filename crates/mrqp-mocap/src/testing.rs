//! Synthetic takes with known joint-angle trajectories, for tests and benchmarks.
//!
//! [`synthetic_clip`] builds a clip that is consistent by construction: a plausible 23-segment MVN subject
//! ([`mvn_subject`]), joint angles that are smooth sums of sines ([`joint_angles_at`]), segment orientations from
//! those angles by forward kinematics over the MVN tree in MVN's `jointAngle` convention
//! ([`crate::angles::JointAngleModel::orientations_from_angles`]), and segment positions that close every joint
//! exactly ([`crate::angles::segment_positions`]). The frames' `jointAngle` oracle holds the *known* angles, so a
//! file written from the clip and read back tests the whole chain against ground truth. Velocities and
//! accelerations are central differences of the exact trajectory; foot contacts and the centre of mass are
//! placeholders (a square wave and the mean of the segment origins).
//!
//! Behind the `testing` feature (not for production use); the trajectory parameters are drawn from the
//! workspace's seeded generator, `mrqp_test_support::SplitMix64`.

use crate::angles::{EulerSequence, JointAngleModel, MvnAngleSequence, segment_positions};
use crate::clip::{
    Clip, ClipHeader, ErgonomicJoint, Frame, FrameKind, IsbOffsetSource, Joint, Point, Segment, SegmentPoint,
    SourceFormat, Subject,
};
use crate::error::MocapError;
use crate::mvn;
use mrqp_spatial::{Mat3, Quat, Vec3, log3};
use mrqp_test_support::SplitMix64;
use std::io::Read;

/// Settings of a synthetic take.
#[derive(Clone, Debug, PartialEq)]
pub struct SyntheticOptions {
    /// Number of normal frames.
    pub frames: usize,
    /// Frames per second.
    pub frame_rate: f64,
    /// Seed of the amplitudes, frequencies and phases.
    pub seed: u64,
    /// Largest joint-angle amplitude (degrees); the x slot (the middle angle of Z-X-Y) is kept below 60°.
    pub amplitude_deg: f64,
    /// Whether to fill velocities, accelerations, angular velocities and accelerations.
    pub derivatives: bool,
}

impl Default for SyntheticOptions {
    fn default() -> Self {
        SyntheticOptions {
            frames: 20,
            frame_rate: 60.0,
            seed: 1,
            amplitude_deg: 40.0,
            derivatives: true,
        }
    }
}

/// The points of each segment of a plausible 1.75 m subject, MVN frames (x forward, y left, z up, arms lateral),
/// metres. Each joint point is at the child's origin.
fn segment_points(segment: usize) -> Vec<(&'static str, Vec3)> {
    let v = Vec3::new;
    let side = |left: bool| if left { 1.0 } else { -1.0 };
    match segment {
        0 => vec![
            ("pHipOrigin", v(0.0, 0.0, 0.0)),
            ("jL5S1", v(-0.0002, 0.0, 0.115)),
            ("jRightHip", v(0.0001, -0.0951, 0.0011)),
            ("jLeftHip", v(0.0001, 0.0951, 0.0011)),
            ("pSacrum", v(-0.095, 0.0, 0.06)),
        ],
        1 => vec![
            ("jL5S1", Vec3::ZERO),
            ("jL4L3", v(0.0, 0.0, 0.0933)),
            ("pL5SpinalProcess", v(-0.05, 0.0, 0.04)),
        ],
        2 => vec![
            ("jL4L3", Vec3::ZERO),
            ("jL1T12", v(0.0003, 0.0, 0.0933)),
            ("pL3SpinalProcess", v(-0.05, 0.0, 0.04)),
        ],
        3 => vec![
            ("jL1T12", Vec3::ZERO),
            ("jT9T8", v(0.0, 0.0, 0.1078)),
            ("pT12SpinalProcess", v(-0.06, 0.0, 0.05)),
        ],
        4 => vec![
            ("jT9T8", Vec3::ZERO),
            ("jT1C7", v(-0.0101, 0.0, 0.2256)),
            ("jRightT4Shoulder", v(0.0, -0.0314, 0.1563)),
            ("jLeftT4Shoulder", v(0.0, 0.0314, 0.1563)),
            ("pPX", v(0.11, 0.0, 0.0)),
            ("pIJ", v(0.06, 0.0, 0.18)),
        ],
        5 => vec![("jT1C7", Vec3::ZERO), ("jC1Head", v(0.0, 0.0, 0.1061))],
        6 => vec![
            ("jC1Head", Vec3::ZERO),
            ("pTopOfHead", v(0.0, 0.0, 0.196)),
            ("pBackOfHead", v(-0.09, 0.0, 0.09)),
        ],
        7 | 11 => {
            let s = side(segment == 11);
            let (j0, j1, p) = if s > 0.0 {
                ("jLeftT4Shoulder", "jLeftShoulder", "pLeftAcromion")
            } else {
                ("jRightT4Shoulder", "jRightShoulder", "pRightAcromion")
            };
            vec![
                (j0, Vec3::ZERO),
                (j1, v(0.0, 0.1583 * s, 0.0001)),
                (p, v(-0.005, 0.17 * s, 0.035)),
            ]
        }
        8 | 12 => {
            let s = side(segment == 12);
            let (j0, j1, p) = if s > 0.0 {
                ("jLeftShoulder", "jLeftElbow", "pLeftArmLatEpicondyle")
            } else {
                ("jRightShoulder", "jRightElbow", "pRightArmLatEpicondyle")
            };
            vec![
                (j0, Vec3::ZERO),
                (j1, v(0.0, 0.2637 * s, 0.0)),
                (p, v(0.0, 0.2637 * s, 0.035)),
            ]
        }
        9 | 13 => {
            let s = side(segment == 13);
            let (j0, j1, p) = if s > 0.0 {
                ("jLeftElbow", "jLeftWrist", "pLeftUlnarStyloid")
            } else {
                ("jRightElbow", "jRightWrist", "pRightUlnarStyloid")
            };
            vec![
                (j0, Vec3::ZERO),
                (j1, v(0.0, 0.2511 * s, 0.0)),
                (p, v(0.0, 0.2511 * s, -0.02)),
            ]
        }
        10 | 14 => {
            let s = side(segment == 14);
            let (j0, p) = if s > 0.0 {
                ("jLeftWrist", "pLeftTopOfHand")
            } else {
                ("jRightWrist", "pRightTopOfHand")
            };
            vec![(j0, Vec3::ZERO), (p, v(0.0, 0.18 * s, 0.0))]
        }
        15 | 19 => {
            let s = side(segment == 19);
            let (j0, j1, p) = if s > 0.0 {
                ("jLeftHip", "jLeftKnee", "pLeftPatella")
            } else {
                ("jRightHip", "jRightKnee", "pRightPatella")
            };
            vec![
                (j0, Vec3::ZERO),
                (j1, v(-0.00005, 0.0, -0.3959)),
                (p, v(0.05, 0.0, -0.39)),
            ]
        }
        16 | 20 => {
            let s = side(segment == 20);
            let (j0, j1, p) = if s > 0.0 {
                ("jLeftKnee", "jLeftAnkle", "pLeftLatMalleolus")
            } else {
                ("jRightKnee", "jRightAnkle", "pRightLatMalleolus")
            };
            vec![
                (j0, Vec3::ZERO),
                (j1, v(0.0, 0.0, -0.4163)),
                (p, v(0.0, 0.035 * s, -0.41)),
            ]
        }
        17 | 21 => {
            let left = segment == 21;
            let (j0, j1, h) = if left {
                ("jLeftAnkle", "jLeftBallFoot", "pLeftHeelFoot")
            } else {
                ("jRightAnkle", "jRightBallFoot", "pRightHeelFoot")
            };
            vec![
                (j0, Vec3::ZERO),
                (j1, v(0.1452, 0.0, -0.0805)),
                (h, v(-0.055, 0.0, -0.0805)),
            ]
        }
        _ => {
            let left = segment == 22;
            let (j0, p) = if left {
                ("jLeftBallFoot", "pLeftToe")
            } else {
                ("jRightBallFoot", "pRightToe")
            };
            vec![(j0, Vec3::ZERO), (p, v(0.0635, 0.0, 0.0))]
        }
    }
}

/// A plausible MVN subject (23 segments with points, 22 joints with connectors, v4 names), 60 Hz.
pub fn mvn_subject() -> Subject {
    let segments: Vec<Segment> = (0..mvn::SEGMENT_COUNT)
        .map(|s| Segment {
            label: mvn::SEGMENT_LABELS[s].to_string(),
            id: Some(s as u32 + 1),
            points: segment_points(s)
                .into_iter()
                .map(|(l, p)| Point {
                    label: l.to_string(),
                    position: p,
                })
                .collect(),
        })
        .collect();
    let joints = mvn::JOINTS
        .iter()
        .map(|mj| {
            let find = |s: usize| segments[s].point_index(mj.label_v4).unwrap_or(0);
            Joint {
                label: mj.label_v4.to_string(),
                parent: SegmentPoint {
                    segment: mj.parent,
                    point: find(mj.parent),
                },
                child: SegmentPoint {
                    segment: mj.child,
                    point: find(mj.child),
                },
            }
        })
        .collect();
    Subject {
        label: "Synthetic subject".to_string(),
        frame_rate: 60.0,
        rec_date: Some("Mon Jan 01 00:00:00.000 2024".to_string()),
        original_filename: Some("synthetic.mvn".to_string()),
        configuration: Some("FullBody".to_string()),
        user_scenario: Some("singleLevel".to_string()),
        torso_color: Some("#e96417".to_string()),
        processing_quality: None,
        comment: Some("generated by mrqp-mocap".to_string()),
        segments,
        sensors: ["Pelvis", "T8", "Head", "RightUpperArm", "LeftUpperArm"]
            .iter()
            .map(|s| s.to_string())
            .collect(),
        joints,
        ergonomic_joints: vec![ErgonomicJoint {
            label: "T8_Head".to_string(),
            index: Some(0),
            parent_segment: "T8".to_string(),
            child_segment: "Head".to_string(),
        }],
        foot_contacts: mvn::FOOT_CONTACT_LABELS.iter().map(|s| s.to_string()).collect(),
    }
}

/// The known trajectories: per joint and slot, `bias + amp · sin(2π f t + φ)` (degrees).
#[derive(Clone, Debug)]
pub struct Trajectory {
    params: Vec<[(f64, f64, f64, f64); 3]>,
}

impl Trajectory {
    /// Draws amplitudes (at most `amplitude_deg`, 60° for the x slot), frequencies (0.2-1.5 Hz), phases and biases.
    pub fn new(seed: u64, amplitude_deg: f64) -> Self {
        let mut rng = SplitMix64::new(seed ^ 0x5EED);
        let params = (0..mvn::JOINT_COUNT)
            .map(|_| {
                let mut slot = |max: f64| {
                    let amp = max * (0.3 + 0.7 * rng.uniform());
                    let f = 0.2 + 1.3 * rng.uniform();
                    let phase = core::f64::consts::TAU * rng.uniform();
                    let bias = (rng.uniform() - 0.5) * 0.3 * max;
                    (bias, amp * 0.8, f, phase)
                };
                [
                    slot(amplitude_deg.min(60.0)),
                    slot(amplitude_deg),
                    slot(amplitude_deg),
                ]
            })
            .collect();
        Trajectory { params }
    }

    /// Joint angles (degrees, MVN `jointAngle` convention) at time `t` (s).
    pub fn angles_at(&self, t: f64) -> Vec<Vec3> {
        self.params
            .iter()
            .map(|p| {
                let v =
                    |(b, a, f, ph): (f64, f64, f64, f64)| b + a * (core::f64::consts::TAU * f * t + ph).sin();
                Vec3::new(v(p[0]), v(p[1]), v(p[2]))
            })
            .collect()
    }

    /// Pelvis orientation and position at `t`: a slow walk forward with sway, yaw and small tilts.
    pub fn root_at(&self, t: f64) -> (Quat, Vec3) {
        let yaw = 0.4 * (0.3 * t).sin() + 0.1 * t;
        let pitch = 0.08 * (1.7 * t).sin();
        let roll = 0.05 * (2.3 * t + 0.4).sin();
        let r = Mat3::from_rpy(roll, pitch, yaw);
        let p = Vec3::new(
            0.9 * t + 0.2,
            0.05 * (1.9 * t).sin(),
            0.95 + 0.02 * (3.8 * t).sin(),
        );
        (Quat::from_rotation(&r), p)
    }
}

/// The known joint angles (degrees) at time `t` of the take drawn with `opts`.
pub fn joint_angles_at(opts: &SyntheticOptions, t: f64) -> Vec<Vec3> {
    Trajectory::new(opts.seed, opts.amplitude_deg).angles_at(t)
}

/// Segment orientations and positions of `subject` for the given root pose and joint angles.
pub fn pose_from_angles(
    model: &JointAngleModel,
    subject: &Subject,
    root: (Quat, Vec3),
    angles_deg: &[Vec3],
) -> Result<(Vec<Quat>, Vec<Vec3>), MocapError> {
    let n = subject.segments.len();
    let mut q = vec![Quat::IDENTITY; n];
    let mut p = vec![Vec3::ZERO; n];
    q[0] = root.0;
    p[0] = root.1;
    model.orientations_from_angles(angles_deg, MvnAngleSequence::Zxy, &mut q)?;
    segment_positions(subject, &q, &mut p)?;
    Ok((q, p))
}

/// MVN's ISB offsets for the synthetic subject (the usual arm and hand offsets).
pub fn mvn_isb_offsets() -> Vec<Quat> {
    (0..mvn::SEGMENT_COUNT).map(mvn::default_isb_offset).collect()
}

/// `jointAngleXZY` values (degrees) equivalent to `jointAngle` values `zxy` (same rotation, other sequence).
pub fn zxy_to_xzy(zxy: &[Vec3]) -> Vec<Vec3> {
    zxy.iter()
        .zip(mvn::JOINTS.iter())
        .map(|(a, mj)| {
            let s = mj.sign;
            let (x, y, z) = (
                (a.x * s[0]).to_radians(),
                (a.y * s[1]).to_radians(),
                (a.z * s[2]).to_radians(),
            );
            let r = EulerSequence::ZXY.compose([z, x, y]);
            let [bx, bz, by] = EulerSequence::XZY.decompose(&r);
            Vec3::new(
                bx.to_degrees() * s[0],
                by.to_degrees() * s[1],
                bz.to_degrees() * s[2],
            )
        })
        .collect()
}

/// A synthetic take: consistent poses, the known angles as the `jointAngle` oracle, special frames
/// `identity` and `tpose` (which differ, so that selecting by type is tested).
pub fn synthetic_clip(opts: &SyntheticOptions) -> Result<Clip, MocapError> {
    let mut subject = mvn_subject();
    subject.frame_rate = opts.frame_rate;
    let offsets = mvn_isb_offsets();
    let model = JointAngleModel::new(&subject, &offsets)?;
    let traj = Trajectory::new(opts.seed, opts.amplitude_deg);
    let zero = vec![Vec3::ZERO; mvn::JOINT_COUNT];

    let mut identity = Frame::new(FrameKind::Identity, 0);
    let (q, p) = pose_from_angles(
        &model,
        &subject,
        (Quat::IDENTITY, Vec3::new(0.0, 0.0, 0.95)),
        &zero,
    )?;
    identity.orientation = q;
    identity.position = p;
    let mut tpose = Frame::new(FrameKind::TPose, 0);
    let tpose_root = (Quat::from_axis_angle(Vec3::Z, 0.2), Vec3::new(0.1, 0.0, 0.95));
    let (q, p) = pose_from_angles(&model, &subject, tpose_root, &zero)?;
    tpose.orientation = q;
    tpose.position = p;

    let pose_at = |t: f64| pose_from_angles(&model, &subject, traj.root_at(t), &traj.angles_at(t));
    let h = 1e-3;
    let mut frames = Vec::with_capacity(opts.frames);
    for i in 0..opts.frames {
        let t = i as f64 / opts.frame_rate;
        let (q, p) = pose_at(t)?;
        let mut f = Frame::new(FrameKind::Normal, 0);
        f.index = Some(i as i64);
        f.time_ms = (t * 1000.0).round();
        f.timecode = Some(format!(
            "00:00:{:02}:{:02}",
            (t as u64) % 60,
            i % (opts.frame_rate as usize).max(1)
        ));
        f.epoch_ms = Some(1_700_000_000_000 + f.time_ms as i64);
        if opts.derivatives {
            let (qm, pm) = pose_at(t - h)?;
            let (qp, pp) = pose_at(t + h)?;
            let (qm2, _) = pose_at(t - 2.0 * h)?;
            let (qp2, _) = pose_at(t + 2.0 * h)?;
            let omega = |a: &Quat, b: &Quat, dt: f64| {
                log3(&a.to_rotation().mul_transpose(&b.to_rotation())) * (1.0 / dt)
            };
            f.velocity = Some(pp.iter().zip(&pm).map(|(a, b)| (*a - *b) * (0.5 / h)).collect());
            f.acceleration = Some(
                (0..p.len())
                    .map(|s| (pp[s] - p[s] * 2.0 + pm[s]) * (1.0 / (h * h)))
                    .collect(),
            );
            f.angular_velocity = Some((0..q.len()).map(|s| omega(&qp[s], &qm[s], 2.0 * h)).collect());
            f.angular_acceleration = Some(
                (0..q.len())
                    .map(|s| (omega(&qp2[s], &q[s], 2.0 * h) - omega(&q[s], &qm2[s], 2.0 * h)) * (0.5 / h))
                    .collect(),
            );
        }
        let w = core::f64::consts::TAU * 0.8 * t;
        f.foot_contacts = Some(vec![w.sin() > 0.0, w.sin() > 0.3, w.sin() < 0.0, w.sin() < -0.3]);
        f.center_of_mass = Some(p.iter().fold(Vec3::ZERO, |a, b| a + *b) * (1.0 / p.len() as f64));
        let angles = traj.angles_at(t);
        f.joint_angle_xzy_deg = Some(zxy_to_xzy(&angles));
        f.joint_angle_deg = Some(angles);
        f.orientation = q;
        f.position = p;
        frames.push(f);
    }
    Ok(Clip {
        header: ClipHeader {
            source: SourceFormat::Synthetic,
            mvn_version: Some("2019.0.0".to_string()),
            mvn_build: Some("mrqp synthetic".to_string()),
            comment: Some("synthetic take with known joint angles".to_string()),
            subject,
            isb_offsets: offsets,
            isb_offset_source: IsbOffsetSource::MvnDefault,
            special_frames: vec![identity, tpose],
        },
        frames,
        fields: Vec::new(),
    })
}

/// A `Read` that produces an MVNX document whose one normal frame is repeated `copies` times, without holding
/// more than the pieces in memory: a stand-in for arbitrarily large recordings.
pub struct RepeatedMvnx {
    pieces: [Vec<u8>; 3],
    copies: u64,
    stage: usize,
    pos: usize,
    done_copies: u64,
}

impl RepeatedMvnx {
    /// Built from `clip` (its first frame is repeated) written with `opts`.
    pub fn new(clip: &Clip, opts: &crate::mvnx::MvnxWriteOptions, copies: u64) -> Result<Self, MocapError> {
        let mut one = clip.clone();
        one.frames.truncate(1);
        let with_frame = crate::mvnx::write_mvnx_to(Vec::new(), &one, opts, "<repeated>")?;
        one.frames.clear();
        let without = crate::mvnx::write_mvnx_to(Vec::new(), &one, opts, "<repeated>")?;
        let split = without.len() - b"</frames>\n</subject>\n<securityCode code=\"0\"/>\n</mvnx>\n".len();
        let frame_len = with_frame.len() - without.len();
        Ok(RepeatedMvnx {
            pieces: [
                without[..split].to_vec(),
                with_frame[split..split + frame_len].to_vec(),
                without[split..].to_vec(),
            ],
            copies,
            stage: 0,
            pos: 0,
            done_copies: 0,
        })
    }
    /// Total size in bytes.
    pub fn len(&self) -> u64 {
        self.pieces[0].len() as u64 + self.pieces[1].len() as u64 * self.copies + self.pieces[2].len() as u64
    }
    /// True when the document is empty (never).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl Read for RepeatedMvnx {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        loop {
            if self.stage > 2 {
                return Ok(0);
            }
            if self.stage == 1 && self.done_copies == self.copies {
                self.stage = 2;
                self.pos = 0;
                continue;
            }
            let piece = &self.pieces[self.stage];
            if self.pos < piece.len() {
                let n = (piece.len() - self.pos).min(out.len());
                out[..n].copy_from_slice(&piece[self.pos..self.pos + n]);
                self.pos += n;
                return Ok(n);
            }
            self.pos = 0;
            if self.stage == 1 {
                self.done_copies += 1;
            } else {
                self.stage += 1;
            }
        }
    }
}
