//! `cargo xtask human`: the generated URDF reads back as the 66-DoF human with the requested mass.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use std::fs;
use std::path::PathBuf;
use std::process::{Command, Output};

use mrqp_dynamics::{Model, RootJoint};
use mrqp_mocap::mvnx::{MvnxWriteOptions, write_mvnx};
use mrqp_mocap::testing::{SyntheticOptions, synthetic_clip};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mrqp-xtask-human-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

fn xtask(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(args)
        .output()
        .unwrap()
}

fn load(path: &PathBuf) -> Model {
    let urdf = mrqp_urdf::load_file(path, RootJoint::FreeFlyer).unwrap();
    Model::compile(&urdf.spec).unwrap()
}

#[test]
fn generated_urdf_reads_back_with_66_dof_and_the_mass() {
    let dir = tmp("plain");
    let out = dir.join("h.urdf");
    let o = xtask(&[
        "human",
        "--height",
        "1.68",
        "--mass",
        "61.5",
        "--sex",
        "female",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        stdout.contains("total mass 61.500000 kg, nq 73, nv 72, 23 segments"),
        "{stdout}"
    );
    let model = load(&out);
    assert_eq!((model.nq, model.nv), (7 + 66, 6 + 66));
    assert!((model.total_mass() - 61.5).abs() < 1e-9, "{}", model.total_mass());
    for link in ["Pelvis", "RightHand", "LeftToe", "Head"] {
        assert!(model.frame_id(link).is_some(), "{link}");
    }
    assert!(model.joint_id("jRightKnee_roty").is_some());
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn segment_points_from_an_mvnx_file_change_the_model() {
    let dir = tmp("mvnx");
    let clip = synthetic_clip(&SyntheticOptions {
        frames: 2,
        ..Default::default()
    })
    .unwrap();
    let mvnx = dir.join("subject.mvnx");
    write_mvnx(&mvnx, &clip, &MvnxWriteOptions::default()).unwrap();
    let (plain, fitted) = (dir.join("plain.urdf"), dir.join("fitted.urdf"));
    let common = ["human", "--height", "1.75", "--mass", "72", "--sex", "male"];
    let o = xtask(&[&common[..], &["--out", plain.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = xtask(
        &[
            &common[..],
            &[
                "--from-mvnx",
                mvnx.to_str().unwrap(),
                "--out",
                fitted.to_str().unwrap(),
            ],
        ]
        .concat(),
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("segment points from"), "{stdout}");

    let (a, b) = (load(&plain), load(&fitted));
    assert_eq!((b.nq, b.nv), (73, 72));
    assert!((b.total_mass() - 72.0).abs() < 1e-9);
    // The knee sits where the file puts it in the upper leg, not where the table does.
    let knee = |m: &Model| {
        let j = m.names.iter().position(|n| n.starts_with("jRightKnee")).unwrap();
        m.joint_placements[j].translation
    };
    let want = clip
        .subject()
        .segments
        .iter()
        .find(|s| s.label == "RightUpperLeg")
        .and_then(|s| s.point("jRightKnee"))
        .unwrap();
    let (ka, kb) = (knee(&a), knee(&b));
    assert!((kb - want).max_abs() < 1e-9, "fitted knee {kb:?}, file {want:?}");
    assert!(
        (ka - want).max_abs() > 1e-4,
        "table knee {ka:?} equals the file's"
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn out_of_range_inputs_are_errors() {
    let dir = tmp("errors");
    let out = dir.join("h.urdf");
    let o = xtask(&[
        "human",
        "--height",
        "3.1",
        "--mass",
        "72",
        "--sex",
        "male",
        "--out",
        out.to_str().unwrap(),
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    // Refused by the command line (a usage error, exit code 2) with the range, before any work.
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("--height") && e.contains("3.1") && e.contains("[1, 2.3] m"),
        "{e}"
    );
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(!out.exists());

    let o = xtask(&[
        "human",
        "--height",
        "1.75",
        "--mass",
        "72",
        "--sex",
        "male",
        "--from-mvnx",
        dir.join("none.mvnx").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("none.mvnx"), "{e}");
    fs::remove_dir_all(&dir).unwrap();
}
