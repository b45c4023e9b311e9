//! The paper's three entities in one QP: JVRC-1 and a generated human (1.75 m, 70 kg) facing it, and a
//! 5 kg pole in the human's hands; each grasp is one force block shared by hand and pole. The robot's
//! grasps are declared inactive: a controller makes them after the reach (`set_contact_active`).
//! Run `cargo xtask models` once (JVRC-1), then `cargo run --release -p mrqp --example three_entities`.
use std::sync::Arc;

use mrqp::dynamics::{InertialSpec, ModelSpec, RootJoint, center_of_mass as com, frame_placement, neutral};
use mrqp::{ContactKind, ContactSpec, ContactSurface as Surface, ControllerBuilder, Data, EntityInput};
use mrqp::{EntitySpec, Gains, Model, Se3, TaskSpec, Vec3};
use mrqp_human::{HumanParams, Sex, build_human, standing_configuration};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let urdf = mrqp_test_support::model_urdf_path("jvrc1")?;
    let robot = Arc::new(Model::compile(
        &mrqp_urdf::load_file(&urdf, RootJoint::FreeFlyer)?.spec,
    )?);
    let person = build_human(&HumanParams::new(1.75, 70.0, Sex::Male))?;
    let human = Arc::new(Model::compile(&person.spec)?);
    let body = InertialSpec::solid_cylinder_y(5.0, 0.015, 1.0);
    let pole = Arc::new(Model::compile(&ModelSpec::rigid_body("pole", "pole", body))?);
    let (mut q_robot, mut q_human) = (vec![0.0; robot.nq], standing_configuration(&person));
    neutral(&robot, &mut q_robot)?;
    q_robot[2] -= at(&robot, &q_robot, "L_ANKLE_P_S")?.z - 0.1077; // soles on the ground
    let z = q_human[2];
    q_human[..7].copy_from_slice(&[1.0, 0.0, z, 0.0, 0.0, 1.0, 0.0]); // 1 m ahead, facing JVRC-1
    let m = (at(&human, &q_human, "RightPalm")? + at(&human, &q_human, "LeftPalm")?) * 0.5;
    let q_pole = [m.x, m.y, m.z, 0.0, 0.0, 0.0, 1.0];

    let mut b = ControllerBuilder::new(0.005);
    let r = b.add_entity(EntitySpec::robot("jvrc1", robot.clone()));
    let h = b.add_entity(EntitySpec::robot("human", human.clone()));
    let p = b.add_entity(EntitySpec::object("pole", pole));
    let (foot, grasp) = (ContactKind::unilateral(0.7, 4)?, ContactKind::bilateral(2000.0)?);
    // JVRC-1's sole: mc_rtc's jvrc_description surfaces (0.2 m × 0.08 m, centre in the ankle frame).
    let sole = Se3::from_translation(Vec3::new(0.0303, -0.0012, -0.1077));
    let hs = person.contact("RightSole").ok_or("no sole")?; // the generated human's sole rectangle
    let soles = [
        Surface::rectangle(0.1, 0.04, sole)?,
        Surface::rectangle(hs.half_extent_x, hs.half_extent_y, Se3::IDENTITY)?,
    ];
    let feet = [
        (r, "L_ANKLE_P_S", 0),
        (r, "R_ANKLE_P_S", 0),
        (h, "RightSole", 1),
        (h, "LeftSole", 1),
    ];
    for (e, f, k) in feet {
        b.add_contact(ContactSpec::with_environment(
            f,
            e,
            f,
            soles[k].clone(),
            foot.clone(),
        ));
    }
    // A grasp: three points, a full wrench; the pole receives the opposite of what the hand receives.
    let tri = [[0.03, 0.0], [-0.015, 0.026], [-0.015, -0.026]].map(|[x, y]| Vec3::new(x, y, 0.0));
    let grip = Surface::from_points_in_link(Se3::IDENTITY, tri.to_vec())?;
    let hands = [
        (r, "R_WRIST_Y_S"),
        (r, "L_WRIST_Y_S"),
        (h, "RightPalm"),
        (h, "LeftPalm"),
    ];
    for (e, f) in hands {
        let c = ContactSpec::between(f, (e, f), (p, "pole"), grip.clone(), grasp.clone());
        b.add_contact(if e == h { c } else { c.initially_inactive() });
    }
    // The robot leans back (CoM target 2 cm behind); the human tracks its posture far above the robot.
    let g = Gains::critically_damped(20.0)?;
    let target = com(&robot, &mut Data::new(&robot), &q_robot, None, None)?;
    let lean = b.add_task(TaskSpec::com(
        "robot_com",
        r,
        target - Vec3::new(0.02, 0.0, 0.0),
        g,
        1e3,
    ));
    b.add_task(TaskSpec::posture(
        "robot_posture",
        r,
        q_robot.clone(),
        true,
        g,
        1.0,
    ));
    b.add_task(TaskSpec::posture(
        "human_posture",
        h,
        q_human.clone(),
        false,
        g,
        1e4,
    ));
    b.add_task(TaskSpec::force_regularisation("forces", 1e-5));
    let mut c = b.build()?;

    let (v_r, v_h, v_p) = (vec![0.0; robot.nv], vec![0.0; human.nv], [0.0; 6]);
    let q_v = [(&q_robot[..], &v_r[..]), (&q_human, &v_h), (&q_pole, &v_p)];
    let out = c.step(&q_v.map(|(q, v)| EntityInput::new(q, v)))?;
    println!(
        "{:?} in {} iterations; force on side A (world z):",
        out.status, out.iterations
    );
    for f in &out.contacts {
        println!("  {:>12} {:+8.1} N", f.name, f.wrench_world.linear.z);
    }
    println!("robot CoM {:?} m", c.task(lean)?.com());
    Ok(())
}

/// The world position (m) of `frame` of `model` at `q`.
fn at(model: &Model, q: &[f64], frame: &str) -> Result<Vec3, Box<dyn std::error::Error>> {
    let mut data = Data::new(model);
    com(model, &mut data, q, None, None)?; // and the forward kinematics
    mrqp::dynamics::update_frame_placements(model, &mut data);
    Ok(frame_placement(model, &data, model.frame_id(frame).ok_or("no such frame")?)?.translation)
}
