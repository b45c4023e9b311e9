//! A humanoid the project knows nothing of runs balance-assist from a scenario file alone: JVRC-1's URDF
//! under another `<robot name>` with JVRC-1's numbers in the file's `[robot.profile]` table (the shipped
//! `scenarios/examples/custom-robot.toml`) runs the same numbers as the built-in JVRC-1 run, on the `mrqp`
//! command line. Negative controls: a sole 3 cm off changes them; a robot without a profile, a name the
//! URDF lacks and a table without its source are refused before any work, naming the file and the key.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

mod common;

use common::{mrqp, root, stderr};
use std::path::{Path, PathBuf};

fn jvrc1_urdf() -> PathBuf {
    mrqp_test_support::model_urdf_path("jvrc1").unwrap_or_else(|e| panic!("{e}"))
}

/// JVRC-1's URDF copied into `dir` as the robot `name` (its meshes still found by their package paths).
fn renamed_urdf(dir: &Path, name: &str) -> PathBuf {
    let text = std::fs::read_to_string(jvrc1_urdf()).unwrap();
    assert!(
        text.contains("<robot name=\"jvrc1\">"),
        "JVRC-1's URDF names its robot jvrc1"
    );
    let path = dir.join(format!("{name}.urdf"));
    std::fs::write(
        &path,
        text.replace("<robot name=\"jvrc1\">", &format!("<robot name=\"{name}\">")),
    )
    .unwrap();
    path
}

/// The shipped example with the robot `urdf` (instead of `robot.model`), its take by absolute path, and
/// `edit` applied to its text; written into `dir` as `name`.
fn scenario_file(dir: &Path, name: &str, urdf: Option<&Path>, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(root().join("scenarios/examples/custom-robot.toml")).unwrap();
    let take = root().join("fixtures/mocap/balance-assist.mvnx");
    let take = std::fs::canonicalize(take).unwrap();
    let mut text = text.replace(
        "mocap = \"../../fixtures/mocap/balance-assist.mvnx\"",
        &format!("mocap = \"{}\"", take.display()),
    );
    if let Some(urdf) = urdf {
        let model = "model = \"jvrc1\"";
        assert!(text.contains(model));
        text = text.replace(model, &format!("urdf = \"{}\"", urdf.display()));
    }
    let path = dir.join(name);
    std::fs::write(&path, edit(text)).unwrap();
    path
}

/// The summary's values without the wall-clock ones, the file lists, the notes and the plots.
fn values(dir: &Path) -> Vec<(String, String)> {
    common::summary_values(dir, &[".notes", ".plots"])
}

fn notes(dir: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["notes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap().to_string())
        .collect()
}

fn run(file_or_name: &str, out: &Path, extra: &[&str]) {
    let mut args = vec!["scenario", file_or_name, "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = mrqp(&args);
    assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
}

#[test]
fn an_unknown_robot_with_jvrc1_s_table_runs_jvrc1_s_numbers_and_a_moved_sole_changes_them() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let urdf = renamed_urdf(d, "my_humanoid");
    let builtin = d.join("builtin");
    run(
        "balance-assist",
        &builtin,
        &["--robot-urdf", jvrc1_urdf().to_str().unwrap()],
    );
    let want = values(&builtin);
    assert!(want.len() > 30, "{want:?}");
    assert!(notes(&builtin).is_empty(), "{:?}", notes(&builtin));

    // The unknown robot, from the file alone.
    let file = scenario_file(d, "custom.toml", Some(&urdf), |t| t);
    let custom = d.join("custom");
    run(file.to_str().unwrap(), &custom, &[]);
    assert_eq!(
        values(&custom),
        want,
        "the same numbers as the built-in JVRC-1 run"
    );
    let header = std::fs::read_to_string(custom.join("log.csv")).unwrap();
    let header = header.lines().next().unwrap();
    assert!(
        header.split(',').any(|c| c == "my_humanoid_q_R_HIP_P"),
        "{header}"
    );
    assert!(
        notes(&custom).iter().all(|n| !n.contains("replaces")),
        "{:?}",
        notes(&custom)
    );

    // The shipped example as it is: JVRC-1 from the cache, the table replacing its built-in profile.
    let example = d.join("example");
    let shipped = root().join("scenarios/examples/custom-robot.toml");
    run(
        shipped.to_str().unwrap(),
        &example,
        &["--robot-urdf", jvrc1_urdf().to_str().unwrap()],
    );
    assert_eq!(values(&example), want);
    let n = notes(&example);
    assert!(
        n.iter()
            .any(|n| n.contains("[robot.profile]") && n.contains("replaces the built-in profile of `jvrc1`")),
        "{n:?}"
    );

    // Negative control: the sole centre 3 cm further forward.
    let x = "sole_centre = [0.030310330912470818,";
    let moved = scenario_file(d, "moved.toml", Some(&urdf), |t| {
        assert!(t.contains(x));
        t.replace(x, "sole_centre = [0.060310330912470818,")
    });
    let off = d.join("moved");
    run(moved.to_str().unwrap(), &off, &[]);
    let got = values(&off);
    let changed: Vec<_> = got.iter().zip(&want).filter(|(a, b)| a != b).collect();
    assert!(
        changed.iter().any(|(a, _)| a.0.contains("robot_com")),
        "a sole 3 cm off moves the robot's CoM figures: {changed:?}"
    );
}

#[test]
fn a_robot_without_a_profile_a_missing_name_and_a_table_without_source_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let urdf = renamed_urdf(d, "my_humanoid");
    let out = d.join("out");
    let refused = |file: &Path| {
        let o = mrqp(&["scenario", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(!out.exists(), "nothing is written");
        let e = stderr(&o);
        assert_eq!(e.lines().count(), 1, "one line: {e}");
        assert!(e.contains(file.to_str().unwrap()), "names the file: {e}");
        e
    };
    // No table: the key, the fields and the example.
    let bare = scenario_file(d, "bare.toml", Some(&urdf), |t| {
        let at = t.find("# Every key is required").unwrap();
        let human = t.find("[human]").unwrap();
        format!("{}{}", &t[..at], &t[human..])
    });
    let e = refused(&bare);
    for want in [
        "`robot.profile` is missing",
        "`my_humanoid`",
        "sole_centre",
        "knee_rad",
        "custom-robot.toml",
    ] {
        assert!(e.contains(want), "{want}: {e}");
    }
    // A frame the URDF lacks: the table's key, the frame and the nearest names, the line of `feet`.
    let typo = scenario_file(d, "typo.toml", Some(&urdf), |t| {
        t.replace(
            "\"L_ANKLE_P_S\", \"R_ANKLE_P_S\"",
            "\"L_ANKLE_PS\", \"R_ANKLE_P_S\"",
        )
    });
    let e = refused(&typo);
    let line = std::fs::read_to_string(&typo)
        .unwrap()
        .lines()
        .position(|l| l.starts_with("feet = "))
        .unwrap()
        + 1;
    assert!(e.contains(&format!("typo.toml:{line}:")), "line {line}: {e}");
    for want in ["`robot.profile.feet[0]`", "`L_ANKLE_PS`", "`my_humanoid` lacks"] {
        assert!(e.contains(want), "{want}: {e}");
    }
    let near = e.split_once("near names: ").map(|x| x.1).unwrap_or_default();
    assert!(near.split(", ").any(|n| n.trim() == "L_ANKLE_P_S"), "{e}");
    // A joint the URDF lacks.
    let joint = scenario_file(d, "joint.toml", Some(&urdf), |t| {
        t.replace("knees = [\"L_KNEE\"", "knees = [\"L_KNE\"")
    });
    let e = refused(&joint);
    assert!(
        e.contains("`robot.profile.standing.knees[0]`") && e.contains("L_KNEE"),
        "{e}"
    );
    // No source.
    let unsourced = scenario_file(d, "unsourced.toml", Some(&urdf), |t| {
        t.lines()
            .filter(|l| !l.starts_with("source = "))
            .collect::<Vec<_>>()
            .join("\n")
    });
    let e = refused(&unsourced);
    assert!(
        e.contains("`robot.profile`") && e.contains("missing field `source`"),
        "{e}"
    );
    // The example itself is accepted (the controls above fail for their edit alone).
    let fine = scenario_file(d, "fine.toml", Some(&urdf), |t| t);
    let o = mrqp(&[
        "scenario",
        fine.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--duration",
        "0.05",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}
