//! The take check: the shipped takes can drive a scenario; an upper-body take, a seated take and a take off
//! the ground cannot, each with what to do; gaps are warnings.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use mrqp_mocap::check::{IssueKind, Severity, check_take};
use mrqp_mocap::{Clip, Frame, mvn};
use mrqp_spatial::{Mat3, Quat, Vec3};

fn shipped(name: &str) -> Clip {
    let path = mrqp_test_support::workspace_root()
        .join("fixtures")
        .join("mocap")
        .join(format!("{name}.mvnx"));
    mrqp_mocap::mvnx::read_clip(path).unwrap()
}

/// Positions of every segment by forward kinematics of the subject's joint points from the pelvis.
fn forward_kinematics(clip: &Clip, f: &mut Frame) {
    let s = clip.subject();
    for j in &s.joints {
        let pp = s.point(j.parent).unwrap();
        f.position[j.child.segment] =
            f.position[j.parent.segment] + f.orientation[j.parent.segment].rotate(pp);
    }
}

fn refused(clip: &Clip, kind: IssueKind) -> String {
    let r = check_take(clip, Some(1.75));
    assert!(!r.can_drive(), "{r}");
    let i = r
        .issues
        .iter()
        .find(|i| i.kind == kind)
        .unwrap_or_else(|| panic!("{kind:?} not in {r}"));
    assert_eq!(i.severity, Severity::Refusal);
    i.message.clone()
}

#[test]
fn the_shipped_takes_can_drive_a_scenario() {
    for name in ["balance-assist", "pole-placement"] {
        let r = check_take(&shipped(name), Some(1.75));
        // Warnings only: the takes hold still for a second, so frames repeat.
        assert!(r.can_drive(), "{name}: {r}");
        assert!(
            r.issues.iter().all(|i| i.kind == IssueKind::RepeatedFrames),
            "{name}: {r}"
        );
        println!("{name}: {r}");
    }
}

#[test]
fn an_upper_body_take_is_refused_with_what_to_do() {
    // MVN's UpperBody configuration: legs untracked, pelvis fixed at the origin.
    let mut clip = shipped("balance-assist");
    clip.header.subject.configuration = Some("UpperBody".to_string());
    let c = clip.clone();
    for f in &mut clip.frames {
        f.position[0] = Vec3::ZERO;
        f.orientation[0] = Quat::IDENTITY;
        forward_kinematics(&c, f);
    }
    let m = refused(&clip, IssueKind::UpperBodyOnly);
    assert!(m.contains("FullBody"), "{m}");
    // The pelvis alone at the origin tells it too.
    clip.header.subject.configuration = Some("FullBody".to_string());
    refused(&clip, IssueKind::UpperBodyOnly);
}

#[test]
fn a_seated_take_is_refused() {
    let mut clip = shipped("balance-assist");
    let c = clip.clone();
    for f in &mut clip.frames {
        // Thighs forward (hip flexion 90°), shanks vertical, feet flat; then the feet put on the floor.
        for s in 0..mvn::SEGMENT_COUNT {
            f.orientation[s] = Quat::IDENTITY;
        }
        for s in [15, 19] {
            f.orientation[s] = Quat::from_rotation(&Mat3::rot_y(-std::f64::consts::FRAC_PI_2));
        }
        f.position[0] = Vec3::new(0.8, 0.0, 0.0);
        forward_kinematics(&c, f);
        let low = [17, 18, 21, 22]
            .iter()
            .flat_map(|&s| {
                c.subject().segments[s]
                    .points
                    .iter()
                    .map(move |p| (s, p.position))
            })
            .map(|(s, p)| f.point_position(s, p).unwrap().z)
            .fold(f64::INFINITY, f64::min);
        for p in &mut f.position {
            p.z -= low;
        }
    }
    let m = refused(&clip, IssueKind::Seated);
    assert!(m.contains("seated") && m.contains("standing"), "{m}");
}

#[test]
fn a_take_off_the_ground_is_refused() {
    let mut clip = shipped("pole-placement");
    for f in &mut clip.frames {
        for p in &mut f.position {
            p.z += 0.5;
        }
    }
    let m = refused(&clip, IssueKind::OffTheGround);
    assert!(m.contains("above the floor") && m.contains("trim"), "{m}");
}

#[test]
fn gaps_are_warnings_and_cuts_refusals() {
    let mut clip = shipped("balance-assist");
    clip.frames.remove(10);
    let r = check_take(&clip, Some(1.75));
    assert!(r.can_drive(), "{r}");
    assert!(
        r.issues
            .iter()
            .any(|i| i.kind == IssueKind::MissingFrames && i.severity == Severity::Warning)
    );
    let repeated = clip.frames[20].clone();
    clip.frames[21].orientation = repeated.orientation;
    clip.frames[21].position = repeated.position;
    let r = check_take(&clip, Some(1.75));
    assert!(r.issues.iter().any(|i| i.kind == IssueKind::RepeatedFrames));
    // A cut of a second refuses.
    clip.frames.drain(30..100);
    let m = refused(&clip, IssueKind::TimeJump);
    assert!(m.contains("without cuts"), "{m}");
}
