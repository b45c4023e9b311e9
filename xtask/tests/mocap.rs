//! `cargo xtask mocap info` and `cargo xtask mocap angles` on small takes written by the crate's writers.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use mrqp_mocap::bvh::{BvhWriteOptions, write_bvh};
use mrqp_mocap::mvnx::{MvnxWriteOptions, write_mvnx};
use mrqp_mocap::testing::{SyntheticOptions, synthetic_clip};
use mrqp_mocap::{Clip, MvnAngleSequence};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mrqp-xtask-mocap-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

fn xtask(args: &[&Path]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(args)
        .output()
        .unwrap()
}

fn take() -> Clip {
    synthetic_clip(&SyntheticOptions {
        frames: 12,
        frame_rate: 60.0,
        ..Default::default()
    })
    .unwrap()
}

fn line<'a>(text: &'a str, key: &str) -> &'a str {
    text.lines()
        .find(|l| l.starts_with(key))
        .unwrap_or_else(|| panic!("no `{key}` line in:\n{text}"))
}

#[test]
fn info_summarises_mvnx_and_bvh() {
    let dir = tmp("info");
    let clip = take();
    let mvnx = dir.join("take.mvnx");
    write_mvnx(&mvnx, &clip, &MvnxWriteOptions::default()).unwrap();
    // A BVH file with a misleading extension: the format comes from the content.
    let bvh = dir.join("take.txt");
    write_bvh(&bvh, &clip, &BvhWriteOptions::default()).unwrap();

    let o = xtask(&[Path::new("mocap"), Path::new("info"), &mvnx]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(line(&out, "format:").contains("MVNX v4"), "{out}");
    assert!(line(&out, "subject:").contains("Synthetic subject"), "{out}");
    assert!(line(&out, "frame rate:").contains("60 Hz"), "{out}");
    assert!(line(&out, "frames:").contains("12 normal"), "{out}");
    assert!(line(&out, "duration:").contains("0.200 s"), "{out}");
    assert!(
        line(&out, "segments:").starts_with("segments:       23: Pelvis, L5"),
        "{out}"
    );
    assert!(line(&out, "fields:").contains("orientation, position"), "{out}");

    let o = xtask(&[Path::new("mocap"), Path::new("info"), &bvh]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(line(&out, "format:").contains("BVH (MVN skeleton)"), "{out}");
    assert!(line(&out, "frames:").contains("12 normal"), "{out}");
    assert!(line(&out, "segments:").contains("23:"), "{out}");
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn angles_writes_the_joint_angle_csv() {
    let dir = tmp("angles");
    let clip = take();
    let mvnx = dir.join("take.mvnx");
    write_mvnx(&mvnx, &clip, &MvnxWriteOptions::default()).unwrap();
    let csv = dir.join("angles.csv");
    let o = xtask(&[
        Path::new("mocap"),
        Path::new("angles"),
        &mvnx,
        Path::new("--out"),
        &csv,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("(12 frames)"));

    let text = fs::read_to_string(&csv).unwrap();
    let rows: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 1 + 12);
    assert_eq!(rows[0].len(), 2 + 3 * 22);
    assert_eq!(
        &rows[0][..5],
        ["frame", "time_ms", "jL5S1_x", "jL5S1_y", "jL5S1_z"]
    );
    // The angles are computed from the orientations; the synthetic take's oracle holds the known ones.
    let model = mrqp_mocap::JointAngleModel::new(clip.subject(), &clip.header.isb_offsets).unwrap();
    for (f, row) in clip.frames.iter().zip(&rows[1..]) {
        let oracle = f.joint_angle_deg.as_ref().unwrap();
        let mine = model.compute(f, MvnAngleSequence::Zxy).unwrap();
        for j in 0..22 {
            for (k, want) in [oracle[j].x, oracle[j].y, oracle[j].z].into_iter().enumerate() {
                let got: f64 = row[2 + 3 * j + k].parse().unwrap();
                assert!(
                    (got - want).abs() < 0.05,
                    "joint {j} axis {k}: {got} vs oracle {want}"
                );
                let exact = [mine[j].x, mine[j].y, mine[j].z][k];
                assert!(
                    (got - exact).abs() <= 5e-7,
                    "joint {j} axis {k}: {got} vs {exact}"
                );
            }
        }
    }
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn errors_name_the_file_and_line() {
    let dir = tmp("errors");
    let clip = take();
    let mvnx = dir.join("take.mvnx");
    write_mvnx(&mvnx, &clip, &MvnxWriteOptions::default()).unwrap();
    let text = fs::read_to_string(&mvnx).unwrap();
    let cut = dir.join("cut.mvnx");
    fs::write(&cut, &text[..text.len() * 2 / 3]).unwrap();

    for args in [
        vec![Path::new("mocap"), Path::new("info"), &cut],
        vec![
            Path::new("mocap"),
            Path::new("angles"),
            &cut,
            Path::new("--out"),
            &dir.join("a.csv"),
        ],
    ] {
        let o = xtask(&args);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{e}");
        let at = format!("{}:", cut.display());
        assert!(e.contains(&at) && e.contains("truncated"), "{e}");
        assert!(!e.contains("panicked"), "{e}");
    }
    assert!(!dir.join("a.csv").exists(), "no partial CSV after the failure");

    let junk = dir.join("notes.dat");
    fs::write(&junk, "hello\n").unwrap();
    let o = xtask(&[Path::new("mocap"), Path::new("info"), &junk]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("notes.dat:1") && e.contains("neither MVNX"), "{e}");

    let o = xtask(&[Path::new("mocap"), Path::new("info"), &dir.join("missing.mvnx")]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing.mvnx"));
    fs::remove_dir_all(&dir).unwrap();
}
