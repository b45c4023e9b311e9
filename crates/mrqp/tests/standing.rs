//! JVRC-1 standing on two feet with a CoM task: physics consistency checked independently of the solver,
//! the closed loop with the kinematic integrator, typed errors and the failure fallback.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;
use mrqp::dynamics::{Data, InertialSpec, ModelSpec, rnea_with_external_forces};
use mrqp::spatial::Force;
use mrqp::{
    ActiveSetSettings, BackendChoice, ClarabelSettings, ContactKind, ContactSpec, ControllerBuilder,
    ControllerError, EntityInput, EntitySpec, Gains, Model, Se3, SolveStatus, TaskSpec, Vec3,
};
use mrqp_sim::{EntityState, KinematicIntegrator, Simulator};

#[test]
fn standing_configuration_has_flat_soles_on_the_ground() {
    let model = jvrc1();
    assert_eq!(model.nv, 50);
    let q0 = standing(&model);
    let mut data = Data::new(&model);
    for p in foot_placements(&model, &mut data, &q0) {
        let r = p.rotation;
        let dev = (0..3)
            .flat_map(|i| (0..3).map(move |j| (i, j)))
            .map(|(i, j)| (r.m[i][j] - if i == j { 1.0 } else { 0.0 }).abs())
            .fold(0.0, f64::max);
        assert!(dev < 1e-12, "sole not flat: {dev:e}");
    }
    for s in sole_centres(&model, &mut data, &q0) {
        assert!(s.z.abs() < 1e-12, "sole height {}", s.z);
    }
}

/// One step at a state with non-zero velocities; returns the worst residuals.
fn check_physics(backend: BackendChoice) -> (f64, f64) {
    let model = jvrc1();
    let q0 = standing(&model);
    let target = com_target(&model, &q0);
    let mut st = standing_builder(&model, &q0, target, 0.005);
    st.builder.backend(backend);
    let mut c = st.builder.build().unwrap();
    let mut v = vec![0.0; model.nv];
    for (k, x) in v.iter_mut().enumerate() {
        *x = 0.05 * ((k as f64) * 0.7).sin();
    }
    let out = c.step(&[EntityInput::new(&q0, &v)]).unwrap().clone();
    assert!(out.status.is_solved(), "{:?}", out.status);
    assert!(!out.fallback);
    assert!(out.x.iter().all(|x| x.is_finite()));

    // M q̈ + b − Σ Jᵀ f through RNEA with the contact wrenches as external forces.
    let mut data = Data::new(&model);
    let mut fext = vec![Force::ZERO; model.njoints];
    // The wrenches are given in the world; RNEA takes them in each joint's frame.
    mrqp::dynamics::forward_kinematics(&model, &mut data, &q0).unwrap();
    for (co, foot) in out.contacts.iter().zip(FEET) {
        let frame = &model.frames[model.frame_id(foot).unwrap()];
        let j = frame.parent_joint;
        fext[j] += data.world_from_joint[j].act_inv_force(&co.wrench_world);
    }
    let e = &out.entities[0];
    rnea_with_external_forces(&model, &mut data, &q0, &v, &e.acceleration, &fext).unwrap();
    let mut residual: f64 = 0.0;
    for k in 0..model.nv {
        // Sᵀ τ: the free-flyer rows carry no torque.
        let s_tau = if k < 6 { 0.0 } else { e.torques[k] };
        residual = residual.max((data.tau[k] - s_tau).abs());
    }
    // Torques inside the limits, forces inside the cones.
    for k in 6..model.nv {
        assert!(
            e.torques[k].abs() <= model.effort_limit[k] + 1e-9,
            "joint {k}: {}",
            e.torques[k]
        );
    }
    let mut cone: f64 = f64::NEG_INFINITY;
    let mut total = Vec3::ZERO;
    assert_eq!(out.contacts.len(), st.feet.len());
    for foot in st.feet {
        let co = &out.contacts[foot.index()];
        assert!(
            co.coefficients.iter().all(|&l| l >= -1e-9),
            "{:?}",
            co.coefficients
        );
        let r = co.frame_placement.rotation;
        for f in &co.point_forces_world {
            // Contact frame = ankle frame axes (identity link_from_contact rotation).
            let fc = r.transpose_mul_vec(*f);
            cone = cone.max(fc.x.hypot(fc.y) - MU * fc.z);
            total += *f;
        }
        let contact = c.contact(foot).unwrap();
        let w = contact
            .wrench(
                mrqp_contact::Side::A,
                &co.coefficients,
                &co.frame_placement,
                Vec3::ZERO,
            )
            .unwrap();
        assert_eq!(w, co.wrench_world);
    }
    assert!(cone <= 1e-9, "cone residual {cone}");
    // The feet carry (about) the robot's weight while the CoM accelerates little.
    let weight = model.total_mass() * 9.81;
    assert!(
        total.z > 0.5 * weight && total.z < 1.5 * weight,
        "{} vs {weight}",
        total.z
    );
    let unactuated = e.torques[..6].iter().fold(0.0f64, |m, t| m.max(t.abs()));
    (residual, unactuated)
}

#[test]
fn solution_satisfies_the_equations_of_motion_through_rnea() {
    let (residual, unactuated) = check_physics(BackendChoice::default());
    println!("active set: |RNEA - S^T tau| = {residual:e}, |tau_unactuated| = {unactuated:e}");
    assert!(residual < 1e-8, "{residual:e}");
    assert!(unactuated < 1e-8, "{unactuated:e}");
}

#[test]
fn clarabel_backend_solves_the_same_step() {
    let (residual, unactuated) = check_physics(BackendChoice::Clarabel(ClarabelSettings::default()));
    println!("clarabel: |RNEA - S^T tau| = {residual:e}, |tau_unactuated| = {unactuated:e}");
    assert!(residual < 1e-8, "{residual:e}");
    assert!(unactuated < 1e-8, "{unactuated:e}");
}

struct LoopStats {
    com_error_end: f64,
    com_error_max_after_settle: f64,
    com_error_min_after_settle: f64,
    slip_max: f64,
    worst_step_ms: f64,
    median_step_ms: f64,
}

fn closed_loop(dt: f64, seconds: f64) -> LoopStats {
    let (model, q0, mut c) = standing_controller(dt);
    let target = com_target(&model, &q0);
    let mut sim = KinematicIntegrator::new(vec![(
        ROBOT.to_string(),
        model.clone(),
        EntityState {
            q: q0.clone(),
            v: vec![0.0; model.nv],
        },
    )])
    .unwrap();
    let mut data = Data::new(&model);
    let corners0: Vec<Vec3> = {
        let p = foot_placements(&model, &mut data, &q0);
        let s = sole_surface();
        p.iter()
            .flat_map(|pl| s.points().iter().map(move |x| pl.act_point(*x)))
            .collect()
    };
    let steps = (seconds / dt).round() as usize;
    let settle = (3.0 / dt).round() as usize;
    let mut stats = LoopStats {
        com_error_end: 0.0,
        com_error_max_after_settle: 0.0,
        com_error_min_after_settle: f64::INFINITY,
        slip_max: 0.0,
        worst_step_ms: 0.0,
        median_step_ms: 0.0,
    };
    let mut times = Vec::with_capacity(steps);
    for k in 0..steps {
        let st = &sim.states()[0];
        let out = c.step(&[EntityInput::new(&st.q, &st.v)]).unwrap();
        assert_eq!(out.status, SolveStatus::Solved, "step {k}");
        assert!(!out.fallback);
        times.push(out.timings.total.as_secs_f64() * 1e3);
        let acc = out.entities[0].acceleration.clone();
        sim.step(&[&acc], dt).unwrap();
        let q = &sim.states()[0].q;
        let err = (com(&model, &mut data, q) - target).norm();
        if k >= settle {
            stats.com_error_max_after_settle = stats.com_error_max_after_settle.max(err);
            stats.com_error_min_after_settle = stats.com_error_min_after_settle.min(err);
        }
        stats.com_error_end = err;
        let p = foot_placements(&model, &mut data, q);
        let s = sole_surface();
        for (i, x) in p
            .iter()
            .flat_map(|pl| s.points().iter().map(move |x| pl.act_point(*x)))
            .enumerate()
        {
            stats.slip_max = stats.slip_max.max((x - corners0[i]).norm());
        }
    }
    times.sort_by(f64::total_cmp);
    stats.median_step_ms = times[times.len() / 2];
    stats.worst_step_ms = times[times.len() - 1];
    stats
}

#[test]
fn closed_loop_200hz_holds_the_com_without_slipping() {
    let s = closed_loop(0.005, 10.0);
    println!(
        "200 Hz, 10 s: CoM error at end {:.3e} m, after 3 s in [{:.3e}, {:.3e}] m, slip {:.3e} m, step median {:.3} ms, worst {:.3} ms",
        s.com_error_end,
        s.com_error_min_after_settle,
        s.com_error_max_after_settle,
        s.slip_max,
        s.median_step_ms,
        s.worst_step_ms
    );
    // The CoM settles (the remaining offset is the trade-off with the posture task) and does not drift.
    let drift = s.com_error_max_after_settle - s.com_error_min_after_settle;
    assert!(drift < 1e-4, "CoM drift {drift:e}");
    assert!(
        s.com_error_max_after_settle < 3e-3,
        "{}",
        s.com_error_max_after_settle
    );
    assert!(s.slip_max < 1e-3, "{}", s.slip_max);
}

#[test]
fn closed_loop_1khz_holds_the_com_without_slipping() {
    let s = closed_loop(0.001, 10.0);
    println!(
        "1 kHz, 10 s: CoM error at end {:.3e} m, after 3 s in [{:.3e}, {:.3e}] m, slip {:.3e} m, step median {:.3} ms, worst {:.3} ms",
        s.com_error_end,
        s.com_error_min_after_settle,
        s.com_error_max_after_settle,
        s.slip_max,
        s.median_step_ms,
        s.worst_step_ms
    );
    // The CoM settles (the remaining offset is the trade-off with the posture task) and does not drift.
    let drift = s.com_error_max_after_settle - s.com_error_min_after_settle;
    assert!(drift < 1e-4, "CoM drift {drift:e}");
    assert!(
        s.com_error_max_after_settle < 3e-3,
        "{}",
        s.com_error_max_after_settle
    );
    assert!(s.slip_max < 1e-3, "{}", s.slip_max);
}

#[test]
fn unknown_frames_and_foreign_entities_are_typed_errors() {
    let model = jvrc1();
    let q0 = standing(&model);
    let target = com_target(&model, &q0);
    let mut st = standing_builder(&model, &q0, target, 0.005);
    st.builder.add_contact(ContactSpec::with_environment(
        "ghost",
        st.robot,
        "NO_SUCH_LINK",
        sole_surface(),
        ContactKind::unilateral(MU, 4).unwrap(),
    ));
    let e = st.builder.build().err().unwrap();
    assert_eq!(
        e,
        ControllerError::UnknownFrame {
            entity: ROBOT.into(),
            frame: "NO_SUCH_LINK".into()
        }
    );
    let mut st = standing_builder(&model, &q0, target, 0.005);
    st.builder.add_task(TaskSpec::frame_pose(
        "hand",
        st.robot,
        "R_NO_HAND",
        Se3::IDENTITY,
        Gains::critically_damped(10.0).unwrap(),
        1.0,
    ));
    let e = st.builder.build().err().unwrap();
    assert_eq!(
        e,
        ControllerError::UnknownFrame {
            entity: ROBOT.into(),
            frame: "R_NO_HAND".into()
        }
    );
    // An entity of another builder (index 0, like this builder's robot) is refused, not taken for the robot.
    let mut other = ControllerBuilder::new(0.005);
    let body = InertialSpec::solid_cylinder_y(5.0, 0.02, 1.0);
    let pole_model = Model::compile(&ModelSpec::rigid_body("pole", "pole", body)).unwrap();
    let pole = other.add_entity(EntitySpec::object("pole", std::sync::Arc::new(pole_model)));
    let mut st = standing_builder(&model, &q0, target, 0.005);
    assert_eq!(pole.index(), st.robot.index());
    st.builder.add_task(TaskSpec::com(
        "com2",
        pole,
        target,
        Gains::critically_damped(1.0).unwrap(),
        1.0,
    ));
    let e = st.builder.build().err().unwrap();
    assert_eq!(
        e,
        ControllerError::ForeignHandle {
            what: "entity",
            index: 0
        }
    );
    let mut st = standing_builder(&model, &q0, target, 0.005);
    st.builder.add_task(TaskSpec::force_regularisation("forces", 1.0));
    let e = st.builder.build().err().unwrap();
    assert!(matches!(e, ControllerError::DuplicateName { what: "task", .. }));
    // A frame pose task on an existing frame builds.
    let mut st = standing_builder(&model, &q0, target, 0.005);
    st.builder.add_task(TaskSpec::frame_pose(
        "chest",
        st.robot,
        "WAIST_R_S",
        Se3::IDENTITY,
        Gains::critically_damped(1.0).unwrap(),
        1.0,
    ));
    st.builder.build().unwrap();
}

#[test]
fn bad_states_are_typed_errors() {
    let (model, q0, mut c) = standing_controller(0.005);
    let v = vec![0.0; model.nv];
    let mut q = q0.clone();
    q[10] = f64::NAN;
    assert_eq!(
        c.step(&[EntityInput::new(&q, &v)]).err(),
        Some(ControllerError::NonFiniteState { entity: 0, what: "q" })
    );
    let mut vb = v.clone();
    vb[3] = f64::INFINITY;
    assert_eq!(
        c.step(&[EntityInput::new(&q0, &vb)]).err(),
        Some(ControllerError::NonFiniteState { entity: 0, what: "v" })
    );
    assert!(matches!(
        c.step(&[EntityInput::new(&q0[1..], &v)]).err(),
        Some(ControllerError::StateLength {
            entity: 0,
            what: "q",
            ..
        })
    ));
    assert_eq!(
        c.step(&[]).err(),
        Some(ControllerError::StateCount { expected: 1, got: 0 })
    );
    let mut qn = q0.clone();
    qn[6] = 2.0; // quaternion w: not unit
    assert!(matches!(
        c.step(&[EntityInput::new(&qn, &v)]).err(),
        Some(ControllerError::Dynamics { entity: 0, .. })
    ));
    // A good state still solves afterwards.
    assert!(!c.step(&[EntityInput::new(&q0, &v)]).unwrap().fallback);
}

#[test]
fn a_failed_solve_gives_a_status_and_a_finite_fallback() {
    let model = jvrc1();
    let q0 = standing(&model);
    let target = com_target(&model, &q0);
    // One working-set change is not enough: the solve stops at its iteration limit.
    let settings = ActiveSetSettings {
        max_iterations: 1,
        ..Default::default()
    };
    let mut st = standing_builder(&model, &q0, target, 0.005);
    st.builder.backend(BackendChoice::ActiveSet(settings));
    let mut c = st.builder.build().unwrap();
    let mut v = vec![0.0; model.nv];
    for (k, x) in v.iter_mut().enumerate() {
        *x = 0.05 * ((k as f64) * 0.7).sin();
    }
    let out = c.step(&[EntityInput::new(&q0, &v)]).unwrap();
    assert_eq!(out.status, SolveStatus::MaxIterations);
    assert!(out.fallback);
    assert!(out.objective.is_nan());
    let e = &out.entities[0];
    assert!(e.acceleration.iter().all(|&a| a == 0.0));
    assert!(e.torques.iter().all(|t| t.is_finite()));
    assert!(
        out.contacts
            .iter()
            .all(|co| co.coefficients.iter().all(|&l| l == 0.0))
    );
    assert!(out.contacts.iter().all(|co| co.wrench_world.is_finite()));
}
