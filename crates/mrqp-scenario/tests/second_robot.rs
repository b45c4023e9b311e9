//! Another humanoid in the paper's balance-assist experiment: TALOS from its registry package, with the
//! profile of `mrqp_scenario::run::robot` (soles, palms, chest and standing pose from its meshes and URDF),
//! held to JVRC-1's balance-assist conditions; and a robot given another robot's profile, refused.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use mrqp_scenario::run::robot::RobotProfile;
use mrqp_scenario::run::{RunOptions, ScenarioError, load_models, run_scenario};

mod paper;

fn options(robot: &str, seconds: f64) -> RunOptions {
    paper::options(robot, "balance-assist", seconds)
}

fn human() -> mrqp_human::HumanModel {
    mrqp_human::build_human(&mrqp_human::HumanParams::new(1.75, 70.0, mrqp_human::Sex::Male)).unwrap()
}

#[test]
fn talos_pulls_leans_back_and_stays_balanced_as_jvrc1_does() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_scenario(&options("talos", 6.5), dir.path()).unwrap();
    let s = &out.summary;
    println!("{}", s.to_json().unwrap());
    assert!(out.runs.iter().all(|r| r.stopped.is_none()));
    // JVRC-1's conditions (tests/scenario.rs).
    paper::assert_balance_assist_holds(s);
    // The robot unaware of the human's dynamics pulls less. (JVRC-1's test asks for less than half; TALOS's
    // hand-target run pulls 58 % of the whole-body run's peak: the comparison's gap is smaller on the heavier
    // robot, see the summary's `comparison`.)
    let c = s.comparison.as_ref().unwrap();
    let hand_target = c.metrics["hand_target_robot_pull_force_both_hands_max_n"];
    assert!(
        hand_target < s.robot_pull_force_n.max,
        "{hand_target} vs {}",
        s.robot_pull_force_n.max
    );
    // The log's robot columns carry the robot's name.
    let header = std::fs::read_to_string(dir.path().join("log.csv")).unwrap();
    assert!(
        header
            .lines()
            .next()
            .unwrap()
            .split(',')
            .any(|c| c == "talos_q_base_x")
    );
}

#[test]
fn the_profiles_agree_with_their_urdfs() {
    for p in [RobotProfile::jvrc1(), RobotProfile::talos()] {
        let m = load_models(&mrqp_test_support::model_urdf_path(&p.name).unwrap(), &p, human()).unwrap();
        assert_eq!(m.profile, p);
        for f in p.feet.iter().map(String::as_str).chain(p.palm_frames()) {
            assert!(m.robot.frame_id(f).is_some(), "{}: no frame {f}", p.name);
        }
        assert!(m.robot.frame_id(&p.chest_link).is_some());
    }
    let talos = RobotProfile::talos();
    // TALOS's sole, measured on its ankle's collision mesh, lies on the URDF's own sole frames (0.107 m below
    // the ankle) within a millimetre, and the sole centres are symmetric about the pelvis.
    let m = load_models(
        &mrqp_test_support::model_urdf_path("talos").unwrap(),
        &talos,
        human(),
    )
    .unwrap();
    assert!(
        (talos.sole_centre[2] + 0.107).abs() < 1e-3,
        "{}",
        talos.sole_centre[2]
    );
    let mut data = mrqp_dynamics::Data::new(&m.robot);
    mrqp_dynamics::forward_kinematics(&m.robot, &mut data, &m.q_robot).unwrap();
    mrqp_dynamics::update_frame_placements(&m.robot, &mut data);
    let z = |f: &str| {
        let id = m.robot.frame_id(f).unwrap();
        mrqp_dynamics::frame_placement(&m.robot, &data, id).unwrap()
    };
    for (ankle, sole) in [
        ("leg_left_6_link", "left_sole_link"),
        ("leg_right_6_link", "right_sole_link"),
    ] {
        let (c, _) = talos.sole(ankle).unwrap();
        let ours = z(ankle).act_point(c);
        let urdf = z(sole).translation;
        assert!(
            (ours.z - urdf.z).abs() < 1e-3 && ours.z.abs() < 1e-9,
            "{ours:?} vs {urdf:?}"
        );
    }
}

#[test]
fn another_robot_s_profile_is_refused_naming_the_known_ones() {
    // G1 with JVRC-1's profile: the profile is another robot's.
    let g1 = mrqp_test_support::model_urdf_path("g1").unwrap();
    let e = match load_models(&g1, &RobotProfile::jvrc1(), human()) {
        Err(ScenarioError::Setup(e)) => e,
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("G1 with JVRC-1's profile must be refused"),
    };
    assert!(
        e.contains("`g1_29dof_rev_1_0`")
            && e.contains(&RobotProfile::known())
            && e.contains("[robot.profile]"),
        "{e}"
    );
    assert!(RobotProfile::builtin("g1").is_none());
}
