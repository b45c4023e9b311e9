//! Dynamics rows against RNEA, dampers, contact rows, and the zero-allocation guarantee of `update`.
#![allow(clippy::unwrap_used)] // Test helpers outside #[test] functions may panic too.

mod common;

use common::*;
use faer::Mat;
use mrqp_dynamics::spatial::{Motion, Se3, Vec3};
use mrqp_dynamics::*;
use mrqp_tasks::*;

#[global_allocator]
static GLOBAL: mrqp_test_support::alloc::Counting = mrqp_test_support::alloc::Counting;

fn mb(e: &mut Ent) -> (Mat<f64>, Vec<f64>) {
    crba(&e.model, &mut e.data, &e.q).unwrap();
    let m = e.data.mass_matrix().to_owned();
    nonlinear_effects(&e.model, &mut e.data, &e.q, &e.v).unwrap();
    (m, e.data.tau.clone())
}

#[test]
fn dynamics_rows_reproduce_rnea() {
    let mut e = entity(21, 12, RootJoint::FreeFlyer);
    let act = actuation(&e.model);
    let l = VariableLayout::builder()
        .entity("r", &act)
        .contact("c", 4)
        .build()
        .unwrap();
    let (m, b) = mb(&mut e);
    let na = act.iter().filter(|a| **a).count();
    let limits = TorqueLimits {
        lower: vec![-50.0; na],
        upper: vec![50.0; na],
    };
    let mut dr = DynamicsRows::new(&l, 0, &[0], limits).unwrap();
    let jtg = Mat::from_fn(e.model.nv, 4, |i, j| ((i * 7 + j * 3) % 5) as f64 - 2.0);
    let terms = [ContactTerm {
        contact: 0,
        sign: -1.0,
        jt_g: jtg.as_ref(),
    }];
    dr.update(m.as_ref(), &b, &terms).unwrap();
    let lam = [1.0, 2.0, 0.5, 0.0];
    let mut x = vec![0.0; l.n()];
    x[..e.model.nv].copy_from_slice(&e.a);
    x[e.model.nv..].copy_from_slice(&lam);
    let mut tau = vec![0.0; e.model.nv];
    dr.torques(&l, &x, &terms, &mut tau).unwrap();
    rnea(&e.model, &mut e.data, &e.q, &e.v, &e.a).unwrap();
    for k in 0..e.model.nv {
        let contact: f64 = (0..4).map(|j| jtg[(k, j)] * lam[j]).sum();
        // τ = M a + b − s JᵀG λ with s = −1.
        assert!((tau[k] - (e.data.tau[k] + contact)).abs() < 1e-10, "{k}");
    }
    // Rows: unactuated J x = τ_u − b_u (the row value is M a − s JᵀGλ).
    let mut jx = vec![0.0; 6];
    dr.unactuated.jacobian.mul(&x, &mut jx).unwrap();
    for i in 0..6 {
        assert!((jx[i] + b[i] - tau[i]).abs() < 1e-10);
        assert_eq!(dr.unactuated.lower[i], -b[i]);
        assert!(dr.unactuated.is_equality(i));
    }
    assert_eq!(dr.actuated.upper[0], 50.0 - b[6]);
    // Human torque task: its residual is τ on the actuated rows.
    let mut ht = HumanTorqueTask::new(&l, 0, &[0], 1.0).unwrap();
    ht.update(m.as_ref(), &b, &terms).unwrap();
    let want: f64 = tau[6..].iter().map(|t| t * t).sum();
    assert!((ht.rows().cost(&x).unwrap() - want).abs() < 1e-8 * (1.0 + want));
    // Wrong inputs.
    assert!(dr.update(m.as_ref(), &b[1..], &terms).is_err());
    assert!(dr.update(m.as_ref(), &b, &[]).is_err());
    let bad = [ContactTerm {
        contact: 0,
        sign: 2.0,
        jt_g: jtg.as_ref(),
    }];
    assert!(dr.update(m.as_ref(), &b, &bad).is_err());
    // With torque variables: equality rows with −I on τ and bounds on τ.
    let l2 = VariableLayout::builder()
        .entity_with_torques("r", &act)
        .contact("c", 4)
        .build()
        .unwrap();
    let mut d2 = DynamicsRows::new(
        &l2,
        0,
        &[0],
        TorqueLimits::symmetric(&e.model.effort_limit, &l2.entities()[0].actuated_indices),
    )
    .unwrap();
    d2.update(m.as_ref(), &b, &terms).unwrap();
    assert!(d2.actuated.is_equality(0));
    assert_eq!(d2.torque_bounds.as_ref().unwrap().upper[0], 100.0);
}

/// A single revolute joint driven at its acceleration bound stays within its limits.
#[test]
fn joint_limit_damper_keeps_the_joint_inside() {
    let spec = ModelSpec::new("one")
        .with_link("base", None)
        .with_link(
            "arm",
            Some(InertialSpec {
                mass: 1.0,
                com: Vec3::X,
                inertia: spatial::Mat3::IDENTITY,
            }),
        )
        .with_joint(
            "j",
            JointKind::Revolute { axis: Vec3::Z },
            "base",
            "arm",
            Se3::IDENTITY,
        );
    let mut spec = spec;
    spec.joints[0].limits = JointLimits {
        lower: -1.0,
        upper: 1.0,
        velocity: 3.0,
        effort: 10.0,
    };
    spec.root_joint = RootJoint::Fixed;
    let model = Model::compile(&spec).unwrap();
    let l = VariableLayout::builder().entity("r", &[true]).build().unwrap();
    let dt = 0.005;
    for dir in [1.0, -1.0] {
        let mut d = JointLimitDamper::new(&l, 0, &model, dt).unwrap();
        let (mut q, mut v) = (0.0, 0.0);
        for _ in 0..600 {
            d.update(&[q], &[v]).unwrap();
            let a = if dir > 0.0 {
                d.bounds.upper[0]
            } else {
                d.bounds.lower[0]
            };
            assert!(d.bounds.lower[0] <= d.bounds.upper[0]);
            q += v * dt + 0.5 * a * dt * dt;
            v += a * dt;
            assert!(v.abs() <= 3.0 + 1e-12, "velocity limit: {v}");
            assert!(
                q < 1.0 - 0.01 * 2.0 * 0.5 && q > -1.0 + 0.01 * 2.0 * 0.5,
                "q = {q}"
            );
        }
        // It got close to the limit (inside the interaction zone).
        assert!(q * dir > 1.0 - 0.1 * 2.0, "q = {q}");
    }
    assert!(JointLimitDamper::new(&l, 0, &model, 0.0).is_err());
    let mut d = JointLimitDamper::new(&l, 0, &model, dt).unwrap();
    assert!(d.update(&[f64::NAN], &[0.0]).is_err());
}

#[test]
fn com_damper_formula() {
    let mut e = entity(22, 8, RootJoint::FreeFlyer);
    let l = VariableLayout::builder()
        .entity("r", &actuation(&e.model))
        .build()
        .unwrap();
    let s = EntityScratch::new(&e.model);
    prepare_entity(&e.model, &mut e.data, &s, &e.q, &e.v, false).unwrap();
    let c = e.data.com();
    let p = DamperParams {
        interaction: 0.05,
        security: 0.01,
        damping: 0.2,
        damping_offset: 0.0,
    };
    let dt = 0.005;
    let mut cd = ComBoundDamper::new(&l, 0, 4, p, dt).unwrap();
    // Half-plane 2 x ≥ 2 (c_x − 0.03): d = 0.03 (inside the interaction zone); second one far away.
    cd.set_polygon(&[[2.0, 0.0], [0.0, 1.0]], &[2.0 * (c.x - 0.03), c.y - 1.0])
        .unwrap();
    cd.update(&e.data).unwrap();
    assert!((cd.distances()[0] - 0.03).abs() < 1e-12);
    let dd = e.data.com_velocity.x;
    let want = (-0.2 * (0.03 - 0.01) / (0.05 - 0.01) - dd) / dt - e.data.com_acceleration.x;
    assert!((cd.rows.lower[0] - want).abs() < 1e-9 * (1.0 + want.abs()));
    assert_eq!(cd.rows.lower[1], f64::NEG_INFINITY);
    assert_eq!(cd.rows.lower[2], f64::NEG_INFINITY);
    let j = cd.rows.jacobian.to_dense();
    for k in 0..e.model.nv {
        assert!((j[(0, k)] - e.data.com_jacobian()[(0, k)]).abs() < 1e-15);
    }
    assert!(cd.set_polygon(&[[0.0, 0.0]], &[0.0]).is_err());
    assert!(cd.set_polygon(&[[1.0, 0.0]; 5], &[0.0; 5]).is_err());
    assert!(
        ComBoundDamper::new(
            &l,
            0,
            4,
            DamperParams {
                interaction: 0.01,
                ..p
            },
            dt
        )
        .is_err()
    );
}

#[test]
fn contact_and_collision_rows() {
    let l = VariableLayout::builder()
        .entity("a", &[true; 2])
        .entity("b", &[true; 3])
        .build()
        .unwrap();
    let ja = Mat::from_fn(3, 2, |i, j| (i + j) as f64);
    let jb = Mat::from_fn(3, 3, |i, j| (i * j) as f64 + 1.0);
    let a = ContactSide {
        jacobian: ja.as_ref(),
        drift: Vec3::new(1.0, 0.0, 0.0),
        velocity: Vec3::new(0.0, 1.0, 0.0),
        position: Vec3::new(0.0, 0.0, 1.0),
    };
    let b = ContactSide {
        jacobian: jb.as_ref(),
        drift: Vec3::ZERO,
        velocity: Vec3::ZERO,
        position: Vec3::ZERO,
    };
    let mut c = ContactKinematicRows::point(&l, 0, Some(1), 4.0, 2.0).unwrap();
    c.update_point(&a, Some(&b)).unwrap();
    assert_eq!(c.rows.lower, vec![-1.0, -2.0, -4.0]);
    let d = c.rows.jacobian.to_dense();
    assert_eq!(d[(1, 1)], 2.0);
    assert_eq!(d[(2, 2 + 2)], -5.0);
    assert!(c.update_point(&a, None).is_err());
    let mut col = CollisionDamper::new(
        &l,
        0,
        Some(1),
        DamperParams {
            interaction: 0.1,
            security: 0.02,
            damping: 0.0,
            damping_offset: 0.5,
        },
        0.01,
    )
    .unwrap();
    col.update(0.2, Vec3::Z, &a, Some(&b)).unwrap();
    assert_eq!(col.rows.lower[0], f64::NEG_INFINITY);
    col.update(0.06, Vec3::Z, &a, Some(&b)).unwrap();
    // ḋ = 0, automatic ξ = ξ_off = 0.5: (−0.5·0.04/0.08 − 0)/0.01 − nᵀ(0 − 0) = −25.
    assert!((col.rows.lower[0] + 25.0).abs() < 1e-12);
    let dj = col.rows.jacobian.to_dense();
    assert_eq!((dj[(0, 0)], dj[(0, 1)], dj[(0, 2)]), (-2.0, -3.0, 1.0));
    assert!(col.update(0.06, Vec3::new(0.0, 0.0, 2.0), &a, Some(&b)).is_err());
    let mut s = ContactKinematicRows::surface(&l, 0, None, 1.0, 1.0).unwrap();
    let j6 = Mat::from_fn(6, 2, |i, j| (i + j) as f64);
    let sa = SurfaceSide {
        jacobian: j6.as_ref(),
        drift: Motion::ZERO,
        velocity: Motion::ZERO,
        placement: Se3::IDENTITY,
    };
    s.update_surface(&sa, SurfaceOther::Anchor(Se3::IDENTITY), true)
        .unwrap();
    assert!(s.update_point(&a, None).is_err());
}

#[test]
fn updates_do_not_allocate() {
    let mut e = entity(23, 20, RootJoint::FreeFlyer);
    let mut h = {
        let model = Model::compile(&mrqp_dynamics::sample::spherical_human(2)).unwrap();
        let data = Data::new(&model);
        let mut q = vec![0.0; model.nq];
        neutral(&model, &mut q).unwrap();
        let v = vec![0.1; model.nv];
        Ent {
            a: v.clone(),
            model,
            data,
            q,
            v,
        }
    };
    let l = VariableLayout::builder()
        .entity("robot", &actuation(&e.model))
        .entity("human", &actuation(&h.model))
        .contact("hands", 8)
        .build()
        .unwrap();
    let g = Gains::critically_damped(10.0).unwrap();
    let fr = e.model.frames.last().unwrap().name.clone();
    let fh = h.model.frames.last().unwrap().name.clone();
    let se = EntityScratch::new(&e.model);
    let sh = EntityScratch::new(&h.model);
    let mut pose = FramePoseTask::new(&l, 0, &e.model, &fr, g, 1.0).unwrap();
    let mut pos = FramePositionTask::new(&l, 0, &e.model, &fr, g, 1.0).unwrap();
    let mut ori = FrameOrientationTask::new(&l, 0, &e.model, &fr, g, 1.0).unwrap();
    let mut post = PostureTask::new(&l, 0, &e.model, &e.q, true, g, 1.0).unwrap();
    let mut com = ComTask::new(&l, 0, &e.model, Vec3::ZERO, g, 1.0).unwrap();
    let mut mom = MomentumTask::new(&l, 0, &e.model, 1.0, 1.0).unwrap();
    let mut rel = RelativePoseTask::new(&l, (0, &e.model, &fr), (1, &h.model, &fh), g, 1.0).unwrap();
    let mut mir = MirroredHandTask::new(&l, 0, &e.model, &fr, g, 1.0).unwrap();
    mir.set_inputs(Se3::IDENTITY, Se3::IDENTITY).unwrap();
    let mut force = ForceRegularisationTask::new(&l, &[0], 1.0).unwrap();
    let (mh, bh) = mb(&mut h);
    let jtg = Mat::from_fn(h.model.nv, 8, |i, j| (i + j) as f64 * 0.01);
    let mut ht = HumanTorqueTask::new(&l, 1, &[0], 1.0).unwrap();
    let na = l.entities()[1].actuated_indices.len();
    let mut dr = DynamicsRows::new(
        &l,
        1,
        &[0],
        TorqueLimits {
            lower: vec![-1e3; na],
            upper: vec![1e3; na],
        },
    )
    .unwrap();
    let mut jl = JointLimitDamper::new(&l, 0, &e.model, 0.005).unwrap();
    let dp = DamperParams {
        interaction: 0.05,
        security: 0.01,
        damping: 0.0,
        damping_offset: 0.1,
    };
    let mut cd = ComBoundDamper::new(&l, 0, 4, dp, 0.005).unwrap();
    cd.set_polygon(&[[1.0, 0.0], [-1.0, 0.0]], &[-0.1, -0.1]).unwrap();
    let mut ck = ContactKinematicRows::point(&l, 0, Some(1), 1.0, 1.0).unwrap();
    let mut col = CollisionDamper::new(&l, 0, Some(1), dp, 0.005).unwrap();
    let mut fs_e = FrameState::new(&e.model, &fr).unwrap();
    let mut fs_h = FrameState::new(&h.model, &fh).unwrap();
    let x = vec![0.0; l.n()];
    let mut tau = vec![0.0; h.model.nv];
    mrqp_test_support::alloc::start();
    for _ in 0..3 {
        prepare_entity(&e.model, &mut e.data, &se, &e.q, &e.v, true).unwrap();
        prepare_entity(&h.model, &mut h.data, &sh, &h.q, &h.v, false).unwrap();
        pose.update(&e.model, &e.data).unwrap();
        pos.update(&e.model, &e.data).unwrap();
        ori.update(&e.model, &e.data).unwrap();
        post.update(&e.model, &e.q, &e.v).unwrap();
        com.update(&e.model, &e.data).unwrap();
        mom.update(&e.model, &e.data).unwrap();
        rel.update(&e.model, &e.data, &h.model, &h.data).unwrap();
        mir.update(&e.model, &e.data).unwrap();
        force.set_target(&[0.0; 8]).unwrap();
        let terms = [ContactTerm {
            contact: 0,
            sign: -1.0,
            jt_g: jtg.as_ref(),
        }];
        ht.update(mh.as_ref(), &bh, &terms).unwrap();
        dr.update(mh.as_ref(), &bh, &terms).unwrap();
        dr.torques(&l, &x, &terms, &mut tau).unwrap();
        jl.update(&e.q, &e.v).unwrap();
        cd.update(&e.data).unwrap();
        fs_e.update(&e.model, &e.data).unwrap();
        fs_h.update(&h.model, &h.data).unwrap();
        let sa = ContactSide {
            jacobian: fs_e.jacobian.as_ref().subrows(0, 3),
            drift: fs_e.drift.linear,
            velocity: fs_e.velocity.linear,
            position: fs_e.placement.translation,
        };
        let sb = ContactSide {
            jacobian: fs_h.jacobian.as_ref().subrows(0, 3),
            drift: fs_h.drift.linear,
            velocity: fs_h.velocity.linear,
            position: fs_h.placement.translation,
        };
        ck.update_point(&sa, Some(&sb)).unwrap();
        col.update(0.03, Vec3::Z, &sa, Some(&sb)).unwrap();
    }
    assert_eq!(mrqp_test_support::alloc::stop(), 0);
}
