//! Untracked legs held standing: an MVN `UpperBody` take (legs untracked, pelvis at the origin) is refused
//! with advice naming `--legs-standing`; with the legs held standing it is accepted with a note, its feet on
//! the floor, its legs straight below the hips, the upper body as recorded.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use mrqp_mocap::Clip;
use mrqp_mocap::check::{CheckOptions, IssueKind, Severity, check_take, check_take_with, legs_untracked};
use mrqp_mocap::legs::{LEG_SEGMENTS, hold_legs_standing};
use mrqp_spatial::Vec3;

/// The shipped balance-assist take as MVN records it in `UpperBody`: every segment moved with the pelvis to
/// the origin, the configuration named.
fn upper_body() -> Clip {
    let path = mrqp_test_support::workspace_root().join("fixtures/mocap/balance-assist.mvnx");
    let mut clip = mrqp_mocap::mvnx::read_clip(path).unwrap();
    clip.header.subject.configuration = Some("UpperBody".to_string());
    for f in &mut clip.frames {
        let p0 = f.position[0];
        f.position.iter_mut().for_each(|p| *p -= p0);
    }
    clip
}

#[test]
fn an_upper_body_take_with_its_legs_held_standing_is_accepted_with_a_note() {
    let mut clip = upper_body();
    assert!(legs_untracked(&clip));
    let r = check_take(&clip, Some(1.75));
    assert!(!r.can_drive(), "{r}");
    let refusal = r
        .issues
        .iter()
        .find(|i| i.kind == IssueKind::UpperBodyOnly)
        .unwrap();
    assert_eq!(refusal.severity, Severity::Refusal);
    assert!(refusal.message.contains("--legs-standing"), "{}", refusal.message);

    let recorded = clip.clone();
    let held = hold_legs_standing(&mut clip).unwrap();
    println!("{held:?}");
    assert_eq!(held.pelvis_travel_m, 0.0);
    // Standing: the hip at 0.40 to 0.65 of the stature (the check's bounds; 0.530 H standing, Winter).
    assert!(
        (0.40 * 1.75..0.65 * 1.75).contains(&held.pelvis_height_m),
        "{held:?}"
    );
    let r = check_take_with(&clip, Some(1.75), &CheckOptions::legs_standing(true));
    println!("{r}");
    assert!(r.can_drive(), "{r}");
    let note = r
        .issues
        .iter()
        .find(|i| i.kind == IssueKind::UpperBodyOnly)
        .unwrap();
    assert_eq!(note.severity, Severity::Warning);
    assert!(
        r.lowest_foot_m.abs() < 1e-9,
        "the lowest foot point at {} m",
        r.lowest_foot_m
    );
    // The same clip checked as if the legs were tracked is still refused (its configuration says UpperBody).
    assert!(!check_take(&clip, Some(1.75)).can_drive());

    let s = clip.subject().clone();
    for (f, g) in clip.frames.iter().zip(&recorded.frames) {
        // The upper body as recorded (orientations), moved up with the pelvis.
        for k in 0..15 {
            assert_eq!(f.orientation[k], g.orientation[k]);
            let d = f.position[k] - g.position[k];
            assert!(
                (d - Vec3::new(0.0, 0.0, held.pelvis_height_m)).norm() < 1e-12,
                "segment {k}"
            );
        }
        // Each leg straight down: the knee and the ankle below the hip (the identity pose's leg points
        // along -z), the legs' segments all in the first frame's heading.
        for (hip, knee, ankle) in [(15, 16, 17), (19, 20, 21)] {
            for (a, b) in [(hip, knee), (knee, ankle)] {
                let d = f.position[b] - f.position[a];
                let expected = f.orientation[a].rotate(
                    s.segments[a].points[s.segments[a]
                        .point_index(if b == knee {
                            if hip == 15 { "jRightKnee" } else { "jLeftKnee" }
                        } else if hip == 15 {
                            "jRightAnkle"
                        } else {
                            "jLeftAnkle"
                        })
                        .unwrap()]
                    .position,
                );
                assert!((d - expected).norm() < 1e-12);
                assert!(d.z < 0.0);
            }
        }
        for &k in &LEG_SEGMENTS {
            assert_eq!(f.orientation[k], f.orientation[15]);
        }
    }
}

#[test]
fn legs_are_held_only_with_the_subjects_leg_points() {
    // Negative control: without the knee point the standing legs cannot be built; the error names it.
    let mut clip = upper_body();
    clip.header.subject.segments[15]
        .points
        .retain(|p| p.label != "jRightKnee");
    let e = hold_legs_standing(&mut clip).unwrap_err().to_string();
    assert!(e.contains("jRightKnee") && e.contains("RightUpperLeg"), "{e}");
    // A full-body take's legs are tracked.
    let path = mrqp_test_support::workspace_root().join("fixtures/mocap/balance-assist.mvnx");
    assert!(!legs_untracked(&mrqp_mocap::mvnx::read_clip(path).unwrap()));
}
