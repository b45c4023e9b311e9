//! Scenarios from non-MVN BVH skeletons: the balance-assist take written as a CMU-style and a Mixamo-style
//! BVH (`mrqp_mocap::convention`), mapped back onto MVN's segments by the skeleton map and run for 3 s of
//! motion (kinematic, 200 Hz), give the MVNX run's figures within stated tolerances; wrong `--mocap-up` /
//! `--mocap-unit` overrides are refused before any tick.
//!
//! Why the figures differ at all: the skeleton map interpolates the segments the conventions do not have
//! (MVN's L5, L3, T12 along the spine; the neck and the clavicles where a convention has fewer joints), and
//! those differ from the recorded ones by up to 16° (`mrqp-mocap`'s `tests/skeleton.rs`); the hands, feet
//! and pelvis come straight from the file. So the reconstructed trunk leans slightly differently, which
//! moves the human's CoM by millimetres and changes the pull the robot feels.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use std::path::{Path, PathBuf};

use mrqp_mocap::convention::{BvhConvention, ConventionOptions, write_convention_bvh};
use mrqp_scenario::run::{MocapInput, RunOptions, RunResult, ScenarioError, run};

fn options(mocap: &Path, input: MocapInput) -> RunOptions {
    RunOptions {
        mocap_input: input,
        height_m: Some(1.75),
        max_motion_s: Some(MOTION_S),
        ..RunOptions::new(
            "balance-assist",
            mrqp_test_support::model_urdf_path("jvrc1").unwrap_or_else(|e| panic!("{e}")),
            mocap.to_path_buf(),
        )
    }
}

/// Seconds of the take run: past its first second of standing still, into the lean.
const MOTION_S: f64 = 3.0;

fn fixture() -> PathBuf {
    take("balance-assist")
}

fn take(name: &str) -> PathBuf {
    mrqp_test_support::workspace_root().join(format!("fixtures/mocap/{name}.mvnx"))
}

/// The shipped take as a BVH of `convention` in `unit` (m per file unit).
fn write(dir: &Path, convention: BvhConvention, unit: f64) -> PathBuf {
    write_take(dir, &fixture(), convention, unit)
}

fn write_take(dir: &Path, mvnx: &Path, convention: BvhConvention, unit: f64) -> PathBuf {
    let clip = mrqp_mocap::mvnx::read_clip(mvnx).unwrap();
    let bytes = write_convention_bvh(
        Vec::new(),
        &clip,
        &ConventionOptions {
            convention,
            length_unit_m: unit,
            arm_drop_deg: 0.0,
            stature_m: 1.75,
        },
    )
    .unwrap();
    let stem = mvnx.file_stem().unwrap().to_string_lossy();
    let path = dir.join(format!("{stem}-{convention:?}.bvh"));
    std::fs::write(&path, bytes).unwrap();
    path
}

/// (hands max, CoM error max, robot margin min, human margin min, largest |pull|) of a run.
fn figures(r: &RunResult) -> [f64; 5] {
    let mut f = [0.0, 0.0, f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY];
    for t in &r.ticks {
        f[0] = f[0].max(t.hand_error);
        f[1] = f[1].max(t.com_error);
        f[2] = f[2].min(t.robot_margin);
        f[3] = f[3].min(t.human_margin);
        f[4] = f[4].max(t.pull_force.abs());
    }
    f
}

#[test]
fn cmu_and_mixamo_bvh_drive_the_scenario_like_the_mvnx() {
    let dir = tempfile::tempdir().unwrap();
    let mvnx = run(&options(&fixture(), MocapInput::default()), None).unwrap();
    assert!(mvnx.stopped.is_none());
    let want = figures(&mvnx);
    // Tolerances: 5 mm on the hands, CoM and margins, 2 N on the pull (5 % of its 39 N peak here), for the
    // interpolated trunk (see the module docs); measured: 0.03 mm, 0.03 mm, 1.2 mm, 0.3 mm, 0.24 N.
    let tolerance = [0.005, 0.005, 0.005, 0.005, 2.0];
    let names = [
        "hand error max",
        "CoM error max",
        "robot margin min",
        "human margin min",
        "pull max",
    ];
    // CMU's files are in its ASF unit (1/0.45 inch), Mixamo's in centimetres.
    for (convention, unit) in [(BvhConvention::Cmu, 0.0254 / 0.45), (BvhConvention::Mixamo, 0.01)] {
        let bvh = write(dir.path(), convention, unit);
        let r = run(&options(&bvh, MocapInput::default()), None).unwrap();
        assert!(r.stopped.is_none(), "{convention:?}: {:?}", r.stopped);
        assert_eq!(r.ticks.len(), mvnx.ticks.len());
        let got = figures(&r);
        for i in 0..5 {
            println!(
                "{convention:?} {:18} MVNX {:9.5}  BVH {:9.5}  |diff| {:8.5}  tolerance {}",
                names[i],
                want[i],
                got[i],
                (want[i] - got[i]).abs(),
                tolerance[i]
            );
        }
        for i in 0..5 {
            assert!(
                (want[i] - got[i]).abs() <= tolerance[i],
                "{convention:?} {}: MVNX {} vs BVH {}",
                names[i],
                want[i],
                got[i]
            );
        }
    }
    // Negative control: another motion (the pole-placement take) as Mixamo BVH fails the comparison.
    let other = write_take(dir.path(), &take("pole-placement"), BvhConvention::Mixamo, 0.01);
    let r = run(&options(&other, MocapInput::default()), None).unwrap();
    let got = figures(&r);
    let off: Vec<&str> = (0..5)
        .filter(|&i| (want[i] - got[i]).abs() > tolerance[i])
        .map(|i| names[i])
        .collect();
    println!("another motion differs in {off:?}: {got:?} vs {want:?}");
    assert!(
        !off.is_empty(),
        "another motion passed the comparison: {got:?} vs {want:?}"
    );
}

#[test]
fn wrong_up_axis_and_unit_overrides_are_refused_before_any_tick() {
    let dir = tempfile::tempdir().unwrap();
    let bvh = write(dir.path(), BvhConvention::Mixamo, 0.01);
    let mut up = MocapInput::default();
    up.skeleton.up = Some(mrqp_mocap::UpAxis::Z);
    let mut unit = MocapInput::default();
    unit.skeleton.length_unit_m = Some(0.001);
    for (what, input) in [("--mocap-up z", up), ("--mocap-unit mm", unit)] {
        match run(&options(&bvh, input), None) {
            Err(e @ (ScenarioError::TakeCannotDrive { .. } | ScenarioError::Mocap(_))) => {
                println!("{what}: {e}");
            }
            Err(e) => panic!("{what}: refused for another reason: {e}"),
            Ok(_) => panic!("{what}: the wrong override ran"),
        }
    }
    // The right overrides run (the control).
    let mut right = MocapInput::default();
    right.skeleton.up = Some(mrqp_mocap::UpAxis::Y);
    right.skeleton.length_unit_m = Some(0.01);
    let mut o = options(&bvh, right);
    o.max_motion_s = Some(0.2);
    assert!(run(&o, None).unwrap().stopped.is_none());
}
