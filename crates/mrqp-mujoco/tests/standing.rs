//! JVRC-1 standing in MuJoCo on its real soles under joint PD with gravity compensation (the positive
//! control), and falling with its motors off (the negative control): the checks the scenarios rely on can
//! say both.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use std::sync::Arc;

use mrqp_dynamics::spatial::{Se3, Vec3};
use mrqp_dynamics::{
    Data, Model, RootJoint, forward_kinematics, frame_placement, neutral, update_frame_placements,
};
use mrqp_mujoco::{MujocoSim, jvrc1};
use mrqp_sim::{
    Drive, EntityState, Feedforward, PdGains, ReferenceSource, Simulator, SoleSpec, World, WorldEntity,
};

/// mc_rtc's JVRC-1 sole (`R_ANKLE_P_S.rsdf`): centre in the ankle frame and half sizes (m).
const SOLE_CENTRE: [f64; 3] = [0.0303, -0.0012, -0.1077];

fn robot() -> Arc<Model> {
    let urdf = mrqp_test_support::model_urdf_path("jvrc1").expect("run `cargo xtask models` first");
    Arc::new(Model::compile(&mrqp_urdf::load_file(urdf, RootJoint::FreeFlyer).unwrap().spec).unwrap())
}

fn standing(model: &Model) -> Vec<f64> {
    let mut q = vec![0.0; model.nq];
    neutral(model, &mut q).unwrap();
    for (name, value) in [("HIP_P", -0.3), ("KNEE", 0.6), ("ANKLE_P", -0.3)] {
        for side in ["L", "R"] {
            let j = model.joint_id(&format!("{side}_{name}")).unwrap();
            q[model.idx_q[j]] = value;
        }
    }
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, &q).unwrap();
    update_frame_placements(model, &mut data);
    let f = model.frame_id("R_ANKLE_P_S").unwrap();
    let sole = frame_placement(model, &data, f)
        .unwrap()
        .act_point(Vec3::new(0.0, 0.0, SOLE_CENTRE[2]));
    q[2] -= sole.z - 0.0005;
    q
}

fn world(model: &Arc<Model>, gains_scale: f64) -> World {
    let mut gains = vec![PdGains { kp: 0.0, kd: 0.0 }; model.nv];
    let mut armature = vec![0.0; model.nv];
    for j in 2..model.njoints {
        let (kp, kd) = jvrc1::position_gains(&model.names[j]).unwrap();
        gains[model.idx_v[j]] = PdGains {
            kp: kp * gains_scale,
            kd: kd * gains_scale,
        };
        armature[model.idx_v[j]] = jvrc1::armature(&model.names[j]).unwrap();
    }
    let soles = ["R_ANKLE_P_S", "L_ANKLE_P_S"]
        .iter()
        .map(|f| SoleSpec {
            name: f.to_string(),
            frame: f.to_string(),
            frame_from_sole: Se3::from_translation(Vec3::new(
                SOLE_CENTRE[0],
                if f.starts_with('R') {
                    SOLE_CENTRE[1]
                } else {
                    -SOLE_CENTRE[1]
                },
                SOLE_CENTRE[2],
            )),
            half_x: 0.1,
            half_y: 0.04,
        })
        .collect();
    World {
        entities: vec![WorldEntity {
            name: "jvrc1".into(),
            model: model.clone(),
            initial: EntityState {
                q: standing(model),
                v: vec![0.0; model.nv],
            },
            drive: Drive::Pd {
                gains,
                feedforward: Feedforward::Bias,
                reference: ReferenceSource::Held,
            },
            soles,
            body_shapes: true,
            armature,
            damping: vec![jvrc1::DAMPING; model.nv],
        }],
        welds: Vec::new(),
        friction: 0.7,
        timestep_s: 0.001,
    }
}

/// Runs 2 s at a 5 ms control period; returns (base height drop, max stray floor contacts, min CoP margin).
fn run(w: &World) -> (f64, usize, f64) {
    let model = w.entities[0].model.clone();
    let mut sim = MujocoSim::new(w).unwrap();
    let z0 = sim.states()[0].q[2];
    let acc = vec![0.0; model.nv];
    let mut stray = 0;
    let mut margin = f64::INFINITY;
    for _ in 0..400 {
        sim.step(&[&acc], 0.005).unwrap();
        let m = sim.measurements().unwrap();
        stray = stray.max(m.other_floor_contacts[0]);
        for s in &m.soles {
            if s.cop_margin_m.is_finite() {
                margin = margin.min(s.cop_margin_m);
            }
        }
    }
    (z0 - sim.states()[0].q[2], stray, margin)
}

#[test]
fn jvrc1_stands_under_pd_with_gravity_compensation() {
    let m = robot();
    let (drop, stray, margin) = run(&world(&m, 1.0));
    assert!(drop.abs() < 0.01, "base dropped {drop} m");
    assert_eq!(stray, 0, "only the soles touch the floor");
    assert!(
        margin > 0.01,
        "the centre of pressure stays inside the soles (margin {margin} m)"
    );
}

#[test]
fn jvrc1_falls_with_its_motors_off() {
    let m = robot();
    let (drop, stray, _) = run(&world(&m, 0.0));
    assert!(
        drop > 0.25,
        "a robot without motors must collapse (base dropped only {drop} m)"
    );
    assert!(
        stray > 0,
        "and something other than the soles must touch the floor"
    );
}

#[test]
fn the_states_read_back_are_consistent_with_finite_differences() {
    // v read back from MuJoCo (local free-flyer velocity) equals the manifold difference of two
    // consecutive configurations over the step, to first order.
    let m = robot();
    let mut w = world(&m, 1.0);
    w.entities[0].initial.q[2] += 1.0; // falling and turning in the air, tilted 60° about (1, 1, 0)/√2
    let (h, a) = (30f64.to_radians(), std::f64::consts::FRAC_1_SQRT_2);
    w.entities[0].initial.q[3..7].copy_from_slice(&[a * h.sin(), a * h.sin(), 0.0, h.cos()]);
    w.entities[0].initial.v = (0..m.nv).map(|i| 0.3 * ((i as f64) * 0.7).sin()).collect();
    let mut sim = MujocoSim::new(&w).unwrap();
    let acc = vec![0.0; m.nv];
    let dt = 0.001;
    sim.step(&[&acc], dt).unwrap();
    let (q0, v0) = (sim.states()[0].q.clone(), sim.states()[0].v.clone());
    sim.step(&[&acc], dt).unwrap();
    let (q1, v1) = (sim.states()[0].q.clone(), sim.states()[0].v.clone());
    let mut dq = vec![0.0; m.nv];
    mrqp_dynamics::difference(&m, &q0, &q1, &mut dq).unwrap();
    // Semi-implicit Euler: q1 = q0 ⊕ v1 dt, up to MuJoCo integrating the free joint's position with its
    // world velocity where the manifold difference uses the SE(3) exponential: O(|v| |ω| dt) ≈ 1e-4 here.
    let worst = dq
        .iter()
        .zip(&v1)
        .map(|(d, v)| (d / dt - v).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-3, "velocity read back vs finite difference: {worst:e}");
    // The check can fail: the free flyer's linear velocity taken in world axes (MuJoCo's convention) instead
    // of local ones is far off.
    let r = mrqp_dynamics::spatial::Quat::new(q1[3], q1[4], q1[5], q1[6]).to_rotation();
    let world = r * Vec3::new(v1[0], v1[1], v1[2]);
    let wrong = (0..3)
        .map(|i| (dq[i] / dt - [world.x, world.y, world.z][i]).abs())
        .fold(0.0, f64::max);
    assert!(
        wrong > 10.0 * worst,
        "a frame error would show: {wrong:e} vs {worst:e}"
    );
    assert!(
        v0.iter().zip(&v1).any(|(a, b)| (a - b).abs() > 1e-6),
        "the state moves"
    );
}
