//! JVRC-1 standing in MuJoCo on its real soles under joint PD with gravity compensation (the positive
//! control), and falling with its motors off (the negative control): the checks the scenarios rely on can
//! say both.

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
