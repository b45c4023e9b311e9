//! The command line of `cargo xtask` as a user meets it: per-command help, exit codes, bounded numbers
//! refused on one line, errors said once, no partial output after a failure, shell completions.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use mrqp_mocap::Clip;
use mrqp_mocap::mvnx::{MvnxWriteOptions, write_mvnx};
use mrqp_mocap::testing::{SyntheticOptions, synthetic_clip};

fn xtask<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(args)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The files of `dir`, sorted, temporary ones included.
fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn take(frames: usize) -> Clip {
    synthetic_clip(&SyntheticOptions {
        frames,
        frame_rate: 60.0,
        ..Default::default()
    })
    .unwrap()
}

/// A small MVNX take in `dir`.
fn mvnx(dir: &Path, frames: usize) -> PathBuf {
    let path = dir.join("take.mvnx");
    write_mvnx(&path, &take(frames), &MvnxWriteOptions::default()).unwrap();
    path
}

fn retarget(take: &Path, rate: &str, out: &Path) -> Output {
    xtask(&[
        "mocap".as_ref(),
        "retarget".as_ref(),
        take.as_os_str(),
        "--height".as_ref(),
        "1.75".as_ref(),
        "--mass".as_ref(),
        "70".as_ref(),
        "--rate".as_ref(),
        rate.as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
    ])
}

#[test]
fn every_command_has_its_own_help_with_exit_code_0() {
    for command in [
        &["models"][..],
        &["test"],
        &["golden"],
        &["bench"],
        &["dynamics"],
        &["mocap"],
        &["mocap", "info"],
        &["mocap", "angles"],
        &["mocap", "retarget"],
        &["mocap", "synth"],
        &["human"],
        &["completions"],
    ] {
        let mut args = command.to_vec();
        args.push("--help");
        let o = xtask(&args);
        let usage = format!("Usage: cargo xtask {}", command.join(" "));
        assert_eq!(o.status.code(), Some(0), "{command:?}: {}", stderr(&o));
        assert!(
            stdout(&o).contains(&usage),
            "{command:?} prints its own usage:\n{}",
            stdout(&o)
        );
        assert!(stdout(&o).contains("Exit status: 0 done; 1"), "{command:?}");
    }
    // `help` and `help COMMAND` too; no command at all is a usage error that shows the commands.
    let o = xtask(&["help"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stdout(&o).contains("scenario") && stdout(&o).contains("completions"));
    let o = xtask(&["help", "human"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stdout(&o).contains("Usage: cargo xtask human"));
    let o = xtask::<&str>(&[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("Usage: cargo xtask"), "{}", stderr(&o));
}

#[test]
fn usage_errors_exit_with_2() {
    for args in [
        &["fetch"][..],
        &["models", "--frobnicate"],
        &["golden", "--check", "--out", "x"],
        &["mocap", "play", "x"],
        &["mocap", "synth", "walk"],
        &["mocap", "synth", "all", "--out", "x.mvnx"],
        &["human", "--height", "1.75"],
        &["completions", "tcsh"],
    ] {
        let o = xtask(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).starts_with("error:"), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn a_retarget_rate_of_1e9_is_refused_on_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let take = mvnx(dir.path(), 12);
    let out = dir.path().join("q.csv");
    for rate in ["1e9", "0", "-1", "nan"] {
        let o = retarget(&take, rate, &out);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{rate}: {e}");
        assert_eq!(e.lines().count(), 1, "{rate}: one line:\n{e}");
        assert!(
            e.contains("--rate") && e.contains(rate) && e.contains("(0, 10000] Hz"),
            "{e}"
        );
        assert!(!out.exists());
    }
    // In range, it runs.
    let o = retarget(&take, "120", &out);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let rows = fs::read_to_string(&out).unwrap().lines().count();
    assert!(
        rows > 20,
        "header and a sample every 1/120 s of the 0.18 s take: {rows} lines"
    );
}

#[test]
fn a_failing_retarget_or_angles_leaves_no_partial_file() {
    let dir = tempfile::tempdir().unwrap();
    let take = mvnx(dir.path(), 600);
    let text = fs::read_to_string(&take).unwrap();
    let cut = dir.path().join("cut.mvnx");
    // Cut in the frames: the header and the first frames read, then the file ends.
    fs::write(&cut, &text[..text.len() * 2 / 3]).unwrap();
    fs::remove_file(&take).unwrap();
    let out = dir.path().join("q.csv");
    let o = retarget(&cut, "120", &out);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("cut.mvnx"), "{}", stderr(&o));
    let o = xtask(&[
        "mocap".as_ref(),
        "angles".as_ref(),
        cut.as_os_str(),
        "--out".as_ref(),
        dir.path().join("a.csv").as_os_str(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert_eq!(files_in(dir.path()), ["cut.mvnx"], "no CSV, no temporary file");
}

#[test]
fn an_error_says_its_cause_once() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.mvnx");
    let o = xtask(&["mocap".as_ref(), "info".as_ref(), missing.as_os_str()]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.contains("missing.mvnx"), "{e}");
    assert_eq!(e.matches("No such file or directory").count(), 1, "{e}");

    let out = dir.path().join("none").join("deeper");
    fs::write(dir.path().join("none"), "a file where a folder should be").unwrap();
    let o = xtask(&[
        "human".as_ref(),
        "--height".as_ref(),
        "1.75".as_ref(),
        "--mass".as_ref(),
        "70".as_ref(),
        "--sex".as_ref(),
        "male".as_ref(),
        "--out".as_ref(),
        out.join("h.urdf").as_os_str(),
    ]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.contains("deeper"), "{e}");
}

#[test]
fn completions_are_printed_for_each_shell() {
    for (shell, needle) in [
        ("bash", "_xtask()"),
        ("zsh", "#compdef xtask"),
        ("fish", "complete -c xtask"),
    ] {
        let o = xtask(&["completions", shell]);
        assert_eq!(o.status.code(), Some(0), "{shell}: {}", stderr(&o));
        let text = stdout(&o);
        assert!(text.contains(needle), "{shell}");
        assert!(text.contains("retarget") && text.contains("rate"), "{shell}");
    }
}
