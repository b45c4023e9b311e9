//! The paper's three entities in one QP: JVRC-1, a generated human (1.75 m, 70 kg) facing it 1 m ahead, and a
//! 5 kg pole in the human's hands; each grasp is one force block shared by hand and pole. The robot's grasps
//! start inactive: a controller makes them after the reach (`set_contact_active`).
//! Run `cargo xtask models` once (JVRC-1), then `cargo run --release -p mrqp --example three_entities`.
use mrqp::dynamics::{InertialSpec, ModelSpec, center_of_mass, neutral};
use mrqp::human::{HumanParams, Sex, standing_configuration};
use mrqp::{ContactKind, ContactSpec, ContactSurface as Surface, ControllerBuilder, Data, EntityInput};
use mrqp::{EntitySpec, Gains, Model, Se3, TaskSpec, Vec3, frame_world_placement as at};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let robot = mrqp::load_robot("jvrc1")?;
    let (person, human) = mrqp::human_model(&HumanParams::new(1.75, 70.0, Sex::Male))?;
    let body = InertialSpec::solid_cylinder_y(5.0, 0.015, 1.0);
    let pole = Model::compile(&ModelSpec::rigid_body("pole", "pole", body))?;
    let (mut q_robot, mut q_human) = (vec![0.0; robot.nq], standing_configuration(&person));
    neutral(&robot, &mut q_robot)?;
    // JVRC-1's sole: mc_rtc's jvrc_description surfaces (0.2 m × 0.08 m, centre in the ankle frame).
    let sole = Se3::from_translation(Vec3::new(0.0303, -0.0012, -0.1077));
    q_robot[2] -= at(&robot, &q_robot, "L_ANKLE_P_S")?.translation.z + sole.translation.z; // on the ground
    (q_human[0], q_human[5], q_human[6]) = (1.0, 1.0, 0.0); // 1 m ahead, yawed 180°: facing JVRC-1
    let palm = |f| at(&human, &q_human, f).map(|p| p.translation);
    let m = (palm("RightPalm")? + palm("LeftPalm")?) * 0.5;
    let q_pole = [m.x, m.y, m.z, 0.0, 0.0, 0.0, 1.0];

    let mut b = ControllerBuilder::new(0.005);
    let r = b.add_entity(EntitySpec::robot("jvrc1", robot.clone()));
    let h = b.add_entity(EntitySpec::robot("human", human.clone()));
    let p = b.add_entity(EntitySpec::object("pole", pole.into()));
    let (foot, grasp) = (ContactKind::unilateral(0.7, 4)?, ContactKind::bilateral(2000.0)?);
    let hs = person.contact("RightSole").ok_or("no sole")?; // the generated human's sole rectangle
    let human_sole = Surface::rectangle(hs.half_extent_x, hs.half_extent_y, Se3::IDENTITY)?;
    // A grasp: three points, a full wrench; the pole receives the opposite of what the hand receives.
    let tri = [[0.03, 0.0], [-0.015, 0.026], [-0.015, -0.026]].map(|[x, y]| Vec3::new(x, y, 0.0));
    let grip = Surface::from_points_in_link(Se3::IDENTITY, tri.to_vec())?;
    let robot_limbs = [("L_ANKLE_P_S", "R_WRIST_Y_S"), ("R_ANKLE_P_S", "L_WRIST_Y_S")];
    let human_limbs = [("RightSole", "RightPalm"), ("LeftSole", "LeftPalm")];
    let robot_sole = Surface::rectangle(0.1, 0.04, sole)?;
    for (e, sole, limbs) in [(r, robot_sole, robot_limbs), (h, human_sole, human_limbs)] {
        for (f, hand) in limbs {
            b.add_contact(ContactSpec::with_environment(f, e, f, sole.clone(), foot.clone()));
            let c = ContactSpec::between(hand, (e, hand), (p, "pole"), grip.clone(), grasp.clone());
            b.add_contact(if e == h { c } else { c.initially_inactive() });
        }
    }
    // The robot leans back (CoM target 2 cm behind); the human tracks its posture far above the robot.
    let g = Gains::critically_damped(20.0)?;
    let com0 = center_of_mass(&robot, &mut Data::new(&robot), &q_robot, None, None)?;
    let target = com0 - Vec3::new(0.02, 0.0, 0.0);
    let lean = b.add_task(TaskSpec::com("robot_com", r, target, g, 1e3));
    let (qr, qh) = (q_robot.clone(), q_human.clone());
    b.add_task(TaskSpec::posture("robot_posture", r, qr, true, g, 1.0));
    b.add_task(TaskSpec::posture("human_posture", h, qh, false, g, 1e4));
    b.add_task(TaskSpec::force_regularisation("forces", 1e-5));
    let mut c = b.build()?;

    let (v_r, v_h) = (vec![0.0; robot.nv], vec![0.0; human.nv]);
    let q_v = [(&q_robot[..], &v_r[..]), (&q_human, &v_h), (&q_pole, &[0.0; 6])];
    let out = c.step(&q_v.map(|(q, v)| EntityInput::new(q, v)))?;
    println!("{:?} after {} iterations", out.status, out.iterations);
    for f in &out.contacts {
        println!("  {:>12} {:+8.1} N (world z)", f.name, f.wrench_world.linear.z);
    }
    println!("robot CoM {:?} m", c.task(lean)?.com());
    Ok(())
}
