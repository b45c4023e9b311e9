//! Can a take drive a scenario? A check of a clip in MVN's segments (what [`crate::read_take`] returns) before
//! any run: full body tracked, standing on the ground at the start, not seated, frame rate, gaps. Each problem
//! says what to do; [`TakeCheck::can_drive`] is false when one of them refuses the take.
//!
//! The thresholds, with their reasons:
//!
//! * **Upper body only**: MVN's `UpperBody` configuration (the subject's `configuration` attribute), or a
//!   pelvis that never moves more than 1 mm and sits within 5 cm of the origin (MVN fixes the pelvis at the
//!   origin when the legs are not tracked).
//! * **On the ground at the start**: the lowest of the feet's and toes' points in the first frame within
//!   [−5, +10] cm of z = 0 (MVN puts the floor at z = 0, reference §1.3 of `human-and-mocap.md`). Above: off
//!   the ground; below: the floor is elsewhere.
//! * **Pelvis height** in the first frame between 0.40 H and 0.65 H (the hip, greater trochanter, is at 0.530 H
//!   standing, Drillis & Contini via Winter, reference §3.3), H the stature.
//! * **Seated**: the pelvis below 0.40 H with both knees bent more than 60° (a chair puts them near 90°).
//! * **Frame rate** in [20, 2000] Hz (the retargeter's quintic spline needs samples denser than the motion;
//!   MVN records at 60 to 240 Hz).
//! * **Gaps**: frame indices that skip (missing frames) and frames identical to the previous one (repeated)
//!   are reported as warnings (the retargeter interpolates across them); times that do not increase, or jump by
//!   more than 0.25 s, refuse the take.

use crate::clip::Clip;
use crate::mvn;
use std::fmt;

/// How serious a problem is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    /// The take can still drive a scenario.
    Warning,
    /// The take cannot drive a scenario.
    Refusal,
}

/// What the check found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum IssueKind {
    /// Not MVN's 23 segments (feet or legs not found).
    NotMvnSegments,
    /// No normal frames.
    Empty,
    /// Legs not tracked (MVN `UpperBody`, pelvis fixed).
    UpperBodyOnly,
    /// Feet far above the floor.
    OffTheGround,
    /// Feet below the floor.
    BelowTheGround,
    /// Seated (pelvis low, knees bent).
    Seated,
    /// Pelvis height implausible for the stature.
    PelvisHeight,
    /// Frame rate out of range.
    FrameRate,
    /// Frame indices skip.
    MissingFrames,
    /// Frames repeat the previous one.
    RepeatedFrames,
    /// Times go back or jump.
    TimeJump,
}

/// One problem: what, how serious, and what to do.
#[derive(Clone, Debug, PartialEq)]
pub struct Issue {
    /// What.
    pub kind: IssueKind,
    /// How serious.
    pub severity: Severity,
    /// What was found and what to do.
    pub message: String,
}

/// The check's report.
#[derive(Clone, Debug, PartialEq)]
pub struct TakeCheck {
    /// Normal frames.
    pub frames: usize,
    /// Frames per second (the subject's).
    pub frame_rate_hz: f64,
    /// The stature used (m): given, or estimated from the subject's points.
    pub stature_m: Option<f64>,
    /// Pelvis origin height in the first frame (m).
    pub pelvis_height_m: f64,
    /// Lowest foot or toe point in the first frame (m).
    pub lowest_foot_m: f64,
    /// Everything found.
    pub issues: Vec<Issue>,
}

impl TakeCheck {
    /// True when no issue refuses the take.
    pub fn can_drive(&self) -> bool {
        self.issues.iter().all(|i| i.severity != Severity::Refusal)
    }
}

impl fmt::Display for TakeCheck {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} frames at {} Hz, pelvis {:.3} m, lowest foot point {:.3} m, stature {}",
            self.frames,
            self.frame_rate_hz,
            self.pelvis_height_m,
            self.lowest_foot_m,
            self.stature_m
                .map_or("unknown".to_string(), |h| format!("{h:.3} m"))
        )?;
        for i in &self.issues {
            let s = match i.severity {
                Severity::Warning => "warning",
                Severity::Refusal => "cannot serve",
            };
            write!(f, "; {s}: {}", i.message)?;
        }
        Ok(())
    }
}

/// Angle (degrees) between two segments' z axes (the thigh and the shank in the identity pose both point
/// along −z, so this is the knee's flexion).
fn bend_deg(clip_frame: &crate::Frame, a: usize, b: usize) -> f64 {
    let za = clip_frame.orientation[a].rotate(mrqp_spatial::Vec3::Z);
    let zb = clip_frame.orientation[b].rotate(mrqp_spatial::Vec3::Z);
    za.dot(zb).clamp(-1.0, 1.0).acos().to_degrees()
}

/// How a take will be used, for [`check_take_with`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub struct CheckOptions {
    /// The legs are held standing ([`crate::legs::hold_legs_standing`], already applied to the clip): an
    /// upper-body take is then a warning, not a refusal.
    pub legs_standing: bool,
}

impl CheckOptions {
    /// With the legs held standing (or not).
    pub fn legs_standing(legs_standing: bool) -> Self {
        CheckOptions { legs_standing }
    }
}

/// True when the take's legs are not tracked: MVN's `UpperBody` configuration, or a pelvis that stays at
/// the origin (see the module docs).
pub fn legs_untracked(clip: &Clip) -> bool {
    let upper_config = clip
        .subject()
        .configuration
        .as_deref()
        .is_some_and(|c| c.to_ascii_lowercase().contains("upperbody"));
    let Some(first) = clip.frames.first() else {
        return upper_config;
    };
    let Some(&p0) = first.position.first() else {
        return upper_config;
    };
    let pelvis_still = clip
        .frames
        .iter()
        .all(|f| f.position.first().is_some_and(|p| (*p - p0).norm() < 1e-3));
    upper_config || (pelvis_still && p0.norm() < 0.05)
}

/// Checks a take (see the module docs); `stature_m`: the subject's stature when known (else estimated from
/// the subject's points, [`crate::retarget::estimate_height`]).
pub fn check_take(clip: &Clip, stature_m: Option<f64>) -> TakeCheck {
    check_take_with(clip, stature_m, &CheckOptions::default())
}

/// [`check_take`] for a take used as `opts` says (an upper-body take whose legs are held standing is
/// accepted with a note).
pub fn check_take_with(clip: &Clip, stature_m: Option<f64>, opts: &CheckOptions) -> TakeCheck {
    let subject = clip.subject();
    let mut issues = Vec::new();
    let mut push = |kind, severity, message: String| {
        issues.push(Issue {
            kind,
            severity,
            message,
        })
    };
    let mut report = TakeCheck {
        frames: clip.frames.len(),
        frame_rate_hz: subject.frame_rate,
        stature_m: stature_m.or_else(|| crate::retarget::estimate_height(subject)),
        pelvis_height_m: f64::NAN,
        lowest_foot_m: f64::NAN,
        issues: Vec::new(),
    };
    let mvn_ok = subject.segments.len() == mvn::SEGMENT_COUNT
        && subject
            .segments
            .iter()
            .zip(mvn::SEGMENT_LABELS)
            .all(|(s, l)| s.label == l);
    if !mvn_ok {
        push(
            IssueKind::NotMvnSegments,
            Severity::Refusal,
            "the take is not in MVN's 23 segments (feet and legs not found); read it with mrqp_mocap::read_take, \
             which maps BVH skeletons"
                .to_string(),
        );
    }
    if clip.frames.is_empty() {
        push(
            IssueKind::Empty,
            Severity::Refusal,
            "the take has no frames; export the recording again".to_string(),
        );
    }
    if !mvn_ok || clip.frames.is_empty() {
        report.issues = issues;
        return report;
    }
    if !(subject.frame_rate.is_finite() && (20.0..=2000.0).contains(&subject.frame_rate)) {
        push(
            IssueKind::FrameRate,
            Severity::Refusal,
            format!(
                "frame rate {} Hz is outside [20, 2000] Hz; export at MVN's recording rate (60 to 240 Hz)",
                subject.frame_rate
            ),
        );
    }
    let first = &clip.frames[0];
    // Upper body only.
    let upper_config = subject
        .configuration
        .as_deref()
        .is_some_and(|c| c.to_ascii_lowercase().contains("upperbody"));
    let p0 = first.position[0];
    let pelvis_still = clip.frames.iter().all(|f| (f.position[0] - p0).norm() < 1e-3);
    let pelvis_fixed = pelvis_still && p0.norm() < 0.05;
    let why = if upper_config {
        "MVN UpperBody configuration"
    } else {
        "the pelvis stays at the origin"
    };
    if opts.legs_standing {
        push(
            IssueKind::UpperBodyOnly,
            Severity::Warning,
            format!(
                "the legs are not tracked: they are held standing (--legs-standing), the pelvis at the standing \
                 legs' height, {:.3} m",
                p0.z
            ),
        );
    } else if upper_config || pelvis_fixed {
        push(
            IssueKind::UpperBodyOnly,
            Severity::Refusal,
            format!(
                "the legs are not tracked ({why}): a scenario needs the feet and the pelvis; record with MVN's \
                 FullBody configuration, or hold the legs standing under the tracked upper body with \
                 --legs-standing (a scenario file's mocap.legs = \"standing\")"
            ),
        );
    }
    // Feet.
    let mut lowest = f64::INFINITY;
    for s in [17, 18, 21, 22] {
        for p in &subject.segments[s].points {
            if let Some(x) = first.point_position(s, p.position) {
                lowest = lowest.min(x.z);
            }
        }
    }
    report.lowest_foot_m = lowest;
    report.pelvis_height_m = p0.z;
    if (!upper_config && !pelvis_fixed) || opts.legs_standing {
        if lowest > 0.10 {
            push(
                IssueKind::OffTheGround,
                Severity::Refusal,
                format!(
                    "the feet are {lowest:.2} m above the floor (z = 0) in the first frame: the take starts off the \
                     ground (jumping, on a step, or the floor was not calibrated); trim the take to start standing, or \
                     reset the floor height in MVN"
                ),
            );
        } else if lowest < -0.05 {
            push(
                IssueKind::BelowTheGround,
                Severity::Refusal,
                format!(
                    "the feet are {:.2} m below the floor (z = 0) in the first frame; reset the floor height in MVN",
                    -lowest
                ),
            );
        }
        if let Some(h) = report.stature_m {
            let ratio = p0.z / h;
            let knees = bend_deg(first, 15, 16).min(bend_deg(first, 19, 20));
            if ratio < 0.40 && knees > 60.0 {
                push(
                    IssueKind::Seated,
                    Severity::Refusal,
                    format!(
                        "the subject is seated at the start (pelvis at {:.2} H, knees bent {knees:.0}°): the scenarios \
                         need a standing person; trim the take to start standing",
                        ratio
                    ),
                );
            } else if !(0.40..=0.65).contains(&ratio) && lowest.abs() <= 0.10 {
                push(
                    IssueKind::PelvisHeight,
                    Severity::Refusal,
                    format!(
                        "the pelvis is at {:.2} m, {ratio:.2} of the stature {h:.2} m (standing: about 0.53): the \
                         stature or the length unit is wrong; give the stature (--height) or the file's unit",
                        p0.z
                    ),
                );
            }
        }
    }
    // Gaps.
    let (mut missing, mut repeated) = (0usize, 0usize);
    for w in clip.frames.windows(2) {
        if let (Some(a), Some(b)) = (w[0].index, w[1].index)
            && b > a + 1
        {
            missing += (b - a - 1) as usize;
        }
        if w[0].orientation == w[1].orientation && w[0].position == w[1].position {
            repeated += 1;
        }
        let dt = w[1].time_ms - w[0].time_ms;
        if w[1].index.is_none() || w[0].index.is_none() {
            if dt <= 0.0 || dt > 250.0 {
                push(
                    IssueKind::TimeJump,
                    Severity::Refusal,
                    format!(
                        "time goes from {} ms to {} ms: export the take again without cuts",
                        w[0].time_ms, w[1].time_ms
                    ),
                );
                break;
            }
        } else if let (Some(a), Some(b)) = (w[0].index, w[1].index)
            && (b <= a || (b - a) as f64 / subject.frame_rate > 0.25)
        {
            push(
                IssueKind::TimeJump,
                Severity::Refusal,
                format!(
                    "frame {a} is followed by frame {b}: the take is cut or reordered; export it again without cuts"
                ),
            );
            break;
        }
    }
    if missing > 0 {
        push(
            IssueKind::MissingFrames,
            Severity::Warning,
            format!("{missing} frames are missing (indices skip); they are interpolated"),
        );
    }
    if repeated > 0 {
        push(
            IssueKind::RepeatedFrames,
            Severity::Warning,
            format!("{repeated} frames repeat the previous one (a stalled stream?); the motion stops there"),
        );
    }
    report.issues = issues;
    report
}
