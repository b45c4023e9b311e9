//! The algorithms allocate nothing after `Data::new` (counting global allocator).
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use faer::Mat;
use mrqp_dynamics::sample::{random_tree, spherical_human};
use mrqp_dynamics::*;
use mrqp_test_support::SplitMix64;

#[global_allocator]
static GLOBAL: mrqp_test_support::alloc::Counting = mrqp_test_support::alloc::Counting;

#[test]
fn algorithms_do_not_allocate_after_data_new() {
    for spec in [random_tree(3, 20, RootJoint::FreeFlyer), spherical_human(1)] {
        let model = Model::compile(&spec).unwrap();
        let mut data = Data::new(&model);
        let mut rng = SplitMix64::new(9);
        let mut q = vec![0.0; model.nq];
        random_configuration(&model, &mut || rng.uniform(), &mut q).unwrap();
        let mut v = vec![0.0; model.nv];
        let mut a = vec![0.0; model.nv];
        rng.fill(&mut v, 1.0);
        rng.fill(&mut a, 1.0);
        let tau = a.clone();
        let fext = vec![mrqp_dynamics::spatial::Force::ZERO; model.njoints];
        let mut jac = Mat::<f64>::zeros(6, model.nv);
        let mut q_out = vec![0.0; model.nq];
        let mut v_out = vec![0.0; model.nv];
        let frame = model.frames.len() - 1;

        mrqp_test_support::alloc::start();
        for _ in 0..3 {
            forward_kinematics(&model, &mut data, &q).unwrap();
            forward_kinematics_velocity(&model, &mut data, &q, &v).unwrap();
            forward_kinematics_acceleration(&model, &mut data, &q, &v, &a).unwrap();
            update_frame_placements(&model, &mut data);
            compute_joint_jacobians(&model, &mut data, &q).unwrap();
            for rf in [
                ReferenceFrame::World,
                ReferenceFrame::Local,
                ReferenceFrame::LocalWorldAligned,
            ] {
                frame_jacobian(&model, &data, frame, rf, jac.as_mut()).unwrap();
                frame_velocity(&model, &data, frame, rf).unwrap();
                frame_classical_acceleration(&model, &data, frame, rf).unwrap();
            }
            rnea(&model, &mut data, &q, &v, &a).unwrap();
            rnea_with_external_forces(&model, &mut data, &q, &v, &a, &fext).unwrap();
            nonlinear_effects(&model, &mut data, &q, &v).unwrap();
            generalized_gravity(&model, &mut data, &q).unwrap();
            crba(&model, &mut data, &q).unwrap();
            aba(&model, &mut data, &q, &v, &tau).unwrap();
            center_of_mass(&model, &mut data, &q, Some(&v), Some(&a)).unwrap();
            jacobian_center_of_mass(&model, &mut data, &q).unwrap();
            ccrba(&model, &mut data, &q, &v).unwrap();
            centroidal_momentum_time_variation(&model, &mut data, &q, &v, &a).unwrap();
            integrate(&model, &q, &v, &mut q_out).unwrap();
            difference(&model, &q, &q_out, &mut v_out).unwrap();
        }
        let allocations = mrqp_test_support::alloc::stop();
        assert_eq!(
            allocations, 0,
            "{}: the algorithms allocated {} times",
            model.name, allocations
        );
    }
}
