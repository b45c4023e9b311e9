//! The typed handles of `ControllerBuilder`: a handle of another builder is refused
//! (`ControllerError::ForeignHandle`) instead of reaching the item at its index, a misspelt frame is a
//! build error naming the entity and the frame, and a task handle reaches its own task (a CoM target set
//! through it moves the step's CoM acceleration).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;
use mrqp::dynamics::{Data, center_of_mass};
use mrqp::{Controller, ControllerError, EntityInput, Gains, Task, TaskSpec, Vec3};

const DT: f64 = 0.005;

#[test]
fn a_handle_of_another_builder_is_a_foreign_handle() {
    let model = jvrc1();
    let q0 = standing(&model);
    let target = com_target(&model, &q0);
    // Two builders of the same description: their handles have the same indices, only the builders differ.
    let a = standing_builder(&model, &q0, target, DT);
    let b = standing_builder(&model, &q0, target, DT);
    assert_eq!(
        (a.com.index(), a.feet[0].index()),
        (b.com.index(), b.feet[0].index())
    );
    assert_ne!(a.com, b.com);
    let mut c = b.builder.build().unwrap();

    // Negative control: B's own handles reach B's items.
    assert!(c.task_mut(b.com).is_ok());
    assert!(c.task(b.posture).is_ok());
    assert!(c.data(b.robot).is_ok());
    assert_eq!(c.contact_active(b.feet[0]), Ok(true));

    // A's handles on B's controller.
    let foreign = |what, index| ControllerError::ForeignHandle { what, index };
    assert_eq!(c.task_mut(a.com).err(), Some(foreign("task", a.com.index())));
    assert_eq!(c.task(a.posture).err(), Some(foreign("task", a.posture.index())));
    assert_eq!(c.data(a.robot).err(), Some(foreign("entity", 0)));
    assert_eq!(c.contact_anchor(a.feet[1]).err(), Some(foreign("contact", 1)));
    assert_eq!(c.set_contact_active(a.feet[0], false), Err(foreign("contact", 0)));
    // ... and B's contact at that index is untouched.
    assert_eq!(c.contact_active(b.feet[0]), Ok(true));
    let e = c.task_mut(a.com).err().unwrap();
    println!("{e}");
    assert!(
        e.to_string().contains("not made by this controller's builder"),
        "{e}"
    );
}

#[test]
fn a_misspelt_frame_is_a_build_error_naming_the_entity_and_the_frame() {
    let model = jvrc1();
    let q0 = standing(&model);
    let target = com_target(&model, &q0);
    let reach = |frame: &str| {
        let mut st = standing_builder(&model, &q0, target, DT);
        st.builder.add_task(TaskSpec::frame_position(
            "reach",
            st.robot,
            frame,
            target,
            Gains::critically_damped(10.0).unwrap(),
            1.0,
        ));
        st.builder.build()
    };
    let e = reach("r_wirst").err().unwrap();
    assert_eq!(
        e,
        ControllerError::UnknownFrame {
            entity: ROBOT.into(),
            frame: "r_wirst".into()
        }
    );
    let message = e.to_string();
    println!("{message}");
    assert!(
        message.contains(ROBOT) && message.contains("'r_wirst'"),
        "{message}"
    );
    // Negative control: spelt right, it builds.
    assert!(reach("r_wrist").is_ok());
}

#[test]
fn a_com_target_set_through_the_handle_moves_the_com_acceleration() {
    let model = jvrc1();
    let q0 = standing(&model);
    let target = com_target(&model, &q0);
    let st = standing_builder(&model, &q0, target, DT);
    let mut c = st.builder.build().unwrap();
    let v = vec![0.0; model.nv];
    // One step at rest; the CoM acceleration of its solution, computed independently of the controller.
    let step = |c: &mut Controller| -> Vec3 {
        let out = c.step(&[EntityInput::new(&q0, &v)]).unwrap();
        assert!(out.status.is_solved() && !out.fallback, "{:?}", out.status);
        let a = &out.entities[st.robot.index()].acceleration;
        let mut data = Data::new(&model);
        center_of_mass(&model, &mut data, &q0, Some(&v), Some(a)).unwrap();
        data.com_acceleration
    };
    // The handles reach the tasks they were given for: the CoM task (3 rows, K_p 20) and the posture task
    // (one row per joint).
    assert_eq!(c.task(st.com).unwrap().rows().nrows(), 3);
    assert_eq!(c.task(st.com).unwrap().gains().unwrap().stiffness, 20.0);
    assert_eq!(c.task(st.posture).unwrap().rows().nrows(), model.nv - 6);
    let c0 = com(&model, &mut Data::new(&model), &q0);
    let kp = 20.0;

    // At rest the CoM task asks for c̈ = K_p (c* − c) (weight 1000, above the posture's 1).
    let a0 = step(&mut c);
    assert!((c.task(st.com).unwrap().com() - c0).norm() < 1e-12);
    println!("c̈ {a0:?}, K_p (c* − c) {:?}", (target - c0) * kp);

    // A new target 2 cm to the left, set through the typed handle: the CoM acceleration follows it, by
    // K_p · 2 cm to the left and nothing along the other axes.
    let moved = target + Vec3::new(0.0, 0.02, 0.0);
    c.task_mut(st.com)
        .unwrap()
        .set_target(moved, Vec3::ZERO, Vec3::ZERO)
        .unwrap();
    let a1 = step(&mut c);
    let change = a1 - a0;
    println!("target 2 cm to the left: c̈ {a1:?}, change {change:?}");
    let want = 0.02 * kp;
    assert!((change.y - want).abs() < 2e-2 * want, "{change:?}");
    assert!(change.x.abs() < 1e-5 && change.z.abs() < 1e-5, "{change:?}");

    // Negative control: with the CoM task's weight at 0 (through the `Task` trait) its target no longer
    // moves the CoM.
    c.task_mut(st.com).unwrap().set_weight(0.0).unwrap();
    let a2 = step(&mut c);
    c.task_mut(st.com)
        .unwrap()
        .set_target(target, Vec3::ZERO, Vec3::ZERO)
        .unwrap();
    let a3 = step(&mut c);
    println!("CoM weight 0: c̈ {a2:?}, target back: {a3:?}");
    assert!(a2.y.abs() < 1e-2 * want, "{a2:?}");
    assert!((a3 - a2).norm() < 1e-6, "{a2:?} vs {a3:?}");
}
