//! The generated model survives the URDF round trip (`mrqp-urdf`): same tree, DoF order, mass and kinematics.

use mrqp_dynamics::{
    Data, Model, RootJoint, forward_kinematics, random_configuration, update_frame_placements,
};
use mrqp_human::{HumanParams, Segment, Sex, build_human};
use mrqp_test_support::SplitMix64;

#[test]
fn urdf_round_trip_keeps_names_dof_order_mass_and_kinematics() {
    for (h, m, sex) in [(1.75, 72.0, Sex::Male), (1.58, 51.5, Sex::Female)] {
        let hm = build_human(&HumanParams::new(h, m, sex)).unwrap();
        let xml = mrqp_urdf::write_urdf(&hm.spec).unwrap();
        let back = mrqp_urdf::parse_str(&xml, RootJoint::FreeFlyer).unwrap();
        let (a, b) = (
            Model::compile(&hm.spec).unwrap(),
            Model::compile(&back.spec).unwrap(),
        );
        assert_eq!((b.nq, b.nv), (73, 72));
        assert_eq!(
            a.names, b.names,
            "q order must be the one Pinocchio gives the URDF"
        );
        assert!((b.total_mass() - m).abs() < 1e-9, "{}", b.total_mass());
        for s in Segment::ALL {
            let link = back.spec.link(s.label()).unwrap();
            let mass = link.inertial.unwrap().mass;
            assert!((mass - hm.segment(s).mass).abs() <= 1e-15 * m);
        }
        for (ja, jb) in a.lower_position_limit.iter().zip(&b.lower_position_limit) {
            assert_eq!(ja, jb);
        }
        // Same placements of every link and contact frame at random configurations.
        let (mut da, mut db) = (Data::new(&a), Data::new(&b));
        let mut rng = SplitMix64::new(11);
        let mut q = vec![0.0; a.nq];
        for _ in 0..10 {
            random_configuration(&a, &mut || rng.uniform(), &mut q).unwrap();
            forward_kinematics(&a, &mut da, &q).unwrap();
            forward_kinematics(&b, &mut db, &q).unwrap();
            update_frame_placements(&a, &mut da);
            update_frame_placements(&b, &mut db);
            let names = Segment::ALL.iter().map(|s| s.label()).chain([
                "RightSole",
                "LeftSole",
                "RightPalm",
                "LeftPalm",
            ]);
            for name in names {
                let (fa, fb) = (a.frame_id(name).unwrap(), b.frame_id(name).unwrap());
                let err = da.world_from_frame[fa].max_abs_diff(&db.world_from_frame[fb]);
                assert!(err < 1e-12, "{name}: {err}");
            }
        }
    }
}
