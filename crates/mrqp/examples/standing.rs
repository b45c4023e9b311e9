//! JVRC-1 standing on its two soles: a CoM task, a posture task, the dynamics with its torque limits,
//! joint-limit dampers, ten ticks integrated kinematically.
//! Run `cargo xtask models` once (JVRC-1), then `cargo run --release -p mrqp --example standing`.

use mrqp::dynamics::{center_of_mass, integrate, neutral};
use mrqp::{ContactKind, ContactSpec, ContactSurface, ControllerBuilder, Data, EntityInput, EntitySpec};
use mrqp::{Gains, Se3, TaskSpec, Vec3};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let robot = mrqp::load_robot("jvrc1")?; // from the model cache, on a free-flyer root
    let mut q = vec![0.0; robot.nq];
    neutral(&robot, &mut q)?;
    let mut v = vec![0.0; robot.nv];
    let c0 = center_of_mass(&robot, &mut Data::new(&robot), &q, None, None)?;

    let dt = 0.005;
    let mut b = ControllerBuilder::new(dt);
    let jvrc1 = b.add_entity(EntitySpec::robot("jvrc1", robot.clone()));
    // JVRC-1's sole: mc_rtc's jvrc_description surfaces (0.2 m × 0.08 m, centre in the ankle frame).
    let sole = ContactSurface::rectangle(
        0.1,
        0.04,
        Se3::from_translation(Vec3::new(0.0303, -0.0012, -0.1077)),
    )?;
    for foot in ["L_ANKLE_P_S", "R_ANKLE_P_S"] {
        let kind = ContactKind::unilateral(0.7, 4)?;
        b.add_contact(ContactSpec::with_environment(
            foot,
            jvrc1,
            foot,
            sole.clone(),
            kind,
        ));
    }
    // Lower the CoM by 2 cm: the knees bend, the feet stay.
    let target = c0 - Vec3::new(0.0, 0.0, 0.02);
    let com = b.add_task(TaskSpec::com(
        "com",
        jvrc1,
        target,
        Gains::critically_damped(20.0)?,
        1e3,
    ));
    b.add_task(TaskSpec::posture(
        "posture",
        jvrc1,
        q.clone(),
        true,
        Gains::critically_damped(10.0)?,
        1.0,
    ));
    b.add_task(TaskSpec::force_regularisation("forces", 1e-5));
    b.add_joint_limit_dampers(jvrc1);
    let mut c = b.build()?;

    let mut dq = vec![0.0; robot.nv];
    for tick in 0..10 {
        let out = c.step(&[EntityInput::new(&q, &v)])?.clone();
        let a = &out.entities[0].acceleration;
        let feet_z: f64 = out.contacts.iter().map(|f| f.wrench_world.linear.z).sum();
        println!(
            "tick {tick}: {:?}, feet carry {feet_z:.1} N, CoM z {:.4} m",
            out.status,
            c.task(com)?.com().z
        );
        for k in 0..robot.nv {
            dq[k] = v[k] * dt + 0.5 * a[k] * dt * dt;
            v[k] += a[k] * dt;
        }
        let q_now = q.clone();
        integrate(&robot, &q_now, &dq, &mut q)?;
    }
    Ok(())
}
