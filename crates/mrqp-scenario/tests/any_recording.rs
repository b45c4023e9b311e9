//! Scenarios driven by recordings other than MVNX: MVN's BVH export of a shipped take, and generic BVH
//! skeletons (CMU, Mixamo, a Z-up rig) made from it; the take check before a run.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use std::path::{Path, PathBuf};

use mrqp_mocap::bvh::{BvhWriteOptions, write_bvh};
use mrqp_scenario::run::{RunOptions, run_scenario};

fn fixture(name: &str) -> PathBuf {
    mrqp_test_support::workspace_root()
        .join("fixtures")
        .join("mocap")
        .join(format!("{name}.mvnx"))
}

fn options(mocap: &Path, seconds: f64) -> RunOptions {
    RunOptions {
        height_m: Some(1.75),
        max_motion_s: Some(seconds),
        ..RunOptions::new(
            "balance-assist",
            mrqp_test_support::model_urdf_path("jvrc1").unwrap_or_else(|e| panic!("{e}")),
            mocap.to_path_buf(),
        )
    }
}

/// MVN's BVH export of the balance-assist take: MVN's joint names, Y-up, centimetres, `Yrotation Xrotation
/// Zrotation`, the T-pose as the first motion line (reference §1.9), under a name without the `.bvh`
/// extension (the format is read from the content).
fn mvn_bvh_export(dir: &Path) -> PathBuf {
    let clip = mrqp_mocap::mvnx::read_clip(fixture("balance-assist")).unwrap();
    let path = dir.join("balance-assist-export.txt");
    let opts = BvhWriteOptions {
        tpose_first: true,
        ..BvhWriteOptions::default()
    };
    write_bvh(&path, &clip, &opts).unwrap();
    path
}

#[test]
fn a_scenario_runs_from_mvn_bvh_export_like_from_the_mvnx() {
    let dir = tempfile::tempdir().unwrap();
    let bvh = mvn_bvh_export(dir.path());
    let clip = mrqp_mocap::read_take(&bvh, &Default::default()).unwrap();
    // The T-pose line is recognised and not played.
    let mvnx = mrqp_mocap::mvnx::read_clip(fixture("balance-assist")).unwrap();
    assert_eq!(clip.frames.len(), mvnx.frames.len());
    assert!(clip.tpose().is_some());

    let a = run_scenario(
        &options(&fixture("balance-assist"), 1.0),
        &dir.path().join("mvnx"),
    )
    .unwrap();
    let b = run_scenario(&options(&bvh, 1.0), &dir.path().join("bvh")).unwrap();
    assert!(
        b.runs.iter().all(|r| r.stopped.is_none()),
        "{:?}",
        b.runs[0].stopped
    );
    let (sa, sb) = (&a.summary, &b.summary);
    assert_eq!(sa.ticks, sb.ticks);
    // What differs between the two inputs: BVH stores no landmarks, so the BVH subject has the joint
    // centres only and the generated human takes its palm centres (pRightHandPalm, pLeftHandPalm, which the
    // MVNX gives) from its own anthropometry; the orientations agree to the text precision. Tolerances: 5 mm
    // on positions (the palm centres move by a few millimetres), 2 N on the pull (1 % of its peak).
    let close = |what: &str, x: f64, y: f64, tol: f64| {
        assert!(
            (x - y).abs() <= tol,
            "{what}: MVNX {x} vs BVH {y} (tolerance {tol})"
        );
    };
    close(
        "human hand error max",
        sa.human_tracking_error_m.hands_max,
        sb.human_tracking_error_m.hands_max,
        0.005,
    );
    close(
        "human CoM error max",
        sa.human_tracking_error_m.com_max,
        sb.human_tracking_error_m.com_max,
        0.005,
    );
    close(
        "robot CoM margin min",
        sa.robot_com_margin_m.min,
        sb.robot_com_margin_m.min,
        0.005,
    );
    close(
        "human CoM margin min",
        sa.human_com_margin_m.min,
        sb.human_com_margin_m.min,
        0.005,
    );
    close(
        "pull force max",
        sa.robot_pull_force_n.max,
        sb.robot_pull_force_n.max,
        2.0,
    );
    close(
        "robot CoM backward shift",
        sa.robot_com_backward_shift_m,
        sb.robot_com_backward_shift_m,
        0.005,
    );
    println!(
        "MVNX vs MVN BVH: hands max {} / {}, CoM max {} / {}, pull max {} / {}, robot margin {} / {}",
        sa.human_tracking_error_m.hands_max,
        sb.human_tracking_error_m.hands_max,
        sa.human_tracking_error_m.com_max,
        sb.human_tracking_error_m.com_max,
        sa.robot_pull_force_n.max,
        sb.robot_pull_force_n.max,
        sa.robot_com_margin_m.min,
        sb.robot_com_margin_m.min
    );
}

#[test]
fn a_file_that_is_neither_format_says_what_to_give_once() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("take.bvh");
    std::fs::write(&bad, "this is neither").unwrap();
    let e = mrqp_scenario::run::run(&options(&bad, 1.0), None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("MVNX") && e.contains("BVH"), "{e}");
    // The advice is given once.
    assert_eq!(e.matches("give").count(), 1, "{e}");
}

/// The balance-assist take changed by `edit` (every frame), written as MVNX under `dir`.
fn edited_take(dir: &Path, name: &str, edit: impl Fn(&mut mrqp_mocap::Frame)) -> PathBuf {
    let mut clip = mrqp_mocap::mvnx::read_clip(fixture("balance-assist")).unwrap();
    clip.frames.iter_mut().for_each(edit);
    let path = dir.join(format!("{name}.mvnx"));
    mrqp_mocap::write_mvnx(&path, &clip, &mrqp_mocap::MvnxWriteOptions::default()).unwrap();
    path
}

#[test]
fn a_take_that_cannot_serve_is_refused_before_any_tick_saying_what_to_do() {
    use mrqp_scenario::run::ScenarioError;
    let dir = tempfile::tempdir().unwrap();
    // Legs untracked (MVN's UpperBody: the pelvis fixed at the origin, the rest hanging from it), and the
    // whole subject half a metre above the floor.
    let upper_body = edited_take(dir.path(), "upper-body", |f| {
        let p0 = f.position[0];
        f.position.iter_mut().for_each(|p| *p -= p0);
    });
    let off_ground = edited_take(dir.path(), "off-ground", |f| {
        f.position.iter_mut().for_each(|p| p.z += 0.5);
    });
    for (take, says) in [(&upper_body, "FullBody"), (&off_ground, "floor")] {
        match mrqp_scenario::run::run(&options(take, 1.0), None) {
            Err(e @ ScenarioError::TakeCannotDrive { .. }) => {
                let e = e.to_string();
                assert!(e.contains(&take.display().to_string()) && e.contains(says), "{e}");
            }
            Err(e) => panic!("{}: refused for another reason: {e}", take.display()),
            Ok(_) => panic!("{} ran", take.display()),
        }
    }
    // The shipped take, unchanged, passes the check and runs (the negative control).
    let same = edited_take(dir.path(), "same", |_| {});
    let r = mrqp_scenario::run::run(&options(&same, 0.2), None).unwrap();
    assert!(r.stopped.is_none());
}
