//! Structure, mass, proportions, kinematics and dynamics of the generated human.

use mrqp_dynamics::sample::MVN_TREE;
use mrqp_dynamics::{
    Data, FrameKind, JointType, Model, aba, center_of_mass, forward_kinematics, random_configuration,
    update_frame_placements,
};
use mrqp_human::table::{self, DeLevaRow};
use mrqp_human::{
    HumanModel, HumanParams, MvnJoint, Segment, Sex, build_human, dummy_link_name, standing_configuration,
};
use mrqp_spatial::{Mat3, Vec3};
use mrqp_test_support::SplitMix64;

fn human(h: f64, m: f64, sex: Sex) -> HumanModel {
    build_human(&HumanParams::new(h, m, sex)).unwrap_or_else(|e| panic!("{h} m, {m} kg, {sex:?}: {e}"))
}

fn compile(h: &HumanModel) -> Model {
    Model::compile(&h.spec).unwrap_or_else(|e| panic!("{e}"))
}

const CASES: [(f64, f64, Sex); 5] = [
    (1.75, 72.0, Sex::Male),
    (1.62, 58.3, Sex::Female),
    (1.0, 20.0, Sex::Female),
    (2.3, 250.0, Sex::Male),
    (1.8137, 93.71, Sex::Female),
];

#[test]
fn the_23_segments_are_links_named_as_mvn_labels_them() {
    let hm = human(1.75, 72.0, Sex::Male);
    let mut expected: Vec<&str> = vec!["Pelvis"];
    expected.extend(MVN_TREE.iter().map(|(_, _, child)| *child));
    assert_eq!(expected.len(), 23);
    let labels: Vec<&str> = Segment::ALL.iter().map(|s| s.label()).collect();
    assert_eq!(labels, expected);
    for name in &expected {
        let link = hm.spec.link(name).unwrap_or_else(|| panic!("no link {name}"));
        assert!(link.inertial.unwrap().mass > 0.0, "{name} has no mass");
    }
    // 23 segments + 2 massless dummies per joint, nothing else.
    assert_eq!(hm.spec.links.len(), 23 + 44);
    let dummies = hm.spec.links.iter().filter(|l| l.inertial.is_none()).count();
    assert_eq!(dummies, 44);
    for s in &Segment::ALL[1..] {
        for k in [1, 2] {
            assert!(hm.spec.link(&dummy_link_name(*s, k)).unwrap().inertial.is_none());
        }
    }
}

#[test]
fn joints_follow_the_mvn_tree_with_three_revolutes_each() {
    let hm = human(1.75, 72.0, Sex::Male);
    assert_eq!(hm.spec.joints.len(), 66);
    for (label, parent, child) in MVN_TREE {
        let j = MvnJoint::from_label(label).unwrap();
        assert_eq!((j.parent().label(), j.child().label()), (parent, child));
        let names = j.dof_names();
        let chain = [
            parent.to_string(),
            dummy_link_name(j.child(), 1),
            dummy_link_name(j.child(), 2),
            child.to_string(),
        ];
        for k in 0..3 {
            let js = hm.spec.joint(&names[k]).unwrap();
            assert_eq!(
                (js.parent.as_str(), js.child.as_str()),
                (chain[k].as_str(), chain[k + 1].as_str())
            );
            assert!(names[k].starts_with(&format!("{label}_rot")));
            // Only the first revolute of a joint carries the offset; all rest orientations are identity.
            assert_eq!(js.parent_from_joint.rotation, Mat3::IDENTITY);
            if k > 0 {
                assert_eq!(js.parent_from_joint.translation, Vec3::ZERO);
            }
        }
    }
    assert_eq!(
        MvnJoint::RightHip.dof_names(),
        ["jRightHip_roty", "jRightHip_rotx", "jRightHip_rotz"]
    );
}

#[test]
fn compiled_model_has_66_dof_plus_free_flyer() {
    for (h, m, sex) in CASES {
        let model = compile(&human(h, m, sex));
        assert_eq!(model.nq, 7 + 66);
        assert_eq!(model.nv, 6 + 66);
        assert!(model.has_free_flyer());
        let revolute = model
            .joints
            .iter()
            .filter(|j| matches!(j, JointType::Revolute(_)))
            .count();
        assert_eq!(revolute, 66);
        for name in ["RightSole", "LeftSole", "RightPalm", "LeftPalm"] {
            let f = model.frame_id(name).unwrap();
            assert_eq!(model.frames[f].kind, FrameKind::Operational);
        }
    }
}

#[test]
fn total_mass_is_exactly_the_subjects_mass() {
    for (h, m, sex) in CASES {
        let hm = human(h, m, sex);
        let model = compile(&hm);
        assert!(
            (model.total_mass() - m).abs() < 1e-9,
            "{h} {m} {sex:?}: {}",
            model.total_mass()
        );
        assert!((hm.spec.total_mass() - m).abs() < 1e-9);
        assert!((hm.total_mass() - m).abs() < 1e-9);
    }
}

/// Sum of the vertical chain of the table (mm), the length normaliser.
fn chain_mm(sex: Sex) -> f64 {
    table::ANKLE_HEIGHT_PER_STATURE * table::MEAN_STATURE_MM.get(sex)
        + [
            table::SHANK,
            table::THIGH,
            table::LOWER_TRUNK,
            table::MID_TRUNK,
            table::UPPER_TRUNK,
            table::HEAD_NECK,
        ]
        .iter()
        .map(|r| r.length_mm.get(sex))
        .sum::<f64>()
}

#[test]
fn lengths_scale_linearly_with_height() {
    for sex in [Sex::Male, Sex::Female] {
        let (a, b) = (human(1.5, 60.0, sex), human(1.95, 60.0, sex));
        let ratio = 1.95 / 1.5;
        for s in Segment::ALL {
            let (la, lb) = (a.segment(s).length, b.segment(s).length);
            assert!(la > 0.0);
            assert!((lb / la - ratio).abs() < 1e-12, "{s:?}: {la} {lb}");
            let (oa, ob) = (a.segment(s).standing_origin, b.segment(s).standing_origin);
            assert!((oa * ratio - ob).norm() < 1e-12, "{s:?}");
            let (ca, cb) = (a.segment(s).com, b.segment(s).com);
            assert!((ca * ratio - cb).norm() < 1e-12, "{s:?}");
        }
        for j in &a.spec.joints {
            let k = b.spec.joint(&j.name).unwrap();
            assert!(
                (j.parent_from_joint.translation * ratio - k.parent_from_joint.translation).norm() < 1e-12
            );
        }
        // The model stands exactly H tall.
        let top = b.segment(Segment::Head).standing_origin.z + b.segment(Segment::Head).length;
        assert!((top - 1.95).abs() < 1e-12);
    }
}

#[test]
fn male_and_female_proportions_differ_as_the_table_says() {
    let h = 1.70;
    let (male, female) = (human(h, 65.0, Sex::Male), human(h, 65.0, Sex::Female));
    let rows: [(Segment, DeLevaRow); 5] = [
        (Segment::RightUpperLeg, table::THIGH),
        (Segment::RightLowerLeg, table::SHANK),
        (Segment::RightUpperArm, table::UPPER_ARM),
        (Segment::RightForeArm, table::FOREARM),
        (Segment::T8, table::UPPER_TRUNK),
    ];
    for (s, row) in rows {
        for (hm, sex) in [(&male, Sex::Male), (&female, Sex::Female)] {
            let expected = row.length_mm.get(sex) / chain_mm(sex) * h;
            assert!((hm.segment(s).length - expected).abs() < 1e-12, "{s:?} {sex:?}");
            let mass = 65.0 * row.mass_pct.get(sex) / table::mass_pct_total(sex);
            if s != Segment::T8 {
                assert!((hm.segment(s).mass - mass).abs() < 1e-12, "{s:?} {sex:?}");
            }
        }
    }
    // Where the table differs by more than 5 %, the models do too: the male thigh is longer, the female
    // lower trunk longer and heavier.
    let rel = |a: f64, b: f64| (a - b).abs() / a.max(b);
    let thigh = |hm: &HumanModel| hm.segment(Segment::RightUpperLeg).length;
    assert!(thigh(&male) > thigh(&female) && rel(thigh(&male), thigh(&female)) > 0.05);
    let lower_trunk = |hm: &HumanModel| hm.segment(Segment::Pelvis).length + hm.segment(Segment::L5).length;
    assert!(lower_trunk(&female) > lower_trunk(&male) * 1.2);
    let lt_mass = |hm: &HumanModel| hm.segment(Segment::Pelvis).mass + hm.segment(Segment::L5).mass;
    assert!(lt_mass(&female) > lt_mass(&male) * 1.05);
}

fn standing_data(hm: &HumanModel) -> (Model, Data, Vec<f64>) {
    let model = compile(hm);
    let mut data = Data::new(&model);
    let q = standing_configuration(hm);
    assert_eq!(q.len(), model.nq);
    forward_kinematics(&model, &mut data, &q).unwrap_or_else(|e| panic!("{e}"));
    update_frame_placements(&model, &mut data);
    (model, data, q)
}

#[test]
fn soles_are_flat_on_the_floor_when_standing() {
    for (h, m, sex) in CASES {
        let hm = human(h, m, sex);
        let (model, data, _) = standing_data(&hm);
        for name in ["RightSole", "LeftSole"] {
            let x = data.world_from_frame[model.frame_id(name).unwrap()];
            assert!(x.translation.z.abs() < 1e-12, "{name}: {:?}", x.translation);
            assert!((x.rotation - Mat3::IDENTITY).max_abs() < 1e-15);
            let c = hm.contact(name).unwrap();
            assert_eq!(c.normal, Vec3::Z);
            let foot = data.world_from_frame[model.frame_id(c.link()).unwrap()];
            for p in c.corners_in_link() {
                assert!(foot.act_point(p).z.abs() < 1e-12);
            }
            // A plausible sole: heel to ball of the foot, 0.73 of the foot length (0.13-0.15 H), 0.055 H wide.
            let foot = table::FOOT.length_mm.get(sex) / chain_mm(sex) * h;
            assert!((2.0 * c.half_extent_x - table::BALL_FROM_HEEL_PER_FOOT * foot).abs() < 1e-12);
            assert!(
                (0.09..0.12).contains(&(2.0 * c.half_extent_x / h)),
                "{}",
                c.half_extent_x
            );
            assert!((2.0 * c.half_extent_y / h - 0.055).abs() < 1e-12);
        }
        let pelvis = data.world_from_frame[model.frame_id("Pelvis").unwrap()];
        assert!((pelvis.translation.z - hm.standing_pelvis_height).abs() < 1e-12);
        assert!(
            (hm.standing_pelvis_height / h - 0.52).abs() < 0.03,
            "{}",
            hm.standing_pelvis_height / h
        );
    }
}

#[test]
fn standing_centre_of_mass_is_at_a_plausible_height() {
    for (h, m, sex) in CASES {
        let hm = human(h, m, sex);
        let (model, mut data, q) = standing_data(&hm);
        let com = center_of_mass(&model, &mut data, &q, None, None).unwrap();
        // Adults stand with their CoM at 0.55-0.57 of their stature (arms raised to the T-pose lift it a little).
        let f = com.z / h;
        assert!((0.54..0.60).contains(&f), "{sex:?}: CoM at {f} H");
        assert!(com.y.abs() < 1e-12, "left-right symmetry: {}", com.y);
        // Above the support polygon: between heels and balls of the feet.
        let sole = hm.contact("RightSole").unwrap();
        let sole_x = hm.segment(Segment::RightFoot).standing_origin.x + sole.link_from_surface.translation.x;
        assert!(
            (com.x - sole_x).abs() < sole.half_extent_x,
            "{} vs {sole_x}",
            com.x
        );
    }
}

#[test]
fn palms_face_down_in_the_t_pose_at_the_hands() {
    let hm = human(1.75, 72.0, Sex::Male);
    let (model, data, _) = standing_data(&hm);
    for (name, hand, side) in [("RightPalm", "RightHand", -1.0), ("LeftPalm", "LeftHand", 1.0)] {
        let x = data.world_from_frame[model.frame_id(name).unwrap()];
        let hand_x = data.world_from_frame[model.frame_id(hand).unwrap()];
        // Normal into the hand (up), x along the fingers (outwards), centre below the hand axis.
        assert!((x.rotation.col(2) - Vec3::Z).norm() < 1e-15);
        assert!((x.rotation.col(0) - Vec3::new(0.0, side, 0.0)).norm() < 1e-15);
        let d = x.translation - hand_x.translation;
        assert!(d.z < 0.0 && d.y * side > 0.0, "{d:?}");
        let c = hm.contact(name).unwrap();
        assert!(c.half_extent_x > 0.02 && c.half_extent_y > 0.02);
    }
}

#[test]
fn aba_runs_on_random_configurations() {
    for (h, m, sex) in CASES {
        let model = compile(&human(h, m, sex));
        let mut data = Data::new(&model);
        let mut rng = SplitMix64::new(17);
        let mut q = vec![0.0; model.nq];
        let mut v = vec![0.0; model.nv];
        let mut tau = vec![0.0; model.nv];
        for _ in 0..50 {
            random_configuration(&model, &mut || rng.uniform(), &mut q).unwrap();
            rng.fill(&mut v, 2.0);
            rng.fill(&mut tau, 20.0);
            aba(&model, &mut data, &q, &v, &tau).unwrap();
            assert!(data.ddq.iter().all(|x| x.is_finite()));
        }
    }
}

fn is_physical(i: &Mat3) -> bool {
    let ev = i.symmetric_eigenvalues();
    let tol = 1e-12 * i.max_abs();
    (i.transpose() - *i).max_abs() == 0.0
        && ev.iter().all(|&e| e > 0.0)
        && ev[0] + ev[1] >= ev[2] - tol
        && ev[0] + ev[2] >= ev[1] - tol
        && ev[1] + ev[2] >= ev[0] - tol
}

#[test]
fn every_inertia_is_positive_and_satisfies_the_triangle_inequality() {
    for (h, m, sex) in CASES {
        let hm = human(h, m, sex);
        for s in &hm.segments {
            assert!(s.mass > 0.0);
            assert!(
                is_physical(&s.inertia),
                "{:?} {sex:?}: {:?}",
                s.segment,
                s.inertia.symmetric_eigenvalues()
            );
        }
    }
}

/// Mass, CoM (pelvis frame of the standing pose) and inertia about that CoM of rigidly joined segments.
fn combine(hm: &HumanModel, parts: &[Segment]) -> (f64, Vec3, Mat3) {
    let m: f64 = parts.iter().map(|s| hm.segment(*s).mass).sum();
    let c = parts.iter().fold(Vec3::ZERO, |acc, s| {
        let p = hm.segment(*s);
        acc + (p.standing_origin + p.com) * p.mass
    }) * (1.0 / m);
    let mut i = Mat3::ZERO;
    for s in parts {
        let p = hm.segment(*s);
        let d = p.standing_origin + p.com - c;
        let outer = Mat3::from_rows([
            [d.x * d.x, d.x * d.y, d.x * d.z],
            [d.y * d.x, d.y * d.y, d.y * d.z],
            [d.z * d.x, d.z * d.y, d.z * d.z],
        ]);
        i += p.inertia + (Mat3::IDENTITY * d.norm_squared() - outer) * p.mass;
    }
    (m, c, i)
}

#[test]
fn split_segments_rejoin_into_the_table_segment() {
    for sex in [Sex::Male, Sex::Female] {
        let (h, mass) = (1.8, 80.0);
        let hm = human(h, mass, sex);
        let k = h / chain_mm(sex);
        let pct = table::mass_pct_total(sex);
        let cases = [
            (
                table::LOWER_TRUNK,
                vec![Segment::Pelvis, Segment::L5],
                Segment::L3,
                Segment::Pelvis,
            ),
            (
                table::MID_TRUNK,
                vec![Segment::L3, Segment::T12],
                Segment::T8,
                Segment::L3,
            ),
            (
                table::UPPER_TRUNK,
                vec![Segment::T8, Segment::RightShoulder, Segment::LeftShoulder],
                Segment::Neck,
                Segment::T8,
            ),
        ];
        for (row, parts, top_seg, bottom_seg) in cases {
            let (m, c, i) = combine(&hm, &parts);
            assert!((m - mass * row.mass_pct.get(sex) / pct).abs() < 1e-12);
            // CoM at the table fraction, measured from the upper end (first endpoint).
            let top = hm.segment(top_seg).standing_origin;
            let bottom = hm.segment(bottom_seg).standing_origin;
            let length = row.length_mm.get(sex) * k;
            assert!(((top - bottom).norm() - length).abs() < 1e-12);
            let expected = top + (bottom - top) * (row.com_pct.get(sex) / 100.0);
            assert!(
                (c - expected).norm() < 1e-12,
                "{}: {c:?} vs {expected:?}",
                row.name
            );
            let r = |p: f64| m * (p / 100.0 * length).powi(2);
            let expected_i = Mat3::diag(Vec3::new(
                r(row.r_sag_pct.get(sex)),
                r(row.r_trans_pct.get(sex)),
                r(row.r_long_pct.get(sex)),
            ));
            assert!(
                (i - expected_i).max_abs() < 1e-12 * expected_i.max_abs().max(1.0),
                "{}",
                row.name
            );
        }
    }
}

#[test]
fn joint_rotation_matches_forward_kinematics() {
    let hm = human(1.75, 72.0, Sex::Male);
    let model = compile(&hm);
    let mut data = Data::new(&model);
    let mut rng = SplitMix64::new(5);
    let mut q = vec![0.0; model.nq];
    random_configuration(&model, &mut || rng.uniform(), &mut q).unwrap();
    forward_kinematics(&model, &mut data, &q).unwrap();
    update_frame_placements(&model, &mut data);
    let world = |name: &str| data.world_from_frame[model.frame_id(name).unwrap()];
    for j in MvnJoint::ALL {
        let names = j.dof_names();
        let qj = names.clone().map(|n| q[model.idx_q[model.joint_id(&n).unwrap()]]);
        let (p, c) = (world(j.parent().label()), world(j.child().label()));
        let relative = p.rotation.transpose() * c.rotation;
        assert!((relative - j.rotation(qj)).max_abs() < 1e-12, "{j:?}");
        // The child origin sits on the joint centre, at the joint offset in the parent frame.
        let offset = hm.spec.joint(&names[0]).unwrap().parent_from_joint.translation;
        assert!((p.act_inv_point(c.translation) - offset).norm() < 1e-12);
    }
}

#[test]
fn coordinates_invert_rotation() {
    let mut rng = SplitMix64::new(9);
    for j in MvnJoint::ALL {
        for _ in 0..200 {
            let q = [rng.range(-3.1, 3.1), rng.range(-1.5, 1.5), rng.range(-3.1, 3.1)];
            let back = j.coordinates(&j.rotation(q));
            for k in 0..3 {
                assert!((back[k] - q[k]).abs() < 1e-9, "{j:?}: {q:?} -> {back:?}");
            }
        }
    }
}

/// MVN's `jointAngle` of a relative rotation (MVN axes), following reference/human-and-mocap.md §1.6: change
/// to ISB axes, Z-X-Y decomposition, triple (x, y, z) = (α, β, γ) in degrees times the sign vector.
fn mvn_joint_angle(r: &Mat3, s: [f64; 3]) -> [f64; 3] {
    let c = Mat3::from_rows([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]);
    let m = (c.transpose() * *r * c).m;
    let alpha = m[2][1].asin();
    let gamma = (-m[0][1]).atan2(m[1][1]);
    let beta = (-m[2][0]).atan2(m[2][2]);
    [alpha * s[0], beta * s[1], gamma * s[2]].map(f64::to_degrees)
}

#[test]
fn q_equals_mvn_joint_angle_for_non_arm_joints() {
    let mut rng = SplitMix64::new(3);
    for j in MvnJoint::ALL {
        let Some(s) = j.joint_angle_signs() else {
            assert!(matches!(
                j,
                MvnJoint::RightShoulder
                    | MvnJoint::LeftShoulder
                    | MvnJoint::RightElbow
                    | MvnJoint::LeftElbow
                    | MvnJoint::RightWrist
                    | MvnJoint::LeftWrist
            ));
            assert!(j.q_from_joint_angle([1.0, 2.0, 3.0]).is_none());
            continue;
        };
        for _ in 0..100 {
            let q = [rng.range(-1.5, 1.5), rng.range(-1.2, 1.2), rng.range(-1.5, 1.5)];
            let ja = mvn_joint_angle(&j.rotation(q), s);
            let back = j.q_from_joint_angle(ja).unwrap();
            for k in 0..3 {
                assert!(
                    (back[k] - q[k]).abs() < 1e-9,
                    "{j:?}: {q:?} -> {ja:?} -> {back:?}"
                );
            }
        }
    }
}

#[test]
fn limits_contain_the_t_pose_and_read_anatomically_on_both_sides() {
    let hm = human(1.75, 72.0, Sex::Male);
    let model = compile(&hm);
    for js in &hm.spec.joints {
        assert!(js.limits.lower < 0.0 && 0.0 < js.limits.upper, "{}", js.name);
        assert!(js.limits.velocity > 0.0 && js.limits.effort > 0.0);
    }
    // Drive one DoF to a bound and look where the distal joint goes (standing pose otherwise).
    let mut data = Data::new(&model);
    let mut moved = |dof: &str, upper: bool, segment: &str| -> Vec3 {
        let mut q = standing_configuration(&hm);
        let id = model.joint_id(dof).unwrap();
        let iq = model.idx_q[id];
        q[iq] = if upper {
            model.upper_position_limit[iq]
        } else {
            model.lower_position_limit[iq]
        };
        forward_kinematics(&model, &mut data, &q).unwrap();
        update_frame_placements(&model, &mut data);
        let before = hm.segment(Segment::from_label(segment).unwrap()).standing_origin;
        data.world_from_frame[model.frame_id(segment).unwrap()].translation - before
    };
    for s in ["Right", "Left"] {
        // Hip flexion (lower bound of roty, 125°) brings the knee forward and up.
        let d = moved(&format!("j{s}Hip_roty"), false, &format!("{s}LowerLeg"));
        assert!(d.x > 0.3 && d.z > 0.2, "{s} hip: {d:?}");
        // Knee flexion (upper bound) takes the ankle backwards.
        let d = moved(&format!("j{s}Knee_roty"), true, &format!("{s}Foot"));
        assert!(d.x < -0.2, "{s} knee: {d:?}");
        // Hip abduction moves the knee outwards: −y on the right, +y on the left.
        let sign = if s == "Right" { -1.0 } else { 1.0 };
        let (abd, upper) = if s == "Right" {
            ("jRightHip_rotx", false)
        } else {
            ("jLeftHip_rotx", true)
        };
        let d = moved(abd, upper, &format!("{s}LowerLeg"));
        assert!(d.y * sign > 0.1, "{s} hip abduction: {d:?}");
        // Elbow flexion (145°) folds the forearm forward and back towards the shoulder; the bounds mirror.
        let (flex, upper) = if s == "Right" {
            ("jRightElbow_rotz", true)
        } else {
            ("jLeftElbow_rotz", false)
        };
        let d = moved(flex, upper, &format!("{s}Hand"));
        assert!(
            d.x > 0.1 && d.y * sign < -0.3 && d.z.abs() < 1e-12,
            "{s} elbow: {d:?}"
        );
        // The arm can hang down and cross 30° in front of the body (shoulder elevation bound at 120° below
        // the T-pose: +x on the right, −x on the left), and rise overhead (the other bound).
        let (down, upper) = if s == "Right" {
            ("jRightShoulder_rotx", true)
        } else {
            ("jLeftShoulder_rotx", false)
        };
        let d = moved(down, upper, &format!("{s}ForeArm"));
        assert!(d.z < -0.2 && d.y * sign < -0.3, "{s} arm down: {d:?}");
        let d = moved(down, !upper, &format!("{s}ForeArm"));
        assert!(d.z > 0.25 && d.y * sign < -0.25, "{s} arm up: {d:?}");
    }
}
