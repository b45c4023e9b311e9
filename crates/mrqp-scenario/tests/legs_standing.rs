//! A scenario from an MVN `UpperBody` take (legs untracked, pelvis at the origin; made from the shipped
//! balance-assist take): refused without `--legs-standing` (the advice names it), run with the legs held
//! standing (`MocapInput::legs_standing`) with the robot and the reconstructed human balanced.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use std::path::{Path, PathBuf};

use mrqp_scenario::run::{MocapInput, RunOptions, ScenarioError, run};

fn options(mocap: &Path, legs_standing: bool) -> RunOptions {
    let mut mocap_input = MocapInput::default();
    mocap_input.legs_standing = legs_standing;
    RunOptions {
        mocap_input,
        height_m: Some(1.75),
        max_motion_s: Some(1.5),
        ..RunOptions::new(
            "balance-assist",
            mrqp_test_support::model_urdf_path("jvrc1").unwrap_or_else(|e| panic!("{e}")),
            mocap.to_path_buf(),
        )
    }
}

/// The shipped take as MVN records it in `UpperBody`, written as MVNX under `dir`.
fn upper_body_take(dir: &Path) -> PathBuf {
    let path = mrqp_test_support::workspace_root().join("fixtures/mocap/balance-assist.mvnx");
    let mut clip = mrqp_mocap::mvnx::read_clip(path).unwrap();
    clip.header.subject.configuration = Some("UpperBody".to_string());
    for f in &mut clip.frames {
        let p0 = f.position[0];
        f.position.iter_mut().for_each(|p| *p -= p0);
    }
    let out = dir.join("upper-body.mvnx");
    mrqp_mocap::write_mvnx(&out, &clip, &mrqp_mocap::MvnxWriteOptions::default()).unwrap();
    out
}

#[test]
fn an_upper_body_take_runs_with_its_legs_held_standing_and_is_refused_without() {
    let dir = tempfile::tempdir().unwrap();
    let take = upper_body_take(dir.path());
    match run(&options(&take, false), None) {
        Err(e @ ScenarioError::TakeCannotDrive { .. }) => {
            let e = e.to_string();
            assert!(e.contains("--legs-standing") && e.contains("FullBody"), "{e}");
        }
        Err(e) => panic!("refused for another reason: {e}"),
        Ok(_) => panic!("an upper-body take ran without --legs-standing"),
    }
    let r = run(&options(&take, true), None).unwrap();
    assert!(r.stopped.is_none(), "{:?}", r.stopped);
    let (robot, human, com_error) = r
        .ticks
        .iter()
        .fold((f64::INFINITY, f64::INFINITY, 0.0f64), |a, t| {
            (
                a.0.min(t.robot_margin),
                a.1.min(t.human_margin),
                a.2.max(t.com_error),
            )
        });
    println!(
        "{} ticks, robot CoM margin min {robot:.4} m, human {human:.4} m, human CoM error max {com_error:.4} m",
        r.ticks.len()
    );
    assert!(
        robot > 0.0 && human > 0.0,
        "balanced: robot {robot}, human {human}"
    );
    // The reconstruction follows the held legs and the recorded upper body (the run stops at 0.25 m).
    assert!(com_error < 0.05, "{com_error}");
}
