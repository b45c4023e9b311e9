//! Tasks against finite differences, least-squares solutions, hand-computed cases and typed errors.
#![allow(clippy::unwrap_used)] // Test helpers outside #[test] functions may panic too.

mod common;

use common::*;
use faer::Mat;
use mrqp_dynamics::sample::SpatialRng;
use mrqp_dynamics::spatial::{Mat3, Quat, Se3, Vec3, exp3, log3};
use mrqp_dynamics::*;
use mrqp_tasks::*;

fn layout_of(ents: &[&Ent]) -> VariableLayout {
    let mut b = VariableLayout::builder();
    for (i, e) in ents.iter().enumerate() {
        b = b.entity(format!("e{i}"), &actuation(&e.model));
    }
    b.contact("c0", 8).build().unwrap()
}

fn prepare(e: &mut Ent) {
    let s = EntityScratch::new(&e.model);
    prepare_entity(&e.model, &mut e.data, &s, &e.q, &e.v, true).unwrap();
}

/// `J a` over the entity blocks given by `(block, a)`.
fn j_times(rows: &TaskRows, layout: &VariableLayout, parts: &[(VariableBlock, &[f64])]) -> Vec<f64> {
    let mut x = vec![0.0; layout.n()];
    for (b, a) in parts {
        x[layout.block(*b).unwrap()].copy_from_slice(a);
    }
    let mut out = vec![0.0; rows.nrows()];
    rows.jacobian.mul(&x, &mut out).unwrap();
    out
}

fn frame_pos(model: &Model, data: &mut Data, q: &[f64], f: FrameId) -> Se3 {
    forward_kinematics(model, data, q).unwrap();
    frame_placement(model, data, f).unwrap()
}

#[test]
fn layout_offsets_and_errors() {
    let l = VariableLayout::builder()
        .entity("robot", &[false, false, true, true])
        .entity_with_torques("human", &[false, true, true])
        .entity("pole", &[false; 6])
        .contact("feet", 16)
        .contact("hands", 8)
        .build()
        .unwrap();
    assert_eq!(l.block(VariableBlock::Acceleration(0)).unwrap(), 0..4);
    assert_eq!(l.block(VariableBlock::Acceleration(1)).unwrap(), 4..7);
    assert_eq!(l.block(VariableBlock::Acceleration(2)).unwrap(), 7..13);
    assert_eq!(l.block(VariableBlock::Torque(1)).unwrap(), 13..15);
    assert_eq!(l.block(VariableBlock::Force(0)).unwrap(), 15..31);
    assert_eq!(l.block(VariableBlock::Force(1)).unwrap(), 31..39);
    assert_eq!(l.n(), 39);
    assert_eq!(l.entity_id("pole").unwrap(), 2);
    assert_eq!(l.contact_id("hands").unwrap(), 1);
    assert!(matches!(
        l.block(VariableBlock::Torque(0)),
        Err(TaskError::UnknownBlock(_))
    ));
    assert!(matches!(
        l.block(VariableBlock::Force(2)),
        Err(TaskError::UnknownBlock(_))
    ));
    assert!(matches!(
        l.entity_id("nobody"),
        Err(TaskError::UnknownName { .. })
    ));
    let dup = VariableLayout::builder()
        .entity("a", &[true])
        .entity("a", &[true])
        .build();
    assert!(matches!(
        dup,
        Err(TaskError::DuplicateName { what: "entity", .. })
    ));
    let dup = VariableLayout::builder().contact("c", 4).contact("c", 4).build();
    assert!(matches!(
        dup,
        Err(TaskError::DuplicateName { what: "contact", .. })
    ));
    assert!(VariableLayout::builder().contact("c", 0).build().is_err());
    assert!(TaskRows::new(&l, 2, &[VariableBlock::Force(0), VariableBlock::Force(0)]).is_err());
}

#[test]
fn gains_default_to_critical_damping() {
    let g = Gains::critically_damped(25.0).unwrap();
    assert_eq!(g.damping, 10.0);
    assert!(Gains::critically_damped(-1.0).is_err());
    assert!(Gains::new(1.0, f64::NAN).is_err());
}

/// `J a + J̇ v` (rows with zero gains: `r = −J̇ v`) equals the second derivative of the frame position
/// (central differences), and the angular part equals `ω̇` (differences of the rotation).
#[test]
fn frame_pose_rows_match_finite_differences() {
    for (seed, root) in [
        (1, RootJoint::FreeFlyer),
        (2, RootJoint::Fixed),
        (3, RootJoint::FreeFlyer),
    ] {
        let mut e = entity(seed, 12, root);
        let l = layout_of(&[&e]);
        let fname = e.model.frames.last().unwrap().name.clone();
        let f = e.model.frame_id(&fname).unwrap();
        prepare(&mut e);
        let mut task =
            FramePoseTask::new(&l, 0, &e.model, &fname, Gains::new(0.0, 0.0).unwrap(), 1.0).unwrap();
        task.update(&e.model, &e.data).unwrap();
        let ja = j_times(task.rows(), &l, &[(VariableBlock::Acceleration(0), &e.a)]);
        let acc: Vec<f64> = ja.iter().zip(&task.rows().rhs).map(|(j, r)| j - r).collect();
        let h = 1e-3;
        let pl = |t: f64, d: &mut Data| frame_pos(&e.model, d, &q_at(&e.model, &e.q, &e.v, &e.a, t), f);
        let mut d = Data::new(&e.model);
        let (pm, p0, pp) = (pl(-h, &mut d), pl(0.0, &mut d), pl(h, &mut d));
        let ddp = (pp.translation - p0.translation * 2.0 + pm.translation) * (1.0 / (h * h));
        for i in 0..3 {
            assert!(
                (acc[i] - ddp[i]).abs() < 1e-5 * (1.0 + ddp[i].abs()),
                "{seed} {i}: {} {}",
                acc[i],
                ddp[i]
            );
        }
        // ω(t) ≈ log3(R(t+h) R(t−h)ᵀ)/(2h) (world axes); ω̇(0) by central differences.
        let w = |t: f64, d: &mut Data| {
            let (a, b) = (pl(t + h, d), pl(t - h, d));
            log3(&(a.rotation * b.rotation.transpose())) * (0.5 / h)
        };
        let dw = (w(h, &mut d) - w(-h, &mut d)) * (0.5 / h);
        for i in 0..3 {
            assert!(
                (acc[3 + i] - dw[i]).abs() < 1e-4 * (1.0 + dw[i].abs()),
                "{seed} ang {i}: {} {}",
                acc[3 + i],
                dw[i]
            );
        }
        // The velocity used by the rows is J v.
        let jv = j_times(task.rows(), &l, &[(VariableBlock::Acceleration(0), &e.v)]);
        let vel = task.frame_state().velocity;
        for i in 0..3 {
            assert!((jv[i] - vel.linear[i]).abs() < 1e-12);
            assert!((jv[3 + i] - vel.angular[i]).abs() < 1e-12);
        }
    }
}

/// With gains, the least-squares acceleration achieves `ÿ*` and makes the cost zero.
#[test]
fn frame_task_cost_vanishes_at_desired_acceleration() {
    let mut e = entity(4, 14, RootJoint::FreeFlyer);
    let l = layout_of(&[&e]);
    let fname = e.model.frames.last().unwrap().name.clone();
    prepare(&mut e);
    let gains = Gains::critically_damped(9.0).unwrap();
    let target = Se3::new(exp3(Vec3::new(0.1, -0.2, 0.3)), Vec3::new(0.2, 0.1, 0.4));
    for axes in [Axes::World, Axes::Local] {
        let mut task = FramePoseTask::new(&l, 0, &e.model, &fname, gains, 3.0).unwrap();
        task.set_target(FrameTarget::fixed(target)).unwrap();
        task.set_axes(axes);
        task.set_dim_weights(&[1.0, 2.0, 3.0, 1.0, 1.0, 0.5]).unwrap();
        task.update(&e.model, &e.data).unwrap();
        assert_eq!(task.rows().weights, vec![3.0, 6.0, 9.0, 3.0, 3.0, 1.5]);
        let j = task.rows().jacobian.to_dense();
        let x = min_norm(&j, &task.rows().rhs);
        assert!(task.rows().cost(&x).unwrap() < 1e-20);
        // J q̈ + J̇ v = ÿ* = −K_p e − K_d ė (world axes).
        let mut task_w = FramePoseTask::new(&l, 0, &e.model, &fname, gains, 1.0).unwrap();
        task_w.set_target(FrameTarget::fixed(target)).unwrap();
        task_w.update(&e.model, &e.data).unwrap();
        let fs = task_w.frame_state().clone();
        let jx = j_times(
            task_w.rows(),
            &l,
            &[(VariableBlock::Acceleration(0), &x[..e.model.nv])],
        );
        let err = task_w.error();
        for i in 0..3 {
            let yl = -gains.stiffness * err.linear[i] - gains.damping * fs.velocity.linear[i];
            let ya = -gains.stiffness * err.angular[i] - gains.damping * fs.velocity.angular[i];
            assert!((jx[i] + fs.drift.linear[i] - yl).abs() < 1e-9);
            assert!((jx[3 + i] + fs.drift.angular[i] - ya).abs() < 1e-9);
        }
    }
    // The error is log3(R R*ᵀ) and p − p*.
    let mut task = FrameOrientationTask::new(&l, 0, &e.model, &fname, gains, 1.0).unwrap();
    task.set_target(FrameTarget::fixed(target)).unwrap();
    task.update(&e.model, &e.data).unwrap();
    let pl = task.frame_state().placement;
    let er = log3(&(pl.rotation * target.rotation.transpose()));
    assert!((task.error().angular - er).norm() < 1e-14);
    let mut task = FramePositionTask::new(&l, 0, &e.model, &fname, gains, 1.0).unwrap();
    task.update(&e.model, &e.data).unwrap();
    assert_eq!(task.rows().nrows(), 3);
}

#[test]
fn com_and_momentum_rows_match_finite_differences() {
    let mut e = entity(5, 15, RootJoint::FreeFlyer);
    let l = layout_of(&[&e]);
    prepare(&mut e);
    let zero = Gains::new(0.0, 0.0).unwrap();
    let mut com = ComTask::new(&l, 0, &e.model, Vec3::ZERO, zero, 1.0).unwrap();
    com.update(&e.model, &e.data).unwrap();
    let ja = j_times(com.rows(), &l, &[(VariableBlock::Acceleration(0), &e.a)]);
    let h = 1e-3;
    let mut d = Data::new(&e.model);
    let mut c =
        |t: f64| center_of_mass(&e.model, &mut d, &q_at(&e.model, &e.q, &e.v, &e.a, t), None, None).unwrap();
    let ddc = (c(h) - c(0.0) * 2.0 + c(-h)) * (1.0 / (h * h));
    for i in 0..3 {
        let acc = ja[i] - com.rows().rhs[i];
        assert!(
            (acc - ddc[i]).abs() < 1e-5 * (1.0 + ddc[i].abs()),
            "{acc} {}",
            ddc[i]
        );
    }
    // Exact CoM acceleration from the dynamics crate at (q, v, a).
    center_of_mass(&e.model, &mut d, &e.q, Some(&e.v), Some(&e.a)).unwrap();
    for i in 0..3 {
        assert!((ja[i] - com.rows().rhs[i] - d.com_acceleration[i]).abs() < 1e-10);
    }
    // Momentum: A_G a + Ȧ_G v equals ḣ_G from the dynamics crate.
    let mut mt = MomentumTask::new(&l, 0, &e.model, 0.0, 1.0).unwrap();
    mt.update(&e.model, &e.data).unwrap();
    let ja = j_times(mt.rows(), &l, &[(VariableBlock::Acceleration(0), &e.a)]);
    centroidal_momentum_time_variation(&e.model, &mut d, &e.q, &e.v, &e.a).unwrap();
    let hd = d.centroidal_momentum_rate.to_array();
    for i in 0..6 {
        assert!(
            (ja[i] - mt.rows().rhs[i] - hd[i]).abs() < 1e-9 * (1.0 + hd[i].abs()),
            "{i}"
        );
    }
    // CoM task with gains: cost zero at the least-squares acceleration, ÿ* reached.
    let g = Gains::critically_damped(5.0).unwrap();
    let target = Vec3::new(0.1, 0.0, 0.5);
    let mut com = ComTask::new(&l, 0, &e.model, target, g, 100.0).unwrap();
    com.update(&e.model, &e.data).unwrap();
    let x = min_norm(&com.rows().jacobian.to_dense(), &com.rows().rhs);
    assert!(com.rows().cost(&x).unwrap() < 1e-18);
    let jx = j_times(
        com.rows(),
        &l,
        &[(VariableBlock::Acceleration(0), &x[..e.model.nv])],
    );
    for i in 0..3 {
        let y = -g.stiffness * (e.data.com()[i] - target[i]) - g.damping * e.data.com_velocity[i];
        assert!((jx[i] + e.data.com_acceleration[i] - y).abs() < 1e-9);
    }
}

#[test]
fn posture_rows_on_the_manifold() {
    let mut e = entity(6, 10, RootJoint::FreeFlyer);
    let l = layout_of(&[&e]);
    let mut target = vec![0.0; e.model.nq];
    let mut rng = mrqp_test_support::SplitMix64::new(77);
    random_configuration(&e.model, &mut || rng.uniform(), &mut target).unwrap();
    let g = Gains::critically_damped(4.0).unwrap();
    let mut p = PostureTask::new(&l, 0, &e.model, &target, true, g, 2.0).unwrap();
    assert_eq!(p.nrows(), e.model.nv - 6);
    assert_eq!(p.coordinates()[0], 6);
    p.update(&e.model, &e.q, &e.v).unwrap();
    let mut err = vec![0.0; e.model.nv];
    difference(&e.model, &target, &e.q, &mut err).unwrap();
    for (i, &c) in p.coordinates().iter().enumerate() {
        assert!((p.rows().rhs[i] - (-4.0 * err[c] - 4.0 * e.v[c])).abs() < 1e-12);
    }
    let j = p.rows().jacobian.to_dense();
    assert_eq!(j[(0, 6)], 1.0);
    assert_eq!(j[(0, 0)], 0.0);
    let full = PostureTask::new(&l, 0, &e.model, &target, false, g, 2.0).unwrap();
    assert_eq!(full.nrows(), e.model.nv);
    // At the target with zero velocity the rows ask for zero acceleration.
    p.update(&e.model, &target, &vec![0.0; e.model.nv]).unwrap();
    assert!(p.rows().rhs.iter().all(|r| r.abs() < 1e-12));
    prepare(&mut e);
}

/// Relative pose: rows over both blocks with `+J_a`, `−J_b`; `J_A a_A + J_B a_B − r` (zero gains) is the
/// second derivative of the position error along both trajectories.
#[test]
fn relative_pose_couples_both_blocks() {
    let mut a = entity(7, 9, RootJoint::FreeFlyer);
    let mut b = entity(8, 11, RootJoint::FreeFlyer);
    let l = layout_of(&[&a, &b]);
    prepare(&mut a);
    prepare(&mut b);
    let fa = a.model.frames.last().unwrap().name.clone();
    let fb = b.model.frames.last().unwrap().name.clone();
    let zero = Gains::new(0.0, 0.0).unwrap();
    let mut t = RelativePoseTask::new(&l, (0, &a.model, &fa), (1, &b.model, &fb), zero, 1.0).unwrap();
    let target = Se3::new(exp3(Vec3::new(0.3, 0.1, -0.2)), Vec3::new(0.1, -0.2, 0.05));
    t.set_target(target).unwrap();
    t.update(&a.model, &a.data, &b.model, &b.data).unwrap();
    let blocks: Vec<_> = t.rows().jacobian.blocks().iter().map(|p| p.block).collect();
    assert_eq!(
        blocks,
        vec![VariableBlock::Acceleration(0), VariableBlock::Acceleration(1)]
    );
    // Signs: the A piece is +J_a (LWA), the angular B piece is −J_b,ang.
    let mut sa = FrameState::new(&a.model, &fa).unwrap();
    sa.update(&a.model, &a.data).unwrap();
    let mut sb = FrameState::new(&b.model, &fb).unwrap();
    sb.update(&b.model, &b.data).unwrap();
    let pa = t.rows().jacobian.piece(0);
    let pb = t.rows().jacobian.piece(1);
    for c in 0..a.model.nv {
        for r in 0..6 {
            assert_eq!(pa[(r, c)], sa.jacobian[(r, c)]);
        }
    }
    for c in 0..b.model.nv {
        for r in 3..6 {
            assert_eq!(pb[(r, c)], -sb.jacobian[(r, c)]);
        }
    }
    let ja = j_times(
        t.rows(),
        &l,
        &[
            (VariableBlock::Acceleration(0), &a.a),
            (VariableBlock::Acceleration(1), &b.a),
        ],
    );
    let (ffa, ffb) = (a.model.frame_id(&fa).unwrap(), b.model.frame_id(&fb).unwrap());
    let (mut da, mut db) = (Data::new(&a.model), Data::new(&b.model));
    let mut ep = |s: f64| {
        let xa = frame_pos(&a.model, &mut da, &q_at(&a.model, &a.q, &a.v, &a.a, s), ffa);
        let xb = frame_pos(&b.model, &mut db, &q_at(&b.model, &b.q, &b.v, &b.a, s), ffb);
        xa.translation - xb.translation - xb.rotation * target.translation
    };
    let h = 1e-3;
    let dde = (ep(h) - ep(0.0) * 2.0 + ep(-h)) * (1.0 / (h * h));
    for i in 0..3 {
        let acc = ja[i] - t.rows().rhs[i];
        assert!(
            (acc - dde[i]).abs() < 1e-5 * (1.0 + dde[i].abs()),
            "{i}: {acc} {}",
            dde[i]
        );
    }
    // Cost zero at the least-squares solution with gains, over both blocks at once.
    t.set_gains(Gains::critically_damped(16.0).unwrap()).unwrap();
    t.update(&a.model, &a.data, &b.model, &b.data).unwrap();
    let x = min_norm(&t.rows().jacobian.to_dense(), &t.rows().rhs);
    assert!(t.rows().cost(&x).unwrap() < 1e-18);
    // Same entity: a single block holding J_a − J_b.
    let fa2 = a.model.frames[a.model.frames.len() - 2].name.clone();
    let mut same = RelativePoseTask::new(&l, (0, &a.model, &fa), (0, &a.model, &fa2), zero, 1.0).unwrap();
    same.update(&a.model, &a.data, &a.model, &a.data).unwrap();
    assert_eq!(same.rows().jacobian.blocks().len(), 1);
}

#[test]
fn mirrored_quaternion_is_the_sagittal_mirror_with_a_half_turn() {
    // Hand-computed: the identity {1,0,0,0} maps to {0,0,0,1}: a half turn about z.
    let m = mirror_quaternion(Quat::IDENTITY);
    assert_eq!((m.w, m.x, m.y, m.z), (0.0, 0.0, 0.0, 1.0));
    let r = m.to_rotation();
    let rz = Mat3::rot_z(std::f64::consts::PI);
    assert!((r - rz).max_abs() < 1e-15);
    // A rotation by θ about y (in the mirror plane's normal direction) is kept by the mirror S R S:
    // q = {c, 0, s, 0} → {0, s, 0, c}; as a matrix R_y(θ) R_z(π).
    let th: f64 = 0.7;
    let q = Quat::from_axis_angle(Vec3::Y, th);
    let m = mirror_quaternion(q);
    assert!((m.x - (th / 2.0).sin()).abs() < 1e-15 && (m.z - (th / 2.0).cos()).abs() < 1e-15);
    assert!((m.to_rotation() - Mat3::rot_y(th) * rz).max_abs() < 1e-14);
    // A rotation about x is reversed: S R_x(θ) S = R_x(−θ).
    let m = mirror_quaternion(Quat::from_axis_angle(Vec3::X, th));
    assert!((m.to_rotation() - Mat3::rot_x(-th) * rz).max_abs() < 1e-14);
    // In general: a unit quaternion, a proper rotation, equal to S R S R_z(π).
    let mut rng = mrqp_test_support::SplitMix64::new(3);
    for _ in 0..50 {
        let r = exp3(rng.vec3(3.0));
        let m = mirror_quaternion(Quat::from_rotation(&r));
        assert!((m.norm() - 1.0).abs() < 1e-14);
        let rm = m.to_rotation();
        assert!((rm.determinant() - 1.0).abs() < 1e-12);
        assert!((rm - mirror_rotation(&r)).max_abs() < 1e-12);
    }
}

#[test]
fn mirrored_hand_target_follows_eqs_9_to_12() {
    let mut mirror = HandMirror::new();
    let hand = Se3::new(Mat3::IDENTITY, Vec3::new(0.3, -0.2, 1.0));
    let t = mirror.mirror(&hand).unwrap();
    assert_eq!(t.translation, Vec3::new(0.3, -0.2, 1.0));
    // Contact at y0_R = 0.25, y0_H = -0.2; the human moves to y = -0.1 (0.1 to its left): the robot moves
    // 0.1 to its right, y = 0.15.
    mirror.begin_contact(0.25, -0.2).unwrap();
    let moved = Se3::new(Mat3::IDENTITY, Vec3::new(0.35, -0.1, 0.9));
    let t = mirror.mirror(&moved).unwrap();
    assert!((t.translation - Vec3::new(0.35, 0.15, 0.9)).norm() < 1e-15);
    mirror.end_contact();
    assert!(!mirror.in_contact());
    assert!(mirror.begin_contact(f64::NAN, 0.0).is_err());
    // Eq. 12 through the task: world_from_rref · Mirror(href_from_hhand).
    let mut e = entity(9, 8, RootJoint::FreeFlyer);
    let l = layout_of(&[&e]);
    prepare(&mut e);
    let fname = e.model.frames.last().unwrap().name.clone();
    let mut task = MirroredHandTask::new(
        &l,
        0,
        &e.model,
        &fname,
        Gains::critically_damped(10.0).unwrap(),
        1.0,
    )
    .unwrap();
    let rref = Se3::new(Mat3::rot_z(std::f64::consts::PI), Vec3::new(1.5, 0.0, 0.0));
    task.set_inputs(rref, hand).unwrap();
    let want = rref * HandMirror::new().mirror(&hand).unwrap();
    assert!(task.desired().unwrap().max_abs_diff(&want) < 1e-15);
    // World position by hand: (1.5, 0, 0) + R_z(π) (0.3, −0.2, 1.0) = (1.2, 0.2, 1.0).
    assert!((task.desired().unwrap().translation - Vec3::new(1.2, 0.2, 1.0)).norm() < 1e-14);
    task.update(&e.model, &e.data).unwrap();
    assert_eq!(task.rows().nrows(), 6);
    task.begin_contact().unwrap();
    assert!(task.mirror().in_contact());
}

#[test]
fn force_regularisation_rows() {
    let l = VariableLayout::builder()
        .entity("r", &[true; 2])
        .contact("a", 3)
        .contact("b", 2)
        .build()
        .unwrap();
    let t = ForceRegularisationTask::new(&l, &[0, 1], 0.5).unwrap();
    let x = [0.0, 0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
    assert!((t.rows().cost(&x).unwrap() - 0.5 * 55.0).abs() < 1e-14);
    let g = Mat::from_fn(2, 3, |i, j| (i + 2 * j) as f64);
    let mut t = ForceRegularisationTask::with_mapping(&l, 0, g.as_ref(), 1.0).unwrap();
    t.set_target(&[1.0, 1.0]).unwrap();
    // G λ = [0·1 + 2·2 + 4·3, 1 + 3·2 + 5·3] = [16, 22].
    assert!((t.rows().cost(&x).unwrap() - (15.0f64.powi(2) + 21.0f64.powi(2))).abs() < 1e-12);
    assert!(t.set_target(&[1.0]).is_err());
    assert!(t.set_target(&[1.0, f64::NAN]).is_err());
}

#[test]
fn invalid_inputs_are_typed_errors() {
    let mut e = entity(10, 6, RootJoint::FreeFlyer);
    let l = layout_of(&[&e]);
    let g = Gains::critically_damped(1.0).unwrap();
    assert!(matches!(
        FramePoseTask::new(&l, 0, &e.model, "no such frame", g, 1.0),
        Err(TaskError::UnknownName { what: "frame", .. })
    ));
    assert!(matches!(
        ComTask::new(&l, 3, &e.model, Vec3::ZERO, g, 1.0),
        Err(TaskError::UnknownBlock(_))
    ));
    let other = entity(11, 3, RootJoint::Fixed);
    assert!(matches!(
        ComTask::new(&l, 0, &other.model, Vec3::ZERO, g, 1.0),
        Err(TaskError::WrongSize { .. })
    ));
    assert!(FramePoseTask::new(&l, 0, &e.model, &e.model.frames[1].name.clone(), g, -1.0).is_err());
    let mut t = FramePoseTask::new(&l, 0, &e.model, &e.model.frames[1].name.clone(), g, 1.0).unwrap();
    assert!(t.set_dim_weights(&[1.0; 5]).is_err());
    let bad = Se3::new(Mat3::IDENTITY, Vec3::new(f64::NAN, 0.0, 0.0));
    assert!(matches!(
        t.set_target(FrameTarget::fixed(bad)),
        Err(TaskError::NonFinite { .. })
    ));
    assert!(t.update(&other.model, &other.data).is_err());
    let mut p = PostureTask::new(&l, 0, &e.model, &e.q, true, g, 1.0).unwrap();
    assert!(p.update(&e.model, &e.q, &[0.0; 2]).is_err());
    let mut qbad = e.q.clone();
    qbad[3] = 2.0;
    assert!(matches!(
        p.update(&e.model, &qbad, &e.v),
        Err(TaskError::Dynamics(_))
    ));
    let mut vnan = e.v.clone();
    vnan[0] = f64::NAN;
    assert!(p.update(&e.model, &e.q, &vnan).is_err());
    assert!(p.set_target(&e.model, &e.q[1..]).is_err());
    let s = EntityScratch::new(&e.model);
    assert!(prepare_entity(&e.model, &mut e.data, &s, &qbad, &e.v, false).is_err());
    let mut rt = RelativePoseTask::new(
        &l,
        (0, &e.model, &e.model.frames[1].name.clone()),
        (0, &e.model, &e.model.frames[2].name.clone()),
        g,
        1.0,
    )
    .unwrap();
    assert!(rt.set_target(bad).is_err());
    let mut m = HandMirror::new();
    assert!(m.mirror(&bad).is_err());
    m.end_contact();
}
