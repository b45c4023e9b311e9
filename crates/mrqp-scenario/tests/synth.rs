#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The synthetic motions: the committed fixtures are what the generator writes, they retarget back to the
//! IK trajectory, and the motions do what the experiments need (soles still, palms on the pole, the lateral
//! travel, the CoM beyond the heels, smooth hands).

use std::sync::OnceLock;

use mrqp_contact::{ContactSurface, SupportPolygon};
use mrqp_dynamics::spatial::{Se3, Vec3, log3};
use mrqp_dynamics::{Data, Model, difference, forward_kinematics, frame_placement};
use mrqp_human::HumanModel;
use mrqp_mocap::mvnx::read_clip;
use mrqp_mocap::retarget::{OutputRate, RetargetOptions, Retargeter};
use mrqp_scenario::synth::{
    FRAME_RATE, Hand, MotionKind, SynthError, SynthLayout, SynthMotion, WholeBodyIk, default_human, generate,
    grip_posture, mvnx_bytes,
};
use mrqp_test_support::workspace_root;

struct Generated {
    human: HumanModel,
    model: Model,
    motions: Vec<SynthMotion>,
}

/// Both motions, generated once per test binary.
fn generated() -> &'static Generated {
    static G: OnceLock<Generated> = OnceLock::new();
    G.get_or_init(|| {
        let human = default_human().unwrap();
        let layout = SynthLayout::default();
        let motions = MotionKind::ALL
            .iter()
            .map(|&k| generate(k, &human, &layout).unwrap())
            .collect();
        let model = Model::compile(&human.spec).unwrap();
        Generated {
            human,
            model,
            motions,
        }
    })
}

fn motion(kind: MotionKind) -> &'static SynthMotion {
    generated().motions.iter().find(|m| m.kind == kind).unwrap()
}

fn fixture(kind: MotionKind) -> std::path::PathBuf {
    workspace_root()
        .join("fixtures")
        .join("mocap")
        .join(format!("{}.mvnx", kind.name()))
}

/// World placements of a frame of the human model along a motion's configurations.
fn placements(name: &str, m: &SynthMotion) -> Vec<Se3> {
    let g = generated();
    let mut data = Data::new(&g.model);
    let f = g.model.frame_id(name).unwrap();
    m.q.iter()
        .map(|q| {
            forward_kinematics(&g.model, &mut data, q).unwrap();
            frame_placement(&g.model, &data, f).unwrap()
        })
        .collect()
}

fn rotation_angle(a: &Se3, b: &Se3) -> f64 {
    log3(&a.rotation.transpose_mul(&b.rotation)).norm()
}

#[test]
fn committed_fixtures_are_what_the_generator_writes() {
    for m in &generated().motions {
        let path = fixture(m.kind);
        let committed = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let fresh = mvnx_bytes(m).unwrap();
        assert!(
            fresh == committed,
            "{} differs from what the generator writes today ({} vs {} bytes); regenerate with \
             `cargo xtask mocap synth {}`",
            path.display(),
            fresh.len(),
            committed.len(),
            m.kind.name()
        );
        assert!(
            committed.len() < 1_500_000,
            "{}: {} bytes",
            path.display(),
            committed.len()
        );
    }
}

#[test]
fn retargeting_the_fixtures_recovers_the_ik_trajectory() {
    let g = generated();
    for m in &g.motions {
        let clip = read_clip(fixture(m.kind)).unwrap();
        assert_eq!(clip.frame_rate(), FRAME_RATE);
        assert_eq!(clip.frames.len(), m.q.len());
        let rt = Retargeter::new(&g.human, clip.subject(), RetargetOptions::default()).unwrap();
        let traj = rt
            .trajectory(clip.frames.iter().map(Ok), OutputRate::Native)
            .unwrap();
        assert_eq!(traj.len(), m.q.len());
        // The subject has the model's geometry: segment origins are reproduced to the file's rounding.
        assert!(
            traj.stats.max_segment_residual_m < 1e-6,
            "{}: segment residual {:e} m",
            m.kind.name(),
            traj.stats.max_segment_residual_m
        );
        let mut dv = vec![0.0; g.model.nv];
        let mut worst = 0.0f64;
        for (i, q) in m.q.iter().enumerate() {
            assert!((traj.times[i] - m.times[i]).abs() < 1e-12);
            // q_rt ⊖ q_ik: sign-free for the pelvis quaternion, radians for the joints.
            difference(&g.model, q, traj.q_at(i), &mut dv).unwrap();
            worst = worst.max(dv.iter().fold(0.0f64, |a, x| a.max(x.abs())));
        }
        println!(
            "{}: retargeted q within {worst:.2e} of the IK's, segment residual {:.2e} m",
            m.kind.name(),
            traj.stats.max_segment_residual_m
        );
        assert!(
            worst < 1e-6,
            "{}: retargeted q differs by {worst:e}",
            m.kind.name()
        );
    }
}

#[test]
fn soles_stay_put_and_palms_hold_the_pole() {
    for m in &generated().motions {
        for sole in ["RightSole", "LeftSole"] {
            let p = placements(sole, m);
            let (mut dp, mut dr) = (0.0f64, 0.0f64);
            for x in &p {
                dp = dp.max((x.translation - p[0].translation).norm());
                dr = dr.max(rotation_angle(x, &p[0]));
            }
            println!("{} {sole}: slides {dp:.2e} m, turns {dr:.2e} rad", m.kind.name());
            assert!(
                dp < 1e-3 && dr < 1e-2,
                "{} {sole}: slides {dp:e} m, turns {dr:e} rad",
                m.kind.name()
            );
            assert!(p[0].translation.z.abs() < 1e-4, "{sole} is not on the ground");
        }
        for hand in Hand::BOTH {
            let p = placements(hand.palm_frame(), m);
            let expected = m.layout.pole_from_palm(hand);
            let (mut dp, mut dr) = (0.0f64, 0.0f64);
            for (x, pole) in p.iter().zip(&m.pole) {
                let pole_from_palm = pole.inv_mul(x);
                dp = dp.max((pole_from_palm.translation - expected.translation).norm());
                dr = dr.max(rotation_angle(&pole_from_palm, &expected));
            }
            println!(
                "{} {hand:?}: off the grip by {dp:.2e} m, {dr:.2e} rad",
                m.kind.name()
            );
            assert!(
                dp < 1e-3 && dr < 1e-2,
                "{} {hand:?}: off the grip by {dp:e} m, {dr:e} rad",
                m.kind.name()
            );
        }
        // The pole stays horizontal (pure translations) and its height within a few cm.
        let z0 = m.pole[0].translation.z;
        for pole in &m.pole {
            assert!(rotation_angle(pole, &m.pole[0]) < 1e-12);
            assert!((pole.translation.z - z0).abs() < 0.03);
        }
    }
}

#[test]
fn pole_placement_moves_the_hands_side_to_side() {
    let m = motion(MotionKind::PolePlacement);
    for hand in Hand::BOTH {
        let y: Vec<f64> = placements(hand.palm_frame(), m)
            .iter()
            .map(|x| x.translation.y)
            .collect();
        let lo = y.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = y.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        println!("pole-placement {hand:?}: lateral travel {:.4} m", hi - lo);
        assert!(hi - lo > 0.3, "{hand:?}: lateral travel {} m", hi - lo);
        assert!(
            (y[0] - y[y.len() - 1]).abs() < 1e-6,
            "{hand:?} does not come back"
        );
    }
    // The pole's centre: x fixed, y through ±0.28 m.
    let x0 = m.pole[0].translation.x;
    assert!(m.pole.iter().all(|p| (p.translation.x - x0).abs() < 1e-12));
    let ys: Vec<f64> = m.pole.iter().map(|p| p.translation.y).collect();
    assert!(ys.iter().any(|&y| y > 0.27) && ys.iter().any(|&y| y < -0.27));
}

/// Signed distances (m, positive inside) of the CoM's ground projection to the soles' support polygon.
fn com_margins(m: &SynthMotion) -> Vec<f64> {
    let g = generated();
    let surfaces: Vec<(ContactSurface, &str)> = ["RightSole", "LeftSole"]
        .iter()
        .map(|name| {
            let c = g.human.contact(name).unwrap();
            let s = ContactSurface::rectangle(c.half_extent_x, c.half_extent_y, c.link_from_surface).unwrap();
            (s, c.link())
        })
        .collect();
    let feet: Vec<Vec<Se3>> = surfaces.iter().map(|(_, link)| placements(link, m)).collect();
    let mut data = Data::new(&g.model);
    (0..m.q.len())
        .map(|i| {
            // The corners snapped to a nanometre grid: the two soles' heel (and toe) edges are collinear, and
            // `SupportPolygon`'s monotone chain returns a non-convex hull when such points differ in their last
            // bits (the x of the four heel corners differs by ~1e-16 m here); see the report of this change.
            let corners: Vec<[f64; 2]> = surfaces
                .iter()
                .zip(&feet)
                .flat_map(|((s, _), f)| s.points().iter().map(move |p| f[i].act_point(*p)))
                .map(|w| [(w.x * 1e9).round() * 1e-9, (w.y * 1e9).round() * 1e-9])
                .collect();
            let polygon = SupportPolygon::from_points(&corners).unwrap();
            // Both soles side by side: a 0.186 m × 0.28 m rectangle.
            assert!(
                (polygon.area() - 0.18625 * 0.28).abs() < 1e-4,
                "frame {i}: hull {:?}, area {}",
                polygon.vertices(),
                polygon.area()
            );
            let c = mrqp_dynamics::center_of_mass(&g.model, &mut data, &m.q[i], None, None).unwrap();
            assert!((c - m.com[i]).norm() < 1e-12);
            polygon.signed_distance([c.x, c.y])
        })
        .collect()
}

#[test]
fn balance_assist_takes_the_com_beyond_the_heels() {
    let m = motion(MotionKind::BalanceAssist);
    let d = com_margins(m);
    let outside = d.iter().filter(|&&x| x < -0.03).count() as f64 / FRAME_RATE;
    let lowest = d.iter().cloned().fold(f64::INFINITY, f64::min);
    println!(
        "balance-assist: CoM margin {:.4} m at start, {:.4} m at the end, lowest {lowest:.4} m, {outside:.2} s below -3 cm",
        d[0],
        d[d.len() - 1]
    );
    assert!(
        outside >= 1.0,
        "only {outside} s with the CoM 3 cm beyond the support polygon"
    );
    assert!((-0.06..=-0.03).contains(&lowest), "lowest margin {lowest}");
    assert!(
        d[0] > 0.02 && d[d.len() - 1] > 0.02,
        "start {}, end {}",
        d[0],
        d[d.len() - 1]
    );
    // Backwards (world +x, away from the robot), and the pole follows only a few cm.
    let c0 = m.com[0];
    let deepest = d
        .iter()
        .enumerate()
        .fold((0, f64::INFINITY), |a, (i, &x)| if x < a.1 { (i, x) } else { a });
    assert!(m.com[deepest.0].x - c0.x > 0.1);
    let shift = m
        .pole
        .iter()
        .map(|p| p.translation.x - m.pole[0].translation.x)
        .fold(0.0f64, f64::max);
    assert!((0.01..=0.06).contains(&shift), "pole shift {shift}");
}

#[test]
fn pole_placement_keeps_the_com_inside() {
    let d = com_margins(motion(MotionKind::PolePlacement));
    let lowest = d.iter().cloned().fold(f64::INFINITY, f64::min);
    println!("pole-placement: lowest CoM margin {lowest:.4} m");
    assert!(lowest > 0.02, "lowest CoM margin {lowest}");
}

#[test]
fn hands_and_joints_move_smoothly() {
    let g = generated();
    for m in &g.motions {
        let h = 1.0 / FRAME_RATE;
        for hand in Hand::BOTH {
            let p: Vec<Vec3> = placements(hand.palm_frame(), m)
                .iter()
                .map(|x| x.translation)
                .collect();
            let a = p
                .windows(3)
                .map(|w| ((w[2] - w[1] * 2.0 + w[0]) * (1.0 / (h * h))).norm())
                .fold(0.0f64, f64::max);
            println!("{} {hand:?}: peak hand acceleration {a:.3} m/s²", m.kind.name());
            assert!(a < 3.0, "{} {hand:?}: hand acceleration {a} m/s²", m.kind.name());
        }
        // Joint speeds of a calm motion (finite differences, rad/s).
        let mut dv = vec![0.0; g.model.nv];
        let mut speed = 0.0f64;
        for w in m.q.windows(2) {
            difference(&g.model, &w[0], &w[1], &mut dv).unwrap();
            speed = speed.max(dv[6..].iter().fold(0.0f64, |a, x| a.max(x.abs())) / h);
        }
        println!("{}: peak joint speed {speed:.3} rad/s", m.kind.name());
        assert!(speed < 2.0, "{}: joint speed {speed} rad/s", m.kind.name());
    }
}

#[test]
fn bad_inputs_are_errors() {
    let human = default_human().unwrap();
    let bad = SynthLayout {
        grip_half_width: 0.6,
        ..SynthLayout::default()
    };
    assert!(matches!(bad.validate(), Err(SynthError::InvalidLayout { .. })));
    let nan = SynthLayout {
        pole_height: f64::NAN,
        ..SynthLayout::default()
    };
    assert!(generate(MotionKind::PolePlacement, &human, &nan).is_err());
    let (q, mut ik, targets) = grip_posture(&human, &SynthLayout::default()).unwrap();
    let mut short = q[..10].to_vec();
    assert!(matches!(
        ik.solve(&mut short, &targets),
        Err(SynthError::InvalidSetting { .. })
    ));
    let mut far = targets.clone();
    far.contacts[2].translation = Vec3::new(f64::INFINITY, 0.0, 0.0);
    let mut q1 = q.clone();
    assert!(ik.solve(&mut q1, &far).is_err());
    assert!(WholeBodyIk::new(&human, &q[..5], Default::default()).is_err());
    assert!(MotionKind::parse("walk").is_none());
    assert_eq!(
        MotionKind::parse("balance-assist"),
        Some(MotionKind::BalanceAssist)
    );
}
