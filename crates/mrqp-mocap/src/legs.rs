//! Untracked legs held standing: a take recorded with MVN's `UpperBody` configuration (the legs not tracked,
//! the pelvis fixed at the origin) made able to drive a scenario, on request (`--legs-standing`, a scenario
//! file's `mocap.legs = "standing"`).
//!
//! Every frame's eight leg segments (upper legs, lower legs, feet, toes) are replaced by the standing pose:
//! each leg straight below its hip, its segments in MVN's identity orientation (segment axes along the
//! world's, reference §1.3 of `human-and-mocap.md`) turned by the pelvis' heading in the first frame. The
//! hips stay where the recorded pelvis puts them. The pelvis origin (and the upper body with it) is raised to the height at which the
//! standing legs, of the subject's own segment lengths (its points, scaled to its stature), put the lowest
//! foot or toe point of the first frame on the floor (z = 0); its horizontal motion is the take's (held when
//! the pelvis never moves, as in `UpperBody` takes). Velocities and accelerations of the leg segments, when
//! the take has them, become the pelvis' horizontal ones with no rotation.

use crate::clip::Clip;
use crate::error::MocapError;
use mrqp_spatial::{Quat, Vec3};

/// The eight leg segments (MVN indices): right upper leg, lower leg, foot, toe, then the left ones.
pub const LEG_SEGMENTS: [usize; 8] = [15, 16, 17, 18, 19, 20, 21, 22];

/// What [`hold_legs_standing`] did.
#[derive(Clone, Debug, PartialEq)]
pub struct LegsStanding {
    /// Height of the pelvis origin put on every frame (m).
    pub pelvis_height_m: f64,
    /// The pelvis' heading in the first frame, which the legs keep (rad, about z from the world's x).
    pub heading_rad: f64,
    /// Largest horizontal travel of the pelvis in the take (m): 0 when the take's pelvis is held.
    pub pelvis_travel_m: f64,
}

/// The point `label` of segment `s` (segment frame, m), or an error naming it.
fn point(clip: &Clip, s: usize, label: &str) -> Result<Vec3, MocapError> {
    let seg = &clip.subject().segments[s];
    seg.point(label).ok_or_else(|| MocapError::InvalidClip {
        problem: format!(
            "segment {} has no point {label}: the legs cannot be held standing without the subject's leg \
             points (export the MVNX with its segment points)",
            seg.label
        ),
    })
}

/// Replaces the legs of every frame of an MVN take (23 segments, MVN order) by the standing pose (see the
/// module docs). Errors: not MVN's segments, no frames, or a leg point missing from the subject.
pub fn hold_legs_standing(clip: &mut Clip) -> Result<LegsStanding, MocapError> {
    let subject = clip.subject();
    let mvn_ok = subject.segments.len() == crate::mvn::SEGMENT_COUNT
        && subject
            .segments
            .iter()
            .zip(crate::mvn::SEGMENT_LABELS)
            .all(|(s, l)| s.label == l);
    if !mvn_ok {
        return Err(MocapError::InvalidClip {
            problem: "the legs can be held standing only in MVN's 23 segments; read the take with \
                      mrqp_mocap::read_take"
                .to_string(),
        });
    }
    let Some(first) = clip.frames.first() else {
        return Err(MocapError::InvalidClip {
            problem: "the take has no frames; export the recording again".to_string(),
        });
    };
    // Per side: the hip in the pelvis, knee in the upper leg, ankle in the lower leg, ball of the foot in the
    // foot.
    let mut chain = [[Vec3::ZERO; 4]; 2];
    for (side, (name, base)) in [("Right", 15usize), ("Left", 19)].into_iter().enumerate() {
        chain[side] = [
            point(clip, 0, &format!("j{name}Hip"))?,
            point(clip, base, &format!("j{name}Knee"))?,
            point(clip, base + 1, &format!("j{name}Ankle"))?,
            point(clip, base + 2, &format!("j{name}BallFoot"))?,
        ];
    }
    let forward = first.orientation[0].rotate(Vec3::X);
    let heading = forward.y.atan2(forward.x);
    let yaw = Quat::from_axis_angle(Vec3::Z, heading);
    // The leg segments' origins below the pelvis origin for a pelvis orientation `qp`.
    let legs = |qp: Quat| {
        let mut origins = [Vec3::ZERO; 8];
        for (side, c) in chain.iter().enumerate() {
            let hip = qp.rotate(c[0]);
            let knee = hip + yaw.rotate(c[1]);
            let ankle = knee + yaw.rotate(c[2]);
            let ball = ankle + yaw.rotate(c[3]);
            origins[side * 4..side * 4 + 4].copy_from_slice(&[hip, knee, ankle, ball]);
        }
        origins
    };
    // The pelvis height: the lowest foot or toe point of the first frame on the floor.
    let o = legs(first.orientation[0]);
    let mut lowest = f64::INFINITY;
    for (k, s) in LEG_SEGMENTS.iter().enumerate() {
        if matches!(s, 17 | 18 | 21 | 22) {
            for p in &subject.segments[*s].points {
                lowest = lowest.min((o[k] + yaw.rotate(p.position)).z);
            }
        }
    }
    if !(lowest.is_finite() && lowest < 0.0) {
        return Err(MocapError::InvalidClip {
            problem: format!(
                "the subject's standing legs do not reach below the pelvis (lowest foot point {lowest:.3} m); \
                 check the subject's segment points"
            ),
        });
    }
    let height = -lowest;
    let p0 = first.position[0];
    let mut travel: f64 = 0.0;
    for f in &mut clip.frames {
        let pelvis = Vec3::new(f.position[0].x, f.position[0].y, height);
        travel = travel.max(Vec3::new(pelvis.x - p0.x, pelvis.y - p0.y, 0.0).norm());
        // The upper body moves with the pelvis.
        let lift = pelvis - f.position[0];
        for s in 0..LEG_SEGMENTS[0] {
            f.position[s] += lift;
        }
        let o = legs(f.orientation[0]);
        for (k, &s) in LEG_SEGMENTS.iter().enumerate() {
            f.orientation[s] = yaw;
            f.position[s] = pelvis + o[k];
        }
        let horizontal = |v: Vec3| Vec3::new(v.x, v.y, 0.0);
        if let Some(v) = f.velocity.as_mut() {
            v[0] = horizontal(v[0]);
            for &s in &LEG_SEGMENTS {
                v[s] = v[0];
            }
        }
        if let Some(a) = f.acceleration.as_mut() {
            a[0] = horizontal(a[0]);
            for &s in &LEG_SEGMENTS {
                a[s] = a[0];
            }
        }
        for w in [f.angular_velocity.as_mut(), f.angular_acceleration.as_mut()]
            .into_iter()
            .flatten()
        {
            for &s in &LEG_SEGMENTS {
                w[s] = Vec3::ZERO;
            }
        }
        // The file's own angles and contacts describe the untracked legs: dropped.
        f.joint_angle_deg = None;
        f.joint_angle_xzy_deg = None;
        f.foot_contacts = None;
        f.center_of_mass = None;
    }
    Ok(LegsStanding {
        pelvis_height_m: height,
        heading_rad: heading,
        pelvis_travel_m: travel,
    })
}
