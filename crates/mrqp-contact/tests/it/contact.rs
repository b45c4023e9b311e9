//! Contact surfaces and shared force blocks: points, generators, wrenches, action and reaction.

use faer::Mat;
use mrqp_contact::{BodyRef, Contact, ContactError, ContactKind, ContactSurface, Counterpart, Side};
use mrqp_spatial::{Force, Mat3, Se3, Vec3};

use crate::util::{RngExt, close};
use mrqp_test_support::SplitMix64;

/// A JVRC-1-like sole: 0.2 × 0.08 m, its frame 0.1 m below the ankle, normal +z.
fn sole() -> ContactSurface {
    ContactSurface::rectangle(0.1, 0.04, Se3::from_translation(Vec3::new(0.02, 0.0, -0.1))).unwrap()
}

/// A palm whose normal points along the link's −y axis, tilted and offset.
fn palm() -> ContactSurface {
    let link_from_contact = Se3::new(
        Mat3::rot_x(core::f64::consts::FRAC_PI_2),
        Vec3::new(0.0, -0.03, -0.08),
    );
    ContactSurface::rectangle(0.04, 0.03, link_from_contact).unwrap()
}

fn foot_contact() -> Contact {
    Contact::with_environment(
        BodyRef::new(0, 6),
        sole(),
        ContactKind::unilateral(0.7, 4).unwrap(),
    )
}

fn hand_on_pole(kind: ContactKind) -> Contact {
    Contact::between(BodyRef::new(1, 20), BodyRef::new(2, 1), palm(), kind).unwrap()
}

fn random_lambda(rng: &mut SplitMix64, contact: &Contact) -> Vec<f64> {
    let (lo, hi) = contact.kind().coefficient_bounds();
    (0..contact.n_coefficients())
        .map(|_| rng.range(lo.max(-50.0), hi.min(50.0)))
        .collect()
}

#[test]
fn rectangle_corners_and_normal_in_the_link_frame() {
    let s = sole();
    assert_eq!(s.n_points(), 4);
    let expected = [(-0.08, -0.04), (0.12, -0.04), (0.12, 0.04), (-0.08, 0.04)];
    for (p, (x, y)) in s.points().iter().zip(expected) {
        assert!(close(*p, Vec3::new(x, y, -0.1), 1e-15), "{p:?}");
    }
    assert!(close(s.normal_in_link(), Vec3::Z, 0.0));
    let p = palm();
    assert!(close(p.normal_in_link(), Vec3::new(0.0, -1.0, 0.0), 1e-15));
    // The corners lie in the contact plane: (p − origin) · n = 0.
    for q in p.points() {
        assert!(
            (*q - p.link_from_contact().translation)
                .dot(p.normal_in_link())
                .abs()
                < 1e-15
        );
    }
    let single = ContactSurface::point(Se3::from_translation(Vec3::new(1.0, 2.0, 3.0))).unwrap();
    assert_eq!(single.points(), &[Vec3::new(1.0, 2.0, 3.0)]);
}

#[test]
fn invalid_surfaces_are_rejected() {
    let id = Se3::IDENTITY;
    for (hx, hy) in [(0.0, 0.1), (0.1, -0.1), (f64::NAN, 0.1), (0.1, f64::INFINITY)] {
        assert!(matches!(
            ContactSurface::rectangle(hx, hy, id),
            Err(ContactError::InvalidExtent { .. })
        ));
    }
    assert_eq!(
        ContactSurface::from_points_in_link(id, vec![]),
        Err(ContactError::EmptySurface)
    );
    assert!(matches!(
        ContactSurface::from_points_in_link(id, vec![Vec3::new(0.0, f64::NAN, 0.0)]),
        Err(ContactError::NonFinite { .. })
    ));
    let sheared = Se3::new(
        Mat3::from_rows([[1.0, 0.1, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
        Vec3::ZERO,
    );
    assert!(matches!(
        ContactSurface::point(sheared),
        Err(ContactError::InvalidRotation { .. })
    ));
    let mirror = Se3::new(Mat3::diag(Vec3::new(1.0, 1.0, -1.0)), Vec3::ZERO);
    assert!(matches!(
        ContactSurface::point(mirror),
        Err(ContactError::InvalidRotation { .. })
    ));
    let mut nan = Se3::IDENTITY;
    nan.translation.z = f64::NAN;
    assert!(matches!(
        ContactSurface::rectangle(0.1, 0.1, nan),
        Err(ContactError::NonFinite { .. })
    ));
}

#[test]
fn block_sizes_and_bounds() {
    let foot = foot_contact();
    assert_eq!(foot.n_coefficients(), 16); // 4 points × 4 generators, as Tasks for a JVRC-1 foot.
    assert_eq!(foot.b(), Counterpart::Environment);
    let hand = hand_on_pole(ContactKind::bilateral(300.0).unwrap());
    assert_eq!(hand.n_coefficients(), 12);
    assert_eq!(hand.b(), Counterpart::Body(BodyRef::new(2, 1)));
    let (mut lo, mut hi) = (vec![f64::NAN; 16], vec![f64::NAN; 16]);
    foot.coefficient_bounds_into(&mut lo, &mut hi).unwrap();
    assert!(lo.iter().all(|&l| l == 0.0) && hi.iter().all(|&h| h == f64::INFINITY));
    let (mut lo, mut hi) = (vec![0.0; 12], vec![0.0; 12]);
    hand.coefficient_bounds_into(&mut lo, &mut hi).unwrap();
    assert!(lo.iter().all(|&l| l == -300.0) && hi.iter().all(|&h| h == 300.0));
    assert!(matches!(
        hand.coefficient_bounds_into(&mut [0.0; 11], &mut [0.0; 12]),
        Err(ContactError::WrongSize {
            expected: 12,
            got: 11,
            ..
        })
    ));
    for bad in [0.0, -1.0, f64::NAN] {
        assert!(matches!(
            ContactKind::bilateral(bad),
            Err(ContactError::InvalidForceBound { .. })
        ));
    }
    assert!(ContactKind::bilateral(f64::INFINITY).is_ok());
}

#[test]
fn wrench_is_the_sum_of_point_forces_and_moments() {
    let mut rng = SplitMix64::new(42);
    for contact in [foot_contact(), hand_on_pole(ContactKind::bilateral(1e3).unwrap())] {
        for _ in 0..50 {
            let world_from_link = rng.placement(1.0);
            let reference = rng.vec3(1.0);
            let lambda = random_lambda(&mut rng, &contact);
            let mut points = vec![Vec3::ZERO; contact.n_points()];
            let mut forces = vec![Vec3::ZERO; contact.n_points()];
            contact.points_into(&world_from_link, &mut points).unwrap();
            contact
                .point_forces_into(Side::A, &lambda, &world_from_link, &mut forces)
                .unwrap();
            let mut expected = Force::ZERO;
            for (p, f) in points.iter().zip(&forces) {
                expected += Force::new(*f, (*p - reference).cross(*f));
            }
            let w = contact
                .wrench(Side::A, &lambda, &world_from_link, reference)
                .unwrap();
            assert!(close(w.linear, expected.linear, 1e-12) && close(w.angular, expected.angular, 1e-12));

            // Moving the reference point is `Force::about_point`.
            let w0 = contact
                .wrench(Side::A, &lambda, &world_from_link, Vec3::ZERO)
                .unwrap();
            let moved = w0.about_point(reference);
            assert!(close(moved.angular, w.angular, 1e-11));

            // The wrench matrix times λ is the wrench; its top rows are G.
            let m = contact.n_coefficients();
            let mut wm = Mat::<f64>::zeros(6, m);
            contact
                .wrench_matrix_into(Side::A, &world_from_link, reference, wm.as_mut())
                .unwrap();
            let mut g = Mat::<f64>::zeros(3, m);
            contact
                .generators_into(Side::A, &world_from_link, g.as_mut())
                .unwrap();
            let mut wl = [0.0; 6];
            for i in 0..6 {
                wl[i] = (0..m).map(|j| wm[(i, j)] * lambda[j]).sum();
            }
            for i in 0..3 {
                for j in 0..m {
                    assert_eq!(wm[(i, j)], g[(i, j)]);
                }
            }
            let wl = Force::from_slice(&wl);
            assert!(close(wl.linear, w.linear, 1e-11) && close(wl.angular, w.angular, 1e-11));

            // G λ restricted to a point's columns is that point's force.
            let k = contact.coefficients_per_point();
            for (p, f) in forces.iter().enumerate() {
                let fp: [f64; 3] =
                    core::array::from_fn(|i| (p * k..(p + 1) * k).map(|j| g[(i, j)] * lambda[j]).sum());
                assert!(close(Vec3::from_array(fp), *f, 1e-12));
            }
        }
    }
}

#[test]
fn unilateral_forces_are_in_the_cone_about_the_world_normal() {
    let foot = foot_contact();
    let mut rng = SplitMix64::new(5);
    for _ in 0..100 {
        let world_from_link = rng.placement(1.0);
        let lambda = random_lambda(&mut rng, &foot);
        let mut forces = vec![Vec3::ZERO; 4];
        foot.point_forces_into(Side::A, &lambda, &world_from_link, &mut forces)
            .unwrap();
        let n = world_from_link.rotation * foot.surface().normal_in_link();
        for f in forces {
            let fn_ = f.dot(n);
            let ft = (f - n * fn_).norm();
            assert!(ft <= 0.7 * fn_ + 1e-10, "friction violated: {ft} > 0.7 × {fn_}");
        }
    }
}

#[test]
fn bilateral_contact_pushes_and_pulls_along_any_direction() {
    let hand = hand_on_pole(ContactKind::bilateral(1e3).unwrap());
    let world_from_link = Se3::new(Mat3::rot_z(0.4), Vec3::new(0.3, -0.2, 1.0));
    let mut g = Mat::<f64>::zeros(3, 12);
    hand.generators_into(Side::A, &world_from_link, g.as_mut())
        .unwrap();
    // Each point's block is the contact frame's rotation in the world: λ_p is the force in the contact frame.
    let r = world_from_link.rotation * hand.surface().link_from_contact().rotation;
    for p in 0..4 {
        for i in 0..3 {
            for c in 0..3 {
                assert!((g[(i, 3 * p + c)] - r.m[i][c]).abs() < 1e-15);
            }
        }
    }
    // A pull: negative normal components on every point give a force along −n.
    let lambda: Vec<f64> = (0..12).map(|j| if j % 3 == 2 { -10.0 } else { 0.0 }).collect();
    let w = hand.wrench_on_a(&lambda, &world_from_link, Vec3::ZERO).unwrap();
    let n = r.col(2);
    assert!(close(w.linear, n * -40.0, 1e-12));
}

#[test]
fn action_and_reaction_are_equal_and_opposite() {
    let mut rng = SplitMix64::new(9);
    for kind in [
        ContactKind::unilateral(0.5, 6).unwrap(),
        ContactKind::bilateral(500.0).unwrap(),
    ] {
        let contact = hand_on_pole(kind);
        let m = contact.n_coefficients();
        for _ in 0..100 {
            let world_from_a = rng.placement(2.0);
            let world_from_b = rng.placement(2.0);
            let reference = rng.vec3(2.0);
            let lambda = random_lambda(&mut rng, &contact);
            let on_a = contact.wrench_on_a(&lambda, &world_from_a, reference).unwrap();
            let on_b = contact.wrench_on_b(&lambda, &world_from_a, reference).unwrap();
            let sum = on_a + on_b;
            assert!(
                sum.linear.max_abs() <= 1e-12 && sum.angular.max_abs() <= 1e-12,
                "{sum:?}"
            );

            // −G for B, in any frame.
            let (mut ga, mut gb) = (Mat::<f64>::zeros(3, m), Mat::<f64>::zeros(3, m));
            contact
                .generators_into(Side::A, &world_from_a, ga.as_mut())
                .unwrap();
            contact
                .generators_into(Side::B, &world_from_a, gb.as_mut())
                .unwrap();
            for i in 0..3 {
                for j in 0..m {
                    assert_eq!(ga[(i, j)], -gb[(i, j)]);
                }
            }

            // B's view in its own link frame: the points coincide with A's in the world, and the wrench on B
            // about B's origin is the world wrench on B brought into B's frame.
            let b_from_a = world_from_b.inv_mul(&world_from_a);
            let (mut pa, mut pb) = (vec![Vec3::ZERO; 4], vec![Vec3::ZERO; 4]);
            contact.points_into(&world_from_a, &mut pa).unwrap();
            contact.points_into(&b_from_a, &mut pb).unwrap();
            for (a, b) in pa.iter().zip(&pb) {
                assert!(close(world_from_b.act_point(*b), *a, 1e-12));
            }
            let on_b_local = contact.wrench(Side::B, &lambda, &b_from_a, Vec3::ZERO).unwrap();
            let on_b_world_origin = contact.wrench_on_b(&lambda, &world_from_a, Vec3::ZERO).unwrap();
            let expected = world_from_b.act_inv_force(&on_b_world_origin);
            assert!(close(on_b_local.linear, expected.linear, 1e-10));
            assert!(close(on_b_local.angular, expected.angular, 1e-10));
        }
    }
}

#[test]
fn contact_inputs_are_checked() {
    let contact = foot_contact();
    let a = BodyRef::new(0, 3);
    assert_eq!(
        Contact::between(a, a, sole(), ContactKind::bilateral(1.0).unwrap()),
        Err(ContactError::SelfContact { entity: 0, link: 3 })
    );
    assert!(
        Contact::between(
            a,
            BodyRef::new(0, 4),
            sole(),
            ContactKind::bilateral(1.0).unwrap()
        )
        .is_ok()
    );
    let id = Se3::IDENTITY;
    assert!(matches!(
        contact.wrench(Side::A, &[0.0; 15], &id, Vec3::ZERO),
        Err(ContactError::WrongSize { .. })
    ));
    let mut lambda = [1.0; 16];
    lambda[3] = f64::NAN;
    assert!(matches!(
        contact.wrench(Side::A, &lambda, &id, Vec3::ZERO),
        Err(ContactError::NonFinite { .. })
    ));
    assert!(matches!(
        contact.wrench(Side::A, &[1.0; 16], &id, Vec3::new(f64::INFINITY, 0.0, 0.0)),
        Err(ContactError::NonFinite { .. })
    ));
    let mut bad = Se3::IDENTITY;
    bad.rotation.m[1][1] = f64::NAN;
    assert!(matches!(
        contact.wrench(Side::A, &[1.0; 16], &bad, Vec3::ZERO),
        Err(ContactError::NonFinite { .. })
    ));
    let mut g = Mat::<f64>::zeros(3, 15);
    assert!(matches!(
        contact.generators_into(Side::A, &id, g.as_mut()),
        Err(ContactError::WrongSize { .. })
    ));
    let mut w = Mat::<f64>::zeros(3, 16);
    assert!(matches!(
        contact.wrench_matrix_into(Side::A, &id, Vec3::ZERO, w.as_mut()),
        Err(ContactError::WrongSize { .. })
    ));
    assert!(matches!(
        contact.points_into(&id, &mut [Vec3::ZERO; 3]),
        Err(ContactError::WrongSize { .. })
    ));
    assert!(matches!(
        contact.point_forces_into(Side::A, &[1.0; 16], &id, &mut [Vec3::ZERO; 5]),
        Err(ContactError::WrongSize { .. })
    ));
    let mut pg = Mat::<f64>::zeros(3, 3);
    assert!(matches!(
        contact
            .kind()
            .point_generators_into(&Mat3::IDENTITY, 1.0, pg.as_mut()),
        Err(ContactError::WrongSize { .. })
    ));
}
