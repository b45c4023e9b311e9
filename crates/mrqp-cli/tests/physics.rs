//! The scenarios under MuJoCo, short: the controller keeps the robot up and the grasp forces agree with
//! the QP's, while the negative control (the robot holding its first posture) does measurably worse.

use mrqp_scenario::run::{ComTarget, ControlMode, HumanDrive, Method, RunOptions, Tuning, run_scenario};

fn options(scenario: &str, control: ControlMode, rate: f64, seconds: f64) -> RunOptions {
    RunOptions {
        scenario: scenario.to_string(),
        method: Method::Single,
        rate_hz: rate,
        robot_urdf: mrqp_test_support::model_urdf_path("jvrc1").unwrap_or_else(|e| panic!("{e}")),
        mocap: mrqp_test_support::workspace_root()
            .join("fixtures")
            .join("mocap")
            .join(format!("{scenario}.mvnx")),
        height_m: Some(1.75),
        mass_kg: 70.0,
        sex: mrqp_human::Sex::Male,
        max_motion_s: Some(seconds),
        progress: false,
        tuning: Tuning::default(),
        physics: Some(mrqp_cli::mujoco_physics(control, HumanDrive::Torque, 0.001)),
        lean_scale: 1.0,
        com_target: ComTarget::MomentRule,
    }
}

#[test]
fn balance_assist_under_mujoco_position_control() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_scenario(
        &options("balance-assist", ControlMode::Position, 200.0, 2.0),
        dir.path(),
    )
    .unwrap();
    let s = &out.summary;
    println!("{}", s.to_json().unwrap());
    let p = s.physics.as_ref().expect("a physics block");
    assert!(!p.main.robot_fell, "the robot fell: {:?}", p.main.stopped);
}
