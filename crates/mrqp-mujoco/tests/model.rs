//! The generated MuJoCo model against the project's dynamics (the oracle): MuJoCo's forward dynamics equal
//! ABA on the same states and torques, for JVRC-1, the generated human (merged 3-DoF joint centres) and random
//! trees; and the model's mass and sizes match.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use std::sync::Arc;

use mrqp_dynamics::sample::random_tree;
use mrqp_dynamics::{Data, Model, RootJoint, aba, random_configuration};
use mrqp_mujoco::MujocoSim;
use mrqp_sim::{Drive, EntityState, World, WorldEntity};
use mrqp_test_support::SplitMix64;

fn passive(name: &str, model: &Arc<Model>, q: Vec<f64>) -> WorldEntity {
    WorldEntity {
        name: name.to_string(),
        model: model.clone(),
        initial: EntityState {
            q,
            v: vec![0.0; model.nv],
        },
        drive: Drive::Passive,
        soles: Vec::new(),
        body_shapes: false,
        armature: vec![0.0; model.nv],
        damping: vec![0.0; model.nv],
    }
}

fn world(entities: Vec<WorldEntity>) -> World {
    World {
        entities,
        welds: Vec::new(),
        friction: 0.7,
        timestep_s: 0.001,
    }
}

fn jvrc1() -> Arc<Model> {
    let urdf = mrqp_test_support::model_urdf_path("jvrc1").expect("run `cargo xtask models` first");
    Arc::new(Model::compile(&mrqp_urdf::load_file(urdf, RootJoint::FreeFlyer).unwrap().spec).unwrap())
}

fn human() -> Arc<Model> {
    let h =
        mrqp_human::build_human(&mrqp_human::HumanParams::new(1.75, 70.0, mrqp_human::Sex::Male)).unwrap();
    Arc::new(Model::compile(&h.spec).unwrap())
}

/// Largest |MuJoCo − ABA| relative to max(1, |ABA|) over `n` random states, lifted 3 m up (no contact).
fn worst_forward_dynamics_gap(model: &Arc<Model>, seed: u64, n: usize) -> f64 {
    let mut rng = SplitMix64::new(seed);
    let mut q = vec![0.0; model.nq];
    random_configuration(model, &mut || rng.uniform(), &mut q).unwrap();
    let mut sim = MujocoSim::new(&world(vec![passive("e", model, q.clone())])).unwrap();
    let mut data = Data::new(model);
    let mut worst: f64 = 0.0;
    for _ in 0..n {
        random_configuration(model, &mut || rng.uniform(), &mut q).unwrap();
        if model.has_free_flyer() {
            q[2] += 3.0;
        }
        let mut v = vec![0.0; model.nv];
        rng.fill(&mut v, 1.0);
        let mut tau = vec![0.0; model.nv];
        rng.fill(&mut tau, 5.0);
        aba(model, &mut data, &q, &v, &tau).unwrap();
        let a = sim
            .forward_accelerations(
                &[EntityState {
                    q: q.clone(),
                    v: v.clone(),
                }],
                &[&tau],
            )
            .unwrap();
        for (x, y) in a[0].iter().zip(&data.ddq) {
            worst = worst.max((x - y).abs() / y.abs().max(1.0));
        }
    }
    worst
}

#[test]
fn mujoco_forward_dynamics_equals_aba_on_jvrc1() {
    let m = jvrc1();
    let gap = worst_forward_dynamics_gap(&m, 1, 20);
    assert!(gap < 1e-8, "JVRC-1: MuJoCo vs ABA relative gap {gap:e}");
}

#[test]
fn mujoco_forward_dynamics_equals_aba_on_the_generated_human() {
    let m = human();
    let gap = worst_forward_dynamics_gap(&m, 2, 20);
    assert!(gap < 1e-8, "human: MuJoCo vs ABA relative gap {gap:e}");
}

#[test]
fn mujoco_forward_dynamics_equals_aba_on_random_trees() {
    for seed in 0..4 {
        let m = Arc::new(Model::compile(&random_tree(seed, 12, RootJoint::FreeFlyer)).unwrap());
        let gap = worst_forward_dynamics_gap(&m, 10 + seed, 10);
        assert!(
            gap < 1e-8,
            "random tree {seed}: MuJoCo vs ABA relative gap {gap:e}"
        );
    }
}

#[test]
fn a_wrong_mass_would_be_seen() {
    // Negative control of the oracle: the same check against a model whose one link is 1 % heavier fails.
    let m = jvrc1();
    let mut spec = mrqp_urdf::load_file(
        mrqp_test_support::model_urdf_path("jvrc1").unwrap(),
        RootJoint::FreeFlyer,
    )
    .unwrap()
    .spec;
    let l = spec.links.iter_mut().find(|l| l.name == "R_KNEE_S").unwrap();
    l.inertial.as_mut().unwrap().mass *= 1.01;
    let heavier = Arc::new(Model::compile(&spec).unwrap());
    let mut rng = SplitMix64::new(5);
    let mut q = vec![0.0; m.nq];
    random_configuration(&m, &mut || rng.uniform(), &mut q).unwrap();
    q[2] += 3.0;
    let v = vec![0.3; m.nv];
    let tau = vec![1.0; m.nv];
    let mut sim = MujocoSim::new(&world(vec![passive("e", &heavier, q.clone())])).unwrap();
    let a = sim
        .forward_accelerations(
            &[EntityState {
                q: q.clone(),
                v: v.clone(),
            }],
            &[&tau],
        )
        .unwrap();
    let mut data = Data::new(&m);
    aba(&m, &mut data, &q, &v, &tau).unwrap();
    let gap = a[0]
        .iter()
        .zip(&data.ddq)
        .map(|(x, y)| (x - y).abs() / y.abs().max(1.0))
        .fold(0.0, f64::max);
    assert!(gap > 1e-4, "a 1 % mass change went unseen: gap {gap:e}");
}

#[test]
fn sizes_and_mass_match_the_models() {
    let (r, h) = (jvrc1(), human());
    let mut q_r = vec![0.0; r.nq];
    mrqp_dynamics::neutral(&r, &mut q_r).unwrap();
    let mut q_h = vec![0.0; h.nq];
    mrqp_dynamics::neutral(&h, &mut q_h).unwrap();
    q_h[0] = 2.0;
    let sim = MujocoSim::new(&world(vec![passive("jvrc1", &r, q_r), passive("human", &h, q_h)])).unwrap();
    let (nq, nv, nu, _) = sim.sizes();
    assert_eq!((nq, nv, nu), (r.nq + h.nq, r.nv + h.nv, 0));
    let mass = r.total_mass() + h.total_mass();
    assert!(
        (sim.total_mass() - mass).abs() < 1e-9,
        "{} vs {mass}",
        sim.total_mass()
    );
}
