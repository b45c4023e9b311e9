//! Friction cone generators: geometry, inner/outer approximations, matrices, errors.

use core::f64::consts::PI;

use faer::Mat;
use mrqp_contact::{ConeApproximation, ContactError, FrictionCone, MAX_GENERATORS};
use mrqp_spatial::{Mat3, Vec3};
use proptest::prelude::*;

use crate::util::{RngExt, close};
use mrqp_test_support::SplitMix64;

const CASES: [(f64, usize); 6] = [
    (0.7, 4),
    (0.3, 3),
    (1.0, 8),
    (0.05, 5),
    (2.5, 16),
    (0.7, MAX_GENERATORS),
];

#[test]
fn generators_are_unit_lie_on_the_cone_and_are_evenly_spaced() {
    for (mu, n) in CASES {
        let cone = FrictionCone::new(mu, n).unwrap();
        assert_eq!(cone.n_generators(), n);
        assert_eq!(cone.approximation(), ConeApproximation::Inner);
        for (k, g) in cone.generators().iter().enumerate() {
            assert!((g.norm() - 1.0).abs() < 1e-15, "|g_{k}| = {}", g.norm());
            // On the cone surface: ‖g_t‖ = μ g_n, i.e. tilted by atan μ from the normal.
            assert!((g.x.hypot(g.y) - mu * g.z).abs() < 1e-14);
            assert!((g.z.acos() - mu.atan()).abs() < 1e-12);
            assert!(cone.cone_residual(*g).abs() < 1e-14);
            let angle = g.y.atan2(g.x).rem_euclid(2.0 * PI);
            let expected = 2.0 * PI * k as f64 / n as f64;
            assert!(
                (angle - expected).abs() < 1e-12,
                "angle of g_{k}: {angle} vs {expected}"
            );
        }
    }
}

#[test]
fn outer_generators_lie_on_the_circumscribing_cone() {
    for (mu, n) in CASES {
        let cone = FrictionCone::with_approximation(mu, n, ConeApproximation::Outer).unwrap();
        let rho = mu / (PI / n as f64).cos();
        assert!((cone.edge_mu() - rho).abs() < 1e-15 * rho);
        assert!((cone.inscribed_mu() - mu).abs() < 1e-14 * mu);
        for g in cone.generators() {
            assert!((g.norm() - 1.0).abs() < 1e-15);
            assert!((g.x.hypot(g.y) - rho * g.z).abs() < 1e-14);
        }
    }
}

#[test]
fn inner_pyramid_is_inside_the_cone_and_contains_the_cone_of_mu_cos_pi_over_n() {
    for (mu, n) in CASES {
        let cone = FrictionCone::new(mu, n).unwrap();
        let g = cone.generators();
        assert!((cone.inscribed_mu() - mu * (PI / n as f64).cos()).abs() < 1e-15);
        for k in 0..n {
            let (a, b) = (g[k], g[(k + 1) % n]);
            // Every point of a facet is inside the true cone; the facet's midpoint is the deepest, at exactly
            // the inscribed friction μ cos(π/n).
            for s in [0.0, 0.1, 0.25, 0.5, 0.75, 0.9, 1.0] {
                let f = a * (1.0 - s) + b * s;
                assert!(cone.cone_residual(f) <= 1e-14, "facet point outside the cone");
                assert!(
                    cone.pyramid_residual(f).abs() < 1e-14,
                    "facet point not on the facet"
                );
            }
            let mid = (a + b) * 0.5;
            let ratio = mid.x.hypot(mid.y) / mid.z;
            assert!(
                (ratio - cone.inscribed_mu()).abs() < 1e-12,
                "{ratio} vs {}",
                cone.inscribed_mu()
            );
            if n < MAX_GENERATORS {
                assert!(
                    cone.cone_residual(mid) < -1e-6 * mid.z,
                    "midpoint strictly inside the cone"
                );
            }
        }
        // The circular cone of friction μ cos(π/n) is inside the pyramid.
        let mut rng = SplitMix64::new(7);
        for _ in 0..200 {
            let angle = rng.range(0.0, 2.0 * PI);
            let f = Vec3::new(
                angle.cos() * cone.inscribed_mu(),
                angle.sin() * cone.inscribed_mu(),
                1.0,
            );
            assert!(
                cone.pyramid_residual(f) <= 1e-13,
                "inscribed cone outside the pyramid"
            );
        }
    }
}

#[test]
fn outer_pyramid_contains_the_cone_and_the_inner_one_does_not() {
    let (mu, n) = (0.7, 4);
    let inner = FrictionCone::new(mu, n).unwrap();
    let outer = FrictionCone::with_approximation(mu, n, ConeApproximation::Outer).unwrap();
    let mut rng = SplitMix64::new(11);
    let mut inner_misses = 0;
    for _ in 0..500 {
        let angle = rng.range(0.0, 2.0 * PI);
        let f = Vec3::new(mu * angle.cos(), mu * angle.sin(), 1.0); // On the true cone.
        assert!(
            outer.pyramid_residual(f) <= 1e-13,
            "true cone force outside the outer pyramid"
        );
        if inner.pyramid_residual(f) > 1e-9 {
            inner_misses += 1;
        }
    }
    // The inner pyramid cuts away most of the cone's boundary (all but the edge directions).
    assert!(
        inner_misses > 400,
        "inner pyramid should exclude most boundary forces, excluded {inner_misses}"
    );
    // A force along an outer edge is outside the true cone by the factor 1/cos(π/n).
    let e = outer.generators()[0];
    assert!(outer.cone_residual(e) > 0.0);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// Any λ ≥ 0 gives a force inside the true cone (inner pyramid) and inside the pyramid itself.
    #[test]
    fn nonnegative_combinations_obey_friction(
        mu in 0.01f64..3.0,
        n in 3usize..24,
        seed in any::<u64>(),
    ) {
        let cone = FrictionCone::new(mu, n).unwrap();
        let mut rng = SplitMix64::new(seed);
        let lambda: Vec<f64> = (0..n).map(|_| if rng.uniform() < 0.3 { 0.0 } else { rng.range(0.0, 100.0) }).collect();
        let f = cone.force(&lambda, &Mat3::IDENTITY).unwrap();
        let scale = 1.0 + f.norm();
        prop_assert!(cone.cone_residual(f) <= 1e-12 * scale, "residual {}", cone.cone_residual(f));
        prop_assert!(cone.pyramid_residual(f) <= 1e-12 * scale);
        prop_assert!(f.z >= 0.0);
        // In a rotated frame the force is the rotated force.
        let r = rng.rotation();
        let fr = cone.force(&lambda, &r).unwrap();
        prop_assert!(close(fr, r * f, 1e-12 * scale));
    }
}

#[test]
fn generator_matrix_in_a_frame_is_the_rotated_generators() {
    let cone = FrictionCone::new(0.6, 5).unwrap();
    let mut rng = SplitMix64::new(3);
    let r = rng.rotation();
    for sign in [1.0, -1.0] {
        let mut g = Mat::<f64>::zeros(3, 5);
        cone.generators_into(&r, sign, g.as_mut()).unwrap();
        for (k, gk) in cone.generators().iter().enumerate() {
            let expected = r * *gk * sign;
            assert!(close(Vec3::new(g[(0, k)], g[(1, k)], g[(2, k)]), expected, 1e-15));
        }
    }
    let mut wrong = Mat::<f64>::zeros(3, 4);
    assert!(matches!(
        cone.generators_into(&r, 1.0, wrong.as_mut()),
        Err(ContactError::WrongSize {
            expected: 15,
            got: 12,
            ..
        })
    ));
}

#[test]
fn force_checks_its_inputs() {
    let cone = FrictionCone::new(0.5, 4).unwrap();
    assert!(matches!(
        cone.force(&[1.0; 3], &Mat3::IDENTITY),
        Err(ContactError::WrongSize { .. })
    ));
    assert!(matches!(
        cone.force(&[1.0, f64::NAN, 0.0, 0.0], &Mat3::IDENTITY),
        Err(ContactError::NonFinite { .. })
    ));
    // λ = 1 on every generator of a symmetric pyramid gives a pure normal force.
    let f = cone.force(&[1.0; 4], &Mat3::IDENTITY).unwrap();
    assert!(close(f, Vec3::new(0.0, 0.0, 4.0 / (1.0f64 + 0.25).sqrt()), 1e-15));
}

#[test]
fn invalid_friction_and_generator_counts_are_rejected() {
    for mu in [0.0, -0.5, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.0] {
        assert!(
            matches!(
                FrictionCone::new(mu, 4),
                Err(ContactError::InvalidFriction { .. })
            ),
            "mu = {mu}"
        );
    }
    for n in [0, 1, 2, MAX_GENERATORS + 1, usize::MAX] {
        assert_eq!(
            FrictionCone::new(0.7, n),
            Err(ContactError::InvalidGeneratorCount {
                n,
                max: MAX_GENERATORS
            })
        );
    }
    assert!(FrictionCone::new(f64::MIN_POSITIVE, 3).is_ok());
}
