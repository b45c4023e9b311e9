//! The `mrqp` command line as a user meets it: per-command help, exit codes, bounded numbers refused on
//! one line before any work, errors said once, shell completions.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

mod common;

use common::{mrqp, stderr};
use std::path::Path;
use std::process::Output;

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// `mrqp scenario balance-assist` with an output folder in `dir`, a robot URDF that need not exist
/// (refused options never reach it), and `extra`.
fn scenario(dir: &Path, extra: &[&str]) -> Output {
    let mut args: Vec<String> = ["scenario", "balance-assist", "--robot-urdf"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    args.push(dir.join("robot.urdf").display().to_string());
    args.push("--out".to_string());
    args.push(dir.join("out").display().to_string());
    args.extend(extra.iter().map(|s| s.to_string()));
    mrqp(&args)
}

#[test]
fn every_command_has_its_own_help_with_exit_code_0() {
    for command in [&[][..], &["scenario"], &["sweep"], &["completions"]] {
        let mut args = command.to_vec();
        args.push("--help");
        let o = mrqp(&args);
        assert_eq!(o.status.code(), Some(0), "{command:?}: {}", stderr(&o));
        let usage = format!("Usage: mrqp {}", command.join(" "));
        assert!(
            stdout(&o).contains(usage.trim_end()),
            "{command:?}:\n{}",
            stdout(&o)
        );
        assert!(stdout(&o).contains("Exit status: 0 done; 1"), "{command:?}");
    }
    let o = mrqp(&["scenario", "--help"]);
    for option in [
        "--rate <HZ>",
        "[10, 10000]",
        "--duration <S>",
        "(0, 3600]",
        "--lean-scale",
    ] {
        assert!(stdout(&o).contains(option), "{option}");
    }
    let o = mrqp(&["help", "sweep"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stdout(&o).contains("Usage: mrqp sweep") && stdout(&o).contains("--scales"));
}

#[test]
fn numbers_out_of_range_are_refused_on_one_line_with_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    for (extra, needle) in [
        (&["--rate", "1e9"][..], "[10, 10000] Hz"),
        (&["--duration", "-1"], "(0, 3600] s"),
        (&["--duration", "0"], "(0, 3600] s"),
        (&["--height", "3"], "[1, 2.3] m"),
        (&["--mass", "NaN"], "[20, 250] kg"),
        (&["--lean-scale", "11"], "[0, 10]"),
        (&["--physics-step", "0.01"], "(0, 0.002] s"),
    ] {
        let o = scenario(dir.path(), extra);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {e}");
        assert_eq!(e.lines().count(), 1, "{extra:?}: one line:\n{e}");
        assert!(
            e.starts_with("error:") && e.contains(extra[0]) && e.contains(needle),
            "{e}"
        );
        assert!(stdout(&o).is_empty(), "nothing runs: {}", stdout(&o));
    }
    assert!(
        !dir.path().join("out").exists(),
        "no output folder for a refused command"
    );
}

#[test]
fn mistakes_found_after_parsing_are_usage_errors_too() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = |extra: &[&str]| {
        let mut args = vec!["sweep", "balance-assist", "--robot-urdf", "r.urdf"];
        args.extend(extra);
        mrqp(&args)
    };
    for (o, needle) in [
        (sweep(&[]), "--sim mujoco"),
        (sweep(&["--sim", "mujoco", "--scales", "1,-1"]), "[0, 10]"),
        (
            scenario(dir.path(), &["--sim", "mujoco", "--physics-step", "0.0015"]),
            "does not divide",
        ),
        (
            mrqp(&["scenario", "walk", "--robot-urdf", "r.urdf"]),
            "unknown scenario",
        ),
    ] {
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{e}");
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(e.contains(needle), "{needle}: {e}");
    }
    assert!(!dir.path().join("out").exists());
}

#[test]
fn a_run_time_error_says_its_cause_once_with_exit_code_1() {
    let dir = tempfile::tempdir().unwrap();
    let o = scenario(dir.path(), &["--duration", "0.1"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert_eq!(e.lines().filter(|l| l.starts_with("error:")).count(), 1, "{e}");
    assert!(e.contains("robot.urdf"), "{e}");
    assert_eq!(e.matches("No such file or directory").count(), 1, "{e}");
    // Nothing half-written is left.
    let out = dir.path().join("out");
    let left: Vec<_> = std::fs::read_dir(&out)
        .map(|d| d.map(|e| e.unwrap().file_name()).collect())
        .unwrap_or_default();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn completions_are_printed_for_each_shell() {
    for (shell, needle) in [
        ("bash", "_mrqp()"),
        ("zsh", "#compdef mrqp"),
        ("fish", "complete -c mrqp"),
    ] {
        let o = mrqp(&["completions", shell]);
        assert_eq!(o.status.code(), Some(0), "{shell}: {}", stderr(&o));
        assert!(
            stdout(&o).contains(needle) && stdout(&o).contains("lean-scale"),
            "{shell}"
        );
    }
}
