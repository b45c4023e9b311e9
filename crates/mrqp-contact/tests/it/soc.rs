//! Second-order cone rows of the exact friction cone.

use mrqp_contact::{ContactError, FrictionCone, SocFrictionRows};
use mrqp_spatial::{Mat3, Vec3};

use crate::util::RngExt;
use mrqp_test_support::SplitMix64;

#[test]
fn soc_rows_describe_the_exact_cone_in_any_frame() {
    let mut rng = SplitMix64::new(21);
    let mu = 0.6;
    for _ in 0..200 {
        let r = rng.rotation();
        let rows = SocFrictionRows::new(mu, &r).unwrap();
        let m = rows.rows();
        // A force built in the contact frame with a chosen tangential ratio.
        let ratio = rng.range(0.0, 1.2);
        let angle = rng.range(0.0, 6.3);
        let fn_ = rng.range(0.1, 100.0);
        let f_contact = Vec3::new(ratio * fn_ * angle.cos(), ratio * fn_ * angle.sin(), fn_);
        let f = r * f_contact;
        let s: [f64; 3] = core::array::from_fn(|i| Vec3::from_array(m[i]).dot(f));
        let inside_soc = s[1].hypot(s[2]) <= s[0];
        if (ratio - mu).abs() > 1e-9 {
            assert_eq!(inside_soc, ratio <= mu, "ratio {ratio}");
        }
        assert!((s[0] - mu * fn_).abs() < 1e-10 * fn_);
        let expected = (ratio - mu) * fn_;
        assert!((rows.residual(f) - expected).abs() < 1e-10 * fn_);
    }
    // The cone's own rows agree with the free constructor.
    let cone = FrictionCone::new(mu, 4).unwrap();
    let r = Mat3::rot_y(0.3);
    assert_eq!(cone.soc_rows(&r).unwrap(), SocFrictionRows::new(mu, &r).unwrap());
}

#[test]
fn soc_rows_reject_bad_inputs() {
    assert!(matches!(
        SocFrictionRows::new(0.0, &Mat3::IDENTITY),
        Err(ContactError::InvalidFriction { .. })
    ));
    assert!(matches!(
        SocFrictionRows::new(f64::NAN, &Mat3::IDENTITY),
        Err(ContactError::InvalidFriction { .. })
    ));
    assert!(matches!(
        SocFrictionRows::new(0.5, &(Mat3::IDENTITY * 2.0)),
        Err(ContactError::InvalidRotation { .. })
    ));
    assert!(matches!(
        SocFrictionRows::new(0.5, &(Mat3::IDENTITY * f64::NAN)),
        Err(ContactError::NonFinite { .. })
    ));
}

#[test]
fn the_exact_cone_kind_has_contact_frame_coefficients_and_reports_its_violation() {
    use mrqp_contact::ContactKind;
    let kind = ContactKind::unilateral_soc(0.5).unwrap();
    assert!(kind.is_unilateral());
    assert_eq!(kind.second_order_cone(), Some(0.5));
    assert_eq!(kind.coefficients_per_point(), 3);
    assert_eq!(kind.coefficient_bounds(), (f64::NEG_INFINITY, f64::INFINITY));
    // G_p is the contact frame's rotation: the coefficients are the force in the contact frame.
    let r = Mat3::from_rows([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]);
    let mut g = faer::Mat::<f64>::zeros(3, 3);
    kind.point_generators_into(&r, 1.0, g.as_mut()).unwrap();
    for i in 0..3 {
        for j in 0..3 {
            assert_eq!(g[(i, j)], r.m[i][j]);
        }
    }
    // ‖(3, 4)‖ − 0.5 · 10 = 0: on the boundary; outside and inside around it.
    assert!(kind.cone_violation(Vec3::new(3.0, 4.0, 10.0)).abs() < 1e-12);
    assert!(kind.cone_violation(Vec3::new(3.0, 4.0, 9.0)) > 0.0);
    assert!(kind.cone_violation(Vec3::new(3.0, 4.0, 11.0)) < 0.0);
    // Pyramids are measured against the exact cone of their μ; bilateral contacts have no friction limit.
    let pyramid = ContactKind::unilateral(0.5, 4).unwrap();
    assert_eq!(pyramid.second_order_cone(), None);
    assert!(pyramid.cone_violation(Vec3::new(3.0, 4.0, 10.0)).abs() < 1e-12);
    assert_eq!(
        ContactKind::bilateral(10.0).unwrap().cone_violation(Vec3::X),
        f64::NEG_INFINITY
    );
    assert!(matches!(
        ContactKind::unilateral_soc(-1.0),
        Err(ContactError::InvalidFriction { .. })
    ));
}
