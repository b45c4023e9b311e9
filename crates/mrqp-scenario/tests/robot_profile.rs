//! The robot's profile from a scenario file ([`ScenarioSpec::robot_profile`]): the built-in profile by
//! default, a `[robot.profile]` table replacing it or standing for a robot without one, checked against the
//! URDF; every refusal names the file, the line and the key.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use std::path::{Path, PathBuf};

use mrqp_scenario::run::load_models;
use mrqp_scenario::run::robot::{ProfileOrigin, RobotProfile};
use mrqp_scenario::spec::{ProfileError, ScenarioSpec, SpecError};

fn root() -> PathBuf {
    mrqp_test_support::workspace_root()
}

/// The shipped example's text.
fn example() -> String {
    std::fs::read_to_string(root().join("scenarios/examples/custom-robot.toml")).unwrap()
}

fn parse(text: &str, sets: &[&str]) -> Result<ScenarioSpec, SpecError> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    ScenarioSpec::parse(text, "x.toml", root().join("scenarios/examples"), &sets)
}

fn urdf(name: &str) -> PathBuf {
    mrqp_test_support::model_urdf_path(name).unwrap()
}

/// JVRC-1's URDF as the robot `name`.
fn renamed(dir: &Path, name: &str) -> PathBuf {
    let text = std::fs::read_to_string(urdf("jvrc1")).unwrap();
    let path = dir.join("r.urdf");
    std::fs::write(
        &path,
        text.replace("<robot name=\"jvrc1\">", &format!("<robot name=\"{name}\">")),
    )
    .unwrap();
    path
}

/// The scenario file's refusal of a profile.
fn spec_error(e: ProfileError) -> SpecError {
    match e {
        ProfileError::Spec(e) => e,
        e => panic!("a scenario file's error, not {e}"),
    }
}

fn human() -> mrqp_human::HumanModel {
    mrqp_human::build_human(&mrqp_human::HumanParams::new(1.75, 70.0, mrqp_human::Sex::Male)).unwrap()
}

#[test]
fn the_builtin_profile_is_the_default_and_a_table_replaces_it() {
    let plain = ScenarioSpec::load(&root().join("scenarios/balance-assist.toml"), &[]).unwrap();
    for name in ["jvrc1", "talos"] {
        assert_eq!(
            plain.robot_profile(&urdf(name)).unwrap(),
            RobotProfile::builtin(name).unwrap()
        );
    }
    // The example's table holds JVRC-1's numbers: the same profile but for its title, source and origin.
    let spec = parse(&example(), &[]).unwrap();
    let p = spec.robot_profile(&urdf("jvrc1")).unwrap();
    assert_eq!(
        p.origin,
        ProfileOrigin::ScenarioFile {
            file: "x.toml".into(),
            replaces_builtin: true
        }
    );
    assert!(
        p.summary_note()
            .unwrap()
            .contains("replaces the built-in profile of `jvrc1`")
    );
    let builtin = RobotProfile::jvrc1();
    let same = RobotProfile {
        title: builtin.title.clone(),
        source: builtin.source.clone(),
        origin: ProfileOrigin::BuiltIn,
        ..p.clone()
    };
    assert_eq!(same, builtin);
    // And the standing robot it gives is the built-in one's, to the bit.
    let a = load_models(&urdf("jvrc1"), &p, human()).unwrap();
    let b = load_models(&urdf("jvrc1"), &builtin, human()).unwrap();
    assert_eq!(a.q_robot, b.q_robot);
    // A `--set` changes one of its numbers.
    let spec = parse(&example(), &["robot.profile.sole_half=[0.09, 0.04]"]).unwrap();
    assert_eq!(
        spec.robot_profile(&urdf("jvrc1")).unwrap().sole_half,
        [0.09, 0.04]
    );
}

#[test]
fn an_unknown_robot_takes_the_table_s_profile_under_its_own_name() {
    let dir = tempfile::tempdir().unwrap();
    let r = renamed(dir.path(), "biped_x");
    let p = parse(&example(), &[]).unwrap().robot_profile(&r).unwrap();
    assert_eq!((p.name.as_str(), p.summary_note()), ("biped_x", None));
    let m = load_models(&r, &p, human()).unwrap();
    assert_eq!(m.robot.name, "biped_x");
    // Without the table: refused, naming the key, the fields and the example.
    let plain = ScenarioSpec::load(&root().join("scenarios/balance-assist.toml"), &[]).unwrap();
    let e = spec_error(plain.robot_profile(&r).unwrap_err());
    assert!(e.origin.ends_with("balance-assist.toml"), "{e}");
    for want in [
        "`robot.profile` is missing",
        "`biped_x`",
        "jvrc1, talos",
        "chest_half",
        "scenarios/examples/custom-robot.toml",
    ] {
        assert!(e.message.contains(want), "{want}: {e}");
    }
    // A built-in profile given to another robot's URDF is refused by the runner too.
    let Err(e) = load_models(&r, &RobotProfile::jvrc1(), human()) else {
        panic!("JVRC-1's profile on biped_x must be refused")
    };
    assert!(e.to_string().contains("`biped_x`"), "{e}");
}

/// `edit` applied to the example's text, the resulting refusal against the renamed URDF.
fn refusal(edit: impl Fn(&str) -> String) -> SpecError {
    let dir = tempfile::tempdir().unwrap();
    let r = renamed(dir.path(), "biped_x");
    let text = edit(&example());
    match parse(&text, &[]) {
        Err(e) => e,
        Ok(spec) => spec_error(spec.robot_profile(&r).unwrap_err()),
    }
}

fn line_of(text: &str, start: &str) -> usize {
    text.lines()
        .position(|l| l.trim_start().starts_with(start))
        .unwrap()
        + 1
}

#[test]
fn each_name_the_urdf_lacks_is_refused_with_its_key_line_and_near_names() {
    let text = example();
    for (from, to, key, line_start, near) in [
        (
            "link = \"R_WRIST_Y_S\"",
            "link = \"R_WRIST_YS\"",
            "robot.profile.palms[0].link",
            "palms = [",
            "R_WRIST_Y_S",
        ),
        (
            "chest_link = \"WAIST_R_S\"",
            "chest_link = \"WAIST_RS\"",
            "robot.profile.chest_link",
            "chest_link",
            "WAIST_R_S",
        ),
        (
            "elbows = [\"L_ELBOW_P\", \"R_ELBOW_P\"]",
            "elbows = [\"L_ELBOW_P\", \"R_ELBOW\"]",
            "robot.profile.standing.elbows[1]",
            "elbows",
            "R_ELBOW_P",
        ),
        (
            "feet = [\"L_ANKLE_P_S\", \"R_ANKLE_P_S\"]",
            "feet = [\"L_ANKLE_P_S\", \"R_ANKLE_PS\"]",
            "robot.profile.feet[1]",
            "feet",
            "R_ANKLE_P_S",
        ),
    ] {
        assert!(text.contains(from), "{from}");
        let e = refusal(|t| t.replace(from, to));
        assert!(e.message.starts_with(&format!("`{key}` names")), "{key}: {e}");
        assert_eq!(e.line, Some(line_of(&text, line_start)), "{key}: {e}");
        let names = e
            .message
            .split_once("near names: ")
            .map(|x| x.1)
            .unwrap_or_default();
        assert!(
            names.split(", ").any(|n| n == near),
            "{key}: {near} among the near names: {e}"
        );
    }
}

#[test]
fn an_unreadable_urdf_is_its_own_error() {
    let spec = parse(&example(), &[]).unwrap();
    let e = spec.robot_profile(Path::new("/nonexistent/r.urdf")).unwrap_err();
    assert!(
        matches!(&e, ProfileError::Urdf(m) if m.contains("/nonexistent/r.urdf")),
        "{e}"
    );
}

#[test]
fn a_palm_name_the_urdf_has_and_a_table_without_source_or_with_an_unknown_key_are_refused() {
    let text = example();
    let e = refusal(|t| t.replace("name = \"r_palm\"", "name = \"R_WRIST_Y_S\""));
    assert!(
        e.message
            .starts_with("`robot.profile.palms[0].name` names a new frame `R_WRIST_Y_S`"),
        "{e}"
    );
    let e = refusal(|t| t.replace("name = \"l_palm\"", "name = \"r_palm\""));
    assert!(e.message.starts_with("`robot.profile.palms[1].name`"), "{e}");
    // No source; an empty one.
    let e = refusal(|t| {
        t.lines()
            .filter(|l| !l.starts_with("source = "))
            .collect::<Vec<_>>()
            .join("\n")
    });
    assert!(
        e.message.contains("`robot.profile`: missing field `source`"),
        "{e}"
    );
    assert!(
        e.message.contains("custom-robot.toml"),
        "says where an example is: {e}"
    );
    assert_eq!(e.line, Some(line_of(&text, "[robot.profile]")), "{e}");
    let e = refusal(|t| {
        let at = t.find("source = ").unwrap();
        let end = at + t[at..].find('\n').unwrap();
        format!("{}source = \" \"{}", &t[..at], &t[end..])
    });
    assert!(e.message.starts_with("`robot.profile.source` is empty"), "{e}");
    // An unknown key, a wrong size, a sole of no area.
    let e = refusal(|t| t.replace("chest_link = ", "chest_frame = \"x\"\nchest_link = "));
    assert!(e.message.contains("unknown field `chest_frame`"), "{e}");
    let e = refusal(|t| t.replace("sole_half = [0.1, 0.04]", "sole_half = [0.1]"));
    assert!(
        e.message
            .starts_with("`robot.profile.sole_half`: invalid length 1"),
        "{e}"
    );
    assert_eq!(e.line, Some(line_of(&text, "sole_half")), "{e}");
    let e = refusal(|t| t.replace("sole_half = [0.1, 0.04]", "sole_half = [0.1, 0.0]"));
    assert!(
        e.message
            .starts_with("`robot.profile.sole_half` must be in (0, 0.5] m, got 0"),
        "{e}"
    );
    // Given by `--set`, the `--set` is named.
    let spec = parse(&text, &["robot.profile.chest_link=\"WAIST\""]).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let e = spec_error(spec.robot_profile(&renamed(dir.path(), "biped_x")).unwrap_err());
    assert_eq!(
        (e.origin.as_str(), e.line),
        ("--set robot.profile.chest_link=\"WAIST\"", None),
        "{e}"
    );
}
