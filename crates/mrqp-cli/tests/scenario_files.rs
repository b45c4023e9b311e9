//! Scenario files on the `mrqp` command line: a shipped file runs the same numbers as its name, an edited
//! file (another subject, other weights) runs without recompiling, a bad file or `--set` is refused on one
//! line naming the file, the line and the key.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

mod common;

use common::{root, stderr};
use std::path::Path;
use std::process::{Command, Output};

/// `mrqp scenario <what> --out <out> --robot-urdf <JVRC-1> <extra>`.
fn scenario(what: &str, out: &Path, extra: &[&str]) -> Output {
    let urdf = mrqp_test_support::model_urdf_path("jvrc1").unwrap_or_else(|e| panic!("{e}"));
    Command::new(env!("CARGO_BIN_EXE_mrqp"))
        .args(["scenario", what, "--out"])
        .arg(out)
        .arg("--robot-urdf")
        .arg(urdf)
        .args(extra)
        .output()
        .unwrap()
}

/// The summary's values without the wall-clock ones (step times, real-time factors).
fn values(dir: &Path) -> Vec<(String, String)> {
    common::summary_values(dir, &[])
}

#[test]
fn a_shipped_file_runs_the_numbers_of_its_name_and_an_edited_one_runs_too() {
    let dir = tempfile::tempdir().unwrap();
    let file = root().join("scenarios/balance-assist.toml");
    let short = ["--duration", "0.1"];
    let by_name = scenario("balance-assist", &dir.path().join("name"), &short);
    assert_eq!(by_name.status.code(), Some(0), "{}", stderr(&by_name));
    let by_file = scenario(file.to_str().unwrap(), &dir.path().join("file"), &short);
    assert_eq!(by_file.status.code(), Some(0), "{}", stderr(&by_file));
    let (a, b) = (values(&dir.path().join("name")), values(&dir.path().join("file")));
    assert!(a.len() > 20, "{a:?}");
    assert_eq!(a, b, "the shipped file is the scenario's default");

    // Another subject and another weight, from the command line: a different run, no rebuild.
    let set = ["--set", "human.mass_kg=85", "--set", "tasks.robot_com.weight=500"];
    let edited = scenario(
        file.to_str().unwrap(),
        &dir.path().join("edited"),
        &[&short[..], &set].concat(),
    );
    assert_eq!(edited.status.code(), Some(0), "{}", stderr(&edited));
    assert_ne!(values(&dir.path().join("edited")), a, "the edits change the run");
}

#[test]
fn a_bad_file_or_set_is_refused_on_one_line_naming_file_line_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "scenario = \"balance-assist\"\n[human]\nmass_kg = 7000.0\n").unwrap();
    let o = scenario(bad.to_str().unwrap(), &dir.path().join("out"), &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(
        e.contains("bad.toml:3: `human.mass_kg` must be in [") && e.contains("got 7000"),
        "{e}"
    );

    std::fs::write(&bad, "scenario = \"balance-assist\"\nrate = 200\n").unwrap();
    let e = stderr(&scenario(bad.to_str().unwrap(), &dir.path().join("out"), &[]));
    assert!(e.contains("unknown field `rate`"), "an unknown key is named: {e}");

    let o = scenario(
        "balance-assist",
        &dir.path().join("out"),
        &["--set", "rate_hz=1e9"],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--set rate_hz=1e9: `rate_hz` must be in [10, 10000] Hz"),
        "{}",
        stderr(&o)
    );
    assert!(
        !dir.path().join("out").exists(),
        "nothing written before the arguments are accepted"
    );
}
