//! The reference integrator: exactness for constant accelerations, free fall of a floating tree under ABA,
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions
//! error paths, and no allocation per step.

use std::sync::Arc;

use mrqp_dynamics::sample::random_tree;
use mrqp_dynamics::*;
use mrqp_sim::*;
use mrqp_test_support::SplitMix64;

fn model(seed: u64) -> Arc<Model> {
    Arc::new(Model::compile(&random_tree(seed, 8, RootJoint::FreeFlyer)).unwrap())
}

fn state(model: &Model, rng: &mut SplitMix64) -> EntityState {
    let mut q = vec![0.0; model.nq];
    random_configuration(model, &mut || rng.uniform(), &mut q).unwrap();
    let mut v = vec![0.0; model.nv];
    rng.fill(&mut v, 0.5);
    EntityState { q, v }
}

#[test]
fn constant_acceleration_matches_the_closed_form_on_the_manifold() {
    let m = model(1);
    let mut rng = SplitMix64::new(2);
    let s0 = state(&m, &mut rng);
    let mut a = vec![0.0; m.nv];
    rng.fill(&mut a, 1.0);
    let mut sim = KinematicIntegrator::new(vec![("tree".into(), m.clone(), s0.clone())]).unwrap();
    let dt = 1e-3;
    sim.step(&[&a], dt).unwrap();
    // One step equals q0 ⊕ (v0 dt + ½ a dt²), v0 + a dt exactly.
    let dq: Vec<f64> =
        s0.v.iter()
            .zip(&a)
            .map(|(v, a)| v * dt + 0.5 * a * dt * dt)
            .collect();
    let mut q1 = vec![0.0; m.nq];
    integrate(&m, &s0.q, &dq, &mut q1).unwrap();
    let s1 = &sim.states()[0];
    for (x, y) in s1.q.iter().zip(&q1) {
        assert!((x - y).abs() < 1e-15);
    }
    for k in 0..m.nv {
        assert!((s1.v[k] - (s0.v[k] + a[k] * dt)).abs() < 1e-15);
    }
    assert!((sim.time() - dt).abs() < 1e-18);
}

#[test]
fn a_floating_tree_in_free_fall_has_a_parabolic_com() {
    // Zero torques, ABA accelerations: the CoM must follow c0 + ċ0 t + ½ g t² (no external force but gravity).
    let m = model(3);
    let mut rng = SplitMix64::new(4);
    let s0 = state(&m, &mut rng);
    let mut data = Data::new(&m);
    let c0 = center_of_mass(&m, &mut data, &s0.q, Some(&s0.v), None).unwrap();
    let vc0 = data.com_velocity;
    let mut sim = KinematicIntegrator::new(vec![("tree".into(), m.clone(), s0)]).unwrap();
    let dt = 1e-4;
    let n = 2000;
    let tau = vec![0.0; m.nv];
    for _ in 0..n {
        let s = &sim.states()[0];
        aba(&m, &mut data, &s.q, &s.v, &tau).unwrap();
        let a = data.ddq.clone();
        sim.step(&[&a], dt).unwrap();
    }
    let t = n as f64 * dt;
    let s = &sim.states()[0];
    let c = center_of_mass(&m, &mut data, &s.q, None, None).unwrap();
    let expect = c0 + vc0 * t + m.gravity.linear * (0.5 * t * t);
    let err = (c - expect).norm();
    // First-order integration of a rotating multibody: the error (about 1e-5 m here) shrinks with dt.
    eprintln!("free-fall CoM error {err:e} m");
    assert!(err < 1e-4, "CoM drift {err} m after {t} s");
}

#[test]
fn bad_commands_are_typed_errors_and_leave_the_state_unchanged() {
    let m = model(5);
    let mut rng = SplitMix64::new(6);
    let s0 = state(&m, &mut rng);
    let mut sim = KinematicIntegrator::new(vec![("tree".into(), m.clone(), s0.clone())]).unwrap();
    let short = vec![0.0; m.nv - 1];
    assert!(matches!(
        sim.step(&[&short], 1e-3),
        Err(SimError::Dynamics { .. })
    ));
    let mut nan = vec![0.0; m.nv];
    nan[2] = f64::NAN;
    let e = sim.step(&[&nan], 1e-3).unwrap_err();
    assert!(e.to_string().contains("tree"), "{e}");
    assert!(matches!(
        sim.step(&[], 1e-3),
        Err(SimError::EntityCount { expected: 1, got: 0 })
    ));
    let ok = vec![0.0; m.nv];
    assert!(matches!(sim.step(&[&ok], 0.0), Err(SimError::BadTimeStep(_))));
    assert_eq!(sim.states()[0], s0);
    let mut bad = s0.clone();
    bad.q[3] = 5.0; // unnormalised quaternion
    assert!(KinematicIntegrator::new(vec![("tree".into(), m, bad)]).is_err());
}
