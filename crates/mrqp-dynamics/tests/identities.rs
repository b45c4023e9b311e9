//! Identities that need no oracle: CRBA vs RNEA columns, ABA inverting RNEA, Jacobians vs velocities,
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions
//! finite differences of kinematics, CoM and centroidal consistency, manifold round trips.

use faer::Mat;
use mrqp_dynamics::sample::{SpatialRng, random_tree, spherical_human};
use mrqp_dynamics::spatial::{Force, Motion, Se3, Vec3, log6};
use mrqp_dynamics::*;
use mrqp_test_support::SplitMix64;

fn models() -> Vec<Model> {
    let mut out = vec![];
    for seed in 0..4 {
        let root = if seed % 2 == 0 {
            RootJoint::FreeFlyer
        } else {
            RootJoint::Fixed
        };
        out.push(Model::compile(&random_tree(seed, 14, root)).unwrap());
    }
    out.push(Model::compile(&spherical_human(7)).unwrap());
    out
}

struct State {
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
}

fn random_state(model: &Model, rng: &mut SplitMix64) -> State {
    let mut q = vec![0.0; model.nq];
    random_configuration(model, &mut || rng.uniform(), &mut q).unwrap();
    let mut v = vec![0.0; model.nv];
    let mut a = vec![0.0; model.nv];
    rng.fill(&mut v, 1.0);
    rng.fill(&mut a, 1.0);
    State { q, v, a }
}

fn assert_close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        let scale = 1.0f64.max(x.abs()).max(y.abs());
        assert!(
            (x - y).abs() <= tol * scale,
            "{what}[{k}]: {x} vs {y} (diff {:e})",
            (x - y).abs()
        );
    }
}

fn integrate_scaled(model: &Model, q: &[f64], v: &[f64], t: f64) -> Vec<f64> {
    let dv: Vec<f64> = v.iter().map(|x| x * t).collect();
    let mut out = vec![0.0; model.nq];
    integrate(model, q, &dv, &mut out).unwrap();
    out
}

#[test]
fn crba_equals_rnea_columns_and_is_spd() {
    let mut rng = SplitMix64::new(1);
    for model in models() {
        let mut data = Data::new(&model);
        for _ in 0..3 {
            let s = random_state(&model, &mut rng);
            crba(&model, &mut data, &s.q).unwrap();
            let m = data.mass_matrix().to_owned();
            let zeros = vec![0.0; model.nv];
            generalized_gravity(&model, &mut data, &s.q).unwrap();
            let g = data.tau.clone();
            for k in 0..model.nv {
                let mut e = zeros.clone();
                e[k] = 1.0;
                rnea(&model, &mut data, &s.q, &zeros, &e).unwrap();
                let col: Vec<f64> = data.tau.iter().zip(&g).map(|(t, g)| t - g).collect();
                let mk: Vec<f64> = (0..model.nv).map(|r| m[(r, k)]).collect();
                assert_close(&col, &mk, 1e-11, &format!("{} M column {k}", model.name));
            }
            for r in 0..model.nv {
                for c in 0..model.nv {
                    assert_eq!(m[(r, c)], m[(c, r)], "symmetry");
                }
            }
            assert!(
                m.as_ref().llt(faer::Side::Lower).is_ok(),
                "M must be positive definite"
            );
        }
    }
}

#[test]
fn aba_inverts_rnea_and_nle_gravity_are_special_cases() {
    let mut rng = SplitMix64::new(2);
    for model in models() {
        let mut data = Data::new(&model);
        for _ in 0..3 {
            let s = random_state(&model, &mut rng);
            rnea(&model, &mut data, &s.q, &s.v, &s.a).unwrap();
            let tau = data.tau.clone();
            aba(&model, &mut data, &s.q, &s.v, &tau).unwrap();
            assert_close(&data.ddq, &s.a, 1e-10, &format!("{}: aba(rnea(a))", model.name));
            // M a + b = tau
            crba(&model, &mut data, &s.q).unwrap();
            let m = data.mass_matrix().to_owned();
            nonlinear_effects(&model, &mut data, &s.q, &s.v).unwrap();
            let b = data.tau.clone();
            let ma: Vec<f64> = (0..model.nv)
                .map(|r| (0..model.nv).map(|c| m[(r, c)] * s.a[c]).sum::<f64>() + b[r])
                .collect();
            assert_close(&ma, &tau, 1e-10, "M a + b");
            let zeros = vec![0.0; model.nv];
            rnea(&model, &mut data, &s.q, &s.v, &zeros).unwrap();
            assert_close(&data.tau.clone(), &b, 1e-14, "nle = rnea(q, v, 0)");
        }
    }
}

#[test]
fn external_forces_enter_as_jacobian_transpose() {
    let mut rng = SplitMix64::new(3);
    for model in models() {
        let mut data = Data::new(&model);
        let s = random_state(&model, &mut rng);
        let j = model.njoints - 1;
        let mut fext = vec![Force::ZERO; model.njoints];
        fext[j] = Force::new(rng.vec3(5.0), rng.vec3(2.0));
        rnea(&model, &mut data, &s.q, &s.v, &s.a).unwrap();
        let tau0 = data.tau.clone();
        rnea_with_external_forces(&model, &mut data, &s.q, &s.v, &s.a, &fext).unwrap();
        let tau1 = data.tau.clone();
        compute_joint_jacobians(&model, &mut data, &s.q).unwrap();
        let mut jac = Mat::<f64>::zeros(6, model.nv);
        joint_jacobian(&model, &data, j, ReferenceFrame::Local, jac.as_mut()).unwrap();
        let f = fext[j].to_array();
        let jtf: Vec<f64> = (0..model.nv)
            .map(|c| (0..6).map(|r| jac[(r, c)] * f[r]).sum())
            .collect();
        let expect: Vec<f64> = tau0.iter().zip(&jtf).map(|(t, x)| t - x).collect();
        assert_close(&tau1, &expect, 1e-11, "rnea with fext");
        aba_with_external_forces(&model, &mut data, &s.q, &s.v, &tau1, &fext).unwrap();
        assert_close(&data.ddq, &s.a, 1e-9, "aba with fext");
    }
}

#[test]
fn jacobians_map_v_to_frame_velocities() {
    let mut rng = SplitMix64::new(4);
    for model in models() {
        let mut data = Data::new(&model);
        let s = random_state(&model, &mut rng);
        compute_joint_jacobians(&model, &mut data, &s.q).unwrap();
        forward_kinematics_velocity(&model, &mut data, &s.q, &s.v).unwrap();
        let mut jac = Mat::<f64>::zeros(6, model.nv);
        for f in 0..model.frames.len() {
            for rf in [
                ReferenceFrame::World,
                ReferenceFrame::Local,
                ReferenceFrame::LocalWorldAligned,
            ] {
                frame_jacobian(&model, &data, f, rf, jac.as_mut()).unwrap();
                let jv: Vec<f64> = (0..6)
                    .map(|r| (0..model.nv).map(|c| jac[(r, c)] * s.v[c]).sum())
                    .collect();
                let vf = frame_velocity(&model, &data, f, rf).unwrap();
                assert_close(
                    &jv,
                    &vf.to_array(),
                    1e-12,
                    &format!("{} frame {f} {rf:?}", model.name),
                );
            }
        }
    }
}

#[test]
fn frame_jacobian_overwrites_every_entry_of_any_view() {
    // `frame_jacobian` writes a column-major view column by column (each column once: expressed or zero) and
    // any other view entry by entry: both give the same bits, and no entry of what was there before survives
    // (the outputs start as NaN). Negative control: without the zero write for the columns that do not
    // support the frame, the NaNs stay and the comparison fails.
    let mut rng = SplitMix64::new(41);
    for model in models() {
        let mut data = Data::new(&model);
        let s = random_state(&model, &mut rng);
        compute_joint_jacobians(&model, &mut data, &s.q).unwrap();
        let mut plain = Mat::<f64>::zeros(6, model.nv);
        let mut strided = Mat::<f64>::zeros(model.nv, 6);
        for f in 0..model.frames.len() {
            for rf in [
                ReferenceFrame::World,
                ReferenceFrame::Local,
                ReferenceFrame::LocalWorldAligned,
            ] {
                plain.fill(f64::NAN);
                strided.fill(f64::NAN);
                frame_jacobian(&model, &data, f, rf, plain.as_mut()).unwrap();
                frame_jacobian(&model, &data, f, rf, strided.as_mut().transpose_mut()).unwrap();
                for c in 0..model.nv {
                    for r in 0..6 {
                        let (a, b) = (plain[(r, c)], strided[(c, r)]);
                        assert!(
                            a.to_bits() == b.to_bits() && a.is_finite(),
                            "{} frame {f} {rf:?} ({r}, {c}): {a} vs {b}",
                            model.name
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn frame_velocity_and_drift_match_finite_differences() {
    let mut rng = SplitMix64::new(5);
    let h = 1e-5;
    for model in models() {
        let mut data = Data::new(&model);
        let s = random_state(&model, &mut rng);
        let zeros = vec![0.0; model.nv];
        forward_kinematics_acceleration(&model, &mut data, &s.q, &s.v, &zeros).unwrap();
        for f in 0..model.frames.len() {
            let vf = frame_velocity(&model, &data, f, ReferenceFrame::Local).unwrap();
            let drift =
                frame_classical_acceleration(&model, &data, f, ReferenceFrame::LocalWorldAligned).unwrap();
            let placement_at = |t: f64, data: &mut Data| -> Se3 {
                let q = integrate_scaled(&model, &s.q, &s.v, t);
                forward_kinematics(&model, data, &q).unwrap();
                frame_placement(&model, data, f).unwrap()
            };
            let lwa_velocity_at = |t: f64, data: &mut Data| -> Motion {
                let q = integrate_scaled(&model, &s.q, &s.v, t);
                forward_kinematics_velocity(&model, data, &q, &s.v).unwrap();
                frame_velocity(&model, data, f, ReferenceFrame::LocalWorldAligned).unwrap()
            };
            let mut d2 = Data::new(&model);
            let (mp, mm) = (placement_at(h, &mut d2), placement_at(-h, &mut d2));
            let fd = log6(&mm.inv_mul(&mp)) * (0.5 / h);
            // log6 of mm⁻¹ mp is the body twist over 2h (to O(h²)).
            assert_close(
                &fd.to_array(),
                &vf.to_array(),
                1e-7,
                &format!("{} frame {f} velocity FD", model.name),
            );
            let (vp, vm) = (lwa_velocity_at(h, &mut d2), lwa_velocity_at(-h, &mut d2));
            let fd_acc = (vp - vm) * (0.5 / h);
            assert_close(
                &fd_acc.to_array(),
                &drift.to_array(),
                1e-6,
                &format!("{} frame {f} drift FD", model.name),
            );
        }
    }
}

#[test]
fn com_jacobian_velocity_acceleration_are_consistent() {
    let mut rng = SplitMix64::new(6);
    let h = 1e-6;
    for model in models() {
        let mut data = Data::new(&model);
        let s = random_state(&model, &mut rng);
        let c = jacobian_center_of_mass(&model, &mut data, &s.q).unwrap();
        let jcom = data.com_jacobian().to_owned();
        let jv: Vec<f64> = (0..3)
            .map(|r| (0..model.nv).map(|k| jcom[(r, k)] * s.v[k]).sum())
            .collect();
        let c2 = center_of_mass(&model, &mut data, &s.q, Some(&s.v), Some(&s.a)).unwrap();
        assert_close(&c.to_array(), &c2.to_array(), 1e-14, "com");
        assert_close(
            &jv,
            &data.com_velocity.to_array(),
            1e-12,
            "J_com v = com velocity",
        );
        let vc = data.com_velocity;
        let ac = data.com_acceleration;
        let com_at = |t: f64, d: &mut Data| {
            let q = integrate_scaled(&model, &s.q, &s.v, t);
            center_of_mass(&model, d, &q, None, None).unwrap()
        };
        let fd = (com_at(h, &mut data) - com_at(-h, &mut data)) * (0.5 / h);
        assert_close(&fd.to_array(), &vc.to_array(), 1e-7, "com velocity FD");
        // d/dt ċ along (q(t), v + t a) = acom.
        let vel_at = |t: f64, d: &mut Data| {
            let va: Vec<f64> = s.v.iter().zip(&s.a).map(|(v, a)| v + t * a).collect();
            let q = integrate_scaled(&model, &s.q, &s.v, t);
            center_of_mass(&model, d, &q, Some(&va), None).unwrap();
            d.com_velocity
        };
        let h2 = 1e-5;
        let fda = (vel_at(h2, &mut data) - vel_at(-h2, &mut data)) * (0.5 / h2);
        assert_close(&fda.to_array(), &ac.to_array(), 1e-6, "com acceleration FD");
    }
}

#[test]
fn centroidal_momentum_rate_equals_external_wrench() {
    // With no actuation on the free-flyer, ḣ_G = [m g; 0]: the momentum derivative is the sum of external
    // wrenches (gravity only), about the CoM.
    let mut rng = SplitMix64::new(7);
    for model in models().into_iter().filter(|m| m.has_free_flyer()) {
        let mut data = Data::new(&model);
        let s = random_state(&model, &mut rng);
        let mut tau = s.a.clone();
        tau[..6].fill(0.0);
        aba(&model, &mut data, &s.q, &s.v, &tau).unwrap();
        let ddq = data.ddq.clone();
        ccrba(&model, &mut data, &s.q, &s.v).unwrap();
        let ag = data.centroidal_momentum_matrix().to_owned();
        let h_ccrba = data.centroidal_momentum;
        centroidal_momentum_time_variation(&model, &mut data, &s.q, &s.v, &ddq).unwrap();
        assert_close(
            &data.centroidal_momentum.to_array(),
            &h_ccrba.to_array(),
            1e-12,
            "h_G two ways",
        );
        let m = model.total_mass();
        let expect = Force::new(model.gravity.linear * m, Vec3::ZERO);
        assert_close(
            &data.centroidal_momentum_rate.to_array(),
            &expect.to_array(),
            1e-9,
            "ḣ_G = m g",
        );
        let ag_a: Vec<f64> = (0..6)
            .map(|r| (0..model.nv).map(|k| ag[(r, k)] * ddq[k]).sum())
            .collect();
        let sum: Vec<f64> = ag_a
            .iter()
            .zip(data.centroidal_drift.to_array())
            .map(|(x, y)| x + y)
            .collect();
        assert_close(&sum, &expect.to_array(), 1e-9, "A_G a + drift = m g");
    }
}

#[test]
fn integrate_and_difference_are_inverse() {
    let mut rng = SplitMix64::new(8);
    for model in models() {
        let s = random_state(&model, &mut rng);
        let mut q1 = vec![0.0; model.nq];
        let dv: Vec<f64> = s.v.iter().map(|x| 0.5 * x).collect();
        integrate(&model, &s.q, &dv, &mut q1).unwrap();
        let mut back = vec![0.0; model.nv];
        difference(&model, &s.q, &q1, &mut back).unwrap();
        assert_close(&back, &dv, 1e-12, "difference(q, q ⊕ v) = v");
        let mut n = vec![0.0; model.nq];
        neutral(&model, &mut n).unwrap();
        let mut d = vec![0.0; model.nv];
        difference(&model, &n, &n, &mut d).unwrap();
        assert!(d.iter().all(|x| x.abs() < 1e-15));
    }
}

#[test]
fn fixed_joints_are_merged_and_frames_kept() {
    let spec = random_tree(0, 14, RootJoint::FreeFlyer);
    let model = Model::compile(&spec).unwrap();
    let n_fixed = spec.joints.iter().filter(|j| j.kind == JointKind::Fixed).count();
    assert_eq!(model.njoints, 2 + spec.joints.len() - n_fixed);
    assert!((model.total_mass() - spec.total_mass()).abs() < 1e-12);
    for l in &spec.links {
        let f = model.frame_id(&l.name).unwrap();
        assert_eq!(model.frames[f].kind, FrameKind::Body);
    }
}
