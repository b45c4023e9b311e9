//! What the tests of the paper's experiments share: their run options (a cached robot, the shipped take) and
//! the balance-assist conditions every robot is held to (paper, section IV-B).
#![allow(dead_code)] // each test file uses its part

use mrqp_scenario::report::Summary;
use mrqp_scenario::run::RunOptions;
use mrqp_scenario::run::robot::RobotProfile;

/// `scenario` on the shipped take (1.75 m subject), with the cached robot `robot`, for `seconds` of the take.
pub fn options(robot: &str, scenario: &str, seconds: f64) -> RunOptions {
    RunOptions {
        height_m: Some(1.75),
        max_motion_s: Some(seconds),
        robot: RobotProfile::builtin(robot).unwrap_or_else(|| panic!("no built-in profile {robot}")),
        ..RunOptions::new(
            scenario,
            mrqp_test_support::model_urdf_path(robot).unwrap_or_else(|e| panic!("{e}")),
            mrqp_test_support::workspace_root().join(format!("fixtures/mocap/{scenario}.mvnx")),
        )
    }
}

/// The balance-assist conditions: every QP solved; the human leaves its own support; the robot pulls
/// (> 20 N), leans back (> 1 cm), keeps its CoM inside its support and clear of the human's body (the
/// collision dampers' security distance, evaluated every tick); the human's hands tracked within 10 cm.
pub fn assert_balance_assist_holds(s: &Summary) {
    assert_eq!(s.qp_failures, 0);
    assert!(
        s.human_com_margin_m.min < 0.0,
        "the human never leaves its support"
    );
    assert!(
        s.robot_pull_force_n.max > 20.0,
        "pull {} N",
        s.robot_pull_force_n.max
    );
    assert!(
        s.robot_com_backward_shift_m > 0.01,
        "lean back {}",
        s.robot_com_backward_shift_m
    );
    assert!(
        s.robot_com_margin_m.min > 0.0,
        "robot CoM margin {}",
        s.robot_com_margin_m.min
    );
    let clearance = s.robot_human_min_distance_m;
    assert!(
        clearance.is_finite() && clearance > mrqp_scenario::run::COLLISION_DAMPER.security,
        "robot-human clearance {clearance}"
    );
    assert!(
        s.human_tracking_error_m.hands_max < 0.10,
        "hands {} m",
        s.human_tracking_error_m.hands_max
    );
}
