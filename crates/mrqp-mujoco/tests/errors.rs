//! Bad inputs end with a clear, typed error: models MuJoCo cannot take, commands it must not get, and a
//! simulation that diverges (stopped, with the state before the step kept).
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use std::sync::Arc;

use mrqp_dynamics::spatial::{Mat3, Se3, Vec3};
use mrqp_dynamics::{Axis, InertialSpec, JointKind, Model, ModelSpec, RootJoint, neutral};
use mrqp_mujoco::MujocoSim;
use mrqp_sim::{
    Drive, EntityCommand, EntityState, Feedforward, PdGains, ReferenceSource, SimError, Simulator, World,
    WorldEntity,
};

fn entity(model: &Arc<Model>, drive: Drive) -> WorldEntity {
    let mut q = vec![0.0; model.nq];
    neutral(model, &mut q).unwrap();
    if model.has_free_flyer() {
        q[2] = 2.0;
    }
    WorldEntity {
        name: "e".into(),
        model: model.clone(),
        initial: EntityState {
            q,
            v: vec![0.0; model.nv],
        },
        drive,
        soles: Vec::new(),
        body_shapes: false,
        armature: vec![0.0; model.nv],
        damping: vec![0.0; model.nv],
    }
}

fn world(e: WorldEntity) -> World {
    World {
        entities: vec![e],
        welds: Vec::new(),
        friction: 0.7,
        timestep_s: 0.001,
    }
}

/// A free body with one arm on a revolute joint; the arm's mass is `arm_mass`.
fn arm(arm_mass: f64) -> Arc<Model> {
    let body = InertialSpec::solid_cylinder_y(2.0, 0.05, 0.3);
    let link = InertialSpec {
        mass: arm_mass,
        com: Vec3::new(0.0, 0.0, -0.1),
        inertia: Mat3::IDENTITY * (1e-3 * arm_mass),
    };
    let spec = ModelSpec::rigid_body("arm", "base", body)
        .with_link("arm", Some(link))
        .with_joint(
            "shoulder",
            JointKind::Revolute {
                axis: Axis::Y.vector(),
            },
            "base",
            "arm",
            Se3::from_translation(Vec3::new(0.0, 0.0, -0.2)),
        );
    let mut spec = spec;
    spec.root_joint = RootJoint::FreeFlyer;
    Arc::new(Model::compile(&spec).unwrap())
}

#[test]
fn a_massless_moving_link_is_refused_with_its_name() {
    let e = MujocoSim::new(&world(entity(&arm(0.0), Drive::Passive)))
        .err()
        .expect("MuJoCo cannot simulate a moving link without mass");
    let msg = e.to_string();
    assert!(matches!(e, SimError::BadWorld(_)), "{msg}");
    assert!(msg.contains("'shoulder'") && msg.contains("no mass"), "{msg}");
    // The same model with a mass loads.
    assert!(MujocoSim::new(&world(entity(&arm(0.5), Drive::Passive))).is_ok());
}

#[test]
fn romeo_massless_fingers_are_refused_not_crashed() {
    // Romeo (example-robot-data) has moving finger links with zero mass, which MuJoCo rejects.
    let urdf = mrqp_test_support::model_urdf_path("romeo").expect("run `cargo xtask models` first");
    let model =
        Arc::new(Model::compile(&mrqp_urdf::load_file(urdf, RootJoint::FreeFlyer).unwrap().spec).unwrap());
    let e = MujocoSim::new(&world(entity(&model, Drive::Passive)))
        .err()
        .expect("a clear refusal");
    assert!(matches!(e, SimError::BadWorld(_)), "{e}");
    assert!(e.to_string().contains("no mass"), "{e}");
}

fn pd(model: &Model) -> Drive {
    let mut gains = vec![PdGains { kp: 10.0, kd: 1.0 }; model.nv];
    for g in gains.iter_mut().take(6) {
        *g = PdGains { kp: 0.0, kd: 0.0 };
    }
    Drive::Pd {
        gains,
        feedforward: Feedforward::Commanded,
        reference: ReferenceSource::Integrated,
    }
}

#[test]
fn bad_commands_are_typed_errors_and_change_nothing() {
    let m = arm(0.5);
    let mut sim = MujocoSim::new(&world(entity(&m, pd(&m)))).unwrap();
    let before = sim.states()[0].clone();
    let acc = vec![0.0; m.nv];
    let mut tau = vec![0.0; m.nv];
    tau[6] = f64::NAN;
    fn cmd<'a>(acc: &'a [f64], t: &'a [f64]) -> EntityCommand<'a> {
        EntityCommand {
            acceleration: acc,
            torque: t,
            reference: None,
        }
    }
    let e = sim.step_with(&[cmd(&acc, &tau)], 0.005).unwrap_err();
    assert!(e.to_string().contains("torque"), "{e}");
    let e = sim.step_with(&[cmd(&acc, &tau[..3])], 0.005).unwrap_err();
    assert!(e.to_string().contains("torque"), "{e}");
    let ok = vec![0.0; m.nv];
    let e = sim.step_with(&[cmd(&acc, &ok)], 0.0025).unwrap_err();
    assert!(
        e.to_string().contains("whole multiple"),
        "a period that is not a multiple of 1 ms: {e}"
    );
    let e = sim
        .step_with(&[cmd(&acc, &ok), cmd(&acc, &ok)], 0.005)
        .unwrap_err();
    assert!(matches!(e, SimError::EntityCount { .. }), "{e}");
    assert_eq!(
        sim.states()[0],
        before,
        "a refused command leaves the state as it was"
    );
    assert!(sim.step_with(&[cmd(&acc, &ok)], 0.005).is_ok());
}

#[test]
fn a_diverging_simulation_stops_with_a_typed_error_and_keeps_the_last_state() {
    let m = arm(0.5);
    let mut sim = MujocoSim::new(&world(entity(&m, pd(&m)))).unwrap();
    let acc = vec![0.0; m.nv];
    let ok = vec![0.0; m.nv];
    sim.step_with(
        &[EntityCommand {
            acceleration: &acc,
            torque: &ok,
            reference: None,
        }],
        0.005,
    )
    .unwrap();
    let before = sim.states()[0].clone();
    // 1e9 N·m on a 0.5 kg arm: the state explodes within the period.
    let mut huge = vec![0.0; m.nv];
    huge[6] = 1e9;
    let e = sim
        .step_with(
            &[EntityCommand {
                acceleration: &acc,
                torque: &huge,
                reference: None,
            }],
            0.005,
        )
        .unwrap_err();
    assert!(matches!(e, SimError::Diverged { .. }), "{e}");
    assert_eq!(
        sim.states()[0],
        before,
        "the states are those before the diverged step"
    );
    // A command MuJoCo would silently zero (beyond 1e10) is an error too.
    let mut sim = MujocoSim::new(&world(entity(&m, pd(&m)))).unwrap();
    huge[6] = 1e300;
    let e = sim
        .step_with(
            &[EntityCommand {
                acceleration: &acc,
                torque: &huge,
                reference: None,
            }],
            0.005,
        )
        .unwrap_err();
    assert!(e.to_string().contains("zeroed"), "{e}");
}
